/* TrackMate XML: the reader (expat, honouring VISIBILITY and FilteredTracks) and the writer
 * of tracks.xml (see trackmate_xml.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <expat.h>
#include "trackmate_xml.h"

/* ---- reader ----------------------------------------------------------------------------- */

typedef struct tm_edge {
    long src, dst, track;
} tm_edge;

typedef struct tm_parse {
    skein_track_spot *s;
    long ns, cs;
    tm_edge *e;
    long ne, ce;
    long *keep; /* TRACK_IDs listed in FilteredTracks */
    long nk, ck;
    long track;          /* TRACK_ID of the <Track> being read, -1 outside */
    int in_filtered, seen_model;
    skein_tool_tm_info info;
    char msg[200];       /* first problem, "" if none */
} tm_parse;

static const char *attr(const XML_Char **a, const char *name)
{
    for (; a && a[0]; a += 2)
        if (!strcmp(a[0], name))
            return a[1];
    return NULL;
}

static int attr_num(const XML_Char **a, const char *name, double *v)
{
    const char *s = attr(a, name);
    char *end;
    if (!s)
        return 0;
    *v = strtod(s, &end);
    return end != s && isfinite(*v);
}

/* Grows *buf (elements of size sz) to hold one more than *n; 0 or -1. */
static int grow(void **buf, long n, long *cap, size_t sz)
{
    void *nb;
    if (n < *cap)
        return 0;
    nb = realloc(*buf, (size_t)(*cap ? 2 * *cap : 256) * sz);
    if (!nb)
        return -1;
    *buf = nb;
    *cap = *cap ? 2 * *cap : 256;
    return 0;
}

static void on_spot(tm_parse *p, const XML_Char **a)
{
    double id, fr, x, y, z = 0, q = 0, vis = 1;
    skein_track_spot *s;
    if (!attr_num(a, "ID", &id) || !attr_num(a, "FRAME", &fr) || !attr_num(a, "POSITION_X", &x) ||
        !attr_num(a, "POSITION_Y", &y) || fr < 0 || fr != floor(fr)) {
        snprintf(p->msg, sizeof p->msg, "a <Spot> lacks a numeric ID, FRAME or POSITION_X/Y");
        return;
    }
    if (attr_num(a, "VISIBILITY", &vis) && vis == 0) {
        p->info.n_invisible++;
        return;
    }
    attr_num(a, "POSITION_Z", &z);
    attr_num(a, "QUALITY", &q);
    if (grow((void **)&p->s, p->ns, &p->cs, sizeof *p->s)) {
        snprintf(p->msg, sizeof p->msg, "out of memory for spots");
        return;
    }
    s = &p->s[p->ns++];
    s->id = (long)id;
    s->frame = (int)fr;
    s->x = x;
    s->y = y;
    s->z = z;
    s->quality = q;
}

static void on_image(tm_parse *p, const XML_Char **a)
{
    const char *fo = attr(a, "folder"), *fn = attr(a, "filename");
    attr_num(a, "timeinterval", &p->info.dt);
    attr_num(a, "pixelwidth", &p->info.cal[0]);
    attr_num(a, "pixelheight", &p->info.cal[1]);
    attr_num(a, "voxeldepth", &p->info.cal[2]);
    snprintf(p->info.image, sizeof p->info.image, "%s%s", fo ? fo : "", fn ? fn : "");
}

static void XMLCALL on_start(void *ud, const XML_Char *name, const XML_Char **a)
{
    tm_parse *p = ud;
    double v;
    if (p->msg[0])
        return;
    if (!strcmp(name, "Spot"))
        on_spot(p, a);
    else if (!strcmp(name, "Model")) {
        const char *u = attr(a, "spatialunits");
        p->seen_model = 1;
        snprintf(p->info.unit, sizeof p->info.unit, "%s", u ? u : "");
    } else if (!strcmp(name, "Track")) {
        p->info.n_tracks++;
        p->track = attr_num(a, "TRACK_ID", &v) ? (long)v : -2 - p->info.n_tracks;
    } else if (!strcmp(name, "Edge") && p->track != -1) {
        double s, t;
        if (!attr_num(a, "SPOT_SOURCE_ID", &s) || !attr_num(a, "SPOT_TARGET_ID", &t))
            return;
        if (grow((void **)&p->e, p->ne, &p->ce, sizeof *p->e)) {
            snprintf(p->msg, sizeof p->msg, "out of memory for edges");
            return;
        }
        p->e[p->ne].src = (long)s;
        p->e[p->ne].dst = (long)t;
        p->e[p->ne].track = p->track;
        p->ne++;
    } else if (!strcmp(name, "FilteredTracks")) {
        p->in_filtered = 1;
        p->info.has_filtered = 1;
    } else if (!strcmp(name, "TrackID") && p->in_filtered && attr_num(a, "TRACK_ID", &v)) {
        if (grow((void **)&p->keep, p->nk, &p->ck, sizeof *p->keep)) {
            snprintf(p->msg, sizeof p->msg, "out of memory for track ids");
            return;
        }
        p->keep[p->nk++] = (long)v;
    } else if (!strcmp(name, "ImageData"))
        on_image(p, a);
}

