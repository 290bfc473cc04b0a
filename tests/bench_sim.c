/* Benchmark of the coupled solver (issue 5 targets): seconds per step, GMRES iterations and
 * peak memory for 50 / 200 / 400 / 800 / 2000 fibers x 32 nodes in a sphere with ~2000 wall
 * nodes, fully implicit (GMRES tolerance 1e-8) and lagged, on all cores. Reference code with
 * its AVX-512 kernels on this machine kind (issue 14): 0.40 / 0.90 / 5.1 / 26 s per step at
 * 50 / 200 / 800 / 2000 fibers, 576 MB for the dense wall operator at 2000 nodes.
 * The table uses direct sums throughout; then [run] summation = fast against direct (issue 14):
 * 2000 fibers x 32 nodes with 6000 wall nodes, fully implicit, same steps, seconds per step
 * and how far the two trajectories drift apart (fiber nodes, tips).
 * Times: wall seconds per step and process CPU seconds per step (all threads; the ratio that
 * stays honest on a shared machine).
 * usage: bench_sim [max_fibers] [steps] [threads] [fast-case fibers (0: skip; negative: the
 * fast run alone, for sizes where the direct step would take too long, in a sphere grown to
 * keep the areal density of 2000 fibers at R = 5)] [summation_tol] */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <sys/resource.h>
#include "skein.h"
#include "anchor_arrays.h"
#include "skein_sim.h"
#include "skein_anchor.h"
#include "skein_port.h"

static skein_sim sim;
static skein_sim_work work;
static skein_wall_geom geom;
static skein_wall_solver wsolver;
static skein_wall_work wwork;
static skein_anchor_work awork;
static skein_anchors anchors;
static double an[3 * SKEIN_MAX_FIBERS], dr[3 * SKEIN_MAX_FIBERS];

static double now(void) { return (double)skein_port_clock_ns() * 1e-9; }

static double peak_mb(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return (double)u.ru_maxrss / 1024.0;
}

static int summation = SKEIN_SUM_DIRECT;
static double summation_tol = 1e-7;

/* Process CPU seconds, all threads (the machine is shared: wall seconds swing with the load). */
static double cpu_s(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return (double)u.ru_utime.tv_sec + 1e-6 * (double)u.ru_utime.tv_usec +
           (double)u.ru_stime.tv_sec + 1e-6 * (double)u.ru_stime.tv_usec;
}

static int setup(int n, int hydro, double R)
{
    skein_sim_params p;
    skein_sim_def def;
    skein_surface surf;
    int i;
    skein_sim_params_default(&p);
    p.fiber.nodes = 32 <= SKEIN_FIBER_NODES ? 32 : SKEIN_FIBER_NODES;
    p.fiber.motor_force = 0.05;   /* reference set: sigma L^3 / E = 20 */
    p.hydro = hydro;
    p.gmres_tol = 1e-8;
    p.stepper.adaptive = 0;
    p.stepper.length_tol = 1e-2;
    p.summation = summation;
    p.summation_tol = summation_tol;
    if (skein_surface_ellipsoid(&surf, R, R, R) != SKEIN_OK ||
        skein_anchor_fibonacci(&surf, (size_t)n, 0.0, &anchors, &awork) != SKEIN_OK)
        return -1;
    anchor_arrays(&anchors, (size_t)n, an, dr);
    skein_sim_def_default(&def);
    def.params = p;
    def.count = n;
    def.anchors = an;
    def.dirs = dr;
    def.wall = &geom;
    def.wsolver = &wsolver;
    if (skein_sim_init(&sim, &work, &def) != SKEIN_OK)
        return -1;
    for (i = 0; i < n; i++) {
        double e[3] = {cos(1.3 * i), sin(1.3 * i), cos(0.7 * i)};
        skein_fiber_add_mode(&sim.set.fiber[i], &sim.set.disc, 1, 0.01, e);
    }
    return skein_sim_refresh_flow(&sim, &work) == SKEIN_OK ? 0 : -1;
}

/* Every fiber node of the sim into x (3 per node), for comparing trajectories. */
static size_t all_nodes(double *x)
{
    int i;
    size_t n = (size_t)sim.set.disc.n;
    for (i = 0; i < sim.set.count; i++)
        skein_fiber_nodes(&sim.set.disc, &sim.set.fiber[i], x + 3 * n * (size_t)i);
    return 3 * n * (size_t)sim.set.count;
}

