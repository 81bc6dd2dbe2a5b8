/* SPDX-License-Identifier: Apache-2.0 */
/* Targets of known geometry: the session lines, the solve with the targets'
 * blocks in the reduction, its covariances, and the real boards. */
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "acal/mount.h"
#include "check.h"
#include "common.h"
#include "sim.h"

static acal_problem P;
static acal_workspace WS;
static acal_result RES, TRUTH;

static acal_status line(acal_problem *p, const char *s) { return acal_session_line(p, s, strlen(s)); }

static void test_session_lines(void) {
  acal_problem *p = &P;
  CHECK(acal_problem_init(p, ACAL_ABI) == ACAL_OK, "init");
  CHECK(line(p, "acal-session 1") == ACAL_OK, "header");
  CHECK(line(p, "tpoint 0 0 0 0 0") == ACAL_ERR_TARGET_UNDECLARED, "tpoint before its target");
  CHECK(line(p, "target 0 board-A4_v2.1") == ACAL_OK, "target");
  CHECK(line(p, "target 0 again") == ACAL_ERR_DUPLICATE, "target declared twice");
  CHECK(line(p, "target 1 bad/name") == ACAL_ERR_SYNTAX, "name with '/'");
  CHECK(line(p, "target 1 a234567890123456789012345678901") == ACAL_OK, "31-character name");
  CHECK(line(p, "target 2 a2345678901234567890123456789012") == ACAL_ERR_SYNTAX, "32-character name");
  CHECK(line(p, "target 2") == ACAL_ERR_SYNTAX, "target without a name");
  char s[64];
  snprintf(s, sizeof s, "target %d x", ACAL_MAX_TARGETS);
  CHECK(line(p, s) == ACAL_ERR_LIMIT, "target beyond ACAL_MAX_TARGETS");
  CHECK(line(p, "tpoint 0 3 10 20 0") == ACAL_OK, "tpoint");
  CHECK(line(p, "tpoint 1 3 0 0 0") == ACAL_ERR_DUPLICATE, "a point on two targets");
  CHECK(line(p, "tpoint 0 4 nan 0 0") == ACAL_ERR_NUMBER, "NaN coordinate");
  CHECK(line(p, "tpoint 0 4 1 2") == ACAL_ERR_SYNTAX, "tpoint with 2 coordinates");
  CHECK(line(p, "tpoint 0 4 1 2 3 4") == ACAL_ERR_SYNTAX, "tpoint with 4 coordinates");
  CHECK(line(p, "tpoint 3 4 1 2 3") == ACAL_ERR_TARGET_UNDECLARED, "tpoint of an undeclared target");
  /* what was accepted is kept */
  CHECK(p->num_targets == 2 && !strcmp(p->targets[0].name, "board-A4_v2.1") && acal_point_target(p, 3) == 0 &&
            acal_point_target(p, 4) == -1 && p->tpoint[3][1] == 20,
        "targets %d, '%s', point 3 on %d, point 4 on %d", (int)p->num_targets, p->targets[0].name, acal_point_target(p, 3),
        acal_point_target(p, 4));
  CHECK(strcmp(acal_strerror(ACAL_ERR_TARGET_UNDECLARED), acal_strerror(ACAL_ERR_TARGET_DEGENERATE)) != 0, "texts");
}

/* The simulated cell with points first..last-1 put on target 0 whose true
 * pose in <c0> is (R0, t0, s0): x_i = R0^T (X_i - t0) / s0. */
static void gen_target(sim_config *c, int first, int last, double s0) {
  char err[200];
  CHECK(sim_generate(c, &P, &TRUTH, err, sizeof err) == 0, "sim: %s", err);
  acal_real w[3] = {0.3, -0.2, 0.5}, R0[9], t0[3] = {5, -3, 200};
  acal_rot_from_axis_angle(w, R0);
  CHECK(acal_problem_add_target(&P, 0, "board", 5) == ACAL_OK, "add target");
  for (int i = first; i < last; i++) {
    acal_real d[3], x[3];
    acal_vec3_sub(TRUTH.X[i], t0, d);
    acal_mat3_tvec(R0, d, x);
    for (int a = 0; a < 3; a++) x[a] /= (acal_real)s0;
    CHECK(acal_problem_add_target_point(&P, 0, i, x) == ACAL_OK, "add tpoint %d", i);
  }
  CHECK(acal_problem_finish(&P) == ACAL_OK, "finish");
  TRUTH.num_targets = 1;
  TRUTH.target[0].used = 1;
  acal_pose_copy(R0, t0, TRUTH.target[0].R, TRUTH.target[0].t);
  TRUTH.target[0].scale = (acal_real)s0;
}

