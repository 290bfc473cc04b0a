/* The two dense-algebra backends against each other: the plain-C reference is compiled into
 * this binary under other names, next to whichever backend libskein.a was built with, and
 * both must give the same solutions to 1e-12 on the same random systems. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_la.h"
#include "skein_test.h"

#include "la_ref_renamed.h"

#define N 150

static double lcg(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(*s >> 11) / 9007199254740992.0 - 0.5;
}

static void real_backends_agree(void **state)
{
    static double a[N * N], l1[N * N], l2[N * N], b1[N * 2], b2[N * 2], c1[N * N], c2[N * N];
    int p1[N], p2[N], i;
    unsigned long s = 99;
    (void)state;
    for (i = 0; i < N * N; i++)
        a[i] = lcg(&s) + ((i % (N + 1)) == 0 ? 4.0 : 0.0);
    for (i = 0; i < 2 * N; i++)
        b1[i] = b2[i] = lcg(&s);
    memcpy(l1, a, sizeof a);
    memcpy(l2, a, sizeof a);
    assert_int_equal(skein_la_dgetrf(N, l1, N, p1), SKEIN_OK);
    assert_int_equal(ref_dgetrf(N, l2, N, p2), SKEIN_OK);
    assert_memory_equal(p1, p2, sizeof p1);
    assert_int_equal(skein_la_dgetrs(N, 2, l1, N, p1, b1, N), SKEIN_OK);
    assert_int_equal(ref_dgetrs(N, 2, l2, N, p2, b2, N), SKEIN_OK);
    for (i = 0; i < 2 * N; i++)
        SKEIN_ASSERT_NEAR(b1[i], b2[i], 1e-12 * (1.0 + fabs(b2[i])));
    skein_la_dgemm(0, 1, N, N, N, 1.0, a, N, a, N, 0.0, c1, N);
    ref_dgemm(0, 1, N, N, N, 1.0, a, N, a, N, 0.0, c2, N);
    for (i = 0; i < N * N; i++)
        SKEIN_ASSERT_NEAR(c1[i], c2[i], 1e-12);
}

static void complex_backends_agree(void **state)
{
    static double a[2 * N * N], l1[2 * N * N], l2[2 * N * N], b1[2 * N], b2[2 * N];
    int p1[N], p2[N], i;
    unsigned long s = 5;
    (void)state;
    for (i = 0; i < 2 * N * N; i++)
        a[i] = lcg(&s) + ((i / 2) % (N + 1) == 0 && i % 2 == 0 ? 4.0 : 0.0);
    for (i = 0; i < 2 * N; i++)
        b1[i] = b2[i] = lcg(&s);
    memcpy(l1, a, sizeof a);
    memcpy(l2, a, sizeof a);
    assert_int_equal(skein_la_zgetrf(N, l1, N, p1), SKEIN_OK);
    assert_int_equal(ref_zgetrf(N, l2, N, p2), SKEIN_OK);
    assert_memory_equal(p1, p2, sizeof p1);
    assert_int_equal(skein_la_zgetrs(N, 1, l1, N, p1, b1, N), SKEIN_OK);
    assert_int_equal(ref_zgetrs(N, 1, l2, N, p2, b2, N), SKEIN_OK);
    for (i = 0; i < 2 * N; i++)
        SKEIN_ASSERT_NEAR(b1[i], b2[i], 1e-12 * (1.0 + fabs(b2[i])));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(real_backends_agree),
        cmocka_unit_test(complex_backends_agree),
    };
    return cmocka_run_group_tests_name("linalg backends cross-check", tests, 0, 0);
}
