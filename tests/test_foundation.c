/* Foundation: status list, build info, port parallel-for, no-allocation wrap. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_test.h"

static void status_strings_are_distinct_and_total(void **state)
{
    static const int codes[] = {
#define X_(name, value, text) value,
        SKEIN_STATUS_LIST(X_)
#undef X_
    };
    size_t i, j, n = sizeof codes / sizeof codes[0];
    (void)state;
    assert_int_equal(SKEIN_OK, 0);
    for (i = 0; i < n; i++) {
        assert_true(i == 0 || codes[i] < 0);
        assert_non_null(skein_status_str((skein_status)codes[i]));
        assert_string_not_equal(skein_status_str((skein_status)codes[i]), "unknown status");
        assert_int_equal(strncmp(skein_status_name((skein_status)codes[i]), "SKEIN_", 6), 0);
        for (j = i + 1; j < n; j++)
            assert_int_not_equal(codes[i], codes[j]);
    }
    assert_string_equal(skein_status_str((skein_status)-9999), "unknown status");
    assert_string_equal(skein_status_name(SKEIN_ERR_DT_MIN), "SKEIN_ERR_DT_MIN");
}

static void build_info_matches_config(void **state)
{
    const skein_build_info_t *b = skein_build_info();
    (void)state;
    assert_string_equal(b->version, SKEIN_VERSION_STRING);
    assert_int_equal(b->max_fibers, SKEIN_MAX_FIBERS);
    assert_int_equal(b->fiber_nodes, SKEIN_FIBER_NODES);
    assert_int_equal(b->max_wall_nodes, SKEIN_MAX_WALL_NODES);
    assert_int_equal(b->max_point_forces, SKEIN_MAX_POINT_FORCES);
    assert_int_equal(b->gmres_restart, SKEIN_GMRES_RESTART);
    assert_string_equal(b->preset, SKEIN_PRESET_NAME);
}

typedef struct {
    double *out;
    int hits[SKEIN_MAX_THREADS];
} pf_ctx;

static void square_range(void *c, size_t b, size_t e, int worker)
{
    pf_ctx *ctx = c;
    size_t i;
    for (i = b; i < e; i++)
        ctx->out[i] += (double)i * (double)i;
    ctx->hits[worker]++;
}

static void parallel_for_covers_every_index_once(void **state)
{
    static double out[10007];
    static pf_ctx ctx;
    int threads[] = {1, 2, 3};
    size_t t, i;
    (void)state;
    for (t = 0; t < sizeof threads / sizeof threads[0]; t++) {
        skein_status s = skein_port_set_threads(threads[t]);
        if (s == SKEIN_ERR_UNSUPPORTED) /* null port: serial only */
            continue;
        assert_int_equal(s, SKEIN_OK);
        memset(out, 0, sizeof out);
        memset(&ctx, 0, sizeof ctx);
        ctx.out = out;
        assert_int_equal(skein_port_parallel_for(10007, square_range, &ctx), SKEIN_OK);
        for (i = 0; i < 10007; i++)
            assert_true(out[i] == (double)i * (double)i);
        assert_int_equal(skein_port_threads(), threads[t]);
    }
    assert_int_equal(skein_port_parallel_for(0, square_range, &ctx), SKEIN_OK);
    assert_int_equal(skein_port_parallel_for(5, 0, &ctx), SKEIN_ERR_ARG);
    skein_port_shutdown();
    assert_int_equal(skein_port_threads(), 1);
}

/* One process (posix, null): a gathered pass is the whole pass, NULL out is refused, and the
 * host collectives leave their arguments alone. */
static void gather_is_the_whole_pass_with_one_rank(void **state)
{
    static double out[1001];
    static pf_ctx ctx;
    int v = 7;
    size_t i;
    (void)state;
    ctx.out = out;
    assert_int_equal(skein_port_rank(), 0);
    assert_int_equal(skein_port_ranks(), 1);
    assert_int_equal(skein_port_parallel_gather(1001, square_range, &ctx, SKEIN_PORT_OUT({out, sizeof *out})),
                     SKEIN_OK);
    for (i = 0; i < 1001; i++)
        assert_true(out[i] == (double)i * (double)i);
    assert_int_equal(skein_port_parallel_gather(1001, square_range, &ctx, 0), SKEIN_ERR_ARG);
    assert_int_equal(skein_port_parallel_gather(5, 0, &ctx, SKEIN_PORT_OUT({out, sizeof *out})), SKEIN_ERR_ARG);
    assert_int_equal(skein_port_max_int(&v), SKEIN_OK);
    assert_int_equal(v, 7);
    assert_int_equal(skein_port_bcast(&v, sizeof v), SKEIN_OK);
    assert_int_equal(v, 7);
}

