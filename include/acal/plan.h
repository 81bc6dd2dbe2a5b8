/* SPDX-License-Identifier: Apache-2.0 */
/* Motion planning (Sec. III-B and IV-A-5): from an initial calibration, the
 * stations of a second motion sequence that reduces the variances.  The
 * algorithm is documented in docs/planning.md. */
#ifndef ACAL_PLAN_H
#define ACAL_PLAN_H

#include "acal/calibrate.h"

typedef struct acal_plan_limits {
  acal_real box_min[3], box_max[3]; /* flange positions allowed (base frame, mm) */
  acal_real max_tilt_deg;           /* largest flange rotation from station 0; default 20 */
  acal_real min_depth, max_depth;   /* object distance (points' centroid along the optical axis), mm */
  acal_real margin_px;              /* every point stays this far inside the image; default 20 */
  int depth_levels;                 /* 1..5; default 5 */
  int grid;                         /* translations per level = grid^2; 0: the least giving
                                       min_points_per_level image points */
  int min_points_per_level;         /* default 25 (Sec. IV-A-5) */
  acal_real gamma_max_deg, gamma_step_deg; /* rotation tilt about the centroid: 15, 5 */
  acal_real alpha_step_deg;         /* azimuth step: 45 */
  /* 1: every tilt also with the centroid at the four corners of the
   * translations' range (points across the image while the camera is
   * rotated); default 0, the information planner's default 1 */
  int32_t tilt_corners;
  /* every two points at least this far apart in the image (ideal
   * projection), so that a tracker sees separate blobs; default 0 (no
   * test), the information planner's default 30, or half the closest
   * spacing at station 0 if less */
  acal_real min_separation_px;
} acal_plan_limits;

enum { ACAL_PLAN_REFERENCE = 0, ACAL_PLAN_TRANSLATION = 1, ACAL_PLAN_ROTATION = 2 };

typedef struct acal_plan_station {
  acal_real R_bg[9], t_bg[3];       /* flange pose to move to (base <- gripper) */
  uint8_t kind;                     /* ACAL_PLAN_* */
  uint8_t level;                    /* depth level, 0-based */
} acal_plan_station;

typedef struct acal_plan {
  int32_t width, height;            /* image the plan was made for */
  int32_t num_stations;             /* station 0 is the reference (the initial station 0) */
  int32_t skipped;                  /* candidates dropped by the box, tilt or view limits */
  int32_t header_seen, line_no;     /* plan-file reader state */
  acal_plan_station st[ACAL_MAX_STATIONS];
} acal_plan;

/* Defaults around the initial calibration: the box is +-200 mm around the
 * station-0 flange position, depths 0.75x .. 1.25x the points' depth. */
void acal_plan_limits_default(acal_plan_limits *lim, const acal_problem *p, const acal_result *initial);

/* Plan from an initial calibration of p.  ACAL_ERR_PLAN_SIZE if the plan would
 * exceed ACAL_MAX_STATIONS (the plan is then left as it was); ACAL_ERR_PLAN_GRID for a grid of 1 or one of
 * more than ACAL_MAX_STATIONS translations per level (given or needed for
 * min_points_per_level); ACAL_ERR_PLAN_STEP for rotation steps that make more
 * than ACAL_MAX_STATIONS rotations per level (360 / alpha_step_deg, or
 * gamma_max_deg / gamma_step_deg times the azimuths); ACAL_ERR_ARGUMENT for
 * other inconsistent limits. */
acal_status acal_plan_motions(const acal_problem *p, const acal_result *initial,
                              const acal_plan_limits *lim, acal_plan *plan);

/* ---- Next-best-station planning (lib/plan_info.c, docs/planning.md) ---- */

/* Defaults of the information planner's candidate pool: acal_plan_limits_default()
 * with a 7 x 7 grid of translations and tilts up to max_tilt_deg (20) in
 * 5 deg steps, at the same 5 depth levels. */
void acal_plan_limits_info_default(acal_plan_limits *lim, const acal_problem *p, const acal_result *current);

typedef struct acal_info_options {
  int32_t max_stations;       /* stations to plan at most (station 0 not counted); default 77 */
  /* acal_model whose globals the information is of; -1 (default): the
   * fullest model of the current lens (ACAL_MODEL_FULL for the paper's),
   * so that the plan also informs the model identification; if the data so
   * far do not determine that model, the current calibration's */
  int32_t model;
  /* The A-criterion sum_k weight[k] (sigma_k / sigma_now_k)^2 over the
   * globals, each sigma relative to the current calibration's (scale-free
   * units); default 1, and 5 for p1 and p2 (the identification of the
   * tangential terms needs them).  0 leaves a global out; all 0 on the
   * model's globals is ACAL_ERR_PLAN_WEIGHTS. */
  acal_real weight[ACAL_NUM_GLOBAL];
  /* > 0: stop once every such predicted Gauss-Markov sigma is at most this,
   * in the library's units (px, rad, mm; ACAL_P_* order); default 0 (none) */
  acal_real target_sigma[ACAL_NUM_GLOBAL];
} acal_info_options;

