/* The cell model's lifecycle, stepping and observables (include/skein_cell.h). */
#include <math.h>
#include <string.h>
#include "cell_internal.h"
#include "skein_flowfit.h"

void skein_cell_params_default(skein_cell_params *p)
{
    size_t k;
    memset(p, 0, sizeof *p);
    skein_sim_params_default(&p->sim);
    p->dt = 0.01;
    p->seed = 1;
    p->shape = SKEIN_CELL_SHAPE_SPHERE;
    p->radius = 5.0;
    p->axes[0] = 6.0;
    p->axes[1] = 4.0;
    p->axes[2] = 4.0;
    p->wall_nodes = 2000;
    p->offset = 1.04;
    p->placement = SKEIN_CELL_PLACE_FIBONACCI;
    p->min_spacing = 0.1;
    p->perturbation = 1e-4;
    p->nucleus_radius = 1.0;
    p->nucleus_nodes = 400;
    for (k = 0; k < sizeof p->pf / sizeof p->pf[0]; k++)
        p->pf[k].t_end = 1e300; /* a point force acts from t = 0 on (the [point_force] default) */
}

skein_status skein_cell_record_fault(skein_cell *c, int fault, skein_status st, long index)
{
    c->diag.fault = fault;
    c->diag.status = st;
    c->diag.index = index;
    return st;
}

static int inside_wall(const skein_cell *c, const double x[3])
{
    return !c->has_wall || skein_wall_contains(&c->wall, x[0], x[1], x[2]);
}

static skein_status check_params(skein_cell *c, const skein_cell_params *p)
{
    skein_status st = skein_fiber_params_check(&p->sim.fiber);
    if (st != SKEIN_OK)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_FIBER_PARAMS, st, -1);
    if (p->npf > SKEIN_MAX_POINT_FORCES || p->count > SKEIN_MAX_FIBERS || p->n_fixed > SKEIN_MAX_FIBERS ||
        p->n_initial > SKEIN_MAX_FIBERS || (long)p->count + p->n_fixed > SKEIN_MAX_FIBERS)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_FIBERS, SKEIN_ERR_LIMIT, -1);
    if (p->count < 0 || p->n_fixed < 0 || p->n_initial < 0 || (p->n_fixed && (!p->fixed_anchors || !p->fixed_dirs)) ||
        (p->n_initial && !p->initial) || !(p->dt > 0))
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_FIBERS, SKEIN_ERR_ARG, -1);
    return SKEIN_OK;
}

/* Anchors of every fiber into w->u.place (fixed, placed; placeholders for initial shapes
 * that bring their own) and their count. */
static skein_status anchors_of(skein_cell *c, skein_cell_work *w, const skein_cell_params *p, int *count)
{
    int placed = p->count + p->n_fixed, i;
    skein_status st;
    size_t k;
    for (k = 0; k < p->npf; k++)
        if (!inside_wall(c, p->pf[k].position))
            return skein_cell_record_fault(c, SKEIN_CELL_FAULT_POINT_FORCE, SKEIN_ERR_GEOMETRY, (long)k);
    if (p->n_initial > 0 && placed == 0) {
        for (i = 0; i < 3 * p->n_initial; i++)
            w->u.place.an[i] = w->u.place.dr[i] = 0.0;
        for (i = 0; i < p->n_initial; i++)
            w->u.place.dr[3 * i + 2] = 1.0; /* replaced by the initial shapes */
        *count = p->n_initial;
        return SKEIN_OK;
    }
    if ((st = skein_cell_place_anchors(c, w, p)) != SKEIN_OK)
        return st;
    for (i = 0; i < p->n_fixed; i++)
        if (!inside_wall(c, &w->u.place.an[3 * i]))
            return skein_cell_record_fault(c, SKEIN_CELL_FAULT_FIXED_OUTSIDE, SKEIN_ERR_GEOMETRY, i);
    if (p->n_initial > 0 && p->n_initial != placed)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_INITIAL, SKEIN_ERR_ARG, -1);
    *count = placed;
    return SKEIN_OK;
}

/* The coupled fibers at the anchors of w->u.place, in c's wall, with p's point forces. */
static skein_status init_sim(skein_cell *c, skein_cell_work *w, const skein_cell_params *p, int count)
{
    skein_sim_def d;
    skein_sim_def_default(&d);
    d.params = p->sim;
    d.count = count;
    d.anchors = w->u.place.an;
    d.dirs = w->u.place.dr;
    d.wall = c->has_wall ? &c->wall : 0;
    d.wsolver = c->has_wall ? &c->solver : 0;
    d.npf = p->npf;
    d.pf = p->pf;
    d.dt0 = p->dt;
    return skein_sim_init(&c->sim, &w->sim, &d);
}

