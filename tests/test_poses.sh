#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-poses: every pose format round-trips to 1e-9 (written here by each
# format's own formula from known T_bg); every bad input is rejected with its
# line and reason, exit 2; the units warning.
bin=$1
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
$py -c 'import numpy, scipy' 2>/dev/null || { echo "FAIL poses/prerequisite: $py with numpy and scipy not found (make deps)"; exit 0; }
# Random T_bg (mm) and each format's file, by scipy's own conventions.
$py - "$tmp" <<'PY' || echo "FAIL poses/write: python failed"
import sys, os, numpy as np
from scipy.spatial.transform import Rotation
d = sys.argv[1]
rng = np.random.default_rng(5)
n = 12
R = Rotation.random(n, random_state=7)
t = rng.uniform(-900, 900, (n, 3))
M = R.as_matrix()
q = R.as_quat()                      # x y z w
np.savetxt(os.path.join(d, "truth.txt"), np.hstack([t, M.reshape(n, 9)]), fmt="%.17g")
def w(name, rows): open(os.path.join(d, name), "w").write("# " + name + "\n\n" + "".join(rows))
f = lambda v: " ".join("%.17g" % x for x in v) + "\n"
T = [np.vstack([np.hstack([M[k], t[k][:, None]]), [0, 0, 0, 1]]) for k in range(n)]
Tm = [np.vstack([np.hstack([M[k], t[k][:, None] / 1000]), [0, 0, 0, 1]]) for k in range(n)]
w("matrix.txt", [f(Tm[k].ravel()) for k in range(n)])                  # metres
w("matrix12.txt", [f(T[k][:3].ravel()) for k in range(n)])           # mm
w("xyz-qwxyz.txt", [f(np.r_[t[k], q[k][3], q[k][:3]]) for k in range(n)])
w("xyz-qxyzw.txt", [f(np.r_[t[k] / 1000, q[k]]) for k in range(n)])  # metres
w("ur.txt", ["p[" + ", ".join("%.17g" % x for x in np.r_[t[k] / 1000, R[k].as_rotvec()]) + "]\n" for k in range(n)])
kuka = R.as_euler("ZYX", degrees=True)   # intrinsic z-y'-x'': R = Rz(A) Ry(B) Rx(C)
w("kuka.txt", ["X %.17g, Y %.17g, Z %.17g, A %.17g, B %.17g, C %.17g\n" % (*t[k], *kuka[k]) for k in range(n)])
w("abb.txt", ["[%s],[%s]\n" % (",".join("%.17g" % x for x in t[k]), ",".join("%.17g" % x for x in np.r_[q[k][3], q[k][:3]]))
              for k in range(n)])
fan = R.as_euler("ZYX", degrees=True)    # R = Rz(R) Ry(P) Rx(W): fields W P R
w("fanuc.txt", [f(np.r_[t[k], fan[k][2], fan[k][1], fan[k][0]]) for k in range(n)])
os.makedirs(os.path.join(d, "ic", "poses"))
lines = ["data:\n"]
for k in range(n):
    lines += ["  - pose: poses/%d.yaml\n" % k, "    image: images/%d.png\n" % k]
    open(os.path.join(d, "ic", "poses", "%d.yaml" % k), "w").write(
        "".join("%s: %.17g\n" % (a, b) for a, b in zip(["x", "y", "z", "qx", "qy", "qz", "qw"], np.r_[t[k] / 1000, q[k]])))
