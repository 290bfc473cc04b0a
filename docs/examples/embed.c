/* Embedding skein: the cell model that `skein run` runs, through the kernel API alone:
 * params_default -> init (caller's static storage) -> step -> observe -> deinit.
 *   cc embed.c $(pkg-config --cflags --libs skein)
 * The case is docs/examples/demo.ini with t_final = 30 (its keys set below; every other key
 * is at its default, which is the kernel's default): 400 motor-loaded fibers clamped in a
 * no-slip sphere buckle and start the cytoplasm rotating. It steps exactly as the run loop
 * does (never past an output time, here every 10) and prints energy and Omega with %.17g:
 * the same digits as the last row of `skein run`'s series.csv (tests/cli_install.sh). */
#include <stdio.h>
#include "skein.h"

static skein_cell cell;          /* state and geometry: caller-owned, static storage */
static skein_cell_work work;     /* scratch */

int main(void)
{
    skein_cell_params p;
    skein_cell_observables o;
    const double output_interval = 10, t_final = 30;
    int k;
    skein_status st;
    skein_cell_params_default(&p);
    /* [run] */
    p.dt = 0.05;
    p.sim.stepper.dt_max = 2;
    p.sim.stepper.length_tol = 1e-3;
    p.sim.gmres_tol = 1e-6;
    p.seed = 1;
    /* [fluid] */
    p.sim.fiber.viscosity = 1;
    /* [periphery] */
    p.shape = SKEIN_CELL_SHAPE_SPHERE;
    p.radius = 3;
    p.wall_nodes = 1200;
    /* [fibers] */
    p.count = 400;
    p.sim.fiber.length = 1;
    p.sim.fiber.nodes = 16;
    p.sim.fiber.bending_rigidity = 2.5e-3;
    p.sim.fiber.radius = 0.0125;
    p.sim.fiber.motor_force = 0.05;
    p.perturbation = 1e-3;
    p.placement = SKEIN_CELL_PLACE_FIBONACCI;
    if ((st = skein_cell_init(&cell, &work, &p)) != SKEIN_OK) {
        fprintf(stderr, "init: %s (fault %d)\n", skein_status_str(st), cell.diag.fault);
        return 1;
    }
    for (k = 1; (double)k * output_interval <= t_final; k++) {
        double t_stop = (double)k * output_interval;
        while (skein_cell_time(&cell) < t_stop)
            if ((st = skein_cell_step(&cell, &work, t_stop, NULL)) != SKEIN_OK) {
                fprintf(stderr, "step at t = %g: %s\n", skein_cell_time(&cell), skein_status_str(st));
                return 1;
            }
    }
    if (skein_cell_observe(&cell, &work, &o) != SKEIN_OK)
        return 1;
    printf("skein %s: t = %g after %ld steps, energy %.17g, omega %.17g %.17g %.17g\n",
           skein_build_info()->version, skein_cell_time(&cell), skein_cell_steps(&cell), o.energy, o.omega[0],
           o.omega[1], o.omega[2]);
    skein_cell_deinit(&cell);
    return 0;
}
