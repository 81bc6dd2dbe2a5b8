#!/bin/sh
# The tools under valgrind memcheck on a few sessions: no invalid access, no
# uninitialised use, no leak.
bin=$1
data=${ACAL_DATA:-../shared/data}
if ! command -v valgrind >/dev/null 2>&1; then echo "FAIL valgrind: valgrind not installed (make deps)"; exit 1; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
vg() { # name command...
  name=$1; shift
  if valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?; [ "$rc" != 99 ]; then
    echo "PASS valgrind/$name"
  else
    echo "FAIL valgrind/$name: $(head -c 600 "$tmp/err")"
  fi
}
vg sim "$bin/acal-sim" --points 5 --motions large --outliers 0.03 -o "$tmp/s.acal" --truth "$tmp/t.json"
vg calibrate "$bin/acal-calibrate" "$tmp/s.acal" --truth "$tmp/t.json" -o "$tmp/r.json"
vg calibrate-robust "$bin/acal-calibrate" "$tmp/s.acal" --loss cauchy --reject-outliers --json
printf 'acal-session 1\nimage 640 480\npose 0 0 0 0 1 0 0 0\nobs 0 0 1 x\n' > "$tmp/bad.acal"
vg calibrate-bad-input "$bin/acal-calibrate" "$tmp/bad.acal"
vg mc "$bin/acal-mc" --runs 3
printf 'p[0.1, 0.2, 0.3, 0, 0, 1.5]\n1 2 nan 0 0 0\n0.4, 0.2, 0.3, 0.1, 0, 0\n' > "$tmp/ur.txt"
vg poses-bad-input "$bin/acal-poses" --pose-format ur --units m "$tmp/ur.txt"
if [ -f "$data/ic-10x10/cal_data.yaml" ]; then
  vg poses-ic-yaml "$bin/acal-poses" --pose-format ic-yaml --units m "$data/ic-10x10"
  awk '$1 != "obs" || $3 != 7 || $2 == 0' "$data/rwhe-kuka1/session-30pts.acal" > "$tmp/once.acal"
  vg calibrate-min-views "$bin/acal-calibrate" "$tmp/once.acal" --json
fi
if [ -f "$data/rwhe-kuka1/session-30pts.acal" ]; then
  vg calibrate-kuka30 "$bin/acal-calibrate" "$data/rwhe-kuka1/session-30pts.acal"
else
  echo "FAIL valgrind/calibrate-kuka30: shared data not found at $data"
fi
