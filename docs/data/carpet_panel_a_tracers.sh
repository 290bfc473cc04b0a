#!/bin/sh
# issue 15 / Figure 6 A (session 14): do tracers cross between the carpet's recirculating cells?
# The panel A run to t = 150 at 800 + 200 nodes (LONG of carpet_panel_a_long.sh: the example
# with t_final = 150, output_interval = 2, flow_slices = 0; here frames = false, 211 s CPU),
# its steady flow frozen: tools/tracer_cells.py (cells about Omega on 96 x 64 x 64 points, flow
# grid spacing H, 60 tracers of each sign).
# usage: sh docs/data/carpet_panel_a_tracers.sh SKEIN LONG OUT [H] [SEED] [TRACERS] [TIME]
# the files here came from sh docs/data/carpet_panel_a_tracers.sh build/skein LONG docs/data
# (H = 0.04, seed 1, 60 tracers of each sign, T = the default 4 turnover scales = 4091.4) and
# ... LONG docs/data 0.03 2 20 1022.85 (the resolution check, _h0.03_s2: other tracers on a
# finer grid, to T/4).
skein=$1 run=$2 out=$3 h=${4:-0.04} seed=${5:-1} n=${6:-60} T=${7:-0}
tools=$(dirname "$0")/../../tools
sfx=""
[ "$h" = 0.04 ] && [ "$seed" = 1 ] || sfx="_h${h}_s$seed"
python3 "$tools/tracer_cells.py" "$run" --skein "$skein" --ns 96 --nr 64 --naz 64 --h "$h" \
    --tracers "$n" --time "$T" --seed "$seed" -o "$out/carpet_panel_a_tracers$sfx.csv" > "$out/carpet_panel_a_tracers$sfx.txt" || exit 1
# the Poincare section of the figure carpet_panel_a_tracers.svg: the first 3 tracers of each
# sign above, where they cross the half-plane through the nucleus
if [ -z "$sfx" ]; then
    python3 "$tools/tracer_cells.py" "$run" --skein "$skein" --ns 96 --nr 64 --naz 64 --h "$h" \
        --tracers 3 --time "$T" --section "$out/carpet_panel_a_section.csv" > /dev/null || exit 1
fi
