/* The no-slip nucleus (include/skein_nucleus.h) against closed forms:
 *  - Faxen's laws (exact for a sphere in any ambient Stokes flow): a held sphere in the flow
 *    of a free-space point force feels F = 6 pi mu a (u + a^2/6 lap u)(c) and
 *    T = 8 pi mu a^3 (curl u / 2)(c) (Kim & Karrila 1991, ch. 3);
 *  - a sphere rotating at the centre of a held no-slip sphere: T = -8 pi mu a^3 Omega /
 *    (1 - (a/R)^3) (Lamb; Happel & Brenner 1965, 4-20);
 *  - a sphere translating at the centre of a held no-slip sphere: F = -6 pi mu a U K,
 *    K = (1 - l^5) / (1 - 9/4 l + 5/2 l^3 - 9/4 l^5 + l^6), l = a/R (Williams 1915,
 *    Haberman & Sayre 1958; Happel & Brenner 4-24);
 *  - a point force in a cell with an off-centre held nucleus: no slip on both surfaces, and
 *    the force and torque on the nucleus against Lorentz's reciprocal theorem (F_N . e =
 *    F . u_e(s), u_e the flow of the nucleus moving rigidly at e in the held cell; Happel &
 *    Brenner 1965, 3-5): six independent solves;
 *  - 1 vs 2 threads bit-identical, for the solve and for the coupled cell with fibers, and a
 *    save / load / skein_sim_sync_near resume equal to the straight run (state and nucleus
 *    density); the kernel's refusals (nucleus outside, fibers reaching it, near-wall on);
 *  - the cell model with a point force and no fibers reports the direct solve's nucleus force
 *    (1e-9) and zero flow inside the nucleus.
 * Measured errors are printed and recorded in docs/validation.md (nucleus section). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <math.h>
#include <stdint.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_nucleus.h"
#include "skein_port.h"
#include "skein_test.h"

#define PI 3.14159265358979323846
#define MAXN SKEIN_MAX_WALL_NODES
#define NN SKEIN_MAX_NUCLEUS_NODES
#ifndef SKEIN_NUC_TEST_NODES
#define SKEIN_NUC_TEST_NODES 288
#endif
#ifndef SKEIN_NUC_TEST_RINGS
#define SKEIN_NUC_TEST_RINGS 30
#endif

static skein_wall_geom geom;
static skein_wall_solver solver;
static skein_wall_work work;
static skein_nucleus nuc;
static skein_nucleus_work nwork;
static double wx[MAXN], wy[MAXN], wz[MAXN], qx[MAXN], qy[MAXN], qz[MAXN];
static double ux[NN], uy[NN], uz[NN], qn[3 * NN];

static void rel_print(const char *what, double got, double want, double err)
{
    print_message("nucleus: %s = %.10g, closed form %.10g, rel. error %.2e\n", what, got, want, err);
}

/* Faxen: held sphere (a = 1 at the origin) in the flow of a Stokeslet F at s, free space. */
static void faxen_free_space(void **state)
{
    const double c[3] = {0, 0, 0}, s[3] = {0.7, 2.4, -1.1}, F[3] = {0.3, -1.0, 0.6}, mu = 1.7;
    double r[3], r2, rr, fr, u0[3], lap[3], om[3], f[3], t[3], fw[3], tw[3];
    double ef = 0, et = 0, nf = 0, nt = 0;
    size_t k, n;
    int i;
    (void)state;
    SKEIN_ASSERT_OK(skein_nucleus_setup(&nuc, c, 1.0, 288));
    n = nuc.n;
    memset(ux, 0, sizeof ux);
    memset(uy, 0, sizeof uy);
    memset(uz, 0, sizeof uz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(n, nuc.x, nuc.y, nuc.z, 1, &s[0], &s[1], &s[2], &F[0], &F[1], &F[2], mu,
                                        ux, uy, uz));
    SKEIN_ASSERT_OK(skein_nucleus_solve(&nuc, 0, 0, 0, 0, 0, ux, uy, uz, 0, 0, 0, qn, &nwork));
    SKEIN_ASSERT_OK(skein_nucleus_force(&nuc, qn, mu, f, t));
    /* the ambient flow and its derivatives at c: r = c - s */
    for (i = 0; i < 3; i++)
        r[i] = c[i] - s[i];
    r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    rr = sqrt(r2);
    fr = F[0] * r[0] + F[1] * r[1] + F[2] * r[2];
    for (i = 0; i < 3; i++) {
        u0[i] = (F[i] / rr + fr * r[i] / (r2 * rr)) / (8 * PI * mu);
        /* lap (I/r + r r / r^3) F = 2 F / r^3 - 6 (F.r) r / r^5 */
        lap[i] = (2 * F[i] / (r2 * rr) - 6 * fr * r[i] / (r2 * r2 * rr)) / (8 * PI * mu);
    }
    /* vorticity / 2 of a Stokeslet: (F x r) / (8 pi mu r^3) */
    om[0] = (F[1] * r[2] - F[2] * r[1]) / (8 * PI * mu * r2 * rr);
    om[1] = (F[2] * r[0] - F[0] * r[2]) / (8 * PI * mu * r2 * rr);
    om[2] = (F[0] * r[1] - F[1] * r[0]) / (8 * PI * mu * r2 * rr);
    for (i = 0; i < 3; i++) {
        fw[i] = 6 * PI * mu * (u0[i] + lap[i] / 6);
        tw[i] = 8 * PI * mu * om[i];
        ef += (f[i] - fw[i]) * (f[i] - fw[i]);
        et += (t[i] - tw[i]) * (t[i] - tw[i]);
        nf += fw[i] * fw[i];
        nt += tw[i] * tw[i];
    }
    ef = sqrt(ef / nf);
    et = sqrt(et / nt);
    print_message("nucleus: Faxen, 288 nodes: force rel. error %.2e, torque %.2e, GMRES %d iterations\n", ef, et,
                  nwork.last.iterations);
    assert_true(ef < 1e-6);
    assert_true(et < 1e-6);
    /* no slip on the sphere: total velocity at points just outside is small */
    {
        double px[4] = {1.05, 0, 0, -0.6}, py[4] = {0, 1.1, 0, 0.6}, pz[4] = {0, 0, -1.2, 0.6};
        double vx[4] = {0}, vy[4] = {0}, vz[4] = {0}, umax = 0, amb = 0;
        for (k = 0; k < 4; k++) {
            double a[3];
            double p[3];
            p[0] = px[k];
            p[1] = py[k];
            p[2] = pz[k];
            SKEIN_ASSERT_OK(skein_stokeslet_sum(1, &p[0], &p[1], &p[2], 1, &s[0], &s[1], &s[2], &F[0], &F[1],
                                                &F[2], mu, &vx[k], &vy[k], &vz[k]));
            a[0] = vx[k];
            a[1] = vy[k];
            a[2] = vz[k];
            amb = fmax(amb, sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
        }
        SKEIN_ASSERT_OK(skein_nucleus_velocity(&nuc, qn, 4, px, py, pz, vx, vy, vz));
        for (k = 0; k < 4; k++) {
            /* exact: u vanishes on r = 1 and grows linearly; at r = 1.05..1.2 it is O(gap) */
            umax = fmax(umax, sqrt(vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k]));
        }
        print_message("nucleus: |u| at gaps 0.05..0.2 a: %.3g of the ambient %.3g\n", umax, amb);
        assert_true(umax < 0.5 * amb);
    }
}

