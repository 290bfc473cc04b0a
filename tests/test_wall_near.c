/* Near-wall accuracy of the wall (issue 13), against exact solutions:
 *  - the reference itself: the exact image of a point force in a no-slip sphere by Lamb's
 *    solution (tests/sphere_image.h) against Oseen's centre solution, its own no-slip
 *    residual, and the wall solver far from the wall;
 *  - the Blake image (no slip on its plane) and the wall foot point on every shape;
 *  - point forces 0.04 R from a sphere wall (the fiber bases): image velocity at the source;
 *    and across the 2..4 h transition of the image weight;
 *  - no slip just inside the wall (0.995 R), centred and off-centre forces, with the order;
 *  - near-wall targets on a spheroid, an egg (surface of revolution) and a triaxial
 *    ellipsoid, from exterior-Stokeslet exact solutions, and point forces near their walls
 *    against the same method on a much finer wall;
 *  - the Blake image sum clustered by fiber against the full sum.
 * Measured numbers are printed and recorded in docs/validation.md (near-wall section). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_test.h"
#include "sphere_image.h"

#define PI 3.14159265358979323846
#define MAXN SKEIN_MAX_WALL_NODES
#define NS 400

static skein_wall_geom geom;
static skein_wall_solver solver;
static skein_wall_work work;
static skein_wall_dense dense;
static skein_wall_fine fine;
static sphere_image img_ref;
static double qx[MAXN], qy[MAXN], qz[MAXN], wx[MAXN], wy[MAXN], wz[MAXN];

/* u += free-space Stokeslet of F at s (mu = 1). */
static void stokeslet(const double s[3], const double F[3], const double x[3], double u[3])
{
    SKEIN_ASSERT_OK(skein_stokeslet_sum(1, &x[0], &x[1], &x[2], 1, &s[0], &s[1], &s[2], &F[0],
                                        &F[1], &F[2], 1.0, &u[0], &u[1], &u[2]));
}

static double norm3(const double *v) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static void sphere_grid(double R, long nodes)
{
    int nr, na;
    SKEIN_ASSERT_OK(skein_wall_ring_grid(nodes, &nr, &na));
    SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, R, nr, na));
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AUTO, NULL, &work));
    SKEIN_ASSERT_OK(skein_wall_fine_setup(&geom, &fine));
}

/* Plain path: q from the Stokeslet data, D[q] on the wall grid. */
static void plain_response(const double x0[3], const double F[3], size_t nt, const double *t,
                           double *u)
{
    size_t i;
    memset(wx, 0, geom.n * sizeof *wx);
    memset(wy, 0, geom.n * sizeof *wy);
    memset(wz, 0, geom.n * sizeof *wz);
    SKEIN_ASSERT_OK(skein_stokeslet_sum(geom.n, geom.x, geom.y, geom.z, 1, &x0[0], &x0[1],
                                        &x0[2], &F[0], &F[1], &F[2], 1.0, wx, wy, wz));
    SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work));
    for (i = 0; i < nt; i++) {
        u[3 * i] = u[3 * i + 1] = u[3 * i + 2] = 0.0;
        SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 1, &t[3 * i], &t[3 * i + 1],
                                            &t[3 * i + 2], &u[3 * i], &u[3 * i + 1],
                                            &u[3 * i + 2]));
    }
}

/* Near-wall path: skein_wall_stokeslet_response + fine-grid evaluation + Blake images. */
static void near_response(const double x0[3], const double F[3], size_t nt, const double *t,
                          double *u)
{
    skein_wall_image im[1];
    size_t ni, i;
    SKEIN_ASSERT_OK(skein_wall_stokeslet_response(&solver, &fine, &work, 1, &x0[0], &x0[1],
                                                  &x0[2], &F[0], &F[1], &F[2], 1.0, NULL,
                                                  NULL, NULL, qx, qy, qz, im, &ni));
    for (i = 0; i < nt; i++) {
        double *v = u + 3 * i;
        v[0] = v[1] = v[2] = 0.0;
        SKEIN_ASSERT_OK(skein_wall_velocity_near_images(&geom, &fine, ni, im, 1.0, qx, qy, qz, 1, &t[3 * i],
                                                 &t[3 * i + 1], &t[3 * i + 2], &v[0], &v[1],
                                                 &v[2]));
        SKEIN_ASSERT_OK(skein_wall_image_velocity(ni, im, 1.0, 1, &t[3 * i], &t[3 * i + 1],
                                                  &t[3 * i + 2], &v[0], &v[1], &v[2]));
    }
}

/* ---- the reference ------------------------------------------------------------------- */

static void sphere_image_reference(void **state)
{
    const double R = 5.0, F[3] = {0.3, -0.2, 1.0}, x0[3] = {1.5, 1.0, -1.75};
    const double c0[3] = {0.0, 0.0, 0.0};
    double e_oseen = 0.0, e_wall = 0.0, e_solver = 0.0, umax = 0.0;
    int k;
    (void)state;
    /* centre: Oseen (1927) u = [F/r + (F.x)x/r^3 - 3F/a + (2 r^2 F - (F.x)x)/a^3]/(8 pi mu) */
    sphere_image_init(&img_ref, R, 1.0, c0, F);
    for (k = 0; k < 20; k++) {
        double x[3] = {0.15 * k * cos(k), 0.15 * k * sin(k), 4.0 - 0.4 * k}, u[3] = {0, 0, 0}, o[3];
        double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2], r = sqrt(r2);
        double fx = F[0] * x[0] + F[1] * x[1] + F[2] * x[2];
        int i;
        stokeslet(c0, F, x, u);
        sphere_image_eval(&img_ref, x, u);
        for (i = 0; i < 3; i++)
            o[i] = (F[i] / r + fx * x[i] / (r2 * r) - 3.0 * F[i] / R +
                    (2.0 * r2 * F[i] - fx * x[i]) / (R * R * R)) / (8.0 * PI);
        for (i = 0; i < 3; i++)
            u[i] -= o[i];
        e_oseen = fmax(e_oseen, norm3(u));
        umax = fmax(umax, norm3(o));
    }
    e_oseen /= umax;
    umax = 0.0;
    /* off-centre: the image cancels the Stokeslet on the wall */
    sphere_image_init(&img_ref, R, 1.0, x0, F);
    for (k = 0; k < 50; k++) {
        double th = 0.1 + 0.06 * k, ph = 0.9 * k, u[3] = {0, 0, 0}, s[3] = {0, 0, 0};
        double x[3] = {R * sin(th) * cos(ph), R * sin(th) * sin(ph), R * cos(th)};
        stokeslet(x0, F, x, s);
        sphere_image_eval(&img_ref, x, u);
        u[0] += s[0]; u[1] += s[1]; u[2] += s[2];
        e_wall = fmax(e_wall, norm3(u) / norm3(s));
    }
    /* against the wall solver, far from the wall (r <= 0.6 R, 4608 nodes) */
    sphere_grid(R, 4608);
    {
        double t[3 * 30], u[3 * 30];
        for (k = 0; k < 30; k++) {
            t[3 * k] = 0.1 * k * cos(2.0 * k);
            t[3 * k + 1] = 0.1 * k * sin(2.0 * k);
            t[3 * k + 2] = -1.5 + 0.1 * k;
        }
        plain_response(x0, F, 30, t, u);
        for (k = 0; k < 30; k++) {
            double v[3] = {0, 0, 0};
            sphere_image_eval(&img_ref, &t[3 * k], v);
            umax = fmax(umax, norm3(v));
            v[0] -= u[3 * k]; v[1] -= u[3 * k + 1]; v[2] -= u[3 * k + 2];
            e_solver = fmax(e_solver, norm3(v));
        }
        e_solver /= umax;
    }
    print_message("sphere image by Lamb's solution: vs Oseen centre %.1e, no-slip residual "
                  "%.1e, vs wall solver (4608 nodes, r <= 0.6 R) %.1e\n", e_oseen, e_wall,
                  e_solver);
    assert_true(e_oseen < 1e-12);
    assert_true(e_wall < 1e-12);
    assert_true(e_solver < 1e-4);
}

