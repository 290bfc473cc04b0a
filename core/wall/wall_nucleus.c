/* The no-slip nucleus of the fiber model and its coupled solve with the wall
 * (include/skein_nucleus.h has the method). */
#include <math.h>
#include <string.h>
#include "skein_nucleus.h"
#include "skein_carpet.h"
#include "skein_port.h"
#include "skein_quad.h"
#include "../base/elem.h"

#define PI 3.14159265358979323846

skein_status skein_nucleus_setup(skein_nucleus *nuc, const double c[3], double a, long nodes)
{
    double t[SKEIN_MAX_NUCLEUS_NODES], wt[SKEIN_MAX_NUCLEUS_NODES];
    int nr, naz, i, m, k;
    skein_status st;
    if (!nuc || !c || !(a > 0) || !isfinite(a))
        return SKEIN_ERR_ARG;
    for (k = 0; k < 3; k++)
        if (!isfinite(c[k]))
            return SKEIN_ERR_ARG;
    nr = skein_carpet_rings_for_nodes(nodes);
    naz = 2 * nr;
    if ((long)nr * naz > SKEIN_MAX_NUCLEUS_NODES)
        return SKEIN_ERR_LIMIT;
    if ((st = skein_quad_gauss_legendre(nr, t, wt)) != SKEIN_OK)
        return st;
    memset(nuc, 0, sizeof *nuc);
    for (k = 0; k < 3; k++)
        nuc->center[k] = c[k];
    nuc->radius = a;
    nuc->n_rings = nr;
    nuc->n_az = naz;
    nuc->n = (size_t)nr * (size_t)naz;
    nuc->gmres_tol = SKEIN_NUCLEUS_GMRES_TOL;
    nuc->gmres_max_iter = SKEIN_NUCLEUS_GMRES_MAX_ITER;
    for (i = 0; i < nr; i++) {
        double s = sqrt(1.0 - t[i] * t[i]);
        for (m = 0; m < naz; m++) {
            size_t j = (size_t)i * (size_t)naz + (size_t)m;
            double ph = 2.0 * PI * (double)m / (double)naz;
            double n3[3];
            n3[0] = t[i];
            n3[1] = s * skein_cos(ph);
            n3[2] = s * skein_sin(ph);
            nuc->x[j] = c[0] + a * n3[0];
            nuc->y[j] = c[1] + a * n3[1];
            nuc->z[j] = c[2] + a * n3[2];
            nuc->w[j] = wt[i] * (2.0 * PI / (double)naz) * a * a;
            nuc->nwx[j] = nuc->w[j] * n3[0];
            nuc->nwy[j] = nuc->w[j] * n3[1];
            nuc->nwz[j] = nuc->w[j] * n3[2];
        }
    }
    nuc->spacing = sqrt(4.0 * PI * a * a / (double)nuc->n);
    return SKEIN_OK;
}

double skein_nucleus_gap(const skein_nucleus *nuc, const double p[3])
{
    double dx = p[0] - nuc->center[0], dy = p[1] - nuc->center[1], dz = p[2] - nuc->center[2];
    return sqrt(dx * dx + dy * dy + dz * dz) - nuc->radius;
}

/* m = (1/a) sum w q, l = (1/a) sum w (y - c) x q: serial, in node order */
static void moments(const skein_nucleus *nuc, const double *q, double m[3], double l[3])
{
    size_t n = nuc->n, j;
    int k;
    for (k = 0; k < 3; k++)
        m[k] = l[k] = 0.0;
    for (j = 0; j < n; j++) {
        double qx = q[j], qy = q[n + j], qz = q[2 * n + j], w = nuc->w[j];
        double rx = nuc->x[j] - nuc->center[0], ry = nuc->y[j] - nuc->center[1];
        double rz = nuc->z[j] - nuc->center[2];
        m[0] += w * qx;
        m[1] += w * qy;
        m[2] += w * qz;
        l[0] += w * (ry * qz - rz * qy);
        l[1] += w * (rz * qx - rx * qz);
        l[2] += w * (rx * qy - ry * qx);
    }
    for (k = 0; k < 3; k++) {
        m[k] /= nuc->radius;
        l[k] /= nuc->radius;
    }
}

typedef struct field_ctx {
    const skein_nucleus *nuc;
    const double *q;
    double m[3], l[3];
    const double *tx, *ty, *tz;
    double *ux, *uy, *uz;
} field_ctx;

