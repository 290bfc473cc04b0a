#!/bin/sh
# skein run with [carpet]: a tiny sphere with a nucleus runs, series.csv has the carpet
# columns and a step-0 row, the swirl_z start turns the fluid about +z, frames are written,
# a resume continues (bit-exact with the chi fixed point), bad carpet input exits 2 with a message naming the file,
# and the meridian output finds no cell in a rigid swirl and two once the bed tilts, and
# measures the non-axisymmetric flow of an off-axis nucleus (none with the nucleus on the axis).
set -u
S=${SKEIN:?SKEIN must name the skein driver}
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cat > "$d/c.ini" <<'INI'
[run]
dt = 0.05
t_final = 0.2
output_interval = 0.1
checkpoint_interval = 0.1
adaptive = false
[periphery]
shape = sphere
radius = 1
offset = 1
[carpet]
activity = 3
chi = 0.2
offset = 0.15
nodes = 288
initial = swirl_z
[nucleus]
center = 0 0 0.1
radius = 0.25
nodes = 72
[output]
flow_slices = 1
flow_resolution = 8
INI
"$S" run "$d/c.ini" -o "$d/out" --quiet > "$d/log" 2>&1 || { cat "$d/log"; fail "run exit $?"; }
h=$(head -n 1 "$d/out/series.csv")
for col in step omega_z phi_deg max_speed rigid_fraction nucleus_fx nucleus_tz defect1_x; do
    echo "$h" | tr ',' '\n' | grep -qx "$col" || fail "series.csv lacks column $col"
done
[ "$(sed -n 2p "$d/out/series.csv" | cut -d, -f1)" = 0 ] || fail "first row is not step 0"
[ "$(wc -l < "$d/out/series.csv")" -eq 4 ] || fail "expected 3 rows (t = 0, 0.1, 0.2)"
oz=$(sed -n 2p "$d/out/series.csv" | cut -d, -f7)
awk -v v="$oz" 'BEGIN { exit !(v > 0) }' || fail "swirl_z should turn the fluid about +z (omega_z = $oz)"
for f in frames/carpet_000000.vtp frames/defects_000002.vtp frames/flow_000001.vtp wall.vtp nucleus.vtp; do
    [ -s "$d/out/$f" ] || fail "missing $f"
done
# resume to a later time gives the same rows as far as they overlap
sed 's/t_final = 0.2/t_final = 0.3/' "$d/c.ini" > "$d/c2.ini"
"$S" run "$d/c2.ini" -o "$d/out" --resume --quiet > "$d/log2" 2>&1 || { cat "$d/log2"; fail "resume exit"; }
[ "$(tail -n 1 "$d/out/series.csv" | cut -d, -f2)" = 0.29999999999999999 ] ||
    [ "$(tail -n 1 "$d/out/series.csv" | cut -d, -f2)" = 0.30000000000000004 ] ||
    [ "$(tail -n 1 "$d/out/series.csv" | cut -d, -f2)" = 0.29999999999999993 ] || fail "resume did not reach t = 0.3"
