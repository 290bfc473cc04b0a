/* Box2D-style determinism: hash the full state (the bytes skein_cell_save writes) of a small
 * coupled case (30 motor-loaded fibers in a no-slip sphere, fully implicit, adaptive dt)
 * after N steps and compare
 * (a) 1 thread against 2 threads, bit for bit;
 * (b) N steps against N/2 steps + skein_cell_save / skein_cell_load into a second cell + N/2
 *     steps (what a checkpoint does);
 * (c) against a golden value per preset, algebra backend and run (stepping, near-wall), the
 *     same for every compiler, -march and port, on x86-64 and aarch64 alike with the
 *     reference backend, printing the new hash when a deliberate change alters it.
 * A change of numerics that moves the golden value must update it here on purpose. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_cell.h"
#include "skein_port.h"
#include "skein_la.h"
#include "skein_test.h"
#include "../core/base/elem.h"

static skein_cell cell, copy;
static skein_cell_work work;
static skein_sim_near nearw;
static int use_near;
static int legacy; /* length_tol-only backward Euler (time_tol = 0, time_order 1) instead of the default */
static unsigned char state_buf[sizeof(skein_cell) + 4096];

#define NSTEPS 6

/* 30 fibers on the Fibonacci lattice of a sphere of radius 2, wall at 1.04 x that (600
 * nodes), each bent by its own mode 1 (not the seeded protocol, so the test does not lean on
 * it), then the flow of that state. */
static void setup(skein_cell *c)
{
    skein_cell_params p;
    int i;
    skein_test_bed30_params(&p);
    p.near = use_near ? &nearw : 0;
    if (legacy) {
        p.sim.fiber.time_order = 1;
        p.sim.time_tol = 0;
    }
    SKEIN_ASSERT_OK(skein_cell_init(c, &work, &p));
    for (i = 0; i < 30; i++) {
        double e[3] = {skein_cos(2.1 * i), skein_sin(2.1 * i), skein_cos(0.9 * i)};
        SKEIN_ASSERT_OK(skein_fiber_add_mode(&c->sim.set.fiber[i], &c->sim.set.disc, 1, 0.02, e));
    }
    SKEIN_ASSERT_OK(skein_sim_refresh_flow(&c->sim, &work.sim));
}

