/* Wall geometry and the completed double-layer wall solver, against closed forms:
 * Oseen's point force and the rotlet at the centre of a no-slip sphere, exact interior
 * solutions from exterior Stokeslets (off-centre, any shape), reciprocity of the confined
 * Green's function, zero flux, no slip on the wall, convergence order, axisymmetric vs
 * dense LU vs GMRES on the same grid, and 1- vs 2-thread bit identity.
 * Measured numbers are printed (print_message) and recorded in docs/validation.md (stokes section). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_test.h"

#define PI 3.14159265358979323846
#define MAXN SKEIN_MAX_WALL_NODES

static skein_wall_geom geom;
static skein_wall_solver solver;
static skein_wall_work work;
static skein_wall_dense dense;
static double qx[MAXN], qy[MAXN], qz[MAXN], wx[MAXN], wy[MAXN], wz[MAXN];

/* ---- helpers ------------------------------------------------------------------------- */

/* Oseen (1927): point force F at the centre of a no-slip sphere of radius a,
 * u = 1/(8 pi mu) [F/r + (F.x)x/r^3 - 3F/a + (2 r^2 F - (F.x) x)/a^3]. */
static void oseen_centre(const double F[3], double a, double mu, const double x[3], double u[3])
{
    double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2], r = sqrt(r2);
    double fx = F[0] * x[0] + F[1] * x[1] + F[2] * x[2];
    int i;
    for (i = 0; i < 3; i++)
        u[i] = (F[i] / r + fx * x[i] / (r2 * r) - 3.0 * F[i] / a +
                (2.0 * r2 * F[i] - fx * x[i]) / (a * a * a)) / (8.0 * PI * mu);
}

/* Free-space Stokeslet velocity at (x,y,z) of force F at s. */
static void stokeslet(const double s[3], const double F[3], double mu, const double x[3],
                      double u[3])
{
    double ux = 0, uy = 0, uz = 0;
    SKEIN_ASSERT_OK(skein_stokeslet_sum(1, &x[0], &x[1], &x[2], 1, &s[0], &s[1], &s[2], &F[0],
                                        &F[1], &F[2], mu, &ux, &uy, &uz));
    u[0] = ux; u[1] = uy; u[2] = uz;
}

/* Solve the wall for point forces pf and return the total velocity at targets. */
static void confined_flow(size_t npf, const skein_point_force *pf, double mu, size_t nt,
                          const double *tx, const double *ty, const double *tz, double *ux,
                          double *uy, double *uz)
{
    size_t n = geom.n;
    memset(wx, 0, n * sizeof *wx);
    memset(wy, 0, n * sizeof *wy);
    memset(wz, 0, n * sizeof *wz);
    SKEIN_ASSERT_OK(skein_point_force_velocity(npf, pf, 0.0, mu, n, geom.x, geom.y, geom.z, wx,
                                               wy, wz));
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work));
    memset(ux, 0, nt * sizeof *ux);
    memset(uy, 0, nt * sizeof *uy);
    memset(uz, 0, nt * sizeof *uz);
    SKEIN_ASSERT_OK(skein_point_force_velocity(npf, pf, 0.0, mu, nt, tx, ty, tz, ux, uy, uz));
    SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, nt, tx, ty, tz, ux, uy, uz));
}

static void pf_set(skein_point_force *p, double x, double y, double z, double fx, double fy,
                   double fz)
{
    memset(p, 0, sizeof *p);
    p->position[0] = x; p->position[1] = y; p->position[2] = z;
    p->force[0] = fx; p->force[1] = fy; p->force[2] = fz;
    p->t_start = 0.0;
    p->t_end = HUGE_VAL;
}

/* Deterministic pseudo-random points inside the ellipsoid x^2/a^2+.. < f^2. */
static unsigned long rng_s = 12345;
static double urand(void)
{
    rng_s = rng_s * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(rng_s >> 11) / 9007199254740992.0;
}
static void random_points(size_t m, double a, double b, double c, double f, double *x,
                          double *y, double *z)
{
    size_t i = 0;
    while (i < m) {
        double u = 2 * urand() - 1, v = 2 * urand() - 1, w = 2 * urand() - 1;
        if (u * u + v * v + w * w >= f * f)
            continue;
        x[i] = a * u; y[i] = b * v; z[i] = c * w;
        i++;
    }
}

/* An egg: r(x) = b sqrt(1 - x^2/a^2) (1 + 0.2 x / a), sampled from pole to pole with
 * cosine spacing (dense near the poles, where the meridian turns fastest). */
#define EGG_NP 801
static double egg_x[EGG_NP], egg_r[EGG_NP];
static void egg_profile(double a, double b)
{
    int k;
    for (k = 0; k < EGG_NP; k++) {
        double th = PI * k / (EGG_NP - 1), x = -a * cos(th);
        egg_x[k] = x;
        egg_r[k] = (k == 0 || k == EGG_NP - 1) ? 0.0 : b * sin(th) * (1.0 + 0.2 * x / a);
    }
}

/* ---- geometry ------------------------------------------------------------------------ */

