/* skein_wall.h: the no-slip wall (periphery) of the cell: quadrature surface and the
 * completed double-layer solver for the interior Stokes problem.
 *
 * Representation (numerics.md). The wall's flow inside the cell is the double layer
 *   D[q](x) = int_S T(x - y) : q(y) n(y) dS_y          (kernel: skein_stresslet_sum)
 * of a density q on the wall S (n outward). Its interior limit on S is q/2 + PV D[q]; the
 * discrete equation solved at the wall nodes x_i is the completed second-kind system
 *   q_i + sum_{j != i} w_j T(x_i - x_j) : (q_j - q_i) n_j  +  n_i sum_j w_j n_j . q_j
 *        = -u_other(x_i)
 * (singularity subtraction: D applied to a constant density is exactly the constant inside
 * a closed surface; the rank-one term N[q] = n (int n.q dS) removes the one-dimensional
 * deficiency of the interior double layer). For data with zero net flux, which every Stokes
 * flow of sources inside the cell has, the exact solution has int n.q dS = 0, so off the wall
 * the wall's field is D[q] alone; skein_wall_flux() reports the discrete residue.
 *
 * Ring grids. Every shape is discretised on n_rings x n_az nodes: n_rings Gauss-Legendre
 * nodes in a meridian parameter times n_az equispaced azimuths phi_m = 2 pi m / n_az about
 * the x axis (x = the long axis; node index = ring * n_az + m). For surfaces of revolution
 * (sphere, spheroid, profile) the discrete operator is block-circulant in azimuth in local
 * cylindrical frames: a DFT in m splits it into n_az/2 + 1 independent complex blocks of
 * size 3 n_rings (SKEIN_WALL_AXI), factorised once by skein_la_zgetrf; the rank-one term
 * lives only in mode 0 there, so it enters that block exactly. Non-axisymmetric shapes
 * (triaxial ellipsoid) use a dense LU (SKEIN_WALL_DENSE, n <= SKEIN_MAX_DENSE_WALL_NODES)
 * or matrix-free GMRES (SKEIN_WALL_GMRES). No method forms an inverse.
 *
 * Accuracy: smooth quadrature of D is spectrally accurate for targets farther than ~2
 * node spacings from the wall; closer, skein_wall_velocity subtracts the density interpolated
 * at the target's foot point (continuous in the target: a nearest-node value made the field
 * jump between cells) and keeps errors O(spacing) (docs/validation.md, stokes section).
 * Point forces and targets within a spacing of the wall need the near-wall path at the end
 * of this header (skein_wall_stokeslet_response, skein_wall_velocity_near): 1e-4-level
 * errors down to gaps of 0.04 R at 2000 nodes (docs/validation.md, near-wall section).
 *
 * Memory: everything is caller-owned; sizes come from skein_config.h. The solver holds the
 * axisymmetric factor (SKEIN_WALL_AXI_DOUBLES doubles); a dense factor is a separate
 * struct (skein_wall_dense) that only users of the dense path provide.
 * Threads: through skein_port_parallel_for; results are bit-identical for any thread
 * count. A geometry, solver and work struct may be used by one call at a time. */
#ifndef SKEIN_WALL_H
#define SKEIN_WALL_H

#include <stddef.h>
#include "skein_config.h"
#include "skein_status.h"
#include "skein_gmres.h"

enum skein_wall_shape {
    SKEIN_WALL_SHAPE_SPHERE = 1,
    SKEIN_WALL_SHAPE_SPHEROID,
    SKEIN_WALL_SHAPE_ELLIPSOID,
    SKEIN_WALL_SHAPE_REVOLUTION
};

/* Solver methods for skein_wall_setup. AUTO: AXI for surfaces of revolution, else DENSE if a
 * dense factor is given and the node count fits, else GMRES. */
enum skein_wall_method {
    SKEIN_WALL_AUTO = 0,
    SKEIN_WALL_AXI,
    SKEIN_WALL_DENSE,
    SKEIN_WALL_GMRES
};

/* Wall quadrature surface (all lengths are the WALL surface: the caller applies the
 * [periphery] offset, e.g. radius * offset). */
