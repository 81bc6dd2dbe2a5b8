/* SPDX-License-Identifier: Apache-2.0 */
/* Outliers (robust loss, data snooping) and ill-conditioning reports. */
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "sim.h"

#define R2D ACAL_RAD2DEG

static acal_problem P;
static acal_workspace WS;
static acal_result RES, TRUTH;
static unsigned char OUT[ACAL_MAX_OBS];

/* errors that matter to a user: intrinsics (px), hand-eye (deg, mm), points (mm) */
typedef struct { double f, c, rot, t, X; } errs;

static errs errors(void) {
  errs e;
  e.f = fabs(RES.camera.fx - TRUTH.camera.fx) + fabs(RES.camera.fy - TRUTH.camera.fy);
  e.c = fabs(RES.camera.u0 - TRUTH.camera.u0) + fabs(RES.camera.v0 - TRUTH.camera.v0);
  acal_real D[9];
  acal_mat3_tmul(TRUTH.R_cg, RES.R_cg, D);
  e.rot = acal_rot_angle(D) * R2D;
  acal_real dt[3] = {RES.t_cg[0] - TRUTH.t_cg[0], RES.t_cg[1] - TRUTH.t_cg[1], RES.t_cg[2] - TRUTH.t_cg[2]};
  e.t = acal_vec3_norm(dt);
  double s = 0;
  for (int i = 0; i < TRUTH.num_points; i++)
    for (int k = 0; k < 3; k++) s += pow(RES.X[i][k] - TRUTH.X[i][k], 2);
  e.X = sqrt(s / TRUTH.num_points);
  return e;
}

static void gen(sim_config *c) {
  char err[200];
  CHECK(sim_generate(c, &P, &TRUTH, err, sizeof err) == 0, "sim: %s", err);
}

/* The target: the paper's cell with 20 points and 5% gross outliers
 * of 10 to 50 px: errors within 1.2x of the outlier-free case, >= 95% of the
 * outliers rejected, <= 1% of the good observations rejected. */
static void test_outlier_target(void) {
  enum { RUNS = 20 };
  double clean2[5] = {0}, dirty2[5] = {0}, naive2[5] = {0};
  long injected = 0, caught = 0, good = 0, good_rejected = 0;
  for (int s = 0; s < RUNS; s++) {
    sim_config c;
    sim_config_default(&c);
    c.points = 20; c.motions = SIM_LARGE; c.model = ACAL_MODEL_RADIAL; c.seed = 300 + (uint64_t)s;
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_RADIAL;
    gen(&c);
    CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_OK, "clean");
    errs e0 = errors();
    injected += sim_inject_outliers(&P, 0.05, 10, 50, c.seed, OUT);
    acal_status st = acal_calibrate(&P, &o, &WS, &RES);
    errs en = st == ACAL_OK ? errors() : (errs){1e9, 1e9, 1e9, 1e9, 1e9};
    o.loss = ACAL_LOSS_CAUCHY;
    o.reject_outliers = 1;
    st = acal_calibrate(&P, &o, &WS, &RES);
    CHECK(st == ACAL_OK, "robust: %s", acal_strerror(st));
    errs e1 = errors();
    for (int k = 0; k < P.num_obs; k++) {
      if (OUT[k]) caught += acal_obs_rejected(&WS, k);
      else { good++; good_rejected += acal_obs_rejected(&WS, k); }
    }
    CHECK(RES.summary.rejected == WS.num_rejected, "summary count");
    double a0[5] = {e0.f, e0.c, e0.rot, e0.t, e0.X}, a1[5] = {e1.f, e1.c, e1.rot, e1.t, e1.X}, an[5] = {en.f, en.c, en.rot, en.t, en.X};
    for (int k = 0; k < 5; k++) { clean2[k] += a0[k] * a0[k]; dirty2[k] += a1[k] * a1[k]; naive2[k] += an[k] * an[k]; }
  }
  static const char *name[5] = {"|dfx|+|dfy| px", "|du0|+|dv0| px", "rotation deg", "|dt_cg| mm", "points rms mm"};
  for (int k = 0; k < 5; k++) {
    double r0 = sqrt(clean2[k] / RUNS), r1 = sqrt(dirty2[k] / RUNS), rn = sqrt(naive2[k] / RUNS);
    printf("    %-15s outlier-free %.4f, with 5%% outliers: robust+snooping %.4f (x%.2f), plain least squares %.4f\n",
           name[k], r0, r1, r1 / r0, rn);
    CHECK(r1 <= 1.2 * r0, "%s: %.4f vs outlier-free %.4f", name[k], r1, r0);
  }
  double rate = (double)caught / (double)injected, false_rate = (double)good_rejected / (double)good;
  printf("    outliers rejected %ld of %ld (%.1f%%), good observations rejected %ld of %ld (%.2f%%)\n", caught, injected,
         100 * rate, good_rejected, good, 100 * false_rate);
  CHECK(rate >= 0.95, "rejected %.3f of the outliers", rate);
  CHECK(false_rate <= 0.01, "rejected %.4f of the good observations", false_rate);
}

