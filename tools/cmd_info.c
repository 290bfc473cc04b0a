/* skein info: what this binary was built for. */
#include <stdio.h>
#include "skein.h"
#include "skein_tools.h"
#include "skein_footprint.h"

int skein_cmd_info(int argc, char **argv)
{
    const skein_build_info_t *b = skein_build_info();
    const skein_tool_footprint *f;
    double total = 0;
    (void)argv;
    if (argc > 1) {
        fprintf(stderr, "skein info: takes no arguments\n");
        return SKEIN_EXIT_USAGE;
    }
    printf("skein %s\n", b->version);
    printf("preset                 %s\n", b->preset);
    printf("port                   %s\n", b->port);
    printf("dense algebra          %s\n", b->linalg);
    printf("fp contraction (FMA)   %s\n", b->fp_contract ? "on" : "off");
    printf("compile-time sizes:\n");
    printf("  SKEIN_MAX_FIBERS       %ld\n", b->max_fibers);
    printf("  SKEIN_FIBER_NODES      %ld\n", b->fiber_nodes);
    printf("  SKEIN_MAX_WALL_NODES   %ld\n", b->max_wall_nodes);
    printf("  SKEIN_MAX_POINT_FORCES %ld\n", b->max_point_forces);
    printf("  SKEIN_GMRES_RESTART    %ld\n", b->gmres_restart);
    printf("  SKEIN_MAX_THREADS      %ld\n", b->max_threads);
    for (f = skein_tool_extra_sizes; f->name; f++)
        printf("  %-22s %ld\n", f->name, (long)f->bytes);
    printf("memory footprint of the caller-owned objects (bytes, MiB):\n");
    for (f = skein_tool_footprints; f->name; f++) {
        printf("  %-28s %14lu  %10.1f%s%s%s\n", f->name, (unsigned long)f->bytes, f->bytes / 1048576.0,
               f->in ? "  (part of " : "", f->in ? f->in : "", f->in ? ")" : "");
        if (!f->in)
            total += (double)f->bytes;
    }
    printf("  %-28s %14.0f  %10.1f  (each object once; parts are inside their holder)\n", "total", total,
           total / 1048576.0);
    {
        /* buffers sized by the run, not the build: the carpet's dense LU */
        const double paper = 8.0 * (double)SKEIN_CARPET_SYSTEM_DOUBLES(2738, 882);
        const double full = 8.0 * (double)SKEIN_CARPET_SYSTEM_MAX;
        printf("per-run buffers (allocated for the run's counts, not in the total):\n");
        printf("  %-28s (3 (Nw + Nn))^2 doubles: %.1f MiB at 2738 + 882 nodes, %.1f MiB at this build's maximum\n",
               "carpet dense system", paper / 1048576.0, full / 1048576.0);
    }
    printf("(static sizes for the compile-time maxima; the pages a run touches scale with its\n"
           " actual counts: 800 fibers x 32 nodes in a 2048-node wall peak at ~137 MB)\n");
    return SKEIN_EXIT_OK;
}
