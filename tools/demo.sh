#!/bin/sh
# make demo: run the default example and say where the results are.
skein=${1:-build/skein}
cfg=docs/examples/demo.ini
out=build/demo
if [ ! -f "$cfg" ]; then echo "demo: $cfg is missing" >&2; exit 1; fi
echo "demo: $skein run $cfg -o $out"
"$skein" run "$cfg" -o "$out" --force || exit $?
echo "demo: results in $out/ (series.csv, frames/*.vtp for ParaView, run.ini, checkpoint.skc)"
head -n 3 "$out/series.csv"
tail -n 2 "$out/series.csv"
