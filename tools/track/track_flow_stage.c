/* `skein track flow` and the flow half of the pipeline: the boundary and cell frame (input),
 * the grid (the paper's rule: boxes of --grid um kept only with >= --min-vectors vectors;
 * or the growing radius on request), the bins and the outputs grid.csv, bins.csv,
 * summary lines, field.svg. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_tools.h"
#include "track_cmd.h"
#include "track_io.h"
#include "track_plot.h"

#define PI_ 3.14159265358979323846

/* The boundary points and the cell frame fitted to them. */
typedef struct flow_cell {
    double *bx, *by, *bz;
    long nb;
    int have_frame;
    skein_track_frame fr;
} flow_cell;

/* The regular grid: node (i, j) at (x0 + i h, y0 + j h), k = j nx + i. use[k] > 0 (the
 * vector count) for nodes that carry velocity: inside the cell and, for boxes, with at
 * least min_vectors vectors. */
typedef struct flow_grid {
    int nx, ny;
    long nn;
    double x0, y0, h;
    double *gx, *gy, *gvx, *gvy, *rad;
    long *cnt, *use;
    long kept, dropped, outside, grown, most;
    double max_rad;
} flow_grid;

static void cell_free(flow_cell *c)
{
    free(c->bx);
    free(c->by);
    free(c->bz);
}

static void grid_free(flow_grid *g)
{
    free(g->gx); free(g->gy); free(g->gvx); free(g->gvy); free(g->rad); free(g->cnt); free(g->use);
}

/* ---- input: boundary and cell frame --------------------------------------------------- */

