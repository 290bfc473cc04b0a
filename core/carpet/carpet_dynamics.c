/* Active carpet: stress jump from the polarity (with the self-consistent rod-response term),
 * the Jeffery equation with the restoring torque, the Heun step and the observables. */
#include <math.h>
#include <string.h>
#include "skein_carpet.h"
#include "skein_stokes.h"
#include "../base/elem.h"

#define PI_ 3.14159265358979323846

/* fbar_i = rho sigma0 P + rho chi [ k (n - (n.P) P) - s_i P / 2 ],  s_i = P.grad u.P */
static void stress_jump(skein_carpet *c, const double *s)
{
    const double rho = c->par.density, sg = c->par.activity, chi = c->par.chi, k = c->par.restoring;
    int i;
    for (i = 0; i < c->nw; i++) {
        const double px = c->px[i], py = c->py[i], pz = c->pz[i];
        const double nx = c->wnx[i], ny = c->wny[i], nz = c->wnz[i];
        const double np_ = nx * px + ny * py + nz * pz;
        const double a = rho * (sg - 0.5 * chi * s[i]);
        c->fbx[i] = a * px + rho * chi * k * (nx - np_ * px);
        c->fby[i] = a * py + rho * chi * k * (ny - np_ * py);
        c->fbz[i] = a * pz + rho * chi * k * (nz - np_ * pz);
    }
}

/* P.grad u.P = (n.P)(P.d_n u) on a no-slip wall, where grad u = (d_n u) n^T. */
static double strain_pp(const skein_carpet *c, int i)
{
    const double px = c->px[i], py = c->py[i], pz = c->pz[i];
    return (c->wnx[i] * px + c->wny[i] * py + c->wnz[i] * pz) * (px * c->dux[i] + py * c->duy[i] + pz * c->duz[i]);
}

skein_status skein_carpet_solve(skein_carpet *c, skein_carpet_work *ws)
{
    skein_status st;
    double scale;
    int it, i, confirm = 0;
    if (!c || !ws)
        return SKEIN_ERR_ARG;
    if (!c->ready)
        return SKEIN_ERR_STATE;
    /* the solution is a function of (P, warm start): keeping the warm start lets a loaded
     * state recompute the same bits (skein_carpet_save) */
    memcpy(c->epp_in, c->epp, sizeof(double) * c->nw);
    if (c->par.chi == 0.0 || c->par.density == 0.0) {
        for (i = 0; i < c->nw; i++)
            c->epp[i] = 0.0;
        stress_jump(c, c->epp);
        st = skein_carpet_solve_forcing(c, ws, c->fbx, c->fby, c->fbz, NULL);
        c->fp_iters = 1;
        c->fp_change = 0.0;
        if (st == SKEIN_OK)
            for (i = 0; i < c->nw; i++)
                c->epp[i] = strain_pp(c, i);
        return st;
    }
    /* The rod-response term makes fbar depend on the shear it creates: iterate on s = P.grad u.P
     * (a contraction when rho chi times the wall-shear response is below 2; docs/carpet.md). */
    scale = c->par.density * (fabs(c->par.activity) + fabs(c->par.chi) * c->par.restoring) / c->par.viscosity;
    for (it = 1; it <= c->par.fixed_point_max; it++) {
        double dmax = 0.0, gmax = 0.0, rel;
        int inexact;
        memcpy(ws->eold, c->epp, sizeof(double) * c->nw);
        stress_jump(c, ws->eold);
        /* the coupled BIE's GMRES starts from the previous iterate's solution (bwarm), and
         * with bie_inner > 0 solves only as tightly as this iteration's change needs; a
         * convergence seen through such a solve is only accepted after a full-tolerance one
         * (a warm start can already meet a loose tolerance: then GMRES does nothing, the
         * change reads 0 and the test would pass on a stale solution) */
        c->bwarm = it > 1;
        c->brtol = confirm ? 0.0 : c->par.bie_inner * (it > 1 ? c->fp_change : 0.01);
        inexact = c->bpair && c->brtol > 0.0;
        st = skein_carpet_solve_forcing(c, ws, c->fbx, c->fby, c->fbz, NULL);
        c->bwarm = 0;
        c->brtol = 0.0;
        if (st != SKEIN_OK)
            return st;
        for (i = 0; i < c->nw; i++) {
            double g = sqrt(c->dux[i] * c->dux[i] + c->duy[i] * c->duy[i] + c->duz[i] * c->duz[i]);
            c->epp[i] = strain_pp(c, i);
            if (fabs(c->epp[i] - ws->eold[i]) > dmax)
                dmax = fabs(c->epp[i] - ws->eold[i]);
            if (g > gmax)
                gmax = g;
        }
        c->fp_iters = it;
        if (!isfinite(dmax))
            return SKEIN_ERR_NAN;
        /* relative to the larger of the actual and the natural shear scale rho sigma / mu, so
         * that a nearly quiescent state (shear at round-off level) still converges */
        rel = dmax / fmax(gmax, scale);
        /* converged; or at the round-off floor of the solve: the change stopped shrinking
         * (the contraction itself is ~1/100 per iteration) while already tiny */
        if (rel <= c->par.fixed_point_tol || (it > 1 && rel <= c->par.fixed_point_floor && rel > 0.5 * c->fp_change)) {
            if (!inexact) {
                c->fp_change = rel;
                return SKEIN_OK;
            }
            confirm = 1;
            continue; /* fp_change kept: the confirming solve's change is compared with it */
        }
        confirm = 0;
        c->fp_change = rel;
    }
    return SKEIN_ERR_NO_CONVERGENCE;
}

