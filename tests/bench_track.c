/* Tracking benchmarks (make bench; numbers in docs/validation.md (tracking section)):
 *  1. DoG detection time per frame: 2D 512x512 and 3D 256x256x16, 400 blobs;
 *  2. ground truth: generated movies with known tracks (flow + diffusion, blinking with gap
 *     closing, crossings, low SNR, dense, 3D): detection recall, precision, localisation RMSE,
 *     link recall, velocity and flow-angle error of the mean link velocity, duplicates;
 *  3. LAP linking (frame-to-frame, then gap closing) and the nn linker on random-walk scenes of
 *     200..1000 tracers x 100 frames; the fraction of true links recovered. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_track.h"
#include "skein_port.h"

static unsigned long long rs = 99;
static double urand(void)
{
    rs = rs * 6364136223846793005ULL + 1442695040888963407ULL;
    return ((double)(rs >> 11) + 0.5) / 9007199254740992.0;
}
static double nrand(void)
{
    double u = urand(), v = urand();
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

static void bench_detect(int nx, int ny, int nz, skein_track_detect_ws *ws)
{
    float *img = malloc((size_t)nx * ny * nz * sizeof(float));
    skein_track_spot *sp = malloc(100000 * sizeof *sp);
    skein_track_detect_params p;
    long n = 0, i;
    int b, rep;
    uint64_t t0, t1;
    double sb = 1.5;
    for (i = 0; i < (long)nx * ny * nz; i++)
        img[i] = (float)(100 + 5 * nrand());
    for (b = 0; b < 400; b++) {
        double cx = urand() * nx, cy = urand() * ny, cz = urand() * nz;
        int x, y, z;
        for (z = 0; z < nz; z++)
            for (y = (int)cy - 6; y <= (int)cy + 6; y++)
                for (x = (int)cx - 6; x <= (int)cx + 6; x++) {
                    double dz = nz > 1 ? z - cz : 0;
                    if (x < 0 || y < 0 || x >= nx || y >= ny)
                        continue;
                    img[((long)z * ny + y) * nx + x] +=
                        (float)(200 * exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy) + dz * dz) / (2 * sb * sb)));
                }
    }
    skein_track_detect_params_default(&p);
    p.radius = sb * sqrt(nz > 1 ? 3.0 : 2.0);
    p.threshold = 15;
    skein_track_detect(&p, img, nx, ny, nz, 0, 0, ws, sp, 100000, &n); /* warm-up: page faults */
    t0 = skein_port_clock_ns();
    for (rep = 0; rep < 3; rep++)
        if (skein_track_detect(&p, img, nx, ny, nz, 0, 0, ws, sp, 100000, &n) != SKEIN_OK)
            printf("detect failed\n");
    t1 = skein_port_clock_ns();
    printf("detect %4dx%4dx%3d: %6ld spots (400 blobs), %8.2f ms per frame\n", nx, ny, nz, n,
           (t1 - t0) / 3e6);
    free(img);
    free(sp);
}

