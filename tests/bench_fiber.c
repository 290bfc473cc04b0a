/* Fiber benchmarks and sweeps too long for `make test` (numbers go to docs/validation.md (fibers section)):
 *  1. flutter threshold by bisection with the time stepper (Re lambda extrapolated to dt -> 0)
 *     vs the power-series linear stability analysis, for several N; onset frequency;
 *  2. Greenhill (distributed) and Euler (tip) dead-load thresholds by bisection with the stepper;
 *  3. beam relaxation rates vs N;
 *  4. the nonlinear state above the flutter threshold (planar beating or whirling);
 *  5. condition numbers of the block vs plain collocation;
 *  6. timings: block build + solve per fiber, and a many-fiber step at 1 and 2 threads. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_fiber.h"
#include "skein_port.h"
#include "skein_la.h"
#include "fiber_analysis.h"

static skein_fiber_set bset;
static skein_fiber_workspace bws;

static double re_extrap(int n, double S, double *im_out)
{
    double re1, im1, re2, im2;
    if (fa_measure(n, S, 0, 1, 1e-4, 1500, 1500, &re1, &im1) || fa_measure(n, S, 0, 1, 5e-5, 3000, 3000, &re2, &im2)) {
        fprintf(stderr, "measurement failed at S = %g\n", S);
        exit(1);
    }
    if (im_out)
        *im_out = 2 * im2 - im1;
    return 2 * re2 - re1;
}

static void flutter_bisection(void)
{
    static const int ns[3] = {16, 24, 32};
    double Sc, Om;
    int i, it;
    fa_hopf(&Sc, &Om);
    printf("flutter: power-series linear stability: S_c = %.5f, Om_c = %.4f (period %.5f tau)\n", Sc, Om,
           2 * 3.14159265358979323846 / Om);
    for (i = 0; i < 3; i++) {
        double lo = 72, hi = 80, im = 0, mid = 0;
        if (ns[i] > SKEIN_FIBER_NODES)
            continue;
        if (re_extrap(ns[i], lo, NULL) >= 0 || re_extrap(ns[i], hi, NULL) <= 0) {
            printf("  N = %d: threshold not bracketed by [72, 80]\n", ns[i]);
            continue;
        }
        for (it = 0; it < 12; it++) {
            mid = 0.5 * (lo + hi);
            if (re_extrap(ns[i], mid, &im) < 0)
                lo = mid;
            else
                hi = mid;
        }
        re_extrap(ns[i], 0.5 * (lo + hi), &im);
        printf("  time stepper, N = %2d: S_c in [%.4f, %.4f], onset frequency %.4f (rel. to series %.2e, %.2e)\n", ns[i],
               lo, hi, im, 0.5 * (lo + hi) / Sc - 1, im / Om - 1);
    }
    /* the raw (not extrapolated) threshold at a fixed dt shows the first-order time error */
    {
        double lo = 72, hi = 80, re, imr;
        for (it = 0; it < 12; it++) {
            double mid = 0.5 * (lo + hi);
            fa_measure(24, mid, 0, 1, 1e-4, 1500, 1500, &re, &imr);
            if (re < 0)
                lo = mid;
            else
                hi = mid;
        }
        printf("  time stepper, N = 24, dt = 1e-4 tau, no extrapolation: S_c = %.4f\n", 0.5 * (lo + hi));
    }
    /* the same with time_order = 2 (BDF2): O(dt^2) shift */
    {
        static const double dts[2] = {1e-4, 5e-5};
        int q;
        fa_order = 2;
        for (q = 0; q < 2; q++) {
            double lo = 72, hi = 80, re, imr = 0;
            for (it = 0; it < 12; it++) {
                double mid = 0.5 * (lo + hi);
                fa_measure(24, mid, 0, 1, dts[q], (long)(0.15 / dts[q]), (long)(0.15 / dts[q]), &re, &imr);
                if (re < 0)
                    lo = mid;
                else
                    hi = mid;
            }
            printf("  BDF2 stepper, N = 24, dt = %g tau, no extrapolation: S_c = %.4f (rel %.1e), frequency %.4f\n", dts[q],
                   0.5 * (lo + hi), 0.5 * (lo + hi) / Sc - 1, imr);
        }
        fa_order = 1;
    }
}

