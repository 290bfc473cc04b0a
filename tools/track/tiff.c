/* TIFF stack reading and writing with libtiff (see tiff.h). */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>
#include <tiffio.h>
#include "tiff.h"
#include "skein_track_config.h"

/* libtiff reports through handlers; keep its last error text for our one-line message. */
static char tiff_msg[512];

static void tiff_err(const char *module, const char *fmt, va_list ap)
{
    (void)module;
    vsnprintf(tiff_msg, sizeof tiff_msg, fmt, ap);
}

static void tiff_quiet(const char *module, const char *fmt, va_list ap)
{
    (void)module;
    (void)fmt;
    (void)ap;
}

static void tiff_handlers(void)
{
    TIFFSetErrorHandler(tiff_err);
    TIFFSetWarningHandler(tiff_quiet);
    tiff_msg[0] = 0;
}

void skein_tool_stack_free(skein_tool_stack *st)
{
    if (!st)
        return;
    free(st->data);
    st->data = NULL;
}

float *skein_tool_stack_plane(const skein_tool_stack *st, int t, int z)
{
    return st->data + ((size_t)t * st->nz + z) * (size_t)st->nx * st->ny;
}

void skein_tool_stack_maxproj(const skein_tool_stack *st, int t, float *out)
{
    size_t n = (size_t)st->nx * st->ny, i;
    int z;
    memcpy(out, skein_tool_stack_plane(st, t, 0), n * sizeof(float));
    for (z = 1; z < st->nz; z++) {
        const float *p = skein_tool_stack_plane(st, t, z);
        for (i = 0; i < n; i++)
            if (p[i] > out[i])
                out[i] = p[i];
    }
}

static int desc_int(const char *d, const char *key, int def)
{
    const char *p = d;
    size_t k = strlen(key);
    while (p && *p) {
        if (!strncmp(p, key, k) && p[k] == '=')
            return atoi(p + k + 1);
        p = strchr(p, '\n');
        if (p)
            p++;
    }
    return def;
}

static double desc_dbl(const char *d, const char *key, double def)
{
    const char *p = d;
    size_t k = strlen(key);
    while (p && *p) {
        if (!strncmp(p, key, k) && p[k] == '=')
            return atof(p + k + 1);
        p = strchr(p, '\n');
        if (p)
            p++;
    }
    return def;
}

static void desc_str(const char *d, const char *key, char *out, size_t n)
{
    const char *p = d;
    size_t k = strlen(key);
    while (p && *p) {
        if (!strncmp(p, key, k) && p[k] == '=') {
            size_t i = 0;
            p += k + 1;
            while (*p && *p != '\n' && *p != '\r' && i + 1 < n)
                out[i++] = *p++;
            out[i] = 0;
            return;
        }
        p = strchr(p, '\n');
        if (p)
            p++;
    }
}

