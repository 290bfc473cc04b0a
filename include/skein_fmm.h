/* skein_fmm.h: a fast multipole method for the Stokeslet sum (issue 14): Chebyshev
 * interpolation on a uniform octree (black-box FMM, Fong & Darve, J. Comput. Phys. 228 (2009))
 * with the multipole-to-local step compressed by an interpolative decomposition.
 *
 * What it computes: skein_stokeslet_sum's sum (skein_stokes.h: same arguments, units,
 * accumulation into u, r^2 == 0 pairs skipped) to a relative error of about the tolerance the
 * operators were built for (2-norm over the targets; measured, docs/performance.md).
 *
 * How: every box of the octree carries its sources' forces interpolated to n^3 tensor
 * Chebyshev nodes (upward pass, exact child-to-parent transfers). A far box acts on a target
 * box through a few "skeleton" nodes only: an interpolative decomposition of the Stokeslet's
 * far field on the unit box, computed once (skein_fmm_ops_build), picks k of the n^3 nodes and
 * a matrix P with field(all nodes) = P field(skeleton nodes) for every source outside the
 * neighbour shell. Since the Stokeslet is symmetric and even, P^T carries a box's node forces
 * to equivalent forces at its skeleton nodes, so the multipole-to-local step is the direct
 * SIMD kernel from k source skeleton nodes to k target skeleton nodes (k^2 pairs instead of
 * n^6), and P spreads the result back to the target box's nodes. The Stokeslet is homogeneous
 * (degree -1), so one P serves every box size. A far box with no more sources than skeleton
 * nodes acts through its own sources, a box with no more targets receives at its own targets
 * (both exact); adjacent leaves are summed directly.
 * Tree: uniform depth; the leaf level is the deepest at which the boxes of all levels from 2
 * down number at most 2 (n / leaf + 1) + 64 (n: targets plus sources; about leaf / 2 points
 * per non-empty leaf for an even spread), so its shape is a function of the points alone.
 * Points are sorted by Morton code (stable radix sort: ties keep index order).
 * Threads: every pass runs over boxes, each box's values are one sequential sum fixed by the
 * tree, so results are bit-identical for any thread count.
 * Memory: none of its own: the operators live in caller memory (skein_fmm_ops_bytes; the
 * struct points into it, so it may not move), a sum takes caller memory of skein_fmm_bytes
 * bytes (aligned for double; scratch for up to SKEIN_MAX_THREADS workers). */
#ifndef SKEIN_FMM_H
#define SKEIN_FMM_H

#include <stddef.h>
#include "skein_status.h"
#include "skein_config.h"

#define SKEIN_FMM_MAX_ORDER 12 /* Chebyshev nodes per axis */
#define SKEIN_FMM_MAX_LEVEL 10 /* octree levels below the root */
/* Most skeleton nodes the operators may hold (their storage bound; fixed, not a build option:
 * it sizes skein_sim_work); a build that needs more returns SKEIN_ERR_LIMIT. 240 at the
 * default tolerance, ~300 at 1e-8 (docs/performance.md). */
#define SKEIN_FMM_MAX_SKELETON 320

typedef struct skein_fmm_params {
    int order;     /* Chebyshev nodes per axis, 3 .. SKEIN_FMM_MAX_ORDER */
    double id_tol; /* relative tolerance of the skeleton (interpolative decomposition), > 0 */
    int leaf;      /* least mean points per non-empty leaf, >= 1 */
} skein_fmm_params;

/* The smallest tolerance the FMM is calibrated for: below it the interpolation order would
 * pass SKEIN_FMM_MAX_ORDER, and the direct sum is as fast (docs/performance.md). */
#define SKEIN_FMM_MIN_TOL 1e-8

/* Parameters for a relative 2-norm error of at most tol over the targets (SKEIN_FMM_MIN_TOL
 * <= tol < 1; calibration in docs/performance.md). SKEIN_ERR_ARG for tol outside that range
 * or p NULL. */
skein_status skein_fmm_params_from_tol(double tol, skein_fmm_params *p);

/* The unit box's operators, built once per parameter set and shared read-only by every sum
 * (and every thread). The skeleton and P live in caller memory. */
typedef struct skein_fmm_ops {
    skein_fmm_params par;
    int n, n3, k;                          /* nodes per axis, per box, skeleton nodes */
    double node[SKEIN_FMM_MAX_ORDER];      /* Chebyshev points of the first kind on [-1, 1] */
    double bw[SKEIN_FMM_MAX_ORDER];        /* their barycentric weights */
    double m2m[2][SKEIN_FMM_MAX_ORDER][SKEIN_FMM_MAX_ORDER]; /* [child half][parent a][child b] */
    int *skel;     /* k node indices (of n^3, index (a n + b) n + c), in pivot order */
    double *skx;   /* 3 k: skeleton node coordinates on the unit box [-1/2, 1/2]^3 (x, y, z) */
    double *p;     /* (3 n^3) x (3 k), row-major: rows c n^3 + m, columns 3 j + c' */
} skein_fmm_ops;

/* Sample Stokeslets of the skeleton's decomposition (6 faces of E x E) and the mean points
 * per leaf that skein_fmm_params_from_tol sets. */