static void greenhill_bisection(void)
{
    double lo = 7.0, hi = 8.7, re, im, qc = fa_greenhill();
    int it;
    for (it = 0; it < 30; it++) {
        double mid = 0.5 * (lo + hi);
        fa_measure(20, mid, 1, 0, 1e-3, 300, 300, &re, &im);
        if (re < 0)
            lo = mid;
        else
            hi = mid;
    }
    printf("greenhill: power series q_c = %.8f; time stepper (N = 20) bisection q_c = %.8f (rel %.1e); "
           "classical 7.837\n",
           qc, 0.5 * (lo + hi), 0.5 * (lo + hi) / qc - 1);
    {
        const double pc = 0.25 * 3.14159265358979323846 * 3.14159265358979323846;
        lo = 2.0;
        hi = 3.0;
        for (it = 0; it < 30; it++) {
            double mid = 0.5 * (lo + hi);
            fa_measure(20, mid, 2, 0, 1e-3, 300, 300, &re, &im);
            if (re < 0)
                lo = mid;
            else
                hi = mid;
        }
        printf("euler (tip dead load): pi^2/4 = %.8f; time stepper (N = 20) bisection P_c = %.8f (rel %.1e)\n", pc,
               0.5 * (lo + hi), 0.5 * (lo + hi) / pc - 1);
    }
}

static void relaxation_vs_n(void)
{
    static const int ns[5] = {8, 12, 16, 24, 32};
    int i, mode, it;
    printf("beam relaxation rates, relative error vs cos b cosh b = -1:\n   N   mode 1     mode 2     mode 3\n");
    for (i = 0; i < 5; i++) {
        skein_fiber_params p;
        double rel[3];
        if (ns[i] > SKEIN_FIBER_NODES)
            continue;
        fa_unit_params(&p, ns[i]);
        skein_fiber_disc_init(&fa_disc, ns[i], 1.0);
        for (mode = 1; mode <= 3; mode++) {
            double bk = skein_fiber_beam_root(mode), lam = pow(bk, 4), dt = 1e-3 / lam, tip0[3], tip1[3], z[SKEIN_FIBER_UNKNOWNS];
            double a0[3] = {0, 0, 0}, dz[3] = {0, 0, 1}, ex[3] = {1, 0, 0};
            skein_fiber_init(&fa_fib, &fa_disc, a0, dz);
            skein_fiber_add_mode(&fa_fib, &fa_disc, mode, 1e-6, ex);
            for (it = 0; it < 20; it++) {
                skein_fiber_tip(&fa_disc, &fa_fib, tip0);
                skein_fiber_block_build(&fa_disc, &p, &fa_fib, dt, &fa_block);
                skein_fiber_block_solve(&fa_block, NULL, z);
                skein_fiber_block_update(&fa_disc, &fa_block, &fa_fib, z, &fa_fib);
            }
            skein_fiber_tip(&fa_disc, &fa_fib, tip1);
            rel[mode - 1] = (tip0[0] / tip1[0] - 1.0) / dt / lam - 1;
        }
        printf("  %2d  %9.2e  %9.2e  %9.2e\n", ns[i], rel[0], rel[1], rel[2]);
    }
}

/* Above threshold: a generic (non-planar) start at S = 80 and 90; after the transient a
 * whirl has constant tip height and constant tip speed, a planar beat has neither. */
static void state_above_threshold(void)
{
    static const double Ss[2] = {80, 90};
    int i;
    for (i = 0; i < 2; i++) {
        skein_fiber_params p;
        skein_fiber_stepper st;
        double a0[3] = {0, 0, 0}, dz[3] = {0, 0, 1}, ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, tip[3];
        double zmin = 1e9, zmax = -1e9, rmin = 1e9, rmax = 0, t_end = 3.0;
        double ang = 0, prev_ang = 0, t_ang0 = 0;
        int started = 0;
        fa_unit_params(&p, 20);
        p.motor_force = Ss[i];
        skein_fiber_stepper_default(&st);
        st.length_tol = 1e-5;
        st.dt_max = 1e-4;
        skein_fiber_set_init(&bset, &p, &st, 1, a0, dz, 1e-5);
        skein_fiber_add_mode(&bset.fiber[0], &bset.disc, 1, 1e-3, ex);
        skein_fiber_add_mode(&bset.fiber[0], &bset.disc, 2, 5e-4, ey);
        while (bset.t < t_end) {
            if (skein_fiber_set_step(&bset, &bws, NULL, t_end, NULL) != SKEIN_OK) {
                printf("  S = %g: step failed at t = %g\n", Ss[i], bset.t);
                break;
            }
            skein_fiber_tip(&bset.disc, &bset.fiber[0], tip);
            if (bset.t > 2.0) {
                double r = sqrt(tip[0] * tip[0] + tip[1] * tip[1]), a = atan2(tip[1], tip[0]);
                if (!started) {
                    started = 1;
                    prev_ang = a;
                    t_ang0 = bset.t;
                }
                {
                    double da = a - prev_ang;
                    while (da > 3.14159265358979323846)
                        da -= 2 * 3.14159265358979323846;
                    while (da < -3.14159265358979323846)
                        da += 2 * 3.14159265358979323846;
                    ang += da;
                    prev_ang = a;
                }
                if (tip[2] < zmin) zmin = tip[2];
                if (tip[2] > zmax) zmax = tip[2];
                if (r < rmin) rmin = r;
                if (r > rmax) rmax = r;
            }
        }
        printf("  S = %g, t in [2, 3] tau: tip z in [%.5f, %.5f], tip radius in [%.5f, %.5f], mean angular "
               "velocity %.3f / tau => %s\n",
               Ss[i], zmin, zmax, rmin, rmax, ang / (bset.t - t_ang0),
               (zmax - zmin < 1e-3 && rmin > 0.5 * rmax) ? "whirling (rigidly rotating 3D shape)" : "planar or irregular beating");
    }
}

