/* SPDX-License-Identifier: Apache-2.0 */
/* Motion planning: the plan keeps its limits, round-trips through the plan
 * file, and (reduced Table II) reduces the sigmas of the intrinsics and the
 * points at least 2x with about the same number of stations. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "plan_io.h"
#include "sim.h"

static acal_problem P;
static acal_workspace WS;
static acal_result INIT, FINAL, TRUTH;
static acal_plan PLAN, BACK;

static int initial_calibration(uint64_t seed) {
  sim_config c;
  sim_config_default(&c);
  c.motions = SIM_INITIAL;
  c.seed = seed;
  char err[100];
  if (sim_generate(&c, &P, &TRUTH, err, sizeof err)) return -1;
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_NONE;
  return acal_calibrate(&P, &o, &WS, &INIT) == ACAL_OK ? 0 : -1;
}

static void test_limits_and_file(void) {
  CHECK(initial_calibration(11) == 0, "initial calibration");
  acal_plan_limits lim;
  acal_plan_limits_default(&lim, &P, &INIT);
  CHECK(acal_plan_motions(&P, &INIT, &lim, &PLAN) == ACAL_OK, "plan");
  /* at least 25 image points per depth level with the default limits */
  for (int l = 0; l < lim.depth_levels; l++) {
    int n = 0;
    for (int j = 0; j < PLAN.num_stations; j++) n += (PLAN.st[j].kind == ACAL_PLAN_TRANSLATION && PLAN.st[j].level == l) * INIT.num_points;
    CHECK(n >= 25, "level %d: %d image points", l, n);
  }
  /* tighter limits are kept */
  lim.max_tilt_deg = 12;
  for (int k = 0; k < 3; k++) { lim.box_min[k] = P.t_bg0[k] - 120; lim.box_max[k] = P.t_bg0[k] + 120; }
  CHECK(acal_plan_motions(&P, &INIT, &lim, &PLAN) == ACAL_OK, "plan");
  int nt = 0, nr = 0;
  for (int j = 0; j < PLAN.num_stations; j++) {
    const acal_plan_station *s = &PLAN.st[j];
    nt += s->kind == ACAL_PLAN_TRANSLATION; nr += s->kind == ACAL_PLAN_ROTATION;
    for (int k = 0; k < 3; k++) CHECK(s->t_bg[k] >= lim.box_min[k] - 1e-6 && s->t_bg[k] <= lim.box_max[k] + 1e-6, "station %d outside the box", j);
    acal_real D[9];
    acal_mat3_tmul(P.R_bg0, s->R_bg, D);
    CHECK(acal_rot_angle(D) * ACAL_RAD2DEG <= lim.max_tilt_deg + 1e-3, "station %d tilt %.2f deg", j, acal_rot_angle(D) * ACAL_RAD2DEG);
  }
  CHECK(PLAN.st[0].kind == ACAL_PLAN_REFERENCE, "station 0 is the reference");
  CHECK(nt >= 3 * 4 && nr >= 8, "%d translations, %d rotations", nt, nr);
  printf("    plan: %d stations (%d translations, %d rotations), %d candidates dropped by the limits\n", (int)PLAN.num_stations, nt, nr, (int)PLAN.skipped);
  /* the file round trip */
  FILE *f = tmpfile();
  CHECK(f && tool_write_plan(f, &PLAN, "test") == 0, "write");
  rewind(f);
  acal_plan_init(&BACK);
  char line[512];
  acal_status st = ACAL_OK;
  while (st == ACAL_OK && fgets(line, sizeof line, f)) st = acal_plan_line(&BACK, line, strlen(line));
  fclose(f);
  CHECK(st == ACAL_OK && BACK.num_stations == PLAN.num_stations, "read back: %s", acal_strerror(st));
  /* the file has 6 decimals: achieved 5.0e-7 mm double, 1.2e-4 mm float */
  for (int j = 0; j < PLAN.num_stations && j < BACK.num_stations; j++)
    for (int k = 0; k < 3; k++) CHECK(fabs((double)(BACK.st[j].t_bg[k] - PLAN.st[j].t_bg[k])) < TOL(1e-5, 1e-3), "station %d position", j);
  /* executing it: the points stay in view */
  sim_config c;
  sim_config_default(&c);
  c.plan = &PLAN;
  c.seed = 11;
  char err[100];
  CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim --plan: %s", err);
  CHECK(P.num_obs >= PLAN.num_stations * 2 * 95 / 100, "%d of %d observations in view", (int)P.num_obs, (int)PLAN.num_stations * 2);
}

