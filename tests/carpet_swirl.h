/* Shared by tests/test_carpet.c and tests/bench_carpet_swirl.c (static helpers, host side):
 * the issue-15 closed form of a frozen swirl about z with a held concentric nucleus, and the
 * measured l = 1 amplitude of a carpet solution.
 * Unit swirl (rho sigma0 = tau) on the offset sphere a = R - l inside the no-slip sphere R,
 * nucleus c held at the centre: the l = 1 part of the forcing is (3 pi / 8) tau sin(theta)
 * e_phi and the l = 1 toroidal flow u_phi = A(r) sin(theta) is
 *     A1 (r - c^3/r^2)  (c < r < a),      A2 (r - R^3/r^2)  (a < r < R),
 * continuous at a, with the stress jump 3 mu (A2 R^3 - A1 c^3) / a^3 = -(3 pi / 8) tau; the
 * torque of the fluid on the nucleus is 8 pi mu A1 c^3 about +z. */
#ifndef SKEIN_TESTS_CARPET_SWIRL_H
#define SKEIN_TESTS_CARPET_SWIRL_H

#include <math.h>
#include "skein_carpet.h"

#define CS_PI 3.14159265358979323846
#define CS_T 24 /* shell quadrature: Gauss-Legendre in cos(theta_x) x trapezoid in phi */
#define CS_P 48

typedef struct cs_exact {
    double R, a, c, A1, A2, torque;
} cs_exact;

static cs_exact cs_closed_form(double R, double l, double c, double mu, double tau)
{
    cs_exact e;
    const double a = R - l, k1 = a - c * c * c / (a * a), k2 = a - R * R * R / (a * a);
    e.R = R;
    e.a = a;
    e.c = c;
    e.A1 = -(3.0 * CS_PI / 8.0) * tau * a * a * a / (3.0 * mu * (k1 * R * R * R / k2 - c * c * c));
    e.A2 = e.A1 * k1 / k2;
    e.torque = 8.0 * CS_PI * mu * e.A1 * c * c * c;
    return e;
}

static double cs_amplitude_exact(const cs_exact *e, double r)
{
    return r < e->a ? e->A1 * (r - e->c * e->c * e->c / (r * r)) : e->A2 * (r - e->R * e->R * e->R / (r * r));
}

/* A(r) = int u.(e_k x rhat) dOmega / (8 pi / 3) of the solution of c on the sphere r (k = 0, 1, 2:
 * about x, y, z) */
static skein_status cs_amplitude_about(const skein_carpet *c, double r, int ax, double *a_out)
{
    static double x[CS_T * CS_P], y[CS_T * CS_P], z[CS_T * CS_P], w[CS_T * CS_P];
    static double ux[CS_T * CS_P], uy[CS_T * CS_P], uz[CS_T * CS_P];
    double ct[CS_T], wt[CS_T], s = 0.0;
    int i, j, k = 0;
    skein_status st = skein_quad_gauss_legendre(CS_T, ct, wt);
    if (st != SKEIN_OK)
        return st;
    for (i = 0; i < CS_T; i++)
        for (j = 0; j < CS_P; j++, k++) {
            const double sn = sqrt(1.0 - ct[i] * ct[i]), ph = 2.0 * CS_PI * (j + 0.5) / CS_P;
            /* rings about x, the pole of the carpet grids (the BIE evaluates ring by ring) */
            x[k] = r * ct[i];
            y[k] = r * sn * cos(ph);
            z[k] = r * sn * sin(ph);
            w[k] = wt[i] * 2.0 * CS_PI / CS_P;
        }
    st = skein_carpet_velocity(c, (size_t)k, x, y, z, ux, uy, uz);
    if (st != SKEIN_OK)
        return st;
    for (k = 0; k < CS_T * CS_P; k++) {
        const double ex[3] = {x[k], y[k], z[k]}, eu[3] = {ux[k], uy[k], uz[k]};
        const int a1 = (ax + 1) % 3, a2 = (ax + 2) % 3;
        s += w[k] * (eu[a2] * ex[a1] - eu[a1] * ex[a2]) / r; /* u . (e_ax x rhat) */
    }
    *a_out = s / (8.0 * CS_PI / 3.0);
    return SKEIN_OK;
}

static skein_status cs_amplitude(const skein_carpet *c, double r, double *a_out)
{
    return cs_amplitude_about(c, r, 2, a_out);
}

/* The grid's own l = 1 content of the unit swirl relative to the exact 3 pi / 8: the ring
 * quadrature int sin(theta_z) dA over S / (pi^2 a^2) (the swirl's defects sit at the z poles,
 * which are not grid poles, so this converges only algebraically; about x, the grid's own
 * axis, the defects sit on the grid poles, where the kink is the endpoint singularity
 * sqrt(1 - x^2) of the Gauss rule in cos t: algebraic too). */
static double cs_grid_content_about(const skein_carpet *c, double a, int ax)
{
    double q = 0.0;
    int i;
    for (i = 0; i < c->nw; i++) {
        const double v[3] = {c->sx[i], c->sy[i], c->sz[i]};
        const double r = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        q += c->sw[i] * sqrt(r * r - v[ax] * v[ax]) / r;
    }
    return q / (CS_PI * CS_PI * a * a);
}


/* Solve the smooth l = 1 forcing fbar = z x rhat (the swirl's l = 1 part with coefficient 1:
 * the closed form is cs_closed_form with tau = 8 / (3 pi)); fb: 3 nw doubles of scratch. */
static skein_status cs_solve_l1(skein_carpet *c, skein_carpet_work *ws, double *fb)
{
    double *fx = fb, *fy = fb + c->nw, *fz = fb + 2 * c->nw;
    int i;
    for (i = 0; i < c->nw; i++) {
        const double r = sqrt(c->wx[i] * c->wx[i] + c->wy[i] * c->wy[i] + c->wz[i] * c->wz[i]);
        fx[i] = -c->wy[i] / r;
        fy[i] = c->wx[i] / r;
        fz[i] = 0.0;
    }
    return skein_carpet_solve_forcing(c, ws, fx, fy, fz, NULL);
}

/* Swirl params: unit sphere R, offset l, nucleus c with nr rings, wall rings nt. */
static void cs_params(skein_carpet_params *p, int nt, int nr, double l, double c, int upsample)
{
    skein_carpet_params_default(p);
    p->wall_rings = nt;
    p->offset = l;
    p->restoring = 0.0;
    p->chi = 0.0;
    p->density = 1.0;
    p->activity = 1.0;
    p->upsample = upsample;
    p->initial = SKEIN_CARPET_INIT_SWIRL_Z;
    p->perturbation = 0.0;
    p->has_nucleus = 1;
    p->nucleus_radius = c;
    p->nucleus_rings = nr;
}

#endif