static void container(double R, int rings)
{
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, R, rings, 2 * rings));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, 0, &work));
}

/* The solve's data: the flow of a point force F at s (viscosity mu) at the wall nodes (w*) and
 * at the nucleus nodes (u*); s = NULL: zero data. */
static void point_force_data(const double *s, const double *F, double mu)
{
    memset(wx, 0, sizeof wx);
    memset(wy, 0, sizeof wy);
    memset(wz, 0, sizeof wz);
    memset(ux, 0, sizeof ux);
    memset(uy, 0, sizeof uy);
    memset(uz, 0, sizeof uz);
    if (!s)
        return;
    SKEIN_ASSERT_OK(skein_stokeslet_sum(geom.n, geom.x, geom.y, geom.z, 1, &s[0], &s[1], &s[2], &F[0], &F[1],
                                        &F[2], mu, wx, wy, wz));
    SKEIN_ASSERT_OK(skein_stokeslet_sum(nuc.n, nuc.x, nuc.y, nuc.z, 1, &s[0], &s[1], &s[2], &F[0], &F[1], &F[2],
                                        mu, ux, uy, uz));
}

/* concentric spheres a = 1, R = 2.5: rotation and translation of the inner one */
static void concentric_drag(void **state)
{
    const double c[3] = {0, 0, 0}, mu = 1.0, a = 1.0, R = 2.5, l = a / R;
    double f[3], t[3], Tw, Fw, K, et, ef;
    (void)state;
    container(R, SKEIN_NUC_TEST_RINGS);
    SKEIN_ASSERT_OK(skein_nucleus_setup(&nuc, c, a, SKEIN_NUC_TEST_NODES));
    point_force_data(NULL, NULL, 0.0);
    /* rotation about an oblique axis (not the grids' x axis) */
    nuc.omega[0] = 0.3;
    nuc.omega[1] = 0.4;
    nuc.omega[2] = -0.5;
    SKEIN_ASSERT_OK(skein_nucleus_solve(&nuc, &solver, &work, wx, wy, wz, ux, uy, uz, qx, qy, qz, qn, &nwork));
    SKEIN_ASSERT_OK(skein_nucleus_force(&nuc, qn, mu, f, t));
    Tw = -8 * PI * mu * a * a * a / (1 - l * l * l);
    et = fmax(fmax(fabs(t[0] / (Tw * 0.3) - 1), fabs(t[1] / (Tw * 0.4) - 1)), fabs(t[2] / (Tw * -0.5) - 1));
    rel_print("rotation torque_z / Omega_z", t[2] / -0.5, Tw, et);
    print_message("nucleus: rotation: GMRES %d iterations, |F| = %.2e\n", nwork.last.iterations,
                  sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
    assert_true(et < 1e-5);
    assert_true(sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) < 1e-6);
    /* translation along y (across the grids' axis) */
    nuc.omega[0] = nuc.omega[1] = nuc.omega[2] = 0;
    nuc.velocity[1] = 1.0;
    SKEIN_ASSERT_OK(skein_nucleus_solve(&nuc, &solver, &work, wx, wy, wz, ux, uy, uz, qx, qy, qz, qn, &nwork));
    SKEIN_ASSERT_OK(skein_nucleus_force(&nuc, qn, mu, f, t));
    K = (1 - pow(l, 5)) / (1 - 2.25 * l + 2.5 * pow(l, 3) - 2.25 * pow(l, 5) + pow(l, 6));
    Fw = -6 * PI * mu * a * K;
    ef = fabs(f[1] / Fw - 1);
    rel_print("translation force_y / U", f[1], Fw, ef);
    print_message("nucleus: translation: K = %.6f, GMRES %d iterations\n", K, nwork.last.iterations);
    /* algebraic convergence in both grids (docs/validation.md: 1.45e-4 at 50 wall rings,
       4.4e-5 with 800 nucleus nodes too); the bar is this grid's */
    assert_true(ef < 3e-4);
    assert_true(fabs(f[0]) < 1e-6 && fabs(f[2]) < 1e-6);
}

