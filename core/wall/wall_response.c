/* The wall's response to point forces (Stokeslets), accurate for forces and targets close
 * to the wall: Blake-image subtraction in the wall data and the known peak of the density
 * kept exact on the fine grid (include/skein_wall.h, near-wall accuracy). */
#include <math.h>
#include <string.h>
#include "skein_wall.h"
#include "skein_stokes.h"

/* -2 x (Stokeslets of the imaged forces + their images) accumulated at n points: the
 * density a locally flat wall carries for them (the half-space double layer of density 2g
 * has boundary value g, here g = -(u_S + u_B)). */
static skein_status known_part(size_t ni, const skein_wall_image *img, double mu, size_t n,
                               const double *x, const double *y, const double *z, double *vx,
                               double *vy, double *vz)
{
    size_t s;
    for (s = 0; s < ni; s++) {
        skein_wall_image m = img[s];
        skein_status st;
        int k;
        for (k = 0; k < 3; k++)
            m.f[k] = -2.0 * img[s].f[k];
        st = skein_stokeslet_sum(n, x, y, z, 1, &m.x[0], &m.x[1], &m.x[2], &m.f[0], &m.f[1],
                                 &m.f[2], mu, vx, vy, vz);
        if (st == SKEIN_OK)
            st = skein_wall_image_velocity(1, &m, mu, n, x, y, z, vx, vy, vz);
        if (st != SKEIN_OK)
            return st;
    }
    return SKEIN_OK;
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
    /* density on the fine grid: interp(q - k) + k, k the known peak of the near forces */
    kx = ws->b;
    ky = ws->b + n;
    kz = ws->b + 2 * n;
    memset(ws->b, 0, 3 * n * sizeof *ws->b);
    st = known_part(ni, img, mu, n, g->x, g->y, g->z, kx, ky, kz);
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
    return known_part(ni, img, mu, f->n, f->x, f->y, f->z, f->qx, f->qy, f->qz);
}
