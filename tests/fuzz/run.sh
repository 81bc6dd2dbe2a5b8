#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Run one libFuzzer target for a bounded time on its committed seed corpus
# and regression inputs.  Prints a PASS/FAIL line (the test runner's format).
# usage: tests/fuzz/run.sh BINARY NAME SECONDS
bin=$1 name=$2 secs=$3
dir=$(dirname "$bin")
work="$dir/corpus-$name"
mkdir -p "$work"
if [ ! -x "$bin" ]; then echo "FAIL fuzz/$name: $bin not built (needs clang and libclang-rt-14-dev: make deps)"; exit 1; fi
log="$dir/$name.log"
"$bin" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
  -artifact_prefix="$dir/$name-" "$work" "tests/fuzz/corpus/$name" "tests/fuzz/regress/$name" >"$log" 2>&1
rc=$?
runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')
if [ "$rc" = 0 ]; then
  echo "PASS fuzz/$name: ${runs:-?} inputs in ${secs}s, no crash"
else
  echo "FAIL fuzz/$name: exit $rc; see $log and $dir/$name-crash-*; add the input to tests/fuzz/regress/$name/"
  grep -E 'ERROR|SUMMARY|runtime error' "$log" | head -5
  exit 1
fi
