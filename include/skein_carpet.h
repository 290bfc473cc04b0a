/* skein_carpet.h: the active-carpet model (model.md section 2) with an optional nucleus.
 *
 * The microtubule bed is a unit polarity field P at every node of the wall D; the motors
 * drag the fluid along P with a force per unit area of the offset surface S (the MT tips,
 * one MT length `offset` inside the wall along the inward normal n):
 *     fbar = rho sigma0 P + rho chi [ T0 x P - (P.grad u.P) P / 2 ],   T0 x P = k (n - (n.P) P)
 * (rho = density, sigma0 = activity, k = restoring, chi = rod response). P at wall node i acts
 * at the point y_i + offset n_i of S. The flow is Stokes flow with u = 0 on D and on the
 * nucleus N, with the jump [sigma.n] = -fbar across S, i.e. fbar is the force per area that S
 * exerts ON THE FLUID: u(x) = S_S[fbar](x) - S_D[f_w](x) - S_N[f_n](x).
 * The polarity obeys the Jeffery equation with the restoring torque,
 *     dP/dt = (I - P P) . grad u|_D . P + k (n - (n.P) P),   grad u|_D = (d_n u) n^T,
 * integrated by Heun's method (RK2) with a projection back to |P| = 1 after each stage.
 * Conventions, derivations and the twister threshold: docs/carpet.md.
 *
 * Discretisation (docs/carpet.md, docs/validation.md (carpet section)):
 *  - ring grids: Gauss-Legendre in cos(theta) x 2*rings equispaced azimuths, the pole on x
 *    (the cell's long axis), on the ellipsoid x = a cos t, y = b sin t cos p, z = c sin t sin p;
 *    spectrally accurate for smooth integrands (core/quad_ring.c);
 *  - the S integral is taken on an upsampled ring grid (factor `upsample` in both angles):
 *    fbar is interpolated spectrally (Fourier in azimuth, parity-aware Lagrange in cos theta),
 *    which keeps the near-singular S -> D interaction accurate (distance offset << spacing);
 *  - the unknown wall and nucleus tractions are a desingularised single layer: one Stokeslet
 *    per node, displaced off the surface by `source_distance` mean node spacings (out of the
 *    fluid), with strengths F_j = -f(y_j) w_j fixed by u = 0 at every wall and nucleus node.
 *    The dense 3(Nw+Nn) system is LU-factorised once at init (geometry only). That is
 *    solver = MFS (the default). solver = BIE (core/carpet/carpet_bie.c, cells of revolution
 *    about x) solves the single-layer equation itself: azimuthal modes of the ring kernels
 *    along the generating curves, a high-order rule for their log singularity, near-singular
 *    quadrature for the S integral and for the flow near any surface, one small LU per mode;
 *    a nucleus off the axis is a second body of revolution about its own axis, coupled to the
 *    cortex by GMRES preconditioned with the two exact per-mode solves (docs/carpet.md
 *    section 2).
 *
 * Lifecycle: skein_carpet_params_default -> (edit) -> skein_carpet_init (geometry, LU, the
 * initial polarity of the params) -> skein_carpet_advance / skein_carpet_step ->
 * skein_carpet_observe / skein_carpet_defects / skein_carpet_velocity; the evolving state
 * (t, steps, P, the fixed-point warm start) is saved and loaded by skein_carpet_save /
 * skein_carpet_load into caller buffers of skein_carpet_state_bytes (format versioned).
 *
 * Units: any consistent set (docs use um, s, pN: viscosity pN s/um^2, activity pN, density
 * 1/um^2, restoring 1/s). Memory: skein_carpet holds the grids (sized by
 * SKEIN_MAX_CARPET_NODES / SKEIN_MAX_NUCLEUS_NODES); the dense LU of (3 (Nw + Nn))^2 doubles
 * is a caller buffer sized for the run (skein_carpet_system_doubles), so a build's maximum
 * costs nothing to a smaller run. */
#ifndef SKEIN_CARPET_H
#define SKEIN_CARPET_H

#include <stddef.h>
#include "skein_config.h"
#include "skein_status.h"
#include "skein_quad.h"
#include "skein_analysis.h"

