/* The active-carpet model for `skein run` ([carpet] section, include/skein_carpet.h): the
 * polarity field on a sphere/spheroid/ellipsoid wall, an optional no-slip nucleus, fixed dt
 * Heun steps. series.csv: kinetic_energy = (1/2) int |u|^2 dV of the interior point set,
 * Omega, phi, max speed, max ||P|-1|, gmres_iters = 0 (direct LU), then rigid_fraction,
 * mean_tilt, fixed_point_iters, the first two polarity defects (skein_carpet_defects) and the
 * nucleus force and torque. Frames: carpet_NNNNNN.vtp (wall surface with P, tilt, wall shear,
 * fbar), defects_NNNNNN.vtp (those defects; "tilt" = the kernel-averaged |P - (n.P) n| there),
 * flow_NNNNNN.vtp (velocity on up to three planes through the centre: z = 0, y = 0, x = 0).
 * The wall is the [periphery] surface times [periphery] offset, as in the fiber model. The
 * physics and the state are the kernel's: this file maps the config to params, frames the
 * checkpoint payload (skein_carpet_save/load) and writes the outputs. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "model.h"
#include "skein_port.h"
#include "skein_tools.h"
#include "fileio.h"
#include "vtk.h"
#include "carpet_meridian.h"

typedef struct carpet_model {
    skein_carpet *c;
    skein_carpet_work *ws;
    double *system; /* the dense LU, sized for this run */
    skein_carpet_obs obs;
    double dt;
    int vtk_binary;
    long flow_slices, flow_res;
    long meridian; /* meridian grid points along x (0 none) */
    double defect[2][3];
    char header[512];
} carpet_model;

static void cm_destroy(void *self)
{
    carpet_model *m = (carpet_model *)self;
    if (!m)
        return;
    skein_carpet_deinit(m->c);
    free(m->c);
    free(m->ws);
    free(m->system);
    free(m);
}


static int carpet_init_kind(int cfg_kind)
{
    switch (cfg_kind) {
    case SKEIN_CFG_CARPET_RANDOM: return SKEIN_CARPET_INIT_RANDOM;
    case SKEIN_CFG_CARPET_SWIRL_X: return SKEIN_CARPET_INIT_SWIRL_X;
    case SKEIN_CFG_CARPET_SWIRL_Y: return SKEIN_CARPET_INIT_SWIRL_Y;
    case SKEIN_CFG_CARPET_SWIRL_Z: return SKEIN_CARPET_INIT_SWIRL_Z;
    default: return SKEIN_CARPET_INIT_NORMAL;
    }
}

