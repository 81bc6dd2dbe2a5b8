#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make lint as a test: cppcheck and clang-tidy clean on lib/ and port/.
if ! command -v cppcheck >/dev/null 2>&1 || ! command -v clang-tidy >/dev/null 2>&1; then
  echo "FAIL lint: cppcheck or clang-tidy not installed (make deps)"; exit 1
fi
if out=$(make -s lint 2>&1); then echo "PASS lint: cppcheck and clang-tidy clean"; else echo "FAIL lint:"; printf '%s\n' "$out" | head -40; exit 1; fi
# every source file names its licence (SPDX), the project's Apache-2.0
missing=$(git ls-files 'lib/*' 'include/*' 'port/*' 'tools/*' 'tests/*' Makefile .ci/run 2>/dev/null |
  grep -E '\.(c|h|cpp|sh|py|mk|ld|service)$|^Makefile$|^\.ci/run$' | while read -r f; do
    head -3 "$f" | grep -q 'SPDX-License-Identifier: Apache-2.0' || echo "$f"; done)
if [ -z "$missing" ] && [ -f LICENSE ]; then echo "PASS lint/spdx: every source file carries SPDX-License-Identifier: Apache-2.0, LICENSE present"
else echo "FAIL lint/spdx: no SPDX line in: $(echo $missing | head -c 400)"; fi
