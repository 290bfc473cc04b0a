/* The implicit per-fiber block: linearly implicit backward Euler at frozen geometry
 * (bending, tension, local mobility and boundary conditions implicit). Exposed piece by
 * piece (build/factor, solve, apply, force, update) so an outer GMRES can couple fibers. */
#include <math.h>
#include <string.h>
#include "skein_fiber.h"
#include "skein_la.h"

/* W -> values at the nodes (rows 1..n of an output-point matrix), 3 components. */
static void apply_rows(const double (*mat)[SKEIN_FIBER_NODES], int n, const double *w, double *out)
{
    int j, m;
    for (j = 0; j < n; j++) {
        const double *row = mat[j + 1];
        double a0 = 0, a1 = 0, a2 = 0;
        for (m = 0; m < n; m++) {
            a0 += row[m] * w[3 * m];
            a1 += row[m] * w[3 * m + 1];
            a2 += row[m] * w[3 * m + 2];
        }
        out[3 * j] = a0;
        out[3 * j + 1] = a1;
        out[3 * j + 2] = a2;
    }
}

static void apply_rows1(const double (*mat)[SKEIN_FIBER_NODES], int n, const double *q, double *out)
{
    int j, m;
    for (j = 0; j < n; j++) {
        const double *row = mat[j + 1];
        double a = 0;
        for (m = 0; m < n; m++)
            a += row[m] * q[m];
        out[j] = a;
    }
}

static void mat3_vec(const double *m, const double *v, double *out)
{
    out[0] = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
    out[1] = m[3] * v[0] + m[4] * v[1] + m[5] * v[2];
    out[2] = m[6] * v[0] + m[7] * v[1] + m[8] * v[2];
}

