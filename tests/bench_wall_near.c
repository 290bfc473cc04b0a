/* Near-wall accuracy and cost of the wall's response to a bed of fibers (issue 13).
 * Demo geometry (docs/examples/demo.ini): sphere R = 3, wall at 1.04 R with 1200 nodes,
 * 400 straight fibers x 16 nodes of length 1 clamped at R along the inward normal
 * (Fibonacci anchors), a fixed pseudo-random weighted force at every node. The wall's
 * velocity at every fiber node is computed by the plain path (wall data, solve, wall-grid
 * sum) and by the near-wall path (skein_wall_stokeslet_response, fine-grid sum, Blake
 * images), and compared with the near-wall path on a 6272-node wall (reference; the sphere
 * image tests of test_wall_near put that path within 2e-4 of the exact image).
 * Then the cost of both paths for 800 fibers x 32 nodes in R = 5 (2000 wall nodes, the
 * coupled-solver benchmark's geometry) next to one fiber-fiber Stokeslet sum, the part of a
 * GMRES iteration that does not change.
 * usage: bench_wall_near [threads [0..2: accuracy on that grid only | 3: cost only |
 *                                 4: cost without the coupled steps | 5: one near-wall step]] */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <time.h>
#include "skein.h"
#include "anchor_arrays.h"
#include "skein_anchor.h"
#include "skein_port.h"
#include "skein_sim.h"

#define NMAX (800 * 32)

static skein_wall_geom geom;
static skein_wall_solver solver;
static skein_wall_work work;
static skein_wall_fine fine;
static skein_anchor_work awork;
static skein_anchors anchors;
static skein_wall_image img[NMAX];
static double sx[NMAX], sy[NMAX], sz[NMAX], fx[NMAX], fy[NMAX], fz[NMAX];
static double ux[NMAX], uy[NMAX], uz[NMAX], rx[NMAX], ry[NMAX], rz[NMAX];
static double vx[NMAX], vy[NMAX], vz[NMAX];
static double wx[NMAX], wy[NMAX], wz[NMAX], cx_[NMAX], cy_[NMAX], cz_[NMAX];
static skein_wall_fiber_proxies proxies;
static int bed_nf, bed_nn; /* the last bed() */
static double qx[SKEIN_MAX_WALL_NODES], qy[SKEIN_MAX_WALL_NODES], qz[SKEIN_MAX_WALL_NODES];

static skein_sim sim;
static skein_sim_work swork;
static skein_sim_near snear;
static double an[3 * 800], dr[3 * 800];

/* CPU seconds of the process (all threads): the machine is shared, so wall-clock ratios
 * between the paths mean little; run with 1 thread for per-path work. */
static double now(void) { return (double)clock() / CLOCKS_PER_SEC; }

/* Fibers: nodes at Chebyshev-Lobatto arclengths (clustered at both ends, like the fiber
 * discretisation), forces = weight x (pseudo-random unit vector). */
static int bed(double R, int nf, int nn)
{
    skein_surface surf;
    unsigned long s = 12345;
    int i, j, k = 0;
    bed_nf = nf;
    bed_nn = nn;
    if (skein_surface_ellipsoid(&surf, R, R, R) != SKEIN_OK ||
        skein_anchor_fibonacci(&surf, (size_t)nf, 0.0, &anchors, &awork) != SKEIN_OK)
        return -1;
    for (i = 0; i < nf; i++)
        for (j = 0; j < nn; j++, k++) {
            double arc = 0.5 * (1.0 - cos(3.14159265358979 * j / (nn - 1))), d[3], dn;
            int a;
            sx[k] = anchors.x[i] + arc * anchors.nx[i];
            sy[k] = anchors.y[i] + arc * anchors.ny[i];
            sz[k] = anchors.z[i] + arc * anchors.nz[i];
            for (a = 0; a < 3; a++) {
                s = s * 6364136223846793005UL + 1442695040888963407UL;
                d[a] = (double)(s >> 11) / 9007199254740992.0 - 0.5;
            }
            dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            fx[k] = d[0] / dn / nn;
            fy[k] = d[1] / dn / nn;
            fz[k] = d[2] / dn / nn;
        }
    return 0;
}

