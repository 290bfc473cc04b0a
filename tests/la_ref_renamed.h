/* la_ref_renamed.h: the plain-C reference dense algebra (port/linalg/la_ref.c) compiled into
 * a test or benchmark under the names ref_*, next to whichever backend libskein.a links, so the
 * two can be compared in one binary. Include once per program. */
#ifndef SKEIN_LA_REF_RENAMED_H
#define SKEIN_LA_REF_RENAMED_H
#include "skein_la.h"
#define skein_la_dgetrf ref_dgetrf
#define skein_la_dgetrs ref_dgetrs
#define skein_la_zgetrf ref_zgetrf
#define skein_la_zgetrs ref_zgetrs
#define skein_la_dgemv ref_dgemv
#define skein_la_dgemm ref_dgemm
skein_status ref_dgetrf(int n, double *a, int lda, int *ipiv);
skein_status ref_dgetrs(int n, int nrhs, const double *a, int lda, const int *ipiv, double *b, int ldb);
skein_status ref_zgetrf(int n, double *a, int lda, int *ipiv);
skein_status ref_zgetrs(int n, int nrhs, const double *a, int lda, const int *ipiv, double *b, int ldb);
void ref_dgemv(int trans, int m, int n, double alpha, const double *a, int lda, const double *x,
               double beta, double *y);
void ref_dgemm(int transa, int transb, int m, int n, int k, double alpha, const double *a, int lda,
               const double *b, int ldb, double beta, double *c, int ldc);
#include "../port/linalg/la_ref.c"
#undef skein_la_dgetrf
#undef skein_la_dgetrs
#undef skein_la_zgetrf
#undef skein_la_zgetrs
#undef skein_la_dgemv
#undef skein_la_dgemm
#endif
