/* Active carpet: quadrature, the closed-form toroidal flows of an offset sphere in a no-slip
 * sphere, the concentric-spheres drag and torque (Happel & Brenner), no slip and zero flux on
 * the wall, the linear growth rate of the twister mode, conventions (swirl_z turns the fluid
 * about +z), |P| = 1, determinism over thread counts and the error codes. Derivations and the
 * measured numbers: docs/validation.md (carpet section). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_test.h"
#include "carpet_swirl.h"

#define PI_ 3.14159265358979323846

static skein_carpet C;
static skein_carpet_work W;
/* the dense LU of the largest grid here (20 + 12 rings), whatever the preset */
#define SYS_LEN SKEIN_CARPET_SYSTEM_DOUBLES(800, 288)
static double SYS[SYS_LEN];
static double fx[SKEIN_MAX_CARPET_NODES], fy[SKEIN_MAX_CARPET_NODES], fz[SKEIN_MAX_CARPET_NODES];

static void sphere_params(skein_carpet_params *p, int rings)
{
    skein_carpet_params_default(p);
    p->wall_rings = rings;
}

/* Prolate cell 1.5 x 1 x 1, wall rings 20, a nucleus of radius r at (x, y, 0) with 10 rings. */
static void prolate_params(skein_carpet_params *p, double x, double y, double r)
{
    skein_carpet_params_default(p);
    p->shape = SKEIN_CARPET_SPHEROID;
    p->axes[0] = 1.5;
    p->axes[1] = p->axes[2] = 1.0;
    p->wall_rings = 20;
    p->has_nucleus = 1;
    p->nucleus_center[0] = x;
    p->nucleus_center[1] = y;
    p->nucleus_radius = r;
    p->nucleus_rings = 10;
}

/* ---- quadrature ---------------------------------------------------------------------- */

static void gauss_legendre_is_exact(void **state)
{
    double x[20], w[20];
    int k, i;
    (void)state;
    SKEIN_ASSERT_OK(skein_quad_gauss_legendre(10, x, w));
    for (k = 0; k <= 19; k++) {
        double s = 0.0, exact = (k % 2) ? 0.0 : 2.0 / (k + 1);
        for (i = 0; i < 10; i++)
            s += w[i] * pow(x[i], k);
        SKEIN_ASSERT_NEAR(s, exact, 1e-14);
    }
    assert_int_equal(skein_quad_gauss_legendre(0, x, w), SKEIN_ERR_ARG);
}

static void ring_grid_areas_and_curvature(void **state)
{
    static double w[4000], K[4000], H[4000], x[4000], nx[4000];
    double ax[3] = {1.7, 1.0, 1.0}, tri[3] = {1.5, 1.1, 0.8};
    double A = 0, GK = 0, e, exact;
    int i;
    (void)state;
    /* prolate spheroid area 2 pi b^2 (1 + a asin(e) / (b e)) */
    SKEIN_ASSERT_OK(skein_quad_ring_ellipsoid(ax, NULL, 24, 48, -1.0, x, NULL, NULL, nx, NULL, NULL, w, H, K));
    for (i = 0; i < 24 * 48; i++) {
        A += w[i];
        GK += w[i] * K[i];
    }
    e = sqrt(1.0 - 1.0 / (1.7 * 1.7));
    exact = 2.0 * PI_ * (1.0 + 1.7 * asin(e) / e);
    SKEIN_ASSERT_NEAR(A, exact, 1e-12 * exact);
    SKEIN_ASSERT_NEAR(GK, 4.0 * PI_, 1e-10); /* Gauss-Bonnet */
    assert_true(nx[0] * x[0] < 0); /* sign -1: inward */
    /* triaxial: Gauss-Bonnet again, and the mean curvature of a sphere */
    A = GK = 0;
    SKEIN_ASSERT_OK(skein_quad_ring_ellipsoid(tri, NULL, 32, 64, 1.0, NULL, NULL, NULL, NULL, NULL, NULL, w, H, K));
    for (i = 0; i < 32 * 64; i++)
        GK += w[i] * K[i];
    SKEIN_ASSERT_NEAR(GK, 4.0 * PI_, 1e-8);
    ax[0] = ax[1] = ax[2] = 2.0;
    SKEIN_ASSERT_OK(skein_quad_ring_ellipsoid(ax, NULL, 6, 12, 1.0, NULL, NULL, NULL, NULL, NULL, NULL, w, H, K));
    SKEIN_ASSERT_NEAR(H[7], 0.5, 1e-14);
    SKEIN_ASSERT_NEAR(K[7], 0.25, 1e-14);
}

/* Harmonic polynomials are spherical harmonics whatever the pole: degree <= lmax passes,
 * degree > lmax is removed. */
static void ring_filter_projects_by_degree(void **state)
{
    static double x[24 * 48], y[24 * 48], z[24 * 48], v[24 * 48], scr[4096];
    const double one[3] = {1, 1, 1};
    double err = 0, rem = 0;
    int i;
    (void)state;
    SKEIN_ASSERT_OK(skein_quad_ring_ellipsoid(one, NULL, 24, 48, 1.0, x, y, z, NULL, NULL, NULL, NULL, NULL, NULL));
    for (i = 0; i < 24 * 48; i++)
        v[i] = 1.0 + x[i] * y[i] * z[i] + (3 * z[i] * z[i] - 1) + x[i];
    SKEIN_ASSERT_OK(skein_quad_ring_filter(24, 48, 3, v, scr));
    for (i = 0; i < 24 * 48; i++)
        err = fmax(err, fabs(v[i] - (1.0 + x[i] * y[i] * z[i] + (3 * z[i] * z[i] - 1) + x[i])));
    assert_true(err < 1e-13);
    for (i = 0; i < 24 * 48; i++) {
        double re = pow(y[i], 5) - 10 * pow(y[i], 3) * z[i] * z[i] + 5 * y[i] * pow(z[i], 4); /* Re (y + iz)^5 */
        v[i] = x[i] + re;
    }
    SKEIN_ASSERT_OK(skein_quad_ring_filter(24, 48, 4, v, scr));
    for (i = 0; i < 24 * 48; i++)
        rem = fmax(rem, fabs(v[i] - x[i]));
    assert_true(rem < 1e-13);
}

/* ---- closed-form toroidal flows ---------------------------------------------------------
 * Forcing f = F Phi_l on the sphere s inside the no-slip sphere R, Phi_l = rhat x grad chi
 * with chi a solid harmonic of degree l: u = A r^l Phi inside s, A = F (s^(1-l) -
 * s^(l+2)/R^(2l+1)) / ((2l+1) mu), and the wall shear d_n u = F (s/R)^(l+2) Phi / mu. */
static void phi_l(int l, double x, double y, double z, double *px, double *py, double *pz)
{
    if (l == 1) { /* chi = z, Phi = -(z x rhat): use +z x rhat (F -> -F) */
        *px = -y;
        *py = x;
        *pz = 0;
    } else { /* chi = x z: x cross grad chi = (x y, z^2 - x^2, -y z) */
        *px = x * y;
        *py = z * z - x * x;
        *pz = -y * z;
    }
}

