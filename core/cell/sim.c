/* Coupled fiber-fluid-wall stepping (the method is described in include/skein_sim.h). */
#include <math.h>
#include <string.h>
#include "skein_sim.h"
#include "skein_port.h"
#include "../base/elem.h"
#include "contact.h"

void skein_sim_params_default(skein_sim_params *p)
{
    skein_fiber_params_default(&p->fiber);
    skein_fiber_stepper_default(&p->stepper);
    p->hydro = SKEIN_HYDRO_IMPLICIT;
    p->gmres_tol = 1e-8;
    p->gmres_max_iter = 300;
    p->lagged_corrections = 0;
    p->fiber.time_order = 2;
    p->time_tol = SKEIN_SIM_TIME_TOL_DEFAULT;
    p->summation = SKEIN_SUM_AUTO;
    p->summation_tol = 1e-7;
    p->steric_strength = 0;
    p->steric_range = 0;
}

static int nodes_of(const skein_sim *s) { return s->set.disc.n; }
static size_t unknowns_of(const skein_sim *s) { return (size_t)s->set.count * (size_t)(4 * nodes_of(s)); }

/* ---- per-fiber parallel passes ------------------------------------------------------------ */

typedef struct pass_ctx {
    skein_sim *s;
    skein_sim_work *w;
    const double *z;   /* Z (fiber-major, 4n each) */
    skein_status st[SKEIN_MAX_THREADS];
} pass_ctx;

/* Node positions of the frozen geometry of a step of size dt from fiber f: X^n, or for a
 * BDF2 step the extrapolation (1 + r) X^n - r X^{n-1}, r = dt / dt_prev, the geometry its
 * block is built at (skein_fiber_block_build). The hydrodynamic sums must see the same
 * geometry: frozen at X^n they lag the fibers by one step, an O(dt) error that leaves the
 * scheme first order in the coupling and that the Milne estimate (which assumes an O(dt^3)
 * local error) does not see. X is affine in (W, tip_c) with the same affine part at both
 * levels, so extrapolating W and tip_c extrapolates X. */
static void frozen_nodes(const skein_sim *s, const skein_fiber *f, double dt, double *x3)
{
    skein_fiber g;
    double r;
    int j, n = nodes_of(s);
    if (!(s->set.params.time_order == 2 && f->dt_prev > 0)) {
        skein_fiber_nodes(&s->set.disc, f, x3);
        return;
    }
    r = dt / f->dt_prev;
    g = *f;
    for (j = 0; j < 3 * n; j++)
        g.w[j] = (1.0 + r) * f->w[j] - r * f->w_prev[j];
    for (j = 0; j < 3; j++)
        g.tip_c[j] = (1.0 + r) * f->tip_c[j] - r * f->tip_c_prev[j];
    skein_fiber_nodes(&s->set.disc, &g, x3);
}

/* Frozen geometry: node positions SoA, and block factorisation, for fibers [b, e). */
static void build_range(void *c, size_t b, size_t e, int worker)
{
    pass_ctx *p = c;
    skein_sim *s = p->s;
    skein_sim_work *w = p->w;
    int n = nodes_of(s), j;
    size_t i;
    for (i = b; i < e; i++) {
        double *x3 = w->nodes3[worker];
        skein_status st = skein_fiber_block_build(&s->set.disc, &s->set.params, &s->set.fiber[i],
                                                  w->dt, &w->block[i]);
        if (st != SKEIN_OK && p->st[worker] == SKEIN_OK)
            p->st[worker] = st;
        frozen_nodes(s, &s->set.fiber[i], w->dt, x3);
        for (j = 0; j < n; j++) {
            size_t k = i * (size_t)n + (size_t)j;
            w->x[k] = x3[3 * j];
            w->y[k] = x3[3 * j + 1];
            w->z[k] = x3[3 * j + 2];
        }
    }
}

/* Weighted fluid forces f3 of fiber i at its frozen nodes, into w->fx.. */
static void store_forces(const skein_sim *s, skein_sim_work *w, size_t i, const double *f3)
{
    int n = nodes_of(s), j;
    for (j = 0; j < n; j++) {
        size_t k = i * (size_t)n + (size_t)j;
        double wt = s->set.disc.w[j];
        w->fx[k] = wt * f3[3 * j];
        w->fy[k] = wt * f3[3 * j + 1];
        w->fz[k] = wt * f3[3 * j + 2];
    }
}

enum force_part { FORCE_ALL, FORCE_LINEAR, FORCE_CONSTANT };

/* The fluid forces of z for fibers [b, e): all of them (skein_fiber_block_force), their part
 * linear in z (the GMRES operator's), or the rest (the force at z = 0). */
static void forces_of(pass_ctx *p, size_t b, size_t e, int worker, int part)
{
    static const double zero[SKEIN_FIBER_UNKNOWNS];
    size_t i;
    for (i = b; i < e; i++) {
        double *f3 = p->w->force3[worker];
        const skein_fiber_block *blk = &p->w->block[i];
        if (part == FORCE_LINEAR)
            skein_fiber_block_force_linear(&p->s->set.disc, blk, p->z + i * (size_t)(4 * nodes_of(p->s)), f3);
        else
            skein_fiber_block_force(&p->s->set.disc, blk,
                                    part == FORCE_CONSTANT ? zero : p->z + i * (size_t)(4 * nodes_of(p->s)), f3);
        store_forces(p->s, p->w, i, f3);
    }
}

static void force_range(void *c, size_t b, size_t e, int worker) { forces_of(c, b, e, worker, FORCE_ALL); }
static void linear_force_range(void *c, size_t b, size_t e, int worker) { forces_of(c, b, e, worker, FORCE_LINEAR); }
static void constant_force_range(void *c, size_t b, size_t e, int worker) { forces_of(c, b, e, worker, FORCE_CONSTANT); }

/* ---- fibers in contact (core/cell/contact.h) ---------------------------------------------- */

static double steric_cutoff(const skein_sim *s)
{
    return s->p.steric_range > 0 ? s->p.steric_range : 4.0 * s->set.params.radius;
}

/* The smallest eigenvalue of the fibers' local mobility per force density (contact.h). */
static double self_mobility(const skein_sim *s)
{
    double perp, par;
    skein_fiber_mobility_coeffs(&s->set.params, &perp, &par);
    return fmin(perp, par);
}

/* The contact grid of the frozen nodes (contact.h): cells as large as the longer of the two
 * ranges, the RPY blend's 8 a_pq and the steric repulsion's r_c. */
static skein_contact_grid contact_grid(const skein_sim *s, skein_sim_work *w)
{
    skein_contact_grid g;
    double h = 8.0 * skein_contact_radius(s->set.params.radius, s->set.params.viscosity, self_mobility(s),
                                          s->set.disc.w, nodes_of(s));
    if (s->p.steric_strength > 0 && steric_cutoff(s) > h)
        h = steric_cutoff(s);
    g.N = (size_t)s->set.count * (size_t)nodes_of(s);
    g.n = nodes_of(s);
    g.h = h;
    g.x = w->x;
    g.y = w->y;
    g.z = w->z;
    g.key = w->contact_key;
    g.order = w->contact_order;
    g.start = w->contact_start;
    return g;
}

typedef struct contact_ctx {
    const skein_sim *s;
    skein_sim_work *w;
    skein_contact_grid g;
    size_t pairs[SKEIN_MAX_THREADS];
} contact_ctx;

/* The repulsion on fibers [b, e) as a load on their blocks (none where no pair is in range,
 * so those blocks stay bit for bit as built). */
static void steric_range_fn(void *c, size_t b, size_t e, int worker)
{
    contact_ctx *p = c;
    size_t i;
    for (i = b; i < e; i++) {
        double *f3 = p->w->force3[worker];
        size_t np = skein_contact_steric(&p->g, (int)i, p->s->p.steric_strength, steric_cutoff(p->s),
                                         p->s->set.disc.w, f3);
        if (np) {
            skein_fiber_block_add_load(&p->w->block[i], f3);
            p->pairs[worker] += np;
        }
    }
}

/* One pass of fn over the fibers on the contact grid (bucketed by contact_setup); the pairs
 * the workers counted go to *pairs. */
static skein_status contact_pass(const skein_sim *s, skein_sim_work *w, skein_port_range_fn fn, size_t *pairs)
{
    contact_ctx c;
    skein_status st;
    int k;
    c.s = s;
    c.w = w;
    c.g = contact_grid(s, w);
    memset(c.pairs, 0, sizeof c.pairs);
    skein_port_trace("contact", 1);
    st = skein_port_parallel_for((size_t)s->set.count, fn, &c);
    *pairs = 0;
    for (k = 0; k < SKEIN_MAX_THREADS; k++)
        *pairs += c.pairs[k];
    skein_port_trace_work("contact", (double)*pairs);
    skein_port_trace("contact", 0);
    return st;
}

