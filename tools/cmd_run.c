/* skein run: the time loop around a model (tools/model.h). It owns everything that is not
 * physics: the output directory, run.ini, series.csv, frame numbering, checkpoints, resume,
 * signals and progress. Stop times are exact multiples of output_interval and
 * checkpoint_interval (the model never steps past them), so an interrupted-and-resumed run
 * takes the same steps as an uninterrupted one. series.csv rows are appended with a single
 * write(2) each, so a killed process leaves whole rows.
 *
 * What a run directory may be trusted for (issue 20): a new run refuses a directory that
 * holds anything unless --force (which removes what skein writes there first); the first
 * checkpoint is written at step 0, so any run that got as far as its first row resumes, and
 * --resume of a run killed before it starts that run afresh. --resume believes nothing it
 * cannot check: the checkpoint's build (preset, sizes, port, linear algebra), model and
 * physics hash; its t, step and counts against each other and against the loaded state;
 * series.csv against the length and CRC32 recorded in the checkpoint. It then repairs to
 * exactly the checkpoint's state (drops rows and frames written after it) or refuses with
 * exit 2; it never extends a file (no NUL padding). One process at a time writes a directory
 * (an fcntl lock on DIR/.skein-lock).
 *
 * Steps: parse_args (the command line), prepare (config, checks, model), open_run_dir (fresh,
 * forced or resumed directory, step-0 output), run_loop (stepping, output, checkpoints) and
 * finish (messages, exit code). */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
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
#include "run_checks.h"
#include "run_profile.h"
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
    int series_fd, lock_fd;
    skein_vtk_pvd pvd; /* DIR/run.pvd and DIR/STEM.pvd: the frames with their times */
    uint32_t series_crc;  /* CRC32 of every byte of series.csv so far (recorded in checkpoints) */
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

/* Folds the bytes of the file a config field names into h (the path resolved as the run
 * reads it); an unreadable file contributes its absence only, and the run's own open of it
 * reports the error. */
static uint64_t hash_named_file(const skein_cfg *c, const char *field, uint64_t h)
{
    char path[SKEIN_CFG_PATH_MAX], buf[4096];
    size_t n;
    FILE *f;
    if (!field[0])
        return h;
    skein_cfg_resolve_path(c, field, path, sizeof path);
    if (!(f = fopen(path, "rb")))
        return skein_tool_fnv1a64(h, "missing", 7);
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        h = skein_tool_fnv1a64(h, buf, n);
    fclose(f);
    return h;
}

/* The hash covers what changes the trajectory: everything but t_final (a run may be
 * extended), the thread count (results do not depend on it) and [output]. The files a
 * config names enter by their contents, not their paths, so a run directory may move. */
