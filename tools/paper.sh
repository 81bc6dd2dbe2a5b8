#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make paper: reproduce Sec. IV of the paper with the simulated cell and write
# docs/results.md with PNG plots (tools/paper.py, matplotlib).
# usage: tools/paper.sh [RUNS] [OUTDIR]   (defaults 1000, docs)
set -e
runs=${1:-1000}
out=${2:-docs}
bin=build/bin
work=build/paper
mkdir -p "$work" "$out/img"
: > "$work/results.tsv"
echo "paper: Table I ($runs runs per model)" >&2
for m in none radial full; do
  "$bin/acal-mc" --runs "$runs" --motions large --distortion M0 --model "$m" --tsv >> "$work/results.tsv"
done
"$bin/acal-mc" --runs "$runs" --motions large --distortion M0 --model none --station-sigma --tsv | sed 's/^table1/table1s/' >> "$work/results.tsv"
echo "paper: Fig. 4 ($runs runs per point)" >&2
for d in M0 M1 M2; do
  for n in 0.1 0.25 0.5 0.75 1.0 1.25; do
    "$bin/acal-mc" --runs "$runs" --motions large --distortion "$d" --noise "$n" --identify --tsv >> "$work/results.tsv"
  done
done
echo "paper: Fig. 4 through the active procedure ($runs runs per point)" >&2
set -- "M0 0.05" "M0 0.1" "M0 0.5" "M0 1.0" "M1 0.1" "M1 0.25" "M1 0.5" "M1 1.0" "M1 1.3" "M2 0.1" "M2 0.25" "M2 0.35" "M2 0.46"
for dn in "$@"; do
  set -- $dn
  "$bin/acal-mc" --runs "$runs" --distortion "$1" --noise "$2" --identify --active --planner grid --tsv >> "$work/results.tsv"
done
echo "paper: the same with the paper's F-test ($runs runs per point)" >&2
for dn in "M0 0.05" "M0 0.1" "M0 0.5" "M1 0.1" "M1 0.25" "M1 1.3" "M2 0.35" "M2 0.46"; do
  set -- $dn
  "$bin/acal-mc" --runs "$runs" --distortion "$1" --noise "$2" --identify --active --planner grid --gm-sigma --tsv | sed 's/^identify-active/identify-active-gm/' >> "$work/results.tsv"
done
echo "paper: the same with fewer plan levels ($runs runs per point)" >&2
for l in 3 4; do
  for n in 0.4 0.46; do
    "$bin/acal-mc" --runs "$runs" --distortion M2 --noise "$n" --identify --active --planner grid --levels "$l" --tsv | sed "s/^identify-active/identify-active-L$l/" >> "$work/results.tsv"
  done
done
echo "paper: Fig. 4 for OpenCV's lens through the active procedure ($runs runs per point)" >&2
# the lenses of docs/results.md: each adds one term to the one before (radial
# terms 6.6 px at the image corner as M1's, the tangential 2.3 px as M2's)
cv1=-0.0252,0,0,0,0 cv2=-0.0252,-0.0387,0,0,0 cv3=-0.0252,-0.0387,0.00198,-0.00148,0 cv4=-0.0252,-0.0387,0.00198,-0.00148,-0.0594
for ln in "0,0,0,0,0 0.1" "0,0,0,0,0 0.5" "$cv1 0.1" "$cv1 0.39" "$cv1 1" "$cv2 0.1" "$cv2 0.25" "$cv2 0.5" \
          "$cv3 0.05" "$cv3 0.135" "$cv3 0.25" "$cv4 0.05" "$cv4 0.18"; do
  set -- $ln
  "$bin/acal-mc" --runs "$runs" --opencv-coeffs "$1" --noise "$2" --identify --active --planner grid --tsv >> "$work/results.tsv"
done
# why the k3 lens falls short: without robot noise, with the F-test
for n in 0.05 0.18; do
  "$bin/acal-mc" --runs "$runs" --opencv-coeffs "$cv4" --noise $n --robot-noise-t 0 --robot-noise-r 0 --identify --active --planner grid --tsv |
    sed 's/^identify-active-opencv/identify-active-opencv-norobot/' >> "$work/results.tsv"
done
"$bin/acal-mc" --runs "$runs" --opencv-coeffs "$cv4" --noise 0.18 --identify --active --planner grid --gm-sigma --tsv |
  sed 's/^identify-active-opencv/identify-active-opencv-gm/' >> "$work/results.tsv"
for k3 in -0.119 -0.178; do # k3 twice and three times as large
  "$bin/acal-mc" --runs "$runs" --opencv-coeffs -0.0252,-0.0387,0.00198,-0.00148,$k3 --noise 0.18 --identify --active --planner grid --tsv |
    sed "s/^identify-active-opencv/identify-active-opencv-k3=$k3/" >> "$work/results.tsv"
done
# the procedure planned for k3 (acal-mc --identify-k3: the criterion on k3,
# points 4 px inside the image, 256 stations, robot-noise sigmas), on the k3
# lens and on the lens without k3 (a false k3 would show there)
for ln in "$cv4 0.18" "$cv4 0.05" "$cv3 0.135"; do
  set -- $ln
  "$bin/acal-mc" --runs "$runs" --opencv-coeffs "$1" --noise "$2" --identify --active --identify-k3 --tsv |
    sed 's/^identify-active-opencv/identify-active-opencv-k3plan/' >> "$work/results.tsv"
done
echo "paper: Fig. 5 ($runs runs per point)" >&2
for n in 0.1 0.25 0.5 0.75 1.0 1.25; do
  "$bin/acal-mc" --runs "$runs" --motions large --distortion M1 --noise "$n" --fig5 --tsv >> "$work/results.tsv"
done
echo "paper: Table II ($runs runs)" >&2
"$bin/acal-mc" --runs "$runs" --motions initial --planned --tsv >> "$work/results.tsv"
/usr/bin/python3 tools/paper.py "$work/results.tsv" "$out" "$runs"
