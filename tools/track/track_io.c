/* CSV readers and writers of the tracking pipeline, and the TrackMate XML writer. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "track_io.h"

static char *dupstr(const char *s, size_t n)
{
    char *d = malloc(n + 1);
    if (!d)
        return NULL;
    memcpy(d, s, n);
    d[n] = 0;
    return d;
}

void skein_tool_tcsv_free(skein_tool_tcsv *t)
{
    int i;
    if (!t)
        return;
    for (i = 0; i < t->ncol; i++)
        free(t->names[i]);
    free(t->names);
    free(t->v);
    memset(t, 0, sizeof *t);
}

/* Splits one line into fields (commas; surrounding spaces and double quotes trimmed). */
static int split(char *line, char **f, int maxf)
{
    int n = 0;
    char *p = line;
    for (;;) {
        char *q = strchr(p, ',');
        char *e;
        if (q)
            *q = 0;
        while (*p == ' ' || *p == '\t' || *p == '"')
            p++;
        e = p + strlen(p);
        while (e > p && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '"' || e[-1] == '\r' ||
                         e[-1] == '\n'))
            *--e = 0;
        if (n < maxf)
            f[n] = p;
        n++;
        if (!q)
            break;
        p = q + 1;
    }
    return n;
}

int skein_tool_tcsv_read(const char *path, skein_tool_tcsv *t, char *err, size_t errlen)
{
    FILE *fp;
    char *line = NULL;
    size_t cap = 0, rowcap = 0;
    long lineno = 0;
    int i;
    char *fields[512];
    memset(t, 0, sizeof *t);
    fp = fopen(path, "r");
    if (!fp) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return 2;
    }
    {
        int c;
        size_t len = 0;
        /* read the header, skipping comment lines starting with '#' */
        for (;;) {
            len = 0;
            while ((c = fgetc(fp)) != EOF && c != '\n') {
                if (len + 2 > cap) {
                    cap = cap ? 2 * cap : 256;
                    line = realloc(line, cap);
                    if (!line) {
                        fclose(fp);
                        snprintf(err, errlen, "%s: out of memory", path);
                        return 2;
                    }
                }
                line[len++] = (char)c;
            }
            lineno++;
            if (len == 0 && c == EOF) {
                fclose(fp);
                free(line);
                snprintf(err, errlen, "%s: empty file (no header line)", path);
                return 2;
            }
            if (!line)
                continue;
            line[len] = 0;
            if (line[0] != '#' && len > 0)
                break;
            if (line[0] == '#') {
                /* provenance: "# key = value" lines, kept without the "# " */
                size_t m = strlen(t->meta);
                const char *txt = line + 1 + (line[1] == ' ');
                snprintf(t->meta + m, sizeof t->meta - m, "%s\n", txt);
            }
        }
    }
    t->ncol = split(line, fields, 512);
    if (t->ncol > 512) {
        fclose(fp);
        free(line);
        snprintf(err, errlen, "%s: more than 512 columns", path);
        return 2;
    }
    t->names = calloc((size_t)t->ncol, sizeof(char *));
    for (i = 0; i < t->ncol; i++)
        t->names[i] = dupstr(fields[i], strlen(fields[i]));
    for (;;) {
        int c, nf;
        size_t len = 0;
        while ((c = fgetc(fp)) != EOF && c != '\n') {
            if (len + 2 > cap) {
                cap = 2 * cap;
                line = realloc(line, cap);
            }
            line[len++] = (char)c;
        }
        if (len == 0 && c == EOF)
            break;
        lineno++;
        line[len] = 0;
        if (len == 0 || line[0] == '#' || (len == 1 && line[0] == '\r'))
            continue;
        nf = split(line, fields, 512);
        if (nf != t->ncol) {
            snprintf(err, errlen, "%s:%ld: %d fields, the header has %d", path, lineno, nf, t->ncol);
            fclose(fp);
            free(line);
            skein_tool_tcsv_free(t);
            return 2;
        }
        if ((size_t)t->nrow + 1 > rowcap) {
            rowcap = rowcap ? 2 * rowcap : 1024;
            t->v = realloc(t->v, rowcap * (size_t)t->ncol * sizeof(double));
        }
        for (i = 0; i < nf; i++) {
            char *end;
            double x;
            if (!fields[i][0]) {
                t->v[t->nrow * t->ncol + i] = NAN;
                continue;
            }
            errno = 0;
            x = strtod(fields[i], &end);
            if (*end) {
                x = NAN; /* non-numeric field (names, booleans): not used as a number */
            }
            t->v[t->nrow * t->ncol + i] = x;
        }
        t->nrow++;
    }
    fclose(fp);
    free(line);
    return 0;
}