/* Each target: nearest node k (first of equals), then the double layer of q - q_k over every
 * node in index order (the coincident node skipped), plus the Stokeslet and rotlet at c. */
static void field_range(void *cv, size_t b, size_t e, int worker)
{
    const field_ctx *f = cv;
    const skein_nucleus *nuc = f->nuc;
    const double *q = f->q;
    size_t n = nuc->n, i, j, k;
    const double c3 = 3.0 / (4.0 * PI), c8 = 1.0 / (8.0 * PI);
    (void)worker;
    for (i = b; i < e; i++) {
        double px = f->tx[i], py = f->ty[i], pz = f->tz[i], best = INFINITY;
        double sx = 0, sy = 0, sz = 0, ckx, cky, ckz, rx, ry, rz, r2, r, g;
        k = 0;
        for (j = 0; j < n; j++) {
            double dx = px - nuc->x[j], dy = py - nuc->y[j], dz = pz - nuc->z[j];
            double d2 = dx * dx + dy * dy + dz * dz;
            if (d2 < best) {
                best = d2;
                k = j;
            }
        }
        ckx = q[k];
        cky = q[n + k];
        ckz = q[2 * n + k];
        for (j = 0; j < n; j++) {
            double dx = px - nuc->x[j], dy = py - nuc->y[j], dz = pz - nuc->z[j];
            double d2 = dx * dx + dy * dy + dz * dz, rq, rn, s;
            if (d2 == 0.0)
                continue;
            rq = dx * (q[j] - ckx) + dy * (q[n + j] - cky) + dz * (q[2 * n + j] - ckz);
            rn = dx * nuc->nwx[j] + dy * nuc->nwy[j] + dz * nuc->nwz[j];
            s = -c3 * rq * rn / (d2 * d2 * sqrt(d2));
            sx += s * dx;
            sy += s * dy;
            sz += s * dz;
        }
        rx = px - nuc->center[0];
        ry = py - nuc->center[1];
        rz = pz - nuc->center[2];
        r2 = rx * rx + ry * ry + rz * rz;
        r = sqrt(r2);
        g = (rx * f->m[0] + ry * f->m[1] + rz * f->m[2]) / r2;
        sx += c8 * (f->m[0] + g * rx) / r + c8 * (f->l[1] * rz - f->l[2] * ry) / (r2 * r);
        sy += c8 * (f->m[1] + g * ry) / r + c8 * (f->l[2] * rx - f->l[0] * rz) / (r2 * r);
        sz += c8 * (f->m[2] + g * rz) / r + c8 * (f->l[0] * ry - f->l[1] * rx) / (r2 * r);
        f->ux[i] += sx;
        f->uy[i] += sy;
        f->uz[i] += sz;
    }
}

skein_status skein_nucleus_velocity(const skein_nucleus *nuc, const double *q, size_t nt,
                                    const double *tx, const double *ty, const double *tz,
                                    double *ux, double *uy, double *uz)
{
    field_ctx f;
    if (!nuc || !q || (nt && (!tx || !ty || !tz || !ux || !uy || !uz)))
        return SKEIN_ERR_ARG;
    if (nt == 0)
        return SKEIN_OK;
    f.nuc = nuc;
    f.q = q;
    moments(nuc, q, f.m, f.l);
    f.tx = tx;
    f.ty = ty;
    f.tz = tz;
    f.ux = ux;
    f.uy = uy;
    f.uz = uz;
    return skein_port_parallel_for(nt, field_range, &f);
}

skein_status skein_nucleus_force(const skein_nucleus *nuc, const double *q, double mu,
                                 double force[3], double torque[3])
{
    double m[3], l[3];
    int k;
    if (!nuc || !q || !force || !torque)
        return SKEIN_ERR_ARG;
    moments(nuc, q, m, l);
    for (k = 0; k < 3; k++) {
        force[k] = -mu * m[k];
        torque[k] = -mu * l[k];
    }
    return SKEIN_OK;
}

/* v (wall-sized, overwritten) = the wall density cancelling u_N[x] at the wall nodes */
static skein_status wall_of_nucleus(skein_nucleus_work *w, const double *x, double *qx, double *qy,
                                    double *qz)
{
    const skein_wall_geom *g = w->wall->geom;
    size_t k;
    skein_status st;
    for (k = 0; k < g->n; k++)
        w->vx[k] = w->vy[k] = w->vz[k] = 0.0;
    st = skein_nucleus_velocity(w->nuc, x, g->n, g->x, g->y, g->z, w->vx, w->vy, w->vz);
    if (st == SKEIN_OK)
        st = skein_wall_solve(w->wall, w->vx, w->vy, w->vz, qx, qy, qz, w->ww);
    return st;
}

