/* The run configuration (INI), host side. One struct holds every section; skein_cfg_load
 * fills defaults, parses the file and validates every value against the key table in
 * tools/config.c (the single source of keys, defaults, ranges and help text, printed by
 * `skein help config`). Errors are one line: "FILE:LINE: [section] key = value: problem
 * (allowed ...)", and the commands exit with code 2 on them. */
#ifndef SKEIN_TOOLS_CONFIG_H
#define SKEIN_TOOLS_CONFIG_H

#include <stdio.h>
#include "skein.h"

#define SKEIN_CFG_PATH_MAX 1024

/* Most series rows (each with its frames) one run may write up to t_final: 1e5 rows plus
 * their frames is already tens of GB for a large cell (`skein run` refuses more, exit 2). */
#ifndef SKEIN_RUN_MAX_OUTPUTS
#define SKEIN_RUN_MAX_OUTPUTS 100000
#endif
/* Most checkpoints one run may write (each rewrites the whole state and fsyncs it). */
#ifndef SKEIN_RUN_MAX_CHECKPOINTS
#define SKEIN_RUN_MAX_CHECKPOINTS 100000
#endif
#define SKEIN_CFG_ERR_MAX 1400

enum skein_cfg_shape {
    SKEIN_CFG_SHAPE_NONE = 0, SKEIN_CFG_SHAPE_SPHERE, SKEIN_CFG_SHAPE_SPHEROID,
    SKEIN_CFG_SHAPE_ELLIPSOID, SKEIN_CFG_SHAPE_REVOLUTION
};
enum skein_cfg_hydro { SKEIN_CFG_HYDRO_IMPLICIT = 0, SKEIN_CFG_HYDRO_LAGGED };
enum skein_cfg_placement { SKEIN_CFG_PLACE_FIBONACCI = 0, SKEIN_CFG_PLACE_RANDOM, SKEIN_CFG_PLACE_SPIRAL_RANDOM };
enum skein_cfg_mobility { SKEIN_CFG_MOB_SBT = 0, SKEIN_CFG_MOB_LEADING };
enum skein_cfg_carpet_init {
    SKEIN_CFG_CARPET_NORMAL = 0, SKEIN_CFG_CARPET_RANDOM, SKEIN_CFG_CARPET_SWIRL_X,
    SKEIN_CFG_CARPET_SWIRL_Y, SKEIN_CFG_CARPET_SWIRL_Z
};

typedef struct skein_cfg_run {
    double dt, t_final;
    long seed;
    double output_interval, checkpoint_interval;
    long threads;         /* 0 = all online cores */
    int adaptive;
    double dt_min, dt_max, length_tol, gmres_tol;
    int implicit_hydro;   /* enum skein_cfg_hydro */
    int summation;        /* enum skein_summation (direct|fast|auto, same order) */
    double summation_tol; /* relative error of the treecode sums */
    long time_order;      /* 1 backward Euler, 2 variable-step BDF2 */
    double time_tol;      /* local error per unit displacement (skein_sim.h), 0 = off */
} skein_cfg_run;

typedef struct skein_cfg_periphery {
    int shape;            /* enum skein_cfg_shape */
    double radius;        /* sphere: attachment-surface radius */
    double axes[3];       /* spheroid/ellipsoid semi-axes a b c, x = long axis */
    char profile[SKEIN_CFG_PATH_MAX]; /* revolution: CSV of x,r samples (relative to the config file) */
    long nodes;
    double offset;        /* wall = offset x attachment surface (>= 1) */
    int near_wall;        /* 0 off, 1 on: near-wall evaluation in the coupled solver */
} skein_cfg_periphery;

typedef struct skein_cfg_fibers {
    long count;
    double length;
    long nodes;
    double bending_rigidity, radius, motor_force;
    int cargo_reaction;
    int placement;        /* enum skein_cfg_placement */
    double min_spacing, perturbation;
    int mobility;         /* enum skein_cfg_mobility */
    double steric_strength, steric_range; /* skein_sim_params' soft repulsion between fibers */
    char initial_state[SKEIN_CFG_PATH_MAX]; /* fiber shapes to start from (skein perturb writes it) */
} skein_cfg_fibers;

typedef struct skein_cfg_fiber {
    double anchor[3], direction[3];
    int line;             /* line of the [fiber] header, for messages */
} skein_cfg_fiber;

typedef struct skein_cfg_point_force {
    double position[3], force[3], torque[3];
    double t_start, t_end;
    int line;
} skein_cfg_point_force;

