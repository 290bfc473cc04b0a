/* Minimal embedding example: link against the installed static library with
 *   cc embed.c $(pkg-config --cflags --libs skein)
 * All skein objects are caller-owned; nothing here allocates. */
#include <stdio.h>
#include "skein.h"

int main(void)
{
    const skein_build_info_t *b = skein_build_info();
    printf("skein %s (preset %s): up to %ld fibers x %ld nodes, %ld wall nodes\n", b->version,
           b->preset, b->max_fibers, b->fiber_nodes, b->max_wall_nodes);
    printf("status %d means: %s\n", SKEIN_ERR_DT_MIN, skein_status_str(SKEIN_ERR_DT_MIN));
    return 0;
}
