#!/usr/bin/env python3
"""Wall-resolution study of the AR 1.5 spheroid relaxation (issue 13): docs/examples/
spheroid_ar1.5.ini with near_wall = on at 1500 (the example's) and 3000 wall nodes, and the
plain path at 1500, one thread each, t = 0..1500. Prints phi, energy, abs(Omega) and the rigid
fraction every 100 time units with the relative differences from near_3000, and the
least-squares decay time lambda of ln phi over t = 200..1400 (as docs/results.md section 3).
usage: python3 docs/data/wall_study_ar1.5/summarize.py   (reads series_*.csv beside it)"""
import csv, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
RUNS = ["near_1500", "near_3000", "plain_1500"]
REF = "near_3000"


def load(name):
    path = os.path.join(HERE, "series_%s.csv" % name)
    if not os.path.exists(path):
        return None
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            om = math.sqrt(sum(float(r["omega_" + a]) ** 2 for a in "xyz"))
            out[round(float(r["t"]), 6)] = {"phi": float(r["phi_deg"]),
                                            "energy": float(r["energy"]), "omega": om,
                                            "rigid": float(r["rigid_fraction"])}
    return out


def decay_time(d):
    ts = [t for t in sorted(d) if 200 <= t <= 1400 and d[t]["phi"] > 0]
    ys = [math.log(d[t]["phi"]) for t in ts]
    n = len(ts)
    mt, my = sum(ts) / n, sum(ys) / n
    sxx = sum((t - mt) ** 2 for t in ts)
    b = sum((t - mt) * (y - my) for t, y in zip(ts, ys)) / sxx
    res = [y - (my + b * (t - mt)) for t, y in zip(ts, ys)]
    s2 = sum(r * r for r in res) / (n - 2)
    se = math.sqrt(s2 / sxx)
    return -1.0 / b, se / (b * b), math.sqrt(sum(r * r for r in res) / n)


data = {n: load(n) for n in RUNS}
ref = data[REF]
keys = ["phi", "energy", "omega", "rigid"]
print("# t, run, phi_deg, energy, abs(Omega), rigid_fraction; relative differences from %s" % REF)
worst = {n: [0.0] * 4 for n in RUNS}
for t in sorted(ref):
    for n in RUNS:
        d = data[n]
        if not d or t not in d:
            continue
        v = d[t]
        rel = [v[k] / ref[t][k] - 1.0 for k in keys]
        if t >= 100:
            worst[n] = [max(abs(a), b) for a, b in zip(rel, worst[n])]
        if t % 100 == 0:
            print("%5g %-10s %8.4f %.6e %.6e %.6e   rel %+.2e %+.2e %+.2e %+.2e" %
                  ((t, n) + tuple(v[k] for k in keys) + tuple(rel)))
print("# max over the output times t = 100..1500 of abs(relative difference) from %s: "
      "phi, energy, abs(Omega), rigid_fraction" % REF)
for n in RUNS:
    if data[n] and n != REF:
        print("# %-10s %.1e %.1e %.1e %.1e" % ((n,) + tuple(worst[n])))
print("# lambda from ln phi over t = 200..1400 (least squares): value, standard error, rms "
      "residual of ln phi")
for n in RUNS:
    if data[n]:
        print("# %-10s %.1f %.1f %.3f" % ((n,) + decay_time(data[n])))
