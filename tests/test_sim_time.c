/* Time steps chosen by accuracy (include/skein_sim.h): on a 24-fiber motor-loaded bed in
 * a no-slip sphere,
 *  - the Milne estimate of one BDF2 step from an exact history matches the step's true
 *    local error (measured against a run at dt / 16);
 *  - the controller converges: the error at t_end against a dt-converged reference falls
 *    with time_tol close to proportionally (error per unit displacement: global ~ tol);
 *  - steps above time_tol are rejected and redone, and a run resumed from a copy of the
 *    state mid-way is bit-identical (the controller's state lives in skein_sim);
 *  - steps end at a point force's switch-off and a new history starts there. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_sim.h"
#include "skein_anchor.h"
#include "skein_test.h"

#define NFIB 24
#define NPT (3 * NFIB)

static skein_sim sim, copy;
static skein_sim_work work;
static skein_wall_geom geom;
static skein_wall_solver wsolver;
static skein_wall_work wwork;
static skein_anchor_work awork;
static skein_anchors anchors;
static const skein_point_force *bed_pf; /* one point force of the next bed(), or none */
static double bed_sigma = 30.0;          /* motor force density of the next bed() */
static double bed_gmres_tol = 1e-11;     /* and its GMRES tolerance */

/* sigma L^3 / E = 30 on E = 1: buckling within t ~ 0.3; time_tol = 0 gives fixed-rule
 * stepping (with adaptive = 0: fixed dt). */
static void bed(double dt0, int adaptive, double time_tol)
{
    skein_sim_params p;
    skein_sim_def def;
    skein_surface surf;
    static double an[3 * NFIB], dr[3 * NFIB];
    int i, nr, na;
    skein_sim_params_default(&p);
    p.fiber.nodes = 12;
    p.fiber.bending_rigidity = 1.0;
    p.fiber.motor_force = bed_sigma;
    p.gmres_tol = bed_gmres_tol;
    p.stepper.adaptive = adaptive;
    p.stepper.length_tol = 1e-3;
    p.stepper.dt_max = 0.1;
    p.time_tol = time_tol;
    SKEIN_ASSERT_OK(skein_surface_ellipsoid(&surf, 3, 3, 3));
    SKEIN_ASSERT_OK(skein_anchor_fibonacci(&surf, NFIB, 0.0, &anchors, &awork));
    skein_test_interleave((size_t)NFIB, anchors.x, anchors.y, anchors.z, an);
    skein_test_interleave((size_t)NFIB, anchors.nx, anchors.ny, anchors.nz, dr);
    SKEIN_ASSERT_OK(skein_wall_ring_grid(400, &nr, &na));
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 3 * 1.04, nr, na));
    SKEIN_ASSERT_OK(skein_wall_setup(&wsolver, &geom, SKEIN_WALL_AUTO, 0, &wwork));
    skein_sim_def_default(&def);
    def.params = p;
    def.count = NFIB;
    def.anchors = an;
    def.dirs = dr;
    def.wall = &geom;
    def.wsolver = &wsolver;
    def.dt0 = dt0;
    def.npf = bed_pf ? 1 : 0;
    def.pf = bed_pf;
    SKEIN_ASSERT_OK(skein_sim_init(&sim, &work, &def));
    for (i = 0; i < NFIB; i++) {
        double e[3] = {cos(1.3 * i), sin(1.3 * i), cos(0.7 * i)};
        SKEIN_ASSERT_OK(skein_fiber_add_mode(&sim.set.fiber[i], &sim.set.disc, 1, 0.05, e));
    }
    SKEIN_ASSERT_OK(skein_sim_refresh_flow(&sim, &work));
}

static void run_to(skein_sim *s, double t_end)
{
    int bad;
    while (s->set.t < t_end) {
        skein_status st = skein_sim_step(s, &work, t_end, &bad);
        if (st != SKEIN_OK)
            fail_msg("step at t = %g failed: %s (fiber %d)", s->set.t, skein_status_name(st), bad);
    }
}

static void tips(const skein_sim *s, double *x)
{
    int i;
    for (i = 0; i < NFIB; i++)
        skein_fiber_tip(&s->set.disc, &s->set.fiber[i], x + 3 * i);
}

