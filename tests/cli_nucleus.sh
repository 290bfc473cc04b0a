#!/bin/sh
# skein run with a [nucleus] in the fiber model: series.csv has nucleus_fx .. nucleus_tz,
# 1 and 2 threads give byte-identical series, and a run split at a checkpoint and resumed
# equals the straight run (the nucleus density is rebuilt from the saved state).
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
mk() { # t_final threads
cat > "$d/n$1_$2.ini" <<EOC
[run]
dt = 0.01
t_final = $1
output_interval = 0.1
checkpoint_interval = 0.2
threads = $2
[periphery]
shape = sphere
radius = 2
nodes = 200
[fibers]
count = 12
nodes = 12
motor_force = 0.2
perturbation = 0.05
[nucleus]
center = 0.1 0 0.05
radius = 0.6
nodes = 72
EOC
}
mk 0.4 1; mk 0.4 2; mk 0.2 1
"$SKEIN" run "$d/n0.4_1.ini" -o "$d/a" --quiet || fail "run with a nucleus failed"
head -n 1 "$d/a/series.csv" | grep -q ',nucleus_fx,nucleus_fy,nucleus_fz,nucleus_tx,nucleus_ty,nucleus_tz$' ||
    fail "series.csv lacks the nucleus columns: $(head -n 1 "$d/a/series.csv")"
python3 - "$d/a/series.csv" <<'EOP' || fail "nucleus columns not finite / all zero"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 5, len(rows)
f = [[float(r[k]) for k in ('nucleus_fx', 'nucleus_fy', 'nucleus_fz', 'nucleus_tx', 'nucleus_ty', 'nucleus_tz')] for r in rows]
assert all(math.isfinite(v) for r in f for v in r)
assert any(abs(v) > 0 for v in f[-1])
EOP
[ -s "$d/a/nucleus.vtp" ] || fail "no nucleus.vtp"
echo "ok  series.csv has finite nucleus_fx .. nucleus_tz; nucleus.vtp written"
"$SKEIN" run "$d/n0.4_2.ini" -o "$d/b" --quiet || fail "2-thread run failed"
cmp -s "$d/a/series.csv" "$d/b/series.csv" || fail "1 and 2 threads differ"
echo "ok  1 and 2 threads byte-identical"
"$SKEIN" run "$d/n0.2_1.ini" -o "$d/c" --quiet || fail "half run failed"
"$SKEIN" run "$d/n0.4_1.ini" -o "$d/c" --resume --quiet || fail "resume failed"
cmp -s "$d/a/series.csv" "$d/c/series.csv" || fail "split + resume differs from the straight run"
cmp -s "$d/a/checkpoint.skc" "$d/c/checkpoint.skc" || fail "checkpoints differ after resume"
echo "ok  split + --resume byte-identical to the straight run"
