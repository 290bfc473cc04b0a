/* TIFF stacks for the tracking pipeline (libtiff; host side, allocates).
 * Reads ImageJ/Fiji multi-page TIFFs (hyperstack order XYCZT from the ImageDescription
 * "images= channels= slices= frames= spacing= finterval= unit=", pixel size from
 * XResolution) and folders of single-plane (or one z-stack per file) TIFFs sorted by name,
 * one file per frame. 8/16-bit unsigned, 16-bit signed, 32-bit unsigned or float grey, either
 * byte order (libtiff swaps). Errors: 2 with "FILE: problem" in err, among them planes
 * under 3x3 px, over SKEIN_TRACK_MAX_LINE a side or SKEIN_TRACK_MAX_VOXELS pixels (checked
 * before allocating) and non-finite float pixels. */
#ifndef SKEIN_TOOLS_TIFF_H
#define SKEIN_TOOLS_TIFF_H

#include <stddef.h>

typedef struct skein_tool_stack {
    int nx, ny, nz, nt;   /* one channel is kept */
    int channels;         /* channels in the file */
    int bits, sample_float, big_endian;
    double cal[3];        /* pixel size x, y, z (unit per pixel); 1 if unknown */
    double dt;            /* frame interval (s); 0 if unknown */
    int has_cal, has_dt;
    char unit[32];
    char first_file[256]; /* a folder input: the name of its first TIFF ("" for a file) */
    float *data;          /* nt x nz x ny x nx */
} skein_tool_stack;

/* path: a TIFF file or a directory of them. channel: 0-based channel to keep. */
int skein_tool_stack_read(const char *path, int channel, skein_tool_stack *st, char *err,
                          size_t errlen);
void skein_tool_stack_free(skein_tool_stack *st);

/* Pointer to plane (t, z). */
float *skein_tool_stack_plane(const skein_tool_stack *st, int t, int z);

/* Maximum over z of frame t into out (nx x ny). */
void skein_tool_stack_maxproj(const skein_tool_stack *st, int t, float *out);

/* Write nt x nz planes (nx x ny, values clamped and rounded to the bit depth 8 or 16, or
 * stored as float for 32) as an ImageJ hyperstack with calibration. Atomic (temp + rename).
 * Returns 0 or 1 with a message. */
int skein_tool_tiff_write(const char *path, const float *data, int nx, int ny, int nz, int nt,
                          int bits, const double cal[3], double dt, const char *unit, char *err,
                          size_t errlen);

#endif
