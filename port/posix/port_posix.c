/* POSIX port: a persistent pthreads pool. The caller of parallel_for runs chunk 0 itself;
 * workers 1..T-1 take the other chunks. A generation counter under one mutex hands out
 * work, so there is no lock-free trickery to reason about. port/mpi/port_mpi.c includes this
 * file with SKEIN_PORT_RANKS defined: the same pool, with its own parallel_for and ranks. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include <limits.h>
#include <pthread.h>
#include <time.h>
#include <unistd.h>
#include "skein_config.h"
#include "skein_port.h"
#include "port_cycles.h"


static struct {
    pthread_mutex_t mu;
    pthread_cond_t work_cv, done_cv;
    pthread_t tid[SKEIN_MAX_THREADS];
    int nthreads;           /* workers incl. the caller */
    int busy;               /* inside a parallel_for */
    int stop;
    unsigned long generation;
    int remaining;
    size_t n;
    skein_port_range_fn fn;
    void *ctx;
    skein_port_trace_fn trace;
    void *trace_user;
} pool = { PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, PTHREAD_COND_INITIALIZER,
           {0}, 1, 0, 0, 0UL, 0, 0, 0, 0, 0, 0 };

/* The trace hook hears only the thread that installed it, outside parallel_for:
 * owner_depth is that thread's parallel_for nesting (only it reads or writes it). */
static pthread_t trace_owner;
static int owner_depth;

/* The calling thread's worker index (0 for the caller of the outer pass): a nested pass runs
 * serially on it with that index, so two workers nesting at once never share index 0's scratch. */
static int self_worker(void)
{
    int i;
    pthread_t me = pthread_self();
    for (i = 1; i < pool.nthreads; i++)
        if (pthread_equal(pool.tid[i], me))
            return i;
    return 0;
}

/* Only the owner may touch owner_depth: a worker's `owner_depth += 0` is still a read and a
 * write of it, racing with the owner's and losing its updates (seen: depth stuck at 4, every
 * later trace event dropped on 2 threads). */
static void run_fn(skein_port_range_fn fn, void *ctx, size_t b, size_t e, int owner)
{
    if (owner)
        owner_depth++;
    fn(ctx, b, e, self_worker());
    if (owner)
        owner_depth--;
}

static void chunk_bounds(size_t n, int parts, int k, size_t *b, size_t *e)
{
    *b = (size_t)((unsigned long long)n * (unsigned)k / (unsigned)parts);
    *e = (size_t)((unsigned long long)n * (unsigned)(k + 1) / (unsigned)parts);
}

static void *worker_main(void *arg)
{
    int id = (int)(size_t)arg;
    unsigned long seen = 0;
    for (;;) {
        size_t b, e, n;
        skein_port_range_fn fn;
        void *ctx;
        int parts;
        pthread_mutex_lock(&pool.mu);
        while (!pool.stop && pool.generation == seen)
            pthread_cond_wait(&pool.work_cv, &pool.mu);
        if (pool.stop) {
            pthread_mutex_unlock(&pool.mu);
            return 0;
        }
        seen = pool.generation;
        n = pool.n;
        fn = pool.fn;
        ctx = pool.ctx;
        parts = pool.nthreads;
        pthread_mutex_unlock(&pool.mu);
        chunk_bounds(n, parts, id, &b, &e);
        if (e > b)
            fn(ctx, b, e, id);
        pthread_mutex_lock(&pool.mu);
        if (--pool.remaining == 0)
            pthread_cond_signal(&pool.done_cv);
        pthread_mutex_unlock(&pool.mu);
    }
}