skein_status skein_fiber_block_build(const skein_fiber_disc *d, const skein_fiber_params *p,
                                     const skein_fiber *f, double dt, skein_fiber_block *b)
{
    double xw[3 * SKEIN_FIBER_NODES], wg[3 * SKEIN_FIBER_NODES], cg[3], tl[3], tl2, ft;
    double perp, par, idt, cs;
    int n, N4, j, k, l, m;
    if (!d || !p || !f || !b || !(dt > 0) || !isfinite(dt) || p->nodes != d->n)
        return SKEIN_ERR_ARG;
    n = d->n;
    N4 = 4 * n;
    b->n = n;
    b->dt = dt;
    b->length = d->length;
    b->e = p->bending_rigidity;
    b->sigma = p->motor_force;
    b->cargo_reaction = p->cargo_reaction;
    b->loaded = 0;
    for (k = 0; k < 3; k++)
        b->body[k] = p->body_force[k];
    skein_fiber_mobility_coeffs(p, &perp, &par);

    if (p->time_order == 2 && f->dt_prev > 0) {
        /* variable-step BDF2: a0 X^{n+1} - a1 X^n + a2 X^{n-1}, geometry extrapolated to
         * t^{n+1} (second order); the affine parts (anchor + s dir) cancel since
         * a0 - a1 + a2 = 0, so only the W-parts enter the right side */
        double r = dt / f->dt_prev, a1 = 1.0 + r, a2 = r * r / (1.0 + r);
        double xp[3 * SKEIN_FIBER_NODES];
        if (!isfinite(r))
            return SKEIN_ERR_ARG;
        b->a0 = (1.0 + 2.0 * r) / (1.0 + r);
        for (j = 0; j < 3 * n; j++)
            wg[j] = (1.0 + r) * f->w[j] - r * f->w_prev[j];
        for (k = 0; k < 3; k++)
            cg[k] = (1.0 + r) * f->tip_c[k] - r * f->tip_c_prev[k];
        apply_rows(d->x, n, f->w, xw);
        apply_rows(d->x, n, f->w_prev, xp);
        for (j = 0; j < n; j++)
            for (k = 0; k < 3; k++)
                xw[3 * j + k] = a1 * (xw[3 * j + k] + f->tip_c[k] * d->tip_x[j + 1]) -
                                a2 * (xp[3 * j + k] + f->tip_c_prev[k] * d->tip_x[j + 1]);
    } else {
        b->a0 = 1.0;
        memcpy(wg, f->w, sizeof(double) * 3 * (size_t)n);
        for (k = 0; k < 3; k++)
            cg[k] = f->tip_c[k];
        apply_rows(d->x, n, f->w, xw);
        for (j = 0; j < n; j++)
            for (k = 0; k < 3; k++)
                xw[3 * j + k] += f->tip_c[k] * d->tip_x[j + 1];
    }
    apply_rows(d->xs, n, wg, b->t);
    apply_rows(d->xss, n, wg, b->kappa);
    /* tip load, explicit in the end tangent: -E c + T_L t_L = F with c . t_L = 0 (X_ss(L) = 0
     * makes X_sss(L) normal to the tangent) */
    for (k = 0; k < 3; k++) {
        double a = f->dir[k] + cg[k] * d->tip_xs[n + 1];
        for (m = 0; m < n; m++)
            a += d->xs[n + 1][m] * wg[3 * m + k];
        tl[k] = a;
    }
    tl2 = tl[0] * tl[0] + tl[1] * tl[1] + tl[2] * tl[2];
    ft = p->tip_force[0] * tl[0] + p->tip_force[1] * tl[1] + p->tip_force[2] * tl[2];
    if (!(tl2 > 0) || !isfinite(tl2))
        return SKEIN_ERR_NAN;
    b->tip_tension = ft / tl2;
    for (k = 0; k < 3; k++)
        b->tip_c[k] = (b->tip_tension * tl[k] - p->tip_force[k]) / b->e;
    for (j = 0; j < n; j++)
        for (k = 0; k < 3; k++) {
            b->t[3 * j + k] += f->dir[k] + cg[k] * d->tip_xs[j + 1];
            b->kappa[3 * j + k] += cg[k] * d->tip_xss[j + 1];
            if (!isfinite(b->t[3 * j + k]) || !isfinite(b->kappa[3 * j + k]) || !isfinite(xw[3 * j + k]))
                return SKEIN_ERR_NAN;
        }
    for (j = 0; j < n; j++) {
        const double *t = b->t + 3 * j;
        double *mob = b->mob + 9 * j;
        for (k = 0; k < 3; k++)
            for (l = 0; l < 3; l++)
                mob[3 * k + l] = (k == l ? perp : 0.0) + (par - perp) * t[k] * t[l];
    }

    idt = 1.0 / dt;
    cs = d->length * idt;
    memset(b->lu, 0, sizeof(double) * (size_t)N4 * (size_t)N4);
    for (j = 0; j < n; j++) {
        const double *t = b->t + 3 * j;
        const double *mob = b->mob + 9 * j;
        double mt[3], mk[3], g[3], mg[3], tt;
        mat3_vec(mob, t, mt);
        mat3_vec(mob, b->kappa + 3 * j, mk);
        for (k = 0; k < 3; k++) {
            int r = 3 * j + k;
            for (m = 0; m < n; m++) {
                double kx = b->a0 * idt * d->x[j + 1][m];
                b->lu[r + (size_t)(3 * m + k) * N4] += kx;
                /* tension enters through T = -I_L Q times the frozen curvature */
                b->lu[r + (size_t)(3 * n + m) * N4] -= d->ten[j + 1][m] * mk[k];
            }
            for (l = 0; l < 3; l++)
                b->lu[r + (size_t)(3 * j + l) * N4] += b->e * mob[3 * k + l];
            b->lu[r + (size_t)(3 * n + j) * N4] -= mt[k];
        }
        /* inextensibility (Newton form), scaled by L/dt to velocity units like the rows above */
        for (m = 0; m < n; m++)
            for (l = 0; l < 3; l++)
                b->lu[3 * n + j + (size_t)(3 * m + l) * N4] = cs * t[l] * d->xs[j + 1][m];
        for (k = 0; k < 3; k++)
            g[k] = -b->sigma * t[k] + b->body[k] + b->tip_tension * b->kappa[3 * j + k];
        mat3_vec(mob, g, mg);
        for (k = 0; k < 3; k++)
            b->rhs[3 * j + k] = idt * (xw[3 * j + k] - b->a0 * b->tip_c[k] * d->tip_x[j + 1]) + mg[k];
        tt = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
        {
            double known = 0; /* t . X_s^{n+1} parts not carried by W: dir and the tip term */
            for (k = 0; k < 3; k++)
                known += t[k] * (f->dir[k] + b->tip_c[k] * d->tip_xs[j + 1]);
            b->rhs[3 * n + j] = cs * (0.5 * (1.0 + tt) - known);
        }
    }
    if (skein_la_dgetrf(N4, b->lu, N4, b->ipiv) != SKEIN_OK)
        return SKEIN_ERR_SINGULAR;
    for (j = 0; j < N4; j++)
        if (!isfinite(b->lu[(size_t)j * N4 + j]))
            return SKEIN_ERR_SINGULAR;
    return SKEIN_OK;
}

void skein_fiber_block_rhs(const skein_fiber_block *b, const double *u, double *r)
{
    int n = b->n, i;
    for (i = 0; i < 4 * n; i++)
        r[i] = b->rhs[i];
    if (u)
        for (i = 0; i < 3 * n; i++)
            r[i] += u[i];
}

void skein_fiber_block_add_load(skein_fiber_block *b, const double *g)
{
    int n = b->n, j, k;
    if (!b->loaded) {
        memset(b->load, 0, sizeof(double) * 3 * (size_t)n);
        b->loaded = 1;
    }
    for (j = 0; j < n; j++) {
        double mg[3];
        mat3_vec(b->mob + 9 * j, g + 3 * j, mg);
        for (k = 0; k < 3; k++) {
            b->load[3 * j + k] += g[3 * j + k];
            b->rhs[3 * j + k] += mg[k];
        }
    }
}

skein_status skein_fiber_block_inverse(const skein_fiber_block *b, double *z)
{
    int N4 = 4 * b->n;
    return skein_la_dgetrs(N4, 1, b->lu, N4, b->ipiv, z, N4);
}