static void geometry_area_volume(void **state)
{
    double vol, area, e, exact;
    size_t i;
    (void)state;
    /* sphere */
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 2.0, 12, 24));
    assert_int_equal((int)geom.n, 288);
    SKEIN_ASSERT_NEAR(geom.area, 4 * PI * 4.0, 1e-12 * 4 * PI * 4.0);
    for (i = 0; i < geom.n; i++)
        SKEIN_ASSERT_NEAR(geom.nx[i] * geom.nx[i] + geom.ny[i] * geom.ny[i] + geom.nz[i] * geom.nz[i], 1.0, 1e-14);
    /* prolate spheroid a = 2, b = 1: area 2 pi b^2 (1 + a/(b e) asin e), e = sqrt(1-b^2/a^2) */
    SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, 24, 48));
    e = sqrt(1.0 - 0.25);
    exact = 2 * PI * (1.0 + 2.0 / e * asin(e));
    print_message("spheroid 2:1 area rel err %.2e (1152 nodes)\n", fabs(geom.area - exact) / exact);
    SKEIN_ASSERT_NEAR(geom.area, exact, 1e-9 * exact);
    /* volume by the divergence theorem, every shape */
    SKEIN_ASSERT_OK(skein_wall_geom_ellipsoid(&geom, 3.0, 2.0, 1.5, 24, 48));
    assert_int_equal(geom.axisymmetric, 0);
    for (vol = 0, i = 0; i < geom.n; i++)
        vol += geom.w[i] * (geom.x[i] * geom.nx[i] + geom.y[i] * geom.ny[i] + geom.z[i] * geom.nz[i]) / 3.0;
    print_message("ellipsoid 3:2:1.5 volume rel err %.2e\n", fabs(vol - 4 * PI * 9.0 / 3) / (4 * PI * 3));
    SKEIN_ASSERT_NEAR(vol, 4.0 / 3.0 * PI * 9.0, 1e-9 * 4 * PI * 3);
    egg_profile(2.0, 1.0);
    SKEIN_ASSERT_OK(skein_wall_geom_revolution(&geom, EGG_NP, egg_x, egg_r, 1.5, 24, 48));
    for (vol = 0, area = 0, i = 0; i < geom.n; i++) {
        vol += geom.w[i] * (geom.x[i] * geom.nx[i] + geom.y[i] * geom.ny[i] + geom.z[i] * geom.nz[i]) / 3.0;
        area += geom.w[i];
    }
    /* exact egg volume: pi int r^2 dx = pi b^2 a (4/3)(1 + 0.04/5) scaled by 1.5^3 */
    exact = PI * 1.0 * 2.0 * (4.0 / 3.0) * (1.0 + 0.04 / 5.0) * 1.5 * 1.5 * 1.5;
    print_message("egg volume rel err %.2e (spline through %d samples)\n", fabs(vol - exact) / exact, EGG_NP);
    SKEIN_ASSERT_NEAR(vol, exact, 1e-5 * exact);
    assert_true(skein_wall_contains(&geom, 0.0, 0.0, 0.0));
    assert_true(skein_wall_contains(&geom, 2.9, 0.0, 0.0));
    assert_false(skein_wall_contains(&geom, 3.05, 0.0, 0.0));
    assert_false(skein_wall_contains(&geom, 0.0, 1.6, 0.0));
    assert_true(skein_wall_contains(&geom, 0.0, 1.4, 0.3));
    /* errors */
    assert_int_equal(skein_wall_geom_sphere(&geom, -1.0, 12, 24), SKEIN_ERR_ARG);
    assert_int_equal(skein_wall_geom_sphere(&geom, 1.0, SKEIN_WALL_MAX_RINGS + 1, 8), SKEIN_ERR_LIMIT);
    egg_r[0] = 0.1;
    assert_int_equal(skein_wall_geom_revolution(&geom, EGG_NP, egg_x, egg_r, 1.0, 8, 16), SKEIN_ERR_GEOMETRY);
    {
        int nr, na;
        SKEIN_ASSERT_OK(skein_wall_ring_grid(2000, &nr, &na));
        assert_int_equal(nr, 32);
        assert_int_equal(na, 64);
        assert_int_equal(skein_wall_ring_grid(10, &nr, &na), SKEIN_ERR_ARG);
        assert_int_equal(skein_wall_ring_grid(100000000, &nr, &na), SKEIN_ERR_LIMIT);
    }
}

/* Gauss' double-layer identity fixes the kernel sign and normals: D[c] = c inside. */
static void double_layer_identity(void **state)
{
    /* targets >= 2 local node spacings (the meridian spacing, 0.26 here) from the wall */
    double tx[3] = {0.3, -0.5, 3.0}, ty[3] = {0.2, 0.3, 0.0}, tz[3] = {-0.1, 0.2, 0.0};
    double ux[3] = {0}, uy[3] = {0}, uz[3] = {0};
    size_t i;
    int nr, na;
    (void)state;
    SKEIN_ASSERT_OK(skein_wall_ring_grid_ratio(1152, skein_wall_meridian_ratio_spheroid(2.0, 1.0), &nr, &na));
    SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, nr, na));
    for (i = 0; i < geom.n; i++) {
        qx[i] = 1.0; qy[i] = -2.0; qz[i] = 0.5;
    }
    SKEIN_ASSERT_OK(skein_stresslet_sum(3, tx, ty, tz, geom.n, geom.x, geom.y, geom.z, qx, qy, qz,
                                        geom.nwx, geom.nwy, geom.nwz, NULL, NULL, NULL, ux, uy, uz));
    for (i = 0; i < 2; i++) {
        SKEIN_ASSERT_NEAR(ux[i], 1.0, 1e-7);
        SKEIN_ASSERT_NEAR(uy[i], -2.0, 2e-7);
        SKEIN_ASSERT_NEAR(uz[i], 0.5, 1e-7);
    }
    print_message("D[c] = c inside: error %.2e at (%.2f,%.2f,%.2f); outside %.2e\n",
                  fabs(ux[1] - 1.0), tx[1], ty[1], tz[1], fabs(ux[2]));
    SKEIN_ASSERT_NEAR(ux[2], 0.0, 1e-7); /* outside */
    SKEIN_ASSERT_NEAR(uy[2], 0.0, 2e-7);
}

/* ---- closed forms in the sphere ----------------------------------------------------- */

#define NT 200
static double px[MAXN], py[MAXN], pz[MAXN], ux[MAXN], uy[MAXN], uz[MAXN];

/* max |u - u_exact| / max |u_exact| over random points with r <= frac R (a max-norm
 * relative error: pointwise ratios are meaningless at the flow's stagnation points) */
static double oseen_error(double R, int nr, int na, double frac, const double F[3])
{
    skein_point_force pf;
    double emax = 0, umax = 0;
    size_t i;
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, R, nr, na));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    pf_set(&pf, 0, 0, 0, F[0], F[1], F[2]);
    rng_s = 99;
    random_points(NT, R, R, R, frac, px, py, pz);
    confined_flow(1, &pf, 1.0, NT, px, py, pz, ux, uy, uz);
    for (i = 0; i < NT; i++) {
        double x[3] = {px[i], py[i], pz[i]}, u[3], e;
        oseen_centre(F, R, 1.0, x, u);
        e = sqrt((ux[i] - u[0]) * (ux[i] - u[0]) + (uy[i] - u[1]) * (uy[i] - u[1]) +
                 (uz[i] - u[2]) * (uz[i] - u[2]));
        emax = fmax(emax, e);
        umax = fmax(umax, sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
    }
    return emax / umax;
}

