/* lanes.h (internal to libskein): the fixed-order reduction every vectorised sum of the
 * kernel uses, so a sum has the same bits whatever vector width the compiler picks (SSE2's
 * 2 lanes, AVX2's 4, AVX-512's 8) and whichever compiler builds it.
 *
 * A sum over j = 0 .. n-1 keeps SKEIN_LANES partial sums: term j goes into partial
 * j % SKEIN_LANES, in increasing j (the loop over the lanes of one block is elementwise, so
 * the compiler may vectorise it at any width without reassociating anything), and the
 * partials are combined by the one pairwise tree of skein_lanes_total. Together with
 * -ffp-contract=off (no fused multiply-add the source does not spell) every operation and
 * its order is fixed by the source alone. */
#ifndef SKEIN_LANES_H
#define SKEIN_LANES_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <math.h>

/* Partial sums per reduction: 8 fills one AVX-512 vector, two AVX2 and four SSE2 ones
 * (independent chains that hide the add latency). Changing it changes results. */
#define SKEIN_LANES 8

/* ((p0 + p1) + (p2 + p3)) + ((p4 + p5) + (p6 + p7)). */
static inline double skein_lanes_total(const double *p)
{
    return ((p[0] + p[1]) + (p[2] + p[3])) + ((p[4] + p[5]) + (p[6] + p[7]));
}

/* 1/sqrt(r2), or +0 for r2 == +0 (a coincident pair; r2 is a sum of squares, so never -0),
 * branch-free so that a lane loop calling it vectorises. The reciprocal is computed
 * unconditionally (1/0 = inf, no trap is enabled) and cleared through an integer mask on the
 * bits: the floating-point select `r2 > 0.0 ? 1.0 / sqrt(r2) : 0.0` has the same value for every
 * finite r2, but gcc 12 (default -ftrapping-math) sinks the sqrt and the division into a branch
 * and then gives up vectorising ("control flow in loop"). A NaN r2 gives NaN (the select gave 0). */
static inline double skein_lanes_inv_r(double r2)
{
    const double inv = 1.0 / sqrt(r2);
    uint64_t rb, ib;
    double out;
    memcpy(&rb, &r2, sizeof rb);
    memcpy(&ib, &inv, sizeof ib);
    ib &= (uint64_t)0 - (uint64_t)(rb != 0);
    memcpy(&out, &ib, sizeof out);
    return out;
}

/* p[k] += a[j] for j = k, k + SKEIN_LANES, .. < n (j in increasing order per partial):
 * a run of terms into the partials, elementwise per block so any vector width gives the
 * same bits. Each run starts again at partial 0. */
static inline void skein_lanes_add(int n, const double *a, double *p)
{
    int j = 0, k;
    for (; j + SKEIN_LANES <= n; j += SKEIN_LANES)
        for (k = 0; k < SKEIN_LANES; k++)
            p[k] += a[j + k];
    for (k = 0; j + k < n; k++)
        p[k] += a[j + k];
}

static inline void skein_lanes_zero(double *p)
{
    int k;
    for (k = 0; k < SKEIN_LANES; k++)
        p[k] = 0.0;
}

#endif
