/* Where the cell's fibers start: anchors on the attachment surface (every shape, the
 * surface of revolution through its meridian), the deterministic perturbation of straight
 * fibers, and the sphere -> spheroid protocol of `skein perturb` (include/skein_cell.h). */
#include <math.h>
#include <string.h>
#include "cell_internal.h"
#include "skein_analysis.h"
#include "skein_rng.h"
#include "../base/elem.h"

/* The attachment surface of revolution (c->attach) as an anchor map: u along the meridian,
 * v the azimuth about x. */
static void revolution_map(const skein_surface *s, double u, double v, double X[3], double Xu[3],
                           double Xv[3])
{
    double x, r, dx, dr, cv = skein_cos(v), sv = skein_sin(v);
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

static skein_status attachment_surface(const skein_cell_params *p, skein_wall_geom *attach, skein_surface *s,
                                       int *fault)
{
    skein_status st;
    *fault = SKEIN_CELL_FAULT_WALL_SHAPE;
    if (p->shape == SKEIN_CELL_SHAPE_SPHERE)
        st = skein_surface_ellipsoid(s, p->radius, p->radius, p->radius);
    else if (p->shape == SKEIN_CELL_SHAPE_SPHEROID || p->shape == SKEIN_CELL_SHAPE_ELLIPSOID)
        st = skein_surface_ellipsoid(s, p->axes[0], p->axes[1], p->axes[2]);
    else if (p->shape == SKEIN_CELL_SHAPE_REVOLUTION) {
        if (!attach)
            return SKEIN_ERR_ARG;
        if ((st = skein_cell_wall_geometry(p, 1.0, attach, fault)) != SKEIN_OK)
            return st;
        memset(s, 0, sizeof *s);
        s->map = revolution_map;
        s->ctx = attach;
        s->axisymmetric = 1;
    } else {
        *fault = SKEIN_CELL_FAULT_NO_WALL;
        return SKEIN_ERR_UNSUPPORTED;
    }
    return st;
}

/* rng stream 3 of the seed (1: random anchors, 2: the straight bed's perturbation) */
void skein_cell_spiral_hand(uint64_t seed, int *mirror, double *turn)
{
    *mirror = skein_rng_uniform(seed, 3, 0) < 0.5;
    *turn = skein_rng_uniform(seed, 3, 1);
}

skein_status skein_cell_anchors(const skein_cell_params *p, skein_wall_geom *attach, skein_anchors *a,
                                skein_anchor_work *w, int *fault)
{
    skein_surface surf;
    skein_status st;
    int f = SKEIN_CELL_FAULT_NONE;
    if (!p || !a || !w || p->count < 0)
        return SKEIN_ERR_ARG;
    if ((st = attachment_surface(p, attach, &surf, &f)) == SKEIN_OK) {
        f = SKEIN_CELL_FAULT_PLACEMENT;
        if (p->placement == SKEIN_CELL_PLACE_RANDOM)
            st = skein_anchor_random(&surf, (size_t)p->count, p->min_spacing, p->seed, 0, a, w);
        else if (p->placement == SKEIN_CELL_PLACE_SPIRAL_RANDOM) {
            int mirror;
            double turn;
            skein_cell_spiral_hand(p->seed, &mirror, &turn);
            st = skein_anchor_spiral(&surf, (size_t)p->count, p->min_spacing, mirror, turn, a, w);
        } else
            st = skein_anchor_fibonacci(&surf, (size_t)p->count, p->min_spacing, a, w);
    }
    if (st != SKEIN_OK && fault)
        *fault = f;
    return st;
}

skein_status skein_cell_place_anchors(skein_cell *c, skein_cell_work *w, const skein_cell_params *p)
{
    double *an = w->u.place.an, *dr = w->u.place.dr;
    skein_anchors *a = &w->u.place.anchors;
    skein_status st;
    int i, k, fault;
    for (i = 0; i < p->n_fixed; i++)
        for (k = 0; k < 3; k++) {
            an[3 * i + k] = p->fixed_anchors[3 * i + k];
            dr[3 * i + k] = p->fixed_dirs[3 * i + k];
        }
    if (p->count <= 0)
        return SKEIN_OK;
    if ((st = skein_cell_anchors(p, &c->attach, a, &w->u.place.table, &fault)) != SKEIN_OK) {
        if (fault == SKEIN_CELL_FAULT_PLACEMENT)
            c->diag.area = a->area;
        return skein_cell_record_fault(c, fault, st, -1);
    }
    for (i = 0; i < p->count; i++) {
        int j = p->n_fixed + i;
        an[3 * j] = a->x[i];
        an[3 * j + 1] = a->y[i];
        an[3 * j + 2] = a->z[i];
        dr[3 * j] = a->nx[i];
        dr[3 * j + 1] = a->ny[i];
        dr[3 * j + 2] = a->nz[i];
    }
    return SKEIN_OK;
}

void skein_cell_perturb_straight(skein_cell *c)
{
    skein_fiber_set *s = &c->sim.set;
    double amp = c->p.perturbation * s->params.length;
    int i, k;
    if (!(amp > 0))
        return;
    for (i = 0; i < s->count; i++) {
        skein_fiber *f = &s->fiber[i];
        double e1[3], e2[3], a[3], b[3];
        double th = 6.283185307179586 * skein_rng_uniform(c->p.seed, 2, (uint64_t)i);
        skein_analysis_perp_basis(f->dir, e1, e2);
        for (k = 0; k < 3; k++) {
            a[k] = skein_cos(th) * e1[k] + skein_sin(th) * e2[k];
            b[k] = -skein_sin(th) * e1[k] + skein_cos(th) * e2[k];
        }
        skein_fiber_add_mode(f, &s->disc, 1, amp, a);
        skein_fiber_add_mode(f, &s->disc, 2, 0.5 * amp, b);
    }
}

skein_status skein_cell_spheroid_protocol(const skein_fiber *in, int count, int nodes, double R,
                                          double aspect, const double axis[3], skein_fiber *out,
                                          double ab[2], double q[9], int *bad)
{
    skein_status st;
    int i;
    if (bad)
        *bad = -1;
    if (!in || !out || !ab || !q || !axis || count < 0)
        return SKEIN_ERR_ARG;
    if ((st = skein_analysis_spheroid_equal_area(R, aspect, &ab[0], &ab[1])) != SKEIN_OK ||
        (st = skein_analysis_perturb_frame(axis, q)) != SKEIN_OK)
        return st;
    for (i = 0; i < count; i++)
        if ((st = skein_analysis_perturb_fiber(&in[i], nodes, q, R, ab, &out[i])) != SKEIN_OK) {
            if (bad)
                *bad = i;
            return st;
        }
    return SKEIN_OK;
}
