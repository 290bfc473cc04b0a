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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_track.h"
#include "skein_tools.h"
#include "fileio.h"
#include "tiff.h"
#include "track_io.h"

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

int skein_cmd_synth(int argc, char **argv)
{
    synth s;
    double dt = 4.0, px = 0.5, psf = 0.7, noise = 8.0, bg = 100.0, amp = 400.0, margin = 5.0;
    double x;
    long ntr = 150, k;
    int frames = 20, nz = 1, i, t, rc = 0;
    const char *out = NULL, *bout = NULL, *csv = NULL;
    float *img;
    int nx, ny;
    double *pos, cxp, cyp, sig, sigz;
    char err[1400];
    memset(&s, 0, sizeof s);
    s.a = 60;
    s.b = 30;
    s.c = 30;
    s.slab = 12;
    s.side = 1;
    s.w = 0.005;
    s.phi = 0;
    s.rng = 1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "-o")) {
            if (!v) return uerr("missing value for", a);
            out = v; i++;
        } else if (!strcmp(a, "--boundary")) {
            if (!v) return uerr("missing value for", a);
            bout = v; i++;
        } else if (!strcmp(a, "--flow")) {
            if (!v || (strcmp(v, "rotation") && strncmp(v, "csv:", 4)))
                return uerr("--flow: expected rotation or csv:FILE, got", v ? v : "nothing");
            if (!strncmp(v, "csv:", 4))
                csv = v + 4;
            i++;
        } else if (!strcmp(a, "--phi")) {
            if ((rc = getnum(a, v, &x, 0))) return rc;
            s.phi = x * 3.14159265358979323846 / 180.0; i++;
        } else if (!strcmp(a, "--omega")) {
            if ((rc = getnum(a, v, &x, 0))) return rc;
            s.w = x; i++;
        } else if (!strcmp(a, "--cell")) {
            if (!v || sscanf(v, "%lf,%lf,%lf", &s.a, &s.b, &s.c) != 3 || !(s.a > 0) || !(s.b > 0) || !(s.c > 0))
                return uerr("--cell: expected A,B,C (positive semi-axes, um), got", v ? v : "nothing");
            i++;
        } else if (!strcmp(a, "--slab")) {
            if ((rc = getnum(a, v, &s.slab, 1))) return rc;
            i++;
        } else if (!strcmp(a, "--slab-side")) {
            if (!v || (strcmp(v, "1") && strcmp(v, "+1") && strcmp(v, "-1")))
                return uerr("--slab-side: expected +1 or -1, got", v ? v : "nothing");
            s.side = !strcmp(v, "-1") ? -1 : 1; i++;
        } else if (!strcmp(a, "--tracers")) {
            if ((rc = getnum(a, v, &x, 1))) return rc;
            ntr = (long)x; i++;
        } else if (!strcmp(a, "--frames")) {
            if ((rc = getnum(a, v, &x, 1))) return rc;
            frames = (int)x; i++;
        } else if (!strcmp(a, "--dt")) {
            if ((rc = getnum(a, v, &dt, 1))) return rc;
            i++;
        } else if (!strcmp(a, "--pixel-size")) {
            if ((rc = getnum(a, v, &px, 1))) return rc;
            i++;
        } else if (!strcmp(a, "--psf-sigma")) {
            if ((rc = getnum(a, v, &psf, 1))) return rc;
            i++;
        } else if (!strcmp(a, "--noise")) {
            if ((rc = getnum(a, v, &noise, 0))) return rc;
            i++;
        } else if (!strcmp(a, "--background")) {
            if ((rc = getnum(a, v, &bg, 0))) return rc;
            i++;
        } else if (!strcmp(a, "--amplitude")) {
            if ((rc = getnum(a, v, &amp, 1))) return rc;
            i++;
        } else if (!strcmp(a, "--z-slices")) {
            if ((rc = getnum(a, v, &x, 1))) return rc;
            nz = (int)x; i++;
        } else if (!strcmp(a, "--seed")) {
            if ((rc = getnum(a, v, &x, 0))) return rc;
            s.rng = (unsigned long long)x * 2654435761ULL + 1; i++;
        } else
            return uerr("unknown option", a);
    }
    if (!out)
        return uerr("needs -o movie.tif", NULL);
    if (s.slab >= 2 * s.c)
        return uerr("--slab must be thinner than the cell (2 c)", NULL);
    if (s.side > 0) {
        s.zhi = s.c;
        s.zlo = s.c - s.slab;
    } else {
        s.zlo = -s.c;
        s.zhi = -s.c + s.slab;
    }
    if (csv) {
        rc = skein_tool_read_points(csv, &s.fx, &s.fy, &s.fz, &s.nflow, err, sizeof err);
        if (rc) {
            fprintf(stderr, "skein synth: %s\n", err);
            return SKEIN_EXIT_USAGE;
        }
        if (!s.fz) {
            fprintf(stderr, "skein synth: %s: missing column 'z'\n", csv);
            free_flow(&s);
            return SKEIN_EXIT_USAGE;
        }
        {
            skein_tool_tcsv tb;
            int cu, cv, cw;
            if (skein_tool_tcsv_read(csv, &tb, err, sizeof err) != 0) {
                fprintf(stderr, "skein synth: %s\n", err);
                free_flow(&s);
                return SKEIN_EXIT_USAGE;
            }
            cu = skein_tool_tcsv_col(&tb, "ux");
            cv = skein_tool_tcsv_col(&tb, "uy");
            cw = skein_tool_tcsv_col(&tb, "uz");
            if (cu < 0 || cv < 0 || cw < 0) {
                fprintf(stderr, "skein synth: %s: missing column 'ux', 'uy' or 'uz'\n", csv);
                skein_tool_tcsv_free(&tb);
                free_flow(&s);
                return SKEIN_EXIT_USAGE;
            }
            s.fu = malloc((size_t)s.nflow * sizeof(double));
            s.fv = malloc((size_t)s.nflow * sizeof(double));
            s.fw = malloc((size_t)s.nflow * sizeof(double));
            for (k = 0; k < s.nflow; k++) {
                s.fu[k] = tb.v[k * tb.ncol + cu];
                s.fv[k] = tb.v[k * tb.ncol + cv];
                s.fw[k] = tb.v[k * tb.ncol + cw];
                if (!isfinite(s.fu[k]) || !isfinite(s.fv[k]) || !isfinite(s.fw[k])) {
                    fprintf(stderr, "skein synth: %s: data row %ld: bad velocity\n", csv, k + 1);
                    skein_tool_tcsv_free(&tb);
                    free_flow(&s);
                    return SKEIN_EXIT_USAGE;
                }
            }
            skein_tool_tcsv_free(&tb);
        }
    }
    nx = (int)ceil((2 * s.a + 2 * margin) / px);
    ny = (int)ceil((2 * s.b + 2 * margin) / px);
    if ((double)nx * ny * nz * frames > 4.0e8) {
        free_flow(&s);
        return uerr("movie too large (pixels x slices x frames > 4e8)", NULL);
    }
    cxp = 0.5 * nx * px;
    cyp = 0.5 * ny * px;
    sig = psf / px;
    sigz = 2.5 * psf;
    img = malloc((size_t)nx * ny * nz * frames * sizeof(float));
    pos = malloc((size_t)ntr * 3 * sizeof(double));
    if (!img || !pos) {
        fprintf(stderr, "skein synth: out of memory\n");
        free(img);
        free(pos);
        free_flow(&s);
        return SKEIN_EXIT_RUNTIME;
    }
    for (k = 0; k < ntr; k++)
        seed(&s, pos + 3 * k);
    for (t = 0; t < frames; t++) {
        float *fr = img + (size_t)t * nz * nx * ny;
        int z;
        for (k = 0; k < (long)nx * ny * nz; k++)
            fr[k] = (float)bg;
        for (k = 0; k < ntr; k++) {
            const double *r = pos + 3 * k;
            double ix = (r[0] + cxp) / px, iy = (r[1] + cyp) / px;
            int x0 = (int)floor(ix - 4 * sig), x1 = (int)ceil(ix + 4 * sig);
            int y0 = (int)floor(iy - 4 * sig), y1 = (int)ceil(iy + 4 * sig), xx, yy;
            for (z = 0; z < nz; z++) {
                double zz = s.zlo + (z + 0.5) * (s.zhi - s.zlo) / nz;
                double az = nz > 1 ? exp(-(r[2] - zz) * (r[2] - zz) / (2 * sigz * sigz)) : 1.0;
                for (yy = y0 < 0 ? 0 : y0; yy <= y1 && yy < ny; yy++)
                    for (xx = x0 < 0 ? 0 : x0; xx <= x1 && xx < nx; xx++) {
                        double dx = xx - ix, dy = yy - iy;
                        fr[((size_t)z * ny + yy) * nx + xx] +=
                            (float)(amp * az * exp(-(dx * dx + dy * dy) / (2 * sig * sig)));
                    }
            }
        }
        for (k = 0; k < (long)nx * ny * nz; k++)
            fr[k] += (float)(noise * nrand(&s));
        /* advect to the next frame */
        for (k = 0; k < ntr; k++) {
            double *r = pos + 3 * k, h = dt / 4;
            int sub, d;
            for (sub = 0; sub < 4; sub++) {
                double k1[3], k2[3], k3[3], k4[3], q[3];
                velocity(&s, r, k1);
                for (d = 0; d < 3; d++) q[d] = r[d] + 0.5 * h * k1[d];
                velocity(&s, q, k2);
                for (d = 0; d < 3; d++) q[d] = r[d] + 0.5 * h * k2[d];
                velocity(&s, q, k3);
                for (d = 0; d < 3; d++) q[d] = r[d] + h * k3[d];
                velocity(&s, q, k4);
                for (d = 0; d < 3; d++) r[d] += h / 6 * (k1[d] + 2 * k2[d] + 2 * k3[d] + k4[d]);
            }
            if (!inside(&s, r))
                seed(&s, r);
        }
    }
    {
        double cal[3];
        cal[0] = cal[1] = px;
        cal[2] = nz > 1 ? (s.zhi - s.zlo) / nz : 1.0;
        rc = skein_tool_tiff_write(out, img, nx, ny, nz, frames, 16, cal, dt, "um", err, sizeof err);
        if (rc) {
            fprintf(stderr, "skein synth: %s\n", err);
            rc = SKEIN_EXIT_RUNTIME;
        }
    }
    if (!rc && bout) {
        /* the cell outline in the projection: the slab's largest cross-section */
        skein_tool_afile af;
        FILE *f = skein_tool_afile_open(&af, bout);
        double zin = s.side > 0 ? s.zlo : s.zhi, fac = sqrt(1.0 - zin * zin / (s.c * s.c));
        if (!f) {
            fprintf(stderr, "skein synth: cannot write %s: %s\n", bout, strerror(errno));
            rc = SKEIN_EXIT_RUNTIME;
        } else {
            fprintf(f, "# cell outline of %s; posterior pole (+x end) at %.6f,%.6f\n%s\n", out,
                    cxp + s.a * fac, cyp, nz > 1 ? "x,y,z" : "x,y");
            if (nz == 1)
                for (k = 0; k < 120; k++) {
                    double th = 6.283185307179586 * k / 120;
                    fprintf(f, "%.6f,%.6f\n", cxp + s.a * fac * cos(th), cyp + s.b * fac * sin(th));
                }
            else {
                /* one outline per slice, z in image coordinates (slice index x z step) */
                int z;
                double dz = (s.zhi - s.zlo) / nz;
                for (z = 0; z < nz; z++) {
                    double zz = s.zlo + (z + 0.5) * dz, fz = 1.0 - zz * zz / (s.c * s.c);
                    if (fz <= 0)
                        continue;
                    fz = sqrt(fz);
                    for (k = 0; k < 60; k++) {
                        double th = 6.283185307179586 * k / 60;
                        fprintf(f, "%.6f,%.6f,%.6f\n", cxp + s.a * fz * cos(th), cyp + s.b * fz * sin(th),
                                z * dz);
                    }
                }
            }
            if (skein_tool_afile_commit(&af) != 0) {
                fprintf(stderr, "skein synth: cannot write %s: %s\n", bout, strerror(errno));
                rc = SKEIN_EXIT_RUNTIME;
            }
        }
    }
    if (!rc) {
        fprintf(stderr, "skein synth: %dx%dx%d x %d frames, pixel %.3g um, dt %.3g s -> %s\n", nx, ny,
                nz, frames, px, dt, out);
        if (!csv)
            fprintf(stderr, "skein synth: rigid rotation w = %.4g rad/s about an axis at phi = %.4g deg "
                            "to the long axis; expected theta = %.4g deg, handedness %s "
                            "(posterior = +x end at %.4f,%.4f)\n",
                    s.w, s.phi * 180 / 3.14159265358979323846, 90 - fabs(s.phi * 180 / 3.14159265358979323846),
                    fabs(s.w * cos(s.phi)) <= 1e-9 * fabs(s.w) ? "undefined (no rotation about the long axis)"
                    : s.w * cos(s.phi) > 0 ? "+1" : "-1", cxp + s.a, cyp);
    }
    free(img);
    free(pos);
    free_flow(&s);
    return rc;
}
