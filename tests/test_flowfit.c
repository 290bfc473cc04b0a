/* Rigid-rotation fit: exact on a rigid rotation about a chosen axis (omega, fraction 1, phi),
 * zero rotation for a pure strain and a uniform translation (fraction 0), and a known
 * fraction for a superposition whose parts are orthogonal in the weighted inner product. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_flowfit.h"
#include "skein_test.h"

#define N 2000
static double x[N], y[N], z[N], w[N], ux[N], uy[N], uz[N];
static size_t np;

/* points of a lattice inside the unit ball, unit weights */
static void ball_points(void)
{
    int i, j, k, m = 13;
    np = 0;
    for (i = 0; i < m; i++)
        for (j = 0; j < m; j++)
            for (k = 0; k < m; k++) {
                double px = -1 + 2.0 * (i + 0.5) / m, py = -1 + 2.0 * (j + 0.5) / m, pz = -1 + 2.0 * (k + 0.5) / m;
                if (px * px + py * py + pz * pz < 1 && np < N) {
                    x[np] = px; y[np] = py; z[np] = pz; w[np] = 1.0; np++;
                }
            }
}

static void rigid_rotation_is_recovered(void **state)
{
    const double deg = 3.14159265358979323846 / 180;
    double angles[] = {0, 17, 45, 90}, c[3] = {0, 0, 0};
    size_t a, i;
    skein_rigid_fit f;
    (void)state;
    ball_points();
    for (a = 0; a < 4; a++) {
        double om[3] = {0.7 * cos(angles[a] * deg), 0.7 * sin(angles[a] * deg), 0};
        for (i = 0; i < np; i++) {
            ux[i] = om[1] * z[i] - om[2] * y[i];
            uy[i] = om[2] * x[i] - om[0] * z[i];
            uz[i] = om[0] * y[i] - om[1] * x[i];
        }
        assert_int_equal(skein_flow_rigid_fit(np, x, y, z, w, ux, uy, uz, c, &f), SKEIN_OK);
        SKEIN_ASSERT_NEAR(f.omega[0], om[0], 1e-13);
        SKEIN_ASSERT_NEAR(f.omega[1], om[1], 1e-13);
        SKEIN_ASSERT_NEAR(f.omega[2], om[2], 1e-13);
        SKEIN_ASSERT_NEAR(f.fraction, 1.0, 1e-13);
        SKEIN_ASSERT_NEAR(f.phi_deg, angles[a], 1e-9);
    }
}

static void strain_and_translation_have_no_rotation(void **state)
{
    double c[3] = {0, 0, 0};
    size_t i;
    skein_rigid_fit f;
    (void)state;
    ball_points();
    for (i = 0; i < np; i++) { /* symmetric strain + uniform translation */
        ux[i] = x[i] + 0.3;
        uy[i] = -y[i];
        uz[i] = 0.2 * z[i] + 0.1;
    }
    assert_int_equal(skein_flow_rigid_fit(np, x, y, z, 0, ux, uy, uz, c, &f), SKEIN_OK);
    assert_true(fabs(f.omega[0]) + fabs(f.omega[1]) + fabs(f.omega[2]) < 1e-12);
    assert_true(f.fraction < 1e-20);
}

static void fraction_of_a_superposition(void **state)
{
    /* u = Omega x r + U: on a lattice symmetric about the origin the two parts are
       orthogonal, so fraction = |rot|^2 / (|rot|^2 + |U|^2) with both sums done here */
    double c[3] = {0, 0, 0}, om[3] = {0, 0, 1}, U = 0.25, er = 0, et = 0;
    size_t i;
    skein_rigid_fit f;
    (void)state;
    ball_points();
    for (i = 0; i < np; i++) {
        ux[i] = -y[i] + U;
        uy[i] = x[i];
        uz[i] = 0;
        er += x[i] * x[i] + y[i] * y[i];
        et += U * U;
    }
    assert_int_equal(skein_flow_rigid_fit(np, x, y, z, w, ux, uy, uz, c, &f), SKEIN_OK);
    SKEIN_ASSERT_NEAR(f.omega[2], om[2], 1e-13);
    SKEIN_ASSERT_NEAR(f.fraction, er / (er + et), 1e-13);
    SKEIN_ASSERT_NEAR(skein_axis_angle_deg(om), 90.0, 1e-12);
    assert_true(isnan(skein_axis_angle_deg((double[3]){0, 0, 0})));
    assert_int_equal(skein_flow_rigid_fit(2, x, y, z, w, ux, uy, uz, c, &f), SKEIN_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rigid_rotation_is_recovered),
        cmocka_unit_test(strain_and_translation_have_no_rotation),
        cmocka_unit_test(fraction_of_a_superposition),
    };
    return cmocka_run_group_tests_name("flowfit", tests, 0, 0);
}
