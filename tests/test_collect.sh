#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Real recordings in: acal-collect on the shared data's images and poses
# (ic-10x10 circle grid, ic-charuco) against their sessions, on rendered
# chessboard / AprilTag / dot recordings against the truth; its bad inputs;
# and acal-calibrate's words for the mistakes users make (units, quaternion
# order, a point seen once, too few translations).
bin=${1:-build/bin}
data=${ACAL_DATA:-../shared/data}
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ok() { echo "PASS collect/$1${2:+: $2}"; }
no() { echo "FAIL collect/$1: $2"; }
# expect NAME STATUS PATTERN command...: exit status and a stderr line
expect() {
  name=$1 want=$2 pat=$3; shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?
  if [ "$rc" = "$want" ] && grep -q -- "$pat" "$tmp/err"; then ok "$name"
  else no "$name" "exit $rc (want $want), '$pat' $(grep -q -- "$pat" "$tmp/err" && echo found || echo missing): $(head -c 400 "$tmp/err")"; fi
}
[ -x "$bin/acal-collect" ] || { no build "$bin/acal-collect not built (make; needs libopencv-contrib-dev, libapriltag-dev)"; exit 0; }
$py -c 'import numpy, scipy, cv2' 2>/dev/null || { no prerequisite "$py with numpy, scipy, cv2 not found (make deps)"; exit 0; }

# ---- ic-10x10: the circle grid, by activecal's blob detector ----
ic=$data/ic-10x10
if [ -f "$ic/cal_data.yaml" ]; then
  expect ic-10x10-collect 0 "14 of 15 images used" "$bin/acal-collect" --features circlegrid:10x10 --poses "$ic/cal_data.yaml" \
    --pose-format ic-yaml --units m -o "$tmp/ic.acal"
  grep -q "images/2.png: dropped: " "$tmp/err" && ok ic-10x10-dropped-named "$(grep /2.png "$tmp/err")" || no ic-10x10-dropped-named "no reason for image 2"
  r=$($py "$here/compare_sessions.py" "$ic/session.acal" "$tmp/ic.acal" 0.1)
  # same ids everywhere (no extra ids, every found id within 0.3 px of the
  # reference's: OpenCV's SimpleBlobDetector's centres, another estimator, not
  # the truth), and most centres within 0.1 px of it
  if $py - "$r" <<'PY'
import re, sys
m = re.search(r"same id found (\d+) \(([\d.]+)%\); of those within 0.1 px: (\d+) \(([\d.]+)%\); largest distance ([\d.]+) px; ids the reference does not have: (\d+)", sys.argv[1])
found, pfound, close, pclose, worst, extra = m.groups()
sys.exit(0 if int(found) >= 1400 and float(pclose) >= 96 and float(worst) <= 0.3 and int(extra) == 0 else 1)
PY
  then ok ic-10x10-observations "$r"; else no ic-10x10-observations "$r"; fi
  # and they fit the known grid better than the reference's: the rms of a
  # target-based calibration on them below 0.97 times that on the reference's
  # (0.946 with the centres refined over 9 grey levels, 1.008 with the
  # detector's one-level ellipse centres)
  if r=$($py "$here/grid_fit.py" "$ic/session.acal" "$tmp/ic.acal" 10x10 25.4 0.97); then ok ic-10x10-centres-fit-grid "$r"
  else no ic-10x10-centres-fit-grid "$r"; fi
  # a flat board: the closed-form start does not apply (coplanar
  # translations), the start from rotated stations calibrates it by itself
  if "$bin/acal-calibrate" "$tmp/ic.acal" >"$tmp/out" 2>"$tmp/err" && grep -q "start from rotated stations" "$tmp/out"; then
    ok ic-10x10-calibrates-rotated "$(grep -m1 ' fx ' "$tmp/out")"
  else no ic-10x10-calibrates-rotated "$(head -c 400 "$tmp/err")"; fi
  "$bin/acal-calibrate" "$tmp/ic.acal" --closed-form-start >"$tmp/out" 2>"$tmp/err"
  [ $? = 1 ] && grep -q "add at least 2 pure translations out of that plane" "$tmp/err" && ok ic-10x10-closed-form-motion-named || no ic-10x10-closed-form-motion-named "$(cat "$tmp/err")"
else
  no ic-10x10 "shared data not found at $ic"
fi

