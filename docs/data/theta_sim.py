#!/usr/bin/env python3
"""Issue 21 item 2: the flow angle theta of the AR 1.5 spheroid twisters as the microscope sees it.

Per seed and placement: the handedness cell (docs/data/handedness_spheroid.ini) is run to t = 400
(--t-final), its flow at the end is sampled with `skein sample` on a lattice filling a cortical
slab at the +z side (the coverslip side: z from c - depth to the wall), the cell and the flow
are scaled to microns of an experiment-sized cell (--scale um per model unit, model time =
seconds), and
`skein synth --flow csv:` makes a confocal movie of tracers advected in that slab, which
`skein track` tracks into theta (track summary.txt). Beside it:
  theta_flow:  the same vector-mean angle from the sampled flow itself (lattice points inside the
               0.75 window of the slab floor's cross-section, the window track uses), the ground
               truth of what tracking adds;
  theta_rigid: atan(|omega_x| / |omega_y|), the mean slab angle of a rigid rotation with the run's
               Omega (series.csv at the end): the in-plane flow of v = Omega x r at height h is
               (omega_y h, -omega_x h) plus terms odd in x, y;
  phi:         the rotation axis to the long axis x (series.csv phi_deg), elev: the axis out of the
               slab plane, asin(|omega_z| / |Omega|);
  sign_omega_x: the run's handedness (the sense about the posterior-pointing long axis +x), which
               handedness_track should give (0 = undefined by track's three-standard-error rule).
Writes docs/data/theta_sim.csv (one row per run).

Usage: python3 docs/data/theta_sim.py --skein build/skein --work DIR [--seeds 1-10]
       [--placements random,spiral_random] [--t-final 400] [-o docs/data/theta_sim.csv]
       python3 docs/data/theta_sim.py --table docs/data/theta_sim.csv   (the results.md table)
Runs are kept in DIR (a run already at t_final is not rerun, one that stopped earlier is
resumed). One run at a time, one thread.
"""
import argparse, csv, math, os, re, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
A, B, C = 2.5855, 1.7237, 1.7237   # handedness_spheroid.ini [periphery] axes (model um)


def seeds_arg(s):
    out = []
    for part in s.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def run(cmd, log):
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        subprocess.run(cmd, check=True, stdout=f, stderr=f)


def last_row(series):
    rows = list(csv.DictReader(open(series)))
    return rows[-1]