static uint64_t physics_hash(const skein_cfg *cfg)
{
    static skein_cfg c;
    char *text = 0;
    size_t len = 0;
    uint64_t h;
    FILE *m;
    c = *cfg;
    h = hash_named_file(&c, c.fibers.initial_state, 0);
    h = hash_named_file(&c, c.periphery.profile, h);
    c.fibers.initial_state[0] = c.periphery.profile[0] = '\0';
    c.run.t_final = 0;
    c.run.threads = 0;
    memset(&c.output, 0, sizeof c.output);
    memset(c.path, 0, sizeof c.path);
    m = open_memstream(&text, &len);
    if (!m)
        return 0;
    skein_cfg_write(&c, m);
    fclose(m);
    h = skein_tool_fnv1a64(h, text, len);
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
    fprintf(f, "; resolved configuration of this run (every default filled in but those of keys newer than\n"
               "; older runs, steric_*, which are written only when set)\n"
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
    r->series_crc = skein_tool_crc32(r->series_crc, row, strlen(row));
    return fsync(r->series_fd);
}

static int write_output_files(run_ctx *r)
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

static int write_output(run_ctx *r)
{
    int rc;
    skein_port_trace("io", 1); /* --profile's I/O row */
    rc = write_output_files(r);
    skein_port_trace("io", 0);
    return rc;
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
    info.series_crc = r->series_crc;
    if (r->ops->save_state(r->model, buf, n) != 0) {
        free(buf);
        snprintf(r->err, sizeof r->err, "model %s could not serialise its state", r->ops->name);
        return -1;
    }
    skein_port_trace("io", 1);
    rc = skein_tool_ckpt_write(r->ckpt_path, &info, buf, n, r->err, sizeof r->err);
    skein_port_trace("io", 0);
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
    const char *c;
    /* an argument may carry terminal escapes: print control bytes as '?' */
    fputs("skein run: ", stderr);
    for (c = msg; *c; c++)
        fputc((unsigned char)*c < 0x20 || *c == 0x7f ? '?' : *c, stderr);
    fputc('\n', stderr);
    skein_tool_print_usage("run", stderr);
    return SKEIN_EXIT_USAGE;
}

/* ---- step 1: the command line ------------------------------------------------------------- */

typedef struct run_opts {
    const char *config, *outdir;
    long threads;   /* -1: from the config */
    int resume, force, quiet, profile;
} run_opts;

static int parse_args(int argc, char **argv, run_opts *o)
{
    char m[256];
    int i;
    memset(o, 0, sizeof *o);
    o->threads = -1;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if ((!strcmp(a, "-o") || !strcmp(a, "-t")) && i + 1 >= argc) {
            snprintf(m, sizeof m, "%s needs a value", a);
            return usage_error(m);
        }
        if (!strcmp(a, "-o")) {
            if (o->outdir)
                return usage_error("-o given twice");
            o->outdir = argv[++i];
        } else if (!strcmp(a, "-t")) {
            char *e;
            if (o->threads >= 0)
                return usage_error("-t given twice");
            o->threads = strtol(argv[++i], &e, 10);
            if (e == argv[i] || *e || o->threads < 0 || o->threads > SKEIN_MAX_THREADS) {
                snprintf(m, sizeof m, "-t %.40s: threads must be an integer in [0, %d]", argv[i], SKEIN_MAX_THREADS);
                return usage_error(m);
            }
        } else if (!strcmp(a, "--resume")) o->resume = 1;
        else if (!strcmp(a, "--force")) o->force = 1;
        else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) o->quiet = 1;
        else if (!strcmp(a, "--profile")) o->profile = 1;
        else if (a[0] == '-') {
            snprintf(m, sizeof m, "unknown option '%.60s'", a);
            return usage_error(m);
        } else if (!o->config) o->config = a;
        else return usage_error("more than one CONFIG given");
    }
    if (!o->config)
        return usage_error("missing CONFIG");
    if (o->resume && o->force)
        return usage_error("--resume continues a run, --force starts it over: give one of them");
    return 0;
}

/* ---- step 2: configuration, checks, model ---------------------------------------------------- */

static int prepare(run_ctx *r, skein_cfg *cfg, const run_opts *o)
{
    int rc;
    long threads = o->threads;
    if ((rc = skein_cfg_load(o->config, cfg, r->err, sizeof r->err)) != 0)
        return rc;
    r->cfg = cfg;
    r->quiet = o->quiet;
    if (o->outdir) snprintf(r->dir, sizeof r->dir, "%s", o->outdir);
    else {
        const char *dot = strrchr(o->config, '.');
        size_t n = dot && dot > strrchr(o->config, '/') ? (size_t)(dot - o->config) : strlen(o->config);
        snprintf(r->dir, sizeof r->dir, "%.*s.out", (int)n, o->config);
    }
    r->ops = skein_tool_model_for(cfg);
    if (!r->ops) {
        snprintf(r->err, sizeof r->err, "%s: no model in this build runs this configuration", o->config);
        return SKEIN_EXIT_USAGE;
    }
    if ((rc = skein_tool_run_checks(cfg, r->ops->name, r->err, sizeof r->err)) != 0)
        return rc;
    if (threads < 0)
        threads = cfg->run.threads;
    if (skein_port_set_threads((int)threads) != SKEIN_OK && threads > 1) {
        fprintf(stderr, "skein run: cannot run %ld threads with this port (%s); using 1\n", threads,
                skein_build_info()->port);
        skein_port_set_threads(1);
    }
    skein_port_set_collective(1); /* every rank builds the same model */
    rc = r->ops->create(cfg, &r->model, r->err, sizeof r->err);
    skein_port_set_collective(0);
    if (rc != 0)
        return rc;
    r->config_hash = physics_hash(cfg);
    skein_tool_path_join(r->frames, sizeof r->frames, r->dir, "frames");
    skein_vtk_pvd_init(&r->pvd, r->dir);
    skein_tool_path_join(r->series_path, sizeof r->series_path, r->dir, "series.csv");
    skein_tool_path_join(r->ckpt_path, sizeof r->ckpt_path, r->dir, "checkpoint.skc");
    return 0;
}

