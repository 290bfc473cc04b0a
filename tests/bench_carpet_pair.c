/* The coupled-bodies boundary integral (solver = bie with the nucleus off the axis;
 * core/carpet/carpet_bie.c) against the joint per-mode solve and the displaced Stokeslets
 * (make bench runs the step mode below at 37 + 21 rings, 2 threads, bie_inner 0.01; not a
 * test). Usage:
 *   bench_carpet_pair onaxis RINGS NRINGS [NEAR]  coupled path forced on an on-axis nucleus vs the joint
 *                                              LU (NEAR: params.bie_near)
 *   bench_carpet_pair offaxis R1,R2,.. SOLVER [SAVE LOAD XC ZC]  (bie|mfs) a panel-A cell at several
 *       wall rings (SAVE/LOAD: a file for the finest result, - for none; XC ZC: nucleus centre)
 *   bench_carpet_pair step RINGS NRINGS STEPS [THREADS [INNER [SAVE LOAD]]]   Figure 6 A's params: init,
 *       Heun steps, wall and CPU times (INNER > 0: again with bie_inner = INNER, and the polarity's
 *       difference; SAVE/LOAD: a file (- for none) for the polarity and wall shear after the steps)
 * Cell: prolate 1.5 x 1 x 1, offset 0.2, nucleus r 0.35 at (0.6, 0, 0.22) (Figure 6 panel A's
 * geometry; on axis: at (0.5, 0, 0)); smooth forcing fbar = (0.3 + y z, x - 0.5 z, x y) at the
 * tips and a rigid nucleus motion. Prints the wall shear on a fixed 17 x 34 wall grid, the
 * flow at 60 points (20 at 2% of r off the nucleus, 20 at 1% off the wall, 20 in the bulk),
 * the nucleus force and torque. Data and commands: docs/data/carpet_bie_pair.txt. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/resource.h>
#include "skein.h"
#include "skein_port.h"

#define NG (17 * 34)
#define NP 60

static skein_carpet C;
static skein_carpet_work W;
static double fx[SKEIN_MAX_CARPET_NODES], fy[SKEIN_MAX_CARPET_NODES], fz[SKEIN_MAX_CARPET_NODES];
static double gx[NG], gy[NG], gz[NG], gnx[NG], gny[NG], gnz[NG];
static double px[NP], py[NP], pz[NP];
static const double motion[6] = {0.05, -0.1, 0.08, 0.2, -0.1, 0.15};

typedef struct result {
    double sh[3][NG], u[3][NP], ft[6], slip;
    int iters;
    double res, t_init, t_solve;
} result;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void points(double xc, double yc, double zc, double r)
{
    int i;
    for (i = 0; i < NP; i++) {
        const double a = 2.0 * 3.14159265358979 * (i % 20) / 20.0, th = 0.3 + 2.5 * (i % 20) / 19.0;
        const double dx = cos(th), dy = sin(th) * cos(a), dz = sin(th) * sin(a);
        if (i < 20) {
            px[i] = xc + 1.02 * r * dx;
            py[i] = yc + 1.02 * r * dy;
            pz[i] = zc + 1.02 * r * dz;
        } else if (i < 40) {
            const double t = 1.0 / sqrt(dx * dx / 2.25 + dy * dy + dz * dz);
            double nx = -dx * t / 2.25, ny = -dy * t, nz = -dz * t, nn = sqrt(nx * nx + ny * ny + nz * nz);
            px[i] = dx * t + 0.01 * nx / nn;
            py[i] = dy * t + 0.01 * ny / nn;
            pz[i] = dz * t + 0.01 * nz / nn;
        } else {
            px[i] = -0.9 + 0.06 * (i - 40);
            py[i] = -0.3 * dy;
            pz[i] = -0.3 * dz;
        }
    }
}

static double cen[3] = {0.6, 0.0, 0.22};

static void params(skein_carpet_params *p, int solver, int rings, int nrings, int offaxis)
{
    skein_carpet_params_default(p);
    p->solver = solver;
    p->shape = SKEIN_CARPET_SPHEROID;
    p->axes[0] = 1.5;
    p->axes[1] = p->axes[2] = 1.0;
    p->offset = 0.2;
    p->wall_rings = rings;
    p->has_nucleus = 1;
    p->nucleus_center[0] = offaxis ? cen[0] : 0.5;
    p->nucleus_center[2] = offaxis ? cen[2] : 0.0;
    p->nucleus_radius = 0.35;
    p->nucleus_rings = nrings;
}

static int run(const skein_carpet_params *p, result *r)
{
    skein_carpet_obs o;
    size_t n = skein_carpet_system_doubles(p);
    double *sys = malloc(sizeof(double) * n), t0;
    static double ux[NG], uy[NG], uz[NG];
    int i;
    if (!sys)
        return 1;
    t0 = now();
    if (skein_carpet_init(&C, p, sys, n, &W) != SKEIN_OK)
        return 2;
    r->t_init = now() - t0;
    for (i = 0; i < C.nw; i++) {
        fx[i] = 0.3 + C.sy[i] * C.sz[i];
        fy[i] = C.sx[i] - 0.5 * C.sz[i];
        fz[i] = C.sx[i] * C.sy[i];
    }
    t0 = now();
    if (skein_carpet_solve_forcing(&C, &W, fx, fy, fz, motion) != SKEIN_OK)
        return 3;
    r->t_solve = now() - t0;
    r->iters = C.bgm_iters;
    r->res = C.bgm_res;
    if (skein_carpet_wall_shear(&C, NG, gx, gy, gz, gnx, gny, gnz, r->sh[0], r->sh[1], r->sh[2]) != SKEIN_OK ||
        skein_carpet_velocity(&C, NP, px, py, pz, r->u[0], r->u[1], r->u[2]) != SKEIN_OK ||
        skein_carpet_observe(&C, &W, &o) != SKEIN_OK)
        return 4;
    if (skein_carpet_velocity(&C, NG, gx, gy, gz, ux, uy, uz) != SKEIN_OK)
        return 5;
    r->slip = 0.0;
    for (i = 0; i < NG; i++)
        r->slip = fmax(r->slip, sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i]));
    for (i = 0; i < 3; i++) {
        r->ft[i] = o.nucleus_force[i];
        r->ft[3 + i] = o.nucleus_torque[i];
    }
    skein_carpet_deinit(&C);
    free(sys);
    return 0;
}

static double maxdiff(const double (*a)[NP], const double (*b)[NP], int lo, int hi)
{
    double d = 0.0, s = 0.0;
    int i;
    for (i = lo; i < hi; i++) {
        d = fmax(d, sqrt(pow(a[0][i] - b[0][i], 2) + pow(a[1][i] - b[1][i], 2) + pow(a[2][i] - b[2][i], 2)));
        s = fmax(s, sqrt(b[0][i] * b[0][i] + b[1][i] * b[1][i] + b[2][i] * b[2][i]));
    }
    return d / s;
}

static double shdiff(const result *a, const result *b)
{
    double d = 0.0, s = 0.0;
    int i;
    for (i = 0; i < NG; i++) {
        d = fmax(d, sqrt(pow(a->sh[0][i] - b->sh[0][i], 2) + pow(a->sh[1][i] - b->sh[1][i], 2) +
                         pow(a->sh[2][i] - b->sh[2][i], 2)));
        s = fmax(s, sqrt(b->sh[0][i] * b->sh[0][i] + b->sh[1][i] * b->sh[1][i] + b->sh[2][i] * b->sh[2][i]));
    }
    return d / s;
}

/* CPU seconds of the process (user + system, every thread). */
static double cpu_now(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec + 1e-6 * ru.ru_stime.tv_usec;
}

