/* SPDX-License-Identifier: Apache-2.0 */
/* Closed-form start, refinement and covariances on simulated and real data. */
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "common.h"
#include "sim.h"

#define R2D ACAL_RAD2DEG

static acal_problem P, Q;
static acal_workspace WS;
static acal_result RES, TRUTH;

static void gen(sim_config *c) {
  char err[200];
  int rc = sim_generate(c, &P, &TRUTH, err, sizeof err);
  CHECK(rc == 0, "sim: %s", err);
}

static double rot_err_deg(const acal_real A[9], const acal_real B[9]) {
  acal_real D[9];
  acal_mat3_tmul(A, B, D);
  return acal_rot_angle(D) * R2D;
}

/* Largest relative error over all parameters (angles in rad relative to 1,
 * t_cg and points relative to their norms). */
static double max_rel_err(const acal_result *r, const acal_result *t) {
  double e = 0, x;
  const acal_real *a = &r->camera.u0, *b = &t->camera.u0;
  for (int k = 0; k < 4; k++) { x = fabs((double)a[k] - (double)b[k]) / fabs((double)b[k]); if (x > e) e = x; }
  x = rot_err_deg(r->R_cg, t->R_cg) / R2D; if (x > e) e = x;
  double tn = acal_vec3_norm(t->t_cg);
  for (int k = 0; k < 3; k++) { x = fabs((double)r->t_cg[k] - (double)t->t_cg[k]) / tn; if (x > e) e = x; }
  for (int i = 0; i < t->num_points; i++) {
    double n = acal_vec3_norm(t->X[i]);
    for (int k = 0; k < 3; k++) { x = fabs((double)r->X[i][k] - (double)t->X[i][k]) / n; if (x > e) e = x; }
  }
  return e;
}

static void test_noise_free_exact(void) {
  static const int npts[2] = {2, 20};
  for (int a = 0; a < 2; a++) {
    sim_config c;
    sim_config_default(&c);
    c.noise_px = 0; c.robot_t_mm = 0; c.robot_r_deg = 0; c.points = npts[a];
    gen(&c);
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_NONE;
    acal_status st = acal_initial_estimate(&P, &o, &WS, &RES);
    CHECK(st == ACAL_OK, "start: %s", acal_strerror(st));
    double es = max_rel_err(&RES, &TRUTH);
    /* achieved (start and refined, N = 2 and 20): 7.1e-15 double, 2.0e-6 float */
    CHECK(es <= TOL(2e-13, 5e-5), "N=%d closed-form start relative error %.3g", npts[a], es);
    st = acal_refine(&P, &o, &WS, &RES);
    CHECK(st == ACAL_OK, "refine: %s", acal_strerror(st));
    double er = max_rel_err(&RES, &TRUTH);
    CHECK(er <= TOL(2e-13, 5e-5), "N=%d refined relative error %.3g (stop: %s after %d)", npts[a], er,
          acal_stop_name(RES.summary.stop), RES.summary.iterations);
    printf("    N=%d noise-free: start %.2e, refined %.2e relative, %d iterations (%s)\n", npts[a], es, er,
           RES.summary.iterations, acal_stop_name(RES.summary.stop));
  }
  /* with lens distortion the start (which ignores it) is approximate and the
   * refinement must recover everything, distortion included */
  sim_config c;
  sim_config_default(&c);
  c.noise_px = 0; c.robot_t_mm = 0; c.robot_r_deg = 0; c.points = 20; c.model = ACAL_MODEL_FULL;
  c.motions = SIM_LARGE;
  gen(&c);
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_calibrate(&P, &o, &WS, &RES);
  CHECK(st == ACAL_OK, "M2: %s", acal_strerror(st));
  double er = max_rel_err(&RES, &TRUTH);
  const acal_real *d = &RES.camera.k1, *dt = &TRUTH.camera.k1;
  for (int k = 0; k < 3; k++) {
    double x = fabs((double)d[k] - (double)dt[k]) / fabs((double)dt[k]);
    if (x > er) er = x;
  }
  /* achieved: 2.5e-12 double, 7.2e-5 float */
  CHECK(er <= TOL(1e-10, 2e-3), "M2 noise-free refined relative error %.3g", er);
  printf("    N=20 M2 noise-free: refined %.2e relative (distortion included), %d iterations (%s)\n", er,
         RES.summary.iterations, acal_stop_name(RES.summary.stop));
}

/* M0, M1 and M2 data at 0.5 px, 2 and 20 points, 200 seeds each. */
static void test_convergence_rate(void) {
  int seeds = 200;
  for (int set = SIM_INITIAL; set <= SIM_LARGE; set++)
  for (int model = 0; model < 3; model++)
    for (int a = 0; a < 2; a++) {
      int ok = 0, worst = 0, hist[4] = {0};
      for (int s = 0; s < seeds; s++) {
        sim_config c;
        sim_config_default(&c);
        c.model = (acal_model)model;
        c.points = a ? 20 : 2;
        c.motions = (sim_motions)set;
        c.seed = 1000 + (uint64_t)s;
        gen(&c);
        acal_options o;
        acal_options_default(&o);
        o.model = (acal_model)model;
        o.max_iterations = 10;
        acal_status st = acal_calibrate(&P, &o, &WS, &RES);
        int it = RES.summary.iterations;
        if (st == ACAL_OK && RES.summary.stop != ACAL_STOP_MAX_ITERATIONS && RES.summary.stop != ACAL_STOP_NO_PROGRESS) ok++;
        if (it > worst) worst = it;
        hist[it <= 3 ? 0 : it <= 5 ? 1 : it <= 10 ? 2 : 3]++;
      }
      CHECK(ok >= seeds * 99 / 100, "%s M%d N=%d: %d of %d converged within 10 iterations", set == SIM_LARGE ? "large" : "initial", model, a ? 20 : 2, ok, seeds);
      printf("    %-7s M%d N=%2d: %d/%d converged within 10 (<=3: %d, 4-5: %d, 6-10: %d), worst %d\n", set == SIM_LARGE ? "large" : "initial", model,
             a ? 20 : 2, ok, seeds, hist[0], hist[1], hist[2], worst);
    }
}

