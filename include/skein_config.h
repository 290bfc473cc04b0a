/* skein_config.h: every compile-time size of skein, with its documented default.
 *
 * How to override (first match wins):
 *   1. -DSKEIN_MAX_FIBERS=... on the compiler command line;
 *   2. a user header named by -DSKEIN_USER_CONFIG='"my_skein_config.h"', included first;
 *   3. a preset: make PRESET=tiny|small|fine|oocyte|large defines SKEIN_PRESET_TINY/_SMALL/..;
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

#if defined(SKEIN_PRESET_SMALL) + defined(SKEIN_PRESET_OOCYTE) + defined(SKEIN_PRESET_LARGE) + \
    defined(SKEIN_PRESET_FINE) + defined(SKEIN_PRESET_TINY) > 1
#error "skein: define at most one of SKEIN_PRESET_TINY, _SMALL, _OOCYTE, _LARGE, _FINE"
#endif

/* ---- presets: only supply defaults, each still overridable one by one ---------------- */
#if defined(SKEIN_PRESET_TINY)
/* A microcontroller-class target (e.g. a Cortex-M7 with 1 to 4 MB of RAM, serial null port):
 * 16 fibers x 24 nodes (the single-fiber flutter case needs 24), a 320-node wall (a sphere's
 * ring grid up to 12 x 24), 2 threads, the carpet, anchor table, analysis and tracking cut to
 * their smallest useful sizes. `skein info` totals every caller-owned struct: <= 4 MiB. Every size
 * is given here (decimal literals: the ABI guard pastes them into a symbol name). */
#define SKEIN_PRESET_NAME "tiny"
#ifndef SKEIN_MAX_FIBERS
#define SKEIN_MAX_FIBERS 16
#endif
#ifndef SKEIN_FIBER_NODES
#define SKEIN_FIBER_NODES 24
#endif
#ifndef SKEIN_MAX_WALL_NODES
#define SKEIN_MAX_WALL_NODES 320
#endif
#ifndef SKEIN_MAX_POINT_FORCES
#define SKEIN_MAX_POINT_FORCES 4
#endif
#ifndef SKEIN_GMRES_RESTART
#define SKEIN_GMRES_RESTART 20
#endif
#ifndef SKEIN_WALL_MAX_RINGS
#define SKEIN_WALL_MAX_RINGS 12
#endif
#ifndef SKEIN_WALL_MAX_AZIMUTH
#define SKEIN_WALL_MAX_AZIMUTH 24
#endif
#ifndef SKEIN_MAX_DENSE_WALL_NODES
#define SKEIN_MAX_DENSE_WALL_NODES 32
#endif
#ifndef SKEIN_WALL_MAX_PROFILE
#define SKEIN_WALL_MAX_PROFILE 128
#endif
#ifndef SKEIN_ANCHOR_TABLE_U
#define SKEIN_ANCHOR_TABLE_U 256
#endif
#ifndef SKEIN_ANCHOR_TABLE_V
#define SKEIN_ANCHOR_TABLE_V 16
#endif
#ifndef SKEIN_MAX_THREADS
#define SKEIN_MAX_THREADS 2
#endif
#ifndef SKEIN_SIM_FMM_MAX_ORDER
#define SKEIN_SIM_FMM_MAX_ORDER 0
#endif
#ifndef SKEIN_MAX_CARPET_NODES
#define SKEIN_MAX_CARPET_NODES 32
#endif
#ifndef SKEIN_MAX_NUCLEUS_NODES
#define SKEIN_MAX_NUCLEUS_NODES 32
#endif
#ifndef SKEIN_CARPET_MAX_UPSAMPLE
#define SKEIN_CARPET_MAX_UPSAMPLE 1
#endif
#ifndef SKEIN_CARPET_MAX_INTERIOR
#define SKEIN_CARPET_MAX_INTERIOR 64
#endif
#ifndef SKEIN_ANALYSIS_MAX_THETA
#define SKEIN_ANALYSIS_MAX_THETA 16
#endif
#ifndef SKEIN_ANALYSIS_MAX_PHI
#define SKEIN_ANALYSIS_MAX_PHI 32
#endif
#ifndef SKEIN_ANALYSIS_MAX_DEFECTS
#define SKEIN_ANALYSIS_MAX_DEFECTS 8
#endif
#ifndef SKEIN_ANALYSIS_MAX_CURVE
#define SKEIN_ANALYSIS_MAX_CURVE 65
#endif
#elif defined(SKEIN_PRESET_SMALL)
#define SKEIN_PRESET_NAME "small"
#ifndef SKEIN_MAX_FIBERS
#define SKEIN_MAX_FIBERS 1024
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
#elif defined(SKEIN_PRESET_FINE)
/* The reference code's finely resolved case: 2000 fibers x 64 nodes in an 8000-node wall
 * (its 7.5 x 4 x 4 ellipsoid example). */
