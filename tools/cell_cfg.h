/* Configuration -> the kernel's cell-model parameters (include/skein_cell.h), host side:
 * [run], [fluid], [periphery], [fibers], [fiber] and [point_force] map onto
 * skein_cell_params; the revolution profile CSV and the initial-state file are read here
 * and kept in skein_tool_cell_inputs (the params point into it during skein_cell_init).
 * Messages for a failed init are formatted from the kernel's diagnosis. */
#ifndef SKEIN_TOOLS_CELL_CFG_H
#define SKEIN_TOOLS_CELL_CFG_H

#include <stddef.h>
#include "skein_cell.h"
#include "config.h"

typedef struct skein_tool_cell_inputs {
    double *profile[2];          /* x, r columns of the revolution profile */
    double *anchors, *dirs;      /* [fiber] sections, 3 doubles each */
    unsigned char *state;        /* the initial-state file's payload */
} skein_tool_cell_inputs;

/* The parameters of cfg without reading any file (what `skein help config` defaults map to;
 * tests/test_config.c compares them with skein_cell_params_default). */
void skein_tool_cell_params_of(const skein_cfg *cfg, skein_cell_params *p);

/* skein_tool_cell_params_of plus the files and [fiber] sections the params point to (in in;
 * free with skein_tool_cell_inputs_free). Returns 0, 2 (bad input) or 1 (out of memory) with
 * a message. */
int skein_tool_cell_params(const skein_cfg *cfg, skein_cell_params *p, skein_tool_cell_inputs *in,
                           char *err, size_t errlen);

void skein_tool_cell_inputs_free(skein_tool_cell_inputs *in);

/* One-line message for a failed skein_cell_init (c->diag); returns 2 for bad input, 1 for a
 * runtime failure. */
int skein_tool_cell_init_message(const skein_cfg *cfg, const skein_cell *c, skein_status st, char *err,
                                 size_t errlen);

#endif
