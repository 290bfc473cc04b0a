/* The fiber model of `skein run` and `skein sample`: clamped motor-loaded fibers (placed on
 * the attachment surface from [fibers], or explicit [fiber] sections, or an initial state
 * file) in a no-slip cell or free space, coupled through the Stokes flow by skein_sim
 * (include/skein_sim.h), with point forces/torques.
 *
 * Observables per output: elastic energy, the best-fit rigid rotation Omega of the flow on a
 * fixed lattice of ~SAMPLE_TARGET points inside the attachment surface (unit weights, centre =
 * their centroid), phi to the long axis x, the rigid-rotation energy fraction, max fiber
 * speed, length error, GMRES iterations, rejected steps, and the step controller's
 * time_error (of the last accepted step; nan when not estimated) and time_rejected (steps
 * rejected by time_tol so far). The flow is that of the last step (skein_sim.h). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "model.h"
#include "skein_anchor.h"
#include "skein_flowfit.h"
#include "skein_rng.h"
#include "skein_sim.h"
#include "fiber_state.h"
#include "fileio.h"
#include "vtk.h"
#include "wall_cfg.h"

#define SAMPLE_TARGET 1000

typedef struct cell_model {
    skein_sim *sim;
    skein_sim_work *work;
    skein_sim_near *near;         /* [periphery] near_wall = on */
    skein_tool_wall wall;
    skein_wall_geom *attach;      /* attachment surface (revolution: its meridian for anchors) */
    size_t ns;                    /* interior samples for Omega */
    double *px, *py, *pz, *ux, *uy, *uz;
    size_t nf;                    /* flow-frame lattice (output.flow_slices > 0) */
    double *fx, *fy, *fz, *fux, *fuy, *fuz;
    double center[3];
    int vtk_binary, flow_frames;
    long seed;
    char header[512];
} cell_model;

/* ---- geometry helpers ---------------------------------------------------------------------- */

static void revolution_map(const skein_surface *s, double u, double v, double X[3], double Xu[3],
                           double Xv[3])
{
    double x, r, dx, dr, cv = cos(v), sv = sin(v);
    skein_wall_meridian((const skein_wall_geom *)s->ctx, u, &x, &r, &dx, &dr);
    X[0] = x;
    X[1] = r * cv;
    X[2] = r * sv;
    Xu[0] = dx;
    Xu[1] = dr * cv;
    Xu[2] = dr * sv;
    Xv[0] = 0.0;
    Xv[1] = -r * sv;
    Xv[2] = r * cv;
}

/* The attachment surface as a map for anchor placement. */
static int attachment_surface(cell_model *m, const skein_cfg *cfg, skein_surface *s, char *err, size_t errlen)
{
    const skein_cfg_periphery *p = &cfg->periphery;
    skein_status st = SKEIN_ERR_UNSUPPORTED;
    if (p->shape == SKEIN_CFG_SHAPE_SPHERE)
        st = skein_surface_ellipsoid(s, p->radius, p->radius, p->radius);
    else if (p->shape == SKEIN_CFG_SHAPE_SPHEROID || p->shape == SKEIN_CFG_SHAPE_ELLIPSOID)
        st = skein_surface_ellipsoid(s, p->axes[0], p->axes[1], p->axes[2]);
    else if (p->shape == SKEIN_CFG_SHAPE_REVOLUTION) {
        int rc;
        m->attach = malloc(sizeof *m->attach);
        if (!m->attach) {
            snprintf(err, errlen, "out of memory");
            return 1;
        }
        if ((rc = skein_tool_wall_geometry(cfg, 1.0, m->attach, err, errlen)) != 0)
            return rc;
        memset(s, 0, sizeof *s);
        s->map = revolution_map;
        s->ctx = m->attach;
        s->axisymmetric = 1;
        st = SKEIN_OK;
    } else {
        snprintf(err, errlen, "%s: [fibers] count = %ld needs a wall to place them on ([periphery] shape = none); "
                 "give [fiber] sections instead", cfg->path, cfg->fibers.count);
        return 2;
    }
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: [periphery]: %s", cfg->path, skein_status_str(st));
        return 2;
    }
    return 0;
}

/* Is x inside the attachment surface scaled by f? (wall = offset x attachment) */
static int inside_scaled(const cell_model *m, const skein_cfg *cfg, double f, const double x[3])
{
    double k = cfg->periphery.offset / f;
    return m->wall.present && skein_wall_contains(m->wall.geom, k * x[0], k * x[1], k * x[2]);
}

/* Lattice points inside f x the attachment surface, about `target` of them (or exactly the
 * given spacing if h > 0). Fills (or counts, when xs == NULL) the points. */