/* After the blocks: bucket the frozen nodes, then the steric loads. */
static skein_status contact_setup(skein_sim *s, skein_sim_work *w)
{
    skein_contact_grid g;
    w->steric_pairs = 0;
    if (s->set.count < 2)
        return SKEIN_OK;
    skein_port_trace("contact", 1);
    g = contact_grid(s, w);
    skein_contact_bucket(&g);
    skein_port_trace("contact", 0);
    return s->p.steric_strength > 0 ? contact_pass(s, w, steric_range_fn, &w->steric_pairs) : SKEIN_OK;
}

/* The close pairs' RPY correction to the fiber-fiber flow of fibers [b, e). */
static void rpy_range_fn(void *c, size_t b, size_t e, int worker)
{
    contact_ctx *p = c;
    skein_sim_work *w = p->w;
    size_t i;
    double mself = self_mobility(p->s);
    for (i = b; i < e; i++)
        p->pairs[worker] += skein_contact_rpy(&p->g, (int)i, p->s->set.params.radius, p->s->set.params.viscosity,
                                              mself, p->s->set.disc.w, w->fx, w->fy, w->fz, w->ux, w->uy, w->uz);
}

static skein_status close_pairs(skein_sim *s, skein_sim_work *w)
{
    w->close_pairs = 0;
    return s->set.count < 2 ? SKEIN_OK : contact_pass(s, w, rpy_range_fn, &w->close_pairs);
}

/* Flow at fiber i's nodes from every other fiber: two source ranges around fiber i, so the
 * own fiber is excluded exactly (its local term is in the mobility). */
static void fiber_fiber_range(void *c, size_t b, size_t e, int worker)
{
    pass_ctx *p = c;
    const skein_sim *s = p->s;
    skein_sim_work *w = p->w;
    size_t n = (size_t)nodes_of(s), N = (size_t)s->set.count * n, i;
    double mu = s->set.params.viscosity;
    for (i = b; i < e; i++) {
        size_t o = i * n, k;
        skein_status st;
        for (k = o; k < o + n; k++)
            w->ux[k] = w->uy[k] = w->uz[k] = 0.0;
        st = skein_stokeslet_sum(n, w->x + o, w->y + o, w->z + o, o, w->x, w->y, w->z, w->fx, w->fy,
                                 w->fz, mu, w->ux + o, w->uy + o, w->uz + o);
        if (st == SKEIN_OK)
            st = skein_stokeslet_sum(n, w->x + o, w->y + o, w->z + o, N - o - n, w->x + o + n,
                                     w->y + o + n, w->z + o + n, w->fx + o + n, w->fy + o + n,
                                     w->fz + o + n, mu, w->ux + o, w->uy + o, w->uz + o);
        if (st != SKEIN_OK && p->st[worker] == SKEIN_OK)
            p->st[worker] = st;
    }
}

/* The treecode path of the fiber-fiber flow: all nodes onto all nodes in one sum, then each
 * fiber's own (direct) contribution taken out again, so the own fiber stays excluded. */
static void own_fiber_range(void *c, size_t b, size_t e, int worker)
{
    pass_ctx *p = c;
    const skein_sim *s = p->s;
    skein_sim_work *w = p->w;
    size_t n = (size_t)nodes_of(s), i, k;
    double *vx = w->nodes3[worker], *vy = vx + n, *vz = vy + n;
    for (i = b; i < e; i++) {
        size_t o = i * n;
        skein_status st;
        for (k = 0; k < 3 * n; k++)
            vx[k] = 0.0;
        st = skein_stokeslet_sum(n, w->x + o, w->y + o, w->z + o, n, w->x + o, w->y + o, w->z + o,
                                 w->fx + o, w->fy + o, w->fz + o, s->set.params.viscosity, vx, vy, vz);
        if (st != SKEIN_OK && p->st[worker] == SKEIN_OK)
            p->st[worker] = st;
        for (k = 0; k < n; k++) {
            w->ux[o + k] -= vx[k];
            w->uy[o + k] -= vy[k];
            w->uz[o + k] -= vz[k];
        }
    }
}

static skein_sum_opts sum_opts(const skein_sim *s, skein_sim_work *w)
{
    skein_sum_opts o;
    o.mode = s->p.summation;
    o.tol = s->p.summation_tol;
    o.mem = w->tree;
    o.bytes = sizeof w->tree;
    o.fmm = w->fmm.n3 ? &w->fmm : NULL;
    return o;
}

/* The FMM's operators, when this run's fast sums will use them: summation fast, or auto with
 * a sum past the FMM's crossover, and a tolerance within this build's order (the treecode
 * otherwise). The build's scratch is the fast-sum memory, free at init. ~3 s at the default
 * tolerance. */
static skein_status fmm_setup(const skein_sim *s, skein_sim_work *w)
{
    memset(&w->fmm, 0, sizeof w->fmm);
#if SKEIN_SIM_FMM_MAX_ORDER > 0
    {
        const size_t N = (size_t)s->set.count * (size_t)nodes_of(s);
        const size_t nw = s->wall ? s->wall->n : 0;
        skein_fmm_params fp;
        if (s->p.summation == SKEIN_SUM_DIRECT || !(s->p.summation_tol >= SKEIN_FMM_MIN_TOL))
            return SKEIN_OK;
        if (s->p.summation == SKEIN_SUM_AUTO && !skein_sum_fmm_pays(N, N) &&
            !skein_sum_fmm_pays(nw, N))
            return SKEIN_OK;
        if (skein_fmm_params_from_tol(s->p.summation_tol, &fp) != SKEIN_OK ||
            fp.order > SKEIN_SIM_FMM_MAX_ORDER)
            return SKEIN_OK;
        {
            /* a skeleton past SKEIN_FMM_MAX_SKELETON (SKEIN_ERR_LIMIT): the treecode */
            skein_status st;
            skein_port_trace("fmm_ops_build", 1);
            st = skein_fmm_ops_build(&fp, w->fmm_mem, sizeof w->fmm_mem, w->tree, sizeof w->tree,
                                     &w->fmm);
            skein_port_trace("fmm_ops_build", 0);
            if (st == SKEIN_ERR_LIMIT) {
                memset(&w->fmm, 0, sizeof w->fmm);
                return SKEIN_OK;
            }
            return st;
        }
    }
#else
    (void)s;
    return SKEIN_OK;
#endif
}

static skein_status first_error(const pass_ctx *p)
{
    int t;
    for (t = 0; t < SKEIN_MAX_THREADS; t++)
        if (p->st[t] != SKEIN_OK)
            return p->st[t];
    return SKEIN_OK;
}

/* out == NULL: every rank runs every fiber; else the fibers are split between the ranks
 * and the rows in out gathered (skein_port.h), the ranks agreeing on p.st. */
static skein_status run_pass(skein_sim *s, skein_sim_work *w, skein_port_range_fn fn,
                             const double *z, const skein_port_out *out)
{
    static const pass_ctx zero;
    pass_ctx p = zero;
    skein_port_out o;
    skein_status st;
    p.s = s;
    p.w = w;
    p.z = z;
    if (out) {
        o = *out;
        o.status = p.st;
        o.nstatus = SKEIN_MAX_THREADS;
        st = skein_port_parallel_gather((size_t)s->set.count, fn, &p, &o);
    } else
        st = skein_port_parallel_for((size_t)s->set.count, fn, &p);
    return st != SKEIN_OK ? st : first_error(&p);
}

/* With a nucleus: the velocity of the same sources at its nodes, then the coupled solve
 * (skein_nucleus.h) for the wall density w->wq* and the nucleus density w->nq, given the
 * sources' velocity at the wall nodes in w->wu*. */
static skein_status nucleus_response(skein_sim *s, skein_sim_work *w, int with_fibers, int with_pf, double t)
{
    const skein_nucleus *nuc = s->nuc;
    size_t N = (size_t)s->set.count * (size_t)nodes_of(s), n = nuc->n, k;
    double mu = s->set.params.viscosity;
    skein_status st = SKEIN_OK;
    for (k = 0; k < n; k++)
        w->nux[k] = w->nuy[k] = w->nuz[k] = 0.0;
    if (with_fibers) {
        skein_sum_opts o = sum_opts(s, w);
        st = skein_sum_stokeslet(&o, n, nuc->x, nuc->y, nuc->z, N, w->x, w->y, w->z, w->fx, w->fy, w->fz, mu,
                                 w->nux, w->nuy, w->nuz);
    }
    if (st == SKEIN_OK && with_pf && s->npf)
        st = skein_point_force_velocity(s->npf, s->pf, t, mu, n, nuc->x, nuc->y, nuc->z, w->nux, w->nuy, w->nuz);
    if (st == SKEIN_OK)
        st = skein_nucleus_solve(nuc, s->wsolver, &w->wallw, w->wux, w->wuy, w->wuz, w->nux, w->nuy, w->nuz,
                                 w->wqx, w->wqy, w->wqz, w->nq, &w->nucw);
    return st;
}