# ---- ic-charuco: eye-to-hand ChArUco ----
ch=$data/ic-charuco
if [ -f "$ch/cal_data.yaml" ]; then
  expect ic-charuco-collect 0 "16 of 16 images used" "$bin/acal-collect" --features charuco:5x7:DICT_6X6_250 --mount eye-to-hand \
    --poses "$ch" --pose-format ic-yaml --units m -o "$tmp/ch.acal"
  grep -q "^mount eye-to-hand" "$tmp/ch.acal" && ok ic-charuco-mount-line || no ic-charuco-mount-line "no 'mount eye-to-hand' line"
  r=$($py "$here/compare_sessions.py" "$ch/session.acal" "$tmp/ch.acal" 0.2)
  if $py - "$r" <<'PY'
import re, sys
m = re.search(r"same id found (\d+) \(([\d.]+)%\); of those within 0.2 px: (\d+) \(([\d.]+)%\)", sys.argv[1])
sys.exit(0 if float(m.group(2)) >= 95 and float(m.group(4)) >= 99 else 1)
PY
  then ok ic-charuco-corners "$r"; else no ic-charuco-corners "$r"; fi
else
  no ic-charuco "shared data not found at $ch"
fi

# ---- rendered recordings against the truth ----
copts= # more acal-collect options for scene
scene() { # name kind spec scene-options... (collect's --features is spec)
  name=$1 kind=$2 spec=$3; shift 3
  $py "$here/collect_scene.py" "$tmp/$name" "$kind" "$@" || { no "$name" "collect_scene.py failed"; return 1; }
  "$bin/acal-collect" --features "$spec" $copts --poses "$tmp/$name/poses.txt" --pose-format matrix --units m \
    -o "$tmp/$name.acal" "$tmp/$name"/[0-9][0-9].* 2>"$tmp/$name.err" || { no "$name" "acal-collect exit $?: $(head -c 300 "$tmp/$name.err")"; return 1; }
}
truth() { # name options...
  name=$1; shift
  if r=$($py "$here/collect_truth.py" "$tmp/$name/truth.txt" "$tmp/$name.acal" "$@"); then ok "$name" "$r"; else no "$name" "$r"; fi
}
scene chessboard-9x6 chessboard:9x6 chessboard:9x6 --stations 8 --spin 360 --seed 5 && truth chessboard-9x6
# 8x6 looks the same turned by 180 degrees, 6x6 by 90: labelled by the robot's rotations
scene chessboard-8x6-symmetric chessboard:8x6 chessboard:8x6 --stations 8 --spin 360 --seed 3 && truth chessboard-8x6-symmetric --board 8x6
scene chessboard-6x6-square chessboard:6x6 chessboard:6x6 --stations 8 --spin 360 --seed 6 && truth chessboard-6x6-square --board 6x6
# the size of real recordings (1920x1200 BMP, a 24x17 board): the classic
# corners of the halved image refined at full resolution, 0.025 px rms from
# the truth (the sector-based detector's were 0.068 px off)
scene chessboard-24x17-1920 chessboard:24x17 chessboard:24x17 --image 1920x1200 --square 7 --format bmp --stations 4 --spin 90 --seed 5 &&
  truth chessboard-24x17-1920 --max-rms 0.04
# images detected by several threads: the same session and messages as by one
cb=$tmp/chessboard-9x6
for t in 1 3; do
  "$bin/acal-collect" --threads $t --features chessboard:9x6 --poses "$cb/poses.txt" --pose-format matrix --units m -o "$tmp/threads-$t.acal" \
    "$cb"/0*.png 2>"$tmp/threads-$t.err"
done
cmp -s "$tmp/threads-1.acal" "$tmp/threads-3.acal" && cmp -s "$tmp/threads-1.err" "$tmp/threads-3.err" && cmp -s "$tmp/threads-1.acal" "$tmp/chessboard-9x6.acal" &&
  ok threads-same-output || no threads-same-output "--threads 1 and 3 differ: $(diff "$tmp/threads-1.err" "$tmp/threads-3.err" | head -c 300)"

