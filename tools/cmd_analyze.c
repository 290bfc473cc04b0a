/* skein analyze DIR: per-frame measures of a fiber run (docs/analysis.md). */
#include <errno.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "skein.h"
#include "skein_analysis.h"
#include "skein_flowfit.h"
#include "skein_tools.h"
#include "config.h"
#include "fileio.h"
#include "plot_svg.h"
#include "run_series.h"
#include "vtk.h"
#include "vtp_read.h"

#define PI_ 3.14159265358979323846

typedef struct an_opts {
    const char *dir, *flow_csv;
    const char *out;      /* -o OUTDIR: where analysis.csv, the summary, SVGs and polarity frames go (default DIR) */
    int n_theta, n_phi, fd_points, fit_offset, quiet, with_vtp;
    double width, threshold, fit_from, fit_below, plateau_window, plateau_rtol;
    skein_analysis_slab_params slab;
    int fit_source;       /* 0 auto (series phi, else defects), 1 defects */
} an_opts;

typedef struct frame_row {
    double t, e_series, e_spec, e_fd, phi_def, phi_flow, phi_series, om[3], frac;
    int n_def, index_sum;
    double d[2][3];
    int d_index[2];
    double pmean, pmin, pmax, psi_dev, div_free, curl_free;
    long slab_n;
    double slab[3];
} frame_row;

static int file_exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

static int usage_error(const char *msg, const char *arg)
{
    fprintf(stderr, "skein analyze: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    return SKEIN_EXIT_USAGE;
}

static int parse_args(int argc, char **argv, an_opts *o)
{
    int i;
    memset(o, 0, sizeof *o);
    o->n_theta = 32;
    o->n_phi = 64;
    o->fd_points = 33;
    o->threshold = 0.5;
    o->fit_from = NAN;
    o->fit_below = NAN;
    o->plateau_window = NAN;
    o->plateau_rtol = 1e-2;
    o->with_vtp = 1;
    skein_analysis_slab_params_default(&o->slab);
    o->slab.thickness = NAN;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int more = i + 1 < argc;
#define NUM(dst) do { char *e_; if (!more) return usage_error("missing value after", a); (dst) = strtod(argv[++i], &e_); if (*e_) return usage_error("not a number", argv[i]); } while (0)
        if (!strcmp(a, "--grid")) {
            double t1, t2;
            NUM(t1);
            NUM(t2);
            o->n_theta = (int)t1;
            o->n_phi = (int)t2;
        } else if (!strcmp(a, "--width")) NUM(o->width);
        else if (!strcmp(a, "--threshold")) NUM(o->threshold);
        else if (!strcmp(a, "--fd-points")) { double v; NUM(v); o->fd_points = (int)v; }
        else if (!strcmp(a, "--fit-from")) NUM(o->fit_from);
        else if (!strcmp(a, "--fit-below")) NUM(o->fit_below);
        else if (!strcmp(a, "--fit-offset")) o->fit_offset = 1;
        else if (!strcmp(a, "--fit-defects")) o->fit_source = 1;
        else if (!strcmp(a, "--plateau-window")) NUM(o->plateau_window);
        else if (!strcmp(a, "--plateau-rtol")) NUM(o->plateau_rtol);
        else if (!strcmp(a, "--slab-thickness")) NUM(o->slab.thickness);
        else if (!strcmp(a, "--slab-depth")) NUM(o->slab.depth);
        else if (!strcmp(a, "--slab-window")) NUM(o->slab.window);
        else if (!strcmp(a, "--slab-normal")) { NUM(o->slab.normal[0]); NUM(o->slab.normal[1]); NUM(o->slab.normal[2]); }
        else if (!strcmp(a, "--no-vtp")) o->with_vtp = 0;
        else if (!strcmp(a, "--flow-csv")) { if (!more) return usage_error("missing value after", a); o->flow_csv = argv[++i]; }
        else if (!strcmp(a, "--quiet")) o->quiet = 1;
        else if (!strcmp(a, "-o")) { if (!more) return usage_error("missing value after", a); o->out = argv[++i]; }
        else if (a[0] == '-') return usage_error("unknown option", a);
        else if (!o->dir) o->dir = a;
        else return usage_error("more than one run directory", a);
#undef NUM
    }
    if (!o->dir)
        return usage_error("missing run directory (usage: skein analyze DIR)", NULL);
    if (!o->out)
        o->out = o->dir;
    if (o->n_theta < 4 || o->n_theta > SKEIN_ANALYSIS_MAX_THETA || o->n_phi < 8 || o->n_phi > SKEIN_ANALYSIS_MAX_PHI || o->n_phi % 2)
        return usage_error("--grid NT NP out of range (4..SKEIN_ANALYSIS_MAX_THETA, even 8..SKEIN_ANALYSIS_MAX_PHI; see skein info)", NULL);
    if (o->fd_points < 4 || o->fd_points > SKEIN_ANALYSIS_MAX_CURVE)
        return usage_error("--fd-points out of range 4..SKEIN_ANALYSIS_MAX_CURVE", NULL);
    if (!(o->threshold > 0) || o->width < 0 || !(o->plateau_rtol > 0))
        return usage_error("--threshold and --plateau-rtol must be > 0, --width >= 0", NULL);
    return 0;
}

/* the polarity grid as a surface (quads between cell centres, polygons closing the poles),
   with the defects as short spikes along the outward normal */
