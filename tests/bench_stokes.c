/* make bench: Stokes kernel throughput (1 thread and all cores, next to the scalar
 * reference measured in the same run) and wall solver setup/solve time and memory for the
 * axisymmetric direct solver at 2000 and 6000 nodes next to the dense LU at 2000 nodes. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "skein.h"
#include "skein_port.h"

#define NS 8192

static double sx[NS], sy[NS], sz[NS], fx[NS], fy[NS], fz[NS], nx[NS], ny[NS], nz[NS];
static double ux[NS], uy[NS], uz[NS];

static double now(void)
{
    return (double)skein_port_clock_ns() * 1e-9;
}

static unsigned long seed = 1;
static double urand(void)
{
    seed = seed * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(seed >> 11) / 9007199254740992.0 - 0.5;
}

typedef skein_status (*kern_fn)(size_t nt);

static skein_status k_stokeslet(size_t nt)
{
    return skein_stokeslet_sum(nt, sx, sy, sz, NS, sx, sy, sz, fx, fy, fz, 1.0, ux, uy, uz);
}
static skein_status k_stokeslet_ref(size_t nt)
{
    return skein_stokeslet_sum_ref(nt, sx, sy, sz, NS, sx, sy, sz, fx, fy, fz, 1.0, ux, uy, uz);
}
static skein_status k_stresslet(size_t nt)
{
    return skein_stresslet_sum(nt, sx, sy, sz, NS, sx, sy, sz, fx, fy, fz, nx, ny, nz, NULL, NULL,
                               NULL, ux, uy, uz);
}
static skein_status k_stresslet_ref(size_t nt)
{
    return skein_stresslet_sum_ref(nt, sx, sy, sz, NS, sx, sy, sz, fx, fy, fz, nx, ny, nz, NULL,
                                   NULL, NULL, ux, uy, uz);
}

/* interactions per second: repeat for >= 0.3 s, best of the repeats */
static double rate(kern_fn f, size_t nt)
{
    double best = 0, t0 = now();
    int reps = 0;
    while (now() - t0 < 0.3 || reps < 2) {
        double a = now(), dt;
        if (f(nt) != SKEIN_OK)
            return 0;
        dt = now() - a;
        if (dt > 0 && (double)nt * NS / dt > best)
            best = (double)nt * NS / dt;
        reps++;
    }
    return best;
}

static void kernels(void)
{
    int i, all;
    double s1, sa, r1, t1, ta, tr;
    for (i = 0; i < NS; i++) {
        sx[i] = urand(); sy[i] = urand(); sz[i] = urand();
        fx[i] = urand(); fy[i] = urand(); fz[i] = urand();
        nx[i] = urand(); ny[i] = urand(); nz[i] = urand();
    }
    skein_port_set_threads(1);
    s1 = rate(k_stokeslet, NS);
    r1 = rate(k_stokeslet_ref, NS / 8);
    t1 = rate(k_stresslet, NS);
    tr = rate(k_stresslet_ref, NS / 8);
    skein_port_set_threads(0);
    all = skein_port_threads();
    sa = rate(k_stokeslet, NS);
    ta = rate(k_stresslet, NS);
    printf("kernel throughput (%d sources; interactions/s)\n", NS);
    printf("  %-10s %12s %12s %12s %14s\n", "kernel", "1 thread", "ref 1 thr", "ratio", "all cores");
    printf("  %-10s %12.3e %12.3e %12.1fx %10.3e (%d)\n", "stokeslet", s1, r1, s1 / r1, sa, all);
    printf("  %-10s %12.3e %12.3e %12.1fx %10.3e (%d)\n", "stresslet", t1, tr, t1 / tr, ta, all);
    printf("  target: >= 1.5e9 Stokeslet interactions/s on one core: %s\n",
           s1 >= 1.5e9 ? "met" : "NOT met");
}

