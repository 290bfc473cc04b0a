#!/usr/bin/env python3
"""Wall-resolution study of the demo twister from one common state (issue 13): the plain demo
run to t = 100 (base.ini) gives state100.skc; rf_600/1200/2400.ini continue it with
near_wall = on for 50 time units at 600 / 1200 / 2400 wall nodes. Starting all three from the
same twister removes the axis choice of the transient (which the runs from t = 0 make
differently at each resolution), so what is left is the wall-resolution error.
usage: python3 docs/data/wall_study/summarize_restart.py   (reads restart_series_*.csv beside it)"""
import csv, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
RUNS = ["600", "1200", "2400"]
REF = "2400"


def load(name):
    path = os.path.join(HERE, "restart_series_%s.csv" % name)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    out = {}
    for r in rows:
        om = math.sqrt(sum(float(r["omega_" + a]) ** 2 for a in "xyz"))
        out[round(float(r["t"]), 6)] = {"energy": float(r["energy"]), "omega": om,
                                        "rigid": float(r["rigid_fraction"]),
                                        "phi": float(r["phi_deg"])}
    return out


data = {n: load(n) for n in RUNS}
ref = data[REF]
keys = ["energy", "omega", "rigid"]
print("# t (from the common state at demo t = 100), wall nodes, energy, abs(Omega), "
      "rigid_fraction, phi_deg; relative difference from %s nodes (phi: deg)" % REF)
worst = {n: [0.0, 0.0, 0.0, 0.0] for n in RUNS}
for t in sorted(ref):
    for n in RUNS:
        v = data[n].get(t)
        if v is None:
            continue
        rel = [v[k] / ref[t][k] - 1.0 for k in keys]
        dphi = v["phi"] - ref[t]["phi"]
        if t >= 10:
            worst[n] = [max(abs(a), b) for a, b in zip(rel + [dphi], worst[n])]
        print("%5g %5s %.6e %.6e %.6e %8.3f   rel %+.2e %+.2e %+.2e  dphi %+.3f" %
              (t, n, v["energy"], v["omega"], v["rigid"], v["phi"], rel[0], rel[1], rel[2], dphi))
print("# max over t = 10..50 of abs(relative difference) from %s nodes: energy, abs(Omega), "
      "rigid_fraction, abs(dphi) deg" % REF)
for n in RUNS:
    if n != REF:
        print("# %5s nodes: %.1e %.1e %.1e %.3f" % ((n,) + tuple(worst[n])))