/* Derived sizes. */
#define SKEIN_CARPET_FINE_MAX (SKEIN_CARPET_MAX_UPSAMPLE * SKEIN_CARPET_MAX_UPSAMPLE * SKEIN_MAX_CARPET_NODES)
#define SKEIN_CARPET_SRC_MAX (SKEIN_MAX_CARPET_NODES + SKEIN_MAX_NUCLEUS_NODES)
#define SKEIN_CARPET_SYS_MAX (3 * SKEIN_CARPET_SRC_MAX)
/* Doubles of the dense system for nw wall and nn nucleus nodes, and at the build's maximum
 * (for a static buffer that fits every run). */
#define SKEIN_CARPET_SYSTEM_DOUBLES(nw, nn) ((size_t)(3 * ((nw) + (nn))) * (size_t)(3 * ((nw) + (nn))))
#define SKEIN_CARPET_SYSTEM_MAX SKEIN_CARPET_SYSTEM_DOUBLES(SKEIN_MAX_CARPET_NODES, SKEIN_MAX_NUCLEUS_NODES)
/* Format version of skein_carpet_save (1: header, P, the fixed-point warm start). */
#define SKEIN_CARPET_STATE_VERSION 1
#define SKEIN_CARPET_RINGS_CAP 256 /* rings per grid; 2*256^2 nodes is above every maximum */
#define SKEIN_CARPET_TRIG_MAX (2 * SKEIN_CARPET_RINGS_CAP * SKEIN_CARPET_MAX_UPSAMPLE)
#define SKEIN_CARPET_COEF_MAX ((SKEIN_CARPET_MAX_UPSAMPLE + 1) * (SKEIN_MAX_CARPET_NODES / 2 + SKEIN_CARPET_RINGS_CAP + 1))

/* Flow solvers (params.solver; docs/carpet.md section 2). */
enum skein_carpet_solver {
    SKEIN_CARPET_SOLVER_MFS = 0, /* displaced Stokeslets, dense collocation LU (any ellipsoid, any nucleus) */
    SKEIN_CARPET_SOLVER_BIE      /* single-layer boundary integral, azimuthal modes (axisymmetric cells) */
};
#define SKEIN_CARPET_BIE_GL_MAX 20 /* points of the largest Gauss rule of the BIE quadratures */

enum skein_carpet_shape { SKEIN_CARPET_SPHERE = 0, SKEIN_CARPET_SPHEROID, SKEIN_CARPET_ELLIPSOID };
enum skein_carpet_initial {
    SKEIN_CARPET_INIT_NORMAL = 0, SKEIN_CARPET_INIT_RANDOM, SKEIN_CARPET_INIT_SWIRL_X,
    SKEIN_CARPET_INIT_SWIRL_Y, SKEIN_CARPET_INIT_SWIRL_Z
};

