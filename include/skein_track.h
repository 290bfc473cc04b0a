/* skein_track.h: the experimental tracking pipeline (tracking.md): DoG spot detection as
 * Fiji TrackMate's DoG detector, LAP linking as TrackMate's sparse LAP tracker, a greedy
 * nearest-neighbour 3D linker, velocity vectors, grid interpolation, the cell frame from a
 * direct ellipse fit, flow angle bins, handedness and curl.
 *
 * Units: positions in physical units (um: pixel index x calibration), frames are integer
 * indices, time in seconds (frame interval dt). Images are float arrays, x fastest:
 * img[(z * ny + y) * nx + x]. All work is allocation-free: every buffer is a caller-owned
 * struct whose arrays are sized by the SKEIN_TRACK_* macros of skein_track_config.h (a workspace
 * may be `static`; tools allocate them once on the heap). */
#ifndef SKEIN_TRACK_H
#define SKEIN_TRACK_H

#include "skein_status.h"
#include "skein_config.h" /* SKEIN_MAX_THREADS: the port's worker count */
#include "skein_track_config.h"

/* One detected (or imported) spot. */
typedef struct skein_track_spot {
    long id;        /* unique id (TrackMate's ID when imported) */
    int frame;      /* time point index >= 0 */
    double x, y, z; /* position, physical units (z = 0 in 2D) */
    double quality; /* DoG value at the integer peak (imported: as given, else 0) */
} skein_track_spot;

/* ---- detection ------------------------------------------------------------------------ */

typedef struct skein_track_detect_params {
    double radius;     /* estimated blob radius, physical units, > 0 */
    double threshold;  /* minimum DoG value of a peak */
    int median;        /* 1: 3x3 (3x3x3 in 3D: per plane 3x3) median prefilter */
    int subpixel;      /* 1: quadratic sub-pixel refinement (default) */
    double cal[3];     /* pixel size x, y, z (physical units per pixel), > 0 */
} skein_track_detect_params;

/* radius 1, threshold 0, no median, subpixel on, calibration 1. */
void skein_track_detect_params_default(skein_track_detect_params *p);

/* Scratch of the detector: three float images of SKEIN_TRACK_MAX_VOXELS, a kernel and one
 * line buffer of SKEIN_TRACK_MAX_LINE per port worker (every image side must fit). */
typedef struct skein_track_detect_ws {
    float a[SKEIN_TRACK_MAX_VOXELS]; /* input (median filtered if asked) */
    float b[SKEIN_TRACK_MAX_VOXELS]; /* small Gaussian */
    float c[SKEIN_TRACK_MAX_VOXELS]; /* large Gaussian, then the DoG */
    double kernel[SKEIN_TRACK_MAX_KERNEL];
    double line[SKEIN_MAX_THREADS][SKEIN_TRACK_MAX_LINE];
} skein_track_detect_ws;

/* The two Gaussian sigmas (pixels, after the 0.5 px blur correction) and half kernel lengths
 * (taps -(len-1)..len-1) the detector uses along each axis; for reporting and tests.
 * SKEIN_ERR_ARG on bad params or ndim not 2/3. */
skein_status skein_track_dog_sigmas(const skein_track_detect_params *p, int ndim,
                                    double sig_small[3], double sig_large[3], int half_small[3],
                                    int half_large[3]);

/* Detect spots in one frame. img has nx*ny*nz values (nz = 1 for 2D), it is not modified.
 * On success out[0..*n_out) hold the spots in raster order of their integer peaks, with
 * id = first_id + k and frame = frame. The DoG image (small minus large) is left in ws->c.
 * SKEIN_ERR_ARG: NULL pointer, bad params, nx/ny/nz < 1 (nx, ny >= 3 needed);
 * SKEIN_ERR_LIMIT: nx*ny*nz > SKEIN_TRACK_MAX_VOXELS, a side > SKEIN_TRACK_MAX_LINE, a
 * kernel longer than
 * SKEIN_TRACK_MAX_KERNEL, or more than max_out peaks (out holds the first max_out);
 * SKEIN_ERR_NAN: a non-finite pixel; SKEIN_ERR_PORT from the thread pool. The Gaussian passes
 * run on the port's workers, split over image lines: results are bit-identical for any
 * thread count. */
skein_status skein_track_detect(const skein_track_detect_params *p, const float *img, int nx,
                                int ny, int nz, int frame, long first_id,
                                skein_track_detect_ws *ws, skein_track_spot *out, long max_out,
                                long *n_out);

