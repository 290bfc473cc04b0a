/* Active carpet: the single-layer boundary integral for cells of revolution about x
 * (solver = bie; docs/carpet.md section 2).
 *
 * Unknowns: the tractions q (force per area on the fluid) on the wall D and the nucleus N,
 * with u = S_S[fbar] + S_D[q_w] + S_N[q_n] and u = 0 on D, the rigid motion on N. Every
 * surface (D, S, N) is a surface of revolution about x, so in cylindrical components
 * (x, rho, phi) and azimuthal modes e^{i m phi} the single layer is diagonal in m: per mode
 * a 1-D integral along the generating curve with the ring kernel
 *     K_m(t, t') = int_0^{2 pi} G_cyl(t, t', psi) e^{i m psi} dpsi,
 * log-singular at t' = t. Discretisation (Nystrom with interpolation): the unknowns are the
 * modal values at the Gauss rings of each grid (collocation at the rings); for each target
 * ring the t' integral runs on Gauss panels that are bisected until each is farther from
 * the target than its length, and on the two panels touching the target itself a
 * substitution t' = t + L s^5 removes the log singularity; the density at the quadrature
 * points is the parity-aware Lagrange interpolant in cos t of the ring values (mode m of a
 * smooth field is sin^|m| t times a polynomial in cos t for the x component, and sin^|m+-1|
 * for rho, phi). The psi integral is the trapezoidal rule (periodic) when the source ring
 * is far compared to its radius and Gauss panels graded towards psi = 0 otherwise. The same
 * quadrature evaluates the flow at any point (near evaluation by the same bisection).
 * Real form: with the families A = (Re c_x, Re c_rho, -Im c_phi), B = (Im c_x, Im c_rho,
 * Re c_phi) of the complex mode c_m, both obey one real system per mode (cos entries of the
 * even kernel components, sin entries of the odd ones); one LU per mode, two right sides.
 * The single layer of a closed surface has the normal as null vector (a uniform pressure
 * jump moves no fluid): mode 0 gets the rank-one term n (x) int n.q dS on D and on N. */
#include <math.h>
#include <string.h>
#include "skein_carpet.h"
#include "skein_la.h"
#include "skein_port.h"
#include "skein_stokes.h"
#include "skein_gmres.h"
#include "../base/elem.h"
#include "../base/lanes.h"
#include "carpet_bie.h"

#define PI_ 3.14159265358979323846
#define BIE_QMAX 4096      /* t' points per target and curve */
#define BIE_MODES_MAX (SKEIN_CARPET_RINGS_CAP + 1)
#define BIE_SING_POWER 5   /* t' = t + L s^p on the panels touching a target on the curve */
#define BIE_DEPTH_MAX 48   /* bisections of a t' panel */
#define BIE_PSI_LEVELS 60  /* graded psi panels towards 0 */
#define BIE_FAR_SPACINGS 6.0 /* evaluation: plain ring-grid sums for surfaces this many spacings away */
enum { GL_BASE = 0, GL_GRADED, GL_SING };
static const int gl_n[3] = {16, 12, 20};
enum { CV_WALL = 0, CV_NUC, CV_S };

typedef struct bie_curve {
    int kind, n;
    double a, b, l, xc, r;
    const double *ct, *st, *lam;
} bie_curve;

typedef struct qrule {
    int n, overflow;
    double t[BIE_QMAX], w[BIE_QMAX];
} qrule;

int skein_carpet_bie_modes(const skein_carpet_params *p)
{
    int nt = p->wall_rings, l = (int)floor(p->filter * (nt - 1) + 1e-9);
    if (l < 1)
        l = 1;
    return l > nt - 1 ? nt - 1 : l;
}

int skein_carpet_bie_coupled(const skein_carpet_params *p)
{
    return p->solver == SKEIN_CARPET_SOLVER_BIE && p->has_nucleus &&
           (p->bie_coupled || p->nucleus_center[1] != 0.0 || p->nucleus_center[2] != 0.0);
}

/* Mirror of the nucleus collocation azimuths that maps the nucleus's points onto each other
 * and keeps each point's ring about x (the cortex's axis), so that both points share the
 * cortex-frame ring table (pair_setup): the reflection y -> -y (phi -> pi - phi) when the
 * nucleus centre has y = 0, z -> -z (phi -> -phi) when it has z = 0, none otherwise. Returns
 * the partner of azimuth j of na (j itself without a mirror or on the mirror plane). */
static int mirror_az(const skein_carpet_params *p, int na, int j)
{
    if (p->nucleus_center[1] == 0.0)
        return ((na / 2 - j) % na + na) % na;
    if (p->nucleus_center[2] == 0.0)
        return (na - j) % na;
    return j;
}

/* The azimuths j <= mirror_az(j) in increasing order (one per pair); returns their count. */
static int mirror_reps(const skein_carpet_params *p, int na, int *rep)
{
    int j, n = 0;
    for (j = 0; j < na; j++)
        if (j <= mirror_az(p, na, j))
            rep[n++] = j;
    return n;
}

/* Layout of the coupled path in the system buffer, after the per-mode LUs (doubles):
 * [0] nucleus -> near wall node rows (3 nnear x nun), [1] wall -> nucleus ring tables (nuq x
 * 9 (M + 1) nt: one per mirror pair of nucleus collocation points, ring_table), [2] S ->
 * nucleus ring tables (the same), [3] nucleus collocation points and weights (4 nc), then
 * per point the cortex-frame azimuth's cos, sin and the synthesis weights w cos, w sin (m
 * phi) of modes 0..M (nc (2 + 2 (M + 1))), [4] GMRES work, [5] vectors (b, y, z, tmp: 4
 * nall; compact densities nuw + nun; velocities 3 nw + 3 nc; point forces 3 nc; modes 2 (M +
 * 1) 3 max(nt, nnt)), [6] per-worker row scratch (SKEIN_MAX_THREADS x 9 (M + 1) max(nt,
 * nnt)), [7] end. nuw, nun: modal unknowns of one body (2 (M + 1) 3 rings), nall = nuw + nun,
 * nc = nnt na with na = 2 (M + 1) azimuths (no aliasing of modes <= M), nuq = nnt times the
 * azimuths of mirror_reps. */
static void pair_layout(const skein_carpet_params *p, size_t base, int nt, int nnt, int M, size_t nnear,
                        size_t off[8])
{
    const size_t m2 = 2 * (size_t)(M + 1), nuw = m2 * 3 * nt, nun = m2 * 3 * nnt, nall = nuw + nun;
    const size_t nc = (size_t)nnt * m2, nw = 2 * (size_t)nt * nt, nmax = (size_t)(nt > nnt ? nt : nnt);
    int rep[2 * BIE_MODES_MAX];
    const size_t nuq = (size_t)nnt * (size_t)mirror_reps(p, (int)m2, rep), tab = 9 * (size_t)(M + 1) * nt;
    off[0] = base;
    off[1] = off[0] + 3 * nnear * nun;
    off[2] = off[1] + nuq * tab;
    off[3] = off[2] + nuq * tab;
    off[4] = off[3] + 4 * nc + nc * (2 + m2);
    off[5] = off[4] + skein_gmres_work_doubles(nall);
    off[6] = off[5] + 4 * nall + nall + 3 * nw + 3 * nc + 3 * nc + m2 * 3 * nmax + nall;
    off[7] = off[6] + (size_t)SKEIN_MAX_THREADS * 9 * (size_t)(M + 1) * nmax;
}

/* Is a wall node within bie_near (default BIE_FAR_SPACINGS) nucleus spacings of the nucleus
 * (its flow there then needs the near-singular quadrature)? `slack` > 1 for the size query. */
static int near_nucleus(const skein_carpet_params *p, double x, double y, double z, double slack)
{
    const double dx = x - p->nucleus_center[0], dy = y - p->nucleus_center[1], dz = z - p->nucleus_center[2];
    const double h = PI_ * p->nucleus_radius / p->nucleus_rings, ns = p->bie_near > 0 ? p->bie_near : BIE_FAR_SPACINGS;
    return sqrt(dx * dx + dy * dy + dz * dz) - p->nucleus_radius < slack * ns * h;
}

size_t skein_carpet_bie_doubles(const skein_carpet_params *p)
{
    size_t nt = (size_t)p->wall_rings, n3 = 3 * (nt + (p->has_nucleus ? (size_t)p->nucleus_rings : 0));
    const int M = skein_carpet_bie_modes(p);
    size_t base = (size_t)(M + 1) * (n3 * n3 + n3 * 3 * nt), off[8], nnear = 0;
    double x[SKEIN_CARPET_RINGS_CAP], w[SKEIN_CARPET_RINGS_CAP], b = p->axes[1], cc = p->axes[2];
    int i, j, np = 2 * p->wall_rings;
    if (!skein_carpet_bie_coupled(p))
        return base;
    if (p->wall_rings > SKEIN_CARPET_RINGS_CAP || p->nucleus_rings < 1 ||
        skein_quad_gauss_legendre(p->wall_rings, x, w) != SKEIN_OK)
        return base;
    if (p->shape == SKEIN_CARPET_SPHERE)
        b = cc = p->axes[0];
    else if (p->shape == SKEIN_CARPET_SPHEROID)
        cc = b;
    /* the near wall nodes, counted with 2% slack over init's test (rounding of the nodes) */
    for (i = 0; i < p->wall_rings; i++)
        for (j = 0; j < np; j++) {
            const double st = sqrt(1.0 - x[i] * x[i]), ph = 2.0 * PI_ * j / np;
            nnear += (size_t)near_nucleus(p, p->axes[0] * x[i], b * st * skein_cos(ph), cc * st * skein_sin(ph), 1.02);
        }
    pair_layout(p, base, p->wall_rings, p->nucleus_rings, M, nnear, off);
    return off[7];
}

/* ---- geometry of the generating curves --------------------------------------------------- */