/* Copy stations of P that keep() accepts into Q (poses and observations). */
static void subset(int (*keep)(int j, const acal_station *s), int extra_point) {
  acal_problem_init(&Q, ACAL_ABI);
  acal_problem_set_image(&Q, P.width, P.height);
  for (int j = 0; j < P.num_stations; j++)
    if (P.stations[j].has_pose && keep(j, &P.stations[j])) {
      acal_real R[9], t[3];
      acal_problem_pose(&P, j, R, t);
      acal_problem_add_pose_matrix(&Q, j, R, t);
    }
  for (int k = 0; k < P.num_obs; k++) {
    const acal_obs *o = &P.obs[k];
    if (Q.stations[o->station].has_pose) acal_problem_add_obs(&Q, o->station, o->point, o->u, o->v);
  }
  (void)extra_point;
  CHECK(acal_problem_finish(&Q) == ACAL_OK, "subset finish");
}

static int is_translation(const acal_station *s) { return acal_rot_angle(s->R_g0j) < 1e-6; }
/* gripper-frame translation direction: t_g0j = -d in the station-0 gripper frame */
static int keep_few_translations(int j, const acal_station *s) { return !is_translation(s) || j <= 2; }
static int keep_coplanar(int j, const acal_station *s) { (void)j; return !is_translation(s) || fabs((double)s->t_g0j[2]) < 1e-6; }
static int keep_translations_only(int j, const acal_station *s) { (void)j; return is_translation(s); }
static int keep_z_rotations(int j, const acal_station *s) {
  (void)j;
  if (is_translation(s)) return 1;
  acal_real w[3];
  acal_rot_to_axis_angle(s->R_g0j, w);
  return fabs((double)w[0]) < 1e-9 && fabs((double)w[1]) < 1e-9 && fabs((double)s->t_g0j[0]) < 1e-6 && fabs((double)s->t_g0j[1]) < 1e-6;
}
static int keep_all(int j, const acal_station *s) { (void)j; (void)s; return 1; }

static acal_status calibrate_q(void) {
  acal_options o;
  acal_options_default(&o);
  return acal_calibrate(&Q, &o, &WS, &RES);
}

static void expect_status(acal_status got, acal_status want, const char *what) {
  CHECK(got == want, "%s: got '%s', want '%s'", what, acal_strerror(got), acal_strerror(want));
}

static void test_lemma1_violations(void) {
  sim_config c;
  sim_config_default(&c);
  c.motions = SIM_INITIAL;
  c.points = 4;
  gen(&c);
  subset(keep_all, 0);
  expect_status(calibrate_q(), ACAL_OK, "complete set");
  subset(keep_few_translations, 0);
  expect_status(calibrate_q(), ACAL_ERR_FEW_TRANSLATIONS, "two translations");
  subset(keep_coplanar, 0);
  expect_status(calibrate_q(), ACAL_ERR_TRANSLATIONS_COPLANAR, "translations in the gripper x-y plane");
  subset(keep_translations_only, 0);
  expect_status(calibrate_q(), ACAL_ERR_NO_COMPOUND_MOTION, "no compound motion");
  subset(keep_z_rotations, 0);
  expect_status(calibrate_q(), ACAL_ERR_ROTATION_AXES, "all rotations about gripper z");

  /* a point seen once */
  subset(keep_all, 0);
  acal_problem_add_obs(&Q, 3, 4, 100, 100);
  acal_problem_finish(&Q);
  expect_status(calibrate_q(), ACAL_ERR_POINT_SEEN_RARELY, "point seen once");

  /* a point that the data put behind the camera: its images through the
   * pinhole from Z < 0, at compound stations only */
  subset(keep_all, 0);
  acal_real Xb[3] = {20, 10, -150};
  int added = 0;
  for (int j = 0; j < Q.num_stations; j++) {
    const acal_station *s = &Q.stations[j];
    if (!s->has_pose || is_translation(s)) continue;
    acal_station_frame f;
    acal_station_frame_make(TRUTH.R_cg, TRUTH.t_cg, s->R_g0j, s->t_g0j, &f);
    acal_real Y[3];
    acal_mat3_vec(f.W, Xb, Y);
    for (int k = 0; k < 3; k++) Y[k] += f.b[k];
    acal_real u = TRUTH.camera.u0 + TRUTH.camera.fx * Y[0] / Y[2], v = TRUTH.camera.v0 + TRUTH.camera.fy * Y[1] / Y[2];
    if (acal_problem_add_obs(&Q, j, 4, u, v) == ACAL_OK) added++;
  }
  CHECK(added >= 4, "behind-point observations %d", added);
  acal_problem_finish(&Q);
  expect_status(calibrate_q(), ACAL_ERR_POINT_BEHIND, "point behind the camera");

  /* the wrong pose convention (inverted poses) must not give an answer */
  acal_problem_init(&Q, ACAL_ABI);
  acal_problem_set_image(&Q, P.width, P.height);
  for (int j = 0; j < P.num_stations; j++) {
    acal_real Ri[9], ti[3], Rb[9], tb[3];
    acal_problem_pose(&P, j, Rb, tb);
    for (int a = 0; a < 3; a++) for (int b = 0; b < 3; b++) Ri[3 * a + b] = Rb[3 * b + a];
    acal_mat3_vec(Ri, tb, ti);
    for (int k = 0; k < 3; k++) ti[k] = -ti[k];
    acal_problem_add_pose_matrix(&Q, j, Ri, ti);
  }
  for (int k = 0; k < P.num_obs; k++) acal_problem_add_obs(&Q, P.obs[k].station, P.obs[k].point, P.obs[k].u, P.obs[k].v);
  acal_problem_finish(&Q);
  /* the start's perspective matrix comes out a reflection (lib/start.c) */
  expect_status(calibrate_q(), ACAL_ERR_MIRRORED, "inverted pose convention");

  /* unfinished problem, bad options */
  acal_problem_init(&Q, ACAL_ABI);
  expect_status(calibrate_q(), ACAL_ERR_ARGUMENT, "unfinished problem");
}

/* Gauss-Markov sigma against the Monte-Carlo spread: the uncertainties must
 * be honest, not just small. */
