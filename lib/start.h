/* SPDX-License-Identifier: Apache-2.0 */
/* Private: pieces shared by the closed-form start (start.c), the start from
 * rotated stations (start_rotated.c, start_handeye.c) and the start from a
 * guess (start_guess.c). */
#ifndef ACAL_START_H
#define ACAL_START_H
#include "acal/calibrate.h"

/* How the closed-form start classifies a station (acal_workspace.station_kind). */
enum acal_station_kind {
  ACAL_STATION_UNUSED = 0,      /* no observations */
  ACAL_STATION_TRANSLATION = 1, /* a pure translation of the reference (the reference too) */
  ACAL_STATION_COMPOUND = 2,    /* rotated against the reference */
  ACAL_STATION_OBSERVED = 3     /* has observations, not classified yet */
};

/* The robot motion from station r to station j, H_grj = inv(T_bg_j) T_bg_r. */
void acal_start_motion(const acal_problem *p, int r, int j, acal_real R[9], acal_real t[3]);
/* s->translations and s->compounds as the closed-form start counts them
 * (about its reference station), whichever start ran; uses ws->station_kind. */
void acal_start_count_stations(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_summary *s);
/* t_cg linear with the points and R_cg fixed (Lemma 1 b): X_cj = W X +
 * b(t=0) + C t, from the observations of the compound stations
 * (ACAL_STATION_COMPOUND) of located points (ws->pt nobs >= 2) if ws is
 * given, else of all; motions from station ref, points in its camera frame.
 * Returns the number of equations (0: none), or -1 if the normal matrix's
 * smallest/largest eigenvalue ratio is below min_ratio. */
int acal_start_solve_t(const acal_problem *p, const acal_workspace *ws, int ref, acal_real min_ratio, acal_result *res);
/* Linear triangulation of point i in <c0> from all its observations with the
 * camera and hand-eye in res (distortion ignored): 0, or -1 if undetermined. */
int acal_start_triangulate(const acal_problem *p, acal_result *res, int i);
/* ACAL_ERR_POINT_BEHIND if an observed point is behind the camera at res;
 * cost (optional): the mean squared image residual, px^2. */
acal_status acal_start_check_front(const acal_problem *p, const acal_result *res, acal_real *cost);

#if ACAL_MAX_TARGETS
/* The target the target start uses: the one seen at the most stations by 4
 * or more of its points (their number in *views), or -1. */
int acal_start_target_choice(const acal_problem *p, int *views);
#endif

#endif