/* ---- Blake image and foot points --------------------------------------------------- */

#define EGG_NP 801
static double egg_x[EGG_NP], egg_r[EGG_NP];

static void blake_and_foot(void **state)
{
    const double F[3] = {0.4, -1.0, 0.7};
    double eb = 0.0, ef = 0.0;
    int shape, k;
    (void)state;
    for (k = 0; k < EGG_NP; k++) {
        double th = PI * k / (EGG_NP - 1), x = -2.0 * cos(th);
        egg_x[k] = x;
        egg_r[k] = (k == 0 || k == EGG_NP - 1) ? 0.0 : sin(th) * (1.0 + 0.1 * x);
    }
    for (shape = 0; shape < 4; shape++) {
        if (shape == 0)
            SKEIN_ASSERT_OK(skein_wall_geom_sphere(&geom, 1.5, 16, 32));
        else if (shape == 1)
            SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, 16, 32));
        else if (shape == 2)
            SKEIN_ASSERT_OK(skein_wall_geom_ellipsoid(&geom, 2.0, 1.3, 1.0, 16, 32));
        else
            SKEIN_ASSERT_OK(skein_wall_geom_revolution(&geom, EGG_NP, egg_x, egg_r, 1.0, 16, 32));
        for (k = 0; k < 20; k++) {
            /* a point a little inside the wall node k * 23 */
            size_t j = (size_t)(k * 23) % geom.n;
            double p[3] = {0.93 * geom.x[j] + 0.01, 0.93 * geom.y[j], 0.93 * geom.z[j] - 0.01};
            double foot[3], nrm[3], d, dmin = HUGE_VAL, cr[3], u[3] = {0, 0, 0}, us[3] = {0, 0, 0};
            skein_wall_image im;
            size_t i;
            SKEIN_ASSERT_OK(skein_wall_foot(&geom, p, foot, nrm, &d));
            /* closest: no wall node is closer; p - foot is along the normal */
            for (i = 0; i < geom.n; i++) {
                double e[3] = {p[0] - geom.x[i], p[1] - geom.y[i], p[2] - geom.z[i]};
                dmin = fmin(dmin, norm3(e));
            }
            assert_true(d <= dmin + 1e-12);
            cr[0] = (p[1] - foot[1]) * nrm[2] - (p[2] - foot[2]) * nrm[1];
            cr[1] = (p[2] - foot[2]) * nrm[0] - (p[0] - foot[0]) * nrm[2];
            cr[2] = (p[0] - foot[0]) * nrm[1] - (p[1] - foot[1]) * nrm[0];
            ef = fmax(ef, norm3(cr) / d);
            assert_true((p[0] - foot[0]) * nrm[0] + (p[1] - foot[1]) * nrm[1] +
                        (p[2] - foot[2]) * nrm[2] < 0.0);
            /* Blake: Stokeslet + image vanish on the tangent plane at the foot */
            SKEIN_ASSERT_OK(skein_wall_image_make(&geom, p, F, &im));
            for (i = 0; i < 5; i++) {
                double y[3];
                int a;
                for (a = 0; a < 3; a++)
                    y[a] = foot[a] + 0.3 * (double)i * (nrm[(a + 1) % 3] - nrm[(a + 2) % 3]);
                /* project onto the plane */
                {
                    double dd = (y[0] - foot[0]) * nrm[0] + (y[1] - foot[1]) * nrm[1] +
                                (y[2] - foot[2]) * nrm[2];
                    for (a = 0; a < 3; a++)
                        y[a] -= dd * nrm[a];
                }
                u[0] = u[1] = u[2] = us[0] = us[1] = us[2] = 0.0;
                stokeslet(p, F, y, us);
                SKEIN_ASSERT_OK(skein_wall_image_velocity(1, &im, 1.0, 1, &y[0], &y[1], &y[2],
                                                          &u[0], &u[1], &u[2]));
                u[0] += us[0]; u[1] += us[1]; u[2] += us[2];
                eb = fmax(eb, norm3(u) / norm3(us));
            }
        }
    }
    print_message("foot points (4 shapes): max |(p - foot) x n| / d = %.1e; Blake no slip on "
                  "the tangent plane: %.1e\n", ef, eb);
    assert_true(ef < 1e-8);
    assert_true(eb < 1e-13);
}

/* Points on a plane of the smallest axis near the centre (the centre, a spheroid's long axis
 * inside its evolute): the closest point leaves that plane. Against a dense scan of the
 * spheroid's meridian; the foot must lie on the surface with p - foot along the normal, and
 * move continuously as the point leaves the axis. */
static void foot_near_the_centre(void **state)
{
    const double a = 2.0, b = 1.0, xs[6] = {0.0, 0.3, -0.9, 1.4, 1.6, -1.9};
    double emax = 0.0;
    int k, shape;
    (void)state;
    for (shape = 0; shape < 2; shape++) {
        if (shape == 0)
            SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, a, b, 16, 32));
        else
            SKEIN_ASSERT_OK(skein_wall_geom_ellipsoid(&geom, a, 1.3 * b, b, 16, 32));
        for (k = 0; k < 6; k++) {
            double p[3] = {xs[k], 0.0, 0.0}, q[3] = {xs[k], 0.0, 1e-9}, foot[3], nrm[3], d;
            double r[3] = {xs[k], 1e-70, 1e-70}, fq[3], nq[3], dq, fr[3], nr[3], dr;
            double dscan = HUGE_VAL, on = 0.0, onr = 0.0, cr[3];
            int i;
            SKEIN_ASSERT_OK(skein_wall_foot(&geom, p, foot, nrm, &d));
            SKEIN_ASSERT_OK(skein_wall_foot(&geom, q, fq, nq, &dq));
            /* a root of F next to the pole at s = 0 (a point 1e-70 off the axis) */
            SKEIN_ASSERT_OK(skein_wall_foot(&geom, r, fr, nr, &dr));
            for (i = 0; i < 3; i++)
                onr += fr[i] * fr[i] / (geom.axes[i] * geom.axes[i]);
            assert_true(fabs(onr - 1.0) < 1e-12);
            assert_true(fabs(dr - d) < 1e-7 * b);
            for (i = 0; i < 3; i++) {
                assert_true(isfinite(foot[i]) && isfinite(nrm[i]));
                on += foot[i] * foot[i] / (geom.axes[i] * geom.axes[i]);
            }
            /* the closest point of the ellipse (a, axes[2]) in the x-z plane: both shapes
             * have their smallest axis along z */
            for (i = 0; i <= 200000; i++) {
                double th = PI * i / 200000.0, ex = a * cos(th) - xs[k], ez = b * sin(th);
                dscan = fmin(dscan, sqrt(ex * ex + ez * ez));
            }
            cr[0] = (p[1] - foot[1]) * nrm[2] - (p[2] - foot[2]) * nrm[1];
            cr[1] = (p[2] - foot[2]) * nrm[0] - (p[0] - foot[0]) * nrm[2];
            cr[2] = (p[0] - foot[0]) * nrm[1] - (p[1] - foot[1]) * nrm[0];
            emax = fmax(emax, fabs(d - dscan) / b);
            assert_true(fabs(on - 1.0) < 1e-12);
            assert_true(norm3(cr) < 1e-9 * b);
            assert_true(fabs(d - dscan) < 1e-8 * b);
            assert_true(fabs(dq - d) < 1e-7 * b);
        }
    }
    print_message("foot near the centre (spheroid 2:1, triaxial 2:1.3:1): distance vs a dense "
                  "scan %.1e\n", emax);
}