int skein_tool_carpet_params(const skein_cfg *cfg, skein_carpet_params *p, char *err, size_t errlen)
{
    const skein_cfg_periphery *w = &cfg->periphery;
    int k;
    skein_carpet_params_default(p);
    switch (w->shape) {
    case SKEIN_CFG_SHAPE_SPHERE:
        p->shape = SKEIN_CARPET_SPHERE;
        p->axes[0] = p->axes[1] = p->axes[2] = w->radius * w->offset;
        break;
    case SKEIN_CFG_SHAPE_SPHEROID:
    case SKEIN_CFG_SHAPE_ELLIPSOID:
        p->shape = w->shape == SKEIN_CFG_SHAPE_SPHEROID ? SKEIN_CARPET_SPHEROID : SKEIN_CARPET_ELLIPSOID;
        for (k = 0; k < 3; k++)
            p->axes[k] = w->axes[k] * w->offset;
        break;
    default:
        snprintf(err, errlen, "%s: [carpet] needs [periphery] shape = sphere, spheroid or ellipsoid", cfg->path);
        return 2;
    }
    p->wall_rings = skein_carpet_rings_for_nodes(cfg->carpet.nodes);
    if (2L * p->wall_rings * p->wall_rings > SKEIN_MAX_CARPET_NODES) {
        snprintf(err, errlen, "%s: [carpet] nodes = %ld: above SKEIN_MAX_CARPET_NODES = %d of this build "
                 "(ring grids hold 2 n^2 nodes; see skein info)", cfg->path, cfg->carpet.nodes, SKEIN_MAX_CARPET_NODES);
        return 2;
    }
    p->viscosity = cfg->fluid.viscosity;
    p->density = cfg->carpet.density;
    p->activity = cfg->carpet.activity;
    p->restoring = cfg->carpet.restoring;
    p->chi = cfg->carpet.chi;
    p->offset = cfg->carpet.offset;
    p->initial = carpet_init_kind(cfg->carpet.initial);
    p->perturbation = cfg->carpet.perturbation;
    p->defect_quadrature = cfg->carpet.defect_quadrature;
    p->solver = cfg->carpet.solver == 1 ? SKEIN_CARPET_SOLVER_BIE : SKEIN_CARPET_SOLVER_MFS;
    p->seed = (unsigned long)cfg->run.seed;
    p->dt = cfg->run.dt;
    if (!(p->dt < skein_carpet_max_dt(p))) {
        snprintf(err, errlen, "%s: [run] dt = %g with [carpet] restoring = %g: the explicit Heun step needs "
                 "restoring x dt < 2 (use dt < %g)", cfg->path, p->dt, p->restoring, skein_carpet_max_dt(p));
        return 2;
    }
    if (cfg->has_nucleus) {
        p->has_nucleus = 1;
        for (k = 0; k < 3; k++)
            p->nucleus_center[k] = cfg->nucleus.center[k];
        p->nucleus_radius = cfg->nucleus.radius;
        p->nucleus_rings = skein_carpet_rings_for_nodes(cfg->nucleus.nodes);
        if (2L * p->nucleus_rings * p->nucleus_rings > SKEIN_MAX_NUCLEUS_NODES) {
            snprintf(err, errlen, "%s: [nucleus] nodes = %ld: above SKEIN_MAX_NUCLEUS_NODES = %d of this build",
                     cfg->path, cfg->nucleus.nodes, SKEIN_MAX_NUCLEUS_NODES);
            return 2;
        }
    }
    /* solver = auto: the boundary integral wherever it applies (a cell of revolution about x,
     * the nucleus on the axis), the displaced Stokeslets elsewhere */
    if (cfg->carpet.solver == 2)
        p->solver = p->axes[1] == p->axes[2] &&
                            (!p->has_nucleus || (p->nucleus_center[1] == 0.0 && p->nucleus_center[2] == 0.0))
                        ? SKEIN_CARPET_SOLVER_BIE
                        : SKEIN_CARPET_SOLVER_MFS;
    return 0;
}

/* Build the carpet of a config at t = 0 (shared by run and sample). */
static int carpet_build(const skein_cfg *cfg, carpet_model *m, char *err, size_t errlen)
{
    skein_carpet_params p;
    skein_status st;
    size_t nsys;
    int rc = skein_tool_carpet_params(cfg, &p, err, errlen);
    if (rc)
        return rc;
    /* (an off-axis nucleus is the BIE's coupled-bodies path: include/skein_carpet.h) */
    if (p.solver == SKEIN_CARPET_SOLVER_BIE && p.shape == SKEIN_CARPET_ELLIPSOID && p.axes[1] != p.axes[2]) {
        snprintf(err, errlen, "%s: [carpet] solver = bie needs a cell of revolution about x (semi-axes b = c); "
                 "use solver = mfs for this cell", cfg->path);
        return 2;
    }
    nsys = skein_carpet_system_doubles(&p);
    m->c = calloc(1, sizeof *m->c);
    m->ws = calloc(1, sizeof *m->ws);
    m->system = malloc(sizeof(double) * nsys);
    if (!m->c || !m->ws || !m->system) {
        snprintf(err, errlen, "%s: out of memory for the carpet (%.0f MB)", cfg->path,
                 (double)(sizeof *m->c + sizeof *m->ws + sizeof(double) * nsys) / 1e6);
        return 1;
    }
    st = skein_carpet_init(m->c, &p, m->system, nsys, m->ws);
    if (st == SKEIN_ERR_GEOMETRY) {
        snprintf(err, errlen, "%s: [carpet] offset = %g / [nucleus]: bad geometry (offset must be below half the "
                 "smallest radius of curvature of the wall; the nucleus must lie inside the forcing surface with a "
                 "gap of half an offset)", cfg->path, p.offset);
        return 2;
    }
    if (st == SKEIN_ERR_LIMIT || st == SKEIN_ERR_ARG) {
        snprintf(err, errlen, "%s: [carpet]/[nucleus]: %s", cfg->path, skein_status_str(st));
        return 2;
    }
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: carpet setup failed: %s", cfg->path, skein_status_str(st));
        return 1;
    }
    return 0;
}

