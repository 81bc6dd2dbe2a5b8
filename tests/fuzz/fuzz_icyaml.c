/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the ic-yaml reader (tools/poses.c: a cal_data.yaml and the
 * station files it names) on arbitrary bytes.  The input up to the first
 * "\n---\n" is the cal_data.yaml, the rest the station file p.yaml, both in a
 * directory of their own.  Invariants: no crash or sanitizer report, and every
 * pose it accepts is finite with an orthonormal rotation (pose_check.h). */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include "pose_check.h"

static char dir[64] = "/tmp/fuzz_icyaml.XXXXXX", yaml[96], station[96];

static void remove_dir(void) { unlink(yaml); unlink(station); rmdir(dir); }

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc; (void)argv;
  if (!mkdtemp(dir)) abort();
  atexit(remove_dir);
  snprintf(yaml, sizeof yaml, "%s/cal_data.yaml", dir);
  snprintf(station, sizeof station, "%s/p.yaml", dir);
  quiet_stderr();
  return 0;
}

static void write_file(const char *path, const uint8_t *d, size_t n) {
  FILE *f = fopen(path, "wb");
  if (!f || fwrite(d, 1, n, f) != n || fclose(f)) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  size_t cut = size, rest = size;
  for (size_t k = 0; k + 5 <= size; k++)
    if (!memcmp(data + k, "\n---\n", 5)) { cut = k + 1; rest = k + 5; break; }
  write_file(yaml, data, cut);
  write_file(station, data + rest, size - rest);
  tool_pose *p = NULL;
  int n = pose_read(size && data[0] & 1 ? dir : yaml, POSE_IC_YAML, size & 1 ? 1000 : 1, &p);
  check_poses(n, p);
  return 0;
}
