/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the solver on random but finite sessions.  The input
 * perturbs a valid simulated cell (drops, moves and corrupts observations,
 * disturbs poses, may write them in point order) and picks the options
 * (station-clustered sigmas among them); or, with the first byte odd, builds
 * a small session from the bytes alone.  Invariants as in fuzz_session.c. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "sim.h"

static acal_problem BASE, P;
static acal_workspace WS;
static acal_result RES, TRUTH;
static int ready;

static size_t pos;
static const uint8_t *in;
static size_t len;
static unsigned byte(void) { return pos < len ? in[pos++] : 0; }
static double sbyte(void) { return ((double)byte() - 127.5) / 127.5; } /* [-1, 1] */

static int point_major; /* observations in point order, not grouped by station */

static void copy_from_base(void) {
  acal_problem_init(&P, ACAL_ABI);
  acal_problem_set_image(&P, BASE.width, BASE.height);
  for (int j = 0; j < BASE.num_stations; j++) {
    if (!BASE.stations[j].has_pose) continue;
    acal_real R[9], t[3], w[3] = {0, 0, 0}, E[9];
    acal_problem_pose(&BASE, j, R, t);
    unsigned op = byte();
    if (op < 16) continue;                 /* station lost */
    if (op < 40) {                          /* pose disturbed */
      for (int k = 0; k < 3; k++) { t[k] += (acal_real)(50 * sbyte()); w[k] = (acal_real)(0.3 * sbyte()); }
      acal_rot_from_axis_angle(w, E);
      acal_mat3_mul(R, E, R);
    }
    acal_problem_add_pose_matrix(&P, j, R, t);
  }
  for (int pass = 0; pass < (point_major ? ACAL_MAX_POINTS : 1); pass++)
    for (int k = 0; k < BASE.num_obs; k++) {
      const acal_obs *o = &BASE.obs[k];
      if (point_major && o->point != pass) continue;
      unsigned op = byte();
      acal_real u = o->u, v = o->v;
      if (op < 20) continue;                  /* lost frame */
      if (op < 30) { u += (acal_real)(400 * sbyte()); v += (acal_real)(400 * sbyte()); }
      if (op == 30) { u = (acal_real)1e30; }
      acal_problem_add_obs(&P, o->station, op == 31 ? (o->point + 1) % ACAL_MAX_POINTS : o->point, u, v);
    }
}

static void from_bytes(void) {
  acal_problem_init(&P, ACAL_ABI);
  acal_problem_set_image(&P, 64 + (int)byte() * 8, 64 + (int)byte() * 8);
  int ns = 2 + (int)(byte() % 30), np = 1 + (int)(byte() % 6);
  for (int j = 0; j < ns; j++) {
    acal_real t[3], q[4];
    for (int k = 0; k < 3; k++) t[k] = (acal_real)(200 * sbyte());
    for (int k = 0; k < 4; k++) q[k] = (acal_real)sbyte();
    if (byte() < 128) { q[0] = 1; q[1] = q[2] = q[3] = 0; }
    acal_real n = (acal_real)sqrt((double)(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]));
    if (n > 0) for (int k = 0; k < 4; k++) q[k] /= n;
    acal_problem_add_pose(&P, j, t, q);
    for (int i = 0; i < np; i++)
      if (byte() < 200) acal_problem_add_obs(&P, j, i, (acal_real)(P.width * (sbyte() + 1) / 2), (acal_real)(P.height * (sbyte() + 1) / 2));
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (!ready) {
    sim_config c;
    sim_config_default(&c);
    c.points = 4;
    char err[128];
    if (sim_generate(&c, &BASE, &TRUTH, err, sizeof err)) abort();
    ready = 1;
  }
  in = data; len = size; pos = 0;
  unsigned mode = byte();
  acal_options o;
  acal_options_default(&o);
  o.model = (acal_model)(byte() % 3);
  o.loss = (acal_loss)(byte() % 3);
  unsigned flags = byte();
  o.reject_outliers = flags & 1;
  o.station_robust_sigma = (flags >> 1) & 1 ? 1 + ((flags >> 3) & 1) : 0; /* clustered or robot-noise sigmas */
  point_major = (flags >> 2) & 1;
  o.max_iterations = 20;
  if (mode & 1) from_bytes(); else copy_from_base();
  if (acal_problem_finish(&P) != ACAL_OK) return 0;
  acal_status st = acal_calibrate(&P, &o, &WS, &RES);
  if (st < 0 || st >= ACAL_STATUS_COUNT) abort();
  if (st == ACAL_OK) {
    if (!isfinite(RES.camera.fx) || !isfinite(RES.t_cg[0]) || !isfinite(RES.summary.sigma0_px)) abort();
    for (int i = 0; i < RES.num_points; i++)
      for (int k = 0; k < 3; k++) if (!isfinite(RES.X[i][k])) abort();
  }
  return 0;
}
