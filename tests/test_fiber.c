/* Elastic fibers: discretisation exactness, exact straight-fiber solutions of local SBT,
 * clamped-free beam relaxation rates, buckling (Greenhill) and flutter (Hopf) thresholds
 * against an independent power-series stability analysis, convergence orders, the
 * inextensibility bound, the adaptive step controller, the exposed block operators,
 * thread-count determinism and the model's checkpoint round trip.
 * Units: L = 1, E = 1, zeta_perp = 1 unless stated (fa_unit_params). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_fiber.h"
#include "skein_port.h"
#include "skein_test.h"
#include "fiber_analysis.h"
#include "model.h"
#include "config.h"

static skein_fiber_disc disc;
static skein_fiber_block blk;
static skein_fiber fib, fib2;
static skein_fiber_set set1, set2;
static skein_fiber_workspace ws;

static const double A0[3] = {0, 0, 0}, DZ[3] = {0, 0, 1}, EX[3] = {1, 0, 0}, EY[3] = {0, 1, 0};

/* One backward-Euler step of a single fiber with the block API. */
static void step_one(const skein_fiber_params *p, skein_fiber *f, double dt, const double *u)
{
    double z[SKEIN_FIBER_UNKNOWNS];
    SKEIN_ASSERT_OK(skein_fiber_block_build(&disc, p, f, dt, &blk));
    SKEIN_ASSERT_OK(skein_fiber_block_solve(&blk, u, z));
    skein_fiber_block_update(&disc, &blk, f, z, f);
}

/* W = 1 in x: X_ss = (L-s)^2/2, X_sss = -(L-s), X_s - tau0 = (L^3 - (L-s)^3)/6,
 * X - anchor - s tau0 = L^3 s / 6 + ((L-s)^4 - L^4) / 24; weights integrate s^k exactly. */
static void disc_operators_are_exact(void **state)
{
    const double L = 1.7;
    int n = 13, p, j, k;
    (void)state;
    SKEIN_ASSERT_OK(skein_fiber_disc_init(&disc, n, L));
    memset(&fib, 0, sizeof fib);
    fib.dir[2] = 1;
    for (j = 0; j < n; j++)
        fib.w[3 * j] = 1.0;
    {
        double x[3 * SKEIN_FIBER_POINTS], xs[3 * SKEIN_FIBER_POINTS], xss[3 * SKEIN_FIBER_POINTS],
            x3[3 * SKEIN_FIBER_POINTS];
        skein_fiber_eval(&disc, &fib, 0, x);
        skein_fiber_eval(&disc, &fib, 1, xs);
        skein_fiber_eval(&disc, &fib, 2, xss);
        skein_fiber_eval(&disc, &fib, 3, x3);
        for (p = 0; p < n + 2; p++) {
            double s = disc.s[p], r = L - s;
            SKEIN_ASSERT_NEAR(xss[3 * p], 0.5 * r * r, 1e-13);
            SKEIN_ASSERT_NEAR(x3[3 * p], -r, 1e-13);
            SKEIN_ASSERT_NEAR(xs[3 * p], (L * L * L - r * r * r) / 6.0, 1e-13);
            SKEIN_ASSERT_NEAR(x[3 * p], L * L * L * s / 6.0 + (r * r * r * r - L * L * L * L) / 24.0, 1e-13);
            SKEIN_ASSERT_NEAR(x[3 * p + 2], s, 1e-15);
        }
    }
    for (k = 0; k < n; k++) {
        double acc = 0;
        for (j = 0; j < n; j++)
            acc += disc.w[j] * pow(disc.s[j + 1], k);
        SKEIN_ASSERT_NEAR(acc, pow(L, k + 1) / (k + 1), 1e-12 * pow(L, k + 1));
    }
    assert_int_equal(skein_fiber_disc_init(&disc, SKEIN_FIBER_NODES + 1, 1.0), SKEIN_ERR_LIMIT);
    assert_int_equal(skein_fiber_disc_init(&disc, 3, 1.0), SKEIN_ERR_ARG);
}

/* Straight clamped fiber under the follower force: stays straight, T = -sigma (L - s). */
static void straight_fiber_follower_tension_exact(void **state)
{
    skein_fiber_params p;
    double t[SKEIN_FIBER_POINTS];
    int j;
    (void)state;
    fa_unit_params(&p, 16);
    p.motor_force = 3.0;
    SKEIN_ASSERT_OK(skein_fiber_disc_init(&disc, 16, 1.0));
    SKEIN_ASSERT_OK(skein_fiber_init(&fib, &disc, A0, DZ));
    step_one(&p, &fib, 0.01, NULL);
    skein_fiber_tension_points(&disc, &fib, t);
    for (j = 0; j < 18; j++)
        SKEIN_ASSERT_NEAR(t[j], -3.0 * (1.0 - disc.s[j]), 1e-12);
    for (j = 0; j < 3 * 16; j++)
        SKEIN_ASSERT_NEAR(fib.w[j], 0.0, 1e-10);
    SKEIN_ASSERT_NEAR(skein_fiber_length_error(&disc, &fib), 0.0, 1e-14);
}

