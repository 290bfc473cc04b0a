/* wall_internal.h: helpers shared by the near-wall files of core/wall (not public API).
 * Local patches: the near-wall corrections touch only the wall nodes inside a ball around a
 * target or a source's foot point, weighted by a smooth window, so their cost does not grow
 * with the size of the wall grid (docs/validation.md, near-wall section). */
#ifndef SKEIN_WALL_INTERNAL_H
#define SKEIN_WALL_INTERNAL_H

#include <stddef.h>
#include <math.h>
#include "skein_wall.h"

/* Window radii in wall spacings h: weight 1 inside PATCH_INNER h, smooth (C3 polynomial) fall to
 * 0 at PATCH_OUTER h. The inner radius is the distance beyond which the plain wall-grid sum
 * is already accurate (SKEIN_WALL_NEAR_SPACINGS); the fall takes 3 h so that the windowed
 * remainder is smooth on the wall grid's own scale. Shorter falls were measured and not
 * taken (bench_wall_near, demo bed vs 6272 nodes, 578 / 1152 / 2450 nodes; the outer radius
 * also ends the known density's window): fall 3 h 1.84e-3 6.39e-4 4.07e-4; 2 h 1.89e-3
 * 6.37e-4 4.15e-4 (patches 0.73x the area) but test_wall_near's no slip at 0.995 R, 2000
 * nodes, 1.9e-4 -> 7.4e-4 and the egg 3.7e-4 -> 1.3e-3 (over its 1e-3 bar); 1.5 h 2.04e-3
 * 1.14e-3 9.0e-4; inner 3 h, outer 5 h 2.03e-3 7.9e-4 6.0e-4. */
#ifndef SKEIN_WALL_PATCH_INNER
#define SKEIN_WALL_PATCH_INNER ((double)SKEIN_WALL_NEAR_SPACINGS)
#endif
#ifndef SKEIN_WALL_PATCH_OUTER
#define SKEIN_WALL_PATCH_OUTER (SKEIN_WALL_PATCH_INNER + 3.0)
#endif
/* Targets below PATCH_HEIGHT h from the wall get the local fine-grid correction. Measured
 * lower (issue 13, sixth step; bench_wall_near demo bed vs 6272 nodes, test_wall_near): 3 h
 * leaves N15 unchanged but N8 (20 targets around the force at the fiber gap) goes 4.5e-4 ->
 * 8.1e-4; 2 h (the only one that pays on the cost bench, whose nodes are all below 2.9 h)
 * also N15 6.34e-4 -> 6.74e-4 at 1152 nodes: not taken. */
#ifndef SKEIN_WALL_PATCH_HEIGHT
#define SKEIN_WALL_PATCH_HEIGHT ((double)SKEIN_WALL_NEAR_SPACINGS)
#endif
/* The patch's outer radius shrinks by PATCH_SHRINK h as the target's height goes from
 * SHRINK_FROM to SHRINK_FROM + 1 h (continuous in the height). Measured (sixth step): 1 h
 * from 1 h: N15 unchanged at 578 / 1152 / 2450 nodes, N8 4.5e-4 -> 4.6e-4, about 9% of the
 * patch time, inside the run-to-run noise of the loaded machine: not taken; 1.5 h from
 * 0.5 h: N15 1.06e-3 at 1152 nodes: no. */
#ifndef SKEIN_WALL_PATCH_SHRINK
#define SKEIN_WALL_PATCH_SHRINK 0.0
#endif
#ifndef SKEIN_WALL_SHRINK_FROM
#define SKEIN_WALL_SHRINK_FROM 1.0
#endif

/* Window of the known flat-wall density around a foot point: 1 within 1 h (the peak of a
 * force at height d < h sits there), falling to 0 at PATCH_OUTER - 1 (6) h so that the windowed
 * remainder is smooth on the wall grid. Measured on the demo bed at 1152 nodes (bench_wall_near,
 * fiber nodes vs a 6272-node wall, exp(-1/s) window): fall over 4..7 h 1.7e-3, 4..10 h 7.1e-4,
 * 1..7 h 5.9e-4; with the polynomial window of wall_patch.c, 1..7 h 5.3e-4. With the known
 * density below 2 h only (KNOWN_HEIGHT), at 578 / 1152 / 2450 nodes: 1..7 h 1.84e-3 6.39e-4
 * 4.07e-4, 1..6 h 1.84e-3 6.34e-4 4.08e-4 (0.73x the fine nodes per foot; test_wall_near:
 * every check inside its bound, the force at the fiber gap radial 7.3e-6 -> 1.2e-5, tangential
 * 2.10e-4 -> 2.25e-4), 1..5 h 7.9e-4 at 1152 (not taken). */
