#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The tools' contracts: --help, exit statuses 0/1/2, file:line messages.
bin=$1
data=${ACAL_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
t() { # name expected-status command...
  name=$1 want=$2; shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?
  if [ "$rc" = "$want" ]; then echo "PASS cli/$name"; else echo "FAIL cli/$name: exit $rc, want $want: $(head -c 300 "$tmp/err")"; fi
}
has() { # name file pattern
  if grep -q -- "$3" "$2"; then echo "PASS cli/$1"; else echo "FAIL cli/$1: '$3' not in $(head -c 300 "$2")"; fi
}
t sim-help 0 "$bin/acal-sim" --help
has sim-help-text "$tmp/out" "usage: acal-sim"
t calibrate-help 0 "$bin/acal-calibrate" --help
has calibrate-help-text "$tmp/out" "Exit status"
t sim-bad-option 2 "$bin/acal-sim" --bogus
t sim-bad-number 2 "$bin/acal-sim" --noise abc
t sim-writes 0 "$bin/acal-sim" --points 3 --motions large --seed 7 -o "$tmp/s.acal" --truth "$tmp/truth.json"
has sim-session-header "$tmp/s.acal" "^acal-session 1"
has sim-truth-json "$tmp/truth.json" '"hand_eye"'
t calibrate-ok 0 "$bin/acal-calibrate" "$tmp/s.acal" --truth "$tmp/truth.json" --model none -o "$tmp/r.json"
has calibrate-prints-sigma "$tmp/out" "+-"
has calibrate-prints-truth "$tmp/out" "rotation error"
for key in '"model"' '"camera"' '"sigma"' '"sigma0_px"' '"rms_px"' '"iterations"' '"stations"' '"observations"' '"rpy_deg"'; do
  has "result-json-$key" "$tmp/r.json" "$key"
done
# rms per point (2-D) beside rms per coordinate, in the JSON and the output
if /usr/bin/python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); assert abs(r["rms_px_2d"] - r["rms_px"] * 2 ** 0.5) < 1e-6 * r["rms_px"] and r["rms_px"] > 0' "$tmp/r.json" 2>"$tmp/rms2d"; then
  echo "PASS cli/result-json-rms-2d"; else echo "FAIL cli/result-json-rms-2d: $(tail -1 "$tmp/rms2d")"; fi
has calibrate-prints-rms-2d "$tmp/out" "px per coordinate (.* px per point, 2-D)"
t calibrate-json 0 "$bin/acal-calibrate" "$tmp/s.acal" --json
has calibrate-json-stdout "$tmp/out" '"points"'
t truth-roundtrip 0 "$bin/acal-calibrate" "$tmp/s.acal" --truth "$tmp/r.json"
# the robot-noise sigmas: their estimates printed and in the JSON, only with the flag
t calibrate-robot-sigma 0 "$bin/acal-calibrate" "$tmp/s.acal" --model none --robot-sigma -o "$tmp/rn.json"
has calibrate-robot-sigma-prints "$tmp/out" "robot noise estimated"
has calibrate-robot-sigma-json "$tmp/rn.json" '"robot_noise": {"sigma_px"'
if grep -q '"robot_noise"' "$tmp/r.json"; then echo "FAIL cli/gm-no-robot-noise: robot_noise in a Gauss-Markov result"; else echo "PASS cli/gm-no-robot-noise"; fi
t sim-bad-robot-axes 2 "$bin/acal-sim" --robot-noise-axes z
# acal-compare: values, points (in their sigmas) and the sigmas themselves
t compare-help 0 "$bin/acal-compare" --help
t compare-self 0 "$bin/acal-compare" "$tmp/r.json" "$tmp/r.json"
has compare-self-agrees "$tmp/out" ": agree$"
sed '/^  "points": \[\[/s/\[\[[^,]*,/[[999.0,/' "$tmp/r.json" > "$tmp/r-points.json"
t compare-points-differ 1 "$bin/acal-compare" "$tmp/r.json" "$tmp/r-points.json"
has compare-points-named "$tmp/out" "^points: largest coordinate difference .* (point 0)"
sed '/^  "sigma": {/s/"fx": /"fx": 1/' "$tmp/r.json" > "$tmp/r-sigma.json"
t compare-sigmas-differ 1 "$bin/acal-compare" "$tmp/r.json" "$tmp/r-sigma.json"
has compare-sigmas-verdict "$tmp/out" "DIFFER$"
t compare-sigma-band 0 "$bin/acal-compare" "$tmp/r.json" "$tmp/r-sigma.json" --sigma-ratio 1000
t compare-bad-band 2 "$bin/acal-compare" "$tmp/r.json" "$tmp/r.json" --sigma-ratio 0.5
t compare-reference-without-sigmas 2 "$bin/acal-compare" "$tmp/truth.json" "$tmp/r.json"
t calibrate-no-file 2 "$bin/acal-calibrate" "$tmp/missing.acal"
t calibrate-no-args 2 "$bin/acal-calibrate"
t calibrate-bad-model 2 "$bin/acal-calibrate" "$tmp/s.acal" --model fancy
t calibrate-auto 0 "$bin/acal-calibrate" "$tmp/s.acal" -o "$tmp/auto.json"
has auto-prints-ftest "$tmp/out" "model identification (F-test"
has auto-json-identification "$tmp/auto.json" '"identification": {"F1"'
t calibrate-bad-alpha 2 "$bin/acal-calibrate" "$tmp/s.acal" --alpha 2
printf 'acal-session 1\nimage 640 480\npose 0 0 0 0 1 0 0 0\nobs 0 0 12 nan\n' > "$tmp/bad.acal"
t calibrate-bad-input 2 "$bin/acal-calibrate" "$tmp/bad.acal"
has bad-input-names-line "$tmp/err" "bad.acal:4: non-numeric"
printf 'acal-session 1\nimage 640 480\npose 0 0 0 0 1 0 0 0\nobs 0 0 12 13\nobs 7 0 1 1\n' > "$tmp/nopose.acal"
t calibrate-obs-without-pose 2 "$bin/acal-calibrate" "$tmp/nopose.acal"
has obs-without-pose-reason "$tmp/err" "has no pose"
# a pixel outside the image is bad input, named, not "behind the camera" (or an outlier) later
sed '/^obs 0 0 /s/^obs 0 0 [^ ]*/obs 0 0 1500/' "$tmp/s.acal" > "$tmp/outside.acal"
n=$(grep -n '^obs 0 0 ' "$tmp/outside.acal" | cut -d: -f1)
t calibrate-obs-outside 2 "$bin/acal-calibrate" "$tmp/outside.acal" --reject-outliers
has obs-outside-names-line "$tmp/err" "outside.acal:$n: observation outside the image.* in the 640x480 image"
{ grep -v '^image' "$tmp/outside.acal"; echo 'image 640 480'; } > "$tmp/outside-last.acal"
t calibrate-obs-outside-image-last 2 "$bin/acal-calibrate" "$tmp/outside-last.acal"
has obs-outside-image-last-names-obs "$tmp/err" ":$(wc -l < "$tmp/outside-last.acal"): observation outside the image.*: obs 0 0 at 1500 "
printf 'garbage\n' > "$tmp/garbage.acal"
t calibrate-garbage 2 "$bin/acal-calibrate" "$tmp/garbage.acal"
: > "$tmp/empty.acal"
t calibrate-empty-file 2 "$bin/acal-calibrate" "$tmp/empty.acal"
# lines are bounded (tool_read_line): a longer one is refused by its number
{ printf 'acal-session 1\n# '; head -c 70000 /dev/zero | tr '\0' x; printf '\n'; } > "$tmp/long.acal"
t calibrate-long-line 2 "$bin/acal-calibrate" "$tmp/long.acal"
has long-line-named "$tmp/err" "long.acal:2: line longer than 65536 bytes"
{ printf 'acal-plan 1\n'; head -c 70000 /dev/zero | tr '\0' ' '; printf '\n'; } > "$tmp/long.plan"
t sim-plan-long-line 2 "$bin/acal-sim" --plan "$tmp/long.plan"
has plan-long-line-named "$tmp/err" "long.plan:2: line longer than 65536 bytes"
"$bin/acal-sim" --motions large --seed 3 -o "$tmp/s2.acal"
awk '($1 != "pose" && $1 != "obs") || $2 <= 2' "$tmp/s2.acal" > "$tmp/one.acal"
t calibrate-fails-named 1 "$bin/acal-calibrate" "$tmp/one.acal"
has failure-reason "$tmp/err" "calibration failed: too few pure translations"
if [ -f "$data/ic-10x10/session.acal" ]; then
  # coplanar translations: the closed form does not apply, the start from
  # rotated stations takes over by itself and reaches the target-free optimum
  t ic-10x10-calibrates 0 "$bin/acal-calibrate" "$data/ic-10x10/session.acal" -o "$tmp/ic.json"
  has ic-10x10-start-named "$tmp/out" "start from rotated stations: reference station"
  has ic-10x10-fx "$tmp/out" "fx              524.7"
  has ic-10x10-stations-counted "$tmp/out" "stations: 4 translations + 10 compound"
  t ic-10x10-rotated-start 0 "$bin/acal-calibrate" "$data/ic-10x10/session.acal" --model radial --rotated-start
  has ic-10x10-rotated-start-counts "$tmp/out" "stations: 4 translations + 10 compound"
  # the advice follows from the data: the flat translations named as such,
  # and a parameter the motions determine (low inflation) is noise-limited
  t ic-10x10-robot-sigma 0 "$bin/acal-calibrate" "$data/ic-10x10/session.acal" --robot-sigma
  has ic-10x10-robot-sigma-fx "$tmp/out" "fx              532.0.*+- 89.4"
  has ic-10x10-advice-out-of-plane "$tmp/err" "warning: rot_x .* add pure translations out of the plane of the 4 present"
  has ic-10x10-noise-limited "$tmp/err" "note: t_x: .*variance inflation 3.77), the noise limits it"
  if grep -q "warning: t_x" "$tmp/err"; then echo "FAIL cli/ic-10x10-no-motion-advice-at-low-inflation: $(grep 'warning: t_x' "$tmp/err")"
  else echo "PASS cli/ic-10x10-no-motion-advice-at-low-inflation"; fi