/* Straight fiber held in a uniform axial flow U: it is a rod translating at -U relative to
 * the fluid, so local SBT gives drag U / m_par per length, m_par = -2c / (8 pi mu) (both
 * mobilities), and the tension carries it to the clamp: T = (L - s) U / m_par. */
static void straight_fiber_axial_flow_exact_sbt_drag(void **state)
{
    skein_fiber_params p;
    double u[3 * SKEIN_FIBER_NODES], t[SKEIN_FIBER_POINTS], perp, par, c;
    int j, mob;
    (void)state;
    for (mob = 0; mob < 2; mob++) {
        skein_fiber_params_default(&p);
        p.nodes = 12;
        p.viscosity = 2.0;
        p.motor_force = 0.0; /* a passive rod */
        p.mobility = mob;
        p.length = 1.0;
        SKEIN_ASSERT_OK(skein_fiber_disc_init(&disc, 12, 1.0));
        SKEIN_ASSERT_OK(skein_fiber_init(&fib, &disc, A0, DZ));
        for (j = 0; j < 12; j++) {
            u[3 * j] = u[3 * j + 1] = 0;
            u[3 * j + 2] = 0.7;
        }
        step_one(&p, &fib, 0.1, u);
        skein_fiber_mobility_coeffs(&p, &perp, &par);
        c = log(exp(1.0) * p.radius * p.radius);
        SKEIN_ASSERT_NEAR(par, -2.0 * c / (8.0 * 3.14159265358979323846 * 2.0), 1e-15);
        skein_fiber_tension_points(&disc, &fib, t);
        for (j = 0; j < 14; j++)
            SKEIN_ASSERT_NEAR(t[j], (1.0 - disc.s[j]) * 0.7 / par, 1e-12 * 0.7 / par);
        SKEIN_ASSERT_NEAR(fib.speed, 0.0, 1e-12);
        /* the same rod pulled by a uniform axial force density f0 instead: the clamp takes
         * the whole load, T = f0 (L - s), and nothing moves */
        p.body_force[2] = 0.4;
        SKEIN_ASSERT_OK(skein_fiber_init(&fib, &disc, A0, DZ));
        step_one(&p, &fib, 0.1, NULL);
        skein_fiber_tension_points(&disc, &fib, t);
        for (j = 0; j < 14; j++)
            SKEIN_ASSERT_NEAR(t[j], 0.4 * (1.0 - disc.s[j]), 1e-12);
        SKEIN_ASSERT_NEAR(fib.speed, 0.0, 1e-12);
    }
}

/* Small-amplitude relaxation of the clamped-free beam: mode k decays at
 * lambda_k = E b_k^4 / (zeta_perp L^4), cos b cosh b = -1. The discrete rate is measured from
 * the per-step ratio of the tip deflection (backward Euler: 1 + lambda dt exactly). */
static void beam_relaxation_rates_match_theory(void **state)
{
    static const double b_ref[3] = {1.8751040687, 4.6940911330, 7.8547574382};
    skein_fiber_params p;
    int mode, it;
    (void)state;
    fa_unit_params(&p, 32);
    SKEIN_ASSERT_OK(skein_fiber_disc_init(&disc, 32, 1.0));
    for (mode = 1; mode <= 3; mode++) {
        double bk = skein_fiber_beam_root(mode), lam = pow(bk, 4), dt = 1e-3 / lam, tip0[3], tip1[3], lh;
        SKEIN_ASSERT_NEAR(bk, b_ref[mode - 1], 1e-9);
        SKEIN_ASSERT_NEAR(cos(bk) * cosh(bk), -1.0, 1e-10 * cosh(bk));
        SKEIN_ASSERT_OK(skein_fiber_init(&fib, &disc, A0, DZ));
        SKEIN_ASSERT_OK(skein_fiber_add_mode(&fib, &disc, mode, 1e-6, EX));
        for (it = 0; it < 20; it++) {
            skein_fiber_tip(&disc, &fib, tip0);
            step_one(&p, &fib, dt, NULL);
        }
        skein_fiber_tip(&disc, &fib, tip1);
        lh = (tip0[0] / tip1[0] - 1.0) / dt;
        print_message("mode %d: lambda_h = %.10g, beam theory %.10g, rel err %.2e\n", mode, lh, lam, lh / lam - 1);
        SKEIN_ASSERT_NEAR(lh / lam, 1.0, 1e-6);
    }
    /* leading-order mobility: the same modes decay with its perpendicular mobility -c/(8 pi mu) */
    {
        double perp, par, bk = skein_fiber_beam_root(2), lam, dt, tip0[3], tip1[3], lh;
        p.mobility = SKEIN_FIBER_MOB_LEADING;
        skein_fiber_mobility_coeffs(&p, &perp, &par);
        lam = perp * pow(bk, 4);
        dt = 1e-3 / lam;
        SKEIN_ASSERT_OK(skein_fiber_init(&fib, &disc, A0, DZ));
        SKEIN_ASSERT_OK(skein_fiber_add_mode(&fib, &disc, 2, 1e-6, EY));
        for (it = 0; it < 20; it++) {
            skein_fiber_tip(&disc, &fib, tip0);
            step_one(&p, &fib, dt, NULL);
        }
        skein_fiber_tip(&disc, &fib, tip1);
        lh = (tip0[1] / tip1[1] - 1.0) / dt;
        SKEIN_ASSERT_NEAR(lh / lam, 1.0, 1e-6);
        SKEIN_ASSERT_NEAR(perp, -log(exp(1.0) * p.radius * p.radius) / (8 * 3.14159265358979323846 * p.viscosity), 1e-14);
    }
}

