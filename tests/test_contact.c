/* Fibers in contact (core/cell/contact.h): the cell grid finds exactly the pairs a brute-force
 * search finds, with distinct cells sharing buckets; the close-pair kernel is the RPY tensor
 * below 2a (closed form), continuous at 2a and 8a and untouched beyond; it keeps the mobility
 * of a dense cluster positive definite where the plain Stokeslet does not; the steric forces
 * are pairwise equal, opposite and central (no net force or torque); and in the coupled
 * solver two fibers crossing through each other step without the runaway of the plain kernel,
 * while the steric repulsion pushes two overlapping fibers apart. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_sim.h"
#include "skein_port.h"
#include "../core/cell/contact.h"
#include "skein_test.h"

static const double PI = 3.14159265358979323846;
/* spheres of radius a: no fiber self mobility to respect (a_pq = a), unit weights */
static const double SPHERES = 1e300;
static const double unit_w[8] = {1, 1, 1, 1, 1, 1, 1, 1};

#define NP 240
static double px[NP], py[NP], pz[NP], fx[NP], fy[NP], fz[NP];
static unsigned key[NP];
static int order[NP], start[NP + 1];

static skein_contact_grid grid_of(size_t N, int n, double h)
{
    skein_contact_grid g;
    g.N = N;
    g.n = n;
    g.h = h;
    g.x = px;
    g.y = py;
    g.z = pz;
    g.key = key;
    g.order = order;
    g.start = start;
    skein_contact_bucket(&g);
    return g;
}

static double lcg(unsigned long long *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* Nodes of `nf` fibers of n nodes in a box of side `box`, random forces. */
static void random_nodes(int nf, int n, double box, unsigned long long seed)
{
    int k;
    for (k = 0; k < nf * n; k++) {
        px[k] = box * lcg(&seed);
        py[k] = box * lcg(&seed);
        pz[k] = box * lcg(&seed);
        fx[k] = lcg(&seed) - 0.5;
        fy[k] = lcg(&seed) - 0.5;
        fz[k] = lcg(&seed) - 0.5;
    }
}

/* The RPY correction G - G_S of source q at target p, by the formulas of contact.h. */
static void blend_ref(double a, double mu, int p, int q, double u[3])
{
    double e[3] = {px[p] - px[q], py[p] - py[q], pz[p] - pz[q]}, f[3] = {fx[q], fy[q], fz[q]};
    double r = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]), A, B, fe, chi = 1, s;
    int k;
    s = 1.0 / (8.0 * PI * mu * r);
    if (r < 2 * a) {
        A = (1.0 - 9.0 * r / (32.0 * a)) / (6.0 * PI * mu * a) - s;
        B = (3.0 * r / (32.0 * a)) / (6.0 * PI * mu * a) - s;
    } else {
        double t = (r - 2 * a) / (6 * a);
        A = s * 2.0 * a * a / (3.0 * r * r);
        B = -s * 2.0 * a * a / (r * r);
        chi = r < 8 * a ? 1.0 - t * t * (3.0 - 2.0 * t) : 0.0;
    }
    fe = (f[0] * e[0] + f[1] * e[1] + f[2] * e[2]) / (r * r);
    for (k = 0; k < 3; k++)
        u[k] = chi * (A * f[k] + B * fe * e[k]);
}

/* Brute force over every pair against the grid, for the RPY term, with many buckets shared:
 * nodes spread over a box much larger than N cells, so distinct cells collide in buckets. */
