/* skein_tree.h: fast Stokeslet and stresslet sums, a barycentric Lagrange treecode
 * (Wang, Krasny & Tlupova, Commun. Comput. Phys. 28 (2020); kernel-independent: the kernel
 * itself is interpolated at tensor Chebyshev points of every source cluster).
 *
 * What it computes: the same sums as skein_stokeslet_sum / skein_stresslet_sum
 * (skein_stokes.h: same arguments, units, accumulation into u, r^2 == 0 pairs skipped), to a
 * relative error of about `tol` in the 2-norm over the targets. Far clusters act through
 * (degree+1)^3 proxy points carrying interpolated forces (Stokeslet) or interpolated q n^T
 * and n (stresslet: the per-target subtraction c stays exact); near clusters are summed
 * directly with the SIMD kernels.
 * Trees: k-d trees split at the median along the longest side of each cluster's tight
 * bounding box, built serially and deterministically on every call (sources into clusters
 * of <= leaf points, targets into batches of <= batch points).
 * Passes: upward (each source interpolated once, into its lowest cluster with proxies; a
 * parent's charges from its children's proxies by exact tensor-product transfers), the dual
 * traversal, downward (the transpose transfers; each target interpolated once).
 * Threads: the upward and downward passes run one tree level at a time in parallel over its
 * clusters, the traversal in parallel over target nodes; each value is one sequential sum
 * fixed by the tree, so results are bit-identical for any thread count.
 * Memory: none of its own; the caller passes `mem` of at least skein_tree_bytes(nt, ns, p)
 * bytes (aligned for double), or SKEIN_TREE_BYTES_MAX(nt, ns) for any parameters derived by
 * skein_tree_params_from_tol (a compile-time bound for static storage).
 * Status: SKEIN_OK; SKEIN_ERR_ARG (as the direct kernels, or bad params, or mem NULL);
 * SKEIN_ERR_LIMIT if `bytes` is below the size query. */
#ifndef SKEIN_TREE_H
#define SKEIN_TREE_H

#include <stddef.h>
#include "skein_status.h"
#include "skein_fmm.h"

/* Highest interpolation degree the treecode accepts. */
#define SKEIN_TREE_MAX_DEGREE 14

typedef struct skein_tree_params {
    int degree;    /* Chebyshev interpolation degree per axis, 1..SKEIN_TREE_MAX_DEGREE */
    double theta;  /* MAC: approximate when (r_batch + r_cluster) < theta * distance; 0..1 */
    int leaf;      /* most sources in a leaf cluster (>= 1) */
    int batch;     /* most targets in a batch (>= 1) */
} skein_tree_params;

/* Parameters for a relative 2-norm error of about tol (1e-14 <= tol < 1; the calibration,
 * measured on uniform and fiber-like point sets, is in docs/performance.md).
 * SKEIN_ERR_ARG for tol outside that range or p NULL. */
skein_status skein_tree_params_from_tol(double tol, skein_tree_params *p);

/* Bytes of caller memory the sums need for nt targets and ns sources with parameters p
 * (0 if p is invalid). The same memory serves both kernels. */
size_t skein_tree_bytes(size_t nt, size_t ns, const skein_tree_params *p);

/* Compile-time bound on skein_tree_bytes for every p from skein_tree_params_from_tol
 * (leaf and batch >= 64 there): per source 10 doubles (index, coordinates, data) and at most
 * 3 proxy points of 15 doubles (the median split keeps the clusters with more points than
 * proxies below 3 ns proxies in all), per target 10 doubles and at most 3 blocks of 6, per
 * tree node 17 words and 2 list entries (leaves of 33..64 points: at most n / 16 + 8 nodes). */
#define SKEIN_TREE_BYTES_MAX(nt, ns)                                                       \
    (sizeof(double) * ((size_t)(ns) * 55 + (size_t)(nt) * 28 +                          \
                       ((size_t)(ns) / 16 + (size_t)(nt) / 16 + 8) * 20 + 64))

/* Treecode Stokeslet sum (skein_stokeslet_sum's arguments, plus p and the memory). */
skein_status skein_tree_stokeslet_sum(const skein_tree_params *p, void *mem, size_t bytes,
                                      size_t nt, const double *tx, const double *ty,
                                      const double *tz, size_t ns, const double *sx,
                                      const double *sy, const double *sz, const double *fx,
                                      const double *fy, const double *fz, double mu,
                                      double *ux, double *uy, double *uz);

