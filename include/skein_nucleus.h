/* skein_nucleus.h: a rigid no-slip sphere (the nucleus) inside the cell of the fiber model,
 * solved together with the no-slip wall (core/wall/wall_nucleus.c, docs/fibers.md).
 *
 * Representation (Power & Miranda 1987, "Second kind integral equation formulation of Stokes'
 * flows past a particle of arbitrary shape", SIAM J. Appl. Math. 47). The nucleus's flow in
 * the fluid (outside the sphere of centre c, radius a) is the completed exterior double layer
 *   u_N[q](x) = D[q](x) + G(x - c) m + R(x - c) l,
 *   m = (1/a) int q dS,   l = (1/a) int (y - c) x q dS,
 * D the double layer of skein_stokes.h (n outward from the nucleus, into the fluid),
 * G(r) m = (I + r r/|r|^2) m / (8 pi |r|) the Stokeslet and R(r) l = l x r / (8 pi |r|^3) the
 * rotlet (viscosity 1: m and l are velocity x length). Its exterior limit on the sphere is
 * -q/2 + PV D[q] + G m + R l: a second-kind operator without null space (the completion
 * supplies the six rigid motions the plain exterior double layer cannot carry). The double
 * layer carries no net force or torque, so the force and torque the held nucleus exerts on
 * the fluid are mu m and mu l; the fluid's force and torque ON the nucleus (about c) are
 *   F = -mu m,   T = -mu l         (skein_nucleus_force).
 *
 * Discretisation: a ring grid on the sphere about the x axis (n_rings Gauss-Legendre nodes in
 * cos(theta) times n_az = 2 n_rings azimuths, the carpet's rule skein_carpet_rings_for_nodes),
 * smooth quadrature with the density at the nearest node subtracted (D[const] = 0 outside a
 * closed surface, so the subtraction is exact and keeps targets near the sphere accurate to
 * O(spacing), and makes the nodes' own exterior limit the subtracted sum: no diagonal term).
 *
 * Coupled solve with the wall (skein_nucleus_solve). Unknowns q_w (wall) and q_n (nucleus):
 *   W q_w + C_wn q_n = -u_w,    N q_n + C_nw q_w = U_body - u_n,
 * W the wall's completed interior operator (skein_wall.h, solved exactly), N the nucleus's
 * operator above, C_wn q_n = u_N[q_n] at the wall nodes, C_nw q_w = D_wall[q_w] at the
 * nucleus nodes (both smooth: the nucleus must not touch the wall). Eliminating q_w leaves the
 * Schur system on the nucleus alone,
 *   (N - C_nw W^-1 C_wn) q_n = U_body - u_n - C_nw W^-1 (-u_w),
 * solved by GMRES from zero (3 n_nucleus unknowns; each iteration one exact wall solve and
 * two smooth cross sums); then q_w = W^-1 (-u_w - C_wn q_n). N is second kind and C_nw W^-1
 * C_wn compact and small (the reflection of the nucleus's flow off a distant wall), so GMRES
 * needs no preconditioner (iterations: docs/validation.md).
 *
 * Determinism: every sum runs over sources in index order per target (targets split over
 * threads by skein_port_parallel_for), GMRES reductions are serial: bit-identical for any
 * thread count. Memory: caller-owned, sized by SKEIN_MAX_NUCLEUS_NODES and
 * SKEIN_MAX_WALL_NODES. Units: lengths of the cell, velocities length/time, mu the dynamic
 * viscosity. */
#ifndef SKEIN_NUCLEUS_H
#define SKEIN_NUCLEUS_H

#include <stddef.h>
#include "skein_config.h"
#include "skein_status.h"
#include "skein_gmres.h"
#include "skein_wall.h"

/* GMRES of the Schur system: relative residual and iteration cap (defaults of setup). */
#define SKEIN_NUCLEUS_GMRES_TOL 1e-12
#define SKEIN_NUCLEUS_GMRES_MAX_ITER 200