skein_status skein_fiber_block_solve(const skein_fiber_block *b, const double *u, double *z)
{
    int i;
    skein_status st;
    if (!b || !z)
        return SKEIN_ERR_ARG;
    skein_fiber_block_rhs(b, u, z);
    st = skein_fiber_block_inverse(b, z);
    if (st != SKEIN_OK)
        return st;
    for (i = 0; i < 4 * b->n; i++)
        if (!isfinite(z[i]))
            return SKEIN_ERR_NAN;
    return SKEIN_OK;
}

void skein_fiber_block_apply(const skein_fiber_disc *d, const skein_fiber_block *b,
                             const double *z, double *y)
{
    double kw[3 * SKEIN_FIBER_NODES], k1w[3 * SKEIN_FIBER_NODES], ten[SKEIN_FIBER_NODES];
    int n = b->n, j, k;
    double idt = b->a0 / b->dt, cs = b->length / b->dt;
    const double *w = z, *q = z + 3 * n;
    apply_rows(d->x, n, w, kw);
    apply_rows(d->xs, n, w, k1w);
    apply_rows1(d->ten, n, q, ten);
    for (j = 0; j < n; j++) {
        const double *t = b->t + 3 * j, *kap = b->kappa + 3 * j;
        double g[3], mg[3];
        for (k = 0; k < 3; k++)
            g[k] = b->e * w[3 * j + k] - q[j] * t[k] - ten[j] * kap[k];
        mat3_vec(b->mob + 9 * j, g, mg);
        for (k = 0; k < 3; k++)
            y[3 * j + k] = idt * kw[3 * j + k] + mg[k];
        y[3 * n + j] = cs * (t[0] * k1w[3 * j] + t[1] * k1w[3 * j + 1] + t[2] * k1w[3 * j + 2]);
    }
}

void skein_fiber_block_force_linear(const skein_fiber_disc *d, const skein_fiber_block *b,
                                    const double *z, double *force)
{
    double ten[SKEIN_FIBER_NODES];
    int n = b->n, j, k;
    const double *w = z, *q = z + 3 * n;
    apply_rows1(d->ten, n, q, ten);
    for (j = 0; j < n; j++)
        for (k = 0; k < 3; k++)
            force[3 * j + k] = -b->e * w[3 * j + k] + q[j] * b->t[3 * j + k] + ten[j] * b->kappa[3 * j + k];
}

/* The linear part plus the parts independent of z (when all of those are zero, the same bits
 * as the linear part but for the sign of an exact zero). */
void skein_fiber_block_force(const skein_fiber_disc *d, const skein_fiber_block *b,
                             const double *z, double *force)
{
    int n = b->n, j, k;
    skein_fiber_block_force_linear(d, b, z, force);
    for (j = 0; j < n; j++)
        for (k = 0; k < 3; k++) {
            double fk = force[3 * j + k] + b->tip_tension * b->kappa[3 * j + k] + b->body[k];
            if (!b->cargo_reaction)
                fk -= b->sigma * b->t[3 * j + k];
            if (b->loaded)
                fk += b->load[3 * j + k];
            force[3 * j + k] = fk;
        }
}

int skein_fiber_block_force_is_affine(const skein_fiber_block *b)
{
    return b->loaded || b->tip_tension != 0 || b->body[0] != 0 || b->body[1] != 0 || b->body[2] != 0 ||
           (!b->cargo_reaction && b->sigma != 0);
}

void skein_fiber_block_update(const skein_fiber_disc *d, const skein_fiber_block *b,
                              const skein_fiber *old, const double *z, skein_fiber *out)
{
    double xo[3 * SKEIN_FIBER_NODES], xn[3 * SKEIN_FIBER_NODES];
    int n = b->n, j;
    double mx = 0;
    int k;
    apply_rows(d->x, n, old->w, xo);
    apply_rows(d->x, n, z, xn);
    for (j = 0; j < n; j++)
        for (k = 0; k < 3; k++) {
            xo[3 * j + k] += old->tip_c[k] * d->tip_x[j + 1];
            xn[3 * j + k] += b->tip_c[k] * d->tip_x[j + 1];
        }
    if (out != old)
        *out = *old;
    memcpy(out->w_prev, old->w, sizeof(double) * 3 * (size_t)n);
    out->dt_prev = b->dt;
    for (k = 0; k < 3; k++) {
        out->tip_c_prev[k] = old->tip_c[k];
        out->tip_c[k] = b->tip_c[k];
    }
    out->tip_tension = b->tip_tension;
    memcpy(out->w, z, sizeof(double) * 3 * (size_t)n);
    memcpy(out->q, z + 3 * n, sizeof(double) * (size_t)n);
    apply_rows1(d->ten, n, out->q, out->tension);
    for (j = 0; j < n; j++)
        out->tension[j] += b->tip_tension;
    for (j = 0; j < n; j++) {
        double a = xn[3 * j] - xo[3 * j], c = xn[3 * j + 1] - xo[3 * j + 1], e = xn[3 * j + 2] - xo[3 * j + 2];
        double v = sqrt(a * a + c * c + e * e) / b->dt;
        if (v > mx || v != v)
            mx = v;
    }
    out->speed = mx;
}
