/* `skein sample CONFIG --points pts.csv [-o out.csv]`: the flow velocity at given points
 * for the t = 0 state of a configuration: point forces/torques (singular Stokeslets and
 * rotlets, exact free-space field) plus the no-slip wall's response.
 *
 * The wall quadrature surface (attachment surface x [periphery] offset) is the physical
 * boundary: a point must lie strictly inside it, otherwise the command fails with exit 2
 * naming the point. Structure: every source other than the wall is collected as a list of
 * Stokeslets (sample_sources) plus the point-force list, so the coupled-solver work can
 * append fiber forces there without touching the wall part. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_tools.h"
#include "config.h"
#include "fileio.h"
#include "profile.h"

/* Extra regular Stokeslet sources (force density already integrated into forces). */
typedef struct sample_sources {
    size_t n;
    double *x, *y, *z, *fx, *fy, *fz;
} sample_sources;

typedef struct sample_wall {
    int present;
    skein_wall_geom *geom;
    skein_wall_solver *solver;
    skein_wall_work *work;
    skein_wall_dense *dense;
    double *qx, *qy, *qz;
} sample_wall;

static void wall_free(sample_wall *w)
{
    free(w->geom);
    free(w->solver);
    free(w->work);
    free(w->dense);
    free(w->qx);
    free(w->qy);
    free(w->qz);
    memset(w, 0, sizeof *w);
}

/* Build the wall geometry from [periphery]; 0, or 2 with a message (bad input). */
static int wall_geometry(const skein_cfg *cfg, skein_wall_geom *g, char *err, size_t errlen)
{
    const skein_cfg_periphery *p = &cfg->periphery;
    double off = p->offset, ratio = 2.0;
    int nr, na;
    skein_status st;
    long nodes = p->nodes;
    if (p->shape == SKEIN_CFG_SHAPE_SPHERE) {
        ratio = 2.0;
    } else if (p->shape == SKEIN_CFG_SHAPE_SPHEROID) {
        ratio = skein_wall_meridian_ratio_spheroid(p->axes[0], p->axes[1]);
    } else if (p->shape == SKEIN_CFG_SHAPE_ELLIPSOID) {
        ratio = skein_wall_meridian_ratio_spheroid(p->axes[0], sqrt(p->axes[1] * p->axes[2]));
    }
    if (p->shape == SKEIN_CFG_SHAPE_REVOLUTION) {
        static const char *const names[2] = {"x", "r"};
        char path[SKEIN_CFG_PATH_MAX + 64];
        double *cols[2];
        size_t np;
        int rc;
        if (!p->profile[0]) {
            snprintf(err, errlen, "%s: [periphery] shape = revolution needs a profile file", cfg->path);
            return 2;
        }
        skein_cfg_resolve_path(cfg, p->profile, path, sizeof path);
        rc = skein_tool_csv_read(path, 2, names, cols, &np, NULL, err, errlen);
        if (rc)
            return rc;
        ratio = skein_wall_meridian_ratio_profile(np, cols[0], cols[1]);
        st = skein_wall_ring_grid_ratio(nodes, ratio, &nr, &na);
        if (st == SKEIN_OK)
            st = skein_wall_geom_revolution(g, np, cols[0], cols[1], off, nr, na);
        skein_tool_csv_free(2, cols, NULL);
        if (st != SKEIN_OK) {
            snprintf(err, errlen, "%s: profile: %s (needs >= 4 samples from pole to pole, r = 0 at both "
                     "ends and > 0 between, at most %d samples)", path, skein_status_str(st),
                     SKEIN_WALL_MAX_PROFILE);
            return 2;
        }
        return 0;
    }
    st = skein_wall_ring_grid_ratio(nodes, ratio, &nr, &na);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: [periphery] nodes = %ld: %s (ring grid limits: %d rings, %d azimuths, "
                 "%d nodes in this build)", cfg->path, nodes, skein_status_str(st), SKEIN_WALL_MAX_RINGS,
                 SKEIN_WALL_MAX_AZIMUTH, SKEIN_MAX_WALL_NODES);
        return 2;
    }
    if (p->shape == SKEIN_CFG_SHAPE_SPHERE)
        st = skein_wall_geom_sphere(g, off * p->radius, nr, na);
    else if (p->shape == SKEIN_CFG_SHAPE_SPHEROID)
        st = skein_wall_geom_spheroid(g, off * p->axes[0], off * p->axes[1], nr, na);
    else
        st = skein_wall_geom_ellipsoid(g, off * p->axes[0], off * p->axes[1], off * p->axes[2], nr, na);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: [periphery]: %s", cfg->path, skein_status_str(st));
        return 2;
    }
    return 0;
}