else
  echo "FAIL cli/ic-10x10-rotated-start: shared data not found at $data"
fi
if [ -f "$data/rwhe-kuka1/session.acal" ]; then
  # 12 pure translations spanning 3-D: the advice names what they lack (size),
  # not what they have; rot_z (inflation 1.1) is noise-limited; the sigmas'
  # test changes the lens model, and the output says so
  t kuka-robot-sigma 0 "$bin/acal-calibrate" "$data/rwhe-kuka1/session.acal" --robot-sigma
  has kuka-advice-larger-translations "$tmp/err" "warning: rot_x .* add larger pure translations, or more of them (the 12 present spread"
  has kuka-rot-z-noise-limited "$tmp/err" "note: rot_z: "
  if grep -q "three non-coplanar" "$tmp/err"; then echo "FAIL cli/kuka-no-non-coplanar-advice: $(grep -m1 'non-coplanar' "$tmp/err")"
  else echo "PASS cli/kuka-no-non-coplanar-advice"; fi
  has kuka-test-changed "$tmp/out" "the F-test of the Gauss-Markov sigmas chooses radial+tangential: --robot-sigma changed the test"
else
  echo "FAIL cli/kuka-robot-sigma: shared data not found at $data"
fi
# every station rotated: the start from rotated stations, a guess, the figures of a failure
"$bin/acal-sim" --motions rotated --points 12 --distortion M1 --seed 2 -o "$tmp/rot.acal" --truth "$tmp/rot.json"
t rotated-start 0 "$bin/acal-calibrate" "$tmp/rot.acal" --model radial
has rotated-start-named "$tmp/out" "start from rotated stations"
t rotated-focal-hint 0 "$bin/acal-calibrate" "$tmp/rot.acal" --model radial --focal 450
t rotated-focal-bad 2 "$bin/acal-calibrate" "$tmp/rot.acal" --focal -3
t init-guess 0 "$bin/acal-calibrate" "$tmp/rot.acal" --model radial --init "$tmp/rot.json"
has init-guess-named "$tmp/out" "start: guess"
t init-missing 2 "$bin/acal-calibrate" "$tmp/rot.acal" --init "$tmp/missing.json"
"$bin/acal-sim" --motions rotated --points 6 --seed 2 -o "$tmp/rot6.acal"
t rotated-few-points 1 "$bin/acal-calibrate" "$tmp/rot6.acal"
has rotated-few-points-counts "$tmp/err" "the most two stations share: 6"
t rotated-few-points-forced 1 "$bin/acal-calibrate" "$tmp/rot6.acal" --rotated-start
has rotated-few-points-add "$tmp/err" "add stations that see 8 or more"
if [ -x "$bin/acal-mc" ]; then
  t mc-help 0 "$bin/acal-mc" --help
  has mc-help-mount-own-line "$tmp/out" "^  --mount M "
  t mc-runs 0 "$bin/acal-mc" --runs 3 --motions large
  has mc-reports-sigmas "$tmp/out" "GM/MC"
  t mc-bad-arg 2 "$bin/acal-mc" --runs 0
  # the procedure runs the simulated cell's mount (it ran eye-in-hand on a static camera's data, every run failing unseen)
  t mc-active-eye-to-hand 0 "$bin/acal-mc" --active --mount eye-to-hand --points 12 --runs 2
  has mc-active-eye-to-hand-ran "$tmp/out" "2 runs, failed 0; mean stations 90.0"
else
  echo "FAIL cli/mc: $bin/acal-mc missing or not executable (make test-build builds it)"