static void test_plan_file_errors(void) {
  static const struct { const char *text; acal_status want; } c[] = {
    {"acal-plan 2\n", ACAL_ERR_HEADER},
    {"acal-plan 1\nstation 0 translation 0 0 0 0 1 0 0 0\n", ACAL_ERR_SYNTAX},       /* station 0 must be the reference */
    {"acal-plan 1\nstation 1 reference 0 0 0 0 1 0 0 0\n", ACAL_ERR_DUPLICATE},      /* out of order */
    {"acal-plan 1\nstation 0 reference 0 0 0 0 2 0 0 0\n", ACAL_ERR_QUATERNION},
    {"acal-plan 1\nstation 0 reference 0 0 0 nan 1 0 0 0\n", ACAL_ERR_NUMBER},
    {"acal-plan 1\nstation 0 sideways 0 0 0 0 1 0 0 0\n", ACAL_ERR_SYNTAX},
    {"acal-plan 1\nwhatever\n", ACAL_ERR_UNKNOWN_LINE},
    {"acal-plan 1\nx-note ok\nimage 640 480\nstation 0 reference 0 1 2 3 1 0 0 0\n", ACAL_OK},
  };
  for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
    acal_plan_init(&BACK);
    acal_status st = ACAL_OK;
    for (const char *s = c[k].text; *s && st == ACAL_OK;) {
      const char *e = strchr(s, '\n');
      st = acal_plan_line(&BACK, s, (size_t)(e - s));
      s = e + 1;
    }
    CHECK(st == c[k].want, "case %d: '%s', want '%s'", (int)k, acal_strerror(st), acal_strerror(c[k].want));
  }
}

/* Limits that would divide by zero (a grid of 1) or overflow a count (a
 * grid or rotation step that makes more stations per level than a plan
 * holds, a tilt step too small to count) get named errors, not a plan that
 * silently drops the stations. */
static void test_bad_limits(void) {
  CHECK(initial_calibration(11) == 0, "initial calibration");
  acal_plan_limits def, lim;
  acal_plan_limits_default(&def, &P, &INIT);
  static const struct { int grid, min_points; double gamma_max, gamma_step, alpha_step; acal_status want; } c[] = {
    {1, 25, 15, 5, 45, ACAL_ERR_PLAN_GRID},
    {100000, 25, 15, 5, 45, ACAL_ERR_PLAN_GRID},
    {0, 2147483647, 15, 5, 45, ACAL_ERR_PLAN_GRID},
    {-1, 25, 15, 5, 45, ACAL_ERR_ARGUMENT},
    {0, 25, 15, 1e-30, 45, ACAL_ERR_PLAN_STEP},
    {0, 25, 15, 5, 1e-30, ACAL_ERR_PLAN_STEP},
    {0, 25, 0, 5, 1e-30, ACAL_ERR_PLAN_STEP},
    {0, 25, (double)INFINITY, 5, 45, ACAL_ERR_PLAN_STEP},
    {0, 25, 15, 0.001, 45, ACAL_ERR_PLAN_STEP},
    {2, 25, 15, 5, 45, ACAL_OK},
    {0, 25, 0, 5, 720, ACAL_OK},
  };
  for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
    lim = def;
    lim.grid = c[k].grid;
    lim.min_points_per_level = c[k].min_points;
    lim.gamma_max_deg = (acal_real)c[k].gamma_max;
    lim.gamma_step_deg = (acal_real)c[k].gamma_step;
    lim.alpha_step_deg = (acal_real)c[k].alpha_step;
    acal_status st = acal_plan_motions(&P, &INIT, &lim, &PLAN);
    CHECK(st == c[k].want, "case %d: '%s', want '%s'", (int)k, acal_strerror(st), acal_strerror(c[k].want));
    if (st == ACAL_OK) {
      int nt = 0;
      for (int j = 0; j < PLAN.num_stations; j++) nt += PLAN.st[j].kind == ACAL_PLAN_TRANSLATION;
      CHECK(nt > 0, "case %d: no translation planned", (int)k);
    }
  }
  /* 15 x 15 translations fit a level, but not five of them: the plan is
   * refused by name and the last good one is kept */
  lim = def;
  CHECK(acal_plan_motions(&P, &INIT, &lim, &PLAN) == ACAL_OK, "default plan");
  int32_t before = PLAN.num_stations;
  acal_real t_last = PLAN.st[before - 1].t_bg[0];
  lim.grid = 15;
  lim.depth_levels = 5;
  acal_status st = acal_plan_motions(&P, &INIT, &lim, &PLAN);
  CHECK(st == ACAL_ERR_PLAN_SIZE, "5 levels of 15 x 15: '%s', want '%s'", acal_strerror(st), acal_strerror(ACAL_ERR_PLAN_SIZE));
  CHECK(PLAN.num_stations == before && PLAN.st[before - 1].t_bg[0] == t_last,
        "the refused plan changed the last one (%d stations, were %d)", (int)PLAN.num_stations, (int)before);
}

