#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Run every test program of both precisions (the unit tests under GCC's and
# clang's sanitizers); each prints PASS/FAIL lines.
# A program that crashes or exits non-zero without a FAIL line counts as a
# failure of its own.  Ends with "N passed, N failed".
# `run.sh check` runs only the unit tests of both precisions (make check).
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top" || exit 1
export ACAL_DATA="${ACAL_DATA:-$top/../shared/data}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
log=$(mktemp) vmlog=$(mktemp) vmpid=
trap 'rm -f "$log" "$vmlog"; [ -n "$vmpid" ] && kill -- "-$vmpid" 2>/dev/null' EXIT
pass=0 fail=0
list() { sed -n "s/^$1 *= *//p" tests/lists.mk; } # a list of tests/lists.mk
for v in UNIT_TESTS FUZZ_TARGETS; do
  [ -n "$(list $v)" ] || { echo "FAIL lists: tests/lists.mk has no $v line"; fail=$((fail + 1)); }
done
run() { # name command...
  name=$1; shift
  t0=$(date +%s)
  out=$("$@" 2>&1); rc=$?
  tally "$name" "$t0"
}
tally() { # name start-time; counts $out and $rc
  name=$1
  printf '%s\n' "$out"
  echo "time $name: $(($(date +%s) - $2)) s" # to see where CI's minutes go
  p=$(printf '%s\n' "$out" | grep -c '^PASS ')
  f=$(printf '%s\n' "$out" | grep -c '^FAIL ')
  if [ "$rc" != 0 ] && [ "$f" = 0 ]; then
    echo "FAIL $name: exited with status $rc"
    f=1
  fi
  pass=$((pass + p)); fail=$((fail + f))
}
# The VM (one core under TCG, about 7 minutes) runs beside the other tests,
# which yield the CPU to it: the guest's timeouts are set for a whole core.
if [ "${1:-}" != check ]; then
  vm0=$(date +%s)
  setsid sh tests/vm/run.sh > "$vmlog" 2>&1 & # its own group, for the trap's kill
  vmpid=$!
  renice -n 10 -p $$ > /dev/null || echo "note: renice failed; the VM shares the CPU evenly"
fi
for b in build build-float; do
  for t in $(list UNIT_TESTS); do
    for s in san san-clang; do # GCC's sanitizers, then clang's (float-to-int checks too)
      [ "$s" = san-clang ] && [ "${1:-}" = check ] && continue
      # the solver's Monte-Carlo checks convert no float to an integer that
      # the other programs do not: a minute of CI saved
      [ "$s" = san-clang ] && [ "$t" = test_solver ] && continue
      n=$b; [ "$s" = san-clang ] && n=$b/clang
      if [ -f "tests/$t.sh" ]; then run "$n/${t#test_}" sh "tests/$t.sh" "$b/$s/test/$t"
      else run "$n/$t" "$b/$s/test/$t"; fi
    done
  done
  [ "${1:-}" = check ] || run "$b/cli" sh tests/test_cli.sh "$b/san/bin"
  run "$b/noalloc" "$b/test/test_noalloc"
  run "$b/layering" sh tests/test_layering.sh "$b/obj" # no circle among lib/'s files
done
run "build/test_eigen" build/san/test/test_eigen
if [ "${1:-}" = check ]; then
  echo "$pass passed, $fail failed"
  [ "$fail" = 0 ]; exit
fi
run "readme-example" sh tests/test_readme.sh
run "python" sh tests/test_python.sh
run "no-heap" sh tests/test_noheap.sh build/libactivecal.a build-float/libactivecal.a
for b in build build-float; do
  for t in $(list FUZZ_TARGETS); do run "fuzz-smoke $b $t" sh tests/fuzz/run.sh "$b/fuzz/fuzz_$t" "$t" "${FUZZ_SMOKE_SECONDS:-5}"; done
done
run "valgrind" sh tests/test_valgrind.sh build/bin
# the benchmark's own checks (Ceres' analytic Jacobians against autodiff, every
# solver at activecal's cost); asserts no speed
if out=$(build/bin/acal-bench --points 2,20 --seconds 0 --no-dense-lm 2>&1); then
  echo "PASS bench/checks: $(printf '%s\n' "$out" | grep -c 'cost - activecal-double') solver costs agree, Jacobians checked"; pass=$((pass + 1))
else
  printf '%s\n' "$out" | tail -5; echo "FAIL bench/checks: acal-bench exited non-zero"; fail=$((fail + 1))
fi
run "paper-reduced" sh tests/test_paper.sh
run "install" sh tests/test_install.sh
run "deb" sh tests/test_deb.sh
for b in build build-float; do run "$b/export" sh tests/test_export.sh "$b/bin"; done
for b in build build-float; do run "$b/lens" sh tests/test_lens.sh "$b/bin"; done
run "report" sh tests/test_report.sh build/bin
run "frames" sh tests/test_frames.sh
run "images" sh tests/test_images.sh build/bin
run "poses" sh tests/test_poses.sh build/bin
run "stations" sh tests/test_stations.sh build/bin
run "aravis" sh tests/test_aravis.sh build/san/test/test_aravis build/bin
run "robot model" sh tests/test_robot_model.sh build/bin
run "sigmas" sh tests/test_sigmas.sh build/bin
run "collect" sh tests/test_collect.sh build/bin
run "opencv" sh tests/test_opencv.sh build/bin
run "realframes" sh tests/test_realframes.sh build/bin
if out=$(sh port/mps2/cross.sh build-cross 2>&1); then
  echo "PASS cross/build-and-budget: $(printf '%s\n' "$out" | grep '^budget' | paste -sd ';' -)"; pass=$((pass + 1))
else
  printf '%s\n' "$out" | tail -20
  echo "FAIL cross/build-and-budget: $(printf '%s\n' "$out" | grep '^FAIL' | sed 's/^FAIL //' | paste -sd ';' -)"; fail=$((fail + 1))
fi
run "firmware" sh port/mps2/firmware-test.sh build-cross
run "lint" sh tests/test_lint.sh
run "can-dbc" sh tests/test_can_dbc.sh build/bin
wait "$vmpid"; rc=$? vmpid=
out=$(cat "$vmlog")
tally "vmtest" "$vm0"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