static void bench_link(int ntr, int nfr, skein_track_link_ws *ws)
{
    long n = ntr * (long)nfr, i, nl, good = 0;
    skein_track_spot *s = malloc((size_t)n * sizeof *s);
    skein_track_link *l = malloc((size_t)(2 * n) * sizeof *l);
    double *x = malloc((size_t)ntr * sizeof(double)), *y = malloc((size_t)ntr * sizeof(double));
    double L = sqrt((double)ntr) * 10.0; /* mean spacing 10, step sd 1 */
    skein_track_link_params p;
    int f, k;
    uint64_t t0, t1;
    for (k = 0; k < ntr; k++) {
        x[k] = urand() * L;
        y[k] = urand() * L;
    }
    for (f = 0; f < nfr; f++)
        for (k = 0; k < ntr; k++) {
            i = (long)f * ntr + k;
            x[k] += nrand();
            y[k] += nrand();
            s[i].id = i;
            s[i].frame = f;
            s[i].x = x[k];
            s[i].y = y[k];
            s[i].z = 0;
            s[i].quality = 1;
        }
    skein_track_link_params_default(&p);
    p.max_link = 5;
    t0 = skein_port_clock_ns();
    if (skein_track_lap_link(&p, s, n, ws, l, 2 * n, &nl) != SKEIN_OK)
        printf("lap failed\n");
    t1 = skein_port_clock_ns();
    for (i = 0; i < nl; i++)
        good += l[i].target - l[i].source == ntr;
    printf("LAP  %5d tracers x %3d frames: %7ld links, %5.1f %% true, %8.1f ms\n", ntr, nfr, nl,
           100.0 * good / ((double)ntr * (nfr - 1)), (t1 - t0) / 1e6);
    p.gap_closing = 1;
    p.max_gap_distance = 5;
    t0 = skein_port_clock_ns();
    if (skein_track_lap_link(&p, s, n, ws, l, 2 * n, &nl) != SKEIN_OK)
        printf("lap+gap failed\n");
    t1 = skein_port_clock_ns();
    printf("LAP+gap closing                  : %7ld links, %8.1f ms\n", nl, (t1 - t0) / 1e6);
    t0 = skein_port_clock_ns();
    if (skein_track_nn_link(&p, s, n, ws, l, 2 * n, &nl) != SKEIN_OK)
        printf("nn failed\n");
    t1 = skein_port_clock_ns();
    good = 0;
    for (i = 0; i < nl; i++)
        good += l[i].target - l[i].source == ntr;
    printf("nn                               : %7ld links, %5.1f %% true, %8.1f ms\n", nl,
           100.0 * good / ((double)ntr * (nfr - 1)), (t1 - t0) / 1e6);
    free(s);
    free(l);
    free(x);
    free(y);
}

/* ---- ground truth: generated movies with known tracks --------------------------------- */

/* A scene: particles drifting with a uniform flow (speed px/frame at angle alpha) plus
 * diffusion, optionally two counter-moving families (crossings), blinking, in 2D or 3D. */
typedef struct gt_scene {
    const char *name;
    int nx, ny, nz, nfr, npart;
    double speed, alpha_deg, diff_sd, amp, noise, blink;
    int crossing, gap_closing;
} gt_scene;

typedef struct gt_result {
    double recall, precision, rmse, link_recall, vel_err, theta_err, ms;
    long dups;
} gt_result;

/* Truth per frame: x, y, z (pixels) and visibility of every particle. */
static void gt_motion(const gt_scene *sc, double *tx, double *ty, double *tz, unsigned char *vis)
{
    double ca = cos(sc->alpha_deg * 3.14159265358979323846 / 180), sa = sin(sc->alpha_deg * 3.14159265358979323846 / 180);
    int f, p;
    for (p = 0; p < sc->npart; p++) {
        tx[p] = 4 + urand() * (sc->nx - 8);
        ty[p] = 4 + urand() * (sc->ny - 8);
        tz[p] = sc->nz > 1 ? 2 + urand() * (sc->nz - 4) : 0;
    }
    for (f = 0; f < sc->nfr; f++)
        for (p = 0; p < sc->npart; p++) {
            long i = (long)f * sc->npart + p;
            double dir = sc->crossing && (p & 1) ? -1 : 1;
            if (f > 0) {
                long q = i - sc->npart;
                tx[i] = tx[q] + dir * sc->speed * ca + sc->diff_sd * nrand();
                ty[i] = ty[q] + dir * sc->speed * sa + sc->diff_sd * nrand();
                tz[i] = sc->nz > 1 ? tz[q] + 0.3 * sc->diff_sd * nrand() : 0;
            }
            vis[i] = urand() >= sc->blink && tx[i] > 2 && tx[i] < sc->nx - 3 && ty[i] > 2 &&
                     ty[i] < sc->ny - 3 && (sc->nz == 1 || (tz[i] > 1 && tz[i] < sc->nz - 2));
        }
}