static bie_curve curve_of(const skein_carpet *c, int kind)
{
    bie_curve cv;
    cv.kind = kind;
    cv.a = c->par.axes[0];
    cv.b = c->par.axes[1];
    cv.l = c->par.offset;
    cv.xc = c->par.nucleus_center[0];
    cv.r = c->par.nucleus_radius;
    cv.n = kind == CV_NUC ? c->nnt : c->nt;
    cv.ct = c->bct[kind == CV_NUC];
    cv.st = c->bst[kind == CV_NUC];
    cv.lam = c->blam[kind == CV_NUC];
    return cv;
}

/* Point (X, R) of the curve at cos t, sin t, and J = R |dC/dt| (dS = J dt dphi). */
static void curve_cs(const bie_curve *cv, double ct, double st, double *X, double *R, double *J)
{
    if (cv->kind == CV_NUC) {
        *X = cv->xc + cv->r * ct;
        *R = cv->r * st;
        *J = cv->r * cv->r * st;
    } else {
        const double a = cv->a, b = cv->b, N = sqrt(b * b * ct * ct + a * a * st * st);
        if (cv->kind == CV_WALL) {
            *X = a * ct;
            *R = b * st;
            *J = b * st * N;
        } else {
            /* S = D + l n_in, n_in = -(b cos t, a sin t) / N */
            const double l = cv->l, Np = (a * a - b * b) * st * ct / N;
            const double dX = -st * (a - l * b / N) + ct * l * b * Np / (N * N);
            const double dR = ct * (b - l * a / N) + st * l * a * Np / (N * N);
            *X = ct * (a - l * b / N);
            *R = st * (b - l * a / N);
            *J = *R * sqrt(dX * dX + dR * dR);
        }
    }
}

static void curve_at(const bie_curve *cv, double t, double *X, double *R, double *J)
{
    curve_cs(cv, skein_cos(t), skein_sin(t), X, R, J);
}

static double dist_at(const bie_curve *cv, double t, double X0, double R0)
{
    double X, R, J;
    curve_at(cv, t, &X, &R, &J);
    return sqrt((X - X0) * (X - X0) + (R - R0) * (R - R0));
}

/* Nearest point of the curve to (X0, R0) in the meridian half plane: a sampled bracket and
 * golden-section search. Returns the distance, *tc its parameter. */
static double curve_closest(const bie_curve *cv, double X0, double R0, double *tc)
{
    const int ns = 128;
    const double g = 0.5 * (sqrt(5.0) - 1.0);
    double best = HUGE_VAL, lo, hi, x1, x2, f1, f2;
    int k, kb = 0, it;
    for (k = 0; k <= ns; k++) {
        double d = dist_at(cv, PI_ * k / ns, X0, R0);
        if (d < best) {
            best = d;
            kb = k;
        }
    }
    lo = PI_ * (kb > 0 ? kb - 1 : 0) / ns;
    hi = PI_ * (kb < ns ? kb + 1 : ns) / ns;
    x1 = hi - g * (hi - lo);
    x2 = lo + g * (hi - lo);
    f1 = dist_at(cv, x1, X0, R0);
    f2 = dist_at(cv, x2, X0, R0);
    for (it = 0; it < 80 && hi - lo > 1e-15; it++) {
        if (f1 < f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = dist_at(cv, x1, X0, R0);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = dist_at(cv, x2, X0, R0);
        }
    }
    *tc = 0.5 * (lo + hi);
    f1 = dist_at(cv, *tc, X0, R0);
    if (f1 > best) { /* an end of [0, pi] (a pole) was the nearest sample */
        *tc = PI_ * kb / ns;
        return best;
    }
    return f1;
}

/* ---- quadrature along the curve ---------------------------------------------------------- */

static void add_gl(const skein_carpet *c, qrule *q, int rule, double a, double b)
{
    const int n = gl_n[rule];
    int k;
    if (q->n + n > BIE_QMAX) {
        q->overflow = 1;
        return;
    }
    for (k = 0; k < n; k++) {
        q->t[q->n] = a + (b - a) * c->bglx[rule][k];
        q->w[q->n] = (b - a) * c->bglw[rule][k];
        q->n++;
    }
}

/* Panel touching the log singularity at tc: t' = tc + L s^p (L signed). */
static void add_sing(const skein_carpet *c, qrule *q, double tc, double L)
{
    const int n = gl_n[GL_SING], p = BIE_SING_POWER;
    int k;
    if (q->n + n > BIE_QMAX) {
        q->overflow = 1;
        return;
    }
    for (k = 0; k < n; k++) {
        const double s = c->bglx[GL_SING][k], sp1 = s * s * s * s; /* s^(p-1), p = 5 */
        q->t[q->n] = tc + L * sp1 * s;
        q->w[q->n] = fabs(L) * p * sp1 * c->bglw[GL_SING][k];
        q->n++;
    }
}

/* Gauss panel [a, b], bisected while the target is nearer than 0.6 of its arc length. */
static void add_panel(const skein_carpet *c, qrule *q, const bie_curve *cv, double X0, double R0, double tc,
                      double dmin, double a, double b, int depth)
{
    double Xa, Ra, Xb, Rb, Xm, Rm, J, arc, dp;
    const double m = 0.5 * (a + b);
    curve_at(cv, a, &Xa, &Ra, &J);
    curve_at(cv, b, &Xb, &Rb, &J);
    curve_at(cv, m, &Xm, &Rm, &J);
    arc = sqrt((Xm - Xa) * (Xm - Xa) + (Rm - Ra) * (Rm - Ra)) + sqrt((Xb - Xm) * (Xb - Xm) + (Rb - Rm) * (Rb - Rm));
    if (tc >= a && tc <= b)
        dp = dmin;
    else {
        const double da = sqrt((Xa - X0) * (Xa - X0) + (Ra - R0) * (Ra - R0));
        const double db = sqrt((Xb - X0) * (Xb - X0) + (Rb - R0) * (Rb - R0));
        dp = da < db ? da : db;
    }
    if (dp >= 0.6 * arc || depth >= BIE_DEPTH_MAX) {
        add_gl(c, q, GL_BASE, a, b);
        return;
    }
    add_panel(c, q, cv, X0, R0, tc, dmin, a, m, depth + 1);
    add_panel(c, q, cv, X0, R0, tc, dmin, m, b, depth + 1);
}

/* Rule for the integral over t' in [0, pi] of a target at (X0, R0), nearest point tc at
 * distance dmin; self = the target lies on the curve at tc. */
static void build_rule(const skein_carpet *c, qrule *q, const bie_curve *cv, double X0, double R0, double tc,
                       double dmin, int self)
{
    const int nb = cv->n < 12 ? 6 : (cv->n + 1) / 2;
    const double H = PI_ / nb, Ls = fmin(0.5 * H, 0.5 / (cv->n + 1));
    int k;
    q->n = q->overflow = 0;
    for (k = 0; k < nb; k++) {
        const double a = H * k, b = k == nb - 1 ? PI_ : H * (k + 1);
        if (self && tc >= a && (tc < b || k == nb - 1)) {
            const double l1 = fmin(Ls, tc - a), l2 = fmin(Ls, b - tc);
            if (tc - l1 > a)
                add_panel(c, q, cv, X0, R0, tc, 0.0, a, tc - l1, 0);
            if (l1 > 0)
                add_sing(c, q, tc, -l1);
            if (l2 > 0)
                add_sing(c, q, tc, l2);
            if (tc + l2 < b)
                add_panel(c, q, cv, X0, R0, tc, 0.0, tc + l2, b, 0);
            self = 0;
        } else
            add_panel(c, q, cv, X0, R0, tc, dmin, a, b, 0);
    }
}

/* ---- the ring kernel ----------------------------------------------------------------------- */

typedef struct ring_pair {
    double A, dR, d2, rr, R0, R1;
    int M;
    double *kr;
} ring_pair;

/* One psi point of weight w (full-circle integral): the 9 real-form entries times cos or
 * sin (m psi) for every mode. Entries, target frame at phi = 0, source at psi:
 * [xx, x rho, x phi; rho x, rho rho, rho phi; -phi x, -phi rho, phi phi] (times 8 pi mu). */
static void psi_point(const ring_pair *p, double psi, double w)
{
    const double s2 = skein_sin(0.5 * psi), cps = skein_cos(psi), sps = skein_sin(psi);
    const double r2 = p->d2 + 4.0 * p->rr * s2 * s2, ri = 1.0 / sqrt(r2), ri3 = ri / r2;
    const double A = p->A, Bt = p->dR + 2.0 * p->R1 * s2 * s2, Ct = -p->R1 * sps;
    const double Bs = p->dR - 2.0 * p->R0 * s2 * s2, Cs = -p->R0 * sps;
    double g[9], cm = 1.0, sm = 0.0;
    double *kr = p->kr;
    int m;
    g[0] = ri + A * A * ri3;
    g[1] = A * Bs * ri3;
    g[2] = A * Cs * ri3;
    g[3] = Bt * A * ri3;
    g[4] = cps * ri + Bt * Bs * ri3;
    g[5] = -sps * ri + Bt * Cs * ri3;
    g[6] = -(Ct * A * ri3);
    g[7] = -(sps * ri + Ct * Bs * ri3);
    g[8] = cps * ri + Ct * Cs * ri3;
    for (m = 0; m <= p->M; m++, kr += 9) {
        const double wc = w * cm, ws = w * sm, cn = cm * cps - sm * sps;
        kr[0] += wc * g[0];
        kr[1] += wc * g[1];
        kr[2] += ws * g[2];
        kr[3] += wc * g[3];
        kr[4] += wc * g[4];
        kr[5] += ws * g[5];
        kr[6] += ws * g[6];
        kr[7] += ws * g[7];
        kr[8] += wc * g[8];
        sm = sm * cps + cm * sps;
        cm = cn;
    }
}

