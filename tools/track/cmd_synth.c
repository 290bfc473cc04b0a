/* `skein synth`: synthetic confocal movie of tracer particles advected by a known flow in a
 * cortical slab of an ellipsoidal cell (tracking.md, "Connecting to the model"). The flow is
 * an analytic rigid rotation v = w x r about an axis in the x-y plane at angle phi to the long
 * axis, or a CSV of sampled flow (x,y,z,ux,uy,uz as `skein sample` writes, coordinates
 * relative to the cell centre), interpolated by inverse-distance weighting of the 8 nearest
 * samples. Tracers are advected (RK4, 4 substeps per frame); those leaving the slab or the
 * cell are re-seeded at random places. Rendering: Gaussian PSF, background, Gaussian noise,
 * 16-bit ImageJ hyperstack with calibration. */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_track.h"
#include "skein_tools.h"
#include "fileio.h"
#include "tiff.h"
#include "track_io.h"
#include "track_cmd.h"

typedef struct synth {
    double a, b, c;           /* cell semi-axes (um), x = long axis */
    double slab, zlo, zhi;    /* slab depth and z range */
    int side;
    double w, phi;            /* rotation rate (rad/s) and axis angle (rad) */
    double *fx, *fy, *fz, *fu, *fv, *fw; /* sampled flow */
    long nflow;
    unsigned long long rng;
} synth;

static double urand(synth *s)
{
    s->rng = s->rng * 6364136223846793005ULL + 1442695040888963407ULL;
    return ((double)(s->rng >> 11) + 0.5) / 9007199254740992.0;
}

