/* Stokes kernels: closed-form values, SIMD vs scalar reference, self-pair masking,
 * accumulation, 1- vs 2-thread bit identity, argument errors, point-force time windows. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_test.h"

#define PI 3.14159265358979323846
#define NS 1031  /* odd: exercises the vector remainder */
#define NT 257

static double sx[NS], sy[NS], sz[NS], fx[NS], fy[NS], fz[NS], nx[NS], ny[NS], nz[NS];
static double tx[NT], ty[NT], tz[NT];
static double ux[NT], uy[NT], uz[NT], vx[NT], vy[NT], vz[NT], cx[NT], cy[NT], cz[NT];

static unsigned long seed = 1;
static double urand(void)
{
    seed = seed * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(seed >> 11) / 9007199254740992.0 - 0.5;
}

static void fill(void)
{
    int i;
    seed = 1;
    for (i = 0; i < NS; i++) {
        sx[i] = urand(); sy[i] = urand(); sz[i] = urand();
        fx[i] = urand(); fy[i] = urand(); fz[i] = urand();
        nx[i] = urand(); ny[i] = urand(); nz[i] = urand();
    }
    for (i = 0; i < NT; i++) {
        tx[i] = 2 * urand(); ty[i] = 2 * urand(); tz[i] = 2 * urand();
        cx[i] = urand(); cy[i] = urand(); cz[i] = urand();
    }
    /* some targets coincide with sources: their self pair must be skipped */
    for (i = 0; i < 10; i++) {
        tx[i] = sx[3 * i]; ty[i] = sy[3 * i]; tz[i] = sz[3 * i];
    }
}

static void zero(double *a, double *b, double *c)
{
    memset(a, 0, NT * sizeof *a);
    memset(b, 0, NT * sizeof *b);
    memset(c, 0, NT * sizeof *c);
}

static void stokeslet_closed_form(void **state)
{
    /* r = (1, 2, 2), |r| = 3, F = (1, 0, 0), mu = 0.5:
       u = (F + (F.r) r / 9) / (8 pi mu 3) = ((1 + 1/9), 2/9, 2/9) / (12 pi) */
    double t[3] = {1, 2, 2}, s[3] = {0, 0, 0}, f[3] = {1, 0, 0}, u[3] = {0, 0, 0};
    double L[3] = {0, 0, 2}, w[3] = {0, 0, 0};
    (void)state;
    SKEIN_ASSERT_OK(skein_stokeslet_sum(1, &t[0], &t[1], &t[2], 1, &s[0], &s[1], &s[2], &f[0], &f[1],
                                        &f[2], 0.5, &u[0], &u[1], &u[2]));
    SKEIN_ASSERT_NEAR(u[0], (10.0 / 9.0) / (12 * PI), 1e-15);
    SKEIN_ASSERT_NEAR(u[1], (2.0 / 9.0) / (12 * PI), 1e-15);
    SKEIN_ASSERT_NEAR(u[2], (2.0 / 9.0) / (12 * PI), 1e-15);
    /* rotlet: L x r / (8 pi mu r^3) = (0,0,2) x (1,2,2) / (8 pi 0.5 27) = (-4, 2, 0) / (108 pi) */
    SKEIN_ASSERT_OK(skein_rotlet_sum(1, &t[0], &t[1], &t[2], 1, &s[0], &s[1], &s[2], &L[0], &L[1],
                                     &L[2], 0.5, &w[0], &w[1], &w[2]));
    SKEIN_ASSERT_NEAR(w[0], -4.0 / (108 * PI), 1e-15);
    SKEIN_ASSERT_NEAR(w[1], 2.0 / (108 * PI), 1e-15);
    SKEIN_ASSERT_NEAR(w[2], 0.0, 1e-15);
    /* stresslet: -(3/4pi) r (r.q)(r.n)/r^5 with q = (1,0,0), n = (0,1,0): (r.q)(r.n) = 2 */
    {
        double q[3] = {1, 0, 0}, n[3] = {0, 1, 0}, d[3] = {0, 0, 0};
        SKEIN_ASSERT_OK(skein_stresslet_sum(1, &t[0], &t[1], &t[2], 1, &s[0], &s[1], &s[2], &q[0], &q[1],
                                            &q[2], &n[0], &n[1], &n[2], NULL, NULL, NULL, &d[0], &d[1], &d[2]));
        SKEIN_ASSERT_NEAR(d[0], -3.0 / (4 * PI) * 1 * 2 / 243.0, 1e-15);
        SKEIN_ASSERT_NEAR(d[1], -3.0 / (4 * PI) * 2 * 2 / 243.0, 1e-15);
    }
}

