/* Active carpet: the band-limiting projection of the stress jump with a correction for point
 * defects of the polarity ([carpet] defect_quadrature; docs/carpet.md section 2).
 *
 * Why: the ring rule integrates smooth fields spectrally, but a unit tangential polarity is
 * not smooth at its defects: near a +1 defect at d it is c_r e_r + c_a e_a (the geodesic polar
 * directions about d), whose direction jumps at d. The ring rule then converges only
 * algebraically (the frozen unit swirl about z on the x-ring grid: its l = 1 content is off by
 * 3.1e-6 at 37 rings, ~h^2; with the defects on the grid's poles it is worse, 1e-5, because
 * there the kink is the endpoint singularity sqrt(1 - x^2) of the Gauss rule in cos t).
 * What: singularity subtraction. For each +1 defect (found where the tangential polarity
 * winds once around a 3 x 3 block of nodes), the centre is
 * refined by a homogeneous least-squares fit of a linear vector field to the nodes' tangential
 * polarity, the singular part of fbar (c_r, c_a plus a smooth linear background) is fitted to
 * the nodes near it, and the model s = chi(r) (c_r e_r + c_a e_a) (chi = exp(-(r / 1.2)^6): 1 - chi ~ r^6
 * at d, so f - s has only a weak kink where s matches f) is subtracted at the nodes before
 * the ring rule's projection; the projection of s itself is added from a polar rule about d
 * (Gauss in r x trapezoid in alpha, on which s is smooth). The sum is an identity (f = (f - s)
 * + s): a poor fit only makes the correction less effective. All of it runs on the parameter
 * sphere of the grid (exact for a sphere, the leading term on an ellipsoid). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "skein_carpet.h"
#include "skein_la.h"
#include "../base/elem.h"
#include "carpet_defectq.h"

#define PI_ 3.14159265358979323846
#define DQ_R0 1.2        /* cut-off chi = exp(-(r / R0)^6) (r: radians on the parameter sphere): */
                         /* 1 - chi ~ r^6 at d, chi(pi) = e^-322; measured best of (R0, power) */
#define DQ_FIT 3.5       /* fit radius in node spacings pi / rings */
#define DQ_NR 48         /* polar rule: Gauss points in r on [0, DQ_RMAX] */
#define DQ_RMAX 2.5      /* chi(2.5) = e^-81 */
#define DQ_ITER 4        /* centre refinements */
#define DQ_MAX 8         /* defects corrected at most (more: none, the field is rough) */

static void cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static int unit3(double v[3])
{
    const double m = sqrt(dot3(v, v));
    if (!(m > 0))
        return 0;
    v[0] /= m;
    v[1] /= m;
    v[2] /= m;
    return 1;
}

/* Orthonormal e1, e2 with (e1, e2, d) right-handed. */
static void frame_of(const double d[3], double e1[3], double e2[3])
{
    const int k = fabs(d[0]) < 0.6 ? 0 : (fabs(d[1]) < 0.6 ? 1 : 2);
    double a[3] = {0, 0, 0};
    a[k] = 1.0;
    cross3(a, d, e1);
    unit3(e1);
    cross3(d, e1, e2);
}

/* Geodesic polar directions about d at the unit vector u; 0 if u is (anti)parallel to d. */
static int polar_dirs(const double d[3], const double u[3], double er[3], double ea[3])
{
    cross3(d, u, ea);
    if (!(sqrt(dot3(ea, ea)) > 1e-14))
        return 0;
    unit3(ea);
    cross3(ea, u, er);
    return 1;
}

static double cutoff(double r)
{
    const double q = (r / DQ_R0) * (r / DQ_R0) * (r / DQ_R0);
    return skein_exp(-q * q);
}

/* Parameter-sphere point of wall node i. */
static void node_u(const skein_carpet *c, int i, double u[3])
{
    u[0] = c->wx[i] / c->par.axes[0];
    u[1] = c->wy[i] / c->par.axes[1];
    u[2] = c->wz[i] / c->par.axes[2];
    unit3(u);
}

/* Tangential polarity of node i in the frame (e1, e2): its angle. */
static double tangent_angle(const skein_carpet *c, int i, const double e1[3], const double e2[3])
{
    const double pn = c->px[i] * c->wnx[i] + c->py[i] * c->wny[i] + c->pz[i] * c->wnz[i];
    const double p[3] = {c->px[i] - pn * c->wnx[i], c->py[i] - pn * c->wny[i], c->pz[i] - pn * c->wnz[i]};
    return skein_atan2(dot3(p, e2), dot3(p, e1));
}

