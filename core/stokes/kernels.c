/* Direct-sum Stokes kernels (Stokeslet, double layer, rotlet).
 * One target per outer iteration and an inner sum over the sources in SKEIN_LANES fixed
 * partial sums (core/base/lanes.h): each target's sum is the same sequence of operations
 * whichever thread runs it, whatever vector width the compiler picks and whichever compiler
 * builds it (the lane loop is elementwise: vectorised at any width, or not at all, it
 * performs the same operations). r^2 == 0 pairs are masked out rather than branched over.
 * Products that feed a sum are fused by explicit C99 fma(), correctly rounded and so the same
 * bits from an FMA instruction or from libm (docs/architecture.md, determinism contract);
 * the build turns off every fusion the source does not spell (-ffp-contract=off). */
#include <math.h>
#include "skein_stokes.h"
#include "skein_port.h"
#include "../base/lanes.h"
#include "stresslet_term.h"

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

/* Source j into lane k of the target's partial sums (core/base/lanes.h). Each range below
 * runs whole blocks of SKEIN_LANES sources through a lane loop of constant trip count (gcc and
 * clang vectorise it at the width they pick; elementwise, so every width gives the same bits),
 * then the last partial block. */
static inline void stokeslet_pair(const kernel_ctx *c, double x, double y, double z, size_t j,
                                  int k, double *vx, double *vy, double *vz)
{
    const double fx = c->ax[j], fy = c->ay[j], fz = c->az[j];
    const double dx = x - c->sx[j], dy = y - c->sy[j], dz = z - c->sz[j];
    const double inv = skein_lanes_inv_r(fma(dz, dz, fma(dy, dy, dx * dx)));
    const double fr = fma(dz, fz, fma(dy, fy, dx * fx)) * (inv * inv * inv);
    vx[k] = fma(dx, fr, fma(fx, inv, vx[k]));
    vy[k] = fma(dy, fr, fma(fy, inv, vy[k]));
    vz[k] = fma(dz, fr, fma(fz, inv, vz[k]));
}

/* t: the target; cq: its subtracted density (0 when none). */
static inline void stresslet_pair(const kernel_ctx *c, const double *t, const double *cq,
                                  size_t j, int k, double *vx, double *vy, double *vz)
{
    skein_stresslet_term(t[0] - c->sx[j], t[1] - c->sy[j], t[2] - c->sz[j], c->ax[j] - cq[0],
                         c->ay[j] - cq[1], c->az[j] - cq[2], c->nx[j], c->ny[j], c->nz[j], k,
                         vx, vy, vz);
}

static inline void rotlet_pair(const kernel_ctx *c, double x, double y, double z, size_t j,
                               int k, double *vx, double *vy, double *vz)
{
    const double lx = c->ax[j], ly = c->ay[j], lz = c->az[j];
    const double dx = x - c->sx[j], dy = y - c->sy[j], dz = z - c->sz[j];
    const double inv = skein_lanes_inv_r(fma(dz, dz, fma(dy, dy, dx * dx)));
    const double inv3 = inv * inv * inv;
    vx[k] = fma(fma(ly, dz, -(lz * dy)), inv3, vx[k]);
    vy[k] = fma(fma(lz, dx, -(lx * dz)), inv3, vy[k]);
    vz[k] = fma(fma(lx, dy, -(ly * dx)), inv3, vz[k]);
}

/* The target's three sums into u, scaled. */
static void add_total(const kernel_ctx *c, size_t i, const double *vx, const double *vy,
                      const double *vz)
{
    c->ux[i] += c->scale * skein_lanes_total(vx);
    c->uy[i] += c->scale * skein_lanes_total(vy);
    c->uz[i] += c->scale * skein_lanes_total(vz);
}

static void stokeslet_range(const kernel_ctx *c, size_t b, size_t e)
{
    const size_t ns = c->ns;
    size_t i, j;
    int k;
    for (i = b; i < e; i++) {
        const double x = c->tx[i], y = c->ty[i], z = c->tz[i];
        double vx[SKEIN_LANES] = {0}, vy[SKEIN_LANES] = {0}, vz[SKEIN_LANES] = {0};
        for (j = 0; j + SKEIN_LANES <= ns; j += SKEIN_LANES)
            for (k = 0; k < SKEIN_LANES; k++)
                stokeslet_pair(c, x, y, z, j + (size_t)k, k, vx, vy, vz);
        for (k = 0; j + (size_t)k < ns; k++)
            stokeslet_pair(c, x, y, z, j + (size_t)k, k, vx, vy, vz);
        add_total(c, i, vx, vy, vz);
    }
}

static void stresslet_range(const kernel_ctx *c, size_t b, size_t e)
{
    const size_t ns = c->ns;
    size_t i, j;
    int k;
    for (i = b; i < e; i++) {
        const double t[3] = {c->tx[i], c->ty[i], c->tz[i]};
        const double cq[3] = {c->cx ? c->cx[i] : 0.0, c->cy ? c->cy[i] : 0.0,
                              c->cz ? c->cz[i] : 0.0};
        double vx[SKEIN_LANES] = {0}, vy[SKEIN_LANES] = {0}, vz[SKEIN_LANES] = {0};
        for (j = 0; j + SKEIN_LANES <= ns; j += SKEIN_LANES)
            for (k = 0; k < SKEIN_LANES; k++)
                stresslet_pair(c, t, cq, j + (size_t)k, k, vx, vy, vz);
        for (k = 0; j + (size_t)k < ns; k++)
            stresslet_pair(c, t, cq, j + (size_t)k, k, vx, vy, vz);
        add_total(c, i, vx, vy, vz);
    }
}

static void rotlet_range(const kernel_ctx *c, size_t b, size_t e)
{
    const size_t ns = c->ns;
    size_t i, j;
    int k;
    for (i = b; i < e; i++) {
        const double x = c->tx[i], y = c->ty[i], z = c->tz[i];
        double vx[SKEIN_LANES] = {0}, vy[SKEIN_LANES] = {0}, vz[SKEIN_LANES] = {0};
        for (j = 0; j + SKEIN_LANES <= ns; j += SKEIN_LANES)
            for (k = 0; k < SKEIN_LANES; k++)
                rotlet_pair(c, x, y, z, j + (size_t)k, k, vx, vy, vz);
        for (k = 0; j + (size_t)k < ns; k++)
            rotlet_pair(c, x, y, z, j + (size_t)k, k, vx, vy, vz);
        add_total(c, i, vx, vy, vz);
    }
}

static void kernel_range(void *ctx, size_t b, size_t e, int worker)
{
    const kernel_ctx *c = (const kernel_ctx *)ctx;
    (void)worker;
    switch (c->kind) {
    case K_STOKESLET: stokeslet_range(c, b, e); break;
    case K_STRESSLET: stresslet_range(c, b, e); break;
    default: rotlet_range(c, b, e); break;
    }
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
    st = skein_port_parallel_gather(nt, kernel_range, c, SKEIN_PORT_OUT({c->ux, sizeof *c->ux}, {c->uy, sizeof *c->uy}, {c->uz, sizeof *c->uz}));
    skein_port_trace_work(name, (double)nt * (double)c->ns); /* target x source pairs */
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
    c.scale = SKEIN_STRESSLET_SCALE;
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
