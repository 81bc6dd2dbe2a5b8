#!/bin/sh
# Run every test program of both precisions; each prints PASS/FAIL lines.
# A program that crashes or exits non-zero without a FAIL line counts as a
# failure of its own.  Ends with "N passed, N failed".
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top" || exit 1
export ACAL_DATA="${ACAL_DATA:-$top/../shared/data}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
pass=0 fail=0
run() { # name command...
  name=$1; shift
  out=$("$@" 2>&1); rc=$?
  printf '%s\n' "$out"
  p=$(printf '%s\n' "$out" | grep -c '^PASS ')
  f=$(printf '%s\n' "$out" | grep -c '^FAIL ')
  if [ "$rc" != 0 ] && [ "$f" = 0 ]; then
    echo "FAIL $name: exited with status $rc"
    f=1
  fi
  pass=$((pass + p)); fail=$((fail + f))
}
for b in build build-float; do
  for t in test_model test_session test_solver test_reliability test_plan test_active test_blob test_can; do
    run "$b/$t" "$b/san/test/$t"
  done
  run "$b/identify" sh tests/test_identify.sh "$b/san/test/test_identify"
  run "$b/cli" sh tests/test_cli.sh "$b/san/bin"
  run "$b/noalloc" "$b/test/test_noalloc"
done
run "build/test_eigen" build/san/test/test_eigen
run "readme-example" sh tests/test_readme.sh
run "no-heap" sh tests/test_noheap.sh build/libactivecal.a build-float/libactivecal.a
for b in build build-float; do
  for t in session solver plan blob can; do run "fuzz-smoke $b $t" sh tests/fuzz/run.sh "$b/fuzz/fuzz_$t" "$t" "${FUZZ_SMOKE_SECONDS:-10}"; done
done
run "valgrind" sh tests/test_valgrind.sh build/bin
run "paper-reduced" sh tests/test_paper.sh
run "install" sh tests/test_install.sh
run "deb" sh tests/test_deb.sh
run "export" sh tests/test_export.sh build/bin
run "report" sh tests/test_report.sh build/bin
run "images" sh tests/test_images.sh build/bin
run "poses" sh tests/test_poses.sh build/bin
run "collect" sh tests/test_collect.sh build/bin
run "realframes" sh tests/test_realframes.sh build/bin
if out=$(sh port/mps2/cross.sh build-cross 2>&1); then
  echo "PASS cross/build-and-budget: $(printf '%s\n' "$out" | grep '^budget')"; pass=$((pass + 1))
else
  printf '%s\n' "$out" | tail -20; echo "FAIL cross/build-and-budget"; fail=$((fail + 1))
fi
run "firmware" sh port/mps2/firmware-test.sh build-cross
run "lint" sh tests/test_lint.sh
run "can-dbc" sh tests/test_can_dbc.sh build/bin
run "vmtest" sh tests/vm/run.sh
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
