/* The kernel's own elementary functions (elem.h says why and how accurate). Reductions use
 * fdlibm's split constants (ln 2 and pi/2 in pieces whose products with the reduction
 * integer are exact); the reduced arguments go through Taylor polynomials long enough that
 * truncation is below 1e-18 relative, evaluated by Horner in a fixed order. */
#include <math.h>
#include "elem.h"

/* ln 2 = LN2_HI + LN2_LO, LN2_HI with 32 significant bits (k * LN2_HI exact for |k| < 2^21). */
#define LN2_HI 6.93147180369123816490e-01
#define LN2_LO 1.90821492927058770002e-10
#define INV_LN2 1.44269504088896338700e+00
/* pi/2 = P1 + P2 + P3 (+ 8.5e-32), P1 and P2 with 33 significant bits. */
#define PIO2_1 1.57079632673412561417e+00
#define PIO2_2 6.07710050630396597660e-11
#define PIO2_3 2.02226624871116645580e-21
#define TWO_OVER_PI 6.36619772367581382433e-01
#define PI_HI 3.1415926535897931160e+00
#define PI_LO 1.2246467991473531772e-16
#define SQRT1_2 7.07106781186547524401e-01

/* sum_{n=0}^{len-1} c[n] z^n by Horner from the top. */
static double horner(const double *c, int len, double z)
{
    double p = c[len - 1];
    int n;
    for (n = len - 2; n >= 0; n--)
        p = c[n] + z * p;
    return p;
}

double skein_exp(double x)
{
    /* e^r for |r| <= ln2/2: 1/n!, n = 0..13 (truncation 4e-18). */
    static const double c[14] = {
        1.0, 1.0, 1.0 / 2.0, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0, 1.0 / 720.0, 1.0 / 5040.0,
        1.0 / 40320.0, 1.0 / 362880.0, 1.0 / 3628800.0, 1.0 / 39916800.0, 1.0 / 479001600.0,
        1.0 / 6227020800.0};
    double k, r;
    if (x != x)
        return x;
    if (x > 709.782712893384)
        return HUGE_VAL;
    if (x < -745.2)
        return 0.0;
    k = floor(x * INV_LN2 + 0.5);
    r = (x - k * LN2_HI) - k * LN2_LO;
    return ldexp(horner(c, 14, r), (int)k);
}

double skein_log(double x)
{
    /* log(1+f) = f - s (f - R), s = f / (2 + f), R = sum_{n>=1} 2 s^(2n) / (2n+1):
     * |s| <= 0.172, terms to s^22 (truncation 6e-19 relative). */
    static const double c[11] = {2.0 / 3.0, 2.0 / 5.0, 2.0 / 7.0, 2.0 / 9.0, 2.0 / 11.0,
                                 2.0 / 13.0, 2.0 / 15.0, 2.0 / 17.0, 2.0 / 19.0, 2.0 / 21.0,
                                 2.0 / 23.0};
    double m, f, s, z, R, lm;
    int e;
    if (x != x || x == HUGE_VAL)
        return x;
    if (x == 0.0)
        return -HUGE_VAL;
    if (x < 0.0)
        return (x - x) / (x - x);  /* NaN */
    m = frexp(x, &e);  /* x = m 2^e, m in [1/2, 1) */
    if (m < SQRT1_2) {
        m *= 2.0;
        e--;
    }
    f = m - 1.0;  /* exact (Sterbenz) */
    s = f / (2.0 + f);
    z = s * s;
    R = z * horner(c, 11, z);
    lm = f - s * (f - R);
    return (double)e * LN2_HI + (lm + (double)e * LN2_LO);
}

/* x = k pi/2 + r, |r| <= pi/4 (a little more from rounding); returns k mod 4. */
static int reduce_pio2(double x, double *r)
{
    double k = floor(x * TWO_OVER_PI + 0.5);
    *r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    return (int)(k - 4.0 * floor(k * 0.25));
}

