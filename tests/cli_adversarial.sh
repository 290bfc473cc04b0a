#!/bin/sh
# Runs that cannot be silently corrupted (issue 20): kill -9 at random moments (also before
# the first checkpoint), truncated, extended and edited series.csv, edited checkpoints with
# valid CRCs, a second run into a used directory, impossible configs, and (as root, where
# mount works) a full disk on a small tmpfs. Every case either ends in the uninterrupted
# run's bytes or exits 2 with a message; series.csv never holds a NUL byte.
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); mnt=""; stopped=""
cleanup() { [ -n "$stopped" ] && kill -CONT "$stopped" 2>/dev/null; [ -n "$mnt" ] && umount "$mnt" 2>/dev/null; rm -rf "$d"; }
trap cleanup EXIT
two_fibers_ini 40 2 10 1 > "$d/c.ini"
run() { "$SKEIN" run "$@" --quiet 2>>"$d/stderr.log"; }
no_nul() { python3 -c "import sys; sys.exit(b'\0' in open(sys.argv[1],'rb').read())" "$1" || fail "$2: NUL byte in $1"; }
# the run directory equals the reference: series, checkpoint and every frame
same_run() {
    cmp -s "$d/ref/series.csv" "$1/series.csv" || fail "$2: series.csv differs from the uninterrupted run"
    cmp -s "$d/ref/checkpoint.skc" "$1/checkpoint.skc" || fail "$2: checkpoint differs from the uninterrupted run"
    diff -r "$d/ref/frames" "$1/frames" > /dev/null || fail "$2: frames/ differs from the uninterrupted run"
}
expect2() { # label, substring, command...
    label=$1; want=$2; shift 2
    out=$("$@" 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "$label: exit $rc, expected 2: $out"
    case "$out" in *"$want"*) echo "ok  $label: $(printf '%s' "$out" | head -n 1 | cut -c1-200)";; *) fail "$label: message lacks '$want': $out";; esac
}
# patch a checkpoint header field (offset, struct format, value) and recompute the header CRC
patch_ckpt() {
    python3 - "$@" <<'EOP'
import struct, sys, zlib
path, off, fmt, val = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
b = bytearray(open(path, 'rb').read())
v = val.encode().ljust(16, b'\0') if fmt == '16s' else (float(val) if fmt == '<d' else int(val))
struct.pack_into(fmt, b, off, v)
struct.pack_into('<I', b, 212, zlib.crc32(bytes(b[:212])) & 0xffffffff)
open(path, 'wb').write(b)
EOP
}

run "$d/c.ini" -o "$d/ref" || fail "reference run failed"
rows=$(wc -l < "$d/ref/series.csv")
[ "$rows" -eq 22 ] || fail "reference series has $rows lines, expected 22"

# a second run into a used directory is refused; --force clears it and reruns exactly
expect2 "second run into a used directory" "already exists and is not empty" "$SKEIN" run "$d/c.ini" -o "$d/ref"
cp -r "$d/ref" "$d/force"; : > "$d/force/frames/fibers_000999.vtp"
run "$d/c.ini" -o "$d/force" --force || fail "--force run failed"
same_run "$d/force" "--force over an old run (with a stale frame)"
echo "ok  --force clears the old run (stale frames too) and reruns it exactly"

# a run killed before its first checkpoint resumes (starts over) to the uninterrupted result
mkdir -p "$d/early/frames"; head -n 1 "$d/ref/series.csv" > "$d/early/series.csv"; : > "$d/early/log.txt"
run "$d/c.ini" -o "$d/early" --resume || fail "resume without a checkpoint failed"
same_run "$d/early" "resume before the first checkpoint"
echo "ok  a run stopped before its first checkpoint resumes to the uninterrupted result"