fi
"$bin/acal-sim" --points 10 --motions large --outliers 0.05 --seed 5 -o "$tmp/out.acal"
t robust-calibrate 0 "$bin/acal-calibrate" "$tmp/out.acal" --loss cauchy --reject-outliers -o "$tmp/rob.json"
has robust-reports-rejections "$tmp/out" "observations rejected as outliers"
has robust-json-rejected "$tmp/rob.json" '"rejected": \[\['
t bad-loss 2 "$bin/acal-calibrate" "$tmp/out.acal" --loss quadratic
t bad-residual 2 "$bin/acal-calibrate" "$tmp/out.acal" --residual pixels
has bad-residual-names-both "$tmp/err" "image or compensated"
t residual-compensated 0 "$bin/acal-calibrate" "$tmp/s.acal" --model radial --residual compensated -o "$tmp/rc.json"
has residual-compensated-json "$tmp/rc.json" '"residual": "compensated"'
t residual-image 0 "$bin/acal-calibrate" "$tmp/s.acal" --model radial -o "$tmp/ri.json"
if grep -q '"residual"' "$tmp/ri.json"; then echo "FAIL cli/residual-image-default: a residual key in the default's JSON"; else echo "PASS cli/residual-image-default"; fi
"$bin/acal-sim" --points 2 --motions initial --seed 5 -o "$tmp/weak.acal"
t weak-warns 0 "$bin/acal-calibrate" "$tmp/weak.acal"
has weak-warning-names-parameter "$tmp/err" "warning: fx is weakly determined"
has weak-warning-names-motion "$tmp/err" "warning: fx is weakly .* add more stations at the extremes of depth ([0-9]*-[0-9]* mm here)"
t ill-conditioned-error 1 "$bin/acal-calibrate" "$tmp/weak.acal" --max-condition 10
has ill-conditioned-reason "$tmp/err" "nearly undetermined"
# planning and the active procedure
"$bin/acal-sim" --motions initial --seed 9 -o "$tmp/ini.acal" --truth "$tmp/ini-truth.json"
"$bin/acal-calibrate" "$tmp/ini.acal" --model none -o "$tmp/ini.json" >/dev/null 2>&1
t plan-help 0 "$bin/acal-plan" --help
t plan-writes 0 "$bin/acal-plan" "$tmp/ini.acal" "$tmp/ini.json" -o "$tmp/p.plan"
has plan-header "$tmp/p.plan" "^acal-plan 1"
has plan-reference "$tmp/p.plan" "^station 0 reference"
t plan-impossible 1 "$bin/acal-plan" "$tmp/ini.acal" "$tmp/ini.json" --box 0,0,0,1,1,1
has plan-impossible-reason "$tmp/err" "widen the box"
t plan-bad-depth 2 "$bin/acal-plan" "$tmp/ini.acal" "$tmp/ini.json" --depth 200,100
t sim-executes-plan 0 "$bin/acal-sim" --plan "$tmp/p.plan" --seed 9 -o "$tmp/planned.acal" --truth "$tmp/planned-truth.json"
t calibrate-planned 0 "$bin/acal-calibrate" "$tmp/planned.acal" --truth "$tmp/planned-truth.json"
printf 'acal-plan 1\nstation 0 reference 0 1 2 3 1 0 0 0\nstation 2 rotation 0 1 2 3 1 0 0 0\n' > "$tmp/bad.plan"
t sim-bad-plan 2 "$bin/acal-sim" --plan "$tmp/bad.plan"
has sim-bad-plan-line "$tmp/err" "bad.plan:3:"
printf 'acal-plan 1\nstation 0 reference 0 1 2 3 1 0 0 0\n' > "$tmp/other.plan"
t sim-foreign-plan 2 "$bin/acal-sim" --plan "$tmp/other.plan"
has sim-foreign-plan-reason "$tmp/err" "not this cell's station 0"
t active-help 0 "$bin/acal-active" --help
t active-runs 0 "$bin/acal-active" --distortion M1 --seed 3 -o "$tmp/active.json"
has active-final "$tmp/out" "^final"
has active-identified "$tmp/out" "-> radial"
has active-json "$tmp/active.json" '"identification"'
has active-procedure "$tmp/active.json" '"procedure": {"planner": "optimal", "initial_stations": 13, "planned_stations": 77'
has active-robot-time "$tmp/out" "^procedure: optimal planner, 13 initial + 77 planned stations, robot time"
t active-zero-weights 2 "$bin/acal-active" --weights fx=0 --seed 3
has active-zero-weights-named "$tmp/err" "every weight is 0"
t active-grid 0 "$bin/acal-active" --planner grid --distortion M1 --seed 3 -o "$tmp/active-grid.json"
has active-grid-procedure "$tmp/active-grid.json" '"procedure": {"planner": "grid", "initial_stations": 49, "planned_stations": 221'
t active-budget 0 "$bin/acal-active" --distortion M1 --seed 3 --max-stations 20 --speed-mm-s 50 --settle-s 2
has active-budget-stations "$tmp/out" "13 initial + 20 planned stations"
t active-one-plan 0 "$bin/acal-active" --distortion M1 --seed 3 --max-stations 20 --replan-after 0
has active-one-plan-stations "$tmp/out" "13 initial + 20 planned stations"
t active-bad-replan 2 "$bin/acal-active" --replan-after -1
t active-robot-sigma 0 "$bin/acal-active" --mount eye-to-hand --points 12 --robot-sigma -o "$tmp/active-rn.json"
has active-robot-sigma-json "$tmp/active-rn.json" '"robot_noise"'
has active-robot-sigma-names-test "$tmp/out" "final data (robot-noise Wald test)"
has active-robot-sigma-json-test "$tmp/active-rn.json" '"test": "robot-noise Wald"'
# the k3 preset: the whole station budget, the robot-noise Wald test of OpenCV's nested models
t active-identify-k3 0 "$bin/acal-active" --opencv-coeffs -0.0252,-0.0387,0.00198,-0.00148,-0.0594 --noise 0.18 --seed 3 --identify-k3
has active-identify-k3-stations "$tmp/out" "13 initial + 243 planned stations"
has active-identify-k3-test "$tmp/out" "final data (robot-noise Wald test): .* -> opencv$"
# in single precision this seed's k3 plan failed on a point's 3x3 block (its
# inverse from the grown block), then stopped at 14 stations (the criterion
# unresolved, the tangent bound's S^-1 refused)
t active-identify-k3-seed-1499 0 "$bin/acal-active" --opencv-coeffs -0.0252,-0.0387,0.00198,-0.00148,-0.0594 --noise 0.18 --seed 1499 --identify-k3
has active-identify-k3-seed-1499-stations "$tmp/out" "13 initial + 243 planned stations"
t active-identify-k3-overridden 0 "$bin/acal-active" --opencv-coeffs -0.0252,-0.0387,0.00198,-0.00148,-0.0594 --noise 0.18 --seed 3 --identify-k3 --max-stations 30
has active-identify-k3-overridden-stations "$tmp/out" "13 initial + 30 planned stations"
t active-bad-margin 2 "$bin/acal-active" --margin-px -1
has active-bad-margin-msg "$tmp/err" "margin-px must be >= 0"
t active-target 0 "$bin/acal-active" --distortion M1 --seed 3 --target-sigma fx=2,u0=2
has active-target-stops "$tmp/out" "^procedure: optimal planner, 13 initial + [0-9] planned"
t active-bad-planner 2 "$bin/acal-active" --planner best
has active-bad-planner-msg "$tmp/err" "not optimal or grid"
# the static cell's grid of 5 levels is larger than a problem holds: named, with the way out
t active-grid-too-large 1 "$bin/acal-active" --mount eye-to-hand --points 5 --planner grid
has active-grid-too-large-msg "$tmp/err" "grid plan has more stations than ACAL_MAX_STATIONS (fewer depth levels"
t active-bad-target 2 "$bin/acal-active" --target-sigma focal=1
has active-bad-target-msg "$tmp/err" "unknown parameter 'focal'"
t active-bad-speed 2 "$bin/acal-active" --speed-deg-s 0
# frames: render, track, bad frames
t render-help 0 "$bin/acal-render" --help
t render-needs-dir 2 "$bin/acal-render"
mkdir -p "$tmp/frames"
t render-runs 0 "$bin/acal-render" --out-dir "$tmp/frames" --motions minimal --disc-radius 4
t track-help 0 "$bin/acal-track" --help
t track-no-frames 2 "$bin/acal-track"
t track-finds-two 0 "$bin/acal-track" "$tmp/frames/station_000.pgm"
has track-two-lines "$tmp/out" "^0 1 "
t track-tracks 0 "$bin/acal-track" --track "$tmp/frames/station_000.pgm" "$tmp/frames/station_000.pgm"
has track-id-stable "$tmp/out" "^1 1 "
head -c 100 "$tmp/frames/station_000.pgm" > "$tmp/short.pgm"
t track-truncated 2 "$bin/acal-track" "$tmp/short.pgm"
has track-truncated-says "$tmp/err" "truncated"
printf 'P5\n4 4\n65535\n' > "$tmp/deep.pgm"
t track-16bit 2 "$bin/acal-track" "$tmp/deep.pgm"
{ printf 'P5\n64 48\n255\n'; head -c 3072 /dev/zero; } > "$tmp/black.pgm"
t track-black 1 "$bin/acal-track" "$tmp/black.pgm"
has track-black-says "$tmp/err" "no contrast"
t sim-images 0 "$bin/acal-sim" --images "$tmp/frames" --motions minimal -o "$tmp/img.acal"
has sim-images-tracked "$tmp/err" "rendered and tracked"
# Eye-to-hand: an eye-in-hand session told with inverted poses and a mount
# line is the same problem; the result says camera -> base and gives the
# points in the flange frame, which are the eye-in-hand points in the base frame.
t mount-sim 0 "$bin/acal-sim" --points 8 --seed 3 -o "$tmp/m.acal"
if /usr/bin/python3 - "$tmp/m.acal" "$tmp/m2h.acal" <<'PY'
import sys
import numpy as np
from scipy.spatial.transform import Rotation
out = []
for line in open(sys.argv[1]):
    f = line.split()
    if f and f[0] == 'pose':
        t = np.array([float(x) for x in f[2:5]]); qw, qx, qy, qz = (float(x) for x in f[5:9])
        Ri = Rotation.from_quat([qx, qy, qz, qw]).as_matrix().T
        q = Rotation.from_matrix(Ri).as_quat()
        line = 'pose %s %.9f %.9f %.9f %.12f %.12f %.12f %.12f\n' % (f[1], *(-Ri @ t), q[3], q[0], q[1], q[2])
    out.append(line)
    if f and f[0] == 'image': out.append('mount eye-to-hand\n')