static void clock_is_monotonic(void **state)
{
    uint64_t a = skein_port_clock_ns(), b = skein_port_clock_ns();
    (void)state;
    assert_true(b >= a);
}

static int trace_calls;
static double trace_work;
static void trace_cb(void *user, const char *region, int phase, double work)
{
    (void)user;
    (void)region;
    if (phase == 2)
        trace_work += work;
    trace_calls++;
}

static void trace_hook_fires_and_can_be_removed(void **state)
{
    (void)state;
    trace_calls = 0;
    trace_work = 0;
    skein_port_set_trace(trace_cb, 0);
    skein_port_trace("x", 1);
    skein_port_trace_work("x", 12.0);
    skein_port_trace("x", 0);
    skein_port_set_trace(0, 0);
    skein_port_trace("x", 1);
    assert_int_equal(trace_calls, 3);
    assert_true(trace_work == 12.0);
}

/* A region marked inside a parallel pass (on any worker, the caller's chunk included) is
 * not reported: the hook must see one single-threaded, nested sequence. */
static void trace_range(void *ctx, size_t b, size_t e, int worker)
{
    (void)ctx;
    (void)b;
    (void)e;
    (void)worker;
    skein_port_trace("inner", 1);
    skein_port_trace_work("inner", 1.0);
    skein_port_trace("inner", 0);
}

static void trace_is_silent_inside_parallel_for(void **state)
{
    int threads;
    (void)state;
    for (threads = 1; threads <= 2; threads++) {
        if (skein_port_set_threads(threads) != SKEIN_OK)
            continue;
        trace_calls = 0;
        skein_port_set_trace(trace_cb, 0);
        skein_port_trace("outer", 1);
        assert_int_equal(skein_port_parallel_for(64, trace_range, 0), SKEIN_OK);
        skein_port_trace("outer", 0);
        skein_port_set_trace(0, 0);
        assert_int_equal(trace_calls, 2);
    }
    skein_port_set_threads(1);
}

/* A pass nested in a running one runs serially on the calling thread with that thread's own
 * worker index (per-worker scratch is never shared by two threads), and the owner's nesting
 * count survives: after many nested passes on 2 threads the hook still hears the caller. (A
 * worker once wrote the count back unchanged, racing with the owner: it stuck at 4 and every
 * later region of `skein run --profile` was lost.) */
static int nested_bad;
static void nested_inner(void *ctx, size_t b, size_t e, int worker)
{
    (void)b;
    (void)e;
    if (worker != *(const int *)ctx)
        nested_bad++;
}

static void nested_outer(void *ctx, size_t b, size_t e, int worker)
{
    size_t i;
    (void)ctx;
    for (i = b; i < e; i++) {
        skein_port_trace("inner", 1);
        if (skein_port_parallel_for(3, nested_inner, &worker) != SKEIN_OK)
            nested_bad++;
        skein_port_trace("inner", 0);
    }
}

static void nested_passes_keep_worker_and_trace(void **state)
{
    int threads, k;
    (void)state;
    for (threads = 1; threads <= 2; threads++) {
        if (skein_port_set_threads(threads) != SKEIN_OK)
            continue;
        nested_bad = 0;
        trace_calls = 0;
        skein_port_set_trace(trace_cb, 0);
        for (k = 0; k < 2000; k++)
            assert_int_equal(skein_port_parallel_for(64, nested_outer, 0), SKEIN_OK);
        skein_port_trace("after", 1);
        skein_port_trace("after", 0);
        skein_port_set_trace(0, 0);
        assert_int_equal(nested_bad, 0);
        assert_int_equal(trace_calls, 2);
    }
    skein_port_set_threads(1);
}

/* The cycle counter, where the CPU has one, moves forward (0 on other CPUs). */
static void cycles_are_monotonic(void **state)
{
    uint64_t a = skein_port_cycles(), b;
    volatile double x = 1.0;
    int i;
    (void)state;
    for (i = 0; i < 100000; i++)
        x = x * 1.0000001;
    b = skein_port_cycles();
#if defined(__x86_64__) || defined(__aarch64__)
    assert_true(b > a);
#else
    assert_true(b >= a);
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(status_strings_are_distinct_and_total),
        cmocka_unit_test(build_info_matches_config),
        cmocka_unit_test(parallel_for_covers_every_index_once),
        cmocka_unit_test(gather_is_the_whole_pass_with_one_rank),
        cmocka_unit_test(clock_is_monotonic),
        cmocka_unit_test(trace_hook_fires_and_can_be_removed),
        cmocka_unit_test(trace_is_silent_inside_parallel_for),
        cmocka_unit_test(nested_passes_keep_worker_and_trace),
        cmocka_unit_test(cycles_are_monotonic),
    };
    return cmocka_run_group_tests_name("foundation", tests, 0, 0);
}