#define SKEIN_PRESET_NAME "fine"
#ifndef SKEIN_MAX_FIBERS
#define SKEIN_MAX_FIBERS 2048
#endif
#ifndef SKEIN_FIBER_NODES
#define SKEIN_FIBER_NODES 64
#endif
#ifndef SKEIN_MAX_WALL_NODES
#define SKEIN_MAX_WALL_NODES 8192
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
 * Preset small: 1024, fine: 2048, oocyte: 3072, large: 10240. Changes struct layout. */
#ifndef SKEIN_MAX_FIBERS
#define SKEIN_MAX_FIBERS 3072
#endif

/* Maximum number of discretisation nodes per fiber (the [fibers] nodes key must be <= this).
 * Range 4..128. Preset small and fine: 64 (convergence studies, the reference code's
 * 64-node case), oocyte/large: 32.
 * Changes struct layout; per-fiber implicit blocks scale with its square. */
#ifndef SKEIN_FIBER_NODES
#define SKEIN_FIBER_NODES 32
#endif

/* ---- wall (periphery) ----------------------------------------------------------------- */

/* Maximum number of quadrature nodes on the no-slip wall. Range 0..262144.
 * Preset small: 6400, fine/oocyte: 8192, large: 12288. Changes struct layout. */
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

/* ---- wall solver (stokes module) ------------------------------------------------------ */

/* Maximum rings (Gauss-Legendre nodes in the meridian) of a wall ring grid. Range 2..512.
 * Preset small: 80, fine/oocyte: 96, large: 112: enough for SKEIN_MAX_WALL_NODES on prolate
 * shapes down to a meridian ratio (circumference / half meridian) of 1, i.e. aspect ratio ~3
 * (an oocyte-sized spheroid 3.75 x 2.79 x 2.79 at 8000 nodes needs 69 rings x 116 azimuths).
 * Changes struct layout; the axisymmetric factor grows like rings^2 x azimuths, but only the
 * part a run's grid uses is touched (static storage pages a run does not touch cost nothing). */
#ifndef SKEIN_WALL_MAX_RINGS
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_WALL_MAX_RINGS 80
#elif defined(SKEIN_PRESET_LARGE)
#define SKEIN_WALL_MAX_RINGS 112
#else
#define SKEIN_WALL_MAX_RINGS 96
#endif
#endif

/* Maximum azimuthal nodes per ring. Range 4..1024. Preset small: 160, fine/oocyte: 192,
 * large: 224 (twice the rings: a sphere's grid is rings x 2 rings; a prolate shape uses more
 * rings and fewer azimuths, skein_wall_ring_grid_ratio). Changes struct layout. */
#ifndef SKEIN_WALL_MAX_AZIMUTH
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_WALL_MAX_AZIMUTH 160
#elif defined(SKEIN_PRESET_LARGE)
#define SKEIN_WALL_MAX_AZIMUTH 224
#else
#define SKEIN_WALL_MAX_AZIMUTH 192
#endif
#endif

