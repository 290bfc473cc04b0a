#!/bin/sh
# Build the libFuzzer harnesses with clang (ASan + UBSan) and run each for SECONDS.
# usage: tests/fuzz/run.sh SECONDS [BUILD_DIR]
secs=${1:-20}; out=${2:-build/fuzz}
mkdir -p "$out/corpus_config" "$out/corpus_checkpoint"
cp docs/examples/*.ini "$out/corpus_config/" 2>/dev/null
printf '[run]\ndt = 0.01\n[fiber]\nanchor = 0 0 1\n[point_force]\nforce = 1 0 0\n' > "$out/corpus_config/seed.ini"
CFLAGS="-std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -DSKEIN_PRESET_SMALL -DSKEIN_PORT_NAME=\"null\" -DSKEIN_LA_NAME=\"reference\" -D_POSIX_C_SOURCE=200809L -Iinclude -Iport -Itools"
common="tools/config.c tools/checkpoint.c tools/fileio.c core/base/build_info.c core/base/status.c"
clang $CFLAGS -o "$out/fuzz_config" tests/fuzz/fuzz_config.c $common -lm || exit 1

clang $CFLAGS -o "$out/fuzz_checkpoint" tests/fuzz/fuzz_checkpoint.c $common -lm || exit 1
# a valid checkpoint as seed, written by the real writer
clang -std=c99 -g -DSKEIN_PRESET_SMALL -DSKEIN_PORT_NAME=\"null\" -DSKEIN_LA_NAME=\"reference\" -D_POSIX_C_SOURCE=200809L -Iinclude -Iport -Itools \
    -o "$out/make_seed" tests/fuzz/make_seed.c tools/checkpoint.c tools/fileio.c core/base/build_info.c core/base/status.c || exit 1
"$out/make_seed" "$out/corpus_checkpoint/valid.skc" || exit 1
rc=0
for h in config checkpoint; do
    echo "fuzz_$h: ${secs}s"
    "$out/fuzz_$h" -max_total_time="$secs" -max_len=4096 -timeout=5 -artifact_prefix="$out/" "$out/corpus_$h" > "$out/fuzz_$h.log" 2>&1 || { rc=1; tail -n 30 "$out/fuzz_$h.log"; }
    grep -E "^#[0-9]+.*DONE|Done [0-9]+ runs" "$out/fuzz_$h.log" | tail -n 1
done
exit $rc
