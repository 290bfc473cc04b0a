#!/usr/bin/env python3
"""Small SVG plotting helpers shared by skein's Python tools (standard library only).

line_plot: curves with markers, error bars and a legend sized to its longest entry (the
legend sits right of the axes and the canvas widens to hold it, so nothing is cut off).
colorbar, scale_bar, azimuth_key: pieces that the picture scripts (render_fibers.py,
carpet_plot.py) place next to a drawing. Every axis label should carry its unit; the
functions take the label text as given.
As a script: svgplot.py FILE.csv XCOL YCOL[,YCOL...] -o OUT.svg plots columns of any CSV
(series.csv, docs/data/*.csv) against one another.
"""
import colorsys
import math
import os

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"]
MARKS = ["circle", "square", "triangle", "diamond"]


def _nice(r, n):
    raw = r / n
    mag = 10 ** math.floor(math.log10(raw))
    f = raw / mag
    return (1 if f < 1.5 else 2 if f < 3 else 5 if f < 7 else 10) * mag


def _marker(kind, x, y, c, r=4.0):
    edge = 'stroke="white" stroke-width="1"'
    if kind == "square":
        return '<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="%s" %s/>' % (x - r, y - r, 2 * r, 2 * r, c, edge)
    if kind == "triangle":
        return '<polygon points="%.1f,%.1f %.1f,%.1f %.1f,%.1f" fill="%s" %s/>' % (x, y - r * 1.2, x - r, y + r * 0.8, x + r, y + r * 0.8, c, edge)
    if kind == "diamond":
        return '<polygon points="%.1f,%.1f %.1f,%.1f %.1f,%.1f %.1f,%.1f" fill="%s" %s/>' % (x, y - r, x + r, y, x, y + r, x - r, y, c, edge)
    return '<circle cx="%.1f" cy="%.1f" r="%.1f" fill="%s" %s/>' % (x, y, r, c, edge)


def _err(e):
    """(below, above) of an error given as a half-width or a pair."""
    if isinstance(e, (tuple, list)):
        return float(e[0]), float(e[1])
    return float(e), float(e)


