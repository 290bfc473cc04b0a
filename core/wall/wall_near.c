/* The wall's field at targets: on the wall grid (skein_wall_velocity), and for targets near
 * the wall on the fine evaluation grid (SKEIN_WALL_UPSAMPLE x the rings and azimuths of the
 * wall grid) that carries the density by spectral interpolation (skein_wall_velocity_near). */
#include <math.h>
#include <string.h>
#include "skein_wall.h"
#include "skein_stokes.h"
#include "skein_port.h"
#include "skein_quad.h"
#include "wall_internal.h"
#include "../base/elem.h"
#include "../base/lanes.h"

#define SK_PI 3.14159265358979323846
#define NEAR_BLOCK 64

/* Fine nodes of ring j (meridian parameter t, GL weight wt) of the grid of g. */
static void fine_ring(const skein_wall_geom *g, skein_wall_fine *f, int j, double t, double wt)
{
    const double a = g->axes[0], b = g->axes[1], c = g->axes[2];
    const double s = sqrt((1.0 - t) * (1.0 + t)), dph = 2.0 * SK_PI / f->n_az;
    double x = a * t, rho = b * s, nx = 0.0, nr = 0.0, w = 0.0;
    int m;
    if (g->shape == SKEIN_WALL_SHAPE_REVOLUTION) {
        double dx, dr, tn, half = 1.0;
        skein_wall_meridian(g, 0.5 * (1.0 + t), &x, &rho, &dx, &dr);
        tn = skein_hypot(dx, dr);
        skein_wall_meridian_normal(g, dx, dr, &nx, &nr);
        /* df = dt / 2 */
        w = wt * 0.5 * half * rho * tn * dph;
    } else if (g->axisymmetric) {
        double nxr = t / a, nrr = s / b, nn = sqrt(nxr * nxr + nrr * nrr);
        nx = nxr / nn;
        nr = nrr / nn;
        w = wt * b * sqrt(a * a * s * s + b * b * t * t) * dph;
    }
    f->ring_x[j] = x;
    f->ring_rho[j] = rho;
    f->ring_t[j] = t;
    for (m = 0; m < f->n_az; m++) {
        size_t k = (size_t)j * f->n_az + m;
        double ph = dph * m, cp = skein_cos(ph), sp = skein_sin(ph);
        if (g->axisymmetric) {
            f->x[k] = x;
            f->y[k] = rho * cp;
            f->z[k] = rho * sp;
            f->nwx[k] = w * nx;
            f->nwy[k] = w * nr * cp;
            f->nwz[k] = w * nr * sp;
        } else {
            /* triaxial: |X_t x X_phi| = |(bc t, ac s cos, ab s sin)| along the normal */
            double vx = b * c * t, vy = a * c * s * cp, vz = a * b * s * sp;
            double ww = wt * dph;
            f->x[k] = a * t;
            f->y[k] = b * s * cp;
            f->z[k] = c * s * sp;
            f->nwx[k] = ww * vx;
            f->nwy[k] = ww * vy;
            f->nwz[k] = ww * vz;
        }
    }
}

skein_status skein_wall_fine_setup(const skein_wall_geom *g, skein_wall_fine *f)
{
    double t[SKEIN_WALL_MAX_RINGS], wt[SKEIN_WALL_MAX_RINGS], lam[SKEIN_WALL_MAX_RINGS];
    double T[SKEIN_WALL_FINE_MAX_RINGS], W[SKEIN_WALL_FINE_MAX_RINGS];
    int nr, i, j, l;
    size_t k;
    if (!g || !f || g->n == 0 || g->n_rings < 2)
        return SKEIN_ERR_ARG;
    nr = g->n_rings;
    f->n_rings = SKEIN_WALL_UPSAMPLE * nr;
    f->n_az = SKEIN_WALL_UPSAMPLE * g->n_az;
    f->n = (size_t)f->n_rings * f->n_az;
    f->spacing = g->spacing;
    f->parity = g->shape != SKEIN_WALL_SHAPE_REVOLUTION;
    for (k = 0; k < (size_t)f->n_az; k++) {
        double ph = 2.0 * SK_PI * (double)k / f->n_az;
        f->fcos[k] = skein_cos(ph);
        f->fsin[k] = skein_sin(ph);
    }
    for (k = 0; k < (size_t)g->n_az; k++) {
        double ph = 2.0 * SK_PI * (double)k / g->n_az;
        f->ccos[k] = skein_cos(ph);
        f->csin[k] = skein_sin(ph);
    }
    skein_quad_gauss_legendre(nr, t, wt);
    skein_quad_gauss_legendre(f->n_rings, T, W);
    for (j = 0; j < f->n_rings; j++)
        fine_ring(g, f, j, T[j], W[j]);
    /* barycentric weights of the coarse nodes, scaled by 2 per factor against overflow */
    for (i = 0; i < nr; i++) {
        double p = 1.0;
        for (l = 0; l < nr; l++)
            if (l != i)
                p *= 0.5 * (t[i] - t[l]);
        lam[i] = 1.0 / p;
        f->pole[i] = f->parity ? sqrt((1.0 - t[i]) * (1.0 + t[i])) : 1.0;
    }
    for (j = 0; j < f->n_rings; j++) {
        double sum = 0.0;
        double *row = f->interp + (size_t)j * nr;
        f->fine_pole[j] = f->parity ? sqrt((1.0 - T[j]) * (1.0 + T[j])) : 1.0;
        for (i = 0; i < nr; i++) {
            row[i] = lam[i] / (T[j] - t[i]);  /* fine and coarse GL nodes never coincide */
            sum += row[i];
        }
        for (i = 0; i < nr; i++)
            row[i] /= sum;
    }
    return SKEIN_OK;
}

/* One Cartesian component: DFT per coarse ring (odd modes divided by the pole factor),
 * Lagrange interpolation to each fine ring, and the zero-padded inverse DFT. */
static void fine_component(const skein_wall_geom *g, skein_wall_fine *f, const double *q,
                           double *out)
{
    const int nr = g->n_rings, na = g->n_az, nk = na / 2 + 1, fa = f->n_az;
    int i, j, m, p;
    for (i = 0; i < nr; i++) {
        const double *row = q + (size_t)i * na;
        for (m = 0; m < nk; m++) {
            double re = 0.0, im = 0.0, sc;
            for (p = 0; p < na; p++) {
                long k = ((long)m * p) % na;
                re += row[p] * f->ccos[k];
                im -= row[p] * f->csin[k];
            }
            sc = (m % 2) ? 1.0 / f->pole[i] : 1.0;
            f->modes[2 * ((size_t)i * nk + m)] = re * sc;
            f->modes[2 * ((size_t)i * nk + m) + 1] = im * sc;
        }
    }
    for (j = 0; j < f->n_rings; j++) {
        const double *w = f->interp + (size_t)j * nr;
        for (m = 0; m < nk; m++) {
            double re = 0.0, im = 0.0, sc = (m % 2) ? f->fine_pole[j] : 1.0;
            for (i = 0; i < nr; i++) {
                re += w[i] * f->modes[2 * ((size_t)i * nk + m)];
                im += w[i] * f->modes[2 * ((size_t)i * nk + m) + 1];
            }
            /* the Nyquist mode counts once, as skein_cos(na phi / 2); the others twice */
            sc *= (m == 0 || 2 * m == na) ? 1.0 / na : 2.0 / na;
            f->fmodes[2 * m] = re * sc;
            f->fmodes[2 * m + 1] = (2 * m == na) ? 0.0 : im * sc;
        }
        for (p = 0; p < fa; p++) {
            double v = 0.0;
            for (m = 0; m < nk; m++) {
                long k = ((long)m * p) % fa;
                v += f->fmodes[2 * m] * f->fcos[k] - f->fmodes[2 * m + 1] * f->fsin[k];
            }
            out[(size_t)j * fa + p] = v;
        }
    }
}