/* 1-norm condition numbers: the skein block (assembled column by column from the
 * matrix-free product) vs Chebyshev-Lobatto collocation of the scalar beam operator
 * I/dt + D^4 with its four boundary rows (the formulation the integral form replaces). */
static double cb_a[SKEIN_FIBER_UNKNOWNS * SKEIN_FIBER_UNKNOWNS], cb_lu[SKEIN_FIBER_UNKNOWNS * SKEIN_FIBER_UNKNOWNS];
static double cb_d[SKEIN_FIBER_NODES * SKEIN_FIBER_NODES], cb_d2[SKEIN_FIBER_NODES * SKEIN_FIBER_NODES],
    cb_d3[SKEIN_FIBER_NODES * SKEIN_FIBER_NODES], cb_d4[SKEIN_FIBER_NODES * SKEIN_FIBER_NODES];

static double cond1(int m, const double *a)
{
    static int ipiv[SKEIN_FIBER_UNKNOWNS];
    static double e[SKEIN_FIBER_UNKNOWNS];
    double na = 0, ni = 0;
    int i, j;
    for (j = 0; j < m; j++) {
        double c = 0;
        for (i = 0; i < m; i++)
            c += fabs(a[i + j * m]);
        if (c > na)
            na = c;
    }
    memcpy(cb_lu, a, sizeof(double) * (size_t)m * (size_t)m);
    if (skein_la_dgetrf(m, cb_lu, m, ipiv) != SKEIN_OK)
        return INFINITY;
    for (j = 0; j < m; j++) {
        double c = 0;
        for (i = 0; i < m; i++)
            e[i] = i == j;
        skein_la_dgetrs(m, 1, cb_lu, m, ipiv, e, m);
        for (i = 0; i < m; i++)
            c += fabs(e[i]);
        if (c > ni)
            ni = c;
    }
    return na * ni;
}

static void matmul(int n, const double *x, const double *y, double *z)
{
    int i, j, k;
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) {
            double acc = 0;
            for (k = 0; k < n; k++)
                acc += x[i + k * n] * y[k + j * n];
            z[i + j * n] = acc;
        }
}

static void conditioning(void)
{
    static const int ns[5] = {8, 16, 24, 32, 48};
    int a, i, j;
    printf("conditioning (1-norm, dt = 1e-4 tau, bent fiber, sigma L^3/E = 30):\n");
    for (a = 0; a < 5; a++) {
        int n = ns[a];
        skein_fiber_params p;
        double a0[3] = {0, 0, 0}, dz[3] = {0, 0, 1}, ex[3] = {1, 0, 0}, dt = 1e-4, x[SKEIN_FIBER_NODES], c[SKEIN_FIBER_NODES];
        static double z[SKEIN_FIBER_UNKNOWNS], y[SKEIN_FIBER_UNKNOWNS];
        if (n > SKEIN_FIBER_NODES)
            continue;
        fa_unit_params(&p, n);
        p.motor_force = 30;
        skein_fiber_disc_init(&fa_disc, n, 1.0);
        skein_fiber_init(&fa_fib, &fa_disc, a0, dz);
        skein_fiber_add_mode(&fa_fib, &fa_disc, 1, 0.2, ex);
        skein_fiber_block_build(&fa_disc, &p, &fa_fib, dt, &fa_block);
        for (j = 0; j < 4 * n; j++) {
            for (i = 0; i < 4 * n; i++)
                z[i] = i == j;
            skein_fiber_block_apply(&fa_disc, &fa_block, z, y);
            for (i = 0; i < 4 * n; i++)
                cb_a[i + j * 4 * n] = y[i];
        }
        for (i = 0; i < n; i++) {
            x[i] = cos(3.14159265358979323846 * i / (n - 1));
            c[i] = ((i == 0 || i == n - 1) ? 2.0 : 1.0) * ((i % 2) ? -1.0 : 1.0);
        }
        for (i = 0; i < n; i++) {
            double sum = 0;
            for (j = 0; j < n; j++)
                if (i != j) {
                    cb_d[i + j * n] = 2.0 * c[i] / c[j] / (x[i] - x[j]); /* s = (1 + x) / 2 */
                    sum += cb_d[i + j * n];
                }
            cb_d[i + i * n] = -sum;
        }
        matmul(n, cb_d, cb_d, cb_d2);
        matmul(n, cb_d2, cb_d, cb_d3);
        matmul(n, cb_d3, cb_d, cb_d4);
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++)
                cb_d4[i + j * n] += (i == j) / dt;
        for (j = 0; j < n; j++) { /* x = 1 is s = L (free end), x = -1 is s = 0 (clamp) */
            cb_d4[0 + j * n] = cb_d2[0 + j * n];
            cb_d4[1 + j * n] = cb_d3[0 + j * n];
            cb_d4[(n - 2) + j * n] = j == n - 1;
            cb_d4[(n - 1) + j * n] = cb_d[(n - 1) + j * n];
        }
        printf("  n = %2d: skein block (4n) %.2e   collocation I/dt + D^4 (n) %.2e\n", n, cond1(4 * n, cb_a),
               cond1(n, cb_d4));
    }
}