# kill -9 at random moments (from the first milliseconds on), resume each time
i=0; kills=""
while [ $i -lt 8 ]; do
    # the first kills land in the first milliseconds (model set-up, step-0 output), then anywhere
    delay=$(python3 -c "import random; print('%.3f' % random.uniform(0.0, 0.02 if $i < 2 else 0.5 if $i < 4 else 1.5))")
    # "$SKEIN" itself in the background (a shell function would run in a subshell, and the kill
    # would hit the subshell, not skein)
    if [ $i -eq 0 ]; then "$SKEIN" run "$d/c.ini" -o "$d/kill" --quiet 2>>"$d/kill.log" &
    else "$SKEIN" run "$d/c.ini" -o "$d/kill" --resume --quiet 2>>"$d/kill.log" & fi
    pid=$!; sleep "$delay"; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
    kills="$kills $delay"
    [ -f "$d/kill/checkpoint.skc" ] || kills="$kills(before the first checkpoint)"
    [ -f "$d/kill/series.csv" ] && no_nul "$d/kill/series.csv" "kill at $delay s"
    i=$((i + 1))
done
grep -q "cannot be continued\|does not belong\|corrupt\|truncated\|CRC" "$d/kill.log" && fail "a resume after a kill was refused: $(grep -v '^t = ' "$d/kill.log")"
run "$d/c.ini" -o "$d/kill" --resume || fail "final resume after kills failed: $(tail -n 3 "$d/stderr.log")"
same_run "$d/kill" "kill -9 x8 + resume"
echo "ok  eight kill -9 (after$kills s) + resume: identical series, checkpoint and frames"

# a second process in a directory that a run is writing is refused, whatever its options
"$SKEIN" run "$d/c.ini" -o "$d/busy" --quiet 2>/dev/null & pid=$!
i=0; while [ ! -f "$d/busy/checkpoint.skc" ] && [ $i -lt 200 ]; do sleep 0.02; i=$((i + 1)); done
# the holder is stopped (SIGSTOP: alive, lock held) while the others try, so it cannot end
# between the two attempts (the whole run takes about a second)
if kill -STOP $pid 2>/dev/null; then
    stopped=$pid
    expect2 "--resume while another run writes the directory" "another skein run (pid $pid) is writing" "$SKEIN" run "$d/c.ini" -o "$d/busy" --resume
    expect2 "--force while another run writes the directory" "another skein run (pid $pid)" "$SKEIN" run "$d/c.ini" -o "$d/busy" --force
    kill -CONT $pid; stopped=""
else echo "note: the run in busy/ ended before the second process started"; fi
wait $pid || fail "the run that held the lock failed"
same_run "$d/busy" "the locked run"

# stop half way (t_final 20 checkpoint), then damage the directory in several ways
sed 's/t_final = 40/t_final = 20/' "$d/c.ini" > "$d/half.ini"
run "$d/half.ini" -o "$d/half" || fail "half run failed"
fresh() { rm -rf "$d/$1"; cp -r "$d/half" "$d/$1"; }

# series.csv truncated below the checkpoint's record: refused, nothing padded
fresh trunc; size=$(wc -c < "$d/trunc/series.csv")
head -c $((size / 2)) "$d/half/series.csv" > "$d/trunc/series.csv"
expect2 "truncated series.csv" "truncated file" "$SKEIN" run "$d/c.ini" -o "$d/trunc" --resume
no_nul "$d/trunc/series.csv" "truncated series"
[ "$(wc -c < "$d/trunc/series.csv")" -eq $((size / 2)) ] || fail "truncated series: the file changed size"

# rows appended after the checkpoint (a kill after a row, before the next checkpoint): cut, then exact
fresh extra; tail -n 3 "$d/half/series.csv" >> "$d/extra/series.csv"
cp "$d/half/frames/fibers_000001.vtp" "$d/extra/frames/fibers_000011.vtp"
run "$d/c.ini" -o "$d/extra" --resume || fail "resume with extra rows failed"
same_run "$d/extra" "rows and a frame after the checkpoint"
echo "ok  rows and frames written after the checkpoint are dropped; the resumed run is exact"

