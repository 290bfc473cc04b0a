/* The kernel's own elementary functions (core/base/elem.c): accuracy against the host libm
 * in ulp over the ranges the kernel uses, and a golden hash of their bits on a fixed input
 * set, which must hold on every build flavour (gcc/clang, any -march, any port): that is
 * what they exist for. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "../core/base/elem.h"
#include "skein_test.h"

static double ulp_of(double r)
{
    int e;
    if (r == 0.0)
        return ldexp(1.0, -1074);
    frexp(r, &e);
    return e - 53 < -1074 ? ldexp(1.0, -1074) : ldexp(1.0, e - 53);
}

/* max error in ulp of the libm result; abs_floor absorbs results near a zero of f, where a
 * relative measure says nothing about the function (sin near k pi: the reduction's
 * absolute error) */
static double err_ulp(double got, double ref, double abs_floor)
{
    double d = fabs(got - ref);
    if (ref != ref)
        return got != got ? 0.0 : 1e300;
    if (d <= abs_floor)
        return 0.0;
    return d / ulp_of(ref);
}

typedef double (*fn1)(double);

static double sweep1(fn1 mine, fn1 ref, double a, double b, int n, double abs_floor)
{
    double worst = 0.0;
    int i;
    for (i = 0; i <= n; i++) {
        double x = a + (b - a) * ((double)i / n), e = err_ulp(mine(x), ref(x), abs_floor);
        if (e > worst)
            worst = e;
    }
    return worst;
}

static double lexp(double x) { return exp(x); }
static double llog(double x) { return log(x); }
static double lsin(double x) { return sin(x); }
static double lcos(double x) { return cos(x); }
static double latan(double x) { return atan(x); }
static double lasin(double x) { return asin(x); }
static double lacos(double x) { return acos(x); }
static double lsinh(double x) { return sinh(x); }
static double lcosh(double x) { return cosh(x); }
static double lcbrt(double x) { return cbrt(x); }
static double mylog10(double x) { return skein_log(pow(10.0, x)); }
static double reflog10(double x) { return log(pow(10.0, x)); }

static void accurate_to_a_few_ulp(void **state)
{
    (void)state;
    /* bounds: the measured worst case (in ulp of the libm result, itself within 1 ulp)
     * rounded up: exp, log, sin, cos, atan 1; asin, acos, sinh, cosh 2; cbrt 3 */
    assert_true(sweep1(skein_exp, lexp, -745.0, 709.7, 200001, 0.0) <= 2.0);
    assert_true(sweep1(skein_exp, lexp, -1.0, 1.0, 200001, 0.0) <= 2.0);
    assert_true(sweep1(skein_log, llog, 1e-3, 10.0, 200001, 0.0) <= 2.0);
    assert_true(sweep1(mylog10, reflog10, -300.0, 300.0, 200001, 0.0) <= 2.0);
    assert_true(sweep1(skein_sin, lsin, -100.0, 100.0, 400001, 1e-17) <= 2.0);
    assert_true(sweep1(skein_cos, lcos, -100.0, 100.0, 400001, 1e-17) <= 2.0);
    assert_true(sweep1(skein_sin, lsin, -1e-3, 1e-3, 100001, 0.0) <= 1.0);
    assert_true(sweep1(skein_atan, latan, -50.0, 50.0, 400001, 0.0) <= 2.0);
    assert_true(sweep1(skein_asin, lasin, -1.0, 1.0, 200001, 0.0) <= 3.0);
    assert_true(sweep1(skein_acos, lacos, -1.0, 1.0, 200001, 0.0) <= 3.0);
    assert_true(sweep1(skein_sinh, lsinh, -30.0, 30.0, 200001, 0.0) <= 3.0);
    assert_true(sweep1(skein_cosh, lcosh, -30.0, 30.0, 200001, 0.0) <= 3.0);
    assert_true(sweep1(skein_cbrt, lcbrt, -1e3, 1e3, 200001, 0.0) <= 4.0);
}

