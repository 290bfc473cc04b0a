#!/bin/sh
# ABI guard: a program compiled with other compile-time sizes than its libskein.a must not link
# (skein_build.h pastes every layout-changing size into one symbol name that skein.h references).
. "$(dirname "$0")/lib_cli.sh"
lib=${SKEIN_BUILD:-build}/libskein.a
if [ ! -f "$lib" ]; then
    # make sanitize builds only the instrumented test binaries; make test checks the guard
    [ -n "${SKEIN_BUILD:-}" ] && case "$SKEIN_BUILD" in *asan*) echo "skip: no $lib in the sanitizer build"; exit 0;; esac
    fail "$lib missing (make all first)"
fi
preset=$("${SKEIN_MAIN:-build/skein}" info | sed -n 's/^preset *//p')
P=$(echo "$preset" | tr a-z A-Z)
other=SMALL; [ "$P" = SMALL ] && other=LARGE
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
libs="$lib -lopenblas -lm -lpthread"
build() { cc -std=c99 -Wall -Werror -Iinclude "$@" -o "$d/embed" docs/examples/embed.c $libs > "$d/log" 2>&1; }
build -DSKEIN_PRESET_$P || { cat "$d/log"; fail "embed.c does not link with the library's own preset $preset"; }
echo "same preset ($preset): links"
if build -DSKEIN_PRESET_$other; then fail "embed.c compiled for preset $other linked against the $preset library"; fi
grep -q 'undefined reference to .skein_abi_1_' "$d/log" || { cat "$d/log"; fail "preset mismatch failed, but not at the ABI guard"; }
echo "preset $other against the $preset library: refused at link time ($(grep -o 'skein_abi_1_[0-9_]*' "$d/log" | head -n 1))"
if build -DSKEIN_PRESET_$P -DSKEIN_MAX_FIBERS=100; then fail "embed.c with SKEIN_MAX_FIBERS=100 linked"; fi
grep -q 'undefined reference to .skein_abi_1_100_' "$d/log" || { cat "$d/log"; fail "size mismatch not caught by the ABI guard"; }
echo "one size changed (SKEIN_MAX_FIBERS=100): refused at link time"