static double sin_kernel(double r)
{
    /* sin r = r (1 + z P(z)), z = r^2, (-1)^n / (2n+1)!, n = 1..8 (truncation 1e-19). */
    static const double c[8] = {-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0,
                                -1.0 / 39916800.0, 1.0 / 6227020800.0, -1.0 / 1307674368000.0,
                                1.0 / 355687428096000.0};
    double z = r * r;
    return r + r * (z * horner(c, 8, z));
}

static double cos_kernel(double r)
{
    /* cos r = 1 - z/2 + z^2 Q(z), (-1)^n / (2n)!, n = 2..9 (truncation 3e-21). */
    static const double c[8] = {1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0,
                                1.0 / 479001600.0, -1.0 / 87178291200.0,
                                1.0 / 20922789888000.0, -1.0 / 6402373705728000.0};
    double z = r * r;
    return 1.0 - (0.5 * z - z * (z * horner(c, 8, z)));
}

double skein_sin(double x)
{
    double r;
    int q;
    if (x != x || x == HUGE_VAL || x == -HUGE_VAL)
        return (x - x) / (x - x);
    if (fabs(x) < 7.45e-9)  /* sin x = x to double precision (x^3/6 below half an ulp) */
        return x;
    q = reduce_pio2(x, &r);
    switch (q) {
    case 0: return sin_kernel(r);
    case 1: return cos_kernel(r);
    case 2: return -sin_kernel(r);
    default: return -cos_kernel(r);
    }
}

double skein_cos(double x)
{
    double r;
    int q;
    if (x != x || x == HUGE_VAL || x == -HUGE_VAL)
        return (x - x) / (x - x);
    q = reduce_pio2(x, &r);
    switch (q) {
    case 0: return cos_kernel(r);
    case 1: return -sin_kernel(r);
    case 2: return -cos_kernel(r);
    default: return sin_kernel(r);
    }
}

double skein_atan(double x)
{
    /* fdlibm's argument table: atan a = atan(c) + atan t with |t| <= 7/16, then
     * atan t = t (1 + z P(z)), (-1)^n / (2n+1), n = 1..23 (truncation 4e-18). */
    static const double hi[4] = {4.63647609000806093515e-01, 7.85398163397448278999e-01,
                                 9.82793723247329054082e-01, 1.57079632679489655800e+00};
    static const double lo[4] = {2.26987774529616870924e-17, 3.06161699786838301793e-17,
                                 1.39033110312309984516e-17, 6.12323399573676603587e-17};
    static const double c[23] = {
        -1.0 / 3.0, 1.0 / 5.0, -1.0 / 7.0, 1.0 / 9.0, -1.0 / 11.0, 1.0 / 13.0, -1.0 / 15.0,
        1.0 / 17.0, -1.0 / 19.0, 1.0 / 21.0, -1.0 / 23.0, 1.0 / 25.0, -1.0 / 27.0, 1.0 / 29.0,
        -1.0 / 31.0, 1.0 / 33.0, -1.0 / 35.0, 1.0 / 37.0, -1.0 / 39.0, 1.0 / 41.0, -1.0 / 43.0,
        1.0 / 45.0, -1.0 / 47.0};
    double a = fabs(x), t, z, p;
    int id;
    if (x != x)
        return x;
    if (a < 0.4375) {
        id = -1;
        t = a;
    } else if (a < 0.6875) {
        id = 0;
        t = (2.0 * a - 1.0) / (2.0 + a);
    } else if (a < 1.1875) {
        id = 1;
        t = (a - 1.0) / (a + 1.0);
    } else if (a < 2.4375) {
        id = 2;
        t = (a - 1.5) / (1.0 + 1.5 * a);
    } else {
        id = 3;
        t = a == HUGE_VAL ? -0.0 : -1.0 / a;
    }
    z = t * t;
    p = t * (z * horner(c, 23, z));
    p = id < 0 ? t + p : hi[id] - ((-lo[id] - p) - t);
    return copysign(p, x);
}

