/* The Blake image sum over a bed of fibers, clustered by fiber: the field of a far fiber's
 * images is smooth along both fibers, so it acts through a few proxy images at Chebyshev
 * points of the source fiber and is sampled at as many Chebyshev points of the target fiber
 * (a two-sided Chebyshev interpolation, one level, clusters = fibers). This replaces the
 * N x N image sum, which cost about as much as the fiber-fiber Stokeslet sum. */
#include <math.h>
#include "skein_wall.h"
#include "skein_port.h"
#include "wall_internal.h"
#include "../base/elem.h"

#define K SKEIN_WALL_IMAGE_PROXIES
#define SK_PI 3.14159265358979323846

/* Far pair: |c_a - c_b| THETA >= r_a + r_b. Measured on the 800 x 32 bed of bench_wall_near
 * (largest difference from the full sum over max |full|): 0.5 2.3e-8, 0.8 4.0e-7, 1.0 1.4e-6. */
#ifndef SKEIN_WALL_IMAGE_THETA
#define SKEIN_WALL_IMAGE_THETA 0.7
#endif

typedef struct fibers_ctx {
    const skein_wall_geom *g;
    size_t nfib;
    int n;
    const skein_wall_image *img;
    double mu;
    const skein_wall_fiber_proxies *px;
    skein_wall_fiber_proxies *pw; /* proxy_range's output (= px) */
    /* targets of skein_wall_image_velocity_points */
    size_t nt;
    const double *tx, *ty, *tz;
    double *ux, *uy, *uz;
} fibers_ctx;

/* Lagrange basis of the m abscissae a at v. */
static void lagrange(int m, const double *a, double v, double *l)
{
    int i, k;
    for (i = 0; i < m; i++) {
        l[i] = 1.0;
        for (k = 0; k < m; k++)
            if (k != i)
                l[i] *= (v - a[k]) / (a[i] - a[k]);
    }
}

/* Point p of fiber b's curve (p < K: at sigma_p) from its node positions. */
static void curve_point(const fibers_ctx *c, size_t b, int p, double y[3])
{
    int j;
    y[0] = y[1] = y[2] = 0.0;
    for (j = 0; j < c->n; j++) {
        const double *x = c->img[b * (size_t)c->n + (size_t)j].x;
        const double l = c->px->node_at_proxy[p][j];
        y[0] += l * x[0];
        y[1] += l * x[1];
        y[2] += l * x[2];
    }
}

/* Source fibers [b, e): proxy images (forces transferred by the proxy basis) and the ball of
 * nodes and proxies. */
static void proxy_range(void *ctx, size_t b, size_t e, int worker)
{
    fibers_ctx *c = (fibers_ctx *)ctx;
    const int n = c->n;
    size_t i;
    for (i = b; i < e; i++) {
        skein_wall_image *pi = c->pw->img + i * K;
        double *ball = c->pw->ball + 4 * i, r2 = 0.0;
        int p, j, a;
        c->pw->ok[i] = 1;
        for (a = 0; a < 3; a++) {
            ball[a] = 0.0;
            for (j = 0; j < n; j++)
                ball[a] += c->img[i * (size_t)n + (size_t)j].x[a];
            ball[a] /= n;
        }
        for (p = 0; p < K; p++) {
            double y[3], f[3] = {0.0, 0.0, 0.0}, d2;
            curve_point(c, i, p, y);
            for (j = 0; j < n; j++)
                for (a = 0; a < 3; a++)
                    f[a] += c->px->proxy_at_node[j][p] * c->img[i * (size_t)n + (size_t)j].f[a];
            if (skein_wall_image_make(c->g, y, f, &pi[p]) != SKEIN_OK)
                c->pw->ok[i] = 0;
            else
                skein_wall_blake_init(&pi[p], c->mu, &c->pw->bl[i * K + (size_t)p]);
            d2 = (y[0] - ball[0]) * (y[0] - ball[0]) + (y[1] - ball[1]) * (y[1] - ball[1]) +
                 (y[2] - ball[2]) * (y[2] - ball[2]);
            r2 = d2 > r2 ? d2 : r2;
        }
        for (j = 0; j < n; j++) {
            const double *x = c->img[i * (size_t)n + (size_t)j].x;
            double d2 = (x[0] - ball[0]) * (x[0] - ball[0]) + (x[1] - ball[1]) * (x[1] - ball[1]) +
                        (x[2] - ball[2]) * (x[2] - ball[2]);
            r2 = d2 > r2 ? d2 : r2;
        }
        ball[3] = sqrt(r2);
        for (j = 0; j < n; j++)
            skein_wall_blake_init(&c->img[i * (size_t)n + (size_t)j], c->mu,
                                  &c->pw->bn[i * (size_t)n + (size_t)j]);
    }
    (void)worker;
}