typedef struct acal_info_work {
  uint8_t used[(ACAL_MAX_CANDIDATES + 7) / 8];  /* candidates already chosen */
  int32_t m, active[ACAL_NUM_GLOBAL];           /* the model's globals */
  int32_t candidates;                           /* in the pool (after the limits) */
  int32_t picks;                                /* stations chosen */
  int32_t stop;                                 /* acal_info_stop */
  acal_real sigma0;                             /* image noise of the predictions (px): the current calibration's */
  acal_real scale[ACAL_NUM_GLOBAL];             /* current sigma / sigma0 of each active global */
  acal_real unit[ACAL_NUM_GLOBAL];              /* S's units in those of scale: the predicted sigmas at
                                                   the last pick, so that S^-1's diagonal stays near 1 */
  acal_real S[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL]; /* reduced normal matrix (23) in units of scale * unit */
  acal_real T[ACAL_MAX_POINTS][3 * ACAL_NUM_GLOBAL]; /* A_i^-1 B_i */
  acal_real criterion;                          /* after the picks; the current calibration's is sum weight */
  acal_real sigma[ACAL_NUM_GLOBAL];             /* predicted sigmas after the picks (ACAL_P_*; 0 inactive) */
  acal_real G[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL]; /* S^-1 diag(weight) S^-1: the criterion's bound */
  int32_t bounded;                              /* candidates the bound skipped, over all picks */
} acal_info_work;

typedef enum acal_info_stop {
  ACAL_INFO_STOP_BUDGET = 0,   /* max_stations chosen (or the plan or the data are full) */
  ACAL_INFO_STOP_TARGET = 1,   /* every target_sigma reached */
  ACAL_INFO_STOP_NO_GAIN = 2   /* no candidate left that lowers the criterion */
} acal_info_stop;

void acal_info_options_default(acal_info_options *o);

/* Greedy next-best-station plan: from the current calibration `cur` of p's
 * data, choose one by one the candidate station of lim (those of
 * acal_plan_motions(), each at most once) whose predicted observations lower
 * the A-criterion of the reduced covariance of the globals most; the
 * information is updated exactly after each choice (the points eliminated
 * as in (22)-(23): a rank-2 update per point, docs/planning.md).  ws holds
 * the normal equations of p at cur with the new stations' observations
 * added.  plan: station 0 the reference, then the choices in the order
 * chosen.  ACAL_ERR_LIMIT if the pool exceeds ACAL_MAX_CANDIDATES;
 * ACAL_ERR_SINGULAR if the current information is singular; acal_plan_motions()'s
 * statuses for bad limits. */
acal_status acal_plan_information(const acal_problem *p, const acal_result *cur, const acal_plan_limits *lim,
                                  const acal_info_options *o, acal_workspace *ws, acal_info_work *w,
                                  acal_plan *plan);

/* ---- Robot time ---- */
typedef struct acal_robot_time {
  acal_real speed_mm_s;   /* flange translation speed; default 100 */
  acal_real speed_deg_s;  /* flange rotation speed; default 30 */
  acal_real settle_s;     /* still time after each move; default 1 */
  acal_real capture_s;    /* image capture at each station; default 0.5 */
} acal_robot_time;

void acal_robot_time_default(acal_robot_time *m);
/* Seconds from pose a to pose b (flange, base frame), settle and capture
 * included: max(distance / speed_mm_s, angle / speed_deg_s) + settle + capture
 * (the axes move together, the slower sets the time). */
acal_real acal_robot_seconds(const acal_robot_time *m, const acal_real Ra[9], const acal_real ta[3],
                             const acal_real Rb[9], const acal_real tb[3]);
/* Reorder stations 1 .. n-1 of plan to shorten the robot time of the path
 * from (R, t) through them (nearest neighbour, then 2-opt); returns its
 * seconds, or -1 for bad arguments. */
acal_real acal_plan_order(acal_plan *plan, const acal_robot_time *m, const acal_real R[9], const acal_real t[3]);

/* Plan file ("acal-plan 1", docs/planning.md), one line at a time as for
 * sessions; acal_plan_init() first. */
void acal_plan_init(acal_plan *plan);
acal_status acal_plan_line(acal_plan *plan, const char *line, size_t len);

#endif
