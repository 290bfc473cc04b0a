#!/bin/sh
# How a waiting rank waits, with the current decision logic: the default build (poll 20 us,
# then sleep up to 200 us between polls) against a build whose waits are busy polls
# (make PORT=mpi PRESET=small CFLAGS=-DSKEIN_MPI_SPIN_NS=1000000000: the blocking
# collectives' behaviour), the latter also with --mca mpi_yield_when_idle 1; small.ini at 2
# and 4 ranks x 1, 2 threads per rank on the 2 shared cores, three repetitions interleaved.
# usage: perf_wait.sh SLEEP_DRIVER SPIN_DRIVER POSIX_DRIVER. Output (wait_times.txt): lines
# "variant np t rep wall_s user_s sys_s rc series".
SLEEP=$1 SPIN=$2 P=$3
here=$(dirname "$0")
rm -rf posix; $P run small.ini -o posix -t 1 --quiet
for rep in 1 2 3; do
for np in 2 4; do
for t in 1 2; do
sh "$here/timed_run.sh" sleep $np $t $rep "$SLEEP"
sh "$here/timed_run.sh" spin $np $t $rep "$SPIN"
sh "$here/timed_run.sh" spin+yield $np $t $rep "$SPIN" --mca mpi_yield_when_idle 1
done
done
done
