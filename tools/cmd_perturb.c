/* skein perturb DIR --aspect AR -o NEW.ini: the paper's perturbation protocol from a sphere
 * run's last checkpoint (model.md section 1.3, docs/analysis.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "skein_analysis.h"
#include "skein_cell.h"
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

/* What the command line asks for. */
typedef struct perturb_args {
    const char *dir, *out;
    double aspect, axis[3];          /* axis NaN: the last row of series.csv */
    char skc[1400];                  /* NEW.skc next to NEW.ini */
} perturb_args;

/* The protocol's result: the new config (in place) and the moved fibers. */
typedef struct perturb_result {
    skein_cfg *cfg;
    skein_tool_fiber_state_header h; /* of the checkpoint (t, dt, steps carried over) */
    skein_fiber *fibers;
    double axis[3], q[9], ab[2];     /* rotation axis, frame, spheroid semi-axes a, b */
} perturb_result;

static int parse_args(int argc, char **argv, perturb_args *a)
{
    int i;
    size_t n;
    memset(a, 0, sizeof *a);
    a->aspect = a->axis[0] = a->axis[1] = a->axis[2] = NAN;
    for (i = 1; i < argc; i++) {
        char *e;
        if (!strcmp(argv[i], "--aspect") && i + 1 < argc) {
            a->aspect = strtod(argv[++i], &e);
            if (*e)
                return perr("--aspect: not a number", argv[i]);
        } else if (!strcmp(argv[i], "--axis") && i + 3 < argc) {
            int k;
            for (k = 0; k < 3; k++) {
                a->axis[k] = strtod(argv[++i], &e);
                if (*e)
                    return perr("--axis: not a number", argv[i]);
            }
        } else if (!strcmp(argv[i], "-o") && i + 1 < argc)
            a->out = argv[++i];
        else if (argv[i][0] == '-')
            return perr("unknown option or missing value", argv[i]);
        else if (!a->dir)
            a->dir = argv[i];
        else
            return perr("more than one run directory", argv[i]);
    }
    if (!a->dir || !a->out || !(a->aspect >= 1) || a->aspect > 100)
        return perr("usage: skein perturb DIR --aspect AR -o NEW.ini (AR in 1..100)", NULL);
    n = strlen(a->out);
    if (n < 5 || strcmp(a->out + n - 4, ".ini") || n + 1 > sizeof a->skc)
        return perr("-o must name a .ini file", a->out);
    memcpy(a->skc, a->out, n - 4);
    strcpy(a->skc + n - 4, ".skc");
    return SKEIN_EXIT_OK;
}

/* The rotation axis: --axis, else omega of the last row of DIR/series.csv. */
static int rotation_axis(const perturb_args *a, double axis[3])
{
    skein_tool_series ser;
    char path[1400], err[SKEIN_CFG_ERR_MAX + 200];
    int ret = SKEIN_EXIT_USAGE;
    memcpy(axis, a->axis, 3 * sizeof *axis);
    if (isfinite(axis[0]))
        return SKEIN_EXIT_OK;
    memset(&ser, 0, sizeof ser);
    skein_tool_path_join(path, sizeof path, a->dir, "series.csv");
    if (skein_tool_series_read(path, &ser, err, sizeof err) != 0)
        fprintf(stderr, "skein perturb: %s\n", err);
    else if (ser.nrow < 1)
        fprintf(stderr, "skein perturb: %s: no rows\n", path);
    else {
        axis[0] = skein_tool_series_get(&ser, ser.nrow - 1, "omega_x");
        axis[1] = skein_tool_series_get(&ser, ser.nrow - 1, "omega_y");
        axis[2] = skein_tool_series_get(&ser, ser.nrow - 1, "omega_z");
        if (!isfinite(axis[0] + axis[1] + axis[2]) || axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2] == 0)
            fprintf(stderr, "skein perturb: %s: the last row has no rotation axis (omega_x,y,z = %g %g %g); "
                            "give one with --axis X Y Z\n", path, axis[0], axis[1], axis[2]);
        else
            ret = SKEIN_EXIT_OK;
    }
    skein_tool_series_free(&ser);
    return ret;
}

/* Read the run (config, axis, checkpoint) and apply the kernel's spheroid protocol; the new
 * config: same physics, spheroid wall, fibers from the state file, point forces and the
 * nucleus rotated into the new frame. */
