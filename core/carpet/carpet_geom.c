/* Active carpet: parameters, geometry (wall, tips on S, upsampled S, nucleus, displaced
 * sources, interior point set), the dense collocation system and the initial polarity. */
#include <math.h>
#include <string.h>
#include "skein_carpet.h"
#include "skein_la.h"
#include "skein_port.h"
#include "../base/elem.h"
#include "carpet_bie.h"

#define PI_ 3.14159265358979323846

void skein_carpet_params_default(skein_carpet_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->shape = SKEIN_CARPET_SPHERE;
    p->axes[0] = p->axes[1] = p->axes[2] = 1.0;
    p->wall_rings = 24;
    p->viscosity = 1.0;
    p->density = 1.0;
    p->activity = 1.0;
    p->restoring = 1.0;
    p->chi = 0.0;
    p->offset = 0.1;
    p->has_nucleus = 0;
    p->nucleus_radius = 0.3;
    p->nucleus_rings = 8;
    p->upsample = 3;
    p->source_distance = 4.0;
    p->interior_shells = 8;
    p->interior_rings = 10;
    p->interior_extent = 0.0;
    p->filter = 2.0 / 3.0;
    p->fixed_point_tol = 1e-10;
    p->fixed_point_max = 50;
    p->fixed_point_floor = 1e-7;
    p->defect_quadrature = 0;
    p->dt = 0.01;
    p->initial = SKEIN_CARPET_INIT_NORMAL;
    p->perturbation = 0.01;
    p->seed = 1;
}

double skein_carpet_max_dt(const skein_carpet_params *p)
{
    if (!p || !(p->restoring > 0))
        return HUGE_VAL;
    return 2.0 / p->restoring;
}

int skein_carpet_rings_for_nodes(long nodes)
{
    double r = floor(sqrt((double)(nodes > 0 ? nodes : 0) / 2.0) + 0.5);
    if (r > SKEIN_CARPET_RINGS_CAP + 1)
        r = SKEIN_CARPET_RINGS_CAP + 1; /* above every maximum: init says SKEIN_ERR_LIMIT */
    return r < 4 ? 4 : (int)r;
}

size_t skein_carpet_system_doubles(const skein_carpet_params *p)
{
    size_t nw, nn;
    if (!p || p->wall_rings < 0 || p->nucleus_rings < 0)
        return 0;
    nw = 2 * (size_t)p->wall_rings * (size_t)p->wall_rings;
    nn = p->has_nucleus ? 2 * (size_t)p->nucleus_rings * (size_t)p->nucleus_rings : 0;
    if (p->solver == SKEIN_CARPET_SOLVER_BIE)
        return p->wall_rings < 2 ? 0 : skein_carpet_bie_doubles(p);
    return SKEIN_CARPET_SYSTEM_DOUBLES(nw, nn);
}

size_t skein_carpet_bytes(void) { return sizeof(skein_carpet); }
size_t skein_carpet_work_bytes(void) { return sizeof(skein_carpet_work); }

static double min3(double a, double b, double c)
{
    double m = a < b ? a : b;
    return m < c ? m : c;
}
static double max3(double a, double b, double c)
{
    double m = a > b ? a : b;
    return m > c ? m : c;
}

/* Column j of the collocation matrix: the velocity at every collocation point (wall nodes,
 * then nucleus nodes) of a unit force along each axis at source j. Columns are the
 * parallel outputs, so the matrix does not depend on the thread count. */
typedef struct assemble_ctx {
    skein_carpet *c;
} assemble_ctx;

static void colloc_point(const skein_carpet *c, int i, double *x, double *y, double *z)
{
    if (i < c->nw) {
        *x = c->wx[i];
        *y = c->wy[i];
        *z = c->wz[i];
    } else {
        *x = c->nx[i - c->nw];
        *y = c->ny[i - c->nw];
        *z = c->nz[i - c->nw];
    }
}

