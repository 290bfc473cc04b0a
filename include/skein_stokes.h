/* skein_stokes.h: free-space Stokes kernels as direct sums, and point forces/torques.
 *
 * Layout: structure of arrays (separate x, y, z arrays). Every kernel ACCUMULATES into the
 * target velocity arrays (u += ...), so several source families can be summed into one
 * buffer; clear it first. Target/source pairs at exactly the same position (r^2 == 0) are
 * skipped: that is how a node's own singular self term is excluded.
 * Threads: each kernel runs skein_port_parallel_for over the TARGETS; each target's sum is
 * one thread's sequential loop over the sources in index order, so the result is
 * bit-identical for any thread count. Kernels may be called from inside parallel_for (they
 * then run serially on the calling thread).
 * Units: positions in length units, forces in force units, mu the dynamic viscosity;
 * velocities come out in length / time. Arrays may not alias the output arrays.
 * Status: SKEIN_OK; SKEIN_ERR_ARG if a pointer is NULL while its count is > 0, or mu <= 0
 * (for the kernels that take mu). nt == 0 or ns == 0 is a no-op returning SKEIN_OK. */
#ifndef SKEIN_STOKES_H
#define SKEIN_STOKES_H

#include <stddef.h>
#include "skein_status.h"

/* Stokeslet (Oseen tensor):  u(t) += sum_s G(t - s) f_s,
 *   G(r) = (I + r r^T / |r|^2) / (8 pi mu |r|).
 * tx,ty,tz,ux,uy,uz: length nt; sx,sy,sz,fx,fy,fz: length ns. */
skein_status skein_stokeslet_sum(size_t nt, const double *tx, const double *ty, const double *tz,
                                 size_t ns, const double *sx, const double *sy, const double *sz,
                                 const double *fx, const double *fy, const double *fz, double mu,
                                 double *ux, double *uy, double *uz);

/* Stresslet / double-layer kernel:
 *   u(t) += sum_s T(r) : (q_s - c_t) (n w)_s,   r = t - s,
 *   [T : q n]_i = -(3 / (4 pi)) r_i (r . q)(r . n) / |r|^5.
 * The caller folds the quadrature weight into the normal: nwx = w_s n_x(s), etc.
 * With n the OUTWARD unit normal of a closed surface and exact quadrature, a constant
 * density q gives u = q at points inside the surface, q/2 on it, 0 outside (the double
 * layer's jump). c (cx,cy,cz: length nt) is an optional per-target density subtracted
 * from every source density before the contraction (singularity subtraction: pass the
 * density at the target's own or nearest wall node); pass cx = cy = cz = NULL for none.
 * Dimensionless (no mu): the double layer of a velocity density is a velocity. */
skein_status skein_stresslet_sum(size_t nt, const double *tx, const double *ty, const double *tz,
                                 size_t ns, const double *sx, const double *sy, const double *sz,
                                 const double *qx, const double *qy, const double *qz,
                                 const double *nwx, const double *nwy, const double *nwz,
                                 const double *cx, const double *cy, const double *cz,
                                 double *ux, double *uy, double *uz);

/* Rotlet (point torque L):  u(t) += sum_s L_s x r / (8 pi mu |r|^3),  r = t - s.
 * tx..uz: length nt; sx..lz: length ns. */
skein_status skein_rotlet_sum(size_t nt, const double *tx, const double *ty, const double *tz,
                              size_t ns, const double *sx, const double *sy, const double *sz,
                              const double *lx, const double *ly, const double *lz, double mu,
                              double *ux, double *uy, double *uz);

/* Reference versions: plain scalar loops, serial, no SIMD hints; for tests and benchmarks
 * only (same arguments and semantics as the fast kernels, results agree to rounding). */
skein_status skein_stokeslet_sum_ref(size_t nt, const double *tx, const double *ty,
                                     const double *tz, size_t ns, const double *sx,
                                     const double *sy, const double *sz, const double *fx,
                                     const double *fy, const double *fz, double mu, double *ux,
                                     double *uy, double *uz);
skein_status skein_stresslet_sum_ref(size_t nt, const double *tx, const double *ty,
                                     const double *tz, size_t ns, const double *sx,
                                     const double *sy, const double *sz, const double *qx,
                                     const double *qy, const double *qz, const double *nwx,
                                     const double *nwy, const double *nwz, const double *cx,
                                     const double *cy, const double *cz, double *ux,
                                     double *uy, double *uz);

/* ---- point forces and torques ([point_force] sections) ------------------------------- */

/* One singular point force (Stokeslet) plus point torque (rotlet) at `position`, active for
 * simulated times t_start <= t < t_end (t_end may be +infinity). */
typedef struct skein_point_force {
    double position[3]; /* length */
    double force[3];    /* force */
    double torque[3];   /* force x length */
    double t_start, t_end;
} skein_point_force;

/* 1 if pf is active at time t (t_start <= t < t_end), else 0. */
int skein_point_force_active(const skein_point_force *pf, double t);

/* u(t_i) += free-space velocity of every point force/torque of pf[0..npf) active at time t.
 * A target exactly at a point force's position gets no contribution from it (r^2 == 0
 * skipped: the singular field is undefined there). SKEIN_ERR_ARG for NULL arrays with
 * non-zero counts or mu <= 0; SKEIN_ERR_LIMIT for npf > SKEIN_MAX_POINT_FORCES. */
skein_status skein_point_force_velocity(size_t npf, const skein_point_force *pf, double t,
                                        double mu, size_t nt, const double *tx,
                                        const double *ty, const double *tz, double *ux,
                                        double *uy, double *uz);

/* Sum of the active forces (3 doubles) at time t; the wall must balance it. */
skein_status skein_point_force_total(size_t npf, const skein_point_force *pf, double t,
                                     double total_force[3]);

#endif