static int cm_observe(carpet_model *m, char *err, size_t errlen)
{
    skein_status st = skein_carpet_observe(m->c, m->ws, &m->obs);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "step %ld, t = %.9g: carpet flow solve: %s", m->c->steps, m->c->t, skein_status_str(st));
        return (int)st;
    }
    return 0;
}

static int cm_create(const skein_cfg *cfg, void **self, char *err, size_t errlen)
{
    carpet_model *m;
    int rc;
    *self = NULL;
    m = calloc(1, sizeof *m);
    if (!m) {
        snprintf(err, errlen, "%s: out of memory", cfg->path);
        return 1;
    }
    rc = carpet_build(cfg, m, err, errlen);
    if (rc) {
        cm_destroy(m);
        return rc;
    }
    m->dt = cfg->run.dt;
    if (cfg->run.adaptive)
        fprintf(stderr, "skein run: note: %s: the carpet model steps with the fixed [run] dt = %g "
                "(adaptive = true is ignored; the explicit step needs k dt < 2)\n", cfg->path, m->dt);
    m->vtk_binary = cfg->output.vtk_binary;
    m->flow_slices = cfg->output.flow_slices > 3 ? 3 : cfg->output.flow_slices;
    m->flow_res = cfg->output.flow_resolution > 1 ? cfg->output.flow_resolution : 32;
    m->meridian = cfg->output.meridian;
    if (m->meridian > 0 && m->c->par.axes[1] != m->c->par.axes[2]) {
        snprintf(err, errlen, "%s: [output] meridian needs a cell of revolution about x (semi-axes b = c)", cfg->path);
        cm_destroy(m);
        return 2;
    }
    snprintf(m->header, sizeof m->header, "kinetic_energy,%s,rigid_fraction,mean_tilt,fixed_point_iters,defect1_x,defect1_y,"
             "defect1_z,defect2_x,defect2_y,defect2_z,nucleus_fx,nucleus_fy,nucleus_fz,nucleus_tx,nucleus_ty,"
             "nucleus_tz", SKEIN_SERIES_FLOW);
    if (cm_observe(m, err, errlen) != 0) {
        cm_destroy(m);
        return 1;
    }
    *self = m;
    return 0;
}

static skein_status cm_step(void *self, double t_stop, char *err, size_t errlen)
{
    carpet_model *m = (carpet_model *)self;
    skein_status st = skein_carpet_advance(m->c, m->ws, t_stop);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "step %ld, t = %.9g, dt = %.3g, t_stop = %.9g: carpet step: %s%s", m->c->steps,
                 m->c->t, m->dt, t_stop, skein_status_str(st),
                 st == SKEIN_ERR_NO_CONVERGENCE ? " (chi fixed point; lower [carpet] chi or dt)" : "");
        return st;
    }
    return SKEIN_OK;
}

static double cm_time(const void *self) { return ((const carpet_model *)self)->c->t; }
static double cm_dt(const void *self) { return ((const carpet_model *)self)->dt; }
static long cm_steps(const void *self) { return ((const carpet_model *)self)->c->steps; }
static const char *cm_header(const void *self) { return ((const carpet_model *)self)->header; }

