#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# End to end through camera frames: render, track, write the session,
# calibrate (acal-sim --images | acal-calibrate), over several seeds, against
# the same cell observed by exact centres with 0.1 px noise.  The calibration
# errors from the frames must stay within 0.5x of those (rms over seeds of
# each camera, hand-eye and point parameter, relative to the truth): the worst
# ratio achieved is 0.18 over 4 seeds (0.15 over 8), double and float alike,
# so a detector 3x less accurate fails.
bin=${1:-build/bin}
seeds=${IMAGE_SEEDS:-4}
lens=${IMAGE_LENS:-M2}
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
fail=0
for s in $(seq 1 "$seeds"); do
  mkdir -p "$d/img$s"
  for kind in images exact; do
    if [ $kind = images ]; then extra="--images $d/img$s"; else extra="--noise 0.1"; fi
    "$bin/acal-sim" --seed "$s" --distortion $lens --robot-noise-t 0 --robot-noise-r 0 $extra \
      --truth "$d/truth-$kind-$s.json" -o "$d/$kind-$s.acal" 2>"$d/log" || { cat "$d/log"; echo "FAIL images/sim: seed $s $kind"; fail=1; }
    "$bin/acal-calibrate" --model full "$d/$kind-$s.acal" -o "$d/$kind-$s.json" >/dev/null 2>&1 ||
      { echo "FAIL images/calibrate: seed $s $kind"; fail=1; }
  done
done
[ $fail = 0 ] || exit 1
python3 - "$d" "$seeds" <<'PY'
import json, math, sys
d, n = sys.argv[1], int(sys.argv[2])
def flat(r):
    c = r["camera"]; v = {k: c[k] for k in ("fx", "fy", "u0", "v0", "k1", "p1", "p2")}
    for i, x in enumerate(r["hand_eye"]["t"]): v["t%d" % i] = x
    for i, x in enumerate(r["hand_eye"]["rpy_deg"]): v["rpy%d" % i] = x
    for i, p in enumerate(r["points"]):
        for k, x in enumerate(p): v["X%d%d" % (i, k)] = x
    return v
err = {"images": {}, "exact": {}}
for kind in err:
    for s in range(1, n + 1):
        t = flat(json.load(open("%s/truth-%s-%d.json" % (d, kind, s))))
        r = flat(json.load(open("%s/%s-%d.json" % (d, kind, s))))
        for k in t: err[kind].setdefault(k, []).append(r[k] - t[k])
rms = {kind: {k: math.sqrt(sum(e * e for e in v) / len(v)) for k, v in err[kind].items()} for kind in err}
ratios = {k: rms["images"][k] / rms["exact"][k] for k in rms["exact"] if rms["exact"][k] > 0}
for k in sorted(ratios): print("    %-5s rms error frames %.4g, exact+0.1px %.4g: ratio %.2f" % (k, rms["images"][k], rms["exact"][k], ratios[k]))
worst = max(ratios, key=ratios.get)
mean = sum(ratios.values()) / len(ratios)
print("    mean ratio %.2f, worst %s %.2f over %d seeds" % (mean, worst, ratios[worst], n))
print(("PASS" if ratios[worst] <= 0.5 else "FAIL") + " images/end-to-end-within-0.5x: worst ratio %.2f (%s)" % (ratios[worst], worst))
PY