skein_status skein_wall_fine_density(const skein_wall_geom *g, skein_wall_fine *f,
                                     const double *qx, const double *qy, const double *qz)
{
    if (!g || !f || !qx || !qy || !qz)
        return SKEIN_ERR_ARG;
    if (f->n_rings != SKEIN_WALL_UPSAMPLE * g->n_rings ||
        f->n_az != SKEIN_WALL_UPSAMPLE * g->n_az)
        return SKEIN_ERR_STATE;
    skein_port_trace("wall_fine_density", 1);
    fine_component(g, f, qx, f->qx);
    fine_component(g, f, qy, f->qy);
    fine_component(g, f, qz, f->qz);
    skein_port_trace("wall_fine_density", 0);
    return SKEIN_OK;
}

/* ---- evaluation --------------------------------------------------------------------- */

typedef struct near_ctx {
    const skein_wall_geom *g;
    const skein_wall_fine *f;  /* NULL: every target on the wall grid */
    size_t ni;                 /* the images f's known density was built with (sub-patches) */
    const skein_wall_image *img;
    double mu;
    const double *qx, *qy, *qz, *tx, *ty, *tz;
    double *ux, *uy, *uz;
    const skein_wall_rings *rings; /* plain targets through coarse rings (NULL: all nodes) */
    double pairs[SKEIN_MAX_THREADS];
    skein_status st[SKEIN_MAX_THREADS];
} near_ctx;

/* Nearest node of a ring grid given its ring positions (axisymmetric) or all nodes. */
static size_t grid_nearest(int axi, int nrings, int naz, size_t n, const double *rx,
                           const double *rr, const double *x, const double *y, const double *z,
                           const double p[3])
{
    double bd = HUGE_VAL;
    size_t j, best = 0;
    if (axi) {
        double rho = sqrt(p[1] * p[1] + p[2] * p[2]), ph = skein_atan2(p[2], p[1]);
        int i, bi = 0;
        long m;
        for (i = 0; i < nrings; i++) {
            double dx = p[0] - rx[i], dr = rho - rr[i], d2 = dx * dx + dr * dr;
            if (d2 < bd) {
                bd = d2;
                bi = i;
            }
        }
        if (ph < 0.0)
            ph += 2.0 * SK_PI;
        m = (long)floor(ph * naz / (2.0 * SK_PI) + 0.5) % naz;
        return (size_t)bi * naz + (size_t)m;
    }
    for (j = 0; j < n; j++) {
        double dx = p[0] - x[j], dy = p[1] - y[j], dz = p[2] - z[j];
        double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 < bd) {
            bd = d2;
            best = j;
        }
    }
    return best;
}

/* Sum D[q - q_k] + q_k over a block of m gathered targets on one grid. */
static skein_status block_sum(size_t m, const double *bx, const double *by, const double *bz,
                              size_t n, const double *x, const double *y, const double *z,
                              const double *nwx, const double *nwy, const double *nwz,
                              const double *qx, const double *qy, const double *qz,
                              double *cx, double *cy, double *cz, double *vx, double *vy,
                              double *vz)
{
    size_t i;
    skein_status st;
    for (i = 0; i < m; i++)
        vx[i] = vy[i] = vz[i] = 0.0;
    st = skein_stresslet_sum(m, bx, by, bz, n, x, y, z, qx, qy, qz, nwx, nwy, nwz, cx, cy, cz,
                             vx, vy, vz);
    for (i = 0; i < m; i++) {
        vx[i] += cx[i];
        vy[i] += cy[i];
        vz[i] += cz[i];
    }
    return st;
}

/* Lagrange weights at v of the np abscissae a[0..np-1]. */
static void lagrange(const double *a, int np, double v, double *l)
{
    int i, k;
    for (i = 0; i < np; i++) {
        l[i] = 1.0;
        for (k = 0; k < np; k++)
            if (k != i)
                l[i] *= (v - a[k]) / (a[i] - a[k]);
    }
}

/* Density of a ring grid (n_rings GL rings at parameters ring_t, n_az azimuths) at the grid
 * parameters (t, phi): 4 x 4 Lagrange stencil. The stencil moves only where t or phi crosses
 * a node line, where the old and the new stencil agree, so the value is continuous in (t, phi).
 * Beyond the first or last ring (the polar caps) phi is not a smooth coordinate: there the
 * value goes from the edge ring's (interpolated in phi) to the ring's mean at the pole,
 * linearly in sqrt(1 - t^2) (the distance from the axis on a spheroid), so it is continuous
 * across the axis too (a fiber at a pole stalled the time_tol controller otherwise). */
static void grid_point_density(int n_rings, int n_az, const double *ring_t, const double *qx,
                               const double *qy, const double *qz, double t, double phi,
                               double q[3])
{
    const double dph = 2.0 * SK_PI / n_az;
    const int nt = n_rings < 4 ? n_rings : 4; /* coarse grids may have 2 or 3 rings */
    double lt[4] = {1.0, 0.0, 0.0, 0.0}, lp[4], ap[4];
    int j0 = 0, m0, a, b;
    while (j0 + 1 < n_rings && ring_t[j0 + 1] <= t)
        j0++;
    j0 -= 1;
    if (j0 > n_rings - nt)
        j0 = n_rings - nt;
    if (j0 < 0)
        j0 = 0;
    m0 = (int)floor(phi / dph) - 1;
    for (b = 0; b < 4; b++)
        ap[b] = (m0 + b) * dph;
    lagrange(ring_t + j0, nt, t, lt);
    lagrange(ap, 4, phi, lp);
    q[0] = q[1] = q[2] = 0.0;
    if (t < ring_t[0] || t > ring_t[n_rings - 1]) {
        const int e = t < ring_t[0] ? 0 : n_rings - 1;
        const double te = ring_t[e], r0 = sqrt((1.0 - te) * (1.0 + te));
        double mean[3] = {0.0, 0.0, 0.0}, f = r0 > 0.0 ? sqrt(fmax(0.0, (1.0 - t) * (1.0 + t))) / r0 : 0.0;
        int m;
        for (m = 0; m < n_az; m++) {
            size_t k = (size_t)e * n_az + (size_t)m;
            mean[0] += qx[k];
            mean[1] += qy[k];
            mean[2] += qz[k];
        }
        for (b = 0; b < 4; b++) {
            size_t k = (size_t)e * n_az + (size_t)(((m0 + b) % n_az + n_az) % n_az);
            q[0] += lp[b] * qx[k];
            q[1] += lp[b] * qy[k];
            q[2] += lp[b] * qz[k];
        }
        f = f > 1.0 ? 1.0 : f;
        for (a = 0; a < 3; a++)
            q[a] = mean[a] / n_az + f * (q[a] - mean[a] / n_az);
        return;
    }
    for (a = 0; a < nt; a++)
        for (b = 0; b < 4; b++) {
            int m = ((m0 + b) % n_az + n_az) % n_az;
            size_t k = (size_t)(j0 + a) * n_az + (size_t)m;
            double w = lt[a] * lp[b];
            q[0] += w * qx[k];
            q[1] += w * qy[k];
            q[2] += w * qz[k];
        }
}

static void fine_point_density(const skein_wall_fine *f, double t, double phi, double q[3])
{
    grid_point_density(f->n_rings, f->n_az, f->ring_t, f->qx, f->qy, f->qz, t, phi, q);
}

/* Contiguous node runs of a patch are cut into chunks of this many nodes: the kernel values of a
 * chunk are computed in one vectorised loop, then added in node order. */
#define PATCH_CHUNK 128

/* The windowed stresslet terms of nodes j = 0..len-1 of the arrays (x, q, normal x weight)
 * seen from p: a[j] = window(|p - y_j|) T(p - y_j) : (q_j - c) (n w)_j for lo <= j < hi and
 * dmin < |p - y_j|^2 < rr, else an exact zero (one vector loop: no branch on the mask). */
