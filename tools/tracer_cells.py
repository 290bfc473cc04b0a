#!/usr/bin/env python3
"""Do tracers cross between a flow's recirculating cells? (standard library only)

    tools/tracer_cells.py RUN_DIR [--skein PATH] [--ns N --nr N --naz N] [--grid GRID.csv]
                          [--h H] [--tracers N] [--time T] [--seed S] [-o TRACERS.csv]
                          [--paths PATHS.csv] [--section SECTION.csv]
    tools/tracer_cells.py --selftest

tools/carpet_axis_cells.py finds the cells of the azimuthal mean of a flow about its rotation
axis e3: the Stokes stream function psi(s, rho) and its cells. In an exactly axisymmetric
steady flow psi is constant along every path, so no fluid crosses the border psi = 0 between
cells. A nucleus off the axis breaks the symmetry; whether fluid then crosses is a question
about paths, which this tool answers for the flow of RUN_DIR's latest checkpoint, frozen in
time. It runs carpet_axis_cells.py on that checkpoint about e3 = Omega / |Omega| (series.csv at
the checkpoint's time; NS x NR x NAZ points, default 64 x 48 x 64; --grid keeps that grid), then
samples the flow (`skein sample`) on a Cartesian grid of spacing H (trilinear interpolation;
nodes beyond the no-slip wall or in the held nucleus next to fluid get minus the flow at their
mirror image, so the field vanishes at those surfaces: see Walls). N tracers of each sign start at random fluid
points where |psi| >= 0.25 max |psi| inside the main cell of that sign (the cell holding its
extremum; the seed fixes them), and move by classical RK4 with dt = 0.25 H / max |u| for the
time T. Default T (also for --time 0): four "turnover scales", 2 pi r_c / (max |psi| / r_c^2) with r_c the
strongest cell's distance rho from the axis (a scale, not a measured period: the measured
revolutions are printed). A tracer has crossed once psi at its position has the other sign and
|psi| >= 0.1 max |psi| (a margin against the interpolation's noise at the border).

Prints `key = value` lines (and one `put_back: K of N tracers, F of all steps` line): the time step, T, the fraction of tracers that have crossed by
T/8, T/4, T/2 and T (with a Wilson 95 % interval at T), for all tracers and by starting sign;
how many tracers had steps that ended outside the fluid and were put back inside (and the
fraction of all steps that were); for those that did not cross, the revolutions of their
(s, rho) about the centre of their cell (median and least: the paths must circulate in T for
"none crossed" to mean anything) and the drift of psi along their paths (median and largest
|psi(T) - psi(0)| / max |psi|; in an axisymmetric flow it measures the integration's error).
TRACERS.csv: one row per tracer (start sign, psi at 0 and T, crossing time or -1, turns,
steps put back). PATHS.csv: every tracer's (s, rho) about 1000 times along its path (tracer, sign, t,
s, rho; for pictures: use few tracers). SECTION.csv: the same columns where each path crosses the
half-plane of azimuth 0 about e3 in the sense of increasing azimuth (crossings against the
mean swirl are not recorded) (the plane of e3 and the nucleus centre, as in
carpet_axis_cells.py): a Poincare section. Progress with an ETA goes to stderr every tenth of the
tracers.
--selftest: a closed-form axisymmetric two-cell flow about a tilted axis (no tracer may cross,
psi drift < 1 %, every path at least one revolution), and the same flow plus a rigid rotation
about a transverse axis (at least a quarter must cross). Exit 2 on bad input.
"""
import argparse
import math
import os
import random
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import carpet_axis_cells as axc  # noqa: E402 (frame, geometry and sampling shared)
from sweep import wilson  # noqa: E402 (the Wilson interval of the sweeps)


def die(msg):
    sys.stderr.write("tracer_cells.py: %s\n" % msg)
    sys.exit(2)


