/* Models `skein run` can drive, chosen by the config: [carpet] selects the active carpet,
 * everything else (fibers, point forces, free space) is the fiber model. */
#include <stddef.h>
#include "model.h"

const skein_model_ops *skein_tool_model_for(const skein_cfg *cfg)
{
    if (!cfg->has_carpet)
        return &skein_model_cell;
    return &skein_model_carpet;
}
