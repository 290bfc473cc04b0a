/* Flow-sample and time-series measures: cortical-slab velocity statistics, energy plateau
 * (steady state) and the exponential relaxation fit of phi(t) with standard errors. */
#include <math.h>
#include "skein_analysis.h"
#include "skein_la.h"
#include "../base/elem.h"

void skein_analysis_slab_params_default(skein_analysis_slab_params *p)
{
    p->axes[0] = p->axes[1] = p->axes[2] = 1;
    p->normal[0] = p->normal[1] = 0;
    p->normal[2] = 1;
    p->thickness = 0.2;
    p->depth = 0;
    p->window = 0.75;
}

static double extent(const double axes[3], const double d[3])
{
    return 1.0 / sqrt(d[0] * d[0] / (axes[0] * axes[0]) + d[1] * d[1] / (axes[1] * axes[1]) +
                      d[2] * d[2] / (axes[2] * axes[2]));
}

skein_status skein_analysis_slab_stats(const skein_analysis_slab_params *p, size_t n, const double *x,
                                       const double *v, skein_analysis_slab *out)
{
    double Z[3], Y[3], X[3] = {1, 0, 0}, m, h, hy, sum[3] = {0, 0, 0};
    size_t i;
    long cnt = 0;
    int k;
    if (!p || !out || (n && (!x || !v)) || !(p->axes[0] > 0) || !(p->axes[1] > 0) ||
        !(p->axes[2] > 0) || !(p->thickness > 0) || !(p->depth >= 0) || !(p->window > 0))
        return SKEIN_ERR_ARG;
    m = sqrt(p->normal[0] * p->normal[0] + p->normal[1] * p->normal[1] + p->normal[2] * p->normal[2]);
    if (!(m > 0) || fabs(p->normal[0]) > 1e-9 * m)
        return SKEIN_ERR_ARG;
    for (k = 0; k < 3; k++)
        Z[k] = p->normal[k] / m;
    Z[0] = 0;
    Y[0] = Z[1] * X[2] - Z[2] * X[1];
    Y[1] = Z[2] * X[0] - Z[0] * X[2];
    Y[2] = Z[0] * X[1] - Z[1] * X[0];
    h = extent(p->axes, Z);
    hy = extent(p->axes, Y);
    for (i = 0; i < n; i++) {
        const double *q = x + 3 * i, *u = v + 3 * i;
        double qz = q[0] * Z[0] + q[1] * Z[1] + q[2] * Z[2];
        double qy = q[0] * Y[0] + q[1] * Y[1] + q[2] * Y[2];
        if (qz > h - p->depth || qz < h - p->depth - p->thickness)
            continue;
        if (fabs(q[0]) > p->window * p->axes[0] || fabs(qy) > p->window * hy)
            continue;
        sum[0] += fabs(u[0]);
        sum[1] += fabs(u[0] * Y[0] + u[1] * Y[1] + u[2] * Y[2]);
        sum[2] += fabs(u[0] * Z[0] + u[1] * Z[1] + u[2] * Z[2]);
        cnt++;
    }
    out->count = cnt;
    for (k = 0; k < 3; k++)
        out->mean_abs[k] = cnt ? sum[k] / cnt : NAN;
    return SKEIN_OK;
}

skein_status skein_analysis_plateau(size_t n, const double *t, const double *e, double window,
                                    double rtol, size_t *first, int *at_end)
{
    size_t k, j, f;
    int end = 0;
    if (!t || !e || !first || !at_end || n < 3 || !(window > 0) || !(rtol > 0))
        return SKEIN_ERR_ARG;
    for (k = 1; k < n; k++)
        if (!(t[k] > t[k - 1]))
            return SKEIN_ERR_ARG;
    f = n;
    for (k = n; k-- > 0;) {
        double st = 0, se = 0, stt = 0, ste = 0, cnt = 0, slope, mean, den;
        int holds = 0;
        if (t[k] - t[0] >= window) {
            for (j = k + 1; j-- > 0 && t[j] >= t[k] - window;) {
                st += t[j];
                se += e[j];
                stt += t[j] * t[j];
                ste += t[j] * e[j];
                cnt += 1;
            }
            if (cnt >= 3) {
                mean = se / cnt;
                den = cnt * stt - st * st;
                slope = den > 0 ? (cnt * ste - st * se) / den : 0;
                holds = fabs(slope) * window <= rtol * fabs(mean);
            }
        }
        if (k == n - 1)
            end = holds;
        if (!holds)
            break;
        f = k;
    }
    *first = f;
    *at_end = end;
    return SKEIN_OK;
}

static double rss_of(size_t n, const double *t, const double *y, const double q[3], int np)
{
    double s = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        double r = y[i] - (q[0] * skein_exp(-q[1] * t[i]) + (np == 3 ? q[2] : 0));
        s += r * r;
    }
    return s;
}