static void two_argument_functions(void **state)
{
    double worst_a = 0.0, worst_p = 0.0, worst_h = 0.0;
    int i, j;
    (void)state;
    for (i = -200; i <= 200; i++)
        for (j = -200; j <= 200; j++) {
            double y = i * 0.0137, x = j * 0.0219 + 1e-3, e;
            e = err_ulp(skein_atan2(y, x), atan2(y, x), 0.0);
            if (e > worst_a)
                worst_a = e;
            e = err_ulp(skein_hypot(x, y), hypot(x, y), 0.0);
            if (e > worst_h)
                worst_h = e;
            if (j > 0) {
                e = err_ulp(skein_pow(x, i * 0.01), pow(x, i * 0.01), 0.0);
                if (e > worst_p)
                    worst_p = e;
            }
        }
    assert_true(worst_a <= 2.0);  /* measured 1 */
    assert_true(worst_h <= 2.0);  /* measured 2 */
    assert_true(worst_p <= 8.0);  /* measured 6 (exp(y log x) for |y log x| up to 3) */
    assert_true(skein_pow(1.7, 5.0) == ((1.7 * 1.7) * (1.7 * 1.7)) * 1.7);  /* squaring */
}

static void special_values(void **state)
{
    (void)state;
    assert_true(skein_exp(0.0) == 1.0 && skein_log(1.0) == 0.0);
    assert_true(skein_exp(1000.0) == HUGE_VAL && skein_exp(-1000.0) == 0.0);
    assert_true(skein_log(0.0) == -HUGE_VAL && isnan(skein_log(-1.0)));
    assert_true(isnan(skein_sin(HUGE_VAL)) && isnan(skein_cos(NAN)));
    assert_true(skein_atan2(0.0, -1.0) == atan2(0.0, -1.0));
    assert_true(skein_atan2(-0.0, -1.0) == atan2(-0.0, -1.0));
    assert_true(skein_atan2(1.0, 0.0) == atan2(1.0, 0.0));
    assert_true(skein_atan2(-1.0, 0.0) == atan2(-1.0, 0.0));
    assert_true(signbit(skein_atan2(-0.0, 1.0)));
    assert_true(isnan(skein_asin(1.5)) && skein_acos(1.0) == 0.0);
    assert_true(skein_cbrt(-27.0) == -3.0 && skein_pow(2.0, -3.0) == 0.125);
    assert_true(skein_hypot(3e300, 4e300) == 5e300 && skein_hypot(0.0, 0.0) == 0.0);
}

/* FNV-1a over the bits of every function on a fixed input set. */
static uint64_t mix(uint64_t h, double v)
{
    unsigned char b[8];
    int k;
    memcpy(b, &v, 8);
    for (k = 0; k < 8; k++)
        h = (h ^ b[k]) * 1099511628211ULL;
    return h;
}

static void same_bits_on_every_build(void **state)
{
    uint64_t h = 1469598103934665603ULL;
    int i;
    (void)state;
    for (i = 0; i < 4000; i++) {
        double x = (i - 2000) * 0.01234567, u = (i % 2001 - 1000) * 1e-3;
        h = mix(h, skein_exp(x * 0.5));
        h = mix(h, skein_log(fabs(x) + 1e-3));
        h = mix(h, skein_sin(x));
        h = mix(h, skein_cos(x));
        h = mix(h, skein_atan2(x, u));
        h = mix(h, skein_asin(u));
        h = mix(h, skein_acos(u));
        h = mix(h, skein_sinh(x * 0.3));
        h = mix(h, skein_cosh(x * 0.3));
        h = mix(h, skein_pow(fabs(x) + 0.5, u * 7.0));
        h = mix(h, skein_cbrt(x));
        h = mix(h, skein_hypot(x, u));
    }
    print_message("elementary-function hash %016llx\n", (unsigned long long)h);
    assert_true(h == 0x2057cf8521c516beULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(accurate_to_a_few_ulp),
        cmocka_unit_test(two_argument_functions),
        cmocka_unit_test(special_values),
        cmocka_unit_test(same_bits_on_every_build),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