typedef struct skein_wall_geom {
    int shape;          /* enum skein_wall_shape */
    int axisymmetric;   /* 1: surface of revolution about the x axis (ring data valid) */
    int n_rings, n_az;  /* ring grid */
    size_t n;           /* nodes = n_rings * n_az */
    double axes[3];     /* semi-axes a (x), b (y), c (z) of sphere/spheroid/ellipsoid; for a
                           revolution: half length in x, max radius, max radius */
    double area;        /* sum of the weights */
    double spacing;     /* typical node spacing sqrt(area / n) */
    /* per ring (axisymmetric shapes): axial position, distance from the axis, normal
       components along x and radially outward, per-node weight */
    double ring_x[SKEIN_WALL_MAX_RINGS], ring_rho[SKEIN_WALL_MAX_RINGS];
    /* per ring (every shape): the Gauss-Legendre meridian parameter t in [-1, 1] that
       skein_wall_foot_param returns for points on that ring */
    double ring_t[SKEIN_WALL_MAX_RINGS];
    double ring_nx[SKEIN_WALL_MAX_RINGS], ring_nrho[SKEIN_WALL_MAX_RINGS];
    double ring_w[SKEIN_WALL_MAX_RINGS];
    /* nodes: position, outward unit normal, quadrature weight (area) */
    double x[SKEIN_MAX_WALL_NODES], y[SKEIN_MAX_WALL_NODES], z[SKEIN_MAX_WALL_NODES];
    double nx[SKEIN_MAX_WALL_NODES], ny[SKEIN_MAX_WALL_NODES], nz[SKEIN_MAX_WALL_NODES];
    double w[SKEIN_MAX_WALL_NODES];
    /* normals times weights (what skein_stresslet_sum takes) */
    double nwx[SKEIN_MAX_WALL_NODES], nwy[SKEIN_MAX_WALL_NODES], nwz[SKEIN_MAX_WALL_NODES];
    /* revolution: the scaled meridian polygon (x, r) used by skein_wall_contains, and the
       closed periodic cubic spline through it (chord parameter u, second derivatives) */
    size_t n_profile;
    double prof_x[SKEIN_WALL_MAX_PROFILE], prof_r[SKEIN_WALL_MAX_PROFILE];
    /* sum over the polygon's edges of dx (r_k + r_k-1): its sign says which side of the
       meridian is outside (the normals' orientation); set once, 0 for the other shapes */
    double prof_orient;
    double spl_u[2 * SKEIN_WALL_MAX_PROFILE], spl_x[2 * SKEIN_WALL_MAX_PROFILE];
    double spl_r[2 * SKEIN_WALL_MAX_PROFILE], spl_x2[2 * SKEIN_WALL_MAX_PROFILE];
    double spl_r2[2 * SKEIN_WALL_MAX_PROFILE];
    double spl_scratch[6 * SKEIN_WALL_MAX_PROFILE]; /* scratch of the spline fit */
} skein_wall_geom;

/* Dense LU factor of the 3n x 3n wall operator (only for SKEIN_WALL_DENSE). Large: 72 n^2
 * bytes at n = SKEIN_MAX_DENSE_WALL_NODES; hosts usually allocate it on the heap. */
typedef struct skein_wall_dense {
    double a[9 * (size_t)SKEIN_MAX_DENSE_WALL_NODES * SKEIN_MAX_DENSE_WALL_NODES];
    int ipiv[3 * SKEIN_MAX_DENSE_WALL_NODES];
} skein_wall_dense;

/* Scratch of setup and solve; never read as results. */
typedef struct skein_wall_work {
    double cmat[9 * SKEIN_WALL_MAX_RINGS * SKEIN_WALL_MAX_AZIMUTH];
    double twiddle[2 * SKEIN_WALL_MAX_AZIMUTH * (SKEIN_WALL_MAX_AZIMUTH / 2 + 1)];
    double modes[2 * 9 * SKEIN_WALL_MAX_RINGS * (SKEIN_WALL_MAX_AZIMUTH / 2 + 1)];
    double rhs[2 * 3 * SKEIN_WALL_MAX_RINGS * (SKEIN_WALL_MAX_AZIMUTH / 2 + 1)];
    double v[3 * SKEIN_MAX_WALL_NODES], b[3 * SKEIN_MAX_WALL_NODES];
    double gmres[SKEIN_GMRES_WORK_DOUBLES(3 * SKEIN_MAX_WALL_NODES)];
} skein_wall_work;

typedef struct skein_wall_solver {
    int method;                   /* enum skein_wall_method actually used */
    int ready;                    /* 1 after a successful setup */
    const skein_wall_geom *geom;  /* the caller's geometry; must outlive the solver */
    skein_wall_dense *dense;      /* the caller's dense factor (DENSE only) */
    int nk, n3;                   /* AXI: modes 0..nk-1 stored, block size 3 n_rings */
    double gmres_tol;             /* GMRES: relative residual tolerance (default 1e-12) */
    int gmres_max_iter;           /* GMRES: iteration cap (default 500) */
    skein_gmres_info last;        /* GMRES: statistics of the last solve */
    double blocks[SKEIN_WALL_AXI_DOUBLES];  /* AXI: LU factors of the mode blocks */
    int ipiv[SKEIN_WALL_AXI_PIVOTS];
} skein_wall_solver;

/* ---- geometry ------------------------------------------------------------------------ */

/* Ring grid for about `nodes` nodes: n_rings = round(sqrt(nodes / 2)), n_az = 2 n_rings,
 * (so 2 n_rings^2 nodes). SKEIN_ERR_ARG for nodes < 32; SKEIN_ERR_LIMIT if the grid exceeds
 * SKEIN_WALL_MAX_RINGS, SKEIN_WALL_MAX_AZIMUTH or SKEIN_MAX_WALL_NODES. */
skein_status skein_wall_ring_grid(long nodes, int *n_rings, int *n_az);

/* Same with a chosen shape of the cells: n_az ~ ratio x n_rings, n_rings = round(sqrt(nodes /
 * ratio)), n_az rounded to even. ratio = 2 pi r_max / (meridian length, pole to pole) gives
 * square cells at the widest ring (2 for a sphere, ~1.27 for a 2:1 prolate spheroid);
 * skein_wall_meridian_ratio computes it. SKEIN_ERR_ARG for ratio outside [0.25, 8]. */
skein_status skein_wall_ring_grid_ratio(long nodes, double ratio, int *n_rings, int *n_az);

/* The ratio above for a spheroid with semi-axes a (x) and b (Ramanujan's perimeter), or for
 * a meridian polygon (px, pr) of np samples (its length and max radius). 2.0 on bad input. */
