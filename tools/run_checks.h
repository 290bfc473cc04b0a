/* Checks of a parsed configuration against the model that will run it, made by `skein run`
 * before the model is built and before any step (issue 20): a config that parses but
 * cannot describe the physics it names is refused with exit 2 instead of running to exit 0.
 *   - sections the model does not read ([fibers], [fiber], [point_force] for the active
 *     carpet);
 *   - output that would run away: more than SKEIN_RUN_MAX_OUTPUTS series rows (each with its
 *     frames) or SKEIN_RUN_MAX_CHECKPOINTS checkpoints up to t_final;
 *   - the carpet's and the nucleus's ring grids above their compile-time maxima (with the
 *     line and the shipped preset that holds them);
 *   - a nucleus that reaches outside the wall; in the fiber model also a nucleus with
 *     near_wall = on or without a wall (a nucleus the fibers overlap is refused by the
 *     kernel's init, with the [nucleus] line);
 *   - revolution profiles whose x is not strictly monotone from pole to pole;
 *   - fibers that leave the wall along their initial (straight, clamped) direction, for
 *     [fiber] sections and for [fibers] count placed on the attachment surface exactly as the
 *     fiber model places them (same kernel placement, same seed).
 * Messages are one line, "FILE:LINE: [section] key = value: problem; what fits". */
#ifndef SKEIN_TOOLS_RUN_CHECKS_H
#define SKEIN_TOOLS_RUN_CHECKS_H

#include <stddef.h>
#include "config.h"

/* The limits SKEIN_RUN_MAX_OUTPUTS and SKEIN_RUN_MAX_CHECKPOINTS are in config.h (the key
 * help text quotes them). */

/* model: the name of the model that runs cfg ("fibers", "carpet"). Returns 0, 2 with a
 * one-line message in err (bad input), or 1 (out of memory, message in err). */
int skein_tool_run_checks(const skein_cfg *cfg, const char *model, char *err, size_t errlen);

#endif