static void oseen_point_force_centre(void **state)
{
    const double F[3] = {0.3, -1.0, 0.6};
    double e1, e2;
    (void)state;
    e1 = oseen_error(5.0, 16, 32, 0.8, F);
    e2 = oseen_error(5.0, 32, 64, 0.8, F);
    print_message("Oseen centre force, r <= 0.8R, max rel err: 512 nodes %.2e, 2048 nodes %.2e\n", e1, e2);
    assert_true(e2 < 5e-4);        /* acceptance: < 1e-3 with 2000-6000 nodes */
    assert_true(e2 < 0.1 * e1);
    e1 = oseen_error(5.0, 32, 64, 0.5, F);
    e2 = oseen_error(5.0, 32, 64, 0.95, F);
    print_message("Oseen centre force (2048 nodes): r <= 0.5R %.2e, r <= 0.95R %.2e\n", e1, e2);
    assert_true(e1 < 1e-4);
    assert_true(e2 < 0.1);
}

static void rotlet_centre(void **state)
{
    skein_point_force pf;
    const double L[3] = {0.2, 0.5, -1.0}, R = 2.0;
    double emax = 0, umax = 0;
    size_t i;
    (void)state;
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, R, 24, 48));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    memset(&pf, 0, sizeof pf);
    pf.torque[0] = L[0]; pf.torque[1] = L[1]; pf.torque[2] = L[2];
    pf.t_end = HUGE_VAL;
    rng_s = 5;
    random_points(NT, R, R, R, 0.8, px, py, pz);
    confined_flow(1, &pf, 2.0, NT, px, py, pz, ux, uy, uz);
    for (i = 0; i < NT; i++) {
        /* u = L x x (1/r^3 - 1/a^3) / (8 pi mu) */
        double x = px[i], y = py[i], z = pz[i], r = sqrt(x * x + y * y + z * z);
        double s = (1.0 / (r * r * r) - 1.0 / (R * R * R)) / (16.0 * PI);
        double u0 = (L[1] * z - L[2] * y) * s, u1 = (L[2] * x - L[0] * z) * s, u2 = (L[0] * y - L[1] * x) * s;
        double e = sqrt((ux[i] - u0) * (ux[i] - u0) + (uy[i] - u1) * (uy[i] - u1) + (uz[i] - u2) * (uz[i] - u2));
        emax = fmax(emax, e);
        umax = fmax(umax, sqrt(u0 * u0 + u1 * u1 + u2 * u2));
    }
    emax /= umax;
    print_message("rotlet at the centre, r <= 0.8R, max rel err %.2e (1152 nodes)\n", emax);
    assert_true(emax < 5e-4);
}

/* ---- exact interior solutions from exterior Stokeslets: any shape, off-centre ------- */

/* Wall data g = G(x - y_out) F with y_out outside: the exact interior flow with those
 * boundary values is G(x - y_out) F itself. Solve with u_other = -g and compare D[q]. */
static double exterior_error(double frac, size_t nt)
{
    const double ys[2][3] = {{1.6 * geom.axes[0], 0.3 * geom.axes[1], 0.2},
                             {0.2, -0.4 * geom.axes[1], 2.0 * geom.axes[2]}};
    const double Fs[2][3] = {{1.0, 0.5, -0.3}, {-0.2, 1.0, 0.7}};
    double emax = 0, umax = 0;
    size_t i, n = geom.n;
    int s;
    memset(wx, 0, n * sizeof *wx);
    memset(wy, 0, n * sizeof *wy);
    memset(wz, 0, n * sizeof *wz);
    for (s = 0; s < 2; s++)
        SKEIN_ASSERT_OK(skein_stokeslet_sum(n, geom.x, geom.y, geom.z, 1, &ys[s][0], &ys[s][1], &ys[s][2],
                                            &Fs[s][0], &Fs[s][1], &Fs[s][2], 1.0, wx, wy, wz));
    for (i = 0; i < n; i++) {
        wx[i] = -wx[i]; wy[i] = -wy[i]; wz[i] = -wz[i];
    }
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work));
    rng_s = 77;
    random_points(nt, geom.axes[0], geom.axes[1], geom.axes[2], frac, px, py, pz);
    memset(ux, 0, nt * sizeof *ux);
    memset(uy, 0, nt * sizeof *uy);
    memset(uz, 0, nt * sizeof *uz);
    SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, nt, px, py, pz, ux, uy, uz));
    for (i = 0; i < nt; i++) {
        double x[3] = {px[i], py[i], pz[i]}, u[3], v[3] = {0, 0, 0}, e;
        for (s = 0; s < 2; s++) {
            stokeslet(ys[s], Fs[s], 1.0, x, u);
            v[0] += u[0]; v[1] += u[1]; v[2] += u[2];
        }
        e = sqrt((ux[i] - v[0]) * (ux[i] - v[0]) + (uy[i] - v[1]) * (uy[i] - v[1]) + (uz[i] - v[2]) * (uz[i] - v[2]));
        if (e > emax)
            emax = e;
        e = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (e > umax)
            umax = e;
    }
    return emax / umax;
}

/* Ring grid with square cells at the widest ring for shape 0 sphere, 1 spheroid 2:1, 2 egg */
static void grid_for(int shape, long nodes, int *nr, int *na)
{
    double ratio = shape == 0 ? 2.0 : shape == 1 ? skein_wall_meridian_ratio_spheroid(2.0, 1.0)
                                    : skein_wall_meridian_ratio_profile(EGG_NP, egg_x, egg_r);
    SKEIN_ASSERT_OK(skein_wall_ring_grid_ratio(nodes, ratio, nr, na));
}

