/* skein_fiber.h: inextensible elastic fibers (microtubules) clamped at the minus end, free
 * at the plus end, loaded by a compressive follower motor force, moving by local
 * slender-body theory in a flow u from other sources; linearly implicit in time.
 *
 * Discretisation (docs/fibers.md): the unknown of a fiber is W = X_ssss, its values at N
 * Chebyshev points of the first kind on (0, L). The centreline is recovered by exact
 * Chebyshev integration with the boundary conditions built in:
 *   X_ss  = I_L I_L W          (X_ss(L) = X_sss(L) = 0: free plus end)
 *   X_s   = tau0 + I_0 X_ss    (X_s(0) = tau0: clamp direction)
 *   X     = anchor + I_0 X_s   (X(0) = anchor)
 * with I_0 g = int_0^s g and I_L g = int_s^L g. The tension is T = -I_L Q with unknown
 * Q = T_s, so T(L) = 0 (zero end force). Every operator is an integral operator: the
 * bending part of the implicit block is second kind, and the block's condition number grows
 * only through the inextensibility rows (~N^6 measured, vs ~N^9 for collocation of the bare
 * beam operator; docs/fibers.md).
 *
 * Units (consistent; the examples use um, pN, s): length L, bending rigidity E (force x
 * length^2), viscosity mu (force x time / length^2), motor force density sigma (force /
 * length), velocities length / time.
 *
 * Arrays: "node" arrays are node-major interleaved xyz (a[3*j + k], j = 0..n-1 node,
 * k = 0..2). "Output point" arrays have n + 2 points: s = 0, the n nodes, s = L.
 *
 * Memory: every object is a fixed-size struct sized by SKEIN_FIBER_NODES and
 * SKEIN_MAX_FIBERS (skein_config.h); `static` objects work; nothing allocates.
 *
 * Per-fiber linear system (for the coupled solver): at frozen geometry (time t^n) the
 * unknowns z = (W^{n+1} [3n], Q^{n+1} [n]) solve  A z = r + P u,  where u [3n] is the flow
 * from other sources at the nodes and P puts u into the 3n velocity rows:
 *   rows 3j+k:  (1/dt) (X^{n+1} - X^n)_jk - [M_j (f_j - sigma t_j + b)]_k = u_jk,
 *               (time_order 2: (a0 X^{n+1} - a1 X^n + a2 X^{n-1}) / dt, geometry extrapolated)
 *               f = -E W + Q t + T kappa   (t = X_s^n, kappa = X_ss^n, frozen)
 *   rows 3n+j:  (L/dt) [ t_j . X_s^{n+1}(s_j) - (1 + |t_j|^2)/2 ] = 0
 * (the Newton linearisation of |X_s|^2 = 1, so length errors do not accumulate).
 * A tip point load adds known (explicit) end terms X_sss(L) = c, T(L) = T_L to the right
 * side; the unknowns and the operator are unchanged. */
#ifndef SKEIN_FIBER_H
#define SKEIN_FIBER_H

#include "skein_config.h"
#include "skein_status.h"

/* Unknowns of one fiber's implicit block (3 W components + 1 tension derivative per node). */
#define SKEIN_FIBER_UNKNOWNS (4 * SKEIN_FIBER_NODES)
/* Output points per fiber: s = 0, the nodes, s = L. */
#define SKEIN_FIBER_POINTS (SKEIN_FIBER_NODES + 2)

/* Mobility choice. SBT: 8 pi mu (X_t - u) = [-c (I + t t) + 2 (I - t t)] g, c = ln(e eps^2).
 * LEADING: eta (X_t - u) = (I + t t) g, eta = 8 pi mu / |c|. */
enum skein_fiber_mobility { SKEIN_FIBER_MOB_SBT = 0, SKEIN_FIBER_MOB_LEADING = 1 };

/* Physical and numerical parameters shared by all fibers of a set (const after init). */
typedef struct skein_fiber_params {
    double length;           /* L > 0 */
    int nodes;               /* n, 4 <= n <= SKEIN_FIBER_NODES */
    double bending_rigidity; /* E > 0 */
    double radius;           /* fiber radius a, 0 < a < L / sqrt(e) (so c < 0) */
    double viscosity;        /* mu > 0 */
    double motor_force;      /* sigma (finite; > 0 compresses): follower force density -sigma X_s */
    double body_force[3];    /* dead-load force density b (fixed direction), default 0 */
    double tip_force[3];     /* dead point load F at the plus end (force), default 0: enters the
                                end conditions -E X_sss(L) + T(L) X_s(L) = F, X_ss(L) = 0
                                (explicitly, with X_s(L) frozen); its reaction on the fluid is
                                not part of block_force */
    int cargo_reaction;      /* 1 (default): fluid force density = f; 0: f - sigma X_s */
    int mobility;            /* enum skein_fiber_mobility */
    int time_order;          /* 1 (default): backward Euler; 2: variable-step BDF2 with the
                                frozen geometry extrapolated (first step of a history is BE) */
} skein_fiber_params;