static void test_covariance_honest(void) {
  enum { RUNS = ACAL_REAL_IS_FLOAT ? 100 : 200 };
  double sum[6] = {0}, sum2[6] = {0}, sig[6] = {0};
  int n = 0;
  for (int s = 0; s < RUNS; s++) {
    sim_config c;
    sim_config_default(&c);
    c.motions = SIM_LARGE;
    c.robot_t_mm = 0; c.robot_r_deg = 0; /* the theorem's assumption: image noise only */
    c.seed = 5000 + (uint64_t)s;
    gen(&c);
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_NONE;
    if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) continue;
    double e[6] = {RES.camera.fx - TRUTH.camera.fx, RES.camera.u0 - TRUTH.camera.u0, RES.camera.v0 - TRUTH.camera.v0,
                   RES.t_cg[0] - TRUTH.t_cg[0], RES.t_cg[2] - TRUTH.t_cg[2], RES.X[0][2] - TRUTH.X[0][2]};
    double g[6] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_camera[ACAL_P_V0],
                   RES.sigma_t[0], RES.sigma_t[2], RES.sigma_X[0][2]};
    for (int k = 0; k < 6; k++) { sum[k] += e[k]; sum2[k] += e[k] * e[k]; sig[k] += g[k]; }
    n++;
  }
  CHECK(n == RUNS, "%d of %d runs calibrated", n, RUNS);
  static const char *name[6] = {"fx", "u0", "v0", "t_x", "t_z", "Z_0"};
  for (int k = 0; k < 6; k++) {
    double mc = sqrt(sum2[k] / n - (sum[k] / n) * (sum[k] / n)), gm = sig[k] / n;
    printf("    %-4s Monte-Carlo sigma %.4g, Gauss-Markov sigma %.4g (ratio %.2f), mean error %+.3g\n", name[k], mc, gm, gm / mc, sum[k] / n);
    CHECK(gm / mc > 0.8 && gm / mc < 1.25, "%s: GM %.4g vs MC %.4g", name[k], gm, mc);
  }
}

/* The compensated residual of eqs. (9)-(10) carries each pixel's noise scaled
 * by d compensate / d(u, v), which k1 changes: least squares can lower the
 * cost by choosing k1 to shrink the noise, a bias of order sigma^2 that shows
 * where k1 and the depth are weakly determined (every station rotated,
 * docs/algorithm.md).  The measured-pixel residual (the default) is the
 * maximum-likelihood one.  Refinements from the truth (the bias is the
 * estimator's, not the start's) at 1 px without robot noise; the t statistic
 * of the mean error over the seeds.  Over seeds 1-100 (acal-mc --start
 * --motions rotated --noise 1, no robot noise) the compensated
 * residual's k1 mean error is -0.9 of its rms (t_z -0.9), the image one's 0.06
 * (t_z 0.04). */
static void test_residual_bias(void) {
  enum { RUNS = 10 };
  double tk1[2] = {0, 0}, ttz[2] = {0, 0};
  static const char *name[2] = {"image", "compensated"};
  for (int space = 0; space < 2; space++) {
    double s[2] = {0, 0}, s2[2] = {0, 0};
    int n = 0;
    for (int r = 0; r < RUNS; r++) {
      sim_config c;
      sim_config_default(&c);
      c.motions = SIM_ROTATED; c.points = 20; c.model = ACAL_MODEL_RADIAL; c.noise_px = 1;
      c.robot_t_mm = 0; c.robot_r_deg = 0;
      c.seed = 1 + (uint64_t)r;
      gen(&c);
      acal_options o;
      acal_options_default(&o);
      o.model = ACAL_MODEL_RADIAL;
      o.residual = space == 0 ? ACAL_RESIDUAL_IMAGE : ACAL_RESIDUAL_COMPENSATED;
      RES = TRUTH;
      acal_status st = acal_refine(&P, &o, &WS, &RES);
      CHECK(st == ACAL_OK, "%s residual, seed %d: %s", name[space], r + 1, acal_strerror(st));
      if (st) continue;
      CHECK(RES.camera.residual == (int)o.residual, "refine keeps the option's residual");
      double e[2] = {(RES.camera.k1 - TRUTH.camera.k1) * 1e8, RES.t_cg[2] - TRUTH.t_cg[2]};
      for (int k = 0; k < 2; k++) { s[k] += e[k]; s2[k] += e[k] * e[k]; }
      n++;
    }
    if (n < 3) return;
    double t[2];
    for (int k = 0; k < 2; k++) {
      double m = s[k] / n, sd = sqrt((s2[k] - n * m * m) / (n - 1));
      t[k] = m / (sd / sqrt((double)n));
    }
    tk1[space] = t[0]; ttz[space] = t[1];
    printf("    %s residual: mean error k1 %+.3g px^-2 (t %.2f), t_z %+.3g mm (t %.2f), %d seeds\n", name[space], s[0] / n * 1e-8, t[0],
           s[1] / n, t[1], n);
  }
  /* no bias: |t| below 3 (two-sided 1.5% for 9 degrees of freedom) */
  CHECK(fabs(tk1[0]) < 3 && fabs(ttz[0]) < 3, "image residual: k1 t %.2f, t_z t %.2f", tk1[0], ttz[0]);
  /* the check fails on the compensated residual: k1 and t_z low */
  CHECK(tk1[1] < -3 && ttz[1] < -3, "compensated residual unbiased? k1 t %.2f, t_z t %.2f", tk1[1], ttz[1]);
}

/* With the robot's pose noise (shared by every point at a station) and many
 * points, the Gauss-Markov sigmas are too small; the station-clustered ones
 * match the Monte-Carlo spread. */