static void timings(void)
{
    static const int ns[3] = {16, 24, 32};
    int i, k;
    printf("timings (noisy on a shared machine):\n");
    for (i = 0; i < 3; i++) {
        skein_fiber_params p;
        double a0[3] = {0, 0, 0}, dz[3] = {0, 0, 1}, ex[3] = {1, 0, 0}, z[SKEIN_FIBER_UNKNOWNS];
        uint64_t t0, t1;
        int reps = 2000;
        if (ns[i] > SKEIN_FIBER_NODES)
            continue;
        fa_unit_params(&p, ns[i]);
        p.motor_force = 30;
        skein_fiber_disc_init(&fa_disc, ns[i], 1.0);
        skein_fiber_init(&fa_fib, &fa_disc, a0, dz);
        skein_fiber_add_mode(&fa_fib, &fa_disc, 1, 0.1, ex);
        t0 = skein_port_clock_ns();
        for (k = 0; k < reps; k++) {
            skein_fiber_block_build(&fa_disc, &p, &fa_fib, 1e-4, &fa_block);
            skein_fiber_block_solve(&fa_block, NULL, z);
        }
        t1 = skein_port_clock_ns();
        printf("  N = %2d: build + LU + solve of one 4N = %3d block: %8.1f us\n", ns[i], 4 * ns[i],
               (t1 - t0) * 1e-3 / reps);
    }
    {
        enum { NF = 256 };
        static double anchors[3 * NF], dirs[3 * NF];
        skein_fiber_params p;
        skein_fiber_stepper st;
        double per[2];
        int th;
        fa_unit_params(&p, SKEIN_FIBER_NODES < 32 ? SKEIN_FIBER_NODES : 32);
        p.motor_force = 30;
        skein_fiber_stepper_default(&st);
        st.adaptive = 0;
        st.length_tol = 1;
        for (k = 0; k < NF; k++) {
            anchors[3 * k] = k;
            anchors[3 * k + 1] = anchors[3 * k + 2] = 0;
            dirs[3 * k] = dirs[3 * k + 1] = 0;
            dirs[3 * k + 2] = 1;
        }
        if (NF > SKEIN_MAX_FIBERS)
            return;
        for (th = 1; th <= 2; th++) {
            uint64_t t0, t1;
            skein_port_set_threads(th);
            skein_fiber_set_init(&bset, &p, &st, NF, anchors, dirs, 1e-4);
            for (k = 0; k < NF; k++)
                skein_fiber_add_mode(&bset.fiber[k], &bset.disc, 1, 0.05, dirs[0] == 0 ? (double[3]){1, 0, 0} : dirs);
            t0 = skein_port_clock_ns();
            for (k = 0; k < 10; k++)
                skein_fiber_set_step(&bset, &bws, NULL, 1e9, NULL);
            t1 = skein_port_clock_ns();
            per[th - 1] = (t1 - t0) * 1e-9 / 10;
            printf("  %d fibers x %d nodes, %d thread(s): %.4f s per step\n", NF, p.nodes, th, per[th - 1]);
        }
        printf("  speed-up 2 threads / 1 thread: %.2f\n", per[0] / per[1]);
        skein_port_set_threads(1);
    }
}

int main(void)
{
    if (!getenv("SKEIN_BENCH_FIBER_QUICK"))
        flutter_bisection();
    greenhill_bisection();
    relaxation_vs_n();
    printf("state above the flutter threshold (N = 20, adaptive dt, length_tol 1e-5):\n");
    state_above_threshold();
    conditioning();
    timings();
    return 0;
}
