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

int skein_tool_read_spots(const char *path, skein_track_spot **spots, long *n, int *has_z,
                          char *err, size_t errlen)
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
            (cz >= 0 && !isfinite(r[cz])) || r[cf] < 0 || r[cf] != floor(r[cf])) {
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
                            char *err, size_t errlen)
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

void skein_tool_write_spots(FILE *f, const skein_track_spot *s, long n)
{
    long i;
    fputs("id,frame,x,y,z,quality\n", f);
    for (i = 0; i < n; i++)
        fprintf(f, "%ld,%d,%.17g,%.17g,%.17g,%.9g\n", s[i].id, s[i].frame, s[i].x, s[i].y, s[i].z,
                s[i].quality);
}

void skein_tool_write_links(FILE *f, const skein_track_spot *s, const skein_track_link *l,
                            long nl, double dt)
{
    long k;
    fputs("source_id,target_id,cost,track_id,source_frame,target_frame,mid_x,mid_y,mid_z,vx,vy,vz\n", f);
    for (k = 0; k < nl; k++) {
        const skein_track_spot *a = &s[l[k].source], *b = &s[l[k].target];
        double t = (b->frame - a->frame) * dt;
        fprintf(f, "%ld,%ld,%.17g,%ld,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", a->id, b->id,
                l[k].cost, l[k].track, a->frame, b->frame, 0.5 * (a->x + b->x), 0.5 * (a->y + b->y),
                0.5 * (a->z + b->z), (b->x - a->x) / t, (b->y - a->y) / t, (b->z - a->z) / t);
    }
}

