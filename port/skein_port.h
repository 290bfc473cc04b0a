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
 * Calls made from inside a running parallel_for run serially on the calling thread. */
skein_status skein_port_parallel_for(size_t n, skein_port_range_fn fn, void *ctx);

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