static int compute(const perturb_args *a, perturb_result *r)
{
    char path[1400], err[SKEIN_CFG_ERR_MAX + 200];
    const skein_fiber *fin = NULL;
    unsigned char *buf = NULL;
    double *axis = r->axis;
    skein_cfg *cfg = r->cfg;
    const char *base;
    int i, bad, ret = SKEIN_EXIT_USAGE;
    skein_status st;
    skein_tool_path_join(path, sizeof path, a->dir, "run.ini");
    if (skein_cfg_load(path, cfg, err, sizeof err) != 0) {
        fprintf(stderr, "skein perturb: %s\n", err);
        return ret;
    }
    if (cfg->periphery.shape != SKEIN_CFG_SHAPE_SPHERE) {
        fprintf(stderr, "skein perturb: %s: [periphery] shape must be sphere (the protocol starts from a sphere)\n", path);
        return ret;
    }
    if (rotation_axis(a, axis) != SKEIN_EXIT_OK)
        return ret;
    skein_tool_path_join(path, sizeof path, a->dir, "checkpoint.skc");
    if (skein_tool_fiber_state_read(path, &r->h, &fin, &buf, err, sizeof err) != 0) {
        fprintf(stderr, "skein perturb: %s\n", err);
        return ret;
    }
    if (r->h.count < 1) {
        fprintf(stderr, "skein perturb: %s: no fibers\n", path);
    } else if (!(r->fibers = malloc((size_t)r->h.count * sizeof *r->fibers))) {
        fprintf(stderr, "skein perturb: out of memory\n");
        ret = SKEIN_EXIT_RUNTIME;
    } else if ((st = skein_cell_spheroid_protocol(fin, r->h.count, r->h.nodes, cfg->periphery.radius, a->aspect,
                                                  axis, r->fibers, r->ab, r->q, &bad)) != SKEIN_OK) {
        if (bad >= 0)
            fprintf(stderr, "skein perturb: fiber %d: %s\n", bad, skein_status_str(st));
        else
            fprintf(stderr, "skein perturb: %s\n", skein_status_str(st));
    } else
        ret = SKEIN_EXIT_OK;
    free(buf);
    if (ret != SKEIN_EXIT_OK)
        return ret;
    cfg->periphery.shape = SKEIN_CFG_SHAPE_SPHEROID;
    cfg->periphery.axes[0] = r->ab[0];
    cfg->periphery.axes[1] = r->ab[1];
    cfg->periphery.axes[2] = r->ab[1];
    cfg->fibers.count = 0;
    cfg->n_fiber = 0;
    base = strrchr(a->skc, '/');
    base = base ? base + 1 : a->skc;
    if (strlen(base) >= sizeof cfg->fibers.initial_state) {
        fprintf(stderr, "skein perturb: %s: name too long\n", a->skc);
        return SKEIN_EXIT_USAGE;
    }
    strcpy(cfg->fibers.initial_state, base);
    for (i = 0; i < cfg->n_point_force; i++) {
        rot(r->q, cfg->point_force[i].position);
        rot(r->q, cfg->point_force[i].force);
        rot(r->q, cfg->point_force[i].torque);
    }
    if (cfg->has_nucleus)
        rot(r->q, cfg->nucleus.center);
    return SKEIN_EXIT_OK;
}

typedef struct node_key {
    double x;
    int k; /* node index: fiber k / nodes */
} node_key;

static int by_x(const void *a, const void *b)
{
    double xa = ((const node_key *)a)->x, xb = ((const node_key *)b)->x;
    return (xa > xb) - (xa < xb); /* a total order: positions are checked finite first */
}

/* Closest approach of two different fibers of the moved state (node to node, so two fibers
 * crossing between their nodes can be missed by up to about half the node spacing;
 * sort-and-sweep in x within `cut`): *dmin stays `cut` when no pair comes closer. The map to the
 * spheroid squeezes the bed near the poles, and fibers that overlap there stopped the
 * error-controlled stepper until the close pairs were RPY-regularised (docs/fibers.md,
 * "Fibers in contact"). Returns 1
 * when out of memory, 2 when a position is not finite. */
