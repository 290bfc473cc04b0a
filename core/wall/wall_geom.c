/* Wall quadrature surfaces on ring grids: Gauss-Legendre in a meridian parameter times the
 * trapezoidal rule in azimuth (spectrally accurate for smooth periodic integrands). */
#include <math.h>
#include <string.h>
#include "skein_wall.h"
#include "skein_quad.h"
#include "wall_internal.h"
#include "../base/elem.h"

#define SK_PI 3.14159265358979323846


skein_status skein_wall_ring_grid(long nodes, int *n_rings, int *n_az)
{
    long nr;
    if (!n_rings || !n_az || nodes < 32)
        return SKEIN_ERR_ARG;
    nr = (long)floor(sqrt((double)nodes / 2.0) + 0.5);
    if (nr > SKEIN_WALL_MAX_RINGS || 2 * nr > SKEIN_WALL_MAX_AZIMUTH ||
        2 * nr * nr > SKEIN_MAX_WALL_NODES)
        return SKEIN_ERR_LIMIT;
    *n_rings = (int)nr;
    *n_az = (int)(2 * nr);
    return SKEIN_OK;
}

skein_status skein_wall_ring_grid_ratio(long nodes, double ratio, int *n_rings, int *n_az)
{
    long nr, na;
    if (!n_rings || !n_az || nodes < 32 || !(ratio >= 0.25 && ratio <= 8.0))
        return SKEIN_ERR_ARG;
    nr = (long)floor(sqrt((double)nodes / ratio) + 0.5);
    na = 2 * (long)floor(0.5 * ratio * (double)nr + 0.5);
    /* Rounding both factors up can overshoot the build's node maximum by a few percent for a
     * request at the maximum: take the next smaller grid of the same ratio instead. */
    while (nodes <= SKEIN_MAX_WALL_NODES && nr > 2 && nr * na > SKEIN_MAX_WALL_NODES) {
        nr--;
        na = 2 * (long)floor(0.5 * ratio * (double)nr + 0.5);
    }
    if (nr < 2)
        nr = 2;
    if (na < 4)
        na = 4;
    if (nr > SKEIN_WALL_MAX_RINGS || na > SKEIN_WALL_MAX_AZIMUTH || nr * na > SKEIN_MAX_WALL_NODES)
        return SKEIN_ERR_LIMIT;
    *n_rings = (int)nr;
    *n_az = (int)na;
    return SKEIN_OK;
}

double skein_wall_meridian_ratio_spheroid(double a, double b)
{
    double h;
    if (!(a > 0.0) || !(b > 0.0))
        return 2.0;
    h = 0.5 * SK_PI * (3.0 * (a + b) - sqrt((3.0 * a + b) * (a + 3.0 * b)));
    return 2.0 * SK_PI * b / h;
}

double skein_wall_meridian_ratio_profile(size_t np, const double *px, const double *pr)
{
    double len = 0.0, rmax = 0.0;
    size_t k;
    if (!px || !pr || np < 2)
        return 2.0;
    for (k = 0; k < np; k++) {
        if (pr[k] > rmax)
            rmax = pr[k];
        if (k > 0)
            len += skein_hypot(px[k] - px[k - 1], pr[k] - pr[k - 1]);
    }
    return len > 0.0 && rmax > 0.0 ? 2.0 * SK_PI * rmax / len : 2.0;
}

static skein_status check_grid(const skein_wall_geom *g, int n_rings, int n_az)
{
    if (!g || n_rings < 2 || n_az < 4)
        return SKEIN_ERR_ARG;
    if (n_rings > SKEIN_WALL_MAX_RINGS || n_az > SKEIN_WALL_MAX_AZIMUTH ||
        (long)n_rings * n_az > SKEIN_MAX_WALL_NODES)
        return SKEIN_ERR_LIMIT;
    return SKEIN_OK;
}