static int wall_prepare(const skein_cfg *cfg, sample_wall *w, char *err, size_t errlen)
{
    int rc;
    skein_status st;
    int method = SKEIN_WALL_AUTO;
    memset(w, 0, sizeof *w);
    if (cfg->periphery.shape == SKEIN_CFG_SHAPE_NONE)
        return 0;
    w->present = 1;
    w->geom = malloc(sizeof *w->geom);
    w->solver = malloc(sizeof *w->solver);
    w->work = malloc(sizeof *w->work);
    w->qx = malloc(SKEIN_MAX_WALL_NODES * sizeof *w->qx);
    w->qy = malloc(SKEIN_MAX_WALL_NODES * sizeof *w->qy);
    w->qz = malloc(SKEIN_MAX_WALL_NODES * sizeof *w->qz);
    if (!w->geom || !w->solver || !w->work || !w->qx || !w->qy || !w->qz) {
        snprintf(err, errlen, "out of memory for the wall solver");
        return 1;
    }
    rc = wall_geometry(cfg, w->geom, err, errlen);
    if (rc)
        return rc;
    if (!w->geom->axisymmetric && w->geom->n <= SKEIN_MAX_DENSE_WALL_NODES) {
        w->dense = malloc(sizeof *w->dense);  /* only the pages of 9 n^2 doubles get touched */
        if (w->dense)
            method = SKEIN_WALL_DENSE;
    }
    st = skein_wall_setup(w->solver, w->geom, method, w->dense, w->work);
    if (st != SKEIN_OK) {
        snprintf(err, errlen, "%s: wall solver setup failed: %s", cfg->path, skein_status_str(st));
        return 1;
    }
    return 0;
}

/* u(targets) += every non-wall source: point forces/torques at time t and extra Stokeslets. */
static skein_status other_sources(const skein_cfg *cfg, const skein_point_force *pf, size_t npf,
                                  const sample_sources *src, double t, size_t nt, const double *tx,
                                  const double *ty, const double *tz, double *ux, double *uy, double *uz)
{
    double mu = cfg->fluid.viscosity;
    skein_status st = skein_point_force_velocity(npf, pf, t, mu, nt, tx, ty, tz, ux, uy, uz);
    if (st == SKEIN_OK && src && src->n)
        st = skein_stokeslet_sum(nt, tx, ty, tz, src->n, src->x, src->y, src->z, src->fx, src->fy,
                                 src->fz, mu, ux, uy, uz);
    return st;
}

static void usage_error(const char *msg)
{
    fprintf(stderr, "skein sample: %s\n", msg);
    skein_tool_print_usage("sample", stderr);
}

