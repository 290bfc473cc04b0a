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

/* Active carpet (tools/model_carpet.c): flow velocity at n points for the t = 0 polarity of a
 * [carpet] config, for `skein sample`. Returns 0, 2 (bad input: a point outside the fluid,
 * bad [carpet]/[nucleus]) or 1 (runtime failure), with a one-line message in err. */
struct skein_cfg;
int skein_tool_carpet_sample(const struct skein_cfg *cfg, size_t n, const double *x, const double *y,
                             const double *z, double *ux, double *uy, double *uz, char *err, size_t errlen);
int skein_cmd_sample(int argc, char **argv);
int skein_cmd_run(int argc, char **argv);
int skein_cmd_help(int argc, char **argv);
int skein_cmd_track(int argc, char **argv);
int skein_cmd_synth(int argc, char **argv);
int skein_cmd_analyze(int argc, char **argv);
int skein_cmd_perturb(int argc, char **argv);

#endif