/* Fill the nodes of an axisymmetric ring grid from the ring data. */
static void expand_rings(skein_wall_geom *g)
{
    int i, m;
    double area = 0.0;
    for (i = 0; i < g->n_rings; i++)
        for (m = 0; m < g->n_az; m++) {
            size_t k = (size_t)i * g->n_az + m;
            double ph = 2.0 * SK_PI * m / g->n_az, c = skein_cos(ph), s = skein_sin(ph);
            g->x[k] = g->ring_x[i];
            g->y[k] = g->ring_rho[i] * c;
            g->z[k] = g->ring_rho[i] * s;
            g->nx[k] = g->ring_nx[i];
            g->ny[k] = g->ring_nrho[i] * c;
            g->nz[k] = g->ring_nrho[i] * s;
            g->w[k] = g->ring_w[i];
        }
    g->n = (size_t)g->n_rings * g->n_az;
    for (m = 0; m < (int)g->n; m++) {
        g->nwx[m] = g->w[m] * g->nx[m];
        g->nwy[m] = g->w[m] * g->ny[m];
        g->nwz[m] = g->w[m] * g->nz[m];
        area += g->w[m];
    }
    g->area = area;
    g->spacing = sqrt(area / (double)g->n);
}

static void clear_geom(skein_wall_geom *g)
{
    g->n_profile = 0;
    g->prof_orient = 0.0;
    g->axes[0] = g->axes[1] = g->axes[2] = 0.0;
}

skein_status skein_wall_geom_spheroid(skein_wall_geom *g, double a, double b, int n_rings,
                                      int n_az)
{
    double t[SKEIN_WALL_MAX_RINGS], wt[SKEIN_WALL_MAX_RINGS];
    skein_status st = check_grid(g, n_rings, n_az);
    int i;
    if (st != SKEIN_OK)
        return st;
    if (!(a > 0.0) || !(b > 0.0) || !isfinite(a) || !isfinite(b))
        return SKEIN_ERR_ARG;
    clear_geom(g);
    g->shape = a == b ? SKEIN_WALL_SHAPE_SPHERE : SKEIN_WALL_SHAPE_SPHEROID;
    g->axisymmetric = 1;
    g->n_rings = n_rings;
    g->n_az = n_az;
    g->axes[0] = a;
    g->axes[1] = g->axes[2] = b;
    skein_quad_gauss_legendre(n_rings, t, wt);
    for (i = 0; i < n_rings; i++) {
        /* x = a t, rho = b sqrt(1 - t^2): dS = b sqrt(a^2 (1 - t^2) + b^2 t^2) dt dphi */
        double s = sqrt(1.0 - t[i] * t[i]), nxr = t[i] / a, nrr = s / b,
               nn = sqrt(nxr * nxr + nrr * nrr);
        g->ring_x[i] = a * t[i];
        g->ring_t[i] = t[i];
        g->ring_rho[i] = b * s;
        g->ring_nx[i] = nxr / nn;
        g->ring_nrho[i] = nrr / nn;
        g->ring_w[i] = wt[i] * b * sqrt(a * a * s * s + b * b * t[i] * t[i]) * 2.0 * SK_PI / n_az;
    }
    expand_rings(g);
    return SKEIN_OK;
}

skein_status skein_wall_geom_sphere(skein_wall_geom *g, double r, int n_rings, int n_az)
{
    return skein_wall_geom_spheroid(g, r, r, n_rings, n_az);
}

