/* SPDX-License-Identifier: Apache-2.0 */
/* The complete active self-calibration as one state machine: initial
 * motions, initial calibration, model identification, planned motions, final
 * calibration.  It never blocks and does no I/O: a host tool or the CAN
 * daemon asks it where to move the robot, reports what the robot measured
 * and the camera saw, and calls acal_active_compute() when it says so.
 *
 *   acal_active_start()                       -> MOVE (station 0 = here)
 *   loop: MOVE:    move to a->target_R/t, then acal_active_report() (or
 *                  acal_active_skip() if the station cannot be had)
 *         COMPUTE: acal_active_compute()       -> MOVE (planned phase) or DONE
 *   DONE: a->result; FAILED: a->status; acal_active_abort() at any time.
 */
#ifndef ACAL_ACTIVE_H
#define ACAL_ACTIVE_H

#include "acal/identify.h"
#include "acal/plan.h"

typedef enum acal_active_state {
  ACAL_ACTIVE_IDLE = 0,
  ACAL_ACTIVE_MOVE,      /* move to the target and report station a->station */
  ACAL_ACTIVE_COMPUTE,   /* call acal_active_compute() */
  ACAL_ACTIVE_DONE,      /* a->result holds the final calibration */
  ACAL_ACTIVE_FAILED,    /* a->status says why */
  ACAL_ACTIVE_ABORTED
} acal_active_state;

enum { ACAL_PHASE_INITIAL = 0, ACAL_PHASE_PLANNED = 1 };

/* The planner of the second sequence (docs/planning.md). */
typedef enum acal_planner {
  ACAL_PLANNER_OPTIMAL = 0, /* acal_plan_information(): next best station by information; the
                               final calibration uses the initial and the planned stations */
  ACAL_PLANNER_GRID = 1     /* acal_plan_motions(): the grid of depth levels, tilts and rolls;
                               the final calibration uses the planned stations */
} acal_planner;

typedef struct acal_active_config {
  acal_options options;   /* for both calibrations; options.model is used when identify = 0,
                             with identify its lens (acal_model_lens) picks the models
                             tested: the paper's, or OpenCV's nested ones (ACAL_MODEL_CV_*);
                             default: acal_options_default() with station_robust_sigma = 1
                             (the robot's pose errors are shared by a station's points) */
  int identify;           /* F-test in both calibrations; default 1 (the final one decides) */
  acal_real alpha;        /* its significance; default 0.01 */
  int plan;               /* planned second sequence; default 1 (0: done after the initial one) */
  int default_limits;     /* 1 (default): acal_plan_limits_default() around the initial calibration */
  int depth_levels;       /* with default_limits: the plan's depth levels, 1..5;
                             0 (default): acal_plan_limits_default()'s */
  acal_plan_limits limits;/* used when default_limits = 0 */
  /* initial motions from station 0: translations along the gripper axes of
   * +-k step_mm and rotations about them of +-k step_deg, k = 1..steps
   * (z rotations 1.5x).  steps 0 (default): the planner's, 1 (13 stations)
   * for the optimal planner, 4 (49) for the grid; step_mm, step_deg 0
   * (default): the set reaches +-30 mm and +-6 deg for the optimal planner,
   * +-60 mm and +-12 deg for the grid (15 mm and 3 deg steps of its 4) */
  acal_real step_mm, step_deg;
  int steps;
  int32_t planner;        /* acal_planner; default ACAL_PLANNER_OPTIMAL */
  acal_info_options info; /* the optimal planner's budget, criterion and targets;
                             its max_stations counts the planned stations */
  int32_t replan_after;   /* optimal planner: after this many planned stations,
                             calibrate on all the data so far and plan the rest of
                             the budget from that calibration (once); 0: one plan
                             from the initial calibration; default 20 */
  /* with default_limits: the plan keeps every point this far inside the
   * image (acal_plan_limits.margin_px); 0 (default): the limits' 20 px.
   * k3 of OpenCV's lens shows at the image corners (docs/results.md) */
  acal_real margin_px;
  acal_robot_time robot;  /* for a->robot_seconds and the order of the planned stations */
  /* acal_mount (default eye-in-hand).  Eye-to-hand: the initial rotations
   * turn the gripper about the point pivot_mm along its z axis (where the
   * points are, default 110), so that they stay in the fixed camera's view;
   * the plan and the results are in the user's frames (acal_mount). */
  int32_t mount;
  acal_real pivot_mm;
} acal_active_config;

