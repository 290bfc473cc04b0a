/* INI configuration: the key table (single source of every key, default, range and help
 * text), a small line-oriented parser and the semantic checks.
 *
 * Why not Debian's libinih: its packaged build calls the handler without line numbers
 * (INI_HANDLER_LINENO 0), gives no callback when a section starts (so two consecutive
 * [fiber] sections cannot be told apart) and silently truncates lines longer than 200
 * characters. Every error here must name file:line, and repeated sections are part of the
 * format, so the parser is ours (docs/dependencies.md). */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "config.h"
#include "skein_sim.h"

/* a macro's value as the default string of a key (one definition of the default) */
#define STR_(x) #x
#define STR(x) STR_(x)

typedef enum { K_REAL, K_INT, K_BOOL, K_ENUM, K_VEC3, K_PATH } ktype;

/* Sections: index into section_names; repeatable ones keep one struct per instance. */
enum { S_RUN = SKEIN_CFG_SEC_RUN, S_FLUID = SKEIN_CFG_SEC_FLUID, S_PERIPHERY = SKEIN_CFG_SEC_PERIPHERY,
       S_FIBERS = SKEIN_CFG_SEC_FIBERS, S_FIBER = SKEIN_CFG_SEC_FIBER, S_POINT_FORCE = SKEIN_CFG_SEC_POINT_FORCE,
       S_NUCLEUS = SKEIN_CFG_SEC_NUCLEUS, S_CARPET = SKEIN_CFG_SEC_CARPET, S_OUTPUT = SKEIN_CFG_SEC_OUTPUT,
       S_COUNT = SKEIN_CFG_SEC_COUNT };
static const char *const section_names[S_COUNT] = {
    "run", "fluid", "periphery", "fibers", "fiber", "point_force", "nucleus", "carpet", "output"
};

typedef struct key {
    int section;
    const char *name;
    ktype type;
    size_t off;          /* offset inside the section's struct */
    const char *def;     /* default, parsed by the same code as user values */
    double lo, hi;       /* allowed range (numbers, vector components, integers) */
    int lo_open, hi_open;
    const char *choices; /* K_ENUM: "a|b|c" in enum order */
    const char *limit;   /* compile-time maximum bounding hi, for messages */
    const char *help;
} key;

#define INF HUGE_VAL
#define CFG_STR2(x) #x
#define CFG_STR(x) CFG_STR2(x)
#define OFF(type, field) offsetof(type, field)