/* ---- point forces at the fiber bases' gap -------------------------------------------- */

/* Source at (1 - gap) R along d; radial (k = 0) and tangential (k = 1) unit forces. */
static void near_source(double R, double gap, double x0[3], double F[2][3], double e2[3])
{
    const double d0[3] = {0.48, 0.6, 0.64};
    double dn = norm3(d0), fn;
    int i;
    for (i = 0; i < 3; i++) {
        F[0][i] = d0[i] / dn;
        x0[i] = (1.0 - gap) * R * F[0][i];
    }
    F[1][0] = -F[0][1];
    F[1][1] = F[0][0];
    F[1][2] = 0.0;
    fn = norm3(F[1]);
    for (i = 0; i < 3; i++)
        F[1][i] /= fn;
    e2[0] = F[0][1] * F[1][2] - F[0][2] * F[1][1];
    e2[1] = F[0][2] * F[1][0] - F[0][0] * F[1][2];
    e2[2] = F[0][0] * F[1][1] - F[0][1] * F[1][0];
}

static void point_force_at_fiber_gap(void **state)
{
    const double R = 5.0, gap = 0.04;
    double x0[3], F[2][3], e2[3], t[3 * 21], u[3 * 21], v[3 * 21], ex[3 * 21];
    double eplain[2], enear[2], eround[2] = {0, 0};
    int k, j, nt = 0;
    (void)state;
    sphere_grid(R, 2000);
    near_source(R, gap, x0, F, e2);
    /* the source, then targets around it: depth 0..0.4 R, up to 0.6 rad from its foot */
    for (j = 0; j < 3; j++)
        t[j] = x0[j];
    nt = 1;
    for (k = 0; k < 20; k++) {
        double depth = 0.1 * R * (k / 5), ang = 0.15 * (k % 5), rad = (1.0 - gap) * R - depth;
        for (j = 0; j < 3; j++)
            t[3 * nt + j] = rad * (cos(ang) * F[0][j] + sin(ang) * e2[j]);
        nt++;
    }
    for (k = 0; k < 2; k++) {
        double fu = 0.0, fv = 0.0, fe = 0.0;
        sphere_image_init(&img_ref, R, 1.0, x0, F[k]);
        for (j = 0; j < nt; j++) {
            ex[3 * j] = ex[3 * j + 1] = ex[3 * j + 2] = 0.0;
            sphere_image_eval(&img_ref, &t[3 * j], &ex[3 * j]);
        }
        plain_response(x0, F[k], (size_t)nt, t, u);
        near_response(x0, F[k], (size_t)nt, t, v);
        for (j = 0; j < 3; j++) {
            fu += u[j] * F[k][j];
            fv += v[j] * F[k][j];
            fe += ex[j] * F[k][j];
        }
        eplain[k] = (fu - fe) / fe;
        enear[k] = (fv - fe) / fe;
        for (j = 1; j < nt; j++) {
            double d[3] = {v[3 * j] - ex[3 * j], v[3 * j + 1] - ex[3 * j + 1],
                           v[3 * j + 2] - ex[3 * j + 2]};
            eround[k] = fmax(eround[k], norm3(d) / norm3(&ex[3 * j]));
        }
    }
    print_message("point force 0.04 R inside a sphere wall (%zu nodes, gap = %.2f h): image "
                  "velocity at the source, relative error: radial %.2e (plain %.2e), "
                  "tangential %.2e (plain %.2e); 20 targets around it <= %.2e\n", geom.n,
                  gap * R / geom.spacing, enear[0], eplain[0], enear[1], eplain[1],
                  fmax(eround[0], eround[1]));
    assert_true(fabs(eplain[0]) > 0.1);  /* the problem the method solves */
    assert_true(fabs(enear[0]) < 1e-3);
    assert_true(fabs(enear[1]) < 1e-3);
    assert_true(eround[0] < 1e-3 && eround[1] < 1e-3);
}

/* Very-near targets share the sub-patch of the lattice point their foot snaps to
 * (core/wall/wall_near.c, sub_lookup): feet swept across two sub cells around a force at
 * the fiber gap, at four depths inside the sub-patch band (each branch of very_near_sub),
 * must stay within 1e-3 of Lamb's exact image wherever in its cell the foot lies (from 1.2
 * fine spacings deep), and a target's value must not depend on which patch the previous
 * target left behind (all targets in one call, against one call per target, bit for bit;
 * also on a 2:1 spheroid near its tip, where the grid's cells are stretched). */