static size_t lattice(const cell_model *m, const skein_cfg *cfg, double f, double h, double *xs, double *ys,
                      double *zs)
{
    const skein_wall_geom *g = m->wall.geom;
    double ext[3] = {g->axes[0], g->axes[1], g->axes[2]}, lo[3], x[3];
    long n[3], i, j, k;
    size_t cnt = 0;
    int a;
    if (g->shape == SKEIN_WALL_SHAPE_REVOLUTION) {
        double xmin = g->prof_x[0], xmax = g->prof_x[0];
        size_t q;
        for (q = 0; q < g->n_profile; q++) {
            xmin = fmin(xmin, g->prof_x[q]);
            xmax = fmax(xmax, g->prof_x[q]);
        }
        lo[0] = xmin / cfg->periphery.offset * f;
        ext[0] = 0.5 * (xmax - xmin);
    } else {
        lo[0] = -ext[0] / cfg->periphery.offset * f;
    }
    for (a = 0; a < 3; a++) {
        double half = ext[a] / cfg->periphery.offset * f;
        if (a > 0)
            lo[a] = -half;
        n[a] = (long)floor(2 * half / h) + 1;
        lo[a] += 0.5 * (2 * half - (double)(n[a] - 1) * h);
    }
    for (i = 0; i < n[0]; i++)
        for (j = 0; j < n[1]; j++)
            for (k = 0; k < n[2]; k++) {
                x[0] = lo[0] + (double)i * h;
                x[1] = lo[1] + (double)j * h;
                x[2] = lo[2] + (double)k * h;
                if (!inside_scaled(m, cfg, f, x))
                    continue;
                if (xs) {
                    xs[cnt] = x[0];
                    ys[cnt] = x[1];
                    zs[cnt] = x[2];
                }
                cnt++;
            }
    return cnt;
}

static int alloc6(size_t n, double **a, double **b, double **c, double **d, double **e, double **f)
{
    size_t z = n ? n : 1;
    *a = calloc(z, sizeof(double));
    *b = calloc(z, sizeof(double));
    *c = calloc(z, sizeof(double));
    *d = calloc(z, sizeof(double));
    *e = calloc(z, sizeof(double));
    *f = calloc(z, sizeof(double));
    return (*a && *b && *c && *d && *e && *f) ? 0 : -1;
}

static int make_samples(cell_model *m, const skein_cfg *cfg)
{
    const skein_wall_geom *g = m->wall.geom;
    double vol, h;
    size_t k;
    if (!m->wall.present)
        return 0;
    vol = 4.0 / 3.0 * 3.14159265358979323846 * g->axes[0] * g->axes[1] * g->axes[2] / pow(cfg->periphery.offset, 3);
    h = cbrt(vol / SAMPLE_TARGET);
    m->ns = lattice(m, cfg, 1.0, h, 0, 0, 0);
    if (alloc6(m->ns, &m->px, &m->py, &m->pz, &m->ux, &m->uy, &m->uz) != 0)
        return -1;
    lattice(m, cfg, 1.0, h, m->px, m->py, m->pz);
    m->center[0] = m->center[1] = m->center[2] = 0.0;
    for (k = 0; k < m->ns; k++) {
        m->center[0] += m->px[k];
        m->center[1] += m->py[k];
        m->center[2] += m->pz[k];
    }
    for (k = 0; m->ns && k < 3; k++)
        m->center[k] /= (double)m->ns;
    if (m->flow_frames) {
        h = 2.0 * g->axes[0] / cfg->periphery.offset / (double)(cfg->output.flow_resolution - 1);
        m->nf = lattice(m, cfg, 1.0, h, 0, 0, 0);
        if (alloc6(m->nf, &m->fx, &m->fy, &m->fz, &m->fux, &m->fuy, &m->fuz) != 0)
            return -1;
        lattice(m, cfg, 1.0, h, m->fx, m->fy, m->fz);
    }
    return 0;
}

/* ---- lifecycle ---------------------------------------------------------------------------- */

static void cm_destroy(void *self)
{
    cell_model *m = self;
    if (!m)
        return;
    free(m->sim);
    free(m->work);
    free(m->near);
    skein_tool_wall_free(&m->wall);
    free(m->attach);
    free(m->px); free(m->py); free(m->pz); free(m->ux); free(m->uy); free(m->uz);
    free(m->fx); free(m->fy); free(m->fz); free(m->fux); free(m->fuy); free(m->fuz);
    free(m);
}

static int fiber_params(const skein_cfg *cfg, skein_sim_params *sp, char *err, size_t errlen)
{
    skein_fiber_params *p = &sp->fiber;
    skein_status s;
    skein_sim_params_default(sp);
    p->length = cfg->fibers.length;
    p->nodes = (int)cfg->fibers.nodes;
    p->bending_rigidity = cfg->fibers.bending_rigidity;
    p->radius = cfg->fibers.radius;
    p->viscosity = cfg->fluid.viscosity;
    p->motor_force = cfg->fibers.motor_force;
    p->cargo_reaction = cfg->fibers.cargo_reaction ? 1 : 0;
    p->mobility = cfg->fibers.mobility == SKEIN_CFG_MOB_LEADING ? SKEIN_FIBER_MOB_LEADING : SKEIN_FIBER_MOB_SBT;
    p->time_order = (int)cfg->run.time_order;
    s = skein_fiber_params_check(p);
    if (s != SKEIN_OK) {
        snprintf(err, errlen, "%s: [fibers]: invalid parameters (%s; radius must be < length / sqrt(e))",
                 cfg->path, skein_status_str(s));
        return 2;
    }
    sp->stepper.dt_min = cfg->run.dt_min;
    sp->stepper.dt_max = cfg->run.dt_max;
    sp->stepper.length_tol = cfg->run.length_tol;
    sp->time_tol = cfg->run.time_tol;
    sp->stepper.adaptive = cfg->run.adaptive ? 1 : 0;
    sp->hydro = cfg->run.implicit_hydro == SKEIN_CFG_HYDRO_LAGGED ? SKEIN_HYDRO_LAGGED : SKEIN_HYDRO_IMPLICIT;
    sp->gmres_tol = cfg->run.gmres_tol;
    sp->summation = cfg->run.summation; /* same order as enum skein_summation */
    sp->summation_tol = cfg->run.summation_tol;
    return 0;
}

