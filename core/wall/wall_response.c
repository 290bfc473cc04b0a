/* The wall's response to point forces (Stokeslets), accurate for forces and targets close
 * to the wall: Blake-image subtraction in the wall data and the known peak of the density
 * kept exact on the fine grid (include/skein_wall.h, near-wall accuracy). */
#include <math.h>
#include <string.h>
#include "skein_wall.h"
#include "skein_stokes.h"
#include "wall_internal.h"
#include "skein_port.h"

/* v += K = sum over the imaged Stokeslets of window(|y - foot|) k(y), k = -2 (u_S + u_B):
 * the density a locally flat wall carries for each of them (the half-space double layer of
 * density 2 g has boundary value g, here g = -(u_S + u_B)), kept only within
 * SKEIN_WALL_KNOWN_OUTER h of the foot. k is peaked on the scale of the height d < 4 h of
 * the force; beyond PATCH_INNER h it is smooth on the wall grid, so q - K interpolates
 * spectrally and only the nodes of a patch around each foot are touched. */
typedef struct known_ctx {
    const skein_wall_geom *g;
    const skein_wall_grid *gr;
    size_t ni;
    const skein_wall_image *img;
    double mu, *vx, *vy, *vz;
} known_ctx;

#define KNOWN_CHUNK 128

/* Rings [b, e) of the grid: every cluster of images in index order adds to the nodes of
 * these rings (so each node sums in the same order for any thread count). The nodes of a
 * ring's run are evaluated in chunks: each image of the cluster in index order by one
 * vectorised loop (Stokeslet + Blake image) into the chunk's sums, then the window; a node
 * outside the window adds an exact zero. */
