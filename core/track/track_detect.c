/* DoG spot detector, 2D and 3D, following Fiji TrackMate's DogDetector (imglib2 Gauss3,
 * DifferenceOfGaussian.computeSigmas, LocalExtrema.MaximumCheck, SubpixelLocalization) so
 * our spots can be compared with TrackMate's one to one (tracking.md). */
#include <math.h>
#include <string.h>
#include "skein_track.h"
#include "skein_la.h"
#include "skein_port.h"
#include "../base/elem.h"

void skein_track_detect_params_default(skein_track_detect_params *p)
{
    if (!p)
        return;
    p->radius = 1.0;
    p->threshold = 0.0;
    p->median = 0;
    p->subpixel = 1;
    p->cal[0] = p->cal[1] = p->cal[2] = 1.0;
}

static int params_ok(const skein_track_detect_params *p)
{
    int d;
    if (!(p->radius > 0) || !isfinite(p->radius) || !isfinite(p->threshold))
        return 0;
    for (d = 0; d < 3; d++)
        if (!(p->cal[d] > 0) || !isfinite(p->cal[d]))
            return 0;
    return 1;
}

skein_status skein_track_dog_sigmas(const skein_track_detect_params *p, int ndim,
                                    double sig_small[3], double sig_large[3], int half_small[3],
                                    int half_large[3])
{
    /* imglib2 computeSigmas(imageSigma 0.5, minf 2): the smaller sigma is at least 1 px,
     * the ratio k is kept, and the assumed 0.5 px blur of the image is taken off. */
    const double img_sigma = 0.5, minf = 2.0;
    double sigma, s1, s2, k;
    int d;
    if (!p || !sig_small || !sig_large || !half_small || !half_large || (ndim != 2 && ndim != 3) ||
        !params_ok(p))
        return SKEIN_ERR_ARG;
    sigma = p->radius / sqrt((double)ndim);
    s1 = 0.9 * sigma;
    s2 = 1.1 * sigma;
    k = s2 / s1;
    for (d = 0; d < 3; d++) {
        double a = s1 / p->cal[d], b;
        if (a < minf * img_sigma)
            a = minf * img_sigma;
        b = k * a;
        sig_small[d] = sqrt(a * a - img_sigma * img_sigma);
        sig_large[d] = sqrt(b * b - img_sigma * img_sigma);
        half_small[d] = (int)(3.0 * sig_small[d] + 0.5) + 1;
        if (half_small[d] < 2)
            half_small[d] = 2;
        half_large[d] = (int)(3.0 * sig_large[d] + 0.5) + 1;
        if (half_large[d] < 2)
            half_large[d] = 2;
    }
    return SKEIN_OK;
}

/* Mirror without repeating the edge sample (imglib2 extendMirrorSingle): -1 -> 1. */
static long mirror(long i, long n)
{
    long period;
    if (n == 1)
        return 0;
    period = 2 * (n - 1);
    i %= period;
    if (i < 0)
        i += period;
    return i < n ? i : period - i;
}

static void half_kernel(double sigma, int len, double *k)
{
    double sum;
    int x;
    k[0] = 1.0;
    for (x = 1; x < len; x++)
        k[x] = skein_exp(-(double)(x * x) / (2.0 * sigma * sigma));
    sum = 0.5 * k[0];
    for (x = 1; x < len; x++)
        sum += k[x];
    sum *= 2.0;
    for (x = 0; x < len; x++)
        k[x] /= sum;
}

/* In-place 1D convolution of lines [l0, l1) along axis `ax` of img with a symmetric half
 * kernel; each line is copied first so the pass can overwrite it. Lines are independent, so
 * the result does not depend on how they are split between workers. */
