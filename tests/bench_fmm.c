/* make bench: the FMM (skein_fmm.h) against the direct Stokeslet sum in the same run, all
 * cores. Fiber-like sets: rods of 32 nodes and length 1 in a ball (the treecode's benchmark,
 * bench_tree.c) and in a shell (rods clamped normally inside a sphere, tilted at random: the
 * solver's beds), all nodes onto all nodes. The direct sum is timed on SUB evenly spaced
 * targets and scaled by N / SUB; the relative 2-norm error is measured on those targets.
 * Times are process CPU seconds (all threads summed). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include "skein.h"
#include "skein_fmm.h"
#include "skein_port.h"
#include "random_rods.h"

#define SUB 2048

static double cpu(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

static double now(void)
{
    return (double)skein_port_clock_ns() * 1e-9;
}

static unsigned long seed = 3;
static int repeat = 1; /* FMM sums per case (the BENCH_FMM_REPEAT environment variable: profiles) */

/* n/32 rods clamped at radius R (64000 nodes: R = 5), pointing inward within 30 degrees of
 * the normal. */
static void shell_rods(size_t n, double *x, double *y, double *z)
{
    const double R = 5.0 * sqrt((double)n / 64000.0);
    size_t i, k;
    for (i = 0; i < n / 32; i++) {
        double a[3], t[3], m, d[3];
        do {
            a[0] = 2 * rods_urand(&seed); a[1] = 2 * rods_urand(&seed); a[2] = 2 * rods_urand(&seed);
            m = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        } while (m > 1 || m < 1e-3);
        for (k = 0; k < 3; k++)
            a[k] /= m;
        t[0] = rods_urand(&seed); t[1] = rods_urand(&seed); t[2] = rods_urand(&seed);
        for (k = 0; k < 3; k++)
            d[k] = -a[k] + 1.1 * t[k];
        m = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (k = 0; k < 32; k++) {
            x[32 * i + k] = 0.99 * R * a[0] + d[0] / m * (double)k / 31.0;
            y[32 * i + k] = 0.99 * R * a[1] + d[1] / m * (double)k / 31.0;
            z[32 * i + k] = 0.99 * R * a[2] + d[2] / m * (double)k / 31.0;
        }
    }
}

static int run_case(const char *shape, size_t n, const skein_fmm_ops *ops)
{
    double *x = malloc(9 * n * sizeof *x), *v = calloc(3 * SUB, sizeof *v);
    double *sub = malloc(3 * SUB * sizeof *sub), e = 0, m = 0, t0, td, tf, w0, wf;
    size_t bytes = skein_fmm_bytes(ops, n, n), i, stride = n / SUB;
    void *mem = malloc(bytes);
    double *y = x + n, *z = y + n, *f = z + n, *u = f + 3 * n;
    skein_status st = SKEIN_OK;
    int c;
    if (!x || !v || !sub || !mem)
        return 1;
    if (shape[0] == 's')
        shell_rods(n, x, y, z);
    else
        rods_fill(&seed, n, 5.0 * cbrt((double)n / 64000.0), 0, x, y, z);
    for (i = 0; i < 3 * n; i++)
        f[i] = rods_urand(&seed);
    memset(u, 0, 3 * n * sizeof *u);
    for (i = 0; i < SUB; i++) {
        sub[i] = x[i * stride];
        sub[SUB + i] = y[i * stride];
        sub[2 * SUB + i] = z[i * stride];
    }
    t0 = cpu();
    skein_stokeslet_sum(SUB, sub, sub + SUB, sub + 2 * SUB, n, x, y, z, f, f + n, f + 2 * n, 1.0,
                        v, v + SUB, v + 2 * SUB);
    td = (cpu() - t0) * (double)n / SUB;
    t0 = cpu();
    w0 = now();
    for (c = 0; c < repeat; c++) {
        memset(u, 0, 3 * n * sizeof *u);
        st = skein_fmm_stokeslet_sum(ops, mem, bytes, n, x, y, z, n, x, y, z, f, f + n,
                                     f + 2 * n, 1.0, u, u + n, u + 2 * n);
    }
    tf = (cpu() - t0) / repeat;
    wf = (now() - w0) / repeat;
    if (st != SKEIN_OK) {
        printf("fmm: %s\n", skein_status_str(st));
        return 1;
    }
    for (i = 0; i < SUB; i++)
        for (c = 0; c < 3; c++) {
            const double a = u[c * n + i * stride], b = v[c * SUB + i];
            e += (a - b) * (a - b);
            m += b * b;
        }
    printf("  %-6s %7zu %10.2f %10.3f %8.1fx %10.2e %8.3f %8.0f\n", shape, n, td, tf, td / tf,
           sqrt(e / m), wf, (double)bytes / 1e6);
    fflush(stdout);
    free(x); free(v); free(sub); free(mem);
    return 0;
}

