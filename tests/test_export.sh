#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-export: OpenCV itself (python3-opencv) undistorts with the exported
# coefficients to activecal's compensation over the whole image: within 2e-3 px
# on radial (M1) data (achieved 4.5e-5 px double, 7.9e-5 px float); on the
# real KUKA calibration (1928x1208, tangential terms) the five OpenCV
# coefficients reach only about 0.23 px at the corner,
# so that case is held to 0.3 px, and OpenCV's 12-coefficient model
# (--thin-prism) to 0.1 px.  ROS and OpenCV files parse.
bin=${1:-build/bin}
data=${ACAL_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
if ! "$py" -c 'import cv2, numpy' 2>/dev/null; then echo "FAIL export/opencv: $py with cv2 not found (Debian: python3-opencv; make deps)"; exit 1; fi
check() { # name result.json tolerance [acal-export options]
  if ! "$bin/acal-export" "$2" --format json $4 --grid "$tmp/grid" -o "$tmp/x.json" 2>"$tmp/err"; then echo "FAIL export/$1: $(cat "$tmp/err")"; return; fi
  out=$("$py" - "$tmp/x.json" "$tmp/grid" "$3" <<'PY'
import json, sys
import numpy as np, cv2
x = json.load(open(sys.argv[1]))["opencv"]
K = np.array(x["camera_matrix"], dtype=np.float64); d = np.array(x["dist_coeffs"], dtype=np.float64)
g = np.loadtxt(sys.argv[2])
pts = g[:, :2].reshape(-1, 1, 2)
crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-12)
und = (cv2.undistortPointsIter(pts, K, d, None, None, crit) if hasattr(cv2, "undistortPointsIter")
       else cv2.undistortPoints(pts, K, d)).reshape(-1, 2)
err = np.hypot((und[:, 0] - g[:, 2]) * K[0, 0], (und[:, 1] - g[:, 3]) * K[1, 1])
print("%.4f" % err.max(), "ok" if err.max() <= float(sys.argv[3]) else "too large")
PY
)
  case "$out" in *ok) echo "PASS export/$1-opencv-undistortPoints: largest difference $out px";; *) echo "FAIL export/$1-opencv-undistortPoints: $out (tolerance $3 px)";; esac
}
"$bin/acal-sim" --motions large --distortion M1 --points 20 --seed 4 -o "$tmp/m1.acal"
"$bin/acal-calibrate" "$tmp/m1.acal" --model radial -o "$tmp/m1.json" >/dev/null 2>&1
check m1 "$tmp/m1.json" 0.002
if [ -f "$data/rwhe-kuka1/session.acal" ]; then
  "$bin/acal-calibrate" "$data/rwhe-kuka1/session.acal" -o "$tmp/kuka.json" >/dev/null 2>&1
  check kuka "$tmp/kuka.json" 0.3
  check kuka-thin-prism "$tmp/kuka.json" 0.1 --thin-prism
else echo "FAIL export/kuka: shared data not found at $data"; fi
"$bin/acal-export" "$tmp/m1.json" --format ros -o "$tmp/ros.yaml" 2>/dev/null
if "$py" -c "import yaml,sys; d=yaml.safe_load(open('$tmp/ros.yaml')); assert d['distortion_model']=='plumb_bob' and len(d['camera_matrix']['data'])==9 and len(d['projection_matrix']['data'])==12" 2>/dev/null; then
  echo "PASS export/ros-camera-info-parses"; else echo "FAIL export/ros-camera-info-parses"; fi
"$bin/acal-export" "$tmp/m1.json" --format opencv -o "$tmp/cv.yml" 2>/dev/null
if "$py" -c "
import cv2, sys
fs = cv2.FileStorage('$tmp/cv.yml', cv2.FILE_STORAGE_READ)
K = fs.getNode('camera_matrix').mat(); D = fs.getNode('distortion_coefficients').mat(); H = fs.getNode('hand_eye_matrix').mat()
assert K.shape == (3, 3) and D.shape == (1, 5) and H.shape == (4, 4)
" 2>/dev/null; then echo "PASS export/opencv-filestorage-reads"; else echo "FAIL export/opencv-filestorage-reads"; fi
if "$bin/acal-export" "$tmp/m1.json" --format bogus 2>/dev/null; then echo "FAIL export/bad-format"; else echo "PASS export/bad-format"; fi