/* Target fibers [b, e): every source fiber in index order, near ones image by image at the
 * nodes, far ones proxy by proxy at the K sample points; then the samples interpolated to
 * the nodes. */
static void target_range(void *ctx, size_t b, size_t e, int worker)
{
    fibers_ctx *c = (fibers_ctx *)ctx;
    const int n = c->n;
    double tx[SKEIN_FIBER_NODES], ty[SKEIN_FIBER_NODES], tz[SKEIN_FIBER_NODES];
    double nx[SKEIN_FIBER_NODES], ny[SKEIN_FIBER_NODES], nz[SKEIN_FIBER_NODES];
    double sx[K], sy[K], sz[K], fx[K], fy[K], fz[K];
    size_t a;
    (void)worker;
    for (a = b; a < e; a++) {
        const double *ca = c->px->ball + 4 * a;
        size_t s;
        int j, q;
        for (j = 0; j < n; j++) {
            const double *x = c->img[a * (size_t)n + (size_t)j].x;
            tx[j] = x[0];
            ty[j] = x[1];
            tz[j] = x[2];
            nx[j] = ny[j] = nz[j] = 0.0;
        }
        for (q = 0; q < K; q++) {
            double y[3];
            curve_point(c, a, q, y);
            sx[q] = y[0];
            sy[q] = y[1];
            sz[q] = y[2];
            fx[q] = fy[q] = fz[q] = 0.0;
        }
        for (s = 0; s < c->nfib; s++) {
            const double *cb = c->px->ball + 4 * s;
            double dx = ca[0] - cb[0], dy = ca[1] - cb[1], dz = ca[2] - cb[2];
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            int far = c->px->ok[s] && d * SKEIN_WALL_IMAGE_THETA >= ca[3] + cb[3];
            if (far)
                skein_wall_blakes_add(c->px->bl + s * K, K, K, sx, sy, sz, fx, fy, fz);
            else
                skein_wall_blakes_add(c->px->bn + s * (size_t)n, (size_t)n, (size_t)n, tx, ty, tz,
                                      nx, ny, nz);
        }
        for (j = 0; j < n; j++) {
            size_t k = a * (size_t)n + (size_t)j;
            double vx = nx[j], vy = ny[j], vz = nz[j];
            for (q = 0; q < K; q++) {
                double l = c->px->proxy_at_node[j][q];
                vx += l * fx[q];
                vy += l * fy[q];
                vz += l * fz[q];
            }
            c->ux[k] += vx;
            c->uy[k] += vy;
            c->uz[k] += vz;
        }
    }
}

#define POINT_BLOCK 8

/* Target blocks [b, e) of skein_wall_image_velocity_points: block k holds targets
 * [8k, 8k + 8); every source fiber in index order, through its proxies when far from the
 * block's bounding ball, image by image when near. */
static void point_range(void *ctx, size_t b, size_t e, int worker)
{
    fibers_ctx *c = (fibers_ctx *)ctx;
    const int n = c->n;
    double ax[POINT_BLOCK], ay[POINT_BLOCK], az[POINT_BLOCK];
    size_t blk;
    (void)worker;
    for (blk = b; blk < e; blk++) {
        size_t j0 = blk * POINT_BLOCK, m = c->nt - j0 < POINT_BLOCK ? c->nt - j0 : POINT_BLOCK;
        const double *tx = c->tx + j0, *ty = c->ty + j0, *tz = c->tz + j0;
        double ca[3] = {0.0, 0.0, 0.0}, r2 = 0.0, ra;
        size_t j, s;
        for (j = 0; j < m; j++) {
            ca[0] += tx[j];
            ca[1] += ty[j];
            ca[2] += tz[j];
            ax[j] = ay[j] = az[j] = 0.0;
        }
        ca[0] /= (double)m;
        ca[1] /= (double)m;
        ca[2] /= (double)m;
        for (j = 0; j < m; j++) {
            double dx = tx[j] - ca[0], dy = ty[j] - ca[1], dz = tz[j] - ca[2];
            double d2 = dx * dx + dy * dy + dz * dz;
            r2 = d2 > r2 ? d2 : r2;
        }
        ra = sqrt(r2);
        for (s = 0; s < c->nfib; s++) {
            const double *cb = c->px->ball + 4 * s;
            double dx = ca[0] - cb[0], dy = ca[1] - cb[1], dz = ca[2] - cb[2];
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            if (c->px->ok[s] && d * SKEIN_WALL_IMAGE_THETA >= ra + cb[3])
                skein_wall_blakes_add(c->px->bl + s * K, K, m, tx, ty, tz, ax, ay, az);
            else
                skein_wall_blakes_add(c->px->bn + s * (size_t)n, (size_t)n, m, tx, ty, tz, ax, ay,
                                      az);
        }
        for (j = 0; j < m; j++) {
            c->ux[j0 + j] += ax[j];
            c->uy[j0 + j] += ay[j];
            c->uz[j0 + j] += az[j];
        }
    }
}