/* Anchors and directions of every fiber: [fiber] sections first, then [fibers] count placed
 * on the attachment surface. */
static int place_fibers(cell_model *m, const skein_cfg *cfg, double *an, double *dr, char *err, size_t errlen)
{
    long i, k, nfix = cfg->n_fiber;
    for (i = 0; i < nfix; i++)
        for (k = 0; k < 3; k++) {
            an[3 * i + k] = cfg->fiber[i].anchor[k];
            dr[3 * i + k] = cfg->fiber[i].direction[k];
        }
    if (cfg->fibers.count > 0) {
        skein_surface surf;
        skein_anchor_work *aw = malloc(sizeof *aw);
        skein_anchors *a = malloc(sizeof *a);
        skein_status st;
        int rc = (aw && a) ? attachment_surface(m, cfg, &surf, err, errlen) : 1;
        if (rc) {
            free(aw);
            free(a);
            if (rc == 1 && !*err)
                snprintf(err, errlen, "out of memory");
            return rc;
        }
        if (cfg->fibers.placement == SKEIN_CFG_PLACE_RANDOM)
            st = skein_anchor_random(&surf, (size_t)cfg->fibers.count, cfg->fibers.min_spacing,
                                     (uint64_t)cfg->run.seed, 0, a, aw);
        else
            st = skein_anchor_fibonacci(&surf, (size_t)cfg->fibers.count, cfg->fibers.min_spacing, a, aw);
        if (st == SKEIN_ERR_GEOMETRY) {
            double cap = skein_anchor_random_capacity(a->area, cfg->fibers.min_spacing);
            snprintf(err, errlen, "%s: [fibers] count = %ld do not fit on the attachment surface (area %.4g) at "
                     "min_spacing = %g: %s; at most about %.0f fit at random (random sequential adsorption), "
                     "or lower min_spacing", cfg->path, cfg->fibers.count, a->area, cfg->fibers.min_spacing,
                     cfg->fibers.placement == SKEIN_CFG_PLACE_RANDOM ? "random placement gave up" :
                     "the Fibonacci lattice is too dense", cap);
            free(aw);
            free(a);
            return 2;
        }
        for (i = 0; i < cfg->fibers.count; i++) {
            long j = nfix + i;
            an[3 * j] = a->x[i];
            an[3 * j + 1] = a->y[i];
            an[3 * j + 2] = a->z[i];
            dr[3 * j] = a->nx[i];
            dr[3 * j + 1] = a->ny[i];
            dr[3 * j + 2] = a->nz[i];
        }
        free(aw);
        free(a);
    }
    return 0;
}

static void perp_basis(const double d[3], double e1[3], double e2[3])
{
    double a[3] = {1, 0, 0}, dot, nrm;
    int k;
    if (fabs(d[0]) > 0.9) {
        a[0] = 0;
        a[1] = 1;
    }
    dot = a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
    for (k = 0; k < 3; k++)
        e1[k] = a[k] - dot * d[k];
    nrm = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (k = 0; k < 3; k++)
        e1[k] /= nrm;
    e2[0] = d[1] * e1[2] - d[2] * e1[1];
    e2[1] = d[2] * e1[0] - d[0] * e1[2];
    e2[2] = d[0] * e1[1] - d[1] * e1[0];
}

/* Tiny deterministic start: mode 1 in a seed-chosen direction plus half as much mode 2
 * across it, so planar and whirling states can both develop. */
static void perturb_fibers(skein_sim *s, const skein_cfg *cfg)
{
    int i, k;
    double amp = cfg->fibers.perturbation * cfg->fibers.length;
    if (!(amp > 0))
        return;
    for (i = 0; i < s->set.count; i++) {
        skein_fiber *f = &s->set.fiber[i];
        double e1[3], e2[3], a[3], b[3];
        double th = 6.283185307179586 * skein_rng_uniform((uint64_t)cfg->run.seed, 2, (uint64_t)i);
        perp_basis(f->dir, e1, e2);
        for (k = 0; k < 3; k++) {
            a[k] = cos(th) * e1[k] + sin(th) * e2[k];
            b[k] = -sin(th) * e1[k] + cos(th) * e2[k];
        }
        skein_fiber_add_mode(f, &s->set.disc, 1, amp, a);
        skein_fiber_add_mode(f, &s->set.disc, 2, 0.5 * amp, b);
    }
}

static int load_initial_state(cell_model *m, const skein_cfg *cfg, char *err, size_t errlen)
{
    char path[SKEIN_CFG_PATH_MAX + 64];
    skein_tool_fiber_state_header h;
    const skein_fiber *fib;
    unsigned char *buf = 0;
    skein_sim *s = m->sim;
    skein_cfg_resolve_path(cfg, cfg->fibers.initial_state, path, sizeof path);
    if (skein_tool_fiber_state_read(path, &h, &fib, &buf, err, errlen) != 0)
        return 2;
    if (h.count != s->set.count || h.nodes != s->set.disc.n || fabs(h.length - s->set.disc.length) > 1e-12 * h.length) {
        snprintf(err, errlen, "%s: initial state has %d fibers x %d nodes of length %g; the config asks for %d x %d of "
                 "length %g", path, (int)h.count, (int)h.nodes, h.length, s->set.count, s->set.disc.n,
                 s->set.disc.length);
        free(buf);
        return 2;
    }
    memcpy(s->set.fiber, fib, (size_t)h.count * sizeof(skein_fiber));
    free(buf);
    return 0;
}

