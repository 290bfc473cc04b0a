/* Minimal reader for the .vtp files of tools/vtk.c. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vtp_read.h"

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    long n;
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
        buf = (char *)malloc((size_t)n + 1);
        if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
            free(buf);
            buf = NULL;
        }
        if (buf) {
            buf[n] = 0;
            *len = (size_t)n;
        }
    }
    fclose(f);
    return buf;
}

static int attr(const char *tag, const char *end, const char *key, char *out, size_t outlen)
{
    size_t kl = strlen(key);
    const char *p = tag;
    while ((p = strstr(p, key)) && p < end) {
        if ((p == tag || p[-1] == ' ' || p[-1] == '\n') && p[kl] == '=' && p[kl + 1] == '"') {
            const char *q = p + kl + 2, *e = strchr(q, '"');
            size_t n;
            if (!e || e > end)
                return -1;
            n = (size_t)(e - q);
            if (n >= outlen)
                n = outlen - 1;
            memcpy(out, q, n);
            out[n] = 0;
            return 0;
        }
        p += kl;
    }
    return -1;
}

static int b64val(int c)
{
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}

/* decode base64 in [p, e) into out (capacity cap); returns bytes or -1 */
static long b64(const char *p, const char *e, unsigned char *out, size_t cap)
{
    unsigned int acc = 0;
    int bits = 0;
    size_t n = 0;
    for (; p < e; p++) {
        int v = b64val((unsigned char)*p);
        if (v < 0)
            continue; /* whitespace and '=' padding */
        acc = (acc << 6) | (unsigned)v;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            if (n >= cap)
                return -1;
            out[n++] = (unsigned char)((acc >> bits) & 0xff);
        }
    }
    return (long)n;
}

static int section_of(const char *start, const char *pos)
{
    static const char *tags[] = {"<PointData", "<CellData", "<Points", "<Lines", "<Polys", "<Verts", "<Strips"};
    const char *best = NULL;
    int which = 5, t;
    for (t = 0; t < 7; t++) {
        const char *p = start, *last = NULL;
        while ((p = strstr(p, tags[t])) && p < pos) {
            last = p;
            p++;
        }
        if (last && (!best || last > best)) {
            best = last;
            which = t;
        }
    }
    switch (which) {
    case 0: return 0;
    case 1: return 1;
    case 2: return 2;
    case 3: return 3; /* refined by name below */
    default: return 5;
    }
}

