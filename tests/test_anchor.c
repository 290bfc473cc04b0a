/* Anchor placement: equal area (against closed-form areas and the classical spherical
 * Fibonacci lattice), on the surface with inward normals, min spacing, determinism, and
 * impossible requests as errors. Also the counter-based RNG. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_anchor.h"
#include "skein_rng.h"
#include "skein_test.h"

static skein_anchor_work work;
static skein_anchors A, B;

static const double PI = 3.14159265358979323846;

static double prolate_area(double a, double b)
{
    double e = sqrt(1.0 - b * b / (a * a));
    return 2.0 * PI * b * b * (1.0 + a / (b * e) * asin(e));
}

static void sphere_fibonacci_is_the_classical_lattice(void **state)
{
    skein_surface s;
    size_t k, n = 1000;
    double R = 5.0, worst = 0;
    (void)state;
    assert_int_equal(skein_surface_ellipsoid(&s, R, R, R), SKEIN_OK);
    assert_int_equal(skein_anchor_fibonacci(&s, n, 0.0, &A, &work), SKEIN_OK);
    assert_true(fabs(A.area - 4 * PI * R * R) < 1e-5 * 4 * PI * R * R);
    for (k = 0; k < n; k++) {
        /* classical: x_k = R (1 - 2 (k + 1/2) / n), azimuth 2 pi frac(k / phi) */
        double xe = R * (1.0 - 2.0 * (k + 0.5) / n);
        double err = fabs(A.x[k] - xe);
        if (err > worst)
            worst = err;
    }
    assert_true(worst < 2e-5 * R);
    /* nearest-neighbour distance of the golden spiral is close to sqrt(area / n) */
    assert_true(A.min_distance > 0.5 * sqrt(A.area / n) && A.min_distance < 1.2 * sqrt(A.area / n));
}

static void anchors_lie_on_surface_with_inward_normals(void **state)
{
    skein_surface s;
    double a = 7, b = 5, c = 3.5;
    size_t k;
    (void)state;
    assert_int_equal(skein_surface_ellipsoid(&s, a, b, c), SKEIN_OK);
    assert_int_equal(skein_anchor_fibonacci(&s, 777, 0.0, &A, &work), SKEIN_OK);
    for (k = 0; k < A.n; k++) {
        double x = A.x[k], y = A.y[k], z = A.z[k];
        double gx = x / (a * a), gy = y / (b * b), gz = z / (c * c), g = sqrt(gx * gx + gy * gy + gz * gz);
        SKEIN_ASSERT_NEAR(x * x / (a * a) + y * y / (b * b) + z * z / (c * c), 1.0, 1e-12);
        /* inward normal = minus the normalised gradient of the implicit function */
        SKEIN_ASSERT_NEAR(A.nx[k], -gx / g, 1e-9);
        SKEIN_ASSERT_NEAR(A.ny[k], -gy / g, 1e-9);
        SKEIN_ASSERT_NEAR(A.nz[k], -gz / g, 1e-9);
    }
}

/* Area of the part of the ellipsoid with x > x0 by an independent fine quadrature in the
 * (polar angle, azimuth) parameters, Gauss-free midpoint at a resolution unlike the table. */
static double area_x_above(double a, double b, double c, double x0)
{
    int i, j, nt = 3001, np = 1501;
    double sum = 0, dt = PI / nt, dp = 2 * PI / np;
    for (i = 0; i < nt; i++) {
        double t = (i + 0.5) * dt, st = sin(t), ct = cos(t);
        if (a * ct <= x0)
            continue;
        for (j = 0; j < np; j++) {
            double p = (j + 0.5) * dp, sp = sin(p), cp = cos(p);
            double xu[3] = {-a * st, b * ct * cp, c * ct * sp}, xv[3] = {0, -b * st * sp, c * st * cp};
            double nx = xu[1] * xv[2] - xu[2] * xv[1], ny = xu[2] * xv[0] - xu[0] * xv[2], nz = xu[0] * xv[1] - xu[1] * xv[0];
            sum += sqrt(nx * nx + ny * ny + nz * nz) * dt * dp;
        }
    }
    return sum;
}

