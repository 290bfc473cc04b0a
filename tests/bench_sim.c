/* Benchmark of the coupled solver (issue 5 targets): seconds per step, GMRES iterations and
 * peak memory for 50 / 200 / 400 / 800 / 2000 fibers x 32 nodes in a sphere with ~2000 wall
 * nodes, fully implicit (GMRES tolerance 1e-8) and lagged, on all cores. Reference-code
 * figures on this machine (issue text): 0.75 / 1.95 / 5 / 22 s per step for 50-800 fibers,
 * 9 -> 24 GMRES iterations, 576 MB for the dense wall operator at 2000 nodes.
 * usage: bench_sim [max_fibers] [steps] [threads] */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <sys/resource.h>
#include "skein.h"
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
    if (skein_surface_ellipsoid(&surf, R, R, R) != SKEIN_OK ||
        skein_anchor_fibonacci(&surf, (size_t)n, 0.0, &anchors, &awork) != SKEIN_OK)
        return -1;
    for (i = 0; i < n; i++) {
        an[3 * i] = anchors.x[i];
        an[3 * i + 1] = anchors.y[i];
        an[3 * i + 2] = anchors.z[i];
        dr[3 * i] = anchors.nx[i];
        dr[3 * i + 1] = anchors.ny[i];
        dr[3 * i + 2] = anchors.nz[i];
    }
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
    skein_port_shutdown();
    return 0;
}
