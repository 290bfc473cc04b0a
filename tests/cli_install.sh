#!/bin/sh
# make install PREFIX=... installs bin/skein, the skein-* Python tools, the man page, bash
# completion, libskein.a, the headers and skein.pc; an external program builds against it with
# pkg-config alone and runs.
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
make -s install PREFIX="$d/prefix" B="${SKEIN_BUILD:-build}" >"$d/install.log" 2>&1 || { cat "$d/install.log"; fail "make install failed"; }
for f in lib/libskein.a include/skein/skein.h include/skein/skein_config.h lib/pkgconfig/skein.pc \
         bin/skein share/man/man1/skein.1 share/bash-completion/completions/skein; do
    [ -f "$d/prefix/$f" ] || fail "missing installed file $f"
done
for t in skein skein-render-fibers skein-sweep skein-figures skein-load skein-carpet-plot; do
    [ -x "$d/prefix/bin/$t" ] || fail "installed $t is not an executable"
done
[ "$("$d/prefix/bin/skein" --version | wc -l)" -eq 1 ] || fail "installed skein --version is not one line"
"$d/prefix/bin/skein-render-fibers" --help > /dev/null || fail "installed skein-render-fibers --help failed"
bash -n "$d/prefix/share/bash-completion/completions/skein" || fail "bash completion has a syntax error"
export PKG_CONFIG_PATH="$d/prefix/lib/pkgconfig"
flags=$(pkg-config --cflags --libs skein) || fail "pkg-config does not know skein"
cc -std=c99 -Wall -Werror -o "$d/embed" docs/examples/embed.c $flags || fail "embed.c does not build: cc ... $flags"
"$d/embed" > "$d/out.txt" || fail "embed did not run"
grep -q "^skein $(sed -n 's/^#define SKEIN_VERSION_STRING "\(.*\)"/\1/p' include/skein_build.h): t = .* after 20 steps, energy" "$d/out.txt" \
    || fail "unexpected output: $(cat "$d/out.txt")"
cat "$d/out.txt"
echo "install + pkg-config build ok ($flags)"