static int read_cell(const skein_tool_track_opts *o, flow_cell *c)
{
    char err[1400];
    skein_track_ellipse e;
    skein_status s;
    memset(c, 0, sizeof *c);
    if (!o->boundary)
        return 0;
    if (skein_tool_read_points(o->boundary, &c->bx, &c->by, &c->bz, &c->nb, err, sizeof err)) {
        fprintf(stderr, "skein track: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    if (!o->have_post) {
        fprintf(stderr, "skein track: --boundary needs --posterior X,Y (which end is posterior)\n");
        return SKEIN_EXIT_USAGE;
    }
    s = skein_track_ellipse_fit(c->bx, c->by, c->nb, &e);
    if (s != SKEIN_OK) {
        fprintf(stderr, "skein track: %s: ellipse fit of the boundary failed: %s\n", o->boundary,
                s == SKEIN_ERR_GEOMETRY ? "degenerate points (identical, collinear or not an "
                "ellipse)" : s == SKEIN_ERR_ARG ? "fewer than 5 points" : skein_status_str(s));
        return SKEIN_EXIT_USAGE;
    }
    if (skein_track_cell_frame(&e, o->post[0], o->post[1], &c->fr) != SKEIN_OK) {
        fprintf(stderr, "skein track: %s: --posterior is at the ellipse centre\n", o->boundary);
        return SKEIN_EXIT_USAGE;
    }
    c->have_frame = 1;
    return 0;
}

/* ---- compute: the grid ----------------------------------------------------------------- */

static void bbox_grow(double b[4], double x, double y, int first)
{
    if (first || x < b[0]) b[0] = x;
    if (first || x > b[1]) b[1] = x;
    if (first || y < b[2]) b[2] = y;
    if (first || y > b[3]) b[3] = y;
}

/* Extent (the boundary's bounding box, else the vectors') and allocation. */
static int grid_layout(const skein_tool_track_opts *o, const skein_track_vec *v, long nv,
                       const flow_cell *c, flow_grid *g)
{
    double b[4];
    long i, j;
    int boxes = o->grid_rule == SKEIN_TOOL_GRID_BOXES;
    memset(g, 0, sizeof *g);
    if (c->nb > 0)
        for (i = 0; i < c->nb; i++)
            bbox_grow(b, c->bx[i], c->by[i], i == 0);
    else
        for (i = 0; i < nv; i++)
            bbox_grow(b, v[i].x, v[i].y, i == 0);
    g->h = o->grid;
    g->nx = (int)fmin(floor((b[1] - b[0]) / g->h) + 1, 1e7);
    g->ny = (int)fmin(floor((b[3] - b[2]) / g->h) + 1, 1e7);
    if ((double)g->nx * g->ny > 4.0e6) {
        fprintf(stderr, "skein track: a grid of %dx%d nodes is above the 4e6 limit (give a larger "
                "--grid than %g)\n", g->nx, g->ny, g->h);
        return SKEIN_EXIT_USAGE;
    }
    /* boxes start at the corner, their nodes at the centres; radius nodes at the corner */
    g->x0 = b[0] + (boxes ? 0.5 * g->h : 0.0);
    g->y0 = b[2] + (boxes ? 0.5 * g->h : 0.0);
    g->nn = (long)g->nx * g->ny;
    g->gx = malloc((size_t)g->nn * sizeof(double));
    g->gy = malloc((size_t)g->nn * sizeof(double));
    g->gvx = malloc((size_t)g->nn * sizeof(double));
    g->gvy = malloc((size_t)g->nn * sizeof(double));
    g->rad = malloc((size_t)g->nn * sizeof(double));
    g->cnt = malloc((size_t)g->nn * sizeof(long));
    g->use = malloc((size_t)g->nn * sizeof(long));
    if (!g->gx || !g->gy || !g->gvx || !g->gvy || !g->rad || !g->cnt || !g->use) {
        fprintf(stderr, "skein track: out of memory for a grid of %ld nodes\n", g->nn);
        return SKEIN_EXIT_RUNTIME;
    }
    for (j = 0; j < g->ny; j++)
        for (i = 0; i < g->nx; i++) {
            g->gx[j * g->nx + i] = g->x0 + i * g->h;
            g->gy[j * g->nx + i] = g->y0 + j * g->h;
        }
    return 0;
}

/* Velocities at the nodes and which nodes carry them (never one outside the cell). */
static int grid_compute(const skein_tool_track_opts *o, const skein_track_vec *v, long nv,
                        const flow_cell *c, flow_grid *g)
{
    skein_status s;
    long k;
    if (o->grid_rule == SKEIN_TOOL_GRID_BOXES) {
        s = skein_track_grid_boxes(v, nv, g->x0 - 0.5 * g->h, g->y0 - 0.5 * g->h, g->h, g->nx,
                                   g->ny, o->min_vectors, g->gvx, g->gvy, g->cnt);
        for (k = 0; k < g->nn; k++)
            g->rad[k] = 0.5 * g->h;
    } else {
        double *scratch = malloc((size_t)nv * sizeof(double));
        if (!scratch) {
            fprintf(stderr, "skein track: out of memory for %ld vectors\n", nv);
            return SKEIN_EXIT_RUNTIME;
        }
        s = skein_track_grid_interp(v, nv, g->gx, g->gy, g->nn, o->interp_radius, o->min_vectors,
                                    scratch, g->gvx, g->gvy, g->cnt, g->rad);
        free(scratch);
    }
    if (s != SKEIN_OK) {
        fprintf(stderr, "skein track: grid interpolation failed: %s\n", skein_status_str(s));
        return SKEIN_EXIT_RUNTIME;
    }
    for (k = 0; k < g->nn; k++) {
        int in = !c->have_frame || skein_track_frame_coords(&c->fr, g->gx[k], g->gy[k], 1.0, NULL, NULL);
        g->use[k] = 0;
        if (!in) {
            g->outside++;
            g->gvx[k] = g->gvy[k] = NAN;
            continue;
        }
        if (g->cnt[k] > g->most)
            g->most = g->cnt[k];
        if (o->grid_rule == SKEIN_TOOL_GRID_BOXES && g->cnt[k] < o->min_vectors) {
            g->dropped++;
            continue;
        }
        if (g->cnt[k] < 1)
            continue;
        if (g->rad[k] > o->interp_radius && o->grid_rule == SKEIN_TOOL_GRID_GROW)
            g->grown++;
        if (g->rad[k] > g->max_rad)
            g->max_rad = g->rad[k];
        g->use[k] = g->cnt[k];
        g->kept++;
    }
    return 0;
}

/* ---- output ----------------------------------------------------------------------------- */

/* grid.csv: the nodes that carry velocity, nothing else. */
static int write_grid(const skein_tool_track_opts *o, const flow_grid *g, const flow_cell *c,
                      const char *dir)
{
    skein_tool_afile af;
    long k;
    FILE *f = skein_tool_track_open(&af, dir, "grid.csv");
    if (!f)
        return SKEIN_EXIT_RUNTIME;
    fprintf(f, "x,y,vx,vy,n_vectors,%s,in_window,s,t\n",
            o->grid_rule == SKEIN_TOOL_GRID_BOXES ? "box_half_width" : "radius");
    for (k = 0; k < g->nn; k++) {
        double s = NAN, t = NAN;
        int in;
        if (g->use[k] <= 0)
            continue;
        in = c->have_frame ? skein_track_frame_coords(&c->fr, g->gx[k], g->gy[k], o->window, &s, &t) : 1;
        fprintf(f, "%.8g,%.8g,%.8g,%.8g,%ld,%.6g,%d,%.6g,%.6g\n", g->gx[k], g->gy[k], g->gvx[k],
                g->gvy[k], g->cnt[k], g->rad[k], in, s, t);
    }
    return skein_tool_track_commit(&af);
}

/* The grid rule's summary lines and its warnings. */
static void report_grid(const skein_tool_track_opts *o, const flow_grid *g, long nv, FILE *summary)
{
    fprintf(summary, "n_vectors = %ld\ngrid_spacing = %.9g\ngrid_nodes = %dx%d\nmin_vectors = %ld\n",
            nv, g->h, g->nx, g->ny, o->min_vectors);
    fprintf(summary, "nodes_outside_cell = %ld\n", g->outside);
    if (o->grid_rule == SKEIN_TOOL_GRID_BOXES) {
        fprintf(summary, "grid_rule = boxes (the paper's: boxes of %.9g kept with >= %ld vectors)\n"
                         "boxes_kept = %ld\nboxes_dropped = %ld (fewer than %ld vectors)\n"
                         "most_vectors_in_a_box = %ld\n",
                g->h, o->min_vectors, g->kept, g->dropped, o->min_vectors, g->most);
        if (g->kept == 0)
            fprintf(stderr, "skein track: warning: no %g box inside the cell holds %ld vectors (the "
                    "most: %ld): no field and theta = nan; pool more frames or tracers, a larger "
                    "--grid, or --grid-rule grow\n", g->h, o->min_vectors, g->most);
        else if (g->dropped > 0)
            fprintf(stderr, "skein track: note: %ld of %ld boxes dropped (fewer than %ld vectors)\n",
                    g->dropped, g->dropped + g->kept, o->min_vectors);
    } else {
        fprintf(summary, "grid_rule = grow (radius %.9g, grown to the %ld-th nearest vector)\n"
                         "interp_radius = %.9g\nnodes_grown = %ld\nmax_radius = %.9g\n",
                o->interp_radius, o->min_vectors, o->interp_radius, g->grown, g->max_rad);
        if (g->grown > 0)
            fprintf(stderr, "skein track: warning: %ld of %ld nodes had fewer than %ld vectors within "
                    "%g: radius grown up to %.3g (the paper's box rule would drop them)\n",
                    g->grown, g->kept, o->min_vectors, o->interp_radius, g->max_rad);
    }
}

static int write_bins(const skein_tool_track_opts *o, const skein_track_bins *b, const flow_cell *c,
                      FILE *summary, const char *dir)
{
    skein_tool_afile af;
    long k;
    FILE *f = skein_tool_track_open(&af, dir, "bins.csv");
    int rc;
    if (!f)
        return SKEIN_EXIT_RUNTIME;
    fputs("bin,s_lo,s_hi,n_nodes,v_long,v_trans,theta_deg\n", f);
    for (k = 0; k < b->nbins; k++)
        fprintf(f, "%ld,%.6g,%.6g,%ld,%.8g,%.8g,%.6g\n", k, b->s_lo[k], b->s_hi[k], b->count[k],
                b->v1[k], b->v2[k], b->theta[k]);
    if ((rc = skein_tool_track_commit(&af)) != 0)
        return rc;
    fprintf(summary, "ellipse_centre = %.9g,%.9g\nellipse_semi_axes = %.9g,%.9g\n"
                     "ellipse_angle_deg = %.9g\nposterior = %.9g,%.9g\nlong_axis_to_posterior = %.9g,%.9g\n"
                     "window = %.9g\nbins = %d\nslab_side = %+d\n",
            c->fr.ell.cx, c->fr.ell.cy, c->fr.ell.a, c->fr.ell.b, c->fr.ell.angle * 180.0 / PI_,
            o->post[0], o->post[1], c->fr.e1[0], c->fr.e1[1], o->window, o->bins, o->slab_side);
    fprintf(summary, "theta_deg = %.6g\nv_long_mean = %.9g\nv_trans_mean = %.9g\nv_trans_se = %.9g\n"
                     "speed_mean = %.9g\n", b->theta_all, b->v1_all, b->v2_all, b->v2_se, b->speed_all);
    if (b->handedness)
        fprintf(summary, "handedness = %+d\n", b->handedness);
    else
        fprintf(summary, "handedness = 0 (undefined: v_trans_mean within 3 standard errors of 0)\n");
    fprintf(summary, "max_curl = %.9g\nmax_curl_threshold = %.9g\nvortex = %d\n", b->max_curl,
            o->max_curl, b->vortex);
    if (b->vortex)
        fprintf(summary, "excluded = 1 (maximum curl above the threshold: a visible vortex)\n");
    return 0;
}

/* Least-squares parabola area = c0 + c1 z + c2 z^2 through (z, area > 0); 0 if solved. */
static int parabola(const double *zs, const double *area, int n, double c[3])
{
    double S[5] = {0, 0, 0, 0, 0}, R[3] = {0, 0, 0}, M[9], det;
    int q, used = 0;
    for (q = 0; q < n; q++)
        if (area[q] > 0) {
            double zp = 1;
            int d;
            for (d = 0; d < 5; d++) {
                S[d] += zp;
                if (d < 3)
                    R[d] += area[q] * zp;
                zp *= zs[q];
            }
            used++;
        }
    M[0] = S[0]; M[1] = S[1]; M[2] = S[2]; M[3] = S[1]; M[4] = S[2]; M[5] = S[3];
    M[6] = S[2]; M[7] = S[3]; M[8] = S[4];
    det = M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) +
          M[2] * (M[3] * M[7] - M[4] * M[6]);
    if (used < 3 || !(fabs(det) > 0))
        return -1;
    /* Cramer's rule */
    c[2] = (M[0] * (M[4] * R[2] - R[1] * M[7]) - M[1] * (M[3] * R[2] - R[1] * M[6]) +
            R[0] * (M[3] * M[7] - M[4] * M[6])) / det;
    c[1] = (M[0] * (R[1] * M[8] - M[5] * R[2]) - R[0] * (M[3] * M[8] - M[5] * M[6]) +
            M[2] * (M[3] * R[2] - R[1] * M[6])) / det;
    c[0] = (R[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (R[1] * M[8] - M[5] * R[2]) +
            M[2] * (R[1] * M[7] - M[4] * R[2])) / det;
    return 0;
}

/* 3D: one ellipse per z slice of the boundary; the ellipsoid is constrained to axes along
 * (e1, e2, z): its z semi-axis from a parabola fit of slice area against z, else b
 * (spheroid) when that is not concave; and the relative 3D velocity magnitudes. */
static void report_3d(const flow_cell *c, const skein_track_vec *v, long nv, FILE *summary)
{
    double zs[256], area[256], cf[3], ax = 0, ay = 0, az = 0, sa;
    int nzs = 0, q;
    long k;
    double *xs = malloc((size_t)c->nb * sizeof(double)), *ys = malloc((size_t)c->nb * sizeof(double));
    if (!xs || !ys) {
        free(xs);
        free(ys);
        return;
    }
    for (k = 0; k < c->nb && nzs < 256; k++) {
        for (q = 0; q < nzs; q++)
            if (zs[q] == c->bz[k])
                break;
        if (q == nzs)
            zs[nzs++] = c->bz[k];
    }
    for (q = 0; q < nzs; q++) {
        long m = 0;
        skein_track_ellipse e;
        for (k = 0; k < c->nb; k++)
            if (c->bz[k] == zs[q]) {
                xs[m] = c->bx[k];
                ys[m] = c->by[k];
                m++;
            }
        area[q] = (m >= 5 && skein_track_ellipse_fit(xs, ys, m, &e) == SKEIN_OK) ? e.a * e.b : -1;
    }
    free(xs);
    free(ys);
    if (nzs >= 3 && parabola(zs, area, nzs, cf) == 0) {
        if (cf[2] < 0)
            fprintf(summary, "ellipsoid_centre_z = %.9g\nellipsoid_c = %.9g\n", -cf[1] / (2 * cf[2]),
                    sqrt((cf[0] - cf[1] * cf[1] / (4 * cf[2])) / -cf[2]));
        else
            fprintf(summary, "ellipsoid_c = %.9g (unconstrained fit not concave: c = b)\n", c->fr.ell.b);
    }
    for (k = 0; k < nv; k++) {
        ax += fabs(v[k].vx * c->fr.e1[0] + v[k].vy * c->fr.e1[1]);
        ay += fabs(v[k].vx * c->fr.e2[0] + v[k].vy * c->fr.e2[1]);
        az += fabs(v[k].vz);
    }
    sa = ax + ay + az;
    if (sa > 0)
        fprintf(summary, "v3d_rel_x = %.6g\nv3d_rel_y = %.6g\nv3d_rel_z = %.6g\n", ax / sa, ay / sa, az / sa);
    fprintf(summary, "boundary_slices = %d\n", nzs);
}

static int write_field(const skein_tool_track_opts *o, const flow_grid *g, const flow_cell *c,
                       const skein_track_bins *b, const skein_tool_track_picture *pic, const char *dir)
{
    skein_tool_afile af;
    skein_tool_field_plot fp;
    FILE *f = skein_tool_track_open(&af, dir, "field.svg");
    if (!f)
        return SKEIN_EXIT_RUNTIME;
    memset(&fp, 0, sizeof fp);
    fp.img = pic->img;
    fp.nx = pic->nx;
    fp.ny = pic->ny;
    fp.cal[0] = pic->cal[0];
    fp.cal[1] = pic->cal[1];
    fp.unit = pic->unit;
    fp.w = g->x0 + g->nx * g->h;
    fp.h = g->y0 + g->ny * g->h;
    fp.gx = g->gx;
    fp.gy = g->gy;
    fp.gvx = g->gvx;
    fp.gvy = g->gvy;
    fp.cnt = g->use;
    fp.nn = g->nn;
    fp.spacing = g->h;
    fp.fr = c->have_frame ? &c->fr : NULL;
    fp.window = o->window;
    fp.theta = c->have_frame ? b->theta_all : NAN;
    fp.handedness = c->have_frame ? b->handedness : 0;
    skein_tool_svg_field(f, &fp);
    return skein_tool_track_commit(&af);
}

int skein_tool_track_flow(const skein_tool_track_opts *o, const skein_track_vec *v, long nv,
                          int has_z, const skein_tool_track_picture *pic, FILE *summary,
                          const char *dir)
{
    flow_cell c;
    flow_grid g;
    skein_track_bins *b = NULL;
    int rc;
    if (nv < 1) {
        fprintf(summary, "flow = none (no links)\n");
        return 0;
    }
    memset(&g, 0, sizeof g);
    if ((rc = read_cell(o, &c)) != 0 || (rc = grid_layout(o, v, nv, &c, &g)) != 0 ||
        (rc = grid_compute(o, v, nv, &c, &g)) != 0 || (rc = write_grid(o, &g, &c, dir)) != 0)
        goto out;
    report_grid(o, &g, nv, summary);
    b = calloc(1, sizeof *b);
    if (!b) {
        rc = SKEIN_EXIT_RUNTIME;
        goto out;
    }
    if (c.have_frame) {
        skein_status s = skein_track_flow_bins(&c.fr, g.gvx, g.gvy, g.use, g.nx, g.ny, g.x0, g.y0,
                                               g.h, o->window, o->bins, o->slab_side, o->max_curl, b);
        if (s != SKEIN_OK) {
            fprintf(stderr, "skein track: flow bins failed: %s\n", skein_status_str(s));
            rc = SKEIN_EXIT_RUNTIME;
            goto out;
        }
        if ((rc = write_bins(o, b, &c, summary, dir)) != 0)
            goto out;
        if (has_z && c.bz)
            report_3d(&c, v, nv, summary);
    } else
        fprintf(summary, "theta_deg = nan (no --boundary: no cell frame)\n");
    rc = write_field(o, &g, &c, b, pic, dir);
out:
    free(b);
    grid_free(&g);
    cell_free(&c);
    return rc;
}
