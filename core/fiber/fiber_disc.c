/* Fiber discretisation: Chebyshev integration operators with the clamped/free boundary
 * conditions built in (see skein_fiber.h and docs/fibers.md). Built once per (n, L) in
 * coefficient space, where integration is exact, then sampled at the output points. */
#include <math.h>
#include <string.h>
#include "skein_fiber.h"
#include "../base/elem.h"

#define NC (SKEIN_FIBER_NODES + 5) /* coefficients after four integrations, plus slack */

static const double PI_ = 3.14159265358979323846;

/* Chebyshev coefficients c[0..n-1] (f = sum c_k T_k) of the interpolant through values at
 * the first-kind points x_j = -skein_cos(pi (j + 1/2) / n), by discrete orthogonality. */
static void values_to_coeffs(int n, const double *v, double *c)
{
    int k, j;
    for (k = 0; k < n; k++) {
        double acc = 0;
        for (j = 0; j < n; j++) {
            double th = PI_ * (j + 0.5) / n;
            /* T_k(-cos th) = (-1)^k skein_cos(k th) */
            acc += v[j] * skein_cos(k * th);
        }
        acc *= (k % 2 ? -1.0 : 1.0) * 2.0 / n;
        c[k] = k == 0 ? 0.5 * acc : acc;
    }
}

/* In place: c (degree deg, arrays length NC) -> coefficients of int_{-1}^x f times h
 * (h = L/2 converts to arclength). Returns the new degree. */
static int integrate_from_left(double *c, int deg, double h)
{
    double b[NC];
    int k;
    double sum = 0;
    memset(b, 0, sizeof b);
    for (k = 1; k <= deg + 1; k++) {
        double cm = c[k - 1] * (k == 1 ? 2.0 : 1.0);
        double cp = k + 1 <= deg ? c[k + 1] : 0.0;
        b[k] = (cm - cp) / (2.0 * k);
    }
    for (k = 1; k <= deg + 1; k++)
        sum += (k % 2 ? -b[k] : b[k]);
    b[0] = -sum; /* value 0 at x = -1 */
    for (k = 0; k <= deg + 1; k++)
        c[k] = h * b[k];
    for (k = deg + 2; k < NC; k++)
        c[k] = 0;
    return deg + 1;
}

/* In place: c -> coefficients of int_x^{1} f times h. */
static int integrate_from_right(double *c, int deg, double h)
{
    int k, nd = integrate_from_left(c, deg, h);
    double at_right = 0;
    for (k = 0; k <= nd; k++)
        at_right += c[k];
    for (k = 0; k <= nd; k++)
        c[k] = -c[k];
    c[0] += at_right;
    return nd;
}

static double cheb_eval(const double *c, int deg, double x)
{
    /* Clenshaw */
    double b1 = 0, b2 = 0;
    int k;
    for (k = deg; k >= 1; k--) {
        double b0 = 2.0 * x * b1 - b2 + c[k];
        b2 = b1;
        b1 = b0;
    }
    return x * b1 - b2 + c[0];
}

skein_status skein_fiber_disc_init(skein_fiber_disc *d, int n, double length)
{
    double xp[SKEIN_FIBER_POINTS];
    double e[SKEIN_FIBER_NODES];
    double c[NC];
    double h;
    int p, m, deg;
    if (!d || n < 4 || !(length > 0) || !isfinite(length))
        return SKEIN_ERR_ARG;
    if (n > SKEIN_FIBER_NODES)
        return SKEIN_ERR_LIMIT;
    memset(d, 0, sizeof *d);
    d->n = n;
    d->length = length;
    h = 0.5 * length;
    xp[0] = -1.0;
    for (m = 0; m < n; m++)
        xp[m + 1] = -skein_cos(PI_ * (m + 0.5) / n);
    xp[n + 1] = 1.0;
    for (p = 0; p < n + 2; p++)
        d->s[p] = h * (1.0 + xp[p]);
    d->s[0] = 0.0;
    d->s[n + 1] = length;

    for (p = 0; p < n + 2; p++) {
        double sp = d->s[p];
        d->tip_xss[p] = -(length - sp);
        d->tip_xs[p] = -(length * sp - 0.5 * sp * sp);
        d->tip_x[p] = -(0.5 * length * sp * sp - sp * sp * sp / 6.0);
    }
    for (m = 0; m < n; m++) {
        memset(e, 0, sizeof e);
        e[m] = 1.0;
        memset(c, 0, sizeof c);
        values_to_coeffs(n, e, c);
        deg = n - 1;
        /* tension: T = -I_L Q */
        {
            double ct[NC];
            int dt_;
            memcpy(ct, c, sizeof c);
            dt_ = integrate_from_right(ct, deg, h);
            for (p = 0; p < n + 2; p++)
                d->ten[p][m] = -cheb_eval(ct, dt_, xp[p]);
        }
        /* quadrature weight of node m: int_0^L l_m(s) ds */
        {
            double cq[NC];
            int dq;
            memcpy(cq, c, sizeof c);
            dq = integrate_from_left(cq, deg, h);
            d->w[m] = cheb_eval(cq, dq, 1.0);
        }
        /* X_sss = -I_L W */
        deg = integrate_from_right(c, deg, h);
        for (p = 0; p < n + 2; p++)
            d->xsss[p][m] = -cheb_eval(c, deg, xp[p]);
        /* X_ss = I_L I_L W */
        deg = integrate_from_right(c, deg, h);
        for (p = 0; p < n + 2; p++)
            d->xss[p][m] = cheb_eval(c, deg, xp[p]);
        /* X_s - tau0 = I_0 X_ss */
        deg = integrate_from_left(c, deg, h);
        for (p = 0; p < n + 2; p++)
            d->xs[p][m] = cheb_eval(c, deg, xp[p]);
        /* X - anchor - s tau0 = I_0 (X_s - tau0) */
        deg = integrate_from_left(c, deg, h);
        for (p = 0; p < n + 2; p++)
            d->x[p][m] = cheb_eval(c, deg, xp[p]);
    }
    return SKEIN_OK;
}
