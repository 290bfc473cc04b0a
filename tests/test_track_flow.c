/* Tracking pipeline, flow statistics: the direct ellipse fit (exact points, a far
 * off-origin ellipse, noisy points, degenerate input), the cell frame, grid interpolation
 * with the growing radius, velocity vectors, flow angle bins, handedness of a rigid
 * rotation and the curl of a vortex. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_track.h"
#include "skein_test.h"

#define PI 3.14159265358979323846

static unsigned long rs = 4242;
static double urand(void)
{
    rs = rs * 6364136223846793005UL + 1442695040888963407UL;
    return ((double)(rs >> 11) + 0.5) / 9007199254740992.0;
}
static double nrand(void)
{
    double u = urand(), v = urand();
    return sqrt(-2.0 * log(u)) * cos(2.0 * PI * v);
}

static double angdiff(double a, double b)
{
    double d = fmod(a - b, PI);
    if (d > PI / 2)
        d -= PI;
    if (d < -PI / 2)
        d += PI;
    return fabs(d);
}

static void ellipse_points(double cx, double cy, double a, double b, double ang, long n,
                           double t0, double t1, double noise, double *x, double *y)
{
    long i;
    for (i = 0; i < n; i++) {
        double t = t0 + (t1 - t0) * i / n, u = a * cos(t), v = b * sin(t);
        x[i] = cx + u * cos(ang) - v * sin(ang) + noise * nrand();
        y[i] = cy + u * sin(ang) + v * cos(ang) + noise * nrand();
    }
}

static void check_fit(double cx, double cy, double a, double b, double ang, long n, double t0,
                      double t1, double noise, double tol, const char *what)
{
    static double x[4000], y[4000];
    skein_track_ellipse e;
    double ec, ea, eb, eang;
    long i;
    ellipse_points(cx, cy, a, b, ang, n, t0, t1, noise, x, y);
    SKEIN_ASSERT_OK(skein_track_ellipse_fit(x, y, n, &e));
    ec = hypot(e.cx - cx, e.cy - cy) / a;
    ea = fabs(e.a - a) / a;
    eb = fabs(e.b - b) / b;
    eang = angdiff(e.angle, ang);
    print_message("ellipse %-22s centre %.2e  a %.2e  b %.2e (relative), angle %.2e rad\n", what,
                  ec, ea, eb, eang);
    assert_true(ec < tol && ea < tol && eb < tol && eang < tol * 10);
    /* the conic vanishes on exact points (relative to its gradient scale) */
    if (noise == 0)
        for (i = 0; i < n; i += 7) {
            const double *q = e.conic;
            double X = x[i], Y = y[i];
            double val = q[0] * X * X + q[1] * X * Y + q[2] * Y * Y + q[3] * X + q[4] * Y + q[5];
            double gx = 2 * q[0] * X + q[1] * Y + q[3], gy = q[1] * X + 2 * q[2] * Y + q[4];
            assert_true(fabs(val) / hypot(gx, gy) < 1e-6 * a);
        }
}

static void ellipse_fit_exact_offset_noisy(void **state)
{
    (void)state;
    check_fit(3.0, -2.0, 5.0, 2.0, 0.6, 40, 0, 2 * PI, 0, 1e-9, "exact");
    check_fit(1.0e5, 2.0e5, 250.0, 100.0, -0.3, 60, 0, 2 * PI, 0, 1e-7, "far off-origin");
    check_fit(-40.0, 12.0, 300.0, 120.0, 1.4, 100, 0.3, 2.4, 0, 1e-7, "arc of 120 deg");
    check_fit(250.0, 180.0, 240.0, 110.0, 0.2, 400, 0, 2 * PI, 2.4, 0.005, "noisy 1%");
    check_fit(0.0, 0.0, 1.0, 1.0 - 1e-3, 0.0, 50, 0, 2 * PI, 0, 1e-6, "near circle");
}

static void ellipse_fit_degenerate(void **state)
{
    double x[10], y[10];
    skein_track_ellipse e;
    int i;
    (void)state;
    for (i = 0; i < 10; i++) {
        x[i] = 7.5;
        y[i] = -3.0;
    }
    assert_int_equal(skein_track_ellipse_fit(x, y, 10, &e), SKEIN_ERR_GEOMETRY);
    for (i = 0; i < 10; i++) {
        x[i] = 1000.0 + 2.0 * i;
        y[i] = 5.0 - 0.5 * i;
    }
    assert_int_equal(skein_track_ellipse_fit(x, y, 10, &e), SKEIN_ERR_GEOMETRY);
    assert_int_equal(skein_track_ellipse_fit(x, y, 4, &e), SKEIN_ERR_ARG);
    x[3] = NAN;
    assert_int_equal(skein_track_ellipse_fit(x, y, 10, &e), SKEIN_ERR_ARG);
    assert_int_equal(skein_track_ellipse_fit(NULL, y, 10, &e), SKEIN_ERR_ARG);
}