static double wrap_pi(double a)
{
    while (a > PI_)
        a -= 2.0 * PI_;
    while (a <= -PI_)
        a += 2.0 * PI_;
    return a;
}

/* Winding of the tangential polarity along the loop of nodes ids[0..n-1] (closed), in the
 * tangent frame at the unit vector u0. */
static int loop_winding(const skein_carpet *c, const int *ids, int n, const double u0[3])
{
    double e1[3], e2[3], s = 0.0, a0, a;
    int k;
    frame_of(u0, e1, e2);
    a0 = a = tangent_angle(c, ids[0], e1, e2);
    for (k = 1; k <= n; k++) {
        const double b = k < n ? tangent_angle(c, ids[k], e1, e2) : a0;
        s += wrap_pi(b - a);
        a = b;
    }
    return (int)floor(s / (2.0 * PI_) + 0.5);
}

/* Candidates for +1 defects (unit vectors on the parameter sphere), at most max: the centre
 * node of every 3 x 3 block of the ring grid around which the tangential polarity winds
 * once (a defect anywhere inside the block, also on an inner edge), and the grid poles when
 * the first or last ring winds once; candidates within two spacings of an earlier one are
 * dropped. Returns the count, or max + 1 if there are more (a field rough at the node scale:
 * no isolated defects to model). O(nodes), unlike the analysis finder's kernel averages. */
static int find_candidates(const skein_carpet *c, double (*d)[3], int max)
{
    const int nt = c->nt, np = c->np;
    const double cmin = skein_cos(2.0 * PI_ / nt);
    int ids[2 * SKEIN_CARPET_RINGS_CAP], n = 0, i, j, k, side;
    for (side = 0; side < 2; side++) {
        const int ring = side ? nt - 1 : 0;
        double u0[3];
        node_u(c, ring * np, u0);
        u0[1] = u0[2] = 0.0; /* the grid pole on this side */
        u0[0] = u0[0] > 0 ? 1.0 : -1.0;
        for (j = 0; j < np; j++)
            ids[j] = ring * np + j;
        if (abs(loop_winding(c, ids, np, u0)) == 1) {
            if (n == max)
                return max + 1;
            memcpy(d[n++], u0, sizeof u0);
        }
    }
    for (i = 1; i + 1 < nt; i++)
        for (j = 0; j < np; j++) {
            const int jm = (j + np - 1) % np, jp = (j + 1) % np;
            const int loop[8] = {(i - 1) * np + jm, (i - 1) * np + j, (i - 1) * np + jp, i * np + jp,
                                 (i + 1) * np + jp, (i + 1) * np + j, (i + 1) * np + jm, i * np + jm};
            double u0[3];
            node_u(c, i * np + j, u0);
            if (abs(loop_winding(c, loop, 8, u0)) != 1)
                continue;
            for (k = 0; k < n; k++)
                if (dot3(d[k], u0) > cmin)
                    break;
            if (k < n)
                continue;
            if (n == max)
                return max + 1;
            memcpy(d[n++], u0, sizeof u0);
        }
    return n;
}

/* Smallest eigenvector of the symmetric n x n matrix A (inverse iteration, shifted by a
 * round-off multiple of its trace); 0 if the factorisation fails. */
static int smallest_vec(int n, const double *A, double *v)
{
    double B[121], tr = 0.0;
    int ip[11], i, it;
    for (i = 0; i < n; i++)
        tr += A[i * n + i];
    memcpy(B, A, sizeof(double) * (size_t)(n * n));
    for (i = 0; i < n; i++) {
        B[i * n + i] += 1e-13 * tr;
        v[i] = 1.0 + 0.1 * i;
    }
    if (skein_la_dgetrf(n, B, n, ip) != SKEIN_OK)
        return 0;
    for (it = 0; it < 20; it++) {
        double m = 0.0;
        if (skein_la_dgetrs(n, 1, B, n, ip, v, n) != SKEIN_OK)
            return 0;
        for (i = 0; i < n; i++)
            m += v[i] * v[i];
        m = sqrt(m);
        if (!(m > 0) || !isfinite(m))
            return 0;
        for (i = 0; i < n; i++)
            v[i] /= m;
    }
    return 1;
}

/* Refine the defect centre d (unit, parameter sphere): the tangential polarity p of the nodes
 * within the fit radius is parallel to J (xi - xi_d) in the gnomonic plane at d; the
 * homogeneous fit of (J, b = J xi_d) gives the new centre. Returns the winding sign (det J),
 * 0 if no linear defect fits there. */
