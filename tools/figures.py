#!/usr/bin/env python3
"""Rebuild the figures of docs/results.md from the small CSVs in docs/data (standard library only).

    tools/figures.py [--data docs/data] [-o docs/img]

`make figures` runs this. Each figure below reads only its CSV (docs/data/README.md says
where every CSV comes from and the command that made it); figures whose data is not in the
repository are listed at the end and left as they are.
"""
import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from svgplot import line_plot  # noqa: E402
from meridian_plot import meridian_svg, sectors_svg, splay_svg  # noqa: E402

# docs/img files the repository holds but cannot rebuild: their runs' outputs were not kept
NO_DATA = ["analysis_aspect_phi_vs_t.svg", "analysis_aspect_energy_vs_t.svg", "analysis_small_aspect_phi_vs_t.svg",
           "analysis_sphere_energy.svg", "analysis_sphere_phi.svg", "carpet_emergent.svg", "carpet_no_nucleus.svg",
           "carpet_nucleus_center.svg", "carpet_nucleus_offaxis.svg", "carpet_nucleus_panel_a.svg", "carpet_nucleus_posterior.svg",
           "demo_twister_axis_view.svg", "demo_twister_z_view.svg", "egg3000_axis_view.svg", "egg3000_z_view.svg",
           "ooc3000_ar2_x_view.svg", "ooc3000_ar2_z_view.svg", "spheroid_ar1.5_end_x_view.svg",
           "spheroid_ar1.5_end_z_view.svg"]


def table(data, name):
    path = os.path.join(data, name)
    if not os.path.isfile(path):
        raise SystemExit("figures.py: %s: missing (docs/data/README.md lists the files)" % path)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit("figures.py: %s: no rows" % path)

    def col(c):
        try:
            return [float(r[c]) for r in rows]
        except (KeyError, ValueError) as e:
            raise SystemExit("figures.py: %s: column %s: %s" % (path, c, e))
    return rows, col


def omega_abs(c):
    """abs(Omega) per row of a series read by table()."""
    return [math.sqrt(x * x + y * y + z * z) for x, y, z in zip(c("omega_x"), c("omega_y"), c("omega_z"))]


def seed_lambda_plot(data, stem, in_decay, path, title, note):
    """lambda +- s.e. of each of seeds 1-3 (rows of STEM.csv where in_decay(row)), the mean +- s.e.m.
    and the mean t(phi = 45) of STEM_summary.csv, against the aspect ratio."""
    rows, _ = table(data, stem + ".csv")
    _, m = table(data, stem + "_summary.csv")
    curves = []
    for s in ("1", "2", "3"):
        pts = [(float(r["aspect"]), float(r["lambda"]), float(r["se_lambda"])) for r in rows if r["seed"] == s and in_decay(r)]
        dx = 0.025 * (int(s) - 2) - 0.04  # side by side, so no marker hides another
        curves.append(("seed %s: lambda +- s.e." % s, [p[0] + dx for p in pts], [p[1] for p in pts], [p[2] for p in pts]))
    curves.append(("mean lambda +- s.e.m.", [x + 0.04 for x in m("aspect")], m("lambda_mean"), m("lambda_sem")))
    curves.append(("mean t(phi = 45 deg)", m("aspect"), m("t_phi45_mean"), None))
    line_plot(path, title, "aspect ratio a/b (1)", "time (s)", curves, markers=True, note=note)