typedef struct skein_carpet_params {
    int shape;              /* enum skein_carpet_shape (all are ellipsoids internally) */
    int solver;             /* enum skein_carpet_solver (default MFS); BIE needs axes[1] == axes[2]
                             * (else SKEIN_ERR_GEOMETRY); a nucleus off the x axis is solved as two
                             * coupled bodies of revolution (bie_coupled) */
    int bie_coupled;        /* BIE with a nucleus: 0 (default) = one joint per-mode LU when the
                             * nucleus centre is on the x axis, the coupled path otherwise; 1 = the
                             * coupled path always (tests). Coupled: cortex and nucleus each keep
                             * an exact per-mode LU about their own axis (the nucleus's through its
                             * centre, parallel to x); their interaction is solved by GMRES
                             * preconditioned by the two exact solves (docs/carpet.md section 2) */
    double bie_near;        /* coupled path: wall nodes within this many nucleus node spacings
                             * (pi r / nucleus_rings) of the nucleus get its flow by the
                             * near-singular quadrature, farther ones by the plain node sum
                             * (0 = default 6; larger = more memory, 3 N_near x 6 (M + 1) nnt) */
    double bie_inner;       /* coupled path, inexact solves inside the chi fixed point: 0 (default)
                             * = every GMRES solve to SKEIN_CARPET_BIE_GMRES_TOL; c > 0: iteration
                             * k solves to max(that, c r_(k-1)) with r_(k-1) the previous
                             * iteration's relative change (r_0 = 0.01), so only the last
                             * solves are tight; a convergence seen through a loose solve is
                             * accepted only after one more solve to full tolerance (a warm start
                             * can meet a loose tolerance with no iteration at all). Library
                             * only: `skein run` has no key for it (docs/validation.md, "coupled
                             * bodies") */
    double axes[3];         /* wall semi-axes a, b, c (x = long axis); sphere: a = b = c = R */
    int wall_rings;         /* rings of the wall grid: Nw = 2 rings^2 nodes (>= 4) */
    double viscosity;       /* mu > 0 */
    double density;         /* rho >= 0, MTs per unit area */
    double activity;        /* sigma0, motor force per MT (any sign) */
    double restoring;       /* k >= 0, restoring rate (1/time) */
    double chi;             /* rod-response coefficient (force x time per MT: rho chi times a rate is a stress) */
    double offset;          /* MT length l > 0: S = D moved l along the inward normal */
    int has_nucleus;        /* 0 = no nucleus */
    double nucleus_center[3];
    double nucleus_radius;  /* > 0; the nucleus must lie inside S with a gap (GEOMETRY) */
    int nucleus_rings;      /* Nn = 2 rings^2 nodes (>= 4) */
    int upsample;           /* S quadrature refinement, 1..SKEIN_CARPET_MAX_UPSAMPLE (default 3) */
    double source_distance; /* Stokeslet displacement in mean node spacings (default 4) */
    int interior_shells;    /* radial Gauss points of the Omega/energy point set (default 8) */
    int interior_rings;     /* rings of each shell (2 rings^2 points per shell; default 10) */
    double interior_extent; /* outer shell at this fraction of the wall axes (0 < . <= 1);
                             * 0 = automatic (default): 1 - 1.5 offset / smallest semi-axis */
    double filter;          /* keep degrees <= filter (rings - 1) of fbar and of the wall shear
                             * (0 < filter <= 1; default 2/3; docs/carpet.md: removes the
                             * node-scale modes the wall grid cannot resolve) */
    int defect_quadrature;  /* 1: project fbar with the correction for +1 point defects of P
                             * (singularity subtraction about each defect; docs/carpet.md
                             * section 2); 0 (default): the plain ring rule */
    double fixed_point_tol; /* relative tolerance of the chi-term fixed point (default 1e-10) */
    int fixed_point_max;    /* its iteration limit (default 50) */
    double fixed_point_floor; /* accept a fixed point that stopped contracting (change > half the
                             * previous one) once its relative change is below this: the round-off
                             * floor of the dense solve, ~3e-9 at 2738 + 882 nodes, lies above
                             * fixed_point_tol there (default 1e-7; 0 = tol only) */
    double dt;              /* time step of skein_carpet_advance (> 0, restoring x dt < 2; default 0.01) */
    int initial;            /* enum skein_carpet_initial: the polarity init sets (default normal) */
    double perturbation;    /* its amplitude (>= 0; default 0.01; skein_carpet_set_polarity) */
    unsigned long seed;     /* its seed (default 1) */
} skein_carpet_params;

/* Observables of the current solution (skein_carpet_observe). */
typedef struct skein_carpet_obs {
    double omega[3];        /* best-fit rigid rotation Omega = I_V^-1 sum w x cross u (1/time) */
    double phi_deg;         /* angle between the Omega axis and the x (long) axis, 0..90; nan if Omega = 0 */
    double max_speed;       /* max |u| over the interior point set */
    double kinetic_energy;  /* (1/2) sum w |u|^2 over the interior point set (unit fluid density) */
    double rigid_fraction;  /* Omega.I_V.Omega / sum w |u|^2 (1 = rigid rotation); nan if no flow */
    double mean_tilt;       /* mean over wall nodes of |P - (n.P) n| (0 = all normal) */
    double length_error;    /* max over nodes of ||P| - 1| */
    double nucleus_force[3];  /* force of the flow on the nucleus (0 without nucleus) */
    double nucleus_torque[3]; /* its torque about the nucleus centre */
    int fixed_point_iters;  /* iterations of the last solve's chi fixed point */
    double fixed_point_change; /* its last relative change (0 without the chi term) */
} skein_carpet_obs;

