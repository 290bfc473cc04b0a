/* VTK XML PolyData (.vtp) writer, host side, shared by every model (fibers, wall, flow
 * samples, carpet). One call writes one file atomically (tools/fileio.h: temporary name,
 * fsync, rename), so ParaView never sees a torn frame.
 *
 * The caller describes the data in a skein_vtk_poly; nothing is copied or allocated beyond
 * a bounded encode buffer. Arrays are Float64 (points, data) and Int64 (connectivity,
 * offsets), which VTK 9 reads in both formats:
 *   binary = 0: format="ascii", %.17g numbers (exact round trip);
 *   binary = 1: format="binary", base64 of (UInt64 byte count header + raw little-endian
 *               data), header_type="UInt64", one block per array (no compression).
 *
 * Topology is optional: points only (vertices are not emitted; pass lines or polys to get
 * cells), polylines (n_lines cells, line_offsets[i] = end index into line_conn of cell i,
 * VTK's convention), polygons (same layout in poly_conn/poly_offsets). Cell data arrays
 * have one value (or 3-vector) per cell, lines first then polygons, as VTK orders cells. */
#ifndef SKEIN_TOOLS_VTK_H
#define SKEIN_TOOLS_VTK_H

#include <stddef.h>

#define SKEIN_VTK_MAX_ARRAYS 16

typedef struct skein_vtk_array {
    const char *name;      /* XML Name attribute, no quotes or '<' */
    int components;        /* 1 (scalar) or 3 (vector) */
    const double *data;    /* components * count values, interleaved for vectors */
} skein_vtk_array;

typedef struct skein_vtk_poly {
    long n_points;
    const double *points;  /* 3 * n_points, x y z interleaved */

    long n_lines;          /* polylines; 0 = none */
    const long *line_conn; /* point indices, line_offsets[n_lines-1] entries */
    const long *line_offsets; /* cumulative end offsets, n_lines entries */

    long n_polys;          /* polygons; 0 = none */
    const long *poly_conn;
    const long *poly_offsets;

    int n_point_data;
    skein_vtk_array point_data[SKEIN_VTK_MAX_ARRAYS]; /* each n_points entries */
    int n_cell_data;
    skein_vtk_array cell_data[SKEIN_VTK_MAX_ARRAYS];  /* each n_lines + n_polys entries */
} skein_vtk_poly;

/* out[3k..3k+2] = (x[k], y[k], z[k]) for k < n: structure-of-arrays (the core's layout) to the
 * interleaved triples VTK arrays take. */
void skein_vtk_interleave(size_t n, const double *x, const double *y, const double *z, double *out);

/* Zero a description (no points, no cells, no arrays). */
void skein_vtk_poly_init(skein_vtk_poly *p);

/* Append a named array; returns 0, or -1 if SKEIN_VTK_MAX_ARRAYS are already used or the
 * component count is not 1 or 3. */
int skein_vtk_add_point_data(skein_vtk_poly *p, const char *name, int components, const double *data);
int skein_vtk_add_cell_data(skein_vtk_poly *p, const char *name, int components, const double *data);

/* Write the .vtp file at path (atomic). binary = 1 for base64 binary, 0 for ASCII.
 * Returns 0, or -1 with a one-line message in err ("PATH: reason"). Checks that every
 * connectivity index is in [0, n_points) and offsets are non-decreasing. */
int skein_vtk_write(const char *path, const skein_vtk_poly *p, int binary, char *err, size_t errlen);

#endif
