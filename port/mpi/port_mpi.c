/* MPI port: the posix thread pool (included below, so both ports share one pool) plus ranks.
 * Every rank runs the same replicated program; only skein_port_parallel_gather is split:
 * rank r runs its contiguous share of [0, n) on its threads, then each output array is
 * completed in place with MPI_Iallgatherv (the contract is in skein_port.h).
 *
 * Collective or local is decided by the call alone: a gathered pass is collective when no
 * pass is running (in_pass == 0) and collectives are on. A call made from inside a pass,
 * whichever thread runs it, is nested and runs locally in full (every rank is then already
 * running the enclosing pass in full). The first version decided by thread identity and a
 * main-thread depth counter that the pool workers read-modified-wrote in parallel_for (adding
 * 0); the compiler kept the counter in a register across the call and stored it back, a lost
 * update that left the main thread at depth 0 inside a pass (a nested sum went collective on
 * one rank: MPI_ERR_TRUNCATE or a hang on the other) or at depth 1 outside one.
 *
 * Every collective opens with one check (agree below) in which the ranks compare its sequence
 * number, kind, size and pass; a mismatch ends the job with a message naming both, instead of
 * a truncated message or a hang. MPI is called from the main thread only (MPI_THREAD_FUNNELED);
 * waits poll nonblocking collectives and sleep between polls (wait_quietly). */
#define SKEIN_PORT_RANKS
#include "../posix/port_posix.c"
#include <limits.h>
#include <stdio.h>
#include <mpi.h>

static int n_ranks = 1, my_rank, started, collective = 1;
static pthread_t main_thread;
/* 1 while a pass runs. Written only by the thread that starts an outermost pass, before its
 * chunks are handed out and after they have all returned (the pool's mutex orders both against
 * every chunk), so every chunk and every call nested in one reads 1. */
static int in_pass;
/* Outermost passes and collectives so far while collectives are on (all ranks make the same
 * ones): the sequence number the check compares. */
static long n_calls;
static int counts[SKEIN_MAX_RANKS], displs[SKEIN_MAX_RANKS];

/* ---- waiting without holding a core ----------------------------------------------------------
 * A blocking collective spins until the other ranks arrive (Open MPI's mpi_yield_when_idle
 * only adds sched_yield, which CFS barely honours). With more threads than cores the spinning
 * rank takes a core from the ranks still computing, and each pass then waits for scheduler
 * time slices. Here a wait polls MPI_Test back to back for SKEIN_MPI_SPIN_NS (a rank arriving
 * just after the others), then sleeps between polls, the nap doubling from NAP_MIN_NS to
 * SKEIN_MPI_NAP_MAX_NS (include/skein_config.h). */
#define NAP_MIN_NS 2000L

