/* anchor_arrays.h (benchmarks): the first n anchors of a skein_anchors set as the interleaved
 * position and direction arrays skein_sim_def takes (3 doubles per fiber). */
#ifndef ANCHOR_ARRAYS_H
#define ANCHOR_ARRAYS_H

#include <stddef.h>
#include "skein.h"

static void anchor_arrays(const skein_anchors *a, size_t n, double *pos, double *dir)
{
    size_t i;
    for (i = 0; i < n; i++) {
        pos[3 * i] = a->x[i];
        pos[3 * i + 1] = a->y[i];
        pos[3 * i + 2] = a->z[i];
        dir[3 * i] = a->nx[i];
        dir[3 * i + 1] = a->ny[i];
        dir[3 * i + 2] = a->nz[i];
    }
}

#endif
