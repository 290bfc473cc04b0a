/* Box2D-style determinism: hash the full state of a small coupled case (30 motor-loaded
 * fibers in a no-slip sphere, fully implicit, adaptive dt) after N steps and compare
 * (a) 1 thread against 2 threads, bit for bit;
 * (b) N steps against N/2 steps + a copy of the state (what a checkpoint holds) + N/2 steps;
 * (c) against a golden value per build flavour (preset, algebra backend, AVX-512 kernels),
 *     printing the new hash when a deliberate change alters it.
 * A change of numerics that moves the golden value must update it here on purpose. */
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
#include "skein_la.h"
#include "skein_test.h"

static skein_sim sim, copy;
static skein_sim_work work;
static skein_wall_geom geom;
static skein_wall_solver wsolver;
static skein_wall_work wwork;
static skein_anchor_work awork;
static skein_anchors anchors;
static skein_sim_near nearw;
static int use_near;

#define NSTEPS 6

static void setup(void)
{
    skein_sim_params p;
    skein_surface surf;
    static double an[3 * 30], dr[3 * 30];
    int i, nr, na;
    skein_sim_params_default(&p);
    p.fiber.nodes = 12;
    p.fiber.motor_force = 0.05;
    p.gmres_tol = 1e-9;
    p.stepper.length_tol = 1e-3;
    p.stepper.dt_max = 2.0;
    SKEIN_ASSERT_OK(skein_surface_ellipsoid(&surf, 2, 2, 2));
    SKEIN_ASSERT_OK(skein_anchor_fibonacci(&surf, 30, 0.0, &anchors, &awork));
    for (i = 0; i < 30; i++) {
        an[3 * i] = anchors.x[i];
        an[3 * i + 1] = anchors.y[i];
        an[3 * i + 2] = anchors.z[i];
        dr[3 * i] = anchors.nx[i];
        dr[3 * i + 1] = anchors.ny[i];
        dr[3 * i + 2] = anchors.nz[i];
    }
    SKEIN_ASSERT_OK(skein_wall_ring_grid(600, &nr, &na));
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 2.08, nr, na));
    SKEIN_ASSERT_OK(skein_wall_setup(&wsolver, &geom, SKEIN_WALL_AUTO, 0, &wwork));
    SKEIN_ASSERT_OK(skein_sim_init(&sim, &work, &p, 30, an, dr, &geom, &wsolver, 0, 0, 0.5));
    if (use_near)
        SKEIN_ASSERT_OK(skein_sim_set_near_wall(&sim, &work, &nearw));
    for (i = 0; i < 30; i++) {
        double e[3] = {cos(2.1 * i), sin(2.1 * i), cos(0.9 * i)};
        SKEIN_ASSERT_OK(skein_fiber_add_mode(&sim.set.fiber[i], &sim.set.disc, 1, 0.02, e));
    }
    SKEIN_ASSERT_OK(skein_sim_refresh_flow(&sim, &work));
}

static void steps(skein_sim *s, int n)
{
    int k, bad;
    for (k = 0; k < n; k++) {
        skein_status st = skein_sim_step(s, &work, 1e9, &bad);
        if (st != SKEIN_OK)
            fail_msg("step %d: %s (fiber %d)", k, skein_status_name(st), bad);
    }
}

static uint64_t fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ULL;
    }
    return h;
}

/* Everything that evolves: fibers, time, dt, counters, the stored flow. */
static uint64_t hash_sim(const skein_sim *s)
{
    uint64_t h = 1469598103934665603ULL;
    h = fnv(h, s->set.fiber, (size_t)s->set.count * sizeof(skein_fiber));
    h = fnv(h, &s->set.t, sizeof s->set.t);
    h = fnv(h, &s->set.dt, sizeof s->set.dt);
    h = fnv(h, &s->set.steps, sizeof s->set.steps);
    h = fnv(h, &s->set.rejected, sizeof s->set.rejected);
    h = fnv(h, s->fx, s->nsrc * sizeof(double));
    h = fnv(h, s->fy, s->nsrc * sizeof(double));
    h = fnv(h, s->fz, s->nsrc * sizeof(double));
    h = fnv(h, s->qx, geom.n * sizeof(double));
    return h;
}

