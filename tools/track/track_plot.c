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

/* The largest 1, 2 or 5 x 10^k not above x (x > 0). */
static double nice_floor(double x)
{
    double p = pow(10.0, floor(log10(x))), m = x / p;
    return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

/* Figure frame: the W x H physical-unit picture inside margins for the axes and the title;
 * fs is the font size. Drawing is in picture coordinates (viewBox from -ml,-mt). */
typedef struct svg_frame {
    double W, H, ml, mt, mr, mb, fs, lw;
} svg_frame;

static void svg_open(FILE *f, svg_frame *fr, const float *img, int nx, int ny, const double cal[2],
                     double w, double h)
{
    double W = img ? nx * cal[0] : w, H = img ? ny * cal[1] : h, L = W > H ? W : H, scale;
    fr->W = W;
    fr->H = H;
    fr->fs = 0.03 * L;
    fr->lw = L / 500.0;
    fr->ml = 4.5 * fr->fs;
    fr->mb = 3.2 * fr->fs;
    fr->mt = 2.0 * fr->fs;
    fr->mr = 1.0 * fr->fs;
    scale = 900.0 / (W + fr->ml + fr->mr);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
               "width=\"%.0f\" height=\"%.0f\" viewBox=\"%.6g %.6g %.6g %.6g\" font-family=\"sans-serif\">\n",
            (W + fr->ml + fr->mr) * scale, (H + fr->mt + fr->mb) * scale, -fr->ml, -fr->mt,
            W + fr->ml + fr->mr, H + fr->mt + fr->mb);
    fprintf(f, "<rect x=\"%.6g\" y=\"%.6g\" width=\"%.6g\" height=\"%.6g\" fill=\"white\"/>\n", -fr->ml,
            -fr->mt, W + fr->ml + fr->mr, H + fr->mt + fr->mb);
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

/* Axes along the bottom and left edges, ticks every nice step, labelled "x (unit)"; off is
 * the offset of coordinate 0 in the picture (pixel centres sit half a pixel in); the title
 * above. */
static void svg_axes(FILE *f, const svg_frame *fr, const double off[2], const char *unit,
                     const char *title)
{
    double step[2], t;
    int ax;
    step[0] = nice_floor(fr->W / 5);
    step[1] = nice_floor(fr->H / 4);
    fprintf(f, "<g stroke=\"black\" stroke-width=\"%.4g\" fill=\"none\">\n"
               "<rect x=\"0\" y=\"0\" width=\"%.6g\" height=\"%.6g\"/>\n", fr->lw, fr->W, fr->H);
    for (ax = 0; ax < 2; ax++)
        for (t = ceil(-off[ax] / step[ax]) * step[ax]; t + off[ax] <= (ax ? fr->H : fr->W) + 1e-9;
             t += step[ax]) {
            double p = t + off[ax], tl = 0.4 * fr->fs;
            if (ax == 0)
                fprintf(f, "<line x1=\"%.6g\" y1=\"%.6g\" x2=\"%.6g\" y2=\"%.6g\"/>\n", p, fr->H, p,
                        fr->H + tl);
            else
                fprintf(f, "<line x1=\"%.6g\" y1=\"%.6g\" x2=\"%.6g\" y2=\"%.6g\"/>\n", -tl, p, 0.0, p);
        }
    fputs("</g>\n", f);
    fprintf(f, "<g font-size=\"%.4g\" fill=\"black\">\n", fr->fs);
    for (ax = 0; ax < 2; ax++)
        for (t = ceil(-off[ax] / step[ax]) * step[ax]; t + off[ax] <= (ax ? fr->H : fr->W) + 1e-9;
             t += step[ax]) {
            double p = t + off[ax], lab = fabs(t) < 1e-9 * step[ax] ? 0.0 : t; /* no "-0" */
            if (ax == 0)
                fprintf(f, "<text x=\"%.6g\" y=\"%.6g\" text-anchor=\"middle\">%g</text>\n", p,
                        fr->H + 1.4 * fr->fs, lab);
            else
                fprintf(f, "<text x=\"%.6g\" y=\"%.6g\" text-anchor=\"end\">%g</text>\n", -0.6 * fr->fs,
                        p + 0.35 * fr->fs, lab);
        }
    fprintf(f, "<text x=\"%.6g\" y=\"%.6g\" text-anchor=\"middle\">x (%s)</text>\n", 0.5 * fr->W,
            fr->H + 2.7 * fr->fs, unit);
    fprintf(f, "<text transform=\"translate(%.6g %.6g) rotate(-90)\" text-anchor=\"middle\">y (%s)</text>\n",
            -3.6 * fr->fs, 0.5 * fr->H, unit);
    fprintf(f, "<text x=\"%.6g\" y=\"%.6g\" text-anchor=\"middle\" font-size=\"%.4g\">%s</text>\n</g>\n",
            0.5 * fr->W, -0.6 * fr->fs, 1.1 * fr->fs, title);
}

/* A white scale bar of a round length in the lower right corner of the picture. */
static void svg_scale_bar(FILE *f, const svg_frame *fr, const char *unit)
{
    double L = nice_floor(fr->W / 5), x1 = fr->W - fr->fs, y = fr->H - fr->fs;
    fprintf(f, "<g fill=\"white\" stroke=\"none\"><rect x=\"%.6g\" y=\"%.6g\" width=\"%.6g\" "
               "height=\"%.6g\"/><text x=\"%.6g\" y=\"%.6g\" text-anchor=\"middle\" font-size=\"%.4g\">"
               "%g %s</text></g>\n",
            x1 - L, y, L, 0.3 * fr->fs, x1 - 0.5 * L, y - 0.4 * fr->fs, fr->fs, L, unit);
}

void skein_tool_svg_tracks(FILE *f, const float *img, int nx, int ny, const double cal[2],
                           const char *unit, const skein_track_spot *s, const skein_track_link *l,
                           long nl)
{
    long k, ntr = 0;
    svg_frame fr;
    double off[2];
    char title[160];
    svg_open(f, &fr, img, nx, ny, cal, 0, 0);
    /* pixel centres sit at (i + 0.5) cal in the picture; spot positions are i * cal */
    off[0] = 0.5 * cal[0];
    off[1] = 0.5 * cal[1];
    fprintf(f, "<g transform=\"translate(%.6g %.6g)\" fill=\"none\" stroke-width=\"%.4g\">\n",
            off[0], off[1], 1.5 * fr.lw);
    for (k = 0; k < nl; k++) {
        const skein_track_spot *a = &s[l[k].source], *b = &s[l[k].target];
        int hue = (int)((l[k].track * 137) % 360);
        if (l[k].track + 1 > ntr)
            ntr = l[k].track + 1;
        fprintf(f, "<line x1=\"%.5g\" y1=\"%.5g\" x2=\"%.5g\" y2=\"%.5g\" stroke=\"hsl(%d,90%%,60%%)\"/>\n",
                a->x, a->y, b->x, b->y, hue);
    }
    fputs("</g>\n", f);
    svg_scale_bar(f, &fr, unit);
    snprintf(title, sizeof title, "%ld tracks, %ld links (projection over z and time)", ntr, nl);
    svg_axes(f, &fr, off, unit, title);
    fputs("</svg>\n", f);
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* One arrow from (x1, y1) by (dx, dy). */
static void svg_arrow(FILE *f, double x1, double y1, double dx, double dy, const char *colour,
                      double lw)
{
    double x2 = x1 + dx, y2 = y1 + dy, L = hypot(dx, dy), ux, uy;
    if (!(L > 0))
        return;
    ux = dx / L;
    uy = dy / L;
    fprintf(f, "<path d=\"M%.5g %.5gL%.5g %.5gM%.5g %.5gL%.5g %.5gL%.5g %.5g\" stroke=\"%s\" "
               "fill=\"none\" stroke-width=\"%.4g\"/>\n",
            x1, y1, x2, y2, x2 - 0.3 * L * (ux - 0.5 * uy), y2 - 0.3 * L * (uy + 0.5 * ux), x2, y2,
            x2 - 0.3 * L * (ux + 0.5 * uy), y2 - 0.3 * L * (uy - 0.5 * ux), colour, lw);
}

/* Median speed of the nodes with tracers (0 if none). */
static double median_speed(const skein_tool_field_plot *p)
{
    long k, m = 0;
    double *sp = malloc((size_t)(p->nn > 0 ? p->nn : 1) * sizeof(double)), med = 0;
    if (!sp)
        return 0;
    for (k = 0; k < p->nn; k++)
        if (p->cnt[k] > 0 && isfinite(p->gvx[k]) && isfinite(p->gvy[k]))
            sp[m++] = hypot(p->gvx[k], p->gvy[k]);
    if (m) {
        qsort(sp, (size_t)m, sizeof(double), cmpd);
        med = sp[m / 2];
    }
    free(sp);
    return med;
}

static void svg_cell(FILE *f, const skein_track_frame *fr, double window, double lw)
{
    int q;
    double ang = fr->ell.angle * 180.0 / 3.14159265358979323846;
    for (q = 0; q < 2; q++)
        fprintf(f, "<ellipse cx=\"%.6g\" cy=\"%.6g\" rx=\"%.6g\" ry=\"%.6g\" transform=\"rotate(%.6g %.6g %.6g)\" "
                   "fill=\"none\" stroke=\"%s\" stroke-width=\"%.4g\" %s/>\n",
                fr->ell.cx, fr->ell.cy, fr->ell.a * (q ? window : 1.0), fr->ell.b * (q ? window : 1.0),
                ang, fr->ell.cx, fr->ell.cy, q ? "orange" : "cyan", lw, q ? "stroke-dasharray=\"4 3\"" : "");
    fprintf(f, "<circle cx=\"%.6g\" cy=\"%.6g\" r=\"%.4g\" fill=\"red\"/>\n",
            fr->ell.cx + fr->e1[0] * fr->ell.a, fr->ell.cy + fr->e1[1] * fr->ell.a, 3 * lw);
}

void skein_tool_svg_field(FILE *f, const skein_tool_field_plot *p)
{
    long k;
    svg_frame fr;
    double med = median_speed(p), scale, lw, off[2], key;
    char title[200];
    svg_open(f, &fr, p->img, p->nx, p->ny, p->cal, p->w, p->h);
    scale = med > 0 ? 0.8 * p->spacing / med : 1.0;
    lw = p->spacing / 12.0;
    off[0] = p->img ? 0.5 * p->cal[0] : 0.0;
    off[1] = p->img ? 0.5 * p->cal[1] : 0.0;
    fprintf(f, "<g transform=\"translate(%.6g %.6g)\">\n", off[0], off[1]);
    if (p->fr)
        svg_cell(f, p->fr, p->window, lw);
    for (k = 0; k < p->nn; k++)
        if (p->cnt[k] > 0 && isfinite(p->gvx[k]) && isfinite(p->gvy[k]))
            svg_arrow(f, p->gx[k], p->gy[k], scale * p->gvx[k], scale * p->gvy[k], "yellow", lw);
    fputs("</g>\n", f);
    svg_scale_bar(f, &fr, p->unit);
    if (med > 0) {
        /* arrow-length key: a round speed near the median, drawn to the same scale */
        double x0 = fr.fs, y0 = fr.H - 1.2 * fr.fs;
        key = nice_floor(med);
        svg_arrow(f, x0, y0, scale * key, 0, "yellow", lw);
        fprintf(f, "<text x=\"%.6g\" y=\"%.6g\" fill=\"white\" font-size=\"%.4g\">%g %s/s</text>\n", x0,
                y0 - 0.5 * fr.fs, fr.fs, key, p->unit);
    }
    if (isfinite(p->theta))
        snprintf(title, sizeof title, "flow angle theta = %.1f deg to the long axis, handedness %+d",
                 p->theta, p->handedness);
    else
        snprintf(title, sizeof title, "velocity field (theta undefined: %s)",
                 p->fr ? "no grid node with tracers" : "no cell boundary");
    svg_axes(f, &fr, off, p->unit, title);
    fputs("</svg>\n", f);
}