# ---- the board as a target: --square-mm, --spacing-mm ----
# tpoint_check SESSION BOARD.txt: every point id of the obs lines has one
# tpoint, at the renderer's board position less that of point 0
tpoint_check() {
  $py - "$@" <<'PY'
import sys
obs, tp, tg = set(), {}, []
for l in open(sys.argv[1]):
    f = l.split()
    if f and f[0] == "obs": obs.add(int(f[2]))
    if f and f[0] == "tpoint": tp[int(f[2])] = tuple(map(float, f[3:6]))
    if f and f[0] == "target": tg.append(f[1:])
board = {int(l.split()[0]): tuple(map(float, l.split()[1:])) for l in open(sys.argv[2])}
x0, y0 = board[0]
bad = [i for i in obs if i not in tp or max(abs(tp[i][0] - (board[i][0] - x0)), abs(tp[i][1] - (board[i][1] - y0)), abs(tp[i][2])) > 1e-6]
print("target lines %s, %d tpoints for %d observed ids, %d off the board; tpoint 53: %s" % (tg, len(tp), len(obs), len(bad), tp.get(53)))
sys.exit(0 if tg == [["0", "chessboard"]] and len(tp) == len(obs) and not bad else 1)
PY
}
c9() { "$bin/acal-collect" --features chessboard:9x6 --poses "$cb/poses.txt" --pose-format matrix --units m "$@" "$cb"/0*.png; }
if c9 --square-mm 20 -o "$tmp/target.acal" 2>"$tmp/err"; then
  if r=$(tpoint_check "$tmp/target.acal" "$cb/board.txt"); then ok target-chessboard-tpoints "$r"; else no target-chessboard-tpoints "$r"; fi
  # the rest of the session is today's, and without the option nothing is added
  grep -v '^target \|^tpoint ' "$tmp/target.acal" | cmp -s - "$tmp/chessboard-9x6.acal" && ! grep -q '^target \|^tpoint ' "$tmp/chessboard-9x6.acal" &&
    ok target-only-with-option || no target-only-with-option "the sessions with and without --square-mm differ elsewhere"
  if "$bin/acal-calibrate" "$tmp/target.acal" >"$tmp/out" 2>"$tmp/err" && grep -q "target 0 'chessboard' (54 points)" "$tmp/out"; then
    ok target-chessboard-calibrates "$(grep -m1 'rms' "$tmp/out")"
  else no target-chessboard-calibrates "$(head -c 400 "$tmp/err")"; fi
else no target-chessboard "acal-collect --square-mm 20 failed: $(head -c 300 "$tmp/err")"; fi
if [ -f "$ch/cal_data.yaml" ]; then
  "$bin/acal-collect" --features charuco:5x7:DICT_6X6_250 --mount eye-to-hand --poses "$ch" --pose-format ic-yaml --units m --square-mm 36.195 \
    -o "$tmp/ch-target.acal" 2>"$tmp/err"
  # corner 23 of the 4 x 6 inner corners: row 5, column 3
  if grep -q "^target 0 charuco$" "$tmp/ch-target.acal" && grep -q "^tpoint 0 23 108.585 180.975 0$" "$tmp/ch-target.acal" &&
     "$bin/acal-calibrate" "$tmp/ch-target.acal" >"$tmp/out" 2>"$tmp/err" && grep -q "target 0 'charuco'" "$tmp/out"; then
    ok target-charuco "$(grep -m1 'rms' "$tmp/out")"
  else no target-charuco "$(grep -m2 '^t' "$tmp/ch-target.acal") $(head -c 300 "$tmp/err")"; fi
fi
if [ -f "$ic/cal_data.yaml" ]; then
  "$bin/acal-collect" --features circlegrid:10x10 --poses "$ic/cal_data.yaml" --pose-format ic-yaml --units m --spacing-mm 25.4 \
    -o "$tmp/ic-target.acal" 2>"$tmp/err"
  # the big dot, id 90, at the bottom left: row 9, column 0
  if grep -q "^target 0 circles$" "$tmp/ic-target.acal" && grep -q "^tpoint 0 90 0 228.6 0$" "$tmp/ic-target.acal" &&
     grep -q "^tpoint 0 9 228.6 0 0$" "$tmp/ic-target.acal" &&
     "$bin/acal-calibrate" "$tmp/ic-target.acal" >"$tmp/out" 2>"$tmp/err" && grep -q "target 0 'circles'" "$tmp/out"; then
    ok target-circles "$(grep -m1 'rms' "$tmp/out")"
  else no target-circles "$(grep -m2 '^t' "$tmp/ic-target.acal") $(head -c 300 "$tmp/err")"; fi