/* Golden hashes by build flavour. Update deliberately (the test prints the new value). */
static uint64_t golden(void)
{
#if defined(__AVX512F__) && defined(SKEIN_PRESET_SMALL)
    const char *la = skein_build_info()->linalg;
    if (!strcmp(la, "openblas"))
        return 0xb9da0766876e8fb5ULL;
    if (!strcmp(la, "reference"))
        return 0x6d5fee1afdab8ebfULL;
#endif
    return 0; /* no golden value for this flavour: only (a) and (b) are checked */
}

/* (a) 2 threads and (b) N/2 steps continued from a copy of the state struct (what a
 * checkpoint restores) give the straight 1-thread hash h1. */
static void same_with_threads_and_split(uint64_t h1, const char *what)
{
    uint64_t h2, hr;
    if (skein_port_set_threads(2) == SKEIN_OK) {
        setup();
        steps(&sim, NSTEPS);
        h2 = hash_sim(&sim);
        skein_port_set_threads(1);
        if (h2 != h1)
            fail_msg("%s2 threads give %016llx, 1 thread %016llx", what, (unsigned long long)h2,
                     (unsigned long long)h1);
    }
    setup();
    steps(&sim, NSTEPS / 2);
    memcpy(&copy, &sim, sizeof sim);
    memset(&sim, 0xA5, sizeof sim); /* garbage in the original proves nothing else is read */
    steps(&copy, NSTEPS - NSTEPS / 2);
    hr = hash_sim(&copy);
    if (hr != h1)
        fail_msg("%ssplit run %016llx differs from straight run %016llx", what, (unsigned long long)hr,
                 (unsigned long long)h1);
}

static void state_hash_is_reproducible(void **state)
{
    uint64_t h1, g;
    (void)state;
    skein_port_set_threads(1);
    setup();
    steps(&sim, NSTEPS);
    h1 = hash_sim(&sim);
    printf("state hash after %d steps (t = %.6g, %ld rejected): %016llx\n", NSTEPS, sim.set.t,
           sim.set.rejected, (unsigned long long)h1);
    same_with_threads_and_split(h1, "");
    g = golden();
    if (g == 0)
        printf("no golden value for this build flavour (%s, %s); hash %016llx\n", skein_build_info()->preset,
               skein_build_info()->linalg, (unsigned long long)h1);
    else if (g != h1)
        fail_msg("state hash %016llx differs from the golden %016llx of this flavour (%s, %s): if the change "
                 "was deliberate, update golden() in tests/test_determinism.c",
                 (unsigned long long)h1, (unsigned long long)g, skein_build_info()->preset,
                 skein_build_info()->linalg);
}

/* Near-wall evaluation on ([periphery] near_wall = on): the same thread- and split-run
 * identity, a different trajectory than the plain path, and a stored flow that
 * skein_sim_sync_near rebuilds bit for bit (what a resumed run does after loading). */
static void near_wall_hash_is_reproducible(void **state)
{
    static double tx[4] = {0.0, 1.9, -1.0, 0.3}, ty[4] = {0.0, 0.2, 1.6, -1.95};
    static double tz[4] = {0.5, 0.3, 0.2, 0.1}, u1[12], u2[12];
    uint64_t h1, hp;
    (void)state;
    skein_port_set_threads(1);
    setup();
    steps(&sim, NSTEPS);
    hp = hash_sim(&sim);
    use_near = 1;
    setup();
    steps(&sim, NSTEPS);
    h1 = hash_sim(&sim);
    printf("near-wall state hash after %d steps (t = %.6g): %016llx (plain %016llx)\n", NSTEPS, sim.set.t,
           (unsigned long long)h1, (unsigned long long)hp);
    if (h1 == hp)
        fail_msg("near-wall and plain runs give the same state");
    SKEIN_ASSERT_OK(skein_sim_flow(&sim, 4, tx, ty, tz, u1, u1 + 4, u1 + 8));
    SKEIN_ASSERT_OK(skein_sim_sync_near(&sim, &work));
    SKEIN_ASSERT_OK(skein_sim_flow(&sim, 4, tx, ty, tz, u2, u2 + 4, u2 + 8));
    if (memcmp(u1, u2, sizeof u1) != 0)
        fail_msg("the rebuilt near-wall stored flow differs from the stored one");
    same_with_threads_and_split(h1, "near-wall: ");
    use_near = 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(state_hash_is_reproducible),
        cmocka_unit_test(near_wall_hash_is_reproducible),
    };
    return cmocka_run_group_tests_name("determinism", tests, 0, 0);
}