/* Histogram of the fractional parts of x and y in pixels (pixel-locking check): bins
 * counts over [0,1) (nbins >= 1), hx and hy zeroed first. SKEIN_ERR_ARG on NULL/bad. */
skein_status skein_track_subpixel_histogram(const skein_track_spot *s, long n, const double cal[3],
                                            int nbins, long *hx, long *hy);

/* ---- linking ---------------------------------------------------------------------------- */

typedef struct skein_track_link_params {
    double max_link;          /* frame-to-frame max distance (candidates: d^2 < max_link^2) */
    int gap_closing;          /* 1: close gaps between segments */
    int max_gap_frames;       /* gap closing: target 1..max_gap_frames frames after the end */
    double max_gap_distance;  /* gap closing: d^2 <= max_gap_distance^2 */
    int splitting;            /* 1: allow a segment start to branch off a middle point */
    double splitting_distance;
    int merging;              /* 1: allow a segment end to join a middle point */
    double merging_distance;
    double alt_factor;        /* alternative ("no link") cost factor, TrackMate 1.05 */
    double percentile;        /* segment stage alternative cost percentile, TrackMate 0.9 */
    int min_spots;            /* track filter: keep tracks with >= min_spots spots (0/1: all) */
    int min_frames;           /* track filter: keep tracks spanning >= min_frames frames */
} skein_track_link_params;

/* max_link 15, gap closing off (15, 2), splitting/merging off (15), 1.05, 0.9, no filter. */
void skein_track_link_params_default(skein_track_link_params *p);

/* One link: indices into the spot array given to the linker, source earlier in time. */
typedef struct skein_track_link {
    long source, target;
    double cost;  /* squared distance, as TrackMate's LINK_COST */
    long track;   /* track index 0.. (tracks numbered by their lowest spot index) */
} skein_track_link;

/* Scratch of the linkers. Candidate lists hold at most SKEIN_TRACK_MAX_CANDIDATES pairs
 * per stage; one connected component of an assignment problem has at most
 * SKEIN_TRACK_LAP_MAX_ROWS rows, SKEIN_TRACK_LAP_MAX_COLS columns and
 * SKEIN_TRACK_LAP_MAX_CELLS >= rows x cols dense entries. */
typedef struct skein_track_link_ws {
    long order[SKEIN_TRACK_MAX_SPOTS];     /* spots by frame, within a frame by x (then id) */
    long first[SKEIN_TRACK_MAX_FRAMES + 1];/* order[first[f]..first[f+1]) is frame f */
    long rowmap[SKEIN_TRACK_MAX_SPOTS];
    long colmap[SKEIN_TRACK_MAX_SPOTS];
    long uf[SKEIN_TRACK_MAX_SPOTS];        /* union-find over spots */
    long next[SKEIN_TRACK_MAX_SPOTS];      /* successor in the frame-to-frame graph */
    long prev[SKEIN_TRACK_MAX_SPOTS];
    long head[SKEIN_TRACK_MAX_SPOTS];
    long ctrack[SKEIN_TRACK_MAX_SPOTS];
    unsigned char role[SKEIN_TRACK_MAX_SPOTS]; /* 1 start, 2 end, 4 middle (segments) */
    long csrc[SKEIN_TRACK_MAX_CANDIDATES];
    long cdst[SKEIN_TRACK_MAX_CANDIDATES];
    double ccost[SKEIN_TRACK_MAX_CANDIDATES];
    long cperm[SKEIN_TRACK_MAX_CANDIDATES];
    double csort[SKEIN_TRACK_MAX_CANDIDATES];
    long rowspot[SKEIN_TRACK_MAX_SPOTS];   /* assignment rows and columns -> spot */
    long colspot[SKEIN_TRACK_MAX_SPOTS];
    long cuf[2 * SKEIN_TRACK_MAX_SPOTS];   /* component labelling of rows and columns */
    long nodeord[2 * SKEIN_TRACK_MAX_SPOTS];
    long loc[2 * SKEIN_TRACK_MAX_SPOTS];
    long ncr[2 * SKEIN_TRACK_MAX_SPOTS + 1];  /* rows, columns, candidate offsets per component */
    long ncc[2 * SKEIN_TRACK_MAX_SPOTS + 1];
    long coff[2 * SKEIN_TRACK_MAX_SPOTS + 2];
    long cperm2[SKEIN_TRACK_MAX_CANDIDATES];
    long res[SKEIN_TRACK_LAP_MAX_ROWS];
    long crow[SKEIN_TRACK_LAP_MAX_ROWS];
    long ccol[SKEIN_TRACK_LAP_MAX_COLS];
    double cell[SKEIN_TRACK_LAP_MAX_CELLS];
    double u[SKEIN_TRACK_LAP_MAX_ROWS + 1];
    double v[SKEIN_TRACK_LAP_MAX_COLS + SKEIN_TRACK_LAP_MAX_ROWS + 1];
    double minv[SKEIN_TRACK_LAP_MAX_COLS + SKEIN_TRACK_LAP_MAX_ROWS + 1];
    long p[SKEIN_TRACK_LAP_MAX_COLS + SKEIN_TRACK_LAP_MAX_ROWS + 1];
    long way[SKEIN_TRACK_LAP_MAX_COLS + SKEIN_TRACK_LAP_MAX_ROWS + 1];
    unsigned char used[SKEIN_TRACK_LAP_MAX_COLS + SKEIN_TRACK_LAP_MAX_ROWS + 1];
} skein_track_link_ws;

