/* skein_cell.h: the cell model as `skein run` runs it: motor-loaded fibers clamped on the
 * attachment surface of a no-slip wall (or in free space), coupled through the Stokes flow
 * (skein_sim.h), with point forces and torques.
 *
 * Lifecycle: skein_cell_params_default -> set fields -> skein_cell_init (builds the wall and
 * its solver, places the anchors, perturbs the straight fibers, computes the step-0 flow and
 * the fixed lattice of flow samples) -> skein_cell_step ... -> skein_cell_observe at any
 * time -> skein_cell_deinit. skein_cell_save / skein_cell_load move the evolving state
 * through a caller buffer of skein_cell_state_size bytes (a checkpoint's payload).
 *
 * Geometry. The attachment surface is a sphere (radius), spheroid/ellipsoid (axes, x = long
 * axis) or a surface of revolution about x (the meridian samples profile_x, profile_r); the
 * wall quadrature surface is offset x that surface on a ring grid of about wall_nodes nodes.
 * Anchors: `count` fibers placed equal-area on the attachment surface, on the golden-spiral
 * lattice (fibonacci) or uniformly at random with min_spacing (random sequential adsorption,
 * seed stream 1), growing along the inward normal; the n_fixed fibers given explicitly come
 * first.
 *
 * Perturbation protocol (straight starts only): fiber i gets mode 1 of amplitude
 * perturbation x length in the direction th_i of the plane across its clamp direction plus
 * half as much mode 2 across it, th_i = 2 pi U(seed, stream 2, i): planar and whirling states
 * can both develop; a pure function of the seed.
 *
 * Observables (skein_cell_observe): elastic energy; the best-fit rigid rotation Omega of the
 * flow on a fixed lattice of about SKEIN_CELL_SAMPLE_TARGET points inside the attachment
 * surface (spacing cbrt(V / target) with V the volume of the ellipsoid of the wall's axes /
 * offset, unit weights, centre = the points' centroid), phi = angle of Omega to x, the
 * rigid-rotation energy fraction, kinetic energy per sample (with a nucleus, the lattice points
 * inside it are dropped); the flow is the one of the last
 * step (skein_sim.h). Without a wall there is no lattice and those values are NaN.
 *
 * Units: those of the inputs (the config's um, pN, s). Memory: skein_cell (state and
 * geometry) and skein_cell_work (scratch) are caller-owned structs sized by skein_config.h;
 * static storage works. The optional dense factor of an ellipsoidal wall is the caller's. */
#ifndef SKEIN_CELL_H
#define SKEIN_CELL_H

#include <stddef.h>
#include <stdint.h>
#include "skein_config.h"
#include "skein_status.h"
#include "skein_anchor.h"
#include "skein_fiber.h"
#include "skein_sim.h"
#include "skein_stokes.h"
#include "skein_wall.h"

/* Flow samples the observables' lattice aims at. */
#define SKEIN_CELL_SAMPLE_TARGET 1000

/* Attachment surface shapes ([periphery] shape). */
enum skein_cell_shape {
    SKEIN_CELL_SHAPE_NONE = 0, SKEIN_CELL_SHAPE_SPHERE, SKEIN_CELL_SHAPE_SPHEROID,
    SKEIN_CELL_SHAPE_ELLIPSOID, SKEIN_CELL_SHAPE_REVOLUTION
};
/* FIBONACCI: the golden-spiral lattice (chiral about x); RANDOM: uniform by area with
 * min_spacing; SPIRAL_RANDOM: the lattice mirrored about x for a random half of the seeds and
 * turned about x by a random angle (skein_cell_spiral_hand gives the seed's choice). */
enum skein_cell_placement { SKEIN_CELL_PLACE_FIBONACCI = 0, SKEIN_CELL_PLACE_RANDOM, SKEIN_CELL_PLACE_SPIRAL_RANDOM };