static void test_covariance_station_robust(void) {
  enum { RUNS = ACAL_REAL_IS_FLOAT ? 60 : 120, NP = 20 };
  double sum[4] = {0}, sum2[4] = {0}, gm[4] = {0}, rb[4] = {0};
  static double xs[3 * NP], xs2[3 * NP], xrb[3 * NP]; /* the points' coordinates */
  memset(xs, 0, sizeof xs); memset(xs2, 0, sizeof xs2); memset(xrb, 0, sizeof xrb);
  int n = 0;
  for (int s = 0; s < RUNS; s++) {
    sim_config c;
    sim_config_default(&c);
    c.motions = SIM_LARGE;
    c.points = NP;
    c.seed = 9000 + (uint64_t)s;
    gen(&c);
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_NONE;
    if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) continue;
    double g[4] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_t[0], RES.sigma_rpy[1]};
    CHECK(acal_covariance_station_robust(&P, &WS, &RES) == ACAL_OK, "station robust");
    double r[4] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_t[0], RES.sigma_rpy[1]};
    double e[4] = {RES.camera.fx - TRUTH.camera.fx, RES.camera.u0 - TRUTH.camera.u0, RES.t_cg[0] - TRUTH.t_cg[0], RES.rpy[1] - TRUTH.rpy[1]};
    for (int k = 0; k < 4; k++) { sum[k] += e[k]; sum2[k] += e[k] * e[k]; gm[k] += g[k]; rb[k] += r[k]; }
    for (int k = 0; k < 3 * NP; k++) {
      double x = RES.X[k / 3][k % 3] - TRUTH.X[k / 3][k % 3];
      xs[k] += x; xs2[k] += x * x; xrb[k] += RES.sigma_X[k / 3][k % 3];
    }
    n++;
  }
  CHECK(n == RUNS, "%d of %d calibrated", n, RUNS);
  static const char *name[4] = {"fx", "u0", "t_x", "beta"};
  for (int k = 0; k < 4; k++) {
    double mc = sqrt(sum2[k] / n - (sum[k] / n) * (sum[k] / n));
    printf("    20 points, robot noise: %-4s MC sigma %.4g; Gauss-Markov / MC %.2f; station-clustered / MC %.2f\n", name[k], mc,
           gm[k] / n / mc, rb[k] / n / mc);
    CHECK(rb[k] / n / mc > 0.8 && rb[k] / n / mc < 1.25, "%s: station-clustered %.2f of MC", name[k], rb[k] / n / mc);
  }
  /* the points, most of them out of view at some stations: those stations'
   * global errors move them too */
  double lo = 1e9, hi = 0, mean = 0;
  for (int k = 0; k < 3 * NP; k++) {
    double ratio = xrb[k] / n / sqrt(xs2[k] / n - (xs[k] / n) * (xs[k] / n));
    lo = fmin(lo, ratio); hi = fmax(hi, ratio); mean += ratio / (3 * NP);
  }
  printf("    20 points, robot noise: point coordinates, station-clustered / MC sigma %.3f on average (%.2f .. %.2f)\n", mean, lo, hi);
  CHECK(mean > 0.95 && mean < 1.05 && lo > 0.7 && hi < 1.4, "points: station-clustered / MC %.3f (%.2f .. %.2f)", mean, lo, hi);
}

/* The static-camera cell of seed `seed` (12 points, 49 stations) calibrated
 * with the radial model and the sigmas of `sigma_kind`, into RES; u0, beta
 * and gamma are the globals its sigma tests look at. */
static const int STATIC_PAR[3] = {ACAL_P_U0, ACAL_P_W2, ACAL_P_W3};
static const char *STATIC_NAME[3] = {"u0", "beta", "gamma"};
static acal_status calibrate_static_cell(int seed, int sigma_kind) {
  sim_config c;
  sim_config_static_camera(&c);
  c.seed = (uint64_t)seed;
  gen(&c);
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_RADIAL;
  o.station_robust_sigma = sigma_kind;
  return acal_calibrate(&P, &o, &WS, &RES);
}

/* The static-camera cell (12 points, M1 lens, 0.3 px, robot noise) has 49
 * stations against 47 unknowns: each station's residuals are pulled towards
 * its own observations (high leverage), and the plain clustered sandwich gave
 * u0, beta and gamma sigmas 0.6 of their rms errors (rms error / mean sigma
 * 1.58-1.66 over these runs).  With the leverage correction the ratio is
 * within [0.8, 1.25].  (The z-score rms is larger, about 1.3 times the ratio:
 * the clustered sigma itself varies from run to run, by 0.4 of its mean.) */
static void test_covariance_station_robust_few_stations(void) {
  enum { RUNS = 200 };
  const int *par = STATIC_PAR;
  const char *const *name = STATIC_NAME;
  double z2[3] = {0}, e2[3] = {0}, sg[3] = {0};
  int n = 0;
  for (int s = 0; s < RUNS; s++) {
    if (calibrate_static_cell(1 + s, ACAL_SIGMA_STATION_CLUSTERED) != ACAL_OK) continue;
    for (int k = 0; k < 3; k++) {
      double e = (double)acal_param_value(&RES, par[k]) - (double)acal_param_value(&TRUTH, par[k]);
      double sigma = (double)acal_param_sigma(&RES, par[k]);
      z2[k] += e * e / (sigma * sigma); e2[k] += e * e; sg[k] += sigma;
    }
    n++;
  }
  CHECK(n == RUNS, "%d of %d calibrated", n, RUNS);
  for (int k = 0; k < 3; k++) {
    double ratio = sqrt(e2[k] / n) / (sg[k] / n);
    printf("    static-camera cell, 12 points, 49 stations, %d runs: %-5s rms error / mean station-clustered sigma %.2f "
           "(z-score rms %.2f)\n", n, name[k], ratio, sqrt(z2[k] / n));
    CHECK(ratio >= 0.8 && ratio <= 1.25, "%s: rms error / mean station-clustered sigma %.2f", name[k], ratio);
  }
}

/* The robot-noise covariance on the same cell (acal-sim's robot noise along
 * / about Y_g): over 40 runs the z-score rms (rms of error / that run's
 * sigma) of u0, beta and gamma is within [0.8, 1.25], where the Gauss-Markov
 * one is 1.30-1.34 and the station-clustered one 1.37-1.43 over 200 runs
 * (docs/planning.md). */