static int wall(double Rw, long nodes)
{
    int nr, na;
    return skein_wall_ring_grid(nodes, &nr, &na) != SKEIN_OK ||
           skein_wall_geom_sphere(&geom, Rw, nr, na) != SKEIN_OK ||
           skein_wall_setup(&solver, &geom, SKEIN_WALL_AUTO, NULL, &work) != SKEIN_OK ||
           skein_wall_fine_setup(&geom, &fine) != SKEIN_OK;
}

static void zero(size_t n, double *a, double *b, double *c)
{
    size_t i;
    for (i = 0; i < n; i++)
        a[i] = b[i] = c[i] = 0.0;
}

/* Plain: wall data of the Stokeslets, solve, wall-grid sum at the fiber nodes. */
static skein_status plain(size_t N, double *ox, double *oy, double *oz)
{
    skein_status st;
    zero(geom.n, qx, qy, qz);
    zero(N, ox, oy, oz);
    st = skein_stokeslet_sum(geom.n, geom.x, geom.y, geom.z, N, sx, sy, sz, fx, fy, fz, 1.0,
                             qx, qy, qz);
    if (st == SKEIN_OK)
        st = skein_wall_solve(&solver, qx, qy, qz, qx, qy, qz, &work);
    if (st == SKEIN_OK)
        st = skein_wall_velocity(&geom, qx, qy, qz, N, sx, sy, sz, ox, oy, oz);
    return st;
}

/* seconds of the last near(): response (images, proxies, wall data, solve, fine density),
 * fine sums, images (every image at every node), the same images clustered by fiber (the
 * sim's sum; near() returns that one when every node is imaged); and the largest difference
 * of the clustered image sum from the full one over max |full| */
static double t_resp, t_sum, t_img, t_imgf, e_imgf;
static size_t n_img; /* images of the last near() */

static skein_status near(size_t N, double *ox, double *oy, double *oz)
{
    size_t ni, k;
    double tn[64], t0;
    int j;
    skein_status st;
    /* the fibers of bed(), Lobatto nodes: the sim's path (images at the wall nodes and at the
       fiber nodes through the fiber proxies when every node is imaged) */
    for (j = 0; j < bed_nn; j++)
        tn[j] = -cos(3.14159265358979 * j / (bed_nn - 1));
    t0 = now();
    st = skein_wall_stokeslet_response_fibers(&solver, &fine, &work, (size_t)bed_nf, bed_nn, tn,
                                              sx, sy, sz, fx, fy, fz, 1.0, NULL, NULL, NULL, qx,
                                              qy, qz, img, &ni, &proxies);
    t_resp = now() - t0;
    n_img = ni;
    zero(N, ox, oy, oz);
    t0 = now();
    if (st == SKEIN_OK)
        st = skein_wall_velocity_near_images(&geom, &fine, ni, img, 1.0, qx, qy, qz, N, sx, sy,
                                             sz, ox, oy, oz);
    t_sum = now() - t0;
    t0 = now();
    zero(N, wx, wy, wz);
    if (st == SKEIN_OK)
        st = skein_wall_image_velocity(ni, img, 1.0, N, sx, sy, sz, wx, wy, wz);
    t_img = now() - t0;
    e_imgf = -1.0;
    if (st == SKEIN_OK && proxies.nfib == (size_t)bed_nf) { /* clustered */
        double m = 0.0, e = 0.0;
        zero(N, cx_, cy_, cz_);
        t0 = now();
        st = skein_wall_image_velocity_proxied(&proxies, ni, img, cx_, cy_, cz_);
        t_imgf = now() - t0;
        for (k = 0; k < N; k++) {
            double dx = cx_[k] - wx[k], dy = cy_[k] - wy[k], dz = cz_[k] - wz[k];
            m = fmax(m, sqrt(wx[k] * wx[k] + wy[k] * wy[k] + wz[k] * wz[k]));
            e = fmax(e, sqrt(dx * dx + dy * dy + dz * dz));
        }
        e_imgf = e / m;
    }
    for (k = 0; k < N; k++) {
        ox[k] += e_imgf >= 0.0 ? cx_[k] : wx[k];
        oy[k] += e_imgf >= 0.0 ? cy_[k] : wy[k];
        oz[k] += e_imgf >= 0.0 ? cz_[k] : wz[k];
    }
    return st;
}

