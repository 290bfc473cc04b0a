/* Equal-area anchor placement (see include/skein_anchor.h for the method). */
#include <math.h>
#include "skein_anchor.h"
#include "skein_rng.h"
#include "../base/elem.h"

#define NU SKEIN_ANCHOR_TABLE_U
#define NV SKEIN_ANCHOR_TABLE_V

static const double two_pi = 6.283185307179586476925286766559;

static void ellipsoid_map(const skein_surface *s, double u, double v, double X[3], double Xu[3],
                          double Xv[3])
{
    double a = s->axes[0], b = s->axes[1], c = s->axes[2];
    double t = u * 3.14159265358979323846, st = skein_sin(t), ct = skein_cos(t), sv = skein_sin(v), cv = skein_cos(v);
    X[0] = a * ct;
    X[1] = b * st * cv;
    X[2] = c * st * sv;
    Xu[0] = -3.14159265358979323846 * a * st;
    Xu[1] = 3.14159265358979323846 * b * ct * cv;
    Xu[2] = 3.14159265358979323846 * c * ct * sv;
    Xv[0] = 0.0;
    Xv[1] = -b * st * sv;
    Xv[2] = c * st * cv;
}

skein_status skein_surface_ellipsoid(skein_surface *s, double a, double b, double c)
{
    if (!s || !(a > 0) || !(b > 0) || !(c > 0))
        return SKEIN_ERR_ARG;
    s->map = ellipsoid_map;
    s->ctx = 0;
    s->axisymmetric = (b == c);
    s->axes[0] = a;
    s->axes[1] = b;
    s->axes[2] = c;
    return SKEIN_OK;
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm3(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/* Density table and CDFs; the surface is sampled at cell centres. */
static void build_tables(const skein_surface *s, skein_anchor_work *w)
{
    int i, j, nv = s->axisymmetric ? 1 : NV;
    double du = 1.0 / NU, dv = two_pi / nv;
    w->cdf_u[0] = 0.0;
    for (i = 0; i < NU; i++) {
        double row = 0.0, *cv = w->cdf_v + (size_t)i * (NV + 1);
        cv[0] = 0.0;
        for (j = 0; j < nv; j++) {
            double X[3], Xu[3], Xv[3], nrm[3], d;
            s->map(s, (i + 0.5) * du, (j + 0.5) * dv, X, Xu, Xv);
            cross(Xu, Xv, nrm);
            d = norm3(nrm) * du * dv;
            w->density[(size_t)i * NV + (size_t)j] = d;
            row += d;
            cv[j + 1] = row;
        }
        w->cdf_u[i + 1] = w->cdf_u[i] + cv[nv];
    }
}

skein_status skein_surface_area(const skein_surface *s, skein_anchor_work *w, double *area)
{
    if (!s || !s->map || !w || !area)
        return SKEIN_ERR_ARG;
    build_tables(s, w);
    *area = w->cdf_u[NU];
    return SKEIN_OK;
}

/* Inverse of a piecewise-linear CDF tabulated at n+1 equispaced knots on [0, 1]. */
static double invert_cdf(const double *cdf, int n, double target)
{
    int lo = 0, hi = n;
    double f;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (cdf[mid] <= target)
            lo = mid;
        else
            hi = mid;
    }
    f = cdf[lo + 1] > cdf[lo] ? (target - cdf[lo]) / (cdf[lo + 1] - cdf[lo]) : 0.5;
    if (f < 0) f = 0;
    if (f > 1) f = 1;
    return (lo + f) / n;
}

skein_status skein_surface_sample(const skein_surface *s, const skein_anchor_work *w,
                                  double s1, double s2, double X[3], double n_in[3])
{
    double u, v, Xu[3], Xv[3], nrm[3], len, ru;
    int i;
    if (!s || !w || !X || !n_in || !(s1 >= 0 && s1 <= 1) || !(s2 >= 0 && s2 <= 1))
        return SKEIN_ERR_ARG;
    u = invert_cdf(w->cdf_u, NU, s1 * w->cdf_u[NU]);
    if (s->axisymmetric) {
        v = two_pi * s2;
    } else {
        const double *cv;
        i = (int)(u * NU);
        if (i >= NU)
            i = NU - 1;
        cv = w->cdf_v + (size_t)i * (NV + 1);
        v = two_pi * invert_cdf(cv, NV, s2 * cv[NV]);
    }
    s->map(s, u, v, X, Xu, Xv);
    cross(Xu, Xv, nrm);
    len = norm3(nrm);
    if (!(len > 0)) {
        /* at a pole the map degenerates: the normal is along the axis */
        nrm[0] = X[0];
        nrm[1] = nrm[2] = 0.0;
        len = fabs(X[0]) > 0 ? fabs(X[0]) : 1.0;
    }
    /* orient inward: against the position seen from the centroid (origin for our shapes) */
    ru = nrm[0] * X[0] + nrm[1] * X[1] + nrm[2] * X[2];
    len = ru > 0 ? -len : len;
    n_in[0] = nrm[0] / len;
    n_in[1] = nrm[1] / len;
    n_in[2] = nrm[2] / len;
    return SKEIN_OK;
}

static double dist2(const skein_anchors *a, size_t i, double x, double y, double z)
{
    double dx = a->x[i] - x, dy = a->y[i] - y, dz = a->z[i] - z;
    return dx * dx + dy * dy + dz * dz;
}

static void store(skein_anchors *a, size_t k, const double X[3], const double n[3])
{
    a->x[k] = X[0];
    a->y[k] = X[1];
    a->z[k] = X[2];
    a->nx[k] = n[0];
    a->ny[k] = n[1];
    a->nz[k] = n[2];
}

static double min_pair_distance(const skein_anchors *a)
{
    size_t i, j;
    double best = HUGE_VAL;
    for (i = 0; i < a->n; i++)
        for (j = i + 1; j < a->n; j++) {
            double d = dist2(a, j, a->x[i], a->y[i], a->z[i]);
            if (d < best)
                best = d;
        }
    return sqrt(best);
}

skein_status skein_anchor_fibonacci(const skein_surface *s, size_t n, double min_spacing,
                                    skein_anchors *out, skein_anchor_work *w)
{
    return skein_anchor_spiral(s, n, min_spacing, 0, 0.0, out, w);
}

skein_status skein_anchor_spiral(const skein_surface *s, size_t n, double min_spacing, int mirror,
                                 double turn, skein_anchors *out, skein_anchor_work *w)
{
    /* 1/golden ratio; frac(k * g) is the classical low-discrepancy azimuth sequence */
    const double g = 0.61803398874989484820458683436564;
    size_t k;
    if (!s || !s->map || !out || !w || !(min_spacing >= 0) || !(turn >= 0 && turn < 1))
        return SKEIN_ERR_ARG;
    if (n > SKEIN_MAX_FIBERS)
        return SKEIN_ERR_LIMIT;
    build_tables(s, w);
    out->area = w->cdf_u[NU];
    out->n = n;
    for (k = 0; k < n; k++) {
        double X[3], nn[3], s2 = fmod((double)k * g, 1.0);
        skein_status st;
        s2 = fmod((mirror ? 1.0 - s2 : s2) + turn, 1.0);
        st = skein_surface_sample(s, w, ((double)k + 0.5) / (double)n, s2, X, nn);
        if (st != SKEIN_OK)
            return st;
        store(out, k, X, nn);
    }
    out->min_distance = min_pair_distance(out);
    return out->min_distance < min_spacing ? SKEIN_ERR_GEOMETRY : SKEIN_OK;
}

double skein_anchor_random_capacity(double area, double min_spacing)
{
    if (!(min_spacing > 0))
        return HUGE_VAL;
    return 0.547 * area / (0.78539816339744830962 * min_spacing * min_spacing);
}

skein_status skein_anchor_random(const skein_surface *s, size_t n, double min_spacing,
                                 uint64_t seed, unsigned long max_attempts, skein_anchors *out,
                                 skein_anchor_work *w)
{
    unsigned long attempt = 0;
    double d2 = min_spacing * min_spacing;
    if (!s || !s->map || !out || !w || !(min_spacing >= 0))
        return SKEIN_ERR_ARG;
    if (n > SKEIN_MAX_FIBERS)
        return SKEIN_ERR_LIMIT;
    if (max_attempts == 0)
        max_attempts = 2000UL * (unsigned long)n + 100000UL;
    build_tables(s, w);
    out->area = w->cdf_u[NU];
    out->n = 0;
    while (out->n < n) {
        double X[3], nn[3];
        size_t i;
        int ok = 1;
        if (attempt >= max_attempts)
            return SKEIN_ERR_GEOMETRY;
        skein_surface_sample(s, w, skein_rng_uniform(seed, 1, 2 * (uint64_t)attempt),
                             skein_rng_uniform(seed, 1, 2 * (uint64_t)attempt + 1), X, nn);
        attempt++;
        for (i = 0; i < out->n && ok; i++)
            ok = dist2(out, i, X[0], X[1], X[2]) >= d2;
        if (ok)
            store(out, out->n++, X, nn);
    }
    out->min_distance = min_pair_distance(out);
    return SKEIN_OK;
}