/* TrackMate's sparse LAP tracker (Jaqaman et al. 2008 as TrackMate 6 implements it):
 * frame f to frame f+1 assignment with cost = squared distance, candidates d^2 < max_link^2,
 * "no link" cost alt_factor x the largest candidate cost of the pair; then, if any of gap
 * closing / splitting / merging is on, one segment assignment whose "no link" cost is
 * alt_factor x the percentile of all its candidate costs. Every assignment is split into
 * connected components and each is solved exactly (shortest augmenting paths, Hungarian).
 * Spots may come in any order; ids must be unique. links[0..*n_links) sorted by source
 * index then target index; track ids are assigned after the track filter.
 * SKEIN_ERR_ARG: NULL, n < 0, a frame < 0, bad parameters, duplicate ids;
 * SKEIN_ERR_LIMIT: n > SKEIN_TRACK_MAX_SPOTS, a frame >= SKEIN_TRACK_MAX_FRAMES, too many
 * candidates, a component too large, or more than max_links links. */
skein_status skein_track_lap_link(const skein_track_link_params *p, const skein_track_spot *s,
                                  long n, skein_track_link_ws *ws, skein_track_link *links,
                                  long max_links, long *n_links);

/* Greedy nearest-neighbour linker (3D tracks): for each frame pair f -> f+1, all candidate
 * pairs with d < max_link are taken in increasing distance (ties: lower source id, then lower
 * target id) and accepted when both ends are still free. Same errors and output as above;
 * only max_link and the track filter of p are used. */
skein_status skein_track_nn_link(const skein_track_link_params *p, const skein_track_spot *s,
                                 long n, skein_track_link_ws *ws, skein_track_link *links,
                                 long max_links, long *n_links);

/* ---- velocity field and flow statistics ------------------------------------------------ */

/* One velocity vector: at the link midpoint, displacement / (frame difference x dt). */
typedef struct skein_track_vec {
    double x, y, z;    /* midpoint */
    double vx, vy, vz; /* physical units per second */
    long track;
} skein_track_vec;

/* vec[k] from links[k]. SKEIN_ERR_ARG: NULL, dt <= 0, a link index out of range or with
 * target frame <= source frame. */
skein_status skein_track_velocities(const skein_track_spot *s, long n_spots,
                                    const skein_track_link *links, long n_links, double dt,
                                    skein_track_vec *vec);

/* Grid interpolation with a growing radius (an option; the paper's rule is the box grid
 * below): node k at (gx[k], gy[k]) averages every vector within radius r0 of
 * it (2D distance); if fewer than min_count vectors lie within r0, the radius grows to the
 * distance of the min_count-th nearest vector (all of them if fewer exist). Outputs per
 * node: mean velocity gvx, gvy, number used cnt and radius used rad. scratch holds n_vec
 * doubles. SKEIN_ERR_ARG on NULL, r0 <= 0, min_count < 1, n_vec < 1. */
skein_status skein_track_grid_interp(const skein_track_vec *vec, long n_vec, const double *gx,
                                     const double *gy, long n_nodes, double r0, long min_count,
                                     double *scratch, double *gvx, double *gvy, long *cnt,
                                     double *rad);

/* The paper's grid rule: box (i, j) covers [x0 + i h, x0 + (i+1) h) x [y0 + j h,
 * y0 + (j+1) h) (i < nx, j < ny, box k = j nx + i, its node at the box centre); cnt[k] is
 * the number of vectors inside, and gvx, gvy their mean velocity if cnt[k] >= min_count,
 * else NaN (the box is dropped: no velocity). Vectors outside every box are ignored.
 * SKEIN_ERR_ARG on NULL, n_vec < 0, nx or ny < 1, h <= 0, non-finite x0/y0, min_count < 1. */