fi
for v in 0 -3; do expect "target-bad-square-$v" 2 "square-mm expects a positive number of millimetres, not '$v'" c9 --square-mm $v; done
expect target-bad-square-nan 2 "square-mm expects a number, got 'nan'" c9 --square-mm nan
expect target-spacing-not-chessboard 2 "spacing-mm is for --features circlegrid:COLSxROWS" c9 --spacing-mm 20
expect target-square-not-dots 2 "square-mm is for --features chessboard:COLSxROWS, charuco:COLSxROWS:DICT" c9 --features dots --square-mm 20
copts=--tag-centres
scene apriltag apriltag apriltag:tag36h11 --stations 6 --spin 360 && truth apriltag
copts=
# without --tag-centres: the corners alone (k = 0..3)
scene apriltag-corners apriltag apriltag:tag36h11 --stations 6 --spin 360 && truth apriltag-corners --min-found 0.8 &&
  if awk '$1 == "obs" && $3 % 5 == 4 {bad = 1} END {exit bad}' "$tmp/apriltag-corners.acal"; then ok apriltag-no-centres
  else no apriltag-no-centres "a centre (id 5t+4) without --tag-centres"; fi
scene dots-close dots dots --stations 8 --step 6 && truth dots-close --ids-from-first
# far-apart images of unlabelled dots: refused, not guessed
scene dots-far dots dots --stations 5 --seed 1
if grep -q "too far from the previous image to tell which dot is which, not guessed" "$tmp/dots-far.err" &&
   r=$($py "$here/collect_truth.py" "$tmp/dots-far/truth.txt" "$tmp/dots-far.acal" --ids-from-first --min-found 0); then
  ok dots-far-refused "$r"
else no dots-far-refused "$(head -c 300 "$tmp/dots-far.err") $r"; fi

# unlabelled dots in the simulated cell (acal-render), ids from an earlier
# calibration (--init: points_base projected with each image's pose): the
# simulated truth's ids; discs whose images merge, a wide gate and another
# cell's calibration are refused by name
di=$tmp/dots-init
mkdir -p "$di/frames"
if "$bin/acal-render" --out-dir "$di/frames" --seed 1 --points 30 --distortion M2 --session "$di/exact.acal" --poses "$di/poses.txt" \
     2>"$tmp/err" && "$bin/acal-calibrate" "$di/exact.acal" -o "$di/init.json" >/dev/null 2>>"$tmp/err"; then
  dc() { "$bin/acal-collect" --features dots --poses "$di/poses.txt" --pose-format xyz-qwxyz --units mm "$@"; }
  expect dots-init-collect 0 "49 of 49 images used" dc --init "$di/init.json" -o "$di/frames.acal" "$di"/frames/station_*.pgm
  grep -q "point [0-9]* not matched: its one dot within the .* px gate (.* px) is also within the gate of point [0-9]*'s prediction (.* px): two predictions share one dot" "$tmp/err" &&
    ok dots-init-shared-dot-named "$(grep -m1 'share one dot' "$tmp/err")" || no dots-init-shared-dot-named "no message for the merged discs"
  # every dot found has its true id (min-found: discs whose images overlap are not blobs)
  if r=$($py "$here/collect_truth.py" "$di/frames/centres.txt" "$di/frames.acal" --min-found 0.6); then ok dots-init-ids "$r"
  else no dots-init-ids "$r"; fi
  # eye-to-hand: dots on the flange, the camera fixed; discs whose images
  # merge into one blob that passes as a disc are refused by name
  mkdir -p "$di/e2h"
  "$bin/acal-render" --out-dir "$di/e2h" --mount eye-to-hand --seed 4 --points 30 --session "$di/e2h.acal" --poses "$di/e2h.txt" >/dev/null 2>&1
  "$bin/acal-calibrate" "$di/e2h.acal" -o "$di/e2h.json" >/dev/null 2>&1
  expect dots-init-eye-to-hand 0 "merged into one blob" "$bin/acal-collect" --features dots --mount eye-to-hand --init "$di/e2h.json" \
    --poses "$di/e2h.txt" --pose-format xyz-qwxyz --units mm -o "$di/e2h-frames.acal" "$di"/e2h/station_*.pgm
  if r=$($py "$here/collect_truth.py" "$di/e2h/centres.txt" "$di/e2h-frames.acal" --min-found 0.15); then ok dots-init-eye-to-hand-ids "$r"
  else no dots-init-eye-to-hand-ids "$r"; fi
  mkdir -p "$di/other"
  "$bin/acal-render" --out-dir "$di/other" --seed 2 --points 30 --distortion M2 --session "$di/other.acal" >/dev/null 2>&1
  "$bin/acal-calibrate" "$di/other.acal" -o "$di/other.json" >/dev/null 2>&1
  expect dots-init-wrong-refused 1 "the prediction of --init does not fit this image" dc --init "$di/other.json" -o "$di/w.acal" "$di"/frames/station_*.pgm
  expect dots-init-wide-gate-refused 1 "station_000.pgm: point 0 not matched: [0-9] dots within the 60.0 px gate of its prediction (at [0-9.]*, [0-9.]*" \
    dc --init "$di/init.json" --gate 60 -o "$di/w.acal" "$di"/frames/station_*.pgm
  grep -q "dots closer together than the 60.0 px gate" "$tmp/err" && ok dots-init-wide-gate-station || no dots-init-wide-gate-station "$(tail -2 "$tmp/err")"
  expect dots-track-wide-gate 2 "station_000.pgm: --gate 30.0 px is more than half the .* px between dots [0-9]* and [0-9]*" \
    dc --gate 30 -o "$di/w.acal" "$di"/frames/station_*.pgm
  echo '{"camera": {"fx": 500,' > "$tmp/broken.json"
  expect dots-init-malformed 2 "init .*broken.json: not a usable calibration result" dc --init "$tmp/broken.json" "$di"/frames/station_*.pgm
  $py -c "import json; r = json.load(open('$di/init.json')); del r['points_base']; json.dump(r, open('$tmp/nobase.json', 'w'))"
  expect dots-init-no-points-base 2 'no "points_base"' dc --init "$tmp/nobase.json" "$di"/frames/station_*.pgm
  expect dots-init-mount-mismatch 2 "is an eye-in-hand result, but --mount is eye-to-hand" dc --init "$di/init.json" --mount eye-to-hand "$di"/frames/station_*.pgm
  expect init-needs-dots 2 "init is for --features dots" "$bin/acal-collect" --features chessboard:9x6 --init "$di/init.json" \
    --poses "$di/poses.txt" --pose-format xyz-qwxyz --units mm "$di"/frames/station_*.pgm
