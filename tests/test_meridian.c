/* Meridional stream function and recirculating cells (tools/carpet_meridian.c) on flows whose
 * stream function is known in closed form: Hill's spherical vortex psi = rho^2 (1 - x^2 -
 * rho^2) / 2 (one cell, centre (0, 1/sqrt 2), circulation 5 int rho dA over the half disc =
 * 10/3), the two-cell field psi sin(pi x) and a rigid rotation about x (no meridional flow,
 * no cell). The trapezoid psi converges at order 2. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <math.h>
#include <stdlib.h>
#include <cmocka.h>
#include "carpet_meridian.h"
#include "skein_test.h"

#define PI 3.14159265358979323846
#define NMAX (161 * 81)
static double ux[NMAX], ur[NMAX], psi[NMAX];
static unsigned char fluid[NMAX];
static int label[NMAX];
static long stack_[NMAX];

/* psi = rho^2 (1 - x^2 - rho^2) / 2 * (two ? sin(pi x) : 1) inside the unit sphere: fill u
 * (u_x = psi_rho / rho, u_rho = -psi_x / rho, zero outside) on nx x nr points of [-1,1] x
 * [0,1]; return the largest error of the computed psi at the fluid points. */
static double field(long nx, long nr, int two, skein_meridian_cells *cs)
{
    long i, j;
    double err = 0.0;
    for (j = 0; j < nr; j++)
        for (i = 0; i < nx; i++) {
            const long k = j * nx + i;
            const double x = -1.0 + 2.0 * (double)i / (double)(nx - 1), r = (double)j / (double)(nr - 1);
            const double q = 1.0 - x * x - r * r, s = two ? sin(PI * x) : 1.0, ds = two ? PI * cos(PI * x) : 0.0;
            fluid[k] = q > 0.0;
            ux[k] = fluid[k] ? (q - r * r) * s : 0.0;                          /* psi_rho / rho */
            ur[k] = fluid[k] ? -r * (-x * s + 0.5 * q * ds) : 0.0;              /* -psi_x / rho */
        }
    skein_meridian_psi(nx, nr, 1.0, ux, psi);
    for (j = 0; j < nr; j++)
        for (i = 0; i < nx; i++) {
            const long k = j * nx + i;
            const double x = -1.0 + 2.0 * (double)i / (double)(nx - 1), r = (double)j / (double)(nr - 1);
            const double exact = 0.5 * r * r * (1.0 - x * x - r * r) * (two ? sin(PI * x) : 1.0);
            if (fluid[k] && fabs(psi[k] - exact) > err)
                err = fabs(psi[k] - exact);
        }
    assert_int_equal(skein_meridian_find_cells(nx, nr, -1.0, 1.0, 1.0, fluid, ux, ur, psi, 0.02, 0.0, label, stack_,
                                               cs), 0);
    return err;
}

static void hill_vortex_one_cell(void **state)
{
    skein_meridian_cells cs;
    double e1, e2;
    (void)state;
    e1 = field(81, 41, 0, &cs);
    e2 = field(161, 81, 0, &cs);
    /* second order: the error falls by 4 when h halves */
    assert_true(e2 < 1e-4);
    SKEIN_ASSERT_NEAR(log(e1 / e2) / log(2.0), 2.0, 0.1);
    assert_int_equal(cs.count, 1);
    assert_int_equal(cs.cell[0].sign, 1);
    SKEIN_ASSERT_NEAR(cs.cell[0].psi, 0.125, 1e-4);
    SKEIN_ASSERT_NEAR(cs.cell[0].x, 0.0, 1e-9);
    SKEIN_ASSERT_NEAR(cs.cell[0].rho, sqrt(0.5), 2e-3);
    /* omega_phi = 5 rho; the staircase edge of the half disc costs O(h) of the area */
    SKEIN_ASSERT_NEAR(cs.cell[0].area, PI / 2, 0.03);
    SKEIN_ASSERT_NEAR(cs.cell[0].circulation, 10.0 / 3.0, 0.05);
}

static void two_cells(void **state)
{
    skein_meridian_cells cs;
    double lo = 0.05, hi = 0.95, xc, rc, pc;
    int it;
    (void)state;
    /* the extremum of (1 - x^2)^2 sin(pi x) / 8 on (0, 1): pi (1 - x^2) cos(pi x) = 4 x sin(pi x) */
    for (it = 0; it < 200; it++) {
        const double mid = 0.5 * (lo + hi);
        if (PI * (1 - mid * mid) * cos(PI * mid) - 4 * mid * sin(PI * mid) > 0)
            lo = mid;
        else
            hi = mid;
    }
    xc = 0.5 * (lo + hi);
    rc = sqrt(0.5 * (1 - xc * xc));
    pc = 0.125 * (1 - xc * xc) * (1 - xc * xc) * sin(PI * xc);
    field(161, 81, 1, &cs);
    assert_int_equal(cs.count, 2);
    assert_int_equal(cs.cell[0].sign, -cs.cell[1].sign);
    SKEIN_ASSERT_NEAR(fabs(cs.cell[0].psi), pc, 2e-4);
    SKEIN_ASSERT_NEAR(fabs(cs.cell[1].psi), pc, 2e-4);
    SKEIN_ASSERT_NEAR(fabs(cs.cell[0].x), xc, 2e-3);
    SKEIN_ASSERT_NEAR(cs.cell[0].x, -cs.cell[1].x, 1e-9);
    SKEIN_ASSERT_NEAR(cs.cell[0].rho, rc, 2e-3);
    /* the cell of psi > 0 lies at x > 0 */
    assert_true(cs.cell[0].sign * cs.cell[0].x > 0);
    SKEIN_ASSERT_NEAR(cs.cell[0].circulation, -cs.cell[1].circulation, 1e-9);
}

