/* `skein track detect|link|flow|STACK`: the experimental pipeline (tracking.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_track.h"
#include "skein_tools.h"
#include "skein_port.h"
#include "fileio.h"
#include "tiff.h"
#include "track_io.h"
#include "track_plot.h"

typedef struct track_opts {
    double radius, threshold;
    int have_radius, have_threshold, median, channel, is3d;
    double pixel_size, z_step, frame_interval;
    skein_track_link_params lp;
    int have_max_link, linker_nn;
    const char *boundary;
    double post[2];
    int have_post;
    double grid, interp_radius, window, max_curl;
    long min_vectors;
    int bins, slab_side, threads;
    const char *out;
    const char *input;
} track_opts;

static void opts_default(track_opts *o)
{
    memset(o, 0, sizeof *o);
    skein_track_link_params_default(&o->lp);
    o->grid = 0;          /* 0: automatic (the interpolation radius) */
    o->interp_radius = 5; /* um */
    o->min_vectors = 30;
    o->window = 0.75;
    o->bins = 10;
    o->slab_side = 1;
    o->max_curl = 0;
    o->frame_interval = 0;
}

static int usage_err(const char *fmt, const char *a, const char *b)
{
    fputs("skein track: ", stderr);
    fprintf(stderr, fmt, a, b);
    fputs(" (skein track --help)\n", stderr);
    return SKEIN_EXIT_USAGE;
}

static int num(const char *opt, const char *v, double *out, int positive)
{
    char *end;
    double x;
    if (!v)
        return usage_err("%s needs a value%s", opt, "");
    errno = 0;
    x = strtod(v, &end);
    if (*end || end == v || !isfinite(x) || (positive && !(x > 0)) || (!positive && x < 0))
        return usage_err(positive ? "%s: expected a positive number, got '%s'"
                                  : "%s: expected a non-negative number, got '%s'", opt, v);
    *out = x;
    return 0;
}

/* Parses every option (the subcommand decides which matter). Returns 0 or the exit code. */
static int parse(int argc, char **argv, int first, track_opts *o)
{
    int i;
    for (i = first; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        double x;
        int rc = 0;
#define VAL(field, pos) do { rc = num(a, v, &x, pos); if (rc) return rc; o->field = x; i++; } while (0)
#define NUM(pos) do { rc = num(a, v, &x, pos); if (rc) return rc; i++; } while (0)
        if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            if (!v)
                return usage_err("%s needs a value%s", a, "");
            o->out = v;
            i++;
        } else if (!strcmp(a, "--radius")) {
            VAL(radius, 1);
            o->have_radius = 1;
        } else if (!strcmp(a, "--threshold")) {
            VAL(threshold, 0);
            o->have_threshold = 1;
        } else if (!strcmp(a, "--median"))
            o->median = 1;
        else if (!strcmp(a, "--3d"))
            o->is3d = 1;
        else if (!strcmp(a, "--channel")) {
            NUM(1);
            o->channel = (int)x - 1;
        } else if (!strcmp(a, "--pixel-size"))
            VAL(pixel_size, 1);
        else if (!strcmp(a, "--z-step"))
            VAL(z_step, 1);
        else if (!strcmp(a, "--frame-interval"))
            VAL(frame_interval, 1);
        else if (!strcmp(a, "--max-link")) {
            VAL(lp.max_link, 1);
            o->have_max_link = 1;
        } else if (!strcmp(a, "--gap-closing"))
            o->lp.gap_closing = 1;
        else if (!strcmp(a, "--max-gap-frames")) {
            NUM(1);
            o->lp.max_gap_frames = (int)x;
        } else if (!strcmp(a, "--max-gap-distance"))
            VAL(lp.max_gap_distance, 1);
        else if (!strcmp(a, "--splitting")) {
            VAL(lp.splitting_distance, 1);
            o->lp.splitting = 1;
        } else if (!strcmp(a, "--merging")) {
            VAL(lp.merging_distance, 1);
            o->lp.merging = 1;
        } else if (!strcmp(a, "--alt-factor"))
            VAL(lp.alt_factor, 1);
        else if (!strcmp(a, "--percentile")) {
            VAL(lp.percentile, 1);
            if (x > 1)
                return usage_err("%s: must be in (0, 1], got '%s'", a, v);
        } else if (!strcmp(a, "--min-spots")) {
            NUM(0);
            o->lp.min_spots = (int)x;
        } else if (!strcmp(a, "--min-frames")) {
            NUM(0);
            o->lp.min_frames = (int)x;
        } else if (!strcmp(a, "--linker")) {
            if (!v || (strcmp(v, "lap") && strcmp(v, "nn")))
                return usage_err("--linker: expected lap or nn, got '%s'%s", v ? v : "", "");
            o->linker_nn = !strcmp(v, "nn");
            i++;
        } else if (!strcmp(a, "--boundary")) {
            if (!v)
                return usage_err("%s needs a value%s", a, "");
            o->boundary = v;
            i++;
        } else if (!strcmp(a, "--posterior")) {
            char *end;
            if (!v)
                return usage_err("%s needs X,Y%s", a, "");
            o->post[0] = strtod(v, &end);
            if (*end != ',')
                return usage_err("--posterior: expected X,Y, got '%s'%s", v, "");
            o->post[1] = strtod(end + 1, &end);
            if (*end || !isfinite(o->post[0]) || !isfinite(o->post[1]))
                return usage_err("--posterior: expected X,Y, got '%s'%s", v, "");
            o->have_post = 1;
            i++;
        } else if (!strcmp(a, "--grid"))
            VAL(grid, 1);
        else if (!strcmp(a, "--interp-radius"))
            VAL(interp_radius, 1);
        else if (!strcmp(a, "--min-vectors")) {
            NUM(1);
            o->min_vectors = (long)x;
        } else if (!strcmp(a, "--window")) {
            VAL(window, 1);
        } else if (!strcmp(a, "--bins")) {
            NUM(1);
            o->bins = (int)x;
            if (o->bins < 1 || o->bins > SKEIN_TRACK_MAX_BINS)
                return usage_err("--bins: must be 1..SKEIN_TRACK_MAX_BINS, got '%s'%s", v, "");
        } else if (!strcmp(a, "--slab-side")) {
            if (!v || (strcmp(v, "1") && strcmp(v, "+1") && strcmp(v, "-1")))
                return usage_err("--slab-side: expected +1 or -1, got '%s'%s", v ? v : "", "");
            o->slab_side = !strcmp(v, "-1") ? -1 : 1;
            i++;
        } else if (!strcmp(a, "--max-curl"))
            VAL(max_curl, 0);
        else if (!strcmp(a, "-t") || !strcmp(a, "--threads")) {
            NUM(0);
            o->threads = (int)x;
            if (x > SKEIN_MAX_THREADS)
                return usage_err("%s: at most SKEIN_MAX_THREADS, got '%s'", a, v);
        }
        else if (a[0] == '-' && a[1])
            return usage_err("unknown option '%s'%s", a, "");
        else if (!o->input)
            o->input = a;
        else
            return usage_err("unexpected argument '%s'%s", a, "");
#undef VAL
#undef NUM
    }
    return 0;
}

