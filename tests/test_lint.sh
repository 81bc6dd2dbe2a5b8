#!/bin/sh
# make lint as a test: cppcheck and clang-tidy clean on lib/ and port/.
if ! command -v cppcheck >/dev/null 2>&1 || ! command -v clang-tidy >/dev/null 2>&1; then
  echo "FAIL lint: cppcheck or clang-tidy not installed (make deps)"; exit 1
fi
if out=$(make -s lint 2>&1); then echo "PASS lint: cppcheck and clang-tidy clean"; else echo "FAIL lint:"; printf '%s\n' "$out" | head -40; exit 1; fi