static double tilt_at(const skein_carpet *c, int i)
{
    const double d = c->px[i] * c->wnx[i] + c->py[i] * c->wny[i] + c->pz[i] * c->wnz[i];
    const double tx = c->px[i] - d * c->wnx[i], ty = c->py[i] - d * c->wny[i], tz = c->pz[i] - d * c->wnz[i];
    return sqrt(tx * tx + ty * ty + tz * tz);
}

/* The kernel's defects (skein_carpet_defects), at most two, as points; 0 or a message. */
static int carpet_defects(carpet_model *m, double pts[6], double pmag[2], int *count, char *err, size_t errlen)
{
    skein_analysis_defects d;
    skein_status st = skein_carpet_defects(m->c, m->ws, &d);
    int q;
    *count = 0;
    if (st != SKEIN_OK && st != SKEIN_ERR_LIMIT) {
        snprintf(err, errlen, "step %ld, t = %.9g: carpet defects: %s", m->c->steps, m->c->t, skein_status_str(st));
        return 1;
    }
    for (q = 0; q < d.count && q < 2; q++) {
        memcpy(pts + 3 * q, d.x[q], sizeof d.x[q]);
        pmag[q] = d.pmag[q];
    }
    *count = q;
    return 0;
}

static int cm_row(void *self, char *buf, size_t len)
{
    carpet_model *m = (carpet_model *)self;
    const skein_carpet_obs *o = &m->obs;
    char tmp[160];
    double pts[6], pmag[2];
    int nd, k, q;
    if (cm_observe(m, tmp, sizeof tmp) != 0 || carpet_defects(m, pts, pmag, &nd, tmp, sizeof tmp) != 0)
        return -1;
    for (q = 0; q < 2; q++)
        for (k = 0; k < 3; k++)
            m->defect[q][k] = q < nd ? pts[3 * q + k] : NAN;
    k = snprintf(buf, len,
                 "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,0,%.17g,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                 "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
                 o->kinetic_energy, o->omega[0], o->omega[1], o->omega[2], o->phi_deg, o->max_speed, o->length_error,
                 o->rigid_fraction, o->mean_tilt, o->fixed_point_iters, m->defect[0][0], m->defect[0][1],
                 m->defect[0][2], m->defect[1][0], m->defect[1][1], m->defect[1][2], o->nucleus_force[0],
                 o->nucleus_force[1], o->nucleus_force[2], o->nucleus_torque[0], o->nucleus_torque[1],
                 o->nucleus_torque[2]);
    return (k < 0 || (size_t)k >= len) ? -1 : 0;
}

/* Quads of a ring grid (nt rings x np azimuths) plus one polygon per polar cap. */
static int ring_polys(int nt, int np, long base, long *conn, long *off, long *npoly)
{
    long k = 0, c = 0;
    int i, j;
    for (i = 0; i + 1 < nt; i++)
        for (j = 0; j < np; j++) {
            conn[k++] = base + (long)i * np + j;
            conn[k++] = base + (long)i * np + (j + 1) % np;
            conn[k++] = base + (long)(i + 1) * np + (j + 1) % np;
            conn[k++] = base + (long)(i + 1) * np + j;
            off[c++] = k;
        }
    for (j = 0; j < np; j++)
        conn[k++] = base + j;
    off[c++] = k;
    for (j = np - 1; j >= 0; j--)
        conn[k++] = base + (long)(nt - 1) * np + j;
    off[c++] = k;
    *npoly = c;
    return 0;
}