static double target_err(const acal_result *r, const acal_result *t, double *rot_deg) {
  acal_real D[9];
  acal_mat3_tmul(r->target[0].R, t->target[0].R, D);
  *rot_deg = acal_rot_angle(D) * ACAL_RAD2DEG;
  acal_real d[3];
  acal_vec3_sub(r->target[0].t, t->target[0].t, d);
  return acal_vec3_norm(d);
}

/* Exact data: the truth, both mounts, all points on the target or half of
 * them, the scale fixed or free. */
static void test_exact(void) {
  for (int mount = 0; mount < 2; mount++)
    for (int variant = 0; variant < 3; variant++) {
      sim_config c;
      sim_config_default(&c);
      c.noise_px = 0; c.robot_t_mm = 0; c.robot_r_deg = 0; c.points = 20; c.mount = mount;
      c.motions = SIM_LARGE;
      const double s0 = variant == 2 ? 0.97 : 1;
      gen_target(&c, 0, variant == 1 ? 10 : 20, s0);
      acal_options o;
      acal_options_default(&o);
      o.model = ACAL_MODEL_FULL;
      o.target_scale_free = variant == 2;
      acal_status st = acal_calibrate(&P, &o, &WS, &RES);
      CHECK(st == ACAL_OK, "mount %d variant %d: %s", mount, variant, acal_strerror(st));
      if (st) continue;
      double rdeg, dt = target_err(&RES, &TRUTH, &rdeg), df = fabs((double)RES.camera.fx - (double)TRUTH.camera.fx);
      acal_real D[9], e[3];
      acal_mat3_tmul(RES.R_cg, TRUTH.R_cg, D);
      acal_vec3_sub(RES.t_cg, TRUTH.t_cg, e);
      CHECK(df < TOL(1e-6, 2e-2) && acal_vec3_norm(e) < TOL(1e-6, 2e-2) && acal_rot_angle(D) < TOL(1e-9, 1e-4) &&
                dt < TOL(1e-6, 2e-2) && rdeg < TOL(1e-7, 1e-2) &&
                fabs((double)RES.target[0].scale - s0) < TOL(1e-9, 1e-4),
            "mount %d variant %d: fx %.3g px, t_cg %.3g mm, target %.3g mm %.3g deg, scale %.9f", mount, variant, df,
            (double)acal_vec3_norm(e), dt, rdeg, (double)RES.target[0].scale);
      /* the unknowns: globals, 3 per free point, 6 (7) for the target */
      int free_pts = variant == 1 ? 10 : 0;
      CHECK(RES.summary.unknowns == WS.m + 3 * free_pts + 6 + (variant == 2),
            "unknowns %d (m %d, %d free points)", RES.summary.unknowns, WS.m, free_pts);
      /* the target's pose in the user frame agrees with the truth's */
      acal_real R[9], t[3], Rt[9], tt[3], C[36];
      CHECK(acal_target_user_frame(&P, &WS, &RES, 0, R, t, C) == ACAL_OK &&
                acal_target_user_frame(&P, NULL, &TRUTH, 0, Rt, tt, NULL) == ACAL_OK,
            "user frame");
      acal_vec3_sub(t, tt, e);
      CHECK(acal_vec3_norm(e) < TOL(1e-6, 5e-2), "user frame t off by %.3g mm", (double)acal_vec3_norm(e));
    }
}

