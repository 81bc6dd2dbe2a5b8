# SPDX-License-Identifier: Apache-2.0
"""Compare a session written by acal-collect with the true image positions
of collect_scene.py (truth.txt: 'image id u v'; stations named NN.png by the
session's '# station j: .../NN.png' comments).  With --board COLSxROWS the
true ids may be relabelled by one turn of the board for all stations at once
(a board that looks the same turned has no absolute origin; the labelling
must only be the same at every station); with --ids-from-first, unlabelled
features take the ids of the true points nearest to them in the first image.  Prints one line of figures;
exits 1 if --max-rms, --min-found or the id checks fail."""
import argparse, re, sys
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("truth"); ap.add_argument("session")
ap.add_argument("--board"); ap.add_argument("--max-rms", type=float, default=0.15)
ap.add_argument("--min-found", type=float, default=1.0)
ap.add_argument("--ids-from-first", action="store_true", help="unlabelled features: ids as the first image's nearest true points")
a = ap.parse_args()
tr = {}
for l in open(a.truth):
    j, i, u, v = l.split()
    tr[(int(j), int(i))] = (float(u), float(v))
names, obs = {}, {}
for l in open(a.session):
    m = re.match(r"# station (\d+): .*?(\d+)\.\w+$", l.strip())
    if m:
        names[int(m.group(1))] = int(m.group(2))
    f = l.split()
    if f and f[0] == "obs":
        obs[(names[int(f[1])], int(f[2]))] = (float(f[3]), float(f[4]))
maps = [lambda i: i]
if a.board:
    C, R = (int(x) for x in a.board.split("x"))
    maps.append(lambda i: (R - 1 - i // C) * C + (C - 1 - i % C))
    if C == R:
        maps += [lambda i: (i % C) * C + (C - 1 - i // C), lambda i: (R - 1 - i % C) * C + i // C]
if a.ids_from_first:
    j0 = min(k[0] for k in obs)
    lab = {}
    for (j, i), (u, v) in obs.items():
        if j == j0:
            lab[i] = min((np.hypot(u - tu, v - tv), ti) for (tj, ti), (tu, tv) in tr.items() if tj == j0)[1]
    maps = [lambda i: lab.get(i, -1)]
best = None
for mp in maps:
    d = [np.hypot(obs[k][0] - tr[(k[0], mp(k[1]))][0], obs[k][1] - tr[(k[0], mp(k[1]))][1]) for k in obs if (k[0], mp(k[1])) in tr]
    if len(d) and (best is None or np.median(d) < np.median(best)):
        best = d
d = np.array(best if best is not None else [1e9])
found = len(d) / max(len(tr), 1)
rms = float(np.sqrt(np.mean(d ** 2)))
print("true %d, found %d (%.1f%%), wrong id (> 1 px) %d, rms %.4f px, max %.4f px" % (len(tr), len(obs), 100 * found, int((d > 1).sum()), rms, d.max()))
sys.exit(0 if (d <= 1).all() and rms <= a.max_rms and found >= a.min_found and len(obs) == len(d) else 1)
