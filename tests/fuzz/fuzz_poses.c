/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the robot pose reader (tools/poses.c) on arbitrary bytes,
 * every line format: the first byte picks the format (and the units), the
 * rest is the file.  Invariants: no crash or sanitizer report, and every
 * pose it accepts is finite with an orthonormal rotation (pose_check.h). */
#include <stdint.h>
#include <stdio.h>
#include "pose_check.h"

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc; (void)argv;
  quiet_stderr();
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  /* the formats of one pose a line (ic-yaml: fuzz_icyaml) */
  static const pose_format fmts[7] = {POSE_MATRIX, POSE_XYZ_QWXYZ, POSE_XYZ_QXYZW, POSE_UR, POSE_KUKA, POSE_ABB, POSE_FANUC};
  if (size < 1) return 0;
  FILE *f = fmemopen((void *)(data + 1), size - 1, "r"); /* glibc: size 0 is an empty file */
  if (!f) abort();
  tool_pose *p = NULL;
  int n = pose_read_stream(f, "fuzz", fmts[data[0] % 7], data[0] & 0x80 ? 1000 : 1, &p);
  fclose(f);
  check_poses(n, p);
  return 0;
}
