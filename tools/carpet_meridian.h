/* The meridional stream function of an axisymmetric flow and its recirculating cells
 * (docs/carpet.md section 2, "Meridian output"). On a meridian grid x_i (along the axis of
 * revolution) by rho_j >= 0 (distance from it), with the azimuthal averages u_x, u_rho of the flow, the
 * Stokes stream function  u_x = (1/rho) dpsi/drho, u_rho = -(1/rho) dpsi/dx  is
 *     psi(x, rho) = int_0^rho u_x(x, r) r dr     (psi = 0 on the axis),
 * by the trapezoid rule (second order). 2 pi psi is the volume flux through the disc of
 * radius rho at x, so psi = 0 on a no-slip wall that closes the flow and on a nucleus on the
 * axis. A recirculating cell is a connected region of fluid points of one sign of psi
 * (bounded by the separatrix psi = 0); its centre is the extremum of psi there. Grids are
 * row-major with x fastest: index j nx + i. Pure functions on caller arrays (no I/O). */
#ifndef SKEIN_TOOLS_CARPET_MERIDIAN_H
#define SKEIN_TOOLS_CARPET_MERIDIAN_H

#define SKEIN_MERIDIAN_MAX_CELLS 16

typedef struct skein_meridian_cell {
    int sign;           /* +1: psi > 0 (counter-clockwise in the (x, rho) plane), -1 */
    double x, rho;      /* centre: the extremum of psi, refined by a parabola in each direction */
    double psi;         /* psi at the centre (signed); 2 pi |psi| is the flux the cell turns over */
    double area;        /* meridian area of the cell's grid points (length^2) */
    double circulation; /* int omega_phi dA over the cell, omega_phi = d u_rho/dx - d u_x/drho */
    long points;        /* grid points in the cell */
} skein_meridian_cell;

typedef struct skein_meridian_cells {
    int count;          /* cells kept (see skein_meridian_find_cells), largest |psi| first */
    int dropped;        /* regions of one sign below that, not counted (round-off, fringes) */
    double psi_max;     /* max |psi| over the fluid points */
    double closure;     /* max over x of |psi| at the last rho row / psi_max: the flux that
                         * did not return inside the wall (0 for an exact closed flow) */
    skein_meridian_cell cell[SKEIN_MERIDIAN_MAX_CELLS];
} skein_meridian_cells;

/* psi of the grid (nx >= 2, nr >= 2, rho_j = rmax j / (nr - 1)); ux = 0 at points that are
 * not fluid (inside a held nucleus or beyond the wall the flow is zero). */
void skein_meridian_psi(long nx, long nr, double rmax, const double *ux, double *psi);

/* The cells of psi over the fluid points (fluid[k] != 0). x_i = x0 + (x1 - x0) i / (nx - 1).
 * ux, ur: the azimuthal averages (for the circulation). label: nx nr ints of work (on return
 * the cell index of each point, -1 none or dropped); stack: nx nr longs of work.
 * A region is a cell if its |psi| extremum is >= min_fraction max |psi| and >= psi_floor (an
 * absolute floor: the round-off of a flow without meridional part must not count).
 * Returns 0, or -1 if more than SKEIN_MERIDIAN_MAX_CELLS cells pass min_fraction. */
int skein_meridian_find_cells(long nx, long nr, double x0, double x1, double rmax, const unsigned char *fluid,
                              const double *ux, const double *ur, const double *psi, double min_fraction,
                              double psi_floor, int *label, long *stack, skein_meridian_cells *out);

/* Azimuthal decomposition on one ring about x (the non-axisymmetric flow of an off-axis
 * nucleus): v at na >= 1 azimuths phi_q = phi0 + 2 pi q / na, points (x, rho cos phi_q,
 * rho sin phi_q), Cartesian components; inside a held nucleus the caller passes v = 0 and
 * solid[q] = 1 (the flow extended by the nucleus's zero velocity is continuous and
 * divergence-free, so its azimuthal mean is an exact axisymmetric incompressible flow).
 * mean[3] = (u_x, u_rho, u_phi) averaged over all na azimuths (the m = 0 mode, exact for
 * |m| < na); *dev2 = mean over q of |v_q - the mean rotated to phi_q|^2 (the non-axisymmetric
 * part, so that mean |v|^2 = |mean|^2 + dev2 exactly); *swirl_lo, *swirl_hi = the extremes of
 * u_phi over the azimuths not solid (both 0 if all are). solid may be NULL (none). */
void skein_meridian_ring_mean(int na, double phi0, const double *vx, const double *vy, const double *vz,
                              const unsigned char *solid, double mean[3], double *dev2, double *swirl_lo,
                              double *swirl_hi);

/* The carpet's meridian output (tools/carpet_meridian_out.c): the flow of the last solution
 * of c (a cell of revolution about x) averaged over MERIDIAN_AZIMUTHS azimuths at nx points
 * along x in [-a, a] by about nx b / a points of rho in [0, b], its psi and cells, written to
 * dir/meridian_NNNNNN.vtp (a quad mesh in the plane z = 0, y = rho: psi, velocity
 * (u_x, u_rho, u_phi), meridional_velocity (u_x, u_rho, 0) for stream tracers, fluid, cell,
 * asymmetry), dir/meridian_NNNNNN.csv (the same grid) and dir/meridian_cells_NNNNNN.csv
 * (one row per cell). Returns 0 or -1 with a message. */
struct skein_carpet;
int skein_tool_carpet_meridian_write(const struct skein_carpet *c, long nx, const char *dir, long index, int binary,
                                     char *err, size_t errlen);

#endif