static int write_polarity_vtp(const char *path, const skein_analysis_grid *g, const skein_analysis_defects *d,
                              int binary, char *err, size_t errlen)
{
    long nc = g->cells, np = nc + 2L * d->count, nq = (long)(g->n_theta - 1) * g->n_phi + 2, i, j, k;
    double *pts = malloc(3 * (size_t)np * sizeof(double)), *pv = calloc(3 * (size_t)np, sizeof(double));
    double *pm = calloc((size_t)np, sizeof(double)), *u = calloc((size_t)np, sizeof(double));
    double *ps = calloc((size_t)np, sizeof(double)), *di = calloc((size_t)np, sizeof(double));
    long *pc = malloc((size_t)(4 * nq + 2 * g->n_phi) * sizeof(long)), *po = malloc((size_t)nq * sizeof(long));
    long *lc = malloc((size_t)(2 * d->count + 1) * sizeof(long)), *lo = malloc((size_t)(d->count + 1) * sizeof(long));
    long q = 0, nn = 0;
    skein_vtk_poly poly;
    int rc = -1;
    if (!pts || !pv || !pm || !u || !ps || !di || !pc || !po || !lc || !lo) {
        snprintf(err, errlen, "%s: out of memory", path);
        goto done;
    }
    for (i = 0; i < nc; i++) {
        for (k = 0; k < 3; k++) {
            pts[3 * i + k] = g->x[i][k];
            pv[3 * i + k] = g->p[i][k];
        }
        pm[i] = g->pmag[i];
        u[i] = g->u[i];
        ps[i] = g->psi[i];
    }
    for (i = 0; i < d->count; i++) {
        double xs[3], nr[3];
        skein_analysis_ellipsoid_project(g->axes, d->x[i], xs, nr);
        for (k = 0; k < 3; k++) {
            pts[3 * (nc + 2 * i) + k] = xs[k];
            pts[3 * (nc + 2 * i + 1) + k] = xs[k] + 0.1 * g->axes[0] * nr[k];
        }
        di[nc + 2 * i] = di[nc + 2 * i + 1] = d->index[i];
        pm[nc + 2 * i] = pm[nc + 2 * i + 1] = d->pmag[i];
        lc[2 * i] = nc + 2 * i;
        lc[2 * i + 1] = nc + 2 * i + 1;
        lo[i] = 2 * (i + 1);
    }
    for (i = 0; i + 1 < g->n_theta; i++)
        for (j = 0; j < g->n_phi; j++) {
            long jn = (j + 1) % g->n_phi;
            pc[nn++] = i * g->n_phi + j;
            pc[nn++] = i * g->n_phi + jn;
            pc[nn++] = (i + 1) * g->n_phi + jn;
            pc[nn++] = (i + 1) * g->n_phi + j;
            po[q++] = nn;
        }
    for (j = 0; j < g->n_phi; j++)
        pc[nn++] = j;
    po[q++] = nn;
    for (j = g->n_phi; j-- > 0;)
        pc[nn++] = (long)(g->n_theta - 1) * g->n_phi + j;
    po[q++] = nn;
    skein_vtk_poly_init(&poly);
    poly.n_points = np;
    poly.points = pts;
    poly.n_lines = d->count;
    poly.line_conn = lc;
    poly.line_offsets = lo;
    poly.n_polys = q;
    poly.poly_conn = pc;
    poly.poly_offsets = po;
    skein_vtk_add_point_data(&poly, "polarity", 3, pv);
    skein_vtk_add_point_data(&poly, "pmag", 1, pm);
    skein_vtk_add_point_data(&poly, "potential_U", 1, u);
    skein_vtk_add_point_data(&poly, "stream_function", 1, ps);
    skein_vtk_add_point_data(&poly, "defect_index", 1, di);
    rc = skein_vtk_write(path, &poly, binary, err, errlen);
done:
    free(pts); free(pv); free(pm); free(u); free(ps); free(di); free(pc); free(po); free(lc); free(lo);
    return rc;
}

static double angle_lines(const double a[3], const double b[3])
{
    double c = fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) /
               sqrt((a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]));
    return acos(c > 1 ? 1 : c) * 180 / PI_;
}

/* The fibers of one frame: each fiber's anchor and tangential tip polarity (pos, pv: 3 nl each,
   the caller frees them) and the bending energy, spectral and by finite differences. Returns 0,
   2 (bad input), 1 (runtime). */
static int frame_fibers(const an_opts *o, const skein_cfg *cfg, const char *path, const skein_tool_vtp *v,
                        double **pos_out, double **pv_out, long *nl_out, frame_row *row, char *err, size_t errlen)
{
    const double *pts, *tan, *curv, *arc, *off;
    long npts, nl, i;
    int comps;
    double *pos, *pv, e_spec = 0, e_fd = 0;
    static skein_fiber_disc disc;
    int disc_n = -1;
    skein_status st;
    pts = skein_tool_vtp_get(v, "Points", 2, &comps, &npts);
    tan = skein_tool_vtp_get(v, "tangent", 0, NULL, NULL);
    curv = skein_tool_vtp_get(v, "curvature", 0, NULL, NULL);
    arc = skein_tool_vtp_get(v, "arclength", 0, NULL, NULL);
    off = skein_tool_vtp_get(v, "offsets", 4, NULL, &nl);
    if (!pts || comps != 3 || !tan || !curv || !arc || !off || nl != v->n_lines || npts != 3 * v->n_points || nl < 1) {
        snprintf(err, errlen, "%s: not a fiber frame (needs Points, lines and point data tangent, curvature, arclength)", path);
        return 2;
    }
    *pos_out = pos = malloc(3 * (size_t)nl * sizeof(double));
    *pv_out = pv = malloc(3 * (size_t)nl * sizeof(double));
    *nl_out = nl;
    if (!pos || !pv) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    for (i = 0; i < nl; i++) {
        long b = i ? (long)off[i - 1] : 0, e = (long)off[i], np = e - b, j, c;
        double L, tip[3], nrm[3], dn = 0, m = 0, fd, rs[3 * SKEIN_ANALYSIS_MAX_CURVE];
        if (np < 6 || np - 2 > SKEIN_FIBER_NODES || e > v->n_points || b < 0) {
            snprintf(err, errlen, "%s: fiber %ld has %ld points (needs 6..%d)", path, i, np, SKEIN_FIBER_NODES + 2);
            return 2;
        }
        L = arc[e - 1];
        if ((int)(np - 2) != disc_n || fabs(disc.length - L) > 1e-12 * L) {
            if (skein_fiber_disc_init(&disc, (int)(np - 2), L) != SKEIN_OK) {
                snprintf(err, errlen, "%s: fiber %ld: bad length %g", path, i, L);
                return 2;
            }
            disc_n = (int)(np - 2);
        }
        for (j = 0; j < np - 2; j++)
            e_spec += 0.5 * cfg->fibers.bending_rigidity * disc.w[j] * curv[b + 1 + j] * curv[b + 1 + j];
        st = skein_analysis_resample_points(arc + b, pts + 3 * b, (int)np, L, o->fd_points, rs);
        if (st == SKEIN_OK)
            st = skein_analysis_energy_fd(rs, o->fd_points, L / (o->fd_points - 1), cfg->fibers.bending_rigidity, &fd);
        if (st != SKEIN_OK) {
            snprintf(err, errlen, "%s: fiber %ld: %s", path, i, skein_status_str(st));
            return 2;
        }
        e_fd += fd;
        for (c = 0; c < 3; c++) {
            pos[3 * i + c] = pts[3 * b + c];
            tip[c] = pts[3 * (e - 1) + c] - pts[3 * b + c];
            nrm[c] = tan[3 * b + c];
            m += nrm[c] * nrm[c];
        }
        m = sqrt(m);
        for (c = 0; c < 3; c++) {
            nrm[c] /= m;
            dn += tip[c] * nrm[c];
        }
        for (c = 0; c < 3; c++)
            pv[3 * i + c] = (tip[c] - dn * nrm[c]) / L;
    }
    row->e_spec = e_spec;
    row->e_fd = e_fd;
    return 0;
}

