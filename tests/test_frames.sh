#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# tools/frames.py draws the README's picture of both mounts' frames: it runs,
# writes a PNG of the expected size, and the README shows the committed copy.
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if ! "$py" -c 'import matplotlib, numpy' 2>/dev/null; then echo "FAIL frames: $py with matplotlib and numpy not found (Debian: python3-matplotlib)"; exit 1; fi
if ! "$py" tools/frames.py "$tmp/frames.png" 2>"$tmp/err"; then echo "FAIL frames/draws: $(tail -1 "$tmp/err")"; exit 1; fi
if size=$("$py" -c "
import sys, matplotlib.image as m
a = m.imread(sys.argv[1]); h, w = a.shape[:2]
assert (w, h) == (990, 486), (w, h)
assert a[..., :3].std() > 0.05  # not blank
print(w, h)" "$tmp/frames.png" 2>&1); then echo "PASS frames/draws: ${size% *} x ${size#* } px"
else echo "FAIL frames/draws: $(echo "$size" | tail -1)"; fi
if grep -q '(docs/img/frames.png)' README.md && [ -s docs/img/frames.png ]; then echo "PASS frames/readme-shows-it"
else echo "FAIL frames/readme-shows-it: README.md must show docs/img/frames.png (regenerate: /usr/bin/python3 tools/frames.py docs/img/frames.png)"; fi
