/* The wall's double layer through coarse rings (skein_wall.h, "coarse rings"): per (target,
 * ring) the fewest azimuthal nodes that the target's distance from the ring allows. Why:
 * at paper scale the direct sum over every wall node at every fiber node is ~28% of a step
 * (docs/performance.md), and most of its pairs join a target to rings far from it, whose
 * azimuthal integrand is smooth enough for a quarter or an eighth of the nodes. */
#include <math.h>
#include <string.h>
#include "skein_wall.h"
#include "wall_internal.h"
#include "../base/elem.h"
#include "../base/lanes.h"
#include "../stokes/stresslet_term.h"

#define SK_PI 3.14159265358979323846
#ifndef RING_K
#define RING_K 4 /* degree of the kernel's trigonometric factors in the azimuth (r, r, n) */
#endif

skein_status skein_wall_rings_setup(const skein_wall_geom *g, double tol, skein_wall_rings *r)
{
    int l, i, k, na;
    size_t off = 0;
    double need;
    if (!g || !r || !(tol > 0.0 && tol < 1.0))
        return SKEIN_ERR_ARG;
    memset(r, 0, sizeof *r);
    r->n_az[0] = g->n_az;
    r->n_rings = g->n_rings;
    r->area = g->area;
    r->c_min[0] = 1.0;
    if (!g->axisymmetric || g->n_rings < 1 ||
        (size_t)g->n_rings * (size_t)(g->n_az + SKEIN_LANES) > SKEIN_WALL_RING_NODES)
        return SKEIN_OK;
    na = g->n_az;
    for (k = 0; k < na; k++) {
        r->cs[0][k] = skein_cos(2.0 * SK_PI * k / na);
        r->sn[0][k] = skein_sin(2.0 * SK_PI * k / na);
    }
    /* at least 1: a tolerance next to 1 would otherwise let a target on a ring's circle take
     * a coarse level (c_min rounding to 1) */
    need = -skein_log(tol) + SKEIN_WALL_RING_MARGIN;
    if (need < 1.0)
        need = 1.0;
    /* level 0: the grid's nodes, each ring padded with zero weights to whole lane blocks
     * (the same sums as the grid's when n_az is a multiple of the lanes) */
    r->len[0] = SKEIN_LANES * ((na + SKEIN_LANES - 1) / SKEIN_LANES);
    for (i = 0; i < g->n_rings; i++)
        for (k = 0; k < r->len[0]; k++) {
            const size_t d = (size_t)i * (size_t)r->len[0] + (size_t)k;
            const size_t src = (size_t)i * (size_t)na + (size_t)(k < na ? k : 0);
            r->x[d] = g->x[src];
            r->y[d] = g->y[src];
            r->z[d] = g->z[src];
            r->nwx[d] = k < na ? g->nwx[src] : 0.0;
            r->nwy[d] = k < na ? g->nwy[src] : 0.0;
            r->nwz[d] = k < na ? g->nwz[src] : 0.0;
        }
    off = (size_t)g->n_rings * (size_t)r->len[0];
    for (l = 1; l < SKEIN_WALL_RING_LEVELS; l++) {
        /* n_az / 2^l rounded up to whole lane blocks; the azimuths are new (2 pi k / N_l),
         * so any n_az has levels */
        const int nl = SKEIN_LANES * ((na + (SKEIN_LANES << l) - 1) / (SKEIN_LANES << l));
        const double scale = (double)na / nl;
        if (nl < 4 * RING_K || nl >= (l == 1 ? na : r->n_az[l - 1]) ||
            off + (size_t)g->n_rings * (size_t)nl > SKEIN_WALL_RING_NODES)
            break;
        r->n_az[l] = nl;
        r->len[l] = nl;
        /* (N_l / 2 - K) acosh(c) >= need  <=>  c >= cosh(need / (N_l / 2 - K)) */
        r->c_min[l] = skein_cosh(need / (0.5 * nl - RING_K));
        r->off[l] = off;
        for (k = 0; k < nl; k++) {
            r->cs[l][k] = skein_cos(2.0 * SK_PI * k / nl);
            r->sn[l][k] = skein_sin(2.0 * SK_PI * k / nl);
        }
        for (i = 0; i < g->n_rings; i++) {
            const double rho = g->ring_rho[i], w = g->ring_w[i] * scale;
            for (k = 0; k < nl; k++) {
                const size_t d = off + (size_t)i * (size_t)nl + (size_t)k;
                r->x[d] = g->ring_x[i];
                r->y[d] = rho * r->cs[l][k];
                r->z[d] = rho * r->sn[l][k];
                r->nwx[d] = g->ring_nx[i] * w;
                r->nwy[d] = g->ring_nrho[i] * r->cs[l][k] * w;
                r->nwz[d] = g->ring_nrho[i] * r->sn[l][k] * w;
            }
        }
        off += (size_t)g->n_rings * (size_t)nl;
        r->levels = l;
    }
    return SKEIN_OK;
}