/* ---- step 3: the run directory --------------------------------------------------------------- */

/* "%s: ..." into r->err; returns code */
static int say(run_ctx *r, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->err, sizeof r->err, fmt, ap);
    va_end(ap);
    return code;
}

/* Ports whose results are bit-identical (the port only splits index ranges; every output
 * element depends on its own index: skein_port.h), so a checkpoint of one resumes exactly on
 * the other. tests/cli_adversarial.sh and .ci/run check it. */
static int same_rounding(const char *port_there, const char *port_here)
{
    static const char *const exact[] = {"posix", "null", "mpi"};
    int there = 0, here = 0;
    size_t i;
    for (i = 0; i < sizeof exact / sizeof exact[0]; i++) {
        there |= strcmp(port_there, exact[i]) == 0;
        here |= strcmp(port_here, exact[i]) == 0;
    }
    return strcmp(port_there, port_here) == 0 || (there && here);
}

/* The checkpoint header against this build, config and model (before its state is loaded). */
static int check_identity(run_ctx *r, const skein_tool_ckpt_info *info)
{
    const skein_build_info_t *b = skein_build_info();
    if (strcmp(info->model, r->ops->name) != 0)
        return say(r, SKEIN_EXIT_USAGE, "%s: checkpoint of model '%s', this config runs '%s'", r->ckpt_path,
                   info->model, r->ops->name);
    if (!same_rounding(info->port, b->port) || strcmp(info->linalg, b->linalg) != 0)
        return say(r, SKEIN_EXIT_USAGE,
                   "%s: checkpoint of a build with port '%s' and linear algebra '%s', this build has '%s' and '%s'; "
                   "their rounding differs, so a resumed run would follow neither build's trajectory: resume with "
                   "a build of the same linear algebra (posix and null ports, gcc or clang, any -march agree)",
                   r->ckpt_path, info->port, info->linalg, b->port, b->linalg);
    if (info->config_hash != r->config_hash)
        return say(r, SKEIN_EXIT_USAGE,
                   "%s: the configuration changed in a way that affects the physics since this checkpoint "
                   "(physics hash %016llx there, %016llx now); only t_final, threads and [output] may change on --resume",
                   r->ckpt_path, (unsigned long long)info->config_hash, (unsigned long long)r->config_hash);
    return 0;
}

/* The checkpoint's counts against each other and the config (the header CRC only says the
 * header is as written, not that its writer was right). */
