/* The fiber model for `skein run`: clamped elastic fibers (explicit [fiber] sections and
 * [fibers] count placed on a sphere), uncoupled from each other, moved by the flow of the
 * [point_force] sections (free-space Stokeslets and rotlets). The wall and fiber-fiber
 * hydrodynamics come with the coupled solver (issue 5). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "model.h"
#include "skein_fiber.h"
#include "skein_stokes.h"
#include "fileio.h"
#include "vtk.h"

typedef struct fiber_model {
    skein_fiber_set *set;
    skein_fiber_workspace *ws;
    double *u;                  /* 3n per fiber, node-major xyz (the core's layout) */
    double *tx, *ty, *tz, *ux, *uy, *uz; /* structure-of-arrays copies for the kernels */
    size_t n_targets;
    int n_pf;
    skein_point_force pf[SKEIN_MAX_POINT_FORCES > 0 ? SKEIN_MAX_POINT_FORCES : 1];
    double mu;
    int vtk_binary;
    char header[256];
} fiber_model;

static void fm_destroy(void *self)
{
    fiber_model *m = (fiber_model *)self;
    if (!m)
        return;
    free(m->set);
    free(m->ws);
    free(m->u);
    free(m->tx);
    free(m->ty);
    free(m->tz);
    free(m->ux);
    free(m->uy);
    free(m->uz);
    free(m);
}

