/* The structured (theta, phi) grid on the attachment ellipsoid and the surface polarity field
 * on it: a Gaussian-weighted local average of the per-fiber polarity vectors. */
#include <math.h>
#include "skein_analysis.h"
#include "analysis_internal.h"
#include "../base/elem.h"

#define PI_ 3.14159265358979323846

/* beyond 8 widths a weight is below e^-32 = 1e-14 of a neighbour's: skipping it keeps the
   sum exact to rounding and makes the cost local */
#define KERNEL_CUTOFF2 64.0

void skein_analysis_ellipsoid_project(const double axes[3], const double x[3], double out[3],
                                      double normal[3])
{
    double q = 0, s, nn = 0, nv[3];
    int k;
    for (k = 0; k < 3; k++)
        q += x[k] * x[k] / (axes[k] * axes[k]);
    s = q > 0 ? 1.0 / sqrt(q) : 0;
    for (k = 0; k < 3; k++) {
        out[k] = s * x[k];
        nv[k] = out[k] / (axes[k] * axes[k]);
        nn += nv[k] * nv[k];
    }
    nn = nn > 0 ? 1.0 / sqrt(nn) : 0;
    for (k = 0; k < 3; k++)
        normal[k] = nv[k] * nn;
}

double skein_analysis_spheroid_area(double a, double b)
{
    /* prolate (a > b): 2 pi b^2 (1 + a skein_asin(e) / (b e)), e^2 = 1 - b^2/a^2; oblate (a < b):
       2 pi b^2 (1 + (a^2 / (b^2 e)) atanh(e)), e^2 = 1 - a^2/b^2; the series near e = 0 avoids
       the 0/0 (relative error < 1e-16 for e < 1e-4) */
    double e;
    if (a == b)
        return 4 * PI_ * a * a;
    if (a > b) {
        e = sqrt(1 - (b * b) / (a * a));
        if (e < 1e-4)
            return 2 * PI_ * b * b * (1 + (a / b) * (1 + e * e / 6 + 3 * e * e * e * e / 40));
        return 2 * PI_ * b * b * (1 + a * skein_asin(e) / (b * e));
    }
    e = sqrt(1 - (a * a) / (b * b));
    if (e < 1e-4)
        return 2 * PI_ * b * b * (1 + (a * a / (b * b)) * (1 + e * e / 3 + e * e * e * e / 5));
    return 2 * PI_ * b * b * (1 + (a * a) / (b * b * e) * atanh(e));
}

static void unit(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n > 0) {
        v[0] /= n;
        v[1] /= n;
        v[2] /= n;
    }
}

skein_status skein_analysis_grid_init(skein_analysis_grid *g, const double axes[3], int n_theta,
                                      int n_phi, double width)
{
    int i, j, k;
    if (!g || !axes || !(axes[0] > 0) || !(axes[1] > 0) || !(axes[2] > 0) || !(width > 0) ||
        n_theta < 4 || n_phi < 8 || n_phi % 2)
        return SKEIN_ERR_ARG;
    if (n_theta > SKEIN_ANALYSIS_MAX_THETA || n_phi > SKEIN_ANALYSIS_MAX_PHI)
        return SKEIN_ERR_LIMIT;
    g->n_theta = n_theta;
    g->n_phi = n_phi;
    g->cells = n_theta * n_phi;
    for (k = 0; k < 3; k++)
        g->axes[k] = axes[k];
    g->width = width;
    g->dtheta = PI_ / n_theta;
    g->dphi = 2 * PI_ / n_phi;
    for (i = 0; i < n_theta; i++) {
        double th = (i + 0.5) * g->dtheta, st = skein_sin(th), ct = skein_cos(th);
        for (j = 0; j < n_phi; j++) {
            int c = i * n_phi + j;
            double ph = j * g->dphi, sp = skein_sin(ph), cp = skein_cos(ph);
            double xt[3], xp[3], cr[3];
            g->x[c][0] = axes[0] * ct;
            g->x[c][1] = axes[1] * st * cp;
            g->x[c][2] = axes[2] * st * sp;
            xt[0] = -axes[0] * st;
            xt[1] = axes[1] * ct * cp;
            xt[2] = axes[2] * ct * sp;
            xp[0] = 0;
            xp[1] = -axes[1] * st * sp;
            xp[2] = axes[2] * st * cp;
            cr[0] = xt[1] * xp[2] - xt[2] * xp[1];
            cr[1] = xt[2] * xp[0] - xt[0] * xp[2];
            cr[2] = xt[0] * xp[1] - xt[1] * xp[0];
            g->area[c] = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]) * g->dtheta * g->dphi;
            for (k = 0; k < 3; k++) {
                g->e_theta[c][k] = xt[k];
                g->e_phi[c][k] = xp[k];
                g->normal[c][k] = g->x[c][k] / (axes[k] * axes[k]);
                g->p[c][k] = 0;
            }
            unit(g->e_theta[c]);
            unit(g->e_phi[c]);
            unit(g->normal[c]);
            g->pmag[c] = 0;
            g->u[c] = 0;
            g->psi[c] = 0;
        }
    }
    return SKEIN_OK;
}

static void tangent(const double n[3], double v[3])
{
    double d = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    v[0] -= d * n[0];
    v[1] -= d * n[1];
    v[2] -= d * n[2];
}

