/* Model-specific checks of a parsed configuration before a run (run_checks.h). They read
 * only the config and kernel functions (placement, wall geometry), never a model's state,
 * so they stay valid whichever layer builds the model. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_anchor.h"
#include "skein_wall.h"
#include "profile.h"
#include "run_checks.h"
#include "cell_cfg.h"

/* "FILE:LINE: " (no line when 0) then the message; returns 2 */
static int refuse(const skein_cfg *cfg, int line, char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    int k = line > 0 ? snprintf(err, errlen, "%s:%d: ", cfg->path, line) : snprintf(err, errlen, "%s: ", cfg->path);
    if (k < 0 || (size_t)k >= errlen)
        return 2;
    va_start(ap, fmt);
    vsnprintf(err + k, errlen - (size_t)k, fmt, ap);
    va_end(ap);
    return 2;
}

/* ---- sections the model does not read ---------------------------------------------------- */

static const struct {
    const char *model;
    int section;
    const char *why;
} unused_sections[] = {
    {"carpet", SKEIN_CFG_SEC_FIBERS, "the active carpet has no discrete fibers"},
    {"carpet", SKEIN_CFG_SEC_FIBER, "the active carpet has no discrete fibers"},
    {"carpet", SKEIN_CFG_SEC_POINT_FORCE, "the active carpet takes no point forces"},
};

static int check_sections(const skein_cfg *cfg, const char *model, char *err, size_t errlen)
{
    size_t i;
    for (i = 0; i < sizeof unused_sections / sizeof unused_sections[0]; i++) {
        int line = cfg->lines.section[unused_sections[i].section];
        if (line && !strcmp(unused_sections[i].model, model))
            return refuse(cfg, line, err, errlen, "[%s]: %s; it would be ignored: remove the section",
                          skein_cfg_section_name(unused_sections[i].section), unused_sections[i].why);
    }
    return 0;
}

/* ---- output volume ------------------------------------------------------------------------ */

static int check_count(const skein_cfg *cfg, const char *key, double interval, long limit, const char *what,
                       const char *macro, char *err, size_t errlen)
{
    double n = floor(cfg->run.t_final / interval + 1e-9);
    if (n <= (double)limit)
        return 0;
    return refuse(cfg, skein_cfg_line(cfg, SKEIN_CFG_SEC_RUN, key), err, errlen,
                  "[run] %s = %g with t_final = %g would write %.0f %s, above the limit of %ld per run (%s); "
                  "use %s >= %g", key, interval, cfg->run.t_final, n, what, limit, macro, key,
                  cfg->run.t_final / (double)limit);
}

static int check_output(const skein_cfg *cfg, char *err, size_t errlen)
{
    int rc = check_count(cfg, "output_interval", cfg->run.output_interval, SKEIN_RUN_MAX_OUTPUTS,
                         cfg->output.frames ? "series rows and frames" : "series rows", "SKEIN_RUN_MAX_OUTPUTS",
                         err, errlen);
    if (rc)
        return rc;
    return check_count(cfg, "checkpoint_interval", cfg->run.checkpoint_interval, SKEIN_RUN_MAX_CHECKPOINTS,
                       "checkpoints", "SKEIN_RUN_MAX_CHECKPOINTS", err, errlen);
}

/* ---- carpet grids and the nucleus ---------------------------------------------------------- */

/* The carpet model's ring grid for a node count (the kernel's rule: the nearest 2 r^2). */
static long ring_grid_nodes(long nodes)
{
    long n = skein_carpet_rings_for_nodes(nodes);
    return 2 * n * n;
}

