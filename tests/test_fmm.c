/* The FMM (skein_fmm.h) against the direct kernel: the skeleton reproduces far fields to its
 * tolerance, the tolerance-derived parameters meet their tolerance, the error falls with the
 * order, the sum is the direct sum to rounding when every box is smaller than the skeleton,
 * separate target sets and flat sets, two target sets in one sum (bit for bit the sum onto
 * them concatenated), bit identity for 1 and 2 threads, the size queries and argument errors.
 * The core allocates nothing: every buffer is the test's. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_fmm.h"
#include "skein_port.h"
#include "skein_test.h"
#include "random_rods.h"

#define N 16384
#define NT 4096

static double sx[N], sy[N], sz[N], fx[N], fy[N], fz[N];
static double ux[N], uy[N], uz[N], vx[N], vy[N], vz[N];
static double tx[NT], ty[NT], tz[NT];

static unsigned long seed = 1;

/* Fiber-like sources: rods of 32 nodes, length 1, in a ball of radius 4 (flat: on z = 0). */
static void fill(int flat)
{
    int i;
    seed = 11;
    rods_fill(&seed, N, 4.0, flat, sx, sy, sz);
    for (i = 0; i < N; i++) {
        fx[i] = rods_urand(&seed);
        fy[i] = rods_urand(&seed);
        fz[i] = rods_urand(&seed);
    }
    for (i = 0; i < NT; i++) {
        tx[i] = 12 * rods_urand(&seed);
        ty[i] = 12 * rods_urand(&seed);
        tz[i] = flat ? 0.0 : 12 * rods_urand(&seed);
    }
}

typedef struct built {
    skein_fmm_ops ops;
    void *mem, *work;
    size_t work_bytes;
} built;

static void build(built *b, const skein_fmm_params *p, size_t nt, size_t ns)
{
    const size_t ob = skein_fmm_ops_bytes(p), sb = skein_fmm_ops_scratch_bytes(p);
    void *scratch = skein_test_alloc(sb);
    assert_true(ob > 0 && sb > 0);
    b->mem = skein_test_alloc(ob);
    SKEIN_ASSERT_OK(skein_fmm_ops_build(p, b->mem, ob, scratch, sb, &b->ops));
    skein_test_free(scratch);
    b->work_bytes = skein_fmm_bytes(&b->ops, nt, ns);
    b->work = skein_test_alloc(b->work_bytes);
}

static void unbuild(built *b)
{
    skein_test_free(b->mem);
    skein_test_free(b->work);
}

/* relative 2-norm difference of (ux, uy, uz) against (vx, vy, vz) over n */
static double relerr(size_t n)
{
    double e = 0, m = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        e += (ux[i] - vx[i]) * (ux[i] - vx[i]) + (uy[i] - vy[i]) * (uy[i] - vy[i]) +
             (uz[i] - vz[i]) * (uz[i] - vz[i]);
        m += vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
    }
    return sqrt(e / m);
}

static void clear(size_t n)
{
    memset(ux, 0, n * sizeof *ux);
    memset(uy, 0, n * sizeof *uy);
    memset(uz, 0, n * sizeof *uz);
    memset(vx, 0, n * sizeof *vx);
    memset(vy, 0, n * sizeof *vy);
    memset(vz, 0, n * sizeof *vz);
}

/* all sources onto all sources (n of them), FMM into u, direct into v; returns the error */
static double self_sum(built *b, size_t n)
{
    clear(n);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(n, sx, sy, sz, n, sx, sy, sz, fx, fy, fz, 0.7, vx, vy, vz));
    SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum(&b->ops, b->work, b->work_bytes, n, sx, sy, sz, n, sx,
                                            sy, sz, fx, fy, fz, 0.7, ux, uy, uz));
    return relerr(n);
}

/* The skeleton alone: for sources anywhere outside the neighbour shell of the unit box (the
 * nearest at 1.5 box widths, where the interaction list starts, out to 3.5), the field at
 * every Chebyshev node equals P times the field at the skeleton nodes to ~id_tol of the
 * largest node value. This is the decomposition's contract, apart from any interpolation. */