/* Seconds per step (wall); *cpu: CPU seconds per step. */
static double run_steps(int steps, double *iters, double *cpu)
{
    double t0 = now(), c0 = cpu_s();
    int s;
    *iters = 0;
    for (s = 0; s < steps; s++) {
        if (skein_sim_step(&sim, &work, 1e9, 0) != SKEIN_OK)
            return -1;
        *iters += sim.gmres_iters;
    }
    *iters /= steps;
    *cpu = (cpu_s() - c0) / steps;
    return (now() - t0) / steps;
}

/* Elastic energy and the largest node speed over the run (displacement / elapsed time). */
static void summary(const double *x0, const double *x1, size_t m, double elapsed, double *energy,
                    double *vmax)
{
    size_t k;
    *energy = skein_analysis_energy_spectral(&sim.set.disc, sim.set.fiber, (size_t)sim.set.count,
                                             sim.set.params.bending_rigidity);
    *vmax = 0.0;
    for (k = 0; k + 2 < m; k += 3) {
        double dx = x1[k] - x0[k], dy = x1[k + 1] - x0[k + 1], dz = x1[k + 2] - x0[k + 2];
        *vmax = fmax(*vmax, sqrt(dx * dx + dy * dy + dz * dz) / elapsed);
    }
}

/* One implicit run of `steps` steps with the given summation; nodes at the end into x. */
static int timed_run(int mode, double tol, int n, int steps, double R, double *x0, double *x,
                     double *wall, double *cpu, double *iters, double *energy, double *vmax)
{
    size_t m;
    double t0;
    summation = mode;
    summation_tol = tol;
    if (setup(n, SKEIN_HYDRO_IMPLICIT, R) != 0)
        return -1;
    m = all_nodes(x0);
    t0 = sim.set.t;
    *wall = run_steps(steps, iters, cpu);
    all_nodes(x);
    summary(x0, x, m, sim.set.t - t0, energy, vmax);
    summation = SKEIN_SUM_DIRECT;
    summation_tol = 1e-7;
    return 0;
}

static void fast_vs_direct(int n, long wall_nodes, int steps, double R, double tol)
{
    static double x0[3 * SKEIN_SIM_SOURCES], xd[3 * SKEIN_SIM_SOURCES], xf[3 * SKEIN_SIM_SOURCES];
    double td, tf, cd, cf, id, itf, ed, ef, vd, vf, dmax = 0, moved = 0;
    size_t k, m;
    int nr, na;
    int fast_only = n < 0;
    if (fast_only)
        n = -n;
    if (n == 0)
        return;
    if (n > SKEIN_MAX_FIBERS || skein_wall_ring_grid(wall_nodes, &nr, &na) != SKEIN_OK ||
        skein_wall_geom_sphere(&geom, 1.04 * R, nr, na) != SKEIN_OK ||
        skein_wall_setup(&wsolver, &geom, SKEIN_WALL_AUTO, 0, &wwork) != SKEIN_OK) {
        printf("fast vs direct: %d fibers / %ld wall nodes do not fit this build\n", n, wall_nodes);
        return;
    }
    printf("\n[run] summation = fast (summation_tol %.0e)%s: %d fibers x 32, sphere R = %.2f, wall "
           "%d nodes, implicit, %d steps each\n", tol, fast_only ? "" : " vs direct", n, R,
           (int)geom.n, steps);
    fflush(stdout);
    if (fast_only) {
        if (timed_run(SKEIN_SUM_FAST, tol, n, steps, R, x0, xf, &tf, &cf, &itf, &ef, &vf) != 0) {
            printf("  setup failed\n");
            return;
        }
        printf("  fast only: %.2f s/step, %.2f CPU s/step (%.1f GMRES); peak %.0f MB\n", tf, cf,
               itf, peak_mb());
        return;
    }
    if (timed_run(SKEIN_SUM_DIRECT, 1e-7, n, steps, R, x0, xd, &td, &cd, &id, &ed, &vd) != 0 ||
        timed_run(SKEIN_SUM_FAST, tol, n, steps, R, x0, xf, &tf, &cf, &itf, &ef, &vf) != 0) {
        printf("  setup failed\n");
        return;
    }
    m = all_nodes(xf);
    for (k = 0; k < m; k++) {
        moved = fmax(moved, fabs(xd[k] - x0[k]));
        dmax = fmax(dmax, fabs(xd[k] - xf[k]));
    }
    printf("  direct %.2f s/step, %.2f CPU s/step (%.1f GMRES); fast %.2f s/step, %.2f CPU s/step "
           "(%.1f GMRES): %.2fx in CPU time (%.2fx wall); peak %.0f MB\n",
           td, cd, id, tf, cf, itf, cd / cf, td / tf, peak_mb());
    printf("  max node displacement over the run %.3e; max |fast - direct| node position %.3e "
           "(relative %.2e)\n", moved, dmax, dmax / moved);
    printf("  energy direct %.12e fast %.12e (relative %.2e); max speed direct %.10e fast %.10e "
           "(relative %.2e); target: >= 5x and agreement to 1e-6\n",
           ed, ef, fabs(ef - ed) / fabs(ed), vd, vf, fabs(vf - vd) / vd);
}