/* Maximum wall nodes of the dense-LU wall path (non-axisymmetric shapes, cross-checks).
 * Range 1..16384. Preset small: 768, others 2048. Only sizes skein_wall_dense
 * (72 x nodes^2 bytes: 302 MB at 2048), which only users of that path provide. */
#ifndef SKEIN_MAX_DENSE_WALL_NODES
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_MAX_DENSE_WALL_NODES 768
#else
#define SKEIN_MAX_DENSE_WALL_NODES 2048
#endif
#endif

/* Refinement factor of the near-wall evaluation grid (skein_wall_fine): rings and azimuths
 * of the wall grid are each multiplied by it. Range 1..8. Default 4: a target half a wall
 * spacing from the wall is two fine spacings away. Changes struct layout. */
#ifndef SKEIN_WALL_UPSAMPLE
#define SKEIN_WALL_UPSAMPLE 4
#endif

/* A target closer to the wall than this many wall spacings is evaluated on the fine grid
 * (skein_wall_velocity_near); farther, the wall grid itself is accurate to ~1e-4. Range
 * 0..64. Default 4. */
#ifndef SKEIN_WALL_NEAR_SPACINGS
#define SKEIN_WALL_NEAR_SPACINGS 4
#endif

/* Chebyshev points per fiber of the fiber-clustered Blake image sum
 * (skein_wall_image_velocity_fibers): the images of a fiber far from a target fiber act
 * through this many proxy images, and their field is sampled at this many points along the
 * target fiber. Range 2..32. Default 8 (one AVX-512 vector of targets; accuracy in
 * docs/validation.md, near-wall section). */
#ifndef SKEIN_WALL_IMAGE_PROXIES
#define SKEIN_WALL_IMAGE_PROXIES 8
#endif

/* Maximum samples of a surface-of-revolution profile ([periphery] profile). Range 4..65536.
 * Default 1024. Changes struct layout. */
#ifndef SKEIN_WALL_MAX_PROFILE
#define SKEIN_WALL_MAX_PROFILE 1024
#endif

/* Derived: doubles and pivots of the axisymmetric wall factor, (azimuths/2 + 1) complex
 * blocks of size 3 x rings (oocyte: 38 MB). Not meant to be overridden. */
#define SKEIN_WALL_AXI_DOUBLES \
    (2 * (SKEIN_WALL_MAX_AZIMUTH / 2 + 1) * (3 * SKEIN_WALL_MAX_RINGS) * (3 * SKEIN_WALL_MAX_RINGS))
#define SKEIN_WALL_AXI_PIVOTS ((SKEIN_WALL_MAX_AZIMUTH / 2 + 1) * 3 * SKEIN_WALL_MAX_RINGS)

/* ---- anchors (fiber placement) ------------------------------------------------------- */

/* Resolution of the area-density table used for equal-area anchor placement: rows in the
 * pole-to-pole parameter and columns in azimuth (columns are used only for surfaces that
 * are not of revolution). Range 8..65536 each. Defaults 1024 x 256 (workspace 4 MB).
 * The placement error is O(1/U^2) in area fraction. Changes skein_anchor_work's layout. */
#ifndef SKEIN_ANCHOR_TABLE_U
#define SKEIN_ANCHOR_TABLE_U 1024
#endif
#ifndef SKEIN_ANCHOR_TABLE_V
#define SKEIN_ANCHOR_TABLE_V 256
#endif

/* Highest FMM interpolation order (skein_fmm.h) the sim's storage holds: its fast sums use
 * the FMM when [run] summation_tol needs at most this order (10: summation_tol >= 1e-7, the
 * default; 12: >= 1e-8), the treecode below that, and never with 0. Range 0 or 3..12. Default
 * 10 (0 in the tiny preset): operators ~23 MB and their build's scratch ~64 MB, inside the
 * sim work's fast-sum memory. Changes skein_sim_work's layout. */
#ifndef SKEIN_SIM_FMM_MAX_ORDER
#define SKEIN_SIM_FMM_MAX_ORDER 10
#endif