static void test_robust_loss_without_rejection(void) {
  sim_config c;
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_LARGE; c.seed = 77;
  gen(&c);
  sim_inject_outliers(&P, 0.05, 10, 50, 77, OUT);
  for (int loss = ACAL_LOSS_HUBER; loss <= ACAL_LOSS_CAUCHY; loss++) {
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_NONE;
    o.loss = (acal_loss)loss;
    CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_OK, "loss %d", loss);
    errs e = errors();
    printf("    %s alone: rotation error %.4f deg, |dt| %.3f mm, fx error %.3f px, robust sigma %.3f px\n",
           loss == ACAL_LOSS_HUBER ? "Huber" : "Cauchy", e.rot, e.t, fabs(RES.camera.fx - TRUTH.camera.fx), (double)WS.loss_sigma);
    CHECK(e.rot < 0.2 && e.t < 1.0, "loss %d: rotation %.3f deg, t %.3f mm", loss, e.rot, e.t);
    CHECK(WS.loss_sigma > 0.4 && WS.loss_sigma < 0.8, "robust sigma %.3f for 0.5 px noise", (double)WS.loss_sigma);
    CHECK(RES.summary.rejected == 0, "no rejection without reject_outliers");
  }
  /* snooping alone on clean data rejects (almost) nothing */
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_LARGE; c.seed = 78;
  gen(&c);
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_NONE;
  o.reject_outliers = 1;
  CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_OK, "snoop clean");
  CHECK(RES.summary.rejected <= P.num_obs / 100, "clean data: %d of %d rejected", RES.summary.rejected, (int)P.num_obs);
  printf("    snooping on clean data: %d of %d observations rejected\n", RES.summary.rejected, (int)P.num_obs);
}

/* Station-clustered sigmas under a robust loss: the score is the weighted
 * residual psi(r) = w(r) r and the bread the same weighted normal matrix
 * (times the loss's curvature), so with 5% gross outliers and Cauchy the
 * sigmas match the Monte-Carlo spread and the clean data's clustered sigmas. */
static void test_station_robust_under_loss(void) {
  enum { RUNS = ACAL_REAL_IS_FLOAT ? 60 : 120 };
  static const char *name[4] = {"fx", "u0", "t_x", "t_z"};
  double sum[4] = {0}, sum2[4] = {0}, rb[4] = {0}, clean[4] = {0}, gm[4] = {0};
  int n = 0;
  for (int s = 0; s < RUNS; s++) {
    sim_config c;
    sim_config_default(&c);
    c.points = 10; c.motions = SIM_LARGE; c.seed = 1100 + (uint64_t)s;
    gen(&c);
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_NONE;
    o.station_robust_sigma = 1;
    if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) continue;
    const double c0[4] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_t[0], RES.sigma_t[2]};
    sim_inject_outliers(&P, 0.05, 10, 50, c.seed, OUT);
    o.loss = ACAL_LOSS_CAUCHY;
    o.station_robust_sigma = 0;
    if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) continue;
    const double g[4] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_t[0], RES.sigma_t[2]};
    acal_status st = acal_covariance_station_robust(&P, &WS, &RES);
    CHECK(st == ACAL_OK, "station robust: %s", acal_strerror(st));
    if (st) continue;
    const double r[4] = {RES.sigma_camera[ACAL_P_FX], RES.sigma_camera[ACAL_P_U0], RES.sigma_t[0], RES.sigma_t[2]};
    const double e[4] = {RES.camera.fx - TRUTH.camera.fx, RES.camera.u0 - TRUTH.camera.u0, RES.t_cg[0] - TRUTH.t_cg[0],
                         RES.t_cg[2] - TRUTH.t_cg[2]};
    for (int k = 0; k < 4; k++) { sum[k] += e[k]; sum2[k] += e[k] * e[k]; rb[k] += r[k]; clean[k] += c0[k]; gm[k] += g[k]; }
    n++;
  }
  CHECK(n == RUNS, "%d of %d calibrated", n, RUNS);
  if (n < 2) return;
  for (int k = 0; k < 4; k++) {
    double mc = sqrt(sum2[k] / n - (sum[k] / n) * (sum[k] / n)), ratio = rb[k] / n / mc, vs_clean = rb[k] / clean[k];
    printf("    10 points, 5%% outliers, Cauchy: %-3s MC sigma %.4g; station-clustered %.4g (/MC %.2f, /clean data's %.2f), "
           "Gauss-Markov %.4g\n", name[k], mc, rb[k] / n, ratio, vs_clean, gm[k] / n);
    CHECK(ratio > 0.8 && ratio < 1.25, "%s: station-clustered %.2f of MC", name[k], ratio);
    CHECK(vs_clean > 0.9 && vs_clean < 1.12, "%s: station-clustered %.2f of the clean data's", name[k], vs_clean);
  }
}