#define SKEIN_FMM_SAMPLE_EDGE 10
#define SKEIN_FMM_SAMPLES (6 * SKEIN_FMM_SAMPLE_EDGE * SKEIN_FMM_SAMPLE_EDGE)
#define SKEIN_FMM_LEAF 512
/* Far boxes a worker gathers per kernel call. */
#define SKEIN_FMM_GATHER_BOXES 8

/* Compile-time bounds (for static storage) of the three size queries below, for every order
 * up to `order`, k <= SKEIN_FMM_MAX_SKELETON, leaf >= SKEIN_FMM_LEAF and up to
 * SKEIN_MAX_THREADS workers; they mirror the queries term by term (each array rounded up
 * to 64 bytes). */
#define SKEIN_FMM_N3_(o) ((size_t)(o) * (size_t)(o) * (size_t)(o))
#define SKEIN_FMM_OPS_BYTES_MAX(o)                                                           \
    (SKEIN_FMM_N3_(o) * (4 + 24 + 72 * (size_t)SKEIN_FMM_MAX_SKELETON) + 8 * 64)
#define SKEIN_FMM_SCRATCH_BYTES_MAX(o)                                                       \
    (8 * (3 * SKEIN_FMM_N3_(o) * 3 * (size_t)SKEIN_FMM_SAMPLES +                              \
          3 * (size_t)SKEIN_FMM_MAX_SKELETON * 3 * (size_t)SKEIN_FMM_SAMPLES +                \
          9 * (size_t)SKEIN_FMM_MAX_SKELETON * (size_t)SKEIN_FMM_MAX_SKELETON +              \
          5 * SKEIN_FMM_N3_(o) + 3 * (size_t)SKEIN_FMM_SAMPLES +                             \
          (size_t)SKEIN_MAX_THREADS * 3 * (size_t)SKEIN_FMM_SAMPLES) + 16 * 64)
#define SKEIN_FMM_BYTES_MAX(nt, ns, o)                                                       \
    (((size_t)(nt) + (size_t)(ns)) * 76 + 1024 * 8 +                                        \
     (2 * (((size_t)(nt) + (size_t)(ns)) / SKEIN_FMM_LEAF + 1) + 72) *                        \
         (64 + 8 * (3 * SKEIN_FMM_N3_(o) + 6 * (size_t)SKEIN_FMM_MAX_SKELETON)) +              \
     (size_t)SKEIN_MAX_THREADS * 8 *                                                         \
         (6 * (size_t)SKEIN_FMM_GATHER_BOXES * (size_t)SKEIN_FMM_MAX_SKELETON +               \
          9 * (size_t)SKEIN_FMM_MAX_SKELETON + 3 * SKEIN_FMM_N3_(o) + 8) +                     \
     32 * 64)

/* Bytes of the operators' storage (bound: k <= SKEIN_FMM_MAX_SKELETON) and of the scratch
 * their build needs. */
size_t skein_fmm_ops_bytes(const skein_fmm_params *p);
size_t skein_fmm_ops_scratch_bytes(const skein_fmm_params *p);

/* Build the operators into mem (skein_fmm_ops_bytes) using scratch (skein_fmm_ops_scratch_bytes;
 * free again afterwards). Deterministic, threads over rows. SKEIN_ERR_ARG for bad params or
 * NULL memory, SKEIN_ERR_LIMIT for too little. */
skein_status skein_fmm_ops_build(const skein_fmm_params *p, void *mem, size_t bytes,
                                 void *scratch, size_t scratch_bytes, skein_fmm_ops *ops);

/* Caller memory a sum of nt targets and ns sources needs with these operators (a bound for
 * any point positions and any thread count). */
size_t skein_fmm_bytes(const skein_fmm_ops *ops, size_t nt, size_t ns);

/* FMM Stokeslet sum (skein_stokeslet_sum's arguments, plus the operators and the memory).
 * Status: as skein_stokeslet_sum; SKEIN_ERR_ARG for ops or mem NULL or non-finite
 * coordinates; SKEIN_ERR_LIMIT if bytes is below skein_fmm_bytes. */
skein_status skein_fmm_stokeslet_sum(const skein_fmm_ops *ops, void *mem, size_t bytes,
                                     size_t nt, const double *tx, const double *ty,
                                     const double *tz, size_t ns, const double *sx,
                                     const double *sy, const double *sz, const double *fx,
                                     const double *fy, const double *fz, double mu, double *ux,
                                     double *uy, double *uz);

/* The same sum onto two target sets at once (nt1 points into u, nt2 into u2; either may be
 * empty): one tree and one upward pass for both, so the sources' work is done once (the
 * solver's fibers onto their own nodes and onto the wall nodes). Bit for bit the sum onto the
 * two sets concatenated; bytes from skein_fmm_bytes(ops, nt1 + nt2, ns). Status as
 * skein_fmm_stokeslet_sum (SKEIN_ERR_ARG also for a non-empty set with a NULL array). */
skein_status skein_fmm_stokeslet_sum2(const skein_fmm_ops *ops, void *mem, size_t bytes,
                                      size_t nt1, const double *tx, const double *ty,
                                      const double *tz, size_t nt2, const double *t2x,
                                      const double *t2y, const double *t2z, size_t ns,
                                      const double *sx, const double *sy, const double *sz,
                                      const double *fx, const double *fy, const double *fz,
                                      double mu, double *ux, double *uy, double *uz, double *u2x,
                                      double *u2y, double *u2z);

#endif
