# SPDX-License-Identifier: Apache-2.0
# The lists of programs, in one place: the Makefile includes this file and the
# test scripts read it (tests/run.sh, tests/vm/run.sh).  Keep it to one
# "NAME = word word ..." line a list, so that sed can read it too.

# Host tools in C, built in both precisions; tests/test_cli.sh runs the
# sanitized build of each.
C_TOOLS = acal-sim acal-calibrate acal-mc acal-compare acal-plan acal-active acal-export acal-report acal-render acal-track acal-canmsg acal-poses acal-validate
# Benchmarks in C, built in both precisions, not sanitized (acal-bench, C++ with
# Ceres, is added in the double build).
BENCH_TOOLS = acal-bench-track
# Programs on the Linux port layer (libgpiod).
DAEMONS = acald acal-robotsim
# tools/NAME.c helpers linked into every tool, built once into libacaltools.a.
TOOL_HELPERS = common result_write result_read args checks sim plan_io tsai render poses options xval stations robot_model
# Unit test programs tests/NAME.c (sanitized); one with a tests/NAME.sh runs through it.
UNIT_TESTS = test_model test_session test_mount test_solver test_target_solve test_start test_target test_reliability test_identify test_plan test_active test_blob test_can
# libFuzzer targets tests/fuzz/fuzz_NAME.c.
FUZZ_TARGETS = session solver plan blob can result poses icyaml
