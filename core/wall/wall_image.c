/* Near-wall point forces: the closest wall point (foot) of a point, and the Blake (1971)
 * image of a point force against the plane tangent to the wall at its foot. Subtracting
 * that image from the wall data leaves the wall solve a remainder that is smooth on the
 * scale of the wall grid (include/skein_wall.h, near-wall accuracy). */
#include <math.h>
#include "skein_wall.h"
#include "skein_port.h"
#include "wall_internal.h"
#include "../base/elem.h"

#define SK_PI 3.14159265358979323846
#define FOOT_ITER 200

/* Ellipsoid (a, b, c) and its special cases: closest point y_i = p_i a_i^2 / (a_i^2 - m + s),
 * m = min a_i^2, with s the root in (0, m] of F(s) = sum p_i^2 a_i^2 / (a_i^2 - m + s)^2 - 1,
 * which is convex and decreasing there: Newton safeguarded by bisection. Working in s (not in
 * the usual lam = s - m) keeps a_i^2 - m + s exact for the smallest axes when the root is
 * close to 0 (a point just off a plane of the smallest axis). */
static void foot_ellipsoid(const double ax[3], const double p[3], double y[3], double nrm[3])
{
    double amin = ax[0], nn, g = -1.0;
    int it, i, flat = 1;
    for (i = 1; i < 3; i++)
        if (ax[i] < amin)
            amin = ax[i];
    /* A point on the plane(s) of the smallest axis close to the centre (the centre itself, or
     * a spheroid's long axis inside its evolute) has no root s > 0: F stays negative as
     * s -> 0 and the closest point leaves that plane, y_min = amin sqrt(-F(0)). The Newton
     * formula would divide 0 by 0 there (a NaN normal at the centre, a foot inside the wall on
     * the axis). Of a circle of closest points (equal smallest axes) the first axis is taken. */
    for (i = 0; i < 3; i++) {
        if (ax[i] == amin) {
            flat = flat && p[i] == 0.0;
        } else {
            double v = p[i] * ax[i] / (ax[i] * ax[i] - amin * amin);
            g += v * v;
        }
    }
    if (flat && g <= 0.0) {
        int first = 1;
        for (i = 0; i < 3; i++) {
            y[i] = ax[i] != amin ? p[i] * ax[i] * ax[i] / (ax[i] * ax[i] - amin * amin)
                                 : first ? amin * sqrt(-g) : 0.0;
            first = first && ax[i] != amin;
        }
    } else {
        /* bracket: with P = sum over the smallest axes of p_i^2 and S = sum over the others of
         * p_j^2 / a_j^2, F >= S + P m / s^2 - 1 and F <= g + P m / s^2, so the root lies in
         * [sqrt(P m / (1 - S)), sqrt(P m / -g)] (the upper end when g < 0): a bounded ratio,
         * which geometric halving closes in a few steps even when P is tiny (a point 1e-70 off
         * the axis: plain halving from m would not reach such a root in FOOT_ITER steps) */
        double lo = 0.0, hi = amin * amin, s, P = 0.0, S = 0.0;
        for (i = 0; i < 3; i++) {
            if (ax[i] == amin)
                P += p[i] * p[i];
            else
                S += p[i] * p[i] / (ax[i] * ax[i]);
        }
        if (S < 1.0 && P > 0.0)
            lo = fmin(sqrt(P * amin * amin / (1.0 - S)), hi);
        if (g < 0.0 && P > 0.0)
            hi = fmin(sqrt(P * amin * amin / -g), hi);
        s = hi;
        /* lo >= hi: the bracket has closed on the root (to rounding), e.g. on the axis of a
         * spheroid near its centre */
        for (it = 0; it < FOOT_ITER && lo < hi; it++) {
            double F = -1.0, dF = 0.0, step;
            for (i = 0; i < 3; i++) {
                double d = (ax[i] * ax[i] - amin * amin) + s, v = p[i] * ax[i] / d;
                F += v * v;
                dF -= 2.0 * v * v / d;
            }
            if (F > 0.0)
                lo = s;
            else
                hi = s;
            step = dF < 0.0 ? s - F / dF : 0.5 * (lo + hi);
            if (!(step > lo && step < hi))
                step = lo > 0.0 && hi > 4.0 * lo ? sqrt(lo * hi) : 0.5 * (lo + hi);
            if (fabs(step - s) <= 1e-15 * s || hi - lo <= 1e-15 * hi)
                break;
            s = step;
        }
        for (i = 0; i < 3; i++)
            y[i] = p[i] * ax[i] * ax[i] / ((ax[i] * ax[i] - amin * amin) + s);
    }
    for (i = 0; i < 3; i++)
        nrm[i] = y[i] / (ax[i] * ax[i]);
    nn = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    for (i = 0; i < 3; i++)
        nrm[i] /= nn;
}

/* Surface of revolution: Gauss-Newton along the meridian spline in the (x, rho) half plane,
 * started at the nearest ring. */
