#!/usr/bin/env python3
"""Render a fibers_NNNNNN.vtp frame of `skein run` to SVG (Python standard library only).

    tools/render_fibers.py FRAME.vtp -o OUT.svg [--view x|y|z|AX,AY,AZ] [--half front|back|all]
                           [--title TEXT] [--every K]

Orthographic projection along the view direction; each fiber is a polyline coloured by the
azimuth of its polarity (tip minus base, projected on the view plane; the colour wheel in the
corner is the key, 0 deg = the view's first axis), with a scale bar in um, so a swirl shows as a
colour wheel and defects as points where all colours meet. Fibers on the far half of the cell
are drawn faint (or omitted with --half front). --every K draws every K-th fiber only (large
beds: the picture stays readable and the file small). Reads the ASCII and the base64-binary form
that tools/vtk.c writes.
"""
import argparse
import base64
import math
import os
import re
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import svgplot  # noqa: E402 (colour wheel, scale bar shared with the other tools)


def parse_array(xml, name, kind):
    m = re.search(r'<DataArray[^>]*Name="%s"[^>]*>(.*?)</DataArray>' % re.escape(name), xml, re.S)
    if not m:
        return None
    head = xml[m.start():xml.index('>', m.start())]
    body = m.group(1).strip()
    if 'format="binary"' in head:
        raw = base64.b64decode(body)
        n = struct.unpack('<Q', raw[:8])[0]
        fmt = '<%d%s' % (n // 8, 'd' if kind == 'f' else 'q')
        return list(struct.unpack(fmt, raw[8:8 + n]))
    conv = float if kind == 'f' else int
    return [conv(v) for v in body.split()]


def load(path):
    xml = open(path).read()
    pts = parse_array(xml, 'Points', 'f')
    if pts is None:  # the Points array carries no Name in some writers: take the first array
        m = re.search(r'<Points>\s*<DataArray[^>]*>(.*?)</DataArray>', xml, re.S)
        pts = [float(v) for v in m.group(1).split()]
    lines = xml[xml.index('<Lines>'):xml.index('</Lines>')]
    conn = parse_array(lines, 'connectivity', 'i')
    offs = parse_array(lines, 'offsets', 'i')
    P = [tuple(pts[3 * i:3 * i + 3]) for i in range(len(pts) // 3)]
    fibers, start = [], 0
    for o in offs:
        fibers.append([P[k] for k in conn[start:o]])
        start = o
    return fibers


def basis(view):
    v = {'x': (1, 0, 0), 'y': (0, 1, 0), 'z': (0, 0, 1)}.get(view)
    if v is None:
        v = tuple(float(c) for c in view.split(','))
    n = math.sqrt(sum(c * c for c in v))
    v = tuple(c / n for c in v)
    a = (1, 0, 0) if abs(v[0]) < 0.9 else (0, 1, 0)
    d = sum(a[i] * v[i] for i in range(3))
    e1 = [a[i] - d * v[i] for i in range(3)]
    n1 = math.sqrt(sum(c * c for c in e1))
    e1 = [c / n1 for c in e1]
    e2 = [v[1] * e1[2] - v[2] * e1[1], v[2] * e1[0] - v[0] * e1[2], v[0] * e1[1] - v[1] * e1[0]]
    return v, e1, e2


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('frame')
    ap.add_argument('-o', '--out', required=True)
    ap.add_argument('--view', default='z')
    ap.add_argument('--half', default='all', choices=['front', 'back', 'all'])
    ap.add_argument('--title', default='')
    ap.add_argument('--size', type=int, default=600)
    ap.add_argument('--every', type=int, default=1)
    a = ap.parse_args()
    if a.every < 1:
        sys.exit('render_fibers: --every must be >= 1 (got %d)' % a.every)
    try:
        fibers = load(a.frame)
    except (OSError, ValueError, IndexError, AttributeError) as e:
        sys.exit('render_fibers: %s: cannot read the frame (%s)' % (a.frame, e))
    fibers = fibers[::a.every]
    v, e1, e2 = basis(a.view)
    dot = lambda p, e: p[0] * e[0] + p[1] * e[1] + p[2] * e[2]
    ext = max(max(abs(dot(p, e1)), abs(dot(p, e2))) for f in fibers for p in f) * 1.05
    S = a.size
    sc = S / (2 * ext)
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d">' % (S, S + 30, S, S + 30),
           '<rect width="100%" height="100%" fill="white"/>']
    if a.title:
        out.append('<text x="8" y="20" font-family="sans-serif" font-size="15">%s</text>' % a.title)
    order = sorted(fibers, key=lambda f: dot(f[0], v))
    for f in order:
        depth = dot(f[0], v)
        front = depth >= 0
        if (a.half == 'front' and not front) or (a.half == 'back' and front):
            continue
        d = [f[-1][i] - f[0][i] for i in range(3)]
        ang = math.atan2(dot(d, e2), dot(d, e1))
        r, g, b = svgplot.azimuth_rgb(ang)
        op = 0.9 if front else 0.18
        pts = ' '.join('%.1f,%.1f' % (S / 2 + sc * dot(p, e1), 30 + S / 2 - sc * dot(p, e2)) for p in f)
        out.append('<polyline points="%s" fill="none" stroke="rgb(%d,%d,%d)" stroke-opacity="%.2f" stroke-width="1.6"/>'
                   % (pts, r, g, b, op))
    # key: which colour is which polarity direction in the view plane, and the length scale
    out += svgplot.azimuth_key(S - 80, S - 40, 24, 'polarity azimuth (deg)')
    out += svgplot.scale_bar(20, S + 18, sc, 'um')
    out.append('</svg>')
    open(a.out, 'w').write('\n'.join(out) + '\n')


if __name__ == '__main__':
    main()
