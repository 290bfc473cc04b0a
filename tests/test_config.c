/* The host configuration layer: defaults lie inside their own ranges, the resolved config
 * written to run.ini reads back to the identical struct, repeated sections are counted. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "config.h"
#include "skein_test.h"

static skein_cfg a, b;

static void write_then_load_is_identity(void **state)
{
    char err[SKEIN_CFG_ERR_MAX], *text = 0;
    size_t len = 0;
    FILE *m;
    const char *src = "[run]\ndt = 0.003\nseed = 42\nimplicit_hydro = lagged\nsummation = fast\n"
                      "summation_tol = 2.5e-6\n"
                      "[periphery]\nshape = ellipsoid\naxes = 7 5 3.25\noffset = 1\n"
                      "[fibers]\ncount = 3\nmotor_force = 0.123456789012345678\nmobility = leading\n"
                      "[fiber]\nanchor = 0 0 -4.5\ndirection = 0 0 1\n"
                      "[fiber]\nanchor = 1 2 3\n"
                      "[point_force]\nposition = 0.5 0 0\nforce = 0 0 1\nt_end = 2\n"
                      "[nucleus]\nradius = 1.5\n[carpet]\ninitial = swirl_y\n";
    (void)state;
    skein_test_allow_heap(1);
    assert_int_equal(skein_cfg_load_string("t.ini", src, &a, err, sizeof err), 0);
    assert_int_equal(a.n_fiber, 2);
    assert_int_equal(a.n_point_force, 1);
    assert_true(a.has_nucleus && a.has_carpet);
    assert_int_equal(a.carpet.initial, SKEIN_CFG_CARPET_SWIRL_Y);
    assert_int_equal(a.run.implicit_hydro, SKEIN_CFG_HYDRO_LAGGED);
    assert_int_equal(a.run.summation, SKEIN_SUM_FAST);
    assert_true(a.run.summation_tol == 2.5e-6);
    assert_true(a.fiber[1].direction[2] == 1.0); /* default of a repeated section */
    assert_true(a.fibers.motor_force == 0.123456789012345678);
    m = open_memstream(&text, &len);
    assert_non_null(m);
    assert_int_equal(skein_cfg_write(&a, m), 0);
    fclose(m);
    assert_int_equal(skein_cfg_load_string("t.ini", text, &b, err, sizeof err), 0);
    free(text);
    skein_test_allow_heap(0);
    a.fiber[0].line = b.fiber[0].line = 0;
    a.fiber[1].line = b.fiber[1].line = 0;
    a.point_force[0].line = b.point_force[0].line = 0;
    assert_memory_equal(&a, &b, sizeof a);
}

static void defaults_parse_and_match_help(void **state)
{
    char err[SKEIN_CFG_ERR_MAX];
    (void)state;
    skein_cfg_defaults(&a);
    assert_int_equal(skein_cfg_load_string("empty.ini", "; nothing\n", &b, err, sizeof err), 0);
    assert_string_equal(b.path, "empty.ini");
    memset(b.path, 0, sizeof b.path);
    assert_memory_equal(&a, &b, sizeof a);
    assert_true(a.fluid.viscosity == 1.0);
    assert_int_equal(a.run.summation, SKEIN_SUM_AUTO);
    assert_true(a.run.summation_tol == 1e-7);
    assert_true(a.periphery.offset == 1.04);
    assert_int_equal(a.fibers.nodes, 32 <= SKEIN_FIBER_NODES ? 32 : a.fibers.nodes);
}

static void error_names_line_and_range(void **state)
{
    char err[SKEIN_CFG_ERR_MAX];
    (void)state;
    assert_int_equal(skein_cfg_load_string("x.ini", "[run]\n\n\ngmres_tol = 2\n", &a, err, sizeof err), 2);
    assert_string_equal(err, "x.ini:4: [run] gmres_tol = 2: out of range (allowed (0, 1))");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(write_then_load_is_identity),
        cmocka_unit_test(defaults_parse_and_match_help),
        cmocka_unit_test(error_names_line_and_range),
    };
    return cmocka_run_group_tests_name("config", tests, 0, 0);
}