/* A point force in a cell with an off-centre held nucleus: no slip on both surfaces (the
 * total flow at points near each surface small), and 1 vs 2 threads bit-identical. */
static void point_force_in_cell(void **state)
{
    const double c[3] = {1.0, 0.3, 0}, s[3] = {-1.0, 0.2, 0.4}, F[3] = {1.0, 0.5, -0.2}, mu = 1.0;
    double f1[3], t1[3], q1[3 * NN];
    size_t n, k;
    (void)state;
    container(4.0, SKEIN_NUC_TEST_RINGS);
    SKEIN_ASSERT_OK(skein_nucleus_setup(&nuc, c, 1.2, SKEIN_NUC_TEST_NODES));
    n = nuc.n;
    point_force_data(s, F, mu);
    skein_port_set_threads(1);
    SKEIN_ASSERT_OK(skein_nucleus_solve(&nuc, &solver, &work, wx, wy, wz, ux, uy, uz, qx, qy, qz, qn, &nwork));
    memcpy(q1, qn, 3 * n * sizeof *qn);
    SKEIN_ASSERT_OK(skein_nucleus_force(&nuc, qn, mu, f1, t1));
    print_message("nucleus: point force (1, 0.5, -0.2) in R = 4 with the nucleus a = 1.2 at (1, 0.3, 0): "
                  "F_N = %.6f %.6f %.6f, T_N = %.6f %.6f %.6f, GMRES %d iterations\n",
                  f1[0], f1[1], f1[2], t1[0], t1[1], t1[2], nwork.last.iterations);
    skein_port_set_threads(2);
    SKEIN_ASSERT_OK(skein_nucleus_solve(&nuc, &solver, &work, wx, wy, wz, ux, uy, uz, qx, qy, qz, qn, &nwork));
    assert_memory_equal(q1, qn, 3 * n * sizeof *qn);
    /* the nucleus shares the force, in its direction (it lies in the Stokeslet's path) */
    assert_true(f1[0] > 0 && f1[0] < F[0]);
    /* no slip: total velocity at points 0.1 off each surface, against the free field there */
    {
        double px[4] = {1.0 + 1.3, 1.0, 3.9, -3.9}, py[4] = {0.3, 0.3 + 1.3, 0, 0}, pz[4] = {0, 0, 0, 0};
        double vx[4] = {0}, vy[4] = {0}, vz[4] = {0}, fx[4] = {0}, fy[4] = {0}, fz[4] = {0};
        for (k = 0; k < 4; k++)
            SKEIN_ASSERT_OK(skein_stokeslet_sum(1, &px[k], &py[k], &pz[k], 1, &s[0], &s[1], &s[2], &F[0], &F[1],
                                                &F[2], mu, &fx[k], &fy[k], &fz[k]));
        memcpy(vx, fx, sizeof vx);
        memcpy(vy, fy, sizeof vy);
        memcpy(vz, fz, sizeof vz);
        SKEIN_ASSERT_OK(skein_nucleus_velocity(&nuc, qn, 4, px, py, pz, vx, vy, vz));
        SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 4, px, py, pz, vx, vy, vz));
        for (k = 0; k < 4; k++) {
            double u = sqrt(vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k]);
            double u0 = sqrt(fx[k] * fx[k] + fy[k] * fy[k] + fz[k] * fz[k]);
            print_message("nucleus: 0.1 off a surface: |u| = %.3g, free field %.3g\n", u, u0);
            assert_true(u < 0.25 * u0);
        }
    }
    /* Lorentz reciprocity: the fluid's force on the held nucleus in the point force's flow is
       F_N . e = F . u_e(s), u_e the flow of the nucleus translating at e in the held cell
       (and T_N . e = F . u_e(s) for rotation at e): an independent solve */
    {
        double e3[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, worst = 0;
        double z0[NN];
        int d, rot;
        memset(z0, 0, sizeof z0);
        memset(wx, 0, sizeof wx);
        memset(wy, 0, sizeof wy);
        memset(wz, 0, sizeof wz);
        for (rot = 0; rot < 2; rot++)
            for (d = 0; d < 3; d++) {
                double ex = 0, ey = 0, ez = 0, got, want;
                int k3;
                for (k3 = 0; k3 < 3; k3++) {
                    nuc.velocity[k3] = rot ? 0 : e3[d][k3];
                    nuc.omega[k3] = rot ? e3[d][k3] : 0;
                }
                SKEIN_ASSERT_OK(skein_nucleus_solve(&nuc, &solver, &work, wx, wy, wz, z0, z0, z0, qx, qy, qz, qn,
                                                    &nwork));
                SKEIN_ASSERT_OK(skein_nucleus_velocity(&nuc, qn, 1, &s[0], &s[1], &s[2], &ex, &ey, &ez));
                SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 1, &s[0], &s[1], &s[2], &ex, &ey, &ez));
                got = rot ? t1[d] : f1[d];
                want = F[0] * ex + F[1] * ey + F[2] * ez;
                worst = fmax(worst, fabs(got - want) / sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]));
            }
        for (k = 0; k < 3; k++)
            nuc.velocity[k] = nuc.omega[k] = 0;
        print_message("nucleus: reciprocity F_N.e = F.u_e(s), T_N.e = F.u_e(s): worst error %.2e |F|\n", worst);
        /* discretisation error, falling with the nucleus grid (docs/validation.md: 7.3e-5 at
           800 nodes, 2.2e-5 at 1800); the bar is this grid's (measured 3.6e-4) */
        assert_true(worst < 5e-4);
    }
}

