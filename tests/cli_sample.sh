#!/bin/sh
# skein sample: Oseen's closed form for a unit point force at the centre of a no-slip sphere
# of radius 5 (acceptance: < 1e-3 relative for r <= 0.8 R with 2000-6000 wall nodes), the
# free-space Stokeslet + rotlet for shape = none, and bad input (exit 2 naming the problem).
. "$(dirname "$0")/lib_cli.sh"
d=$(mktemp -d); trap 'rm -rf "$d"' EXIT

# points: 3 shells up to r = 0.8 R = 4, spread over directions (deterministic)
awk 'BEGIN { print "x,y,z"; n = 0
  for (s = 1; s <= 4; s++) for (k = 0; k < 30; k++) {
    r = s; c = 1 - 2 * (k + 0.5) / 30; t = atan2(sqrt(1 - c * c), c); p = 2.399963 * k
    printf "%.17g,%.17g,%.17g\n", r * sin(t) * cos(p), r * sin(t) * sin(p), r * cos(t) } }' > "$d/pts.csv"

for nodes in 2000 6000; do
cat > "$d/oseen.ini" <<INI
[fluid]
viscosity = 1
[periphery]
shape = sphere
radius = 5
offset = 1
nodes = $nodes
[point_force]
position = 0 0 0
force = 1 0 0
INI
"$SKEIN" sample "$d/oseen.ini" --points "$d/pts.csv" -o "$d/out.csv" || fail "sample exited $?"
[ "$(head -n 1 "$d/out.csv")" = "x,y,z,ux,uy,uz" ] || fail "bad header: $(head -n 1 "$d/out.csv")"
[ "$(wc -l < "$d/out.csv")" -eq 121 ] || fail "expected 120 rows"
# Oseen (1927): u = [F/r + (F.x)x/r^3 - 3F/a + (2 r^2 F - (F.x)x)/a^3] / (8 pi mu)
awk -F, -v a=5 'NR > 1 { x = $1; y = $2; z = $3; r2 = x*x + y*y + z*z; r = sqrt(r2); fx = x
  c = 1 / (8 * 3.14159265358979323846)
  e0 = c * (1/r + fx*x/(r2*r) - 3/a + (2*r2 - fx*x)/(a*a*a))
  e1 = c * (fx*y/(r2*r) - fx*y/(a*a*a)); e2 = c * (fx*z/(r2*r) - fx*z/(a*a*a))
  d = sqrt(($4-e0)^2 + ($5-e1)^2 + ($6-e2)^2); m = sqrt(e0^2 + e1^2 + e2^2)
  if (d > dmax) dmax = d; if (m > umax) umax = m; if (d / m > pmax) pmax = d / m }
  END { printf "nodes '"$nodes"': max|u - u_Oseen| / max|u_Oseen| = %.3e, worst pointwise %.3e\n", dmax / umax, pmax
        exit !(dmax / umax < 1e-3 && pmax < 1e-3) }' "$d/out.csv" || fail "Oseen mismatch above 1e-3"
done

# the same sphere through the other wall paths: a revolution profile (spline through 401
# samples, axisymmetric solver) and a (nearly) triaxial ellipsoid (dense LU path)
awk 'BEGIN { print "x,r"; for (k = 0; k <= 400; k++) { th = 3.14159265358979323846 * k / 400
  printf "%.17g,%.17g\n", -5 * cos(th), (k == 0 || k == 400) ? 0 : 5 * sin(th) } }' > "$d/sph.csv"
