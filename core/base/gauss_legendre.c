/* Gauss-Legendre nodes and weights, shared by the wall geometry and the carpet quadrature. */
#include <math.h>
#include "skein_quad.h"
#include "elem.h"

skein_status skein_quad_gauss_legendre(int n, double *x, double *w)
{
    int i, k, it;
    const double pi = 3.14159265358979323846;
    if (n < 1 || n > 4096 || !x || !w)
        return SKEIN_ERR_ARG;
    if (n == 1) {
        x[0] = 0.0;
        w[0] = 2.0;
        return SKEIN_OK;
    }
    for (i = 0; i < (n + 1) / 2; i++) {
        /* Tricomi's initial guess is close enough for Newton to converge in a few steps
         * for every n in range; iterate a fixed count past convergence for reproducibility. */
        double z = skein_cos(pi * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = z, dz;
            for (k = 2; k <= n; k++) {
                double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16 && it > 2)
                break;
        }
        {
            double p0 = 1.0, p1 = z;
            for (k = 2; k <= n; k++) {
                double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = w[n - 1 - i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    if (n % 2 == 1)
        x[n / 2] = 0.0;
    return SKEIN_OK;
}