skein_status skein_wall_geom_ellipsoid(skein_wall_geom *g, double a, double b, double c,
                                       int n_rings, int n_az)
{
    double t[SKEIN_WALL_MAX_RINGS], wt[SKEIN_WALL_MAX_RINGS];
    skein_status st;
    int i, m;
    double area = 0.0;
    if (!(c > 0.0) || !isfinite(c))
        return SKEIN_ERR_ARG;
    if (b == c) {
        st = skein_wall_geom_spheroid(g, a, b, n_rings, n_az);
        if (st == SKEIN_OK)
            g->shape = SKEIN_WALL_SHAPE_ELLIPSOID;
        return st;
    }
    st = check_grid(g, n_rings, n_az);
    if (st != SKEIN_OK)
        return st;
    if (!(a > 0.0) || !(b > 0.0) || !isfinite(a) || !isfinite(b))
        return SKEIN_ERR_ARG;
    clear_geom(g);
    g->shape = SKEIN_WALL_SHAPE_ELLIPSOID;
    g->axisymmetric = 0;
    g->n_rings = n_rings;
    g->n_az = n_az;
    g->axes[0] = a;
    g->axes[1] = b;
    g->axes[2] = c;
    skein_quad_gauss_legendre(n_rings, t, wt);
    for (i = 0; i < n_rings; i++) {
        double s = sqrt(1.0 - t[i] * t[i]);
        for (m = 0; m < n_az; m++) {
            size_t k = (size_t)i * n_az + m;
            double ph = 2.0 * SK_PI * m / n_az, cp = skein_cos(ph), sp = skein_sin(ph);
            /* |X_t x X_phi| = |(bc t, ac s cos, ab s sin)|, parallel to the outward normal */
            double vx = b * c * t[i], vy = a * c * s * cp, vz = a * b * s * sp;
            double vn = sqrt(vx * vx + vy * vy + vz * vz);
            g->x[k] = a * t[i];
            g->y[k] = b * s * cp;
            g->z[k] = c * s * sp;
            g->nx[k] = vx / vn;
            g->ny[k] = vy / vn;
            g->nz[k] = vz / vn;
            g->w[k] = wt[i] * vn * 2.0 * SK_PI / n_az;
        }
        g->ring_x[i] = a * t[i];
        g->ring_t[i] = t[i];
        g->ring_rho[i] = g->ring_nx[i] = g->ring_nrho[i] = g->ring_w[i] = 0.0;
    }
    g->n = (size_t)n_rings * n_az;
    for (m = 0; m < (int)g->n; m++) {
        g->nwx[m] = g->w[m] * g->nx[m];
        g->nwy[m] = g->w[m] * g->ny[m];
        g->nwz[m] = g->w[m] * g->nz[m];
        area += g->w[m];
    }
    g->area = area;
    g->spacing = sqrt(area / (double)g->n);
    return SKEIN_OK;
}

/* ---- surfaces of revolution: periodic cubic spline through the mirrored meridian ---- */

/* Solve the cyclic tridiagonal system of the periodic spline (diagonal 2(h_{k-1}+h_k),
 * off-diagonals h) for two right-hand sides at once (Sherman-Morrison on the corners). */
static void cyclic_spline_solve(int q, const double *u, double *r1, double *r2, double *scr)
{
    double *bb = scr, *cp = scr + q, *z = scr + 2 * q;
    double *rhs[3];
    double gam, al, fact;
    int k, s;
#define H_(k) (u[(k) + 1] - u[(k)])
    al = H_(q - 1);
    for (k = 0; k < q; k++)
        bb[k] = 2.0 * (H_((k + q - 1) % q) + H_(k));
    gam = -bb[0];
    bb[0] -= gam;
    bb[q - 1] -= al * al / gam;
    memset(z, 0, (size_t)q * sizeof *z);
    z[0] = gam;
    z[q - 1] = al;
    rhs[0] = r1;
    rhs[1] = r2;
    rhs[2] = z;
    for (s = 0; s < 3; s++) {
        double *d = rhs[s];
        /* Thomas: sub-diagonal of row k is h_{k-1}, super-diagonal h_k */
        cp[0] = H_(0) / bb[0];
        d[0] = d[0] / bb[0];
        for (k = 1; k < q; k++) {
            double sub = H_(k - 1), den = bb[k] - sub * cp[k - 1];
            cp[k] = k < q - 1 ? H_(k) / den : 0.0;
            d[k] = (d[k] - sub * d[k - 1]) / den;
        }
        for (k = q - 2; k >= 0; k--)
            d[k] -= cp[k] * d[k + 1];
    }
    for (s = 0; s < 2; s++) {
        double *d = rhs[s];
        fact = (d[0] + al * d[q - 1] / gam) / (1.0 + z[0] + al * z[q - 1] / gam);
        for (k = 0; k < q; k++)
            d[k] -= fact * z[k];
    }
#undef H_
}