static void toroidal_errors(int l, int rings, int upsample, double *shear_err, double *flow_err, double *omega_err,
                            double *rigid)
{
    static double px[600], py[600], pz[600], ux[600], uy[600], uz[600];
    skein_carpet_params p;
    skein_carpet_obs o;
    const double F = 1.3, R = 1.0;
    double s, A, e = 0, m = 0, eu = 0, mu_ = 0;
    int i, n = 0;
    sphere_params(&p, rings);
    p.upsample = upsample;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    s = R - p.offset;
    for (i = 0; i < C.nw; i++) {
        phi_l(l, C.sx[i] / s, C.sy[i] / s, C.sz[i] / s, &fx[i], &fy[i], &fz[i]);
        fx[i] *= F;
        fy[i] *= F;
        fz[i] *= F;
    }
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, NULL));
    for (i = 0; i < C.nw; i++) {
        double ex, ey, ez, fac = F * pow(s / R, l + 2);
        phi_l(l, C.wx[i], C.wy[i], C.wz[i], &ex, &ey, &ez);
        e = fmax(e, sqrt(pow(C.dux[i] - fac * ex, 2) + pow(C.duy[i] - fac * ey, 2) + pow(C.duz[i] - fac * ez, 2)));
        m = fmax(m, fac * sqrt(ex * ex + ey * ey + ez * ez));
    }
    /* interior points up to 0.9 s (a golden-spiral set, independent of the grids) */
    for (i = 0; i < 600; i++) {
        double r = 0.9 * s * cbrt((i % 37 + 0.5) / 37.0), ct = 2.0 * fmod(i * 0.6180339887, 1.0) - 1.0,
               ph = 2.399963 * i, st = sqrt(1 - ct * ct);
        px[n] = r * st * cos(ph);
        py[n] = r * st * sin(ph);
        pz[n] = r * ct;
        n++;
    }
    SKEIN_ASSERT_OK(skein_carpet_velocity(&C, (size_t)n, px, py, pz, ux, uy, uz));
    A = F * (pow(s, 1 - l) - pow(s, l + 2) / pow(R, 2 * l + 1)) / (2 * l + 1);
    for (i = 0; i < n; i++) {
        double ex, ey, ez;
        phi_l(l, px[i], py[i], pz[i], &ex, &ey, &ez); /* u = A x cross grad chi */
        eu = fmax(eu, sqrt(pow(ux[i] - A * ex, 2) + pow(uy[i] - A * ey, 2) + pow(uz[i] - A * ez, 2)));
        mu_ = fmax(mu_, A * sqrt(ex * ex + ey * ey + ez * ez));
    }
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    *shear_err = e / m;
    *flow_err = eu / mu_;
    *omega_err = l == 1 ? fabs(o.omega[2] / A - 1.0) + fabs(o.omega[0] / A) + fabs(o.omega[1] / A) : 0.0;
    *rigid = o.rigid_fraction;
}

static void toroidal_l1_rotates_rigidly(void **state)
{
    double es, eu, eo, rig, es0, eu0, eo0, rig0;
    (void)state;
    toroidal_errors(1, 12, 3, &es0, &eu0, &eo0, &rig0);
    toroidal_errors(1, 20, 3, &es, &eu, &eo, &rig);
    print_message("l=1 rings 12: shear %.2e flow %.2e omega %.2e | rings 20: shear %.2e flow %.2e omega %.2e rigid 1-%.1e\n",
                  es0, eu0, eo0, es, eu, eo, 1 - rig);
    assert_true(es < 1e-4 && eu < 2e-5 && eo < 2e-5);
    assert_true(1.0 - rig < 1e-8);
    assert_true(es < es0 / 30 && eu < eu0 / 30); /* spectral convergence, not a fixed floor */
}

static void toroidal_l2_matches_closed_form(void **state)
{
    double es, eu, eo, rig;
    (void)state;
    toroidal_errors(2, 20, 3, &es, &eu, &eo, &rig);
    print_message("l=2 rings 20: shear %.2e flow %.2e\n", es, eu);
    assert_true(es < 1e-4 && eu < 2e-5);
}

/* Upsampling the near-singular S -> D integral is what makes it converge. */
static void upsampling_fixes_near_singular_forcing(void **state)
{
    double es1, eu1, es3, eu3, eo, rig;
    (void)state;
    toroidal_errors(1, 20, 1, &es1, &eu1, &eo, &rig);
    toroidal_errors(1, 20, 3, &es3, &eu3, &eo, &rig);
    print_message("rings 20: upsample 1 shear %.2e flow %.2e | upsample 3 shear %.2e flow %.2e\n", es1, eu1, es3, eu3);
    assert_true(es1 > 1e-3 && es3 < es1 / 100);
}

/* ---- nucleus: sphere a at the centre of the no-slip sphere b ---------------------------
 * Torque on a sphere turning at W: -8 pi mu a^3 W / (1 - lambda^3); drag on a sphere moving
 * at U: -6 pi mu a U K, K = (1 - lambda^5) / (1 - 9/4 lambda + 5/2 lambda^3 - 9/4 lambda^5 +
 * lambda^6), lambda = a/b (Happel & Brenner, Low Reynolds Number Hydrodynamics, 4-22; Haberman
 * & Sayre 1958). */
/* Nucleus a = 0.4 held in the unit sphere (lambda = 0.4, mu = 1.5, rings 16 + 12), no forcing
 * (fx..fz zero); Happel & Brenner's torque for a turn of 0.7 and drag for a translation of 0.3. */
static void concentric_init(int solver, double *T, double *Fd)
{
    const double a = 0.4, lam = 0.4, mu = 1.5;
    skein_carpet_params p;
    int i;
    sphere_params(&p, 16);
    p.solver = solver;
    p.viscosity = mu;
    p.has_nucleus = 1;
    p.nucleus_radius = a;
    p.nucleus_rings = 12;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    for (i = 0; i < C.nw; i++)
        fx[i] = fy[i] = fz[i] = 0.0;
    *T = -8.0 * PI_ * mu * a * a * a * 0.7 / (1.0 - lam * lam * lam);
    *Fd = -6.0 * PI_ * mu * a * 0.3 * (1 - pow(lam, 5)) /
          (1 - 2.25 * lam + 2.5 * pow(lam, 3) - 2.25 * pow(lam, 5) + pow(lam, 6));
}

static void nucleus_concentric_torque_and_drag(void **state)
{
    skein_carpet_obs o;
    double rot[6] = {0, 0, 0, 0, 0, 0.7}, tr[6] = {0.3, 0, 0, 0, 0, 0};
    double T, Fd;
    (void)state;
    concentric_init(SKEIN_CARPET_SOLVER_MFS, &T, &Fd);
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, rot));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    print_message("torque %.12g exact %.12g rel %.2e\n", o.nucleus_torque[2], T, fabs(o.nucleus_torque[2] / T - 1));
    SKEIN_ASSERT_NEAR(o.nucleus_torque[2], T, 1e-6 * fabs(T));
    SKEIN_ASSERT_NEAR(o.nucleus_force[0], 0.0, 1e-9);
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, tr));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    print_message("drag %.12g exact %.12g rel %.2e\n", o.nucleus_force[0], Fd, fabs(o.nucleus_force[0] / Fd - 1));
    SKEIN_ASSERT_NEAR(o.nucleus_force[0], Fd, 1e-5 * fabs(Fd));
    SKEIN_ASSERT_NEAR(o.nucleus_torque[2], 0.0, 1e-9);
}

/* No slip between the nodes (on a different grid) on the wall and on an off-centre nucleus,
 * and zero flux through the wall, for a generic (random) polarity in a prolate cell. */
static void no_slip_and_zero_flux(void **state)
{
    static double x[1200], y[1200], z[1200], nx[1200], ny[1200], nz[1200], w[1200], ux[1200], uy[1200], uz[1200];
    skein_carpet_params p;
    skein_carpet_obs o;
    double umax = 0, flux = 0, area = 0, ax[3] = {1.5, 1.0, 1.0}, na[3];
    int i;
    (void)state;
    prolate_params(&p, 0.6, 0.1, 0.3);
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_set_polarity(&C, SKEIN_CARPET_INIT_SWIRL_Y, 0.0, 3));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    assert_true(o.max_speed > 1e-3);
    /* wall: 17 x 34 grid, none of its rings on the 20-ring grid */
    SKEIN_ASSERT_OK(skein_quad_ring_ellipsoid(ax, NULL, 17, 34, 1.0, x, y, z, nx, ny, nz, w, NULL, NULL));
    SKEIN_ASSERT_OK(skein_carpet_velocity(&C, 17 * 34, x, y, z, ux, uy, uz));
    for (i = 0; i < 17 * 34; i++) {
        umax = fmax(umax, sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i]));
        flux += w[i] * (ux[i] * nx[i] + uy[i] * ny[i] + uz[i] * nz[i]);
        area += w[i];
    }
    print_message("wall: max |u| / max speed %.2e, flux / (area max speed) %.2e\n", umax / o.max_speed,
                  flux / (area * o.max_speed));
    assert_true(umax < 2e-3 * o.max_speed);
    assert_true(fabs(flux) < 1e-5 * area * o.max_speed);
    na[0] = na[1] = na[2] = 0.3;
    SKEIN_ASSERT_OK(skein_quad_ring_ellipsoid(na, p.nucleus_center, 9, 18, 1.0, x, y, z, NULL, NULL, NULL, NULL,
                                              NULL, NULL));
    SKEIN_ASSERT_OK(skein_carpet_velocity(&C, 9 * 18, x, y, z, ux, uy, uz));
    umax = 0;
    for (i = 0; i < 9 * 18; i++)
        umax = fmax(umax, sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i]));
    print_message("nucleus: max |u| / max speed %.2e\n", umax / o.max_speed);
    assert_true(umax < 2e-3 * o.max_speed);
}