static inline void windowed_terms(int len, int lo, int hi, const double *x, const double *y,
                                  const double *z, const double *qx, const double *qy,
                                  const double *qz, const double *nx, const double *ny,
                                  const double *nz, const double p[3], const double c[3],
                                  double r1, double rr, double ispan, double pre, double dmin,
                                  double *ax, double *ay, double *az)
{
    const double px = p[0], py = p[1], pz = p[2], cx = c[0], cy = c[1], cz = c[2];
    int j;
#pragma omp simd
    for (j = 0; j < len; j++) {
        double rx = px - x[j], ry = py - y[j], rz = pz - z[j];
        double d2 = fma(rz, rz, fma(ry, ry, rx * rx));
        double in = j >= lo && j < hi && d2 < rr && d2 > dmin;
        double d2s = in ? d2 : 1.0, d = sqrt(d2s), s = (d - r1) * ispan, s4, w, rq, rn, a;
        s = s < 0.0 ? 0.0 : s > 1.0 ? 1.0 : s;
        s4 = (s * s) * (s * s);
        /* pre (1 - the septic smoothstep), Horner in fused form */
        w = fma(-s4, fma(-s, fma(-s, fma(-20.0 * pre, s, 70.0 * pre), 84.0 * pre), 35.0 * pre),
                pre);
        rq = fma(rz, qz[j] - cz, fma(ry, qy[j] - cy, rx * (qx[j] - cx)));
        rn = fma(rz, nz[j], fma(ry, ny[j], rx * nx[j]));
        a = in * (w * rq * rn / (d2s * d2s * d));
        ax[j] = a * rx;
        ay[j] = a * ry;
        az[j] = a * rz;
    }
}

/* u += sign * sum over the nodes of grid gr within r2 of p of
 * window(|p - y|) T(p - y) : (q_y - c) (n w)_y  (the stresslet kernel of skein_stokes.h).
 * Nodes are visited run by run in azimuth order into SKEIN_LANES partial sums
 * (skein_lanes_add), so the sum's order and bits do not depend on the vector width (one
 * serial sum in node order was a chain of dependent additions: ~40% of the patch's time); a
 * node outside the ball (or at p itself) adds an exact zero. */
static void windowed_sum(const skein_wall_grid *gr, const double *qx, const double *qy,
                         const double *qz, const double p[3], const double c[3], double r1,
                         double r2, double sign, double u[3])
{
    int ring[SKEIN_WALL_FINE_MAX_RINGS], m0[SKEIN_WALL_FINE_MAX_RINGS];
    int cnt[SKEIN_WALL_FINE_MAX_RINGS], nrun, k;
    const double pre = -3.0 / (4.0 * SK_PI) * sign, rr = r2 * r2, ispan = 1.0 / (r2 - r1);
    double ax[PATCH_CHUNK], ay[PATCH_CHUNK], az[PATCH_CHUNK];
    double lx[SKEIN_LANES] = {0}, ly[SKEIN_LANES] = {0}, lz[SKEIN_LANES] = {0};
    nrun = skein_wall_ball_runs(gr, p, r2, ring, m0, cnt);
    for (k = 0; k < nrun; k++) {
        int done = 0;
        while (done < cnt[k]) {
            size_t i0;
            int len = skein_wall_run_piece(gr, ring[k], m0[k], cnt[k], done, PATCH_CHUNK, &i0);
            int lo, hi, len8 = skein_wall_pad_piece(gr, len, &i0, &lo);
            hi = lo + len;
            windowed_terms(len8, lo, hi, gr->x + i0, gr->y + i0, gr->z + i0, qx + i0, qy + i0,
                           qz + i0, gr->nwx + i0, gr->nwy + i0, gr->nwz + i0, p, c, r1, rr, ispan,
                           pre, 0.0, ax, ay, az);
            skein_lanes_add(len8, ax, lx);
            skein_lanes_add(len8, ay, ly);
            skein_lanes_add(len8, az, lz);
            done += len;
        }
    }
    u[0] += skein_lanes_total(lx);
    u[1] += skein_lanes_total(ly);
    u[2] += skein_lanes_total(lz);
}

/* The local fine-grid correction at p (subtraction density c): the windowed part of the
 * wall-grid sum is replaced by the same windowed sum on the fine grid. With the wall-grid sum
 * D_h[q - c] + c this gives c + D_h[(1 - w)(q - c)] + D_fine[w (q_fine - c)]: the wall grid
 * only sees an integrand that vanishes within PATCH_INNER h of p. */
static void patch_add(const skein_wall_geom *g, const skein_wall_fine *f, const double *qx,
                      const double *qy, const double *qz, const double p[3], const double c[3],
                      double dist, double u[3])
{
    skein_wall_grid gc, gf;
    const double r1 = SKEIN_WALL_PATCH_INNER * g->spacing;
    double sh = dist / g->spacing - SKEIN_WALL_SHRINK_FROM;
    double r2;
    sh = sh < 0.0 ? 0.0 : sh > 1.0 ? 1.0 : sh;
    r2 = (SKEIN_WALL_PATCH_OUTER - SKEIN_WALL_PATCH_SHRINK * sh) * g->spacing;
    skein_wall_grid_coarse(g, &gc);
    skein_wall_grid_fine(g, f, &gf);
    windowed_sum(&gf, f->qx, f->qy, f->qz, p, c, r1, r2, 1.0, u);
    windowed_sum(&gc, qx, qy, qz, p, c, r1, r2, -1.0, u);
}

/* Near targets in a block: the wall-grid sum with subtraction densities c, then each
 * target's local fine correction. */
static skein_status near_block(const skein_wall_geom *g, const skein_wall_fine *f,
                               const double *qx, const double *qy, const double *qz, size_t m,
                               const double *bx, const double *by, const double *bz,
                               const double *bd, double *cx, double *cy, double *cz, double *vx,
                               double *vy, double *vz)
{
    size_t i;
    skein_status st = block_sum(m, bx, by, bz, g->n, g->x, g->y, g->z, g->nwx, g->nwy, g->nwz,
                                qx, qy, qz, cx, cy, cz, vx, vy, vz);
    for (i = 0; i < m && st == SKEIN_OK; i++) {
        double p[3] = {bx[i], by[i], bz[i]}, c[3] = {cx[i], cy[i], cz[i]};
        double u[3] = {vx[i], vy[i], vz[i]};
        patch_add(g, f, qx, qy, qz, p, c, bd[i], u);
        vx[i] = u[0];
        vy[i] = u[1];
        vz[i] = u[2];
    }
    return st;
}

/* ---- sub-patch of very-near targets (wall_internal.h, SKEIN_WALL_SUB_*) ------------------ */

#define SUB_SIDE (2 * SKEIN_WALL_SUB_MAX_HALF + 1)
/* fine block: the fine rings and azimuths under a sub-patch plus the interpolation stencils */
#define SUB_FB (2 * SKEIN_WALL_SUB_MAX_HALF / SKEIN_WALL_SUB_REFINE + 12)
#define SUB_NP 6 /* Lagrange points per direction of the density interpolation */

typedef struct sub_patch {
    double tc, pc, dt, dp;          /* foot parameters, sub steps */
    int I, J;                       /* half widths in sub nodes */
    double reach;                   /* 1.1 x the window r2 plus a sub cell's half diagonal
                                       (x 1.25): the patch's nodes within it of the centre hold
                                       the window of every target whose foot snaps to the
                                       centre */
    int nimg;                       /* the imaged forces whose known density is kept exact */
    skein_wall_blake bl[SKEIN_WALL_SUB_MAX_IMAGES];
    const skein_wall_image *im[SKEIN_WALL_SUB_MAX_IMAGES];
    double pre;                     /* 1 / (8 pi mu) */
    int fj0, fnr, fm0, fnc;         /* fine block: rings fj0.., azimuths fm0.. (mod n_az) */
    double Q[3][SUB_FB * SUB_FB];   /* q_fine - K_loc on the block, ring-major */
    /* per sub column: cos, sin of its azimuth, first block column of its stencil, weights */
    double cph[SUB_SIDE], sph[SUB_SIDE], lp[SUB_SIDE][SUB_NP];
    int cb[SUB_SIDE];
} sub_patch;

/* One sub ring at parameter t: what the nodes of that ring share. */
typedef struct sub_ring {
    double t, s, x, rho, ax, ar; /* axisymmetric: normal x area element per dt dphi, (x, rho) */
} sub_ring;