open(sys.argv[2], 'w').writelines(out)
PY
then
  t mount-in-hand 0 "$bin/acal-calibrate" "$tmp/m.acal" --model none -o "$tmp/m.json"
  t mount-to-hand 0 "$bin/acal-calibrate" "$tmp/m2h.acal" --model none -o "$tmp/m2h.json"
  has mount-to-hand-text "$tmp/out" "camera -> base"
  if /usr/bin/python3 - "$tmp/m.json" "$tmp/m2h.json" > "$tmp/mcmp" 2>&1 <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a['mount'] == 'eye-in-hand' and b['mount'] == 'eye-to-hand' and b['points_frame'] == 'gripper', 'mount keys'
assert 'hand_eye' not in b and 'camera_base' in b, 'camera_base replaces hand_eye'
d = max(abs(x - y) for x, y in zip(a['hand_eye']['t'], b['camera_base']['t']))
d = max([d] + [abs(x - y) for p, q in zip(a['points_base'], b['points']) for x, y in zip(p, q)])
s = max(abs(x - y) / x for p, q in zip(a['sigma']['points_base'], b['sigma']['points']) for x, y in zip(p, q))
assert d < 1e-3 and s < 1e-3, 'differ by %.3g mm, sigmas by %.3g relative' % (d, s)
print('agree to %.2g mm, sigmas to %.2g' % (d, s))
PY
  then echo "PASS cli/mount-dual-agrees: $(cat "$tmp/mcmp")"; else echo "FAIL cli/mount-dual-agrees: $(tail -2 "$tmp/mcmp")"; fi
else
  echo "FAIL cli/mount-dual-session: /usr/bin/python3 with numpy and scipy needed (Debian: python3-scipy)"
fi
# The simulated static-camera cell: the session says its mount, the truth is
# in the user's frames, and the calibration finds camera -> base and the
# points on the flange within 4 of its sigmas.
t e2h-sim 0 "$bin/acal-sim" --mount eye-to-hand --points 12 --distortion M1 --noise 0.3 --seed 2 -o "$tmp/e2h.acal" --truth "$tmp/e2h-truth.json"
has e2h-sim-mount "$tmp/e2h.acal" "^mount eye-to-hand"
t e2h-sim-bad-mount 2 "$bin/acal-sim" --mount on-the-wall
has e2h-sim-bad-mount-says "$tmp/err" "eye-to-hand"
t e2h-calibrate 0 "$bin/acal-calibrate" "$tmp/e2h.acal" --model radial -o "$tmp/e2h.json"
# a stray observation (a point seen once, dropped) keeps the session's mount:
# the same calibration as without it
{ cat "$tmp/e2h.acal"; echo "obs 5 50 300 200"; } > "$tmp/e2h-stray.acal"
t e2h-dropped-point-keeps-mount 0 "$bin/acal-calibrate" "$tmp/e2h-stray.acal" --model radial -o "$tmp/e2h-stray.json"
has e2h-dropped-point-named "$tmp/err" "point 50 dropped: seen at 1 station"
if [ "$(grep '"camera_base"' "$tmp/e2h.json")" = "$(grep '"camera_base"' "$tmp/e2h-stray.json")" ] && grep -q '"camera_base"' "$tmp/e2h-stray.json"; then
  echo "PASS cli/e2h-dropped-point-same-result"
else echo "FAIL cli/e2h-dropped-point-same-result: camera_base differs from the session without the stray observation"; fi
if [ -f "$data/ic-charuco/session.acal" ]; then
  # point 23 kept only at station 0: dropped, and the real static camera still calibrates
  grep -v '^obs [1-9][0-9]* 23 ' "$data/ic-charuco/session.acal" > "$tmp/charuco-23.acal"
  t ic-charuco-dropped-point 0 "$bin/acal-calibrate" "$tmp/charuco-23.acal"
  has ic-charuco-dropped-point-fx "$tmp/out" "fx              1350.59"
  # its ChArUco board as a target (corner id r*4 + c, 36.195 mm squares): the target start
  awk 'NR==1{print; print "target 0 charuco"; for(i=0;i<24;i++) printf "tpoint 0 %d %g %g 0\n", i, (i%4)*36.195, int(i/4)*36.195; next}{print}' \
    "$data/ic-charuco/session.acal" > "$tmp/charuco-target.acal"
  t ic-charuco-target-start 0 "$bin/acal-calibrate" "$tmp/charuco-target.acal"
  has ic-charuco-target-start-named "$tmp/out" "start: target, reference station 0"
  has ic-charuco-target-start-fx "$tmp/out" "fx              1346.93"
  t ic-charuco-target-start-forced 0 "$bin/acal-calibrate" "$tmp/charuco-target.acal" --target-start
  t ic-charuco-target-start-no-target 1 "$bin/acal-calibrate" "$data/ic-charuco/session.acal" --target-start
  has ic-charuco-target-start-no-target-named "$tmp/err" "target's views do not fix the intrinsics"
  # the decoupled estimate with OpenCV's lens: OpenCV's calibrateCamera + calibrateHandEye PARK (its
  # README: camera -> base (-18.4, 1263.7, 290.0) mm, fx 1359.7)
  t ic-charuco-decoupled 0 "$bin/acal-calibrate" "$tmp/charuco-target.acal" --decoupled --lens opencv --model opencv -o "$tmp/dec.json"
  if /usr/bin/python3 - "$tmp/dec.json" > "$tmp/deccmp" 2>&1 <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
t = r['camera_base']['t']
assert abs(r['camera']['fx'] - 1359.7) < 0.1 and all(abs(a - b) < 0.1 for a, b in zip(t, (-18.4, 1263.7, 290.0))), (r['camera']['fx'], t)
assert all(s > 0 for s in r['sigma']['t']), r['sigma']['t']
g = r['targets'][0]
assert g['name'] == 'charuco' and g['frame'] == 'gripper' and g['points'] == 24 and len(g['sigma']['t']) == 3, g
PY
  then echo "PASS cli/ic-charuco-decoupled-is-park"; else echo "FAIL cli/ic-charuco-decoupled-is-park: $(cat "$tmp/deccmp")"; fi
  t ic-charuco-target-scale-bad 2 "$bin/acal-calibrate" "$tmp/charuco-target.acal" --target-scale loose
  has ic-charuco-target-scale-bad-named "$tmp/err" "target-scale expects fixed or free"