int skein_cmd_sample(int argc, char **argv)
{
    const char *cfg_arg = NULL, *pts_path = NULL, *out_path = NULL;
    static const char *const names[3] = {"x", "y", "z"};
    char err[SKEIN_CFG_ERR_MAX + 256], cfgpath[SKEIN_CFG_PATH_MAX + 16];
    skein_cfg *cfg = NULL;
    skein_point_force pf[SKEIN_MAX_POINT_FORCES > 0 ? SKEIN_MAX_POINT_FORCES : 1];
    sample_wall wall;
    sample_sources src = {0, 0, 0, 0, 0, 0, 0};
    double *p[3] = {NULL, NULL, NULL}, *u[3] = {NULL, NULL, NULL};
    int *lines = NULL, rc = SKEIN_EXIT_OK, i;
    size_t n = 0, k, npf;
    skein_status st;
    struct stat sb;
    FILE *out = stdout;
    skein_tool_afile af;

    memset(&wall, 0, sizeof wall);
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--points") && i + 1 < argc)
            pts_path = argv[++i];
        else if (!strcmp(argv[i], "-o") && i + 1 < argc)
            out_path = argv[++i];
        else if (argv[i][0] == '-') {
            snprintf(err, sizeof err, "unknown or incomplete option '%s'", argv[i]);
            usage_error(err);
            return SKEIN_EXIT_USAGE;
        } else if (!cfg_arg)
            cfg_arg = argv[i];
        else {
            snprintf(err, sizeof err, "unexpected argument '%s'", argv[i]);
            usage_error(err);
            return SKEIN_EXIT_USAGE;
        }
    }
    if (!cfg_arg || !pts_path) {
        usage_error("needs CONFIG (or run DIR) and --points FILE.csv");
        return SKEIN_EXIT_USAGE;
    }
    /* a run directory: its resolved run.ini (the t = 0 state; checkpoints come later) */
    if (stat(cfg_arg, &sb) == 0 && S_ISDIR(sb.st_mode))
        snprintf(cfgpath, sizeof cfgpath, "%s/run.ini", cfg_arg);
    else
        snprintf(cfgpath, sizeof cfgpath, "%s", cfg_arg);
    cfg = malloc(sizeof *cfg);
    if (!cfg) {
        fprintf(stderr, "skein sample: out of memory\n");
        return SKEIN_EXIT_RUNTIME;
    }
    if (skein_cfg_load(cfgpath, cfg, err, sizeof err) != 0) {
        fprintf(stderr, "skein sample: %s\n", err);
        free(cfg);
        return SKEIN_EXIT_USAGE;
    }
    if (!cfg->has_carpet && (cfg->fibers.count > 0 || cfg->n_fiber > 0 || cfg->has_nucleus))
        fprintf(stderr, "skein sample: note: %s has fibers/nucleus; this version samples the "
                "point forces and the wall only\n", cfgpath);
    if (skein_tool_csv_read(pts_path, 3, names, p, &n, &lines, err, sizeof err) != 0) {
        fprintf(stderr, "skein sample: %s\n", err);
        rc = SKEIN_EXIT_USAGE;
        goto done;
    }
    if (cfg->has_carpet) {
        /* the active-carpet model owns its wall and nucleus (tools/model_carpet.c) */
        if (cfg->n_point_force > 0)
            fprintf(stderr, "skein sample: note: %s: [point_force] sections are not part of the "
                    "carpet model's flow and are ignored\n", cfgpath);
        for (i = 0; i < 3; i++)
            if (!(u[i] = calloc(n ? n : 1, sizeof *u[i]))) {
                fprintf(stderr, "skein sample: out of memory\n");
                rc = SKEIN_EXIT_RUNTIME;
                goto done;
            }
        rc = skein_tool_carpet_sample(cfg, n, p[0], p[1], p[2], u[0], u[1], u[2], err, sizeof err);
        if (rc) {
            fprintf(stderr, "skein sample: %s: %s\n", pts_path, err);
            goto done;
        }
        goto write;
    }
    if (cfg->run.threads >= 0 && skein_port_set_threads((int)cfg->run.threads) != SKEIN_OK)
        skein_port_set_threads(1);
    rc = wall_prepare(cfg, &wall, err, sizeof err);
    if (rc) {
        fprintf(stderr, "skein sample: %s\n", err);
        goto done;
    }
    if (wall.present)
        for (k = 0; k < n; k++)
            if (!skein_wall_contains(wall.geom, p[0][k], p[1][k], p[2][k])) {
                fprintf(stderr, "skein sample: %s:%d: point (%.17g, %.17g, %.17g) is not inside the "
                        "wall (the wall surface = offset %.17g x the [periphery] surface)\n", pts_path,
                        lines[k], p[0][k], p[1][k], p[2][k], cfg->periphery.offset);
                rc = SKEIN_EXIT_USAGE;
                goto done;
            }
    npf = (size_t)cfg->n_point_force;
    for (k = 0; k < npf; k++) {
        const skein_cfg_point_force *c = &cfg->point_force[k];
        memcpy(pf[k].position, c->position, sizeof pf[k].position);
        memcpy(pf[k].force, c->force, sizeof pf[k].force);
        memcpy(pf[k].torque, c->torque, sizeof pf[k].torque);
        pf[k].t_start = c->t_start;
        pf[k].t_end = c->t_end;
        if (wall.present && !skein_wall_contains(wall.geom, c->position[0], c->position[1], c->position[2])) {
            fprintf(stderr, "skein sample: %s:%d: [point_force] position (%g, %g, %g) is not inside the wall\n",
                    cfgpath, c->line, c->position[0], c->position[1], c->position[2]);
            rc = SKEIN_EXIT_USAGE;
            goto done;
        }
    }
    for (i = 0; i < 3; i++) {
        u[i] = calloc(n ? n : 1, sizeof *u[i]);
        if (!u[i]) {
            fprintf(stderr, "skein sample: out of memory\n");
            rc = SKEIN_EXIT_RUNTIME;
            goto done;
        }
    }
    st = other_sources(cfg, pf, npf, &src, 0.0, n, p[0], p[1], p[2], u[0], u[1], u[2]);
    if (st == SKEIN_OK && wall.present) {
        const skein_wall_geom *g = wall.geom;
        double *w[3];
        w[0] = calloc(g->n, sizeof(double));
        w[1] = calloc(g->n, sizeof(double));
        w[2] = calloc(g->n, sizeof(double));
        if (!w[0] || !w[1] || !w[2]) {
            free(w[0]); free(w[1]); free(w[2]);
            fprintf(stderr, "skein sample: out of memory\n");
            rc = SKEIN_EXIT_RUNTIME;
            goto done;
        }
        st = other_sources(cfg, pf, npf, &src, 0.0, g->n, g->x, g->y, g->z, w[0], w[1], w[2]);
        if (st == SKEIN_OK)
            st = skein_wall_solve(wall.solver, w[0], w[1], w[2], wall.qx, wall.qy, wall.qz, wall.work);
        if (st == SKEIN_OK)
            st = skein_wall_velocity(g, wall.qx, wall.qy, wall.qz, n, p[0], p[1], p[2], u[0], u[1], u[2]);
        free(w[0]); free(w[1]); free(w[2]);
    }
    if (st != SKEIN_OK) {
        fprintf(stderr, "skein sample: flow evaluation failed: %s\n", skein_status_str(st));
        rc = SKEIN_EXIT_RUNTIME;
        goto done;
    }
write:
    if (out_path && !(out = skein_tool_afile_open(&af, out_path))) {
        fprintf(stderr, "skein sample: %s: cannot write: %s\n", out_path, strerror(errno));
        rc = SKEIN_EXIT_RUNTIME;
        goto done;
    }
    fprintf(out, "x,y,z,ux,uy,uz\n");
    for (k = 0; k < n; k++)
        fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", p[0][k], p[1][k], p[2][k], u[0][k], u[1][k],
                u[2][k]);
    if (out_path) {
        if (skein_tool_afile_commit(&af) != 0) {
            fprintf(stderr, "skein sample: %s: write failed: %s\n", out_path, strerror(errno));
            rc = SKEIN_EXIT_RUNTIME;
        }
    } else if (fflush(stdout) != 0) {
        rc = SKEIN_EXIT_RUNTIME;
    }
done:
    skein_tool_csv_free(3, p, lines);
    for (i = 0; i < 3; i++)
        free(u[i]);
    wall_free(&wall);
    free(cfg);
    return rc;
}
