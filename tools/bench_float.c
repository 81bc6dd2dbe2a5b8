/* SPDX-License-Identifier: Apache-2.0 */
/* The float build's calibration behind one plain function, so that
 * acal-bench can run the double and the float library in one process: this
 * file, the float library and its sim are compiled with ACAL_REAL_FLOAT=1 and
 * their symbols renamed (objcopy, see the Makefile). */
#include <string.h>
#include <time.h>
#include "acal/acal.h"
#include "bench_float.h"

static acal_problem P;
static acal_workspace WS;
static acal_result RES, START;

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int bench_float_refine(const bench_session *s, int model, double min_seconds, int min_reps, bench_figures *out) {
  if (acal_problem_init(&P, ACAL_ABI) || acal_problem_set_image(&P, s->width, s->height)) return -1;
  for (int j = 0; j < s->num_stations; j++) {
    if (!s->has_pose[j]) continue;
    acal_real R[9], t[3];
    for (int k = 0; k < 9; k++) R[k] = (acal_real)s->R[12 * j + k];
    for (int k = 0; k < 3; k++) t[k] = (acal_real)s->R[12 * j + 9 + k];
    if (acal_problem_add_pose_matrix(&P, j, R, t)) return -1;
  }
  for (int k = 0; k < s->num_obs; k++)
    if (acal_problem_add_obs(&P, s->obs_station[k], s->obs_point[k], (acal_real)s->uv[2 * k], (acal_real)s->uv[2 * k + 1])) return -1;
  if (acal_problem_finish(&P)) return -1;
  acal_options o;
  acal_options_default(&o);
  o.model = (acal_model)model;
  o.residual = s->residual;
  if (acal_initial_estimate(&P, &o, &WS, &START)) return -1;
  const double *x = s->start;
  acal_real *cam = &START.camera.u0;
  for (int k = 0; k < 7; k++) cam[k] = (acal_real)x[k];
  for (int k = 0; k < 9; k++) START.R_cg[k] = (acal_real)x[7 + k];
  for (int k = 0; k < 3; k++) START.t_cg[k] = (acal_real)x[16 + k];
  for (int i = 0; i < P.num_points; i++)
    for (int k = 0; k < 3; k++) START.X[i][k] = (acal_real)x[19 + 3 * i + k];
  /* the fastest run, as acal-bench times the others */
  int reps = 0;
  double t0 = now(), best = 1e300;
  do {
    RES = START;
    double a = now();
    if (acal_refine(&P, &o, &WS, &RES)) return -1;
    double d = now() - a;
    if (d < best) best = d;
    reps++;
  } while (reps < min_reps || now() - t0 < min_seconds);
  out->seconds = best;
  out->iterations = RES.summary.iterations;
  out->final_cost = (double)RES.summary.final_cost;
  return 0;
}
