/* skein_sim.h: many fibers in a cell, coupled through the Stokes flow (issue "twister").
 *
 * Unknowns of a step: every fiber's z_i = (W_i, Q_i) (skein_fiber.h: the linearly implicit
 * block at frozen geometry X^n) and the wall density q. The flow at fiber i's nodes is
 *   u_i = sum_{j != i} G * F_j   +   D[q]   +   u_pf,
 * F_j = w_s * (fluid force density of fiber j from z_j) the point forces of fiber j's nodes,
 * G the Stokeslet (for node pairs of two fibers closer than 8 a_pq blended to the Rotne-
 * Prager-Yamakawa tensor of radius a_pq, exact RPY below 2 a_pq; a_pq is the fiber radius,
 * raised for heavy nodes: core/cell/contact.h; the plain kernel makes the coupled mobility
 * of fibers in contact indefinite), D[q] the completed double layer of the wall whose density solves
 *   W q = -(sum_j G * F_j + u_pf) at the wall nodes
 * exactly (skein_wall_solve: the FFT ring-grid direct solve, or dense LU). Eliminating q
 * this way leaves one linear system in Z = (z_1..z_N):
 *   A_i z_i - P u_i^lin(Z) = r_i + P u_i^pf          (i = 1..N)
 * solved by GMRES (fixed restart SKEIN_GMRES_RESTART, static workspace), right
 * preconditioned by the per-fiber LU factors A_i^-1, with the previous step's (W, Q) as the
 * initial guess. u^lin is linear in Z (fiber-fiber + wall response of the part of the fiber
 * forces linear in z, skein_fiber_block_force_linear); u^pf is the point forces' free field
 * plus the wall's response to it, plus the flow of the fiber forces independent of z (body
 * and tip loads, the steric load, -sigma t without cargo reaction; until session 12 they sat
 * inside the operator, which made it affine and GMRES wrong: a true residual of 0.13 at a
 * reported 1e-11, tests/test_contact.c).
 *
 * Modes (enum skein_sim_hydro):
 *  IMPLICIT  the system above (fully implicit hydrodynamics);
 *  LAGGED    u^lin evaluated once per step from the fibers' current (W, Q) at the frozen
 *            geometry, then each fiber solves its own block: one flow evaluation per step;
 *            optionally `lagged_corrections` GMRES iterations of the implicit system from
 *            that start;
 *  NONE      fibers feel only the point forces and the wall's response to them.
 *
 * Frozen geometry of a step: X^n for a backward Euler step; for a BDF2 step the extrapolation
 * (1 + r) X^n - r X^{n-1} (r = h / h1) to t^{n+1}, used alike by every fiber's block (tangent,
 * curvature, mobility) and by the hydrodynamic sums (the Stokeslet sources and targets, the
 * wall's response), so the scheme is second order including the coupling (frozen at X^n,
 * the sums lagged one step behind the blocks: an O(h) error per unit time).
 *
 * Time step (defaults): linearly implicit variable-step BDF2 (fiber time_order 2; the first
 * step of a history is backward Euler) with dt chosen by accuracy. A trial step of size h
 * is accepted when GMRES converged, every fiber is finite, the length error is
 * <= length_tol and the local truncation error estimate is <= time_tol:
 *   time_error = max_{fibers, points} |LTE| / max_{fibers, points} |X^{n+1} - X^n|,
 * the largest position error of the step relative to the largest displacement of the step
 * (points: the n nodes and the plus end; 0 when nothing moves; noise floor below). Controlling the error per
 * unit of motion bounds the global error by time_tol times the distance travelled and
 * makes time_tol dimensionless (measured with the PI controller below: halving time_tol
 * cuts the error by 0.59 and 0.50 on the test bed, by 0.63 on the demo to t = 60 from 3e-3
 * to 1.5e-3, docs/validation.md; the elastic energy, a curvature integral, is not in the norm: curvature
 * and energy parts were tried and bought less accuracy per step than a smaller time_tol).
 * The estimate (Milne's device) compares the solution with the polynomial predictor
 * through the accepted history:
 *   LTE = h/a0 / (h/a0 + h + h1 [+ h2]) * (X^{n+1} - X_pred),
 * X_pred the quadratic (BDF2) or linear (backward Euler) extrapolation through X^n,
 * X^{n-1} [, X^{n-2}] (steps h1 = t^n - t^{n-1}, h2 = t^{n-1} - t^{n-2}; a0 the scheme's
 * leading coefficient, 1 for BE); this is the principal error term of both for smooth
 * motion. The difference is filtered through the step's own fiber block (Shampine):
 * z = A_i^{-1} [(a0/h) (X^{n+1} - X_pred); 0] and |LTE| is the displacement of z, so a stiff
 * bending mode (relaxation time tau < h), which the implicit step damps and the predictor
 * does not, counts with 1 / (1 + h / (a0 tau)) instead of forcing h down to tau; slow
 * motion passes unchanged.
 * Steps without enough history (the first one, the first BDF2 step, after a shape change
 * that cleared a fiber's history) are not estimated (time_error = NaN) and do not grow dt.
 * Inexact solve (implicit coupling, adaptive stepping under time_tol, every fiber with the history its
 * estimate needs): GMRES starts from X_pred and stops when the residual has fallen to
 * SKEIN_GMRES_CORRECTION_REDUCTION (1%) of the prediction's (skein_gmres.h), after at least
 * one iteration, so the correction X^{n+1} - X_pred that the estimate reads is resolved
 * (measured: its error <= 7% of it at every trial of tests/test_sim_time.c's moving beds);
 * gmres_tol then only sets a floor, 1e-3 gmres_tol ||b||. Measured on the demo to t = 60:
 * 3 instead of 3-5 iterations a step, the same steps and energy to 0.01% (docs/validation.md
 * "Session 7"). Other steps (a fiber without that history, other couplings) solve to
 * gmres_tol from X^n. Noise floor: the error test is
 * |LTE| <= time_tol |X^{n+1} - X^n| + nu (time_error reports
 * |LTE| / (|X^{n+1} - X^n| + nu / time_tol)), nu = L max(1e-3 min(gmres_tol, 1e-6), 1e-12)
 * after a corrected solve, 1e-12 L otherwise: a bed at rest, whose motion per step decays
 * to the solver's noise, stalled the controller at DT_MIN without it.
 * A step above time_tol is rejected and redone with h * max(0.2, 0.9 (time_tol/err)^(1/p))
 * (p = 2 for BDF2, 1 for BE: err is O(h^p)); an accepted BDF2 step whose predecessor was
 * estimated too proposes the PI factor 0.9 (time_tol/err)^0.35 (err_prev/time_tol)^0.2
 * (Gustafsson's controller, exponents 0.7/p and 0.4/p; it settles at err ~ time_tol / 2 and
 * slows the growth of dt while the error rises, so few steps are rejected), other steps the
 * plain factor; at most `grow` (so the BDF2 step ratio stays below its zero-stability bound
 * 1 + sqrt 2), and no growth while the length error is >= length_tol / 4 or right after a
 * rejection by time_tol. Forcing switches (a point force's t_start or t_end), under time_tol:
 * steps end exactly there, the point forces of a step are those active at its midpoint (also
 * with time_tol = 0, where a step may cross a switch), and the step
 * from a switch starts a new history (backward Euler, then BDF2, neither estimated) with
 * the proposal times 0.2: the flow jumps, and a predictor through the old history would
 * read the jump as an O(1) error at any dt. A step failing GMRES, finiteness or length_tol
 * is halved as before. Below dt_min: SKEIN_ERR_DT_MIN, the state kept at the last accepted
 * step. Steps never pass t_stop: a step that would end within one step of
 * t_stop is split in two halves so no tiny step (and no large BDF2 step ratio) is left;
 * shortened steps do not change the proposed dt. time_tol = 0 switches the error control
 * off (length_tol alone, the reference code's rule: dt grows by `grow` after steps with
 * length error under length_tol / 4, and only the last step before t_stop is shortened).
 *
 * Controller state: set.dt (the proposal) and the history the estimate needs, which lives
 * in skein_sim (w_prev2, tip_c_prev2, dt_prev2; the fibers hold levels n and n-1): a copy of
 * the skein_sim struct resumes bit-identically.
 *
 * "The flow of the state": after every accepted step the sim stores the weighted forces F
 * it used, their positions (the frozen geometry of that step) and the wall density, so the
 * flow anywhere (skein_sim_flow) is the flow of the last step, consistent with the fibers'
 * motion over it. Initially (step 0) it is the flow of the straight fibers' forces at t = 0.
 *
 * Determinism: parallel loops over fibers (port parallel_for) and kernels over targets;
 * GMRES reductions are serial; bit-identical for any thread count.
 * Memory: skein_sim (state) and skein_sim_work (scratch) are caller-owned structs sized by
 * SKEIN_MAX_FIBERS, SKEIN_FIBER_NODES, SKEIN_MAX_WALL_NODES; the wall geometry and solver
 * are the caller's (set up once, they must outlive the sim). */