#ifndef SKEIN_WALL_KNOWN_INNER
#define SKEIN_WALL_KNOWN_INNER 1.0
#endif
#ifndef SKEIN_WALL_KNOWN_OUTER
#define SKEIN_WALL_KNOWN_OUTER (SKEIN_WALL_PATCH_OUTER - 1.0)
#endif

/* Images share one known-density window when their feet lie within KNOWN_CLUSTER h of the
 * first one's (consecutive images, at most KNOWN_CLUSTER_MAX, wall_response.c): the nodes of
 * a fiber near the wall have nearly one foot, so the window (a square root and a polynomial
 * per node and image, a quarter of the loop) and its runs are made once per cluster. The
 * cluster's window is centred on the first foot c with both radii grown by the spread
 * max |foot - c|, so every image's own 1 h disk (its density peak) stays in the flat part.
 * Measured (issue 13, sixth step): N15 and every test_wall_near number unchanged to the
 * printed digits, the response 0.135 s -> 0.104 s per GMRES iteration on the cost bench. */
#ifndef SKEIN_WALL_KNOWN_CLUSTER
#define SKEIN_WALL_KNOWN_CLUSTER 0.5
#endif
#ifndef SKEIN_WALL_KNOWN_CLUSTER_MAX
#define SKEIN_WALL_KNOWN_CLUSTER_MAX 32 /* the cluster's Blake constants live on the stack */
#endif
#if SKEIN_WALL_KNOWN_CLUSTER_MAX < 1 || SKEIN_WALL_KNOWN_CLUSTER_MAX > 256
#error "skein: SKEIN_WALL_KNOWN_CLUSTER_MAX must be in 1..256"
#endif

/* Which imaged forces also keep their known flat-wall density (K above): those below
 * KNOWN_HEIGHT h. A higher force's density peak is wider than the wall spacing, so the wall
 * grid's spectral interpolation carries most of it. Measured (bench_wall_near, demo bed at
 * 1152 nodes vs 6272): every imaged force 5.25e-4, below 2 h 6.39e-4, below 1 h 1.67e-3;
 * below 2 h the response costs ~0.6x (the known density was its largest part). */
#ifndef SKEIN_WALL_KNOWN_HEIGHT
#define SKEIN_WALL_KNOWN_HEIGHT 2.0
#endif

/* Which point forces carry a Blake image: weight 1 for a height below IMAGE_FULL h above the
 * wall, 0 above IMAGE_NONE h, the C3 window between (skein_wall_images scales the imaged
 * force by it). The split u = S f + w B f + D[q], wall data -(S f + w B f), is exact for any
 * w, so the weight only decides which part the wall grid must resolve; being smooth in the
 * height, it keeps the flow smooth in time as nodes move (a hard cut at 4 h made it jump).
 * Measured (bench_wall_near, demo bed at 1152 nodes vs 6272): hard cut at 4 h 5.33e-4;
 * weight 2..4 h 5.25e-4; weight 1..2 h 3.0e-3 (2.1e-3 at 2450 nodes: a force 1-2 h from the
 * wall still puts data on it that the wall grid does not resolve to 1e-3). */
#ifndef SKEIN_WALL_IMAGE_FULL
#define SKEIN_WALL_IMAGE_FULL (0.5 * SKEIN_WALL_NEAR_SPACINGS)
#endif
#ifndef SKEIN_WALL_IMAGE_NONE
#define SKEIN_WALL_IMAGE_NONE ((double)SKEIN_WALL_NEAR_SPACINGS)
#endif

/* Sub-patch of a very-near target (wall_near.c, docs/validation.md N16 seventh step): a
 * target closer than SUB_BLEND fine spacings hf = h / SKEIN_WALL_UPSAMPLE to the wall also
 * gets D_sub[w_s (q_s - c)] - D_fine[w_s (q_fine - c)], w_s the window of the patch windows
 * (1 within SUB_INNER hf of the target, 0 beyond SUB_OUTER hf), D_sub summed on a local
 * grid SUB_REFINE x finer than the fine grid (trapezoid in the grid parameters t, phi), q_s = L[q_fine - K_loc] + K_loc: 6 x 6 Lagrange on the fine grid
 * of the density without the known flat-wall density K_loc of the imaged forces whose foot
 * is within SUB_IMAGE_RADIUS h of the target's foot (at most SUB_MAX_IMAGES, in index
 * order), K_loc added back exactly. The sums are then accurate from 2 sub spacings on, so a
 * target deeper than 2 hf / SUB_REFINE is summed directly; the correction's weight falls
 * from 1 at 2 hf to 0 at SUB_BLEND hf (C3), so the field stays continuous in the target.
 * The sub grid is anchored not at the foot itself but at the lattice point of the sub grid's
 * parameters nearest to it (fine ring + whole sub steps in t, whole sub steps in phi): a
 * patch is then a function of that point alone, and the very-near nodes of one fiber (the
 * same foot to rounding) share one patch, with the same bits whichever target or thread made
 * it (the sub-patch cost 5x less per near-wall pass on the 800 x 32 bench).
 * SUB_MAX_HALF bounds the sub grid's half width in nodes (stack arrays); a foot whose
 * sub-patch would exceed it, or reach a pole of the grid parameters, keeps the fine-grid
 * rule. */
