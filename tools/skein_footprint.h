/* Memory footprint table printed by `skein info`: one row per caller-owned object type.
 * Each module adds its structs in tools/footprint.c (sizeof of the public types). */
#ifndef SKEIN_FOOTPRINT_H
#define SKEIN_FOOTPRINT_H

#include <stddef.h>

typedef struct skein_tool_footprint {
    const char *name;
    size_t bytes;
    const char *in; /* the object that holds this one (not added to the total again), or 0 */
} skein_tool_footprint;

extern const skein_tool_footprint skein_tool_footprints[];  /* {0} terminated */
extern const skein_tool_footprint skein_tool_extra_sizes[]; /* further compile-time sizes */

#endif