static int check_counts(run_ctx *r, const skein_tool_ckpt_info *info)
{
    const double oi = r->cfg->run.output_interval, t = info->t;
    const double next = (double)(info->output_index + 1) * oi, last = (double)info->output_index * oi;
    if (t >= next - 1e-12 * fabs(next) || t < last - 1e-12 * fabs(last))
        return say(r, SKEIN_EXIT_USAGE,
                   "%s: checkpoint at t = %.17g records %llu output rows after step 0, but output_interval = %g puts "
                   "that t after row %.0f: the checkpoint does not belong to this run", r->ckpt_path, t,
                   (unsigned long long)info->output_index, oi, floor(t / oi + 1e-9));
    if (info->checkpoint_index > info->step || (info->step > 0 && !(t > 0)))
        return say(r, SKEIN_EXIT_USAGE, "%s: checkpoint records %llu checkpoints and %llu steps at t = %.17g: impossible",
                   r->ckpt_path, (unsigned long long)info->checkpoint_index, (unsigned long long)info->step, t);
    if (r->cfg->run.t_final < t)
        return say(r, SKEIN_EXIT_USAGE,
                   "%s: the checkpoint is at t = %.17g, beyond t_final = %g of %s: a run cannot be shortened on "
                   "--resume (its series already holds rows after t_final); raise t_final, or start over with --force",
                   r->ckpt_path, t, r->cfg->run.t_final, r->cfg->path);
    return 0;
}

/* series.csv against the checkpoint: at least series_bytes bytes whose CRC and row count are
 * the recorded ones; then cut to exactly that length (rows written after the checkpoint go). */
static int check_series(run_ctx *r, const skein_tool_ckpt_info *info)
{
    struct stat st;
    unsigned char *buf;
    size_t n = (size_t)info->series_bytes, i, rows = 0, got = 0;
    uint32_t crc;
    int fd = open(r->series_path, O_RDWR);
    if (fd < 0 || fstat(fd, &st) != 0) {
        int e = errno;
        if (fd >= 0)
            close(fd);
        return say(r, SKEIN_EXIT_USAGE, "%s: cannot open the series this checkpoint continues: %s", r->series_path,
                   strerror(e));
    }
    if ((uint64_t)st.st_size < info->series_bytes) {
        close(fd);
        return say(r, SKEIN_EXIT_USAGE,
                   "%s holds %lld bytes, the checkpoint recorded %llu: rows the checkpoint vouches for are gone "
                   "(truncated file), so this run cannot be continued exactly; start over with --force",
                   r->series_path, (long long)st.st_size, (unsigned long long)info->series_bytes);
    }
    if (!(buf = malloc(n ? n : 1))) {
        close(fd);
        return say(r, SKEIN_EXIT_RUNTIME, "out of memory for %lu bytes of %s", (unsigned long)n, r->series_path);
    }
    while (got < n) {
        ssize_t k = read(fd, buf + got, n - got);
        if (k <= 0) {
            if (k < 0 && errno == EINTR)
                continue;
            break;
        }
        got += (size_t)k;
    }
    crc = skein_tool_crc32(0, buf, got);
    for (i = 0; i < got; i++)
        rows += buf[i] == '\n';
    free(buf);
    if (got != n || crc != info->series_crc || rows != info->output_index + 2) {
        close(fd);
        return say(r, SKEIN_EXIT_USAGE,
                   "%s: its first %llu bytes are not what the checkpoint recorded (%s); the series was edited or "
                   "damaged, so this run cannot be continued exactly; start over with --force", r->series_path,
                   (unsigned long long)info->series_bytes,
                   got != n ? "short read" : crc != info->series_crc ? "CRC32 mismatch" : "wrong number of rows");
    }
    if ((uint64_t)st.st_size > info->series_bytes && ftruncate(fd, (off_t)info->series_bytes) != 0) {
        int e = errno;
        close(fd);
        return say(r, SKEIN_EXIT_RUNTIME, "%s: cannot cut to the checkpoint's %llu bytes: %s", r->series_path,
                   (unsigned long long)info->series_bytes, strerror(e));
    }
    close(fd);
    r->series_crc = crc;
    r->series_fd = open(r->series_path, O_WRONLY | O_APPEND);
    if (r->series_fd < 0)
        return say(r, SKEIN_EXIT_RUNTIME, "%s: cannot reopen series for resume: %s", r->series_path, strerror(errno));
    return 0;
}