/* kr[9 m + e] = int_0^{2 pi} of the entries for target ring (X0, R0), source ring (X1, R1). */
static void ring_kernel(const skein_carpet *c, double X0, double R0, double X1, double R1, double *kr)
{
    ring_pair p;
    double beta;
    int k;
    p.A = X0 - X1;
    p.dR = R0 - R1;
    p.d2 = p.A * p.A + p.dR * p.dR;
    p.rr = R0 * R1;
    p.R0 = R0;
    p.R1 = R1;
    p.M = c->bm;
    p.kr = kr;
    memset(kr, 0, sizeof(double) * 9 * (size_t)(c->bm + 1));
    beta = p.rr > 0 ? sqrt(p.d2 / p.rr) : HUGE_VAL;
    if (beta >= 0.5) {
        /* periodic and analytic in a strip of half width ~beta: trapezoidal rule */
        int N = 2 * c->bm + 8 + (beta < 1e3 ? (int)ceil(40.0 / beta) : 0);
        double h;
        N += N % 2;
        h = 2.0 * PI_ / N;
        for (k = 0; k <= N / 2; k++)
            psi_point(&p, h * k, (k == 0 || 2 * k == N) ? h : 2.0 * h);
    } else {
        /* Gauss panels on [0, pi] (x 2: the integrands are even), the first one graded
         * towards the near singularity at psi = 0 (width beta) */
        int nb = (int)ceil(PI_ * (c->bm + 1) / 16.0), lev, i;
        double H, x;
        if (nb < 4)
            nb = 4;
        H = PI_ / nb;
        for (k = 1; k < nb; k++)
            for (i = 0; i < gl_n[GL_BASE]; i++)
                psi_point(&p, H * (k + c->bglx[GL_BASE][i]), 2.0 * H * c->bglw[GL_BASE][i]);
        x = H;
        for (lev = 0; x > beta && lev < BIE_PSI_LEVELS; lev++, x *= 0.5)
            for (i = 0; i < gl_n[GL_GRADED]; i++)
                psi_point(&p, x * (0.5 + 0.5 * c->bglx[GL_GRADED][i]), x * c->bglw[GL_GRADED][i]);
        for (i = 0; i < gl_n[GL_GRADED]; i++)
            psi_point(&p, x * c->bglx[GL_GRADED][i], 2.0 * x * c->bglw[GL_GRADED][i]);
    }
}

/* Lagrange rows in cos t at a point of the curve: even (polynomial) and odd (sin t times a
 * polynomial) parity. */
static void lagrange_rows(const bie_curve *cv, double ctq, double stq, double *Le, double *Lo)
{
    double s = 0.0;
    int j, hit = -1;
    for (j = 0; j < cv->n; j++) {
        const double d = ctq - cv->ct[j];
        if (d == 0.0) {
            hit = j;
            break;
        }
        Le[j] = cv->lam[j] / d;
        s += Le[j];
    }
    for (j = 0; j < cv->n; j++) {
        Le[j] = hit >= 0 ? (j == hit ? 1.0 : 0.0) : Le[j] / s;
        Lo[j] = Le[j] * stq / cv->st[j];
    }
}

/* Parity of mode m of component b (0 = x: m; rho, phi: m + 1). */
static int parity(int b, int m) { return (b == 0 ? m : m + 1) & 1; }

/* Point k of the rule on curve cv for the target ring (X0, R0): the ring kernel kr of every
 * mode, the Lagrange rows of the density there; returns the weight w J / (8 pi mu). */
static double rule_point(const skein_carpet *c, const bie_curve *cv, const qrule *q, int k, double X0, double R0,
                         double *kr, double *Le, double *Lo)
{
    const double ctq = skein_cos(q->t[k]), stq = skein_sin(q->t[k]);
    double X1, R1, J1;
    curve_cs(cv, ctq, stq, &X1, &R1, &J1);
    ring_kernel(c, X0, R0, X1, R1, kr);
    lagrange_rows(cv, ctq, stq, Le, Lo);
    return q->w[k] * J1 / (8.0 * PI_ * c->par.viscosity);
}

/* ---- assembly ---------------------------------------------------------------------------- */

typedef struct asm_ctx {
    skein_carpet *c;
    size_t stride; /* doubles per mode in c->lu */
} asm_ctx;

static void node_of(const skein_carpet *c, int ring, double *X, double *R, double *t, int *kind)
{
    bie_curve cv;
    double J;
    *kind = ring < c->nt ? CV_WALL : CV_NUC;
    cv = curve_of(c, *kind);
    if (*kind == CV_NUC)
        ring -= c->nt;
    curve_cs(&cv, cv.ct[ring], cv.st[ring], X, R, &J);
    *t = skein_acos(cv.ct[ring]);
}

static void asm_range(void *vctx, size_t b0, size_t e0, int worker)
{
    const asm_ctx *ctx = (const asm_ctx *)vctx;
    skein_carpet *c = ctx->c;
    qrule qr, *q = &qr; /* 64 KiB on the worker's stack */
    double kr[9 * BIE_MODES_MAX], Le[SKEIN_CARPET_RINGS_CAP], Lo[SKEIN_CARPET_RINGS_CAP];
    const int n3 = c->bn3, nt = c->nt, M = c->bm;
    size_t it;
    (void)worker;
    for (it = b0; it < e0; it++) {
        const int i = (int)it;
        double X0, R0, ti;
        int tkind, src;
        node_of(c, i, &X0, &R0, &ti, &tkind);
        for (src = CV_WALL; src <= CV_S; src++) {
            bie_curve cv;
            double tc = ti, dmin = 0.0;
            int self = src == tkind, k, m, a, b, j;
            if (src == CV_NUC && c->nn == 0)
                continue;
            /* coupled bodies: each body's own operator only (the cross terms and S on the
             * nucleus are off the common axis: pair_setup) */
            if (c->bpair && (tkind == CV_WALL ? src == CV_NUC : src != CV_NUC))
                continue;
            cv = curve_of(c, src);
            if (src == CV_S && tkind == CV_WALL)
                dmin = dist_at(&cv, ti, X0, R0); /* S(t) is the nearest point of S to D(t) */
            else if (!self)
                dmin = curve_closest(&cv, X0, R0, &tc);
            build_rule(c, q, &cv, X0, R0, tc, dmin, self);
            for (k = 0; k < q->n; k++) {
                const double sc = rule_point(c, &cv, q, k, X0, R0, kr, Le, Lo);
                for (m = 0; m <= M; m++) {
                    double *mat = c->lu + ctx->stride * (size_t)m;
                    int ld = n3, off = src == CV_NUC ? nt : 0;
                    if (src == CV_S)
                        mat += (size_t)n3 * n3; /* the forcing matrix: n3 x 3 nt */
                    for (a = 0; a < 3; a++)
                        for (b = 0; b < 3; b++) {
                            const double coef = sc * kr[9 * m + 3 * a + b];
                            const double *L = parity(b, m) ? Lo : Le;
                            double *col = mat + (size_t)(3 * (off + 0) + b) * ld + 3 * i + a;
                            for (j = 0; j < cv.n; j++)
                                col[(size_t)3 * j * ld] += coef * L[j];
                        }
                }
            }
        }
    }
}

/* Mode-0 rank-one term n(x) int n.q dS on each closed surface (fixes the pressure). */
static void add_null_term(skein_carpet *c, double *mat, int kind)
{
    bie_curve cv = curve_of(c, kind);
    const int off = kind == CV_NUC ? c->nt : 0, n3 = c->bn3;
    double nx[SKEIN_CARPET_RINGS_CAP], nr[SKEIN_CARPET_RINGS_CAP], wj[SKEIN_CARPET_RINGS_CAP], area = 0.0, al;
    int i, j;
    for (j = 0; j < cv.n; j++) {
        double X, R, J;
        curve_cs(&cv, cv.ct[j], cv.st[j], &X, &R, &J);
        if (kind == CV_NUC) {
            nx[j] = cv.ct[j];
            nr[j] = cv.st[j];
        } else {
            const double N = sqrt(cv.b * cv.b * cv.ct[j] * cv.ct[j] + cv.a * cv.a * cv.st[j] * cv.st[j]);
            nx[j] = -cv.b * cv.ct[j] / N;
            nr[j] = -cv.a * cv.st[j] / N;
        }
        wj[j] = 2.0 * PI_ * c->bwt[kind == CV_NUC][j] * J;
        area += wj[j];
    }
    al = 1.0 / (8.0 * PI_ * c->par.viscosity * sqrt(area / (4.0 * PI_)));
    for (i = 0; i < cv.n; i++)
        for (j = 0; j < cv.n; j++) {
            const size_t r0 = (size_t)3 * (off + i), c0 = (size_t)3 * (off + j);
            mat[(c0 + 0) * n3 + r0 + 0] += al * nx[i] * nx[j] * wj[j];
            mat[(c0 + 1) * n3 + r0 + 0] += al * nx[i] * nr[j] * wj[j];
            mat[(c0 + 0) * n3 + r0 + 1] += al * nr[i] * nx[j] * wj[j];
            mat[(c0 + 1) * n3 + r0 + 1] += al * nr[i] * nr[j] * wj[j];
        }
}

static skein_status ring_tables(skein_carpet *c, int which, int n)
{
    double x[SKEIN_CARPET_RINGS_CAP], w[SKEIN_CARPET_RINGS_CAP];
    int j, k;
    skein_status st = skein_quad_gauss_legendre(n, x, w);
    if (st != SKEIN_OK)
        return st;
    for (j = 0; j < n; j++) {
        double p = 1.0;
        c->bct[which][j] = x[j];
        c->bst[which][j] = sqrt(1.0 - x[j] * x[j]);
        c->bwt[which][j] = w[j] / c->bst[which][j];
        for (k = 0; k < n; k++)
            if (k != j)
                p *= x[j] - x[k];
        c->blam[which][j] = 1.0 / p;
    }
    return SKEIN_OK;
}

static skein_status pair_setup(skein_carpet *c, size_t base);