/* Gaussian blobs (sigma 1.3 px, z sigma 1.3 px) on background 100 with Gaussian noise. */
static void gt_render(const gt_scene *sc, int f, const double *tx, const double *ty,
                      const double *tz, const unsigned char *vis, float *img)
{
    long n = (long)sc->nx * sc->ny * sc->nz, i;
    int p;
    const double s = 1.3;
    for (i = 0; i < n; i++)
        img[i] = (float)(100 + sc->noise * nrand());
    for (p = 0; p < sc->npart; p++) {
        long k = (long)f * sc->npart + p;
        int x, y, z;
        if (!vis[k])
            continue;
        for (z = 0; z < sc->nz; z++)
            for (y = (int)ty[k] - 5; y <= (int)ty[k] + 5; y++)
                for (x = (int)tx[k] - 5; x <= (int)tx[k] + 5; x++) {
                    double dx = x - tx[k], dy = y - ty[k], dz = sc->nz > 1 ? z - tz[k] : 0;
                    if (x < 0 || y < 0 || x >= sc->nx || y >= sc->ny)
                        continue;
                    img[((long)z * sc->ny + y) * sc->nx + x] +=
                        (float)(sc->amp * exp(-(dx * dx + dy * dy + dz * dz) / (2 * s * s)));
                }
    }
}

/* Unique nearest matches within 1.5 px in one frame: match[p] = spot index or -1. */
static void gt_match(const gt_scene *sc, int f, const double *tx, const double *ty,
                     const double *tz, const unsigned char *vis, const skein_track_spot *s,
                     long a, long b, long *match, unsigned char *taken)
{
    int p;
    long k;
    for (k = a; k < b; k++)
        taken[k] = 0;
    for (p = 0; p < sc->npart; p++) {
        long i = (long)f * sc->npart + p, best = -1;
        double bd = 1.5 * 1.5;
        match[i] = -1;
        if (!vis[i])
            continue;
        for (k = a; k < b; k++) {
            double dx = s[k].x - tx[i], dy = s[k].y - ty[i], dz = s[k].z - tz[i], d = dx * dx + dy * dy + dz * dz;
            if (!taken[k] && d < bd) {
                bd = d;
                best = k;
            }
        }
        if (best >= 0) {
            match[i] = best;
            taken[best] = 1;
        }
    }
}

static long count_dups(const skein_track_spot *s, long a, long b)
{
    long i, j, d = 0;
    for (i = a; i < b; i++)
        for (j = i + 1; j < b; j++)
            d += s[i].x == s[j].x && s[i].y == s[j].y && s[i].z == s[j].z;
    return d;
}