static void known_range(void *ctx, size_t b, size_t e, int worker)
{
    const known_ctx *c = (const known_ctx *)ctx;
    const skein_wall_grid *gr = c->gr;
    int ring[SKEIN_WALL_FINE_MAX_RINGS], m0[SKEIN_WALL_FINE_MAX_RINGS];
    int cnt[SKEIN_WALL_FINE_MAX_RINGS], nrun, k;
    const double sp = c->g->spacing, span = (SKEIN_WALL_KNOWN_OUTER - SKEIN_WALL_KNOWN_INNER) * sp;
    const double ispan = 1.0 / span, hmax = SKEIN_WALL_KNOWN_HEIGHT * sp;
    const double dmax = SKEIN_WALL_KNOWN_CLUSTER * sp;
    double ax[KNOWN_CHUNK], ay[KNOWN_CHUNK], az[KNOWN_CHUNK], wn[KNOWN_CHUNK];
    skein_wall_blake bl[SKEIN_WALL_KNOWN_CLUSTER_MAX];
    double src[SKEIN_WALL_KNOWN_CLUSTER_MAX][3];
    size_t s = 0;
    (void)worker;
    while (s < c->ni) {
        const double *foot;
        double r1, r2, rr, delta = 0.0;
        int nc = 0, m;
        if (c->img[s].h >= hmax) {
            s++;
            continue;
        }
        foot = c->img[s].foot;
        for (; s < c->ni && nc < SKEIN_WALL_KNOWN_CLUSTER_MAX; s++) {
            const skein_wall_image *im = &c->img[s];
            double fx = im->foot[0] - foot[0], fy = im->foot[1] - foot[1];
            double fz = im->foot[2] - foot[2], fd = sqrt(fx * fx + fy * fy + fz * fz);
            if (im->h >= hmax)
                continue;
            if (fd > dmax)
                break;
            delta = fd > delta ? fd : delta;
            skein_wall_blake_init(im, c->mu, &bl[nc]);
            src[nc][0] = im->x[0];
            src[nc][1] = im->x[1];
            src[nc][2] = im->x[2];
            nc++;
        }
        r1 = SKEIN_WALL_KNOWN_INNER * sp + delta;
        r2 = r1 + span;
        rr = r2 * r2;
        nrun = skein_wall_ball_runs(gr, foot, r2, ring, m0, cnt);
        for (k = 0; k < nrun; k++) {
            int done = 0;
            if ((size_t)ring[k] < b || (size_t)ring[k] >= e)
                continue;
            while (done < cnt[k]) {
                size_t i0;
                int len = skein_wall_run_piece(gr, ring[k], m0[k], cnt[k], done, KNOWN_CHUNK, &i0), j;
                size_t p0 = i0;
                int lo, len8 = skein_wall_pad_piece(gr, len, &p0, &lo);
                for (j = 0; j < len8; j++)
                    ax[j] = ay[j] = az[j] = 0.0;
                for (m = 0; m < nc; m++) {
                    const skein_wall_blake *B_ = &bl[m];
                    const double sx = src[m][0], sy = src[m][1], sz = src[m][2];
#pragma omp simd
                    for (j = 0; j < len8; j++) {
                        size_t i = p0 + (size_t)j;
                        double yx = gr->x[i], yy = gr->y[i], yz = gr->z[i];
                        double rx = yx - sx, ry = yy - sy, rz = yz - sz;
                        double Rx = yx - B_->mx, Ry = yy - B_->my, Rz = yz - B_->mz;
                        double q2 = fma(rz, rz, fma(ry, ry, rx * rx));
                        double R2 = fma(Rz, Rz, fma(Ry, Ry, Rx * Rx));
                        double Rn = sqrt(R2), rc = q2 * sqrt(q2), Rc = R2 * Rn;
                        /* one division for both kernels: 1/|r|^3 and 1/|R|^3 from
                           1/(|r|^3 |R|^3) */
                        double inv = 1.0 / (rc * Rc), ri3 = Rc * inv, R3i = rc * inv;
                        double ri = q2 * ri3, R1i = R2 * R3i, R5i = R3i * (Rn * R3i);
                        double H = B_->h - fma(Rz, B_->ez, fma(Ry, B_->ey, Rx * B_->ex));
                        double G = fma(B_->pgz, Rz, fma(B_->pgy, Ry, B_->pgx * Rx));
                        double A = H * R3i, Bq = G * R3i, dr = ri - R1i;
                        double fr = fma(B_->pFz, rz, fma(B_->pFy, ry, B_->pFx * rx)) * ri3;
                        double D = fma(fma(B_->pFz, Rz, fma(B_->pFy, Ry, fma(B_->pFx, Rx, B_->pge))),
                                       R3i, 3.0 * G * H * R5i);
                        /* Stokeslet pF/|r| + r (pF.r)/|r|^3 plus skein_wall_blake_at's image */
                        ax[j] += fma(B_->pFx, dr, fma(rx, fr, fma(B_->pgx, A, fma(B_->ex, Bq, -(Rx * D)))));
                        ay[j] += fma(B_->pFy, dr, fma(ry, fr, fma(B_->pgy, A, fma(B_->ey, Bq, -(Ry * D)))));
                        az[j] += fma(B_->pFz, dr, fma(rz, fr, fma(B_->pgz, A, fma(B_->ez, Bq, -(Rz * D)))));
                    }
                }
#pragma omp simd
                for (j = 0; j < len8; j++) {
                    size_t i = p0 + (size_t)j;
                    double dx = gr->x[i] - foot[0], dy = gr->y[i] - foot[1], dz = gr->z[i] - foot[2];
                    double d2 = fma(dz, dz, fma(dy, dy, dx * dx)), in = d2 < rr;
                    double t = (sqrt(d2) - r1) * ispan, t4;
                    t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
                    t4 = (t * t) * (t * t);
                    /* -2 (1 - the septic smoothstep) */
                    wn[j] = in * fma(t4, fma(-t, fma(-t, fma(-40.0, t, 140.0), 168.0), 70.0), -2.0);
                }
                /* only the piece's own nodes: the padding may belong to another worker's rings */
                for (j = 0; j < len; j++) {
                    size_t i = i0 + (size_t)j;
                    c->vx[i] += wn[lo + j] * ax[lo + j];
                    c->vy[i] += wn[lo + j] * ay[lo + j];
                    c->vz[i] += wn[lo + j] * az[lo + j];
                }
                done += len;
            }
        }
    }
}