/* ---- dynamics -------------------------------------------------------------------------- */

static double growth_rate(double chi)
{
    skein_carpet_params p;
    skein_carpet_obs o;
    double l0 = 0, l1 = 0;
    int s;
    sphere_params(&p, 12);
    p.activity = 2.0;
    p.chi = chi;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_set_polarity(&C, SKEIN_CARPET_INIT_NORMAL, 1e-5, 7));
    for (s = 0; s <= 60; s++) {
        if (s == 20 || s == 60) {
            SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
            double lo = log(sqrt(o.omega[0] * o.omega[0] + o.omega[1] * o.omega[1] + o.omega[2] * o.omega[2]));
            if (s == 20)
                l0 = lo;
            else
                l1 = lo;
        }
        if (s < 60)
            SKEIN_ASSERT_OK(skein_carpet_step(&C, &W, 0.1));
    }
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    assert_true(o.length_error < 1e-14);
    return (l1 - l0) / 4.0;
}

/* gamma_1 = rho (sigma0 - chi k) (s/R)^3 / mu - k (docs/carpet.md) against |Omega|(t). */
static void twister_growth_rate_matches_linear_theory(void **state)
{
    skein_carpet_params p;
    double g0, g1, e0, e1;
    (void)state;
    sphere_params(&p, 12);
    p.activity = 2.0;
    e0 = skein_carpet_toroidal_rate(&p, 1);
    p.chi = 0.5;
    e1 = skein_carpet_toroidal_rate(&p, 1);
    g0 = growth_rate(0.0);
    g1 = growth_rate(0.5);
    print_message("growth rate chi=0: %.6f theory %.6f | chi=0.5: %.6f theory %.6f\n", g0, e0, g1, e1);
    SKEIN_ASSERT_NEAR(g0, e0, 0.01 * fabs(e0));
    SKEIN_ASSERT_NEAR(g1, e1, 0.01 * fabs(e1));
    /* the threshold is where the rate vanishes */
    p.activity = skein_carpet_threshold_activity(&p);
    SKEIN_ASSERT_NEAR(skein_carpet_toroidal_rate(&p, 1), 0.0, 1e-12);
    assert_true(skein_carpet_toroidal_rate(&p, 2) < 0.0);
}

/* Below threshold a perturbed bed relaxes back to the normal. */
static void below_threshold_decays(void **state)
{
    skein_carpet_params p;
    skein_carpet_obs o0, o1;
    int s;
    (void)state;
    sphere_params(&p, 12);
    p.activity = 0.8 * skein_carpet_threshold_activity(&p);
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_set_polarity(&C, SKEIN_CARPET_INIT_NORMAL, 1e-3, 2));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o0));
    for (s = 0; s < 60; s++)
        SKEIN_ASSERT_OK(skein_carpet_step(&C, &W, 0.1));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o1));
    assert_true(o1.mean_tilt < 0.5 * o0.mean_tilt);
}

static void swirl_z_turns_fluid_about_plus_z(void **state)
{
    skein_carpet_params p;
    skein_carpet_obs o;
    (void)state;
    sphere_params(&p, 12);
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_set_polarity(&C, SKEIN_CARPET_INIT_SWIRL_Z, 0.0, 0));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    assert_true(o.omega[2] > 0.0);
    assert_true(fabs(o.omega[0]) < 1e-8 * o.omega[2] && fabs(o.omega[1]) < 1e-8 * o.omega[2]);
    SKEIN_ASSERT_NEAR(o.phi_deg, 90.0, 1e-6);
    SKEIN_ASSERT_OK(skein_carpet_set_polarity(&C, SKEIN_CARPET_INIT_SWIRL_X, 0.0, 0));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    assert_true(o.omega[0] > 0.0);
    SKEIN_ASSERT_NEAR(o.phi_deg, 0.0, 1e-6);
}

/* steps Heun steps from a seeded random bed on 1 and on 2 threads give the same bits of P
 * (skips when a second thread cannot be started). */
static void threads_give_same_bits(const skein_carpet_params *p, int steps, unsigned long seed)
{
    static double p1[3][SKEIN_MAX_CARPET_NODES];
    int t, s, i;
    for (t = 1; t <= 2; t++) {
        if (skein_port_set_threads(t) != SKEIN_OK) {
            skip();
            return;
        }
        SKEIN_ASSERT_OK(skein_carpet_init(&C, p, SYS, SYS_LEN, &W));
        SKEIN_ASSERT_OK(skein_carpet_set_polarity(&C, SKEIN_CARPET_INIT_RANDOM, 0.0, seed));
        for (s = 0; s < steps; s++)
            SKEIN_ASSERT_OK(skein_carpet_step(&C, &W, 0.05));
        for (i = 0; i < C.nw; i++) {
            if (t == 1) {
                p1[0][i] = C.px[i];
                p1[1][i] = C.py[i];
                p1[2][i] = C.pz[i];
            } else {
                assert_true(p1[0][i] == C.px[i] && p1[1][i] == C.py[i] && p1[2][i] == C.pz[i]);
            }
        }
    }
    skein_port_set_threads(0);
}

static void same_bits_for_any_thread_count(void **state)
{
    skein_carpet_params p;
    (void)state;
    sphere_params(&p, 12);
    p.activity = 3.0;
    p.chi = 0.3;
    threads_give_same_bits(&p, 3, 11);
}

static void errors_are_reported(void **state)
{
    skein_carpet_params p;
    double u;
    (void)state;
    sphere_params(&p, 12);
    assert_int_equal(skein_carpet_init(NULL, &p, SYS, SYS_LEN, &W), SKEIN_ERR_ARG);
    p.wall_rings = 1000;
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_LIMIT);
    sphere_params(&p, 12);
    p.offset = 0.6;
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_GEOMETRY);
    sphere_params(&p, 12);
    p.has_nucleus = 1;
    p.nucleus_radius = 0.3;
    p.nucleus_center[2] = 0.65; /* reaches into the carpet */
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_GEOMETRY);
    sphere_params(&p, 12);
    p.viscosity = 0;
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_ARG);
    sphere_params(&p, 12);
    p.upsample = SKEIN_CARPET_MAX_UPSAMPLE + 1;
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_ARG);
    sphere_params(&p, 12);
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    assert_int_equal(skein_carpet_velocity(&C, 1, &u, &u, &u, &u, &u, &u), SKEIN_ERR_STATE);
    assert_int_equal(skein_carpet_step(&C, &W, 0.0), SKEIN_ERR_ARG);
    assert_int_equal(skein_carpet_set_polarity(&C, 99, 0.0, 0), SKEIN_ERR_ARG);
    skein_carpet_deinit(&C);
    skein_carpet_deinit(NULL);
    assert_int_equal(skein_carpet_set_polarity(&C, SKEIN_CARPET_INIT_NORMAL, 0.0, 0), SKEIN_ERR_STATE);
    assert_true(skein_carpet_bytes() == sizeof(skein_carpet));
    assert_true(skein_carpet_work_bytes() == sizeof(skein_carpet_work));
}

/* ---- lifecycle: stability rule, time advance, state bytes, defects ------------------------ */

static void stability_rule_is_the_kernels(void **state)
{
    skein_carpet_params p;
    (void)state;
    sphere_params(&p, 12);
    p.restoring = 10.0;
    SKEIN_ASSERT_NEAR(skein_carpet_max_dt(&p), 0.2, 1e-15);
    p.dt = 0.2; /* k dt = 2: Heun's amplification of the restoring mode reaches 1 */
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_ARG);
    p.dt = 0.19;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    assert_int_equal(skein_carpet_step(&C, &W, 0.2), SKEIN_ERR_ARG);
    SKEIN_ASSERT_OK(skein_carpet_step(&C, &W, 0.19));
    p.restoring = 0.0;
    assert_true(skein_carpet_max_dt(&p) == HUGE_VAL);
    /* a buffer below the run's system is refused */
    sphere_params(&p, 12);
    assert_int_equal(skein_carpet_init(&C, &p, SYS, skein_carpet_system_doubles(&p) - 1, &W), SKEIN_ERR_ARG);
    assert_true(skein_carpet_system_doubles(&p) == (size_t)(3 * 288) * (3 * 288));
}

