/* Internal to core/carpet: the axisymmetric boundary-integral solver (carpet_bie.c). */
#ifndef SKEIN_CARPET_BIE_H
#define SKEIN_CARPET_BIE_H

#include "skein_carpet.h"

/* Coupled bodies (nucleus off the axis): GMRES tolerance (relative residual of the coupled
 * system, far below the chi fixed point's 1e-10) and iteration limit of each solve. */
#ifndef SKEIN_CARPET_BIE_GMRES_TOL
#define SKEIN_CARPET_BIE_GMRES_TOL 1e-12
#endif
#ifndef SKEIN_CARPET_BIE_GMRES_MAX
#define SKEIN_CARPET_BIE_GMRES_MAX 400
#endif

/* 1 if these params take the coupled path (BIE, a nucleus, off the axis or bie_coupled). */
int skein_carpet_bie_coupled(const skein_carpet_params *p);

/* Highest azimuthal mode the BIE solves: the filter degree of the wall grid. */
int skein_carpet_bie_modes(const skein_carpet_params *p);

/* Doubles of the per-mode LU factors and forcing matrices. */
size_t skein_carpet_bie_doubles(const skein_carpet_params *p);

/* Rings, quadrature tables, assembly and LU of every mode into c->lu (after the grids are
 * built). SKEIN_ERR_GEOMETRY if the cell is not axisymmetric about x. */
skein_status skein_carpet_bie_init(skein_carpet *c);

/* Tractions of the stress jump (f0..f2 at the wall nodes, per unit area of S) with the
 * nucleus motion; writes c->bfrc, c->bsol, the wall shear -q_t / mu into c->dux.. (before
 * the filter and the normal projection) and the nucleus node forces into c->fx.. */
skein_status skein_carpet_bie_solve(skein_carpet *c, skein_carpet_work *ws, const double *f0, const double *f1,
                                    const double *f2, const double motion[6]);

/* Velocity of the last solution at n points (near-singular quadrature near every surface). */
skein_status skein_carpet_bie_velocity(const skein_carpet *c, size_t n, const double *x, const double *y,
                                       const double *z, double *ux, double *uy, double *uz);

/* Wall shear at n wall points from the interpolated wall traction. */
skein_status skein_carpet_bie_wall_shear(const skein_carpet *c, size_t n, const double *x, const double *y,
                                         const double *z, const double *nx, const double *ny, const double *nz,
                                         double *gx, double *gy, double *gz);

#endif
