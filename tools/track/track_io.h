/* CSV input/output of the tracking pipeline (host side; allocates). Every reader returns 0,
 * or 2 with a one-line message "FILE: problem" in err (the commands exit 2 with it). */
#ifndef SKEIN_TOOLS_TRACK_IO_H
#define SKEIN_TOOLS_TRACK_IO_H

#include <stdio.h>
#include "skein.h"
#include "skein_track.h"

/* A parsed CSV table of numbers: header names and rows x cols values (NaN if empty). */
typedef struct skein_tool_tcsv {
    int ncol;
    char **names;
    long nrow;
    double *v; /* nrow x ncol */
} skein_tool_tcsv;

int skein_tool_tcsv_read(const char *path, skein_tool_tcsv *t, char *err, size_t errlen);
void skein_tool_tcsv_free(skein_tool_tcsv *t);
/* Column index by any of the '|'-separated names (case-insensitive), or -1. */
int skein_tool_tcsv_col(const skein_tool_tcsv *t, const char *names);

/* Spots: needs id, frame and x,y[,z] or position_x,position_y[,position_z]; quality
 * optional. *spots is malloc'd. */
int skein_tool_read_spots(const char *path, skein_track_spot **spots, long *n, int *has_z,
                          char *err, size_t errlen);

/* Velocity vectors of a links.csv (mid_x, mid_y[, mid_z], vx, vy[, vz][, track_id]). */
int skein_tool_read_vectors(const char *path, skein_track_vec **vec, long *n, int *has_z,
                            char *err, size_t errlen);

/* Boundary points: x, y[, z]. *x, *y, *z malloc'd (z NULL when absent). */
int skein_tool_read_points(const char *path, double **x, double **y, double **z, long *n,
                           char *err, size_t errlen);

/* Spots (ID, FRAME, POSITION_X/Y/Z, QUALITY of every <Spot>) and, if esrc is not NULL,
 * edges (SPOT_SOURCE_ID, SPOT_TARGET_ID of every <Edge>) of a TrackMate XML file. */
int skein_tool_read_trackmate_xml(const char *path, skein_track_spot **spots, long *n,
                                  long **esrc, long **edst, long *ne, char *err, size_t errlen);

/* Writers (to an open stream; the caller commits the atomic file). */
void skein_tool_write_spots(FILE *f, const skein_track_spot *s, long n);
void skein_tool_write_links(FILE *f, const skein_track_spot *s, const skein_track_link *l,
                            long nl, double dt);
/* TrackMate XML (version 3-compatible subset: Model with AllSpots, AllTracks, FilteredTracks,
 * and Settings with the image data, detector and tracker settings), as Fiji's TrackMate
 * "Load a TrackMate file" reads it. lp may be NULL (no tracker settings). */
void skein_tool_write_trackmate_xml(FILE *f, const skein_track_spot *s, long n,
                                    const skein_track_link *l, long nl, double dt,
                                    const char *units, const char *image_name, int width,
                                    int height, int nslices, int nframes, const double cal[3],
                                    double radius, double threshold, int median,
                                    const skein_track_link_params *lp);

#endif
