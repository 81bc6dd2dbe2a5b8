# SPDX-License-Identifier: Apache-2.0
"""How well the centres of a circle-grid session fit the known grid: the rms
reprojection error (2-D, px) of a target-based calibration (OpenCV's
calibrateCamera, its default lens model, one board pose an image) on them,
beside the same for a reference session of the same images; the stations are
matched by image name as compare_sessions.py does.  Exits 1 if the session's
rms exceeds RATIO times the reference's.
usage: grid_fit.py REF NEW COLSxROWS SPACING_MM RATIO"""
import os, re, sys
import numpy as np
import cv2

def load(path):
    names, obs, size = {}, {}, None
    for line in open(path):
        if line.startswith("#"):
            for j, name in re.findall(r"(\d+):\s*(\S+\.(?:png|jpe?g|bmp|tiff?|pgm))", line, re.I):
                names[int(j)] = os.path.basename(name)
        f = line.split()
        if f and f[0] == "image":
            size = (int(f[1]), int(f[2]))
        if f and f[0] == "obs":
            obs.setdefault(int(f[1]), {})[int(f[2])] = (float(f[3]), float(f[4]))
    return {names.get(j, str(j)): o for j, o in obs.items()}, size

(ref, size), (new, _) = load(sys.argv[1]), load(sys.argv[2])
C, R = (int(x) for x in sys.argv[3].split("x"))
s, ratio = float(sys.argv[4]), float(sys.argv[5])
obj = np.array([[c * s, (R - 1 - r) * s, 0] for r in range(R) for c in range(C)], np.float32)
imgs = sorted(i for i in set(ref) & set(new) if len(ref[i]) == C * R and len(new[i]) == C * R)
def fit(o):
    ip = [np.array([o[i][k] for k in range(C * R)], np.float32) for i in imgs]
    return cv2.calibrateCamera([obj] * len(imgs), ip, size, None, None)[0]
a, b = fit(ref), fit(new)
print("%d images: rms %.4f px against the reference's %.4f px (ratio %.3f, limit %.2f)" % (len(imgs), b, a, b / a, ratio))
sys.exit(0 if len(imgs) >= 3 and b <= ratio * a else 1)