else
  no dots-init "acal-render or acal-calibrate failed: $(head -c 300 "$tmp/err")"
fi

# AprilTags scattered in the simulated cell (acal-render --apriltag), through the
# frames and acal-collect, calibrate as accurately as exact projections with
# 0.1 px noise (the ratio of the errors against the truth at most 1.2 for every
# camera, hand-eye and point coordinate); the corners only, in both (the
# centres, by the corners' homography, are no points of their own)
fail=0
mkdir -p "$tmp/tags"
for s in $(seq 1 "${TAG_SEEDS:-3}"); do
  mkdir -p "$tmp/tags$s"
  "$bin/acal-render" --out-dir "$tmp/tags$s" --apriltag tag36h11 --seed "$s" --distortion M2 --robot-noise-t 0 --robot-noise-r 0 \
    --truth "$tmp/tags/truth-$s.json" --session "$tmp/tags-all-$s.acal" --poses "$tmp/tags-poses-$s.txt" 2>"$tmp/err" ||
    { no apriltag-render "$(cat "$tmp/err")"; fail=1; break; }
  awk '$1 == "obs" && $3 % 5 == 4 {next} {print}' "$tmp/tags-all-$s.acal" > "$tmp/tags-exact-$s.acal"
  "$bin/acal-collect" --features apriltag:tag36h11 --poses "$tmp/tags-poses-$s.txt" --pose-format xyz-qwxyz --units mm \
    -o "$tmp/tags-frames-$s.acal" "$tmp/tags$s"/station_*.pgm 2>"$tmp/err" || { no apriltag-collect "$(tail -3 "$tmp/err")"; fail=1; break; }
  for kind in frames exact; do
    "$bin/acal-calibrate" --model full "$tmp/tags-$kind-$s.acal" -o "$tmp/tags/$kind-$s.json" >/dev/null 2>"$tmp/err" ||
      { no apriltag-calibrate "seed $s $kind: $(cat "$tmp/err")"; fail=1; }
  done