typedef struct skein_carpet {
    skein_carpet_params par;
    int ready;
    /* wall ring grid (rings nt, azimuths np = 2 nt) */
    int nt, np, nw;
    double wx[SKEIN_MAX_CARPET_NODES], wy[SKEIN_MAX_CARPET_NODES], wz[SKEIN_MAX_CARPET_NODES];
    double wnx[SKEIN_MAX_CARPET_NODES], wny[SKEIN_MAX_CARPET_NODES], wnz[SKEIN_MAX_CARPET_NODES]; /* inward */
    double ww[SKEIN_MAX_CARPET_NODES];    /* area weight on D */
    double sx[SKEIN_MAX_CARPET_NODES], sy[SKEIN_MAX_CARPET_NODES], sz[SKEIN_MAX_CARPET_NODES]; /* tips on S */
    double sw[SKEIN_MAX_CARPET_NODES];    /* area weight on S (coarse grid) */
    double wall_area, s_area, h_wall;
    /* nucleus ring grid */
    int nnt, nnp, nn;
    double nx[SKEIN_MAX_NUCLEUS_NODES], ny[SKEIN_MAX_NUCLEUS_NODES], nz[SKEIN_MAX_NUCLEUS_NODES];
    double nnx[SKEIN_MAX_NUCLEUS_NODES], nny[SKEIN_MAX_NUCLEUS_NODES], nnz[SKEIN_MAX_NUCLEUS_NODES]; /* outward (into fluid) */
    double nw_[SKEIN_MAX_NUCLEUS_NODES];
    /* displaced Stokeslets: wall nodes first, then nucleus nodes */
    int nsrc;
    double qx[SKEIN_CARPET_SRC_MAX], qy[SKEIN_CARPET_SRC_MAX], qz[SKEIN_CARPET_SRC_MAX];
    double fx[SKEIN_CARPET_SRC_MAX], fy[SKEIN_CARPET_SRC_MAX], fz[SKEIN_CARPET_SRC_MAX]; /* strengths (force on fluid) */
    /* upsampled S grid */
    int nft, nfp, nf;
    double gx[SKEIN_CARPET_FINE_MAX], gy[SKEIN_CARPET_FINE_MAX], gz[SKEIN_CARPET_FINE_MAX];
    double gw[SKEIN_CARPET_FINE_MAX];     /* area weight on S */
    double gfx[SKEIN_CARPET_FINE_MAX], gfy[SKEIN_CARPET_FINE_MAX], gfz[SKEIN_CARPET_FINE_MAX]; /* fbar w */
    double lag_even[SKEIN_CARPET_MAX_UPSAMPLE * SKEIN_MAX_CARPET_NODES / 2];
    double lag_odd[SKEIN_CARPET_MAX_UPSAMPLE * SKEIN_MAX_CARPET_NODES / 2];
    double ctab[SKEIN_CARPET_TRIG_MAX], stab[SKEIN_CARPET_TRIG_MAX]; /* cos, sin(2 pi k / nfp) */
    /* interior point set (Omega, energy) */
    int ni;
    double ix[SKEIN_CARPET_MAX_INTERIOR], iy[SKEIN_CARPET_MAX_INTERIOR], iz[SKEIN_CARPET_MAX_INTERIOR];
    double iw[SKEIN_CARPET_MAX_INTERIOR];
    double inertia[9], inertia_inv[9];
    /* the dense system (column-major n x n, lda = n = 3 nsrc) in the caller's buffer */
    int nsys;
    double *lu;
    int ipiv[SKEIN_CARPET_SYS_MAX];
    /* state */
    double t;
    long steps;
    double px[SKEIN_MAX_CARPET_NODES], py[SKEIN_MAX_CARPET_NODES], pz[SKEIN_MAX_CARPET_NODES];
    /* last solution */
    int solved;
    int fp_iters;
    double fp_change;      /* last relative change of the fixed point */
    double fbx[SKEIN_MAX_CARPET_NODES], fby[SKEIN_MAX_CARPET_NODES], fbz[SKEIN_MAX_CARPET_NODES]; /* fbar */
    double dux[SKEIN_MAX_CARPET_NODES], duy[SKEIN_MAX_CARPET_NODES], duz[SKEIN_MAX_CARPET_NODES]; /* d_n u on D */
    double epp[SKEIN_MAX_CARPET_NODES];   /* P.grad u.P (warm start of the next fixed point) */
    double epp_in[SKEIN_MAX_CARPET_NODES]; /* the warm start the last solve began from (saved state) */
    /* boundary-integral solver (solver = BIE, core/carpet/carpet_bie.c): azimuthal modes
     * 0..bm, bn3 = 3 (nt + nnt) unknowns per mode and family (cylindrical x, rho, phi per ring) */
    int bm, bn3;
    double bct[2][SKEIN_CARPET_RINGS_CAP], bst[2][SKEIN_CARPET_RINGS_CAP]; /* cos t, sin t: wall, nucleus rings */
    double blam[2][SKEIN_CARPET_RINGS_CAP];  /* barycentric weights of the rings in cos t */
    double bwt[2][SKEIN_CARPET_RINGS_CAP];   /* int_0^pi g dt = sum g(t_j) bwt_j */
    double bglx[3][SKEIN_CARPET_BIE_GL_MAX], bglw[3][SKEIN_CARPET_BIE_GL_MAX]; /* Gauss rules on [0, 1] */
    double bfrc[2 * SKEIN_CARPET_SYS_MAX];   /* modes of the stress jump: [m][family][3 nt] */
    double bsol[2 * SKEIN_CARPET_SYS_MAX];   /* modes of the tractions (force on the fluid): [m][family][bn3] */
    /* coupled bodies (bpair = 1; carpet_bie.c): the nucleus modes are about the nucleus's own
     * axis; the cross terms, GMRES work and scratch live in the system buffer after the
     * per-mode LUs (offsets in doubles); bnearix[k] = row block of wall node k for the
     * nucleus's near-singular flow, -1 if the plain node sum is used (far) */
    int bpair, bna, bnear;
    int bwarm;                /* 1: GMRES starts from the last solution (set by skein_carpet_solve
                               * for its fixed-point iterations after the first) */
    double brtol;             /* GMRES tolerance of the next coupled solve (skein_carpet_solve) */
    size_t boff[8];
    int bnearix[SKEIN_MAX_CARPET_NODES];
    int bgm_iters;            /* GMRES iterations of the last coupled solve */
    double bgm_res;           /* its final relative residual */
    long bgm_total;           /* GMRES iterations since init (not saved) */
} skein_carpet;

