/* The no-slip wall of a configuration, host side: geometry from [periphery] (the wall
 * quadrature surface = offset x the attachment surface; revolution profiles read from their
 * CSV), and its solver set up (ring-grid FFT direct solve for surfaces of revolution, dense LU
 * for a triaxial ellipsoid that fits SKEIN_MAX_DENSE_WALL_NODES, else GMRES). Used by
 * `skein run` (fiber model) and `skein sample`. */
#ifndef SKEIN_TOOLS_WALL_CFG_H
#define SKEIN_TOOLS_WALL_CFG_H

#include "skein.h"
#include "skein_wall.h"
#include "config.h"

typedef struct skein_tool_wall {
    int present;               /* 0 for shape = none */
    skein_wall_geom *geom;
    skein_wall_solver *solver;
    skein_wall_work *work;
    skein_wall_dense *dense;   /* only for the dense path */
    double *qx, *qy, *qz;      /* a density buffer of SKEIN_MAX_WALL_NODES */
} skein_tool_wall;

/* Build the wall geometry of cfg at `scale` x the [periphery] surface (the wall: scale =
 * offset; the attachment surface: scale = 1). Returns 0, or 2 with a message. */
int skein_tool_wall_geometry(const skein_cfg *cfg, double scale, skein_wall_geom *g, char *err,
                             size_t errlen);

/* Allocate, build and factorise the wall of cfg (nothing for shape = none). Returns 0, 2 (bad
 * input) or 1 (out of memory, solver failure) with a message. */
int skein_tool_wall_prepare(const skein_cfg *cfg, skein_tool_wall *w, char *err, size_t errlen);

void skein_tool_wall_free(skein_tool_wall *w);

#endif
