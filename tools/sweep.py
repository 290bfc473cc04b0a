#!/usr/bin/env python3
"""Geometry experiments with skein (python3 standard library only). See docs/analysis.md.

  sweep.py spinup     --config SPHERE.ini --seeds 1,2,3 --out DIR
      one sphere run per seed (DIR/sphere_s<seed>), each analysed (skein analyze).
  sweep.py aspect     --bases DIR/sphere_s1,... --aspects 1.2,1.4,1.6,1.8,2.0,2.2 \\
                      --t-final T [--output-interval DT] --out DIR
      the perturbation protocol: for every base (a finished sphere run = one seed) and aspect
      ratio, skein perturb -> skein run -> skein analyze; collects DIR/aspect_sweep.csv
      (aspect, seed, fitted lambda +- se, phi at the start and end, final energy) and
      DIR/aspect_summary.csv (per aspect ratio: mean lambda, its standard error over seeds,
      mean final energy).
  sweep.py handedness --config CELL.ini --seeds 1-40 --out DIR [--placement P]
      many seeds (sphere or spheroid; x is the lattice's pole axis and a spheroid's long axis);
      the sign of the final omega_x (clockwise seen from +x when negative) and the fraction
      clockwise with a 95% Wilson score interval. --placement sets [fibers] placement;
      DIR/handedness.csv has seed,placement,aspect,omega_long,sign (+ per-run extras).
  sweep.py plot       --dir DIR
      SVG figures of an aspect sweep: phi(t) and E(t) per aspect ratio, lambda and t(phi = 45)
      against aspect ratio, final energy against aspect ratio.

Every step is a plain skein command, printed before it runs, so any single run can be
redone by hand. --skein PATH selects the driver (default: build/skein next to this script).
"""
import argparse, csv, math, os, re, shutil, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from svgplot import line_plot as svg_plot  # noqa: E402 (shared with figures.py)

HERE = os.path.dirname(os.path.realpath(__file__))


