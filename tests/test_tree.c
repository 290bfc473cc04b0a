/* Treecode sums (skein_tree.h) against the direct kernels: error falling with the degree,
 * the tolerance-derived parameters meeting their tolerance, stresslet with and without the
 * per-target subtraction, flat and coincident point sets, bit identity for 1 and 2 threads,
 * the size query, and argument errors. Allocation-free: the memory is the test's. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_test.h"
#include "random_rods.h"

#define N 6144
#define NT 4096

static double sx[N], sy[N], sz[N], fx[N], fy[N], fz[N], nx[N], ny[N], nz[N];
static double tx[NT], ty[NT], tz[NT], cx[NT], cy[NT], cz[NT];
static double ux[NT], uy[NT], uz[NT], vx[NT], vy[NT], vz[NT];
static double mem[SKEIN_TREE_BYTES_MAX(NT, N) / sizeof(double) + 1];

static unsigned long seed = 1;
static double urand(void)
{
    return rods_urand(&seed);
}

/* Fiber-like sources: straight rods of 32 nodes, length 1, in a ball of radius 2.5 (the
 * sim's node sets), and targets: half on the rods, half scattered. */
static void fill(int flat)
{
    int i;
    seed = 7;
    rods_fill(&seed, N, 2.5, flat, sx, sy, sz);
    for (i = 0; i < N; i++) {
        fx[i] = urand(); fy[i] = urand(); fz[i] = urand();
        nx[i] = urand(); ny[i] = urand(); nz[i] = urand();
    }
    for (i = 0; i < NT; i++) {
        if (i % 2) {
            tx[i] = sx[(7 * i) % N]; ty[i] = sy[(7 * i) % N]; tz[i] = sz[(7 * i) % N];
        } else {
            tx[i] = 6 * urand(); ty[i] = 6 * urand(); tz[i] = flat ? 0.0 : 6 * urand();
        }
        cx[i] = urand(); cy[i] = urand(); cz[i] = urand();
    }
}

static void zero(double *a, double *b, double *c)
{
    memset(a, 0, NT * sizeof *a);
    memset(b, 0, NT * sizeof *b);
    memset(c, 0, NT * sizeof *c);
}

/* relative 2-norm difference of u against the direct v */
static double relerr(void)
{
    double e = 0, m = 0;
    int i;
    for (i = 0; i < NT; i++) {
        double a = ux[i] - vx[i], b = uy[i] - vy[i], c = uz[i] - vz[i];
        e += a * a + b * b + c * c;
        m += vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
    }
    return sqrt(e / m);
}

static double stokeslet_err(const skein_tree_params *p)
{
    zero(ux, uy, uz);
    SKEIN_ASSERT_OK(skein_tree_stokeslet_sum(p, mem, sizeof mem, NT, tx, ty, tz, N, sx, sy, sz,
                                             fx, fy, fz, 0.7, ux, uy, uz));
    return relerr();
}

static double stresslet_err(const skein_tree_params *p, int subtract)
{
    zero(ux, uy, uz);
    SKEIN_ASSERT_OK(skein_tree_stresslet_sum(p, mem, sizeof mem, NT, tx, ty, tz, N, sx, sy, sz,
                                             fx, fy, fz, nx, ny, nz, subtract ? cx : NULL,
                                             subtract ? cy : NULL, subtract ? cz : NULL, ux,
                                             uy, uz));
    return relerr();
}

/* small clusters so a few thousand points make a deep tree */
static skein_tree_params small_params(int degree)
{
    skein_tree_params p;
    p.degree = degree;
    p.theta = 0.7;
    p.leaf = 48;
    p.batch = 48;
    return p;
}

static void stokeslet_converges(void **state)
{
    double e[3];
    int d;
    (void)state;
    fill(0);
    zero(vx, vy, vz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(NT, tx, ty, tz, N, sx, sy, sz, fx, fy, fz, 0.7, vx, vy, vz));
    for (d = 0; d < 3; d++) {
        skein_tree_params p = small_params(2 + 2 * d);
        e[d] = stokeslet_err(&p);
        print_message("stokeslet degree %d: relative error %.2e\n", p.degree, e[d]);
    }
    /* theta^degree convergence: every two degrees at least 3x smaller */
    assert_true(e[1] < e[0] / 3 && e[2] < e[1] / 3);
    assert_true(e[2] < 1e-3);
}

