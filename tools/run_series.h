/* series.csv of a run directory as a table of doubles with named columns (header line,
 * comma-separated, "nan" allowed). Used by `skein analyze` and `skein perturb`. */
#ifndef SKEIN_TOOLS_RUN_SERIES_H
#define SKEIN_TOOLS_RUN_SERIES_H

#include <stddef.h>

#define SKEIN_SERIES_MAX_COLS 64

typedef struct skein_tool_series {
    int ncol;
    long nrow;
    char name[SKEIN_SERIES_MAX_COLS][48];
    double *v;            /* nrow x ncol, row-major, malloc'ed */
} skein_tool_series;

/* Returns 0, or 2 with a message (missing or malformed file). */
int skein_tool_series_read(const char *path, skein_tool_series *s, char *err, size_t errlen);

/* Column index by name, -1 if absent. */
int skein_tool_series_col(const skein_tool_series *s, const char *name);

/* Value at (row, column name), NAN if either is absent. */
double skein_tool_series_get(const skein_tool_series *s, long row, const char *name);

void skein_tool_series_free(skein_tool_series *s);

#endif
