/* Active-carpet benchmark (make bench): for wall grids up to the preset's maximum, the time of
 * init (assembly + dense LU), of one flow solve for a given stress jump, of one Heun step
 * (chi = 0.2, with a nucleus), and the error of the l = 1 toroidal closed form (wall shear),
 * so speed and accuracy are read off the same table. Timing only: not a test. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "skein.h"
#include "skein_port.h"
#include <sys/resource.h>

static skein_carpet C;
static skein_carpet_work W;
static double *SYS; /* the dense LU, sized for each row's grid */
static double fx[SKEIN_MAX_CARPET_NODES], fy[SKEIN_MAX_CARPET_NODES], fz[SKEIN_MAX_CARPET_NODES];

static double secs(uint64_t a, uint64_t b) { return (double)(b - a) * 1e-9; }

/* CPU seconds of the process (all threads): the machine is shared, wall times are noisy */
static double cpu(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/* Argument: mfs (default) or bie (the nucleus then has the paper's 900 : 2700 share of the
 * nodes, 37 rings -> 21); step_cpu is the CPU time of one Heun step, the best of 3. */
int main(int argc, char **argv)
{
    const int bie = argc > 1 && argv[1][0] == 'b';
    int rings[11] = {12, 16, 20, 24, 28, 32, 37, 40, 52, 64, 74}, k, i, nn; /* 52+: large preset, bie only */
    skein_port_set_threads(0);
    printf("threads %d, preset max wall nodes %d, nucleus %d\n", skein_port_threads(), SKEIN_MAX_CARPET_NODES,
           SKEIN_MAX_NUCLEUS_NODES);
    printf("solver %s\n", bie ? "bie" : "mfs");
    printf("%6s %6s %6s %9s %10s %10s %10s %12s %10s %10s %9s\n", "rings", "wall", "nucl", "unknowns", "init_s", "solve_s",
           "step_s", "shear_err", "init_cpu", "step_cpu", "sys_MB");
    for (k = 0; k < 11; k++) {
        skein_carpet_params p;
        uint64_t t0, t1, t2, t3;
        double s, e = 0, m = 0, c0, c1, cstep = 0;
        if (2 * rings[k] * rings[k] > SKEIN_MAX_CARPET_NODES || (!bie && rings[k] > 40))
            break;
        skein_carpet_params_default(&p);
        p.wall_rings = rings[k];
        p.has_nucleus = 1;
        p.nucleus_radius = 0.3;
        p.solver = bie ? SKEIN_CARPET_SOLVER_BIE : SKEIN_CARPET_SOLVER_MFS;
        nn = bie ? (4 * rings[k] + 3) / 7 : rings[k] / 2;
        while (2 * nn * nn > SKEIN_MAX_NUCLEUS_NODES)
            nn--;
        p.nucleus_rings = nn;
        p.chi = 0.2;
        p.activity = 3.0;
        free(SYS);
        SYS = malloc(sizeof(double) * skein_carpet_system_doubles(&p));
        if (!SYS) {
            printf("out of memory at rings %d\n", rings[k]);
            return 1;
        }
        c0 = cpu();
        t0 = skein_port_clock_ns();
        if (skein_carpet_init(&C, &p, SYS, skein_carpet_system_doubles(&p), &W) != SKEIN_OK) {
            printf("init failed at rings %d\n", rings[k]);
            return 1;
        }
        t1 = skein_port_clock_ns();
        c1 = cpu();
        s = 1.0 - p.offset;
        for (i = 0; i < C.nw; i++) {
            fx[i] = -C.sy[i] / s;
            fy[i] = C.sx[i] / s;
            fz[i] = 0.0;
        }
        if (skein_carpet_solve_forcing(&C, &W, fx, fy, fz, NULL) != SKEIN_OK)
            return 1;
        t2 = skein_port_clock_ns();
        /* with the nucleus at the centre the l = 1 closed form does not apply: the error column
         * is measured without it below; here the timing */
        skein_carpet_set_polarity(&C, SKEIN_CARPET_INIT_NORMAL, 0.01, 1);
        skein_carpet_solve(&C, &W);
        t3 = skein_port_clock_ns();
        if (skein_carpet_step(&C, &W, 0.05) != SKEIN_OK)
            return 1;
        for (i = 0; i < 3; i++) {
            double a = cpu(), b;
            if (skein_carpet_step(&C, &W, 0.05) != SKEIN_OK)
                return 1;
            b = cpu() - a;
            cstep = i == 0 || b < cstep ? b : cstep;
        }
        {
            uint64_t t4 = skein_port_clock_ns();
            double step = secs(t3, t4);
            p.has_nucleus = 0;
            if (skein_carpet_init(&C, &p, SYS, skein_carpet_system_doubles(&p), &W) != SKEIN_OK || skein_carpet_solve_forcing(&C, &W, fx, fy, fz, NULL) != SKEIN_OK)
                return 1;
            for (i = 0; i < C.nw; i++) {
                double fac = pow(s, 3), ex = -fac * C.wy[i], ey = fac * C.wx[i];
                e = fmax(e, sqrt(pow(C.dux[i] - ex, 2) + pow(C.duy[i] - ey, 2) + C.duz[i] * C.duz[i]));
                m = fmax(m, sqrt(ex * ex + ey * ey));
            }
            printf("%6d %6d %6d %9d %10.3f %10.4f %10.4f %12.3e %10.3f %10.4f %9.1f\n", rings[k],
                   2 * rings[k] * rings[k], 2 * nn * nn, 3 * (2 * rings[k] * rings[k] + 2 * nn * nn), secs(t0, t1),
                   secs(t1, t2), step, e / m, c1 - c0, cstep, 8e-6 * (double)skein_carpet_system_doubles(&p));
        }
    }
    return 0;
}