/* The polarity field of nl fibers on the grid: defects, their axis, the Hodge split, |p|
   statistics; frames/polarity_K.vtp when asked. Fills axes from the anchors when the config has
   no shape. Returns 0 or 1 (runtime). */
static int frame_polarity(const an_opts *o, const skein_cfg *cfg, long k, skein_analysis_grid *g,
                          skein_analysis_hodge_ws *hws, double axes[3], long nl, const double *pos,
                          const double *pv, frame_row *row, char *err, size_t errlen)
{
    char name[64], path[1400];
    double width, axis[3], s = 0, ar = 0, mn = INFINITY, mx = 0;
    skein_analysis_defects def;
    skein_analysis_hodge h;
    skein_status st;
    long i;
    int a = 0, c;
    if (!(axes[0] > 0)) { /* no shape in the config: a sphere through the mean anchor radius */
        double r = 0;
        for (i = 0; i < nl; i++)
            r += sqrt(pos[3 * i] * pos[3 * i] + pos[3 * i + 1] * pos[3 * i + 1] + pos[3 * i + 2] * pos[3 * i + 2]);
        axes[0] = axes[1] = axes[2] = r / nl;
    }
    {
        double area = axes[1] == axes[2] ? skein_analysis_spheroid_area(axes[0], axes[1])
                                         : 4 * PI_ * pow(axes[0] * axes[1] * axes[2], 2.0 / 3.0);
        width = o->width > 0 ? o->width : 1.5 * sqrt(area / nl);
    }
    if ((st = skein_analysis_grid_init(g, axes, o->n_theta, o->n_phi, width)) != SKEIN_OK ||
        (st = skein_analysis_grid_average(g, (size_t)nl, pos, pv)) != SKEIN_OK) {
        snprintf(err, errlen, "frame %ld: polarity grid: %s", k, skein_status_str(st));
        return 1;
    }
    st = skein_analysis_find_defects(g, (size_t)nl, pos, pv, o->threshold, 0, 0, &def);
    if (st != SKEIN_OK && st != SKEIN_ERR_LIMIT) {
        snprintf(err, errlen, "frame %ld: defects: %s", k, skein_status_str(st));
        return 1;
    }
    row->n_def = def.count;
    row->index_sum = def.index_sum;
    row->d_index[0] = row->d_index[1] = 0;
    for (c = 0; c < 3; c++)
        row->d[0][c] = row->d[1][c] = NAN;
    for (i = 0; i < def.count && a < 2; i++)
        if (def.index[i] == 1) {
            for (c = 0; c < 3; c++)
                row->d[a][c] = def.x[i][c];
            row->d_index[a++] = 1;
        }
    skein_analysis_defect_axis(&def, axis, &row->phi_def);
    row->psi_dev = row->div_free = row->curl_free = NAN;
    if (skein_analysis_hodge_solve(g, hws, 0, 0, &h) == SKEIN_OK) {
        double pa[3] = {h.psi_max_x[0] - h.psi_min_x[0], h.psi_max_x[1] - h.psi_min_x[1], h.psi_max_x[2] - h.psi_min_x[2]};
        row->div_free = h.div_free;
        row->curl_free = h.curl_free;
        if (isfinite(row->phi_def))
            row->psi_dev = angle_lines(pa, axis);
    }
    for (c = 0; c < g->cells; c++) {
        s += g->area[c] * g->pmag[c];
        ar += g->area[c];
        if (g->pmag[c] < mn) mn = g->pmag[c];
        if (g->pmag[c] > mx) mx = g->pmag[c];
    }
    row->pmean = s / ar;
    row->pmin = mn;
    row->pmax = mx;
    if (o->with_vtp) {
        snprintf(name, sizeof name, "frames/polarity_%06ld.vtp", k);
        skein_tool_path_join(path, sizeof path, o->out, name);
        if (write_polarity_vtp(path, g, &def, cfg->output.vtk_binary, err, errlen) != 0)
            return 1;
    }
    return 0;
}

/* The flow samples of frame k, when the run wrote them: the best rigid rotation and the cortical
   slab statistics. Returns 0, 2 (bad input), 1 (runtime). */