# exact resume: the uninterrupted run to t = 0.3 has the same series bytes
"$S" run "$d/c2.ini" -o "$d/straight" --quiet > "$d/log3" 2>&1 || fail "straight run"
cmp -s "$d/straight/series.csv" "$d/out/series.csv" || { diff "$d/straight/series.csv" "$d/out/series.csv" | head -5; fail "resumed series differs from the straight run"; }
# skein sample: the t = 0 flow of the config at given points; a point outside the fluid exits 2
printf 'x,y,z\n0,0,0.5\n0.5,0,0\n' > "$d/pts.csv"
"$S" sample "$d/c.ini" --points "$d/pts.csv" -o "$d/u.csv" > "$d/ls" 2>&1 || { cat "$d/ls"; fail "sample exit"; }
[ "$(wc -l < "$d/u.csv")" -eq 3 ] || fail "sample wrote $(wc -l < "$d/u.csv") lines"
# (0.5, 0, 0) is on the x axis: swirl_z moves it along +y
uy=$(sed -n 3p "$d/u.csv" | cut -d, -f5)
awk -v v="$uy" 'BEGIN { exit !(v > 0) }' || fail "sampled u_y at (0.5,0,0) = $uy, expected > 0"
printf 'x,y,z\n0,0,0.1\n' > "$d/bad.csv"
"$S" sample "$d/c.ini" --points "$d/bad.csv" > "$d/ls2" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "sample of a point inside the nucleus: exit $rc, expected 2"
# bad input: carpet without a closed wall, and a nucleus reaching into the carpet
sed 's/shape = sphere/shape = none/' "$d/c.ini" > "$d/bad1.ini"
"$S" run "$d/bad1.ini" -o "$d/b1" --quiet > "$d/e1" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "shape = none: exit $rc, expected 2"
grep -q "bad1.ini" "$d/e1" || fail "message does not name the file: $(cat "$d/e1")"
sed 's/center = 0 0 0.1/center = 0 0 0.7/' "$d/c.ini" > "$d/bad2.ini"
"$S" run "$d/bad2.ini" -o "$d/b2" --quiet > "$d/e2" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "nucleus in the carpet: exit $rc, expected 2"
sed 's/activity = 3/activity = 3\nrestoring = 50/' "$d/c.ini" > "$d/bad3.ini"
"$S" run "$d/bad3.ini" -o "$d/b3" --quiet > "$d/e3" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "restoring x dt < 2" "$d/e3" || fail "dt above the explicit limit: exit $rc: $(cat "$d/e3")"
# solver = bie: with the nucleus off the x axis it takes the coupled-bodies path, with the
# nucleus on the axis the joint per-mode one; both run, and a resume is bit-exact with the
# straight run
sed 's/initial = swirl_z/initial = swirl_z\nsolver = bie/' "$d/c.ini" > "$d/bie0.ini"
sed 's/t_final = 0.2/t_final = 0.3/' "$d/bie0.ini" > "$d/bie02.ini"
"$S" run "$d/bie0.ini" -o "$d/bb" --quiet > "$d/e4" 2>&1 || { cat "$d/e4"; fail "bie with an off-axis nucleus"; }
"$S" run "$d/bie02.ini" -o "$d/bb" --resume --quiet > "$d/e4r" 2>&1 || { cat "$d/e4r"; fail "bie off-axis resume"; }
"$S" run "$d/bie02.ini" -o "$d/bbs" --quiet > "$d/e4s" 2>&1 || fail "bie off-axis straight run"
cmp -s "$d/bbs/series.csv" "$d/bb/series.csv" || { diff "$d/bbs/series.csv" "$d/bb/series.csv" | head -5; fail "bie off-axis: resumed series differs"; }
sed 's/center = 0 0 0.1/center = 0.1 0 0/' "$d/bie0.ini" > "$d/bie.ini"
sed 's/t_final = 0.2/t_final = 0.3/' "$d/bie.ini" > "$d/bie2.ini"
"$S" run "$d/bie.ini" -o "$d/bo" --quiet > "$d/l5" 2>&1 || { cat "$d/l5"; fail "bie run"; }
"$S" run "$d/bie2.ini" -o "$d/bo" --resume --quiet > "$d/l6" 2>&1 || { cat "$d/l6"; fail "bie resume"; }
"$S" run "$d/bie2.ini" -o "$d/bs" --quiet > "$d/l7" 2>&1 || fail "bie straight run"
cmp -s "$d/bs/series.csv" "$d/bo/series.csv" || { diff "$d/bs/series.csv" "$d/bo/series.csv" | head -5; fail "bie: resumed series differs"; }
oz=$(sed -n 2p "$d/bo/series.csv" | cut -d, -f7)
awk -v v="$oz" 'BEGIN { exit !(v > 0) }' || fail "bie: swirl_z should turn the fluid about +z (omega_z = $oz)"
# [output] meridian: a swirl about the long axis x starts as a pure rotation (no meridional
# flow: no cell); the restoring torque tilts the bed toward the normal and drives a meridional
# flow of two counter-rotating cells, one on each side of the equator, with psi ~ 0 at the wall
sed -e 's/initial = swirl_z/initial = swirl_x/' -e 's/flow_slices = 1/flow_slices = 0\nmeridian = 21/' "$d/bie.ini" > "$d/mer.ini"
"$S" run "$d/mer.ini" -o "$d/mo" --quiet > "$d/l8" 2>&1 || { cat "$d/l8"; fail "meridian run"; }
for f in meridian_000000.vtp meridian_000002.csv meridian_cells_000000.csv meridian_cells_000002.csv; do
    [ -s "$d/mo/frames/$f" ] || fail "missing frames/$f"
done
for a in psi velocity meridional_velocity fluid cell asymmetry; do
    grep -q "Name=\"$a\"" "$d/mo/frames/meridian_000002.vtp" || fail "meridian vtp lacks array $a"
done
[ "$(sed -n 2p "$d/mo/frames/meridian_cells_000000.csv" | cut -d, -f1)" = 0 ] || fail "rigid swirl: cells at t = 0: $(cat "$d/mo/frames/meridian_cells_000000.csv")"
awk -F, 'NR == 2 { n = $1; cl = $4; s0 = $7; x0 = $8 } NR == 3 { s1 = $7; x1 = $8 }
    END { exit !(n == 2 && cl < 0.02 && s0 * s1 < 0 && x0 * x1 < 0) }' "$d/mo/frames/meridian_cells_000002.csv" ||
    fail "meridian cells at t = 0.2: $(cat "$d/mo/frames/meridian_cells_000002.csv")"
