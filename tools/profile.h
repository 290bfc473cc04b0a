/* Reading CSV files of numbers for the stokes tools: surface-of-revolution profiles
 * ("x,r" header) and sample points ("x,y,z" header). */
#ifndef SKEIN_TOOLS_PROFILE_H
#define SKEIN_TOOLS_PROFILE_H

#include <stddef.h>

/* Read a CSV whose first non-empty line is a header of exactly `ncol` comma-separated names
 * equal to names[0..ncol) (case-insensitive, spaces ignored), then rows of ncol numbers.
 * On success returns 0 and *cols (ncol malloc'd arrays, freed with skein_tool_csv_free)
 * and *nrows. On failure returns 2 with a one-line "FILE:LINE: problem" message in err.
 * lines (may be NULL) receives a malloc'd array of the file line of each row. */
int skein_tool_csv_read(const char *path, int ncol, const char *const *names, double **cols,
                        size_t *nrows, int **lines, char *err, size_t errlen);
void skein_tool_csv_free(int ncol, double **cols, int *lines);

#endif
