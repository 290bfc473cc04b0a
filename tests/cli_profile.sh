#!/bin/sh
# `skein run --profile` on 2 threads with the FMM: every step is a step_other call, the FMM's
# passes are regions of their own, and the named regions hold the run's time. (On 2 threads a
# worker's nested pass once overwrote the owner's trace nesting count and every region after
# the first few was lost: step_other counted 1 of 2 steps and `rest` held 93% of the run.
# That was a race: this script failed on 2 of 3 runs of the old port; test_foundation's
# nested_passes_keep_worker_and_trace fails on it every time.)
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
for threads in 1 2; do
    cat > "$d/p$threads.ini" <<EOC
[run]
threads = $threads
summation = fast
summation_tol = 1e-3
dt = 0.05
t_final = 0.15
output_interval = 0.05
seed = 1
[periphery]
shape = sphere
radius = 3
nodes = 600
[fibers]
count = 100
length = 1
nodes = 16
[output]
frames = false
EOC
    o=$d/o$threads
    "$SKEIN" run "$d/p$threads.ini" -o "$o" --quiet --profile 2> "$d/err" || { cat "$d/err"; fail "profiled run ($threads threads) failed"; }
    p=$o/profile.csv
    steps=$(tail -n 1 "$o/series.csv" | cut -d, -f1)
    calls=$(awk -F, '$1 == "step_other" {print $2}' "$p")
    [ -n "$steps" ] && [ "$steps" -ge 3 ] || fail "$threads threads: $steps steps (want >= 3)"
    [ "$calls" = "$steps" ] || fail "$threads threads: step_other has $calls calls for $steps steps"
    for r in fmm_ops_build fmm_p2m fmm_m2l fmm_leaf stokeslet gmres; do
        c=$(awk -F, -v r=$r '$1 == r {print $2}' "$p")
        [ -n "$c" ] && [ "$c" -ge 1 ] || fail "$threads threads: no $r region in profile.csv"
    done
    # the init's operator build is outside every step; the rest is named: `rest` (unmarked
    # driver and setup time) stays a small share (it was 0.93 when the regions were lost)
    # (not under the sanitizers, SKEIN_TEST_SANITIZED: there the unmarked setup is many times slower)
    if [ -z "${SKEIN_TEST_SANITIZED:-}" ]; then
        awk -F, -v t=$threads '$1 == "rest" { printf "  %s threads: rest %.1f%% of wall time\n", t, 100 * $4; exit !($4 < 0.3) }' "$p" \
            || fail "$threads threads: rest holds >= 30% of the profiled run"
    fi
done
echo "profile: step_other = steps on 1 and 2 threads, FMM passes named"