/* Scratch of every carpet call; never read as results. */
typedef struct skein_carpet_work {
    double rhs[SKEIN_CARPET_SYS_MAX];
    double ux[SKEIN_CARPET_SRC_MAX], uy[SKEIN_CARPET_SRC_MAX], uz[SKEIN_CARPET_SRC_MAX];
    double cre[3][SKEIN_CARPET_COEF_MAX]; /* azimuthal Fourier coefficients, coarse + fine rings */
    double cim[3][SKEIN_CARPET_COEF_MAX];
    double vx[SKEIN_CARPET_MAX_INTERIOR], vy[SKEIN_CARPET_MAX_INTERIOR], vz[SKEIN_CARPET_MAX_INTERIOR];
    double p0[3][SKEIN_MAX_CARPET_NODES], k1[3][SKEIN_MAX_CARPET_NODES];
    double eold[SKEIN_MAX_CARPET_NODES];
    double fsub[3][SKEIN_MAX_CARPET_NODES]; /* fbar minus its mean normal part */
    double fscr[SKEIN_MAX_CARPET_NODES + 2 * SKEIN_CARPET_RINGS_CAP + 2]; /* filter scratch */
    double dpos[3 * SKEIN_MAX_CARPET_NODES], dpv[3 * SKEIN_MAX_CARPET_NODES]; /* defects: nodes, tangential P */
    skein_analysis_grid grid;             /* defects: the analysis grid on the wall */
    /* defect_quadrature: projections (6 (L + 1)^2), Legendre values ((L + 1)^2) and recurrence
     * (2 (L + 1)^2 + L + 1) of the filter degree L < rings, 2 rings^2 <= SKEIN_MAX_CARPET_NODES */
    double dqc[3 * SKEIN_MAX_CARPET_NODES];
    double dqp[SKEIN_MAX_CARPET_NODES / 2 + 1];
    double dqr[SKEIN_MAX_CARPET_NODES + SKEIN_CARPET_RINGS_CAP];
} skein_carpet_work;

