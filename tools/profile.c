/* Small strict CSV reader for numeric columns (profiles, sample points). */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "profile.h"

static int header_matches(const char *line, int ncol, const char *const *names)
{
    char buf[512];
    size_t n = 0;
    int col = 0;
    const char *p;
    for (p = line;; p++) {
        if (*p == ',' || *p == '\0' || *p == '\n' || *p == '\r') {
            buf[n] = '\0';
            if (col >= ncol || strcmp(buf, names[col]) != 0)
                return 0;
            col++;
            n = 0;
            if (*p != ',')
                break;
        } else if (!isspace((unsigned char)*p) && n + 1 < sizeof buf) {
            buf[n++] = (char)tolower((unsigned char)*p);
        }
    }
    return col == ncol;
}

static int blank(const char *s)
{
    for (; *s; s++)
        if (!isspace((unsigned char)*s))
            return 0;
    return 1;
}

void skein_tool_csv_free(int ncol, double **cols, int *lines)
{
    int c;
    for (c = 0; c < ncol; c++) {
        free(cols[c]);
        cols[c] = NULL;
    }
    free(lines);
}

int skein_tool_csv_read(const char *path, int ncol, const char *const *names, double **cols,
                        size_t *nrows, int **lines, char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    char line[4096];
    int lineno = 0, have_header = 0, c, *ln = NULL;
    size_t n = 0, cap = 0;
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return 2;
    }
    for (c = 0; c < ncol; c++)
        cols[c] = NULL;
    while (fgets(line, sizeof line, f)) {
        char *p = line, *end;
        lineno++;
        if (blank(line))
            continue;
        if (!have_header) {
            if (!header_matches(line, ncol, names)) {
                char want[256] = "";
                for (c = 0; c < ncol; c++) {
                    strncat(want, names[c], sizeof want - strlen(want) - 2);
                    if (c + 1 < ncol)
                        strcat(want, ",");
                }
                snprintf(err, errlen, "%s:%d: header must be '%s'", path, lineno, want);
                goto fail;
            }
            have_header = 1;
            continue;
        }
        if (n == cap) {
            size_t nc = cap ? 2 * cap : 256;
            for (c = 0; c < ncol; c++) {
                double *t = realloc(cols[c], nc * sizeof *t);
                if (!t) {
                    snprintf(err, errlen, "%s:%d: out of memory", path, lineno);
                    goto fail;
                }
                cols[c] = t;
            }
            {
                int *t = realloc(ln, nc * sizeof *t);
                if (!t) {
                    snprintf(err, errlen, "%s:%d: out of memory", path, lineno);
                    goto fail;
                }
                ln = t;
            }
            cap = nc;
        }
        for (c = 0; c < ncol; c++) {
            errno = 0;
            cols[c][n] = strtod(p, &end);
            if (end == p || errno == ERANGE || !(cols[c][n] - cols[c][n] == 0.0)) {
                snprintf(err, errlen, "%s:%d: column %d (%s) is not a finite number", path, lineno,
                         c + 1, names[c]);
                goto fail;
            }
            p = end;
            while (isspace((unsigned char)*p) && *p != '\n')
                p++;
            if (c + 1 < ncol) {
                if (*p != ',') {
                    snprintf(err, errlen, "%s:%d: expected %d comma-separated numbers", path, lineno, ncol);
                    goto fail;
                }
                p++;
            }
        }
        if (!blank(p)) {
            snprintf(err, errlen, "%s:%d: expected %d comma-separated numbers", path, lineno, ncol);
            goto fail;
        }
        ln[n] = lineno;
        n++;
    }
    if (ferror(f)) {
        snprintf(err, errlen, "%s: read error", path);
        goto fail;
    }
    fclose(f);
    if (!have_header) {
        snprintf(err, errlen, "%s: empty file (no header)", path);
        skein_tool_csv_free(ncol, cols, ln);
        return 2;
    }
    *nrows = n;
    if (lines)
        *lines = ln;
    else
        free(ln);
    return 0;
fail:
    fclose(f);
    skein_tool_csv_free(ncol, cols, ln);
    return 2;
}