/* with_fibers of wall_response: the fibers' flow at the wall nodes is already in w->wu* */
#define FIBERS_AT_WALL_SUMMED 2

/* The wall density that cancels, at the wall nodes, the flow of the fibers' weighted forces
 * w->fx.. (with_fibers: 1 sums it here, FIBERS_AT_WALL_SUMMED finds it in w->wu*) plus the
 * point forces at time t (with_pf); left in w->wq*. Near-wall
 * (s->near): the fiber nodes close to the wall carry Blake images (skein_wall.h). */
static skein_status wall_response(skein_sim *s, skein_sim_work *w, int with_fibers, int with_pf, double t)
{
    size_t N = (size_t)s->set.count * (size_t)nodes_of(s), nw = s->wall->n, k;
    double mu = s->set.params.viscosity;
    skein_status st = SKEIN_OK;
    if (with_fibers != FIBERS_AT_WALL_SUMMED)
        for (k = 0; k < nw; k++)
            w->wux[k] = w->wuy[k] = w->wuz[k] = 0.0;
    if (with_fibers == 1 && !s->near) {
        skein_sum_opts o = sum_opts(s, w);
        st = skein_sum_stokeslet(&o, nw, s->wall->x, s->wall->y, s->wall->z, N, w->x, w->y, w->z,
                                 w->fx, w->fy, w->fz, mu, w->wux, w->wuy, w->wuz);
    }
    if (st == SKEIN_OK && with_pf && s->npf)
        st = skein_point_force_velocity(s->npf, s->pf, t, mu, nw, s->wall->x, s->wall->y, s->wall->z,
                                        w->wux, w->wuy, w->wuz);
    if (st == SKEIN_OK && s->nuc)
        return nucleus_response(s, w, with_fibers, with_pf, t);
    if (st == SKEIN_OK && s->near && with_fibers) {
        /* the images at the wall nodes through fiber proxies, which wall_at_nodes reuses */
        int n = nodes_of(s), j;
        double tn[SKEIN_FIBER_NODES];
        for (j = 0; j < n; j++)
            tn[j] = 2.0 * s->set.disc.s[j + 1] / s->set.disc.length - 1.0;
        return skein_wall_stokeslet_response_fibers(s->wsolver, &s->near->work, &w->wallw,
                                                    (size_t)s->set.count, n, tn, w->x, w->y, w->z,
                                                    w->fx, w->fy, w->fz, mu, w->wux, w->wuy, w->wuz,
                                                    w->wqx, w->wqy, w->wqz, s->near->img,
                                                    &s->near->nimg, &s->near->proxies);
    }
    if (st == SKEIN_OK && s->near)
        return skein_wall_stokeslet_response(s->wsolver, &s->near->work, &w->wallw, 0, w->x, w->y,
                                             w->z, w->fx, w->fy, w->fz, mu, w->wux, w->wuy, w->wuz,
                                             w->wqx, w->wqy, w->wqz, s->near->img, &s->near->nimg);
    if (st == SKEIN_OK)
        st = skein_wall_solve(s->wsolver, w->wux, w->wuy, w->wuz, w->wqx, w->wqy, w->wqz, &w->wallw);
    return st;
}

/* u += the wall's field at nt targets: of the density q (and, near-wall, of the fine
 * density and images in f, img) */
static skein_status wall_field(const skein_sim *s, skein_wall_rings *rings,
                               const skein_wall_fine *f, size_t nimg,
                               const skein_wall_image *img, const double *qx, const double *qy,
                               const double *qz, const double *nq, size_t nt, const double *tx,
                               const double *ty, const double *tz, double *ux, double *uy, double *uz)
{
    skein_status st;
    if (s->nuc) {
        st = skein_nucleus_velocity(s->nuc, nq, nt, tx, ty, tz, ux, uy, uz);
        if (st != SKEIN_OK)
            return st;
    }
    if (!s->near)
        return skein_wall_velocity_rings(s->wall, rings, qx, qy, qz, nt, tx, ty, tz, ux, uy, uz);
    st = skein_wall_velocity_near_images(s->wall, f, nimg, img, s->set.params.viscosity, qx, qy, qz,
                                         nt, tx, ty, tz, ux, uy, uz);
    if (st == SKEIN_OK)
        st = skein_wall_image_velocity(nimg, img, s->set.params.viscosity, nt, tx, ty, tz, ux, uy, uz);
    return st;
}

/* u += the field of the wall response in w at the frozen fiber nodes. Near-wall with every
 * node imaged: the images are the nodes themselves, summed fiber by fiber through the proxies
 * wall_response made (skein_wall.h). */
static skein_status wall_at_nodes(skein_sim *s, skein_sim_work *w, double *ux, double *uy,
                                  double *uz)
{
    size_t N = (size_t)s->set.count * (size_t)nodes_of(s);
    skein_status st;
    if (!s->near || s->near->nimg != N || s->near->proxies.nfib != (size_t)s->set.count)
        return wall_field(s, &w->rings, s->near ? &s->near->work : 0, s->near ? s->near->nimg : 0,
                          s->near ? s->near->img : 0, w->wqx, w->wqy, w->wqz, w->nq, N, w->x, w->y, w->z, ux,
                          uy, uz);
    st = skein_wall_velocity_near_images(s->wall, &s->near->work, s->near->nimg, s->near->img,
                                         s->set.params.viscosity, w->wqx, w->wqy, w->wqz, N, w->x,
                                         w->y, w->z, ux, uy, uz);
    if (st == SKEIN_OK)
        st = skein_wall_image_velocity_proxied(&s->near->proxies, N, s->near->img, ux, uy, uz);
    return st;
}

/* Velocity at the fiber nodes (w->ux..) linear in the weighted forces w->fx..: other
 * fibers + the wall's response (q left in w->wq*). */
static skein_status linear_flow(skein_sim *s, skein_sim_work *w)
{
    size_t n = (size_t)nodes_of(s), N = (size_t)s->set.count * n, k;
    skein_sum_opts o = sum_opts(s, w);
    skein_status st;
    /* fibers onto the wall nodes in the same FMM sum (skein_sum_stokeslet2): the plain wall */
    const size_t nw = s->wall && !s->near ? s->wall->n : 0;
    int with_fibers = 1;
    /* the pass's own sums run nested (unreported): mark the pass, N (N - n) pairs (and nw N
     * more when the FMM sums onto the wall nodes too) */
    skein_port_trace("stokeslet", 1);
    if (skein_sum_uses_tree(&o, N, N)) {
        for (k = 0; k < N; k++)
            w->ux[k] = w->uy[k] = w->uz[k] = 0.0;
        for (k = 0; k < nw; k++)
            w->wux[k] = w->wuy[k] = w->wuz[k] = 0.0;
        st = skein_sum_stokeslet2(&o, N, w->x, w->y, w->z, nw, nw ? s->wall->x : 0,
                                  nw ? s->wall->y : 0, nw ? s->wall->z : 0, N, w->x, w->y, w->z,
                                  w->fx, w->fy, w->fz, s->set.params.viscosity, w->ux, w->uy,
                                  w->uz, w->wux, w->wuy, w->wuz);
        if (nw)
            with_fibers = FIBERS_AT_WALL_SUMMED;
        if (nw && skein_sum_one_fmm_pass(&o, N, nw, N)) /* the FMM's pass: nw N pairs more */
            skein_port_trace_work("stokeslet", (double)nw * (double)N);
        if (st == SKEIN_OK)
            st = run_pass(s, w, own_fiber_range, 0, 0);
    } else
        st = run_pass(s, w, fiber_fiber_range, 0, SKEIN_PORT_OUT({w->ux, n * sizeof *w->ux}, {w->uy, n * sizeof *w->uy}, {w->uz, n * sizeof *w->uz}));
    skein_port_trace_work("stokeslet", (double)N * (double)(N - n));
    skein_port_trace("stokeslet", 0);
    if (st == SKEIN_OK)
        st = close_pairs(s, w);
    if (st != SKEIN_OK || !s->wall)
        return st;
    st = wall_response(s, w, with_fibers, 0, 0.0);
    if (st == SKEIN_OK)
        st = wall_at_nodes(s, w, w->ux, w->uy, w->uz);
    return st;
}