int main(int argc, char **argv)
{
    int counts[] = {50, 200, 400, 800, 2000}, k, steps = argc > 2 ? atoi(argv[2]) : 2;
    int maxn = argc > 1 ? atoi(argv[1]) : 2000, nr, na;
    double R = 5.0;
    skein_port_set_threads(argc > 3 ? atoi(argv[3]) : 0);
    if (skein_wall_ring_grid(2000, &nr, &na) != SKEIN_OK ||
        skein_wall_geom_sphere(&geom, 1.04 * R, nr, na) != SKEIN_OK ||
        skein_wall_setup(&wsolver, &geom, SKEIN_WALL_AUTO, 0, &wwork) != SKEIN_OK) {
        fprintf(stderr, "bench_sim: wall setup failed\n");
        return 1;
    }
    printf("coupled solver: sphere R = %g (wall %d nodes), 32 nodes/fiber, dt = 0.01, %d threads, %d steps each\n",
           R, (int)geom.n, skein_port_threads(), steps);
    printf("%8s %14s %8s %14s %12s %12s\n", "fibers", "implicit s/st", "GMRES", "lagged s/st", "ratio", "peak MB");
    for (k = 0; k < 5; k++) {
        int n = counts[k], s;
        double t0, ti, tl, iters = 0;
        if (n > maxn || n > SKEIN_MAX_FIBERS)
            break;
        if (setup(n, SKEIN_HYDRO_IMPLICIT, R) != 0) {
            printf("%8d  setup failed\n", n);
            continue;
        }
        t0 = now();
        for (s = 0; s < steps; s++) {
            if (skein_sim_step(&sim, &work, 1e9, 0) != SKEIN_OK) {
                printf("%8d  implicit step failed\n", n);
                break;
            }
            iters += sim.gmres_iters;
        }
        ti = (now() - t0) / steps;
        setup(n, SKEIN_HYDRO_LAGGED, R);
        t0 = now();
        for (s = 0; s < steps; s++)
            skein_sim_step(&sim, &work, 1e9, 0);
        tl = (now() - t0) / steps;
        printf("%8d %14.3f %8.1f %14.3f %12.2f %12.0f\n", n, ti, iters / steps, tl, ti / tl, peak_mb());
        fflush(stdout);
    }
    printf("wall factor storage: %.1f MB (no precompute file)\n",
           skein_wall_factor_bytes(&geom, wsolver.method) / 1048576.0);
    {
        /* fast alone (negative count): the sphere and wall grown with the fibers so that the
           areal density stays that of 2000 fibers at R = 5 with 6000 wall nodes */
        int nf = argc > 4 ? atoi(argv[4]) : 2000;
        double scale = nf < 0 ? -nf / 2000.0 : 1.0, wn = 6000.0 * scale;
        if (wn > SKEIN_MAX_WALL_NODES)
            wn = SKEIN_MAX_WALL_NODES;
        fast_vs_direct(nf, (long)wn, steps, R * sqrt(scale), argc > 5 ? atof(argv[5]) : 1e-7);
    }
    skein_port_shutdown();
    return 0;
}
