#!/usr/bin/env python3
"""Issue 15, the long-axis question: where the twister's axis starts and ends, per seed.

Reads RUNS/seed<S>_t<T>/series.csv of docs/data/carpet_bie_emergent_seeds.sh and prints
  --summary: one row per run: the seeded axis a of the initial l = 1 swirl (the first two draws
    of the seed's LCG, as core/carpet/carpet_geom.c skein_carpet_set_polarity makes them), its
    angle to the long axis x, the axis of Omega at t = 0, 6 and the end (angle phi to x and
    azimuth psi about x, with the sign of Omega chosen so that Omega . a >= 0), and the angle
    between the final axis and a;
  --series (default): seed, t_final, t, phi_deg, |Omega|, Omega_x, Omega_y, Omega_z, rigid_fraction.
Usage: python3 docs/data/carpet_bie_emergent_seeds.py RUNS [--summary]"""
import csv, glob, math, os, re, sys

M64 = (1 << 64) - 1


def seeded_axis(seed):
    s = (0x9E3779B97F4A7C15 ^ seed) & M64
    out = []
    for _ in range(2):
        s = (s * 6364136223846793005 + 1442695040888963407) & M64
        out.append((s >> 11) / 9007199254740992.0)
    u, ph = 2.0 * out[0] - 1.0, 2.0 * math.pi * out[1]
    r = math.sqrt(1.0 - u * u)
    return (r * math.cos(ph), r * math.sin(ph), u)


def angles(w, a):
    if sum(wi * ai for wi, ai in zip(w, a)) < 0:
        w = [-v for v in w]
    n = math.sqrt(sum(v * v for v in w))
    phi = math.degrees(math.acos(min(1.0, abs(w[0]) / n)))
    psi = math.degrees(math.atan2(w[2], w[1]))
    return w, n, phi, psi


def angle_between(u, v):
    c = abs(sum(a * b for a, b in zip(u, v))) / math.sqrt(sum(a * a for a in u) * sum(b * b for b in v))
    return math.degrees(math.acos(min(1.0, c)))


def main():
    runs, summary = sys.argv[1], "--summary" in sys.argv
    rows = []
    for d in sorted(glob.glob(os.path.join(runs, "seed*_t*"))):
        m = re.match(r"seed(\d+)_t(\d+)$", os.path.basename(d))
        if not m or not os.path.isfile(os.path.join(d, "series.csv")):
            continue
        seed, tf = int(m.group(1)), int(m.group(2))
        with open(os.path.join(d, "series.csv")) as f:
            ser = list(csv.DictReader(f))
        rows.append((seed, tf, ser))
    rows.sort(key=lambda r: (r[1], r[0]))
    if not summary:
        print("seed,t_final,t,phi_deg,omega_abs,omega_x,omega_y,omega_z,rigid_fraction")
        for seed, tf, ser in rows:
            for r in ser:
                print("%d,%d,%g,%.4f,%.5f,%.5f,%.5f,%.5f,%.4f" % (seed, tf, float(r["t"]), float(r["phi_deg"]),
                      math.sqrt(sum(float(r["omega_" + c]) ** 2 for c in "xyz")), float(r["omega_x"]),
                      float(r["omega_y"]), float(r["omega_z"]), float(r["rigid_fraction"])))
        return
    print("seed,t_final,seed_axis_phi,seed_axis_psi,phi_t0,psi_t0,phi_t6,psi_t6,phi_end,psi_end,omega_end,"
          "rigid_end,end_to_seed_axis_deg")
    pairs = {}
    for seed, tf, ser in rows:
        a = seeded_axis(seed)
        _, _, pa, sa = angles(list(a), a)
        def at(t):
            r = min(ser, key=lambda q: abs(float(q["t"]) - t))
            return [float(r["omega_" + c]) for c in "xyz"], float(r["rigid_fraction"])
        w0, _ = at(0.0)
        w6, _ = at(6.0)
        we, rig = at(float(ser[-1]["t"]))
        _, _, p0, s0 = angles(w0, a)
        _, _, p6, s6 = angles(w6, a)
        we2, ne, pe, se = angles(we, a)
        print("%d,%d,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.3f,%.3f,%.1f" % (seed, tf, pa, sa, p0, s0, p6, s6, pe, se,
              ne, rig, angle_between(we2, a)))
        pairs.setdefault(tf, []).append((pa, pe))
    for tf, pr in sorted(pairs.items()):
        if len(pr) < 4:  # a correlation of fewer seeds says little
            continue
        n = len(pr)
        mx, my = sum(p[0] for p in pr) / n, sum(p[1] for p in pr) / n
        sxy = sum((p[0] - mx) * (p[1] - my) for p in pr)
        sxx, syy = sum((p[0] - mx) ** 2 for p in pr), sum((p[1] - my) ** 2 for p in pr)
        print("# t_final %d: %d seeds, Pearson r(seed_axis_phi, phi_end) = %.3f" % (tf, n, sxy / math.sqrt(sxx * syy)))


if __name__ == "__main__":
    main()