static void test_degenerate(void) {
  sim_config c;
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_LARGE;
  acal_options o;
  acal_options_default(&o);
  gen_target(&c, 0, 2, 1); /* two points */
  CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_ERR_TARGET_DEGENERATE, "2 points: %s",
        acal_strerror(acal_calibrate(&P, &o, &WS, &RES)));
  char err[200];
  CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim: %s", err);
  acal_problem_add_target(&P, 0, "line", 4);
  for (int i = 0; i < 5; i++) {
    acal_real x[3] = {10 * (acal_real)i, 0, 0};
    acal_problem_add_target_point(&P, 0, i, x);
  }
  acal_problem_finish(&P);
  acal_status st = acal_calibrate(&P, &o, &WS, &RES);
  CHECK(st == ACAL_ERR_TARGET_DEGENERATE, "5 points on a line: %s", acal_strerror(st));
}

/* Monte-Carlo: the Gauss-Markov sigmas with the target match the spread,
 * and the known geometry makes the hand-eye better than free points do. */
static void test_covariance_honest(void) {
  enum { RUNS = ACAL_REAL_IS_FLOAT ? 100 : 200, K = 6 };
  double sum[2][K] = {{0}}, sum2[2][K] = {{0}}, sig[K] = {0};
  int n[2] = {0, 0};
  for (int s = 0; s < RUNS; s++)
    for (int with = 0; with < 2; with++) {
      sim_config c;
      sim_config_default(&c);
      c.motions = SIM_LARGE; c.points = 20;
      c.robot_t_mm = 0; c.robot_r_deg = 0;
      c.seed = 7000 + (uint64_t)s;
      gen_target(&c, 0, with ? 20 : 0, 1);
      acal_options o;
      acal_options_default(&o);
      o.model = ACAL_MODEL_RADIAL;
      if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) continue;
      double rd;
      double e[K] = {RES.camera.fx - TRUTH.camera.fx, RES.camera.u0 - TRUTH.camera.u0, RES.t_cg[0] - TRUTH.t_cg[0],
                     RES.t_cg[2] - TRUTH.t_cg[2], RES.X[0][2] - TRUTH.X[0][2], with ? target_err(&RES, &TRUTH, &rd) : 0};
      if (with) e[5] = RES.target[0].t[2] - TRUTH.target[0].t[2];
      double g[K] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_t[0], RES.sigma_t[2],
                     RES.sigma_X[0][2], RES.sigma_target[0][5]};
      for (int k = 0; k < K; k++) {
        sum[with][k] += e[k]; sum2[with][k] += e[k] * e[k];
        if (with) sig[k] += g[k];
      }
      n[with]++;
    }
  CHECK(n[0] == RUNS && n[1] == RUNS, "%d and %d of %d runs calibrated", n[0], n[1], RUNS);
  static const char *name[K] = {"fx", "u0", "t_x", "t_z", "Z_0", "target t_z"};
  for (int k = 0; k < K; k++) {
    double mc = sqrt(sum2[1][k] / n[1] - pow(sum[1][k] / n[1], 2)), gm = sig[k] / n[1];
    double mc_free = sqrt(sum2[0][k] / n[0] - pow(sum[0][k] / n[0], 2));
    printf("    %-10s target: Monte-Carlo %.4g, Gauss-Markov %.4g (ratio %.2f); free points: Monte-Carlo %.4g\n", name[k], mc,
           gm, gm / mc, mc_free);
    CHECK(gm / mc > 0.8 && gm / mc < 1.25, "%s: GM %.4g vs MC %.4g", name[k], gm, mc);
    /* where the known geometry matters on this cell (achieved, double: u0 0.134 against 0.152 px, Z_0 0.060
     * against 0.086 mm; the hand-eye's t_x and t_z gain 1-3%) */
    if (k == 1 || k == 4)
      CHECK(mc < 0.95 * mc_free, "%s: the target's spread %.4g not below the free points' %.4g", name[k], mc, mc_free);
  }
}