/* The density q of one ring (n_az values) filtered to the modes |m| < N_l / 2 of each level,
 * at that level's nodes. Real Fourier coefficients first (a_m, b_m; the largest level's
 * modes), then each level's sums; one fixed order of operations. */
static void filter_ring(const skein_wall_rings *r, int na, int ring, const double *q,
                        double *out)
{
    double a[SKEIN_WALL_MAX_AZIMUTH / 2 + 1], b[SKEIN_WALL_MAX_AZIMUTH / 2 + 1];
    const double *v = q + (size_t)ring * (size_t)na;
    const int mmax = r->n_az[1] / 2 - 1;
    int m, j, l, k;
    for (m = 0; m <= mmax; m++) {
        double sa = 0.0, sb = 0.0;
        for (j = 0; j < na; j++) {
            const int p = (int)(((long)m * j) % na);
            sa = fma(v[j], r->cs[0][p], sa);
            sb = fma(v[j], r->sn[0][p], sb);
        }
        a[m] = (m ? 2.0 : 1.0) * sa / na;
        b[m] = 2.0 * sb / na;
    }
    for (k = 0; k < r->len[0]; k++)
        out[(size_t)ring * (size_t)r->len[0] + (size_t)k] = k < na ? v[k] : 0.0;
    for (l = 1; l <= r->levels; l++) {
        const int nl = r->n_az[l], ml = nl / 2 - 1;
        double *o = out + r->off[l] + (size_t)ring * (size_t)nl;
        for (k = 0; k < nl; k++) {
            double s = a[0];
            for (m = 1; m <= ml; m++) {
                const int p = (int)(((long)m * k) % nl);
                s = fma(a[m], r->cs[l][p], fma(b[m], r->sn[l][p], s));
            }
            o[k] = s;
        }
    }
}

void skein_wall_rings_filter(const skein_wall_geom *g, skein_wall_rings *r, const double *qx,
                             const double *qy, const double *qz)
{
    int i;
    for (i = 0; i < g->n_rings; i++) {
        filter_ring(r, g->n_az, i, qx, r->qx);
        filter_ring(r, g->n_az, i, qy, r->qy);
        filter_ring(r, g->n_az, i, qz, r->qz);
    }
}

/* One run of len sources into the lane partials (each run starts at partial 0). len is a
 * whole number of lane blocks at every level (setup pads level 0 and rounds the others), so
 * there is no partial block. */
static void ring_run(const double *t, const double *cq, size_t len, const double *x,
                     const double *y, const double *z, const double *qx, const double *qy,
                     const double *qz, const double *nx, const double *ny, const double *nz,
                     double *vx, double *vy, double *vz)
{
    size_t j;
    int k;
    for (j = 0; j < len; j += SKEIN_LANES)
#pragma omp simd
        for (k = 0; k < SKEIN_LANES; k++) {
            const size_t s = j + (size_t)k;
            skein_stresslet_term(t[0] - x[s], t[1] - y[s], t[2] - z[s], qx[s] - cq[0],
                                 qy[s] - cq[1], qz[s] - cq[2], nx[s], ny[s], nz[s], k, vx, vy,
                                 vz);
        }
}

double skein_wall_rings_sum(const skein_wall_geom *g, const skein_wall_rings *r, size_t m,
                            const double *tx, const double *ty, const double *tz,
                            const double *cx, const double *cy, const double *cz, double *ux,
                            double *uy, double *uz)
{
    double pairs = 0.0;
    size_t i;
    for (i = 0; i < m; i++) {
        const double t[3] = {tx[i], ty[i], tz[i]}, cq[3] = {cx[i], cy[i], cz[i]};
        const double rho2 = t[1] * t[1] + t[2] * t[2], rho = sqrt(rho2);
        double vx[SKEIN_LANES] = {0}, vy[SKEIN_LANES] = {0}, vz[SKEIN_LANES] = {0};
        int ring;
        for (ring = 0; ring < g->n_rings; ring++) {
            const double rr = g->ring_rho[ring], dx = t[0] - g->ring_x[ring];
            const double A = rho2 + rr * rr + dx * dx, B = 2.0 * rho * rr;
            int l = r->levels;
            size_t o;
            while (l > 0 && !(A >= r->c_min[l] * B))
                l--;
            o = r->off[l] + (size_t)ring * (size_t)r->len[l];
            ring_run(t, cq, (size_t)r->len[l], r->x + o, r->y + o, r->z + o, r->qx + o,
                     r->qy + o, r->qz + o, r->nwx + o, r->nwy + o, r->nwz + o, vx, vy, vz);
            pairs += (double)r->n_az[l];
        }
        ux[i] += SKEIN_STRESSLET_SCALE * skein_lanes_total(vx);
        uy[i] += SKEIN_STRESSLET_SCALE * skein_lanes_total(vy);
        uz[i] += SKEIN_STRESSLET_SCALE * skein_lanes_total(vz);
    }
    return pairs;
}
