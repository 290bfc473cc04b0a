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
#include "cell_cfg.h"
#include "model.h"
#include "skein_test.h"

#define SKEIN_STR2(x) #x
#define SKEIN_STR(x) SKEIN_STR2(x)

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
    memset(&a.lines, 0, sizeof a.lines);
    memset(&b.lines, 0, sizeof b.lines);
    assert_memory_equal(&a, &b, sizeof a);
}

/* Keys added after runs were made (steric_*) are written only off their defaults, so the
 * physics hash of an older run's config, which hashes the written text, does not move. */
static void late_keys_are_written_only_when_set(void **state)
{
    char err[SKEIN_CFG_ERR_MAX], *text = 0;
    size_t len = 0;
    FILE *m;
    int set;
    (void)state;
    for (set = 0; set < 2; set++) {
        skein_test_allow_heap(1);
        assert_int_equal(skein_cfg_load_string("t.ini", set ? "[fibers]\nsteric_strength = 2.5\n" : "[fibers]\n",
                                               &a, err, sizeof err), 0);
        m = open_memstream(&text, &len);
        assert_non_null(m);
        assert_int_equal(skein_cfg_write(&a, m), 0);
        fclose(m);
        assert_int_equal(strstr(text, "steric_strength = 2.5\n") != 0, set);
        assert_null(strstr(text, "steric_range")); /* at its default both times */
        assert_int_equal(skein_cfg_load_string("t.ini", text, &b, err, sizeof err), 0);
        assert_true(b.fibers.steric_strength == (set ? 2.5 : 0.0));
        free(text);
        text = 0;
        skein_test_allow_heap(0);
    }
}

