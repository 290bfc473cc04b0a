/* Fiber shapes as bytes for initial-state files (`[fibers] initial_state = FILE`, written by
 * `skein perturb`): a .skc container (tools/checkpoint.h, model name "fibers-initial") whose
 * payload is this header, then `count` skein_fiber structs (skein_fiber.h: anchor, dir,
 * W = X_ssss at the nodes, Q, tension, speed). A run's checkpoint (model "fibers") holds the
 * kernel's cell state instead (skein_cell_save); the reader below takes either. Readers
 * check magic, version, node count and struct sizes, so a foreign or mismatched file is an
 * error, never garbage. */
#ifndef SKEIN_TOOLS_FIBER_STATE_H
#define SKEIN_TOOLS_FIBER_STATE_H

#include <stddef.h>
#include <stdint.h>
#include "skein_fiber.h"

#define SKEIN_FIBER_STATE_MAGIC 0x534b4642u /* "SKFB" */
#define SKEIN_FIBER_STATE_VERSION 2u

typedef struct skein_tool_fiber_state_header {
    uint32_t magic, version;
    int32_t nodes, count;
    uint64_t fiber_bytes;      /* sizeof(skein_fiber) of the writer */
    double t, dt, last_length_error, length;
    int64_t steps, rejected;
    uint64_t flow_bytes;       /* 0 (kept for the layout of version 2 files) */
} skein_tool_fiber_state_header;

/* Header + fibers of an initial-state payload in buf.
 * Returns 0, or 2 with a message. *fibers points into buf. */
int skein_tool_fiber_state_parse(const unsigned char *buf, size_t len,
                                 skein_tool_fiber_state_header *h, const skein_fiber **fibers,
                                 const unsigned char **flow, char *err, size_t errlen);

/* Read the fibers of a .skc file (checkpoint.skc of a run, or an initial-state file).
 * *buf is malloc'ed (free it); *fibers points into it. Returns 0 or 2 with a message. */
int skein_tool_fiber_state_read(const char *path, skein_tool_fiber_state_header *h,
                                const skein_fiber **fibers, unsigned char **buf, char *err,
                                size_t errlen);

/* Write an initial-state file (container model name "fibers-initial"): header (t, dt,
 * steps from h) + fibers, no flow. Returns 0 or -1 with a message. */
int skein_tool_fiber_state_write(const char *path, const skein_tool_fiber_state_header *h,
                                 const skein_fiber *fibers, char *err, size_t errlen);

#endif