static double ftdiff(const result *a, const result *b)
{
    double d = 0.0, s = 0.0;
    int i;
    for (i = 0; i < 6; i++) {
        d = fmax(d, fabs(a->ft[i] - b->ft[i]));
        s = fmax(s, fabs(b->ft[i]));
    }
    return d / s;
}

static void compare(const char *label, const result *a, const result *b)
{
    printf("  %-14s %10.3e %10.3e %10.3e %10.3e %10.3e\n", label, shdiff(a, b), maxdiff(a->u, b->u, 0, 20),
           maxdiff(a->u, b->u, 20, 40), maxdiff(a->u, b->u, 40, 60), ftdiff(a, b));
}

/* Wall time per trace region (the pair path's precond and nucleus -> wall parts). */
#define NREG 16
static const char *reg_name[NREG];
static double reg_t0[NREG], reg_sum[NREG];
static int nreg;

static void trace(void *user, const char *region, int phase, double work)
{
    int k;
    (void)user;
    (void)work;
    /* only the solver's own regions: they open and close on the calling thread, while the
       kernels' regions (stokeslet, ...) nest on the workers and would mix their clocks */
    if (phase == 2 || strncmp(region, "carpet_bie", 10) != 0)
        return;
    for (k = 0; k < nreg && strcmp(reg_name[k], region); k++)
        ;
    if (k == nreg) {
        if (nreg == NREG)
            return;
        reg_name[nreg++] = region;
    }
    if (phase == 1)
        reg_t0[k] = now();
    else
        reg_sum[k] += now() - reg_t0[k];
}

