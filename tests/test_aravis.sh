#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# GenICam cameras through Aravis, no hardware: the backend's tests
# (tests/test_aravis.c) against Aravis' in-process simulated camera and its
# GigE Vision one on the loopback interface (arv-fake-gv-camera-0.8, killed
# to unplug it), then acald --camera aravis:... opening, refusing a missing
# camera, a format and a trigger source it does not offer.
# Usage: tests/test_aravis.sh TEST-BINARY BIN-DIR (acald's)
t=${1:-build/san/test/test_aravis} bin=${2:-build/bin}
fake=arv-fake-gv-camera-0.8
for need in "$t" "$bin/acald"; do [ -x "$need" ] || { echo "FAIL aravis/prerequisites: $need not built (make test-build)"; exit 1; }; done
command -v $fake >/dev/null || { echo "FAIL aravis/prerequisites: $fake not found (Debian: aravis-tools; make deps)"; exit 1; }
log=$(mktemp)
serial=ACAL$$
$fake -i 127.0.0.1 -s "$serial" > "$log" 2>&1 &
gv=$!
trap 'kill -9 $gv 2>/dev/null; rm -f "$log"' EXIT
sleep 1
t0=$(date +%s)
# GLib's type system keeps its allocations to the end: no leak check here
ASAN_OPTIONS=detect_leaks=0 ARAVIS_GV_PID=$gv ARAVIS_GV_NAME="Aravis-Fake-$serial" "$t"
rc=$?
echo "    backend tests: $(($(date +%s) - t0)) s"
acald() { # name expected-status grep-pattern acald-arguments...
  name=$1 want=$2 pat=$3; shift 3
  out=$("$bin/acald" --can nosuchcan0 "$@" 2>&1); got=$?
  if [ "$got" = "$want" ] && printf '%s\n' "$out" | grep -q -- "$pat"; then echo "PASS aravis/acald-$name"
  else echo "FAIL aravis/acald-$name: exit $got (want $want, '$pat'): $(printf '%s' "$out" | head -c 300)"; fi
}
# the camera opens: the missing CAN interface is what stops it
acald opens-fake 2 'CAN socket\|nosuchcan0' --camera aravis:Fake_1
acald opens-fake-mono16 2 'CAN socket\|nosuchcan0' --camera aravis:Fake_1 --pixel-format Mono16 --exposure-us 2000 --camera-trigger free
acald missing-camera 2 "aravis:NoSuchCam: camera not found" --camera aravis:NoSuchCam
acald format-refused 2 "does not offer pixel format Mono12p (it offers.*Mono16" --camera aravis:Fake_1 --pixel-format Mono12p
acald trigger-refused 2 "no trigger source Line9 (it offers Line0, Software)" --camera aravis:Fake_1 --camera-trigger Line9
acald options-need-aravis 2 "are for --camera aravis:NAME" --camera /dev/video0 --pixel-format Mono8
exit $rc
