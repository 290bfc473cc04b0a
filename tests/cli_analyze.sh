#!/bin/sh
# skein analyze / skein perturb end to end.
# A: a synthetic run directory with a known answer: 400 fibers on a sphere of radius 3, each a
#    circular arc of curvature 0.8 bent along omega x x (a rigid-rotation bed about an axis at
#    30 deg to x) and flow samples of the rigid rotation: analyze must find two +1 defects on
#    the axis (phi 30 deg), phi from the flow 30 deg, the exact arc energy N (E/2) k^2 L.
# B: a tiny real run -> analyze -> perturb --aspect 1.5 -> run continues from the state
#    (the energy of the first frame equals the sphere's last: fibers moved rigidly).
# C: bad input exits 2.
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
command -v python3 >/dev/null || { echo "python3 missing: skipped"; exit 0; }

mkdir -p "$d/syn/frames"
cat > "$d/syn/run.ini" <<INI
[periphery]
shape = sphere
radius = 3
[fibers]
length = 1
nodes = 12
bending_rigidity = 0.0025
INI
python3 - "$d/syn" <<'PY' || fail "generator failed"
import math, sys
out = sys.argv[1]
N, R, L, k, n = 400, 3.0, 1.0, 0.8, 12
ang = math.radians(30.0)
om = (math.cos(ang), math.sin(ang) * math.cos(0.4), math.sin(ang) * math.sin(0.4))
def cross(a, b): return (a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0])
def unit(a):
    m = math.sqrt(sum(c*c for c in a)); return tuple(c/m for c in a)
s_pts = [0.0] + [L*(1-math.cos(math.pi*(j+0.5)/n))/2 for j in range(n)] + [L]
pts, tan, cur, arc = [], [], [], []
ga = math.pi*(3-math.sqrt(5))
for i in range(N):
    z = 1-2*(i+0.5)/N; r = math.sqrt(1-z*z)
    a = (R*z, R*r*math.cos(ga*i), R*r*math.sin(ga*i))
    nin = tuple(-c/R for c in a)
    e = unit(cross(om, a))
    for s in s_pts:
        pts.append(tuple(a[c] + math.sin(k*s)/k*nin[c] + (1-math.cos(k*s))/k*e[c] for c in range(3)))
        tan.append(tuple(math.cos(k*s)*nin[c] + math.sin(k*s)*e[c] for c in range(3)))
        cur.append(k); arc.append(s)
npt = len(pts); m = n + 2
def arr(name, vals, comps, typ="Float64"):
    body = " ".join(repr(v) for v in vals)
    return '<DataArray type="%s" Name="%s" NumberOfComponents="%d" format="ascii">\n%s\n</DataArray>\n' % (typ, name, comps, body)
with open(out + "/frames/fibers_000000.vtp", "w") as f:
    f.write('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n<PolyData>\n')
    f.write('<Piece NumberOfPoints="%d" NumberOfVerts="0" NumberOfLines="%d" NumberOfStrips="0" NumberOfPolys="0">\n' % (npt, N))
    f.write("<PointData>\n" + arr("tension", [0.0]*npt, 1) + arr("curvature", cur, 1) + arr("arclength", arc, 1)
            + arr("tangent", [c for t in tan for c in t], 3) + "</PointData>\n<CellData>\n</CellData>\n")
    f.write("<Points>\n" + arr("Points", [c for p in pts for c in p], 3) + "</Points>\n")
    f.write('<Lines>\n<DataArray type="Int64" Name="connectivity" format="ascii">\n%s\n</DataArray>\n' % " ".join(str(i) for i in range(npt)))
    f.write('<DataArray type="Int64" Name="offsets" format="ascii">\n%s\n</DataArray>\n</Lines>\n' % " ".join(str(m*(i+1)) for i in range(N)))
    f.write("</Piece>\n</PolyData>\n</VTKFile>\n")
fp, fv = [], []
for i in range(-5, 6):
    for j in range(-5, 6):
        for l in range(-5, 6):
            x = (0.5*i, 0.5*j, 0.5*l)
            if sum(c*c for c in x) < 2.9**2:
                fp.append(x); fv.append(cross(om, x))
with open(out + "/flow.csv", "w") as f:
    f.write("x,y,z,ux,uy,uz\n")
    for p, v in zip(fp, fv):
        f.write("%r,%r,%r,%r,%r,%r\n" % (p + v))
