/* elem.h (internal to libskein): the kernel's own elementary functions.
 *
 * Why: IEEE 754 fixes the result of + - * / and sqrt (correctly rounded), but not of exp,
 * log, sin, cos, atan2, pow or cbrt; libm versions, and one libm's run-time variants (glibc
 * picks FMA or SSE2 code paths by CPU), may differ in the last bit, and a bit in the state
 * grows into a different trajectory. These are written with + - * / sqrt, floor, frexp,
 * ldexp and copysign only (all exact or correctly rounded), in an order the source fixes
 * (the build turns off contraction), so they give the same bits on every IEEE machine,
 * compiler and ISA level. They are not correctly rounded: tests/test_elem.c bounds their
 * error against libm (a few ulp over the ranges below); docs/architecture.md lists them.
 *
 * Ranges: skein_sin/skein_cos reduce by pi/2 in three parts, accurate for |x| < 1e5 (beyond,
 * deterministic but with a growing absolute error); skein_exp/log full double range
 * (subnormal inputs to log, results of exp into the subnormal range rounded once by ldexp);
 * skein_pow(x, y) for x > 0 is exp(y log x) (relative error grows like |y log x| ulp) and
 * repeated squaring for integer |y| <= 64; NaN in, NaN out everywhere. */
#ifndef SKEIN_ELEM_H
#define SKEIN_ELEM_H

double skein_exp(double x);
double skein_log(double x);
double skein_sin(double x);
double skein_cos(double x);
double skein_atan(double x);
double skein_atan2(double y, double x);
double skein_asin(double x);  /* |x| <= 1, else NaN */
double skein_acos(double x);  /* |x| <= 1, else NaN */
double skein_sinh(double x);
double skein_cosh(double x);
double skein_pow(double x, double y);
double skein_cbrt(double x);
double skein_hypot(double x, double y);  /* sqrt(x^2 + y^2) without overflow */

#endif