/* Value and derivative of the periodic spline at parameter v in [0, u[q]]. */
static void spline_eval(const skein_wall_geom *g, int q, double v, double *x, double *r,
                        double *dx, double *dr)
{
    const double *u = g->spl_u;
    int lo = 0, hi = q, k;
    double h, A, B;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (u[mid] <= v)
            lo = mid;
        else
            hi = mid;
    }
    k = lo;
    h = u[k + 1] - u[k];
    A = (u[k + 1] - v) / h;
    B = 1.0 - A;
    {
        int k1 = (k + 1) % q;
        const double *X = g->spl_x, *R = g->spl_r, *X2 = g->spl_x2, *R2 = g->spl_r2;
        *x = A * X[k] + B * X[k1] + ((A * A * A - A) * X2[k] + (B * B * B - B) * X2[k1]) * h * h / 6.0;
        *r = A * R[k] + B * R[k1] + ((A * A * A - A) * R2[k] + (B * B * B - B) * R2[k1]) * h * h / 6.0;
        *dx = (X[k1] - X[k]) / h - (3.0 * A * A - 1.0) / 6.0 * h * X2[k] +
              (3.0 * B * B - 1.0) / 6.0 * h * X2[k1];
        *dr = (R[k1] - R[k]) / h - (3.0 * A * A - 1.0) / 6.0 * h * R2[k] +
              (3.0 * B * B - 1.0) / 6.0 * h * R2[k1];
    }
}

skein_status skein_wall_geom_revolution(skein_wall_geom *g, size_t np, const double *px,
                                        const double *pr, double scale, int n_rings,
                                        int n_az)
{
    double t[SKEIN_WALL_MAX_RINGS], wt[SKEIN_WALL_MAX_RINGS];
    skein_status st = check_grid(g, n_rings, n_az);
    int q, k, i;
    double orient = 0.0, half, rmax = 0.0, xmin, xmax;
    if (st != SKEIN_OK)
        return st;
    if (!px || !pr || !(scale > 0.0) || !isfinite(scale))
        return SKEIN_ERR_ARG;
    if (np > SKEIN_WALL_MAX_PROFILE)
        return SKEIN_ERR_LIMIT;
    if (np < 4 || pr[0] != 0.0 || pr[np - 1] != 0.0)
        return SKEIN_ERR_GEOMETRY;
    for (k = 0; k < (int)np; k++) {
        if (!isfinite(px[k]) || !isfinite(pr[k]))
            return SKEIN_ERR_GEOMETRY;
        if (k > 0 && k < (int)np - 1 && !(pr[k] > 0.0))
            return SKEIN_ERR_GEOMETRY;
        if (k > 0 && px[k] == px[k - 1] && pr[k] == pr[k - 1])
            return SKEIN_ERR_GEOMETRY;
    }
    clear_geom(g);
    g->shape = SKEIN_WALL_SHAPE_REVOLUTION;
    g->axisymmetric = 1;
    g->n_rings = n_rings;
    g->n_az = n_az;
    g->n_profile = np;
    xmin = xmax = scale * px[0];
    for (k = 0; k < (int)np; k++) {
        g->prof_x[k] = scale * px[k];
        g->prof_r[k] = scale * pr[k];
        if (g->prof_r[k] > rmax)
            rmax = g->prof_r[k];
        if (g->prof_x[k] < xmin)
            xmin = g->prof_x[k];
        if (g->prof_x[k] > xmax)
            xmax = g->prof_x[k];
        if (k > 0)
            orient += (g->prof_x[k] - g->prof_x[k - 1]) * (g->prof_r[k] + g->prof_r[k - 1]);
    }
    g->prof_orient = orient;
    g->axes[0] = 0.5 * (xmax - xmin);
    g->axes[1] = g->axes[2] = rmax;
    /* closed curve: the samples, then their mirror (r -> -r) back to the first pole */
    q = 2 * ((int)np - 1);
    for (k = 0; k < (int)np; k++) {
        g->spl_x[k] = g->prof_x[k];
        g->spl_r[k] = g->prof_r[k];
    }
    for (k = (int)np; k < q; k++) {
        g->spl_x[k] = g->prof_x[q - k];
        g->spl_r[k] = -g->prof_r[q - k];
    }
    g->spl_u[0] = 0.0;
    for (k = 0; k < q; k++) {
        int k1 = (k + 1) % q;
        g->spl_u[k + 1] = g->spl_u[k] + skein_hypot(g->spl_x[k1] - g->spl_x[k], g->spl_r[k1] - g->spl_r[k]);
    }
    for (k = 0; k < q; k++) {
        int km = (k + q - 1) % q, k1 = (k + 1) % q;
        double hm = g->spl_u[k] - (k > 0 ? g->spl_u[k - 1] : g->spl_u[q - 1] - g->spl_u[q]);
        double hk = g->spl_u[k + 1] - g->spl_u[k];
        g->spl_x2[k] = 6.0 * ((g->spl_x[k1] - g->spl_x[k]) / hk - (g->spl_x[k] - g->spl_x[km]) / hm);
        g->spl_r2[k] = 6.0 * ((g->spl_r[k1] - g->spl_r[k]) / hk - (g->spl_r[k] - g->spl_r[km]) / hm);
    }
    cyclic_spline_solve(q, g->spl_u, g->spl_x2, g->spl_r2, g->spl_scratch);
    half = g->spl_u[np - 1];
    skein_quad_gauss_legendre(n_rings, t, wt);
    for (i = 0; i < n_rings; i++) {
        double v = 0.5 * half * (1.0 + t[i]), x, r, dx, dr, tn;
        spline_eval(g, q, v, &x, &r, &dx, &dr);
        if (!(r > 0.0))
            return SKEIN_ERR_GEOMETRY;
        tn = skein_hypot(dx, dr);
        g->ring_x[i] = x;
        g->ring_t[i] = t[i];
        g->ring_rho[i] = r;
        skein_wall_meridian_normal(g, dx, dr, &g->ring_nx[i], &g->ring_nrho[i]);
        g->ring_w[i] = wt[i] * 0.5 * half * r * tn * 2.0 * SK_PI / n_az;
    }
    expand_rings(g);
    return SKEIN_OK;
}