/* dP/dt = (n.P) [d_n u - (P.d_n u) P] + k (n - (n.P) P) for the current solution. */
static void jeffery(const skein_carpet *c, double *ox, double *oy, double *oz)
{
    const double k = c->par.restoring;
    int i;
    for (i = 0; i < c->nw; i++) {
        const double px = c->px[i], py = c->py[i], pz = c->pz[i];
        const double nx = c->wnx[i], ny = c->wny[i], nz = c->wnz[i];
        const double np_ = nx * px + ny * py + nz * pz;
        const double pg = px * c->dux[i] + py * c->duy[i] + pz * c->duz[i];
        ox[i] = np_ * (c->dux[i] - pg * px) + k * (nx - np_ * px);
        oy[i] = np_ * (c->duy[i] - pg * py) + k * (ny - np_ * py);
        oz[i] = np_ * (c->duz[i] - pg * pz) + k * (nz - np_ * pz);
    }
}

static skein_status set_normalised(skein_carpet *c, const double *bx, const double *by, const double *bz,
                                   double a1, const double *d1x, const double *d1y, const double *d1z, double a2,
                                   const double *d2x, const double *d2y, const double *d2z)
{
    int i;
    for (i = 0; i < c->nw; i++) {
        double x = bx[i] + a1 * d1x[i], y = by[i] + a1 * d1y[i], z = bz[i] + a1 * d1z[i], m;
        if (d2x) {
            x += a2 * d2x[i];
            y += a2 * d2y[i];
            z += a2 * d2z[i];
        }
        m = sqrt(x * x + y * y + z * z);
        if (!(m > 0) || !isfinite(m))
            return SKEIN_ERR_NAN;
        c->px[i] = x / m;
        c->py[i] = y / m;
        c->pz[i] = z / m;
    }
    return SKEIN_OK;
}

/* A step and an observation need the flow of the current polarity. */
static skein_status ensure_solved(skein_carpet *c, skein_carpet_work *ws)
{
    if (!c->ready)
        return SKEIN_ERR_STATE;
    return c->solved ? SKEIN_OK : skein_carpet_solve(c, ws);
}

skein_status skein_carpet_step(skein_carpet *c, skein_carpet_work *ws, double dt)
{
    skein_status st;
    double *k2x = ws ? ws->ux : NULL, *k2y = ws ? ws->uy : NULL, *k2z = ws ? ws->uz : NULL;
    if (!c || !ws || !(dt > 0) || !isfinite(dt) || !(dt < skein_carpet_max_dt(&c->par)))
        return SKEIN_ERR_ARG;
    if ((st = ensure_solved(c, ws)) != SKEIN_OK)
        return st;
    memcpy(ws->p0[0], c->px, sizeof(double) * c->nw);
    memcpy(ws->p0[1], c->py, sizeof(double) * c->nw);
    memcpy(ws->p0[2], c->pz, sizeof(double) * c->nw);
    jeffery(c, ws->k1[0], ws->k1[1], ws->k1[2]);
    st = set_normalised(c, ws->p0[0], ws->p0[1], ws->p0[2], dt, ws->k1[0], ws->k1[1], ws->k1[2], 0.0, NULL, NULL,
                        NULL);
    if (st == SKEIN_OK)
        st = skein_carpet_solve(c, ws);
    if (st != SKEIN_OK)
        return st;
    /* ws->ux.. are free between solves (only the solve's right-hand side uses them) */
    jeffery(c, k2x, k2y, k2z);
    st = set_normalised(c, ws->p0[0], ws->p0[1], ws->p0[2], 0.5 * dt, ws->k1[0], ws->k1[1], ws->k1[2], 0.5 * dt,
                        k2x, k2y, k2z);
    if (st == SKEIN_OK)
        st = skein_carpet_solve(c, ws);
    if (st != SKEIN_OK)
        return st;
    c->t += dt;
    c->steps++;
    return SKEIN_OK;
}