/* v += K = sum over the imaged Stokeslets of window(|y - foot|) k(y), k = -2 (u_S + u_B):
 * the density a locally flat wall carries for each of them (the half-space double layer of
 * density 2 g has boundary value g, here g = -(u_S + u_B)), kept only within
 * SKEIN_WALL_KNOWN_OUTER h of the foot. k is peaked on the scale of the height d < 4 h of
 * the force; beyond KNOWN_INNER h it is smooth on the wall grid, so q - K interpolates
 * spectrally and only the nodes of a patch around each foot are touched. */
static skein_status add_known(const skein_wall_geom *g, const skein_wall_grid *gr, size_t ni,
                              const skein_wall_image *img, double mu, double *vx, double *vy,
                              double *vz)
{
    known_ctx c;
    if (ni == 0)
        return SKEIN_OK;
    c.g = g;
    c.gr = gr;
    c.ni = ni;
    c.img = img;
    c.mu = mu;
    c.vx = vx;
    c.vy = vy;
    c.vz = vz;
    return skein_port_parallel_for((size_t)gr->n_rings, known_range, &c);
}

/* The weighted images of skein_wall_images; keep_all also keeps the images of weight 0 (a
 * zero force: they add exact zeros), so that a fiber bed keeps one image per node and its
 * image sums can go through the fiber proxies even when some nodes stand above 4 h. */
static skein_status images(const skein_wall_geom *g, size_t ns, const double *sx,
                           const double *sy, const double *sz, const double *fx,
                           const double *fy, const double *fz, int keep_all,
                           skein_wall_image *img, size_t *nimg)
{
    const double r1 = g ? SKEIN_WALL_IMAGE_FULL * g->spacing : 0.0;
    const double r2 = g ? SKEIN_WALL_IMAGE_NONE * g->spacing : 0.0;
    size_t i, ni = 0;
    if (!g || !nimg || (ns > 0 && (!img || !sx || !sy || !sz || !fx || !fy || !fz)))
        return SKEIN_ERR_ARG;
    for (i = 0; i < ns; i++) {
        double p[3] = {sx[i], sy[i], sz[i]}, F[3] = {fx[i], fy[i], fz[i]}, w;
        skein_status st = skein_wall_image_make(g, p, F, &img[ni]);
        int a;
        if (st != SKEIN_OK)
            return st;
        w = skein_wall_window(img[ni].h, r1, r2);
        if (w <= 0.0 && !keep_all)
            continue;
        w = w > 0.0 ? w : 0.0;
        /* the image and its known wall density are linear in the force: weight it */
        for (a = 0; a < 3; a++)
            img[ni].f[a] *= w;
        ni++;
    }
    *nimg = ni;
    return SKEIN_OK;
}

skein_status skein_wall_images(const skein_wall_geom *g, size_t ns, const double *sx,
                               const double *sy, const double *sz, const double *fx,
                               const double *fy, const double *fz, skein_wall_image *img,
                               size_t *nimg)
{
    return images(g, ns, sx, sy, sz, fx, fy, fz, 0, img, nimg);
}

skein_status skein_wall_fine_response(const skein_wall_geom *g, skein_wall_fine *f,
                                      skein_wall_work *ws, size_t ni,
                                      const skein_wall_image *img, double mu, const double *qx,
                                      const double *qy, const double *qz)
{
    skein_wall_grid gc, gf;
    double *kx, *ky, *kz, *rx, *ry, *rz;
    size_t n, i;
    skein_status st;
    if (!g || !f || !ws || !qx || !qy || !qz || (ni > 0 && !img) || !(mu > 0.0))
        return SKEIN_ERR_ARG;
    n = g->n;
    skein_wall_grid_coarse(g, &gc);
    skein_wall_grid_fine(g, f, &gf);
    kx = ws->b;
    ky = ws->b + n;
    kz = ws->b + 2 * n;
    memset(ws->b, 0, 3 * n * sizeof *ws->b);
    st = add_known(g, &gc, ni, img, mu, kx, ky, kz);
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
    return add_known(g, &gf, ni, img, mu, f->qx, f->qy, f->qz);
}

/* The fibers of skein_wall_stokeslet_response_fibers (NULL: unstructured sources). */
typedef struct fiber_bed {
    size_t nfib;
    int n;
    const double *tn;
    skein_wall_fiber_proxies *px;
} fiber_bed;