static void exterior_stokeslet_convergence(void **state)
{
    static const long nodes[4] = {128, 288, 512, 1152};
    double err[4];
    int k, shape, nn[4];
    const char *names[3] = {"sphere", "spheroid 2:1", "egg"};
    (void)state;
    egg_profile(2.0, 1.0);
    for (shape = 0; shape < 3; shape++) {
        for (k = 0; k < 4; k++) {
            int nr, na;
            grid_for(shape, nodes[k], &nr, &na);
            nn[k] = nr * na;
            if (shape == 0)
                SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 1.0, nr, na));
            else if (shape == 1)
                SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, nr, na));
            else
                SKEIN_ASSERT_OK(skein_wall_geom_revolution(&geom, EGG_NP, egg_x, egg_r, 1.0, nr, na));
            SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AUTO, NULL, &work));
            /* points at least ~2 spacings inside: fraction 0.7 of the axes */
            err[k] = exterior_error(0.7, 100);
        }
        print_message("%s exterior-Stokeslet exact solution, r <= 0.7: err %.2e %.2e %.2e %.2e "
                      "(nodes %d %d %d %d)\n", names[shape], err[0], err[1], err[2], err[3],
                      nn[0], nn[1], nn[2], nn[3]);
        /* O(h^3) from the punctured self-term quadrature: 512 -> 1152 nodes is h ratio
           ~1.5, so a reduction >= 1.5^2 is asserted */
        print_message("  observed order in h (512 -> 1152 nodes): %.2f\n",
                      2.0 * log(err[2] / err[3]) / log((double)nn[3] / nn[2]));
        assert_true(err[3] < 5e-2 * err[0]);
        assert_true(err[3] < err[2] / 2.25);
        assert_true(err[3] < (shape == 2 ? 3e-3 : 5e-4));
    }
}

/* Error against distance from the wall in node spacings (exact exterior-Stokeslet data):
 * the documented near-wall statement of docs/validation.md (stokes section). */
static double shell_error(double r)
{
    const double ys[3] = {1.6, 0.3, 0.2}, F[3] = {1.0, 0.5, -0.3};
    double emax = 0, umax = 0;
    int a;
    for (a = 0; a < 50; a++) {
        double th = 0.3 + a * 0.05, ph = 0.7 * a, x[3], u[3], v0 = 0, v1 = 0, v2 = 0;
        x[0] = r * sin(th) * cos(ph); x[1] = r * sin(th) * sin(ph); x[2] = r * cos(th);
        SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 1, &x[0], &x[1], &x[2], &v0, &v1, &v2));
        stokeslet(ys, F, 1.0, x, u);
        emax = fmax(emax, sqrt((v0 - u[0]) * (v0 - u[0]) + (v1 - u[1]) * (v1 - u[1]) + (v2 - u[2]) * (v2 - u[2])));
        umax = fmax(umax, sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
    }
    return emax / umax;
}

/* The wall density q whose interior field is minus the flow of an exterior Stokeslet F at ys
 * (so wall + Stokeslet = 0 inside: the exterior-Stokeslet exact solution). */
static void exterior_density(const double ys[3], const double F[3])
{
    size_t i, n = geom.n;
    memset(wx, 0, n * sizeof *wx); memset(wy, 0, n * sizeof *wy); memset(wz, 0, n * sizeof *wz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(n, geom.x, geom.y, geom.z, 1, &ys[0], &ys[1], &ys[2], &F[0], &F[1],
                                        &F[2], 1.0, wx, wy, wz));
    for (i = 0; i < n; i++) {
        wx[i] = -wx[i]; wy[i] = -wy[i]; wz[i] = -wz[i];
    }
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work));
}

static void near_wall_accuracy(void **state)
{
    const double ys[3] = {1.6, 0.3, 0.2}, F[3] = {1.0, 0.5, -0.3};
    double h, e[4];
    static const double dist[4] = {0.5, 1.0, 2.0, 3.0};
    int k;
    (void)state;
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 1.0, 32, 64));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    h = geom.spacing;
    exterior_density(ys, F);
    for (k = 0; k < 4; k++)
        e[k] = shell_error(1.0 - dist[k] * h);
    print_message("error vs distance from the wall (2048 nodes, h = %.3f): 0.5h %.2e, 1h %.2e, 2h %.2e, 3h %.2e\n",
                  h, e[0], e[1], e[2], e[3]);
    assert_true(e[3] < 1e-4);
    assert_true(e[2] < 5e-4);
    assert_true(e[1] < 5e-2);
    assert_true(e[0] > e[1] && e[1] > e[2]);
}

/* The plain field's singularity subtraction D[q - q_c] + q_c must be continuous in the
 * target: on the grid it moves by (1 - D_h[1]) dq_c, O(1) within a spacing of the wall, so a
 * q_c taken from the nearest node jumped each time a target crossed into another node's cell
 * (a jump of the fibers' right-hand side that stalled the time-error controller). Targets at
 * 0.3 spacings from the wall, either side of the azimuthal cell boundaries of a ring. */
static void plain_field_continuous_near_wall(void **state)
{
    const double ys[3] = {1.6, 0.3, 0.2}, F[3] = {1.0, 0.5, -0.3}, eps = 1e-9;
    double tx[4], ty[4], tz[4], vx[4], vy[4], vz[4], jump = 0.0, slope = 0.0, umax = 0.0;
    int m, k;
    (void)state;
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 1.0, 16, 32));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    exterior_density(ys, F);
    for (m = 0; m < 8; m++) {
        /* on the ring nearest the target's polar angle, the cell boundary between azimuths m
           and m + 1; points at boundary -+ eps and -+ 1e-3 of the azimuth step */
        const double r = 1.0 - 0.3 * geom.spacing, ct = geom.ring_x[5], st = sqrt(1.0 - ct * ct);
        const double dph = 2.0 * PI / geom.n_az, pb = (m + 0.5) * dph;
        const double off[4] = {-eps, eps, -1e-3 * dph, 1e-3 * dph};
        double du, dv;
        for (k = 0; k < 4; k++) {
            double ph = pb + off[k];
            tx[k] = r * ct;
            ty[k] = r * st * cos(ph);
            tz[k] = r * st * sin(ph);
            vx[k] = vy[k] = vz[k] = 0.0;
        }
        SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 4, tx, ty, tz, vx, vy, vz));
        du = sqrt((vx[1] - vx[0]) * (vx[1] - vx[0]) + (vy[1] - vy[0]) * (vy[1] - vy[0]) +
                  (vz[1] - vz[0]) * (vz[1] - vz[0]));
        dv = sqrt((vx[3] - vx[2]) * (vx[3] - vx[2]) + (vy[3] - vy[2]) * (vy[3] - vy[2]) +
                  (vz[3] - vz[2]) * (vz[3] - vz[2]));
        jump = fmax(jump, du);
        slope = fmax(slope, dv / (2e-3 * dph));
        umax = fmax(umax, sqrt(vx[0] * vx[0] + vy[0] * vy[0] + vz[0] * vz[0]));
    }
    {
        /* across the axis in the polar cap (beyond the first ring, where phi is singular):
           (x, +-eps, 0) and (x, 0, +-eps) at 0.3 spacings from the wall */
        const double r = 1.0 - 0.3 * geom.spacing, ct = 0.5 * (geom.ring_x[0] + (geom.ring_x[0] < 0 ? -1.0 : 1.0));
        double cap = 0.0;
        for (k = 0; k < 4; k++) {
            tx[k] = r * ct;
            ty[k] = k == 0 ? eps : k == 1 ? -eps : 0.0;
            tz[k] = k == 2 ? eps : k == 3 ? -eps : 0.0;
            vx[k] = vy[k] = vz[k] = 0.0;
        }
        SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 4, tx, ty, tz, vx, vy, vz));
        for (k = 1; k < 4; k++)
            cap = fmax(cap, sqrt((vx[k] - vx[0]) * (vx[k] - vx[0]) + (vy[k] - vy[0]) * (vy[k] - vy[0]) +
                                 (vz[k] - vz[0]) * (vz[k] - vz[0])));
        print_message("plain wall field across the axis in the polar cap: largest change %.2e\n", cap);
        assert_true(cap < 1e-6 * umax);
    }
    print_message("plain wall field at 0.3 h: largest change across a node-cell boundary %.2e "
                  "(|u| %.2e, |du/dphi| %.2e)\n", jump, umax, slope);
    /* continuous: the change over 2 eps is what the slope gives, not an O(1) fraction of |u| */
    assert_true(jump < 1e-6 * umax);
    assert_true(jump < 10.0 * slope * 2.0 * eps + 1e-14 * umax);
}

