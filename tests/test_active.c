/* SPDX-License-Identifier: Apache-2.0 */
/* The active procedure as a state machine, driven by the simulated cell. */
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "render.h"
#include "sim.h"

static acal_active A;
static acal_result TRUTH;
static acal_problem SCRATCH;

/* Drive a to DONE/FAILED with the simulated robot and camera. */
static int drive(acal_active *a, const sim_config *c, sim_rng *rng, int skip_every) {
  uint16_t pts[ACAL_MAX_POINTS];
  int pi[ACAL_MAX_POINTS];
  acal_real u[ACAL_MAX_POINTS], v[ACAL_MAX_POINTS];
  int steps = 0;
  while (a->state == ACAL_ACTIVE_MOVE || a->state == ACAL_ACTIVE_COMPUTE) {
    if (++steps > 10000) return -1;
    if (a->state == ACAL_ACTIVE_COMPUTE) { acal_active_compute(a); continue; }
    if (skip_every && a->station > 0 && a->station % skip_every == 0) {
      CHECK(acal_active_skip(a, a->station) == ACAL_OK, "skip");
      continue;
    }
    int n = sim_observe(c, &TRUTH, rng, a->target_R, a->target_t, (a->station == 0 && a->phase == ACAL_PHASE_INITIAL) ? 0 : 1, pi, u, v);
    for (int k = 0; k < n; k++) pts[k] = (uint16_t)pi[k];
    acal_status st = acal_active_report(a, a->station, a->target_R, a->target_t, n, pts, u, v);
    CHECK(st == ACAL_OK, "report station %d: %s", (int)a->station, acal_strerror(st));
    if (st) return -1;
  }
  return 0;
}

static void make_truth(sim_config *c) {
  char err[100];
  CHECK(sim_generate(c, &SCRATCH, &TRUTH, err, sizeof err) == 0, "sim: %s", err);
}

static void test_full_procedure(void) {
  sim_config c;
  sim_config_default(&c);
  c.model = ACAL_MODEL_RADIAL;
  c.seed = 5;
  make_truth(&c);
  sim_rng rng;
  sim_rng_seed(&rng, 5);
  acal_active_config cfg;
  acal_active_config_default(&cfg);
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start");
  CHECK(A.state == ACAL_ACTIVE_MOVE && A.station == 0, "station 0 first");
  CHECK(drive(&A, &c, &rng, 0) == 0, "drive");
  CHECK(A.state == ACAL_ACTIVE_DONE, "state %s: %s", acal_active_state_name(A.state), acal_strerror(A.status));
  CHECK(A.id.chosen == ACAL_MODEL_RADIAL, "identified %s", acal_model_name(A.id.chosen));
  CHECK(A.result.model == A.id.chosen, "final model");
  printf("    initial: %d stations, sigma fx %.3f u0 %.3f; planned: %d stations, sigma fx %.3f u0 %.3f; fx error %.3f px\n",
         1 + 12 * A.cfg.steps, (double)A.initial.sigma_camera[ACAL_P_FX], (double)A.initial.sigma_camera[ACAL_P_U0],
         (int)A.plan.num_stations, (double)A.result.sigma_camera[ACAL_P_FX], (double)A.result.sigma_camera[ACAL_P_U0],
         (double)(A.result.camera.fx - TRUTH.camera.fx));
  CHECK(A.result.sigma_camera[ACAL_P_FX] * 2 < A.initial.sigma_camera[ACAL_P_FX], "planning improved fx");
  CHECK(fabs((double)(A.result.camera.fx - TRUTH.camera.fx)) < 5 * A.result.sigma_camera[ACAL_P_FX] + 0.5, "fx near the truth");
  acal_real D[9];
  acal_mat3_tmul(TRUTH.R_cg, A.result.R_cg, D);
  CHECK(acal_rot_angle(D) * 57.3 < 0.5, "hand-eye rotation error %.3f deg", acal_rot_angle(D) * 57.3);
}

/* OpenCV's lens through the procedure (options.model names the lens): with
 * no distortion the initial calibration chooses "none", which both lenses
 * share, and the final identification must still test OpenCV's nested
 * models; with k1 k2 the procedure finds opencv-k1k2, and the planned
 * phase's predictions go through OpenCV's lens (the paper's inversion would
 * miss the corners by the distortion, up to 12 px). */