/* u^pf at the fiber nodes at time t: free field of the point forces plus the wall's
 * response to it. */
static skein_status point_force_flow(skein_sim *s, skein_sim_work *w, double t)
{
    size_t N = (size_t)s->set.count * (size_t)nodes_of(s), k;
    double mu = s->set.params.viscosity;
    skein_status st;
    for (k = 0; k < N; k++)
        w->pfx[k] = w->pfy[k] = w->pfz[k] = 0.0;
    if (s->npf == 0)
        return SKEIN_OK;
    st = skein_point_force_velocity(s->npf, s->pf, t, mu, N, w->x, w->y, w->z, w->pfx, w->pfy, w->pfz);
    if (st != SKEIN_OK || !s->wall)
        return st;
    st = wall_response(s, w, 0, 1, t);
    if (st == SKEIN_OK)
        st = wall_at_nodes(s, w, w->pfx, w->pfy, w->pfz);
    return st;
}

/* ---- the GMRES operator and preconditioner ------------------------------------------------ */

typedef struct apply_ctx {
    skein_sim *s;
    skein_sim_work *w;
    const double *z;
    double *y;
} apply_ctx;

static void apply_range(void *c, size_t b, size_t e, int worker)
{
    apply_ctx *a = c;
    const skein_sim *s = a->s;
    skein_sim_work *w = a->w;
    int n = nodes_of(s), j;
    size_t i;
    (void)worker;
    for (i = b; i < e; i++) {
        size_t o = i * (size_t)(4 * n), k0 = i * (size_t)n;
        double *y = a->y + o;
        skein_fiber_block_apply(&s->set.disc, &w->block[i], a->z + o, y);
        for (j = 0; j < n; j++) {
            y[3 * j] -= w->ux[k0 + (size_t)j];
            y[3 * j + 1] -= w->uy[k0 + (size_t)j];
            y[3 * j + 2] -= w->uz[k0 + (size_t)j];
        }
    }
}

static skein_status op_coupled(void *ctx, const double *z, double *y)
{
    apply_ctx *a = ctx;
    skein_status st = run_pass(a->s, a->w, linear_force_range, z, 0);
    if (st == SKEIN_OK)
        st = linear_flow(a->s, a->w);
    if (st != SKEIN_OK)
        return st;
    a->z = z;
    a->y = y;
    return skein_port_parallel_for((size_t)a->s->set.count, apply_range, a);
}

static void precond_range(void *c, size_t b, size_t e, int worker)
{
    apply_ctx *a = c;
    int n = nodes_of(a->s);
    size_t i;
    (void)worker;
    for (i = b; i < e; i++) {
        size_t o = i * (size_t)(4 * n);
        memcpy(a->y + o, a->z + o, sizeof(double) * (size_t)(4 * n));
        skein_fiber_block_inverse(&a->w->block[i], a->y + o);
    }
}

static skein_status op_precond(void *ctx, const double *z, double *y)
{
    apply_ctx *a = ctx;
    a->z = z;
    a->y = y;
    return skein_port_parallel_for((size_t)a->s->set.count, precond_range, a);
}

/* rhs = r_i + P (u_i), u = w->ux.. (+ w->pfx..) per fiber. */
typedef struct rhs_ctx {
    skein_sim *s;
    skein_sim_work *w;
    int with_linear; /* include w->ux (lagged mode) */
} rhs_ctx;

static void rhs_range(void *c, size_t b, size_t e, int worker)
{
    rhs_ctx *r = c;
    const skein_sim *s = r->s;
    skein_sim_work *w = r->w;
    int n = nodes_of(s), j;
    size_t i;
    double *u3 = w->nodes3[worker];
    for (i = b; i < e; i++) {
        size_t k0 = i * (size_t)n;
        for (j = 0; j < n; j++) {
            size_t k = k0 + (size_t)j;
            u3[3 * j] = w->pfx[k] + (r->with_linear ? w->ux[k] : 0.0);
            u3[3 * j + 1] = w->pfy[k] + (r->with_linear ? w->uy[k] : 0.0);
            u3[3 * j + 2] = w->pfz[k] + (r->with_linear ? w->uz[k] : 0.0);
        }
        skein_fiber_block_rhs(&w->block[i], u3, w->rhs + i * (size_t)(4 * n));
    }
}

/* Current (W, Q) of every fiber into zz: the initial guess and the lagged forces. */
static void state_to_z(const skein_sim *s, double *zz)
{
    int n = nodes_of(s), i;
    for (i = 0; i < s->set.count; i++) {
        double *z = zz + (size_t)i * (size_t)(4 * n);
        memcpy(z, s->set.fiber[i].w, sizeof(double) * (size_t)(3 * n));
        memcpy(z + 3 * n, s->set.fiber[i].q, sizeof(double) * (size_t)n);
    }
}

static void store_flow(skein_sim *s, const skein_sim_work *w, double t)
{
    size_t N = (size_t)s->set.count * (size_t)nodes_of(s), nw = s->wall ? s->wall->n : 0;
    s->nsrc = N;
    memcpy(s->sx, w->x, N * sizeof(double));
    memcpy(s->sy, w->y, N * sizeof(double));
    memcpy(s->sz, w->z, N * sizeof(double));
    memcpy(s->fx, w->fx, N * sizeof(double));
    memcpy(s->fy, w->fy, N * sizeof(double));
    memcpy(s->fz, w->fz, N * sizeof(double));
    s->flow_t = t;
    if (nw == 0)
        return;
    memcpy(s->qx, w->wqx, nw * sizeof(double));
    memcpy(s->qy, w->wqy, nw * sizeof(double));
    memcpy(s->qz, w->wqz, nw * sizeof(double));
    if (s->nuc)
        memcpy(s->nq, w->nq, 3 * s->nuc->n * sizeof(double));
    if (s->near) {
        size_t nf = s->near->work.n;
        memcpy(s->near->flow.qx, s->near->work.qx, nf * sizeof(double));
        memcpy(s->near->flow.qy, s->near->work.qy, nf * sizeof(double));
        memcpy(s->near->flow.qz, s->near->work.qz, nf * sizeof(double));
        memcpy(s->near->flow_img, s->near->img, s->near->nimg * sizeof *s->near->img);
        s->near->flow_nimg = s->near->nimg;
    }
}

/* Forces of zz at the frozen geometry and the full wall density (fibers + point forces)
 * they imply, stored as the flow of the state. */
static skein_status finish_flow(skein_sim *s, skein_sim_work *w, const double *zz, double t)
{
    skein_status st = run_pass(s, w, force_range, zz, 0);
    if (st == SKEIN_OK && s->wall)
        st = wall_response(s, w, 1, 1, t);
    if (st != SKEIN_OK)
        return st;
    store_flow(s, w, t);
    return SKEIN_OK;
}

/* Coarse rings for the plain wall's double layer at the fiber nodes when the run's Stokeslet
 * sums are fast (summation fast, or auto past the crossover of the method fmm_setup chose),
 * to the same tolerance; otherwise levels = 0 (the full sums). Near-wall runs, attached after
 * init, never use them (wall_field). */
static skein_status rings_setup(const skein_sim *s, skein_sim_work *w)
{
    const size_t N = (size_t)s->set.count * (size_t)nodes_of(s);
    const size_t nw = s->wall ? s->wall->n : 0;
    const skein_sum_opts o = sum_opts(s, w);
    w->rings.levels = 0;
    if (!s->wall || (!skein_sum_uses_tree(&o, N, N) && !skein_sum_uses_tree(&o, nw, N)))
        return SKEIN_OK;
    return skein_wall_rings_setup(s->wall, s->p.summation_tol, &w->rings);
}

/* ---- public ------------------------------------------------------------------------------ */

void skein_sim_deinit(skein_sim *s)
{
    if (!s)
        return;
    s->wall = 0;
    s->wsolver = 0;
    s->near = 0;
    s->nuc = 0;
    s->set.count = 0;
    s->nsrc = 0;
}

/* Per-fiber implicit blocks and their LU at the frozen geometry, with the steric loads;
 * reports the LU's flops ((2/3) (4n)^3 per fiber). */
static skein_status build_blocks(skein_sim *s, skein_sim_work *w)
{
    double n4 = 4.0 * nodes_of(s);
    skein_status st;
    skein_port_trace("block_build_lu", 1);
    st = run_pass(s, w, build_range, 0, 0);
    skein_port_trace_work("block_build_lu", (double)s->set.count * n4 * n4 * n4 * (2.0 / 3.0));
    skein_port_trace("block_build_lu", 0);
    if (st == SKEIN_OK)
        st = contact_setup(s, w);
    return st;
}

