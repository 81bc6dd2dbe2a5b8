# SPDX-License-Identifier: Apache-2.0
"""A recording of a simulated eye-in-hand cell for acal-collect's tests: a
planar target on the table (a chessboard, AprilTags or dots), a camera on the
flange looking down, the robot's flange poses (metres, row-major 4x4 matrices)
and the true image of every feature.  Rendered by warping the target's
texture into a 3x supersampled image, box-filtered to the pixel grid, blurred
and noisy; pixel centres at integer coordinates (docs/formats.md, obs).

usage: collect_scene.py OUTDIR KIND [options]
  KIND: chessboard:COLSxROWS | apriltag | dots
  --stations N   (default 12)   --spin DEG   spread of the turns about the
  optical axis (default 60)      --step MM    largest flange move between
  consecutive stations (default: random poses)   --seed N
  --image WxH    (default 800x600; the focal length scales with W, the view
  stays the same)   --square MM   chessboard square (default 20)
  --format png|bmp   (default png)
Writes OUTDIR/NN.png (or .bmp), OUTDIR/poses.txt, OUTDIR/truth.txt ('image id u v')
and OUTDIR/board.txt ('id x y', mm on the target's plane)."""
import argparse, os
import numpy as np
import cv2
from scipy.spatial.transform import Rotation

ap = argparse.ArgumentParser()
ap.add_argument("out"); ap.add_argument("kind")
ap.add_argument("--stations", type=int, default=12); ap.add_argument("--spin", type=float, default=60)
ap.add_argument("--step", type=float, default=0); ap.add_argument("--seed", type=int, default=1)
ap.add_argument("--image", default="800x600"); ap.add_argument("--square", type=float, default=20)
ap.add_argument("--format", default="png", choices=["png", "bmp"])
a = ap.parse_args()
rng = np.random.default_rng(a.seed)
W, H = (int(x) for x in a.image.split("x"))
f = 900.0 * W / 800
K = np.array([[f, 0, (W - 1) / 2], [0, f, (H - 1) / 2], [0, 0, 1]])
ppm = 6.0  # texture pixels per mm

# target texture on the table plane (base z = 0), plane coordinates in mm, and its features
feats = {}
if a.kind.startswith("chessboard:"):
    C, R = (int(x) for x in a.kind.split(":")[1].split("x"))
    s = a.square
    size = ((C + 3) * s, (R + 3) * s)  # one square of white margin around the squares
    tex = np.full((int(size[1] * ppm), int(size[0] * ppm)), 230, np.uint8)
    for r in range(R + 1):
        for c in range(C + 1):
            if (r + c) % 2 == 0:  # the square at ids 0, 1, C, C+1 (r = c = 0) is black
                x0, y0 = (1 + c) * s, (1 + r) * s
                tex[int(y0 * ppm):int((y0 + s) * ppm), int(x0 * ppm):int((x0 + s) * ppm)] = 25
    for r in range(R):
        for c in range(C):
            feats[r * C + c] = ((2 + c) * s, (2 + r) * s)
elif a.kind == "apriltag":
    d = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    size = (260.0, 200.0)
    tex = np.full((int(size[1] * ppm), int(size[0] * ppm)), 230, np.uint8)
    side = 40.0  # black border square, mm (8 cells)
    for k, (x, y) in enumerate([(30, 30), (110, 40), (190, 25), (40, 120), (120, 130), (200, 115)]):
        tag = cv2.aruco.drawMarker(d, 3 * k + 1, int(side * ppm), borderBits=1)
        tex[int(y * ppm):int(y * ppm) + tag.shape[0], int(x * ppm):int(x * ppm) + tag.shape[1]] = np.where(tag > 0, 230, 25)
        cs = [(x + side, y), (x, y), (x, y + side), (x + side, y + side)]  # the AprilTag library's corner order
        for m, p in enumerate(cs):
            feats[5 * (3 * k + 1) + m] = p
        feats[5 * (3 * k + 1) + 4] = (x + side / 2, y + side / 2)