static void test_opencv_lens(void) {
  static const double lens[2][5] = {{0, 0, 0, 0, 0}, {-0.0252, -0.0387, 0, 0, 0}};
  static const acal_model want[2] = {ACAL_MODEL_NONE, ACAL_MODEL_CV_K2};
  for (int L = 0; L < 2; L++) {
    sim_config c;
    sim_config_default(&c);
    c.lens = ACAL_LENS_OPENCV;
    for (int k = 0; k < 5; k++) c.opencv[k] = lens[L][k];
    c.seed = 5;
    make_truth(&c);
    CHECK(TRUTH.model == want[L], "lens %d: truth %s", L, acal_model_name(TRUTH.model));
    sim_rng rng;
    sim_rng_seed(&rng, 5);
    acal_active_config cfg;
    acal_active_config_default(&cfg);
    cfg.options.model = ACAL_MODEL_CV_K3;
    /* the grid planner's 49 initial stations: from the optimal planner's 13
     * the initial model of an OpenCV lens is often wrong and the predictions
     * of the planned images 30-70 px off (docs/planning.md) */
    cfg.planner = ACAL_PLANNER_GRID;
    acal_real R0[9], t0[3];
    sim_base_pose(R0, t0);
    CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start");
    uint16_t pts[ACAL_MAX_POINTS];
    int pi[ACAL_MAX_POINTS], steps = 0, predicted = 0, planned = 0;
    acal_real u[ACAL_MAX_POINTS], v[ACAL_MAX_POINTS];
    double worst = 0;
    while ((A.state == ACAL_ACTIVE_MOVE || A.state == ACAL_ACTIVE_COMPUTE) && ++steps < 10000) {
      if (A.state == ACAL_ACTIVE_COMPUTE) { acal_active_compute(&A); continue; }
      int n = sim_observe(&c, &TRUTH, &rng, A.target_R, A.target_t, (A.station == 0 && A.phase == ACAL_PHASE_INITIAL) ? 0 : 1, pi, u, v);
      for (int k = 0; k < n; k++) {
        pts[k] = (uint16_t)pi[k];
        acal_real pu, pv;
        planned += A.phase == ACAL_PHASE_PLANNED;
        if (A.phase == ACAL_PHASE_PLANNED && acal_active_predict(&A, pi[k], &pu, &pv) == ACAL_OK) {
          double e = hypot((double)(pu - u[k]), (double)(pv - v[k]));
          if (e > worst) worst = e;
          predicted++;
        }
      }
      CHECK(acal_active_report(&A, A.station, A.target_R, A.target_t, n, pts, u, v) == ACAL_OK, "report");
    }
    CHECK(A.state == ACAL_ACTIVE_DONE, "lens %d: state %s: %s", L, acal_active_state_name(A.state), acal_strerror(A.status));
    printf("    OpenCV lens %d: initial %s, final %s over %d models; %d of %d planned images predicted, within %.2f px\n", L,
           acal_model_name(A.initial.model), acal_model_name(A.id.chosen), A.id.num_models, predicted, planned, worst);
    CHECK(A.id.num_models == 5, "lens %d: the final identification tested OpenCV's models (%d)", L, A.id.num_models);
    CHECK(A.id.chosen == want[L] && A.result.model == want[L], "lens %d: identified %s", L, acal_model_name(A.id.chosen));
    if (L == 0) CHECK(A.initial.model == ACAL_MODEL_NONE, "the initial calibration chose none (what the case is about)");
    else {
      CHECK(A.result.camera.lens == ACAL_LENS_OPENCV, "OpenCV's lens estimated");
      for (int k = 0; k < 2; k++) {
        int i = k ? ACAL_P_K2 : ACAL_P_K1;
        double e = (double)acal_param_value(&A.result, i) - lens[L][k];
        CHECK(fabs(e) < 5 * (double)A.result.sigma_camera[i], "%s error %.4g, sigma %.3g", acal_params[i].symbol, e, (double)A.result.sigma_camera[i]);
      }
    }
    /* every image predicted, to the initial calibration's error (a few px; OpenCV's
     * k1 read as the paper's px^-2 would not invert at all) */
    CHECK(planned > 100 && predicted == planned && worst < 6, "lens %d: %d of %d predicted, worst %.2f px", L, predicted, planned, worst);
  }
}

