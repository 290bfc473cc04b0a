/* skein_gmres.h: matrix-free restarted GMRES(m), m = SKEIN_GMRES_RESTART, right
 * preconditioned (the residual it monitors is the true residual of A x = b).
 * Deterministic: every dot product and norm is a serial sum in index order (blocked in a
 * fixed pattern independent of threads), so for deterministic callbacks the iterates are
 * bit-identical on every run and thread count. Memory: the caller passes a work array of
 * at least SKEIN_GMRES_WORK_DOUBLES(n) doubles. */
#ifndef SKEIN_GMRES_H
#define SKEIN_GMRES_H

#include <stddef.h>
#include "skein_config.h"
#include "skein_status.h"

/* y = Op(x), both length n; must not keep x or y. Non-OK statuses stop the solve and are
 * returned unchanged. */
typedef skein_status (*skein_gmres_op)(void *ctx, const double *x, double *y);

/* Work doubles for n unknowns: the Krylov basis (m + 1 vectors), the preconditioned
 * vector, the residual, plus the Hessenberg matrix and Givens rotations. */
#define SKEIN_GMRES_WORK_DOUBLES(n) \
    ((size_t)(SKEIN_GMRES_RESTART + 3) * (size_t)(n) + \
     (size_t)(SKEIN_GMRES_RESTART + 1) * (SKEIN_GMRES_RESTART + 5))

typedef struct skein_gmres_info {
    int iterations;        /* total inner iterations (operator applications) */
    int restarts;          /* completed restart cycles */
    double residual;       /* final ||b - A x|| / ||b|| (recomputed from x) */
} skein_gmres_info;

/* Runtime twin of SKEIN_GMRES_WORK_DOUBLES. */
size_t skein_gmres_work_doubles(size_t n);

/* Solve A x = b. x holds the initial guess on entry (zeros are fine) and the solution on
 * exit. prec (may be NULL) is a right preconditioner M^-1 applied as x = M^-1 z.
 * Stops when ||b - A x|| <= rtol ||b|| (b = 0 gives x = 0 at once) or after max_iter inner
 * iterations. info may be NULL.
 * SKEIN_OK; SKEIN_ERR_ARG (NULL, n == 0, rtol <= 0, max_iter < 1); SKEIN_ERR_LIMIT
 * (work_len < SKEIN_GMRES_WORK_DOUBLES(n)); SKEIN_ERR_NO_CONVERGENCE (x is the best iterate);
 * SKEIN_ERR_NAN (non-finite value in b or during iteration); or a callback's status. */
skein_status skein_gmres_solve(size_t n, skein_gmres_op op, void *op_ctx, skein_gmres_op prec,
                               void *prec_ctx, const double *b, double *x, double rtol,
                               int max_iter, double *work, size_t work_len,
                               skein_gmres_info *info);

/* Flags of skein_gmres_solve_flags. TRUST_ESTIMATE: accept a cycle whose Givens residual
 * estimate meets rtol without recomputing b - A x (saves one operator application per
 * solve; info->residual is then the estimate, equal to the true residual up to rounding). */
#define SKEIN_GMRES_TRUST_ESTIMATE 1u

/* CORRECTION: x on entry is a prediction whose error the caller controls (a time-step
 * controller reading x - x_in as its local error estimate): the solve only has to resolve
 * the correction x - x_in, so it stops at SKEIN_GMRES_CORRECTION_REDUCTION ||r_0||
 * (r_0 = b - A x_in), or at the floor SKEIN_GMRES_CORRECTION_FLOOR rtol ||b||, whichever is
 * larger (rtol then sets only that floor), after at least one iteration (a prediction
 * returned as it came would carry its constraint violations on: a bed at rest drifted in
 * length, step after step, until the length test stopped it). A residual reduction is not
 * an error reduction: measured on tests/test_sim_time.c's beds against a solve to 1e-13 from
 * the same prediction, the correction's error (displacement norm) relative to the correction
 * was <= 0.068 at every trial of the moving beds for factor 0.01 and 0.02 (the bed at rest,
 * whose corrections sit at the noise floor, excepted), but reached 0.32-0.38 at 0.03 and
 * 1.8 at 0.05 (single iterations after a restart or on a large rejected trial). The idea is
 * CVODE's (its Krylov tolerance a fraction, 0.05, of its error-test tolerance); the fraction
 * here is of the prediction's residual. */
#define SKEIN_GMRES_CORRECTION 2u
#define SKEIN_GMRES_CORRECTION_REDUCTION 0.01
#define SKEIN_GMRES_CORRECTION_FLOOR 1e-3

/* skein_gmres_solve with flags (0 gives skein_gmres_solve exactly). */
skein_status skein_gmres_solve_flags(size_t n, skein_gmres_op op, void *op_ctx, skein_gmres_op prec,
                                     void *prec_ctx, const double *b, double *x, double rtol,
                                     int max_iter, double *work, size_t work_len, unsigned flags,
                                     skein_gmres_info *info);

/* Deterministic dot product and 2-norm used by the solver (exposed for other modules). */
double skein_gmres_dot(size_t n, const double *a, const double *b);
double skein_gmres_norm(size_t n, const double *a);

#endif
