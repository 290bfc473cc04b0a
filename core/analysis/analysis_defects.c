/* Defects of the surface polarity field: grid minima of |p|, refined off the grid by a
 * Nelder-Mead search in a tangent chart, merged, and classified by their winding number. */
#include <math.h>
#include "skein_analysis.h"
#include "skein_flowfit.h"
#include "analysis_internal.h"
#include "../base/elem.h"

#define PI_ 3.14159265358979323846
#define CAND_MAX 64
#define LOOP_POINTS 48

typedef struct chart {
    const skein_analysis_grid *g;
    size_t n;
    const double *pos, *pv;
    double x0[3], t1[3], t2[3];
} chart;

void skein_analysis_perp_basis(const double nr[3], double t1[3], double t2[3])
{
    double ref[3] = {1, 0, 0}, d, m;
    int k;
    if (fabs(nr[0]) > 0.9) {
        ref[0] = 0;
        ref[1] = 1;
    }
    d = ref[0] * nr[0] + ref[1] * nr[1] + ref[2] * nr[2];
    for (k = 0; k < 3; k++)
        t1[k] = ref[k] - d * nr[k];
    m = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (k = 0; k < 3; k++)
        t1[k] /= m;
    t2[0] = nr[1] * t1[2] - nr[2] * t1[1];
    t2[1] = nr[2] * t1[0] - nr[0] * t1[2];
    t2[2] = nr[0] * t1[1] - nr[1] * t1[0];
}

static void chart_init(chart *c, const skein_analysis_grid *g, size_t n, const double *pos,
                       const double *pv, const double x[3])
{
    double nr[3];
    c->g = g;
    c->n = n;
    c->pos = pos;
    c->pv = pv;
    skein_analysis_ellipsoid_project(g->axes, x, c->x0, nr);
    skein_analysis_perp_basis(nr, c->t1, c->t2);
}

static void chart_point(const chart *c, double u, double v, double out[3])
{
    double y[3], nr[3];
    int k;
    for (k = 0; k < 3; k++)
        y[k] = c->x0[k] + u * c->t1[k] + v * c->t2[k];
    skein_analysis_ellipsoid_project(c->g->axes, y, out, nr);
}

static double chart_f(const chart *c, double u, double v)
{
    double x[3], p[3];
    chart_point(c, u, v, x);
    skein_analysis_field_eval(c->g, c->n, c->pos, c->pv, x, p);
    return p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
}

/* Nelder-Mead (standard coefficients 1, 2, 1/2, 1/2) on |p|^2 in the chart */
static void refine(const chart *c, double h, double *bu, double *bv)
{
    double s[3][2] = {{0, 0}, {0, 0}, {0, 0}}, f[3];
    int it, i;
    s[1][0] = h;
    s[2][1] = h;
    for (i = 0; i < 3; i++)
        f[i] = chart_f(c, s[i][0], s[i][1]);
    for (it = 0; it < 300; it++) {
        int lo = 0, hi = 0, mid;
        double cen[2], r[2], fr, size;
        for (i = 1; i < 3; i++) {
            if (f[i] < f[lo])
                lo = i;
            if (f[i] > f[hi])
                hi = i;
        }
        if (lo == hi)
            hi = (lo + 1) % 3;
        mid = 3 - lo - hi;
        size = fabs(s[hi][0] - s[lo][0]) + fabs(s[hi][1] - s[lo][1]) + fabs(s[mid][0] - s[lo][0]) +
               fabs(s[mid][1] - s[lo][1]);
        if (size < 1e-9 * h)
            break;
        cen[0] = 0.5 * (s[lo][0] + s[mid][0]);
        cen[1] = 0.5 * (s[lo][1] + s[mid][1]);
        r[0] = 2 * cen[0] - s[hi][0];
        r[1] = 2 * cen[1] - s[hi][1];
        fr = chart_f(c, r[0], r[1]);
        if (fr < f[lo]) {
            double e[2] = {3 * cen[0] - 2 * s[hi][0], 3 * cen[1] - 2 * s[hi][1]};
            double fe = chart_f(c, e[0], e[1]);
            if (fe < fr) {
                s[hi][0] = e[0]; s[hi][1] = e[1]; f[hi] = fe;
            } else {
                s[hi][0] = r[0]; s[hi][1] = r[1]; f[hi] = fr;
            }
        } else if (fr < f[mid]) {
            s[hi][0] = r[0]; s[hi][1] = r[1]; f[hi] = fr;
        } else {
            double k[2] = {0.5 * (cen[0] + s[hi][0]), 0.5 * (cen[1] + s[hi][1])};
            double fk = chart_f(c, k[0], k[1]);
            if (fk < f[hi]) {
                s[hi][0] = k[0]; s[hi][1] = k[1]; f[hi] = fk;
            } else {
                for (i = 0; i < 3; i++)
                    if (i != lo) {
                        s[i][0] = 0.5 * (s[i][0] + s[lo][0]);
                        s[i][1] = 0.5 * (s[i][1] + s[lo][1]);
                        f[i] = chart_f(c, s[i][0], s[i][1]);
                    }
            }
        }
    }
    {
        int lo = 0;
        for (i = 1; i < 3; i++)
            if (f[i] < f[lo])
                lo = i;
        *bu = s[lo][0];
        *bv = s[lo][1];
    }
}

