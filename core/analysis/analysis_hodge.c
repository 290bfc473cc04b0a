/* Hodge decomposition of the tangent polarity field on the (theta, phi) grid of a spheroid:
 * p = grad U + n x grad Psi + h. Finite volumes on the cell-centred grid: the 5-point
 * Laplace-Beltrami operator in flux form (symmetric, zero flux through the degenerate pole
 * faces), solved by Jacobi-preconditioned conjugate gradients on the zero-mean subspace. */
#include <math.h>
#include "skein_analysis.h"
#include "analysis_internal.h"
#include "../base/elem.h"

/* |X_theta| and |X_phi| of the spheroid X = (a cos t, b sin t cos p, b sin t sin p) */
static double h_theta(const skein_analysis_grid *g, double t)
{
    double s = skein_sin(t), c = skein_cos(t);
    return sqrt(g->axes[0] * g->axes[0] * s * s + g->axes[1] * g->axes[1] * c * c);
}
static double h_phi(const skein_analysis_grid *g, double t)
{
    return g->axes[1] * fabs(skein_sin(t));
}

static void point_at(const skein_analysis_grid *g, double t, double p, double x[3], double xt[3],
                     double xp[3])
{
    double st = skein_sin(t), ct = skein_cos(t), sp = skein_sin(p), cp = skein_cos(p);
    x[0] = g->axes[0] * ct;
    x[1] = g->axes[1] * st * cp;
    x[2] = g->axes[2] * st * sp;
    xt[0] = -g->axes[0] * st;
    xt[1] = g->axes[1] * ct * cp;
    xt[2] = g->axes[2] * ct * sp;
    xp[0] = 0;
    xp[1] = -g->axes[1] * st * sp;
    xp[2] = g->axes[2] * st * cp;
}

static int nb(const skein_analysis_grid *g, int row, int col)
{
    return skein_analysis_grid_cell(g, row, col);
}

/* face coefficients: ct[i] for the theta face below row i+1, cp[i] for phi faces of row i */
typedef struct coeffs {
    double ct[SKEIN_ANALYSIS_MAX_THETA], cp[SKEIN_ANALYSIS_MAX_THETA];
} coeffs;

static void make_coeffs(const skein_analysis_grid *g, coeffs *k)
{
    int i;
    for (i = 0; i < g->n_theta; i++) {
        double tc = (i + 0.5) * g->dtheta, tf = (i + 1) * g->dtheta;
        k->cp[i] = h_theta(g, tc) * g->dtheta / (h_phi(g, tc) * g->dphi);
        k->ct[i] = i + 1 < g->n_theta ? h_phi(g, tf) * g->dphi / (h_theta(g, tf) * g->dtheta) : 0;
    }
}

/* y = -A x (A the flux-form Laplacian: symmetric, negative semi-definite) */
static void apply(const skein_analysis_grid *g, const coeffs *k, const double *x, double *y)
{
    int i, j, nphi = g->n_phi;
    for (i = 0; i < g->n_theta; i++)
        for (j = 0; j < nphi; j++) {
            int c = i * nphi + j;
            double s = k->cp[i] * (2 * x[c] - x[i * nphi + (j + 1) % nphi] -
                                   x[i * nphi + (j + nphi - 1) % nphi]);
            if (i + 1 < g->n_theta)
                s += k->ct[i] * (x[c] - x[c + nphi]);
            if (i > 0)
                s += k->ct[i - 1] * (x[c] - x[c - nphi]);
            y[c] = s;
        }
}

static double diag(const skein_analysis_grid *g, const coeffs *k, int c)
{
    int i = c / g->n_phi;
    return 2 * k->cp[i] + (i + 1 < g->n_theta ? k->ct[i] : 0) + (i > 0 ? k->ct[i - 1] : 0);
}