/* Defaults: unit sphere, 24 rings (1152 nodes), mu = rho = k = 1, sigma0 = 1, chi = 0,
 * offset 0.1, no nucleus (radius 0.3, 8 rings when enabled), upsample 3, source_distance 4,
 * filter 2/3, interior 8 x 10 rings, dt 0.01, initial normal with perturbation 0.01, seed 1.
 * The host's INI defaults of the [carpet] keys are these values (tests/test_config.c). */
void skein_carpet_params_default(skein_carpet_params *p);

/* Largest stable dt of the explicit Heun step: the restoring term alone relaxes with rate k,
 * and Heun's amplification 1 - k dt + (k dt)^2 / 2 stays below 1 only for k dt < 2. Returns
 * 2 / restoring (HUGE_VAL for restoring = 0); init and step refuse dt >= this. */
double skein_carpet_max_dt(const skein_carpet_params *p);

/* Rings of the ring grid (2 r^2 nodes, r >= 4) nearest to `nodes`: the one rule by which a
 * host maps a node count to wall_rings / nucleus_rings (2700 -> 37 rings = 2738 nodes,
 * 900 -> 21 = 882). */
int skein_carpet_rings_for_nodes(long nodes);

/* Doubles of the system a run of these params needs: MFS (3 (Nw + Nn))^2 with Nw = 2
 * wall_rings^2 and Nn = 2 nucleus_rings^2 (0 without nucleus); BIE (M + 1) (n3^2 + 3 n3 nt)
 * with n3 = 3 (wall_rings + nucleus_rings), M the filter degree, plus for the coupled path
 * (nucleus off the axis or bie_coupled) the cross terms: 3 N_near x 6 (M + 1) nucleus_rings
 * (nucleus flow at the N_near wall nodes within 6 nucleus spacings of it) and
 * 2 x 3 Nc x 6 (M + 1) wall_rings (wall and S flow at the Nc = 2 (M + 1) nucleus_rings
 * collocation points), GMRES(SKEIN_GMRES_RESTART) work for 6 (M + 1) (wall_rings +
 * nucleus_rings) unknowns and scratch (about 290 MB at 2738 + 882 nodes); 0 for NULL. */
size_t skein_carpet_system_doubles(const skein_carpet_params *p);

/* Bytes of the struct types (for hosts that allocate them). */
size_t skein_carpet_bytes(void);
size_t skein_carpet_work_bytes(void);

/* Build the grids, the displaced sources, the interior point set and factorise the dense
 * system into `system` (system_len >= skein_carpet_system_doubles(p) doubles, caller-owned,
 * kept by c until deinit); sets t = 0, steps = 0 and the initial polarity of the params
 * (initial, perturbation, seed). Returns SKEIN_ERR_ARG (NULL, mu <= 0, offset <= 0, rings < 4,
 * non-positive axes, upsample out of range, negative rho/k, dt <= 0 or restoring x dt >= 2,
 * unknown initial, perturbation < 0, system_len too small),
 * SKEIN_ERR_LIMIT (2 rings^2 above SKEIN_MAX_CARPET_NODES / SKEIN_MAX_NUCLEUS_NODES, too
 * many interior points, rings > SKEIN_CARPET_RINGS_CAP), SKEIN_ERR_GEOMETRY (offset not
 * smaller than the smallest radius of curvature / 2, nucleus not inside S with a gap of
 * at least half an offset: every nucleus node inside the ellipsoid of semi-axes a_k - 1.5 offset;
 * solver = BIE with a wall not of revolution about x (axes[1] != axes[2])), SKEIN_ERR_SINGULAR (the collocation matrix). c must not be
 * moved while in use. Threads: via skein_port_parallel_for. */
skein_status skein_carpet_init(skein_carpet *c, const skein_carpet_params *p, double *system, size_t system_len,
                               skein_carpet_work *ws);

/* Accepts NULL; marks c unusable. */
void skein_carpet_deinit(skein_carpet *c);