elif a.kind == "dots":
    size = (240.0, 180.0)
    tex = np.full((int(size[1] * ppm), int(size[0] * ppm)), 230, np.uint8)
    pts = []
    while len(pts) < 30:
        p = rng.uniform([20, 20], [size[0] - 20, size[1] - 20])
        if all(np.hypot(*(p - q)) > 28 for q in pts):
            pts.append(p)
    for k, p in enumerate(pts):
        cv2.circle(tex, (int(round(p[0] * ppm * 16)), int(round(p[1] * ppm * 16))), int(5 * ppm * 16), 25, -1, cv2.LINE_AA, 4)
        feats[k] = (p[0] + 0.5 / ppm, p[1] + 0.5 / ppm)  # drawn at texture pixel p * ppm
else:
    raise SystemExit("unknown kind " + a.kind)
centre = np.array([size[0] / 2, size[1] / 2, 0])

# hand-eye: camera z along flange z, 80 mm in front of the flange
Rcg = Rotation.from_euler("xyz", [1.0, -2.0, 93.0], degrees=True).as_matrix()
tcg = np.array([30.0, -10.0, 80.0])
Tcg = np.eye(4); Tcg[:3, :3] = Rcg; Tcg[:3, 3] = tcg
poses, truth = [], []
os.makedirs(a.out, exist_ok=True)
prev = None
for j in range(a.stations):
    # the camera 450 mm from the target, facing its printed side (the texture's
    # x, y and the normal x cross y pointing away from the camera), tilted and turned
    if a.step > 0 and prev is not None:
        tilt, spin, off = prev[0] + rng.uniform(-1, 1, 2) * 0.6, prev[1] + rng.uniform(-1, 1) * 1.5, prev[2] + rng.uniform(-1, 1, 3) * a.step / 2
    else:
        tilt, spin, off = rng.uniform(-12, 12, 2), rng.uniform(-a.spin / 2, a.spin / 2), rng.uniform(-30, 30, 3)
    prev = (tilt, spin, off)
    Rbc = Rotation.from_euler("xyz", [tilt[0], tilt[1], spin], degrees=True).as_matrix()
    tbc = centre + off + Rbc @ np.array([0, 0, -450.0])  # optical axis through the target centre
    Tbc = np.eye(4); Tbc[:3, :3] = Rbc; Tbc[:3, 3] = tbc
    Tbg = Tbc @ np.linalg.inv(Tcg)
    poses.append(Tbg)
    Tcb = np.linalg.inv(Tbc)
    Hp = K @ np.column_stack([Tcb[:3, 0], Tcb[:3, 1], Tcb[:3, 3]])  # plane mm -> image px
    A = np.array([[3, 0, 1], [0, 3, 1], [0, 0, 1.0]])
    T2P = np.array([[1 / ppm, 0, 0.5 / ppm], [0, 1 / ppm, 0.5 / ppm], [0, 0, 1]])
    fine = cv2.warpPerspective(tex, A @ Hp @ T2P, (3 * W, 3 * H), flags=cv2.INTER_LINEAR, borderValue=200)
    img = cv2.resize(fine.astype(np.float32), (W, H), interpolation=cv2.INTER_AREA)
    img = cv2.GaussianBlur(img, (0, 0), 0.7) + rng.normal(0, 1.5, (H, W))
    cv2.imwrite(os.path.join(a.out, "%02d.%s" % (j, a.format)), np.clip(np.round(img), 0, 255).astype(np.uint8))
    for i, (x, y) in feats.items():
        p = Hp @ np.array([x, y, 1])
        u, v = p[0] / p[2], p[1] / p[2]
        if 5 <= u <= W - 6 and 5 <= v <= H - 6:
            truth.append("%d %d %.5f %.5f\n" % (j, i, u, v))
with open(os.path.join(a.out, "poses.txt"), "w") as fh:
    for T in poses:
        M = T.copy(); M[:3, 3] /= 1000
        fh.write(" ".join("%.15g" % x for x in M.ravel()) + "\n")
open(os.path.join(a.out, "truth.txt"), "w").writelines(truth)
open(os.path.join(a.out, "board.txt"), "w").writelines("%d %.6f %.6f\n" % (i, x, y) for i, (x, y) in sorted(feats.items()))