static void placement_is_equal_area_on_spheroid_and_ellipsoid(void **state)
{
    skein_surface s;
    size_t k, n = 1000, above, octant[8];
    double a = 6, b = 4, c = 2.5, frac;
    (void)state;
    /* prolate spheroid: area against the closed form */
    assert_int_equal(skein_surface_ellipsoid(&s, 6, 3, 3), SKEIN_OK);
    assert_int_equal(skein_anchor_fibonacci(&s, n, 0.0, &A, &work), SKEIN_OK);
    assert_true(skein_test_relerr(A.area, prolate_area(6, 3), 0) < 1e-5);
    /* triaxial: the fraction of anchors beyond x = a/2 equals that part's area fraction */
    assert_int_equal(skein_surface_ellipsoid(&s, a, b, c), SKEIN_OK);
    assert_int_equal(skein_anchor_fibonacci(&s, n, 0.0, &A, &work), SKEIN_OK);
    frac = area_x_above(a, b, c, 0.5 * a) / A.area;
    memset(octant, 0, sizeof octant);
    for (k = above = 0; k < n; k++) {
        above += A.x[k] > 0.5 * a;
        octant[(A.x[k] > 0) + 2 * (A.y[k] > 0) + 4 * (A.z[k] > 0)]++;
    }
    /* a low-discrepancy lattice: error well below the sqrt(n) of random sampling */
    assert_true(fabs((double)above - frac * n) < 6.0);
    for (k = 0; k < 8; k++)
        assert_true(fabs((double)octant[k] - n / 8.0) < 12.0);
}

static void random_placement_respects_spacing_and_seed(void **state)
{
    skein_surface s;
    size_t k, n = 400, above = 0;
    (void)state;
    assert_int_equal(skein_surface_ellipsoid(&s, 5, 5, 5), SKEIN_OK);
    assert_int_equal(skein_anchor_random(&s, n, 0.6, 42, 0, &A, &work), SKEIN_OK);
    assert_true(A.min_distance >= 0.6);
    assert_int_equal(skein_anchor_random(&s, n, 0.6, 42, 0, &B, &work), SKEIN_OK);
    assert_memory_equal(A.x, B.x, n * sizeof(double));
    assert_memory_equal(A.nz, B.nz, n * sizeof(double));
    assert_int_equal(skein_anchor_random(&s, n, 0.6, 43, 0, &B, &work), SKEIN_OK);
    assert_true(memcmp(A.x, B.x, n * sizeof(double)) != 0);
    /* uniform by area: on a sphere, x > 0 holds half the area; 4 sigma of a binomial */
    for (k = 0; k < n; k++)
        above += A.x[k] > 0;
    assert_true(fabs((double)above - n / 2.0) < 4.0 * sqrt(n * 0.25));
}

static void impossible_requests_are_errors(void **state)
{
    skein_surface s;
    double cap;
    (void)state;
    assert_int_equal(skein_surface_ellipsoid(&s, 1, 1, 1), SKEIN_OK);
    cap = skein_anchor_random_capacity(4 * PI, 0.5);
    /* twice the jamming limit cannot be placed */
    assert_int_equal(skein_anchor_random(&s, (size_t)(2 * cap), 0.5, 1, 200000, &A, &work), SKEIN_ERR_GEOMETRY);
    assert_int_equal(skein_anchor_fibonacci(&s, 60, 1.0, &A, &work), SKEIN_ERR_GEOMETRY);
    assert_int_equal(skein_anchor_fibonacci(&s, SKEIN_MAX_FIBERS + 1, 0, &A, &work), SKEIN_ERR_LIMIT);
    assert_int_equal(skein_surface_ellipsoid(&s, 1, 0, 1), SKEIN_ERR_ARG);
}