static double foot_revolution(const skein_wall_geom *g, const double p[3], double y[3],
                              double nrm[3])
{
    double rho = sqrt(p[1] * p[1] + p[2] * p[2]), ph = skein_atan2(p[2], p[1]);
    double bd = HUGE_VAL, f, x = 0.0, r = 0.0, dx = 1.0, dr = 0.0, mx, mr;
    int i, it;
    f = 0.5;
    for (i = 0; i < g->n_rings; i++) {
        double ex = p[0] - g->ring_x[i], er = rho - g->ring_rho[i], d2 = ex * ex + er * er;
        if (d2 < bd) {
            bd = d2;
            f = 0.5 * (1.0 + g->ring_t[i]);
        }
    }
    for (it = 0; it < FOOT_ITER; it++) {
        double step;
        skein_wall_meridian(g, f, &x, &r, &dx, &dr);
        step = ((x - p[0]) * dx + (r - rho) * dr) / (dx * dx + dr * dr);
        f -= step;
        if (f < 0.0)
            f = 0.0;
        if (f > 1.0)
            f = 1.0;
        if (fabs(step) < 1e-14)
            break;
    }
    skein_wall_meridian(g, f, &x, &r, &dx, &dr);
    skein_wall_meridian_normal(g, dx, dr, &mx, &mr);
    y[0] = x;
    y[1] = r * skein_cos(ph);
    y[2] = r * skein_sin(ph);
    nrm[0] = mx;
    nrm[1] = mr * skein_cos(ph);
    nrm[2] = mr * skein_sin(ph);
    return 2.0 * f - 1.0;
}

skein_status skein_wall_foot_param(const skein_wall_geom *g, const double p[3],
                                   double foot[3], double normal[3], double *dist, double *t,
                                   double *phi)
{
    double d[3];
    if (!g || !p || !foot || !normal || !dist || !t || !phi || g->n == 0)
        return SKEIN_ERR_ARG;
    if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
        return SKEIN_ERR_ARG;
    if (g->shape == SKEIN_WALL_SHAPE_REVOLUTION) {
        *t = foot_revolution(g, p, foot, normal);
        *phi = skein_atan2(p[2], p[1]);
    } else if (g->shape == SKEIN_WALL_SHAPE_SPHERE) {
        double r = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]), a = g->axes[0];
        int i;
        for (i = 0; i < 3; i++)
            normal[i] = r > 0.0 ? p[i] / r : (i == 0);
        for (i = 0; i < 3; i++)
            foot[i] = a * normal[i];
    } else {
        foot_ellipsoid(g->axes, p, foot, normal);
    }
    if (g->shape != SKEIN_WALL_SHAPE_REVOLUTION) {
        *t = foot[0] / g->axes[0];
        *t = *t > 1.0 ? 1.0 : *t < -1.0 ? -1.0 : *t;
        *phi = skein_atan2(foot[2] / g->axes[2], foot[1] / g->axes[1]);
    }
    if (*phi < 0.0)
        *phi += 2.0 * SK_PI;
    d[0] = p[0] - foot[0];
    d[1] = p[1] - foot[1];
    d[2] = p[2] - foot[2];
    *dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return SKEIN_OK;
}

skein_status skein_wall_foot(const skein_wall_geom *g, const double p[3], double foot[3],
                             double normal[3], double *dist)
{
    double t, phi;
    return skein_wall_foot_param(g, p, foot, normal, dist, &t, &phi);
}

skein_status skein_wall_image_make(const skein_wall_geom *g, const double x[3],
                                   const double f[3], skein_wall_image *img)
{
    double nrm[3], dist;
    skein_status st;
    int i;
    if (!img || !f)
        return SKEIN_ERR_ARG;
    st = skein_wall_foot(g, x, img->foot, nrm, &dist);
    if (st != SKEIN_OK)
        return st;
    img->h = 0.0;
    for (i = 0; i < 3; i++) {
        img->x[i] = x[i];
        img->f[i] = f[i];
        img->e[i] = -nrm[i];
        img->h += (x[i] - img->foot[i]) * img->e[i];
    }
    if (!(img->h > 0.0) || !skein_wall_contains(g, x[0], x[1], x[2]))
        return SKEIN_ERR_GEOMETRY;
    return SKEIN_OK;
}

/* Blake (1971), Proc. Camb. Phil. Soc. 70, 303: with R = x - x_m (x_m the mirror point at
 * height -h), M = I - 2 e e and g = M F,
 *   8 pi mu u_B = -G(R) F + 2h g_k d/dR_k [ h R / |R|^3 - (e / |R| + R (R.e) / |R|^3) ],
 * G(R) = I / |R| + R R / |R|^3; the derivative is expanded below. */
