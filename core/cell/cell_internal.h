/* Kernel-internal helpers shared by the files of the cell model (core/cell/cell*.c). */
#ifndef SKEIN_CELL_INTERNAL_H
#define SKEIN_CELL_INTERNAL_H

#include "skein_cell.h"

/* Record why init failed and return st. */
skein_status skein_cell_record_fault(skein_cell *c, int fault, skein_status st, long index);

/* The wall and its solver (nothing for shape NONE); faults recorded. */
skein_status skein_cell_setup_wall(skein_cell *c, skein_cell_work *w, const skein_cell_params *p);

/* The observables' lattice of flow samples and its centroid. */
skein_status skein_cell_make_samples(skein_cell *c);

/* Anchors and directions of every fiber into w->u.place.an/dr: fixed fibers first, then
 * the placed ones (cell_place.c); faults recorded. */
skein_status skein_cell_place_anchors(skein_cell *c, skein_cell_work *w, const skein_cell_params *p);

/* The deterministic perturbation of straight fibers (the protocol in skein_cell.h). */
void skein_cell_perturb_straight(skein_cell *c);

#endif