static void skeleton_reproduces_far_fields(void **state)
{
    skein_fmm_params p;
    built b;
    int trial, m, j, c;
    double worst = 0;
    (void)state;
    p.order = 6;
    p.id_tol = 1e-6;
    p.leaf = 512;
    build(&b, &p, 1, 1);
    assert_true(b.ops.k > 20 && b.ops.k < b.ops.n3);
    seed = 5;
    for (trial = 0; trial < 200; trial++) {
        double y[3], f[3], full[3 * 216], sk[3 * 216], big = 0, err = 0;
        const int ax = trial % 3;
        for (c = 0; c < 3; c++) {
            y[c] = 7.0 * rods_urand(&seed);
            f[c] = rods_urand(&seed);
        }
        /* push it outside |y|_inf = 1.5 along one axis */
        y[ax] = (y[ax] < 0 ? -1.0 : 1.0) * (1.5 + 2.0 * (rods_urand(&seed) + 0.5));
        for (m = 0; m < b.ops.n3; m++) {
            const double x[3] = {0.5 * b.ops.node[m / 36], 0.5 * b.ops.node[(m / 6) % 6],
                                 0.5 * b.ops.node[m % 6]};
            double t[3] = {x[0] - y[0], x[1] - y[1], x[2] - y[2]}, u[3] = {0, 0, 0};
            SKEIN_ASSERT_OK(skein_stokeslet_sum(1, x, x + 1, x + 2, 1, y, y + 1, y + 2, f, f + 1,
                                                f + 2, 1.0, u, u + 1, u + 2));
            (void)t;
            for (c = 0; c < 3; c++) {
                full[c * b.ops.n3 + m] = u[c];
                if (fabs(u[c]) > big)
                    big = fabs(u[c]);
            }
        }
        for (j = 0; j < b.ops.k; j++) {
            const int mm = b.ops.skel[j];
            for (c = 0; c < 3; c++)
                sk[3 * j + c] = full[c * b.ops.n3 + mm];
        }
        for (m = 0; m < 3 * b.ops.n3; m++) {
            double s = 0;
            for (j = 0; j < 3 * b.ops.k; j++)
                s += b.ops.p[(size_t)m * (size_t)(3 * b.ops.k) + (size_t)j] * sk[j];
            if (fabs(s - full[m]) > err)
                err = fabs(s - full[m]);
        }
        if (err / big > worst)
            worst = err / big;
    }
    print_message("skeleton %d of %d nodes: worst far-field error %.2e of the largest node value "
                  "(id_tol %.0e)\n", b.ops.k, b.ops.n3, worst, p.id_tol);
    assert_true(worst < 10 * p.id_tol);
    unbuild(&b);
}

/* Parameters from the tolerance meet it on a rod set whose tree uses the skeleton (boxes of
 * level 2 hold more points than it), and the error falls as the tolerance does. */
static void from_tol_meets_tol(void **state)
{
    static const double tols[3] = {1e-3, 1e-5, 1e-7};
    double prev = 1;
    int t;
    (void)state;
    fill(0);
    for (t = 0; t < 3; t++) {
        skein_fmm_params p;
        built b;
        double e;
        SKEIN_ASSERT_OK(skein_fmm_params_from_tol(tols[t], &p));
        p.leaf = 128; /* a deeper tree than the default's at this size: more far boxes */
        build(&b, &p, N, N);
        e = self_sum(&b, N);
        print_message("tol %.0e: order %d, skeleton %d, error %.2e\n", tols[t], p.order, b.ops.k, e);
        assert_true(e <= tols[t]);
        assert_true(e < prev);
        prev = e;
        unbuild(&b);
    }
}

/* When no box holds more points than the skeleton, every far box acts through its own
 * points: the sum is the direct one up to the order of the additions. */