/* J^T J (column-major np x np) and J^T r at q */
static void normal_eq(size_t n, const double *t, const double *y, const double q[3], int np,
                      double *jtj, double *jtr)
{
    size_t i;
    int a, b;
    for (a = 0; a < 9; a++)
        jtj[a] = 0;
    for (a = 0; a < 3; a++)
        jtr[a] = 0;
    for (i = 0; i < n; i++) {
        double ex = skein_exp(-q[1] * t[i]), jr[3], r;
        jr[0] = ex;
        jr[1] = -q[0] * t[i] * ex;
        jr[2] = 1;
        r = y[i] - (q[0] * ex + (np == 3 ? q[2] : 0));
        for (a = 0; a < np; a++) {
            jtr[a] += jr[a] * r;
            for (b = 0; b < np; b++)
                jtj[a + np * b] += jr[a] * jr[b];
        }
    }
}

skein_status skein_analysis_exp_fit(size_t n, const double *t, const double *y, int with_offset,
                                    skein_analysis_expfit *out)
{
    int np = with_offset ? 3 : 2, it, a, ipiv[3], conv = 0;
    double q[3] = {0, 0, 0}, ymin, ymax, tmin, tmax, rss, mu = 1e-3;
    double jtj[9], jtr[3], m[9], cov[9];
    size_t i;
    if (!t || !y || !out || n < (size_t)np + 1)
        return SKEIN_ERR_ARG;
    ymin = ymax = y[0];
    tmin = tmax = t[0];
    for (i = 1; i < n; i++) {
        if (y[i] < ymin) ymin = y[i];
        if (y[i] > ymax) ymax = y[i];
        if (t[i] < tmin) tmin = t[i];
        if (t[i] > tmax) tmax = t[i];
    }
    if (!(tmax > tmin))
        return SKEIN_ERR_ARG;
    /* start: log-linear least squares on the samples above the guessed offset */
    q[2] = with_offset ? ymin - 0.05 * (ymax - ymin) : 0;
    {
        double st = 0, sl = 0, stt = 0, stl = 0, c = 0, den;
        for (i = 0; i < n; i++)
            if (y[i] - q[2] > 0) {
                double l = skein_log(y[i] - q[2]);
                st += t[i]; sl += l; stt += t[i] * t[i]; stl += t[i] * l; c += 1;
            }
        den = c * stt - st * st;
        if (c >= 2 && den > 0) {
            double slope = (c * stl - st * sl) / den;
            q[1] = -slope;
            q[0] = skein_exp((sl - slope * st) / c);
        }
        if (!(q[1] > 0) || !isfinite(q[0])) {
            q[1] = 1.0 / (tmax - tmin);
            q[0] = y[0] - q[2];
        }
    }
    rss = rss_of(n, t, y, q, np);
    for (it = 0; it < 200; it++) {
        double trial[3], rt, dq[3];
        int ok = 0, tries;
        normal_eq(n, t, y, q, np, jtj, jtr);
        for (tries = 0; tries < 30 && !ok; tries++) {
            for (a = 0; a < np * np; a++)
                m[a] = jtj[a];
            for (a = 0; a < np; a++) {
                m[a + np * a] *= 1 + mu;
                dq[a] = jtr[a];
            }
            if (skein_la_dgetrf(np, m, np, ipiv) != SKEIN_OK ||
                skein_la_dgetrs(np, 1, m, np, ipiv, dq, np) != SKEIN_OK) {
                mu *= 10;
                continue;
            }
            for (a = 0; a < 3; a++)
                trial[a] = q[a] + (a < np ? dq[a] : 0);
            rt = rss_of(n, t, y, trial, np);
            if (rt <= rss) {
                double rel = (rss - rt) / (rss > 0 ? rss : 1);
                for (a = 0; a < 3; a++)
                    q[a] = trial[a];
                rss = rt;
                mu = mu / 3 > 1e-12 ? mu / 3 : 1e-12;
                ok = 1;
                if (rel < 1e-14)
                    conv = 1;
            } else {
                mu *= 4;
            }
        }
        if (!ok || conv) {
            conv = 1;
            break;
        }
    }
    out->iterations = it;
    if (!conv || !(q[1] > 0) || !isfinite(rss))
        return SKEIN_ERR_NO_CONVERGENCE;
    normal_eq(n, t, y, q, np, jtj, jtr);
    for (a = 0; a < np * np; a++)
        m[a] = jtj[a];
    if (skein_la_dgetrf(np, m, np, ipiv) != SKEIN_OK)
        return SKEIN_ERR_SINGULAR;
    for (a = 0; a < np * np; a++)
        cov[a] = (a % (np + 1) == 0) ? 1.0 : 0.0;
    if (skein_la_dgetrs(np, np, m, np, ipiv, cov, np) != SKEIN_OK)
        return SKEIN_ERR_SINGULAR;
    {
        double s2 = rss / (double)(n - (size_t)np);
        out->phi0 = q[0];
        out->lambda = 1.0 / q[1];
        out->offset = np == 3 ? q[2] : 0;
        out->se_phi0 = sqrt(s2 * cov[0]);
        /* delta method: lambda = 1/k, d lambda = dk / k^2 */
        out->se_lambda = sqrt(s2 * cov[1 + np]) / (q[1] * q[1]);
        out->se_offset = np == 3 ? sqrt(s2 * cov[2 + 2 * np]) : 0;
        out->rms = sqrt(rss / (double)n);
        out->with_offset = with_offset ? 1 : 0;
    }
    return SKEIN_OK;
}