typedef struct skein_cfg_nucleus {
    double center[3], radius;
    long nodes;
} skein_cfg_nucleus;

typedef struct skein_cfg_carpet {
    double density, activity, restoring, chi, offset;
    long nodes;
    int initial;          /* enum skein_cfg_carpet_init */
    int solver;           /* 0 mfs, 1 bie (enum skein_carpet_solver's order), 2 auto (the host picks) */
    double perturbation;
    int defect_quadrature; /* skein_carpet_params.defect_quadrature */
} skein_cfg_carpet;

typedef struct skein_cfg_output {
    int frames;
    long flow_slices;     /* planes of flow samples per frame (0 = none) */
    long flow_resolution; /* samples per side of each plane */
    long meridian;        /* carpet: meridian grid points along x (0 = no meridian output) */
    int vtk_binary;
} skein_cfg_output;

/* Sections, in the order skein_cfg_write writes them. */
enum skein_cfg_section {
    SKEIN_CFG_SEC_RUN = 0, SKEIN_CFG_SEC_FLUID, SKEIN_CFG_SEC_PERIPHERY, SKEIN_CFG_SEC_FIBERS,
    SKEIN_CFG_SEC_FIBER, SKEIN_CFG_SEC_POINT_FORCE, SKEIN_CFG_SEC_NUCLEUS, SKEIN_CFG_SEC_CARPET,
    SKEIN_CFG_SEC_OUTPUT, SKEIN_CFG_SEC_COUNT
};
#define SKEIN_CFG_MAX_KEYS 96

/* Where things were written in the file, for messages about them after parsing (0 = not
 * given: the default). Not part of the configuration: run.ini and the physics hash ignore it. */
typedef struct skein_cfg_lines {
    int section[SKEIN_CFG_SEC_COUNT]; /* line of the first header of each section */
    int key[SKEIN_CFG_MAX_KEYS];      /* line of each key of the single sections */
} skein_cfg_lines;

typedef struct skein_cfg {
    char path[SKEIN_CFG_PATH_MAX];  /* the file it was loaded from */
    skein_cfg_lines lines;
    skein_cfg_run run;
    struct skein_cfg_fluid { double viscosity; } fluid;
    skein_cfg_periphery periphery;
    skein_cfg_fibers fibers;
    long n_fiber;
    skein_cfg_fiber fiber[SKEIN_MAX_FIBERS];
    long n_point_force;
    skein_cfg_point_force point_force[SKEIN_MAX_POINT_FORCES];
    int has_nucleus;      /* a [nucleus] section was given */
    skein_cfg_nucleus nucleus;
    int has_carpet;       /* a [carpet] section was given: the active-carpet model runs */
    skein_cfg_carpet carpet;
    skein_cfg_output output;
} skein_cfg;

/* Every default (as `skein help config` prints them). */
void skein_cfg_defaults(skein_cfg *cfg);

/* Load and validate. Returns 0, or 2 with a one-line message in err (no trailing newline). */
int skein_cfg_load(const char *path, skein_cfg *cfg, char *err, size_t errlen);

/* Same from a string (tests, embedded configs); `name` is used in messages as the file. */
int skein_cfg_load_string(const char *name, const char *text, skein_cfg *cfg, char *err, size_t errlen);

/* Write the fully resolved configuration (every key, defaults filled in) as INI that
 * skein_cfg_load reads back to an identical struct (%.17g numbers). */
int skein_cfg_write(const skein_cfg *cfg, FILE *to);

/* Print the key table (section, key, type, default, range, help) for `skein help config`. */
void skein_cfg_print_keys(FILE *to);

/* Key i of the table (its section and name); 0 past the end (tests walk every key). */
int skein_cfg_key_at(size_t i, const char **section, const char **name);

/* Line at which [section] key was set; the section header's line if the key was left at
 * its default (key NULL: the header); 0 if neither was in the file. */
int skein_cfg_line(const skein_cfg *cfg, int section, const char *key);

/* Which shipped preset holds v under the compile-time maximum `macro` ("SKEIN_MAX_FIBERS",
 * ...): *fit = "small", "oocyte", "large" or NULL (none). Returns 0 if macro is unknown. */
int skein_cfg_preset_fit(const char *macro, double v, const char **fit);

/* Name of a section (enum skein_cfg_section), for messages. */
const char *skein_cfg_section_name(int section);

/* Resolve a path given in the config relative to the config file's directory. */
void skein_cfg_resolve_path(const skein_cfg *cfg, const char *rel, char *out, size_t outlen);

#endif
