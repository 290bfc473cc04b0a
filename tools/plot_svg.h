/* Tiny SVG line plots (no dependencies): several named series on shared axes with
 * "nice" ticks, a legend, NaN samples skipped (the line breaks there). */
#ifndef SKEIN_TOOLS_PLOT_SVG_H
#define SKEIN_TOOLS_PLOT_SVG_H

#include <stddef.h>

#define SKEIN_PLOT_MAX_SERIES 8

typedef struct skein_tool_plot_series {
    const char *name;
    size_t n;
    const double *x, *y;
    int markers;          /* 1: circles at the samples, 0: a line */
} skein_tool_plot_series;

typedef struct skein_tool_plot {
    const char *title, *xlabel, *ylabel;
    int n_series;
    skein_tool_plot_series s[SKEIN_PLOT_MAX_SERIES];
    int log_y;            /* 1: logarithmic y axis (non-positive values skipped) */
} skein_tool_plot;

/* Write the plot to path (atomically). Returns 0 or -1 with a message. */
int skein_tool_plot_svg(const char *path, const skein_tool_plot *p, char *err, size_t errlen);

#endif
