/* Elastic energy of fibers and curves: spectral (from the fiber's own representation, or
 * Chebyshev-Lobatto samples of any curve) and the 2nd-order finite-difference estimate
 * from equispaced positions that the paper's codes used. Also the per-fiber polarity. */
#include <math.h>
#include "skein_analysis.h"
#include "../base/elem.h"

#define PI_ 3.14159265358979323846

double skein_analysis_energy_spectral(const skein_fiber_disc *d, const skein_fiber *f, size_t count,
                                      double e)
{
    double sum = 0;
    size_t i;
    for (i = 0; i < count; i++)
        sum += skein_fiber_energy(d, &f[i], e);
    return sum;
}

skein_status skein_analysis_resample_points(const double *s, const double *pts, int np, double length,
                                            int m, double *out)
{
    double bw[SKEIN_ANALYSIS_MAX_CURVE], scale;
    int j, k, q;
    if (!s || !pts || !out || np < 2 || m < 3 || !(length > 0))
        return SKEIN_ERR_ARG;
    if (m > SKEIN_ANALYSIS_MAX_CURVE || np > SKEIN_ANALYSIS_MAX_CURVE)
        return SKEIN_ERR_LIMIT;
    /* barycentric weights; the 4/L factor per difference keeps the products O(1) (the
       capacity of an interval of length L is L/4), so nothing under- or overflows */
    scale = 4.0 / length;
    for (j = 0; j < np; j++) {
        double w = 1;
        for (k = 0; k < np; k++)
            if (k != j) {
                if (s[j] == s[k])
                    return SKEIN_ERR_ARG;
                w *= (s[j] - s[k]) * scale;
            }
        bw[j] = 1.0 / w;
    }
    for (q = 0; q < m; q++) {
        double sq = length * q / (m - 1), num[3] = {0, 0, 0}, den = 0;
        int hit = -1;
        for (j = 0; j < np; j++)
            if (sq == s[j]) {
                hit = j;
                break;
            }
        if (hit >= 0) {
            for (k = 0; k < 3; k++)
                out[3 * q + k] = pts[3 * hit + k];
            continue;
        }
        for (j = 0; j < np; j++) {
            double c = bw[j] / (sq - s[j]);
            den += c;
            for (k = 0; k < 3; k++)
                num[k] += c * pts[3 * j + k];
        }
        for (k = 0; k < 3; k++)
            out[3 * q + k] = num[k] / den;
    }
    return SKEIN_OK;
}

skein_status skein_analysis_fiber_resample(const skein_fiber_disc *d, const skein_fiber *f, int m,
                                           double *pts)
{
    double xo[3 * SKEIN_FIBER_POINTS];
    if (!d || !f || !pts || m < 3)
        return SKEIN_ERR_ARG;
    skein_fiber_eval(d, f, 0, xo);
    return skein_analysis_resample_points(d->s, xo, d->n + 2, d->length, m, pts);
}

static double curv(const double *pts, int k, double h)
{
    double s = 0;
    int c;
    for (c = 0; c < 3; c++) {
        double v = pts[3 * (k + 1) + c] - 2 * pts[3 * k + c] + pts[3 * (k - 1) + c];
        s += v * v;
    }
    return sqrt(s) / (h * h);
}

skein_status skein_analysis_energy_fd(const double *pts, int m, double h, double e, double *energy)
{
    double sum = 0, k0, k1;
    int k;
    if (!pts || !energy || m < 4 || !(h > 0))
        return SKEIN_ERR_ARG;
    for (k = 1; k < m - 1; k++) {
        double c = curv(pts, k, h);
        sum += c * c;
    }
    /* the three-point stencil has no value at the ends: linear extrapolation keeps the
       trapezoidal rule second order */
    k0 = 2 * curv(pts, 1, h) - curv(pts, 2, h);
    k1 = 2 * curv(pts, m - 2, h) - curv(pts, m - 3, h);
    sum += 0.5 * (k0 * k0 + k1 * k1);
    *energy = 0.5 * e * h * sum;
    return SKEIN_OK;
}