# the axisymmetric run: no non-axisymmetric part, both sectors (half-planes phi = 0, pi) equal
for f in meridian_sectors_000002.csv meridian_sector_cells_000002.csv meridian_summary_000002.csv; do
    [ -s "$d/mo/frames/$f" ] || fail "missing frames/$f"
done
awk -F, 'NR == 2 { exit !($1 == 8 && $3 < 1e-12 && $5 == $6 && $7 == 0) }' "$d/mo/frames/meridian_summary_000002.csv" ||
    fail "on-axis nucleus: summary $(cat "$d/mo/frames/meridian_summary_000002.csv")"
awk -F, 'NR > 1 && $1 == 0 { p[$7] = $11 } NR > 1 && $1 == 1 { q[$7] = $11 }
    END { for (k in p) if (!(k in q) || (p[k] - q[k])^2 > 1e-24) exit 1 }' "$d/mo/frames/meridian_sector_cells_000002.csv" ||
    fail "on-axis nucleus: sectors differ: $(cat "$d/mo/frames/meridian_sector_cells_000002.csv")"
# an off-axis nucleus (mfs): 32 azimuths from the nucleus's, a non-axisymmetric flow, slower
# on the shell around the nucleus than on its mirror image x -> -x
sed -e 's/solver = bie/solver = mfs/' -e 's/center = 0.1 0 0/center = 0.2 0 0.3/' "$d/mer.ini" > "$d/moff.ini"
"$S" run "$d/moff.ini" -o "$d/mf" --quiet > "$d/l9" 2>&1 || { cat "$d/l9"; fail "meridian run, off-axis nucleus"; }
awk -F, 'NR == 2 { exit !($1 == 32 && ($2 - 1.5707963)^2 < 1e-12 && $3 > 1e-4 && $4 > 0.05 && $9 > 0 && $12 < 1) }' \
    "$d/mf/frames/meridian_summary_000002.csv" ||
    fail "off-axis nucleus: summary $(cat "$d/mf/frames/meridian_summary_000002.csv")"
# tools/carpet_splay.py: the polarity of the off-axis run against the axisymmetric one, node by
# node: equal at t = 0 (same start), apart once the flows differ; bad input exits 2
SPLAY="$(dirname "$0")/../tools/carpet_splay.py"
python3 "$SPLAY" "$d/mf" "$d/mo" --frame 0 --near 0.45 > "$d/sp0" || fail "splay t = 0: $(cat "$d/sp0")"
grep -q "^near (d < 0.45): 12 nodes, angle of P mean 0.000 max 0.000" "$d/sp0" || fail "splay t = 0: $(cat "$d/sp0")"
python3 "$SPLAY" "$d/mf" "$d/mo" -o "$d/sp.csv" > "$d/sp2" || fail "splay: $(cat "$d/sp2")"
awk -F, 'NR > 1 && $7 > m { m = $7 } END { exit !(NR == 289 && m > 0.01) }' "$d/sp.csv" || fail "splay at t = 0.2: $(cat "$d/sp2")"
# tools/carpet_axis_cells.py: the closed-form two-cell flow about a tilted axis (--selftest);
# on the off-axis run its frame about x is the meridian output's (same integrals on another
# grid: energy fraction, max psi, cell count), its axis is the series' phi, --axis 1,0,0 makes
# the two frames equal; bad input exits 2
AXC="$(dirname "$0")/../tools/carpet_axis_cells.py"
python3 "$AXC" --selftest > "$d/ax0" || fail "axis cells selftest: $(cat "$d/ax0")"
python3 "$AXC" "$d/mf" --skein "$S" --ns 21 --nr 14 --naz 16 > "$d/ax1" || fail "axis cells: $(cat "$d/ax1")"
val() { sed -n "s/^$1 = //p" "$2"; }
awk -F, -v e="$(val x.nonaxisym_energy "$d/ax1")" 'NR == 2 { exit !((e - $3)^2 < (0.05 * $3)^2) }' \
    "$d/mf/frames/meridian_summary_000002.csv" || fail "axis cells about x: energy $(val x.nonaxisym_energy "$d/ax1")"
awk -F, -v p="$(val x.max_abs_psi "$d/ax1")" -v n="$(val x.cells "$d/ax1")" \
    'NR == 2 { exit !((p - $3)^2 < (0.05 * $3)^2 && n == $1) }' "$d/mf/frames/meridian_cells_000002.csv" ||
    fail "axis cells about x: psi $(val x.max_abs_psi "$d/ax1"), cells $(val x.cells "$d/ax1")"
awk -F, -v a="$(val axis_to_x_deg "$d/ax1")" 'NR == 4 { exit !((a - $8)^2 < 1e-6) }' "$d/mf/series.csv" ||
    fail "axis cells: axis at $(val axis_to_x_deg "$d/ax1") deg from x"