static int frame_flow(const an_opts *o, long k, const double axes[3], frame_row *row, char *err, size_t errlen)
{
    char name[64], path[1400];
    skein_tool_vtp v;
    const double *fx, *fv;
    double *xu, c0[3] = {0, 0, 0};
    long nf, nv, cnt, i;
    int comps, rc, d;
    skein_rigid_fit fit;
    skein_analysis_slab_params sp = o->slab;
    skein_analysis_slab sl;
    row->phi_flow = row->frac = NAN;
    row->om[0] = row->om[1] = row->om[2] = NAN;
    row->slab_n = 0;
    row->slab[0] = row->slab[1] = row->slab[2] = NAN;
    snprintf(name, sizeof name, "frames/flow_%06ld.vtp", k);
    skein_tool_path_join(path, sizeof path, o->dir, name);
    if (!file_exists(path))
        return 0;
    if (skein_tool_vtp_read(path, &v, err, errlen) != 0)
        return 2;
    fx = skein_tool_vtp_get(&v, "Points", 2, NULL, &nf);
    fv = skein_tool_vtp_get(&v, "velocity", 0, &comps, &nv);
    if (!fx || !fv || comps != 3 || nv != nf) {
        snprintf(err, errlen, "%s: flow frame needs Points and a 3-component point array 'velocity'", path);
        skein_tool_vtp_free(&v);
        return 2;
    }
    cnt = nf / 3;
    rc = 1;
    xu = malloc(6 * (size_t)cnt * sizeof(double)); /* positions, then velocities, by component */
    if (xu) {
        for (i = 0; i < cnt; i++)
            for (d = 0; d < 3; d++) {
                xu[d * cnt + i] = fx[3 * i + d];
                xu[(3 + d) * cnt + i] = fv[3 * i + d];
            }
        if (cnt >= 3 && skein_flow_rigid_fit((size_t)cnt, xu, xu + cnt, xu + 2 * cnt, NULL, xu + 3 * cnt,
                                             xu + 4 * cnt, xu + 5 * cnt, c0, &fit) == SKEIN_OK) {
            row->phi_flow = fit.phi_deg;
            row->frac = fit.fraction;
            memcpy(row->om, fit.omega, sizeof row->om);
        }
        free(xu);
        memcpy(sp.axes, axes, sizeof sp.axes);
        if (!(sp.thickness > 0))
            sp.thickness = 0.2 * axes[2];
        if (skein_analysis_slab_stats(&sp, (size_t)cnt, fx, fv, &sl) == SKEIN_OK) {
            row->slab_n = sl.count;
            memcpy(row->slab, sl.mean_abs, sizeof row->slab);
        }
        rc = 0;
    } else
        snprintf(err, errlen, "out of memory");
    skein_tool_vtp_free(&v);
    return rc;
}

/* One frame: read fibers (and flow samples), compute the row. Returns 0, -1 (no such frame),
   2 (bad input), 1 (runtime). */
static int do_frame(const an_opts *o, const skein_cfg *cfg, long k, skein_analysis_grid *g,
                    skein_analysis_hodge_ws *hws, double axes[3], frame_row *row, char *err, size_t errlen)
{
    char name[64], path[1400];
    skein_tool_vtp v;
    double *pos = NULL, *pv = NULL;
    long nl = 0;
    int rc;
    snprintf(name, sizeof name, "frames/fibers_%06ld.vtp", k);
    skein_tool_path_join(path, sizeof path, o->dir, name);
    if (!file_exists(path))
        return -1;
    if ((rc = skein_tool_vtp_read(path, &v, err, errlen)) != 0)
        return rc < 0 ? 2 : rc;
    rc = frame_fibers(o, cfg, path, &v, &pos, &pv, &nl, row, err, errlen);
    skein_tool_vtp_free(&v);
    if (rc == 0)
        rc = frame_polarity(o, cfg, k, g, hws, axes, nl, pos, pv, row, err, errlen);
    if (rc == 0)
        rc = frame_flow(o, k, axes, row, err, errlen);
    free(pos);
    free(pv);
    return rc;
}

static void summary_line(FILE *f, FILE *echo, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfprintf(f, fmt, ap);
    va_end(ap);
    if (echo) {
        va_start(ap, fmt);
        vfprintf(echo, fmt, ap);
        va_end(ap);
    }
}

/* --flow-csv: rigid fit and cortical slab of samples x,y,z,ux,uy,uz (what skein sample
   writes), printed as key = value */