static void simd_matches_reference(void **state)
{
    int i;
    double e = 0, m = 0;
    (void)state;
    fill();
    zero(ux, uy, uz);
    zero(vx, vy, vz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(NT, tx, ty, tz, NS, sx, sy, sz, fx, fy, fz, 1.3, ux, uy, uz));
    SKEIN_ASSERT_OK(skein_stokeslet_sum_ref(NT, tx, ty, tz, NS, sx, sy, sz, fx, fy, fz, 1.3, vx, vy, vz));
    for (i = 0; i < NT; i++) {
        assert_true(isfinite(ux[i]) && isfinite(uy[i]) && isfinite(uz[i]));
        e = fmax(e, fabs(ux[i] - vx[i]) + fabs(uy[i] - vy[i]) + fabs(uz[i] - vz[i]));
        m = fmax(m, fabs(vx[i]) + fabs(vy[i]) + fabs(vz[i]));
    }
    print_message("stokeslet SIMD vs scalar: max diff / max |u| = %.2e\n", e / m);
    assert_true(e < 1e-12 * m);
    /* stresslet, with and without per-target subtraction */
    e = m = 0;
    zero(ux, uy, uz);
    zero(vx, vy, vz);
    SKEIN_ASSERT_OK(skein_stresslet_sum(NT, tx, ty, tz, NS, sx, sy, sz, fx, fy, fz, nx, ny, nz, cx, cy, cz, ux, uy, uz));
    SKEIN_ASSERT_OK(skein_stresslet_sum_ref(NT, tx, ty, tz, NS, sx, sy, sz, fx, fy, fz, nx, ny, nz, cx, cy, cz, vx, vy, vz));
    for (i = 0; i < NT; i++) {
        e = fmax(e, fabs(ux[i] - vx[i]) + fabs(uy[i] - vy[i]) + fabs(uz[i] - vz[i]));
        m = fmax(m, fabs(vx[i]) + fabs(vy[i]) + fabs(vz[i]));
    }
    print_message("stresslet SIMD vs scalar: max diff / max |u| = %.2e\n", e / m);
    assert_true(e < 1e-11 * m);
    /* subtraction is linear: S[q - c] = S[q] - S[c_t] with c_t constant per target */
    {
        double a[3] = {0, 0, 0}, b[3] = {0, 0, 0}, one = 1.0;
        static double ccx[NS], ccy[NS], ccz[NS];
        for (i = 0; i < NS; i++) {
            ccx[i] = cx[5]; ccy[i] = cy[5]; ccz[i] = cz[5];
        }
        (void)one;
        SKEIN_ASSERT_OK(skein_stresslet_sum(1, &tx[5], &ty[5], &tz[5], NS, sx, sy, sz, fx, fy, fz, nx, ny, nz,
                                            &cx[5], &cy[5], &cz[5], &a[0], &a[1], &a[2]));
        SKEIN_ASSERT_OK(skein_stresslet_sum(1, &tx[5], &ty[5], &tz[5], NS, sx, sy, sz, fx, fy, fz, nx, ny, nz,
                                            NULL, NULL, NULL, &b[0], &b[1], &b[2]));
        for (i = 0; i < NS; i++) {
            ccx[i] = -ccx[i]; ccy[i] = -ccy[i]; ccz[i] = -ccz[i];
        }
        SKEIN_ASSERT_OK(skein_stresslet_sum(1, &tx[5], &ty[5], &tz[5], NS, sx, sy, sz, ccx, ccy, ccz, nx, ny, nz,
                                            NULL, NULL, NULL, &b[0], &b[1], &b[2]));
        SKEIN_ASSERT_NEAR(a[0], b[0], 1e-12 * fabs(b[0]) + 1e-14);
        SKEIN_ASSERT_NEAR(a[1], b[1], 1e-12 * fabs(b[1]) + 1e-14);
    }
}

static void accumulates_and_masks_self(void **state)
{
    double t[3] = {0.1, 0.2, 0.3}, u[3] = {5, 6, 7}, f[3] = {1, 2, 3};
    (void)state;
    /* the only source is at the target: nothing added, no NaN */
    SKEIN_ASSERT_OK(skein_stokeslet_sum(1, &t[0], &t[1], &t[2], 1, &t[0], &t[1], &t[2], &f[0], &f[1], &f[2],
                                        1.0, &u[0], &u[1], &u[2]));
    assert_true(u[0] == 5 && u[1] == 6 && u[2] == 7);
    SKEIN_ASSERT_OK(skein_rotlet_sum(1, &t[0], &t[1], &t[2], 1, &t[0], &t[1], &t[2], &f[0], &f[1], &f[2],
                                     1.0, &u[0], &u[1], &u[2]));
    assert_true(u[0] == 5 && u[1] == 6 && u[2] == 7);
    SKEIN_ASSERT_OK(skein_stresslet_sum(1, &t[0], &t[1], &t[2], 1, &t[0], &t[1], &t[2], &f[0], &f[1], &f[2],
                                        &f[0], &f[1], &f[2], NULL, NULL, NULL, &u[0], &u[1], &u[2]));
    assert_true(u[0] == 5 && u[1] == 6 && u[2] == 7);
    /* errors */
    assert_int_equal(skein_stokeslet_sum(1, &t[0], &t[1], &t[2], 1, &t[0], &t[1], &t[2], &f[0], &f[1], &f[2],
                                         0.0, &u[0], &u[1], &u[2]), SKEIN_ERR_ARG);
    assert_int_equal(skein_stokeslet_sum(1, NULL, &t[1], &t[2], 1, &t[0], &t[1], &t[2], &f[0], &f[1], &f[2],
                                         1.0, &u[0], &u[1], &u[2]), SKEIN_ERR_ARG);
    assert_int_equal(skein_stresslet_sum(1, &t[0], &t[1], &t[2], 1, &t[0], &t[1], &t[2], &f[0], &f[1], &f[2],
                                         &f[0], &f[1], &f[2], &u[0], NULL, NULL, &u[0], &u[1], &u[2]), SKEIN_ERR_ARG);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(0, NULL, NULL, NULL, 0, NULL, NULL, NULL, NULL, NULL, NULL, 1.0,
                                        NULL, NULL, NULL));
}