skein_status skein_sim_refresh_flow(skein_sim *s, skein_sim_work *w)
{
    skein_status st;
    if (!s || !w)
        return SKEIN_ERR_ARG;
    w->dt = s->set.dt;
    st = build_blocks(s, w);
    if (st != SKEIN_OK)
        return st;
    state_to_z(s, w->zz);
    return finish_flow(s, w, w->zz, s->set.t);
}

static skein_status init_with(skein_sim *s, skein_sim_work *w, const skein_sim_params *p,
                            int count, const double *anchors, const double *dirs,
                            const skein_wall_geom *wall, skein_wall_solver *wsolver,
                            size_t npf, const skein_point_force *pf, double dt0)
{
    skein_status st;
    if (!s || !w || !p || (count > 0 && (!anchors || !dirs)) || (npf && !pf) || !(dt0 > 0))
        return SKEIN_ERR_ARG;
    if (npf > SKEIN_MAX_POINT_FORCES || count > SKEIN_MAX_FIBERS)
        return SKEIN_ERR_LIMIT;
    if (wall && (!wsolver || !wsolver->ready))
        return SKEIN_ERR_STATE;
    if (p->hydro < SKEIN_HYDRO_IMPLICIT || p->hydro > SKEIN_HYDRO_NONE || !(p->gmres_tol > 0) ||
        p->gmres_max_iter < 1 || p->lagged_corrections < 0 || !(p->time_tol >= 0) || !isfinite(p->time_tol) ||
        p->summation < SKEIN_SUM_DIRECT || p->summation > SKEIN_SUM_AUTO ||
        (p->summation != SKEIN_SUM_DIRECT && !(p->summation_tol >= 1e-14 && p->summation_tol < 1)) ||
        !(p->steric_strength >= 0) || !isfinite(p->steric_strength) || !(p->steric_range >= 0) ||
        !isfinite(p->steric_range))
        return SKEIN_ERR_ARG;
    s->p = *p;
    st = skein_fiber_set_init(&s->set, &p->fiber, &p->stepper, count, anchors, dirs, dt0);
    if (st != SKEIN_OK)
        return st;
    s->wall = wall;
    s->wsolver = wsolver;
    s->near = 0;
    s->nuc = 0;
    s->npf = npf;
    if (npf)
        memcpy(s->pf, pf, npf * sizeof *pf);
    s->gmres_iters = 0;
    s->gmres_residual = 0;
    s->time_error = NAN;
    s->time_rejected = 0;
    s->reject_reason = SKEIN_SIM_REJECT_NONE;
    s->reject_status = SKEIN_OK;
    s->reject_value = NAN;
    s->reject_fiber = -1;
    memset(s->dt_prev2, 0, sizeof s->dt_prev2);
    memset(s->tip_c_prev2, 0, sizeof s->tip_c_prev2);
    memset(s->w_prev2, 0, sizeof s->w_prev2);
    w->sim = s;
    st = fmm_setup(s, w);
    if (st == SKEIN_OK)
        st = rings_setup(s, w);
    if (st != SKEIN_OK)
        return st;
    return skein_sim_refresh_flow(s, w);
}

static double max_length_error(const skein_sim *s, const skein_fiber *f, int *worst)
{
    int i;
    double e = 0;
    *worst = -1;
    for (i = 0; i < s->set.count; i++) {
        double ei = skein_fiber_length_error(&s->set.disc, &f[i]);
        if (!(ei <= e)) { /* also catches NaN */
            e = ei;
            *worst = i;
            if (isnan(ei))
                return ei;
        }
    }
    return e;
}

typedef struct update_ctx {
    skein_sim *s;
    skein_sim_work *w;
} update_ctx;

static void update_range(void *c, size_t b, size_t e, int worker)
{
    update_ctx *u = c;
    int n = nodes_of(u->s);
    size_t i;
    (void)worker;
    for (i = b; i < e; i++)
        skein_fiber_block_update(&u->s->set.disc, &u->w->block[i], &u->s->set.fiber[i],
                                 u->w->zz + i * (size_t)(4 * n), &u->w->trial[i]);
}

typedef struct solve_ctx {
    skein_sim *s;
    skein_sim_work *w;
    skein_status st[SKEIN_MAX_THREADS];
} solve_ctx;

static void solve_range(void *c, size_t b, size_t e, int worker)
{
    solve_ctx *p = c;
    int n = nodes_of(p->s);
    size_t i;
    for (i = b; i < e; i++) {
        size_t o = i * (size_t)(4 * n);
        skein_status st;
        memcpy(p->w->zz + o, p->w->rhs + o, sizeof(double) * (size_t)(4 * n));
        st = skein_fiber_block_inverse(&p->w->block[i], p->w->zz + o);
        if (st != SKEIN_OK && p->st[worker] == SKEIN_OK)
            p->st[worker] = st;
    }
}

/* Right-hand sides (r: with or without the lagged flow) and the per-fiber block solves. */
static skein_status solve_blocks(skein_sim *s, skein_sim_work *w, rhs_ctx *r)
{
    solve_ctx sc;
    int t;
    skein_port_trace("block_solve", 1);
    skein_port_parallel_for((size_t)s->set.count, rhs_range, r);
    sc.s = s;
    sc.w = w;
    for (t = 0; t < SKEIN_MAX_THREADS; t++)
        sc.st[t] = SKEIN_OK;
    skein_port_parallel_for((size_t)s->set.count, solve_range, &sc);
    skein_port_trace("block_solve", 0);
    for (t = 0; t < SKEIN_MAX_THREADS; t++)
        if (sc.st[t] != SKEIN_OK)
            return sc.st[t];
    return SKEIN_OK;
}

/* Lagrange extrapolation to t^n + h through t^n, t^{n-1} (h1 back) and, when quad, t^{n-2}
 * (h2 further): W_pred = l[0] W^n + l[1] W^{n-1} + l[2] W^{n-2}; returns the span t^{n+1} -
 * (oldest level's t). */
static double extrapolation(double h, double h1, double h2, int quad, double l[3])
{
    if (quad) {
        l[0] = (h + h1) * (h + h1 + h2) / (h1 * (h1 + h2));
        l[1] = -h * (h + h1 + h2) / (h1 * h2);
        l[2] = h * (h + h1) / ((h1 + h2) * h2);
        return h + h1 + h2;
    }
    l[0] = (h + h1) / h1;
    l[1] = -h / h1;
    l[2] = 0.0;
    return h + h1;
}

/* The predictor of fiber i for a step h: *bdf2 set when the step is BDF2; returns 0 when the
 * fiber lacks the history it needs (then neither guess nor estimate uses it), else fills l
 * and *span (extrapolation above). */
static int fiber_predictor(const skein_sim *s, int i, double h, int *bdf2, double l[3], double *span)
{
    double h1 = s->set.fiber[i].dt_prev, h2 = s->dt_prev2[i];
    *bdf2 = s->set.params.time_order == 2 && h1 > 0;
    if (!(h1 > 0) || (*bdf2 && !(h2 > 0)))
        return 0;
    *span = extrapolation(h, h1, h2, *bdf2, l);
    return 1;
}

/* Whether a trial step of size h solves for the correction to the predictor: implicit
 * coupling under time_tol, every fiber with the history its estimate needs. Otherwise (the
 * first steps, after a history was cleared, other couplings) the solve goes to gmres_tol
 * from W^n as without time_tol. */
static int corrected_solve(const skein_sim *s, double h)
{
    int i, bdf2;
    double l[3], span;
    if (s->p.hydro != SKEIN_HYDRO_IMPLICIT || !s->set.stepper.adaptive || !(s->p.time_tol > 0) ||
        s->set.count < 1)
        return 0;
    for (i = 0; i < s->set.count; i++)
        if (!fiber_predictor(s, i, h, &bdf2, l, &span))
            return 0;
    return 1;
}

/* GMRES's initial guess of a corrected solve: each fiber's W from its predictor (Q as at
 * t^n: its rows of the first residual measured 10-1000x below the W rows), so the solve
 * computes the correction the estimate reads, to SKEIN_GMRES_CORRECTION_REDUCTION of the
 * prediction's residual, in fewer iterations than from W^n to gmres_tol. */
static void predictor_to_z(const skein_sim *s, double h, double *zz)
{
    int n = nodes_of(s), i, j, bdf2;
    double l[3] = {0, 0, 0}, span;
    for (i = 0; i < s->set.count; i++) {
        const skein_fiber *f = &s->set.fiber[i];
        double *z = zz + (size_t)i * (size_t)(4 * n);
        fiber_predictor(s, i, h, &bdf2, l, &span);
        for (j = 0; j < 3 * n; j++)
            z[j] = l[0] * f->w[j] + l[1] * f->w_prev[j] + l[2] * s->w_prev2[i][j];
    }
}