static skein_status response(skein_wall_solver *s, skein_wall_fine *f, skein_wall_work *ws,
                             size_t ns, const double *sx, const double *sy, const double *sz,
                             const double *fx, const double *fy, const double *fz, double mu,
                             const double *uox, const double *uoy, const double *uoz,
                             double *qx, double *qy, double *qz, skein_wall_image *img,
                             size_t *nimg, const fiber_bed *bed)
{
    const skein_wall_geom *g;
    size_t n, i;
    skein_status st;
    int proxied = 0;
    if (!s || !f || !ws || !qx || !qy || !qz || !nimg || !(mu > 0.0))
        return SKEIN_ERR_ARG;
    if (!s->ready || !s->geom)
        return SKEIN_ERR_STATE;
    g = s->geom;
    n = g->n;
    st = images(g, ns, sx, sy, sz, fx, fy, fz, bed != NULL, img, nimg);
    if (st != SKEIN_OK)
        return st;
    if (bed) {
        bed->px->nfib = 0;
        /* every node imaged: the images at the wall nodes go through the fiber proxies */
        if (*nimg > 0 && *nimg == ns && ns == bed->nfib * (size_t)bed->n &&
            bed->n > SKEIN_WALL_IMAGE_PROXIES && bed->n <= SKEIN_FIBER_NODES &&
            bed->nfib <= SKEIN_MAX_FIBERS) {
            st = skein_wall_fiber_proxies_make(g, bed->nfib, bed->n, bed->tn, *nimg, img, mu,
                                               bed->px);
            if (st != SKEIN_OK)
                return st;
            proxied = 1;
        }
    }
    /* wall data: every Stokeslet plus the images of the near ones (in qx.. as scratch) */
    for (i = 0; i < n; i++) {
        qx[i] = uox ? uox[i] : 0.0;
        qy[i] = uoy ? uoy[i] : 0.0;
        qz[i] = uoz ? uoz[i] : 0.0;
    }
    st = skein_stokeslet_sum(n, g->x, g->y, g->z, ns, sx, sy, sz, fx, fy, fz, mu, qx, qy, qz);
    if (st == SKEIN_OK)
        st = proxied ? skein_wall_image_velocity_points(bed->px, *nimg, img, n, g->x, g->y, g->z,
                                                        qx, qy, qz)
                     : skein_wall_image_velocity(*nimg, img, mu, n, g->x, g->y, g->z, qx, qy, qz);
    if (st != SKEIN_OK)
        return st;
    /* in place: every solver path copies its data into the work struct before writing q */
    st = skein_wall_solve(s, qx, qy, qz, qx, qy, qz, ws);
    if (st != SKEIN_OK)
        return st;
    /* density on the fine grid: interp(q - K) + K with K known on both grids */
    return skein_wall_fine_response(g, f, ws, *nimg, img, mu, qx, qy, qz);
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
    return response(s, f, ws, ns, sx, sy, sz, fx, fy, fz, mu, uox, uoy, uoz, qx, qy, qz, img,
                    nimg, NULL);
}

skein_status skein_wall_stokeslet_response_fibers(skein_wall_solver *s, skein_wall_fine *f,
                                                  skein_wall_work *ws, size_t nfib, int n,
                                                  const double *tn, const double *sx,
                                                  const double *sy, const double *sz,
                                                  const double *fx, const double *fy,
                                                  const double *fz, double mu,
                                                  const double *uox, const double *uoy,
                                                  const double *uoz, double *qx, double *qy,
                                                  double *qz, skein_wall_image *img,
                                                  size_t *nimg, skein_wall_fiber_proxies *px)
{
    fiber_bed bed;
    if (!tn || !px || n < 1)
        return SKEIN_ERR_ARG;
    bed.nfib = nfib;
    bed.n = n;
    bed.tn = tn;
    bed.px = px;
    return response(s, f, ws, nfib * (size_t)n, sx, sy, sz, fx, fy, fz, mu, uox, uoy, uoz, qx,
                    qy, qz, img, nimg, &bed);
}