double skein_wall_meridian_ratio_spheroid(double a, double b);
double skein_wall_meridian_ratio_profile(size_t np, const double *px, const double *pr);

/* Sphere of radius r (> 0) centred at the origin; Gauss-Legendre in cos(theta).
 * All geometry constructors: SKEIN_ERR_ARG for NULL/non-positive sizes or n_rings < 2,
 * n_az < 4; SKEIN_ERR_LIMIT for n_rings > SKEIN_WALL_MAX_RINGS, n_az >
 * SKEIN_WALL_MAX_AZIMUTH or n_rings * n_az > SKEIN_MAX_WALL_NODES. */
skein_status skein_wall_geom_sphere(skein_wall_geom *g, double r, int n_rings, int n_az);

/* Spheroid x^2/a^2 + (y^2 + z^2)/b^2 = 1 (prolate a > b, oblate a < b). */
skein_status skein_wall_geom_spheroid(skein_wall_geom *g, double a, double b, int n_rings,
                                      int n_az);

/* Triaxial ellipsoid x^2/a^2 + y^2/b^2 + z^2/c^2 = 1 (not axisymmetric unless b == c). */
skein_status skein_wall_geom_ellipsoid(skein_wall_geom *g, double a, double b, double c,
                                       int n_rings, int n_az);

/* Surface of revolution about the x axis from meridian samples (px[k], pr[k]), k = 0..np-1,
 * going from one pole to the other: pr[0] = pr[np-1] = 0, pr[k] > 0 inside, the polygon
 * simple. Every sample is scaled by `scale` (> 0; the [periphery] offset) about the origin.
 * The meridian is a closed periodic cubic spline (chord-length parameter) through the
 * samples and their mirror image across the axis, so it is smooth through the poles;
 * Gauss-Legendre in that parameter. SKEIN_ERR_LIMIT for np > SKEIN_WALL_MAX_PROFILE;
 * SKEIN_ERR_GEOMETRY for np < 4, non-zero end radii, negative/zero interior radii or
 * repeated samples. */
skein_status skein_wall_geom_revolution(skein_wall_geom *g, size_t np, const double *px,
                                        const double *pr, double scale, int n_rings,
                                        int n_az);

/* Surface of revolution: the meridian point at fraction f in [0, 1] of the spline parameter
 * from the first profile pole to the other: axial position x, radius r >= 0, and their
 * derivatives with respect to f (the same smooth curve the quadrature uses). SKEIN_ERR_ARG
 * for f outside [0, 1] or NULL; SKEIN_ERR_UNSUPPORTED for other shapes. */
skein_status skein_wall_meridian(const skein_wall_geom *g, double f, double *x, double *r,
                                 double *dx, double *dr);

/* 1 if (x, y, z) is strictly inside the wall surface (revolution: inside the meridian
 * polygon of the scaled samples), else 0. */
int skein_wall_contains(const skein_wall_geom *g, double x, double y, double z);

/* ---- solver -------------------------------------------------------------------------- */

/* Build and factorise the wall operator of g (GMRES: nothing to factorise; the solve
 * iterates with the matrix-free operator, tolerance s->gmres_tol, cap s->gmres_max_iter). method: enum skein_wall_method; dense: the
 * caller's dense factor for SKEIN_WALL_DENSE (may be NULL otherwise). Keeps a pointer to g.
 * SKEIN_ERR_ARG: NULL s/g/ws, unknown method; SKEIN_ERR_UNSUPPORTED: AXI on a
 * non-axisymmetric geometry, DENSE without a dense factor; SKEIN_ERR_LIMIT: DENSE with
 * n > SKEIN_MAX_DENSE_WALL_NODES; SKEIN_ERR_SINGULAR from the factorisation. */
skein_status skein_wall_setup(skein_wall_solver *s, const skein_wall_geom *g, int method,
                              skein_wall_dense *dense, skein_wall_work *ws);

/* Given u_other (uox, uoy, uoz: velocity induced at the wall nodes by every other source,
 * length n), find the density q (qx, qy, qz, length n) so that u_other + wall velocity = 0
 * at the wall nodes. SKEIN_ERR_STATE before setup; SKEIN_ERR_ARG for NULL;
 * SKEIN_ERR_NO_CONVERGENCE (GMRES); SKEIN_ERR_NAN for non-finite data. */
skein_status skein_wall_solve(skein_wall_solver *s, const double *uox, const double *uoy,
                              const double *uoz, double *qx, double *qy, double *qz,
                              skein_wall_work *ws);

/* The discrete wall operator: velocity (ux, uy, uz, OVERWRITTEN, length n) of the wall at
 * its own nodes for density q (the left-hand side above). Used by GMRES and tests. */
skein_status skein_wall_apply(const skein_wall_geom *g, const double *qx, const double *qy,
                              const double *qz, double *ux, double *uy, double *uz);

/* u(t) += D[q](t) at nt targets (accumulates; vectorised stresslet kernel), with the
 * density at a node next to each target subtracted (and added back exactly: D[1] = 1
 * inside), which keeps near-wall targets accurate and makes wall nodes themselves exact.
 * The node: for ring grids of surfaces of revolution the nearest ring in the meridian
 * plane at the rounded azimuth (O(n_rings) per target), else the nearest node. Cost ~1.1x
 * one stresslet sum. Targets must be inside or on the wall (not checked; see
 * skein_wall_contains). SKEIN_ERR_ARG for NULL. */