def esc(s):
    return str(s).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def line_plot(path, title, xlabel, ylabel, curves, markers=False, logy=False, note=None):
    """curves = [(name, xs, ys, errs or None)]; errs are +- half-widths (standard errors) or
    (below, above) pairs for asymmetric intervals.
    markers: points only (no joining line); curves with errors always get markers."""
    W0, H, ML, MT, MB = 620, 440, 84, 44, 58
    longest = max([len(str(c[0])) for c in curves] + [4])
    MR = 40 + int(6.8 * longest)
    W = W0 + MR
    tf = (lambda v: math.log10(v)) if logy else (lambda v: v)
    ok = lambda x, y: math.isfinite(x) and math.isfinite(y) and (not logy or y > 0)
    pts = [(x, tf(y)) for _, xs, ys, _ in curves for x, y in zip(xs, ys) if ok(x, y)]
    if not pts:
        raise ValueError("%s: no finite points to plot" % path)
    x0, x1 = min(p[0] for p in pts), max(p[0] for p in pts)
    y0, y1 = min(p[1] for p in pts), max(p[1] for p in pts)
    for _, xs, ys, es in curves:
        for y, e in zip(ys, es or []):
            lo, hi = _err(e)
            if math.isfinite(y) and math.isfinite(lo) and math.isfinite(hi) and not logy:
                y0, y1 = min(y0, y - lo), max(y1, y + hi)
    if x1 == x0:
        x0, x1 = x0 - 0.5, x1 + 0.5
    if y1 == y0:
        y0, y1 = y0 - 0.5, y1 + 0.5
    xp, yp = 0.04 * (x1 - x0), 0.06 * (y1 - y0)
    x0, x1, y0, y1 = x0 - xp, x1 + xp, y0 - yp, y1 + yp
    px = lambda x: ML + (x - x0) / (x1 - x0) * (W0 - ML)
    py = lambda y: H - MB - (y - y0) / (y1 - y0) * (H - MT - MB)
    o = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%g" y="24" font-size="15" text-anchor="middle">%s</text>' % (W / 2, esc(title)),
         '<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="black"/>' % (ML, MT, W0 - ML, H - MT - MB)]
    st = _nice(x1 - x0, 6)
    v = math.ceil(x0 / st) * st
    while v <= x1 + 1e-9 * st:
        o.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#e4e4e4"/><text x="%.1f" y="%d" text-anchor="middle">%g</text>'
                 % (px(v), MT, px(v), H - MB, px(v), H - MB + 16, round(v, 10)))
        v += st
    st = _nice(y1 - y0, 5) if not logy else 1.0
    v = math.ceil(y0 / st) * st
    while v <= y1 + 1e-9 * st:
        lab = ("1e%d" % round(v)) if logy else ("%.4g" % round(v, 10))
        o.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#e4e4e4"/><text x="%d" y="%.1f" text-anchor="end">%s</text>'
                 % (ML, py(v), W0, py(v), ML - 6, py(v) + 4, lab))
        v += st
    o.append('<text x="%g" y="%d" text-anchor="middle">%s</text>' % ((ML + W0) / 2, H - 16, esc(xlabel)))
    o.append('<text transform="translate(20,%g) rotate(-90)" text-anchor="middle">%s</text>' % ((MT + H - MB) / 2, esc(ylabel)))
    top = []
    for i, (name, xs, ys, es) in enumerate(curves):
        c, mk = COLOURS[i % len(COLOURS)], MARKS[i % len(MARKS)]
        good = [(px(x), py(tf(y))) for x, y in zip(xs, ys) if ok(x, y)]
        if not markers and len(good) > 1:
            o.append('<polyline fill="none" stroke="%s" stroke-width="1.6" points="%s"/>' % (c, " ".join("%.1f,%.1f" % p for p in good)))
        if markers or es:
            for j, (x, y) in enumerate(zip(xs, ys)):
                if not ok(x, y):
                    continue
                lo, hi = _err(es[j]) if es and j < len(es) else (math.nan, math.nan)
                if math.isfinite(lo) and math.isfinite(hi) and lo + hi > 0 and not logy:
                    a, b, X = py(y - lo), py(y + hi), px(x)
                    o.append('<path d="M%.1f %.1fV%.1fM%.1f %.1fh8M%.1f %.1fh8" stroke="%s" stroke-width="1.3" fill="none"/>'
                             % (X, a, b, X - 4, a, X - 4, b, c))
                top.append(_marker(mk, px(x), py(tf(y)), c))
        ly = MT + 12 + 20 * i
        o.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="%s"/>'
                 % (W0 + 12, ly, W0 + 30, ly, c, "0" if markers else "2"))
        if markers or es:
            o.append(_marker(mk, W0 + 21, ly, c))
        o.append('<text x="%d" y="%d">%s</text>' % (W0 + 36, ly + 4, esc(name)))
    o += top  # markers last: no line hides them
    if note:
        o.append('<text x="%d" y="%d" font-size="10" fill="#555">%s</text>' % (ML, H - 2, esc(note)))
    o.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(o) + "\n")


def colour_of(v, vmax, diverging):
    """blue-white-red for signed values (diverging), blue-to-red through green for magnitudes."""
    t = 0.0 if vmax <= 0 else max(-1.0, min(1.0, v / vmax))
    if diverging:
        if t >= 0:
            r, g, b = 255, int(255 * (1 - t)), int(255 * (1 - t))
        else:
            r, g, b = int(255 * (1 + t)), int(255 * (1 + t)), 255
    else:
        t = abs(t)
        r, g, b = int(255 * t), int(80 + 100 * (1 - t)), int(255 * (1 - t))
    return "#%02x%02x%02x" % (r, g, b)