/* The page's layout, checked against what the reader and the detector support. 0 or 2. */
static int check_page(TIFF *tif, const char *path, int page, uint32_t *w, uint32_t *h,
                      uint16_t *bps, uint16_t *fmt, char *err, size_t errlen)
{
    uint16_t spp = 1;
    *w = *h = 0;
    *bps = 0;
    *fmt = SAMPLEFORMAT_UINT;
    TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, w);
    TIFFGetField(tif, TIFFTAG_IMAGELENGTH, h);
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, bps);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, fmt);
    if (spp != 1) {
        snprintf(err, errlen, "%s: page %d: unsupported sample format (%u samples per pixel; "
                 "grey images only)", path, page, (unsigned)spp);
        return 2;
    }
    if (!((*bps == 8 && *fmt == SAMPLEFORMAT_UINT) || (*bps == 16 && *fmt == SAMPLEFORMAT_UINT) ||
          (*bps == 16 && *fmt == SAMPLEFORMAT_INT) || (*bps == 32 && *fmt == SAMPLEFORMAT_UINT) ||
          (*bps == 32 && *fmt == SAMPLEFORMAT_IEEEFP))) {
        snprintf(err, errlen, "%s: page %d: unsupported sample format (%u bits, format %u; "
                 "supported: 8/16/32-bit unsigned, 16-bit signed, 32-bit float)",
                 path, page, (unsigned)*bps, (unsigned)*fmt);
        return 2;
    }
    if (TIFFIsTiled(tif)) {
        snprintf(err, errlen, "%s: page %d: unsupported layout (tiled TIFF)", path, page);
        return 2;
    }
    if (*w < 3 || *h < 3) {
        snprintf(err, errlen, "%s: page %d: image of %ux%u px is smaller than the 3x3 px the "
                 "DoG detector needs", path, page, (unsigned)*w, (unsigned)*h);
        return 2;
    }
    if (*w > SKEIN_TRACK_MAX_LINE || *h > SKEIN_TRACK_MAX_LINE ||
        (double)*w * *h > SKEIN_TRACK_MAX_VOXELS) {
        /* refuse before allocating: a huge declared size is a limit, not "out of memory" */
        snprintf(err, errlen, "%s: page %d: image of %ux%u px exceeds this build's limits "
                 "(SKEIN_TRACK_MAX_LINE = %ld px a side, SKEIN_TRACK_MAX_VOXELS = %ld per "
                 "frame; see skein info)", path, page, (unsigned)*w, (unsigned)*h,
                 (long)SKEIN_TRACK_MAX_LINE, (long)SKEIN_TRACK_MAX_VOXELS);
        return 2;
    }
    return 0;
}

/* The first page sets the stack's size, format and calibration. */
static void first_page(TIFF *tif, skein_tool_stack *st, uint32_t w, uint32_t h, uint16_t bps,
                       uint16_t fmt, char *desc_out, size_t desc_len)
{
    char *d = NULL;
    float xr = 0, yr = 0;
    st->nx = (int)w;
    st->ny = (int)h;
    st->bits = bps;
    st->sample_float = fmt == SAMPLEFORMAT_IEEEFP;
    st->big_endian = TIFFIsBigEndian(tif) ? 1 : 0;
    if (desc_out && TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &d) && d) {
        strncpy(desc_out, d, desc_len - 1);
        desc_out[desc_len - 1] = 0;
    }
    if (TIFFGetField(tif, TIFFTAG_XRESOLUTION, &xr) && xr > 0 &&
        TIFFGetField(tif, TIFFTAG_YRESOLUTION, &yr) && yr > 0) {
        st->cal[0] = 1.0 / xr;
        st->cal[1] = 1.0 / yr;
        st->has_cal = 1;
    }
}

/* The page's rows into plane (w x h floats); non-finite float pixels are refused. 0 or 2. */
static int read_rows(TIFF *tif, const char *path, int page, uint32_t w, uint32_t h, uint16_t bps,
                     uint16_t fmt, float *plane, char *err, size_t errlen)
{
    tdata_t line = _TIFFmalloc(TIFFScanlineSize(tif));
    uint32_t r, x;
    if (!line) {
        snprintf(err, errlen, "%s: page %d: out of memory for a row", path, page);
        return 2;
    }
    for (r = 0; r < h; r++) {
        if (TIFFReadScanline(tif, line, r, 0) < 0) {
            snprintf(err, errlen, "%s: page %d: truncated or corrupt image data (row %u)%s%s",
                     path, page, (unsigned)r, tiff_msg[0] ? ": " : "", tiff_msg);
            _TIFFfree(line);
            return 2;
        }
        for (x = 0; x < w; x++) {
            float v;
            if (bps == 8)
                v = ((const uint8_t *)line)[x];
            else if (bps == 16 && fmt == SAMPLEFORMAT_INT)
                v = ((const int16_t *)line)[x];
            else if (bps == 16)
                v = ((const uint16_t *)line)[x];
            else if (fmt == SAMPLEFORMAT_IEEEFP)
                v = ((const float *)line)[x];
            else
                v = (float)((const uint32_t *)line)[x];
            if (!isfinite(v)) {
                snprintf(err, errlen, "%s: page %d: non-finite pixel value (%s) at x = %u, y = %u "
                         "(the detector needs finite values)", path, page, isnan(v) ? "NaN" : "Inf",
                         (unsigned)x, (unsigned)r);
                _TIFFfree(line);
                return 2;
            }
            plane[(size_t)r * w + x] = v;
        }
    }
    _TIFFfree(line);
    return 0;
}