static void test_covariance_robot_noise_z_scores(void) {
  enum { RUNS = 40 };
  const int *par = STATIC_PAR;
  const char *const *name = STATIC_NAME;
  double z2[2][3] = {{0}};
  int n = 0;
  for (int s = 0; s < RUNS; s++) {
    if (calibrate_static_cell(1 + s, ACAL_SIGMA_GAUSS_MARKOV) != ACAL_OK) continue;
    for (int pass = 0; pass < 2; pass++) {
      if (pass && acal_covariance_robot_noise(&P, &WS, &RES) != ACAL_OK) break;
      for (int k = 0; k < 3; k++) {
        double e = (double)acal_param_value(&RES, par[k]) - (double)acal_param_value(&TRUTH, par[k]);
        double sigma = (double)acal_param_sigma(&RES, par[k]);
        z2[pass][k] += e * e / (sigma * sigma);
      }
      n += pass;
    }
  }
  CHECK(n == RUNS, "%d of %d calibrated with robot-noise sigmas", n, RUNS);
  for (int k = 0; k < 3; k++) {
    double z = sqrt(z2[1][k] / n);
    printf("    static-camera cell, %d runs: %-5s z-score rms %.2f with the robot-noise sigma (Gauss-Markov %.2f)\n", n, name[k], z,
           sqrt(z2[0][k] / n));
    CHECK(z >= 0.8 && z <= 1.25, "%s: z-score rms %.2f with the robot-noise sigma", name[k], z);
  }
}

/* With the robot noise on every axis of the flange (the model's isotropic
 * noise; acal-sim --robot-noise-axes all), 0.1 mm and 0.05 deg, the
 * estimated components over 20 runs: the means within 10% (image), 25%
 * (flange translation and rotation) of the simulated sigmas. */
static void test_covariance_robot_noise_recovers(void) {
  enum { RUNS = 20 };
  double sum[3] = {0}, sum2[3] = {0};
  int n = 0;
  sim_config c;
  for (int s = 0; s < RUNS; s++) {
    sim_config_static_camera(&c);
    c.robot_all_axes = 1;
    c.robot_t_mm = 0.1;
    c.robot_r_deg = 0.05;
    c.seed = 100 + (uint64_t)s;
    gen(&c);
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_RADIAL;
    o.station_robust_sigma = ACAL_SIGMA_ROBOT_NOISE;
    if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) continue;
    const double x[3] = {(double)RES.summary.robot_sigma_px, (double)RES.summary.robot_sigma_mm, (double)RES.summary.robot_sigma_deg};
    for (int k = 0; k < 3; k++) { sum[k] += x[k]; sum2[k] += x[k] * x[k]; }
    n++;
  }
  CHECK(n == RUNS, "%d of %d calibrated", n, RUNS);
  const double truth[3] = {c.noise_px, c.robot_t_mm, c.robot_r_deg}, tol[3] = {0.1, 0.25, 0.25};
  static const char *what[3] = {"image px", "flange mm", "flange deg"};
  for (int k = 0; k < 3; k++) {
    double mean = sum[k] / n, sd = sqrt(fmax(0, sum2[k] / n - mean * mean));
    printf("    robot noise on every axis, %d runs: %-10s estimated %.4f (run-to-run sd %.4f), simulated %.4f\n", n, what[k], mean,
           sd, truth[k]);
    CHECK(fabs(mean / truth[k] - 1) <= tol[k], "%s: estimated %.4f, simulated %.4f", what[k], mean, truth[k]);
  }
}

/* The variance components where the flange's noise dominates the image's
 * and where the image's does (acal-mc --runs 100 --points 10
 * --robot-noise-axes all --robot-sigma, the same seeds): each within 10% of
 * the truth, but the image noise under rotation noise, which the fit's
 * bending of camera and points inflates (docs/algorithm.md, "robot noise
 * dominates": 1.45 here; the moment fit before gave 5.3 and split a
 * translation noise 0.49 of the truth). */
static void test_covariance_robot_noise_dominated_bias(void) {
  enum { RUNS = 100 };
  static const struct { double px, t_mm, r_deg; int k; double lo, hi; const char *what; } cases[] = {
    {0.1, 0.2, 0, 1, 0.9, 1.1, "flange translation 0.2 mm (0.1 px): flange mm"},
    {0.1, 0.2, 0, 0, 0.9, 1.1, "flange translation 0.2 mm (0.1 px): image px"},
    {0.1, 0, 0.2, 2, 0.9, 1.1, "flange rotation 0.2 deg (0.1 px): flange deg"},
    {0.1, 0, 0.2, 0, 1.2, 1.7, "flange rotation 0.2 deg (0.1 px): image px"},
    {0.5, 0.05, 0.03, 0, 0.95, 1.05, "image 0.5 px (flange 0.05 mm, 0.03 deg): image px"},
  };
  for (int q = 0; q < (int)(sizeof cases / sizeof cases[0]); q++) {
    double sum[3] = {0};
    int n = 0;
    sim_config c;
    for (int s = 0; s < RUNS; s++) {
      sim_config_default(&c);
      c.points = 10;
      c.noise_px = cases[q].px;
      c.robot_all_axes = 1;
      c.robot_t_mm = cases[q].t_mm;
      c.robot_r_deg = cases[q].r_deg;
      c.seed = 1 + (uint64_t)s; /* acal-mc --runs 100 --seed 1 */
      gen(&c);
      acal_options o;
      acal_options_default(&o);
      o.model = ACAL_MODEL_NONE;
      o.station_robust_sigma = ACAL_SIGMA_ROBOT_NOISE;
      if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) continue;
      sum[0] += (double)RES.summary.robot_sigma_px;
      sum[1] += (double)RES.summary.robot_sigma_mm;
      sum[2] += (double)RES.summary.robot_sigma_deg;
      n++;
    }
    CHECK(n == RUNS, "%d of %d calibrated", n, RUNS);
    const double truth[3] = {c.noise_px, c.robot_t_mm, c.robot_r_deg};
    const double ratio = sum[cases[q].k] / n / truth[cases[q].k];
    printf("    %d runs, %s estimated %.3f of the truth (band %.2f-%.2f); means %.4f px, %.4f mm, %.4f deg\n", n,
           cases[q].what, ratio, cases[q].lo, cases[q].hi, sum[0] / n, sum[1] / n, sum[2] / n);
    CHECK(ratio >= cases[q].lo && ratio <= cases[q].hi, "%s: %.3f of the truth, outside %.2f-%.2f", cases[q].what,
          ratio, cases[q].lo, cases[q].hi);
  }
}

/* A point seen at only two stations is determined by either of them alone:
 * leaving one out makes its block singular, so those two stations keep their
 * plain residuals (counted), and every sigma stays finite and positive. */
