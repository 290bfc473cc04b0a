/* skein_track_config.h: every compile-time size of the tracking library (libskein_track.a),
 * with its documented default. Overrides as in skein_config.h: -D on the command line, or a
 * user header named by SKEIN_TRACK_USER_CONFIG (included first); presets (SKEIN_PRESET_SMALL)
 * only change defaults. These sizes are independent of the simulator's: a program may link
 * libskein_track.a built with other tracking sizes only if it includes the same values.
 * All consistency checks are at the end of this file. */
#ifndef SKEIN_TRACK_CONFIG_H
#define SKEIN_TRACK_CONFIG_H

#ifdef SKEIN_TRACK_USER_CONFIG
#include SKEIN_TRACK_USER_CONFIG
#endif

/* ---- sizes ------------------------------------------------------------------------------ */

/* Maximum spots handed to one linker call (all frames of a movie). Range 16..16777216.
 * Preset small: 8192, otherwise 262144. Changes the size of skein_track_link_ws. */
/* Preset tiny (a microcontroller-class target): tracking cut to a toy problem (256 spots,
 * 64 frames, 4096 voxels), so the library's structs stay within the preset's 4 MB. */
#if defined(SKEIN_PRESET_TINY)
#ifndef SKEIN_TRACK_MAX_SPOTS
#define SKEIN_TRACK_MAX_SPOTS 256
#endif
#ifndef SKEIN_TRACK_MAX_FRAMES
#define SKEIN_TRACK_MAX_FRAMES 64
#endif
#ifndef SKEIN_TRACK_MAX_VOXELS
#define SKEIN_TRACK_MAX_VOXELS 4096
#endif
#ifndef SKEIN_TRACK_MAX_KERNEL
#define SKEIN_TRACK_MAX_KERNEL 64
#endif
#ifndef SKEIN_TRACK_MAX_LINE
#define SKEIN_TRACK_MAX_LINE 256
#endif
#ifndef SKEIN_TRACK_MAX_CANDIDATES
#define SKEIN_TRACK_MAX_CANDIDATES 1024
#endif
#ifndef SKEIN_TRACK_LAP_MAX_ROWS
#define SKEIN_TRACK_LAP_MAX_ROWS 64
#endif
#ifndef SKEIN_TRACK_LAP_MAX_COLS
#define SKEIN_TRACK_LAP_MAX_COLS 128
#endif
#ifndef SKEIN_TRACK_LAP_MAX_CELLS
#define SKEIN_TRACK_LAP_MAX_CELLS 2048
#endif
#ifndef SKEIN_TRACK_MAX_BINS
#define SKEIN_TRACK_MAX_BINS 16
#endif
#endif

#ifndef SKEIN_TRACK_MAX_SPOTS
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_TRACK_MAX_SPOTS 8192
#else
#define SKEIN_TRACK_MAX_SPOTS 262144
#endif
#endif

/* Maximum frame index + 1 (time points of a movie). Range 2..1048576. Default 4096. */
#ifndef SKEIN_TRACK_MAX_FRAMES
#define SKEIN_TRACK_MAX_FRAMES 4096
#endif

/* Maximum voxels of one frame given to the detector (nx*ny*nz). Range 9..268435456.
 * Preset small: 524288 (256x256x8), otherwise 4194304 (512x512x16). Three float images
 * of this size make skein_track_detect_ws. */
#ifndef SKEIN_TRACK_MAX_VOXELS
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_TRACK_MAX_VOXELS 524288
#else
#define SKEIN_TRACK_MAX_VOXELS 4194304
#endif
#endif

/* Maximum Gaussian half-kernel length (taps per side + 1) of the detector. Range 3..65536.
 * Default 1024 (sigma up to ~340 px). */
#ifndef SKEIN_TRACK_MAX_KERNEL
#define SKEIN_TRACK_MAX_KERNEL 1024
#endif

/* Maximum image side (nx, ny and nz each) of the detector's line buffer. Range 3..1048576.
 * Default 8192. */