static int flow_csv_mode(const an_opts *o, const double axes[3])
{
    FILE *f = fopen(o->flow_csv, "r");
    char line[1024];
    double *x = NULL, *v = NULL, *c = NULL;
    long n = 0, cap = 0, lineno = 1, i;
    int ret = SKEIN_EXIT_USAGE;
    skein_rigid_fit fit;
    skein_analysis_slab sl;
    skein_analysis_slab_params sp = o->slab;
    double c0[3] = {0, 0, 0};
    if (!f) {
        fprintf(stderr, "skein analyze: %s: %s\n", o->flow_csv, strerror(errno));
        return SKEIN_EXIT_USAGE;
    }
    if (!fgets(line, sizeof line, f) || strncmp(line, "x,y,z,ux,uy,uz", 14)) {
        fprintf(stderr, "skein analyze: %s:1: header must be x,y,z,ux,uy,uz\n", o->flow_csv);
        goto done;
    }
    while (fgets(line, sizeof line, f)) {
        double q[6];
        lineno++;
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf", &q[0], &q[1], &q[2], &q[3], &q[4], &q[5]) != 6) {
            fprintf(stderr, "skein analyze: %s:%ld: expected 6 numbers\n", o->flow_csv, lineno);
            goto done;
        }
        if (n == cap) {
            double *nx, *nv;
            cap = cap ? 2 * cap : 1024;
            nx = realloc(x, 3 * (size_t)cap * sizeof(double));
            if (nx) x = nx;
            nv = realloc(v, 3 * (size_t)cap * sizeof(double));
            if (nv) v = nv;
            if (!nx || !nv) {
                ret = SKEIN_EXIT_RUNTIME;
                goto done;
            }
        }
        memcpy(x + 3 * n, q, 3 * sizeof(double));
        memcpy(v + 3 * n, q + 3, 3 * sizeof(double));
        n++;
    }
    if (n < 3 || !(c = malloc(6 * (size_t)n * sizeof(double)))) {
        fprintf(stderr, "skein analyze: %s: needs at least 3 samples\n", o->flow_csv);
        goto done;
    }
    for (i = 0; i < n; i++) {
        c[i] = x[3 * i];
        c[n + i] = x[3 * i + 1];
        c[2 * n + i] = x[3 * i + 2];
        c[3 * n + i] = v[3 * i];
        c[4 * n + i] = v[3 * i + 1];
        c[5 * n + i] = v[3 * i + 2];
    }
    memcpy(sp.axes, axes, sizeof sp.axes);
    if (!(sp.thickness > 0))
        sp.thickness = 0.2 * axes[2];
    if (skein_flow_rigid_fit((size_t)n, c, c + n, c + 2 * n, NULL, c + 3 * n, c + 4 * n, c + 5 * n, c0, &fit) != SKEIN_OK ||
        skein_analysis_slab_stats(&sp, (size_t)n, x, v, &sl) != SKEIN_OK) {
        fprintf(stderr, "skein analyze: %s: rigid fit or slab failed (bad slab options?)\n", o->flow_csv);
        goto done;
    }
    printf("samples = %ld\nomega = %.10g %.10g %.10g\nphi_flow = %.6f\nrigid_fraction = %.6f\nmax_speed = %.10g\n", n,
           fit.omega[0], fit.omega[1], fit.omega[2], fit.phi_deg, fit.fraction, fit.max_speed);
    printf("slab_normal = %g %g %g\nslab_thickness = %g\nslab_depth = %g\nslab_window = %g\n", sp.normal[0], sp.normal[1],
           sp.normal[2], sp.thickness, sp.depth, sp.window);
    printf("slab_count = %ld\nslab_vx = %.10g\nslab_vy = %.10g\nslab_vz = %.10g\n", sl.count, sl.mean_abs[0], sl.mean_abs[1],
           sl.mean_abs[2]);
    ret = SKEIN_EXIT_OK;
done:
    fclose(f);
    free(x);
    free(v);
    free(c);
    return ret;
}

/* ---- parse: the run's config, attachment axes and series ----------------------------------- */

typedef struct an_run {
    skein_cfg *cfg;
    double axes[3];          /* attachment surface (0 without a closed wall) */
    skein_tool_series ser;
    int have_series;
} an_run;