static acal_problem Q2;

static void test_covariance_station_robust_point_at_two_stations(void) {
  sim_config c;
  sim_config_default(&c);
  c.motions = SIM_LARGE;
  c.points = 10;
  c.seed = 3;
  gen(&c);
  acal_status st = acal_problem_init(&Q2, ACAL_ABI);
  if (!st) st = acal_problem_set_image(&Q2, P.width, P.height);
  for (int j = 0; !st && j < P.num_stations; j++) {
    acal_real R[9], t[3];
    st = acal_problem_pose(&P, j, R, t);
    if (!st) st = acal_problem_add_pose_matrix(&Q2, j, R, t);
  }
  int seen0 = 0;
  for (int k = 0; !st && k < P.num_obs; k++) {
    const acal_obs *o = &P.obs[k];
    if (o->point == 0 && seen0++ >= 2) continue; /* point 0: its first two stations only */
    st = acal_problem_add_obs(&Q2, o->station, o->point, o->u, o->v);
  }
  if (!st) st = acal_problem_finish(&Q2);
  CHECK(st == ACAL_OK && seen0 > 2, "problem: %s, point 0 at %d stations", acal_strerror(st), seen0);
  acal_options o;
  acal_options_default(&o);
  o.station_robust_sigma = 1;
  st = acal_calibrate(&Q2, &o, &WS, &RES);
  CHECK(st == ACAL_OK, "calibrate: %s", acal_strerror(st));
  CHECK(WS.num_uncorrected == 2, "%d stations uncorrected, expected point 0's two", (int)WS.num_uncorrected);
  int bad = 0;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    double sg = (double)acal_param_sigma(&RES, k);
    bad += !(isfinite(sg) && sg >= 0);
  }
  for (int i = 0; i < RES.num_points; i++)
    for (int k = 0; k < 3; k++) bad += !(RES.sigma_X[i][k] > 0 && RES.sigma_X[i][k] < 1e3);
  CHECK(bad == 0, "%d sigmas not finite and positive", bad);
  printf("    point 0 at 2 of %d stations: %d stations uncorrected, sigma X_0 %.3g %.3g %.3g mm, CR3 fallback %d\n",
         (int)WS.num_clusters, (int)WS.num_uncorrected, (double)RES.sigma_X[0][0], (double)RES.sigma_X[0][1],
         (double)RES.sigma_X[0][2], (int)WS.cluster_cr3);
}

/* Sessions need not be grouped by station: the station-clustered sigmas of
 * the same observations in another order (by point, shuffled) are those of
 * the station-grouped order. */
static acal_result REF;

static double sigma_rel_diff(const acal_result *a, const acal_result *b) {
  double e = 0;
  const acal_real *x[4] = {a->sigma_camera, a->sigma_t, a->sigma_rpy, &a->sigma_X[0][0]};
  const acal_real *y[4] = {b->sigma_camera, b->sigma_t, b->sigma_rpy, &b->sigma_X[0][0]};
  const int n[4] = {7, 3, 3, 3 * a->num_points};
  for (int g = 0; g < 4; g++)
    for (int k = 0; k < n[g]; k++) {
      double d = fabs((double)x[g][k] - (double)y[g][k]), r = fabs((double)y[g][k]);
      if (d > 0) e = fmax(e, r > 0 ? d / r : 1);
    }
  return e;
}

static void test_covariance_station_robust_order(void) {
  sim_config c;
  sim_config_default(&c);
  c.motions = SIM_LARGE;
  c.points = 20;
  c.seed = 5;
  gen(&c);
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_NONE;
  o.station_robust_sigma = 1;
  static const char *name[3] = {"as written", "by point", "shuffled"};
  double worst = 0;
  for (int order = SIM_ORDER_AS_IS; order <= SIM_ORDER_SHUFFLED; order++) {
    char err[100];
    CHECK(sim_reorder_obs(&P, &Q, (sim_order)order, 17, err, sizeof err) == 0, "reorder: %s", err);
    acal_status st = acal_calibrate(&Q, &o, &WS, &RES);
    CHECK(st == ACAL_OK, "%s: %s", name[order], acal_strerror(st));
    if (st) return;
    CHECK(WS.num_clusters == 141, "%s: %d clusters for 141 stations", name[order], (int)WS.num_clusters);
    printf("    %-10s sigma fx %.4f px, t %.4f %.4f %.4f mm, X_0 %.4f %.4f %.4f mm\n", name[order],
           (double)RES.sigma_camera[ACAL_P_FX], (double)RES.sigma_t[0], (double)RES.sigma_t[1], (double)RES.sigma_t[2],
           (double)RES.sigma_X[0][0], (double)RES.sigma_X[0][1], (double)RES.sigma_X[0][2]);
    if (order == SIM_ORDER_AS_IS) { REF = RES; continue; }
    double d = sigma_rel_diff(&RES, &REF);
    worst = fmax(worst, d);
    CHECK(d <= TOL(1e-9, 1e-3), "%s: sigmas differ from the station-grouped order by %.3g (relative)", name[order], d);
  }
  printf("    largest relative difference of a sigma from the grouped order: %.2g\n", worst);
}

/* The same session with its stations renumbered (station 0, the reference of
 * the reported frame, kept) and its obs lines shuffled, solved with the
 * default tolerances (not tight ones): the results agree within the stopping
 * rule's fraction of a sigma.  Achieved: values 3.1e-13 sigma double, 3.6e-4
 * float; sigmas 5.7e-14 and 4.5e-5 relative (both stop at the same
 * iteration, so only the summation order differs). */
