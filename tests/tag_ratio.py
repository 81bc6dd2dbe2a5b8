# SPDX-License-Identifier: Apache-2.0
"""Calibration errors from rendered AprilTag frames against those from exact
projections with 0.1 px noise, over seeds (as tests/test_images.sh does for
discs): rms over seeds of every camera, hand-eye and point parameter relative
to the truth; prints the ratios, exits 1 if any of them (every camera and
hand-eye parameter, every point coordinate) or their mean exceeds LIMIT.
Points the results do not have (ids never observed, e.g. the tags' centres)
are left out.
usage: tag_ratio.py DIR SEEDS LIMIT (DIR/{truth,frames,exact}-S.json)"""
import json, math, sys
d, n, limit = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
def flat(r):
    c = r["camera"]; v = {k: c[k] for k in ("fx", "fy", "u0", "v0", "k1", "p1", "p2")}
    for i, x in enumerate(r["hand_eye"]["t"]): v["t%d" % i] = x
    for i, x in enumerate(r["hand_eye"]["rpy_deg"]): v["rpy%d" % i] = x
    for i, p in enumerate(r["points"]):
        for k, x in enumerate(p or [float("nan")] * 3): v["X%02d%d" % (i, k)] = x
    return v
err = {"frames": {}, "exact": {}}
for kind in err:
    for s in range(1, n + 1):
        t = flat(json.load(open("%s/truth-%d.json" % (d, s))))
        r = flat(json.load(open("%s/%s-%d.json" % (d, kind, s))))
        for k in t:
            if k in r and not math.isnan(r[k]) and not math.isnan(t[k]): err[kind].setdefault(k, []).append(r[k] - t[k])
rms = {kind: {k: math.sqrt(sum(e * e for e in v) / len(v)) for k, v in err[kind].items()} for kind in err}
ratios = {k: rms["frames"][k] / rms["exact"][k] for k in rms["exact"] if rms["exact"][k] > 0 and k in rms["frames"]}
worst = max(ratios, key=ratios.get)
globals_ = [k for k in ratios if not k.startswith("X")]
gworst = max(globals_, key=ratios.get)
mean = sum(ratios.values()) / len(ratios)
print("over %d seeds: camera and hand-eye worst %.2f (%s), mean over all parameters %.2f, worst point coordinate %.2f (%s); %s"
      % (n, ratios[gworst], gworst, mean, ratios[worst], worst, ", ".join("%s %.2f" % (k, ratios[k]) for k in globals_)))
sys.exit(0 if ratios[worst] <= limit and mean <= limit else 1)
