/* Active carpet: the flow of a given stress jump. Upsampling of fbar onto the fine S grid,
 * the collocation solve for the displaced wall/nucleus Stokeslets, and evaluation of the
 * velocity and of the wall shear d_n u (gradient of the Stokeslet sums). */
#include <math.h>
#include <string.h>
#include "skein_carpet.h"
#include "skein_la.h"
#include "../base/lanes.h"
#include "skein_port.h"
#include "skein_stokes.h"
#include "carpet_bie.h"
#include "carpet_defectq.h"

#define PI_ 3.14159265358979323846

/* Velocity sums go through the shared Stokeslet kernel (one place for the kernel). */
static skein_status sl_sum(size_t nt, const double *tx, const double *ty, const double *tz, size_t ns,
                           const double *sx, const double *sy, const double *sz, const double *fx,
                           const double *fy, const double *fz, double mu, double *ux, double *uy, double *uz)
{
    return skein_stokeslet_sum(nt, tx, ty, tz, ns, sx, sy, sz, fx, fy, fz, mu, ux, uy, uz);
}

/* Spectral upsampling of the three components of v (wall grid, per unit area of S) to the
 * fine grid, multiplied by the fine S weights: out = v_fine * gw. Azimuthal mode m of a
 * smooth field is sin^|m| t times a polynomial in cos t, so even modes are interpolated as
 * polynomials in cos t and odd modes after dividing by sin t (lag_odd folds that in). */
static void upsample(const skein_carpet *c, skein_carpet_work *ws, const double *v0, const double *v1,
                     const double *v2, double *o0, double *o1, double *o2)
{
    const int nt = c->nt, np = c->np, nh = np / 2 + 1, U = c->par.upsample, nfp = c->nfp;
    const double *vin[3];
    double *vout[3];
    int comp, i, j, m;
    vin[0] = v0;
    vin[1] = v1;
    vin[2] = v2;
    vout[0] = o0;
    vout[1] = o1;
    vout[2] = o2;
    if (U == 1) {
        for (comp = 0; comp < 3; comp++)
            for (i = 0; i < c->nw; i++)
                vout[comp][i] = vin[comp][i] * c->gw[i];
        return;
    }
    for (comp = 0; comp < 3; comp++) {
        double *are = ws->cre[comp], *aim = ws->cim[comp];
        double *fre = are + (size_t)nt * nh, *fim = aim + (size_t)nt * nh;
        const double *v = vin[comp];
        double *o = vout[comp];
        for (i = 0; i < nt; i++)
            for (m = 0; m < nh; m++) {
                double sr = 0.0, si = 0.0;
                for (j = 0; j < np; j++) {
                    int idx = (int)(((long)U * m * j) % nfp);
                    sr += v[i * np + j] * c->ctab[idx];
                    si += v[i * np + j] * c->stab[idx];
                }
                /* synthesis weights: 1 for m = 0 and Nyquist, 2 otherwise; 1/np normalisation */
                are[i * nh + m] = sr * ((m == 0 || 2 * m == np) ? 1.0 : 2.0) / np;
                aim[i * nh + m] = (2 * m == np || m == 0) ? 0.0 : si * 2.0 / np;
            }
        for (i = 0; i < c->nft; i++)
            for (m = 0; m < nh; m++) {
                const double *L = (m % 2 ? c->lag_odd : c->lag_even) + (size_t)i * nt;
                double sr = 0.0, si = 0.0;
                for (j = 0; j < nt; j++) {
                    sr += L[j] * are[j * nh + m];
                    si += L[j] * aim[j * nh + m];
                }
                fre[i * nh + m] = sr;
                fim[i * nh + m] = si;
            }
        for (i = 0; i < c->nft; i++)
            for (j = 0; j < nfp; j++) {
                double s = 0.0;
                for (m = 0; m < nh; m++) {
                    int idx = (int)(((long)m * j) % nfp);
                    s += fre[i * nh + m] * c->ctab[idx] + fim[i * nh + m] * c->stab[idx];
                }
                o[i * nfp + j] = s * c->gw[i * nfp + j];
            }
    }
}

/* Highest spherical-harmonic degree kept in fbar and in the wall shear. */
static int filter_degree(const skein_carpet *c)
{
    int l = (int)floor(c->par.filter * (c->nt - 1) + 1e-9);
    return l < 1 ? 1 : l;
}