printf '[periphery]\nshape = revolution\nprofile = sph.csv\noffset = 1\nnodes = 2000\n[point_force]\nforce = 1 0 0\n' > "$d/rev.ini"
printf '[periphery]\nshape = ellipsoid\naxes = 5 5.0000001 4.9999999\noffset = 1\nnodes = 700\n[point_force]\nforce = 1 0 0\n' > "$d/ell.ini"
for c in rev ell; do
"$SKEIN" sample "$d/$c.ini" --points "$d/pts.csv" -o "$d/$c.csv" || fail "$c: sample exited $?"
awk -F, -v a=5 'NR > 1 { x = $1; y = $2; z = $3; r2 = x*x + y*y + z*z; r = sqrt(r2); fx = x
  c = 1 / (8 * 3.14159265358979323846)
  e0 = c * (1/r + fx*x/(r2*r) - 3/a + (2*r2 - fx*x)/(a*a*a))
  e1 = c * (fx*y/(r2*r) - fx*y/(a*a*a)); e2 = c * (fx*z/(r2*r) - fx*z/(a*a*a))
  d = sqrt(($4-e0)^2 + ($5-e1)^2 + ($6-e2)^2); m = sqrt(e0^2 + e1^2 + e2^2)
  if (d > dmax) dmax = d; if (m > umax) umax = m }
  END { printf "'"$c"': max|u - u_Oseen| / max|u_Oseen| = %.3e\n", dmax / umax; exit !(dmax / umax < 1e-3) }' \
  "$d/$c.csv" || fail "$c: Oseen mismatch above 1e-3"
done

# free space: a Stokeslet plus a rotlet, closed form
cat > "$d/free.ini" <<'INI'
[periphery]
shape = none
[fluid]
viscosity = 2
[point_force]
position = 1 0 0
force = 0 0 3
torque = 0 1 0
INI
printf 'x,y,z\n1,2,2\n4,0,0\n' > "$d/p2.csv"
"$SKEIN" sample "$d/free.ini" --points "$d/p2.csv" > "$d/free.csv" || fail "free-space sample exited $?"
awk -F, 'NR > 1 { rx = $1 - 1; ry = $2; rz = $3; r2 = rx*rx + ry*ry + rz*rz; r = sqrt(r2)
  c = 1 / (8 * 3.14159265358979323846 * 2); fr = 3 * rz
  e0 = c * (fr*rx/(r2*r)) + c * (1*rz) / (r2*r); e1 = c * (fr*ry/(r2*r))
  e2 = c * (3/r + fr*rz/(r2*r)) + c * (-1*rx) / (r2*r)
  d = sqrt(($4-e0)^2 + ($5-e1)^2 + ($6-e2)^2); if (d > 1e-14) bad = 1 }
  END { exit bad }' "$d/free.csv" || fail "free-space field differs from the closed form"
echo "ok  free space Stokeslet + rotlet"

# bad input: exit 2 with a one-line message naming the point / file
printf 'x,y,z\n0,0,0\n0,0,5.5\n' > "$d/outside.csv"
out=$("$SKEIN" sample "$d/oseen.ini" --points "$d/outside.csv" -o "$d/o2.csv" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "outside point: exit $rc, expected 2 ($out)"
case "$out" in *"outside.csv:3: point (0, 0, 5.5) is not inside the wall"*) ;; *) fail "message: $out";; esac
[ ! -e "$d/o2.csv" ] || fail "an output file was written despite the error"
echo "ok  outside point: $out"
printf 'a,b\n1,2\n' > "$d/hdr.csv"
out=$("$SKEIN" sample "$d/oseen.ini" --points "$d/hdr.csv" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "bad header: exit $rc"
case "$out" in *"hdr.csv:1: header must be 'x,y,z'"*) ;; *) fail "message: $out";; esac
printf 'x,y,z\n1,2\n' > "$d/short.csv"
out=$("$SKEIN" sample "$d/oseen.ini" --points "$d/short.csv" 2>&1); rc=$?
[ $rc -eq 2 ] || fail "short row: exit $rc"
case "$out" in *"short.csv:2:"*) ;; *) fail "message: $out";; esac
"$SKEIN" sample "$d/oseen.ini" > /dev/null 2>&1; rc=$?
[ $rc -eq 2 ] || fail "missing --points: exit $rc"
echo "ok  bad input"
