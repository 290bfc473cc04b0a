/* skein_port.h: the narrow platform layer. The core reaches threads only through this
 * header; it never reads a clock for results. Two implementations ship: port/posix
 * (pthreads pool, clock_gettime) and port/null (serial, no clock) for bare metal.
 *
 * Determinism contract: skein_port_parallel_for splits [0, n) into contiguous chunks and
 * runs fn once per chunk; callers must make each output element depend only on its own
 * index (never on the chunk bounds or the worker id), so results are bit-identical for any
 * thread count. The worker id (0 .. skein_port_threads()-1) may only select scratch. */
#ifndef SKEIN_PORT_H
#define SKEIN_PORT_H

#include <stddef.h>
#include <stdint.h>
#include "skein_status.h"

typedef void (*skein_port_range_fn)(void *ctx, size_t begin, size_t end, int worker);

/* Run fn over [0, n) in chunks on the port's workers; returns when all chunks are done.
 * Calls made from inside a running parallel_for run serially on the calling thread, with that
 * thread's worker index (0 on the thread that called the outermost pass). */
skein_status skein_port_parallel_for(size_t n, skein_port_range_fn fn, void *ctx);

/* ---- ranks (port/mpi): every rank runs the same replicated program ----------------------
 * The MPI port adds processes ("ranks") to the thread pool. All ranks hold the same state and
 * make the same calls in the same order; only a gathered pass is split between them: rank r
 * runs its contiguous share of [0, n) on its threads, then every output row the pass wrote is
 * exchanged (MPI_Allgatherv), so each rank ends with the whole output, bit-identical to the
 * serial pass (the determinism contract above makes row i depend on i alone). Nothing else is
 * communicated: inner products, GMRES and time-step control are computed redundantly and in
 * the same order everywhere, so results are bit-identical for any rank and thread count.
 * Collective or local is decided by the call alone (nested in a running pass or not, whichever
 * thread runs it), so every rank decides alike; every collective (gathered pass, bcast,
 * max_int) first checks that the ranks are at the same one (sequence number, kind, size,
 * pass) and ends the job with an "out of step" message if not, instead of hanging.
 * In posix and null, a gathered pass is parallel_for and there is one rank. */

/* Output of a gathered pass: row i of an array is the `bytes` bytes at base + i * bytes;
 * fn(ctx, b, e, .) writes rows b .. e-1 of every array listed and nothing else that a later
 * call reads. Up to SKEIN_PORT_MAX_ROWS arrays; unused entries have base == NULL.
 * status, when not NULL, points to nstatus per-worker status words the pass records errors
 * in: the ranks agree on them (if any rank recorded an error, status[0] holds the lowest such
 * code on every rank), so every rank takes the same error path. */
#define SKEIN_PORT_MAX_ROWS 4
typedef struct skein_port_rows {
    void *base;
    size_t bytes;
} skein_port_rows;
typedef struct skein_port_out {
    skein_port_rows row[SKEIN_PORT_MAX_ROWS];
    skein_status *status;
    int nstatus;
} skein_port_out;

/* A descriptor literal for a call site: SKEIN_PORT_OUT({ux, 8}, {uy, 8}, {uz, 8}); with the
 * pass's per-worker status array st (an array, not a pointer): SKEIN_PORT_OUT_ST(st, ...). */
#define SKEIN_PORT_OUT(...) (&(const skein_port_out){{__VA_ARGS__}, 0, 0})
#define SKEIN_PORT_OUT_ST(st, ...) \
    (&(const skein_port_out){{__VA_ARGS__}, (st), (int)(sizeof(st) / sizeof *(st))})

/* parallel_for over [0, n), split between the ranks and gathered as described above
 * (SKEIN_ERR_ARG for a NULL fn or out, SKEIN_ERR_LIMIT if one array's gathered bytes exceed
 * INT_MAX, SKEIN_ERR_PORT if the exchange fails). Called from inside a running parallel_for
 * or gathered pass, or while collectives are off, it is a plain local parallel_for (every
 * rank already runs the enclosing call in full), so nesting never communicates. */