/* The nucleus's grid, inside the wall (every node). */
static skein_status setup_nucleus(skein_cell *c, const skein_cell_params *p)
{
    skein_status st = skein_nucleus_setup(&c->nucleus, p->nucleus_center, p->nucleus_radius, p->nucleus_nodes);
    size_t k;
    if (st != SKEIN_OK)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_NUCLEUS_GRID, st, -1);
    for (k = 0; k < c->nucleus.n; k++)
        if (!c->has_wall || !skein_wall_contains(&c->wall, c->nucleus.x[k], c->nucleus.y[k], c->nucleus.z[k]))
            return skein_cell_record_fault(c, SKEIN_CELL_FAULT_NUCLEUS_OUTSIDE, SKEIN_ERR_GEOMETRY, -1);
    c->has_nucleus = 1;
    return SKEIN_OK;
}

/* Every fiber's nodes and plus end at least one nucleus spacing outside the sphere (closer,
 * the nucleus's smooth quadrature is O(1) wrong), then the nucleus into the sim. */
static skein_status attach_nucleus(skein_cell *c, skein_cell_work *w)
{
    const skein_fiber_set *s = &c->sim.set;
    double *x3 = w->sim.nodes3[0], gap = c->nucleus.spacing;
    int i, j, n = s->disc.n;
    skein_status st;
    for (i = 0; i < s->count; i++) {
        double tip[3];
        skein_fiber_nodes(&s->disc, &s->fiber[i], x3);
        skein_fiber_tip(&s->disc, &s->fiber[i], tip);
        if (skein_nucleus_gap(&c->nucleus, tip) < gap || skein_nucleus_gap(&c->nucleus, s->fiber[i].anchor) < gap)
            return skein_cell_record_fault(c, SKEIN_CELL_FAULT_NUCLEUS_FIBER, SKEIN_ERR_GEOMETRY, i);
        for (j = 0; j < n; j++) {
            double x[3];
            x[0] = x3[3 * j];
            x[1] = x3[3 * j + 1];
            x[2] = x3[3 * j + 2];
            if (skein_nucleus_gap(&c->nucleus, x) < gap)
                return skein_cell_record_fault(c, SKEIN_CELL_FAULT_NUCLEUS_FIBER, SKEIN_ERR_GEOMETRY, i);
        }
    }
    if ((st = skein_sim_set_nucleus(&c->sim, &w->sim, &c->nucleus)) != SKEIN_OK)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_NUCLEUS_SETUP, st, -1);
    return SKEIN_OK;
}

skein_status skein_cell_init(skein_cell *c, skein_cell_work *w, const skein_cell_params *p)
{
    skein_status st;
    int count = 0;
    if (!c || !w || !p)
        return SKEIN_ERR_ARG;
    memset(&c->diag, 0, sizeof c->diag);
    c->diag.index = -1;
    c->p = *p;
    c->p.profile_x = c->p.profile_r = 0;
    c->p.fixed_anchors = c->p.fixed_dirs = 0;
    c->p.initial = 0;
    c->p.n_profile = 0;
    c->has_wall = 0;
    c->has_nucleus = 0;
    c->ns = 0;
    if ((st = check_params(c, p)) != SKEIN_OK || (st = skein_cell_setup_wall(c, w, p)) != SKEIN_OK ||
        (p->has_nucleus && (st = setup_nucleus(c, p)) != SKEIN_OK) || (st = anchors_of(c, w, p, &count)) != SKEIN_OK)
        return st;
    if ((st = init_sim(c, w, p, count)) != SKEIN_OK)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_FIBERS, st, -1);
    if (p->near && c->has_wall && (st = skein_sim_set_near_wall(&c->sim, &w->sim, p->near)) != SKEIN_OK)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_NEAR_WALL, st, -1);
    if (p->n_initial > 0) {
        int i;
        memcpy(c->sim.set.fiber, p->initial, (size_t)p->n_initial * sizeof(skein_fiber));
        /* a new run: the shapes' previous step (before `skein perturb` moved them, say) is
           not this run's, and a BDF2 step or an error estimate built on it is garbage */
        for (i = 0; i < p->n_initial; i++)
            c->sim.set.fiber[i].dt_prev = 0;
    } else
        skein_cell_perturb_straight(c);
    if (c->has_nucleus)
        st = attach_nucleus(c, w); /* computes the flow with the nucleus */
    else if ((st = skein_sim_refresh_flow(&c->sim, &w->sim)) != SKEIN_OK)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_FLOW, st, -1);
    if (st != SKEIN_OK)
        return st;
    return skein_cell_make_samples(c);
}

/* After a step: no fiber node or plus end inside the nucleus (the flow there is meaningless
 * and nothing pushes a fiber out: no contact force). */