else
  echo "FAIL cli/ic-charuco-dropped-point: shared data not found at $data"
fi
# a simulated target (acal-sim --target): its lines written, the calibration near the truth, the
# target's pose in the JSON; a non-planar target refused by the decoupled estimate by name
t sim-target 0 "$bin/acal-sim" --points 12 --motions large --target --seed 4 -o "$tmp/simt.acal" --truth "$tmp/simt-truth.json"
has sim-target-lines "$tmp/simt.acal" "^tpoint 0 11 "
t sim-target-calibrates 0 "$bin/acal-calibrate" "$tmp/simt.acal" --station-sigma --truth "$tmp/simt-truth.json" -o "$tmp/simt.json"
has sim-target-pose "$tmp/out" "^target 0 'sim' (12 points) in the base frame"
if /usr/bin/python3 - "$tmp/simt.json" "$tmp/simt-truth.json" > "$tmp/simtcmp" 2>&1 <<'PY'
import json, sys
r, tr = (json.load(open(p)) for p in sys.argv[1:3])
for k in ('fx', 'fy', 'u0', 'v0'):
    assert abs(r['camera'][k] - tr['camera'][k]) < 4 * r['sigma'][k], k
for a, b, s in zip(r['hand_eye']['t'], tr['hand_eye']['t'], r['sigma']['t']):
    assert abs(a - b) < 4 * s, (a, b, s)
g, h = r['targets'][0], tr['targets'][0]
assert g['name'] == 'sim', g['name']
for a, b, s in zip(g['t'], h['t'], g['sigma']['t']):
    assert abs(a - b) < 4 * s, ('target', a, b, s)
PY
then echo "PASS cli/sim-target-near-truth"; else echo "FAIL cli/sim-target-near-truth: $(cat "$tmp/simtcmp")"; fi
t sim-target-decoupled-not-planar 1 "$bin/acal-calibrate" "$tmp/simt.acal" --decoupled
has sim-target-decoupled-not-planar-named "$tmp/err" "planar target"
if /usr/bin/python3 - "$tmp/e2h-truth.json" "$tmp/e2h.json" > "$tmp/e2hcmp" 2>&1 <<'PY'
import json, sys
tr, r = (json.load(open(p)) for p in sys.argv[1:3])
assert tr['mount'] == 'eye-to-hand' and tr['points_frame'] == 'gripper' and 'camera_base' in tr, 'truth in the user frames'
# the cell: camera 0.5-1 m from the points, which sit some 110 mm in front of the flange
d = sum(x * x for x in tr['points_camera'][0]) ** 0.5
assert 500 < d < 1000, 'camera %.0f mm from the points' % d
assert all(80 < p[2] < 140 and abs(p[0]) <= 35 and abs(p[1]) <= 25 for p in tr['points']), 'points box'
z = [abs(a - b) / s for a, b, s in zip(r['camera_base']['t'], tr['camera_base']['t'], r['sigma']['t'])]
z += [abs(a - b) / s for p, q, sp in zip(r['points'], tr['points'], r['sigma']['points']) for a, b, s in zip(p, q, sp)]
assert max(z) < 4, 'largest error %.2f sigma' % max(z)
print('camera %.2f m away; errors within %.2f sigma' % (d / 1000, max(z)))
PY
then echo "PASS cli/e2h-truth: $(cat "$tmp/e2hcmp")"; else echo "FAIL cli/e2h-truth: $(tail -2 "$tmp/e2hcmp")"; fi
t e2h-active 0 "$bin/acal-active" --mount eye-to-hand --points 12 --distortion M1 --noise 0.3 -o "$tmp/e2ha.json"
has e2h-active-text "$tmp/out" "camera -> base error"
has e2h-active-json "$tmp/e2ha.json" '"camera_base"'
# acald's simulated static camera without the bus: rendered frames tracked
# along the robot's path (acal-active --images, what acald --camera sim
# runs), 5 points, 2 initial steps and 1 plan level as in make vmtest; camera
# -> base against the truth within 5 sigma (floors 0.15 mm, 0.01 deg)
# OpenCV's lens rendered: the discs were drawn where the paper's lens with
# OpenCV's coefficients would put them, and station 0 found no point
t active-images-opencv-lens 0 "$bin/acal-active" --images --opencv-coeffs -0.0252,-0.0387,0.00198,-0.00148,-0.0594 --seed 3 --no-plan
has active-images-opencv-lens-tracked "$tmp/err" "frames rendered and tracked; track lost 0"
t e2h-active-images 0 "$bin/acal-active" --mount eye-to-hand --points 5 --images --steps 2 --levels 1 -o "$tmp/e2hi.json"
has e2h-active-images-tracked "$tmp/err" "frames rendered and tracked"
t e2h-images-truth-sim 0 "$bin/acal-sim" --mount eye-to-hand --points 5 --truth "$tmp/e2hi-truth.json" -o /dev/null
if /usr/bin/python3 - "$tmp/e2hi-truth.json" "$tmp/e2hi.json" > "$tmp/e2hicmp" 2>&1 <<'PY'
import json, sys
tr, r = (json.load(open(p)) for p in sys.argv[1:3])
assert r['mount'] == 'eye-to-hand' and r['points_frame'] == 'gripper', 'mount keys'
cb, ct, s = r['camera_base'], tr['camera_base'], r['sigma']
e = [abs(a - b) for a, b in zip(cb['t'], ct['t'])]
assert all(x <= max(5 * y, 0.15) and 0 < y <= 1 for x, y in zip(e, s['t'])), 't errors %s mm, sigmas %s' % (e, s['t'])
d = [abs((a - b + 180) % 360 - 180) for a, b in zip(cb['rpy_deg'], ct['rpy_deg'])]
assert all(x <= max(5 * y, 0.01) and 0 < y <= 0.1 for x, y in zip(d, s['rpy_deg'])), 'rpy errors %s deg, sigmas %s' % (d, s['rpy_deg'])
assert r['rms_px'] < 0.5, 'rms %.3f px' % r['rms_px']
print('camera -> base t errors %s mm (sigma %s), rpy %s deg (sigma %s)' % tuple(
    ' '.join('%.3f' % v for v in x) for x in (e, s['t'], d, s['rpy_deg'])))