static int closest_approach(const perturb_result *r, double length, double cut, double *dmin, double where[3])
{
    skein_fiber_disc disc;
    int n = r->h.nodes, nf = r->h.count, i, j;
    size_t N = (size_t)n * (size_t)nf;
    double *x = malloc(3 * N * sizeof *x);
    node_key *key = malloc(N * sizeof *key);
    *dmin = cut;
    if (!x || !key || skein_fiber_disc_init(&disc, n, length) != SKEIN_OK) {
        free(x);
        free(key);
        return 1;
    }
    for (i = 0; i < nf; i++)
        skein_fiber_nodes(&disc, &r->fibers[i], x + 3 * (size_t)n * (size_t)i);
    for (i = 0; i < 3 * (int)N; i++)
        if (!isfinite(x[i])) {
            free(x);
            free(key);
            return 2;
        }
    for (i = 0; i < (int)N; i++) {
        key[i].x = x[3 * (size_t)i];
        key[i].k = i;
    }
    qsort(key, N, sizeof *key, by_x);
    for (i = 0; i < (int)N; i++)
        for (j = i + 1; j < (int)N && key[j].x - key[i].x < *dmin; j++) {
            const double *p = x + 3 * (size_t)key[i].k, *q = x + 3 * (size_t)key[j].k;
            double d = sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
            if (key[i].k / n != key[j].k / n && d < *dmin) {
                *dmin = d;
                memcpy(where, p, 3 * sizeof *where);
            }
        }
    free(x);
    free(key);
    return 0;
}

/* NEW.skc (the moved fibers) and NEW.ini, each written atomically. */
static int write_outputs(const perturb_args *a, const perturb_result *r)
{
    const skein_cfg *cfg = r->cfg;
    char err[SKEIN_CFG_ERR_MAX + 200];
    skein_tool_afile af;
    FILE *f;
    if (skein_tool_fiber_state_write(a->skc, &r->h, r->fibers, err, sizeof err) != 0) {
        fprintf(stderr, "skein perturb: %s\n", err);
        return SKEIN_EXIT_RUNTIME;
    }
    if (!(f = skein_tool_afile_open(&af, a->out))) {
        fprintf(stderr, "skein perturb: %s: %s\n", a->out, strerror(errno));
        return SKEIN_EXIT_RUNTIME;
    }
    fprintf(f, "; skein perturb %s --aspect %.17g: prolate spheroid of the sphere's area (R = %.17g),\n"
               "; long axis perpendicular to omega = %.17g %.17g %.17g (new z); fibers from %s\n",
            a->dir, a->aspect, cfg->periphery.radius, r->axis[0], r->axis[1], r->axis[2], cfg->fibers.initial_state);
    if (skein_cfg_write(cfg, f) != 0 || ferror(f) || skein_tool_afile_commit(&af) != 0) {
        fprintf(stderr, "skein perturb: %s: write failed\n", a->out);
        return SKEIN_EXIT_RUNTIME;
    }
    printf("spheroid a = %.15g b = c = %.15g (area %.15g = sphere's %.15g); %d fibers -> %s, %s\n", r->ab[0], r->ab[1],
           skein_analysis_spheroid_area(r->ab[0], r->ab[1]),
           4 * 3.14159265358979323846 * cfg->periphery.radius * cfg->periphery.radius, r->h.count, a->out, a->skc);
    {
        double dmin, where[3] = {0, 0, 0}, contact = 2.0 * cfg->fibers.radius;
        int rc = closest_approach(r, cfg->fibers.length, 4.0 * contact, &dmin, where);
        if (rc != 0) {
            fprintf(stderr, "skein perturb: %s\n", rc == 2 ? "the moved fibers have non-finite node positions"
                                                          : "out of memory (closest approach of the fibers)");
            return SKEIN_EXIT_RUNTIME;
        }
        if (dmin < 4.0 * contact)
            printf("closest approach of two fibers %.4g (node to node; 2 x fiber radius %.4g) near %.3g %.3g %.3g\n",
                   dmin, contact, where[0], where[1], where[2]);
        if (dmin < contact)
            fprintf(stderr, "skein perturb: warning: fibers overlap in the moved state (closest approach node to "
                            "node %.4g < 2 x fiber radius %.4g, near %.3g %.3g %.3g): slender-body theory does not "
                            "hold there; the flow between them is the RPY-regularised close-pair kernel, and "
                            "[fibers] steric_strength can push them apart (docs/fibers.md, fibers in contact)\n",
                    dmin, contact, where[0], where[1], where[2]);
    }
    return SKEIN_EXIT_OK;
}

int skein_cmd_perturb(int argc, char **argv)
{
    perturb_args a;
    perturb_result r;
    int ret = parse_args(argc, argv, &a);
    if (ret != SKEIN_EXIT_OK)
        return ret;
    memset(&r, 0, sizeof r);
    if (!(r.cfg = malloc(sizeof *r.cfg))) {
        fprintf(stderr, "skein perturb: out of memory\n");
        return SKEIN_EXIT_RUNTIME;
    }
    ret = compute(&a, &r);
    if (ret == SKEIN_EXIT_OK)
        ret = write_outputs(&a, &r);
    free(r.fibers);
    free(r.cfg);
    return ret;
}