static int cm_create(const skein_cfg *cfg, void **self, char *err, size_t errlen)
{
    cell_model *m;
    skein_sim_params sp;
    skein_point_force pf[SKEIN_MAX_POINT_FORCES > 0 ? SKEIN_MAX_POINT_FORCES : 1];
    double *an = 0, *dr = 0;
    long count, i;
    int rc;
    skein_status st;
    *self = 0;
    err[0] = 0;
    if ((rc = fiber_params(cfg, &sp, err, errlen)) != 0)
        return rc;
    count = cfg->n_fiber + cfg->fibers.count;
    if (cfg->fibers.initial_state[0] && cfg->fibers.count == 0 && cfg->n_fiber == 0) {
        /* the state file says how many: read its header first */
        char path[SKEIN_CFG_PATH_MAX + 64];
        skein_tool_fiber_state_header h;
        const skein_fiber *fib;
        unsigned char *buf = 0;
        skein_cfg_resolve_path(cfg, cfg->fibers.initial_state, path, sizeof path);
        if (skein_tool_fiber_state_read(path, &h, &fib, &buf, err, errlen) != 0)
            return 2;
        count = h.count;
        free(buf);
    }
    m = calloc(1, sizeof *m);
    if (!m || !(m->sim = malloc(sizeof *m->sim)) || !(m->work = malloc(sizeof *m->work)) ||
        !(an = calloc(3 * (size_t)(count + 1), sizeof(double))) || !(dr = calloc(3 * (size_t)(count + 1), sizeof(double)))) {
        snprintf(err, errlen, "out of memory for %ld fibers", count);
        rc = 1;
        goto fail;
    }
    m->vtk_binary = cfg->output.vtk_binary;
    m->flow_frames = cfg->output.flow_slices > 0;
    m->seed = cfg->run.seed;
    if ((rc = skein_tool_wall_prepare(cfg, &m->wall, err, errlen)) != 0)
        goto fail;
    for (i = 0; i < cfg->n_point_force; i++) {
        const skein_cfg_point_force *c = &cfg->point_force[i];
        memcpy(pf[i].position, c->position, sizeof pf[i].position);
        memcpy(pf[i].force, c->force, sizeof pf[i].force);
        memcpy(pf[i].torque, c->torque, sizeof pf[i].torque);
        pf[i].t_start = c->t_start;
        pf[i].t_end = c->t_end;
        if (m->wall.present && !skein_wall_contains(m->wall.geom, c->position[0], c->position[1], c->position[2])) {
            snprintf(err, errlen, "%s:%d: [point_force] position = %g %g %g is not inside the cell wall", cfg->path,
                     c->line, c->position[0], c->position[1], c->position[2]);
            rc = 2;
            goto fail;
        }
    }
    if (!cfg->fibers.initial_state[0] || cfg->fibers.count > 0 || cfg->n_fiber > 0)
        if ((rc = place_fibers(m, cfg, an, dr, err, errlen)) != 0)
            goto fail;
    for (i = 0; i < cfg->n_fiber; i++)
        if (m->wall.present && !skein_wall_contains(m->wall.geom, an[3 * i], an[3 * i + 1], an[3 * i + 2])) {
            snprintf(err, errlen, "%s:%d: [fiber] anchor = %g %g %g is not inside the cell wall", cfg->path,
                     cfg->fiber[i].line, an[3 * i], an[3 * i + 1], an[3 * i + 2]);
            rc = 2;
            goto fail;
        }
    if (cfg->fibers.initial_state[0] && cfg->fibers.count == 0 && cfg->n_fiber == 0)
        for (i = 0; i < count; i++)
            dr[3 * i + 2] = 1.0; /* placeholders, replaced by the state below */
    st = skein_sim_init(m->sim, m->work, &sp, (int)count, an, dr, m->wall.present ? m->wall.geom : 0,
                        m->wall.present ? m->wall.solver : 0, (size_t)cfg->n_point_force, pf, cfg->run.dt);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: setting up the fibers failed: %s", cfg->path, skein_status_str(st));
        rc = st == SKEIN_ERR_LIMIT || st == SKEIN_ERR_ARG ? 2 : 1;
        goto fail;
    }
    if (cfg->periphery.near_wall && m->wall.present) {
        if (!(m->near = malloc(sizeof *m->near))) {
            snprintf(err, errlen, "out of memory for the near-wall grids");
            rc = 1;
            goto fail;
        }
        st = skein_sim_set_near_wall(m->sim, m->work, m->near);
        if (st != SKEIN_OK) {
            snprintf(err, errlen, "%s: near-wall setup failed: %s", cfg->path, skein_status_str(st));
            rc = 1;
            goto fail;
        }
    }
    if (cfg->fibers.initial_state[0]) {
        if ((rc = load_initial_state(m, cfg, err, errlen)) != 0)
            goto fail;
    } else {
        perturb_fibers(m->sim, cfg);
    }
    st = skein_sim_refresh_flow(m->sim, m->work);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: the initial flow failed: %s", cfg->path, skein_status_str(st));
        rc = 1;
        goto fail;
    }
    if (make_samples(m, cfg) != 0) {
        snprintf(err, errlen, "out of memory for flow samples");
        rc = 1;
        goto fail;
    }
    snprintf(m->header, sizeof m->header, "%s,tip_x,tip_y,tip_z,rigid_fraction,flow_max_speed,kinetic_energy,"
             "net_force_x,net_force_y,net_force_z,rejected_steps,time_error,time_rejected", SKEIN_SERIES_COMMON);
    free(an);
    free(dr);
    *self = m;
    return 0;