static int resume_from_checkpoint(run_ctx *r)
{
    skein_tool_ckpt_info info;
    unsigned char *payload = 0;
    size_t len = 0;
    int rc;
    long pruned;
    if (skein_tool_ckpt_read(r->ckpt_path, &info, &payload, &len, r->err, sizeof r->err) != 0)
        return SKEIN_EXIT_USAGE;
    if ((rc = check_identity(r, &info)) != 0 || (rc = check_counts(r, &info)) != 0) {
        free(payload);
        return rc;
    }
    if (len != r->ops->state_bytes(r->model) || r->ops->load_state(r->model, payload, len) != 0) {
        free(payload);
        return say(r, SKEIN_EXIT_USAGE, "%s: checkpoint state does not fit this model (%lu bytes)", r->ckpt_path,
                   (unsigned long)len);
    }
    free(payload);
    if (r->ops->steps(r->model) != (long)info.step || memcmp(&info.t, &(double){r->ops->time(r->model)}, sizeof info.t))
        return say(r, SKEIN_EXIT_USAGE,
                   "%s: the header says step %llu at t = %.17g, the state inside is at step %ld, t = %.17g",
                   r->ckpt_path, (unsigned long long)info.step, info.t, r->ops->steps(r->model), r->ops->time(r->model));
    if ((rc = check_series(r, &info)) != 0)
        return rc;
    r->output_index = (long)info.output_index;
    r->checkpoint_index = (long)info.checkpoint_index;
    /* frames after the checkpoint are rewritten by this run: stale ones must not outlive it */
    pruned = skein_tool_frames_prune(r->frames, r->output_index);
    if (pruned < 0 || skein_tool_frames_prune(r->dir, LONG_MAX) < 0)
        return say(r, SKEIN_EXIT_RUNTIME, "%s: cannot remove the frames written after the checkpoint: %s", r->frames,
                   strerror(errno));
    if (r->cfg->output.frames &&
        skein_vtk_pvd_resume(&r->pvd, r->series_path, r->output_index, r->err, sizeof r->err) != 0)
        return SKEIN_EXIT_RUNTIME;
    if (!r->quiet) {
        fprintf(stderr, "skein run: resuming %s at step %llu, t = %.17g", r->dir, (unsigned long long)info.step, info.t);
        if (pruned > 0)
            fprintf(stderr, " (removed %ld frame files written after that checkpoint)", pruned);
        fputc('\n', stderr);
    }
    return 0;
}

static int start_fresh(run_ctx *r)
{
    skein_tool_afile af;
    FILE *f;
    char hdr[600];
    int n = snprintf(hdr, sizeof hdr, "step,t,dt,%s\n", r->ops->series_header(r->model));
    if (n < 0 || (size_t)n >= sizeof hdr)
        return say(r, SKEIN_EXIT_RUNTIME, "series header of model %s too long", r->ops->name);
    remove(r->ckpt_path);
    /* the header goes in atomically; rows are appended after it */
    if (!(f = skein_tool_afile_open(&af, r->series_path)) || fputs(hdr, f) < 0 || skein_tool_afile_commit(&af) != 0)
        return say(r, SKEIN_EXIT_RUNTIME, "%s: cannot write: %s", r->series_path, strerror(errno));
    r->series_crc = skein_tool_crc32(0, hdr, (size_t)n);
    r->series_fd = open(r->series_path, O_WRONLY | O_APPEND);
    if (r->series_fd < 0)
        return say(r, SKEIN_EXIT_RUNTIME, "%s: cannot open: %s", r->series_path, strerror(errno));
    if (r->ops->write_static && r->ops->write_static(r->model, r->dir, r->err, sizeof r->err) != 0)
        return SKEIN_EXIT_RUNTIME;
    if (write_output(r) != 0)
        return SKEIN_EXIT_RUNTIME;
    return 0;
}

/* Fresh, forced or resumed: decide, clear what must go, open log and series, write the
 * step-0 output and checkpoint of a fresh run. */