int skein_tool_tcsv_col(const skein_tool_tcsv *t, const char *names)
{
    const char *p = names;
    while (*p) {
        const char *q = strchr(p, '|');
        size_t n = q ? (size_t)(q - p) : strlen(p);
        int i;
        for (i = 0; i < t->ncol; i++) {
            size_t k;
            if (strlen(t->names[i]) != n)
                continue;
            for (k = 0; k < n; k++)
                if (tolower((unsigned char)t->names[i][k]) != tolower((unsigned char)p[k]))
                    break;
            if (k == n)
                return i;
        }
        if (!q)
            break;
        p = q + 1;
    }
    return -1;
}

static int need(const skein_tool_tcsv *t, const char *path, const char *names, int *col,
                char *err, size_t errlen)
{
    *col = skein_tool_tcsv_col(t, names);
    if (*col < 0) {
        snprintf(err, errlen, "%s: missing column '%s'", path, names);
        return 2;
    }
    return 0;
}

int skein_tool_meta_get(const char *meta, const char *key, char *out, size_t outlen)
{
    size_t k = strlen(key);
    const char *p = meta;
    while (p && *p) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (len > k + 2 && !strncmp(p, key, k) && !strncmp(p + k, " = ", 3)) {
            size_t m = len - k - 3 < outlen - 1 ? len - k - 3 : outlen - 1;
            memcpy(out, p + k + 3, m);
            out[m] = 0;
            return 1;
        }
        p = e ? e + 1 : NULL;
    }
    return 0;
}

/* The frame interval of a table: its header line, else time / frame of a time column. */
static int table_timing(const skein_tool_tcsv *t, const char *path, int cf, skein_tool_timing *tm,
                        char *err, size_t errlen)
{
    char v[200];
    int ct;
    long i;
    tm->dt = 0;
    tm->source[0] = 0;
    memcpy(tm->meta, t->meta, sizeof tm->meta);
    if (skein_tool_meta_get(t->meta, "frame_interval", v, sizeof v)) {
        tm->dt = strtod(v, NULL);
        if (!(tm->dt > 0) || !isfinite(tm->dt)) {
            snprintf(err, errlen, "%s: header line 'frame_interval = %s' is not a positive time",
                     path, v);
            return 2;
        }
        snprintf(tm->source, sizeof tm->source, "%.140s header", path);
        return 0;
    }
    ct = cf < 0 ? -1 : skein_tool_tcsv_col(t, "POSITION_T|t_s|time");
    if (ct < 0)
        return 0;
    for (i = 0; i < t->nrow; i++) {
        double fr = t->v[i * t->ncol + cf], tt = t->v[i * t->ncol + ct], d;
        if (!(fr > 0) || !isfinite(tt))
            continue;
        d = tt / fr;
        if (tm->dt == 0)
            tm->dt = d;
        else if (fabs(d - tm->dt) > 1e-6 * fabs(tm->dt)) {
            snprintf(err, errlen, "%s: data row %ld: %s / frame = %.9g s differs from %.9g s of the "
                     "earlier rows (a constant frame interval is needed)", path, i + 1,
                     t->names[ct], d, tm->dt);
            return 2;
        }
    }
    if (tm->dt < 0) {
        snprintf(err, errlen, "%s: negative times in column %s", path, t->names[ct]);
        return 2;
    }
    if (tm->dt > 0)
        snprintf(tm->source, sizeof tm->source, "%.120s %s column", path, t->names[ct]);
    return 0;
}