static int check_grid(const skein_cfg *cfg, int section, long nodes, long max, const char *macro, char *err,
                      size_t errlen)
{
    long grid = ring_grid_nodes(nodes);
    const char *fit;
    if (grid <= max)
        return 0;
    skein_cfg_preset_fit(macro, (double)grid, &fit);
    return refuse(cfg, skein_cfg_line(cfg, section, "nodes"), err, errlen,
                  "[%s] nodes = %ld: a ring grid of %ld nodes, above the compile-time maximum %s = %ld of this "
                  "build (preset %s); %s%s%s", skein_cfg_section_name(section), nodes, grid, macro, max,
                  SKEIN_PRESET_NAME, fit ? "rebuild with make PRESET=" : "no shipped preset holds it: rebuild with -D",
                  fit ? fit : macro, fit ? "" : "=<larger value>");
}

/* Is x strictly inside the carpet's wall (the [periphery] ellipsoid scaled by offset)? */
static int inside_ellipsoid_wall(const skein_cfg *cfg, const double x[3])
{
    const skein_cfg_periphery *p = &cfg->periphery;
    double a[3], q = 0;
    int k;
    for (k = 0; k < 3; k++) {
        a[k] = (p->shape == SKEIN_CFG_SHAPE_SPHERE ? p->radius : p->axes[k]) * p->offset;
        q += x[k] * x[k] / (a[k] * a[k]);
    }
    return q < 1.0;
}

static int check_nucleus(const skein_cfg *cfg, char *err, size_t errlen)
{
    const skein_cfg_nucleus *n = &cfg->nucleus;
    const skein_cfg_periphery *p = &cfg->periphery;
    int i, j, k;
    if (!cfg->has_nucleus || (p->shape != SKEIN_CFG_SHAPE_SPHERE && p->shape != SKEIN_CFG_SHAPE_SPHEROID &&
                              p->shape != SKEIN_CFG_SHAPE_ELLIPSOID))
        return 0; /* other walls: the carpet model refuses the shape itself */
    /* the centre and 26 points of the nucleus sphere (axes, edges and corners of a cube) */
    for (i = -1; i <= 1; i++)
        for (j = -1; j <= 1; j++)
            for (k = -1; k <= 1; k++) {
                double d = sqrt((double)(i * i + j * j + k * k)), x[3];
                double s = d > 0 ? n->radius / d : 0;
                x[0] = n->center[0] + s * i;
                x[1] = n->center[1] + s * j;
                x[2] = n->center[2] + s * k;
                if (!inside_ellipsoid_wall(cfg, x))
                    return refuse(cfg, skein_cfg_line(cfg, SKEIN_CFG_SEC_NUCLEUS, "center"), err, errlen,
                                  "[nucleus] center = %g %g %g, radius = %g: the nucleus reaches outside the cell "
                                  "wall (at %.4g %.4g %.4g); it must lie inside it", n->center[0], n->center[1],
                                  n->center[2], n->radius, x[0], x[1], x[2]);
            }
    return 0;
}

/* ---- revolution profiles ------------------------------------------------------------------- */

static int check_profile(const skein_cfg *cfg, char *err, size_t errlen)
{
    static const char *const names[2] = {"x", "r"};
    char path[SKEIN_CFG_PATH_MAX + 64];
    double *cols[2];
    int *lines = 0, rc = 0;
    size_t np, k;
    double dir = 0;
    if (cfg->periphery.shape != SKEIN_CFG_SHAPE_REVOLUTION || !cfg->periphery.profile[0])
        return 0;
    skein_cfg_resolve_path(cfg, cfg->periphery.profile, path, sizeof path);
    if ((rc = skein_tool_csv_read(path, 2, names, cols, &np, &lines, err, errlen)) != 0)
        return rc;
    /* the meridian runs from one pole to the other: x strictly monotone, one direction */
    for (k = 1; k < np && !rc; k++) {
        double d = cols[0][k] - cols[0][k - 1];
        if (dir == 0)
            dir = d;
        if (d == 0 || d * dir < 0) {
            snprintf(err, errlen, "%s:%d: x = %g after x = %g: a revolution profile goes from pole to pole with x "
                     "strictly %s (no repeated or backward x)", path, lines ? lines[k] : 0, cols[0][k],
                     cols[0][k - 1], dir > 0 ? "increasing" : "decreasing");
            rc = 2;
        }
    }
    skein_tool_csv_free(2, cols, lines);
    return rc;
}

