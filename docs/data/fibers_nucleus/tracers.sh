#!/bin/sh
# issue 21 item 5 (session 14): do tracers cross between the fiber model's recirculating cells?
# tools/tracer_cells.py on each run's final checkpoint (t = 120), the flow frozen, psi about
# Omega on the 64 x 48 x 64 grid of cells.sh's grid_*.csv (the tool makes it again).
# usage: sh docs/data/fibers_nucleus/tracers.sh SKEIN RUNS OUT [H] [TRACERS] [SEED]
# RUNS holding control/, central/, posterior/ of results.md section 7b; the files here came from
# sh docs/data/fibers_nucleus/tracers.sh build/skein RUNS docs/data/fibers_nucleus
# (H = 0.1, 100 tracers of each sign, seed 1), and the resolution check from
# ... RUNS OUT 0.075 100 2 for posterior (tracers_posterior_h0.075_s2.*).
skein=$1 runs=$2 out=$3 h=${4:-0.1} n=${5:-100} seed=${6:-1}
here=$(dirname "$0")  # docs/data/fibers_nucleus
tool=$here/../../../tools/tracer_cells.py
sfx=""
[ "$h" = 0.1 ] && [ "$seed" = 1 ] || sfx="_h${h}_s$seed"
for r in ${RUNS_ONLY:-control central posterior}; do
    python3 "$tool" "$runs/$r" --skein "$skein" --h "$h" \
        --tracers "$n" --seed "$seed" -o "$out/tracers_$r$sfx.csv" > "$out/tracers_$r$sfx.txt" || exit 1
done
# the paths of the figure fibers_nucleus_tracers_posterior.svg (the first 3 tracers of each sign
# of the run above: the same seed draws the same first starts)
if [ -z "$sfx" ] && [ -z "$RUNS_ONLY" ]; then
    python3 "$tool" "$runs/posterior" --skein "$skein" --tracers 3 --paths "$out/paths_posterior.csv" \
        > /dev/null || exit 1
fi
