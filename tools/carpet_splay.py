#!/usr/bin/env python3
"""Polarity splay of a carpet run against an axisymmetric reference (standard library only).

    tools/carpet_splay.py RUN_DIR REF_DIR [-o NODES.csv] [--near D] [--frame N]

RUN_DIR: a `skein run` carpet output with a nucleus (the off-axis one of Figure 6A);
REF_DIR: a run on the same wall grid (same [periphery], [carpet] nodes) whose state is
axisymmetric about the long axis (no nucleus, or the nucleus at the centre: panel B). Both
must have ASCII frames (the default [output] vtk_binary = false). The last frame of each is
read (or frame N, frames/carpet_NNNNNN.vtp).

For every wall node i: the angle between P_i of the run and of the reference (degrees), the
angle between their tangential parts P - (n.P) n (the direction the MTs lean: the splay), the
two tilts |P - (n.P) n|, and the distance of the node to the nucleus surface
d_i = |y_i - c_N| - a_N. Prints one summary line per group: nodes with d < D (default D = a_N,
one nucleus radius) and the rest, with the mean and largest angles (the mean is weighted by the
wall area weights of wall.vtp). NODES.csv (if given) holds the per-node values, with the node's
azimuth about x (atan2(z, y), degrees) and polar angle from +x (degrees) for maps.

Exit 2 with a message on bad input (missing frames, different grids, no nucleus in RUN_DIR).
"""
import argparse
import glob
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from skein_ini import read_config  # noqa: E402 (shared run.ini reader)


def die(msg):
    sys.stderr.write("carpet_splay.py: %s\n" % msg)
    sys.exit(2)


def read_vtp(path):
    try:
        text = open(path).read()
    except OSError as e:
        die("%s: %s" % (path, e.strerror))
    if 'format="binary"' in text:
        die("%s: binary VTK arrays; run with [output] vtk_binary = false" % path)
    m = re.search(r'<Points>\s*<DataArray[^>]*>(.*?)</DataArray>', text, re.S)
    if not m:
        die("%s: no points" % path)
    vals = [float(v) for v in m.group(1).split()]
    pts = [vals[3 * i:3 * i + 3] for i in range(len(vals) // 3)]
    arrays = {}
    for m in re.finditer(r'<DataArray[^>]*Name="([^"]+)"[^>]*NumberOfComponents="(\d+)"[^>]*>(.*?)</DataArray>',
                         text, re.S):
        name, nc = m.group(1), int(m.group(2))
        v = [float(t) for t in m.group(3).split()]
        arrays[name] = [v[i * nc:(i + 1) * nc] for i in range(len(v) // nc)]
    return pts, arrays


def read_ini(path):
    try:
        return read_config(path)
    except OSError as e:
        die("%s: %s" % (path, e.strerror))


def frame(run, index):
    if index is None:
        fs = sorted(glob.glob(os.path.join(run, "frames", "carpet_*.vtp")))
        if not fs:
            die("%s: no frames/carpet_*.vtp" % run)
        return fs[-1]
    return os.path.join(run, "frames", "carpet_%06d.vtp" % index)


def angle(a, b):
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    if na == 0.0 or nb == 0.0:
        return float("nan")
    c = sum(x * y for x, y in zip(a, b)) / (na * nb)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def tangential(p, n):
    d = sum(x * y for x, y in zip(p, n))
    return [x - d * y for x, y in zip(p, n)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("ref")
    ap.add_argument("-o", dest="out")
    ap.add_argument("--near", type=float, default=None, help="distance to the nucleus surface (default a_N)")
    ap.add_argument("--frame", type=int, default=None)
    a = ap.parse_args()
    ini = read_ini(os.path.join(a.run, "run.ini"))
    nuc = ini.get("nucleus")
    if not nuc or "center" not in nuc:
        die("%s/run.ini: no [nucleus]" % a.run)
    cn = [float(v) for v in nuc["center"].split()]
    rn = float(nuc["radius"])
    near = rn if a.near is None else a.near
    pts, arr = read_vtp(frame(a.run, a.frame))
    rpts, rarr = read_vtp(frame(a.ref, a.frame))
    wpts, warr = read_vtp(os.path.join(a.run, "wall.vtp"))
    if len(pts) != len(rpts) or any(abs(u - v) > 1e-9 for p, q in zip(pts, rpts) for u, v in zip(p, q)):
        die("%s and %s: different wall grids" % (a.run, a.ref))
    if "polarity" not in arr or "polarity" not in rarr or "normal" not in warr or "weight" not in warr:
        die("frames lack polarity (or wall.vtp normal/weight)")
    rows, groups = [], {True: [], False: []}
    for i, y in enumerate(pts):
        n = warr["normal"][i]
        p, q = arr["polarity"][i], rarr["polarity"][i]
        tp, tq = tangential(p, n), tangential(q, n)
        d = math.sqrt(sum((u - v) ** 2 for u, v in zip(y, cn))) - rn
        ang, tang = angle(p, q), angle(tp, tq)
        az = math.degrees(math.atan2(y[2], y[1]))
        r = math.sqrt(y[0] ** 2 + y[1] ** 2 + y[2] ** 2)
        pol = math.degrees(math.acos(max(-1.0, min(1.0, y[0] / r))))
        tilt = math.sqrt(sum(x * x for x in tp))
        rtilt = math.sqrt(sum(x * x for x in tq))
        rows.append((y, az, pol, d, ang, tang, tilt, rtilt))
        groups[d < near].append((warr["weight"][i][0], ang, tang, tilt, rtilt, y))
    for g, name in ((True, "near (d < %.4g)" % near), (False, "far (d >= %.4g)" % near)):
        v = groups[g]
        if not v:
            print("%s: no nodes" % name)
            continue
        w = sum(e[0] for e in v)
        mean = sum(e[0] * e[1] for e in v) / w
        tmean = sum(e[0] * e[2] for e in v if e[2] == e[2]) / w
        big = max(v, key=lambda e: e[1])
        print("%s: %d nodes, angle of P mean %.3f max %.3f deg (at %.3f %.3f %.3f), tangential direction mean %.3f "
              "deg, tilt %.4f (reference %.4f)" % (name, len(v), mean, big[1], big[5][0], big[5][1], big[5][2], tmean,
                                                   sum(e[0] * e[3] for e in v) / w, sum(e[0] * e[4] for e in v) / w))
    if a.out:
        with open(a.out, "w") as f:
            f.write("x,y,z,azimuth_deg,polar_deg,d_nucleus,angle_deg,tangential_angle_deg,tilt,tilt_ref\n")
            for y, az, pol, d, ang, tang, tilt, rtilt in rows:
                f.write("%.6g,%.6g,%.6g,%.4f,%.4f,%.6g,%.5g,%.5g,%.6g,%.6g\n" % (y[0], y[1], y[2], az, pol, d, ang,
                                                                                 tang, tilt, rtilt))


if __name__ == "__main__":
    main()