#define SH_ND 4
#define SH_NT (17 * SH_ND)
static void sub_patch_shared(void **state)
{
    const double R = 5.0, gap = 0.04;
    double x0[3], F[2][3], e2[3], t[3 * SH_NT], ex[3 * SH_NT], all[3 * SH_NT], one[3 * SH_NT];
    double worst = 0.0, hs, wdep[SH_ND] = {0.0, 0.0, 0.0, 0.0};
    skein_wall_image im[1];
    size_t ni;
    int k, j, i;
    (void)state;
    sphere_grid(R, 2000);
    near_source(R, gap, x0, F, e2);
    hs = geom.spacing / (SKEIN_WALL_UPSAMPLE * 2.0);
    for (k = 0; k < SH_NT; k++) {
        /* depths 0.3 (the five-sample branch), 1.2, 1.9 (full correction) and 2.2 (the blend
           zone) fine spacings; feet from -1 to +1 sub spacing along e2 */
        static const double dep[SH_ND] = {0.3, 1.2, 1.9, 2.2};
        double depth = dep[k % SH_ND] * 2.0 * hs, ang = (-1.0 + 2.0 * (k / SH_ND) / 16.0) * hs / R;
        for (j = 0; j < 3; j++)
            t[3 * k + j] = (R - depth) * (cos(ang) * F[0][j] + sin(ang) * e2[j]);
    }
    for (i = 0; i < 2; i++) {
        sphere_image_init(&img_ref, R, 1.0, x0, F[i]);
        SKEIN_ASSERT_OK(skein_wall_stokeslet_response(&solver, &fine, &work, 1, &x0[0], &x0[1],
                                                      &x0[2], &F[i][0], &F[i][1], &F[i][2], 1.0,
                                                      NULL, NULL, NULL, qx, qy, qz, im, &ni));
        memset(all, 0, sizeof all);
        memset(one, 0, sizeof one);
        {
            double ax[SH_NT] = {0}, ay[SH_NT] = {0}, az[SH_NT] = {0}, tx[SH_NT], ty[SH_NT], tz[SH_NT];
            for (k = 0; k < SH_NT; k++) {
                tx[k] = t[3 * k];
                ty[k] = t[3 * k + 1];
                tz[k] = t[3 * k + 2];
            }
            SKEIN_ASSERT_OK(skein_wall_velocity_near_images(&geom, &fine, ni, im, 1.0, qx, qy, qz,
                                                            SH_NT, tx, ty, tz, ax, ay, az));
            for (k = 0; k < SH_NT; k++) {
                all[3 * k] = ax[k];
                all[3 * k + 1] = ay[k];
                all[3 * k + 2] = az[k];
            }
        }
        for (k = 0; k < SH_NT; k++) {
            double *v = one + 3 * k, e[3] = {0.0, 0.0, 0.0};
            SKEIN_ASSERT_OK(skein_wall_velocity_near_images(&geom, &fine, ni, im, 1.0, qx, qy, qz, 1,
                                                            &t[3 * k], &t[3 * k + 1], &t[3 * k + 2],
                                                            &v[0], &v[1], &v[2]));
            sphere_image_eval(&img_ref, &t[3 * k], e);
            for (j = 0; j < 3; j++)
                ex[3 * k + j] = e[j];
        }
        assert_memory_equal(all, one, sizeof all);
        for (k = 0; k < SH_NT; k++) {
            double v[3] = {one[3 * k], one[3 * k + 1], one[3 * k + 2]}, d[3];
            SKEIN_ASSERT_OK(skein_wall_image_velocity(ni, im, 1.0, 1, &t[3 * k], &t[3 * k + 1],
                                                      &t[3 * k + 2], &v[0], &v[1], &v[2]));
            for (j = 0; j < 3; j++)
                d[j] = v[j] - ex[3 * k + j];
            worst = fmax(worst, norm3(d) / norm3(&ex[3 * k]));
            wdep[k % SH_ND] = fmax(wdep[k % SH_ND], norm3(d) / norm3(&ex[3 * k]));
        }
    }
    print_message("very-near targets (0.3 / 1.2 / 1.9 / 2.2 fine spacings deep, %d feet across two "
                  "sub cells about a force at the fiber gap, %zu nodes): max error %.2e of the exact "
                  "image (%.2e / %.2e / %.2e / %.2e by depth); one call = one call per target, bit for "
                  "bit\n", SH_NT / SH_ND, geom.n, worst, wdep[0], wdep[1], wdep[2], wdep[3]);
    /* 1e-3 from 1.2 fine spacings on (the fiber bases' range: the demo's gap is 1.5); at 0.3
       the normal-line interpolation next to a source is at 2.1e-3 with per-target patches
       too (the same test on the seventh step's code), kept as a guard */
    assert_true(wdep[1] < 1e-3 && wdep[2] < 1e-3 && wdep[3] < 1e-3);
    assert_true(wdep[0] < 3e-3);
}

/* ---- no slip just inside the wall --------------------------------------------------- */

/* Max |u - u_exact| 8 pi mu R / |F| over NS points at radius frac R, plain and near paths. */
/* The weighted images (core/wall/wall_internal.h): a force between 2 h and 4 h above the
 * wall carries its image scaled by a smooth weight in (0, 1), below 2 h the whole image,
 * above 4 h none. The split is exact for any weight, so the image velocity at the source must
 * stay within 1e-3 of the exact one across the whole transition, radial and tangential. */
static void partial_image_weight(void **state)
{
    static const double heights[6] = {1.5, 2.5, 3.0, 3.5, 3.9, 4.5}; /* in wall spacings */
    const double R = 5.0;
    double worst = 0.0;
    int i, k, j;
    (void)state;
    sphere_grid(R, 2000);
    for (i = 0; i < 6; i++) {
        double x0[3], F[2][3], e2[3], gap, err[2], w;
        skein_wall_image im[1];
        size_t ni;
        /* the height above the tangent plane is the radial gap on a sphere */
        gap = heights[i] * geom.spacing / R;
        near_source(R, gap, x0, F, e2);
        SKEIN_ASSERT_OK(skein_wall_images(&geom, 1, &x0[0], &x0[1], &x0[2], &F[0][0], &F[0][1],
                                          &F[0][2], im, &ni));
        w = ni ? norm3(im[0].f) : 0.0;
        if (heights[i] < 2.0)
            assert_true(ni == 1 && w == 1.0);
        else if (heights[i] < 4.0)
            assert_true(ni == 1 && w > 0.0 && w < 1.0);
        else
            assert_true(ni == 0);
        for (k = 0; k < 2; k++) {
            double v[3], ex[3] = {0.0, 0.0, 0.0}, fv = 0.0, fe = 0.0;
            sphere_image_init(&img_ref, R, 1.0, x0, F[k]);
            sphere_image_eval(&img_ref, x0, ex);
            near_response(x0, F[k], 1, x0, v);
            for (j = 0; j < 3; j++) {
                fv += v[j] * F[k][j];
                fe += ex[j] * F[k][j];
            }
            err[k] = (fv - fe) / fe;
            worst = fmax(worst, fabs(err[k]));
        }
        print_message("force %.1f h from the wall (2000 nodes): image weight %.2e, image "
                      "velocity at the source: radial %.2e, tangential %.2e\n", heights[i], w,
                      err[0], err[1]);
    }
    assert_true(worst < 1e-3);
}

static void shell_errors(double R, const double x0[3], const double F[3], double frac,
                         double *eplain, double *enear)
{
    static double t[3 * NS], u[3 * NS], v[3 * NS];
    int k;
    *eplain = *enear = 0.0;
    sphere_image_init(&img_ref, R, 1.0, x0, F);
    for (k = 0; k < NS; k++) {
        double z = -1.0 + (k + 0.5) * 2.0 / NS, s = sqrt(1.0 - z * z), ph = 2.39996323 * k;
        t[3 * k] = frac * R * s * cos(ph);
        t[3 * k + 1] = frac * R * s * sin(ph);
        t[3 * k + 2] = frac * R * z;
    }
    plain_response(x0, F, NS, t, u);
    near_response(x0, F, NS, t, v);
    for (k = 0; k < NS; k++) {
        double ex[3] = {0, 0, 0}, a[3], b[3];
        int i;
        sphere_image_eval(&img_ref, &t[3 * k], ex);
        for (i = 0; i < 3; i++) {
            a[i] = u[3 * k + i] - ex[i];
            b[i] = v[3 * k + i] - ex[i];
        }
        *eplain = fmax(*eplain, norm3(a) * 8.0 * PI * R / norm3(F));
        *enear = fmax(*enear, norm3(b) * 8.0 * PI * R / norm3(F));
    }
}

static void no_slip_just_inside(void **state)
{
    static const long nodes[4] = {500, 1000, 2000, 4000};
    const double R = 5.0, F[3] = {0.36, 0.48, 0.8};
    const double xs[3][3] = {{0.0, 0.0, 0.0}, {1.5, -1.0, 1.25}, {0.0, 0.0, 0.0}};
    const char *names[3] = {"centred", "off-centre (0.4 R)", "0.04 R from the wall"};
    double ep[3][4], en[3][4], h[4], x2[3], Fn[2][3], e2[3];
    int c, k;
    (void)state;
    near_source(R, 0.04, x2, Fn, e2);
    for (k = 0; k < 4; k++) {
        sphere_grid(R, nodes[k]);
        h[k] = geom.spacing;
        for (c = 0; c < 3; c++)
            shell_errors(R, c == 2 ? x2 : xs[c], c == 2 ? Fn[1] : F, 0.995, &ep[c][k],
                         &en[c][k]);
    }
    for (c = 0; c < 3; c++) {
        print_message("0.995 R, %s force: max |u - u_exact| 8 pi mu R / F, nodes 500..4000: "
                      "near %.2e %.2e %.2e %.2e (plain %.2e %.2e %.2e %.2e); order in h "
                      "(near, 1000 -> 4000) %.2f\n", names[c], en[c][0], en[c][1], en[c][2],
                      en[c][3], ep[c][0], ep[c][1], ep[c][2], ep[c][3],
                      log(en[c][1] / en[c][3]) / log(h[1] / h[3]));
        /* the acceptance: centred and off-centre forces at 2000 nodes; the near-wall force
           (its velocity at 0.995 R is ~30 F / (8 pi mu R)) must beat the plain path 10x */
        if (c < 2)
            assert_true(en[c][2] < 1e-3);
        assert_true(en[c][2] < 0.1 * ep[c][2]);
    }
}

