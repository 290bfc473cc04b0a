/* skein: the host driver. Dispatches to the subcommands in tools/cmd_*.c. */
#include <stdio.h>
#include <string.h>
#include "skein_tools.h"

int main(int argc, char **argv)
{
    return skein_tool_main(argc, argv);
}