static const key keys[] = {
    /* [run] */
    {S_RUN, "dt", K_REAL, OFF(skein_cfg_run, dt), "0.01", 0, 1e6, 1, 0, 0, 0, "initial time step"},
    {S_RUN, "t_final", K_REAL, OFF(skein_cfg_run, t_final), "1", 0, 1e12, 0, 0, 0, 0, "simulated end time"},
    {S_RUN, "seed", K_INT, OFF(skein_cfg_run, seed), "1", 0, 2147483647.0, 0, 0, 0, 0, "seed of every random choice (placement, perturbation)"},
    {S_RUN, "output_interval", K_REAL, OFF(skein_cfg_run, output_interval), "0.1", 0, 1e12, 1, 0, 0, 0, "simulated time between series rows and frames (at most " CFG_STR(SKEIN_RUN_MAX_OUTPUTS) " of them up to t_final)"},
    {S_RUN, "checkpoint_interval", K_REAL, OFF(skein_cfg_run, checkpoint_interval), "1", 0, 1e12, 1, 0, 0, 0, "simulated time between checkpoints (at most " CFG_STR(SKEIN_RUN_MAX_CHECKPOINTS) " up to t_final)"},
    {S_RUN, "threads", K_INT, OFF(skein_cfg_run, threads), "0", 0, SKEIN_MAX_THREADS, 0, 0, 0, "SKEIN_MAX_THREADS", "worker threads (0 = all cores; results do not depend on it)"},
    {S_RUN, "adaptive", K_BOOL, OFF(skein_cfg_run, adaptive), "true", 0, 0, 0, 0, 0, 0, "adapt dt to the length error and solver success"},
    {S_RUN, "dt_min", K_REAL, OFF(skein_cfg_run, dt_min), "1e-6", 0, 1e6, 1, 0, 0, 0, "smallest dt before the run stops (SKEIN_ERR_DT_MIN)"},
    {S_RUN, "dt_max", K_REAL, OFF(skein_cfg_run, dt_max), "0.1", 0, 1e6, 1, 0, 0, 0, "largest dt"},
    {S_RUN, "length_tol", K_REAL, OFF(skein_cfg_run, length_tol), "1e-3", 0, 1, 1, 0, 0, 0, "accepted max | |X_s| - 1 | (relative length error)"},
    {S_RUN, "gmres_tol", K_REAL, OFF(skein_cfg_run, gmres_tol), "1e-8", 0, 1, 1, 1, 0, 0, "relative residual of the coupled GMRES solve (with time_tol > 0, adaptive and implicit hydro, estimated steps stop when the correction to the predictor is resolved, at 1% of its residual; gmres_tol x 1e-3 is then only the floor)"},
    {S_RUN, "time_order", K_INT, OFF(skein_cfg_run, time_order), "2", 1, 2, 0, 0, 0, 0, "1: linearly implicit backward Euler; 2: variable-step BDF2"},
    {S_RUN, "time_tol", K_REAL, OFF(skein_cfg_run, time_tol), STR(SKEIN_SIM_TIME_TOL_DEFAULT), 0, 1, 0, 0, 0, 0, "accepted local time error per unit displacement (0 = length_tol alone)"},
    {S_RUN, "implicit_hydro", K_ENUM, OFF(skein_cfg_run, implicit_hydro), "true", 0, 0, 0, 0, "true|lagged", 0, "fiber-fiber hydrodynamics implicit (true) or lagged"},
    {S_RUN, "summation", K_ENUM, OFF(skein_cfg_run, summation), "auto", 0, 0, 0, 0, "direct|fast|auto", 0, "fiber-fiber and fiber-wall Stokeslet sums: direct (exact), fast (a Chebyshev-interpolation FMM with a skeletonised far field; the barycentric Lagrange treecode for summation_tol below 1e-7, or 1e-8 with SKEIN_SIM_FMM_MAX_ORDER 12) or auto (fast from 6e8 target-source pairs, about 24500 fiber nodes; direct below); fast also sums the plain wall's double layer at the fiber nodes through coarse azimuthal rings on ring grids"},
    {S_RUN, "summation_tol", K_REAL, OFF(skein_cfg_run, summation_tol), "1e-7", 1e-14, 1, 0, 1, 0, 0, "relative error of the fast sums (sets the interpolation order; the FMM builds its operators at init, ~3 s at 1e-7)"},
    /* [fluid] */
    {S_FLUID, "viscosity", K_REAL, 0, "1", 0, 1e12, 1, 0, 0, 0, "dynamic viscosity mu (pN s/um^2 = Pa s)"},
    /* [periphery] */
    {S_PERIPHERY, "shape", K_ENUM, OFF(skein_cfg_periphery, shape), "sphere", 0, 0, 0, 0, "none|sphere|spheroid|ellipsoid|revolution", 0, "no-slip wall shape (none = free space)"},
    {S_PERIPHERY, "radius", K_REAL, OFF(skein_cfg_periphery, radius), "5", 0, 1e9, 1, 0, 0, 0, "sphere: radius of the fiber attachment surface"},
    {S_PERIPHERY, "axes", K_VEC3, OFF(skein_cfg_periphery, axes), "6 4 4", 0, 1e9, 1, 0, 0, 0, "spheroid/ellipsoid semi-axes a b c (x = long axis; spheroid: b = c)"},
    {S_PERIPHERY, "profile", K_PATH, OFF(skein_cfg_periphery, profile), "", 0, 0, 0, 0, 0, 0, "revolution: CSV file of x,r samples (relative to this file)"},
    {S_PERIPHERY, "nodes", K_INT, OFF(skein_cfg_periphery, nodes), "2000", 32, SKEIN_MAX_WALL_NODES, 0, 0, 0, "SKEIN_MAX_WALL_NODES", "wall quadrature nodes (approximate for ring grids)"},
    {S_PERIPHERY, "offset", K_REAL, OFF(skein_cfg_periphery, offset), "1.04", 1, 10, 0, 0, 0, 0, "wall = offset x attachment surface (1 = wall on the given surface)"},
    {S_PERIPHERY, "near_wall", K_ENUM, OFF(skein_cfg_periphery, near_wall), "off", 0, 0, 0, 0, "off|on", 0, "fiber model: Blake images + fine-grid patches for the wall flow within 4 wall spacings, accurate to 1e-3 at the fiber bases; costs ~2x (800 x 32 nodes) to ~4x (400 x 16) the plain step (docs/validation.md, docs/performance.md)"},
    /* [fibers] */
    {S_FIBERS, "count", K_INT, OFF(skein_cfg_fibers, count), "0", 0, SKEIN_MAX_FIBERS, 0, 0, 0, "SKEIN_MAX_FIBERS", "fibers placed on the attachment surface"},
    {S_FIBERS, "length", K_REAL, OFF(skein_cfg_fibers, length), "1", 0, 1e9, 1, 0, 0, 0, "fiber length L"},
    {S_FIBERS, "nodes", K_INT, OFF(skein_cfg_fibers, nodes), "32", 4, SKEIN_FIBER_NODES, 0, 0, 0, "SKEIN_FIBER_NODES", "discretisation nodes per fiber"},
    {S_FIBERS, "bending_rigidity", K_REAL, OFF(skein_cfg_fibers, bending_rigidity), "0.0025", 0, 1e12, 1, 0, 0, 0, "bending rigidity E (pN um^2)"},
    {S_FIBERS, "radius", K_REAL, OFF(skein_cfg_fibers, radius), "0.0125", 0, 1e9, 1, 0, 0, 0, "fiber radius (slender-body eps = radius / length)"},
    {S_FIBERS, "motor_force", K_REAL, OFF(skein_cfg_fibers, motor_force), "0.05", -1e12, 1e12, 0, 0, 0, 0, "motor force density sigma (>= 0 compresses: -sigma X_s on the fiber)"},
    {S_FIBERS, "cargo_reaction", K_BOOL, OFF(skein_cfg_fibers, cargo_reaction), "true", 0, 0, 0, 0, 0, 0, "fluid feels +sigma X_s (fluid force f); false: f - sigma X_s"},
    {S_FIBERS, "placement", K_ENUM, OFF(skein_cfg_fibers, placement), "fibonacci", 0, 0, 0, 0, "fibonacci|random|spiral_random", 0, "anchor placement on the attachment surface (spiral_random: the golden spiral mirrored for a random half of the seeds, turned about x by a random angle)"},
    {S_FIBERS, "min_spacing", K_REAL, OFF(skein_cfg_fibers, min_spacing), "0.1", 0, 1e9, 0, 0, 0, 0, "random placement: minimum anchor distance"},
    {S_FIBERS, "perturbation", K_REAL, OFF(skein_cfg_fibers, perturbation), "1e-4", 0, 1, 0, 0, 0, 0, "amplitude of the deterministic initial perturbation (fraction of L)"},
    {S_FIBERS, "mobility", K_ENUM, OFF(skein_cfg_fibers, mobility), "sbt", 0, 0, 0, 0, "sbt|leading", 0, "local slender-body mobility: full local SBT or leading order"},
    {S_FIBERS, "steric_strength", K_REAL, OFF(skein_cfg_fibers, steric_strength), "0", 0, 1e12, 0, 0, 0, 0, "soft repulsion k between fibers: nodes of two fibers at distance r < steric_range push apart with force density k (1 - r/steric_range)^2 per unit length of the other fiber (force / length^2; 0 = none; explicit in each step)"},
    {S_FIBERS, "steric_range", K_REAL, OFF(skein_cfg_fibers, steric_range), "0", 0, 1e9, 0, 0, 0, 0, "range of that repulsion (0 = 4 x radius, two fiber diameters)"},
    {S_FIBERS, "initial_state", K_PATH, OFF(skein_cfg_fibers, initial_state), "", 0, 0, 0, 0, 0, 0, "start from these fiber shapes (a .skc state, e.g. from skein perturb; relative to this file) instead of straight fibers"},
    /* [fiber] (repeatable) */
    {S_FIBER, "anchor", K_VEC3, OFF(skein_cfg_fiber, anchor), "0 0 0", -1e9, 1e9, 0, 0, 0, 0, "clamped minus end position"},
    {S_FIBER, "direction", K_VEC3, OFF(skein_cfg_fiber, direction), "0 0 1", -1e9, 1e9, 0, 0, 0, 0, "clamp direction (normalised)"},
    /* [point_force] (repeatable) */
    {S_POINT_FORCE, "position", K_VEC3, OFF(skein_cfg_point_force, position), "0 0 0", -1e9, 1e9, 0, 0, 0, 0, "point of application"},
    {S_POINT_FORCE, "force", K_VEC3, OFF(skein_cfg_point_force, force), "0 0 0", -1e12, 1e12, 0, 0, 0, 0, "force (Stokeslet strength, pN)"},
    {S_POINT_FORCE, "torque", K_VEC3, OFF(skein_cfg_point_force, torque), "0 0 0", -1e12, 1e12, 0, 0, 0, 0, "torque (rotlet strength, pN um)"},
    {S_POINT_FORCE, "t_start", K_REAL, OFF(skein_cfg_point_force, t_start), "0", -1e12, 1e12, 0, 0, 0, 0, "active from this time"},
    {S_POINT_FORCE, "t_end", K_REAL, OFF(skein_cfg_point_force, t_end), "1e300", -1e12, 1e300, 0, 0, 0, 0, "active until this time"},
    /* [nucleus] */
    {S_NUCLEUS, "center", K_VEC3, OFF(skein_cfg_nucleus, center), "0 0 0", -1e9, 1e9, 0, 0, 0, 0, "centre of the held no-slip nucleus sphere (both models; inside the wall; fiber model: every fiber must start >= one nucleus node spacing from it)"},
    {S_NUCLEUS, "radius", K_REAL, OFF(skein_cfg_nucleus, radius), "1", 0, 1e9, 1, 0, 0, 0, "nucleus radius"},
    {S_NUCLEUS, "nodes", K_INT, OFF(skein_cfg_nucleus, nodes), "400", 1, 1e9, 0, 0, 0, 0, "nucleus quadrature nodes (the nearest ring grid of 2 r^2 nodes, at most SKEIN_MAX_NUCLEUS_NODES; fiber model: docs/fibers.md, needs near_wall = off)"},
    /* [carpet]: defaults are skein_carpet_params_default's (tests/test_config.c checks each) */
    {S_CARPET, "density", K_REAL, OFF(skein_cfg_carpet, density), "1", 0, 1e12, 1, 0, 0, 0, "areal MT density rho"},
    {S_CARPET, "activity", K_REAL, OFF(skein_cfg_carpet, activity), "1", -1e12, 1e12, 0, 0, 0, 0, "motor forcing sigma0"},
    {S_CARPET, "restoring", K_REAL, OFF(skein_cfg_carpet, restoring), "1", 0, 1e12, 0, 0, 0, 0, "restoring torque rate k (T0 = k P x n)"},
    {S_CARPET, "chi", K_REAL, OFF(skein_cfg_carpet, chi), "0", -1e12, 1e12, 0, 0, 0, 0, "rod-response coefficient chi"},
    {S_CARPET, "offset", K_REAL, OFF(skein_cfg_carpet, offset), "0.1", 0, 1e9, 1, 0, 0, 0, "MT length: forcing surface S this far inside the wall"},
    {S_CARPET, "nodes", K_INT, OFF(skein_cfg_carpet, nodes), "1152", 1, 1e9, 0, 0, 0, 0, "wall quadrature nodes of the carpet (the nearest ring grid of 2 r^2 nodes, at most SKEIN_MAX_CARPET_NODES)"},
    {S_CARPET, "initial", K_ENUM, OFF(skein_cfg_carpet, initial), "normal", 0, 0, 0, 0, "normal|random|swirl_x|swirl_y|swirl_z", 0, "initial polarity field"},
    {S_CARPET, "solver", K_ENUM, OFF(skein_cfg_carpet, solver), "auto", 0, 0, 0, 0, "mfs|bie|auto", 0, "flow solver: auto (bie for a cell of revolution about x with the nucleus, if any, on the axis; else mfs), mfs (displaced Stokeslets, dense LU: any ellipsoid and nucleus) or bie (boundary integral in azimuthal modes: cells of revolution about x; a nucleus off the axis is a second body coupled by GMRES; docs/carpet.md)"},
    {S_CARPET, "perturbation", K_REAL, OFF(skein_cfg_carpet, perturbation), "0.01", 0, 1, 0, 0, 0, 0, "amplitude of the initial perturbation of P"},
    {S_CARPET, "defect_quadrature", K_BOOL, OFF(skein_cfg_carpet, defect_quadrature), "false", 0, 0, 0, 0, 0, 0, "project the stress jump with the correction for +1 point defects of P (singularity subtraction about each defect found; for unit tangential fields such as the swirl starts, whose kinks the plain ring rule integrates only to ~h^2; docs/carpet.md section 2)"},
    /* [output] */
    {S_OUTPUT, "frames", K_BOOL, OFF(skein_cfg_output, frames), "true", 0, 0, 0, 0, 0, 0, "write frames/*.vtp every output interval"},
    {S_OUTPUT, "flow_slices", K_INT, OFF(skein_cfg_output, flow_slices), "0", 0, 3, 0, 0, 0, 0, "flow frames: carpet: planes of samples (0 none, 1 z=0, 2 +y=0, 3 +x=0); fibers: > 0 writes a 3-D lattice inside the cell"},
    {S_OUTPUT, "flow_resolution", K_INT, OFF(skein_cfg_output, flow_resolution), "24", 2, 400, 0, 0, 0, 0, "samples per side of each flow plane"},
    {S_OUTPUT, "meridian", K_INT, OFF(skein_cfg_output, meridian), "0", 0, 400, 0, 0, 0, 0, "carpet, cell of revolution about x: meridian grid of the axisymmetric flow with this many points along x (0 none): frames/meridian_NNNNNN.vtp/.csv, stream function psi and its recirculating cells; meridian_sectors/_sector_cells/_summary: the half-planes through the nucleus and the non-axisymmetric part (any nucleus position; docs/carpet.md section 2, Meridian output)"},
    {S_OUTPUT, "vtk_binary", K_BOOL, OFF(skein_cfg_output, vtk_binary), "false", 0, 0, 0, 0, 0, 0, "base64 binary VTK arrays instead of ASCII"},
};
#define NKEYS (sizeof keys / sizeof keys[0])
/* the key lines kept in skein_cfg_lines must cover the table (compile-time check) */
typedef char skein_cfg_keys_fit[NKEYS <= SKEIN_CFG_MAX_KEYS ? 1 : -1];