static void rigid_rotation_has_no_cell(void **state)
{
    skein_meridian_cells cs;
    long k;
    (void)state;
    for (k = 0; k < 41 * 21; k++) {
        ux[k] = ur[k] = 0.0; /* u = omega e_x cross r is all u_phi */
        fluid[k] = 1;
    }
    skein_meridian_psi(41, 21, 1.0, ux, psi);
    assert_int_equal(skein_meridian_find_cells(41, 21, -1.0, 1.0, 1.0, fluid, ux, ur, psi, 0.02, 0.0, label, stack_,
                                               &cs), 0);
    assert_int_equal(cs.count, 0);
    SKEIN_ASSERT_NEAR(cs.psi_max, 0.0, 0.0);
    /* round-off-sized meridional flow stays below an absolute floor */
    for (k = 0; k < 41 * 21; k++)
        ux[k] = 1e-15 * sin(0.37 * (double)k);
    skein_meridian_psi(41, 21, 1.0, ux, psi);
    assert_int_equal(skein_meridian_find_cells(41, 21, -1.0, 1.0, 1.0, fluid, ux, ur, psi, 0.02, 1e-9, label, stack_,
                                               &cs), 0);
    assert_int_equal(cs.count, 0);
    assert_true(cs.dropped > 0);
}

/* skein_meridian_ring_mean on u = Omega e_x x r + f e_x + U e_y (a rotation, an axial flow and
 * a uniform cross flow, the m = 1 mode an off-axis nucleus adds): the mean is (f, 0, Omega rho)
 * exactly, the non-axisymmetric part is U^2, the swirl ranges over Omega rho -+ U; held
 * (solid) azimuths count as u = 0 in the mean and not in the swirl range. */
static void ring_mean_separates_modes(void **state)
{
    const double om = 0.7, f = -0.3, U = 0.2, rho = 0.8;
    double vx[32], vy[32], vz[32], mean[3], dev2, lo, hi, v2 = 0.0;
    unsigned char solid[32];
    int q, na;
    (void)state;
    for (na = 8; na <= 32; na += 24) {
        const double phi0 = na == 32 ? 1.1 : 0.0;
        for (q = 0; q < na; q++) {
            const double ph = phi0 + 2.0 * PI * q / na;
            vx[q] = f;
            vy[q] = -om * rho * sin(ph) + U;
            vz[q] = om * rho * cos(ph);
            solid[q] = 0;
        }
        skein_meridian_ring_mean(na, phi0, vx, vy, vz, solid, mean, &dev2, &lo, &hi);
        SKEIN_ASSERT_NEAR(mean[0], f, 1e-15);
        SKEIN_ASSERT_NEAR(mean[1], 0.0, 1e-15);
        SKEIN_ASSERT_NEAR(mean[2], om * rho, 1e-15);
        SKEIN_ASSERT_NEAR(dev2, U * U, 1e-15);
        /* u_phi = Omega rho - U sin(phi): the extremes are reached at the azimuths nearest -+ pi/2 */
        assert_true(hi <= om * rho + U + 1e-15 && hi > om * rho + U * cos(PI / na) - 1e-15);
        assert_true(lo >= om * rho - U - 1e-15 && lo < om * rho - U * cos(PI / na) + 1e-15);
    }
    /* two held azimuths (q = 0, 1 of 8): zero velocity in the mean; Pythagoras still holds */
    for (q = 0; q < 8; q++) {
        const double ph = 2.0 * PI * q / 8;
        solid[q] = q < 2;
        vx[q] = solid[q] ? 0.0 : f;
        vy[q] = solid[q] ? 0.0 : -om * rho * sin(ph) + U;
        vz[q] = solid[q] ? 0.0 : om * rho * cos(ph);
        v2 += vx[q] * vx[q] + vy[q] * vy[q] + vz[q] * vz[q];
    }
    skein_meridian_ring_mean(8, 0.0, vx, vy, vz, solid, mean, &dev2, &lo, &hi);
    SKEIN_ASSERT_NEAR(mean[0], 0.75 * f, 1e-15);
    SKEIN_ASSERT_NEAR(v2 / 8, mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2] + dev2, 1e-14);
    /* the solid q = 1 (phi = pi/4) would have u_phi = Omega rho - U sin(pi/4): not in the range */
    SKEIN_ASSERT_NEAR(hi, om * rho + U, 1e-15);
    SKEIN_ASSERT_NEAR(lo, om * rho - U, 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(hill_vortex_one_cell),
        cmocka_unit_test(two_cells),
        cmocka_unit_test(rigid_rotation_has_no_cell),
        cmocka_unit_test(ring_mean_separates_modes),
    };
    return cmocka_run_group_tests_name("meridian", tests, 0, 0);
}
