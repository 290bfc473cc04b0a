#!/usr/bin/env python3
"""Tilt and turn of the paper-scale spheroid's rotation axis (docs/results.md section 3).

From the run's series (default docs/data/ooc3000_ar2_series.csv): every `--every` time units,
phi (the angle of Omega to the long axis x, the series' phi_deg column), the azimuth of Omega's
transverse part, atan2(omega_z, omega_y) in degrees and unwrapped, and the rates of both
since the previous printed row. An azimuth that keeps turning while phi grows is a precession
of the axis about x, not a tilt in one fixed plane.

usage: python3 docs/data/ooc3000_ar2_precession.py [series.csv] [--every=20]
"""
import csv
import math
import sys


def main(argv):
    path = "docs/data/ooc3000_ar2_series.csv"
    every = 20.0
    for a in argv:
        if a.startswith("--every="):
            every = float(a.split("=", 1)[1])
        else:
            path = a
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    print("# %s: t, phi (deg), azimuth of (omega_y, omega_z) (deg, unwrapped), "
          "abs(Omega), dphi/dt and dazimuth/dt since the previous row (deg per unit time)" % path)
    print("%8s %7s %9s %10s %9s %9s" % ("t", "phi", "azimuth", "abs(Omega)", "dphi/dt", "daz/dt"))
    last = None
    prev_az = None
    turn = 0.0
    next_t = 0.0
    for r in rows:
        t = float(r["t"])
        ox, oy, oz = float(r["omega_x"]), float(r["omega_y"]), float(r["omega_z"])
        az = math.degrees(math.atan2(oz, oy))
        if prev_az is not None:
            d = az + turn - prev_az
            turn -= 360.0 * round(d / 360.0)
        az += turn
        prev_az = az
        if t + 1e-9 < next_t:
            continue
        next_t = t + every
        phi = float(r["phi_deg"])
        w = math.sqrt(ox * ox + oy * oy + oz * oz)
        if last:
            dt = t - last[0]
            rates = "%9.4f %9.3f" % ((phi - last[1]) / dt, (az - last[2]) / dt)
        else:
            rates = "%9s %9s" % ("-", "-")
        print("%8.1f %7.2f %9.2f %10.3e %s" % (t, phi, az, w, rates))
        last = (t, phi, az)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