/* Reduced Table II: the initial set (49 stations) against a plan of about
 * the same size (3 levels of: 3 x 3 translations, one tilt of 15 deg at 4
 * azimuths, 4 rolls: 52 stations). */
static void test_planning_reduces_sigmas(void) {
  enum { RUNS = 5 };
  double ratio[6] = {0};
  static const char *name[6] = {"u0", "v0", "fx", "fy", "points", "t_cg"};
  int stations_initial = 0, stations_planned = 0;
  for (int s = 0; s < RUNS; s++) {
    CHECK(initial_calibration(50 + (uint64_t)s) == 0, "initial calibration");
    stations_initial = 0;
    for (int j = 0; j < P.num_stations; j++) stations_initial += P.stations[j].has_pose;
    acal_plan_limits lim;
    acal_plan_limits_default(&lim, &P, &INIT);
    lim.depth_levels = 3;
    lim.grid = 3;
    lim.gamma_step_deg = 15;
    lim.alpha_step_deg = 90;
    CHECK(acal_plan_motions(&P, &INIT, &lim, &PLAN) == ACAL_OK, "plan");
    stations_planned = PLAN.num_stations;
    sim_config c;
    sim_config_default(&c);
    c.plan = &PLAN;
    c.seed = 50 + (uint64_t)s;
    char err[100];
    CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim: %s", err);
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_NONE;
    CHECK(acal_calibrate(&P, &o, &WS, &FINAL) == ACAL_OK, "planned calibration");
    for (int k = 0; k < 4; k++) ratio[k] += (double)INIT.sigma_camera[k] / (double)FINAL.sigma_camera[k] / RUNS;
    double a = 0, b = 0;
    for (int i = 0; i < INIT.num_points; i++)
      for (int k = 0; k < 3; k++) { a += (double)INIT.sigma_X[i][k]; b += (double)FINAL.sigma_X[i][k]; }
    ratio[4] += a / b / RUNS;
    ratio[5] += (double)(INIT.sigma_t[0] + INIT.sigma_t[1] + INIT.sigma_t[2]) /
                (double)(FINAL.sigma_t[0] + FINAL.sigma_t[1] + FINAL.sigma_t[2]) / RUNS;
  }
  printf("    stations: initial %d, planned %d\n", stations_initial, stations_planned);
  CHECK(abs(stations_planned - stations_initial) <= stations_initial / 10, "station counts %d vs %d", stations_planned, stations_initial);
  for (int k = 0; k < 6; k++) {
    printf("    sigma %-6s initial / planned = %.2f\n", name[k], ratio[k]);
    if (k == 5) break; /* t_cg: reported, no target */
    CHECK(ratio[k] >= 2, "%s: sigma reduced only %.2fx", name[k], ratio[k]);
  }
}

/* ---- next-best-station planning ---- */
static acal_problem P2;
static acal_workspace WS2;
static acal_info_work IW;

