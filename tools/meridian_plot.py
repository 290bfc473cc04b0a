#!/usr/bin/env python3
"""Picture of the carpet's meridian output (standard library only).

    tools/meridian_plot.py MERIDIAN.csv [-o OUT.svg] [--title TEXT]

MERIDIAN.csv: frames/meridian_NNNNNN.csv of `skein run` with `[output] meridian = N`
(columns x, rho, fluid, psi; x fastest), or a copy in docs/data. The picture is the meridian
plane mirrored to -rho: psi of the azimuthally averaged flow in colour (blue-white-red),
contours of psi at +-1/5 .. 4/5 of its maximum (the streamlines of the meridional flow, grey),
the separatrix psi = 0 between cells (black), the cell centres (the extrema of psi, +) and the
solid (wall beyond, nucleus) in grey. In the lower half (rho < 0, azimuth pi) the same cells turn
the other way on the page.
"""
import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from svgplot import colorbar, colour_of, esc  # noqa: E402


def read_grid(path):
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    xs = sorted({float(r["x"]) for r in rows})
    rs = sorted({float(r["rho"]) for r in rows})
    nx, nr = len(xs), len(rs)
    if nx * nr != len(rows):
        raise SystemExit("meridian_plot.py: %s: not a full grid (%d x %d points, %d rows)" % (path, nx, nr, len(rows)))
    psi = [[0.0] * nx for _ in range(nr)]
    fluid = [[False] * nx for _ in range(nr)]
    for k, r in enumerate(rows):
        i, j = k % nx, k // nx
        psi[j][i] = float(r["psi"])
        fluid[j][i] = r["fluid"] == "1"
    return xs, rs, psi, fluid


def contour(xs, rs, psi, fluid, level):
    """Segments of psi = level by marching squares over squares whose corners are all fluid."""
    segs = []
    for j in range(len(rs) - 1):
        for i in range(len(xs) - 1):
            cs = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
            if not all(fluid[b][a] for a, b in cs):
                continue
            pts = []
            for e in range(4):
                (a0, b0), (a1, b1) = cs[e], cs[(e + 1) % 4]
                v0, v1 = psi[b0][a0] - level, psi[b1][a1] - level
                if (v0 < 0) != (v1 < 0):
                    t = v0 / (v0 - v1)
                    pts.append((xs[a0] + t * (xs[a1] - xs[a0]), rs[b0] + t * (rs[b1] - rs[b0])))
            for q in range(0, len(pts) - 1, 2):
                segs.append((pts[q], pts[q + 1]))
    return segs


def extrema(xs, rs, psi, fluid, frac=0.02):
    """Local extrema of psi among fluid points, |psi| above frac of the maximum."""
    pm = max(abs(psi[j][i]) for j in range(len(rs)) for i in range(len(xs)) if fluid[j][i]) or 1.0
    out = []
    for j in range(len(rs)):
        for i in range(len(xs)):
            v = psi[j][i]
            if not fluid[j][i] or abs(v) < frac * pm:
                continue
            nb = [psi[b][a] for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
                  if 0 <= a < len(xs) and 0 <= b < len(rs) and fluid[b][a]]
            if all(abs(v) >= abs(w) and v * w >= 0 for w in nb):
                out.append((xs[i], rs[j], v))
    return out, pm


def canvas(xs, rs, title):
    """The meridian plane's SVG frame: x in [-a, a] across, rho in [-b, b] up (b = rs[-1]),
    300 px per a; returns a, the scale S, left margin ML, height H, the maps X(x), Y(rho), the
    grid steps hx, hr and the SVG lines so far (header, background, title)."""
    a, b = max(abs(xs[0]), abs(xs[-1])), rs[-1]
    S = 300.0 / a
    ML, MT = 30, 50
    W, H = int(2 * a * S + 2 * ML), int(2 * b * S + MT + 90)
    X = lambda x: ML + (x + a) * S
    Y = lambda r: MT + (b - r) * S
    hx, hr = xs[1] - xs[0], rs[1] - rs[0]
    o = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%d" y="24" font-size="14">%s</text>' % (ML, esc(title))]
    return a, S, ML, H, X, Y, hx, hr, o