void skein_tool_write_trackmate_xml(FILE *f, const skein_track_spot *s, long n,
                                    const skein_track_link *l, long nl, double dt,
                                    const char *units, const char *image_name, int width,
                                    int height, int nslices, int nframes, const double cal[3],
                                    double radius, double threshold, int median,
                                    const skein_track_link_params *lp)
{
    long i, k, ntr = 0;
    int fr, maxf = 0;
    for (i = 0; i < n; i++)
        if (s[i].frame > maxf)
            maxf = s[i].frame;
    for (k = 0; k < nl; k++)
        if (l[k].track + 1 > ntr)
            ntr = l[k].track + 1;
    fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<TrackMate version=\"3.4.2\">\n", f);
    fprintf(f, "  <Model spatialunits=\"%s\" timeunits=\"sec\">\n", units);
    fputs("    <FeatureDeclarations>\n      <SpotFeatures>\n"
          "        <Feature feature=\"QUALITY\" name=\"Quality\" shortname=\"Quality\" dimension=\"QUALITY\" isint=\"false\" />\n"
          "        <Feature feature=\"POSITION_X\" name=\"X\" shortname=\"X\" dimension=\"POSITION\" isint=\"false\" />\n"
          "        <Feature feature=\"POSITION_Y\" name=\"Y\" shortname=\"Y\" dimension=\"POSITION\" isint=\"false\" />\n"
          "        <Feature feature=\"POSITION_Z\" name=\"Z\" shortname=\"Z\" dimension=\"POSITION\" isint=\"false\" />\n"
          "        <Feature feature=\"POSITION_T\" name=\"T\" shortname=\"T\" dimension=\"TIME\" isint=\"false\" />\n"
          "        <Feature feature=\"FRAME\" name=\"Frame\" shortname=\"Frame\" dimension=\"NONE\" isint=\"true\" />\n"
          "        <Feature feature=\"RADIUS\" name=\"Radius\" shortname=\"R\" dimension=\"LENGTH\" isint=\"false\" />\n"
          "        <Feature feature=\"VISIBILITY\" name=\"Visibility\" shortname=\"Visibility\" dimension=\"NONE\" isint=\"true\" />\n"
          "      </SpotFeatures>\n      <EdgeFeatures>\n"
          "        <Feature feature=\"SPOT_SOURCE_ID\" name=\"Source spot ID\" shortname=\"Source ID\" dimension=\"NONE\" isint=\"true\" />\n"
          "        <Feature feature=\"SPOT_TARGET_ID\" name=\"Target spot ID\" shortname=\"Target ID\" dimension=\"NONE\" isint=\"true\" />\n"
          "        <Feature feature=\"LINK_COST\" name=\"Link cost\" shortname=\"Cost\" dimension=\"NONE\" isint=\"false\" />\n"
          "      </EdgeFeatures>\n      <TrackFeatures>\n"
          "        <Feature feature=\"TRACK_INDEX\" name=\"Track index\" shortname=\"Index\" dimension=\"NONE\" isint=\"true\" />\n"
          "        <Feature feature=\"TRACK_ID\" name=\"Track ID\" shortname=\"ID\" dimension=\"NONE\" isint=\"true\" />\n"
          "      </TrackFeatures>\n    </FeatureDeclarations>\n", f);
    fprintf(f, "    <AllSpots nspots=\"%ld\">\n", n);
    for (fr = 0; fr <= maxf; fr++) {
        fprintf(f, "      <SpotsInFrame frame=\"%d\">\n", fr);
        for (i = 0; i < n; i++)
            if (s[i].frame == fr)
                fprintf(f, "        <Spot ID=\"%ld\" name=\"ID%ld\" QUALITY=\"%.9g\" POSITION_T=\"%.9g\" "
                           "POSITION_X=\"%.17g\" POSITION_Y=\"%.17g\" POSITION_Z=\"%.17g\" FRAME=\"%d\" "
                           "RADIUS=\"%.9g\" VISIBILITY=\"1\" />\n",
                        s[i].id, s[i].id, s[i].quality, fr * dt, s[i].x, s[i].y, s[i].z, fr, radius);
        fputs("      </SpotsInFrame>\n", f);
    }
    fputs("    </AllSpots>\n    <AllTracks>\n", f);
    for (k = 0; k < ntr; k++) {
        long j;
        fprintf(f, "      <Track name=\"Track_%ld\" TRACK_ID=\"%ld\" TRACK_INDEX=\"%ld\">\n", k, k, k);
        for (j = 0; j < nl; j++)
            if (l[j].track == k)
                fprintf(f, "        <Edge SPOT_SOURCE_ID=\"%ld\" SPOT_TARGET_ID=\"%ld\" LINK_COST=\"%.17g\" />\n",
                        s[l[j].source].id, s[l[j].target].id, l[j].cost);
        fputs("      </Track>\n", f);
    }
    fputs("    </AllTracks>\n    <FilteredTracks>\n", f);
    for (k = 0; k < ntr; k++)
        fprintf(f, "      <TrackID TRACK_ID=\"%ld\" />\n", k);
    fputs("    </FilteredTracks>\n  </Model>\n  <Settings>\n", f);
    fprintf(f, "    <ImageData filename=\"%s\" folder=\"\" width=\"%d\" height=\"%d\" nslices=\"%d\" "
               "nframes=\"%d\" pixelwidth=\"%.9g\" pixelheight=\"%.9g\" voxeldepth=\"%.9g\" "
               "timeinterval=\"%.9g\" />\n",
            image_name, width, height, nslices, nframes, cal[0], cal[1], cal[2], dt);
    fprintf(f, "    <BasicSettings xstart=\"0\" xend=\"%d\" ystart=\"0\" yend=\"%d\" zstart=\"0\" "
               "zend=\"%d\" tstart=\"0\" tend=\"%d\" />\n",
            width - 1, height - 1, nslices - 1, nframes - 1);
    fprintf(f, "    <DetectorSettings DETECTOR_NAME=\"DOG_DETECTOR\" TARGET_CHANNEL=\"1\" RADIUS=\"%.9g\" "
               "THRESHOLD=\"%.9g\" DO_MEDIAN_FILTERING=\"%s\" DO_SUBPIXEL_LOCALIZATION=\"true\" />\n",
            radius, threshold, median ? "true" : "false");
    fputs("    <InitialSpotFilter feature=\"QUALITY\" value=\"0.0\" isabove=\"true\" />\n"
          "    <SpotFilterCollection />\n", f);
    if (lp)
        fprintf(f, "    <TrackerSettings TRACKER_NAME=\"SPARSE_LAP_TRACKER\" CUTOFF_PERCENTILE=\"%.9g\" "
                   "ALTERNATIVE_LINKING_COST_FACTOR=\"%.9g\" BLOCKING_VALUE=\"Infinity\">\n"
                   "      <Linking LINKING_MAX_DISTANCE=\"%.9g\">\n        <FeaturePenalties />\n      </Linking>\n"
                   "      <GapClosing ALLOW_GAP_CLOSING=\"%s\" GAP_CLOSING_MAX_DISTANCE=\"%.9g\" MAX_FRAME_GAP=\"%d\">\n"
                   "        <FeaturePenalties />\n      </GapClosing>\n"
                   "      <TrackSplitting ALLOW_TRACK_SPLITTING=\"%s\" SPLITTING_MAX_DISTANCE=\"%.9g\">\n"
                   "        <FeaturePenalties />\n      </TrackSplitting>\n"
                   "      <TrackMerging ALLOW_TRACK_MERGING=\"%s\" MERGING_MAX_DISTANCE=\"%.9g\">\n"
                   "        <FeaturePenalties />\n      </TrackMerging>\n    </TrackerSettings>\n",
                lp->percentile, lp->alt_factor, lp->max_link, lp->gap_closing ? "true" : "false",
                lp->max_gap_distance, lp->max_gap_frames, lp->splitting ? "true" : "false",
                lp->splitting_distance, lp->merging ? "true" : "false", lp->merging_distance);
    fputs("    <TrackFilterCollection />\n  </Settings>\n</TrackMate>\n", f);
}