/* advance: dt steps, the last one shortened, landing exactly on t_stop */
static void advance_lands_on_t_stop(void **state)
{
    skein_carpet_params p;
    (void)state;
    sphere_params(&p, 8);
    p.dt = 0.03;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    while (C.t < 0.1)
        SKEIN_ASSERT_OK(skein_carpet_advance(&C, &W, 0.1));
    assert_true(C.t == 0.1);
    assert_int_equal(C.steps, 4);
    assert_int_equal(skein_carpet_advance(&C, &W, 0.1), SKEIN_ERR_ARG);
    /* 0.1 + 3 x 0.1 is not 0.4 in binary; the landing snaps it */
    p.dt = 0.1;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    while (C.t < 0.3)
        SKEIN_ASSERT_OK(skein_carpet_advance(&C, &W, 0.3));
    assert_true(C.t == 0.3);
    assert_int_equal(C.steps, 3);
}

/* save after 2 steps, 2 more steps; load into a fresh carpet, 2 more steps: same bits */
static void state_save_load_resumes_exactly(void **state)
{
    static unsigned char buf[64 + 4 * 8 * 288];
    static double pa[3][288];
    skein_carpet_params p;
    size_t len;
    int s, i;
    (void)state;
    sphere_params(&p, 12);
    p.activity = 3.0;
    p.chi = 0.3;
    p.initial = SKEIN_CARPET_INIT_RANDOM;
    p.seed = 5;
    p.dt = 0.05;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    len = skein_carpet_state_bytes(&C);
    assert_true(len > 4 * 8 * 288 && len <= sizeof buf);
    for (s = 0; s < 2; s++)
        SKEIN_ASSERT_OK(skein_carpet_advance(&C, &W, 1.0));
    SKEIN_ASSERT_OK(skein_carpet_save(&C, buf, len));
    for (s = 0; s < 2; s++)
        SKEIN_ASSERT_OK(skein_carpet_advance(&C, &W, 1.0));
    for (i = 0; i < C.nw; i++) {
        pa[0][i] = C.px[i];
        pa[1][i] = C.py[i];
        pa[2][i] = C.pz[i];
    }
    p.initial = SKEIN_CARPET_INIT_NORMAL; /* the loaded state replaces whatever init set */
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_load(&C, buf, len));
    assert_int_equal(C.steps, 2);
    for (s = 0; s < 2; s++)
        SKEIN_ASSERT_OK(skein_carpet_advance(&C, &W, 1.0));
    assert_int_equal(C.steps, 4);
    for (i = 0; i < C.nw; i++)
        assert_true(pa[0][i] == C.px[i] && pa[1][i] == C.py[i] && pa[2][i] == C.pz[i]);
    /* errors: length, magic, version, grid, non-finite P; the state is left as it was */
    assert_int_equal(skein_carpet_save(&C, buf, len - 1), SKEIN_ERR_ARG);
    assert_int_equal(skein_carpet_load(&C, buf, len + 1), SKEIN_ERR_ARG);
    SKEIN_ASSERT_OK(skein_carpet_save(&C, buf, len));
    buf[0] ^= 1;
    assert_int_equal(skein_carpet_load(&C, buf, len), SKEIN_ERR_FORMAT);
    buf[0] ^= 1;
    buf[4] ^= 2; /* version */
    assert_int_equal(skein_carpet_load(&C, buf, len), SKEIN_ERR_FORMAT);
    buf[4] ^= 2;
    buf[8] ^= 1; /* nw */
    assert_int_equal(skein_carpet_load(&C, buf, len), SKEIN_ERR_FORMAT);
    buf[8] ^= 1;
    {
        double bad = NAN;
        memcpy(buf + len - sizeof bad, &bad, sizeof bad);
    }
    assert_int_equal(skein_carpet_load(&C, buf, len), SKEIN_ERR_FORMAT);
    assert_int_equal(C.steps, 4);
    skein_carpet_deinit(&C);
    assert_int_equal(skein_carpet_save(&C, buf, len), SKEIN_ERR_STATE);
    assert_true(skein_carpet_state_bytes(&C) == 0);
}

/* swirl about z: P = n only at the two z poles, where it winds once (+1 vortices) */
static void defects_of_a_swirl_are_its_poles(void **state)
{
    skein_carpet_params p;
    skein_analysis_defects d;
    int q;
    (void)state;
    sphere_params(&p, 16);
    p.initial = SKEIN_CARPET_INIT_SWIRL_Z;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_defects(&C, &W, &d));
    print_message("swirl_z defects: %d, (%.3f %.3f %.3f) (%.3f %.3f %.3f)\n", d.count, d.x[0][0], d.x[0][1],
                  d.x[0][2], d.x[1][0], d.x[1][1], d.x[1][2]);
    assert_int_equal(d.count, 2);
    for (q = 0; q < 2; q++) {
        assert_int_equal(d.index[q], 1);
        assert_true(fabs(fabs(d.x[q][2]) - 1.0) < 1e-3 && hypot(d.x[q][0], d.x[q][1]) < 0.05);
    }
    assert_true(d.x[0][2] * d.x[1][2] < 0);
    /* the normal bed has none */
    p.initial = SKEIN_CARPET_INIT_NORMAL;
    p.perturbation = 0.0;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_defects(&C, &W, &d));
    assert_int_equal(d.count, 0);
}

/* Issue 15's closed form (tests/carpet_swirl.h) at rings 20 + 11: the l = 1 amplitude at
 * 2% of c off the nucleus, in the carpet and 1% of R off the wall, and the nucleus torque.
 * Inside the carpet the error is the ring grid's quadrature of the swirl's own l = 1 content
 * (its defects sit at the z poles, off the grid poles): the solver adds less than 10% to it.
 * Paper-size numbers: docs/validation.md (bench_carpet_swirl). */
static void swirl_with_held_nucleus_matches_closed_form(void **state)
{
    skein_carpet_params p;
    skein_carpet_obs o;
    const cs_exact e = cs_closed_form(1.0, 0.1, 0.3, 1.0, 1.0);
    const double rs[4] = {1.02 * 0.3, 0.6, 0.95, 0.99};
    double q = 0.0, eq, err[4], et;
    int i, k;
    (void)state;
    cs_params(&p, 20, 11, 0.1, 0.3, 3);
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    for (k = 0; k < 4; k++) {
        double num = 0.0, ex = cs_amplitude_exact(&e, rs[k]);
        SKEIN_ASSERT_OK(cs_amplitude(&C, rs[k], &num));
        err[k] = fabs(num / ex - 1.0);
    }
    et = fabs(o.nucleus_torque[2] / e.torque - 1.0);
    /* the grid's own l = 1 content of the swirl: int sin(theta_z) dA over S / (pi^2 a^2) */
    for (i = 0; i < C.nw; i++) {
        const double r = sqrt(C.sx[i] * C.sx[i] + C.sy[i] * C.sy[i] + C.sz[i] * C.sz[i]);
        q += C.sw[i] * sqrt(C.sx[i] * C.sx[i] + C.sy[i] * C.sy[i]) / r;
    }
    eq = fabs(q / (CS_PI * CS_PI * e.a * e.a) - 1.0);
    print_message("swirl rings 20+11: A err r=1.02c %.2e, 0.6 %.2e, 0.95 %.2e, 0.99R %.2e, torque %.2e; "
                  "grid quadrature of the forcing %.2e\n", err[0], err[1], err[2], err[3], et, eq);
    assert_true(err[0] < 2e-5 && err[1] < 2e-5 && err[2] < 4e-5 && err[3] < 3e-5 && et < 2e-5);
    assert_true(fabs(et - eq) < 0.1 * eq && fabs(err[1] - eq) < 0.1 * eq);
}

/* The chi fixed point contracts ~100x per iteration down to the round-off floor of the dense
 * solve; with a tolerance below that floor it stops there (fixed_point_floor) instead of
 * failing, and without the floor exit it fails. */