/* The static-camera cell: the whole procedure completes, the initial
 * rotations keep the points in view, the plan moves the gripper in front of
 * the fixed camera within the box, and the final camera -> base reaches the
 * targets of docs/planning.md. */
static void test_eye_to_hand(void) {
  sim_config c;
  sim_config_static_camera(&c);
  c.seed = 1;
  make_truth(&c);
  sim_rng rng;
  sim_rng_seed(&rng, 1);
  acal_active_config cfg;
  acal_active_config_default(&cfg);
  cfg.mount = ACAL_MOUNT_EYE_TO_HAND;
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  cfg.mount = 2;
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_ERR_ARGUMENT, "mount 2 refused");
  cfg.mount = ACAL_MOUNT_EYE_TO_HAND;
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start");
  CHECK(drive(&A, &c, &rng, 0) == 0, "drive");
  CHECK(A.state == ACAL_ACTIVE_DONE, "state %s: %s", acal_active_state_name(A.state), acal_strerror(A.status));
  CHECK(A.problem.mount == ACAL_MOUNT_EYE_TO_HAND, "the planned data are eye-to-hand");
  int seen = 0;
  for (int k = 0; k < A.problem.num_obs; k++) seen += A.problem.obs[k].station > 0;
  CHECK(seen >= 12 * A.planned_stations * 9 / 10, "%d of %d planned observations in view", seen, 12 * (int)A.planned_stations);
  acal_plan_limits lim;
  acal_plan_limits_default(&lim, &A.problem, &A.initial);
  for (int j = 0; j < A.plan.num_stations; j++)
    for (int k = 0; k < 3; k++)
      CHECK(A.plan.st[j].t_bg[k] >= lim.box_min[k] && A.plan.st[j].t_bg[k] <= lim.box_max[k], "station %d outside the box", j);
  acal_real D[9], dt = 0;
  acal_mat3_tmul(TRUTH.R_cg, A.result.R_cg, D);
  for (int k = 0; k < 3; k++) dt += (A.result.t_cg[k] - TRUTH.t_cg[k]) * (A.result.t_cg[k] - TRUTH.t_cg[k]);
  double smax = 0, rmax = 0;
  for (int k = 0; k < 3; k++) {
    if (A.result.sigma_t[k] > smax) smax = (double)A.result.sigma_t[k];
    if (A.result.sigma_rpy[k] * 57.29578 > rmax) rmax = (double)A.result.sigma_rpy[k] * 57.29578;
  }
  printf("    eye-to-hand: %d + %d stations; camera -> base error %.3f deg %.3f mm, largest sigma %.3f mm %.4f deg\n",
         1 + 12 * A.cfg.steps, (int)A.planned_stations, acal_rot_angle(D) * 57.29578, sqrt((double)dt), smax, rmax);
  CHECK(smax <= 0.3 && rmax <= 0.05, "final sigmas %.3f mm %.4f deg above 0.3 mm 0.05 deg", smax, rmax);
  CHECK(acal_rot_angle(D) * 57.29578 < 4 * rmax && sqrt((double)dt) < 4 * 1.8 * smax, "camera -> base far from the truth");
}

static int max_level(const acal_plan *plan) {
  int m = -1;
  for (int j = 0; j < plan->num_stations; j++) if (plan->st[j].level > m) m = plan->st[j].level;
  return m;
}

/* The optimal planner (the default): the final calibration has the initial
 * and the planned stations, the budget is kept, the robot time counts every
 * station's settle and capture; the grid planner plans 221 stations after 49. */
