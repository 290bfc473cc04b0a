/* Rows of `skein info`. Add a row per public caller-owned struct (state, workspace) and a
 * row in extra_sizes per compile-time size a module adds to skein_config.h. */
#include "skein.h"
#include "skein_footprint.h"

const skein_tool_footprint skein_tool_footprints[] = {
    {"skein_build_info_t", sizeof(skein_build_info_t)},
    {0, 0}
};

const skein_tool_footprint skein_tool_extra_sizes[] = {
    {0, 0}
};
