/* SPDX-License-Identifier: Apache-2.0 */
/* The active self-calibration procedure as a state machine (Sec. III). */
#include "acal/active.h"
#include "acal/geometry.h"
#include "acal/mount.h"
#include "acal_math.h"
#include <string.h>

void acal_active_config_default(acal_active_config *c) {
  acal_options_default(&c->options);
  c->options.station_robust_sigma = 1;
  c->identify = 1;
  c->alpha = R_C(0.01);
  c->plan = 1;
  c->default_limits = 1;
  c->depth_levels = 0;
  memset(&c->limits, 0, sizeof c->limits);
  c->step_mm = 0;
  c->step_deg = 0;
  c->steps = 0;
  c->planner = ACAL_PLAN_INFO ? ACAL_PLANNER_OPTIMAL : ACAL_PLANNER_GRID;
  acal_info_options_default(&c->info);
  c->replan_after = 20;
  c->margin_px = 0;
  acal_robot_time_default(&c->robot);
  c->mount = ACAL_MOUNT_EYE_IN_HAND;
  c->pivot_mm = 110;
}

void acal_active_config_plan_k3(acal_active_config *c) {
  c->identify = 1;
  c->options.model = ACAL_MODEL_CV_K3; /* the lens identified among OpenCV's nested models */
  c->options.station_robust_sigma = ACAL_SIGMA_ROBOT_NOISE; /* its sigma varies less than the clustered one: power */
  c->planner = ACAL_PLANNER_OPTIMAL;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) c->info.weight[k] = k == ACAL_P_K3;
  c->info.max_stations = ACAL_MAX_STATIONS - 1; /* the procedure keeps to the room left */
  c->margin_px = 4;
}

const char *acal_active_state_name(acal_active_state s) {
  switch (s) {
    case ACAL_ACTIVE_IDLE: return "idle";
    case ACAL_ACTIVE_MOVE: return "move";
    case ACAL_ACTIVE_COMPUTE: return "compute";
    case ACAL_ACTIVE_DONE: return "done";
    case ACAL_ACTIVE_FAILED: return "failed";
    case ACAL_ACTIVE_ABORTED: return "aborted";
  }
  return "?";
}

/* Initial station j >= 1 is step k (1, 2, ...) of axis motion m (0..11);
 * the same motion's previous step is station j - 12 (station 0 for k = 1). */
enum { AXIS_MOTIONS = 12 };
static int initial_step(int j, int *m) {
  if (m) *m = (j - 1) % AXIS_MOTIONS;
  return (j - 1) / AXIS_MOTIONS + 1;
}

/* Initial station j (>= 1): T_bg_j = T_bg_0 (R_m, d) in the station-0
 * gripper frame, for step k of axis motion m. */
static void initial_pose(const acal_active *a, int j, acal_real R[9], acal_real t[3]) {
  int m, k = initial_step(j, &m);
  acal_real s = (m % 2) ? -1 : 1, w[3] = {0, 0, 0}, d[3] = {0, 0, 0}, Rm[9];
  int axis = (m / 2) % 3;
  if (m < 6) d[axis] = s * (acal_real)k * a->cfg.step_mm;
  else w[axis] = s * (acal_real)k * a->cfg.step_deg * ACAL_PI / 180 * (axis == 2 ? R_C(1.5) : R_C(1));
  acal_rot_from_axis_angle(w, Rm);
  if (a->cfg.mount == ACAL_MOUNT_EYE_TO_HAND && m >= 6) { /* about the pivot p: d = p - Rm p */
    acal_real pv[3] = {0, 0, a->cfg.pivot_mm}, q[3];
    acal_mat3_vec(Rm, pv, q);
    acal_vec3_sub(pv, q, d);
  }
  acal_mat3_mul(a->R_bg0, Rm, R);
  acal_mat3_vec_add(a->R_bg0, d, a->t_bg0, t);
}

