/* CSV input/output of the tracking pipeline (host side; allocates). Every reader returns 0,
 * or 2 with a one-line message "FILE: problem" in err (the commands exit 2 with it). */
#ifndef SKEIN_TOOLS_TRACK_IO_H
#define SKEIN_TOOLS_TRACK_IO_H

#include <stdio.h>
#include "skein.h"
#include "skein_track.h"

/* A parsed CSV table of numbers: header names and rows x cols values (NaN if empty or not
 * a number). The comment lines above the header ("# key = value", the provenance skein's
 * stages write) are kept in meta without their "# ", one per line. */
typedef struct skein_tool_tcsv {
    int ncol;
    char **names;
    long nrow;
    double *v; /* nrow x ncol */
    char meta[4096];
} skein_tool_tcsv;

int skein_tool_tcsv_read(const char *path, skein_tool_tcsv *t, char *err, size_t errlen);
void skein_tool_tcsv_free(skein_tool_tcsv *t);
/* Column index by any of the '|'-separated names (case-insensitive), or -1. */
int skein_tool_tcsv_col(const skein_tool_tcsv *t, const char *names);
/* The value of "key = value" in meta (lines "key = value ..."), copied into out; 1 if found. */
int skein_tool_meta_get(const char *meta, const char *key, char *out, size_t outlen);

/* Time and provenance a stage's input carries. */
typedef struct skein_tool_timing {
    double dt;        /* frame interval (s) the file states; 0 when it states none */
    char source[160]; /* where it was found ("FILE header", "FILE POSITION_T column", ...) */
    char meta[4096];  /* the file's provenance lines (tcsv meta) */
} skein_tool_timing;

/* Spots: needs id, frame and x,y[,z] or position_x,position_y[,position_z]; quality
 * optional. The frame interval comes from a "frame_interval = T" header line, else from a
 * POSITION_T (or t_s) column (T = time / frame, which must be the same for every row with
 * frame > 0); tm may be NULL. *spots is malloc'd. */
int skein_tool_read_spots(const char *path, skein_track_spot **spots, long *n, int *has_z,
                          skein_tool_timing *tm, char *err, size_t errlen);

/* Velocity vectors of a links.csv (mid_x, mid_y[, mid_z], vx, vy[, vz][, track_id]) and its
 * provenance (frame_interval of the header; tm may be NULL). */
int skein_tool_read_vectors(const char *path, skein_track_vec **vec, long *n, int *has_z,
                            skein_tool_timing *tm, char *err, size_t errlen);

/* Boundary points: x, y[, z]. *x, *y, *z malloc'd (z NULL when absent). */
int skein_tool_read_points(const char *path, double **x, double **y, double **z, long *n,
                           char *err, size_t errlen);

/* The extra columns of spots.csv. */
typedef struct skein_tool_spot_cols {
    double dt;               /* frame interval (s): POSITION_T = frame x dt */
    double radius;           /* detector radius: RADIUS */
    const double *intensity; /* MEAN_INTENSITY_CH1 per spot, or NULL (empty column) */
    const long *track;       /* TRACK_ID per spot (-1: in no track), or NULL (empty column) */
} skein_tool_spot_cols;

/* Writers (to an open stream; the caller commits the atomic file). meta: provenance lines
 * ("key = value\n"...) written first as "# " comments, or NULL. spots.csv has TrackMate's
 * spot table columns LABEL,ID,TRACK_ID,QUALITY,POSITION_X,POSITION_Y,POSITION_Z,POSITION_T,
 * FRAME,RADIUS,VISIBILITY,MEAN_INTENSITY_CH1. */
void skein_tool_write_spots(FILE *f, const skein_track_spot *s, long n,
                            const skein_tool_spot_cols *c, const char *meta);
void skein_tool_write_links(FILE *f, const skein_track_spot *s, const skein_track_link *l,
                            long nl, double dt, const char *meta);
/* meta lines as "# " comments. */
void skein_tool_write_meta(FILE *f, const char *meta);

#endif