/* A board's grid as target 0: point i = r * cols + c at (c s, y(r) s, 0). */
static void add_grid(acal_problem *p, const char *name, int rows, int cols, double s, int flip_rows) {
  CHECK(acal_problem_add_target(p, 0, name, strlen(name)) == ACAL_OK, "target");
  for (int r = 0; r < rows; r++)
    for (int c = 0; c < cols; c++) {
      acal_real x[3] = {(acal_real)(c * s), (acal_real)((flip_rows ? rows - 1 - r : r) * s), 0};
      CHECK(acal_problem_add_target_point(p, 0, r * cols + c, x) == ACAL_OK, "tpoint");
    }
  CHECK(acal_problem_finish(p) == ACAL_OK, "finish");
}

/* rwhe-kuka1 with its 28 x 17 board of 20 mm squares: the data README's
 * reference joint fit (camera in the paper's model, hand-eye, base <- board,
 * robot exact): fx 2068.355, u0 967.366, t_cg (250.71, 34.88, -104.38) mm,
 * rms 2.358 px 2-D; achieved the same to its digits. */
static void test_real_kuka_board(void) {
  if (check_load_real("rwhe-kuka1/session.acal", &P)) return;
  add_grid(&P, "chessboard", 17, 28, 20, 0);
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_calibrate(&P, &o, &WS, &RES);
  CHECK(st == ACAL_OK, "calibrate: %s", acal_strerror(st));
  if (st) return;
  double rms2 = (double)RES.summary.rms_px * sqrt(2.0);
  printf("    kuka board: fx %.3f u0 %.3f t_cg (%.2f %.2f %.2f) mm, rms %.4f px 2-D, %d unknowns\n", (double)RES.camera.fx,
         (double)RES.camera.u0, (double)RES.t_cg[0], (double)RES.t_cg[1], (double)RES.t_cg[2], rms2, RES.summary.unknowns);
  CHECK(fabs((double)RES.camera.fx - 2068.355) < 0.05 && fabs((double)RES.camera.u0 - 967.366) < 0.05, "fx %.3f u0 %.3f",
        (double)RES.camera.fx, (double)RES.camera.u0);
  CHECK(fabs((double)RES.t_cg[0] - 250.71) < 0.01 && fabs((double)RES.t_cg[1] - 34.88) < 0.01 &&
            fabs((double)RES.t_cg[2] + 104.38) < 0.01,
        "t_cg (%.3f %.3f %.3f)", (double)RES.t_cg[0], (double)RES.t_cg[1], (double)RES.t_cg[2]);
  CHECK(fabs(rms2 - 2.358) < 0.001, "rms %.4f px 2-D", rms2);
  CHECK(RES.summary.unknowns == WS.m + 6, "unknowns %d: the globals and the board's 6", RES.summary.unknowns);
}

/* ic-10x10 with its circle grid: spacing 25.4 mm fixed, and free: the
 * README's joint fits (fixed: fx 534.240, t_cg (-81.80, 26.10, 93.11), 1.597
 * px 2-D; free: 24.82 mm, t_cg (-81.0, 23.9, 104.5), 0.733 px). */
static void test_real_ic_grid_scale(void) {
  for (int free_scale = 0; free_scale < 2; free_scale++) {
    if (check_load_real("ic-10x10/session.acal", &P)) return;
    add_grid(&P, "circles", 10, 10, 25.4, 1);
    acal_options o;
    acal_options_default(&o);
    o.target_scale_free = free_scale;
    acal_status st = acal_calibrate(&P, &o, &WS, &RES);
    CHECK(st == ACAL_OK, "calibrate: %s", acal_strerror(st));
    if (st) return;
    double rms2 = (double)RES.summary.rms_px * sqrt(2.0), spacing = 25.4 * (double)RES.target[0].scale;
    printf("    ic-10x10 grid, scale %s: fx %.3f, t_cg (%.2f %.2f %.2f) mm, spacing %.3f +- %.3f mm, rms %.3f px 2-D\n",
           free_scale ? "free" : "fixed", (double)RES.camera.fx, (double)RES.t_cg[0], (double)RES.t_cg[1], (double)RES.t_cg[2],
           spacing, 25.4 * (double)RES.sigma_target[0][6], rms2);
    if (!free_scale)
      CHECK(fabs((double)RES.camera.fx - 534.240) < 0.05 && fabs((double)RES.t_cg[2] - 93.11) < 0.02 && fabs(rms2 - 1.597) < 0.001,
            "fixed: fx %.3f t_z %.3f rms %.4f", (double)RES.camera.fx, (double)RES.t_cg[2], rms2);
    else
      CHECK(fabs(spacing - 24.82) < 0.01 && fabs((double)RES.t_cg[2] - 104.5) < 0.1 && fabs(rms2 - 0.733) < 0.001 &&
                RES.sigma_target[0][6] > 0,
            "free: spacing %.4f t_z %.3f rms %.4f", spacing, (double)RES.t_cg[2], rms2);
  }
}

