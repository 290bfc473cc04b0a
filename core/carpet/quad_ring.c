/* Ring-grid quadrature on ellipsoids (wall, forcing surface, nucleus) and the interpolation
 * matrices the carpet uses to upsample fields on them. A smooth function on the ellipsoid
 * pulls back to a smooth function on the unit sphere through (t, p), so Gauss-Legendre in
 * cos t times the trapezoidal rule in p is spectrally accurate for it. */
#include <math.h>
#include "skein_carpet.h"
#include "../base/elem.h"


skein_status skein_quad_ring_ellipsoid(const double axes[3], const double center[3], int nt, int np,
                                       double sign, double *x, double *y, double *z, double *nx,
                                       double *ny, double *nz, double *w, double *mean_curv,
                                       double *gauss_curv)
{
    double ct[4 * SKEIN_CARPET_RINGS_CAP], wt[4 * SKEIN_CARPET_RINGS_CAP];
    double a, b, c, c0[3] = {0, 0, 0};
    const double pi = 3.14159265358979323846;
    int i, j;
    skein_status st;
    if (!axes || nt < 1 || np < 1 || nt > 4 * SKEIN_CARPET_RINGS_CAP)
        return SKEIN_ERR_ARG;
    a = axes[0];
    b = axes[1];
    c = axes[2];
    if (!(a > 0 && b > 0 && c > 0))
        return SKEIN_ERR_ARG;
    if (center) {
        c0[0] = center[0];
        c0[1] = center[1];
        c0[2] = center[2];
    }
    st = skein_quad_gauss_legendre(nt, ct, wt);
    if (st != SKEIN_OK)
        return st;
    for (i = 0; i < nt; i++) {
        double cs = ct[i], sn = sqrt(1.0 - cs * cs);
        for (j = 0; j < np; j++) {
            double p = 2.0 * pi * j / np, cp = skein_cos(p), sp = skein_sin(p);
            double X = a * cs, Y = b * sn * cp, Z = c * sn * sp;
            /* (X_t x X_p) / sin t: outward, its length is the Jacobian of d(cos t) dp. */
            double gx = b * c * cs, gy = a * c * sn * cp, gz = a * b * sn * sp;
            double J = sqrt(gx * gx + gy * gy + gz * gz);
            int k = i * np + j;
            if (x) x[k] = c0[0] + X;
            if (y) y[k] = c0[1] + Y;
            if (z) z[k] = c0[2] + Z;
            if (nx) nx[k] = sign * gx / J;
            if (ny) ny[k] = sign * gy / J;
            if (nz) nz[k] = sign * gz / J;
            if (w) w[k] = J * wt[i] * 2.0 * pi / np;
            if (mean_curv || gauss_curv) {
                double h = sqrt(X * X / (a * a * a * a) + Y * Y / (b * b * b * b) + Z * Z / (c * c * c * c));
                double abc2 = a * a * b * b * c * c;
                if (gauss_curv) gauss_curv[k] = 1.0 / (abc2 * h * h * h * h);
                if (mean_curv)
                    mean_curv[k] = (a * a + b * b + c * c - X * X - Y * Y - Z * Z) / (2.0 * abc2 * h * h * h);
            }
        }
    }
    return SKEIN_OK;
}

skein_status skein_quad_lagrange_matrix(int n, const double *xs, int m, const double *xt, double *out)
{
    double lam[4 * SKEIN_CARPET_RINGS_CAP];
    int i, j, k;
    if (n < 1 || n > 4 * SKEIN_CARPET_RINGS_CAP || m < 0 || !xs || (m > 0 && (!xt || !out)))
        return SKEIN_ERR_ARG;
    for (j = 0; j < n; j++) {
        double p = 1.0;
        for (k = 0; k < n; k++)
            if (k != j)
                p *= xs[j] - xs[k];
        lam[j] = 1.0 / p;
    }
    for (i = 0; i < m; i++) {
        double s = 0.0;
        int hit = -1;
        for (j = 0; j < n; j++) {
            double d = xt[i] - xs[j];
            if (d == 0.0) {
                hit = j;
                break;
            }
            s += lam[j] / d;
        }
        for (j = 0; j < n; j++)
            out[(size_t)i * n + j] = hit >= 0 ? (j == hit ? 1.0 : 0.0) : lam[j] / (xt[i] - xs[j]) / s;
    }
    return SKEIN_OK;
}