PY
then echo "PASS cli/e2h-active-images-truth: $(cat "$tmp/e2hicmp")"; else echo "FAIL cli/e2h-active-images-truth: $(tail -2 "$tmp/e2hicmp")"; fi
# The result JSON read back: every result a tool writes by every tool that
# takes one (acal-export in each format, acal-compare, acal-calibrate --init,
# acal-plan with the session it came from).  A point seen once is dropped
# (--min-views 2) and written null.
"$bin/acal-sim" --points 8 --seed 3 -o "$tmp/rt.acal" --truth "$tmp/rt-truth.json" >/dev/null 2>&1
cp "$tmp/rt.acal" "$tmp/rt-drop.acal" && echo "obs 5 8 300 200" >> "$tmp/rt-drop.acal"
t rt-calibrate-dropped 0 "$bin/acal-calibrate" "$tmp/rt-drop.acal" -o "$tmp/rt-drop.json"
has rt-dropped-null "$tmp/rt-drop.json" '"points": \[\[.*, null\],'
t rt-calibrate 0 "$bin/acal-calibrate" "$tmp/rt.acal" -o "$tmp/rt.json"
t rt-calibrate-robot-sigma 0 "$bin/acal-calibrate" "$tmp/rt.acal" --robot-sigma -o "$tmp/rt-rn.json"
t rt-calibrate-opencv 0 "$bin/acal-calibrate" "$tmp/rt.acal" --lens opencv -o "$tmp/rt-cv.json"
t rt-e2h-sim 0 "$bin/acal-sim" --mount eye-to-hand --points 8 --seed 3 -o "$tmp/rt-e2h.acal" --truth "$tmp/rt-e2h-truth.json"
t rt-e2h-calibrate 0 "$bin/acal-calibrate" "$tmp/rt-e2h.acal" -o "$tmp/rt-e2h.json"
t rt-calibrate-xval 0 "$bin/acal-calibrate" "$tmp/rt.acal" --cross-validate 3 -o "$tmp/rt-xv.json"
"$bin/acal-sim" --points 20 --motions large --noise 0.2 --seed 3 -o "$tmp/rt-rej-clean.acal" >/dev/null 2>&1
awk '$1 == "pose" && ($2 == 5 || $2 == 40) { p[$2] = $0; L[NR] = "P" $2; next } { L[NR] = $0 }
  END { for (i = 1; i <= NR; i++) if (L[i] == "P5") { s = p[40]; sub(/^pose 40/, "pose 5", s); print s }
        else if (L[i] == "P40") { s = p[5]; sub(/^pose 5/, "pose 40", s); print s } else print L[i] }' "$tmp/rt-rej-clean.acal" > "$tmp/rt-rej.acal"
t rt-calibrate-reject-stations 0 "$bin/acal-calibrate" "$tmp/rt-rej.acal" --reject-stations -o "$tmp/rt-rej.json"
has rt-reject-stations-written "$tmp/rt-rej.json" '"rejected_stations": \[5, 40\]'
has rt-reject-stations-named "$tmp/err" "images of stations 5 and 40 paired with each other's poses"
t rt-e2h-calibrate-xval 0 "$bin/acal-calibrate" "$tmp/rt-e2h.acal" --cross-validate 3 -o "$tmp/rt-e2h-xv.json"
has rt-xval-written "$tmp/rt-xv.json" '"cross_validation": {"folds": 3,'
for r in rt-drop:rt-drop rt:rt rt-rej: rt-rn:rt rt-cv:rt rt-truth:rt rt-e2h:rt-e2h rt-e2h-truth:rt-e2h rt-xv:rt rt-e2h-xv:rt-e2h active: e2ha:; do
  j=${r%%:*} s=${r#*:}
  for f in opencv ros ros-handeye tf urdf json; do t "rt-export-$j-$f" 0 "$bin/acal-export" "$tmp/$j.json" --format $f -o "$tmp/rt.out"; done
  case $j in *truth) t "rt-compare-$j-refused" 2 "$bin/acal-compare" "$tmp/$j.json" "$tmp/$j.json";; # no sigmas
    *) t "rt-compare-$j" 0 "$bin/acal-compare" "$tmp/$j.json" "$tmp/$j.json";; esac
  [ -n "$s" ] || continue
  t "rt-init-$j" 0 "$bin/acal-calibrate" "$tmp/$s.acal" --init "$tmp/$j.json"
  t "rt-plan-$j" 0 "$bin/acal-plan" "$tmp/$s.acal" "$tmp/$j.json" --levels 1 -o "$tmp/rt.plan"
done
"$bin/acal-compare" "$tmp/rt-drop.json" "$tmp/rt-drop.json" > "$tmp/out" 2>&1
has rt-compare-dropped-named "$tmp/out" "^points: 1 dropped in both (null), not compared"
sed 's/, null\]/, [1, 2, 3]]/' "$tmp/rt-drop.json" > "$tmp/rt-drop-kept.json"
t rt-compare-dropped-vs-kept 1 "$bin/acal-compare" "$tmp/rt-drop.json" "$tmp/rt-drop-kept.json"
has rt-compare-dropped-vs-kept-named "$tmp/out" "^point 8: dropped in the reference only"
# The reader refuses what no tool writes, naming the key (exit 2): strtod's
# nan and hex, a non-rotation, a negative focal length, an image size beyond
# int (undefined behaviour in the cast), a repeated key, text after the object.
bad() { # name sed-expression message [file]
  sed "$2" "$tmp/${4:-rt}.json" > "$tmp/bad.json"
  t "json-$1-export" 2 "$bin/acal-export" "$tmp/bad.json" --format opencv -o "$tmp/rt.out"
  has "json-$1-says" "$tmp/err" "^$tmp/bad.json:[0-9]*: $3"
  t "json-$1-init" 2 "$bin/acal-calibrate" "$tmp/rt.acal" --init "$tmp/bad.json"
  has "json-$1-init-says" "$tmp/err" "$3"
}
bad fx-nan '0,/"fx": [-0-9.e]*/s//"fx": nan/' 'camera.fx: not a finite number'
bad fx-inf '0,/"fx": [-0-9.e]*/s//"fx": -inf/' 'camera.fx: not a finite number'
bad fx-hex '0,/"fx": [-0-9.e]*/s//"fx": 0x1p9/' 'camera.fx: not a finite number'
bad fx-huge '0,/"fx": [-0-9.e]*/s//"fx": 1e999/' 'camera.fx: not a finite number'
bad fx-negative '0,/"fx": [-0-9.e]*/s//"fx": -499/' 'camera.fx: a focal length must be > 0 px'
bad t-nan '/"hand_eye"/s/"t": \[[^,]*,/"t": [nan,/' 'hand_eye.t\[0\]: not a finite number'
bad R-not-rotation '/"hand_eye"/s/"R": \[\[[^]]*\]/"R": [[5, 7, 9]/' 'hand_eye.R: not a rotation (|R R^T - I| = '
bad R-reflection '/"hand_eye"/s/"R": \[\[[^]]*\], \[[^]]*\], \[[^]]*\]\]/"R": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]/' 'hand_eye.R: not a rotation (determinant -1'
bad R-e2h '/"camera_base"/s/"R": \[\[[^]]*\]/"R": [[5, 7, 9]/' 'camera_base.R: not a rotation' rt-e2h
bad image-huge 's/"image": \[[0-9]*,/"image": [1e30,/' 'image: not \[width, height\], integers 1..65535'
bad image-fraction 's/"image": \[[0-9]*,/"image": [640.5,/' 'image: not \[width, height\]'
bad sigma-negative '/"sigma": {/s/"fx": /"fx": -/' 'sigma.fx: not a number >= 0 or null'
bad point-short '/"points": \[\[/s/\[\[[^,]*,/[[/' 'points\[0\]: not 3 numbers or null'
bad repeated-key '0,/"fx": /s//"fx": 500, "fx": /' 'camera.fx: repeated key'
bad trailing-text '$s/$/ {}/' 'text after the top-level object'
bad model-unknown 's/"model": "[^"]*"/"model": "fancy"/' 'model: not a model name'
bad mount-unknown 's/"mount": "[^"]*"/"mount": "eye-on-hand"/' 'mount: must be'
bad xval-unknown-key 's/"unpredicted_obs": /"spare": 1, "unpredicted_obs": /' 'cross_validation: unknown key "spare"' rt-xv
bad xval-fold-range 's/"fold": 0,/"fold": 3,/' 'cross_validation.per_station\[0\].fold: not an integer in 0..2' rt-xv
bad xval-negative-rms 's/"p95_mm": /"p95_mm": -/' 'cross_validation.p95_mm: not a number >= 0 or null' rt-xv
bad xval-folds-missing 's/"folds": 3, //' 'cross_validation.folds: missing' rt-xv
bad station-tests-unknown-key '0,/"fails": false}/s//"fails": false, "bogus": 1}/' 'station_tests\[0\]: unknown key "bogus"'
bad station-tests-fails-not-bool '0,/"fails": false/s//"fails": 0/' 'station_tests\[0\].fails: not true or false'
bad station-tests-cause-of-a-pass '0,/"fails": false}/s//"fails": false, "cause": "x"}/' 'station_tests\[0\].cause: given for a station that passes'
bad station-tests-chi2-negative '0,/"chi2": /s//"chi2": -/' 'station_tests\[0\].chi2: not a number >= 0'
bad station-tests-missing-cause '0,/"fails": false/s//"fails": true/' 'station_tests\[0\].cause: missing for a failing station'
bad rejected-stations-range 's/"rejected_stations": \[\]/"rejected_stations": [-1]/' 'rejected_stations\[0\]: not an integer'
head -c 17000000 /dev/zero | tr '\0' ' ' > "$tmp/big.json"
t json-too-large 2 "$bin/acal-export" "$tmp/big.json" --format tf
has json-too-large-says "$tmp/err" "big.json: larger than 16 MiB"
rm -f "$tmp/big.json"
: > "$tmp/empty.json"
t json-empty 2 "$bin/acal-export" "$tmp/empty.json" --format tf
has json-empty-says "$tmp/err" "empty.json:1: not a JSON object"
# One name per choice (lib/lens.c): a name the library prints is accepted
# back, the aliases too, and a bad word is answered with the table's names
t names-sim-opencv 0 "$bin/acal-sim" --points 9 --motions large --seed 5 --opencv-coeffs -0.1,0.05,0.001,0.001,0 -o "$tmp/cvn.acal"
t names-calibrate-printed-model 0 "$bin/acal-calibrate" "$tmp/cvn.acal" --lens opencv --model opencv-k1 -o "$tmp/cvn.json"
has names-calibrate-printed-model-json "$tmp/cvn.json" '"model": "opencv-k1"'
t names-calibrate-result-read-back 0 "$bin/acal-calibrate" "$tmp/cvn.acal" --lens opencv --model k1 --truth "$tmp/cvn.json"
t names-calibrate-other-lens 2 "$bin/acal-calibrate" "$tmp/cvn.acal" --model opencv-k1
has names-calibrate-other-lens-says "$tmp/err" "needs --lens opencv"
t names-calibrate-bad-model 2 "$bin/acal-calibrate" "$tmp/cvn.acal" --lens opencv --model radial
has names-calibrate-bad-model-says "$tmp/err" "needs --lens paper"
t names-calibrate-unknown-model 2 "$bin/acal-calibrate" "$tmp/cvn.acal" --lens opencv --model fancy
has names-calibrate-unknown-model-lists "$tmp/err" "expects auto, none, opencv-k1, opencv-k1k2, opencv-k1k2p1p2, opencv, k1, k1k2, k1k2p1p2 or full (--lens opencv), not 'fancy'"
t names-calibrate-bad-lens 2 "$bin/acal-calibrate" "$tmp/cvn.acal" --lens fisheye
has names-calibrate-bad-lens-lists "$tmp/err" "--lens expects paper or opencv, not 'fisheye'"
for m in none radial radial+tangential full; do t "names-mc-model-$m" 0 "$bin/acal-mc" --runs 1 --points 4 --model "$m"; done
for m in none opencv-k1 k1 opencv-k1k2 k1k2 opencv-k1k2p1p2 k1k2p1p2 opencv full; do
  t "names-mc-opencv-model-$m" 0 "$bin/acal-mc" --runs 1 --points 4 --lens opencv --model "$m"