static void cell_frame_orientation(void **state)
{
    skein_track_ellipse e;
    skein_track_frame f;
    double s, t;
    (void)state;
    memset(&e, 0, sizeof e);
    e.cx = 10;
    e.cy = 20;
    e.a = 100;
    e.b = 40;
    e.angle = 0.0;
    SKEIN_ASSERT_OK(skein_track_cell_frame(&e, 200, 21, &f));
    SKEIN_ASSERT_NEAR(f.e1[0], 1, 1e-15);
    SKEIN_ASSERT_NEAR(f.e2[1], 1, 1e-15);
    SKEIN_ASSERT_OK(skein_track_cell_frame(&e, -200, 21, &f));
    SKEIN_ASSERT_NEAR(f.e1[0], -1, 1e-15);
    SKEIN_ASSERT_NEAR(f.e2[1], -1, 1e-15);
    assert_int_equal(skein_track_frame_coords(&f, 10 - 100, 20, 1.0, &s, &t), 1);
    SKEIN_ASSERT_NEAR(s, 1.0, 1e-15); /* the posterior pole is s = +1 */
    assert_int_equal(skein_track_frame_coords(&f, 10 - 80, 20, 0.75, &s, &t), 0);
    assert_int_equal(skein_track_frame_coords(&f, 10, 20 + 29, 0.75, &s, &t), 1);
    assert_int_equal(skein_track_cell_frame(&e, 10, 20, &f), SKEIN_ERR_ARG);
}

static void grid_interp_radius_growth(void **state)
{
    static skein_track_vec v[2000];
    static double scratch[2000], d2[2000];
    double gx[3] = {0, 0, 50}, gy[3] = {0, 0, 50}, gvx[3], gvy[3], rad[3];
    long cnt[3], n = 0, i, j;
    (void)state;
    /* dense symmetric lattice around the origin with a linear field v = (1 + 0.1 x, -0.2 y) */
    for (i = -10; i <= 10; i++)
        for (j = -10; j <= 10; j++) {
            v[n].x = i * 0.5;
            v[n].y = j * 0.5;
            v[n].vx = 1 + 0.1 * v[n].x;
            v[n].vy = -0.2 * v[n].y;
            n++;
        }
    SKEIN_ASSERT_OK(skein_track_grid_interp(v, n, gx, gy, 1, 2.0, 30, scratch, gvx, gvy, cnt, rad));
    SKEIN_ASSERT_NEAR(gvx[0], 1.0, 1e-12); /* symmetric set: the mean is the value at the node */
    SKEIN_ASSERT_NEAR(gvy[0], 0.0, 1e-12);
    SKEIN_ASSERT_NEAR(rad[0], 2.0, 0);
    assert_true(cnt[0] >= 30);
    /* sparse vectors: fewer than 30 within 5 um of node (50,50): the radius grows to the
     * 30th nearest */
    n = 0;
    for (i = 0; i < 200; i++) {
        v[n].x = 50 + 40 * (urand() - 0.5);
        v[n].y = 50 + 40 * (urand() - 0.5);
        v[n].vx = 2.0;
        v[n].vy = 3.0;
        d2[n] = (v[n].x - 50) * (v[n].x - 50) + (v[n].y - 50) * (v[n].y - 50);
        n++;
    }
    SKEIN_ASSERT_OK(skein_track_grid_interp(v, n, gx + 2, gy + 2, 1, 5.0, 30, scratch, gvx, gvy, cnt, rad));
    {
        long below = 0;
        for (i = 0; i < n; i++)
            if (d2[i] < rad[0] * rad[0] * (1 - 1e-12))
                below++;
        assert_int_equal(below, 29); /* exactly 29 strictly closer than the 30th */
    }
    assert_int_equal(cnt[0], 30);
    assert_true(rad[0] > 5.0);
    SKEIN_ASSERT_NEAR(gvx[0], 2.0, 1e-12);
    SKEIN_ASSERT_NEAR(gvy[0], 3.0, 1e-12);
    assert_int_equal(skein_track_grid_interp(v, n, gx, gy, 1, 0.0, 30, scratch, gvx, gvy, cnt, rad),
                     SKEIN_ERR_ARG);
}

