/* Rows of `skein info`. Add a row per public caller-owned struct (state, workspace) and a
 * row in extra_sizes per compile-time size a module adds to skein_config.h. */
#include "skein.h"
#include "skein_track.h"
#include "skein_footprint.h"

const skein_tool_footprint skein_tool_footprints[] = {
    {"skein_build_info_t", sizeof(skein_build_info_t)},
    {"skein_wall_geom", sizeof(skein_wall_geom)},
    {"skein_wall_solver", sizeof(skein_wall_solver)},
    {"skein_wall_work", sizeof(skein_wall_work)},
    {"skein_wall_dense", sizeof(skein_wall_dense)},
    {"skein_fiber_set", sizeof(skein_fiber_set)},
    {"skein_fiber_workspace", sizeof(skein_fiber_workspace)},
    {"skein_fiber_block", sizeof(skein_fiber_block)},
    {"skein_sim (coupled state)", sizeof(skein_sim)},
    {"skein_sim_work (coupled scratch)", sizeof(skein_sim_work)},
    {"skein_cell (cell model: sim + wall + samples)", sizeof(skein_cell)},
    {"skein_cell_work (cell model scratch)", sizeof(skein_cell_work)},
    {"skein_anchors", sizeof(skein_anchors)},
    {"skein_anchor_work", sizeof(skein_anchor_work)},
    {"skein_carpet", sizeof(skein_carpet)},
    {"skein_carpet_work", sizeof(skein_carpet_work)},
    {"skein_track_detect_ws", sizeof(skein_track_detect_ws)},
    {"skein_track_link_ws", sizeof(skein_track_link_ws)},
    {"skein_track_bins", sizeof(skein_track_bins)},
    {"skein_analysis_grid", sizeof(skein_analysis_grid)},
    {"skein_analysis_hodge_ws", sizeof(skein_analysis_hodge_ws)},
    {0, 0}
};

const skein_tool_footprint skein_tool_extra_sizes[] = {
    {"SKEIN_ANCHOR_TABLE_U", SKEIN_ANCHOR_TABLE_U},
    {"SKEIN_ANCHOR_TABLE_V", SKEIN_ANCHOR_TABLE_V},
    {"SKEIN_WALL_MAX_RINGS", SKEIN_WALL_MAX_RINGS},
    {"SKEIN_WALL_MAX_AZIMUTH", SKEIN_WALL_MAX_AZIMUTH},
    {"SKEIN_MAX_DENSE_WALL_NODES", SKEIN_MAX_DENSE_WALL_NODES},
    {"SKEIN_WALL_MAX_PROFILE", SKEIN_WALL_MAX_PROFILE},
    {"SKEIN_MAX_CARPET_NODES", SKEIN_MAX_CARPET_NODES},
    {"SKEIN_MAX_NUCLEUS_NODES", SKEIN_MAX_NUCLEUS_NODES},
    {"SKEIN_CARPET_MAX_UPSAMPLE", SKEIN_CARPET_MAX_UPSAMPLE},
    {"SKEIN_CARPET_MAX_INTERIOR", SKEIN_CARPET_MAX_INTERIOR},
    {"SKEIN_TRACK_MAX_SPOTS", SKEIN_TRACK_MAX_SPOTS},
    {"SKEIN_TRACK_MAX_FRAMES", SKEIN_TRACK_MAX_FRAMES},
    {"SKEIN_TRACK_MAX_VOXELS", SKEIN_TRACK_MAX_VOXELS},
    {"SKEIN_TRACK_MAX_LINE", SKEIN_TRACK_MAX_LINE},
    {"SKEIN_TRACK_MAX_KERNEL", SKEIN_TRACK_MAX_KERNEL},
    {"SKEIN_TRACK_MAX_CANDIDATES", SKEIN_TRACK_MAX_CANDIDATES},
    {"SKEIN_TRACK_LAP_MAX_ROWS", SKEIN_TRACK_LAP_MAX_ROWS},
    {"SKEIN_TRACK_LAP_MAX_COLS", SKEIN_TRACK_LAP_MAX_COLS},
    {"SKEIN_TRACK_LAP_MAX_CELLS", SKEIN_TRACK_LAP_MAX_CELLS},
    {"SKEIN_ANALYSIS_MAX_THETA", SKEIN_ANALYSIS_MAX_THETA},
    {"SKEIN_ANALYSIS_MAX_PHI", SKEIN_ANALYSIS_MAX_PHI},
    {"SKEIN_ANALYSIS_MAX_DEFECTS", SKEIN_ANALYSIS_MAX_DEFECTS},
    {"SKEIN_ANALYSIS_MAX_CURVE", SKEIN_ANALYSIS_MAX_CURVE},
    {"SKEIN_CELL_MAX_SAMPLES", SKEIN_CELL_MAX_SAMPLES},
    {"SKEIN_TRACK_MAX_BINS", SKEIN_TRACK_MAX_BINS},
    {0, 0}
};