/* Greenhill: the power series gives q L^3 / E = 7.8373 (classical 7.837); the dynamic code's
 * leading real eigenvalue changes sign there: decays at 0.97 q_c, grows at 1.03 q_c. */
static void greenhill_buckling_threshold(void **state)
{
    double qc = fa_greenhill(), re, im;
    (void)state;
    SKEIN_ASSERT_NEAR(qc, 7.837, 1e-3);
    assert_int_equal(fa_measure(20, 0.97 * qc, 1, 0, 1e-3, 300, 300, &re, &im), 0);
    assert_true(re < 0);
    assert_int_equal(fa_measure(20, 1.03 * qc, 1, 0, 1e-3, 300, 300, &re, &im), 0);
    assert_true(re > 0);
    assert_int_equal(fa_measure(20, qc, 1, 0, 1e-3, 300, 300, &re, &im), 0);
    print_message("Greenhill q_c = %.8f; dynamic growth rate at q_c: %.3g\n", qc, re);
    SKEIN_ASSERT_NEAR(re, 0.0, 1e-3);
}

/* Euler buckling of the clamped-free column under a dead tip load: P L^2 / E = pi^2 / 4. The
 * stepper's leading real eigenvalue vanishes there (any consistent scheme keeps the neutral
 * mode), decays at 0.97 P_c, grows at 1.03 P_c. Also checks the end conditions the tip load
 * sets: T(L) = F . X_s(L), E X_sss(L) = T(L) X_s(L) - F, X_ss(L) = 0. */
static void euler_tip_load_buckling(void **state)
{
    const double pc = 0.25 * 3.14159265358979323846 * 3.14159265358979323846;
    double re, im, t[SKEIN_FIBER_POINTS], x2[3 * SKEIN_FIBER_POINTS], x3[3 * SKEIN_FIBER_POINTS],
        x1[3 * SKEIN_FIBER_POINTS];
    skein_fiber_params p;
    int n = 20, k;
    (void)state;
    assert_int_equal(fa_measure(n, 0.97 * pc, 2, 0, 1e-3, 300, 300, &re, &im), 0);
    assert_true(re < 0);
    assert_int_equal(fa_measure(n, 1.03 * pc, 2, 0, 1e-3, 300, 300, &re, &im), 0);
    assert_true(re > 0);
    assert_int_equal(fa_measure(n, pc, 2, 0, 1e-3, 300, 300, &re, &im), 0);
    print_message("Euler P_c = pi^2/4: dynamic growth rate at P_c: %.3g\n", re);
    SKEIN_ASSERT_NEAR(re, 0.0, 1e-3);
    /* a bent fiber under an oblique tip load: end conditions after one step */
    fa_unit_params(&p, n);
    p.tip_force[0] = 0.3;
    p.tip_force[2] = -1.2;
    SKEIN_ASSERT_OK(skein_fiber_disc_init(&disc, n, 1.0));
    SKEIN_ASSERT_OK(skein_fiber_init(&fib, &disc, A0, DZ));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&fib, &disc, 1, 0.05, EX));
    for (k = 0; k < 20; k++)
        step_one(&p, &fib, 1e-4, NULL);
    skein_fiber_tension_points(&disc, &fib, t);
    skein_fiber_eval(&disc, &fib, 1, x1);
    skein_fiber_eval(&disc, &fib, 2, x2);
    skein_fiber_eval(&disc, &fib, 3, x3);
    {
        const double *tl = x1 + 3 * (n + 1);
        double ft = 0.3 * tl[0] - 1.2 * tl[2];
        SKEIN_ASSERT_NEAR(t[n + 1], ft, 1e-3); /* tangent frozen one step back: O(dt) */
        for (k = 0; k < 3; k++) {
            SKEIN_ASSERT_NEAR(x2[3 * (n + 1) + k], 0.0, 1e-12);
            SKEIN_ASSERT_NEAR(x3[3 * (n + 1) + k], t[n + 1] * tl[k] - p.tip_force[k], 2e-3);
        }
    }
}

