/* ParaView .pvd collections of a run directory (see vtk.h). The times come from the caller
 * (the run loop knows them exactly), so a collection never has to parse the frames; which
 * series exist is read from the frames/ directory, so a model adding a series (flow_, wall_,
 * defects_) needs no registration. */
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fileio.h"
#include "run_series.h"
#include "vtk.h"

void skein_vtk_pvd_init(skein_vtk_pvd *c, const char *dir)
{
    memset(c, 0, sizeof *c);
    snprintf(c->dir, sizeof c->dir, "%s", dir);
}

void skein_vtk_pvd_free(skein_vtk_pvd *c)
{
    free(c->t);
    c->t = 0;
    c->n_frames = c->cap = 0;
}

/* Is name "STEM_NNNNNN.vtp" with NNNNNN = index? Copies STEM into stem. */
static int frame_name(const char *name, long index, char *stem, size_t n)
{
    char tail[32];
    size_t len = strlen(name), tl;
    snprintf(tail, sizeof tail, "_%06ld.vtp", index);
    tl = strlen(tail);
    if (len <= tl || len - tl >= n || strcmp(name + len - tl, tail) != 0)
        return 0;
    memcpy(stem, name, len - tl);
    stem[len - tl] = 0;
    return 1;
}

static int find_stem(const skein_vtk_pvd *c, const char *stem)
{
    int i;
    for (i = 0; i < c->n_series; i++)
        if (!strcmp(c->stem[i], stem))
            return i;
    return -1;
}

int skein_vtk_pvd_add(skein_vtk_pvd *c, long index, double t, char *err, size_t errlen)
{
    char frames[1100], stem[SKEIN_VTK_PVD_STEM_MAX];
    DIR *d;
    struct dirent *e;
    if (index < 0 || index > c->n_frames) {
        snprintf(err, errlen, "%s: frame %ld recorded after %ld frames", c->dir, index, c->n_frames);
        return -1;
    }
    if (index >= c->cap) {
        long cap = c->cap ? 2 * c->cap : 64;
        double *nt = realloc(c->t, (size_t)cap * sizeof *nt);
        if (!nt) {
            snprintf(err, errlen, "%s: out of memory for the frame list", c->dir);
            return -1;
        }
        c->t = nt;
        c->cap = cap;
    }
    c->t[index] = t;
    c->n_frames = index + 1;
    skein_tool_path_join(frames, sizeof frames, c->dir, "frames");
    if (!(d = opendir(frames))) {
        snprintf(err, errlen, "%s: cannot list: %s", frames, strerror(errno));
        return -1;
    }
    while ((e = readdir(d)) != 0)
        if (frame_name(e->d_name, index, stem, sizeof stem) && find_stem(c, stem) < 0 &&
            c->n_series < SKEIN_VTK_PVD_MAX_SERIES) {
            /* sorted by name, so the parts of run.pvd do not depend on the directory order */
            int j = c->n_series++;
            for (; j > 0 && strcmp(c->stem[j - 1], stem) > 0; j--) {
                memcpy(c->stem[j], c->stem[j - 1], SKEIN_VTK_PVD_STEM_MAX);
                c->first[j] = c->first[j - 1];
            }
            snprintf(c->stem[j], SKEIN_VTK_PVD_STEM_MAX, "%s", stem);
            c->first[j] = index;
        }
    closedir(d);
    return 0;
}

/* The static .vtp files of the run directory (wall.vtp, nucleus.vtp), sorted by name. */
static void list_static(skein_vtk_pvd *c)
{
    DIR *d = opendir(c->dir);
    struct dirent *e;
    int i, j;
    c->n_static = 0;
    if (!d)
        return;
    while ((e = readdir(d)) != 0) {
        size_t len = strlen(e->d_name);
        if (len > 4 && len < SKEIN_VTK_PVD_STEM_MAX && !strcmp(e->d_name + len - 4, ".vtp") &&
            c->n_static < SKEIN_VTK_PVD_MAX_SERIES)
            memcpy(c->static_name[c->n_static++], e->d_name, len + 1); /* len < STEM_MAX: fits */
    }
    closedir(d);
    for (i = 1; i < c->n_static; i++) /* insertion sort: a handful of names */
        for (j = i; j > 0 && strcmp(c->static_name[j - 1], c->static_name[j]) > 0; j--) {
            char tmp[SKEIN_VTK_PVD_STEM_MAX];
            memcpy(tmp, c->static_name[j], sizeof tmp);
            memcpy(c->static_name[j], c->static_name[j - 1], sizeof tmp);
            memcpy(c->static_name[j - 1], tmp, sizeof tmp);
        }
}