/* Compile-time maxima of the shipped presets (skein_config.h), to say which preset fits a
 * count that is too large. tests/cli_config.sh checks the running preset's row. */
static const struct { const char *macro; long small, oocyte, large; } preset_limits[] = {
    {"SKEIN_MAX_FIBERS", 1024, 3072, 10240},
    {"SKEIN_FIBER_NODES", 64, 32, 32},
    {"SKEIN_MAX_WALL_NODES", 6400, 8192, 12288},
    {"SKEIN_MAX_POINT_FORCES", 16, 16, 16},
    {"SKEIN_MAX_THREADS", 64, 64, 64},
    {"SKEIN_MAX_CARPET_NODES", 1152, 2738, 10952},
    {"SKEIN_MAX_NUCLEUS_NODES", 288, 968, 3698},
};

/* ---------------------------------------------------------------------------------------- */

typedef struct parser {
    skein_cfg *cfg;
    const char *file;
    char *err;
    size_t errlen;
    int line;
    int section;        /* -1 before the first header */
    /* lines at which each key of the current section instance was set (0 = not yet) */
    int set_line[NKEYS];
} parser;

int skein_cfg_line(const skein_cfg *cfg, int section, const char *name)
{
    size_t i;
    if (section < 0 || section >= S_COUNT)
        return 0;
    if (name)
        for (i = 0; i < NKEYS; i++)
            if (keys[i].section == section && !strcmp(keys[i].name, name) && cfg->lines.key[i])
                return cfg->lines.key[i];
    return cfg->lines.section[section];
}

