#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make deb: the package builds, carries what make install does, and dpkg
# installs it cleanly into an empty root; the README example builds against it.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
command -v dpkg-deb >/dev/null || { echo "FAIL deb/dpkg-deb: not found (Debian: dpkg)"; exit 1; }
deb=$(sh tools/deb.sh "$tmp/out" 2>"$tmp/err") || { echo "FAIL deb/build: $(tail -3 "$tmp/err")"; exit 1; }
echo "PASS deb/build: $(basename "$deb")"
dpkg-deb -c "$deb" > "$tmp/list"
for f in ./usr/lib/libactivecal.so.0.1.0 ./usr/lib/libactivecal-float.a ./usr/include/acal/acal.h ./usr/lib/pkgconfig/activecal.pc \
         ./usr/bin/acald ./usr/bin/acal-calibrate ./usr/lib/systemd/system/acald.service ./usr/share/activecal/activecal.dbc ./usr/share/doc/activecal/copyright; do
  if grep -q " $f\$" "$tmp/list"; then echo "PASS deb/has-$f"; else echo "FAIL deb/has-$f"; fi
done
dep=$(dpkg-deb -f "$deb" Depends)
case "$dep" in *libgpiod*) echo "PASS deb/depends-found: $dep";; *) echo "FAIL deb/depends-found: '$dep'";; esac
# install into an empty dpkg root (no maintainer scripts, dependencies of the host assumed)
r=$tmp/root
mkdir -p "$r/var/lib/dpkg/info" "$r/var/lib/dpkg/updates" && : > "$r/var/lib/dpkg/status" && : > "$r/var/lib/dpkg/available"
if dpkg --root="$r" --force-depends --force-not-root --log=/dev/null -i "$deb" > "$tmp/dpkg.log" 2>&1 &&
   grep -q '^Status: install ok installed' "$r/var/lib/dpkg/status"; then echo "PASS deb/dpkg-installs-cleanly"
else echo "FAIL deb/dpkg-installs-cleanly: $(tail -3 "$tmp/dpkg.log")"; fi
awk '/^```c$/{on=1; next} /^```$/{on=0} on' README.md > "$tmp/app.c"
if cc -std=c11 -I"$r/usr/include" "$tmp/app.c" -o "$tmp/app" -L"$r/usr/lib" -l:libactivecal.a -lm 2>"$tmp/cc.err"; then echo "PASS deb/readme-example-builds"
else echo "FAIL deb/readme-example-builds: $(head -3 "$tmp/cc.err")"; fi
