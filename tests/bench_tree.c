/* make bench: treecode (skein_tree.h) against the direct sums in the same run, all cores.
 * Stokeslet, all nodes to all nodes, on fiber-like sets (rods of 32 nodes, length 1, in a
 * ball whose radius grows like N^(1/3): the sim's node density) at 25k, 64k, 96k and 320k
 * points at the default tolerance 1e-7. The direct sum is timed on an evenly spaced subset
 * of SUB targets and scaled by N / SUB (its cost is exactly linear in the targets); the
 * relative 2-norm error is measured on the same subset. Then the wall stresslet (sphere of
 * 6000 nodes onto 64k fiber nodes), direct on every target.
 * Times are process CPU seconds (clock(): all threads summed), which keeps the ratio honest
 * on a machine shared with other jobs; the wall-clock ratio is printed next to it. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>
#include "skein.h"
#include "skein_port.h"
#include "random_rods.h"

#define SUB 2048

static double now(void)
{
    return (double)skein_port_clock_ns() * 1e-9;
}

static double cpu(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

static unsigned long seed = 3;
static double urand(void)
{
    return rods_urand(&seed);
}

/* n/32 rods in a ball whose volume grows with n (64000 nodes in radius 5). */
static void rods(size_t n, double *x, double *y, double *z)
{
    rods_fill(&seed, n, 5.0 * cbrt((double)n / 64000.0), 0, x, y, z);
}

static double err_on_subset(size_t n, const double *u, const double *v, size_t stride)
{
    double e = 0, m = 0;
    size_t i;
    int c;
    for (i = 0; i < SUB; i++)
        for (c = 0; c < 3; c++) {
            double a = u[c * n + i * stride], b = v[c * SUB + i];
            e += (a - b) * (a - b);
            m += b * b;
        }
    return sqrt(e / m);
}

static int stokeslet_case(size_t n, const skein_tree_params *p, double *prev_cost, size_t *prev_n)
{
    double *x = malloc(9 * n * sizeof *x), *v = calloc(3 * SUB, sizeof *v);
    double *sub = malloc(3 * SUB * sizeof *sub);
    size_t bytes = skein_tree_bytes(n, n, p), i, stride = n / SUB;
    void *mem = malloc(bytes);
    double *y, *z, *f, *u, t0, c0, tt, td, wt, wd, e, nlogn;
    if (!x || !v || !sub || !mem) {
        printf("  %7zu  out of memory\n", n);
        free(x); free(v); free(sub); free(mem);
        return 1;
    }
    y = x + n; z = y + n; f = z + n; u = f + 3 * n;
    rods(n, x, y, z);
    for (i = 0; i < 3 * n; i++)
        f[i] = urand();
    memset(u, 0, 3 * n * sizeof *u);
    t0 = now();
    c0 = cpu();
    if (skein_tree_stokeslet_sum(p, mem, bytes, n, x, y, z, n, x, y, z, f, f + n, f + 2 * n, 1.0,
                                 u, u + n, u + 2 * n) != SKEIN_OK) {
        printf("  %7zu  tree sum failed\n", n);
        return 1;
    }
    tt = cpu() - c0;
    wt = now() - t0;
    for (i = 0; i < SUB; i++) {
        sub[i] = x[i * stride]; sub[SUB + i] = y[i * stride]; sub[2 * SUB + i] = z[i * stride];
    }
    t0 = now();
    c0 = cpu();
    skein_stokeslet_sum(SUB, sub, sub + SUB, sub + 2 * SUB, n, x, y, z, f, f + n, f + 2 * n, 1.0, v,
                        v + SUB, v + 2 * SUB);
    td = (cpu() - c0) * (double)n / SUB;
    wd = (now() - t0) * (double)n / SUB;
    e = err_on_subset(n, u, v, stride);
    nlogn = tt / ((double)n * log((double)n));
    printf("  %7zu %10.2f %10.2f %8.1fx %10.1e %12.2e %8.1fx %9.1f\n", n, td, tt, td / tt, e,
           nlogn, wd / wt, (double)bytes / 1048576.0);
    if (*prev_n)
        printf("  %7s growth %zu -> %zu: time x%.2f, N log N x%.2f, N^2 x%.2f\n", "", *prev_n, n,
               tt / *prev_cost,
               (double)n * log((double)n) / ((double)*prev_n * log((double)*prev_n)),
               ((double)n / (double)*prev_n) * ((double)n / (double)*prev_n));
    fflush(stdout);
    *prev_cost = tt;
    *prev_n = n;
    free(x); free(v); free(sub); free(mem);
    return 0;
}