const char *skein_cfg_section_name(int section)
{
    return section >= 0 && section < S_COUNT ? section_names[section] : "?";
}

/* Line of a key for a semantic message: where it was set, else its section header. */
static int line_of(const parser *p, int s, const char *name)
{
    return skein_cfg_line(p->cfg, s, name);
}

static int fail(parser *p, const char *fmt, ...)
{
    int k;
    va_list ap;
    char *c;
    /* line 0: the value is a default, not written anywhere in the file */
    if (p->line > 0)
        k = snprintf(p->err, p->errlen, "%s:%d: ", p->file, p->line);
    else
        k = snprintf(p->err, p->errlen, "%s: ", p->file);
    if (k < 0 || (size_t)k >= p->errlen)
        return 2;
    va_start(ap, fmt);
    vsnprintf(p->err + k, p->errlen - (size_t)k, fmt, ap);
    va_end(ap);
    /* never echo raw control bytes (a file name or value could carry terminal escapes) */
    for (c = p->err; *c; c++)
        if ((unsigned char)*c < 0x20 || *c == 0x7f)
            *c = '?';
    return 2;
}

static void *section_base(skein_cfg *cfg, int s)
{
    switch (s) {
    case S_RUN: return &cfg->run;
    case S_FLUID: return &cfg->fluid;
    case S_PERIPHERY: return &cfg->periphery;
    case S_FIBERS: return &cfg->fibers;
    case S_FIBER: return cfg->n_fiber > 0 ? &cfg->fiber[cfg->n_fiber - 1] : 0;
    case S_POINT_FORCE: return cfg->n_point_force > 0 ? &cfg->point_force[cfg->n_point_force - 1] : 0;
    case S_NUCLEUS: return &cfg->nucleus;
    case S_CARPET: return &cfg->carpet;
    case S_OUTPUT: return &cfg->output;
    default: return 0;
    }
}

