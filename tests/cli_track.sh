#!/bin/sh
# skein track / skein synth end to end: FakeTracks detection and linking counts (TrackMate
# 3.4.2: 133 spots; 128 links), synthetic movies of phi = 0 and phi = 90 degree rigid
# rotations (theta and handedness recovered), the detect -> link -> flow chain against the
# one-shot pipeline, 3D (--3d, nn linker, ellipsoid), and bad input (exit 2 naming the file).
# env: SKEIN = driver of the test preset.
set -u
S=${SKEIN:-build/skein}
T=$(mktemp -d "${TMPDIR:-/tmp}/skein-cli-track.XXXXXX")
trap 'rm -rf "$T"' EXIT
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
val() { sed -n "s/^$2 = \([^ ]*\).*/\1/p" "$1" | head -n 1; }
rows() { grep -v '^#' "$1" | tail -n +2 | wc -l; } # data rows under the provenance lines
expect_usage() { # name, expected text, command...
    name=$1; text=$2; shift 2
    "$@" > "$T/out" 2> "$T/err"; rc=$?
    if [ $rc -eq 2 ] && grep -q -- "$text" "$T/err"; then echo "ok   $name (exit 2: $(head -c 160 "$T/err"))";
    else echo "FAIL $name (exit $rc): $(cat "$T/err")"; fail=1; fi
}

# ---- FakeTracks (skipped when ../shared/data is absent) ----------------------------------
FT=../shared/data/faketracks
if [ -d "$FT/frames" ]; then
    $S track detect "$FT/frames" --radius 5 --threshold 5 -o "$T/ft_spots.csv" 2> "$T/err"
    check "FakeTracks DoG r5 t5: 133 spots (TrackMate 3.4.2)" '[ $(rows "$T/ft_spots.csv") -eq 133 ]'
    $S track link "$T/ft_spots.csv" --max-link 15 --gap-closing --max-gap-frames 2 --max-gap-distance 15 -o "$T/ft_links.csv" 2> "$T/err"
    check "FakeTracks simple LAP: 128 links (TrackMate 3.4.2)" '[ $(rows "$T/ft_links.csv") -eq 128 ]'
    $S track "$FT/frames" --radius 2.5 --threshold 4 --gap-closing --splitting 15 --merging 15 -o "$T/ft" 2> "$T/err"
    check "FakeTracks r2.5 t4 pipeline: 243 spots, 230 links" '[ "$(val "$T/ft/summary.txt" spots)" = 243 ] && [ "$(val "$T/ft/summary.txt" links)" = 230 ]'
    check "pipeline outputs" 'for f in spots.csv links.csv tracks.csv grid.csv summary.txt tracks.xml projection.png tracks.svg field.svg; do [ -s "$T/ft/$f" ] || exit 1; done'
    check "TrackMate XML has 243 spots" '[ $(grep -c "<Spot " "$T/ft/tracks.xml") -eq 243 ]'
    $S track link "$T/ft/tracks.xml" --gap-closing --splitting 15 --merging 15 -o "$T/ft_relink.csv" 2> "$T/err"
    check "our XML reads back and relinks to the same 230 links" '[ $(rows "$T/ft_relink.csv") -eq 230 ]'
    first=$(ls "$FT/frames" | grep -i '\.tif' | sort | head -n 1); absft=$(cd "$FT/frames" && pwd -P)
    check "tracks.xml of a folder input names its images ($first in $absft/)" "grep -q 'ImageData filename=\"$first\" folder=\"$absft/\"' '$T/ft/tracks.xml'"
    # TrackMate XML with three invisible spots: the reader drops them
    awk 'BEGIN{n=0} /<Spot /{ if (n < 3) { sub(/VISIBILITY="1"/, "VISIBILITY=\"0\""); n++ } } {print}' "$T/ft/tracks.xml" > "$T/ft_inv.xml"
    $S track link "$T/ft_inv.xml" --max-link 15 -o "$T/ft_inv_links.csv" 2> "$T/err"
    check "TrackMate XML: 3 invisible spots dropped (240 of 243 linked)" 'grep -q "3 invisible spots" "$T/err" && grep -q "link: 240 spots" "$T/err"'
    check "tracks.xml timeinterval read back as the frame interval" 'grep -q "frame interval 1 s, .*timeinterval" "$T/err"'
else
    echo "skip FakeTracks: $FT not found (CI needs shared/ beside the repository)"
fi

