#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cell_cfg.h"
#include "fiber_state.h"
#include "profile.h"

static int shape_of(int cfg_shape)
{
    switch (cfg_shape) {
    case SKEIN_CFG_SHAPE_SPHERE: return SKEIN_CELL_SHAPE_SPHERE;
    case SKEIN_CFG_SHAPE_SPHEROID: return SKEIN_CELL_SHAPE_SPHEROID;
    case SKEIN_CFG_SHAPE_ELLIPSOID: return SKEIN_CELL_SHAPE_ELLIPSOID;
    case SKEIN_CFG_SHAPE_REVOLUTION: return SKEIN_CELL_SHAPE_REVOLUTION;
    default: return SKEIN_CELL_SHAPE_NONE;
    }
}

void skein_tool_cell_params_of(const skein_cfg *cfg, skein_cell_params *p)
{
    skein_fiber_params *f = &p->sim.fiber;
    skein_fiber_stepper *s = &p->sim.stepper;
    long i;
    skein_cell_params_default(p);
    f->length = cfg->fibers.length;
    f->nodes = (int)cfg->fibers.nodes;
    f->bending_rigidity = cfg->fibers.bending_rigidity;
    f->radius = cfg->fibers.radius;
    f->viscosity = cfg->fluid.viscosity;
    f->motor_force = cfg->fibers.motor_force;
    f->cargo_reaction = cfg->fibers.cargo_reaction ? 1 : 0;
    f->mobility = cfg->fibers.mobility == SKEIN_CFG_MOB_LEADING ? SKEIN_FIBER_MOB_LEADING : SKEIN_FIBER_MOB_SBT;
    f->time_order = (int)cfg->run.time_order;
    s->dt_min = cfg->run.dt_min;
    s->dt_max = cfg->run.dt_max;
    s->length_tol = cfg->run.length_tol;
    s->adaptive = cfg->run.adaptive ? 1 : 0;
    p->sim.hydro = cfg->run.implicit_hydro == SKEIN_CFG_HYDRO_LAGGED ? SKEIN_HYDRO_LAGGED : SKEIN_HYDRO_IMPLICIT;
    p->sim.gmres_tol = cfg->run.gmres_tol;
    p->sim.time_tol = cfg->run.time_tol;
    p->sim.summation = cfg->run.summation; /* same order as enum skein_summation */
    p->sim.summation_tol = cfg->run.summation_tol;
    p->sim.steric_strength = cfg->fibers.steric_strength;
    p->sim.steric_range = cfg->fibers.steric_range;
    p->dt = cfg->run.dt;
    p->seed = (uint64_t)cfg->run.seed;
    p->shape = shape_of(cfg->periphery.shape);
    p->radius = cfg->periphery.radius;
    memcpy(p->axes, cfg->periphery.axes, sizeof p->axes);
    p->wall_nodes = cfg->periphery.nodes;
    p->offset = cfg->periphery.offset;
    p->count = (int)cfg->fibers.count;
    p->placement = cfg->fibers.placement == SKEIN_CFG_PLACE_RANDOM          ? SKEIN_CELL_PLACE_RANDOM
                   : cfg->fibers.placement == SKEIN_CFG_PLACE_SPIRAL_RANDOM ? SKEIN_CELL_PLACE_SPIRAL_RANDOM
                                                                            : SKEIN_CELL_PLACE_FIBONACCI;
    p->min_spacing = cfg->fibers.min_spacing;
    p->perturbation = cfg->fibers.perturbation;
    if (cfg->has_nucleus) {
        p->has_nucleus = 1;
        memcpy(p->nucleus_center, cfg->nucleus.center, sizeof p->nucleus_center);
        p->nucleus_radius = cfg->nucleus.radius;
        p->nucleus_nodes = cfg->nucleus.nodes;
    }
    p->npf = (size_t)cfg->n_point_force;
    for (i = 0; i < cfg->n_point_force; i++) {
        const skein_cfg_point_force *c = &cfg->point_force[i];
        memcpy(p->pf[i].position, c->position, sizeof p->pf[i].position);
        memcpy(p->pf[i].force, c->force, sizeof p->pf[i].force);
        memcpy(p->pf[i].torque, c->torque, sizeof p->pf[i].torque);
        p->pf[i].t_start = c->t_start;
        p->pf[i].t_end = c->t_end;
    }
}

void skein_tool_cell_inputs_free(skein_tool_cell_inputs *in)
{
    free(in->profile[0]);
    free(in->profile[1]);
    free(in->anchors);
    free(in->dirs);
    free(in->state);
    memset(in, 0, sizeof *in);
}

