/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the session reader on arbitrary bytes, then (when the
 * session is complete and small) the whole calibration.  Invariants: no
 * crash or sanitizer report, a valid status, finite results on success. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"

static acal_problem P;
static acal_workspace WS;
static acal_result RES;

static void check_result(acal_status st) {
  if (st < 0 || st >= ACAL_STATUS_COUNT) abort();
  if (st != ACAL_OK) return;
  const acal_real *c = &RES.camera.u0;
  for (int k = 0; k < 7; k++) if (!isfinite(c[k])) abort();
  for (int k = 0; k < 3; k++) if (!isfinite(RES.t_cg[k])) abort();
  for (int i = 0; i < RES.num_points; i++)
    for (int k = 0; k < 3; k++) if (!isfinite(RES.X[i][k])) abort();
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
