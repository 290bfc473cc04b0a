/* Restarted GMRES: solves nonsymmetric systems to the requested true residual (checked
 * against an LU solve), restarts when n > SKEIN_GMRES_RESTART, right preconditioning cuts
 * the iteration count, reports non-convergence and bad arguments, is bit-reproducible. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>
#include "skein.h"
#include "skein_la.h"
#include "skein_test.h"

#define N 300

static double A[N * N], LU[N * N], b[N], x[N], xr[N], work[SKEIN_GMRES_WORK_DOUBLES(N)];
static int ipiv[N];

static unsigned long seed = 3;
static double urand(void)
{
    seed = seed * 6364136223846793005UL + 1442695040888963407UL;
    return (double)(seed >> 11) / 9007199254740992.0 - 0.5;
}

/* A = D + E: D a diagonal spread over [1, scale], E small random nonsymmetric. */
static void build(double scale)
{
    int i, j;
    seed = 3;
    for (j = 0; j < N; j++)
        for (i = 0; i < N; i++)
            A[(size_t)j * N + i] = 0.4 * urand() / sqrt((double)N) * (1.0 + (scale - 1.0) * i / (N - 1.0)) +
                                   (i == j ? 1.0 + (scale - 1.0) * i / (N - 1.0) : 0.0);
    for (i = 0; i < N; i++)
        b[i] = urand();
}

static skein_status apply_a(void *ctx, const double *in, double *out)
{
    (void)ctx;
    skein_la_dgemv(0, N, N, 1.0, A, N, in, 0.0, out);
    return SKEIN_OK;
}

static skein_status jacobi(void *ctx, const double *in, double *out)
{
    int i;
    (void)ctx;
    for (i = 0; i < N; i++)
        out[i] = in[i] / A[(size_t)i * N + i];
    return SKEIN_OK;
}

static skein_status failing(void *ctx, const double *in, double *out)
{
    (void)ctx; (void)in; (void)out;
    return SKEIN_ERR_PORT;
}

static double true_residual(void)
{
    static double r[N];
    int i;
    apply_a(NULL, x, r);
    for (i = 0; i < N; i++)
        r[i] = b[i] - r[i];
    return skein_gmres_norm(N, r) / skein_gmres_norm(N, b);
}

static void solves_to_tolerance(void **state)
{
    skein_gmres_info info;
    int i;
    double e = 0;
    (void)state;
    build(1.0);
    memset(x, 0, sizeof x);
    SKEIN_ASSERT_OK(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, b, x, 1e-12, 1000, work,
                                      sizeof work / sizeof work[0], &info));
    assert_true(info.residual <= 1e-12);
    assert_true(true_residual() <= 1e-12);
    memcpy(LU, A, sizeof A);
    memcpy(xr, b, sizeof b);
    SKEIN_ASSERT_OK(skein_la_dgetrf(N, LU, N, ipiv));
    SKEIN_ASSERT_OK(skein_la_dgetrs(N, 1, LU, N, ipiv, xr, N));
    for (i = 0; i < N; i++)
        e = fmax(e, fabs(x[i] - xr[i]));
    print_message("GMRES(%d) n=%d: %d its, %d restarts, residual %.2e, |x - x_LU| %.2e\n",
                  SKEIN_GMRES_RESTART, N, info.iterations, info.restarts, info.residual, e);
    assert_true(e < 1e-10);
}

static int applications;
static skein_status counting_a(void *ctx, const double *in, double *out)
{
    applications++;
    return apply_a(ctx, in, out);
}

/* TRUST_ESTIMATE saves exactly the confirming operator application and still meets rtol
 * in the true residual (checked here independently). */