static void threads_bit_identical(void **state)
{
    (void)state;
    fill();
    SKEIN_ASSERT_OK(skein_port_set_threads(1));
    zero(ux, uy, uz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(NT, tx, ty, tz, NS, sx, sy, sz, fx, fy, fz, 1.0, ux, uy, uz));
    SKEIN_ASSERT_OK(skein_stresslet_sum(NT, tx, ty, tz, NS, sx, sy, sz, fx, fy, fz, nx, ny, nz, cx, cy, cz, ux, uy, uz));
    SKEIN_ASSERT_OK(skein_rotlet_sum(NT, tx, ty, tz, NS, sx, sy, sz, nx, ny, nz, 1.0, ux, uy, uz));
    if (skein_port_set_threads(2) != SKEIN_OK) {
        print_message("port without threads (null port): 2-thread comparison skipped\n");
        skip();
    }
    assert_int_equal(skein_port_threads(), 2);
    zero(vx, vy, vz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(NT, tx, ty, tz, NS, sx, sy, sz, fx, fy, fz, 1.0, vx, vy, vz));
    SKEIN_ASSERT_OK(skein_stresslet_sum(NT, tx, ty, tz, NS, sx, sy, sz, fx, fy, fz, nx, ny, nz, cx, cy, cz, vx, vy, vz));
    SKEIN_ASSERT_OK(skein_rotlet_sum(NT, tx, ty, tz, NS, sx, sy, sz, nx, ny, nz, 1.0, vx, vy, vz));
    assert_memory_equal(ux, vx, sizeof ux);
    assert_memory_equal(uy, vy, sizeof uy);
    assert_memory_equal(uz, vz, sizeof uz);
}

static void point_force_windows(void **state)
{
    skein_point_force pf[2];
    double t[3] = {1, 2, 2}, u[3] = {0, 0, 0}, tot[3];
    (void)state;
    memset(pf, 0, sizeof pf);
    pf[0].force[0] = 1.0;
    pf[0].t_start = 0.0;
    pf[0].t_end = 1.0;
    pf[1].torque[2] = 2.0;
    pf[1].t_start = 0.5;
    pf[1].t_end = HUGE_VAL;
    assert_true(skein_point_force_active(&pf[0], 0.0));
    assert_false(skein_point_force_active(&pf[0], 1.0)); /* half-open window */
    assert_false(skein_point_force_active(&pf[1], 0.4));
    SKEIN_ASSERT_OK(skein_point_force_velocity(2, pf, 0.2, 0.5, 1, &t[0], &t[1], &t[2], &u[0], &u[1], &u[2]));
    SKEIN_ASSERT_NEAR(u[0], (10.0 / 9.0) / (12 * PI), 1e-15);
    SKEIN_ASSERT_NEAR(u[2], (2.0 / 9.0) / (12 * PI), 1e-15);
    memset(u, 0, sizeof u);
    SKEIN_ASSERT_OK(skein_point_force_velocity(2, pf, 2.0, 0.5, 1, &t[0], &t[1], &t[2], &u[0], &u[1], &u[2]));
    SKEIN_ASSERT_NEAR(u[0], -4.0 / (108 * PI), 1e-15);
    SKEIN_ASSERT_OK(skein_point_force_total(2, pf, 0.7, tot));
    SKEIN_ASSERT_NEAR(tot[0], 1.0, 0.0);
    SKEIN_ASSERT_OK(skein_point_force_total(2, pf, 1.5, tot));
    SKEIN_ASSERT_NEAR(tot[0], 0.0, 0.0);
    assert_int_equal(skein_point_force_velocity(SKEIN_MAX_POINT_FORCES + 1, pf, 0, 1, 1, &t[0], &t[1], &t[2],
                                                &u[0], &u[1], &u[2]), SKEIN_ERR_LIMIT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(stokeslet_closed_form),
        cmocka_unit_test(simd_matches_reference),
        cmocka_unit_test(accumulates_and_masks_self),
        cmocka_unit_test(threads_bit_identical),
        cmocka_unit_test(point_force_windows),
    };
    return cmocka_run_group_tests_name("stokes_kernels", tests, 0, 0);
}