static void from_tol_meets_tol(void **state)
{
    static const double tols[3] = {1e-2, 1e-4, 1e-5};
    int k;
    (void)state;
    fill(0);
    zero(vx, vy, vz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(NT, tx, ty, tz, N, sx, sy, sz, fx, fy, fz, 0.7, vx, vy, vz));
    for (k = 0; k < 3; k++) {
        skein_tree_params p;
        double e;
        SKEIN_ASSERT_OK(skein_tree_params_from_tol(tols[k], &p));
        /* the production leaf sizes would make this set a single cluster: keep the
           degree and theta the tolerance picked, shrink only the clusters */
        p.leaf = p.batch = 48;
        e = stokeslet_err(&p);
        print_message("tol %.0e: degree %d, error %.2e\n", tols[k], p.degree, e);
        assert_true(e <= tols[k]);
    }
}

static void stresslet_converges(void **state)
{
    int sub;
    (void)state;
    fill(0);
    for (sub = 0; sub < 2; sub++) {
        skein_tree_params p4 = small_params(3), p8 = small_params(6);
        double e4, e8;
        zero(vx, vy, vz);
        SKEIN_ASSERT_OK(skein_stresslet_sum(NT, tx, ty, tz, N, sx, sy, sz, fx, fy, fz, nx, ny, nz,
                                            sub ? cx : NULL, sub ? cy : NULL, sub ? cz : NULL,
                                            vx, vy, vz));
        e4 = stresslet_err(&p4, sub);
        e8 = stresslet_err(&p8, sub);
        print_message("stresslet (subtraction %d): degree 3 %.2e, degree 6 %.2e\n", sub, e4, e8);
        assert_true(e8 < e4 / 10 && e8 < 1e-4);
    }
}

static void flat_points(void **state)
{
    skein_tree_params p = small_params(6);
    double e;
    (void)state;
    fill(1);
    zero(vx, vy, vz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(NT, tx, ty, tz, N, sx, sy, sz, fx, fy, fz, 0.7, vx, vy, vz));
    e = stokeslet_err(&p);
    print_message("flat set, degree 6: %.2e\n", e);
    assert_true(isfinite(e) && e < 1e-3);
}

static void threads_bit_identical(void **state)
{
    skein_tree_params p = small_params(5);
    int t;
    (void)state;
    if (skein_port_set_threads(2) != SKEIN_OK) {
        print_message("port without threads (null port): 2-thread comparison skipped\n");
        skip();
    }
    fill(0);
    for (t = 0; t < 2; t++) {
        double *a = t ? ux : vx, *b = t ? uy : vy, *c = t ? uz : vz;
        SKEIN_ASSERT_OK(skein_port_set_threads(t ? 2 : 1));
        zero(a, b, c);
        SKEIN_ASSERT_OK(skein_tree_stokeslet_sum(&p, mem, sizeof mem, NT, tx, ty, tz, N, sx, sy,
                                                 sz, fx, fy, fz, 1.0, a, b, c));
        SKEIN_ASSERT_OK(skein_tree_stresslet_sum(&p, mem, sizeof mem, NT, tx, ty, tz, N, sx, sy,
                                                 sz, fx, fy, fz, nx, ny, nz, cx, cy, cz, a, b, c));
    }
    skein_port_set_threads(1);
    assert_memory_equal(ux, vx, sizeof ux);
    assert_memory_equal(uy, vy, sizeof uy);
    assert_memory_equal(uz, vz, sizeof uz);
}

