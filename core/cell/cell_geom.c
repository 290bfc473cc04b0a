/* The cell's wall (quadrature surface, solver) and the fixed lattice of flow samples inside
 * the attachment surface (include/skein_cell.h). */
#include <math.h>
#include <string.h>
#include "cell_internal.h"
#include "../base/elem.h"

/* Meridian length / half circumference of the shape, which sets the ring grid's aspect. */
static double grid_ratio(const skein_cell_params *p)
{
    if (p->shape == SKEIN_CELL_SHAPE_SPHEROID)
        return skein_wall_meridian_ratio_spheroid(p->axes[0], p->axes[1]);
    if (p->shape == SKEIN_CELL_SHAPE_ELLIPSOID)
        return skein_wall_meridian_ratio_spheroid(p->axes[0], sqrt(p->axes[1] * p->axes[2]));
    if (p->shape == SKEIN_CELL_SHAPE_REVOLUTION)
        return skein_wall_meridian_ratio_profile(p->n_profile, p->profile_x, p->profile_r);
    return 2.0;
}

static skein_status fail(int *fault, int f, skein_status st)
{
    if (fault)
        *fault = f;
    return st;
}

skein_status skein_cell_wall_geometry(const skein_cell_params *p, double scale, skein_wall_geom *g, int *fault)
{
    int nr, na;
    skein_status st;
    if (!p || !g)
        return SKEIN_ERR_ARG;
    if (p->shape == SKEIN_CELL_SHAPE_REVOLUTION) {
        /* any failure of a profile is its shape's (too few or bad samples) */
        if (!p->profile_x || !p->profile_r)
            return fail(fault, SKEIN_CELL_FAULT_WALL_SHAPE, SKEIN_ERR_ARG);
        st = skein_wall_ring_grid_ratio(p->wall_nodes, grid_ratio(p), &nr, &na);
        if (st == SKEIN_OK)
            st = skein_wall_geom_revolution(g, p->n_profile, p->profile_x, p->profile_r, scale, nr, na);
        return st == SKEIN_OK ? st : fail(fault, SKEIN_CELL_FAULT_WALL_SHAPE, st);
    }
    st = skein_wall_ring_grid_ratio(p->wall_nodes, grid_ratio(p), &nr, &na);
    if (st != SKEIN_OK)
        return fail(fault, SKEIN_CELL_FAULT_WALL_GRID, st);
    if (p->shape == SKEIN_CELL_SHAPE_SPHERE)
        st = skein_wall_geom_sphere(g, scale * p->radius, nr, na);
    else if (p->shape == SKEIN_CELL_SHAPE_SPHEROID)
        st = skein_wall_geom_spheroid(g, scale * p->axes[0], scale * p->axes[1], nr, na);
    else if (p->shape == SKEIN_CELL_SHAPE_ELLIPSOID)
        st = skein_wall_geom_ellipsoid(g, scale * p->axes[0], scale * p->axes[1], scale * p->axes[2], nr, na);
    else
        st = SKEIN_ERR_ARG;
    return st == SKEIN_OK ? st : fail(fault, SKEIN_CELL_FAULT_WALL_SHAPE, st);
}

skein_status skein_cell_setup_wall(skein_cell *c, skein_cell_work *w, const skein_cell_params *p)
{
    int method = SKEIN_WALL_AUTO, fault = SKEIN_CELL_FAULT_NONE;
    skein_status st;
    c->has_wall = 0;
    if (p->shape == SKEIN_CELL_SHAPE_NONE)
        return SKEIN_OK;
    if (!(p->offset >= 1.0))
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_WALL_SHAPE, SKEIN_ERR_ARG, -1);
    st = skein_cell_wall_geometry(p, p->offset, &c->wall, &fault);
    if (st != SKEIN_OK)
        return skein_cell_record_fault(c, fault, st, -1);
    if (!c->wall.axisymmetric && c->wall.n <= SKEIN_MAX_DENSE_WALL_NODES && p->dense)
        method = SKEIN_WALL_DENSE;
    st = skein_wall_setup(&c->solver, &c->wall, method, method == SKEIN_WALL_DENSE ? p->dense : 0, &w->wall);
    if (st != SKEIN_OK)
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_WALL_SETUP, st, -1);
    c->has_wall = 1;
    return SKEIN_OK;
}

