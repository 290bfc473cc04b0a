/* Helpers shared by the analysis files (internal to libskein). */
#ifndef SKEIN_ANALYSIS_INTERNAL_H
#define SKEIN_ANALYSIS_INTERNAL_H

#include "skein_analysis.h"

/* Field at surface point x: kernel average of (pos, pv) if pos != NULL, else the bilinear
 * interpolant of g->p (across the poles through the opposite column); tangent-projected. */
skein_status skein_analysis_field_eval(const skein_analysis_grid *g, size_t n, const double *pos,
                                       const double *pv, const double x[3], double out[3]);

/* Index of grid cell (row, col) with col periodic and rows beyond a pole continued across it
 * (column shifted by half a turn): the neighbour rule every grid stencil uses. */
int skein_analysis_grid_cell(const skein_analysis_grid *g, int row, int col);

/* Grid parameters (theta, phi) of surface point x. */
void skein_analysis_param_of(const skein_analysis_grid *g, const double x[3], double *theta,
                             double *phi);

#endif
