#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-report renders a simulated session's report: the page and every plot,
# not empty.
bin=${1:-build/bin}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin/acal-sim" --points 10 --motions large --distortion M1 --outliers 0.03 --seed 8 -o "$tmp/s.acal"
"$bin/acal-calibrate" "$tmp/s.acal" --loss cauchy --reject-outliers -o "$tmp/r.json" >/dev/null 2>&1
if ! "$bin/acal-report" "$tmp/s.acal" "$tmp/r.json" -o "$tmp/rep" > "$tmp/log" 2>&1; then echo "FAIL report/render: $(tail -3 "$tmp/log")"; exit 1; fi
for f in report.md residuals.png stations.png coverage.png parameters.png ftest.png residuals.tsv; do
  if [ -s "$tmp/rep/$f" ]; then echo "PASS report/$f"; else echo "FAIL report/$f: missing or empty"; fi
done
if grep -q "rejected as outliers" "$tmp/rep/report.md" && grep -q "F-test" "$tmp/rep/report.md"; then echo "PASS report/page-content"; else echo "FAIL report/page-content"; fi
if "$bin/acal-report" "$tmp/s.acal" 2>/dev/null; then echo "FAIL report/usage"; else echo "PASS report/usage"; fi