/* max over nodes of |a - ref| / max |ref|, and the same at the fiber bases only */
static void errors(size_t N, int nn, const double *ax, const double *ay, const double *az,
                   double *all, double *base)
{
    double m = 0.0, e = 0.0, eb = 0.0;
    size_t k;
    for (k = 0; k < N; k++)
        m = fmax(m, sqrt(rx[k] * rx[k] + ry[k] * ry[k] + rz[k] * rz[k]));
    for (k = 0; k < N; k++) {
        double d = sqrt((ax[k] - rx[k]) * (ax[k] - rx[k]) + (ay[k] - ry[k]) * (ay[k] - ry[k]) +
                        (az[k] - rz[k]) * (az[k] - rz[k]));
        e = fmax(e, d);
        if (k % (size_t)nn == 0)
            eb = fmax(eb, d);
    }
    *all = e / m;
    *base = eb / m;
}

/* CPU seconds of one implicit coupled step (GMRES tolerance 1e-8, fixed dt, direct sums) of
 * 800 fibers x 32 nodes in the sphere of the cost section (anchors of bed()), plain or
 * near-wall, after one warm-up step; the GMRES iterations of that step in *iters. */
static double coupled_step(int near_wall, int *iters)
{
    skein_sim_def def;
    double t0;
    int i;
    skein_sim_def_default(&def);
    def.params.fiber.nodes = 32;
    def.params.fiber.motor_force = 0.05;
    def.params.gmres_tol = 1e-8;
    def.params.stepper.adaptive = 0;
    def.params.time_tol = 0.0;
    def.params.summation = SKEIN_SUM_DIRECT;
    def.count = 800;
    anchor_arrays(&anchors, (size_t)800, an, dr);
    def.anchors = an;
    def.dirs = dr;
    def.wall = &geom;
    def.wsolver = &solver;
    if (skein_sim_init(&sim, &swork, &def) != SKEIN_OK)
        return -1.0;
    for (i = 0; i < 800; i++) {
        double e[3] = {cos(1.3 * i), sin(1.3 * i), cos(0.7 * i)};
        skein_fiber_add_mode(&sim.set.fiber[i], &sim.set.disc, 1, 0.01, e);
    }
    if ((near_wall ? skein_sim_set_near_wall(&sim, &swork, &snear)
                   : skein_sim_refresh_flow(&sim, &swork)) != SKEIN_OK ||
        skein_sim_step(&sim, &swork, 1e9, 0) != SKEIN_OK)
        return -1.0;
    t0 = now();
    if (skein_sim_step(&sim, &swork, 1e9, 0) != SKEIN_OK)
        return -1.0;
    *iters = sim.gmres_iters;
    return now() - t0;
}