#ifndef SKEIN_SIM_H
#define SKEIN_SIM_H

#include <stddef.h>
#include "skein_config.h"
#include "skein_status.h"
#include "skein_fiber.h"
#include "skein_gmres.h"
#include "skein_stokes.h"
#include "skein_tree.h"
#include "skein_wall.h"
#include "skein_nucleus.h"

enum skein_sim_hydro { SKEIN_HYDRO_IMPLICIT = 0, SKEIN_HYDRO_LAGGED = 1, SKEIN_HYDRO_NONE = 2 };

#define SKEIN_SIM_SOURCES (SKEIN_MAX_FIBERS * SKEIN_FIBER_NODES)
#define SKEIN_SIM_UNKNOWNS ((size_t)SKEIN_MAX_FIBERS * SKEIN_FIBER_UNKNOWNS)
/* Memory of the fast sums, for every sum of the sim (fiber and wall nodes as targets or
 * sources): the treecode's, or the FMM's (its per-sum memory, and the scratch of its operators'
 * build at init) when SKEIN_SIM_FMM_MAX_ORDER > 0. */
#define SKEIN_SIM_PTS_ (SKEIN_SIM_SOURCES + SKEIN_MAX_WALL_NODES)
#define SKEIN_SIM_MAX_(a, b) ((a) > (b) ? (a) : (b))
#if SKEIN_SIM_FMM_MAX_ORDER > 0
#define SKEIN_SIM_FMM_BYTES_                                                                 \
    SKEIN_SIM_MAX_(SKEIN_FMM_BYTES_MAX(SKEIN_SIM_PTS_, SKEIN_SIM_PTS_, SKEIN_SIM_FMM_MAX_ORDER), \
                   SKEIN_FMM_SCRATCH_BYTES_MAX(SKEIN_SIM_FMM_MAX_ORDER))
