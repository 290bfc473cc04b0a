/* The command table and dispatcher of the `skein` driver. */
#include <stdio.h>
#include <string.h>
#include "skein_tools.h"
#include "config.h"

static const char info_usage[] =
    "usage: skein info\n"
    "  Prints the version, the size preset, port and algebra backend this binary was built\n"
    "  with, every compile-time size and the memory footprint of the main objects.\n";
static const char help_usage[] =
    "usage: skein help [COMMAND | config]\n"
    "  Without argument: list the commands. `skein help config` lists every configuration\n"
    "  key with its type, default and allowed range.\n";

static const char run_usage[] =
    "usage: skein run CONFIG.ini [-o DIR] [-t THREADS] [--resume] [--quiet]\n"
    "  Runs the simulation CONFIG describes (fibers, point forces or the active carpet) and\n"
    "  writes DIR (default CONFIG without .ini plus .out): run.ini (resolved config),\n"
    "  series.csv (one row per output interval, step 0 first), frames/*.vtp, wall.vtp,\n"
    "  checkpoint.skc and log.txt. Ctrl-C writes a checkpoint; --resume continues from it.\n"
    "  -t THREADS overrides [run] threads (0 = all cores); results do not depend on it.\n"
    "  Exit: 0 done, 1 numerical or I/O failure, 2 bad input, 128+signal when interrupted.\n";

const skein_cmd skein_tool_commands[] = {
    {"run", skein_cmd_run, "run a simulation from a config file", run_usage},
    {"info", skein_cmd_info, "build info, compile-time sizes and memory footprint", info_usage},
    {"help", skein_cmd_help, "help on commands and configuration keys", help_usage},
    {0, 0, 0, 0}
};

int skein_tool_wants_help(int argc, char **argv)
{
    int i;
    for (i = 1; i < argc; i++)
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help"))
            return 1;
    return 0;
}

int skein_tool_print_usage(const char *command, FILE *to)
{
    const skein_cmd *c;
    for (c = skein_tool_commands; c->name; c++)
        if (!strcmp(c->name, command)) {
            fputs(c->usage, to);
            return 0;
        }
    return -1;
}

static void list_commands(FILE *to)
{
    const skein_cmd *c;
    fputs("usage: skein COMMAND [options]   (skein help COMMAND, or COMMAND --help)\n\ncommands:\n", to);
    for (c = skein_tool_commands; c->name; c++)
        fprintf(to, "  %-10s %s\n", c->name, c->summary);
}

int skein_cmd_help(int argc, char **argv)
{
    if (argc < 2) {
        list_commands(stdout);
        return SKEIN_EXIT_OK;
    }
    if (!strcmp(argv[1], "config")) {
        skein_cfg_print_keys(stdout);
        return SKEIN_EXIT_OK;
    }
    if (skein_tool_print_usage(argv[1], stdout) == 0)
        return SKEIN_EXIT_OK;
    fprintf(stderr, "skein help: unknown topic '%s'\n", argv[1]);
    list_commands(stderr);
    return SKEIN_EXIT_USAGE;
}

int skein_tool_main(int argc, char **argv)
{
    const skein_cmd *c;
    if (argc < 2) {
        list_commands(stderr);
        return SKEIN_EXIT_USAGE;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help")) {
        list_commands(stdout);
        return SKEIN_EXIT_OK;
    }
    if (!strcmp(argv[1], "--version")) {
        char *v[] = {"info", 0};
        return skein_cmd_info(1, v);
    }
    for (c = skein_tool_commands; c->name; c++)
        if (!strcmp(c->name, argv[1])) {
            if (skein_tool_wants_help(argc - 1, argv + 1)) {
                fputs(c->usage, stdout);
                return SKEIN_EXIT_OK;
            }
            return c->fn(argc - 1, argv + 1);
        }
    fprintf(stderr, "skein: unknown command '%s'\n", argv[1]);
    list_commands(stderr);
    return SKEIN_EXIT_USAGE;
}
