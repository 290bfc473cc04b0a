#!/usr/bin/env python3
"""Recirculating cells of a carpet or fiber-model flow about its own rotation axis (standard
library only).

    tools/carpet_axis_cells.py RUN_DIR [--skein PATH] [--axis x,y,z] [--ns N] [--nr N]
                               [--naz N] [-o GRID.csv] [--cells CELLS.csv]
    tools/carpet_axis_cells.py --selftest

The meridian output of `skein run` (docs/carpet.md section 2) averages the flow about the long
axis x. When the twister's axis tilts (an off-axis nucleus, docs/results.md section 7), the
cells it drives are cells of revolution about that axis, not about x. This tool samples the
flow of RUN_DIR's latest checkpoint (`skein sample`, one call) on rings about the axis e3
through the cell centre: e3 = Omega / |Omega| from the series.csv row of the checkpoint's time
(or --axis), azimuth 0 in the plane of e3 and the nucleus centre. Grid: NS points of the axial
coordinate s (cell-centred in the wall's extent along e3), NR + 1 of rho in [0, a_max] (a_max the
largest wall semi-axis), NAZ azimuths. u = 0 outside the wall and inside the held nucleus (its
velocity), so the extended field is divergence-free everywhere and its azimuthal mean (m = 0)
is an exact axisymmetric incompressible flow about e3; its Stokes stream function
psi(s, rho) = int_0^rho u_s r dr (trapezoid rule) vanishes on the axis and, for the exact flow,
beyond the wall: `closure` = |psi| left at the last row / max |psi| checks the sampling.

Cells: connected (4-neighbour) regions of one sign of psi among fluid grid points whose extremum
is at least 2 % of max |psi| (the rule of tools/carpet_meridian.c). The nucleus is off e3 in
general; in the meridian plane through it (azimuth 0) its section is the disc of radius a_N
about (s_N, rho_N). `separatrix_s`, `separatrix_rho`: where psi changes sign on the segment
joining the centres of the strongest cell of each sign (the boundary between them);
`separatrix_to_nucleus`: that point's distance to the nucleus's section (negative inside it),
`nucleus_on_separatrix` = 1 if it is inside: the nucleus sits on the boundary between the cells.
Contacts (rings at least half inside the nucleus are "nucleus"): `cells_touching_nucleus` (the
cell numbers of CELLS.csv with a point next to it), `cell_borders` (pairs i-j of cells whose
points are neighbours, with :1 if that border touches the nucleus), `main_cells_adjacent` and
`main_border_at_nucleus` for the strongest cell of each sign: 1 if the nucleus lies on the
border between them, i.e. it separates the two main cells.
`nonaxisym_energy` = the fraction of the grid's kinetic energy (weight rho) in the azimuthal
modes m != 0 about e3, printed also about x, so the two frames can be compared.

Prints one `key = value` line per number (`omega.` about e3, `x.` about x). GRID.csv (about
e3): x,rho,fluid,u_x,u_rho,u_phi,psi,cell with x = s the coordinate along e3 (the columns of
frames/meridian_*.csv, so tools/meridian_plot.py draws it); fluid = 1 if any azimuth of the
ring is in the fluid.
CELLS.csv: one row per cell (sign, psi, s, rho, area). Exit 2 on bad input.
--selftest checks the analysis on a closed-form two-cell flow about a tilted axis (no skein).
"""
import argparse
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from skein_ini import read_config  # noqa: E402 (shared run.ini reader)
import tempfile


def die(msg):
    sys.stderr.write("carpet_axis_cells.py: %s\n" % msg)
    sys.exit(2)


def read_ini(path):
    try:
        return read_config(path)
    except OSError as e:
        die("%s: %s" % (path, e.strerror))


def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def frame_of(axis, toward):
    """e1, e2, e3: e3 along axis, e1 the part of `toward` normal to it (azimuth 0)."""
    e3 = unit(axis)
    t = list(toward)
    p = [t[i] - dot(t, e3) * e3[i] for i in range(3)]
    if math.sqrt(dot(p, p)) < 1e-9:  # nucleus on the axis (or none): any normal
        p = [1.0, 0.0, 0.0] if abs(e3[0]) < 0.9 else [0.0, 1.0, 0.0]
        p = [p[i] - dot(p, e3) * e3[i] for i in range(3)]
    e1 = unit(p)
    return e1, cross(e3, e1), e3