static int write_surface(const char *path, int nt, int np, long n, const double *x, const double *y,
                         const double *z, int narr, const char *const *names, const int *comps,
                         double *const *data, int binary, char *err, size_t errlen)
{
    skein_vtk_poly poly;
    double *pts = malloc(sizeof(double) * 3 * (size_t)n);
    long *conn = malloc(sizeof(long) * (size_t)(4 * nt * np + 2 * np));
    long *off = malloc(sizeof(long) * (size_t)(nt * np + 2));
    long npoly = 0;
    int rc = -1, a;
    if (!pts || !conn || !off) {
        snprintf(err, errlen, "%s: out of memory", path);
        goto done;
    }
    skein_vtk_interleave((size_t)(n), x, y, z, pts);
    ring_polys(nt, np, 0, conn, off, &npoly);
    skein_vtk_poly_init(&poly);
    poly.n_points = n;
    poly.points = pts;
    poly.n_polys = npoly;
    poly.poly_conn = conn;
    poly.poly_offsets = off;
    for (a = 0; a < narr; a++)
        skein_vtk_add_point_data(&poly, names[a], comps[a], data[a]);
    rc = skein_vtk_write(path, &poly, binary, err, errlen);
done:
    free(pts);
    free(conn);
    free(off);
    return rc;
}

static int frame_path(char *path, size_t len, const char *dir, const char *stem, long index, char *err, size_t errlen)
{
    char name[64];
    snprintf(name, sizeof name, "%s_%06ld.vtp", stem, index);
    if (skein_tool_path_join(path, len, dir, name) != 0) {
        snprintf(err, errlen, "%s: path too long", dir);
        return -1;
    }
    return 0;
}

static int write_flow(carpet_model *m, const char *path, char *err, size_t errlen)
{
    const skein_carpet *c = m->c;
    long R = m->flow_res, cap = 3 * R * R, n = 0, s, i, j;
    double *x = malloc(sizeof(double) * (size_t)cap), *y = malloc(sizeof(double) * (size_t)cap),
           *z = malloc(sizeof(double) * (size_t)cap), *u = malloc(sizeof(double) * 3 * (size_t)cap),
           *ux = malloc(sizeof(double) * (size_t)cap), *uy = malloc(sizeof(double) * (size_t)cap),
           *uz = malloc(sizeof(double) * (size_t)cap), *pts = malloc(sizeof(double) * 3 * (size_t)cap),
           *sp = malloc(sizeof(double) * (size_t)cap), *pl = malloc(sizeof(double) * (size_t)cap);
    skein_vtk_poly poly;
    int rc = -1;
    skein_status st;
    if (!x || !y || !z || !u || !ux || !uy || !uz || !pts || !sp || !pl) {
        snprintf(err, errlen, "%s: out of memory", path);
        goto done;
    }
    for (s = 0; s < m->flow_slices; s++)
        for (i = 0; i < R; i++)
            for (j = 0; j < R; j++) {
                /* plane s: z = 0, y = 0, x = 0; samples on a grid over the cell's extent */
                double a = -1.0 + 2.0 * (i + 0.5) / R, b = -1.0 + 2.0 * (j + 0.5) / R, q[3];
                if (s == 0) {
                    q[0] = a * c->par.axes[0];
                    q[1] = b * c->par.axes[1];
                    q[2] = 0.0;
                } else if (s == 1) {
                    q[0] = a * c->par.axes[0];
                    q[1] = 0.0;
                    q[2] = b * c->par.axes[2];
                } else {
                    q[0] = 0.0;
                    q[1] = a * c->par.axes[1];
                    q[2] = b * c->par.axes[2];
                }
                if (!skein_carpet_in_fluid(c, q[0], q[1], q[2]))
                    continue;
                x[n] = q[0];
                y[n] = q[1];
                z[n] = q[2];
                pl[n] = (double)s;
                n++;
            }
    st = skein_carpet_velocity(c, (size_t)n, x, y, z, ux, uy, uz);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: flow samples: %s", path, skein_status_str(st));
        goto done;
    }
    for (i = 0; i < n; i++) {
        pts[3 * i] = x[i];
        pts[3 * i + 1] = y[i];
        pts[3 * i + 2] = z[i];
        u[3 * i] = ux[i];
        u[3 * i + 1] = uy[i];
        u[3 * i + 2] = uz[i];
        sp[i] = sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i]);
    }
    skein_vtk_poly_init(&poly);
    poly.n_points = n;
    poly.points = pts;
    skein_vtk_add_point_data(&poly, "velocity", 3, u);
    skein_vtk_add_point_data(&poly, "speed", 1, sp);
    skein_vtk_add_point_data(&poly, "plane", 1, pl);
    rc = skein_vtk_write(path, &poly, m->vtk_binary, err, errlen);
