/* wall_internal.h: helpers shared by the near-wall files of core/wall (not public API).
 * Local patches: the near-wall corrections touch only the wall nodes inside a ball around a
 * target or a source's foot point, weighted by a smooth window, so their cost does not grow
 * with the size of the wall grid (docs/validation.md, near-wall section). */
#ifndef SKEIN_WALL_INTERNAL_H
#define SKEIN_WALL_INTERNAL_H

#include <stddef.h>
#include "skein_wall.h"

/* Window radii in wall spacings h: weight 1 inside PATCH_INNER h, smooth (C3 polynomial) fall to
 * 0 at PATCH_OUTER h. The inner radius is the distance beyond which the plain wall-grid sum
 * is already accurate (SKEIN_WALL_NEAR_SPACINGS); the fall takes 3 h so that the windowed
 * remainder is smooth on the wall grid's own scale. */
#ifndef SKEIN_WALL_PATCH_INNER
#define SKEIN_WALL_PATCH_INNER ((double)SKEIN_WALL_NEAR_SPACINGS)
#endif
#ifndef SKEIN_WALL_PATCH_OUTER
#define SKEIN_WALL_PATCH_OUTER (SKEIN_WALL_PATCH_INNER + 3.0)
#endif
/* Window of the known flat-wall density around a foot point: 1 within 1 h (the peak of a
 * force at height d < h sits there), falling over 6 h so that the windowed remainder is
 * smooth on the wall grid. Measured on the demo bed at 1152 nodes (bench_wall_near, fiber
 * nodes vs a 6272-node wall, exp(-1/s) window): fall over 4..7 h 1.7e-3, 4..10 h 7.1e-4,
 * 1..7 h 5.9e-4; with the polynomial window of wall_patch.c, 1..7 h 5.3e-4. */
#ifndef SKEIN_WALL_KNOWN_INNER
#define SKEIN_WALL_KNOWN_INNER 1.0
#endif
#ifndef SKEIN_WALL_KNOWN_OUTER
#define SKEIN_WALL_KNOWN_OUTER SKEIN_WALL_PATCH_OUTER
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

/* Smooth window: 1 for d <= r1, 0 for d >= r2, C3 between (septic smoothstep). */
double skein_wall_window(double d, double r1, double r2);

/* u += the Blake image of one imaged point force at target t (wall_image.c). */
void skein_wall_blake_add(const skein_wall_image *im, double mu, const double t[3],
                          double u[3]);

#endif
