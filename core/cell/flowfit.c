#include <math.h>
#include "skein_flowfit.h"
#include "../base/elem.h"

double skein_axis_angle_deg(const double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), c;
    if (!(n > 0))
        return NAN;
    c = fabs(v[0]) / n;
    return 57.295779513082320876798154814105 * skein_acos(c > 1 ? 1 : c);
}

/* Solve the symmetric 3x3 system by Cramer's rule (I is positive definite here). */
static int solve3(const double m[9], const double b[3], double x[3])
{
    double d = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
               m[2] * (m[3] * m[7] - m[4] * m[6]);
    double scale = fabs(m[0]) + fabs(m[4]) + fabs(m[8]);
    int i;
    if (!(fabs(d) > 1e-14 * scale * scale * scale))
        return -1;
    for (i = 0; i < 3; i++) {
        double a[9];
        int k;
        for (k = 0; k < 9; k++)
            a[k] = m[k];
        a[i] = b[0];
        a[3 + i] = b[1];
        a[6 + i] = b[2];
        x[i] = (a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
                a[2] * (a[3] * a[7] - a[4] * a[6])) / d;
    }
    return 0;
}

skein_status skein_flow_rigid_fit(size_t n, const double *x, const double *y, const double *z,
                                  const double *w, const double *ux, const double *uy,
                                  const double *uz, const double c[3], skein_rigid_fit *out)
{
    double I[9] = {0}, L[3] = {0}, e2 = 0, vmax = 0, rot;
    size_t i;
    if (!x || !y || !z || !ux || !uy || !uz || !c || !out || n < 3)
        return SKEIN_ERR_ARG;
    for (i = 0; i < n; i++) {
        double wi = w ? w[i] : 1.0;
        double rx = x[i] - c[0], ry = y[i] - c[1], rz = z[i] - c[2];
        double r2 = rx * rx + ry * ry + rz * rz, u2;
        I[0] += wi * (r2 - rx * rx);
        I[4] += wi * (r2 - ry * ry);
        I[8] += wi * (r2 - rz * rz);
        I[1] -= wi * rx * ry;
        I[2] -= wi * rx * rz;
        I[5] -= wi * ry * rz;
        L[0] += wi * (ry * uz[i] - rz * uy[i]);
        L[1] += wi * (rz * ux[i] - rx * uz[i]);
        L[2] += wi * (rx * uy[i] - ry * ux[i]);
        u2 = ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i];
        e2 += wi * u2;
        if (u2 > vmax)
            vmax = u2;
    }
    I[3] = I[1];
    I[6] = I[2];
    I[7] = I[5];
    if (solve3(I, L, out->omega) != 0)
        return SKEIN_ERR_SINGULAR;
    rot = out->omega[0] * L[0] + out->omega[1] * L[1] + out->omega[2] * L[2]; /* = Omega.I.Omega */
    out->fraction = e2 > 0 ? rot / e2 : NAN;
    out->phi_deg = skein_axis_angle_deg(out->omega);
    out->max_speed = sqrt(vmax);
    out->kinetic = 0.5 * e2;
    return SKEIN_OK;
}
