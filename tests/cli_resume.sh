#!/bin/sh
# Long runs that survive (issue 6): 1 vs 2 threads, split + --resume, SIGINT + --resume and
# repeated kill -9 + --resume all give series.csv and checkpoint.skc byte-identical to one
# uninterrupted run; after every kill the checkpoint loads and series.csv parses as CSV.
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
mk() { # t_final threads
two_fibers_ini "$1" 5 25 "$2" > "$d/c$1_$2.ini"
cat >> "$d/c$1_$2.ini" <<EOC
[point_force]
position = 0 1 0.5
force = 0.001 0 0
t_end = 20
EOC
}
mk 300 1; mk 300 2; mk 150 1
csv_ok() { python3 - "$1" <<'EOP' || fail "$1 is not a valid CSV"
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline='')))
assert rows and rows[0][0] == 'step', 'no header'
n = len(rows[0])
for i, r in enumerate(rows[1:]):
    assert len(r) == n, 'row %d has %d fields, header %d' % (i + 1, len(r), n)
    [float(v) for v in r]
EOP
}
# wait until DIR/series.csv has at least N lines (or the process is gone)
wait_rows() {
    i=0
    while [ $i -lt 400 ]; do
        [ -f "$1/series.csv" ] && [ "$(wc -l < "$1/series.csv")" -ge "$2" ] && return 0
        kill -0 "$3" 2>/dev/null || return 0
        sleep 0.02; i=$((i + 1))
    done
}
same() { cmp -s "$1" "$2" || fail "$3: $1 and $2 differ"; }

"$SKEIN" run "$d/c300_1.ini" -o "$d/ref" --quiet 2>/dev/null || fail "reference run failed"
rows=$(wc -l < "$d/ref/series.csv")
[ "$rows" -eq 62 ] || fail "reference series has $rows lines, expected 62 (header + t = 0, 5, .., 300)"
csv_ok "$d/ref/series.csv"

# 2 threads
if "$SKEIN" info | grep -q "port *posix"; then
    "$SKEIN" run "$d/c300_2.ini" -o "$d/t2" --quiet 2>/dev/null || fail "2-thread run failed"
    same "$d/ref/series.csv" "$d/t2/series.csv" "1 vs 2 threads"
    same "$d/ref/checkpoint.skc" "$d/t2/checkpoint.skc" "1 vs 2 threads"
    echo "ok  1 and 2 threads: identical series.csv and checkpoint"
fi

# split in two: t_final 30, then extend to 60 with --resume
"$SKEIN" run "$d/c150_1.ini" -o "$d/split" --quiet 2>/dev/null || fail "first half failed"
"$SKEIN" run "$d/c300_1.ini" -o "$d/split" --resume --quiet 2>/dev/null || fail "resume failed"
same "$d/ref/series.csv" "$d/split/series.csv" "split + resume"
same "$d/ref/checkpoint.skc" "$d/split/checkpoint.skc" "split + resume"
echo "ok  150 + resume to 300: identical to one run of 300"

# SIGINT mid-run: exit non-zero, says how to resume, resume completes identically
"$SKEIN" run "$d/c300_1.ini" -o "$d/int" --quiet 2>"$d/int.err" &
pid=$!; wait_rows "$d/int" 20 $pid; kill -INT $pid; wait $pid; rc=$?
if [ $rc -eq 0 ]; then echo "note: run finished before SIGINT arrived"; else
    [ $rc -eq 130 ] || fail "SIGINT: exit $rc, expected 130"
    grep -q "resume with: skein run" "$d/int.err" || fail "SIGINT message lacks the resume command: $(cat "$d/int.err")"
    csv_ok "$d/int/series.csv"
    "$SKEIN" run "$d/c300_1.ini" -o "$d/int" --resume --quiet 2>/dev/null || fail "resume after SIGINT failed"
fi
same "$d/ref/series.csv" "$d/int/series.csv" "SIGINT + resume"
same "$d/ref/checkpoint.skc" "$d/int/checkpoint.skc" "SIGINT + resume"
echo "ok  SIGINT ($(grep -o 'interrupted at t = [0-9.e+-]*' "$d/int.err" | head -1)) + resume: identical"

# kill -9 at random moments, five times, resuming each time
"$SKEIN" run "$d/c300_1.ini" -o "$d/kill" --quiet 2>/dev/null &
pid=$!; wait_rows "$d/kill" 8 $pid; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
for i in 1 2 3 4 5; do
    [ -f "$d/kill/checkpoint.skc" ] || fail "kill $i: no checkpoint"
    csv_ok "$d/kill/series.csv"
    ls "$d/kill" "$d/kill/frames" | grep -q '\.tmp\.' && echo "  (a temporary file was left by the kill; readers ignore *.tmp.*)"
    "$SKEIN" run "$d/c300_1.ini" -o "$d/kill" --resume --quiet 2>"$d/kill.err" &
    pid=$!; wait_rows "$d/kill" $((8 + 9 * i)) $pid; sleep "0.0$(( (i * 37) % 9 + 1 ))"; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
    grep -q "cannot\|corrupt\|truncated" "$d/kill.err" && fail "kill $i: resume refused: $(cat "$d/kill.err")"
done
"$SKEIN" run "$d/c300_1.ini" -o "$d/kill" --resume --quiet 2>/dev/null || fail "final resume after kills failed"
csv_ok "$d/kill/series.csv"
same "$d/ref/series.csv" "$d/kill/series.csv" "kill -9 x6 + resume"
same "$d/ref/checkpoint.skc" "$d/kill/checkpoint.skc" "kill -9 x6 + resume"
echo "ok  six kill -9 + resume: identical series.csv and checkpoint"

# refusals: physics changed, corrupt checkpoint, foreign file
sed 's/motor_force = 0.225/motor_force = 0.2/' "$d/c300_1.ini" > "$d/changed.ini"
out=$("$SKEIN" run "$d/changed.ini" -o "$d/ref" --resume 2>&1); rc=$?
[ $rc -eq 2 ] || fail "changed physics: exit $rc"
case "$out" in *"configuration changed in a way that affects the physics"*) echo "ok  refuses a changed config";; *) fail "changed physics: $out";; esac
cp -r "$d/ref" "$d/bad"
python3 -c "import sys; p=sys.argv[1]; b=bytearray(open(p,'rb').read()); b[-5]^=0xff; open(p,'wb').write(b)" "$d/bad/checkpoint.skc"
out=$("$SKEIN" run "$d/c300_1.ini" -o "$d/bad" --resume 2>&1); rc=$?
[ $rc -eq 2 ] || fail "corrupt checkpoint: exit $rc"
case "$out" in *"corrupt (CRC mismatch)"*) echo "ok  refuses a corrupt checkpoint";; *) fail "corrupt: $out";; esac
head -c 100 "$d/ref/checkpoint.skc" > "$d/bad/checkpoint.skc"
out=$("$SKEIN" run "$d/c300_1.ini" -o "$d/bad" --resume 2>&1); rc=$?
case "$out" in *"truncated checkpoint"*) [ $rc -eq 2 ] && echo "ok  refuses a truncated checkpoint";; *) fail "truncated: $out";; esac
python3 -c "import sys; open(sys.argv[1],'wb').write(b'PK\x03\x04' + b'not a checkpoint ' * 20)" "$d/bad/checkpoint.skc"
out=$("$SKEIN" run "$d/c300_1.ini" -o "$d/bad" --resume 2>&1); rc=$?
case "$out" in *"not a skein checkpoint"*) [ $rc -eq 2 ] && echo "ok  refuses a foreign file";; *) fail "foreign: $out";; esac
echo "resume and determinism checks pass"
