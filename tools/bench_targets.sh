#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The board as a target (make bench): rwhe-kuka1's whole calibration with its
# 476 corners as free points against the same with the board as a target
# (the joint estimate, and the decoupled one), best of 5 runs each in the same
# invocation; ratios, not times, compare machines.
# usage: bench_targets.sh BIN DATA
bin=${1:-build/bin} data=${2:-../shared/data}
s=$data/rwhe-kuka1/session.acal
[ -f "$s" ] || { echo "bench_targets: $s not found"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
awk 'NR==1{print; print "target 0 chessboard"; for(i=0;i<476;i++) printf "tpoint 0 %d %d %d 0\n", i, (i%28)*20, int(i/28)*20; next}{print}' \
  "$s" > "$tmp/board.acal"
best() { # best wall time of 5 runs of acal-calibrate "$@", s
  b=
  for k in 1 2 3 4 5; do
    t0=$(date +%s.%N); "$bin/acal-calibrate" "$@" > /dev/null 2>&1 || { echo fail; return; }; t1=$(date +%s.%N)
    b=$(echo "$t0 $t1 $b" | awk '{d = $2 - $1; if ($3 == "" || d < $3) print d; else print $3}')
  done
  echo "$b"
}
free=$(best "$s")
joint=$(best "$tmp/board.acal")
dec=$(best "$tmp/board.acal" --decoupled --lens opencv --model opencv)
echo "$free $joint $dec" | awk '{printf "rwhe-kuka1 whole calibration: free points %.3f s, board as target %.3f s (%.2fx), decoupled with OpenCV'"'"'s lens %.3f s (%.2fx)\n", $1, $2, $2 / $1, $3, $3 / $1}'