fail:
    free(an);
    free(dr);
    cm_destroy(m);
    return rc;
}

/* ---- stepping and observables -------------------------------------------------------------- */

static skein_status cm_step(void *self, double t_stop, char *err, size_t errlen)
{
    cell_model *m = self;
    skein_sim *s = m->sim;
    int bad = -1;
    skein_status st;
    if (s->set.count == 0) {
        /* nothing moves (point forces only): time advances in steps of dt */
        double dt = fmin(s->set.dt, t_stop - s->set.t);
        s->set.t = s->set.t + dt >= t_stop ? t_stop : s->set.t + dt;
        s->set.steps++;
        s->flow_t = s->set.t;
        return SKEIN_OK;
    }
    st = skein_sim_step(s, m->work, t_stop, &bad);
    if (st != SKEIN_OK)
        snprintf(err, errlen, "step %ld, t = %.9g, dt = %.3g, fiber %d: %s (%s); state kept at the last accepted "
                 "step", s->set.steps, s->set.t, s->set.dt, bad, skein_status_str(st),
                 st == SKEIN_ERR_DT_MIN ? "length error above length_tol or GMRES failure at every dt down to dt_min"
                                        : "see the status");
    return st;
}

static double cm_time(const void *self) { return ((const cell_model *)self)->sim->set.t; }
static double cm_dt(const void *self) { return ((const cell_model *)self)->sim->set.dt; }
static long cm_steps(const void *self) { return ((const cell_model *)self)->sim->set.steps; }
static const char *cm_header(const void *self) { return ((const cell_model *)self)->header; }

static int cm_row(void *self, char *buf, size_t len)
{
    cell_model *m = self;
    skein_sim *s = m->sim;
    skein_rigid_fit fit;
    double tip[3] = {NAN, NAN, NAN}, F[3];
    int k, have = 0;
    fit.omega[0] = fit.omega[1] = fit.omega[2] = NAN;
    fit.phi_deg = fit.fraction = fit.max_speed = fit.kinetic = NAN;
    if (m->ns >= 3 && skein_sim_flow(s, m->ns, m->px, m->py, m->pz, m->ux, m->uy, m->uz) == SKEIN_OK &&
        skein_flow_rigid_fit(m->ns, m->px, m->py, m->pz, 0, m->ux, m->uy, m->uz, m->center, &fit) == SKEIN_OK)
        have = 1;
    if (!have) {
        fit.omega[0] = fit.omega[1] = fit.omega[2] = NAN;
        fit.phi_deg = fit.fraction = fit.max_speed = fit.kinetic = NAN;
    }
    if (s->set.count > 0)
        skein_fiber_tip(&s->set.disc, &s->set.fiber[0], tip);
    skein_sim_net_force(s, F);
    k = snprintf(buf, len, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                 "%.17g,%.17g,%.17g,%ld,%.17g,%ld",
                 skein_fiber_set_energy(&s->set), fit.omega[0], fit.omega[1], fit.omega[2], fit.phi_deg,
                 skein_fiber_set_max_speed(&s->set), skein_fiber_set_length_error(&s->set), s->gmres_iters,
                 tip[0], tip[1], tip[2], fit.fraction, fit.max_speed, m->ns ? fit.kinetic / (double)m->ns : NAN,
                 F[0], F[1], F[2], s->set.rejected, s->time_error, s->time_rejected);
    return (k < 0 || (size_t)k >= len) ? -1 : 0;
}

/* ---- frames ---------------------------------------------------------------------------------- */

static int write_poly(const char *dir, const char *stem, long index, const skein_vtk_poly *poly, int binary,
                      char *err, size_t errlen)
{
    char name[64], path[1200];
    if (index >= 0)
        snprintf(name, sizeof name, "%s_%06ld.vtp", stem, index);
    else
        snprintf(name, sizeof name, "%s.vtp", stem);
    if (skein_tool_path_join(path, sizeof path, dir, name) != 0) {
        snprintf(err, errlen, "%s: path too long", dir);
        return -1;
    }
    return skein_vtk_write(path, poly, binary, err, errlen);
}

