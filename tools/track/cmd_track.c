/* `skein track detect|link|flow|STACK`: the experimental pipeline (tracking.md). */
#define _XOPEN_SOURCE 700 /* realpath */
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
#include "track_cmd.h"
#include "trackmate_xml.h"

typedef skein_tool_track_opts track_opts;

#define usage_err skein_tool_track_usage

/* Spots with the host-side columns of spots.csv. */
typedef struct spot_table {
    skein_track_spot *s;
    double *inten; /* mean intensity within the radius (NULL when read from a file) */
    long *track;   /* track of each spot, -1 none (NULL before linking) */
    long n;
} spot_table;

static void spots_free(spot_table *t)
{
    free(t->s);
    free(t->inten);
    free(t->track);
    memset(t, 0, sizeof *t);
}

/* The frame interval and its source, fixed once per run. */
typedef struct timing {
    double dt;
    char src[200];
} timing;

/* ---- output helpers ---------------------------------------------------------------------- */

FILE *skein_tool_track_open(skein_tool_afile *af, const char *dir, const char *name)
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

int skein_tool_track_commit(skein_tool_afile *af)
{
    if (skein_tool_afile_commit(af) != 0) {
        fprintf(stderr, "skein track: cannot write %s: %s\n", af->path, strerror(errno));
        return SKEIN_EXIT_RUNTIME;
    }
    return 0;
}

#define open_out skein_tool_track_open
#define commit skein_tool_track_commit

/* ---- input ---------------------------------------------------------------------------- */

