/* Shared by tests/test_wall.c and tests/bench_stokes.c (static helpers, host side): the
 * exact wall response ("image") of a point force F at x0 inside a no-slip sphere of radius a,
 * by Lamb's general solution (Lamb 1932 s. 335; Happel & Brenner 1965 s. 3.2):
 *   u = sum_n [ curl(x chi_n) + grad Phi_n + (n+3)/(2 mu (n+1)(2n+3)) r^2 grad p_n
 *               - n/(mu (n+1)(2n+3)) x p_n ],
 * chi_n, Phi_n, p_n interior solid harmonics of degree n, with the coefficients of each
 * vector spherical harmonic chosen so that u = -(Stokeslet of F at x0) on r = a.
 *
 * In a frame with x0 on the polar axis and F in the (e1, e3) plane the wall data holds only
 * the azimuthal orders m = 0 (axial force) and m = 1 (transverse force), so the projections
 * are exact with SI_NAZ trapezoidal azimuths and SI_NQ Gauss-Legendre nodes in cos(theta);
 * the series is summed to degree SI_NMAX. For |x0| <= 0.96 a and targets r <= 0.995 a the
 * terms fall like (|x0| r / a^2)^n, below 1e-14 relative at n = SI_NMAX (checked by the
 * tests: the series reproduces the wall data, and Oseen's centre solution).
 * This is the exact image (Oseen 1927 gave it in closed form; Maul & Kim 1994 write it as
 * point and line singularities at the Kelvin image point); the series is our route to it. */
#ifndef SKEIN_TESTS_SPHERE_IMAGE_H
#define SKEIN_TESTS_SPHERE_IMAGE_H

#include <math.h>
#include <string.h>
#include "skein_quad.h"

#define SI_NMAX 1400
#define SI_NQ 3200
#define SI_NAZ 8
#define SI_PI 3.14159265358979323846

typedef struct sphere_image {
    double a, mu;
    double e1[3], e2[3], e3[3];   /* local frame: e3 along x0, F = ft e1 + fa e3 */
    double c;                     /* |x0| */
    /* coefficients of r^(n-1)[nY r + grad_s Y] (al), r^(n+1)(...) (be), r^n r x grad_s Y (ga)
       for Y = P_n (m = 0) and Y = sin(th) P_n'(cos th) cos/sin(phi) (m = 1) */
    double al0[SI_NMAX + 1], be0[SI_NMAX + 1], ga0[SI_NMAX + 1];
    double al1[SI_NMAX + 1], be1[SI_NMAX + 1], ga1[SI_NMAX + 1];
    double gx[SI_NQ], gw[SI_NQ];
} sphere_image;

/* P_n, P_n', P_n'' at x for n = 0..nmax (all polynomial recurrences, exact on the axis). */
static void si_legendre(int nmax, double x, double *p, double *d1, double *d2)
{
    int n;
    p[0] = 1.0; d1[0] = 0.0; d2[0] = 0.0;
    if (nmax < 1)
        return;
    p[1] = x; d1[1] = 1.0; d2[1] = 0.0;
    for (n = 1; n < nmax; n++) {
        p[n + 1] = ((2.0 * n + 1.0) * x * p[n] - n * p[n - 1]) / (n + 1.0);
        d1[n + 1] = d1[n - 1] + (2.0 * n + 1.0) * p[n];
        d2[n + 1] = d2[n - 1] + (2.0 * n + 1.0) * d1[n];
    }
}

static void si_cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Solve  al a^(n-1) n + be a^(n+1) n / (2(2n+3)) = A,
 *        al a^(n-1)   + be a^(n+1) (n+3) / (2(n+1)(2n+3)) = B   (the values at r = a). */
static void si_match(int n, double a, double A, double B, double *al, double *be)
{
    double p = pow(a, n - 1), q = pow(a, n + 1);
    double m11 = p * n, m12 = q * n / (2.0 * (2 * n + 3)), m21 = p,
           m22 = q * (n + 3.0) / (2.0 * (n + 1) * (2 * n + 3));
    double det = m11 * m22 - m12 * m21;
    *al = (A * m22 - m12 * B) / det;
    *be = (m11 * B - m21 * A) / det;
}

/* Static scratch for the Legendre tables (the struct is large already; one user at a time). */
static double si_p[SI_NMAX + 1], si_d1[SI_NMAX + 1], si_d2[SI_NMAX + 1];
static double si_acc[6][SI_NMAX + 1];

