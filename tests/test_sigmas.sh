#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The default sigmas hold up on real recordings: each shared set's even and
# odd stations calibrated apart (default options), the largest |difference| /
# combined sigma of fx fy u0 v0 and the transform's six is at most 2.5, the
# result says its sigmas are station-clustered; --gm-sigma's (independent
# image noise) are many times too small on rwhe-kuka1 (above 5).
bin=$1 data=${ACAL_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
half() { awk -v h="$2" '($1 == "pose" || $1 == "obs") { if ($2 % 2 != h) next; $2 = int($2 / 2) } { print }' "$1" > "$tmp/h$2.acal"; }
ratio() { # json0 json1: the worst ratio and its parameter
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, math, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
he = lambda d: d['hand_eye'] if 'hand_eye' in d else d['camera_base']
ka, kb = he(a), he(b)
assert a['sigma_kind'] == b['sigma_kind'], 'sigma kinds differ'
w = []
for n in ('fx', 'fy', 'u0', 'v0'):
    w.append((abs(a['camera'][n] - b['camera'][n]) / math.hypot(a['sigma'][n], b['sigma'][n]), n))
for k in ('t', 'rpy_deg'):
    for i in range(3):
        d = ka[k][i] - kb[k][i]
        if k == 'rpy_deg': d = (d + 180) % 360 - 180
        w.append((abs(d) / math.hypot(a['sigma'][k][i], b['sigma'][k][i]), '%s[%d]' % (k, i)))
r, n = max(w)
print('%.2f %s %s' % (r, n, a['sigma_kind']))
PY
}
for set in rwhe-kuka1 ic-10x10 ic-charuco; do
  s=$data/$set/session.acal
  [ -f "$s" ] || { echo "FAIL sigmas/$set: $s not found (ACAL_DATA)"; continue; }
  half "$s" 0; half "$s" 1
  for opt in default --gm-sigma; do
    [ "$opt" = --gm-sigma ] && [ "$set" != rwhe-kuka1 ] && continue
    o=; [ "$opt" = default ] || o=$opt
    ok=1
    for h in 0 1; do
      "$bin/acal-calibrate" "$tmp/h$h.acal" $o -o "$tmp/h$h.json" > /dev/null 2> "$tmp/err" ||
        { echo "FAIL sigmas/$set-$opt: half $h did not calibrate: $(tail -1 "$tmp/err")"; ok=0; }
    done
    [ $ok = 1 ] || continue
    if ! x=$(ratio "$tmp/h0.json" "$tmp/h1.json" 2>&1); then echo "FAIL sigmas/$set-$opt: $x"; continue; fi
    set -- $x
    if [ "$opt" = default ]; then
      if [ "$3" = station-clustered ] && awk -v r="$1" 'BEGIN { exit !(r <= 2.5) }'; then
        echo "PASS sigmas/$set-halves-within-2.5-sigma: worst $1 ($2), $3"
      else echo "FAIL sigmas/$set-halves-within-2.5-sigma: worst $1 ($2), sigmas $3"; fi
    elif [ "$3" = gauss-markov ] && awk -v r="$1" 'BEGIN { exit !(r > 5) }'; then
      echo "PASS sigmas/$set-gm-sigma-too-small: worst $1 ($2)"
    else echo "FAIL sigmas/$set-gm-sigma-too-small: worst $1 ($2), sigmas $3"; fi
  done
done