static void trusting_the_estimate_saves_one_application(void **state)
{
    skein_gmres_info i0, i1;
    int a0, a1;
    (void)state;
    build(3.0);
    memset(x, 0, sizeof x);
    applications = 0;
    SKEIN_ASSERT_OK(skein_gmres_solve_flags(N, counting_a, NULL, jacobi, NULL, b, x, 1e-10, 1000, work,
                                            sizeof work / sizeof work[0], 0, &i0));
    a0 = applications;
    memcpy(xr, x, sizeof x);
    memset(x, 0, sizeof x);
    applications = 0;
    SKEIN_ASSERT_OK(skein_gmres_solve_flags(N, counting_a, NULL, jacobi, NULL, b, x, 1e-10, 1000, work,
                                            sizeof work / sizeof work[0], SKEIN_GMRES_TRUST_ESTIMATE, &i1));
    a1 = applications;
    print_message("operator applications: %d confirmed, %d trusting the estimate; true residual %.2e\n", a0,
                  a1, true_residual());
    assert_int_equal(i0.iterations, i1.iterations);
    assert_int_equal(a1, a0 - 1);
    assert_memory_equal(x, xr, sizeof x); /* the same iterate, only the confirmation is skipped */
    assert_true(true_residual() <= 1.01e-10);
}

/* |x - xr| / |xr - x0|: the error of a solve from the guess x0 relative to its correction. */
static double correction_error(const double *x0)
{
    double e = 0, c = 0;
    int i;
    for (i = 0; i < N; i++) {
        e += (x[i] - xr[i]) * (x[i] - xr[i]);
        c += (xr[i] - x0[i]) * (xr[i] - x0[i]);
    }
    return sqrt(e / c);
}

/* CORRECTION: from a guess already within rtol ||b|| of the solution the plain solve
 * returns the guess untouched, while CORRECTION resolves the correction to about its
 * reduction factor; a guess within the floor gets exactly one iteration. The LU solve is
 * the reference. */
static void correction_is_resolved_from_a_close_guess(void **state)
{
    static double x0[N];
    skein_gmres_info info;
    double r0;
    int i;
    (void)state;
    build(3.0);
    memcpy(xr, b, sizeof b);
    memcpy(LU, A, sizeof A);
    SKEIN_ASSERT_OK(skein_la_dgetrf(N, LU, N, ipiv));
    SKEIN_ASSERT_OK(skein_la_dgetrs(N, 1, LU, N, ipiv, xr, N));
    for (i = 0; i < N; i++)
        x0[i] = xr[i] * (1.0 + 2e-9 * urand()); /* residual ~ 1e-9 ||b||, below rtol */
    memcpy(x, x0, sizeof x);
    r0 = true_residual();
    assert_true(r0 < 1e-8);
    SKEIN_ASSERT_OK(skein_gmres_solve_flags(N, apply_a, NULL, jacobi, NULL, b, x, 1e-8, 1000, work,
                                            sizeof work / sizeof work[0], SKEIN_GMRES_TRUST_ESTIMATE, &info));
    assert_int_equal(info.iterations, 0);
    assert_true(correction_error(x0) == 1.0);
    memcpy(x, x0, sizeof x);
    SKEIN_ASSERT_OK(skein_gmres_solve_flags(N, apply_a, NULL, jacobi, NULL, b, x, 1e-8, 1000, work,
                                            sizeof work / sizeof work[0],
                                            SKEIN_GMRES_TRUST_ESTIMATE | SKEIN_GMRES_CORRECTION, &info));
    print_message("CORRECTION from a guess at %.2e: %d iterations to %.2e, correction error %.3g (reduction "
                  "%g)\n", r0, info.iterations, true_residual(), correction_error(x0), SKEIN_GMRES_CORRECTION_REDUCTION);
    assert_true(info.iterations >= 1);
    assert_true(correction_error(x0) < 2.0 * SKEIN_GMRES_CORRECTION_REDUCTION);
    /* below the floor (1e-3 rtol ||b||): one iteration, not more */
    for (i = 0; i < N; i++)
        x0[i] = xr[i] * (1.0 + 1e-14 * urand());
    memcpy(x, x0, sizeof x);
    r0 = true_residual();
    SKEIN_ASSERT_OK(skein_gmres_solve_flags(N, apply_a, NULL, jacobi, NULL, b, x, 1e-8, 1000, work,
                                            sizeof work / sizeof work[0],
                                            SKEIN_GMRES_TRUST_ESTIMATE | SKEIN_GMRES_CORRECTION, &info));
    assert_int_equal(info.iterations, 1);
    assert_true(true_residual() < r0);
}

