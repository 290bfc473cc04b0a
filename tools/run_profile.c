/* `skein run --profile` (run_profile.h): exclusive time per traced region. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include "skein_port.h"
#include "fileio.h"
#include "run_profile.h"

#define PROF_MAX_REGIONS 32
#define PROF_MAX_DEPTH 16

typedef struct prof_region {
    const char *name;
    long calls;
    uint64_t ns, cycles;
    double work;
} prof_region;

static struct {
    prof_region r[PROF_MAX_REGIONS];
    int nregions;
    int stack[PROF_MAX_DEPTH];
    int depth, overflow;  /* overflow: opens beyond PROF_MAX_DEPTH (charged to the top) */
    uint64_t t0, last, c0, clast;
    uint64_t rest_ns, rest_cycles;
} prof;

/* Display name and work unit of the regions the kernel and the driver mark. */
static const struct { const char *region, *label, *unit; } known[] = {
    {"stokeslet", "Stokeslet sums", "pairs"},
    {"wall_velocity", "stresslet (wall -> fibers)", "pairs"},
    {"stresslet", "stresslet sums", "pairs"},
    {"rotlet", "rotlet sums", "pairs"},
    {"wall_solve", "wall solve", ""},
    {"wall_setup_axi", "wall factor (axisymmetric)", ""},
    {"wall_setup_dense", "wall factor (dense LU)", ""},
    {"block_build_lu", "block build + LU", "flops"},
    {"block_solve", "block solves", ""},
    {"contact", "fibers in contact (grid, close pairs, steric)", "pairs"},
    {"gmres", "GMRES (Krylov, apply, precond)", ""},
    {"step_other", "step: fiber forces, updates, time control", ""},
    {"io", "I/O (frames, series, checkpoints)", ""},
    {"mpi_gather", "MPI exchange (Allgatherv)", "bytes"},
    {0, 0, 0}
};

static int known_index(const char *region)
{
    int i;
    for (i = 0; known[i].region; i++)
        if (!strcmp(known[i].region, region))
            return i;
    return -1;
}

static uint64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static int region_index(const char *name)
{
    int i;
    for (i = 0; i < prof.nregions; i++)
        if (prof.r[i].name == name || !strcmp(prof.r[i].name, name))
            return i;
    if (prof.nregions == PROF_MAX_REGIONS)
        return PROF_MAX_REGIONS - 1; /* more names than slots: the last slot collects them */
    prof.r[prof.nregions].name = name;
    return prof.nregions++;
}

/* Charge the time since the last event to the innermost open region (or to rest). */
static void charge(void)
{
    uint64_t t = now_ns(), c = skein_port_cycles();
    if (prof.depth > 0) {
        prof_region *r = &prof.r[prof.stack[prof.depth - 1]];
        r->ns += t - prof.last;
        r->cycles += c - prof.clast;
    } else {
        prof.rest_ns += t - prof.last;
        prof.rest_cycles += c - prof.clast;
    }
    prof.last = t;
    prof.clast = c;
}

static void on_trace(void *user, const char *region, int phase, double work)
{
    int k;
    (void)user;
    charge();
    k = region_index(region);
    if (phase == 1) {
        prof.r[k].calls++;
        if (prof.depth < PROF_MAX_DEPTH)
            prof.stack[prof.depth++] = k;
        else
            prof.overflow++;
    } else if (phase == 0) {
        if (prof.overflow > 0)
            prof.overflow--;
        else if (prof.depth > 0)
            prof.depth--;
    } else {
        prof.r[k].work += work;
    }
}

void skein_tool_profile_start(void)
{
    memset(&prof, 0, sizeof prof);
    prof.t0 = prof.last = now_ns();
    prof.c0 = prof.clast = skein_port_cycles();
    skein_port_set_trace(on_trace, 0);
}

static int by_time(const prof_region *a, const prof_region *b)
{
    return a->ns > b->ns || (a->ns == b->ns && strcmp(a->name, b->name) < 0);
}

/* Regions by exclusive time, longest first (insertion sort: a few dozen rows). */
static void sort_regions(void)
{
    int i, j;
    for (i = 1; i < prof.nregions; i++) {
        prof_region v = prof.r[i];
        for (j = i; j > 0 && by_time(&v, &prof.r[j - 1]); j--)
            prof.r[j] = prof.r[j - 1];
        prof.r[j] = v;
    }
}

static void write_row(FILE *f, const char *name, long calls, uint64_t ns, double total,
                      uint64_t cycles, double work, const char *unit)
{
    fprintf(f, "%s,%ld,%.6f,%.4f,%llu,%.6g,%s\n", name, calls, (double)ns * 1e-9,
            total > 0 ? (double)ns / total : 0.0, (unsigned long long)cycles, work, unit);
}

int skein_tool_profile_finish(const char *dir, FILE *table, char *err, size_t errn)
{
    char path[4096];
    FILE *f;
    double total, named = 0;
    int i;
    charge();
    skein_port_set_trace(0, 0);
    total = (double)(prof.last - prof.t0);
    sort_regions();
    skein_tool_path_join(path, sizeof path, dir, "profile.csv");
    f = fopen(path, "w");
    if (!f) {
        snprintf(err, errn, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    fprintf(f, "region,calls,seconds,share,cycles,work,work_unit\n");
    for (i = 0; i < prof.nregions; i++) {
        const prof_region *r = &prof.r[i];
        int k = known_index(r->name);
        write_row(f, r->name, r->calls, r->ns, total, r->cycles, r->work, k >= 0 ? known[k].unit : "");
        named += (double)r->ns;
    }
    write_row(f, "rest", 0, prof.rest_ns, total, prof.rest_cycles, 0, "");
    write_row(f, "total", 0, prof.last - prof.t0, total, prof.clast - prof.c0, 0, "");
    if (fclose(f) != 0) {
        snprintf(err, errn, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    if (!table)
        return 0;
    fprintf(table, "profile (exclusive wall time per region; %s):\n", path);
    for (i = 0; i < prof.nregions; i++) {
        const prof_region *r = &prof.r[i];
        int k = known_index(r->name);
        const char *unit = k >= 0 ? known[k].unit : "";
        fprintf(table, "  %-34s %8ld calls %10.3f s %6.1f%%", k >= 0 ? known[k].label : r->name, r->calls,
                (double)r->ns * 1e-9, total > 0 ? 100.0 * (double)r->ns / total : 0.0);
        if (r->work > 0 && r->ns > 0)
            fprintf(table, "  %.3g %s/s", r->work / ((double)r->ns * 1e-9), unit);
        fputc('\n', table);
    }
    fprintf(table, "  %-34s %8s       %10.3f s %6.1f%%\n", "rest (outside every region)", "",
            (double)prof.rest_ns * 1e-9, total > 0 ? 100.0 * (double)prof.rest_ns / total : 0.0);
    fprintf(table, "  named regions account for %.1f%% of %.3f s wall time\n",
            total > 0 ? 100.0 * named / total : 0.0, total * 1e-9);
    return 0;
}
