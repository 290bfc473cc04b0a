#!/bin/sh
# Session 12: the two runs that failed at the default stepping (seed 3 at a/b = 2.0, seed 2 at
# 2.2: SKEIN_ERR_DT_MIN at t = 0.15 and 0.10 on overlapping polar fibers), again with the
# RPY-blended close-pair kernel (docs/fibers.md, "Fixed (session 12): fibers in contact"), and
# seed 1 at 2.0, a run that had succeeded, to see what the kernel changes there. Default
# stepping, one thread per run; spinups as in run.sh (sphere_r3.ini, seed N, to t = 420).
# Run from a scratch directory: sh contact.sh /path/to/skein-checkout
# Table: aspect_seeds_contact.csv, from each run's analysis_summary.txt.
set -eu
REPO=$1
S="$1/build/skein"
for pair in "3 2.0" "2 2.2" "1 2.0"; do
    set -- $pair
    seed=$1 ar=$2 run=sphere_s$1_ar$2
    sed -e "s/^t_final = 3000/t_final = 420\nseed = $seed/" "$REPO/docs/data/aspect_seeds/sphere_r3.ini" > s$seed.ini
    "$S" run s$seed.ini -o s$seed --quiet --force
    "$S" perturb s$seed --aspect $ar -o $run.ini
    sed -i 's/^t_final = .*/t_final = 1500/' $run.ini
    /usr/bin/time -f "$run %U user %e wall" "$S" run $run.ini -o $run --quiet --force
    "$S" analyze $run --quiet --no-vtp --fit-below 60
done