static void fixed_point_stops_at_its_round_off_floor(void **state)
{
    skein_carpet_params p;
    skein_carpet_obs o;
    (void)state;
    sphere_params(&p, 12);
    p.activity = 3.0;
    p.chi = 0.3;
    p.initial = SKEIN_CARPET_INIT_RANDOM;
    p.fixed_point_tol = 1e-300;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    print_message("floor exit: %d iterations, last relative change %.2e\n", o.fixed_point_iters, o.fixed_point_change);
    assert_true(o.fixed_point_change > 0 && o.fixed_point_change <= p.fixed_point_floor);
    assert_true(o.fixed_point_iters > 2 && o.fixed_point_iters < p.fixed_point_max);
    p.fixed_point_floor = 0.0;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    assert_int_equal(skein_carpet_solve(&C, &W), SKEIN_ERR_NO_CONVERGENCE);
}

/* ---- the boundary-integral solver (solver = bie) -------------------------------------- */

static void bie_params(skein_carpet_params *p, int rings, int nrings)
{
    cs_params(p, rings, nrings, 0.1, 0.3, 3);
    p->solver = SKEIN_CARPET_SOLVER_BIE;
}

/* The smooth l = 1 forcing z x rhat (the swirl's l = 1 part, coefficient 1): flow at 2% of c
 * off the nucleus, in the carpet, 1% and 0.1% of R off the wall, the nucleus torque and the
 * wall shear -3 A2 (z x rhat) against the closed form of tests/carpet_swirl.h. */
static void bie_l1_forcing_matches_closed_form(void **state)
{
    static double fb[3 * SKEIN_MAX_CARPET_NODES];
    skein_carpet_params p;
    skein_carpet_obs o;
    const cs_exact e = cs_closed_form(1.0, 0.1, 0.3, 1.0, 8.0 / (3.0 * PI_));
    const double rs[5] = {1.02 * 0.3, 0.6, 0.95, 0.99, 0.999};
    double emax = 0.0, es = 0.0, et;
    int i, k;
    (void)state;
    bie_params(&p, 16, 9);
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(cs_solve_l1(&C, &W, fb));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    for (k = 0; k < 5; k++) {
        double num = 0.0;
        SKEIN_ASSERT_OK(cs_amplitude(&C, rs[k], &num));
        emax = fmax(emax, fabs(num / cs_amplitude_exact(&e, rs[k]) - 1.0));
    }
    et = fabs(o.nucleus_torque[2] / e.torque - 1.0);
    for (i = 0; i < C.nw; i++) {
        const double gx = 3.0 * e.A2 * C.wy[i], gy = -3.0 * e.A2 * C.wx[i]; /* -3 A2 (z x r), R = 1 */
        es = fmax(es, sqrt(pow(C.dux[i] - gx, 2) + pow(C.duy[i] - gy, 2) + C.duz[i] * C.duz[i]) / fabs(3.0 * e.A2));
    }
    print_message("bie l = 1 forcing, rings 16+9: A err %.2e (5 shells), torque %.2e, wall shear %.2e\n", emax, et, es);
    assert_true(emax < 1e-10 && et < 1e-10 && es < 1e-10);
}

/* The unit swirl (issue 15): the error is the grid's own l = 1 content of the swirl; against
 * the closed form of that content the solver's error is far below it. */
static void bie_swirl_matches_its_discrete_l1_content(void **state)
{
    skein_carpet_params p;
    skein_carpet_obs o;
    const cs_exact e = cs_closed_form(1.0, 0.1, 0.3, 1.0, 1.0);
    const double rs[4] = {1.02 * 0.3, 0.6, 0.95, 0.99};
    double g, raw = 0.0, corr = 0.0, et;
    int k;
    (void)state;
    bie_params(&p, 20, 11);
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    g = cs_grid_content_about(&C, e.a, 2);
    for (k = 0; k < 4; k++) {
        double num = 0.0, ex = cs_amplitude_exact(&e, rs[k]);
        SKEIN_ASSERT_OK(cs_amplitude(&C, rs[k], &num));
        raw = fmax(raw, fabs(num / ex - 1.0));
        corr = fmax(corr, fabs(num / (g * ex) - 1.0));
    }
    et = fabs(o.nucleus_torque[2] / (g * e.torque) - 1.0);
    print_message("bie unit swirl, rings 20+11: A err %.2e (grid l = 1 content %.2e), against that content %.2e, "
                  "torque %.2e\n", raw, g - 1.0, corr, et);
    assert_true(corr < 1e-7 && et < 1e-7);
    assert_true(fabs(raw - fabs(g - 1.0)) < 1e-7);
}

/* defect_quadrature = 1 (issue 15's 1e-6 bar): the projection of fbar corrected about the
 * swirl's two +1 defects gives the closed form of the unit swirl itself, not of the grid's
 * l = 1 content (3e-6 at 37 rings without it): < 1e-6 at every shell and for the torque
 * (measured 1e-8 at 20 + 11; bench_carpet_swirl: 8e-11 at 24 rings). A bed without defects
 * takes the plain filter (the same bits). */
static void bie_defect_quadrature_meets_swirl_closed_form(void **state)
{
    skein_carpet_params p;
    skein_carpet_obs o;
    const cs_exact e = cs_closed_form(1.0, 0.1, 0.3, 1.0, 1.0);
    const double rs[4] = {1.02 * 0.3, 0.6, 0.95, 0.99};
    double emax = 0.0, eplain = 0.0, et, om[3];
    int k;
    (void)state;
    bie_params(&p, 20, 11);
    p.defect_quadrature = 1;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    for (k = 0; k < 4; k++) {
        double num = 0.0;
        SKEIN_ASSERT_OK(cs_amplitude(&C, rs[k], &num));
        emax = fmax(emax, fabs(num / cs_amplitude_exact(&e, rs[k]) - 1.0));
    }
    et = fabs(o.nucleus_torque[2] / e.torque - 1.0);
    p.defect_quadrature = 0;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_solve(&C, &W));
    {
        double num = 0.0;
        SKEIN_ASSERT_OK(cs_amplitude(&C, 0.6, &num));
        eplain = fabs(num / cs_amplitude_exact(&e, 0.6) - 1.0);
    }
    print_message("bie unit swirl with defect_quadrature, rings 20+11: A err %.2e (4 shells), torque %.2e; "
                  "plain rule %.2e\n", emax, et, eplain);
    assert_true(emax < 1e-6 && et < 1e-6);
    assert_true(eplain > 1e-5); /* the correction is what meets the bar */
    /* no defects (a normal bed tilted by 1e-4: the finder reports none): the plain filter */
    sphere_params(&p, 12);
    p.activity = 3.0;
    p.perturbation = 1e-4;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    memcpy(om, o.omega, sizeof om);
    p.defect_quadrature = 1;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    assert_memory_equal(om, o.omega, sizeof om);
}

/* Happel & Brenner's concentric spheres: torque of a turning and drag of a translating
 * nucleus (about and along z and x: azimuthal modes 1 and 0). */
static void bie_concentric_torque_and_drag(void **state)
{
    skein_carpet_obs o;
    double rz[6] = {0, 0, 0, 0, 0, 0.7}, rx[6] = {0, 0, 0, 0.7, 0, 0}, tx[6] = {0.3, 0, 0, 0, 0, 0},
           tz[6] = {0, 0, 0.3, 0, 0, 0};
    double T, Fd;
    (void)state;
    concentric_init(SKEIN_CARPET_SOLVER_BIE, &T, &Fd);
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, rz));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    print_message("bie torque z rel %.2e", fabs(o.nucleus_torque[2] / T - 1));
    SKEIN_ASSERT_NEAR(o.nucleus_torque[2], T, 1e-10 * fabs(T));
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, rx));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    print_message(", x %.2e", fabs(o.nucleus_torque[0] / T - 1));
    SKEIN_ASSERT_NEAR(o.nucleus_torque[0], T, 1e-10 * fabs(T));
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, tx));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    print_message("; drag x %.2e", fabs(o.nucleus_force[0] / Fd - 1));
    SKEIN_ASSERT_NEAR(o.nucleus_force[0], Fd, 1e-10 * fabs(Fd));
    SKEIN_ASSERT_NEAR(o.nucleus_torque[2], 0.0, 1e-12);
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, tz));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    print_message(", z %.2e\n", fabs(o.nucleus_force[2] / Fd - 1));
    SKEIN_ASSERT_NEAR(o.nucleus_force[2], Fd, 1e-10 * fabs(Fd));
}