def read_paths(path):
    """tools/tracer_cells.py --paths: {tracer: (sign, [(s, rho), ...])}."""
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            k = int(r["tracer"])
            out.setdefault(k, (int(r["sign"]), []))[1].append((float(r["s"]), float(r["rho"])))
    return out


def meridian_svg(path, csv_path, title, axis_label="x: long axis", paths_csv=None,
                 section_csv=None):
    """paths_csv: tracer paths (tracer_cells.py --paths) drawn over the upper half;
    section_csv: their Poincare section (tracer_cells.py --section) as dots there."""
    xs, rs, psi, fluid = read_grid(csv_path)
    cells, pm = extrema(xs, rs, psi, fluid)
    a, S, ML, H, X, Y, hx, hr, o = canvas(xs, rs, title)
    for j, r in enumerate(rs):
        for i, x in enumerate(xs):
            col = colour_of(psi[j][i], pm, True) if fluid[j][i] else "#c8c8c8"
            for sgn in (1, -1):
                o.append('<rect x="%.1f" y="%.1f" width="%.2f" height="%.2f" fill="%s"/>' %
                         (X(x - hx / 2), Y(sgn * r + hr / 2), hx * S + 0.4, hr * S + 0.4, col))
    for k in (-4, -3, -2, -1, 1, 2, 3, 4):
        for (p, q) in contour(xs, rs, psi, fluid, 0.2 * k * pm):
            for sgn in (1, -1):
                o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#555" stroke-width="0.7"/>' %
                         (X(p[0]), Y(sgn * p[1]), X(q[0]), Y(sgn * q[1])))
    for (p, q) in contour(xs, rs, psi, fluid, 0.0):
        for sgn in (1, -1):
            o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="black" stroke-width="1.8"/>' %
                     (X(p[0]), Y(sgn * p[1]), X(q[0]), Y(sgn * q[1])))
    o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#888" stroke-dasharray="4 3"/>' % (X(-a), Y(0), X(a), Y(0)))
    if paths_csv:
        for k, (sg, pts) in sorted(read_paths(paths_csv).items()):
            d = "M" + " L".join("%.1f %.1f" % (X(p[0]), Y(p[1])) for p in pts)
            o.append('<path d="%s" fill="none" stroke="%s" stroke-width="0.8" stroke-opacity="0.8"/>' %
                     (d, "#006400" if sg > 0 else "#8b008b"))
            o.append('<circle cx="%.1f" cy="%.1f" r="2.5" fill="%s"/>' %
                     (X(pts[0][0]), Y(pts[0][1]), "#006400" if sg > 0 else "#8b008b"))
    if section_csv:
        for k, (sg, pts) in sorted(read_paths(section_csv).items()):
            for (p, q) in pts:
                o.append('<circle cx="%.1f" cy="%.1f" r="1.3" fill="%s"/>' %
                         (X(p), Y(q), "#006400" if sg > 0 else "#8b008b"))
    for (x, r, v) in cells:
        for sgn in (1, -1):
            o.append('<path d="M%.1f %.1fh10M%.1f %.1fv10" stroke="black" stroke-width="1.5"/>' %
                     (X(x) - 5, Y(sgn * r), X(x), Y(sgn * r) - 5))
        o.append('<text x="%.1f" y="%.1f" font-size="11">psi = %.3g</text>' % (X(x) + 7, Y(r) - 7, v))
    o += colorbar(ML, H - 40, 240, 12, pm, True, "psi (stream function of the axisymmetric flow)")
    o.append('<text x="%d" y="%d" font-size="11">%s (horizontal); %d cells; black: psi = 0</text>' %
             (ML + 270, H - 22, esc(axis_label), len(cells)))
    if paths_csv or section_csv:  # under the title, where the margin has room
        what = "tracer paths in (s, rho), dot = start" if paths_csv else \
            "Poincare section through the nucleus"
        o.append('<text x="%d" y="42" font-size="11">upper half: %s; green: tracers from psi '
                 '&gt; 0, purple: from psi &lt; 0</text>' % (ML, what))
    o.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(o) + "\n")
    return len(cells)