static void steps(skein_cell *c, int n)
{
    int k, bad;
    for (k = 0; k < n; k++) {
        skein_status st = skein_cell_step(c, &work, 1e9, &bad);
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

/* Everything that evolves, as the kernel serializes it (skein_cell_save walks the one field
 * table of core/cell/cell_state.c: fibers, time, dt controller, counters, the stored flow). */
static uint64_t hash_cell(const skein_cell *c)
{
    size_t n = skein_cell_state_size(c);
    if (n > sizeof state_buf)
        fail_msg("state of %lu bytes does not fit the test's buffer", (unsigned long)n);
    SKEIN_ASSERT_OK(skein_cell_save(c, state_buf, n));
    return fnv(1469598103934665603ULL, state_buf, n);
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

/* Golden hashes of the saved state by preset, backend and stepping, the same for every
 * compiler, -march, port and ISA (the determinism contract across builds: no contraction,
 * fixed-lane sums, the kernel's own elementary functions; docs/architecture.md). The
 * reference backend's values hold on x86-64 (gcc native / x86-64-v3 / baseline, clang) and
 * on aarch64 (gcc, run under qemu-user in CI). An OpenBLAS build's bits also depend on the
 * kernel OpenBLAS picked for the CPU, so its value is checked where it was recorded (cores
 * "Zen": AMD Zen 3, AVX2; "Cooperlake": AMD Zen 4, AVX-512; OPENBLAS_CORETYPE=Zen selects the
 * Zen kernels on the latter, which reproduces the Zen values; "Haswell", which the CI machine's
 * environment selects on an AVX-512 EPYC, gives the Zen bits, as SkylakeX gives Cooperlake's). Runs: 1 legacy stepping, 0
 * default, 2 default with the near-wall evaluation.
 * Update deliberately (the test prints the new value). */
static uint64_t golden(int run)
{
    const char *la = skein_build_info()->linalg, *preset = skein_build_info()->preset;
    static const struct { const char *preset, *la, *core; int run; uint64_t h; } g[] = {
        {"small", "reference", "", 1, 0x851af864963eb7d9ULL},
        {"small", "reference", "", 0, 0x64a3ef2f4e9bdd37ULL},
        {"small", "reference", "", 2, 0x9620743f32cf3507ULL},
        {"small", "openblas", "Zen", 1, 0xd0a95a0d51ef2720ULL},
        {"small", "openblas", "Zen", 0, 0x0beb88518cefe873ULL},
        {"small", "openblas", "Zen", 2, 0xa0b0fd029b5c19e4ULL},
        {"small", "openblas", "Haswell", 1, 0xd0a95a0d51ef2720ULL},
        {"small", "openblas", "Haswell", 0, 0x0beb88518cefe873ULL},
        {"small", "openblas", "Haswell", 2, 0xa0b0fd029b5c19e4ULL},
        {"small", "openblas", "Cooperlake", 1, 0xc48cf56995ac1d19ULL},
        {"small", "openblas", "Cooperlake", 0, 0xd33b944f5a3f6089ULL},
        {"small", "openblas", "Cooperlake", 2, 0x8bbe01985766c536ULL},
    };
    size_t i;
    for (i = 0; i < sizeof g / sizeof g[0]; i++)
        if (g[i].h && g[i].run == run && !strcmp(g[i].preset, preset) && !strcmp(g[i].la, la) &&
            (!g[i].core[0] || !strcmp(g[i].core, openblas_core())))
            return g[i].h;
    return 0; /* no golden value for this flavour: only (a) and (b) are checked */
}

/* (a) and (b): 1 vs 2 threads, and N/2 steps + save/load into a fresh cell + N/2 steps. */
static void same_with_threads_and_split(uint64_t h1, const char *what)
{
    uint64_t h2, hr;
    if (skein_port_set_threads(2) == SKEIN_OK) {
        setup(&cell);
        steps(&cell, NSTEPS);
        h2 = hash_cell(&cell);
        skein_port_set_threads(1);
        if (h2 != h1)
            fail_msg("%s2 threads give %016llx, 1 thread %016llx", what, (unsigned long long)h2, (unsigned long long)h1);
    }
    /* save, load into a second cell set up alike (what a checkpoint does), continue there;
       garbage in the original proves nothing else is read */
    setup(&cell);
    steps(&cell, NSTEPS / 2);
    {
        size_t n = skein_cell_state_size(&cell);
        SKEIN_ASSERT_OK(skein_cell_save(&cell, state_buf, n));
        setup(&copy); /* a freshly set-up cell (a cell is not relocatable: its sim points at its wall) */
        SKEIN_ASSERT_OK(skein_cell_load(&copy, state_buf, n));
        SKEIN_ASSERT_OK(skein_sim_sync_near(&copy.sim, &work.sim)); /* what the host does after a load */
        memset(&cell, 0xA5, sizeof cell);
    }
    steps(&copy, NSTEPS - NSTEPS / 2);
    hr = hash_cell(&copy);
    if (hr != h1)
        fail_msg("%ssplit run %016llx differs from straight run %016llx", what, (unsigned long long)hr,
                 (unsigned long long)h1);
}

static void check_golden(int run, uint64_t h)
{
    uint64_t g = golden(run);
    if (g == 0)
        printf("no golden value for this build flavour (%s, %s); hash %016llx\n", skein_build_info()->preset,
               skein_build_info()->linalg, (unsigned long long)h);
    else if (g != h)
        fail_msg("state hash %016llx differs from the golden %016llx of this flavour (%s, %s): if the change "
                 "was deliberate, update golden() in tests/test_determinism.c",
                 (unsigned long long)h, (unsigned long long)g, skein_build_info()->preset,
                 skein_build_info()->linalg);
}

/* Two steppings: the length_tol-only backward Euler rule (legacy) and the default (BDF2 with
 * time_tol: its rejections and its history are part of what (a) and (b) check). */
static void check_stepping(void)
{
    uint64_t h1;
    skein_port_set_threads(1);
    setup(&cell);
    steps(&cell, NSTEPS);
    h1 = hash_cell(&cell);
    printf("%s stepping: state hash after %d steps (t = %.6g, %ld rejected, %ld by time_tol): %016llx\n",
           legacy ? "length_tol-only BE" : "default", NSTEPS, cell.sim.set.t, cell.sim.set.rejected,
           cell.sim.time_rejected, (unsigned long long)h1);
    if (!legacy && cell.sim.time_rejected == 0)
        fail_msg("the default stepping rejected no step by time_tol: the controller is not exercised");
    same_with_threads_and_split(h1, "");
    check_golden(legacy, h1);
}

static void legacy_state_hash_is_reproducible(void **state)
{
    (void)state;
    legacy = 1;
    check_stepping();
    legacy = 0;
}

static void default_state_hash_is_reproducible(void **state)
{
    (void)state;
    legacy = 0; /* a failed legacy test leaves by longjmp before it resets the flag */
    check_stepping();
}

/* Near-wall evaluation on ([periphery] near_wall = on): the same thread- and split-run
 * identities, the state differs from the plain one, and the near-wall grids that
 * skein_sim_sync_near rebuilds leave the saved state bit for bit unchanged; golden value too. */
static void near_wall_hash_is_reproducible(void **state)
{
    uint64_t hp, h1, hs;
    (void)state;
    /* under emulation (CI's qemu-aarch64 run sets SKEIN_TEST_EMULATED) this case alone takes
       13-27 min; it agreed with x86-64 there when run by hand before the fma kernels */
    if (getenv("SKEIN_TEST_EMULATED"))
        skip();
    skein_port_set_threads(1);
    setup(&cell);
    steps(&cell, NSTEPS);
    hp = hash_cell(&cell);
    use_near = 1;
    setup(&cell);
    steps(&cell, NSTEPS);
    h1 = hash_cell(&cell);
    printf("near-wall state hash after %d steps (t = %.6g): %016llx (plain %016llx)\n", NSTEPS, cell.sim.set.t,
           (unsigned long long)h1, (unsigned long long)hp);
    if (h1 == hp)
        fail_msg("near-wall and plain runs give the same state");
    SKEIN_ASSERT_OK(skein_sim_sync_near(&cell.sim, &work.sim));
    hs = hash_cell(&cell);
    if (hs != h1)
        fail_msg("the rebuilt near-wall stored flow differs from the stored one");
    same_with_threads_and_split(h1, "near-wall: ");
    check_golden(2, h1);
    use_near = 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(legacy_state_hash_is_reproducible),
        cmocka_unit_test(default_state_hash_is_reproducible),
        cmocka_unit_test(near_wall_hash_is_reproducible),
    };
    return cmocka_run_group_tests_name("determinism", tests, 0, 0);
}
