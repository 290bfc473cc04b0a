#!/bin/sh
# Issue 15, the long-axis question: docs/examples/carpet_emergent.ini with solver = bie at the
# paper's 2738 wall nodes (nodes = 2700), frames off, for several seeds (the seed fixes the
# random axis of the initial l = 1 swirl, docs/carpet.md section 1), and longer runs.
# Usage: sh docs/data/carpet_bie_emergent_seeds.sh SKEIN OUTDIR "SEEDS" [T_FINAL]
# Made (oocyte preset, posix, 2 threads, shared machine; 38-42 s user per t = 60 run, 153-219 s
# per t = 240 run, RSS 16 MB; OUT/*.time has /usr/bin/time -v of each):
#   sh docs/data/carpet_bie_emergent_seeds.sh build/skein /tmp/bie7_runs "9 1 2 4 6 3" 60
#   sh docs/data/carpet_bie_emergent_seeds.sh build/skein /tmp/bie7_runs "3 1 9" 240
# then
#   python3 docs/data/carpet_bie_emergent_seeds.py /tmp/bie7_runs > docs/data/carpet_bie_emergent_seeds.csv
#   python3 docs/data/carpet_bie_emergent_seeds.py /tmp/bie7_runs --summary > docs/data/carpet_bie_emergent_seeds_summary.csv
set -e
SKEIN=$1 OUT=$2 SEEDS=$3 TF=${4:-60}
mkdir -p "$OUT"
for s in $SEEDS; do
    d="$OUT/seed${s}_t${TF}"
    sed -e "s/^seed = .*/seed = $s/" -e "s/^t_final = .*/t_final = $TF/" -e "s/^nodes = .*/nodes = 2700\nsolver = bie/" \
        -e "s/^frames = .*/frames = false/" -e "s/^flow_slices = .*/flow_slices = 0/" \
        -e "s/^checkpoint_interval = .*/checkpoint_interval = 60/" docs/examples/carpet_emergent.ini > "$OUT/seed${s}_t${TF}.ini"
    /usr/bin/time -v "$SKEIN" run "$OUT/seed${s}_t${TF}.ini" -o "$d" -t 2 --quiet --force 2> "$OUT/seed${s}_t${TF}.time"
done