def read_sectors(path):
    """A meridian_sectors_NNNNNN.csv as a signed-rho grid: sector 0 (the half-plane through the
    nucleus centre) at rho >= 0, sector 1 (the opposite half-plane) at -rho."""
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    xs = sorted({float(r["x"]) for r in rows})
    rr = sorted({float(r["rho"]) for r in rows})
    rs = [-r for r in reversed(rr[1:])] + rr
    nx, nr = len(xs), len(rr)
    if 2 * nx * nr != len(rows):
        raise SystemExit("meridian_plot.py: %s: not two full sector grids" % path)
    g = {k: [[0.0] * nx for _ in rs] for k in ("psi", "u_x", "u_rho", "u_phi")}
    fluid = [[False] * nx for _ in rs]
    for k, r in enumerate(rows):
        sec, i, j = int(r["sector"]), k % nx, (k % (nx * nr)) // nx
        if sec == 1 and j == 0:
            continue  # the axis row belongs to sector 0
        jj = nr - 1 + j if sec == 0 else nr - 1 - j
        for key in g:
            g[key][jj][i] = float(r[key]) * (-1.0 if sec == 1 and key == "u_rho" else 1.0)
        fluid[jj][i] = r["fluid"] == "1"
    return xs, rs, g, fluid, float(rows[0]["phi"])


def sectors_svg(path, csv_path, title, nucleus=None):
    """The plane through the long axis and the nucleus centre: each half-plane's own psi
    (int_0^rho u_x r dr at that azimuth) in colour with its contours and the line psi = 0,
    arrows of the in-plane flow (u_x, u_rho), the solid in grey, the nucleus outlined
    (nucleus = (x, rho, radius) in the plane)."""
    xs, rs, g, fluid, phi0 = read_sectors(csv_path)
    psi = g["psi"]
    pm = max(abs(psi[j][i]) for j in range(len(rs)) for i in range(len(xs)) if fluid[j][i]) or 1.0
    a, S, ML, H, X, Y, hx, hr, o = canvas(xs, rs, title)
    for j, r in enumerate(rs):
        for i, x in enumerate(xs):
            col = colour_of(psi[j][i], pm, True) if fluid[j][i] else "#c8c8c8"
            o.append('<rect x="%.1f" y="%.1f" width="%.2f" height="%.2f" fill="%s"/>' %
                     (X(x - hx / 2), Y(r + hr / 2), hx * S + 0.4, hr * S + 0.4, col))
    for k in (-4, -3, -2, -1, 1, 2, 3, 4):
        for (p, q) in contour(xs, rs, psi, fluid, 0.2 * k * pm):
            o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#555" stroke-width="0.7"/>' %
                     (X(p[0]), Y(p[1]), X(q[0]), Y(q[1])))
    for (p, q) in contour(xs, rs, psi, fluid, 0.0):
        o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="black" stroke-width="1.8"/>' %
                 (X(p[0]), Y(p[1]), X(q[0]), Y(q[1])))
    um = max(math.hypot(g["u_x"][j][i], g["u_rho"][j][i]) for j in range(len(rs)) for i in range(len(xs))) or 1.0
    step = max(1, len(xs) // 20)
    for j in range(0, len(rs), step):
        for i in range(0, len(xs), step):
            if not fluid[j][i]:
                continue
            ux, ur = g["u_x"][j][i], g["u_rho"][j][i]
            L = 1.6 * step * hx * S / um
            x0, y0, dx, dy = X(xs[i]), Y(rs[j]), ux * L, -ur * L
            o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#222" stroke-width="0.9"/>' %
                     (x0, y0, x0 + dx, y0 + dy))
            o.append('<circle cx="%.1f" cy="%.1f" r="1.1" fill="#222"/>' % (x0 + dx, y0 + dy))
    o.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#888" stroke-dasharray="4 3"/>' % (X(-a), Y(0), X(a), Y(0)))
    if nucleus:
        o.append('<circle cx="%.1f" cy="%.1f" r="%.1f" fill="none" stroke="black" stroke-width="1.2"/>' %
                 (X(nucleus[0]), Y(nucleus[1]), nucleus[2] * S))
    o += colorbar(ML, H - 40, 240, 12, pm, True, "psi of each half-plane (int u_x rho drho)")
    o.append('<text x="%d" y="%d" font-size="11">top: azimuth %.0f deg (through the nucleus), bottom: %.0f deg; '
             'arrows: in-plane flow (max %.3g); black: psi = 0</text>' %
             (ML + 250, H - 22, math.degrees(phi0), math.degrees(phi0) + 180.0, um))
    o.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(o) + "\n")


