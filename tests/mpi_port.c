/* The MPI port's collective/local decision under mpirun (tests/cli_mpi.sh; built with
 * make PORT=mpi, any rank and thread count).
 *   mpi_port nested ROUNDS THREADS: ROUNDS rounds of top-level gathered passes and
 *     parallel_fors whose rows run gathered passes nested inside them, from the main thread's
 *     chunk and from pool workers alike (the pattern of the fiber-fiber pass), each output
 *     checked against its closed form; the nested calls must stay local on every rank. The
 *     first MPI port decided this by thread identity and a racy depth counter and, at 2
 *     ranks x 4 threads, lost the count within a few hundred rounds (its ranks' collectives
 *     then mismatched: MPI_ERR_TRUNCATE or a hang). Exit 0 and "nested OK".
 *   mpi_port mismatch: rank 1 broadcasts where the others run a gathered pass of n rows (a
 *     program whose ranks diverged); the port's check must end the job with "out of step"
 *     (exit != 0) instead of hanging in two different collectives. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein_port.h"

#define ROWS 24  /* rows of the top-level passes (fibers) */
#define INNER 16 /* rows of the nested passes (a fiber's nodes) */
#define MAX_WORKERS 64

typedef struct outer_ctx {
    double *out;                            /* ROWS */
    double inner[MAX_WORKERS][INNER];       /* per-worker output of the nested passes */
    skein_status st[MAX_WORKERS];
    int round;
} outer_ctx;

typedef struct inner_ctx {
    double *v;
    int row, round;
} inner_ctx;

static double value(int round, int row, int j) { return (double)(round % 7) + 100.0 * row + (double)j; }

static void inner_range(void *c, size_t b, size_t e, int worker)
{
    inner_ctx *x = c;
    size_t j;
    (void)worker;
    for (j = b; j < e; j++)
        x->v[j] = value(x->round, x->row, (int)j);
}

/* Row i: the sum of a nested gathered pass over INNER values, done twice (the fiber-fiber pass
 * makes two nested sums a fiber). */
static void outer_range(void *c, size_t b, size_t e, int worker)
{
    outer_ctx *o = c;
    size_t i;
    int k, j;
    for (i = b; i < e; i++) {
        double s = 0;
        for (k = 0; k < 2; k++) {
            inner_ctx x;
            skein_status st;
            x.v = o->inner[worker];
            x.row = (int)i;
            x.round = o->round + k;
            st = skein_port_parallel_gather(INNER, inner_range, &x, SKEIN_PORT_OUT({x.v, sizeof *x.v}));
            if (st != SKEIN_OK && o->st[worker] == SKEIN_OK)
                o->st[worker] = st;
            for (j = 0; j < INNER; j++)
                s += x.v[j];
        }
        o->out[i] = s;
    }
}

static double expect(int round, int row)
{
    double s = 0;
    int k, j;
    for (k = 0; k < 2; k++)
        for (j = 0; j < INNER; j++)
            s += value(round + k, row, j);
    return s;
}

static int check_rows(const outer_ctx *o, const char *what)
{
    int i, w;
    for (w = 0; w < MAX_WORKERS; w++)
        if (o->st[w] != SKEIN_OK) {
            fprintf(stderr, "mpi_port: %s round %d: a nested pass failed: %s\n", what, o->round, skein_status_str(o->st[w]));
            return 1;
        }
    for (i = 0; i < ROWS; i++)
        if (o->out[i] != expect(o->round, i)) {
            fprintf(stderr, "mpi_port: rank %d, %s round %d, row %d: %.17g, expected %.17g\n", skein_port_rank(), what,
                    o->round, i, o->out[i], expect(o->round, i));
            return 1;
        }
    return 0;
}

static int nested(int rounds)
{
    static outer_ctx o;
    static double out[ROWS];
    int r;
    o.out = out;
    for (r = 0; r < rounds; r++) {
        memset(o.st, 0, sizeof o.st);
        memset(out, 0, sizeof out);
        o.round = r;
        /* gathered at the top level: split between the ranks, nested passes local */
        if (skein_port_parallel_gather(ROWS, outer_range, &o, SKEIN_PORT_OUT_ST(o.st, {out, sizeof *out})) != SKEIN_OK ||
            check_rows(&o, "gathered"))
            return 1;
        /* a local top-level pass: every rank runs every row, nested passes local */
        memset(out, 0, sizeof out);
        if (skein_port_parallel_for(ROWS, outer_range, &o) != SKEIN_OK || check_rows(&o, "parallel_for"))
            return 1;
    }
    return 0;
}

static int mismatch(void)
{
    static outer_ctx o;
    static double out[ROWS];
    int v = 7;
    o.out = out;
    if (skein_port_rank() == 1)
        skein_port_bcast(&v, sizeof v);
    else
        skein_port_parallel_gather(ROWS, outer_range, &o, SKEIN_PORT_OUT({out, sizeof *out}));
    fprintf(stderr, "mpi_port: rank %d: the mismatched collectives returned\n", skein_port_rank());
    return 1;
}

int main(int argc, char **argv)
{
    int rc = 2, threads = argc > 3 ? atoi(argv[3]) : 1;
    if (skein_port_start(&argc, &argv) != SKEIN_OK) {
        fprintf(stderr, "mpi_port: MPI did not start\n");
        return 2;
    }
    if (threads < 1 || threads > MAX_WORKERS || skein_port_set_threads(threads) != SKEIN_OK) {
        fprintf(stderr, "mpi_port: cannot run %d threads\n", threads);
    } else if (argc > 2 && strcmp(argv[1], "nested") == 0) {
        rc = nested(atoi(argv[2]));
        if (rc == 0 && skein_port_rank() == 0)
            printf("mpi_port: nested OK (%s rounds, %d ranks x %d threads)\n", argv[2], skein_port_ranks(), threads);
    } else if (argc > 1 && strcmp(argv[1], "mismatch") == 0) {
        rc = mismatch();
    } else {
        fprintf(stderr, "usage: mpi_port nested ROUNDS THREADS | mismatch\n");
    }
    skein_port_shutdown();
    skein_port_stop();
    return rc;
}
