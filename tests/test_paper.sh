#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make paper, reduced (20 runs per entry): the report and its plots are made.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if ! /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  echo "FAIL paper/reduced: /usr/bin/python3 with matplotlib not found (Debian: python3-matplotlib; make deps)"; exit 1
fi
if ! sh tools/paper.sh 20 "$tmp" > "$tmp/log" 2>&1; then echo "FAIL paper/reduced: $(tail -5 "$tmp/log")"; exit 1; fi
for f in results.md img/fig4-identification.png img/table2-planning.png img/fig5-reconstruction.png; do
  if [ -s "$tmp/$f" ]; then echo "PASS paper/reduced-$f"; else echo "FAIL paper/reduced-$f: missing or empty"; fi
done
for s in "Table I" "Fig. 4" "OpenCV's lens through the active procedure" "Table II" "Fig. 5" "Command:"; do
  if grep -q "$s" "$tmp/results.md"; then echo "PASS paper/reduced-has-$(echo "$s" | tr ' ' _)"; else echo "FAIL paper/reduced: no '$s' in results.md"; fi
done
# activecal beats the modified Tsai method at 0.5 px (30 runs)
line=$(build/bin/acal-mc --runs 30 --motions large --distortion M1 --noise 0.5 --fig5 --tsv)
if echo "$line" | awk '{exit !($3 < $5 && $4 < $6)}'; then echo "PASS paper/fig5-activecal-beats-tsai-at-0.5px: $line" | tr '\t' ' ';
else echo "FAIL paper/fig5-activecal-beats-tsai-at-0.5px: $line" | tr '\t' ' '; fi
# identification after the active procedure (the grid planner), where the noise is 20% of the
# distortion (M1 6.6 px radial, M2 2.3 px tangential), 100 runs; 1000 runs give
# 98.0% (M1) and 98.5% (M2), so 93% fails only for a real loss of power (the
# 3-level plan of before gives 85% for M2).  M0 at 0.05 px: robot noise
# dominates, where the F-test gives 85% and the station-clustered test 97%.
for bdn in "build M1 1.3" "build M2 0.46" "build-float M2 0.46" "build M0 0.05"; do
  set -- $bdn
  line=$($1/bin/acal-mc --runs 100 --distortion $2 --noise $3 --identify --active --planner grid --tsv)
  if echo "$line" | awk '{exit !($8 >= 0.93)}'; then echo "PASS paper/identify-active-$1-$2-$3px: $line" | tr '\t' ' ';
  else echo "FAIL paper/identify-active-$1-$2-$3px (want >= 93% of 100): $line" | tr '\t' ' '; fi
done
# the same with the optimal planner (the default, 13 + 77 stations in two plans:
# docs/planning.md): M1 at 1.3 px, 99% of these 100 runs in both builds (98.2%
# of 400), 93% with one plan from the initial calibration (--replan-after 0)
for b in build build-float; do
  line=$($b/bin/acal-mc --runs 100 --distortion M1 --noise 1.3 --identify --active --tsv)
  if echo "$line" | awk '{exit !($8 >= 0.96)}'; then echo "PASS paper/identify-active-optimal-$b-M1-1.3px: $line" | tr '\t' ' ';
  else echo "FAIL paper/identify-active-optimal-$b-M1-1.3px (want >= 96% of 100): $line" | tr '\t' ' '; fi
done
# k3 with the procedure planned for it (--identify-k3: 256 stations, 4 px
# margin, the criterion on k3, the robot-noise Wald test) at 0.18 px, 20% of
# its term: 98.1% of 1000 runs (double), 97.7% of 600 (float); these 100: 99%
# and 97%, so 95% fails only for a real loss of power (the default plan: 12%)
for b in build build-float; do
  line=$($b/bin/acal-mc --runs 100 --opencv-coeffs -0.0252,-0.0387,0.00198,-0.00148,-0.0594 --noise 0.18 --identify --active --identify-k3 --tsv)
  if echo "$line" | awk '{exit !($10 >= 0.95)}'; then echo "PASS paper/identify-k3-planned-$b-0.18px: $line" | tr '\t' ' ';
  else echo "FAIL paper/identify-k3-planned-$b-0.18px (want >= 95% of 100): $line" | tr '\t' ' '; fi
done
# OpenCV's lens through the active procedure, noise 20% of the term the lens
# adds (docs/results.md): k1 k2 at 0.25 px (98.5% of 1000 runs), the
# tangential pair at 0.135 px (98.0% of 200); k3 is not identified there (31%)
for bcn in "build -0.0252,-0.0387,0,0,0 0.25" "build -0.0252,-0.0387,0.00198,-0.00148,0 0.135" "build-float -0.0252,-0.0387,0.00198,-0.00148,0 0.135"; do
  set -- $bcn
  line=$($1/bin/acal-mc --runs 100 --opencv-coeffs $2 --noise $3 --identify --active --planner grid --tsv)
  if echo "$line" | awk '{exit !($10 >= 0.93)}'; then echo "PASS paper/identify-active-opencv-$1-$3px: $line" | tr '\t' ' ';
  else echo "FAIL paper/identify-active-opencv-$1-$3px (want >= 93% of 100): $line" | tr '\t' ' '; fi
done
