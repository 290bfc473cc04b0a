/* skein run: the time loop around a model (tools/model.h). It owns everything that is not
 * physics: the output directory, run.ini, series.csv, frame numbering, checkpoints, resume,
 * signals and progress. Stop times are exact multiples of output_interval and
 * checkpoint_interval (the model never steps past them), so an interrupted-and-resumed run
 * takes the same steps as an uninterrupted one. series.csv rows are appended with a single
 * write(2) each, so a killed process leaves whole rows; --resume truncates the file to the
 * length recorded in the checkpoint before it appends. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "skein.h"
#include "skein_port.h"
#include "skein_tools.h"
#include "checkpoint.h"
#include "config.h"
#include "fileio.h"
#include "model.h"
#include "vtk.h"

static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
    if (interrupted)
        _exit(128 + sig); /* second signal: leave now; every file on disk is whole */
    interrupted = sig;
}

typedef struct run_ctx {
    const skein_model_ops *ops;
    void *model;
    skein_cfg *cfg;
    char dir[SKEIN_CFG_PATH_MAX];
    char frames[SKEIN_CFG_PATH_MAX + 16];
    char series_path[SKEIN_CFG_PATH_MAX + 16];
    char ckpt_path[SKEIN_CFG_PATH_MAX + 16];
    int series_fd;
    skein_vtk_pvd pvd; /* DIR/run.pvd and DIR/STEM.pvd: the frames with their times */
    FILE *log;
    uint64_t config_hash;
    long output_index, checkpoint_index;
    int quiet, tty;
    uint64_t t0_ns;
    double t_start;
    char err[SKEIN_CFG_ERR_MAX];
} run_ctx;

/* The files a config names (initial_state, profile) as absolute paths, so run.ini works
 * from the run directory (`skein sample DIR` of a run started by `skein perturb`) and the
 * hash does not depend on where the config was read from. */
static void absolute_paths(skein_cfg *c)
{
    char *field[2];
    char rel[SKEIN_CFG_PATH_MAX], cwd[SKEIN_CFG_PATH_MAX], abs[3 * SKEIN_CFG_PATH_MAX];
    int i;
    field[0] = c->fibers.initial_state;
    field[1] = c->periphery.profile;
    for (i = 0; i < 2; i++) {
        if (!field[i][0])
            continue;
        skein_cfg_resolve_path(c, field[i], rel, sizeof rel);
        if (rel[0] == '/')
            snprintf(abs, sizeof abs, "%s", rel);
        else if (getcwd(cwd, sizeof cwd))
            snprintf(abs, sizeof abs, "%s/%s", cwd, rel);
        else
            continue;
        if (strlen(abs) < SKEIN_CFG_PATH_MAX)
            strcpy(field[i], abs);
    }
}

/* The hash covers what changes the trajectory: everything but t_final (a run may be
 * extended), the thread count (results do not depend on it) and [output]. */
static uint64_t physics_hash(const skein_cfg *cfg)
{
    static skein_cfg c;
    char *text = 0;
    size_t len = 0;
    uint64_t h;
    FILE *m;
    c = *cfg;
    absolute_paths(&c);
    c.run.t_final = 0;
    c.run.threads = 0;
    memset(&c.output, 0, sizeof c.output);
    memset(c.path, 0, sizeof c.path);
    m = open_memstream(&text, &len);
    if (!m)
        return 0;
    skein_cfg_write(&c, m);
    fclose(m);
    h = skein_tool_fnv1a64(0, text, len);
    free(text);
    return h;
}

static int write_run_ini(run_ctx *r)
{
    static skein_cfg c;
    char path[SKEIN_CFG_PATH_MAX + 16];
    skein_tool_afile af;
    const skein_build_info_t *b = skein_build_info();
    FILE *f;
    skein_tool_path_join(path, sizeof path, r->dir, "run.ini");
    if (!(f = skein_tool_afile_open(&af, path)))
        return -1;
    fprintf(f, "; resolved configuration of this run (every default filled in)\n"
               "; from %s\n; skein %s, preset %s, port %s, algebra %s, model %s, seed %ld\n"
               "; physics hash %016llx\n\n",
            r->cfg->path, b->version, b->preset, b->port, b->linalg, r->ops->name, r->cfg->run.seed,
            (unsigned long long)r->config_hash);
    c = *r->cfg;
    absolute_paths(&c);
    skein_cfg_write(&c, f);
    return skein_tool_afile_commit(&af);
}

