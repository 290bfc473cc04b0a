#!/bin/sh
# The MPI port (issue 19): `skein run` under mpirun on 1 and 2 ranks (2 threads each) gives
# series.csv byte-identical to the posix driver's, and checkpoint.skc identical between rank
# counts; checkpoints move between rank counts (1 -> 2, posix -> 2, 2 -> posix, posix -> 4,
# 4 -> posix) and end as the straight run; a rank killed mid-run ends the whole job with a
# non-zero exit, and the checkpoint it leaves resumes to the straight run's series. Before
# that, tests/mpi_port.c: nested gathered passes from pool threads stay local on every rank
# (2 ranks x 4 threads, 4 x 2), and ranks whose collectives differ end with "out of step", not a
# hang. The same with summation = fast (the FMM).
# Builds the MPI driver of the test preset (make PORT=mpi); skipped when Open MPI (mpirun,
# mpicc) is absent.
. "$(dirname "$0")/lib_cli.sh"
if ! command -v mpirun >/dev/null 2>&1 || ! command -v mpicc >/dev/null 2>&1; then
    echo "cli_mpi: SKIPPED (no mpirun/mpicc: Debian openmpi-bin, libopenmpi-dev)"
    exit 0
fi
objdir=${SKEIN_OBJDIR:?}; bdir=${SKEIN_BUILD:?}
# once per CI run, next to the posix build (the null-port and sanitizer runs of the CLI
# tests would only rebuild the same MPI driver)
case "$(basename "$objdir")" in *-posix-*) ;; *) echo "cli_mpi: SKIPPED (runs with the posix build)"; exit 0;; esac
case "$bdir" in *asan*) echo "cli_mpi: SKIPPED in the sanitizer build"; exit 0;; esac
preset=$(basename "$objdir" | cut -d- -f1)
la=$(basename "$objdir" | cut -d- -f3)
mo="$bdir/obj/$preset-mpi-$la"
make -s -j2 PORT=mpi LA="$la" PRESET="$preset" B="$bdir" driver "$mo/tests/mpi_port" >/dev/null ||
    fail "make PORT=mpi driver failed"
M="$mo/skein"
[ -x "$M" ] || fail "no MPI driver at $M"
# root in CI; more ranks than cores on a small machine; no pinning to a core (on a loaded
# machine a pinned rank waits for its core: 6x slower here). The port itself sleeps while a
# rank waits (port/mpi/port_mpi.c), so ranks x threads may exceed the cores.
MR="timeout 300 mpirun --oversubscribe --allow-run-as-root --bind-to none"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT

# the port alone: nested passes run from pool workers and the main thread's chunk (the first
# port's lost depth count failed this within a few hundred rounds), then a divergence
$MR -np 2 "$mo/tests/mpi_port" nested 400 4 || fail "mpi_port nested (2 ranks x 4 threads) failed"
$MR -np 4 "$mo/tests/mpi_port" nested 100 2 || fail "mpi_port nested (4 ranks x 2 threads) failed"
if timeout 120 mpirun --oversubscribe --allow-run-as-root --bind-to none -np 2 "$mo/tests/mpi_port" mismatch > "$d/mm.log" 2>&1; then
    fail "ranks with different collectives ended with exit 0"
fi
grep -q "out of step" "$d/mm.log" || fail "no 'out of step' message for mismatched collectives: $(head -c 600 "$d/mm.log")"
# A small demo: fibers in a no-slip sphere (fiber-fiber sums, wall sums and the wall's
# Fourier-mode solves are all split between the ranks).
mk() { # t_final
cat <<EOC
[run]
dt = 0.05
dt_max = 2
t_final = $1
output_interval = 1
checkpoint_interval = 2
length_tol = 1e-3
gmres_tol = 1e-6
seed = 1
[periphery]
shape = sphere
radius = 2
nodes = 300
[fibers]
count = 24
length = 1
nodes = 16
motor_force = 0.05
perturbation = 1e-3
placement = fibonacci
[output]
frames = false
EOC
}
mk 4 > "$d/full.ini"; mk 2 > "$d/half.ini"
"$SKEIN" run "$d/full.ini" -o "$d/posix" -t 1 --quiet || fail "posix run failed"
$MR -np 1 "$M" run "$d/full.ini" -o "$d/np1" -t 2 --quiet || fail "mpirun -np 1 failed"
$MR -np 2 "$M" run "$d/full.ini" -o "$d/np2" -t 2 --quiet || fail "mpirun -np 2 (2 threads each) failed"
[ "$(wc -l < "$d/posix/series.csv")" -eq 6 ] || fail "posix series.csv has not 6 lines"
cmp "$d/posix/series.csv" "$d/np1/series.csv" || fail "1 rank: series.csv differs from the posix build's"
cmp "$d/posix/series.csv" "$d/np2/series.csv" || fail "2 ranks: series.csv differs from the posix build's"
cmp "$d/np1/checkpoint.skc" "$d/np2/checkpoint.skc" || fail "checkpoint.skc differs between 1 and 2 ranks"
[ ! -e "$d/np2/log.txt" ] || grep -q "threads" "$d/np2/log.txt" || fail "2 ranks: no log line from rank 0"