/* integrated divergence of the field f(c) (3-vectors per cell, face value = average) */
static void divergence(const skein_analysis_grid *g, const double (*f)[3], double *b)
{
    int i, j, c, m, nphi = g->n_phi;
    for (c = 0; c < g->cells; c++)
        b[c] = 0;
    for (i = 0; i < g->n_theta; i++)
        for (j = 0; j < nphi; j++) {
            double x[3], xt[3], xp[3], fl, nt, np_;
            int cc = i * nphi + j, cn;
            /* phi face between j and j+1 */
            cn = i * nphi + (j + 1) % nphi;
            point_at(g, (i + 0.5) * g->dtheta, (j + 0.5) * g->dphi, x, xt, xp);
            np_ = sqrt(xp[0] * xp[0] + xp[1] * xp[1] + xp[2] * xp[2]);
            fl = 0;
            for (m = 0; m < 3; m++)
                fl += 0.5 * (f[cc][m] + f[cn][m]) * xp[m];
            fl *= h_theta(g, (i + 0.5) * g->dtheta) * g->dtheta / np_;
            b[cc] += fl;
            b[cn] -= fl;
            /* theta face between i and i+1 */
            if (i + 1 < g->n_theta) {
                cn = cc + nphi;
                point_at(g, (i + 1) * g->dtheta, j * g->dphi, x, xt, xp);
                nt = sqrt(xt[0] * xt[0] + xt[1] * xt[1] + xt[2] * xt[2]);
                fl = 0;
                for (m = 0; m < 3; m++)
                    fl += 0.5 * (f[cc][m] + f[cn][m]) * xt[m];
                fl *= h_phi(g, (i + 1) * g->dtheta) * g->dphi / nt;
                b[cc] += fl;
                b[cn] -= fl;
            }
        }
}

static skein_status pcg(const skein_analysis_grid *g, const coeffs *k, skein_analysis_hodge_ws *ws,
                        const double *rhs, double *x, double tol, int max_iter, int *iters)
{
    int c, it, n = g->cells;
    double mean = 0, rz = 0, bn = 0;
    for (c = 0; c < n; c++)
        mean += rhs[c];
    mean /= n;
    for (c = 0; c < n; c++) {
        ws->b[c] = rhs[c] - mean; /* the compatible part (telescoping sums make mean ~ 0) */
        bn += ws->b[c] * ws->b[c];
        x[c] = 0;
        ws->r[c] = ws->b[c];
        ws->d[c] = ws->r[c] / diag(g, k, c);
        rz += ws->r[c] * ws->d[c];
    }
    bn = sqrt(bn);
    *iters = 0;
    if (bn == 0)
        return SKEIN_OK;
    for (it = 0; it < max_iter; it++) {
        double dq = 0, alpha, rn = 0, rz_new = 0, beta;
        apply(g, k, ws->d, ws->q);
        for (c = 0; c < n; c++)
            dq += ws->d[c] * ws->q[c];
        if (!(dq > 0))
            break;
        alpha = rz / dq;
        for (c = 0; c < n; c++) {
            x[c] += alpha * ws->d[c];
            ws->r[c] -= alpha * ws->q[c];
            rn += ws->r[c] * ws->r[c];
        }
        *iters = it + 1;
        if (sqrt(rn) <= tol * bn)
            return SKEIN_OK;
        for (c = 0; c < n; c++)
            rz_new += ws->r[c] * ws->r[c] / diag(g, k, c);
        beta = rz_new / rz;
        rz = rz_new;
        for (c = 0; c < n; c++)
            ws->d[c] = ws->r[c] / diag(g, k, c) + beta * ws->d[c];
    }
    return SKEIN_ERR_NO_CONVERGENCE;
}

static void remove_mean(const skein_analysis_grid *g, double *x)
{
    double s = 0, a = 0;
    int c;
    for (c = 0; c < g->cells; c++) {
        s += g->area[c] * x[c];
        a += g->area[c];
    }
    for (c = 0; c < g->cells; c++)
        x[c] -= s / a;
}

/* cell-centred surface gradient by central differences (across the pole through the
   opposite column, where the virtual row -1 sits at theta = -dtheta/2) */
static void gradient(const skein_analysis_grid *g, const double *f, int c, double out[3])
{
    int i = c / g->n_phi, j = c % g->n_phi, m;
    double t = (i + 0.5) * g->dtheta;
    double dt = (f[nb(g, i + 1, j)] - f[nb(g, i - 1, j)]) / (2 * g->dtheta * h_theta(g, t));
    double dp = (f[nb(g, i, j + 1)] - f[nb(g, i, j - 1)]) / (2 * g->dphi * h_phi(g, t));
    for (m = 0; m < 3; m++)
        out[m] = dt * g->e_theta[c][m] + dp * g->e_phi[c][m];
}

