/* PNG encoder (stored deflate blocks, CRC-32 and Adler-32 per the PNG and zlib specs, RFC
 * 2083/1950/1951) and SVG figures of tracks and the velocity field. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "track_plot.h"

static unsigned long crc_table[256];
static int crc_ready;

static unsigned long crc32_update(unsigned long c, const unsigned char *b, size_t n)
{
    size_t i;
    if (!crc_ready) {
        unsigned long k;
        for (k = 0; k < 256; k++) {
            unsigned long v = k;
            int j;
            for (j = 0; j < 8; j++)
                v = v & 1 ? 0xedb88320UL ^ (v >> 1) : v >> 1;
            crc_table[k] = v;
        }
        crc_ready = 1;
    }
    for (i = 0; i < n; i++)
        c = crc_table[(c ^ b[i]) & 0xff] ^ (c >> 8);
    return c;
}

static void be32(unsigned char *p, unsigned long v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

static unsigned char *chunk(unsigned char *p, const char *type, const unsigned char *data, size_t n)
{
    unsigned long c;
    be32(p, (unsigned long)n);
    memcpy(p + 4, type, 4);
    if (n)
        memcpy(p + 8, data, n);
    c = crc32_update(0xffffffffUL, p + 4, n + 4) ^ 0xffffffffUL;
    be32(p + 8 + n, c);
    return p + 12 + n;
}

size_t skein_tool_png_grey(const float *img, int nx, int ny, unsigned char **out)
{
    size_t raw_len = (size_t)(nx + 1) * ny, nblocks = raw_len / 65535 + 1, zlen, total, i;
    unsigned char *raw, *z, *buf, *p, hdr[13];
    float lo = img[0], hi = img[0];
    unsigned long a = 1, b = 0;
    int x, y;
    for (i = 0; i < (size_t)nx * ny; i++) {
        if (img[i] < lo) lo = img[i];
        if (img[i] > hi) hi = img[i];
    }
    raw = malloc(raw_len);
    zlen = 2 + raw_len + 5 * nblocks + 4;
    z = malloc(zlen);
    total = 8 + 25 + 12 + zlen + 12;
    buf = malloc(total);
    if (!raw || !z || !buf) {
        free(raw); free(z); free(buf);
        return 0;
    }
    for (y = 0; y < ny; y++) {
        raw[(size_t)y * (nx + 1)] = 0; /* filter: none */
        for (x = 0; x < nx; x++) {
            double v = hi > lo ? (img[(size_t)y * nx + x] - lo) / (hi - lo) * 255.0 : 0;
            raw[(size_t)y * (nx + 1) + 1 + x] = (unsigned char)(v + 0.5);
        }
    }
    p = z;
    *p++ = 0x78;
    *p++ = 0x01;
    for (i = 0; i < raw_len || i == 0; i += 65535) {
        size_t n = raw_len - i < 65535 ? raw_len - i : 65535;
        *p++ = (unsigned char)(i + n >= raw_len ? 1 : 0);
        *p++ = (unsigned char)(n & 0xff);
        *p++ = (unsigned char)(n >> 8);
        *p++ = (unsigned char)(~n & 0xff);
        *p++ = (unsigned char)((~n >> 8) & 0xff);
        memcpy(p, raw + i, n);
        p += n;
        if (raw_len == 0)
            break;
    }
    for (i = 0; i < raw_len; i++) {
        a = (a + raw[i]) % 65521;
        b = (b + a) % 65521;
    }
    be32(p, (b << 16) | a);
    p += 4;
    zlen = (size_t)(p - z);
    memcpy(buf, "\x89PNG\r\n\x1a\n", 8);
    be32(hdr, (unsigned long)nx);
    be32(hdr + 4, (unsigned long)ny);
    hdr[8] = 8;  /* bit depth */
    hdr[9] = 0;  /* grey */
    hdr[10] = 0;
    hdr[11] = 0;
    hdr[12] = 0;
    p = chunk(buf + 8, "IHDR", hdr, 13);
    p = chunk(p, "IDAT", z, zlen);
    p = chunk(p, "IEND", NULL, 0);
    free(raw);
    free(z);
    *out = buf;
    return (size_t)(p - buf);
}

int skein_tool_png_write(FILE *f, const float *img, int nx, int ny)
{
    unsigned char *b;
    size_t n = skein_tool_png_grey(img, nx, ny, &b);
    int rc;
    if (!n)
        return -1;
    rc = fwrite(b, 1, n, f) == n ? 0 : -1;
    free(b);
    return rc;
}

static void base64(FILE *f, const unsigned char *b, size_t n)
{
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t i;
    for (i = 0; i + 2 < n; i += 3) {
        unsigned long v = ((unsigned long)b[i] << 16) | ((unsigned long)b[i + 1] << 8) | b[i + 2];
        fputc(t[(v >> 18) & 63], f);
        fputc(t[(v >> 12) & 63], f);
        fputc(t[(v >> 6) & 63], f);
        fputc(t[v & 63], f);
    }
    if (n - i == 1) {
        unsigned long v = (unsigned long)b[i] << 16;
        fprintf(f, "%c%c==", t[(v >> 18) & 63], t[(v >> 12) & 63]);
    } else if (n - i == 2) {
        unsigned long v = ((unsigned long)b[i] << 16) | ((unsigned long)b[i + 1] << 8);
        fprintf(f, "%c%c%c=", t[(v >> 18) & 63], t[(v >> 12) & 63], t[(v >> 6) & 63]);
    }
}