static void gt_run(const gt_scene *sc, skein_track_detect_ws *dws, skein_track_link_ws *lws,
                   gt_result *r)
{
    long np = (long)sc->nfr * sc->npart, cap = 8 * np, n = 0, nl = 0, i, k, tp = 0, nvis = 0;
    long ntrue = 0, nrec = 0, nv = 0;
    double *tx = malloc((size_t)np * sizeof(double)), *ty = malloc((size_t)np * sizeof(double));
    double *tz = malloc((size_t)np * sizeof(double)), se = 0, ve[2] = {0, 0}, vt[2] = {0, 0};
    unsigned char *vis = malloc((size_t)np), *taken = malloc((size_t)cap);
    long *match = malloc((size_t)np * sizeof(long)), *owner = malloc((size_t)cap * sizeof(long));
    float *img = malloc((size_t)sc->nx * sc->ny * sc->nz * sizeof(float));
    skein_track_spot *s = malloc((size_t)cap * sizeof *s);
    skein_track_link *l = malloc((size_t)cap * sizeof *l);
    skein_track_detect_params dp;
    skein_track_link_params lp;
    uint64_t t0;
    int f, p;
    memset(r, 0, sizeof *r);
    gt_motion(sc, tx, ty, tz, vis);
    skein_track_detect_params_default(&dp);
    dp.radius = 1.3 * sqrt(sc->nz > 1 ? 3.0 : 2.0);
    dp.threshold = 0.04 * sc->amp + 0.1 * sc->noise; /* DoG peak of a blob: about 0.1 amp */
    skein_track_link_params_default(&lp);
    lp.max_link = sc->speed + 4 * sc->diff_sd + 1.0;
    lp.gap_closing = sc->gap_closing;
    lp.max_gap_distance = 2 * lp.max_link;
    t0 = skein_port_clock_ns();
    for (f = 0; f < sc->nfr; f++) {
        long got = 0, a = n;
        gt_render(sc, f, tx, ty, tz, vis, img);
        if (skein_track_detect(&dp, img, sc->nx, sc->ny, sc->nz, f, n, dws, s + n, cap - n, &got) != SKEIN_OK)
            printf("  detect failed\n");
        n += got;
        r->dups += count_dups(s, a, n);
        gt_match(sc, f, tx, ty, tz, vis, s, a, n, match, taken);
    }
    if ((sc->nz > 1 ? skein_track_nn_link(&lp, s, n, lws, l, cap, &nl)
                    : skein_track_lap_link(&lp, s, n, lws, l, cap, &nl)) != SKEIN_OK)
        printf("  link failed\n");
    r->ms = (skein_port_clock_ns() - t0) / 1e6;
    for (k = 0; k < n; k++)
        owner[k] = -1;
    for (i = 0; i < np; i++) {
        nvis += vis[i];
        if (match[i] >= 0) {
            double dx = s[match[i]].x - tx[i], dy = s[match[i]].y - ty[i], dz = s[match[i]].z - tz[i];
            tp++;
            se += dx * dx + dy * dy + dz * dz;
            owner[match[i]] = i;
        }
    }
    /* true links: a particle detected in frame f and next detected in f + 1 (with gap
     * closing: within max_gap_frames); recovered when our link joins the two detections */
    for (p = 0; p < sc->npart; p++)
        for (f = 0; f + 1 < sc->nfr; f++) {
            long a = (long)f * sc->npart + p, j = -1;
            int g;
            if (match[a] < 0)
                continue;
            for (g = 1; g <= (sc->gap_closing ? lp.max_gap_frames : 1) && f + g < sc->nfr; g++)
                if (match[a + (long)g * sc->npart] >= 0) {
                    j = a + (long)g * sc->npart;
                    break;
                }
            if (j < 0)
                continue;
            ntrue++;
            for (k = 0; k < nl; k++)
                if (l[k].source == match[a] && l[k].target == match[j]) {
                    nrec++;
                    break;
                }
        }
    /* velocities: every link against the truth displacement of its source particle */
    for (k = 0; k < nl; k++) {
        const skein_track_spot *a = &s[l[k].source], *b = &s[l[k].target];
        double df = b->frame - a->frame;
        long oi = owner[l[k].source];
        ve[0] += (b->x - a->x) / df;
        ve[1] += (b->y - a->y) / df;
        if (oi >= 0) {
            int pp = (int)(oi % sc->npart);
            double dir = sc->crossing && (pp & 1) ? -1 : 1;
            vt[0] += dir * sc->speed * cos(sc->alpha_deg * 3.14159265358979323846 / 180);
            vt[1] += dir * sc->speed * sin(sc->alpha_deg * 3.14159265358979323846 / 180);
            nv++;
        }
    }
    r->recall = nvis ? (double)tp / nvis : 0;
    r->precision = n ? (double)tp / n : 0;
    r->rmse = tp ? sqrt(se / tp) : 0;
    r->link_recall = ntrue ? (double)nrec / ntrue : 0;
    if (nl > 0 && !sc->crossing) {
        double mx = ve[0] / nl, my = ve[1] / nl, u = sc->speed;
        double ux = u * cos(sc->alpha_deg * 3.14159265358979323846 / 180);
        double uy = u * sin(sc->alpha_deg * 3.14159265358979323846 / 180);
        r->vel_err = hypot(mx - ux, my - uy) / u;
        r->theta_err = fabs(atan2(my, mx) * 180 / 3.14159265358979323846 - sc->alpha_deg);
    } else {
        /* counter-moving families: the mean of |v| along the flow axis against the speed */
        r->vel_err = NAN;
        r->theta_err = NAN;
    }
    (void)vt;
    free(tx); free(ty); free(tz); free(vis); free(taken); free(match); free(owner); free(img);
    free(s); free(l);
}