open(os.path.join(d, "ic", "cal_data.yaml"), "w").write("".join(lines) + "\nstatic_camera: false\n")
PY
check() { # name format units file
  if ! "$bin/acal-poses" --pose-format "$2" --units "$3" "$4" > "$tmp/out" 2> "$tmp/err"; then
    echo "FAIL poses/roundtrip-$1: exit $?: $(head -c 300 "$tmp/err")"; return; fi
  if r=$($py - "$tmp/truth.txt" "$tmp/out" <<'PY'
import sys, numpy as np
from scipy.spatial.transform import Rotation
tr = np.loadtxt(sys.argv[1])
ps = [l.split() for l in open(sys.argv[2]) if l.startswith("pose ")]
assert len(ps) == len(tr), "%d poses, want %d" % (len(ps), len(tr))
e = 0
for k, p in enumerate(ps):
    assert int(p[1]) == k
    v = np.array([float(x) for x in p[2:]])
    assert abs(np.linalg.norm(v[3:]) - 1) < 1e-12 and v[3] >= 0
    Rm = Rotation.from_quat(np.r_[v[4:], v[3]]).as_matrix()
    e = max(e, np.abs(v[:3] - tr[k, :3]).max() / 1000, np.abs(Rm - tr[k, 3:].reshape(3, 3)).max())
print("%.3g" % e)
assert e < 1e-9, "error %.3g" % e
PY
  ); then echo "PASS poses/roundtrip-$1 (largest error $r: mm/1000 and rotation entries)"
  else echo "FAIL poses/roundtrip-$1: $r"; fi
}
check matrix-m matrix m "$tmp/matrix.txt"
check matrix12-mm matrix mm "$tmp/matrix12.txt"
check xyz-qwxyz xyz-qwxyz mm "$tmp/xyz-qwxyz.txt"
check xyz-qxyzw xyz-qxyzw m "$tmp/xyz-qxyzw.txt"
check ur ur m "$tmp/ur.txt"
check kuka kuka mm "$tmp/kuka.txt"
check abb abb mm "$tmp/abb.txt"
check fanuc fanuc mm "$tmp/fanuc.txt"
check ic-yaml ic-yaml m "$tmp/ic"
check ic-yaml-file ic-yaml m "$tmp/ic/cal_data.yaml"
# bad inputs: exit 2, the line and the reason
bad() { # name format expected-message file-content
  printf "$4" > "$tmp/bad.txt"
  "$bin/acal-poses" --pose-format "$2" --units mm "$tmp/bad.txt" > "$tmp/out" 2> "$tmp/err"; rc=$?
  if [ "$rc" = 2 ] && grep -q -- "$3" "$tmp/err"; then echo "PASS poses/bad-$1"
  else echo "FAIL poses/bad-$1: exit $rc, want 2 and '$3': $(head -c 300 "$tmp/err")"; fi
}
bad nan xyz-qwxyz "bad.txt:2: field 2 'nan' is not a finite number" '1 2 3 1 0 0 0\n1 nan 3 1 0 0 0\n'
bad inf ur "bad.txt:1: field 6 'inf' is not a finite number" '1 2 3 0 0 inf\n'
bad text kuka "bad.txt:1: field 3 'abc' is not a number" '1 2 abc 0 0 0\n'
bad count-short xyz-qxyzw "bad.txt:3: 6 fields, xyz-qxyzw needs 7" '# c\n\n1 2 3 0 0 0\n'
bad count-long fanuc "bad.txt:1: 7 fields, fanuc needs 6" '1 2 3 0 0 0 9\n'
bad count-matrix matrix "bad.txt:1: 15 fields, matrix needs 16" '1 0 0 0 0 1 0 0 0 0 1 0 0 0 0\n'
bad quaternion xyz-qwxyz "bad.txt:2: quaternion (qw qx qy qz) has norm 1.5" '0 0 0 1 0 0 0\n0 0 0 1.5 0 0 0\n'
bad quaternion-abb abb "bad.txt:1: quaternion (q1 q2 q3 q4) has norm 0" '0 0 0 0 0 0 0\n'
bad matrix-skew matrix "bad.txt:1: rotation part is not orthonormal" '1 0.1 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n'
bad matrix-mirror matrix "bad.txt:1: rotation part is a reflection" '1 0 0 0 0 1 0 0 0 0 -1 0 0 0 0 1\n'
bad matrix-row matrix "bad.txt:1: bottom row" '1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1\n'
bad every-line xyz-qwxyz "bad.txt:3: 3 fields" '1 2 3 1 0 0 0\n1 2 3 2 0 0 0\n1 2 3\n'
grep -q "bad.txt:2: quaternion" "$tmp/err" && echo "PASS poses/bad-every-line-reported" || echo "FAIL poses/bad-every-line-reported: $(cat "$tmp/err")"
bad empty matrix "no poses in the file" '# nothing\n'
# labelled lines are read by label, each once: never by position
bad label-twice kuka "bad.txt:1: label 'X' given twice" 'X 1 X 2 X 3 X 4 X 5 X 6\n'
bad label-unknown kuka "bad.txt:1: 'W' is not a label of kuka" 'X 1, Y 2, Z 3, W 0, B 0, C 0\n'
bad label-other-format fanuc "bad.txt:1: 'A' is not a label of fanuc" 'X 1, Y 2, Z 3, A 0, B 0, C 0\n'
bad label-missing xyz-qwxyz "bad.txt:1: no 'qz' (xyz-qwxyz needs" 'x 1 y 2 z 3 qw 1 qx 0 qy 0\n'
bad label-no-value ur "bad.txt:1: the last label has no value" 'x 1 y 2 z 3 rx 0 ry 0 rz\n'
bad label-value-unlabelled abb "bad.txt:1: value '2' has no label" 'x 1 2 y 3 z 4 q1 1 q2 0 q3 0 q4 0\n'
# a conversion that overflows: refused, not NaN
bad rotvec-overflow ur "bad.txt:1: rotation vector 1e+200 0 0: its norm is not finite" '0 0 0 1e200 0 0\n'
printf '1e306 0 0 0 0 0\n' > "$tmp/bad.txt"
"$bin/acal-poses" --pose-format ur --units m "$tmp/bad.txt" > "$tmp/out" 2> "$tmp/err"; rc=$?
[ "$rc" = 2 ] && grep -q "bad.txt:1: x 1e+306 (1000 mm a unit) is not a finite length in mm" "$tmp/err" \
  && echo "PASS poses/bad-metres-overflow" || echo "FAIL poses/bad-metres-overflow: exit $rc: $(head -c 300 "$tmp/err")"
