#!/bin/sh
# The fiber model's nucleus: translation drag in a spherical container and the reciprocity
# check of tests/test_nucleus.c against the nucleus and wall grids (docs/validation.md, "The
# fiber model's nucleus"). Run from the repository root after `make PRESET=small tests`;
# writes docs/data/nucleus_convergence.txt.
set -e
out=docs/data/nucleus_convergence.txt
t=$(mktemp -d); trap 'rm -rf "$t"' EXIT
src=$(ls core/*/*.c | grep -v core/track)
: > "$out"
for cfg in "128 30" "288 30" "288 50" "512 50" "800 30" "800 50" "1800 50"; do
    set -- $cfg
    cc -std=c99 -O2 -march=native -ffp-contract=off -DSKEIN_PRESET_SMALL -DSKEIN_PORT_NAME='"posix"' \
       -DSKEIN_LA_NAME='"openblas"' -DSKEIN_FP_CONTRACT=0 -DSKEIN_MAX_NUCLEUS_NODES=1800 \
       -DSKEIN_NUC_TEST_NODES=$1 -DSKEIN_NUC_TEST_RINGS=$2 -Iinclude -Iport -Itools \
       -I/usr/include/x86_64-linux-gnu tests/test_nucleus.c tests/skein_test.c $src port/posix/port_posix.c \
       port/linalg/la_openblas.c -o "$t/t" -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc \
       -Wl,--wrap=free -lcmocka -lopenblas -lm -lpthread
    echo "## nucleus nodes $1, wall rings $2" >> "$out"
    "$t/t" 2>&1 | grep -E "translation force|rotation torque|reciprocity|F_N =" >> "$out" || true
done
