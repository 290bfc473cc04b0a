#!/bin/sh
# issue 21 item 5 (session 13): the recirculating cells of the fiber model's flow about its own
# rotation axis, with and without a nucleus, from each run's final checkpoint (t = 120).
# usage: sh docs/data/fibers_nucleus/cells.sh SKEIN RUNS OUT [NS NR NAZ], RUNS holding the runs
# control/, central/, posterior/ of results.md section 7b; the files here came from
# sh docs/data/fibers_nucleus/cells.sh build/skein RUNS docs/data/fibers_nucleus, then again
# with 128 96 64 (the grids of the figures are the same on either call).
skein=$1 runs=$2 out=$3 ns=${4:-96} nr=${5:-64} naz=${6:-64}
tool=$(dirname "$0")/../../../tools/carpet_axis_cells.py  # this folder is docs/data/fibers_nucleus
mkdir -p "$out"
for r in control central posterior; do
    python3 "$tool" "$runs/$r" --skein "$skein" --ns "$ns" --nr "$nr" --naz "$naz" \
        --cells "$out/cells_${r}_${ns}x${nr}x${naz}.csv" > "$out/cells_${r}_${ns}x${nr}x${naz}.txt" || exit 1
done
# the grids behind the figures (make figures: fibers_nucleus_cells_*.svg), on a coarser grid
for r in control central posterior; do
    python3 "$tool" "$runs/$r" --skein "$skein" --ns 64 --nr 48 --naz 64 -o "$out/grid_$r.csv" > /dev/null || exit 1
done