static void grid_finds_every_close_pair(void **state)
{
    const int nf = 60, n = 4;
    const double a = 0.05, mu = 1.3;
    double ux[NP], uy[NP], uz[NP];
    int p, q;
    size_t pairs = 0, ref_pairs = 0;
    skein_contact_grid g;
    (void)state;
    random_nodes(nf, n, 2.4, 7);
    g = grid_of((size_t)(nf * n), n, 8 * a);
    memset(ux, 0, sizeof ux);
    memset(uy, 0, sizeof uy);
    memset(uz, 0, sizeof uz);
    for (p = 0; p < nf; p++)
        pairs += skein_contact_rpy(&g, p, a, mu, SPHERES, unit_w, fx, fy, fz, ux, uy, uz);
    for (p = 0; p < nf * n; p++) {
        double u[3] = {0, 0, 0}, v[3];
        for (q = 0; q < nf * n; q++) {
            double dx = px[p] - px[q], dy = py[p] - py[q], dz = pz[p] - pz[q];
            if (p / n == q / n || !(dx * dx + dy * dy + dz * dz < 64 * a * a))
                continue;
            blend_ref(a, mu, p, q, v);
            u[0] += v[0];
            u[1] += v[1];
            u[2] += v[2];
            ref_pairs++;
        }
        SKEIN_ASSERT_NEAR(ux[p], u[0], 1e-13 * (1 + fabs(u[0])));
        SKEIN_ASSERT_NEAR(uy[p], u[1], 1e-13 * (1 + fabs(u[1])));
        SKEIN_ASSERT_NEAR(uz[p], u[2], 1e-13 * (1 + fabs(u[2])));
    }
    assert_true(ref_pairs > 50); /* the test has pairs in all three ranges to find */
    assert_int_equal(pairs, ref_pairs);
}

/* One pair at distance r, force along a fixed direction: G_S + correction against RPY. */
static void pair_velocity(double a, double r, double u[3])
{
    double su[3];
    skein_contact_grid g;
    px[0] = py[0] = pz[0] = 0;
    px[1] = 0.6 * r;
    py[1] = 0.8 * r;
    pz[1] = 0;
    fx[1] = 0.3;
    fy[1] = -1.1;
    fz[1] = 0.7;
    fx[0] = fy[0] = fz[0] = 0;
    g = grid_of(2, 1, 8 * a);
    u[0] = u[1] = u[2] = 0;
    skein_contact_rpy(&g, 0, a, 1.0, SPHERES, unit_w, fx, fy, fz, u, u + 1, u + 2);
    {
        double e[3] = {-px[1], -py[1], 0}, fe = (fx[1] * e[0] + fy[1] * e[1]) / (r * r), c = 1 / (8 * PI * r);
        su[0] = c * (fx[1] + fe * e[0]);
        su[1] = c * (fy[1] + fe * e[1]);
        su[2] = c * (fz[1] + fe * e[2]);
    }
    u[0] += su[0];
    u[1] += su[1];
    u[2] += su[2];
}

static void rpy_closed_form(double a, double r, double u[3])
{
    double e[3] = {-0.6, -0.8, 0}, f[3] = {0.3, -1.1, 0.7}, fe = f[0] * e[0] + f[1] * e[1], A, B;
    int k;
    if (r < 2 * a) {
        A = (1 - 9 * r / (32 * a)) / (6 * PI * a);
        B = (3 * r / (32 * a)) / (6 * PI * a);
    } else {
        A = (1 + 2 * a * a / (3 * r * r)) / (8 * PI * r);
        B = (1 - 2 * a * a / (r * r)) / (8 * PI * r);
    }
    for (k = 0; k < 3; k++)
        u[k] = A * f[k] + B * fe * e[k];
}

