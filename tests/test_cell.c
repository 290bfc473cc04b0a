/* The kernel's cell model (include/skein_cell.h): init faults name what failed, time moves
 * without fibers, anchors on every shape (a surface of revolution included) lie on the
 * attachment surface, the observables' lattice, and the state serialization refusing a
 * wrong version, size or cell. All in static storage: any allocation fails the test. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_cell.h"
#include "skein_test.h"

static skein_cell cell, other;
static skein_cell_work work;
static unsigned char buf[1 << 20];

static const double PI = 3.14159265358979323846;

static void small_params(skein_cell_params *p)
{
    skein_cell_params_default(p);
    p->sim.fiber.nodes = 8;
    p->sim.fiber.motor_force = 0.05;
    p->sim.stepper.length_tol = 1e-3;
    p->sim.gmres_tol = 1e-8;
    p->radius = 2.0;
    p->wall_nodes = 200;
    p->dt = 0.1;
}

static void init_faults_name_the_item(void **state)
{
    skein_cell_params p;
    (void)state;
    small_params(&p);
    p.npf = 2;
    p.pf[1].position[0] = 5.0; /* outside the wall of radius 2.08 */
    p.pf[1].t_end = 1e300;
    p.pf[0].t_end = 1e300;
    assert_int_equal(skein_cell_init(&cell, &work, &p), SKEIN_ERR_GEOMETRY);
    assert_int_equal(cell.diag.fault, SKEIN_CELL_FAULT_POINT_FORCE);
    assert_int_equal(cell.diag.index, 1);
    small_params(&p);
    p.shape = SKEIN_CELL_SHAPE_NONE;
    p.count = 10;
    assert_int_equal(skein_cell_init(&cell, &work, &p), SKEIN_ERR_UNSUPPORTED);
    assert_int_equal(cell.diag.fault, SKEIN_CELL_FAULT_NO_WALL);
    small_params(&p);
    p.count = 400;
    p.min_spacing = 1.0; /* 400 discs of diameter 1 do not fit on area 50 */
    assert_int_equal(skein_cell_init(&cell, &work, &p), SKEIN_ERR_GEOMETRY);
    assert_int_equal(cell.diag.fault, SKEIN_CELL_FAULT_PLACEMENT);
    SKEIN_ASSERT_NEAR(cell.diag.area, 4 * PI * 4, 1e-3);
    small_params(&p);
    p.wall_nodes = 10; /* below the smallest ring grid */
    assert_int_equal(skein_cell_init(&cell, &work, &p), SKEIN_ERR_ARG);
    assert_int_equal(cell.diag.fault, SKEIN_CELL_FAULT_WALL_GRID);
}

static void time_advances_without_fibers(void **state)
{
    skein_cell_params p;
    skein_cell_observables o;
    int k;
    (void)state;
    small_params(&p);
    p.npf = 1;
    p.pf[0].force[2] = 1.0;
    p.pf[0].t_end = 1e300;
    SKEIN_ASSERT_OK(skein_cell_init(&cell, &work, &p));
    for (k = 0; k < 3; k++)
        SKEIN_ASSERT_OK(skein_cell_step(&cell, &work, 0.25, NULL));
    SKEIN_ASSERT_NEAR(skein_cell_time(&cell), 0.25, 0); /* 0.1, 0.2, clipped at 0.25 */
    assert_int_equal(skein_cell_steps(&cell), 3);
    SKEIN_ASSERT_NEAR(cell.sim.flow_t, 0.25, 0);
    assert_int_equal(skein_cell_step(&cell, &work, 0.25, NULL), SKEIN_ERR_ARG);
    SKEIN_ASSERT_OK(skein_cell_observe(&cell, &work, &o));
    assert_true(isnan(o.tip[0]));
    SKEIN_ASSERT_NEAR(o.net_force[2], 1.0, 1e-15); /* the point force, the fluid's only load */
    assert_true(cell.ns > 500 && cell.ns < 2000);
    assert_true(isfinite(o.omega[0]) && o.kinetic > 0);
}

/* Anchors of every shape lie on the attachment surface (the wall / offset) and every fiber
 * starts inside the wall; the revolution surface is a sphere given as a meridian polygon. */