static void defaults_parse_and_match_help(void **state)
{
    char err[SKEIN_CFG_ERR_MAX];
    (void)state;
    skein_cfg_defaults(&a);
    assert_int_equal(skein_cfg_load_string("empty.ini", "[run]\n; nothing else\n", &b, err, sizeof err), 0);
    assert_string_equal(b.path, "empty.ini");
    assert_int_equal(b.lines.section[SKEIN_CFG_SEC_RUN], 1);
    memset(b.path, 0, sizeof b.path);
    memset(&b.lines, 0, sizeof b.lines);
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

/* One source of defaults: every key of the INI table either maps onto a kernel parameter
 * whose default it equals (through the host's own config -> params mapping), or is the
 * host's (run loop, output, files) or another model's, as listed here. A new key fails this
 * test until it is classified. */
static skein_cell_params kd, hd;

#define SAME(expr) ((hd.expr) == (kd.expr))
static int cell_key_matches(const char *sec, const char *key)
{
    const skein_fiber_params *hf = &hd.sim.fiber, *kf = &kd.sim.fiber;
    const skein_fiber_stepper *hs = &hd.sim.stepper, *ks = &kd.sim.stepper;
    const skein_point_force *hp = &hd.pf[0], *kp = &kd.pf[0];
#define KEY(s, k) (!strcmp(sec, s) && !strcmp(key, k))
    if (KEY("run", "dt")) return SAME(dt);
    if (KEY("run", "seed")) return SAME(seed);
    if (KEY("run", "adaptive")) return hs->adaptive == ks->adaptive;
    if (KEY("run", "dt_min")) return hs->dt_min == ks->dt_min;
    if (KEY("run", "dt_max")) return hs->dt_max == ks->dt_max;
    if (KEY("run", "length_tol")) return hs->length_tol == ks->length_tol;
    if (KEY("run", "gmres_tol")) return SAME(sim.gmres_tol);
    if (KEY("run", "time_tol")) return SAME(sim.time_tol);
    if (KEY("run", "summation")) return (int)hd.sim.summation == (int)kd.sim.summation;
    if (KEY("run", "summation_tol")) return SAME(sim.summation_tol);
    if (KEY("run", "time_order")) return hf->time_order == kf->time_order;
    if (KEY("run", "implicit_hydro")) return SAME(sim.hydro);
    if (KEY("fluid", "viscosity")) return hf->viscosity == kf->viscosity;
    if (KEY("periphery", "shape")) return SAME(shape);
    if (KEY("periphery", "radius")) return SAME(radius);
    if (KEY("periphery", "axes")) return !memcmp(hd.axes, kd.axes, sizeof hd.axes);
    if (KEY("periphery", "nodes")) return SAME(wall_nodes);
    if (KEY("periphery", "offset")) return SAME(offset);
    if (KEY("periphery", "near_wall")) return (a.periphery.near_wall != 0) == (kd.near != NULL); /* off */
    if (KEY("fibers", "count")) return SAME(count);
    if (KEY("fibers", "length")) return hf->length == kf->length;
    if (KEY("fibers", "nodes")) return hf->nodes == kf->nodes;
    if (KEY("fibers", "bending_rigidity")) return hf->bending_rigidity == kf->bending_rigidity;
    if (KEY("fibers", "radius")) return hf->radius == kf->radius;
    if (KEY("fibers", "motor_force")) return hf->motor_force == kf->motor_force;
    if (KEY("fibers", "cargo_reaction")) return hf->cargo_reaction == kf->cargo_reaction;
    if (KEY("fibers", "placement")) return SAME(placement);
    if (KEY("fibers", "min_spacing")) return SAME(min_spacing);
    if (KEY("fibers", "perturbation")) return SAME(perturbation);
    if (KEY("fibers", "mobility")) return hf->mobility == kf->mobility;
    if (KEY("fibers", "steric_strength")) return SAME(sim.steric_strength);
    if (KEY("fibers", "steric_range")) return SAME(sim.steric_range);
    if (KEY("point_force", "position")) return !memcmp(hp->position, kp->position, sizeof hp->position);
    if (KEY("point_force", "force")) return !memcmp(hp->force, kp->force, sizeof hp->force);
    if (KEY("point_force", "torque")) return !memcmp(hp->torque, kp->torque, sizeof hp->torque);
    if (KEY("point_force", "t_start")) return hp->t_start == kp->t_start;
    if (KEY("point_force", "t_end")) return hp->t_end == kp->t_end;
#undef KEY
    return -1; /* not a cell-model parameter */
}
#undef SAME

/* Keys without a kernel default of the cell model, and why. */
static const char *not_cell_key(const char *sec, const char *key)
{
    static const char *const host[][2] = {
        {"run", "t_final"}, {"run", "output_interval"}, {"run", "checkpoint_interval"}, {"run", "threads"},
        {"periphery", "profile"}, {"fibers", "initial_state"}, {"fiber", "anchor"}, {"fiber", "direction"},
    };
    size_t i;
    for (i = 0; i < sizeof host / sizeof host[0]; i++)
        if (!strcmp(sec, host[i][0]) && !strcmp(key, host[i][1]))
            return "host: run loop, port, a file, or a per-fiber input without default";
    if (!strcmp(sec, "output"))
        return "host: output formats";
    if (!strcmp(sec, "carpet") || !strcmp(sec, "nucleus"))
        return "carpet model: carpet_ini_defaults_are_the_kernels";
    return 0;
}

static void cell_ini_defaults_are_the_kernels(void **state)
{
    char err[SKEIN_CFG_ERR_MAX];
    const char *sec, *key;
    size_t i, matched = 0;
    (void)state;
    /* a [point_force] section so its defaults are in pf[0] */
    assert_int_equal(skein_cfg_load_string("d.ini", "[point_force]\n", &a, err, sizeof err), 0);
    skein_tool_cell_params_of(&a, &hd);
    skein_cell_params_default(&kd);
    for (i = 0; skein_cfg_key_at(i, &sec, &key); i++) {
        int m = cell_key_matches(sec, key);
        if (m == 0)
            fail_msg("[%s] %s: the INI default differs from skein_cell_params_default's", sec, key);
        if (m < 0 && !not_cell_key(sec, key))
            fail_msg("[%s] %s: neither a cell-model parameter nor listed as another's in this test", sec, key);
        matched += m > 0;
    }
    assert_int_equal(matched, 37);
}

/* One source of defaults: a [carpet] config that sets nothing gives the kernel's
 * skein_carpet_params_default for every [carpet] key (and for [run] dt and seed, which the
 * carpet takes). A new [carpet] key changes sizeof(skein_cfg_carpet) and must be added here. */
static void carpet_ini_defaults_are_the_kernels(void **state)
{
    char err[SKEIN_CFG_ERR_MAX];
    skein_carpet_params k, h;
    (void)state;
    /* 5 reals, nodes, initial + solver, perturbation, defect_quadrature (+ padding) */
    assert_int_equal(sizeof(skein_cfg_carpet), 9 * sizeof(double));
    assert_int_equal(skein_cfg_load_string("c.ini", "[periphery]\nshape = sphere\n[carpet]\n", &a, err, sizeof err), 0);
    skein_carpet_params_default(&k);
    assert_int_equal(skein_tool_carpet_params(&a, &h, err, sizeof err), 0);
    assert_true(h.density == k.density);
    assert_true(h.activity == k.activity);
    assert_true(h.restoring == k.restoring);
    assert_true(h.chi == k.chi);
    assert_true(h.offset == k.offset);
    assert_int_equal(h.wall_rings, k.wall_rings);           /* nodes */
    assert_int_equal(a.carpet.nodes, 2L * k.wall_rings * k.wall_rings);
    assert_int_equal(h.initial, k.initial);
    assert_true(h.perturbation == k.perturbation);
    assert_int_equal(h.defect_quadrature, k.defect_quadrature);
    /* the one host default that differs: solver = auto picks bie for this sphere (the kernel's
     * default is mfs); an off-axis nucleus gives mfs, and an explicit mfs stays mfs */
    assert_int_equal(k.solver, SKEIN_CARPET_SOLVER_MFS);
    assert_int_equal(h.solver, SKEIN_CARPET_SOLVER_BIE);
    assert_int_equal(skein_cfg_load_string("c.ini", "[periphery]\nshape = sphere\n[carpet]\n[nucleus]\ncenter = 0 0.1 0\n"
                                           "radius = 0.2\nnodes = 72\n", &a, err, sizeof err), 0);
    assert_int_equal(skein_tool_carpet_params(&a, &h, err, sizeof err), 0);
    assert_int_equal(h.solver, SKEIN_CARPET_SOLVER_MFS);
    assert_int_equal(skein_cfg_load_string("c.ini", "[periphery]\nshape = sphere\n[carpet]\nsolver = mfs\n", &a, err,
                                           sizeof err), 0);
    assert_int_equal(skein_tool_carpet_params(&a, &h, err, sizeof err), 0);
    assert_int_equal(h.solver, SKEIN_CARPET_SOLVER_MFS);
    assert_true(h.dt == k.dt);
    assert_true(h.seed == k.seed);
    assert_true(h.viscosity == k.viscosity);
}

/* issue 20's small items: each refused with one line that names what is wrong */
static void refuses_what_is_not_a_config(void **state)
{
    char err[SKEIN_CFG_ERR_MAX];
    (void)state;
    /* only comments: refused like an empty file, not run on defaults */
    assert_int_equal(skein_cfg_load_string("c.ini", "; a\n# b\n\n", &a, err, sizeof err), 2);
    assert_non_null(strstr(err, "c.ini: no [section] in the file"));
    /* hex floats are not decimal numbers */
    assert_int_equal(skein_cfg_load_string("h.ini", "[run]\ndt = 0x1p-7\n", &a, err, sizeof err), 2);
    assert_string_equal(err, "h.ini:2: [run] dt = 0x1p-7: not a number (allowed (0, 1000000])");
    /* raw control bytes are refused and never echoed */
    assert_int_equal(skein_cfg_load_string("e.ini", "[run]\nseed = 1\033[2J\n", &a, err, sizeof err), 2);
    assert_string_equal(err, "e.ini:2: control byte 0x1b in column 9: not a text configuration line");
    /* a semantic error about a key left at its default names no line 0 */
    assert_int_equal(skein_cfg_load_string("d.ini", "[fluid]\n[run]\ndt_max = 0.001\n", &a, err, sizeof err), 2);
    assert_string_equal(err, "d.ini:2: [run] dt = 0.01: outside [dt_min, dt_max] = [1e-06, 0.001]");
    /* [periphery] nodes below the ring-grid minimum: the range says so */
    assert_int_equal(skein_cfg_load_string("n.ini", "[periphery]\nnodes = 0\n", &a, err, sizeof err), 2);
    assert_string_equal(err, "n.ini:2: [periphery] nodes = 0: out of range (allowed [32, " SKEIN_STR(SKEIN_MAX_WALL_NODES) "] (integer))");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(write_then_load_is_identity),
        cmocka_unit_test(late_keys_are_written_only_when_set),
        cmocka_unit_test(defaults_parse_and_match_help),
        cmocka_unit_test(cell_ini_defaults_are_the_kernels),
        cmocka_unit_test(carpet_ini_defaults_are_the_kernels),
        cmocka_unit_test(error_names_line_and_range),
        cmocka_unit_test(refuses_what_is_not_a_config),
    };
    return cmocka_run_group_tests_name("config", tests, 0, 0);
}