/* ---- other shapes: exterior-Stokeslet exact solutions near the wall ------------------ */

static void near_wall_other_shapes(void **state)
{
    static const double dist[4] = {0.1, 0.25, 0.5, 1.0};
    const double Fs[3] = {1.0, 0.5, -0.3};
    const char *names[3] = {"spheroid 2:1", "egg", "triaxial ellipsoid 2:1.3:1"};
    int shape, k;
    (void)state;
    for (shape = 0; shape < 3; shape++) {
        double ys[3], ep[4] = {0, 0, 0, 0}, en[4] = {0, 0, 0, 0}, ec = 0.0;
        size_t i, n;
        int nr, na;
        if (shape == 0) {
            SKEIN_ASSERT_OK(skein_wall_ring_grid_ratio(1200, skein_wall_meridian_ratio_spheroid(2.0, 1.0), &nr, &na));
            SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, nr, na));
        } else if (shape == 1) {
            SKEIN_ASSERT_OK(skein_wall_ring_grid_ratio(1200, skein_wall_meridian_ratio_profile(EGG_NP, egg_x, egg_r), &nr, &na));
            SKEIN_ASSERT_OK(skein_wall_geom_revolution(&geom, EGG_NP, egg_x, egg_r, 1.0, nr, na));
        } else {
            SKEIN_ASSERT_OK(skein_wall_geom_ellipsoid(&geom, 2.0, 1.3, 1.0, 18, 36));
        }
        SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, SKEIN_WALL_AUTO, shape == 2 ? &dense : NULL, &work));
        SKEIN_ASSERT_OK(skein_wall_fine_setup(&geom, &fine));
        n = geom.n;
        ys[0] = 1.3 * geom.axes[0];
        ys[1] = 0.4 * geom.axes[1];
        ys[2] = 0.5;
        memset(wx, 0, n * sizeof *wx);
        memset(wy, 0, n * sizeof *wy);
        memset(wz, 0, n * sizeof *wz);
        SKEIN_ASSERT_OK(skein_stokeslet_sum(n, geom.x, geom.y, geom.z, 1, &ys[0], &ys[1], &ys[2],
                                            &Fs[0], &Fs[1], &Fs[2], 1.0, wx, wy, wz));
        for (i = 0; i < n; i++) {
            wx[i] = -wx[i]; wy[i] = -wy[i]; wz[i] = -wz[i];
        }
        SKEIN_ASSERT_OK(skein_wall_solve(&solver, wx, wy, wz, qx, qy, qz, &work));
        SKEIN_ASSERT_OK(skein_wall_fine_density(&geom, &fine, qx, qy, qz));
        for (k = 0; k < 4; k++) {
            double umax = 0.0;
            int j;
            for (j = 0; j < 60; j++) {
                /* below the surface point between wall nodes, dist[k] spacings in */
                size_t a = (size_t)(j * 37 + 5) % (n - geom.n_az - 1);
                double p[3] = {0.5 * (geom.x[a] + geom.x[a + geom.n_az + 1]),
                               0.5 * (geom.y[a] + geom.y[a + geom.n_az + 1]),
                               0.5 * (geom.z[a] + geom.z[a + geom.n_az + 1])};
                double foot[3], nrm[3], d, t[3], u[3] = {0, 0, 0}, v[3] = {0, 0, 0}, ex[3] = {0, 0, 0};
                int b;
                SKEIN_ASSERT_OK(skein_wall_foot(&geom, p, foot, nrm, &d));
                for (b = 0; b < 3; b++)
                    t[b] = foot[b] - dist[k] * geom.spacing * nrm[b];
                SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 1, &t[0], &t[1], &t[2], &u[0], &u[1], &u[2]));
                SKEIN_ASSERT_OK(skein_wall_velocity_near(&geom, &fine, qx, qy, qz, 1, &t[0], &t[1], &t[2], &v[0], &v[1], &v[2]));
                stokeslet(ys, Fs, t, ex);
                umax = fmax(umax, norm3(ex));
                for (b = 0; b < 3; b++) {
                    u[b] -= ex[b];
                    v[b] -= ex[b];
                }
                ep[k] = fmax(ep[k], norm3(u));
                en[k] = fmax(en[k], norm3(v));
            }
            ep[k] /= umax;
            en[k] /= umax;
        }
        /* far targets on the long axis and at the centre, where the closest wall point leaves
           the axis (foot_near_the_centre): the near path gave NaN at the centre once */
        for (k = 0; k < 3; k++) {
            double t[3] = {0.5 * (k - 1) * geom.axes[0], 0.0, 0.0}, u[3] = {0, 0, 0};
            double v[3] = {0, 0, 0}, ex[3] = {0, 0, 0};
            int b;
            SKEIN_ASSERT_OK(skein_wall_velocity(&geom, qx, qy, qz, 1, &t[0], &t[1], &t[2], &u[0], &u[1], &u[2]));
            SKEIN_ASSERT_OK(skein_wall_velocity_near(&geom, &fine, qx, qy, qz, 1, &t[0], &t[1], &t[2], &v[0], &v[1], &v[2]));
            stokeslet(ys, Fs, t, ex);
            for (b = 0; b < 3; b++) {
                u[b] -= ex[b];
                v[b] -= ex[b];
            }
            for (b = 0; b < 2; b++) { /* not fmax, which drops a NaN */
                double e = norm3(b ? v : u) / norm3(ex);
                if (!(e <= ec))
                    ec = e;
            }
        }
        print_message("%s (%zu nodes), exterior-Stokeslet exact, targets 0.1 / 0.25 / 0.5 / 1 h "
                      "from the wall: near %.1e %.1e %.1e %.1e (plain %.1e %.1e %.1e %.1e); "
                      "centre and long axis %.1e\n",
                      names[shape], n, en[0], en[1], en[2], en[3], ep[0], ep[1], ep[2], ep[3], ec);
        assert_true(ec < 1e-3);
        /* the triaxial 648-node dense solve is itself accurate to ~1e-3 only
           (triaxial_ellipsoid_exact in test_wall.c); near-wall targets must not add to it */
        for (k = 0; k < 4; k++)
            assert_true(en[k] < (shape == 2 ? 2e-3 : 1e-3));
        assert_true(en[0] < 0.1 * ep[0]);
    }
}

/* ---- point forces near the wall of other shapes: against a much finer wall ----------- */

/* Wall of shape 0 (2:1 spheroid), 1 (egg), 2 (triaxial 2:1.3:1, GMRES) with about `nodes`
 * nodes, solver and fine grid. */