static int append_all(int fd, const char *s, size_t n)
{
    /* one write for the whole row; loop only for the (rare) partial write */
    while (n > 0) {
        ssize_t k = write(fd, s, n);
        if (k < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        s += k;
        n -= (size_t)k;
    }
    return 0;
}

static int series_row(run_ctx *r)
{
    static char row[65536];
    int k = snprintf(row, sizeof row, "%ld,%.17g,%.17g,", r->ops->steps(r->model), r->ops->time(r->model),
                     r->ops->dt(r->model));
    if (k < 0 || r->ops->series_row(r->model, row + k, sizeof row - (size_t)k - 2) != 0)
        return -1;
    strcat(row, "\n");
    if (append_all(r->series_fd, row, strlen(row)) != 0)
        return -1;
    return fsync(r->series_fd);
}

static int write_output(run_ctx *r)
{
    if (series_row(r) != 0) {
        snprintf(r->err, sizeof r->err, "%s: cannot append a row: %s", r->series_path, strerror(errno));
        return -1;
    }
    if (r->cfg->output.frames) {
        double t = r->ops->time(r->model);
        int rc;
        skein_vtk_set_frame_time(t);
        rc = r->ops->write_frame(r->model, r->frames, r->output_index, r->err, sizeof r->err);
        skein_vtk_set_frame_time(NAN);
        if (rc != 0 || skein_vtk_pvd_add(&r->pvd, r->output_index, t, r->err, sizeof r->err) != 0 ||
            skein_vtk_pvd_write(&r->pvd, r->err, sizeof r->err) != 0)
            return -1;
    }
    return 0;
}

static int write_checkpoint(run_ctx *r)
{
    skein_tool_ckpt_info info;
    size_t n = r->ops->state_bytes(r->model);
    unsigned char *buf = malloc(n ? n : 1);
    struct stat st;
    int rc;
    if (!buf) {
        snprintf(r->err, sizeof r->err, "out of memory for a %lu-byte checkpoint", (unsigned long)n);
        return -1;
    }
    memset(&info, 0, sizeof info);
    strncpy(info.model, r->ops->name, sizeof info.model - 1);
    info.config_hash = r->config_hash;
    info.step = (uint64_t)r->ops->steps(r->model);
    info.t = r->ops->time(r->model);
    info.output_index = (uint64_t)r->output_index;
    info.checkpoint_index = (uint64_t)r->checkpoint_index;
    info.series_bytes = fstat(r->series_fd, &st) == 0 ? (uint64_t)st.st_size : 0;
    if (r->ops->save_state(r->model, buf, n) != 0) {
        free(buf);
        snprintf(r->err, sizeof r->err, "model %s could not serialise its state", r->ops->name);
        return -1;
    }
    rc = skein_tool_ckpt_write(r->ckpt_path, &info, buf, n, r->err, sizeof r->err);
    free(buf);
    return rc;
}

static void fmt_hms(double s, char *out, size_t n)
{
    long v = s < 0 || !isfinite(s) ? 0 : (long)(s + 0.5);
    snprintf(out, n, "%02ld:%02ld:%02ld", v / 3600, (v / 60) % 60, v % 60);
}

static void progress(run_ctx *r, int final)
{
    double t = r->ops->time(r->model), tf = r->cfg->run.t_final;
    double wall = (double)(skein_port_clock_ns() - r->t0_ns) * 1e-9;
    double frac = tf > r->t_start ? (t - r->t_start) / (tf - r->t_start) : 1.0;
    double eta = frac > 0 ? wall * (1.0 - frac) / frac : 0;
    long steps = r->ops->steps(r->model);
    char e[48], w[48];
    fmt_hms(eta, e, sizeof e);
    fmt_hms(wall, w, sizeof w);
    if (r->quiet)
        return; /* --quiet: nothing on stderr but errors, on a terminal or in a batch log */
    if (r->tty) {
        char bar[31];
        int i, fill = (int)(frac * 30 + 0.5);
        for (i = 0; i < 30; i++)
            bar[i] = i < fill ? '#' : '.';
        bar[30] = 0;
        fprintf(stderr, "\r t = %-10.4g / %-8.4g [%s] %5.1f%%  step %-7ld dt %-9.3g %6.2f steps/s  ETA %s ",
                t, tf, bar, 100 * frac, steps, r->ops->dt(r->model), wall > 0 ? steps / wall : 0.0, e);
        if (final)
            fputc('\n', stderr);
    } else {
        fprintf(stderr, "t = %.6g / %.6g (%.1f%%), step %ld, dt %.3g, elapsed %s, ETA %s\n", t, tf,
                100 * frac, steps, r->ops->dt(r->model), w, e);
    }
    fflush(stderr);
}

static double next_multiple(double t, double interval)
{
    /* the smallest k * interval strictly after t, computed from k so it never drifts */
    double k = floor(t / interval + 1e-9) + 1.0;
    return k * interval;
}

static int usage_error(const char *msg)
{
    fprintf(stderr, "skein run: %s\n", msg);
    skein_tool_print_usage("run", stderr);
    return SKEIN_EXIT_USAGE;
}

static int resume_from_checkpoint(run_ctx *r)
{
    skein_tool_ckpt_info info;
    unsigned char *payload = 0;
    size_t len = 0;
    if (skein_tool_ckpt_read(r->ckpt_path, &info, &payload, &len, r->err, sizeof r->err) != 0)
        return SKEIN_EXIT_USAGE;
    if (strcmp(info.model, r->ops->name) != 0) {
        snprintf(r->err, sizeof r->err, "%s: checkpoint of model '%s', this config runs '%s'", r->ckpt_path,
                 info.model, r->ops->name);
        free(payload);
        return SKEIN_EXIT_USAGE;
    }
    if (info.config_hash != r->config_hash) {
        snprintf(r->err, sizeof r->err,
                 "%s: the configuration changed in a way that affects the physics since this checkpoint "
                 "(physics hash %016llx there, %016llx now); only t_final, threads and [output] may change on --resume",
                 r->ckpt_path, (unsigned long long)info.config_hash, (unsigned long long)r->config_hash);
        free(payload);
        return SKEIN_EXIT_USAGE;
    }
    if (len != r->ops->state_bytes(r->model) || r->ops->load_state(r->model, payload, len) != 0) {
        snprintf(r->err, sizeof r->err, "%s: checkpoint state does not fit this model (%lu bytes)", r->ckpt_path,
                 (unsigned long)len);
        free(payload);
        return SKEIN_EXIT_USAGE;
    }
    free(payload);
    r->output_index = (long)info.output_index;
    r->checkpoint_index = (long)info.checkpoint_index;
    r->series_fd = open(r->series_path, O_WRONLY | O_APPEND);
    if (r->series_fd < 0 || ftruncate(r->series_fd, (off_t)info.series_bytes) != 0) {
        snprintf(r->err, sizeof r->err, "%s: cannot reopen series for resume: %s", r->series_path, strerror(errno));
        return SKEIN_EXIT_RUNTIME;
    }
    if (r->cfg->output.frames &&
        skein_vtk_pvd_resume(&r->pvd, r->series_path, r->output_index, r->err, sizeof r->err) != 0)
        return SKEIN_EXIT_RUNTIME;
    if (!r->quiet)
        fprintf(stderr, "skein run: resuming %s at step %llu, t = %.17g\n", r->dir, (unsigned long long)info.step, info.t);
    return 0;
}

static int start_fresh(run_ctx *r)
{
    char path[SKEIN_CFG_PATH_MAX + 16];
    skein_tool_afile af;
    FILE *f;
    const char *hdr = r->ops->series_header(r->model);
    remove(r->ckpt_path);
    /* the header goes in atomically; rows are appended after it */
    if (!(f = skein_tool_afile_open(&af, r->series_path)) || fprintf(f, "step,t,dt,%s\n", hdr) < 0 ||
        skein_tool_afile_commit(&af) != 0) {
        snprintf(r->err, sizeof r->err, "%s: cannot write: %s", r->series_path, strerror(errno));
        return SKEIN_EXIT_RUNTIME;
    }
    r->series_fd = open(r->series_path, O_WRONLY | O_APPEND);
    if (r->series_fd < 0) {
        snprintf(r->err, sizeof r->err, "%s: cannot open: %s", r->series_path, strerror(errno));
        return SKEIN_EXIT_RUNTIME;
    }
    if (r->ops->write_static && r->ops->write_static(r->model, r->dir, r->err, sizeof r->err) != 0)
        return SKEIN_EXIT_RUNTIME;
    if (write_output(r) != 0)
        return SKEIN_EXIT_RUNTIME;
    (void)path;
    return 0;
}

int skein_cmd_run(int argc, char **argv)
{
    static skein_cfg cfg;
    static run_ctx r;
    const char *config = 0, *outdir = 0;
    long threads = -1;
    int resume = 0, i, rc;
    double t_next_out, t_next_ck;
    struct sigaction sa;
    char logpath[SKEIN_CFG_PATH_MAX + 16];

    memset(&r, 0, sizeof r);
    r.series_fd = -1;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-o") && i + 1 < argc) outdir = argv[++i];
        else if (!strcmp(argv[i], "-t") && i + 1 < argc) {
            char *e;
            threads = strtol(argv[++i], &e, 10);
            if (*e || threads < 0 || threads > SKEIN_MAX_THREADS) {
                char m[128];
                snprintf(m, sizeof m, "-t %s: threads must be an integer in [0, %d]", argv[i], SKEIN_MAX_THREADS);
                return usage_error(m);
            }
        } else if (!strcmp(argv[i], "--resume")) resume = 1;
        else if (!strcmp(argv[i], "--quiet") || !strcmp(argv[i], "-q")) r.quiet = 1;
        else if (argv[i][0] == '-') {
            char m[256];
            snprintf(m, sizeof m, "unknown option '%s'", argv[i]);
            return usage_error(m);
        } else if (!config) config = argv[i];
        else return usage_error("more than one CONFIG given");
    }
    if (!config)
        return usage_error("missing CONFIG");
    if ((rc = skein_cfg_load(config, &cfg, r.err, sizeof r.err)) != 0) {
        fprintf(stderr, "skein run: %s\n", r.err);
        return rc;
    }
    r.cfg = &cfg;
    if (outdir) snprintf(r.dir, sizeof r.dir, "%s", outdir);
    else {
        const char *dot = strrchr(config, '.');
        size_t n = dot && dot > strrchr(config, '/') ? (size_t)(dot - config) : strlen(config);
        snprintf(r.dir, sizeof r.dir, "%.*s.out", (int)n, config);
    }
    if (threads < 0)
        threads = cfg.run.threads;
    if (skein_port_set_threads((int)threads) != SKEIN_OK && threads > 1) {
        fprintf(stderr, "skein run: cannot run %ld threads with this port (%s); using 1\n", threads,
                skein_build_info()->port);
        skein_port_set_threads(1);
    }
    r.ops = skein_tool_model_for(&cfg);
    if (!r.ops) {
        fprintf(stderr, "skein run: %s: no model in this build runs this configuration\n", config);
        return SKEIN_EXIT_USAGE;
    }
    if ((rc = r.ops->create(&cfg, &r.model, r.err, sizeof r.err)) != 0) {
        fprintf(stderr, "skein run: %s\n", r.err);
        return rc;
    }
    r.config_hash = physics_hash(&cfg);
    skein_tool_path_join(r.frames, sizeof r.frames, r.dir, "frames");
    skein_vtk_pvd_init(&r.pvd, r.dir);
    skein_tool_path_join(r.series_path, sizeof r.series_path, r.dir, "series.csv");
    skein_tool_path_join(r.ckpt_path, sizeof r.ckpt_path, r.dir, "checkpoint.skc");
    skein_tool_path_join(logpath, sizeof logpath, r.dir, "log.txt");
    if (skein_tool_mkdirs(r.frames) != 0) {
        fprintf(stderr, "skein run: cannot create %s: %s\n", r.frames, strerror(errno));
        r.ops->destroy(r.model);
        return SKEIN_EXIT_RUNTIME;
    }
    r.log = fopen(logpath, resume ? "a" : "w");
    rc = resume ? resume_from_checkpoint(&r) : start_fresh(&r);
    if (rc == 0 && write_run_ini(&r) != 0) {
        snprintf(r.err, sizeof r.err, "%s/run.ini: cannot write: %s", r.dir, strerror(errno));
        rc = SKEIN_EXIT_RUNTIME;
    }
    if (rc == 0 && !resume && write_checkpoint(&r) != 0)
        rc = SKEIN_EXIT_RUNTIME;
    if (rc) {
        fprintf(stderr, "skein run: %s\n", r.err);
        r.ops->destroy(r.model);
        return rc;
    }
    if (r.log)
        fprintf(r.log, "skein %s %s model, %d threads, preset %s, output %s\n", skein_build_info()->version,
                r.ops->name, skein_port_threads(), skein_build_info()->preset, r.dir);

    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, 0);
    sigaction(SIGTERM, &sa, 0);
    r.tty = isatty(2);
    r.t0_ns = skein_port_clock_ns();
    r.t_start = r.ops->time(r.model);
    t_next_out = (double)(r.output_index + 1) * cfg.run.output_interval;
    t_next_ck = next_multiple(r.ops->time(r.model), cfg.run.checkpoint_interval);

    while (r.ops->time(r.model) < cfg.run.t_final && !interrupted) {
        double t_stop = fmin(cfg.run.t_final, fmin(t_next_out, t_next_ck));
        skein_status s = r.ops->step(r.model, t_stop, r.err, sizeof r.err);
        double t;
        if (s != SKEIN_OK) {
            if (r.tty && !r.quiet)
                fputc('\n', stderr);
            fprintf(stderr, "skein run: numerical failure (%s): %s\n", skein_status_name(s), r.err);
            fprintf(stderr, "skein run: the last good checkpoint is %s (t = %.6g or earlier)\n", r.ckpt_path,
                    r.ops->time(r.model));
            if (r.log)
                fprintf(r.log, "failure %s: %s\n", skein_status_name(s), r.err);
            r.ops->destroy(r.model);
            return SKEIN_EXIT_RUNTIME;
        }
        t = r.ops->time(r.model);
        if (t >= t_next_out - 1e-12 * fabs(t_next_out)) {
            r.output_index++;
            if (write_output(&r) != 0) {
                fprintf(stderr, "skein run: %s\n", r.err);
                r.ops->destroy(r.model);
                return SKEIN_EXIT_RUNTIME;
            }
            t_next_out = (double)(r.output_index + 1) * cfg.run.output_interval;
            progress(&r, 0);
            if (r.log)
                fprintf(r.log, "t %.9g step %ld wall %.3f s\n", t, r.ops->steps(r.model),
                        (double)(skein_port_clock_ns() - r.t0_ns) * 1e-9);
        } else if (r.tty && !r.quiet) {
            progress(&r, 0);
        }
        if (t >= t_next_ck - 1e-12 * fabs(t_next_ck) || t >= cfg.run.t_final) {
            r.checkpoint_index++;
            if (write_checkpoint(&r) != 0) {
                fprintf(stderr, "skein run: %s\n", r.err);
                r.ops->destroy(r.model);
                return SKEIN_EXIT_RUNTIME;
            }
            t_next_ck = next_multiple(t, cfg.run.checkpoint_interval);
        }
    }
    if (interrupted) {
        /* the step in flight has finished: the state is consistent, save it */
        if (write_checkpoint(&r) != 0)
            fprintf(stderr, "\nskein run: %s\n", r.err);
        fprintf(stderr, "\nskein run: interrupted at t = %.6g (step %ld); checkpoint written.\n"
                        "resume with: skein run %s -o %s --resume\n",
                r.ops->time(r.model), r.ops->steps(r.model), config, r.dir);
        r.ops->destroy(r.model);
        return 128 + (int)interrupted;
    }
    if (r.tty)
        progress(&r, 1);
    if (!r.quiet)
        fprintf(stderr, "skein run: done, t = %.6g after %ld steps; results in %s/ (series.csv, run.pvd for ParaView, "
                "frames/, run.ini, checkpoint.skc)\n", r.ops->time(r.model), r.ops->steps(r.model), r.dir);
    skein_vtk_pvd_free(&r.pvd);
    if (r.log)
        fclose(r.log);
    close(r.series_fd);
    r.ops->destroy(r.model);
    skein_port_shutdown();
    return SKEIN_EXIT_OK;
}
