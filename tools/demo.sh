#!/bin/sh
# make demo: run the default example, then say in a few lines what happened and how to look.
skein=${1:-build/skein}
cfg=docs/examples/demo.ini
out=build/demo
if [ ! -f "$cfg" ]; then echo "demo: $cfg is missing" >&2; exit 1; fi
echo "demo: $skein run $cfg -o $out   (400 fibers in a sphere, t = 0..150 s)"
start=$(date +%s)
"$skein" run "$cfg" -o "$out" --force || exit $?
wall=$(( $(date +%s) - start ))
python3 - "$out" "$wall" <<'PY' || exit 1
import csv, math, sys
out, wall = sys.argv[1], sys.argv[2]
rows = list(csv.DictReader(open(out + "/series.csv")))
a, b = rows[0], rows[-1]
f = lambda r, k: float(r[k])
om = lambda r: math.sqrt(sum(f(r, "omega_" + c) ** 2 for c in "xyz"))
print("")
print("demo summary (%s s wall):" % wall)
print("  t = %g -> %g s in %s steps" % (f(a, "t"), f(b, "t"), b["step"]))
print("  elastic energy %.3g -> %.3g pN um (x %.0f): the straight bed is buckling" %
      (f(a, "energy"), f(b, "energy"), f(b, "energy") / f(a, "energy")))
print("  flow rotation abs(Omega) %.2g -> %.2g rad/s, rigid-rotation share %.0f%% (a twister is %s)" %
      (om(a), om(b), 100 * f(b, "rigid_fraction"),
       "forming" if f(b, "rigid_fraction") > 0.3 else "not formed yet: run longer, e.g. t_final = 150"))
print("  files: %s/series.csv (one row per 5 s), %s/frames/*.vtp, %s/run.ini" % (out, out, out))
print("  look:  paraview %s/run.pvd   (fibers, flow, wall; time = simulated s)" % out)
print("         tools/skein_load.py %s   or, in Python, skein_load.load_run('%s')" % (out, out))
print("  units and columns: docs/outputs.md")
PY