static int read_profile(const skein_cfg *cfg, skein_cell_params *p, skein_tool_cell_inputs *in, char *err,
                        size_t errlen)
{
    static const char *const names[2] = {"x", "r"};
    char path[SKEIN_CFG_PATH_MAX + 64];
    size_t np;
    int rc;
    if (!cfg->periphery.profile[0]) {
        snprintf(err, errlen, "%s: [periphery] shape = revolution needs a profile file", cfg->path);
        return 2;
    }
    skein_cfg_resolve_path(cfg, cfg->periphery.profile, path, sizeof path);
    if ((rc = skein_tool_csv_read(path, 2, names, in->profile, &np, NULL, err, errlen)) != 0)
        return rc;
    p->n_profile = np;
    p->profile_x = in->profile[0];
    p->profile_r = in->profile[1];
    return 0;
}

static int read_initial_state(const skein_cfg *cfg, skein_cell_params *p, skein_tool_cell_inputs *in, char *err,
                              size_t errlen)
{
    char path[SKEIN_CFG_PATH_MAX + 64];
    skein_tool_fiber_state_header h;
    const skein_fiber *fib;
    long want = cfg->fibers.count + cfg->n_fiber;
    skein_cfg_resolve_path(cfg, cfg->fibers.initial_state, path, sizeof path);
    if (skein_tool_fiber_state_read(path, &h, &fib, &in->state, err, errlen) != 0)
        return 2;
    if ((want > 0 && h.count != want) || h.nodes != cfg->fibers.nodes ||
        fabs(h.length - cfg->fibers.length) > 1e-12 * h.length) {
        snprintf(err, errlen, "%s: initial state has %d fibers x %d nodes of length %g; the config asks for %ld x %ld "
                 "of length %g", path, (int)h.count, (int)h.nodes, h.length, want > 0 ? want : (long)h.count,
                 cfg->fibers.nodes, cfg->fibers.length);
        return 2;
    }
    p->n_initial = h.count;
    p->initial = fib;
    return 0;
}

int skein_tool_cell_params(const skein_cfg *cfg, skein_cell_params *p, skein_tool_cell_inputs *in,
                           char *err, size_t errlen)
{
    long i;
    int rc;
    memset(in, 0, sizeof *in);
    skein_tool_cell_params_of(cfg, p);
    if (cfg->periphery.shape == SKEIN_CFG_SHAPE_REVOLUTION && (rc = read_profile(cfg, p, in, err, errlen)) != 0)
        return rc;
    if (cfg->n_fiber > 0) {
        in->anchors = malloc(3 * (size_t)cfg->n_fiber * sizeof(double));
        in->dirs = malloc(3 * (size_t)cfg->n_fiber * sizeof(double));
        if (!in->anchors || !in->dirs) {
            snprintf(err, errlen, "out of memory for %ld fibers", cfg->n_fiber);
            return 1;
        }
        for (i = 0; i < cfg->n_fiber; i++) {
            memcpy(in->anchors + 3 * i, cfg->fiber[i].anchor, 3 * sizeof(double));
            memcpy(in->dirs + 3 * i, cfg->fiber[i].direction, 3 * sizeof(double));
        }
        p->n_fixed = (int)cfg->n_fiber;
        p->fixed_anchors = in->anchors;
        p->fixed_dirs = in->dirs;
    }
    if (cfg->fibers.initial_state[0])
        return read_initial_state(cfg, p, in, err, errlen);
    return 0;
}

static int outside(const skein_cfg *cfg, int line, const char *what, const double x[3], char *err, size_t errlen)
{
    snprintf(err, errlen, "%s:%d: %s = %g %g %g is not inside the cell wall", cfg->path, line, what, x[0], x[1], x[2]);
    return 2;
}

