/* The coupled many-fiber solver: nonlocal fiber-fiber coupling exists and converges, the
 * wall is felt near it and not far from it, the free-space far field is the Stokeslet of
 * the net force, lagged ~ implicit ~ refined dt on a 50-fiber bed, and bit-identical states
 * for 1 and 2 threads. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_sim.h"
#include "skein_anchor.h"
#include "skein_port.h"
#include "skein_test.h"

static skein_sim sim;
static skein_sim_work work;
static skein_wall_geom geom;
static skein_wall_solver wsolver;
static skein_wall_work wwork;
static skein_anchor_work awork;
static skein_anchors anchors;

static const double PI = 3.14159265358979323846;
static int summation = SKEIN_SUM_AUTO; /* [run] summation of the runs below */
static double summation_tol = 1e-7;

/* skein_sim_init from its def: count fibers at a/d, an optional wall, no point forces. */
static skein_status init_sim(const skein_sim_params *p, int count, const double *a, const double *d,
                             const skein_wall_geom *g, skein_wall_solver *ws, double dt)
{
    skein_sim_def def;
    skein_sim_def_default(&def);
    def.params = *p;
    def.count = count;
    def.anchors = a;
    def.dirs = d;
    def.wall = g;
    def.wsolver = ws;
    def.dt0 = dt;
    return skein_sim_init(&sim, &work, &def);
}

static void params(skein_sim_params *p, int nodes, int hydro)
{
    skein_sim_params_default(p);
    p->fiber.nodes = nodes;
    p->fiber.bending_rigidity = 1.0; /* relaxation time zeta L^4 / E ~ 2.6 */
    p->fiber.motor_force = 0.0;
    p->fiber.time_order = 1; /* these cases were set up for backward Euler */
    p->hydro = hydro;
    p->gmres_tol = 1e-10;
    p->stepper.adaptive = 0;
    p->stepper.length_tol = 1e-3;
    p->summation = summation;
    p->summation_tol = summation_tol;
}

static void sphere_wall(double R, long nodes)
{
    int nr, na;
    SKEIN_ASSERT_OK(skein_wall_ring_grid(nodes, &nr, &na));
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, R, nr, na));
    SKEIN_ASSERT_OK(skein_wall_setup(&wsolver, &geom, SKEIN_WALL_AUTO, 0, &wwork));
}

static void run_to(double t_end)
{
    int bad;
    while (sim.set.t < t_end - 1e-12) {
        skein_status st = skein_sim_step(&sim, &work, t_end, &bad);
        if (st != SKEIN_OK)
            fail_msg("step at t = %g failed: %s (fiber %d)", sim.set.t, skein_status_name(st), bad);
    }
}

static void tip(int i, double out[3]) { skein_fiber_tip(&sim.set.disc, &sim.set.fiber[i], out); }

/* Two fibers 0.25 L apart; fiber 0 starts bent (mode 1, 0.1 L along y) and relaxes. */
static double neighbour_tip_y(int nodes, int hydro, double dt)
{
    skein_sim_params p;
    double a[6] = {0, 0, 0, 0.25, 0, 0}, d[6] = {0, 0, 1, 0, 0, 1}, e[3] = {0, 1, 0}, t1[3];
    params(&p, nodes, hydro);
    SKEIN_ASSERT_OK(init_sim(&p, 2, a, d, 0, 0, dt));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&sim.set.fiber[0], &sim.set.disc, 1, 0.1, e));
    SKEIN_ASSERT_OK(skein_sim_refresh_flow(&sim, &work));
    run_to(0.1);
    tip(1, t1);
    return t1[1];
}

static void neighbour_is_dragged_and_converges(void **state)
{
    int nodes[] = {8, 12, 16, 24};
    double v[4], none;
    int k;
    (void)state;
    none = neighbour_tip_y(12, SKEIN_HYDRO_NONE, 0.01);
    assert_true(none == 0.0); /* without coupling the straight neighbour never moves */
    for (k = 0; k < 4; k++)
        v[k] = neighbour_tip_y(nodes[k], SKEIN_HYDRO_IMPLICIT, 0.01);
    printf("neighbour tip y at t=0.1: n=8 %.9g, 12 %.9g, 16 %.9g, 24 %.9g\n", v[0], v[1], v[2], v[3]);
    /* fiber 0 straightens toward -y and drags fluid with it */
    assert_true(v[3] < -1e-4);
    /* spectral convergence: successive differences shrink */
    assert_true(fabs(v[2] - v[3]) < 0.3 * fabs(v[1] - v[3]));
    assert_true(fabs(v[2] - v[3]) < 1e-3 * fabs(v[3]));
}