/* Is static file "X.vtp" also a frame series X? */
static int series_of(const skein_vtk_pvd *c, const char *file)
{
    char stem[SKEIN_VTK_PVD_STEM_MAX];
    size_t len = strlen(file);
    memcpy(stem, file, len - 4);
    stem[len - 4] = 0;
    return find_stem(c, stem) >= 0;
}

/* One collection file: series `only` (or every series and the static files when only < 0). */
static int write_collection(const skein_vtk_pvd *c, const char *name, int only, char *err, size_t errlen)
{
    char path[1100];
    skein_tool_afile af;
    FILE *f;
    long k;
    int i;
    skein_tool_path_join(path, sizeof path, c->dir, name);
    if (!(f = skein_tool_afile_open(&af, path))) {
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        return -1;
    }
    fputs("<?xml version=\"1.0\"?>\n<!-- skein run: frames with their simulated time t (s); see docs/outputs.md -->\n"
          "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n", f);
    for (k = 0; k < c->n_frames; k++) {
        for (i = 0; i < c->n_series; i++)
            if ((only < 0 || i == only) && k >= c->first[i])
                fprintf(f, "<DataSet timestep=\"%.17g\" group=\"\" part=\"%d\" name=\"%s\" file=\"frames/%s_%06ld.vtp\"/>\n",
                        c->t[k], only < 0 ? i : 0, c->stem[i], c->stem[i], k);
        for (i = 0; only < 0 && i < c->n_static; i++)
            if (!series_of(c, c->static_name[i])) /* wall.vtp when wall_NNNNNN.vtp exist */
                fprintf(f, "<DataSet timestep=\"%.17g\" group=\"\" part=\"%d\" name=\"%.*s\" file=\"%s\"/>\n", c->t[k],
                    c->n_series + i, (int)(strlen(c->static_name[i]) - 4), c->static_name[i], c->static_name[i]);
    }
    fputs("</Collection>\n</VTKFile>\n", f);
    if (ferror(f)) {
        skein_tool_afile_abort(&af);
        snprintf(err, errlen, "%s: write error", path);
        return -1;
    }
    if (skein_tool_afile_commit(&af) != 0) {
        snprintf(err, errlen, "%s: cannot commit: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

int skein_vtk_pvd_write(skein_vtk_pvd *c, char *err, size_t errlen)
{
    char name[SKEIN_VTK_PVD_STEM_MAX + 8];
    int i;
    list_static(c);
    for (i = 0; i < c->n_series; i++) {
        snprintf(name, sizeof name, "%s.pvd", c->stem[i]);
        if (write_collection(c, name, i, err, errlen) != 0)
            return -1;
    }
    return write_collection(c, "run.pvd", -1, err, errlen);
}

int skein_vtk_pvd_resume(skein_vtk_pvd *c, const char *series_path, long last, char *err, size_t errlen)
{
    skein_tool_series ser;
    long k;
    int tc, rc = 0;
    if (skein_tool_series_read(series_path, &ser, err, errlen) != 0)
        return -1;
    tc = skein_tool_series_col(&ser, "t");
    if (tc < 0 || ser.nrow <= last) {
        snprintf(err, errlen, "%s: %ld rows with a t column expected for the frames on disk", series_path, last + 1);
        rc = -1;
    }
    for (k = 0; k <= last && rc == 0; k++)
        rc = skein_vtk_pvd_add(c, k, ser.v[k * ser.ncol + tc], err, errlen);
    skein_tool_series_free(&ser);
    return rc;
}