static int xml_attr(const char *tag, const char *end, const char *name, double *v)
{
    size_t k = strlen(name);
    const char *p = tag;
    while ((p = strstr(p, name)) != NULL && p < end) {
        if ((p == tag || p[-1] == ' ') && p[k] == '=' && p[k + 1] == '"') {
            *v = strtod(p + k + 2, NULL);
            return 1;
        }
        p += k;
    }
    return 0;
}

int skein_tool_read_trackmate_xml(const char *path, skein_track_spot **spots, long *n,
                                  long **esrc, long **edst, long *ne, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long len, ns = 0, nedge = 0, cs = 0, ce = 0;
    const char *p;
    *spots = NULL;
    *n = 0;
    if (esrc) {
        *esrc = *edst = NULL;
        *ne = 0;
    }
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return 2;
    }
    fseek(f, 0, SEEK_END);
    len = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)len + 1);
    if (!buf || fread(buf, 1, (size_t)len, f) != (size_t)len) {
        fclose(f);
        free(buf);
        snprintf(err, errlen, "%s: read error", path);
        return 2;
    }
    fclose(f);
    buf[len] = 0;
    if (!strstr(buf, "<TrackMate")) {
        free(buf);
        snprintf(err, errlen, "%s: not a TrackMate XML file", path);
        return 2;
    }
    for (p = buf; (p = strstr(p, "<Spot ")) != NULL; p++)
        cs++;
    for (p = buf; (p = strstr(p, "<Edge ")) != NULL; p++)
        ce++;
    *spots = calloc((size_t)(cs ? cs : 1), sizeof(skein_track_spot));
    if (esrc) {
        *esrc = calloc((size_t)(ce ? ce : 1), sizeof(long));
        *edst = calloc((size_t)(ce ? ce : 1), sizeof(long));
    }
    for (p = buf; (p = strstr(p, "<Spot ")) != NULL; p++) {
        const char *e = strchr(p, '>');
        double id, fr, x, y, z = 0, q = 0;
        if (!e || !xml_attr(p, e, "ID", &id) || !xml_attr(p, e, "FRAME", &fr) ||
            !xml_attr(p, e, "POSITION_X", &x) || !xml_attr(p, e, "POSITION_Y", &y)) {
            free(buf);
            snprintf(err, errlen, "%s: a <Spot> lacks ID, FRAME or POSITION_X/Y", path);
            return 2;
        }
        xml_attr(p, e, "POSITION_Z", &z);
        xml_attr(p, e, "QUALITY", &q);
        (*spots)[ns].id = (long)id;
        (*spots)[ns].frame = (int)fr;
        (*spots)[ns].x = x;
        (*spots)[ns].y = y;
        (*spots)[ns].z = z;
        (*spots)[ns].quality = q;
        ns++;
    }
    if (esrc)
        for (p = buf; (p = strstr(p, "<Edge ")) != NULL; p++) {
            const char *e = strchr(p, '>');
            double a, b;
            if (!e || !xml_attr(p, e, "SPOT_SOURCE_ID", &a) || !xml_attr(p, e, "SPOT_TARGET_ID", &b))
                continue;
            (*esrc)[nedge] = (long)a;
            (*edst)[nedge] = (long)b;
            nedge++;
        }
    free(buf);
    *n = ns;
    if (esrc)
        *ne = nedge;
    return 0;
}