static void assemble_range(void *vctx, size_t b, size_t e, int worker)
{
    assemble_ctx *ctx = (assemble_ctx *)vctx;
    skein_carpet *c = ctx->c;
    const size_t n = (size_t)c->nsys;
    const double k8 = 1.0 / (8.0 * PI_ * c->par.viscosity);
    size_t j;
    int i;
    (void)worker;
    for (j = b; j < e; j++) {
        double *c0 = c->lu + (3 * j + 0) * n, *c1 = c->lu + (3 * j + 1) * n, *c2 = c->lu + (3 * j + 2) * n;
        for (i = 0; i < c->nsrc; i++) {
            double x, y, z, dx, dy, dz, r2, ri, r3;
            colloc_point(c, i, &x, &y, &z);
            dx = x - c->qx[j];
            dy = y - c->qy[j];
            dz = z - c->qz[j];
            r2 = dx * dx + dy * dy + dz * dz;
            ri = 1.0 / sqrt(r2);
            r3 = ri * ri * ri;
            c0[3 * i + 0] = k8 * (ri + dx * dx * r3);
            c0[3 * i + 1] = k8 * (dy * dx * r3);
            c0[3 * i + 2] = k8 * (dz * dx * r3);
            c1[3 * i + 0] = k8 * (dx * dy * r3);
            c1[3 * i + 1] = k8 * (ri + dy * dy * r3);
            c1[3 * i + 2] = k8 * (dz * dy * r3);
            c2[3 * i + 0] = k8 * (dx * dz * r3);
            c2[3 * i + 1] = k8 * (dy * dz * r3);
            c2[3 * i + 2] = k8 * (ri + dz * dz * r3);
        }
    }
}

static int invert3(const double a[9], double inv[9])
{
    double d = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
               a[2] * (a[3] * a[7] - a[4] * a[6]);
    if (!(fabs(d) > 0))
        return -1;
    inv[0] = (a[4] * a[8] - a[5] * a[7]) / d;
    inv[1] = (a[2] * a[7] - a[1] * a[8]) / d;
    inv[2] = (a[1] * a[5] - a[2] * a[4]) / d;
    inv[3] = (a[5] * a[6] - a[3] * a[8]) / d;
    inv[4] = (a[0] * a[8] - a[2] * a[6]) / d;
    inv[5] = (a[2] * a[3] - a[0] * a[5]) / d;
    inv[6] = (a[3] * a[7] - a[4] * a[6]) / d;
    inv[7] = (a[1] * a[6] - a[0] * a[7]) / d;
    inv[8] = (a[0] * a[4] - a[1] * a[3]) / d;
    return 0;
}

static skein_status build_interior(skein_carpet *c)
{
    const skein_carpet_params *p = &c->par;
    double xs[64], ws[64], ct[SKEIN_CARPET_RINGS_CAP], wt[SKEIN_CARPET_RINGS_CAP];
    double a = p->axes[0], b = p->axes[1], cc = p->axes[2];
    double rmax = p->interior_extent;
    int ns = p->interior_shells, nr = p->interior_rings, np = 2 * nr, is, i, j, k;
    skein_status st;
    if (ns < 1 || ns > 64 || nr < 2 || nr > SKEIN_CARPET_RINGS_CAP)
        return SKEIN_ERR_ARG;
    if ((long)ns * nr * np > SKEIN_CARPET_MAX_INTERIOR)
        return SKEIN_ERR_LIMIT;
    if (!(rmax > 0))
        rmax = 1.0 - 1.5 * p->offset / min3(a, b, cc);
    if (rmax < 0.2)
        rmax = 0.2;
    if (rmax > 1.0)
        return SKEIN_ERR_ARG;
    st = skein_quad_gauss_legendre(ns, xs, ws);
    if (st == SKEIN_OK)
        st = skein_quad_gauss_legendre(nr, ct, wt);
    if (st != SKEIN_OK)
        return st;
    k = 0;
    memset(c->inertia, 0, sizeof c->inertia);
    for (is = 0; is < ns; is++) {
        double r = 0.5 * rmax * (xs[is] + 1.0), wr = 0.5 * rmax * ws[is] * r * r * a * b * cc;
        for (i = 0; i < nr; i++) {
            double cs = ct[i], sn = sqrt(1.0 - cs * cs);
            for (j = 0; j < np; j++) {
                double ph = 2.0 * PI_ * j / np;
                double x = r * a * cs, y = r * b * sn * skein_cos(ph), z = r * cc * sn * skein_sin(ph);
                double w = wr * wt[i] * 2.0 * PI_ / np;
                if (p->has_nucleus) {
                    double dx = x - p->nucleus_center[0], dy = y - p->nucleus_center[1],
                           dz = z - p->nucleus_center[2];
                    if (dx * dx + dy * dy + dz * dz <= p->nucleus_radius * p->nucleus_radius)
                        continue; /* solid: no fluid there */
                }
                c->ix[k] = x;
                c->iy[k] = y;
                c->iz[k] = z;
                c->iw[k] = w;
                c->inertia[0] += w * (y * y + z * z);
                c->inertia[4] += w * (x * x + z * z);
                c->inertia[8] += w * (x * x + y * y);
                c->inertia[1] -= w * x * y;
                c->inertia[2] -= w * x * z;
                c->inertia[5] -= w * y * z;
                k++;
            }
        }
    }
    c->inertia[3] = c->inertia[1];
    c->inertia[6] = c->inertia[2];
    c->inertia[7] = c->inertia[5];
    c->ni = k;
    if (k == 0 || invert3(c->inertia, c->inertia_inv) != 0)
        return SKEIN_ERR_GEOMETRY;
    return SKEIN_OK;
}

