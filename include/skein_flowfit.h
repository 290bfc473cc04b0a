/* skein_flowfit.h: the rigid-body part of a sampled flow.
 * Given velocities u_i at points x_i with volume weights w_i, the best-fit rigid rotation
 * about centre c minimises sum w |u - Omega x (x - c)|^2, i.e. I Omega = sum w r x u with the
 * inertia-like tensor I = sum w (|r|^2 1 - r r^T), r = x - c (model.md: Omega = I_V^-1 int
 * x cross u dV). The rigid-rotation energy fraction is Omega.I.Omega / sum w |u|^2 (1 for a
 * rigid rotation, 0 for a flow with no net rotation); phi is the angle (degrees, 0..90) of the
 * axis of Omega to the x axis (the cell's long axis). */
#ifndef SKEIN_FLOWFIT_H
#define SKEIN_FLOWFIT_H

#include <stddef.h>
#include "skein_status.h"

typedef struct skein_rigid_fit {
    double omega[3];       /* best-fit angular velocity */
    double fraction;       /* rigid-rotation energy fraction in [0, 1] (nan if the flow is zero) */
    double phi_deg;        /* angle of omega to the x axis, 0..90 (nan if omega = 0) */
    double max_speed;      /* max |u_i| */
    double kinetic;        /* sum w |u|^2 / 2 */
} skein_rigid_fit;

/* SKEIN_ERR_ARG for NULL arrays or n < 3; SKEIN_ERR_SINGULAR if the points are collinear
 * through c (I not invertible). w may be NULL (unit weights). Serial, fixed order. */
skein_status skein_flow_rigid_fit(size_t n, const double *x, const double *y, const double *z,
                                  const double *w, const double *ux, const double *uy,
                                  const double *uz, const double c[3], skein_rigid_fit *out);

/* Angle (degrees, 0..90) between the line along v and the x axis; nan for v = 0. */
double skein_axis_angle_deg(const double v[3]);

#endif