skein_status skein_wall_velocity(const skein_wall_geom *g, const double *qx, const double *qy,
                                 const double *qz, size_t nt, const double *tx,
                                 const double *ty, const double *tz, double *ux, double *uy,
                                 double *uz);

/* Net flux  sum_i w_i n_i . v_i  of a field v given at the wall nodes (a density q, or the
 * computed velocity at the nodes). SKEIN_ERR_ARG for NULL. */
skein_status skein_wall_flux(const skein_wall_geom *g, const double *vx, const double *vy,
                             const double *vz, double *flux);

/* Bytes of the factor storage a setup of g with `method` actually uses (for reports). */
size_t skein_wall_factor_bytes(const skein_wall_geom *g, int method);

/* ---- the wall's field to a tolerance: coarse rings (core/wall/wall_rings.c) --------------
 *
 * On a ring grid (g->axisymmetric) a ring acts on a target through a trapezoidal sum in the
 * azimuth. Its integrand is analytic in the azimuth, with singularities at an imaginary
 * part beta = acosh(A / B), A = rho_t^2 + rho_r^2 + (x_t - x_r)^2, B = 2 rho_t rho_r (target
 * t, ring r), so its Fourier modes fall like exp(-m beta). A target far from a ring (beta
 * large) needs only the low modes: level l of the rings has N_l ~ n_az / 2^l nodes (whole
 * lane blocks) at the azimuths 2 pi k / N_l, the ring's own positions and normals, weights
 * times n_az / N_l, and the density's modes |m| < N_l / 2 there (filtered), which is exact
 * to the tolerance where (N_l / 2 - 4) beta >= ln(1 / tol) + SKEIN_WALL_RING_MARGIN (4: the
 * degree of the kernel's trigonometric factors; margin 0 leaves the 2-norm error ~tol / 100
 * and the largest ~tol / 15 on a rough density, docs/validation.md). Each (target, ring) takes the coarsest level that holds; level 0 is the grid
 * itself, so targets near a ring (the wall's own nodes, the fiber bases) are summed exactly
 * as skein_wall_velocity sums them. Measured: docs/validation.md ("coarse rings"). */
#define SKEIN_WALL_RING_LEVELS 5
/* Nodes of all levels: a ring's level 0 (its grid nodes, padded with zero weights to whole
 * lane blocks) and levels 1.. hold at most 2 n_az plus one lane block per level. Builds for
 * walls below 1024 nodes (preset tiny) keep no storage: no coarse level pays there, and every
 * sum stays full (levels = 0). */
#if SKEIN_MAX_WALL_NODES < 1024
#define SKEIN_WALL_RING_NODES 1
#else
#define SKEIN_WALL_RING_NODES                                                                \
    (2 * SKEIN_MAX_WALL_NODES + 8 * SKEIN_WALL_RING_LEVELS * SKEIN_WALL_MAX_RINGS)
#endif
#ifndef SKEIN_WALL_RING_MARGIN
#define SKEIN_WALL_RING_MARGIN 0.0
#endif

typedef struct skein_wall_rings {
    int levels;                              /* coarse levels in use (0: every sum exact) */
    int n_rings;                             /* the grid it was set up for (with area) */
    double area;
    int n_az[SKEIN_WALL_RING_LEVELS];        /* nodes per ring at level l (0: the grid's) */
    int len[SKEIN_WALL_RING_LEVELS];         /* stored per ring: n_az[l] in whole lane blocks */
    double c_min[SKEIN_WALL_RING_LEVELS];    /* level l serves a (target, ring) with A >= c_min B */
    size_t off[SKEIN_WALL_RING_LEVELS];      /* level l's first node in the arrays below */
    /* the nodes of every level, ring-major per level (level 0: the grid's own, padded):
     * position, normal times weight, the (filtered) density of the current call */
    double x[SKEIN_WALL_RING_NODES], y[SKEIN_WALL_RING_NODES], z[SKEIN_WALL_RING_NODES];
    double nwx[SKEIN_WALL_RING_NODES], nwy[SKEIN_WALL_RING_NODES], nwz[SKEIN_WALL_RING_NODES];
    double qx[SKEIN_WALL_RING_NODES], qy[SKEIN_WALL_RING_NODES], qz[SKEIN_WALL_RING_NODES];
    /* cos, sin 2 pi k / N_l per level */
    double cs[SKEIN_WALL_RING_LEVELS][SKEIN_WALL_MAX_AZIMUTH];
    double sn[SKEIN_WALL_RING_LEVELS][SKEIN_WALL_MAX_AZIMUTH];
    double pairs;                            /* (target, node) pairs of the last call */
} skein_wall_rings;

/* Levels and coarse nodes of g for relative tolerance tol (> 0, < 1), once per geometry. A
 * grid that is not a ring grid, with 16 azimuths or fewer (no level of >= 16 nodes below
 * it), or larger than this build's storage gets levels = 0. SKEIN_ERR_ARG for NULL or a
 * tolerance outside (0, 1). */
skein_status skein_wall_rings_setup(const skein_wall_geom *g, double tol, skein_wall_rings *r);

/* skein_wall_velocity (same arguments, accumulates, the same subtracted density) through
 * the levels of r (r NULL or r->levels == 0: skein_wall_velocity itself). r holds the
 * filtered density meanwhile (not thread-safe across concurrent calls with one r), and
 * r->pairs the (target, node) pairs summed (this rank's share under the MPI port).
 * SKEIN_ERR_STATE if r was set up for another grid (rings, azimuths or area differ). */
