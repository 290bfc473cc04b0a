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
 * Topology is optional: points only (then one vertex cell per point is emitted, so ParaView
 * renders the set without a Glyph filter; no cell data then), polylines (n_lines cells, line_offsets[i] = end index into line_conn of cell i,
 * VTK's convention), polygons (same layout in poly_conn/poly_offsets). Cell data arrays
 * have one value (or 3-vector) per cell, lines first then polygons, as VTK orders cells.
 *
 * Time: a frame written while skein_vtk_set_frame_time(t) is in effect carries t (simulated
 * seconds) as the field-data array TimeValue, the name VTK's readers expose as the data
 * set's time. Series of frames are collected with their times in ParaView .pvd files by
 * skein_vtk_pvd_* below. */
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

/* Polygons of a closed ring grid (nr rings of na nodes, node index ring * na + azimuth): a quad
 * between each pair of neighbouring rings and azimuths, then one polygon cap at each pole (the
 * first ring's nodes, the last ring's in reverse order, so both face outward with the quads).
 * conn takes 4 (nr - 1) na + 2 na entries, off (nr - 1) na + 2; returns the polygon count. */
long skein_vtk_ring_polys(long nr, long na, long *conn, long *off);

/* Zero a description (no points, no cells, no arrays). */
void skein_vtk_poly_init(skein_vtk_poly *p);

/* Append a named array; returns 0, or -1 if SKEIN_VTK_MAX_ARRAYS are already used or the
 * component count is not 1 or 3. */
int skein_vtk_add_point_data(skein_vtk_poly *p, const char *name, int components, const double *data);
int skein_vtk_add_cell_data(skein_vtk_poly *p, const char *name, int components, const double *data);

/* The simulated time written as TimeValue into every following frame; NAN stops it (static
 * files such as wall.vtp carry none). Process-wide so the models need not pass t down. */
void skein_vtk_set_frame_time(double t);

/* Write the .vtp file at path (atomic). binary = 1 for base64 binary, 0 for ASCII.
 * Returns 0, or -1 with a one-line message in err ("PATH: reason"). Checks that every
 * connectivity index is in [0, n_points) and offsets are non-decreasing. */
int skein_vtk_write(const char *path, const skein_vtk_poly *p, int binary, char *err, size_t errlen);

/* ParaView collections (.pvd) of a run directory: for every frame series STEM
 * (frames/STEM_NNNNNN.vtp) the file DIR/STEM.pvd lists each frame with its simulated time, and
 * DIR/run.pvd lists every series as one part per timestep (plus the static files such as
 * wall.vtp, repeated at each time), so ParaView opens the whole run as one animation with
 * the simulated time. Rewritten atomically after every frame. Host memory: malloc'ed arrays
 * grow with the frame count (16 bytes per frame and series). */
#define SKEIN_VTK_PVD_MAX_SERIES 8
#define SKEIN_VTK_PVD_STEM_MAX 32

typedef struct skein_vtk_pvd {
    char dir[1024];                 /* the run directory; frames live in dir/frames */
    long n_frames, cap;             /* frames 0..n_frames-1 */
    double *t;                      /* simulated time of each frame */
    int n_series;
    char stem[SKEIN_VTK_PVD_MAX_SERIES][SKEIN_VTK_PVD_STEM_MAX];
    long first[SKEIN_VTK_PVD_MAX_SERIES]; /* first frame index holding that series */
    int n_static;
    char static_name[SKEIN_VTK_PVD_MAX_SERIES][SKEIN_VTK_PVD_STEM_MAX]; /* e.g. wall.vtp */
} skein_vtk_pvd;

/* Start an empty collection for run directory dir (nothing is written yet). */
void skein_vtk_pvd_init(skein_vtk_pvd *c, const char *dir);

/* Record that frame `index` (0, 1, 2, ... in order; an index <= the last one recorded
 * discards the later ones, as --resume does) is at simulated time t, and which series files
 * exist for it. Returns 0, or -1 (out of memory, index beyond the next) with a message. */
int skein_vtk_pvd_add(skein_vtk_pvd *c, long index, double t, char *err, size_t errlen);

/* Rewrite DIR/STEM.pvd for every series and DIR/run.pvd (atomic). Returns 0, or -1 with
 * "PATH: reason" in err. */
int skein_vtk_pvd_write(skein_vtk_pvd *c, char *err, size_t errlen);

/* On --resume: frames 0..last are on disk; their times are series.csv's t (one row per
 * frame). Returns 0, or -1 with a message (missing file, too few rows). */
int skein_vtk_pvd_resume(skein_vtk_pvd *c, const char *series_path, long last, char *err, size_t errlen);

void skein_vtk_pvd_free(skein_vtk_pvd *c);

#endif
