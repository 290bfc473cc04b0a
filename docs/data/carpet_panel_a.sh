#!/bin/sh
# The data of docs/results.md section 7, Figure 6 A, from four runs (commands in
# docs/data/README.md): OUT = panel A (docs/examples/carpet_nucleus_panel_a.ini at
# 2738 + 882 nodes, resumed from t = 30 to 31 with [output] meridian = 60), OUT800 = the same
# config at its 800 + 200 nodes with meridian = 61 and output_interval = 2 (the time series),
# REF = the central nucleus (panel B) and REF0 = no nucleus (both solver = bie, 2738 + 882,
# meridian = 61, output_interval = 30). FRAME = the meridian frame of OUT (31: t = 31).
# usage: sh docs/data/carpet_panel_a.sh SKEIN OUT OUT800 REF REF0 FRAME   (repository root)
set -eu
S=$1; OUT=$2; OUT800=$3; REF=$4; REF0=$5; F=$(printf %06d "$6")
D=docs/data
sh $D/carpet_panel_a_join.sh "$OUT800" > $D/carpet_panel_a_series.csv
sh $D/carpet_panel_a_join.sh "$OUT" | tail -n 1 > $D/carpet_panel_a_final.csv.tmp
{ head -n 1 $D/carpet_panel_a_series.csv; cat $D/carpet_panel_a_final.csv.tmp; } > $D/carpet_panel_a_final.csv; rm -f $D/carpet_panel_a_final.csv.tmp
{ cat "$OUT/frames/meridian_cells_$F.csv"; cat "$OUT/frames/meridian_sector_cells_$F.csv"; } > $D/carpet_panel_a_cells.csv
awk -F, 'NR == 1 { print "sector,phi,x,rho,fluid,u_x,u_rho,u_phi,psi"; next }
  { printf "%s,%.5g,%.5g,%.5g,%s,%.5g,%.5g,%.5g,%.5g\n", $1, $2, $3, $4, $5, $6, $7, $8, $9 }' \
  "$OUT/frames/meridian_sectors_$F.csv" > $D/carpet_panel_a_sectors.csv
python3 tools/carpet_splay.py "$OUT" "$REF" -o "$D/carpet_panel_a_splay.full" > $D/carpet_panel_a_splay.txt
cut -d, -f4-10 "$D/carpet_panel_a_splay.full" > $D/carpet_panel_a_splay.csv
rm -f "$D/carpet_panel_a_splay.full"
python3 tools/carpet_splay.py "$OUT" "$REF0" >> $D/carpet_panel_a_splay.txt
sh $D/carpet_panel_a_shells.sh "$S" "$OUT" "$REF0" > $D/carpet_panel_a_shells.csv
{ for r in "$REF" "$REF0"; do
    echo "# $r: meridian_summary_000001.csv, meridian_cells_000001.csv (t = 30)"
    cat "$r/frames/meridian_summary_000001.csv" "$r/frames/meridian_cells_000001.csv"
  done; } > $D/carpet_panel_a_refs.txt