/* ---- off-centre point force: convergence to a fine-grid answer ---------------------- */

static void offcentre_force_convergence(void **state)
{
    static const int grids[4] = {12, 16, 24, 48};
    static double ref[3][20];
    double err[3], fxs[20], fys[20], fzs[20];
    skein_point_force pf[2];
    int k;
    size_t i;
    (void)state;
    pf_set(&pf[0], 0.4, 0.2, -0.1, 0.0, 0.0, 1.0);
    pf_set(&pf[1], -0.3, 0.0, 0.35, 1.0, -0.5, 0.0);
    rng_s = 31;
    random_points(20, 1.0, 1.0, 1.0, 0.75, fxs, fys, fzs);
    for (k = 3; k >= 0; k--) {
        double e = 0, umax = 0;
        SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 1.0, grids[k], 2 * grids[k]));
        SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
        confined_flow(2, pf, 1.0, 20, fxs, fys, fzs, ux, uy, uz);
        for (i = 0; i < 20; i++) {
            if (k == 3) {
                ref[0][i] = ux[i]; ref[1][i] = uy[i]; ref[2][i] = uz[i];
                continue;
            }
            e = fmax(e, sqrt((ux[i] - ref[0][i]) * (ux[i] - ref[0][i]) + (uy[i] - ref[1][i]) * (uy[i] - ref[1][i]) +
                             (uz[i] - ref[2][i]) * (uz[i] - ref[2][i])));
            umax = fmax(umax, sqrt(ref[0][i] * ref[0][i] + ref[1][i] * ref[1][i] + ref[2][i] * ref[2][i]));
        }
        if (k < 3)
            err[k] = e / umax;
    }
    print_message("off-centre point forces vs 4608-node solution: %.2e %.2e %.2e (288, 512, 1152 nodes)\n",
                  err[0], err[1], err[2]);
    assert_true(err[2] < err[1] && err[1] < err[0]);
    assert_true(err[2] < 5e-5);
}

/* ---- reciprocity ------------------------------------------------------------------------ */

static double reciprocity_error(void)
{
    const double a[3] = {0.35 * geom.axes[0], 0.2 * geom.axes[1], -0.1 * geom.axes[2]};
    const double b[3] = {-0.3 * geom.axes[0], -0.25 * geom.axes[1], 0.3 * geom.axes[2]};
    double Gab[3][3], Gba[3][3], e = 0, gmax = 0;
    skein_point_force pf;
    int i, j;
    for (j = 0; j < 3; j++) {
        double f[3] = {0, 0, 0}, u0, u1, u2;
        f[j] = 1.0;
        pf_set(&pf, b[0], b[1], b[2], f[0], f[1], f[2]);
        confined_flow(1, &pf, 1.0, 1, &a[0], &a[1], &a[2], &u0, &u1, &u2);
        Gab[0][j] = u0; Gab[1][j] = u1; Gab[2][j] = u2;
        pf_set(&pf, a[0], a[1], a[2], f[0], f[1], f[2]);
        confined_flow(1, &pf, 1.0, 1, &b[0], &b[1], &b[2], &u0, &u1, &u2);
        Gba[0][j] = u0; Gba[1][j] = u1; Gba[2][j] = u2;
    }
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            e = fmax(e, fabs(Gab[i][j] - Gba[j][i]));
            gmax = fmax(gmax, fabs(Gab[i][j]));
        }
    return e / gmax;
}

static void reciprocity(void **state)
{
    static const long nodes[2] = {1152, 3200};
    double e[2][3];
    int k, nr, na;
    (void)state;
    egg_profile(2.0, 1.0);
    for (k = 0; k < 2; k++) {
        grid_for(0, nodes[k], &nr, &na);
        SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 1.0, nr, na));
        SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
        e[k][0] = reciprocity_error();
        grid_for(1, nodes[k], &nr, &na);
        SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, nr, na));
        SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
        e[k][1] = reciprocity_error();
        grid_for(2, nodes[k], &nr, &na);
        SKEIN_ASSERT_OK(skein_wall_geom_revolution(&geom, EGG_NP, egg_x, egg_r, 1.0, nr, na));
        SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
        e[k][2] = reciprocity_error();
        print_message("reciprocity |G(x,y) - G(y,x)^T| / max|G| (~%ld nodes): sphere %.2e, spheroid 2:1 %.2e, egg %.2e\n",
                      nodes[k], e[k][0], e[k][1], e[k][2]);
    }
    for (k = 0; k < 3; k++)
        assert_true(e[1][k] < 0.5 * e[0][k]);  /* converges with the grid */
    assert_true(e[1][0] < 2e-5);
    assert_true(e[1][1] < 5e-4);
    assert_true(e[1][2] < 1e-3);
}

