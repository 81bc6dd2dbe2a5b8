#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# OpenCV's lens (--lens opencv): the real KUKA session calibrates in OpenCV's
# model (k1 k2 p1 p2 k3); its result JSON carries camera.lens and sigma.lens
# and reads back (acal-compare of the file with itself); acal-export's OpenCV
# file then reproduces activecal's own projection of its points through
# cv2.projectPoints within 1e-6 px (double; float 2e-3 px, its rounding at
# 2000 px).  The paper's lens stays the default: no lens object, no k2.
bin=${1:-build/bin}
data=${ACAL_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
s=$data/rwhe-kuka1/session.acal
if ! "$py" -c 'import cv2, numpy' 2>/dev/null; then echo "FAIL lens/opencv: $py with cv2 not found (Debian: python3-opencv; make deps)"; exit 1; fi
if [ ! -f "$s" ]; then echo "FAIL lens/data: $s not found (set ACAL_DATA)"; exit 1; fi
case "$bin" in *float*) tol=2e-3 ;; *) tol=1e-6 ;; esac

"$bin/acal-calibrate" "$s" --model k1 >/dev/null 2>"$tmp/err"; rc=$?
if [ $rc = 2 ] && grep -q "needs --lens opencv" "$tmp/err"; then echo "PASS lens/model-needs-lens"; else echo "FAIL lens/model-needs-lens: exit $rc: $(cat "$tmp/err")"; fi
"$bin/acal-calibrate" "$s" --lens fisheye >/dev/null 2>"$tmp/err"; rc=$?
if [ $rc = 2 ] && grep -q -- "--lens expects paper or opencv" "$tmp/err"; then echo "PASS lens/bad-lens"; else echo "FAIL lens/bad-lens: exit $rc: $(cat "$tmp/err")"; fi

if ! "$bin/acal-calibrate" "$s" --lens opencv --model full -o "$tmp/cv.json" >"$tmp/out" 2>"$tmp/err"; then
  echo "FAIL lens/calibrate: $(tail -3 "$tmp/err")"; exit 1
fi
if grep -q "model opencv" "$tmp/out" && grep -q "^  k3 .* 1$" "$tmp/out"; then echo "PASS lens/calibrate-table"; else echo "FAIL lens/calibrate-table: $(head -20 "$tmp/out")"; fi
"$bin/acal-calibrate" "$s" -o "$tmp/paper.json" >/dev/null 2>&1
out=$("$py" - "$tmp/cv.json" "$tmp/paper.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); p = json.load(open(sys.argv[2]))
l = r["camera"]["lens"]; sl = r["sigma"]["lens"]
bad = []
if r["model"] != "opencv": bad.append("model %s" % r["model"])
if list(l) != ["model", "k1", "k2", "p1", "p2", "k3"] or l["model"] != "opencv": bad.append("lens keys %s" % list(l))
if list(sl) != ["k1", "k2", "p1", "p2", "k3"] or not all(sl[k] > 0 for k in sl): bad.append("sigma.lens %s" % sl)
if "k1" in r["camera"]: bad.append("paper k1 beside the lens")
# barrel distortion, as calibrateCamera finds (k1 -0.115 on the known board)
if not (-0.2 < l["k1"] < -0.05): bad.append("k1 %g" % l["k1"])
if "lens" in p["camera"] or "k2" in p["camera"] or "k2" in p["sigma"]: bad.append("the paper's result has OpenCV's keys")
print("ok" if not bad else "; ".join(bad))
PY
)
if [ "$out" = ok ]; then echo "PASS lens/json"; else echo "FAIL lens/json: $out"; fi
if "$bin/acal-compare" "$tmp/cv.json" "$tmp/cv.json" >"$tmp/cmp" 2>&1 && grep -q "k2" "$tmp/cmp"; then echo "PASS lens/json-reads-back"; else echo "FAIL lens/json-reads-back: $(tail -5 "$tmp/cmp")"; fi

