#!/bin/sh
# Joins a carpet run's series.csv with the meridian summary of each frame that has one (one
# row per meridian_summary_K.csv: frame K is series row K + 1, output_index K). usage: carpet_panel_a_join.sh OUT > series.csv
set -eu
OUT=$1
h=$(head -n 1 "$OUT/series.csv")
col() { echo "$h" | tr ',' '\n' | grep -nx "$1" | cut -d: -f1; }
printf 't,omega_x,omega_y,omega_z,phi_deg,max_speed,kinetic_energy,rigid_fraction,mean_tilt,nucleus_fx,nucleus_fy,nucleus_fz,nucleus_tx,nucleus_ty,nucleus_tz,'
head -n 1 "$(ls "$OUT"/frames/meridian_summary_*.csv | head -n 1)"
for f in "$OUT"/frames/meridian_summary_*.csv; do
    k=$(basename "$f" .csv | sed 's/^meridian_summary_0*//'); k=${k:-0}
    row=$(sed -n "$((k + 2))p" "$OUT/series.csv")
    for c in t omega_x omega_y omega_z phi_deg max_speed kinetic_energy rigid_fraction mean_tilt nucleus_fx nucleus_fy nucleus_fz nucleus_tx nucleus_ty nucleus_tz; do
        printf '%s,' "$(echo "$row" | cut -d, -f"$(col $c)")"
    done
    sed -n 2p "$f"
done
