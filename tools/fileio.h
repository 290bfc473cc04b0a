/* Crash-safe output files: every file skein writes goes to "PATH.tmp.PID", is flushed and
 * fsync'd, then renamed over PATH, so a reader never sees a torn file whatever instant the
 * process dies at (rename is atomic on POSIX file systems). A PATH that exists and is not a
 * regular file (/dev/null, /dev/stdout, a FIFO) is written in place: renaming over it would
 * replace the device with a plain file (as root, /dev/null itself). */
#ifndef SKEIN_TOOLS_FILEIO_H
#define SKEIN_TOOLS_FILEIO_H

#include <stdio.h>

typedef struct skein_tool_afile {
    FILE *f;            /* write through this */
    char path[1200];    /* final name */
    char tmp[1240];     /* temporary name */
    int direct;         /* 1: PATH is written in place (not a regular file) */
} skein_tool_afile;

/* Open PATH's temporary for writing ("wb"). Returns the FILE or NULL (errno set). */
FILE *skein_tool_afile_open(skein_tool_afile *af, const char *path);

/* Flush, fsync, close and rename onto the final name (then fsync the directory).
 * Returns 0, or -1 (the temporary is removed, errno set). */
int skein_tool_afile_commit(skein_tool_afile *af);

/* Close and remove the temporary, leaving any previous PATH untouched. */
void skein_tool_afile_abort(skein_tool_afile *af);

/* mkdir -p; returns 0 or -1. */
int skein_tool_mkdirs(const char *dir);

/* 1 if dir exists and holds any entry, 0 if it is missing or empty, -1 on error (errno). */
int skein_tool_dir_in_use(const char *dir);

/* Remove what `skein run` writes into a run directory, nothing else: the regular files
 * run.ini, series.csv, checkpoint.skc, log.txt, *.vtp and *.tmp.* temporaries in dir, and the
 * regular files of dir/frames. Returns 0, or -1 (errno set). */
int skein_tool_run_dir_clear(const char *dir);

/* In a frames directory, remove the frames NAME_NNNNNN.vtp numbered above `last` and any
 * *.tmp.* temporary (a resume then rewrites exactly the frames after its checkpoint).
 * Returns the number removed, or -1 (errno set). */
long skein_tool_frames_prune(const char *frames, long last);

/* Take the run lock of dir (an fcntl write lock on dir/.skein-lock, released by the kernel
 * when the process ends, even by kill -9). Returns the open descriptor (keep it open), or -1:
 * errno EAGAIN when another process holds it (*holder = its pid), else the open error. */
int skein_tool_dir_lock(const char *dir, long *holder);

/* Join dir and name into out ("dir/name"); returns 0, or -1 if it does not fit. */
int skein_tool_path_join(char *out, size_t outlen, const char *dir, const char *name);

#endif