static void sub_ring_at(const skein_wall_geom *g, double t, sub_ring *r)
{
    const double a = g->axes[0], b = g->axes[1];
    r->t = t;
    r->s = sqrt((1.0 - t) * (1.0 + t));
    if (g->shape == SKEIN_WALL_SHAPE_REVOLUTION) {
        /* as fine_ring: meridian fraction (1 + t) / 2, df = dt / 2 */
        double x = 0.0, rho = 0.0, dx = 1.0, dr = 0.0, nx, nr, A;
        (void)skein_wall_meridian(g, 0.5 * (1.0 + t), &x, &rho, &dx, &dr);
        skein_wall_meridian_normal(g, dx, dr, &nx, &nr);
        A = 0.5 * rho * skein_hypot(dx, dr);
        r->x = x;
        r->rho = rho;
        r->ax = A * nx;
        r->ar = A * nr;
    } else if (g->axisymmetric) {
        double nxr = t / a, nrr = r->s / b, nn = sqrt(nxr * nxr + nrr * nrr);
        double A = b * sqrt(a * a * r->s * r->s + b * b * t * t);
        r->x = a * t;
        r->rho = b * r->s;
        r->ax = A * nxr / nn;
        r->ar = A * nrr / nn;
    }
}

/* Node of ring r at azimuth (cos, sin): position X, outward normal x area per dt dphi N. */
static void sub_node(const skein_wall_geom *g, const sub_ring *r, double cp, double sp,
                     double X[3], double N[3])
{
    if (g->axisymmetric) {
        X[0] = r->x;
        X[1] = r->rho * cp;
        X[2] = r->rho * sp;
        N[0] = r->ax;
        N[1] = r->ar * cp;
        N[2] = r->ar * sp;
    } else {
        const double a = g->axes[0], b = g->axes[1], c = g->axes[2];
        X[0] = a * r->t;
        X[1] = b * r->s * cp;
        X[2] = c * r->s * sp;
        N[0] = b * c * r->t;
        N[1] = a * c * r->s * cp;
        N[2] = a * b * r->s * sp;
    }
}

/* K_loc at y: the known flat-wall density of the sub-patch's images, each in its own foot
 * window. skein_wall_fine_response (wall_response.c, known_range) windows a cluster of images
 * about its first foot with radii grown by the cluster's spread, so q_fine - K_loc keeps
 * (w_cluster - w_own) k: zero within SKEIN_WALL_KNOWN_INNER h of each foot, where the peak is,
 * and smooth beyond it, so the Lagrange interpolation still sees a smooth function. */
static void sub_known(const sub_patch *sp, double hw, const double y[3], double k[3])
{
    const double r1 = SKEIN_WALL_KNOWN_INNER * hw, r2 = SKEIN_WALL_KNOWN_OUTER * hw;
    int s;
    k[0] = k[1] = k[2] = 0.0;
    for (s = 0; s < sp->nimg; s++) {
        const skein_wall_image *im = sp->im[s];
        double dx = y[0] - im->foot[0], dy = y[1] - im->foot[1], dz = y[2] - im->foot[2];
        double d = sqrt(dx * dx + dy * dy + dz * dz), w, rx, ry, rz, ri, fr, bx, by, bz;
        if (d >= r2)
            continue;
        w = -2.0 * skein_wall_window(d, r1, r2);
        rx = y[0] - im->x[0];
        ry = y[1] - im->x[1];
        rz = y[2] - im->x[2];
        ri = 1.0 / sqrt(rx * rx + ry * ry + rz * rz);
        fr = (im->f[0] * rx + im->f[1] * ry + im->f[2] * rz) * (ri * ri * ri);
        skein_wall_blake_at(&sp->bl[s], y[0], y[1], y[2], &bx, &by, &bz);
        k[0] += w * (sp->pre * (im->f[0] * ri + rx * fr) + bx);
        k[1] += w * (sp->pre * (im->f[1] * ri + ry * fr) + by);
        k[2] += w * (sp->pre * (im->f[2] * ri + rz * fr) + bz);
    }
}

/* The last fine ring at or below t (ascending Gauss-Legendre rings; 0 below the first). */
static int fine_ring_below(const skein_wall_fine *f, double t)
{
    int j = 0;
    while (j + 1 < f->n_rings && f->ring_t[j + 1] <= t)
        j++;
    return j;
}

/* First fine ring of the SUB_NP-point stencil at t. */
static int sub_ring_start(const skein_wall_fine *f, double t)
{
    int j = fine_ring_below(f, t) - (SUB_NP / 2 - 1);
    if (j > f->n_rings - SUB_NP)
        j = f->n_rings - SUB_NP;
    return j < 0 ? 0 : j;
}

/* The density interpolated along sub ring t: R[a][cbk] = sum over the stencil's fine rings
 * of their Lagrange weight x Q at block column cbk (the azimuth interpolation follows). */
static void sub_ring_interp(const sub_patch *sp, const skein_wall_fine *f, double t,
                            double R[3][SUB_FB])
{
    double lt[SUB_NP];
    int j0 = sub_ring_start(f, t), a, c, k;
    lagrange(f->ring_t + j0, SUB_NP, t, lt);
    j0 -= sp->fj0;
    for (k = 0; k < 3; k++)
        for (c = 0; c < sp->fnc; c++) {
            double v = 0.0;
            for (a = 0; a < SUB_NP; a++)
                v += lt[a] * sp->Q[k][(size_t)(j0 + a) * sp->fnc + c];
            R[k][c] = v;
        }
}

/* The SUB_NP-point Lagrange stencil in azimuth at ph (fine spacing dpf): first fine column
 * (absolute, before the mod n_az) and weights. */
static int sub_column_stencil(double ph, double dpf, double l[SUB_NP])
{
    double u = ph / dpf, ab[SUB_NP];
    int m0 = (int)floor(u) - (SUB_NP / 2 - 1), b;
    for (b = 0; b < SUB_NP; b++)
        ab[b] = m0 + b;
    lagrange(ab, SUB_NP, u, l);
    return m0;
}

/* Build the sub-patch around the foot (parameters t, phi). 0 if it does not fit (a pole of
 * the parameters within reach, a grid wider than SKEIN_WALL_SUB_MAX_HALF): the caller then
 * keeps the fine-grid rule. */