int skein_tool_vtp_read(const char *path, skein_tool_vtp *v, char *err, size_t errlen)
{
    size_t len = 0;
    char *txt = slurp(path, &len), val[64];
    const char *p, *piece;
    memset(v, 0, sizeof *v);
    if (!txt) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    piece = strstr(txt, "<Piece");
    if (!piece || !strstr(txt, "PolyData")) {
        snprintf(err, errlen, "%s: not a VTK PolyData file", path);
        free(txt);
        return 2;
    }
    {
        /* the layouts ParaView's "Save Data" defaults to; say so rather than "not a frame" */
        const char *head = strstr(txt, "<VTKFile"), *hend = head ? strchr(head, '>') : NULL;
        int compressed = hend && attr(head, hend, "compressor", val, sizeof val) == 0;
        int appended = strstr(txt, "<AppendedData") || strstr(txt, "format=\"appended\"");
        int uint32 = hend && attr(head, hend, "header_type", val, sizeof val) == 0 && strcmp(val, "UInt64") != 0;
        if (compressed || appended || uint32) {
            snprintf(err, errlen, "%s: VTK file saved with %s; skein reads the uncompressed ascii or inline "
                     "binary (UInt64 header) frames `skein run` writes: re-save with Data Mode Ascii or Binary, "
                     "no compression, or use the original frame", path,
                     compressed ? "compression" : appended ? "appended data" : "a 32-bit block header");
            free(txt);
            return 2;
        }
    }
    if (attr(piece, piece + 400, "NumberOfPoints", val, sizeof val) == 0)
        v->n_points = strtol(val, NULL, 10);
    if (attr(piece, piece + 400, "NumberOfLines", val, sizeof val) == 0)
        v->n_lines = strtol(val, NULL, 10);
    if (attr(piece, piece + 400, "NumberOfPolys", val, sizeof val) == 0)
        v->n_polys = strtol(val, NULL, 10);
    for (p = txt; (p = strstr(p, "<DataArray")) != NULL;) {
        const char *tend = strchr(p, '>'), *body, *bend;
        char type[32] = "", fmt[32] = "ascii", comps[16] = "1";
        skein_tool_vtp_array *a;
        int is_int;
        long cap;
        if (!tend || v->n_arrays == SKEIN_VTP_MAX_ARRAYS) {
            snprintf(err, errlen, "%s: malformed or too many DataArrays", path);
            goto bad;
        }
        a = &v->arr[v->n_arrays];
        if (attr(p, tend, "Name", a->name, sizeof a->name) != 0)
            a->name[0] = 0;
        attr(p, tend, "type", type, sizeof type);
        attr(p, tend, "format", fmt, sizeof fmt);
        attr(p, tend, "NumberOfComponents", comps, sizeof comps);
        a->components = (int)strtol(comps, NULL, 10);
        if (a->components < 1)
            a->components = 1;
        a->where = section_of(txt, p);
        if (a->where == 3 && !strcmp(a->name, "offsets"))
            a->where = 4;
        if (tend[-1] == '/') { /* empty element */
            p = tend;
            continue;
        }
        body = tend + 1;
        bend = strstr(body, "</DataArray>");
        if (!bend) {
            snprintf(err, errlen, "%s: DataArray '%s' not closed", path, a->name);
            goto bad;
        }
        is_int = !strncmp(type, "Int", 3) || !strncmp(type, "UInt", 4);
        cap = (long)(bend - body) + 16;
        a->data = (double *)malloc((size_t)cap * sizeof(double));
        if (!a->data) {
            snprintf(err, errlen, "%s: out of memory", path);
            goto bad;
        }
        if (!strcmp(fmt, "ascii")) {
            const char *q = body;
            char *e;
            long n = 0;
            for (;;) {
                double d = strtod(q, &e);
                if (e == q || e > bend)
                    break;
                a->data[n++] = d;
                q = e;
            }
            a->count = n;
        } else if (!strcmp(fmt, "binary")) {
            unsigned char *raw = (unsigned char *)malloc((size_t)(bend - body));
            long nb, k;
            uint64_t nbytes;
            if (!raw) {
                snprintf(err, errlen, "%s: out of memory", path);
                goto bad;
            }
            nb = b64(body, bend, raw, (size_t)(bend - body));
            if (nb < 8) {
                free(raw);
                snprintf(err, errlen, "%s: bad base64 in '%s'", path, a->name);
                goto bad;
            }
            memcpy(&nbytes, raw, 8);
            if ((long)nbytes > nb - 8 || nbytes % 8) {
                free(raw);
                snprintf(err, errlen, "%s: bad binary block size in '%s'", path, a->name);
                goto bad;
            }
            a->count = (long)(nbytes / 8);
            for (k = 0; k < a->count; k++) {
                if (is_int) {
                    int64_t iv;
                    memcpy(&iv, raw + 8 + 8 * k, 8);
                    a->data[k] = (double)iv;
                } else
                    memcpy(&a->data[k], raw + 8 + 8 * k, 8);
            }
            free(raw);
        } else {
            snprintf(err, errlen, "%s: unsupported format '%s'", path, fmt);
            goto bad;
        }
        v->n_arrays++;
        p = bend;
    }
    free(txt);
    return 0;
bad:
    free(txt);
    if (v->n_arrays < SKEIN_VTP_MAX_ARRAYS) {
        free(v->arr[v->n_arrays].data);
        v->arr[v->n_arrays].data = NULL;
    }
    skein_tool_vtp_free(v);
    return 2;
}

const double *skein_tool_vtp_get(const skein_tool_vtp *v, const char *name, int where, int *components,
                                 long *count)
{
    int i;
    for (i = 0; i < v->n_arrays; i++)
        if (v->arr[i].where == where && !strcmp(v->arr[i].name, name)) {
            if (components)
                *components = v->arr[i].components;
            if (count)
                *count = v->arr[i].count;
            return v->arr[i].data;
        }
    return NULL;
}

void skein_tool_vtp_free(skein_tool_vtp *v)
{
    int i;
    for (i = 0; i < v->n_arrays; i++) {
        free(v->arr[i].data);
        v->arr[i].data = NULL;
    }
    v->n_arrays = 0;
}