/* Why skein_cell_init failed (skein_cell.diag.fault); diag.index names the item. */
enum skein_cell_fault {
    SKEIN_CELL_FAULT_NONE = 0,
    SKEIN_CELL_FAULT_FIBER_PARAMS,   /* skein_fiber_params_check refused sim.fiber */
    SKEIN_CELL_FAULT_WALL_GRID,      /* wall_nodes gives no ring grid within the limits */
    SKEIN_CELL_FAULT_WALL_SHAPE,     /* bad axes / radius / profile */
    SKEIN_CELL_FAULT_WALL_SETUP,     /* the wall solver's setup failed */
    SKEIN_CELL_FAULT_POINT_FORCE,    /* point force `index` is not inside the wall */
    SKEIN_CELL_FAULT_NO_WALL,        /* count > 0 needs an attachment surface */
    SKEIN_CELL_FAULT_PLACEMENT,      /* the anchors do not fit (diag.area: surface area) */
    SKEIN_CELL_FAULT_FIXED_OUTSIDE,  /* fixed fiber `index`'s anchor is not inside the wall */
    SKEIN_CELL_FAULT_FIBERS,         /* skein_sim_init refused the fibers */
    SKEIN_CELL_FAULT_INITIAL,        /* n_initial does not match the fiber count */
    SKEIN_CELL_FAULT_FLOW,           /* the initial flow failed */
    SKEIN_CELL_FAULT_SAMPLES,        /* more lattice points than SKEIN_CELL_MAX_SAMPLES */
    SKEIN_CELL_FAULT_NEAR_WALL,      /* skein_sim_set_near_wall failed */
    SKEIN_CELL_FAULT_NUCLEUS_GRID,   /* nucleus_nodes gives a grid above SKEIN_MAX_NUCLEUS_NODES,
                                        or a bad centre / radius */
    SKEIN_CELL_FAULT_NUCLEUS_OUTSIDE,/* a nucleus node is not inside the wall (or no wall) */
    SKEIN_CELL_FAULT_NUCLEUS_FIBER,  /* fiber `index` starts within one nucleus spacing of it */
    SKEIN_CELL_FAULT_NUCLEUS_SETUP   /* skein_sim_set_nucleus failed (near-wall on: unsupported) */
};

typedef struct skein_cell_diag {
    int fault;            /* enum skein_cell_fault */
    skein_status status;  /* the status that caused it */
    long index;           /* point force / fixed fiber index, else -1 */
    double area;          /* PLACEMENT: area of the attachment surface */
} skein_cell_diag;

/* Parameters. Pointers are read during skein_cell_init only, except `dense`, which the
 * wall solver keeps (it must outlive the cell). */
typedef struct skein_cell_params {
    skein_sim_params sim;     /* fibers, dt controller, hydrodynamics, GMRES */
    double dt;                /* initial dt (default 0.01) */
    uint64_t seed;            /* placement and perturbation (default 1) */
    /* wall and attachment surface */
    int shape;                /* enum skein_cell_shape (default SPHERE) */
    double radius;            /* SPHERE (default 5) */
    double axes[3];           /* SPHEROID / ELLIPSOID semi-axes a b c (default 6 4 4) */
    size_t n_profile;         /* REVOLUTION: meridian samples x >= ... from pole to pole */
    const double *profile_x, *profile_r;
    long wall_nodes;          /* approximate wall quadrature nodes (default 2000) */
    double offset;            /* wall = offset x attachment surface, >= 1 (default 1.04) */
    skein_wall_dense *dense;  /* ELLIPSOID: dense LU storage if n fits (NULL: GMRES) */
    skein_sim_near *near;     /* near-wall evaluation grids ([periphery] near_wall = on; the
                                 caller's, must outlive the cell; NULL: off). After a load,
                                 skein_sim_sync_near(&c->sim, &w->sim) rebuilds them. */
    /* fibers */
    int count;                /* fibers placed on the attachment surface (default 0) */
    int placement;            /* enum skein_cell_placement (default FIBONACCI) */
    double min_spacing;       /* smallest anchor distance (default 0.1) */
    double perturbation;      /* protocol amplitude / length (default 1e-4) */
    int n_fixed;              /* explicit fibers first: anchors, directions, 3 doubles each */
    const double *fixed_anchors, *fixed_dirs;
    int n_initial;            /* > 0: start from these shapes (same nodes and length) instead of
                                 straight perturbed fibers; with count = n_fixed = 0 they also
                                 give the anchors, else n_initial must be count + n_fixed; their
                                 time history is dropped (the first step is backward Euler) */
    const skein_fiber *initial;
    /* a held no-slip nucleus (skein_nucleus.h; default off): a sphere of centre and radius on
       a ring grid of about nucleus_nodes nodes (default 0 0 0, 1, 400), inside the wall; every
       fiber must start at least one nucleus node spacing away from it */
    int has_nucleus;
    double nucleus_center[3], nucleus_radius;
    long nucleus_nodes;
    /* point forces and torques */
    size_t npf;
    skein_point_force pf[SKEIN_MAX_POINT_FORCES > 0 ? SKEIN_MAX_POINT_FORCES : 1];
} skein_cell_params;

