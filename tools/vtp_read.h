/* Reading back the .vtp files tools/vtk.c writes (ASCII or base64 binary with a UInt64
 * header, Float64/Int64 arrays, little-endian), for `skein analyze`. Not a general VTK
 * reader: one Piece, no compression. */
#ifndef SKEIN_TOOLS_VTP_READ_H
#define SKEIN_TOOLS_VTP_READ_H

#include <stddef.h>

#define SKEIN_VTP_MAX_ARRAYS 24

typedef struct skein_tool_vtp_array {
    char name[64];
    int components;
    int where;            /* 0 point data, 1 cell data, 2 points, 3 line connectivity, 4 line offsets, 5 other */
    long count;           /* values (components x tuples) */
    double *data;         /* malloc'ed */
} skein_tool_vtp_array;

typedef struct skein_tool_vtp {
    long n_points, n_lines, n_polys;
    int n_arrays;
    skein_tool_vtp_array arr[SKEIN_VTP_MAX_ARRAYS];
} skein_tool_vtp;

/* Returns 0, -1 if the file does not exist (err set), 2 on a malformed file (err names it). */
int skein_tool_vtp_read(const char *path, skein_tool_vtp *v, char *err, size_t errlen);

/* The array with this name in section `where` (see above), or NULL; *components set. */
const double *skein_tool_vtp_get(const skein_tool_vtp *v, const char *name, int where, int *components,
                                 long *count);

void skein_tool_vtp_free(skein_tool_vtp *v);

#endif