/* ---- platform -------------------------------------------------------------------------- */

/* Maximum worker threads the port layer may run (the calling thread included). Range 1..1024.
 * Default 64. Results never depend on the thread count actually used. */
#ifndef SKEIN_MAX_THREADS
#define SKEIN_MAX_THREADS 64
#endif

/* Stack of each worker thread the posix port starts (bytes). The core's deepest frame is the
 * near-wall evaluation (near_range in core/wall/wall_near.c keeps the last sub-patch and its
 * gathered nodes on the stack: ~240 KB, ~250 KB with its callers): 1 MiB leaves room, and
 * does not rely on the C library's default (8 MiB with glibc, 128 KiB with musl). The caller's
 * own thread runs a share of the work too (worker 0 of the posix port; all of it with the null
 * port), so it needs the same ~250 KB: the main thread's 8 MiB is enough, a musl or embedded
 * thread of 128 KiB is not. Range >= 524288. */
#ifndef SKEIN_PORT_STACK_BYTES
#define SKEIN_PORT_STACK_BYTES (1024L * 1024L)
#endif

/* Maximum MPI ranks of the MPI port (its exchange tables, 8 bytes per rank, are static).
 * Range 1..65536. Default 1024. Results never depend on the rank count actually used. */
#ifndef SKEIN_MAX_RANKS
#define SKEIN_MAX_RANKS 1024
#endif

/* How a rank of the MPI port waits in a collective (port/mpi/port_mpi.c): it polls back to
 * back for SKEIN_MPI_SPIN_NS nanoseconds, then sleeps between polls, the sleep doubling from
 * 2 us up to SKEIN_MPI_NAP_MAX_NS (the most a wait overshoots), so a waiting rank gives its
 * core to the ranks still computing. Ranges 0..10^9 and 2000..10^8. Defaults 20000 (20 us)
 * and 200000 (200 us); a spin of 10^9 makes every wait a busy poll (the blocking behaviour,
 * for measurement: docs/performance.md). Timing only: results never depend on them. */
#ifndef SKEIN_MPI_SPIN_NS
#define SKEIN_MPI_SPIN_NS 20000
#endif
#ifndef SKEIN_MPI_NAP_MAX_NS
#define SKEIN_MPI_NAP_MAX_NS 200000
#endif

/* ---- active carpet (include/skein_carpet.h) ------------------------------------------- */

/* Maximum wall nodes of the active carpet (ring grids hold 2 rings^2 nodes). Range 32..131072.
 * Preset small: 1152 (24 rings), oocyte: 2738 (37 rings: the paper's ~2700), large: 10952
 * (74 rings: 4x the paper). Changes struct layout (a few KB per 100 nodes). The dense LU of
 * the substitute solver is NOT sized by this: it is a caller buffer of the run's own
 * (3 (Nw + Nn))^2 doubles (skein_carpet_system_doubles), e.g. 943 MB at 2738 + 882 nodes. */
#ifndef SKEIN_MAX_CARPET_NODES
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_MAX_CARPET_NODES 1152
#elif defined(SKEIN_PRESET_LARGE)
#define SKEIN_MAX_CARPET_NODES 10952
#else
#define SKEIN_MAX_CARPET_NODES 2738
#endif
#endif

/* Maximum nucleus nodes of the active carpet. Range 32..131072. Preset small: 288
 * (12 rings), oocyte: 968 (22 rings: the paper's ~900), large: 3698 (43 rings: 4x the
 * paper). Changes struct layout. */
#ifndef SKEIN_MAX_NUCLEUS_NODES
#if defined(SKEIN_PRESET_SMALL)
#define SKEIN_MAX_NUCLEUS_NODES 288
#elif defined(SKEIN_PRESET_LARGE)
#define SKEIN_MAX_NUCLEUS_NODES 3698
#else
#define SKEIN_MAX_NUCLEUS_NODES 968
#endif
#endif