skein_status skein_port_parallel_gather(size_t n, skein_port_range_fn fn, void *ctx,
                                        const skein_port_out *out);

/* This process's rank (0 .. ranks-1) and the number of ranks (0 and 1 in posix and null). */
int skein_port_rank(void);
int skein_port_ranks(void);

/* Host-side, never from the kernel: start the process group (MPI_Init_thread in port/mpi,
 * nothing elsewhere; SKEIN_ERR_PORT if MPI cannot start, SKEIN_ERR_LIMIT for more than
 * SKEIN_MAX_RANKS ranks) and end it (MPI_Finalize; idempotent). */
skein_status skein_port_start(int *argc, char ***argv);
void skein_port_stop(void);

/* Host-side: 0 makes gathered passes local on this rank (for rank-0-only work such as
 * output, which the other ranks do not run); 1 (the default) restores them. */
void skein_port_set_collective(int on);

/* Host-side collectives for the driver (no-ops with one rank): broadcast bytes from rank 0
 * to every rank; the largest value of v over the ranks. SKEIN_ERR_PORT on failure. */
skein_status skein_port_bcast(void *buf, size_t bytes);
skein_status skein_port_max_int(int *v);

/* Number of workers parallel_for uses now (>= 1). */
int skein_port_threads(void);

/* Host-side setup: use n workers (1 <= n <= SKEIN_MAX_THREADS; 0 = number of online
 * cores). SKEIN_ERR_UNSUPPORTED from the null port for n > 1, SKEIN_ERR_PORT if threads
 * cannot be started. Not to be called from inside parallel_for. */
skein_status skein_port_set_threads(int n);

/* Stop the workers (idempotent); parallel_for then runs serially until set_threads. */
void skein_port_shutdown(void);

/* Monotonic clock in nanoseconds, for profiling and progress only (0 in the null port).
 * Never feed it into a result. */
uint64_t skein_port_clock_ns(void);

/* Free-running cycle counter where the CPU has one, for profiling only (0 otherwise); its
 * rate is the counter's, not necessarily the core clock's:
 *   x86-64 (both ports): RDTSC, the invariant time-stamp counter (constant rate, about the
 *     nominal clock; unaffected by frequency scaling);
 *   aarch64 (both ports): CNTVCT_EL0, the generic timer's virtual count (fixed frequency,
 *     CNTFRQ_EL0, typically 1 to 100 MHz; readable from user space on Linux);
 *   Cortex-M3/M4/M7 (null port, bare metal): DWT_CYCCNT, true core cycles; the first call
 *     enables the counter (DEMCR.TRCENA, DWT_CTRL.CYCCNTENA) and later calls extend its 32
 *     bits to 64, so call it at least once per 2^32 cycles (8.9 s at 480 MHz).
 * Never feed it into a result. */
uint64_t skein_port_cycles(void);

/* Optional trace hook: called with phase 1 at the start and 0 at the end of a named region
 * (the core marks its expensive kernels), and with phase 2 inside a region to report work
 * done (`work`: Stokeslet/stresslet interactions, i.e. target x source pairs; 0 for phases 1
 * and 0). The hook is called only from the thread that installed it and never from inside
 * skein_port_parallel_for (regions a kernel marks while it runs nested in a parallel pass are
 * not reported; the caller marks the pass), so it sees a properly nested, single-threaded
 * sequence. NULL disables it (the default). `region` points to a string literal. */
typedef void (*skein_port_trace_fn)(void *user, const char *region, int phase, double work);
void skein_port_set_trace(skein_port_trace_fn fn, void *user);
void skein_port_trace(const char *region, int phase);
void skein_port_trace_work(const char *region, double work);

#endif
