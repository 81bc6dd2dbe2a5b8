#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# docs/img/planning.tsv and docs/img/planning.png (docs/planning.md): the
# final sigmas of the active procedure against its stations, for the grid
# planner (1..5 depth levels) and the optimal planner (its budget).
# usage: tools/planning.sh [RUNS]   (default 20 a point; double build in build/)
runs=${1:-20}
bin=build/bin
out=docs/img/planning.tsv
[ -x "$bin/acal-mc" ] || { echo "tools/planning.sh: build first (make)" >&2; exit 1; }
: > "$out"
for l in 1 2 3 4 5; do
  "$bin/acal-mc" --active --planner grid --levels $l --distortion M1 --runs "$runs" --seed 1001 --tsv >> "$out" || exit 1
done
for n in 17 37 57 77 97 127; do
  "$bin/acal-mc" --active --max-stations $n --distortion M1 --runs "$runs" --seed 1001 --tsv >> "$out" || exit 1
done
/usr/bin/python3 tools/planning_plot.py "$out" docs/img/planning.png