static void close_pair_is_rpy_and_continuous(void **state)
{
    const double a = 0.0125;
    double u[3], v[3], lo[3], hi[3];
    double rs[] = {0.1 * a, 0.7 * a, 1.5 * a, 1.999 * a};
    int i, k;
    (void)state;
    for (i = 0; i < 4; i++) {
        pair_velocity(a, rs[i], u);
        rpy_closed_form(a, rs[i], v);
        for (k = 0; k < 3; k++)
            SKEIN_ASSERT_NEAR(u[k], v[k], 1e-12 * fabs(v[k]) + 1e-12);
    }
    /* continuous at 2a (RPY both sides) and at 8a (RPY far form -> G_S) */
    pair_velocity(a, 2 * a * (1 - 1e-9), lo);
    pair_velocity(a, 2 * a * (1 + 1e-9), hi);
    for (k = 0; k < 3; k++)
        SKEIN_ASSERT_NEAR(lo[k], hi[k], 1e-6 * fabs(hi[k]));
    pair_velocity(a, 8 * a * (1 - 1e-9), lo);
    pair_velocity(a, 8 * a * (1 + 1e-9), hi);
    for (k = 0; k < 3; k++)
        SKEIN_ASSERT_NEAR(lo[k], hi[k], 1e-6 * fabs(hi[k]));
    /* at r = 0 (skipped by the Stokeslet sums) the pair moves with the RPY self value */
    {
        skein_contact_grid g;
        double w[3] = {0, 0, 0};
        px[0] = py[0] = pz[0] = px[1] = py[1] = pz[1] = 0.5;
        fx[1] = 0.3;
        fy[1] = -1.1;
        fz[1] = 0.7;
        g = grid_of(2, 1, 8 * a);
        assert_int_equal(skein_contact_rpy(&g, 0, a, 1.0, SPHERES, unit_w, fx, fy, fz, w, w + 1, w + 2), 1);
        SKEIN_ASSERT_NEAR(w[1], -1.1 / (6 * PI * a), 1e-12);
    }
    /* pairs of their own radius a_pq: two light nodes 10a apart (a_pq = a) get nothing though
       the search reaches 16a for the heavy ones (a_pq = 2a), and two heavy ones 10a apart do */
    {
        const double wts[2] = {0.01, 1.0};
        double mself = 3.0 / (6 * PI * 2 * a); /* a_pq = 3 w / (6 pi mself) = 2a for w = 1 */
        double u4[3][4];
        skein_contact_grid g;
        memset(u4, 0, sizeof u4);
        px[0] = py[0] = pz[0] = 0;          /* fiber 0: node 0 light, node 1 heavy */
        px[1] = 5, py[1] = pz[1] = 0;
        px[2] = 10 * a, py[2] = pz[2] = 0;  /* fiber 1: node 2 light, node 3 heavy */
        px[3] = 5 + 10 * a, py[3] = pz[3] = 0;
        fx[2] = fx[3] = 0.3;
        fy[2] = fy[3] = -1.1;
        fz[2] = fz[3] = 0.7;
        g = grid_of(4, 2, 16 * a);
        assert_true(fabs(skein_contact_radius(a, 1.0, mself, wts, 2) - 2 * a) < 1e-15);
        assert_int_equal(skein_contact_rpy(&g, 0, a, 1.0, mself, wts, fx, fy, fz, u4[0], u4[1], u4[2]), 1);
        assert_true(u4[0][0] == 0 && u4[1][0] == 0 && u4[2][0] == 0);
        assert_true(u4[1][1] != 0);
    }
    /* beyond 8a: no pair, no change */
    {
        double z3[3] = {0, 0, 0};
        skein_contact_grid g;
        px[1] = 8.0001 * a;
        py[1] = pz[1] = 0;
        px[0] = py[0] = pz[0] = 0;
        g = grid_of(2, 1, 8 * a);
        assert_int_equal(skein_contact_rpy(&g, 0, a, 1.0, SPHERES, unit_w, fx, fy, fz, z3, z3 + 1, z3 + 2), 0);
        assert_true(z3[0] == 0 && z3[1] == 0 && z3[2] == 0);
    }
}