static void anchors_on_every_shape(void **state)
{
    static double px[257], pr[257];
    skein_cell_params p;
    int shape, i;
    (void)state;
    for (i = 0; i < 257; i++) {
        double th = PI * i / 256.0;
        px[i] = 2.0 * cos(th);
        pr[i] = 2.0 * sin(th);
    }
    pr[0] = pr[256] = 0.0;
    for (shape = SKEIN_CELL_SHAPE_SPHERE; shape <= SKEIN_CELL_SHAPE_REVOLUTION; shape++) {
        double worst = 0, tol;
        const skein_fiber_set *s;
        small_params(&p);
        p.shape = shape;
        p.axes[0] = 2.5;
        p.axes[1] = 2.0;
        p.axes[2] = shape == SKEIN_CELL_SHAPE_ELLIPSOID ? 1.8 : 2.0;
        p.n_profile = 257;
        p.profile_x = px;
        p.profile_r = pr;
        p.count = 40;
        p.placement = shape % 2 ? SKEIN_CELL_PLACE_RANDOM : SKEIN_CELL_PLACE_FIBONACCI;
        p.min_spacing = 0.3;
        p.sim.hydro = SKEIN_HYDRO_NONE;
        SKEIN_ASSERT_OK(skein_cell_init(&cell, &work, &p));
        s = skein_cell_fibers(&cell);
        assert_int_equal(s->count, 40);
        for (i = 0; i < s->count; i++) {
            const double *x = s->fiber[i].anchor;
            double a = shape == SKEIN_CELL_SHAPE_SPHERE || shape == SKEIN_CELL_SHAPE_REVOLUTION ? 2.0 : p.axes[0];
            double b = shape == SKEIN_CELL_SHAPE_SPHERE || shape == SKEIN_CELL_SHAPE_REVOLUTION ? 2.0 : p.axes[1];
            double c = shape == SKEIN_CELL_SHAPE_SPHERE || shape == SKEIN_CELL_SHAPE_REVOLUTION ? 2.0 : p.axes[2];
            double f = x[0] * x[0] / (a * a) + x[1] * x[1] / (b * b) + x[2] * x[2] / (c * c);
            worst = fmax(worst, fabs(f - 1.0));
            assert_true(skein_wall_contains(skein_cell_wall(&cell), x[0], x[1], x[2]));
        }
        /* the spline through 257 samples of the circle is within ~1e-6 of it */
        tol = shape == SKEIN_CELL_SHAPE_REVOLUTION ? 1e-5 : 1e-12;
        if (!(worst <= tol))
            fail_msg("shape %d: anchors off the attachment surface by %g", shape, worst);
    }
}

static void state_round_trip_and_refusals(void **state)
{
    skein_cell_params p;
    skein_cell_state_info info;
    size_t n;
    int k;
    (void)state;
    small_params(&p);
    p.count = 12;
    p.perturbation = 1e-2;
    SKEIN_ASSERT_OK(skein_cell_init(&cell, &work, &p));
    SKEIN_ASSERT_OK(skein_cell_init(&other, &work, &p));
    for (k = 0; k < 3; k++)
        SKEIN_ASSERT_OK(skein_cell_step(&cell, &work, 1e9, NULL));
    n = skein_cell_state_size(&cell);
    assert_true(n < sizeof buf);
    assert_int_equal(skein_cell_save(&cell, buf, n - 1), SKEIN_ERR_ARG);
    SKEIN_ASSERT_OK(skein_cell_save(&cell, buf, n));
    SKEIN_ASSERT_OK(skein_cell_state_peek(buf, n, &info));
    assert_int_equal(info.count, 12);
    assert_int_equal(info.nodes, 8);
    assert_int_equal(info.steps, 3);
    SKEIN_ASSERT_NEAR(info.t, skein_cell_time(&cell), 0);
    assert_int_equal(skein_cell_load(&other, buf, n - 8), SKEIN_ERR_FORMAT);
    buf[4] ^= 1; /* version */
    assert_int_equal(skein_cell_load(&other, buf, n), SKEIN_ERR_FORMAT);
    assert_int_equal(skein_cell_state_peek(buf, n, &info), SKEIN_ERR_FORMAT);
    buf[4] ^= 1;
    SKEIN_ASSERT_OK(skein_cell_load(&other, buf, n));
    assert_int_equal(skein_cell_steps(&other), 3);
    SKEIN_ASSERT_OK(skein_cell_step(&cell, &work, 1e9, NULL));
    SKEIN_ASSERT_OK(skein_cell_step(&other, &work, 1e9, NULL));
    assert_memory_equal(cell.sim.set.fiber, other.sim.set.fiber, 12 * sizeof(skein_fiber));
    /* a cell of another fiber count refuses it */
    p.count = 13;
    SKEIN_ASSERT_OK(skein_cell_init(&other, &work, &p));
    assert_int_equal(skein_cell_load(&other, buf, n), SKEIN_ERR_FORMAT);
}

static void spheroid_protocol_keeps_shapes(void **state)
{
    skein_cell_params p;
    static skein_fiber out[12];
    double ab[2], q[9], axis[3] = {0, 0, 1};
    int bad, i;
    (void)state;
    small_params(&p);
    p.count = 12;
    SKEIN_ASSERT_OK(skein_cell_init(&cell, &work, &p));
    SKEIN_ASSERT_OK(skein_cell_spheroid_protocol(cell.sim.set.fiber, 12, 8, 2.0, 1.5, axis, out, ab, q, &bad));
    assert_int_equal(bad, -1);
    SKEIN_ASSERT_NEAR(ab[0], 1.5 * ab[1], 1e-12);
    for (i = 0; i < 12; i++) {
        const double *x = out[i].anchor;
        SKEIN_ASSERT_NEAR(x[0] * x[0] / (ab[0] * ab[0]) + (x[1] * x[1] + x[2] * x[2]) / (ab[1] * ab[1]), 1.0, 1e-9);
    }
    assert_int_equal(skein_cell_spheroid_protocol(cell.sim.set.fiber, 12, 8, 2.0, 0.5, axis, out, ab, q, &bad),
                     SKEIN_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(init_faults_name_the_item),
        cmocka_unit_test(time_advances_without_fibers),
        cmocka_unit_test(anchors_on_every_shape),
        cmocka_unit_test(state_round_trip_and_refusals),
        cmocka_unit_test(spheroid_protocol_keeps_shapes),
    };
    return cmocka_run_group_tests_name("cell", tests, 0, 0);
}
