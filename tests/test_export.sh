#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-export: OpenCV itself (python3-opencv) undistorts with the exported
# coefficients to activecal's compensation over the whole image: within 2e-3 px
# on radial (M1) data (achieved 4.5e-5 px double, 7.9e-5 px float); on the
# real KUKA calibration (1928x1208, tangential terms) the five OpenCV
# coefficients reach only about 0.23 px at the corner,
# so that case is held to 0.3 px, and OpenCV's 12-coefficient model
# (--thin-prism) to 0.1 px (achieved 0.085 px in both builds: the fit keeps
# the rational denominator near 1; unpenalised it found, from the float
# build's calibration, an equivalent fit with a near-pole beyond the corner
# that undistorted to 0.124 px).  ROS and OpenCV files parse.  For both mounts
# (simulated eye-in-hand, the real eye-to-hand ic-charuco) every transform
# export (OpenCV FileStorage, easy_handeye YAML through python3-yaml, the tf2
# line, the URDF joint through an XML parser, JSON) equals the result JSON's
# transform, names the mount's frames and carries the sigmas and covariance.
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
  # the thin-prism fit holds for the default (measured-pixel) calibration and
  # the paper's compensated one alike
  "$bin/acal-calibrate" "$data/rwhe-kuka1/session.acal" --residual compensated -o "$tmp/kuka-c.json" >/dev/null 2>&1
  check kuka-thin-prism "$tmp/kuka.json" 0.1 --thin-prism
  check kuka-thin-prism-compensated "$tmp/kuka-c.json" 0.1 --thin-prism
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
# transforms: every format against the result JSON (name, result.json, parent frame, extra options)
transforms() {
  for fmt in opencv ros-handeye tf urdf json; do
    if ! "$bin/acal-export" "$2" --format $fmt $4 -o "$tmp/t.$fmt" 2>"$tmp/err"; then echo "FAIL export/$1-$fmt: $(cat "$tmp/err")"; return; fi
  done
  if out=$("$py" - "$2" "$tmp/t" "$3" 2>&1 <<'PY'
import json, sys, re, yaml, numpy as np, cv2
import xml.etree.ElementTree as ET
res = json.load(open(sys.argv[1])); pre = sys.argv[2]; parent = sys.argv[3]
to_hand = res.get("mount") == "eye-to-hand"
tr = res["camera_base" if to_hand else "hand_eye"]
R0 = np.array(tr["R"], float); t0 = np.array(tr["t"], float)
sg = res["sigma"]; C0 = np.array(res["transform_covariance"], float)
def quatR(x, y, z, w):
    return np.array([[1-2*(y*y+z*z), 2*(x*y-z*w), 2*(x*z+y*w)], [2*(x*y+z*w), 1-2*(x*x+z*z), 2*(y*z-x*w)],
                     [2*(x*z-y*w), 2*(y*z+x*w), 1-2*(x*x+y*y)]])
def same(name, R, t_mm):
    dr, dt = np.abs(R - R0).max(), np.abs(t_mm - t0).max()
    assert dr < 1e-6 and dt < 1e-4, "%s: transform differs from the JSON's by %.3g (R), %.3g mm (t)" % (name, dr, dt)
# OpenCV: calibrateHandEye's names for the mount, mm
fs = cv2.FileStorage(pre + ".opencv", cv2.FILE_STORAGE_READ)
to = "base" if to_hand else "gripper"
same("opencv", fs.getNode("R_cam2" + to).mat(), fs.getNode("t_cam2" + to).mat().ravel())
T = fs.getNode("T_cam2" + to).mat(); same("opencv T", T[:3, :3], T[:3, 3])
assert np.allclose(fs.getNode("t_cam2%s_sigma" % to).mat().ravel(), sg["t"], rtol=1e-6), "opencv t sigma"
assert np.allclose(fs.getNode("rpy_cam2%s_sigma" % to).mat().ravel(), np.radians(sg["rpy_deg"]), rtol=1e-6), "opencv rpy sigma"
Ks = fs.getNode("camera_matrix_sigma").mat(); assert abs(Ks[0, 0] - sg["fx"]) < 1e-6 * sg["fx"], "opencv fx sigma"
assert np.allclose(fs.getNode("T_cam2%s_covariance" % to).mat(), C0, rtol=1e-6, atol=1e-15), "opencv covariance"
# easy_handeye YAML: metres, quaternion x y z w, frames
y = yaml.safe_load(open(pre + ".ros-handeye"))
assert y["eye_on_hand"] == (not to_hand) and y["parent_frame"] == parent and y["child_frame"] == y["tracking_base_frame"], "ros frames %s" % y
q = y["transformation"]
same("ros-handeye", quatR(q["qx"], q["qy"], q["qz"], q["qw"]), 1000 * np.array([q["x"], q["y"], q["z"]]))
C = np.array(y["covariance"], float).reshape(6, 6)
assert np.allclose(np.sqrt(np.diag(C)[:3]) * 1000, sg["t"], rtol=1e-4), "ros covariance t"
assert np.allclose(C, C.T, rtol=1e-4, atol=1e-18) and np.linalg.eigvalsh(C).min() > -1e-15, "ros covariance not symmetric PSD"
assert np.isclose(np.trace(C[3:, 3:]), np.trace(C0[3:, 3:]), rtol=1e-4), "ros rotation covariance trace"
# tf2 line
line = [l for l in open(pre + ".tf") if l.startswith("ros2 run tf2_ros static_transform_publisher")][0].split()
a = {line[k][2:]: line[k + 1] for k in range(len(line) - 1) if line[k].startswith("--")}
assert a["frame-id"] == parent and a["child-frame-id"] == y["child_frame"], "tf frames"
same("tf", quatR(*(float(a[k]) for k in ("qx", "qy", "qz", "qw"))), 1000 * np.array([float(a[k]) for k in "xyz"]))
# URDF: fixed joint, origin rpy = Rz(y) Ry(p) Rx(r)
j = ET.parse(pre + ".urdf").getroot()
assert j.tag == "joint" and j.get("type") == "fixed" and j.find("parent").get("link") == parent, "urdf joint"
o = j.find("origin"); r, p, w = map(float, o.get("rpy").split())
Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
Rz = np.array([[np.cos(w), -np.sin(w), 0], [np.sin(w), np.cos(w), 0], [0, 0, 1]])
same("urdf", Rz @ Ry @ Rx, 1000 * np.array(list(map(float, o.get("xyz").split()))))
# JSON export
x = json.load(open(pre + ".json"))
m = np.array(x["camera_base" if to_hand else "hand_eye"]["matrix_mm"]); same("json", m[:3, :3], m[:3, 3])
assert x["parent_frame"] == parent, "json frames"
print("|dt| %.3g mm" % np.linalg.norm(t0))
PY
); then echo "PASS export/$1-transforms: OpenCV, easy_handeye YAML, tf2, URDF and JSON equal the result's (parent $3, $out)"
  else echo "FAIL export/$1-transforms: $(echo "$out" | tail -1)"; fi
}
"$bin/acal-calibrate" "$tmp/m1.acal" --model radial -o "$tmp/m1s.json" >/dev/null 2>&1
transforms eye-in-hand "$tmp/m1s.json" tool0
transforms eye-in-hand-frames "$tmp/m1s.json" my_flange "--ee-frame my_flange --camera-frame cam_opt"
if [ -f "$data/ic-charuco/session.acal" ]; then
  if "$bin/acal-calibrate" "$data/ic-charuco/session.acal" -o "$tmp/ic.json" >/dev/null 2>"$tmp/err"; then
    transforms eye-to-hand-ic-charuco "$tmp/ic.json" base_link
    transforms eye-to-hand-frames "$tmp/ic.json" world "--base-frame world"
  else echo "FAIL export/eye-to-hand-ic-charuco: acal-calibrate failed: $(tail -1 "$tmp/err")"; fi
else echo "FAIL export/eye-to-hand-ic-charuco: shared data not found at $data/ic-charuco"; fi
if "$bin/acal-export" "$tmp/m1.json" --format tf --camera-frame 'bad name' 2>/dev/null; then echo "FAIL export/bad-frame-name: accepted"
else echo "PASS export/bad-frame-name"; fi
if "$bin/acal-export" "$tmp/m1.json" --format bogus 2>/dev/null; then echo "FAIL export/bad-format"; else echo "PASS export/bad-format"; fi
