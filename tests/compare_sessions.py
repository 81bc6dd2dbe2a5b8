# SPDX-License-Identifier: Apache-2.0
"""Compare the observations of two sessions whose stations are images: the
stations are matched by the image names of their '# station j: NAME' comment
lines.  Prints the share of the reference's observations found with the same
id, and of those the share within TOL px.  Usage: compare_sessions.py REF NEW TOL"""
import os, re, sys

def load(path):
    names, obs = {}, {}
    for line in open(path):
        if line.startswith("#"):  # "# station 3: images/4.png" or "# ... 3:4.png 4:5.png"
            for j, name in re.findall(r"(\d+):\s*(\S+\.(?:png|jpe?g|bmp|tiff?|pgm))", line, re.I):
                names[int(j)] = os.path.basename(name)
        f = line.split()
        if f and f[0] == "obs":
            obs.setdefault(int(f[1]), {})[int(f[2])] = (float(f[3]), float(f[4]))
    return {names.get(j, str(j)): o for j, o in obs.items()}

ref, new, tol = load(sys.argv[1]), load(sys.argv[2]), float(sys.argv[3])
n = found = close = extra = 0
worst = 0.0
for img, o in ref.items():
    got = new.get(img, {})
    for i, (u, v) in o.items():
        n += 1
        if i in got:
            found += 1
            d = ((got[i][0] - u) ** 2 + (got[i][1] - v) ** 2) ** 0.5
            worst = max(worst, d)
            close += d <= tol
    extra += len(set(got) - set(o))
print("reference %d obs in %d images; same id found %d (%.2f%%); of those within %g px: %d (%.2f%%); largest distance %.3f px; "
      "ids the reference does not have: %d" % (n, len(ref), found, 100.0 * found / max(n, 1), tol, close,
                                               100.0 * close / max(found, 1), worst, extra))
