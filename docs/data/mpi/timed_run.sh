#!/bin/sh
# One timed run of small.ini for perf_threads.sh / perf_wait.sh: prints
# "LABEL NP THREADS REP wall_s user_s sys_s rc series" (series: identical to posix/ or DIFFERS;
# times from /usr/bin/time of mpirun, so CPU covers every rank; runs over 120 s are cut, rc 124).
# usage: timed_run.sh LABEL NP THREADS REP DRIVER [MPIRUN OPTIONS...]
label=$1 np=$2 t=$3 rep=$4 M=$5; shift 5
rm -rf s
/usr/bin/time -o tm -f "%e %U %S" timeout 120 mpirun --oversubscribe --allow-run-as-root --bind-to none "$@" \
    -np "$np" "$M" run small.ini -o s -t "$t" --quiet > s.log 2>&1
rc=$?
cmp -s s/series.csv posix/series.csv && same=identical || same=DIFFERS
echo "$label $np $t $rep $(tail -n 1 tm) $rc $same"