/* Returns SKEIN_EXIT_OK or an exit code (message printed). */
static int load_run(const an_opts *o, an_run *r)
{
    char err[SKEIN_CFG_ERR_MAX + 200], path[1400];
    const skein_cfg *cfg = r->cfg;
    skein_tool_path_join(path, sizeof path, o->dir, "run.ini");
    if (skein_cfg_load(path, r->cfg, err, sizeof err) != 0) {
        fprintf(stderr, "skein analyze: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    if (cfg->has_carpet) {
        fprintf(stderr, "skein analyze: %s: an active-carpet run (analyze reads fiber runs)\n", path);
        return SKEIN_EXIT_USAGE;
    }
    if (cfg->periphery.shape == SKEIN_CFG_SHAPE_SPHERE)
        r->axes[0] = r->axes[1] = r->axes[2] = cfg->periphery.radius;
    else if (cfg->periphery.shape == SKEIN_CFG_SHAPE_SPHEROID || cfg->periphery.shape == SKEIN_CFG_SHAPE_ELLIPSOID)
        memcpy(r->axes, cfg->periphery.axes, sizeof r->axes);
    if (o->flow_csv)
        return SKEIN_EXIT_OK;
    skein_tool_path_join(path, sizeof path, o->dir, "series.csv");
    r->have_series = file_exists(path);
    if (r->have_series && skein_tool_series_read(path, &r->ser, err, sizeof err) != 0) {
        fprintf(stderr, "skein analyze: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    return SKEIN_EXIT_OK;
}

/* ---- compute: per-frame measures ------------------------------------------------------------ */

typedef struct an_frames {
    frame_row *rows;
    long n, cap;
} an_frames;

static int collect_frames(const an_opts *o, const an_run *r, skein_analysis_grid *g, skein_analysis_hodge_ws *hws,
                          an_frames *fr)
{
    char err[SKEIN_CFG_ERR_MAX + 200];
    const skein_tool_series *ser = &r->ser;
    double axes[3];
    long k;
    int rc;
    memcpy(axes, r->axes, sizeof axes);
    for (k = 0;; k++) {
        frame_row row;
        memset(&row, 0, sizeof row);
        rc = do_frame(o, r->cfg, k, g, hws, axes, &row, err, sizeof err);
        if (rc == -1)
            break;
        if (rc != 0) {
            fprintf(stderr, "skein analyze: %s\n", err);
            return rc == 2 ? SKEIN_EXIT_USAGE : SKEIN_EXIT_RUNTIME;
        }
        row.t = r->have_series ? skein_tool_series_get(ser, k, "t") : (double)k;
        if (!isfinite(row.t))
            row.t = (double)k;
        row.e_series = skein_tool_series_get(ser, k, "energy");
        row.phi_series = skein_tool_series_get(ser, k, "phi_deg");
        if (!isfinite(row.om[0])) {
            row.om[0] = skein_tool_series_get(ser, k, "omega_x");
            row.om[1] = skein_tool_series_get(ser, k, "omega_y");
            row.om[2] = skein_tool_series_get(ser, k, "omega_z");
        }
        if (fr->n == fr->cap) {
            frame_row *nr;
            fr->cap = fr->cap ? 2 * fr->cap : 64;
            nr = realloc(fr->rows, (size_t)fr->cap * sizeof *fr->rows);
            if (!nr) {
                fprintf(stderr, "skein analyze: out of memory\n");
                return SKEIN_EXIT_RUNTIME;
            }
            fr->rows = nr;
        }
        fr->rows[fr->n++] = row;
    }
    if (fr->n == 0) {
        fprintf(stderr, "skein analyze: %s: no frames/fibers_000000.vtp (is this a fiber run directory?)\n", o->dir);
        return SKEIN_EXIT_USAGE;
    }
    return SKEIN_EXIT_OK;
}

/* ---- compute: time-series measures (plateau, exponential fit of phi) ------------------------ */

#define FIT_CURVE 200

typedef struct an_series {
    long n, nfr;             /* series samples (series rows when present, else frames), frames */
    double *t, *e, *ph, *om; /* series: t, energy, phi, |Omega| */
    double *ft, *fy;         /* fitted samples (t - t0, phi) */
    double *ct, *c1, *c2, *c3; /* frames: t, spectral energy (then |Omega|), FD energy, phi defects */
    double *fc, *fcx;        /* the fitted curve */
    skein_analysis_expfit fit;
    int fit_ok, at_end, use_series_phi;
    size_t first;            /* plateau start (n: none) */
    long fit_samples;
    double t0, t45;
} an_series;

static void series_free(an_series *m)
{
    free(m->t); free(m->e); free(m->ph); free(m->om); free(m->ft); free(m->fy);
    free(m->ct); free(m->c1); free(m->c2); free(m->c3); free(m->fc); free(m->fcx);
}

static int series_alloc(an_series *m, long n, long nfr)
{
    memset(m, 0, sizeof *m);
    m->n = n;
    m->nfr = nfr;
    m->t = malloc((size_t)n * sizeof(double));
    m->e = malloc((size_t)n * sizeof(double));
    m->ph = malloc((size_t)n * sizeof(double));
    m->om = malloc((size_t)n * sizeof(double));
    m->ft = malloc((size_t)n * sizeof(double));
    m->fy = malloc((size_t)n * sizeof(double));
    m->ct = malloc((size_t)(nfr + 1) * sizeof(double));
    m->c1 = malloc((size_t)(nfr + 1) * sizeof(double));
    m->c2 = malloc((size_t)(nfr + 1) * sizeof(double));
    m->c3 = malloc((size_t)(nfr + 1) * sizeof(double));
    m->fc = malloc(FIT_CURVE * sizeof(double));
    m->fcx = malloc(FIT_CURVE * sizeof(double));
    return m->t && m->e && m->ph && m->om && m->ft && m->fy && m->ct && m->c1 && m->c2 && m->c3 && m->fc && m->fcx ? 0 : -1;
}

/* The samples: series rows when present (more samples than frames), else the frames. */
static void series_samples(const an_opts *o, const an_run *r, const an_frames *fr, an_series *m)
{
    const skein_tool_series *ser = &r->ser;
    long i, finite_phi = 0;
    for (i = 0; i < m->n; i++) {
        if (r->have_series && ser->nrow > 0) {
            double ox = skein_tool_series_get(ser, i, "omega_x"), oy = skein_tool_series_get(ser, i, "omega_y");
            double oz = skein_tool_series_get(ser, i, "omega_z");
            m->t[i] = skein_tool_series_get(ser, i, "t");
            m->e[i] = skein_tool_series_get(ser, i, "energy");
            m->ph[i] = skein_tool_series_get(ser, i, "phi_deg");
            m->om[i] = sqrt(ox * ox + oy * oy + oz * oz);
        } else {
            m->t[i] = fr->rows[i].t;
            m->e[i] = fr->rows[i].e_spec;
            m->ph[i] = fr->rows[i].phi_def;
            m->om[i] = NAN;
        }
        if (isfinite(m->ph[i]))
            finite_phi++;
    }
    m->use_series_phi = o->fit_source == 0 && finite_phi >= 4;
    for (i = 0; i < m->nfr; i++) {
        m->ct[i] = fr->rows[i].t;
        m->c1[i] = fr->rows[i].e_spec;
        m->c2[i] = fr->rows[i].e_fd;
        m->c3[i] = fr->rows[i].phi_def;
    }
}

/* Plateau of the energy; exponential fit of phi from fit_from (default: the first sample). */
static void series_measures(const an_opts *o, an_series *m)
{
    long n = m->n, i, k = 0;
    double win = o->plateau_window;
    long ok = 0, src_n = m->use_series_phi ? n : m->nfr;
    const double *st = m->use_series_phi ? m->t : m->ct, *sy = m->use_series_phi ? m->ph : m->c3;
    for (i = 0; i < n; i++)
        ok += isfinite(m->e[i]) && isfinite(m->t[i]);
    if (!(win > 0))
        win = 0.25 * (m->t[n - 1] - m->t[0]);
    m->first = (size_t)n;
    if (ok == n && n >= 3 && win > 0)
        skein_analysis_plateau((size_t)n, m->t, m->e, win, o->plateau_rtol, &m->first, &m->at_end);
    m->t0 = isfinite(o->fit_from) ? o->fit_from : (m->use_series_phi ? m->t[0] : m->ct[0]);
    m->t45 = NAN;
    /* --fit-below: start where phi first drops below the given angle (the start at phi = 90 is
       an unstable equilibrium, flat at first, not exponential) */
    if (isfinite(o->fit_below) && !isfinite(o->fit_from))
        for (i = 0; i < src_n; i++)
            if (isfinite(sy[i]) && sy[i] < o->fit_below) {
                m->t0 = st[i];
                break;
            }
    /* model-free relaxation time: first crossing of 45 degrees (linear interpolation) */
    for (i = 1; i < src_n; i++)
        if (isfinite(sy[i - 1]) && isfinite(sy[i]) && sy[i - 1] > 45 && sy[i] <= 45) {
            m->t45 = st[i - 1] + (st[i] - st[i - 1]) * (sy[i - 1] - 45) / (sy[i - 1] - sy[i]);
            break;
        }
    for (i = 0; i < src_n; i++)
        if (st[i] >= m->t0 && isfinite(sy[i])) {
            m->ft[k] = st[i] - m->t0;
            m->fy[k] = sy[i];
            k++;
        }
    m->fit_samples = k;
    if (k >= 4 && skein_analysis_exp_fit((size_t)k, m->ft, m->fy, o->fit_offset, &m->fit) == SKEIN_OK)
        m->fit_ok = 1;
    for (i = 0; i < FIT_CURVE; i++) {
        m->fcx[i] = m->t0 + (k > 0 ? m->ft[k - 1] : 0) * i / (FIT_CURVE - 1.0);
        m->fc[i] = m->fit_ok ? m->fit.phi0 * exp(-(m->fcx[i] - m->t0) / m->fit.lambda) + m->fit.offset : NAN;
    }
}

/* ---- write ---------------------------------------------------------------------------------- */

static int write_analysis_csv(const an_opts *o, const an_frames *fr)
{
    char path[1400];
    skein_tool_afile af;
    FILE *f;
    long k;
    skein_tool_path_join(path, sizeof path, o->out, "analysis.csv");
    if (!(f = skein_tool_afile_open(&af, path))) {
        fprintf(stderr, "skein analyze: %s: %s\n", path, strerror(errno));
        return -1;
    }
    fputs("frame,t,energy_series,energy_spectral,energy_fd,phi_defects,phi_flow,phi_series,omega_x,omega_y,omega_z,"
          "rigid_fraction,n_defects,index_sum,d1_x,d1_y,d1_z,d1_index,d2_x,d2_y,d2_z,d2_index,pmag_mean,pmag_min,"
          "pmag_max,psi_defect_angle,hodge_div_free,hodge_curl_free,slab_count,slab_vx,slab_vy,slab_vz\n", f);
    for (k = 0; k < fr->n; k++) {
        const frame_row *r = &fr->rows[k];
        fprintf(f, "%ld,%.10g,%.10g,%.10g,%.10g,%.6f,%.6f,%.6f,%.10g,%.10g,%.10g,%.6f,%d,%d,%.6g,%.6g,%.6g,%d,%.6g,%.6g,%.6g,%d,"
                   "%.6f,%.6f,%.6f,%.4f,%.6f,%.6f,%ld,%.6g,%.6g,%.6g\n",
                k, r->t, r->e_series, r->e_spec, r->e_fd, r->phi_def, r->phi_flow, r->phi_series, r->om[0], r->om[1],
                r->om[2], r->frac, r->n_def, r->index_sum, r->d[0][0], r->d[0][1], r->d[0][2], r->d_index[0],
                r->d[1][0], r->d[1][1], r->d[1][2], r->d_index[1], r->pmean, r->pmin, r->pmax, r->psi_dev, r->div_free,
                r->curl_free, r->slab_n, r->slab[0], r->slab[1], r->slab[2]);
    }
    if (ferror(f) || skein_tool_afile_commit(&af) != 0) {
        fprintf(stderr, "skein analyze: %s: write failed\n", path);
        return -1;
    }
    return 0;
}

static int write_summary(const an_opts *o, const an_run *r, const an_frames *fr, const an_series *m)
{
    char path[1400];
    skein_tool_afile saf;
    FILE *sf, *echo = o->quiet ? NULL : stdout;
    const frame_row *last = &fr->rows[fr->n - 1];
    const skein_analysis_expfit *fit = &m->fit;
    skein_tool_path_join(path, sizeof path, o->out, "analysis_summary.txt");
    if (!(sf = skein_tool_afile_open(&saf, path))) {
        fprintf(stderr, "skein analyze: %s: %s\n", path, strerror(errno));
        return -1;
    }
    summary_line(sf, echo, "# units: times (steady_state_t, t_phi45, fit_t0, fit_lambda) s, "
                 "energy pN um, angles (phi) deg, omega rad/s, axes um\n");
    summary_line(sf, echo, "frames = %ld\n", fr->n);
    summary_line(sf, echo, "attachment_axes = %.10g %.10g %.10g\n", r->axes[0], r->axes[1], r->axes[2]);
    summary_line(sf, echo, "steady_state_t = %.10g\n", m->first < (size_t)m->n ? m->t[m->first] : NAN);
    summary_line(sf, echo, "plateau_at_end = %d\n", m->at_end);
    summary_line(sf, echo, "final_energy = %.10g\n", m->e[m->n - 1]);
    summary_line(sf, echo, "fit_source = %s\n", m->use_series_phi ? "series phi_deg (flow fit)" : "defects");
    summary_line(sf, echo, "t_phi45 = %.10g\n", m->t45);
    summary_line(sf, echo, "fit_t0 = %.10g\nfit_samples = %ld\n", m->t0, m->fit_samples);
    summary_line(sf, echo, "fit_ok = %d\nfit_phi0 = %.10g\nfit_se_phi0 = %.10g\n", m->fit_ok, fit->phi0, fit->se_phi0);
    summary_line(sf, echo, "fit_lambda = %.10g\nfit_se_lambda = %.10g\n", fit->lambda, fit->se_lambda);
    summary_line(sf, echo, "fit_offset = %.10g\nfit_se_offset = %.10g\nfit_rms = %.10g\n", fit->offset, fit->se_offset,
                 fit->rms);
    summary_line(sf, echo, "final_phi_defects = %.6f\nfinal_phi_series = %.6f\n", last->phi_def, last->phi_series);
    summary_line(sf, echo, "final_omega = %.10g %.10g %.10g\n", last->om[0], last->om[1], last->om[2]);
    /* handedness against the +x direction: clockwise seen from +x looking at the centre */
    summary_line(sf, echo, "handedness_x = %s\n", !isfinite(last->om[0]) || last->om[0] == 0 ? "none"
                 : last->om[0] < 0 ? "clockwise" : "counterclockwise");
    summary_line(sf, echo, "final_n_defects = %d\nfinal_index_sum = %d\n", last->n_def, last->index_sum);
    if (ferror(sf) || skein_tool_afile_commit(&saf) != 0) {
        fprintf(stderr, "skein analyze: %s: write failed\n", path);
        return -1;
    }
    return 0;
}

static void plot_begin(skein_tool_plot *pl, const char *title, const char *ylabel)
{
    memset(pl, 0, sizeof *pl);
    pl->title = title;
    pl->xlabel = "t (s)";
    pl->ylabel = ylabel;
}

static int write_plot(const an_opts *o, const char *name, const skein_tool_plot *pl)
{
    char path[1400], err[SKEIN_CFG_ERR_MAX + 200];
    skein_tool_path_join(path, sizeof path, o->out, name);
    if (skein_tool_plot_svg(path, pl, err, sizeof err) != 0) {
        fprintf(stderr, "skein analyze: %s\n", err);
        return -1;
    }
    return 0;
}

/* energy.svg, phi.svg, omega.svg (m->c1 becomes the frames' |Omega|). */
static int write_plots(const an_opts *o, const an_run *r, const an_frames *fr, an_series *m)
{
    size_t n = (size_t)m->n, nfr = (size_t)fr->n;
    skein_tool_plot pl;
    long i;
    plot_begin(&pl, "Elastic energy", "E, elastic energy (pN um)");
    if (r->have_series)
        pl.s[pl.n_series++] = (skein_tool_plot_series){"series (spectral)", n, m->t, m->e, 0};
    pl.s[pl.n_series++] = (skein_tool_plot_series){"frames, spectral", nfr, m->ct, m->c1, 1};
    pl.s[pl.n_series++] = (skein_tool_plot_series){"frames, 2nd-order FD", nfr, m->ct, m->c2, 1};
    if (write_plot(o, "energy.svg", &pl) != 0)
        return -1;
    plot_begin(&pl, "Angle phi of the rotation axis to the long (x) axis", "phi (deg)");
    if (r->have_series)
        pl.s[pl.n_series++] = (skein_tool_plot_series){"flow fit (series)", n, m->t, m->ph, 0};
    pl.s[pl.n_series++] = (skein_tool_plot_series){"defect pair", nfr, m->ct, m->c3, 1};
    if (m->fit_ok)
        pl.s[pl.n_series++] = (skein_tool_plot_series){"exponential fit", FIT_CURVE, m->fcx, m->fc, 0};
    if (write_plot(o, "phi.svg", &pl) != 0)
        return -1;
    plot_begin(&pl, "|Omega| of the best-fit rigid rotation", "abs(Omega) (rad/s)");
    for (i = 0; i < fr->n; i++) {
        const double *w = fr->rows[i].om;
        m->c1[i] = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    }
    if (r->have_series)
        pl.s[pl.n_series++] = (skein_tool_plot_series){"series", n, m->t, m->om, 0};
    pl.s[pl.n_series++] = (skein_tool_plot_series){"frames", nfr, m->ct, m->c1, 1};
    return write_plot(o, "omega.svg", &pl);
}

/* ---- the command ---------------------------------------------------------------------------- */

int skein_cmd_analyze(int argc, char **argv)
{
    an_opts o;
    an_run run;
    an_frames fr;
    an_series m;
    skein_analysis_grid *g = NULL;
    skein_analysis_hodge_ws *hws = NULL;
    int ret;
    memset(&run, 0, sizeof run);
    memset(&fr, 0, sizeof fr);
    memset(&m, 0, sizeof m);
    if ((ret = parse_args(argc, argv, &o)) != 0)
        return ret;
    if (strcmp(o.out, o.dir) != 0 && !o.flow_csv) {
        char path[1400];
        skein_tool_path_join(path, sizeof path, o.out, "frames");
        if (skein_tool_mkdirs(o.with_vtp ? path : o.out) != 0) {
            fprintf(stderr, "skein analyze: cannot create %s: %s\n", o.with_vtp ? path : o.out, strerror(errno));
            return SKEIN_EXIT_RUNTIME;
        }
    }
    ret = SKEIN_EXIT_RUNTIME;
    run.cfg = malloc(sizeof *run.cfg);
    g = malloc(sizeof *g);
    hws = malloc(sizeof *hws);
    if (!run.cfg || !g || !hws) {
        fprintf(stderr, "skein analyze: out of memory\n");
        goto out;
    }
    if ((ret = load_run(&o, &run)) != SKEIN_EXIT_OK)
        goto out;
    if (o.flow_csv) {
        if (!(run.axes[0] > 0)) {
            fprintf(stderr, "skein analyze: --flow-csv needs a [periphery] shape in %s/run.ini\n", o.dir);
            ret = SKEIN_EXIT_USAGE;
        } else
            ret = flow_csv_mode(&o, run.axes);
        goto out;
    }
    if ((ret = collect_frames(&o, &run, g, hws, &fr)) != SKEIN_EXIT_OK)
        goto out;
    ret = SKEIN_EXIT_RUNTIME;
    if (write_analysis_csv(&o, &fr) != 0)
        goto out;
    if (series_alloc(&m, run.have_series && run.ser.nrow > 0 ? run.ser.nrow : fr.n, fr.n) != 0) {
        fprintf(stderr, "skein analyze: out of memory\n");
        goto out;
    }
    series_samples(&o, &run, &fr, &m);
    series_measures(&o, &m);
    if (write_summary(&o, &run, &fr, &m) == 0 && write_plots(&o, &run, &fr, &m) == 0)
        ret = SKEIN_EXIT_OK;
out:
    series_free(&m);
    skein_tool_series_free(&run.ser);
    free(fr.rows);
    free(run.cfg);
    free(g);
    free(hws);
    return ret;
}