def summary(path):
    """The results.md table from theta_sim.csv: per placement and for all runs."""
    rows = list(csv.DictReader(open(path)))
    med = lambda v: sorted(v)[len(v) // 2] if len(v) % 2 else 0.5 * sum(sorted(v)[len(v) // 2 - 1:len(v) // 2 + 1])
    print("| placement | runs | median theta_track | median theta_flow | theta_track >= 75 | theta_track >= 60 "
          "| mean abs(track - flow) | max abs(track - flow) | median phi | handedness right / undefined / wrong |")
    print("|---|--:|--:|--:|--:|--:|--:|--:|--:|---|")
    for pl in ("random", "spiral_random", None):
        rs = [r for r in rows if pl is None or r["placement"] == pl]
        if not rs:
            continue
        tt = [float(r["theta_track"]) for r in rs]
        tf = [float(r["theta_flow"]) for r in rs]
        dd = [abs(x - y) for x, y in zip(tt, tf)]
        hs = [(int(r["handedness_track"]), int(r["sign_omega_x"])) for r in rs]
        print("| %s | %d | %.1f | %.1f | %d | %d | %.1f | %.1f | %.1f | %d / %d / %d |" % (
            pl or "both", len(rs), med(tt), med(tf), sum(t >= 75 for t in tt), sum(t >= 60 for t in tt),
            sum(dd) / len(dd), max(dd), med([float(r["phi"]) for r in rs]),
            sum(h == e for h, e in hs), sum(h == 0 for h, e in hs), sum(h == -e for h, e in hs)))


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--table":
        return summary(sys.argv[2])
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--skein", default="build/skein")
    ap.add_argument("--work", required=True)
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--placements", default="random,spiral_random")
    ap.add_argument("--scale", type=float, default=60.0 / A, help="um per model unit (default: long semi-axis 60 um)")
    ap.add_argument("--depth", type=float, default=0.2, help="slab depth / c (docs/results.md section 5: 0.2)")
    ap.add_argument("--spacing", type=float, default=0.06, help="sample lattice spacing (model um)")
    ap.add_argument("--tracers", type=int, default=300)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--t-final", type=float, default=400.0,
                    help="run to this t (a run in DIR that stopped earlier is continued with --resume)")
    ap.add_argument("-o", "--output", default=os.path.join(HERE, "theta_sim.csv"))
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    base = open(os.path.join(HERE, "handedness_spheroid.ini")).read()
    L = a.scale
    zf = C * (1 - a.depth)                      # slab floor (model um)
    # the sample lattice: the slab, strictly inside the wall (ellipsoidal radius < 0.985)
    pts = []
    h = a.spacing
    nx, ny = int(A / h) + 1, int(B / h) + 1
    for k in range(int((C - zf) / h) + 1):
        z = zf + (k + 0.5) * h
        for j in range(-ny, ny + 1):
            for i in range(-nx, nx + 1):
                x, y = i * h, j * h
                if (x / A) ** 2 + (y / B) ** 2 + (z / C) ** 2 < 0.985 ** 2:
                    pts.append((x, y, z))
    ptsf = os.path.join(a.work, "slab_points.csv")
    with open(ptsf, "w") as f:
        f.write("x,y,z\n")
        for p in pts:
            f.write("%.6f,%.6f,%.6f\n" % p)
    # the window of the slab floor's cross-section (what synth's outline and track's ellipse fit give)
    fa, fb = A * math.sqrt(1 - (zf / C) ** 2), B * math.sqrt(1 - (zf / C) ** 2)
    rows = []
    for pl in a.placements.split(","):
        for s in seeds_arg(a.seeds):
            d = os.path.join(a.work, "%s_%d" % (pl, s))
            log = d + ".log"
            ini = d + ".ini"
            text = re.sub(r"(?m)^seed = .*$", "seed = %d" % s, base)
            text = text.replace("[fibers]\n", "[fibers]\nplacement = %s\n" % pl)
            text = re.sub(r"(?m)^t_final = .*$", "t_final = %g" % a.t_final, text)
            open(ini, "w").write(text)
            series = os.path.join(d, "series.csv")
            t_have = float(last_row(series)["t"]) if os.path.exists(series) else -1.0
            if 0 < t_have < a.t_final - 1e-9 and os.path.exists(os.path.join(d, "checkpoint.skc")):
                run([a.skein, "run", ini, "-o", d, "--resume", "--quiet"], log)
            elif abs(t_have - a.t_final) > 1e-9:
                run([a.skein, "run", ini, "-o", d, "--force", "--quiet"], log)
            r = last_row(series)
            wx, wy, wz = float(r["omega_x"]), float(r["omega_y"]), float(r["omega_z"])
            wn = math.sqrt(wx * wx + wy * wy + wz * wz)
            flow = d + "_flow.csv"
            run([a.skein, "sample", d, "--points", ptsf, "-o", flow], log)
            fl = [tuple(float(v) for v in (q["x"], q["y"], q["z"], q["ux"], q["uy"], q["uz"]))
                  for q in csv.DictReader(open(flow))]
            s1 = s2 = sp = 0.0
            n = 0
            for x, y, z, u, v, w in fl:
                if z >= zf and (x / fa) ** 2 + (y / fb) ** 2 <= 0.75 ** 2:
                    s1 += u
                    s2 += v
                    sp += math.hypot(u, v)
                    n += 1
            theta_flow = math.degrees(math.atan2(abs(s2), abs(s1)))
            flum = d + "_flow_um.csv"
            with open(flum, "w") as f:
                f.write("x,y,z,ux,uy,uz\n")
                for q in fl:
                    f.write(",".join("%.9g" % (L * v) for v in q) + "\n")
            mov, outl, trk = d + "_movie.tif", d + "_outline.csv", d + "_track"
            run([a.skein, "synth", "-o", mov, "--boundary", outl, "--flow", "csv:" + flum,
                 "--cell", "%.6f,%.6f,%.6f" % (A * L, B * L, C * L), "--slab", "%.6f" % ((C - zf) * L),
                 "--tracers", str(a.tracers), "--frames", str(a.frames), "--seed", str(s)], log)
            post = re.search(r"at ([-0-9.]+),([-0-9.]+)", open(outl).readline())
            run([a.skein, "track", mov, "--radius", "1.0", "--threshold", "20", "--max-link", "2",
                 "--boundary", outl, "--posterior", "%s,%s" % post.groups(), "-o", trk], log)
            summ = {}
            for line in open(os.path.join(trk, "summary.txt")):
                k, eq, v = line.partition("=")
                if eq:
                    summ[k.strip()] = v.strip()
            row = {"seed": s, "placement": pl, "t": r["t"],
                   "theta_track": summ.get("theta_deg", summ.get("theta", "nan")),
                   "theta_flow": "%.2f" % theta_flow,
                   "theta_rigid": "%.2f" % math.degrees(math.atan2(abs(wx), abs(wy))),
                   "phi": "%.2f" % float(r["phi_deg"]),
                   "elev": "%.2f" % math.degrees(math.asin(abs(wz) / wn)),
                   "omega_x": "%.6g" % wx, "omega_y": "%.6g" % wy, "omega_z": "%.6g" % wz,
                   "handedness_track": summ.get("handedness", "nan").split()[0],
                   "sign_omega_x": "%+d" % (1 if wx > 0 else -1),
                   "speed_track_um_s": summ.get("speed_mean", "nan"),
                   "speed_flow_um_s": "%.4f" % (L * sp / max(n, 1)),
                   "boxes_kept": summ.get("boxes_kept", "nan").split()[0], "flow_points": n}
            rows.append(row)
            print(",".join(str(v) for v in row.values()), flush=True)
    with open(a.output, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    summary(a.output)


if __name__ == "__main__":
    sys.exit(main())