#define SKEIN_SIM_FMM_OPS_DOUBLES (SKEIN_FMM_OPS_BYTES_MAX(SKEIN_SIM_FMM_MAX_ORDER) / 8 + 1)
#else
#define SKEIN_SIM_FMM_BYTES_ 0
#define SKEIN_SIM_FMM_OPS_DOUBLES 1
#endif
#define SKEIN_SIM_TREE_DOUBLES                                                               \
    (SKEIN_SIM_MAX_(SKEIN_TREE_BYTES_MAX(SKEIN_SIM_PTS_, SKEIN_SIM_PTS_), SKEIN_SIM_FMM_BYTES_) / \
         sizeof(double) + 1)

typedef struct skein_sim_params {
    skein_fiber_params fiber;
    skein_fiber_stepper stepper;
    int hydro;                /* enum skein_sim_hydro */
    double gmres_tol;         /* relative residual (default 1e-8) */
    int gmres_max_iter;       /* default 300 */
    int lagged_corrections;   /* LAGGED: GMRES iterations after the lagged solve (default 0) */
    double time_tol;          /* local error per unit displacement (above; default
                                 SKEIN_SIM_TIME_TOL_DEFAULT), 0 = no error control */
    int summation;            /* enum skein_summation: fiber-fiber and fiber-wall Stokeslet sums
                                 (default AUTO: the FMM from SKEIN_FMM_AUTO_PAIRS pairs) */
    double summation_tol;     /* relative error of the fast sums (default 1e-7): the FMM's for
                                 SKEIN_FMM_MIN_TOL <= tol and an order within
                                 SKEIN_SIM_FMM_MAX_ORDER, the treecode's otherwise */
    double steric_strength;   /* k >= 0 (force / length^2; default 0 = none): soft repulsion of
                                 the nodes of different fibers closer than steric_range, force
                                 density k (1 - r / r_c)^2 per unit length of the other fiber
                                 (core/cell/contact.h); explicit at each step's frozen geometry,
                                 and a fiber force like any other (the fluid feels it) */
    double steric_range;      /* r_c >= 0 (length; default 0 = 4 x fiber radius, two diameters) */
} skein_sim_params;

