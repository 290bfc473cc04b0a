/* Checkpoint files (.skc): a fixed little header, the model's state payload and CRC32s.
 *
 * Layout (all integers little-endian on the machines we build for; the endianness marker
 * makes a foreign file an error, not garbage):
 *   offset  size  field
 *   0       8     magic "SKEINCKP"
 *   8       4     format version (SKEIN_CKPT_VERSION)
 *   12      4     endianness marker 0x01020304 as written by the host
 *   16      8x8   build sizes: max_fibers, fiber_nodes, max_wall_nodes, max_point_forces,
 *                 gmres_restart, max_threads, sizeof(double), reserved
 *   80      16    preset name (NUL padded)
 *   96      16    model name (NUL padded)
 *   112     16    port name (posix, null; NUL padded)
 *   128     16    linear-algebra backend (openblas, reference; NUL padded)
 *   144     8     config hash (FNV-1a 64 of the physics part of the resolved config)
 *   152     8     step (accepted steps)
 *   160     8     t (double)
 *   168     8     output index (rows of series.csv after the step-0 row)
 *   176     8     checkpoint index
 *   184     8     series.csv length in bytes at this checkpoint
 *   192     4     CRC32 of those series.csv bytes
 *   196     4     reserved (0)
 *   200     8     payload length
 *   208     4     CRC32 of the payload
 *   212     4     CRC32 of bytes 0..211
 *   216     ...   payload (the model's save_state bytes)
 * Version 2 added the port, the backend and the series CRC (version 1 files are refused).
 * The reader checks what it can alone (CRCs, sizes, t finite and >= 0, counts below 2^53);
 * `skein run --resume` checks the rest against the config, the model and series.csv.
 * Files are written via skein_tool_afile (temporary + rename), so a crash leaves the previous
 * checkpoint intact. */
#ifndef SKEIN_TOOLS_CHECKPOINT_H
#define SKEIN_TOOLS_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>

#define SKEIN_CKPT_VERSION 2u
#define SKEIN_CKPT_HEADER_BYTES 216
/* largest step, index or byte count a checkpoint may record: exact in a double, far above
 * any real run, far below what would make a sparse terabyte file */
#define SKEIN_CKPT_MAX_COUNT 9007199254740992ULL

typedef struct skein_tool_ckpt_info {
    char model[16];
    char port[16];        /* filled by the writer from skein_build_info(); read back */
    char linalg[16];
    uint64_t config_hash;
    uint64_t step;
    double t;
    uint64_t output_index;
    uint64_t checkpoint_index;
    uint64_t series_bytes;
    uint32_t series_crc;  /* CRC32 of series.csv's first series_bytes bytes */
} skein_tool_ckpt_info;

uint32_t skein_tool_crc32(uint32_t crc, const void *data, size_t n);
uint64_t skein_tool_fnv1a64(uint64_t h, const void *data, size_t n);

/* Write atomically. Returns 0, or -1 with a message in err. */
int skein_tool_ckpt_write(const char *path, const skein_tool_ckpt_info *info,
                          const unsigned char *payload, size_t len, char *err, size_t errlen);

/* Read and verify magic, version, endianness, build sizes, preset and both CRCs.
 * On success *payload is malloc'ed (caller frees) and 0 is returned; otherwise 2 with a
 * message naming the file and what is wrong (never undefined behaviour on any input). */
int skein_tool_ckpt_read(const char *path, skein_tool_ckpt_info *info, unsigned char **payload,
                         size_t *len, char *err, size_t errlen);

/* Same from memory (the fuzz harness and tests use it); payload points into buf. */
int skein_tool_ckpt_parse(const char *name, const unsigned char *buf, size_t n,
                          skein_tool_ckpt_info *info, const unsigned char **payload,
                          size_t *len, char *err, size_t errlen);

#endif