static skein_status fibers_outside_nucleus(const skein_cell *c, skein_cell_work *w, int *bad_fiber)
{
    const skein_fiber_set *s = &c->sim.set;
    double *x3 = w->sim.nodes3[0];
    int i, j, n = s->disc.n;
    for (i = 0; i < s->count; i++) {
        double tip[3];
        skein_fiber_nodes(&s->disc, &s->fiber[i], x3);
        skein_fiber_tip(&s->disc, &s->fiber[i], tip);
        for (j = 0; j <= n; j++) {
            const double *x = j < n ? x3 + 3 * j : tip;
            if (skein_nucleus_gap(&c->nucleus, x) <= 0) {
                if (bad_fiber)
                    *bad_fiber = i;
                return SKEIN_ERR_GEOMETRY;
            }
        }
    }
    return SKEIN_OK;
}

skein_status skein_cell_step(skein_cell *c, skein_cell_work *w, double t_stop, int *bad_fiber)
{
    skein_fiber_set *s;
    if (!c || !w)
        return SKEIN_ERR_ARG;
    s = &c->sim.set;
    if (s->count > 0) {
        skein_status st = skein_sim_step(&c->sim, &w->sim, t_stop, bad_fiber);
        if (st == SKEIN_OK && c->has_nucleus)
            st = fibers_outside_nucleus(c, w, bad_fiber);
        return st;
    }
    /* nothing moves (point forces only): time advances in steps of dt */
    if (bad_fiber)
        *bad_fiber = -1;
    if (!(t_stop > s->t))
        return SKEIN_ERR_ARG;
    {
        double dt = fmin(s->dt, t_stop - s->t);
        s->t = s->t + dt >= t_stop ? t_stop : s->t + dt;
    }
    s->steps++;
    c->sim.flow_t = s->t;
    return SKEIN_OK;
}

skein_status skein_cell_observe(const skein_cell *c, skein_cell_work *w, skein_cell_observables *o)
{
    const skein_sim *s;
    skein_rigid_fit fit;
    double *ux, *uy, *uz;
    int have = 0, k;
    if (!c || !w || !o)
        return SKEIN_ERR_ARG;
    s = &c->sim;
    ux = w->u.flow.ux;
    uy = w->u.flow.uy;
    uz = w->u.flow.uz;
    if (c->ns >= 3 && skein_sim_flow(s, c->ns, c->sx, c->sy, c->sz, ux, uy, uz) == SKEIN_OK &&
        skein_flow_rigid_fit(c->ns, c->sx, c->sy, c->sz, 0, ux, uy, uz, c->center, &fit) == SKEIN_OK)
        have = 1;
    if (!have) {
        fit.omega[0] = fit.omega[1] = fit.omega[2] = NAN;
        fit.phi_deg = fit.fraction = fit.max_speed = fit.kinetic = NAN;
    }
    o->energy = skein_fiber_set_energy(&s->set);
    for (k = 0; k < 3; k++) {
        o->omega[k] = fit.omega[k];
        o->tip[k] = NAN;
    }
    o->phi_deg = fit.phi_deg;
    o->rigid_fraction = fit.fraction;
    o->flow_max_speed = fit.max_speed;
    o->kinetic = c->ns ? fit.kinetic / (double)c->ns : NAN;
    o->max_speed = skein_fiber_set_max_speed(&s->set);
    o->length_error = skein_fiber_set_length_error(&s->set);
    o->gmres_iters = s->gmres_iters;
    if (s->set.count > 0)
        skein_fiber_tip(&s->set.disc, &s->set.fiber[0], o->tip);
    skein_sim_net_force(s, o->net_force);
    o->rejected = s->set.rejected;
    o->time_error = s->time_error;
    o->time_rejected = s->time_rejected;
    skein_sim_nucleus_force(s, o->nucleus_force, o->nucleus_torque);
    return SKEIN_OK;
}

skein_status skein_cell_flow(const skein_cell *c, size_t n, const double *x, const double *y,
                             const double *z, double *ux, double *uy, double *uz, long *bad)
{
    size_t k;
    if (bad)
        *bad = -1;
    if (!c || (n && (!x || !y || !z)))
        return SKEIN_ERR_ARG;
    for (k = 0; c->has_wall && k < n; k++)
        if (!skein_wall_contains(&c->wall, x[k], y[k], z[k])) {
            if (bad)
                *bad = (long)k;
            return SKEIN_ERR_GEOMETRY;
        }
    return skein_sim_flow(&c->sim, n, x, y, z, ux, uy, uz);
}

double skein_cell_time(const skein_cell *c) { return c->sim.set.t; }
double skein_cell_dt(const skein_cell *c) { return c->sim.set.dt; }
long skein_cell_steps(const skein_cell *c) { return c->sim.set.steps; }
const skein_fiber_set *skein_cell_fibers(const skein_cell *c) { return &c->sim.set; }
const skein_wall_geom *skein_cell_wall(const skein_cell *c) { return c->has_wall ? &c->wall : 0; }

void skein_cell_deinit(skein_cell *c)
{
    if (!c)
        return;
    skein_sim_deinit(&c->sim);
    c->has_wall = 0;
    c->has_nucleus = 0;
    c->ns = 0;
}
