/* Tracking benchmarks (make bench; numbers in docs/validation.md (tracking section)):
 *  1. DoG detection time per frame: 2D 512x512 and 3D 256x256x16, 400 blobs;
 *  2. LAP linking (frame-to-frame, then gap closing) and the nn linker on random-walk scenes of
 *     200..1000 tracers x 100 frames; the fraction of true links recovered. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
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
    bench_link(200, 100, lws);
    if (1000L * 100 <= SKEIN_TRACK_MAX_SPOTS)
        bench_link(1000, 100, lws);
    free(dws);
    free(lws);
    return 0;
}