skein_status skein_analysis_energy_fd_fibers(const skein_fiber_disc *d, const skein_fiber *f,
                                             size_t count, int m, double e, double *energy)
{
    double pts[3 * SKEIN_ANALYSIS_MAX_CURVE], sum = 0, one;
    size_t i;
    skein_status st;
    if (!d || !f || !energy || m < 4)
        return SKEIN_ERR_ARG;
    if (m > SKEIN_ANALYSIS_MAX_CURVE)
        return SKEIN_ERR_LIMIT;
    for (i = 0; i < count; i++) {
        if ((st = skein_analysis_fiber_resample(d, &f[i], m, pts)) != SKEIN_OK)
            return st;
        if ((st = skein_analysis_energy_fd(pts, m, d->length / (m - 1), e, &one)) != SKEIN_OK)
            return st;
        sum += one;
    }
    *energy = sum;
    return SKEIN_OK;
}

/* y = D x per component for the Chebyshev-Lobatto differentiation matrix on [-1, 1]
   (Trefethen, Spectral Methods in MATLAB, cheb.m; diagonal by the negative-sum trick) */
static void cheb_diff(int m, const double *x, const double *in, double *out)
{
    int nn = m - 1, i, j, c;
    for (i = 0; i < m; i++) {
        double acc[3] = {0, 0, 0};
        double ci = (i == 0 || i == nn) ? 2.0 : 1.0;
        for (j = 0; j < m; j++) {
            double cj, dij;
            if (j == i)
                continue;
            cj = (j == 0 || j == nn) ? 2.0 : 1.0;
            dij = (ci / cj) * (((i + j) % 2) ? -1.0 : 1.0) / (x[i] - x[j]);
            for (c = 0; c < 3; c++)
                acc[c] += dij * (in[3 * j + c] - in[3 * i + c]);
        }
        for (c = 0; c < 3; c++)
            out[3 * i + c] = acc[c];
    }
}

skein_status skein_analysis_curve_energy_cheb(const double *pts, int m, double length, double e,
                                              double *energy)
{
    double x[SKEIN_ANALYSIS_MAX_CURVE], th[SKEIN_ANALYSIS_MAX_CURVE], w[SKEIN_ANALYSIS_MAX_CURVE];
    double d1[3 * SKEIN_ANALYSIS_MAX_CURVE], d2[3 * SKEIN_ANALYSIS_MAX_CURVE], sum = 0;
    int nn = m - 1, j, k;
    if (!pts || !energy || m < 3 || !(length > 0))
        return SKEIN_ERR_ARG;
    if (m > SKEIN_ANALYSIS_MAX_CURVE)
        return SKEIN_ERR_LIMIT;
    for (j = 0; j < m; j++) {
        th[j] = PI_ * j / nn;
        x[j] = skein_cos(th[j]);
    }
    /* Clenshaw-Curtis weights (Trefethen's clencurt.m) */
    for (j = 0; j < m; j++) {
        if (j == 0 || j == nn) {
            w[j] = (nn % 2 == 0) ? 1.0 / ((double)nn * nn - 1) : 1.0 / ((double)nn * nn);
            continue;
        }
        {
            double v = 1;
            if (nn % 2 == 0) {
                for (k = 1; k < nn / 2; k++)
                    v -= 2 * skein_cos(2 * k * th[j]) / (4.0 * k * k - 1);
                v -= skein_cos(nn * th[j]) / ((double)nn * nn - 1);
            } else {
                for (k = 1; k <= (nn - 1) / 2; k++)
                    v -= 2 * skein_cos(2 * k * th[j]) / (4.0 * k * k - 1);
            }
            w[j] = 2 * v / nn;
        }
    }
    cheb_diff(m, x, pts, d1);
    cheb_diff(m, x, d1, d2);
    /* s = L (1 - x) / 2: d2/ds2 = (4 / L^2) d2/dx2, ds = (L / 2) dx */
    for (j = 0; j < m; j++) {
        double q = 0;
        for (k = 0; k < 3; k++)
            q += d2[3 * j + k] * d2[3 * j + k];
        sum += w[j] * q;
    }
    *energy = 0.5 * e * sum * (16.0 / (length * length * length * length)) * (length / 2);
    return SKEIN_OK;
}

void skein_analysis_fiber_polarity(const skein_fiber_disc *d, const skein_fiber *f, double p[3])
{
    double tip[3], v[3], dn = 0, nn = 0;
    int k;
    skein_fiber_tip(d, f, tip);
    for (k = 0; k < 3; k++) {
        v[k] = tip[k] - f->anchor[k];
        dn += v[k] * f->dir[k];
        nn += f->dir[k] * f->dir[k];
    }
    for (k = 0; k < 3; k++)
        p[k] = (v[k] - dn * f->dir[k] / nn) / d->length;
}