static void convolve_lines(float *img, int nx, int ny, int nz, int ax, const double *k, int len,
                           double *line, long l0, long l1)
{
    long n = ax == 0 ? nx : ax == 1 ? ny : nz;
    long stride = ax == 0 ? 1 : ax == 1 ? nx : (long)nx * ny;
    long l, i;
    int t;
    (void)nz;
    for (l = l0; l < l1; l++) {
        long base;
        if (ax == 0)
            base = l * nx;
        else if (ax == 1)
            base = (l / nx) * (long)nx * ny + (l % nx);
        else
            base = l;
        for (i = 0; i < n; i++)
            line[i] = img[base + i * stride];
        for (i = 0; i < n; i++) {
            double acc = k[0] * line[i];
            if (i - (len - 1) >= 0 && i + (len - 1) < n) {
                for (t = 1; t < len; t++)
                    acc += k[t] * (line[i - t] + line[i + t]);
            } else {
                for (t = 1; t < len; t++)
                    acc += k[t] * (line[mirror(i - t, n)] + line[mirror(i + t, n)]);
            }
            img[base + i * stride] = (float)acc;
        }
    }
}

typedef struct conv_job {
    float *img;
    int nx, ny, nz, ax, len;
    const double *k;
    skein_track_detect_ws *ws;
} conv_job;

static void conv_range(void *ctx, size_t b, size_t e, int worker)
{
    conv_job *j = (conv_job *)ctx;
    convolve_lines(j->img, j->nx, j->ny, j->nz, j->ax, j->k, j->len, j->ws->line[worker], (long)b,
                   (long)e);
}

static skein_status convolve_axis(float *img, int nx, int ny, int nz, int ax, const double *k,
                                  int len, skein_track_detect_ws *ws)
{
    conv_job j;
    long n = ax == 0 ? nx : ax == 1 ? ny : nz;
    j.img = img;
    j.nx = nx;
    j.ny = ny;
    j.nz = nz;
    j.ax = ax;
    j.len = len;
    j.k = k;
    j.ws = ws;
    return skein_port_parallel_for((size_t)((long)nx * ny * nz / n), conv_range, &j);
}

static void sort9(float *v, int n)
{
    int i, j;
    for (i = 1; i < n; i++) {
        float x = v[i];
        for (j = i - 1; j >= 0 && v[j] > x; j--)
            v[j + 1] = v[j];
        v[j + 1] = x;
    }
}

/* 3x3 median within each plane, mirror border. */
static void median3(const float *in, float *out, int nx, int ny, int nz)
{
    int x, y, z, dx, dy;
    float w[9];
    for (z = 0; z < nz; z++)
        for (y = 0; y < ny; y++)
            for (x = 0; x < nx; x++) {
                int m = 0;
                for (dy = -1; dy <= 1; dy++)
                    for (dx = -1; dx <= 1; dx++)
                        w[m++] = in[((long)z * ny + mirror(y + dy, ny)) * nx + mirror(x + dx, nx)];
                sort9(w, 9);
                out[((long)z * ny + y) * nx + x] = w[4];
            }
}

static double at(const float *img, int nx, int ny, int nz, long x, long y, long z)
{
    return img[((long)mirror(z, nz) * ny + mirror(y, ny)) * nx + mirror(x, nx)];
}

/* imglib2 SubpixelLocalization.refinePeak with allowMaximaTolerance (0.01 per move),
 * canMoveOutside and returnInvalidPeaks: quadratic fit -H^-1 g from central differences;
 * an offset beyond 0.5 + 0.01 x moves moves the fit centre one pixel, at most 10 moves;
 * a peak that never settles keeps its integer position. */