/* ---- gradient of Stokeslet sums along a direction ------------------------------------- */
typedef struct grad_ctx {
    const double *tx, *ty, *tz, *dx, *dy, *dz;
    size_t ns;
    const double *sx, *sy, *sz, *fx, *fy, *fz;
    double k8;
    double *gx, *gy, *gz;
} grad_ctx;

/* g += (d . grad) u for u = sum G(x - y) F:
 *   8 pi mu (d.grad) u = [-(r.d) F + d (r.F) + r (F.d)] / r^3 - 3 r (r.d)(r.F) / r^5. */
/* Source j into lane k of the target's partial sums (core/base/lanes.h). */
static inline void grad_pair(const grad_ctx *g, const double *t, const double *e, size_t j, int k,
                             double *ax, double *ay, double *az)
{
    const double fx = g->fx[j], fy = g->fy[j], fz = g->fz[j];
    double rx = t[0] - g->sx[j], ry = t[1] - g->sy[j], rz = t[2] - g->sz[j];
    double r2 = rx * rx + ry * ry + rz * rz;
    double ri = skein_lanes_inv_r(r2);
    double r3 = ri * ri * ri, r5 = r3 * ri * ri;
    double rd = rx * e[0] + ry * e[1] + rz * e[2], rf = rx * fx + ry * fy + rz * fz;
    double fd = fx * e[0] + fy * e[1] + fz * e[2];
    double c3 = 3.0 * rd * rf * r5;
    ax[k] += (-rd * fx + e[0] * rf + rx * fd) * r3 - rx * c3;
    ay[k] += (-rd * fy + e[1] * rf + ry * fd) * r3 - ry * c3;
    az[k] += (-rd * fz + e[2] * rf + rz * fd) * r3 - rz * c3;
}

static void grad_range(void *vctx, size_t b, size_t e, int worker)
{
    const grad_ctx *g = (const grad_ctx *)vctx;
    size_t i, j;
    int k;
    (void)worker;
    for (i = b; i < e; i++) {
        const double t[3] = {g->tx[i], g->ty[i], g->tz[i]};
        const double d[3] = {g->dx[i], g->dy[i], g->dz[i]};
        double ax[SKEIN_LANES], ay[SKEIN_LANES], az[SKEIN_LANES];
        skein_lanes_zero(ax);
        skein_lanes_zero(ay);
        skein_lanes_zero(az);
        for (j = 0; j + SKEIN_LANES <= g->ns; j += SKEIN_LANES) {
#pragma omp simd
            for (k = 0; k < SKEIN_LANES; k++)
                grad_pair(g, t, d, j + (size_t)k, k, ax, ay, az);
        }
        for (k = 0; j + (size_t)k < g->ns; k++)
            grad_pair(g, t, d, j + (size_t)k, k, ax, ay, az);
        g->gx[i] += g->k8 * skein_lanes_total(ax);
        g->gy[i] += g->k8 * skein_lanes_total(ay);
        g->gz[i] += g->k8 * skein_lanes_total(az);
    }
}

static skein_status grad_sum(size_t nt, const double *tx, const double *ty, const double *tz, const double *dx,
                             const double *dy, const double *dz, size_t ns, const double *sx, const double *sy,
                             const double *sz, const double *fx, const double *fy, const double *fz, double mu,
                             double *gx, double *gy, double *gz)
{
    grad_ctx g;
    g.tx = tx;
    g.ty = ty;
    g.tz = tz;
    g.dx = dx;
    g.dy = dy;
    g.dz = dz;
    g.ns = ns;
    g.sx = sx;
    g.sy = sy;
    g.sz = sz;
    g.fx = fx;
    g.fy = fy;
    g.fz = fz;
    g.k8 = 1.0 / (8.0 * PI_ * mu);
    g.gx = gx;
    g.gy = gy;
    g.gz = gz;
    return skein_port_parallel_for(nt, grad_range, &g);
}

skein_status skein_carpet_wall_shear(const skein_carpet *c, size_t n, const double *x, const double *y,
                                     const double *z, const double *nx, const double *ny, const double *nz,
                                     double *gx, double *gy, double *gz)
{
    skein_status st;
    if (!c || (n > 0 && (!x || !y || !z || !nx || !ny || !nz || !gx || !gy || !gz)))
        return SKEIN_ERR_ARG;
    if (!c->ready || !c->solved)
        return SKEIN_ERR_STATE;
    if (c->par.solver == SKEIN_CARPET_SOLVER_BIE)
        return skein_carpet_bie_wall_shear(c, n, x, y, z, nx, ny, nz, gx, gy, gz);
    memset(gx, 0, n * sizeof *gx);
    memset(gy, 0, n * sizeof *gy);
    memset(gz, 0, n * sizeof *gz);
    st = grad_sum(n, x, y, z, nx, ny, nz, (size_t)c->nf, c->gx, c->gy, c->gz, c->gfx, c->gfy, c->gfz,
                  c->par.viscosity, gx, gy, gz);
    if (st == SKEIN_OK)
        st = grad_sum(n, x, y, z, nx, ny, nz, (size_t)c->nsrc, c->qx, c->qy, c->qz, c->fx, c->fy, c->fz,
                      c->par.viscosity, gx, gy, gz);
    return st;
}