skein_status skein_carpet_bie_init(skein_carpet *c)
{
    const skein_carpet_params *p = &c->par;
    asm_ctx ctx;
    size_t m;
    int r, i;
    skein_status st;
    if (p->axes[1] != p->axes[2])
        return SKEIN_ERR_GEOMETRY;
    if ((p->bie_coupled != 0 && p->bie_coupled != 1) || !(p->bie_near >= 0) || !(p->bie_inner >= 0 && p->bie_inner < 1))
        return SKEIN_ERR_ARG;
    c->bpair = skein_carpet_bie_coupled(p);
    c->bwarm = 0;
    c->bgm_iters = 0;
    c->bgm_total = 0;
    c->bgm_res = 0.0;
    c->bm = skein_carpet_bie_modes(p);
    c->bn3 = 3 * (c->nt + c->nnt);
    if ((size_t)(c->bm + 1) * (size_t)c->bn3 > SKEIN_CARPET_SYS_MAX)
        return SKEIN_ERR_LIMIT;
    for (r = 0; r < 3; r++) {
        double x[SKEIN_CARPET_BIE_GL_MAX], w[SKEIN_CARPET_BIE_GL_MAX];
        st = skein_quad_gauss_legendre(gl_n[r], x, w);
        if (st != SKEIN_OK)
            return st;
        for (i = 0; i < gl_n[r]; i++) {
            c->bglx[r][i] = 0.5 * (x[i] + 1.0);
            c->bglw[r][i] = 0.5 * w[i];
        }
    }
    st = ring_tables(c, 0, c->nt);
    if (st == SKEIN_OK && c->nnt > 0)
        st = ring_tables(c, 1, c->nnt);
    if (st != SKEIN_OK)
        return st;
    ctx.c = c;
    ctx.stride = (size_t)c->bn3 * c->bn3 + (size_t)c->bn3 * 3 * c->nt;
    memset(c->lu, 0, sizeof(double) * ctx.stride * (size_t)(c->bm + 1));
    skein_port_trace("carpet_bie_assemble", 1);
    st = skein_port_parallel_for((size_t)(c->nt + c->nnt), asm_range, &ctx);
    skein_port_trace("carpet_bie_assemble", 0);
    if (st != SKEIN_OK)
        return st;
    add_null_term(c, c->lu, CV_WALL);
    if (c->nnt > 0)
        add_null_term(c, c->lu, CV_NUC);
    for (m = 0; m <= (size_t)c->bm; m++) {
        st = skein_la_dgetrf(c->bn3, c->lu + ctx.stride * m, c->bn3, c->ipiv + (size_t)c->bn3 * m);
        if (st != SKEIN_OK)
            return st;
    }
    /* the nucleus node forces go through the displaced-source arrays of the observables */
    c->nsrc = c->nw + c->nn;
    for (i = 0; i < c->nn; i++) {
        c->qx[c->nw + i] = c->nx[i];
        c->qy[c->nw + i] = c->ny[i];
        c->qz[c->nw + i] = c->nz[i];
    }
    return c->bpair ? pair_setup(c, ctx.stride * (size_t)(c->bm + 1)) : SKEIN_OK;
}

/* ---- modes of ring fields ------------------------------------------------------------------ */

/* cs[k] = cos, sn[k] = sin (2 pi k / np), k < np: every azimuth and mode multiple of a ring
 * grid (the trigonometry of the ring sums is then np calls per grid, not per term). */
static void ring_trig(int np, double *cs, double *sn)
{
    int k;
    for (k = 0; k < np; k++) {
        cs[k] = skein_cos(2.0 * PI_ * (double)k / np);
        sn[k] = skein_sin(2.0 * PI_ * (double)k / np);
    }
}

/* Cartesian field on nr rings x np azimuths -> families A, B of modes 0..M of its cylindrical
 * components: out[(2 m + f) ld + 3 i + comp]. */
static void ring_analyze(int nr, int np, int M, const double *fx, const double *fy, const double *fz, double *out,
                         size_t ld)
{
    double cs[2 * SKEIN_CARPET_RINGS_CAP + 2], sn[2 * SKEIN_CARPET_RINGS_CAP + 2];
    double vr[2 * SKEIN_CARPET_RINGS_CAP + 2], vp[2 * SKEIN_CARPET_RINGS_CAP + 2];
    int i, j, m;
    ring_trig(np, cs, sn);
    for (i = 0; i < nr; i++) {
        const double *gx = fx + (size_t)i * np;
        for (j = 0; j < np; j++) {
            const int k = i * np + j;
            vr[j] = fy[k] * cs[j] + fz[k] * sn[j];
            vp[j] = -fy[k] * sn[j] + fz[k] * cs[j];
        }
        for (m = 0; m <= M; m++) {
            double ax = 0, bx = 0, ar = 0, br = 0, ap = 0, bp = 0;
            const int ms = m % np;
            int mj = 0; /* m j mod np */
            for (j = 0; j < np; j++, mj = mj + ms >= np ? mj + ms - np : mj + ms) {
                const double cm = cs[mj], sm = sn[mj];
                ax += gx[j] * cm;
                bx -= gx[j] * sm;
                ar += vr[j] * cm;
                br -= vr[j] * sm;
                ap += vp[j] * sm;
                bp += vp[j] * cm;
            }
            out[(2 * (size_t)m) * ld + 3 * i + 0] = ax / np;
            out[(2 * (size_t)m) * ld + 3 * i + 1] = ar / np;
            out[(2 * (size_t)m) * ld + 3 * i + 2] = ap / np;
            out[(2 * (size_t)m + 1) * ld + 3 * i + 0] = bx / np;
            out[(2 * (size_t)m + 1) * ld + 3 * i + 1] = br / np;
            out[(2 * (size_t)m + 1) * ld + 3 * i + 2] = bp / np;
        }
    }
}

/* Value at azimuth phi of the modes v[(2 m + f) ld + comp] (cylindrical) as Cartesian. */
static void synth_point(int M, const double *v, size_t ld, double phi, double out[3])
{
    const double cp = skein_cos(phi), sp = skein_sin(phi);
    double ux = 0, ur = 0, uf = 0;
    int m;
    for (m = 0; m <= M; m++) {
        const double w = m == 0 ? 1.0 : 2.0, cm = skein_cos(m * phi), sm = skein_sin(m * phi);
        const double *A = v + 2 * (size_t)m * ld, *B = A + ld;
        ux += w * (A[0] * cm - B[0] * sm);
        ur += w * (A[1] * cm - B[1] * sm);
        uf += w * (B[2] * cm + A[2] * sm);
    }
    out[0] = ux;
    out[1] = ur * cp - uf * sp;
    out[2] = ur * sp + uf * cp;
}

/* synth_point at azimuth j of a ring grid of np (cs, sn from ring_trig): the mode multiples
 * from the table. */
static void synth_grid(int M, const double *v, size_t ld, int j, int np, const double *cs, const double *sn,
                       double out[3])
{
    double ux = 0, ur = 0, uf = 0;
    int m, mj = 0;
    for (m = 0; m <= M; m++, mj = mj + j >= np ? mj + j - np : mj + j) {
        const double w = m == 0 ? 1.0 : 2.0, cm = cs[mj], sm = sn[mj];
        const double *A = v + 2 * (size_t)m * ld, *B = A + ld;
        ux += w * (A[0] * cm - B[0] * sm);
        ur += w * (A[1] * cm - B[1] * sm);
        uf += w * (B[2] * cm + A[2] * sm);
    }
    out[0] = ux;
    out[1] = ur * cs[j] - uf * sn[j];
    out[2] = ur * sn[j] + uf * cs[j];
}

/* ---- coupled bodies: cortex and an off-axis nucleus ------------------------------------------ */

/* Ring table of the single layer of curve `kind` (of revolution about the axis parallel to x
 * through the frame's origin) at the target ring (X0, R0) about that axis: T[(3 m + a) 3 n +
 * 3 j + b] is the mode-m velocity component a (x, rho, phi) on the ring of the unit mode-m
 * density of component b at ring j (the real-form cos or sin entries, the same for both
 * families), by the near-singular rule of the target's ring (the one the joint operator
 * uses). The velocity at azimuth phi of that ring follows by table_synth. */
static void ring_table(const skein_carpet *c, qrule *q, int kind, double X0, double R0, double *T)
{
    double kr[9 * BIE_MODES_MAX], Le[SKEIN_CARPET_RINGS_CAP], Lo[SKEIN_CARPET_RINGS_CAP];
    const bie_curve cv = curve_of(c, kind);
    const int M = c->bm, n = cv.n;
    double tc, dmin;
    int k, m, e, j;
    dmin = curve_closest(&cv, X0, R0, &tc);
    build_rule(c, q, &cv, X0, R0, tc, dmin, dmin <= 1e-12 * (kind == CV_NUC ? cv.r : cv.a));
    memset(T, 0, sizeof(double) * 9 * (size_t)(M + 1) * n);
    for (k = 0; k < q->n; k++) {
        const double sc = rule_point(c, &cv, q, k, X0, R0, kr, Le, Lo);
        for (m = 0; m <= M; m++)
            for (e = 0; e < 9; e++) {
                const double coef = sc * kr[9 * m + e], *L = parity(e % 3, m) ? Lo : Le;
                double *t = T + (size_t)(3 * m + e / 3) * 3 * n + e % 3;
                for (j = 0; j < n; j++)
                    t[3 * j] += coef * L[j];
            }
    }
}

/* Rows (3 x nu, row-major out[a nu + col], col = (2 m + f) 3 n + 3 j + b) of the Cartesian
 * velocity at P of the single layer of curve `kind` for its modal density, the curve being of
 * revolution about the axis parallel to x through (0, ay, az): the ring table of the target's
 * ring about that axis, the modes synthesised at the target's azimuth. T: 9 (M + 1) n
 * scratch. */