static double max_dist(const double *a, const double *b)
{
    int i;
    double m = 0;
    for (i = 0; i < NFIB; i++) {
        double dx = a[3 * i] - b[3 * i], dy = a[3 * i + 1] - b[3 * i + 1], dz = a[3 * i + 2] - b[3 * i + 2];
        m = fmax(m, sqrt(dx * dx + dy * dy + dz * dz));
    }
    return m;
}

/* One BDF2 step of size h from the history of a fine run (dt = h / 16) at t0 - 2h, t0 - h,
 * t0: estimated vs. true local error, both relative to the largest tip displacement. The
 * step's true error of the elastic energy per unit energy change is printed too (the
 * estimate does not measure it; docs/validation.md, the demo's remaining error). */
static void estimate_matches_local_error(void **state)
{
    static skein_fiber hist[2][NFIB];
    static double x0[NPT], xh[NPT], xf[NPT];
    const double h = 0.03125, t0 = 0.1875; /* binary fractions: the fine run lands on them */
    double est, err, moved, en0, enf, enh, eerr;
    int i, k;
    (void)state;
    bed(h / 16, 0, 0);
    for (k = 0; k < 2; k++) {
        run_to(&sim, t0 - (2 - k) * h);
        memcpy(hist[k], sim.set.fiber, sizeof hist[k]);
    }
    run_to(&sim, t0);
    tips(&sim, x0);
    en0 = skein_fiber_set_energy(&sim.set);
    memcpy(&copy, &sim, sizeof sim);
    run_to(&sim, t0 + h);
    tips(&sim, xf);
    enf = skein_fiber_set_energy(&sim.set);
    /* the copy at t0 gets the fine run's levels t0 - h and t0 - 2h as its history */
    for (i = 0; i < NFIB; i++) {
        skein_fiber *f = &copy.set.fiber[i];
        memcpy(f->w_prev, hist[1][i].w, sizeof f->w_prev);
        memcpy(f->tip_c_prev, hist[1][i].tip_c, sizeof f->tip_c_prev);
        f->dt_prev = h;
        memcpy(copy.w_prev2[i], hist[0][i].w, sizeof copy.w_prev2[i]);
        memcpy(copy.tip_c_prev2[i], hist[0][i].tip_c, sizeof copy.tip_c_prev2[i]);
        copy.dt_prev2[i] = h;
    }
    copy.set.dt = h;
    run_to(&copy, t0 + h);
    tips(&copy, xh);
    enh = skein_fiber_set_energy(&copy.set);
    est = copy.time_error;
    moved = max_dist(xh, x0);
    /* the fine run's own error is ~ (1/16)^2 of the step's: negligible */
    err = max_dist(xh, xf) / moved;
    eerr = fabs(enh - enf) / fabs(enh - en0);
    printf("one BDF2 step h = %g at t = %g: tip displacement %.4g, estimated error %.4g, true %.4g "
           "(ratio %.3f); energy change %.4g, true energy error per unit change %.4g\n", h, t0, moved, est, err,
           est / err, enh - en0, eerr);
    assert_true(moved > 1e-3);
    assert_true(est / err > 0.5 && est / err < 2.0);
}

/* Fixed-step BDF2 is second order on the coupled bed: the hydrodynamic interactions are
 * evaluated at the extrapolated geometry as the fiber's own terms are (frozen at X^n they
 * would leave an O(dt) error the Milne estimate cannot see). Errors at dt = 1/64 and 1/128
 * against dt = 1/512. */
static void fixed_step_is_second_order(void **state)
{
    static double xr[NPT], xa[NPT], x0[NPT];
    const double t_end = 0.625;
    double e[2], moved;
    int k;
    (void)state;
    bed(1.0 / 512, 0, 0);
    tips(&sim, x0);
    run_to(&sim, t_end);
    tips(&sim, xr);
    moved = max_dist(xr, x0);
    for (k = 0; k < 2; k++) {
        bed(1.0 / (64 << k), 0, 0);
        run_to(&sim, t_end);
        tips(&sim, xa);
        e[k] = max_dist(xa, xr) / moved;
        printf("fixed dt 1/%d: tip error / motion %.4g\n", 64 << k, e[k]);
    }
    printf("fixed dt: error ratio per halving %.3f (second order: 0.25)\n", e[1] / e[0]);
    assert_true(moved > 0.03);
    assert_true(e[1] / e[0] > 0.15 && e[1] / e[0] < 0.33);
}