/* The Gauss-Markov sigmas with a target on the other cells: eye-to-hand
 * with the paper's full lens (M2), eye-in-hand with OpenCV's (k1 k2 p1
 * p2): sigma / Monte-Carlo spread within 0.8-1.25, i.e. the estimate is
 * efficient against the bound the sigmas are. */
static void test_covariance_cells(void) {
  enum { RUNS = 100, K = 4 };
  for (int cell = 0; cell < 2; cell++) {
    double sum[K] = {0}, sum2[K] = {0}, sig[K] = {0};
    int n = 0;
    for (int s = 0; s < RUNS; s++) {
      sim_config c;
      sim_config_default(&c);
      c.motions = SIM_LARGE; c.points = 20; c.robot_t_mm = 0; c.robot_r_deg = 0;
      c.seed = 11000 + 1000 * (uint64_t)cell + (uint64_t)s;
      acal_options o;
      acal_options_default(&o);
      if (cell == 0) { c.mount = ACAL_MOUNT_EYE_TO_HAND; c.model = ACAL_MODEL_FULL; o.model = ACAL_MODEL_FULL; }
      else { c.lens = ACAL_LENS_OPENCV; c.opencv[4] = 0; o.model = ACAL_MODEL_CV_P; }
      gen_target(&c, 0, 20, 1);
      if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) continue;
      double e[K] = {RES.camera.fx - TRUTH.camera.fx, RES.camera.u0 - TRUTH.camera.u0, RES.t_cg[0] - TRUTH.t_cg[0],
                     RES.t_cg[2] - TRUTH.t_cg[2]};
      double g[K] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_t[0], RES.sigma_t[2]};
      for (int k = 0; k < K; k++) { sum[k] += e[k]; sum2[k] += e[k] * e[k]; sig[k] += g[k]; }
      n++;
    }
    CHECK(n == RUNS, "cell %d: %d of %d runs calibrated", cell, n, RUNS);
    static const char *name[K] = {"fx", "u0", "t_x", "t_z"};
    for (int k = 0; k < K; k++) {
      double mc = sqrt(sum2[k] / n - pow(sum[k] / n, 2)), gm = sig[k] / n;
      printf("    %s %-4s Monte-Carlo %.4g, Gauss-Markov %.4g (ratio %.2f)\n", cell ? "opencv lens, eye-in-hand" : "M2, eye-to-hand",
             name[k], mc, gm, gm / mc);
      CHECK(gm / mc > 0.8 && gm / mc < 1.25, "cell %d %s: GM %.4g vs MC %.4g", cell, name[k], gm, mc);
    }
  }
}

/* Robot pose noise dominating: the station-clustered and the robot-noise
 * sigmas with a target against the Monte-Carlo spread (the Gauss-Markov
 * ones are far too small there). */
