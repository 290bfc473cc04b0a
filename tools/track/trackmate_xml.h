/* TrackMate XML files (host side; allocates): a reader through expat and the writer of
 * `skein track`'s tracks.xml. Readers return 0, or 2 with "FILE: problem" in err. */
#ifndef SKEIN_TOOLS_TRACKMATE_XML_H
#define SKEIN_TOOLS_TRACKMATE_XML_H

#include <stdio.h>
#include "skein_track.h"

/* What a TrackMate file says besides spots and edges. */
typedef struct skein_tool_tm_info {
    double dt;              /* ImageData timeinterval (s); 0 when absent */
    double cal[3];          /* ImageData pixelwidth, pixelheight, voxeldepth; 0 when absent */
    char unit[32];          /* Model spatialunits ("" when absent) */
    char image[1200];       /* ImageData folder + filename ("" when absent) */
    long n_invisible;       /* spots dropped for VISIBILITY="0" */
    long n_tracks;          /* <Track> elements */
    long n_tracks_filtered; /* tracks not listed in <FilteredTracks> (their edges dropped) */
    int has_filtered;       /* 1 if the file has a <FilteredTracks> element */
} skein_tool_tm_info;

/* Spots (ID, FRAME, POSITION_X/Y/Z, QUALITY of every visible <Spot>: VISIBILITY="0" drops
 * it) and, if esrc is not NULL, the edges (SPOT_SOURCE_ID, SPOT_TARGET_ID) of the tracks
 * listed in <FilteredTracks> (every track when the element is absent) whose two spots are
 * kept. The file is parsed by expat: malformed XML is an error naming the line. info may be
 * NULL. */
int skein_tool_read_trackmate_xml(const char *path, skein_track_spot **spots, long *n,
                                  long **esrc, long **edst, long *ne, skein_tool_tm_info *info,
                                  char *err, size_t errlen);

/* The image and calibration a tracks.xml describes. folder ends with '/' (absolute) and
 * filename is the movie file, or for a folder of TIFFs its first file (TrackMate opens the
 * sequence from it). */
typedef struct skein_tool_tm_image {
    const char *filename, *folder, *units;
    int width, height, nslices, nframes;
    double cal[3], dt;
} skein_tool_tm_image;

/* Detector settings written to tracks.xml. */
typedef struct skein_tool_tm_detector {
    double radius, threshold;
    int median;
} skein_tool_tm_detector;

/* TrackMate XML (version 3-compatible subset: Model with AllSpots, AllTracks,
 * FilteredTracks, and Settings with the image data, detector and tracker settings), as
 * Fiji's TrackMate "Load a TrackMate file" reads it. lp may be NULL (no tracker settings). */
void skein_tool_write_trackmate_xml(FILE *f, const skein_track_spot *s, long n,
                                    const skein_track_link *l, long nl,
                                    const skein_tool_tm_image *im,
                                    const skein_tool_tm_detector *det,
                                    const skein_track_link_params *lp);

/* s with XML's five special characters escaped into out (truncated to outlen). */
void skein_tool_xml_escape(const char *s, char *out, size_t outlen);

#endif