/* Flutter under the follower force. Power series: Hopf at S_c ~ 76.1 with Lam = i Om_c.
 * Dynamic code: leading complex eigenvalue from the tip history at two dt, extrapolated to
 * dt -> 0 (the scheme is first order); decays at S = 72, grows at S = 80, and at S_c its real
 * part vanishes and its frequency matches Om_c. */
static void flutter_threshold_and_frequency(void **state)
{
    double Sc, Om, re1, im1, re2, im2, re, im;
    const double dt1 = 1e-4, dt2 = 5e-5;
    (void)state;
    /* the power-series analysis itself: at S = 0 its roots are the beam modes -b_k^4 */
    {
        int k;
        for (k = 1; k <= 3; k++) {
            double lam = -pow(skein_fiber_beam_root(k), 4);
            double scale = cabs(fa_det(0, 0, 0.9 * lam));
            assert_true(cabs(fa_det(0, 0, lam)) < 1e-8 * scale);
        }
    }
    fa_hopf(&Sc, &Om);
    print_message("linear stability: S_c = %.6f, Om_c = %.6f\n", Sc, Om);
    assert_true(Sc > 72 && Sc < 80);
    assert_int_equal(fa_measure(24, 72, 0, 1, dt1, 1500, 1500, &re1, &im1), 0);
    assert_int_equal(fa_measure(24, 72, 0, 1, dt2, 3000, 3000, &re2, &im2), 0);
    re = 2 * re2 - re1;
    print_message("S = 72: lambda = %.4f + %.4f i\n", re, 2 * im2 - im1);
    assert_true(re < 0);
    assert_int_equal(fa_measure(24, 80, 0, 1, dt1, 1500, 1500, &re1, &im1), 0);
    assert_int_equal(fa_measure(24, 80, 0, 1, dt2, 3000, 3000, &re2, &im2), 0);
    re = 2 * re2 - re1;
    print_message("S = 80: lambda = %.4f + %.4f i\n", re, 2 * im2 - im1);
    assert_true(re > 0);
    assert_int_equal(fa_measure(24, Sc, 0, 1, dt1, 1500, 1500, &re1, &im1), 0);
    assert_int_equal(fa_measure(24, Sc, 0, 1, dt2, 3000, 3000, &re2, &im2), 0);
    re = 2 * re2 - re1;
    im = 2 * im2 - im1;
    print_message("S = S_c: lambda = %.4f + %.4f i (Om_c %.4f)\n", re, im, Om);
    /* dRe(lambda)/dS ~ 3.6, so |Re| < 0.5 puts the dynamic threshold within 0.15 of S_c */
    SKEIN_ASSERT_NEAR(re, 0.0, 0.5);
    SKEIN_ASSERT_NEAR(im / Om, 1.0, 3e-3);
    /* BDF2 (time_order 2) needs no extrapolation: at dt = 1e-4 its threshold shift is O(dt^2) */
    fa_order = 2;
    assert_int_equal(fa_measure(24, Sc, 0, 1, dt1, 1500, 1500, &re, &im), 0);
    fa_order = 1;
    print_message("BDF2, dt = 1e-4: lambda(S_c) = %.4f + %.4f i\n", re, im);
    SKEIN_ASSERT_NEAR(re, 0.0, 0.3);
    SKEIN_ASSERT_NEAR(im / Om, 1.0, 1e-3);
}

/* Bending test: a planar, exactly inextensible start (tangent angle
 * theta(s) = a (1 - (1 - s)^3), a = 0.5 rad: theta(0) = 0 clamp, theta' = theta'' = 0 at the free
 * end), released under a follower load below threshold (sigma L^3 / E = 30) in a uniform cross
 * flow (3-D motion); tip position at t = 0.02. W = X_ssss = (theta_sss - theta_s^3) (cos, 0, -sin)
 * - 3 theta_s theta_ss (sin, 0, cos) is sampled at the nodes. Orders in dt and N. */
static void tip_of_bending_test_order(int n, double dt, long steps, int order, double tip[3])
{
    skein_fiber_params p;
    double u[3 * SKEIN_FIBER_NODES];
    const double a = 0.5;
    long k;
    int j;
    fa_unit_params(&p, n);
    p.motor_force = 30;
    p.time_order = order;
    SKEIN_ASSERT_OK(skein_fiber_disc_init(&disc, n, 1.0));
    SKEIN_ASSERT_OK(skein_fiber_init(&fib, &disc, A0, DZ));
    for (j = 0; j < n; j++) {
        double s = disc.s[j + 1], r = 1 - s;
        double th = a * (1 - r * r * r), t1 = 3 * a * r * r, t2 = -6 * a * r, t3 = 6 * a;
        double c1 = t3 - t1 * t1 * t1, c2 = -3 * t1 * t2;
        fib.w[3 * j] = c1 * cos(th) + c2 * sin(th);
        fib.w[3 * j + 1] = 0;
        fib.w[3 * j + 2] = -c1 * sin(th) + c2 * cos(th);
        u[3 * j] = 0;
        u[3 * j + 1] = 0.5;
        u[3 * j + 2] = 0;
    }
    if (n >= 16 && !(skein_fiber_length_error(&disc, &fib) < 1e-9))
        fail_msg("start is not inextensible: %.3e", skein_fiber_length_error(&disc, &fib));
    for (k = 0; k < steps; k++)
        step_one(&p, &fib, dt, u);
    skein_fiber_tip(&disc, &fib, tip);
}

