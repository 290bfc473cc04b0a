/* skein_la.h: the small dense-algebra interface the core uses (internal to libskein).
 * Two backends, chosen at build time (make LA=openblas|ref): port/linalg/la_openblas.c
 * (OpenBLAS BLAS + LAPACK, pinned to one OpenBLAS thread so results do not depend on its
 * threading) and port/linalg/la_ref.c (plain C99, allocation-free, the bitwise baseline for
 * tiny cores). Conventions are LAPACK's: column-major, leading dimensions, 0-based pivots are
 * NOT used: ipiv holds 1-based row interchanges exactly as dgetrf returns them.
 * Complex matrices are interleaved (re, im) pairs of doubles.
 * Thread safety: every function may be called concurrently on disjoint data. */
#ifndef SKEIN_LA_H
#define SKEIN_LA_H

#include "skein_status.h"

/* LU factorisation with partial pivoting of the n x n matrix a (overwritten by L\U).
 * SKEIN_ERR_ARG for n < 0 or lda < n; SKEIN_ERR_SINGULAR for an exactly zero pivot. */
skein_status skein_la_dgetrf(int n, double *a, int lda, int *ipiv);

/* Solve A X = B with the factors from skein_la_dgetrf; b (n x nrhs, ldb) is overwritten. */
skein_status skein_la_dgetrs(int n, int nrhs, const double *a, int lda, const int *ipiv,
                             double *b, int ldb);

/* Complex versions: a is n x n complex (2*lda*n doubles), b is n x nrhs complex. */
skein_status skein_la_zgetrf(int n, double *a, int lda, int *ipiv);
skein_status skein_la_zgetrs(int n, int nrhs, const double *a, int lda, const int *ipiv,
                             double *b, int ldb);

/* y = alpha op(A) x + beta y, A m x n column-major; trans = 0 for A, 1 for A^T. */
void skein_la_dgemv(int trans, int m, int n, double alpha, const double *a, int lda,
                    const double *x, double beta, double *y);

/* C = alpha op(A) op(B) + beta C, C m x n, op(A) m x k, op(B) k x n; trans flags 0/1. */
void skein_la_dgemm(int transa, int transb, int m, int n, int k, double alpha,
                    const double *a, int lda, const double *b, int ldb, double beta,
                    double *c, int ldc);

#endif