/* ---- flux and no-slip ---------------------------------------------------------------- */

static void zero_flux_and_no_slip(void **state)
{
    skein_point_force pf[2];
    double flux, fq, umax = 0, wmax = 0, mid = 0, iflux = 0;
    size_t i, n;
    int a, m;
    int nr, na;
    (void)state;
    grid_for(1, 1152, &nr, &na);
    SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, nr, na));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    n = geom.n;
    pf_set(&pf[0], 0.5, 0.2, 0.1, 1.0, 0.3, -0.2);
    pf_set(&pf[1], -0.8, -0.1, 0.3, 0.0, 1.0, 0.5);
    pf[1].torque[0] = 0.5;
    px[0] = py[0] = pz[0] = 0.0;
    confined_flow(2, pf, 1.0, 1, px, py, pz, ux, uy, uz);
    for (i = 0; i < n; i++) {
        umax = fmax(umax, sqrt(wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]));
    }
    SKEIN_ASSERT_OK(skein_wall_flux(&geom, qx, qy, qz, &fq));
    SKEIN_ASSERT_OK(skein_wall_flux(&geom, wx, wy, wz, &flux));
    print_message("flux of the density int n.q dS = %.2e, discrete flux of the data %.2e "
                  "(area %.3g, |u_other| max %.3g)\n", fq, flux, geom.area, umax);
    assert_true(fabs(fq) < 1e-5 * umax * geom.area);
    /* at the nodes: residual of the discrete system */
    {
        static double tx[MAXN], ty[MAXN], tz[MAXN], vx[MAXN], vy[MAXN], vz[MAXN];
        memcpy(tx, geom.x, n * sizeof *tx);
        memcpy(ty, geom.y, n * sizeof *ty);
        memcpy(tz, geom.z, n * sizeof *tz);
        memset(vx, 0, sizeof vx); memset(vy, 0, sizeof vy); memset(vz, 0, sizeof vz);
        SKEIN_ASSERT_OK(skein_point_force_velocity(2, pf, 0.0, 1.0, n, tx, ty, tz, vx, vy, vz));
        SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, n, tx, ty, tz, vx, vy, vz));
        for (i = 0; i < n; i++)
            wmax = fmax(wmax, sqrt(vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]));
        SKEIN_ASSERT_OK(skein_wall_flux(&geom, vx, vy, vz, &flux));
    }
    print_message("wall nodes: max |u| = %.2e, flux of u = %.2e (|u_other| max %.3g)\n", wmax, flux, umax);
    /* the total velocity at the nodes is exactly -n_i (int n.q): the flux residue */
    assert_true(wmax < 1e-5 * umax);
    SKEIN_ASSERT_NEAR(wmax, fabs(fq), 1e-12);
    /* between the nodes on the wall surface (mid-azimuth, on the exact spheroid) */
    for (a = 0, m = 0; a < 24; a++, m += 7) {
        double t = cos(PI * (a + 0.5) / 24), ph = 2 * PI * (m + 0.5) / na, s = sqrt(1 - t * t);
        px[a] = 2.0 * t; py[a] = s * cos(ph); pz[a] = s * sin(ph);
    }
    confined_flow(2, pf, 1.0, 24, px, py, pz, ux, uy, uz);
    for (a = 0; a < 24; a++)
        mid = fmax(mid, sqrt(ux[a] * ux[a] + uy[a] * uy[a] + uz[a] * uz[a]));
    print_message("wall points between nodes: max |u| / max |u_other| = %.2e\n", mid / umax);
    /* documented limitation: smooth quadrature on the wall itself between nodes */
    assert_true(mid < 0.15 * umax);
    /* flux of the computed flow through an interior surface (independent fine quadrature:
       spheroid 1.6 x 0.8 inside the 2 x 1 wall, enclosing both forces, GL 40 x 80) */
    {
        static skein_wall_geom inner;
        static double vx[3200], vy[3200], vz[3200];
        SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&inner, 1.6, 0.8, 40, 80));
        confined_flow(2, pf, 1.0, inner.n, inner.x, inner.y, inner.z, vx, vy, vz);
        SKEIN_ASSERT_OK(skein_wall_flux(&inner, vx, vy, vz, &iflux));
    }
    print_message("flux of the computed flow through an inner spheroid: %.2e (area*|u| %.3g)\n",
                  iflux, 4 * PI * 0.81 * umax);
    assert_true(fabs(iflux) < 1e-5 * 4 * PI * 0.81 * umax);
}

/* ---- solver paths agree ---------------------------------------------------------------- */

