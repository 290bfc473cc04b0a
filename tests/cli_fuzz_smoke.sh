#!/bin/sh
# A short libFuzzer smoke run of the config parser and checkpoint reader (ASan + UBSan).
# `make fuzz` runs the same harnesses for longer (FUZZ_SECONDS, default 300 each).
. "$(dirname "$0")/lib_cli.sh"
command -v clang >/dev/null || fail "clang is not installed (tools/deps.sh installs it)"
sh tests/fuzz/run.sh "${SKEIN_FUZZ_SMOKE_SECONDS:-10}" "${SKEIN_BUILD:-build}/fuzz-smoke" || fail "fuzzer found a crash (see the log above)"