/* In-place Cholesky of the n x n matrix m (lower part): 0 when positive definite. */
static int cholesky(double *m, int n)
{
    int i, j, k;
    for (j = 0; j < n; j++) {
        double d = m[j * n + j];
        for (k = 0; k < j; k++)
            d -= m[j * n + k] * m[j * n + k];
        if (!(d > 0))
            return 1;
        d = sqrt(d);
        m[j * n + j] = d;
        for (i = j + 1; i < n; i++) {
            double s = m[i * n + j];
            for (k = 0; k < j; k++)
                s -= m[i * n + k] * m[j * n + k];
            m[i * n + j] = s / d;
        }
    }
    return 0;
}

/* Column (q, l) of the pair-kernel correction: the flow u[k][p] at every node from a unit force
 * along l at node q, through skein_contact_rpy on fibers 0 .. nf-1 (nf = 0: no correction). */
static void blend_column(const skein_contact_grid *g, int nf, double a, double mself, const double *w, int q, int l,
                         double u[3][NP])
{
    int p;
    memset(u, 0, 3 * sizeof u[0]);
    for (p = 0; p < (int)g->N; p++)
        fx[p] = fy[p] = fz[p] = 0;
    (l == 0 ? fx : l == 1 ? fy : fz)[q] = 1.0;
    for (p = 0; p < nf; p++)
        skein_contact_rpy(g, p, a, 1.0, mself, w, fx, fy, fz, u[0], u[1], u[2]);
}

/* Entry (k, l) of the plain Stokeslet (mu = 1) between nodes p and q (0 when they coincide, as
 * the sums leave them). */
static double stokeslet_entry(int p, int q, int k, int l)
{
    double e[3] = {px[p] - px[q], py[p] - py[q], pz[p] - pz[q]};
    double r2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    return r2 > 0 ? ((k == l) + e[k] * e[l] / r2) / (8 * PI * sqrt(r2)) : 0.0;
}

/* The grand mobility of 40 spheres of radius a packed closer than 2a (self I / (6 pi mu a)):
 * indefinite with the plain Stokeslet between them, positive definite with the blend. The
 * blended matrix is assembled column by column through skein_contact_rpy itself. */
static int mobility_is_definite(int blended, unsigned long long seed, double box)
{
    enum { M = 40, D = 3 * M };
    static double mob[D * D];
    const double a = 0.05;
    int p, q, k, l;
    skein_contact_grid g;
    random_nodes(M, 1, box, seed);
    g = grid_of(M, 1, 8 * a);
    for (q = 0; q < M; q++)
        for (l = 0; l < 3; l++) {
            double u[3][NP];
            blend_column(&g, M, a, SPHERES, unit_w, q, l, u);
            for (p = 0; p < M; p++)
                for (k = 0; k < 3; k++) {
                    double gs = p == q ? (k == l ? 1.0 / (6 * PI * a) : 0.0) : stokeslet_entry(p, q, k, l);
                    mob[(3 * p + k) * D + 3 * q + l] = gs + (blended && p != q ? u[k][p] : 0.0);
                }
        }
    for (p = 0; p < D; p++) /* symmetric, as a mobility must be */
        for (q = 0; q < p; q++)
            SKEIN_ASSERT_NEAR(mob[p * D + q], mob[q * D + p], 1e-12 * fabs(mob[p * D + q]) + 1e-14);
    return cholesky(mob, D) == 0;
}

/* The grand mobility of 40 spheres of radius a = 0.05 packed at mean spacings 0.6a-3a (self
 * I / (6 pi mu a)), assembled column by column through skein_contact_rpy: indefinite with the
 * plain Stokeslet between them, positive definite with the blend, in 20 random packings. */
static void blend_keeps_the_mobility_positive_definite(void **state)
{
    int s, plain_bad = 0;
    (void)state;
    for (s = 0; s < 20; s++) {
        double box = 0.1 + 0.02 * s;
        plain_bad += !mobility_is_definite(0, 1000 + (unsigned long long)s, box);
        if (!mobility_is_definite(1, 1000 + (unsigned long long)s, box))
            fail_msg("blended mobility indefinite for packing %d (box %g)", s, box);
    }
    assert_int_equal(plain_bad, 20);
}

