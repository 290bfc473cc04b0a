/* Embedding skein: params_default -> init (caller's static storage) -> step -> observe -> deinit.
 *   cc embed.c $(pkg-config --cflags --libs skein)
 * One motor-loaded fiber in free space, its flow sampled around it and fitted by a rotation. */
#include <math.h>
#include <stdio.h>
#include "skein.h"

static skein_sim sim;            /* state: caller-owned, static storage */
static skein_sim_work work;      /* scratch */

int main(void)
{
    skein_sim_params p;
    skein_rigid_fit fit;
    double anchor[3] = {0, 0, 0}, dir[3] = {0, 0, 1}, e[3] = {1, 0, 0}, c[3] = {0, 0, 0.5};
    double x[8], y[8], z[8], ux[8], uy[8], uz[8];
    int k;
    skein_sim_params_default(&p);
    p.fiber.nodes = 16;
    p.fiber.motor_force = 0.1;     /* sigma L^3 / E = 40 */
    p.stepper.length_tol = 1e-3;   /* the [run] default; the 0.05 L bend below starts at ~1e-3 */
    if (skein_sim_init(&sim, &work, &p, 1, anchor, dir, NULL, NULL, 0, NULL, 0.01) != SKEIN_OK ||
        skein_fiber_add_mode(&sim.set.fiber[0], &sim.set.disc, 1, 0.05, e) != SKEIN_OK)
        return 1;
    for (k = 0; k < 20; k++)
        if (skein_sim_step(&sim, &work, 1e9, NULL) != SKEIN_OK)
            return 1;
    for (k = 0; k < 8; k++) {    /* a ring of points around the fiber */
        x[k] = cos(0.785398 * k);
        y[k] = sin(0.785398 * k);
        z[k] = 0.5 + 0.1 * (k % 2);
    }
    if (skein_sim_flow(&sim, 8, x, y, z, ux, uy, uz) != SKEIN_OK ||
        skein_flow_rigid_fit(8, x, y, z, NULL, ux, uy, uz, c, &fit) != SKEIN_OK)
        return 1;
    printf("skein %s: t = %g after %ld steps, energy %.6g, omega (%.3g %.3g %.3g)\n",
           skein_build_info()->version, sim.set.t, sim.set.steps, skein_fiber_set_energy(&sim.set),
           fit.omega[0], fit.omega[1], fit.omega[2]);
    skein_sim_deinit(&sim);
    return 0;
}