def colorbar(x, y, w, h, vmax, diverging, label, n=24):
    """A horizontal colour bar at (x, y) of size w x h for colour_of(., vmax, diverging)."""
    lo = -vmax if diverging else 0.0
    o = []
    for k in range(n):
        v = lo + (vmax - lo) * (k + 0.5) / n
        o.append('<rect x="%.1f" y="%.1f" width="%.2f" height="%.1f" fill="%s"/>' % (x + w * k / n, y, w / n + 0.3, h, colour_of(v, vmax, diverging)))
    o.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="none" stroke="black" stroke-width="0.6"/>' % (x, y, w, h))
    o.append('<text x="%.1f" y="%.1f" font-size="11" text-anchor="start">%.3g</text>' % (x, y + h + 12, lo))
    o.append('<text x="%.1f" y="%.1f" font-size="11" text-anchor="end">%.3g</text>' % (x + w, y + h + 12, vmax))
    o.append('<text x="%.1f" y="%.1f" font-size="11" text-anchor="middle">%s</text>' % (x + w / 2, y - 4, esc(label)))
    return o


def scale_bar(x, y, px_per_unit, unit="um"):
    """A bar of a round length (1, 2 or 5 x 10^k units, about 80 px) at (x, y)."""
    L = _nice(80.0 / px_per_unit, 1)
    w = L * px_per_unit
    return ['<path d="M%.1f %.1fh%.1fM%.1f %.1fv-6M%.1f %.1fv-6" stroke="black" stroke-width="2" fill="none"/>' % (x, y, w, x, y, x + w, y),
            '<text x="%.1f" y="%.1f" font-size="11" text-anchor="middle">%g %s</text>' % (x + w / 2, y - 6, L, unit)]


def azimuth_rgb(angle):
    """The hue wheel render_fibers.py colours fibers by (angle in radians)."""
    r, g, b = colorsys.hsv_to_rgb((angle / (2 * math.pi)) % 1.0, 0.85, 0.85)
    return int(255 * r), int(255 * g), int(255 * b)


def azimuth_key(cx, cy, r, label):
    """A colour wheel: the direction of a polarity in the view plane and its colour."""
    o = []
    n = 36
    for k in range(n):
        a0, a1 = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
        col = "rgb(%d,%d,%d)" % azimuth_rgb(0.5 * (a0 + a1))
        o.append('<path d="M%.1f %.1fL%.1f %.1fA%.1f %.1f 0 0 0 %.1f %.1fZ" fill="%s"/>'
                 % (cx, cy, cx + r * math.cos(a0), cy - r * math.sin(a0), r, r, cx + r * math.cos(a1), cy - r * math.sin(a1), col))
    o.append('<circle cx="%.1f" cy="%.1f" r="%.1f" fill="white"/>' % (cx, cy, 0.45 * r))
    for a, t in ((0, "0"), (90, "90"), (180, "180"), (270, "270")):
        q = math.radians(a)
        o.append('<text x="%.1f" y="%.1f" font-size="10" text-anchor="middle">%s</text>' % (cx + 1.3 * r * math.cos(q), cy - 1.3 * r * math.sin(q) + 4, t))
    o.append('<text x="%.1f" y="%.1f" font-size="11" text-anchor="middle">%s</text>' % (cx, cy + 1.3 * r + 16, esc(label)))
    return o


def main():
    import argparse
    import csv
    import sys
    ap = argparse.ArgumentParser(description="Plot CSV columns (e.g. a run's series.csv) to SVG.")
    ap.add_argument("csv")
    ap.add_argument("x")
    ap.add_argument("y", help="comma-separated column names")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--xlabel", default=None, help="with its unit, e.g. 't (s)'")
    ap.add_argument("--ylabel", default="")
    ap.add_argument("--logy", action="store_true")
    a = ap.parse_args()
    try:
        rows = list(csv.DictReader(open(a.csv)))
        xs = [float(r[a.x]) for r in rows]
        curves = [(c, xs, [float(r[c]) for r in rows], None) for c in a.y.split(",")]
        line_plot(a.output, os.path.basename(a.csv), a.xlabel or a.x, a.ylabel, curves, logy=a.logy)
    except (OSError, KeyError, ValueError) as e:
        sys.exit("svgplot.py: %s: %s" % (a.csv, e))


if __name__ == "__main__":
    main()
