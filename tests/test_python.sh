#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The Python package (python/): a virtual environment build/pyvenv from PyPI
# (numpy, pytest, setuptools, wheel, matplotlib), `pip install ./python` into
# it, then the pytest suite python/tests, one PASS/FAIL line per test.  A
# missing prerequisite is a FAIL naming it.
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top" || exit 1
venv=build/pyvenv py=$top/build/pyvenv/bin/python
log=$(mktemp)
trap 'rm -f "$log"' EXIT
fail() { echo "FAIL python/$1"; exit 1; }
[ -x "$py" ] || python3 -m venv "$venv" > "$log" 2>&1 || fail "venv: python3 -m venv $venv failed (python3-venv?): $(tail -c 300 "$log")"
"$py" -m pip install -q numpy pytest setuptools wheel matplotlib > "$log" 2>&1 ||
  fail "prerequisites: pip install numpy pytest setuptools wheel matplotlib failed: $(tail -c 300 "$log")"
"$py" -m pip install -q ./python > "$log" 2>&1 || fail "install: pip install ./python failed: $(tail -c 600 "$log")"
for t in acal-calibrate acal-poses; do
  [ -x "build/bin/$t" ] || make -s "build/bin/$t" > "$log" 2>&1 || fail "prerequisites: make build/bin/$t failed"
done
# from outside the source tree, so that the installed package is the one imported
(cd python/tests && "$py" -m pytest -q -rA -p no:cacheprovider .) > "$log" 2>&1
rc=$?
sed -n 's/^PASSED \([^ ]*\).*/PASS python\/\1/p; s/^\(FAILED\|ERROR\) \(.*\)/FAIL python\/\2/p; s/^SKIPPED \(.*\)/FAIL python\/skipped: \1/p' "$log"
if [ "$rc" != 0 ] && ! grep -q '^\(FAILED\|ERROR\) ' "$log"; then
  tail -20 "$log"; fail "pytest: exited with status $rc"
fi
exit $rc
