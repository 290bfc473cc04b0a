#!/bin/sh
# Issue 21 item 3: lambda(AR) over three seeds in the large cell (R = 3, 400 fibers; the base
# config of docs/results.md "Parameters", sphere_r3.ini here), at the default stepping.
# Run from a scratch directory: sh /path/to/run.sh /path/to/skein-checkout
# (session 7: run with the binary of commit 9da8b57, 1 thread per run, ~30 min of CPU in all)
set -eu
repo=$1
cp "$repo/docs/data/aspect_seeds/sphere_r3.ini" .
python3 "$repo/tools/sweep.py" --skein "$repo/build/skein" spinup --config sphere_r3.ini --seeds 1,2,3 \
    --t-final 420 -o runs
python3 "$repo/tools/sweep.py" --skein "$repo/build/skein" aspect --bases runs/sphere_s1,runs/sphere_s2,runs/sphere_s3 \
    --aspects 1.2,1.4,1.6,1.8,2.0,2.2 --t-final 1500 --output-interval 20 --fit-below 60 --out aspect
# (a run that stops with SKEIN_ERR_DT_MIN makes sweep.py stop: session 7 restarted the sweep
# for the remaining seed-3 runs with --bases runs/sphere_s3 --out aspect3, then --aspects 2.2
# --out aspect3b; table: collect.py over the run directories, AR 1.2 from ext.sh)