static void velocities_from_links(void **state)
{
    skein_track_spot s[3];
    skein_track_link l[2];
    skein_track_vec v[2];
    (void)state;
    memset(s, 0, sizeof s);
    s[0].frame = 0; s[0].x = 1; s[0].y = 2;
    s[1].frame = 1; s[1].x = 3; s[1].y = 1;
    s[2].frame = 3; s[2].x = 7; s[2].y = 1; s[2].z = 4;
    l[0].source = 0; l[0].target = 1; l[0].track = 0;
    l[1].source = 1; l[1].target = 2; l[1].track = 0;
    SKEIN_ASSERT_OK(skein_track_velocities(s, 3, l, 2, 0.5, v));
    SKEIN_ASSERT_NEAR(v[0].vx, 4.0, 1e-15);
    SKEIN_ASSERT_NEAR(v[0].vy, -2.0, 1e-15);
    SKEIN_ASSERT_NEAR(v[0].x, 2.0, 1e-15);
    SKEIN_ASSERT_NEAR(v[1].vx, 4.0, 1e-15); /* 4 um over 2 frames of 0.5 s */
    SKEIN_ASSERT_NEAR(v[1].vz, 4.0, 1e-15);
    SKEIN_ASSERT_NEAR(v[1].z, 2.0, 1e-15);
    l[1].source = 2; l[1].target = 1;
    assert_int_equal(skein_track_velocities(s, 3, l, 2, 0.5, v), SKEIN_ERR_ARG);
    assert_int_equal(skein_track_velocities(s, 3, l, 1, 0.0, v), SKEIN_ERR_ARG);
}

/* A rigid rotation w about an axis in the x-y plane at angle phi to the long axis, seen in a
 * slab at height h: in-plane v = w x (x, y, h) = w h (sin phi, -cos phi). */
static void rotation_field(double w, double phi, double h, int side, int nx, int ny, double x0,
                           double y0, double hh, double *gvx, double *gvy, long *cnt)
{
    int i, j;
    for (j = 0; j < ny; j++)
        for (i = 0; i < nx; i++) {
            long g = (long)j * nx + i;
            (void)x0; (void)y0; (void)hh;
            gvx[g] = w * side * h * sin(phi);
            gvy[g] = -w * side * h * cos(phi);
            cnt[g] = 40;
        }
}

static void theta_handedness_curl(void **state)
{
    static double gvx[41 * 21], gvy[41 * 21];
    static long cnt[41 * 21];
    skein_track_ellipse e;
    skein_track_frame f;
    skein_track_bins b;
    const int nx = 41, ny = 21;
    const double x0 = -200, y0 = -100, h = 10;
    double phis[3] = {0.0, PI / 6, PI / 2};
    int k, i, j;
    (void)state;
    memset(&e, 0, sizeof e);
    e.a = 200;
    e.b = 100;
    SKEIN_ASSERT_OK(skein_track_cell_frame(&e, 500, 0, &f)); /* posterior at +x */
    for (k = 0; k < 3; k++) {
        rotation_field(0.01, phis[k], 80, 1, nx, ny, x0, y0, h, gvx, gvy, cnt);
        SKEIN_ASSERT_OK(skein_track_flow_bins(&f, gvx, gvy, cnt, nx, ny, x0, y0, h, 0.75, 6, 1, 0, &b));
        print_message("rigid rotation phi %.0f deg: theta %.6f deg (expected %.0f), handedness %+d\n",
                      phis[k] * 180 / PI, b.theta_all, 90 - phis[k] * 180 / PI, b.handedness);
        SKEIN_ASSERT_NEAR(b.theta_all, 90.0 - phis[k] * 180 / PI, 1e-9);
        for (i = 0; i < 6; i++) {
            assert_true(b.count[i] > 0);
            SKEIN_ASSERT_NEAR(b.theta[i], 90.0 - phis[k] * 180 / PI, 1e-9);
        }
        if (k < 2)
            assert_int_equal(b.handedness, +1); /* w along +e1 (posterior): right-handed +1 */
        else
            assert_int_equal(b.handedness, 0); /* phi = 90: no rotation about the long axis */
        SKEIN_ASSERT_NEAR(b.max_curl, 0.0, 1e-15);
    }
    rotation_field(-0.01, 0.0, 80, 1, nx, ny, x0, y0, h, gvx, gvy, cnt);
    SKEIN_ASSERT_OK(skein_track_flow_bins(&f, gvx, gvy, cnt, nx, ny, x0, y0, h, 0.75, 6, 1, 0, &b));
    assert_int_equal(b.handedness, -1);
    /* the same field seen from the other slab (-z side) reverses the in-plane flow */
    rotation_field(0.01, 0.0, 80, -1, nx, ny, x0, y0, h, gvx, gvy, cnt);
    SKEIN_ASSERT_OK(skein_track_flow_bins(&f, gvx, gvy, cnt, nx, ny, x0, y0, h, 0.75, 6, -1, 0, &b));
    assert_int_equal(b.handedness, +1);
    /* posterior at -x: the rotation vector now points anterior */
    SKEIN_ASSERT_OK(skein_track_cell_frame(&e, -500, 0, &f));
    rotation_field(0.01, 0.0, 80, 1, nx, ny, x0, y0, h, gvx, gvy, cnt);
    SKEIN_ASSERT_OK(skein_track_flow_bins(&f, gvx, gvy, cnt, nx, ny, x0, y0, h, 0.75, 6, 1, 0, &b));
    assert_int_equal(b.handedness, -1);
    /* a vortex v = Omega (-y, x): curl 2 Omega, flagged above the threshold */
    for (j = 0; j < ny; j++)
        for (i = 0; i < nx; i++) {
            double X = x0 + i * h, Y = y0 + j * h;
            gvx[j * nx + i] = -0.003 * Y;
            gvy[j * nx + i] = 0.003 * X;
        }
    SKEIN_ASSERT_OK(skein_track_flow_bins(&f, gvx, gvy, cnt, nx, ny, x0, y0, h, 0.75, 6, 1, 0.005, &b));
    SKEIN_ASSERT_NEAR(b.max_curl, 0.006, 1e-12);
    assert_int_equal(b.vortex, 1);
    SKEIN_ASSERT_OK(skein_track_flow_bins(&f, gvx, gvy, cnt, nx, ny, x0, y0, h, 0.75, 6, 1, 0.01, &b));
    assert_int_equal(b.vortex, 0);
    assert_int_equal(skein_track_flow_bins(&f, gvx, gvy, cnt, nx, ny, x0, y0, h, 0.75, 0, 1, 0, &b),
                     SKEIN_ERR_ARG);
}