static int load_stack(const track_opts *o, skein_tool_stack *st, timing *tm)
{
    char err[1400];
    int rc = skein_tool_stack_read(o->input, o->channel, st, err, sizeof err);
    if (rc) {
        fprintf(stderr, "skein track: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    if (o->is3d && st->nz > 1 && (double)st->nx * st->ny * st->nz > SKEIN_TRACK_MAX_VOXELS) {
        fprintf(stderr, "skein track: %s: a %dx%dx%d frame exceeds SKEIN_TRACK_MAX_VOXELS = %ld of "
                "this build (3D detection; see skein info)\n", o->input, st->nx, st->ny, st->nz,
                (long)SKEIN_TRACK_MAX_VOXELS);
        skein_tool_stack_free(st);
        return SKEIN_EXIT_USAGE;
    }
    if (o->pixel_size > 0) {
        st->cal[0] = st->cal[1] = o->pixel_size;
        st->has_cal = 1;
    }
    if (o->z_step > 0)
        st->cal[2] = o->z_step;
    if (o->frame_interval > 0)
        snprintf(tm->src, sizeof tm->src, "command line");
    else if (st->has_dt)
        snprintf(tm->src, sizeof tm->src, "%.180s", o->input);
    else {
        snprintf(tm->src, sizeof tm->src, "default 1 s: none in the file or command line");
        fprintf(stderr, "skein track: warning: %s states no frame interval: speeds assume 1 s "
                "(give --frame-interval)\n", o->input);
    }
    tm->dt = o->frame_interval > 0 ? o->frame_interval : st->has_dt ? st->dt : 1.0;
    st->dt = tm->dt;
    return 0;
}

/* The frame interval of a stage reading a file: the command line, else what the file
 * states, else 1 s with a warning; a command line differing from the file is reported. */
static void resolve_timing(const track_opts *o, const skein_tool_timing *ft, const char *file,
                           timing *tm)
{
    if (o->frame_interval > 0) {
        tm->dt = o->frame_interval;
        snprintf(tm->src, sizeof tm->src, "command line");
        if (ft->dt > 0 && fabs(ft->dt - tm->dt) > 1e-9 * tm->dt)
            fprintf(stderr, "skein track: note: --frame-interval %g s overrides the %g s of %s\n",
                    tm->dt, ft->dt, ft->source);
    } else if (ft->dt > 0) {
        tm->dt = ft->dt;
        snprintf(tm->src, sizeof tm->src, "%s", ft->source);
    } else {
        tm->dt = 1.0;
        snprintf(tm->src, sizeof tm->src, "default 1 s: none in %.120s or the command line", file);
        fprintf(stderr, "skein track: warning: %s states no frame interval (no frame_interval "
                "header, POSITION_T column or timeinterval): speeds assume 1 s (give "
                "--frame-interval)\n", file);
    }
}

/* ---- detection -------------------------------------------------------------------------- */

/* Mean of the voxels whose centres lie within the radius of the spot (TrackMate's
 * MEAN_INTENSITY over the spot's sphere or disk). */
static double mean_intensity(const float *img, int nx, int ny, int nz, const double cal[3],
                             const skein_track_spot *s, double radius)
{
    double c[3], r[3], sum = 0;
    long cnt = 0;
    int x, y, z, lo[3], hi[3], d, n[3];
    n[0] = nx;
    n[1] = ny;
    n[2] = nz;
    c[0] = s->x / cal[0];
    c[1] = s->y / cal[1];
    c[2] = nz > 1 ? s->z / cal[2] : 0;
    for (d = 0; d < 3; d++) {
        r[d] = d < 2 || nz > 1 ? radius / cal[d] : 0.5;
        lo[d] = (int)fmax(0, ceil(c[d] - r[d]));
        hi[d] = (int)fmin(n[d] - 1, floor(c[d] + r[d]));
    }
    for (z = lo[2]; z <= hi[2]; z++)
        for (y = lo[1]; y <= hi[1]; y++)
            for (x = lo[0]; x <= hi[0]; x++) {
                double dx = (x - c[0]) / r[0], dy = (y - c[1]) / r[1];
                double dz = nz > 1 ? (z - c[2]) / r[2] : 0;
                if (dx * dx + dy * dy + dz * dz <= 1.0) {
                    sum += img[((size_t)z * ny + y) * nx + x];
                    cnt++;
                }
            }
    return cnt ? sum / cnt : NAN;
}

/* Grows the table to cap spots; 0 or -1. */
static int spots_reserve(spot_table *t, long cap)
{
    skein_track_spot *s = realloc(t->s, (size_t)cap * sizeof *s);
    double *in;
    if (!s)
        return -1;
    t->s = s;
    in = realloc(t->inten, (size_t)cap * sizeof *in);
    if (!in)
        return -1;
    t->inten = in;
    return 0;
}

/* One frame: detection (growing the table when a frame has more spots than it holds).
 * 0 or the exit code, with a message. */
static int detect_frame(const skein_track_detect_params *p, const float *img, const char *input,
                        const skein_tool_stack *st, int nz, int t, skein_track_detect_ws *ws,
                        spot_table *tab, long *cap)
{
    long got, k;
    skein_status s;
    for (;;) {
        s = skein_track_detect(p, img, st->nx, st->ny, nz, t, tab->n, ws, tab->s + tab->n,
                               *cap - tab->n, &got);
        if (s != SKEIN_ERR_LIMIT || got != *cap - tab->n)
            break;
        if (spots_reserve(tab, 2 * *cap)) {
            fprintf(stderr, "skein track: out of memory for %ld spots\n", 2 * *cap);
            return SKEIN_EXIT_RUNTIME;
        }
        *cap *= 2;
    }
    if (s != SKEIN_OK) {
        fprintf(stderr, "skein track: %s: detection failed at frame %d: %s (%s)\n", input, t,
                skein_status_str(s), s == SKEIN_ERR_LIMIT ? "the Gaussian kernel of this radius "
                "exceeds SKEIN_TRACK_MAX_KERNEL, see skein info" : "check the input");
        return s == SKEIN_ERR_LIMIT || s == SKEIN_ERR_NAN || s == SKEIN_ERR_ARG ? SKEIN_EXIT_USAGE
                                                                               : SKEIN_EXIT_RUNTIME;
    }
    for (k = tab->n; k < tab->n + got; k++)
        tab->inten[k] = mean_intensity(img, st->nx, st->ny, nz, st->cal, &tab->s[k], p->radius);
    tab->n += got;
    return 0;
}

static int detect_stack(const track_opts *o, const skein_tool_stack *st, spot_table *tab)
{
    skein_track_detect_params p;
    skein_track_detect_ws *ws = malloc(sizeof *ws);
    long cap = 4096;
    float *plane = NULL;
    int t, nz = o->is3d ? st->nz : 1, rc = 0;
    skein_track_detect_params_default(&p);
    p.radius = o->radius;
    p.threshold = o->threshold;
    p.median = o->median;
    memcpy(p.cal, st->cal, sizeof p.cal);
    memset(tab, 0, sizeof *tab);
    if (!o->is3d)
        plane = malloc((size_t)st->nx * st->ny * sizeof(float));
    if (!ws || spots_reserve(tab, cap) || (!o->is3d && !plane)) {
        fprintf(stderr, "skein track: out of memory for the detector workspace (%lu bytes)\n",
                (unsigned long)sizeof *ws);
        free(ws); free(plane); spots_free(tab);
        return SKEIN_EXIT_RUNTIME;
    }
    for (t = 0; t < st->nt && !rc; t++) {
        const float *img = o->is3d ? skein_tool_stack_plane(st, t, 0) : plane;
        if (!o->is3d)
            skein_tool_stack_maxproj(st, t, plane);
        rc = detect_frame(&p, img, o->input, st, nz, t, ws, tab, &cap);
    }
    free(ws);
    free(plane);
    if (rc)
        spots_free(tab);
    return rc;
}

/* ---- provenance lines ("key = value"), carried from spots.csv to links.csv to summary -- */

static void meta_detect(char *m, size_t n, const track_opts *o, const skein_tool_stack *st,
                        const timing *tm)
{
    snprintf(m, n, "software = skein %d.%d.%d (preset %s)\ninput = %s\n"
                   "detector = DoG radius %.9g threshold %.9g median %d subpixel 1 mode %s channel %d\n"
                   "pixel_size = %.9g,%.9g,%.9g %s (%s)\nframe_interval = %.9g s (%s)\n",
             SKEIN_VERSION_MAJOR, SKEIN_VERSION_MINOR, SKEIN_VERSION_PATCH, SKEIN_PRESET_NAME,
             o->input, o->radius, o->threshold, o->median, o->is3d && st->nz > 1 ? "3d" : "2d-max-projection",
             o->channel + 1, st->cal[0], st->cal[1], st->cal[2], st->unit,
             o->pixel_size > 0 ? "command line" : st->has_cal ? "file" : "default: uncalibrated",
             tm->dt, tm->src);
}

/* The link settings actually used, as one line. */
static void link_line(char *m, size_t n, const track_opts *o)
{
    const skein_track_link_params *p = &o->lp;
    snprintf(m, n, "linker = %s max_link %.9g (%s) gap_closing %d max_gap_frames %d "
                   "max_gap_distance %.9g splitting %d %.9g merging %d %.9g alt_factor %.9g "
                   "percentile %.9g min_spots %d min_frames %d\n",
             o->linker_nn ? "nn" : "lap", p->max_link, o->have_max_link ? "given" : "default",
             p->gap_closing, p->max_gap_frames, p->max_gap_distance, p->splitting,
             p->splitting_distance, p->merging, p->merging_distance, p->alt_factor, p->percentile,
             p->min_spots, p->min_frames);
}

/* in's lines but frame_interval and linker, then the ones of this stage. */
static void meta_link(char *m, size_t n, const char *in, const track_opts *o, const timing *tm)
{
    const char *p = in;
    size_t len = 0;
    m[0] = 0;
    while (p && *p) {
        const char *e = strchr(p, '\n');
        size_t k = e ? (size_t)(e - p) + 1 : strlen(p);
        if (strncmp(p, "frame_interval = ", 17) && strncmp(p, "linker = ", 9) && len + k < n) {
            memcpy(m + len, p, k);
            len += k;
            m[len] = 0;
        }
        p += k;
    }
    snprintf(m + len, n - len, "frame_interval = %.9g s (%s)\n", tm->dt, tm->src);
    len = strlen(m);
    link_line(m + len, n - len, o);
}

/* ---- linking ------------------------------------------------------------------------------ */

static int cmp_spot_frame_x(const void *a, const void *b)
{
    const skein_track_spot *p = a, *q = b;
    if (p->frame != q->frame)
        return p->frame < q->frame ? -1 : 1;
    return p->x < q->x ? -1 : p->x > q->x;
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Median distance from a spot to its nearest neighbour in the same frame (a sweep along x
 * of the spots sorted by frame and x); 0 if no frame has two spots. */
static double median_spacing(const skein_track_spot *s, long n)
{
    skein_track_spot *c = malloc((size_t)n * sizeof *c);
    double *d = malloc((size_t)n * sizeof *d), med = 0;
    long i, j, m = 0;
    if (!c || !d) {
        free(c);
        free(d);
        return 0;
    }
    memcpy(c, s, (size_t)n * sizeof *c);
    qsort(c, (size_t)n, sizeof *c, cmp_spot_frame_x);
    for (i = 0; i < n; i++) {
        double best = INFINITY;
        for (j = i - 1; j >= 0 && c[j].frame == c[i].frame && c[i].x - c[j].x < best; j--)
            best = fmin(best, hypot(hypot(c[i].x - c[j].x, c[i].y - c[j].y), c[i].z - c[j].z));
        for (j = i + 1; j < n && c[j].frame == c[i].frame && c[j].x - c[i].x < best; j++)
            best = fmin(best, hypot(hypot(c[i].x - c[j].x, c[i].y - c[j].y), c[i].z - c[j].z));
        if (isfinite(best))
            d[m++] = best;
    }
    if (m) {
        qsort(d, (size_t)m, sizeof *d, cmpd);
        med = d[m / 2];
    }
    free(c);
    free(d);
    return med;
}

/* No --max-link, or one reaching past the typical neighbour: candidates become ambiguous. */
static void link_warnings(const track_opts *o, const skein_track_spot *s, long n)
{
    double sp = median_spacing(s, n);
    if (!o->have_max_link)
        fprintf(stderr, "skein track: warning: no --max-link given: using %g (TrackMate's default, "
                "in the spots' physical units; the median spot spacing is %.3g)\n",
                o->lp.max_link, sp);
    if (sp > 0 && o->lp.max_link > sp)
        fprintf(stderr, "skein track: warning: max link %g exceeds the median nearest-neighbour "
                "spacing %.3g of the spots in a frame: expect false links (give a --max-link "
                "a little above the largest frame-to-frame displacement)\n", o->lp.max_link, sp);
}

/* The counts the linker's workspace is sized for, checked first so the message names the
 * limit that is exceeded. 0 or exit 2. */
static int link_limits(const char *src, const spot_table *t)
{
    long k, maxf = 0;
    for (k = 0; k < t->n; k++)
        if (t->s[k].frame > maxf)
            maxf = t->s[k].frame;
    if (t->n > SKEIN_TRACK_MAX_SPOTS) {
        fprintf(stderr, "skein track: %s: %ld spots exceed SKEIN_TRACK_MAX_SPOTS = %ld of this "
                "build (see skein info; link fewer frames at a time or rebuild)\n", src, t->n,
                (long)SKEIN_TRACK_MAX_SPOTS);
        return SKEIN_EXIT_USAGE;
    }
    if (maxf >= SKEIN_TRACK_MAX_FRAMES) {
        fprintf(stderr, "skein track: %s: frame %ld exceeds SKEIN_TRACK_MAX_FRAMES = %ld of this "
                "build (frames 0..%ld; see skein info)\n", src, maxf, (long)SKEIN_TRACK_MAX_FRAMES,
                (long)SKEIN_TRACK_MAX_FRAMES - 1);
        return SKEIN_EXIT_USAGE;
    }
    return 0;
}

static int link_spots(const track_opts *o, const char *src, spot_table *t, skein_track_link **out,
                      long *nl)
{
    skein_track_link_ws *ws = malloc(sizeof *ws);
    long cap = t->n > 0 ? 2 * t->n : 1, k;
    skein_track_link *l = malloc((size_t)cap * sizeof *l);
    skein_status st;
    t->track = malloc((size_t)(t->n > 0 ? t->n : 1) * sizeof(long));
    if (!ws || !l || !t->track) {
        fprintf(stderr, "skein track: out of memory for the linker workspace (%lu bytes)\n",
                (unsigned long)sizeof *ws);
        free(ws); free(l);
        return SKEIN_EXIT_RUNTIME;
    }
    if (link_limits(src, t)) {
        free(ws);
        free(l);
        return SKEIN_EXIT_USAGE;
    }
    link_warnings(o, t->s, t->n);
    if (o->linker_nn)
        st = skein_track_nn_link(&o->lp, t->s, t->n, ws, l, cap, nl);
    else
        st = skein_track_lap_link(&o->lp, t->s, t->n, ws, l, cap, nl);
    free(ws);
    if (st != SKEIN_OK) {
        fprintf(stderr, "skein track: %s: linking failed: %s%s\n", src, skein_status_str(st),
                st == SKEIN_ERR_LIMIT ? " (more candidate pairs than SKEIN_TRACK_MAX_CANDIDATES, "
                "or an assignment component above SKEIN_TRACK_LAP_MAX_ROWS / _COLS / _CELLS of this "
                "build: a smaller --max-link or gap distance shrinks both; see skein info)" :
                st == SKEIN_ERR_ARG ? " (duplicate spot ids or bad parameters)" : "");
        free(l);
        return st == SKEIN_ERR_ARG || st == SKEIN_ERR_LIMIT ? SKEIN_EXIT_USAGE : SKEIN_EXIT_RUNTIME;
    }
    for (k = 0; k < t->n; k++)
        t->track[k] = -1;
    for (k = 0; k < *nl; k++)
        t->track[l[k].source] = t->track[l[k].target] = l[k].track;
    *out = l;
    return 0;
}

static int write_spots_file(const char *dir, const char *name, const spot_table *t, double dt,
                            double radius, const char *meta)
{
    skein_tool_afile af;
    skein_tool_spot_cols c;
    FILE *f = open_out(&af, dir, name);
    if (!f)
        return SKEIN_EXIT_RUNTIME;
    c.dt = dt;
    c.radius = radius;
    c.intensity = t->inten;
    c.track = t->track;
    skein_tool_write_spots(f, t->s, t->n, &c, meta);
    return commit(&af);
}

static int write_links_file(const char *dir, const char *name, const spot_table *t,
                            const skein_track_link *l, long nl, double dt, const char *meta)
{
    skein_tool_afile af;
    FILE *f = open_out(&af, dir, name);
    if (!f)
        return SKEIN_EXIT_RUNTIME;
    skein_tool_write_links(f, t->s, l, nl, dt, meta);
    return commit(&af);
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

/* ---- subcommands -------------------------------------------------------------------------- */

static int run_detect(const track_opts *o)
{
    skein_tool_stack st;
    spot_table tab;
    timing tm;
    char meta[4096];
    int rc;
    if (!o->input || !o->have_radius || !o->have_threshold || !o->out)
        return usage_err("detect needs STACK --radius R --threshold Q -o spots.csv%s%s", "", "");
    if ((rc = load_stack(o, &st, &tm)) != 0)
        return rc;
    if (o->is3d && st.nz < 2)
        fprintf(stderr, "skein track: note: %s has one plane per frame; --3d runs 2D\n", o->input);
    rc = detect_stack(o, &st, &tab);
    if (!rc) {
        meta_detect(meta, sizeof meta, o, &st, &tm);
        rc = write_spots_file(NULL, o->out, &tab, tm.dt, o->radius, meta);
    }
    if (!rc)
        fprintf(stderr, "skein track detect: %ld spots in %d frames (frame interval %g s) -> %s\n",
                tab.n, st.nt, tm.dt, o->out);
    spots_free(&tab);
    skein_tool_stack_free(&st);
    return rc;
}

static int has_suffix(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && !strcmp(s + a - b, suf);
}

/* Spots of a CSV or a TrackMate XML, with the time they state. */
static int read_spot_file(const char *path, spot_table *t, skein_tool_timing *ft)
{
    char err[1400];
    int rc;
    memset(t, 0, sizeof *t);
    memset(ft, 0, sizeof *ft);
    if (has_suffix(path, ".xml")) {
        skein_tool_tm_info info;
        rc = skein_tool_read_trackmate_xml(path, &t->s, &t->n, NULL, NULL, NULL, &info, err, sizeof err);
        if (!rc) {
            ft->dt = info.dt;
            snprintf(ft->source, sizeof ft->source, "%.130s timeinterval", path);
            snprintf(ft->meta, sizeof ft->meta, "input = %s\npixel_size = %.9g,%.9g,%.9g %s (%s "
                     "ImageData)\n", path, info.cal[0], info.cal[1], info.cal[2],
                     info.unit[0] ? info.unit : "pixel", path);
            if (info.n_invisible)
                fprintf(stderr, "skein track: note: %s: %ld invisible spots (VISIBILITY=\"0\") "
                        "dropped\n", path, info.n_invisible);
        }
    } else
        rc = skein_tool_read_spots(path, &t->s, &t->n, NULL, ft, err, sizeof err);
    if (rc) {
        fprintf(stderr, "skein track: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    if (t->n == 0) {
        fprintf(stderr, "skein track: %s: no spots\n", path);
        spots_free(t);
        return SKEIN_EXIT_USAGE;
    }
    return 0;
}

static int run_link(const track_opts *o)
{
    spot_table tab;
    skein_track_link *l = NULL;
    skein_tool_timing ft;
    timing tm;
    long nl = 0;
    int rc;
    char meta[4096];
    if (!o->input || !o->out)
        return usage_err("link needs spots.csv -o links.csv%s%s", "", "");
    if ((rc = read_spot_file(o->input, &tab, &ft)) != 0)
        return rc;
    resolve_timing(o, &ft, o->input, &tm);
    rc = link_spots(o, o->input, &tab, &l, &nl);
    if (!rc) {
        meta_link(meta, sizeof meta, ft.meta, o, &tm);
        rc = write_links_file(NULL, o->out, &tab, l, nl, tm.dt, meta);
    }
    if (!rc)
        fprintf(stderr, "skein track link: %ld spots, %ld links (frame interval %g s, %s) -> %s\n",
                tab.n, nl, tm.dt, tm.src, o->out);
    spots_free(&tab);
    free(l);
    return rc;
}

/* The flow stage into an open summary.txt, committed on success, dropped on failure. */
static int flow_into_summary(const track_opts *o, const skein_track_vec *v, long nv, int has_z,
                             const skein_tool_track_picture *pic, FILE *summary,
                             skein_tool_afile *af)
{
    int rc = skein_tool_track_flow(o, v, nv, has_z, pic, summary, o->out);
    if (rc)
        skein_tool_afile_abort(af);
    else
        rc = commit(af);
    return rc;
}

static int run_flow(const track_opts *o)
{
    skein_track_vec *v = NULL;
    skein_tool_timing ft;
    skein_tool_track_picture pic;
    char unit_line[200], pic_unit[32];
    long nv = 0, k;
    int has_z = 0, rc;
    char err[1400];
    skein_tool_afile af;
    FILE *f;
    if (!o->input || !o->out)
        return usage_err("flow needs links.csv -o DIR%s%s", "", "");
    if (skein_tool_read_vectors(o->input, &v, &nv, &has_z, &ft, err, sizeof err)) {
        fprintf(stderr, "skein track: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    if (o->frame_interval > 0 && ft.dt > 0 && fabs(o->frame_interval - ft.dt) > 1e-9 * ft.dt) {
        /* the links were made with another interval: rescale their velocities */
        fprintf(stderr, "skein track: note: velocities of %s rescaled from its %g s to "
                "--frame-interval %g s\n", o->input, ft.dt, o->frame_interval);
        for (k = 0; k < nv; k++) {
            v[k].vx *= ft.dt / o->frame_interval;
            v[k].vy *= ft.dt / o->frame_interval;
            v[k].vz *= ft.dt / o->frame_interval;
        }
    } else if (ft.dt <= 0 && o->frame_interval <= 0)
        fprintf(stderr, "skein track: note: %s states no frame interval: its velocities are used "
                "as they are\n", o->input);
    if (skein_tool_mkdirs(o->out) != 0) {
        fprintf(stderr, "skein track: cannot create %s: %s\n", o->out, strerror(errno));
        free(v);
        return SKEIN_EXIT_RUNTIME;
    }
    if (!(f = open_out(&af, o->out, "summary.txt"))) {
        free(v);
        return SKEIN_EXIT_RUNTIME;
    }
    fprintf(f, "# skein track flow summary\nsoftware = skein %d.%d.%d (preset %s)\nlinks_input = %s\n",
            SKEIN_VERSION_MAJOR, SKEIN_VERSION_MINOR, SKEIN_VERSION_PATCH, SKEIN_PRESET_NAME, o->input);
    if (o->frame_interval > 0)
        fprintf(f, "frame_interval = %.9g s (command line%s)\n", o->frame_interval,
                ft.dt > 0 ? "; velocities rescaled from the links' interval"
                          : "; the links state none: their velocities are used as given");
    {
        /* the detector and linker settings that made the links, as their header records them */
        char line[1200];
        static const char *keys[] = {"input", "detector", "pixel_size", "frame_interval", "linker"};
        size_t q;
        for (q = 0; q < sizeof keys / sizeof keys[0]; q++)
            if ((q != 3 || o->frame_interval <= 0) &&
                skein_tool_meta_get(ft.meta, keys[q], line, sizeof line))
                fprintf(f, "%s%s = %s\n", q == 0 ? "spots_" : "", keys[q], line);
    }
    memset(&pic, 0, sizeof pic);
    pic.cal[0] = pic.cal[1] = pic.cal[2] = 1;
    /* the length unit the detector recorded ("pixel_size = X,Y,Z UNIT (source)") */
    if (!skein_tool_meta_get(ft.meta, "pixel_size", unit_line, sizeof unit_line) ||
        sscanf(unit_line, "%*s %31s", pic_unit) != 1)
        snprintf(pic_unit, sizeof pic_unit, "um");
    pic.unit = pic_unit;
    rc = flow_into_summary(o, v, nv, has_z, &pic, f, &af);
    free(v);
    return rc;
}

/* ---- the whole pipeline --------------------------------------------------------------- */

static void summary_params(FILE *f, const track_opts *o, const char *meta)
{
    fprintf(f, "# skein track pipeline summary\n");
    fprintf(f, "%s", meta);
    fprintf(f, "radius = %.9g\nthreshold = %.9g\nmedian = %d\nmode = %s\nchannel = %d\n", o->radius,
            o->threshold, o->median, o->is3d ? "3d" : "2d max projection", o->channel + 1);
    fprintf(f, "max_link = %.9g (%s)\ngap_closing = %d\nmax_gap_frames = %d\nmax_gap_distance = %.9g\n"
               "splitting = %d\nsplitting_distance = %.9g\nmerging = %d\nmerging_distance = %.9g\n"
               "alt_factor = %.9g\npercentile = %.9g\nmin_spots = %d\nmin_frames = %d\n",
            o->lp.max_link, o->have_max_link ? "given" : "default", o->lp.gap_closing,
            o->lp.max_gap_frames, o->lp.max_gap_distance, o->lp.splitting, o->lp.splitting_distance,
            o->lp.merging, o->lp.merging_distance, o->lp.alt_factor, o->lp.percentile,
            o->lp.min_spots, o->lp.min_frames);
}

/* Maximum over z and time, for the pictures. NULL when out of memory. */
static float *projection(const skein_tool_stack *st)
{
    size_t n = (size_t)st->nx * st->ny, i;
    float *proj = malloc(n * sizeof(float)), *tmp = malloc(n * sizeof(float));
    int t;
    if (!proj || !tmp) {
        free(proj);
        free(tmp);
        return NULL;
    }
    skein_tool_stack_maxproj(st, 0, proj);
    for (t = 1; t < st->nt; t++) {
        skein_tool_stack_maxproj(st, t, tmp);
        for (i = 0; i < n; i++)
            if (tmp[i] > proj[i])
                proj[i] = tmp[i];
    }
    free(tmp);
    return proj;
}

/* The movie's file and absolute folder for tracks.xml: a folder input names its first TIFF. */
static void image_location(const char *input, const skein_tool_stack *st, char *file, size_t fl,
                           char *folder, size_t dl)
{
    char abs[4096], *slash;
    if (!realpath(input, abs))
        snprintf(abs, sizeof abs, "%s", input);
    if (st->first_file[0]) {
        snprintf(folder, dl, "%s/", abs);
        snprintf(file, fl, "%s", st->first_file);
        return;
    }
    slash = strrchr(abs, '/');
    snprintf(file, fl, "%s", slash ? slash + 1 : abs);
    if (slash)
        slash[1] = 0;
    snprintf(folder, dl, "%s", slash ? abs : "");
}

static int write_tracks_xml(const track_opts *o, const skein_tool_stack *st, const spot_table *t,
                            const skein_track_link *l, long nl)
{
    skein_tool_afile af;
    skein_tool_tm_image im;
    skein_tool_tm_detector det;
    char file[4200], folder[4200];
    FILE *f = open_out(&af, o->out, "tracks.xml");
    if (!f)
        return SKEIN_EXIT_RUNTIME;
    image_location(o->input, st, file, sizeof file, folder, sizeof folder);
    im.filename = file;
    im.folder = folder;
    im.units = st->unit;
    im.width = st->nx;
    im.height = st->ny;
    im.nslices = st->nz;
    im.nframes = st->nt;
    memcpy(im.cal, st->cal, sizeof im.cal);
    im.dt = st->dt;
    det.radius = o->radius;
    det.threshold = o->threshold;
    det.median = o->median;
    skein_tool_write_trackmate_xml(f, t->s, t->n, l, nl, &im, &det, o->linker_nn ? NULL : &o->lp);
    return commit(&af);
}

/* Everything but the flow: spots, links, tracks, XML, projection and tracks pictures. */
static int write_pipeline_files(const track_opts *o, const skein_tool_stack *st, const spot_table *t,
                                const skein_track_link *l, long nl, const float *proj,
                                const char *meta)
{
    skein_tool_afile af;
    FILE *f;
    int rc;
    if ((rc = write_spots_file(o->out, "spots.csv", t, st->dt, o->radius, meta)) != 0 ||
        (rc = write_links_file(o->out, "links.csv", t, l, nl, st->dt, meta)) != 0)
        return rc;
    if (!(f = open_out(&af, o->out, "tracks.csv")))
        return SKEIN_EXIT_RUNTIME;
    write_tracks_csv(f, t->s, l, nl, st->dt);
    if ((rc = commit(&af)) != 0 || (rc = write_tracks_xml(o, st, t, l, nl)) != 0)
        return rc;
    if (!(f = open_out(&af, o->out, "projection.png")))
        return SKEIN_EXIT_RUNTIME;
    skein_tool_png_write(f, proj, st->nx, st->ny);
    if ((rc = commit(&af)) != 0)
        return rc;
    if (!(f = open_out(&af, o->out, "tracks.svg")))
        return SKEIN_EXIT_RUNTIME;
    skein_tool_svg_tracks(f, proj, st->nx, st->ny, st->cal, st->unit, t->s, l, nl);
    return commit(&af);
}

/* Spots of one frame at bit-identical positions: TrackMate's sub-pixel refinement can move
 * two neighbouring DoG maxima onto one centre (tracking.md, "Duplicate spots"). */
static long count_duplicates(const skein_track_spot *s, long n)
{
    skein_track_spot *c = malloc((size_t)(n > 0 ? n : 1) * sizeof *c);
    long i, d = 0;
    if (!c)
        return -1;
    memcpy(c, s, (size_t)n * sizeof *c);
    qsort(c, (size_t)n, sizeof *c, cmp_spot_frame_x);
    for (i = 1; i < n; i++) {
        long j;
        for (j = i - 1; j >= 0 && c[j].frame == c[i].frame && c[j].x == c[i].x; j--)
            if (c[j].y == c[i].y && c[j].z == c[i].z) {
                d++;
                break;
            }
    }
    free(c);
    return d;
}

static void summary_counts(FILE *summary, const skein_tool_stack *st, const spot_table *t, long nl)
{
    long hx[10], hy[10];
    int b;
    fprintf(summary, "image = %dx%dx%d, %d frames, %d-bit%s, %s endian\n", st->nx, st->ny, st->nz,
            st->nt, st->bits, st->sample_float ? " float" : "", st->big_endian ? "big" : "little");
    fprintf(summary, "spots = %ld\nlinks = %ld\n", t->n, nl);
    fprintf(summary, "duplicate_spots = %ld (same frame and position: TrackMate's refinement "
                     "makes them too; kept for exactness)\n", count_duplicates(t->s, t->n));
    if (skein_track_subpixel_histogram(t->s, t->n, st->cal, 10, hx, hy) == SKEIN_OK) {
        fputs("subpixel_histogram_x =", summary);
        for (b = 0; b < 10; b++)
            fprintf(summary, " %ld", hx[b]);
        fputs("\nsubpixel_histogram_y =", summary);
        for (b = 0; b < 10; b++)
            fprintf(summary, " %ld", hy[b]);
        fputc('\n', summary);
    }
}

/* summary.txt and the flow stage. */
static int pipeline_flow(const track_opts *o, const skein_tool_stack *st, const spot_table *t,
                         const skein_track_link *l, long nl, const float *proj, const char *meta)
{
    skein_tool_afile sf;
    skein_tool_track_picture pic;
    skein_track_vec *v = malloc((size_t)(nl > 0 ? nl : 1) * sizeof *v);
    FILE *summary;
    int rc;
    if (!v || !(summary = open_out(&sf, o->out, "summary.txt"))) {
        free(v);
        return SKEIN_EXIT_RUNTIME;
    }
    summary_params(summary, o, meta);
    summary_counts(summary, st, t, nl);
    if (skein_track_velocities(t->s, t->n, l, nl, st->dt, v) != SKEIN_OK) {
        fprintf(stderr, "skein track: velocities failed\n");
        rc = SKEIN_EXIT_RUNTIME;
    } else {
        pic.img = proj;
        pic.nx = st->nx;
        pic.ny = st->ny;
        memcpy(pic.cal, st->cal, sizeof pic.cal);
        pic.unit = st->unit;
        rc = flow_into_summary(o, v, nl, o->is3d && st->nz > 1, &pic, summary, &sf);
        free(v);
        return rc;
    }
    skein_tool_afile_abort(&sf);
    free(v);
    return rc;
}

static int run_all(const track_opts *o)
{
    skein_tool_stack st;
    spot_table tab;
    skein_track_link *l = NULL;
    long nl = 0;
    int rc;
    float *proj = NULL;
    timing tm;
    char meta[4096], lmeta[4096];
    memset(&tab, 0, sizeof tab);
    if (!o->input || !o->have_radius || !o->have_threshold || !o->out)
        return usage_err("needs STACK --radius R --threshold Q -o DIR%s%s", "", "");
    if ((rc = load_stack(o, &st, &tm)) != 0)
        return rc;
    if (skein_tool_mkdirs(o->out) != 0) {
        fprintf(stderr, "skein track: cannot create %s: %s\n", o->out, strerror(errno));
        skein_tool_stack_free(&st);
        return SKEIN_EXIT_RUNTIME;
    }
    if ((rc = detect_stack(o, &st, &tab)) != 0)
        goto done;
    if (tab.n == 0) {
        fprintf(stderr, "skein track: no spots detected in %s (lower --threshold?)\n", o->input);
        rc = SKEIN_EXIT_RUNTIME;
        goto done;
    }
    if ((rc = link_spots(o, o->input, &tab, &l, &nl)) != 0)
        goto done;
    if (!(proj = projection(&st))) {
        fprintf(stderr, "skein track: out of memory for the projection\n");
        rc = SKEIN_EXIT_RUNTIME;
        goto done;
    }
    meta_detect(meta, sizeof meta, o, &st, &tm);
    meta_link(lmeta, sizeof lmeta, meta, o, &tm);
    if ((rc = write_pipeline_files(o, &st, &tab, l, nl, proj, lmeta)) != 0 ||
        (rc = pipeline_flow(o, &st, &tab, l, nl, proj, lmeta)) != 0)
        goto done;
    fprintf(stderr, "skein track: %ld spots, %ld links, %d frames -> %s/\n", tab.n, nl, st.nt, o->out);
done:
    free(proj);
    spots_free(&tab);
    free(l);
    skein_tool_stack_free(&st);
    return rc;
}

int skein_cmd_track(int argc, char **argv)
{
    track_opts o;
    int rc, first = 1, mode = 0; /* 0 all, 1 detect, 2 link, 3 flow */
    skein_tool_track_opts_default(&o);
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
    rc = skein_tool_track_parse(argc, argv, first, &o);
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