/* One bent fiber in a sphere of radius R: anchored on the attachment surface (wall at
 * 1.04 R, `at_wall`), or at the centre (anchor at z = -L/2). */
static double wall_tip_displacement(double R, int with_wall, int at_wall)
{
    skein_sim_params p;
    double a[3] = {0, 0, at_wall ? -R : -0.5}, d[3] = {0, 0, 1}, e[3] = {0, 1, 0}, t1[3];
    params(&p, 16, SKEIN_HYDRO_IMPLICIT);
    if (with_wall)
        sphere_wall(1.04 * R, 1200);
    SKEIN_ASSERT_OK(init_sim(&p, 1, a, d, with_wall ? &geom : 0, with_wall ? &wsolver : 0, 0.01));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&sim.set.fiber[0], &sim.set.disc, 1, 0.1, e));
    SKEIN_ASSERT_OK(skein_sim_refresh_flow(&sim, &work));
    run_to(0.1);
    tip(0, t1);
    return t1[1];
}

static void wall_is_felt_near_and_not_far(void **state)
{
    double free_ = wall_tip_displacement(3, 0, 0), d[3], near, R[3] = {2, 4, 8};
    int k;
    (void)state;
    near = wall_tip_displacement(3, 1, 1) - free_;
    printf("anchored at the wall of R = 3: tip y %.9g (free space %.9g)\n", near + free_, free_);
    /* a no-slip wall slows the relaxation: the tip moves less (stays nearer its start 0.1) */
    assert_true(near > 1e-3);
    for (k = 0; k < 3; k++) {
        d[k] = wall_tip_displacement(R[k], 1, 0) - free_;
        printf("centred in R = %g: tip y %.9g, difference to free space %.3g\n", R[k], d[k] + free_, d[k]);
    }
    /* centred: the confinement effect decays like the image system, ~ L / R */
    assert_true(d[0] > d[1] && d[1] > d[2] && d[2] > 0);
    assert_true(d[1] / d[0] > 0.35 && d[1] / d[0] < 0.65);
    assert_true(d[2] / d[1] > 0.35 && d[2] / d[1] < 0.65);
    assert_true(d[2] < 0.3 * near); /* far from the wall (R = 8, centred) it is 4x weaker */
}

static void far_field_is_the_net_force_stokeslet(void **state)
{
    skein_sim_params p;
    double a[3] = {0, 0, 0}, d[3] = {0, 0, 1}, e[3] = {1, 0, 0}, F[3];
    double tx[1] = {0}, ty[1] = {0}, tz[1] = {0}, ux[1], uy[1], uz[1], r = 400.0;
    (void)state;
    params(&p, 16, SKEIN_HYDRO_IMPLICIT);
    p.fiber.motor_force = 3.0; /* loaded fiber: the clamp takes a net force, the fluid the opposite */
    SKEIN_ASSERT_OK(init_sim(&p, 1, a, d, 0, 0, 0.01));
    SKEIN_ASSERT_OK(skein_fiber_add_mode(&sim.set.fiber[0], &sim.set.disc, 1, 0.2, e));
    SKEIN_ASSERT_OK(skein_sim_refresh_flow(&sim, &work));
    run_to(0.05);
    skein_sim_net_force(&sim, F);
    assert_true(sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]) > 1e-3);
    tx[0] = r / sqrt(3.0);
    ty[0] = r / sqrt(3.0);
    tz[0] = r / sqrt(3.0);
    SKEIN_ASSERT_OK(skein_sim_flow(&sim, 1, tx, ty, tz, ux, uy, uz));
    {
        /* Stokeslet of F at the target: (F + rhat (rhat.F)) / (8 pi r) */
        double rh[3] = {tx[0] / r, ty[0] / r, tz[0] / r}, rf = rh[0] * F[0] + rh[1] * F[1] + rh[2] * F[2];
        double g[3], err, mag;
        int k;
        for (k = 0; k < 3; k++)
            g[k] = (F[k] + rh[k] * rf) / (8 * PI * r);
        mag = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        err = sqrt((ux[0] - g[0]) * (ux[0] - g[0]) + (uy[0] - g[1]) * (uy[0] - g[1]) + (uz[0] - g[2]) * (uz[0] - g[2]));
        printf("far field at r = %g: |u - G F| / |G F| = %.3g (|F| = %.4g)\n", r, err / mag,
               sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]));
        /* the next multipole decays like L / r */
        assert_true(err / mag < 5.0 / r);
    }
}