static int sub_setup(sub_patch *sp, const skein_wall_geom *g, const skein_wall_fine *f,
                     size_t ni, const skein_wall_image *img, double mu, double t, double phi,
                     double foot[3])
{
    const double hw = g->spacing, hf = hw / SKEIN_WALL_UPSAMPLE;
    const double r2 = SKEIN_WALL_SUB_OUTER * hf, dpf = 2.0 * SK_PI / f->n_az;
    const double hmax = fmin(SKEIN_WALL_KNOWN_HEIGHT, SKEIN_WALL_SUB_IMAGE_HEIGHT) * hw;
    const double rimg = SKEIN_WALL_SUB_IMAGE_RADIUS * hw;
    double rblk;
    const double eps = 1e-6;
    double Xa[3], Xb[3], N[3], mt, mp, e2;
    sub_ring ra, rb;
    int j, i, jb1, mlo, mhi, c;
    size_t s;
    if (f->n_rings < 2 * SUB_NP || !(t > f->ring_t[1] && t < f->ring_t[f->n_rings - 2]))
        return 0;
    j = fine_ring_below(f, t);
    sub_ring_at(g, t, &ra);
    sub_node(g, &ra, skein_cos(phi), skein_sin(phi), foot, N);
    sp->tc = t;
    sp->pc = phi;
    sp->dt = (f->ring_t[j + 1] - f->ring_t[j]) / SKEIN_WALL_SUB_REFINE;
    sp->dp = dpf / SKEIN_WALL_SUB_REFINE;
    /* metric at the foot (central differences), for the half widths */
    sub_ring_at(g, t + eps, &ra);
    sub_ring_at(g, t - eps, &rb);
    sub_node(g, &ra, skein_cos(phi), skein_sin(phi), Xa, N);
    sub_node(g, &rb, skein_cos(phi), skein_sin(phi), Xb, N);
    mt = sqrt((Xa[0] - Xb[0]) * (Xa[0] - Xb[0]) + (Xa[1] - Xb[1]) * (Xa[1] - Xb[1]) +
              (Xa[2] - Xb[2]) * (Xa[2] - Xb[2])) / (2.0 * eps);
    sub_ring_at(g, t, &ra);
    sub_node(g, &ra, skein_cos(phi + eps), skein_sin(phi + eps), Xa, N);
    sub_node(g, &ra, skein_cos(phi - eps), skein_sin(phi - eps), Xb, N);
    mp = sqrt((Xa[0] - Xb[0]) * (Xa[0] - Xb[0]) + (Xa[1] - Xb[1]) * (Xa[1] - Xb[1]) +
              (Xa[2] - Xb[2]) * (Xa[2] - Xb[2])) / (2.0 * eps);
    if (!(mt > 0.0 && mp > 0.0))
        return 0;
    /* the window's trace on a convex wall reaches past r2 from the foot of a target below it
       (by ~r2 d / (2 rho)): 0.1 r2 for that, as the per-target patches had, plus the foot's
       offset from the centre */
    sp->reach = 1.1 * r2 + 0.625 * skein_hypot(mt * sp->dt, mp * sp->dp);
    e2 = 1.3 * r2 / (mt * sp->dt);
    if (!(e2 < SKEIN_WALL_SUB_MAX_HALF - 1))
        return 0;
    sp->I = (int)ceil(e2) + 1;
    e2 = 1.3 * r2 / (mp * sp->dp);
    if (!(e2 < SKEIN_WALL_SUB_MAX_HALF - 1))
        return 0;
    sp->J = (int)ceil(e2) + 1;
    if (sp->J * sp->dp > 0.4 * SK_PI)
        return 0;
    if (!(t - sp->I * sp->dt > f->ring_t[1] && t + sp->I * sp->dt < f->ring_t[f->n_rings - 2]))
        return 0;
    /* the window must vanish before the patch's edge: check the edge nodes */
    for (i = -sp->I; i <= sp->I; i++) {
        int edge = i == -sp->I || i == sp->I;
        sub_ring_at(g, t + i * sp->dt, &ra);
        for (c = -sp->J; c <= sp->J; c += (edge ? 1 : 2 * sp->J)) {
            double ph = phi + c * sp->dp, dd;
            sub_node(g, &ra, skein_cos(ph), skein_sin(ph), Xa, N);
            dd = (Xa[0] - foot[0]) * (Xa[0] - foot[0]) + (Xa[1] - foot[1]) * (Xa[1] - foot[1]) +
                 (Xa[2] - foot[2]) * (Xa[2] - foot[2]);
            if (dd < sp->reach * sp->reach)
                return 0;
        }
    }
    /* fine block under the patch */
    sp->fj0 = sub_ring_start(f, t - sp->I * sp->dt);
    jb1 = sub_ring_start(f, t + sp->I * sp->dt) + SUB_NP - 1;
    sp->fnr = jb1 - sp->fj0 + 1;
    mlo = (int)floor((phi - sp->J * sp->dp) / dpf) - (SUB_NP / 2 - 1);
    mhi = (int)floor((phi + sp->J * sp->dp) / dpf) + SUB_NP / 2;
    sp->fm0 = mlo;
    sp->fnc = mhi - mlo + 1;
    if (sp->fnr > SUB_FB || sp->fnc > SUB_FB || sp->fnc >= f->n_az)
        return 0;
    /* the imaged forces near the foot whose known density the fine grid carries */
    sp->pre = 1.0 / (8.0 * SK_PI * mu);
    sp->nimg = 0;
    for (s = 0; s < ni; s++) {
        const skein_wall_image *im = &img[s];
        double dx = im->foot[0] - foot[0], dy = im->foot[1] - foot[1], dz = im->foot[2] - foot[2];
        if (im->h >= hmax || dx * dx + dy * dy + dz * dz >= rimg * rimg)
            continue;
        /* more peaks than fit would be interpolated across: keep the fine-grid rule instead */
        if (sp->nimg == SKEIN_WALL_SUB_MAX_IMAGES)
            return 0;
        sp->im[sp->nimg] = im;
        skein_wall_blake_init(im, mu, &sp->bl[sp->nimg]);
        sp->nimg++;
    }
    /* Q = q_fine - K_loc on the block; K_loc only where a stencil of a sub node inside the
       ball reaches (within SUB_NP / 2 local fine steps of it; Q elsewhere is never used) */
    rblk = r2 + SKEIN_WALL_SUB_BLEND * hf + (SUB_NP / 2 + 0.5) * SKEIN_WALL_SUB_REFINE * fmax(mt * sp->dt, mp * sp->dp);
    for (i = 0; i < sp->fnr; i++)
        for (c = 0; c < sp->fnc; c++) {
            int m = ((mlo + c) % f->n_az + f->n_az) % f->n_az;
            size_t n = (size_t)(sp->fj0 + i) * f->n_az + (size_t)m, b = (size_t)i * sp->fnc + c;
            double y[3] = {f->x[n], f->y[n], f->z[n]}, kk[3] = {0.0, 0.0, 0.0};
            double dx = y[0] - foot[0], dy = y[1] - foot[1], dz = y[2] - foot[2];
            if (sp->nimg > 0 && dx * dx + dy * dy + dz * dz < rblk * rblk)
                sub_known(sp, hw, y, kk);
            sp->Q[0][b] = f->qx[n] - kk[0];
            sp->Q[1][b] = f->qy[n] - kk[1];
            sp->Q[2][b] = f->qz[n] - kk[2];
        }
    /* the sub columns: azimuth, stencil, weights */
    for (c = -sp->J; c <= sp->J; c++) {
        const double ph = phi + c * sp->dp;
        sp->cb[c + sp->J] = sub_column_stencil(ph, dpf, sp->lp[c + sp->J]) - mlo;
        sp->cph[c + sp->J] = skein_cos(ph);
        sp->sph[c + sp->J] = skein_sin(ph);
    }
    return 1;
}

/* Density of the sub-patch at y from the ring values R (azimuth stencil: weights l from block
 * column c0), plus K_loc at y. */
static void sub_density(const sub_patch *sp, double hw, const double R[3][SUB_FB],
                        const double l[SUB_NP], int c0, const double y[3], double q[3])
{
    int b, k;
    sub_known(sp, hw, y, q);
    for (k = 0; k < 3; k++)
        for (b = 0; b < SUB_NP; b++)
            q[k] += l[b] * R[k][c0 + b];
}

/* The density of the sub-patch at a target's foot y (parameters t, phi within a sub cell of
 * the centre). */
static void sub_foot_density(const sub_patch *sp, const skein_wall_geom *g,
                             const skein_wall_fine *f, double t, double phi, const double y[3],
                             double q[3])
{
    double R[3][SUB_FB], l[SUB_NP];
    int c0;
    /* phi on the centre's branch, so the stencil lies in the block */
    phi += 2.0 * SK_PI * floor((sp->pc - phi) / (2.0 * SK_PI) + 0.5);
    c0 = sub_column_stencil(phi, 2.0 * SK_PI / f->n_az, l) - sp->fm0;
    sub_ring_interp(sp, f, t, R);
    sub_density(sp, g->spacing, (const double(*)[SUB_FB])R, l, c0, y, q);
}

/* The sub nodes within reach of the patch's centre (every window of a target whose foot snaps
 * to the centre lies inside), made once per patch and shared by the targets
 * that snap to it: position, outward normal x area weight, density q_s. */
typedef struct sub_nodes {
    int n;
#define SUB_NN SKEIN_WALL_SUB_MAX_NODES
    double x[SUB_NN], y[SUB_NN], z[SUB_NN], nx[SUB_NN], ny[SUB_NN], nz[SUB_NN];
    double qx[SUB_NN], qy[SUB_NN], qz[SUB_NN];
#undef SUB_NN
} sub_nodes;

/* 0 if more than SKEIN_WALL_SUB_MAX_NODES nodes are within reach (the caller keeps the
 * fine-grid rule). */