static void set_target(acal_active *a) {
  acal_real R[9], t[3]; /* where the robot comes from: the previous target, or station 0 at the start */
  int first = a->phase == ACAL_PHASE_INITIAL && a->station == 0;
  if (first) acal_pose_copy(a->R_bg0, a->t_bg0, R, t);
  else acal_pose_copy(a->target_R, a->target_t, R, t);
  if (a->phase == ACAL_PHASE_INITIAL) {
    if (a->station == 0) acal_pose_copy(a->R_bg0, a->t_bg0, a->target_R, a->target_t);
    else initial_pose(a, a->station, a->target_R, a->target_t);
  } else {
    acal_pose_copy(a->plan.st[a->station].R_bg, a->plan.st[a->station].t_bg, a->target_R, a->target_t);
  }
  a->robot_seconds += acal_robot_seconds(&a->cfg.robot, R, t, a->target_R, a->target_t);
}

static acal_status begin_phase(acal_active *a, int phase, int stations, int32_t w, int32_t h) {
  acal_status st = acal_problem_init(&a->problem, ACAL_ABI);
  if (!st) st = acal_problem_set_image(&a->problem, w, h);
  if (!st) st = acal_problem_set_mount(&a->problem, a->cfg.mount);
  if (st) return st;
  if (stations > ACAL_MAX_STATIONS) return ACAL_ERR_LIMIT;
  a->phase = phase;
  a->station = 0;
  a->num_stations = stations;
  a->skipped = 0;
  a->state = ACAL_ACTIVE_MOVE;
  set_target(a);
  return ACAL_OK;
}

static acal_status fail(acal_active *a, acal_status st) {
  a->state = ACAL_ACTIVE_FAILED;
  a->status = st;
  return st;
}