static void test_optimal_procedure(void) {
  sim_config c;
  sim_config_default(&c);
  c.seed = 9;
  c.model = 1;
  make_truth(&c);
  acal_active_config cfg;
  acal_active_config_default(&cfg);
  CHECK(cfg.planner == ACAL_PLANNER_OPTIMAL, "optimal by default");
  cfg.info.max_stations = 30;
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  sim_rng rng;
  sim_rng_seed(&rng, 9);
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start");
  CHECK(drive(&A, &c, &rng, 0) == 0 && A.state == ACAL_ACTIVE_DONE, "optimal: %s", acal_strerror(A.status));
  int used = 0;
  for (int j = 0; j < A.problem.num_stations; j++) used += A.problem.stations[j].has_pose;
  printf("    optimal: %d initial + %d planned stations, final calibration on %d, robot %.1f s; sigma fx %.3f u0 %.3f\n",
         (int)A.initial_stations, (int)A.planned_stations, used, (double)A.robot_seconds,
         (double)A.result.sigma_camera[ACAL_P_FX], (double)A.result.sigma_camera[ACAL_P_U0]);
  /* re-planned once after replan_after (20) stations: the second plan has the other 10 */
  CHECK(A.initial_stations == 1 + 12 * A.cfg.steps && A.planned_stations == 30 && A.plans == 2 &&
            A.plan.num_stations == 1 + 30 - cfg.replan_after,
        "%d initial, %d planned in %d plans", (int)A.initial_stations, (int)A.planned_stations, (int)A.plans);
  CHECK(used == A.initial_stations + A.planned_stations, "the final calibration uses both sequences: %d stations", used);
  CHECK(A.robot_seconds >= (A.initial_stations + A.planned_stations) * (cfg.robot.settle_s + cfg.robot.capture_s),
        "robot time %.1f s", (double)A.robot_seconds);
  CHECK(A.result.sigma_camera[ACAL_P_FX] * 5 < A.initial.sigma_camera[ACAL_P_FX], "planning improved fx");
  /* one plan of the whole budget from the initial calibration */
  acal_active_config one = cfg;
  one.replan_after = 0;
  sim_rng_seed(&rng, 9);
  CHECK(acal_active_start(&A, &one, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start, no re-plan");
  CHECK(drive(&A, &c, &rng, 0) == 0 && A.state == ACAL_ACTIVE_DONE, "no re-plan: %s", acal_strerror(A.status));
  CHECK(A.planned_stations == 30 && A.plans == 1 && A.plan.num_stations == 31, "no re-plan: %d planned in %d plans",
        (int)A.planned_stations, (int)A.plans);
  acal_active_config bad = cfg;
  bad.replan_after = -1;
  CHECK(acal_active_start(&A, &bad, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_ERR_ARGUMENT, "replan_after -1 refused");
  bad = cfg;
  bad.margin_px = -1;
  CHECK(acal_active_start(&A, &bad, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_ERR_ARGUMENT, "margin_px -1 refused");
  bad = cfg;
  bad.planner = 2;
  CHECK(acal_active_start(&A, &bad, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_ERR_ARGUMENT, "planner 2 refused");
  bad = cfg;
  bad.robot.speed_deg_s = 0;
  CHECK(acal_active_start(&A, &bad, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_ERR_ARGUMENT, "zero rotation speed refused");
  bad = cfg;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) bad.info.weight[k] = 0;
  CHECK(acal_active_start(&A, &bad, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_ERR_PLAN_WEIGHTS, "all-zero weights refused");
  cfg.planner = ACAL_PLANNER_GRID;
  sim_rng_seed(&rng, 9);
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start grid");
  CHECK(drive(&A, &c, &rng, 0) == 0 && A.state == ACAL_ACTIVE_DONE, "grid: %s", acal_strerror(A.status));
  CHECK(A.initial_stations == 49 && A.planned_stations == 221, "grid: %d + %d stations", (int)A.initial_stations, (int)A.planned_stations);
}

/* cfg.depth_levels sets the grid plan's levels; the default is the limits' 5 */
static void test_plan_levels(void) {
  sim_config c;
  sim_config_default(&c);
  c.seed = 7;
  make_truth(&c);
  acal_active_config cfg;
  acal_active_config_default(&cfg);
  cfg.planner = ACAL_PLANNER_GRID;
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  int stations[2] = {0, 0};
  for (int k = 0; k < 2; k++) {
    cfg.depth_levels = k ? 3 : 0;
    sim_rng rng;
    sim_rng_seed(&rng, 7);
    CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start");
    CHECK(drive(&A, &c, &rng, 0) == 0 && A.state == ACAL_ACTIVE_DONE, "levels %d: %s", (int)cfg.depth_levels, acal_strerror(A.status));
    CHECK(max_level(&A.plan) == (k ? 2 : 4), "levels %d: deepest level index %d", (int)cfg.depth_levels, max_level(&A.plan));
    stations[k] = (int)A.plan.num_stations;
  }
  CHECK(stations[1] < stations[0], "3 levels %d stations, default %d", stations[1], stations[0]);
  printf("    planned stations: %d with the default 5 levels, %d with 3\n", stations[0], stations[1]);
  cfg.depth_levels = 6;
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_ERR_ARGUMENT, "6 levels refused");
  cfg.depth_levels = -1;
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_ERR_ARGUMENT, "-1 levels refused");
}

/* A camera triggered once per station, as a V4L2 camera in acald: no frames
 * in between, so the points jump by up to ~170 px.  acal_active_predict()
 * with acal_tracker_relocate() (initial phase) and acal_tracker_update()
 * (planned phase) must find them, never under another point's id. */
static void test_one_frame_per_station(void) {
  enum { W = 640, H = 480 };
  static uint8_t img[W * H];
  static acal_detect_work work;
  static acal_tracker tr;
  static acal_blob b[64];
  static acal_real ref[ACAL_MAX_TRACKS][2];
  sim_config c;
  sim_config_default(&c);
  c.points = 6;
  c.seed = 2;
  make_truth(&c);
  render_config rc;
  render_config_default(&rc);
  sim_rng rng;
  sim_rng_seed(&rng, 2);
  acal_active_config cfg;
  acal_active_config_default(&cfg);
  cfg.depth_levels = 1;
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  CHECK(acal_active_start(&A, &cfg, R0, t0, W, H, ACAL_ABI) == ACAL_OK, "start");
  acal_frame f = {img, W, H, W, 0, 0};
  int visible[2] = {0, 0}, found[2] = {0, 0}, wrong = 0, steps = 0;
  while ((A.state == ACAL_ACTIVE_MOVE || A.state == ACAL_ACTIVE_COMPUTE) && ++steps < 1000) {
    if (A.state == ACAL_ACTIVE_COMPUTE) { acal_active_compute(&A); continue; }
    acal_station_frame g;
    acal_station_frame_at(TRUTH.R_cg, TRUTH.t_cg, R0, t0, A.target_R, A.target_t, &g);
    render_frame(&rc, &TRUTH, &g, W, H, img, &rng, 0);
    int n = 0, first = A.phase == ACAL_PHASE_INITIAL && A.station == 0;
    if (first) CHECK(acal_tracker_init(&tr, NULL, ACAL_ABI) == ACAL_OK && acal_detect_work_init(&work, ACAL_ABI) == ACAL_OK, "init");
    tr.gate_px = 15; /* below half the closest spacing of the points in the image */
    CHECK(acal_detect(&f, &tr.opt, &work, b, 64, &n, NULL) == ACAL_OK, "detect");
    if (first) { /* the tracks in the truth's order, for the checks */
      for (int i = 0; i < TRUTH.num_points; i++) {
        acal_real tu, tv;
        int best = -1;
        render_true_centre(&TRUTH, &g, i, &tu, &tv);
        for (int k = 0; k < n; k++) if (hypot((double)(b[k].u - tu), (double)(b[k].v - tv)) < 2) best = k;
        CHECK(best >= 0, "point %d at station 0", i);
        if (best < 0) return;
        acal_tracker_add(&tr, &b[best], NULL);
      }
    } else {
      for (int i = 0; i < tr.num_tracks; i++)
        if (acal_active_predict(&A, i, &ref[i][0], &ref[i][1])) ref[i][0] = ref[i][1] = (acal_real)NAN;
      if (A.phase == ACAL_PHASE_INITIAL) CHECK(acal_tracker_relocate(&tr, b, n, (const acal_real(*)[2])ref) == ACAL_OK, "relocate");
      else CHECK(acal_tracker_update(&tr, &f, (const acal_real(*)[2])ref, &work) == ACAL_OK, "update");
    }
    uint16_t pts[ACAL_MAX_TRACKS];
    acal_real u[ACAL_MAX_TRACKS], v[ACAL_MAX_TRACKS];
    int m = 0;
    for (int i = 0; i < tr.num_tracks; i++) {
      acal_real tu, tv;
      int in_view = !render_true_centre(&TRUTH, &g, i, &tu, &tv) && tu > 12 && tv > 12 && tu < W - 13 && tv < H - 13;
      for (int o = 0; o < TRUTH.num_points && in_view; o++) { /* two discs that touch in the image are no test */
        acal_real ou, ov;
        if (o != i && !render_true_centre(&TRUTH, &g, o, &ou, &ov)) in_view = hypot((double)(ou - tu), (double)(ov - tv)) > 30;
      }
      visible[A.phase] += in_view && !first;
      if (tr.track[i].state != ACAL_TRACK_OK) continue;
      if (hypot((double)(tr.track[i].blob.u - tu), (double)(tr.track[i].blob.v - tv)) > 1) { wrong++; continue; }
      found[A.phase] += !first && in_view;
      pts[m] = (uint16_t)i; u[m] = tr.track[i].blob.u; v[m] = tr.track[i].blob.v; m++;
    }
    acal_status st = m ? acal_active_report(&A, A.station, A.target_R, A.target_t, m, pts, u, v) : acal_active_skip(&A, A.station);
    CHECK(st == ACAL_OK, "report: %s", acal_strerror(st));
    if (st) return;
  }
  printf("    initial phase: %d of %d visible points found; planned: %d of %d; %d under a wrong id\n", found[0], visible[0],
         found[1], visible[1], wrong);
  CHECK(wrong == 0, "%d points under another point's id", wrong);
  CHECK(found[0] >= visible[0] * 95 / 100 && found[1] >= visible[1] * 95 / 100, "found too few");
  CHECK(A.state == ACAL_ACTIVE_DONE, "state %s: %s", acal_active_state_name(A.state), acal_strerror(A.status));
  CHECK(fabs((double)(A.result.camera.fx - TRUTH.camera.fx)) < 2, "fx %.3f, truth %.3f", (double)A.result.camera.fx,
        (double)TRUTH.camera.fx);
  CHECK(acal_active_predict(&A, 0, &ref[0][0], &ref[0][1]) == ACAL_ERR_STATE, "no prediction when done");
}

/* acal_active_predict() for a point that lies nearly in the camera plane at
 * the target (planned phase): its projection is finite but far outside the
 * image (beyond what a tracker's pixel coordinates hold), and is refused by
 * name instead of handed to the tracker. */
static void test_prediction_near_camera_plane(void) {
  sim_config c;
  sim_config_default(&c);
  c.seed = 8;
  make_truth(&c);
  sim_rng rng;
  sim_rng_seed(&rng, 8);
  acal_active_config cfg;
  acal_active_config_default(&cfg);
  cfg.depth_levels = 1;
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start");
  for (int steps = 0; steps < 1000 && A.phase == ACAL_PHASE_INITIAL &&
                      (A.state == ACAL_ACTIVE_MOVE || A.state == ACAL_ACTIVE_COMPUTE); steps++) {
    if (A.state == ACAL_ACTIVE_COMPUTE) { acal_active_compute(&A); continue; }
    int pi[ACAL_MAX_POINTS];
    uint16_t pts[ACAL_MAX_POINTS];
    acal_real u[ACAL_MAX_POINTS], v[ACAL_MAX_POINTS];
    int n = sim_observe(&c, &TRUTH, &rng, A.target_R, A.target_t, A.station != 0, pi, u, v);
    for (int k = 0; k < n; k++) pts[k] = (uint16_t)pi[k];
    if (acal_active_report(&A, A.station, A.target_R, A.target_t, n, pts, u, v)) break;
  }
  CHECK(A.state == ACAL_ACTIVE_MOVE && A.phase == ACAL_PHASE_PLANNED, "planned phase: %s (%s)",
        acal_active_state_name(A.state), acal_strerror(A.status));
  if (A.phase != ACAL_PHASE_PLANNED) return;
  /* the flange at station 0's orientation, moved so that point 0 sits at
   * (50, 0, eps) mm in the camera: camera (base) = R_bg0 R_cg, moves with the flange */
  acal_real Rbc0[9], want[3], d[3];
  acal_mat3_mul(A.R_bg0, A.initial.R_cg, Rbc0);
  static const double eps[] = {10, 1, 1e-2, 1e-4, 1e-6};
  int refused = 0;
  for (int e = 0; e < 5; e++) {
    want[0] = A.initial.X[0][0] - 50; want[1] = A.initial.X[0][1]; want[2] = A.initial.X[0][2] - (acal_real)eps[e];
    acal_mat3_vec(Rbc0, want, d);
    memcpy(A.target_R, A.R_bg0, sizeof A.target_R);
    for (int k = 0; k < 3; k++) A.target_t[k] = A.t_bg0[k] + d[k];
    acal_real u = 0, v = 0;
    acal_status st = acal_active_predict(&A, 0, &u, &v);
    CHECK(st == ACAL_OK || st == ACAL_ERR_OUT_OF_VIEW || st == ACAL_ERR_POINT_BEHIND, "eps %g: %s", eps[e], acal_strerror(st));
    if (st == ACAL_OK)
      CHECK(u >= -c.width && u <= 2 * c.width && v >= -c.height && v <= 2 * c.height, "eps %g mm: predicted at %g %g",
            eps[e], (double)u, (double)v);
    refused += st == ACAL_ERR_OUT_OF_VIEW;
  }
  CHECK(refused >= 2, "%d of 5 refused as out of view", refused);
}

static void test_misuse_and_faults(void) {
  sim_config c;
  sim_config_default(&c);
  c.seed = 6;
  make_truth(&c);
  sim_rng rng;
  sim_rng_seed(&rng, 6);
  acal_active_config cfg;
  acal_active_config_default(&cfg);
  cfg.plan = 0;
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  memset(&A, 0, sizeof A); /* IDLE, whatever the tests before left */
  CHECK(acal_active_compute(&A) == ACAL_ERR_STATE && A.state == ACAL_ACTIVE_IDLE, "compute out of turn");
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI ^ 1) == ACAL_ERR_ABI_MISMATCH, "abi");
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "start");
  uint16_t p[2] = {0, 1};
  acal_real u[2] = {300, 310}, v[2] = {200, (acal_real)NAN};
  CHECK(acal_active_report(&A, 3, R0, t0, 0, p, u, v) == ACAL_ERR_STALE_STATION, "stale station");
  CHECK(acal_active_report(&A, 0, R0, t0, 2, p, u, v) == ACAL_ERR_NUMBER, "NaN observation");
  CHECK(A.state == ACAL_ACTIVE_MOVE && A.station == 0 && A.problem.num_obs == 0, "a bad report changes nothing");
  v[1] = (acal_real)(c.height + 5);
  CHECK(acal_active_report(&A, 0, R0, t0, 2, p, u, v) == ACAL_ERR_OBS_OUTSIDE, "observation outside the image");
  CHECK(A.state == ACAL_ACTIVE_MOVE && A.station == 0 && A.problem.num_obs == 0 && !A.problem.stations[0].has_pose,
        "a report with a pixel outside the image changes nothing");
  CHECK(acal_active_compute(&A) == ACAL_ERR_STATE, "compute while moving");
  /* lost stations: every 5th skipped, still calibrates */
  CHECK(drive(&A, &c, &rng, 5) == 0, "drive");
  CHECK(A.state == ACAL_ACTIVE_DONE, "with lost stations: %s (%s)", acal_active_state_name(A.state), acal_strerror(A.status));
  CHECK(A.skipped > 0, "stations skipped");
  CHECK(acal_active_compute(&A) == ACAL_ERR_STATE && A.state == ACAL_ACTIVE_DONE, "compute when done");
  /* abort */
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "restart");
  acal_active_abort(&A);
  CHECK(A.state == ACAL_ACTIVE_ABORTED, "aborted");
  CHECK(acal_active_report(&A, 0, R0, t0, 0, p, u, v) == ACAL_ERR_STATE, "no report after abort");
  /* station 0 lost: nothing to calibrate against */
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "restart");
  CHECK(acal_active_skip(&A, 0) == ACAL_ERR_NO_POSE && A.state == ACAL_ACTIVE_FAILED, "station 0 cannot be skipped");
  /* a robot that never moves: every report at station 0's pose -> a named failure */
  CHECK(acal_active_start(&A, &cfg, R0, t0, c.width, c.height, ACAL_ABI) == ACAL_OK, "restart");
  while (A.state == ACAL_ACTIVE_MOVE) {
    int pi[ACAL_MAX_POINTS];
    uint16_t pts[ACAL_MAX_POINTS];
    acal_real uu[ACAL_MAX_POINTS], vv[ACAL_MAX_POINTS];
    int n = sim_observe(&c, &TRUTH, &rng, R0, t0, 0, pi, uu, vv);
    for (int k = 0; k < n; k++) pts[k] = (uint16_t)pi[k];
    acal_active_report(&A, A.station, R0, t0, n, pts, uu, vv);
  }
  acal_active_compute(&A);
  CHECK(A.state == ACAL_ACTIVE_FAILED && A.status != ACAL_OK, "robot stood still: %s", acal_strerror(A.status));
  printf("    robot that never moved -> %s\n", acal_strerror(A.status));
}