int skein_tool_read_spots(const char *path, skein_track_spot **spots, long *n, int *has_z,
                          skein_tool_timing *tm, char *err, size_t errlen)
{
    skein_tool_tcsv t;
    int cid, cf, cx, cy, cz, cq, rc;
    long i;
    *spots = NULL;
    *n = 0;
    rc = skein_tool_tcsv_read(path, &t, err, errlen);
    if (rc)
        return rc;
    if ((rc = need(&t, path, "id|spot_id|ID", &cid, err, errlen)) ||
        (rc = need(&t, path, "frame|FRAME|t", &cf, err, errlen)) ||
        (rc = need(&t, path, "x|position_x|POSITION_X", &cx, err, errlen)) ||
        (rc = need(&t, path, "y|position_y|POSITION_Y", &cy, err, errlen))) {
        skein_tool_tcsv_free(&t);
        return rc;
    }
    cz = skein_tool_tcsv_col(&t, "z|position_z|POSITION_Z");
    cq = skein_tool_tcsv_col(&t, "quality|QUALITY");
    if (tm && (rc = table_timing(&t, path, cf, tm, err, errlen)) != 0) {
        skein_tool_tcsv_free(&t);
        return rc;
    }
    if (t.nrow == 0) {
        snprintf(err, errlen, "%s: no spots (header only)", path);
        skein_tool_tcsv_free(&t);
        return 2;
    }
    *spots = calloc((size_t)t.nrow, sizeof(skein_track_spot));
    for (i = 0, *n = 0; i < t.nrow; i++) {
        const double *r = t.v + i * t.ncol;
        skein_track_spot *s = &(*spots)[*n];
        /* TrackMate's CSV export repeats the header as names, short names and units: rows
         * right after the header with neither a numeric id nor frame are skipped */
        if (i < 3 && *n == 0 && isnan(r[cid]) && isnan(r[cf]))
            continue;
        if (!isfinite(r[cid]) || !isfinite(r[cf]) || !isfinite(r[cx]) || !isfinite(r[cy]) ||
            (cz >= 0 && !isfinite(r[cz])) || r[cf] < 0 || r[cf] != floor(r[cf]) || r[cf] > 2147483647.0) {
            snprintf(err, errlen, "%s: data row %ld: bad id, frame or position", path, i + 1);
            free(*spots);
            *spots = NULL;
            skein_tool_tcsv_free(&t);
            return 2;
        }
        s->id = (long)r[cid];
        s->frame = (int)r[cf];
        s->x = r[cx];
        s->y = r[cy];
        s->z = cz >= 0 ? r[cz] : 0.0;
        s->quality = cq >= 0 && isfinite(r[cq]) ? r[cq] : 0.0;
        (*n)++;
    }
    if (*n == 0) {
        snprintf(err, errlen, "%s: no spots (no numeric rows)", path);
        free(*spots);
        *spots = NULL;
        skein_tool_tcsv_free(&t);
        return 2;
    }
    if (has_z)
        *has_z = cz >= 0;
    skein_tool_tcsv_free(&t);
    return 0;
}

int skein_tool_read_vectors(const char *path, skein_track_vec **vec, long *n, int *has_z,
                            skein_tool_timing *tm, char *err, size_t errlen)
{
    skein_tool_tcsv t;
    int cx, cy, cz, cvx, cvy, cvz, ct, rc;
    long i;
    *vec = NULL;
    *n = 0;
    rc = skein_tool_tcsv_read(path, &t, err, errlen);
    if (rc)
        return rc;
    if ((rc = need(&t, path, "mid_x", &cx, err, errlen)) ||
        (rc = need(&t, path, "mid_y", &cy, err, errlen)) ||
        (rc = need(&t, path, "vx", &cvx, err, errlen)) ||
        (rc = need(&t, path, "vy", &cvy, err, errlen))) {
        skein_tool_tcsv_free(&t);
        return rc;
    }
    if (tm && (rc = table_timing(&t, path, -1, tm, err, errlen)) != 0) {
        skein_tool_tcsv_free(&t);
        return rc;
    }
    cz = skein_tool_tcsv_col(&t, "mid_z");
    cvz = skein_tool_tcsv_col(&t, "vz");
    ct = skein_tool_tcsv_col(&t, "track_id");
    if (t.nrow == 0) {
        snprintf(err, errlen, "%s: no links (header only)", path);
        skein_tool_tcsv_free(&t);
        return 2;
    }
    *vec = calloc((size_t)t.nrow, sizeof(skein_track_vec));
    for (i = 0; i < t.nrow; i++) {
        const double *r = t.v + i * t.ncol;
        skein_track_vec *v = &(*vec)[i];
        if (!isfinite(r[cx]) || !isfinite(r[cy]) || !isfinite(r[cvx]) || !isfinite(r[cvy])) {
            snprintf(err, errlen, "%s: data row %ld: bad midpoint or velocity", path, i + 1);
            free(*vec);
            *vec = NULL;
            skein_tool_tcsv_free(&t);
            return 2;
        }
        v->x = r[cx];
        v->y = r[cy];
        v->z = cz >= 0 && isfinite(r[cz]) ? r[cz] : 0.0;
        v->vx = r[cvx];
        v->vy = r[cvy];
        v->vz = cvz >= 0 && isfinite(r[cvz]) ? r[cvz] : 0.0;
        v->track = ct >= 0 && isfinite(r[ct]) ? (long)r[ct] : -1;
    }
    *n = t.nrow;
    if (has_z)
        *has_z = cz >= 0 && cvz >= 0;
    skein_tool_tcsv_free(&t);
    return 0;
}