skein_status skein_track_grid_boxes(const skein_track_vec *vec, long n_vec, double x0, double y0,
                                    double h, int nx, int ny, long min_count, double *gvx,
                                    double *gvy, long *cnt);

/* An ellipse: centre, semi-axes a >= b, angle of the a axis from +x (radians, (-pi/2,pi/2]),
 * and the conic A x^2 + B xy + C y^2 + D x + E y + F = 0 (unit norm, in the input frame). */
typedef struct skein_track_ellipse {
    double cx, cy, a, b, angle;
    double conic[6];
} skein_track_ellipse;

/* Direct least-squares ellipse fit (Fitzgibbon 1999, numerically stable form of Halir &
 * Flusser 1998) on points centred at their mean and scaled to unit RMS radius first, so a
 * far off-origin or large ellipse fits as well as a unit one. n >= 5.
 * SKEIN_ERR_ARG: NULL, n < 5, a non-finite coordinate; SKEIN_ERR_GEOMETRY: degenerate input
 * (all points identical, collinear, or no ellipse-constraint eigenvector: the best conic is
 * not an ellipse); SKEIN_ERR_SINGULAR: singular scatter matrix. */
skein_status skein_track_ellipse_fit(const double *x, const double *y, long n,
                                     skein_track_ellipse *e);

/* The cell frame: origin = ellipse centre, e1 = long axis pointing to the posterior pole
 * (the end nearer the user-given posterior point), e2 = e1 rotated by +90 degrees (from +x
 * towards +y), e3 = e1 x e2 = +z. */
typedef struct skein_track_frame {
    skein_track_ellipse ell;
    double e1[2], e2[2];
} skein_track_frame;

/* SKEIN_ERR_ARG: NULL or a posterior point at the centre. */
skein_status skein_track_cell_frame(const skein_track_ellipse *e, double post_x, double post_y,
                                    skein_track_frame *f);

/* Long-axis coordinate s in [-1,1] (s = +1 posterior pole) and transverse t (units of b);
 * returns 1 if the point lies within window x the semi-axes (the ellipse scaled by
 * window, e.g. 0.75), else 0. */
int skein_track_frame_coords(const skein_track_frame *f, double x, double y, double window,
                             double *s, double *t);

/* Statistics of a gridded field in the cell frame. */
typedef struct skein_track_bins {
    int nbins;                                  /* along the long axis, over s in [-w, w] */
    double s_lo[SKEIN_TRACK_MAX_BINS], s_hi[SKEIN_TRACK_MAX_BINS];
    long count[SKEIN_TRACK_MAX_BINS];           /* grid nodes in the bin (inside the window) */
    double v1[SKEIN_TRACK_MAX_BINS], v2[SKEIN_TRACK_MAX_BINS]; /* vector mean, cell frame */
    double theta[SKEIN_TRACK_MAX_BINS];         /* degrees in [0, 90]: angle of the vector
                                                   mean to the long axis (NaN if empty) */
    double theta_all;                           /* same over the whole window */
    double v1_all, v2_all, speed_all;           /* vector mean and mean speed */
    double v2_se;                               /* standard error of v2_all over nodes */
    int handedness;                             /* +1, -1; 0 when |v2_all| <= 3 v2_se or
                                                   1e-9 speed_all (no resolved rotation) */
    double max_curl;                            /* max |dvy/dx - dvx/dy| over window nodes */
    int vortex;                                 /* 1 if max_curl > the threshold given */
} skein_track_bins;

/* Bins the field of a regular grid (nx x ny nodes, x fastest, spacing h, first node at
 * (x0,y0); nodes with cnt == 0 are skipped) within the window. Handedness: the sign of the
 * rotation vector component along e1 (towards the posterior pole), right-hand rule, of a
 * rigid rotation seen in a slab on the +z side of the cell (slab_side = +1) or the -z side
 * (-1): with v = w x r at r = +h e3, v.e2 = -w1 h, so handedness = -sign(v2_all) x
 * slab_side. Curl by central differences between neighbouring valid nodes.
 * SKEIN_ERR_ARG: NULL, nbins outside 1..SKEIN_TRACK_MAX_BINS, window <= 0, h <= 0. */
skein_status skein_track_flow_bins(const skein_track_frame *f, const double *gvx,
                                   const double *gvy, const long *cnt, int nx, int ny, double x0,
                                   double y0, double h, double window, int nbins, int slab_side,
                                   double curl_threshold, skein_track_bins *out);

#endif