static void rng_is_a_pure_function_and_uniform(void **state)
{
    uint64_t i;
    double sum = 0, sum2 = 0;
    (void)state;
    assert_true(skein_rng_u64(1, 2, 3) == skein_rng_u64(1, 2, 3));
    assert_true(skein_rng_u64(1, 2, 3) != skein_rng_u64(1, 2, 4));
    assert_true(skein_rng_u64(1, 2, 3) != skein_rng_u64(2, 2, 3));
    assert_true(skein_rng_u64(1, 2, 3) != skein_rng_u64(1, 3, 3));
    for (i = 0; i < 100000; i++) {
        double u = skein_rng_uniform(7, 0, i);
        assert_true(u >= 0 && u < 1);
        sum += u;
        sum2 += u * u;
    }
    SKEIN_ASSERT_NEAR(sum / 1e5, 0.5, 4 * sqrt(1.0 / 12 / 1e5));
    SKEIN_ASSERT_NEAR(sum2 / 1e5, 1.0 / 3.0, 0.003);
}

/* The spiral's other hand is the mirror image through the plane z = 0 (which contains the pole
 * axis x), and a turn is a rotation about x; SPIRAL_RANDOM mirrors about half of the seeds. */
static void spiral_mirror_and_turn_are_isometries(void **state)
{
    skein_surface s;
    size_t k, n = 400;
    int mirrored = 0, m;
    uint64_t seed;
    double turn;
    (void)state;
    assert_int_equal(skein_surface_ellipsoid(&s, 3.0, 2.0, 2.0), SKEIN_OK);
    assert_int_equal(skein_anchor_fibonacci(&s, n, 0.0, &A, &work), SKEIN_OK);
    assert_int_equal(skein_anchor_spiral(&s, n, 0.0, 1, 0.0, &B, &work), SKEIN_OK);
    for (k = 0; k < n; k++) {
        SKEIN_ASSERT_NEAR(B.x[k], A.x[k], 1e-12);
        SKEIN_ASSERT_NEAR(B.y[k], A.y[k], 1e-12);
        SKEIN_ASSERT_NEAR(B.z[k], -A.z[k], 1e-12);
        SKEIN_ASSERT_NEAR(B.nz[k], -A.nz[k], 1e-12);
    }
    assert_int_equal(skein_anchor_spiral(&s, n, 0.0, 0, 0.25, &B, &work), SKEIN_OK);
    for (k = 0; k < n; k++) { /* a quarter turn about x: (y, z) -> (-z, y) */
        SKEIN_ASSERT_NEAR(B.x[k], A.x[k], 1e-12);
        SKEIN_ASSERT_NEAR(B.y[k], -A.z[k], 1e-12);
        SKEIN_ASSERT_NEAR(B.z[k], A.y[k], 1e-12);
    }
    assert_int_equal(skein_anchor_spiral(&s, n, 0.0, 0, 1.0, &B, &work), SKEIN_ERR_ARG);
    for (seed = 1; seed <= 1000; seed++) {
        skein_cell_spiral_hand(seed, &m, &turn);
        assert_true(turn >= 0 && turn < 1);
        mirrored += m;
    }
    assert_in_range(mirrored, 500 - 63, 500 + 63); /* 4 standard deviations of Binomial(1000, 1/2) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sphere_fibonacci_is_the_classical_lattice),
        cmocka_unit_test(anchors_lie_on_surface_with_inward_normals),
        cmocka_unit_test(placement_is_equal_area_on_spheroid_and_ellipsoid),
        cmocka_unit_test(random_placement_respects_spacing_and_seed),
        cmocka_unit_test(spiral_mirror_and_turn_are_isometries),
        cmocka_unit_test(impossible_requests_are_errors),
        cmocka_unit_test(rng_is_a_pure_function_and_uniform),
    };
    return cmocka_run_group_tests_name("anchor", tests, 0, 0);
}
