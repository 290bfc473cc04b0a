/* skein_config.h: every compile-time size of skein, with its documented default.
 *
 * How to override (first match wins):
 *   1. -DSKEIN_MAX_FIBERS=... on the compiler command line;
 *   2. a user header named by -DSKEIN_USER_CONFIG='"my_skein_config.h"', included first;
 *   3. a preset: make PRESET=small|oocyte|large defines SKEIN_PRESET_SMALL/_OOCYTE/_LARGE;
 *   4. the defaults below (preset "oocyte").
 * Every size here changes the layout of the public structs: objects and libraries built with
 * different sizes must not be mixed (skein_build_info() and checkpoints record them).
 * Runtime counts must be <= these maxima; init functions return SKEIN_ERR_LIMIT otherwise.
 * All consistency checks live at the end of this file, in one place. */
#ifndef SKEIN_CONFIG_H
#define SKEIN_CONFIG_H

#ifdef SKEIN_USER_CONFIG
#include SKEIN_USER_CONFIG
#endif

#if defined(SKEIN_PRESET_SMALL) + defined(SKEIN_PRESET_OOCYTE) + defined(SKEIN_PRESET_LARGE) > 1
#error "skein: define at most one of SKEIN_PRESET_SMALL, SKEIN_PRESET_OOCYTE, SKEIN_PRESET_LARGE"
#endif

/* ---- presets: only supply defaults, each still overridable one by one ---------------- */
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_PRESET_NAME "small"
#ifndef SKEIN_MAX_FIBERS
#define SKEIN_MAX_FIBERS 64
#endif
#ifndef SKEIN_FIBER_NODES
#define SKEIN_FIBER_NODES 64
#endif
#ifndef SKEIN_MAX_WALL_NODES
#define SKEIN_MAX_WALL_NODES 6400
#endif
#ifndef SKEIN_GMRES_RESTART
#define SKEIN_GMRES_RESTART 40
#endif
#elif defined(SKEIN_PRESET_LARGE)
#define SKEIN_PRESET_NAME "large"
#ifndef SKEIN_MAX_FIBERS
#define SKEIN_MAX_FIBERS 10240
#endif
#ifndef SKEIN_FIBER_NODES
#define SKEIN_FIBER_NODES 32
#endif
#ifndef SKEIN_MAX_WALL_NODES
#define SKEIN_MAX_WALL_NODES 12288
#endif
#else
#ifndef SKEIN_PRESET_OOCYTE
#define SKEIN_PRESET_OOCYTE 1
#endif
#define SKEIN_PRESET_NAME "oocyte"
#endif

/* ---- fibers --------------------------------------------------------------------------- */

/* Maximum number of fibers (microtubules) in one simulation. Range 1..1048576.
 * Preset small: 64, oocyte: 3072, large: 10240. Changes struct layout. */
#ifndef SKEIN_MAX_FIBERS
#define SKEIN_MAX_FIBERS 3072
#endif

/* Maximum number of discretisation nodes per fiber (the [fibers] nodes key must be <= this).
 * Range 4..128. Preset small: 64 (room for convergence studies), oocyte/large: 32.
 * Changes struct layout; per-fiber implicit blocks scale with its square. */
#ifndef SKEIN_FIBER_NODES
#define SKEIN_FIBER_NODES 32
#endif

/* ---- wall (periphery) ----------------------------------------------------------------- */

/* Maximum number of quadrature nodes on the no-slip wall. Range 0..262144.
 * Preset small: 6400, oocyte: 8192, large: 12288. Changes struct layout. */
#ifndef SKEIN_MAX_WALL_NODES
#define SKEIN_MAX_WALL_NODES 8192
#endif

/* ---- point forces ---------------------------------------------------------------------- */

/* Maximum number of [point_force] sections (Stokeslets/rotlets). Range 0..4096. Default 16. */
#ifndef SKEIN_MAX_POINT_FORCES
#define SKEIN_MAX_POINT_FORCES 16
#endif

/* ---- solvers --------------------------------------------------------------------------- */

/* GMRES restart length (Krylov vectors kept). Range 2..1000. Default 50 (small: 40).
 * Workspace grows linearly with it (restart x unknowns doubles). */
#ifndef SKEIN_GMRES_RESTART
#define SKEIN_GMRES_RESTART 50
#endif

/* ---- platform -------------------------------------------------------------------------- */

/* Maximum worker threads the port layer may run (the calling thread included). Range 1..1024.
 * Default 64. Results never depend on the thread count actually used. */
#ifndef SKEIN_MAX_THREADS
#define SKEIN_MAX_THREADS 64
#endif

/* ======================================================================================== */
/* Consistency checks: the only place where bad combinations stop the build.               */
/* ======================================================================================== */
#if SKEIN_MAX_FIBERS < 1 || SKEIN_MAX_FIBERS > 1048576
#error "skein: SKEIN_MAX_FIBERS must be in 1..1048576"
#endif
#if SKEIN_FIBER_NODES < 4 || SKEIN_FIBER_NODES > 128
#error "skein: SKEIN_FIBER_NODES must be in 4..128"
#endif
#if SKEIN_MAX_WALL_NODES < 0 || SKEIN_MAX_WALL_NODES > 262144
#error "skein: SKEIN_MAX_WALL_NODES must be in 0..262144"
#endif
#if SKEIN_MAX_POINT_FORCES < 0 || SKEIN_MAX_POINT_FORCES > 4096
#error "skein: SKEIN_MAX_POINT_FORCES must be in 0..4096"
#endif
#if SKEIN_GMRES_RESTART < 2 || SKEIN_GMRES_RESTART > 1000
#error "skein: SKEIN_GMRES_RESTART must be in 2..1000"
#endif
#if SKEIN_MAX_THREADS < 1 || SKEIN_MAX_THREADS > 1024
#error "skein: SKEIN_MAX_THREADS must be in 1..1024"
#endif

/* C99 static assert: a negative array size stops the build with the name in the message. */
#define SKEIN_STATIC_ASSERT(cond, name) typedef char skein_static_assert_##name[(cond) ? 1 : -1]

#endif