static void shape_grid(int shape, long nodes)
{
    int nr, na;
    if (shape == 0) {
        SKEIN_ASSERT_OK(skein_wall_ring_grid_ratio(nodes, skein_wall_meridian_ratio_spheroid(2.0, 1.0), &nr, &na));
        SKEIN_ASSERT_OK(skein_wall_geom_spheroid(&geom, 2.0, 1.0, nr, na));
    } else if (shape == 1) {
        SKEIN_ASSERT_OK(skein_wall_ring_grid_ratio(nodes, skein_wall_meridian_ratio_profile(EGG_NP, egg_x, egg_r), &nr, &na));
        SKEIN_ASSERT_OK(skein_wall_geom_revolution(&geom, EGG_NP, egg_x, egg_r, 1.0, nr, na));
    } else {
        SKEIN_ASSERT_OK(skein_wall_ring_grid(nodes, &nr, &na));
        SKEIN_ASSERT_OK(skein_wall_geom_ellipsoid(&geom, 2.0, 1.3, 1.0, nr, na));
    }
    SKEIN_ASSERT_OK(skein_wall_setup(&solver, &geom, shape == 2 ? SKEIN_WALL_GMRES : SKEIN_WALL_AUTO, NULL, &work));
    SKEIN_ASSERT_OK(skein_wall_fine_setup(&geom, &fine));
}

static void point_force_near_other_shapes(void **state)
{
    /* surface points (parameter t = x / a along the long axis, azimuth), forces */
    static const double spots[2][2] = {{0.85, 0.7}, {0.1, 2.0}};
    const double F[3] = {0.3, -0.8, 0.5};
    const char *names[3] = {"spheroid 2:1", "egg", "triaxial ellipsoid 2:1.3:1 (GMRES)"};
    static double ref[2][3 * 7];
    double e_near[3], e_plain[3];
    int shape, c, k;
    (void)state;
    for (shape = 0; shape < 3; shape++) {
        double t[2][3 * 7], u[3 * 7], v[3 * 7], ep = 0.0, en = 0.0, gap = 0.0;
        double worst[2] = {0.0, 0.0}, worst_d[2] = {0.0, 0.0};
        int pass, n_moved = 0;
        for (pass = 0; pass < 2; pass++) {
            shape_grid(shape, pass == 0 ? 6000 : 2000);
            for (c = 0; c < 2; c++) {
                double p[3], foot[3], nrm[3], d, x0[3], umax = 0.0;
                double tt = spots[c][0], s = sqrt(1.0 - tt * tt), ph = spots[c][1];
                p[0] = 0.9 * geom.axes[0] * tt;
                p[1] = 0.9 * geom.axes[1] * s * cos(ph);
                p[2] = 0.9 * geom.axes[2] * s * sin(ph);
                SKEIN_ASSERT_OK(skein_wall_foot(&geom, p, foot, nrm, &d));
                /* the source 0.04 x the short semi-axis inside the wall, targets around it */
                for (k = 0; k < 3; k++)
                    x0[k] = foot[k] - 0.04 * nrm[k];
                for (k = 0; k < 7; k++) {
                    int a;
                    double off[3] = {0.0, 0.0, 0.0}, *tk = &t[c][3 * k];
                    if (k > 0)
                        off[(k - 1) % 3] = (k > 3 ? -0.1 : 0.1);
                    for (a = 0; a < 3; a++)
                        tk[a] = x0[a] + off[a] - (k > 0 ? 0.05 * nrm[a] : 0.0);
                    /* an offset along the outward normal can put a target outside the cell
                       (at the equator spot of the spheroid and the ellipsoid, by ~3e-4 and
                       ~1e-3), where the wall field is not part of the problem and the foot
                       point is not defined: move it back in along the source's normal by
                       twice its depth outside (bisection), so it stays a target at the wall */
                    if (!skein_wall_contains(&geom, tk[0], tk[1], tk[2])) {
                        /* (the same target of both passes; counted once) */
                        double lo = 0.0, hi = 0.05;
                        int it;
                        for (it = 0; it < 60; it++) {
                            double mid = 0.5 * (lo + hi);
                            if (skein_wall_contains(&geom, tk[0] - mid * nrm[0], tk[1] - mid * nrm[1],
                                                    tk[2] - mid * nrm[2]))
                                hi = mid;
                            else
                                lo = mid;
                        }
                        for (a = 0; a < 3; a++)
                            tk[a] -= 2.0 * hi * nrm[a];
                        n_moved += pass;
                    }
                }
                if (pass == 0) {
                    near_response(x0, F, 7, t[c], ref[c]);
                    continue;
                }
                gap = 0.04 / geom.spacing;
                plain_response(x0, F, 7, t[c], u);
                near_response(x0, F, 7, t[c], v);
                for (k = 0; k < 7; k++)
                    umax = fmax(umax, norm3(&ref[c][3 * k]));
                for (k = 0; k < 21; k++) {
                    u[k] -= ref[c][k];
                    v[k] -= ref[c][k];
                }
                for (k = 0; k < 7; k++) {
                    double fk[3], nk[3], dk;
                    ep = fmax(ep, norm3(&u[3 * k]) / umax);
                    en = fmax(en, norm3(&v[3 * k]) / umax);
                    SKEIN_ASSERT_OK(skein_wall_foot(&geom, &t[c][3 * k], fk, nk, &dk));
                    /* where the error sits: the worst target of each spot, its depth */
                    if (norm3(&v[3 * k]) / umax > worst[c]) {
                        worst[c] = norm3(&v[3 * k]) / umax;
                        worst_d[c] = dk / geom.spacing;
                    }
                }
            }
        }
        print_message("%s: forces 0.04 from the wall (%zu nodes, gap %.2f h), source + 6 targets, "
                      "vs the near-wall path on ~6000 nodes: near %.2e, plain %.2e; worst target "
                      "near the tip %.2e at %.2f h from the wall, near the equator %.2e at %.2f h "
                      "(%d of the 14 targets moved back into the cell)\n",
                      names[shape], geom.n, gap, en, ep, worst[0], worst_d[0], worst[1],
                      worst_d[1], n_moved);
        e_near[shape] = en;
        e_plain[shape] = ep;
    }
    /* the worst targets sit 0.2-0.4 h from the wall beside the source, below two fine
       spacings: they are summed on a sub-patch 2x finer than the fine grid around their foot,
       carrying the known flat-wall density of the source exactly (skein_wall_velocity_near_images;
       before, the normal-line interpolation over 0..1.25 h left 3.78e-3 / 2.41e-3 / 2.02e-3).
       Measured 5.1e-4 / 8.9e-4 / 6.2e-4 (docs/validation.md, N16, seventh step) */
    for (shape = 0; shape < 3; shape++) {
        assert_true(e_near[shape] < 1e-3);
        assert_true(e_near[shape] < 0.05 * e_plain[shape]);
    }
}

/* The same independence of the cached patch on a 2:1 spheroid near its tip, where the grid's
 * cells are stretched (the foot's offset from the lattice point is largest there). */