static int open_run_dir(run_ctx *r, const run_opts *o)
{
    char logpath[SKEIN_CFG_PATH_MAX + 16];
    int resume = o->resume, clear = o->force, used = skein_tool_dir_in_use(r->dir), rc;
    long holder;
    struct stat st;
    if (used < 0)
        return say(r, SKEIN_EXIT_RUNTIME, "%s: cannot read the output directory: %s", r->dir, strerror(errno));
    if (resume && stat(r->ckpt_path, &st) != 0 && errno == ENOENT) {
        /* killed before the step-0 checkpoint: nothing was computed that a fresh start loses */
        if (used)
            fprintf(stderr, "skein run: no checkpoint in %s (the run stopped before its first one): starting it "
                            "from t = 0\n", r->dir);
        else
            fprintf(stderr, "skein run: nothing to resume in %s (no run there yet): starting from t = 0\n", r->dir);
        resume = 0;
        clear = 1;
    } else if (!resume && used && !clear) {
        return say(r, SKEIN_EXIT_USAGE,
                   "%s already exists and is not empty: continue that run with --resume, or start it over with "
                   "--force (removes its series, frames, checkpoint, run.ini and log), or pick another -o DIR", r->dir);
    }
    if (skein_tool_mkdirs(r->frames) != 0)
        return say(r, SKEIN_EXIT_RUNTIME, "cannot create %s: %s", r->frames, strerror(errno));
    /* two processes in one directory would interleave rows and frames: one at a time */
    if ((r->lock_fd = skein_tool_dir_lock(r->dir, &holder)) < 0) {
        if (errno == EAGAIN)
            return say(r, SKEIN_EXIT_USAGE, "%s: another skein run (pid %ld) is writing this directory now; wait for "
                       "it or stop it first", r->dir, holder);
        return say(r, SKEIN_EXIT_RUNTIME, "%s: cannot take the run lock: %s", r->dir, strerror(errno));
    }
    if (clear && used && skein_tool_run_dir_clear(r->dir) != 0)
        return say(r, SKEIN_EXIT_RUNTIME, "%s: cannot clear the old run: %s", r->dir, strerror(errno));
    skein_tool_path_join(logpath, sizeof logpath, r->dir, "log.txt");
    r->log = fopen(logpath, resume ? "a" : "w");
    if (r->log) /* one line per output row: a killed run keeps its log up to its last row */
        setvbuf(r->log, NULL, _IOLBF, BUFSIZ);
    rc = resume ? resume_from_checkpoint(r) : start_fresh(r);
    if (rc == 0 && write_run_ini(r) != 0)
        rc = say(r, SKEIN_EXIT_RUNTIME, "%s/run.ini: cannot write: %s", r->dir, strerror(errno));
    if (rc == 0 && !resume && write_checkpoint(r) != 0)
        rc = SKEIN_EXIT_RUNTIME;
    if (rc == 0 && r->log)
        fprintf(r->log, "skein %s %s model, %d threads, preset %s, output %s\n", skein_build_info()->version,
                r->ops->name, skein_port_threads(), skein_build_info()->preset, r->dir);
    if (rc == 0 && r->log && r->cfg->fibers.placement == SKEIN_CFG_PLACE_SPIRAL_RANDOM) {
        int mirror;
        double turn;
        skein_cell_spiral_hand((uint64_t)r->cfg->run.seed, &mirror, &turn);
        fprintf(r->log, "anchors: golden spiral, mirrored %d, turn %.6f\n", mirror, turn);
    }
    return rc;
}

/* ---- step 4: stepping ------------------------------------------------------------------------ */

/* ---- ranks: rank 0 leads, the others step with it ---------------------------------------------
 * With the MPI port every rank runs the same model; only rank 0 touches the run directory
 * (reads a checkpoint, writes series, frames, checkpoints, log, progress). The others start
 * from rank 0's state and take each step it announces; passes split between the ranks
 * (skein_port_parallel_gather) are collective only inside create and step, so rank 0's output
 * work, which the others do not do, runs locally on it. */