done:
    free(x);
    free(y);
    free(z);
    free(u);
    free(ux);
    free(uy);
    free(uz);
    free(pts);
    free(sp);
    free(pl);
    return rc;
}

static int cm_frame(void *self, const char *frames_dir, long index, char *err, size_t errlen)
{
    carpet_model *m = (carpet_model *)self;
    const skein_carpet *c = m->c;
    static const char *const names[5] = {"polarity", "tilt", "wall_shear", "stress_jump", "tip"};
    static const int comps[5] = {3, 1, 3, 3, 3};
    char path[1200];
    long n = c->nw, i;
    double *P = malloc(sizeof(double) * 3 * (size_t)n), *T = malloc(sizeof(double) * (size_t)n),
           *G = malloc(sizeof(double) * 3 * (size_t)n), *Fb = malloc(sizeof(double) * 3 * (size_t)n),
           *S = malloc(sizeof(double) * 3 * (size_t)n);
    double *data[5];
    int rc = -1, nd;
    if (!P || !T || !G || !Fb || !S) {
        snprintf(err, errlen, "%s: out of memory for frame %ld", frames_dir, index);
        goto done;
    }
    if (!c->solved && cm_observe(m, err, errlen) != 0)
        goto done;
    for (i = 0; i < n; i++) {
        P[3 * i] = c->px[i];
        P[3 * i + 1] = c->py[i];
        P[3 * i + 2] = c->pz[i];
        T[i] = tilt_at(c, (int)i);
        G[3 * i] = c->dux[i];
        G[3 * i + 1] = c->duy[i];
        G[3 * i + 2] = c->duz[i];
        Fb[3 * i] = c->fbx[i];
        Fb[3 * i + 1] = c->fby[i];
        Fb[3 * i + 2] = c->fbz[i];
        S[3 * i] = c->sx[i] - c->wx[i];
        S[3 * i + 1] = c->sy[i] - c->wy[i];
        S[3 * i + 2] = c->sz[i] - c->wz[i];
    }
    data[0] = P;
    data[1] = T;
    data[2] = G;
    data[3] = Fb;
    data[4] = S;
    if (frame_path(path, sizeof path, frames_dir, "carpet", index, err, errlen) != 0 ||
        write_surface(path, c->nt, c->np, n, c->wx, c->wy, c->wz, 5, names, comps, data, m->vtk_binary, err,
                      errlen) != 0)
        goto done;
    {
        double pts[6], depth[2];
        skein_vtk_poly poly;
        if (carpet_defects(m, pts, depth, &nd, err, errlen) != 0)
            goto done;
        skein_vtk_poly_init(&poly);
        poly.n_points = nd;
        poly.points = pts;
        skein_vtk_add_point_data(&poly, "tilt", 1, depth);
        if (frame_path(path, sizeof path, frames_dir, "defects", index, err, errlen) != 0 ||
            skein_vtk_write(path, &poly, m->vtk_binary, err, errlen) != 0)
            goto done;
    }
    if (m->meridian > 0 &&
        skein_tool_carpet_meridian_write(c, m->meridian, frames_dir, index, m->vtk_binary, err, errlen) != 0)
        goto done;
    if (m->flow_slices > 0) {
        if (frame_path(path, sizeof path, frames_dir, "flow", index, err, errlen) != 0 ||
            write_flow(m, path, err, errlen) != 0)
            goto done;
    }
    rc = 0;
done:
    free(P);
    free(T);
    free(G);
    free(Fb);
    free(S);
    return rc;
}