static void exact_when_boxes_small(void **state)
{
    skein_fmm_params p;
    built b;
    double e;
    (void)state;
    fill(0);
    SKEIN_ASSERT_OK(skein_fmm_params_from_tol(1e-4, &p));
    build(&b, &p, 64, 64);
    assert_true(b.ops.k >= 64);
    e = self_sum(&b, 64);
    print_message("64 points: error %.2e\n", e);
    assert_true(e < 1e-14);
    unbuild(&b);
}

/* Targets apart from the sources (a wider cube: many boxes with targets only), and a flat
 * set (every point on z = 0: the octree's boxes in one layer). */
static void separate_targets_and_flat(void **state)
{
    skein_fmm_params p;
    built b;
    int flat;
    (void)state;
    SKEIN_ASSERT_OK(skein_fmm_params_from_tol(1e-5, &p));
    p.leaf = 64;
    build(&b, &p, NT, N);
    for (flat = 0; flat < 2; flat++) {
        double e;
        fill(flat);
        clear(NT);
        SKEIN_ASSERT_OK(skein_stokeslet_sum(NT, tx, ty, tz, N, sx, sy, sz, fx, fy, fz, 1.0, vx, vy,
                                            vz));
        SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, NT, tx, ty, tz, N,
                                                sx, sy, sz, fx, fy, fz, 1.0, ux, uy, uz));
        e = relerr(NT);
        print_message("%s: separate targets, error %.2e\n", flat ? "flat" : "ball", e);
        assert_true(e <= 1e-5);
        if (flat) {
            e = self_sum(&b, N / 4);
            print_message("flat: all to all, error %.2e\n", e);
            assert_true(e <= 1e-5);
        }
    }
    unbuild(&b);
}

/* skein_fmm_stokeslet_sum2: the sources onto their own first half and onto NT outside
 * targets in one sum equals, bit for bit, the sum onto the two sets concatenated (the tree and
 * every sum are those of the union), and both parts meet the tolerance against direct. */
static double cx[N], cy[N], cz[N], wx[N], wy[N], wz[N];
static double u2x[NT], u2y[NT], u2z[NT];

static void two_target_sets_are_one(void **state)
{
    skein_fmm_params p;
    built b;
    const size_t n1 = N / 2, n = n1 + NT;
    size_t i;
    double e;
    (void)state;
    fill(0);
    SKEIN_ASSERT_OK(skein_fmm_params_from_tol(1e-5, &p));
    p.leaf = 64;
    build(&b, &p, n, N);
    for (i = 0; i < n; i++) {
        cx[i] = i < n1 ? sx[i] : tx[i - n1];
        cy[i] = i < n1 ? sy[i] : ty[i - n1];
        cz[i] = i < n1 ? sz[i] : tz[i - n1];
    }
    memset(wx, 0, sizeof wx);
    memset(wy, 0, sizeof wy);
    memset(wz, 0, sizeof wz);
    SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, n, cx, cy, cz, N, sx,
                                            sy, sz, fx, fy, fz, 0.8, wx, wy, wz));
    clear(N);
    memset(u2x, 0, sizeof u2x);
    memset(u2y, 0, sizeof u2y);
    memset(u2z, 0, sizeof u2z);
    SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum2(&b.ops, b.work, b.work_bytes, n1, sx, sy, sz, NT, tx,
                                             ty, tz, N, sx, sy, sz, fx, fy, fz, 0.8, ux, uy, uz,
                                             u2x, u2y, u2z));
    assert_memory_equal(ux, wx, n1 * sizeof *ux);
    assert_memory_equal(uy, wy, n1 * sizeof *uy);
    assert_memory_equal(uz, wz, n1 * sizeof *uz);
    assert_memory_equal(u2x, wx + n1, sizeof u2x);
    assert_memory_equal(u2y, wy + n1, sizeof u2y);
    assert_memory_equal(u2z, wz + n1, sizeof u2z);
    /* against direct, each set */
    SKEIN_ASSERT_OK(skein_stokeslet_sum(n1, sx, sy, sz, N, sx, sy, sz, fx, fy, fz, 0.8, vx, vy, vz));
    e = relerr(n1);
    print_message("two sets: own nodes, error %.2e\n", e);
    assert_true(e <= 1e-5);
    memcpy(ux, u2x, sizeof u2x);
    memcpy(uy, u2y, sizeof u2y);
    memcpy(uz, u2z, sizeof u2z);
    memset(vx, 0, NT * sizeof *vx);
    memset(vy, 0, NT * sizeof *vy);
    memset(vz, 0, NT * sizeof *vz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(NT, tx, ty, tz, N, sx, sy, sz, fx, fy, fz, 0.8, vx, vy, vz));
    e = relerr(NT);
    print_message("two sets: outside targets, error %.2e\n", e);
    assert_true(e <= 1e-5);
    /* an empty second set is the one-set sum; a missing one is refused */
    clear(N);
    SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum2(&b.ops, b.work, b.work_bytes, NT, tx, ty, tz, 0, NULL,
                                             NULL, NULL, N, sx, sy, sz, fx, fy, fz, 0.8, ux, uy, uz,
                                             NULL, NULL, NULL));
    SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, NT, tx, ty, tz, N, sx,
                                            sy, sz, fx, fy, fz, 0.8, vx, vy, vz));
    assert_memory_equal(ux, vx, NT * sizeof *ux);
    assert_int_equal(skein_fmm_stokeslet_sum2(&b.ops, b.work, b.work_bytes, NT, tx, ty, tz, 4, NULL,
                                              ty, tz, N, sx, sy, sz, fx, fy, fz, 0.8, ux, uy, uz,
                                              u2x, u2y, u2z),
                     SKEIN_ERR_ARG);
    unbuild(&b);
}

