#!/bin/sh
# Wall and CPU time of small.ini (24 fibers x 16 nodes, 300-node sphere, t = 0..4) at 1, 2, 4
# ranks x 1, 2 threads per rank on the 2 shared cores (oversubscribed from 2 ranks x 2 threads),
# the first MPI port (busy-waiting blocking collectives, run as CI ran it, with
# --mca mpi_yield_when_idle 1) against the current one (nonblocking collectives, sleeping
# waits), three repetitions interleaved; every run's series.csv compared with posix.
# usage: perf_threads.sh OLD_DRIVER NEW_DRIVER POSIX_DRIVER (MPI drivers: make PORT=mpi
# PRESET=small; OLD built from commit 136e6d7). Output: threads_times.txt lines
# "port np t rep wall_s user_s sys_s rc series".
OLD=$1 NEW=$2 P=$3
here=$(dirname "$0")
rm -rf posix; $P run small.ini -o posix -t 1 --quiet
for rep in 1 2 3; do
for np in 1 2 4; do
for t in 1 2; do
for port in old new; do
    if [ $port = old ]; then
        sh "$here/timed_run.sh" old $np $t $rep "$OLD" --mca mpi_yield_when_idle 1
    else
        sh "$here/timed_run.sh" new $np $t $rep "$NEW"
    fi
done
done
done
done
