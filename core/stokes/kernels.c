/* Direct-sum Stokes kernels (Stokeslet, double layer, rotlet).
 * One target per outer iteration and an inner sum over the sources in SKEIN_LANES fixed
 * partial sums (core/base/lanes.h): each target's sum is the same sequence of operations
 * whichever thread runs it, whatever vector width the compiler picks and whichever compiler
 * builds it. r^2 == 0 pairs are masked out rather than branched over so the lane loop stays
 * vectorised. */
#include <math.h>
#include "skein_stokes.h"
#include "skein_port.h"
#include "../base/lanes.h"

#define SK_PI 3.14159265358979323846

enum { K_STOKESLET, K_STRESSLET, K_ROTLET };

typedef struct kernel_ctx {
    int kind;
    const double *tx, *ty, *tz;
    size_t ns;
    const double *sx, *sy, *sz;
    const double *ax, *ay, *az;  /* force / density / torque */
    const double *nx, *ny, *nz;  /* stresslet: normal x weight */
    const double *cx, *cy, *cz;  /* stresslet: per-target subtracted density or NULL */
    double scale;
    double *ux, *uy, *uz;
} kernel_ctx;

/* One target's running sums: lane k holds the sources j with j % SKEIN_LANES == k. */
typedef struct lane_acc {
    double x, y, z;     /* target */
    double cx, cy, cz;  /* stresslet: subtracted density */
    double vx[SKEIN_LANES], vy[SKEIN_LANES], vz[SKEIN_LANES];
} lane_acc;

/* 1/r, or 0 for a coincident pair: computed unconditionally and then selected, so the lane
 * loop has no branch to if-convert (1/0 = inf is discarded; no trap is enabled). */
static inline double inv_r(double r2)
{
    const double inv = 1.0 / sqrt(r2);
    return r2 > 0.0 ? inv : 0.0;
}

/* Source j into lane k (the three kernels' pair formulas). */
static inline void stokeslet_pair(const kernel_ctx *c, lane_acc *a, size_t j, int k)
{
    const double dx = a->x - c->sx[j], dy = a->y - c->sy[j], dz = a->z - c->sz[j];
    const double fx = c->ax[j], fy = c->ay[j], fz = c->az[j];
    const double inv = inv_r(dx * dx + dy * dy + dz * dz);
    const double fr = (dx * fx + dy * fy + dz * fz) * inv * inv * inv;
    a->vx[k] += fx * inv + dx * fr;
    a->vy[k] += fy * inv + dy * fr;
    a->vz[k] += fz * inv + dz * fr;
}

static inline void stresslet_pair(const kernel_ctx *c, lane_acc *a, size_t j, int k)
{
    const double dx = a->x - c->sx[j], dy = a->y - c->sy[j], dz = a->z - c->sz[j];
    const double inv = inv_r(dx * dx + dy * dy + dz * dz);
    const double inv2 = inv * inv;
    const double rq = dx * (c->ax[j] - a->cx) + dy * (c->ay[j] - a->cy) + dz * (c->az[j] - a->cz);
    const double rn = dx * c->nx[j] + dy * c->ny[j] + dz * c->nz[j];
    const double s = rq * rn * (inv2 * inv2 * inv);
    a->vx[k] += dx * s;
    a->vy[k] += dy * s;
    a->vz[k] += dz * s;
}

static inline void rotlet_pair(const kernel_ctx *c, lane_acc *a, size_t j, int k)
{
    const double dx = a->x - c->sx[j], dy = a->y - c->sy[j], dz = a->z - c->sz[j];
    const double inv = inv_r(dx * dx + dy * dy + dz * dz);
    const double inv3 = inv * inv * inv;
    a->vx[k] += (c->ay[j] * dz - c->az[j] * dy) * inv3;
    a->vy[k] += (c->az[j] * dx - c->ax[j] * dz) * inv3;
    a->vz[k] += (c->ax[j] * dy - c->ay[j] * dx) * inv3;
}

/* Full blocks of SKEIN_LANES sources through the elementwise (vectorisable) lane loop, the
 * remainder through the same formula lane by lane: identical operations either way. */
#define LANE_SWEEP(PAIR, c, a)                                                  \
    do {                                                                        \
        size_t j0_ = 0;                                                         \
        int k_;                                                                 \
        for (; j0_ + SKEIN_LANES <= (c)->ns; j0_ += SKEIN_LANES) {              \
            _Pragma("omp simd")                                                 \
            for (k_ = 0; k_ < SKEIN_LANES; k_++)                                \
                PAIR((c), (a), j0_ + (size_t)k_, k_);                           \
        }                                                                       \
        for (k_ = 0; j0_ + (size_t)k_ < (c)->ns; k_++)                          \
            PAIR((c), (a), j0_ + (size_t)k_, k_);                               \
    } while (0)