/* Default time_tol (dimensionless; docs/validation.md: the demo to t = 60 is -1.88% in
 * elastic energy against the dt-converged reference; against BDF2 at dt_max = 0.1 started
 * together with it, 3.67x, 2.61x and 3.02x cheaper in CPU in three pairs on the loaded
 * machine; 3.86x fewer trial steps). */
#define SKEIN_SIM_TIME_TOL_DEFAULT 1.5e-3

/* Near-wall evaluation of the coupled flow (skein_wall.h, near-wall accuracy): the wall's
 * response to the fiber nodes within SKEIN_WALL_NEAR_SPACINGS wall spacings carries their
 * Blake images, and targets that close are corrected on local patches of the fine grid.
 * Caller-owned (large: two fine grids; hosts allocate it on the heap), attached by
 * skein_sim_set_near_wall; `work` serves the solve in progress, `flow` the stored flow. */
typedef struct skein_sim_near {
    skein_wall_fine work, flow;
    size_t nimg, flow_nimg;
    skein_wall_image img[SKEIN_SIM_SOURCES], flow_img[SKEIN_SIM_SOURCES];
    skein_wall_fiber_proxies proxies; /* scratch of the image sum at the fiber nodes */
} skein_sim_near;

typedef struct skein_sim {
    skein_sim_params p;
    skein_fiber_set set;                 /* fibers, t, dt, steps, rejected */
    const skein_wall_geom *wall;         /* NULL: free space */
    skein_wall_solver *wsolver;          /* set up by the caller for `wall` */
    skein_sim_near *near;                /* NULL (set by init): plain wall evaluation */
    const skein_nucleus *nuc;            /* NULL (set by init): no nucleus (skein_sim_set_nucleus) */
    size_t npf;
    skein_point_force pf[SKEIN_MAX_POINT_FORCES > 0 ? SKEIN_MAX_POINT_FORCES : 1];
    /* the flow of the last step */
    size_t nsrc;                         /* count * nodes */
    double sx[SKEIN_SIM_SOURCES], sy[SKEIN_SIM_SOURCES], sz[SKEIN_SIM_SOURCES];
    double fx[SKEIN_SIM_SOURCES], fy[SKEIN_SIM_SOURCES], fz[SKEIN_SIM_SOURCES];
    double qx[SKEIN_MAX_WALL_NODES], qy[SKEIN_MAX_WALL_NODES], qz[SKEIN_MAX_WALL_NODES];
    double nq[3 * SKEIN_MAX_NUCLEUS_NODES]; /* nucleus density (skein_nucleus.h; derived: not
                                               saved, skein_sim_sync_near rebuilds it) */
    double flow_t;                       /* time at which the point forces of that flow act */
    /* history of the error estimate: each fiber two accepted steps back */
    double w_prev2[SKEIN_MAX_FIBERS][3 * SKEIN_FIBER_NODES]; /* W at t^{n-2} */
    double tip_c_prev2[SKEIN_MAX_FIBERS][3];                /* tip-load X_sss(L) at t^{n-2} */
    double dt_prev2[SKEIN_MAX_FIBERS];   /* t^{n-1} - t^{n-2}; 0 = no such level */
    /* statistics of the last accepted step */
    int gmres_iters;
    double gmres_residual;
    double time_error;                   /* its error estimate (above); NaN = not estimated */
    long time_rejected;                  /* steps rejected by time_tol so far (also counted in
                                            set.rejected) */
    /* the last rejected trial step (kept after later accepted ones; for failure messages) */
    int reject_reason;                   /* enum skein_sim_reject */
    skein_status reject_status;          /* SOLVE: the failing solve's status */
    double reject_value;                 /* LENGTH: the length error; TIME: the time error */
    int reject_fiber;                    /* the fiber of that error (-1: none or unknown) */
} skein_sim;

/* Why a trial step was rejected. */
enum skein_sim_reject {
    SKEIN_SIM_REJECT_NONE = 0,
    SKEIN_SIM_REJECT_SOLVE = 1,  /* a block LU, GMRES or a state went bad */
    SKEIN_SIM_REJECT_LENGTH = 2, /* a length error above length_tol */
    SKEIN_SIM_REJECT_TIME = 3    /* the time error estimate above time_tol */
};