/* Is x inside the attachment surface? (wall = offset x attachment) */
static int inside_attachment(const skein_cell *c, const double x[3])
{
    double k = c->p.offset;
    return c->has_wall && skein_wall_contains(&c->wall, k * x[0], k * x[1], k * x[2]);
}

skein_status skein_cell_lattice(const skein_cell *c, double h, size_t cap, double *x, double *y,
                                double *z, size_t *count)
{
    const skein_wall_geom *g;
    double ext[3], lo[3], q[3], off;
    long n[3], i, j, k;
    size_t cnt = 0;
    int a;
    if (!c || !count || !(h > 0) || (x && (!y || !z)))
        return SKEIN_ERR_ARG;
    *count = 0;
    if (!c->has_wall)
        return SKEIN_OK;
    g = &c->wall;
    off = c->p.offset;
    memcpy(ext, g->axes, sizeof ext);
    if (g->shape == SKEIN_WALL_SHAPE_REVOLUTION) {
        double xmin = g->prof_x[0], xmax = g->prof_x[0];
        size_t m;
        for (m = 0; m < g->n_profile; m++) {
            xmin = fmin(xmin, g->prof_x[m]);
            xmax = fmax(xmax, g->prof_x[m]);
        }
        lo[0] = xmin / off;
        ext[0] = 0.5 * (xmax - xmin);
    } else {
        lo[0] = -ext[0] / off;
    }
    for (a = 0; a < 3; a++) {
        double half = ext[a] / off;
        if (a > 0)
            lo[a] = -half;
        n[a] = (long)floor(2 * half / h) + 1;
        lo[a] += 0.5 * (2 * half - (double)(n[a] - 1) * h);
    }
    for (i = 0; i < n[0]; i++)
        for (j = 0; j < n[1]; j++)
            for (k = 0; k < n[2]; k++) {
                q[0] = lo[0] + (double)i * h;
                q[1] = lo[1] + (double)j * h;
                q[2] = lo[2] + (double)k * h;
                if (!inside_attachment(c, q))
                    continue;
                if (x && cnt < cap) {
                    x[cnt] = q[0];
                    y[cnt] = q[1];
                    z[cnt] = q[2];
                }
                cnt++;
            }
    *count = cnt;
    return x && cnt > cap ? SKEIN_ERR_LIMIT : SKEIN_OK;
}

skein_status skein_cell_make_samples(skein_cell *c)
{
    const skein_wall_geom *g = &c->wall;
    double vol, h, off = c->p.offset;
    size_t k;
    skein_status st;
    c->ns = 0;
    c->center[0] = c->center[1] = c->center[2] = 0.0;
    if (!c->has_wall)
        return SKEIN_OK;
    vol = 4.0 / 3.0 * 3.14159265358979323846 * g->axes[0] * g->axes[1] * g->axes[2] / skein_pow(off, 3);
    h = skein_cbrt(vol / SKEIN_CELL_SAMPLE_TARGET);
    st = skein_cell_lattice(c, h, SKEIN_CELL_MAX_SAMPLES, c->sx, c->sy, c->sz, &c->ns);
    if (st != SKEIN_OK) {
        c->ns = 0;
        return skein_cell_record_fault(c, SKEIN_CELL_FAULT_SAMPLES, st, -1);
    }
    if (c->has_nucleus) { /* the samples are fluid: drop those inside the nucleus */
        size_t kept = 0;
        for (k = 0; k < c->ns; k++) {
            double x[3];
            x[0] = c->sx[k];
            x[1] = c->sy[k];
            x[2] = c->sz[k];
            if (skein_nucleus_gap(&c->nucleus, x) > 0) {
                c->sx[kept] = x[0];
                c->sy[kept] = x[1];
                c->sz[kept] = x[2];
                kept++;
            }
        }
        c->ns = kept;
    }
    for (k = 0; k < c->ns; k++) {
        c->center[0] += c->sx[k];
        c->center[1] += c->sy[k];
        c->center[2] += c->sz[k];
    }
    for (k = 0; c->ns && k < 3; k++)
        c->center[k] /= (double)c->ns;
    return SKEIN_OK;
}
