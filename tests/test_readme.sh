#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The README's C example compiles against the host library and calibrates;
# its real-data example prints what the README shows; every tool is in the
# README's table and has its section in docs/tools.md; docs/README.md indexes
# every document; the documents' relative links resolve.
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

# The 60-second example: its acal-calibrate line runs, and every line of the
# output block below it is a line of the output ("..." lines stand for those
# left out; a line ending in "..." is a line's beginning).
data=${ACAL_DATA:-../shared/data}
cmd=$(awk '/^```sh$/{on=1; next} /^```$/{on=0} on && /^build\/bin\/acal-calibrate \.\.\/shared\/data\/rwhe-kuka1/' README.md | head -n 1)
awk -v c="$cmd" 'f && /^```text$/{on=1; next} on && /^```$/{exit} on; $0 == c {f=1}' README.md > "$tmp/shown"
if [ -z "$cmd" ] || ! [ -s "$tmp/shown" ]; then
  echo "FAIL readme/real-data: no 'build/bin/acal-calibrate ../shared/data/rwhe-kuka1/...' block followed by its output in README.md"
elif ! [ -f "$data/rwhe-kuka1/session.acal" ]; then
  echo "FAIL readme/real-data: $data/rwhe-kuka1/session.acal not found (set ACAL_DATA)"
else
  # the README's command, split into its words
  set -- $(printf '%s\n' "$cmd" | sed "s|\.\./shared/data|$data|g")
  if ! "$@" > "$tmp/real" 2>"$tmp/err"; then
    echo "FAIL readme/real-data: '$cmd' failed: $(head -c 300 "$tmp/err")"
  else
    sed "s|$data|../shared/data|g" "$tmp/real" > "$tmp/real.rel"
    miss=$(awk 'NR == FNR {out[NR] = $0; n = NR; next}
      /^ *\.\.\.$/ {next}
      { want = $0; pre = sub(/\.\.\.$/, "", want); ok = 0
        for (k = 1; k <= n; k++) if (pre ? index(out[k], want) == 1 : out[k] == want) { ok = 1; break }
        if (!ok) print }' "$tmp/real.rel" "$tmp/shown")
    if [ -z "$miss" ]; then echo "PASS readme/real-data: the $(grep -vc '^ *\.\.\.$' "$tmp/shown") lines shown are printed"
    else echo "FAIL readme/real-data: README shows lines that '$cmd' does not print: $miss"; fi
  fi
fi

# Every tool (tools/acal*.c, .cpp) has a row in the README's table and a
# section in docs/tools.md, and the table names no tool that does not exist.
missing=
for f in tools/acal*.c tools/acal*.cpp; do
  t=$(basename "${f%.*}")
  grep -q "^| \`$t\`\|^| [^|]*, \`$t\`" README.md || missing="$missing README:$t"
  grep -q "^## .*\`$t\`" docs/tools.md || missing="$missing docs/tools.md:$t"
done
for t in $(sed -n 's/^| `\(acal[-a-z]*\)`.*/\1/p; s/^| `[^`]*`, `\(acal[-a-z]*\)`.*/\1/p' README.md); do
  [ -f "tools/$t.c" ] || [ -f "tools/$t.cpp" ] || missing="$missing no-such-tool:$t"
done
if [ -z "$missing" ]; then echo "PASS readme/every-tool-listed: $(ls tools/acal*.c tools/acal*.cpp | wc -l) tools in README.md and docs/tools.md"
else echo "FAIL readme/every-tool-listed: missing$missing"; fi

# docs/README.md has a line for every document in docs/.
missing=
for f in docs/*.md; do
  b=$(basename "$f"); [ "$b" = README.md ] && continue
  grep -q "^| \[$b\]($b) |" docs/README.md || missing="$missing $b"
done
if [ -z "$missing" ]; then echo "PASS readme/docs-index: every docs/*.md has its line in docs/README.md"
else echo "FAIL readme/docs-index: docs/README.md lacks$missing"; fi

# Relative links ](path) and ](path#anchor) resolve from the linking file.
bad=
for f in README.md docs/README.md docs/tools.md; do
  d=$(dirname "$f")
  for l in $(grep -o '](\([^)#:]*\)\(#[^)]*\)\?)' "$f" | sed 's/^](//; s/)$//; s/#.*//'); do
    [ -e "$d/$l" ] || bad="$bad $f:$l"
  done
done
if [ -z "$bad" ]; then echo "PASS readme/links-resolve"
else echo "FAIL readme/links-resolve:$bad"; fi