static void threads_bit_identical(void **state)
{
    skein_fmm_params p;
    built b;
    double keep[3 * N / 2];
    int t;
    (void)state;
    if (skein_port_set_threads(2) != SKEIN_OK) {
        print_message("port without threads (null port): 2-thread comparison skipped\n");
        return;
    }
    fill(0);
    SKEIN_ASSERT_OK(skein_fmm_params_from_tol(1e-5, &p));
    p.leaf = 128;
    build(&b, &p, N / 2, N / 2);
    for (t = 0; t < 2; t++) {
        SKEIN_ASSERT_OK(skein_port_set_threads(t ? 2 : 1));
        clear(N / 2);
        SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, N / 2, sx, sy, sz,
                                                N / 2, sx, sy, sz, fx, fy, fz, 1.0, ux, uy, uz));
        if (t == 0) {
            memcpy(keep, ux, sizeof ux / 2);
            memcpy(keep + N / 2, uy, sizeof uy / 2);
            memcpy(keep + N, uz, sizeof uz / 2);
        } else {
            assert_memory_equal(keep, ux, sizeof ux / 2);
            assert_memory_equal(keep + N / 2, uy, sizeof uy / 2);
            assert_memory_equal(keep + N, uz, sizeof uz / 2);
        }
    }
    skein_port_set_threads(1);
    unbuild(&b);
}

