/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the result-JSON reader (tool_parse_result) on arbitrary
 * bytes, then what acal-calibrate --init does with an accepted file: its
 * camera and hand-eye transform as the guess for a small simulated problem.
 * Invariants: no crash or sanitizer report; an accepted file's values finite,
 * fx fy > 0, R a rotation, sigmas >= 0, the image size in range; a valid
 * status of the guessed calibration, finite results on success. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"

static acal_problem P;
static acal_workspace WS;
static acal_result R, RES, TRUTH;
static FILE *devnull;

static void finite(double x) { if (!isfinite(x)) abort(); }

static void check_accepted(const acal_result *r, const tool_result_file *in) {
  acal_camera cam = r->camera;
  for (int k = 0; k < ACAL_NUM_CAMERA; k++) finite((double)*acal_camera_param(&cam, k));
  if (!(r->camera.fx > 0 && r->camera.fy > 0)) abort();
  double e2 = 0;
  for (int a = 0; a < 3; a++) {
    finite((double)r->t_cg[a]); finite((double)r->rpy[a]);
    for (int b = 0; b < 3; b++) {
      double s = -(a == b);
      for (int k = 0; k < 3; k++) s += (double)r->R_cg[3 * a + k] * (double)r->R_cg[3 * b + k];
      e2 += s * s;
    }
  }
  acal_real d = acal_mat3_det(r->R_cg);
  if (!(sqrt(e2) <= 1e-6) || !(d > 0)) abort();
  if (r->num_points < 0 || r->num_points > ACAL_MAX_POINTS) abort();
  for (int i = 0; i < r->num_points; i++) { /* finite, or a null point's NaN triple */
    const int null = isnan((double)r->X[i][0]);
    for (int k = 0; k < 3; k++) {
      if (null != isnan((double)r->X[i][k]) || isinf((double)r->X[i][k])) abort();
      if (in->sigma_points && !null && !(r->sigma_X[i][k] >= 0 && isfinite((double)r->sigma_X[i][k]))) abort();
    }
  }
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
    if (in->sigma_have & (1u << k)) {
      double s = (double)acal_param_sigma(r, k);
      if (!(s >= 0) || !isfinite(s)) abort();
    }
  if (in->width || in->height)
    if (in->width < 1 || in->width > 65535 || in->height < 1 || in->height > 65535) abort();
  if (in->mount != ACAL_MOUNT_EYE_IN_HAND && in->mount != ACAL_MOUNT_EYE_TO_HAND) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (!devnull) {
    devnull = fopen("/dev/null", "w");
    sim_config c;
    sim_config_default(&c);
    c.points = 6;
    char err[200];
    if (!devnull || sim_generate(&c, &P, &TRUTH, err, sizeof err)) abort();
  }
  tool_result_file info;
  if (tool_parse_result("fuzz.json", (const char *)data, size, &R, &info, devnull)) return 0;
  check_accepted(&R, &info);
  /* acal-calibrate --init */
  acal_options o;
  acal_options_default(&o);
  o.max_iterations = 10;
  o.start = ACAL_START_GUESS;
  o.guess_camera = R.camera;
  memcpy(o.guess_R_cg, R.R_cg, sizeof o.guess_R_cg);
  memcpy(o.guess_t_cg, R.t_cg, sizeof o.guess_t_cg);
  acal_status st = acal_calibrate(&P, &o, &WS, &RES);
  if (st < 0 || st >= ACAL_STATUS_COUNT) abort();
  if (st == ACAL_OK) {
    for (int k = 0; k < ACAL_NUM_CAMERA; k++) finite((double)*acal_camera_param(&RES.camera, k));
    for (int k = 0; k < 3; k++) finite((double)RES.t_cg[k]);
    for (int i = 0; i < RES.num_points; i++)
      for (int k = 0; k < 3; k++) finite((double)RES.X[i][k]);
  }
  return 0;
}