/* Fine grid of S and the interpolation tables (Lagrange in cos t by parity of the
 * azimuthal mode, trigonometric in p) from the wall grid to it. */
static skein_status build_fine(skein_carpet *c)
{
    static const double zero3[3] = {0, 0, 0};
    double ct[SKEIN_CARPET_RINGS_CAP], wt[SKEIN_CARPET_RINGS_CAP];
    double cf[4 * SKEIN_CARPET_RINGS_CAP], wf[4 * SKEIN_CARPET_RINGS_CAP];
    const double l = c->par.offset;
    int U = c->par.upsample, i, k;
    skein_status st;
    c->nft = U * c->nt;
    c->nfp = U * c->np;
    c->nf = c->nft * c->nfp;
    if (c->nf > SKEIN_CARPET_FINE_MAX || c->nfp > SKEIN_CARPET_TRIG_MAX)
        return SKEIN_ERR_LIMIT;
    if (U == 1) {
        memcpy(c->gx, c->sx, sizeof(double) * c->nw);
        memcpy(c->gy, c->sy, sizeof(double) * c->nw);
        memcpy(c->gz, c->sz, sizeof(double) * c->nw);
        memcpy(c->gw, c->sw, sizeof(double) * c->nw);
        return SKEIN_OK;
    }
    {
        /* positions and S weights of the fine grid: wall nodes moved along the inward normal,
         * area element scaled by the parallel-surface factor 1 - 2 H l + K l^2. */
        double *nxs = c->gfx, *nys = c->gfy, *nzs = c->gfz; /* scratch until the first solve */
        double H, K;
        st = skein_quad_ring_ellipsoid(c->par.axes, zero3, c->nft, c->nfp, -1.0, c->gx, c->gy, c->gz,
                                       nxs, nys, nzs, c->gw, NULL, NULL);
        if (st != SKEIN_OK)
            return st;
        for (k = 0; k < c->nf; k++) {
            double X = c->gx[k], Y = c->gy[k], Z = c->gz[k];
            double a = c->par.axes[0], b = c->par.axes[1], cc = c->par.axes[2];
            double h = sqrt(X * X / (a * a * a * a) + Y * Y / (b * b * b * b) + Z * Z / (cc * cc * cc * cc));
            double abc2 = a * a * b * b * cc * cc;
            K = 1.0 / (abc2 * h * h * h * h);
            H = (a * a + b * b + cc * cc - X * X - Y * Y - Z * Z) / (2.0 * abc2 * h * h * h);
            c->gx[k] = X + l * nxs[k];
            c->gy[k] = Y + l * nys[k];
            c->gz[k] = Z + l * nzs[k];
            c->gw[k] *= 1.0 - 2.0 * H * l + K * l * l;
        }
    }
    st = skein_quad_gauss_legendre(c->nt, ct, wt);
    if (st == SKEIN_OK)
        st = skein_quad_gauss_legendre(c->nft, cf, wf);
    if (st == SKEIN_OK)
        st = skein_quad_lagrange_matrix(c->nt, ct, c->nft, cf, c->lag_even);
    if (st != SKEIN_OK)
        return st;
    for (i = 0; i < c->nft; i++) {
        double sf = sqrt(1.0 - cf[i] * cf[i]);
        int j;
        for (j = 0; j < c->nt; j++)
            c->lag_odd[(size_t)i * c->nt + j] = c->lag_even[(size_t)i * c->nt + j] * sf / sqrt(1.0 - ct[j] * ct[j]);
    }
    for (k = 0; k < c->nfp; k++) {
        c->ctab[k] = skein_cos(2.0 * PI_ * k / c->nfp);
        c->stab[k] = skein_sin(2.0 * PI_ * k / c->nfp);
    }
    return SKEIN_OK;
}

