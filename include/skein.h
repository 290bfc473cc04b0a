/* skein.h: the one header an embedding program includes.
 * skein is an allocation-free C99 library: every object is a struct whose size is fixed by
 * skein_config.h; the caller owns all memory (static storage works); every fallible call
 * returns skein_status; the library never prints, exits, allocates or reads a clock. */
#ifndef SKEIN_H
#define SKEIN_H

#include <stddef.h>
#include <stdint.h>

#include "skein_config.h"
#include "skein_status.h"
#include "skein_build.h"
#include "skein_stokes.h"
#include "skein_fmm.h"
#include "skein_tree.h"
#include "skein_gmres.h"
#include "skein_wall.h"
#include "skein_nucleus.h"
#include "skein_fiber.h"
#include "skein_sim.h"
#include "skein_cell.h"
#include "skein_anchor.h"
#include "skein_flowfit.h"
#include "skein_rng.h"
#include "skein_quad.h"
#include "skein_carpet.h"
#include "skein_analysis.h"

/* ABI guard (skein_build.h): this reference makes a program compiled with other sizes than
 * the library fail to link. */
#if defined(__GNUC__) || defined(__clang__)
static const char *const skein_abi_guard_ __attribute__((used, unused)) = SKEIN_ABI_SYMBOL;
#endif

#endif