typedef struct skein_sim_work {
    skein_fiber_block block[SKEIN_MAX_FIBERS];
    skein_fiber trial[SKEIN_MAX_FIBERS];
    double nodes3[SKEIN_MAX_THREADS][3 * SKEIN_FIBER_NODES];  /* per-worker scratch */
    double force3[SKEIN_MAX_THREADS][3 * SKEIN_FIBER_NODES];
    double x[SKEIN_SIM_SOURCES], y[SKEIN_SIM_SOURCES], z[SKEIN_SIM_SOURCES]; /* frozen nodes */
    double fx[SKEIN_SIM_SOURCES], fy[SKEIN_SIM_SOURCES], fz[SKEIN_SIM_SOURCES];
    double ux[SKEIN_SIM_SOURCES], uy[SKEIN_SIM_SOURCES], uz[SKEIN_SIM_SOURCES];
    double pfx[SKEIN_SIM_SOURCES], pfy[SKEIN_SIM_SOURCES], pfz[SKEIN_SIM_SOURCES]; /* u^pf */
    double wux[SKEIN_MAX_WALL_NODES], wuy[SKEIN_MAX_WALL_NODES], wuz[SKEIN_MAX_WALL_NODES];
    double wqx[SKEIN_MAX_WALL_NODES], wqy[SKEIN_MAX_WALL_NODES], wqz[SKEIN_MAX_WALL_NODES];
    /* the nucleus: other sources' velocity at its nodes, its density, the Schur solve */
    double nux[SKEIN_MAX_NUCLEUS_NODES], nuy[SKEIN_MAX_NUCLEUS_NODES], nuz[SKEIN_MAX_NUCLEUS_NODES];
    double nq[3 * SKEIN_MAX_NUCLEUS_NODES];
    skein_nucleus_work nucw;
    double zz[SKEIN_SIM_UNKNOWNS], rhs[SKEIN_SIM_UNKNOWNS];
    double gmres[SKEIN_GMRES_WORK_DOUBLES(SKEIN_SIM_UNKNOWNS)];
    skein_wall_work wallw;
    double tree[SKEIN_SIM_TREE_DOUBLES]; /* fast-sum memory (skein_tree.h, skein_fmm.h) */
    skein_fmm_ops fmm;                   /* built at init when the run's sums use the FMM
                                            (fmm.n3 == 0: they use the treecode) */
    double fmm_mem[SKEIN_SIM_FMM_OPS_DOUBLES];
    /* the plain wall's double layer at the fiber nodes through coarse rings (skein_wall.h),
       set up at init when the run's sums are fast (rings.levels == 0: the full sums) */
    skein_wall_rings rings;
    /* fibers in contact (core/cell/contact.h): the frozen nodes in cells; the node pairs in
       range of the steric repulsion at the last blocks built, and of the RPY blend at the last
       fiber-fiber flow */
    unsigned contact_key[SKEIN_SIM_SOURCES];
    int contact_order[SKEIN_SIM_SOURCES], contact_start[SKEIN_SIM_SOURCES + 1];
    size_t steric_pairs, close_pairs;
    double dt;                           /* dt of the blocks being solved */
    double t_new;                        /* time of the step's end (point forces act then) */
    const skein_sim *sim;
} skein_sim_work;

/* Defaults: fiber and stepper defaults of skein_fiber.h except time_order 2 (BDF2),
 * IMPLICIT, gmres_tol 1e-8, gmres_max_iter 300, lagged_corrections 0,
 * time_tol SKEIN_SIM_TIME_TOL_DEFAULT, summation AUTO, summation_tol 1e-7, no steric
 * repulsion (steric_strength 0, steric_range 0). */
void skein_sim_params_default(skein_sim_params *p);

/* What skein_sim_init sets up (pointers are read during init, except wall and wsolver, which
 * the sim keeps: they must outlive it). */
typedef struct skein_sim_def {
    skein_sim_params params;
    int count;                       /* fibers */
    const double *anchors, *dirs;    /* 3 count doubles each, fiber-major */
    const skein_wall_geom *wall;     /* NULL: free space */
    skein_wall_solver *wsolver;      /* set up for wall */
    size_t npf;                      /* point forces */
    const skein_point_force *pf;
    double dt0;                      /* first dt */
} skein_sim_def;

/* Defaults: skein_sim_params_default, no fibers, free space, no point forces, dt0 = 0.01. */
void skein_sim_def_default(skein_sim_def *d);