static int lead(void) { return skein_port_rank() == 0; }

/* Rank 0 announces the next step (code -1, stepping to t_stop) or the end of the run (code =
 * its exit code); no-op with one rank. */
static int announce(double t_stop, int code)
{
    double ctl[2];
    ctl[0] = t_stop;
    ctl[1] = (double)code;
    return skein_port_bcast(ctl, sizeof ctl) == SKEIN_OK ? 0 : -1;
}

static skein_status step_all(run_ctx *r, double t_stop)
{
    skein_status s;
    skein_port_set_collective(1);
    s = r->ops->step(r->model, t_stop, r->err, sizeof r->err);
    skein_port_set_collective(0);
    return s;
}

/* After prepare (all ranks) and open_run_dir (rank 0): stop together if any rank failed, else
 * give every rank rank 0's state, the one it read from a checkpoint or started fresh. */
static int share_start(run_ctx *r, int rc)
{
    int bad = rc != 0;
    size_t n = 0;
    unsigned char *buf = 0;
    if (skein_port_ranks() == 1)
        return rc;
    if (skein_port_max_int(&bad) != SKEIN_OK)
        return say(r, SKEIN_EXIT_RUNTIME, "MPI: the ranks could not agree on the start");
    if (bad)
        return rc ? rc : say(r, SKEIN_EXIT_RUNTIME, "another rank failed to start the run (its message says why)");
    n = r->ops->state_bytes(r->model);
    buf = malloc(n ? n : 1);
    bad = !buf || (lead() && r->ops->save_state(r->model, buf, n) != 0);
    if (skein_port_max_int(&bad) != SKEIN_OK || bad || skein_port_bcast(buf, n) != SKEIN_OK ||
        (!lead() && r->ops->load_state(r->model, buf, n) != 0))
        rc = say(r, SKEIN_EXIT_RUNTIME, "rank %d: cannot receive the %lu-byte start state from rank 0",
                 skein_port_rank(), (unsigned long)n);
    free(buf);
    return rc;
}

/* Ranks > 0: step to each t_stop rank 0 announces until it announces the end; its exit code
 * is theirs. A step fails on every rank alike (same state, same arithmetic). */
static int follow_loop(run_ctx *r)
{
    for (;;) {
        double ctl[2];
        if (skein_port_bcast(ctl, sizeof ctl) != SKEIN_OK)
            return say(r, SKEIN_EXIT_RUNTIME, "MPI: lost rank 0");
        if (ctl[1] >= 0)
            return (int)ctl[1];
        step_all(r, ctl[0]);
    }
}

static int lead_loop(run_ctx *r)
{
    const skein_cfg *cfg = r->cfg;
    double t_next_out = (double)(r->output_index + 1) * cfg->run.output_interval;
    double t_next_ck = next_multiple(r->ops->time(r->model), cfg->run.checkpoint_interval);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, 0);
    sigaction(SIGTERM, &sa, 0);
    r->tty = isatty(2);
    r->t0_ns = skein_port_clock_ns();
    r->t_start = r->ops->time(r->model);
    while (r->ops->time(r->model) < cfg->run.t_final && !interrupted) {
        double t_stop = fmin(cfg->run.t_final, fmin(t_next_out, t_next_ck)), t;
        skein_status s;
        if (announce(t_stop, -1) != 0)
            return say(r, SKEIN_EXIT_RUNTIME, "MPI: cannot reach the other ranks");
        s = step_all(r, t_stop);
        if (s != SKEIN_OK) {
            char m[SKEIN_CFG_ERR_MAX];
            if (r->tty && !r->quiet)
                fputc('\n', stderr);
            if (r->log)
                fprintf(r->log, "failure %s: %s\n", skein_status_name(s), r->err);
            snprintf(m, sizeof m, "%s", r->err);
            return say(r, SKEIN_EXIT_RUNTIME, "numerical failure (%s): %s\nskein run: the last good checkpoint is %s "
                       "(t = %.6g or earlier)", skein_status_name(s), m, r->ckpt_path, r->ops->time(r->model));
        }
        t = r->ops->time(r->model);
        if (t >= t_next_out - 1e-12 * fabs(t_next_out)) {
            r->output_index++;
            if (write_output(r) != 0)
                return SKEIN_EXIT_RUNTIME;
            t_next_out = (double)(r->output_index + 1) * cfg->run.output_interval;
            progress(r, 0);
            if (r->log)
                fprintf(r->log, "t %.9g step %ld wall %.3f s\n", t, r->ops->steps(r->model),
                        (double)(skein_port_clock_ns() - r->t0_ns) * 1e-9);
        } else if (r->tty && !r->quiet) {
            progress(r, 0);
        }
        if (t >= t_next_ck - 1e-12 * fabs(t_next_ck) || t >= cfg->run.t_final) {
            r->checkpoint_index++;
            if (write_checkpoint(r) != 0)
                return SKEIN_EXIT_RUNTIME;
            t_next_ck = next_multiple(t, cfg->run.checkpoint_interval);
        }
    }
    return 0;
}

