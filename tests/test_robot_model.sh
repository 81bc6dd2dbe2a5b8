#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-calibrate --robot-model: on simulated sessions with robot-dominated
# noise (20 points, large motions, 0.1 px, 0.2 mm per flange axis) the
# hand-eye translation error is lower than the default estimate's, and the
# estimated corrections follow the simulated pose errors (acal-sim --truth's
# station_corrections); on a real set it calibrates, says its sigmas and
# noise, and its result reads back; bad values are refused with exit 2.
bin=$1 data=${ACAL_DATA:-../shared/data}
seeds=${SEEDS:-4}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for seed in $(seq 1 "$seeds"); do
  "$bin/acal-sim" --points 20 --motions large --noise 0.1 --robot-noise-t 0.2 --robot-noise-r 0 --robot-noise-axes all \
    --seed "$seed" -o "$tmp/s.acal" --truth "$tmp/t$seed.json" 2>/dev/null || echo "FAIL robot-model/sim: acal-sim seed $seed"
  "$bin/acal-calibrate" "$tmp/s.acal" -o "$tmp/a$seed.json" > /dev/null 2>&1 || echo "FAIL robot-model/sim: default seed $seed"
  "$bin/acal-calibrate" "$tmp/s.acal" --robot-model auto -o "$tmp/b$seed.json" > /dev/null 2>&1 ||
    echo "FAIL robot-model/sim: --robot-model auto seed $seed"
done
# rms hand-eye translation error of both, and each correction component's correlation with the truth (worst)
x=$(/usr/bin/python3 - "$tmp" "$seeds" <<'PY' 2>&1
import json, math, sys
d, n = sys.argv[1], int(sys.argv[2])
err = {'a': 0.0, 'b': 0.0}
worst = 1.0
for s in range(1, n + 1):
    t = json.load(open('%s/t%d.json' % (d, s)))
    for k in err:
        r = json.load(open('%s/%s%d.json' % (d, k, s)))
        err[k] += sum((r['hand_eye']['t'][i] - t['hand_eye']['t'][i]) ** 2 for i in range(3))
    r = json.load(open('%s/b%d.json' % (d, s)))
    assert r['sigma_kind'] == 'robot-model', r['sigma_kind']
    tru = {e['station']: e['t_mm'] for e in t['station_corrections']}
    est = [e for e in r['station_corrections'] if e['station'] > 0]
    for i in range(3):
        x = [e['t_mm'][i] for e in est]; y = [tru[e['station']][i] for e in est]
        mx, my = sum(x) / len(x), sum(y) / len(y)
        c = sum((p - mx) * (q - my) for p, q in zip(x, y)) / math.sqrt(sum((p - mx) ** 2 for p in x) * sum((q - my) ** 2 for q in y))
        worst = min(worst, c)
print('%.4f %.4f %.3f' % (math.sqrt(err['a'] / n), math.sqrt(err['b'] / n), worst))
PY
) || { echo "FAIL robot-model/sim: $x"; x="nan nan nan"; }
set -- $x
if awk -v a="$1" -v b="$2" 'BEGIN { exit !(b < 0.85 * a) }'; then
  echo "PASS robot-model/translation-error-lower: rms $2 mm against $1 mm by default ($seeds seeds)"
else echo "FAIL robot-model/translation-error-lower: rms $2 mm against $1 mm by default ($seeds seeds)"; fi
if awk -v c="$3" 'BEGIN { exit !(c > 0.5) }'; then
  echo "PASS robot-model/corrections-follow-pose-errors: worst correlation $3"
else echo "FAIL robot-model/corrections-follow-pose-errors: worst correlation $3"; fi
# a real set: calibrates, says so, reads back (the strict reader of --init)
s=$data/ic-charuco/session.acal
if [ ! -f "$s" ]; then echo "FAIL robot-model/real: $s not found (ACAL_DATA)"
elif "$bin/acal-calibrate" "$s" --robot-model 0.5,0.1 -o "$tmp/r.json" > "$tmp/out" 2> "$tmp/err" &&
  grep -q '"sigma_kind": "robot-model"' "$tmp/r.json" && grep -q '"noise": "given"' "$tmp/r.json" &&
  [ "$(grep -c '"t_mm"' "$tmp/r.json")" = 15 ] && grep -q 'robot model (--robot-model): flange noise given 0.5 mm 0.1 deg' "$tmp/out" &&
  "$bin/acal-calibrate" "$s" --init "$tmp/r.json" > /dev/null 2>&1; then
  echo "PASS robot-model/real-ic-charuco: calibrated, 15 corrections, read back"
else echo "FAIL robot-model/real-ic-charuco: $(tail -1 "$tmp/err")"; fi
for v in 0,0.1 0.5 abc 0.5,0 -1,0.1 0.5,0.1x 0.5,,0.1; do
  "$bin/acal-calibrate" "$tmp/s.acal" --robot-model "$v" > /dev/null 2> "$tmp/err"
  rc=$?
  if [ $rc = 2 ] && grep -q -- "--robot-model expects auto or MM,DEG" "$tmp/err"; then echo "PASS robot-model/refuses-$v"
  else echo "FAIL robot-model/refuses-$v: exit $rc, $(head -1 "$tmp/err")"; fi
done
"$bin/acal-sim" --points 20 --motions large --target -o "$tmp/tg.acal" 2>/dev/null
"$bin/acal-calibrate" "$tmp/tg.acal" --robot-model auto > /dev/null 2> "$tmp/err"
rc=$?
if [ $rc = 2 ] && grep -q "not with a session's targets" "$tmp/err"; then echo "PASS robot-model/refuses-targets"
else echo "FAIL robot-model/refuses-targets: exit $rc, $(head -1 "$tmp/err")"; fi