# ---- synthetic movies: theta and handedness of known flows -----------------------------
for phi in 0 90; do
    $S synth -o "$T/syn$phi.tif" --boundary "$T/out$phi.csv" --phi $phi --seed $((phi + 3)) 2> "$T/err" || { cat "$T/err"; fail=1; }
    P=$(sed -n 's/.*at \([0-9.]*,[0-9.]*\)$/\1/p' "$T/out$phi.csv" | head -n 1)
    $S track "$T/syn$phi.tif" --radius 1.0 --threshold 20 --max-link 2 --boundary "$T/out$phi.csv" --posterior "$P" -o "$T/s$phi" 2> "$T/err" || { cat "$T/err"; fail=1; }
    th=$(val "$T/s$phi/summary.txt" theta_deg); hd=$(val "$T/s$phi/summary.txt" handedness)
    echo "     synth phi=$phi: theta=$th handedness=$hd links=$(val "$T/s$phi/summary.txt" links)"
    if [ $phi = 0 ]; then
        check "phi 0: theta within 5 deg of 90, handedness +1" "awk -v t=$th 'BEGIN{exit !(t > 85 && t <= 90)}' && [ '$hd' = '+1' ]"
    else
        check "phi 90: theta within 5 deg of 0, handedness 0 (undefined, as synth says)" "awk -v t=$th 'BEGIN{exit !(t >= 0 && t < 5)}' && [ '$hd' = '0' ]"
    fi
done
$S synth -o "$T/synm.tif" --boundary "$T/outm.csv" --omega -0.005 --seed 11 2> /dev/null
P=$(sed -n 's/.*at \([0-9.]*,[0-9.]*\)$/\1/p' "$T/outm.csv" | head -n 1)
$S track "$T/synm.tif" --radius 1.0 --threshold 20 --max-link 2 --boundary "$T/outm.csv" --posterior "$P" -o "$T/sm" 2> /dev/null
check "reversed rotation: handedness -1" '[ "$(val "$T/sm/summary.txt" handedness)" = -1 ]'
$S track "$T/synm.tif" --radius 1.0 --threshold 20 --max-link 2 --boundary "$T/outm.csv" --posterior "$P" --slab-side -1 -o "$T/sm2" 2> /dev/null
check "slab on the -z side flips the reading: handedness +1" '[ "$(val "$T/sm2/summary.txt" handedness)" = +1 ]'

absT=$(cd "$T" && pwd -P)
check "tracks.xml of a file input names it and its absolute folder" "grep -q 'ImageData filename=\"syn0.tif\" folder=\"$absT/\"' '$T/s0/tracks.xml'"

# ---- a sampled flow (the CSV `skein sample` writes): the same rotation on a grid ---------
awk 'BEGIN{print "x,y,z,ux,uy,uz"; w=0.005; for(x=-60;x<=60;x+=6) for(y=-30;y<=30;y+=6) for(z=16;z<=30;z+=2) printf "%g,%g,%g,%g,%g,%g\n",x,y,z,0,-w*z,w*y}' > "$T/samp.csv"
$S synth -o "$T/sc.tif" --boundary "$T/sc.csv" --flow "csv:$T/samp.csv" --seed 5 2> "$T/err" || { cat "$T/err"; fail=1; }
P=$(sed -n 's/.*at \([0-9.]*,[0-9.]*\)$/\1/p' "$T/sc.csv" | head -n 1)
$S track "$T/sc.tif" --radius 1.0 --threshold 20 --max-link 2 --boundary "$T/sc.csv" --posterior "$P" -o "$T/scout" 2> /dev/null
check "synth from a sampled-flow CSV: theta near 90, handedness +1" "awk -v t=$(val "$T/scout/summary.txt" theta_deg) 'BEGIN{exit !(t > 85)}' && [ '$(val "$T/scout/summary.txt" handedness)' = '+1' ]"
printf 'x,y,z,ux\n0,0,0,1\n' > "$T/badflow.csv"
expect_usage "sampled flow without uy" "badflow.csv: missing column" $S synth -o "$T/x.tif" --flow "csv:$T/badflow.csv"

# ---- the chain detect -> link -> flow gives the pipeline's numbers ----------------------
P=$(sed -n 's/.*at \([0-9.]*,[0-9.]*\)$/\1/p' "$T/out0.csv" | head -n 1)
$S track detect "$T/syn0.tif" --radius 1.0 --threshold 20 -o "$T/c_spots.csv" 2> /dev/null
$S track link "$T/c_spots.csv" --max-link 2 --frame-interval 4 -o "$T/c_links.csv" 2> /dev/null
$S track flow "$T/c_links.csv" --boundary "$T/out0.csv" --posterior "$P" -o "$T/c_flow" 2> "$T/err" || cat "$T/err"
check "chain theta = pipeline theta" '[ "$(val "$T/c_flow/summary.txt" theta_deg)" = "$(val "$T/s0/summary.txt" theta_deg)" ]'
check "chain bins = pipeline bins" 'cmp -s "$T/c_flow/bins.csv" "$T/s0/bins.csv"'