int skein_tool_read_points(const char *path, double **x, double **y, double **z, long *n,
                           char *err, size_t errlen)
{
    skein_tool_tcsv t;
    int cx, cy, cz, rc;
    long i;
    *x = *y = NULL;
    if (z)
        *z = NULL;
    *n = 0;
    rc = skein_tool_tcsv_read(path, &t, err, errlen);
    if (rc)
        return rc;
    if ((rc = need(&t, path, "x|position_x", &cx, err, errlen)) ||
        (rc = need(&t, path, "y|position_y", &cy, err, errlen))) {
        skein_tool_tcsv_free(&t);
        return rc;
    }
    cz = skein_tool_tcsv_col(&t, "z|position_z");
    if (t.nrow == 0) {
        snprintf(err, errlen, "%s: no points (header only)", path);
        skein_tool_tcsv_free(&t);
        return 2;
    }
    *x = malloc((size_t)t.nrow * sizeof(double));
    *y = malloc((size_t)t.nrow * sizeof(double));
    if (z && cz >= 0)
        *z = malloc((size_t)t.nrow * sizeof(double));
    for (i = 0; i < t.nrow; i++) {
        const double *r = t.v + i * t.ncol;
        if (!isfinite(r[cx]) || !isfinite(r[cy])) {
            snprintf(err, errlen, "%s: data row %ld: bad point", path, i + 1);
            free(*x);
            free(*y);
            if (z && *z)
                free(*z);
            skein_tool_tcsv_free(&t);
            return 2;
        }
        (*x)[i] = r[cx];
        (*y)[i] = r[cy];
        if (z && *z)
            (*z)[i] = r[cz];
    }
    *n = t.nrow;
    skein_tool_tcsv_free(&t);
    return 0;
}

void skein_tool_write_meta(FILE *f, const char *meta)
{
    const char *p = meta;
    while (p && *p) {
        const char *e = strchr(p, '\n');
        int len = e ? (int)(e - p) : (int)strlen(p);
        fprintf(f, "# %.*s\n", len, p);
        p = e ? e + 1 : NULL;
    }
}

void skein_tool_write_spots(FILE *f, const skein_track_spot *s, long n,
                            const skein_tool_spot_cols *c, const char *meta)
{
    long i;
    skein_tool_write_meta(f, meta);
    fputs("LABEL,ID,TRACK_ID,QUALITY,POSITION_X,POSITION_Y,POSITION_Z,POSITION_T,FRAME,RADIUS,"
          "VISIBILITY,MEAN_INTENSITY_CH1\n", f);
    for (i = 0; i < n; i++) {
        fprintf(f, "ID%ld,%ld,", s[i].id, s[i].id);
        if (c->track && c->track[i] >= 0)
            fprintf(f, "%ld", c->track[i]);
        fprintf(f, ",%.9g,%.17g,%.17g,%.17g,%.9g,%d,%.9g,1,", s[i].quality, s[i].x, s[i].y, s[i].z,
                s[i].frame * c->dt, s[i].frame, c->radius);
        if (c->intensity)
            fprintf(f, "%.9g", c->intensity[i]);
        fputc('\n', f);
    }
}

void skein_tool_write_links(FILE *f, const skein_track_spot *s, const skein_track_link *l,
                            long nl, double dt, const char *meta)
{
    long k;
    skein_tool_write_meta(f, meta);
    fputs("source_id,target_id,cost,track_id,source_frame,target_frame,mid_x,mid_y,mid_z,vx,vy,vz\n", f);
    for (k = 0; k < nl; k++) {
        const skein_track_spot *a = &s[l[k].source], *b = &s[l[k].target];
        double t = (b->frame - a->frame) * dt;
        fprintf(f, "%ld,%ld,%.17g,%ld,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", a->id, b->id,
                l[k].cost, l[k].track, a->frame, b->frame, 0.5 * (a->x + b->x), 0.5 * (a->y + b->y),
                0.5 * (a->z + b->z), (b->x - a->x) / t, (b->y - a->y) / t, (b->z - a->z) / t);
    }
}