skein_status skein_analysis_winding(const skein_analysis_grid *g, size_t n, const double *pos,
                                    const double *pv, const double x0[3], double r, int *index)
{
    chart c;
    double prev = 0, total = 0;
    int k;
    if (!g || !x0 || !index || !(r > 0) || (pos && (!pv || n == 0)))
        return SKEIN_ERR_ARG;
    chart_init(&c, g, n, pos, pv, x0);
    for (k = 0; k <= LOOP_POINTS; k++) {
        double a = 2 * PI_ * (k % LOOP_POINTS) / LOOP_POINTS, x[3], p[3], p1, p2, ang;
        chart_point(&c, r * skein_cos(a), r * skein_sin(a), x);
        skein_analysis_field_eval(g, n, pos, pv, x, p);
        p1 = p[0] * c.t1[0] + p[1] * c.t1[1] + p[2] * c.t1[2];
        p2 = p[0] * c.t2[0] + p[1] * c.t2[1] + p[2] * c.t2[2];
        if (p1 == 0 && p2 == 0)
            return SKEIN_ERR_GEOMETRY;
        ang = skein_atan2(p2, p1);
        if (k > 0) {
            double d = ang - prev;
            while (d > PI_)
                d -= 2 * PI_;
            while (d < -PI_)
                d += 2 * PI_;
            total += d;
        }
        prev = ang;
    }
    *index = (int)floor(total / (2 * PI_) + 0.5);
    return SKEIN_OK;
}

static int cell_of(const skein_analysis_grid *g, int row, int col)
{
    return skein_analysis_grid_cell(g, row, col);
}

static int is_grid_min(const skein_analysis_grid *g, int i, int j)
{
    int di, dj, c = i * g->n_phi + j;
    for (di = -1; di <= 1; di++)
        for (dj = -1; dj <= 1; dj++) {
            int q;
            if (!di && !dj)
                continue;
            q = cell_of(g, i + di, j + dj);
            if (q != c && g->pmag[q] < g->pmag[c])
                return 0;
        }
    return 1;
}

static double dist2(const double a[3], const double b[3])
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return dx * dx + dy * dy + dz * dz;
}

/* (value, index) order: a strict total order, so ties never depend on anything but indices */
static int before(double va, int ia, double vb, int ib)
{
    return va < vb || (va == vb && ia < ib);
}