static void refine(const float *dog, int nx, int ny, int nz, int ndim, const long pk[3], double pos[3])
{
    long c[3];
    int moves = 0, stable = 0, d, e;
    double off[3] = {0, 0, 0};
    c[0] = pk[0];
    c[1] = pk[1];
    c[2] = pk[2];
    /* imglib2 refines only peaks whose 3^n neighbourhood lies inside the image; a peak on
     * the border is returned at its integer position (as TrackMate reports it). */
    if (pk[0] < 1 || pk[0] > nx - 2 || pk[1] < 1 || pk[1] > ny - 2 ||
        (ndim == 3 && (pk[2] < 1 || pk[2] > nz - 2)))
        moves = 10;
    while (!stable && moves < 10) {
        double g[3], H[9], v0;
        int ipiv[3];
        long q[3];
        v0 = at(dog, nx, ny, nz, c[0], c[1], c[2]);
        for (d = 0; d < ndim; d++) {
            double vp, vm;
            q[0] = c[0]; q[1] = c[1]; q[2] = c[2];
            q[d] = c[d] + 1;
            vp = at(dog, nx, ny, nz, q[0], q[1], q[2]);
            q[d] = c[d] - 1;
            vm = at(dog, nx, ny, nz, q[0], q[1], q[2]);
            g[d] = 0.5 * (vp - vm);
            H[d * ndim + d] = vp - 2.0 * v0 + vm;
            for (e = d + 1; e < ndim; e++) {
                double pp, pm, mp, mm;
                q[0] = c[0]; q[1] = c[1]; q[2] = c[2];
                q[d] = c[d] + 1; q[e] = c[e] + 1;
                pp = at(dog, nx, ny, nz, q[0], q[1], q[2]);
                q[e] = c[e] - 1;
                pm = at(dog, nx, ny, nz, q[0], q[1], q[2]);
                q[d] = c[d] - 1;
                mm = at(dog, nx, ny, nz, q[0], q[1], q[2]);
                q[e] = c[e] + 1;
                mp = at(dog, nx, ny, nz, q[0], q[1], q[2]);
                H[d * ndim + e] = H[e * ndim + d] = 0.25 * (pp - pm - mp + mm);
            }
        }
        if (skein_la_dgetrf(ndim, H, ndim, ipiv) != SKEIN_OK)
            break; /* flat or degenerate neighbourhood: keep the integer peak */
        for (d = 0; d < ndim; d++)
            off[d] = -g[d];
        if (skein_la_dgetrs(ndim, 1, H, ndim, ipiv, off, ndim) != SKEIN_OK)
            break;
        stable = 1;
        for (d = 0; d < ndim; d++) {
            double thr = 0.5 + moves * 0.01;
            if (off[d] > thr) {
                c[d]++;
                stable = 0;
            } else if (off[d] < -thr) {
                c[d]--;
                stable = 0;
            }
        }
        if (!stable)
            moves++;
    }
    for (d = 0; d < 3; d++)
        pos[d] = (double)pk[d];
    if (stable)
        for (d = 0; d < ndim; d++)
            pos[d] = (double)c[d] + off[d];
}