/* ---- the nucleus in the coupled cell model ------------------------------------------------- */

static skein_cell cell, copy;
static skein_cell_work cwork;
static unsigned char state_buf[sizeof(skein_cell) + 4096];

/* 30 bent fibers (L = 1) in a sphere of radius 2 around an off-centre nucleus of radius 0.6 */
static void cell_setup(skein_cell *c)
{
    skein_cell_params p;
    int i;
    skein_test_bed30_params(&p);
    p.has_nucleus = 1;
    p.nucleus_center[0] = 0.15;
    p.nucleus_center[1] = 0.05;
    p.nucleus_radius = 0.6;
    p.nucleus_nodes = 128;
    SKEIN_ASSERT_OK(skein_cell_init(c, &cwork, &p));
    for (i = 0; i < 30; i++) {
        double e[3];
        e[0] = cos(2.1 * i);
        e[1] = sin(2.1 * i);
        e[2] = cos(0.9 * i);
        SKEIN_ASSERT_OK(skein_fiber_add_mode(&c->sim.set.fiber[i], &c->sim.set.disc, 1, 0.02, e));
    }
    SKEIN_ASSERT_OK(skein_sim_refresh_flow(&c->sim, &cwork.sim));
}

static void cell_steps(skein_cell *c, int n)
{
    int k, bad;
    for (k = 0; k < n; k++) {
        skein_status st = skein_cell_step(c, &cwork, 1e9, &bad);
        if (st != SKEIN_OK)
            fail_msg("step %d: %s (fiber %d)", k, skein_status_name(st), bad);
    }
}