def main():
    here = os.path.dirname(os.path.realpath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=os.path.join(here, "..", "docs", "data"))
    ap.add_argument("-o", "--output", default=os.path.join(here, "..", "docs", "img"))
    a = ap.parse_args()
    os.makedirs(a.output, exist_ok=True)
    out = lambda n: os.path.join(a.output, n)
    made = []

    # section 1: the demo (t <= 30, rerun by make demo) and the long run's table
    _, c = table(a.data, "demo_series.csv")
    om = omega_abs(c)
    line_plot(out("demo_series.svg"), "make demo (t <= 30 s): the bed buckles, the flow starts", "t (s)",
              "value (log scale)", [("elastic energy E (pN um)", c("t"), c("energy"), None),
                                    ("abs(Omega) (rad/s)", c("t"), om, None),
                                    ("max flow speed (um/s)", c("t"), c("flow_max_speed"), None)], logy=True)
    made.append("demo_series.svg")
    _, c = table(a.data, "twister_emergence.csv")
    _, d = table(a.data, "twister_1500.csv")
    line_plot(out("twister_emergence.svg"), "The twister emerges in a sphere", "t (s)", "abs(Omega) (rad/s)",
              [("400 fibers, R = 3 (demo.ini)", c("t"), c("omega_abs"), None),
               ("1500 fibers, R = 5.5", d("t"), d("omega_abs"), None)], markers=True)
    line_plot(out("twister_energy.svg"), "Elastic energy of the bed", "t (s)", "E (pN um, log scale)",
              [("400 fibers, R = 3 (demo.ini)", c("t"), c("energy"), None),
               ("1500 fibers, R = 5.5", d("t"), d("energy"), None)], markers=True, logy=True)
    made += ["twister_emergence.svg", "twister_energy.svg"]
    _, c = table(a.data, "motor_threshold.csv")
    line_plot(out("motor_threshold.svg"), "Motor-strength threshold (400 fibers, R = 3)", "motor strength sigma L^3 / E (1)",
              "abs(Omega) at the end (rad/s)", [("abs(Omega)", c("motor_strength"), c("omega_abs"), None)], markers=True,
              note="no twister at 4, twister from 6: the threshold lies in (4, 6)")
    made.append("motor_threshold.svg")
    # performance (issue 14): the fast sums against direct, all nodes onto all nodes at 1e-7
    _, c = table(a.data, "fast_sum_speedup.csv")
    line_plot(out("fast_sum_speedup.svg"), "Fast Stokeslet sums against direct (tol 1e-7, 2 cores, CPU time)",
              "fiber nodes N", "speed-up over the direct sum (log scale)",
              [("FMM, rods in a ball", c("n"), c("fmm_ball_speedup"), None),
               ("FMM, rods clamped in a shell", c("n"), c("fmm_shell_speedup"), None),
               ("treecode (sessions 1-9), ball", c("n"), c("tree_ball_speedup"), None)], markers=True, logy=True,
              note="docs/data/bench_fmm.txt and bench_tree.txt; the FMM's error 2.4e-8 to 6.0e-8")
    made.append("fast_sum_speedup.svg")
    # section 1, the paper's scale (issue 14): the egg cell, 3000 fibers x 32, 8000 wall nodes
    _, c = table(a.data, "egg3000_twister_series.csv")
    _, c2 = table(a.data, "egg3000_contact_series.csv")  # session 12: the close-pair kernel, from t = 0
    om = omega_abs(c)
    om2 = omega_abs(c2)
    line_plot(out("egg3000_twister.svg"), "The egg cell at the paper's scale (3000 fibers x 32): the twister",
              "t (s)", "abs(Omega) (rad/s); rigid-rotation fraction / 100",
              [("abs(Omega), session 12 (close-pair kernel)", c2("t"), om2, None),
               ("rigid fraction / 100, session 12", c2("t"), [v / 100.0 for v in c2("rigid_fraction")], None),
               ("abs(Omega), session 11 (stopped at t = 61.6)", c("t"), om, None),
               ("rigid fraction / 100, session 11", c("t"), [v / 100.0 for v in c("rigid_fraction")], None)],
              markers=True)
    line_plot(out("egg3000_energy.svg"), "The egg cell at the paper's scale: elastic energy of the bed", "t (s)",
              "E (pN um, log scale)", [("session 12 (close-pair kernel)", c2("t"), c2("energy"), None),
                                       ("session 11 (plain kernel; stopped at t = 61.6)", c("t"), c("energy"), None)],
              markers=True, logy=True)
    made += ["egg3000_twister.svg", "egg3000_energy.svg"]
    # section 3: AR 1.5 from a straight bed
    _, c = table(a.data, "spheroid_ar1.5.csv")
    line_plot(out("spheroid_ar1.5_phi.svg"), "Prolate spheroid AR 1.5: axis relaxes to the long axis", "t (s)",
              "phi, rotation axis to long axis (deg)", [("phi", c("t"), c("phi_deg"), None)], markers=True)
    made.append("spheroid_ar1.5_phi.svg")
    # section 3 at the paper's scale: 3000 fibers x 32 in an AR 2.0 spheroid (session 13)
    _, c = table(a.data, "ooc3000_ar2_series.csv")
    om = omega_abs(c)
    line_plot(out("ooc3000_ar2.svg"), "AR 2.0 spheroid at the paper's scale (3000 fibers x 32): the twister",
              "t (s)", "(1)", [("abs(Omega) x 100 (rad/s)", c("t"), [100.0 * v for v in om], None),
                               ("rigid-rotation fraction", c("t"), c("rigid_fraction"), None),
                               ("phi / 90 deg (flow axis to the long axis)", c("t"), [v / 90.0 for v in c("phi_deg")], None),
                               ("E / 20 (pN um)", c("t"), [v / 20.0 for v in c("energy")], None)],
              markers=True)
    made.append("ooc3000_ar2.svg")
    # section 4: aspect sweep, lambda with its standard error
    rows, c = table(a.data, "aspect_sweep.csv")
    dec = [r["lambda_in_decay"] == "1" for r in rows]
    ars = [x for x, k in zip(c("aspect"), dec) if k]
    lam = [x for x, k in zip(c("lambda"), dec) if k]
    se = [x for x, k in zip(c("se_lambda"), dec) if k]
    line_plot(out("analysis_aspect_lambda_vs_aspect.svg"), "Relaxation time against aspect ratio (sphere -> spheroid)",
              "aspect ratio a/b (1)", "time (s)",
              [("lambda (fit of phi < 60 deg), +- s.e.", ars, lam, se), ("t(phi = 45 deg)", c("aspect"), c("t_phi45"), None)],
              markers=True, note="AR 1.2 omitted from lambda: phi only reached 67 deg (no decay to fit); "
              "standard errors 3-7 s, inside the markers")
    line_plot(out("analysis_aspect_energy_vs_aspect.svg"), "Elastic energy at t = 1500 s against aspect ratio",
              "aspect ratio a/b (1)", "E(t = 1500 s) (pN um)", [("E(t = 1500 s)", c("aspect"), c("energy_end"), None)],
              markers=True, note="sphere (a/b = 1): E = 1.353 pN um")
    made += ["analysis_aspect_lambda_vs_aspect.svg", "analysis_aspect_energy_vs_aspect.svg"]
    # seed scatter: per-seed lambda and the mean +- s.e.m.
    seed_lambda_plot(a.data, "small_aspect", lambda r: r["in_decay"] == "1", out("analysis_small_aspect_lambda.svg"),
                     "Small sphere, three seeds: relaxation time",
                     "points of one aspect ratio drawn side by side; seed 1 did not decay at 1.4 and 1.8")
    made.append("analysis_small_aspect_lambda.svg")
    # section 4, issue 21 item 3: the large cell, three seeds at converged stepping
    seed_lambda_plot(a.data, "aspect_seeds/aspect_seeds", lambda r: r["status"] == "ok" and float(r["phi_end"]) < 60,
                     out("analysis_aspect_seeds_lambda.svg"), "Large cell (R = 3, 400 fibers), three seeds: relaxation time",
                     "converged stepping; AR 1.2 run to t = 4500; seeds that did not reach phi < 60 or failed are left out")
    made.append("analysis_aspect_seeds_lambda.svg")
    # section 6: handedness fractions with their 95% Wilson intervals
    rows, c = table(a.data, "handedness.csv")
    lo, hi, fr = c("wilson95_lo"), c("wilson95_hi"), c("fraction")
    line_plot(out("handedness.svg"), "Fraction of clockwise twisters (sign of omega_x)", "anchor placement (1 = Fibonacci, 2 = random)",
              "fraction clockwise (1)", [("%s, %s seeds, 95%% Wilson interval" % (r["placement"], r["seeds"]), [i + 1.0], [fr[i]],
                                         [(fr[i] - lo[i], hi[i] - fr[i])]) for i, r in enumerate(rows)] +
              [("50/50", [0.8, 2.2], [0.5, 0.5], None)], note="bars: the 95% Wilson score interval of each fraction")
    made.append("handedness.svg")
    # section 6, issue 21 item 2: theta of the spheroid twisters through synth + track (histograms)
    rows, c = table(a.data, "theta_sim.csv")

    def hist(vals, width=10.0):
        # a step outline over 0..90 deg, counts per bin of `width`
        n = int(round(90.0 / width))
        cnt = [0] * n
        for v in vals:
            if math.isfinite(v):
                cnt[min(n - 1, max(0, int(v // width)))] += 1
        xs, ys = [0.0], [0.0]
        for i, k in enumerate(cnt):
            xs += [i * width, (i + 1) * width]
            ys += [k, k]
        return xs + [90.0], ys + [0.0]

    curves = []
    for pl in ("random", "spiral_random"):
        v = [float(r["theta_track"]) for r in rows if r["placement"] == pl]
        xs, ys = hist(v)
        curves.append(("tracked (synth + track), %s, t = 400 (%d runs)" % (pl, len(v)), xs, ys, None))
    xs, ys = hist(c("theta_track"))
    curves.append(("tracked, both placements, t = 400 (%d runs)" % len(rows), xs, ys, None))
    xs, ys = hist(c("theta_flow"))
    curves.append(("sampled flow (ground truth), both, t = 400", xs, [y + 0.15 for y in ys], None))
    rows_l, c_l = table(a.data, "theta_sim_t1200.csv")
    xs, ys = hist(c_l("theta_track"))
    curves.append(("tracked, random continued to t = 1200 (%d runs)" % len(rows_l), xs, ys, None))
    line_plot(out("theta_sim.svg"), "Flow angle theta in the cortical slab, AR 1.5 spheroid", "theta (deg)",
              "runs per 10 deg bin", curves,
              note="experiment: peak near 90 deg; ground truth drawn 0.15 up so that it shows beside the tracked curve")
    made.append("theta_sim.svg")
    # section 7: the meridional stream function of the carpet's axisymmetric flow (Figure 6 B)
    for case, title in (("no_nucleus", "no nucleus"), ("center", "central nucleus (Figure 6 B)"),
                        ("posterior", "posterior nucleus on the axis")):
        name = "carpet_meridian_%s" % case
        path = os.path.join(a.data, name + ".csv")
        if not os.path.isfile(path):
            raise SystemExit("figures.py: %s: missing (docs/data/README.md lists the files)" % path)
        meridian_svg(out(name + ".svg"), path, "Carpet, t = 30, 2738 + 882 nodes (bie): %s" % title)
        made.append(name + ".svg")
    # section 7, Figure 6 A: the nucleus near the posterior cortex, off the axis (mfs, 2738 + 882)
    for f in ("carpet_panel_a_sectors.csv", "carpet_panel_a_splay.csv", "carpet_panel_a_series.csv"):
        if not os.path.isfile(os.path.join(a.data, f)):
            raise SystemExit("figures.py: %s: missing (docs/data/README.md lists the files)" % os.path.join(a.data, f))
    sectors_svg(out("carpet_panel_a_sectors.svg"), os.path.join(a.data, "carpet_panel_a_sectors.csv"),
                "Carpet, Figure 6 A, t = 30: the plane through the long axis and the nucleus", nucleus=(0.6, 0.22, 0.35))
    made.append("carpet_panel_a_sectors.svg")
    splay_svg(out("carpet_panel_a_splay.svg"), os.path.join(a.data, "carpet_panel_a_splay.csv"),
              "Carpet, Figure 6 A, t = 30: polarity against the central-nucleus state (panel B)", near=0.35)
    made.append("carpet_panel_a_splay.svg")
    rows, c = table(a.data, "carpet_panel_a_series.csv")
    line_plot(out("carpet_panel_a_asymmetry.svg"), "Carpet, Figure 6 A: the flow leaves axisymmetry", "time (1/k)",
              "(1)", [("non-axisymmetric energy fraction", c("t"), c("nonaxisymmetric_energy"), None),
                      ("swirl variation over azimuth / max swirl", c("t"), c("swirl_variation"), None),
                      ("phi / 90 deg (rotation axis to the long axis)", c("t"), [v / 90.0 for v in c("phi_deg")], None)],
              markers=True, note="meridian summary of every other frame (docs/outputs.md)")
    made.append("carpet_panel_a_asymmetry.svg")
    # Figure 6 A continued to t = 150 (800 + 200) and the cells about the rotation axis Omega
    for f in ("carpet_panel_a_long_series.csv", "carpet_panel_a_axis_t31.csv", "carpet_panel_a_axis_t150.csv"):
        if not os.path.isfile(os.path.join(a.data, f)):
            raise SystemExit("figures.py: %s: missing (docs/data/README.md lists the files)" % os.path.join(a.data, f))
    rows, c = table(a.data, "carpet_panel_a_long_series.csv")
    line_plot(out("carpet_panel_a_long.svg"), "Carpet, Figure 6 A to t = 150 (800 + 200 nodes): the axis settles",
              "time (1/k)", "(1)",
              [("phi / 30 deg (rotation axis to the long axis)", c("t"), [v / 30.0 for v in c("phi_deg")], None),
               ("|Omega| / 0.5", c("t"), [v / 0.5 for v in omega_abs(c)], None),
               ("non-axisymmetric energy fraction about x", c("t"), c("nonaxisymmetric_energy"), None)],
              markers=False, note="series.csv joined with the meridian summary, every other frame")
    made.append("carpet_panel_a_long.svg")
    for tt, res in (("31", "2738 + 882 nodes"), ("150", "800 + 200 nodes")):
        name = "carpet_panel_a_axis_t%s" % tt
        meridian_svg(out(name + ".svg"), os.path.join(a.data, name + ".csv"),
                     "Carpet, Figure 6 A, t = %s (%s): flow averaged about the rotation axis Omega" % (tt, res),
                     axis_label="s: along Omega through the centre, nucleus at s = 0.64, 0.05 off it")
        made.append(name + ".svg")
    # section 7b: the fiber model's recirculating cells about its own axis, with and without a nucleus
    for r, where in (("control", "no nucleus"), ("central", "nucleus at the centre"),
                     ("posterior", "nucleus at x = 0.8 (s = -0.76, 0.26 off the axis)")):
        path = os.path.join(a.data, "fibers_nucleus", "grid_%s.csv" % r)
        if not os.path.isfile(path):
            raise SystemExit("figures.py: %s: missing (docs/data/README.md lists the files)" % path)
        meridian_svg(out("fibers_nucleus_cells_%s.svg" % r), path,
                     "Fiber model, t = 120, %s: flow averaged about the rotation axis Omega" % where,
                     axis_label="s: along Omega through the centre")
        made.append("fibers_nucleus_cells_%s.svg" % r)
    # tracers over the cells about Omega (tools/tracer_cells.py; the flow frozen): the fiber
    # run's paths (its swirl is slow), the carpet's Poincare section (its fast swirl about an
    # Omega the cell is not round about would scribble over the plane)
    for name, grid, tracks, kind, title, lab in (
            ("fibers_nucleus_tracers_posterior", os.path.join("fibers_nucleus", "grid_posterior.csv"),
             os.path.join("fibers_nucleus", "paths_posterior.csv"), "paths_csv",
             "Fiber model, t = 120, nucleus at x = 0.8: tracer paths in the frozen flow, about Omega",
             "s: along Omega through the centre"),
            ("carpet_panel_a_tracers", "carpet_panel_a_axis_t150.csv", "carpet_panel_a_section.csv",
             "section_csv",
             "Carpet, Figure 6 A, t = 150 (800 + 200 nodes): tracers in the steady flow, about Omega",
             "s: along Omega through the centre, nucleus at s = 0.63, 0.11 off it")):
        for f in (grid, tracks):
            if not os.path.isfile(os.path.join(a.data, f)):
                raise SystemExit("figures.py: %s: missing (docs/data/README.md lists the files)" % os.path.join(a.data, f))
        meridian_svg(out(name + ".svg"), os.path.join(a.data, grid), title, axis_label=lab,
                     **{kind: os.path.join(a.data, tracks)})
        made.append(name + ".svg")
    print("figures: wrote %d SVGs in %s: %s" % (len(made), a.output, ", ".join(made)))
    print("figures: no data in the repository (kept as committed): %s" % ", ".join(NO_DATA))


if __name__ == "__main__":
    main()