with open(out + "/frames/flow_000000.vtp", "w") as f:
    f.write('<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n<PolyData>\n')
    f.write('<Piece NumberOfPoints="%d" NumberOfVerts="0" NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="0">\n' % len(fp))
    f.write("<PointData>\n" + arr("velocity", [c for v in fv for c in v], 3) + "</PointData>\n<CellData>\n</CellData>\n")
    f.write("<Points>\n" + arr("Points", [c for p in fp for c in p], 3) + "</Points>\n</Piece>\n</PolyData>\n</VTKFile>\n")
PY
"$SKEIN" analyze "$d/syn" --quiet || fail "analyze (synthetic) exited $?"
for f in analysis.csv analysis_summary.txt energy.svg phi.svg omega.svg frames/polarity_000000.vtp; do
    [ -s "$d/syn/$f" ] || fail "missing $f"
done
python3 - "$d/syn/analysis.csv" <<'PY' || fail "synthetic answers wrong"
import csv, math, sys
r = list(csv.DictReader(open(sys.argv[1])))[0]
exact = 400 * 0.5 * 0.0025 * 0.8**2 * 1.0
checks = [
    ("energy_spectral", abs(float(r["energy_spectral"]) - exact) / exact < 1e-12),
    ("energy_fd", abs(float(r["energy_fd"]) - exact) / exact < 1e-3),
    ("n_defects", int(r["n_defects"]) == 2), ("index_sum", int(r["index_sum"]) == 2),
    ("phi_defects", abs(float(r["phi_defects"]) - 30) < 2.0),
    ("phi_flow", abs(float(r["phi_flow"]) - 30) < 1e-6),
    ("rigid_fraction", abs(float(r["rigid_fraction"]) - 1) < 1e-9),
    ("psi_defect_angle", float(r["psi_defect_angle"]) < 3.0),
]
print("synthetic:", {k: r[k] for k in ("energy_spectral", "energy_fd", "phi_defects", "phi_flow", "psi_defect_angle")})
bad = [n for n, ok in checks if not ok]
if bad: print("failed:", bad); sys.exit(1)
PY

# the polarity surface loads in VTK 9 when it is installed: 32 x 64 grid points + 2 per defect,
# 31 x 64 quads + 2 pole caps, one line per defect
if /usr/bin/python3 -c "import vtk" 2>/dev/null; then
    /usr/bin/python3 - "$d/syn/frames/polarity_000000.vtp" <<'PY' || fail "polarity vtp does not load as expected in VTK"
import sys, vtk
r = vtk.vtkXMLPolyDataReader(); r.SetFileName(sys.argv[1]); r.Update()
p = r.GetOutput()
names = [p.GetPointData().GetArrayName(i) for i in range(p.GetPointData().GetNumberOfArrays())]
ok = p.GetNumberOfPoints() == 2048 + 4 and p.GetNumberOfPolys() == 31 * 64 + 2 and p.GetNumberOfLines() == 2
ok = ok and all(n in names for n in ("polarity", "pmag", "potential_U", "stream_function", "defect_index"))
print("polarity vtp:", p.GetNumberOfPoints(), p.GetNumberOfPolys(), p.GetNumberOfLines(), names)
sys.exit(0 if ok else 1)
PY
fi

# --flow-csv: the same flow samples as CSV (skein sample's format)
"$SKEIN" analyze "$d/syn" --flow-csv "$d/syn/flow.csv" > "$d/flow.txt" || fail "analyze --flow-csv exited $?"
awk -F' = ' '$1 == "phi_flow" { if ($2 < 29.999999 || $2 > 30.000001) exit 1; found = 1 } END { exit !found }' "$d/flow.txt" \
    || fail "--flow-csv phi_flow: $(cat "$d/flow.txt")"

# B: real tiny run, perturbation, continuation
tiny_sphere_ini 0.25 0.5 > "$d/tiny.ini"
"$SKEIN" run "$d/tiny.ini" -o "$d/tiny.out" --quiet > /dev/null 2>&1 || fail "tiny run exited $?"
"$SKEIN" analyze "$d/tiny.out" --quiet || fail "analyze (tiny run) exited $?"
[ "$(wc -l < "$d/tiny.out/analysis.csv")" -ge 3 ] || fail "analysis.csv has too few rows"
# binary frames read back: the spectral energy from the frames' curvature is the run's own
python3 - "$d/tiny.out/analysis.csv" <<'PY' || fail "energy from binary frames differs from the series"
import csv, sys
for r in csv.DictReader(open(sys.argv[1])):
    a, b = float(r["energy_spectral"]), float(r["energy_series"])
    if abs(a - b) > 1e-9 * abs(b): print("frame", r["frame"], a, b); sys.exit(1)
