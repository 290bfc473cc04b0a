/* Shared by tests/test_fiber.c and tests/bench_fiber.c (static helpers, host side):
 *  - an independent linear stability analysis of the straight clamped-free fiber under a
 *    distributed follower force (alpha = 0) or dead load (alpha = -1), by the exact power
 *    series of  y'''' + S (1 - s) y'' + alpha S y' + Lam y = 0,  y(0) = y'(0) = 0,
 *    y''(1) = y'''(1) = 0  (s in units of L, Lam = lambda zeta_perp L^4 / E, S = sigma L^3 / E);
 *  - measurement of the leading eigenvalue of the skein time stepper from a simulated tip
 *    history (two-term linear recurrence fitted by least squares, then undoing the backward
 *    Euler map mu = 1 / (1 - lambda dt)), so the measured lambda has no time-step error. */
#ifndef SKEIN_TESTS_FIBER_ANALYSIS_H
#define SKEIN_TESTS_FIBER_ANALYSIS_H

#include <complex.h>
#include <math.h>
#include <string.h>
#include "skein_fiber.h"

#define FA_TERMS 220

/* det [[y1''(1), y2''(1)], [y1'''(1), y2'''(1)]] for the solutions with (y'', y''')(0) = e_1, e_2 */
static double complex fa_det(double S, double alpha, double complex lam)
{
    double complex a[FA_TERMS], d2[2], d3[2];
    int c, n;
    for (c = 0; c < 2; c++) {
        for (n = 0; n < FA_TERMS; n++)
            a[n] = 0;
        a[2 + c] = 1;
        for (n = 0; n + 4 < FA_TERMS; n++)
            a[n + 4] = -(S * ((n + 2.0) * (n + 1.0) * a[n + 2] - (n + 1.0) * n * a[n + 1]) +
                         alpha * S * (n + 1.0) * a[n + 1] + lam * a[n]) /
                       ((n + 4.0) * (n + 3.0) * (n + 2.0) * (n + 1.0));
        d2[c] = d3[c] = 0;
        for (n = 2; n < FA_TERMS; n++) {
            d2[c] += (double)n * (n - 1) * a[n];
            if (n >= 3)
                d3[c] += (double)n * (n - 1) * (n - 2) * a[n];
        }
    }
    return d2[0] * d3[1] - d2[1] * d3[0];
}

/* Static buckling load of the dead-loaded column (Lam = 0): Greenhill's q L^3 / E. */
static double fa_greenhill(void)
{
    double q = 7.5;
    int it;
    for (it = 0; it < 60; it++) {
        double h = 1e-6, f = creal(fa_det(q, -1, 0)), f2 = creal(fa_det(q + h, -1, 0));
        double dq = f * h / (f2 - f);
        q -= dq;
        if (fabs(dq) < 1e-13)
            break;
    }
    return q;
}

/* Hopf point of the follower-loaded fiber: S with a pure imaginary Lam = i Om. */
static void fa_hopf(double *S_out, double *Om_out)
{
    double S = 76, Om = 190;
    int it;
    for (it = 0; it < 80; it++) {
        double h = 1e-6;
        double complex F = fa_det(S, 0, I * Om);
        double complex FS = (fa_det(S + h, 0, I * Om) - F) / h, FO = (fa_det(S, 0, I * (Om + h)) - F) / h;
        double a = creal(FS), b = creal(FO), c = cimag(FS), d = cimag(FO), det = a * d - b * c;
        double dS = (creal(F) * d - b * cimag(F)) / det, dO = (a * cimag(F) - c * creal(F)) / det;
        S -= dS;
        Om -= dO;
        if (fabs(dS) + fabs(dO) < 1e-11)
            break;
    }
    *S_out = S;
    *Om_out = Om;
}

/* Fiber parameters in units L = 1, E = 1, zeta_perp = 1 (SBT mobility). */
static void fa_unit_params(skein_fiber_params *p, int n)
{
    double c;
    skein_fiber_params_default(p);
    p->nodes = n;
    p->length = 1;
    p->bending_rigidity = 1;
    p->motor_force = 0; /* unloaded unless a test sets it */
    c = log(exp(1.0) * p->radius * p->radius);
    p->viscosity = (2.0 - c) / (8.0 * 3.14159265358979323846); /* perp mobility = 1 */
}

