/* The wall's response to point forces (Stokeslets), accurate for forces and targets close
 * to the wall: Blake-image subtraction in the wall data and the known peak of the density
 * kept exact on the fine grid (include/skein_wall.h, near-wall accuracy). */
#include <math.h>
#include <string.h>
#include "skein_wall.h"
#include "skein_stokes.h"

/* v <- -2 (v / -2 + u_S + u_B) at n points: adds the known part k = -2 (u_S + u_B) of
 * every Stokeslet and the imaged ones' Blake images, the density a locally flat wall carries
 * for them (the half-space double layer of density 2 g has boundary value g, here
 * g = -(u_S + u_B)). Halving and doubling are exact in binary floating point. */
static skein_status add_known(size_t ns, const double *sx, const double *sy, const double *sz,
                              const double *fx, const double *fy, const double *fz, size_t ni,
                              const skein_wall_image *img, double mu, size_t n, const double *x,
                              const double *y, const double *z, double *vx, double *vy,
                              double *vz)
{
    skein_status st;
    size_t i;
    for (i = 0; i < n; i++) {
        vx[i] *= -0.5;
        vy[i] *= -0.5;
        vz[i] *= -0.5;
    }
    st = skein_stokeslet_sum(n, x, y, z, ns, sx, sy, sz, fx, fy, fz, mu, vx, vy, vz);
    if (st == SKEIN_OK)
        st = skein_wall_image_velocity(ni, img, mu, n, x, y, z, vx, vy, vz);
    for (i = 0; i < n; i++) {
        vx[i] *= -2.0;
        vy[i] *= -2.0;
        vz[i] *= -2.0;
    }
    return st;
}

skein_status skein_wall_stokeslet_response(skein_wall_solver *s, skein_wall_fine *f,
                                           skein_wall_work *ws, size_t ns, const double *sx,
                                           const double *sy, const double *sz,
                                           const double *fx, const double *fy,
                                           const double *fz, double mu, const double *uox,
                                           const double *uoy, const double *uoz, double *qx,
                                           double *qy, double *qz, skein_wall_image *img,
                                           size_t *nimg)
{
    const skein_wall_geom *g;
    double lim, *kx, *ky, *kz, *rx, *ry, *rz;
    size_t n, i, ni = 0;
    skein_status st;
    if (!s || !f || !ws || !qx || !qy || !qz || !nimg || (ns > 0 && (!img || !sx || !sy ||
        !sz || !fx || !fy || !fz)) || !(mu > 0.0))
        return SKEIN_ERR_ARG;
    if (!s->ready || !s->geom)
        return SKEIN_ERR_STATE;
    g = s->geom;
    n = g->n;
    lim = SKEIN_WALL_NEAR_SPACINGS * g->spacing;
    for (i = 0; i < ns; i++) {
        double p[3] = {sx[i], sy[i], sz[i]}, F[3] = {fx[i], fy[i], fz[i]};
        st = skein_wall_image_make(g, p, F, &img[ni]);
        if (st != SKEIN_OK)
            return st;
        if (img[ni].h < lim)
            ni++;
    }
    *nimg = ni;
    /* wall data: every Stokeslet plus the images of the near ones (in qx.. as scratch) */
    for (i = 0; i < n; i++) {
        qx[i] = uox ? uox[i] : 0.0;
        qy[i] = uoy ? uoy[i] : 0.0;
        qz[i] = uoz ? uoz[i] : 0.0;
    }
    st = skein_stokeslet_sum(n, g->x, g->y, g->z, ns, sx, sy, sz, fx, fy, fz, mu, qx, qy, qz);
    if (st == SKEIN_OK)
        st = skein_wall_image_velocity(ni, img, mu, n, g->x, g->y, g->z, qx, qy, qz);
    if (st != SKEIN_OK)
        return st;
    /* in place: every solver path copies its data into the work struct before writing q */
    st = skein_wall_solve(s, qx, qy, qz, qx, qy, qz, ws);
    if (st != SKEIN_OK)
        return st;
    /* density on the fine grid: interp(q - k) + k with k known on both grids */
    kx = ws->b;
    ky = ws->b + n;
    kz = ws->b + 2 * n;
    memset(ws->b, 0, 3 * n * sizeof *ws->b);
    st = add_known(ns, sx, sy, sz, fx, fy, fz, ni, img, mu, n, g->x, g->y, g->z, kx, ky, kz);
    if (st != SKEIN_OK)
        return st;
    rx = ws->v;
    ry = ws->v + n;
    rz = ws->v + 2 * n;
    for (i = 0; i < n; i++) {
        rx[i] = qx[i] - kx[i];
        ry[i] = qy[i] - ky[i];
        rz[i] = qz[i] - kz[i];
    }
    st = skein_wall_fine_density(g, f, rx, ry, rz);
    if (st != SKEIN_OK)
        return st;
    return add_known(ns, sx, sy, sz, fx, fy, fz, ni, img, mu, f->n, f->x, f->y, f->z, f->qx,
                     f->qy, f->qz);
}