static skein_status wait_quietly(MPI_Request *rq)
{
    const uint64_t t0 = skein_port_clock_ns();
    long nap = NAP_MIN_NS;
    for (;;) {
        int done = 0;
        if (MPI_Test(rq, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS)
            return SKEIN_ERR_PORT;
        if (done)
            return SKEIN_OK;
        if (skein_port_clock_ns() - t0 > (uint64_t)SKEIN_MPI_SPIN_NS) {
            struct timespec ts;
            ts.tv_sec = 0;
            ts.tv_nsec = nap;
            nanosleep(&ts, 0);
            nap = nap * 2 > SKEIN_MPI_NAP_MAX_NS ? SKEIN_MPI_NAP_MAX_NS : nap * 2;
        }
    }
}

/* ---- the check every collective opens with ------------------------------------------------- */

enum { CALL_GATHER = 1, CALL_BCAST, CALL_MAX };
/* what the ranks must agree on, then what they reduce */
enum { SIG_SEQ, SIG_KIND, SIG_N, SIG_BYTES, SIG_PASS, NSIG };
enum { R_STATUS = 2 * NSIG, R_VALUE, NREDUCE };

static const char *kind_name(long k)
{
    return k == CALL_GATHER ? "a gathered pass" : k == CALL_BCAST ? "a broadcast" : k == CALL_MAX ? "a max-reduction"
                                                                                              : "?";
}

/* The ranks disagree: say what this rank is at and the ranges over all ranks, end the job. */
static void out_of_step(const long *mine, const long *r)
{
    fprintf(stderr,
            "skein: MPI ranks out of step (a bug: their collectives differ): rank %d of %d is at call %ld, %s of "
            "n = %ld (%ld bytes a row, pass %ld); over the ranks: call %ld..%ld, kind %ld..%ld, n %ld..%ld, "
            "pass %ld..%ld; ending every rank (the last checkpoint is intact)\n",
            my_rank, n_ranks, mine[SIG_SEQ], kind_name(mine[SIG_KIND]), mine[SIG_N], mine[SIG_BYTES],
            mine[SIG_PASS], -r[NSIG + SIG_SEQ], r[SIG_SEQ], -r[NSIG + SIG_KIND], r[SIG_KIND], -r[NSIG + SIG_N],
            r[SIG_N], -r[NSIG + SIG_PASS], r[SIG_PASS]);
    MPI_Abort(MPI_COMM_WORLD, 3);
}

/* One MPI_Iallreduce(MAX) over (sig, -sig, -status, value): every field of sig equal on all
 * ranks, else out_of_step. Returns the lowest status and the largest value over the ranks. */
static skein_status agree(long kind, size_t n, size_t bytes, long pass, skein_status *status, int *value)
{
    long mine[NREDUCE], r[NREDUCE];
    MPI_Request rq;
    int i;
    mine[SIG_SEQ] = n_calls++;
    mine[SIG_KIND] = kind;
    mine[SIG_N] = (long)n;
    mine[SIG_BYTES] = (long)bytes;
    mine[SIG_PASS] = pass;
    for (i = 0; i < NSIG; i++)
        mine[NSIG + i] = -mine[i];
    mine[R_STATUS] = -(long)*status;
    mine[R_VALUE] = value ? *value : 0;
    if (MPI_Iallreduce(mine, r, NREDUCE, MPI_LONG, MPI_MAX, MPI_COMM_WORLD, &rq) != MPI_SUCCESS ||
        wait_quietly(&rq) != SKEIN_OK)
        return SKEIN_ERR_PORT;
    for (i = 0; i < NSIG; i++)
        if (r[i] != -r[NSIG + i])
            out_of_step(mine, r);
    *status = (skein_status)-r[R_STATUS];
    if (value)
        *value = (int)r[R_VALUE];
    return SKEIN_OK;
}

/* ---- passes ---------------------------------------------------------------------------------- */

skein_status skein_port_parallel_for(size_t n, skein_port_range_fn fn, void *ctx)
{
    skein_status st;
    if (in_pass)
        return pool_run(n, fn, ctx);
    if (collective && n_ranks > 1)
        n_calls++;
    in_pass = 1;
    st = pool_run(n, fn, ctx);
    in_pass = 0;
    return st;
}

typedef struct shifted_ctx {
    skein_port_range_fn fn;
    void *ctx;
    size_t first;
} shifted_ctx;

/* The pool splits [0, e - b); fn sees the rank's own indices b .. e-1. */
static void shifted(void *c, size_t b, size_t e, int worker)
{
    const shifted_ctx *s = (const shifted_ctx *)c;
    s->fn(s->ctx, s->first + b, s->first + e, worker);
}

static size_t share(size_t n, int r)
{
    return (size_t)((unsigned long long)n * (unsigned)r / (unsigned)n_ranks);
}

/* The pass in the check: its function's offset in the program, the same on every rank. */
static long pass_id(skein_port_range_fn fn)
{
    return (long)((uintptr_t)fn - (uintptr_t)skein_port_parallel_gather);
}

skein_status skein_port_parallel_gather(size_t n, skein_port_range_fn fn, void *ctx,
                                        const skein_port_out *out)
{
    shifted_ctx sc;
    skein_status st = SKEIN_OK;
    size_t row_bytes = 0;
    int a, r, i;
    if (!fn || !out)
        return SKEIN_ERR_ARG;
    if (in_pass || !collective || n_ranks == 1)
        return skein_port_parallel_for(n, fn, ctx);
    if (!pthread_equal(pthread_self(), main_thread))
        return SKEIN_ERR_PORT; /* a caller outside the pool's threads: MPI_THREAD_FUNNELED */
    for (a = 0; a < SKEIN_PORT_MAX_ROWS && out->row[a].base; a++) {
        if (out->row[a].bytes && n > (size_t)INT_MAX / out->row[a].bytes)
            return SKEIN_ERR_LIMIT; /* every rank sees the same n and bytes */
        row_bytes += out->row[a].bytes;
    }
    sc.fn = fn;
    sc.ctx = ctx;
    sc.first = share(n, my_rank);
    in_pass = 1;
    pool_run(share(n, my_rank + 1) - sc.first, shifted, &sc);
    in_pass = 0;
    skein_port_trace("mpi_gather", 1);
    for (i = 0; out->status && i < out->nstatus; i++)
        if (out->status[i] < st)
            st = out->status[i];
    if (agree(CALL_GATHER, n, row_bytes, pass_id(fn), &st, 0) != SKEIN_OK) {
        skein_port_trace("mpi_gather", 0); /* every region a profile opens is closed */
        return SKEIN_ERR_PORT;
    }
    if (st != SKEIN_OK)
        out->status[0] = st; /* some rank recorded it: every rank takes the same error path */
    for (a = 0; a < SKEIN_PORT_MAX_ROWS && out->row[a].base; a++) {
        const size_t bytes = out->row[a].bytes;
        MPI_Request rq;
        for (r = 0; r < n_ranks; r++) {
            displs[r] = (int)(share(n, r) * bytes);
            counts[r] = (int)(share(n, r + 1) * bytes) - displs[r];
        }
        if (MPI_Iallgatherv(MPI_IN_PLACE, 0, MPI_BYTE, out->row[a].base, counts, displs, MPI_BYTE,
                            MPI_COMM_WORLD, &rq) != MPI_SUCCESS ||
            wait_quietly(&rq) != SKEIN_OK) {
            skein_port_trace("mpi_gather", 0);
            return SKEIN_ERR_PORT;
        }
        skein_port_trace_work("mpi_gather", (double)(n - (share(n, my_rank + 1) - sc.first)) * (double)bytes);
    }
    skein_port_trace("mpi_gather", 0);
    return SKEIN_OK;
}

int skein_port_rank(void) { return my_rank; }
int skein_port_ranks(void) { return n_ranks; }

/* ---- process group and host collectives ------------------------------------------------------- */

/* An MPI failure on any rank ends the whole job with one clear line; the driver writes its
 * checkpoints atomically, so the last one survives. */
static void on_mpi_error(MPI_Comm *comm, int *code, ...)
{
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(*code, text, &len);
    fprintf(stderr, "skein: MPI error on rank %d of %d: %s; ending every rank (the last checkpoint is intact)\n",
            my_rank, n_ranks, text);
    MPI_Abort(*comm, 1);
}

skein_status skein_port_start(int *argc, char ***argv)
{
    int provided = 0;
    MPI_Errhandler eh;
    if (started)
        return SKEIN_OK;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        return SKEIN_ERR_PORT;
    started = 1;
    main_thread = pthread_self();
    MPI_Comm_rank(MPI_COMM_WORLD, &my_rank);
    MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
    if (MPI_Comm_create_errhandler(on_mpi_error, &eh) == MPI_SUCCESS)
        MPI_Comm_set_errhandler(MPI_COMM_WORLD, eh);
    if (provided < MPI_THREAD_FUNNELED)
        return SKEIN_ERR_PORT;
    if (n_ranks > SKEIN_MAX_RANKS) {
        n_ranks = 1;
        return SKEIN_ERR_LIMIT;
    }
    return SKEIN_OK;
}

void skein_port_stop(void)
{
    int done = 0;
    if (started && MPI_Finalized(&done) == MPI_SUCCESS && !done)
        MPI_Finalize();
    started = 0;
}

void skein_port_set_collective(int on) { collective = on != 0; }

skein_status skein_port_bcast(void *buf, size_t bytes)
{
    skein_status st = !buf || bytes > (size_t)INT_MAX ? SKEIN_ERR_ARG : SKEIN_OK;
    MPI_Request rq;
    if (n_ranks == 1)
        return SKEIN_OK;
    /* a bad argument on any rank fails the call on all of them */
    if (agree(CALL_BCAST, bytes, 1, 0, &st, 0) != SKEIN_OK)
        return SKEIN_ERR_PORT;
    if (st != SKEIN_OK)
        return st;
    if (MPI_Ibcast(buf, (int)bytes, MPI_BYTE, 0, MPI_COMM_WORLD, &rq) != MPI_SUCCESS)
        return SKEIN_ERR_PORT;
    return wait_quietly(&rq);
}

skein_status skein_port_max_int(int *v)
{
    skein_status st = SKEIN_OK;
    if (!v)
        return SKEIN_ERR_ARG;
    if (n_ranks == 1)
        return SKEIN_OK;
    return agree(CALL_MAX, 1, sizeof *v, 0, &st, v); /* the value rides in the check */
}
