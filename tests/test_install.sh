#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make install into a temporary DESTDIR, a program built against it with
# pkg-config (both precisions, static and shared), the ABI check of its Cflags
# (and of other frame limits), then make uninstall.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=/usr/local
if ! command -v pkg-config >/dev/null 2>&1; then echo "FAIL install/pkg-config: pkg-config not installed (make deps)"; exit 1; fi
if ! make -s install DESTDIR="$tmp/root" PREFIX=$prefix > "$tmp/log" 2>&1; then echo "FAIL install/make-install: $(tail -5 "$tmp/log")"; exit 1; fi
echo "PASS install/make-install"
for f in lib/libactivecal.a lib/libactivecal-float.a lib/libactivecal.so.0 lib/libactivecal-float.so lib/pkgconfig/activecal.pc lib/pkgconfig/activecal-float.pc include/acal/acal.h include/acal/can.h include/acal/stages.h include/acal/workspace.h bin/acal-calibrate bin/acald bin/acal-robotsim share/activecal/activecal.dbc lib/systemd/system/acald.service; do
  if [ -e "$tmp/root$prefix/$f" ]; then echo "PASS install/has-$f"; else echo "FAIL install/has-$f"; fi
done
if grep -q "^ExecStart=$prefix/bin/acald " "$tmp/root$prefix/lib/systemd/system/acald.service"; then echo "PASS install/systemd-unit-points-at-acald"; else echo "FAIL install/systemd-unit-points-at-acald"; fi
soname=$(objdump -p "$tmp/root$prefix/lib/libactivecal.so.0.1.0" 2>/dev/null | awk '/SONAME/ {print $2}')
if [ "$soname" = libactivecal.so.0 ]; then echo "PASS install/soname"; else echo "FAIL install/soname: '$soname'"; fi
awk '/^```c$/{on=1; next} /^```$/{on=0} on' README.md > "$tmp/app.c"
build/bin/acal-sim --motions large --seed 3 -o "$tmp/s.acal"
cat > "$tmp/abi.c" <<'EOF'
#include <stdio.h>
#include "acal/acal.h"
static acal_problem p;
static acal_detect_work w;
static acal_tracker t;
int main(void) {
  acal_status a = acal_problem_init(&p, ACAL_ABI), b = acal_detect_work_init(&w, ACAL_ABI), c = acal_tracker_init(&t, NULL, ACAL_ABI);
  const char *v = !a && !b && !c ? "ok" : a == ACAL_ERR_ABI_MISMATCH && b == a && c == a ? "mismatch" : "mixed";
  printf("%s (problem %d, detect work %d, tracker %d; sizeof(acal_detect_work) %zu)\n", v, (int)a, (int)b, (int)c, sizeof w);
  return 0;
}
EOF
export PKG_CONFIG_PATH="$tmp/root$prefix/lib/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$tmp/root"
for pc in activecal activecal-float; do
  flags=$(pkg-config --cflags --libs $pc) || { echo "FAIL install/$pc-pkg-config"; continue; }
  if cc -std=c11 -Wall -Wextra -Werror "$tmp/app.c" $flags -o "$tmp/app-$pc" 2>"$tmp/err" &&
     LD_LIBRARY_PATH="$tmp/root$prefix/lib" "$tmp/app-$pc" "$tmp/s.acal" > "$tmp/out" && grep -q '^fx ' "$tmp/out"; then
    echo "PASS install/$pc-shared-build-and-run: $(cat "$tmp/out")"
  else echo "FAIL install/$pc-shared-build-and-run: $(head -c 300 "$tmp/err") $(cat "$tmp/out")"; fi
  if cc -std=c11 "$tmp/app.c" $(pkg-config --cflags $pc) "$tmp/root$prefix/lib/lib$pc.a" -lm -o "$tmp/apps-$pc" && "$tmp/apps-$pc" "$tmp/s.acal" | grep -q '^fx '; then
    echo "PASS install/$pc-static"; else echo "FAIL install/$pc-static"; fi
  # the Cflags carry every limit of acal/config.h, and a program built with
  # them passes the ABI checks; one built with docs/tracking.md's 640 x 480
  # frame limits instead gets ACAL_ERR_ABI_MISMATCH from every init
  cflags=$(pkg-config --cflags $pc)
  missing=
  for n in $(sed -n 's/^#ifndef \(ACAL_[A-Z_]*\)$/\1/p' include/acal/config.h | grep -vx ACAL_CONFIG_H); do
    case " $cflags " in *" -D$n="*) ;; *) missing="$missing $n";; esac
  done
  if [ -z "$missing" ]; then echo "PASS install/$pc-cflags-carry-every-limit"; else echo "FAIL install/$pc-cflags-carry-every-limit: missing$missing in '$cflags'"; fi
  vga=$(printf '%s\n' "$cflags" | sed 's/-DACAL_MAX_FRAME_WIDTH=[0-9]*/-DACAL_MAX_FRAME_WIDTH=640/; s/-DACAL_MAX_FRAME_HEIGHT=[0-9]*/-DACAL_MAX_FRAME_HEIGHT=480/')
  for build in same:ok vga:mismatch; do
    case $build in same*) f=$cflags;; *) f=$vga;; esac
    out=
    if cc -std=c11 -Wall -Wextra -Werror "$tmp/abi.c" $f "$tmp/root$prefix/lib/lib$pc.a" -lm -o "$tmp/abi-$pc" 2>"$tmp/err" &&
       out=$("$tmp/abi-$pc") && [ "${out%% *}" = "${build#*:}" ]; then
      echo "PASS install/$pc-abi-${build%%:*}-limits: $out"
    else echo "FAIL install/$pc-abi-${build%%:*}-limits: want ${build#*:}, got '$out' $(head -c 300 "$tmp/err")"; fi
  done
done
# the installed report tool finds its installed plotting script
"$tmp/root$prefix/bin/acal-sim" --points 4 --motions large -o "$tmp/r.acal"
"$tmp/root$prefix/bin/acal-calibrate" "$tmp/r.acal" -o "$tmp/r.json" >/dev/null 2>&1
if [ -s "$tmp/root$prefix/share/activecal/report.py" ] &&
   "$tmp/root$prefix/bin/acal-report" "$tmp/r.acal" "$tmp/r.json" -o "$tmp/rep" >/dev/null 2>&1 && [ -s "$tmp/rep/report.md" ]; then
  echo "PASS install/report-from-the-install"; else echo "FAIL install/report-from-the-install"; fi
make -s uninstall DESTDIR="$tmp/root" PREFIX=$prefix > /dev/null 2>&1
left=$(find "$tmp/root" -type f -o -type l | head -5)
if [ -z "$left" ]; then echo "PASS install/uninstall-removes-everything"; else echo "FAIL install/uninstall left: $left"; fi