/* A bed of 50 fibers on a sphere of radius 3 with motor load, stepped a few times. */
static void bed_n(int n, int nodes, int hydro, int corrections, double dt, double t_end, double *tips)
{
    skein_sim_params p;
    skein_surface surf;
    static double an[3 * 400], dr[3 * 400];
    int i;
    params(&p, nodes, hydro);
    p.fiber.motor_force = 10.0; /* sigma L^3 / E = 10 */
    p.lagged_corrections = corrections;
    SKEIN_ASSERT_OK(skein_surface_ellipsoid(&surf, 3, 3, 3));
    SKEIN_ASSERT_OK(skein_anchor_fibonacci(&surf, (size_t)n, 0.0, &anchors, &awork));
    skein_test_interleave((size_t)n, anchors.x, anchors.y, anchors.z, an);
    skein_test_interleave((size_t)n, anchors.nx, anchors.ny, anchors.nz, dr);
    sphere_wall(3 * 1.04, 800);
    SKEIN_ASSERT_OK(init_sim(&p, n, an, dr, &geom, &wsolver, dt));
    for (i = 0; i < n; i++) {
        /* a deterministic tangent perturbation: mode 1 along a direction that varies */
        double e[3] = {cos(1.3 * i), sin(1.3 * i), cos(0.7 * i)};
        SKEIN_ASSERT_OK(skein_fiber_add_mode(&sim.set.fiber[i], &sim.set.disc, 1, 0.05, e));
    }
    SKEIN_ASSERT_OK(skein_sim_refresh_flow(&sim, &work));
    run_to(t_end);
    for (i = 0; i < n; i++)
        tip(i, tips + 3 * i);
}

static void bed(int hydro, int corrections, double dt, double t_end, double *tips)
{
    bed_n(50, 12, hydro, corrections, dt, t_end, tips);
}

static double max_diff(const double *a, const double *b, int n)
{
    int i;
    double m = 0;
    for (i = 0; i < n; i++)
        if (fabs(a[i] - b[i]) > m)
            m = fabs(a[i] - b[i]);
    return m;
}

static void implicit_lagged_and_refined_dt_agree(void **state)
{
    static double t0[150], ti[150], tl[150], tc[150], th[150], tlh[150];
    double moved, dl, dlh, dc, dh;
    int iters;
    (void)state;
    bed(SKEIN_HYDRO_NONE, 0, 0.02, 0.0, t0); /* the initial tips */
    bed(SKEIN_HYDRO_IMPLICIT, 0, 0.02, 0.2, ti);
    iters = sim.gmres_iters;
    bed(SKEIN_HYDRO_LAGGED, 0, 0.02, 0.2, tl);
    bed(SKEIN_HYDRO_LAGGED, 3, 0.02, 0.2, tc);
    bed(SKEIN_HYDRO_IMPLICIT, 0, 0.01, 0.2, th);
    bed(SKEIN_HYDRO_LAGGED, 0, 0.01, 0.2, tlh);
    moved = max_diff(ti, t0, 150);
    dl = max_diff(ti, tl, 150);
    dlh = max_diff(th, tlh, 150);
    dc = max_diff(ti, tc, 150);
    dh = max_diff(ti, th, 150);
    printf("50-fiber bed, t = 0.2: max tip motion %.4g; |implicit - lagged| %.3g at dt 0.02, %.3g at 0.01; "
           "|implicit - lagged+3 GMRES| %.3g; |implicit dt - dt/2| %.3g; GMRES iterations %d\n",
           moved, dl, dlh, dc, dh, iters);
    assert_true(moved > 1e-3);
    /* lagging the coupling is a first-order splitting: its error halves with dt */
    assert_true(dl < 0.1 * moved);
    assert_true(dlh / dl > 0.35 && dlh / dl < 0.65);
    /* three GMRES corrections recover the implicit step to near solver tolerance */
    assert_true(dc < 1e-3 * dl);
    /* backward Euler: first order in dt */
    assert_true(dh < 0.05 * moved);
}

