/* make bench: what the kernel's own LU (port/linalg/la_ref.c, the LA=ref backend, whose bits
 * do not depend on the CPU) costs against the linked backend (OpenBLAS by default, whose
 * kernels are picked by CPU at run time, so its bits differ between machines), on the
 * blocks skein factors every step: the per-fiber blocks (4 n real, n = fiber nodes) and the
 * axisymmetric wall's Fourier-mode blocks (3 rings complex). Times are per factor + solve,
 * best of repeats on one thread. */
#include <stdio.h>
#include <string.h>
#include <time.h>
#include "skein.h"
#include "skein_la.h"
#include "skein_port.h"

#include "la_ref_renamed.h"

#define NMAX 256

typedef skein_status (*getrf_fn)(int, double *, int, int *);
typedef skein_status (*getrs_fn)(int, int, const double *, int, const int *, double *, int);

static double a0[2 * NMAX * NMAX], lu[2 * NMAX * NMAX], b[2 * NMAX];
static int ipiv[NMAX];

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void fill(int n, int cplx)
{
    unsigned long s = 11;
    int i, m = (cplx ? 2 : 1) * n * n;
    for (i = 0; i < m; i++) {
        s = s * 6364136223846793005UL + 1442695040888963407UL;
        a0[i] = (double)(s >> 11) / 9007199254740992.0 - 0.5;
    }
    for (i = 0; i < n; i++)
        a0[(cplx ? 2 : 1) * (i + (size_t)i * n)] += 4.0;
}

/* seconds per factor + one solve, best of repeats for >= 0.2 s */
static double time_lu(getrf_fn f, getrs_fn s, int n, int cplx)
{
    double best = 1e30, t0 = now();
    size_t bytes = sizeof(double) * (size_t)(cplx ? 2 : 1) * (size_t)n * (size_t)n;
    int reps = 0;
    while (now() - t0 < 0.2 || reps < 3) {
        double t;
        memcpy(lu, a0, bytes);
        memset(b, 0, sizeof b);
        b[0] = 1.0;
        t = now();
        if (f(n, lu, n, ipiv) != SKEIN_OK || s(n, 1, lu, n, ipiv, b, n) != SKEIN_OK)
            return -1.0;
        t = now() - t;
        if (t < best)
            best = t;
        reps++;
    }
    return best;
}

static void row(const char *label, int n, int cplx)
{
    double tb, tr;
    fill(n, cplx);
    tb = cplx ? time_lu(skein_la_zgetrf, skein_la_zgetrs, n, 1) : time_lu(skein_la_dgetrf, skein_la_dgetrs, n, 0);
    tr = cplx ? time_lu(ref_zgetrf, ref_zgetrs, n, 1) : time_lu(ref_dgetrf, ref_dgetrs, n, 0);
    printf("  %-34s %4d %12.2f %12.2f %8.2fx\n", label, n, 1e6 * tb, 1e6 * tr, tr / tb);
}

int main(void)
{
    skein_port_set_threads(1);
    printf("small LU, factor + solve (linked backend '%s' vs the kernel's own, us)\n",
           skein_build_info()->linalg);
    printf("  %-34s %4s %12s %12s %9s\n", "block", "n", "backend", "own", "own/back");
    row("fiber block, 16 nodes (4n real)", 64, 0);
    row("fiber block, 32 nodes (4n real)", 128, 0);
    row("fiber block, 64 nodes (4n real)", 256, 0);
    row("wall mode, 25 rings (3nr complex)", 75, 1);
    row("wall mode, 40 rings (3nr complex)", 120, 1);
    row("wall mode, 80 rings (3nr complex)", 240, 1);
    return 0;
}