int main(int argc, char **argv)
{
    const double R = 3.0;
    const int nf = 400, nn = 16;
    const size_t N = (size_t)nf * nn;
    double e_plain, b_plain, e_near, b_near, t0, tp, tn, tff;
    int only = argc > 2 ? atoi(argv[2]) : -1; /* 0..2: accuracy on that grid only; 3: cost only */
    skein_port_set_threads(argc > 1 ? atoi(argv[1]) : 0);
    if (only >= 3)
        goto cost;
    if (bed(R, nf, nn) != 0 || wall(1.04 * R, 6272) != 0 || near(N, rx, ry, rz) != SKEIN_OK) {
        fprintf(stderr, "bench_wall_near: reference failed\n");
        return 1;
    }
    printf("wall response at the fiber nodes of the demo (R = 3, 400 x 16 nodes, wall 1.04 R), "
           "against the near-wall path on a 6272-node wall (%d threads)\n",
           skein_port_threads());
    printf("%8s %8s %10s %14s %14s %14s %14s\n", "nodes", "h", "gap / h", "plain all", "plain base",
           "near all", "near base");
    {
        static const long grids[3] = {600, 1200, 2400};
        int g;
        for (g = 0; g < 3; g++) {
            if (only >= 0 && g != only)
                continue;
            if (wall(1.04 * R, grids[g]) != 0 || plain(N, ux, uy, uz) != SKEIN_OK ||
                near(N, vx, vy, vz) != SKEIN_OK) {
                fprintf(stderr, "bench_wall_near: %ld-node wall failed\n", grids[g]);
                return 1;
            }
            errors(N, nn, ux, uy, uz, &e_plain, &b_plain);
            errors(N, nn, vx, vy, vz, &e_near, &b_near);
            printf("%8zu %8.3f %10.2f %14.2e %14.2e %14.2e %14.2e   (images clustered by fiber: "
                   "%.2e of max |images|)\n", geom.n, geom.spacing,
                   0.04 * R / geom.spacing, e_plain, b_plain, e_near, b_near, e_imgf);
        }
    }
    if (only >= 0 && only < 3)
        return 0;
cost: /* at 800 x 32 in R = 5 */
    if (bed(5.0, 800, 32) != 0 || wall(5.2, 2000) != 0)
        return 1;
    if (only == 5) { /* one near-wall coupled step (for profiling) */
        int it = 0;
        printf("near-wall coupled step %.3f s\n", coupled_step(1, &it));
        return 0;
    }
    t0 = now();
    plain(NMAX, ux, uy, uz);
    tp = now() - t0;
    t0 = now();
    near(NMAX, vx, vy, vz);
    tn = now() - t0 - t_imgf; /* near() also timed the clustered images: the sim uses one sum */
    if (e_imgf >= 0.0)
        tn -= t_img - t_imgf;
    zero(NMAX, rx, ry, rz);
    t0 = now();
    skein_stokeslet_sum(NMAX, sx, sy, sz, NMAX, sx, sy, sz, fx, fy, fz, 1.0, rx, ry, rz);
    tff = now() - t0;
    printf("800 x 32 nodes, 2000-node wall (CPU s): wall response plain %.3f s, near-wall %.3f s "
           "(%.1fx; images clustered by fiber); fiber-fiber Stokeslet sum %.3f s; per GMRES iteration (ff + wall) "
           "near / plain = %.2f\n", tp, tn, tn / tp, tff, (tff + tn) / (tff + tp));
    printf("near-wall parts: response (image data, solve, fine density in foot patches) "
           "%.3f s, wall sums with target patches %.3f s, Blake images at the targets %.3f s\n",
           t_resp, t_sum, t_img);
    printf("imaged point forces: %zu of %d\n", n_img, NMAX);
    printf("Blake images clustered by fiber (%d proxies): %.3f s against %.3f s (%.1fx), "
           "max difference %.2e of max |images|\n", SKEIN_WALL_IMAGE_PROXIES, t_imgf, t_img,
           t_img / t_imgf, e_imgf);
    if (only == 4) /* cost without the coupled steps */
        return 0;
    {
        int ip = 0, in = 0;
        double sp = coupled_step(0, &ip), sn = coupled_step(1, &in);
        printf("one implicit coupled step, 800 x 32, 2000-node wall (CPU s, direct sums, "
               "GMRES 1e-8): plain %.3f s (%d GMRES), near-wall %.3f s (%d GMRES): "
               "near / plain = %.2f\n", sp, ip, sn, in, sn / sp);
    }
    skein_port_shutdown();
    return 0;
}
