/* Shared pieces of `skein track`: the options and the output helpers its stages use
 * (cmd_track.c: options, detect, link, the pipeline; track_flow_stage.c: flow). */
#ifndef SKEIN_TOOLS_TRACK_CMD_H
#define SKEIN_TOOLS_TRACK_CMD_H

#include <stddef.h>
#include <stdio.h>
#include "skein_track.h"
#include "fileio.h"

enum { SKEIN_TOOL_GRID_BOXES = 0, SKEIN_TOOL_GRID_GROW = 1 };

typedef struct skein_tool_track_opts {
    double radius, threshold;
    int have_radius, have_threshold, median, channel, is3d;
    double pixel_size, z_step, frame_interval;
    skein_track_link_params lp;
    int have_max_link, linker_nn;
    const char *boundary;
    double post[2];
    int have_post;
    double grid, interp_radius, window, max_curl;
    int grid_rule; /* SKEIN_TOOL_GRID_BOXES (the paper's rule) or SKEIN_TOOL_GRID_GROW */
    long min_vectors;
    int bins, slab_side, threads;
    const char *out;
    const char *input;
} skein_tool_track_opts;

/* The picture behind field.svg (NULL img: no projection, extent from the grid). */
typedef struct skein_tool_track_picture {
    const float *img;
    int nx, ny;
    double cal[3];
    const char *unit;
} skein_tool_track_picture;

/* Defaults (grid: boxes of 5 um kept with >= 30 vectors), parsing from argv[first]
 * (0 or the exit code, with a message) and the usage-error message (returns exit 2). */
void skein_tool_track_opts_default(skein_tool_track_opts *o);
int skein_tool_track_parse(int argc, char **argv, int first, skein_tool_track_opts *o);
int skein_tool_track_usage(const char *fmt, const char *a, const char *b);

/* A table of options taking one double at a byte offset of the options struct. */
typedef struct skein_tool_num_opt {
    const char *name;
    size_t off;
    int positive; /* 1: > 0 required, 0: >= 0 (track) or any (synth) */
} skein_tool_num_opt;

/* The entry of T[0..n) named a, or NULL. */
const skein_tool_num_opt *skein_tool_num_opt_find(const skein_tool_num_opt *T, size_t n,
                                                  const char *a);
/* The double the entry designates in opts. */
double *skein_tool_num_opt_field(void *opts, const skein_tool_num_opt *e);

/* Opens DIR/name (or name when dir is NULL) atomically; NULL with a message. */
FILE *skein_tool_track_open(skein_tool_afile *af, const char *dir, const char *name);
/* Commits; 0 or SKEIN_EXIT_RUNTIME with a message. */
int skein_tool_track_commit(skein_tool_afile *af);

/* The flow stage: grid (the paper's boxes or the growing radius), cell frame, bins,
 * summary lines, grid.csv, bins.csv, field.svg in dir. 0 or the exit code. */
int skein_tool_track_flow(const skein_tool_track_opts *o, const skein_track_vec *v, long nv, int has_z,
                          const skein_tool_track_picture *pic, FILE *summary, const char *dir);

#endif