skein_status skein_wall_velocity_rings(const skein_wall_geom *g, skein_wall_rings *r,
                                       const double *qx, const double *qy, const double *qz,
                                       size_t nt, const double *tx, const double *ty,
                                       const double *tz, double *ux, double *uy, double *uz);

/* ---- near-wall accuracy (core/wall/wall_near.c, core/wall/wall_image.c) ------------------
 *
 * Two errors of the wall grid, both O(1) within one spacing h of the wall:
 *  1. targets near the wall: the smooth quadrature of D[q] fails closer than ~2h. Cure: the
 *     fine grid below (SKEIN_WALL_UPSAMPLE times more rings and azimuths) carries q
 *     interpolated spectrally (DFT in azimuth, barycentric Lagrange in the Gauss-Legendre
 *     meridian parameter, with the pole parity of odd azimuthal modes divided out on
 *     sphere/spheroid/ellipsoid grids), and D[q] is summed on it for targets closer than
 *     SKEIN_WALL_NEAR_SPACINGS h (skein_wall_velocity_near).
 *  2. sources near the wall: the no-slip data a point force at height d < h puts on the wall
 *     is peaked on the scale d and under-resolved, so even the density is wrong and the error
 *     reaches every target. Cure: image subtraction. Each near source carries the Blake (1971)
 *     image of the plane tangent to the wall at its foot point (skein_wall_image); the wall
 *     solve then only carries the smooth remainder -(u_S + u_Blake) on the wall, and the
 *     wall's field is u_Blake + D[q_remainder]. The split is exact; only the remainder is
 *     discretised. The remainder's own peak, -2 (u_S + u_Blake) near each foot, is kept exact on
 *     the fine grid within a window of the foot (skein_wall_fine_response). The Blake images sit outside the cell (at the mirror point, height d
 *     beyond the wall) as long as d is below the wall's smallest radius of curvature. */

/* Fine evaluation grid: nodes, weighted normals, and the interpolated density. */
#define SKEIN_WALL_FINE_MAX_RINGS (SKEIN_WALL_UPSAMPLE * SKEIN_WALL_MAX_RINGS)
#define SKEIN_WALL_FINE_MAX_AZIMUTH (SKEIN_WALL_UPSAMPLE * SKEIN_WALL_MAX_AZIMUTH)
#define SKEIN_WALL_FINE_MAX_NODES \
    ((size_t)SKEIN_WALL_UPSAMPLE * SKEIN_WALL_UPSAMPLE * SKEIN_MAX_WALL_NODES)
typedef struct skein_wall_fine {
    int n_rings, n_az;  /* SKEIN_WALL_UPSAMPLE x the wall grid's */
    size_t n;
    int parity;         /* 1: odd azimuthal modes vanish like sqrt(1 - t^2) at the poles */
    double spacing;     /* the wall grid's spacing h (decides which targets are near) */
    double ring_x[SKEIN_WALL_FINE_MAX_RINGS], ring_rho[SKEIN_WALL_FINE_MAX_RINGS];
    double ring_t[SKEIN_WALL_FINE_MAX_RINGS];  /* Gauss-Legendre parameter of each ring */
    double x[SKEIN_WALL_FINE_MAX_NODES], y[SKEIN_WALL_FINE_MAX_NODES], z[SKEIN_WALL_FINE_MAX_NODES];
    double nwx[SKEIN_WALL_FINE_MAX_NODES], nwy[SKEIN_WALL_FINE_MAX_NODES];
    double nwz[SKEIN_WALL_FINE_MAX_NODES];
    double qx[SKEIN_WALL_FINE_MAX_NODES], qy[SKEIN_WALL_FINE_MAX_NODES], qz[SKEIN_WALL_FINE_MAX_NODES];
    /* coarse -> fine meridian interpolation (fine ring j, coarse ring i: interp[j * nr + i]),
       the coarse rings' pole factors, and DFT scratch */
    double interp[SKEIN_WALL_FINE_MAX_RINGS * SKEIN_WALL_MAX_RINGS];
    double pole[SKEIN_WALL_MAX_RINGS], fine_pole[SKEIN_WALL_FINE_MAX_RINGS];
    double modes[2 * SKEIN_WALL_MAX_RINGS * (SKEIN_WALL_MAX_AZIMUTH / 2 + 1)];
    double fmodes[2 * (SKEIN_WALL_MAX_AZIMUTH / 2 + 1)];
    /* cos, sin of 2 pi k / n_az (fine azimuths) and 2 pi k / (n_az / UPSAMPLE) (wall grid):
       the DFT phases, tabulated once by skein_wall_fine_setup */
    double fcos[SKEIN_WALL_FINE_MAX_AZIMUTH], fsin[SKEIN_WALL_FINE_MAX_AZIMUTH];
    double ccos[SKEIN_WALL_MAX_AZIMUTH], csin[SKEIN_WALL_MAX_AZIMUTH];
} skein_wall_fine;

/* Build the fine grid of g (any shape; for the triaxial ellipsoid the meridian parameter is
 * the same t = x / a as its wall grid). SKEIN_ERR_ARG for NULL or an empty geometry. */
skein_status skein_wall_fine_setup(const skein_wall_geom *g, skein_wall_fine *f);

/* Interpolate the density q (length g->n) onto the fine grid (f->qx..). SKEIN_ERR_ARG for
 * NULL; SKEIN_ERR_STATE if f was not built from a grid of g's size. */