static void format_range(const key *k, char *out, size_t n)
{
    if (k->type == K_ENUM) {
        snprintf(out, n, "one of %s", k->choices);
    } else if (k->type == K_BOOL) {
        snprintf(out, n, "true or false");
    } else if (k->type == K_PATH) {
        snprintf(out, n, "a file path");
    } else {
        char lo[32], hi[32];
        if (k->lo == -INF) strcpy(lo, "-inf"); else snprintf(lo, sizeof lo, "%.15g", k->lo);
        if (k->hi == INF) strcpy(hi, "inf"); else snprintf(hi, sizeof hi, "%.15g", k->hi);
        snprintf(out, n, "%s%s%s, %s%s", k->type == K_VEC3 ? "each component in " : "",
                 k->lo_open ? "(" : "[", lo, hi, k->hi_open ? ")" : "]");
        if (k->type == K_INT)
            strncat(out, " (integer)", n - strlen(out) - 1);
    }
}

static int parse_real(const char *s, double *v, const char **end)
{
    char *e;
    const char *c;
    errno = 0;
    *v = strtod(s, &e);
    if (e == s || errno == ERANGE || !isfinite(*v))
        return -1;
    /* decimal only: strtod also reads hex floats (0x1p3), which no INI reader expects */
    for (c = s; c < e; c++)
        if (*c == 'x' || *c == 'X')
            return -1;
    *end = e;
    return 0;
}

static int out_of_range(const key *k, double v)
{
    if (k->lo_open ? !(v > k->lo) : !(v >= k->lo))
        return 1;
    if (k->hi_open ? !(v < k->hi) : !(v <= k->hi))
        return 1;
    return 0;
}

int skein_cfg_preset_fit(const char *macro, double v, const char **fit)
{
    size_t i;
    *fit = 0;
    for (i = 0; i < sizeof preset_limits / sizeof preset_limits[0]; i++)
        if (!strcmp(preset_limits[i].macro, macro)) {
            if (v <= preset_limits[i].small) *fit = "small";
            else if (v <= preset_limits[i].oocyte) *fit = "oocyte";
            else if (v <= preset_limits[i].large) *fit = "large";
            return 1;
        }
    return 0;
}

static int limit_message(parser *p, const key *k, const char *value)
{
    const char *fit;
    if (skein_cfg_preset_fit(k->limit, strtod(value, 0), &fit))
        return fail(p, "[%s] %s = %s: above the compile-time maximum %s = %.0f of this build (preset %s)"
                    "; %s%s%s", section_names[k->section], k->name, value, k->limit, k->hi,
                    SKEIN_PRESET_NAME, fit ? "rebuild with make PRESET=" : "no shipped preset fits: rebuild with -D",
                    fit ? fit : k->limit, fit ? "" : "=<larger value>");
    return fail(p, "[%s] %s = %s: above the compile-time maximum %s = %.0f", section_names[k->section],
                k->name, value, k->limit, k->hi);
}

/* Parse value into the field; returns 0 or an error (message set). */
static int set_value(parser *p, const key *k, void *base, const char *value)
{
    char range[160];
    char *field = (char *)base + k->off;
    const char *end;
    format_range(k, range, sizeof range);
    switch (k->type) {
    case K_REAL: {
        double v;
        if (parse_real(value, &v, &end) || *end)
            return fail(p, "[%s] %s = %s: not a number (allowed %s)", section_names[k->section], k->name, value, range);
        if (out_of_range(k, v))
            return fail(p, "[%s] %s = %s: out of range (allowed %s)", section_names[k->section], k->name, value, range);
        memcpy(field, &v, sizeof v);
        return 0;
    }
    case K_INT: {
        double v;
        long l;
        if (parse_real(value, &v, &end) || *end || v != floor(v) || fabs(v) > 9e15)
            return fail(p, "[%s] %s = %s: not an integer (allowed %s)", section_names[k->section], k->name, value, range);
        if (k->limit && v > k->hi)
            return limit_message(p, k, value);
        if (out_of_range(k, v))
            return fail(p, "[%s] %s = %s: out of range (allowed %s)", section_names[k->section], k->name, value, range);
        l = (long)v;
        memcpy(field, &l, sizeof l);
        return 0;
    }
    case K_BOOL: {
        int b;
        if (!strcmp(value, "true") || !strcmp(value, "yes") || !strcmp(value, "1") || !strcmp(value, "on")) b = 1;
        else if (!strcmp(value, "false") || !strcmp(value, "no") || !strcmp(value, "0") || !strcmp(value, "off")) b = 0;
        else return fail(p, "[%s] %s = %s: not a boolean (allowed true or false)", section_names[k->section], k->name, value);
        memcpy(field, &b, sizeof b);
        return 0;
    }
    case K_ENUM: {
        const char *c = k->choices;
        int idx = 0;
        size_t n = strlen(value);
        while (*c) {
            const char *bar = strchr(c, '|');
            size_t len = bar ? (size_t)(bar - c) : strlen(c);
            if (len == n && !strncmp(c, value, n)) {
                memcpy(field, &idx, sizeof idx);
                return 0;
            }
            idx++;
            c += len + (bar ? 1 : 0);
        }
        return fail(p, "[%s] %s = %s: unknown value (allowed %s)", section_names[k->section], k->name, value, range);
    }
    case K_VEC3: {
        double v[3];
        int i;
        const char *s = value;
        for (i = 0; i < 3; i++) {
            if (parse_real(s, &v[i], &end))
                return fail(p, "[%s] %s = %s: expected 3 numbers separated by spaces (%s)", section_names[k->section], k->name, value, range);
            s = end;
        }
        while (isspace((unsigned char)*s))
            s++;
        if (*s)
            return fail(p, "[%s] %s = %s: expected exactly 3 numbers", section_names[k->section], k->name, value);
        for (i = 0; i < 3; i++)
            if (out_of_range(k, v[i]))
                return fail(p, "[%s] %s = %s: out of range (allowed %s)", section_names[k->section], k->name, value, range);
        memcpy(field, v, sizeof v);
        return 0;
    }
    case K_PATH: {
        size_t n = strlen(value);
        if (n >= SKEIN_CFG_PATH_MAX)
            return fail(p, "[%s] %s: path longer than %d characters", section_names[k->section], k->name, SKEIN_CFG_PATH_MAX - 1);
        memcpy(field, value, n + 1);
        return 0;
    }
    }
    return 2;
}