static int refine_centre(const skein_carpet *c, double d[3])
{
    const double cmax = skein_cos(DQ_FIT * PI_ / c->nt);
    int it, sgn = 0;
    for (it = 0; it < DQ_ITER; it++) {
        double e1[3], e2[3], A[36], v[6], det, xd1, xd2;
        int i, a, b, used = 0;
        frame_of(d, e1, e2);
        memset(A, 0, sizeof A);
        for (i = 0; i < c->nw; i++) {
            double u[3], ud, xi[3], p[3], pn, x1, x2, p1, p2, row[6], w;
            node_u(c, i, u);
            ud = dot3(u, d);
            if (ud < cmax)
                continue;
            for (a = 0; a < 3; a++)
                xi[a] = u[a] / ud - d[a];
            pn = c->px[i] * c->wnx[i] + c->py[i] * c->wny[i] + c->pz[i] * c->wnz[i];
            p[0] = c->px[i] - pn * c->wnx[i];
            p[1] = c->py[i] - pn * c->wny[i];
            p[2] = c->pz[i] - pn * c->wnz[i];
            x1 = dot3(xi, e1);
            x2 = dot3(xi, e2);
            p1 = dot3(p, e1);
            p2 = dot3(p, e2);
            w = (p1 * p1 + p2 * p2) * (x1 * x1 + x2 * x2);
            if (!(w > 1e-28))
                continue;
            w = 1.0 / w;
            row[0] = -p2 * x1;
            row[1] = -p2 * x2;
            row[2] = p1 * x1;
            row[3] = p1 * x2;
            row[4] = p2;
            row[5] = -p1;
            for (a = 0; a < 6; a++)
                for (b = 0; b < 6; b++)
                    A[a * 6 + b] += w * row[a] * row[b];
            used++;
        }
        if (used < 8 || !smallest_vec(6, A, v))
            return 0;
        det = v[0] * v[3] - v[1] * v[2];
        if (!(fabs(det) > 1e-6 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3])))
            return 0;
        xd1 = (v[3] * v[4] - v[1] * v[5]) / det;
        xd2 = (v[0] * v[5] - v[2] * v[4]) / det;
        if (!(xd1 * xd1 + xd2 * xd2 < 4.0 * (PI_ / c->nt) * (PI_ / c->nt)))
            return 0; /* the fit points away: not a linear defect of these nodes */
        for (a = 0; a < 3; a++)
            d[a] += xd1 * e1[a] + xd2 * e2[a];
        unit3(d);
        sgn = det > 0 ? 1 : -1;
    }
    return sgn;
}

/* Least-squares fit of f (3 components at the wall nodes) near d to
 * g0 + G xi + c_r e_r + c_a e_a (11 unknowns; xi in the frame at d). 0 if singular. */
static int fit_singular(const skein_carpet *c, double *const f[3], const double d[3], double *cr, double *ca)
{
    const double cmax = skein_cos(DQ_FIT * PI_ / c->nt);
    double e1[3], e2[3], N[121], r[11];
    int i, a, b, k, ip[11];
    frame_of(d, e1, e2);
    memset(N, 0, sizeof N);
    memset(r, 0, sizeof r);
    for (i = 0; i < c->nw; i++) {
        double u[3], er[3], ea[3], x1, x2, row[11];
        node_u(c, i, u);
        if (dot3(u, d) < cmax || !polar_dirs(d, u, er, ea))
            continue;
        x1 = dot3(u, e1);
        x2 = dot3(u, e2);
        for (k = 0; k < 3; k++) {
            memset(row, 0, sizeof row);
            row[k] = 1.0;
            row[3 + 2 * k] = x1;
            row[4 + 2 * k] = x2;
            row[9] = er[k];
            row[10] = ea[k];
            for (a = 0; a < 11; a++) {
                for (b = 0; b < 11; b++)
                    N[a * 11 + b] += row[a] * row[b];
                r[a] += row[a] * f[k][i];
            }
        }
    }
    if (skein_la_dgetrf(11, N, 11, ip) != SKEIN_OK || skein_la_dgetrs(11, 1, N, 11, ip, r, 11) != SKEIN_OK)
        return 0;
    if (!isfinite(r[9]) || !isfinite(r[10]))
        return 0;
    *cr = r[9];
    *ca = r[10];
    return 1;
}

/* Recurrence coefficients of the normalised associated Legendre functions of the filter
 * (skein_quad_ring_filter), m, l <= lmax: rec[m L1 + l] = a_lm, rec[L1^2 + m L1 + l] = b_lm,
 * rec[2 L1^2 + m] = the factor of the step m - 1 -> m (without sin t). */