static void tip_of_bending_test(int n, double dt, long steps, double tip[3])
{
    tip_of_bending_test_order(n, dt, steps, 1, tip);
}

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

static void convergence_in_dt_is_first_order(void **state)
{
    double t1[3], t2[3], t4[3], e1, e2, order1, order2;
    (void)state;
    tip_of_bending_test(20, 0.02 / 25, 25, t1);
    tip_of_bending_test(20, 0.02 / 50, 50, t2);
    tip_of_bending_test(20, 0.02 / 100, 100, t4);
    e1 = dist3(t1, t2);
    e2 = dist3(t2, t4);
    order1 = log(e1 / e2) / log(2.0);
    tip_of_bending_test(20, 0.02 / 200, 200, t1);
    order2 = log(e2 / dist3(t4, t1)) / log(2.0);
    print_message("dt order of the tip position: %.3f, %.3f (differences %.3e, %.3e)\n", order1, order2, e1, e2);
    assert_true(order1 > 0.9 && order1 < 1.2);
    assert_true(order2 > 0.95 && order2 < 1.1);
}

/* time_order = 2 (variable-step BDF2, extrapolated geometry, BE first step): second order,
 * errors against a 32x finer run */
static void convergence_in_dt_is_second_order_bdf2(void **state)
{
    double ref[3], t1[3], t2[3], t4[3], e1, e2, e3, o1, o2;
    (void)state;
    tip_of_bending_test_order(20, 0.02 / 3200, 3200, 2, ref);
    tip_of_bending_test_order(20, 0.02 / 100, 100, 2, t1);
    tip_of_bending_test_order(20, 0.02 / 200, 200, 2, t2);
    tip_of_bending_test_order(20, 0.02 / 400, 400, 2, t4);
    e1 = dist3(t1, ref);
    e2 = dist3(t2, ref);
    e3 = dist3(t4, ref);
    o1 = log(e1 / e2) / log(2.0);
    o2 = log(e2 / e3) / log(2.0);
    print_message("BDF2 dt order of the tip position: %.3f, %.3f (errors vs dt/32: %.3e, %.3e, %.3e)\n", o1, o2, e1, e2, e3);
    /* observed: 1.9, 2.2, 2.5 and rising at finer dt (bench): at least second order */
    assert_true(o1 > 1.8);
    assert_true(o2 > 1.8);
}

static void convergence_in_n_is_spectral(void **state)
{
    double ref[3], t[3], err[4];
    static const int ns[4] = {8, 12, 16, 20};
    int i;
    (void)state;
    tip_of_bending_test(32, 0.02 / 40, 40, ref);
    for (i = 0; i < 4; i++) {
        tip_of_bending_test(ns[i], 0.02 / 40, 40, t);
        err[i] = dist3(t, ref);
        print_message("N = %d: tip error vs N = 32: %.3e\n", ns[i], err[i]);
    }
    for (i = 1; i < 4; i++)
        assert_true(err[i] < 0.2 * err[i - 1] || err[i] < 1e-9); /* 1e-10: rounding floor */
    assert_true(err[3] < 1e-7);
}

/* Inextensibility: through a long flutter run (S = 90, growth to a large-amplitude whirl)
 * the adaptive controller keeps the max length error at every accepted step <= length_tol,
 * and the Newton-form constraint does not accumulate error. */
static void length_error_run(int order)
{
    skein_fiber_params p;
    skein_fiber_stepper st;
    double anchor[3] = {0, 0, 0}, dir[3] = {0, 0, 1}, mx = 0, tip[3];
    int k;
    fa_unit_params(&p, 16);
    p.motor_force = 90;
    p.time_order = order;
    skein_fiber_stepper_default(&st);
    st.length_tol = 1e-4;
    st.dt_max = 1e-3;
    SKEIN_ASSERT_OK(skein_fiber_set_init(&set1, &p, &st, 1, anchor, dir, 1e-5));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&set1.fiber[0], &set1.disc, 1, 1e-2, EX));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&set1.fiber[0], &set1.disc, 2, 5e-3, EY));
    while (set1.t < 1.0) {
        SKEIN_ASSERT_OK(skein_fiber_set_step(&set1, &ws, NULL, 1.0, NULL));
        if (set1.last_length_error > mx)
            mx = set1.last_length_error;
        assert_true(skein_fiber_set_length_error(&set1) <= st.length_tol);
    }
    skein_fiber_tip(&set1.disc, &set1.fiber[0], tip);
    print_message("time_order %d: %ld steps (%ld rejected), max length error %.3e, tip z %.4f\n", order, set1.steps,
                  set1.rejected, mx, tip[2]);
    assert_true(tip[2] < 0.95); /* the instability did grow to large amplitude */
    assert_true(mx <= st.length_tol);
    for (k = 0; k < 3; k++)
        assert_true(isfinite(tip[k]));
}

