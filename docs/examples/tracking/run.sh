#!/bin/sh
# Reproduces the results of docs/tracking.md (run from the repository root, after `make`):
# FakeTracks through the whole pipeline with TrackMate's two settings, and synthetic movies of
# rigid rotations about the long axis (phi = 0) and the short in-plane axis (phi = 90).
set -e
S=${SKEIN:-build/skein}
FT=${FT:-../shared/data/faketracks/frames}
OUT=${1:-tracking-out}
mkdir -p "$OUT"
$S track "$FT" --radius 2.5 --threshold 4 --gap-closing --splitting 15 --merging 15 -o "$OUT/ft"
$S track "$FT" --radius 5 --threshold 5 --gap-closing -o "$OUT/ft5"
for phi in 0 90; do
    seed=$((phi / 90 + 3))
    $S synth -o "$OUT/s$phi.tif" --boundary "$OUT/s$phi.csv" --phi $phi --seed $seed
    P=$(sed -n 's/.*at \([0-9.]*,[0-9.]*\)$/\1/p' "$OUT/s$phi.csv" | head -n 1)
    $S track "$OUT/s$phi.tif" --radius 1.0 --threshold 20 --max-link 2 \
        --boundary "$OUT/s$phi.csv" --posterior "$P" -o "$OUT/s$phi"
    grep -E '^(spots|links|theta_deg|handedness|speed_mean) ' "$OUT/s$phi/summary.txt"
done