skein_status skein_wall_fine_density(const skein_wall_geom *g, skein_wall_fine *f,
                                     const double *qx, const double *qy, const double *qz);

/* As skein_wall_velocity (u += D[q] at nt targets, accumulating), but targets closer to the
 * wall than SKEIN_WALL_NEAR_SPACINGS wall spacings are summed on the fine grid, whose
 * density skein_wall_fine_density must have set from the same q (a caller may then add a
 * known part of the density at the fine nodes, f->qx.., having removed it at the wall nodes
 * before the interpolation: q = interp(q - k) + k keeps a sharply peaked known k exact).
 * Targets closer than SKEIN_WALL_SUB_BLEND (2.5) fine spacings h / SKEIN_WALL_UPSAMPLE are summed on a local
 * sub-patch around their foot (skein_wall_velocity_near_images below, here with no images).
 * Where a sub-patch does not fit (a foot near a pole of the grid parameters), targets closer
 * than two fine spacings are interpolated along the
 * wall normal through the wall's interior limit at the foot point (density at the foot by
 * local 4 x 4 Lagrange interpolation on the fine grid, weakly singular surface sum) and
 * fine-grid sums at 2, 3, 4, 5 fine spacings. The fine grid enters only locally: a near
 * target p gets c + D_h[(1 - w)(q - c)] + D_fine[w (q_fine - c)] with a smooth window
 * w(|y - p|) (1 within SKEIN_WALL_NEAR_SPACINGS h, 0 beyond 3 h more; core/wall/
 * wall_internal.h). Cost: one wall-grid sum per target plus the ~2500 fine and ~150 wall
 * nodes of its patch per near target, 5x that per very near target.
 * SKEIN_ERR_ARG for NULL. */
skein_status skein_wall_velocity_near(const skein_wall_geom *g, const skein_wall_fine *f,
                                      const double *qx, const double *qy, const double *qz,
                                      size_t nt, const double *tx, const double *ty,
                                      const double *tz, double *ux, double *uy, double *uz);

/* Closest point of the wall surface to p: foot, unit outward normal there, and the distance
 * (>= 0; p inside or on the wall). Sphere/spheroid/ellipsoid: Newton on the Lagrange
 * multiplier of the closest-point problem; revolution: Gauss-Newton along the meridian
 * spline from the nearest ring. SKEIN_ERR_ARG for NULL or non-finite p. */
skein_status skein_wall_foot(const skein_wall_geom *g, const double p[3], double foot[3],
                             double normal[3], double *dist);

/* Same, plus the foot's grid parameters: meridian parameter t in [-1, 1] (the variable of
 * the Gauss-Legendre rings) and azimuth parameter phi in [0, 2 pi) (of the azimuths). */
skein_status skein_wall_foot_param(const skein_wall_geom *g, const double p[3],
                                   double foot[3], double normal[3], double *dist, double *t,
                                   double *phi);

/* A point force with its plane-wall image: position, force, foot point on the wall, unit
 * normal into the cell at the foot, height above the tangent plane. */
typedef struct skein_wall_image {
    double x[3], f[3], foot[3], e[3], h;
} skein_wall_image;

/* Blake image for force f at x against g: foot and height from skein_wall_foot.
 * SKEIN_ERR_ARG for NULL; SKEIN_ERR_GEOMETRY if x is on or outside the wall (h <= 0). */
skein_status skein_wall_image_make(const skein_wall_geom *g, const double x[3],
                                   const double f[3], skein_wall_image *img);

/* skein_wall_velocity_near for a fine density built by skein_wall_fine_response (or
 * skein_wall_stokeslet_response) with the ni images img and viscosity mu (> 0): pass the same
 * img[0..ni) (and mu) here, unchanged since. Targets closer to the wall than
 * SKEIN_WALL_SUB_BLEND (2.5) fine spacings get a sub-patch around their foot, SKEIN_WALL_SUB_REFINE
 * (2) x finer than the fine grid over ~1.5 h, whose density is the fine density without the
 * known flat-wall density of the images lower than h / 2 whose foot is within ~1 h (6 x 6 Lagrange
 * interpolation) plus that known density exactly, each image's in its own window (the fine
 * density's clustered windows differ from these only where they are smooth, beyond 1 h of a
 * foot; core/wall/wall_internal.h, SKEIN_WALL_SUB_*): the near-wall sums then hold to 2 sub
 * spacings, and only targets closer than that are interpolated along the normal (through the
 * interior limit at the foot and corrected sums at 2..5 sub spacings). With ni = 0 (a smooth
 * density, skein_wall_velocity_near) the sub-patch interpolates the fine density. A foot whose
 * sub-patch would reach a pole of the grid parameters or exceed SKEIN_WALL_SUB_MAX_HALF nodes a
 * side, or with more than SKEIN_WALL_SUB_MAX_IMAGES such images, keeps the fine-grid rule of
 * skein_wall_velocity_near. Cost: ~ the fine-grid rule's for a
 * target below two fine spacings (one corrected sum instead of five when it is deeper than
 * two sub spacings), plus one sub-patch (~500 nodes) per target closer than 2.5 fine spacings.
 * SKEIN_ERR_ARG for NULL or mu <= 0; SKEIN_ERR_STATE as skein_wall_velocity_near. */