/* The grand mobility of two straight fibers of n nodes (local SBT blocks mob_j / w_j on the
 * diagonal, nothing between nodes of one fiber, the pair kernel between the fibers), crossing
 * at their middle nodes or parallel, `gap` apart: 0 when positive definite. */
static int fiber_pair_definite(int n, int parallel, double gap, int blended)
{
    enum { NN = 2 * 32, DD = 3 * NN };
    static double mob[DD * DD];
    skein_fiber_params fp;
    skein_fiber_disc d;
    double perp, par, mself;
    int N = 2 * n, D = 3 * N, p, q, k, l, mid = n / 2;
    skein_contact_grid g;
    skein_fiber_params_default(&fp);
    SKEIN_ASSERT_OK(skein_fiber_disc_init(&d, n, 1.0));
    skein_fiber_mobility_coeffs(&fp, &perp, &par);
    mself = fmin(perp, par);
    for (p = 0; p < n; p++) {
        double sp = d.s[1 + p];
        px[p] = 0, py[p] = 0, pz[p] = sp;                                 /* fiber 0 along z */
        if (parallel)
            px[n + p] = gap, py[n + p] = 0, pz[n + p] = sp;               /* fiber 1 beside it */
        else
            px[n + p] = gap, py[n + p] = sp - d.s[1 + mid], pz[n + p] = d.s[1 + mid]; /* across */
    }
    g = grid_of((size_t)N, n, 8 * skein_contact_radius(fp.radius, 1.0, mself, d.w, n));
    memset(mob, 0, sizeof mob);
    for (q = 0; q < N; q++)
        for (l = 0; l < 3; l++) {
            double u[3][NP];
            blend_column(&g, blended ? 2 : 0, fp.radius, mself, d.w, q, l, u);
            for (p = 0; p < N; p++)
                for (k = 0; k < 3; k++) {
                    double v = 0;
                    if (p == q) { /* t = z for fiber 0, y (parallel: z) for fiber 1 */
                        int tk = p < n || parallel ? 2 : 1;
                        v = ((k == l) * perp + (par - perp) * (k == tk) * (l == tk)) / d.w[p % n];
                    } else if (p / n != q / n)
                        v = stokeslet_entry(p, q, k, l) + u[k][p];
                    mob[(3 * p + k) * D + 3 * q + l] = v;
                }
        }
    return cholesky(mob, D);
}

/* The fibers' own grand mobility with the pair kernel: definite for 8-32 nodes, crossing or
 * parallel, 0 to 4a apart. With a_pq = a it was indefinite at 16 nodes crossing 0.3a apart
 * (the blended I / (6 pi mu a) at coincidence exceeds a central node's mself / w), with the
 * margin 1.5 for parallel fibers up to 1a apart at 16-32 nodes, with 2 at 24-32 nodes; the
 * plain Stokeslet is indefinite for parallel fibers 0.3a apart. */
static void fibers_keep_a_positive_definite_mobility(void **state)
{
    const double a = 0.0125, gaps[5] = {0, 0.3 * a, a, 2 * a, 4 * a};
    int ns[4] = {8, 16, 24, 32}, i, j, par;
    (void)state;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 5; j++)
            for (par = 0; par < 2; par++)
                if (fiber_pair_definite(ns[i], par, gaps[j], 1) != 0)
                    fail_msg("indefinite: %d nodes, %s, gap %g a", ns[i], par ? "parallel" : "crossing", gaps[j] / a);
    assert_int_equal(fiber_pair_definite(16, 1, 0.3 * a, 0), 1);
}

/* Steric forces on random overlapping fibers: total force and torque of the element forces
 * w_p f_p vanish to rounding; each force matches the brute-force pair sum. */