static void test_covariance_robot(void) {
  enum { RUNS = ACAL_REAL_IS_FLOAT ? 60 : 100, K = 4, KINDS = 3 };
  double sum[K] = {0}, sum2[K] = {0}, sig[KINDS][K] = {{0}}, tsum = 0, tsum2 = 0, tsig = 0;
  int n = 0;
  for (int s = 0; s < RUNS; s++) {
    sim_config c;
    sim_config_default(&c);
    c.motions = SIM_LARGE; c.points = 20; c.noise_px = 0.1;
    c.robot_t_mm = 0.1; c.robot_r_deg = 0.05; c.robot_all_axes = 1;
    c.seed = 9000 + (uint64_t)s;
    gen_target(&c, 0, 20, 1);
    int ok = 1;
    for (int kind = KINDS - 1; kind >= 0 && ok; kind--) {
      acal_options o;
      acal_options_default(&o);
      o.model = ACAL_MODEL_RADIAL;
      o.station_robust_sigma = kind;
      ok = acal_calibrate(&P, &o, &WS, &RES) == ACAL_OK;
      double g[K] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_t[0], RES.sigma_t[2]};
      for (int k = 0; k < K; k++) sig[kind][k] += g[k];
      if (ok && kind == ACAL_SIGMA_STATION_CLUSTERED) { /* the target's own depth (its t_z in <c0>) */
        double e = RES.target[0].t[2] - TRUTH.target[0].t[2];
        tsum += e; tsum2 += e * e; tsig += RES.sigma_target[0][5];
      }
    }
    if (!ok) continue;
    double e[K] = {RES.camera.fx - TRUTH.camera.fx, RES.camera.u0 - TRUTH.camera.u0, RES.t_cg[0] - TRUTH.t_cg[0],
                   RES.t_cg[2] - TRUTH.t_cg[2]};
    for (int k = 0; k < K; k++) { sum[k] += e[k]; sum2[k] += e[k] * e[k]; }
    n++;
  }
  CHECK(n == RUNS, "%d of %d runs calibrated", n, RUNS);
  {
    double mc = sqrt(tsum2 / n - pow(tsum / n, 2)), r = tsig / n / mc;
    printf("    target t_z Monte-Carlo %.4g; station-clustered sigma / spread %.2f\n", mc, r);
    CHECK(r > 0.75 && r < 1.33, "target t_z: station-clustered sigma %.2f of the spread", r);
  }
  static const char *name[K] = {"fx", "u0", "t_x", "t_z"};
  for (int k = 0; k < K; k++) {
    double mc = sqrt(sum2[k] / n - pow(sum[k] / n, 2));
    printf("    %-4s Monte-Carlo %.4g; sigma / spread: Gauss-Markov %.2f, station-clustered %.2f, robot-noise %.2f\n", name[k], mc,
           sig[0][k] / n / mc, sig[1][k] / n / mc, sig[2][k] / n / mc);
    CHECK(sig[0][k] / n / mc < 0.7, "%s: Gauss-Markov %.2f of the spread: the robot noise should dominate", name[k], sig[0][k] / n / mc);
    /* the robot-noise components err on the safe side (docs/algorithm.md:
     * 1.00-1.16 of the spread at this noise without a target); 60 float
     * runs estimate the spread to about 9% */
    for (int kind = 1; kind < KINDS; kind++)
      CHECK(sig[kind][k] / n / mc > 0.75 && sig[kind][k] / n / mc < (kind == ACAL_SIGMA_ROBOT_NOISE ? 1.45 : 1.33),
            "%s: kind %d sigma %.2f of the spread", name[k], kind, sig[kind][k] / n / mc);
  }
}

/* The decoupled estimate on rwhe-kuka1's board, OpenCV's lens (all five
 * coefficients): calibrating the even and the odd stations apart, the
 * hand-eye transforms agree as OpenCV's two steps' do (calibrateCamera,
 * calibrateHandEye PARK on the same halves: 1.23 mm, 0.070 deg); the joint
 * estimate's differ by 13 mm, 0.35 deg.  Achieved: 1.23 mm, 0.070 deg. */