static void target_range(const kernel_ctx *c, size_t b, size_t e)
{
    size_t i;
    for (i = b; i < e; i++) {
        lane_acc a;
        a.x = c->tx[i]; a.y = c->ty[i]; a.z = c->tz[i];
        a.cx = c->cx ? c->cx[i] : 0.0;
        a.cy = c->cy ? c->cy[i] : 0.0;
        a.cz = c->cz ? c->cz[i] : 0.0;
        skein_lanes_zero(a.vx);
        skein_lanes_zero(a.vy);
        skein_lanes_zero(a.vz);
        switch (c->kind) {
        case K_STOKESLET: LANE_SWEEP(stokeslet_pair, c, &a); break;
        case K_STRESSLET: LANE_SWEEP(stresslet_pair, c, &a); break;
        default: LANE_SWEEP(rotlet_pair, c, &a); break;
        }
        c->ux[i] += c->scale * skein_lanes_total(a.vx);
        c->uy[i] += c->scale * skein_lanes_total(a.vy);
        c->uz[i] += c->scale * skein_lanes_total(a.vz);
    }
}

static void kernel_range(void *ctx, size_t b, size_t e, int worker)
{
    const kernel_ctx *c = (const kernel_ctx *)ctx;
    (void)worker;
    target_range(c, b, e);
}

static int any_null3(const double *a, const double *b, const double *c)
{
    return !a || !b || !c;
}

static skein_status run(kernel_ctx *c, size_t nt)
{
    const char *name = c->kind == K_STOKESLET ? "stokeslet" :
                       c->kind == K_STRESSLET ? "stresslet" : "rotlet";
    skein_status st;
    skein_port_trace(name, 1);
    st = skein_port_parallel_for(nt, kernel_range, c);
    skein_port_trace(name, 0);
    return st;
}

skein_status skein_stokeslet_sum(size_t nt, const double *tx, const double *ty, const double *tz,
                                 size_t ns, const double *sx, const double *sy, const double *sz,
                                 const double *fx, const double *fy, const double *fz, double mu,
                                 double *ux, double *uy, double *uz)
{
    kernel_ctx c = {0};
    if (!(mu > 0.0))
        return SKEIN_ERR_ARG;
    if (nt == 0 || ns == 0)
        return SKEIN_OK;
    if (any_null3(tx, ty, tz) || any_null3(sx, sy, sz) || any_null3(fx, fy, fz) ||
        any_null3(ux, uy, uz))
        return SKEIN_ERR_ARG;
    c.kind = K_STOKESLET;
    c.tx = tx; c.ty = ty; c.tz = tz; c.ns = ns;
    c.sx = sx; c.sy = sy; c.sz = sz;
    c.ax = fx; c.ay = fy; c.az = fz;
    c.scale = 1.0 / (8.0 * SK_PI * mu);
    c.ux = ux; c.uy = uy; c.uz = uz;
    return run(&c, nt);
}

skein_status skein_stresslet_sum(size_t nt, const double *tx, const double *ty, const double *tz,
                                 size_t ns, const double *sx, const double *sy, const double *sz,
                                 const double *qx, const double *qy, const double *qz,
                                 const double *nwx, const double *nwy, const double *nwz,
                                 const double *cx, const double *cy, const double *cz,
                                 double *ux, double *uy, double *uz)
{
    kernel_ctx c = {0};
    if (nt == 0 || ns == 0)
        return SKEIN_OK;
    if (any_null3(tx, ty, tz) || any_null3(sx, sy, sz) || any_null3(qx, qy, qz) ||
        any_null3(nwx, nwy, nwz) || any_null3(ux, uy, uz))
        return SKEIN_ERR_ARG;
    if ((cx || cy || cz) && any_null3(cx, cy, cz))
        return SKEIN_ERR_ARG;
    c.kind = K_STRESSLET;
    c.tx = tx; c.ty = ty; c.tz = tz; c.ns = ns;
    c.sx = sx; c.sy = sy; c.sz = sz;
    c.ax = qx; c.ay = qy; c.az = qz;
    c.nx = nwx; c.ny = nwy; c.nz = nwz;
    c.cx = cx; c.cy = cy; c.cz = cz;
    c.scale = -3.0 / (4.0 * SK_PI);
    c.ux = ux; c.uy = uy; c.uz = uz;
    return run(&c, nt);
}