static void steric_is_equal_opposite_and_central(void **state)
{
    const int nf = 30, n = 8;
    const double k = 3.0, rc = 0.1;
    double w[8], f3[3 * 8], F[3] = {0, 0, 0}, T[3] = {0, 0, 0}, scale = 0;
    int i, j, q;
    size_t pairs = 0;
    skein_contact_grid g;
    (void)state;
    for (j = 0; j < n; j++)
        w[j] = 0.1 + 0.01 * j; /* unequal weights: the law must still balance */
    random_nodes(nf, n, 0.6, 3);
    g = grid_of((size_t)(nf * n), n, rc);
    for (i = 0; i < nf; i++) {
        pairs += skein_contact_steric(&g, i, k, rc, w, f3);
        for (j = 0; j < n; j++) {
            int p = i * n + j;
            double e[3] = {0, 0, 0}, fp[3];
            for (q = 0; q < nf * n; q++) {
                double d[3] = {px[p] - px[q], py[p] - py[q], pz[p] - pz[q]};
                double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), c;
                if (q / n == i || !(r < rc))
                    continue;
                c = k * (1 - r / rc) * (1 - r / rc) * w[q % n] / r;
                e[0] += c * d[0];
                e[1] += c * d[1];
                e[2] += c * d[2];
            }
            for (q = 0; q < 3; q++) {
                SKEIN_ASSERT_NEAR(f3[3 * j + q], e[q], 1e-13 * (1 + fabs(e[q])));
                fp[q] = w[j] * f3[3 * j + q];
                F[q] += fp[q];
                scale += fabs(fp[q]);
            }
            T[0] += py[p] * fp[2] - pz[p] * fp[1];
            T[1] += pz[p] * fp[0] - px[p] * fp[2];
            T[2] += px[p] * fp[1] - py[p] * fp[0];
        }
    }
    assert_true(pairs > 100 && scale > 0);
    for (q = 0; q < 3; q++) {
        SKEIN_ASSERT_NEAR(F[q], 0.0, 1e-14 * scale);
        SKEIN_ASSERT_NEAR(T[q], 0.0, 1e-14 * scale);
    }
}

/* ---- in the coupled solver --------------------------------------------------------------- */

static skein_sim sim;
static skein_sim_work work;

static skein_status two_fibers(const double *an, const double *dr, double steric, double sigma, double dt)
{
    skein_sim_def def;
    skein_sim_def_default(&def);
    def.params.fiber.nodes = 16;
    def.params.fiber.motor_force = sigma;
    def.params.steric_strength = steric;
    def.count = 2;
    def.anchors = an;
    def.dirs = dr;
    def.dt0 = dt;
    return skein_sim_init(&sim, &work, &def);
}

static void run_to(double t_end)
{
    int bad;
    while (sim.set.t < t_end - 1e-12) {
        skein_status st = skein_sim_step(&sim, &work, t_end, &bad);
        if (st != SKEIN_OK)
            fail_msg("step at t = %g failed: %s (fiber %d)", sim.set.t, skein_status_name(st), bad);
    }
}

static double tip_gap(void)
{
    double t0[3], t1[3];
    skein_fiber_tip(&sim.set.disc, &sim.set.fiber[0], t0);
    skein_fiber_tip(&sim.set.disc, &sim.set.fiber[1], t1);
    return sqrt((t0[0] - t1[0]) * (t0[0] - t1[0]) + (t0[1] - t1[1]) * (t0[1] - t1[1]) + (t0[2] - t1[2]) * (t0[2] - t1[2]));
}

static double node_gap(void)
{
    double x0[3 * SKEIN_FIBER_NODES], x1[3 * SKEIN_FIBER_NODES], best = 1e300;
    int n = sim.set.disc.n, i, j;
    skein_fiber_nodes(&sim.set.disc, &sim.set.fiber[0], x0);
    skein_fiber_nodes(&sim.set.disc, &sim.set.fiber[1], x1);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double d[3] = {x0[3 * i] - x1[3 * j], x0[3 * i + 1] - x1[3 * j + 1], x0[3 * i + 2] - x1[3 * j + 2]};
            double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (r < best)
                best = r;
        }
    return best;
}

