#!/usr/bin/env python3
"""docs/data/spheroid_ar1.5.csv (the table of docs/results.md section 3) from the plain run's
series (series_plain_1500.csv: docs/examples/spheroid_ar1.5.ini with frames and flow slices
off, which do not change the dynamics).
usage: python3 docs/data/wall_study_ar1.5/table.py > docs/data/spheroid_ar1.5.csv"""
import csv, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
TIMES = [100, 200, 300, 400, 500, 600, 700, 800, 1000, 1200, 1500]
with open(os.path.join(HERE, "series_plain_1500.csv")) as f:
    rows = {round(float(r["t"]), 6): r for r in csv.DictReader(f)}
print("t,phi_deg,energy,omega_abs,rigid_fraction")
for t in TIMES:
    r = rows[t]
    om = math.sqrt(sum(float(r["omega_" + a]) ** 2 for a in "xyz"))
    print("%d,%.2f,%.4f,%.3e,%.3f" % (t, float(r["phi_deg"]), float(r["energy"]), om,
                                     float(r["rigid_fraction"])))