skein_status skein_carpet_init(skein_carpet *c, const skein_carpet_params *p, double *system, size_t system_len,
                               skein_carpet_work *ws)
{
    static const double zero3[3] = {0, 0, 0};
    double H[SKEIN_MAX_CARPET_NODES], K[SKEIN_MAX_CARPET_NODES];
    double amin, amax, h, delta;
    assemble_ctx actx;
    skein_status st;
    int i, nt, ntn;
    if (!c || !p || !ws || !system)
        return SKEIN_ERR_ARG;
    c->ready = 0;
    if (!(p->dt > 0) || !(p->dt < skein_carpet_max_dt(p)) || !(p->perturbation >= 0) ||
        p->initial < SKEIN_CARPET_INIT_NORMAL || p->initial > SKEIN_CARPET_INIT_SWIRL_Z)
        return SKEIN_ERR_ARG;
    if (!(p->viscosity > 0) || !(p->offset > 0) || !(p->density >= 0) || !(p->restoring >= 0) ||
        !(p->axes[0] > 0 && p->axes[1] > 0 && p->axes[2] > 0) || p->wall_rings < 4 ||
        p->upsample < 1 || p->upsample > SKEIN_CARPET_MAX_UPSAMPLE || !(p->source_distance > 0) ||
        !isfinite(p->activity) || !isfinite(p->chi) || !(p->filter > 0 && p->filter <= 1) || !(p->fixed_point_tol > 0) || p->fixed_point_max < 1 || !(p->fixed_point_floor >= 0) || (p->defect_quadrature != 0 && p->defect_quadrature != 1) ||
        /* the coupled-bodies keys, whichever solver (so a bad value never passes silently) */
        (p->bie_coupled != 0 && p->bie_coupled != 1) || !(p->bie_near >= 0) ||
        !(p->bie_inner >= 0 && p->bie_inner < 1) ||
        p->shape < SKEIN_CARPET_SPHERE || p->shape > SKEIN_CARPET_ELLIPSOID ||
        p->solver < SKEIN_CARPET_SOLVER_MFS || p->solver > SKEIN_CARPET_SOLVER_BIE)
        return SKEIN_ERR_ARG;
    if (p->has_nucleus && (!(p->nucleus_radius > 0) || p->nucleus_rings < 4))
        return SKEIN_ERR_ARG;
    nt = p->wall_rings;
    ntn = p->has_nucleus ? p->nucleus_rings : 0;
    if (nt > SKEIN_CARPET_RINGS_CAP || ntn > SKEIN_CARPET_RINGS_CAP || 2L * nt * nt > SKEIN_MAX_CARPET_NODES ||
        2L * ntn * ntn > SKEIN_MAX_NUCLEUS_NODES)
        return SKEIN_ERR_LIMIT;
    if (system_len < skein_carpet_system_doubles(p))
        return SKEIN_ERR_ARG;
    c->par = *p;
    c->lu = system;
    c->bpair = c->bwarm = 0;
    c->brtol = 0.0;
    c->nnt = c->nnp = c->nn = 0;
    c->solved = c->fp_iters = 0;
    c->fp_change = 0.0;
    c->t = 0.0;
    c->steps = 0;
    if (p->shape == SKEIN_CARPET_SPHERE)
        c->par.axes[1] = c->par.axes[2] = c->par.axes[0];
    else if (p->shape == SKEIN_CARPET_SPHEROID)
        c->par.axes[2] = c->par.axes[1];
    amin = min3(c->par.axes[0], c->par.axes[1], c->par.axes[2]);
    amax = max3(c->par.axes[0], c->par.axes[1], c->par.axes[2]);
    /* S must stay a smooth parallel surface: l well below the smallest radius of curvature. */
    if (!(p->offset < 0.5 * amin * amin / amax))
        return SKEIN_ERR_GEOMETRY;

    c->nt = nt;
    c->np = 2 * nt;
    c->nw = c->nt * c->np;
    st = skein_quad_ring_ellipsoid(c->par.axes, zero3, c->nt, c->np, -1.0, c->wx, c->wy, c->wz, c->wnx, c->wny,
                                   c->wnz, c->ww, H, K);
    if (st != SKEIN_OK)
        return st;
    c->wall_area = c->s_area = 0.0;
    for (i = 0; i < c->nw; i++) {
        double l = p->offset;
        c->sx[i] = c->wx[i] + l * c->wnx[i];
        c->sy[i] = c->wy[i] + l * c->wny[i];
        c->sz[i] = c->wz[i] + l * c->wnz[i];
        c->sw[i] = c->ww[i] * (1.0 - 2.0 * H[i] * l + K[i] * l * l);
        c->wall_area += c->ww[i];
        c->s_area += c->sw[i];
    }
    c->h_wall = sqrt(c->wall_area / c->nw);
    st = build_fine(c);
    if (st != SKEIN_OK)
        return st;

    /* displaced sources of the wall: outward, out of the fluid */
    delta = p->source_distance * c->h_wall;
    for (i = 0; i < c->nw; i++) {
        c->qx[i] = c->wx[i] - delta * c->wnx[i];
        c->qy[i] = c->wy[i] - delta * c->wny[i];
        c->qz[i] = c->wz[i] - delta * c->wnz[i];
    }
    c->nsrc = c->nw;
    if (p->has_nucleus) {
        double ax[3];
        double rn = p->nucleus_radius;
        ax[0] = ax[1] = ax[2] = rn;
        c->nnt = ntn;
        c->nnp = 2 * ntn;
        c->nn = c->nnt * c->nnp;
        st = skein_quad_ring_ellipsoid(ax, p->nucleus_center, c->nnt, c->nnp, 1.0, c->nx, c->ny, c->nz, c->nnx,
                                       c->nny, c->nnz, c->nw_, NULL, NULL);
        if (st != SKEIN_OK)
            return st;
        /* the nucleus must sit inside S with a gap of half an offset */
        for (i = 0; i < c->nn; i++) {
            double ex = c->nx[i] / (c->par.axes[0] - 1.5 * p->offset);
            double ey = c->ny[i] / (c->par.axes[1] - 1.5 * p->offset);
            double ez = c->nz[i] / (c->par.axes[2] - 1.5 * p->offset);
            if (!(ex * ex + ey * ey + ez * ez < 1.0))
                return SKEIN_ERR_GEOMETRY;
        }
        h = sqrt(4.0 * PI_ * rn * rn / c->nn);
        delta = p->source_distance * h;
        if (delta > 0.5 * rn)
            delta = 0.5 * rn;
        for (i = 0; i < c->nn; i++) {
            c->qx[c->nw + i] = c->nx[i] - delta * c->nnx[i];
            c->qy[c->nw + i] = c->ny[i] - delta * c->nny[i];
            c->qz[c->nw + i] = c->nz[i] - delta * c->nnz[i];
        }
        c->nsrc += c->nn;
    }
    st = build_interior(c);
    if (st != SKEIN_OK)
        return st;

    if (p->solver == SKEIN_CARPET_SOLVER_BIE) {
        st = skein_carpet_bie_init(c);
        if (st != SKEIN_OK)
            return st;
        c->ready = 1;
        return skein_carpet_set_polarity(c, p->initial, p->perturbation, p->seed);
    }
    c->nsys = 3 * c->nsrc;
    actx.c = c;
    skein_port_trace("carpet_assemble", 1);
    st = skein_port_parallel_for((size_t)c->nsrc, assemble_range, &actx);
    skein_port_trace("carpet_assemble", 0);
    if (st != SKEIN_OK)
        return st;
    skein_port_trace("carpet_lu", 1);
    st = skein_la_dgetrf(c->nsys, c->lu, c->nsys, c->ipiv);
    skein_port_trace("carpet_lu", 0);
    if (st != SKEIN_OK)
        return st;
    c->ready = 1;
    return skein_carpet_set_polarity(c, p->initial, p->perturbation, p->seed);
}

