"""Session 12: aspect_seeds_summary.csv's rows with the two failed runs of aspect_seeds.csv (seed 3
at 2.0, seed 2 at 2.2) replaced by their session-12 reruns (aspect_seeds_contact.csv; seed 1 at
2.0 there is a comparison rerun and is not used). Writes aspect_seeds_summary_s12.csv.
Run here: python3 contact_summary.py"""
import csv, math, statistics

old = list(csv.DictReader(open("aspect_seeds.csv")))
new = {(r["seed"], r["aspect"]): r for r in csv.DictReader(open("aspect_seeds_contact.csv"))}
rows = []
for r in old:
    key = (r["seed"], "%.1f" % float(r["aspect"]))
    rows.append(new[key] if r["status"].startswith("failed") and key in new else r)
out = []
for ar in sorted({float(r["aspect"]) for r in rows}):
    rs = [r for r in rows if float(r["aspect"]) == ar and r["status"].startswith("ok")]
    dec = [r for r in rs if r["fit_ok"] == "1" and float(r["phi_end"]) < 60]
    lam = [float(r["lambda"]) for r in dec]
    t45 = [float(r["t_phi45"]) for r in rs if r["t_phi45"] not in ("", "nan")]
    e = [float(r["energy_1500"]) for r in rs]
    out.append({"aspect": "%.2f" % ar, "n_ran": len(rs), "n_decay": len(dec),
                "lambda_mean": "%.6g" % statistics.mean(lam),
                "lambda_sem": "%.6g" % (statistics.stdev(lam) / math.sqrt(len(lam)) if len(lam) > 1 else float("nan")),
                "n_phi45": len(t45), "t_phi45_mean": "%.6g" % statistics.mean(t45),
                "energy_1500_mean": "%.6g" % statistics.mean(e),
                "energy_1500_sd": "%.3g" % (statistics.stdev(e) if len(e) > 1 else float("nan"))})
with open("aspect_seeds_summary_s12.csv", "w") as f:
    w = csv.DictWriter(f, fieldnames=list(out[0]))
    w.writeheader()
    w.writerows(out)
print(open("aspect_seeds_summary_s12.csv").read())