static uint32_t weak_of(sim_config *c, acal_model model, acal_status *st) {
  gen(c);
  acal_options o;
  acal_options_default(&o);
  o.model = model;
  *st = acal_calibrate(&P, &o, &WS, &RES);
  return RES.summary.weak;
}

static void print_weak(const char *what) {
  printf("    %s: condition %.3g, weak:", what, (double)RES.summary.condition);
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
    if (RES.summary.weak & (1u << k)) printf(" %s", acal_param_name(k));
  printf("\n");
}

#define BIT(k) (1u << (k))

static void test_ill_conditioning(void) {
  acal_status st;
  sim_config c;
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_LARGE;
  uint32_t w = weak_of(&c, ACAL_MODEL_FULL, &st);
  CHECK(st == ACAL_OK && w == 0, "good motion set reported weak: %x", w);
  print_weak("large set, 20 points, M2");

  /* tiny rotations: t_cg is not determined */
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_LARGE; c.rot_scale = 0.02;
  w = weak_of(&c, ACAL_MODEL_NONE, &st);
  CHECK(st == ACAL_OK, "%s", acal_strerror(st));
  CHECK(w & (BIT(ACAL_P_T1) | BIT(ACAL_P_T2) | BIT(ACAL_P_T3)), "tiny rotations: t_cg not reported weak (%x)", w);
  print_weak("rotations x0.02");

  /* almost coplanar translations (depth changes x0.03) and modest rotations:
   * nothing pins the focal lengths */
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_INITIAL; c.depth_scale = 0.03; c.rot_scale = 0.5;
  w = weak_of(&c, ACAL_MODEL_NONE, &st);
  CHECK(st == ACAL_OK, "%s", acal_strerror(st));
  CHECK(w & (BIT(ACAL_P_FX) | BIT(ACAL_P_FY)), "flat translations: fx/fy not reported weak (%x)", w);
  print_weak("depth changes x0.03");

  /* points all near the image centre: the distortion */
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_INITIAL; c.spread_scale = 0.05; c.rot_scale = 0.3;
  for (int k = 0; k < 1; k++) {
    w = weak_of(&c, ACAL_MODEL_FULL, &st);
    CHECK(st == ACAL_OK, "%s", acal_strerror(st));
    CHECK(w & (BIT(ACAL_P_K1) | BIT(ACAL_P_P1) | BIT(ACAL_P_P2)), "central points: distortion not reported weak (%x)", w);
    print_weak("points near the centre, small motions");
  }
  /* as an error on request */
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_LARGE; c.rot_scale = 0.02;
  gen(&c);
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_NONE;
  acal_calibrate(&P, &o, &WS, &RES);
  o.max_condition = RES.summary.condition / 2;
  CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_ERR_ILL_CONDITIONED, "max_condition turns it into an error");
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) CHECK(strlen(acal_param_motion_hint(k)) > 10, "hint %d", k);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"outlier_target", test_outlier_target},
    {"robust_loss_without_rejection", test_robust_loss_without_rejection},
    {"station_robust_under_loss", test_station_robust_under_loss},
    {"ill_conditioning", test_ill_conditioning},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "reliability-float" : "reliability-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