static void length_error_bounded_long_run(void **state)
{
    (void)state;
    length_error_run(1);
    length_error_run(2);
}

/* The exposed block: apply(z) reproduces r + P u for the solved z; inverse(apply(v)) = v. */
static void block_apply_matches_factored_solve(void **state)
{
    skein_fiber_params p;
    double u[3 * SKEIN_FIBER_NODES], z[SKEIN_FIBER_UNKNOWNS], y[SKEIN_FIBER_UNKNOWNS], r[SKEIN_FIBER_UNKNOWNS],
        v[SKEIN_FIBER_UNKNOWNS], f1[3 * SKEIN_FIBER_NODES], f0[3 * SKEIN_FIBER_NODES];
    int n = 14, i;
    (void)state;
    fa_unit_params(&p, n);
    p.motor_force = 20;
    SKEIN_ASSERT_OK(skein_fiber_disc_init(&disc, n, 1.0));
    SKEIN_ASSERT_OK(skein_fiber_init(&fib, &disc, A0, DZ));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&fib, &disc, 1, 0.4, EX));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&fib, &disc, 2, 0.2, EY));
    for (i = 0; i < 3 * n; i++)
        u[i] = 0.1 * sin(1.0 + i);
    SKEIN_ASSERT_OK(skein_fiber_block_build(&disc, &p, &fib, 1e-3, &blk));
    SKEIN_ASSERT_OK(skein_fiber_block_solve(&blk, u, z));
    skein_fiber_block_apply(&disc, &blk, z, y);
    skein_fiber_block_rhs(&blk, u, r);
    for (i = 0; i < 4 * n; i++)
        SKEIN_ASSERT_NEAR(y[i], r[i], 1e-9 * (1 + fabs(r[i])));
    for (i = 0; i < 4 * n; i++)
        v[i] = cos(0.3 * i);
    skein_fiber_block_apply(&disc, &blk, v, y);
    SKEIN_ASSERT_OK(skein_fiber_block_inverse(&blk, y));
    for (i = 0; i < 4 * n; i++)
        SKEIN_ASSERT_NEAR(y[i], v[i], 1e-8);
    /* fluid force: without the cargo reaction it differs by exactly -sigma t */
    skein_fiber_block_force(&disc, &blk, z, f1);
    blk.cargo_reaction = 0;
    skein_fiber_block_force(&disc, &blk, z, f0);
    for (i = 0; i < 3 * n; i++)
        SKEIN_ASSERT_NEAR(f0[i] - f1[i], -20 * blk.t[i], 1e-12 * (1 + fabs(f1[i])));
    /* the new state's velocity over the step is (X^{n+1} - X^n) / dt: its max at the nodes
     * is the recorded speed, and it vanishes at the clamp */
    {
        double vp[3 * SKEIN_FIBER_POINTS], mx = 0;
        skein_fiber_block_update(&disc, &blk, &fib, z, &fib2);
        skein_fiber_velocity_points(&disc, &fib2, vp);
        for (i = 1; i <= n; i++)
            mx = fmax(mx, sqrt(vp[3 * i] * vp[3 * i] + vp[3 * i + 1] * vp[3 * i + 1] + vp[3 * i + 2] * vp[3 * i + 2]));
        assert_true(mx > 0);
        SKEIN_ASSERT_NEAR(mx, fib2.speed, 1e-12 * mx);
        SKEIN_ASSERT_NEAR(vp[0], 0.0, 1e-12 * mx);
        SKEIN_ASSERT_NEAR(vp[2], 0.0, 1e-12 * mx);
    }
    assert_int_equal(skein_fiber_block_build(&disc, &p, &fib, 0.0, &blk), SKEIN_ERR_ARG);
}

/* Step control: growth by 1.2 after easy steps, cap at dt_max, clipping at t_stop, and a
 * clean SKEIN_ERR_DT_MIN with the state untouched when no dt satisfies the tolerance. */
