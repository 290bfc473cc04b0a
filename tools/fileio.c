#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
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
    memcpy(af->path, path, n + 1);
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
    if (!bad && fsync(fileno(af->f)) != 0)
        bad = 1;
    if (fclose(af->f) != 0)
        bad = 1;
    af->f = 0;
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

int skein_tool_path_join(char *out, size_t outlen, const char *dir, const char *name)
{
    int k = snprintf(out, outlen, "%s/%s", dir, name);
    return (k < 0 || (size_t)k >= outlen) ? -1 : 0;
}