/* ---- fibers inside the wall ---------------------------------------------------------------- */

typedef struct fit_scan {
    long bad, first;          /* fibers that leave the wall; index of the first */
    double first_s;           /* where the first one leaves (distance from its anchor) */
    double longest;           /* the longest length every leaving fiber keeps inside */
} fit_scan;

/* March along a + s d, s in (0, L]: 0 if inside throughout, else the first outside s. */
static double exit_distance(const skein_wall_geom *wall, const double a[3], const double d[3], double L, long steps)
{
    long k;
    for (k = 1; k <= steps; k++) {
        double s = L * (double)k / (double)steps;
        if (!skein_wall_contains(wall, a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]))
            return s;
    }
    return 0;
}

static void scan_fiber(fit_scan *f, long i, const skein_wall_geom *wall, const double a[3], const double dir[3],
                       double L, long steps)
{
    double n = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]), d[3], s;
    d[0] = dir[0] / n;
    d[1] = dir[1] / n;
    d[2] = dir[2] / n;
    s = exit_distance(wall, a, d, L, steps);
    if (s <= 0)
        return;
    if (f->bad++ == 0) {
        f->first = i;
        f->first_s = s;
    }
    f->longest = fmin(f->longest, s - L / (double)steps);
}

/* Anchors of [fibers] count on the attachment surface: the kernel's placement itself.
 * Returns 0, 1 (no memory) or -1 (the placement fails: the model reports it). */
static int place(const skein_cell_params *p, skein_anchors *a, skein_wall_geom *attach)
{
    skein_anchor_work *w = malloc(sizeof *w);
    skein_status st;
    if (!w)
        return 1;
    st = skein_cell_anchors(p, attach, a, w, NULL);
    free(w);
    return st == SKEIN_OK ? 0 : -1;
}

static int report_fit(const skein_cfg *cfg, const fit_scan *f, long total, int line, const char *what,
                      const double a[3], char *err, size_t errlen)
{
    return refuse(cfg, line, err, errlen,
                  "%s length = %g: %ld of %ld fibers leave the cell wall along their initial direction (the first, "
                  "from anchor %.4g %.4g %.4g, at distance %.3g from it); the longest length that keeps every fiber "
                  "inside is about %.3g", what, cfg->fibers.length, f->bad, total, a[0], a[1], a[2], f->first_s,
                  f->longest > 0 ? f->longest : 0.0);
}