static void sub_patch_shared_spheroid(void **state)
{
    const double F[3] = {0.3, -0.8, 0.5}, tt = 0.85, ph = 0.7;
    static const double dep[SH_ND] = {0.3, 1.2, 1.9, 2.2};
    double p[3], foot[3], nrm[3], e[3], d, x0[3], hs, en;
    double tx[SH_NT], ty[SH_NT], tz[SH_NT], all[3][SH_NT], one[3][SH_NT];
    skein_wall_image im[1];
    size_t ni;
    int k, a;
    (void)state;
    shape_grid(0, 2000);
    hs = geom.spacing / (SKEIN_WALL_UPSAMPLE * 2.0);
    p[0] = 0.9 * geom.axes[0] * tt;
    p[1] = 0.9 * geom.axes[1] * sqrt(1.0 - tt * tt) * cos(ph);
    p[2] = 0.9 * geom.axes[2] * sqrt(1.0 - tt * tt) * sin(ph);
    SKEIN_ASSERT_OK(skein_wall_foot(&geom, p, foot, nrm, &d));
    /* a tangent direction: n x (the long axis) */
    e[0] = 0.0;
    e[1] = nrm[2];
    e[2] = -nrm[1];
    en = norm3(e);
    for (a = 0; a < 3; a++) {
        e[a] /= en;
        x0[a] = foot[a] - 0.04 * nrm[a];
    }
    for (k = 0; k < SH_NT; k++) {
        double off = (-1.0 + 2.0 * (k / SH_ND) / 16.0) * hs, depth = dep[k % SH_ND] * 2.0 * hs;
        tx[k] = foot[0] + off * e[0] - depth * nrm[0];
        ty[k] = foot[1] + off * e[1] - depth * nrm[1];
        tz[k] = foot[2] + off * e[2] - depth * nrm[2];
    }
    SKEIN_ASSERT_OK(skein_wall_stokeslet_response(&solver, &fine, &work, 1, &x0[0], &x0[1], &x0[2],
                                                  &F[0], &F[1], &F[2], 1.0, NULL, NULL, NULL, qx,
                                                  qy, qz, im, &ni));
    memset(all, 0, sizeof all);
    memset(one, 0, sizeof one);
    SKEIN_ASSERT_OK(skein_wall_velocity_near_images(&geom, &fine, ni, im, 1.0, qx, qy, qz, SH_NT, tx,
                                                    ty, tz, all[0], all[1], all[2]));
    for (k = 0; k < SH_NT; k++)
        SKEIN_ASSERT_OK(skein_wall_velocity_near_images(&geom, &fine, ni, im, 1.0, qx, qy, qz, 1,
                                                        &tx[k], &ty[k], &tz[k], &one[0][k],
                                                        &one[1][k], &one[2][k]));
    for (k = 0; k < SH_NT; k++)
        assert_true(isfinite(all[0][k]) && isfinite(all[1][k]) && isfinite(all[2][k]));
    assert_memory_equal(all, one, sizeof all);
    print_message("spheroid 2:1 near its tip (%zu nodes): %d very-near targets, one call = one "
                  "call per target, bit for bit\n", geom.n, SH_NT);
}

/* The image sum clustered by fiber (skein_wall_image_velocity_fibers) against the full sum
 * of skein_wall_image_velocity: a bed of 300 curved fibers x 16 nodes (first-kind Chebyshev
 * parameters, as the fiber discretisation) on the demo's sphere, every node imaged; and the
 * same bits on 1 and 2 threads. */
#define CL_NF 300
#define CL_N 16
static skein_wall_image cl_img[CL_NF * CL_N];
static skein_wall_fiber_proxies cl_px;
static double cl_u[3][CL_NF * CL_N], cl_v[3][CL_NF * CL_N], cl_w[3][CL_NF * CL_N];
static double cl_t[3][CL_NF * CL_N];

static void images_clustered_by_fiber(void **state)
{
    const double R = 3.0, ga = PI * (3.0 - sqrt(5.0));
    double tn[CL_N], m = 0.0, e = 0.0;
    size_t k, N = (size_t)CL_NF * CL_N, ni = 0;
    int i, j, a;
    (void)state;
    sphere_grid(1.04 * R, 1200);
    for (j = 0; j < CL_N; j++)
        tn[j] = -cos(PI * (j + 0.5) / CL_N);
    for (i = 0; i < CL_NF; i++) {
        /* Fibonacci anchor, a bend of 0.3 L toward a tangent that turns with i */
        double z = 1.0 - (2.0 * i + 1.0) / CL_NF, r = sqrt(1.0 - z * z), ph = ga * i;
        double n0[3] = {r * cos(ph), r * sin(ph), z}, t0[3] = {-sin(ph), cos(ph), 0.0};
        double c = cos(0.7 * i), sn = sin(0.7 * i), b0[3], tv[3];
        b0[0] = n0[1] * t0[2] - n0[2] * t0[1];
        b0[1] = n0[2] * t0[0] - n0[0] * t0[2];
        b0[2] = n0[0] * t0[1] - n0[1] * t0[0];
        for (a = 0; a < 3; a++)
            tv[a] = c * t0[a] + sn * b0[a];
        for (j = 0; j < CL_N; j++) {
            double sj = 0.5 * (1.0 + tn[j]), x[3], f[3];
            k = (size_t)i * CL_N + (size_t)j;
            for (a = 0; a < 3; a++) {
                x[a] = R * n0[a] - sj * n0[a] + 0.3 * sj * sj * tv[a];
                f[a] = cos(1.0 + 0.37 * k + a) / CL_N;
                cl_t[a][k] = x[a];
            }
            SKEIN_ASSERT_OK(skein_wall_image_make(&geom, x, f, &cl_img[ni]));
            ni++;
        }
    }
    memset(cl_u, 0, sizeof cl_u);
    memset(cl_v, 0, sizeof cl_v);
    memset(cl_w, 0, sizeof cl_w);
    SKEIN_ASSERT_OK(skein_wall_image_velocity(ni, cl_img, 1.0, N, cl_t[0], cl_t[1], cl_t[2],
                                              cl_u[0], cl_u[1], cl_u[2]));
    SKEIN_ASSERT_OK(skein_wall_image_velocity_fibers(&geom, CL_NF, CL_N, tn, ni, cl_img, 1.0,
                                                     &cl_px, cl_v[0], cl_v[1], cl_v[2]));
    skein_port_set_threads(1);
    SKEIN_ASSERT_OK(skein_wall_image_velocity_fibers(&geom, CL_NF, CL_N, tn, ni, cl_img, 1.0,
                                                     &cl_px, cl_w[0], cl_w[1], cl_w[2]));
    skein_port_set_threads(2);
    assert_memory_equal(cl_v, cl_w, sizeof cl_v);
    for (k = 0; k < N; k++) {
        double du[3], uu[3];
        for (a = 0; a < 3; a++) {
            du[a] = cl_v[a][k] - cl_u[a][k];
            uu[a] = cl_u[a][k];
        }
        m = fmax(m, norm3(uu));
        e = fmax(e, norm3(du));
    }
    print_message("images clustered by fiber (%d proxies), 300 x 16 curved fibers: max "
                  "difference %.2e of max |images| %.3e\n", SKEIN_WALL_IMAGE_PROXIES, e / m, m);
    assert_true(m > 0.0);
    assert_true(e / m < 1e-6);
    /* not clustered when n <= proxies, or the count does not match */
    assert_int_equal(skein_wall_image_velocity_fibers(&geom, CL_NF, SKEIN_WALL_IMAGE_PROXIES, tn,
                                                      (size_t)CL_NF * SKEIN_WALL_IMAGE_PROXIES,
                                                      cl_img, 1.0, &cl_px, cl_w[0], cl_w[1],
                                                      cl_w[2]),
                     SKEIN_ERR_ARG);
    assert_int_equal(skein_wall_image_velocity_fibers(&geom, CL_NF, CL_N, tn, ni - 1, cl_img,
                                                      1.0, &cl_px, cl_w[0], cl_w[1], cl_w[2]),
                     SKEIN_ERR_ARG);
    /* the same images at the wall nodes through the proxies (skein_wall_image_velocity_points,
       as the wall data of the response): against the full sum, 1 and 2 threads */
    {
        static double wu[3][SKEIN_MAX_WALL_NODES], wv[3][SKEIN_MAX_WALL_NODES];
        static double ww[3][SKEIN_MAX_WALL_NODES];
        size_t n = geom.n;
        double mw = 0.0, ew = 0.0;
        memset(wu, 0, sizeof wu);
        memset(wv, 0, sizeof wv);
        memset(ww, 0, sizeof ww);
        SKEIN_ASSERT_OK(skein_wall_fiber_proxies_make(&geom, CL_NF, CL_N, tn, ni, cl_img, 1.0,
                                                      &cl_px));
        SKEIN_ASSERT_OK(skein_wall_image_velocity(ni, cl_img, 1.0, n, geom.x, geom.y, geom.z,
                                                  wu[0], wu[1], wu[2]));
        SKEIN_ASSERT_OK(skein_wall_image_velocity_points(&cl_px, ni, cl_img, n, geom.x,
                                                         geom.y, geom.z, wv[0], wv[1], wv[2]));
        skein_port_set_threads(1);
        SKEIN_ASSERT_OK(skein_wall_image_velocity_points(&cl_px, ni, cl_img, n, geom.x,
                                                         geom.y, geom.z, ww[0], ww[1], ww[2]));
        skein_port_set_threads(2);
        assert_memory_equal(wv, ww, sizeof wv);
        for (k = 0; k < n; k++) {
            double du[3], uu[3];
            for (a = 0; a < 3; a++) {
                du[a] = wv[a][k] - wu[a][k];
                uu[a] = wu[a][k];
            }
            mw = fmax(mw, norm3(uu));
            ew = fmax(ew, norm3(du));
        }
        print_message("the same images at the %zu wall nodes through the proxies: max difference "
                      "%.2e of max |images| %.3e\n", n, ew / mw, mw);
        assert_true(mw > 0.0);
        /* measured 1.3e-6: the targets are not interpolated, the block balls are larger */
        assert_true(ew / mw < 2e-6);
        /* proxies made for other images */
        assert_int_equal(skein_wall_image_velocity_points(&cl_px, ni - CL_N, cl_img, n,
                                                          geom.x, geom.y, geom.z, wv[0], wv[1],
                                                          wv[2]),
                         SKEIN_ERR_STATE);
    }
}

