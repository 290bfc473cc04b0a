/* Tiny SVG line plots for `skein analyze` (energy, phi, |Omega| against time). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "plot_svg.h"
#include "fileio.h"

#define H 440.0
#define ML 80.0
#define PLOT_W 550.0 /* axes box plus left margin; the legend's margin is added to it */
#define MT 40.0
#define MB 55.0

static const char *colors[SKEIN_PLOT_MAX_SERIES] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                    "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

static double nice_step(double range, int target)
{
    double raw = range / target, mag = pow(10, floor(log10(raw))), f = raw / mag;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

static void xml_text(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        if (*s == '<') fputs("&lt;", f);
        else if (*s == '>') fputs("&gt;", f);
        else if (*s == '&') fputs("&amp;", f);
        else fputc(*s, f);
    }
}

/* right margin wide enough for the longest legend entry (about 6.8 px per character) */
static double legend_margin(const skein_tool_plot *p)
{
    size_t longest = 4;
    int i;
    for (i = 0; i < p->n_series; i++)
        if (p->s[i].name && strlen(p->s[i].name) > longest)
            longest = strlen(p->s[i].name);
    return 40.0 + 6.8 * (double)longest;
}

int skein_tool_plot_svg(const char *path, const skein_tool_plot *p, char *err, size_t errlen)
{
    skein_tool_afile af;
    FILE *f;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY, step, v;
    const double MR = legend_margin(p), W = PLOT_W + MR;
    int i, pass;
    size_t k;
    if (!(f = skein_tool_afile_open(&af, path))) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    for (i = 0; i < p->n_series; i++)
        for (k = 0; k < p->s[i].n; k++) {
            double xv = p->s[i].x[k], yv = p->s[i].y[k];
            if (!isfinite(xv) || !isfinite(yv) || (p->log_y && !(yv > 0)))
                continue;
            if (p->log_y)
                yv = log10(yv);
            if (xv < x0) x0 = xv;
            if (xv > x1) x1 = xv;
            if (yv < y0) y0 = yv;
            if (yv > y1) y1 = yv;
        }
    if (!(x1 >= x0)) { x0 = 0; x1 = 1; }
    if (!(y1 >= y0)) { y0 = 0; y1 = 1; }
    if (x1 == x0) { x0 -= 0.5; x1 += 0.5; }
    {
        double xpad = 0.03 * (x1 - x0); /* markers at the ends stay inside the box */
        x0 -= xpad;
        x1 += xpad;
    }
    if (y1 == y0) { double d = fabs(y0) > 0 ? 0.05 * fabs(y0) : 0.5; y0 -= d; y1 += d; }
    {
        double pad = 0.04 * (y1 - y0);
        y0 -= pad;
        y1 += pad;
    }
#define PX(xv) (ML + ((xv) - x0) / (x1 - x0) * (W - ML - MR))
#define PY(yv) (H - MB - ((yv) - y0) / (y1 - y0) * (H - MT - MB))
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
               "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" font-family=\"sans-serif\" font-size=\"12\">\n"
               "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n", W, H, W, H);
    fprintf(f, "<text x=\"%.1f\" y=\"22\" font-size=\"15\" text-anchor=\"middle\">", (ML + W - MR) / 2);
    xml_text(f, p->title);
    fputs("</text>\n", f);
    fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"black\"/>\n", ML, MT,
            W - ML - MR, H - MT - MB);
    step = nice_step(x1 - x0, 6);
    for (v = ceil(x0 / step) * step; v <= x1 + 1e-9 * step; v += step)
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
                   "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n",
                PX(v), MT, PX(v), H - MB, PX(v), H - MB + 16, fabs(v) < 1e-12 * step ? 0.0 : v);
    step = nice_step(y1 - y0, 5);
    for (v = ceil(y0 / step) * step; v <= y1 + 1e-9 * step; v += step) {
        double lab = fabs(v) < 1e-12 * step ? 0.0 : v;
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
                   "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%.4g</text>\n",
                ML, PY(v), W - MR, PY(v), ML - 6, PY(v) + 4, p->log_y ? pow(10, lab) : lab);
    }
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">", (ML + W - MR) / 2, H - 14);
    xml_text(f, p->xlabel);
    fprintf(f, "</text>\n<text transform=\"translate(18,%.1f) rotate(-90)\" text-anchor=\"middle\">", (MT + H - MB) / 2);
    xml_text(f, p->ylabel);
    fputs("</text>\n", f);
    /* pass 0: lines and legend; pass 1: markers, on top so no line hides them */
    for (pass = 0; pass < 2; pass++)
    for (i = 0; i < p->n_series; i++) {
        const skein_tool_plot_series *s = &p->s[i];
        int open = 0;
        if (pass == 1 && !s->markers)
            continue;
        for (k = 0; k < s->n; k++) {
            double xv = s->x[k], yv = s->y[k];
            int ok = isfinite(xv) && isfinite(yv) && (!p->log_y || yv > 0);
            if (ok && p->log_y)
                yv = log10(yv);
            if (s->markers) {
                if (ok && pass == 1)
                    fprintf(f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"3\" fill=\"%s\" stroke=\"white\" stroke-width=\"0.8\"/>\n",
                            PX(xv), PY(yv), colors[i]);
                continue;
            }
            if (ok && !open) {
                fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" stroke-width=\"1.6\" points=\"", colors[i]);
                open = 1;
            }
            if (ok)
                fprintf(f, "%.2f,%.2f ", PX(xv), PY(yv));
            else if (open) {
                fputs("\"/>\n", f);
                open = 0;
            }
        }
        if (open)
            fputs("\"/>\n", f);
        if (pass == 1)
            continue;
        if (s->markers)
            fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"%s\"/>", W - MR + 19, MT + 11.5 + 18 * i, colors[i]);
        else
            fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"3\" fill=\"%s\"/>", W - MR + 12, MT + 10 + 18 * i,
                    colors[i]);
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\">", W - MR + 30, MT + 14 + 18 * i);
        xml_text(f, s->name);
        fputs("</text>\n", f);
    }
#undef PX
#undef PY
    fputs("</svg>\n", f);
    if (ferror(f) || skein_tool_afile_commit(&af) != 0) {
        snprintf(err, errlen, "%s: write failed: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}