static int run_loop(run_ctx *r)
{
    int rc;
    if (!lead())
        return follow_loop(r);
    rc = lead_loop(r);
    announce(0.0, rc);
    return rc;
}

/* ---- step 5: messages and exit code ---------------------------------------------------------- */

static int finish(run_ctx *r, const run_opts *o, int rc)
{
    if (!lead()) {
        /* rank 0 reports; the others only tidy up */
    } else if (rc == 0 && interrupted) {
        /* the step in flight has finished: the state is consistent, save it */
        if (write_checkpoint(r) != 0)
            fprintf(stderr, "\nskein run: %s\n", r->err);
        fprintf(stderr, "\nskein run: interrupted at t = %.6g (step %ld); checkpoint written.\n"
                        "resume with: skein run %s -o %s --resume\n",
                r->ops->time(r->model), r->ops->steps(r->model), o->config, r->dir);
        rc = 128 + (int)interrupted;
    } else if (rc == 0) {
        if (r->tty && !r->quiet)
            progress(r, 1);
        if (o->profile && skein_tool_profile_finish(r->dir, r->quiet ? 0 : stderr, r->err, sizeof r->err) != 0)
            fprintf(stderr, "skein run: %s\n", r->err);
        if (!r->quiet)
            fprintf(stderr, "skein run: done, t = %.6g after %ld steps; results in %s/ (series.csv, run.pvd for "
                    "ParaView, frames/, run.ini, checkpoint.skc)\n", r->ops->time(r->model), r->ops->steps(r->model), r->dir);
    } else {
        fprintf(stderr, "skein run: %s\n", r->err);
    }
    skein_vtk_pvd_free(&r->pvd);
    if (r->log)
        fclose(r->log);
    if (r->series_fd >= 0)
        close(r->series_fd);
    if (r->lock_fd >= 0)
        close(r->lock_fd);
    if (r->ops)
        r->ops->destroy(r->model);
    if (rc == 0)
        skein_port_shutdown();
    return rc;
}

int skein_cmd_run(int argc, char **argv)
{
    static skein_cfg cfg;
    static run_ctx r;
    run_opts o;
    int rc = parse_args(argc, argv, &o);
    if (rc)
        return rc;
    memset(&r, 0, sizeof r);
    r.series_fd = r.lock_fd = -1;
    if (o.profile && lead())
        skein_tool_profile_start();
    skein_port_set_collective(0); /* on only where every rank makes the same calls */
    rc = prepare(&r, &cfg, &o);
    if (rc == 0 && lead())
        rc = open_run_dir(&r, &o);
    rc = share_start(&r, rc);
    if (rc == 0)
        rc = run_loop(&r);
    return finish(&r, &o, rc);
}