#ifndef SKEIN_WALL_SUB_REFINE
#define SKEIN_WALL_SUB_REFINE 2
#endif
#ifndef SKEIN_WALL_SUB_INNER
#define SKEIN_WALL_SUB_INNER 3.0
#endif
#ifndef SKEIN_WALL_SUB_OUTER
#define SKEIN_WALL_SUB_OUTER 6.0
#endif
#ifndef SKEIN_WALL_SUB_BLEND
#define SKEIN_WALL_SUB_BLEND 2.5
#endif
/* Only images lower than SUB_IMAGE_HEIGHT h get K_loc: a higher one's peak is wider than two
 * fine spacings, and the fine grid's interpolation carries it (each K_loc image costs a
 * Stokeslet and a Blake image at every sub node; in a fiber bed every clustered base node of a
 * fiber shares the same foot). */
#ifndef SKEIN_WALL_SUB_IMAGE_HEIGHT
#define SKEIN_WALL_SUB_IMAGE_HEIGHT 0.5
#endif
#ifndef SKEIN_WALL_SUB_IMAGE_RADIUS
#define SKEIN_WALL_SUB_IMAGE_RADIUS 1.0
#endif
#ifndef SKEIN_WALL_SUB_MAX_IMAGES
#define SKEIN_WALL_SUB_MAX_IMAGES 32
#endif
#ifndef SKEIN_WALL_SUB_MAX_HALF
#define SKEIN_WALL_SUB_MAX_HALF 40
#endif
/* Nodes a shared sub-patch gathers within its reach (stack arrays of near_range, 72 bytes
 * each); a patch with more keeps the fine-grid rule. The most in the tests and in a probe of
 * 20000 feet on five shapes (sphere, 2:1 and 4:1 spheroids, egg, triaxial, 500-6000 nodes):
 * 1419. A multiple of 8 (the lane blocks of the sum read the padding up to it). */
#ifndef SKEIN_WALL_SUB_MAX_NODES
#define SKEIN_WALL_SUB_MAX_NODES 2048
#endif
#if SKEIN_WALL_SUB_REFINE < 1 || SKEIN_WALL_SUB_MAX_HALF < 4 || SKEIN_WALL_SUB_MAX_IMAGES < 0 || \
    SKEIN_WALL_SUB_MAX_NODES < 8 || SKEIN_WALL_SUB_MAX_NODES % 8 != 0
#error "skein: bad SKEIN_WALL_SUB_* sizes"
#endif

/* A ring grid as arrays (the wall grid or its fine grid); node index = ring * n_az + m. */
typedef struct skein_wall_grid {
    int axi, n_rings, n_az;
    const double *ring_x, *ring_rho, *x, *y, *z, *nwx, *nwy, *nwz;
} skein_wall_grid;

void skein_wall_grid_coarse(const skein_wall_geom *g, skein_wall_grid *gr);
void skein_wall_grid_fine(const skein_wall_geom *g, const skein_wall_fine *f,
                          skein_wall_grid *gr);

/* Azimuth runs of the nodes that may lie within distance r of c: ring[k], first azimuth
 * m0[k] and run length cnt[k] (wrapping mod n_az), k < return value (<= n_rings). Every node
 * within r is listed (non-axisymmetric grids: every node); callers test the distance. */
int skein_wall_ball_runs(const skein_wall_grid *gr, const double c[3], double r, int *ring,
                         int *m0, int *cnt);

/* The next piece of run (ring, m_start + done .. m_start + cnt) that neither wraps in azimuth
 * nor exceeds chunk nodes: its first node index *i0 and its length (the return value). Loops
 * over a piece are contiguous in memory, so they vectorise. */
static inline int skein_wall_run_piece(const skein_wall_grid *gr, int ring, int m_start, int cnt,
                                       int done, int chunk, size_t *i0)
{
    int m = (m_start + done) % gr->n_az, len = cnt - done;
    *i0 = (size_t)ring * (size_t)gr->n_az + (size_t)m;
    if (len > gr->n_az - m)
        len = gr->n_az - m;
    return len > chunk ? chunk : len;
}

/* A piece [*i0, *i0 + len) padded to a multiple of 8 nodes (one AVX-512 vector) inside the grid's
 * arrays: *i0 moves back if the padded piece would pass the last node, *lo is where the
 * piece starts in the padded one; returns the padded length. The caller masks the padding
 * out by index (its terms are exact zeros), so every vector loop runs whole: the scalar
 * remainder of each short run (a square root and a division per node) cost as much as the
 * vector part of a patch. */