static double nrand(synth *s)
{
    double u = urand(s), v = urand(s);
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

static void velocity(const synth *s, const double *r, double *v)
{
    if (s->nflow == 0) {
        double wx = s->w * cos(s->phi), wy = s->w * sin(s->phi);
        v[0] = wy * r[2];
        v[1] = -wx * r[2];
        v[2] = wx * r[1] - wy * r[0];
        return;
    }
    {
        /* inverse-distance weighting of the 8 nearest samples (brute force) */
        long best[8], k, q;
        double bd[8], sw = 0;
        int nb = 0;
        for (k = 0; k < s->nflow; k++) {
            double dx = s->fx[k] - r[0], dy = s->fy[k] - r[1], dz = s->fz[k] - r[2];
            double d = dx * dx + dy * dy + dz * dz;
            if (nb < 8 || d < bd[nb - 1]) {
                int p = nb < 8 ? nb++ : 7;
                while (p > 0 && bd[p - 1] > d) {
                    bd[p] = bd[p - 1];
                    best[p] = best[p - 1];
                    p--;
                }
                bd[p] = d;
                best[p] = k;
            }
        }
        v[0] = v[1] = v[2] = 0;
        for (q = 0; q < nb; q++) {
            double wt = 1.0 / (bd[q] + 1e-12);
            v[0] += wt * s->fu[best[q]];
            v[1] += wt * s->fv[best[q]];
            v[2] += wt * s->fw[best[q]];
            sw += wt;
        }
        v[0] /= sw;
        v[1] /= sw;
        v[2] /= sw;
    }
}

static int inside(const synth *s, const double *r)
{
    return r[0] * r[0] / (s->a * s->a) + r[1] * r[1] / (s->b * s->b) + r[2] * r[2] / (s->c * s->c) < 1.0 &&
           r[2] >= s->zlo && r[2] <= s->zhi;
}

static void seed(synth *s, double *r)
{
    do {
        r[0] = (2 * urand(s) - 1) * s->a;
        r[1] = (2 * urand(s) - 1) * s->b;
        r[2] = s->zlo + urand(s) * (s->zhi - s->zlo);
    } while (!inside(s, r));
}

static void free_flow(synth *s)
{
    free(s->fx); free(s->fy); free(s->fz); free(s->fu); free(s->fv); free(s->fw);
    s->fx = s->fy = s->fz = s->fu = s->fv = s->fw = NULL;
}

static int uerr(const char *msg, const char *arg)
{
    fprintf(stderr, "skein synth: %s%s%s (skein synth --help)\n", msg, arg ? " " : "", arg ? arg : "");
    return SKEIN_EXIT_USAGE;
}

static int getnum(const char *opt, const char *v, double *x, int positive)
{
    char *end;
    if (!v)
        return uerr("missing value for", opt);
    *x = strtod(v, &end);
    if (*end || end == v || !isfinite(*x) || (positive && !(*x > 0)))
        return uerr(positive ? "expected a positive number for" : "expected a number for", opt);
    return 0;
}

/* Everything the command line sets. */
typedef struct synth_opts {
    synth s;
    double dt, px, psf, noise, bg, amp, margin;
    long ntr;
    int frames, nz;
    const char *out, *bout, *csv;
} synth_opts;

/* ---- parse ------------------------------------------------------------------------------ */

static void synth_defaults(synth_opts *o)
{
    memset(o, 0, sizeof *o);
    o->dt = 4.0;
    o->px = 0.5;
    o->psf = 0.7;
    o->noise = 8.0;
    o->bg = 100.0;
    o->amp = 400.0;
    o->margin = 5.0;
    o->ntr = 150;
    o->frames = 20;
    o->nz = 1;
    o->s.a = 60;
    o->s.b = 30;
    o->s.c = 30;
    o->s.slab = 12;
    o->s.side = 1;
    o->s.w = 0.005;
    o->s.rng = 1;
}

/* Options taking one number: *used = 1 if a matched. */
static int synth_number(synth_opts *o, const char *a, const char *v, int *used)
{
    static const skein_tool_num_opt T[] = {
        {"--omega", offsetof(synth_opts, s.w), 0},
        {"--slab", offsetof(synth_opts, s.slab), 1},
        {"--dt", offsetof(synth_opts, dt), 1},
        {"--pixel-size", offsetof(synth_opts, px), 1},
        {"--psf-sigma", offsetof(synth_opts, psf), 1},
        {"--noise", offsetof(synth_opts, noise), 0},
        {"--background", offsetof(synth_opts, bg), 0},
        {"--amplitude", offsetof(synth_opts, amp), 1},
    };
    const skein_tool_num_opt *e = skein_tool_num_opt_find(T, sizeof T / sizeof T[0], a);
    double x;
    int rc;
    *used = 1;
    if (e)
        return getnum(a, v, skein_tool_num_opt_field(o, e), e->positive);
    if (!strcmp(a, "--phi") || !strcmp(a, "--tracers") || !strcmp(a, "--frames") ||
        !strcmp(a, "--z-slices") || !strcmp(a, "--seed")) {
        int positive = a[2] == 't' || a[2] == 'f' || a[2] == 'z';
        if ((rc = getnum(a, v, &x, positive)) != 0)
            return rc;
        if (a[2] == 'p')
            o->s.phi = x * 3.14159265358979323846 / 180.0;
        else if (a[2] == 't')
            o->ntr = (long)x;
        else if (a[2] == 'f')
            o->frames = (int)x;
        else if (a[2] == 'z')
            o->nz = (int)x;
        else
            o->s.rng = (unsigned long long)x * 2654435761ULL + 1;
        return 0;
    }
    *used = 0;
    return 0;
}

static int synth_parse(int argc, char **argv, synth_opts *o)
{
    int i, rc, used;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if ((rc = synth_number(o, a, v, &used)) != 0)
            return rc;
        if (used) {
            i++;
            continue;
        }
        if (!strcmp(a, "-o") || !strcmp(a, "--boundary")) {
            if (!v)
                return uerr("missing value for", a);
            if (a[1] == 'o')
                o->out = v;
            else
                o->bout = v;
        } else if (!strcmp(a, "--flow")) {
            if (!v || (strcmp(v, "rotation") && strncmp(v, "csv:", 4)))
                return uerr("--flow: expected rotation or csv:FILE, got", v ? v : "nothing");
            if (!strncmp(v, "csv:", 4))
                o->csv = v + 4;
        } else if (!strcmp(a, "--cell")) {
            if (!v || sscanf(v, "%lf,%lf,%lf", &o->s.a, &o->s.b, &o->s.c) != 3 || !(o->s.a > 0) ||
                !(o->s.b > 0) || !(o->s.c > 0))
                return uerr("--cell: expected A,B,C (positive semi-axes, um), got", v ? v : "nothing");
        } else if (!strcmp(a, "--slab-side")) {
            if (!v || (strcmp(v, "1") && strcmp(v, "+1") && strcmp(v, "-1")))
                return uerr("--slab-side: expected +1 or -1, got", v ? v : "nothing");
            o->s.side = !strcmp(v, "-1") ? -1 : 1;
        } else
            return uerr("unknown option", a);
        i++;
    }
    if (!o->out)
        return uerr("needs -o movie.tif", NULL);
    if (o->s.slab >= 2 * o->s.c)
        return uerr("--slab must be thinner than the cell (2 c)", NULL);
    o->s.zhi = o->s.side > 0 ? o->s.c : -o->s.c + o->s.slab;
    o->s.zlo = o->s.side > 0 ? o->s.c - o->s.slab : -o->s.c;
    return 0;
}