class Field:
    """u on a Cartesian grid (lo + i h), zero where no value is given; trilinear."""

    def __init__(self, lo, h, n):
        self.lo, self.h, self.n = lo, h, n
        self.u = [[0.0] * (n[0] * n[1] * n[2]) for _ in range(3)]

    def index(self, i, j, k):
        return (i * self.n[1] + j) * self.n[2] + k

    def point(self, i, j, k):
        return [self.lo[0] + i * self.h, self.lo[1] + j * self.h, self.lo[2] + k * self.h]

    def at(self, x):
        h, lo, n = self.h, self.lo, self.n
        a = [(x[q] - lo[q]) / h for q in range(3)]
        i = [min(max(int(math.floor(a[q])), 0), n[q] - 2) for q in range(3)]
        f = [min(max(a[q] - i[q], 0.0), 1.0) for q in range(3)]
        n12, n2 = n[1] * n[2], n[2]
        b = i[0] * n12 + i[1] * n2 + i[2]
        w = []
        for di in (0, 1):
            wx = f[0] if di else 1 - f[0]
            for dj in (0, 1):
                wy = wx * (f[1] if dj else 1 - f[1])
                for dk in (0, 1):
                    w.append((b + di * n12 + dj * n2 + dk, wy * (f[2] if dk else 1 - f[2])))
        return [sum(c * uq[m] for m, c in w) for uq in self.u]


class Psi:
    """psi(s, rho) about e3 from a carpet_axis_cells.py grid (bilinear), with its cell labels
    (label[i][j], -1 outside any cell) when the grid has them."""

    def __init__(self, s, rho, f, e3, label=None):
        self.s, self.rho, self.f, self.e3, self.label = s, rho, f, e3, label
        self.max = max(abs(v) for row in f for v in row)
        self.ext = {}  # sign -> grid index (i, j) of the extremum of sign * psi (None if <= 0)
        for sg in (1, -1):
            best, self.ext[sg] = 0.0, None
            for i in range(len(s)):
                for j in range(len(rho)):
                    if sg * f[i][j] > best:
                        best, self.ext[sg] = sg * f[i][j], (i, j)

    def label_at(self, x):
        """Cell label at the grid point nearest to x (None without labels)."""
        if self.label is None:
            return None
        s, r = self.coords(x)
        i = int(round((s - self.s[0]) / (self.s[1] - self.s[0])))
        j = int(round((r - self.rho[0]) / (self.rho[1] - self.rho[0])))
        i = min(max(i, 0), len(self.s) - 1)
        j = min(max(j, 0), len(self.rho) - 1)
        return self.label[i][j]

    def main_label(self, sign):
        """Label of the cell holding the grid's extremum of psi with this sign."""
        ij = self.ext[sign]
        return None if self.label is None or ij is None else self.label[ij[0]][ij[1]]

    def coords(self, x):
        s = axc.dot(x, self.e3)
        return s, math.sqrt(max(0.0, axc.dot(x, x) - s * s))

    def at(self, x):
        s, r = self.coords(x)
        return axc.bilinear(self.s, self.rho, self.f, s, r)

    def centre(self, sign):
        """(s, rho) of the grid's extremum of psi with this sign."""
        ij = self.ext[sign]
        return (0.0, 1.0) if ij is None else (self.s[ij[0]], self.rho[ij[1]])

    def strongest_rho(self):
        return self.centre(1 if self.max == max(v for row in self.f for v in row) else -1)[1]