PY
"$SKEIN" perturb "$d/tiny.out" --aspect 1.5 -o "$d/p15.ini" > "$d/perturb.txt" 2> "$d/perturb.err" || fail "perturb exited $?"
[ -s "$d/p15.skc" ] || fail "no p15.skc"
grep -q "overlap" "$d/perturb.err" && fail "perturb warned of overlapping fibers on a sparse bed"
# a crowded bed (300 fibers of radius 0.08 on R = 2): the map to AR 2 squeezes them into overlap,
# which perturb must report (the error-controlled stepper stalled on such states)
tiny_sphere_ini 0.01 0.01 | sed -e 's/^count = 24/count = 300/' -e 's/^t_final = 0.5/t_final = 0.01/' \
    -e '/^\[fibers\]/a radius = 0.08' > "$d/crowd.ini"
"$SKEIN" run "$d/crowd.ini" -o "$d/crowd.out" --quiet > /dev/null 2>&1 || fail "crowded run exited $?"
"$SKEIN" perturb "$d/crowd.out" --aspect 2 -o "$d/crowd2.ini" > "$d/crowd.txt" 2> "$d/crowd.err" || fail "perturb (crowded) exited $?"
grep -q "warning: fibers overlap in the moved state" "$d/crowd.err" || fail "perturb did not report the overlap: $(cat "$d/crowd.err")"
grep -q "^closest approach of two fibers" "$d/crowd.txt" || fail "perturb did not print the closest approach"
grep -q "^shape = spheroid" "$d/p15.ini" || fail "p15.ini is not a spheroid"
grep -q "^initial_state = p15.skc" "$d/p15.ini" || fail "p15.ini does not start from p15.skc"
# an output path that is not a regular file (a FIFO here; /dev/null in practice) is written in
# place: the crash-safe rename over it would replace the special file with a plain one
mkfifo "$d/pipe.ini"
cat "$d/pipe.ini" > "$d/pipe.txt" &
reader=$!
"$SKEIN" perturb "$d/tiny.out" --aspect 1.5 -o "$d/pipe.ini" > /dev/null || { kill $reader 2>/dev/null; fail "perturb to a FIFO exited $?"; }
if [ ! -p "$d/pipe.ini" ]; then
    kill $reader 2>/dev/null # still blocked on the FIFO the rename unlinked
    fail "perturb replaced the FIFO it wrote to by a regular file"
fi
wait $reader
grep -q "^shape = spheroid" "$d/pipe.txt" || fail "the FIFO did not carry the perturbed config"
echo "ok  an output path that is a FIFO stays one and carries the file"
"$SKEIN" run "$d/p15.ini" -o "$d/p15.out" --quiet > /dev/null 2>&1 || fail "run from the perturbed state exited $?"
python3 - "$d/tiny.out/series.csv" "$d/p15.out/series.csv" <<'PY' || fail "perturbed run did not start from the moved fibers"
import csv, sys
a = list(csv.DictReader(open(sys.argv[1])))[-1]
b = list(csv.DictReader(open(sys.argv[2])))[0]
ea, eb = float(a["energy"]), float(b["energy"])
print("energy: sphere last %.12g, spheroid first %.12g" % (ea, eb))
sys.exit(0 if abs(ea - eb) <= 1e-9 * abs(ea) else 1)
PY

# C: bad input
"$SKEIN" analyze "$d/nonexistent" 2>/dev/null; [ $? -eq 2 ] || fail "analyze on a missing dir should exit 2"
"$SKEIN" perturb "$d/tiny.out" -o "$d/x.ini" 2>/dev/null; [ $? -eq 2 ] || fail "perturb without --aspect should exit 2"
"$SKEIN" perturb "$d/p15.out" --aspect 1.5 -o "$d/x.ini" 2>/dev/null; [ $? -eq 2 ] || fail "perturb of a spheroid run should exit 2"
"$SKEIN" analyze "$d/syn" --grid 3 8 2>/dev/null; [ $? -eq 2 ] || fail "bad --grid should exit 2"
echo "cli_analyze: ok"
