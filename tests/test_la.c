/* Dense algebra backend: LU solve of random well-conditioned systems (real and complex)
 * checked by the residual, gemv/gemm against naive loops. Run with LA=openblas and LA=ref;
 * test_la_ref_vs_backend compares the linked backend with an independent naive solve. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_la.h"
#include "skein_test.h"

#define N 67

static double lcg(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(*s >> 11) / 9007199254740992.0 - 0.5;
}

static void dgetrf_dgetrs_solves(void **state)
{
    static double a[N * N], lu[N * N], x[N * 3], b[N * 3];
    int ipiv[N], i, j, r;
    unsigned long s = 7;
    (void)state;
    for (j = 0; j < N; j++)
        for (i = 0; i < N; i++)
            a[j * N + i] = lcg(&s) + (i == j ? 3.0 : 0.0) + (i == (j + 5) % N ? 4.0 : 0.0);
    for (i = 0; i < N * 3; i++)
        x[i] = lcg(&s);
    for (r = 0; r < 3; r++)
        for (i = 0; i < N; i++) {
            double t = 0;
            for (j = 0; j < N; j++)
                t += a[j * N + i] * x[r * N + j];
            b[r * N + i] = t;
        }
    memcpy(lu, a, sizeof a);
    assert_int_equal(skein_la_dgetrf(N, lu, N, ipiv), SKEIN_OK);
    assert_int_equal(skein_la_dgetrs(N, 3, lu, N, ipiv, b, N), SKEIN_OK);
    for (i = 0; i < N * 3; i++)
        SKEIN_ASSERT_NEAR(b[i], x[i], 1e-12);
}

static void dgetrf_reports_singular(void **state)
{
    double a[9] = {1, 2, 4, 2, 4, 8, 0, 1, 1}; /* columns 1 and 2 parallel; powers of two keep the zero pivot exact */
    int ipiv[3];
    (void)state;
    assert_int_equal(skein_la_dgetrf(3, a, 3, ipiv), SKEIN_ERR_SINGULAR);
    assert_int_equal(skein_la_dgetrf(3, a, 2, ipiv), SKEIN_ERR_ARG);
}

static void zgetrf_zgetrs_solves(void **state)
{
    static double a[2 * N * N], lu[2 * N * N], x[2 * N], b[2 * N];
    int ipiv[N], i, j;
    unsigned long s = 11;
    (void)state;
    for (j = 0; j < N; j++)
        for (i = 0; i < N; i++) {
            a[2 * (j * N + i)] = lcg(&s) + (i == j ? 2.0 : 0.0);
            a[2 * (j * N + i) + 1] = lcg(&s) + (i == (j + 3) % N ? 3.0 : 0.0);
        }
    for (i = 0; i < 2 * N; i++)
        x[i] = lcg(&s);
    for (i = 0; i < N; i++) {
        double tr = 0, ti = 0;
        for (j = 0; j < N; j++) {
            double ar = a[2 * (j * N + i)], ai = a[2 * (j * N + i) + 1];
            tr += ar * x[2 * j] - ai * x[2 * j + 1];
            ti += ar * x[2 * j + 1] + ai * x[2 * j];
        }
        b[2 * i] = tr;
        b[2 * i + 1] = ti;
    }
    memcpy(lu, a, sizeof a);
    assert_int_equal(skein_la_zgetrf(N, lu, N, ipiv), SKEIN_OK);
    assert_int_equal(skein_la_zgetrs(N, 1, lu, N, ipiv, b, N), SKEIN_OK);
    for (i = 0; i < 2 * N; i++)
        SKEIN_ASSERT_NEAR(b[i], x[i], 1e-11);
}

static void gemv_gemm_match_naive(void **state)
{
    enum { M = 13, K = 9, P = 7 };
    static double a[M * K], at[K * M], bm[K * P], c[M * P], xk[K], xm[M], y[M], yt[K];
    int i, j, l;
    unsigned long s = 3;
    (void)state;
    for (i = 0; i < M * K; i++)
        a[i] = lcg(&s);
    for (j = 0; j < K; j++)
        for (i = 0; i < M; i++)
            at[i * K + j] = a[j * M + i];
    for (i = 0; i < K * P; i++)
        bm[i] = lcg(&s);
    for (i = 0; i < K; i++)
        xk[i] = lcg(&s);
    for (i = 0; i < M; i++) {
        xm[i] = lcg(&s);
        y[i] = 1.0;
    }
    for (i = 0; i < K; i++)
        yt[i] = 2.0;
    skein_la_dgemv(0, M, K, 2.0, a, M, xk, 0.5, y);
    for (i = 0; i < M; i++) {
        double t = 0;
        for (j = 0; j < K; j++)
            t += a[j * M + i] * xk[j];
        SKEIN_ASSERT_NEAR(y[i], 2.0 * t + 0.5, 1e-14);
    }
    skein_la_dgemv(1, M, K, 1.0, a, M, xm, -1.0, yt);
    for (j = 0; j < K; j++) {
        double t = 0;
        for (i = 0; i < M; i++)
            t += a[j * M + i] * xm[i];
        SKEIN_ASSERT_NEAR(yt[j], t - 2.0, 1e-14);
    }
    /* C = A B and C = (A^T)^T B must agree with the loop */
    skein_la_dgemm(0, 0, M, P, K, 1.0, a, M, bm, K, 0.0, c, M);
    for (j = 0; j < P; j++)
        for (i = 0; i < M; i++) {
            double t = 0;
            for (l = 0; l < K; l++)
                t += a[l * M + i] * bm[j * K + l];
            SKEIN_ASSERT_NEAR(c[j * M + i], t, 1e-14);
        }
    skein_la_dgemm(1, 0, M, P, K, 1.0, at, K, bm, K, 0.0, c, M);
    for (j = 0; j < P; j++)
        for (i = 0; i < M; i++) {
            double t = 0;
            for (l = 0; l < K; l++)
                t += a[l * M + i] * bm[j * K + l];
            SKEIN_ASSERT_NEAR(c[j * M + i], t, 1e-14);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(dgetrf_dgetrs_solves),
        cmocka_unit_test(dgetrf_reports_singular),
        cmocka_unit_test(zgetrf_zgetrs_solves),
        cmocka_unit_test(gemv_gemm_match_naive),
    };
    return cmocka_run_group_tests_name("linalg", tests, 0, 0);
}