/* A prolate cell with an off-centre nucleus on the axis and a smooth generic forcing: the BIE
 * and the displaced-Stokeslet solver agree on the wall shear and the flow to the MFS's
 * accuracy, and the BIE's flow vanishes on the wall between the nodes. (A random polarity
 * is no comparison: the MFS leaves a slip of 5% of the flow on the wall for it, the BIE 1e-14
 * on the sphere.) */
static void bie_agrees_with_mfs_in_a_prolate_cell(void **state)
{
    static double g[3][SKEIN_MAX_CARPET_NODES], xs[40], ys[40], zs[40], u[2][3][40];
    skein_carpet_params p;
    double dmax = 0.0, gmax = 0.0, du = 0.0, umax = 0.0, wall = 0.0;
    int s, i;
    (void)state;
    prolate_params(&p, 0.5, 0.0, 0.35);
    p.offset = 0.15;
    for (i = 0; i < 40; i++) { /* a ray from 2% of the radius off the nucleus, clear of S */
        const double r = 0.357 + (0.65 - 0.357) * i / 39.0, d = sqrt(0.36 + 0.49 + 0.39 * 0.39);
        xs[i] = 0.5 + r * 0.6 / d;
        ys[i] = r * 0.7 / d;
        zs[i] = r * 0.39 / d;
    }
    for (s = 0; s < 2; s++) {
        p.solver = s ? SKEIN_CARPET_SOLVER_BIE : SKEIN_CARPET_SOLVER_MFS;
        SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
        for (i = 0; i < C.nw; i++) {
            fx[i] = 0.3 + C.sy[i] * C.sz[i];
            fy[i] = C.sx[i] - 0.5 * C.sz[i];
            fz[i] = C.sx[i] * C.sy[i];
        }
        SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, NULL));
        SKEIN_ASSERT_OK(skein_carpet_velocity(&C, 40, xs, ys, zs, u[s][0], u[s][1], u[s][2]));
        for (i = 0; i < C.nw; i++) {
            if (s == 0) {
                g[0][i] = C.dux[i];
                g[1][i] = C.duy[i];
                g[2][i] = C.duz[i];
            } else {
                dmax = fmax(dmax, sqrt(pow(C.dux[i] - g[0][i], 2) + pow(C.duy[i] - g[1][i], 2) +
                                       pow(C.duz[i] - g[2][i], 2)));
                gmax = fmax(gmax, sqrt(g[0][i] * g[0][i] + g[1][i] * g[1][i] + g[2][i] * g[2][i]));
            }
        }
    }
    for (i = 0; i < 40; i++) {
        du = fmax(du, sqrt(pow(u[1][0][i] - u[0][0][i], 2) + pow(u[1][1][i] - u[0][1][i], 2) +
                           pow(u[1][2][i] - u[0][2][i], 2)));
        umax = fmax(umax, sqrt(u[0][0][i] * u[0][0][i] + u[0][1][i] * u[0][1][i] + u[0][2][i] * u[0][2][i]));
    }
    { /* no slip between the nodes: a ring grid of other size on the wall */
        static double x[800], y[800], z[800], ux[800], uy[800], uz[800];
        SKEIN_ASSERT_OK(skein_quad_ring_ellipsoid(p.axes, NULL, 17, 34, -1.0, x, y, z, NULL, NULL, NULL, NULL, NULL, NULL));
        SKEIN_ASSERT_OK(skein_carpet_velocity(&C, 17 * 34, x, y, z, ux, uy, uz));
        for (i = 0; i < 17 * 34; i++)
            wall = fmax(wall, sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i]));
    }
    print_message("bie vs mfs, prolate 20+10 rings: wall shear %.2e, flow %.2e (relative); bie |u| on the wall %.2e\n",
                  dmax / gmax, du / umax, wall / umax);
    assert_true(dmax < 3e-3 * gmax && du < 3e-4 * umax && wall < 1e-6 * umax);
}

/* The BIE needs a cell of revolution about x; same bits for any thread count, also on the
 * coupled-bodies path of an off-axis nucleus. */
static void bie_geometry_and_threads(void **state)
{
    skein_carpet_params p;
    (void)state;
    bie_params(&p, 12, 8);
    p.shape = SKEIN_CARPET_ELLIPSOID;
    p.axes[0] = 1.4;
    p.axes[1] = 1.0;
    p.axes[2] = 0.9;
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_GEOMETRY);
    bie_params(&p, 12, 8);
    p.bie_coupled = 2;
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_ARG);
    bie_params(&p, 12, 8);
    p.chi = 0.3;
    p.restoring = 1.0;
    p.activity = 3.0;
    threads_give_same_bits(&p, 1, 5);
    p.nucleus_center[1] = 0.1;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    assert_int_equal(C.bpair, 1);
    threads_give_same_bits(&p, 1, 5);
}

/* ---- coupled bodies: the nucleus off the axis (solver = bie) ----------------------------- */

static const double pair_motion[6] = {0.05, -0.1, 0.08, 0.2, -0.1, 0.15};

/* The smooth generic forcing of the prolate tests at the tips. */
static void pair_forcing(void)
{
    int i;
    for (i = 0; i < C.nw; i++) {
        fx[i] = 0.3 + C.sy[i] * C.sz[i];
        fy[i] = C.sx[i] - 0.5 * C.sz[i];
        fz[i] = C.sx[i] * C.sy[i];
    }
}

/* Largest |a - b| over n 3-vectors relative to the largest |b|. */
static double rel3(int n, const double *a0, const double *a1, const double *a2, const double *b0, const double *b1,
                   const double *b2)
{
    double d = 0.0, m = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        d = fmax(d, sqrt(pow(a0[i] - b0[i], 2) + pow(a1[i] - b1[i], 2) + pow(a2[i] - b2[i], 2)));
        m = fmax(m, sqrt(b0[i] * b0[i] + b1[i] * b1[i] + b2[i] * b2[i]));
    }
    return d / m;
}

/* Largest |a_k - b_k| of the nucleus force and torque relative to their largest |b_k|. */
static double rel6(const double *a, const double *b)
{
    double d = 0.0, m = 0.0;
    int k;
    for (k = 0; k < 6; k++) {
        d = fmax(d, fabs(a[k] - b[k]));
        m = fmax(m, fabs(b[k]));
    }
    return d / m;
}

/* Figure 6 A's cell on the BIE: prolate 1.5 x 1 x 1 (prolate_params), offset 0.2, nucleus r
 * 0.35 at (0.6, 0, 0.22), off the axis (so the coupled-bodies path). */
static void panel_a_params(skein_carpet_params *p)
{
    prolate_params(p, 0.6, 0.0, 0.35);
    p->nucleus_center[2] = 0.22;
    p->offset = 0.2;
    p->solver = SKEIN_CARPET_SOLVER_BIE;
}

/* Init with p, solve the pair forcing with the rigid nucleus motion: the flow at the n points
 * into u and the nucleus force and torque into ft; the wall shear stays in C.dux.. */
static void pair_solve_observe(const skein_carpet_params *p, int n, const double *xs, const double *ys,
                               const double *zs, double u[3][40], double ft[6])
{
    skein_carpet_obs o;
    int i;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, p, SYS, SYS_LEN, &W));
    pair_forcing();
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, pair_motion));
    SKEIN_ASSERT_OK(skein_carpet_velocity(&C, (size_t)n, xs, ys, zs, u[0], u[1], u[2]));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    for (i = 0; i < 3; i++) {
        ft[i] = o.nucleus_force[i];
        ft[3 + i] = o.nucleus_torque[i];
    }
}

/* The coupled path forced on an on-axis nucleus against the joint per-mode LU of the same
 * discretisation: with every wall node on the near-singular quadrature (bie_near = 100) the
 * two differ by the GMRES tolerance; with the default (plain node sums of the nucleus's flow
 * beyond 6 of its spacings) by that sum's error. Wall shear at the nodes, flow on a ray from
 * 2% of r off the nucleus, nucleus force and torque, with a rigid nucleus motion. */