skein_status skein_wall_fiber_proxies_make(const skein_wall_geom *g, size_t nfib, int n,
                                           const double *tn, size_t ni,
                                           const skein_wall_image *img, double mu,
                                           skein_wall_fiber_proxies *px)
{
    fibers_ctx c;
    double sig[K];
    skein_status st;
    int p, j;
    if (!g || !tn || !img || !px || !(mu > 0.0) || n <= K || n > SKEIN_FIBER_NODES ||
        nfib > SKEIN_MAX_FIBERS || ni != nfib * (size_t)n)
        return SKEIN_ERR_ARG;
    px->nfib = 0;
    px->n = n;
    px->mu = mu;
    for (p = 0; p < K; p++)
        sig[p] = -skein_cos(SK_PI * (p + 0.5) / K);
    for (p = 0; p < K; p++)
        lagrange(n, tn, sig[p], px->node_at_proxy[p]);
    for (j = 0; j < n; j++)
        lagrange(K, sig, tn[j], px->proxy_at_node[j]);
    c.g = g;
    c.nfib = nfib;
    c.n = n;
    c.img = img;
    c.mu = mu;
    c.px = px;
    c.pw = px;
    st = skein_port_parallel_for(nfib, proxy_range, &c);
    if (st == SKEIN_OK)
        px->nfib = nfib;
    return st;
}

/* The context of the two sums over made proxies. */
static skein_status sum_ctx(const skein_wall_fiber_proxies *px, size_t ni,
                            const skein_wall_image *img, double *ux, double *uy, double *uz,
                            fibers_ctx *c)
{
    if (!px || !img || !ux || !uy || !uz)
        return SKEIN_ERR_ARG;
    if (px->nfib == 0 || px->nfib * (size_t)px->n != ni)
        return SKEIN_ERR_STATE;
    c->g = 0;
    c->nfib = px->nfib;
    c->n = px->n;
    c->img = img;
    c->mu = px->mu;
    c->px = px;
    c->pw = 0;
    c->ux = ux; c->uy = uy; c->uz = uz;
    return SKEIN_OK;
}

skein_status skein_wall_image_velocity_proxied(const skein_wall_fiber_proxies *px, size_t ni,
                                               const skein_wall_image *img, double *ux,
                                               double *uy, double *uz)
{
    fibers_ctx c;
    skein_status st;
    if (ni == 0)
        return SKEIN_OK;
    st = sum_ctx(px, ni, img, ux, uy, uz, &c);
    return st != SKEIN_OK ? st : skein_port_parallel_for(c.nfib, target_range, &c);
}

skein_status skein_wall_image_velocity_points(const skein_wall_fiber_proxies *px, size_t ni,
                                              const skein_wall_image *img, size_t nt,
                                              const double *tx, const double *ty,
                                              const double *tz, double *ux, double *uy,
                                              double *uz)
{
    fibers_ctx c;
    skein_status st;
    if (ni == 0 || nt == 0)
        return SKEIN_OK;
    if (!tx || !ty || !tz)
        return SKEIN_ERR_ARG;
    st = sum_ctx(px, ni, img, ux, uy, uz, &c);
    if (st != SKEIN_OK)
        return st;
    c.nt = nt;
    c.tx = tx; c.ty = ty; c.tz = tz;
    return skein_port_parallel_for((nt + POINT_BLOCK - 1) / POINT_BLOCK, point_range, &c);
}

skein_status skein_wall_image_velocity_fibers(const skein_wall_geom *g, size_t nfib, int n,
                                              const double *tn, size_t ni,
                                              const skein_wall_image *img, double mu,
                                              skein_wall_fiber_proxies *px, double *ux,
                                              double *uy, double *uz)
{
    skein_status st;
    if (ni == 0)
        return SKEIN_OK;
    if (!ux || !uy || !uz || !(mu > 0.0))
        return SKEIN_ERR_ARG;
    st = skein_wall_fiber_proxies_make(g, nfib, n, tn, ni, img, mu, px);
    return st != SKEIN_OK ? st : skein_wall_image_velocity_proxied(px, ni, img, ux, uy, uz);
}
