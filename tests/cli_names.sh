#!/bin/sh
# Every global symbol of libskein.a starts with skein_; core/ objects call no allocator,
# printing, exit, clock, RNG or environment function (the same check also runs at link time).
. "$(dirname "$0")/lib_cli.sh"
obj=${SKEIN_OBJDIR:?}
sh tests/check_symbols.sh "$obj/libskein.a" "$obj/core" || fail "symbol check failed"
n=$(nm -g --defined-only "$obj/libskein.a" | awk 'NF==3 && $2 ~ /[TDBRCGSV]/' | wc -l)
echo "libskein.a: $n exported symbols, all prefixed skein_"
# and the source says the same: no forbidden call in core/ (comments excluded)
hits=$(grep -nE '\b(malloc|calloc|realloc|free|printf|fprintf|puts|exit|abort|rand|srand|clock|getenv)[[:space:]]*\(' core/*/*.c 2>/dev/null | grep -vE '^\S+:[0-9]+:\s*(/\*|\*)' | head -5)
[ -z "$hits" ] || fail "forbidden calls in core/: $hits"
echo "core/ sources call no forbidden function"