skein_status skein_carpet_velocity(const skein_carpet *c, size_t n, const double *x, const double *y,
                                   const double *z, double *ux, double *uy, double *uz)
{
    skein_status st;
    if (!c || (n > 0 && (!x || !y || !z || !ux || !uy || !uz)))
        return SKEIN_ERR_ARG;
    if (!c->ready || !c->solved)
        return SKEIN_ERR_STATE;
    if (c->par.solver == SKEIN_CARPET_SOLVER_BIE)
        return skein_carpet_bie_velocity(c, n, x, y, z, ux, uy, uz);
    memset(ux, 0, n * sizeof *ux);
    memset(uy, 0, n * sizeof *uy);
    memset(uz, 0, n * sizeof *uz);
    st = sl_sum(n, x, y, z, (size_t)c->nf, c->gx, c->gy, c->gz, c->gfx, c->gfy, c->gfz, c->par.viscosity, ux, uy,
                uz);
    if (st == SKEIN_OK)
        st = sl_sum(n, x, y, z, (size_t)c->nsrc, c->qx, c->qy, c->qz, c->fx, c->fy, c->fz, c->par.viscosity, ux,
                    uy, uz);
    return st;
}

static skein_status wall_shear_finish(skein_carpet *c, skein_carpet_work *ws);

