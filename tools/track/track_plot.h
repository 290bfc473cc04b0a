/* Pictures of the tracking pipeline: a minimal PNG encoder (8-bit grey, stored deflate
 * blocks: no compression library needed) and SVG figures with the projection embedded. */
#ifndef SKEIN_TOOLS_TRACK_PLOT_H
#define SKEIN_TOOLS_TRACK_PLOT_H

#include <stdio.h>
#include "skein.h"
#include "skein_track.h"

/* Encode a grey image (values scaled between their min and max to 0..255) as PNG into a
 * malloc'd buffer; returns its length, 0 on failure. */
size_t skein_tool_png_grey(const float *img, int nx, int ny, unsigned char **out);

/* Write PNG to a stream. Returns 0 or -1. */
int skein_tool_png_write(FILE *f, const float *img, int nx, int ny);

/* SVG: the projection (nx x ny pixels of size cal) with tracks (polylines per track). */
void skein_tool_svg_tracks(FILE *f, const float *img, int nx, int ny, const double cal[2],
                           const skein_track_spot *s, const skein_track_link *l, long nl);

/* SVG: the projection with the interpolated field (arrows at grid nodes with cnt > 0,
 * length scaled so the median speed spans 0.8 grid cells), and the fitted ellipse and
 * window if ell is not NULL. img may be NULL (then the extent is w x h physical units). */
void skein_tool_svg_field(FILE *f, const float *img, int nx, int ny, const double cal[2],
                          double w, double h, const double *gx, const double *gy,
                          const double *gvx, const double *gvy, const long *cnt, long nn,
                          double spacing, const skein_track_frame *fr, double window);

#endif