/* Reads every page of one TIFF file. pages_out planes of nx*ny are appended to *buf
 * (grown). First file sets nx, ny and the format; later files must match. */
static int read_file(const char *path, skein_tool_stack *st, float **buf, size_t *nplanes,
                     size_t *cap, int first, char *desc_out, size_t desc_len, char *err,
                     size_t errlen)
{
    TIFF *tif;
    int page = 0, rc = 0;
    FILE *f;
    tiff_handlers();
    if (!(f = fopen(path, "rb"))) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return 2;
    }
    fclose(f);
    tif = TIFFOpen(path, "r");
    if (!tif) {
        snprintf(err, errlen, "%s: not a readable TIFF file%s%s", path, tiff_msg[0] ? ": " : "",
                 tiff_msg);
        return 2;
    }
    do {
        uint32_t w, h;
        uint16_t bps, fmt;
        if ((rc = check_page(tif, path, page, &w, &h, &bps, &fmt, err, errlen)) != 0)
            break;
        if (first && page == 0)
            first_page(tif, st, w, h, bps, fmt, desc_out, desc_len);
        else if ((int)w != st->nx || (int)h != st->ny) {
            snprintf(err, errlen, "%s: page %d: size %ux%u differs from the first plane %dx%d",
                     path, page, (unsigned)w, (unsigned)h, st->nx, st->ny);
            rc = 2;
            break;
        }
        if (*nplanes + 1 > *cap) {
            size_t nc = *cap ? 2 * *cap : 64;
            float *nb = realloc(*buf, nc * (size_t)w * h * sizeof(float));
            if (!nb) {
                snprintf(err, errlen, "%s: out of memory for %lu planes of %ux%u px", path,
                         (unsigned long)nc, (unsigned)w, (unsigned)h);
                rc = 2;
                break;
            }
            *buf = nb;
            *cap = nc;
        }
        if ((rc = read_rows(tif, path, page, w, h, bps, fmt, *buf + *nplanes * (size_t)w * h, err,
                            errlen)) != 0)
            break;
        (*nplanes)++;
        page++;
    } while (TIFFReadDirectory(tif));
    if (!rc && tiff_msg[0] && page == 0) {
        snprintf(err, errlen, "%s: %s", path, tiff_msg);
        rc = 2;
    }
    TIFFClose(tif);
    return rc;
}

