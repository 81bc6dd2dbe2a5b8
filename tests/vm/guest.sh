#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Runs as the test guest's /init: load the drivers, run the port-layer and
# daemon tests against them, print PASS/FAIL lines, end qemu.
export PATH=/bin
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev
mkdir -p /tmp /sys/kernel/config && mount -t tmpfs tmp /tmp
echo "VMTEST-BEGIN $(uname -r)"
for m in $(cat /modules.order); do insmod /modules/$m.ko 2>/tmp/insmod.err || echo "FAIL vm/insmod-$m: $(cat /tmp/insmod.err)"; done
mount -t configfs none /sys/kernel/config
insmod /modules/gpio-sim.ko 2>/tmp/insmod.err || echo "FAIL vm/insmod-gpio-sim: $(cat /tmp/insmod.err)"
vmtool vcan vcan0 && echo "PASS vm/vcan0-created" || echo "FAIL vm/vcan0-created"

port_test can vcan0
cap=""
for n in /sys/class/video4linux/*; do grep -q 'vid-cap' "$n/name" 2>/dev/null && { cap=/dev/$(basename "$n"); break; }; done
[ -n "$cap" ] && echo "PASS vm/vivid-capture-node $cap" || { echo "FAIL vm/vivid-capture-node: none in /sys/class/video4linux"; ls /sys/class/video4linux; dmesg | grep -i -E 'vivid|video' | tail -5; }
[ -n "$cap" ] && port_test v4l2 "$cap"
# a camera that offers only a mode beyond ACAL_MAX_FRAME_* (vivid's HDMI input at
# 3840x2160): the port layer refuses to grab it into a smaller buffer; acald
# refuses it at the start, naming both sizes and the limits to raise, before
# it opens the bus; at the normal size it goes on (to the missing interface)
if [ -n "$cap" ]; then
  port_test v4l2-large "$cap"
  acald --can nosuchcan0 --camera "$cap" > /tmp/big.log 2>&1; rc=$?
  if [ $rc = 2 ] && grep -q '3840x2160' /tmp/big.log && grep -q 'DACAL_MAX_FRAME_WIDTH=3840 -DACAL_MAX_FRAME_HEIGHT=2160' /tmp/big.log &&
     ! grep -q nosuchcan0 /tmp/big.log; then echo "PASS vm/acald-camera-beyond-limit-refused"; sed 's/^/    /' /tmp/big.log
  else echo "FAIL vm/acald-camera-beyond-limit-refused: exit $rc, want 2 with the frame size error: $(head -c 300 /tmp/big.log)"; fi
  port_test v4l2-normal "$cap"
  acald --can nosuchcan0 --camera "$cap" > /tmp/normal.log 2>&1; rc=$?
  if [ $rc = 2 ] && grep -q nosuchcan0 /tmp/normal.log && ! grep -q ACAL_MAX_FRAME /tmp/normal.log; then echo "PASS vm/acald-camera-normal-size-accepted"
  else echo "FAIL vm/acald-camera-normal-size-accepted: exit $rc, want 2 for the missing CAN interface only: $(head -c 300 /tmp/normal.log)"; fi
fi

g=/sys/kernel/config/gpio-sim/acal
mkdir -p $g/bank0 && echo 8 > $g/bank0/num_lines && echo acal-sim > $g/bank0/label && echo 1 > $g/live
chip=$(cat $g/bank0/chip_name 2>/dev/null); dev=$(cat $g/dev_name 2>/dev/null)
[ -n "$chip" ] && echo "PASS vm/gpio-sim-live $chip" || echo "FAIL vm/gpio-sim-live: no chip"
[ -n "$chip" ] && port_test gpio "$chip" "/sys/devices/platform/$dev/$chip" || { ls -l /dev/gpiochip* /sys/bus/gpio/devices/ 2>&1 | head; cat /sys/bus/gpio/devices/$chip/dev 2>&1; }

# ---- the daemon end to end: acal-robotsim and acald on vcan0, cansend starts it ----
# 3 plan levels (108 planned stations), not the default 5: TCG makes each station cost
# about a second, and the levels change nothing the test checks
A="--can vcan0 --steps 2 --levels 3 --once"
run_e2e() { # name expected-status robotsim-options -- acald-options; start command
  name=$1 want=$2 robot=$3 daemon=$4 start=$5 extra=$6
  # removed first: the background job truncates it only when it runs, and the
  # wait below must not find the previous run's 'first frame written'
  rm -f /tmp/robot.log
  acal-robotsim --can vcan0 --exit-idle-ms 60000 $robot > /tmp/robot.log 2>&1 &
  rp=$!
  case "$robot" in *--camera-out*) # the camera device has a format only after the first frame
    n=0; while ! grep -q 'first frame written' /tmp/robot.log 2>/dev/null && [ $n -lt 60 ]; do sleep 1; n=$((n + 1)); done;;
  esac
  acald $A $daemon > /tmp/acald.log 2>&1 &
  dp=$!
  sleep 1
  t0=$(date +%s)
  case "$start" in
    pull:*) echo pull-up > "${start#pull:}";;   # the start button: gpio-sim drives the input line
    *) cansend vcan0 "$start";;
  esac
  [ -n "$extra" ] && { sleep 3; cansend vcan0 "$extra"; }
  wait $dp; rc=$?
  t1=$(date +%s)
  kill $rp 2>/dev/null; wait $rp 2>/dev/null
  if [ "$rc" = "$want" ]; then echo "PASS vm/e2e-$name ($((t1 - t0)) s)"; else echo "FAIL vm/e2e-$name: acald exit $rc, want $want"; tail -5 /tmp/acald.log; tail -3 /tmp/robot.log; fi
  grep '^acald: \(calibrated\|pose frames\|calibration\|the robot\)' /tmp/acald.log | sed 's/^/    /'
}
candump -L vcan0 > /tmp/candump.log 2>&1 &
cdp=$!
gdir=/sys/devices/platform/$dev/$chip
# the robot reports its pose with the paper's measurement noise (the camera sees the true pose)
run_e2e calibrate 0 "--noise-t 0.05 --noise-r 0.03" "--result /tmp/result.json" 401#0101000000000000
kill $cdp 2>/dev/null
if [ -f /tmp/result.json ]; then
  echo "RESULT-JSON-BEGIN"; cat /tmp/result.json; echo "RESULT-JSON-END"
  cp /tmp/result.json /tmp/good.json
fi
n=$(grep -c ' vcan0 ' /tmp/candump.log)
acal-canmsg decode /tmp/candump.log > /tmp/decoded.txt 2>/tmp/decode.err
grep -q '^result valid 1' /tmp/decoded.txt && echo "PASS vm/candump-shows-result ($n frames logged)" || echo "FAIL vm/candump-shows-result: $(tail -2 /tmp/decode.err)"
grep '^result' /tmp/decoded.txt | sed 's/^/    /'

# a camera device instead of the rendered one: acal-robotsim renders the cell
# where it is into a v4l2loopback device, acald captures one frame a station
# from it (the default 5 plan levels: 246 stations; one frame a station is fast)
insmod /modules/v4l2loopback.ko video_nr=20 card_label=acal-camera exclusive_caps=0 2>/tmp/insmod.err ||
  echo "FAIL vm/insmod-v4l2loopback: $(cat /tmp/insmod.err)"
if [ -e /dev/video20 ]; then
  run_e2e v4l2-camera 0 "--noise-t 0.05 --noise-r 0.03 --camera-out /dev/video20" "--levels 5 --camera /dev/video20 --result /tmp/camera.json" 401#0101000000000000
  if [ -f /tmp/camera.json ]; then echo "CAMERA-RESULT-JSON-BEGIN"; cat /tmp/camera.json; echo "CAMERA-RESULT-JSON-END"; fi
  # eye-to-hand: the start command's mount bit (byte 1 bit 3); acal-robotsim
  # renders acal-sim's static-camera cell (the camera fixed 700 mm from 5 points
  # on the gripper) where the robot is, acald captures one frame a station; the
  # result on the bus says the mount and carries camera -> base.  2 initial steps
  # and 2 plan levels (about 110 stations, a minute or two under TCG).  The
  # start command fixes the cell's lens (model none, acal-canmsg start --mount
  # eye-to-hand --model none): the runs above identify it over the bus, and a
  # false tangential call (about 2% at this size, docs/planning.md) would only
  # widen this one seed's sigmas past the checks' bounds
  candump -L vcan0 > /tmp/candump-e2h.log 2>&1 &
  cdp=$!
  run_e2e eye-to-hand-v4l2-camera 0 "--noise-t 0.05 --noise-r 0.03 --mount eye-to-hand --points 5 --camera-out /dev/video20" \
    "--levels 2 --camera /dev/video20 --result /tmp/e2h.json" 401#010B000000000000
  kill $cdp 2>/dev/null
  if [ -f /tmp/e2h.json ]; then echo "E2H-RESULT-JSON-BEGIN"; cat /tmp/e2h.json; echo "E2H-RESULT-JSON-END"; fi
  acal-canmsg decode /tmp/candump-e2h.log > /tmp/decoded-e2h.txt 2>/tmp/decode.err
  grep -q '^command start .* mount eye-to-hand' /tmp/decoded-e2h.txt && grep -q '^result valid 1 .* mount eye-to-hand .*(camera -> base)' /tmp/decoded-e2h.txt &&
    echo "PASS vm/e2h-can-start-and-result-say-eye-to-hand" ||
    echo "FAIL vm/e2h-can-start-and-result-say-eye-to-hand: $(grep '^\(command\|result\)' /tmp/decoded-e2h.txt | head -3 | cut -c1-200) $(tail -1 /tmp/decode.err)"
  echo "E2H-CAN-BEGIN"; grep '^result' /tmp/decoded-e2h.txt; echo "E2H-CAN-END"
  port_test v4l2-output /dev/video20
else
  echo "FAIL vm/v4l2loopback-device: no /dev/video20"
fi

# faults: each must leave the good result untouched
run_e2e robot-silent 1 "--silent-after 3" "--result /tmp/result.json --timeout-ms 300 --retries 2" 401#0100000000000000
cmp -s /tmp/result.json /tmp/good.json && echo "PASS vm/silent-keeps-last-good" || echo "FAIL vm/silent-keeps-last-good"
run_e2e drops-duplicates 0 "--drop 0.03 --duplicate 0.1 --reorder 0.03 --stale 0.05 --seed 5" "--result /tmp/faulty.json --timeout-ms 400 --retries 10" 401#0100000000000000
grep -q '"camera"' /tmp/faulty.json 2>/dev/null && echo "PASS vm/faulty-bus-result-written" || echo "FAIL vm/faulty-bus-result-written"
run_e2e abort 3 "" "--result /tmp/result.json -v" 401#0100000000000000 401#0200000000000000
cmp -s /tmp/result.json /tmp/good.json && echo "PASS vm/abort-keeps-last-good" || echo "FAIL vm/abort-keeps-last-good"
ls /tmp/result.json.tmp.* >/dev/null 2>&1 && echo "FAIL vm/no-temporary-left" || echo "PASS vm/no-temporary-left"
# the status lines: busy while running, ok after success (acald keeps running here;
# the lines return to gpio-sim's pull when it exits)
acal-robotsim --can vcan0 --exit-idle-ms 60000 > /tmp/robot.log 2>&1 &
rp=$!
acald --can vcan0 --steps 2 --levels 3 --result /tmp/gpio.json --gpio-busy $chip:2 --gpio-ok $chip:3 > /tmp/acald.log 2>&1 &
dp=$!
sleep 1; cansend vcan0 401#0100000000000000; sleep 3
busy=$(cat $gdir/sim_gpio2/value)
n=0; while [ ! -f /tmp/gpio.json ] && [ $n -lt 120 ]; do sleep 1; n=$((n + 1)); done; sleep 1
ok=$(cat $gdir/sim_gpio3/value); idle=$(cat $gdir/sim_gpio2/value)
kill $dp $rp 2>/dev/null; wait $dp $rp 2>/dev/null
[ "$busy" = 1 ] && [ "$ok" = 1 ] && [ "$idle" = 0 ] && echo "PASS vm/e2e-gpio-status-lines: busy 1 while running; ok 1, busy 0 after success" ||
  echo "FAIL vm/e2e-gpio-status-lines: busy $busy while running; ok $ok busy $idle after"
# a second start while running is refused; the start button starts a run (aborted here)
acal-robotsim --can vcan0 --exit-idle-ms 60000 > /tmp/robot.log 2>&1 &
rp=$!
acald $A -v --result /tmp/result.json > /tmp/acald.log 2>&1 &
dp=$!
sleep 1; cansend vcan0 401#0100000000000000; sleep 2; cansend vcan0 401#0100000000000000; sleep 1; cansend vcan0 401#0200000000000000
wait $dp; kill $rp 2>/dev/null; wait $rp 2>/dev/null
grep -q 'start while busy: ignored' /tmp/acald.log && echo "PASS vm/e2e-start-while-busy-refused" || { echo "FAIL vm/e2e-start-while-busy-refused"; tail -3 /tmp/acald.log; }
run_e2e start-button 3 "" "--result /tmp/result.json -v --gpio-start $chip:4" pull:$gdir/sim_gpio4/pull 401#0200000000000000
grep -q 'start button' /tmp/acald.log && echo "PASS vm/e2e-start-button-starts" || echo "FAIL vm/e2e-start-button-starts"
cmp -s /tmp/result.json /tmp/good.json && echo "PASS vm/button-abort-keeps-last-good" || echo "FAIL vm/button-abort-keeps-last-good"

# last: the camera vanishes mid-stream (vivid unbound)
[ -n "$cap" ] && port_test v4l2-unplug "$cap" /sys/bus/platform/drivers/vivid/unbind vivid.0
echo "VMTEST-END"
vmtool exit 0
poweroff -f