skein_status skein_carpet_solve_forcing(skein_carpet *c, skein_carpet_work *ws, const double *fbx,
                                        const double *fby, const double *fbz, const double motion[6])
{
    const double mu = c ? c->par.viscosity : 1.0;
    skein_status st;
    int i;
    if (!c || !ws || !fbx || !fby || !fbz)
        return SKEIN_ERR_ARG;
    if (!c->ready)
        return SKEIN_ERR_STATE;
    c->solved = 0;
    if (fbx != c->fbx) {
        memcpy(c->fbx, fbx, sizeof(double) * c->nw);
        memcpy(c->fby, fby, sizeof(double) * c->nw);
        memcpy(c->fbz, fbz, sizeof(double) * c->nw);
    }
    {
        /* A uniform normal stress jump c n on a closed surface moves no fluid (only the
         * pressure jumps): removing the mean normal part is exact and keeps the base state
         * P = n of the carpet free of discretisation-driven flow. */
        double cn = 0.0;
        for (i = 0; i < c->nw; i++)
            cn += c->sw[i] * (c->fbx[i] * c->wnx[i] + c->fby[i] * c->wny[i] + c->fbz[i] * c->wnz[i]);
        cn /= c->s_area;
        for (i = 0; i < c->nw; i++) {
            ws->fsub[0][i] = c->fbx[i] - cn * c->wnx[i];
            ws->fsub[1][i] = c->fby[i] - cn * c->wny[i];
            ws->fsub[2][i] = c->fbz[i] - cn * c->wnz[i];
        }
        if (c->par.defect_quadrature) {
            st = skein_carpet_defect_filter(c, ws, filter_degree(c));
            if (st != SKEIN_OK)
                return st;
        } else
            for (i = 0; i < 3; i++) {
                st = skein_quad_ring_filter(c->nt, c->np, filter_degree(c), ws->fsub[i], ws->fscr);
                if (st != SKEIN_OK)
                    return st;
            }
    }
    if (c->par.solver == SKEIN_CARPET_SOLVER_BIE) {
        skein_port_trace("carpet_bie_solve", 1);
        st = skein_carpet_bie_solve(c, ws, ws->fsub[0], ws->fsub[1], ws->fsub[2], motion);
        skein_port_trace("carpet_bie_solve", 0);
        if (st != SKEIN_OK)
            return st;
        return wall_shear_finish(c, ws);
    }
    skein_port_trace("carpet_upsample", 1);
    upsample(c, ws, ws->fsub[0], ws->fsub[1], ws->fsub[2], c->gfx, c->gfy, c->gfz);
    skein_port_trace("carpet_upsample", 0);
    /* right-hand side: prescribed velocity minus the flow of S at every collocation point */
    memset(ws->ux, 0, sizeof(double) * c->nsrc);
    memset(ws->uy, 0, sizeof(double) * c->nsrc);
    memset(ws->uz, 0, sizeof(double) * c->nsrc);
    st = sl_sum((size_t)c->nw, c->wx, c->wy, c->wz, (size_t)c->nf, c->gx, c->gy, c->gz, c->gfx, c->gfy, c->gfz,
                mu, ws->ux, ws->uy, ws->uz);
    if (st == SKEIN_OK && c->nn > 0)
        st = sl_sum((size_t)c->nn, c->nx, c->ny, c->nz, (size_t)c->nf, c->gx, c->gy, c->gz, c->gfx, c->gfy,
                    c->gfz, mu, ws->ux + c->nw, ws->uy + c->nw, ws->uz + c->nw);
    if (st != SKEIN_OK)
        return st;
    for (i = 0; i < c->nsrc; i++) {
        double bx = 0.0, by = 0.0, bz = 0.0;
        if (i >= c->nw && motion) {
            const int k = i - c->nw;
            const double rx = c->nx[k] - c->par.nucleus_center[0], ry = c->ny[k] - c->par.nucleus_center[1],
                         rz = c->nz[k] - c->par.nucleus_center[2];
            bx = motion[0] + motion[4] * rz - motion[5] * ry;
            by = motion[1] + motion[5] * rx - motion[3] * rz;
            bz = motion[2] + motion[3] * ry - motion[4] * rx;
        }
        ws->rhs[3 * i + 0] = bx - ws->ux[i];
        ws->rhs[3 * i + 1] = by - ws->uy[i];
        ws->rhs[3 * i + 2] = bz - ws->uz[i];
    }
    skein_port_trace("carpet_lu_solve", 1);
    st = skein_la_dgetrs(c->nsys, 1, c->lu, c->nsys, c->ipiv, ws->rhs, c->nsys);
    skein_port_trace("carpet_lu_solve", 0);
    if (st != SKEIN_OK)
        return st;
    for (i = 0; i < c->nsrc; i++) {
        c->fx[i] = ws->rhs[3 * i + 0];
        c->fy[i] = ws->rhs[3 * i + 1];
        c->fz[i] = ws->rhs[3 * i + 2];
        if (!isfinite(c->fx[i]) || !isfinite(c->fy[i]) || !isfinite(c->fz[i]))
            return SKEIN_ERR_NAN;
    }
    c->solved = 1;
    st = skein_carpet_wall_shear(c, (size_t)c->nw, c->wx, c->wy, c->wz, c->wnx, c->wny, c->wnz, c->dux, c->duy,
                                 c->duz);
    if (st != SKEIN_OK) {
        c->solved = 0;
        return st;
    }
    return wall_shear_finish(c, ws);
}

/* The wall shear at the nodes (in c->dux..) band-limited like fbar and made tangential. */
static skein_status wall_shear_finish(skein_carpet *c, skein_carpet_work *ws)
{
    skein_status st;
    int i;
    c->solved = 1;
    st = skein_quad_ring_filter(c->nt, c->np, filter_degree(c), c->dux, ws->fscr);
    if (st == SKEIN_OK)
        st = skein_quad_ring_filter(c->nt, c->np, filter_degree(c), c->duy, ws->fscr);
    if (st == SKEIN_OK)
        st = skein_quad_ring_filter(c->nt, c->np, filter_degree(c), c->duz, ws->fscr);
    if (st != SKEIN_OK) {
        c->solved = 0;
        return st;
    }
    for (i = 0; i < c->nw; i++) {
        /* On a no-slip wall n.d_n u = -div_s u_t = 0 exactly; the discrete normal part is pure
         * error, largest for node-scale patterns, and fed back through the chi term it makes
         * the fixed point diverge. Keep the tangential part only. */
        const double d = c->dux[i] * c->wnx[i] + c->duy[i] * c->wny[i] + c->duz[i] * c->wnz[i];
        c->dux[i] -= d * c->wnx[i];
        c->duy[i] -= d * c->wny[i];
        c->duz[i] -= d * c->wnz[i];
        if (!isfinite(c->dux[i]) || !isfinite(c->duy[i]) || !isfinite(c->duz[i])) {
            c->solved = 0;
            return SKEIN_ERR_NAN;
        }
    }
    return SKEIN_OK;
}
