#!/usr/bin/env python3
"""Issue 21 item 4: t(phi = 45) and a log-linear decay time of phi (points 0.5 < phi < 60 deg)
for the rotlet-kick and the perturbation-protocol series. Usage: python3 rotlet_kick_fit.py"""
import csv, math, os
HERE = os.path.dirname(os.path.realpath(__file__))
for name in ("perturb_ar1.8_t6.csv", "rotlet_kick_ar1.8.csv"):
    r = list(csv.DictReader(open(os.path.join(HERE, name))))
    T = [float(x["t"]) for x in r]
    P = [float(x["phi_deg"]) for x in r]
    t45 = next((T[i - 1] + (45 - P[i - 1]) / (P[i] - P[i - 1]) * (T[i] - T[i - 1])
                for i in range(1, len(P)) if P[i - 1] > 45 >= P[i]), float("nan"))
    pts = [(t, math.log(p)) for t, p in zip(T, P) if 0.5 < p < 60]
    lam = float("nan")
    if len(pts) > 3:
        mt = sum(a for a, _ in pts) / len(pts)
        ml = sum(b for _, b in pts) / len(pts)
        lam = -sum((a - mt) ** 2 for a, _ in pts) / sum((a - mt) * (b - ml) for a, b in pts)
    print("%s: phi(0) %.1f, phi(end) %.2f at t = %g, t(phi = 45) %.0f, lambda %.0f (%d points)" %
          (name, P[0], P[-1], T[-1], t45, lam, len(pts)))
