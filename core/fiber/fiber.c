/* One fiber: parameters, initial shapes, evaluation of the centreline and diagnostics. */
#include <math.h>
#include <string.h>
#include "skein_fiber.h"
#include "../base/elem.h"

static const double PI_ = 3.14159265358979323846;

void skein_fiber_params_default(skein_fiber_params *p)
{
    memset(p, 0, sizeof *p);
    p->length = 1.0;
    p->nodes = SKEIN_FIBER_NODES < 32 ? SKEIN_FIBER_NODES : 32;
    p->bending_rigidity = 2.5e-3;
    p->radius = 0.0125;
    p->viscosity = 1.0;
    p->motor_force = 0.05; /* [fibers] motor_force of the INI (sigma L^3 / E = 20) */
    p->cargo_reaction = 1;
    p->mobility = SKEIN_FIBER_MOB_SBT;
    p->time_order = 1;
}

skein_status skein_fiber_params_check(const skein_fiber_params *p)
{
    int k;
    if (!p)
        return SKEIN_ERR_ARG;
    if (p->nodes > SKEIN_FIBER_NODES)
        return SKEIN_ERR_LIMIT;
    if (p->nodes < 4 || !(p->length > 0) || !isfinite(p->length) || !(p->bending_rigidity > 0) ||
        !isfinite(p->bending_rigidity) || !(p->viscosity > 0) || !isfinite(p->viscosity) ||
        !isfinite(p->motor_force))
        return SKEIN_ERR_ARG;
    /* c = ln(e eps^2) must be negative for positive drag */
    if (!(p->radius > 0) || !(skein_log(skein_exp(1.0) * (p->radius / p->length) * (p->radius / p->length)) < 0))
        return SKEIN_ERR_ARG;
    for (k = 0; k < 3; k++)
        if (!isfinite(p->body_force[k]) || !isfinite(p->tip_force[k]))
            return SKEIN_ERR_ARG;
    if (p->mobility != SKEIN_FIBER_MOB_SBT && p->mobility != SKEIN_FIBER_MOB_LEADING)
        return SKEIN_ERR_ARG;
    if (p->cargo_reaction != 0 && p->cargo_reaction != 1)
        return SKEIN_ERR_ARG;
    if (p->time_order != 1 && p->time_order != 2)
        return SKEIN_ERR_ARG;
    return SKEIN_OK;
}

void skein_fiber_mobility_coeffs(const skein_fiber_params *p, double *perp, double *par)
{
    double eps = p->radius / p->length;
    double c = skein_log(skein_exp(1.0) * eps * eps);
    double k = 1.0 / (8.0 * PI_ * p->viscosity);
    if (p->mobility == SKEIN_FIBER_MOB_LEADING) {
        *perp = -c * k;       /* 1 / eta */
        *par = -2.0 * c * k;  /* 2 / eta */
    } else {
        *perp = (2.0 - c) * k;
        *par = -2.0 * c * k;
    }
}

skein_status skein_fiber_init(skein_fiber *f, const skein_fiber_disc *d, const double anchor[3],
                              const double dir[3])
{
    double nrm;
    int k;
    if (!f || !d || !anchor || !dir)
        return SKEIN_ERR_ARG;
    nrm = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!(nrm > 0) || !isfinite(nrm))
        return SKEIN_ERR_ARG;
    memset(f, 0, sizeof *f);
    for (k = 0; k < 3; k++) {
        if (!isfinite(anchor[k]))
            return SKEIN_ERR_ARG;
        f->anchor[k] = anchor[k];
        f->dir[k] = dir[k] / nrm;
    }
    return SKEIN_OK;
}

double skein_fiber_beam_root(int k)
{
    double b = (k - 0.5) * PI_;
    int it;
    if (k < 1)
        return NAN;
    /* cos b cosh b = -1  <=>  g(b) = cos b + 1 / cosh b = 0 */
    for (it = 0; it < 50; it++) {
        double ch = skein_cosh(b);
        double g = skein_cos(b) + 1.0 / ch;
        double dg = -skein_sin(b) - skein_sinh(b) / (ch * ch);
        double db = g / dg;
        b -= db;
        if (fabs(db) < 1e-15 * b)
            break;
    }
    return b;
}

/* Clamped-free mode shape at x = beta s, written without the cosh - sinh cancellation. */
static double beam_mode(double bk, double x)
{
    double den = skein_sinh(bk) + skein_sin(bk);
    double sig = (skein_cosh(bk) + skein_cos(bk)) / den;
    double one_minus = (-skein_exp(-bk) + skein_sin(bk) - skein_cos(bk)) / den; /* 1 - sig */
    double hyper = 0.5 * (one_minus * skein_exp(x) + (1.0 + sig) * skein_exp(-x)); /* cosh x - sig sinh x */
    return hyper - skein_cos(x) + sig * skein_sin(x);
}