static int apply_section_defaults(parser *p, int s)
{
    size_t i;
    void *base = section_base(p->cfg, s);
    for (i = 0; i < NKEYS; i++) {
        char clamped[32];
        const char *v = keys[i].def;
        if (keys[i].section != s)
            continue;
        /* a size default above this build's compile-time maximum (preset tiny: 320 wall
         * nodes, 24 fiber nodes) becomes that maximum */
        if (keys[i].limit && strtod(v, 0) > keys[i].hi) {
            snprintf(clamped, sizeof clamped, "%.0f", keys[i].hi);
            v = clamped;
        }
        if (set_value(p, &keys[i], base, v))
            return 2; /* a default outside its own range: a bug, caught by the tests */
    }
    return 0;
}

void skein_cfg_defaults(skein_cfg *cfg)
{
    parser p;
    char err[256];
    int s;
    memset(cfg, 0, sizeof *cfg);
    memset(&p, 0, sizeof p);
    p.cfg = cfg;
    p.file = "<defaults>";
    p.err = err;
    p.errlen = sizeof err;
    for (s = 0; s < S_COUNT; s++)
        if (s != S_FIBER && s != S_POINT_FORCE)
            apply_section_defaults(&p, s);
}

static char *trim(char *s)
{
    char *e;
    while (isspace((unsigned char)*s))
        s++;
    e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1]))
        *--e = 0;
    return s;
}

/* Inline comments start at ';' or '#' preceded by white space. */
static void strip_comment(char *s)
{
    char *c;
    for (c = s; *c; c++)
        if ((*c == ';' || *c == '#') && (c == s || isspace((unsigned char)c[-1]))) {
            *c = 0;
            return;
        }
}

static int open_section(parser *p, const char *name)
{
    int s;
    size_t i;
    for (s = 0; s < S_COUNT; s++)
        if (!strcmp(section_names[s], name))
            break;
    if (s == S_COUNT) {
        char list[256] = "";
        for (i = 0; i < S_COUNT; i++) {
            strcat(list, i ? ", " : "");
            strcat(list, section_names[i]);
        }
        return fail(p, "unknown section [%s] (known: %s)", name, list);
    }
    if (s == S_FIBER) {
        if (p->cfg->n_fiber >= SKEIN_MAX_FIBERS)
            return fail(p, "[fiber]: more than SKEIN_MAX_FIBERS = %d fibers in this build (preset %s); rebuild with a larger preset",
                        SKEIN_MAX_FIBERS, SKEIN_PRESET_NAME);
        p->cfg->n_fiber++;
        p->cfg->fiber[p->cfg->n_fiber - 1].line = p->line;
    } else if (s == S_POINT_FORCE) {
        if (p->cfg->n_point_force >= SKEIN_MAX_POINT_FORCES)
            return fail(p, "[point_force]: more than SKEIN_MAX_POINT_FORCES = %d in this build (preset %s); rebuild with -DSKEIN_MAX_POINT_FORCES=<n>",
                        SKEIN_MAX_POINT_FORCES, SKEIN_PRESET_NAME);
        p->cfg->n_point_force++;
        p->cfg->point_force[p->cfg->n_point_force - 1].line = p->line;
    } else if (p->cfg->lines.section[s]) {
        return fail(p, "section [%s] given again (first at line %d); only [fiber] and [point_force] repeat",
                    name, p->cfg->lines.section[s]);
    }
    if (!p->cfg->lines.section[s])
        p->cfg->lines.section[s] = p->line;
    if (s == S_NUCLEUS)
        p->cfg->has_nucleus = 1;
    if (s == S_CARPET)
        p->cfg->has_carpet = 1;
    p->section = s;
    memset(p->set_line, 0, sizeof p->set_line);
    if (s == S_FIBER || s == S_POINT_FORCE)
        return apply_section_defaults(p, s);
    return 0;
}

static int set_key(parser *p, const char *name, const char *value)
{
    size_t i;
    if (p->section < 0)
        return fail(p, "key '%s' before any [section]", name);
    for (i = 0; i < NKEYS; i++)
        if (keys[i].section == p->section && !strcmp(keys[i].name, name))
            break;
    if (i == NKEYS) {
        char list[512] = "";
        size_t j;
        for (j = 0; j < NKEYS; j++)
            if (keys[j].section == p->section && strlen(list) + strlen(keys[j].name) + 3 < sizeof list) {
                strcat(list, *list ? ", " : "");
                strcat(list, keys[j].name);
            }
        return fail(p, "[%s] %s: unknown key (known: %s)", section_names[p->section], name, list);
    }
    if (p->set_line[i])
        return fail(p, "[%s] %s: given twice in this section (first at line %d)", section_names[p->section],
                    name, p->set_line[i]);
    p->set_line[i] = p->line;
    if (!*value && keys[i].type != K_PATH)
        return fail(p, "[%s] %s: empty value", section_names[p->section], name);
    if (p->section != S_FIBER && p->section != S_POINT_FORCE)
        p->cfg->lines.key[i] = p->line;
    return set_value(p, &keys[i], section_base(p->cfg, p->section), value);
}

