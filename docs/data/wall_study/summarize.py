#!/usr/bin/env python3
"""Wall-resolution study of the demo twister (issue 13): energy, abs(Omega), rigid fraction and
phi at the output times t >= 100 of each run, relative to the near-wall run at 2400 wall nodes.
usage: python3 docs/data/wall_study/summarize.py   (reads series_*.csv beside it)"""
import csv, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
RUNS = ["near_600", "near_1200", "near_2400", "plain_1200"]
REF = "near_2400"


def load(name):
    path = os.path.join(HERE, "series_%s.csv" % name)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    out = {}
    for r in rows:
        t = float(r["t"])
        om = math.sqrt(sum(float(r["omega_" + a]) ** 2 for a in "xyz"))
        out[round(t, 6)] = {"energy": float(r["energy"]), "omega": om,
                            "rigid": float(r["rigid_fraction"]), "phi": float(r["phi_deg"])}
    return out


data = {n: load(n) for n in RUNS}
ref = data[REF]
keys = ["energy", "omega", "rigid", "phi"]
print("# t, run, energy, abs(Omega), rigid_fraction, phi_deg; rel. difference from %s "
      "(phi: difference in deg)" % REF)
for t in sorted(ref or {}):
    if t < 100:
        continue
    for n in RUNS:
        d = data[n]
        if not d or t not in d:
            continue
        v = d[t]
        rel = ["%+.2e" % (v[k] / ref[t][k] - 1.0) for k in keys[:3]]
        print("%5g %-10s %.6e %.6e %.6e %8.3f   rel %s %s %s  dphi %+.3f" %
              (t, n, v["energy"], v["omega"], v["rigid"], v["phi"], rel[0], rel[1], rel[2],
               v["phi"] - ref[t]["phi"]))
