#!/bin/sh
# Bad configuration input: every case must exit 2 with one line naming file:line, the key
# and the allowed range, never crash (exit >= 128) and never be silently accepted.
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT

expect_bad() { # name, expected-substring, config text
    name=$1; want=$2; shift 2
    printf '%b' "$1" > "$d/$name.ini"
    out=$("$SKEIN" run "$d/$name.ini" -o "$d/$name.out" 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "$name: exit $rc, expected 2 (output: $out)"
    [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "$name: message is not one line: $out"
    case "$out" in *"$want"*) ;; *) fail "$name: message lacks '$want': $out";; esac
    case "$out" in *"$d/$name.ini"*) ;; *) fail "$name: message does not name the file: $out";; esac
    echo "ok  $name: $out"
}

expect_bad unknown_key "$d/unknown_key.ini:2: [fibers] lenght: unknown key" '[fibers]\nlenght = 1\n'
expect_bad bad_number ":3: [run] dt = 1e-2x: not a number (allowed (0, " '[run]\n\ndt = 1e-2x\n'
expect_bad negative_length ":2: [fibers] length = -1: out of range (allowed (0, " '[fibers]\nlength = -1\n'
expect_bad zero_nodes ":2: [fibers] nodes = 0: out of range (allowed [4, " '[fibers]\nnodes = 0\n'
expect_bad too_many_fibers "count = 100000: above the compile-time maximum SKEIN_MAX_FIBERS" '[fibers]\ncount = 100000\n'
expect_bad too_many_wall_nodes "above the compile-time maximum SKEIN_MAX_WALL_NODES" '[periphery]\nnodes = 10000000\n'
expect_bad bad_enum "shape = cube: unknown value (allowed one of none|sphere|spheroid|ellipsoid|revolution)" '[periphery]\nshape = cube\n'
expect_bad bad_bool "cargo_reaction = maybe: not a boolean" '[fibers]\ncargo_reaction = maybe\n'
expect_bad bad_vec "axes = 1 2: expected 3 numbers" '[periphery]\naxes = 1 2\n'
expect_bad duplicate_key ":3: [run] dt: given twice in this section (first at line 2)" '[run]\ndt = 0.1\ndt = 0.2\n'
expect_bad unknown_section ":1: unknown section [fluids]" '[fluids]\nviscosity = 1\n'
expect_bad repeated_section "section [run] given again (first at line 1)" '[run]\ndt = 0.01\n[run]\nseed = 2\n'
expect_bad key_before_section ":1: key 'dt' before any [section]" 'dt = 0.1\n'
expect_bad no_equals ":2: expected 'key = value'" '[run]\ndt 0.1\n'
expect_bad nan_value "[run] dt = nan: not a number" '[run]\ndt = nan\n'
expect_bad integer_fraction "[fibers] count = 2.5: not an integer" '[fibers]\ncount = 2.5\n'
expect_bad offset_below_one "[periphery] offset = 0.9: out of range (allowed [1, " '[periphery]\noffset = 0.9\n'
expect_bad spheroid_axes ":3: [periphery] axes = 3 2 1: a spheroid needs b = c" '[periphery]\nshape = spheroid\naxes = 3 2 1\n'
expect_bad comment_only "no [section] in the file (only comments or blank lines)" '; only a comment\n# and another\n\n'
expect_bad hex_float ":2: [run] dt = 0x1p-7: not a number" '[run]\ndt = 0x1p-7\n'
expect_bad control_byte ":2: control byte 0x1b in column 8" '[run]\nseed = \033[2J1\n'
expect_bad periphery_nodes_zero ":2: [periphery] nodes = 0: out of range (allowed [32, " '[periphery]\nnodes = 0\n'
expect_bad default_key_no_line_0 ":1: [run] dt = 0.01: outside [dt_min, dt_max]" '[run]\ndt_max = 0.001\n'
expect_bad empty_file "empty config file" ''
expect_bad binary_garbage "contains NUL bytes" '\001\002\000\377garbage\n'

# model-level input errors (the config parses, the model refuses it)
expect_bad fibers_do_not_fit "do not fit on the attachment surface" '[periphery]\nradius = 1\nnodes = 200\n[fibers]\ncount = 400\nplacement = random\nmin_spacing = 0.5\n'
expect_bad fibonacci_too_dense "the Fibonacci lattice is too dense" '[periphery]\nradius = 1\nnodes = 200\n[fibers]\ncount = 200\nmin_spacing = 0.5\n'
expect_bad point_force_outside ":4: [point_force] position = 0 0 7 is not inside the cell wall" '[periphery]\nradius = 5\nnodes = 200\n[point_force]\nposition = 0 0 7\nforce = 1 0 0\n'
expect_bad fiber_outside "[fiber] anchor = 9 0 0 is not inside the cell wall" '[periphery]\nradius = 5\nnodes = 200\n[fiber]\nanchor = 9 0 0\n'
expect_bad placement_without_wall "needs a wall to place them on" '[periphery]\nshape = none\n[fibers]\ncount = 10\n'

case "$("$SKEIN" run "$d/control_byte.ini" 2>&1)" in *"$(printf '\033')"*) fail "a control byte was echoed";; esac
out=$("$SKEIN" run "$d/hex_float.ini" -t 1 -t 2 2>&1); rc=$?
[ $rc -eq 2 ] || fail "repeated -t: exit $rc"
case "$out" in *"-t given twice"*) echo "ok  repeated -t refused";; *) fail "repeated -t: $out";; esac
out=$("$SKEIN" run "$d/missing.ini" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "missing file: exit $rc"
case "$out" in *"missing.ini: cannot open config"*) echo "ok  missing file: $out";; *) fail "missing file: $out";; esac

# the compile-time maximum quoted in messages must match this build (skein info)
max=$("$SKEIN" info | awk '/SKEIN_MAX_FIBERS/ {print $2}')
out=$("$SKEIN" run "$d/too_many_fibers.ini" 2>&1)
case "$out" in *"SKEIN_MAX_FIBERS = $max "*) echo "ok  limit message quotes $max";; *) fail "limit message vs info ($max): $out";; esac

# a comment, an inline comment, CRLF line ends and a BOM are accepted: the error then is semantic
printf '\357\273\277; comment\r\n[run]\r\ndt = 0.5 ; inline\r\ndt_max = 0.1\r\n' > "$d/ok.ini"
out=$("$SKEIN" run "$d/ok.ini" 2>&1); rc=$?
case "$out" in *"dt = 0.5: outside [dt_min, dt_max]"*) echo "ok  comments/CRLF/BOM parsed";; *) fail "comments: rc $rc $out";; esac
echo "all config error cases pass"