def read_grid(path, e3):
    try:
        lines = open(path).read().split("\n")
    except OSError as e:
        die("%s: %s" % (path, e.strerror))
    head = lines[0].split(",")
    for c in ("x", "rho", "psi"):
        if c not in head:
            die("%s: no %s column (a carpet_axis_cells.py -o grid expected)" % (path, c))
    ix, ir, ip = head.index("x"), head.index("rho"), head.index("psi")
    il = head.index("cell") if "cell" in head else None
    vals, labs = {}, {}
    for n, ln in enumerate(lines[1:], 2):
        if not ln:
            continue
        v = ln.split(",")
        try:
            k = (float(v[ix]), float(v[ir]))
            vals[k] = float(v[ip])
            if il is not None:
                labs[k] = int(v[il])
        except (ValueError, IndexError):
            die("%s:%d: not a number row" % (path, n))
    s = sorted(set(k[0] for k in vals))
    rho = sorted(set(k[1] for k in vals))
    if len(s) * len(rho) != len(vals) or len(s) < 2 or len(rho) < 2:
        die("%s: not a full s x rho grid" % path)
    psi = Psi(s, rho, [[vals[(a, b)] for b in rho] for a in s], e3,
              [[labs[(a, b)] for b in rho] for a in s] if il is not None else None)
    if psi.max == 0.0:
        die("%s: psi is zero everywhere (no meridional flow, no cells)" % path)
    return psi


class Walls:
    """The fluid: inside the ellipsoid of semi-axes `semi`, outside a ball `nucleus` (or None).
    Both no-slip and at rest, so the flow vanishes on them: a grid node beyond either gets the
    ghost value -u(mirror), which makes the trilinear field vanish near the surface instead of
    leaking a normal flow (u = 0 at the node itself would not); `project` puts a step that still
    ends outside back into the fluid (a no-slip surface is impermeable)."""

    def __init__(self, semi, nucleus):
        self.semi, self.nucleus = semi, nucleus

    def inside(self, x):
        if sum((x[q] / self.semi[q]) ** 2 for q in range(3)) >= 1 - 1e-9:
            return False
        if self.nucleus:
            c, r = self.nucleus
            return sum((x[q] - c[q]) ** 2 for q in range(3)) > (r * (1 + 1e-9)) ** 2
        return True

    def mirror(self, x):
        """The image of x across the surface it lies beyond (None if x is in the fluid): along
        the ray from the centre, where the ellipsoidal radius is linear, so the ray's linear
        interpolant between x and its image vanishes on the wall; radially about the nucleus."""
        e = math.sqrt(sum((x[q] / self.semi[q]) ** 2 for q in range(3)))
        if e >= 1 - 1e-9:
            return [x[q] * (2 - e) / e for q in range(3)] if e < 2 else None
        if self.nucleus:
            c, r = self.nucleus
            d = math.sqrt(sum((x[q] - c[q]) ** 2 for q in range(3)))
            if d <= r * (1 + 1e-9):
                return [c[q] + (x[q] - c[q]) * (2 * r - d) / d for q in range(3)] if d > 0 else None
        return None

    def project(self, x, margin):
        """x moved into the fluid by `margin` (a length) past the surface it crossed."""
        e = math.sqrt(sum((x[q] / self.semi[q]) ** 2 for q in range(3)))
        if e >= 1 - 1e-9:
            x = [x[q] * (1 - margin / min(self.semi)) / e for q in range(3)]
        if self.nucleus:
            c, r = self.nucleus
            d = math.sqrt(sum((x[q] - c[q]) ** 2 for q in range(3)))
            if d <= r * (1 + 1e-9) and d > 0:
                x = [c[q] + (x[q] - c[q]) * (r + margin) / d for q in range(3)]
        return x


def fill(field, walls, u_at):
    """Field values: u_at(points) at the fluid nodes, and at each node beyond a surface that
    shares a grid cell with fluid, minus u at its mirror image (Walls). Returns the indices of
    the fluid nodes and of the ghosts."""
    n = field.n
    inner = {}
    for i in range(n[0]):
        for j in range(n[1]):
            for k in range(n[2]):
                inner[(i, j, k)] = walls.inside(field.point(i, j, k))
    order, ghosts, pts, mirrors = [], [], [], []
    for (i, j, k), inf in sorted(inner.items()):
        if inf:
            pts.append(field.point(i, j, k))
            order.append(field.index(i, j, k))
        elif any(inner.get((i + p, j + q, k + r), False)
                 for p in (-1, 0, 1) for q in (-1, 0, 1) for r in (-1, 0, 1)):
            y = walls.mirror(field.point(i, j, k))
            if y is not None and walls.inside(y):
                mirrors.append(y)
                ghosts.append(field.index(i, j, k))
    vals = u_at(pts + mirrors)
    for m, (idx, v) in enumerate(zip(order + ghosts, vals)):
        sg = 1.0 if m < len(order) else -1.0
        for q in range(3):
            field.u[q][idx] = sg * v[q]
    return order, ghosts


