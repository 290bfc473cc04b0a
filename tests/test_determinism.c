/* Box2D-style determinism: hash the full state of a small coupled case (30 motor-loaded
 * fibers in a no-slip sphere, fully implicit, adaptive dt) after N steps and compare
 * (a) 1 thread against 2 threads, bit for bit;
 * (b) N steps against N/2 steps + a copy of the state (what a checkpoint holds) + N/2 steps;
 * (c) against a golden value per preset and algebra backend, the same for every compiler,
 *     -march and port (the determinism contract across builds), printing the new hash when
 *     a deliberate change alters it.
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
#include "../core/base/elem.h"

static skein_sim sim, copy;
static skein_sim_work work;
static skein_wall_geom geom;
static skein_wall_solver wsolver;
static skein_wall_work wwork;
static skein_anchor_work awork;
static skein_anchors anchors;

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
    for (i = 0; i < 30; i++) {
        double e[3] = {skein_cos(2.1 * i), skein_sin(2.1 * i), skein_cos(0.9 * i)};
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

#if defined(__GNUC__)
/* OpenBLAS picks its kernels by CPU at run time: NULL when the build has no OpenBLAS. */
extern char *openblas_get_corename(void) __attribute__((weak));
#endif

static const char *openblas_core(void)
{
#if defined(__GNUC__)
    if (openblas_get_corename)
        return openblas_get_corename();
#endif
    return "";
}

/* Golden hashes by preset and backend: the reference backend's hold on every machine; an
 * OpenBLAS build's bits also depend on the kernel OpenBLAS picked for the CPU, so its value
 * is checked where it was recorded (core "Zen"). Update deliberately (the test prints the new
 * value). */
static uint64_t golden(void)
{
    const char *la = skein_build_info()->linalg, *preset = skein_build_info()->preset;
    static const struct { const char *preset, *la, *core; uint64_t h; } g[] = {
        {"small", "reference", "", 0x5b11168c8096da7aULL},
        {"small", "openblas", "Zen", 0xb025e51cffe779ceULL},
    };
    size_t i;
    for (i = 0; i < sizeof g / sizeof g[0]; i++)
        if (!strcmp(g[i].preset, preset) && !strcmp(g[i].la, la) &&
            (!g[i].core[0] || !strcmp(g[i].core, openblas_core())))
            return g[i].h;
    return 0; /* no golden value for this flavour: only (a) and (b) are checked */
}

static void state_hash_is_reproducible(void **state)
{
    uint64_t h1, h2, hr, g;
    (void)state;
    skein_port_set_threads(1);
    setup();
    steps(&sim, NSTEPS);
    h1 = hash_sim(&sim);
    printf("state hash after %d steps (t = %.6g, %ld rejected): %016llx\n", NSTEPS, sim.set.t,
           sim.set.rejected, (unsigned long long)h1);
    if (skein_port_set_threads(2) == SKEIN_OK) {
        setup();
        steps(&sim, NSTEPS);
        h2 = hash_sim(&sim);
        skein_port_set_threads(1);
        if (h2 != h1)
            fail_msg("2 threads give %016llx, 1 thread %016llx", (unsigned long long)h2, (unsigned long long)h1);
    }
    /* N/2 steps, then continue from a copy of the state struct (what a checkpoint restores) */
    setup();
    steps(&sim, NSTEPS / 2);
    memcpy(&copy, &sim, sizeof sim);
    memset(&sim, 0xA5, sizeof sim); /* garbage in the original proves nothing else is read */
    steps(&copy, NSTEPS - NSTEPS / 2);
    hr = hash_sim(&copy);
    if (hr != h1)
        fail_msg("split run %016llx differs from straight run %016llx", (unsigned long long)hr,
                 (unsigned long long)h1);
    g = golden();
    if (g == 0)
        printf("no golden value for this build flavour (%s, %s, OpenBLAS core '%s'); hash %016llx\n",
               skein_build_info()->preset, skein_build_info()->linalg, openblas_core(), (unsigned long long)h1);
    else if (g != h1)
        fail_msg("state hash %016llx differs from the golden %016llx of this flavour (%s, %s): if the change "
                 "was deliberate, update golden() in tests/test_determinism.c",
                 (unsigned long long)h1, (unsigned long long)g, skein_build_info()->preset,
                 skein_build_info()->linalg);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(state_hash_is_reproducible),
    };
    return cmocka_run_group_tests_name("determinism", tests, 0, 0);
}