static uint64_t hash_state(void)
{
    const unsigned char *p = (const unsigned char *)sim.set.fiber;
    size_t k, n = (size_t)sim.set.count * sizeof(skein_fiber);
    uint64_t h = 1469598103934665603ULL;
    for (k = 0; k < n; k++) {
        h ^= p[k];
        h *= 1099511628211ULL;
    }
    return h;
}

static void one_and_two_threads_give_identical_bits(void **state)
{
    static double t1[150], t2[150];
    uint64_t h1, h2;
    (void)state;
    if (skein_port_set_threads(1) != SKEIN_OK)
        skip();
    bed(SKEIN_HYDRO_IMPLICIT, 0, 0.02, 0.06, t1);
    h1 = hash_state();
    if (skein_port_set_threads(2) != SKEIN_OK) {
        printf("port without threads: 1-thread hash %016llx only\n", (unsigned long long)h1);
        return;
    }
    bed(SKEIN_HYDRO_IMPLICIT, 0, 0.02, 0.06, t2);
    h2 = hash_state();
    skein_port_set_threads(1);
    printf("state hash 1 thread %016llx, 2 threads %016llx\n", (unsigned long long)h1, (unsigned long long)h2);
    assert_true(h1 == h2);
    assert_memory_equal(t1, t2, sizeof t1);
}

/* [run] summation: the fast path (the FMM: all nodes at once, own fiber taken out again)
 * follows the direct trajectory to the sum tolerance, is bit-identical for 1 and 2 threads,
 * and a loose tolerance visibly changes the result (the knob acts). 300 fibers x 24 nodes. */
static void fast_summation_follows_direct(void **state)
{
    static double t0[900], td[900], tf[900], tf2[900], tl[900];
    double moved, df, dl;
    uint64_t h1, h2;
    (void)state;
    summation = SKEIN_SUM_DIRECT;
    bed_n(300, 24, SKEIN_HYDRO_NONE, 0, 0.02, 0.0, t0);
    bed_n(300, 24, SKEIN_HYDRO_IMPLICIT, 0, 0.02, 0.06, td);
    summation = SKEIN_SUM_FAST;
    if (skein_port_set_threads(1) != SKEIN_OK)
        skip();
    bed_n(300, 24, SKEIN_HYDRO_IMPLICIT, 0, 0.02, 0.06, tf);
    h1 = hash_state();
    if (skein_port_set_threads(2) == SKEIN_OK) {
        bed_n(300, 24, SKEIN_HYDRO_IMPLICIT, 0, 0.02, 0.06, tf2);
        h2 = hash_state();
        skein_port_set_threads(1);
        assert_true(h1 == h2);
        assert_memory_equal(tf, tf2, sizeof tf);
    }
    summation_tol = 1e-3;
    bed_n(300, 24, SKEIN_HYDRO_IMPLICIT, 0, 0.02, 0.06, tl);
    summation_tol = 1e-7;
    summation = SKEIN_SUM_AUTO;
    moved = max_diff(td, t0, 900);
    df = max_diff(tf, td, 900);
    dl = max_diff(tl, td, 900);
    printf("300-fiber bed, 3 steps: tip motion %.4g; |fast - direct| %.3g at tol 1e-7, %.3g at tol 1e-3\n",
           moved, df, dl);
    assert_true(moved > 1e-3);
    assert_true(df <= 1e-6 * moved);
    /* both tolerances approximate at this size (7200 nodes: FMM boxes of level 2 hold more
       points than the skeleton). tol bounds the 2-norm error of a sum; this is a max-norm
       over tips after 3 steps of coupled motion (measured 6.5e-2 of the motion at tol 1e-3,
       9e-8 at 1e-7): it stays well inside the 10% by which the coupling itself moves the
       tips (lagged vs implicit above) */
    assert_true(dl > df && dl < 0.1 * moved);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(neighbour_is_dragged_and_converges),
        cmocka_unit_test(wall_is_felt_near_and_not_far),
        cmocka_unit_test(far_field_is_the_net_force_stokeslet),
        cmocka_unit_test(implicit_lagged_and_refined_dt_agree),
        cmocka_unit_test(one_and_two_threads_give_identical_bits),
        cmocka_unit_test(fast_summation_follows_direct),
    };
    return cmocka_run_group_tests_name("sim", tests, 0, 0);
}
