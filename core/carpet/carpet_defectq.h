/* Internal to core/carpet: the defect-corrected band limit of the stress jump (carpet_defectq.c). */
#ifndef SKEIN_CARPET_DEFECTQ_H
#define SKEIN_CARPET_DEFECTQ_H

#include "skein_carpet.h"

/* Band-limit ws->fsub[0..2] (fbar at the wall nodes, Cartesian) to degree lmax like
 * skein_quad_ring_filter, with the projection integrals corrected near the +1 point defects
 * of the current polarity (singularity subtraction; docs/carpet.md section 2). Uses ws->dqc,
 * dqp, dqr, fscr. SKEIN_ERR_ARG for lmax outside [0, rings), or the filter's codes. */
skein_status skein_carpet_defect_filter(const skein_carpet *c, skein_carpet_work *ws, int lmax);

#endif
