#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#include "fileio.h"

FILE *skein_tool_afile_open(skein_tool_afile *af, const char *path)
{
    size_t n = strlen(path);
    if (n + 1 > sizeof af->path) {
        errno = ENAMETOOLONG;
        return 0;
    }
    struct stat st;
    memcpy(af->path, path, n + 1);
    af->direct = stat(path, &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
    if (af->direct) {
        af->tmp[0] = 0;
        af->f = fopen(path, "wb");
        return af->f;
    }
    snprintf(af->tmp, sizeof af->tmp, "%s.tmp.%ld", path, (long)getpid());
    af->f = fopen(af->tmp, "wb");
    return af->f;
}

static void fsync_parent_dir(const char *path)
{
    char dir[1200];
    const char *slash = strrchr(path, '/');
    int fd;
    if (!slash) {
        strcpy(dir, ".");
    } else {
        size_t n = (size_t)(slash - path);
        if (n == 0)
            n = 1;
        if (n >= sizeof dir)
            return;
        memcpy(dir, path, n);
        dir[n] = 0;
    }
    fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

int skein_tool_afile_commit(skein_tool_afile *af)
{
    int bad = 0;
    if (!af->f)
        return -1;
    if (fflush(af->f) != 0 || ferror(af->f))
        bad = 1;
    if (!bad && !af->direct && fsync(fileno(af->f)) != 0)
        bad = 1;
    if (fclose(af->f) != 0)
        bad = 1;
    af->f = 0;
    if (af->direct)
        return bad ? -1 : 0;
    if (bad || rename(af->tmp, af->path) != 0) {
        int e = errno;
        remove(af->tmp);
        errno = e;
        return -1;
    }
    fsync_parent_dir(af->path);
    return 0;
}

void skein_tool_afile_abort(skein_tool_afile *af)
{
    if (af->f) {
        fclose(af->f);
        af->f = 0;
    }
    if (!af->direct)
        remove(af->tmp);
}

int skein_tool_mkdirs(const char *dir)
{
    char buf[1200];
    size_t i, n = strlen(dir);
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, dir, n + 1);
    for (i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == 0) {
            char c = buf[i];
            buf[i] = 0;
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return -1;
            buf[i] = c;
        }
    }
    return 0;
}

int skein_tool_dir_in_use(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int used = 0;
    if (!d)
        return errno == ENOENT ? 0 : -1;
    while (!used && (e = readdir(d)) != 0)
        used = strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
    closedir(d);
    return used;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n >= k && !strcmp(s + n - k, suffix);
}

/* Remove the regular files of dir that `pick` selects (by name); returns the count or -1. */
static long remove_files(const char *dir, int (*pick)(const char *name, long arg), long arg)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    long n = 0;
    if (!d)
        return errno == ENOENT ? 0 : -1;
    while ((e = readdir(d)) != 0) {
        char path[1200];
        struct stat st;
        if (!pick(e->d_name, arg) || skein_tool_path_join(path, sizeof path, dir, e->d_name) != 0)
            continue;
        if (lstat(path, &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        if (remove(path) != 0) {
            int err = errno;
            closedir(d);
            errno = err;
            return -1;
        }
        n++;
    }
    closedir(d);
    return n;
}

static int is_run_file(const char *name, long arg)
{
    (void)arg;
    return !strcmp(name, "run.ini") || !strcmp(name, "series.csv") || !strcmp(name, "checkpoint.skc") ||
           !strcmp(name, "log.txt") || ends_with(name, ".vtp") || strstr(name, ".tmp.") != 0;
}

static int any_name(const char *name, long arg)
{
    (void)arg;
    return strcmp(name, ".") != 0 && strcmp(name, "..") != 0;
}

int skein_tool_run_dir_clear(const char *dir)
{
    char frames[1200];
    if (skein_tool_path_join(frames, sizeof frames, dir, "frames") != 0) {
        errno = ENAMETOOLONG;
        return -1;
    }
    if (remove_files(frames, any_name, 0) < 0 || remove_files(dir, is_run_file, 0) < 0)
        return -1;
    return 0;
}

/* NAME_NNNNNN.vtp with NNNNNN > last, or a temporary */
static int is_later_frame(const char *name, long last)
{
    const char *us = strrchr(name, '_');
    char *end;
    long k;
    if (strstr(name, ".tmp."))
        return 1;
    if (!us || !ends_with(name, ".vtp"))
        return 0;
    k = strtol(us + 1, &end, 10);
    return end != us + 1 && !strcmp(end, ".vtp") && k > last;
}

long skein_tool_frames_prune(const char *frames, long last)
{
    return remove_files(frames, is_later_frame, last);
}

int skein_tool_dir_lock(const char *dir, long *holder)
{
    char path[1200];
    struct flock fl;
    int fd;
    *holder = 0;
    if (skein_tool_path_join(path, sizeof path, dir, ".skein-lock") != 0) {
        errno = ENAMETOOLONG;
        return -1;
    }
    if ((fd = open(path, O_RDWR | O_CREAT, 0666)) < 0)
        return -1;
    memset(&fl, 0, sizeof fl);
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    if (fcntl(fd, F_SETLK, &fl) == 0)
        return fd;
    if (errno == EACCES || errno == EAGAIN) {
        memset(&fl, 0, sizeof fl);
        fl.l_type = F_WRLCK;
        fl.l_whence = SEEK_SET;
        if (fcntl(fd, F_GETLK, &fl) == 0 && fl.l_type != F_UNLCK)
            *holder = (long)fl.l_pid;
        errno = EAGAIN;
    }
    {
        int e = errno;
        close(fd);
        errno = e;
    }
    return -1;
}

int skein_tool_path_join(char *out, size_t outlen, const char *dir, const char *name)
{
    int k = snprintf(out, outlen, "%s/%s", dir, name);
    return (k < 0 || (size_t)k >= outlen) ? -1 : 0;
}