/* Largest refinement factor (per angle) of the carpet's upsampled forcing-surface grid.
 * Range 1..8. Default 4. Fine-grid arrays hold this^2 x SKEIN_MAX_CARPET_NODES points. */
#ifndef SKEIN_CARPET_MAX_UPSAMPLE
#define SKEIN_CARPET_MAX_UPSAMPLE 4
#endif

/* Maximum interior points of the carpet's Omega / energy point set. Range 64..1048576.
 * Default 4096. */
#ifndef SKEIN_CARPET_MAX_INTERIOR
#define SKEIN_CARPET_MAX_INTERIOR 4096
#endif

/* ---- cell model (include/skein_cell.h) ------------------------------------------------- */

/* Maximum flow samples of the cell model's observables (the lattice of about 1000 points
 * inside the attachment surface). Range 16..1048576. Default 4096 (skein_cell holds 3 and
 * skein_cell_work 3 doubles per sample). */
#ifndef SKEIN_CELL_MAX_SAMPLES
#define SKEIN_CELL_MAX_SAMPLES 4096
#endif

/* ---- analysis (include/skein_analysis.h) ------------------------------------------- */

/* Maximum rows (theta, pole to pole) and columns (phi) of the surface polarity grid.
 * Ranges 4..1024 and 8..2048. Defaults 64 x 128 (the grid struct holds 19 doubles per
 * cell: 1.2 MB; the Hodge workspace 8: 0.5 MB). Changes struct layout. */
#ifndef SKEIN_ANALYSIS_MAX_THETA
#define SKEIN_ANALYSIS_MAX_THETA 64
#endif
#ifndef SKEIN_ANALYSIS_MAX_PHI
#define SKEIN_ANALYSIS_MAX_PHI 128
#endif

/* Maximum defects (nonzero winding number) reported per field. Range 2..1024. Default 16. */
#ifndef SKEIN_ANALYSIS_MAX_DEFECTS
#define SKEIN_ANALYSIS_MAX_DEFECTS 16
#endif

/* Maximum points of a resampled curve (finite-difference and Chebyshev energies).
 * Range 4..4096. Default 257. */
#ifndef SKEIN_ANALYSIS_MAX_CURVE
#define SKEIN_ANALYSIS_MAX_CURVE 257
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
#if SKEIN_WALL_MAX_RINGS < 2 || SKEIN_WALL_MAX_RINGS > 512
#error "skein: SKEIN_WALL_MAX_RINGS must be in 2..512"
#endif
#if SKEIN_WALL_MAX_AZIMUTH < 4 || SKEIN_WALL_MAX_AZIMUTH > 1024
#error "skein: SKEIN_WALL_MAX_AZIMUTH must be in 4..1024"
#endif
#if SKEIN_MAX_DENSE_WALL_NODES < 1 || SKEIN_MAX_DENSE_WALL_NODES > 16384
#error "skein: SKEIN_MAX_DENSE_WALL_NODES must be in 1..16384"
#endif
#if SKEIN_WALL_MAX_PROFILE < 4 || SKEIN_WALL_MAX_PROFILE > 65536
#error "skein: SKEIN_WALL_MAX_PROFILE must be in 4..65536"
#endif
#if SKEIN_WALL_UPSAMPLE < 1 || SKEIN_WALL_UPSAMPLE > 8
#error "skein: SKEIN_WALL_UPSAMPLE must be in 1..8"
#endif
#if SKEIN_WALL_IMAGE_PROXIES < 2 || SKEIN_WALL_IMAGE_PROXIES > 32
#error "skein: SKEIN_WALL_IMAGE_PROXIES must be in 2..32"
#endif
#if SKEIN_WALL_NEAR_SPACINGS < 0 || SKEIN_WALL_NEAR_SPACINGS > 64
#error "skein: SKEIN_WALL_NEAR_SPACINGS must be in 0..64"
#endif
#if SKEIN_SIM_FMM_MAX_ORDER != 0 && (SKEIN_SIM_FMM_MAX_ORDER < 3 || SKEIN_SIM_FMM_MAX_ORDER > 12)
#error "skein: SKEIN_SIM_FMM_MAX_ORDER must be 0 or in 3..12"
#endif
#if SKEIN_MAX_THREADS < 1 || SKEIN_MAX_THREADS > 1024
#error "skein: SKEIN_MAX_THREADS must be in 1..1024"
#endif
#if SKEIN_PORT_STACK_BYTES < 524288L
#error "skein: SKEIN_PORT_STACK_BYTES must be at least 524288 (the near-wall frame is ~250 KB)"
#endif
#if SKEIN_MAX_RANKS < 1 || SKEIN_MAX_RANKS > 65536
#error "skein: SKEIN_MAX_RANKS must be in 1..65536"
#endif
#if SKEIN_MPI_SPIN_NS < 0 || SKEIN_MPI_SPIN_NS > 1000000000
#error "skein: SKEIN_MPI_SPIN_NS must be in 0..10^9"
#endif
#if SKEIN_MPI_NAP_MAX_NS < 2000 || SKEIN_MPI_NAP_MAX_NS > 100000000
#error "skein: SKEIN_MPI_NAP_MAX_NS must be in 2000..10^8"
#endif

