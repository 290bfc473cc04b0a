#!/bin/sh
# Runs every benchmark binary of OBJDIR (tests/bench_*.c); they print their own tables.
objdir=$1
for b in "$objdir"/tests/bench_*; do
    case "$b" in *.o|*.d) continue;; esac
    [ -x "$b" ] || continue
    echo "==== $(basename "$b")"
    "$b" || echo "benchmark $(basename "$b") failed (exit $?)"
done