/* Deterministic per-fiber number in [0, 1) from the seed (splitmix64). */
static double unit_hash(long seed, long i)
{
    uint64_t z = (uint64_t)seed * 0x9E3779B97F4A7C15ULL + (uint64_t)i * 0xBF58476D1CE4E5B9ULL + 1;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

/* Two unit vectors perpendicular to d. */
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

static int fm_create(const skein_cfg *cfg, void **self, char *err, size_t errlen)
{
    fiber_model *m;
    skein_fiber_params p;
    skein_fiber_stepper st;
    double *anchors = NULL, *dirs = NULL;
    long count, i;
    int n, k;
    skein_status s;
    *self = NULL;
    count = cfg->n_fiber + cfg->fibers.count;
    if (count > SKEIN_MAX_FIBERS) {
        snprintf(err, errlen, "%s: %ld fibers, above SKEIN_MAX_FIBERS = %d", cfg->path, count, SKEIN_MAX_FIBERS);
        return 2;
    }
    if (cfg->fibers.count > 0 && cfg->periphery.shape != SKEIN_CFG_SHAPE_SPHERE) {
        snprintf(err, errlen, "%s: [fibers] count = %ld needs [periphery] shape = sphere to place anchors "
                 "(other shapes: use [fiber] sections)", cfg->path, cfg->fibers.count);
        return 2;
    }
    if (cfg->periphery.shape != SKEIN_CFG_SHAPE_NONE)
        fprintf(stderr, "skein run: warning: the fiber model does not couple the wall yet (issue 5): "
                        "fibers feel only the point forces\n");
    skein_fiber_params_default(&p);
    p.length = cfg->fibers.length;
    p.nodes = (int)cfg->fibers.nodes;
    p.bending_rigidity = cfg->fibers.bending_rigidity;
    p.radius = cfg->fibers.radius;
    p.viscosity = cfg->fluid.viscosity;
    p.motor_force = cfg->fibers.motor_force;
    p.cargo_reaction = cfg->fibers.cargo_reaction ? 1 : 0;
    p.mobility = cfg->fibers.mobility == SKEIN_CFG_MOB_LEADING ? SKEIN_FIBER_MOB_LEADING : SKEIN_FIBER_MOB_SBT;
    s = skein_fiber_params_check(&p);
    if (s != SKEIN_OK) {
        snprintf(err, errlen, "%s: [fibers]: invalid parameters (%s; radius must be < length / sqrt(e))", cfg->path,
                 skein_status_str(s));
        return 2;
    }
    skein_fiber_stepper_default(&st);
    st.dt_min = cfg->run.dt_min;
    st.dt_max = cfg->run.dt_max;
    st.length_tol = cfg->run.length_tol;
    st.adaptive = cfg->run.adaptive ? 1 : 0;

    m = (fiber_model *)calloc(1, sizeof *m);
    if (!m)
        goto oom;
    m->set = (skein_fiber_set *)calloc(1, sizeof *m->set);
    m->ws = (skein_fiber_workspace *)calloc(1, sizeof *m->ws);
    n = p.nodes;
    m->n_targets = (size_t)(count > 0 ? count : 1) * (size_t)n;
    m->u = (double *)calloc(3 * m->n_targets, sizeof(double));
    m->tx = (double *)calloc(m->n_targets, sizeof(double));
    m->ty = (double *)calloc(m->n_targets, sizeof(double));
    m->tz = (double *)calloc(m->n_targets, sizeof(double));
    m->ux = (double *)calloc(m->n_targets, sizeof(double));
    m->uy = (double *)calloc(m->n_targets, sizeof(double));
    m->uz = (double *)calloc(m->n_targets, sizeof(double));
    anchors = (double *)calloc(3 * (size_t)(count > 0 ? count : 1), sizeof(double));
    dirs = (double *)calloc(3 * (size_t)(count > 0 ? count : 1), sizeof(double));
    if (!m->set || !m->ws || !m->u || !m->tx || !m->ty || !m->tz || !m->ux || !m->uy || !m->uz || !anchors || !dirs)
        goto oom;
    for (i = 0; i < cfg->n_fiber; i++)
        for (k = 0; k < 3; k++) {
            anchors[3 * i + k] = cfg->fiber[i].anchor[k];
            dirs[3 * i + k] = cfg->fiber[i].direction[k];
        }
    for (i = 0; i < cfg->fibers.count; i++) {
        /* Fibonacci lattice on the attachment sphere, clamped along the inward normal */
        long j = cfg->n_fiber + i;
        double z = 1.0 - 2.0 * (i + 0.5) / (double)cfg->fibers.count;
        double r = sqrt(1.0 - z * z), ph = i * 2.39996322972865332;
        double nrm[3];
        nrm[0] = r * cos(ph);
        nrm[1] = r * sin(ph);
        nrm[2] = z;
        for (k = 0; k < 3; k++) {
            anchors[3 * j + k] = cfg->periphery.radius * nrm[k];
            dirs[3 * j + k] = -nrm[k];
        }
    }
    s = skein_fiber_set_init(m->set, &p, &st, (int)count, anchors, dirs, cfg->run.dt);
    if (s != SKEIN_OK) {
        snprintf(err, errlen, "%s: fibers: %s", cfg->path, skein_status_str(s));
        free(anchors);
        free(dirs);
        fm_destroy(m);
        return 2;
    }
    if (cfg->fibers.perturbation > 0)
        for (i = 0; i < count; i++) {
            /* mode 1 in a seed-chosen direction plus a smaller mode 2 across it: a generic
             * (non-planar) start, so planar or whirling states can both develop */
            skein_fiber *f = &m->set->fiber[i];
            double e1[3], e2[3], a[3], b[3], th = 2.0 * 3.14159265358979323846 * unit_hash(cfg->run.seed, i);
            perp_basis(f->dir, e1, e2);
            for (k = 0; k < 3; k++) {
                a[k] = cos(th) * e1[k] + sin(th) * e2[k];
                b[k] = -sin(th) * e1[k] + cos(th) * e2[k];
            }
            skein_fiber_add_mode(f, &m->set->disc, 1, cfg->fibers.perturbation * p.length, a);
            skein_fiber_add_mode(f, &m->set->disc, 2, 0.5 * cfg->fibers.perturbation * p.length, b);
        }
    free(anchors);
    free(dirs);
    m->mu = cfg->fluid.viscosity;
    m->n_pf = (int)cfg->n_point_force;
    for (i = 0; i < cfg->n_point_force; i++) {
        for (k = 0; k < 3; k++) {
            m->pf[i].position[k] = cfg->point_force[i].position[k];
            m->pf[i].force[k] = cfg->point_force[i].force[k];
            m->pf[i].torque[k] = cfg->point_force[i].torque[k];
        }
        m->pf[i].t_start = cfg->point_force[i].t_start;
        m->pf[i].t_end = cfg->point_force[i].t_end;
    }
    m->vtk_binary = cfg->output.vtk_binary;
    snprintf(m->header, sizeof m->header, "%s,tip_x,tip_y,tip_z", SKEIN_SERIES_COMMON);
    *self = m;
    return 0;
oom:
    free(anchors);
    free(dirs);
    fm_destroy(m);
    snprintf(err, errlen, "%s: out of memory for %ld fibers", cfg->path, count);
    return 1;
}

/* Flow of the point forces at every node, evaluated at the current state (explicit). */
static skein_status flow_at_nodes(fiber_model *m)
{
    skein_fiber_set *s = m->set;
    int n = s->disc.n, i, j;
    size_t nt = (size_t)s->count * (size_t)n, q;
    double x[3 * SKEIN_FIBER_NODES];
    skein_status st;
    if (m->n_pf == 0 || s->count == 0)
        return SKEIN_OK;
    for (i = 0; i < s->count; i++) {
        skein_fiber_nodes(&s->disc, &s->fiber[i], x);
        for (j = 0; j < n; j++) {
            q = (size_t)i * n + j;
            m->tx[q] = x[3 * j];
            m->ty[q] = x[3 * j + 1];
            m->tz[q] = x[3 * j + 2];
            m->ux[q] = m->uy[q] = m->uz[q] = 0;
        }
    }
    st = skein_point_force_velocity((size_t)m->n_pf, m->pf, s->t, m->mu, nt, m->tx, m->ty, m->tz, m->ux, m->uy,
                                    m->uz);
    for (q = 0; q < nt; q++) {
        m->u[3 * q] = m->ux[q];
        m->u[3 * q + 1] = m->uy[q];
        m->u[3 * q + 2] = m->uz[q];
    }
    return st;
}

static skein_status fm_step(void *self, double t_stop, char *err, size_t errlen)
{
    fiber_model *m = (fiber_model *)self;
    int bad = -1;
    skein_status st = flow_at_nodes(m);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "step %ld, t = %.9g: point-force flow: %s", m->set->steps, m->set->t,
                 skein_status_str(st));
        return st;
    }
    if (m->set->count == 0) {
        /* nothing moves: point forces only; advance time in steps of dt */
        double dt = m->set->dt;
        if (m->set->t + dt > t_stop)
            dt = t_stop - m->set->t;
        m->set->t = (m->set->t + dt >= t_stop) ? t_stop : m->set->t + dt;
        m->set->steps++;
        return SKEIN_OK;
    }
    st = skein_fiber_set_step(m->set, m->ws, m->n_pf ? m->u : NULL, t_stop, &bad);
    if (st != SKEIN_OK)
        snprintf(err, errlen, "step %ld, t = %.9g, dt = %.3g, fiber %d: %s (length error above length_tol = %g, "
                 "singular block or NaN); state kept at the last accepted step",
                 m->set->steps, m->set->t, m->set->dt, bad, skein_status_str(st), m->set->stepper.length_tol);
    return st;
}

