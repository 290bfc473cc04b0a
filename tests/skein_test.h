/* Shared test support. Include after <stdarg.h>, <stddef.h>, <setjmp.h> and <cmocka.h>.
 * Every test binary links with -Wl,--wrap=malloc,calloc,realloc,free: any allocation made
 * by the process's own code (the core, the tools library, the test) fails the test, unless
 * the test asks for heap explicitly with skein_test_alloc(). Shared libraries (libc, cmocka,
 * OpenBLAS) are not affected. */
#ifndef SKEIN_TEST_H
#define SKEIN_TEST_H

#include <math.h>
#include <stddef.h>

/* Heap for the test's own large buffers (zeroed); fails the test when out of memory. */
void *skein_test_alloc(size_t bytes);
void skein_test_free(void *p);

/* Host-side code under test (tools/: config parser, file I/O) may allocate: a test of such
 * code calls skein_test_allow_heap(1) and should reset it with (0) before calling the core. */
void skein_test_allow_heap(int allow);

/* Number of wrapped allocations attempted since start (each also fails the test). */
unsigned long skein_test_alloc_violations(void);

/* xyz[3k..3k+2] = (x[k], y[k], z[k]) for k < n: SoA (anchors, normals) to interleaved. */
void skein_test_interleave(size_t n, const double *x, const double *y, const double *z, double *xyz);

/* The small coupled test bed of test_determinism and test_nucleus: 30 fibers x 12 nodes on the
 * Fibonacci lattice of a sphere of radius 2, wall 600 nodes, sigma 0.05, GMRES 1e-9, dt 0.5 up
 * to 2, no perturbation: skein_cell_params_default, then these. */
struct skein_cell_params;
void skein_test_bed30_params(struct skein_cell_params *p);

/* Relative error |a-b| / max(|b|, floor). */
double skein_test_relerr(double a, double b, double floor_);

/* Assert |a - b| <= tol with a message printing both values. */
#define SKEIN_ASSERT_NEAR(a, b, tol)                                                       \
    do {                                                                                   \
        double sk_a_ = (a), sk_b_ = (b), sk_t_ = (tol);                                     \
        if (!(fabs(sk_a_ - sk_b_) <= sk_t_))                                               \
            fail_msg("%s = %.17g, expected %s = %.17g within %.3g (diff %.3g)", #a, sk_a_,  \
                     #b, sk_b_, sk_t_, fabs(sk_a_ - sk_b_));                               \
    } while (0)

#define SKEIN_ASSERT_OK(expr)                                                              \
    do {                                                                                   \
        int sk_s_ = (int)(expr);                                                           \
        if (sk_s_ != 0)                                                                    \
            fail_msg("%s returned %d", #expr, sk_s_);                                       \
    } while (0)

#endif