skein_status skein_fiber_add_mode(skein_fiber *f, const skein_fiber_disc *d, int mode,
                                  double amplitude, const double e[3])
{
    double ep[3], dot, nrm, bk, beta, scale;
    int j, k, n;
    if (!f || !d || !e || mode < 1 || !isfinite(amplitude))
        return SKEIN_ERR_ARG;
    dot = e[0] * f->dir[0] + e[1] * f->dir[1] + e[2] * f->dir[2];
    for (k = 0; k < 3; k++)
        ep[k] = e[k] - dot * f->dir[k];
    nrm = sqrt(ep[0] * ep[0] + ep[1] * ep[1] + ep[2] * ep[2]);
    if (!(nrm > 1e-12 * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])))
        return SKEIN_ERR_ARG;
    n = d->n;
    bk = skein_fiber_beam_root(mode);
    beta = bk / d->length;
    scale = amplitude / beam_mode(bk, bk) * beta * beta * beta * beta;
    for (j = 0; j < n; j++) {
        double v = scale * beam_mode(bk, beta * d->s[j + 1]);
        for (k = 0; k < 3; k++)
            f->w[3 * j + k] += v * ep[k] / nrm;
    }
    f->dt_prev = 0; /* the old history no longer belongs to this shape */
    return SKEIN_OK;
}

void skein_fiber_eval(const skein_fiber_disc *d, const skein_fiber *f, int deriv, double *out)
{
    int n = d->n, p, m, k;
    for (p = 0; p < n + 2; p++) {
        const double *row = deriv == 0 ? d->x[p] : deriv == 1 ? d->xs[p] : deriv == 2 ? d->xss[p] : d->xsss[p];
        double a0 = 0, a1 = 0, a2 = 0;
        for (m = 0; m < n; m++) {
            a0 += row[m] * f->w[3 * m];
            a1 += row[m] * f->w[3 * m + 1];
            a2 += row[m] * f->w[3 * m + 2];
        }
        out[3 * p] = a0;
        out[3 * p + 1] = a1;
        out[3 * p + 2] = a2;
        for (k = 0; k < 3; k++) {
            if (deriv == 0)
                out[3 * p + k] += f->anchor[k] + d->s[p] * f->dir[k] + f->tip_c[k] * d->tip_x[p];
            else if (deriv == 1)
                out[3 * p + k] += f->dir[k] + f->tip_c[k] * d->tip_xs[p];
            else if (deriv == 2)
                out[3 * p + k] += f->tip_c[k] * d->tip_xss[p];
            else
                out[3 * p + k] += f->tip_c[k];
        }
    }
}

void skein_fiber_nodes(const skein_fiber_disc *d, const skein_fiber *f, double *x)
{
    double pts[3 * SKEIN_FIBER_POINTS];
    skein_fiber_eval(d, f, 0, pts);
    memcpy(x, pts + 3, sizeof(double) * 3 * (size_t)d->n);
}

void skein_fiber_tension_points(const skein_fiber_disc *d, const skein_fiber *f, double *t)
{
    int n = d->n, p, m;
    for (p = 0; p < n + 2; p++) {
        double a = 0;
        for (m = 0; m < n; m++)
            a += d->ten[p][m] * f->q[m];
        t[p] = a + f->tip_tension;
    }
}

void skein_fiber_velocity_points(const skein_fiber_disc *d, const skein_fiber *f, double *v)
{
    int n = d->n, p, m, k;
    for (p = 0; p < n + 2; p++)
        for (k = 0; k < 3; k++) {
            double a = 0;
            if (f->dt_prev > 0)
                for (m = 0; m < n; m++)
                    a += d->x[p][m] * (f->w[3 * m + k] - f->w_prev[3 * m + k]);
            a += (f->tip_c[k] - f->tip_c_prev[k]) * d->tip_x[p];
            v[3 * p + k] = f->dt_prev > 0 ? a / f->dt_prev : 0.0;
        }
}

void skein_fiber_tip(const skein_fiber_disc *d, const skein_fiber *f, double tip[3])
{
    int n = d->n, m, k;
    const double *row = d->x[n + 1];
    for (k = 0; k < 3; k++) {
        double a = f->anchor[k] + d->length * f->dir[k] + f->tip_c[k] * d->tip_x[n + 1];
        for (m = 0; m < n; m++)
            a += row[m] * f->w[3 * m + k];
        tip[k] = a;
    }
}

double skein_fiber_energy(const skein_fiber_disc *d, const skein_fiber *f, double e)
{
    double xss[3 * SKEIN_FIBER_POINTS], acc = 0;
    int j;
    skein_fiber_eval(d, f, 2, xss);
    for (j = 0; j < d->n; j++) {
        const double *v = xss + 3 * (j + 1);
        acc += d->w[j] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    return 0.5 * e * acc;
}

double skein_fiber_length_error(const skein_fiber_disc *d, const skein_fiber *f)
{
    double xs[3 * SKEIN_FIBER_POINTS], mx = 0;
    int p;
    skein_fiber_eval(d, f, 1, xs);
    for (p = 1; p < d->n + 2; p++) {
        const double *v = xs + 3 * p;
        double r = fabs(sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) - 1.0);
        if (r != r)
            return r; /* a NaN state must never look acceptable */
        if (r > mx)
            mx = r;
    }
    return mx;
}
