/* Host-side tools (the `skein` driver): command table and shared helpers. Everything here
 * may allocate, print and exit codes; the core (core/) does none of that. */
#ifndef SKEIN_TOOLS_H
#define SKEIN_TOOLS_H

#include <stdio.h>

/* Exit codes of every command (architecture.md). */
enum { SKEIN_EXIT_OK = 0, SKEIN_EXIT_RUNTIME = 1, SKEIN_EXIT_USAGE = 2 };

typedef int (*skein_cmd_fn)(int argc, char **argv); /* argv[0] is the command name */

typedef struct skein_cmd {
    const char *name;
    skein_cmd_fn fn;
    const char *summary; /* one line for `skein help` */
    const char *usage;   /* full text for `skein help NAME` and NAME --help */
} skein_cmd;

/* Table of commands, terminated by a {0} entry (tools/commands.c). */
extern const skein_cmd skein_tool_commands[];

int skein_tool_main(int argc, char **argv);

/* True if argv has -h or --help; commands call this first and print their usage. */
int skein_tool_wants_help(int argc, char **argv);
int skein_tool_print_usage(const char *command, FILE *to);

int skein_cmd_info(int argc, char **argv);

struct skein_cfg;

int skein_cmd_sample(int argc, char **argv);
int skein_cmd_run(int argc, char **argv);
int skein_cmd_help(int argc, char **argv);
int skein_cmd_track(int argc, char **argv);
int skein_cmd_synth(int argc, char **argv);
int skein_cmd_analyze(int argc, char **argv);
int skein_cmd_perturb(int argc, char **argv);

#endif
