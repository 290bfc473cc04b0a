#!/bin/sh
# Speed near the panel-A nucleus against the same points without it and against the mirror
# points (x -> -x): spheres of radius f a_N (f = 1.15, 1.5, 2) about the nucleus centre
# (0.6, 0, 0.22), a_N = 0.35, 8 x 16 directions (weight sin t), the points inside the fluid of
# both runs (panel A: wall and nucleus; the wall at 0.98 of its semi-axes). Flow of the last
# checkpoint (t = 30) of each run directory.
# usage: shells.sh SKEIN PANEL_A_DIR REFERENCE_DIR > shells.csv
set -eu
S=$1; A=$2; R=$3
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
for mirror in 1 -1; do
awk -v m=$mirror 'BEGIN { print "x,y,z,f,w"; cx = 0.6; cy = 0; cz = 0.22; a = 0.35; pi = 3.14159265358979
  split("1.15 1.5 2", F, " ")
  for (k = 1; k <= 3; k++) for (i = 0; i < 8; i++) for (j = 0; j < 16; j++) {
    t = pi * (i + 0.5) / 8; p = 2 * pi * j / 16; r = F[k] * a
    x = cx + r * cos(t); y = cy + r * sin(t) * cos(p); z = cz + r * sin(t) * sin(p)
    if ((x / 1.5)^2 + y^2 + z^2 >= 0.98^2 || (-x / 1.5)^2 + y^2 + z^2 >= 0.98^2) continue
    printf "%.17g,%.17g,%.17g,%s,%.17g\n", m * x, y, z, F[k], sin(t) } }' > "$d/p$mirror.full"
cut -d, -f1-3 "$d/p$mirror.full" > "$d/p$mirror.csv"
done
# one sample call per run (the MFS factorises its system once per call)
n=$(($(wc -l < "$d/p1.csv") - 1))
{ cat "$d/p1.csv"; tail -n +2 "$d/p-1.csv"; } > "$d/both.csv"
"$S" sample "$A" --points "$d/both.csv" -o "$d/aboth.csv" 2> "$d/log"
head -n $((n + 1)) "$d/aboth.csv" > "$d/a1.csv"
{ head -n 1 "$d/aboth.csv"; tail -n +$((n + 2)) "$d/aboth.csv"; } > "$d/a-1.csv"
"$S" sample "$R" --points "$d/p1.csv" -o "$d/r1.csv" 2>> "$d/log"
grep "state of" "$d/log" | sed 's/^/# /' >&2
echo "shell_factor,points,speed_panel_a,speed_reference_same_points,speed_panel_a_mirror,ratio_to_reference,ratio_to_mirror"
paste -d, "$d/p1.full" "$d/a1.csv" "$d/r1.csv" "$d/a-1.csv" | awk -F, 'NR > 1 {
  f = $4; w = $5; sa = sqrt($9^2 + $10^2 + $11^2); sr = sqrt($15^2 + $16^2 + $17^2); sm = sqrt($21^2 + $22^2 + $23^2)
  W[f] += w; A[f] += w * sa; R[f] += w * sr; M[f] += w * sm; N[f]++ }
  END { n = split("1.15 1.5 2", F, " "); for (k = 1; k <= n; k++) { f = F[k]
    printf "%s,%d,%.6g,%.6g,%.6g,%.4f,%.4f\n", f, N[f], A[f] / W[f], R[f] / W[f], M[f] / W[f], A[f] / R[f], A[f] / M[f] } }'