#ifndef SKEIN_TRACK_MAX_LINE
#define SKEIN_TRACK_MAX_LINE 8192
#endif

/* Maximum candidate pairs of one linking stage (all frame pairs, or all segment pairs).
 * Range 16..268435456. Preset small: 131072, otherwise 1048576. */
#ifndef SKEIN_TRACK_MAX_CANDIDATES
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_TRACK_MAX_CANDIDATES 131072
#else
#define SKEIN_TRACK_MAX_CANDIDATES 1048576
#endif
#endif

/* Largest connected component of one assignment problem: rows (sources), columns
 * (targets) and dense cells (rows x columns). Ranges 1..65536, 1..65536, 1..268435456.
 * Preset small: 512, 1024, 262144; otherwise 2048, 4096, 2097152. */
#ifndef SKEIN_TRACK_LAP_MAX_ROWS
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_TRACK_LAP_MAX_ROWS 512
#else
#define SKEIN_TRACK_LAP_MAX_ROWS 2048
#endif
#endif
#ifndef SKEIN_TRACK_LAP_MAX_COLS
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_TRACK_LAP_MAX_COLS 1024
#else
#define SKEIN_TRACK_LAP_MAX_COLS 4096
#endif
#endif
#ifndef SKEIN_TRACK_LAP_MAX_CELLS
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_TRACK_LAP_MAX_CELLS 262144
#else
#define SKEIN_TRACK_LAP_MAX_CELLS 2097152
#endif
#endif

/* Maximum flow-angle bins along the long axis. Range 1..4096. Default 64. */
#ifndef SKEIN_TRACK_MAX_BINS
#define SKEIN_TRACK_MAX_BINS 64
#endif

/* ---- consistency checks ---------------------------------------------------------------- */
#if SKEIN_TRACK_MAX_SPOTS < 16 || SKEIN_TRACK_MAX_SPOTS > 16777216
#error "skein: SKEIN_TRACK_MAX_SPOTS must be in 16..16777216"
#endif
#if SKEIN_TRACK_MAX_FRAMES < 2 || SKEIN_TRACK_MAX_FRAMES > 1048576
#error "skein: SKEIN_TRACK_MAX_FRAMES must be in 2..1048576"
#endif
#if SKEIN_TRACK_MAX_VOXELS < 9 || SKEIN_TRACK_MAX_VOXELS > 268435456
#error "skein: SKEIN_TRACK_MAX_VOXELS must be in 9..268435456"
#endif
#if SKEIN_TRACK_MAX_KERNEL < 3 || SKEIN_TRACK_MAX_KERNEL > 65536
#error "skein: SKEIN_TRACK_MAX_KERNEL must be in 3..65536"
#endif
#if SKEIN_TRACK_MAX_LINE < 3 || SKEIN_TRACK_MAX_LINE > 1048576
#error "skein: SKEIN_TRACK_MAX_LINE must be in 3..1048576"
#endif
#if SKEIN_TRACK_MAX_CANDIDATES < 16 || SKEIN_TRACK_MAX_CANDIDATES > 268435456
#error "skein: SKEIN_TRACK_MAX_CANDIDATES must be in 16..268435456"
#endif
#if SKEIN_TRACK_LAP_MAX_ROWS < 1 || SKEIN_TRACK_LAP_MAX_ROWS > 65536 || SKEIN_TRACK_LAP_MAX_COLS < 1 || SKEIN_TRACK_LAP_MAX_COLS > 65536
#error "skein: SKEIN_TRACK_LAP_MAX_ROWS and _COLS must be in 1..65536"
#endif
#if SKEIN_TRACK_LAP_MAX_CELLS < 1 || SKEIN_TRACK_LAP_MAX_CELLS > 268435456
#error "skein: SKEIN_TRACK_LAP_MAX_CELLS must be in 1..268435456"
#endif
#if SKEIN_TRACK_MAX_BINS < 1 || SKEIN_TRACK_MAX_BINS > 4096
#error "skein: SKEIN_TRACK_MAX_BINS must be in 1..4096"
#endif

#endif