void skein_carpet_deinit(skein_carpet *c)
{
    if (c) {
        c->ready = 0;
        c->lu = NULL;
    }
}

static double lcg01(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

static void tangent_unit(double nx, double ny, double nz, double *vx, double *vy, double *vz, int *ok)
{
    double d = *vx * nx + *vy * ny + *vz * nz, m;
    *vx -= d * nx;
    *vy -= d * ny;
    *vz -= d * nz;
    m = sqrt(*vx * *vx + *vy * *vy + *vz * *vz);
    *ok = m > 1e-8;
    if (*ok) {
        *vx /= m;
        *vy /= m;
        *vz /= m;
    }
}

skein_status skein_carpet_set_polarity(skein_carpet *c, int kind, double perturbation, unsigned long seed)
{
    unsigned long long s = 0x9E3779B97F4A7C15ULL ^ (unsigned long long)seed;
    double ax[3];
    int i;
    if (!c || !(perturbation >= 0) || kind < SKEIN_CARPET_INIT_NORMAL || kind > SKEIN_CARPET_INIT_SWIRL_Z)
        return SKEIN_ERR_ARG;
    if (!c->ready)
        return SKEIN_ERR_STATE;
    {
        /* random axis of the smooth part of the 'normal' perturbation */
        double u = 2.0 * lcg01(&s) - 1.0, ph = 2.0 * PI_ * lcg01(&s), r = sqrt(1.0 - u * u);
        ax[0] = r * skein_cos(ph);
        ax[1] = r * skein_sin(ph);
        ax[2] = u;
    }
    for (i = 0; i < c->nw; i++) {
        double nx = c->wnx[i], ny = c->wny[i], nz = c->wnz[i], vx, vy, vz, m;
        int ok;
        if (kind == SKEIN_CARPET_INIT_NORMAL) {
            /* smooth swirl about a random axis (seeds the l = 1 twister mode) plus node noise */
            double rx = c->wx[i] / c->par.axes[0], ry = c->wy[i] / c->par.axes[1], rz = c->wz[i] / c->par.axes[2];
            double tx = ax[1] * rz - ax[2] * ry, ty = ax[2] * rx - ax[0] * rz, tz = ax[0] * ry - ax[1] * rx;
            tx += 0.5 * (2.0 * lcg01(&s) - 1.0);
            ty += 0.5 * (2.0 * lcg01(&s) - 1.0);
            tz += 0.5 * (2.0 * lcg01(&s) - 1.0);
            {
                double d = tx * nx + ty * ny + tz * nz;
                tx -= d * nx;
                ty -= d * ny;
                tz -= d * nz;
            }
            vx = nx + perturbation * tx;
            vy = ny + perturbation * ty;
            vz = nz + perturbation * tz;
        } else if (kind == SKEIN_CARPET_INIT_RANDOM) {
            double u = 2.0 * lcg01(&s) - 1.0, ph = 2.0 * PI_ * lcg01(&s), r = sqrt(1.0 - u * u);
            vx = r * skein_cos(ph);
            vy = r * skein_sin(ph);
            vz = u;
            if (vx * nx + vy * ny + vz * nz < 0) {
                vx = -vx;
                vy = -vy;
                vz = -vz;
            }
        } else {
            int k = kind - SKEIN_CARPET_INIT_SWIRL_X;
            double e[3] = {0, 0, 0};
            e[k] = 1.0;
            vx = e[1] * c->wz[i] - e[2] * c->wy[i];
            vy = e[2] * c->wx[i] - e[0] * c->wz[i];
            vz = e[0] * c->wy[i] - e[1] * c->wx[i];
            tangent_unit(nx, ny, nz, &vx, &vy, &vz, &ok);
            if (!ok) {
                vx = nx;
                vy = ny;
                vz = nz;
            }
        }
        m = sqrt(vx * vx + vy * vy + vz * vz);
        c->px[i] = vx / m;
        c->py[i] = vy / m;
        c->pz[i] = vz / m;
        c->epp[i] = c->epp_in[i] = 0.0;
    }
    c->t = 0.0;
    c->steps = 0;
    c->solved = 0;
    return SKEIN_OK;
}

double skein_carpet_toroidal_rate(const skein_carpet_params *p, int l)
{
    double R, s;
    if (!p || p->shape != SKEIN_CARPET_SPHERE || l < 1 || !(p->viscosity > 0))
        return NAN;
    R = p->axes[0];
    s = R - p->offset;
    return p->density * (p->activity - p->chi * p->restoring) * skein_pow(s / R, l + 2) / p->viscosity - p->restoring;
}

double skein_carpet_threshold_activity(const skein_carpet_params *p)
{
    double R, s;
    if (!p || p->shape != SKEIN_CARPET_SPHERE || !(p->density > 0) || !(p->viscosity > 0))
        return NAN;
    R = p->axes[0];
    s = R - p->offset;
    return p->restoring * (p->viscosity * skein_pow(R / s, 3) / p->density + p->chi);
}