static void plm_table(int lmax, double *rec)
{
    const int L1 = lmax + 1;
    int m, l;
    for (m = 0; m <= lmax; m++) {
        rec[2 * L1 * L1 + m] = m > 0 ? sqrt((2.0 * m + 1.0) / (2.0 * m)) : sqrt(0.5);
        for (l = m + 1; l <= lmax; l++) {
            rec[m * L1 + l] = sqrt((4.0 * l * l - 1.0) / ((double)l * l - (double)m * m));
            rec[L1 * L1 + m * L1 + l] =
                sqrt((((double)l - 1) * (l - 1) - (double)m * m) / (4.0 * (l - 1.0) * (l - 1.0) - 1.0));
        }
    }
}

/* The functions at x for m = 0..lmax, l = m..lmax: P[m (lmax + 1) + l]. */
static void plm_all(double x, int lmax, const double *rec, double *P)
{
    const int L1 = lmax + 1;
    const double sn = sqrt(fmax(0.0, 1.0 - x * x));
    double pm = rec[2 * L1 * L1];
    int m, l;
    for (m = 0; m <= lmax; m++) {
        double p, q = 0.0;
        if (m > 0)
            pm *= rec[2 * L1 * L1 + m] * sn;
        p = pm;
        P[m * L1 + m] = p;
        for (l = m + 1; l <= lmax; l++) {
            const double pn = rec[m * L1 + l] * (x * p - rec[L1 * L1 + m * L1 + l] * q);
            q = p;
            p = pn;
            P[m * L1 + l] = p;
        }
    }
}

/* Add the projections of the value s (3 components, times its area weight) at the unit
 * vector u to ws->dqc, normalised like skein_quad_ring_filter's analysis. */
static void project_point(skein_carpet_work *ws, int lmax, const double u[3], const double s[3])
{
    const int L1 = lmax + 1;
    const double ph = skein_atan2(u[2], u[1]), c1 = skein_cos(ph), s1 = skein_sin(ph);
    double cmr = 1.0, smr = 0.0; /* cos, sin (m ph) by rotation */
    int m, l, comp;
    plm_all(u[0], lmax, ws->dqr, ws->dqp);
    for (m = 0; m <= lmax; m++) {
        const double fm = (m == 0 ? 1.0 : 2.0) / (2.0 * PI_), cm = cmr * fm, sm = smr * fm;
        const double cn = cmr * c1 - smr * s1;
        smr = smr * c1 + cmr * s1;
        cmr = cn;
        for (l = m; l <= lmax; l++) {
            const double p = ws->dqp[m * L1 + l];
            for (comp = 0; comp < 3; comp++) {
                ws->dqc[(2 * comp) * L1 * L1 + m * L1 + l] += p * s[comp] * cm;
                ws->dqc[(2 * comp + 1) * L1 * L1 + m * L1 + l] += p * s[comp] * sm;
            }
        }
    }
}