void skein_wall_blake_init(const skein_wall_image *im, double mu, skein_wall_blake *b)
{
    const double fe = im->f[0] * im->e[0] + im->f[1] * im->e[1] + im->f[2] * im->e[2];
    const double pre = 1.0 / (8.0 * SK_PI * mu), h2 = 2.0 * im->h, ph = pre * h2;
    double gx, gy, gz;
    b->h = im->h;
    b->ex = im->e[0]; b->ey = im->e[1]; b->ez = im->e[2];
    gx = im->f[0] - 2.0 * fe * b->ex;
    gy = im->f[1] - 2.0 * fe * b->ey;
    gz = im->f[2] - 2.0 * fe * b->ez;
    b->mx = im->x[0] - h2 * b->ex;
    b->my = im->x[1] - h2 * b->ey;
    b->mz = im->x[2] - h2 * b->ez;
    b->pFx = pre * im->f[0]; b->pFy = pre * im->f[1]; b->pFz = pre * im->f[2];
    b->pgx = ph * gx; b->pgy = ph * gy; b->pgz = ph * gz;
    b->pge = ph * (gx * b->ex + gy * b->ey + gz * b->ez);
}

void skein_wall_blake_add(const skein_wall_image *im, double mu, const double t[3],
                          double u[3])
{
    skein_wall_blake b;
    double vx, vy, vz;
    skein_wall_blake_init(im, mu, &b);
    skein_wall_blake_at(&b, t[0], t[1], t[2], &vx, &vy, &vz);
    u[0] += vx;
    u[1] += vy;
    u[2] += vz;
}

void skein_wall_images_add(const skein_wall_image *im, size_t ni, double mu, size_t m,
                           const double *tx, const double *ty, const double *tz, double *ax,
                           double *ay, double *az)
{
    size_t p, j;
    for (p = 0; p < ni; p++) {
        skein_wall_blake bl;
        skein_wall_blake_init(&im[p], mu, &bl);
#pragma omp simd
        for (j = 0; j < m; j++) {
            double vx, vy, vz;
            skein_wall_blake_at(&bl, tx[j], ty[j], tz[j], &vx, &vy, &vz);
            ax[j] += vx;
            ay[j] += vy;
            az[j] += vz;
        }
    }
}

void skein_wall_blakes_add(const skein_wall_blake *bl, size_t ni, size_t m, const double *tx,
                           const double *ty, const double *tz, double *ax, double *ay,
                           double *az)
{
    size_t p, j;
    for (p = 0; p < ni; p++) {
        const skein_wall_blake *b = &bl[p];
#pragma omp simd
        for (j = 0; j < m; j++) {
            double vx, vy, vz;
            skein_wall_blake_at(b, tx[j], ty[j], tz[j], &vx, &vy, &vz);
            ax[j] += vx;
            ay[j] += vy;
            az[j] += vz;
        }
    }
}

typedef struct image_ctx {
    size_t ni;
    const skein_wall_image *img;
    double mu;
    const double *tx, *ty, *tz;
    double *ux, *uy, *uz;
} image_ctx;

#define IMAGE_BLOCK 64

/* Targets [b, e) in blocks: for each image (in index order) the Blake field of
 * skein_wall_blake_add at every target of the block, written with the target as the inner,
 * vectorised index. Each target sums the images in index order (bit-identical for any thread
 * count). */
static void image_range(void *ctx, size_t b, size_t e, int worker)
{
    const image_ctx *c = (const image_ctx *)ctx;
    double ax[IMAGE_BLOCK], ay[IMAGE_BLOCK], az[IMAGE_BLOCK];
    size_t j0;
    (void)worker;
    for (j0 = b; j0 < e; j0 += IMAGE_BLOCK) {
        size_t m = e - j0 < IMAGE_BLOCK ? e - j0 : IMAGE_BLOCK, j;
        const double *tx = c->tx + j0, *ty = c->ty + j0, *tz = c->tz + j0;
        for (j = 0; j < m; j++)
            ax[j] = ay[j] = az[j] = 0.0;
        skein_wall_images_add(c->img, c->ni, c->mu, m, tx, ty, tz, ax, ay, az);
        for (j = 0; j < m; j++) {
            c->ux[j0 + j] += ax[j];
            c->uy[j0 + j] += ay[j];
            c->uz[j0 + j] += az[j];
        }
    }
}

skein_status skein_wall_image_velocity(size_t ni, const skein_wall_image *img, double mu,
                                       size_t nt, const double *tx, const double *ty,
                                       const double *tz, double *ux, double *uy, double *uz)
{
    image_ctx c;
    if (ni == 0 || nt == 0)
        return SKEIN_OK;
    if (!img || !tx || !ty || !tz || !ux || !uy || !uz || !(mu > 0.0))
        return SKEIN_ERR_ARG;
    c.ni = ni;
    c.img = img;
    c.mu = mu;
    c.tx = tx; c.ty = ty; c.tz = tz;
    c.ux = ux; c.uy = uy; c.uz = uz;
    return skein_port_parallel_for(nt, image_range, &c);
}