good() { # name format expected-pose-line file-content
  printf "$4" > "$tmp/good.txt"
  "$bin/acal-poses" --pose-format "$2" --units mm "$tmp/good.txt" > "$tmp/out" 2> "$tmp/err"; rc=$?
  if [ "$rc" = 0 ] && [ "$(grep '^pose' "$tmp/out")" = "$3" ]; then echo "PASS poses/label-$1"
  else echo "FAIL poses/label-$1: exit $rc, want '$3': $(cat "$tmp/out") $(head -c 300 "$tmp/err")"; fi
}
c=0.707106781186547 s=0.707106781186548
good qx-180 xyz-qwxyz "pose 0 10.0000000000 20.0000000000 30.0000000000 0.000000000000000 1.000000000000000 0.000000000000000 0.000000000000000" \
  'x 10 y 20 z 30 qx 1 qy 0 qz 0 qw 0\n'
good kuka-c-first kuka "pose 0 1.0000000000 2.0000000000 3.0000000000 $c $s 0.000000000000000 0.000000000000000" 'X 1, Y 2, Z 3, C 90, B 0, A 0\n'
good kuka-angles-first kuka "pose 0 1.0000000000 2.0000000000 3.0000000000 $s 0.000000000000000 0.000000000000000 $c" 'A 90 B 0 C 0 X 1 Y 2 Z 3\n'
good fanuc-colons fanuc "pose 0 1.0000000000 2.0000000000 3.0000000000 $c $s 0.000000000000000 0.000000000000000" 'R: 0, P: 0, W: 90, Z: 3, Y: 2, X: 1\n'
good ur-prefix ur "pose 0 1.0000000000 2.0000000000 3.0000000000 1.000000000000000 0.000000000000000 0.000000000000000 0.000000000000000" 'p[1, 2, 3, 0, 0, 0]\n'
good qxyzw-shuffled xyz-qxyzw "pose 0 1.0000000000 2.0000000000 3.0000000000 0.000000000000000 0.000000000000000 0.000000000000000 1.000000000000000" \
  'qw 0 qz 1 qy 0 qx 0 z 3 y 2 x 1\n'
# lines are bounded (a device named as a file does not exhaust the memory)
{ printf '1 2 3 0 0 0 '; head -c 70000 /dev/zero | tr '\0' ' '; printf '\n'; } > "$tmp/long.txt"
"$bin/acal-poses" --pose-format ur --units mm "$tmp/long.txt" > "$tmp/out" 2> "$tmp/err"; rc=$?
[ "$rc" = 2 ] && grep -q "long.txt:1: line longer than 65536 bytes" "$tmp/err" \
  && echo "PASS poses/bad-long-line" || echo "FAIL poses/bad-long-line: exit $rc: $(head -c 300 "$tmp/err")"