static void test_station_permutation_default_tolerances(void) {
  sim_config c;
  sim_config_default(&c);
  c.motions = SIM_LARGE;
  c.points = 20;
  c.model = ACAL_MODEL_RADIAL;
  c.seed = 11;
  gen(&c);
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_RADIAL;
  acal_status st = acal_calibrate(&P, &o, &WS, &REF);
  CHECK(st == ACAL_OK, "reference: %s", acal_strerror(st));
  static int perm[ACAL_MAX_STATIONS], order[ACAL_MAX_OBS];
  sim_rng rng;
  sim_rng_seed(&rng, 29);
  for (int j = 0; j < P.num_stations; j++) perm[j] = j;
  for (int j = P.num_stations - 1; j > 1; j--) { /* Fisher-Yates over 1..n-1 */
    int k = 1 + (int)(sim_uniform(&rng) * j), x = perm[j];
    perm[j] = perm[k]; perm[k] = x;
  }
  for (int k = 0; k < P.num_obs; k++) order[k] = k;
  for (int k = P.num_obs - 1; k > 0; k--) {
    int q = (int)(sim_uniform(&rng) * (k + 1)), x = order[k];
    order[k] = order[q]; order[q] = x;
  }
  st = acal_problem_init(&Q, ACAL_ABI);
  if (!st) st = acal_problem_set_image(&Q, P.width, P.height);
  for (int j = P.num_stations - 1; !st && j >= 0; j--) {
    acal_real R[9], t[3];
    st = acal_problem_pose(&P, j, R, t);
    if (!st) st = acal_problem_add_pose_matrix(&Q, perm[j], R, t);
  }
  for (int k = 0; !st && k < P.num_obs; k++) {
    const acal_obs *b = &P.obs[order[k]];
    st = acal_problem_add_obs(&Q, perm[b->station], b->point, b->u, b->v);
  }
  if (!st) st = acal_problem_finish(&Q);
  CHECK(st == ACAL_OK, "permuted problem: %s", acal_strerror(st));
  st = acal_calibrate(&Q, &o, &WS, &RES);
  CHECK(st == ACAL_OK, "permuted: %s", acal_strerror(st));
  if (st) return;
  double worst = 0, worst_sigma = 0;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    double sg = (double)acal_param_sigma(&REF, k);
    if (!(sg > 0)) continue;
    worst = fmax(worst, fabs((double)acal_param_value(&RES, k) - (double)acal_param_value(&REF, k)) / sg);
    worst_sigma = fmax(worst_sigma, fabs((double)acal_param_sigma(&RES, k) / sg - 1));
  }
  for (int i = 0; i < REF.num_points; i++)
    for (int k = 0; k < 3; k++) worst = fmax(worst, fabs((double)RES.X[i][k] - (double)REF.X[i][k]) / (double)REF.sigma_X[i][k]);
  printf("    %d stations renumbered, %d obs shuffled, default tolerances: values agree to %.2g sigma, sigmas to %.2g "
         "(relative)\n", (int)P.num_stations - 1, (int)P.num_obs, worst, worst_sigma);
  CHECK(worst <= TOL(1e-12, 1e-3), "values differ by %.3g sigma", worst);
  CHECK(worst_sigma <= TOL(2e-13, 1.5e-4), "sigmas differ by %.3g (relative)", worst_sigma);
}

static void test_cross_covariance(void) {
  sim_config c;
  sim_config_default(&c);
  c.points = 5;
  c.motions = SIM_LARGE;
  gen(&c);
  acal_options o;
  acal_options_default(&o);
  CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_OK, "calibrate");
  acal_real A[9], B[9], G[3 * ACAL_NUM_GLOBAL];
  CHECK(acal_covariance_points(&WS, &RES, 1, 1, A) == ACAL_OK, "diag");
  for (int k = 0; k < 9; k++) CHECK_NEAR(A[k], RES.cov_X[1][k], 1e-12, "diagonal block is cov_X");
  CHECK(acal_covariance_points(&WS, &RES, 1, 3, A) == ACAL_OK && acal_covariance_points(&WS, &RES, 3, 1, B) == ACAL_OK, "cross");
  /* achieved: within 1.9e-15 (double), 3.1e-7 (float) x (|A| + 1e-6) */
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) CHECK_NEAR(A[3 * a + b], B[3 * b + a], TOL(1e-13, 1e-5) * (fabs((double)A[3 * a + b]) + 1e-6), "Cov(i,k) = Cov(k,i)^T");
  CHECK(acal_covariance_point_global(&WS, &RES, 2, G) == ACAL_OK, "point-global");
  CHECK(G[ACAL_P_FX] != 0 && G[ACAL_P_K1] != 0, "point-global filled");
  CHECK(acal_covariance_points(&WS, &RES, 1, 99, A) == ACAL_ERR_ARGUMENT, "index checked");
  /* correlation coefficients within [-1, 1] */
  for (int i = 0; i < 3; i++) {
    double s1 = RES.sigma_X[2][i];
    double sf = RES.sigma_camera[ACAL_P_FX];
    double r = G[i * ACAL_NUM_GLOBAL + ACAL_P_FX] / (s1 * sf);
    CHECK(fabs(r) <= 1 + 1e-6, "correlation %g", r);
  }
}

static void test_real_kuka(void) {
  if (check_load_real("rwhe-kuka1/session.acal", &P)) return;
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_calibrate(&P, &o, &WS, &RES);
  CHECK(st == ACAL_OK, "calibrate kuka: %s", acal_strerror(st));
  if (st) return;
  /* board: id = r*28 + c, 20 mm squares */
  double s2 = 0, smax = 0, smean = 0;
  int n = 0;
  for (int r = 0; r < 17; r++)
    for (int c = 0; c < 28; c++) {
      int i = r * 28 + c;
      int nb[2] = {c + 1 < 28 ? i + 1 : -1, r + 1 < 17 ? i + 28 : -1};
      for (int k = 0; k < 2; k++) {
        if (nb[k] < 0) continue;
        acal_real d[3] = {RES.X[i][0] - RES.X[nb[k]][0], RES.X[i][1] - RES.X[nb[k]][1], RES.X[i][2] - RES.X[nb[k]][2]};
        double e = acal_vec3_norm(d) - 20.0;
        s2 += e * e; smean += e; n++;
        if (fabs(e) > smax) smax = fabs(e);
      }
    }
  double rms = sqrt(s2 / n);
  acal_real dd[3] = {RES.X[0][0] - RES.X[475][0], RES.X[0][1] - RES.X[475][1], RES.X[0][2] - RES.X[475][2]};
  double diag = acal_vec3_norm(dd);
  printf("    kuka: %d translations, %d compound; fx %.1f fy %.1f u0 %.1f v0 %.1f; t_cg (%.2f %.2f %.2f) mm +- (%.2f %.2f %.2f)\n",
         RES.summary.translations, RES.summary.compounds, (double)RES.camera.fx, (double)RES.camera.fy, (double)RES.camera.u0,
         (double)RES.camera.v0, (double)RES.t_cg[0], (double)RES.t_cg[1], (double)RES.t_cg[2],
         (double)RES.sigma_t[0], (double)RES.sigma_t[1], (double)RES.sigma_t[2]);
  printf("    kuka: %d iterations (%s), rms %.3f px; neighbour spacing mean %+.4f mm, rms error %.4f mm, max %.4f mm; diagonal 0-475 %.3f mm (nominal 627.694)\n",
         RES.summary.iterations, acal_stop_name(RES.summary.stop), (double)RES.summary.rms_px, smean / n, rms, smax, diag);
  CHECK(rms < 0.15, "neighbour spacing rms error %.4f mm", rms);
  CHECK(fabs(diag - 627.694) < 3.0, "diagonal %.3f mm", diag);
  CHECK(fabs((double)RES.camera.fx - 2068) < 30, "fx %.1f", (double)RES.camera.fx);
  double rpy_ref[3] = {-92.694, 1.797, -91.313};
  for (int k = 0; k < 3; k++) CHECK(fabs(RES.rpy[k] * R2D - rpy_ref[k]) < 0.5, "rpy %d %.3f", k, RES.rpy[k] * R2D);
}