def run(cmd, log=None):
    print("+ " + " ".join(cmd), flush=True)
    with open(log, "w") if log else open(os.devnull, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        raise SystemExit("command failed (exit %d): %s%s" % (r.returncode, " ".join(cmd), (" (log %s)" % log) if log else ""))


def seeds_of(text):
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        elif part:
            out.append(int(part))
    return out


def set_keys(ini_text, section, values):
    """Set key = value in [section] of an INI text (added at the section end if absent)."""
    lines = ini_text.splitlines()
    out, cur, seen = [], None, set()
    for i, line in enumerate(lines):
        m = re.match(r"\s*\[(\w+)\]", line)
        if m:
            if cur == section:
                out += ["%s = %s" % (k, v) for k, v in values.items() if k not in seen]
            cur = m.group(1)
        elif cur == section:
            km = re.match(r"\s*(\w+)\s*=", line)
            if km and km.group(1) in values:
                line = "%s = %s" % (km.group(1), values[km.group(1)])
                seen.add(km.group(1))
        out.append(line)
    if cur == section:
        out += ["%s = %s" % (k, v) for k, v in values.items() if k not in seen]
    elif section not in [re.match(r"\s*\[(\w+)\]", l).group(1) for l in lines if re.match(r"\s*\[(\w+)\]", l)]:
        out += ["[%s]" % section] + ["%s = %s" % (k, v) for k, v in values.items()]
    return "\n".join(out) + "\n"


def summary(run_dir):
    d = {}
    with open(os.path.join(run_dir, "analysis_summary.txt")) as f:
        for line in f:
            if "=" in line:
                k, v = line.split("=", 1)
                d[k.strip()] = v.strip()
    return d


def series(run_dir):
    with open(os.path.join(run_dir, "series.csv")) as f:
        return list(csv.DictReader(f))


def wilson(k, n, z=1.96):
    if n == 0:
        return float("nan"), float("nan")
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return c - h, c + h


def sphere_runs(args, skein):
    cfg = open(args.config).read()
    os.makedirs(args.out, exist_ok=True)
    dirs = []
    for s in seeds_of(args.seeds):
        ini = os.path.join(args.out, "sphere_s%d.ini" % s)
        out = os.path.join(args.out, "sphere_s%d" % s)
        extra = {"seed": s}
        if args.t_final:
            extra["t_final"] = args.t_final
        text = set_keys(cfg, "run", extra)
        if getattr(args, "placement", None):
            text = set_keys(text, "fibers", {"placement": args.placement})
        open(ini, "w").write(text)
        if not os.path.exists(os.path.join(out, "series.csv")) or args.force:
            run([skein, "run", ini, "-o", out, "--quiet", "--force"], out + ".log")
        run([skein, "analyze", out, "--quiet", "--no-vtp"])
        dirs.append((s, out))
    return dirs


def cmd_spinup(args, skein):
    for s, out in sphere_runs(args, skein):
        sm = summary(out)
        print("seed %d: steady state from t = %s, final energy %s, final omega %s" %
              (s, sm.get("steady_state_t"), sm.get("final_energy"), sm.get("final_omega")))


def ini_value(text, section, key, default=None):
    cur = None
    for line in text.splitlines():
        m = re.match(r"\s*\[(\w+)\]", line)
        if m:
            cur = m.group(1)
            continue
        m = re.match(r"\s*(\w+)\s*=\s*([^;#]*)", line)
        if m and cur == section and m.group(1) == key:
            return m.group(2).strip()
    return default


def lattice_mirror(run_dir):
    """spiral_random placement: the seed's lattice hand, from the run's log.txt (else '')."""
    with open(os.path.join(run_dir, "log.txt")) as f:
        for line in f:
            m = re.match(r"anchors: golden spiral, mirrored (\d)", line)
            if m:
                return int(m.group(1))
    return ""


def cmd_handedness(args, skein):
    rows, k, n = [], 0, 0
    for s, out in sphere_runs(args, skein):
        sm = summary(out)
        ini = open(os.path.join(out, "run.ini")).read()
        axes = [float(x) for x in (ini_value(ini, "periphery", "axes") or "1 1 1").split()]
        om = [float(x) for x in sm["final_omega"].split()]
        mag = math.sqrt(sum(x * x for x in om))
        hand = sm["handedness_x"]
        counted = hand in ("clockwise", "counterclockwise") and mag > args.min_omega
        rows.append({"seed": s, "placement": ini_value(ini, "fibers", "placement", "fibonacci"),
                     "aspect": "%.4g" % (axes[0] / axes[1]), "omega_long": om[0],
                     "sign": (1 if om[0] > 0 else -1) if counted else 0, "lattice_mirror": lattice_mirror(out),
                     "abs_omega": mag, "phi_end": sm.get("final_phi_series", ""), "handedness_x": hand,
                     "steady_state_t": sm.get("steady_state_t")})
        if counted:
            n += 1
            k += hand == "clockwise"
    lo, hi = wilson(k, n)
    path = os.path.join(args.out, "handedness.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    print("handedness: %d of %d twisters clockwise (seen from +x): fraction %.3f, 95%% Wilson interval [%.3f, %.3f]"
          % (k, n, k / n if n else float("nan"), lo, hi))
    with open(os.path.join(args.out, "handedness_summary.txt"), "w") as f:
        f.write("clockwise = %d\ncounted = %d\nfraction = %.6f\nwilson95 = %.6f %.6f\n" % (k, n, k / n if n else float("nan"), lo, hi))


def cmd_aspect(args, skein):
    os.makedirs(args.out, exist_ok=True)
    aspects = [float(a) for a in args.aspects.split(",")]
    rows = []
    for base in args.bases.split(","):
        tag = os.path.basename(os.path.normpath(base))
        for ar in aspects:
            name = "%s_ar%.2f" % (tag, ar)
            ini = os.path.join(args.out, name + ".ini")
            out = os.path.join(args.out, name)
            run([skein, "perturb", base, "--aspect", repr(ar), "-o", ini])
            keys = {"t_final": args.t_final}
            if args.output_interval:
                keys["output_interval"] = args.output_interval
            text = open(ini).read()
            with open(ini, "w") as f:
                f.write(set_keys(text, "run", keys))
            if not os.path.exists(os.path.join(out, "series.csv")) or args.force:
                run([skein, "run", ini, "-o", out, "--quiet", "--force"], out + ".log")
            fit = [skein, "analyze", out, "--quiet", "--no-vtp"] + (["--fit-offset"] if args.fit_offset else []) + \
                (["--fit-below", repr(args.fit_below)] if args.fit_below else [])
            run(fit)
            sm = summary(out)
            ser = series(out)
            rows.append({"aspect": ar, "base": tag, "lambda": sm["fit_lambda"], "se_lambda": sm["fit_se_lambda"],
                         "fit_t0": sm["fit_t0"], "t_phi45": sm["t_phi45"],
                         "phi0": sm["fit_phi0"], "fit_ok": sm["fit_ok"], "phi_start": ser[0]["phi_deg"],
                         "phi_end": ser[-1]["phi_deg"], "energy_start": ser[0]["energy"],
                         "energy_end": ser[-1]["energy"], "t_end": ser[-1]["t"]})
            print("AR %.2f (%s): lambda = %s +- %s, phi %s -> %s" % (ar, tag, sm["fit_lambda"], sm["fit_se_lambda"],
                                                                 ser[0]["phi_deg"], ser[-1]["phi_deg"]), flush=True)
    with open(os.path.join(args.out, "aspect_sweep.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(args.out, "aspect_summary.csv"), "w") as f:
        f.write("aspect,n_fit,lambda_mean,lambda_sem,n_phi45,t_phi45_mean,energy_end_mean,phi_end_mean\n")
        for ar in aspects:
            # a fit counts only when phi reached the decay regime (below --fit-below)
            rs = [r for r in rows if r["aspect"] == ar and r["fit_ok"] == "1" and
                  (not args.fit_below or float(r["phi_end"]) < args.fit_below)]
            lam = [float(r["lambda"]) for r in rs]
            en = [float(r["energy_end"]) for r in rows if r["aspect"] == ar]
            ph = [float(r["phi_end"]) for r in rows if r["aspect"] == ar]
            m = sum(lam) / len(lam) if lam else float("nan")
            sem = (math.sqrt(sum((x - m) ** 2 for x in lam) / (len(lam) - 1) / len(lam)) if len(lam) > 1
                   else (float(rs[0]["se_lambda"]) if rs else float("nan")))
            t45 = [float(r["t_phi45"]) for r in rows if r["aspect"] == ar and math.isfinite(float(r["t_phi45"]))]
            f.write("%.2f,%d,%.6g,%.6g,%d,%.6g,%.6g,%.6g\n" % (ar, len(lam), m, sem, len(t45),
                                                           sum(t45) / len(t45) if t45 else float("nan"),
                                                           sum(en) / len(en), sum(ph) / len(ph)))
    print(open(os.path.join(args.out, "aspect_summary.csv")).read())


def cmd_plot(args, skein):
    outdir = args.output or args.dir
    path = os.path.join(args.dir, "aspect_sweep.csv")
    if not os.path.isfile(path):
        raise SystemExit("sweep.py plot: %s: missing (run `sweep.py aspect` first)" % path)
    os.makedirs(outdir, exist_ok=True)
    rows = list(csv.DictReader(open(path)))
    curves, ecurves = [], []
    for r in rows:
        ser = series(os.path.join(args.dir, "%s_ar%.2f" % (r["base"], float(r["aspect"]))))
        curves.append(("AR %.1f" % float(r["aspect"]), [float(x["t"]) for x in ser], [float(x["phi_deg"]) for x in ser], None))
        ecurves.append(("AR %.1f" % float(r["aspect"]), [float(x["t"]) for x in ser], [float(x["energy"]) for x in ser], None))
    svg_plot(os.path.join(outdir, "phi_vs_t.svg"), "phi(t) after the perturbation (sphere -> equal-area spheroid)",
             "t (s)", "phi (degrees)", curves)
    svg_plot(os.path.join(outdir, "energy_vs_t.svg"), "Elastic energy after the perturbation", "t (s)", "E (pN um)", ecurves)
    ars = [float(r["aspect"]) for r in rows]
    svg_plot(os.path.join(outdir, "lambda_vs_aspect.svg"), "Relaxation time against aspect ratio", "aspect ratio a/b", "lambda, t(phi = 45 deg) (s)",
             [("lambda (fit below %s deg)" % args.fit_label, ars, [float(r["lambda"]) for r in rows], [float(r["se_lambda"]) for r in rows]),
              ("t(phi = 45 deg)", ars, [float(r["t_phi45"]) for r in rows], None)], markers=True)
    svg_plot(os.path.join(outdir, "energy_vs_aspect.svg"), "Final elastic energy against aspect ratio", "aspect ratio a/b",
             "E at t_end (pN um)", [("E(t_end)", ars, [float(r["energy_end"]) for r in rows], None)], markers=True)
    print("wrote phi_vs_t.svg, energy_vs_t.svg, lambda_vs_aspect.svg, energy_vs_aspect.svg in " + outdir)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--skein", default=os.path.join(HERE, "..", "build", "skein"))
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in ("spinup", "handedness"):
        q = sub.add_parser(name)
        q.add_argument("--config", required=True)
        q.add_argument("--seeds", required=True)
        q.add_argument("-o", "--out", required=True)
        q.add_argument("--t-final", default=None)
        q.add_argument("--force", action="store_true")
        if name == "handedness":
            q.add_argument("--min-omega", type=float, default=0.0, help="count only runs with |Omega| above this")
            q.add_argument("--placement", default=None, help="[fibers] placement for every run")
    q = sub.add_parser("aspect")
    q.add_argument("--bases", required=True)
    q.add_argument("--aspects", default="1.2,1.4,1.6,1.8,2.0,2.2")
    q.add_argument("--t-final", required=True)
    q.add_argument("--output-interval", default=None)
    q.add_argument("--fit-offset", action="store_true")
    q.add_argument("--fit-below", type=float, default=None, help="fit phi from where it first drops below this angle")
    q.add_argument("-o", "--out", required=True)
    q.add_argument("--force", action="store_true")
    q = sub.add_parser("plot")
    q.add_argument("--dir", required=True, help="an aspect sweep output directory (aspect_sweep.csv)")
    q.add_argument("-o", "--output", default=None, help="directory for the SVGs (default: --dir)")
    q.add_argument("--fit-label", default="60")
    args = p.parse_args()
    skein = os.path.abspath(args.skein)
    if not os.access(skein, os.X_OK) and shutil.which("skein"):
        skein = shutil.which("skein")  # installed: sweep.py and skein both in PREFIX/bin
    if args.cmd != "plot" and not os.access(skein, os.X_OK):
        raise SystemExit("no skein driver at %s (make, or --skein PATH)" % skein)
    {"spinup": cmd_spinup, "handedness": cmd_handedness, "aspect": cmd_aspect, "plot": cmd_plot}[args.cmd](args, skein)


if __name__ == "__main__":
    main()