static void axi_dense_gmres_agree(void **state)
{
    static double ax_[MAXN], ay_[MAXN], az_[MAXN];
    skein_point_force pf;
    double d1 = 0, d2 = 0, qm = 0, res = 0;
    size_t i, n;
    (void)state;
    SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 1.5, 1.0, 12, 24));
    n = geom.n;
    pf_set(&pf, 0.3, 0.2, -0.2, 0.4, -1.0, 0.3);
    pf.torque[2] = 0.7;
    memset(wx, 0, n * sizeof *wx); memset(wy, 0, n * sizeof *wy); memset(wz, 0, n * sizeof *wz);
    SKEIN_ASSERT_OK(skein_point_force_velocity(1, &pf, 0.0, 1.0, n, geom.x, geom.y, geom.z, wx, wy, wz));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, ax_, ay_, az_, &work));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_DENSE, &dense, &work));
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work));
    for (i = 0; i < n; i++) {
        d1 = fmax(d1, fmax(fabs(qx[i] - ax_[i]), fmax(fabs(qy[i] - ay_[i]), fabs(qz[i] - az_[i]))));
        qm = fmax(qm, fmax(fabs(qx[i]), fmax(fabs(qy[i]), fabs(qz[i]))));
    }
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_GMRES, NULL, &work));
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work));
    for (i = 0; i < n; i++)
        d2 = fmax(d2, fmax(fabs(qx[i] - ax_[i]), fmax(fabs(qy[i] - ay_[i]), fabs(qz[i] - az_[i]))));
    /* residual of the AXI solution in the discrete operator */
    SKEIN_ASSERT_OK(skein_wall_apply(&geom, ax_, ay_, az_, ux, uy, uz));
    for (i = 0; i < n; i++)
        res = fmax(res, fabs(ux[i] + wx[i]));
    print_message("same grid (288 nodes): |q_axi - q_dense| / |q| = %.2e, |q_axi - q_gmres| / |q| = %.2e "
                  "(%d GMRES its), axi residual %.2e\n", d1 / qm, d2 / qm, solver.last.iterations, res);
    assert_true(d1 < 1e-12 * qm);
    assert_true(d2 < 1e-10 * qm);
    assert_true(solver.last.iterations < 100);
    /* odd azimuth count (no Nyquist mode): AXI still equals DENSE */
    SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 1.3, 1.0, 9, 15));
    n = geom.n;
    memset(wx, 0, n * sizeof *wx); memset(wy, 0, n * sizeof *wy); memset(wz, 0, n * sizeof *wz);
    SKEIN_ASSERT_OK(skein_point_force_velocity(1, &pf, 0.0, 1.0, n, geom.x, geom.y, geom.z, wx, wy, wz));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, ax_, ay_, az_, &work));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_DENSE, &dense, &work));
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work));
    for (d1 = 0, qm = 0, i = 0; i < n; i++) {
        d1 = fmax(d1, fmax(fabs(qx[i] - ax_[i]), fmax(fabs(qy[i] - ay_[i]), fabs(qz[i] - az_[i]))));
        qm = fmax(qm, fmax(fabs(qx[i]), fmax(fabs(qy[i]), fabs(qz[i]))));
    }
    print_message("odd azimuth count (9 x 15): |q_axi - q_dense| / |q| = %.2e\n", d1 / qm);
    assert_true(d1 < 1e-12 * qm);
    /* unsupported combinations */
    {
        static skein_wall_geom tri;
        SKEIN_ASSERT_OK(skein_wall_geom_ellipsoid(&tri, 2.0, 1.2, 0.9, 12, 24));
        assert_int_equal(skein_wall_setup(&solver, &tri, SKEIN_WALL_AXI, NULL, &work), SKEIN_ERR_UNSUPPORTED);
        assert_int_equal(skein_wall_setup(&solver, &tri, SKEIN_WALL_DENSE, NULL, &work), SKEIN_ERR_UNSUPPORTED);
    }
    solver.ready = 0;
    assert_int_equal(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work), SKEIN_ERR_STATE);
}

/* Triaxial ellipsoid (dense LU and GMRES): the exterior-Stokeslet exact solution. */
static void triaxial_ellipsoid_exact(void **state)
{
    double e1, e2, eg;
    (void)state;
    SKEIN_ASSERT_OK(skein_wall_geom_ellipsoid(&geom, 2.0, 1.3, 1.0, 10, 20));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_DENSE, &dense, &work));
    e1 = exterior_error(0.7, 100);
    SKEIN_ASSERT_OK(skein_wall_geom_ellipsoid(&geom, 2.0, 1.3, 1.0, 18, 36));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_DENSE, &dense, &work));
    e2 = exterior_error(0.7, 100);
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_GMRES, NULL, &work));
    eg = exterior_error(0.7, 100);
    print_message("triaxial ellipsoid 2:1.3:1 exterior-Stokeslet exact: dense %.2e (200 nodes), "
                  "%.2e (648 nodes); GMRES %.2e (%d its)\n", e1, e2, eg, solver.last.iterations);
    /* order in the spacing h ~ n^-1/2: 3.9 (5.4e-2 -> 3.2e-3 with the nearest-node subtraction,
       3.2e-2 -> 3.2e-3 with the interpolated one: the coarse grid gained, the fine is unchanged) */
    assert_true(log(e1 / e2) / log(sqrt(648.0 / 200.0)) > 3.5);
    assert_true(e2 < 1e-2);
    assert_true(fabs(eg - e2) < 1e-8);
}

/* ---- determinism --------------------------------------------------------------------- */

static void threads_bit_identical(void **state)
{
    static double q1[3][MAXN], u1[3][MAXN];
    skein_point_force pf;
    size_t i, n;
    (void)state;
    pf_set(&pf, 0.1, -0.2, 0.3, 1.0, 0.5, -0.5);
    SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, 20, 40));
    n = geom.n;
    rng_s = 3;
    random_points(NT, 2.0, 1.0, 1.0, 0.9, px, py, pz);
    SKEIN_ASSERT_OK(skein_port_set_threads(1));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    confined_flow(1, &pf, 1.0, NT, px, py, pz, ux, uy, uz);
    memcpy(q1[0], qx, n * sizeof *qx); memcpy(q1[1], qy, n * sizeof *qy); memcpy(q1[2], qz, n * sizeof *qz);
    memcpy(u1[0], ux, NT * sizeof *ux); memcpy(u1[1], uy, NT * sizeof *uy); memcpy(u1[2], uz, NT * sizeof *uz);
    if (skein_port_set_threads(2) != SKEIN_OK) {
        print_message("port without threads (null port): 2-thread comparison skipped\n");
        skip();
    }
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AXI, NULL, &work));
    confined_flow(1, &pf, 1.0, NT, px, py, pz, ux, uy, uz);
    assert_memory_equal(q1[0], qx, n * sizeof *qx);
    assert_memory_equal(q1[1], qy, n * sizeof *qy);
    assert_memory_equal(q1[2], qz, n * sizeof *qz);
    assert_memory_equal(u1[0], ux, NT * sizeof *ux);
    assert_memory_equal(u1[1], uy, NT * sizeof *uy);
    assert_memory_equal(u1[2], uz, NT * sizeof *uz);
    for (i = 0; i < n; i++)
        assert_true(isfinite(qx[i]));
}

/* Coarse rings (skein_wall_velocity_rings) against the full sum, on a sphere and an AR 2
 * spheroid ring grid: a density with smooth and node-to-node random parts (every azimuthal
 * mode present), targets through the interior, next to the wall (0.995 of the semi-axes)
 * and on the axis. The 2-norm error over the targets must be below tol / 10 and the largest
 * below tol of the largest speed (measured ~tol / 500 and ~tol / 100: docs/validation.md);
 * the levels must skip pairs; on a grid whose n_az is a multiple of the lanes, with a
 * tolerance so small that no level serves an off-axis target, the sums are the full ones bit
 * for bit; rings of another geometry are refused. */
static skein_wall_rings rings;
static double vx_[MAXN], vy_[MAXN], vz_[MAXN];