static int cmpstr(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int has_tif_ext(const char *n)
{
    size_t l = strlen(n);
    return (l > 4 && (!strcasecmp(n + l - 4, ".tif"))) || (l > 5 && !strcasecmp(n + l - 5, ".tiff"));
}

/* The .tif/.tiff names of a folder, sorted, as "path/name" (malloc'd). 0 or 2. */
static int list_folder(const char *path, char ***names_out, size_t *nn_out, char *err, size_t errlen)
{
    DIR *d = opendir(path);
    struct dirent *e;
    char **names = NULL;
    size_t nn = 0, ncap = 0, i;
    int oom = 0;
    if (!d) {
        snprintf(err, errlen, "%s: cannot open directory: %s", path, strerror(errno));
        return 2;
    }
    while (!oom && (e = readdir(d)) != NULL) {
        char **nb;
        if (e->d_name[0] == '.' || !has_tif_ext(e->d_name))
            continue;
        if (nn + 1 > ncap) {
            ncap = ncap ? 2 * ncap : 64;
            if (!(nb = realloc(names, ncap * sizeof(char *)))) {
                oom = 1;
                break;
            }
            names = nb;
        }
        if (!(names[nn] = malloc(strlen(path) + strlen(e->d_name) + 2)))
            oom = 1;
        else
            sprintf(names[nn++], "%s/%s", path, e->d_name);
    }
    closedir(d);
    if (nn == 0 || oom) {
        snprintf(err, errlen, oom ? "%s: out of memory listing the directory"
                                  : "%s: directory holds no .tif/.tiff files", path);
        for (i = 0; i < nn; i++)
            free(names[i]);
        free(names);
        return 2;
    }
    qsort(names, nn, sizeof(char *), cmpstr);
    *names_out = names;
    *nn_out = nn;
    return 0;
}

/* A folder of TIFFs: one file per frame, each with the same number of planes (z). */
static int read_folder(const char *path, skein_tool_stack *st, float **buf, char *desc,
                       size_t desc_len, char *err, size_t errlen)
{
    char **names;
    size_t nn, i, np = 0, cap = 0;
    int nz = -1, rc;
    if ((rc = list_folder(path, &names, &nn, err, errlen)) != 0)
        return rc;
    snprintf(st->first_file, sizeof st->first_file, "%s", names[0] + strlen(path) + 1);
    for (i = 0; i < nn && !rc; i++) {
        size_t before = np;
        rc = read_file(names[i], st, buf, &np, &cap, i == 0, i == 0 ? desc : NULL, desc_len, err,
                       errlen);
        if (!rc && nz < 0)
            nz = (int)(np - before);
        else if (!rc && (int)(np - before) != nz) {
            snprintf(err, errlen, "%s: %d planes, the first file has %d", names[i],
                     (int)(np - before), nz);
            rc = 2;
        }
    }
    for (i = 0; i < nn; i++)
        free(names[i]);
    free(names);
    st->nt = (int)nn;
    st->nz = nz;
    st->channels = 1;
    return rc;
}

/* One file: an ImageJ hyperstack (XYCZT; one channel kept) or plain pages, one per frame. */
static int read_hyperstack(const char *path, int channel, skein_tool_stack *st, float **buf,
                           char *desc, size_t desc_len, char *err, size_t errlen)
{
    size_t np = 0, cap = 0;
    int images, ch, sl, fr, rc = read_file(path, st, buf, &np, &cap, 1, desc, desc_len, err, errlen);
    if (rc)
        return rc;
    images = desc_int(desc, "images", (int)np);
    ch = desc_int(desc, "channels", 1);
    sl = desc_int(desc, "slices", 1);
    fr = desc_int(desc, "frames", 0);
    if (!strstr(desc, "ImageJ=")) {
        ch = 1;
        sl = 1;
        fr = (int)np; /* a plain multi-page TIFF: one page per frame */
    } else if (fr == 0)
        fr = (int)np / (ch * sl > 0 ? ch * sl : 1);
    if (ch < 1 || sl < 1 || fr < 1 || (size_t)ch * sl * fr != np || images != (int)np) {
        snprintf(err, errlen, "%s: ImageJ metadata (images=%d channels=%d slices=%d frames=%d) "
                 "does not match the %lu pages (truncated file?)", path, images, ch, sl, fr,
                 (unsigned long)np);
        return 2;
    }
    if (channel < 0 || channel >= ch) {
        snprintf(err, errlen, "%s: channel %d requested, the file has %d", path, channel + 1, ch);
        return 2;
    }
    st->channels = ch;
    st->nz = sl;
    st->nt = fr;
    if (ch > 1) {
        /* keep one channel: page index = (t * slices + z) * channels + c */
        size_t plane = (size_t)st->nx * st->ny, k, t, z;
        for (t = 0; t < (size_t)fr; t++)
            for (z = 0; z < (size_t)sl; z++) {
                k = (t * sl + z) * ch + (size_t)channel;
                memmove(*buf + (t * sl + z) * plane, *buf + k * plane, plane * sizeof(float));
            }
    }
    return 0;
}

/* z step, frame interval and unit of the ImageJ description. */
static void apply_description(const char *desc, skein_tool_stack *st)
{
    double sp = desc_dbl(desc, "spacing", 0), fi = desc_dbl(desc, "finterval", 0);
    if (sp > 0)
        st->cal[2] = sp;
    if (fi > 0) {
        st->dt = fi;
        st->has_dt = 1;
    }
    desc_str(desc, "unit", st->unit, sizeof st->unit);
    if (!strcmp(st->unit, "\\u00B5m") || !strcmp(st->unit, "micron"))
        strcpy(st->unit, "um");
}

int skein_tool_stack_read(const char *path, int channel, skein_tool_stack *st, char *err,
                          size_t errlen)
{
    struct stat sb;
    float *buf = NULL;
    char desc[4096];
    int rc;
    memset(st, 0, sizeof *st);
    st->cal[0] = st->cal[1] = st->cal[2] = 1.0;
    strcpy(st->unit, "pixel");
    desc[0] = 0;
    if (stat(path, &sb) != 0) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return 2;
    }
    rc = S_ISDIR(sb.st_mode) ? read_folder(path, st, &buf, desc, sizeof desc, err, errlen)
                             : read_hyperstack(path, channel, st, &buf, desc, sizeof desc, err, errlen);
    if (rc) {
        free(buf);
        return rc;
    }
    if (desc[0])
        apply_description(desc, st);
    st->data = buf;
    return 0;
}

