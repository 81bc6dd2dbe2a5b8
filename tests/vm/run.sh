#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make vmtest: the port layer and acald against real kernel drivers.  Boots a
# Debian kernel (unpacked, not installed) under qemu with an initramfs of
# busybox, the drivers' modules (vcan, vivid, gpio-sim built out of tree) and
# static test programs; tests/vm/guest.sh runs inside.  Prints each test's
# PASS/FAIL line; never skips: no qemu or kernel is a failure.
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top" || exit 1
cache=${ACAL_VM_CACHE:-$top/build/vm}
out=$top/build/vmtest
log=$out/console.log
mkdir -p "$out"
command -v qemu-system-x86_64 >/dev/null || { echo "FAIL vm/qemu: qemu-system-x86_64 missing (Debian: qemu-system-x86; make deps)"; exit 1; }
[ -f /usr/lib/x86_64-linux-gnu/libgpiod.a ] || { echo "FAIL vm/libgpiod: libgpiod.a missing (Debian: libgpiod-dev)"; exit 1; }
command -v cansend >/dev/null || { echo "FAIL vm/can-utils: cansend missing (Debian: can-utils)"; exit 1; }
sh tests/vm/assets.sh "$cache" > "$out/assets.log" 2>&1 || { tail -5 "$out/assets.log"; echo "FAIL vm/assets: kernel, busybox, gpio-sim or v4l2loopback could not be had (see $out/assets.log)"; exit 1; }
kver=$(cat "$cache/kver")
root=$cache/root
# static programs: the daemon, the robot, the protocol tool, the port tests
rm -rf "$out/initramfs" && mkdir -p "$out/initramfs/bin" "$out/initramfs/proc" "$out/initramfs/sys" "$out/initramfs/dev" "$out/initramfs/tmp" "$out/initramfs/modules" "$out/initramfs/lib64" "$out/initramfs/lib/x86_64-linux-gnu"
I=$out/initramfs
CF="-std=c11 -O2 -Wall -Wextra -Werror -D_DEFAULT_SOURCE -Iinclude -Itools -Iport/linux -DACAL_MAX_POINTS=1024 -DACAL_MAX_STATIONS=256"
LIB="lib/*.c $(sed -n 's/^TOOL_HELPERS *= *//p' tests/lists.mk | sed 's|[^ ][^ ]*|tools/&.c|g')"
for p in $(sed -n 's/^DAEMONS *= *//p' tests/lists.mk); do
  gcc -static $CF tools/$p.c port/linux/*.c $LIB -lgpiod -lm -o "$I/bin/$p" 2>"$out/build.log" || { cat "$out/build.log"; echo "FAIL vm/build-$p"; exit 1; }
done
gcc -static $CF tools/acal-canmsg.c $LIB -lm -o "$I/bin/acal-canmsg" || { echo "FAIL vm/build-acal-canmsg"; exit 1; }
gcc -static $CF tests/vm/port_test.c port/linux/*.c lib/*.c -lgpiod -lm -o "$I/bin/port_test" || { echo "FAIL vm/build-port_test"; exit 1; }
gcc -static -O2 -Wall -Wextra -Werror tests/vm/vmtool.c -o "$I/bin/vmtool" || { echo "FAIL vm/build-vmtool"; exit 1; }
cp "$root/bin/busybox" "$I/bin/busybox"
for a in $("$I/bin/busybox" --list); do [ -e "$I/bin/$a" ] || ln -s busybox "$I/bin/$a"; done
for p in cansend candump; do cp "$(command -v $p)" "$I/bin/"; done
cp /lib64/ld-linux-x86-64.so.2 "$I/lib64/" && cp /lib/x86_64-linux-gnu/libc.so.6 "$I/lib/x86_64-linux-gnu/"
: > "$I/modules.order"
for m in can-dev vcan can can-raw rc-core cec mc videodev videobuf2-common videobuf2-v4l2 videobuf2-memops videobuf2-vmalloc \
         videobuf2-dma-contig v4l2-dv-timings v4l2-tpg vivid configfs; do
  f=$(find "$root/lib/modules/$kver" -name "$m.ko" | head -1)
  [ -n "$f" ] || { echo "FAIL vm/module-$m: not in linux-image-$kver"; exit 1; }
  cp "$f" "$I/modules/" && echo "$m" >> "$I/modules.order"
done
cp "$cache/gpio-sim/gpio-sim.ko" "$cache/v4l2loopback/v4l2loopback.ko" "$I/modules/"
cp tests/vm/guest.sh "$I/init" && chmod +x "$I/init"
(cd "$I" && find . | cpio -o -H newc 2>/dev/null | gzip -1) > "$out/initramfs.gz"
accel=tcg
grep -qE 'vmx|svm' /proc/cpuinfo && [ -w /dev/kvm ] && accel=kvm
echo "vm: booting $kver under qemu ($accel)"
timeout ${VMTEST_TIMEOUT:-900} qemu-system-x86_64 -accel $accel -cpu max -M q35 -m 1024 -smp 1 -nodefaults -display none -no-reboot \
  -serial stdio -device isa-debug-exit,iobase=0xf4,iosize=0x04 -kernel "$root/boot/vmlinuz-$kver" -initrd "$out/initramfs.gz" \
  -append "console=ttyS0 rdinit=/init panic=-1 quiet loglevel=3" > "$log" 2>&1
qrc=$?
tr -d '\r' < "$log" > "$log.txt"
grep -E '^(PASS|FAIL) |^    ' "$log.txt"
if ! grep -q '^VMTEST-END' "$log.txt"; then
  tail -20 "$log.txt"
  echo "FAIL vm/guest-completed: qemu exit $qrc without VMTEST-END (see $log)"
  exit 1
fi
# the published results against the simulated cell's truth: the rendered
# camera (e2e) and the camera on a v4l2loopback device (e2e-v4l2)
build/bin/acal-sim --truth "$out/truth.json" -o /dev/null || { echo "FAIL vm/truth"; exit 1; }
for run in e2e:RESULT e2e-v4l2:CAMERA-RESULT; do
name=${run%%:*} tag=${run#*:}
sed -n "/^$tag-JSON-BEGIN/,/^$tag-JSON-END/p" "$log.txt" | sed '1d;$d' > "$out/$name.json"
python3 - "$out/$name.json" "$out/truth.json" "$name" <<'PY'
# Tolerances: the robot reports its poses with the paper's measurement noise
# (0.05 mm, 0.03 deg), the sigmas are station-clustered (acald's default), so
# each error must be within 5 sigma, with a floor (0.2 px on the intrinsics,
# 0.15 mm on t_cg) for what no sigma holds (the discs' residual perspective
# bias, docs/tracking.md); and each sigma must be small (1 px, 0.5 mm), so that
# a calibration that pins nothing down cannot pass by its large sigmas.
import json, sys
try:
    r = json.load(open(sys.argv[1])); t = json.load(open(sys.argv[2]))
except Exception as e:
    print("FAIL vm/%s-result-matches-truth: %s" % (sys.argv[3], e)); sys.exit(1)
bad = []
for k in ("fx", "fy", "u0", "v0"):
    e, s = abs(r["camera"][k] - t["camera"][k]), r["sigma"][k]
    print("    %-4s %.3f truth %.3f sigma %.3f px: error %.1f sigma" % (k, r["camera"][k], t["camera"][k], s, e / s if s else 0))
    if e > max(5 * s, 0.2) or not 0 < s <= 1.0: bad.append(k)
for i in range(3):
    e, s = abs(r["hand_eye"]["t"][i] - t["hand_eye"]["t"][i]), r["sigma"]["t"][i]
    print("    t%d   %.3f truth %.3f sigma %.3f mm: error %.1f sigma" % (i, r["hand_eye"]["t"][i], t["hand_eye"]["t"][i], s, e / s if s else 0))
    if e > max(5 * s, 0.15) or not 0 < s <= 0.5: bad.append("t%d" % i)
if not r.get("rms_px", 99) < 0.5: bad.append("rms %s px" % r.get("rms_px"))
print(("FAIL" if bad else "PASS") + " vm/%s-result-matches-truth: intrinsics within max(5 sigma, 0.2 px) with sigma <= 1 px, t_cg within max(5 sigma, 0.15 mm) with sigma <= 0.5 mm%s" % (sys.argv[3], (": " + ", ".join(bad)) if bad else ""))
PY
done
# eye-to-hand (e2e-eye-to-hand-v4l2-camera): camera -> base against the
# static-camera cell's truth, and the result on the bus (its mount bit checked
# in the guest) carrying the file's camera -> base.  Tolerances as above, in
# this cell's units: the camera is 700 mm away with f 1200 px, so the floors are
# 0.3 px on the intrinsics, 0.15 mm and 0.01 deg on camera -> base; the sigmas
# must stay below 3 px, 1 mm and 0.1 deg
sed -n "/^E2H-CAN-BEGIN/,/^E2H-CAN-END/p" "$log.txt" | sed '1d;$d' > "$out/e2h-can.txt"
sed -n "/^E2H-RESULT-JSON-BEGIN/,/^E2H-RESULT-JSON-END/p" "$log.txt" | sed '1d;$d' > "$out/e2h.json"
build/bin/acal-sim --mount eye-to-hand --points 5 --truth "$out/e2h-truth.json" -o /dev/null || { echo "FAIL vm/e2h-truth"; exit 1; }
python3 - "$out/e2h.json" "$out/e2h-truth.json" e2e-eye-to-hand-v4l2-camera "$out/e2h-can.txt" <<'PY'
import json, re, sys
name = sys.argv[3]
try:
    r = json.load(open(sys.argv[1])); t = json.load(open(sys.argv[2]))
    can = open(sys.argv[4]).read().split("\n")[0]
    cb, cbt, s = r["camera_base"], t["camera_base"], r["sigma"]
except Exception as e:
    print("FAIL vm/%s-result-matches-truth: %s" % (name, e)); sys.exit(1)
bad = []
if r.get("mount") != "eye-to-hand" or r.get("points_frame") != "gripper": bad.append("mount %s, points in %s" % (r.get("mount"), r.get("points_frame")))
for k in ("fx", "fy", "u0", "v0"):
    e, sg = abs(r["camera"][k] - t["camera"][k]), s[k]
    print("    %-4s %.3f truth %.3f sigma %.3f px: error %.1f sigma" % (k, r["camera"][k], t["camera"][k], sg, e / sg if sg else 0))
    if e > max(5 * sg, 0.3) or not 0 < sg <= 3: bad.append(k)
for i in range(3):
    e, sg = abs(cb["t"][i] - cbt["t"][i]), s["t"][i]
    print("    camera -> base t%d %.3f truth %.3f sigma %.3f mm: error %.1f sigma" % (i, cb["t"][i], cbt["t"][i], sg, e / sg if sg else 0))
    if e > max(5 * sg, 0.15) or not 0 < sg <= 1: bad.append("t%d" % i)
for i, n in enumerate(("roll", "pitch", "yaw")):
    e, sg = abs((cb["rpy_deg"][i] - cbt["rpy_deg"][i] + 180) % 360 - 180), s["rpy_deg"][i]
    print("    camera -> base %-5s %.4f truth %.4f sigma %.4f deg: error %.1f sigma" % (n, cb["rpy_deg"][i], cbt["rpy_deg"][i], sg, e / sg if sg else 0))
    if e > max(5 * sg, 0.01) or not 0 < sg <= 0.1: bad.append(n)
if not r.get("rms_px", 99) < 0.5: bad.append("rms %s px" % r.get("rms_px"))
print(("FAIL" if bad else "PASS") + " vm/%s-result-matches-truth: intrinsics within max(5 sigma, 0.3 px) with sigma <= 3 px, camera -> base within max(5 sigma, 0.15 mm / 0.01 deg) with sigma <= 1 mm / 0.1 deg%s" % (name, (": " + ", ".join(bad)) if bad else ""))
# the bus carries the file's camera -> base (float32)
v = dict((m.group(1), float(m.group(2))) for m in re.finditer(r" (\w+) ([-+0-9.eE]+)\+-", can))
d = [abs(v.get(k, 1e9) - cb["t"][i]) for i, k in enumerate(("tx", "ty", "tz"))]
print(("PASS" if max(d) <= 0.01 else "FAIL") + " vm/e2e-eye-to-hand-can-result-is-camera-base: CAN tx ty tz %s, the file's camera_base t %s" %
      (" ".join("%.3f" % v.get(k, float("nan")) for k in ("tx", "ty", "tz")), " ".join("%.3f" % x for x in cb["t"])))
PY
