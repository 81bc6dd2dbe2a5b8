#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The README's C example compiles against the host library and calibrates.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
awk '/^```c$/{on=1; next} /^```$/{on=0} on' README.md > "$tmp/app.c"
if ! [ -s "$tmp/app.c" ]; then echo "FAIL readme/example: no C block in README.md"; exit 1; fi
if ! cc -std=c11 -Wall -Wextra -Werror -Iinclude -DACAL_MAX_POINTS=1024 -DACAL_MAX_STATIONS=256 \
     "$tmp/app.c" build/libactivecal.a -lm -o "$tmp/app" 2>"$tmp/err"; then
  echo "FAIL readme/example-compiles: $(head -c 400 "$tmp/err")"; exit 1
fi
echo "PASS readme/example-compiles"
build/bin/acal-sim --motions large --seed 11 -o "$tmp/s.acal"
if "$tmp/app" "$tmp/s.acal" > "$tmp/out" && grep -q '^fx ' "$tmp/out"; then
  echo "PASS readme/example-calibrates: $(cat "$tmp/out")"
else
  echo "FAIL readme/example-calibrates: $(cat "$tmp/out")"; exit 1
fi