/* Initial polarity: normal = inward normal tilted by `perturbation` (a deterministic
 * pseudo-random tangent field from seed plus a small l = 1 swirl about z of the same size,
 * so the twister has a seed); random = uniform random unit vectors (seeded) in the inward
 * half space; swirl_k = the unit azimuthal direction about axis k (e_k x r / |e_k x r|,
 * tangent, so it turns the fluid about +k; at the two poles of axis k, where it is undefined,
 * P = n). Clears the solution. SKEIN_ERR_ARG for NULL, unknown kind or perturbation < 0;
 * SKEIN_ERR_STATE before init. */
skein_status skein_carpet_set_polarity(skein_carpet *c, int kind, double perturbation, unsigned long seed);

/* Solve the flow for a prescribed stress jump fbar (per unit area of S, given at the wall
 * nodes: fbar_i acts at tip i), with the nucleus moving rigidly with velocity U and angular
 * velocity W about its centre (motion = {Ux,Uy,Uz,Wx,Wy,Wz}; NULL = at rest; ignored without
 * nucleus). Stores the source strengths and the wall shear d_n u. fbx..fbz: length nw.
 * SKEIN_ERR_ARG, SKEIN_ERR_STATE (before init), SKEIN_ERR_NAN (non-finite result). */
skein_status skein_carpet_solve_forcing(skein_carpet *c, skein_carpet_work *ws, const double *fbx,
                                        const double *fby, const double *fbz, const double motion[6]);

/* Solve the flow of the current polarity: fbar from P with the chi term made self-consistent
 * by fixed-point iteration on s_i = P.grad u.P (warm-started). It stops when the change
 * max |s_new - s_old| is below fixed_point_tol, or below fixed_point_floor while no longer
 * contracting (round-off floor), both relative to the larger of the wall shear and
 * rho (|sigma0| + |chi| k) / mu. SKEIN_ERR_NO_CONVERGENCE if neither happens in
 * fixed_point_max iterations (chi too large for this iteration; docs/carpet.md),
 * SKEIN_ERR_NAN, SKEIN_ERR_STATE. */
skein_status skein_carpet_solve(skein_carpet *c, skein_carpet_work *ws);

/* Velocity of the last solution at n points (SoA, u overwritten). MFS: spectrally accurate on
 * D and inside S; within about a quarter offset of S itself the smooth rule loses accuracy (1e-2
 * at l/4, O(1) on S: docs/validation.md (carpet section)). BIE: near-singular quadrature at any
 * point, also next to or on D, N and S; points on one ring about x given one after the other
 * share the work (~10 ms per ring near a surface). SKEIN_ERR_STATE if nothing was solved yet. */
skein_status skein_carpet_velocity(const skein_carpet *c, size_t n, const double *x, const double *y,
                                   const double *z, double *ux, double *uy, double *uz);

/* Wall shear d_n u (n inward; grad u = (d_n u) n^T on D) of the last solution at n points of
 * D with given unit inward normals (the same evaluation the Jeffery equation uses at the
 * nodes, here at any wall points, for tests). SKEIN_ERR_STATE if not solved. */
skein_status skein_carpet_wall_shear(const skein_carpet *c, size_t n, const double *x, const double *y,
                                     const double *z, const double *nx, const double *ny,
                                     const double *nz, double *gx, double *gy, double *gz);

/* One Heun step of length dt > 0 (two solves); renormalises P; t += dt, steps += 1. Leaves
 * the solution of the new P. SKEIN_ERR_ARG (dt <= 0 or restoring x dt >= 2), SKEIN_ERR_NAN,
 * plus solve's codes. */
skein_status skein_carpet_step(skein_carpet *c, skein_carpet_work *ws, double dt);

/* One step of the params' dt, shortened so as never to pass t_stop; when the step ends within
 * 1e-12 (1 + |t_stop|) of t_stop, t is set to t_stop exactly (output times land exactly, and
 * a resumed run replays the same steps). SKEIN_ERR_ARG unless t_stop > t; step's codes. */
skein_status skein_carpet_advance(skein_carpet *c, skein_carpet_work *ws, double t_stop);

/* Bytes of the saved state of c (depends on the grid: header + 4 Nw doubles); 0 before init. */
size_t skein_carpet_state_bytes(const skein_carpet *c);