/* The paper's grid rule: per-box counts and means, NaN below the minimum, vectors outside
 * every box ignored, argument checks. */
static void grid_boxes_rule(void **state)
{
    static skein_track_vec v[64];
    double gvx[6], gvy[6];
    long cnt[6], n = 0, k;
    (void)state;
    memset(v, 0, sizeof v);
    /* 2 x 3 boxes of 5 from (0, 0): box 0 gets 3 vectors, box 4 (i = 1, j = 1) gets 2 */
    for (k = 0; k < 3; k++, n++) {
        v[n].x = 1 + k;
        v[n].y = 2;
        v[n].vx = k;
        v[n].vy = -1;
    }
    for (k = 0; k < 2; k++, n++) {
        v[n].x = 7.5;
        v[n].y = 5.0 + k; /* y = 5 starts box row 1: [5, 10) */
        v[n].vx = 4;
        v[n].vy = 2 * k;
    }
    v[n].x = -0.1; /* outside every box */
    v[n++].y = 1;
    v[n].x = 10.0; /* right edge of box column 1 is open: outside */
    v[n++].y = 1;
    SKEIN_ASSERT_OK(skein_track_grid_boxes(v, n, 0, 0, 5, 2, 3, 2, gvx, gvy, cnt));
    assert_int_equal(cnt[0], 3);
    SKEIN_ASSERT_NEAR(gvx[0], 1.0, 1e-15);
    SKEIN_ASSERT_NEAR(gvy[0], -1.0, 1e-15);
    assert_int_equal(cnt[3], 2);
    SKEIN_ASSERT_NEAR(gvx[3], 4.0, 1e-15);
    SKEIN_ASSERT_NEAR(gvy[3], 1.0, 1e-15);
    assert_int_equal(cnt[1] + cnt[2] + cnt[4] + cnt[5], 0);
    assert_true(isnan(gvx[1]) && isnan(gvy[5]));
    /* with a minimum of 3 the two-vector box is dropped */
    SKEIN_ASSERT_OK(skein_track_grid_boxes(v, n, 0, 0, 5, 2, 3, 3, gvx, gvy, cnt));
    assert_int_equal(cnt[3], 2);
    assert_true(isnan(gvx[3]));
    assert_false(isnan(gvx[0]));
    assert_int_equal(skein_track_grid_boxes(v, n, 0, 0, 0, 2, 3, 3, gvx, gvy, cnt), SKEIN_ERR_ARG);
    assert_int_equal(skein_track_grid_boxes(v, n, 0, 0, 5, 0, 3, 3, gvx, gvy, cnt), SKEIN_ERR_ARG);
    assert_int_equal(skein_track_grid_boxes(v, n, 0, 0, 5, 2, 3, 0, gvx, gvy, cnt), SKEIN_ERR_ARG);
    assert_int_equal(skein_track_grid_boxes(NULL, n, 0, 0, 5, 2, 3, 3, gvx, gvy, cnt), SKEIN_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ellipse_fit_exact_offset_noisy),
        cmocka_unit_test(ellipse_fit_degenerate),
        cmocka_unit_test(cell_frame_orientation),
        cmocka_unit_test(grid_interp_radius_growth),
        cmocka_unit_test(grid_boxes_rule),
        cmocka_unit_test(velocities_from_links),
        cmocka_unit_test(theta_handedness_curl),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
