/* Embedding skein: the cell model that `skein run` runs, through the kernel API alone:
 * params_default -> init (caller's static storage) -> step -> observe -> deinit.
 *   cc embed.c $(pkg-config --cflags --libs skein) && ./a.out docs/examples/demo.ini
 * A tiny reader takes the keys of docs/examples/demo.ini (a sphere, fibers placed on it; any
 * other key is refused, so nothing is silently ignored); every key left out is at its
 * default, which is the kernel's default. It steps as the run loop does (never past an
 * output or checkpoint time) and prints energy and Omega at t_final with %.17g: the digits
 * of the last row of `skein run`'s series.csv (tests/cli_install.sh checks it). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"

static skein_cell cell;          /* state and geometry: caller-owned, static storage */
static skein_cell_work work;     /* scratch */

typedef struct run_times {
    double t_final, output_interval, checkpoint_interval;
} run_times;

/* One "key = value" of section sec into p / rt; 0, or -1 for a key this reader does not know. */
static int set_key(const char *sec, const char *key, const char *val, skein_cell_params *p, run_times *rt)
{
    double v = strtod(val, NULL);
    skein_fiber_params *f = &p->sim.fiber;
#define IS(s, k) (!strcmp(sec, s) && !strcmp(key, k))
    if (IS("run", "dt")) p->dt = v;
    else if (IS("run", "dt_max")) p->sim.stepper.dt_max = v;
    else if (IS("run", "t_final")) rt->t_final = v;
    else if (IS("run", "output_interval")) rt->output_interval = v;
    else if (IS("run", "checkpoint_interval")) rt->checkpoint_interval = v;
    else if (IS("run", "length_tol")) p->sim.stepper.length_tol = v;
    else if (IS("run", "gmres_tol")) p->sim.gmres_tol = v;
    else if (IS("run", "seed")) p->seed = (uint64_t)v;
    else if (IS("fluid", "viscosity")) f->viscosity = v;
    else if (IS("periphery", "shape")) return strcmp(val, "sphere") ? -1 : 0;
    else if (IS("periphery", "radius")) p->radius = v;
    else if (IS("periphery", "nodes")) p->wall_nodes = (long)v;
    else if (IS("fibers", "count")) p->count = (int)v;
    else if (IS("fibers", "length")) f->length = v;
    else if (IS("fibers", "nodes")) f->nodes = (int)v;
    else if (IS("fibers", "bending_rigidity")) f->bending_rigidity = v;
    else if (IS("fibers", "radius")) f->radius = v;
    else if (IS("fibers", "motor_force")) f->motor_force = v;
    else if (IS("fibers", "perturbation")) p->perturbation = v;
    else if (IS("fibers", "placement"))
        p->placement = strcmp(val, "random") ? SKEIN_CELL_PLACE_FIBONACCI : SKEIN_CELL_PLACE_RANDOM;
    else if (strcmp(sec, "output") != 0) /* output keys do not change the physics */
        return -1;
#undef IS
    return 0;
}

static int read_config(const char *path, skein_cell_params *p, run_times *rt)
{
    char line[512], sec[64] = "", key[64], val[256];
    FILE *f = fopen(path, "r");
    int n = 0;
    if (!f)
        return -1;
    while (fgets(line, sizeof line, f)) {
        n++;
        if (line[0] == ';' || line[0] == '#' || line[0] == '\n')
            continue;
        if (sscanf(line, " [%63[^]]]", sec) == 1)
            continue;
        if (sscanf(line, " %63[a-z_] = %255s", key, val) != 2 || set_key(sec, key, val, p, rt) != 0) {
            fprintf(stderr, "%s:%d: not understood by this example: %s", path, n, line);
            fclose(f);
            return -1;
        }
    }
    fclose(f);
    return 0;
}

/* The smallest k * interval strictly after t (as the run loop computes it). */
static double next_multiple(double t, double interval)
{
    return (floor(t / interval + 1e-9) + 1.0) * interval;
}

int main(int argc, char **argv)
{
    skein_cell_params p;
    skein_cell_observables o;
    run_times rt = {1, 0.1, 1}; /* the [run] defaults */
    double t_next_out, t_next_ck;
    long k = 0;
    skein_status st;
    skein_cell_params_default(&p);
    if (argc != 2 || read_config(argv[1], &p, &rt) != 0) {
        fprintf(stderr, "usage: %s CONFIG.ini (the keys of docs/examples/demo.ini)\n", argv[0]);
        return 2;
    }
    if ((st = skein_cell_init(&cell, &work, &p)) != SKEIN_OK) {
        fprintf(stderr, "init: %s (fault %d)\n", skein_status_str(st), cell.diag.fault);
        return 1;
    }
    t_next_out = rt.output_interval;
    t_next_ck = next_multiple(0.0, rt.checkpoint_interval);
    while (skein_cell_time(&cell) < rt.t_final) {
        double t_stop = fmin(rt.t_final, fmin(t_next_out, t_next_ck)), t;
        if ((st = skein_cell_step(&cell, &work, t_stop, NULL)) != SKEIN_OK) {
            fprintf(stderr, "step at t = %g: %s\n", skein_cell_time(&cell), skein_status_str(st));
            return 1;
        }
        t = skein_cell_time(&cell);
        if (t >= t_next_out - 1e-12 * fabs(t_next_out))
            t_next_out = (double)(++k + 1) * rt.output_interval;
        if (t >= t_next_ck - 1e-12 * fabs(t_next_ck))
            t_next_ck = next_multiple(t, rt.checkpoint_interval);
    }
    if (skein_cell_observe(&cell, &work, &o) != SKEIN_OK)
        return 1;
    printf("skein %s: t = %.17g after %ld steps, energy %.17g, omega %.17g %.17g %.17g\n",
           skein_build_info()->version, skein_cell_time(&cell), skein_cell_steps(&cell), o.energy, o.omega[0],
           o.omega[1], o.omega[2]);
    skein_cell_deinit(&cell);
    return 0;
}