static void adaptive_controller_and_dt_min(void **state)
{
    skein_fiber_params p;
    skein_fiber_stepper st;
    double anchor[3] = {0, 0, 0}, dir[3] = {0, 0, 1}, u[3 * SKEIN_FIBER_NODES];
    int bad = 0, k;
    (void)state;
    fa_unit_params(&p, 12);
    skein_fiber_stepper_default(&st);
    st.dt_max = 2e-3;
    SKEIN_ASSERT_OK(skein_fiber_set_init(&set1, &p, &st, 1, anchor, dir, 1e-3));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&set1.fiber[0], &set1.disc, 1, 1e-4, EX));
    SKEIN_ASSERT_OK(skein_fiber_set_step(&set1, &ws, NULL, 1.0, NULL));
    SKEIN_ASSERT_NEAR(set1.dt, 1.2e-3, 1e-15);
    SKEIN_ASSERT_OK(skein_fiber_set_step(&set1, &ws, NULL, 1.0, NULL));
    SKEIN_ASSERT_NEAR(set1.dt, 1.44e-3, 1e-15);
    SKEIN_ASSERT_OK(skein_fiber_set_step(&set1, &ws, NULL, 1.0, NULL));
    SKEIN_ASSERT_OK(skein_fiber_set_step(&set1, &ws, NULL, 1.0, NULL));
    SKEIN_ASSERT_NEAR(set1.dt, 2e-3, 1e-15);
    SKEIN_ASSERT_OK(skein_fiber_set_step(&set1, &ws, NULL, set1.t + 1e-4, NULL));
    SKEIN_ASSERT_NEAR(set1.dt, 2e-3, 1e-15); /* clipping does not change the proposal */
    assert_int_equal(set1.steps, 5);

    /* a straight fiber in a cross flow with an impossible tolerance (the bending step makes
     * a length error ~ (dt u / L)^2 > 1e-15 for every dt >= dt_min): halve to dt_min, stop */
    for (k = 0; k < 12; k++) {
        u[3 * k] = 1.0;
        u[3 * k + 1] = u[3 * k + 2] = 0;
    }
    st.length_tol = 1e-15;
    st.dt_min = 1e-6;
    SKEIN_ASSERT_OK(skein_fiber_set_init(&set1, &p, &st, 1, anchor, dir, 1e-3));
    fib2 = set1.fiber[0];
    assert_int_equal(skein_fiber_set_step(&set1, &ws, u, 1.0, &bad), SKEIN_ERR_DT_MIN);
    assert_int_equal(bad, 0);
    assert_true(set1.rejected >= 9); /* 1e-3 / 2^9 < 2e-6 */
    assert_int_equal(set1.steps, 0);
    SKEIN_ASSERT_NEAR(set1.t, 0.0, 0.0);
    assert_memory_equal(&set1.fiber[0], &fib2, sizeof fib2);
    /* fixed dt: the first rejection is final */
    st.adaptive = 0;
    SKEIN_ASSERT_OK(skein_fiber_set_init(&set1, &p, &st, 1, anchor, dir, 1e-3));
    assert_int_equal(skein_fiber_set_step(&set1, &ws, u, 1.0, NULL), SKEIN_ERR_DT_MIN);
    assert_int_equal(set1.rejected, 1);
}

static void params_are_validated(void **state)
{
    skein_fiber_params p;
    (void)state;
    skein_fiber_params_default(&p);
    SKEIN_ASSERT_OK(skein_fiber_params_check(&p));
    p.nodes = SKEIN_FIBER_NODES + 1;
    assert_int_equal(skein_fiber_params_check(&p), SKEIN_ERR_LIMIT);
    skein_fiber_params_default(&p);
    p.radius = 0.7; /* eps > 1/sqrt(e): c >= 0, no drag */
    assert_int_equal(skein_fiber_params_check(&p), SKEIN_ERR_ARG);
    skein_fiber_params_default(&p);
    p.bending_rigidity = 0;
    assert_int_equal(skein_fiber_params_check(&p), SKEIN_ERR_ARG);
    skein_fiber_params_default(&p);
    p.mobility = 7;
    assert_int_equal(skein_fiber_params_check(&p), SKEIN_ERR_ARG);
    assert_int_equal(skein_fiber_init(&fib, &disc, A0, (const double[3]){0, 0, 0}), SKEIN_ERR_ARG);
    assert_int_equal(skein_fiber_add_mode(&fib, &disc, 1, 0.1, DZ), SKEIN_ERR_ARG);
}

/* Many fibers in a flow, 1 vs 2 threads: bit-identical states. */
static void set_is_bit_identical_across_threads(void **state)
{
    enum { NF = 9 };
    skein_fiber_params p;
    skein_fiber_stepper st;
    static double anchors[3 * NF], dirs[3 * NF], u[3 * SKEIN_FIBER_NODES * NF];
    int i, k, rep;
    (void)state;
    fa_unit_params(&p, 16);
    p.motor_force = 40;
    skein_fiber_stepper_default(&st);
    st.dt_max = 1e-3;
    for (i = 0; i < NF; i++) {
        anchors[3 * i] = i;
        anchors[3 * i + 1] = 0.5 * i;
        anchors[3 * i + 2] = 0;
        dirs[3 * i] = 0.1 * i;
        dirs[3 * i + 1] = 0;
        dirs[3 * i + 2] = 1;
    }
    for (i = 0; i < 3 * 16 * NF; i++)
        u[i] = 0.05 * sin(0.37 * i);
    for (rep = 0; rep < 2; rep++) {
        skein_fiber_set *s = rep ? &set2 : &set1;
        if (skein_port_set_threads(rep ? 2 : 1) != SKEIN_OK) /* the null port runs serially only */
            SKEIN_ASSERT_OK(skein_port_set_threads(1));
        SKEIN_ASSERT_OK(skein_fiber_set_init(s, &p, &st, NF, anchors, dirs, 2e-4));
        for (i = 0; i < NF; i++)
            SKEIN_ASSERT_OK(skein_fiber_add_mode(&s->fiber[i], &s->disc, 1 + i % 3, 0.05 + 0.01 * i, EX));
        for (k = 0; k < 30; k++)
            SKEIN_ASSERT_OK(skein_fiber_set_step(s, &ws, u, 1.0, NULL));
    }
    skein_port_set_threads(1);
    assert_int_equal(set1.steps, set2.steps);
    assert_memory_equal(&set1.t, &set2.t, sizeof set1.t);
    assert_memory_equal(set1.fiber, set2.fiber, sizeof(skein_fiber) * NF);
}