/* The sampled flow of --flow csv:FILE (x,y,z,ux,uy,uz). */
static int synth_read_flow(synth *s, const char *csv)
{
    char err[1400];
    skein_tool_tcsv tb;
    int cu, cv, cw;
    long k;
    if (skein_tool_read_points(csv, &s->fx, &s->fy, &s->fz, &s->nflow, err, sizeof err) != 0 ||
        skein_tool_tcsv_read(csv, &tb, err, sizeof err) != 0) {
        fprintf(stderr, "skein synth: %s\n", err);
        return SKEIN_EXIT_USAGE;
    }
    cu = skein_tool_tcsv_col(&tb, "ux");
    cv = skein_tool_tcsv_col(&tb, "uy");
    cw = skein_tool_tcsv_col(&tb, "uz");
    if (!s->fz || cu < 0 || cv < 0 || cw < 0) {
        fprintf(stderr, "skein synth: %s: missing column %s\n", csv, !s->fz ? "'z'" : "'ux', 'uy' or 'uz'");
        skein_tool_tcsv_free(&tb);
        return SKEIN_EXIT_USAGE;
    }
    s->fu = malloc((size_t)s->nflow * sizeof(double));
    s->fv = malloc((size_t)s->nflow * sizeof(double));
    s->fw = malloc((size_t)s->nflow * sizeof(double));
    for (k = 0; k < s->nflow && s->fu && s->fv && s->fw; k++) {
        s->fu[k] = tb.v[k * tb.ncol + cu];
        s->fv[k] = tb.v[k * tb.ncol + cv];
        s->fw[k] = tb.v[k * tb.ncol + cw];
        if (!isfinite(s->fu[k]) || !isfinite(s->fv[k]) || !isfinite(s->fw[k])) {
            fprintf(stderr, "skein synth: %s: data row %ld: bad velocity\n", csv, k + 1);
            skein_tool_tcsv_free(&tb);
            return SKEIN_EXIT_USAGE;
        }
    }
    skein_tool_tcsv_free(&tb);
    if (!s->fu || !s->fv || !s->fw) {
        fprintf(stderr, "skein synth: out of memory for %ld flow samples\n", s->nflow);
        return SKEIN_EXIT_RUNTIME;
    }
    return 0;
}

/* ---- compute ---------------------------------------------------------------------------- */