static int check_fibers(const skein_cfg *cfg, char *err, size_t errlen)
{
    const double L = cfg->fibers.length;
    const long steps = 4 * (cfg->fibers.nodes - 1);
    skein_wall_geom *wall = 0, *attach = 0;
    skein_anchors *an = 0;
    skein_cell_params cp;
    skein_tool_cell_inputs in;
    fit_scan f;
    long i;
    int rc = 0;
    if (cfg->periphery.shape == SKEIN_CFG_SHAPE_NONE || cfg->fibers.initial_state[0] ||
        (cfg->fibers.count == 0 && cfg->n_fiber == 0))
        return 0; /* free space, or shapes from a file */
    memset(&in, 0, sizeof in);
    if (!(wall = malloc(sizeof *wall)) || !(attach = malloc(sizeof *attach)) || !(an = malloc(sizeof *an))) {
        snprintf(err, errlen, "out of memory for the fiber geometry checks");
        rc = 1;
        goto done;
    }
    if (skein_tool_cell_params(cfg, &cp, &in, err, errlen) != 0 ||
        skein_cell_wall_geometry(&cp, cp.offset, wall, NULL) != SKEIN_OK) {
        err[0] = 0; /* the model reports a bad wall with its own message */
        goto done;
    }
    memset(&f, 0, sizeof f);
    f.longest = L;
    for (i = 0; i < cfg->n_fiber; i++) {
        const skein_cfg_fiber *c = &cfg->fiber[i];
        if (!skein_wall_contains(wall, c->anchor[0], c->anchor[1], c->anchor[2]))
            continue; /* an anchor outside: the model says so, naming the section */
        memset(&f, 0, sizeof f);
        f.longest = L;
        scan_fiber(&f, i, wall, c->anchor, c->direction, L, steps);
        if (f.bad) {
            rc = refuse(cfg, c->line, err, errlen,
                        "[fiber] anchor = %g %g %g, direction = %g %g %g: with [fibers] length = %g the fiber leaves "
                        "the cell wall at distance %.3g from its anchor; shorten it or point it inward", c->anchor[0],
                        c->anchor[1], c->anchor[2], c->direction[0], c->direction[1], c->direction[2], L, f.first_s);
            goto done;
        }
    }
    if (cfg->fibers.count > 0) {
        int pr = place(&cp, an, attach);
        if (pr != 0) {
            if (pr < 0)
                err[0] = 0; /* a placement that fails is the model's message */
            rc = pr > 0 ? 1 : 0;
            goto done;
        }
        memset(&f, 0, sizeof f);
        f.longest = L;
        for (i = 0; i < cfg->fibers.count; i++) {
            const double a[3] = {an->x[i], an->y[i], an->z[i]}, d[3] = {an->nx[i], an->ny[i], an->nz[i]};
            scan_fiber(&f, i, wall, a, d, L, steps);
        }
        if (f.bad) {
            const double a[3] = {an->x[f.first], an->y[f.first], an->z[f.first]};
            rc = report_fit(cfg, &f, cfg->fibers.count, skein_cfg_line(cfg, SKEIN_CFG_SEC_FIBERS, "length"),
                            "[fibers]", a, err, errlen);
        }
    }
done:
    skein_tool_cell_inputs_free(&in);
    free(wall);
    free(attach);
    free(an);
    return rc;
}

int skein_tool_run_checks(const skein_cfg *cfg, const char *model, char *err, size_t errlen)
{
    int rc;
    err[0] = 0;
    if ((rc = check_sections(cfg, model, err, errlen)) != 0 || (rc = check_output(cfg, err, errlen)) != 0 ||
        (rc = check_profile(cfg, err, errlen)) != 0)
        return rc;
    if (!strcmp(model, "carpet")) {
        if ((rc = check_grid(cfg, SKEIN_CFG_SEC_CARPET, cfg->carpet.nodes, SKEIN_MAX_CARPET_NODES,
                             "SKEIN_MAX_CARPET_NODES", err, errlen)) != 0 ||
            (cfg->has_nucleus && (rc = check_grid(cfg, SKEIN_CFG_SEC_NUCLEUS, cfg->nucleus.nodes,
                                                  SKEIN_MAX_NUCLEUS_NODES, "SKEIN_MAX_NUCLEUS_NODES", err, errlen)) != 0))
            return rc;
        return check_nucleus(cfg, err, errlen);
    }
    if (cfg->has_nucleus) {
        if ((rc = check_grid(cfg, SKEIN_CFG_SEC_NUCLEUS, cfg->nucleus.nodes, SKEIN_MAX_NUCLEUS_NODES,
                             "SKEIN_MAX_NUCLEUS_NODES", err, errlen)) != 0 || (rc = check_nucleus(cfg, err, errlen)) != 0)
            return rc;
        if (cfg->periphery.near_wall)
            return refuse(cfg, skein_cfg_line(cfg, SKEIN_CFG_SEC_PERIPHERY, "near_wall"), err, errlen,
                          "[periphery] near_wall = on with a [nucleus]: the near-wall images and fine grid do not "
                          "see the nucleus yet; use near_wall = off (docs/fibers.md)");
        if (cfg->periphery.shape == SKEIN_CFG_SHAPE_NONE)
            return refuse(cfg, cfg->lines.section[SKEIN_CFG_SEC_NUCLEUS], err, errlen,
                          "[nucleus] needs a cell wall ([periphery] shape = none)");
    }
    return check_fibers(cfg, err, errlen);
}