/* The `skein run` model: save_state / load_state continue bit-identically; series row and
 * header agree in column count. */
static void model_checkpoint_round_trip(void **state)
{
    static skein_cfg cfg;
    static const char ini[] =
        "[run]\ndt = 0.05\nt_final = 10\n[periphery]\nshape = none\n[fibers]\nnodes = 12\nmotor_force = 0.225\n"
        "perturbation = 1e-2\n[fiber]\nanchor = 0 0 0\ndirection = 0 0 1\n[fiber]\nanchor = 3 0 0\ndirection = 1 0 1\n"
        "[point_force]\nposition = 1 1 1\nforce = 0 0.1 0\n";
    char err[SKEIN_CFG_ERR_MAX], row1[4096], row2[4096];
    void *m1 = NULL, *m2 = NULL;
    unsigned char *buf;
    size_t len;
    int k, commas_h = 0, commas_r = 0;
    const char *h;
    (void)state;
    skein_test_allow_heap(1);
    assert_int_equal(skein_cfg_load_string("t.ini", ini, &cfg, err, sizeof err), 0);
    assert_int_equal(skein_model_cell.create(&cfg, &m1, err, sizeof err), 0);
    assert_int_equal(skein_model_cell.create(&cfg, &m2, err, sizeof err), 0);
    for (k = 0; k < 5; k++)
        assert_int_equal(skein_model_cell.step(m1, 10.0, err, sizeof err), 0);
    len = skein_model_cell.state_bytes(m1);
    buf = (unsigned char *)skein_test_alloc(len);
    assert_int_equal(skein_model_cell.save_state(m1, buf, len), 0);
    assert_int_equal(skein_model_cell.load_state(m2, buf, len), 0);
    buf[0] ^= 1;
    assert_int_not_equal(skein_model_cell.load_state(m2, buf, len), 0);
    buf[0] ^= 1;
    for (k = 0; k < 5; k++) {
        assert_int_equal(skein_model_cell.step(m1, 10.0, err, sizeof err), 0);
        assert_int_equal(skein_model_cell.step(m2, 10.0, err, sizeof err), 0);
    }
    assert_int_equal(skein_model_cell.series_row(m1, row1, sizeof row1), 0);
    assert_int_equal(skein_model_cell.series_row(m2, row2, sizeof row2), 0);
    assert_string_equal(row1, row2);
    h = skein_model_cell.series_header(m1);
    for (k = 0; h[k]; k++)
        commas_h += h[k] == ',';
    for (k = 0; row1[k]; k++)
        commas_r += row1[k] == ',';
    assert_int_equal(commas_h, commas_r);
    assert_non_null(strstr(h, "tip_x,tip_y,tip_z"));
    skein_test_free(buf);
    skein_model_cell.destroy(m1);
    skein_model_cell.destroy(m2);
    skein_test_allow_heap(0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(disc_operators_are_exact),
        cmocka_unit_test(straight_fiber_follower_tension_exact),
        cmocka_unit_test(straight_fiber_axial_flow_exact_sbt_drag),
        cmocka_unit_test(beam_relaxation_rates_match_theory),
        cmocka_unit_test(greenhill_buckling_threshold),
        cmocka_unit_test(euler_tip_load_buckling),
        cmocka_unit_test(flutter_threshold_and_frequency),
        cmocka_unit_test(convergence_in_dt_is_first_order),
        cmocka_unit_test(convergence_in_dt_is_second_order_bdf2),
        cmocka_unit_test(convergence_in_n_is_spectral),
        cmocka_unit_test(length_error_bounded_long_run),
        cmocka_unit_test(block_apply_matches_factored_solve),
        cmocka_unit_test(adaptive_controller_and_dt_min),
        cmocka_unit_test(params_are_validated),
        cmocka_unit_test(set_is_bit_identical_across_threads),
        cmocka_unit_test(model_checkpoint_round_trip),
    };
    return cmocka_run_group_tests_name("fiber", tests, 0, 0);
}
