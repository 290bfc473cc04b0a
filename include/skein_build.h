/* Build identification: version and the compile-time sizes this library was built with. */
#ifndef SKEIN_BUILD_H
#define SKEIN_BUILD_H

#include <stddef.h>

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
} skein_build_info_t;

/* The build of the library that is linked in; the pointer refers to constant storage. */
const skein_build_info_t *skein_build_info(void);

#endif