static void sphere_image_init(sphere_image *s, double a, double mu, const double x0[3],
                              const double F[3])
{
    double fa, ft, t[3], norm0[SI_NMAX + 1], norm1[SI_NMAX + 1];
    int i, j, n, k;
    memset(s, 0, sizeof *s);
    s->a = a;
    s->mu = mu;
    /* everything below is on the unit sphere (lengths / a); the velocity scales as 1/a */
    s->c = sqrt(x0[0] * x0[0] + x0[1] * x0[1] + x0[2] * x0[2]) / a;
    if (s->c > 1e-300) {
        for (k = 0; k < 3; k++)
            s->e3[k] = x0[k] / (s->c * a);
    } else {
        double fn = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
        for (k = 0; k < 3; k++)
            s->e3[k] = fn > 0.0 ? F[k] / fn : (k == 2);
    }
    fa = F[0] * s->e3[0] + F[1] * s->e3[1] + F[2] * s->e3[2];
    for (k = 0; k < 3; k++)
        t[k] = F[k] - fa * s->e3[k];
    ft = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    if (ft > 1e-14 * (fabs(fa) + ft)) {
        for (k = 0; k < 3; k++)
            s->e1[k] = t[k] / ft;
    } else {
        double h[3] = {1.0, 0.0, 0.0}, d;
        ft = 0.0;
        if (fabs(s->e3[0]) > 0.9) {
            h[0] = 0.0;
            h[1] = 1.0;
        }
        d = h[0] * s->e3[0] + h[1] * s->e3[1] + h[2] * s->e3[2];
        for (k = 0; k < 3; k++)
            t[k] = h[k] - d * s->e3[k];
        d = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
        for (k = 0; k < 3; k++)
            s->e1[k] = t[k] / d;
    }
    si_cross(s->e3, s->e1, s->e2);
    skein_quad_gauss_legendre(SI_NQ, s->gx, s->gw);
    memset(si_acc, 0, sizeof si_acc);
    memset(norm0, 0, sizeof norm0);
    memset(norm1, 0, sizeof norm1);
    for (i = 0; i < SI_NQ; i++) {
        double x = s->gx[i], st = sqrt((1.0 - x) * (1.0 + x));
        si_legendre(SI_NMAX, x, si_p, si_d1, si_d2);
        for (j = 0; j < SI_NAZ; j++) {
            double ph = 2.0 * SI_PI * j / SI_NAZ, cp = cos(ph), sp = sin(ph);
            double w = s->gw[i] * 2.0 * SI_PI / SI_NAZ;
            double y[3] = {st * cp, st * sp, x}, r[3], r2, rr, fr, V[3];
            double er[3] = {st * cp, st * sp, x}, et[3] = {x * cp, x * sp, -st},
                   ep[3] = {-sp, cp, 0.0};
            double Vr, Vt, Vp;
            r[0] = y[0];
            r[1] = y[1];
            r[2] = y[2] - s->c;
            r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            rr = sqrt(r2);
            fr = ft * r[0] + fa * r[2];
            /* minus the Stokeslet: the image cancels it on the wall */
            V[0] = -(ft / rr + fr * r[0] / (r2 * rr)) / (8.0 * SI_PI * mu);
            V[1] = -(fr * r[1] / (r2 * rr)) / (8.0 * SI_PI * mu);
            V[2] = -(fa / rr + fr * r[2] / (r2 * rr)) / (8.0 * SI_PI * mu);
            Vr = V[0] * er[0] + V[1] * er[1] + V[2] * er[2];
            Vt = V[0] * et[0] + V[1] * et[1] + V[2] * et[2];
            Vp = V[0] * ep[0] + V[1] * ep[1] + V[2] * ep[2];
            for (n = 1; n <= SI_NMAX; n++) {
                /* m = 0: Y = P_n, grad_s Y = theta^ dP/dth, dP/dth = -st P_n' */
                double Y0 = si_p[n], dY0 = -st * si_d1[n];
                /* m = 1: Y = st P_n' cos(phi); dY/dth = x P_n' - st^2 P_n'';
                   grad_s Y = theta^ dY cos - phi^ P_n' sin; toroidal from Y sin(phi):
                   r x grad_s = phi^ dY sin - theta^ P_n' cos */
                double Y1 = st * si_d1[n], dY1 = x * si_d1[n] - st * st * si_d2[n];
                si_acc[0][n] += w * Vr * Y0;
                si_acc[1][n] += w * Vt * dY0;
                si_acc[2][n] += w * Vp * dY0;
                si_acc[3][n] += w * Vr * Y1 * cp;
                si_acc[4][n] += w * (Vt * dY1 * cp - Vp * si_d1[n] * sp);
                si_acc[5][n] += w * (Vp * dY1 * sp - Vt * si_d1[n] * cp);
                if (j == 0) {
                    norm0[n] += s->gw[i] * 2.0 * SI_PI * Y0 * Y0;
                    norm1[n] += s->gw[i] * SI_PI * Y1 * Y1;  /* int cos^2 = pi */
                }
            }
        }
    }
    for (n = 1; n <= SI_NMAX; n++) {
        double nn = n * (n + 1.0);
        /* |grad_s Y|^2 integrates to n(n+1) int Y^2 */
        si_match(n, 1.0, si_acc[0][n] / norm0[n], si_acc[1][n] / (nn * norm0[n]), &s->al0[n],
                 &s->be0[n]);
        s->ga0[n] = si_acc[2][n] / (nn * norm0[n]);
        si_match(n, 1.0, si_acc[3][n] / norm1[n], si_acc[4][n] / (nn * norm1[n]), &s->al1[n],
                 &s->be1[n]);
        s->ga1[n] = si_acc[5][n] / (nn * norm1[n]);
    }
}