static void sizes_and_errors(void **state)
{
    skein_tree_params p = small_params(5), bad = p;
    size_t need = skein_tree_bytes(NT, N, &p);
    double t[3] = {0, 0, 0}, u[3] = {0, 0, 0};
    int k;
    (void)state;
    fill(0);
    assert_true(need > 0 && need <= sizeof mem);
    for (k = 0; k < 3; k++) {
        skein_tree_params q;
        static const double tols[3] = {1e-3, 1e-7, 1e-12};
        SKEIN_ASSERT_OK(skein_tree_params_from_tol(tols[k], &q));
        assert_true(skein_tree_bytes(NT, N, &q) <= SKEIN_TREE_BYTES_MAX(NT, N));
    }
    /* the compile-time bound at every degree the tolerance can pick, for sizes just above
       a leaf size times a power of two (the most nodes and proxies per point) */
    for (k = 1; k <= 14; k++) {
        static const size_t sizes[7] = {1, 65, 130, 1001, 4161, 66560, 320001};
        skein_tree_params q;
        int j;
        SKEIN_ASSERT_OK(skein_tree_params_from_tol(pow(10.0, -k), &q));
        for (j = 0; j < 7; j++) {
            const size_t n = sizes[j];
            assert_true(skein_tree_bytes(n, n, &q) <= SKEIN_TREE_BYTES_MAX(n, n));
            assert_true(skein_tree_bytes(n, 7, &q) <= SKEIN_TREE_BYTES_MAX(n, 7));
            assert_true(skein_tree_bytes(7, n, &q) <= SKEIN_TREE_BYTES_MAX(7, n));
        }
    }
    assert_int_equal(skein_tree_stokeslet_sum(&p, mem, need - 1, NT, tx, ty, tz, N, sx, sy, sz,
                                              fx, fy, fz, 1.0, ux, uy, uz),
                     SKEIN_ERR_LIMIT);
    bad.degree = 0;
    assert_int_equal(skein_tree_bytes(NT, N, &bad), 0);
    assert_int_equal(skein_tree_stokeslet_sum(&bad, mem, sizeof mem, 1, t, t + 1, t + 2, 1, t,
                                              t + 1, t + 2, t, t, t, 1.0, u, u + 1, u + 2),
                     SKEIN_ERR_ARG);
    assert_int_equal(skein_tree_stokeslet_sum(&p, mem, sizeof mem, 1, t, t + 1, t + 2, 1, t,
                                              t + 1, t + 2, t, t, t, 0.0, u, u + 1, u + 2),
                     SKEIN_ERR_ARG);
    assert_int_equal(skein_tree_stokeslet_sum(&p, NULL, sizeof mem, 1, t, t + 1, t + 2, 1, t,
                                              t + 1, t + 2, t, t, t, 1.0, u, u + 1, u + 2),
                     SKEIN_ERR_ARG);
    assert_int_equal(skein_tree_stresslet_sum(&p, mem, sizeof mem, 1, t, t + 1, t + 2, 1, t,
                                              t + 1, t + 2, t, t, t, t, t, t, t, NULL, t, u,
                                              u + 1, u + 2),
                     SKEIN_ERR_ARG);
    assert_int_equal(skein_tree_params_from_tol(0.0, &p), SKEIN_ERR_ARG);
    assert_int_equal(skein_tree_params_from_tol(1.0, &p), SKEIN_ERR_ARG);
    SKEIN_ASSERT_OK(skein_tree_stokeslet_sum(&p, NULL, 0, 0, NULL, NULL, NULL, 0, NULL, NULL,
                                             NULL, NULL, NULL, NULL, 1.0, NULL, NULL, NULL));
    /* a single self pair: skipped as in the direct kernel */
    SKEIN_ASSERT_OK(skein_tree_stokeslet_sum(&p, mem, sizeof mem, 1, t, t + 1, t + 2, 1, t,
                                             t + 1, t + 2, t, t, t, 1.0, u, u + 1, u + 2));
    assert_true(u[0] == 0 && u[1] == 0 && u[2] == 0);
    assert_int_equal(skein_test_alloc_violations(), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(stokeslet_converges),
        cmocka_unit_test(from_tol_meets_tol),
        cmocka_unit_test(stresslet_converges),
        cmocka_unit_test(flat_points),
        cmocka_unit_test(threads_bit_identical),
        cmocka_unit_test(sizes_and_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