/* The flow of the fibers' forces independent of z (a body force, a tip load, the steric
 * load, -sigma t without cargo reaction) joins u^pf on the right side of the implicit
 * system, whose operator takes the linear part alone (op_coupled): an affine operator would
 * break GMRES (its Krylov space assumes linearity: two fibers under a body load had a true
 * residual of 0.13 at a reported 1e-11, tests/test_contact.c). Nothing is done when no
 * block has such a force. Uses w->u* as scratch. */
static skein_status constant_flow(skein_sim *s, skein_sim_work *w)
{
    size_t N = (size_t)s->set.count * (size_t)nodes_of(s), k;
    int i, any = 0;
    skein_status st;
    for (i = 0; i < s->set.count && !any; i++)
        any = skein_fiber_block_force_is_affine(&w->block[i]);
    if (!any)
        return SKEIN_OK;
    st = run_pass(s, w, constant_force_range, 0, 0);
    if (st == SKEIN_OK)
        st = linear_flow(s, w);
    if (st != SKEIN_OK)
        return st;
    for (k = 0; k < N; k++) {
        w->pfx[k] += w->ux[k];
        w->pfy[k] += w->uy[k];
        w->pfz[k] += w->uz[k];
    }
    return SKEIN_OK;
}

/* Solve one trial step of size dt into w->trial; returns the solver status. */
static skein_status trial_step(skein_sim *s, skein_sim_work *w, double dt)
{
    size_t nz = unknowns_of(s);
    skein_status st;
    apply_ctx a;
    rhs_ctx r;
    skein_gmres_info info;
    update_ctx u;
    w->dt = dt;
    w->t_new = s->set.t + dt;
    st = build_blocks(s, w);
    if (st == SKEIN_OK)
        st = point_force_flow(s, w, s->set.t + 0.5 * dt); /* the whole step's forces (under time_tol
                                                             it crosses no switch: forcing_switch) */
    if (st != SKEIN_OK)
        return st;
    state_to_z(s, w->zz);
    r.s = s;
    r.w = w;
    r.with_linear = 0;
    s->gmres_iters = 0;
    s->gmres_residual = 0;
    if (s->p.hydro == SKEIN_HYDRO_LAGGED) {
        /* flow of the current (W, Q) at the frozen geometry, then per-fiber solves */
        st = run_pass(s, w, force_range, w->zz, 0);
        if (st == SKEIN_OK)
            st = linear_flow(s, w);
        if (st != SKEIN_OK)
            return st;
        r.with_linear = 1;
        st = solve_blocks(s, w, &r);
        if (st == SKEIN_OK && s->p.lagged_corrections > 0)
            st = constant_flow(s, w);
        if (st != SKEIN_OK)
            return st;
        if (s->p.lagged_corrections > 0) {
            r.with_linear = 0;
            skein_port_parallel_for((size_t)s->set.count, rhs_range, &r);
            a.s = s;
            a.w = w;
            skein_port_trace("gmres", 1);
            st = skein_gmres_solve(nz, op_coupled, &a, op_precond, &a, w->rhs, w->zz, s->p.gmres_tol,
                                   s->p.lagged_corrections, w->gmres, sizeof w->gmres / sizeof w->gmres[0],
                                   &info);
            skein_port_trace("gmres", 0);
            s->gmres_iters = info.iterations;
            s->gmres_residual = info.residual;
            if (st == SKEIN_ERR_NO_CONVERGENCE)
                st = SKEIN_OK; /* a fixed number of corrections, not a convergence test */
            if (st != SKEIN_OK)
                return st;
        }
    } else if (s->p.hydro == SKEIN_HYDRO_NONE) {
        st = solve_blocks(s, w, &r);
        if (st != SKEIN_OK)
            return st;
    } else {
        unsigned flags = SKEIN_GMRES_TRUST_ESTIMATE;
        st = constant_flow(s, w);
        if (st != SKEIN_OK)
            return st;
        skein_port_parallel_for((size_t)s->set.count, rhs_range, &r);
        if (corrected_solve(s, dt)) {
            predictor_to_z(s, dt, w->zz);
            flags |= SKEIN_GMRES_CORRECTION;
        }
        a.s = s;
        a.w = w;
        skein_port_trace("gmres", 1);
        st = skein_gmres_solve_flags(nz, op_coupled, &a, op_precond, &a, w->rhs, w->zz, s->p.gmres_tol,
                                     s->p.gmres_max_iter, w->gmres, sizeof w->gmres / sizeof w->gmres[0],
                                     flags, &info);
        skein_port_trace("gmres", 0);
        s->gmres_iters = info.iterations;
        s->gmres_residual = info.residual;
        if (st != SKEIN_OK)
            return st;
    }
    u.s = s;
    u.w = w;
    return skein_port_parallel_for((size_t)s->set.count, update_range, &u);
}

/* ---- accuracy control (the method is in include/skein_sim.h) --------------------------------- */

#define CTRL_SAFETY 0.9 /* aim below time_tol so the next step is rarely rejected */
#define CTRL_SHRINK 0.2 /* smallest factor after a rejection */
#define BDF2_RATIO 2.0  /* largest h / h1 (zero-stable below 1 + sqrt 2) */

/* Node-and-tip displacement of the W-space vector (dw, dc) (the affine part cancels in
 * every difference used here): max over the points 1..n+1 of the Euclidean norm. */
static double points_max(const skein_fiber_disc *d, const double *dw, const double *dc)
{
    int n = d->n, p, m, k;
    double mx = 0;
    for (p = 1; p <= n + 1; p++) {
        double a2 = 0;
        for (k = 0; k < 3; k++) {
            double a = dc[k] * d->tip_x[p];
            for (m = 0; m < n; m++)
                a += d->x[p][m] * dw[3 * m + k];
            a2 += a * a;
        }
        if (!(a2 <= mx))
            mx = a2;
    }
    return sqrt(mx);
}

/* The predictor difference (dw, dc) passed through the step's own block (Shampine's
 * filter): z = A^{-1} [(a0/h) dX; 0], the estimate is the displacement of z's W. For
 * motion slow against the block's modes z reproduces dX (A ~ a0/h on it); a stiff bending
 * mode, which the implicit step damps but the explicit predictor does not, is divided by
 * (1 + h / (a0 tau)) instead of dominating the estimate and forcing h down to its tau. */
static double filtered_max(const skein_fiber_disc *d, const skein_fiber_block *b, double h, const double *dw,
                           const double *dc)
{
    double z[SKEIN_FIBER_UNKNOWNS], zero[3] = {0, 0, 0}, c = b->a0 / h;
    int n = d->n, j, k, m;
    for (j = 0; j < n; j++)
        for (k = 0; k < 3; k++) {
            double a = dc[k] * d->tip_x[j + 1];
            for (m = 0; m < n; m++)
                a += d->x[j + 1][m] * dw[3 * m + k];
            z[3 * j + k] = c * a;
        }
    for (j = 0; j < n; j++)
        z[3 * n + j] = 0.0;
    if (skein_fiber_block_inverse(b, z) != SKEIN_OK)
        return NAN;
    return points_max(d, z, zero);
}

/* The smallest position error a step of size h resolves, nu: a corrected solve stops at
 * SKEIN_GMRES_CORRECTION_FLOOR gmres_tol (skein_gmres.h; gmres_tol taken at most 1e-6 here, so
 * a loose solve cannot loosen the error test beyond 1e-9 L), and rounding leaves ~10 eps |X|
 * in the estimate (5e-15 measured on tests/test_sim_time.c's bed at rest, R = 3); 1e-12 L
 * keeps that two orders below nu, so dt can grow on a bed at rest. Other solves (block
 * solves, or GMRES to gmres_tol from W^n) take the rounding part only. */
static double noise_floor(const skein_sim *s, double h)
{
    double solve = corrected_solve(s, h) ? SKEIN_GMRES_CORRECTION_FLOOR * fmin(s->p.gmres_tol, 1e-6) : 0.0;
    return s->set.disc.length * fmax(solve, 1e-12);
}

/* Milne estimate of the step h from s->set.fiber (t^n) to w->trial (t^{n+1}); NaN when no
 * fiber has the history it needs. *order: 2 if the step was BDF2, else 1. */