static void XMLCALL on_end(void *ud, const XML_Char *name)
{
    tm_parse *p = ud;
    if (!strcmp(name, "Track"))
        p->track = -1;
    else if (!strcmp(name, "FilteredTracks"))
        p->in_filtered = 0;
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return x < y ? -1 : x > y;
}

static int cmp_spot_id(const void *a, const void *b)
{
    long x = ((const skein_track_spot *)a)->id, y = ((const skein_track_spot *)b)->id;
    return x < y ? -1 : x > y;
}

static int has_id(const skein_track_spot *sorted, long n, long id)
{
    skein_track_spot key;
    key.id = id;
    return bsearch(&key, sorted, (size_t)n, sizeof key, cmp_spot_id) != NULL;
}

/* Streams the file through expat; 0 or 2 with the message. */
static int parse_file(const char *path, tm_parse *p, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    XML_Parser xp;
    char buf[65536];
    int done = 0, rc = 0;
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return 2;
    }
    xp = XML_ParserCreate(NULL);
    if (!xp) {
        fclose(f);
        snprintf(err, errlen, "%s: out of memory for the XML parser", path);
        return 2;
    }
    XML_SetUserData(xp, p);
    XML_SetElementHandler(xp, on_start, on_end);
    while (!done && !rc) {
        size_t got = fread(buf, 1, sizeof buf, f);
        done = got < sizeof buf;
        if (XML_Parse(xp, buf, (int)got, done) == XML_STATUS_ERROR) {
            snprintf(err, errlen, "%s:%lu: malformed XML: %s", path,
                     (unsigned long)XML_GetCurrentLineNumber(xp),
                     XML_ErrorString(XML_GetErrorCode(xp)));
            rc = 2;
        } else if (p->msg[0]) {
            snprintf(err, errlen, "%s:%lu: %s", path, (unsigned long)XML_GetCurrentLineNumber(xp),
                     p->msg);
            rc = 2;
        }
    }
    XML_ParserFree(xp);
    fclose(f);
    if (!rc && !p->seen_model) {
        snprintf(err, errlen, "%s: not a TrackMate XML file (no <Model> element)", path);
        rc = 2;
    }
    return rc;
}

/* Keeps the edges of listed tracks whose two spots are kept; counts the unlisted tracks. */
static long filter_edges(tm_parse *p)
{
    skein_track_spot *sorted = malloc((size_t)(p->ns ? p->ns : 1) * sizeof *sorted);
    long k, m = 0, prev = -1, dropped = 0;
    if (!sorted)
        return -1;
    memcpy(sorted, p->s, (size_t)p->ns * sizeof *sorted);
    qsort(sorted, (size_t)p->ns, sizeof *sorted, cmp_spot_id);
    qsort(p->keep, (size_t)p->nk, sizeof *p->keep, cmp_long);
    for (k = 0; k < p->ne; k++) {
        const tm_edge *e = &p->e[k];
        int listed = !p->info.has_filtered ||
                     bsearch(&e->track, p->keep, (size_t)p->nk, sizeof(long), cmp_long) != NULL;
        if (!listed && e->track != prev)
            dropped++;
        prev = e->track;
        if (listed && has_id(sorted, p->ns, e->src) && has_id(sorted, p->ns, e->dst))
            p->e[m++] = *e;
    }
    free(sorted);
    p->info.n_tracks_filtered = dropped;
    return m;
}