#define NRMAX 12
static result R[NRMAX], R2;

int main(int argc, char **argv)
{
    const double ax[3] = {1.5, 1.0, 1.0};
    skein_carpet_params p;
    int rc;
    /* make bench runs it without arguments: the step cost at the paper's 2738 + 882 nodes,
       2 threads, then with bie_inner = 0.01 (the 1 s per step bar) */
    static char *dflt[] = {"bench_carpet_pair", "step", "37", "21", "2", "2", "0.01", NULL};
    if (argc < 2) {
        argc = 7;
        argv = dflt;
    }
    skein_port_set_threads(0);
    if (skein_quad_ring_ellipsoid(ax, NULL, 17, 34, -1.0, gx, gy, gz, gnx, gny, gnz, NULL, NULL, NULL) != SKEIN_OK)
        return 1;
    if (!strcmp(argv[1], "onaxis") && argc >= 4) {
        const int rings = atoi(argv[2]), nr = atoi(argv[3]);
        points(0.5, 0.0, 0.0, 0.35);
        params(&p, SKEIN_CARPET_SOLVER_BIE, rings, nr, 0);
        if ((rc = run(&p, &R[0])) != 0)
            return 10 + rc;
        p.bie_coupled = 1;
        p.bie_near = argc >= 5 ? atof(argv[4]) : 0.0;
        if ((rc = run(&p, &R[1])) != 0)
            return 20 + rc;
        printf("# on-axis nucleus, rings %d + %d, bie_near %g: coupled GMRES path vs joint per-mode LU (relative)\n",
               rings, nr, p.bie_near);
        printf("# gmres iterations %d, residual %.2e; solve joint %.3f s, coupled %.3f s; init %.3f / %.3f s\n",
               R[1].iters, R[1].res, R[0].t_solve, R[1].t_solve, R[0].t_init, R[1].t_init);
        printf("  %-14s %10s %10s %10s %10s %10s\n", "", "wall_shear", "u_nucl2%", "u_wall1%", "u_bulk", "force_torq");
        compare("coupled-joint", &R[1], &R[0]);
        return 0;
    }
    if (!strcmp(argv[1], "step") && argc >= 5) {
        /* Figure 6 A's run: its params (chi 0.2, activity 4, swirl_x, dt 0.1) at these rings,
         * init, one solve, then STEPS Heun steps, with the time per region */
        const int rings = atoi(argv[2]), nr = atoi(argv[3]), steps = atoi(argv[4]);
        static double p0[3][SKEIN_MAX_CARPET_NODES], p0s[3][SKEIN_MAX_CARPET_NODES];
        skein_carpet_obs o;
        size_t n;
        double *sys, t0, t1, inner = argc >= 7 ? atof(argv[6]) : 0.0, dp = 0.0, tsum[2] = {0.0, 0.0};
        double csum[2] = {0.0, 0.0};
        long it0, its[2] = {0, 0};
        int k, pass, i;
        params(&p, SKEIN_CARPET_SOLVER_BIE, rings, nr, 1);
        p.offset = 0.2;
        p.density = 1.0;
        p.activity = 4.0;
        p.restoring = 1.0;
        p.chi = 0.2;
        p.dt = 0.1;
        p.initial = SKEIN_CARPET_INIT_SWIRL_X;
        if (argc >= 6)
            skein_port_set_threads(atoi(argv[5]));
        n = skein_carpet_system_doubles(&p);
        sys = malloc(sizeof(double) * n);
        /* pass 0: every solve to the GMRES tolerance; pass 1 (INNER > 0): bie_inner = INNER */
        for (pass = 0; pass < (inner > 0 ? 2 : 1); pass++) {
            p.bie_inner = pass ? inner : 0.0;
            t0 = now();
            if (!sys || skein_carpet_init(&C, &p, sys, n, &W) != SKEIN_OK)
                return 2;
            t1 = now();
            printf("# panel-A params, rings %d + %d, %d threads, bie_inner %g: system %.1f MB, init %.2f s\n", rings,
                   nr, skein_port_threads(), p.bie_inner, 8e-6 * (double)n, t1 - t0);
            if (skein_carpet_observe(&C, &W, &o) != SKEIN_OK)
                return 3;
            printf("# first solve (chi fixed point %d its): %.3f s, GMRES %ld its\n", o.fixed_point_iters,
                   now() - t1, C.bgm_total);
            if (pass == 0)
                skein_port_set_trace(trace, NULL);
            for (k = 0; k < steps; k++) {
                double c0, c1;
                it0 = C.bgm_total;
                t0 = now();
                c0 = cpu_now();
                if (skein_carpet_step(&C, &W, 0.1) != SKEIN_OK)
                    return 4;
                t1 = now() - t0;
                c1 = cpu_now() - c0;
                printf("  step %d: %.3f s (CPU %.3f s), chi fixed point %d its (last solve), GMRES %ld its\n", k + 1,
                       t1, c1, C.fp_iters, C.bgm_total - it0);
                tsum[pass] += t1;
                csum[pass] += c1;
                its[pass] += C.bgm_total - it0;
                fflush(stdout);
            }
            skein_port_set_trace(NULL, NULL);
            if (pass == 0)
                for (k = 0; k < nreg; k++)
                    printf("  region %-28s %8.3f s over %d steps\n", reg_name[k], reg_sum[k], steps);
            for (i = 0; i < C.nw; i++) {
                if (pass == 0) {
                    p0[0][i] = C.px[i];
                    p0[1][i] = C.py[i];
                    p0[2][i] = C.pz[i];
                    p0s[0][i] = C.dux[i];
                    p0s[1][i] = C.duy[i];
                    p0s[2][i] = C.duz[i];
                } else
                    dp = fmax(dp, sqrt(pow(C.px[i] - p0[0][i], 2) + pow(C.py[i] - p0[1][i], 2) +
                                       pow(C.pz[i] - p0[2][i], 2)));
            }
        }
        /* SAVE / LOAD (args 7, 8; - for none): the polarity and wall shear after pass 0's
           steps, to compare two builds */
        if (argc >= 8 && strcmp(argv[7], "-")) {
            FILE *fp = fopen(argv[7], "wb");
            if (!fp || fwrite(p0, sizeof p0, 1, fp) != 1 || fwrite(p0s, sizeof p0s, 1, fp) != 1)
                return 5;
            fclose(fp);
        }
        if (argc >= 9 && strcmp(argv[8], "-")) {
            static double q[3][SKEIN_MAX_CARPET_NODES], q0s[3][SKEIN_MAX_CARPET_NODES];
            FILE *fp = fopen(argv[8], "rb");
            double dpl = 0.0, dsh = 0.0, smax = 0.0;
            if (!fp || fread(q, sizeof q, 1, fp) != 1 || fread(q0s, sizeof q0s, 1, fp) != 1)
                return 6;
            fclose(fp);
            for (i = 0; i < C.nw; i++) {
                dpl = fmax(dpl, sqrt(pow(p0[0][i] - q[0][i], 2) + pow(p0[1][i] - q[1][i], 2) + pow(p0[2][i] - q[2][i], 2)));
                dsh = fmax(dsh, sqrt(pow(p0s[0][i] - q0s[0][i], 2) + pow(p0s[1][i] - q0s[1][i], 2) +
                                     pow(p0s[2][i] - q0s[2][i], 2)));
                smax = fmax(smax, sqrt(pow(q0s[0][i], 2) + pow(q0s[1][i], 2) + pow(q0s[2][i], 2)));
            }
            printf("# against %s after %d steps: max |P - P_saved| %.2e, max |du - du_saved| / max |du| %.2e\n",
                   argv[8], steps, dpl, dsh / smax);
        }
        printf("# mean per step: %.3f s (CPU %.3f s), %.1f GMRES its", tsum[0] / steps, csum[0] / steps,
               (double)its[0] / steps);
        if (inner > 0)
            printf("; bie_inner %g: %.3f s (CPU %.3f s), %.1f its; max |P - P_exact| after %d steps %.2e", inner,
                   tsum[1] / steps, csum[1] / steps, (double)its[1] / steps, steps, dp);
        printf("\n");
        return 0;
    }
    if (!strcmp(argv[1], "offaxis") && argc >= 4) {
        int rings[NRMAX], nr = 0, k, solver = strcmp(argv[3], "mfs") ? SKEIN_CARPET_SOLVER_BIE : SKEIN_CARPET_SOLVER_MFS;
        char *s = argv[2];
        if (argc >= 8) { /* another nucleus centre (x, z) */
            cen[0] = atof(argv[6]);
            cen[2] = atof(argv[7]);
        }
        while (*s && nr < NRMAX) {
            rings[nr++] = (int)strtol(s, &s, 10);
            if (*s == ',')
                s++;
        }
        points(cen[0], 0.0, cen[2], 0.35);
        printf("# panel-A cell (prolate 1.5x1x1, offset 0.2, nucleus 0.35 at (%g, 0, %g)), solver %s\n", cen[0], cen[2],
               argv[3]);
        printf("# %5s %5s %8s %6s %9s %9s %10s %12s %12s %12s %12s %12s %12s\n", "rings", "nucl", "init_s", "iters",
               "solve_s", "gm_res", "slip/u", "Fx", "Fy", "Fz", "Tx", "Ty", "Tz");
        for (k = 0; k < nr; k++) {
            params(&p, solver, rings[k], (rings[k] * 21 + 18) / 37, 1);
            if ((rc = run(&p, &R[k])) != 0) {
                printf("# rings %d: error %d\n", rings[k], rc);
                return 10 + rc;
            }
            printf("  %5d %5d %8.2f %6d %9.3f %9.2e %10.3e %12.5e %12.5e %12.5e %12.5e %12.5e %12.5e\n", rings[k],
                   p.nucleus_rings, R[k].t_init, R[k].iters, R[k].t_solve, R[k].res,
                   R[k].slip / 1.0, R[k].ft[0], R[k].ft[1], R[k].ft[2], R[k].ft[3], R[k].ft[4], R[k].ft[5]);
            fflush(stdout);
        }
        printf("# against the finest (rings %d), relative to the max of each quantity:\n", rings[nr - 1]);
        printf("  %-14s %10s %10s %10s %10s %10s\n", "rings", "wall_shear", "u_nucl2%", "u_wall1%", "u_bulk", "force_torq");
        for (k = 0; k < nr - 1; k++) {
            char lab[32];
            snprintf(lab, sizeof lab, "%d", rings[k]);
            compare(lab, &R[k], &R[nr - 1]);
        }
        {   /* the finest run's numbers for a cross-solver comparison */
            FILE *f = argc >= 5 && strcmp(argv[4], "-") ? fopen(argv[4], "wb") : NULL;
            if (f) {
                fwrite(&R[nr - 1], sizeof R[0], 1, f);
                fclose(f);
            }
            if (argc >= 6 && strcmp(argv[5], "-") && (f = fopen(argv[5], "rb")) != NULL) {
                if (fread(&R2, sizeof R2, 1, f) == 1) {
                    printf("# finest of this run against the saved run %s:\n", argv[5]);
                    for (k = 0; k < nr; k++) {
                        char lab[32];
                        snprintf(lab, sizeof lab, "%d vs saved", rings[k]);
                        compare(lab, &R[k], &R2);
                    }
                }
                fclose(f);
            }
        }
        return 0;
    }
    return 1;
}
