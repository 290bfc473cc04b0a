#!/usr/bin/env python3
"""SVG pictures of an active-carpet run (python3 standard library only).

usage: carpet_plot.py RUN_DIR -o OUT.svg [--title TITLE]

Reads the last frames/flow_*.vtp and frames/carpet_*.vtp (ASCII VTK, the default
[output] vtk_binary = false) and run.ini, and draws three panels:
  1. the plane y = 0 (contains the long axis x): arrows = in-plane flow (u_x, u_z),
     colour = out-of-plane velocity u_y (the rotation about x: red +, blue -);
  2. the plane x = 0 (cross-section): arrows = in-plane flow (u_y, u_z), colour = speed;
  3. the wall polarity as a map over (azimuth about x, polar angle from +x): arrows = the
     tangential polarity, colour = tilt |P - (n.P) n| (defects are the pale spots).
Wall, forcing surface S and nucleus are outlined; lengths in um, speeds in um/s (the run's
units); each panel has its colour bar and a scale bar. Exit 2 with a message on bad input.
"""
import argparse
import glob
import math
import os
import re
import sys


def read_vtp(path):
    text = open(path).read()
    npts = int(re.search(r'NumberOfPoints="(\d+)"', text).group(1))
    arrays = {}
    for m in re.finditer(r'<DataArray[^>]*Name="([^"]+)"[^>]*NumberOfComponents="(\d+)"[^>]*>(.*?)</DataArray>',
                         text, re.S):
        name, nc, body = m.group(1), int(m.group(2)), m.group(3)
        vals = [float(v) for v in body.split()]
        arrays[name] = [vals[i * nc:(i + 1) * nc] for i in range(len(vals) // nc)]
    return npts, arrays


def read_ini(path):
    sec, out = None, {}
    for line in open(path):
        line = line.split(';')[0].split('#')[0].strip()
        if not line:
            continue
        if line.startswith('['):
            sec = line.strip('[]')
            continue
        if '=' in line:
            k, v = [s.strip() for s in line.split('=', 1)]
            out[(sec, k)] = v
    return out


def arrow(x0, y0, dx, dy, col, w=1.2):
    L = math.hypot(dx, dy)
    if L < 1e-9:
        return ''
    ux, uy = dx / L, dy / L
    hx, hy = x0 + dx, y0 + dy
    h = min(4.0, 0.4 * L)
    p1 = (hx - h * (ux - 0.5 * uy), hy - h * (uy + 0.5 * ux))
    p2 = (hx - h * (ux + 0.5 * uy), hy - h * (uy - 0.5 * ux))
    return ('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="%s" stroke-width="%.1f"/>'
            '<polygon points="%.1f,%.1f %.1f,%.1f %.1f,%.1f" fill="%s"/>'
            % (x0, y0, hx, hy, col, w, hx, hy, p1[0], p1[1], p2[0], p2[1], col))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('run_dir')
    ap.add_argument('-o', '--output', required=True, help='the SVG to write')
    ap.add_argument('--title', default=None)
    a = ap.parse_args()
    try:
        return draw(a.run_dir, a.output, a.title or os.path.basename(a.run_dir.rstrip('/')))
    except (OSError, KeyError, ValueError, IndexError, AttributeError) as e:
        sys.stderr.write('carpet_plot.py: %s: not a finished carpet run with ASCII frames (%s: %s)\n'
                         % (a.run_dir, type(e).__name__, e))
        return 2


def draw(run, out, title):
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), '..', '..', 'tools'))
    sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))  # installed: svgplot.py alongside
    import svgplot
    ini = read_ini(os.path.join(run, 'run.ini'))
    axes = [float(v) for v in ini[('periphery', 'axes')].split()] if ini.get(('periphery', 'shape')) != 'sphere' \
        else [float(ini[('periphery', 'radius')])] * 3
    off = float(ini.get(('periphery', 'offset'), '1'))
    axes = [a * off for a in axes]
    l = float(ini[('carpet', 'offset')])
    nuc = None
    if ('nucleus', 'radius') in ini:
        nuc = ([float(v) for v in ini[('nucleus', 'center')].split()], float(ini[('nucleus', 'radius')]))
    flows = sorted(glob.glob(os.path.join(run, 'frames', 'flow_*.vtp')))
    carpets = sorted(glob.glob(os.path.join(run, 'frames', 'carpet_*.vtp')))
    _, fl = read_vtp(flows[-1])
    _, cp = read_vtp(carpets[-1])
    text = open(flows[-1]).read()
    pts_body = re.search(r'<Points>\s*<DataArray[^>]*>(.*?)</DataArray>', text, re.S).group(1).split()
    pts = [[float(pts_body[3 * i + k]) for k in range(3)] for i in range(len(pts_body) // 3)]
    ctext = open(carpets[-1]).read()
    cb = re.search(r'<Points>\s*<DataArray[^>]*>(.*?)</DataArray>', ctext, re.S).group(1).split()
    wpts = [[float(cb[3 * i + k]) for k in range(3)] for i in range(len(cb) // 3)]
    vel, plane = fl['velocity'], [p[0] for p in fl['plane']]
    umax = max(math.sqrt(sum(c * c for c in v)) for v in vel) or 1.0

    W, H, S = 1280, 480, 110.0  # canvas, panel height, pixels per length unit (um)
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" '
           'font-size="13">' % (W, H), '<rect width="100%" height="100%" fill="white"/>',
           '<text x="10" y="18">%s: frame %s, max speed in the planes %.3g um/s</text>'
           % (title, re.search(r'_(\d+)\.vtp', flows[-1]).group(1), umax)]

    def outline(cx, cy, ra, rb):
        return ('<ellipse cx="%.1f" cy="%.1f" rx="%.1f" ry="%.1f" fill="none" stroke="black"/>'
                '<ellipse cx="%.1f" cy="%.1f" rx="%.1f" ry="%.1f" fill="none" stroke="gray" stroke-dasharray="4,3"/>'
                % (cx, cy, ra * S, rb * S, cx, cy, (ra - l) * S, (rb - l) * S))

    # panel 1: y = 0
    cx, cy = 30 + axes[0] * S, 40 + axes[2] * S + 20
    svg.append(outline(cx, cy, axes[0], axes[2]))
    svg.append('<text x="%.0f" y="%.0f">plane y = 0: arrows (u_x, u_z), colour u_y</text>' % (cx - 120, cy + axes[2] * S + 30))
    vmax = max([abs(v[1]) for v, p in zip(vel, plane) if p == 1] or [1.0])
    for q, v, p in zip(pts, vel, plane):
        if p != 1:
            continue
        svg.append('<circle cx="%.1f" cy="%.1f" r="3.2" fill="%s"/>' % (cx + q[0] * S, cy - q[2] * S, svgplot.colour_of(v[1], vmax, True)))
    for k, (q, v, p) in enumerate(zip(pts, vel, plane)):
        if p != 1 or k % 2:
            continue
        svg.append(arrow(cx + q[0] * S, cy - q[2] * S, v[0] / umax * 30, -v[2] / umax * 30, 'black', 0.9))
    if nuc and abs(nuc[0][1]) < nuc[1]:
        rr = math.sqrt(nuc[1] ** 2 - nuc[0][1] ** 2)
        svg.append('<circle cx="%.1f" cy="%.1f" r="%.1f" fill="#ccc" stroke="black"/>' % (cx + nuc[0][0] * S, cy - nuc[0][2] * S, rr * S))
    # panel 2: x = 0
    cx2, cy2 = cx + axes[0] * S + 40 + axes[1] * S, cy
    svg.append(outline(cx2, cy2, axes[1], axes[2]))
    svg.append('<text x="%.0f" y="%.0f">plane x = 0: arrows (u_y, u_z), colour |u|</text>' % (cx2 - 110, cy2 + axes[2] * S + 30))
    for q, v, p in zip(pts, vel, plane):
        if p != 2:
            continue
        s = math.sqrt(sum(c * c for c in v))
        svg.append(arrow(cx2 + q[1] * S, cy2 - q[2] * S, v[1] / umax * 40, -v[2] / umax * 40, svgplot.colour_of(s, umax, False), 1.4))
    if nuc and abs(nuc[0][0]) < nuc[1]:
        rr = math.sqrt(nuc[1] ** 2 - nuc[0][0] ** 2)
        svg.append('<circle cx="%.1f" cy="%.1f" r="%.1f" fill="#ccc" stroke="black"/>' % (cx2 + nuc[0][1] * S, cy2 - nuc[0][2] * S, rr * S))
    # panel 3: polarity map over (azimuth about x, polar angle from +x)
    x0, y0, pw, ph = cx2 + axes[1] * S + 50, 40, 1280 - (cx2 + axes[1] * S + 50) - 20, 320
    svg.append('<rect x="%.0f" y="%.0f" width="%.0f" height="%.0f" fill="none" stroke="black"/>' % (x0, y0, pw, ph))
    svg.append('<text x="%.0f" y="%.0f">wall polarity: azimuth about x (0..360 deg) vs polar angle from +x (top 0, bottom 180 deg)</text>'
               % (x0 - 40 if x0 > 60 else x0, y0 + ph + 30))
    P, tilt = cp['polarity'], [t[0] for t in cp['tilt']]
    for q, pv, tl in zip(wpts, P, tilt):
        X, Y, Z = q[0] / axes[0], q[1] / axes[1], q[2] / axes[2]
        th = math.acos(max(-1, min(1, X)))
        ph_ = math.atan2(Z, Y) % (2 * math.pi)
        # local tangent basis: e_theta (toward -x), e_phi (about +x)
        et = [-math.sin(th), math.cos(th) * math.cos(ph_), math.cos(th) * math.sin(ph_)]
        ep = [0.0, -math.sin(ph_), math.cos(ph_)]
        a = sum(pv[k] * ep[k] for k in range(3))
        b = sum(pv[k] * et[k] for k in range(3))
        px_, py_ = x0 + ph_ / (2 * math.pi) * pw, y0 + th / math.pi * ph
        svg.append('<circle cx="%.1f" cy="%.1f" r="2.6" fill="%s"/>' % (px_, py_, svgplot.colour_of(tl, 1.0, False)))
        svg.append(arrow(px_, py_, a * 11, b * 11, 'black', 0.9))
    yb = 420
    svg += svgplot.colorbar(cx - 100, yb, 200, 10, vmax, True, 'u_y (um/s), plane y = 0')
    svg += svgplot.colorbar(cx2 - 100, yb, 200, 10, umax, False, '|u| (um/s), plane x = 0')
    svg += svgplot.colorbar(x0 + 20, yb, 200, 10, 1.0, False, 'polarity tilt (1)')
    svg += svgplot.scale_bar(30, yb + 40, S, 'um')
    svg.append('</svg>')
    with open(out, 'w') as f:
        f.write('\n'.join(svg))
    return 0


if __name__ == '__main__':
    sys.exit(main())