/* FNV-1a of the saved state and of the nucleus density (derived, not saved) */
static uint64_t cell_hash(const skein_cell *c)
{
    size_t n = skein_cell_state_size(c), i;
    const unsigned char *q = (const unsigned char *)c->sim.nq;
    uint64_t h = 1469598103934665603ULL;
    assert_true(n <= sizeof state_buf);
    SKEIN_ASSERT_OK(skein_cell_save(c, state_buf, n));
    for (i = 0; i < n; i++) {
        h ^= state_buf[i];
        h *= 1099511628211ULL;
    }
    for (i = 0; i < 3 * c->nucleus.n * sizeof(double); i++) {
        h ^= q[i];
        h *= 1099511628211ULL;
    }
    return h;
}

/* 1 vs 2 threads bit-identical; 3 steps + save / load / sync + 3 steps = 6 steps */
static void cell_deterministic(void **state)
{
    uint64_t h1, h2, h3;
    skein_cell_observables o;
    size_t n;
    (void)state;
    skein_port_set_threads(1);
    cell_setup(&cell);
    cell_steps(&cell, 6);
    h1 = cell_hash(&cell);
    SKEIN_ASSERT_OK(skein_cell_observe(&cell, &cwork, &o));
    print_message("nucleus: cell, 30 fibers, 6 steps to t = %.4g: F_N = %.4g %.4g %.4g, T_N = %.4g %.4g %.4g, "
                  "Schur GMRES %d iterations, hash %016llx\n", skein_cell_time(&cell), o.nucleus_force[0],
                  o.nucleus_force[1], o.nucleus_force[2], o.nucleus_torque[0], o.nucleus_torque[1],
                  o.nucleus_torque[2], cwork.sim.nucw.last.iterations, (unsigned long long)h1);
    assert_true(isfinite(o.nucleus_force[0]) && isfinite(o.nucleus_torque[2]));
    assert_true(fabs(o.nucleus_force[0]) + fabs(o.nucleus_force[1]) + fabs(o.nucleus_force[2]) > 0);
    skein_port_set_threads(2);
    cell_setup(&cell);
    cell_steps(&cell, 6);
    h2 = cell_hash(&cell);
    assert_true(h1 == h2);
    cell_setup(&cell);
    cell_steps(&cell, 3);
    n = skein_cell_state_size(&cell);
    SKEIN_ASSERT_OK(skein_cell_save(&cell, state_buf, n));
    cell_setup(&copy);
    SKEIN_ASSERT_OK(skein_cell_load(&copy, state_buf, n));
    SKEIN_ASSERT_OK(skein_sim_sync_near(&copy.sim, &cwork.sim));
    assert_memory_equal(copy.sim.nq, cell.sim.nq, 3 * cell.nucleus.n * sizeof(double));
    cell_steps(&copy, 3);
    h3 = cell_hash(&copy);
    assert_true(h1 == h3);
}