# ---- the frame interval through every stage: a 2 s movie, stage by stage = all in one -----
$S synth -o "$T/dt2.tif" --boundary "$T/dt2.csv" --dt 2 --tracers 300 --frames 30 --seed 21 2> /dev/null
P=$(sed -n 's/.*at \([0-9.]*,[0-9.]*\)$/\1/p' "$T/dt2.csv" | head -n 1)
$S track "$T/dt2.tif" --radius 1.0 --threshold 20 --max-link 2 --boundary "$T/dt2.csv" --posterior "$P" -o "$T/dt2all" 2> /dev/null
$S track detect "$T/dt2.tif" --radius 1.0 --threshold 20 -o "$T/dt2_spots.csv" 2> /dev/null
$S track link "$T/dt2_spots.csv" --max-link 2 -o "$T/dt2_links.csv" 2> "$T/err"
$S track flow "$T/dt2_links.csv" --boundary "$T/dt2.csv" --posterior "$P" -o "$T/dt2chain" 2> /dev/null
sa=$(val "$T/dt2all/summary.txt" speed_mean); sc=$(val "$T/dt2chain/summary.txt" speed_mean)
echo "     2 s movie: speed all-in-one $sa, detect -> link -> flow $sc um/s"
check "2 s frames: chain speed = all-in-one speed (and not 1 s)" '[ -n "$sa" ] && [ "$sa" = "$sc" ] && grep -q "^frame_interval = 2 s" "$T/dt2chain/summary.txt"'
check "spots.csv states the frame interval and POSITION_T = frame x 2 s" 'grep -q "^# frame_interval = 2 s" "$T/dt2_spots.csv" && awk -F, "/^ID/ && \$9 > 0 { if (\$8 != 2 * \$9) bad = 1 } END { exit bad }" "$T/dt2_spots.csv"'
check "grid.csv keeps no box with fewer than 30 vectors" 'awk -F, "NR > 1 && \$5 < 30 { bad = 1 } END { exit bad || NR < 2 }" "$T/dt2all/grid.csv"'
check "summary.txt says how many boxes it dropped" 'grep -q "^boxes_dropped = [0-9][0-9]* (fewer than 30 vectors)" "$T/dt2all/summary.txt"'
$S track flow "$T/dt2_links.csv" --boundary "$T/dt2.csv" --posterior "$P" --min-vectors 100000 -o "$T/dt2none" 2> "$T/err"
check "no box with enough vectors: theta nan, warned" '[ "$(val "$T/dt2none/summary.txt" theta_deg)" = nan ] && grep -q "no 5 box" "$T/err" && [ $(rows "$T/dt2none/grid.csv") -eq 0 ]'
$S track flow "$T/dt2_links.csv" --boundary "$T/dt2.csv" --posterior "$P" --grid-rule grow -o "$T/dt2grow" 2> "$T/err"
check "--grid-rule grow: radius growth reported" 'grep -q "^nodes_grown = " "$T/dt2grow/summary.txt" && grep -q "^grid_rule = grow" "$T/dt2grow/summary.txt"'
$S track link "$T/dt2_spots.csv" -o "$T/x.csv" 2> "$T/err"
check "no --max-link: warned" 'grep -q "no --max-link given" "$T/err"'
$S track link "$T/dt2_spots.csv" --max-link 40 -o "$T/x.csv" 2> "$T/err"
check "max link far above the spot spacing: warned" 'grep -q "exceeds the median nearest-neighbour spacing" "$T/err"'
check "field.svg: scale bar, arrow key, axes with units, theta title" 'grep -q "um/s</text>" "$T/dt2all/field.svg" && grep -q "x (um)" "$T/dt2all/field.svg" && grep -q "theta = " "$T/dt2all/field.svg" && grep -q "tracks, " "$T/dt2all/tracks.svg"'

