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

/* Plan from an initial calibration of p.  ACAL_ERR_LIMIT if the plan would
 * exceed ACAL_MAX_STATIONS; ACAL_ERR_PLAN_GRID for a grid of 1 or one of
 * more than ACAL_MAX_STATIONS translations per level (given or needed for
 * min_points_per_level); ACAL_ERR_PLAN_STEP for rotation steps that make more
 * than ACAL_MAX_STATIONS rotations per level (360 / alpha_step_deg, or
 * gamma_max_deg / gamma_step_deg times the azimuths); ACAL_ERR_ARGUMENT for
 * other inconsistent limits. */
acal_status acal_plan_motions(const acal_problem *p, const acal_result *initial,
                              const acal_plan_limits *lim, acal_plan *plan);

/* Plan file ("acal-plan 1", docs/planning.md), one line at a time as for
 * sessions; acal_plan_init() first. */
void acal_plan_init(acal_plan *plan);
acal_status acal_plan_line(acal_plan *plan, const char *line, size_t len);

#endif
