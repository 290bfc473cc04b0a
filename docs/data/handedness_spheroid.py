#!/usr/bin/env python3
"""Summary of docs/data/handedness_spheroid.csv (issue 21): per placement the fraction of twisters
turning clockwise seen from +x (omega_long < 0) with a 95% Wilson interval; for spiral_random
also by the lattice's hand (lattice_mirror), which tests whether the golden spiral's chirality
sets the sense; phi at the end. Usage: python3 docs/data/handedness_spheroid.py [CSV]"""
import csv, math, os, sys


def wilson(k, n, z=1.96):
    if n == 0:
        return float("nan"), float("nan")
    p, den = k / n, 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return c - h, c + h


def line(label, rows):
    n = len(rows)
    k = sum(1 for r in rows if int(r["sign"]) < 0)
    lo, hi = wilson(k, n)
    phis = sorted(float(r["phi_end"]) for r in rows)
    med = phis[len(phis) // 2] if phis else float("nan")
    print("| %s | %d | %d | %.3f | [%.3f, %.3f] | %.1f | %d |" % (label, n, k, k / n if n else float("nan"), lo, hi,
                                                            med, sum(1 for p in phis if p > 10)))


path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                           "handedness_spheroid.csv")
rows = [r for r in csv.DictReader(open(path)) if int(r["sign"]) != 0]
print("| placement | twisters | clockwise | fraction | 95% Wilson | median phi_end (deg) | phi_end > 10 deg |")
print("|---|--:|--:|--:|---|--:|--:|")
for p in ("random", "spiral_random"):
    line(p, [r for r in rows if r["placement"] == p])
for m in ("0", "1"):
    line("spiral_random, lattice_mirror %s" % m, [r for r in rows if r["placement"] == "spiral_random" and r["lattice_mirror"] == m])
line("both placements", rows)