skein_status skein_wall_meridian(const skein_wall_geom *g, double f, double *x, double *r,
                                 double *dx, double *dr)
{
    double half;
    if (!g || !x || !r || !dx || !dr || !(f >= 0.0 && f <= 1.0))
        return SKEIN_ERR_ARG;
    if (g->shape != SKEIN_WALL_SHAPE_REVOLUTION || g->n_profile < 4)
        return SKEIN_ERR_UNSUPPORTED;
    half = g->spl_u[g->n_profile - 1];
    spline_eval(g, 2 * ((int)g->n_profile - 1), f * half, x, r, dx, dr);
    *dx *= half;
    *dr *= half;
    return SKEIN_OK;
}

int skein_wall_contains(const skein_wall_geom *g, double x, double y, double z)
{
    if (!g || !isfinite(x) || !isfinite(y) || !isfinite(z))
        return 0;
    if (g->shape == SKEIN_WALL_SHAPE_REVOLUTION) {
        double rho = sqrt(y * y + z * z);
        size_t i, j, np = g->n_profile;
        int in = 0;
        /* crossing number on the meridian polygon closed along the axis */
        for (i = 0, j = np - 1; i < np; j = i++) {
            double xi = g->prof_x[i], ri = g->prof_r[i], xj = g->prof_x[j], rj = g->prof_r[j];
            if ((ri > rho) != (rj > rho) && x < (xj - xi) * (rho - ri) / (rj - ri) + xi)
                in = !in;
        }
        return in;
    }
    {
        double a = g->axes[0], b = g->axes[1], c = g->axes[2];
        return x * x / (a * a) + y * y / (b * b) + z * z / (c * c) < 1.0;
    }
}

void skein_wall_meridian_normal(const skein_wall_geom *g, double dx, double dr, double *nx,
                                double *nrho)
{
    double tn = skein_hypot(dx, dr);
    *nx = (g->prof_orient > 0 ? -dr : dr) / tn;
    *nrho = (g->prof_orient > 0 ? dx : -dx) / tn;
}