/* Tips and elastic energy at t_end of an adaptive run at time_tol; *steps, *rejected of that
 * run. */
static double adaptive_run(double tol, double t_end, double *x, long *steps, long *rejected)
{
    bed(0.001, 1, tol); /* the first two steps (BE, then BDF2) are not estimated: start small */
    run_to(&sim, t_end);
    tips(&sim, x);
    *steps = sim.set.steps;
    *rejected = sim.time_rejected;
    return skein_fiber_set_energy(&sim.set);
}

/* The tip error per unit tip motion (what time_tol controls) and, printed for comparison,
 * the energy error relative to the energy change over the run. */
static void error_falls_with_time_tol(void **state)
{
    static double xr[NPT], x2[NPT], xa[NPT], x0[NPT];
    const double t_end = 0.625, tol[3] = {2e-2, 1e-2, 5e-3};
    double e[3], ee[3], moved, en0, enr, en2, en;
    long steps, rej;
    int k;
    (void)state;
    /* reference: fixed-dt BDF2 at 1/128 and 1/256, Richardson-extrapolated (order 2) */
    bed(1.0 / 128, 0, 0);
    tips(&sim, x0);
    en0 = skein_fiber_set_energy(&sim.set);
    run_to(&sim, t_end);
    tips(&sim, xr);
    enr = skein_fiber_set_energy(&sim.set);
    bed(1.0 / 256, 0, 0);
    run_to(&sim, t_end);
    tips(&sim, x2);
    en2 = skein_fiber_set_energy(&sim.set);
    printf("reference: |dt 1/128 - dt 1/256| = %.3g, energy %.6g -> %.6g (%.6g)\n", max_dist(xr, x2), en0, en2, enr);
    for (k = 0; k < NPT; k++)
        xr[k] = (4.0 * x2[k] - xr[k]) / 3.0;
    enr = (4.0 * en2 - enr) / 3.0;
    moved = max_dist(xr, x0);
    for (k = 0; k < 3; k++) {
        en = adaptive_run(tol[k], t_end, xa, &steps, &rej);
        e[k] = max_dist(xa, xr) / moved;
        ee[k] = fabs(en - enr) / fabs(enr - en0);
        printf("time_tol %.3g: %ld steps (%ld rejected by time_tol), tip error / motion %.4g, energy error / "
               "change %.4g\n", tol[k], steps, rej, e[k], ee[k]);
    }
    printf("error ratios per halving of time_tol: tips %.3f, %.3f (tip motion %.4g); energy %.3f, %.3f\n",
           e[1] / e[0], e[2] / e[1], moved, ee[1] / ee[0], ee[2] / ee[1]);
    assert_true(moved > 0.03); /* the bed moves: 0.069 measured */
    /* close to first order in time_tol (0.5 per halving for error per unit displacement;
     * measured 0.56 and 0.64, docs/validation.md) */
    for (k = 1; k < 3; k++)
        assert_true(e[k] / e[k - 1] > 0.35 && e[k] / e[k - 1] < 0.7);
    /* the energy error follows on this bed (measured 0.55 and 0.64) */
    for (k = 1; k < 3; k++)
        assert_true(ee[k] / ee[k - 1] > 0.35 && ee[k] / ee[k - 1] < 0.7);
}

/* The controller rejects steps above time_tol, and a copy of the state continues exactly. */
static void rejections_and_resume_are_exact(void **state)
{
    static double xs[NPT], xr[NPT];
    long steps;
    (void)state;
    bed(0.1, 1, 1e-2); /* a first step far above what the tolerance allows */
    run_to(&sim, 0.3);
    memcpy(&copy, &sim, sizeof sim);
    run_to(&sim, 0.6);
    tips(&sim, xs);
    steps = sim.set.steps;
    printf("from dt0 = 0.1: %ld steps to t = 0.6, %ld rejected by time_tol, last time_error %.3g\n", steps,
           sim.time_rejected, sim.time_error);
    assert_true(sim.time_rejected > 0);
    assert_true(sim.time_error <= 1e-2);
    run_to(&copy, 0.6);
    tips(&copy, xr);
    assert_true(copy.set.steps == steps && copy.set.dt == sim.set.dt);
    assert_memory_equal(xs, xr, sizeof xs);
}

