#!/bin/sh
# Runs every benchmark binary of OBJDIR (tests/bench_*.c); they print their own tables.
objdir=$1
for b in "$objdir"/tests/bench_*; do
    case "$b" in *.o|*.d) continue;; esac
    [ -x "$b" ] || continue
    echo "==== $(basename "$b")"
    "$b" || echo "benchmark $(basename "$b") failed (exit $?)"
done
# issue 22's cost bar: the demo to t = 60, default stepping against BDF2 dt_max 0.1 (~1.5 min)
echo "==== bench_time_control.py"
python3 "$(dirname "$0")/bench_time_control.py" "$objdir/skein" "$(dirname "$0")/.." || echo "benchmark bench_time_control.py failed (exit $?)"