skein_status skein_analysis_field_at(const skein_analysis_grid *g, size_t n, const double *pos,
                                     const double *pv, const double x[3], double out[3])
{
    double xs[3], nr[3], acc[3] = {0, 0, 0}, wsum = 0, inv2 = 0;
    size_t i;
    int k;
    if (!g || !pos || !pv || !x || !out || n == 0)
        return SKEIN_ERR_ARG;
    skein_analysis_ellipsoid_project(g->axes, x, xs, nr);
    inv2 = 1.0 / (g->width * g->width);
    for (i = 0; i < n; i++) {
        double dx = xs[0] - pos[3 * i], dy = xs[1] - pos[3 * i + 1], dz = xs[2] - pos[3 * i + 2];
        double q = (dx * dx + dy * dy + dz * dz) * inv2, w;
        if (q > KERNEL_CUTOFF2)
            continue;
        w = skein_exp(-0.5 * q);
        wsum += w;
        for (k = 0; k < 3; k++)
            acc[k] += w * pv[3 * i + k];
    }
    for (k = 0; k < 3; k++)
        out[k] = wsum > 0 ? acc[k] / wsum : 0;
    tangent(nr, out);
    return SKEIN_OK;
}

void skein_analysis_param_of(const skein_analysis_grid *g, const double x[3], double *theta,
                             double *phi)
{
    double cx = x[0] / g->axes[0], ph;
    double r = sqrt(x[0] * x[0] / (g->axes[0] * g->axes[0]) + x[1] * x[1] / (g->axes[1] * g->axes[1]) +
                    x[2] * x[2] / (g->axes[2] * g->axes[2]));
    if (r > 0)
        cx /= r;
    if (cx > 1)
        cx = 1;
    if (cx < -1)
        cx = -1;
    *theta = skein_acos(cx);
    ph = skein_atan2(x[2] / g->axes[2], x[1] / g->axes[1]);
    if (ph < 0)
        ph += 2 * PI_;
    *phi = ph;
}

/* cell value of a virtual row: rows -1 and n_theta are the first/last row seen across the
   pole (column shifted by half a turn) */
int skein_analysis_grid_cell(const skein_analysis_grid *g, int row, int col)
{
    int nphi = g->n_phi;
    col = ((col % nphi) + nphi) % nphi;
    if (row < 0) {
        row = 0;
        col = (col + nphi / 2) % nphi;
    } else if (row >= g->n_theta) {
        row = g->n_theta - 1;
        col = (col + nphi / 2) % nphi;
    }
    return row * nphi + col;
}

static const double *cell_p(const skein_analysis_grid *g, int row, int col)
{
    return g->p[skein_analysis_grid_cell(g, row, col)];
}

skein_status skein_analysis_field_eval(const skein_analysis_grid *g, size_t n, const double *pos,
                                       const double *pv, const double x[3], double out[3])
{
    double th, ph, r, c, fr, fc, xs[3], nr[3];
    int r0, c0, k;
    const double *p00, *p01, *p10, *p11;
    if (pos)
        return skein_analysis_field_at(g, n, pos, pv, x, out);
    skein_analysis_ellipsoid_project(g->axes, x, xs, nr);
    skein_analysis_param_of(g, xs, &th, &ph);
    r = th / g->dtheta - 0.5;
    c = ph / g->dphi;
    r0 = (int)floor(r);
    c0 = (int)floor(c);
    fr = r - r0;
    fc = c - c0;
    p00 = cell_p(g, r0, c0);
    p01 = cell_p(g, r0, c0 + 1);
    p10 = cell_p(g, r0 + 1, c0);
    p11 = cell_p(g, r0 + 1, c0 + 1);
    for (k = 0; k < 3; k++)
        out[k] = (1 - fr) * ((1 - fc) * p00[k] + fc * p01[k]) + fr * ((1 - fc) * p10[k] + fc * p11[k]);
    tangent(nr, out);
    return SKEIN_OK;
}

static void set_mag(skein_analysis_grid *g, int c)
{
    g->pmag[c] = sqrt(g->p[c][0] * g->p[c][0] + g->p[c][1] * g->p[c][1] + g->p[c][2] * g->p[c][2]);
}

skein_status skein_analysis_grid_average(skein_analysis_grid *g, size_t n, const double *pos,
                                         const double *pv)
{
    int c;
    skein_status st;
    if (!g || !pos || !pv || n == 0)
        return SKEIN_ERR_ARG;
    for (c = 0; c < g->cells; c++) {
        if ((st = skein_analysis_field_at(g, n, pos, pv, g->x[c], g->p[c])) != SKEIN_OK)
            return st;
        set_mag(g, c);
    }
    return SKEIN_OK;
}

skein_status skein_analysis_grid_from_fn(skein_analysis_grid *g, skein_analysis_field_fn f,
                                         const void *ctx)
{
    int c;
    if (!g || !f)
        return SKEIN_ERR_ARG;
    for (c = 0; c < g->cells; c++) {
        f(ctx, g->x[c], g->normal[c], g->p[c]);
        tangent(g->normal[c], g->p[c]);
        set_mag(g, c);
    }
    return SKEIN_OK;
}