def grid_points(semi, e1, e2, e3, ns, nr, naz):
    """Ring points; returns (s list, rho list, points [(i, j, k, xyz)])."""
    h = math.sqrt(sum((semi[i] * e3[i]) ** 2 for i in range(3)))  # support of the wall along e3
    amax = max(semi)
    s = [-h + (i + 0.5) * 2 * h / ns for i in range(ns)]
    rho = [amax * j / nr for j in range(nr + 1)]
    pts = []
    for i in range(ns):
        for j in range(nr + 1):
            for k in range(naz if j > 0 else 1):
                a = 2 * math.pi * k / naz
                c, sn = math.cos(a) * rho[j], math.sin(a) * rho[j]
                pts.append((i, j, k, [s[i] * e3[q] + c * e1[q] + sn * e2[q] for q in range(3)]))
    return s, rho, pts


def analyse(e1, e2, e3, s, rho, pts, vel, fluid, naz, nucleus=None, in_nucleus=None):
    """vel: {point index: (ux, uy, uz)} for the fluid points (others are u = 0);
    in_nucleus: per point, inside the held nucleus (for the cells' contacts with it).

    Returns the dict of results, the grid rows and the kept cells."""
    ns, nr1 = len(s), len(rho)
    mean = [[[0.0, 0.0, 0.0] for _ in range(nr1)] for _ in range(ns)]
    isfluid = [[False] * nr1 for _ in range(ns)]
    nucfrac = [[0.0] * nr1 for _ in range(ns)]
    e_tot = e_rest = 0.0
    ring = {}
    for n, (i, j, k, x) in enumerate(pts):
        ring.setdefault((i, j), []).append(n)
    for (i, j), idx in ring.items():
        cyl = []
        for n in idx:
            u = vel.get(n, (0.0, 0.0, 0.0))
            if fluid[n]:
                isfluid[i][j] = True
            if in_nucleus is not None and in_nucleus[n]:
                nucfrac[i][j] += 1.0 / len(idx)
            k = pts[n][2]
            a = 2 * math.pi * k / naz
            er = [math.cos(a) * e1[q] + math.sin(a) * e2[q] for q in range(3)]
            ep = [-math.sin(a) * e1[q] + math.cos(a) * e2[q] for q in range(3)]
            cyl.append((dot(u, e3), dot(u, er), dot(u, ep)))
        m = [sum(c[q] for c in cyl) / len(cyl) for q in range(3)]
        if j == 0:  # on the axis: the mean of u_rho, u_phi is 0 by symmetry of the ring
            m = [m[0], 0.0, 0.0]
        mean[i][j] = m
        w = rho[j]
        for c in cyl:
            e_tot += w * sum(v * v for v in c) / len(cyl)
            e_rest += w * sum((c[q] - m[q]) ** 2 for q in range(3)) / len(cyl)
    psi = [[0.0] * nr1 for _ in range(ns)]
    for i in range(ns):
        for j in range(1, nr1):
            psi[i][j] = psi[i][j - 1] + 0.5 * (rho[j] - rho[j - 1]) * (
                mean[i][j - 1][0] * rho[j - 1] + mean[i][j][0] * rho[j])
    pmax = max(abs(psi[i][j]) for i in range(ns) for j in range(nr1)) or 1.0
    closure = max(abs(psi[i][nr1 - 1]) for i in range(ns)) / pmax
    # cells: 4-neighbour regions of one sign among fluid points
    label = [[-1] * nr1 for _ in range(ns)]
    cells = []
    for i0 in range(ns):
        for j0 in range(nr1):
            if label[i0][j0] >= 0 or not isfluid[i0][j0] or psi[i0][j0] == 0.0:
                continue
            sg = 1 if psi[i0][j0] > 0 else -1
            stack, members = [(i0, j0)], []
            label[i0][j0] = len(cells)
            while stack:
                i, j = stack.pop()
                members.append((i, j))
                for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                    if 0 <= a < ns and 0 <= b < nr1 and label[a][b] < 0 and isfluid[a][b] \
                            and psi[a][b] * sg > 0:
                        label[a][b] = len(cells)
                        stack.append((a, b))
            ie, je = max(members, key=lambda p: sg * psi[p[0]][p[1]])
            cells.append({"sign": sg, "psi": psi[ie][je], "s": s[ie], "rho": rho[je],
                          "area": len(members) * (s[1] - s[0]) * (rho[1] - rho[0]),
                          "members": members})
    kept = [c for c in cells if abs(c["psi"]) >= 0.02 * pmax]
    # contacts: a ring counts as nucleus if half of it is inside; a cell touches the nucleus
    # if one of its points is next to such a ring; two cells border each other where their
    # points are 4-neighbours (psi changes sign between them), and that border touches the
    # nucleus if one of those points does
    kid = {id(c): q for q, c in enumerate(kept)}
    klab = {}
    for q, c in enumerate(kept):
        for (i, j) in c["members"]:
            klab[(i, j)] = q

    def near_nuc(i, j):
        for a, b in ((i, j), (i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < ns and 0 <= b < nr1 and nucfrac[a][b] >= 0.5:
                return True
        return False
    touch = set()
    border = {}
    for (i, j), q in klab.items():
        nn = near_nuc(i, j)
        if nn:
            touch.add(q)
        for a, b in ((i + 1, j), (i, j + 1)):
            r = klab.get((a, b))
            if r is not None and r != q:
                key = (min(q, r), max(q, r))
                border[key] = border.get(key, False) or nn or near_nuc(a, b)
    for q, c in enumerate(kept):
        c["touches_nucleus"] = int(q in touch)
    res = {"max_abs_psi": pmax, "closure": closure, "cells": len(kept),
           "dropped": len(cells) - len(kept),
           "nonaxisym_energy": e_rest / e_tot if e_tot > 0 else 0.0}
    pos = [c for c in kept if c["sign"] > 0]
    neg = [c for c in kept if c["sign"] < 0]
    if nucleus is not None:
        sN, rN, aN = nucleus
        res["nucleus_s"], res["nucleus_rho"], res["nucleus_radius"] = sN, rN, aN
    if pos and neg:
        cp = max(pos, key=lambda c: c["psi"])
        cn = min(neg, key=lambda c: c["psi"])
        key = tuple(sorted((kid[id(cp)], kid[id(cn)])))
        res["main_cells_adjacent"] = int(key in border)
        res["main_border_at_nucleus"] = int(border.get(key, False))
    if kept:
        res["cell_borders"] = " ".join("%d-%d:%d" % (k[0], k[1], int(v)) for k, v in sorted(border.items())) \
            or "none"
        res["cells_touching_nucleus"] = " ".join(str(q) for q in sorted(touch)) or "none"
        res["strongest_pos"] = (cp["psi"], cp["s"], cp["rho"])
        res["strongest_neg"] = (cn["psi"], cn["s"], cn["rho"])
        # psi along the segment between the centres (bilinear), its sign change
        last, sep = None, None
        for t in range(201):
            f = t / 200.0
            ss = cp["s"] + f * (cn["s"] - cp["s"])
            rr = cp["rho"] + f * (cn["rho"] - cp["rho"])
            v = bilinear(s, rho, psi, ss, rr)
            if last is not None and last[2] > 0 >= v:
                sep = (last[0] + (ss - last[0]) * last[2] / (last[2] - v),
                       last[1] + (rr - last[1]) * last[2] / (last[2] - v))
                break
            last = (ss, rr, v)
        if sep:
            res["separatrix_s"], res["separatrix_rho"] = sep
            if nucleus is not None:
                dn = math.hypot(sep[0] - sN, sep[1] - rN) - aN
                res["separatrix_to_nucleus"] = dn
                res["nucleus_on_separatrix"] = int(dn < 0)
    rows = []  # s fastest, as frames/meridian_*.csv (tools/meridian_plot.py reads it)
    for j in range(nr1):
        for i in range(ns):
            m = mean[i][j]
            rows.append((s[i], rho[j], int(isfluid[i][j]), m[0], m[1], m[2], psi[i][j], label[i][j]))
    return res, rows, kept


def bilinear(s, rho, f, x, y):
    ns, nr1 = len(s), len(rho)
    ds, dr = s[1] - s[0], rho[1] - rho[0]
    a = min(max((x - s[0]) / ds, 0.0), ns - 1.000001)
    b = min(max((y - rho[0]) / dr, 0.0), nr1 - 1.000001)
    i, j = int(a), int(b)
    u, v = a - i, b - j
    return ((1 - u) * (1 - v) * f[i][j] + u * (1 - v) * f[i + 1][j]
            + (1 - u) * v * f[i][j + 1] + u * v * f[i + 1][j + 1])


def geometry(run):
    ini = read_ini(os.path.join(run, "run.ini"))
    per = ini.get("periphery", {})
    off = float(per.get("offset", "1"))
    shape = per.get("shape", "")
    if shape == "sphere":
        semi = [float(per["radius"])] * 3
    elif shape in ("spheroid", "ellipsoid"):
        semi = [float(v) for v in per["axes"].split()]
    else:
        die("%s/run.ini: [periphery] shape %r: a sphere, spheroid or ellipsoid cell expected"
            % (run, shape))
    semi = [off * v for v in semi]
    nuc = ini.get("nucleus", {})
    if nuc and float(nuc.get("radius", "0")) > 0:
        c = [float(v) for v in nuc["center"].split()]
        return semi, (c, float(nuc["radius"]))
    return semi, None


def omega_at(run, t):
    path = os.path.join(run, "series.csv")
    try:
        lines = open(path).read().split("\n")
    except OSError as e:
        die("%s: %s" % (path, e.strerror))
    head = lines[0].split(",")
    if "omega_x" not in head:
        die("%s: no omega_x column (not a carpet or fiber-model run)" % path)
    it, ix = head.index("t"), head.index("omega_x")
    best = None
    for ln in lines[1:]:
        if not ln:
            continue
        v = ln.split(",")
        if best is None or abs(float(v[it]) - t) < abs(best[0] - t):
            best = (float(v[it]), [float(v[ix + q]) for q in range(3)])
    if best is None or abs(best[0] - t) > 1e-6 * max(1.0, abs(t)):
        die("%s: no row at the checkpoint's t = %g" % (path, t))
    return best[1]


def sample(skein, run, pts, out):
    try:
        p = subprocess.run([skein, "sample", run, "--points", pts, "-o", out],
                           capture_output=True, text=True)
    except OSError as e:
        die("%s: %s (--skein names the driver)" % (skein, e.strerror))
    if p.returncode != 0:
        die("skein sample: %s" % p.stderr.strip())
    return p.stderr


def checkpoint_time(skein, run, semi, nucleus, d):
    """The time of RUN's latest checkpoint, from a one-point `skein sample` call (which also
    checks the run); d: a scratch directory."""
    with open(os.path.join(d, "p0.csv"), "w") as f:
        f.write("x,y,z\n0,0,0\n" if not nucleus or dot(nucleus[0], nucleus[0]) > nucleus[1] ** 2
                else "x,y,z\n0,0,%.17g\n" % (-0.5 * semi[2]))
    err = sample(skein, run, os.path.join(d, "p0.csv"), os.path.join(d, "o0.csv"))
    m = re.search(r"at t = ([-0-9.eE+]+)", err)
    if not m:
        die("skein sample did not say the checkpoint's time: %s" % err.strip())
    return float(m.group(1))


def run_tool(a):
    semi, nucleus = geometry(a.run)
    d = tempfile.mkdtemp()
    try:
        t = None
        if a.axis:
            axis = [float(v) for v in a.axis.split(",")]
        else:
            t = checkpoint_time(a.skein, a.run, semi, nucleus, d)
            axis = omega_at(a.run, t)
        toward = nucleus[0] if nucleus else [1.0, 0.0, 0.0]
        res_all = {}
        grids = {}
        for name, ax in (("omega", axis), ("x", [1.0, 0.0, 0.0])):
            e1, e2, e3 = frame_of(ax, toward)
            s, rho, pts = grid_points(semi, e1, e2, e3, a.ns, a.nr, a.naz)
            fluid, innuc = [], []
            for (_, _, _, x) in pts:
                inside = sum((x[q] / semi[q]) ** 2 for q in range(3)) < 1 - 1e-9
                nu = False
                if nucleus:
                    c, r = nucleus
                    nu = sum((x[q] - c[q]) ** 2 for q in range(3)) <= (r * (1 + 1e-9)) ** 2
                fluid.append(inside and not nu)
                innuc.append(nu)
            grids[name] = (e1, e2, e3, s, rho, pts, fluid, innuc)
        # one sample call for both frames (the MFS factorises once per call)
        order = []
        with open(os.path.join(d, "p.csv"), "w") as f:
            f.write("x,y,z\n")
            for name in ("omega", "x"):
                pts, fluid = grids[name][5], grids[name][6]
                for n, (_, _, _, x) in enumerate(pts):
                    if fluid[n]:
                        f.write("%.17g,%.17g,%.17g\n" % tuple(x))
                        order.append((name, n))
        sample(a.skein, a.run, os.path.join(d, "p.csv"), os.path.join(d, "o.csv"))
        vals = open(os.path.join(d, "o.csv")).read().split("\n")[1:]
        vel = {"omega": {}, "x": {}}
        for (name, n), ln in zip(order, vals):
            v = [float(c) for c in ln.split(",")]
            vel[name][n] = (v[3], v[4], v[5])
    finally:
        for f in os.listdir(d):
            os.remove(os.path.join(d, f))
        os.rmdir(d)
    out = {}
    for name in ("omega", "x"):
        e1, e2, e3, s, rho, pts, fluid, innuc = grids[name]
        nuc = None
        if nucleus:
            c, r = nucleus
            nuc = (dot(c, e3), math.sqrt(max(0.0, dot(c, c) - dot(c, e3) ** 2)), r)
        out[name] = analyse(e1, e2, e3, s, rho, pts, vel[name], fluid, a.naz, nuc, innuc)
    if t is not None:
        print("t = %.10g" % t)
    e3 = unit(axis)
    print("axis = %.6f %.6f %.6f" % tuple(e3))
    print("axis_to_x_deg = %.4f" % math.degrees(math.acos(min(1.0, abs(e3[0])))))
    for name in ("omega", "x"):
        res = out[name][0]
        for k in ("nonaxisym_energy", "max_abs_psi", "closure", "cells", "dropped", "nucleus_s",
                  "nucleus_rho", "strongest_pos", "strongest_neg", "separatrix_s", "separatrix_rho",
                  "separatrix_to_nucleus", "nucleus_on_separatrix", "main_cells_adjacent",
                  "main_border_at_nucleus", "cell_borders", "cells_touching_nucleus"):
            if k in res:
                v = res[k]
                v = " ".join("%.6g" % q for q in v) if isinstance(v, tuple) else \
                    ("%d" % v if isinstance(v, int) else (v if isinstance(v, str) else "%.6g" % v))
                print("%s.%s = %s" % (name, k, v))
    res, rows, kept = out["omega"]
    if a.o:
        with open(a.o, "w") as f:
            f.write("x,rho,fluid,u_x,u_rho,u_phi,psi,cell\n")
            for r in rows:
                f.write("%.6g,%.6g,%d,%.6g,%.6g,%.6g,%.6g,%d\n" % r)
    if a.cells:
        with open(a.cells, "w") as f:
            f.write("frame,cell,sign,psi,s,rho,area,touches_nucleus\n")
            for name in ("omega", "x"):
                for q, c in enumerate(out[name][2]):
                    f.write("%s,%d,%d,%.6g,%.5g,%.5g,%.5g,%d\n" % (name, q, c["sign"], c["psi"], c["s"],
                                                                c["rho"], c["area"], c["touches_nucleus"]))


def selftest():
    """A closed-form flow: psi = rho^2 s q^2 (q = 1 - s^2 - rho^2) in the unit sphere about a
    tilted axis, plus a swirl about it: exactly axisymmetric about that axis, two cells
    (psi > 0 for s > 0) mirror images about s = 0, whose maximum is found on a fine scan;
    about x the same flow is not axisymmetric. The nucleus test: a disc on the segment
    between the centres and one off it."""
    axis = unit([math.cos(math.radians(35)), 0.0, math.sin(math.radians(35))])
    f1, f2, f3 = frame_of(axis, [0.6, 0.0, 0.22])

    def u_of(x):
        s = dot(x, f3)
        a, b = dot(x, f1), dot(x, f2)
        r = math.hypot(a, b)
        q = 1 - s * s - r * r
        us = 2 * s * q * q - 4 * r * r * s * q
        ur = -r * (q * q - 4 * s * s * q)  # = -(1/rho) dpsi/ds
        up = 0.3 * r * q
        er = [(a * f1[i] + b * f2[i]) / r for i in range(3)] if r > 0 else [0, 0, 0]
        ep = cross(f3, er)
        return tuple(us * f3[i] + ur * er[i] + up * ep[i] for i in range(3))

    # the maximum of psi on a fine scan of the quarter disc
    best = 0.0
    for i in range(1, 400):
        for j in range(1, 400):
            s, r = i / 400.0, j / 400.0
            q = 1 - s * s - r * r
            if q > 0:
                best = max(best, r * r * s * q * q)
    semi = [1.0, 1.0, 1.0]
    ok = True
    for name, ax in (("omega", axis), ("x", [1.0, 0.0, 0.0])):
        e1, e2, e3 = frame_of(ax, [0.6, 0.0, 0.22])
        s, rho, pts = grid_points(semi, e1, e2, e3, 60, 40, 16)
        fluid = [dot(x, x) < 1 - 1e-9 for (_, _, _, x) in pts]
        vel = {n: u_of(x) for n, (_, _, _, x) in enumerate(pts) if fluid[n]}
        res, rows, kept = analyse(e1, e2, e3, s, rho, pts, vel, fluid, 16, (0.05, 0.5, 0.1))
        miss = analyse(e1, e2, e3, s, rho, pts, vel, fluid, 16, (0.05, 0.8, 0.1))[0]
        print("%s: %s" % (name, {k: v for k, v in res.items()}))
        # contacts: a ball on the axis at s = 0 sits on the border of the two cells, one at
        # s = 0.6 touches only the s > 0 cell
        for sc, rb, want in ((0.0, 0.2, 1), (0.6, 0.15, 0)):
            innuc = [(dot(x, e3) - sc) ** 2 + dot(x, e1) ** 2 + dot(x, e2) ** 2 < rb * rb
                     for (_, _, _, x) in pts]
            # (the flow is left as it is: only the contacts are tested here)
            r2, _, k2 = analyse(e1, e2, e3, s, rho, pts, vel, fluid, 16, (sc, 0.0, rb), innuc)
            if name == "omega":
                print("  ball at s = %g: %s %s" % (sc, r2["main_border_at_nucleus"], r2["cells_touching_nucleus"]))
                ok &= r2["main_cells_adjacent"] == 1 and r2["main_border_at_nucleus"] == want
                ok &= r2["cells_touching_nucleus"] == ("0 1" if want else
                                                       " ".join(str(q) for q, c in enumerate(k2) if c["s"] > 0))
        if name == "omega":
            ok &= res["cells"] == 2 and res["nonaxisym_energy"] < 1e-20
            ok &= abs(res["strongest_pos"][0] - best) < 0.02 * best
            ok &= abs(res["strongest_neg"][0] + best) < 0.02 * best
            ok &= res["strongest_pos"][1] > 0 > res["strongest_neg"][1]
            ok &= abs(res["separatrix_s"]) < 0.02 and res["closure"] < 0.02
            ok &= res["nucleus_on_separatrix"] == 1 and miss["nucleus_on_separatrix"] == 0
        else:
            ok &= res["nonaxisym_energy"] > 0.05
    print("selftest %s" % ("ok" if ok else "FAILED"))
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", nargs="?")
    ap.add_argument("--skein", default=os.environ.get("SKEIN_MAIN", "build/skein"))
    ap.add_argument("--axis")
    ap.add_argument("--ns", type=int, default=48)
    ap.add_argument("--nr", type=int, default=32)
    ap.add_argument("--naz", type=int, default=32)
    ap.add_argument("-o")
    ap.add_argument("--cells")
    ap.add_argument("--selftest", action="store_true")
    a = ap.parse_args()
    if a.selftest:
        sys.exit(selftest())
    if not a.run:
        die("RUN_DIR missing")
    if a.ns < 4 or a.nr < 4 or a.naz < 4:
        die("--ns, --nr, --naz must be at least 4")
    run_tool(a)


if __name__ == "__main__":
    main()