int skein_tool_read_trackmate_xml(const char *path, skein_track_spot **spots, long *n,
                                  long **esrc, long **edst, long *ne, skein_tool_tm_info *info,
                                  char *err, size_t errlen)
{
    tm_parse p;
    long k, m;
    int rc;
    memset(&p, 0, sizeof p);
    p.track = -1;
    *spots = NULL;
    *n = 0;
    if (esrc) {
        *esrc = *edst = NULL;
        *ne = 0;
    }
    rc = parse_file(path, &p, err, errlen);
    m = rc ? 0 : filter_edges(&p);
    if (!rc && m < 0) {
        snprintf(err, errlen, "%s: out of memory", path);
        rc = 2;
    }
    if (!rc && esrc) {
        *esrc = malloc((size_t)(m ? m : 1) * sizeof(long));
        *edst = malloc((size_t)(m ? m : 1) * sizeof(long));
        if (!*esrc || !*edst) {
            free(*esrc);
            free(*edst);
            *esrc = *edst = NULL;
            snprintf(err, errlen, "%s: out of memory", path);
            rc = 2;
        } else {
            for (k = 0; k < m; k++) {
                (*esrc)[k] = p.e[k].src;
                (*edst)[k] = p.e[k].dst;
            }
            *ne = m;
        }
    }
    free(p.e);
    free(p.keep);
    if (rc) {
        free(p.s);
        return rc;
    }
    *spots = p.s ? p.s : calloc(1, sizeof(skein_track_spot));
    *n = p.ns;
    if (info)
        *info = p.info;
    return 0;
}

/* ---- writer ----------------------------------------------------------------------------- */

void skein_tool_xml_escape(const char *s, char *out, size_t outlen)
{
    size_t o = 0;
    if (!outlen)
        return;
    for (; *s; s++) {
        const char *r = *s == '&' ? "&amp;" : *s == '<' ? "&lt;" : *s == '>' ? "&gt;"
                      : *s == '"' ? "&quot;" : *s == '\'' ? "&apos;" : NULL;
        size_t k = r ? strlen(r) : 1;
        if (o + k + 1 > outlen)
            break;
        if (r)
            memcpy(out + o, r, k);
        else
            out[o] = *s;
        o += k;
    }
    out[o] = 0;
}

void skein_tool_write_trackmate_xml(FILE *f, const skein_track_spot *s, long n,
                                    const skein_track_link *l, long nl,
                                    const skein_tool_tm_image *im,
                                    const skein_tool_tm_detector *det,
                                    const skein_track_link_params *lp)
{
    long i, k, ntr = 0;
    int fr, maxf = 0;
    char fname[1200], folder[1200], units[100];
    const double dt = im->dt;
    skein_tool_xml_escape(im->filename, fname, sizeof fname);
    skein_tool_xml_escape(im->folder, folder, sizeof folder);
    skein_tool_xml_escape(im->units, units, sizeof units);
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
                        s[i].id, s[i].id, s[i].quality, fr * dt, s[i].x, s[i].y, s[i].z, fr, det->radius);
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
    fprintf(f, "    <ImageData filename=\"%s\" folder=\"%s\" width=\"%d\" height=\"%d\" nslices=\"%d\" "
               "nframes=\"%d\" pixelwidth=\"%.9g\" pixelheight=\"%.9g\" voxeldepth=\"%.9g\" "
               "timeinterval=\"%.9g\" />\n",
            fname, folder, im->width, im->height, im->nslices, im->nframes, im->cal[0], im->cal[1],
            im->cal[2], dt);
    fprintf(f, "    <BasicSettings xstart=\"0\" xend=\"%d\" ystart=\"0\" yend=\"%d\" zstart=\"0\" "
               "zend=\"%d\" tstart=\"0\" tend=\"%d\" />\n",
            im->width - 1, im->height - 1, im->nslices - 1, im->nframes - 1);
    fprintf(f, "    <DetectorSettings DETECTOR_NAME=\"DOG_DETECTOR\" TARGET_CHANNEL=\"1\" RADIUS=\"%.9g\" "
               "THRESHOLD=\"%.9g\" DO_MEDIAN_FILTERING=\"%s\" DO_SUBPIXEL_LOCALIZATION=\"true\" />\n",
            det->radius, det->threshold, det->median ? "true" : "false");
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