typedef struct skein_nucleus {
    double center[3], radius;
    double velocity[3], omega[3]; /* prescribed rigid motion U + omega x (x - c) (setup: 0,
                                     held; tests move it for the drag closed forms) */
    int n_rings, n_az;
    size_t n;                     /* nodes = n_rings n_az */
    double spacing;               /* sqrt(area / n) */
    double gmres_tol;             /* SKEIN_NUCLEUS_GMRES_TOL */
    int gmres_max_iter;           /* SKEIN_NUCLEUS_GMRES_MAX_ITER */
    double x[SKEIN_MAX_NUCLEUS_NODES], y[SKEIN_MAX_NUCLEUS_NODES], z[SKEIN_MAX_NUCLEUS_NODES];
    double w[SKEIN_MAX_NUCLEUS_NODES];  /* quadrature weights (area) */
    /* outward (into the fluid) unit normals times weights */
    double nwx[SKEIN_MAX_NUCLEUS_NODES], nwy[SKEIN_MAX_NUCLEUS_NODES], nwz[SKEIN_MAX_NUCLEUS_NODES];
} skein_nucleus;

/* Scratch of skein_nucleus_solve; never read as results except `last`. */
typedef struct skein_nucleus_work {
    double b[3 * SKEIN_MAX_NUCLEUS_NODES], q[3 * SKEIN_MAX_NUCLEUS_NODES];
    double vx[SKEIN_MAX_WALL_NODES], vy[SKEIN_MAX_WALL_NODES], vz[SKEIN_MAX_WALL_NODES];
    double qx[SKEIN_MAX_WALL_NODES], qy[SKEIN_MAX_WALL_NODES], qz[SKEIN_MAX_WALL_NODES];
    double gmres[SKEIN_GMRES_WORK_DOUBLES(3 * SKEIN_MAX_NUCLEUS_NODES)];
    skein_gmres_info last;        /* the last Schur solve */
    /* operator context of the solve in progress */
    const skein_nucleus *nuc;
    skein_wall_solver *wall;
    skein_wall_work *ww;
} skein_nucleus_work;

/* Grid of about `nodes` nodes (2 r^2, r = skein_carpet_rings_for_nodes(nodes)) on the sphere
 * of centre c and radius a (> 0), held (velocity, omega = 0), GMRES defaults.
 * SKEIN_ERR_ARG for NULL, a <= 0 or non-finite values; SKEIN_ERR_LIMIT for a grid above
 * SKEIN_MAX_NUCLEUS_NODES. */
skein_status skein_nucleus_setup(skein_nucleus *nuc, const double c[3], double a, long nodes);

/* u += u_N[q] (above) at nt targets in the fluid (outside the sphere, or on its nodes: there
 * the exterior limit). q: the density, 3 n doubles blocked (x[0..n), y[n..2n), z[2n..3n)).
 * Targets inside the sphere get a meaningless value (not checked). SKEIN_ERR_ARG for NULL. */
skein_status skein_nucleus_velocity(const skein_nucleus *nuc, const double *q, size_t nt,
                                    const double *tx, const double *ty, const double *tz,
                                    double *ux, double *uy, double *uz);

/* Solve the coupled system above for the velocity the other sources induce at the wall nodes
 * (uwx.., wall->geom->n each; ignored without a wall) and at the nucleus nodes (unx.., n
 * each): the wall density (qwx.., may be NULL without a wall) and the nucleus density qn
 * (3 n blocked). wall may be NULL (free space). ww: the wall solver's scratch (NULL without
 * a wall). w->last gets the GMRES statistics. SKEIN_ERR_ARG for NULL; SKEIN_ERR_STATE for a
 * wall solver not set up; SKEIN_ERR_NO_CONVERGENCE, SKEIN_ERR_NAN, wall statuses. */
skein_status skein_nucleus_solve(const skein_nucleus *nuc, skein_wall_solver *wall,
                                 skein_wall_work *ww, const double *uwx, const double *uwy,
                                 const double *uwz, const double *unx, const double *uny,
                                 const double *unz, double *qwx, double *qwy, double *qwz,
                                 double *qn, skein_nucleus_work *w);

/* Force and torque (about the centre) of the fluid on the nucleus for density q and dynamic
 * viscosity mu: F = -mu m, T = -mu l (above). SKEIN_ERR_ARG for NULL. */
skein_status skein_nucleus_force(const skein_nucleus *nuc, const double *q, double mu,
                                 double force[3], double torque[3]);

/* Shortest distance from p to the sphere's surface (negative inside). */
double skein_nucleus_gap(const skein_nucleus *nuc, const double p[3]);

#endif