static void point_rows(const skein_carpet *c, qrule *q, int kind, const double P[3], double ay, double az,
                       double *T, double *out)
{
    const int M = c->bm, n = kind == CV_NUC ? c->nnt : c->nt;
    const size_t ld = (size_t)3 * n, nu = 2 * (size_t)(M + 1) * ld;
    const double dy = P[1] - ay, dz = P[2] - az, X0 = P[0], R0 = sqrt(dy * dy + dz * dz);
    const double phi = skein_atan2(dz, dy), cp = skein_cos(phi), sp = skein_sin(phi);
    int m;
    size_t col;
    ring_table(c, q, kind, X0, R0, T);
    for (m = 0; m <= M; m++) {
        const double w = m == 0 ? 1.0 : 2.0, cm = w * skein_cos(m * phi), sm = w * skein_sin(m * phi);
        const double *Tx = T + 3 * (size_t)m * ld, *Tr = Tx + ld, *Tf = Tr + ld;
        double *oA = out + 2 * (size_t)m * ld, *oB = oA + ld;
        for (col = 0; col < ld; col++) {
            const double tx = Tx[col], tr = Tr[col], tf = Tf[col];
            /* family A: ux = cm tx, ur = cm tr, uf = sm tf; family B: -sm tx, -sm tr, cm tf */
            oA[col] = cm * tx;
            oB[col] = -sm * tx;
            oA[nu + col] = cp * cm * tr - sp * sm * tf;
            oB[nu + col] = -cp * sm * tr - sp * cm * tf;
            oA[2 * nu + col] = sp * cm * tr + cp * sm * tf;
            oB[2 * nu + col] = -sp * sm * tr + cp * cm * tf;
        }
    }
}

typedef struct pair_ctx {
    skein_carpet *c;
    const double *x;  /* compact nucleus modes of the mat-vec */
    const double *f;  /* the nucleus collocation point forces (far sums) */
    double *v;        /* velocities out */
} pair_ctx;

static size_t pair_nu(const skein_carpet *c, int kind)
{
    return 2 * (size_t)(c->bm + 1) * 3 * (size_t)(kind == CV_NUC ? c->nnt : c->nt);
}

static void pair_rows_range(void *vctx, size_t b0, size_t e0, int worker)
{
    const pair_ctx *ctx = (const pair_ctx *)vctx;
    skein_carpet *c = ctx->c;
    qrule qr; /* 64 KiB on the worker's stack, as in the assembly */
    const int nmax = c->nt > c->nnt ? c->nt : c->nnt;
    double *T = c->lu + c->boff[6] + (size_t)worker * 9 * (size_t)(c->bm + 1) * nmax;
    const double *pn = c->lu + c->boff[3];
    const size_t nun = pair_nu(c, CV_NUC), nc = (size_t)c->nnt * c->bna;
    size_t it;
    int k;
    for (it = b0; it < e0; it++) {
        if (it < (size_t)c->bnear) {
            /* the it-th near wall node: the nucleus's flow there */
            double P[3];
            for (k = 0; k < c->nw && c->bnearix[k] != (int)it; k++)
                ;
            P[0] = c->wx[k];
            P[1] = c->wy[k];
            P[2] = c->wz[k];
            point_rows(c, &qr, CV_NUC, P, c->par.nucleus_center[1], c->par.nucleus_center[2], T,
                       c->lu + c->boff[0] + 3 * it * nun);
        } else {
            /* a mirror pair of nucleus collocation points: the ring tables of the wall and
             * of S at their common ring about x */
            const size_t u = it - (size_t)c->bnear, tab = 9 * (size_t)(c->bm + 1) * c->nt;
            int rep[2 * BIE_MODES_MAX];
            const int nrep = mirror_reps(&c->par, c->bna, rep);
            const size_t p = (u / (size_t)nrep) * (size_t)c->bna + (size_t)rep[u % (size_t)nrep];
            const double X0 = pn[p], R0 = sqrt(pn[nc + p] * pn[nc + p] + pn[2 * nc + p] * pn[2 * nc + p]);
            ring_table(c, &qr, CV_WALL, X0, R0, c->lu + c->boff[1] + u * tab);
            ring_table(c, &qr, CV_S, X0, R0, c->lu + c->boff[2] + u * tab);
        }
    }
}

/* Cross terms of the coupled bodies: the nucleus collocation rings (nnt rings of na = 2 (M +
 * 1) azimuths about the nucleus axis: its modes <= M without aliasing), the near wall nodes
 * and the row blocks of both directions and of S on the nucleus (geometry only). */
static skein_status pair_setup(skein_carpet *c, size_t base)
{
    const skein_carpet_params *p = &c->par;
    const int M = c->bm;
    size_t nc, k, off[8];
    pair_ctx ctx;
    double *pn;
    int i, j, nnear = 0, nrep, rep[2 * BIE_MODES_MAX];
    skein_status st;
    for (k = 0; k < (size_t)c->nw; k++)
        c->bnearix[k] = near_nucleus(p, c->wx[k], c->wy[k], c->wz[k], 1.0) ? nnear++ : -1;
    c->bna = 2 * (M + 1);
    c->bnear = nnear;
    pair_layout(p, base, c->nt, c->nnt, M, (size_t)nnear, off);
    if (off[7] > skein_carpet_bie_doubles(p))
        return SKEIN_ERR_LIMIT; /* the size query's slack did not cover the count */
    memcpy(c->boff, off, sizeof off);
    nc = (size_t)c->nnt * c->bna;
    pn = c->lu + off[3];
    for (i = 0; i < c->nnt; i++)
        for (j = 0; j < c->bna; j++) {
            const size_t q = (size_t)i * c->bna + j;
            const double ph = 2.0 * PI_ * j / c->bna, r = p->nucleus_radius;
            pn[q] = p->nucleus_center[0] + r * c->bct[1][i];
            pn[nc + q] = p->nucleus_center[1] + r * c->bst[1][i] * skein_cos(ph);
            pn[2 * nc + q] = p->nucleus_center[2] + r * c->bst[1][i] * skein_sin(ph);
            /* area weight of the point: ring area (2 pi bwt J, J = r^2 sin t) / na */
            pn[3 * nc + q] = 2.0 * PI_ * c->bwt[1][i] * r * r * c->bst[1][i] / c->bna;
        }
    /* a mirror partner is its representative reflected exactly (the centre's coordinate is
     * 0 there), so both have the same ring about x to the bit */
    for (i = 0; i < c->nnt; i++)
        for (j = 0; j < c->bna; j++) {
            const int jm = mirror_az(p, c->bna, j);
            const size_t q = (size_t)i * c->bna + j, qm = (size_t)i * c->bna + jm;
            if (jm >= j)
                continue;
            pn[q] = pn[qm];
            pn[nc + q] = p->nucleus_center[1] == 0.0 ? -pn[nc + qm] : pn[nc + qm];
            pn[2 * nc + q] = p->nucleus_center[1] == 0.0 ? pn[2 * nc + qm] : -pn[2 * nc + qm];
        }
    /* per point: the cortex-frame azimuth's cos and sin and the synthesis weights of
     * point_rows (w cos, w sin (m phi), w = 1 for m = 0, else 2) */
    for (k = 0; k < nc; k++) {
        double *tr = pn + 4 * nc + k * (2 + 2 * (size_t)(M + 1));
        const double phi = skein_atan2(pn[2 * nc + k], pn[nc + k]);
        int m;
        tr[0] = skein_cos(phi);
        tr[1] = skein_sin(phi);
        for (m = 0; m <= M; m++) {
            const double w = m == 0 ? 1.0 : 2.0;
            tr[2 + 2 * m] = w * skein_cos(m * phi);
            tr[3 + 2 * m] = w * skein_sin(m * phi);
        }
    }
    /* no operator input yet: a NaN never compares equal to a solution (pair_solve) */
    {
        const size_t nall = 2 * (size_t)(M + 1) * c->bn3;
        for (k = 0; k < nall; k++)
            c->lu[off[6] - nall + k] = NAN;
    }
    nrep = mirror_reps(p, c->bna, rep);
    ctx.c = c;
    ctx.x = ctx.f = NULL;
    ctx.v = NULL;
    skein_port_trace("carpet_bie_pair_assemble", 1);
    st = skein_port_parallel_for((size_t)nnear + (size_t)c->nnt * nrep, pair_rows_range, &ctx);
    skein_port_trace("carpet_bie_pair_assemble", 0);
    return st;
}

/* Per-mode exact solves of both bodies in place on v (layout of bsol): the block-diagonal
 * per-mode matrices (pair assembly leaves the cross blocks zero, so their LU is the two
 * bodies' LUs: partial pivoting never leaves a body's block). One mode per task (the modes
 * are independent: the same bits for any split). */
typedef struct dsolve_ctx {
    const skein_carpet *c;
    double *v;
    skein_status st[BIE_MODES_MAX];
} dsolve_ctx;

static void dsolve_range(void *vctx, size_t b0, size_t e0, int worker)
{
    dsolve_ctx *ctx = (dsolve_ctx *)vctx;
    const skein_carpet *c = ctx->c;
    const int n3 = c->bn3;
    const size_t stride = (size_t)n3 * n3 + (size_t)n3 * 3 * c->nt;
    size_t m;
    (void)worker;
    for (m = b0; m < e0; m++)
        ctx->st[m] = skein_la_dgetrs(n3, 2, c->lu + stride * m, n3, c->ipiv + (size_t)n3 * m, ctx->v + 2 * m * n3, n3);
}

static skein_status pair_dsolve(const skein_carpet *c, double *v)
{
    dsolve_ctx ctx;
    int m;
    skein_status st;
    ctx.c = c;
    ctx.v = v;
    st = skein_port_parallel_for((size_t)(c->bm + 1), dsolve_range, &ctx);
    for (m = 0; m <= c->bm && st == SKEIN_OK; m++)
        st = ctx.st[m];
    return st;
}