/* Gauss-Jordan inverse of the m x m matrix A (double), for a reference */
static int invert(int m, const acal_real *A, double *Ai) {
  double M[ACAL_NUM_GLOBAL][2 * ACAL_NUM_GLOBAL];
  for (int r = 0; r < m; r++)
    for (int c = 0; c < 2 * m; c++) M[r][c] = c < m ? (double)A[r * m + c] : (c - m == r);
  for (int c = 0; c < m; c++) {
    int piv = c;
    for (int r = c + 1; r < m; r++) if (fabs(M[r][c]) > fabs(M[piv][c])) piv = r;
    if (M[piv][c] == 0) return -1;
    for (int k = 0; k < 2 * m; k++) { double x = M[c][k]; M[c][k] = M[piv][k]; M[piv][k] = x; }
    double d = M[c][c];
    for (int k = 0; k < 2 * m; k++) M[c][k] /= d;
    for (int r = 0; r < m; r++)
      if (r != c) { double f = M[r][c]; for (int k = 0; k < 2 * m; k++) M[r][k] -= f * M[c][k]; }
  }
  for (int r = 0; r < m; r++) for (int c = 0; c < m; c++) Ai[r * m + c] = M[r][m + c];
  return 0;
}

/* The greedy planner's information after its picks (rank-2 updates per
 * point) equals the reduced matrix (23) made from scratch from the data with
 * the chosen stations' predicted observations added: predicted sigmas and
 * criterion. */
static void test_information_update(void) {
  CHECK(initial_calibration(21) == 0, "initial calibration");
  acal_plan_limits lim;
  acal_plan_limits_info_default(&lim, &P, &INIT);
  acal_info_options o;
  acal_info_options_default(&o);
  o.max_stations = 6;
  CHECK(acal_plan_information(&P, &INIT, &lim, &o, &WS, &IW, &PLAN) == ACAL_OK, "plan");
  CHECK(PLAN.num_stations == 7 && IW.picks == 6 && IW.stop == ACAL_INFO_STOP_BUDGET, "%d stations, %d picks, stop %d",
        (int)PLAN.num_stations, (int)IW.picks, (int)IW.stop);
  double wsum = 0;
  for (int a = 0; a < IW.m; a++) wsum += (double)o.weight[IW.active[a]];
  CHECK(IW.criterion < wsum && IW.criterion > 0, "criterion %g below the start's %g (sum of the weights)", (double)IW.criterion, wsum);
  /* from scratch: the same data plus the chosen stations seen exactly as predicted */
  P2 = P;
  const int base = P.num_stations;
  for (int j = 1; j < PLAN.num_stations; j++) {
    CHECK(acal_problem_add_pose_matrix(&P2, base + j - 1, PLAN.st[j].R_bg, PLAN.st[j].t_bg) == ACAL_OK, "pose");
    acal_station_frame f;
    acal_station_frame_at(INIT.R_cg, INIT.t_cg, P.R_bg0, P.t_bg0, PLAN.st[j].R_bg, PLAN.st[j].t_bg, &f);
    for (int i = 0; i < INIT.num_points; i++) {
      acal_real u, v;
      CHECK(acal_project_pixel(&INIT.camera, &f, INIT.X[i], &u, &v) == 0, "projects");
      CHECK(acal_problem_add_obs(&P2, base + j - 1, i, u, v) == ACAL_OK, "obs");
    }
  }
  CHECK(acal_problem_finish(&P2) == ACAL_OK, "finish");
  acal_workspace_reset(&WS2);
  acal_workspace_set_model(&WS2, ACAL_MODEL_FULL);
  acal_real cost;
  CHECK(acal_normal_equations(&P2, &INIT, &WS2, &cost) == ACAL_OK, "normal equations");
  CHECK(acal_reduce_solve(&P2, &WS2, 0) == ACAL_OK, "reduce");
  const int m = WS2.m;
  double Si[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL], worst = 0, crit = 0;
  CHECK(m == IW.m && invert(m, WS2.S, Si) == 0, "invert");
  for (int a = 0; a < m; a++) {
    int k = WS2.active[a];
    double sig = (double)IW.sigma0 * sqrt(Si[a * m + a]);
    double rel = fabs((double)IW.sigma[k] - sig) / sig;
    if (rel > worst) worst = rel;
    crit += (double)o.weight[k] * Si[a * m + a] / ((double)IW.scale[a] * (double)IW.scale[a]);
  }
  double tol = ACAL_REAL_IS_FLOAT ? 1e-3 : 1e-7;
  printf("    6 picks from %d candidates: criterion %.4f (from scratch %.4f), worst sigma difference %.2g relative\n",
         (int)IW.candidates, (double)IW.criterion, crit, worst);
  CHECK(worst <= tol, "predicted sigmas differ from the from-scratch ones by %.3g relative (tolerance %.g)", worst, tol);
  CHECK(fabs(crit - (double)IW.criterion) <= tol * crit, "criterion %.6g vs from scratch %.6g", (double)IW.criterion, crit);
  /* a target that the first pick meets stops there */
  acal_info_options_default(&o);
  o.max_stations = 0;
  CHECK(acal_plan_information(&P, &INIT, &lim, &o, &WS, &IW, &PLAN) == ACAL_OK && IW.picks == 0 && PLAN.num_stations == 1,
        "no budget, no stations");
  o.max_stations = 60;
  o.target_sigma[ACAL_P_FX] = IW.sigma[ACAL_P_FX] * (acal_real)0.99;
  CHECK(acal_plan_information(&P, &INIT, &lim, &o, &WS, &IW, &PLAN) == ACAL_OK, "plan to a target");
  CHECK(IW.stop == ACAL_INFO_STOP_TARGET && IW.sigma[ACAL_P_FX] <= o.target_sigma[ACAL_P_FX] && IW.picks >= 1 && IW.picks <= 3,
        "target: stop %d after %d picks, sigma fx %g", (int)IW.stop, (int)IW.picks, (double)IW.sigma[ACAL_P_FX]);
}