/* A point force switched off mid-run (tests/cli_resume.sh has one): the flow jumps, so the
 * Milne estimate of a step across the switch stays O(1) at any dt and the controller would
 * end in SKEIN_ERR_DT_MIN. Steps end exactly at the switch and a new history starts there
 * (the first step after it is backward Euler, not estimated); the run goes on at the usual
 * cost (below twice the steps of the same bed without the force). */
static void forcing_switch_restarts_history(void **state)
{
    static const skein_point_force pf = {{0, 0, 0}, {20, 0, 0}, {0, 0, 0}, 0.0, 0.25};
    long steps_free, rej_free;
    double x[NPT];
    int landed = 0, after = 0, bad;
    (void)state;
    adaptive_run(1e-2, 0.5, x, &steps_free, &rej_free);
    bed_pf = &pf;
    bed(0.001, 1, 1e-2);
    bed_pf = 0;
    while (sim.set.t < 0.5) {
        int at_switch = sim.set.t == pf.t_end;
        skein_status st = skein_sim_step(&sim, &work, 0.5, &bad);
        if (st != SKEIN_OK)
            fail_msg("step at t = %g failed: %s (fiber %d)", sim.set.t, skein_status_name(st), bad);
        landed |= sim.set.t == pf.t_end;
        if (at_switch) {
            after = 1;
            assert_true(isnan(sim.time_error));
        }
    }
    printf("point force off at t = 0.25: %ld steps to t = 0.5 (%ld rejected by time_tol); without it %ld (%ld)\n",
           sim.set.steps, sim.time_rejected, steps_free, rej_free);
    assert_true(landed && after);
    assert_true(sim.set.steps < 2 * steps_free);
}

/* A bed at rest: below the motor threshold (sigma L^3/E = 2 here) the perturbed bed settles
 * into a static state held by its own flow, so the right-hand side stays finite while the
 * motion per step decays through the solver's resolution to rounding, and the error per
 * unit motion would then read the solver's noise. The controller must not stall there (it
 * did, with SKEIN_ERR_DT_MIN: a sigma L^3/E = 4 bed at t = 1370, docs/results.md), nor
 * drift in length when the prediction is within the solver's floor (it did, at t = 1480,
 * while GMRES returned such predictions after 0 iterations): the run reaches t = 40 and dt
 * grows to dt_max. */
static void bed_at_rest_does_not_stall(void **state)
{
    int bad;
    double vmax = 0;
    (void)state;
    bed_sigma = 2.0;
    bed_gmres_tol = 1e-6; /* the demo's: a prediction within the floor came up there */
    bed(0.001, 1, 1e-2);
    bed_sigma = 30.0;
    bed_gmres_tol = 1e-11;
    while (sim.set.t < 40.0 && sim.set.steps + sim.set.rejected < 2000) {
        skein_status st = skein_sim_step(&sim, &work, 40.0, &bad);
        if (st != SKEIN_OK)
            fail_msg("step at t = %g failed: %s (fiber %d)", sim.set.t, skein_status_name(st), bad);
    }
    vmax = skein_fiber_set_max_speed(&sim.set);
    printf("bed at rest: %ld steps to t = %g (%ld rejected by time_tol), last dt %.3g, last time_error %.3g, "
           "speed %.3g, GMRES iterations %d\n", sim.set.steps, sim.set.t, sim.time_rejected, sim.set.dt, sim.time_error, vmax,
           sim.gmres_iters);
    assert_true(sim.set.t == 40.0);
    assert_true(vmax < 1e-12); /* at rest */
    assert_true(sim.set.dt == sim.set.stepper.dt_max);
    assert_true(sim.set.steps < 1000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fixed_step_is_second_order),
        cmocka_unit_test(estimate_matches_local_error),
        cmocka_unit_test(error_falls_with_time_tol),
        cmocka_unit_test(rejections_and_resume_are_exact),
        cmocka_unit_test(forcing_switch_restarts_history),
        cmocka_unit_test(bed_at_rest_does_not_stall),
    };
    return cmocka_run_group_tests_name("sim_time", tests, 0, 0);
}