/* A row of a cross-term block times a compact modal density. */
static double row_dot(const double *R, const double *x, size_t n)
{
    double s = 0.0;
    size_t i;
    for (i = 0; i < n; i++)
        s += R[i] * x[i];
    return s;
}

/* out[mf n3 + off + i] += sg md[mf len + i] over the 2 (M + 1) modes: a ring_analyze of len
 * values per mode into one body's part of the bsol layout. */
static void add_body_modes(const skein_carpet *c, size_t off, size_t len, const double *md, double sg,
                           double *out)
{
    const size_t m2 = 2 * (size_t)(c->bm + 1), n3 = (size_t)c->bn3;
    size_t mf, i;
    for (mf = 0; mf < m2; mf++)
        for (i = 0; i < len; i++)
            out[mf * n3 + off + i] += sg * md[mf * len + i];
}

/* Wall nodes: the nucleus's velocity (near rows, or the plain sum of the collocation point
 * forces for the far nodes). */
static void pair_wall_range(void *vctx, size_t b0, size_t e0, int worker)
{
    const pair_ctx *ctx = (const pair_ctx *)vctx;
    const skein_carpet *c = ctx->c;
    const size_t nun = pair_nu(c, CV_NUC), nc = (size_t)c->nnt * c->bna, nw = (size_t)c->nw;
    const double *pn = c->lu + c->boff[3], *fq = ctx->f;
    size_t k;
    (void)worker;
    for (k = b0; k < e0; k++) {
        double u[3] = {0.0, 0.0, 0.0};
        if (c->bnearix[k] >= 0) {
            const double *R = c->lu + c->boff[0] + 3 * (size_t)c->bnearix[k] * nun;
            int a;
            for (a = 0; a < 3; a++)
                u[a] = row_dot(R + a * nun, ctx->x, nun);
        } else
            skein_stokeslet_sum(1, c->wx + k, c->wy + k, c->wz + k, nc, pn, pn + nc, pn + 2 * nc, fq, fq + nc,
                                fq + 2 * nc, c->par.viscosity, u, u + 1, u + 2);
        ctx->v[k] = u[0];
        ctx->v[nw + k] = u[1];
        ctx->v[2 * nw + k] = u[2];
    }
}

/* Nucleus collocation points: ring tables (wall or S) times a compact wall-frame modal
 * density. */
typedef struct pair_nctx {
    const skein_carpet *c;
    const double *rows, *x;
    double *v;
} pair_nctx;

/* sa = t . xa, sb = t . xb (length n) in the fixed lane order of lanes.h. */
static void dot2(const double *t, const double *xa, const double *xb, size_t n, double *sa, double *sb)
{
    double pa[SKEIN_LANES], pb[SKEIN_LANES];
    size_t j = 0;
    int k;
    skein_lanes_zero(pa);
    skein_lanes_zero(pb);
    for (; j + SKEIN_LANES <= n; j += SKEIN_LANES)
        for (k = 0; k < SKEIN_LANES; k++) {
            pa[k] += t[j + k] * xa[j + k];
            pb[k] += t[j + k] * xb[j + k];
        }
    for (k = 0; j + (size_t)k < n; k++) {
        pa[k] += t[j + k] * xa[j + k];
        pb[k] += t[j + k] * xb[j + k];
    }
    *sa = skein_lanes_total(pa);
    *sb = skein_lanes_total(pb);
}

/* Cartesian velocity at collocation point q from the mode sums g[(3 m + a) 2 + f] of its
 * ring (point_rows's synthesis, with the per-point weights of pair_setup) into v (3 x nc). */
static void table_synth(int M, const double *tr, const double *g, size_t nc, size_t q, double *v)
{
    double ux = 0.0, ur = 0.0, uf = 0.0;
    int m;
    for (m = 0; m <= M; m++) {
        const double cm = tr[2 + 2 * m], sm = tr[3 + 2 * m], *gm = g + 6 * m;
        ux += cm * gm[0] - sm * gm[1];
        ur += cm * gm[2] - sm * gm[3];
        uf += sm * gm[4] + cm * gm[5];
    }
    v[q] = ux;
    v[nc + q] = tr[0] * ur - tr[1] * uf;
    v[2 * nc + q] = tr[1] * ur + tr[0] * uf;
}

static void pair_nuc_range(void *vctx, size_t b0, size_t e0, int worker)
{
    const pair_nctx *ctx = (const pair_nctx *)vctx;
    const skein_carpet *c = ctx->c;
    const int M = c->bm, na = c->bna;
    const size_t ld = (size_t)3 * c->nt, tab = 3 * (size_t)(M + 1) * ld, nc = (size_t)c->nnt * na;
    const size_t ts = 2 + 2 * (size_t)(M + 1);
    const double *pn = c->lu + c->boff[3];
    double g[6 * BIE_MODES_MAX];
    int rep[2 * BIE_MODES_MAX], m, a;
    const int nrep = mirror_reps(&c->par, na, rep);
    size_t u;
    (void)worker;
    for (u = b0; u < e0; u++) {
        const double *T = ctx->rows + u * tab;
        const int j = rep[u % (size_t)nrep], jm = mirror_az(&c->par, na, j);
        const size_t i = u / (size_t)nrep, q = i * na + (size_t)j, qm = i * na + (size_t)jm;
        for (m = 0; m <= M; m++)
            for (a = 0; a < 3; a++)
                dot2(T + (3 * (size_t)m + a) * ld, ctx->x + 2 * (size_t)m * ld, ctx->x + (2 * (size_t)m + 1) * ld, ld,
                     g + 6 * m + 2 * a, g + 6 * m + 2 * a + 1);
        table_synth(M, pn + 4 * nc + q * ts, g, nc, q, ctx->v);
        if (qm != q)
            table_synth(M, pn + 4 * nc + qm * ts, g, nc, qm, ctx->v);
    }
}

/* Velocity modes at the nucleus collocation rings of the wall-frame modal density x (wall
 * or S rows), added with sign sg into out (layout of bsol, nucleus part). */
static skein_status pair_to_nucleus(skein_carpet *c, const double *rows, const double *x, double sg, double *out)
{
    const int M = c->bm, n3 = c->bn3, nnt = c->nnt;
    const size_t nc = (size_t)nnt * c->bna, nw = (size_t)c->nw, nall = 2 * (size_t)(M + 1) * n3;
    double *vn = c->lu + c->boff[5] + 5 * nall + 3 * nw, *md = vn + 6 * nc;
    pair_nctx nx;
    skein_status st;
    nx.c = c;
    nx.rows = rows;
    nx.x = x;
    nx.v = vn;
    {
        int rep[2 * BIE_MODES_MAX];
        st = skein_port_parallel_for((size_t)nnt * (size_t)mirror_reps(&c->par, c->bna, rep), pair_nuc_range, &nx);
    }
    if (st != SKEIN_OK)
        return st;
    ring_analyze(nnt, c->bna, M, vn, vn + nc, vn + 2 * nc, md, (size_t)3 * nnt);
    add_body_modes(c, 3 * (size_t)c->nt, (size_t)3 * nnt, md, sg, out);
    return SKEIN_OK;
}

/* out (wall part of the bsol layout) += the nucleus's flow at the wall rings, of the nucleus
 * modal tractions in x (bsol layout). */
static skein_status pair_nuc_to_wall(skein_carpet *c, const double *x, double *out)
{
    const int M = c->bm, n3 = c->bn3, nt = c->nt, nnt = c->nnt;
    const size_t nall = 2 * (size_t)(M + 1) * n3;
    const size_t nc = (size_t)nnt * c->bna, nw = (size_t)c->nw, m2 = 2 * (size_t)(M + 1);
    double *xc = c->lu + c->boff[5] + 4 * nall, *vw = xc + nall, *fq = vw + 3 * nw + 3 * nc;
    double *md = fq + 3 * nc;
    const double *pn = c->lu + c->boff[3];
    double cs[2 * BIE_MODES_MAX], sn[2 * BIE_MODES_MAX];
    pair_ctx ctx;
    size_t mf, q;
    int i, j;
    skein_status st;
    ring_trig(c->bna, cs, sn);
    /* compact nucleus modes (near rows), and the point forces (far sums) */
    for (mf = 0; mf < m2; mf++)
        memcpy(xc + mf * 3 * nnt, x + mf * n3 + 3 * (size_t)nt, sizeof(double) * 3 * nnt);
    for (i = 0; i < nnt; i++)
        for (j = 0; j < c->bna; j++) {
            double qv[3];
            q = (size_t)i * c->bna + j;
            synth_grid(M, x + 3 * ((size_t)nt + i), (size_t)n3, j, c->bna, cs, sn, qv);
            fq[q] = qv[0] * pn[3 * nc + q];
            fq[nc + q] = qv[1] * pn[3 * nc + q];
            fq[2 * nc + q] = qv[2] * pn[3 * nc + q];
        }
    ctx.c = c;
    ctx.x = xc;
    ctx.f = fq;
    ctx.v = vw;
    st = skein_port_parallel_for(nw, pair_wall_range, &ctx);
    if (st != SKEIN_OK)
        return st;
    ring_analyze(nt, c->np, M, vw, vw + nw, vw + 2 * nw, md, (size_t)3 * nt);
    add_body_modes(c, 0, (size_t)3 * nt, md, 1.0, out);
    return SKEIN_OK;
}

/* out (nucleus part) += sg times the wall's flow at the nucleus rings, of the wall modal
 * tractions in x (bsol layout). */
static skein_status pair_wall_to_nuc(skein_carpet *c, const double *x, double sg, double *out)
{
    const int n3 = c->bn3, nt = c->nt;
    const size_t nall = 2 * (size_t)(c->bm + 1) * n3, m2 = 2 * (size_t)(c->bm + 1);
    double *xc = c->lu + c->boff[5] + 4 * nall;
    size_t mf;
    for (mf = 0; mf < m2; mf++)
        memcpy(xc + mf * 3 * nt, x + mf * n3, sizeof(double) * 3 * nt);
    return pair_to_nucleus(c, c->lu + c->boff[1], xc, sg, out);
}