/* Straight fibers at d->anchors/dirs; wall/wsolver may be NULL (free space; wsolver must be
 * set up when wall is given); npf point forces.
 * Computes the step-0 flow (forces of the straight fibers) so skein_sim_flow works at once.
 * SKEIN_ERR_LIMIT (counts above the maxima), SKEIN_ERR_ARG (also time_tol < 0 or not
 * finite, summation not one of enum skein_summation, or summation_tol outside [1e-14, 1) when
 * not DIRECT), SKEIN_ERR_STATE (wall solver not set up), or a status of the first flow
 * evaluation. Clears the error-estimate history. */
skein_status skein_sim_init(skein_sim *s, skein_sim_work *w, const skein_sim_def *d);

/* One accepted step (see above), never past t_stop. *bad_fiber (may be NULL) names a
 * fiber responsible for a failure. Returns SKEIN_OK, SKEIN_ERR_DT_MIN, SKEIN_ERR_NAN,
 * SKEIN_ERR_NO_CONVERGENCE (fixed dt only), or a kernel/wall status. */
skein_status skein_sim_step(skein_sim *s, skein_sim_work *w, double t_stop, int *bad_fiber);

/* End of the lifecycle: the sim owns no resources (all memory is the caller's); this only
 * detaches the wall so a stale sim cannot be stepped. Accepts NULL. */
void skein_sim_deinit(skein_sim *s);

/* Recompute the stored flow from the fibers' current (W, Q) at the current geometry (used
 * after loading a state, and by tests). */
skein_status skein_sim_refresh_flow(skein_sim *s, skein_sim_work *w);

/* Switch the near-wall evaluation on (nw = the caller's storage, kept until deinit or the
 * next call) or off (nw = NULL) and recompute the stored flow. Call after skein_sim_init.
 * SKEIN_ERR_ARG for NULL s/w; SKEIN_ERR_STATE for nw without a wall; statuses of
 * skein_wall_fine_setup and of the flow evaluation. */
skein_status skein_sim_set_near_wall(skein_sim *s, skein_sim_work *w, skein_sim_near *nw);
/* (near-wall: SKEIN_ERR_UNSUPPORTED while a nucleus is set) */

/* A held no-slip nucleus (skein_nucleus.h; the caller's, set up, kept until deinit or the
 * next call; NULL: none) in the wall: every wall solve becomes the coupled wall + nucleus
 * solve, and every wall field evaluation adds the nucleus's field; recomputes the stored
 * flow. Call after skein_sim_init. The fibers' nodes must stay outside the nucleus (the host
 * checks the start; the field inside the sphere is meaningless). SKEIN_ERR_ARG for NULL s/w;
 * SKEIN_ERR_STATE without a wall; SKEIN_ERR_UNSUPPORTED with the near-wall evaluation on
 * (its images and fine grid do not see the nucleus yet); statuses of the flow. */
skein_status skein_sim_set_nucleus(skein_sim *s, skein_sim_work *w, const skein_nucleus *nuc);

/* Force and torque (about its centre) of the stored flow on the nucleus (skein_nucleus_force);
 * NaN without a nucleus. */
void skein_sim_nucleus_force(const skein_sim *s, double force[3], double torque[3]);

/* Rebuild the derived parts of the stored flow from the stored sources, forces and wall
 * density, after a host wrote those directly (loading a saved state); bit-identical to what
 * the step stored: the near-wall fine density and images, and the nucleus density (the
 * coupled solve redone from the stored sources). No-op when neither is on. SKEIN_ERR_ARG
 * for NULL; wall and nucleus statuses. */
skein_status skein_sim_sync_near(skein_sim *s, skein_sim_work *w);

/* Velocity of the stored flow at nt targets (overwritten): Stokeslets of the stored fiber
 * forces + wall double layer (+ the nucleus's field) + point forces active at flow_t.
 * Targets at a source node get no self contribution from it; targets inside or on the
 * nucleus get its rigid motion (0: held). */
skein_status skein_sim_flow(const skein_sim *s, size_t nt, const double *tx, const double *ty,
                            const double *tz, double *ux, double *uy, double *uz);

/* Sum of the stored fiber forces and of the active point forces (the net force the fluid
 * receives, which the wall must balance); 3 doubles. */
void skein_sim_net_force(const skein_sim *s, double f[3]);

#endif