/* Spectral operators for a given n and L (shared by all fibers of that size). Matrices are
 * row-major [point][node], point = output point index 0..n+1, node 0..n-1:
 * value at point p = sum_m mat[p][m] * W_m (per component). */
typedef struct skein_fiber_disc {
    int n;
    double length;
    double s[SKEIN_FIBER_POINTS];  /* arclength of the output points: 0, nodes, L */
    double w[SKEIN_FIBER_NODES];   /* quadrature weights at the nodes, sum = L (exact for degree n-1) */
    double x[SKEIN_FIBER_POINTS][SKEIN_FIBER_NODES];    /* W -> X - anchor - s tau0 */
    double xs[SKEIN_FIBER_POINTS][SKEIN_FIBER_NODES];   /* W -> X_s - tau0 */
    double xss[SKEIN_FIBER_POINTS][SKEIN_FIBER_NODES];  /* W -> X_ss */
    double xsss[SKEIN_FIBER_POINTS][SKEIN_FIBER_NODES]; /* W -> X_sss */
    /* tip-load shape: X_sss gains c (constant), X_ss c tip_xss, X_s c tip_xs, X c tip_x */
    double tip_x[SKEIN_FIBER_POINTS], tip_xs[SKEIN_FIBER_POINTS], tip_xss[SKEIN_FIBER_POINTS];
    double ten[SKEIN_FIBER_POINTS][SKEIN_FIBER_NODES];  /* Q -> T */
} skein_fiber_disc;

/* State of one fiber. */
typedef struct skein_fiber {
    double anchor[3];                    /* X(0), fixed */
    double dir[3];                       /* X_s(0), unit, fixed */
    double w[3 * SKEIN_FIBER_NODES];     /* W = X_ssss at the nodes (1/length^3) */
    double q[SKEIN_FIBER_NODES];         /* Q = T_s at the nodes from the last step */
    double tension[SKEIN_FIBER_NODES];   /* T at the nodes from the last step */
    double speed;                        /* max node speed over the last step */
    double w_prev[3 * SKEIN_FIBER_NODES]; /* W one accepted step back (time_order 2) */
    double dt_prev;                      /* that step's dt; 0 = no history (next step is BE) */
    double tip_c[3], tip_c_prev[3];      /* X_sss(L) set by the tip load (now, one step back) */
    double tip_tension;                  /* T(L) = F . X_s(L) from the tip load */
} skein_fiber;

/* One fiber's implicit block at frozen geometry: LU factors and right side. */
typedef struct skein_fiber_block {
    int n;
    double dt, length, e;                /* step, L, E used to build it */
    double a0;                           /* leading time coefficient: 1 (BE) or (1+2r)/(1+r) (BDF2, r = dt/dt_prev) */
    double lu[SKEIN_FIBER_UNKNOWNS * SKEIN_FIBER_UNKNOWNS]; /* column-major, lda = 4n */
    int ipiv[SKEIN_FIBER_UNKNOWNS];
    double rhs[SKEIN_FIBER_UNKNOWNS];    /* r (without u) */
    double t[3 * SKEIN_FIBER_NODES];     /* frozen X_s at nodes */
    double kappa[3 * SKEIN_FIBER_NODES]; /* frozen X_ss at nodes */
    double mob[9 * SKEIN_FIBER_NODES];   /* 3x3 row-major mobility per node */
    double sigma, body[3];
    double tip_c[3], tip_tension;        /* end values of the new step (tip load) */
    int cargo_reaction;
    int loaded;                          /* 1 once skein_fiber_block_add_load gave a load */
    double load[3 * SKEIN_FIBER_NODES];  /* that explicit force density (valid when loaded) */
} skein_fiber_block;

/* ---- parameters and discretisation ------------------------------------------------------ */

/* Defaults (the INI's [fibers] defaults): L = 1, n = min(32, SKEIN_FIBER_NODES), E = 2.5e-3,
 * radius = 0.0125, mu = 1, sigma = 0.05, b = 0, cargo_reaction = 1, SBT mobility, time_order = 1. */
void skein_fiber_params_default(skein_fiber_params *p);

/* SKEIN_OK; SKEIN_ERR_LIMIT if nodes > SKEIN_FIBER_NODES; SKEIN_ERR_ARG for any other bad
 * value (see the field comments). */
skein_status skein_fiber_params_check(const skein_fiber_params *p);

/* Perpendicular and parallel mobility coefficients (velocity per force density) of p. */
void skein_fiber_mobility_coeffs(const skein_fiber_params *p, double *perp, double *par);