skein_status skein_track_detect(const skein_track_detect_params *p, const float *img, int nx,
                                int ny, int nz, int frame, long first_id,
                                skein_track_detect_ws *ws, skein_track_spot *out, long max_out,
                                long *n_out)
{
    double ss[3], sl[3];
    int hs[3], hl[3], ndim, ax;
    long nv, i, count = 0;
    float thr;
    skein_status st = SKEIN_OK;
    int x, y, z;
    if (!p || !img || !ws || !n_out || (!out && max_out > 0) || max_out < 0 || nx < 3 || ny < 3 ||
        nz < 1 || frame < 0 || !params_ok(p))
        return SKEIN_ERR_ARG;
    *n_out = 0;
    nv = (long)nx * ny * nz;
    if ((double)nx * ny * nz > (double)SKEIN_TRACK_MAX_VOXELS || nx > SKEIN_TRACK_MAX_LINE ||
        ny > SKEIN_TRACK_MAX_LINE || nz > SKEIN_TRACK_MAX_LINE)
        return SKEIN_ERR_LIMIT;
    ndim = nz > 1 ? 3 : 2;
    st = skein_track_dog_sigmas(p, ndim, ss, sl, hs, hl);
    if (st != SKEIN_OK)
        return st;
    for (ax = 0; ax < ndim; ax++)
        if (hs[ax] > SKEIN_TRACK_MAX_KERNEL || hl[ax] > SKEIN_TRACK_MAX_KERNEL)
            return SKEIN_ERR_LIMIT;
    for (i = 0; i < nv; i++)
        if (!isfinite(img[i]))
            return SKEIN_ERR_NAN;
    if (p->median)
        median3(img, ws->a, nx, ny, nz);
    else
        memcpy(ws->a, img, (size_t)nv * sizeof(float));
    memcpy(ws->b, ws->a, (size_t)nv * sizeof(float));
    memcpy(ws->c, ws->a, (size_t)nv * sizeof(float));
    for (ax = 0; ax < ndim; ax++) {
        half_kernel(ss[ax], hs[ax], ws->kernel);
        st = convolve_axis(ws->b, nx, ny, nz, ax, ws->kernel, hs[ax], ws);
        if (st != SKEIN_OK)
            return st;
        half_kernel(sl[ax], hl[ax], ws->kernel);
        st = convolve_axis(ws->c, nx, ny, nz, ax, ws->kernel, hl[ax], ws);
        if (st != SKEIN_OK)
            return st;
    }
    for (i = 0; i < nv; i++)
        ws->c[i] = ws->b[i] - ws->c[i];
    /* Peaks: value >= threshold and no strictly larger neighbour in the 3^ndim box. Only
     * in-image neighbours: with a single mirror the outside ones repeat inside ones. */
    thr = (float)p->threshold;
    for (z = 0; z < nz; z++)
        for (y = 0; y < ny; y++)
            for (x = 0; x < nx; x++) {
                const float *dog = ws->c;
                float v = dog[((long)z * ny + y) * nx + x];
                int dz, dy, dx, ok = 1;
                if (!(v >= thr))
                    continue;
                for (dz = (ndim == 3 ? -1 : 0); dz <= (ndim == 3 ? 1 : 0) && ok; dz++) {
                    int zz = z + dz;
                    if (zz < 0 || zz >= nz)
                        continue;
                    for (dy = -1; dy <= 1 && ok; dy++) {
                        int yy = y + dy;
                        if (yy < 0 || yy >= ny)
                            continue;
                        for (dx = -1; dx <= 1; dx++) {
                            int xx = x + dx;
                            if (xx < 0 || xx >= nx || (dx == 0 && dy == 0 && dz == 0))
                                continue;
                            if (dog[((long)zz * ny + yy) * nx + xx] > v) {
                                ok = 0;
                                break;
                            }
                        }
                    }
                }
                if (!ok)
                    continue;
                if (count >= max_out) {
                    st = SKEIN_ERR_LIMIT;
                    count++;
                    continue;
                }
                {
                    long pk[3];
                    double pos[3];
                    skein_track_spot *s = &out[count];
                    pk[0] = x;
                    pk[1] = y;
                    pk[2] = z;
                    if (p->subpixel)
                        refine(ws->c, nx, ny, nz, ndim, pk, pos);
                    else {
                        pos[0] = x;
                        pos[1] = y;
                        pos[2] = z;
                    }
                    s->id = first_id + count;
                    s->frame = frame;
                    s->x = pos[0] * p->cal[0];
                    s->y = pos[1] * p->cal[1];
                    s->z = ndim == 3 ? pos[2] * p->cal[2] : 0.0;
                    s->quality = v;
                }
                count++;
            }
    *n_out = count < max_out ? count : max_out;
    return st;
}

skein_status skein_track_subpixel_histogram(const skein_track_spot *s, long n, const double cal[3],
                                            int nbins, long *hx, long *hy)
{
    long i;
    int b;
    if ((!s && n > 0) || n < 0 || !cal || nbins < 1 || !hx || !hy || !(cal[0] > 0) || !(cal[1] > 0))
        return SKEIN_ERR_ARG;
    for (b = 0; b < nbins; b++)
        hx[b] = hy[b] = 0;
    for (i = 0; i < n; i++) {
        double fx = s[i].x / cal[0], fy = s[i].y / cal[1];
        int bx, by;
        fx -= floor(fx);
        fy -= floor(fy);
        bx = (int)(fx * nbins);
        by = (int)(fy * nbins);
        if (bx >= nbins)
            bx = nbins - 1;
        if (by >= nbins)
            by = nbins - 1;
        hx[bx]++;
        hy[by]++;
    }
    return SKEIN_OK;
}
