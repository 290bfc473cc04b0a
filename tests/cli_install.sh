#!/bin/sh
# make install PREFIX=... installs bin/skein, the skein-* Python tools, the man page, bash
# completion, libskein.a, the headers and skein.pc; an external program (docs/examples/embed.c,
# the cell model through the kernel API) builds against it with pkg-config alone, runs, and
# prints the energy and Omega of `skein run` to the last digit.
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
# the same case through `skein run` of the installed build, in parallel: demo.ini at
# t_final = 30 (frames off: they do not touch the state); its last series row must carry the
# same digits as embed.c's line
main=${SKEIN_MAIN:-build/skein}
sed -e 's/^t_final = .*/t_final = 30/' -e 's/^frames = .*/frames = false/' -e 's/^flow_slices = .*/flow_slices = 0/' \
    docs/examples/demo.ini > "$d/demo30.ini"
"$main" run "$d/demo30.ini" -o "$d/run" --quiet > "$d/run.log" 2>&1 &
run_pid=$!
"$d/embed" "$d/demo30.ini" > "$d/out.txt" || fail "embed did not run"
cat "$d/out.txt"
grep -q "^skein $(sed -n 's/^#define SKEIN_VERSION_STRING "\(.*\)"/\1/p' include/skein_build.h): t = 30 after [0-9]* steps, energy" "$d/out.txt" \
    || fail "unexpected output: $(cat "$d/out.txt")"
wait $run_pid || { cat "$d/run.log"; fail "skein run demo30 failed"; }
want=$(tail -n 1 "$d/run/series.csv" | awk -F, '{print "t = " $2 " after " $1 " steps, energy " $4 ", omega " $5 " " $6 " " $7}')
got=$(sed 's/^skein [^:]*: //' "$d/out.txt")
[ "$got" = "$want" ] || fail "embed.c and skein run differ: embed '$got', run '$want'"
echo "embed.c = skein run to the last digit: $want"
echo "install + pkg-config build ok ($flags)"