static int cm_static(void *self, const char *dir, char *err, size_t errlen)
{
    carpet_model *m = (carpet_model *)self;
    const skein_carpet *c = m->c;
    static const char *const wn[2] = {"normal", "weight"};
    static const int wc[2] = {3, 1};
    char path[1200];
    long i;
    double *N = malloc(sizeof(double) * 3 * (size_t)(c->nw > c->nn ? c->nw : c->nn));
    double *Wt = malloc(sizeof(double) * (size_t)(c->nw > c->nn ? c->nw : c->nn));
    double *data[2];
    int rc = -1;
    if (!N || !Wt) {
        snprintf(err, errlen, "%s: out of memory", dir);
        goto done;
    }
    for (i = 0; i < c->nw; i++) {
        N[3 * i] = c->wnx[i];
        N[3 * i + 1] = c->wny[i];
        N[3 * i + 2] = c->wnz[i];
        Wt[i] = c->ww[i];
    }
    data[0] = N;
    data[1] = Wt;
    if (skein_tool_path_join(path, sizeof path, dir, "wall.vtp") != 0 ||
        write_surface(path, c->nt, c->np, c->nw, c->wx, c->wy, c->wz, 2, wn, wc, data, m->vtk_binary, err,
                      errlen) != 0)
        goto done;
    if (c->nn > 0) {
        for (i = 0; i < c->nn; i++) {
            N[3 * i] = c->nnx[i];
            N[3 * i + 1] = c->nny[i];
            N[3 * i + 2] = c->nnz[i];
            Wt[i] = c->nw_[i];
        }
        if (skein_tool_path_join(path, sizeof path, dir, "nucleus.vtp") != 0 ||
            write_surface(path, c->nnt, c->nnp, c->nn, c->nx, c->ny, c->nz, 2, wn, wc, data, m->vtk_binary, err,
                          errlen) != 0)
            goto done;
    }
    rc = 0;
done:
    free(N);
    free(Wt);
    return rc;
}

/* Checkpoint payload: the kernel's saved state (skein_carpet_save); framing is run.c's. */
static size_t cm_state_bytes(const void *self)
{
    return skein_carpet_state_bytes(((const carpet_model *)self)->c);
}

static int cm_save(const void *self, unsigned char *buf, size_t len)
{
    return skein_carpet_save(((const carpet_model *)self)->c, buf, len) == SKEIN_OK ? 0 : -1;
}

static int cm_load(void *self, const unsigned char *buf, size_t len)
{
    return skein_carpet_load(((carpet_model *)self)->c, buf, len) == SKEIN_OK ? 0 : -1;
}

static int cm_sample(void *self, size_t n, const double *x, const double *y, const double *z, double *ux,
                     double *uy, double *uz, long *bad, char *err, size_t errlen)
{
    carpet_model *m = (carpet_model *)self;
    skein_status st;
    size_t k;
    *bad = -1;
    for (k = 0; k < n; k++)
        if (!skein_carpet_in_fluid(m->c, x[k], y[k], z[k])) {
            *bad = (long)k;
            snprintf(err, errlen, "point (%.17g, %.17g, %.17g) is not in the fluid (outside the wall or inside the "
                     "nucleus)", x[k], y[k], z[k]);
            return 2;
        }
    st = m->c->solved ? SKEIN_OK : skein_carpet_solve(m->c, m->ws);
    if (st == SKEIN_OK)
        st = skein_carpet_velocity(m->c, n, x, y, z, ux, uy, uz);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "carpet flow at t = %.9g: %s", m->c->t, skein_status_str(st));
        return 1;
    }
    return 0;
}

const skein_model_ops skein_model_carpet = {
    "carpet", cm_create, cm_destroy, cm_step, cm_time, cm_dt, cm_steps, cm_header, cm_row,
    cm_frame, cm_static, cm_state_bytes, cm_save, cm_load, cm_sample,
};