/* Treecode stresslet sum (skein_stresslet_sum's arguments, plus p and the memory). */
skein_status skein_tree_stresslet_sum(const skein_tree_params *p, void *mem, size_t bytes,
                                      size_t nt, const double *tx, const double *ty,
                                      const double *tz, size_t ns, const double *sx,
                                      const double *sy, const double *sz, const double *qx,
                                      const double *qy, const double *qz, const double *nwx,
                                      const double *nwy, const double *nwz, const double *cx,
                                      const double *cy, const double *cz, double *ux,
                                      double *uy, double *uz);

/* ---- choosing the method per sum ([run] summation = direct | fast | auto) -------------- */

enum skein_summation { SKEIN_SUM_DIRECT = 0, SKEIN_SUM_FAST = 1, SKEIN_SUM_AUTO = 2 };

/* AUTO uses the fast sum from this many target-source pairs on (the measured crossovers of
 * the 2-core benchmarks, docs/performance.md): the FMM's when the options carry its
 * operators, the treecode's otherwise; below them the direct sum is faster. */
#ifndef SKEIN_TREE_AUTO_PAIRS
#define SKEIN_TREE_AUTO_PAIRS 4.0e9
#endif
#ifndef SKEIN_FMM_AUTO_PAIRS
#define SKEIN_FMM_AUTO_PAIRS 6.0e8
#endif
/* ... and from this many when the sources outnumber the targets 4:1 (fibers -> wall nodes:
 * the FMM's cost is mostly per target; 1.3x at 32000 -> 6050, 1.9x at 64000 -> 6050) */
#ifndef SKEIN_FMM_AUTO_PAIRS_FEW
#define SKEIN_FMM_AUTO_PAIRS_FEW 1.5e8
#endif

/* 1 if the FMM beats the direct sum for nt targets and ns sources (the rule above). */
int skein_sum_fmm_pays(size_t nt, size_t ns);

typedef struct skein_sum_opts {
    int mode;    /* enum skein_summation */
    double tol;  /* relative error of the fast sums (skein_tree_params_from_tol) */
    void *mem;   /* memory of the fast sums (may be NULL with mode DIRECT) */
    size_t bytes;
    const skein_fmm_ops *fmm; /* NULL: the treecode; else the Stokeslet sums go through the
                                 FMM with these operators (built for tol), mem its memory */
} skein_sum_opts;

/* 1 if a Stokeslet sum of nt targets and ns sources goes through a fast method under o (the
 * stresslet, which only the treecode serves, switches at SKEIN_TREE_AUTO_PAIRS). */
int skein_sum_uses_tree(const skein_sum_opts *o, size_t nt, size_t ns);

/* skein_stokeslet_sum, skein_fmm_stokeslet_sum or skein_tree_stokeslet_sum as o chooses (o
 * NULL: direct). Status as those, or SKEIN_ERR_ARG for a bad mode or tolerance. */
skein_status skein_sum_stokeslet(const skein_sum_opts *o, size_t nt, const double *tx,
                                 const double *ty, const double *tz, size_t ns,
                                 const double *sx, const double *sy, const double *sz,
                                 const double *fx, const double *fy, const double *fz,
                                 double mu, double *ux, double *uy, double *uz);

/* 1 if skein_sum_stokeslet2 does its two sums in one FMM pass (o sends both through the FMM). */
int skein_sum_one_fmm_pass(const skein_sum_opts *o, size_t nt1, size_t nt2, size_t ns);

/* The same sources onto two target sets (nt1 into u, nt2 into u2): one FMM sum when o sends
 * both through the FMM (skein_fmm_stokeslet_sum2, the sources' work done once), else two sums
 * as skein_sum_stokeslet chooses. */
skein_status skein_sum_stokeslet2(const skein_sum_opts *o, size_t nt1, const double *tx,
                                  const double *ty, const double *tz, size_t nt2,
                                  const double *t2x, const double *t2y, const double *t2z,
                                  size_t ns, const double *sx, const double *sy,
                                  const double *sz, const double *fx, const double *fy,
                                  const double *fz, double mu, double *ux, double *uy,
                                  double *uz, double *u2x, double *u2y, double *u2z);

/* skein_stresslet_sum or skein_tree_stresslet_sum as o chooses (o NULL: direct). */
skein_status skein_sum_stresslet(const skein_sum_opts *o, size_t nt, const double *tx,
                                 const double *ty, const double *tz, size_t ns,
                                 const double *sx, const double *sy, const double *sz,
                                 const double *qx, const double *qy, const double *qz,
                                 const double *nwx, const double *nwy, const double *nwz,
                                 const double *cx, const double *cy, const double *cz,
                                 double *ux, double *uy, double *uz);

#endif