static void test_real_kuka_decoupled_halves(void) {
  static acal_problem H[2];
  acal_result R[2];
  for (int h = 0; h < 2; h++) {
    if (check_load_real("rwhe-kuka1/session.acal", &P)) return;
    acal_problem *q = &H[h];
    CHECK(acal_problem_init(q, ACAL_ABI) == ACAL_OK && acal_problem_set_image(q, P.width, P.height) == ACAL_OK, "init");
    for (int j = h; j < P.num_stations; j += 2) {
      acal_real Rb[9], tb[3];
      acal_problem_pose(&P, j, Rb, tb);
      CHECK(acal_problem_add_pose_matrix(q, j / 2, Rb, tb) == ACAL_OK, "pose");
    }
    for (int k = 0; k < P.num_obs; k++)
      if (P.obs[k].station % 2 == h) acal_problem_add_obs(q, P.obs[k].station / 2, P.obs[k].point, P.obs[k].u, P.obs[k].v);
    add_grid(q, "chessboard", 17, 28, 20, 0);
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_CV_K3;
    o.decoupled = 1;
    acal_status st = acal_calibrate(q, &o, &WS, &R[h]);
    CHECK(st == ACAL_OK, "half %d: %s", h, acal_strerror(st));
    if (st) return;
  }
  acal_real D[9], d[3];
  acal_mat3_tmul(R[0].R_cg, R[1].R_cg, D);
  acal_vec3_sub(R[0].t_cg, R[1].t_cg, d);
  double dt = acal_vec3_norm(d), dr = acal_rot_angle(D) * ACAL_RAD2DEG;
  printf("    kuka halves, decoupled: |dt| %.3f mm, %.4f deg; fx %.2f / %.2f\n", dt, dr, (double)R[0].camera.fx,
         (double)R[1].camera.fx);
  CHECK(dt < 1.25 * 1.23 && dr < 1.25 * 0.070, "halves differ by %.3f mm, %.4f deg", dt, dr);
}

/* The decoupled estimate with OpenCV's lens is OpenCV's two steps: on
 * ic-10x10 calibrateCamera's fx 542.4 px (its README), on ic-charuco
 * (eye-to-hand) fx 1359.7 and PARK's camera -> base (-18.4, 1263.7, 290.0)
 * mm.  Achieved 542.396, and 1359.66 with (-18.36, 1263.74, 289.97). */
static void test_real_decoupled_opencv(void) {
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_CV_K3;
  o.decoupled = 1;
  if (check_load_real("ic-10x10/session.acal", &P)) return;
  add_grid(&P, "circles", 10, 10, 25.4, 1);
  acal_status st = acal_calibrate(&P, &o, &WS, &RES);
  CHECK(st == ACAL_OK && fabs((double)RES.camera.fx - 542.4) < 0.05, "ic-10x10: %s, fx %.3f", acal_strerror(st),
        (double)RES.camera.fx);
  if (check_load_real("ic-charuco/session.acal", &P)) return;
  CHECK(acal_problem_add_target(&P, 0, "charuco", 7) == ACAL_OK, "target");
  for (int i = 0; i < 24; i++) {
    acal_real x[3] = {(acal_real)((i % 4 + 1) * 36.195), (acal_real)((i / 4 + 1) * 36.195), 0};
    acal_problem_add_target_point(&P, 0, i, x);
  }
  CHECK(acal_problem_finish(&P) == ACAL_OK, "finish");
  st = acal_calibrate(&P, &o, &WS, &RES);
  CHECK(st == ACAL_OK && fabs((double)RES.camera.fx - 1359.7) < 0.1 && fabs((double)RES.t_cg[0] + 18.4) < 0.1 &&
            fabs((double)RES.t_cg[1] - 1263.7) < 0.1 && fabs((double)RES.t_cg[2] - 290.0) < 0.1,
        "ic-charuco: %s, fx %.3f, camera -> base (%.2f %.2f %.2f)", acal_strerror(st), (double)RES.camera.fx,
        (double)RES.t_cg[0], (double)RES.t_cg[1], (double)RES.t_cg[2]);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"session_lines", test_session_lines},
    {"exact", test_exact},
    {"degenerate", test_degenerate},
    {"covariance_honest", test_covariance_honest},
    {"covariance_robot", test_covariance_robot},
    {"covariance_cells", test_covariance_cells},
    {"real_kuka_board", test_real_kuka_board},
    {"real_ic_grid_scale", test_real_ic_grid_scale},
    {"real_kuka_decoupled_halves", test_real_kuka_decoupled_halves},
    {"real_decoupled_opencv", test_real_decoupled_opencv},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "target-float" : "target-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