int skein_tool_tiff_write(const char *path, const float *data, int nx, int ny, int nz, int nt,
                          int bits, const double cal[3], double dt, const char *unit, char *err,
                          size_t errlen)
{
    char tmp[1300], desc[512];
    TIFF *tif;
    int t, z, y, x;
    void *line;
    tiff_handlers();
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    tif = TIFFOpen(tmp, "w");
    if (!tif) {
        snprintf(err, errlen, "%s: cannot write: %s", path, tiff_msg);
        return 1;
    }
    snprintf(desc, sizeof desc, "ImageJ=1.53t\nimages=%d\nslices=%d\nframes=%d\nhyperstack=true\n"
             "unit=%s\nspacing=%.9g\nfinterval=%.9g\nloop=false\n", nz * nt, nz, nt, unit,
             cal[2], dt);
    line = malloc((size_t)nx * 4);
    for (t = 0; t < nt; t++)
        for (z = 0; z < nz; z++) {
            const float *p = data + ((size_t)t * nz + z) * (size_t)nx * ny;
            TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, (uint32_t)nx);
            TIFFSetField(tif, TIFFTAG_IMAGELENGTH, (uint32_t)ny);
            TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, (uint16_t)bits);
            TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, (uint16_t)1);
            TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT,
                         (uint16_t)(bits == 32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT));
            TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, (uint16_t)PHOTOMETRIC_MINISBLACK);
            TIFFSetField(tif, TIFFTAG_PLANARCONFIG, (uint16_t)PLANARCONFIG_CONTIG);
            TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, (uint32_t)ny);
            TIFFSetField(tif, TIFFTAG_XRESOLUTION, (float)(1.0 / cal[0]));
            TIFFSetField(tif, TIFFTAG_YRESOLUTION, (float)(1.0 / cal[1]));
            TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, (uint16_t)RESUNIT_NONE);
            if (t == 0 && z == 0)
                TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, desc);
            TIFFSetField(tif, TIFFTAG_SUBFILETYPE, (uint32_t)0);
            for (y = 0; y < ny; y++) {
                for (x = 0; x < nx; x++) {
                    double v = p[(size_t)y * nx + x];
                    if (bits == 8) {
                        v = floor(v + 0.5);
                        ((uint8_t *)line)[x] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
                    } else if (bits == 16) {
                        v = floor(v + 0.5);
                        ((uint16_t *)line)[x] = (uint16_t)(v < 0 ? 0 : v > 65535 ? 65535 : v);
                    } else
                        ((float *)line)[x] = (float)v;
                }
                if (TIFFWriteScanline(tif, line, (uint32_t)y, 0) < 0) {
                    snprintf(err, errlen, "%s: write failed: %s", path, tiff_msg);
                    free(line);
                    TIFFClose(tif);
                    remove(tmp);
                    return 1;
                }
            }
            if (!TIFFWriteDirectory(tif)) {
                snprintf(err, errlen, "%s: write failed: %s", path, tiff_msg);
                free(line);
                TIFFClose(tif);
                remove(tmp);
                return 1;
            }
        }
    free(line);
    TIFFClose(tif);
    if (rename(tmp, path) != 0) {
        snprintf(err, errlen, "%s: cannot rename the temporary: %s", path, strerror(errno));
        remove(tmp);
        return 1;
    }
    return 0;
}
