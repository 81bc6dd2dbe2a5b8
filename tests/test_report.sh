#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-report renders a simulated session's report: the page and every plot,
# not empty; the real KUKA session (14 280 observations) as a binned residual
# field, the real eye-to-hand ic-charuco session in its frames (camera -> base).
bin=${1:-build/bin}
data=${ACAL_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin/acal-sim" --points 10 --motions large --distortion M1 --outliers 0.03 --seed 8 -o "$tmp/s.acal"
"$bin/acal-calibrate" "$tmp/s.acal" --loss cauchy --reject-outliers -o "$tmp/r.json" >/dev/null 2>&1
if ! "$bin/acal-report" "$tmp/s.acal" "$tmp/r.json" -o "$tmp/rep" > "$tmp/log" 2>&1; then echo "FAIL report/render: $(tail -3 "$tmp/log")"; exit 1; fi
for f in report.md residuals.png residual_field.png histogram.png stations.png coverage.png parameters.png ftest.png residuals.tsv; do
  if [ -s "$tmp/rep/$f" ]; then echo "PASS report/$f"; else echo "FAIL report/$f: missing or empty"; fi
done
if grep -q "rejected as outliers" "$tmp/rep/report.md" && grep -q "F-test" "$tmp/rep/report.md"; then echo "PASS report/page-content"; else echo "FAIL report/page-content"; fi
if "$bin/acal-report" "$tmp/s.acal" 2>/dev/null; then echo "FAIL report/usage"; else echo "PASS report/usage"; fi
if grep -q "^Residual vectors:" "$tmp/rep/report.md" && grep -q "Mount \*\*eye-in-hand" "$tmp/rep/report.md"; then
  echo "PASS report/small-session-arrows"; else echo "FAIL report/small-session-arrows: the page does not show single arrows or the mount"; fi
# real sessions: name (dir), session, then what the page must say
real() {
  if [ ! -f "$data/$1/session.acal" ]; then echo "FAIL report/$1: shared data not found at $data/$1"; return; fi
  if ! "$bin/acal-calibrate" "$data/$1/session.acal" -o "$tmp/$1.json" >/dev/null 2>"$tmp/err"; then echo "FAIL report/$1: acal-calibrate: $(tail -1 "$tmp/err")"; return; fi
  if ! "$bin/acal-report" "$data/$1/session.acal" "$tmp/$1.json" -o "$tmp/$1" >"$tmp/log" 2>&1; then echo "FAIL report/$1: $(tail -3 "$tmp/log")"; return; fi
  if grep -q "$2" "$tmp/$1/report.md" && [ -s "$tmp/$1/histogram.png" ] && [ -s "$tmp/$1/residual_field.png" ]; then echo "PASS report/$1: $3"
  else echo "FAIL report/$1: report.md lacks '$2' or a plot"; fi
}
real rwhe-kuka1 "observations: the residuals are shown as the mean vector per image cell" "binned residual field and histogram for 14280 observations"
real ic-charuco "Mount \*\*eye-to-hand\*\*: a camera fixed in the cell. The transform is camera -> base" "eye-to-hand page in camera -> base"
# the cross-validation's section: its overall line and a row per station
if [ -f "$data/ic-charuco/session.acal" ] && "$bin/acal-calibrate" "$data/ic-charuco/session.acal" --cross-validate 5 -o "$tmp/xv.json" >/dev/null 2>&1 &&
   "$bin/acal-report" "$data/ic-charuco/session.acal" "$tmp/xv.json" -o "$tmp/xv" >"$tmp/log" 2>&1 &&
   grep -q "^5 folds (station j in fold j mod 5).* Held out, over 290 observations: rms [0-9.]* px" "$tmp/xv/report.md" &&
   grep -q "^| 14 | 4 | [0-9]* | " "$tmp/xv/report.md"; then echo "PASS report/cross-validation"
else echo "FAIL report/cross-validation: no section, or no row of station 14 ($(tail -2 "$tmp/log"))"; fi
# a session with its board as a target: the targets' section, its row with the frame and sigmas
if [ -f "$data/ic-charuco/session.acal" ] &&
   awk 'NR==1{print; print "target 0 charuco"; for(i=0;i<24;i++) printf "tpoint 0 %d %g %g 0\n", i, (i%4+1)*36.195, (int(i/4)+1)*36.195; next}{print}' \
     "$data/ic-charuco/session.acal" > "$tmp/board.acal" &&
   "$bin/acal-calibrate" "$tmp/board.acal" --target-scale free -o "$tmp/board.json" >/dev/null 2>&1 &&
   "$bin/acal-report" "$tmp/board.acal" "$tmp/board.json" -o "$tmp/board" >"$tmp/log" 2>&1 &&
   grep -q "^## Targets" "$tmp/board/report.md" &&
   grep -q "^| 0 charuco | gripper | 24 | [-0-9. ]* | [0-9.e -]* | [0-9.e -]* | [0-9.]* +- [0-9.]* |" "$tmp/board/report.md"; then
  echo "PASS report/targets"
else echo "FAIL report/targets: no targets' section or row ($(tail -2 "$tmp/log"; grep -A5 '## Targets' "$tmp/board/report.md" 2>/dev/null))"; fi