done
t names-mc-bad-model 2 "$bin/acal-mc" --model opencv-k1
has names-mc-bad-model-says "$tmp/err" "--model opencv-k1 needs --lens opencv"
t names-sim-bad-mount 2 "$bin/acal-sim" --mount eye-on-hand
has names-sim-bad-mount-lists "$tmp/err" "--mount expects eye-in-hand or eye-to-hand, not 'eye-on-hand'"
t names-sim-distortion-printed 0 "$bin/acal-sim" --points 3 --distortion radial+tangential -o /dev/null
t names-sim-bad-distortion 2 "$bin/acal-sim" --distortion M3
has names-sim-bad-distortion-lists "$tmp/err" "--distortion expects M0, M1, M2, none, radial, radial+tangential or full"
# Cross-validation (--cross-validate K): station j in fold j mod K, each
# fold's pixels predicted from a calibration on the others.  With image
# noise sigma alone (no robot noise) a held-out 2-D error is the measurement's
# noise (E|e|^2 = 2 sigma^2) plus the prediction's; by the average leverage of
# a least-squares fit, m/n, on (K-1)/K of the data, the expected rms is
# sqrt(2) sigma sqrt(1 + m/n K/(K-1)), and over N errors the rms has a
# relative sd of 1/(2 sqrt N): the band is 4 of those.  The fit's rms
# (sqrt(2) sigma sqrt(1 - m/n)) lies below.
"$bin/acal-sim" --motions large --points 8 --noise 0.5 --robot-noise-t 0 --robot-noise-r 0 --seed 1 -o "$tmp/xv.acal" >/dev/null 2>&1
t xval-sim 0 "$bin/acal-calibrate" "$tmp/xv.acal" --cross-validate 5 -o "$tmp/xv.json"
has xval-sim-block "$tmp/out" "^cross-validation, 5 folds (station j in fold j mod 5)"
has xval-sim-station-line "$tmp/out" "^  *4  *4  *[0-9]"
if /usr/bin/python3 - "$tmp/xv.json" "$tmp/out" <<'PY' >"$tmp/xvband" 2>&1
import json, re, sys
r = json.load(open(sys.argv[1])); x = r["cross_validation"]
n, m = map(int, re.search(r"n = (\d+), m = (\d+)", open(sys.argv[2]).read()).groups())
K, N, sigma = 5, x["obs"], 0.5
want = 2 ** 0.5 * sigma * (1 + m / n * K / (K - 1)) ** 0.5
band = 4 * want / (2 * N ** 0.5)
print(f"held-out rms {x['rms_px']:.4f} px, expected {want:.4f} +- {band:.4f}, fit {r['rms_px_2d']:.4f}")
assert x["folds"] == K and not x["failed_folds"] and N == r["observations"] and len(x["per_station"]) > 100
assert x["rms_px"] >= r["rms_px_2d"] and abs(x["rms_px"] - want) <= band
assert sum(s["obs"] for s in x["per_station"]) == N and all(s["fold"] == s["station"] % K for s in x["per_station"])
PY
then echo "PASS cli/xval-sim-band: $(cat "$tmp/xvband")"; else echo "FAIL cli/xval-sim-band: $(tail -2 "$tmp/xvband")"; fi
for k in 0 1 x 500; do
  t "xval-bad-k-$k" 2 "$bin/acal-calibrate" "$tmp/xv.acal" --cross-validate $k
  has "xval-bad-k-$k-names" "$tmp/err" "--cross-validate"