/* Write the evolving state (t, dt, steps, P, the warm start the last solve began from, so a
 * load recomputes the same solution bits; format version
 * SKEIN_CARPET_STATE_VERSION, native byte order: the host's file framing records it) into
 * buf of exactly skein_carpet_state_bytes(c) bytes. SKEIN_ERR_ARG (NULL, wrong len),
 * SKEIN_ERR_STATE (before init). */
skein_status skein_carpet_save(const skein_carpet *c, void *buf, size_t len);

/* Load a state written by skein_carpet_save for the same grid into an initialised c; the
 * solution is recomputed on next use. SKEIN_ERR_ARG (NULL, wrong len), SKEIN_ERR_STATE
 * (before init), SKEIN_ERR_FORMAT (bad magic or version, another grid, non-finite values;
 * c is unchanged then). */
skein_status skein_carpet_load(skein_carpet *c, const void *buf, size_t len);

/* 1 if (x, y, z) is in the fluid: inside the wall and outside the nucleus; else 0. */
int skein_carpet_in_fluid(const skein_carpet *c, double x, double y, double z);

/* Polarity defects of the tangential polarity P - (n.P) n over the wall, by the analysis
 * module's finder (skein_analysis_find_defects: minima of |p| below half its maximum,
 * refined off the grid, classified by winding number) on an analysis grid of the wall with
 * the wall grid's resolution (capped by SKEIN_ANALYSIS_MAX_THETA/PHI) and a Gaussian kernel
 * of 1.5 node spacings. A bed that is normal to the wall (mean tilt below 1e-3) has no
 * defects (count 0). SKEIN_ERR_ARG, SKEIN_ERR_STATE, or the finder's codes. */
skein_status skein_carpet_defects(const skein_carpet *c, skein_carpet_work *ws, skein_analysis_defects *out);

/* Observables of the last solution (solves first if needed). */
skein_status skein_carpet_observe(skein_carpet *c, skein_carpet_work *ws, skein_carpet_obs *o);

/* Linear growth rate of the toroidal mode of degree l >= 1 about P = n in a SPHERE of radius
 * R with S at radius s = R - offset (docs/carpet.md):
 *     gamma_l = rho (sigma0 - chi k) (s/R)^(l+2) / mu - k.
 * Pure function of the params (shape must be a sphere; returns nan otherwise). */
double skein_carpet_toroidal_rate(const skein_carpet_params *p, int l);

/* Threshold activity sigma0 at which gamma_1 = 0 in a sphere: k (mu (R/s)^3 / rho + chi). */
double skein_carpet_threshold_activity(const skein_carpet_params *p);

/* ---- quadrature on ring grids (core/quad_ring.c) ---------------------------------------- */

/* skein_quad_gauss_legendre: include/skein_quad.h */

/* Ring grid on the ellipsoid centre + (a cos t, b sin t cos p, c sin t sin p): nt rings at
 * the Gauss-Legendre nodes of cos t, np azimuths p_j = 2 pi j / np; node k = i np + j.
 * Writes positions, the unit normal times `sign` (+1 outward, -1 inward) and area weights
 * (sum = area, spectrally accurate); any output pointer may be NULL. Optional mean (H) and
 * Gaussian (K) curvature (sphere: 1/R, 1/R^2). SKEIN_ERR_ARG for bad sizes or axes. */
skein_status skein_quad_ring_ellipsoid(const double axes[3], const double center[3], int nt, int np,
                                       double sign, double *x, double *y, double *z, double *nx,
                                       double *ny, double *nz, double *w, double *mean_curv,
                                       double *gauss_curv);

/* Band-limit a scalar field v (nt x np ring grid as above, np even <= 2 RINGS_CAP) to
 * spherical-harmonic degree <= lmax of the (t, p) parameterisation, in place; fields of
 * degree <= lmax pass unchanged to round-off. scratch: 2 nt (np/2 + 1) doubles.
 * SKEIN_ERR_ARG for bad sizes. */
skein_status skein_quad_ring_filter(int nt, int np, int lmax, double *v, double *scratch);

/* Lagrange interpolation matrix (m x n, row-major: out[i n + j]) from the n Gauss-Legendre
 * nodes xs to the m points xt, barycentric form. SKEIN_ERR_ARG for n < 1. */
skein_status skein_quad_lagrange_matrix(int n, const double *xs, int m, const double *xt, double *out);

#endif