skein_status skein_carpet_defect_filter(const skein_carpet *c, skein_carpet_work *ws, int lmax)
{
    double *f[3];
    double cand[DQ_MAX][3], d[DQ_MAX][3], cr[DQ_MAX], ca[DQ_MAX];
    const int L1 = lmax + 1, np = c->np, nt = c->nt;
    int nd = 0, nc, k, i, j, m, l, a, comp;
    skein_status st;
    f[0] = ws->fsub[0];
    f[1] = ws->fsub[1];
    f[2] = ws->fsub[2];
    if (lmax < 0 || lmax >= nt || 2 * L1 * L1 > SKEIN_MAX_CARPET_NODES)
        return SKEIN_ERR_ARG; /* the ws->dq* sizes */
    {
        /* a normal bed (mean tangential |P| <= 1e-3, skein_carpet_defects' rule) has no defects */
        double tilt = 0.0;
        for (i = 0; i < c->nw; i++) {
            const double pn = c->px[i] * c->wnx[i] + c->py[i] * c->wny[i] + c->pz[i] * c->wnz[i];
            const double t[3] = {c->px[i] - pn * c->wnx[i], c->py[i] - pn * c->wny[i], c->pz[i] - pn * c->wnz[i]};
            tilt += sqrt(dot3(t, t));
        }
        nc = tilt / c->nw > 1e-3 ? find_candidates(c, cand, DQ_MAX) : 0;
    }
    if (nc > DQ_MAX)
        nc = 0;
    for (k = 0; k < nc; k++) {
        memcpy(d[nd], cand[k], sizeof cand[k]);
        if (refine_centre(c, d[nd]) != 1 || !fit_singular(c, f, d[nd], &cr[nd], &ca[nd]))
            continue; /* only +1 defects (vortices, asters, spirals) have this model */
        for (j = 0; j < nd; j++)
            if (dot3(d[j], d[nd]) > skein_cos(0.5 * PI_ / nt))
                break; /* the same defect reported twice */
        if (j == nd)
            nd++;
    }
    /* subtract the models at the nodes (a node on a centre keeps its value: the model has none) */
    for (k = 0; k < nd; k++)
        for (i = 0; i < c->nw; i++) {
            double u[3], er[3], ea[3], w;
            node_u(c, i, u);
            if (!polar_dirs(d[k], u, er, ea))
                continue;
            w = cutoff(skein_acos(fmax(-1.0, fmin(1.0, dot3(u, d[k])))));
            for (comp = 0; comp < 3; comp++)
                f[comp][i] -= w * (cr[k] * er[comp] + ca[k] * ea[comp]);
        }
    for (comp = 0; comp < 3; comp++) {
        st = skein_quad_ring_filter(nt, np, lmax, f[comp], ws->fscr);
        if (st != SKEIN_OK)
            return st;
    }
    if (nd == 0)
        return SKEIN_OK;
    /* the models' projections from the polar rules, then their synthesis on the rings */
    memset(ws->dqc, 0, sizeof(double) * 6 * (size_t)L1 * L1);
    plm_table(lmax, ws->dqr);
    {
        /* s times a field of degree <= lmax is band-limited to lmax + 1 in the angle about d:
         * the trapezoid with lmax + 4 points is exact; in r, chi < 1e-35 beyond DQ_RMAX */
        double xr[DQ_NR], wr[DQ_NR];
        const int na = lmax + 4;
        st = skein_quad_gauss_legendre(DQ_NR, xr, wr);
        if (st != SKEIN_OK)
            return st;
        for (k = 0; k < nd; k++) {
            double e1[3], e2[3];
            frame_of(d[k], e1, e2);
            for (i = 0; i < DQ_NR; i++) {
                const double r = 0.5 * DQ_RMAX * (xr[i] + 1.0), chi = cutoff(r);
                const double dA = 0.5 * DQ_RMAX * wr[i] * skein_sin(r) * 2.0 * PI_ / na;
                for (j = 0; j < na; j++) {
                    const double al = 2.0 * PI_ * j / na;
                    double u[3], er[3], ea[3], s[3];
                    for (a = 0; a < 3; a++)
                        u[a] = skein_cos(r) * d[k][a] + skein_sin(r) * (skein_cos(al) * e1[a] + skein_sin(al) * e2[a]);
                    if (!polar_dirs(d[k], u, er, ea))
                        continue;
                    for (a = 0; a < 3; a++)
                        s[a] = chi * (cr[k] * er[a] + ca[k] * ea[a]) * dA;
                    project_point(ws, lmax, u, s);
                }
            }
        }
    }
    {
        double xg[SKEIN_CARPET_RINGS_CAP], wg[SKEIN_CARPET_RINGS_CAP];
        double ctab[2 * SKEIN_CARPET_RINGS_CAP], stab[2 * SKEIN_CARPET_RINGS_CAP];
        st = skein_quad_gauss_legendre(nt, xg, wg);
        if (st != SKEIN_OK)
            return st;
        for (j = 0; j < np; j++) {
            ctab[j] = skein_cos(2.0 * PI_ * j / np);
            stab[j] = skein_sin(2.0 * PI_ * j / np);
        }
        for (i = 0; i < nt; i++) {
            plm_all(xg[i], lmax, ws->dqr, ws->dqp);
            for (comp = 0; comp < 3; comp++) {
                const double *cre = ws->dqc + (2 * comp) * L1 * L1, *cim = cre + L1 * L1;
                for (m = 0; m <= lmax; m++) {
                    double re = 0.0, im = 0.0;
                    for (l = m; l <= lmax; l++) {
                        re += cre[m * L1 + l] * ws->dqp[m * L1 + l];
                        im += cim[m * L1 + l] * ws->dqp[m * L1 + l];
                    }
                    for (j = 0; j < np; j++) {
                        const int q = (int)(((long)m * j) % np);
                        f[comp][i * np + j] += re * ctab[q] + im * stab[q];
                    }
                }
            }
        }
    }
    return SKEIN_OK;
}