/* One frame: background, the tracers' PSFs, noise. */
static void render_frame(synth_opts *o, const double *pos, int nx, int ny, double cxp, double cyp,
                         float *fr)
{
    double sig = o->psf / o->px, sigz = 2.5 * o->psf;
    long k;
    int z;
    for (k = 0; k < (long)nx * ny * o->nz; k++)
        fr[k] = (float)o->bg;
    for (k = 0; k < o->ntr; k++) {
        const double *r = pos + 3 * k;
        double ix = (r[0] + cxp) / o->px, iy = (r[1] + cyp) / o->px;
        int x0 = (int)floor(ix - 4 * sig), x1 = (int)ceil(ix + 4 * sig);
        int y0 = (int)floor(iy - 4 * sig), y1 = (int)ceil(iy + 4 * sig), xx, yy;
        for (z = 0; z < o->nz; z++) {
            double zz = o->s.zlo + (z + 0.5) * (o->s.zhi - o->s.zlo) / o->nz;
            double az = o->nz > 1 ? exp(-(r[2] - zz) * (r[2] - zz) / (2 * sigz * sigz)) : 1.0;
            for (yy = y0 < 0 ? 0 : y0; yy <= y1 && yy < ny; yy++)
                for (xx = x0 < 0 ? 0 : x0; xx <= x1 && xx < nx; xx++) {
                    double dx = xx - ix, dy = yy - iy;
                    fr[((size_t)z * ny + yy) * nx + xx] +=
                        (float)(o->amp * az * exp(-(dx * dx + dy * dy) / (2 * sig * sig)));
                }
        }
    }
    for (k = 0; k < (long)nx * ny * o->nz; k++)
        fr[k] += (float)(o->noise * nrand(&o->s));
}

/* RK4 over one frame interval (4 substeps); tracers leaving slab or cell are re-seeded. */
static void advect(synth_opts *o, double *pos)
{
    long k;
    for (k = 0; k < o->ntr; k++) {
        double *r = pos + 3 * k, h = o->dt / 4;
        int sub, d;
        for (sub = 0; sub < 4; sub++) {
            double k1[3], k2[3], k3[3], k4[3], q[3];
            velocity(&o->s, r, k1);
            for (d = 0; d < 3; d++) q[d] = r[d] + 0.5 * h * k1[d];
            velocity(&o->s, q, k2);
            for (d = 0; d < 3; d++) q[d] = r[d] + 0.5 * h * k2[d];
            velocity(&o->s, q, k3);
            for (d = 0; d < 3; d++) q[d] = r[d] + h * k3[d];
            velocity(&o->s, q, k4);
            for (d = 0; d < 3; d++) r[d] += h / 6 * (k1[d] + 2 * k2[d] + 2 * k3[d] + k4[d]);
        }
        if (!inside(&o->s, r))
            seed(&o->s, r);
    }
}

/* ---- write ------------------------------------------------------------------------------ */

/* The cell outline of the projection (the slab's largest cross-section; one per slice). */
static void write_outline(FILE *f, const synth_opts *o, double cxp, double cyp)
{
    const synth *s = &o->s;
    double zin = s->side > 0 ? s->zlo : s->zhi, fac = sqrt(1.0 - zin * zin / (s->c * s->c));
    double dz = (s->zhi - s->zlo) / o->nz;
    long k;
    int z;
    fprintf(f, "# cell outline of %s; posterior pole (+x end) at %.6f,%.6f\n%s\n", o->out,
            cxp + s->a * fac, cyp, o->nz > 1 ? "x,y,z" : "x,y");
    if (o->nz == 1)
        for (k = 0; k < 120; k++) {
            double th = 6.283185307179586 * k / 120;
            fprintf(f, "%.6f,%.6f\n", cxp + s->a * fac * cos(th), cyp + s->b * fac * sin(th));
        }
    else
        for (z = 0; z < o->nz; z++) {
            /* z in image coordinates (slice index x z step) */
            double zz = s->zlo + (z + 0.5) * dz, fz = 1.0 - zz * zz / (s->c * s->c);
            if (fz <= 0)
                continue;
            fz = sqrt(fz);
            for (k = 0; k < 60; k++) {
                double th = 6.283185307179586 * k / 60;
                fprintf(f, "%.6f,%.6f,%.6f\n", cxp + s->a * fz * cos(th), cyp + s->b * fz * sin(th), z * dz);
            }
        }
}

