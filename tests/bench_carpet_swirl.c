/* Closed-form check of issue 15 for the carpet solver (make bench; not a test: the paper-size
 * rows need the oocyte preset and minutes of LU). The frozen swirl of tests/carpet_swirl.h
 * (R = 1, offset 0.1, nucleus c = 0.3, mu = tau = 1) on wall grids up to the paper's 37 rings:
 * the relative error of the l = 1 amplitude A(r) at r = 1.02 c (2% of c off the nucleus),
 * inside the carpet, between S and the wall and at 0.99 R (1% of R off the wall), and of the
 * nucleus torque; init and solve wall times; dq_* = the same with defect_quadrature = 1.
 * Argument: upsample (default 3). Data and the
 * command: docs/data/carpet_swirl_closed_form.txt. */
#include <stdio.h>
#include <stdlib.h>
#include "skein.h"
#include "skein_port.h"
#include "carpet_swirl.h"

#define NSHELL 6

static skein_carpet C;
static skein_carpet_work W;
static double FB[3 * SKEIN_MAX_CARPET_NODES];

/* Torque of the nucleus of the last solution (z component: the l = 1 forcing z x rhat). */
static double torque_z(void)
{
    skein_carpet_obs o;
    return skein_carpet_observe(&C, &W, &o) == SKEIN_OK ? o.nucleus_torque[2] : NAN;
}

