/* `skein sample CONFIG --points pts.csv [-o out.csv]`: the flow velocity at given points
 * for the t = 0 state of a configuration: point forces/torques (singular Stokeslets and
 * rotlets, exact free-space field) plus the no-slip wall's response.
 *
 * The wall quadrature surface (attachment surface x [periphery] offset) is the physical
 * boundary: a point must lie strictly inside it, otherwise the command fails with exit 2
 * naming the point. The flow is the model's (tools/model_cell.c: fibers, point forces, wall);
 * for a run directory it is the state of DIR/checkpoint.skc. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_tools.h"
#include "config.h"
#include "fileio.h"
#include "profile.h"
#include "checkpoint.h"
#include "model.h"

/* The flow of the fiber model's state at the points: t = 0 of the config, or the run
 * directory's checkpoint when there is one. */
static int sample_model(const skein_cfg *cfg, const char *dir, size_t n, double *const *p, double **u,
                        long *bad, char *err, size_t errlen)
{
    const skein_model_ops *ops = skein_tool_model_for(cfg);
    void *model = NULL;
    int rc, i;
    *bad = -1;
    for (i = 0; i < 3; i++)
        if (!(u[i] = calloc(n ? n : 1, sizeof *u[i]))) {
            snprintf(err, errlen, "out of memory");
            return SKEIN_EXIT_RUNTIME;
        }
    if (!ops || !ops->sample) {
        snprintf(err, errlen, "%s: this model cannot be sampled", cfg->path);
        return SKEIN_EXIT_USAGE;
    }
    if ((rc = ops->create(cfg, &model, err, errlen)) != 0)
        return rc;
    if (dir) {
        char ck[SKEIN_CFG_PATH_MAX + 32];
        struct stat sb;
        snprintf(ck, sizeof ck, "%s/checkpoint.skc", dir);
        if (stat(ck, &sb) == 0) {
            skein_tool_ckpt_info info;
            unsigned char *payload = NULL;
            size_t len = 0;
            if (skein_tool_ckpt_read(ck, &info, &payload, &len, err, errlen) != 0) {
                ops->destroy(model);
                return SKEIN_EXIT_USAGE;
            }
            if (strcmp(info.model, ops->name) != 0 || len != ops->state_bytes(model) ||
                ops->load_state(model, payload, len) != 0) {
                snprintf(err, errlen, "%s: checkpoint does not match %s/run.ini", ck, dir);
                free(payload);
                ops->destroy(model);
                return SKEIN_EXIT_USAGE;
            }
            free(payload);
            fprintf(stderr, "skein sample: state of %s at t = %.9g (step %llu)\n", ck, info.t,
                    (unsigned long long)info.step);
        }
    }
    rc = ops->sample(model, n, p[0], p[1], p[2], u[0], u[1], u[2], bad, err, errlen);
    ops->destroy(model);
    return rc;
}

static void usage_error(const char *msg)
{
    fprintf(stderr, "skein sample: %s\n", msg);
    skein_tool_print_usage("sample", stderr);
}

int skein_cmd_sample(int argc, char **argv)
{
    const char *cfg_arg = NULL, *pts_path = NULL, *out_path = NULL;
    static const char *const names[3] = {"x", "y", "z"};
    char err[SKEIN_CFG_ERR_MAX + 256], cfgpath[SKEIN_CFG_PATH_MAX + 16];
    skein_cfg *cfg = NULL;
    long bad = -1;
    int cfg_is_dir = 0;
    double *p[3] = {NULL, NULL, NULL}, *u[3] = {NULL, NULL, NULL};
    int *lines = NULL, rc = SKEIN_EXIT_OK, i;
    size_t n = 0, k;
    struct stat sb;
    FILE *out = stdout;
    skein_tool_afile af;

    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--points") && i + 1 < argc)
            pts_path = argv[++i];
        else if (!strcmp(argv[i], "-o") && i + 1 < argc)
            out_path = argv[++i];
        else if (argv[i][0] == '-') {
            snprintf(err, sizeof err, "unknown or incomplete option '%s'", argv[i]);
            usage_error(err);
            return SKEIN_EXIT_USAGE;
        } else if (!cfg_arg)
            cfg_arg = argv[i];
        else {
            snprintf(err, sizeof err, "unexpected argument '%s'", argv[i]);
            usage_error(err);
            return SKEIN_EXIT_USAGE;
        }
    }
    if (!cfg_arg || !pts_path) {
        usage_error("needs CONFIG (or run DIR) and --points FILE.csv");
        return SKEIN_EXIT_USAGE;
    }
    /* a run directory: its resolved run.ini (the t = 0 state; checkpoints come later) */
    if (stat(cfg_arg, &sb) == 0 && S_ISDIR(sb.st_mode)) {
        cfg_is_dir = 1;
        snprintf(cfgpath, sizeof cfgpath, "%s/run.ini", cfg_arg);
    }
    else
        snprintf(cfgpath, sizeof cfgpath, "%s", cfg_arg);
    cfg = malloc(sizeof *cfg);
    if (!cfg) {
        fprintf(stderr, "skein sample: out of memory\n");
        return SKEIN_EXIT_RUNTIME;
    }
    if (skein_cfg_load(cfgpath, cfg, err, sizeof err) != 0) {
        fprintf(stderr, "skein sample: %s\n", err);
        free(cfg);
        return SKEIN_EXIT_USAGE;
    }
    if (skein_tool_csv_read(pts_path, 3, names, p, &n, &lines, err, sizeof err) != 0) {
        fprintf(stderr, "skein sample: %s\n", err);
        rc = SKEIN_EXIT_USAGE;
        goto done;
    }
    if (cfg->has_carpet && cfg->n_point_force > 0)
        fprintf(stderr, "skein sample: note: %s: [point_force] sections are not part of the "
                "carpet model's flow and are ignored\n", cfgpath);
    if (cfg->run.threads >= 0 && skein_port_set_threads((int)cfg->run.threads) != SKEIN_OK)
        skein_port_set_threads(1);
    rc = sample_model(cfg, cfg_is_dir ? cfg_arg : NULL, n, p, u, &bad, err, sizeof err);
    if (rc == 2 && bad >= 0) {
        fprintf(stderr, "skein sample: %s:%d: %s (the wall surface = offset %.17g x the [periphery] surface)\n",
                pts_path, lines[bad], err, cfg->periphery.offset);
        goto done;
    }
    if (rc) {
        fprintf(stderr, "skein sample: %s\n", err);
        goto done;
    }
    if (out_path && !(out = skein_tool_afile_open(&af, out_path))) {
        fprintf(stderr, "skein sample: %s: cannot write: %s\n", out_path, strerror(errno));
        rc = SKEIN_EXIT_RUNTIME;
        goto done;
    }
    fprintf(out, "x,y,z,ux,uy,uz\n");
    for (k = 0; k < n; k++)
        fprintf(out, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", p[0][k], p[1][k], p[2][k], u[0][k], u[1][k],
                u[2][k]);
    if (out_path) {
        if (skein_tool_afile_commit(&af) != 0) {
            fprintf(stderr, "skein sample: %s: write failed: %s\n", out_path, strerror(errno));
            rc = SKEIN_EXIT_RUNTIME;
        }
    } else if (fflush(stdout) != 0) {
        rc = SKEIN_EXIT_RUNTIME;
    }
done:
    skein_tool_csv_free(3, p, lines);
    for (i = 0; i < 3; i++)
        free(u[i]);
    free(cfg);
    return rc;
}