static void coarse_rings_meet_tol(void **state)
{
    int shape;
    size_t i0;
    (void)state;
    for (shape = 0; shape < 2; shape++) {
        const double a = shape ? 2.0 : 1.0, b = 1.0;
        const int nt = 600;
        double tol, e2 = 0, m2 = 0, emax = 0, umax = 0;
        int nr, na;
        size_t i;
        if (shape)
            grid_for(1, 3000, &nr, &na);
        else
            SKEIN_ASSERT_OK(skein_wall_ring_grid(3000, &nr, &na));
        SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 1.04 * a, 1.04 * b, nr, na));
        rng_s = 7 + (unsigned long)shape;
        for (i = 0; i < geom.n; i++) {
            qx[i] = sin(2.0 * geom.x[i]) + 0.3 * (urand() - 0.5);
            qy[i] = cos(geom.y[i] + geom.z[i]) + 0.3 * (urand() - 0.5);
            qz[i] = geom.x[i] * geom.y[i] + 0.3 * (urand() - 0.5);
        }
        random_points(400, a, b, b, 0.99, px, py, pz);
        for (i = 400; i < 550; i++) { /* next to the wall */
            const double th = PI * urand(), ph = 2 * PI * urand();
            px[i] = 0.995 * a * cos(th);
            py[i] = 0.995 * b * sin(th) * cos(ph);
            pz[i] = 0.995 * b * sin(th) * sin(ph);
        }
        for (i = 550; i < (size_t)nt; i++) { /* on and near the axis */
            px[i] = a * (2.0 * urand() - 1.0) * 0.95;
            py[i] = i % 2 ? 0.0 : 1e-3 * urand();
            pz[i] = 0.0;
        }
        memset(ux, 0, sizeof ux); memset(uy, 0, sizeof uy); memset(uz, 0, sizeof uz);
        memset(vx_, 0, sizeof vx_); memset(vy_, 0, sizeof vy_); memset(vz_, 0, sizeof vz_);
        SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, (size_t)nt, px, py, pz, ux, uy, uz));
        tol = 1e-7;
        SKEIN_ASSERT_OK(skein_wall_rings_setup(&geom, tol, &rings));
        assert_true(rings.levels >= 2);
        SKEIN_ASSERT_OK(skein_wall_velocity_rings(&geom, &rings, qx, qy, qz, (size_t)nt, px, py,
                                                  pz, vx_, vy_, vz_));
        for (i = 0; i < (size_t)nt; i++) {
            const double dx = vx_[i] - ux[i], dy = vy_[i] - uy[i], dz = vz_[i] - uz[i];
            const double d2 = dx * dx + dy * dy + dz * dz;
            const double u2 = ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i];
            e2 += d2;
            m2 += u2;
            emax = fmax(emax, sqrt(d2));
            umax = fmax(umax, sqrt(u2));
        }
        print_message("coarse rings, %s %d x %d, tol %.0e: levels %d, pairs %.3f of the full "
                      "sum, error 2-norm %.2e, largest %.2e of max |u|\n",
                      shape ? "spheroid AR 2" : "sphere", nr, na, tol, rings.levels,
                      rings.pairs / ((double)nt * (double)geom.n), sqrt(e2 / m2), emax / umax);
        assert_true(sqrt(e2 / m2) <= 0.1 * tol);
        assert_true(emax <= tol * umax);
        assert_true(rings.pairs < 0.8 * (double)nt * (double)geom.n);
    }
    /* no level for an off-axis target: the full sums, bit for bit (n_az = 64, the first 550
     * targets, none on the axis) */
    SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.08, 1.04, 32, 64));
    for (i0 = 0; i0 < geom.n; i0++) {
        qx[i0] = sin(geom.x[i0]) + 0.1 * (urand() - 0.5);
        qy[i0] = cos(geom.y[i0]);
        qz[i0] = geom.z[i0] + 0.1 * (urand() - 0.5);
    }
    memset(ux, 0, sizeof ux); memset(uy, 0, sizeof uy); memset(uz, 0, sizeof uz);
    memset(vx_, 0, sizeof vx_); memset(vy_, 0, sizeof vy_); memset(vz_, 0, sizeof vz_);
    SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 550, px, py, pz, ux, uy, uz));
    SKEIN_ASSERT_OK(skein_wall_rings_setup(&geom, 1e-300, &rings));
    assert_true(rings.levels >= 1);
    SKEIN_ASSERT_OK(skein_wall_velocity_rings(&geom, &rings, qx, qy, qz, 550, px, py, pz, vx_, vy_,
                                              vz_));
    assert_memory_equal(vx_, ux, 550 * sizeof *ux);
    assert_memory_equal(vy_, uy, 550 * sizeof *uy);
    assert_memory_equal(vz_, uz, 550 * sizeof *uz);
    /* rings of another geometry with the same grid */
    SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, 32, 64));
    assert_int_equal(skein_wall_velocity_rings(&geom, &rings, qx, qy, qz, 550, px, py, pz, vx_,
                                               vy_, vz_), SKEIN_ERR_STATE);
    assert_int_equal(skein_wall_rings_setup(&geom, 0.0, &rings), SKEIN_ERR_ARG);
    assert_int_equal(skein_wall_rings_setup(NULL, 1e-7, &rings), SKEIN_ERR_ARG);
}

static int setup_threads(void **state)
{
    (void)state;
    skein_port_set_threads(2); /* the null port stays serial: fine */
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(geometry_area_volume),
        cmocka_unit_test(double_layer_identity),
        cmocka_unit_test(oseen_point_force_centre),
        cmocka_unit_test(rotlet_centre),
        cmocka_unit_test(exterior_stokeslet_convergence),
        cmocka_unit_test(near_wall_accuracy),
        cmocka_unit_test(plain_field_continuous_near_wall),
        cmocka_unit_test(offcentre_force_convergence),
        cmocka_unit_test(reciprocity),
        cmocka_unit_test(zero_flux_and_no_slip),
        cmocka_unit_test(axi_dense_gmres_agree),
        cmocka_unit_test(triaxial_ellipsoid_exact),
        cmocka_unit_test(coarse_rings_meet_tol),
        cmocka_unit_test(threads_bit_identical),
    };
    return cmocka_run_group_tests_name("wall", tests, setup_threads, 0);
}