mkdir -p "$tmp/icbad/poses"
printf 'data:\n  - pose: poses/0.yaml\n    image: a.png\n  - image: b.png\n' > "$tmp/icbad/cal_data.yaml"
printf 'x: 1\ny: 2\nz: 3\nqx: 0\nqy: 0\nqz: 0\nqw: 2\n' > "$tmp/icbad/poses/0.yaml"
"$bin/acal-poses" --pose-format ic-yaml --units m "$tmp/icbad" > "$tmp/out" 2> "$tmp/err"; rc=$?
if [ "$rc" = 2 ] && grep -q "0.yaml: quaternion (qx qy qz qw) has norm 2" "$tmp/err" && grep -q "cal_data.yaml:4: data entry without 'pose:'" "$tmp/err"
then echo "PASS poses/bad-ic-yaml"; else echo "FAIL poses/bad-ic-yaml: exit $rc: $(head -c 400 "$tmp/err")"; fi
icbad() { # name expected-message cal_data.yaml-content [pose-file-content]
  printf "$3" > "$tmp/icbad/cal_data.yaml"
  [ -z "${4:-}" ] || printf "$4" > "$tmp/icbad/poses/0.yaml"
  "$bin/acal-poses" --pose-format ic-yaml --units m "$tmp/icbad" > "$tmp/out" 2> "$tmp/err"; rc=$?
  if [ "$rc" = 2 ] && grep -q -- "$2" "$tmp/err"; then echo "PASS poses/bad-ic-yaml-$1"
  else echo "FAIL poses/bad-ic-yaml-$1: exit $rc, want 2 and '$2': $(head -c 400 "$tmp/err")"; fi
}
icbad dev-zero "/dev/zero:1: line longer than 65536 bytes" 'data:\n  - pose: /dev/zero\n'
grep -q "cal_data.yaml:2: bad pose file '/dev/zero'" "$tmp/err" && echo "PASS poses/bad-ic-yaml-dev-zero-entry" || echo "FAIL poses/bad-ic-yaml-dev-zero-entry: $(head -c 400 "$tmp/err")"
icbad unknown-key "0.yaml:4: unknown key 'rx'" 'data:\n  - pose: poses/0.yaml\n' 'x: 1\ny: 2\nz: 3\nrx: 0\nqx: 0\nqy: 0\nqz: 0\nqw: 1\n'
icbad overflow "0.yaml: x 1e+306 (1000 mm a unit) is not a finite length in mm" 'data:\n  - pose: poses/0.yaml\n' 'x: 1e306\ny: 2\nz: 3\nqx: 0\nqy: 0\nqz: 0\nqw: 1\n'
{ printf 'data:\n  - pose: '; head -c 70000 /dev/zero | tr '\0' 'a'; printf '\n'; } > "$tmp/long.yaml"
"$bin/acal-poses" --pose-format ic-yaml --units m "$tmp/long.yaml" > "$tmp/out" 2> "$tmp/err"; rc=$?
[ "$rc" = 2 ] && grep -q "long.yaml:2: line longer than 65536 bytes" "$tmp/err" \
  && echo "PASS poses/bad-ic-yaml-long-line" || echo "FAIL poses/bad-ic-yaml-long-line: exit $rc: $(head -c 300 "$tmp/err")"
# --units has no default; the units warning
"$bin/acal-poses" --pose-format ur "$tmp/ur.txt" > /dev/null 2> "$tmp/err"; rc=$?
[ "$rc" = 2 ] && grep -q "units m or --units mm is required" "$tmp/err" && echo "PASS poses/units-required" || echo "FAIL poses/units-required: exit $rc"
"$bin/acal-poses" --pose-format xyz-qxyzw --units mm "$tmp/xyz-qxyzw.txt" > /dev/null 2> "$tmp/err"; rc=$?
[ "$rc" = 0 ] && grep -q "positions in metres read as millimetres" "$tmp/err" && echo "PASS poses/units-warning" || echo "FAIL poses/units-warning: exit $rc: $(cat "$tmp/err")"
"$bin/acal-poses" --pose-format xyz-qwxyz --units mm "$tmp/xyz-qwxyz.txt" > /dev/null 2> "$tmp/err"
[ ! -s "$tmp/err" ] && echo "PASS poses/no-warning-when-right" || echo "FAIL poses/no-warning-when-right: $(cat "$tmp/err")"
"$bin/acal-poses" --pose-format quaternion --units mm "$tmp/ur.txt" > /dev/null 2> "$tmp/err"; rc=$?
[ "$rc" = 2 ] && grep -q "expects matrix, xyz-qwxyz" "$tmp/err" && echo "PASS poses/bad-format-name" || echo "FAIL poses/bad-format-name: exit $rc"
"$bin/acal-poses" --help > "$tmp/out" 2>&1 && grep -q "^usage: acal-poses" "$tmp/out" && echo "PASS poses/help" || echo "FAIL poses/help"