static int write_boundary(const synth_opts *o, double cxp, double cyp)
{
    skein_tool_afile af;
    FILE *f = skein_tool_afile_open(&af, o->bout);
    if (!f || (write_outline(f, o, cxp, cyp), skein_tool_afile_commit(&af) != 0)) {
        fprintf(stderr, "skein synth: cannot write %s: %s\n", o->bout, strerror(errno));
        return SKEIN_EXIT_RUNTIME;
    }
    return 0;
}

static void report(const synth_opts *o, int nx, int ny, double cxp, double cyp)
{
    double phi = o->s.phi * 180 / 3.14159265358979323846;
    fprintf(stderr, "skein synth: %dx%dx%d x %d frames, pixel %.3g um, dt %.3g s -> %s\n", nx, ny,
            o->nz, o->frames, o->px, o->dt, o->out);
    if (!o->csv)
        fprintf(stderr, "skein synth: rigid rotation w = %.4g rad/s about an axis at phi = %.4g deg "
                        "to the long axis; expected theta = %.4g deg, handedness %s "
                        "(posterior = +x end at %.4f,%.4f)\n",
                o->s.w, phi, 90 - fabs(phi),
                fabs(o->s.w * cos(o->s.phi)) <= 1e-9 * fabs(o->s.w) ? "0 (undefined: no rotation about the long axis)"
                : o->s.w * cos(o->s.phi) > 0 ? "+1" : "-1", cxp + o->s.a, cyp);
}

int skein_cmd_synth(int argc, char **argv)
{
    synth_opts o;
    int nx, ny, t, rc;
    long k;
    float *img;
    double *pos, cxp, cyp, cal[3];
    char err[1400];
    synth_defaults(&o);
    if ((rc = synth_parse(argc, argv, &o)) != 0)
        return rc;
    if (o.csv && (rc = synth_read_flow(&o.s, o.csv)) != 0) {
        free_flow(&o.s);
        return rc;
    }
    nx = (int)ceil((2 * o.s.a + 2 * o.margin) / o.px);
    ny = (int)ceil((2 * o.s.b + 2 * o.margin) / o.px);
    if ((double)nx * ny * o.nz * o.frames > 4.0e8) {
        free_flow(&o.s);
        return uerr("movie too large (pixels x slices x frames > 4e8)", NULL);
    }
    cxp = 0.5 * nx * o.px;
    cyp = 0.5 * ny * o.px;
    img = malloc((size_t)nx * ny * o.nz * o.frames * sizeof(float));
    pos = malloc((size_t)o.ntr * 3 * sizeof(double));
    if (!img || !pos) {
        fprintf(stderr, "skein synth: out of memory\n");
        free(img);
        free(pos);
        free_flow(&o.s);
        return SKEIN_EXIT_RUNTIME;
    }
    for (k = 0; k < o.ntr; k++)
        seed(&o.s, pos + 3 * k);
    for (t = 0; t < o.frames; t++) {
        render_frame(&o, pos, nx, ny, cxp, cyp, img + (size_t)t * o.nz * nx * ny);
        advect(&o, pos);
    }
    cal[0] = cal[1] = o.px;
    cal[2] = o.nz > 1 ? (o.s.zhi - o.s.zlo) / o.nz : 1.0;
    if (skein_tool_tiff_write(o.out, img, nx, ny, o.nz, o.frames, 16, cal, o.dt, "um", err, sizeof err)) {
        fprintf(stderr, "skein synth: %s\n", err);
        rc = SKEIN_EXIT_RUNTIME;
    }
    if (!rc && o.bout)
        rc = write_boundary(&o, cxp, cyp);
    if (!rc)
        report(&o, nx, ny, cxp, cyp);
    free(img);
    free(pos);
    free_flow(&o.s);
    return rc;
}