/* A fiber bed whose tips stand above 4 h (no image there) keeps one image per node, of
 * weight 0 above, so its image sums still go through the fiber proxies: the response and the
 * images' field at the nodes against the unstructured path (images of weight 0 left out,
 * every image summed at every target). */
#define TB_NF 100
static void tall_bed_keeps_every_image(void **state)
{
    const double R = 3.0, L = 2.0, ga = PI * (3.0 - sqrt(5.0));
    static double sx[TB_NF * CL_N], sy[TB_NF * CL_N], sz[TB_NF * CL_N];
    static double fx[TB_NF * CL_N], fy[TB_NF * CL_N], fz[TB_NF * CL_N];
    static double u1[3][TB_NF * CL_N], u2[3][TB_NF * CL_N];
    static skein_wall_image im2[TB_NF * CL_N];
    double tn[CL_N], eq = 0.0, mq = 0.0, eu = 0.0, mu_ = 0.0;
    size_t N = (size_t)TB_NF * CL_N, ni = 0, ni2 = 0, k, zero = 0;
    int i, j;
    (void)state;
    sphere_grid(1.04 * R, 1200);
    for (j = 0; j < CL_N; j++)
        tn[j] = -cos(PI * (j + 0.5) / CL_N);
    for (i = 0; i < TB_NF; i++) {
        double z = 1.0 - (2.0 * i + 1.0) / TB_NF, r = sqrt(1.0 - z * z), ph = ga * i;
        double n0[3] = {r * cos(ph), r * sin(ph), z};
        for (j = 0; j < CL_N; j++) {
            double sj = 0.5 * L * (1.0 + tn[j]);
            k = (size_t)i * CL_N + (size_t)j;
            sx[k] = (R - sj) * n0[0];
            sy[k] = (R - sj) * n0[1];
            sz[k] = (R - sj) * n0[2];
            fx[k] = cos(1.0 + 0.37 * k) / CL_N;
            fy[k] = cos(2.0 + 0.37 * k) / CL_N;
            fz[k] = cos(3.0 + 0.37 * k) / CL_N;
        }
    }
    SKEIN_ASSERT_OK(skein_wall_stokeslet_response_fibers(&solver, &fine, &work, TB_NF, CL_N, tn, sx,
                                                         sy, sz, fx, fy, fz, 1.0, NULL, NULL,
                                                         NULL, qx, qy, qz, cl_img, &ni, &cl_px));
    assert_int_equal(ni, N);
    assert_int_equal(cl_px.nfib, TB_NF);
    for (k = 0; k < ni; k++)
        zero += cl_img[k].f[0] == 0.0 && cl_img[k].f[1] == 0.0 && cl_img[k].f[2] == 0.0;
    assert_true(zero > 0 && zero < N);
    SKEIN_ASSERT_OK(skein_wall_stokeslet_response(&solver, &fine, &work, N, sx, sy, sz, fx, fy, fz,
                                                  1.0, NULL, NULL, NULL, wx, wy, wz, im2, &ni2));
    assert_int_equal(ni2, N - zero);
    for (k = 0; k < geom.n; k++) {
        double d[3] = {qx[k] - wx[k], qy[k] - wy[k], qz[k] - wz[k]}, q[3] = {wx[k], wy[k], wz[k]};
        eq = fmax(eq, norm3(d));
        mq = fmax(mq, norm3(q));
    }
    memset(u1, 0, sizeof u1);
    memset(u2, 0, sizeof u2);
    SKEIN_ASSERT_OK(skein_wall_image_velocity_proxied(&cl_px, ni, cl_img, u1[0], u1[1], u1[2]));
    SKEIN_ASSERT_OK(skein_wall_image_velocity(ni2, im2, 1.0, N, sx, sy, sz, u2[0], u2[1], u2[2]));
    for (k = 0; k < N; k++) {
        double d[3] = {u1[0][k] - u2[0][k], u1[1][k] - u2[1][k], u1[2][k] - u2[2][k]};
        double u[3] = {u2[0][k], u2[1][k], u2[2][k]};
        eu = fmax(eu, norm3(d));
        mu_ = fmax(mu_, norm3(u));
    }
    print_message("tall bed (%d x %d nodes, L = %.0f, %zu nodes above 4 h with a zero image): "
                  "response density vs the unstructured path %.2e, images at the nodes %.2e, of "
                  "their max\n", TB_NF, CL_N, L, zero, eq / mq, eu / mu_);
    assert_true(mq > 0.0 && mu_ > 0.0);
    assert_true(eq / mq < 1e-5);
    assert_true(eu / mu_ < 1e-6);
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
        cmocka_unit_test(sphere_image_reference),
        cmocka_unit_test(blake_and_foot),
        cmocka_unit_test(foot_near_the_centre),
        cmocka_unit_test(point_force_at_fiber_gap),
        cmocka_unit_test(sub_patch_shared),
        cmocka_unit_test(partial_image_weight),
        cmocka_unit_test(no_slip_just_inside),
        cmocka_unit_test(near_wall_other_shapes),
        cmocka_unit_test(point_force_near_other_shapes),
        cmocka_unit_test(sub_patch_shared_spheroid),
        cmocka_unit_test(images_clustered_by_fiber),
        cmocka_unit_test(tall_bed_keeps_every_image),
    };
    return cmocka_run_group_tests_name("wall_near", tests, setup_threads, 0);
}