skein_status skein_analysis_find_defects(const skein_analysis_grid *g, size_t n, const double *pos,
                                         const double *pv, double threshold, double merge,
                                         double loop_r, skein_analysis_defects *out)
{
    double cx[CAND_MAX][3], cm[CAND_MAX], pmax = 0, merge2, lastv = -1;
    int nc = 0, c, lasti = -1, k, i;
    skein_status ret = SKEIN_OK;
    if (!g || !out || !(threshold > 0) || (pos && (!pv || n == 0)))
        return SKEIN_ERR_ARG;
    if (merge <= 0)
        merge = 1.5 * g->width;
    if (loop_r <= 0)
        loop_r = 0.5 * g->width;
    merge2 = merge * merge;
    out->count = 0;
    out->index_sum = 0;
    out->candidates = 0;
    for (c = 0; c < g->cells; c++)
        if (g->pmag[c] > pmax)
            pmax = g->pmag[c];
    /* grid minima in increasing (|p|, cell) order; one within `merge` of a kept one is the
       same defect seen from another cell (rings of equal minima around a pole, plateaus) */
    for (;;) {
        int best = -1;
        for (c = 0; c < g->cells; c++) {
            double v = g->pmag[c];
            if (!(v <= threshold * pmax) || (lasti >= 0 && !before(lastv, lasti, v, c)))
                continue;
            if (best >= 0 && !before(v, c, g->pmag[best], best))
                continue;
            if (!is_grid_min(g, c / g->n_phi, c % g->n_phi))
                continue;
            best = c;
        }
        if (best < 0)
            break;
        lastv = g->pmag[best];
        lasti = best;
        for (k = 0; k < nc; k++)
            if (dist2(cx[k], g->x[best]) < merge2)
                break;
        if (k < nc)
            continue;
        if (nc == CAND_MAX)
            break;
        for (k = 0; k < 3; k++)
            cx[nc][k] = g->x[best][k];
        cm[nc] = g->pmag[best];
        nc++;
    }
    /* refine off the grid; accept only a move within a few widths (a shallow basin can run
       far) */
    for (i = 0; i < nc; i++) {
        chart ch;
        double bu, bv, x[3], p[3];
        chart_init(&ch, g, n, pos, pv, cx[i]);
        refine(&ch, 0.25 * g->width, &bu, &bv);
        if (bu * bu + bv * bv < 4 * g->width * g->width) {
            chart_point(&ch, bu, bv, x);
            skein_analysis_field_eval(g, n, pos, pv, x, p);
            for (k = 0; k < 3; k++)
                cx[i][k] = x[k];
            cm[i] = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        }
    }
    /* merge refined candidates that converged to one point (keep the lower |p|) */
    for (i = 0; i < nc; i++)
        for (k = i + 1; k < nc; k++)
            if (cm[k] >= 0 && cm[i] >= 0 && dist2(cx[i], cx[k]) < 0.25 * merge2) {
                if (cm[k] < cm[i]) {
                    cm[i] = cm[k];
                    cx[i][0] = cx[k][0]; cx[i][1] = cx[k][1]; cx[i][2] = cx[k][2];
                }
                cm[k] = -1;
            }
    for (i = 0; i < nc; i++) {
        double r = loop_r, dmin = INFINITY;
        int idx, pos_in, q;
        skein_status st;
        if (cm[i] < 0)
            continue;
        out->candidates++;
        for (k = 0; k < nc; k++)
            if (k != i && cm[k] >= 0 && dist2(cx[i], cx[k]) < dmin)
                dmin = dist2(cx[i], cx[k]);
        if (dmin < INFINITY && r > 0.4 * sqrt(dmin))
            r = 0.4 * sqrt(dmin);
        st = skein_analysis_winding(g, n, pos, pv, cx[i], r, &idx);
        if (st != SKEIN_OK || idx == 0)
            continue;
        if (out->count == SKEIN_ANALYSIS_MAX_DEFECTS) {
            ret = SKEIN_ERR_LIMIT;
            continue;
        }
        /* insertion by increasing |p| */
        pos_in = out->count;
        while (pos_in > 0 && out->pmag[pos_in - 1] > cm[i]) {
            out->pmag[pos_in] = out->pmag[pos_in - 1];
            out->index[pos_in] = out->index[pos_in - 1];
            for (q = 0; q < 3; q++)
                out->x[pos_in][q] = out->x[pos_in - 1][q];
            pos_in--;
        }
        out->pmag[pos_in] = cm[i];
        out->index[pos_in] = idx;
        for (q = 0; q < 3; q++)
            out->x[pos_in][q] = cx[i][q];
        out->count++;
        out->index_sum += idx;
    }
    return ret;
}

skein_status skein_analysis_defect_axis(const skein_analysis_defects *d, double axis[3],
                                        double *phi_deg)
{
    int a = -1, b = -1, i, k;
    double m = 0;
    if (!d || !axis || !phi_deg)
        return SKEIN_ERR_ARG;
    for (i = 0; i < d->count; i++)
        if (d->index[i] == 1) {
            if (a < 0)
                a = i;
            else if (b < 0)
                b = i;
        }
    if (b < 0) {
        axis[0] = axis[1] = axis[2] = 0;
        *phi_deg = NAN;
        return SKEIN_ERR_GEOMETRY;
    }
    for (k = 0; k < 3; k++) {
        axis[k] = d->x[a][k] - d->x[b][k];
        m += axis[k] * axis[k];
    }
    m = sqrt(m);
    if (!(m > 0)) {
        axis[0] = axis[1] = axis[2] = 0;
        *phi_deg = NAN;
        return SKEIN_ERR_GEOMETRY;
    }
    if (axis[0] < 0)
        m = -m;
    for (k = 0; k < 3; k++)
        axis[k] /= m;
    *phi_deg = skein_axis_angle_deg(axis);
    return SKEIN_OK;
}