# one digit edited inside the recorded part of series.csv: refused
fresh edit; python3 - "$d/edit/series.csv" <<'EOP'
import sys
p = sys.argv[1]; b = bytearray(open(p, 'rb').read()); i = b.index(b'\n', b.index(b'\n') + 1) + 3
b[i] = ord('7') if b[i] != ord('7') else ord('8'); open(p, 'wb').write(b)
EOP
expect2 "edited series.csv" "CRC32 mismatch" "$SKEIN" run "$d/c.ini" -o "$d/edit" --resume

# checkpoints with impossible but CRC-valid headers
fresh big; patch_ckpt "$d/big/checkpoint.skc" 184 '<Q' 1000000000000
expect2 "checkpoint recording a 1 TB series" "truncated file" "$SKEIN" run "$d/c.ini" -o "$d/big" --resume
[ "$(du -k "$d/big/series.csv" | cut -f1)" -lt 100 ] || fail "1 TB record: series.csv grew"
no_nul "$d/big/series.csv" "1 TB record"
fresh nan; patch_ckpt "$d/nan/checkpoint.skc" 160 '<d' nan
expect2 "checkpoint time NaN" "not a finite time" "$SKEIN" run "$d/c.ini" -o "$d/nan" --resume
fresh neg; patch_ckpt "$d/neg/checkpoint.skc" 152 '<Q' 18446744073709551615
expect2 "checkpoint step -1" "counts out of range" "$SKEIN" run "$d/c.ini" -o "$d/neg" --resume
fresh step; patch_ckpt "$d/step/checkpoint.skc" 152 '<Q' 5
expect2 "checkpoint step edited" "the state inside is at step" "$SKEIN" run "$d/c.ini" -o "$d/step" --resume
fresh rows; patch_ckpt "$d/rows/checkpoint.skc" 168 '<Q' 3
expect2 "checkpoint output count edited" "does not belong to this run" "$SKEIN" run "$d/c.ini" -o "$d/rows" --resume
fresh la; patch_ckpt "$d/la/checkpoint.skc" 128 16s otherblas
expect2 "checkpoint of another linear-algebra build" "linear algebra 'otherblas'" "$SKEIN" run "$d/c.ini" -o "$d/la" --resume
fresh port; patch_ckpt "$d/port/checkpoint.skc" 112 16s otherport
expect2 "checkpoint of another port" "port 'otherport'" "$SKEIN" run "$d/c.ini" -o "$d/port" --resume
# the posix and null ports round alike: a checkpoint recording the other one resumes exactly
other=null; "$SKEIN" info 2>/dev/null | grep -q "^port  *null" && other=posix
fresh xport; patch_ckpt "$d/xport/checkpoint.skc" 112 16s "$other"
run "$d/c.ini" -o "$d/xport" --resume || fail "resume of a checkpoint from the $other port refused"
same_run "$d/xport" "resume across the posix and null ports"
sed 's/t_final = 40/t_final = 10/' "$d/c.ini" > "$d/short.ini"
expect2 "t_final below the checkpoint" "beyond t_final = 10" "$SKEIN" run "$d/short.ini" -o "$d/half" --resume
# every refusal left the directory resumable: the undamaged copy still completes exactly
run "$d/c.ini" -o "$d/half" --resume || fail "resume of the undamaged half failed"
same_run "$d/half" "half + resume"
echo "ok  refusals leave nothing half-done; the undamaged half resumes exactly"