/* Band-limiting projection of a scalar field on a ring grid (nt Gauss-Legendre rings, np
 * azimuths): Fourier in azimuth, then for each mode m the Gauss-Legendre projection on the
 * normalised associated Legendre functions of degree m..lmax, and back. Exact for fields of
 * degree <= lmax, which pass unchanged (Gauss-Legendre integrates the products exactly). */
skein_status skein_quad_ring_filter(int nt, int np, int lmax, double *v, double *scratch)
{
    double xg[SKEIN_CARPET_RINGS_CAP], wg[SKEIN_CARPET_RINGS_CAP];
    double ct[2 * SKEIN_CARPET_RINGS_CAP], st_[2 * SKEIN_CARPET_RINGS_CAP];
    double cr[SKEIN_CARPET_RINGS_CAP], ci[SKEIN_CARPET_RINGS_CAP];
    const double pi = 3.14159265358979323846;
    int nh, i, j, m, l;
    double *re, *im;
    skein_status s;
    if (nt < 1 || nt > SKEIN_CARPET_RINGS_CAP || np < 2 || np > 2 * SKEIN_CARPET_RINGS_CAP || np % 2 || !v ||
        !scratch || lmax < 0)
        return SKEIN_ERR_ARG;
    if (lmax >= nt - 1 && np >= 2 * nt)
        lmax = nt - 1; /* still removes the azimuthal modes the rings cannot carry */
    nh = np / 2 + 1;
    re = scratch;
    im = scratch + (size_t)nt * nh;
    s = skein_quad_gauss_legendre(nt, xg, wg);
    if (s != SKEIN_OK)
        return s;
    for (j = 0; j < np; j++) {
        ct[j] = skein_cos(2.0 * pi * j / np);
        st_[j] = skein_sin(2.0 * pi * j / np);
    }
    for (i = 0; i < nt; i++)
        for (m = 0; m < nh; m++) {
            double a = 0.0, b = 0.0;
            for (j = 0; j < np; j++) {
                int k = (int)(((long)m * j) % np);
                a += v[i * np + j] * ct[k];
                b += v[i * np + j] * st_[k];
            }
            re[i * nh + m] = a * ((m == 0 || 2 * m == np) ? 1.0 : 2.0) / np;
            im[i * nh + m] = (m == 0 || 2 * m == np) ? 0.0 : 2.0 * b / np;
        }
    for (m = 0; m < nh; m++) {
        if (m > lmax) {
            for (i = 0; i < nt; i++)
                re[i * nh + m] = im[i * nh + m] = 0.0;
            continue;
        }
        /* analysis (pass 0) then synthesis (pass 1), each running the degree recurrence */
        for (l = 0; l <= lmax; l++)
            cr[l] = ci[l] = 0.0;
        {
            int pass;
            for (pass = 0; pass < 2; pass++)
                for (i = 0; i < nt; i++) {
                    const double x = xg[i], sn = sqrt(1.0 - x * x);
                    const double r0 = re[i * nh + m], i0 = im[i * nh + m];
                    double p = sqrt(0.5), q = 0.0, sr = 0.0, si = 0.0;
                    int k;
                    for (k = 1; k <= m; k++)
                        p *= sqrt((2.0 * k + 1.0) / (2.0 * k)) * sn;
                    for (l = m; l <= lmax; l++) {
                        if (l > m) {
                            const double al = sqrt((4.0 * l * l - 1.0) / ((double)l * l - (double)m * m));
                            const double bl = sqrt((((double)l - 1) * (l - 1) - (double)m * m) /
                                                   (4.0 * (l - 1.0) * (l - 1.0) - 1.0));
                            const double pn = al * (x * p - bl * q);
                            q = p;
                            p = pn;
                        }
                        if (pass == 0) {
                            cr[l] += wg[i] * p * r0;
                            ci[l] += wg[i] * p * i0;
                        } else {
                            sr += cr[l] * p;
                            si += ci[l] * p;
                        }
                    }
                    if (pass == 1) {
                        re[i * nh + m] = sr;
                        im[i * nh + m] = si;
                    }
                }
        }
    }
    for (i = 0; i < nt; i++)
        for (j = 0; j < np; j++) {
            double a = 0.0;
            for (m = 0; m < nh; m++) {
                int k = (int)(((long)m * j) % np);
                a += re[i * nh + m] * ct[k] + im[i * nh + m] * st_[k];
            }
            v[i * np + j] = a;
        }
    return SKEIN_OK;
}
