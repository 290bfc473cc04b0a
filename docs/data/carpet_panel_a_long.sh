#!/bin/sh
# Figure 6 A continued to t = 150, and its recirculating cells about the twister's own axis
# (docs/results.md section 7, "Panel A to t = 150"). Runs (build/skein of the oocyte preset, -t 1):
#   LONG = docs/examples/carpet_nucleus_panel_a.ini (800 + 200 nodes) with t_final = 150,
#          output_interval = 2, flow_slices = 0, [output] meridian = 61 (a fresh run)
#   R31  = the same example with t_final = 31, output_interval = 31, checkpoint_interval = 31
#          (800 + 200 at t = 31, against the paper-resolution run at the same time)
#   P31  = the 2738 + 882 run resumed to t = 31 (OUT of docs/data/carpet_panel_a.sh)
# Cells about Omega: tools/carpet_axis_cells.py on the last checkpoint of each (grid 96 x 65 x 64
# azimuths; the pictures' grids 61 x 41 x 32).
# usage: sh docs/data/carpet_panel_a_long.sh SKEIN LONG R31 P31   (repository root)
set -eu
S=$1; L=$2; R31=$3; P31=$4
D=docs/data; T=tools/carpet_axis_cells.py
sh $D/carpet_panel_a_join.sh "$L" > $D/carpet_panel_a_long_series.csv
tmp=$(mktemp); trap 'rm -f "$tmp"' EXIT
echo "run,frame,cell,sign,psi,s,rho,area,touches_nucleus" > $D/carpet_panel_a_axis_cells.csv
: > $D/carpet_panel_a_axis_cells.txt
for r in P31:"$P31" R31:"$R31" LONG:"$L"; do
    name=${r%%:*}; dir=${r#*:}
    echo "# $name ($dir): python3 $T DIR --ns 96 --nr 64 --naz 64" >> $D/carpet_panel_a_axis_cells.txt
    python3 $T "$dir" --skein "$S" --ns 96 --nr 64 --naz 64 --cells "$tmp" >> $D/carpet_panel_a_axis_cells.txt
    tail -n +2 "$tmp" | sed "s/^/$name,/" >> $D/carpet_panel_a_axis_cells.csv
done
python3 $T "$P31" --skein "$S" --ns 61 --nr 40 --naz 32 -o $D/carpet_panel_a_axis_t31.csv > /dev/null
python3 $T "$L" --skein "$S" --ns 61 --nr 40 --naz 32 -o $D/carpet_panel_a_axis_t150.csv > /dev/null