static void sizes_and_errors(void **state)
{
    skein_fmm_params p, bad;
    built b;
    double t[3] = {0, 0, 0}, u[3] = {0, 0, 0}, inf[3] = {INFINITY, 0, 0};
    static unsigned char small[64];
    (void)state;
    SKEIN_ASSERT_OK(skein_fmm_params_from_tol(1e-3, &p));
    /* the compile-time bounds hold the size queries for every order up to theirs */
    {
        int o;
        for (o = 3; o <= SKEIN_FMM_MAX_ORDER; o++) {
            skein_fmm_params q = p;
            q.order = o;
            q.leaf = SKEIN_FMM_LEAF;
            assert_true(skein_fmm_ops_bytes(&q) <= SKEIN_FMM_OPS_BYTES_MAX(o));
            assert_true(skein_fmm_ops_scratch_bytes(&q) <= SKEIN_FMM_SCRATCH_BYTES_MAX(o));
        }
    }
    bad = p;
    bad.order = 2;
    assert_int_equal(skein_fmm_ops_bytes(&bad), 0);
    assert_int_equal(skein_fmm_ops_scratch_bytes(&bad), 0);
    assert_int_equal(skein_fmm_params_from_tol(0.0, &p), SKEIN_ERR_ARG);
    assert_int_equal(skein_fmm_params_from_tol(1.0, &p), SKEIN_ERR_ARG);
    SKEIN_ASSERT_OK(skein_fmm_params_from_tol(1e-3, &p));
    assert_int_equal(skein_fmm_ops_build(&p, small, sizeof small, small, sizeof small, &b.ops),
                     SKEIN_ERR_LIMIT);
    assert_int_equal(skein_fmm_ops_build(&bad, small, sizeof small, small, sizeof small, &b.ops),
                     SKEIN_ERR_ARG);
    fill(0);
    build(&b, &p, 100, 100);
    {
        /* the per-sum bound at the skeleton cap, for sizes around the depth rule's steps */
        static const size_t sizes[6] = {1, 64, 513, 4097, 65536, 320001};
        skein_fmm_ops cap = b.ops;
        int i, j;
        cap.k = SKEIN_FMM_MAX_SKELETON;
        cap.n3 = 5 * 5 * 5;
        for (i = 0; i < 6; i++)
            for (j = 0; j < 6; j++)
                assert_true(skein_fmm_bytes(&cap, sizes[i], sizes[j]) <=
                            SKEIN_FMM_BYTES_MAX(sizes[i], sizes[j], 5));
    }
    assert_int_equal(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes - 1, 100, sx, sy, sz,
                                             100, sx, sy, sz, fx, fy, fz, 1.0, ux, uy, uz),
                     SKEIN_ERR_LIMIT);
    assert_int_equal(skein_fmm_stokeslet_sum(&b.ops, NULL, b.work_bytes, 1, t, t + 1, t + 2, 1, t,
                                             t + 1, t + 2, t, t, t, 1.0, u, u + 1, u + 2),
                     SKEIN_ERR_ARG);
    assert_int_equal(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, 1, t, t + 1, t + 2, 1,
                                             t, t + 1, t + 2, t, t, t, 0.0, u, u + 1, u + 2),
                     SKEIN_ERR_ARG);
    assert_int_equal(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, 1, inf, inf + 1,
                                             inf + 2, 1, t, t + 1, t + 2, t, t, t, 1.0, u, u + 1,
                                             u + 2),
                     SKEIN_ERR_ARG);
    {
        /* NaN (no comparison catches it) and an extent whose codes would overflow */
        double nan3[3] = {0, NAN, 0}, big[3] = {-1e308, 0, 0}, big2[3] = {1e308, 0, 0};
        assert_int_equal(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, 1, t, t + 1,
                                                 t + 2, 1, nan3, nan3 + 1, nan3 + 2, t, t, t,
                                                 1.0, u, u + 1, u + 2),
                         SKEIN_ERR_ARG);
        assert_int_equal(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, 1, big, big + 1,
                                                 big + 2, 1, big2, big2 + 1, big2 + 2, t, t, t,
                                                 1.0, u, u + 1, u + 2),
                         SKEIN_ERR_ARG);
    }
    SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum(&b.ops, NULL, 0, 0, NULL, NULL, NULL, 0, NULL, NULL,
                                            NULL, NULL, NULL, NULL, 1.0, NULL, NULL, NULL));
    /* a single self pair: skipped as in the direct kernel */
    SKEIN_ASSERT_OK(skein_fmm_stokeslet_sum(&b.ops, b.work, b.work_bytes, 1, t, t + 1, t + 2, 1, t,
                                            t + 1, t + 2, t, t, t, 1.0, u, u + 1, u + 2));
    assert_true(u[0] == 0 && u[1] == 0 && u[2] == 0);
    unbuild(&b);
    assert_int_equal(skein_test_alloc_violations(), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(skeleton_reproduces_far_fields),
        cmocka_unit_test(from_tol_meets_tol),
        cmocka_unit_test(exact_when_boxes_small),
        cmocka_unit_test(separate_targets_and_flat),
        cmocka_unit_test(two_target_sets_are_one),
        cmocka_unit_test(threads_bit_identical),
        cmocka_unit_test(sizes_and_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