/* Build the integration operators. SKEIN_ERR_LIMIT for n > SKEIN_FIBER_NODES,
 * SKEIN_ERR_ARG for n < 4, length <= 0 or d NULL. */
skein_status skein_fiber_disc_init(skein_fiber_disc *d, int n, double length);

/* ---- one fiber --------------------------------------------------------------------------- */

/* Straight fiber X = anchor + s dir (dir normalised here). SKEIN_ERR_ARG if |dir| = 0. */
skein_status skein_fiber_init(skein_fiber *f, const skein_fiber_disc *d, const double anchor[3],
                              const double dir[3]);

/* Add amplitude * phi(s) * e to the shape, with phi the first clamped-free beam mode
 * (cos b cosh b = -1, mode = 1, 2, 3, ...) normalised to phi(L) = 1, and e the component of
 * `e` perpendicular to dir (normalised). Exact up to the polynomial approximation of
 * phi''''; the length error it creates is O(amplitude^2). SKEIN_ERR_ARG for mode < 1 or e
 * parallel to dir. Clears the time history (dt_prev = 0). */
skein_status skein_fiber_add_mode(skein_fiber *f, const skein_fiber_disc *d, int mode,
                                  double amplitude, const double e[3]);

/* Root b_k of cos b cosh b = -1 (k >= 1), by Newton from the asymptotic guess. */
double skein_fiber_beam_root(int k);

/* Evaluate at the n + 2 output points: deriv 0 = X, 1 = X_s, 2 = X_ss, 3 = X_sss;
 * out has 3 (n + 2) doubles. */
void skein_fiber_eval(const skein_fiber_disc *d, const skein_fiber *f, int deriv, double *out);

/* Node positions only (3n doubles, the collocation points, for Stokeslet sums). */
void skein_fiber_nodes(const skein_fiber_disc *d, const skein_fiber *f, double *x);

/* Tension at the output points (n + 2 doubles) from the last step's Q (and tip load). */
void skein_fiber_tension_points(const skein_fiber_disc *d, const skein_fiber *f, double *t);

/* Velocity over the last accepted step, (X^n - X^{n-1}) / dt_prev, at the output points
 * (3 (n + 2) doubles); zero when there is no history (dt_prev = 0). */
void skein_fiber_velocity_points(const skein_fiber_disc *d, const skein_fiber *f, double *v);

/* Plus-end position X(L). */
void skein_fiber_tip(const skein_fiber_disc *d, const skein_fiber *f, double tip[3]);

/* Bending energy (E / 2) int |X_ss|^2 ds, by the node quadrature. */
double skein_fiber_energy(const skein_fiber_disc *d, const skein_fiber *f, double e);

/* Inextensibility error max over the nodes and the tip of | |X_s| - 1 |. */
double skein_fiber_length_error(const skein_fiber_disc *d, const skein_fiber *f);

/* ---- the implicit block (exposed for the coupled many-fiber solver) ----------------------- */

/* (1) Build and LU-factor the block of fiber f at its current (frozen) geometry for step dt.
 * SKEIN_ERR_ARG (bad dt, NULL, n mismatch), SKEIN_ERR_SINGULAR (LU breakdown),
 * SKEIN_ERR_NAN (non-finite geometry). */
skein_status skein_fiber_block_build(const skein_fiber_disc *d, const skein_fiber_params *p,
                                     const skein_fiber *f, double dt, skein_fiber_block *b);

/* (2) Solve A z = r + P u. u: 3n node velocities or NULL (no external flow); z: 4n out. */
skein_status skein_fiber_block_solve(const skein_fiber_block *b, const double *u, double *z);

/* Right side r + P u (4n), for an outer Krylov solver. u may be NULL. */
void skein_fiber_block_rhs(const skein_fiber_block *b, const double *u, double *r);

/* (3) Matrix-free product y = A z (4n each), same operator as the factored one. */
void skein_fiber_block_apply(const skein_fiber_disc *d, const skein_fiber_block *b,
                             const double *z, double *y);

/* Add an explicit (known) force density g [3n] at the nodes of the frozen geometry, e.g. a
 * steric repulsion: the velocity rows gain M_j g_j on the right side and
 * skein_fiber_block_force gains g (it acts on the fluid like any fiber force). The operator
 * and its LU are unchanged; skein_fiber_block_build clears the load. */
void skein_fiber_block_add_load(skein_fiber_block *b, const double *g);

/* Apply the factored inverse in place: z <- A^{-1} z (block preconditioner). */
skein_status skein_fiber_block_inverse(const skein_fiber_block *b, double *z);

/* (4) Force density the fiber exerts on the fluid at its nodes (3n) for solution z:
 * f + b = -E W + Q t + T kappa + b (cargo_reaction = 1) or f + b - sigma t (0), with T
 * including the tip-load tension, plus the load of skein_fiber_block_add_load. Multiply by d->w[j] for the point forces of a Stokeslet
 * sum. */