/* The picks keep the cell's limits (box, tilt, every point in the image
 * with the margin), are all different, and the robot-time order is a
 * permutation that is no slower than the order chosen. */
static void test_information_limits_and_order(void) {
  CHECK(initial_calibration(22) == 0, "initial calibration");
  acal_plan_limits lim;
  acal_plan_limits_info_default(&lim, &P, &INIT);
  lim.max_tilt_deg = 12;
  lim.gamma_max_deg = 12;
  lim.gamma_step_deg = 4;
  for (int k = 0; k < 3; k++) { lim.box_min[k] = P.t_bg0[k] - 100; lim.box_max[k] = P.t_bg0[k] + 100; }
  acal_info_options o;
  acal_info_options_default(&o);
  o.max_stations = 40;
  CHECK(acal_plan_information(&P, &INIT, &lim, &o, &WS, &IW, &PLAN) == ACAL_OK, "plan");
  CHECK(PLAN.num_stations == 41, "%d stations", (int)PLAN.num_stations);
  CHECK(PLAN.st[0].kind == ACAL_PLAN_REFERENCE, "station 0 is the reference");
  for (int j = 1; j < PLAN.num_stations; j++) {
    const acal_plan_station *s = &PLAN.st[j];
    for (int k = 0; k < 3; k++) CHECK(s->t_bg[k] >= lim.box_min[k] - 1e-6 && s->t_bg[k] <= lim.box_max[k] + 1e-6, "station %d outside the box", j);
    acal_real D[9];
    acal_mat3_tmul(P.R_bg0, s->R_bg, D);
    CHECK(acal_rot_angle(D) * ACAL_RAD2DEG <= lim.max_tilt_deg + 1e-3, "station %d tilt %.2f deg", j, acal_rot_angle(D) * ACAL_RAD2DEG);
    acal_station_frame f;
    acal_station_frame_at(INIT.R_cg, INIT.t_cg, P.R_bg0, P.t_bg0, s->R_bg, s->t_bg, &f);
    for (int i = 0; i < INIT.num_points; i++) {
      acal_real u, v;
      CHECK(acal_project(&INIT.camera, &f, INIT.X[i], &u, &v) == 0, "in front");
      u += INIT.camera.u0; v += INIT.camera.v0;
      CHECK(u >= lim.margin_px - 1e-3 && v >= lim.margin_px - 1e-3 && u <= P.width - 1 - lim.margin_px + 1e-3 &&
            v <= P.height - 1 - lim.margin_px + 1e-3, "station %d point %d at (%.1f, %.1f) outside the margin", j, i, u, v);
      for (int q = 0; q < i; q++) {
        acal_real uq, vq;
        acal_project(&INIT.camera, &f, INIT.X[q], &uq, &vq);
        uq += INIT.camera.u0; vq += INIT.camera.v0;
        CHECK(hypot((double)(u - uq), (double)(v - vq)) >= lim.min_separation_px - 1e-3, "station %d: points %d and %d %.1f px apart",
              j, q, i, hypot((double)(u - uq), (double)(v - vq)));
      }
    }
    for (int q = 1; q < j; q++)
      CHECK(memcmp(PLAN.st[q].t_bg, s->t_bg, sizeof s->t_bg) || memcmp(PLAN.st[q].R_bg, s->R_bg, sizeof s->R_bg), "stations %d and %d are the same", q, j);
  }
  acal_robot_time rt;
  acal_robot_time_default(&rt);
  acal_real before = 0;
  for (int j = 1; j < PLAN.num_stations; j++)
    before += acal_robot_seconds(&rt, j == 1 ? P.R_bg0 : PLAN.st[j - 1].R_bg, j == 1 ? P.t_bg0 : PLAN.st[j - 1].t_bg, PLAN.st[j].R_bg, PLAN.st[j].t_bg);
  BACK = PLAN;
  acal_real after = acal_plan_order(&PLAN, &rt, P.R_bg0, P.t_bg0);
  printf("    40 picks: robot time %.1f s in the order chosen, %.1f s ordered\n", (double)before, (double)after);
  CHECK(after > 0 && after <= before + 1e-3, "ordered %.2f s, chosen order %.2f s", (double)after, (double)before);
  CHECK(after >= 40 * (rt.settle_s + rt.capture_s), "at least settle and capture at each station");
  for (int j = 1; j < BACK.num_stations; j++) { /* a permutation */
    int found = 0;
    for (int q = 1; q < PLAN.num_stations; q++)
      found += !memcmp(PLAN.st[q].R_bg, BACK.st[j].R_bg, sizeof BACK.st[j].R_bg) &&
               !memcmp(PLAN.st[q].t_bg, BACK.st[j].t_bg, sizeof BACK.st[j].t_bg) && PLAN.st[q].kind == BACK.st[j].kind;
    CHECK(found == 1, "station %d appears %d times after ordering", j, found);
  }
  CHECK(!memcmp(PLAN.st[0].t_bg, BACK.st[0].t_bg, sizeof BACK.st[0].t_bg) && PLAN.st[0].kind == ACAL_PLAN_REFERENCE,
        "the reference stays station 0");
  acal_robot_time bad = rt;
  bad.speed_mm_s = 0;
  CHECK(acal_plan_order(&PLAN, &bad, P.R_bg0, P.t_bg0) < 0, "a zero speed is refused");
  acal_info_options_default(&o);
  o.weight[ACAL_P_FX] = -1;
  CHECK(acal_plan_information(&P, &INIT, &lim, &o, &WS, &IW, &PLAN) == ACAL_ERR_ARGUMENT, "a negative weight is refused");
  /* no weight on the planned model's globals: 0 stations planned "successfully" before */
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) o.weight[k] = 0;
  acal_status st = acal_plan_information(&P, &INIT, &lim, &o, &WS, &IW, &PLAN);
  CHECK(st == ACAL_ERR_PLAN_WEIGHTS, "all weights 0: '%s'", acal_strerror(st));
  o.model = ACAL_MODEL_FULL; /* the paper's lens has no k3 */
  o.weight[ACAL_P_K3] = 1;
  st = acal_plan_information(&P, &INIT, &lim, &o, &WS, &IW, &PLAN);
  CHECK(st == ACAL_ERR_PLAN_WEIGHTS, "weight only on a global the model lacks: '%s'", acal_strerror(st));
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"limits_and_file", test_limits_and_file},
    {"plan_file_errors", test_plan_file_errors},
    {"bad_limits", test_bad_limits},
    {"planning_reduces_sigmas", test_planning_reduces_sigmas},
    {"information_update", test_information_update},
    {"information_limits_and_order", test_information_limits_and_order},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "plan-float" : "plan-double", t, 6, argc, argv);
}