/* Two fibers whose nodes sit 0.3 a apart where they cross, buckling under the motors: with
 * the plain Stokeslet between them the crossing pair would move faster than the fibers' own
 * mobility allows; the regularised step stays at the bed's speed and the default stepper
 * goes on. */
static void crossing_fibers_step_at_the_bed_speed(void **state)
{
    /* fiber 0 along z from the origin; fiber 1 along y through (0.3 a, 0, s0) with s0 the
       arclength of fiber 0's node 8, so that node pair is 0.3 a apart */
    skein_fiber_disc d;
    double an[6], dr[6] = {0, 0, 1, 0, 1, 0}, a = 0.0125, s8;
    int bad, k;
    (void)state;
    SKEIN_ASSERT_OK(skein_fiber_disc_init(&d, 16, 1.0));
    s8 = d.s[1 + 8];
    an[0] = an[1] = an[2] = 0;
    an[3] = 0.3 * a;
    an[4] = -d.s[1 + 8];
    an[5] = s8;
    SKEIN_ASSERT_OK(two_fibers(an, dr, 0, 0.05, 0.01));
    assert_true(node_gap() < 0.31 * a);
    for (k = 0; k < 20; k++) {
        skein_status st = skein_sim_step(&sim, &work, 1.0, &bad);
        if (st != SKEIN_OK)
            fail_msg("step %d at t = %g: %s (fiber %d)", k, sim.set.t, skein_status_name(st), bad);
        assert_true(work.close_pairs > 0);
        /* the motors' free speed is sigma / zeta ~ 0.05 * 0.4; ~1 would be the runaway */
        assert_true(skein_fiber_set_max_speed(&sim.set) < 0.1);
        if (sim.set.t >= 1.0)
            break;
    }
}

/* Two parallel fibers 3a apart (inside the default range 4a): without forces nothing moves;
 * the steric repulsion pushes them apart. (Deeper in, at 0.5a, line elements of two fibers
 * see each other's flow as strongly as their own and the pair barely separates: docs/fibers.md.) */
static void steric_pushes_close_fibers_apart(void **state)
{
    double an[6] = {0, 0, 0, 0.0375, 0, 0}, dr[6] = {0, 0, 1, 0, 0, 1}, g0, g1;
    (void)state;
    SKEIN_ASSERT_OK(two_fibers(an, dr, 0, 0, 0.01));
    g0 = tip_gap();
    run_to(0.2);
    SKEIN_ASSERT_NEAR(tip_gap(), g0, 1e-9); /* straight, unforced: at rest */
    SKEIN_ASSERT_OK(two_fibers(an, dr, 30.0, 0, 0.01));
    assert_true(work.steric_pairs > 0);
    run_to(1.0);
    g1 = tip_gap();
    print_message("steric: tip gap %.6g -> %.6g at t = %g (closest nodes %.6g)\n", g0, g1, sim.set.t, node_gap());
    assert_true(g1 > 1.05 * g0);
}

/* The coupled solve with a force independent of the unknowns (a dead body load): its true
 * residual, rebuilt here from the public block API and a direct Stokeslet sum, is at the GMRES
 * tolerance. (With that force inside the GMRES operator, which made it affine, the solver
 * reported convergence at a true residual of 0.13.) */