/* u = image velocity at target p (accumulated: u += ...). */
static void sphere_image_eval(const sphere_image *s, const double p[3], double u[3])
{
    double l[3], r, x, st, ph, cp, sp, ur = 0.0, ut = 0.0, up = 0.0, er[3], et[3], ep[3];
    double rn1, rn, rn3;
    int n, k;
    for (k = 0; k < 3; k++)
        l[k] = 0.0;
    for (k = 0; k < 3; k++) {
        l[0] += p[k] * s->e1[k] / s->a;
        l[1] += p[k] * s->e2[k] / s->a;
        l[2] += p[k] * s->e3[k] / s->a;
    }
    r = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    st = hypot(l[0], l[1]) / (r > 0.0 ? r : 1.0);
    x = r > 0.0 ? l[2] / r : 1.0;
    ph = atan2(l[1], l[0]);
    cp = cos(ph);
    sp = sin(ph);
    si_legendre(SI_NMAX, x, si_p, si_d1, si_d2);
    rn1 = 1.0;  /* r^(n-1) */
    for (n = 1; n <= SI_NMAX; n++) {
        double Y0 = si_p[n], dY0 = -st * si_d1[n];
        double Y1 = st * si_d1[n], dY1 = x * si_d1[n] - st * st * si_d2[n];
        double k2 = (n + 3.0) / (n + 1.0);
        double pr, pg;  /* radial and grad_s coefficients of the poloidal part */
        rn = rn1 * r;
        rn3 = rn * r;
        /* m = 0 */
        pr = s->al0[n] * rn1 * n + s->be0[n] * rn3 * n / (2.0 * (2 * n + 3));
        pg = s->al0[n] * rn1 + s->be0[n] * rn3 * k2 / (2.0 * (2 * n + 3));
        ur += pr * Y0;
        ut += pg * dY0;
        up += s->ga0[n] * rn * dY0;
        /* m = 1 */
        pr = s->al1[n] * rn1 * n + s->be1[n] * rn3 * n / (2.0 * (2 * n + 3));
        pg = s->al1[n] * rn1 + s->be1[n] * rn3 * k2 / (2.0 * (2 * n + 3));
        ur += pr * Y1 * cp;
        ut += pg * dY1 * cp - s->ga1[n] * rn * si_d1[n] * cp;
        up += -pg * si_d1[n] * sp + s->ga1[n] * rn * dY1 * sp;
        rn1 = rn;
    }
    er[0] = st * cp; er[1] = st * sp; er[2] = x;
    et[0] = x * cp; et[1] = x * sp; et[2] = -st;
    ep[0] = -sp; ep[1] = cp; ep[2] = 0.0;
    for (k = 0; k < 3; k++) {
        l[k] = (ur * er[k] + ut * et[k] + up * ep[k]) / s->a;
    }
    for (k = 0; k < 3; k++)
        u[k] += l[0] * s->e1[k] + l[1] * s->e2[k] + l[2] * s->e3[k];
}

#endif