/* y = (N + C_nw W^-1 (-C_wn)) x: the nucleus nodes' velocity of density x with the wall's
 * response to it */
static skein_status schur_op(void *ctx, const double *x, double *y)
{
    skein_nucleus_work *w = ctx;
    const skein_nucleus *nuc = w->nuc;
    size_t n = nuc->n, k;
    skein_status st;
    for (k = 0; k < 3 * n; k++)
        y[k] = 0.0;
    st = skein_nucleus_velocity(nuc, x, n, nuc->x, nuc->y, nuc->z, y, y + n, y + 2 * n);
    if (st != SKEIN_OK || !w->wall)
        return st;
    st = wall_of_nucleus(w, x, w->qx, w->qy, w->qz);
    if (st == SKEIN_OK)
        st = skein_wall_velocity(w->wall->geom, w->qx, w->qy, w->qz, n, nuc->x, nuc->y, nuc->z, y, y + n,
                                 y + 2 * n);
    return st;
}

skein_status skein_nucleus_solve(const skein_nucleus *nuc, skein_wall_solver *wall,
                                 skein_wall_work *ww, const double *uwx, const double *uwy,
                                 const double *uwz, const double *unx, const double *uny,
                                 const double *unz, double *qwx, double *qwy, double *qwz,
                                 double *qn, skein_nucleus_work *w)
{
    size_t n, k, nw;
    skein_status st;
    if (!nuc || !unx || !uny || !unz || !qn || !w ||
        (wall && (!ww || !uwx || !uwy || !uwz || !qwx || !qwy || !qwz)))
        return SKEIN_ERR_ARG;
    if (wall && !wall->ready)
        return SKEIN_ERR_STATE;
    n = nuc->n;
    w->nuc = nuc;
    w->wall = wall;
    w->ww = ww;
    /* b = U_body - u_n - C_nw W^-1 (-u_w) */
    for (k = 0; k < n; k++) {
        double rx = nuc->x[k] - nuc->center[0], ry = nuc->y[k] - nuc->center[1];
        double rz = nuc->z[k] - nuc->center[2];
        w->b[k] = nuc->velocity[0] + nuc->omega[1] * rz - nuc->omega[2] * ry - unx[k];
        w->b[n + k] = nuc->velocity[1] + nuc->omega[2] * rx - nuc->omega[0] * rz - uny[k];
        w->b[2 * n + k] = nuc->velocity[2] + nuc->omega[0] * ry - nuc->omega[1] * rx - unz[k];
    }
    if (wall) {
        double *u3 = w->q; /* scratch: C_nw q_w0 */
        st = skein_wall_solve(wall, uwx, uwy, uwz, qwx, qwy, qwz, ww);
        if (st != SKEIN_OK)
            return st;
        for (k = 0; k < 3 * n; k++)
            u3[k] = 0.0;
        st = skein_wall_velocity(wall->geom, qwx, qwy, qwz, n, nuc->x, nuc->y, nuc->z, u3, u3 + n, u3 + 2 * n);
        if (st != SKEIN_OK)
            return st;
        for (k = 0; k < 3 * n; k++)
            w->b[k] -= u3[k];
    }
    for (k = 0; k < 3 * n; k++)
        qn[k] = 0.0;
    memset(&w->last, 0, sizeof w->last);
    st = skein_gmres_solve(3 * n, schur_op, w, 0, 0, w->b, qn, nuc->gmres_tol, nuc->gmres_max_iter, w->gmres,
                           sizeof w->gmres / sizeof w->gmres[0], &w->last);
    if (st != SKEIN_OK || !wall)
        return st;
    /* q_w = q_w0 + W^-1 (-C_wn q_n) */
    st = wall_of_nucleus(w, qn, w->qx, w->qy, w->qz);
    if (st != SKEIN_OK)
        return st;
    nw = wall->geom->n;
    for (k = 0; k < nw; k++) {
        qwx[k] += w->qx[k];
        qwy[k] += w->qy[k];
        qwz[k] += w->qz[k];
    }
    return SKEIN_OK;
}
