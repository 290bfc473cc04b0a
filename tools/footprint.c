/* Rows of `skein info`. Add a row per public caller-owned struct (state, workspace) and a
 * row in extra_sizes per compile-time size a module adds to skein_config.h. */
#include "skein.h"
#include "skein_track.h"
#include "skein_footprint.h"

const skein_tool_footprint skein_tool_footprints[] = {
    {"skein_build_info_t", sizeof(skein_build_info_t), 0},
    {"skein_wall_geom", sizeof(skein_wall_geom), "skein_cell"},
    {"skein_wall_solver", sizeof(skein_wall_solver), "skein_cell"},
    {"skein_wall_work", sizeof(skein_wall_work), "skein_cell_work"},
    {"skein_wall_dense", sizeof(skein_wall_dense), 0},
    {"skein_fiber_set", sizeof(skein_fiber_set), "skein_sim"},
    {"skein_fiber_workspace", sizeof(skein_fiber_workspace), 0},
    {"skein_fiber_block", sizeof(skein_fiber_block), "skein_sim_work"},
    {"skein_sim (coupled state)", sizeof(skein_sim), "skein_cell"},
    {"skein_sim_work (coupled scratch)", sizeof(skein_sim_work), "skein_cell_work"},
    {"skein_cell (cell model: sim + wall + samples)", sizeof(skein_cell), 0},
    {"skein_cell_work (cell model scratch)", sizeof(skein_cell_work), 0},
    {"skein_anchors", sizeof(skein_anchors), "skein_cell_work"},
    {"skein_anchor_work", sizeof(skein_anchor_work), "skein_cell_work"},
    {"skein_carpet", sizeof(skein_carpet), 0},
    {"skein_carpet_work", sizeof(skein_carpet_work), 0},
    {"skein_track_detect_ws", sizeof(skein_track_detect_ws), 0},
    {"skein_track_link_ws", sizeof(skein_track_link_ws), 0},
    {"skein_track_bins", sizeof(skein_track_bins), 0},
    {"skein_analysis_grid", sizeof(skein_analysis_grid), 0},
    {"skein_analysis_hodge_ws", sizeof(skein_analysis_hodge_ws), 0},
    {0, 0, 0}
};

const skein_tool_footprint skein_tool_extra_sizes[] = {
    {"SKEIN_ANCHOR_TABLE_U", SKEIN_ANCHOR_TABLE_U, 0},
    {"SKEIN_ANCHOR_TABLE_V", SKEIN_ANCHOR_TABLE_V, 0},
    {"SKEIN_WALL_MAX_RINGS", SKEIN_WALL_MAX_RINGS, 0},
    {"SKEIN_WALL_MAX_AZIMUTH", SKEIN_WALL_MAX_AZIMUTH, 0},
    {"SKEIN_MAX_DENSE_WALL_NODES", SKEIN_MAX_DENSE_WALL_NODES, 0},
    {"SKEIN_WALL_MAX_PROFILE", SKEIN_WALL_MAX_PROFILE, 0},
    {"SKEIN_MAX_CARPET_NODES", SKEIN_MAX_CARPET_NODES, 0},
    {"SKEIN_MAX_NUCLEUS_NODES", SKEIN_MAX_NUCLEUS_NODES, 0},
    {"SKEIN_CARPET_MAX_UPSAMPLE", SKEIN_CARPET_MAX_UPSAMPLE, 0},
    {"SKEIN_CARPET_MAX_INTERIOR", SKEIN_CARPET_MAX_INTERIOR, 0},
    {"SKEIN_TRACK_MAX_SPOTS", SKEIN_TRACK_MAX_SPOTS, 0},
    {"SKEIN_TRACK_MAX_FRAMES", SKEIN_TRACK_MAX_FRAMES, 0},
    {"SKEIN_TRACK_MAX_VOXELS", SKEIN_TRACK_MAX_VOXELS, 0},
    {"SKEIN_TRACK_MAX_LINE", SKEIN_TRACK_MAX_LINE, 0},
    {"SKEIN_TRACK_MAX_KERNEL", SKEIN_TRACK_MAX_KERNEL, 0},
    {"SKEIN_TRACK_MAX_CANDIDATES", SKEIN_TRACK_MAX_CANDIDATES, 0},
    {"SKEIN_TRACK_LAP_MAX_ROWS", SKEIN_TRACK_LAP_MAX_ROWS, 0},
    {"SKEIN_TRACK_LAP_MAX_COLS", SKEIN_TRACK_LAP_MAX_COLS, 0},
    {"SKEIN_TRACK_LAP_MAX_CELLS", SKEIN_TRACK_LAP_MAX_CELLS, 0},
    {"SKEIN_ANALYSIS_MAX_THETA", SKEIN_ANALYSIS_MAX_THETA, 0},
    {"SKEIN_ANALYSIS_MAX_PHI", SKEIN_ANALYSIS_MAX_PHI, 0},
    {"SKEIN_ANALYSIS_MAX_DEFECTS", SKEIN_ANALYSIS_MAX_DEFECTS, 0},
    {"SKEIN_ANALYSIS_MAX_CURVE", SKEIN_ANALYSIS_MAX_CURVE, 0},
    {"SKEIN_CELL_MAX_SAMPLES", SKEIN_CELL_MAX_SAMPLES, 0},
    {"SKEIN_TRACK_MAX_BINS", SKEIN_TRACK_MAX_BINS, 0},
    {0, 0, 0}
};
