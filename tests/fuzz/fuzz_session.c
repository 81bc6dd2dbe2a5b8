/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the session reader on arbitrary bytes, then (when the
 * session is complete and small) the whole calibration.  Invariants: no
 * crash or sanitizer report, a valid status, on success every result
 * finite, R_cg a rotation and the sigmas non-negative (check_result). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"

static acal_problem P;
static acal_workspace WS;
static acal_result RES;

static int finite(const acal_real *a, int n) {
  for (int k = 0; k < n; k++) if (!isfinite((double)a[k])) return 0;
  return 1;
}

static int sigmas(const acal_real *a, int n) {
  for (int k = 0; k < n; k++) if (!(a[k] >= 0) || !isfinite((double)a[k])) return 0;
  return 1;
}

/* Every output of a successful solve: finite parameters (k2 and k3 too),
 * R_cg a rotation, finite non-negative sigmas, finite points. */
static void check_result(acal_status st) {
  if (st < 0 || st >= ACAL_STATUS_COUNT) abort();
  if (st != ACAL_OK) return;
  const acal_camera *c = &RES.camera;
  const acal_real cam[9] = {c->u0, c->v0, c->fx, c->fy, c->k1, c->p1, c->p2, c->k2, c->k3};
  if (!finite(cam, 9) || !finite(RES.R_cg, 9) || !finite(RES.t_cg, 3) || !finite(RES.rpy, 3)) abort();
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double d = 0;
      for (int k = 0; k < 3; k++) d += (double)RES.R_cg[3 * k + a] * (double)RES.R_cg[3 * k + b];
      if (fabs(d - (a == b)) > (ACAL_REAL_IS_FLOAT ? 1e-4 : 1e-9)) abort();
    }
  const acal_real *R = RES.R_cg;
  double det = (double)R[0] * ((double)R[4] * R[8] - (double)R[5] * R[7]) - (double)R[1] * ((double)R[3] * R[8] - (double)R[5] * R[6]) +
               (double)R[2] * ((double)R[3] * R[7] - (double)R[4] * R[6]);
  if (!(det > 0)) abort();
  if (RES.num_points < 0 || RES.num_points > ACAL_MAX_POINTS) abort();
  if (!sigmas(RES.sigma_camera, ACAL_NUM_CAMERA) || !sigmas(RES.sigma_rpy, 3) || !sigmas(RES.sigma_t, 3)) abort();
  const acal_summary *m = &RES.summary;
  const acal_real sum[3] = {m->rms_px, m->sigma0_px, m->final_cost};
  if (!sigmas(sum, 3)) abort();
  for (int i = 0; i < RES.num_points; i++)
    if (!finite(RES.X[i], 3) || !sigmas(RES.sigma_X[i], 3)) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (acal_problem_init(&P, ACAL_ABI)) abort();
  size_t b = 0;
  acal_status st = ACAL_OK;
  for (size_t k = 0; k <= size && st == ACAL_OK; k++) {
    if (k == size || data[k] == '\n') {
      st = acal_session_line(&P, (const char *)data + b, k - b);
      b = k + 1;
    }
  }
  if (st < 0 || st >= ACAL_STATUS_COUNT) abort();
  if (st != ACAL_OK || acal_problem_finish(&P) != ACAL_OK || P.num_obs > 3000) return 0;
  acal_options o;
  acal_options_default(&o);
  o.max_iterations = 15;
  check_result(acal_calibrate(&P, &o, &WS, &RES));
  return 0;
}