# ---- 3D: z stack, 3D detection, nn linker, ellipsoid from slice outlines ----------------
$S synth -o "$T/s3.tif" --boundary "$T/o3.csv" --z-slices 6 --tracers 100 --seed 7 2> /dev/null
P=$(sed -n 's/.*at \([0-9.]*,[0-9.]*\)$/\1/p' "$T/o3.csv" | head -n 1)
$S track "$T/s3.tif" --3d --radius 1.2 --threshold 15 --max-link 2.5 --linker nn --boundary "$T/o3.csv" --posterior "$P" -o "$T/s3" 2> "$T/err" || cat "$T/err"
check "3D: ellipsoid c recovered (30 um) and v_y dominant" "awk -v c=$(val "$T/s3/summary.txt" ellipsoid_c) -v y=$(val "$T/s3/summary.txt" v3d_rel_y) 'BEGIN{exit !(c > 29 && c < 31 && y > 0.5)}'"

# ---- determinism: a second run and a 2-thread run give byte-identical results ----------
P=$(sed -n 's/.*at \([0-9.]*,[0-9.]*\)$/\1/p' "$T/out0.csv" | head -n 1)
$S track "$T/syn0.tif" --radius 1.0 --threshold 20 --max-link 2 --boundary "$T/out0.csv" --posterior "$P" -t 2 -o "$T/s0b" 2> /dev/null
check "2 threads: identical spots, links, grid, bins" 'for f in spots.csv links.csv grid.csv bins.csv tracks.xml; do cmp -s "$T/s0/$f" "$T/s0b/$f" || exit 1; done'
if command -v python3 > /dev/null 2>&1 && [ -s "$T/s0/projection.png" ]; then
    check "projection.png is a valid PNG (CRCs, zlib stream, 260x140 grey)" "python3 - '$T/s0/projection.png' <<'EOF'
import struct, sys, zlib
b = open(sys.argv[1], 'rb').read()
assert b[:8] == b'\\x89PNG\\r\\n\\x1a\\n'
p, idat, w = 8, b'', None
while p < len(b):
    n, = struct.unpack('>I', b[p:p + 4]); t = b[p + 4:p + 8]; d = b[p + 8:p + 8 + n]
    assert struct.unpack('>I', b[p + 8 + n:p + 12 + n])[0] == zlib.crc32(t + d) & 0xffffffff
    if t == b'IHDR': w, h = struct.unpack('>II', d[:8])
    if t == b'IDAT': idat += d
    p += 12 + n
assert (w, h) == (260, 140) and len(zlib.decompress(idat)) == h * (w + 1)
EOF"
fi

# ---- bad input: exit 2 with a message naming the file ----------------------------------
printf 'not a tiff at all' > "$T/bad.tif"
expect_usage "unreadable TIFF" "bad.tif" $S track detect "$T/bad.tif" --radius 1 --threshold 1 -o "$T/x.csv"
head -c 20000 "$T/syn0.tif" > "$T/trunc.tif"
expect_usage "truncated TIFF" "trunc.tif" $S track detect "$T/trunc.tif" --radius 1 --threshold 1 -o "$T/x.csv"
if command -v python3 > /dev/null 2>&1; then
    python3 - "$T/rgb.tif" <<'EOF'
import struct, sys
w = h = 4
data = bytes(range(w * h * 3))
ents = [(256, 3, 1, w), (257, 3, 1, h), (258, 3, 1, 8), (259, 3, 1, 1), (262, 3, 1, 2),
        (273, 4, 1, 8), (277, 3, 1, 3), (279, 4, 1, len(data))]
ifd = 8 + len(data)
out = b'II' + struct.pack('<HI', 42, ifd) + data + struct.pack('<H', len(ents))
for tag, typ, cnt, val in ents:
    out += struct.pack('<HHI', tag, typ, cnt) + (struct.pack('<HH', val, 0) if typ == 3 else struct.pack('<I', val))
out += struct.pack('<I', 0)
open(sys.argv[1], 'wb').write(out)
EOF
    expect_usage "unsupported sample format (RGB)" "unsupported sample format" $S track detect "$T/rgb.tif" --radius 1 --threshold 1 -o "$T/x.csv"
    python3 - "$T" <<'EOF'
import struct, sys
def tiff(path, w, h, bps, fmt, data):
    ents = [(256, 4, 1, w), (257, 4, 1, h), (258, 3, 1, bps), (259, 3, 1, 1), (262, 3, 1, 1),
            (273, 4, 1, 8), (277, 3, 1, 1), (278, 4, 1, h), (279, 4, 1, len(data)), (339, 3, 1, fmt)]
    ifd = 8 + len(data) + (len(data) & 1)
    out = b'II' + struct.pack('<HI', 42, ifd) + data + b'\0' * (len(data) & 1) + struct.pack('<H', len(ents))
    for tag, typ, cnt, val in ents:
        out += struct.pack('<HHI', tag, typ, cnt) + (struct.pack('<HH', val, 0) if typ == 3 else struct.pack('<I', val))
    open(path, 'wb').write(out + struct.pack('<I', 0))