/* Fibers -> wall nodes: N shell rod nodes onto NW points spread over the sphere of the rods'
 * bases (a golden-spiral lattice), the solver's second Stokeslet sum; direct on every target. */
static int wall_case(size_t n, size_t nw, const skein_fmm_ops *ops)
{
    double *x = malloc(6 * n * sizeof *x), *w = malloc(9 * nw * sizeof *w), e = 0, m = 0, t0, td,
           tf;
    const double R = 5.0 * sqrt((double)n / 64000.0);
    size_t bytes = skein_fmm_bytes(ops, nw, n), i;
    void *mem = malloc(bytes);
    double *y = x + n, *z = y + n, *f = z + n;
    double *wy = w + nw, *wz = wy + nw, *u = wz + nw, *v = u + 3 * nw;
    skein_status st;
    if (!x || !w || !mem)
        return 1;
    shell_rods(n, x, y, z);
    for (i = 0; i < 3 * n; i++)
        f[i] = rods_urand(&seed);
    for (i = 0; i < nw; i++) {
        const double c = 1.0 - (2.0 * (double)i + 1.0) / (double)nw, s = sqrt(1.0 - c * c);
        const double a = 2.399963229728653 * (double)i;
        w[i] = R * s * cos(a);
        wy[i] = R * s * sin(a);
        wz[i] = R * c;
    }
    memset(u, 0, 6 * nw * sizeof *u);
    t0 = cpu();
    skein_stokeslet_sum(nw, w, wy, wz, n, x, y, z, f, f + n, f + 2 * n, 1.0, v, v + nw, v + 2 * nw);
    td = cpu() - t0;
    t0 = cpu();
    st = skein_fmm_stokeslet_sum(ops, mem, bytes, nw, w, wy, wz, n, x, y, z, f, f + n, f + 2 * n,
                                 1.0, u, u + nw, u + 2 * nw);
    tf = cpu() - t0;
    if (st != SKEIN_OK)
        return 1;
    for (i = 0; i < 3 * nw; i++) {
        e += (u[i] - v[i]) * (u[i] - v[i]);
        m += v[i] * v[i];
    }
    printf("  fibers -> wall: %zu shell nodes onto %zu wall points: direct %.3f cpu s, fmm %.3f cpu s "
           "(%.1fx), error %.1e\n", n, nw, td, tf, td / tf, sqrt(e / m));
    free(x); free(w); free(mem);
    return 0;
}

/* Arguments: [TOL [ORDER IDTOL LEAF] [N SHAPE]] */
int main(int argc, char **argv)
{
    static const size_t sizes[4] = {25600, 64000, 96000, 320000};
    skein_fmm_params p;
    skein_fmm_ops ops;
    double tol = argc > 1 ? atof(argv[1]) : 1e-7, t0;
    void *om, *sc;
    int k;
    skein_port_set_threads(0);
    if (getenv("BENCH_FMM_REPEAT"))
        repeat = atoi(getenv("BENCH_FMM_REPEAT")) > 0 ? atoi(getenv("BENCH_FMM_REPEAT")) : 1;
    if (skein_fmm_params_from_tol(tol, &p) != SKEIN_OK)
        return 1;
    if (argc > 4) {
        p.order = atoi(argv[2]);
        p.id_tol = atof(argv[3]);
        p.leaf = atoi(argv[4]);
    }
    om = malloc(skein_fmm_ops_bytes(&p));
    sc = malloc(skein_fmm_ops_scratch_bytes(&p));
    t0 = cpu();
    if (!om || !sc || skein_fmm_ops_build(&p, om, skein_fmm_ops_bytes(&p), sc,
                                          skein_fmm_ops_scratch_bytes(&p), &ops) != SKEIN_OK) {
        printf("ops build failed\n");
        return 1;
    }
    free(sc);
    printf("FMM vs direct, Stokeslet all-to-all, tol %.0e: order %d, skeleton %d of %d nodes "
           "(id_tol %.0e, build %.2f cpu s), leaf %d, %d threads\n", tol, p.order, ops.k, ops.n3,
           p.id_tol, cpu() - t0, p.leaf, skein_port_threads());
    printf("  %-6s %7s %10s %10s %9s %10s %8s %8s\n", "shape", "N", "direct cpu", "fmm cpu",
           "speed-up", "rel err", "fmm wall", "fmm MB");
    if ((argc == 7 || argc == 4) && !strcmp(argv[argc - 1], "wall")) {
        wall_case((size_t)atol(argv[argc - 2]), 6050, &ops);
    } else if (argc == 7 || argc == 4) {
        run_case(argv[argc - 1], (size_t)atol(argv[argc - 2]), &ops);
    } else {
        for (k = 0; k < 4; k++)
            if (run_case("ball", sizes[k], &ops) || run_case("shell", sizes[k], &ops))
                break;
        wall_case(64000, 6050, &ops);
        wall_case(96000, 8000, &ops);
    }
    free(om);
    skein_port_shutdown();
    return 0;
}
