/* SPDX-License-Identifier: Apache-2.0 */
/* Plain-C boundary between acal-bench (double) and the float build. */
#ifndef ACAL_TOOLS_BENCH_FLOAT_H
#define ACAL_TOOLS_BENCH_FLOAT_H
#ifdef __cplusplus
extern "C" {
#endif
typedef struct bench_session {
  int width, height, num_stations, num_obs;
  const unsigned char *has_pose;  /* per station */
  const double *R;                /* per station: T_bg as R (9, row-major) then t (3) */
  const int *obs_station, *obs_point;
  const double *uv;               /* 2 per observation */
  const double *start;            /* u0 v0 fx fy k1 p1 p2, R_cg (9), t_cg (3), X (3 per point) */
  int residual;                   /* acal_residual_space */
} bench_session;
typedef struct bench_figures { double seconds; int iterations; double final_cost; } bench_figures;
/* Time the refinement in float from s->start (the closed-form start made in
 * float only sets up the workspace as acal_calibrate would). 0 or -1. */
int bench_float_refine(const bench_session *s, int model, double min_seconds, int min_reps, bench_figures *out);
#ifdef __cplusplus
}
#endif
#endif