skein_status skein_wall_velocity_near_images(const skein_wall_geom *g,
                                             const skein_wall_fine *f, size_t ni,
                                             const skein_wall_image *img, double mu,
                                             const double *qx, const double *qy,
                                             const double *qz, size_t nt, const double *tx,
                                             const double *ty, const double *tz, double *ux,
                                             double *uy, double *uz);

/* u += the Blake image field (Stokeslet, Stokes doublet and source doublet at the mirror
 * point; the source's own Stokeslet NOT included) of ni images at nt targets, viscosity mu
 * (> 0). With the Stokeslet added, the sum vanishes on each image's tangent plane.
 * SKEIN_ERR_ARG for NULL or mu <= 0. */
skein_status skein_wall_image_velocity(size_t ni, const skein_wall_image *img, double mu,
                                       size_t nt, const double *tx, const double *ty,
                                       const double *tz, double *ux, double *uy, double *uz);

/* The same sum when the images are the nodes of nfib fibers of n nodes each, in fiber order
 * (img[i n + j] = node j of fiber i, ni = nfib n: every node imaged, as skein_wall_images
 * gives for a bed below SKEIN_WALL_IMAGE_FULL h), and the targets are those nodes:
 * u[k] += the field of every image at img[k].x. tn[0..n) are the nodes' parameters along
 * a fiber (increasing in [-1, 1]; the fiber is the degree n-1 polynomial through its nodes).
 * A fiber pair whose node bounding balls (centre c, radius r) satisfy
 * |c_a - c_b| theta >= r_a + r_b with theta = 0.7 is far: the images of fiber b act through
 * SKEIN_WALL_IMAGE_PROXIES proxy images at Chebyshev points of its curve (forces = the
 * Lagrange transfer of its forces), and their field is evaluated at as many Chebyshev points
 * of fiber a and interpolated to its nodes; near pairs are summed directly. Each target's
 * sum runs over the source fibers in index order: bit-identical for any thread count.
 * px: caller scratch (nfib <= SKEIN_MAX_FIBERS). g locates the proxies' feet. SKEIN_ERR_ARG
 * for NULL, mu <= 0, ni != nfib n, nfib > SKEIN_MAX_FIBERS or n <= SKEIN_WALL_IMAGE_PROXIES
 * or n > SKEIN_FIBER_NODES (use skein_wall_image_velocity then). */
/* One image's constants for the vectorised Blake loops (filled by the library): height h,
 * direction e into the cell, mirror point m, and with pre = 1 / (8 pi mu) and the mirrored
 * force g = (I - 2ee) F: pF = pre F, pg = pre 2h g, pge = pre 2h g.e (the prefactors folded
 * into the constants, so a target costs ~55 operations instead of ~90). */
typedef struct skein_wall_blake {
    double h, ex, ey, ez, mx, my, mz, pFx, pFy, pFz, pgx, pgy, pgz, pge;
} skein_wall_blake;

typedef struct skein_wall_fiber_proxies {
    skein_wall_image img[SKEIN_MAX_FIBERS * SKEIN_WALL_IMAGE_PROXIES];
    /* the proxies and the node images in Blake form, made once per set of images: each
       far pair of a sum then reuses them (their set-up was ~1/3 of a far pair's cost) */
    skein_wall_blake bl[SKEIN_MAX_FIBERS * SKEIN_WALL_IMAGE_PROXIES];
    skein_wall_blake bn[SKEIN_MAX_FIBERS * SKEIN_FIBER_NODES];
    double mu;                         /* viscosity of bl, bn */
    double ball[4 * SKEIN_MAX_FIBERS]; /* centre and radius of each fiber's nodes */
    int ok[SKEIN_MAX_FIBERS];          /* 0: a proxy fell outside the wall, always near */
    size_t nfib;                       /* fibers of the last skein_wall_fiber_proxies_make */
    int n;                             /* nodes per fiber */
    double node_at_proxy[SKEIN_WALL_IMAGE_PROXIES][SKEIN_FIBER_NODES]; /* l_j(sigma_p) */
    double proxy_at_node[SKEIN_FIBER_NODES][SKEIN_WALL_IMAGE_PROXIES]; /* L_p(t_j) */
} skein_wall_fiber_proxies;

skein_status skein_wall_image_velocity_fibers(const skein_wall_geom *g, size_t nfib, int n,
                                              const double *tn, size_t ni,
                                              const skein_wall_image *img, double mu,
                                              skein_wall_fiber_proxies *px, double *ux,
                                              double *uy, double *uz);

/* The two halves of skein_wall_image_velocity_fibers, so that one set of proxies serves
 * several target sets: _make builds px for the images img and viscosity mu (same arguments
 * and errors as skein_wall_image_velocity_fibers); _proxied adds their field at the fiber
 * nodes (the second half, same bits); _points adds it at nt arbitrary targets t (e.g. the
 * wall nodes). _points groups the targets in blocks of 8 consecutive indices (fixed by the
 * index, not by the thread split); a source fiber is far from a block when
 * |c - c_b| theta >= r + r_b (c, r: the block's bounding ball) and then acts through its
 * proxies (1.3e-6 of the full sum at a sphere's wall nodes, docs/validation.md N18). img must
 * be the array px was made from. SKEIN_ERR_ARG for NULL (and mu <= 0 in _make);
 * SKEIN_ERR_STATE when px->nfib px->n != ni (px not made for these images). */