static void restarts_and_preconditioning(void **state)
{
    skein_gmres_info plain, prec;
    (void)state;
    build(1000.0);  /* badly scaled: needs restarts without preconditioning */
    memset(x, 0, sizeof x);
    SKEIN_ASSERT_OK(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, b, x, 1e-10, 5000, work,
                                      sizeof work / sizeof work[0], &plain));
    assert_true(true_residual() <= 1e-10);
    memset(x, 0, sizeof x);
    SKEIN_ASSERT_OK(skein_gmres_solve(N, apply_a, NULL, jacobi, NULL, b, x, 1e-10, 5000, work,
                                      sizeof work / sizeof work[0], &prec));
    assert_true(true_residual() <= 1e-10);
    print_message("scaled system: %d its (%d restarts) plain, %d its with Jacobi\n",
                  plain.iterations, plain.restarts, prec.iterations);
    assert_true(plain.restarts >= 1);
    assert_true(prec.iterations * 3 < plain.iterations);
}

static void reports_failures(void **state)
{
    skein_gmres_info info;
    static double zero[N];
    int i;
    (void)state;
    build(1000.0);
    memset(x, 0, sizeof x);
    assert_int_equal(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, b, x, 1e-12, 5, work,
                                       sizeof work / sizeof work[0], &info), SKEIN_ERR_NO_CONVERGENCE);
    assert_true(info.residual > 1e-12 && info.residual < 1.0);
    assert_int_equal(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, b, x, 1e-12, 5, work, 10, &info),
                     SKEIN_ERR_LIMIT);
    assert_int_equal(skein_gmres_solve(N, failing, NULL, NULL, NULL, b, x, 1e-12, 5, work,
                                       sizeof work / sizeof work[0], &info), SKEIN_ERR_PORT);
    assert_int_equal(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, b, x, 0.0, 5, work,
                                       sizeof work / sizeof work[0], &info), SKEIN_ERR_ARG);
    for (i = 0; i < N; i++)
        x[i] = 1.0;
    SKEIN_ASSERT_OK(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, zero, x, 1e-12, 5, work,
                                      sizeof work / sizeof work[0], &info));
    for (i = 0; i < N; i++)
        assert_true(x[i] == 0.0);
    b[7] = NAN;
    assert_int_equal(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, b, x, 1e-12, 5, work,
                                       sizeof work / sizeof work[0], &info), SKEIN_ERR_NAN);
    assert_true(skein_gmres_work_doubles(N) == SKEIN_GMRES_WORK_DOUBLES(N));
}

static void bit_reproducible(void **state)
{
    static double x1[N];
    (void)state;
    build(30.0);
    memset(x, 0, sizeof x);
    SKEIN_ASSERT_OK(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, b, x, 1e-12, 2000, work,
                                      sizeof work / sizeof work[0], NULL));
    memcpy(x1, x, sizeof x);
    memset(work, 0xff, sizeof work);  /* stale workspace must not matter */
    memset(x, 0, sizeof x);
    SKEIN_ASSERT_OK(skein_gmres_solve(N, apply_a, NULL, NULL, NULL, b, x, 1e-12, 2000, work,
                                      sizeof work / sizeof work[0], NULL));
    assert_memory_equal(x, x1, sizeof x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(solves_to_tolerance),
        cmocka_unit_test(restarts_and_preconditioning),
        cmocka_unit_test(trusting_the_estimate_saves_one_application),
        cmocka_unit_test(correction_is_resolved_from_a_close_guess),
        cmocka_unit_test(reports_failures),
        cmocka_unit_test(bit_reproducible),
    };
    return cmocka_run_group_tests_name("gmres", tests, 0, 0);
}