skein_status skein_carpet_advance(skein_carpet *c, skein_carpet_work *ws, double t_stop)
{
    skein_status st;
    double dt;
    if (!c || !ws || !isfinite(t_stop))
        return SKEIN_ERR_ARG;
    if (!c->ready)
        return SKEIN_ERR_STATE;
    if (!(t_stop > c->t))
        return SKEIN_ERR_ARG;
    dt = c->par.dt;
    if (c->t + dt > t_stop)
        dt = t_stop - c->t;
    st = skein_carpet_step(c, ws, dt);
    if (st == SKEIN_OK && fabs(c->t - t_stop) < 1e-12 * (1.0 + fabs(t_stop)))
        c->t = t_stop; /* land exactly on output times */
    return st;
}

skein_status skein_carpet_observe(skein_carpet *c, skein_carpet_work *ws, skein_carpet_obs *o)
{
    double L[3] = {0, 0, 0}, u2 = 0.0, umax = 0.0, tilt = 0.0, lerr = 0.0, om, rig;
    skein_status st;
    int i;
    if (!c || !ws || !o)
        return SKEIN_ERR_ARG;
    if ((st = ensure_solved(c, ws)) != SKEIN_OK)
        return st;
    memset(o, 0, sizeof *o);
    st = skein_carpet_velocity(c, (size_t)c->ni, c->ix, c->iy, c->iz, ws->vx, ws->vy, ws->vz);
    if (st != SKEIN_OK)
        return st;
    for (i = 0; i < c->ni; i++) {
        const double x = c->ix[i], y = c->iy[i], z = c->iz[i], w = c->iw[i];
        const double ux = ws->vx[i], uy = ws->vy[i], uz = ws->vz[i], s2 = ux * ux + uy * uy + uz * uz;
        L[0] += w * (y * uz - z * uy);
        L[1] += w * (z * ux - x * uz);
        L[2] += w * (x * uy - y * ux);
        u2 += w * s2;
        if (s2 > umax)
            umax = s2;
    }
    for (i = 0; i < 3; i++)
        o->omega[i] = c->inertia_inv[3 * i] * L[0] + c->inertia_inv[3 * i + 1] * L[1] + c->inertia_inv[3 * i + 2] * L[2];
    om = sqrt(o->omega[0] * o->omega[0] + o->omega[1] * o->omega[1] + o->omega[2] * o->omega[2]);
    o->phi_deg = om > 0 ? skein_acos(fmin(1.0, fabs(o->omega[0]) / om)) * 180.0 / PI_ : NAN;
    o->max_speed = sqrt(umax);
    o->kinetic_energy = 0.5 * u2;
    rig = o->omega[0] * L[0] + o->omega[1] * L[1] + o->omega[2] * L[2]; /* Omega.I.Omega */
    o->rigid_fraction = u2 > 0 ? rig / u2 : NAN;
    for (i = 0; i < c->nw; i++) {
        const double px = c->px[i], py = c->py[i], pz = c->pz[i];
        const double d = px * c->wnx[i] + py * c->wny[i] + pz * c->wnz[i];
        const double tx = px - d * c->wnx[i], ty = py - d * c->wny[i], tz = pz - d * c->wnz[i];
        const double e = fabs(sqrt(px * px + py * py + pz * pz) - 1.0);
        tilt += sqrt(tx * tx + ty * ty + tz * tz);
        if (e > lerr)
            lerr = e;
    }
    o->mean_tilt = tilt / c->nw;
    o->length_error = lerr;
    /* A displaced Stokeslet F inside the nucleus is a force F on the fluid, so the fluid
     * pushes the nucleus with -F (and the torque of -F about the centre). */
    for (i = c->nw; i < c->nsrc; i++) {
        const double rx = c->qx[i] - c->par.nucleus_center[0], ry = c->qy[i] - c->par.nucleus_center[1],
                     rz = c->qz[i] - c->par.nucleus_center[2];
        o->nucleus_force[0] -= c->fx[i];
        o->nucleus_force[1] -= c->fy[i];
        o->nucleus_force[2] -= c->fz[i];
        o->nucleus_torque[0] -= ry * c->fz[i] - rz * c->fy[i];
        o->nucleus_torque[1] -= rz * c->fx[i] - rx * c->fz[i];
        o->nucleus_torque[2] -= rx * c->fy[i] - ry * c->fx[i];
    }
    o->fixed_point_iters = c->fp_iters;
    o->fixed_point_change = c->fp_change;
    return SKEIN_OK;
}