skein_status skein_wall_fiber_proxies_make(const skein_wall_geom *g, size_t nfib, int n,
                                           const double *tn, size_t ni,
                                           const skein_wall_image *img, double mu,
                                           skein_wall_fiber_proxies *px);
skein_status skein_wall_image_velocity_proxied(const skein_wall_fiber_proxies *px, size_t ni,
                                               const skein_wall_image *img, double *ux,
                                               double *uy, double *uz);
skein_status skein_wall_image_velocity_points(const skein_wall_fiber_proxies *px, size_t ni,
                                              const skein_wall_image *img, size_t nt,
                                              const double *tx, const double *ty,
                                              const double *tz, double *ux, double *uy,
                                              double *uz);

/* The wall's response to ns Stokeslets (positions sx.., forces fx.., viscosity mu > 0) plus
 * optional extra wall data u_other (uox.., length n, may be NULL), accurate near the wall:
 * each Stokeslet within SKEIN_WALL_NEAR_SPACINGS wall spacings of the wall gets its Blake
 * image, weighted by its height (img[0..*nimg-1], capacity ns; skein_wall_images); the wall is solved for the
 * remainder q (qx.., length n); the fine grid f (built by skein_wall_fine_setup for s's
 * geometry) gets the density of skein_wall_fine_response. The wall's field at targets is then
 *   skein_wall_velocity_near(g, f, q, ..) + skein_wall_image_velocity(*nimg, img, mu, ..).
 * Uses ws->b and ws->v as scratch. SKEIN_ERR_ARG for NULL or mu <= 0; SKEIN_ERR_STATE
 * before setup; SKEIN_ERR_GEOMETRY for a Stokeslet on or outside the wall; solver errors. */
skein_status skein_wall_stokeslet_response(skein_wall_solver *s, skein_wall_fine *f,
                                           skein_wall_work *ws, size_t ns, const double *sx,
                                           const double *sy, const double *sz,
                                           const double *fx, const double *fy,
                                           const double *fz, double mu, const double *uox,
                                           const double *uoy, const double *uoz, double *qx,
                                           double *qy, double *qz, skein_wall_image *img,
                                           size_t *nimg);

/* skein_wall_stokeslet_response for the nodes of a bed of nfib fibers x n nodes (sources in
 * fiber order, tn as in skein_wall_image_velocity_fibers). Every node keeps its image, of
 * weight 0 (a zero force, adding exact zeros) above SKEIN_WALL_IMAGE_NONE h, so *nimg = nfib n
 * (img capacity nfib n): a bed whose tips stand above 4 h still has every node imaged. When
 * SKEIN_WALL_IMAGE_PROXIES < n <= SKEIN_FIBER_NODES, the images' field at the wall nodes is
 * summed through the fiber proxies (skein_wall_image_velocity_points) and px is left made
 * for img (px->nfib = nfib; for skein_wall_image_velocity_proxied at the nodes); otherwise
 * the plain image sum and px->nfib = 0. Errors as skein_wall_stokeslet_response; also
 * SKEIN_ERR_ARG for NULL tn or px, or n < 1. */
skein_status skein_wall_stokeslet_response_fibers(skein_wall_solver *s, skein_wall_fine *f,
                                                  skein_wall_work *ws, size_t nfib, int n,
                                                  const double *tn, const double *sx,
                                                  const double *sy, const double *sz,
                                                  const double *fx, const double *fy,
                                                  const double *fz, double mu,
                                                  const double *uox, const double *uoy,
                                                  const double *uoz, double *qx, double *qy,
                                                  double *qz, skein_wall_image *img,
                                                  size_t *nimg, skein_wall_fiber_proxies *px);

/* The Blake images of the ns Stokeslets closer to the wall than SKEIN_WALL_NEAR_SPACINGS
 * wall spacings, in source order (img capacity ns, count *nimg). Each image's force is the
 * Stokeslet's times a smooth weight of its height d above the wall: 1 for d <= h
 * SKEIN_WALL_NEAR_SPACINGS / 2, falling (C3) to 0 at h SKEIN_WALL_NEAR_SPACINGS (then no
 * image), so the response is smooth as a source moves (the split is exact for any weight;
 * core/wall/wall_internal.h). SKEIN_ERR_ARG for NULL; SKEIN_ERR_GEOMETRY for a Stokeslet on
 * or outside the wall. */
skein_status skein_wall_images(const skein_wall_geom *g, size_t ns, const double *sx,
                               const double *sy, const double *sz, const double *fx,
                               const double *fy, const double *fz, skein_wall_image *img,
                               size_t *nimg);

/* Fine-grid density of a near-wall response with wall-grid remainder q and images img:
 * interp(q - K) + K, where K = sum over the images of w(|y - foot|) k(y),
 * k = -2 (u_S + u_Blake) (the density a locally flat wall carries for that force, whose peak
 * at the foot is never interpolated) and w the smooth window of core/wall/wall_internal.h
 * (1 within SKEIN_WALL_NEAR_SPACINGS h of the foot, 0 beyond 3 h more): only the wall and
 * fine nodes of a patch around each foot are touched. Uses ws->b, ws->v as scratch.
 * SKEIN_ERR_ARG for NULL or mu <= 0; SKEIN_ERR_STATE as skein_wall_fine_density. */
skein_status skein_wall_fine_response(const skein_wall_geom *g, skein_wall_fine *f,
                                      skein_wall_work *ws, size_t ni,
                                      const skein_wall_image *img, double mu, const double *qx,
                                      const double *qy, const double *qz);

#endif