# impossible physics is refused before any step, within seconds
cat > "$d/long.ini" <<EOC
[periphery]
radius = 2
nodes = 200
[fibers]
count = 20
length = 10
EOC
expect2 "fibers longer than the cell" "leave the cell wall along their initial direction" "$SKEIN" run "$d/long.ini" -o "$d/x1"
printf '[periphery]\nradius = 2\nnodes = 200\n[fiber]\nanchor = 0 0 -1.9\ndirection = 0 0 -1\n' > "$d/out_fiber.ini"
expect2 "a [fiber] pointing out of the cell" "leaves the cell wall at distance 0.185" "$SKEIN" run "$d/out_fiber.ini" -o "$d/x6"
printf '[periphery]\nradius = 2\nnodes = 200\n[nucleus]\ncenter = 5 0 0\nnodes = 128\n' > "$d/nuc.ini"
expect2 "a nucleus outside a fiber run's cell" "nuc.ini:5: [nucleus] center = 5 0 0, radius = 1: the nucleus reaches outside" "$SKEIN" run "$d/nuc.ini" -o "$d/x2"
printf '[periphery]\nradius = 2\nnodes = 200\n[fibers]\ncount = 20\n[nucleus]\nradius = 0.95\nnodes = 128\n' > "$d/nucf.ini"
expect2 "fibers reaching into the nucleus" "nucf.ini:6: [nucleus] center = 0 0 0, radius = 0.95: fiber 0" "$SKEIN" run "$d/nucf.ini" -o "$d/x7"
printf '[periphery]\nradius = 2\nnodes = 200\nnear_wall = on\n[nucleus]\nradius = 0.5\nnodes = 128\n' > "$d/nucn.ini"
expect2 "a nucleus with near_wall = on" "nucn.ini:4: [periphery] near_wall = on with a [nucleus]" "$SKEIN" run "$d/nucn.ini" -o "$d/x8"
printf '[carpet]\nnodes = 200\n[periphery]\nradius = 2\n[nucleus]\ncenter = 5 0 0\nnodes = 100\n' > "$d/cnuc.ini"
expect2 "a nucleus outside the carpet's cell" "the nucleus reaches outside the cell wall" "$SKEIN" run "$d/cnuc.ini" -o "$d/x3"
printf '[run]\nt_final = 0.1\noutput_interval = 1e-9\n' > "$d/out.ini"
expect2 "output_interval = 1e-9" "would write 100000000 series rows" "$SKEIN" run "$d/out.ini" -o "$d/x4"
printf 'x,r\n-1,0\n0,1\n-0.5,1\n1,0\n' > "$d/prof.csv"
printf '[periphery]\nshape = revolution\nprofile = prof.csv\n' > "$d/prof.ini"
expect2 "a profile with x going backwards" "strictly increasing" "$SKEIN" run "$d/prof.ini" -o "$d/x5"
for x in x1 x2 x3 x4 x5 x6; do [ -e "$d/$x" ] && fail "$x: a refused config created its directory"; done

# a full disk: as root where a small tmpfs mounts; otherwise say why it is skipped
if [ "$(id -u)" -eq 0 ] && mkdir -p "$d/full" && mount -t tmpfs -o size=160k tmpfs "$d/full" 2>/dev/null; then
    mnt="$d/full"
    out=$("$SKEIN" run "$d/c.ini" -o "$d/full/run" --quiet 2>&1); rc=$?
    [ $rc -eq 1 ] || fail "full disk: exit $rc, expected 1: $out"
    case "$out" in *"No space left on device"*) ;; *) fail "full disk: message does not say so: $out";; esac
    no_nul "$d/full/run/series.csv" "full disk"
    echo "ok  full disk: exit 1: $(printf '%s' "$out" | grep 'No space left on device' | head -n 1 | sed "s|$d/||g")"
    # the full disk left a resumable run: moved to a disk with room, it completes exactly
    cp -r "$d/full/run" "$d/afterfull"
    umount "$d/full" && mnt=""
    run "$d/c.ini" -o "$d/afterfull" --resume || fail "resume after the full disk failed: $(tail -n 2 "$d/stderr.log")"
    same_run "$d/afterfull" "full disk, then resume elsewhere"
    echo "ok  the run stopped by the full disk resumes elsewhere to the uninterrupted result"
else
    echo "skip full-disk case: needs root and a working 'mount -t tmpfs' (uid $(id -u))"
fi
echo "adversarial run checks pass"