done
"$bin/acal-sim" --motions minimal --points 8 --seed 1 -o "$tmp/xvmin.acal" >/dev/null 2>&1
t xval-more-folds-than-stations 2 "$bin/acal-calibrate" "$tmp/xvmin.acal" --cross-validate 9
has xval-more-folds-than-stations-says "$tmp/err" "--cross-validate 9: more folds than the 8 stations"
# the minimal set has the 5 translations the closed-form start needs: no fold
# without some of them starts, and the main calibration's status stays 0
t xval-failed-folds 0 "$bin/acal-calibrate" "$tmp/xvmin.acal" --closed-form-start --cross-validate 2 -o "$tmp/xvmin.json"
has xval-failed-fold-named "$tmp/out" "^  fold 1 failed: too few pure translations"
has xval-failed-fold-json "$tmp/xvmin.json" '"failed_folds": \[{"fold": 0, "error": "too few pure translations'
t xval-failed-folds-read-back 0 "$bin/acal-export" "$tmp/xvmin.json" --format tf -o "$tmp/rt.out"
# the real sets, eye-in-hand and eye-to-hand: a line per station; KUKA's
# held-out rms as measured (docs/results.md: 2.79 px)
for d in rwhe-kuka1 ic-10x10 ic-charuco; do
  if [ -f "$data/$d/session.acal" ]; then
    t "xval-$d" 0 "$bin/acal-calibrate" "$data/$d/session.acal" --cross-validate 5 -o "$tmp/xv-$d.json"
    has "xval-$d-station-lines" "$tmp/out" "^  *14  *4  *[0-9][0-9]*  *[0-9.]*  *[0-9.]*"
    has "xval-$d-overall" "$tmp/out" "^  all  *[0-9]"
  else
    echo "FAIL cli/xval-$d: shared data not found at $data"
  fi
done
if [ -f "$tmp/xv-rwhe-kuka1.json" ] && /usr/bin/python3 -c 'import json,sys; x=json.load(open(sys.argv[1]))["cross_validation"]; assert 2.7 < x["rms_px"] < 2.9 and x["unpredicted_obs"] == 0, x["rms_px"]' "$tmp/xv-rwhe-kuka1.json" 2>"$tmp/xvk"; then
  echo "PASS cli/xval-kuka-figure"; else echo "FAIL cli/xval-kuka-figure: $(tail -1 "$tmp/xvk")"; fi
# acal-validate: a result's prediction of a recording from its robot poses.
# On the recording it was calibrated on it reproduces the fit's residuals (the
# predictor is the one of the residuals); on a new recording of the same cell
# (the other half of the stations, image noise 0.5 px alone) the 2-D rms is
# sqrt(2) 0.5 = 0.707 px and a little more (the band of xval-sim-band).
t validate-help 0 "$bin/acal-validate" --help
has validate-help-text "$tmp/out" "usage: acal-validate RESULT.json SESSION"
for r in rt:rt rt-e2h:rt-e2h; do
  j=${r%%:*} s=${r#*:}
  t "validate-$j-in-sample" 0 "$bin/acal-validate" "$tmp/$j.json" "$tmp/$s.acal"
  if /usr/bin/python3 -c 'import json,re,sys; r=json.load(open(sys.argv[1])); a=float(re.search(r"^  all +\d+ +([0-9.]+)", open(sys.argv[2]).read(), re.M).group(1)); print(a, r["rms_px_2d"]); assert abs(a - r["rms_px_2d"]) < 1e-3 + 1e-3 * a' "$tmp/$j.json" "$tmp/out" >"$tmp/vin" 2>&1
  then echo "PASS cli/validate-$j-is-the-fit: $(cat "$tmp/vin")"; else echo "FAIL cli/validate-$j-is-the-fit: $(tail -1 "$tmp/vin")"; fi
done
for h in 0 1; do awk '($1=="pose"||$1=="obs"){if($2%2!=h)next;$2=int($2/2)}{print}' h=$h "$tmp/xv.acal" > "$tmp/xv-h$h.acal"; done
t validate-half-calibrates 0 "$bin/acal-calibrate" "$tmp/xv-h0.acal" -o "$tmp/xv-h0.json"
t validate-new-recording 0 "$bin/acal-validate" "$tmp/xv-h0.json" "$tmp/xv-h1.acal"
has validate-station-lines "$tmp/out" "^  *3  *-  *[0-9]"
if /usr/bin/python3 -c 'import re,sys; a=float(re.search(r"^  all +\d+ +([0-9.]+)", open(sys.argv[1]).read(), re.M).group(1)); print(a); assert 0.69 < a < 0.76' "$tmp/out" >"$tmp/vnew" 2>&1
then echo "PASS cli/validate-new-recording-rms: $(cat "$tmp/vnew") px"; else echo "FAIL cli/validate-new-recording-rms: $(tail -1 "$tmp/vnew")"; fi
t validate-check-passes 0 "$bin/acal-validate" "$tmp/xv-h0.json" "$tmp/xv-h1.acal" --max-rms-px 1
t validate-check-fails 1 "$bin/acal-validate" "$tmp/xv-h0.json" "$tmp/xv-h1.acal" --max-rms-px 0.5
has validate-check-fails-says "$tmp/err" "rms 0.7[0-9]* px is above --max-rms-px 0.5"
t validate-bad-max 2 "$bin/acal-validate" "$tmp/xv-h0.json" "$tmp/xv-h1.acal" --max-rms-px x
has validate-bad-max-names "$tmp/err" "max-rms-px"
t validate-dropped-point 0 "$bin/acal-validate" "$tmp/rt-drop.json" "$tmp/rt-drop.acal"
has validate-dropped-point-named "$tmp/out" "not predicted: 1 observations of points 8 (not in the result)"
t validate-mount-mismatch 2 "$bin/acal-validate" "$tmp/rt.json" "$tmp/rt-e2h.acal"
has validate-mount-mismatch-says "$tmp/err" "rt.json is eye-in-hand, .*rt-e2h.acal eye-to-hand"
sed '/"points_base"/d' "$tmp/rt-truth.json" > "$tmp/nobase.json"
t validate-no-user-points 2 "$bin/acal-validate" "$tmp/nobase.json" "$tmp/rt.acal"
has validate-no-user-points-says "$tmp/err" "has no points in the frame they are fixed in"
t validate-no-session 2 "$bin/acal-validate" "$tmp/rt.json"
# A point dropped (--min-views) before a target's points renumbers them: they
# keep their target coordinates (KUKA's board on ids 1..476, a free point 0
# seen once): the fit is the one without the free point.
if [ -f "$data/rwhe-kuka1/session.acal" ]; then
  awk '{print} END{print "target 0 board"; for(r=0;r<17;r++)for(c=0;c<28;c++) print "tpoint 0", r*28+c, c*20, r*20, 0}' "$data/rwhe-kuka1/session.acal" > "$tmp/kt.acal"
  awk '$1=="obs"{$3=$3+1} {print} END{print "obs 0 0 500 500"; print "target 0 board"; for(r=0;r<17;r++)for(c=0;c<28;c++) print "tpoint 0", r*28+c+1, c*20, r*20, 0}' "$data/rwhe-kuka1/session.acal" > "$tmp/kt-shift.acal"
  t target-renumbered-calibrates 0 "$bin/acal-calibrate" "$tmp/kt-shift.acal" --model full
  grep "refinement" "$tmp/out" | sed 's/.*rms/rms/' > "$tmp/kt-shift.rms"
  t target-calibrates 0 "$bin/acal-calibrate" "$tmp/kt.acal" --model full
  grep "refinement" "$tmp/out" | sed 's/.*rms/rms/' > "$tmp/kt.rms"
  if [ -s "$tmp/kt.rms" ] && cmp -s "$tmp/kt.rms" "$tmp/kt-shift.rms"; then echo "PASS cli/target-renumbered-same-fit: $(cat "$tmp/kt.rms")"
  else echo "FAIL cli/target-renumbered-same-fit: $(cat "$tmp/kt-shift.rms") against $(cat "$tmp/kt.rms")"; fi
else
  echo "FAIL cli/target-renumbered: shared data not found at $data"
fi