void skein_fiber_block_force(const skein_fiber_disc *d, const skein_fiber_block *b,
                             const double *z, double *force);

/* The part of that force linear in z, -E W + Q t + T(Q) kappa: what an outer Krylov solver's
 * operator must use. The rest (b, the tip-load tension, the load, -sigma t when
 * cargo_reaction = 0) is skein_fiber_block_force at z = 0 and belongs on its right side;
 * skein_fiber_block_force_is_affine tells whether there is any. */
void skein_fiber_block_force_linear(const skein_fiber_disc *d, const skein_fiber_block *b,
                                    const double *z, double *force);
int skein_fiber_block_force_is_affine(const skein_fiber_block *b);

/* (5) Write the new state from z into out (may equal the fiber the block was built from):
 * W, Q, tension, the history (w_prev = old W, dt_prev = dt); speed = max |X^{n+1} - X^n| / dt
 * over the nodes. */
void skein_fiber_block_update(const skein_fiber_disc *d, const skein_fiber_block *b,
                              const skein_fiber *old, const double *z, skein_fiber *out);

/* ---- many uncoupled fibers with adaptive dt ------------------------------------------------ */

/* Adaptive step control (run section of the config). */
typedef struct skein_fiber_stepper {
    double dt_min, dt_max;   /* 0 < dt_min <= dt_max */
    double length_tol;       /* accept a step only if length error <= length_tol */
    int adaptive;            /* 1: halve/grow dt as below; 0: fixed dt, a rejected step is
                                final and returns its reason */
    double grow;             /* dt *= grow after an accepted step with error < tol / 4 (1.2) */
} skein_fiber_stepper;

typedef struct skein_fiber_set {
    skein_fiber_params params;
    skein_fiber_disc disc;
    skein_fiber_stepper stepper;
    int count;
    double t, dt;                        /* time and the dt of the next attempt */
    long steps, rejected;
    double last_length_error;            /* after the last accepted step */
    skein_fiber fiber[SKEIN_MAX_FIBERS];
} skein_fiber_set;

/* Scratch for skein_fiber_set_step: one block per worker thread, trial states. */
typedef struct skein_fiber_workspace {
    skein_fiber_block block[SKEIN_MAX_THREADS];
    double z[SKEIN_MAX_THREADS][SKEIN_FIBER_UNKNOWNS];
    skein_fiber trial[SKEIN_MAX_FIBERS];
    double err[SKEIN_MAX_FIBERS];
    int status[SKEIN_MAX_FIBERS];
} skein_fiber_workspace;

/* Defaults (the INI's [run] defaults): dt_min = 1e-6, dt_max = 0.1, length_tol = 1e-3,
 * adaptive = 1, grow = 1.2. */
void skein_fiber_stepper_default(skein_fiber_stepper *s);

/* Set up `count` straight fibers from anchors/directions (3 count doubles each).
 * SKEIN_ERR_LIMIT (count > SKEIN_MAX_FIBERS or nodes too many), SKEIN_ERR_ARG. */
skein_status skein_fiber_set_init(skein_fiber_set *s, const skein_fiber_params *p,
                                  const skein_fiber_stepper *st, int count, const double *anchors,
                                  const double *dirs, double dt0);

/* One accepted step of every fiber with the same dt, never past t_stop (dt is clipped;
 * the clipped dt does not change the dt proposed for later steps). u: external flow at the
 * nodes, 3n doubles per fiber (fiber-major), evaluated by the caller at the current state,
 * or NULL. A step is rejected if any fiber's LU fails, its state is not finite, or its
 * length error exceeds length_tol (or, when the current state is already above length_tol,
 * e.g. an initial shape that is not exactly inextensible, if the step does not cut the
 * current max error by 4); dt is then halved and the step redone. Returns SKEIN_OK,
 * or SKEIN_ERR_DT_MIN when dt would fall below dt_min (state kept at the last accepted
 * step; *bad_fiber names a culprit), or with adaptive = 0 the failing fiber's status
 * (SKEIN_ERR_SINGULAR, SKEIN_ERR_NAN, or SKEIN_ERR_DT_MIN for a length error over the
 * tolerance). SKEIN_ERR_ARG for NULL or t_stop <= t; SKEIN_ERR_PORT from the thread pool.
 * Parallel over fibers; bit-identical for any thread count. bad_fiber may be NULL. */
skein_status skein_fiber_set_step(skein_fiber_set *s, skein_fiber_workspace *ws, const double *u,
                                  double t_stop, int *bad_fiber);

/* Sum of bending energies; max length error; max node speed over the last step. */
double skein_fiber_set_energy(const skein_fiber_set *s);
double skein_fiber_set_length_error(const skein_fiber_set *s);
double skein_fiber_set_max_speed(const skein_fiber_set *s);

#endif