python3 "$AXC" "$d/mf" --skein "$S" --ns 21 --nr 14 --naz 16 --axis 1,0,0 > "$d/ax2" || fail "axis cells --axis"
[ "$(sed -n 's/^omega\.//p' "$d/ax2")" = "$(sed -n 's/^x\.//p' "$d/ax2")" ] || fail "axis cells: --axis 1,0,0 differs from x"
python3 "$AXC" "$d/none" --skein "$S" > "$d/ax3" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "run.ini" "$d/ax3" || fail "axis cells on a missing run: exit $rc: $(cat "$d/ax3")"
# tools/tracer_cells.py: closed-form paths (--selftest: none cross in an axisymmetric two-cell
# flow, many once a transverse rotation is added). On the axisymmetric run (on-axis nucleus):
# psi is constant on the paths of its swirl and meridional flow, so none cross and psi drifts
# little over t = 6 (a fraction of a swirl period), which a frame or grid mismatch between the sampled flow and psi
# would break; starts have |psi| >= 0.25 max with psi of their sign; the same seed gives the
# same paths; bad input exits 2
TRC="$(dirname "$0")/../tools/tracer_cells.py"
python3 "$TRC" --selftest > "$d/tr0" || fail "tracer selftest: $(cat "$d/tr0")"
for k in 1 2; do
    python3 "$TRC" "$d/mo" --skein "$S" --ns 21 --nr 14 --naz 16 --h 0.1 --tracers 3 --time 6 \
        -o "$d/trc$k.csv" > "$d/tr$k" 2> /dev/null || fail "tracers: $(cat "$d/tr$k")"
done
cmp -s "$d/tr1" "$d/tr2" && cmp -s "$d/trc1.csv" "$d/trc2.csv" || fail "tracers: not repeatable"
grep -q "^crossed_all.T = 0/6 = " "$d/tr1" && grep -q "^put_back: 0 of 6 tracers" "$d/tr1" &&
    awk -v p="$(val psi_drift_max "$d/tr1")" 'BEGIN { exit !(p < 0.05) }' || fail "tracers, axisymmetric: $(cat "$d/tr1")"
awk -F, -v m="$(val max_abs_psi "$d/tr1")" 'NR > 1 { n++; if ($1 * $2 < 0.25 * m * 0.999999) bad++ } END { exit !(n == 6 && !bad) }' \
    "$d/trc1.csv" || fail "tracers: starts $(cat "$d/trc1.csv")"
# the same about +z (swirl_z, nucleus on z: its cells are about Omega, not the long axis x):
# the tool must take the run's Omega (with x for the axis psi drifts by 20-40 %: measured)
python3 "$TRC" "$d/bb" --skein "$S" --ns 21 --nr 14 --naz 16 --h 0.1 --tracers 3 --time 6 \
    -o "$d/trz.csv" > "$d/trz" 2> /dev/null || fail "tracers about z: $(cat "$d/trz")"
grep -q "^axis = 0.000000 0.000000 1.000000" "$d/trz" && grep -q "^crossed_all.T = 0/6 = " "$d/trz" &&
    awk -v p="$(val psi_drift_max "$d/trz")" 'BEGIN { exit !(p < 0.05) }' || fail "tracers about z: $(cat "$d/trz")"
python3 "$TRC" "$d/mo" --skein "$S" --h 0 > "$d/tr3" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "h > 0" "$d/tr3" || fail "tracers with --h 0: exit $rc: $(cat "$d/tr3")"
python3 "$TRC" "$d/none" --skein "$S" > "$d/tr4" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "run.ini" "$d/tr4" || fail "tracers on a missing run: exit $rc: $(cat "$d/tr4")"
sed -e 's/nodes = 288/nodes = 200/' -e 's/t_final = 0.2/t_final = 0.05/' "$d/mer.ini" > "$d/m200.ini"
"$S" run "$d/m200.ini" -o "$d/m2" --quiet > "$d/l10" 2>&1 || { cat "$d/l10"; fail "200-node run"; }
python3 "$SPLAY" "$d/mf" "$d/m2" > "$d/sp4" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "different wall grids" "$d/sp4" || fail "splay on different grids: exit $rc: $(cat "$d/sp4")"
sed 's/shape = sphere/shape = ellipsoid\naxes = 1.2 1 0.9/' "$d/mer.ini" | sed 's/solver = bie/solver = mfs/' > "$d/bad4.ini"
"$S" run "$d/bad4.ini" -o "$d/b4" --quiet > "$d/e5" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "meridian needs a cell of revolution" "$d/e5" || fail "meridian on an ellipsoid: exit $rc: $(cat "$d/e5")"
echo "ok"