acal_status acal_active_start(acal_active *a, const acal_active_config *c, const acal_real R_bg[9],
                              const acal_real t_bg[3], int32_t width, int32_t height, uint32_t abi) {
  if (!a || !c || !R_bg || !t_bg) return ACAL_ERR_ARGUMENT;
  if (abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  if (c->steps < 0 || (c->planner != ACAL_PLANNER_OPTIMAL && c->planner != ACAL_PLANNER_GRID) ||
      !(c->robot.speed_mm_s > 0) || !(c->robot.speed_deg_s > 0) || !(c->robot.settle_s >= 0) || !(c->robot.capture_s >= 0) ||
      !acal_isfinite(c->robot.speed_mm_s + c->robot.speed_deg_s + c->robot.settle_s + c->robot.capture_s) || c->depth_levels < 0 || c->depth_levels > 5 || c->replan_after < 0 || !(c->margin_px >= 0) || !acal_isfinite(c->margin_px) || !(c->step_mm >= 0) || !(c->step_deg >= 0) || !(c->alpha > 0) || !(c->alpha < 1)) return ACAL_ERR_ARGUMENT;
  if ((c->mount != ACAL_MOUNT_EYE_IN_HAND && c->mount != ACAL_MOUNT_EYE_TO_HAND) || !acal_isfinite(c->pivot_mm)) return ACAL_ERR_ARGUMENT;
#if ACAL_PLAN_INFO /* without the planner, the optimal one is not built (acal_active_plan) */
  if (c->planner == ACAL_PLANNER_OPTIMAL) {
    int weighted = 0;
    for (int k = 0; k < ACAL_NUM_GLOBAL; k++) weighted |= c->info.weight[k] > 0;
    if (!weighted) return ACAL_ERR_PLAN_WEIGHTS;
  }
#endif
  a->cfg = *c;
  /* the optimal planner keeps the initial stations, so it needs only a start (docs/planning.md) */
  if (!a->cfg.steps) a->cfg.steps = c->planner == ACAL_PLANNER_GRID ? 4 : 1;
  /* the initial set reaches +-60 mm and +-12 deg (18 about z) in its steps
   * for the grid planner, +-30 mm and +-6 deg for the optimal one: a tracker
   * follows the points over such a first step (tests/test_active.c) */
  acal_real reach = c->planner == ACAL_PLANNER_GRID ? 2 : 1;
  if (a->cfg.step_mm == 0) a->cfg.step_mm = 30 * reach / (acal_real)a->cfg.steps;
  if (a->cfg.step_deg == 0) a->cfg.step_deg = 6 * reach / (acal_real)a->cfg.steps;
  a->status = ACAL_OK;
  a->robot_seconds = 0;
  a->initial_stations = a->planned_stations = a->plans = 0;
  a->station_offset = 0;
  acal_pose_copy(R_bg, t_bg, a->R_bg0, a->t_bg0);
  acal_status st = begin_phase(a, ACAL_PHASE_INITIAL, 1 + AXIS_MOTIONS * a->cfg.steps, width, height);
  if (st) { a->state = ACAL_ACTIVE_IDLE; return st; }
  return ACAL_OK;
}

static void advance(acal_active *a) {
  a->station++;
  if (a->station >= a->num_stations) a->state = ACAL_ACTIVE_COMPUTE;
  else set_target(a);
}

acal_status acal_active_report(acal_active *a, int32_t station, const acal_real R_bg[9], const acal_real t_bg[3],
                               int32_t n, const uint16_t *point, const acal_real *u, const acal_real *v) {
  if (!a || !R_bg || !t_bg || n < 0 || (n > 0 && (!point || !u || !v))) return ACAL_ERR_ARGUMENT;
  if (a->state != ACAL_ACTIVE_MOVE) return ACAL_ERR_STATE;
  if (station != a->station) return ACAL_ERR_STALE_STATION;
  /* validate everything before changing anything: a bad report loses nothing */
  for (int k = 0; k < n; k++) {
    if (point[k] >= ACAL_MAX_POINTS) return ACAL_ERR_LIMIT;
    if (!acal_isfinite(u[k]) || !acal_isfinite(v[k])) return ACAL_ERR_NUMBER;
    if (!acal_problem_pixel_inside(&a->problem, u[k], v[k])) return ACAL_ERR_OBS_OUTSIDE;
  }
  if (a->problem.num_obs + n > ACAL_MAX_OBS) return ACAL_ERR_LIMIT;
  const int32_t j = station + a->station_offset; /* the problem's station */
  acal_status st = acal_problem_add_pose_matrix(&a->problem, j, R_bg, t_bg);
  if (st) return st;
  for (int k = 0; k < n; k++) {
    st = acal_problem_add_obs(&a->problem, j, point[k], u[k], v[k]);
    if (st && st != ACAL_ERR_DUPLICATE) return st; /* a point twice in one frame: keep the first */
  }
  if (a->phase == ACAL_PHASE_INITIAL) a->initial_stations++;
  else a->planned_stations++;
  advance(a);
  return ACAL_OK;
}

acal_status acal_active_skip(acal_active *a, int32_t station) {
  if (!a) return ACAL_ERR_ARGUMENT;
  if (a->state != ACAL_ACTIVE_MOVE) return ACAL_ERR_STATE;
  if (station != a->station) return ACAL_ERR_STALE_STATION;
  if (station == 0) return fail(a, ACAL_ERR_NO_POSE); /* no reference station, no calibration */
  a->skipped++;
  advance(a);
  return ACAL_OK;
}

/* The calibration the current plan was made from: the initial one, or
 * after a re-plan the one of all the data before it (in a->result). */
static const acal_result *plan_basis(const acal_active *a) {
  return ACAL_PLAN_INFO && a->plans > 1 ? &a->result : &a->initial;
}

/* The optimal planner: choose at most `budget` stations from the data so far
 * and the calibration `cur`, and go on adding them to the same problem (the
 * final calibration uses every sequence; plan station 0, the reference, is
 * not revisited). */
#if ACAL_PLAN_INFO
static acal_status plan_information(acal_active *a, const acal_result *cur, int32_t budget) {
  acal_plan_limits lim = a->cfg.limits;
  if (a->cfg.default_limits) {
    acal_plan_limits_info_default(&lim, &a->problem, cur);
    if (a->cfg.depth_levels) lim.depth_levels = a->cfg.depth_levels;
    if (lim.depth_levels == 1) { /* one level is at the nearest depth: the grid's, where the points fit */
      acal_plan_limits g;
      acal_plan_limits_default(&g, &a->problem, cur);
      lim.min_depth = g.min_depth;
      lim.max_depth = g.max_depth;
    }
    if (a->cfg.margin_px > 0) lim.margin_px = a->cfg.margin_px;
  }
  acal_info_options o = a->cfg.info;
  o.max_stations = budget;
  int32_t room = ACAL_MAX_STATIONS - a->problem.num_stations;
  int32_t n = cur->num_points > 0 ? cur->num_points : 1, room_obs = (ACAL_MAX_OBS - a->problem.num_obs) / n;
  if (o.max_stations > room) o.max_stations = room;
  if (o.max_stations > room_obs) o.max_stations = room_obs;
  acal_status st = acal_plan_information(&a->problem, cur, &lim, &o, &a->ws, &a->info, &a->plan);
  if (st) return fail(a, st);
  if (acal_plan_order(&a->plan, &a->cfg.robot, a->target_R, a->target_t) < 0) return fail(a, ACAL_ERR_ARGUMENT);
  a->plans++;
  a->phase = ACAL_PHASE_PLANNED;
  a->station_offset = a->problem.num_stations - 1;
  a->station = 1;
  a->num_stations = a->plan.num_stations;
  a->skipped = 0;
  if (a->station >= a->num_stations) { a->state = ACAL_ACTIVE_COMPUTE; return ACAL_OK; }
  a->state = ACAL_ACTIVE_MOVE;
  set_target(a);
  return ACAL_OK;
}
#else
static acal_status plan_information(acal_active *a, const acal_result *cur, int32_t budget) {
  (void)cur; (void)budget;
  return fail(a, ACAL_ERR_NOT_BUILT);
}
#endif

/* The calibration of this phase's data: with the model identification, or
 * of the configured model. */
static acal_status solve(acal_active *a, acal_options *o, acal_result *r) {
  return a->cfg.identify ? acal_identify(&a->problem, o, a->cfg.alpha, &a->ws, r, &a->id)
                         : acal_calibrate(&a->problem, o, &a->ws, r);
}

acal_status acal_active_compute(acal_active *a) {
  if (!a) return ACAL_ERR_ARGUMENT;
  if (a->state != ACAL_ACTIVE_COMPUTE) return ACAL_ERR_STATE;
  acal_status st = acal_problem_finish(&a->problem);
  if (st) return fail(a, st);
  acal_options o = a->cfg.options;
  if (a->phase == ACAL_PHASE_INITIAL) {
    st = solve(a, &o, &a->initial);
    if (st) return fail(a, st);
    if (!a->cfg.plan) {
      a->result = a->initial;
      a->state = ACAL_ACTIVE_DONE;
      return ACAL_OK;
    }
    if (a->cfg.planner == ACAL_PLANNER_OPTIMAL) {
      int32_t b = a->cfg.info.max_stations;
      if (a->cfg.replan_after > 0 && a->cfg.replan_after < b) b = a->cfg.replan_after;
      return plan_information(a, &a->initial, b);
    }
    acal_plan_limits lim = a->cfg.limits;
    if (a->cfg.default_limits) {
      acal_plan_limits_default(&lim, &a->problem, &a->initial);
      if (a->cfg.depth_levels) lim.depth_levels = a->cfg.depth_levels;
      if (a->cfg.margin_px > 0) lim.margin_px = a->cfg.margin_px;
    }
    st = acal_plan_motions(&a->problem, &a->initial, &lim, &a->plan);
    if (st) return fail(a, st);
    st = begin_phase(a, ACAL_PHASE_PLANNED, a->plan.num_stations, a->problem.width, a->problem.height);
    if (st) return fail(a, st);
    return ACAL_OK;
  }
  /* the planned data show the lens better than the initial ones: identify
   * again (the initial choice only shaped the plan); "none" belongs to both
   * lenses, so then the configured model names the lens */
  if (a->initial.model != ACAL_MODEL_NONE) o.model = a->initial.model;
#if ACAL_PLAN_INFO
  /* re-plan once: the first plan's stations, cut at replan_after, already
   * calibrate far better than the initial set (13 stations: fx 3%, the
   * hand-eye rotation degrees off), and the rest planned from that
   * calibration inform the globals more (docs/planning.md) */
  const int32_t planned = a->plan.num_stations - 1;
  if (a->cfg.planner == ACAL_PLANNER_OPTIMAL && a->plans == 1 && a->info.stop == ACAL_INFO_STOP_BUDGET &&
      planned == a->cfg.replan_after && planned < a->cfg.info.max_stations) {
    st = acal_calibrate(&a->problem, &o, &a->ws, &a->result);
    if (st) return fail(a, st);
    return plan_information(a, &a->result, a->cfg.info.max_stations - planned);
  }
#endif
  st = solve(a, &o, &a->result);
  if (st) return fail(a, st);
  a->state = ACAL_ACTIVE_DONE;
  return ACAL_OK;
}

/* The image of point at station j in this phase's data; 0 if seen. */
static int seen_at(const acal_problem *p, int32_t j, int32_t point, acal_real *u, acal_real *v) {
  for (int k = 0; k < p->num_obs; k++)
    if (p->obs[k].station == j && p->obs[k].point == point) { *u = p->obs[k].u; *v = p->obs[k].v; return 1; }
  return 0;
}

/* A prediction is of use to a tracker within the image widened by its own
 * size on every side.  Beyond lies a point near the camera plane, whose
 * finite projection may exceed any pixel coordinate (and int). */
static int near_image(const acal_problem *p, acal_real u, acal_real v) {
  acal_real w = (acal_real)p->width, h = (acal_real)p->height;
  return u >= -w && u <= 2 * w && v >= -h && v <= 2 * h;
}

acal_status acal_active_predict(const acal_active *a, int32_t point, acal_real *u, acal_real *v) {
  if (!a || !u || !v || point < 0 || point >= ACAL_MAX_POINTS) return ACAL_ERR_ARGUMENT;
  if (a->state != ACAL_ACTIVE_MOVE) return ACAL_ERR_STATE;
  acal_real pu, pv;
  if (a->phase == ACAL_PHASE_PLANNED) {
    const acal_result *r = plan_basis(a);
    if (point >= r->num_points) return ACAL_ERR_EMPTY;
    const acal_camera *c = &r->camera;
    acal_real ub, vb;
    acal_station_frame f;
    acal_station_frame_mount(a->cfg.mount, r->R_cg, r->t_cg, a->R_bg0, a->t_bg0, a->target_R,
                             a->target_t, &f);
    if (acal_project(c, &f, r->X[point], &ub, &vb)) return ACAL_ERR_POINT_BEHIND;
    if (!near_image(&a->problem, c->u0 + ub, c->v0 + vb)) return ACAL_ERR_OUT_OF_VIEW;
    if (acal_project_pixel(c, &f, r->X[point], &pu, &pv)) return ACAL_ERR_POINT_BEHIND; /* with its lens */
  } else {
    /* initial phase: the two previous steps of this station's axis motion */
    int32_t j = a->station;
    acal_real u1, v1, u2, v2;
    if (j == 0) return ACAL_ERR_EMPTY;
    int k = initial_step(j, NULL);
    int32_t j1 = k >= 2 ? j - AXIS_MOTIONS : 0, j2 = k >= 3 ? j - 2 * AXIS_MOTIONS : 0;
    if (!seen_at(&a->problem, j1, point, &u1, &v1)) {
      if (!seen_at(&a->problem, 0, point, &u1, &v1)) return ACAL_ERR_EMPTY; /* previous step lost: start over */
      j1 = 0;
    }
    if (j1 == 0 || !seen_at(&a->problem, j2, point, &u2, &v2)) { pu = u1; pv = v1; }
    else { pu = 2 * u1 - u2; pv = 2 * v1 - v2; }
  }
  if (!near_image(&a->problem, pu, pv)) return ACAL_ERR_OUT_OF_VIEW;
  *u = pu;
  *v = pv;
  return ACAL_OK;
}

void acal_active_abort(acal_active *a) {
  if (a && a->state != ACAL_ACTIVE_DONE && a->state != ACAL_ACTIVE_FAILED) a->state = ACAL_ACTIVE_ABORTED;
}