static skein_status pool_run(size_t n, skein_port_range_fn fn, void *ctx)
{
    size_t b, e;
    int parts, owner;
    if (!fn)
        return SKEIN_ERR_ARG;
    if (n == 0)
        return SKEIN_OK;
    owner = pthread_equal(pthread_self(), trace_owner) ? 1 : 0;
    pthread_mutex_lock(&pool.mu);
    if (pool.busy || pool.nthreads == 1 || n == 1) {
        pthread_mutex_unlock(&pool.mu);
        run_fn(fn, ctx, 0, n, owner);
        return SKEIN_OK;
    }
    pool.busy = 1;
    pool.n = n;
    pool.fn = fn;
    pool.ctx = ctx;
    pool.remaining = pool.nthreads - 1;
    parts = pool.nthreads;
    pool.generation++;
    pthread_cond_broadcast(&pool.work_cv);
    pthread_mutex_unlock(&pool.mu);

    chunk_bounds(n, parts, 0, &b, &e);
    if (e > b)
        run_fn(fn, ctx, b, e, owner);

    pthread_mutex_lock(&pool.mu);
    while (pool.remaining > 0)
        pthread_cond_wait(&pool.done_cv, &pool.mu);
    pool.busy = 0;
    pthread_mutex_unlock(&pool.mu);
    return SKEIN_OK;
}

#ifndef SKEIN_PORT_RANKS
skein_status skein_port_parallel_for(size_t n, skein_port_range_fn fn, void *ctx)
{
    return pool_run(n, fn, ctx);
}

#include "port_one_rank.h"
#endif

int skein_port_threads(void)
{
    int t;
    pthread_mutex_lock(&pool.mu);
    t = pool.nthreads;
    pthread_mutex_unlock(&pool.mu);
    return t;
}

void skein_port_shutdown(void)
{
    int i, t;
    pthread_mutex_lock(&pool.mu);
    t = pool.nthreads;
    pool.stop = 1;
    pthread_cond_broadcast(&pool.work_cv);
    pthread_mutex_unlock(&pool.mu);
    for (i = 1; i < t; i++)
        pthread_join(pool.tid[i], 0);
    pthread_mutex_lock(&pool.mu);
    pool.nthreads = 1;
    pool.stop = 0;
    pthread_mutex_unlock(&pool.mu);
}

skein_status skein_port_set_threads(int n)
{
    int i;
    if (n == 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        n = c < 1 ? 1 : (c > SKEIN_MAX_THREADS ? SKEIN_MAX_THREADS : (int)c);
    }
    if (n < 1 || n > SKEIN_MAX_THREADS)
        return SKEIN_ERR_ARG;
    skein_port_shutdown();
    pthread_mutex_lock(&pool.mu);
    pool.generation = 0;
    pthread_mutex_unlock(&pool.mu);
    for (i = 1; i < n; i++) {
        pthread_attr_t attr;
        size_t stack = SKEIN_PORT_STACK_BYTES;
        int bad;
        if (stack < (size_t)PTHREAD_STACK_MIN)
            stack = (size_t)PTHREAD_STACK_MIN;
        bad = pthread_attr_init(&attr) != 0;
        if (!bad) {
            bad = pthread_attr_setstacksize(&attr, stack) != 0 ||
                  pthread_create(&pool.tid[i], &attr, worker_main, (void *)(size_t)i) != 0;
            pthread_attr_destroy(&attr);
        }
        if (bad) {
            pthread_mutex_lock(&pool.mu);
            pool.nthreads = i;   /* so shutdown joins the ones that started */
            pthread_mutex_unlock(&pool.mu);
            skein_port_shutdown();
            return SKEIN_ERR_PORT;
        }
    }
    pthread_mutex_lock(&pool.mu);
    pool.nthreads = n;
    pthread_mutex_unlock(&pool.mu);
    return SKEIN_OK;
}

uint64_t skein_port_clock_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

uint64_t skein_port_cycles(void) { return port_cycles(); }

void skein_port_set_trace(skein_port_trace_fn fn, void *user)
{
    trace_owner = pthread_self();
    owner_depth = 0;
    pool.trace = fn;
    pool.trace_user = user;
}

static int trace_heard(void)
{
    /* workers fail the first test and never read the hook */
    return pthread_equal(pthread_self(), trace_owner) && owner_depth == 0 && pool.trace;
}

void skein_port_trace(const char *region, int phase)
{
    if (trace_heard())
        pool.trace(pool.trace_user, region, phase, 0.0);
}

void skein_port_trace_work(const char *region, double work)
{
    if (trace_heard())
        pool.trace(pool.trace_user, region, 2, work);
}
