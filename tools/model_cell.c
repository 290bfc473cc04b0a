/* The fiber model of `skein run` and `skein sample`, host side: the kernel's cell model
 * (include/skein_cell.h: fibers placed on the attachment surface from [fibers], explicit
 * [fiber] sections or an initial state file, in a no-slip cell or free space, with point
 * forces) driven through tools/model.h. This file maps the config to skein_cell_params
 * (tools/cell_cfg.c), formats series rows from skein_cell_observe and writes the VTK frames;
 * the kernel owns the state, its stepping and its serialization (the checkpoint payload). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "model.h"
#include "skein_cell.h"
#include "cell_cfg.h"
#include "fileio.h"
#include "vtk.h"

typedef struct cell_model {
    skein_cell *cell;
    skein_cell_work *work;
    skein_wall_dense *dense;      /* ellipsoids only (lazily touched pages) */
    skein_sim_near *near;         /* [periphery] near_wall = on */
    size_t nf;                    /* flow-frame lattice (output.flow_slices > 0) */
    double *fx, *fy, *fz, *fux, *fuy, *fuz;
    int vtk_binary, flow_frames;
    char header[512];
} cell_model;

/* ---- lifecycle ---------------------------------------------------------------------------- */

static void cm_destroy(void *self)
{
    cell_model *m = self;
    if (!m)
        return;
    skein_cell_deinit(m->cell);
    free(m->cell);
    free(m->work);
    free(m->dense);
    free(m->near);
    free(m->fx); free(m->fy); free(m->fz); free(m->fux); free(m->fuy); free(m->fuz);
    free(m);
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

/* The flow frames' lattice: flow_resolution points across the long axis. */
static int frame_lattice(cell_model *m, const skein_cfg *cfg)
{
    const skein_wall_geom *g = skein_cell_wall(m->cell);
    double h;
    if (!m->flow_frames || !g)
        return 0;
    h = 2.0 * g->axes[0] / cfg->periphery.offset / (double)(cfg->output.flow_resolution - 1);
    if (skein_cell_lattice(m->cell, h, 0, 0, 0, 0, &m->nf) != SKEIN_OK ||
        alloc6(m->nf, &m->fx, &m->fy, &m->fz, &m->fux, &m->fuy, &m->fuz) != 0)
        return -1;
    return skein_cell_lattice(m->cell, h, m->nf, m->fx, m->fy, m->fz, &m->nf) == SKEIN_OK ? 0 : -1;
}

static int cm_create(const skein_cfg *cfg, void **self, char *err, size_t errlen)
{
    cell_model *m;
    skein_cell_params p;
    skein_tool_cell_inputs in;
    skein_status st;
    int rc;
    *self = 0;
    err[0] = 0;
    if ((rc = skein_tool_cell_params(cfg, &p, &in, err, errlen)) != 0) {
        skein_tool_cell_inputs_free(&in);
        return rc;
    }
    m = calloc(1, sizeof *m);
    if (!m || !(m->cell = malloc(sizeof *m->cell)) || !(m->work = malloc(sizeof *m->work)) ||
        (p.shape == SKEIN_CELL_SHAPE_ELLIPSOID && !(m->dense = malloc(sizeof *m->dense))) ||
        (cfg->periphery.near_wall && p.shape != SKEIN_CELL_SHAPE_NONE && !(m->near = malloc(sizeof *m->near)))) {
        snprintf(err, errlen, "out of memory for %ld fibers", (long)p.count + p.n_fixed + p.n_initial);
        rc = 1;
        goto fail;
    }
    m->vtk_binary = cfg->output.vtk_binary;
    m->flow_frames = cfg->output.flow_slices > 0;
    p.dense = m->dense;
    p.near = m->near;
    if ((st = skein_cell_init(m->cell, m->work, &p)) != SKEIN_OK) {
        rc = skein_tool_cell_init_message(cfg, m->cell, st, err, errlen);
        goto fail;
    }
    if (frame_lattice(m, cfg) != 0) {
        snprintf(err, errlen, "out of memory for flow samples");
        rc = 1;
        goto fail;
    }
    snprintf(m->header, sizeof m->header, "%s,tip_x,tip_y,tip_z,rigid_fraction,flow_max_speed,kinetic_energy,"
             "net_force_x,net_force_y,net_force_z,rejected_steps,time_error,time_rejected%s", SKEIN_SERIES_COMMON,
             p.has_nucleus ? ",nucleus_fx,nucleus_fy,nucleus_fz,nucleus_tx,nucleus_ty,nucleus_tz" : "");
    skein_tool_cell_inputs_free(&in);
    *self = m;
    return 0;
fail:
    skein_tool_cell_inputs_free(&in);
    cm_destroy(m);
    return rc;
}

/* ---- stepping and observables -------------------------------------------------------------- */

/* Why the stepper gave up: the last rejected trial's test, its value and its fiber. */
static void reject_text(const skein_sim *s, char *buf, size_t len)
{
    const char *at = s->set.stepper.adaptive ? "at every dt down to dt_min" : "at the fixed dt (adaptive = false)";
    switch (s->reject_reason) {
    case SKEIN_SIM_REJECT_TIME:
        snprintf(buf, len, "the time error estimate %.3g stayed above time_tol %.3g (worst fiber %d) %s",
                 s->reject_value, s->p.time_tol, s->reject_fiber, at);
        break;
    case SKEIN_SIM_REJECT_LENGTH:
        snprintf(buf, len, "the length error %.3g stayed above length_tol %.3g (worst fiber %d) %s",
                 s->reject_value, s->set.stepper.length_tol, s->reject_fiber, at);
        break;
    case SKEIN_SIM_REJECT_SOLVE:
        snprintf(buf, len, "the step's solve failed (%s) %s", skein_status_str(s->reject_status), at);
        break;
    default:
        snprintf(buf, len, "length error above length_tol, time error above time_tol or a failed solve at every dt "
                 "down to dt_min");
    }
}

static skein_status cm_step(void *self, double t_stop, char *err, size_t errlen)
{
    cell_model *m = self;
    int bad = -1;
    char why[256];
    skein_status st = skein_cell_step(m->cell, m->work, t_stop, &bad);
    if (st == SKEIN_ERR_DT_MIN)
        reject_text(&m->cell->sim, why, sizeof why);
    if (st != SKEIN_OK)
        snprintf(err, errlen, "step %ld, t = %.9g, dt = %.3g, fiber %d: %s (%s); state kept at the last accepted "
                 "step", skein_cell_steps(m->cell), skein_cell_time(m->cell), skein_cell_dt(m->cell), bad,
                 skein_status_str(st), st == SKEIN_ERR_DT_MIN ? why : st == SKEIN_ERR_GEOMETRY ? "the fiber entered the nucleus" : "see the status");
    return st;
}

static double cm_time(const void *self) { return skein_cell_time(((const cell_model *)self)->cell); }
static double cm_dt(const void *self) { return skein_cell_dt(((const cell_model *)self)->cell); }
static long cm_steps(const void *self) { return skein_cell_steps(((const cell_model *)self)->cell); }
static const char *cm_header(const void *self) { return ((const cell_model *)self)->header; }

static int cm_row(void *self, char *buf, size_t len)
{
    cell_model *m = self;
    skein_cell_observables o;
    int k;
    if (skein_cell_observe(m->cell, m->work, &o) != SKEIN_OK)
        return -1;
    k = snprintf(buf, len, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                 "%.17g,%.17g,%.17g,%ld,%.17g,%ld",
                 o.energy, o.omega[0], o.omega[1], o.omega[2], o.phi_deg, o.max_speed, o.length_error,
                 o.gmres_iters, o.tip[0], o.tip[1], o.tip[2], o.rigid_fraction, o.flow_max_speed, o.kinetic,
                 o.net_force[0], o.net_force[1], o.net_force[2], o.rejected, o.time_error, o.time_rejected);
    if (k >= 0 && (size_t)k < len && m->cell->has_nucleus) {
        int k2 = snprintf(buf + k, len - (size_t)k, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", o.nucleus_force[0],
                          o.nucleus_force[1], o.nucleus_force[2], o.nucleus_torque[0], o.nucleus_torque[1],
                          o.nucleus_torque[2]);
        k = k2 < 0 ? -1 : k + k2;
    }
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
    const skein_fiber_set *s = skein_cell_fibers(m->cell);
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
    if (skein_sim_flow(&m->cell->sim, m->nf, m->fx, m->fy, m->fz, m->fux, m->fuy, m->fuz) != SKEIN_OK) {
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

/* NAME.vtp (index < 0) or frames/NAME_NNNNNN.vtp: a closed ring grid of n = nr x na nodes as
 * quads (plus a polygon cap at each pole) with interleaved points and normals, node weights w
 * and, when q is given, a "density" array. */
static int ring_surface_write(cell_model *m, const char *dir, const char *name, long index, size_t n,
                              long nr, long na, const double *pts, const double *nrm, const double *w,
                              const double *q, char *err, size_t errlen)
{
    long nq = (nr - 1) * na + 2, *conn = malloc((size_t)(4 * nq + 2 * na) * sizeof(long));
    long *off = malloc((size_t)nq * sizeof(long));
    skein_vtk_poly poly;
    int rc;
    if (!conn || !off) {
        free(conn); free(off);
        snprintf(err, errlen, "out of memory for %s.vtp", name);
        return -1;
    }
    skein_vtk_poly_init(&poly);
    poly.n_points = (long)n;
    poly.points = pts;
    poly.n_polys = skein_vtk_ring_polys(nr, na, conn, off);
    poly.poly_conn = conn;
    poly.poly_offsets = off;
    skein_vtk_add_point_data(&poly, "normal", 3, nrm);
    skein_vtk_add_point_data(&poly, "weight", 1, w);
    if (q)
        skein_vtk_add_point_data(&poly, "density", 3, q);
    rc = write_poly(dir, name, index, &poly, m->vtk_binary, err, errlen);
    free(conn); free(off);
    return rc;
}

/* wall.vtp (index < 0) and frames/wall_NNNNNN.vtp: the wall quadrature surface with outward
 * normals and quadrature weights; a frame adds the wall's double-layer density q of the
 * frame's flow (um/s). */
static int wall_write(cell_model *m, const char *dir, long index, char *err, size_t errlen)
{
    const skein_wall_geom *g = skein_cell_wall(m->cell);
    size_t n;
    int rc;
    double *pts, *nrm, *q;
    if (!g)
        return 0;
    n = g->n;
    pts = malloc(3 * n * sizeof(double));
    nrm = malloc(3 * n * sizeof(double));
    q = malloc(3 * n * sizeof(double));
    if (!pts || !nrm || !q) {
        free(pts); free(nrm); free(q);
        snprintf(err, errlen, "out of memory for wall.vtp");
        return -1;
    }
    skein_vtk_interleave(n, g->x, g->y, g->z, pts);
    skein_vtk_interleave(n, g->nx, g->ny, g->nz, nrm);
    skein_vtk_interleave(n, m->cell->sim.qx, m->cell->sim.qy, m->cell->sim.qz, q);
    rc = ring_surface_write(m, dir, "wall", index, n, g->n_rings, g->n_az, pts, nrm, g->w, index >= 0 ? q : 0,
                            err, errlen);
    free(pts); free(nrm); free(q);
    return rc;
}

/* nucleus.vtp: the nucleus's ring grid with outward (into the fluid) normals and quadrature
 * weights. */
static int nucleus_write(cell_model *m, const char *dir, char *err, size_t errlen)
{
    const skein_nucleus *g = &m->cell->nucleus;
    size_t n = g->n, k;
    double *pts = malloc(3 * n * sizeof(double)), *nrm = malloc(3 * n * sizeof(double));
    int rc;
    if (!pts || !nrm) {
        free(pts); free(nrm);
        snprintf(err, errlen, "out of memory for nucleus.vtp");
        return -1;
    }
    skein_vtk_interleave(n, g->x, g->y, g->z, pts);
    for (k = 0; k < n; k++) {
        nrm[3 * k] = (g->x[k] - g->center[0]) / g->radius;
        nrm[3 * k + 1] = (g->y[k] - g->center[1]) / g->radius;
        nrm[3 * k + 2] = (g->z[k] - g->center[2]) / g->radius;
    }
    rc = ring_surface_write(m, dir, "nucleus", -1, n, g->n_rings, g->n_az, pts, nrm, g->w, 0, err, errlen);
    free(pts); free(nrm);
    return rc;
}

static int cm_static(void *self, const char *dir, char *err, size_t errlen)
{
    cell_model *m = self;
    int rc = wall_write(m, dir, -1, err, errlen);
    if (rc == 0 && m->cell->has_nucleus)
        rc = nucleus_write(m, dir, err, errlen);
    return rc;
}

/* ---- state: the kernel's serialization is the checkpoint payload -------------------------- */

static size_t cm_state_bytes(const void *self) { return skein_cell_state_size(((const cell_model *)self)->cell); }

static int cm_save(const void *self, unsigned char *buf, size_t len)
{
    return skein_cell_save(((const cell_model *)self)->cell, buf, len) == SKEIN_OK ? 0 : -1;
}

static int cm_load(void *self, const unsigned char *buf, size_t len)
{
    cell_model *m = self;
    if (skein_cell_load(m->cell, buf, len) != SKEIN_OK)
        return -1;
    /* the near-wall grids are derived from the loaded state: rebuild them bit for bit */
    return skein_sim_sync_near(&m->cell->sim, &m->work->sim) == SKEIN_OK ? 0 : -1;
}

/* ---- sample ---------------------------------------------------------------------------------- */

static int cm_sample(void *self, size_t n, const double *x, const double *y, const double *z, double *ux,
                     double *uy, double *uz, long *bad, char *err, size_t errlen)
{
    cell_model *m = self;
    skein_status st = skein_cell_flow(m->cell, n, x, y, z, ux, uy, uz, bad);
    if (st == SKEIN_ERR_GEOMETRY) {
        snprintf(err, errlen, "point (%.17g, %.17g, %.17g) is not inside the wall", x[*bad], y[*bad], z[*bad]);
        return 2;
    }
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