int skein_tool_cell_init_message(const skein_cfg *cfg, const skein_cell *c, skein_status st, char *err,
                                 size_t errlen)
{
    const skein_cell_diag *d = &c->diag;
    const char *why = skein_status_str(st);
    long k = d->index;
    switch (d->fault) {
    case SKEIN_CELL_FAULT_FIBER_PARAMS:
        snprintf(err, errlen, "%s: [fibers]: invalid parameters (%s; radius must be < length / sqrt(e))", cfg->path, why);
        return 2;
    case SKEIN_CELL_FAULT_WALL_GRID:
        snprintf(err, errlen, "%s: [periphery] nodes = %ld: %s (ring grid limits: %d rings, %d azimuths, %d nodes in "
                 "this build)", cfg->path, cfg->periphery.nodes, why, SKEIN_WALL_MAX_RINGS, SKEIN_WALL_MAX_AZIMUTH,
                 SKEIN_MAX_WALL_NODES);
        return 2;
    case SKEIN_CELL_FAULT_WALL_SHAPE:
        if (cfg->periphery.shape == SKEIN_CFG_SHAPE_REVOLUTION) {
            char path[SKEIN_CFG_PATH_MAX + 64];
            skein_cfg_resolve_path(cfg, cfg->periphery.profile, path, sizeof path);
            snprintf(err, errlen, "%s: profile: %s (needs >= 4 samples from pole to pole, r = 0 at both ends and > 0 "
                     "between, at most %d samples)", path, why, SKEIN_WALL_MAX_PROFILE);
        } else
            snprintf(err, errlen, "%s: [periphery]: %s", cfg->path, why);
        return 2;
    case SKEIN_CELL_FAULT_WALL_SETUP:
        snprintf(err, errlen, "%s: wall solver setup failed: %s", cfg->path, why);
        return 1;
    case SKEIN_CELL_FAULT_POINT_FORCE:
        return outside(cfg, cfg->point_force[k].line, "[point_force] position", cfg->point_force[k].position, err, errlen);
    case SKEIN_CELL_FAULT_NO_WALL:
        snprintf(err, errlen, "%s: [fibers] count = %ld needs a wall to place them on ([periphery] shape = none); "
                 "give [fiber] sections instead", cfg->path, cfg->fibers.count);
        return 2;
    case SKEIN_CELL_FAULT_PLACEMENT:
        if (st == SKEIN_ERR_GEOMETRY)
            snprintf(err, errlen, "%s: [fibers] count = %ld do not fit on the attachment surface (area %.4g) at "
                     "min_spacing = %g: %s; at most about %.0f fit at random (random sequential adsorption), "
                     "or lower min_spacing", cfg->path, cfg->fibers.count, d->area, cfg->fibers.min_spacing,
                     cfg->fibers.placement == SKEIN_CFG_PLACE_RANDOM ? "random placement gave up"
                                                                      : "the Fibonacci lattice is too dense",
                     skein_anchor_random_capacity(d->area, cfg->fibers.min_spacing));
        else
            snprintf(err, errlen, "%s: [fibers] placement: %s", cfg->path, why);
        return 2;
    case SKEIN_CELL_FAULT_FIXED_OUTSIDE:
        return outside(cfg, cfg->fiber[k].line, "[fiber] anchor", cfg->fiber[k].anchor, err, errlen);
    case SKEIN_CELL_FAULT_FLOW:
        snprintf(err, errlen, "%s: the initial flow failed: %s", cfg->path, why);
        return 1;
    case SKEIN_CELL_FAULT_NEAR_WALL:
        snprintf(err, errlen, "%s: near-wall setup failed: %s", cfg->path, why);
        return 1;
    case SKEIN_CELL_FAULT_NUCLEUS_GRID:
        snprintf(err, errlen, "%s:%d: [nucleus] nodes = %ld, radius = %g: %s (at most SKEIN_MAX_NUCLEUS_NODES = %d "
                 "nodes in this build)", cfg->path, skein_cfg_line(cfg, SKEIN_CFG_SEC_NUCLEUS, "nodes"),
                 cfg->nucleus.nodes, cfg->nucleus.radius, why, SKEIN_MAX_NUCLEUS_NODES);
        return 2;
    case SKEIN_CELL_FAULT_NUCLEUS_OUTSIDE:
        snprintf(err, errlen, "%s:%d: [nucleus] center = %g %g %g, radius = %g: the nucleus reaches outside the cell "
                 "wall; it must lie inside it", cfg->path, skein_cfg_line(cfg, SKEIN_CFG_SEC_NUCLEUS, "center"),
                 cfg->nucleus.center[0], cfg->nucleus.center[1], cfg->nucleus.center[2], cfg->nucleus.radius);
        return 2;
    case SKEIN_CELL_FAULT_NUCLEUS_FIBER: {
        const skein_fiber *f = &c->sim.set.fiber[k];
        snprintf(err, errlen, "%s:%d: [nucleus] center = %g %g %g, radius = %g: fiber %ld (anchor %.4g %.4g %.4g) "
                 "comes within one nucleus node spacing (%.3g) of the nucleus at the start; move or shrink the "
                 "nucleus, or shorten the fibers", cfg->path, skein_cfg_line(cfg, SKEIN_CFG_SEC_NUCLEUS, "center"),
                 cfg->nucleus.center[0], cfg->nucleus.center[1], cfg->nucleus.center[2], cfg->nucleus.radius, k,
                 f->anchor[0], f->anchor[1], f->anchor[2], c->nucleus.spacing);
        return 2;
    }
    case SKEIN_CELL_FAULT_NUCLEUS_SETUP:
        snprintf(err, errlen, "%s: nucleus setup failed: %s", cfg->path, why);
        return st == SKEIN_ERR_UNSUPPORTED ? 2 : 1;
    case SKEIN_CELL_FAULT_SAMPLES:
        snprintf(err, errlen, "%s: more flow samples than SKEIN_CELL_MAX_SAMPLES = %d: %s", cfg->path,
                 SKEIN_CELL_MAX_SAMPLES, why);
        return 1;
    default:
        snprintf(err, errlen, "%s: setting up the fibers failed: %s", cfg->path, why);
        return st == SKEIN_ERR_LIMIT || st == SKEIN_ERR_ARG ? 2 : 1;
    }
}