def rk4(field, x, dt):
    k1 = field.at(x)
    k2 = field.at([x[q] + 0.5 * dt * k1[q] for q in range(3)])
    k3 = field.at([x[q] + 0.5 * dt * k2[q] for q in range(3)])
    k4 = field.at([x[q] + dt * k3[q] for q in range(3)])
    return [x[q] + dt / 6.0 * (k1[q] + 2 * k2[q] + 2 * k3[q] + k4[q]) for q in range(3)]


def seed_tracers(psi, inside, lo, hi, per_sign, rng):
    """per_sign random fluid points of each sign with |psi| >= 0.25 max, in the main cell of
    that sign (the one holding its extremum) when the grid has labels."""
    out = {1: [], -1: []}
    tries = 0
    while min(len(out[1]), len(out[-1])) < per_sign:
        tries += 1
        if tries > 10000 * per_sign:
            die("could not place tracers where |psi| >= 0.25 max |psi|")
        x = [rng.uniform(lo[q], hi[q]) for q in range(3)]
        if not inside(x):
            continue
        p = psi.at(x)
        sg = 1 if p > 0 else -1
        if abs(p) >= 0.25 * psi.max and len(out[sg]) < per_sign and \
                psi.label_at(x) == psi.main_label(sg):
            out[sg].append(x)
    return [(1, x) for x in out[1]] + [(-1, x) for x in out[-1]]


