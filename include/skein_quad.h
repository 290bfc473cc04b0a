/* skein_quad.h: Gauss-Legendre quadrature (core/gauss_legendre.c). */
#ifndef SKEIN_QUAD_H
#define SKEIN_QUAD_H

#include "skein_status.h"

/* n-point Gauss-Legendre nodes (ascending) and weights on [-1, 1], n in 1..4096; Newton on
 * the three-term recurrence from Tricomi's guess, iterated a fixed pattern past convergence
 * (deterministic, ~1e-15 accurate). SKEIN_ERR_ARG for n out of range or NULL arrays. */
skein_status skein_quad_gauss_legendre(int n, double *x, double *w);

#endif