skein_status skein_rotlet_sum(size_t nt, const double *tx, const double *ty, const double *tz,
                              size_t ns, const double *sx, const double *sy, const double *sz,
                              const double *lx, const double *ly, const double *lz, double mu,
                              double *ux, double *uy, double *uz)
{
    kernel_ctx c = {0};
    if (!(mu > 0.0))
        return SKEIN_ERR_ARG;
    if (nt == 0 || ns == 0)
        return SKEIN_OK;
    if (any_null3(tx, ty, tz) || any_null3(sx, sy, sz) || any_null3(lx, ly, lz) ||
        any_null3(ux, uy, uz))
        return SKEIN_ERR_ARG;
    c.kind = K_ROTLET;
    c.tx = tx; c.ty = ty; c.tz = tz; c.ns = ns;
    c.sx = sx; c.sy = sy; c.sz = sz;
    c.ax = lx; c.ay = ly; c.az = lz;
    c.scale = 1.0 / (8.0 * SK_PI * mu);
    c.ux = ux; c.uy = uy; c.uz = uz;
    return run(&c, nt);
}

/* ---- scalar references: the textbook formulas, one pair at a time ------------------- */

skein_status skein_stokeslet_sum_ref(size_t nt, const double *tx, const double *ty,
                                     const double *tz, size_t ns, const double *sx,
                                     const double *sy, const double *sz, const double *fx,
                                     const double *fy, const double *fz, double mu, double *ux,
                                     double *uy, double *uz)
{
    size_t i, j;
    if (!(mu > 0.0))
        return SKEIN_ERR_ARG;
    if (nt == 0 || ns == 0)
        return SKEIN_OK;
    if (any_null3(tx, ty, tz) || any_null3(sx, sy, sz) || any_null3(fx, fy, fz) ||
        any_null3(ux, uy, uz))
        return SKEIN_ERR_ARG;
    for (i = 0; i < nt; i++) {
        double vx = 0, vy = 0, vz = 0;
        for (j = 0; j < ns; j++) {
            double dx = tx[i] - sx[j], dy = ty[i] - sy[j], dz = tz[i] - sz[j];
            double r2 = dx * dx + dy * dy + dz * dz, r, fr;
            if (r2 == 0.0)
                continue;
            r = sqrt(r2);
            fr = (dx * fx[j] + dy * fy[j] + dz * fz[j]) / r2;
            vx += (fx[j] + dx * fr) / r;
            vy += (fy[j] + dy * fr) / r;
            vz += (fz[j] + dz * fr) / r;
        }
        ux[i] += vx / (8.0 * SK_PI * mu);
        uy[i] += vy / (8.0 * SK_PI * mu);
        uz[i] += vz / (8.0 * SK_PI * mu);
    }
    return SKEIN_OK;
}

skein_status skein_stresslet_sum_ref(size_t nt, const double *tx, const double *ty,
                                     const double *tz, size_t ns, const double *sx,
                                     const double *sy, const double *sz, const double *qx,
                                     const double *qy, const double *qz, const double *nwx,
                                     const double *nwy, const double *nwz, const double *cx,
                                     const double *cy, const double *cz, double *ux,
                                     double *uy, double *uz)
{
    size_t i, j;
    if (nt == 0 || ns == 0)
        return SKEIN_OK;
    if (any_null3(tx, ty, tz) || any_null3(sx, sy, sz) || any_null3(qx, qy, qz) ||
        any_null3(nwx, nwy, nwz) || any_null3(ux, uy, uz))
        return SKEIN_ERR_ARG;
    if ((cx || cy || cz) && any_null3(cx, cy, cz))
        return SKEIN_ERR_ARG;
    for (i = 0; i < nt; i++) {
        double vx = 0, vy = 0, vz = 0;
        double c0 = cx ? cx[i] : 0, c1 = cy ? cy[i] : 0, c2 = cz ? cz[i] : 0;
        for (j = 0; j < ns; j++) {
            double dx = tx[i] - sx[j], dy = ty[i] - sy[j], dz = tz[i] - sz[j];
            double r2 = dx * dx + dy * dy + dz * dz, r5, s;
            if (r2 == 0.0)
                continue;
            r5 = r2 * r2 * sqrt(r2);
            s = (dx * (qx[j] - c0) + dy * (qy[j] - c1) + dz * (qz[j] - c2)) *
                (dx * nwx[j] + dy * nwy[j] + dz * nwz[j]) / r5;
            vx += dx * s;
            vy += dy * s;
            vz += dz * s;
        }
        ux[i] += -3.0 / (4.0 * SK_PI) * vx;
        uy[i] += -3.0 / (4.0 * SK_PI) * vy;
        uz[i] += -3.0 / (4.0 * SK_PI) * vz;
    }
    return SKEIN_OK;
}
