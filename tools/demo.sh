#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make demo: simulate the paper's robot cell, self-calibrate, show the
# estimates beside the truth; then the real KUKA data if it is present.
set -e
bin=${1:-build/bin}
out=build/demo
data=${ACAL_DATA:-../shared/data}
mkdir -p "$out"
echo "== 1. The paper's simulated cell (Sec. IV-A): 2 points 16 mm apart, 180 mm away,"
echo "==    143 stations, radial lens distortion (M1), 0.5 px image noise, robot noise"
echo "$ $bin/acal-sim --points 2 --motions large --distortion M1 --seed 1 -o $out/session.acal --truth $out/truth.json"
"$bin/acal-sim" --points 2 --motions large --distortion M1 --seed 1 -o "$out/session.acal" --truth "$out/truth.json"
echo "$ $bin/acal-calibrate $out/session.acal --truth $out/truth.json -o $out/result.json   (model by F-test)"
"$bin/acal-calibrate" "$out/session.acal" --truth "$out/truth.json" -o "$out/result.json"
echo
echo "== 2. Twenty points, radial+tangential distortion (M2)"
"$bin/acal-sim" --points 20 --motions large --distortion M2 --seed 2 -o "$out/session20.acal" --truth "$out/truth20.json"
"$bin/acal-calibrate" "$out/session20.acal" --model full --truth "$out/truth20.json" | head -24
echo
echo "== 3. The whole active procedure: initial motions, calibration, model identification,"
echo "==    planned motions, final calibration (the library's state machine driving the cell)"
echo "$ $bin/acal-active --distortion M1 --seed 3"
"$bin/acal-active" --distortion M1 --seed 3
echo
echo "== 4. The same cell through camera frames: dark discs rendered with perspective, lens,"
echo "==    blur, vignetting and sensor noise; the tracker follows them along every motion"
mkdir -p "$out/frames"
echo "$ $bin/acal-sim --images $out/frames --distortion M1 -o $out/tracked.acal --truth $out/tracked-truth.json"
"$bin/acal-sim" --images "$out/frames" --distortion M1 -o "$out/tracked.acal" --truth "$out/tracked-truth.json"
echo "$ $bin/acal-track $out/frames/station_000.pgm"
"$bin/acal-track" "$out/frames/station_000.pgm"
echo "$ $bin/acal-calibrate $out/tracked.acal --truth $out/tracked-truth.json"
"$bin/acal-calibrate" "$out/tracked.acal" --truth "$out/tracked-truth.json" 2>/dev/null | head -12
echo "   (the initial motions keep the discs near the image centre, where the M1 lens barely"
echo "    distorts: the F-test may keep model none here; step 3's planned stations reach the corners)"
if [ -f "$data/rwhe-kuka1/session.acal" ]; then
  echo
  echo "== 5. Real data: a KUKA arm, 476 chessboard corners used as points of unknown position"
  echo "$ $bin/acal-calibrate $data/rwhe-kuka1/session.acal -o $out/kuka.json"
  "$bin/acal-calibrate" "$data/rwhe-kuka1/session.acal" -o "$out/kuka.json" | head -20
  echo "   (target-based OpenCV reference: fx 2067.4, fy 2068.2, t_cg (258.2 33.1 -103.2) mm from"
  echo "    calibrateHandEye, (250.7 34.9 -104.4) mm from a joint fit through the robot poses)"
  echo
  echo "   The same with sigmas clustered by station (robot pose errors are shared by all points"
  echo "   of a station; the two reference methods above differ by 7.5 mm in t_x), and the model"
  echo "   test that goes with them. The board-based fit in the data's README finds no tangential"
  echo "   distortion worth having (rms 0.1146 px radial, 0.1141 px radial+tangential): the F-test"
  echo "   above took robot pose errors for it."
  echo "$ $bin/acal-calibrate $data/rwhe-kuka1/session.acal --station-sigma"
  "$bin/acal-calibrate" "$data/rwhe-kuka1/session.acal" --station-sigma 2>/dev/null | grep -E '^  (model identification|fx|u0|t_x|t_y|t_z) '
fi
if [ -f "$data/ic-charuco/session.acal" ]; then
  echo
  echo "== 6. Real data: a static camera (eye-to-hand), a ChArUco board on the flange, every"
  echo "   station rotated (no pure translations: the start from rotated stations)"
  echo "$ $bin/acal-calibrate $data/ic-charuco/session.acal --station-sigma -o $out/charuco.json"
  "$bin/acal-calibrate" "$data/ic-charuco/session.acal" --station-sigma -o "$out/charuco.json" 2>/dev/null |
    grep -E '^  (start from|model identification|fx|fy|t_x|t_y|t_z|alpha|beta|gamma) |^camera -> base|^points'
  echo "   (target-based OpenCV reference: fx 1359.7 (the data set's own 1352.0), camera -> base"
  echo "    t = (-18.4, 1263.7, 290.0) mm, rpy (-67.83, 6.11, 179.77) deg; the board's corners are"
  echo "    36.195 mm apart, which activecal was not told)"
fi
echo
echo "Result files are in $out/ (result JSON as in docs/formats.md)."