def track(field, psi, tracers, dt, T, walls, progress=False, paths=None, section=None):
    """Per tracer: (sign, psi0, psiT, crossing time or -1, turns, kicks): turns = the angle its
    (s, rho) sweeps about the centre of the cell it started in, in revolutions (so the paths
    are seen to circulate in the time given); kicks = the steps that ended outside the fluid
    and were put back (walls.project, a quarter of a grid spacing inside).
    paths: a list to fill with (tracer, sign, t, s, rho), about 1000 points per path.
    section: (e1, e2, list): the list gets (tracer, sign, t, s, rho) where a path crosses the
    half-plane of azimuth 0 about e3 (e1 there, toward e2 after), a Poincare section."""
    nstep = max(1, int(math.ceil(T / dt)))
    dt = T / nstep
    res = []
    cen = {1: psi.centre(1), -1: psi.centre(-1)}
    t0, every = time.time(), max(1, len(tracers) // 10)
    for m, (sg, x) in enumerate(tracers):
        if progress and m and m % every == 0:
            el = time.time() - t0
            sys.stderr.write("tracer_cells.py: %d/%d tracers, %.0f s, ETA %.0f s\n"
                             % (m, len(tracers), el, el * (len(tracers) - m) / m))
        p0, tc = psi.at(x), -1.0
        c = cen[sg]
        sp, rp = psi.coords(x)
        ang, turn = math.atan2(rp - c[1], sp - c[0]), 0.0
        keep, each, kicks = paths is not None, max(1, nstep // 1000), 0
        if keep:
            paths.append((m, sg, 0.0, sp, rp))
        if section:
            e1, e2, cut = section
            az = math.atan2(axc.dot(x, e2), axc.dot(x, e1))
        for n in range(nstep):
            xp = x
            x = rk4(field, x, dt)
            if not walls.inside(x):
                x = walls.project(x, 0.25 * field.h)
                kicks += 1
            sp, rp = psi.coords(x)
            if tc < 0 and sg * axc.bilinear(psi.s, psi.rho, psi.f, sp, rp) <= -0.1 * psi.max:
                tc = (n + 1) * dt
            a = math.atan2(rp - c[1], sp - c[0])
            turn += (a - ang + math.pi) % (2 * math.pi) - math.pi
            ang = a
            if keep and ((n + 1) % each == 0 or n + 1 == nstep):
                paths.append((m, sg, (n + 1) * dt, sp, rp))
            if section:
                azp, az = az, math.atan2(axc.dot(x, e2), axc.dot(x, e1))
                if azp < 0 <= az and az - azp < math.pi:  # through azimuth 0, not across pi
                    f = -azp / (az - azp)
                    sc, rc = psi.coords([xp[q] + f * (x[q] - xp[q]) for q in range(3)])
                    cut.append((m, sg, (n + f) * dt, sc, rc))
        res.append((sg, p0, psi.at(x), tc, abs(turn) / (2 * math.pi), kicks))
    return res, dt


def report(res, T, dt, psi_max):
    print("dt = %.6g" % dt)
    print("T = %.6g" % T)
    for name, sel in (("all", (1, -1)), ("pos", (1,)), ("neg", (-1,))):
        rows = [r for r in res if r[0] in sel]
        for frac, tag in ((0.125, "T/8"), (0.25, "T/4"), (0.5, "T/2"), (1.0, "T")):
            k = sum(1 for r in rows if 0 <= r[3] <= frac * T * (1 + 1e-12))
            line = "crossed_%s.%s = %d/%d" % (name, tag, k, len(rows))
            if frac == 1.0:
                lo, hi = wilson(k, len(rows))
                lo, hi = max(0.0, lo), min(1.0, hi)
                line += " = %.3f [%.3f, %.3f]" % (k / float(len(rows)), lo, hi)
            print(line)
    nstep = max(1, int(round(T / dt)))
    kicked = sum(1 for r in res if r[5] > 0)
    print("put_back: %d of %d tracers, %.3g of all steps" % (kicked, len(res), sum(r[5] for r in res) / float(nstep * len(res))))
    turns = sorted(r[4] for r in res if r[3] < 0)  # of those that stayed in their cell
    if turns:
        print("turns_median = %.3g" % turns[len(turns) // 2])
        print("turns_min = %.3g" % turns[0])
    stay = sorted(abs(r[2] - r[1]) / psi_max for r in res if r[3] < 0)
    if stay:
        print("psi_drift_median = %.4g" % stay[len(stay) // 2])
        print("psi_drift_max = %.4g" % stay[-1])


def write_rows(path, res):
    with open(path, "w") as f:
        f.write("sign,psi0,psiT,t_cross,turns,put_back\n")
        for r in res:
            f.write("%d,%.6g,%.6g,%.6g,%.4g,%d\n" % r)


def same_checkpoint(err, t):
    """Stop unless `skein sample`'s report (err) names the checkpoint at time t."""
    m = re.search(r"at t = ([-0-9.eE+]+)", err)
    if not m or float(m.group(1)) != t:
        die("skein sample read another checkpoint (%s) than the first call (t = %.10g): "
            "run this tool on a stopped run" % (m.group(1) if m else "no time", t))


def run_tool(a):
    semi, nucleus = axc.geometry(a.run)
    d = tempfile.mkdtemp()
    try:
        t = axc.checkpoint_time(a.skein, a.run, semi, nucleus, d)
        e3 = axc.unit(axc.omega_at(a.run, t))
        # the cells of the same checkpoint about the same axis (so the frames cannot differ)
        g = os.path.join(d, "grid.csv")
        cmd = [sys.executable, os.path.join(os.path.dirname(os.path.realpath(__file__)),
                                            "carpet_axis_cells.py"), a.run, "--skein", a.skein,
               "--axis=%.17g,%.17g,%.17g" % tuple(e3), "--ns", str(a.ns), "--nr", str(a.nr),
               "--naz", str(a.naz), "-o", g]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            die("carpet_axis_cells.py: %s" % p.stderr.strip())
        psi = read_grid(g, e3)
        if a.grid:
            with open(a.grid, "w") as f:
                f.write(open(g).read())

        walls = Walls(semi, nucleus)
        fluid = walls.inside
        n = [int(math.ceil(2 * semi[q] / a.h)) + 3 for q in range(3)]
        lo = [-0.5 * (n[q] - 1) * a.h for q in range(3)]
        field = Field(lo, a.h, n)
        def u_at(pts):
            with open(os.path.join(d, "p.csv"), "w") as f:
                f.write("x,y,z\n")
                for x in pts:
                    f.write("%.17g,%.17g,%.17g\n" % tuple(x))
            same_checkpoint(axc.sample(a.skein, a.run, os.path.join(d, "p.csv"),
                                       os.path.join(d, "o.csv")), t)
            vals = [ln for ln in open(os.path.join(d, "o.csv")).read().split("\n")[1:] if ln]
            if len(vals) != len(pts):
                die("skein sample gave %d rows for %d points" % (len(vals), len(pts)))
            return [[float(c) for c in ln.split(",")[3:6]] for ln in vals]
        order, ghosts = fill(field, walls, u_at)
        # the grid of psi was sampled between the first call and these: a checkpoint written
        # meanwhile would put psi and the flow at different times
        if axc.checkpoint_time(a.skein, a.run, semi, nucleus, d) != t:
            die("%s wrote a new checkpoint while it was being sampled (at t = %.10g first): "
                "run this tool on a stopped run" % (a.run, t))
        if not order:
            die("no grid node of spacing --h %g is inside the fluid" % a.h)
    finally:
        for f in os.listdir(d):
            os.remove(os.path.join(d, f))
        os.rmdir(d)
    umax = max(math.sqrt(field.u[0][m] ** 2 + field.u[1][m] ** 2 + field.u[2][m] ** 2)
               for m in order)
    if umax == 0.0:
        die("the sampled flow is zero everywhere")
    rc = psi.strongest_rho()
    turnover = 2 * math.pi * rc / (psi.max / (rc * rc))
    T = a.time if a.time else 4 * turnover
    rng = random.Random(a.seed)
    tr = seed_tracers(psi, fluid, [-v for v in semi], semi, a.tracers, rng)
    paths = [] if a.paths else None
    e1, e2, _ = axc.frame_of(e3, nucleus[0] if nucleus else [1.0, 0.0, 0.0])
    cut = (e1, e2, []) if a.section else None
    res, dt = track(field, psi, tr, 0.25 * a.h / umax, T, walls, progress=True, paths=paths,
                    section=cut)
    print("t = %.10g" % t)
    print("ghost_nodes = %d" % len(ghosts))
    print("axis = %.6f %.6f %.6f" % tuple(e3))
    print("grid_h = %.6g" % a.h)
    print("max_abs_u = %.6g" % umax)
    print("max_abs_psi = %.6g" % psi.max)
    print("turnover_scale = %.6g" % turnover)
    report(res, T, dt, psi.max)
    if a.o:
        write_rows(a.o, res)
    for name, rows in ((a.paths, paths), (a.section, cut[2] if cut else None)):
        if name:
            with open(name, "w") as f:
                f.write("tracer,sign,t,s,rho\n")
                for r in rows:
                    f.write("%d,%d,%.6g,%.5g,%.5g\n" % r)


def selftest():
    """carpet_axis_cells.py's closed-form flow (psi = rho^2 s q^2, q = 1 - s^2 - rho^2 in the
    unit sphere, swirl 0.3 rho q, about a tilted axis): psi is constant on its paths. Plus
    eps e1 x x (a rigid rotation about a transverse axis, tangential on the sphere), paths leave
    their cell."""
    axis = axc.unit([math.cos(math.radians(35)), 0.0, math.sin(math.radians(35))])
    f1, f2, f3 = axc.frame_of(axis, [0.6, 0.0, 0.22])

    def u_of(x, eps):
        s = axc.dot(x, f3)
        a, b = axc.dot(x, f1), axc.dot(x, f2)
        r = math.hypot(a, b)
        q = 1 - s * s - r * r
        if q <= 0:
            return (0.0, 0.0, 0.0)
        us = 2 * s * q * q - 4 * r * r * s * q
        ur = -r * (q * q - 4 * s * s * q)
        up = 0.3 * r * q
        er = [(a * f1[i] + b * f2[i]) / r for i in range(3)] if r > 0 else [0, 0, 0]
        ep = axc.cross(f3, er)
        rot = axc.cross(f1, x)
        return tuple(us * f3[i] + ur * er[i] + up * ep[i] + eps * rot[i] for i in range(3))

    ns, nr = 80, 40
    s = [-1 + (i + 0.5) * 2.0 / ns for i in range(ns)]
    rho = [j / float(nr) for j in range(nr + 1)]
    f = [[(r * r * si * (1 - si * si - r * r) ** 2 if si * si + r * r < 1 else 0.0) for r in rho]
         for si in s]
    psi = Psi(s, rho, f, f3)
    h = 0.04
    n = [int(math.ceil(2 / h)) + 3] * 3
    lo = [-0.5 * (n[0] - 1) * h] * 3
    ok = True
    rng = random.Random(1)
    tr = seed_tracers(psi, lambda x: axc.dot(x, x) < 1, [-1] * 3, [1] * 3, 20, rng)
    for eps, want in ((0.0, 0), (0.3, 1)):
        field = Field(lo, h, n)
        walls = Walls([1.0] * 3, None)
        order, ghosts = fill(field, walls, lambda pts: [u_of(x, eps) for x in pts])
        umax = max(math.sqrt(sum(field.u[q][m] ** 2 for q in range(3))) for m in order)
        res, dt = track(field, psi, tr, 0.25 * h / umax, 12.0, walls)
        k = sum(1 for r in res if r[3] >= 0)
        drift = sorted(abs(r[2] - r[1]) / psi.max for r in res)
        turns = sorted(r[4] for r in res)
        out = sum(r[5] for r in res)
        print("eps = %g: crossed %d/%d, median psi drift %.3g, turns median %.3g least %.3g, "
              "%d steps put back" % (eps, k, len(res), drift[len(drift) // 2], turns[len(turns) // 2],
                              turns[0], out))
        ok &= out == 0
        ok &= (k == 0 and drift[len(drift) // 2] < 0.01 and turns[0] > 1) if not want \
            else k >= len(res) // 4
    print("selftest %s" % ("ok" if ok else "FAILED"))
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", nargs="?")
    ap.add_argument("--grid")
    ap.add_argument("--ns", type=int, default=64)
    ap.add_argument("--nr", type=int, default=48)
    ap.add_argument("--naz", type=int, default=64)
    ap.add_argument("--skein", default=os.environ.get("SKEIN_MAIN", "build/skein"))
    ap.add_argument("--h", type=float, default=0.1)
    ap.add_argument("--tracers", type=int, default=100)
    ap.add_argument("--time", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("-o")
    ap.add_argument("--paths")
    ap.add_argument("--section")
    ap.add_argument("--selftest", action="store_true")
    a = ap.parse_args()
    if a.selftest:
        sys.exit(selftest())
    if not a.run:
        die("RUN_DIR missing")
    if not (a.h > 0 and math.isfinite(a.h)) or a.tracers < 1 or \
            not (a.time >= 0 and math.isfinite(a.time)) or min(a.ns, a.nr, a.naz) < 4:
        die("--h > 0, --tracers >= 1, a finite --time >= 0 (0: four turnover scales) and "
            "--ns, --nr, --naz >= 4 expected")
    run_tool(a)


if __name__ == "__main__":
    main()
