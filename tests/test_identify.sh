#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# F quantiles from scipy (Debian python3-scipy), then the identification test.
bin=$1
py=/usr/bin/python3
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
if ! "$py" -c 'import scipy.stats' 2>/dev/null; then
  echo "FAIL identify/scipy: $py with scipy not found (Debian: python3-scipy; make deps)"
else
  "$py" - > "$tmp" <<'PY'
import random
from scipy.stats import f
random.seed(7)
for _ in range(80):
    p = random.choice([0.9, 0.95, 0.975, 0.99, 0.995, 0.999])
    d1 = random.choice([1, 2, 3, 4, 5, 7, 10, 20])
    d2 = random.choice([5, 10, 30, 60, 120, 500, 2000, 10000, 60000])
    print(p, d1, d2, repr(float(f.ppf(p, d1, d2))))
PY
fi
ACAL_SCIPY_F=$tmp "$bin"
