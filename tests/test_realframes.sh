#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The detector on real camera frames: the 15 wrist-camera images of
# ../shared/data/ic-10x10 (circle grid, 640x480), converted to PGM, through
# acal-track; each of the 1500 dot centres OpenCV found (session.acal) must
# have a blob of ours within 1 px in at least 99% of the cases.  Prints the
# match rate, the rms difference and the blobs that are not grid dots.
bin=${1:-build/bin}
data=${ACAL_DATA:-../shared/data}/ic-10x10
[ -f "$data/session.acal" ] || { echo "FAIL realframes: $data/session.acal not found (set ACAL_DATA)"; exit 1; }
/usr/bin/python3 -c 'import cv2' 2>/dev/null || { echo "FAIL realframes: python3-opencv missing (make deps)"; exit 1; }
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
/usr/bin/python3 - "$data" "$d" <<'PY' || { echo "FAIL realframes: PNG to PGM conversion"; exit 1; }
import cv2, sys
for i in range(15):
    g = cv2.cvtColor(cv2.imread("%s/images/%d.png" % (sys.argv[1], i)), cv2.COLOR_BGR2GRAY)
    cv2.imwrite("%s/%02d.pgm" % (sys.argv[2], i), g)
PY
"$bin/acal-track" "$d"/*.pgm > "$d/blobs.txt" || { echo "FAIL realframes: acal-track exited $?"; exit 1; }
/usr/bin/python3 - "$data/session.acal" "$d/blobs.txt" <<'PY'
import math, sys
ref = {}
for line in open(sys.argv[1]):
    f = line.split()
    if f and f[0] == "obs": ref.setdefault(int(f[1]), []).append((float(f[3]), float(f[4])))
ours = {}
for line in open(sys.argv[2]):
    if line.startswith("#"): continue
    f = line.split()
    ours.setdefault(int(f[0]), []).append((float(f[2]), float(f[3])))
matched, total, ss, extra = 0, 0, 0.0, 0
for j, pts in ref.items():
    mine = ours.get(j, [])
    used = set()
    for (u, v) in pts:
        total += 1
        best = min(range(len(mine)), key=lambda k: (mine[k][0] - u) ** 2 + (mine[k][1] - v) ** 2) if mine else None
        if best is None: continue
        d2 = (mine[best][0] - u) ** 2 + (mine[best][1] - v) ** 2
        if d2 <= 1.0:
            matched += 1; ss += d2; used.add(best)
    extra += len(mine) - len(used)
rms = math.sqrt(ss / (2 * max(matched, 1)))
print("    %d of %d OpenCV dot centres matched within 1 px (%.1f%%); rms difference per coordinate %.3f px; "
      "%d other blobs (not grid dots) in 15 frames" % (matched, total, 100.0 * matched / total, rms, extra))
ok = matched >= 0.99 * total
print(("PASS" if ok else "FAIL") + " realframes/ic-10x10: %d of %d dots" % (matched, total))
PY