static int sub_gather(const sub_patch *sp, const skein_wall_geom *g, const skein_wall_fine *f,
                      const double foot[3], sub_nodes *nd)
{
    const double r2 = sp->reach, wdt = sp->dt * sp->dp;
    double R[3][SUB_FB];
    int i, j, n = 0;
    for (i = -sp->I; i <= sp->I; i++) {
        sub_ring ring;
        int rin = 0;
        sub_ring_at(g, sp->tc + i * sp->dt, &ring);
        for (j = 0; j <= 2 * sp->J; j++) {
            double X[3], N[3], q[3];
            sub_node(g, &ring, sp->cph[j], sp->sph[j], X, N);
            if ((X[0] - foot[0]) * (X[0] - foot[0]) + (X[1] - foot[1]) * (X[1] - foot[1]) +
                    (X[2] - foot[2]) * (X[2] - foot[2]) >= r2 * r2)
                continue;
            if (n == SKEIN_WALL_SUB_MAX_NODES)
                return 0;
            if (!rin) { /* the ring's density only where the ring reaches the ball */
                sub_ring_interp(sp, f, ring.t, R);
                rin = 1;
            }
            sub_density(sp, g->spacing, (const double(*)[SUB_FB])R, sp->lp[j], sp->cb[j], X, q);
            nd->x[n] = X[0];
            nd->y[n] = X[1];
            nd->z[n] = X[2];
            nd->nx[n] = wdt * N[0];
            nd->ny[n] = wdt * N[1];
            nd->nz[n] = wdt * N[2];
            nd->qx[n] = q[0];
            nd->qy[n] = q[1];
            nd->qz[n] = q[2];
            n++;
        }
    }
    nd->n = n;
    /* pad to whole lane blocks with far nodes (masked by index in sub_sum) */
    for (i = n; i < SKEIN_WALL_SUB_MAX_NODES && i % SKEIN_LANES; i++) {
        nd->x[i] = nd->y[i] = nd->z[i] = 0.0;
        nd->nx[i] = nd->ny[i] = nd->nz[i] = nd->qx[i] = nd->qy[i] = nd->qz[i] = 0.0;
    }
    return 1;
}

/* u[k] += sum over the sub nodes of w_s(|p_k - y|) T(p_k - y) : (q_s(y) - c) (n w)_y
 * - the same windowed sum on the fine grid, for ns points p_k (the sub-patch correction).
 * Lane sums (skein_lanes_add), as windowed_sum. */
static void sub_correct(const sub_nodes *nd, const skein_wall_geom *g, const skein_wall_fine *f,
                        int ns, const double *px, const double *py, const double *pz,
                        const double c[3], double (*u)[3])
{
    const double hf = g->spacing / SKEIN_WALL_UPSAMPLE;
    const double r1 = SKEIN_WALL_SUB_INNER * hf, r2 = SKEIN_WALL_SUB_OUTER * hf;
    const double rr = r2 * r2, ispan = 1.0 / (r2 - r1), pre = -3.0 / (4.0 * SK_PI);
    /* a node at the foot itself (the sample at the foot): left out by distance (its bounded
       limit term is O(hs^2)) */
    const double dmin = 1e-12 * hf * hf;
    const int n8 = (nd->n + SKEIN_LANES - 1) / SKEIN_LANES * SKEIN_LANES;
    skein_wall_grid gf;
    int k;
    for (k = 0; k < ns; k++) {
        const double p[3] = {px[k], py[k], pz[k]};
        double lx[SKEIN_LANES] = {0}, ly[SKEIN_LANES] = {0}, lz[SKEIN_LANES] = {0};
        int j0;
        for (j0 = 0; j0 < n8; j0 += PATCH_CHUNK) {
            double ax[PATCH_CHUNK], ay[PATCH_CHUNK], az[PATCH_CHUNK];
            int len = n8 - j0 < PATCH_CHUNK ? n8 - j0 : PATCH_CHUNK;
            windowed_terms(len, 0, nd->n - j0, nd->x + j0, nd->y + j0, nd->z + j0, nd->qx + j0,
                           nd->qy + j0, nd->qz + j0, nd->nx + j0, nd->ny + j0, nd->nz + j0, p, c,
                           r1, rr, ispan, pre, dmin, ax, ay, az);
            skein_lanes_add(len, ax, lx);
            skein_lanes_add(len, ay, ly);
            skein_lanes_add(len, az, lz);
        }
        u[k][0] += skein_lanes_total(lx);
        u[k][1] += skein_lanes_total(ly);
        u[k][2] += skein_lanes_total(lz);
    }
    skein_wall_grid_fine(g, f, &gf);
    for (k = 0; k < ns; k++) {
        double p[3] = {px[k], py[k], pz[k]};
        windowed_sum(&gf, f->qx, f->qy, f->qz, p, c, r1, r2, -1.0, u[k]);
    }
}

/* The sub-patch a worker made last, keyed by its centre: the foot snapped to the sub grid's
 * lattice (fine ring kj + kt sub steps, azimuth kp sub steps), so the patch is a function of
 * the lattice point alone and every target snapping to it (the base nodes of a fiber) shares
 * it, with the same bits whichever worker makes it. */
typedef struct sub_cache {
    int valid, ok, kj, kt, kp;
    double foot[3];
    sub_patch sp;
    sub_nodes nd;
} sub_cache;

/* The cache's patch for a foot at (t, phi); 0 if none fits. */
static int sub_lookup(sub_cache *sc, const skein_wall_geom *g, const skein_wall_fine *f,
                      size_t ni, const skein_wall_image *img, double mu, double t, double phi)
{
    const int naz = f->n_az * SKEIN_WALL_SUB_REFINE;
    const double dp = 2.0 * SK_PI / naz;
    double dt;
    int j, kt, kp;
    if (f->n_rings < 2)
        return 0;
    j = fine_ring_below(f, t);
    if (j + 1 >= f->n_rings)
        return 0;
    dt = (f->ring_t[j + 1] - f->ring_t[j]) / SKEIN_WALL_SUB_REFINE;
    kt = (int)floor((t - f->ring_t[j]) / dt + 0.5);
    if (kt < 0)
        kt = 0;
    if (kt >= SKEIN_WALL_SUB_REFINE) {
        j++;
        kt = 0;
    }
    kp = (int)floor(phi / dp + 0.5) % naz;
    kp += kp < 0 ? naz : 0;
    if (sc->valid && sc->kj == j && sc->kt == kt && sc->kp == kp)
        return sc->ok;
    sc->valid = 1;
    sc->kj = j;
    sc->kt = kt;
    sc->kp = kp;
    dt = j + 1 < f->n_rings ? (f->ring_t[j + 1] - f->ring_t[j]) / SKEIN_WALL_SUB_REFINE : 0.0;
    sc->ok = j + 1 < f->n_rings &&
             sub_setup(&sc->sp, g, f, ni, img, mu, f->ring_t[j] + kt * dt, kp * dp, sc->foot) &&
             sub_gather(&sc->sp, g, f, sc->foot, &sc->nd);
    return sc->ok;
}

/* A target closer than SKEIN_WALL_SUB_BLEND fine spacings, through its sub-patch: deeper than
 * two sub spacings hs, the near-target value (subtraction density: the sub-patch's at the foot)
 * plus the sub-patch correction weighted from 1 at two fine spacings to 0 at SUB_BLEND; closer,
 * the degree-4 interpolation along the normal through the interior limit at the foot and
 * corrected sums at 2..5 hs. *done = 0 when no sub-patch fits (nothing added). */