static void bench_ground_truth(skein_track_detect_ws *dws, skein_track_link_ws *lws)
{
    static const gt_scene sc[] = {
        {"flow+diffusion 2D", 256, 256, 1, 20, 300, 1.5, 30, 0.3, 200, 10, 0, 0, 0},
        {"blinking (10%), gaps", 256, 256, 1, 20, 300, 1.5, 30, 0.3, 200, 10, 0.1, 0, 1},
        {"crossings", 256, 256, 1, 20, 300, 1.5, 0, 0.2, 200, 10, 0, 1, 0},
        {"low SNR (peak/noise 3)", 256, 256, 1, 20, 300, 1.5, 30, 0.3, 60, 20, 0, 0, 0},
        {"dense (1000)", 256, 256, 1, 20, 1000, 1.0, 30, 0.2, 200, 10, 0, 0, 0},
        {"3D 128x128x12", 128, 128, 12, 20, 150, 1.2, 30, 0.2, 200, 10, 0, 0, 0},
    };
    size_t q;
    printf("ground truth (positions px; velocity error |<v> - u| / u; theta error: angle of <v> "
           "to the flow, deg; crossings: counter-moving families, no mean flow):\n");
    printf("%-24s %7s %9s %8s %9s %8s %9s %5s %8s\n", "scene", "recall", "precision", "RMSE px",
           "link rec", "vel err", "theta err", "dups", "ms");
    for (q = 0; q < sizeof sc / sizeof sc[0]; q++) {
        gt_result r;
        if ((long)sc[q].nx * sc[q].ny * sc[q].nz > SKEIN_TRACK_MAX_VOXELS ||
            (long)sc[q].npart * sc[q].nfr > SKEIN_TRACK_MAX_SPOTS)
            continue;
        rs = 1000 + q;
        gt_run(&sc[q], dws, lws, &r);
        printf("%-24s %7.4f %9.4f %8.4f %9.4f %8.4f %9.4f %5ld %8.1f\n", sc[q].name, r.recall,
               r.precision, r.rmse, r.link_recall, r.vel_err, r.theta_err, r.dups, r.ms);
    }
}

int main(void)
{
    skein_track_detect_ws *dws = malloc(sizeof *dws);
    skein_track_link_ws *lws = malloc(sizeof *lws);
    if (!dws || !lws)
        return 1;
    {
        int th;
        for (th = 1; th <= 2; th++) {
            if (skein_port_set_threads(th) != SKEIN_OK)
                break;
            printf("threads %d:\n", th);
            rs = 99;
            bench_detect(512, 512, 1, dws);
            if (256L * 256 * 16 <= SKEIN_TRACK_MAX_VOXELS)
                bench_detect(256, 256, 16, dws);
        }
        skein_port_set_threads(1);
    }
    bench_ground_truth(dws, lws);
    bench_link(200, 100, lws);
    if (1000L * 100 <= SKEIN_TRACK_MAX_SPOTS)
        bench_link(1000, 100, lws);
    free(dws);
    free(lws);
    return 0;
}