typedef struct acal_active {
  acal_active_config cfg;
  acal_active_state state;
  acal_status status;            /* last error (FAILED) */
  int32_t phase;                 /* ACAL_PHASE_* */
  int32_t station;               /* station to move to and report (MOVE) */
  int32_t num_stations;          /* stations of this phase */
  int32_t skipped;               /* stations skipped in this phase */
  acal_real target_R[9], target_t[3]; /* flange pose to move to (MOVE), base <- gripper, mm */
  acal_real R_bg0[9], t_bg0[3];  /* station 0 */
  acal_problem problem;
  acal_workspace ws;
  acal_result initial;           /* the initial calibration */
  acal_result result;            /* the final calibration (DONE); after a re-plan
                                    (cfg.replan_after) until then the one planned from */
  acal_identification id;       /* of the last calibration run */
  acal_plan plan;
  acal_info_work info;           /* the optimal planner's state and its predicted sigmas */
  int32_t station_offset;        /* problem station of plan station k: k + station_offset */
  int32_t initial_stations;      /* reported (not skipped) stations of the initial phase */
  int32_t planned_stations;      /* and of the planned phase */
  int32_t plans;                 /* optimal planner: plans made (2 after a re-plan) */
  acal_real robot_seconds;       /* robot time of the targets so far (cfg.robot's model) */
} acal_active;

void acal_active_config_default(acal_active_config *c);
/* The plan to tell whether OpenCV's lens needs k3 (docs/results.md): k1 and
 * k2 mimic all but a few hundredths of a pixel of its term, and that only at
 * the image corners, under the robot's pose error.  Sets on c OpenCV's lens
 * identified, the optimal planner with its criterion on k3 alone, every
 * point 4 px inside the image, the whole station budget (ACAL_MAX_STATIONS)
 * and the robot-noise sigmas and Wald test; the rest of c stays.  4 px
 * suits features found to the image edge (corners); blobs need their radius
 * and the detector's 2 px (set margin_px after this).  Builds
 * without ACAL_PLAN_INFO or ACAL_ROBOT_NOISE fail it with ACAL_ERR_NOT_BUILT. */
void acal_active_config_plan_k3(acal_active_config *c);
/* Start at the robot's current flange pose, which becomes station 0. */
acal_status acal_active_start(acal_active *a, const acal_active_config *c, const acal_real R_bg[9],
                              const acal_real t_bg[3], int32_t width, int32_t height, uint32_t abi);
/* The robot's MEASURED pose after it settled at station `station`, and the
 * n points the camera saw there.  ACAL_ERR_STALE_STATION for any other
 * station; bad data keep their own status and the state is unchanged. */
acal_status acal_active_report(acal_active *a, int32_t station, const acal_real R_bg[9], const acal_real t_bg[3],
                               int32_t n, const uint16_t *point, const acal_real *u, const acal_real *v);
/* The station could not be reached or seen: go on without it. */
acal_status acal_active_skip(acal_active *a, int32_t station);
/* Where point `point` should appear at the target of state MOVE, for a
 * tracker (acal_tracker_update's pred, or acal_tracker_relocate's ref).
 * Planned phase: projected with the initial calibration.  Initial phase: the
 * motions go out along each axis in steps, so the point is extrapolated
 * linearly from its images at the two previous steps of the same axis
 * (station 0 counting as step 0); at the first step it is the station-0
 * image, which the motion shifts by up to a step (relocate the constellation
 * there).  ACAL_ERR_EMPTY if the point was not seen where needed,
 * ACAL_ERR_POINT_BEHIND if it would be behind the camera,
 * ACAL_ERR_OUT_OF_VIEW if it would lie more than the image's width or height
 * outside the image (a point near the camera plane projects arbitrarily far),
 * ACAL_ERR_STATE outside MOVE. */
acal_status acal_active_predict(const acal_active *a, int32_t point, acal_real *u, acal_real *v);
/* The calibration work of state COMPUTE (CPU only). */
acal_status acal_active_compute(acal_active *a);
void acal_active_abort(acal_active *a);
const char *acal_active_state_name(acal_active_state s);

#endif