static int fibers_frame(cell_model *m, const char *frames_dir, long index, char *err, size_t errlen)
{
    const skein_fiber_set *s = &m->sim->set;
    int n = s->disc.n, np = n + 2, i, p, k;
    long npts = (long)s->count * np;
    size_t nz = (size_t)(npts > 0 ? npts : 1), nc = (size_t)(s->count > 0 ? s->count : 1);
    double *pts = malloc(3 * nz * sizeof(double)), *tan = malloc(3 * nz * sizeof(double));
    double *ten = malloc(nz * sizeof(double)), *curv = malloc(nz * sizeof(double)), *arc = malloc(nz * sizeof(double));
    double *vel = malloc(3 * nz * sizeof(double));
    double *id = malloc(nc * sizeof(double)), *tipd = malloc(3 * nc * sizeof(double)), *pol = malloc(3 * nc * sizeof(double));
    long *conn = malloc(nz * sizeof(long)), *off = malloc(nc * sizeof(long));
    double buf[3 * SKEIN_FIBER_POINTS];
    skein_vtk_poly poly;
    int rc = -1;
    if (!pts || !tan || !ten || !curv || !arc || !vel || !conn || !off || !id || !tipd || !pol) {
        snprintf(err, errlen, "%s: out of memory for frame %ld", frames_dir, index);
        goto done;
    }
    for (i = 0; i < s->count; i++) {
        const skein_fiber *f = &s->fiber[i];
        long base = (long)i * np;
        double d[3], dn;
        skein_fiber_eval(&s->disc, f, 0, pts + 3 * base);
        skein_fiber_eval(&s->disc, f, 1, tan + 3 * base);
        skein_fiber_eval(&s->disc, f, 2, buf);
        for (p = 0; p < np; p++)
            curv[base + p] = sqrt(buf[3 * p] * buf[3 * p] + buf[3 * p + 1] * buf[3 * p + 1] + buf[3 * p + 2] * buf[3 * p + 2]);
        skein_fiber_tension_points(&s->disc, f, ten + base);
        skein_fiber_velocity_points(&s->disc, f, vel + 3 * base);
        for (p = 0; p < np; p++) {
            arc[base + p] = s->disc.s[p];
            conn[base + p] = base + p;
        }
        off[i] = base + np;
        id[i] = i;
        for (k = 0; k < 3; k++)
            d[k] = tipd[3 * i + k] = pts[3 * (base + np - 1) + k] - f->anchor[k];
        /* polarity p = (I - n n) (X(L) - X(0)) / L with n the clamp direction */
        dn = d[0] * f->dir[0] + d[1] * f->dir[1] + d[2] * f->dir[2];
        for (k = 0; k < 3; k++)
            pol[3 * i + k] = (d[k] - dn * f->dir[k]) / s->disc.length;
    }
    skein_vtk_poly_init(&poly);
    poly.n_points = npts;
    poly.points = pts;
    poly.n_lines = s->count;
    poly.line_conn = conn;
    poly.line_offsets = off;
    skein_vtk_add_point_data(&poly, "tension", 1, ten);
    skein_vtk_add_point_data(&poly, "curvature", 1, curv);
    skein_vtk_add_point_data(&poly, "arclength", 1, arc);
    skein_vtk_add_point_data(&poly, "tangent", 3, tan);
    skein_vtk_add_point_data(&poly, "velocity", 3, vel);
    skein_vtk_add_cell_data(&poly, "fiber_id", 1, id);
    skein_vtk_add_cell_data(&poly, "tip_displacement", 3, tipd);
    skein_vtk_add_cell_data(&poly, "polarity", 3, pol);
    rc = write_poly(frames_dir, "fibers", index, &poly, m->vtk_binary, err, errlen);
done:
    free(pts); free(tan); free(ten); free(curv); free(arc); free(vel); free(conn); free(off); free(id); free(tipd); free(pol);
    return rc;
}

static int flow_frame(cell_model *m, const char *frames_dir, long index, char *err, size_t errlen)
{
    double *pts = malloc(3 * (m->nf ? m->nf : 1) * sizeof(double)), *vel = malloc(3 * (m->nf ? m->nf : 1) * sizeof(double));
    skein_vtk_poly poly;
    int rc = -1;
    if (!pts || !vel) {
        snprintf(err, errlen, "out of memory for flow frame");
        goto done;
    }
    if (skein_sim_flow(m->sim, m->nf, m->fx, m->fy, m->fz, m->fux, m->fuy, m->fuz) != SKEIN_OK) {
        snprintf(err, errlen, "flow evaluation for frame %ld failed", index);
        goto done;
    }
    skein_vtk_interleave(m->nf, m->fx, m->fy, m->fz, pts);
    skein_vtk_interleave(m->nf, m->fux, m->fuy, m->fuz, vel);
    skein_vtk_poly_init(&poly);
    poly.n_points = (long)m->nf;
    poly.points = pts;
    skein_vtk_add_point_data(&poly, "velocity", 3, vel);
    rc = write_poly(frames_dir, "flow", index, &poly, m->vtk_binary, err, errlen);
done:
    free(pts);
    free(vel);
    return rc;
}

static int wall_write(cell_model *m, const char *dir, long index, char *err, size_t errlen);

static int cm_frame(void *self, const char *frames_dir, long index, char *err, size_t errlen)
{
    cell_model *m = self;
    if (fibers_frame(m, frames_dir, index, err, errlen) != 0 || wall_write(m, frames_dir, index, err, errlen) != 0)
        return -1;
    return m->flow_frames && m->nf ? flow_frame(m, frames_dir, index, err, errlen) : 0;
}