if ! "$bin/acal-export" "$tmp/cv.json" --format opencv -o "$tmp/cv.yml" --project "$tmp/proj" 2>"$tmp/err"; then echo "FAIL lens/export: $(cat "$tmp/err")"; exit 1; fi
out=$("$py" - "$tmp/cv.yml" "$tmp/proj" "$tol" <<'PY'
import sys
import numpy as np, cv2
fs = cv2.FileStorage(sys.argv[1], cv2.FILE_STORAGE_READ)
K = fs.getNode("camera_matrix").mat(); d = fs.getNode("distortion_coefficients").mat()
g = np.loadtxt(sys.argv[2])
uv, _ = cv2.projectPoints(g[:, :3].reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, d)
err = np.hypot(*(uv.reshape(-1, 2) - g[:, 3:5]).T)
print("%d points, largest %.3g px" % (len(g), err.max()), "ok" if len(g) > 400 and err.max() <= float(sys.argv[3]) else "too large")
PY
)
case "$out" in *ok) echo "PASS lens/export-exact: cv2.projectPoints against activecal: $out";; *) echo "FAIL lens/export-exact: $out (tolerance $tol px)";; esac

# acal-sim's OpenCV lens, noise-free: --lens opencv recovers its coefficients
case "$bin" in *float*) ctol=2e-3 ;; *) ctol=1e-7 ;; esac
if ! "$bin/acal-sim" --points 20 --motions large --lens opencv --noise 0 --robot-noise-t 0 --robot-noise-r 0 --seed 3 \
     --truth "$tmp/simt.json" -o "$tmp/sim.acal" 2>"$tmp/err"; then echo "FAIL lens/sim: $(cat "$tmp/err")"; exit 1; fi
if ! "$bin/acal-calibrate" "$tmp/sim.acal" --lens opencv -o "$tmp/simr.json" >/dev/null 2>"$tmp/err"; then echo "FAIL lens/sim-calibrate: $(tail -3 "$tmp/err")"; exit 1; fi
out=$("$py" - "$tmp/simt.json" "$tmp/simr.json" "$ctol" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))["camera"]["lens"]; r = json.load(open(sys.argv[2]))["camera"]["lens"]
e = max(abs(r[k] - t[k]) for k in ("k1", "k2", "p1", "p2", "k3"))
print("largest coefficient error %.3g" % e, "ok" if t["k2"] != 0 and e <= float(sys.argv[3]) else "too large")
PY
)
case "$out" in *ok) echo "PASS lens/sim-recovered: $out";; *) echo "FAIL lens/sim-recovered: $out (tolerance $ctol)";; esac

# identification over OpenCV's nested models (--model auto with --lens opencv):
# simulated lenses of each model, 0.1 px image noise and no robot error (where
# the F-test holds), 20 points, three seeds each; at least 14 of 15 right
# (achieved 15 in both builds)
right=0; wrong=""
for case in "none 0,0,0,0,0" "opencv-k1 -0.1,0,0,0,0" "opencv-k1k2 -0.1,0.15,0,0,0" \
            "opencv-k1k2p1p2 -0.1,0.15,0.002,-0.002,0" "opencv -0.2,0.2,0.002,-0.002,-0.3"; do
  want=${case% *}; coeffs=${case#* }
  for seed in 1 2 3; do
    "$bin/acal-sim" --points 20 --motions large --opencv-coeffs "$coeffs" --noise 0.1 --robot-noise-t 0 --robot-noise-r 0 \
      --seed "$seed" -o "$tmp/id.acal" 2>/dev/null
    got=$("$bin/acal-calibrate" "$tmp/id.acal" --lens opencv --json 2>/dev/null | "$py" -c 'import json, sys; print(json.load(sys.stdin)["identification"]["chosen"])' 2>/dev/null)
    if [ "$got" = "$want" ]; then right=$((right + 1)); else wrong="$wrong $want(seed $seed)->${got:-failed}"; fi
  done
done
if [ "$right" -ge 14 ]; then echo "PASS lens/identify: $right of 15 identified${wrong:+; wrong:$wrong}"; else echo "FAIL lens/identify: $right of 15 identified; wrong:$wrong"; fi
