#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The Python package's call overhead: activecal.calibrate() on rwhe-kuka1
# (session read once) against the library call it makes (acal_identify(),
# timed in C: Summary.seconds), the median of N runs in one process; prints
# python / C.  Needs the package installed (tests/test_python.sh does it).
top=$(cd "$(dirname "$0")/.." && pwd)
py=${PYTHON:-$top/build/pyvenv/bin/python}
exec "$py" - "${ACAL_DATA:-$top/../shared/data}/rwhe-kuka1/session.acal" "${1:-10}" <<'PY'
import statistics, sys, time
import activecal
session = activecal.Session.read(sys.argv[1])
py, c = [], []
for _ in range(int(sys.argv[2])):
    t0 = time.perf_counter()
    r = activecal.calibrate(session)
    py.append(time.perf_counter() - t0)
    c.append(r.summary.seconds)
mp, mc = statistics.median(py), statistics.median(c)
print(f"rwhe-kuka1: python calibrate() {mp * 1e3:.1f} ms, C acal_identify() {mc * 1e3:.1f} ms, "
      f"python / C {mp / mc:.3f} (overhead {100 * (mp / mc - 1):.1f}%)")
PY
