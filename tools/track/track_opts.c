/* The options of `skein track` (every subcommand parses the same set; each uses its own). */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_tools.h"
#include "track_cmd.h"

void skein_tool_track_opts_default(skein_tool_track_opts *o)
{
    memset(o, 0, sizeof *o);
    skein_track_link_params_default(&o->lp);
    o->grid = 5; /* um: the paper's boxes */
    o->grid_rule = SKEIN_TOOL_GRID_BOXES;
    o->interp_radius = 5; /* um, --grid-rule grow only */
    o->min_vectors = 30;
    o->window = 0.75;
    o->bins = 10;
    o->slab_side = 1;
}

int skein_tool_track_usage(const char *fmt, const char *a, const char *b)
{
    fputs("skein track: ", stderr);
    fprintf(stderr, fmt, a, b);
    fputs(" (skein track --help)\n", stderr);
    return SKEIN_EXIT_USAGE;
}

#define usage_err skein_tool_track_usage

static int num(const char *opt, const char *v, double *out, int positive)
{
    char *end;
    double x;
    if (!v)
        return usage_err("%s needs a value%s", opt, "");
    errno = 0;
    x = strtod(v, &end);
    if (*end || end == v || !isfinite(x) || (positive && !(x > 0)) || (!positive && x < 0))
        return usage_err(positive ? "%s: expected a positive number, got '%s'"
                                  : "%s: expected a non-negative number, got '%s'", opt, v);
    *out = x;
    return 0;
}

const skein_tool_num_opt *skein_tool_num_opt_find(const skein_tool_num_opt *T, size_t n,
                                                  const char *a)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (!strcmp(a, T[k].name))
            return &T[k];
    return NULL;
}

double *skein_tool_num_opt_field(void *opts, const skein_tool_num_opt *e)
{
    return (double *)(void *)((char *)opts + e->off);
}

/* One option taking a number: *used = 2 if a matched. Returns 0 or the exit code. */
static int number_opt(const char *a, const char *v, skein_tool_track_opts *o, int *used)
{
    static const skein_tool_num_opt T[] = {
        {"--radius", offsetof(skein_tool_track_opts, radius), 1},
        {"--threshold", offsetof(skein_tool_track_opts, threshold), 0},
        {"--pixel-size", offsetof(skein_tool_track_opts, pixel_size), 1},
        {"--z-step", offsetof(skein_tool_track_opts, z_step), 1},
        {"--frame-interval", offsetof(skein_tool_track_opts, frame_interval), 1},
        {"--max-link", offsetof(skein_tool_track_opts, lp.max_link), 1},
        {"--max-gap-distance", offsetof(skein_tool_track_opts, lp.max_gap_distance), 1},
        {"--splitting", offsetof(skein_tool_track_opts, lp.splitting_distance), 1},
        {"--merging", offsetof(skein_tool_track_opts, lp.merging_distance), 1},
        {"--alt-factor", offsetof(skein_tool_track_opts, lp.alt_factor), 1},
        {"--percentile", offsetof(skein_tool_track_opts, lp.percentile), 1},
        {"--grid", offsetof(skein_tool_track_opts, grid), 1},
        {"--interp-radius", offsetof(skein_tool_track_opts, interp_radius), 1},
        {"--window", offsetof(skein_tool_track_opts, window), 1},
        {"--max-curl", offsetof(skein_tool_track_opts, max_curl), 0},
    };
    const skein_tool_num_opt *e = skein_tool_num_opt_find(T, sizeof T / sizeof T[0], a);
    int rc;
    if (!e)
        return 0;
    if ((rc = num(a, v, skein_tool_num_opt_field(o, e), e->positive)) != 0)
        return rc;
    *used = 2;
    if (!strcmp(a, "--radius"))
        o->have_radius = 1;
    else if (!strcmp(a, "--threshold"))
        o->have_threshold = 1;
    else if (!strcmp(a, "--max-link"))
        o->have_max_link = 1;
    else if (!strcmp(a, "--splitting"))
        o->lp.splitting = 1;
    else if (!strcmp(a, "--merging"))
        o->lp.merging = 1;
    else if (!strcmp(a, "--percentile") && o->lp.percentile > 1)
        return usage_err("%s: must be in (0, 1], got '%s'", a, v);
    return 0;
}

