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
echo "paper: Fig. 5 ($runs runs per point)" >&2
for n in 0.1 0.25 0.5 0.75 1.0 1.25; do
  "$bin/acal-mc" --runs "$runs" --motions large --distortion M1 --noise "$n" --fig5 --tsv >> "$work/results.tsv"
done
echo "paper: Table II ($runs runs)" >&2
"$bin/acal-mc" --runs "$runs" --motions initial --planned --tsv >> "$work/results.tsv"
/usr/bin/python3 tools/paper.py "$work/results.tsv" "$out" "$runs"
