#!/bin/sh
# `skein run` of the fiber model writes frames/fibers_NNNNNN.vtp that VTK 9 loads (ASCII and
# base64 binary), with one polyline of nodes + 2 points per fiber and the node arrays;
# series.csv has the common columns plus tip_x,tip_y,tip_z; bad fiber input exits 2.
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
py=/usr/bin/python3
here=$(cd "$(dirname "$0")" && pwd)

for bin in false true; do
    cat > "$d/f_$bin.ini" <<INI
[run]
dt = 0.05
t_final = 1
output_interval = 0.25
[periphery]
shape = none
[fibers]
nodes = 10
motor_force = 0.1
perturbation = 0.01
[fiber]
anchor = 0 0 0
direction = 0 0 1
[fiber]
anchor = 2 0 0
direction = 1 0 0
[fiber]
anchor = 0 2 0
direction = 0 1 1
[point_force]
position = 1 1 0.5
force = 0 0 0.2
[output]
vtk_binary = $bin
INI
    "$SKEIN" run "$d/f_$bin.ini" -o "$d/out_$bin" --quiet > "$d/log_$bin" 2>&1 || { cat "$d/log_$bin"; fail "run (vtk_binary = $bin) failed"; }
    n=$(ls "$d/out_$bin/frames"/fibers_*.vtp | wc -l)
    [ "$n" -eq 5 ] || fail "vtk_binary = $bin: $n frames, expected 5 (t = 0, 0.25, ..., 1)"
    if [ "$bin" = true ]; then
        grep -q 'format="binary"' "$d/out_$bin/frames/fibers_000000.vtp" || fail "binary frame is not binary"
    fi
    "$py" "$here/check_vtp.py" --points 36 --lines 3 --array tension --array curvature --array tangent \
        --array arclength --array velocity --cell-array fiber_id --cell-array polarity "$d/out_$bin/frames"/fibers_*.vtp || fail "VTK check failed (vtk_binary = $bin)"
    head -n 1 "$d/out_$bin/series.csv" | grep -q '^step,t,dt,energy,omega_x,omega_y,omega_z,phi_deg,max_speed,length_error,gmres_iters,tip_x,tip_y,tip_z' \
        || fail "series.csv header: $(head -n 1 "$d/out_$bin/series.csv")"
    rows=$(($(wc -l < "$d/out_$bin/series.csv") - 1))
    [ "$rows" -eq 5 ] || fail "series.csv has $rows rows, expected 5"
done
# ASCII and binary runs hold the same numbers: the two series are identical
cmp -s "$d/out_false/series.csv" "$d/out_true/series.csv" || fail "series differ between ASCII and binary runs"

# [fibers] count without a sphere to place them on: usage error naming the file
printf '[periphery]\nshape = none\n[fibers]\ncount = 4\n' > "$d/bad.ini"
out=$("$SKEIN" run "$d/bad.ini" -o "$d/bad.out" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "bad placement: exit $rc, expected 2 ($out)"
case "$out" in *"$d/bad.ini"*) ;; *) fail "bad placement message does not name the file: $out";; esac
echo "ok: vtp frames load in VTK, series columns present, bad input exits 2"