static void bie_coupled_matches_joint_on_axis(void **state)
{
    static double g[3][SKEIN_MAX_CARPET_NODES], xs[30], ys[30], zs[30], u[3][3][40];
    double ft[3][6], e[2][3] = {{0}};
    skein_carpet_params p;
    int s, i;
    (void)state;
    prolate_params(&p, 0.5, 0.0, 0.35);
    p.solver = SKEIN_CARPET_SOLVER_BIE;
    p.offset = 0.15;
    p.wall_rings = 16;
    p.nucleus_rings = 9;
    for (i = 0; i < 30; i++) {
        const double r = 0.357 + (0.7 - 0.357) * i / 29.0, d = sqrt(0.36 + 0.49 + 0.39 * 0.39);
        xs[i] = 0.5 + r * 0.6 / d;
        ys[i] = r * 0.7 / d;
        zs[i] = r * 0.39 / d;
    }
    for (s = 0; s < 3; s++) {
        p.bie_coupled = s > 0;
        p.bie_near = s == 1 ? 100.0 : 0.0;
        pair_solve_observe(&p, 30, xs, ys, zs, u[s], ft[s]);
        assert_int_equal(C.bpair, s > 0);
        if (s == 0) {
            memcpy(g[0], C.dux, sizeof(double) * C.nw);
            memcpy(g[1], C.duy, sizeof(double) * C.nw);
            memcpy(g[2], C.duz, sizeof(double) * C.nw);
            continue;
        }
        assert_true(C.bgm_iters > 0 && C.bgm_res < 1e-12);
        e[s - 1][0] = rel3(C.nw, C.dux, C.duy, C.duz, g[0], g[1], g[2]);
        e[s - 1][1] = rel3(30, u[s][0], u[s][1], u[s][2], u[0][0], u[0][1], u[0][2]);
        e[s - 1][2] = rel6(ft[s], ft[0]);
    }
    print_message("coupled vs joint, on-axis 16+9 (GMRES %d its): all near: shear %.2e, flow %.2e, F/T %.2e; "
                  "default: %.2e, %.2e, %.2e\n", C.bgm_iters, e[0][0], e[0][1], e[0][2], e[1][0], e[1][1], e[1][2]);
    assert_true(e[0][0] < 1e-10 && e[0][1] < 1e-10 && e[0][2] < 1e-10);
    assert_true(e[1][0] < 1e-7 && e[1][1] < 1e-7 && e[1][2] < 1e-7);
}

/* Lorentz reciprocity for the off-axis nucleus of Figure 6 A's cell: the force and torque of
 * the flow of a stress jump f (nucleus held) on the nucleus, dotted with a rigid motion
 * (U, W), equal the work int_S f . u_UW dS of f on the flow of that motion (no forcing):
 * F.U + T.W = int_S f . u_UW (a property of the exact problem the discretisation does not
 * build in). Plus the no-slip of the coupled solution on another wall grid. */
static void bie_coupled_reciprocity_off_axis(void **state)
{
    static double ux[SKEIN_MAX_CARPET_NODES], uy[SKEIN_MAX_CARPET_NODES], uz[SKEIN_MAX_CARPET_NODES];
    static double x[800], y[800], z[800], wx[800], wy[800], wz[800], f0[3][SKEIN_MAX_CARPET_NODES];
    skein_carpet_params p;
    skein_carpet_obs o;
    double lhs, rhs = 0.0, scale = 0.0, wall = 0.0, umax = 0.0;
    int i;
    (void)state;
    panel_a_params(&p);
    p.wall_rings = 20;
    p.nucleus_rings = 11;
    SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
    assert_int_equal(C.bpair, 1);
    pair_forcing();
    memcpy(f0[0], fx, sizeof(double) * C.nw);
    memcpy(f0[1], fy, sizeof(double) * C.nw);
    memcpy(f0[2], fz, sizeof(double) * C.nw);
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, NULL));
    SKEIN_ASSERT_OK(skein_carpet_observe(&C, &W, &o));
    lhs = 0.0;
    for (i = 0; i < 3; i++) {
        lhs += o.nucleus_force[i] * pair_motion[i] + o.nucleus_torque[i] * pair_motion[3 + i];
        scale += fabs(o.nucleus_force[i] * pair_motion[i]) + fabs(o.nucleus_torque[i] * pair_motion[3 + i]);
    }
    SKEIN_ASSERT_OK(skein_quad_ring_ellipsoid(p.axes, NULL, 17, 34, -1.0, x, y, z, NULL, NULL, NULL, NULL, NULL, NULL));
    SKEIN_ASSERT_OK(skein_carpet_velocity(&C, 17 * 34, x, y, z, wx, wy, wz));
    for (i = 0; i < 17 * 34; i++)
        wall = fmax(wall, sqrt(wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]));
    SKEIN_ASSERT_OK(skein_carpet_velocity(&C, (size_t)C.nw, C.sx, C.sy, C.sz, ux, uy, uz));
    for (i = 0; i < C.nw; i++)
        umax = fmax(umax, sqrt(ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i]));
    memset(fx, 0, sizeof(double) * C.nw);
    memset(fy, 0, sizeof(double) * C.nw);
    memset(fz, 0, sizeof(double) * C.nw);
    SKEIN_ASSERT_OK(skein_carpet_solve_forcing(&C, &W, fx, fy, fz, pair_motion));
    SKEIN_ASSERT_OK(skein_carpet_velocity(&C, (size_t)C.nw, C.sx, C.sy, C.sz, ux, uy, uz));
    for (i = 0; i < C.nw; i++)
        rhs += C.sw[i] * (f0[0][i] * ux[i] + f0[1][i] * uy[i] + f0[2][i] * uz[i]);
    print_message("coupled reciprocity, panel-A nucleus, 20+11: F.U + T.W %.10f, int f.u %.10f, rel %.2e "
                  "(GMRES %d its); slip on a 17x34 wall grid %.2e of the flow on S\n",
                  lhs, rhs, fabs(lhs - rhs) / scale, C.bgm_iters, wall / umax);
    assert_true(fabs(lhs - rhs) < 1e-5 * scale);
    assert_true(wall < 1e-4 * umax);
}

/* bie_inner = 0.01 (inexact GMRES solves inside the chi fixed point) follows the exact path's
 * polarity to round-off over a few Heun steps of Figure 6 A's params, with fewer GMRES
 * iterations (bie_inner = 0.1 does not: its fixed point stops early, 2e-4 off at 2738 + 882). */
static void bie_coupled_inexact_inner_solves(void **state)
{
    static double p0[3][SKEIN_MAX_CARPET_NODES];
    /* chi 0.2, and 0.02 where a warm start already met the loose tolerance (the fixed point
       then stopped on a stale solution before a converged one was required: 1.4e-5) */
    static const double chis[2] = {0.2, 0.02};
    skein_carpet_params p;
    double dp[2] = {0.0, 0.0};
    long its[2][2];
    int pass, k, i, q;
    (void)state;
    panel_a_params(&p);
    p.wall_rings = 16;
    p.nucleus_rings = 9;
    p.activity = 4.0;
    p.dt = 0.1;
    p.initial = SKEIN_CARPET_INIT_SWIRL_X;
    p.bie_inner = 1.0;
    p.chi = chis[0];
    assert_int_equal(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W), SKEIN_ERR_ARG);
    for (q = 0; q < 2; q++) {
        p.chi = chis[q];
        for (pass = 0; pass < 2; pass++) {
            p.bie_inner = pass ? 0.01 : 0.0;
            SKEIN_ASSERT_OK(skein_carpet_init(&C, &p, SYS, SYS_LEN, &W));
            for (k = 0; k < 4; k++)
                SKEIN_ASSERT_OK(skein_carpet_step(&C, &W, 0.1));
            its[q][pass] = C.bgm_total;
            for (i = 0; i < C.nw; i++) {
                if (pass == 0) {
                    p0[0][i] = C.px[i];
                    p0[1][i] = C.py[i];
                    p0[2][i] = C.pz[i];
                } else
                    dp[q] = fmax(dp[q], sqrt(pow(C.px[i] - p0[0][i], 2) + pow(C.py[i] - p0[1][i], 2) +
                                             pow(C.pz[i] - p0[2][i], 2)));
            }
        }
    }
    print_message("bie_inner 0.01, 16+9 rings, 4 steps: chi 0.2: GMRES %ld its against %ld, max |dP| %.2e; "
                  "chi 0.02: %ld against %ld, max |dP| %.2e\n", its[0][1], its[0][0], dp[0], its[1][1], its[1][0],
                  dp[1]);
    assert_true(dp[0] < 1e-9 && dp[1] < 1e-9 && its[0][1] < its[0][0]);
}