d = sys.argv[1]
tiff(d + '/one.tif', 1, 1, 8, 1, b'\x07')
tiff(d + '/nan.tif', 4, 4, 32, 3, struct.pack('<16f', *([1.0] * 5 + [float('nan')] + [1.0] * 10)))
tiff(d + '/huge.tif', 100000, 100000, 8, 1, b'\0' * 64)
EOF
    expect_usage "1x1 image: file and the 3x3 minimum named" "one.tif: page 0: image of 1x1 px is smaller than the 3x3" $S track detect "$T/one.tif" --radius 1 --threshold 1 -o "$T/x.csv"
    expect_usage "NaN pixel: file and position named" "nan.tif: page 0: non-finite pixel value (NaN) at x = 1, y = 1" $S track detect "$T/nan.tif" --radius 1 --threshold 1 -o "$T/x.csv"
    expect_usage "huge declared size: the limit named" "huge.tif: page 0: image of 100000x100000 px exceeds this build's limits (SKEIN_TRACK_MAX_LINE" $S track detect "$T/huge.tif" --radius 1 --threshold 1 -o "$T/x.csv"
fi
expect_usage "missing stack" "nonexistent.tif" $S track detect "$T/nonexistent.tif" --radius 1 --threshold 1 -o "$T/x.csv"
: > "$T/empty.csv"
expect_usage "empty spots file" "empty.csv: empty file" $S track link "$T/empty.csv" -o "$T/x.csv"
echo "id,frame,x,y" > "$T/header.csv"
expect_usage "spots file with no rows" "header.csv: no spots" $S track link "$T/header.csv" -o "$T/x.csv"
printf 'LABEL,ID,TRACK_ID,QUALITY,POSITION_X,POSITION_Y,POSITION_Z,POSITION_T,FRAME\nLabel,Spot ID,Track ID,Quality,X,Y,Z,T,Frame\nLabel,Spot ID,Track ID,Quality,X,Y,Z,T,Frame\n,,,(quality),(micron),(micron),(micron),(sec),\nID0,0,0,1,1.0,1.0,0,0,0\nID1,1,0,1,2.0,1.5,0,1,1\nID2,2,0,1,3.0,2.0,0,2,2\n' > "$T/tm7.csv"
$S track link "$T/tm7.csv" --max-link 3 -o "$T/tm7_links.csv" 2> "$T/err"
check "TrackMate 7 CSV export (4 header lines) reads: 2 links" '[ $(rows "$T/tm7_links.csv") -eq 2 ]'
printf 'id,x,y\n1,2,3\n' > "$T/nofr.csv"
expect_usage "missing frame column" "nofr.csv: missing column 'frame" $S track link "$T/nofr.csv" -o "$T/x.csv"
printf 'ID,FRAME,POSITION_X\n1,0,3\n' > "$T/noy.csv"
expect_usage "missing y column" "noy.csv: missing column 'y" $S track link "$T/noy.csv" -o "$T/x.csv"
printf 'id,frame,x,y\n1,0,1,1\n1,1,2,2\n' > "$T/dup.csv"
expect_usage "duplicate ids" "dup.csv: linking failed" $S track link "$T/dup.csv" -o "$T/x.csv"
printf 'id,frame,x,y\n1,0,1,1\n2,99999999,2,2\n' > "$T/farframe.csv"
expect_usage "a frame beyond the build's limit: named" "farframe.csv: frame 99999999 exceeds SKEIN_TRACK_MAX_FRAMES" $S track link "$T/farframe.csv" --max-link 3 -o "$T/x.csv"
printf 'mid_x,mid_y,vx\n1,2,3\n' > "$T/novy.csv"
expect_usage "links without vy" "novy.csv: missing column 'vy'" $S track flow "$T/novy.csv" -o "$T/xf"
printf 'x,y\n0,0\n1,1\n2,2\n3,3\n4,4\n5,5\n' > "$T/line.csv"
expect_usage "collinear boundary" "line.csv: ellipse fit" $S track flow "$T/c_links.csv" --boundary "$T/line.csv" --posterior 1,1 -o "$T/xf"
expect_usage "bad option value" "--radius" $S track detect "$T/syn0.tif" --radius -3 --threshold 1 -o "$T/x.csv"
expect_usage "missing parameters" "needs" $S track detect "$T/syn0.tif" -o "$T/x.csv"
expect_usage "synth bad cell" "--cell" $S synth -o "$T/x.tif" --cell 1,2

exit $fail