/* wall.vtp (index < 0) and frames/wall_NNNNNN.vtp: the wall quadrature surface as quads of
 * its ring grid (plus a polygon cap at each pole), with outward normals and quadrature
 * weights; a frame adds the wall's double-layer density q of the frame's flow (um/s). */
static int wall_write(cell_model *m, const char *dir, long index, char *err, size_t errlen)
{
    const skein_wall_geom *g = m->wall.geom;
    size_t n;
    long nq, r, a, c = 0, o = 0, *conn, *off;
    int nr, na, rc;
    double *pts, *nrm, *q;
    skein_vtk_poly poly;
    if (!m->wall.present)
        return 0;
    n = g->n;
    nr = g->n_rings;
    na = g->n_az;
    nq = (long)(nr - 1) * na + 2;
    pts = malloc(3 * n * sizeof(double));
    nrm = malloc(3 * n * sizeof(double));
    q = malloc(3 * n * sizeof(double));
    conn = malloc((size_t)(4 * nq + 2 * na) * sizeof(long));
    off = malloc((size_t)nq * sizeof(long));
    if (!pts || !nrm || !q || !conn || !off) {
        free(pts); free(nrm); free(q); free(conn); free(off);
        snprintf(err, errlen, "out of memory for wall.vtp");
        return -1;
    }
    skein_vtk_interleave(n, g->x, g->y, g->z, pts);
    skein_vtk_interleave(n, g->nx, g->ny, g->nz, nrm);
    skein_vtk_interleave(n, m->sim->qx, m->sim->qy, m->sim->qz, q);
    for (r = 0; r + 1 < nr; r++)
        for (a = 0; a < na; a++) {
            long a1 = (a + 1) % na;
            conn[c++] = r * na + a;
            conn[c++] = r * na + a1;
            conn[c++] = (r + 1) * na + a1;
            conn[c++] = (r + 1) * na + a;
            off[o++] = c;
        }
    for (a = 0; a < na; a++)
        conn[c++] = a;
    off[o++] = c;
    for (a = na - 1; a >= 0; a--)
        conn[c++] = (long)(nr - 1) * na + a;
    off[o++] = c;
    skein_vtk_poly_init(&poly);
    poly.n_points = (long)n;
    poly.points = pts;
    poly.n_polys = o;
    poly.poly_conn = conn;
    poly.poly_offsets = off;
    skein_vtk_add_point_data(&poly, "normal", 3, nrm);
    skein_vtk_add_point_data(&poly, "weight", 1, g->w);
    if (index >= 0)
        skein_vtk_add_point_data(&poly, "density", 3, q);
    rc = write_poly(dir, "wall", index, &poly, m->vtk_binary, err, errlen);
    free(pts); free(nrm); free(q); free(conn); free(off);
    return rc;
}

static int cm_static(void *self, const char *dir, char *err, size_t errlen)
{
    return wall_write(self, dir, -1, err, errlen);
}

/* ---- state -------------------------------------------------------------------------------- */

/* Stored flow of the last step after the fibers: counts, gmres statistics, flow_t, then the
 * source positions/forces and the wall density. */
/* The step controller's state (skein_sim.h): time_error, time_rejected and each fiber's
 * level t^{n-2} (dt_prev2, tip_c_prev2, w_prev2), after the flow; a resumed run then
 * chooses the same dt sequence. */
static size_t ctrl_bytes(const skein_sim *s)
{
    size_t c = (size_t)s->set.count;
    return 2 * sizeof(double) + c * (4 + 3 * (size_t)s->set.disc.n) * sizeof(double);
}

static unsigned char *put(unsigned char *p, const void *src, size_t n);
static const unsigned char *get(const unsigned char *p, void *dst, size_t n);

static void ctrl_save(const skein_sim *s, unsigned char *p)
{
    double misc[2];
    int i, n3 = 3 * s->set.disc.n;
    misc[0] = s->time_error;
    misc[1] = (double)s->time_rejected;
    p = put(p, misc, sizeof misc);
    p = put(p, s->dt_prev2, (size_t)s->set.count * sizeof(double));
    for (i = 0; i < s->set.count; i++) {
        p = put(p, s->tip_c_prev2[i], 3 * sizeof(double));
        p = put(p, s->w_prev2[i], (size_t)n3 * sizeof(double));
    }
}

static void ctrl_load(skein_sim *s, const unsigned char *p)
{
    double misc[2];
    int i, n3 = 3 * s->set.disc.n;
    p = get(p, misc, sizeof misc);
    s->time_error = misc[0];
    s->time_rejected = (long)misc[1];
    p = get(p, s->dt_prev2, (size_t)s->set.count * sizeof(double));
    for (i = 0; i < s->set.count; i++) {
        p = get(p, s->tip_c_prev2[i], 3 * sizeof(double));
        p = get(p, s->w_prev2[i], (size_t)n3 * sizeof(double));
    }
}

static size_t flow_bytes(const cell_model *m)
{
    size_t nw = m->wall.present ? m->wall.geom->n : 0;
    return 4 * sizeof(double) + 6 * m->sim->nsrc * sizeof(double) + 3 * nw * sizeof(double) + ctrl_bytes(m->sim);
}

static size_t cm_state_bytes(const void *self)
{
    const cell_model *m = self;
    return sizeof(skein_tool_fiber_state_header) + (size_t)m->sim->set.count * sizeof(skein_fiber) + flow_bytes(m);
}