static inline int skein_wall_pad_piece(const skein_wall_grid *gr, int len, size_t *i0, int *lo)
{
    const size_t n = (size_t)gr->n_rings * (size_t)gr->n_az;
    int len8 = (len + 7) / 8 * 8;
    size_t s0 = *i0;
    if ((size_t)len8 > n) {
        *lo = 0;
        return len;
    }
    if (s0 + (size_t)len8 > n)
        s0 = n - (size_t)len8;
    *lo = (int)(*i0 - s0);
    *i0 = s0;
    return len8;
}

/* Smooth window: 1 for d <= r1, 0 for d >= r2, C3 between (septic smoothstep). */
double skein_wall_window(double d, double r1, double r2);

/* Outward unit normal (nx, nrho) in the meridian plane of a surface of revolution from the
 * meridian tangent (dx, dr): the tangent turned by -90 degrees when the profile's upper half
 * runs towards +x (g->prof_orient > 0), by +90 degrees otherwise (wall_geom.c). */
void skein_wall_meridian_normal(const skein_wall_geom *g, double dx, double dr, double *nx,
                                double *nrho);

/* u += the Blake image of one imaged point force at target t (wall_image.c). */
void skein_wall_blake_add(const skein_wall_image *im, double mu, const double t[3],
                          double u[3]);

/* skein_wall_blake (skein_wall.h): one image's constants for the vectorised Blake loops. */
void skein_wall_blake_init(const skein_wall_image *im, double mu, skein_wall_blake *b);

/* a += the Blake fields of images im[0..ni) (in index order) at the m targets t; the target
 * loop is vectorised (wall_image.c). */
void skein_wall_images_add(const skein_wall_image *im, size_t ni, double mu, size_t m,
                           const double *tx, const double *ty, const double *tz, double *ax,
                           double *ay, double *az);

/* The same from images already in skein_wall_blake form (bl[0..ni), same bits). */
void skein_wall_blakes_add(const skein_wall_blake *bl, size_t ni, size_t m, const double *tx,
                           const double *ty, const double *tz, double *ax, double *ay,
                           double *az);

/* The Blake image field of b at (tx, ty, tz), written to u (not added); inlined into the
 * callers' simd loops. With R = t - m, H = h - R.e and G = pg.R, the expansion of
 * skein_wall_blake_init's formula collects to
 *   u = -pF / |R| + (pg H + e G) / |R|^3 - R [(pF.R + pge) / |R|^3 + 3 G H / |R|^5]. */
static inline void skein_wall_blake_at(const skein_wall_blake *b, double tx, double ty,
                                       double tz, double *ux, double *uy, double *uz)
{
    double Rx = tx - b->mx, Ry = ty - b->my, Rz = tz - b->mz;
    /* one division and one square root per target (1/R = R^2 R3i, 1/R^2 = R R3i): the loop
       is bound by them; the dot products and sums in fused form (fma is exact, so the bits
       are the same on every build) */
    double R2 = fma(Rz, Rz, fma(Ry, Ry, Rx * Rx)), Rn = sqrt(R2);
    double R3i = 1.0 / (R2 * Rn), R1i = R2 * R3i, R5i = R3i * (Rn * R3i);
    double H = b->h - fma(Rz, b->ez, fma(Ry, b->ey, Rx * b->ex));
    double G = fma(b->pgz, Rz, fma(b->pgy, Ry, b->pgx * Rx));
    double A = H * R3i, B = G * R3i;
    double D = fma(fma(b->pFz, Rz, fma(b->pFy, Ry, fma(b->pFx, Rx, b->pge))), R3i,
                   3.0 * G * H * R5i);
    *ux = fma(b->pgx, A, fma(b->ex, B, -fma(Rx, D, b->pFx * R1i)));
    *uy = fma(b->pgy, A, fma(b->ey, B, -fma(Ry, D, b->pFy * R1i)));
    *uz = fma(b->pgz, A, fma(b->ez, B, -fma(Rz, D, b->pFz * R1i)));
}

/* Coarse rings (wall_rings.c): the density q filtered into r for every level, then the
 * double layer of that q - c at m targets through the levels (u accumulates, without the
 * added c); returns the (target, node) pairs summed. */
void skein_wall_rings_filter(const skein_wall_geom *g, skein_wall_rings *r, const double *qx,
                             const double *qy, const double *qz);
double skein_wall_rings_sum(const skein_wall_geom *g, const skein_wall_rings *r, size_t m,
                            const double *tx, const double *ty, const double *tz,
                            const double *cx, const double *cy, const double *cz, double *ux,
                            double *uy, double *uz);

#endif
