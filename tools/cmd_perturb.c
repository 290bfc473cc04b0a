/* skein perturb DIR --aspect AR -o NEW.ini: the paper's perturbation protocol from a sphere
 * run's last checkpoint (model.md section 1.3, docs/analysis.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_analysis.h"
#include "skein_tools.h"
#include "config.h"
#include "fileio.h"
#include "fiber_state.h"
#include "run_series.h"

static int perr(const char *msg, const char *arg)
{
    fprintf(stderr, "skein perturb: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    return SKEIN_EXIT_USAGE;
}

static void rot(const double q[9], double v[3])
{
    double t[3];
    int i;
    for (i = 0; i < 3; i++)
        t[i] = q[3 * i] * v[0] + q[3 * i + 1] * v[1] + q[3 * i + 2] * v[2];
    memcpy(v, t, sizeof t);
}

int skein_cmd_perturb(int argc, char **argv)
{
    const char *dir = NULL, *out = NULL;
    double aspect = NAN, axis[3] = {NAN, NAN, NAN}, q[9], a, b, ax2[2];
    skein_cfg *cfg = NULL;
    skein_tool_series ser;
    skein_tool_fiber_state_header h;
    const skein_fiber *fin = NULL;
    skein_fiber *fo = NULL;
    unsigned char *buf = NULL;
    char path[1400], skc[1400], err[SKEIN_CFG_ERR_MAX + 200];
    int i, ret = SKEIN_EXIT_USAGE;
    skein_status st;
    memset(&ser, 0, sizeof ser);
    for (i = 1; i < argc; i++) {
        char *e;
        if (!strcmp(argv[i], "--aspect") && i + 1 < argc) {
            aspect = strtod(argv[++i], &e);
            if (*e)
                return perr("--aspect: not a number", argv[i]);
        } else if (!strcmp(argv[i], "--axis") && i + 3 < argc) {
            int k;
            for (k = 0; k < 3; k++) {
                axis[k] = strtod(argv[++i], &e);
                if (*e)
                    return perr("--axis: not a number", argv[i]);
            }
        } else if (!strcmp(argv[i], "-o") && i + 1 < argc)
            out = argv[++i];
        else if (argv[i][0] == '-')
            return perr("unknown option or missing value", argv[i]);
        else if (!dir)
            dir = argv[i];
        else
            return perr("more than one run directory", argv[i]);
    }
    if (!dir || !out || !(aspect >= 1) || aspect > 100)
        return perr("usage: skein perturb DIR --aspect AR -o NEW.ini (AR in 1..100)", NULL);
    {
        size_t n = strlen(out);
        if (n < 5 || strcmp(out + n - 4, ".ini") || n + 1 > sizeof skc)
            return perr("-o must name a .ini file", out);
        memcpy(skc, out, n - 4);
        strcpy(skc + n - 4, ".skc");
    }
    if (!(cfg = malloc(sizeof *cfg))) {
        fprintf(stderr, "skein perturb: out of memory\n");
        return SKEIN_EXIT_RUNTIME;
    }
    skein_tool_path_join(path, sizeof path, dir, "run.ini");
    if (skein_cfg_load(path, cfg, err, sizeof err) != 0) {
        fprintf(stderr, "skein perturb: %s\n", err);
        goto done;
    }
    if (cfg->periphery.shape != SKEIN_CFG_SHAPE_SPHERE) {
        fprintf(stderr, "skein perturb: %s: [periphery] shape must be sphere (the protocol starts from a sphere)\n", path);
        goto done;
    }
    if (!isfinite(axis[0])) {
        skein_tool_path_join(path, sizeof path, dir, "series.csv");
        if (skein_tool_series_read(path, &ser, err, sizeof err) != 0) {
            fprintf(stderr, "skein perturb: %s\n", err);
            goto done;
        }
        if (ser.nrow < 1) {
            fprintf(stderr, "skein perturb: %s: no rows\n", path);
            goto done;
        }
        axis[0] = skein_tool_series_get(&ser, ser.nrow - 1, "omega_x");
        axis[1] = skein_tool_series_get(&ser, ser.nrow - 1, "omega_y");
        axis[2] = skein_tool_series_get(&ser, ser.nrow - 1, "omega_z");
        if (!isfinite(axis[0] + axis[1] + axis[2]) || axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2] == 0) {
            fprintf(stderr, "skein perturb: %s: the last row has no rotation axis (omega_x,y,z = %g %g %g); "
                            "give one with --axis X Y Z\n", path, axis[0], axis[1], axis[2]);
            goto done;
        }
    }
    skein_tool_path_join(path, sizeof path, dir, "checkpoint.skc");
    if (skein_tool_fiber_state_read(path, &h, &fin, &buf, err, sizeof err) != 0) {
        fprintf(stderr, "skein perturb: %s\n", err);
        goto done;
    }
    if (h.count < 1) {
        fprintf(stderr, "skein perturb: %s: no fibers\n", path);
        goto done;
    }
    if ((st = skein_analysis_spheroid_equal_area(cfg->periphery.radius, aspect, &a, &b)) != SKEIN_OK ||
        (st = skein_analysis_perturb_frame(axis, q)) != SKEIN_OK) {
        fprintf(stderr, "skein perturb: %s\n", skein_status_str(st));
        goto done;
    }
    ax2[0] = a;
    ax2[1] = b;
    if (!(fo = malloc((size_t)h.count * sizeof *fo))) {
        fprintf(stderr, "skein perturb: out of memory\n");
        ret = SKEIN_EXIT_RUNTIME;
        goto done;
    }
    for (i = 0; i < h.count; i++)
        if ((st = skein_analysis_perturb_fiber(&fin[i], h.nodes, q, cfg->periphery.radius, ax2, &fo[i])) != SKEIN_OK) {
            fprintf(stderr, "skein perturb: fiber %d: %s\n", i, skein_status_str(st));
            goto done;
        }
    if (skein_tool_fiber_state_write(skc, &h, fo, err, sizeof err) != 0) {
        fprintf(stderr, "skein perturb: %s\n", err);
        ret = SKEIN_EXIT_RUNTIME;
        goto done;
    }
    /* the config: same physics, spheroid wall, fibers from the state file; point forces and the
       nucleus rotated into the new frame */
    cfg->periphery.shape = SKEIN_CFG_SHAPE_SPHEROID;
    cfg->periphery.axes[0] = a;
    cfg->periphery.axes[1] = b;
    cfg->periphery.axes[2] = b;
    cfg->fibers.count = 0;
    cfg->n_fiber = 0;
    {
        const char *base = strrchr(skc, '/');
        size_t bl;
        base = base ? base + 1 : skc;
        bl = strlen(base);
        if (bl >= sizeof cfg->fibers.initial_state) {
            fprintf(stderr, "skein perturb: %s: name too long\n", skc);
            goto done;
        }
        memcpy(cfg->fibers.initial_state, base, bl + 1);
    }
    for (i = 0; i < cfg->n_point_force; i++) {
        rot(q, cfg->point_force[i].position);
        rot(q, cfg->point_force[i].force);
        rot(q, cfg->point_force[i].torque);
    }
    if (cfg->has_nucleus)
        rot(q, cfg->nucleus.center);
    {
        skein_tool_afile af;
        FILE *f = skein_tool_afile_open(&af, out);
        if (!f) {
            fprintf(stderr, "skein perturb: %s: %s\n", out, strerror(errno));
            ret = SKEIN_EXIT_RUNTIME;
            goto done;
        }
        fprintf(f, "; skein perturb %s --aspect %.17g: prolate spheroid of the sphere's area (R = %.17g),\n"
                   "; long axis perpendicular to omega = %.17g %.17g %.17g (new z); fibers from %s\n",
                dir, aspect, cfg->periphery.radius, axis[0], axis[1], axis[2], cfg->fibers.initial_state);
        if (skein_cfg_write(cfg, f) != 0 || ferror(f) || skein_tool_afile_commit(&af) != 0) {
            fprintf(stderr, "skein perturb: %s: write failed\n", out);
            ret = SKEIN_EXIT_RUNTIME;
            goto done;
        }
    }
    printf("spheroid a = %.15g b = c = %.15g (area %.15g = sphere's %.15g); %d fibers -> %s, %s\n", a, b,
           skein_analysis_spheroid_area(a, b), 4 * 3.14159265358979323846 * cfg->periphery.radius * cfg->periphery.radius,
           h.count, out, skc);
    ret = SKEIN_EXIT_OK;
done:
    skein_tool_series_free(&ser);
    free(buf);
    free(fo);
    free(cfg);
    return ret;
}