int main(int argc, char **argv)
{
    const cs_exact e = cs_closed_form(1.0, 0.1, 0.3, 1.0, 1.0);
    const cs_exact e1 = cs_closed_form(1.0, 0.1, 0.3, 1.0, 8.0 / (3.0 * CS_PI)); /* smooth l = 1 forcing */
    const double rs[NSHELL] = {1.02 * 0.3, 0.45, 0.6, 0.75, 0.95, 0.99};
    int rings[] = {6, 8, 10, 12, 16, 20, 24, 28, 32, 37}, nr = (int)(sizeof rings / sizeof rings[0]), q, k;
    int upsample = argc > 1 ? atoi(argv[1]) : 3;
    int solver = argc > 2 && argv[2][0] == 'b' ? SKEIN_CARPET_SOLVER_BIE : SKEIN_CARPET_SOLVER_MFS;
    int rmax = argc > 3 ? atoi(argv[3]) : 99, rmin = argc > 4 ? atoi(argv[4]) : 0;
    /* swirl axis: z (issue 15: its defects off the grid poles) or x (on the grid poles) */
    const int ax = argc > 5 && argv[5][0] == 'x' ? 0 : 2;
    skein_port_set_threads(0);
    printf("# swirl_%c closed form: R %g, a %g, c %g, A1 %.15g, A2 %.15g, torque %.15g, upsample %d, solver %s, threads %d\n",
           "xyz"[ax], e.R, e.a, e.c, e.A1, e.A2, e.torque, upsample, solver ? "bie" : "mfs", skein_port_threads());
    printf("# %5s %6s %6s %10s", "rings", "wall", "nucl", "maxrelA");
    for (q = 0; q < NSHELL; q++)
        printf("  r=%-7.4f", rs[q]);
    printf(" %10s %8s %8s %10s %10s %10s", "torque", "init_s", "solve_s", "grid_l1", "corr_A", "corr_T");
    for (q = 0; q < NSHELL; q++)
        printf("  l1:%-7.4f", rs[q]);
    printf(" %10s %10s %10s %8s\n", "l1_torque", "dq_maxA", "dq_torque", "dq_sol_s");
    for (k = 0; k < nr; k++) {
        skein_carpet_params p;
        skein_carpet_obs o;
        double *sys, err[NSHELL], emax = 0.0;
        uint64_t t0, t1, t2;
        int nn = (4 * rings[k] + 3) / 7 < 4 ? 4 : (4 * rings[k] + 3) / 7; /* about the paper's 900 : 2700 */
        if (2 * rings[k] * rings[k] > SKEIN_MAX_CARPET_NODES || 2 * nn * nn > SKEIN_MAX_NUCLEUS_NODES)
            break;
        if (rings[k] > rmax || rings[k] < rmin)
            continue;
        cs_params(&p, rings[k], nn, 0.1, 0.3, upsample);
        p.solver = solver;
        if (ax == 0)
            p.initial = SKEIN_CARPET_INIT_SWIRL_X;
        sys = malloc(sizeof(double) * skein_carpet_system_doubles(&p));
        if (!sys)
            return 1;
        t0 = skein_port_clock_ns();
        if (skein_carpet_init(&C, &p, sys, skein_carpet_system_doubles(&p), &W) != SKEIN_OK)
            return 1;
        t1 = skein_port_clock_ns();
        if (skein_carpet_solve(&C, &W) != SKEIN_OK || skein_carpet_observe(&C, &W, &o) != SKEIN_OK)
            return 1;
        t2 = skein_port_clock_ns();
        for (q = 0; q < NSHELL; q++) {
            double num = 0.0, ex = cs_amplitude_exact(&e, rs[q]);
            if (cs_amplitude_about(&C, rs[q], ax, &num) != SKEIN_OK)
                return 1;
            err[q] = fabs(num - ex) / fabs(ex);
            emax = fmax(emax, err[q]);
        }
        printf("  %5d %6d %6d %10.3e", rings[k], C.nw, C.nn, emax);
        for (q = 0; q < NSHELL; q++)
            printf("  %9.3e", err[q]);
        printf(" %10.3e %8.1f %8.2f", fabs(o.nucleus_torque[ax] / e.torque - 1.0), (t1 - t0) * 1e-9,
               (t2 - t1) * 1e-9);
        {
            /* against the closed form of the discrete forcing's own l = 1 content, and the
             * smooth l = 1 forcing against its closed form: the solver's own error */
            const double g = cs_grid_content_about(&C, e.a, ax);
            double cmax = 0.0;
            for (q = 0; q < NSHELL; q++) {
                double num = 0.0;
                if (cs_amplitude_about(&C, rs[q], ax, &num) != SKEIN_OK)
                    return 1;
                cmax = fmax(cmax, fabs(num / (g * cs_amplitude_exact(&e, rs[q])) - 1.0));
            }
            printf(" %10.3e %10.3e %10.3e", g - 1.0, cmax, fabs(o.nucleus_torque[ax] / (g * e.torque) - 1.0));
            if (cs_solve_l1(&C, &W, FB) != SKEIN_OK)
                return 1;
            for (q = 0; q < NSHELL; q++) {
                double num = 0.0;
                if (cs_amplitude(&C, rs[q], &num) != SKEIN_OK)
                    return 1;
                printf("  %9.3e", fabs(num / cs_amplitude_exact(&e1, rs[q]) - 1.0));
            }
            printf(" %10.3e", fabs(torque_z() / e1.torque - 1.0));
        }
        {
            /* the same grid with defect_quadrature = 1 (the swirl's two defects corrected) */
            double dmax = 0.0;
            uint64_t t3, t4;
            skein_carpet_deinit(&C);
            p.defect_quadrature = 1;
            if (skein_carpet_init(&C, &p, sys, skein_carpet_system_doubles(&p), &W) != SKEIN_OK)
                return 1;
            t3 = skein_port_clock_ns();
            if (skein_carpet_solve(&C, &W) != SKEIN_OK || skein_carpet_observe(&C, &W, &o) != SKEIN_OK)
                return 1;
            t4 = skein_port_clock_ns();
            for (q = 0; q < NSHELL; q++) {
                double num = 0.0;
                if (cs_amplitude_about(&C, rs[q], ax, &num) != SKEIN_OK)
                    return 1;
                dmax = fmax(dmax, fabs(num / cs_amplitude_exact(&e, rs[q]) - 1.0));
            }
            printf(" %10.3e %10.3e %8.2f\n", dmax, fabs(o.nucleus_torque[ax] / e.torque - 1.0), (t4 - t3) * 1e-9);
        }
        fflush(stdout);
        skein_carpet_deinit(&C);
        free(sys);
    }
    return 0;
}