/* The off-axis nucleus: the coupled BIE and the displaced Stokeslets agree to the MFS's
 * accuracy (the prolate test above with the nucleus moved off the axis). The MFS is the
 * less accurate of the two here: on the panel-A cell its wall shear changes by 7e-1 (on
 * another wall grid) between 18 and 22 rings and its slip is 2e-3 of the flow, the BIE's
 * changes by 3e-3 and its slip is 7e-6 (docs/data/carpet_bie_pair.txt); measured at 20 + 12
 * rings: wall shear at the nodes 1.0e-2, flow 5.6e-5, force/torque 4.8e-5. */
static void bie_coupled_agrees_with_mfs_off_axis(void **state)
{
    static double g[3][SKEIN_MAX_CARPET_NODES], xs[40], ys[40], zs[40], u[2][3][40];
    skein_carpet_params p;
    double es, eu, ef, ft[2][6];
    int s, i;
    (void)state;
    prolate_params(&p, 0.5, 0.0, 0.35);
    p.nucleus_center[2] = 0.2;
    p.offset = 0.15;
    p.nucleus_rings = 12;
    for (i = 0; i < 40; i++) { /* a ray from 2% of the radius off the nucleus, clear of S */
        const double r = 0.357 + (0.6 - 0.357) * i / 39.0, d = sqrt(0.36 + 0.49 + 0.39 * 0.39);
        xs[i] = 0.5 + r * 0.6 / d;
        ys[i] = r * 0.7 / d;
        zs[i] = 0.2 - r * 0.39 / d;
    }
    for (s = 0; s < 2; s++) {
        p.solver = s ? SKEIN_CARPET_SOLVER_BIE : SKEIN_CARPET_SOLVER_MFS;
        pair_solve_observe(&p, 40, xs, ys, zs, u[s], ft[s]);
        if (s == 0) {
            memcpy(g[0], C.dux, sizeof(double) * C.nw);
            memcpy(g[1], C.duy, sizeof(double) * C.nw);
            memcpy(g[2], C.duz, sizeof(double) * C.nw);
        }
    }
    es = rel3(C.nw, C.dux, C.duy, C.duz, g[0], g[1], g[2]);
    eu = rel3(40, u[1][0], u[1][1], u[1][2], u[0][0], u[0][1], u[0][2]);
    ef = rel6(ft[1], ft[0]);
    print_message("coupled bie vs mfs, off-axis nucleus, 20+12 rings: wall shear %.2e, flow %.2e, F/T %.2e (relative)\n",
                  es, eu, ef);
    assert_true(es < 2e-2 && eu < 3e-4 && ef < 3e-4);
}

/* The coupled path stores one cortex-frame ring table per mirror pair of nucleus collocation
 * points when the nucleus centre has y = 0 (pairs y -> -y) or z = 0 (z -> -z), one per point
 * otherwise: a centre coordinate of 1e-300 instead of 0 (the same geometry to the bit) takes
 * the unpaired layout, which must give the same solution to the GMRES tolerance. Wall shear
 * at the nodes, flow on a ray from 2% of r off the nucleus, nucleus force and torque. */
static void bie_coupled_mirror_pairs_match_unpaired(void **state)
{
    static double g[3][SKEIN_MAX_CARPET_NODES], xs[30], ys[30], zs[30], u[2][3][40];
    double ft[2][6], e[2][2][3];
    skein_carpet_params p;
    int k, s, i, rr;
    (void)state;
    /* 16 wall rings (M = 10, even) and 15 (M = 9, odd: the y-mirror then has collocation
       points on the mirror plane, which pair with themselves) */
    for (rr = 0; rr < 2; rr++)
        for (k = 0; k < 2; k++) {
            /* k = 0: centre (0.5, 0, 0.2), y-mirror; k = 1: (0.5, 0.2, 0), z-mirror */
            for (i = 0; i < 30; i++) {
                const double r = 0.357 + (0.6 - 0.357) * i / 29.0, d = sqrt(0.36 + 0.49 + 0.39 * 0.39);
                xs[i] = 0.5 + r * 0.6 / d;
                ys[i] = (k ? 0.2 : 0.0) - r * 0.7 / d;
                zs[i] = (k ? 0.0 : 0.2) - r * 0.39 / d;
            }
            for (s = 0; s < 2; s++) {
                prolate_params(&p, 0.5, 0.0, 0.35);
                p.solver = SKEIN_CARPET_SOLVER_BIE;
                p.offset = 0.15;
                p.wall_rings = rr ? 15 : 16;
                p.nucleus_rings = 9;
                p.nucleus_center[1] = k ? 0.2 : (s ? 1e-300 : 0.0);
                p.nucleus_center[2] = k ? (s ? 1e-300 : 0.0) : 0.2;
                pair_solve_observe(&p, 30, xs, ys, zs, u[s], ft[s]);
                assert_true(C.bpair && C.bgm_res < 1e-12);
                if (s == 0) {
                    memcpy(g[0], C.dux, sizeof(double) * C.nw);
                    memcpy(g[1], C.duy, sizeof(double) * C.nw);
                    memcpy(g[2], C.duz, sizeof(double) * C.nw);
                }
            }
            e[rr][k][0] = rel3(C.nw, C.dux, C.duy, C.duz, g[0], g[1], g[2]);
            e[rr][k][1] = rel3(30, u[1][0], u[1][1], u[1][2], u[0][0], u[0][1], u[0][2]);
            e[rr][k][2] = rel6(ft[1], ft[0]);
        }
    for (rr = 0; rr < 2; rr++) {
        print_message("coupled mirror pairs vs unpaired, %d+9: y-mirror: shear %.2e, flow %.2e, F/T %.2e; "
                      "z-mirror: %.2e, %.2e, %.2e\n", rr ? 15 : 16, e[rr][0][0], e[rr][0][1], e[rr][0][2],
                      e[rr][1][0], e[rr][1][1], e[rr][1][2]);
        for (k = 0; k < 2; k++)
            assert_true(e[rr][k][0] < 1e-10 && e[rr][k][1] < 1e-10 && e[rr][k][2] < 1e-10);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(gauss_legendre_is_exact),
        cmocka_unit_test(ring_grid_areas_and_curvature),
        cmocka_unit_test(ring_filter_projects_by_degree),
        cmocka_unit_test(toroidal_l1_rotates_rigidly),
        cmocka_unit_test(toroidal_l2_matches_closed_form),
        cmocka_unit_test(upsampling_fixes_near_singular_forcing),
        cmocka_unit_test(nucleus_concentric_torque_and_drag),
        cmocka_unit_test(no_slip_and_zero_flux),
        cmocka_unit_test(twister_growth_rate_matches_linear_theory),
        cmocka_unit_test(below_threshold_decays),
        cmocka_unit_test(swirl_z_turns_fluid_about_plus_z),
        cmocka_unit_test(same_bits_for_any_thread_count),
        cmocka_unit_test(errors_are_reported),
        cmocka_unit_test(stability_rule_is_the_kernels),
        cmocka_unit_test(advance_lands_on_t_stop),
        cmocka_unit_test(state_save_load_resumes_exactly),
        cmocka_unit_test(defects_of_a_swirl_are_its_poles),
        cmocka_unit_test(swirl_with_held_nucleus_matches_closed_form),
        cmocka_unit_test(fixed_point_stops_at_its_round_off_floor),
        cmocka_unit_test(bie_l1_forcing_matches_closed_form),
        cmocka_unit_test(bie_swirl_matches_its_discrete_l1_content),
        cmocka_unit_test(bie_defect_quadrature_meets_swirl_closed_form),
        cmocka_unit_test(bie_concentric_torque_and_drag),
        cmocka_unit_test(bie_agrees_with_mfs_in_a_prolate_cell),
        cmocka_unit_test(bie_geometry_and_threads),
        cmocka_unit_test(bie_coupled_matches_joint_on_axis),
        cmocka_unit_test(bie_coupled_reciprocity_off_axis),
        cmocka_unit_test(bie_coupled_agrees_with_mfs_off_axis),
        cmocka_unit_test(bie_coupled_inexact_inner_solves),
        cmocka_unit_test(bie_coupled_mirror_pairs_match_unpaired),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