static int semantic_checks(parser *p)
{
    skein_cfg *c = p->cfg;
    long i;
    p->line = line_of(p, S_RUN, "dt_min");
    if (c->run.dt_min > c->run.dt_max)
        return fail(p, "[run] dt_min = %g > dt_max = %g", c->run.dt_min, c->run.dt_max);
    p->line = line_of(p, S_RUN, "dt");
    if (c->run.dt < c->run.dt_min || c->run.dt > c->run.dt_max)
        return fail(p, "[run] dt = %g: outside [dt_min, dt_max] = [%g, %g]", c->run.dt, c->run.dt_min, c->run.dt_max);
    p->line = line_of(p, S_PERIPHERY, "axes");
    if (c->periphery.shape == SKEIN_CFG_SHAPE_SPHEROID && c->periphery.axes[1] != c->periphery.axes[2])
        return fail(p, "[periphery] axes = %g %g %g: a spheroid needs b = c (use shape = ellipsoid)",
                    c->periphery.axes[0], c->periphery.axes[1], c->periphery.axes[2]);
    p->line = line_of(p, S_PERIPHERY, "shape");
    if (c->periphery.shape == SKEIN_CFG_SHAPE_REVOLUTION && !c->periphery.profile[0])
        return fail(p, "[periphery] shape = revolution needs a profile = FILE of x,r samples");
    p->line = line_of(p, S_FIBERS, "count");
    if (c->fibers.count + c->n_fiber > SKEIN_MAX_FIBERS)
        return fail(p, "[fibers] count = %ld plus %ld [fiber] sections: above SKEIN_MAX_FIBERS = %d of this build (preset %s)",
                    c->fibers.count, c->n_fiber, SKEIN_MAX_FIBERS, SKEIN_PRESET_NAME);
    for (i = 0; i < c->n_fiber; i++) {
        const double *d = c->fiber[i].direction;
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] == 0.0) {
            p->line = c->fiber[i].line;
            return fail(p, "[fiber] direction = 0 0 0: must be a nonzero vector");
        }
    }
    for (i = 0; i < c->n_point_force; i++)
        if (c->point_force[i].t_end < c->point_force[i].t_start) {
            p->line = c->point_force[i].line;
            return fail(p, "[point_force] t_end = %g < t_start = %g", c->point_force[i].t_end, c->point_force[i].t_start);
        }
    return 0;
}

int skein_cfg_load_string(const char *name, const char *text, skein_cfg *cfg, char *err, size_t errlen)
{
    parser p;
    const char *s = text;
    char line[8192];
    int rc;
    skein_cfg_defaults(cfg);
    memset(&p, 0, sizeof p);
    p.cfg = cfg;
    p.file = name;
    p.err = err;
    p.errlen = errlen;
    p.section = -1;
    err[0] = 0;
    snprintf(cfg->path, sizeof cfg->path, "%s", name);
    if (!strncmp(s, "\xEF\xBB\xBF", 3)) /* strncmp: the input may be shorter than 3 bytes */
        s += 3;
    while (*s) {
        const char *nl = strchr(s, '\n');
        size_t n = nl ? (size_t)(nl - s) : strlen(s);
        char *l, *eq;
        p.line++;
        if (n >= sizeof line)
            return fail(&p, "line longer than %d characters", (int)sizeof line - 1);
        memcpy(line, s, n);
        line[n] = 0;
        s += n + (nl ? 1 : 0);
        if (n && line[n - 1] == '\r')
            line[n - 1] = 0;
        for (l = line; *l; l++)
            if (((unsigned char)*l < 0x20 && *l != '\t') || *l == 0x7f)
                return fail(&p, "control byte 0x%02x in column %d: not a text configuration line",
                            (unsigned)(unsigned char)*l, (int)(l - line) + 1);
        strip_comment(line);
        l = trim(line);
        if (!*l)
            continue;
        if (*l == '[') {
            char *close = strchr(l, ']');
            if (!close || trim(close + 1)[0])
                return fail(&p, "malformed section header '%s' (expected [name])", l);
            *close = 0;
            if ((rc = open_section(&p, trim(l + 1))) != 0)
                return rc;
            continue;
        }
        eq = strchr(l, '=');
        if (!eq)
            return fail(&p, "expected 'key = value' or '[section]', got '%s'", l);
        *eq = 0;
        if (!*trim(l))
            return fail(&p, "missing key before '='");
        if ((rc = set_key(&p, trim(l), trim(eq + 1))) != 0)
            return rc;
    }
    for (rc = 0; rc < S_COUNT && !cfg->lines.section[rc]; rc++)
        ;
    if (rc == S_COUNT) {
        p.line = 0;
        return fail(&p, "no [section] in the file (only comments or blank lines); expected [section] and "
                        "key = value lines (see skein help config)");
    }
    return semantic_checks(&p);
}

