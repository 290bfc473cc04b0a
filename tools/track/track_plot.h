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

/* SVG: the projection (nx x ny pixels of size cal, unit the length unit) with the tracks
 * (one colour per track), axes in the unit, a scale bar and a title. */
void skein_tool_svg_tracks(FILE *f, const float *img, int nx, int ny, const double cal[2],
                           const char *unit, const skein_track_spot *s, const skein_track_link *l,
                           long nl);

/* What field.svg shows. */
typedef struct skein_tool_field_plot {
    const float *img;  /* projection or NULL (then the extent is w x h physical units) */
    int nx, ny;
    double cal[2];
    const char *unit;  /* length unit ("pixel" when uncalibrated) */
    double w, h;
    const double *gx, *gy, *gvx, *gvy;
    const long *cnt;   /* arrows only at nodes with cnt > 0 (those with tracers) */
    long nn;
    double spacing;    /* grid spacing: the median speed spans 0.8 of it */
    const skein_track_frame *fr; /* fitted ellipse, window, posterior pole; or NULL */
    double window;
    double theta;      /* degrees for the title, NaN: none */
    int handedness;
} skein_tool_field_plot;

/* SVG: the projection with the grid field, axes in the unit, a scale bar, an arrow-length
 * key (a round speed in unit/s), the ellipse, window and posterior pole, theta in the title. */
void skein_tool_svg_field(FILE *f, const skein_tool_field_plot *p);

#endif
