/* Many uncoupled fibers sharing one dt: parallel per-fiber implicit solves and the adaptive
 * step controller (accept/reject on solver success and inextensibility error). */
#include <math.h>
#include <string.h>
#include "skein_fiber.h"
#include "skein_port.h"

void skein_fiber_stepper_default(skein_fiber_stepper *s)
{
    /* the [run] defaults of the INI (one source of defaults: tests/test_config.c) */
    s->dt_min = 1e-6;
    s->dt_max = 0.1;
    s->length_tol = 1e-3;
    s->adaptive = 1;
    s->grow = 1.2;
}

skein_status skein_fiber_set_init(skein_fiber_set *s, const skein_fiber_params *p,
                                  const skein_fiber_stepper *st, int count, const double *anchors,
                                  const double *dirs, double dt0)
{
    skein_status r;
    int i;
    if (!s || !p || !st || count < 0 || (count > 0 && (!anchors || !dirs)))
        return SKEIN_ERR_ARG;
    if (count > SKEIN_MAX_FIBERS)
        return SKEIN_ERR_LIMIT;
    r = skein_fiber_params_check(p);
    if (r != SKEIN_OK)
        return r;
    if (!(st->dt_min > 0) || !(st->dt_max >= st->dt_min) || !(st->length_tol > 0) ||
        !(st->grow >= 1.0) || !(dt0 > 0) || !isfinite(dt0) || !isfinite(st->dt_max))
        return SKEIN_ERR_ARG;
    s->params = *p;
    s->stepper = *st;
    r = skein_fiber_disc_init(&s->disc, p->nodes, p->length);
    if (r != SKEIN_OK)
        return r;
    s->count = count;
    s->t = 0;
    s->dt = dt0 < st->dt_max ? dt0 : st->dt_max;
    s->steps = 0;
    s->rejected = 0;
    s->last_length_error = 0;
    for (i = 0; i < count; i++) {
        r = skein_fiber_init(&s->fiber[i], &s->disc, anchors + 3 * i, dirs + 3 * i);
        if (r != SKEIN_OK)
            return r;
    }
    return SKEIN_OK;
}

typedef struct step_ctx {
    skein_fiber_set *s;
    skein_fiber_workspace *ws;
    const double *u;
    double dt;
} step_ctx;

static void step_range(void *vctx, size_t begin, size_t end, int worker)
{
    step_ctx *c = (step_ctx *)vctx;
    skein_fiber_block *b = &c->ws->block[worker];
    double *z = c->ws->z[worker];
    int n = c->s->disc.n;
    size_t i;
    for (i = begin; i < end; i++) {
        skein_status st = skein_fiber_block_build(&c->s->disc, &c->s->params, &c->s->fiber[i], c->dt, b);
        if (st == SKEIN_OK)
            st = skein_fiber_block_solve(b, c->u ? c->u + (size_t)3 * n * i : NULL, z);
        if (st == SKEIN_OK) {
            skein_fiber_block_update(&c->s->disc, b, &c->s->fiber[i], z, &c->ws->trial[i]);
            c->ws->err[i] = skein_fiber_length_error(&c->s->disc, &c->ws->trial[i]);
            if (!isfinite(c->ws->err[i]) || !isfinite(c->ws->trial[i].speed))
                st = SKEIN_ERR_NAN;
        } else {
            c->ws->err[i] = NAN;
        }
        c->ws->status[i] = (int)st;
    }
}

skein_status skein_fiber_set_step(skein_fiber_set *s, skein_fiber_workspace *ws, const double *u,
                                  double t_stop, int *bad_fiber)
{
    double dt, tol;
    if (!s || !ws)
        return SKEIN_ERR_ARG;
    dt = s->dt;
    if (bad_fiber)
        *bad_fiber = -1;
    if (!(t_stop > s->t))
        return SKEIN_ERR_ARG;
    /* A state that is already over the tolerance (an initial shape that is not exactly
     * inextensible) is accepted back as long as each step cuts its error by 4: the Newton
     * form of the constraint squares it (e1 ~ e0^2 / 4). */
    tol = s->stepper.length_tol;
    {
        double e0 = skein_fiber_set_length_error(s);
        if (0.25 * e0 > tol)
            tol = 0.25 * e0;
    }
    for (;;) {
        step_ctx c;
        double dt_use = dt, err = 0;
        int clipped = 0, worst = -1, i;
        skein_status st, fail = SKEIN_OK;
        if (s->t + dt_use >= t_stop) {
            dt_use = t_stop - s->t;
            clipped = 1;
        }
        c.s = s;
        c.ws = ws;
        c.u = u;
        c.dt = dt_use;
        st = skein_port_parallel_for((size_t)s->count, step_range, &c);
        if (st != SKEIN_OK)
            return st;
        /* fixed-order reduction: the verdict never depends on the thread split */
        for (i = 0; i < s->count; i++) {
            if (ws->status[i] != SKEIN_OK) {
                if (fail == SKEIN_OK) {
                    fail = (skein_status)ws->status[i];
                    worst = i;
                }
            } else if (ws->err[i] > err) {
                err = ws->err[i];
                if (fail == SKEIN_OK)
                    worst = i;
            }
        }
        if (fail == SKEIN_OK && err <= tol) {
            for (i = 0; i < s->count; i++)
                s->fiber[i] = ws->trial[i];
            s->t = clipped ? t_stop : s->t + dt_use;
            s->steps++;
            s->last_length_error = err;
            if (s->stepper.adaptive && !clipped && err < 0.25 * tol) {
                dt *= s->stepper.grow;
                if (dt > s->stepper.dt_max)
                    dt = s->stepper.dt_max;
            }
            s->dt = dt;
            return SKEIN_OK;
        }
        s->rejected++;
        if (bad_fiber)
            *bad_fiber = worst;
        if (!s->stepper.adaptive)
            return fail != SKEIN_OK ? fail : SKEIN_ERR_DT_MIN;
        dt = 0.5 * dt_use;
        if (dt < s->stepper.dt_min) {
            s->dt = s->stepper.dt_min;
            return SKEIN_ERR_DT_MIN;
        }
    }
}

double skein_fiber_set_energy(const skein_fiber_set *s)
{
    double e = 0;
    int i;
    for (i = 0; i < s->count; i++)
        e += skein_fiber_energy(&s->disc, &s->fiber[i], s->params.bending_rigidity);
    return e;
}

double skein_fiber_set_length_error(const skein_fiber_set *s)
{
    double e = 0;
    int i;
    for (i = 0; i < s->count; i++) {
        double v = skein_fiber_length_error(&s->disc, &s->fiber[i]);
        if (v != v)
            return v;
        if (v > e)
            e = v;
    }
    return e;
}

double skein_fiber_set_max_speed(const skein_fiber_set *s)
{
    double v = 0;
    int i;
    for (i = 0; i < s->count; i++)
        if (s->fiber[i].speed > v || s->fiber[i].speed != s->fiber[i].speed)
            v = s->fiber[i].speed;
    return v;
}
