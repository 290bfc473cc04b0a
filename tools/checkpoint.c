#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "skein.h"
#include "checkpoint.h"
#include "fileio.h"

static const char magic[8] = {'S', 'K', 'E', 'I', 'N', 'C', 'K', 'P'};

uint32_t skein_tool_crc32(uint32_t crc, const void *data, size_t n)
{
    static uint32_t table[256];
    static int ready;
    const unsigned char *p = data;
    size_t i;
    if (!ready) {
        uint32_t k, c;
        int j;
        for (k = 0; k < 256; k++) {
            c = k;
            for (j = 0; j < 8; j++)
                c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            table[k] = c;
        }
        ready = 1;
    }
    crc = ~crc;
    for (i = 0; i < n; i++)
        crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

uint64_t skein_tool_fnv1a64(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    size_t i;
    if (h == 0)
        h = 1469598103934665603ULL;
    for (i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ULL;
    }
    return h;
}

static void put64(unsigned char *b, uint64_t v) { memcpy(b, &v, 8); }
static void put32(unsigned char *b, uint32_t v) { memcpy(b, &v, 4); }
static uint64_t get64(const unsigned char *b) { uint64_t v; memcpy(&v, b, 8); return v; }
static uint32_t get32(const unsigned char *b) { uint32_t v; memcpy(&v, b, 4); return v; }

static void build_sizes(uint64_t s[8])
{
    const skein_build_info_t *b = skein_build_info();
    s[0] = (uint64_t)b->max_fibers;
    s[1] = (uint64_t)b->fiber_nodes;
    s[2] = (uint64_t)b->max_wall_nodes;
    s[3] = (uint64_t)b->max_point_forces;
    s[4] = (uint64_t)b->gmres_restart;
    s[5] = (uint64_t)b->max_threads;
    s[6] = sizeof(double);
    s[7] = 0;
}

static void make_header(unsigned char *h, const skein_tool_ckpt_info *info,
                        const unsigned char *payload, size_t len)
{
    uint64_t s[8];
    int i;
    memset(h, 0, SKEIN_CKPT_HEADER_BYTES);
    memcpy(h, magic, 8);
    put32(h + 8, SKEIN_CKPT_VERSION);
    put32(h + 12, 0x01020304u);
    build_sizes(s);
    for (i = 0; i < 8; i++)
        put64(h + 16 + 8 * i, s[i]);
    strncpy((char *)h + 80, skein_build_info()->preset, 15);
    memcpy(h + 96, info->model, 15);
    strncpy((char *)h + 112, skein_build_info()->port, 15);
    strncpy((char *)h + 128, skein_build_info()->linalg, 15);
    put64(h + 144, info->config_hash);
    put64(h + 152, info->step);
    memcpy(h + 160, &info->t, 8);
    put64(h + 168, info->output_index);
    put64(h + 176, info->checkpoint_index);
    put64(h + 184, info->series_bytes);
    put32(h + 192, info->series_crc);
    put64(h + 200, (uint64_t)len);
    put32(h + 208, skein_tool_crc32(0, payload, len));
    put32(h + 212, skein_tool_crc32(0, h, 212));
}

int skein_tool_ckpt_write(const char *path, const skein_tool_ckpt_info *info,
                          const unsigned char *payload, size_t len, char *err, size_t errlen)
{
    unsigned char h[SKEIN_CKPT_HEADER_BYTES];
    skein_tool_afile af;
    FILE *f = skein_tool_afile_open(&af, path);
    if (!f) {
        snprintf(err, errlen, "%s: cannot write checkpoint: %s", path, strerror(errno));
        return -1;
    }
    make_header(h, info, payload, len);
    if (fwrite(h, 1, sizeof h, f) != sizeof h || (len && fwrite(payload, 1, len, f) != len)) {
        skein_tool_afile_abort(&af);
        snprintf(err, errlen, "%s: cannot write checkpoint: %s", path, strerror(errno));
        return -1;
    }
    if (skein_tool_afile_commit(&af) != 0) {
        snprintf(err, errlen, "%s: cannot write checkpoint: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

int skein_tool_ckpt_parse(const char *name, const unsigned char *buf, size_t n,
                          skein_tool_ckpt_info *info, const unsigned char **payload,
                          size_t *len, char *err, size_t errlen)
{
    uint64_t s[8], plen;
    int i;
    char preset[17];
    if (n < SKEIN_CKPT_HEADER_BYTES) {
        snprintf(err, errlen, "%s: truncated checkpoint (%lu bytes, header needs %d)", name,
                 (unsigned long)n, SKEIN_CKPT_HEADER_BYTES);
        return 2;
    }
    if (memcmp(buf, magic, 8) != 0) {
        snprintf(err, errlen, "%s: not a skein checkpoint (bad magic)", name);
        return 2;
    }
    if (get32(buf + 12) != 0x01020304u) {
        snprintf(err, errlen, "%s: checkpoint written on a machine of other byte order", name);
        return 2;
    }
    if (get32(buf + 8) != SKEIN_CKPT_VERSION) {
        snprintf(err, errlen, "%s: checkpoint format version %u, this build reads version %u", name,
                 (unsigned)get32(buf + 8), SKEIN_CKPT_VERSION);
        return 2;
    }
    if (get32(buf + 212) != skein_tool_crc32(0, buf, 212)) {
        snprintf(err, errlen, "%s: checkpoint header is corrupt (CRC mismatch)", name);
        return 2;
    }
    build_sizes(s);
    memcpy(preset, buf + 80, 16);
    preset[16] = 0;
    for (i = 0; i < 8; i++)
        if (get64(buf + 16 + 8 * i) != s[i]) {
            static const char *const names[8] = {"SKEIN_MAX_FIBERS", "SKEIN_FIBER_NODES", "SKEIN_MAX_WALL_NODES",
                                                 "SKEIN_MAX_POINT_FORCES", "SKEIN_GMRES_RESTART", "SKEIN_MAX_THREADS",
                                                 "sizeof(double)", "reserved"};
            snprintf(err, errlen, "%s: checkpoint from a build with other compile-time sizes (%s = %llu there, %llu here; preset '%s' there, '%s' here)",
                     name, names[i], (unsigned long long)get64(buf + 16 + 8 * i), (unsigned long long)s[i],
                     preset, skein_build_info()->preset);
            return 2;
        }
    plen = get64(buf + 200);
    if (plen != n - SKEIN_CKPT_HEADER_BYTES) {
        snprintf(err, errlen, "%s: checkpoint payload is %llu bytes, header says %llu (truncated or padded file)",
                 name, (unsigned long long)(n - SKEIN_CKPT_HEADER_BYTES), (unsigned long long)plen);
        return 2;
    }
    if (get32(buf + 208) != skein_tool_crc32(0, buf + SKEIN_CKPT_HEADER_BYTES, (size_t)plen)) {
        snprintf(err, errlen, "%s: checkpoint payload is corrupt (CRC mismatch)", name);
        return 2;
    }
    memset(info, 0, sizeof *info);
    memcpy(info->model, buf + 96, 15);
    memcpy(info->port, buf + 112, 15);
    memcpy(info->linalg, buf + 128, 15);
    info->config_hash = get64(buf + 144);
    info->step = get64(buf + 152);
    memcpy(&info->t, buf + 160, 8);
    info->output_index = get64(buf + 168);
    info->checkpoint_index = get64(buf + 176);
    info->series_bytes = get64(buf + 184);
    info->series_crc = get32(buf + 192);
    /* a valid CRC only says the header is as written; a writer bug or a crafted file could
     * still hold an impossible time or count (NaN, -1 as 2^64 - 1) */
    if (!isfinite(info->t) || info->t < 0) {
        snprintf(err, errlen, "%s: checkpoint time t = %g is not a finite time >= 0", name, info->t);
        return 2;
    }
    if (info->step > SKEIN_CKPT_MAX_COUNT || info->output_index > SKEIN_CKPT_MAX_COUNT ||
        info->checkpoint_index > SKEIN_CKPT_MAX_COUNT || info->series_bytes > SKEIN_CKPT_MAX_COUNT) {
        snprintf(err, errlen, "%s: checkpoint counts out of range (step %llu, output %llu, checkpoint %llu, "
                 "series %llu bytes; each must be below 2^53)", name, (unsigned long long)info->step,
                 (unsigned long long)info->output_index, (unsigned long long)info->checkpoint_index,
                 (unsigned long long)info->series_bytes);
        return 2;
    }
    *payload = buf + SKEIN_CKPT_HEADER_BYTES;
    *len = (size_t)plen;
    return 0;
}

int skein_tool_ckpt_read(const char *path, skein_tool_ckpt_info *info, unsigned char **payload,
                         size_t *len, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf;
    const unsigned char *p;
    long n;
    int rc;
    if (!f) {
        snprintf(err, errlen, "%s: cannot open checkpoint: %s", path, strerror(errno));
        return 2;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        snprintf(err, errlen, "%s: cannot read checkpoint", path);
        return 2;
    }
    buf = malloc((size_t)n + 1);
    if (!buf || fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        fclose(f);
        snprintf(err, errlen, "%s: cannot read checkpoint", path);
        return 2;
    }
    fclose(f);
    rc = skein_tool_ckpt_parse(path, buf, (size_t)n, info, &p, len, err, errlen);
    if (rc) {
        free(buf);
        return rc;
    }
    memmove(buf, p, *len);
    *payload = buf;
    return 0;
}