static void cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* extremum at cell c refined by a parabola through its neighbours in theta and in phi */
static void refine_extremum(const skein_analysis_grid *g, const double *f, int c, double x[3])
{
    int i = c / g->n_phi, j = c % g->n_phi;
    double fm, f0 = f[c], fp, den, dti = 0, dpj = 0, xt[3], xp[3];
    fm = f[nb(g, i - 1, j)];
    fp = f[nb(g, i + 1, j)];
    den = fm - 2 * f0 + fp;
    if (den != 0)
        dti = 0.5 * (fm - fp) / den;
    fm = f[nb(g, i, j - 1)];
    fp = f[nb(g, i, j + 1)];
    den = fm - 2 * f0 + fp;
    if (den != 0)
        dpj = 0.5 * (fm - fp) / den;
    if (dti > 0.5) dti = 0.5;
    if (dti < -0.5) dti = -0.5;
    if (dpj > 0.5) dpj = 0.5;
    if (dpj < -0.5) dpj = -0.5;
    point_at(g, (i + 0.5 + dti) * g->dtheta, (j + dpj) * g->dphi, x, xt, xp);
}

static void extrema(const skein_analysis_grid *g, const double *f, double xmax[3], double xmin[3],
                    double *range)
{
    int c, cmax = 0, cmin = 0;
    for (c = 1; c < g->cells; c++) {
        if (f[c] > f[cmax])
            cmax = c;
        if (f[c] < f[cmin])
            cmin = c;
    }
    *range = f[cmax] - f[cmin];
    refine_extremum(g, f, cmax, xmax);
    refine_extremum(g, f, cmin, xmin);
}

skein_status skein_analysis_hodge_solve(skein_analysis_grid *g, skein_analysis_hodge_ws *ws,
                                        double tol, int max_iter, skein_analysis_hodge *res)
{
    coeffs k;
    int c, it1 = 0, it2 = 0, m;
    double pp = 0, gu = 0, gp = 0, rr = 0;
    skein_status st;
    if (!g || !ws || !res)
        return SKEIN_ERR_ARG;
    if (fabs(g->axes[1] - g->axes[2]) > 1e-12 * g->axes[1])
        return SKEIN_ERR_UNSUPPORTED;
    if (tol <= 0)
        tol = 1e-10;
    if (max_iter <= 0)
        max_iter = 20 * g->cells;
    make_coeffs(g, &k);
    /* -Lap U = -div p */
    divergence(g, (const double (*)[3])g->p, ws->rhs);
    for (c = 0; c < g->cells; c++)
        ws->rhs[c] = -ws->rhs[c];
    if ((st = pcg(g, &k, ws, ws->rhs, g->u, tol, max_iter, &it1)) != SKEIN_OK)
        return st;
    /* -Lap Psi = div(n x p), since n x p = n x grad U - grad Psi and n x grad U is
       divergence-free */
    for (c = 0; c < g->cells; c++)
        cross(g->normal[c], g->p[c], ws->rot[c]);
    divergence(g, (const double (*)[3])ws->rot, ws->rhs);
    if ((st = pcg(g, &k, ws, ws->rhs, g->psi, tol, max_iter, &it2)) != SKEIN_OK)
        return st;
    remove_mean(g, g->u);
    remove_mean(g, g->psi);
    for (c = 0; c < g->cells; c++) {
        double gru[3], grp[3], rg[3], a = g->area[c];
        gradient(g, g->u, c, gru);
        gradient(g, g->psi, c, grp);
        cross(g->normal[c], grp, rg);
        for (m = 0; m < 3; m++) {
            double r = g->p[c][m] - gru[m] - rg[m];
            pp += a * g->p[c][m] * g->p[c][m];
            gu += a * gru[m] * gru[m];
            gp += a * rg[m] * rg[m];
            rr += a * r * r;
        }
    }
    res->curl_free = pp > 0 ? gu / pp : 0;
    res->div_free = pp > 0 ? gp / pp : 0;
    res->residual = pp > 0 ? rr / pp : 0;
    res->iterations = it1 + it2;
    extrema(g, g->psi, res->psi_max_x, res->psi_min_x, &res->psi_range);
    extrema(g, g->u, res->u_max_x, res->u_min_x, &res->u_range);
    return SKEIN_OK;
}