typedef struct skein_cell {
    skein_cell_params p;      /* as given, pointers cleared */
    skein_sim sim;            /* fibers, t, dt, counters, the flow of the last step */
    int has_wall;
    skein_wall_geom wall;     /* wall quadrature surface */
    skein_wall_geom attach;   /* REVOLUTION: the attachment surface (anchors' map) */
    skein_wall_solver solver;
    int has_nucleus;
    skein_nucleus nucleus;    /* has_nucleus: its grid (the sim keeps a pointer to it) */
    size_t ns;                /* flow samples of the observables */
    double sx[SKEIN_CELL_MAX_SAMPLES], sy[SKEIN_CELL_MAX_SAMPLES], sz[SKEIN_CELL_MAX_SAMPLES];
    double center[3];         /* their centroid */
    skein_cell_diag diag;     /* of the last init */
} skein_cell;

/* Scratch; placement (init only) and the flow samples share the storage. */
typedef struct skein_cell_work {
    skein_sim_work sim;
    skein_wall_work wall;
    union {
        struct {
            skein_anchor_work table;
            skein_anchors anchors;
            double an[3 * SKEIN_MAX_FIBERS], dr[3 * SKEIN_MAX_FIBERS];
        } place;
        struct {
            double ux[SKEIN_CELL_MAX_SAMPLES], uy[SKEIN_CELL_MAX_SAMPLES], uz[SKEIN_CELL_MAX_SAMPLES];
        } flow;
    } u;
} skein_cell_work;

typedef struct skein_cell_observables {
    double energy;            /* sum of bending energies */
    double omega[3];          /* best-fit rigid rotation of the sampled flow (NaN: no samples) */
    double phi_deg;           /* angle of omega to x, 0..90 */
    double rigid_fraction;    /* rigid-rotation energy fraction */
    double flow_max_speed;    /* max |u| over the samples */
    double kinetic;           /* sum |u|^2 / 2 per sample */
    double max_speed;         /* max fiber node speed over the last step */
    double length_error;      /* max | |X_s| - 1 | */
    int gmres_iters;          /* of the last step */
    double tip[3];            /* plus end of fiber 0 (NaN without fibers) */
    double net_force[3];      /* sum of fiber and point forces on the fluid */
    long rejected;            /* rejected step attempts so far */
    double time_error;        /* the step controller's error estimate of the last accepted step
                                 (skein_sim.h; NaN when not estimated) */
    long time_rejected;       /* steps rejected by time_tol so far */
    double nucleus_force[3];  /* force of the flow on the nucleus (NaN without one) */
    double nucleus_torque[3]; /* its torque about the nucleus centre */
} skein_cell_observables;

/* Defaults (the INI defaults of `skein run`, tools/config.c): sim defaults of skein_sim.h,
 * dt 0.01, seed 1, sphere of radius 5 (axes 6 4 4), 2000 wall nodes, offset 1.04, no fibers,
 * fibonacci, min_spacing 0.1, perturbation 1e-4, no point forces (npf = 0; every slot zero,
 * acting from t_start = 0 to t_end = 1e300). tests/test_config.c checks every INI key. */
void skein_cell_params_default(skein_cell_params *p);

/* Set up the cell (see above). On failure c->diag says what (enum skein_cell_fault) and the
 * status is returned: SKEIN_ERR_ARG (NULL, bad value, n_initial mismatch), SKEIN_ERR_LIMIT
 * (counts above the compile-time maxima), SKEIN_ERR_GEOMETRY (an item outside the wall,
 * anchors that do not fit), SKEIN_ERR_UNSUPPORTED (count > 0 without a wall), or a status of
 * the wall setup or the first flow. */
skein_status skein_cell_init(skein_cell *c, skein_cell_work *w, const skein_cell_params *p);

/* One accepted step, never past t_stop (skein_sim_step). Without fibers (point forces only)
 * nothing moves: time advances by min(dt, t_stop - t) and the flow time follows. *bad_fiber
 * (may be NULL) names a fiber responsible for a failure. SKEIN_ERR_ARG for t_stop <= t;
 * with a nucleus SKEIN_ERR_GEOMETRY when the step took a node or plus end of fiber
 * *bad_fiber into it (the step is kept: the run cannot go on meaningfully). */
skein_status skein_cell_step(skein_cell *c, skein_cell_work *w, double t_stop, int *bad_fiber);

/* The observables of the current state (uses w's flow buffers). SKEIN_ERR_ARG for NULL. */
skein_status skein_cell_observe(const skein_cell *c, skein_cell_work *w, skein_cell_observables *o);

/* Velocity of the current flow at n points (skein_sim_flow). With a wall, SKEIN_ERR_GEOMETRY
 * and *bad = the index of the first point outside it (*bad = -1 otherwise; bad may be NULL). */
skein_status skein_cell_flow(const skein_cell *c, size_t n, const double *x, const double *y,
                             const double *z, double *ux, double *uy, double *uz, long *bad);

