/* Build identification: version and the compile-time sizes this library was built with. */
#ifndef SKEIN_BUILD_H
#define SKEIN_BUILD_H

#include <stddef.h>
#include "skein_config.h"

#define SKEIN_VERSION_MAJOR 0
#define SKEIN_VERSION_MINOR 1
#define SKEIN_VERSION_PATCH 0
#define SKEIN_VERSION_STRING "0.1.0"

typedef struct skein_build_info {
    const char *version;      /* "MAJOR.MINOR.PATCH" */
    const char *preset;       /* size preset: "small", "oocyte", "large" */
    const char *port;         /* platform layer: "posix" or "null" */
    const char *linalg;       /* dense algebra backend: "openblas" or "reference" */
    long max_fibers;          /* SKEIN_MAX_FIBERS */
    long fiber_nodes;         /* SKEIN_FIBER_NODES */
    long max_wall_nodes;      /* SKEIN_MAX_WALL_NODES */
    long max_point_forces;    /* SKEIN_MAX_POINT_FORCES */
    long gmres_restart;       /* SKEIN_GMRES_RESTART */
    long max_threads;         /* SKEIN_MAX_THREADS */
    int fp_contract;          /* 1 if the build contracts a*b+c into FMA (part of the determinism contract) */
    const char *abi;          /* SKEIN_ABI_STRING: every layout-changing size, as the ABI guard names it */
    long wall_max_rings;      /* SKEIN_WALL_MAX_RINGS */
    long wall_max_azimuth;    /* SKEIN_WALL_MAX_AZIMUTH */
    long max_dense_wall_nodes;/* SKEIN_MAX_DENSE_WALL_NODES */
    long wall_max_profile;    /* SKEIN_WALL_MAX_PROFILE */
    long anchor_table_u;      /* SKEIN_ANCHOR_TABLE_U */
    long anchor_table_v;      /* SKEIN_ANCHOR_TABLE_V */
    long max_carpet_nodes;    /* SKEIN_MAX_CARPET_NODES */
    long max_nucleus_nodes;   /* SKEIN_MAX_NUCLEUS_NODES */
    long carpet_max_upsample; /* SKEIN_CARPET_MAX_UPSAMPLE */
    long carpet_max_interior; /* SKEIN_CARPET_MAX_INTERIOR */
    long analysis_max_theta;  /* SKEIN_ANALYSIS_MAX_THETA */
    long analysis_max_phi;    /* SKEIN_ANALYSIS_MAX_PHI */
    long analysis_max_defects;/* SKEIN_ANALYSIS_MAX_DEFECTS */
    long analysis_max_curve;  /* SKEIN_ANALYSIS_MAX_CURVE */
    long cell_max_samples;    /* SKEIN_CELL_MAX_SAMPLES */
} skein_build_info_t;

/* The build of the library that is linked in; the pointer refers to constant storage. */
const skein_build_info_t *skein_build_info(void);


/* ---- ABI guard -------------------------------------------------------------------------
 * Every size in skein_config.h that changes a public struct's layout is pasted into the name
 * of one object the library defines, skein_abi_1_<sizes> (1 = layout version). skein.h makes
 * every translation unit that includes it reference that name, so a program compiled with
 * other sizes than its libskein.a fails to link ("undefined reference to skein_abi_1_...")
 * instead of running on mismatched structs. The sizes must therefore be plain decimal
 * integer literals (as every preset gives them). Compilers without GNU attributes get no
 * link-time guard; they can compare skein_build_info()->abi with SKEIN_ABI_STRING. */
#define SKEIN_ABI_PASTE_(f, n, w, pf, g, th, rg, az, dw, pr, tu, tv, cn, nn, cu, ci, at, ap, ad, ac, cs, fo) \
    skein_abi_1_##f##_##n##_##w##_##pf##_##g##_##th##_##rg##_##az##_##dw##_##pr##_##tu##_##tv##_##cn##_##nn##_##cu##_##ci##_##at##_##ap##_##ad##_##ac##_##cs##_##fo
#define SKEIN_ABI_STR2_(x) #x
#define SKEIN_ABI_STR_(x) SKEIN_ABI_STR2_(x)
#define SKEIN_ABI_EXPAND_(...) SKEIN_ABI_PASTE_(__VA_ARGS__)
#define SKEIN_ABI_SIZES_                                                                       \
    SKEIN_MAX_FIBERS, SKEIN_FIBER_NODES, SKEIN_MAX_WALL_NODES, SKEIN_MAX_POINT_FORCES,         \
        SKEIN_GMRES_RESTART, SKEIN_MAX_THREADS, SKEIN_WALL_MAX_RINGS, SKEIN_WALL_MAX_AZIMUTH,  \
        SKEIN_MAX_DENSE_WALL_NODES, SKEIN_WALL_MAX_PROFILE, SKEIN_ANCHOR_TABLE_U,              \
        SKEIN_ANCHOR_TABLE_V, SKEIN_MAX_CARPET_NODES, SKEIN_MAX_NUCLEUS_NODES,                 \
        SKEIN_CARPET_MAX_UPSAMPLE, SKEIN_CARPET_MAX_INTERIOR, SKEIN_ANALYSIS_MAX_THETA,        \
        SKEIN_ANALYSIS_MAX_PHI, SKEIN_ANALYSIS_MAX_DEFECTS, SKEIN_ANALYSIS_MAX_CURVE,           \
        SKEIN_CELL_MAX_SAMPLES, SKEIN_SIM_FMM_MAX_ORDER
/* The guard object's name, e.g. skein_abi_1_3072_32_8192_16_50_64_96_192_..., and as a string. */
#define SKEIN_ABI_SYMBOL SKEIN_ABI_EXPAND_(SKEIN_ABI_SIZES_)
#define SKEIN_ABI_STRING SKEIN_ABI_STR_(SKEIN_ABI_SYMBOL)

extern const char SKEIN_ABI_SYMBOL[];

#endif