static unsigned char *put(unsigned char *p, const void *src, size_t n)
{
    memcpy(p, src, n);
    return p + n;
}

static int cm_save(const void *self, unsigned char *buf, size_t len)
{
    const cell_model *m = self;
    const skein_sim *s = m->sim;
    skein_tool_fiber_state_header h;
    size_t nw = m->wall.present ? m->wall.geom->n : 0, N = s->nsrc;
    double misc[4];
    unsigned char *p = buf;
    if (len != cm_state_bytes(self))
        return -1;
    memset(&h, 0, sizeof h);
    h.magic = SKEIN_FIBER_STATE_MAGIC;
    h.version = SKEIN_FIBER_STATE_VERSION;
    h.nodes = s->set.disc.n;
    h.count = s->set.count;
    h.fiber_bytes = sizeof(skein_fiber);
    h.t = s->set.t;
    h.dt = s->set.dt;
    h.last_length_error = s->set.last_length_error;
    h.length = s->set.disc.length;
    h.steps = s->set.steps;
    h.rejected = s->set.rejected;
    h.flow_bytes = flow_bytes(m);
    p = put(p, &h, sizeof h);
    p = put(p, s->set.fiber, (size_t)s->set.count * sizeof(skein_fiber));
    misc[0] = (double)N;
    misc[1] = (double)s->gmres_iters;
    misc[2] = s->gmres_residual;
    misc[3] = s->flow_t;
    p = put(p, misc, sizeof misc);
    p = put(p, s->sx, N * sizeof(double));
    p = put(p, s->sy, N * sizeof(double));
    p = put(p, s->sz, N * sizeof(double));
    p = put(p, s->fx, N * sizeof(double));
    p = put(p, s->fy, N * sizeof(double));
    p = put(p, s->fz, N * sizeof(double));
    p = put(p, s->qx, nw * sizeof(double));
    p = put(p, s->qy, nw * sizeof(double));
    p = put(p, s->qz, nw * sizeof(double));
    ctrl_save(s, p);
    return 0;
}

static const unsigned char *get(const unsigned char *p, void *dst, size_t n)
{
    memcpy(dst, p, n);
    return p + n;
}

static int cm_load(void *self, const unsigned char *buf, size_t len)
{
    cell_model *m = self;
    skein_sim *s = m->sim;
    skein_tool_fiber_state_header h;
    const skein_fiber *fib;
    const unsigned char *flow, *p;
    size_t nw = m->wall.present ? m->wall.geom->n : 0, N;
    double misc[4];
    char err[256];
    int i;
    if (len != cm_state_bytes(self) || skein_tool_fiber_state_parse(buf, len, &h, &fib, &flow, err, sizeof err) != 0)
        return -1;
    if (h.count != s->set.count || h.nodes != s->set.disc.n || h.flow_bytes != flow_bytes(m) || !flow)
        return -1;
    p = get(flow, misc, sizeof misc);
    N = (size_t)misc[0];
    if (N != s->nsrc)
        return -1;
    memcpy(s->set.fiber, fib, (size_t)h.count * sizeof(skein_fiber));
    for (i = 0; i < s->set.count; i++)
        if (!isfinite(skein_fiber_length_error(&s->set.disc, &s->set.fiber[i])))
            return -1;
    s->set.t = h.t;
    s->set.dt = h.dt;
    s->set.last_length_error = h.last_length_error;
    s->set.steps = (long)h.steps;
    s->set.rejected = (long)h.rejected;
    s->gmres_iters = (int)misc[1];
    s->gmres_residual = misc[2];
    s->flow_t = misc[3];
    p = get(p, s->sx, N * sizeof(double));
    p = get(p, s->sy, N * sizeof(double));
    p = get(p, s->sz, N * sizeof(double));
    p = get(p, s->fx, N * sizeof(double));
    p = get(p, s->fy, N * sizeof(double));
    p = get(p, s->fz, N * sizeof(double));
    p = get(p, s->qx, nw * sizeof(double));
    p = get(p, s->qy, nw * sizeof(double));
    p = get(p, s->qz, nw * sizeof(double));
    ctrl_load(s, p);
    return skein_sim_sync_near(s, m->work) == SKEIN_OK ? 0 : -1;
}

/* ---- sample ---------------------------------------------------------------------------------- */

static int cm_sample(void *self, size_t n, const double *x, const double *y, const double *z, double *ux,
                     double *uy, double *uz, long *bad, char *err, size_t errlen)
{
    cell_model *m = self;
    size_t k;
    skein_status st;
    *bad = -1;
    if (m->wall.present)
        for (k = 0; k < n; k++)
            if (!skein_wall_contains(m->wall.geom, x[k], y[k], z[k])) {
                *bad = (long)k;
                snprintf(err, errlen, "point (%.17g, %.17g, %.17g) is not inside the wall", x[k], y[k], z[k]);
                return 2;
            }
    st = skein_sim_flow(m->sim, n, x, y, z, ux, uy, uz);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "flow evaluation failed: %s", skein_status_str(st));
        return 1;
    }
    return 0;
}

const skein_model_ops skein_model_cell = {
    "fibers", cm_create, cm_destroy, cm_step, cm_time, cm_dt, cm_steps, cm_header, cm_row,
    cm_frame, cm_static, cm_state_bytes, cm_save, cm_load, cm_sample,
};