static skein_status very_near_sub(const skein_wall_geom *g, const skein_wall_fine *f,
                                  sub_cache *sc, size_t ni, const skein_wall_image *img,
                                  double mu, const double *qx, const double *qy,
                                  const double *qz, const double foot[3], const double nrm[3],
                                  double d, double t, double phi, double u[3], int *done)
{
    const double hf = g->spacing / SKEIN_WALL_UPSAMPLE, hs = hf / SKEIN_WALL_SUB_REFINE;
    double px[5], py[5], pz[5], cx[5], cy[5], cz[5], vx[5], vy[5], vz[5], dk[5], q0[3];
    double corr[5][3];
    int k, i, ns;
    skein_status st;
    *done = 0;
    if (!sub_lookup(sc, g, f, ni, img, mu, t, phi))
        return SKEIN_OK;
    sub_foot_density(&sc->sp, g, f, t, phi, foot, q0);
    ns = d < 2.0 * hs ? 5 : 1;
    for (k = 0; k < ns; k++) {
        dk[k] = ns == 1 ? d : k == 0 ? 0.0 : (k + 1.0) * hs;
        px[k] = foot[0] - dk[k] * nrm[0];
        py[k] = foot[1] - dk[k] * nrm[1];
        pz[k] = foot[2] - dk[k] * nrm[2];
        cx[k] = q0[0];
        cy[k] = q0[1];
        cz[k] = q0[2];
        corr[k][0] = corr[k][1] = corr[k][2] = 0.0;
    }
    st = near_block(g, f, qx, qy, qz, (size_t)ns, px, py, pz, dk, cx, cy, cz, vx, vy, vz);
    if (st != SKEIN_OK)
        return st;
    sub_correct(&sc->nd, g, f, ns, px, py, pz, q0, corr);
    if (ns == 1) {
        double b = skein_wall_window(d, 2.0 * hf, SKEIN_WALL_SUB_BLEND * hf);
        u[0] += vx[0] + b * corr[0][0];
        u[1] += vy[0] + b * corr[0][1];
        u[2] += vz[0] + b * corr[0][2];
    } else
        for (k = 0; k < 5; k++) {
            double l = 1.0;
            for (i = 0; i < 5; i++)
                if (i != k)
                    l *= (d - dk[i]) / (dk[k] - dk[i]);
            u[0] += l * (vx[k] + corr[k][0]);
            u[1] += l * (vy[k] + corr[k][1]);
            u[2] += l * (vz[k] + corr[k][2]);
        }
    *done = 1;
    return SKEIN_OK;
}

/* A target at distance d below two fine spacings: the interior limit at the foot
 * (q(foot) + the weakly singular surface sum of D[q - q(foot)]) and sums at 2..5 fine
 * spacings along the inward normal (each with its local fine correction), interpolated at d
 * by the degree-4 polynomial. */
static skein_status very_near_one(const skein_wall_geom *g, const skein_wall_fine *f,
                                  const double *qx, const double *qy, const double *qz,
                                  const double foot[3], const double nrm[3], double d,
                                  double t, double phi, double u[3])
{
    const double hf = f->spacing / SKEIN_WALL_UPSAMPLE;
    double px[5], py[5], pz[5], cx[5], cy[5], cz[5], vx[5], vy[5], vz[5], dk[5], q0[3];
    int k, i;
    skein_status st;
    fine_point_density(f, t, phi, q0);
    for (k = 0; k < 5; k++) {
        double p[3];
        dk[k] = k == 0 ? 0.0 : (k + 1.0) * hf;
        px[k] = p[0] = foot[0] - dk[k] * nrm[0];
        py[k] = p[1] = foot[1] - dk[k] * nrm[1];
        pz[k] = p[2] = foot[2] - dk[k] * nrm[2];
        if (k == 0) {
            cx[k] = q0[0];
            cy[k] = q0[1];
            cz[k] = q0[2];
        } else {
            size_t j = grid_nearest(g->axisymmetric, f->n_rings, f->n_az, f->n, f->ring_x,
                                    f->ring_rho, f->x, f->y, f->z, p);
            cx[k] = f->qx[j];
            cy[k] = f->qy[j];
            cz[k] = f->qz[j];
        }
    }
    st = near_block(g, f, qx, qy, qz, 5, px, py, pz, dk, cx, cy, cz, vx, vy, vz);
    for (k = 0; k < 5; k++) {
        double l = 1.0;
        for (i = 0; i < 5; i++)
            if (i != k)
                l *= (d - dk[i]) / (dk[k] - dk[i]);
        u[0] += l * vx[k];
        u[1] += l * vy[k];
        u[2] += l * vz[k];
    }
    return st;
}

/* Targets [b, e) in blocks: far ones (>= SKEIN_WALL_NEAR_SPACINGS h) on the wall grid alone,
 * near ones on the wall grid plus their local fine correction, very near ones (< 2 fine
 * spacings) by very_near_one. Each target's result depends only on its own position, so the
 * output is the same for any thread count. */
static void near_range(void *ctx, size_t b, size_t e, int worker)
{
    near_ctx *c = (near_ctx *)ctx;
    const skein_wall_geom *g = c->g;
    const skein_wall_fine *f = c->f;
    const double lim = SKEIN_WALL_PATCH_HEIGHT * g->spacing;
    const double vlim = 2.0 * g->spacing / SKEIN_WALL_UPSAMPLE;
    const double vsub = SKEIN_WALL_SUB_BLEND * g->spacing / SKEIN_WALL_UPSAMPLE;
    double bx[2][NEAR_BLOCK], by[2][NEAR_BLOCK], bz[2][NEAR_BLOCK];
    double cx[2][NEAR_BLOCK], cy[2][NEAR_BLOCK], cz[2][NEAR_BLOCK];
    double vx[NEAR_BLOCK], vy[NEAR_BLOCK], vz[NEAR_BLOCK], bd[NEAR_BLOCK];
    size_t idx[2][NEAR_BLOCK], i0, i;
    sub_cache sc;
    sc.valid = 0;
    for (i0 = b; i0 < e; i0 += NEAR_BLOCK) {
        size_t m = e - i0 < NEAR_BLOCK ? e - i0 : NEAR_BLOCK, cnt[2] = {0, 0};
        int s;
        for (i = 0; i < m; i++) {
            double p[3] = {c->tx[i0 + i], c->ty[i0 + i], c->tz[i0 + i]}, foot[3], nrm[3], d;
            double tp, php, u[3] = {0.0, 0.0, 0.0};
            int fine, done = 0;
            size_t k, slot;
            skein_status st = skein_wall_foot_param(g, p, foot, nrm, &d, &tp, &php);
            if (st == SKEIN_OK && d < vsub)
                st = very_near_sub(g, f, &sc, c->ni, c->img, c->mu, c->qx, c->qy, c->qz, foot,
                                   nrm, d, tp, php, u, &done);
            if (st == SKEIN_OK && !done && d < vlim) {
                st = very_near_one(g, f, c->qx, c->qy, c->qz, foot, nrm, d, tp, php, u);
                done = 1;
            }
            if (st != SKEIN_OK) {
                c->st[worker] = st;
                return;
            }
            if (done) {
                c->ux[i0 + i] += u[0];
                c->uy[i0 + i] += u[1];
                c->uz[i0 + i] += u[2];
                continue;
            }
            fine = d < lim;
            slot = cnt[fine]++;
            idx[fine][slot] = i0 + i;
            bx[fine][slot] = p[0];
            by[fine][slot] = p[1];
            bz[fine][slot] = p[2];
            if (fine) {
                bd[slot] = d;
                k = grid_nearest(g->axisymmetric, f->n_rings, f->n_az, f->n, f->ring_x,
                                 f->ring_rho, f->x, f->y, f->z, p);
                cx[1][slot] = f->qx[k];
                cy[1][slot] = f->qy[k];
                cz[1][slot] = f->qz[k];
            } else {
                k = grid_nearest(g->axisymmetric, g->n_rings, g->n_az, g->n, g->ring_x,
                                 g->ring_rho, g->x, g->y, g->z, p);
                cx[0][slot] = c->qx[k];
                cy[0][slot] = c->qy[k];
                cz[0][slot] = c->qz[k];
            }
        }
        for (s = 0; s < 2; s++) {
            skein_status st;
            if (cnt[s] == 0)
                continue;
            /* nested inside parallel_for: the kernel runs serially on this worker */
            if (s)
                st = near_block(g, f, c->qx, c->qy, c->qz, cnt[s], bx[s], by[s], bz[s], bd,
                                cx[s], cy[s], cz[s], vx, vy, vz);
            else
                st = block_sum(cnt[s], bx[s], by[s], bz[s], g->n, g->x, g->y, g->z, g->nwx,
                               g->nwy, g->nwz, c->qx, c->qy, c->qz, cx[s], cy[s], cz[s], vx,
                               vy, vz);
            if (st != SKEIN_OK) {
                c->st[worker] = st;
                return;
            }
            for (i = 0; i < cnt[s]; i++) {
                c->ux[idx[s][i]] += vx[i];
                c->uy[idx[s][i]] += vy[i];
                c->uz[idx[s][i]] += vz[i];
            }
        }
    }
}

