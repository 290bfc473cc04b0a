/* skein_anchor.h: where the fibers' minus ends sit on the attachment surface.
 *
 * A surface is given by a map (u, v) -> X(u, v) with u in [0, 1] from pole to pole and
 * v in [0, 2 pi) around; the map returns X and its two partial derivatives. Placement is
 * equal-area for any such surface: a table of the area density |X_u x X_v| on an
 * SKEIN_ANCHOR_TABLE_U x SKEIN_ANCHOR_TABLE_V grid gives the marginal distribution of u and
 * the conditional distribution of v, and points of the unit square are pushed through their
 * inverse CDFs (exact in the limit of a fine table; O(h^2) otherwise).
 *  - Fibonacci: point k of n takes s = ((k + 1/2)/n, frac(k / golden ratio)), the golden-
 *    spiral lattice (for a sphere this is the classical spherical Fibonacci lattice).
 *  - Random: uniform by area from the counter-based RNG (seed, stream 1), with random
 *    sequential adsorption to keep every pair at least min_spacing apart.
 * Both are deterministic: a pure function of the surface, n, min_spacing and seed.
 * Normals returned point INTO the cell (fibers grow along them). */
#ifndef SKEIN_ANCHOR_H
#define SKEIN_ANCHOR_H

#include <stddef.h>
#include <stdint.h>
#include "skein_config.h"
#include "skein_status.h"

struct skein_surface;
typedef void (*skein_surface_map_fn)(const struct skein_surface *s, double u, double v,
                                     double X[3], double Xu[3], double Xv[3]);

typedef struct skein_surface {
    skein_surface_map_fn map;
    const void *ctx;  /* user data of a custom map (e.g. a wall geometry) */
    /* 1 if the map is a surface of revolution about x with v the azimuth (the conditional
       distribution of v is then uniform and the table has one column) */
    int axisymmetric;
    double axes[3];   /* ellipsoid semi-axes (set by skein_surface_ellipsoid) */
} skein_surface;

/* Ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 with the poles on the x axis (sphere: a=b=c,
 * spheroid: b=c). The surface struct holds its own parameters. SKEIN_ERR_ARG unless a, b,
 * c > 0. */
skein_status skein_surface_ellipsoid(skein_surface *s, double a, double b, double c);

typedef struct skein_anchors {
    size_t n;
    double x[SKEIN_MAX_FIBERS], y[SKEIN_MAX_FIBERS], z[SKEIN_MAX_FIBERS];
    double nx[SKEIN_MAX_FIBERS], ny[SKEIN_MAX_FIBERS], nz[SKEIN_MAX_FIBERS]; /* inward unit */
    double area;          /* area of the surface from the table */
    double min_distance;  /* smallest distance between two anchors (inf for n < 2) */
} skein_anchors;

typedef struct skein_anchor_work {
    double density[SKEIN_ANCHOR_TABLE_U * SKEIN_ANCHOR_TABLE_V];
    double cdf_u[SKEIN_ANCHOR_TABLE_U + 1];
    double cdf_v[SKEIN_ANCHOR_TABLE_U * (SKEIN_ANCHOR_TABLE_V + 1)];
} skein_anchor_work;

/* Surface area of s from the density table (midpoint rule; relative error O(table^-2)). */
skein_status skein_surface_area(const skein_surface *s, skein_anchor_work *w, double *area);

/* Point of the surface for unit-square coordinates (s1, s2), area-preserving, with the
 * inward unit normal. */
skein_status skein_surface_sample(const skein_surface *s, const skein_anchor_work *w,
                                  double s1, double s2, double X[3], double n_in[3]);

/* n anchors on the golden-spiral lattice. SKEIN_ERR_LIMIT for n > SKEIN_MAX_FIBERS;
 * SKEIN_ERR_GEOMETRY if two anchors end closer than min_spacing (the count does not fit). */
skein_status skein_anchor_fibonacci(const skein_surface *s, size_t n, double min_spacing,
                                    skein_anchors *out, skein_anchor_work *w);

/* The same lattice, mirrored in the azimuth (mirror != 0: s2 -> 1 - s2, the spiral's other
 * hand about the surface's pole axis) and turned by the fraction turn in [0, 1) of the azimuth
 * range. The golden spiral is chiral about that axis; mirroring it for half of an ensemble is
 * how a handedness study separates the lattice's hand from the dynamics' choice.
 * skein_anchor_fibonacci is (mirror 0, turn 0). */
skein_status skein_anchor_spiral(const skein_surface *s, size_t n, double min_spacing, int mirror,
                                 double turn, skein_anchors *out, skein_anchor_work *w);

/* n anchors uniform by area, pairwise >= min_spacing apart. SKEIN_ERR_GEOMETRY when
 * max_attempts (0 = 2000 n + 100000) candidates were drawn without placing all of them:
 * skein_anchor_random_capacity() estimates how many fit. */
skein_status skein_anchor_random(const skein_surface *s, size_t n, double min_spacing,
                                 uint64_t seed, unsigned long max_attempts, skein_anchors *out,
                                 skein_anchor_work *w);

/* Jamming estimate of random sequential adsorption of discs of diameter d on area A:
 * 0.547 A / (pi d^2 / 4) (Feder 1980; Hinrichsen, Feder & Jossang 1986). */
double skein_anchor_random_capacity(double area, double min_spacing);

#endif