done
if [ $fail = 0 ]; then
  if r=$($py "$here/tag_ratio.py" "$tmp/tags" "${TAG_SEEDS:-3}" 1.2); then ok apriltag-cell-within-1.2x "$r"; else no apriltag-cell-within-1.2x "$r"; fi
fi

# ---- bad input: its own message each; exit 2, or a skipped station ----
c() { "$bin/acal-collect" --features chessboard:9x6 --pose-format matrix --units m "$@"; }
echo "not an image" > "$tmp/broken.png"
expect bad-unreadable-image 2 "broken.png: unreadable: not an image" c --poses "$cb/poses.txt" "$cb"/0[0-6].png "$tmp/broken.png"
$py -c "import cv2; cv2.imwrite('$tmp/small.png', cv2.resize(cv2.imread('$cb/07.png', 0), (640, 480)))"
expect bad-image-size 2 "small.png: 640x480, but the first image is 800x600" c --poses "$cb/poses.txt" "$cb"/0[0-6].png "$tmp/small.png"
expect bad-pose-count 2 "7 images but 8 poses" c --poses "$cb/poses.txt" "$cb"/0[0-6].png
sed '3s/^[^ ]*/nan/' "$cb/poses.txt" > "$tmp/nan.txt"
expect bad-pose-nan 2 "nan.txt:3: field 1 'nan' is not a finite number" c --poses "$tmp/nan.txt" "$cb"/0*.png
awk 'NR == 2 {print "0.1 0.2 0.3 1.0 0 0 0"; next} {print "0.1 0.2 0.3 1 0 0 0"}' "$cb/poses.txt" > "$tmp/q.txt"
sed -i '4s/.*/0.1 0.2 0.3 0.9 0.1 0 0.3/' "$tmp/q.txt"
expect bad-pose-quaternion 2 "q.txt:4: quaternion (qw qx qy qz) has norm" \
  "$bin/acal-collect" --features chessboard:9x6 --poses "$tmp/q.txt" --pose-format xyz-qwxyz --units m "$cb"/0*.png
expect bad-no-units 2 "units m or --units mm is required" "$bin/acal-collect" --features chessboard:9x6 --poses "$cb/poses.txt" --pose-format matrix "$cb"/0*.png
expect bad-features 2 "expected chessboard:COLSxROWS" c --features board:9 --poses "$cb/poses.txt" "$cb"/0*.png
expect bad-features-listed 2 "expected chessboard:COLSxROWS, charuco:COLSxROWS:DICT, apriltag:FAMILY, circlegrid:COLSxROWS or dots (COLS" \
  c --features dots:9 --poses "$cb/poses.txt" "$cb"/0*.png
expect bad-option 2 "unknown option '--bogus'" c --bogus --poses "$cb/poses.txt" "$cb"/0*.png
expect bad-option-value 2 "poses needs a value" c --poses
expect bad-mount 2 "mount expects eye-in-hand or eye-to-hand, not 'hand'" c --mount hand --poses "$cb/poses.txt" "$cb"/0*.png
expect bad-tag-centres 2 "tag-centres is for --features apriltag" c --tag-centres --poses "$cb/poses.txt" "$cb"/0*.png
expect bad-gate 2 "gate expects a positive number of pixels, not '-1'" c --features dots --gate -1 --poses "$cb/poses.txt" "$cb"/0*.png
"$bin/acal-collect" --help | grep -q "^  --gate PX " && ok help-from-table || no help-from-table "no '--gate PX' line in --help"
expect board-in-no-image 1 "were found in none of the 8 images" "$bin/acal-collect" --features chessboard:9x6 \
  --poses "$tmp/dots-close/poses.txt" --pose-format matrix --units m "$tmp/dots-close"/0*.png
cp "$cb"/0*.png "$tmp/"
$py -c "import numpy as np, cv2; cv2.imwrite('$tmp/05.png', np.full((600, 800), 200, np.uint8))"
expect board-missing-skipped 0 "05.png: dropped: no 9x6 chessboard" c --poses "$cb/poses.txt" -o "$tmp/skip.acal" "$tmp"/0*.png
if grep -q "7 of 8 images used" "$tmp/err" && ! grep -q "05.png" "$tmp/skip.acal" && grep -q "^# station 5: .*06.png" "$tmp/skip.acal"
then ok board-missing-station-left-out; else no board-missing-station-left-out "$(cat "$tmp/err")"; fi
# more images with features than a session holds: refused before writing, the limit and
# its -D flag named (a tiny board: ACAL_MAX_STATIONS + 1 of them take about 4 s)
$py -c "
import numpy as np, cv2
im = np.full((120, 160), 255, np.uint8)
for r in range(5):
  for c in range(6):
    if (r + c) % 2 == 0: im[15 + 16 * r:31 + 16 * r, 20 + 16 * c:36 + 16 * c] = 0