/* Block Gauss-Seidel preconditioner M = [D_w 0; C_nw D_n] (D: each body's own operator,
 * C_nw: the wall's flow on the nucleus): x = M^-1 y, in place (v holds y on entry, x on
 * exit). The per-mode LUs are of the block-diagonal matrices (pair assembly leaves the
 * cross blocks zero, so their LU is the two bodies' LUs: partial pivoting never leaves a
 * body's block); the nucleus part is solved after the wall's flow on it is removed. */
static skein_status pair_precond(skein_carpet *c, double *v, double *tmp)
{
    const int n3 = c->bn3, nt = c->nt;
    const size_t nall = 2 * (size_t)(c->bm + 1) * n3, m2 = 2 * (size_t)(c->bm + 1);
    size_t mf;
    skein_status st;
    /* the wall part alone: x_w = D_w^-1 y_w */
    memcpy(tmp, v, sizeof(double) * nall);
    for (mf = 0; mf < m2; mf++)
        memset(tmp + mf * n3 + 3 * (size_t)nt, 0, sizeof(double) * (size_t)(n3 - 3 * nt));
    st = pair_dsolve(c, tmp);
    /* y_n - C_nw x_w, then both parts at once (x_w again, the same bits) */
    if (st == SKEIN_OK)
        st = pair_wall_to_nuc(c, tmp, -1.0, v);
    if (st == SKEIN_OK)
        st = pair_dsolve(c, v);
    return st;
}

/* The right-preconditioned operator y -> A M^-1 y = [y_w + C_wn x_n; y_n], x = M^-1 y
 * (A = D + C; the nucleus rows of A x are y_n by construction of M). */
static skein_status pair_op(void *vctx, const double *y, double *out)
{
    skein_carpet *c = (skein_carpet *)vctx;
    const size_t nall = 2 * (size_t)(c->bm + 1) * c->bn3;
    double *z = c->lu + c->boff[5] + 2 * nall, *tmp = c->lu + c->boff[5] + 3 * nall;
    double *yin = c->lu + c->boff[6] - nall;
    size_t i;
    skein_status st;
    /* GMRES from zero starts with A 0: its result is zero (up to the sign of zeros, which
     * b - A x does not see), without the two cross-term passes */
    for (i = 0; i < nall && y[i] == 0.0; i++)
        ;
    if (i == nall) {
        memset(out, 0, sizeof(double) * nall);
        return SKEIN_OK;
    }
    /* z = M^-1 y is kept with its y: the last application is GMRES's residual check at the
     * solution, whose M^-1 pair_solve then needs (pair_solve compares the inputs) */
    memcpy(yin, y, sizeof(double) * nall);
    memcpy(z, y, sizeof(double) * nall);
    skein_port_trace("carpet_bie_pair_precond", 1);
    st = pair_precond(c, z, tmp);
    skein_port_trace("carpet_bie_pair_precond", 0);
    if (st != SKEIN_OK)
        return st;
    memcpy(out, y, sizeof(double) * nall);
    skein_port_trace("carpet_bie_pair_nuc_to_wall", 1);
    st = pair_nuc_to_wall(c, z, out);
    skein_port_trace("carpet_bie_pair_nuc_to_wall", 0);
    return st;
}

/* Coupled solve: b (layout of bsol) holds the joint path's right side (wall: -F f, nucleus:
 * the motion modes); S's flow on the nucleus is subtracted here, then GMRES from zero. */
static skein_status pair_solve(skein_carpet *c, double *b)
{
    const size_t nall = 2 * (size_t)(c->bm + 1) * c->bn3;
    double *y = c->lu + c->boff[5] + nall;
    skein_gmres_info info;
    skein_status st;
    st = pair_to_nucleus(c, c->lu + c->boff[2], c->bfrc, -1.0, b);
    if (st != SKEIN_OK)
        return st;
    /* from zero, or inside one fixed point of skein_carpet_solve from the previous
     * iterate's solution (still a function of the solve's inputs: same bits after a load) */
    if (!c->bwarm)
        memset(y, 0, sizeof(double) * nall);
    st = skein_gmres_solve(nall, pair_op, c, NULL, NULL, b, y, fmax(SKEIN_CARPET_BIE_GMRES_TOL, c->brtol),
                           SKEIN_CARPET_BIE_GMRES_MAX, c->lu + c->boff[4], c->boff[5] - c->boff[4], &info);
    c->bgm_iters = info.iterations;
    c->bgm_res = info.residual;
    c->bgm_total += info.iterations;
    if (st != SKEIN_OK)
        return st;
    /* x = M^-1 y: from the last operator application when its input is y to the bit (the
     * same computation), else again */
    if (!memcmp(c->lu + c->boff[6] - nall, y, sizeof(double) * nall)) {
        memcpy(c->bsol, c->lu + c->boff[5] + 2 * nall, sizeof(double) * nall);
        return SKEIN_OK;
    }
    memcpy(c->bsol, y, sizeof(double) * nall);
    return pair_precond(c, c->bsol, c->lu + c->boff[5] + 3 * nall);
}

/* ---- solve ----------------------------------------------------------------------------------- */

skein_status skein_carpet_bie_solve(skein_carpet *c, skein_carpet_work *ws, const double *f0, const double *f1,
                                    const double *f2, const double motion[6])
{
    double mot[2 * 2 * 3 * SKEIN_CARPET_RINGS_CAP];
    double cs[2 * SKEIN_CARPET_RINGS_CAP + 2], sn[2 * SKEIN_CARPET_RINGS_CAP + 2];
    const int M = c->bm, n3 = c->bn3, nt = c->nt, np = c->np, nw = c->nw;
    const size_t stride = (size_t)n3 * n3 + (size_t)n3 * 3 * nt, ldf = (size_t)3 * nt;
    int m, f, i, j, k;
    skein_status st;
    ring_analyze(nt, np, M, f0, f1, f2, c->bfrc, ldf);
    if (c->nn > 0 && motion) {
        for (k = 0; k < c->nn; k++) {
            const double rx = c->nx[k] - c->par.nucleus_center[0], ry = c->ny[k] - c->par.nucleus_center[1],
                         rz = c->nz[k] - c->par.nucleus_center[2];
            ws->ux[k] = motion[0] + motion[4] * rz - motion[5] * ry;
            ws->uy[k] = motion[1] + motion[5] * rx - motion[3] * rz;
            ws->uz[k] = motion[2] + motion[3] * ry - motion[4] * rx;
        }
        ring_analyze(c->nnt, c->nnp, M < 1 ? M : 1, ws->ux, ws->uy, ws->uz, mot, (size_t)3 * c->nnt);
    }
    for (m = 0; m <= M; m++) {
        const double *lu = c->lu + stride * (size_t)m, *F = lu + (size_t)n3 * n3;
        /* coupled bodies: the right sides of all modes at once, for GMRES */
        double *rhs0 = c->bpair ? c->lu + c->boff[5] + 2 * (size_t)m * n3 : ws->rhs;
        for (f = 0; f < 2; f++) {
            double *rhs = rhs0 + (size_t)f * n3;
            const double *fb = c->bfrc + (2 * (size_t)m + f) * ldf;
            for (i = 0; i < n3; i++)
                rhs[i] = 0.0;
            if (c->nn > 0 && motion && m <= 1)
                for (i = 0; i < 3 * c->nnt; i++)
                    rhs[3 * nt + i] = mot[(2 * (size_t)m + f) * 3 * c->nnt + i];
            for (j = 0; j < 3 * nt; j++) {
                const double fj = fb[j];
                const double *col = F + (size_t)j * n3;
                for (i = 0; i < n3; i++)
                    rhs[i] -= col[i] * fj;
            }
        }
        if (c->bpair)
            continue;
        st = skein_la_dgetrs(n3, 2, lu, n3, c->ipiv + (size_t)n3 * m, ws->rhs, n3);
        if (st != SKEIN_OK)
            return st;
        memcpy(c->bsol + 2 * (size_t)m * n3, ws->rhs, sizeof(double) * 2 * (size_t)n3);
    }
    if (c->bpair) {
        skein_port_trace("carpet_bie_gmres", 1);
        st = pair_solve(c, c->lu + c->boff[5]);
        skein_port_trace("carpet_bie_gmres", 0);
        if (st != SKEIN_OK)
            return st;
    }
    /* tractions at the nodes: wall shear d_n u = -(q)_t / mu (sigma.n_in = -q on D, the
     * flow outside D vanishing), nucleus node forces q w (force on the fluid) */
    ring_trig(np, cs, sn);
    for (i = 0; i < nt; i++)
        for (j = 0; j < np; j++) {
            double q[3];
            k = i * np + j;
            synth_grid(M, c->bsol + 3 * i, (size_t)n3, j, np, cs, sn, q);
            c->dux[k] = -q[0] / c->par.viscosity;
            c->duy[k] = -q[1] / c->par.viscosity;
            c->duz[k] = -q[2] / c->par.viscosity;
            c->fx[k] = q[0] * c->ww[k];
            c->fy[k] = q[1] * c->ww[k];
            c->fz[k] = q[2] * c->ww[k];
        }
    ring_trig(c->nnp, cs, sn);
    for (i = 0; i < c->nnt; i++)
        for (j = 0; j < c->nnp; j++) {
            double q[3];
            k = i * c->nnp + j;
            synth_grid(M, c->bsol + 3 * (nt + i), (size_t)n3, j, c->nnp, cs, sn, q);
            c->fx[nw + k] = q[0] * c->nw_[k];
            c->fy[nw + k] = q[1] * c->nw_[k];
            c->fz[nw + k] = q[2] * c->nw_[k];
        }
    return SKEIN_OK;
}

/* ---- evaluation -------------------------------------------------------------------------------- */

