/* SPDX-License-Identifier: Apache-2.0 */
/* The pose readers' invariants for their fuzz targets: abort on a violation. */
#ifndef ACAL_FUZZ_POSE_CHECK_H
#define ACAL_FUZZ_POSE_CHECK_H
#include <math.h>
#include <stdlib.h>
#include "poses.h"

/* n poses of pose_read (-1: refused, then out NULL): finite, a unit
 * quaternion with w >= 0, R orthonormal with det +1 and the quaternion's. */
static void check_poses(int n, tool_pose *p) {
  if (n < 0) { if (n != -1 || p) abort(); return; }
  if (n == 0 || !p) abort(); /* no poses is refused */
  for (int j = 0; j < n; j++) {
    const double *R = p[j].R, *q = p[j].q;
    for (int k = 0; k < 3; k++) if (!isfinite(p[j].t[k])) abort();
    double nq = 0;
    for (int k = 0; k < 4; k++) { if (!isfinite(q[k])) abort(); nq += q[k] * q[k]; }
    if (fabs(nq - 1) > 1e-12 || q[0] < 0) abort();
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) {
        double d = R[3 * a] * R[3 * b] + R[3 * a + 1] * R[3 * b + 1] + R[3 * a + 2] * R[3 * b + 2] - (a == b);
        if (!(fabs(d) <= 1e-12)) abort();
      }
    double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) + R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (!(fabs(det - 1) <= 1e-12)) abort();
    /* R is the quaternion's: its trace 4 w^2 - 1 */
    if (!(fabs(R[0] + R[4] + R[8] - (4 * q[0] * q[0] - 1)) <= 1e-9)) abort();
  }
  pose_free(p, n);
}

/* The readers report every refusal on stderr: not for every fuzz input.
 * glibc's stderr is assignable; the sanitizers write to fd 2 all the same. */
static void quiet_stderr(void) {
  FILE *null = fopen("/dev/null", "w");
  if (null) stderr = null;
}
#endif