cv2.imwrite('$tmp/tiny.png', im)"
nmax=$("$bin/acal-collect" --help | sed -n 's/^This build.s limits: ACAL_MAX_STATIONS=\([0-9]*\),.*/\1/p')
n=$((nmax + 1))
for k in $(seq $n); do echo "1 0 0 0.$k 0 1 0 0 0 0 1 0.5 0 0 0 1"; done > "$tmp/tiny.txt"
expect too-many-stations 2 "$n images with features, more stations than this build's ACAL_MAX_STATIONS ($nmax).*-DACAL_MAX_STATIONS=$n" \
  "$bin/acal-collect" --features chessboard:5x4 --pose-format matrix --units m --poses "$tmp/tiny.txt" -o "$tmp/tiny.acal" \
  $(for k in $(seq $n); do echo "$tmp/tiny.png"; done)
[ -e "$tmp/tiny.acal" ] && no too-many-stations-not-written "$tmp/tiny.acal written" || ok too-many-stations-not-written
# 16-bit and colour images are read as grey
$py -c "
import cv2, numpy as np
g = cv2.imread('$cb/00.png', 0)
cv2.imwrite('$tmp/c16.tif', g.astype(np.uint16) * 64)
cv2.imwrite('$tmp/colour.jpg', cv2.merge([g, g, g]), [cv2.IMWRITE_JPEG_QUALITY, 98])
cv2.imwrite('$tmp/grey.bmp', g)"
head -3 "$cb/poses.txt" > "$tmp/p3.txt"
expect formats-16bit-colour 0 "3 of 3 images used" c --poses "$tmp/p3.txt" "$tmp/c16.tif" "$tmp/colour.jpg" "$tmp/grey.bmp"

# ---- the mistakes users make, in acal-calibrate's words ----
rw=$data/rwhe-kuka1/session-30pts.acal
if [ -f "$rw" ]; then
  awk '$1 == "pose" {print $1, $2, $3, $4, $5, $7, $8, $9, $6; next} {print}' "$rw" > "$tmp/xyzw.acal"
  expect mistake-quaternion-order 1 "Likely causes: the pose convention.*quaternion order" "$bin/acal-calibrate" "$tmp/xyzw.acal"
  awk '$1 == "pose" {printf "%s %s %.9f %.9f %.9f %s %s %s %s\n", $1, $2, $3 / 1000, $4 / 1000, $5 / 1000, $6, $7, $8, $9; next} {print}' "$rw" > "$tmp/metres.acal"
  expect mistake-metres-warned 1 "moves only 1.41 mm over all 30 stations: were the poses given in metres" "$bin/acal-calibrate" "$tmp/metres.acal"
  grep -q "poses in metres read as millimetres" "$tmp/err" && ok mistake-metres-fails || no mistake-metres-fails "$(cat "$tmp/err")"
  awk '$1 == "obs" && $3 == 7 && $2 > 0 {next} {print}' "$rw" > "$tmp/once.acal"
  expect mistake-point-seen-once 0 "point 7 dropped: seen at 1 station, --min-views is 2" "$bin/acal-calibrate" "$tmp/once.acal" -o "$tmp/once.json"
  $py -c "import json; p = json.load(open('$tmp/once.json'))['points']; assert len(p) == 30 and p[7] is None and p[6] and p[8]" &&
    ok mistake-point-seen-once-json "point 7 null, the others calibrated" || no mistake-point-seen-once-json "points of $tmp/once.json"
  awk '($1 != "pose" && $1 != "obs") || $2 <= 2' "$rw" > "$tmp/few.acal"
  expect mistake-few-translations 1 "found 2 pure translations of station 0.*needs at least 5.*add 3 stations that move the flange without turning" \
    "$bin/acal-calibrate" "$tmp/few.acal"
else
  no mistakes "shared data not found at $rw"
fi
