#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-opencv, OpenCV's target-based calibration in activecal's protocol, on
# the real sets with their targets' geometry (from each set's README) as
# target lines: the hand-eye transform of the READMEs' OpenCV references, the
# held-out rms of the cross-validation, the result read back; its bad inputs.
bin=${1:-build/bin}
data=${ACAL_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
t() { # name expected-status command...
  name=$1 want=$2; shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?
  if [ "$rc" = "$want" ]; then echo "PASS opencv/$name"; else echo "FAIL opencv/$name: exit $rc, want $want: $(head -c 300 "$tmp/err")"; fi
}
has() { # name file pattern
  if grep -q -- "$3" "$2"; then echo "PASS opencv/$1"; else echo "FAIL opencv/$1: '$3' not in $(head -c 300 "$2")"; fi
}
near() { # name json key(hand_eye|camera_base) x y z tolerance-mm
  if /usr/bin/python3 -c 'import json,math,sys; r=json.load(open(sys.argv[1])); t=r[sys.argv[2]]["t"]; w=list(map(float,sys.argv[3:6]))
d=math.dist(t,w); print(f"t {t[0]:.2f} {t[1]:.2f} {t[2]:.2f}, {d:.2f} mm off"); assert d<float(sys.argv[6])' "$2" "$3" "$4" "$5" "$6" "$7" >"$tmp/near" 2>&1
  then echo "PASS opencv/$1: $(cat "$tmp/near")"; else echo "FAIL opencv/$1: $(tail -1 "$tmp/near")"; fi
}
t help 0 "$bin/acal-opencv" --help
has help-text "$tmp/out" "usage: acal-opencv SESSION"
if [ ! -f "$data/rwhe-kuka1/session.acal" ] || [ ! -f "$data/ic-charuco/session.acal" ] || [ ! -f "$data/ic-10x10/session.acal" ]; then
  echo "FAIL opencv/data: shared data not found at $data"; exit 1
fi
# the boards: KUKA's chessboard i = r*28 + c at (20 c, 20 r, 0); ic-10x10's
# circle grid i = r*10 + c at (25.4 c, 25.4 (9 - r), 0); ic-charuco's 4 x 6
# inner corners i = r*4 + c at (36.195 (c + 1), 36.195 (r + 1), 0)
awk '{print} END{print "target 0 chessboard"; for(r=0;r<17;r++)for(c=0;c<28;c++) print "tpoint 0", r*28+c, c*20, r*20, 0}' "$data/rwhe-kuka1/session.acal" > "$tmp/kuka.acal"
awk '{print} END{print "target 0 circles"; for(r=0;r<10;r++)for(c=0;c<10;c++) print "tpoint 0", r*10+c, c*25.4, (9-r)*25.4, 0}' "$data/ic-10x10/session.acal" > "$tmp/ic10.acal"
awk '{print} END{print "target 0 charuco"; for(r=0;r<6;r++)for(c=0;c<4;c++) print "tpoint 0", r*4+c, (c+1)*36.195, (r+1)*36.195, 0}' "$data/ic-charuco/session.acal" > "$tmp/icc.acal"
t no-target 2 "$bin/acal-opencv" "$data/rwhe-kuka1/session.acal"
has no-target-says "$tmp/err" "no point on target 0 (target and tpoint lines"
t bad-method 2 "$bin/acal-opencv" "$tmp/kuka.acal" --method shah
has bad-method-says "$tmp/err" "--method expects tsai, park, horaud, andreff or daniilidis, not 'shah'"
for k in 1 x; do t "bad-k-$k" 2 "$bin/acal-opencv" "$tmp/kuka.acal" --cross-validate $k; has "bad-k-$k-names" "$tmp/err" "--cross-validate"; done
t more-folds-than-stations 2 "$bin/acal-opencv" "$tmp/kuka.acal" --cross-validate 31
has more-folds-than-stations-says "$tmp/err" "--cross-validate 31: more folds than the 30 stations"
# the READMEs' references: KUKA PARK t (258.25, 33.13, -103.24), TSAI
# (258.27, 33.33, -103.25) mm; ic-charuco PARK camera -> base (-18.4, 1263.7, 290.0)
t kuka 0 "$bin/acal-opencv" "$tmp/kuka.acal" --cross-validate 5 -o "$tmp/kuka.json"
has kuka-camera "$tmp/out" "fx 2058.71.*fy 2059.36"
has kuka-station-lines "$tmp/out" "^  *29  *4  *476  *[0-9.]"
near kuka-park "$tmp/kuka.json" hand_eye 258.25 33.13 -103.24 0.05
if /usr/bin/python3 -c 'import json,sys; x=json.load(open(sys.argv[1]))["cross_validation"]; print(x["rms_px"]); assert x["folds"] == 5 and 2.45 < x["rms_px"] < 2.65 and x["obs"] == 14280' "$tmp/kuka.json" >"$tmp/xv" 2>&1
then echo "PASS opencv/kuka-held-out-rms: $(cat "$tmp/xv") px (2.56 px measured before)"; else echo "FAIL opencv/kuka-held-out-rms: $(tail -1 "$tmp/xv")"; fi
for f in opencv ros tf json; do t "kuka-read-back-$f" 0 "$bin/acal-export" "$tmp/kuka.json" --format $f -o "$tmp/x.out"; done
t kuka-tsai 0 "$bin/acal-opencv" "$tmp/kuka.acal" --method tsai -o "$tmp/kuka-tsai.json"
near kuka-tsai-reference "$tmp/kuka-tsai.json" hand_eye 258.27 33.33 -103.25 0.05
t kuka-fix-k3 0 "$bin/acal-opencv" "$tmp/kuka.acal" --fix-k3 --json
has kuka-fix-k3-model "$tmp/out" '"model": "opencv-k1k2p1p2"'
has kuka-fix-k3-zero "$tmp/out" '"k3": 0}'
t charuco 0 "$bin/acal-opencv" "$tmp/icc.acal" --cross-validate 5 -o "$tmp/icc.json"
has charuco-dual "$tmp/out" "on the inverted poses (eye-to-hand)"
has charuco-station-lines "$tmp/out" "^  *14  *4  *[0-9]"
near charuco-park "$tmp/icc.json" camera_base -18.4 1263.7 290.0 0.1
t charuco-read-back 0 "$bin/acal-export" "$tmp/icc.json" --format tf -o "$tmp/x.out"
t ic-10x10 0 "$bin/acal-opencv" "$tmp/ic10.acal" --cross-validate 5 -o "$tmp/ic10.json"
has ic-10x10-station-lines "$tmp/out" "^  *14  *4  *100  *[0-9.]"
t ic-10x10-read-back 0 "$bin/acal-export" "$tmp/ic10.json" --format tf -o "$tmp/x.out"
