/* Reading a run's series.csv. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "run_series.h"

int skein_tool_series_read(const char *path, skein_tool_series *s, char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    char line[8192];
    long cap = 0, lineno = 1;
    memset(s, 0, sizeof *s);
    if (!f) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return 2;
    }
    if (!fgets(line, sizeof line, f)) {
        snprintf(err, errlen, "%s: empty file (no header)", path);
        fclose(f);
        return 2;
    }
    {
        char *tok = strtok(line, ",\r\n");
        while (tok && s->ncol < SKEIN_SERIES_MAX_COLS) {
            snprintf(s->name[s->ncol++], sizeof s->name[0], "%s", tok);
            tok = strtok(NULL, ",\r\n");
        }
    }
    while (fgets(line, sizeof line, f)) {
        char *p = line, *e;
        int c;
        lineno++;
        if (line[0] == '\n' || line[0] == 0)
            continue;
        if (s->nrow == cap) {
            double *nv;
            cap = cap ? 2 * cap : 256;
            nv = (double *)realloc(s->v, (size_t)cap * (size_t)s->ncol * sizeof(double));
            if (!nv) {
                snprintf(err, errlen, "%s: out of memory", path);
                fclose(f);
                skein_tool_series_free(s);
                return 2;
            }
            s->v = nv;
        }
        for (c = 0; c < s->ncol; c++) {
            double d = strtod(p, &e);
            if (e == p) {
                snprintf(err, errlen, "%s:%ld: column %d (%s) is not a number", path, lineno, c + 1, s->name[c]);
                fclose(f);
                skein_tool_series_free(s);
                return 2;
            }
            s->v[s->nrow * s->ncol + c] = d;
            p = e;
            if (*p == ',')
                p++;
        }
        s->nrow++;
    }
    fclose(f);
    return 0;
}

int skein_tool_series_col(const skein_tool_series *s, const char *name)
{
    int c;
    for (c = 0; c < s->ncol; c++)
        if (!strcmp(s->name[c], name))
            return c;
    return -1;
}

double skein_tool_series_get(const skein_tool_series *s, long row, const char *name)
{
    int c = skein_tool_series_col(s, name);
    if (c < 0 || row < 0 || row >= s->nrow)
        return NAN;
    return s->v[row * s->ncol + c];
}

void skein_tool_series_free(skein_tool_series *s)
{
    free(s->v);
    s->v = NULL;
    s->nrow = 0;
}