/* the kernel refuses a nucleus outside the wall, fibers reaching into it, and near-wall */
static void cell_refuses(void **state)
{
    skein_cell_params p;
    static skein_sim_near nearw;
    (void)state;
    skein_cell_params_default(&p);
    p.sim.fiber.nodes = 12;
    p.radius = 2;
    p.wall_nodes = 600;
    p.count = 30;
    p.min_spacing = 0.0;
    p.has_nucleus = 1;
    p.nucleus_radius = 0.6;
    p.nucleus_nodes = 128;
    p.nucleus_center[0] = 1.6;
    assert_int_equal(skein_cell_init(&cell, &cwork, &p), SKEIN_ERR_GEOMETRY);
    assert_int_equal(cell.diag.fault, SKEIN_CELL_FAULT_NUCLEUS_OUTSIDE);
    p.nucleus_center[0] = 0;
    p.nucleus_radius = 0.95; /* the plus ends at r = 1: closer than one spacing */
    assert_int_equal(skein_cell_init(&cell, &cwork, &p), SKEIN_ERR_GEOMETRY);
    assert_int_equal(cell.diag.fault, SKEIN_CELL_FAULT_NUCLEUS_FIBER);
    p.nucleus_radius = 0.6;
    p.nucleus_nodes = 100000;
    assert_int_equal(skein_cell_init(&cell, &cwork, &p), SKEIN_ERR_LIMIT);
    assert_int_equal(cell.diag.fault, SKEIN_CELL_FAULT_NUCLEUS_GRID);
    p.nucleus_nodes = 128;
    p.near = &nearw;
    assert_int_equal(skein_cell_init(&cell, &cwork, &p), SKEIN_ERR_UNSUPPORTED);
    assert_int_equal(cell.diag.fault, SKEIN_CELL_FAULT_NUCLEUS_SETUP);
}

/* The cell model's wiring (point forces -> coupled solve -> stored flow -> observables) gives
 * the direct solve's nucleus force, and its flow is zero inside the nucleus. */
static void cell_point_force_matches_solve(void **state)
{
    const double c[3] = {1.0, 0.3, 0}, s[3] = {-1.0, 0.2, 0.4}, F[3] = {1.0, 0.5, -0.2}, mu = 1.0;
    double f1[3], t1[3], px = 1.1, py = 0.3, pz = 0.1, vx = 1, vy = 1, vz = 1;
    skein_cell_params p;
    skein_cell_observables o;
    int k;
    (void)state;
    container(4.0, 30);
    SKEIN_ASSERT_OK(skein_nucleus_setup(&nuc, c, 1.2, 288));
    point_force_data(s, F, mu);
    SKEIN_ASSERT_OK(skein_nucleus_solve(&nuc, &solver, &work, wx, wy, wz, ux, uy, uz, qx, qy, qz, qn, &nwork));
    SKEIN_ASSERT_OK(skein_nucleus_force(&nuc, qn, mu, f1, t1));
    skein_cell_params_default(&p);
    p.radius = 4;
    p.offset = 1;
    p.wall_nodes = 1800;
    p.count = 0;
    p.has_nucleus = 1;
    memcpy(p.nucleus_center, c, sizeof c);
    p.nucleus_radius = 1.2;
    p.nucleus_nodes = 288;
    p.npf = 1;
    memcpy(p.pf[0].position, s, sizeof s);
    memcpy(p.pf[0].force, F, sizeof F);
    SKEIN_ASSERT_OK(skein_cell_init(&cell, &cwork, &p));
    assert_int_equal(cell.wall.n_rings, 30);
    SKEIN_ASSERT_OK(skein_cell_observe(&cell, &cwork, &o));
    for (k = 0; k < 3; k++) {
        assert_true(fabs(o.nucleus_force[k] - f1[k]) < 1e-9);
        assert_true(fabs(o.nucleus_torque[k] - t1[k]) < 1e-9);
    }
    print_message("nucleus: cell with the point force: F_N = %.9f %.9f %.9f (direct solve %.9f %.9f %.9f)\n",
                  o.nucleus_force[0], o.nucleus_force[1], o.nucleus_force[2], f1[0], f1[1], f1[2]);
    SKEIN_ASSERT_OK(skein_cell_flow(&cell, 1, &px, &py, &pz, &vx, &vy, &vz, 0));
    assert_true(vx == 0 && vy == 0 && vz == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(faxen_free_space),
        cmocka_unit_test(concentric_drag),
        cmocka_unit_test(point_force_in_cell),
        cmocka_unit_test(cell_deterministic),
        cmocka_unit_test(cell_refuses),
        cmocka_unit_test(cell_point_force_matches_solve),
    };
    return cmocka_run_group_tests_name("nucleus", tests, 0, 0);
}