static double time_error(const skein_sim *s, const skein_sim_work *w, double h, int *order, int *worst)
{
    const skein_fiber_disc *d = &s->set.disc;
    int n = d->n, i, j, any = 0;
    double lte = 0, moved = 0, floor;
    *order = 1;
    *worst = -1;
    for (i = 0; i < s->set.count; i++) {
        const skein_fiber *f = &s->set.fiber[i], *g = &w->trial[i];
        double l[3] = {0, 0, 0}, a0 = 1, span = 0, fac, e;
        double dw[3 * SKEIN_FIBER_NODES], dc[3];
        int bdf2, have = fiber_predictor(s, i, h, &bdf2, l, &span);
        for (j = 0; j < 3 * n; j++)
            dw[j] = g->w[j] - f->w[j];
        for (j = 0; j < 3; j++)
            dc[j] = g->tip_c[j] - f->tip_c[j];
        e = points_max(d, dw, dc);
        if (!(e <= moved))
            moved = e;
        if (bdf2)
            *order = 2;
        if (!have)
            continue;
        if (bdf2) { /* quadratic through t^n, t^{n-1}, t^{n-2}; else linear through two */
            double r = h / f->dt_prev;
            a0 = (1.0 + 2.0 * r) / (1.0 + r);
        }
        fac = (h / a0) / (h / a0 + span);
        for (j = 0; j < 3 * n; j++)
            dw[j] = g->w[j] - l[0] * f->w[j] - l[1] * f->w_prev[j] - l[2] * s->w_prev2[i][j];
        for (j = 0; j < 3; j++)
            dc[j] = g->tip_c[j] - l[0] * f->tip_c[j] - l[1] * f->tip_c_prev[j] - l[2] * s->tip_c_prev2[i][j];
        e = fac * filtered_max(d, &w->block[i], h, dw, dc);
        any = 1;
        if (!(e <= lte)) {
            lte = e;
            *worst = i;
        }
    }
    if (!any || isnan(lte))
        return NAN;
    /* an error below noise_floor() is accepted whatever the motion: a bed at rest, whose
       motion per step falls to the solver's noise, stalled the controller (DT_MIN) */
    floor = s->p.time_tol > 0 ? noise_floor(s, h) / s->p.time_tol : 0.0;
    return lte > 0 ? lte / (moved + floor) : 0.0;
}

/* (tol / err)^(1 / order), the step factor that puts the error at tol: the local error of
 * a scheme of order p is O(h^(p+1)), the displacement O(h), their ratio O(h^p). */
static double error_factor(double tol, double err, int order)
{
    double x = tol / err;
    return order == 2 ? sqrt(x) : x;
}

/* Size of the next trial step toward t_stop; *last: it ends at t_stop. */
static double trial_size(const skein_sim *s, double t_stop, int *last)
{
    double dt = s->set.dt, rest = t_stop - s->set.t, h1 = 0;
    int i;
    *last = rest <= dt;
    if (*last)
        return rest;
    if (!(s->p.time_tol > 0) || !s->set.stepper.adaptive)
        return dt;
    if (s->set.params.time_order == 2) {
        for (i = 0; i < s->set.count; i++)
            h1 = fmax(h1, s->set.fiber[i].dt_prev);
        if (h1 > 0 && dt > BDF2_RATIO * h1)
            dt = BDF2_RATIO * h1;
    }
    if (rest <= dt) { /* only when the ratio cap shortened dt */
        *last = 1;
        return rest;
    }
    return rest < 2.0 * dt ? 0.5 * rest : dt;
}

/* Step factor after an accepted step with estimate err, err_prev the previous accepted
 * step's (s->time_error before this step; NaN if not estimated). BDF2 with both: the PI
 * controller (Gustafsson; Hairer & Wanner II, IV.2) 0.9 (tol/err)^0.35 (err_prev/tol)^0.2,
 * i.e. exponents 0.7/k and 0.4/k for err ~ h^k, k = 2: it follows a steadily rising error
 * before it crosses tol (measured on the demo at 1e-3: 4 instead of 19 rejections to t = 60, and
 * fewer steps at matched accuracy, docs/validation.md). Else the plain factor. */
static double accept_factor(double tol, double err, double err_prev, int order)
{
    if (order == 2 && err_prev > 0 && isfinite(err_prev))
        return CTRL_SAFETY * skein_pow(tol / err, 0.35) * skein_pow(err_prev / tol, 0.2);
    return CTRL_SAFETY * error_factor(tol, err, order);
}

/* dt proposed after an accepted step of size h (dt: the proposal it was tried under); no
 * growth right after a rejection by time_tol (the usual guard against reject cycles). */
static double next_dt(const skein_sim *s, double dt, double h, double length_err, double err, int order,
                      int after_reject)
{
    const skein_fiber_stepper *c = &s->set.stepper;
    double fac = length_err < 0.25 * c->length_tol && !after_reject ? c->grow : 1.0;
    if (s->p.time_tol > 0) {
        if (isnan(err))
            fac = fmin(fac, 1.0);
        else if (err > 0)
            fac = fmin(fac, accept_factor(s->p.time_tol, err, s->time_error, order));
    }
    if (h < dt) /* a shortened step keeps the proposal unless its error asks for less */
        return fac >= 1.0 ? dt : fmax(c->dt_min, fmin(dt, h * fac));
    return fmax(c->dt_min, fmin(dt * fac, c->dt_max));
}

/* Accept w->trial: the estimate's history moves one level back, then the fibers advance. */
static void accept_trial(skein_sim *s, skein_sim_work *w)
{
    int i, n = nodes_of(s);
    for (i = 0; i < s->set.count; i++) {
        const skein_fiber *f = &s->set.fiber[i];
        memcpy(s->w_prev2[i], f->w_prev, sizeof(double) * (size_t)(3 * n));
        memcpy(s->tip_c_prev2[i], f->tip_c_prev, sizeof f->tip_c_prev);
        s->dt_prev2[i] = f->dt_prev;
    }
    memcpy(s->set.fiber, w->trial, (size_t)s->set.count * sizeof(skein_fiber));
}

/* Earliest point-force switch (t_start or t_end) after t, or t_stop if none comes first. The
 * forcing jumps there: the velocity is discontinuous and a step across it is first order,
 * and its Milne estimate (the predictor extrapolating the old forcing) stays O(1) however
 * small the step, so the controller would shrink it to dt_min. Steps end at the switch. */
static double forcing_switch(const skein_sim *s, double t, double t_stop)
{
    size_t k;
    for (k = 0; k < s->npf; k++) {
        const skein_point_force *p = &s->pf[k];
        if (p->t_start > t && p->t_start < t_stop)
            t_stop = p->t_start;
        if (p->t_end > t && p->t_end < t_stop)
            t_stop = p->t_end;
    }
    return t_stop;
}

/* At a switch the history describes the old forcing: start a new one (a backward Euler step,
 * then BDF2, unestimated, as at t = 0) from a dt shrunk by CTRL_SHRINK, since those first
 * steps are not checked. Decided from t alone, so a resume at the switch does the same. */
static void restart_at_switch(skein_sim *s)
{
    size_t k;
    int i, at = 0;
    for (k = 0; k < s->npf; k++)
        at |= s->pf[k].t_start == s->set.t || s->pf[k].t_end == s->set.t;
    if (!at || s->set.t == 0.0)
        return;
    for (i = 0; i < s->set.count; i++)
        s->set.fiber[i].dt_prev = s->dt_prev2[i] = 0.0;
    s->set.dt = fmax(s->set.stepper.dt_min, CTRL_SHRINK * s->set.dt);
}

static skein_status step_body(skein_sim *s, skein_sim_work *w, double t_stop, int *bad_fiber);

/* The step's own work (fiber forces and updates, predictor, time and length control, the
 * block apply outside GMRES) is a profile region of its own: exclusive of the kernels and
 * solves nested in it, so a profile shows what the step costs beyond them. */
skein_status skein_sim_step(skein_sim *s, skein_sim_work *w, double t_stop, int *bad_fiber)
{
    skein_status st;
    skein_port_trace("step_other", 1);
    st = step_body(s, w, t_stop, bad_fiber);
    skein_port_trace("step_other", 0);
    return st;
}