int skein_cfg_load(const char *path, skein_cfg *cfg, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    size_t got;
    int rc;
    if (!f) {
        snprintf(err, errlen, "%s: cannot open config: %s", path, strerror(errno));
        return 2;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        snprintf(err, errlen, "%s: cannot read config (not a regular file?)", path);
        return 2;
    }
    if (n > 16L * 1024 * 1024) {
        fclose(f);
        snprintf(err, errlen, "%s: config larger than 16 MiB; not a configuration file?", path);
        return 2;
    }
    buf = malloc((size_t)n + 1);
    if (!buf) {
        fclose(f);
        snprintf(err, errlen, "%s: out of memory", path);
        return 1;
    }
    got = fread(buf, 1, (size_t)n, f);
    fclose(f);
    buf[got] = 0;
    if (got == 0) {
        free(buf);
        snprintf(err, errlen, "%s: empty config file (expected [section] and key = value lines)", path);
        return 2;
    }
    if (memchr(buf, 0, got)) {
        free(buf);
        snprintf(err, errlen, "%s: contains NUL bytes: not a text configuration file", path);
        return 2;
    }
    rc = skein_cfg_load_string(path, buf, cfg, err, errlen);
    free(buf);
    return rc;
}

static void write_value(FILE *to, const key *k, const void *base)
{
    const char *field = (const char *)base + k->off;
    switch (k->type) {
    case K_REAL: { double v; memcpy(&v, field, sizeof v); fprintf(to, "%.17g", v); break; }
    case K_INT: { long v; memcpy(&v, field, sizeof v); fprintf(to, "%ld", v); break; }
    case K_BOOL: { int v; memcpy(&v, field, sizeof v); fputs(v ? "true" : "false", to); break; }
    case K_ENUM: {
        int v, i = 0;
        const char *c = k->choices;
        memcpy(&v, field, sizeof v);
        while (i < v && strchr(c, '|')) {
            c = strchr(c, '|') + 1;
            i++;
        }
        fprintf(to, "%.*s", (int)(strchr(c, '|') ? (size_t)(strchr(c, '|') - c) : strlen(c)), c);
        break;
    }
    case K_VEC3: { double v[3]; memcpy(v, field, sizeof v); fprintf(to, "%.17g %.17g %.17g", v[0], v[1], v[2]); break; }
    case K_PATH: fputs(field, to); break;
    }
}

/* Keys added after runs were made with the builds before them: written (run.ini, the
 * physics hash) only when they differ from their defaults, so those runs keep their physics
 * hash and still resume. */
static const char *const quiet_keys[] = {"steric_strength", "steric_range"};

static int quiet_at_default(const key *k, const void *base)
{
    size_t i;
    double v;
    if (k->type != K_REAL)
        return 0;
    for (i = 0; i < sizeof quiet_keys / sizeof quiet_keys[0]; i++)
        if (!strcmp(k->name, quiet_keys[i])) {
            memcpy(&v, (const char *)base + k->off, sizeof v);
            return v == strtod(k->def, 0);
        }
    return 0;
}

static void write_section(FILE *to, int s, const void *base)
{
    size_t i;
    fprintf(to, "[%s]\n", section_names[s]);
    for (i = 0; i < NKEYS; i++)
        if (keys[i].section == s && !quiet_at_default(&keys[i], base)) {
            fprintf(to, "%s = ", keys[i].name);
            write_value(to, &keys[i], base);
            fputc('\n', to);
        }
    fputc('\n', to);
}

int skein_cfg_write(const skein_cfg *cfg, FILE *to)
{
    long i;
    write_section(to, S_RUN, &cfg->run);
    write_section(to, S_FLUID, &cfg->fluid);
    write_section(to, S_PERIPHERY, &cfg->periphery);
    /* the carpet has no discrete fibers: its run.ini leaves [fibers] out unless the file gave it
     * (then `skein run` refuses the file, naming the section) */
    if (!cfg->has_carpet || cfg->lines.section[S_FIBERS])
        write_section(to, S_FIBERS, &cfg->fibers);
    for (i = 0; i < cfg->n_fiber; i++)
        write_section(to, S_FIBER, &cfg->fiber[i]);
    for (i = 0; i < cfg->n_point_force; i++)
        write_section(to, S_POINT_FORCE, &cfg->point_force[i]);
    if (cfg->has_nucleus)
        write_section(to, S_NUCLEUS, &cfg->nucleus);
    if (cfg->has_carpet)
        write_section(to, S_CARPET, &cfg->carpet);
    write_section(to, S_OUTPUT, &cfg->output);
    return ferror(to) ? -1 : 0;
}

int skein_cfg_key_at(size_t i, const char **section, const char **name)
{
    if (i >= NKEYS)
        return 0;
    *section = section_names[keys[i].section];
    *name = keys[i].name;
    return 1;
}

void skein_cfg_print_keys(FILE *to)
{
    size_t i;
    int last = -1;
    fputs("Configuration keys (INI). [fiber] and [point_force] may repeat; [carpet] selects the\n"
          "active-carpet model; [nucleus] adds a held no-slip sphere (either model). Comments start with ; or #.\n", to);
    for (i = 0; i < NKEYS; i++) {
        const key *k = &keys[i];
        char range[160];
        if (k->section != last) {
            fprintf(to, "\n[%s]\n", section_names[k->section]);
            last = k->section;
        }
        format_range(k, range, sizeof range);
        fprintf(to, "  %-20s default %-12s %s\n  %-20s allowed %s%s%s\n", k->name,
                *k->def ? k->def : "\"\"", k->help, "", range, k->limit ? " <= " : "",
                k->limit ? k->limit : "");
    }
}

void skein_cfg_resolve_path(const skein_cfg *cfg, const char *rel, char *out, size_t outlen)
{
    const char *slash = strrchr(cfg->path, '/');
    if (rel[0] == '/' || !slash)
        snprintf(out, outlen, "%s", rel);
    else
        snprintf(out, outlen, "%.*s/%s", (int)(slash - cfg->path), cfg->path, rel);
}