static double fm_time(const void *self)
{
    return ((const fiber_model *)self)->set->t;
}

static double fm_dt(const void *self)
{
    return ((const fiber_model *)self)->set->dt;
}

static long fm_steps(const void *self)
{
    return ((const fiber_model *)self)->set->steps;
}

static const char *fm_header(const void *self)
{
    return ((const fiber_model *)self)->header;
}

static int fm_row(void *self, char *buf, size_t len)
{
    fiber_model *m = (fiber_model *)self;
    skein_fiber_set *s = m->set;
    double tip[3] = {NAN, NAN, NAN};
    int k;
    if (s->count > 0)
        skein_fiber_tip(&s->disc, &s->fiber[0], tip);
    k = snprintf(buf, len, "%.17g,nan,nan,nan,nan,%.17g,%.17g,0,%.17g,%.17g,%.17g", skein_fiber_set_energy(s),
                 skein_fiber_set_max_speed(s), skein_fiber_set_length_error(s), tip[0], tip[1], tip[2]);
    return (k < 0 || (size_t)k >= len) ? -1 : 0;
}

static int fm_frame(void *self, const char *frames_dir, long index, char *err, size_t errlen)
{
    fiber_model *m = (fiber_model *)self;
    skein_fiber_set *s = m->set;
    int n = s->disc.n, np = n + 2, i, p, k;
    long npts = (long)s->count * np;
    double *pts = NULL, *tan = NULL, *ten = NULL, *curv = NULL, *arc = NULL, *id = NULL, *tipd = NULL;
    double *vel = NULL, *pol = NULL;
    long *conn = NULL, *off = NULL;
    double buf[3 * SKEIN_FIBER_POINTS];
    char name[64], path[1200];
    skein_vtk_poly poly;
    int rc = -1;
    size_t nz = (size_t)(npts > 0 ? npts : 1);
    pts = (double *)malloc(3 * nz * sizeof(double));
    tan = (double *)malloc(3 * nz * sizeof(double));
    ten = (double *)malloc(nz * sizeof(double));
    curv = (double *)malloc(nz * sizeof(double));
    arc = (double *)malloc(nz * sizeof(double));
    conn = (long *)malloc(nz * sizeof(long));
    off = (long *)malloc((size_t)(s->count > 0 ? s->count : 1) * sizeof(long));
    id = (double *)malloc((size_t)(s->count > 0 ? s->count : 1) * sizeof(double));
    tipd = (double *)malloc(3 * (size_t)(s->count > 0 ? s->count : 1) * sizeof(double));
    pol = (double *)malloc(3 * (size_t)(s->count > 0 ? s->count : 1) * sizeof(double));
    vel = (double *)malloc(3 * nz * sizeof(double));
    if (!pts || !tan || !ten || !curv || !arc || !conn || !off || !id || !tipd || !pol || !vel) {
        snprintf(err, errlen, "%s: out of memory for frame %ld", frames_dir, index);
        goto done;
    }
    for (i = 0; i < s->count; i++) {
        const skein_fiber *f = &s->fiber[i];
        long base = (long)i * np;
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
        {
            double nrm = 0;
            for (k = 0; k < 3; k++) {
                tipd[3 * i + k] = pts[3 * (base + np - 1) + k] - f->anchor[k];
                nrm += tipd[3 * i + k] * tipd[3 * i + k];
            }
            nrm = nrm > 0 ? 1.0 / sqrt(nrm) : 0.0;
            /* polarity: unit vector from the minus (clamped) end to the plus end */
            for (k = 0; k < 3; k++)
                pol[3 * i + k] = tipd[3 * i + k] * nrm;
        }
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
    snprintf(name, sizeof name, "fibers_%06ld.vtp", index);
    if (skein_tool_path_join(path, sizeof path, frames_dir, name) != 0) {
        snprintf(err, errlen, "%s: path too long", frames_dir);
        goto done;
    }
    rc = skein_vtk_write(path, &poly, m->vtk_binary, err, errlen);
done:
    free(pts);
    free(tan);
    free(ten);
    free(curv);
    free(arc);
    free(conn);
    free(off);
    free(id);
    free(tipd);
    free(pol);
    free(vel);
    return rc;
}

/* Checkpoint payload: a small header (layout check), then time/step counters and the raw
 * fiber states (fixed-size structs of this build: the checkpoint header records the sizes). */
#define FM_MAGIC 0x534b4642u /* "SKFB" */
typedef struct fm_state_header {
    uint32_t magic, version;
    int32_t nodes, count;
    uint64_t fiber_bytes;
    double t, dt, last_length_error;
    int64_t steps, rejected;
} fm_state_header;

static size_t fm_state_bytes(const void *self)
{
    const fiber_model *m = (const fiber_model *)self;
    return sizeof(fm_state_header) + (size_t)m->set->count * sizeof(skein_fiber);
}

static int fm_save(const void *self, unsigned char *buf, size_t len)
{
    const fiber_model *m = (const fiber_model *)self;
    const skein_fiber_set *s = m->set;
    fm_state_header h;
    if (len != fm_state_bytes(self))
        return -1;
    memset(&h, 0, sizeof h);
    h.magic = FM_MAGIC;
    h.version = 1;
    h.nodes = s->disc.n;
    h.count = s->count;
    h.fiber_bytes = sizeof(skein_fiber);
    h.t = s->t;
    h.dt = s->dt;
    h.last_length_error = s->last_length_error;
    h.steps = s->steps;
    h.rejected = s->rejected;
    memcpy(buf, &h, sizeof h);
    if (s->count > 0)
        memcpy(buf + sizeof h, s->fiber, (size_t)s->count * sizeof(skein_fiber));
    return 0;
}

static int fm_load(void *self, const unsigned char *buf, size_t len)
{
    fiber_model *m = (fiber_model *)self;
    skein_fiber_set *s = m->set;
    fm_state_header h;
    int i;
    if (len != fm_state_bytes(self) || len < sizeof h)
        return -1;
    memcpy(&h, buf, sizeof h);
    if (h.magic != FM_MAGIC || h.version != 1 || h.nodes != s->disc.n || h.count != s->count ||
        h.fiber_bytes != sizeof(skein_fiber) || !isfinite(h.t) || !(h.dt > 0))
        return -1;
    if (s->count > 0)
        memcpy(s->fiber, buf + sizeof h, (size_t)s->count * sizeof(skein_fiber));
    for (i = 0; i < s->count; i++)
        if (!isfinite(skein_fiber_length_error(&s->disc, &s->fiber[i])))
            return -1;
    s->t = h.t;
    s->dt = h.dt;
    s->last_length_error = h.last_length_error;
    s->steps = (long)h.steps;
    s->rejected = (long)h.rejected;
    return 0;
}

const skein_model_ops skein_model_fibers = {
    "fibers", fm_create, fm_destroy, fm_step, fm_time, fm_dt, fm_steps, fm_header, fm_row,
    fm_frame, NULL, fm_state_bytes, fm_save, fm_load, NULL,
};
