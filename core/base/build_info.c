#include "skein.h"
#include "skein_port.h"
#include "skein_la.h"

#ifndef SKEIN_FP_CONTRACT
#define SKEIN_FP_CONTRACT 0
#endif

const skein_build_info_t *skein_build_info(void)
{
    static const skein_build_info_t info = {
        SKEIN_VERSION_STRING, SKEIN_PRESET_NAME, SKEIN_PORT_NAME, SKEIN_LA_NAME,
        SKEIN_MAX_FIBERS, SKEIN_FIBER_NODES, SKEIN_MAX_WALL_NODES, SKEIN_MAX_POINT_FORCES,
        SKEIN_GMRES_RESTART, SKEIN_MAX_THREADS, SKEIN_FP_CONTRACT
    };
    return &info;
}