def splay_svg(path, csv_path, title, near=None):
    """Map of a tools/carpet_splay.py NODES.csv over (azimuth about x, polar angle from +x):
    colour = angle between the run's polarity and the reference's (deg); the nodes within
    `near` of the nucleus surface outlined."""
    with open(csv_path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    vals = [float(r["angle_deg"]) for r in rows]
    vm = max(vals) or 1.0
    ML, MT, W0, H0 = 50, 50, 720, 360
    W, H = W0 + 2 * ML, H0 + MT + 90
    X = lambda az: ML + (az + 180.0) / 360.0 * W0
    Y = lambda pol: MT + pol / 180.0 * H0
    pols = sorted({round(float(r["polar_deg"]), 6) for r in rows})
    nring = len(pols)
    nper = len(rows) // max(1, nring)
    dw = W0 / max(1, nper)
    # each ring's band reaches half way to its neighbours (the rings are not equispaced in angle)
    edges = [0.0] + [0.5 * (pols[k] + pols[k + 1]) for k in range(nring - 1)] + [180.0]
    band = {p: (edges[k], edges[k + 1]) for k, p in enumerate(pols)}
    o = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%d" y="24" font-size="14">%s</text>' % (ML, esc(title))]
    for r, v in zip(rows, vals):
        lo, hi = band[round(float(r["polar_deg"]), 6)]
        x, y0, dh = X(float(r["azimuth_deg"])), Y(lo), Y(hi) - Y(lo)
        o.append('<rect x="%.1f" y="%.1f" width="%.2f" height="%.2f" fill="%s"/>' %
                 (x - dw / 2, y0, dw + 0.3, dh + 0.3, colour_of(v, vm, False)))
        if near is not None and float(r["d_nucleus"]) < near:
            o.append('<rect x="%.1f" y="%.1f" width="%.2f" height="%.2f" fill="none" stroke="black" '
                     'stroke-width="0.6"/>' % (x - dw / 2, y0, dw, dh))
    o.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="black"/>' % (ML, MT, W0, H0))
    for az in (-180, -90, 0, 90, 180):
        o.append('<text x="%.1f" y="%d" font-size="11" text-anchor="middle">%d</text>' % (X(az), MT + H0 + 14, az))
    for pol in (0, 90, 180):
        o.append('<text x="%d" y="%.1f" font-size="11" text-anchor="end">%d</text>' % (ML - 4, Y(pol) + 4, pol))
    o += colorbar(ML, H - 36, 240, 12, vm, False, "angle between P and the reference P (deg)")
    o.append('<text x="%d" y="%d" font-size="11">horizontal: azimuth about x, atan2(z, y) (deg); vertical: '
             'polar angle from +x (posterior, top; deg)%s</text>' %
             (ML + 260, H - 20, "; outlined: within %.3g of the nucleus" % near if near is not None else ""))
    o.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(o) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv")
    ap.add_argument("-o", "--output", default=None)
    ap.add_argument("--title", default="meridional stream function")
    a = ap.parse_args()
    out = a.output or os.path.splitext(a.csv)[0] + ".svg"
    n = meridian_svg(out, a.csv, a.title)
    print("meridian_plot: %s: %d cells" % (out, n))


if __name__ == "__main__":
    main()