/* ---- stages ------------------------------------------------------------------------- */

static int load_stack(const track_opts *o, skein_tool_stack *st)
{
    char err[1400];
    int rc = skein_tool_stack_read(o->input, o->channel, st, err, sizeof err);
    if (rc) {
        fprintf(stderr, "skein track: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    if (o->pixel_size > 0) {
        st->cal[0] = st->cal[1] = o->pixel_size;
        st->has_cal = 1;
    }
    if (o->z_step > 0)
        st->cal[2] = o->z_step;
    if (o->frame_interval > 0) {
        st->dt = o->frame_interval;
        st->has_dt = 1;
    }
    if (!st->has_dt)
        st->dt = 1.0;
    return 0;
}

static int detect_stack(const track_opts *o, const skein_tool_stack *st, skein_track_spot **out,
                        long *n_out)
{
    skein_track_detect_params p;
    skein_track_detect_ws *ws;
    long cap = 4096, n = 0;
    skein_track_spot *sp;
    float *plane = NULL;
    int t;
    skein_track_detect_params_default(&p);
    p.radius = o->radius;
    p.threshold = o->threshold;
    p.median = o->median;
    p.cal[0] = st->cal[0];
    p.cal[1] = st->cal[1];
    p.cal[2] = st->cal[2];
    ws = malloc(sizeof *ws);
    sp = malloc((size_t)cap * sizeof *sp);
    if (!o->is3d)
        plane = malloc((size_t)st->nx * st->ny * sizeof(float));
    if (!ws || !sp || (!o->is3d && !plane)) {
        fprintf(stderr, "skein track: out of memory for the detector workspace (%lu bytes)\n",
                (unsigned long)sizeof *ws);
        free(ws); free(sp); free(plane);
        return SKEIN_EXIT_RUNTIME;
    }
    for (t = 0; t < st->nt; t++) {
        long got;
        skein_status s;
        const float *img = o->is3d ? skein_tool_stack_plane(st, t, 0) : plane;
        if (!o->is3d)
            skein_tool_stack_maxproj(st, t, plane);
        for (;;) {
            s = skein_track_detect(&p, img, st->nx, st->ny, o->is3d ? st->nz : 1, t, n, ws, sp + n,
                                   cap - n, &got);
            if (s == SKEIN_ERR_LIMIT && got == cap - n) {
                cap *= 2;
                sp = realloc(sp, (size_t)cap * sizeof *sp);
                if (!sp) {
                    fprintf(stderr, "skein track: out of memory for spots\n");
                    free(ws); free(plane);
                    return SKEIN_EXIT_RUNTIME;
                }
                continue;
            }
            break;
        }
        if (s != SKEIN_OK) {
            fprintf(stderr, "skein track: detection failed at frame %d: %s (%s)\n", t,
                    skein_status_str(s), s == SKEIN_ERR_LIMIT ? "image or kernel larger than "
                    "SKEIN_TRACK_MAX_VOXELS / _LINE / _KERNEL, see skein info" : "check the input");
            free(ws); free(sp); free(plane);
            return s == SKEIN_ERR_LIMIT || s == SKEIN_ERR_NAN ? SKEIN_EXIT_USAGE : SKEIN_EXIT_RUNTIME;
        }
        n += got;
    }
    free(ws);
    free(plane);
    *out = sp;
    *n_out = n;
    return 0;
}

static int link_spots(const track_opts *o, const char *src, const skein_track_spot *s, long n,
                      skein_track_link **out, long *nl)
{
    skein_track_link_ws *ws = malloc(sizeof *ws);
    long cap = n > 0 ? 2 * n : 1;
    skein_track_link *l = malloc((size_t)cap * sizeof *l);
    skein_status st;
    if (!ws || !l) {
        fprintf(stderr, "skein track: out of memory for the linker workspace (%lu bytes)\n",
                (unsigned long)sizeof *ws);
        free(ws); free(l);
        return SKEIN_EXIT_RUNTIME;
    }
    if (o->linker_nn)
        st = skein_track_nn_link(&o->lp, s, n, ws, l, cap, nl);
    else
        st = skein_track_lap_link(&o->lp, s, n, ws, l, cap, nl);
    free(ws);
    if (st != SKEIN_OK) {
        fprintf(stderr, "skein track: %s: linking failed: %s%s\n", src, skein_status_str(st),
                st == SKEIN_ERR_LIMIT ? " (more spots, frames, candidates or a larger assignment "
                "component than this build allows: see skein info, SKEIN_TRACK_*)" :
                st == SKEIN_ERR_ARG ? " (duplicate spot ids or bad parameters)" : "");
        free(l);
        return st == SKEIN_ERR_ARG ? SKEIN_EXIT_USAGE : SKEIN_EXIT_RUNTIME;
    }
    *out = l;
    return 0;
}

static FILE *open_out(skein_tool_afile *af, const char *dir, const char *name)
{
    char path[1200];
    FILE *f;
    if (dir) {
        if (skein_tool_path_join(path, sizeof path, dir, name) != 0) {
            fprintf(stderr, "skein track: output path too long\n");
            return NULL;
        }
    } else
        snprintf(path, sizeof path, "%s", name);
    f = skein_tool_afile_open(af, path);
    if (!f)
        fprintf(stderr, "skein track: cannot write %s: %s\n", path, strerror(errno));
    return f;
}

static int commit(skein_tool_afile *af)
{
    if (skein_tool_afile_commit(af) != 0) {
        fprintf(stderr, "skein track: cannot write %s: %s\n", af->path, strerror(errno));
        return SKEIN_EXIT_RUNTIME;
    }
    return 0;
}

static void write_tracks_csv(FILE *f, const skein_track_spot *s, const skein_track_link *l,
                             long nl, double dt)
{
    long ntr = 0, k, t;
    for (k = 0; k < nl; k++)
        if (l[k].track + 1 > ntr)
            ntr = l[k].track + 1;
    fputs("track_id,n_links,first_frame,last_frame,mean_speed,net_displacement_x,net_displacement_y\n", f);
    for (t = 0; t < ntr; t++) {
        long nlk = 0, fa = -1, fb = -1, ia = -1, ib = -1;
        double sp = 0;
        for (k = 0; k < nl; k++) {
            const skein_track_spot *a, *b;
            if (l[k].track != t)
                continue;
            a = &s[l[k].source];
            b = &s[l[k].target];
            nlk++;
            sp += hypot(hypot(b->x - a->x, b->y - a->y), b->z - a->z) / ((b->frame - a->frame) * dt);
            if (fa < 0 || a->frame < fa) {
                fa = a->frame;
                ia = l[k].source;
            }
            if (fb < 0 || b->frame > fb) {
                fb = b->frame;
                ib = l[k].target;
            }
        }
        if (nlk)
            fprintf(f, "%ld,%ld,%ld,%ld,%.8g,%.8g,%.8g\n", t, nlk, fa, fb, sp / nlk,
                    s[ib].x - s[ia].x, s[ib].y - s[ia].y);
    }
}

/* The flow statistics: grid, bins, summary lines, field picture. */
static int flow_stage(const track_opts *o, const skein_track_vec *v, long nv, int has_z,
                      const float *proj, int nx, int ny, const double cal[3], FILE *summary,
                      const char *dir)
{
    double *bx = NULL, *by = NULL, *bz = NULL;
    long nb = 0, nn, k, i, j;
    double xmin, xmax, ymin, ymax, h, *gx, *gy, *gvx, *gvy, *rad, *scratch;
    long *cnt;
    int gnx, gny, rc = 0, have_frame = 0;
    skein_track_frame fr;
    skein_track_bins *bins = NULL;
    skein_tool_afile af;
    FILE *f;
    char err[1400];
    if (nv < 1) {
        fprintf(summary, "flow = none (no links)\n");
        return 0;
    }
    if (o->boundary) {
        rc = skein_tool_read_points(o->boundary, &bx, &by, &bz, &nb, err, sizeof err);
        if (rc) {
            fprintf(stderr, "skein track: %s\n", err);
            return SKEIN_EXIT_USAGE;
        }
        if (!o->have_post) {
            fprintf(stderr, "skein track: --boundary needs --posterior X,Y (which end is posterior)\n");
            rc = SKEIN_EXIT_USAGE;
            goto out;
        }
        {
            skein_track_ellipse e;
            skein_status s = skein_track_ellipse_fit(bx, by, nb, &e);
            if (s != SKEIN_OK) {
                fprintf(stderr, "skein track: %s: ellipse fit of the boundary failed: %s\n",
                        o->boundary, s == SKEIN_ERR_GEOMETRY ? "degenerate points (identical, "
                        "collinear or not an ellipse)" : s == SKEIN_ERR_ARG ? "fewer than 5 points"
                        : skein_status_str(s));
                rc = SKEIN_EXIT_USAGE;
                goto out;
            }
            if (skein_track_cell_frame(&e, o->post[0], o->post[1], &fr) != SKEIN_OK) {
                fprintf(stderr, "skein track: --posterior is at the ellipse centre\n");
                rc = SKEIN_EXIT_USAGE;
                goto out;
            }
            have_frame = 1;
        }
    }
    /* grid extent: the boundary's bounding box, else the vectors' */
    if (nb > 0) {
        xmin = xmax = bx[0];
        ymin = ymax = by[0];
        for (k = 1; k < nb; k++) {
            if (bx[k] < xmin) xmin = bx[k];
            if (bx[k] > xmax) xmax = bx[k];
            if (by[k] < ymin) ymin = by[k];
            if (by[k] > ymax) ymax = by[k];
        }
    } else {
        xmin = xmax = v[0].x;
        ymin = ymax = v[0].y;
        for (k = 1; k < nv; k++) {
            if (v[k].x < xmin) xmin = v[k].x;
            if (v[k].x > xmax) xmax = v[k].x;
            if (v[k].y < ymin) ymin = v[k].y;
            if (v[k].y > ymax) ymax = v[k].y;
        }
    }
    h = o->grid > 0 ? o->grid : o->interp_radius;
    gnx = (int)floor((xmax - xmin) / h) + 1;
    gny = (int)floor((ymax - ymin) / h) + 1;
    if ((double)gnx * gny > 4.0e6) {
        fprintf(stderr, "skein track: grid of %dx%d nodes is too large (use a larger --grid)\n", gnx, gny);
        rc = SKEIN_EXIT_USAGE;
        goto out;
    }
    nn = (long)gnx * gny;
    gx = malloc((size_t)nn * sizeof(double));
    gy = malloc((size_t)nn * sizeof(double));
    gvx = malloc((size_t)nn * sizeof(double));
    gvy = malloc((size_t)nn * sizeof(double));
    rad = malloc((size_t)nn * sizeof(double));
    cnt = malloc((size_t)nn * sizeof(long));
    scratch = malloc((size_t)nv * sizeof(double));
    bins = malloc(sizeof *bins);
    for (j = 0; j < gny; j++)
        for (i = 0; i < gnx; i++) {
            gx[j * gnx + i] = xmin + i * h;
            gy[j * gnx + i] = ymin + j * h;
        }
    {
        skein_status s = skein_track_grid_interp(v, nv, gx, gy, nn, o->interp_radius, o->min_vectors,
                                                 scratch, gvx, gvy, cnt, rad);
        if (s != SKEIN_OK) {
            fprintf(stderr, "skein track: grid interpolation failed: %s\n", skein_status_str(s));
            rc = SKEIN_EXIT_RUNTIME;
            goto out2;
        }
    }
    /* nodes outside the window carry no statistics; outside the cell, no field */
    if (have_frame)
        for (k = 0; k < nn; k++)
            if (!skein_track_frame_coords(&fr, gx[k], gy[k], 1.0, NULL, NULL))
                cnt[k] = 0;
    f = open_out(&af, dir, "grid.csv");
    if (!f) {
        rc = SKEIN_EXIT_RUNTIME;
        goto out2;
    }
    fputs("x,y,vx,vy,n_vectors,radius,in_window,s,t\n", f);
    for (k = 0; k < nn; k++) {
        double s = NAN, t = NAN;
        int in = have_frame ? skein_track_frame_coords(&fr, gx[k], gy[k], o->window, &s, &t) : 1;
        fprintf(f, "%.8g,%.8g,%.8g,%.8g,%ld,%.6g,%d,%.6g,%.6g\n", gx[k], gy[k], gvx[k], gvy[k],
                cnt[k], rad[k], in && cnt[k] > 0, s, t);
    }
    if ((rc = commit(&af)) != 0)
        goto out2;
    fprintf(summary, "grid_spacing = %.9g\ngrid_nodes = %dx%d\ninterp_radius = %.9g\nmin_vectors = %ld\n",
            h, gnx, gny, o->interp_radius, o->min_vectors);
    fprintf(summary, "n_vectors = %ld\n", nv);
    if (have_frame) {
        skein_status s = skein_track_flow_bins(&fr, gvx, gvy, cnt, gnx, gny, xmin, ymin, h, o->window,
                                               o->bins, o->slab_side, o->max_curl, bins);
        if (s != SKEIN_OK) {
            fprintf(stderr, "skein track: flow bins failed: %s\n", skein_status_str(s));
            rc = SKEIN_EXIT_RUNTIME;
            goto out2;
        }
        f = open_out(&af, dir, "bins.csv");
        if (!f) {
            rc = SKEIN_EXIT_RUNTIME;
            goto out2;
        }
        fputs("bin,s_lo,s_hi,n_nodes,v_long,v_trans,theta_deg\n", f);
        for (k = 0; k < bins->nbins; k++)
            fprintf(f, "%ld,%.6g,%.6g,%ld,%.8g,%.8g,%.6g\n", k, bins->s_lo[k], bins->s_hi[k],
                    bins->count[k], bins->v1[k], bins->v2[k], bins->theta[k]);
        if ((rc = commit(&af)) != 0)
            goto out2;
        fprintf(summary, "ellipse_centre = %.9g,%.9g\nellipse_semi_axes = %.9g,%.9g\n"
                         "ellipse_angle_deg = %.9g\nposterior = %.9g,%.9g\nlong_axis_to_posterior = %.9g,%.9g\n"
                         "window = %.9g\nbins = %d\nslab_side = %+d\n",
                fr.ell.cx, fr.ell.cy, fr.ell.a, fr.ell.b, fr.ell.angle * 180.0 / 3.14159265358979323846,
                o->post[0], o->post[1], fr.e1[0], fr.e1[1], o->window, o->bins, o->slab_side);
        fprintf(summary, "theta_deg = %.6g\nv_long_mean = %.9g\nv_trans_mean = %.9g\nspeed_mean = %.9g\n"
                         "handedness = %+d\nmax_curl = %.9g\nmax_curl_threshold = %.9g\nvortex = %d\n",
                bins->theta_all, bins->v1_all, bins->v2_all, bins->speed_all, bins->handedness,
                bins->max_curl, o->max_curl, bins->vortex);
        if (bins->vortex)
            fprintf(summary, "excluded = 1 (maximum curl above the threshold: a visible vortex)\n");
        if (has_z && bz) {
            /* 3D: one ellipse per z slice of the boundary; the largest is the equator; the
             * ellipsoid is constrained to axes along (e1, e2, z): its z semi-axis from a
             * parabola fit of slice area against z, else b (spheroid) when that is not concave. */
            double zs[256], area[256], sa = 0, sb = 0, sc = 0, ax = 0, ay = 0, az = 0;
            int nzs = 0, q, best = -1;
            for (k = 0; k < nb && nzs < 256; k++) {
                for (q = 0; q < nzs; q++)
                    if (zs[q] == bz[k])
                        break;
                if (q == nzs)
                    zs[nzs++] = bz[k];
            }
            for (q = 0; q < nzs; q++) {
                long m = 0;
                double *xs = malloc((size_t)nb * sizeof(double)), *ys = malloc((size_t)nb * sizeof(double));
                skein_track_ellipse e;
                for (k = 0; k < nb; k++)
                    if (bz[k] == zs[q]) {
                        xs[m] = bx[k];
                        ys[m] = by[k];
                        m++;
                    }
                area[q] = (m >= 5 && skein_track_ellipse_fit(xs, ys, m, &e) == SKEIN_OK) ? e.a * e.b : -1;
                if (area[q] > 0 && (best < 0 || area[q] > area[best]))
                    best = q;
                free(xs);
                free(ys);
            }
            if (nzs >= 3) {
                /* least squares area = c0 + c1 z + c2 z^2 */
                double S[5] = {0, 0, 0, 0, 0}, R[3] = {0, 0, 0}, M[9], det;
                int used = 0;
                for (q = 0; q < nzs; q++)
                    if (area[q] > 0) {
                        double z = zs[q], zp = 1;
                        int d;
                        for (d = 0; d < 5; d++) {
                            S[d] += zp;
                            if (d < 3)
                                R[d] += area[q] * zp;
                            zp *= z;
                        }
                        used++;
                    }
                M[0] = S[0]; M[1] = S[1]; M[2] = S[2]; M[3] = S[1]; M[4] = S[2]; M[5] = S[3];
                M[6] = S[2]; M[7] = S[3]; M[8] = S[4];
                det = M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) +
                      M[2] * (M[3] * M[7] - M[4] * M[6]);
                if (used >= 3 && fabs(det) > 0) {
                    double c2 = (M[0] * (M[4] * R[2] - R[1] * M[7]) - M[1] * (M[3] * R[2] - R[1] * M[6]) +
                                 R[0] * (M[3] * M[7] - M[4] * M[6])) / det;
                    double c1 = (M[0] * (R[1] * M[8] - M[5] * R[2]) - R[0] * (M[3] * M[8] - M[5] * M[6]) +
                                 M[2] * (M[3] * R[2] - R[1] * M[6])) / det;
                    double c0 = (R[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (R[1] * M[8] - M[5] * R[2]) +
                                 M[2] * (R[1] * M[7] - M[4] * R[2])) / det;
                    if (c2 < 0) {
                        double z0 = -c1 / (2 * c2), amax = c0 - c1 * c1 / (4 * c2);
                        fprintf(summary, "ellipsoid_centre_z = %.9g\nellipsoid_c = %.9g\n", z0,
                                sqrt(amax / -c2));
                    } else
                        fprintf(summary, "ellipsoid_c = %.9g (unconstrained fit not concave: c = b)\n", fr.ell.b);
                }
            }
            for (k = 0; k < nv; k++) {
                double v1 = v[k].vx * fr.e1[0] + v[k].vy * fr.e1[1];
                double v2 = v[k].vx * fr.e2[0] + v[k].vy * fr.e2[1];
                ax += fabs(v1);
                ay += fabs(v2);
                az += fabs(v[k].vz);
            }
            sa = ax + ay + az;
            if (sa > 0) {
                sb = ay / sa;
                sc = az / sa;
                fprintf(summary, "v3d_rel_x = %.6g\nv3d_rel_y = %.6g\nv3d_rel_z = %.6g\n", ax / sa, sb, sc);
            }
            fprintf(summary, "boundary_slices = %d\n", nzs);
        }
    } else
        fprintf(summary, "theta_deg = nan (no --boundary: no cell frame)\n");
    f = open_out(&af, dir, "field.svg");
    if (!f) {
        rc = SKEIN_EXIT_RUNTIME;
        goto out2;
    }
    skein_tool_svg_field(f, proj, nx, ny, cal, xmax + h, ymax + h, gx, gy, gvx, gvy, cnt, nn, h,
                         have_frame ? &fr : NULL, o->window);
    rc = commit(&af);
out2:
    free(gx); free(gy); free(gvx); free(gvy); free(rad); free(cnt); free(scratch);
out:
    free(bins);
    free(bx); free(by); free(bz);
    return rc;
}

static void summary_params(FILE *f, const track_opts *o, const char *what)
{
    fprintf(f, "# skein track %s summary\nsoftware = skein %d.%d.%d (preset %s)\n", what,
            SKEIN_VERSION_MAJOR, SKEIN_VERSION_MINOR, SKEIN_VERSION_PATCH, SKEIN_PRESET_NAME);
    fprintf(f, "input = %s\n", o->input);
    fprintf(f, "radius = %.9g\nthreshold = %.9g\nmedian = %d\nmode = %s\nchannel = %d\n", o->radius,
            o->threshold, o->median, o->is3d ? "3d" : "2d max projection", o->channel + 1);
    fprintf(f, "linker = %s\nmax_link = %.9g\ngap_closing = %d\nmax_gap_frames = %d\n"
               "max_gap_distance = %.9g\nsplitting = %d\nsplitting_distance = %.9g\nmerging = %d\n"
               "merging_distance = %.9g\nalt_factor = %.9g\npercentile = %.9g\nmin_spots = %d\n"
               "min_frames = %d\n",
            o->linker_nn ? "nn" : "lap", o->lp.max_link, o->lp.gap_closing, o->lp.max_gap_frames,
            o->lp.max_gap_distance, o->lp.splitting, o->lp.splitting_distance, o->lp.merging,
            o->lp.merging_distance, o->lp.alt_factor, o->lp.percentile, o->lp.min_spots,
            o->lp.min_frames);
}

static int run_detect(const track_opts *o)
{
    skein_tool_stack st;
    skein_track_spot *sp = NULL;
    long n = 0;
    skein_tool_afile af;
    FILE *f;
    int rc;
    if (!o->input || !o->have_radius || !o->have_threshold || !o->out)
        return usage_err("detect needs STACK --radius R --threshold Q -o spots.csv%s%s", "", "");
    if ((rc = load_stack(o, &st)) != 0)
        return rc;
    if (o->is3d && st.nz < 2)
        fprintf(stderr, "skein track: note: %s has one plane per frame; --3d runs 2D\n", o->input);
    rc = detect_stack(o, &st, &sp, &n);
    if (!rc) {
        f = open_out(&af, NULL, o->out);
        if (!f)
            rc = SKEIN_EXIT_RUNTIME;
        else {
            skein_tool_write_spots(f, sp, n);
            rc = commit(&af);
        }
    }
    if (!rc)
        fprintf(stderr, "skein track detect: %ld spots in %d frames -> %s\n", n, st.nt, o->out);
    free(sp);
    skein_tool_stack_free(&st);
    return rc;
}

static int has_suffix(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && !strcmp(s + a - b, suf);
}

static int run_link(const track_opts *o)
{
    skein_track_spot *sp = NULL;
    skein_track_link *l = NULL;
    long n = 0, nl = 0;
    char err[1400];
    int rc;
    skein_tool_afile af;
    FILE *f;
    if (!o->input || !o->out)
        return usage_err("link needs spots.csv -o links.csv%s%s", "", "");
    if (has_suffix(o->input, ".xml"))
        rc = skein_tool_read_trackmate_xml(o->input, &sp, &n, NULL, NULL, NULL, err, sizeof err);
    else
        rc = skein_tool_read_spots(o->input, &sp, &n, NULL, err, sizeof err);
    if (rc) {
        fprintf(stderr, "skein track: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    if (n == 0) {
        fprintf(stderr, "skein track: %s: no spots\n", o->input);
        free(sp);
        return SKEIN_EXIT_USAGE;
    }
    rc = link_spots(o, o->input, sp, n, &l, &nl);
    if (!rc) {
        f = open_out(&af, NULL, o->out);
        if (!f)
            rc = SKEIN_EXIT_RUNTIME;
        else {
            skein_tool_write_links(f, sp, l, nl, o->frame_interval > 0 ? o->frame_interval : 1.0);
            rc = commit(&af);
        }
    }
    if (!rc)
        fprintf(stderr, "skein track link: %ld spots, %ld links -> %s\n", n, nl, o->out);
    free(sp);
    free(l);
    return rc;
}

static int run_flow(const track_opts *o)
{
    skein_track_vec *v = NULL;
    long nv = 0;
    int has_z = 0, rc;
    char err[1400];
    skein_tool_afile af;
    FILE *f;
    double cal[3] = {1, 1, 1};
    if (!o->input || !o->out)
        return usage_err("flow needs links.csv -o DIR%s%s", "", "");
    rc = skein_tool_read_vectors(o->input, &v, &nv, &has_z, err, sizeof err);
    if (rc) {
        fprintf(stderr, "skein track: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    if (skein_tool_mkdirs(o->out) != 0) {
        fprintf(stderr, "skein track: cannot create %s: %s\n", o->out, strerror(errno));
        free(v);
        return SKEIN_EXIT_RUNTIME;
    }
    f = open_out(&af, o->out, "summary.txt");
    if (!f) {
        free(v);
        return SKEIN_EXIT_RUNTIME;
    }
    summary_params(f, o, "flow");
    rc = flow_stage(o, v, nv, has_z, NULL, 0, 0, cal, f, o->out);
    if (rc)
        skein_tool_afile_abort(&af);
    else
        rc = commit(&af);
    free(v);
    return rc;
}

static int run_all(const track_opts *o)
{
    skein_tool_stack st;
    skein_track_spot *sp = NULL;
    skein_track_link *l = NULL;
    skein_track_vec *v = NULL;
    long n = 0, nl = 0;
    int rc, t;
    skein_tool_afile af, sf;
    FILE *f, *summary = NULL;
    float *proj = NULL;
    track_opts oo = *o;
    if (!o->input || !o->have_radius || !o->have_threshold || !o->out)
        return usage_err("needs STACK --radius R --threshold Q -o DIR%s%s", "", "");
    if ((rc = load_stack(o, &st)) != 0)
        return rc;
    if (skein_tool_mkdirs(o->out) != 0) {
        fprintf(stderr, "skein track: cannot create %s: %s\n", o->out, strerror(errno));
        skein_tool_stack_free(&st);
        return SKEIN_EXIT_RUNTIME;
    }
    rc = detect_stack(&oo, &st, &sp, &n);
    if (rc)
        goto done;
    if (n == 0) {
        fprintf(stderr, "skein track: no spots detected in %s (lower --threshold?)\n", o->input);
        rc = SKEIN_EXIT_RUNTIME;
        goto done;
    }
    if ((rc = link_spots(&oo, o->input, sp, n, &l, &nl)) != 0)
        goto done;
    /* projection (max over z and over time) for pictures */
    proj = malloc((size_t)st.nx * st.ny * sizeof(float));
    {
        float *tmp = malloc((size_t)st.nx * st.ny * sizeof(float));
        size_t i;
        skein_tool_stack_maxproj(&st, 0, proj);
        for (t = 1; t < st.nt; t++) {
            skein_tool_stack_maxproj(&st, t, tmp);
            for (i = 0; i < (size_t)st.nx * st.ny; i++)
                if (tmp[i] > proj[i])
                    proj[i] = tmp[i];
        }
        free(tmp);
    }
    if (!(f = open_out(&af, o->out, "spots.csv"))) { rc = SKEIN_EXIT_RUNTIME; goto done; }
    skein_tool_write_spots(f, sp, n);
    if ((rc = commit(&af))) goto done;
    if (!(f = open_out(&af, o->out, "links.csv"))) { rc = SKEIN_EXIT_RUNTIME; goto done; }
    skein_tool_write_links(f, sp, l, nl, st.dt);
    if ((rc = commit(&af))) goto done;
    if (!(f = open_out(&af, o->out, "tracks.csv"))) { rc = SKEIN_EXIT_RUNTIME; goto done; }
    write_tracks_csv(f, sp, l, nl, st.dt);
    if ((rc = commit(&af))) goto done;
    if (!(f = open_out(&af, o->out, "tracks.xml"))) { rc = SKEIN_EXIT_RUNTIME; goto done; }
    {
        const char *base = strrchr(o->input, '/');
        skein_tool_write_trackmate_xml(f, sp, n, l, nl, st.dt, st.unit, base ? base + 1 : o->input,
                                       st.nx, st.ny, st.nz, st.nt, st.cal, o->radius, o->threshold,
                                       o->median, oo.linker_nn ? NULL : &oo.lp);
    }
    if ((rc = commit(&af))) goto done;
    if (!(f = open_out(&af, o->out, "projection.png"))) { rc = SKEIN_EXIT_RUNTIME; goto done; }
    skein_tool_png_write(f, proj, st.nx, st.ny);
    if ((rc = commit(&af))) goto done;
    if (!(f = open_out(&af, o->out, "tracks.svg"))) { rc = SKEIN_EXIT_RUNTIME; goto done; }
    skein_tool_svg_tracks(f, proj, st.nx, st.ny, st.cal, sp, l, nl);
    if ((rc = commit(&af))) goto done;
    if (!(summary = open_out(&sf, o->out, "summary.txt"))) { rc = SKEIN_EXIT_RUNTIME; goto done; }
    summary_params(summary, &oo, "pipeline");
    fprintf(summary, "image = %dx%dx%d, %d frames, %d-bit%s, %s endian\n", st.nx, st.ny, st.nz, st.nt,
            st.bits, st.sample_float ? " float" : "", st.big_endian ? "big" : "little");
    fprintf(summary, "pixel_size = %.9g,%.9g,%.9g %s (%s)\nframe_interval = %.9g s (%s)\n", st.cal[0],
            st.cal[1], st.cal[2], st.unit, o->pixel_size > 0 ? "command line" : st.has_cal ? "file" : "default",
            st.dt, o->frame_interval > 0 ? "command line" : st.has_dt ? "file" : "default 1");
    fprintf(summary, "spots = %ld\nlinks = %ld\n", n, nl);
    {
        long hx[10], hy[10];
        int b;
        if (skein_track_subpixel_histogram(sp, n, st.cal, 10, hx, hy) == SKEIN_OK) {
            fputs("subpixel_histogram_x =", summary);
            for (b = 0; b < 10; b++)
                fprintf(summary, " %ld", hx[b]);
            fputs("\nsubpixel_histogram_y =", summary);
            for (b = 0; b < 10; b++)
                fprintf(summary, " %ld", hy[b]);
            fputc('\n', summary);
        }
    }
    v = malloc((size_t)(nl > 0 ? nl : 1) * sizeof *v);
    if (skein_track_velocities(sp, n, l, nl, st.dt, v) != SKEIN_OK) {
        fprintf(stderr, "skein track: velocities failed\n");
        rc = SKEIN_EXIT_RUNTIME;
        skein_tool_afile_abort(&sf);
        goto done;
    }
    rc = flow_stage(&oo, v, nl, o->is3d && st.nz > 1, proj, st.nx, st.ny, st.cal, summary, o->out);
    if (rc)
        skein_tool_afile_abort(&sf);
    else
        rc = commit(&sf);
    if (!rc)
        fprintf(stderr, "skein track: %ld spots, %ld links, %d frames -> %s/\n", n, nl, st.nt, o->out);
done:
    free(v);
    free(proj);
    free(sp);
    free(l);
    skein_tool_stack_free(&st);
    return rc;
}

int skein_cmd_track(int argc, char **argv)
{
    track_opts o;
    int rc, first = 1, mode = 0; /* 0 all, 1 detect, 2 link, 3 flow */
    opts_default(&o);
    if (argc < 2)
        return usage_err("needs a subcommand (detect, link, flow) or a STACK%s%s", "", "");
    if (!strcmp(argv[1], "detect"))
        mode = 1;
    else if (!strcmp(argv[1], "link"))
        mode = 2;
    else if (!strcmp(argv[1], "flow"))
        mode = 3;
    if (mode)
        first = 2;
    rc = parse(argc, argv, first, &o);
    if (rc)
        return rc;
    /* results never depend on the thread count (the detector splits over image lines) */
    if (skein_port_set_threads(o.threads) != SKEIN_OK)
        skein_port_set_threads(1);
    if (mode == 1)
        return run_detect(&o);
    if (mode == 2)
        return run_link(&o);
    if (mode == 3)
        return run_flow(&o);
    return run_all(&o);
}