static skein_fiber_disc fa_disc;
static skein_fiber_block fa_block;
static skein_fiber fa_fib;
static double fa_hist[400000];
static int fa_order = 1; /* time_order of the stepper used by fa_measure */

/* Leading eigenvalue of the discrete (in s) linearised dynamics at load S: follower
 * (dead = 0, motor_force = S), distributed dead load (dead = 1, body force -S dir) or tip
 * dead load (dead = 2, tip force -S dir). complex_pair:
 * fit a 2-term recurrence (oscillatory), else 1-term. Returns 0 on success. */
static int fa_measure(int n, double S, int dead, int complex_pair, double dt, long transient, long window,
                      double *re, double *im)
{
    skein_fiber_params p;
    double z[SKEIN_FIBER_UNKNOWNS], a0[3] = {0, 0, 0}, dir[3] = {0, 0, 1}, ex[3] = {1, 0, 0}, tip[3];
    long k, total = transient + window;
    if (total > (long)(sizeof fa_hist / sizeof fa_hist[0]))
        return -1;
    fa_unit_params(&p, n);
    p.time_order = fa_order;
    if (dead == 2)
        p.tip_force[2] = -S; /* dead point load at the tip */
    else if (dead)
        p.body_force[2] = -S;
    else
        p.motor_force = S;
    if (skein_fiber_disc_init(&fa_disc, n, 1.0) || skein_fiber_init(&fa_fib, &fa_disc, a0, dir) ||
        skein_fiber_add_mode(&fa_fib, &fa_disc, 1, 1e-7, ex))
        return -1;
    for (k = 0; k < total; k++) {
        if (skein_fiber_block_build(&fa_disc, &p, &fa_fib, dt, &fa_block) ||
            skein_fiber_block_solve(&fa_block, NULL, z))
            return -1;
        skein_fiber_block_update(&fa_disc, &fa_block, &fa_fib, z, &fa_fib);
        skein_fiber_tip(&fa_disc, &fa_fib, tip);
        fa_hist[k] = tip[0];
    }
    {
        const double *x = fa_hist + transient;
        /* normalise to avoid under/overflow of the normal equations */
        double scale = 0;
        double complex mu;
        for (k = 0; k < window; k++)
            if (fabs(x[k]) > scale)
                scale = fabs(x[k]);
        scale = scale > 0 ? 1.0 / scale : 1.0;
        if (complex_pair) {
            double s11 = 0, s12 = 0, s22 = 0, r1 = 0, r2 = 0, det, a, b;
            for (k = 0; k + 2 < window; k++) {
                double x0 = x[k] * scale, x1 = x[k + 1] * scale, x2 = x[k + 2] * scale;
                s11 += x1 * x1;
                s12 += x1 * x0;
                s22 += x0 * x0;
                r1 += x2 * x1;
                r2 += x2 * x0;
            }
            det = s11 * s22 - s12 * s12;
            a = (r1 * s22 - s12 * r2) / det;
            b = (s11 * r2 - s12 * r1) / det;
            /* mu^2 - a mu - b = 0, root with positive imaginary part */
            mu = 0.5 * (a + csqrt((double complex)(a * a + 4 * b)));
            if (cimag(mu) < 0)
                mu = conj(mu);
        } else {
            double num = 0, den = 0;
            for (k = 0; k + 1 < window; k++) {
                num += x[k + 1] * scale * x[k] * scale;
                den += x[k] * scale * x[k] * scale;
            }
            mu = num / den;
        }
        {
            /* BE: exact inverse of mu = 1 / (1 - lambda dt) for the implicit part; BDF2: the
             * principal root ~ exp(lambda dt) */
            double complex lam = fa_order == 2 ? clog(mu) / dt : (1.0 - 1.0 / mu) / dt;
            *re = creal(lam);
            *im = cimag(lam);
        }
    }
    return 0;
}

#endif
