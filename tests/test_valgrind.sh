#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The tools under valgrind memcheck on a few sessions: no invalid access, no
# uninitialised use, no leak, and the exit status the tool's contract gives.
# A tool killed by a signal (abort, segfault) or exiting otherwise fails.
bin=$1
data=${ACAL_DATA:-../shared/data}
if ! command -v valgrind >/dev/null 2>&1; then echo "FAIL valgrind: valgrind not installed (make deps)"; exit 1; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# verdict expected-status command...: prints nothing when the run is clean.
# valgrind's own messages go to their own log, so any line there is an error
# (-q leaves only errors, leaks and fatal-signal reports).
verdict() {
  want=$1; shift
  rm -f "$tmp/vg.log"
  valgrind -q --log-file="$tmp/vg.log" --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect \
    "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?
  if [ "$rc" = 99 ]; then echo "valgrind found errors: $(head -c 600 "$tmp/vg.log")"
  elif [ "$rc" -gt 128 ]; then echo "killed by signal $((rc - 128)): $(head -c 300 "$tmp/vg.log") $(tail -c 300 "$tmp/err")"
  elif [ "$rc" != "$want" ]; then echo "exit status $rc, want $want: $(tail -c 300 "$tmp/err")"
  elif [ -s "$tmp/vg.log" ]; then echo "valgrind reported: $(head -c 600 "$tmp/vg.log")"
  fi
}
vg() { # name expected-status command...
  name=$1; shift
  why=$(verdict "$@")
  if [ -z "$why" ]; then echo "PASS valgrind/$name"; else echo "FAIL valgrind/$name: $why"; fi
}
# the check itself: a command that aborts must not pass
why=$(verdict 0 sh -c 'kill -ABRT $$')
if [ -n "$why" ]; then echo "PASS valgrind/an-abort-fails: $why"; else echo "FAIL valgrind/an-abort-fails: an aborting command passed"; fi
vg sim 0 "$bin/acal-sim" --points 5 --motions large --outliers 0.03 -o "$tmp/s.acal" --truth "$tmp/t.json"
vg calibrate 0 "$bin/acal-calibrate" "$tmp/s.acal" --truth "$tmp/t.json" -o "$tmp/r.json"
vg calibrate-robust 0 "$bin/acal-calibrate" "$tmp/s.acal" --loss cauchy --reject-outliers --json
printf 'acal-session 1\nimage 640 480\npose 0 0 0 0 1 0 0 0\nobs 0 0 1 x\n' > "$tmp/bad.acal"
vg calibrate-bad-input 2 "$bin/acal-calibrate" "$tmp/bad.acal"
vg mc 0 "$bin/acal-mc" --runs 3
printf 'p[0.1, 0.2, 0.3, 0, 0, 1.5]\n1 2 nan 0 0 0\n0.4, 0.2, 0.3, 0.1, 0, 0\n' > "$tmp/ur.txt"
vg poses-bad-input 2 "$bin/acal-poses" --pose-format ur --units m "$tmp/ur.txt"
if [ -f "$data/ic-10x10/cal_data.yaml" ]; then
  vg poses-ic-yaml 0 "$bin/acal-poses" --pose-format ic-yaml --units m "$data/ic-10x10"
  awk '$1 != "obs" || $3 != 7 || $2 == 0' "$data/rwhe-kuka1/session-30pts.acal" > "$tmp/once.acal"
  vg calibrate-min-views 0 "$bin/acal-calibrate" "$tmp/once.acal" --json
else
  echo "FAIL valgrind/real-data: $data/ic-10x10/cal_data.yaml not found (set ACAL_DATA)"
fi
if [ -f "$data/rwhe-kuka1/session-30pts.acal" ]; then
  vg calibrate-kuka30 0 "$bin/acal-calibrate" "$data/rwhe-kuka1/session-30pts.acal"
else
  echo "FAIL valgrind/calibrate-kuka30: shared data not found at $data"
fi
