#!/usr/bin/env python3
"""The fiber model with a nucleus against the same bed without one (docs/results.md section
"Fiber model with a nucleus"). usage: fibers_nucleus_table.py T NAME=RUN_DIR[:cx,cy,cz,a] ...
For each run: the series row at time T (|Omega|, phi, rigid fraction, elastic energy, nucleus
force and torque) and, from the flow frame at T (the 3-D lattice of [output] flow_slices),
the angle of Omega to the first run's Omega, the mean flow speed over the fluid points, over the +x and -x halves, and in the shell of
fluid within 0.6 of the nucleus sphere given after the colon (the same region is measured in
a run without a nucleus). Prints CSV."""
import csv, math, os, re, sys


def series_row(d, t):
    rows = list(csv.DictReader(open(os.path.join(d, "series.csv"))))
    for r in rows:
        if abs(float(r["t"]) - t) < 1e-9:
            return r, rows.index(r)
    raise SystemExit("%s: no row at t = %g" % (d, t))


def flow_frame(d, k):
    txt = open(os.path.join(d, "frames", "flow_%06d.vtp" % k)).read()
    pts = re.search(r'<Points>\s*<DataArray[^>]*>([^<]*)</DataArray>', txt).group(1).split()
    vel = re.search(r'Name="velocity"[^>]*>([^<]*)</DataArray>', txt).group(1).split()
    p = [tuple(map(float, pts[i:i + 3])) for i in range(0, len(pts), 3)]
    v = [tuple(map(float, vel[i:i + 3])) for i in range(0, len(vel), 3)]
    return p, v


def main():
    t = float(sys.argv[1])
    w = csv.writer(sys.stdout, lineterminator="\n")
    w.writerow(["run", "t", "omega_abs", "axis_to_first_deg", "phi_deg", "rigid_fraction", "energy", "mean_speed", "mean_speed_xpos",
                "mean_speed_xneg", "mean_speed_shell", "shell_points", "nucleus_fx", "nucleus_fy", "nucleus_fz",
                "nucleus_tx", "nucleus_ty", "nucleus_tz"])
    first = None
    for arg in sys.argv[2:]:
        name, rest = arg.split("=", 1)
        d, _, geo = rest.partition(":")
        c = list(map(float, geo.split(","))) if geo else [0, 0, 0, 0]
        r, k = series_row(d, t)
        p, v = flow_frame(d, k)
        s_all, s_pos, s_neg, s_sh = [], [], [], []
        for x, u in zip(p, v):
            g = math.dist(x, c[:3]) - c[3]
            if c[3] > 0 and g <= 0:
                continue  # inside the nucleus: not fluid
            s = math.sqrt(sum(q * q for q in u))
            s_all.append(s)
            (s_pos if x[0] > 0 else s_neg).append(s)
            if c[3] > 0 and g < 0.6:
                s_sh.append(s)
        mean = lambda a: sum(a) / len(a) if a else float("nan")
        o3 = [float(r[q]) for q in ("omega_x", "omega_y", "omega_z")]
        om = math.sqrt(sum(q * q for q in o3))
        first = first or o3
        ang = math.degrees(math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(o3, first)) /
                                                      (om * math.sqrt(sum(q * q for q in first)))))))
        nf = [r.get(q, "nan") for q in ("nucleus_fx", "nucleus_fy", "nucleus_fz", "nucleus_tx", "nucleus_ty",
                                         "nucleus_tz")]
        w.writerow([name, t, "%.6g" % om, "%.3g" % ang, "%.4g" % float(r["phi_deg"]), "%.4g" % float(r["rigid_fraction"]),
                    "%.6g" % float(r["energy"]), "%.5g" % mean(s_all), "%.5g" % mean(s_pos), "%.5g" % mean(s_neg),
                    "%.5g" % mean(s_sh), len(s_sh)] + ["%.4g" % float(q) for q in nf])


main()