#if SKEIN_MAX_CARPET_NODES < 32 || SKEIN_MAX_CARPET_NODES > 131072
#error "skein: SKEIN_MAX_CARPET_NODES must be in 32..131072"
#endif
#if SKEIN_MAX_NUCLEUS_NODES < 32 || SKEIN_MAX_NUCLEUS_NODES > 131072
#error "skein: SKEIN_MAX_NUCLEUS_NODES must be in 32..131072"
#endif
#if SKEIN_CARPET_MAX_UPSAMPLE < 1 || SKEIN_CARPET_MAX_UPSAMPLE > 8
#error "skein: SKEIN_CARPET_MAX_UPSAMPLE must be in 1..8"
#endif
#if SKEIN_CARPET_MAX_INTERIOR < 64 || SKEIN_CARPET_MAX_INTERIOR > 1048576
#error "skein: SKEIN_CARPET_MAX_INTERIOR must be in 64..1048576"
#endif

#if SKEIN_ANCHOR_TABLE_U < 8 || SKEIN_ANCHOR_TABLE_U > 65536 || SKEIN_ANCHOR_TABLE_V < 8 || SKEIN_ANCHOR_TABLE_V > 65536
#error "skein: SKEIN_ANCHOR_TABLE_U and SKEIN_ANCHOR_TABLE_V must be in 8..65536"
#endif

#if SKEIN_ANALYSIS_MAX_THETA < 4 || SKEIN_ANALYSIS_MAX_THETA > 1024 || SKEIN_ANALYSIS_MAX_PHI < 8 || SKEIN_ANALYSIS_MAX_PHI > 2048
#error "skein: SKEIN_ANALYSIS_MAX_THETA must be in 4..1024 and SKEIN_ANALYSIS_MAX_PHI in 8..2048"
#endif
#if SKEIN_ANALYSIS_MAX_DEFECTS < 2 || SKEIN_ANALYSIS_MAX_DEFECTS > 1024
#error "skein: SKEIN_ANALYSIS_MAX_DEFECTS must be in 2..1024"
#endif
#if SKEIN_CELL_MAX_SAMPLES < 16 || SKEIN_CELL_MAX_SAMPLES > 1048576
#error "skein: SKEIN_CELL_MAX_SAMPLES must be in 16..1048576"
#endif
#if SKEIN_ANALYSIS_MAX_CURVE < 4 || SKEIN_ANALYSIS_MAX_CURVE > 4096
#error "skein: SKEIN_ANALYSIS_MAX_CURVE must be in 4..4096"
#endif

/* C99 static assert: a negative array size stops the build with the name in the message. */
#define SKEIN_STATIC_ASSERT(cond, name) typedef char skein_static_assert_##name[(cond) ? 1 : -1]

#endif
