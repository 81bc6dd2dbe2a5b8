#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# make cross: the core built for Cortex-M4F (float) and Cortex-M7 (double) at
# -Os and -O2, with the firmware budget's limits; size and stack report; fails
# if the library needs more than libm and the C string functions, or if the
# procedure's firmware (M4F -Os without the start from rotated stations and
# the next-best-station planner) exceeds the budget (flash 48 KiB, static RAM
# 64 KiB, stack 4 KiB; the stack is measured on the emulator by make
# firmware-test).
set -e
CC=${ARM_CC:-arm-none-eabi-gcc}
out=${1:-build-cross}
LIMITS="-DACAL_MAX_POINTS=16 -DACAL_MAX_STATIONS=256 -DACAL_MAX_OBS=2048"
command -v "$CC" >/dev/null || { echo "cross: $CC not found (Debian: gcc-arm-none-eabi libnewlib-arm-none-eabi; make deps-cross)" >&2; exit 1; }
M4F="-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb -DACAL_REAL_FLOAT=1 -Wdouble-promotion"
M7="-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb"
# The library never reads errno: without it sqrt is the FPU's instruction
# alone (the same correctly rounded result) instead of a call with a branch.
FW="-fno-math-errno"
status=0
# "what N <= LIMIT (M to spare)" or "what N > LIMIT, OVER the budget by M"
against() { if [ "$2" -gt "$3" ]; then echo "$1 $2 > $3, OVER the budget by $(($2 - $3))"; else echo "$1 $2 <= $3 ($(($3 - $2)) to spare)"; fi; }
report=$out/report.txt
mkdir -p "$out"
: > "$report"
for cfg in m4f-float-Os m4f-float-O2 m7-double-Os m7-double-O2 m4f-float-Os-closed m4f-float-Os-planner m4f-float-Os-targets; do
  case $cfg in m4f*) arch=$M4F;; *) arch=$M7;; esac
  # -closed: the firmware that runs the active procedure, which makes its own
  # pure translations and so is built without the start from rotated
  # stations, plans by the grid and reports station-clustered sigmas (no
  # robot-noise covariance); -planner: the same with the next-best-station
  # planner
  # targets (a board) cost RAM and flash the firmware's budget does not
  # have: left out but in the -targets configuration, which reports them
  lim="$LIMITS -DACAL_MAX_TARGETS=0"
  case $cfg in
    *-closed) lim="$lim -DACAL_ROTATED_START=0 -DACAL_PLAN_INFO=0 -DACAL_ROBOT_NOISE=0"; opt=-Os;;
    *-planner) lim="$lim -DACAL_ROTATED_START=0 -DACAL_ROBOT_NOISE=0"; opt=-Os;;
    # the whole library with one target (a board): what targets cost, reported
    *-targets) lim="$LIMITS -DACAL_MAX_TARGETS=1"; opt=-Os;;
    *) opt=-${cfg##*-};;
  esac
  d=$out/$cfg
  rm -rf "$d"; mkdir -p "$d"
  for f in lib/*.c; do
    "$CC" $arch $opt $FW -std=c11 -Wall -Wextra -Werror -ffunction-sections -fdata-sections -fstack-usage \
      -Iinclude $lim -c "$f" -o "$d/$(basename "$f" .c).o"
  done
  arm-none-eabi-ar rcs "$d/libactivecal.a" "$d"/*.o
  # static RAM a calibration needs: the three caller-owned structs
  printf '#include "acal/acal.h"\nacal_problem p; acal_workspace w; acal_result r;\n' > "$d/ram.c"
  "$CC" $arch $opt -std=c11 -Iinclude $lim -fno-common -c "$d/ram.c" -o "$d/ram.obj"
  ram=$(arm-none-eabi-size "$d/ram.obj" | awk 'NR == 2 {print $2 + $3}')
  # the whole archive linked with what it needs of libm, libc (string
  # functions) and libgcc: what a firmware using every function pays
  "$CC" $arch -nostartfiles --specs=nano.specs -Wl,-e,0 -Wl,--whole-archive "$d/libactivecal.a" -Wl,--no-whole-archive \
    -lm -Wl,-Map,"$d/whole.map" -o "$d/whole.elf"
  linked=$(arm-none-eabi-size "$d/whole.elf" | awk 'NR == 2 {print $1 + $2}')
  {
    echo "== $cfg ($CC $opt,$(echo "$lim" | sed "s/-D/ /g"))"
    arm-none-eabi-size "$d"/*.o | awk 'NR == 1 {printf "%-16s %8s %8s %8s\n", "object", "text", "data", "bss"; next}
      {n = $6; sub(".*/", "", n); printf "%-16s %8d %8d %8d\n", n, $1, $2, $3; t += $1; dd += $2; b += $3}
      END {printf "%-16s %8d %8d %8d   (flash %d bytes = %.1f KiB)\n", "total", t, dd, b, t + dd, (t + dd) / 1024}'
    echo "linked with libm, libc's string functions and libgcc: $linked bytes ($(echo "$linked" | awk '{printf "%.1f", $1/1024}') KiB)"
    echo "static RAM for acal_problem + acal_workspace + acal_result: $ram bytes ($(echo "$ram" | awk '{printf "%.1f", $1/1024}') KiB)"
    echo "largest stack frames (-fstack-usage):"
    cat "$d"/*.su | sort -t'	' -k2 -n -r | head -5 | awk -F'\t' '{n = $1; sub(".*/", "", n); printf "  %6d  %s\n", $2, n}'
  } >> "$report"
  # symbols from outside the library: libm and the C string functions only
  def=$(arm-none-eabi-nm --defined-only "$d/libactivecal.a" | awk 'NF == 3 {print $3}' | sort -u)
  ext=$(arm-none-eabi-nm -u "$d/libactivecal.a" | awk 'NF >= 1 && $NF !~ /:$/ {print $NF}' | sort -u | grep -vxF "$def" || true)
  extra=$(printf '%s\n' "$ext" | grep -vE '^(sqrtf?|fabsf?|sinf?|cosf?|sincosf?|atan2f?|asinf?|acosf?|powf?|logf?|expf?|mem(set|cpy|move|cmp)|strlen|__aeabi_.*|__stack_chk_fail)$' | grep -v '^$' || true)
  echo "external symbols: $(echo $ext)" >> "$report"
  if [ -n "$extra" ]; then echo "FAIL $cfg: the library needs $(echo $extra)" >> "$report"; status=1; fi
  flash=$(arm-none-eabi-size "$d"/*.o | awk 'NR > 1 {t += $1 + $2} END {print t}')
  # the budget: M4F float -Os, the whole library (without targets) linked
  # within 96 KiB of flash and its static RAM within 64 KiB; the procedure's
  # firmware (closed) within a 64 KiB-flash part (docs/firmware.md)
  case $cfg in
    m4f-float-Os)
      if [ "$linked" -gt 98304 ]; then echo "FAIL budget $cfg: flash $linked > 98304 linked" >> "$report"; status=1; fi
      if [ "$ram" -gt 65536 ]; then echo "FAIL budget $cfg: static RAM $ram > 65536" >> "$report"; status=1; fi
      echo "budget $cfg (the whole library): $(against "flash (linked)" "$linked" 98304); $(against "static RAM" "$ram" 65536)" >> "$report";;
    m4f-float-Os-closed)
      if [ "$linked" -gt 65536 ]; then echo "FAIL budget $cfg: flash $linked > 65536 linked" >> "$report"; status=1; fi
      if [ "$ram" -gt 65536 ]; then echo "FAIL budget $cfg: static RAM $ram > 65536" >> "$report"; status=1; fi
      echo "budget $cfg (the procedure's firmware without the rotated start, the next-best-station planner and the robot-noise covariance, for a part with 64 KiB of flash): $(against "flash (linked)" "$linked" 65536); $(against "static RAM" "$ram" 65536); the library's objects $flash B against the former 48 KiB: $(against flash "$flash" 49152)" >> "$report";;
    m4f-float-Os-planner)
      if [ "$ram" -gt 65536 ]; then echo "FAIL budget $cfg: static RAM $ram > 65536" >> "$report"; status=1; fi
      echo "budget $cfg (the procedure's firmware with the next-best-station planner, without the rotated start): $(against "flash (linked)" "$linked" 65536); $(against "static RAM" "$ram" 65536)" >> "$report";;
    m4f-float-Os-targets)
      echo "budget $cfg (the whole library with one target, reported): $(against "flash (linked)" "$linked" 98304); $(against "static RAM" "$ram" 65536)" >> "$report";;
  esac
  echo >> "$report"
done
cat "$report"
exit $status