double skein_atan2(double y, double x)
{
    double z;
    if (x != x || y != y)
        return x + y;
    if (y == 0.0) {
        if (signbit(x))
            return copysign(PI_HI, y);
        return y;  /* +-0 */
    }
    if (x == 0.0)
        return copysign(0.5 * PI_HI, y);
    if (fabs(x) == HUGE_VAL) {
        double base = fabs(y) == HUGE_VAL ? 0.25 * PI_HI : 0.0;
        if (x < 0)
            base = fabs(y) == HUGE_VAL ? 0.75 * PI_HI : PI_HI;
        return copysign(base, y);
    }
    if (fabs(y) == HUGE_VAL)
        return copysign(0.5 * PI_HI, y);
    z = skein_atan(fabs(y / x));
    if (x < 0.0)
        z = PI_HI - (z - PI_LO);
    return copysign(z, y);
}

double skein_asin(double x)
{
    if (!(fabs(x) <= 1.0))
        return (x - x) / (x - x);
    return skein_atan2(x, sqrt((1.0 - x) * (1.0 + x)));
}

double skein_acos(double x)
{
    if (!(fabs(x) <= 1.0))
        return (x - x) / (x - x);
    return skein_atan2(sqrt((1.0 - x) * (1.0 + x)), x);
}

double skein_sinh(double x)
{
    /* |x| < 1: x (1 + z S(z)), 1 / (2n+1)!, n = 1..9 (truncation 2e-20); else from exp. */
    static const double c[9] = {1.0 / 6.0, 1.0 / 120.0, 1.0 / 5040.0, 1.0 / 362880.0,
                                1.0 / 39916800.0, 1.0 / 6227020800.0, 1.0 / 1307674368000.0,
                                1.0 / 355687428096000.0, 1.0 / 121645100408832000.0};
    double e;
    if (fabs(x) < 1.0) {
        double z = x * x;
        return x + x * (z * horner(c, 9, z));
    }
    e = skein_exp(fabs(x));
    return copysign(0.5 * e - 0.5 / e, x);
}

double skein_cosh(double x)
{
    double e = skein_exp(fabs(x));
    return 0.5 * e + 0.5 / e;
}

double skein_pow(double x, double y)
{
    if (y == 0.0)
        return 1.0;
    if (x != x || y != y)
        return x + y;
    if (y == floor(y) && fabs(y) <= 64.0) {
        /* repeated squaring: exact operation sequence for a given integer exponent */
        unsigned n = (unsigned)fabs(y);
        double b = x, p = 1.0;
        while (n) {
            if (n & 1u)
                p *= b;
            n >>= 1;
            if (n)
                b *= b;
        }
        return y < 0 ? 1.0 / p : p;
    }
    if (x == 0.0)
        return y > 0 ? 0.0 : HUGE_VAL;
    if (x < 0.0)
        return (x - x) / (x - x);  /* non-integer power of a negative number */
    return skein_exp(y * skein_log(x));
}

double skein_cbrt(double x)
{
    double a = fabs(x), r;
    if (x != x || a == 0.0 || a == HUGE_VAL)
        return x;
    r = skein_exp(skein_log(a) / 3.0);
    r = r - (r * r * r - a) / (3.0 * r * r);  /* one Newton step */
    return copysign(r, x);
}

double skein_hypot(double x, double y)
{
    double a = fabs(x), b = fabs(y), t;
    if (a == HUGE_VAL || b == HUGE_VAL)
        return HUGE_VAL;
    if (x != x || y != y)
        return x + y;
    if (a < b) {
        t = a;
        a = b;
        b = t;
    }
    if (a == 0.0)
        return 0.0;
    t = b / a;
    return a * sqrt(1.0 + t * t);
}