static void wall_case(const char *label, long nodes, int method)
{
    static skein_wall_geom g;
    static skein_wall_work w;
    skein_wall_solver *s = malloc(sizeof *s);
    skein_wall_dense *d = method == SKEIN_WALL_DENSE ? malloc(sizeof *d) : NULL;
    double *q = malloc(6 * SKEIN_MAX_WALL_NODES * sizeof *q);
    double t0, tset, tsol, err = 0;
    int nr, na;
    skein_status st;
    skein_point_force pf;
    if (!s || !q || (method == SKEIN_WALL_DENSE && !d)) {
        printf("  %-26s out of memory\n", label);
        free(s); free(d); free(q);
        return;
    }
    if (skein_wall_ring_grid(nodes, &nr, &na) != SKEIN_OK ||
        skein_wall_geom_sphere(&g, 5.0, nr, na) != SKEIN_OK) {
        printf("  %-26s grid of %ld nodes does not fit this build\n", label, nodes);
        free(s); free(d); free(q);
        return;
    }
    if (method == SKEIN_WALL_DENSE && g.n > SKEIN_MAX_DENSE_WALL_NODES) {
        printf("  %-26s %zu nodes above SKEIN_MAX_DENSE_WALL_NODES\n", label, g.n);
        free(s); free(d); free(q);
        return;
    }
    t0 = now();
    st = skein_wall_setup(s, &g, method, d, &w);
    tset = now() - t0;
    memset(&pf, 0, sizeof pf);
    pf.force[0] = 1.0;
    pf.t_end = HUGE_VAL;
    memset(q, 0, 6 * g.n * sizeof *q);
    skein_point_force_velocity(1, &pf, 0.0, 1.0, g.n, g.x, g.y, g.z, q + 3 * g.n, q + 4 * g.n, q + 5 * g.n);
    t0 = now();
    if (st == SKEIN_OK)
        st = skein_wall_solve(s, q + 3 * g.n, q + 4 * g.n, q + 5 * g.n, q, q + g.n, q + 2 * g.n, &w);
    tsol = now() - t0;
    /* Oseen check at r = 2.5 on the x axis */
    if (st == SKEIN_OK) {
        double x = 2.5, y = 0, z = 0, u0 = 0, u1 = 0, u2 = 0, a = 5.0, ex;
        skein_point_force_velocity(1, &pf, 0.0, 1.0, 1, &x, &y, &z, &u0, &u1, &u2);
        skein_wall_velocity(&g, q, q + g.n, q + 2 * g.n, 1, &x, &y, &z, &u0, &u1, &u2);
        ex = (1 / x + 1 / x - 3 / a + (2 * x * x - x * x) / (a * a * a)) / (8 * 3.14159265358979323846);
        err = fabs(u0 - ex) / ex;
    }
    if (st == SKEIN_OK && method == SKEIN_WALL_AXI && g.n > 4000) {
        /* the wall's field at 20000 targets inside vs the bare stresslet sum */
        enum { NTG = 20000 };
        double *t = malloc(6 * NTG * sizeof *t), tv, tk;
        size_t j;
        if (t) {
            for (j = 0; j < NTG; j++) {
                t[j] = 8 * urand(); t[NTG + j] = 8 * urand(); t[2 * NTG + j] = 8 * urand();
            }
            memset(t + 3 * NTG, 0, 3 * NTG * sizeof *t);
            t0 = now();
            skein_wall_velocity(&g, q, q + g.n, q + 2 * g.n, NTG, t, t + NTG, t + 2 * NTG,
                                t + 3 * NTG, t + 4 * NTG, t + 5 * NTG);
            tv = now() - t0;
            t0 = now();
            skein_stresslet_sum(NTG, t, t + NTG, t + 2 * NTG, g.n, g.x, g.y, g.z, q, q + g.n,
                                q + 2 * g.n, g.nwx, g.nwy, g.nwz, NULL, NULL, NULL, t + 3 * NTG,
                                t + 4 * NTG, t + 5 * NTG);
            tk = now() - t0;
            printf("  wall field at %d targets (%zu nodes): %.3f s, bare stresslet sum %.3f s (%.2fx)\n",
                   NTG, g.n, tv, tk, tv / tk);
            {
                /* the same field through coarse rings (summation = fast, tol 1e-7) on a bed's
                   shell of targets 0.04 R .. 0.24 R inside the wall, against the full sum */
                static skein_wall_rings rg;
                double *u = malloc(3 * NTG * sizeof *u), e2 = 0, m2 = 0, tr;
                if (u && skein_wall_rings_setup(&g, 1e-7, &rg) == SKEIN_OK) {
                    for (j = 0; j < NTG; j++) {
                        /* urand is uniform on [-1/2, 1/2) */
                        const double ct = 2 * urand(), ph = 6.283185307179586 * (urand() + 0.5);
                        const double r = 5.0 * (0.86 + 0.2 * urand()), st2 = sqrt(1 - ct * ct);
                        t[j] = r * ct; t[NTG + j] = r * st2 * cos(ph); t[2 * NTG + j] = r * st2 * sin(ph);
                    }
                    memset(t + 3 * NTG, 0, 3 * NTG * sizeof *t);
                    memset(u, 0, 3 * NTG * sizeof *u);
                    skein_status s1, s2;
                    t0 = now();
                    s1 = skein_wall_velocity(&g, q, q + g.n, q + 2 * g.n, NTG, t, t + NTG,
                                             t + 2 * NTG, t + 3 * NTG, t + 4 * NTG, t + 5 * NTG);
                    tv = now() - t0;
                    t0 = now();
                    s2 = skein_wall_velocity_rings(&g, &rg, q, q + g.n, q + 2 * g.n, NTG, t,
                                                   t + NTG, t + 2 * NTG, u, u + NTG, u + 2 * NTG);
                    tr = now() - t0;
                    if (s1 != SKEIN_OK || s2 != SKEIN_OK)
                        printf("  coarse rings: %s / %s\n", skein_status_str(s1), skein_status_str(s2));
                    for (j = 0; j < 3 * NTG; j++) {
                        e2 += (u[j] - t[3 * NTG + j]) * (u[j] - t[3 * NTG + j]);
                        m2 += t[3 * NTG + j] * t[3 * NTG + j];
                    }
                    printf("  coarse rings (tol 1e-7, %d levels) at %d shell targets: %.3f s against "
                           "%.3f s full (%.2fx), %.2f of the pairs, error %.1e\n",
                           rg.levels, NTG, tr, tv, tv / tr,
                           rg.pairs / ((double)NTG * (double)g.n), sqrt(e2 / m2));
                }
                free(u);
            }
            free(t);
        }
    }
    printf("  %-26s %6zu %10.3f %10.4f %12.1f   %.1e  %s\n", label, g.n, tset, tsol,
           (double)skein_wall_factor_bytes(&g, method) / 1048576.0, err,
           st == SKEIN_OK ? "" : skein_status_str(st));
    free(s); free(d); free(q);
}

int main(void)
{
    kernels();
    skein_port_set_threads(0);
    printf("\nwall solver, sphere R = 5, unit point force at the centre (%d threads)\n",
           skein_port_threads());
    printf("  %-26s %6s %10s %10s %12s   %s\n", "method", "nodes", "setup s", "solve s",
           "factor MB", "Oseen err at r=R/2");
    wall_case("axisymmetric (FFT+blocks)", 2000, SKEIN_WALL_AXI);
    wall_case("axisymmetric (FFT+blocks)", 6000, SKEIN_WALL_AXI);
    wall_case("dense LU", 2000, SKEIN_WALL_DENSE);
    printf("  (skein_wall_solver struct of this build: %.1f MB; the factor uses the part shown)\n",
           (double)sizeof(skein_wall_solver) / 1048576.0);
    skein_port_shutdown();
    return 0;
}