/* M1 (6.6 px radial) at 1.3 px, the noise 20% of the distortion, and seeds
 * where the 13 initial stations' test called the lens distorted, with a k1
 * ten times the truth: a plan from that calibration puts the points outside
 * the image at a third to half of its stations, and k1 was then not told
 * from the noise (identified "none").  The second plan comes from a
 * calibration on 33 stations: its stations see their points, and the lens
 * is identified (docs/planning.md). */
static void test_replan_identifies_radial(void) {
  static const int seeds[] = {9, 48, 100, 113, 138};
  int distorted = 0;
  for (int q = 0; q < (int)(sizeof seeds / sizeof seeds[0]); q++) {
    sim_config c;
    sim_config_default(&c);
    c.model = ACAL_MODEL_RADIAL;
    c.noise_px = 1.3;
    c.seed = (uint64_t)seeds[q];
    make_truth(&c);
    acal_active_config cfg;
    acal_active_config_default(&cfg);
    char err[200];
    CHECK(sim_run_active(&c, &TRUTH, &A, &cfg, NULL, err, sizeof err) == 0, "seed %d: %s", seeds[q], err);
    int seen = 0, second = 0;
    for (int k = 0; k < A.problem.num_obs; k++) seen += A.problem.obs[k].station > A.station_offset;
    second = 2 * (A.plan.num_stations - 1);
    printf("    seed %d: initial %s (k1 %.3g, truth %.3g), final %s; second plan: %d of %d images\n", seeds[q],
           acal_model_name(A.initial.model), (double)A.initial.camera.k1, (double)TRUTH.camera.k1,
           acal_model_name(A.id.chosen), seen, second);
    distorted += A.initial.model != ACAL_MODEL_NONE;
    CHECK(A.plans == 2 && A.planned_stations == cfg.info.max_stations, "seed %d: %d planned", seeds[q], (int)A.planned_stations);
    CHECK(seen >= second * 3 / 4, "seed %d: the second plan's stations saw %d of %d images", seeds[q], seen, second);
    CHECK(A.id.chosen == ACAL_MODEL_RADIAL, "seed %d: identified %s", seeds[q], acal_model_name(A.id.chosen));
  }
  /* what the case is about: since the station-clustered covariance falls
   * back to CR3 where its leverage-corrected form is not positive definite
   * (13 stations for 13 unknowns), three of the five initial tests call
   * "none"; seeds 48 and 138 still start from a wrongly distorted lens */
  CHECK(distorted >= (ACAL_REAL_IS_FLOAT ? 1 : 2), "%d of 5 initial calibrations called the lens distorted", distorted);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"full_procedure", test_full_procedure},
    {"opencv_lens", test_opencv_lens},
    {"plan_levels", test_plan_levels},
    {"optimal_procedure", test_optimal_procedure},
    {"replan_identifies_radial", test_replan_identifies_radial},
    {"one_frame_per_station", test_one_frame_per_station},
    {"prediction_near_camera_plane", test_prediction_near_camera_plane},
    {"misuse_and_faults", test_misuse_and_faults},
    {"eye_to_hand", test_eye_to_hand},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "active-float" : "active-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