/* Largest node spacing of the wall or nucleus grid. */
static double spacing(const skein_carpet *c, int kind)
{
    if (kind == CV_NUC)
        return PI_ * c->par.nucleus_radius / c->nnt;
    return PI_ * fmax(c->par.axes[0], c->par.axes[1]) / c->nt;
}

/* v[(2 m + f) 3 + a] += the modal velocity on the ring (X0, R0) of the curve's density modes
 * dens (mode (m, f) at dens + (2 m + f) ld, 3 per node) through the built rule q. */
static void rule_modes(const skein_carpet *c, qrule *q, const bie_curve *cv, double X0, double R0,
                       const double *dens, size_t ld, double *v)
{
    double kr[9 * BIE_MODES_MAX], Le[SKEIN_CARPET_RINGS_CAP], Lo[SKEIN_CARPET_RINGS_CAP];
    const int M = c->bm;
    int k, m, f, a, b, j;
    for (k = 0; k < q->n; k++) {
        const double sc = rule_point(c, cv, q, k, X0, R0, kr, Le, Lo);
        for (m = 0; m <= M; m++)
            for (f = 0; f < 2; f++) {
                const double *dm = dens + (2 * (size_t)m + f) * ld;
                double dq[3];
                for (b = 0; b < 3; b++) {
                    const double *L = parity(b, m) ? Lo : Le;
                    double s = 0.0;
                    for (j = 0; j < cv->n; j++)
                        s += L[j] * dm[3 * j + b];
                    dq[b] = s;
                }
                for (a = 0; a < 3; a++)
                    v[(2 * m + f) * 3 + a] +=
                        sc * (kr[9 * m + 3 * a] * dq[0] + kr[9 * m + 3 * a + 1] * dq[1] + kr[9 * m + 3 * a + 2] * dq[2]);
            }
    }
}

/* Modes v[(2 m + f) 3 + a] of the velocity on the ring (X0, R0) from S and from the wall and
 * nucleus where nearer than BIE_FAR_SPACINGS of their spacing; far[src] = 1 for the others,
 * whose flow the plain ring-grid sum gives to round-off (spectral in distance / spacing). */
static void ring_velocity(const skein_carpet *c, qrule *q, double X0, double R0, double *v, int far[3])
{
    const int M = c->bm, n3 = c->bn3, nt = c->nt;
    int src;
    memset(v, 0, sizeof(double) * 6 * (size_t)(M + 1));
    far[0] = far[1] = far[2] = 1;
    for (src = CV_WALL; src <= CV_S; src++) {
        bie_curve cv;
        const double *dens;
        size_t ld;
        double tc, dmin, scale;
        if (src == CV_NUC && (c->nn == 0 || c->bpair)) {
            far[src] = 0; /* coupled bodies: nucleus_velocity, point by point */
            continue;
        }
        cv = curve_of(c, src);
        dens = src == CV_S ? c->bfrc : c->bsol + (src == CV_NUC ? 3 * nt : 0);
        ld = src == CV_S ? (size_t)3 * nt : (size_t)n3;
        dmin = curve_closest(&cv, X0, R0, &tc);
        /* S has no fine-grid density in this path (upsampling it costs as much as a solve):
         * its flow is always the modal quadrature */
        far[src] = src != CV_S && dmin >= BIE_FAR_SPACINGS * spacing(c, src);
        if (far[src])
            continue;
        scale = src == CV_NUC ? cv.r : cv.a;
        build_rule(c, q, &cv, X0, R0, tc, dmin, dmin <= 1e-12 * scale);
        rule_modes(c, q, &cv, X0, R0, dens, ld, v);
    }
}

/* Coupled bodies: the nucleus's flow at one point, in the nucleus's frame (axis parallel to
 * x through its centre): the modal near-singular quadrature of the point's ring about that
 * axis within BIE_FAR_SPACINGS nucleus spacings, the plain node sum farther away. Adds to u. */
static void nucleus_velocity(const skein_carpet *c, qrule *q, double x, double y, double z, double u[3])
{
    double v[6 * BIE_MODES_MAX], w[3];
    const bie_curve cv = curve_of(c, CV_NUC);
    const double dy = y - c->par.nucleus_center[1], dz = z - c->par.nucleus_center[2], R0 = sqrt(dy * dy + dz * dz);
    const int M = c->bm, n3 = c->bn3;
    double tc, dmin;
    dmin = curve_closest(&cv, x, R0, &tc);
    if (dmin >= BIE_FAR_SPACINGS * spacing(c, CV_NUC)) {
        skein_stokeslet_sum(1, &x, &y, &z, (size_t)c->nn, c->nx, c->ny, c->nz, c->fx + c->nw, c->fy + c->nw,
                            c->fz + c->nw, c->par.viscosity, u, u + 1, u + 2);
        return;
    }
    memset(v, 0, sizeof(double) * 6 * (size_t)(M + 1));
    build_rule(c, q, &cv, x, R0, tc, dmin, dmin <= 1e-12 * cv.r);
    rule_modes(c, q, &cv, x, R0, c->bsol + 3 * (size_t)c->nt, (size_t)n3, v);
    synth_point(M, v, 3, skein_atan2(dz, dy), w);
    u[0] += w[0];
    u[1] += w[1];
    u[2] += w[2];
}

typedef struct vel_ctx {
    const skein_carpet *c;
    const double *x, *y, *z;
    double *ux, *uy, *uz;
} vel_ctx;

static int same_ring(const vel_ctx *v, size_t i, size_t j)
{
    const double ri = sqrt(v->y[i] * v->y[i] + v->z[i] * v->z[i]), rj = sqrt(v->y[j] * v->y[j] + v->z[j] * v->z[j]);
    return fabs(v->x[i] - v->x[j]) <= 1e-13 * (1.0 + fabs(v->x[i])) && fabs(ri - rj) <= 1e-13 * (1.0 + ri);
}

/* Points come ring by ring from the callers' grids: consecutive points on one ring about x
 * share the modal velocity, evaluated at the first point of their run (found by scanning
 * back, so the result does not depend on how the range is split between threads). */
static void vel_range(void *vctx, size_t b, size_t e, int worker)
{
    const vel_ctx *v = (const vel_ctx *)vctx;
    const skein_carpet *c = v->c;
    qrule q;
    double modes[6 * BIE_MODES_MAX];
    size_t i, cur = (size_t)-1;
    int far[3] = {0, 0, 0};
    (void)worker;
    for (i = b; i < e; i++) {
        size_t g = i;
        double u[3];
        while (g > 0 && same_ring(v, g - 1, g))
            g--;
        if (g != cur) {
            ring_velocity(c, &q, v->x[g], sqrt(v->y[g] * v->y[g] + v->z[g] * v->z[g]), modes, far);
            cur = g;
        }
        synth_point(c->bm, modes, 3, skein_atan2(v->z[i], v->y[i]), u);
        /* far walls and nucleus: the node forces q w (a nested parallel_for runs serially) */
        if (far[CV_WALL])
            skein_stokeslet_sum(1, v->x + i, v->y + i, v->z + i, (size_t)c->nw, c->wx, c->wy, c->wz, c->fx, c->fy,
                                c->fz, c->par.viscosity, u, u + 1, u + 2);
        if (far[CV_NUC] && c->nn > 0)
            skein_stokeslet_sum(1, v->x + i, v->y + i, v->z + i, (size_t)c->nn, c->nx, c->ny, c->nz, c->fx + c->nw,
                                c->fy + c->nw, c->fz + c->nw, c->par.viscosity, u, u + 1, u + 2);
        if (c->bpair)
            nucleus_velocity(c, &q, v->x[i], v->y[i], v->z[i], u);
        v->ux[i] = u[0];
        v->uy[i] = u[1];
        v->uz[i] = u[2];
    }
}

skein_status skein_carpet_bie_velocity(const skein_carpet *c, size_t n, const double *x, const double *y,
                                       const double *z, double *ux, double *uy, double *uz)
{
    vel_ctx v;
    v.c = c;
    v.x = x;
    v.y = y;
    v.z = z;
    v.ux = ux;
    v.uy = uy;
    v.uz = uz;
    return skein_port_parallel_for(n, vel_range, &v);
}

skein_status skein_carpet_bie_wall_shear(const skein_carpet *c, size_t n, const double *x, const double *y,
                                         const double *z, const double *nx, const double *ny, const double *nz,
                                         double *gx, double *gy, double *gz)
{
    double dq[6 * BIE_MODES_MAX];
    double Le[SKEIN_CARPET_RINGS_CAP], Lo[SKEIN_CARPET_RINGS_CAP];
    const bie_curve cv = curve_of(c, CV_WALL);
    size_t i;
    int m, f, b, j;
    for (i = 0; i < n; i++) {
        const double ct = fmax(-1.0, fmin(1.0, x[i] / c->par.axes[0])), st = sqrt(1.0 - ct * ct);
        double q[3], qn;
        lagrange_rows(&cv, ct, st, Le, Lo);
        for (m = 0; m <= c->bm; m++)
            for (f = 0; f < 2; f++)
                for (b = 0; b < 3; b++) {
                    const double *L = parity(b, m) ? Lo : Le, *dm = c->bsol + (2 * (size_t)m + f) * c->bn3;
                    double s = 0.0;
                    for (j = 0; j < cv.n; j++)
                        s += L[j] * dm[3 * j + b];
                    dq[(2 * m + f) * 3 + b] = s;
                }
        synth_point(c->bm, dq, 3, skein_atan2(z[i], y[i]), q);
        qn = q[0] * nx[i] + q[1] * ny[i] + q[2] * nz[i];
        gx[i] = -(q[0] - qn * nx[i]) / c->par.viscosity;
        gy[i] = -(q[1] - qn * ny[i]) / c->par.viscosity;
        gz[i] = -(q[2] - qn * nz[i]) / c->par.viscosity;
    }
    return SKEIN_OK;
}