/* Options taking an integer count. */
static int count_opt(const char *a, const char *v, skein_tool_track_opts *o, int *used)
{
    double x;
    int rc, positive = !strcmp(a, "--channel") || !strcmp(a, "--max-gap-frames") ||
                       !strcmp(a, "--min-vectors") || !strcmp(a, "--bins");
    if (strcmp(a, "--channel") && strcmp(a, "--max-gap-frames") && strcmp(a, "--min-spots") &&
        strcmp(a, "--min-frames") && strcmp(a, "--min-vectors") && strcmp(a, "--bins") &&
        strcmp(a, "-t") && strcmp(a, "--threads"))
        return 0;
    if ((rc = num(a, v, &x, positive)) != 0)
        return rc;
    if (x != floor(x) || x > 1e9)
        return usage_err("%s: expected a whole number, got '%s'", a, v);
    *used = 2;
    if (!strcmp(a, "--channel"))
        o->channel = (int)x - 1;
    else if (!strcmp(a, "--max-gap-frames"))
        o->lp.max_gap_frames = (int)x;
    else if (!strcmp(a, "--min-spots"))
        o->lp.min_spots = (int)x;
    else if (!strcmp(a, "--min-frames"))
        o->lp.min_frames = (int)x;
    else if (!strcmp(a, "--min-vectors"))
        o->min_vectors = (long)x;
    else if (!strcmp(a, "--bins")) {
        o->bins = (int)x;
        if (o->bins > SKEIN_TRACK_MAX_BINS)
            return usage_err("--bins: must be 1..SKEIN_TRACK_MAX_BINS, got '%s'%s", v, "");
    } else {
        o->threads = (int)x;
        if (x > SKEIN_MAX_THREADS)
            return usage_err("%s: at most SKEIN_MAX_THREADS, got '%s'", a, v);
    }
    return 0;
}

/* Flags. */
static int flag_opt(const char *a, skein_tool_track_opts *o, int *used)
{
    *used = 1;
    if (!strcmp(a, "--median"))
        o->median = 1;
    else if (!strcmp(a, "--3d"))
        o->is3d = 1;
    else if (!strcmp(a, "--gap-closing"))
        o->lp.gap_closing = 1;
    else
        *used = 0;
    return 0;
}

/* Options taking a word. */
static int word_opt(const char *a, const char *v, skein_tool_track_opts *o, int *used)
{
    char *end;
    *used = 2;
    if (!strcmp(a, "-o") || !strcmp(a, "--output") || !strcmp(a, "--boundary")) {
        if (!v)
            return usage_err("%s needs a value%s", a, "");
        if (!strcmp(a, "--boundary"))
            o->boundary = v;
        else
            o->out = v;
    } else if (!strcmp(a, "--linker")) {
        if (!v || (strcmp(v, "lap") && strcmp(v, "nn")))
            return usage_err("--linker: expected lap or nn, got '%s'%s", v ? v : "", "");
        o->linker_nn = !strcmp(v, "nn");
    } else if (!strcmp(a, "--grid-rule")) {
        if (!v || (strcmp(v, "boxes") && strcmp(v, "grow")))
            return usage_err("--grid-rule: expected boxes or grow, got '%s'%s", v ? v : "", "");
        o->grid_rule = !strcmp(v, "grow") ? SKEIN_TOOL_GRID_GROW : SKEIN_TOOL_GRID_BOXES;
    } else if (!strcmp(a, "--slab-side")) {
        if (!v || (strcmp(v, "1") && strcmp(v, "+1") && strcmp(v, "-1")))
            return usage_err("--slab-side: expected +1 or -1, got '%s'%s", v ? v : "", "");
        o->slab_side = !strcmp(v, "-1") ? -1 : 1;
    } else if (!strcmp(a, "--posterior")) {
        if (!v)
            return usage_err("%s needs X,Y%s", a, "");
        o->post[0] = strtod(v, &end);
        if (*end != ',')
            return usage_err("--posterior: expected X,Y, got '%s'%s", v, "");
        o->post[1] = strtod(end + 1, &end);
        if (*end || !isfinite(o->post[0]) || !isfinite(o->post[1]))
            return usage_err("--posterior: expected X,Y, got '%s'%s", v, "");
        o->have_post = 1;
    } else
        *used = 0;
    return 0;
}

int skein_tool_track_parse(int argc, char **argv, int first, skein_tool_track_opts *o)
{
    int i;
    for (i = first; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int used = 0, rc;
        if ((rc = number_opt(a, v, o, &used)) != 0 || (!used && (rc = count_opt(a, v, o, &used)) != 0) ||
            (!used && (rc = flag_opt(a, o, &used)) != 0) ||
            (!used && (rc = word_opt(a, v, o, &used)) != 0))
            return rc;
        if (used) {
            i += used - 1;
            continue;
        }
        if (a[0] == '-' && a[1])
            return usage_err("unknown option '%s'%s", a, "");
        if (o->input)
            return usage_err("unexpected argument '%s'%s", a, "");
        o->input = a;
    }
    return 0;
}
