#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make deb: a Debian binary package of the install (PREFIX=/usr): both
# libraries, headers, pkg-config files, the tools and acald with its systemd
# unit.  Depends are the packages that own the shared libraries the binaries
# load (dpkg -S), so it installs cleanly on the machine it was built for.
set -e
ver=0.1.0
arch=$(dpkg --print-architecture)
out=${1:-build}
case $out in /*) ;; *) out=$(pwd)/$out;; esac
root=$out/deb/root
rm -rf "$out/deb"
make -s install DESTDIR="$root" PREFIX=/usr >/dev/null
mkdir -p "$root/DEBIAN"
owner() { # a library path as ldd prints it: its package (merged /usr: try both spellings)
  for p in "$1" "/usr$1" "$(readlink -f "$1")"; do dpkg -S "$p" 2>/dev/null | cut -d: -f1 | head -1 | grep . && return; done; }
deps=$(for f in "$root"/usr/bin/* "$root"/usr/lib/lib*.so.*.*; do ldd "$f" 2>/dev/null | awk '/=> \// {print $3}'; done |
  sort -u | while read -r l; do owner "$l"; done | sort -u | paste -sd, - | sed 's/,/, /g')
cat > "$root/DEBIAN/control" <<CTL
Package: activecal
Version: $ver
Architecture: $arch
Maintainer: activecal developers <activecal@localhost>
Section: science
Priority: optional
Depends: ${deps:+$deps, }python3-matplotlib
Description: active self-calibration of a robot hand camera and its hand-eye transform
 A C library (no heap, libm only) and tools that calibrate a camera on a robot
 gripper from tracked points of unknown position: intrinsics, lens distortion,
 hand-eye transform, point coordinates and their variances (Wei, Arbter and
 Hirzinger 1998).  Includes the CAN-triggered daemon acald and its systemd unit.
CTL
# Debian policy: the licence travels with the package (machine-readable copyright)
install -d "$root/usr/share/doc/activecal"
cat > "$root/usr/share/doc/activecal/copyright" <<CPY
Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/
Upstream-Name: activecal
Source: activecal

Files: *
Copyright: activecal developers
License: Apache-2.0

License: Apache-2.0
 Licensed under the Apache License, Version 2.0 (the "License");
 you may not use this file except in compliance with the License.
 You may obtain a copy of the License at
 .
     https://www.apache.org/licenses/LICENSE-2.0
 .
 Unless required by applicable law or agreed to in writing, software
 distributed under the License is distributed on an "AS IS" BASIS,
 WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
 See the License for the specific language governing permissions and
 limitations under the License.
 .
 On Debian systems, the complete text of the Apache License, Version 2.0
 can be found in "/usr/share/common-licenses/Apache-2.0".
CPY
dpkg-deb --root-owner-group --build "$root" "$out/activecal_${ver}_${arch}.deb" >/dev/null
echo "$out/activecal_${ver}_${arch}.deb"
