#!/usr/bin/env python3
"""Collect the runs of run.sh (and of the AR 1.2 continuations, ext.sh) into aspect_seeds.csv
(one row per seed and aspect ratio; failed runs kept with status and t_end) and
aspect_seeds_summary.csv (per aspect ratio: seeds that ran, seeds whose phi reached the decay
regime below 60 deg, lambda mean +- standard error over those seeds, mean t(phi = 45), mean and
standard deviation of E at t = 1500). Usage: collect.py RUN_DIR... (directories named
sphere_s<seed>_ar<aspect>, each analysed by `skein analyze --fit-below 60`)."""
import csv, math, os, re, sys

def kv(path):
    d = {}
    for line in open(path):
        if "=" in line and not line.startswith("#"):
            k, v = line.split("=", 1)
            d[k.strip()] = v.strip()
    return d

def mean_sem(x):
    if not x:
        return float("nan"), float("nan")
    m = sum(x) / len(x)
    return m, (math.sqrt(sum((v - m) ** 2 for v in x) / (len(x) - 1) / len(x)) if len(x) > 1 else float("nan"))

rows = []
for d in [a for a in sys.argv[1:] if os.path.isdir(a)]:
    m = re.search(r"sphere_s(\d+)_ar([0-9.]+)$", os.path.normpath(d))
    ser = list(csv.DictReader(open(os.path.join(d, "series.csv"))))
    e1500 = [float(r["energy"]) for r in ser if abs(float(r["t"]) - 1500) < 1e-9]
    row = {"seed": int(m.group(1)), "aspect": float(m.group(2)), "t_end": float(ser[-1]["t"]),
           "phi_start": float(ser[0]["phi_deg"]), "phi_end": float(ser[-1]["phi_deg"]),
           "energy_1500": e1500[0] if e1500 else float("nan"), "energy_end": float(ser[-1]["energy"])}
    sp = os.path.join(d, "analysis_summary.txt")
    ok = os.path.exists(sp) and row["t_end"] >= 1500
    s = kv(sp) if ok else {}
    log = os.path.normpath(d) + ".log"
    tf = re.search(r"(SKEIN_ERR_\w+).*?t = ([0-9.e+-]+)", open(log).read()) if os.path.exists(log) else None
    row.update({"status": "ok" if ok else "failed (%s at t = %s)" % tf.groups() if tf else "failed",
                "lambda": float(s.get("fit_lambda", "nan")), "se_lambda": float(s.get("fit_se_lambda", "nan")),
                "fit_ok": s.get("fit_ok", "0"), "t_phi45": float(s.get("t_phi45", "nan"))})
    rows.append(row)
rows.sort(key=lambda r: (r["aspect"], r["seed"]))
with open("aspect_seeds.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)
with open("aspect_seeds_summary.csv", "w") as f:
    f.write("aspect,n_ran,n_decay,lambda_mean,lambda_sem,n_phi45,t_phi45_mean,energy_1500_mean,energy_1500_sd\n")
    for ar in sorted(set(r["aspect"] for r in rows)):
        ran = [r for r in rows if r["aspect"] == ar and r["status"] == "ok"]
        dec = [r for r in ran if r["fit_ok"] == "1" and r["phi_end"] < 60]
        lm, ls = mean_sem([r["lambda"] for r in dec])
        t45 = [r["t_phi45"] for r in ran if math.isfinite(r["t_phi45"])]
        en = [r["energy_1500"] for r in ran]
        em, es = mean_sem(en)
        f.write("%.2f,%d,%d,%.6g,%.6g,%d,%.6g,%.6g,%.3g\n" % (ar, len(ran), len(dec), lm, ls, len(t45),
                sum(t45) / len(t45) if t45 else float("nan"), em, es * math.sqrt(len(en)) if len(en) > 1 else float("nan")))
print(open("aspect_seeds_summary.csv").read())
