#!/bin/sh
# Figure 6 A with the boundary integral's coupled-bodies path (docs/results.md section 7,
# "Figure 6 A with the boundary integral"). Runs (build/obj/oocyte-posix-openblas/skein, -t 2):
#   OUT    = docs/examples/carpet_nucleus_panel_a_bie.ini (2738 + 882 nodes, solver = bie) to t = 30,
#            resumed to t = 31 with t_final = 31, [output] frames = true, meridian = 60
#   OUT800 = the same at [carpet] nodes = 800, [nucleus] nodes = 200, t_final = 31,
#            output_interval = 2, checkpoint_interval = 31, frames = true, meridian = 61
#            (the MFS time series' settings, docs/data/carpet_panel_a_series.csv)
# usage: sh docs/data/carpet_panel_a_bie.sh SKEIN OUT OUT800   (repository root)
set -eu
S=$1; OUT=$2; OUT800=$3; D=docs/data
{ head -n 1 $D/carpet_panel_a_final.csv; sh $D/carpet_panel_a_join.sh "$OUT" | tail -n 1; } > $D/carpet_panel_a_bie_final.csv
{ cat "$OUT/frames/meridian_cells_000031.csv"; cat "$OUT/frames/meridian_sector_cells_000031.csv"; } > $D/carpet_panel_a_bie_cells.csv
cut -d, -f1,2,4-10,12,13,21-26 "$OUT/series.csv" > $D/carpet_panel_a_bie_series.csv
sh $D/carpet_panel_a_join.sh "$OUT800" > $D/carpet_panel_a_bie_800_series.csv
# cells about the rotation axis at t = 31 (the pictures' grid; 96 x 65 x 64 costs ~5x more here)
echo "# OUT: python3 tools/carpet_axis_cells.py OUT --ns 61 --nr 40 --naz 32" > $D/carpet_panel_a_bie_axis_cells.txt
python3 tools/carpet_axis_cells.py "$OUT" --skein "$S" --ns 61 --nr 40 --naz 32 >> $D/carpet_panel_a_bie_axis_cells.txt