static void affine_forces_solve_to_tolerance(void **state)
{
    static skein_fiber old[2];
    static skein_fiber_block blk[2];
    skein_sim_def def;
    double an[6] = {0, 0, 0, 0.5, 0, 0}, dr[6] = {0, 0, 1, 0, 0, 1};
    double x[2][3 * 16], sx[2][16], sy[2][16], sz[2][16], F[2][3][16], z[2][4 * 16], num = 0, den = 0;
    int bad, i, j, n = 16;
    (void)state;
    skein_sim_def_default(&def);
    def.params.fiber.nodes = n;
    def.params.fiber.time_order = 1;
    def.params.fiber.body_force[0] = 0.2;
    def.params.time_tol = 0;
    def.params.stepper.adaptive = 0;
    def.params.gmres_tol = 1e-11;
    def.count = 2;
    def.anchors = an;
    def.dirs = dr;
    def.dt0 = 0.05;
    SKEIN_ASSERT_OK(skein_sim_init(&sim, &work, &def));
    memcpy(old, sim.set.fiber, sizeof old);
    SKEIN_ASSERT_OK(skein_sim_step(&sim, &work, 0.05, &bad));
    assert_true(sim.gmres_iters > 0);
    assert_int_equal(work.close_pairs, 0); /* 0.5 apart: beyond 8 a_pq, the plain kernel alone */
    for (i = 0; i < 2; i++) {
        SKEIN_ASSERT_OK(skein_fiber_block_build(&sim.set.disc, &sim.set.params, &old[i], 0.05, &blk[i]));
        memcpy(z[i], sim.set.fiber[i].w, sizeof(double) * 3 * (size_t)n);
        memcpy(z[i] + 3 * n, sim.set.fiber[i].q, sizeof(double) * (size_t)n);
        skein_fiber_nodes(&sim.set.disc, &old[i], x[i]);
        {
            double f3[3 * 16];
            skein_fiber_block_force(&sim.set.disc, &blk[i], z[i], f3);
            for (j = 0; j < n; j++) {
                sx[i][j] = x[i][3 * j];
                sy[i][j] = x[i][3 * j + 1];
                sz[i][j] = x[i][3 * j + 2];
                F[i][0][j] = sim.set.disc.w[j] * f3[3 * j];
                F[i][1][j] = sim.set.disc.w[j] * f3[3 * j + 1];
                F[i][2][j] = sim.set.disc.w[j] * f3[3 * j + 2];
            }
        }
    }
    for (i = 0; i < 2; i++) {
        double ux[16] = {0}, uy[16] = {0}, uz[16] = {0}, u3[3 * 16], y[4 * 16], r[4 * 16];
        int o = 1 - i;
        SKEIN_ASSERT_OK(skein_stokeslet_sum((size_t)n, sx[i], sy[i], sz[i], (size_t)n, sx[o], sy[o], sz[o], F[o][0],
                                            F[o][1], F[o][2], 1.0, ux, uy, uz));
        for (j = 0; j < n; j++) {
            u3[3 * j] = ux[j];
            u3[3 * j + 1] = uy[j];
            u3[3 * j + 2] = uz[j];
        }
        skein_fiber_block_apply(&sim.set.disc, &blk[i], z[i], y);
        skein_fiber_block_rhs(&blk[i], u3, r);
        for (j = 0; j < 4 * n; j++) {
            num += (y[j] - r[j]) * (y[j] - r[j]);
            den += r[j] * r[j];
        }
    }
    print_message("true relative residual %.3g after %d GMRES iterations\n", sqrt(num / den), sim.gmres_iters);
    assert_true(sqrt(num / den) < 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(grid_finds_every_close_pair),
        cmocka_unit_test(close_pair_is_rpy_and_continuous),
        cmocka_unit_test(blend_keeps_the_mobility_positive_definite),
        cmocka_unit_test(fibers_keep_a_positive_definite_mobility),
        cmocka_unit_test(steric_is_equal_opposite_and_central),
        cmocka_unit_test(crossing_fibers_step_at_the_bed_speed),
        cmocka_unit_test(steric_pushes_close_fibers_apart),
        cmocka_unit_test(affine_forces_solve_to_tolerance),
    };
    return cmocka_run_group_tests_name("contact", tests, 0, 0);
}
