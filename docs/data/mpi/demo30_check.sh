#!/bin/sh
# Issue 19 acceptance on the current tree: docs/examples/demo.ini shortened to t = 30 with the posix driver and under mpirun -np 1 / -np 2, two threads per rank; series.csv and every
# frame must be byte-identical. Writes demo30_check.txt next to this script. Run from the checkout:
#   sh docs/data/mpi/demo30_check.sh
set -e
here=$(dirname "$0")
make -s -j2 >/dev/null
make -s -j2 PORT=mpi driver >/dev/null
d=$(mktemp -d)
sed -e 's/^t_final = .*/t_final = 30/' docs/examples/demo.ini > "$d/demo30.ini"
MR="mpirun --oversubscribe --allow-run-as-root --bind-to none"
t0=$(date +%s); build/skein run "$d/demo30.ini" -o "$d/posix" -t 2 --quiet; t1=$(date +%s)
$MR -np 1 build/mpi/obj/oocyte-mpi-openblas/skein run "$d/demo30.ini" -o "$d/np1" -t 2 --quiet; t2=$(date +%s)
$MR -np 2 build/mpi/obj/oocyte-mpi-openblas/skein run "$d/demo30.ini" -o "$d/np2" -t 2 --quiet; t3=$(date +%s)
{
    echo "demo30 (t = 30), 2 threads per process; wall s: posix $((t1 - t0)), np1 $((t2 - t1)), np2 $((t3 - t2))"
    echo "steps: $(tail -n 1 "$d/posix/series.csv" | cut -d, -f1), series sha256 $(sha256sum < "$d/posix/series.csv" | cut -c1-16)"
    for r in np1 np2; do
        if cmp -s "$d/posix/series.csv" "$d/$r/series.csv" && diff -r -q "$d/posix/frames" "$d/$r/frames" >/dev/null; then
            echo "$r: series.csv and $(ls "$d/$r/frames" | wc -l) frames byte-identical to posix"
        else
            echo "$r: DIFFERS from posix"
        fi
    done
} | tee "$here/demo30_check.txt"
rm -rf "$d"