static void stresslet_case(const skein_tree_params *p)
{
    static skein_wall_geom g;
    enum { NT = 64000 };
    double *t = malloc(15 * (size_t)NT * sizeof *t), *q = malloc(3 * SKEIN_MAX_WALL_NODES * sizeof *q);
    size_t bytes = skein_tree_bytes(NT, SKEIN_MAX_WALL_NODES, p), i;
    void *mem = malloc(bytes);
    int nr, na;
    double c0, tt, td, e = 0, m = 0;
    skein_status st;
    if (!t || !q || !mem || skein_wall_ring_grid(6000, &nr, &na) != SKEIN_OK ||
        skein_wall_geom_sphere(&g, 5.6, nr, na) != SKEIN_OK) {
        printf("  stresslet case skipped (memory or wall size of this build)\n");
        free(t); free(q); free(mem);
        return;
    }
    rods(NT, t, t + NT, t + 2 * NT);
    for (i = 0; i < 3 * g.n; i++)
        q[i] = urand();
    for (i = 0; i < 3 * (size_t)NT; i++)
        t[3 * NT + i] = urand(); /* subtracted density c */
    memset(t + 6 * NT, 0, 9 * (size_t)NT * sizeof *t);
    c0 = cpu();
    st = skein_tree_stresslet_sum(p, mem, bytes, NT, t, t + NT, t + 2 * NT, g.n, g.x, g.y, g.z, q,
                             q + g.n, q + 2 * g.n, g.nwx, g.nwy, g.nwz, t + 3 * NT, t + 4 * NT,
                             t + 5 * NT, t + 6 * NT, t + 7 * NT, t + 8 * NT);
    tt = cpu() - c0;
    if (st != SKEIN_OK) {
        printf("  stresslet tree sum failed: %s\n", skein_status_str(st));
        free(t); free(q); free(mem);
        return;
    }
    c0 = cpu();
    skein_stresslet_sum(NT, t, t + NT, t + 2 * NT, g.n, g.x, g.y, g.z, q, q + g.n, q + 2 * g.n,
                        g.nwx, g.nwy, g.nwz, t + 3 * NT, t + 4 * NT, t + 5 * NT, t + 9 * NT,
                        t + 10 * NT, t + 11 * NT);
    td = cpu() - c0;
    for (i = 0; i < 3 * (size_t)NT; i++) {
        double d = t[6 * NT + i] - t[9 * NT + i];
        e += d * d;
        m += t[9 * NT + i] * t[9 * NT + i];
    }
    printf("  stresslet, %zu wall nodes -> %d fiber nodes (with subtraction): direct %.2f cpu s, "
           "tree %.2f cpu s (%.1fx), error %.1e\n", g.n, NT, td, tt, td / tt, sqrt(e / m));
    free(t); free(q); free(mem);
}

/* With arguments N DEGREE THETA LEAF BATCH: that one Stokeslet case (parameter sweeps,
 * docs/data/tree_calibration.txt); without: the make bench table. */
int main(int argc, char **argv)
{
    static const size_t sizes[4] = {25600, 64000, 96000, 320000};
    skein_tree_params p;
    double prev = 0;
    size_t prev_n = 0;
    int k;
    skein_port_set_threads(0);
    skein_tree_params_from_tol(1e-7, &p);
    if (argc == 6) {
        size_t n = (size_t)atol(argv[1]);
        p.degree = atoi(argv[2]);
        p.theta = atof(argv[3]);
        p.leaf = atoi(argv[4]);
        p.batch = atoi(argv[5]);
        printf("degree %d theta %.2f leaf %d batch %d\n", p.degree, p.theta, p.leaf, p.batch);
        k = stokeslet_case(n, &p, &prev, &prev_n);
        skein_port_shutdown();
        return k;
    }
    printf("treecode vs direct, Stokeslet all-to-all, tol 1e-7 (degree %d, theta %.2f, leaf %d, "
           "batch %d), %d threads\n", p.degree, p.theta, p.leaf, p.batch, skein_port_threads());
    printf("  %7s %10s %10s %9s %10s %12s %9s %9s\n", "N", "direct cpu", "tree cpu", "speed-up",
           "rel err", "cpu/(N ln N)", "wall", "tree MB");
    for (k = 0; k < 4; k++)
        if (stokeslet_case(sizes[k], &p, &prev, &prev_n))
            break;
    stresslet_case(&p);
    skein_port_shutdown();
    return 0;
}