static void svg_open(FILE *f, const float *img, int nx, int ny, const double cal[2], double w,
                     double h)
{
    double W = img ? nx * cal[0] : w, H = img ? ny * cal[1] : h;
    double scale = 800.0 / (W > H ? W : H);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
               "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.6g %.6g\">\n",
            W * scale, H * scale, W, H);
    fprintf(f, "<rect x=\"0\" y=\"0\" width=\"%.6g\" height=\"%.6g\" fill=\"black\"/>\n", W, H);
    if (img) {
        unsigned char *b;
        size_t n = skein_tool_png_grey(img, nx, ny, &b);
        if (n) {
            fprintf(f, "<image x=\"0\" y=\"0\" width=\"%.6g\" height=\"%.6g\" "
                       "preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" "
                       "xlink:href=\"data:image/png;base64,", W, H);
            base64(f, b, n);
            fputs("\"/>\n", f);
            free(b);
        }
    }
}

void skein_tool_svg_tracks(FILE *f, const float *img, int nx, int ny, const double cal[2],
                           const skein_track_spot *s, const skein_track_link *l, long nl)
{
    long k;
    double lw = (nx * cal[0]) / 400.0;
    svg_open(f, img, nx, ny, cal, 0, 0);
    /* pixel centres sit at (i + 0.5) cal in the picture; spot positions are i * cal */
    fprintf(f, "<g transform=\"translate(%.6g %.6g)\" fill=\"none\" stroke-width=\"%.4g\">\n",
            0.5 * cal[0], 0.5 * cal[1], lw);
    for (k = 0; k < nl; k++) {
        const skein_track_spot *a = &s[l[k].source], *b = &s[l[k].target];
        int hue = (int)((l[k].track * 137) % 360);
        fprintf(f, "<line x1=\"%.5g\" y1=\"%.5g\" x2=\"%.5g\" y2=\"%.5g\" stroke=\"hsl(%d,90%%,60%%)\"/>\n",
                a->x, a->y, b->x, b->y, hue);
    }
    fputs("</g>\n</svg>\n", f);
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

void skein_tool_svg_field(FILE *f, const float *img, int nx, int ny, const double cal[2],
                          double w, double h, const double *gx, const double *gy,
                          const double *gvx, const double *gvy, const long *cnt, long nn,
                          double spacing, const skein_track_frame *fr, double window)
{
    long k, m = 0;
    double *sp = malloc((size_t)(nn > 0 ? nn : 1) * sizeof(double)), med = 0, scale, lw;
    for (k = 0; k < nn; k++)
        if (cnt[k] > 0)
            sp[m++] = hypot(gvx[k], gvy[k]);
    if (m) {
        qsort(sp, (size_t)m, sizeof(double), cmpd);
        med = sp[m / 2];
    }
    free(sp);
    scale = med > 0 ? 0.8 * spacing / med : 1.0;
    svg_open(f, img, nx, ny, cal, w, h);
    lw = spacing / 12.0;
    fprintf(f, "<g transform=\"translate(%.6g %.6g)\">\n", img ? 0.5 * cal[0] : 0.0, img ? 0.5 * cal[1] : 0.0);
    if (fr) {
        int q;
        double ang = fr->ell.angle * 180.0 / 3.14159265358979323846;
        for (q = 0; q < 2; q++)
            fprintf(f, "<ellipse cx=\"%.6g\" cy=\"%.6g\" rx=\"%.6g\" ry=\"%.6g\" transform=\"rotate(%.6g %.6g %.6g)\" "
                       "fill=\"none\" stroke=\"%s\" stroke-width=\"%.4g\" %s/>\n",
                    fr->ell.cx, fr->ell.cy, fr->ell.a * (q ? window : 1.0), fr->ell.b * (q ? window : 1.0),
                    ang, fr->ell.cx, fr->ell.cy, q ? "orange" : "cyan", lw,
                    q ? "stroke-dasharray=\"4 3\"" : "");
        fprintf(f, "<circle cx=\"%.6g\" cy=\"%.6g\" r=\"%.4g\" fill=\"red\"/>\n",
                fr->ell.cx + fr->e1[0] * fr->ell.a, fr->ell.cy + fr->e1[1] * fr->ell.a, 3 * lw);
    }
    for (k = 0; k < nn; k++) {
        double x1, y1, x2, y2, ux, uy, L;
        if (cnt[k] <= 0)
            continue;
        x1 = gx[k];
        y1 = gy[k];
        x2 = x1 + scale * gvx[k];
        y2 = y1 + scale * gvy[k];
        L = hypot(x2 - x1, y2 - y1);
        if (L <= 0)
            continue;
        ux = (x2 - x1) / L;
        uy = (y2 - y1) / L;
        fprintf(f, "<path d=\"M%.5g %.5gL%.5g %.5gM%.5g %.5gL%.5g %.5gL%.5g %.5g\" stroke=\"yellow\" "
                   "fill=\"none\" stroke-width=\"%.4g\"/>\n",
                x1, y1, x2, y2, x2 - 0.3 * L * (ux - 0.5 * uy), y2 - 0.3 * L * (uy + 0.5 * ux), x2, y2,
                x2 - 0.3 * L * (ux + 0.5 * uy), y2 - 0.3 * L * (uy - 0.5 * ux), lw);
    }
    fputs("</g>\n</svg>\n", f);
}
