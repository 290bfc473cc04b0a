#!/bin/sh
# Preset tiny (microcontroller-class sizes, serial null port, reference algebra): the
# footprint `skein info` reports is <= 4 MiB, the single-fiber flutter example and the
# 16-fiber bed (docs/examples/tiny_bed.ini) run, and --profile accounts for the bed's time.
. "$(dirname "$0")/lib_cli.sh"
b=${SKEIN_BUILD:-build}/tiny
make --no-print-directory -s PRESET=tiny PORT=null LA=ref B="$b" driver > /dev/null || fail "make PRESET=tiny driver failed"
T=$b/obj/tiny-null-ref/skein
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT
"$T" info > "$d/info" || fail "skein info failed"
grep -q '^preset *tiny' "$d/info" || fail "not the tiny preset: $(grep '^preset' "$d/info")"
total=$(awk '$1 == "total" {print $2}' "$d/info")
[ -n "$total" ] || fail "no total footprint in skein info"
[ "$total" -le 4194304 ] || fail "tiny footprint $total bytes > 4 MiB"
echo "tiny footprint: $total bytes (<= 4194304)"

"$T" run docs/examples/single_fiber_flutter.ini -o "$d/flutter" --quiet 2> "$d/flutter.err" || { cat "$d/flutter.err"; fail "flutter example failed"; }
# the fiber beats: the tip leaves the axis (the straight state is unstable at sigma L^3/E = 90)
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "tip_x") c = i; next }
         { if ($c > m) m = $c; if (-$c > m) m = -$c } END { if (!c || m < 0.1) exit 1; printf "flutter: max |tip_x| = %.3f L\n", m }' \
    "$d/flutter/series.csv" || fail "flutter: the tip never left the axis (max |tip_x| < 0.1 L)"

"$T" run docs/examples/tiny_bed.ini -o "$d/bed" --profile 2> "$d/bed.err" || { cat "$d/bed.err"; fail "tiny bed failed"; }
cat "$d/bed.err"
p=$d/bed/profile.csv
[ -f "$p" ] || fail "no profile.csv"
head -n 1 "$p" | grep -q '^region,calls,seconds,share' || fail "profile.csv header: $(head -n 1 "$p")"
for r in stokeslet wall_solve wall_velocity block_build_lu gmres io rest total; do
    grep -q "^$r," "$p" || fail "profile.csv has no $r row"
done
# the regions the kernel and driver mark cover >= 95% of the run's wall time; not under the
# sanitizers (make sanitize sets SKEIN_TEST_SANITIZED): there the unmarked setup (config,
# allocation, init) runs many times slower than the kernel, so the shares mean little (93.6% seen)
# A wall-time share is noisy on a loaded machine (93.1% seen once at load 15, 95-97% alone):
# a second profiled run is taken before failing, the best of the two counts.
covered() {
    awk -F, 'NR > 1 && $1 != "rest" && $1 != "total" { s += $4 } END { printf "  named regions: %.1f%% of wall time\n", 100 * s; exit !(s >= 0.95) }' "$1"
}
if [ -z "${SKEIN_TEST_SANITIZED:-}" ]; then
    if ! covered "$p"; then
        "$T" run docs/examples/tiny_bed.ini -o "$d/bed2" --profile 2> /dev/null || fail "tiny bed (second profile) failed"
        covered "$d/bed2/profile.csv" || fail "named regions account for < 95% of the wall time (twice)"
    fi
else
    echo "  sanitizer build: region coverage not checked"
fi
# the rows (with rest) add up to the total
awk -F, 'NR > 1 && $1 != "total" { s += $3 } $1 == "total" { t = $3 } END { exit !(t > 0 && s > 0.999 * t && s < 1.001 * t) }' "$p" \
    || fail "profile rows do not add up to the total"