/* Robot pose errors dominate the KUKA residuals.  The board-based fit in the
 * data's README finds no tangential distortion (rms 0.1146 px radial, 0.1141
 * px with p1 p2); the F-test takes the robot errors for it, the
 * station-clustered Wald test does not, and its principal point agrees with
 * the board's radial fit (u0 958.9, v0 610.3). */
static void test_real_kuka_identification(void) {
  if (check_load_real("rwhe-kuka1/session.acal", &P)) return;
  acal_model chosen[2];
  for (int robust = 0; robust < 2; robust++) {
    acal_options o;
    acal_options_default(&o);
    o.station_robust_sigma = robust;
    acal_identification id;
    acal_status st = acal_identify(&P, &o, (acal_real)0.01, &WS, &RES, &id);
    CHECK(st == ACAL_OK, "identify: %s", acal_strerror(st));
    if (st) return;
    chosen[robust] = id.chosen;
    printf("    kuka, %s: F1 %.3f (crit %.3f), F2 %.3f (crit %.3f) -> %s; u0 %.2f +- %.2f, v0 %.2f +- %.2f\n",
           robust ? "station-clustered Wald test" : "F-test", (double)id.F1, (double)id.F1_crit, (double)id.F2,
           (double)id.F2_crit, acal_model_name(id.chosen), (double)RES.camera.u0, (double)RES.sigma_camera[ACAL_P_U0],
           (double)RES.camera.v0, (double)RES.sigma_camera[ACAL_P_V0]);
    if (robust) {
      CHECK(fabs((double)RES.camera.u0 - 958.9) < 2 * RES.sigma_camera[ACAL_P_U0], "u0 %.2f", (double)RES.camera.u0);
      CHECK(fabs((double)RES.camera.v0 - 610.3) < 2 * RES.sigma_camera[ACAL_P_V0], "v0 %.2f", (double)RES.camera.v0);
    }
  }
  CHECK(chosen[0] == ACAL_MODEL_FULL, "F-test: %s", acal_model_name(chosen[0]));
  CHECK(chosen[1] == ACAL_MODEL_RADIAL, "station-clustered Wald test: %s", acal_model_name(chosen[1]));
}

static void test_real_ic_coplanar(void) {
  if (check_load_real("ic-10x10/session.acal", &P)) return;
  acal_options o;
  acal_options_default(&o);
  expect_status(acal_initial_estimate(&P, &o, &WS, &RES), ACAL_ERR_TRANSLATIONS_COPLANAR, "ic-10x10, closed-form start");
  /* the closed form does not apply: the start from rotated stations takes
   * over by itself and reaches the target-free optimum (fx 524.7 px); only
   * the closed form, asked for, refuses by name */
  o.start = ACAL_START_CLOSED_FORM;
  expect_status(acal_calibrate(&P, &o, &WS, &RES), ACAL_ERR_TRANSLATIONS_COPLANAR, "ic-10x10, closed form only");
  o.start = ACAL_START_AUTO;
  o.model = ACAL_MODEL_FULL;
  expect_status(acal_calibrate(&P, &o, &WS, &RES), ACAL_OK, "ic-10x10, automatic start");
  CHECK(RES.summary.translations == 4 && RES.summary.compounds == 10, "stations %d translations + %d compound",
        RES.summary.translations, RES.summary.compounds);
  /* achieved 524.744 (double), the same to 0.01 px in float */
  CHECK(fabs((double)RES.camera.fx - 524.744) < 0.05, "fx %.3f", (double)RES.camera.fx);
  CHECK(RES.summary.start_used == ACAL_START_ROTATED, "start used %d", RES.summary.start_used);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"noise_free_exact", test_noise_free_exact},
    {"convergence_rate", test_convergence_rate},
    {"lemma1_violations", test_lemma1_violations},
    {"covariance_honest", test_covariance_honest},
    {"covariance_station_robust", test_covariance_station_robust},
    {"covariance_station_robust_order", test_covariance_station_robust_order},
    {"station_permutation_default_tolerances", test_station_permutation_default_tolerances},
    {"covariance_station_robust_few_stations", test_covariance_station_robust_few_stations},
    {"covariance_station_robust_point_at_two_stations", test_covariance_station_robust_point_at_two_stations},
    {"covariance_robot_noise_z_scores", test_covariance_robot_noise_z_scores},
    {"covariance_robot_noise_recovers", test_covariance_robot_noise_recovers},
    {"covariance_robot_noise_dominated_bias", test_covariance_robot_noise_dominated_bias},
    {"cross_covariance", test_cross_covariance},
    {"residual_bias", test_residual_bias},
    {"real_kuka", test_real_kuka},
    {"real_kuka_identification", test_real_kuka_identification},
    {"real_ic_coplanar", test_real_ic_coplanar},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "solver-float" : "solver-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