/* Wall grid only: D[q - q_c] + q_c with q_c the density interpolated at each target's foot
 * (the singularity subtraction: D[1] = 1 inside), summed straight into u. Exact in the
 * continuum for any constant q_c, but on the grid the result moves by (1 - D_h[1]) dq_c, which
 * is O(1) within a spacing of the wall: q_c must be continuous in the target's position. The
 * density at the nearest node (used before) jumped whenever a fiber node near the wall changed
 * its nearest wall node, a jump of the right-hand side that stalled the time-error controller
 * at dt_min (docs/fibers.md, time control). */
static void plain_range(void *ctx, size_t b, size_t e, int worker)
{
    near_ctx *c = (near_ctx *)ctx;
    const skein_wall_geom *g = c->g;
    double cx[NEAR_BLOCK], cy[NEAR_BLOCK], cz[NEAR_BLOCK];
    size_t i0, i;
    for (i0 = b; i0 < e; i0 += NEAR_BLOCK) {
        size_t m = e - i0 < NEAR_BLOCK ? e - i0 : NEAR_BLOCK;
        skein_status st;
        for (i = 0; i < m; i++) {
            double p[3] = {c->tx[i0 + i], c->ty[i0 + i], c->tz[i0 + i]}, foot[3], nrm[3], d, t, ph, q[3];
            st = skein_wall_foot_param(g, p, foot, nrm, &d, &t, &ph);
            if (st != SKEIN_OK) {
                c->st[worker] = st;
                return;
            }
            grid_point_density(g->n_rings, g->n_az, g->ring_t, c->qx, c->qy, c->qz, t, ph, q);
            cx[i] = q[0];
            cy[i] = q[1];
            cz[i] = q[2];
        }
        if (c->rings) {
            c->pairs[worker] += skein_wall_rings_sum(g, c->rings, m, c->tx + i0, c->ty + i0,
                                                     c->tz + i0, cx, cy, cz, c->ux + i0,
                                                     c->uy + i0, c->uz + i0);
            st = SKEIN_OK;
        } else /* nested inside parallel_for: runs serially on this worker */
            st = skein_stresslet_sum(m, c->tx + i0, c->ty + i0, c->tz + i0, g->n, g->x, g->y,
                                     g->z, c->qx, c->qy, c->qz, g->nwx, g->nwy, g->nwz, cx, cy,
                                     cz, c->ux + i0, c->uy + i0, c->uz + i0);
        if (st != SKEIN_OK) {
            c->st[worker] = st;
            return;
        }
        for (i = 0; i < m; i++) {
            c->ux[i0 + i] += cx[i];
            c->uy[i0 + i] += cy[i];
            c->uz[i0 + i] += cz[i];
        }
    }
}

/* Both public entries: check, fill the context, run over the targets in parallel. */
static skein_status run_targets(const skein_wall_geom *g, const skein_wall_fine *f,
                                const skein_wall_rings *rings, double *pairs_out, size_t ni,
                                const skein_wall_image *img, double mu,
                                const double *qx, const double *qy, const double *qz,
                                size_t nt, const double *tx, const double *ty,
                                const double *tz, double *ux, double *uy, double *uz)
{
    static const near_ctx zero;
    near_ctx c = zero;
    skein_status st;
    int w;
    if (nt == 0)
        return SKEIN_OK;
    if (!g || !qx || !qy || !qz || !tx || !ty || !tz || !ux || !uy || !uz)
        return SKEIN_ERR_ARG;
    if (g->n == 0)
        return SKEIN_OK;
    c.g = g;
    c.f = f;
    c.ni = ni;
    c.img = img;
    c.mu = mu;
    c.qx = qx; c.qy = qy; c.qz = qz;
    c.tx = tx; c.ty = ty; c.tz = tz;
    c.ux = ux; c.uy = uy; c.uz = uz;
    c.rings = f ? NULL : rings;
    skein_port_trace(f ? "wall_velocity_near" : "wall_velocity", 1);
    st = skein_port_parallel_gather(nt, f ? near_range : plain_range, &c, SKEIN_PORT_OUT_ST(c.st, {ux, sizeof *ux}, {uy, sizeof *uy}, {uz, sizeof *uz}));
    if (!f) { /* the stresslet pairs of the plain pass (it runs them nested, unreported) */
        double pairs = 0.0;
        for (w = 0; w < SKEIN_MAX_THREADS; w++)
            pairs += c.pairs[w];
        if (pairs_out)
            *pairs_out = pairs;
        skein_port_trace_work("wall_velocity", c.rings ? pairs : (double)nt * (double)g->n);
    }
    skein_port_trace(f ? "wall_velocity_near" : "wall_velocity", 0);
    if (st != SKEIN_OK)
        return st;
    for (w = 0; w < SKEIN_MAX_THREADS; w++)
        if (c.st[w] != SKEIN_OK)
            return c.st[w];
    return SKEIN_OK;
}

skein_status skein_wall_velocity(const skein_wall_geom *g, const double *qx, const double *qy,
                                 const double *qz, size_t nt, const double *tx,
                                 const double *ty, const double *tz, double *ux, double *uy,
                                 double *uz)
{
    return run_targets(g, NULL, NULL, NULL, 0, NULL, 1.0, qx, qy, qz, nt, tx, ty, tz, ux, uy, uz);
}

skein_status skein_wall_velocity_rings(const skein_wall_geom *g, skein_wall_rings *r,
                                       const double *qx, const double *qy, const double *qz,
                                       size_t nt, const double *tx, const double *ty,
                                       const double *tz, double *ux, double *uy, double *uz)
{
    if (!r || r->levels == 0 || nt == 0)
        return skein_wall_velocity(g, qx, qy, qz, nt, tx, ty, tz, ux, uy, uz);
    if (!g || !qx || !qy || !qz)
        return SKEIN_ERR_ARG;
    if (!g->axisymmetric || r->n_az[0] != g->n_az || r->n_rings != g->n_rings ||
        r->area != g->area)
        return SKEIN_ERR_STATE; /* set up for another grid */
    skein_wall_rings_filter(g, r, qx, qy, qz);
    return run_targets(g, NULL, r, &r->pairs, 0, NULL, 1.0, qx, qy, qz, nt, tx, ty, tz, ux, uy, uz);
}

skein_status skein_wall_velocity_near(const skein_wall_geom *g, const skein_wall_fine *f,
                                      const double *qx, const double *qy, const double *qz,
                                      size_t nt, const double *tx, const double *ty,
                                      const double *tz, double *ux, double *uy, double *uz)
{
    return skein_wall_velocity_near_images(g, f, 0, NULL, 1.0, qx, qy, qz, nt, tx, ty, tz, ux,
                                           uy, uz);
}

skein_status skein_wall_velocity_near_images(const skein_wall_geom *g,
                                             const skein_wall_fine *f, size_t ni,
                                             const skein_wall_image *img, double mu,
                                             const double *qx, const double *qy,
                                             const double *qz, size_t nt, const double *tx,
                                             const double *ty, const double *tz, double *ux,
                                             double *uy, double *uz)
{
    if (nt > 0 && (!g || !f || (ni > 0 && !img) || !(mu > 0.0)))
        return SKEIN_ERR_ARG;
    if (nt > 0 && f->n_rings != SKEIN_WALL_UPSAMPLE * g->n_rings)
        return SKEIN_ERR_STATE;
    return run_targets(g, f, NULL, NULL, ni, img, mu, qx, qy, qz, nt, tx, ty, tz, ux, uy, uz);
}