/* Points of the cubic lattice of spacing h inside the attachment surface (centred as the
 * observables' lattice; none without a wall): *count of them, written to x, y, z when those
 * are given and *count <= cap. SKEIN_ERR_LIMIT if they do not fit in cap. */
skein_status skein_cell_lattice(const skein_cell *c, double h, size_t cap, double *x, double *y,
                                double *z, size_t *count);

/* The geometry alone (no cell, no solver): the wall quadrature surface of p at `scale` x the
 * attachment surface (the wall: scale = p->offset; the attachment surface: 1), and the
 * anchors of p->count placed fibers as skein_cell_init places them (attach: scratch for a
 * surface of revolution). *fault (may be NULL) gets the enum skein_cell_fault of a failure.
 * Statuses as skein_cell_init's. Hosts use them to check a configuration before a run. */
skein_status skein_cell_wall_geometry(const skein_cell_params *p, double scale, skein_wall_geom *g, int *fault);
skein_status skein_cell_anchors(const skein_cell_params *p, skein_wall_geom *attach, skein_anchors *a,
                                skein_anchor_work *w, int *fault);
/* The lattice of SKEIN_CELL_PLACE_SPIRAL_RANDOM for a seed: mirrored (1) or not (0), and the
 * turn about x as a fraction of a full turn in [0, 1) (skein_anchor_spiral). */
void skein_cell_spiral_hand(uint64_t seed, int *mirror, double *turn);

/* Read-only views: time, the dt of the next step, accepted steps; the fibers; the wall
 * (NULL without one). */
double skein_cell_time(const skein_cell *c);
double skein_cell_dt(const skein_cell *c);
long skein_cell_steps(const skein_cell *c);
const skein_fiber_set *skein_cell_fibers(const skein_cell *c);
const skein_wall_geom *skein_cell_wall(const skein_cell *c);

/* Detach (the cell owns no resources). Accepts NULL. */
void skein_cell_deinit(skein_cell *c);

/* ---- state serialization ------------------------------------------------------------------ */

#define SKEIN_CELL_STATE_MAGIC 0x534b434cu /* "SKCL" */
#define SKEIN_CELL_STATE_VERSION 2u /* 2: every field starts 8-byte aligned */

/* What a state buffer holds (skein_cell_state_peek). */
typedef struct skein_cell_state_info {
    uint32_t version;
    int count, nodes;           /* fibers x nodes */
    double length;              /* fiber length */
    double t, dt, last_length_error;
    long steps, rejected;
    size_t fibers_offset;       /* byte offset of the count skein_fiber structs (a multiple of
                                   8: usable in place in a buffer aligned for double) */
} skein_cell_state_info;

/* Bytes of c's state: a header (magic, version, struct sizes, counts) then every field of
 * one table (core/cell/cell_state.c): the fibers, time, dt controller, counters and the
 * stored flow of the last step. The same table drives save, load and the determinism hash. */
size_t skein_cell_state_size(const skein_cell *c);

/* Write the state into buf (len must be skein_cell_state_size). SKEIN_ERR_ARG for NULL or
 * another len. */
skein_status skein_cell_save(const skein_cell *c, void *buf, size_t len);

/* Restore a state saved by a cell set up with the same parameters. SKEIN_ERR_FORMAT for
 * another magic, version, struct size, fiber count, node count, wall size or len (the cell is
 * unchanged); SKEIN_ERR_NAN for non-finite fibers (the cell may be partly overwritten: init
 * it again). */
skein_status skein_cell_load(skein_cell *c, const void *buf, size_t len);

/* Header of a state buffer, without a cell (skein perturb, initial states). SKEIN_ERR_FORMAT
 * for a foreign, truncated or inconsistent buffer. */
skein_status skein_cell_state_peek(const void *buf, size_t len, skein_cell_state_info *info);

/* ---- the spheroid protocol (`skein perturb`, docs/analysis.md) ---------------------------- */

/* Map the fibers of a sphere of attachment radius R onto the prolate spheroid of the same
 * area with aspect ratio `aspect` whose long axis (new x) is perpendicular to `axis` (new z):
 * ab = {a, b} its semi-axes, q the frame rotation (row-major), out[i] = fiber i carried by
 * the equal-area map and rotated rigidly (skein_analysis_perturb_fiber). Statuses of
 * skein_analysis_spheroid_equal_area, skein_analysis_perturb_frame,
 * skein_analysis_perturb_fiber (*bad = the failing fiber, may be NULL). */
skein_status skein_cell_spheroid_protocol(const skein_fiber *in, int count, int nodes, double R,
                                          double aspect, const double axis[3], skein_fiber *out,
                                          double ab[2], double q[9], int *bad);

#endif