# the fast sums (summation = fast: the FMM, whose passes run replicated on every rank): the same
# series on the posix driver at 1 and 2 threads and on 2 ranks, the same checkpoint on 1 and 2
# ranks, and a resume at t = 2 on 2 ranks ends as the straight run
sed 's/^seed = 1$/seed = 1\nsummation = fast\nsummation_tol = 1e-5/' "$d/full.ini" > "$d/fast.ini"
sed 's/^seed = 1$/seed = 1\nsummation = fast\nsummation_tol = 1e-5/' "$d/half.ini" > "$d/fast_half.ini"
grep -q "summation = fast" "$d/fast.ini" || fail "no summation = fast in the fast config"
"$SKEIN" run "$d/fast.ini" -o "$d/fposix" -t 1 --quiet || fail "posix fast run failed"
"$SKEIN" run "$d/fast.ini" -o "$d/fposix2" -t 2 --quiet || fail "posix fast run (2 threads) failed"
$MR -np 1 "$M" run "$d/fast.ini" -o "$d/fnp1" -t 2 --quiet || fail "mpirun -np 1 fast failed"
$MR -np 2 "$M" run "$d/fast.ini" -o "$d/fnp2" -t 2 --quiet || fail "mpirun -np 2 fast failed"
cmp "$d/fposix/series.csv" "$d/fposix2/series.csv" || fail "fast: series.csv differs between 1 and 2 threads"
cmp "$d/fposix/series.csv" "$d/fnp2/series.csv" || fail "fast: 2 ranks' series.csv differs from the posix build's"
cmp "$d/fnp1/checkpoint.skc" "$d/fnp2/checkpoint.skc" || fail "fast: checkpoint.skc differs between 1 and 2 ranks"
cmp -s "$d/fposix/series.csv" "$d/posix/series.csv" && fail "fast: the FMM's series equals the direct one bit for bit (is the fast path in use?)"
$MR -np 2 "$M" run "$d/fast_half.ini" -o "$d/fres" -t 2 --quiet || fail "fast: the 2-rank run to t = 2 failed"
$MR -np 2 "$M" run "$d/fast.ini" -o "$d/fres" --resume -t 2 --quiet || fail "fast: the 2-rank resume failed"
cmp "$d/fres/series.csv" "$d/fposix/series.csv" || fail "fast: the resumed series.csv differs from the straight run's"

# checkpoints at t = 2 resumed to t = 4 on another rank count end as the straight run (series,
# and checkpoint.skc against the straight run of the same driver). usage: moved NAME "LAUNCH" THREADS "LAUNCH" THREADS (the run to t = 2, then
# the resume; a launch is the posix driver or mpirun with the MPI driver)
moved() {
    $2 run "$d/half.ini" -o "$d/$1" -t "$3" --quiet || fail "$1: the run to t = 2 failed"
    $4 run "$d/full.ini" -o "$d/$1" --resume -t "$5" --quiet || fail "$1: the resume failed"
    cmp "$d/$1/series.csv" "$d/posix/series.csv" || fail "$1: resumed series.csv differs from the straight run's"
    ref=np1; [ "$4" = "$SKEIN" ] && ref=posix # (the header names the writer's port)
    cmp "$d/$1/checkpoint.skc" "$d/$ref/checkpoint.skc" || fail "$1: resumed checkpoint.skc differs from the straight run's"
}
moved 1-rank-to-2 "$MR -np 1 $M" 1 "$MR -np 2 $M" 2
moved posix-to-2 "$SKEIN" 1 "$MR -np 2 $M" 2
moved 2-to-posix "$MR -np 2 $M" 2 "$SKEIN" 1
moved posix-to-4 "$SKEIN" 1 "$MR -np 4 $M" 1
moved 4-to-posix "$MR -np 4 $M" 1 "$SKEIN" 2

# a rank that dies (SIGKILL of rank 1 once rank 0 has written the t = 2 row and checkpoint)
# ends the job non-zero with a message; the checkpoint left resumes to the straight run
mk 400 > "$d/long.ini"
$MR -np 2 "$M" run "$d/long.ini" -o "$d/k" -t 2 --quiet > "$d/k.log" 2>&1 &
job=$!
i=0
while [ $i -lt 1500 ] && [ "$(cat "$d/k/series.csv" 2>/dev/null | wc -l)" -lt 4 ]; do sleep 0.1; i=$((i + 1)); done
victim=""
for p in /proc/[0-9]*; do
    tr '\0' ' ' 2>/dev/null < "$p/cmdline" | grep -q "run $d/long.ini" || continue
    tr '\0' '\n' 2>/dev/null < "$p/environ" | grep -qx "OMPI_COMM_WORLD_RANK=1" && victim=${p#/proc/}
done
[ -n "$victim" ] || { kill $job 2>/dev/null; fail "rank 1 of the long run not found"; }
kill -9 "$victim"
wait $job; rc=$?
[ $rc -ne 0 ] || fail "the job went on (exit 0) after rank 1 was killed"
grep -qi "signal\|killed\|rank" "$d/k.log" || fail "no message about the lost rank: $(cat "$d/k.log")"
# (the kill lands at t = 2 .. 12 here: compared up to t = 24 against a straight posix run)
mk 24 > "$d/k.ini"
"$SKEIN" run "$d/k.ini" -o "$d/kref" -t 2 --quiet || fail "posix run to t = 24 failed"
if out=$("$SKEIN" run "$d/k.ini" -o "$d/k" --resume -t 2 --quiet 2>&1); then
    cmp "$d/k/series.csv" "$d/kref/series.csv" || fail "after the lost rank: resumed series.csv differs"
else
    echo "$out" | grep -q "beyond t_final" || fail "the checkpoint left by the lost rank does not resume: $out"
    echo "cli_mpi: the lost-rank run got past t = 24 before the kill; its checkpoint loads (resume refused only as too late)"
fi
echo "cli_mpi: OK"