static skein_status step_body(skein_sim *s, skein_sim_work *w, double t_stop, int *bad_fiber)
{
    skein_fiber_stepper *c;
    int time_rejects;
    if (!s || !w)
        return SKEIN_ERR_ARG;
    c = &s->set.stepper;
    if (bad_fiber)
        *bad_fiber = -1;
    if (!(t_stop > s->set.t))
        return SKEIN_ERR_ARG;
    if (c->adaptive && s->p.time_tol > 0) {
        restart_at_switch(s);
        t_stop = forcing_switch(s, s->set.t, t_stop);
    }
    for (time_rejects = 0;; ) {
        double dt = s->set.dt, dt_try, err, terr = NAN;
        int last, worst = -1, worst_t = -1, order = 1;
        skein_status st;
        dt_try = trial_size(s, t_stop, &last);
        st = trial_step(s, w, dt_try);
        err = st == SKEIN_OK ? max_length_error(s, w->trial, &worst) : NAN;
        if (st == SKEIN_OK && err <= c->length_tol) {
            terr = time_error(s, w, dt_try, &order, &worst_t);
            if (c->adaptive && s->p.time_tol > 0 && terr > s->p.time_tol) {
                double f = fmax(CTRL_SHRINK, CTRL_SAFETY * error_factor(s->p.time_tol, terr, order));
                s->reject_reason = SKEIN_SIM_REJECT_TIME;
                s->reject_status = SKEIN_OK;
                s->reject_value = terr;
                s->reject_fiber = worst_t;
                s->set.rejected++;
                s->time_rejected++;
                time_rejects++;
                if (f * dt_try < c->dt_min) {
                    if (bad_fiber)
                        *bad_fiber = worst_t;
                    return SKEIN_ERR_DT_MIN;
                }
                s->set.dt = f * dt_try;
                continue;
            }
            accept_trial(s, w);
            s->set.t = last ? t_stop : s->set.t + dt_try;
            s->set.steps++;
            s->set.last_length_error = err;
            if (c->adaptive) /* before time_error moves on: the PI factor needs the previous one */
                s->set.dt = next_dt(s, dt, dt_try, err, terr, order, time_rejects > 0);
            s->time_error = terr;
            /* the flow of this step: forces of the solution at the frozen geometry */
            return finish_flow(s, w, w->zz, w->t_new);
        }
        if (bad_fiber)
            *bad_fiber = worst;
        s->reject_reason = st != SKEIN_OK ? SKEIN_SIM_REJECT_SOLVE : SKEIN_SIM_REJECT_LENGTH;
        s->reject_status = st;
        s->reject_value = err;
        s->reject_fiber = worst;
        if (!c->adaptive)
            return st != SKEIN_OK ? st : (isnan(err) ? SKEIN_ERR_NAN : SKEIN_ERR_DT_MIN);
        s->set.rejected++;
        if (0.5 * dt_try < c->dt_min)
            return SKEIN_ERR_DT_MIN;
        s->set.dt = 0.5 * dt_try;
    }
}

skein_status skein_sim_flow(const skein_sim *s, size_t nt, const double *tx, const double *ty,
                            const double *tz, double *ux, double *uy, double *uz)
{
    size_t k;
    skein_status st;
    double mu;
    if (!s || (nt && (!tx || !ty || !tz || !ux || !uy || !uz)))
        return SKEIN_ERR_ARG;
    mu = s->set.params.viscosity;
    for (k = 0; k < nt; k++)
        ux[k] = uy[k] = uz[k] = 0.0;
    st = skein_stokeslet_sum(nt, tx, ty, tz, s->nsrc, s->sx, s->sy, s->sz, s->fx, s->fy, s->fz, mu, ux,
                             uy, uz);
    if (st == SKEIN_OK && s->npf)
        st = skein_point_force_velocity(s->npf, s->pf, s->flow_t, mu, nt, tx, ty, tz, ux, uy, uz);
    if (st == SKEIN_OK && s->wall)
        st = wall_field(s, NULL, s->near ? &s->near->flow : 0, s->near ? s->near->flow_nimg : 0,
                        s->near ? s->near->flow_img : 0, s->qx, s->qy, s->qz, s->nq, nt, tx, ty, tz, ux, uy,
                        uz);
    for (k = 0; st == SKEIN_OK && s->nuc && k < nt; k++) {
        /* inside the nucleus the velocity is its rigid motion (the sums are meaningless there) */
        const skein_nucleus *nu = s->nuc;
        double p[3], r[3];
        p[0] = tx[k];
        p[1] = ty[k];
        p[2] = tz[k];
        if (skein_nucleus_gap(nu, p) > 0)
            continue;
        r[0] = p[0] - nu->center[0];
        r[1] = p[1] - nu->center[1];
        r[2] = p[2] - nu->center[2];
        ux[k] = nu->velocity[0] + nu->omega[1] * r[2] - nu->omega[2] * r[1];
        uy[k] = nu->velocity[1] + nu->omega[2] * r[0] - nu->omega[0] * r[2];
        uz[k] = nu->velocity[2] + nu->omega[0] * r[1] - nu->omega[1] * r[0];
    }
    return st;
}

/* The nucleus density of the stored flow, redone from the stored sources and forces with
 * the calls of finish_flow (so the same bits); the wall density it also gives equals the
 * stored one and is left in the work struct. */
static skein_status sync_nucleus(skein_sim *s, skein_sim_work *w)
{
    size_t N = s->nsrc;
    skein_status st;
    if ((size_t)s->set.count * (size_t)nodes_of(s) != N)
        return SKEIN_ERR_STATE;
    memcpy(w->x, s->sx, N * sizeof(double));
    memcpy(w->y, s->sy, N * sizeof(double));
    memcpy(w->z, s->sz, N * sizeof(double));
    memcpy(w->fx, s->fx, N * sizeof(double));
    memcpy(w->fy, s->fy, N * sizeof(double));
    memcpy(w->fz, s->fz, N * sizeof(double));
    st = wall_response(s, w, 1, 1, s->flow_t);
    if (st == SKEIN_OK)
        memcpy(s->nq, w->nq, 3 * s->nuc->n * sizeof(double));
    return st;
}

skein_status skein_sim_sync_near(skein_sim *s, skein_sim_work *w)
{
    skein_status st;
    if (!s || !w)
        return SKEIN_ERR_ARG;
    if (s->nuc)
        return sync_nucleus(s, w); /* near-wall is off with a nucleus */
    if (!s->near)
        return SKEIN_OK;
    st = skein_wall_images(s->wall, s->nsrc, s->sx, s->sy, s->sz, s->fx, s->fy, s->fz, s->near->flow_img,
                           &s->near->flow_nimg);
    if (st != SKEIN_OK)
        return st;
    return skein_wall_fine_response(s->wall, &s->near->flow, &w->wallw, s->near->flow_nimg, s->near->flow_img,
                                    s->set.params.viscosity, s->qx, s->qy, s->qz);
}

skein_status skein_sim_set_near_wall(skein_sim *s, skein_sim_work *w, skein_sim_near *nw)
{
    skein_status st;
    if (!s || !w)
        return SKEIN_ERR_ARG;
    if (nw && !s->wall)
        return SKEIN_ERR_STATE;
    if (nw && s->nuc)
        return SKEIN_ERR_UNSUPPORTED;
    s->near = 0;
    if (nw) {
        st = skein_wall_fine_setup(s->wall, &nw->work);
        if (st == SKEIN_OK)
            st = skein_wall_fine_setup(s->wall, &nw->flow);
        if (st != SKEIN_OK)
            return st;
        nw->nimg = nw->flow_nimg = 0;
        s->near = nw;
    }
    return skein_sim_refresh_flow(s, w);
}

skein_status skein_sim_set_nucleus(skein_sim *s, skein_sim_work *w, const skein_nucleus *nuc)
{
    if (!s || !w)
        return SKEIN_ERR_ARG;
    if (nuc && !s->wall)
        return SKEIN_ERR_STATE;
    if (nuc && s->near)
        return SKEIN_ERR_UNSUPPORTED;
    s->nuc = nuc;
    return skein_sim_refresh_flow(s, w);
}

void skein_sim_nucleus_force(const skein_sim *s, double force[3], double torque[3])
{
    int k;
    if (s && s->nuc && skein_nucleus_force(s->nuc, s->nq, s->set.params.viscosity, force, torque) == SKEIN_OK)
        return;
    for (k = 0; k < 3; k++)
        force[k] = torque[k] = NAN;
}

void skein_sim_net_force(const skein_sim *s, double f[3])
{
    size_t k;
    double pf[3] = {0, 0, 0};
    f[0] = f[1] = f[2] = 0.0;
    for (k = 0; k < s->nsrc; k++) {
        f[0] += s->fx[k];
        f[1] += s->fy[k];
        f[2] += s->fz[k];
    }
    if (s->npf && skein_point_force_total(s->npf, s->pf, s->flow_t, pf) == SKEIN_OK) {
        f[0] += pf[0];
        f[1] += pf[1];
        f[2] += pf[2];
    }
}

/* ---- the def of init ----------------------------------------------------------------------- */

void skein_sim_def_default(skein_sim_def *d)
{
    memset(d, 0, sizeof *d);
    skein_sim_params_default(&d->params);
    d->dt0 = 0.01;
}

skein_status skein_sim_init(skein_sim *s, skein_sim_work *w, const skein_sim_def *d)
{
    if (!d)
        return SKEIN_ERR_ARG;
    return init_with(s, w, &d->params, d->count, d->anchors, d->dirs, d->wall, d->wsolver, d->npf, d->pf, d->dt0);
}
