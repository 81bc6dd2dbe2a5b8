/* SPDX-License-Identifier: Apache-2.0 */
/* The camera mount: the session's mount line, eye-to-hand as the dual problem
 * with inverted poses, and the points in the frame they are fixed in, with
 * covariances that agree with the Monte-Carlo spread. */
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "sim.h"


static acal_problem P, Q;
static acal_workspace W;
static acal_result R1, R2, T;

static acal_status feed(acal_problem *p, const char *text) {
  acal_status st = acal_problem_init(p, ACAL_ABI);
  const char *s = text;
  while (!st && *s) {
    const char *e = strchr(s, '\n');
    size_t n = e ? (size_t)(e - s) : strlen(s);
    st = acal_session_line(p, s, n);
    s += n + (e ? 1 : 0);
  }
  return st ? st : acal_problem_finish(p);
}

static void test_mount_line(void) {
  const char *head = "acal-session 1\nimage 640 480\n";
  char buf[512];
  snprintf(buf, sizeof buf, "%smount eye-to-hand\npose 0 1 2 3 1 0 0 0\nobs 0 0 1 1\n", head);
  CHECK(feed(&P, buf) == ACAL_OK && P.mount == ACAL_MOUNT_EYE_TO_HAND, "eye-to-hand read");
  snprintf(buf, sizeof buf, "%smount eye-in-hand\npose 0 1 2 3 1 0 0 0\nobs 0 0 1 1\n", head);
  CHECK(feed(&P, buf) == ACAL_OK && P.mount == ACAL_MOUNT_EYE_IN_HAND, "eye-in-hand read");
  snprintf(buf, sizeof buf, "%spose 0 1 2 3 1 0 0 0\nobs 0 0 1 1\n", head);
  CHECK(feed(&P, buf) == ACAL_OK && P.mount == ACAL_MOUNT_EYE_IN_HAND, "default eye-in-hand");
  snprintf(buf, sizeof buf, "%smount eye-on-hand\n", head);
  CHECK(feed(&P, buf) == ACAL_ERR_SYNTAX && P.line_no == 3, "unknown mount word: line 3");
  snprintf(buf, sizeof buf, "%smount\n", head);
  CHECK(feed(&P, buf) == ACAL_ERR_SYNTAX, "mount without a word");
  snprintf(buf, sizeof buf, "%smount eye-to-hand\nmount eye-to-hand\n", head);
  CHECK(feed(&P, buf) == ACAL_ERR_DUPLICATE && P.line_no == 4, "second mount line");
  /* the stored motions belong to one mount: changing it later is refused */
  snprintf(buf, sizeof buf, "%spose 0 1 2 3 1 0 0 0\nobs 0 0 1 1\n", head);
  CHECK(feed(&P, buf) == ACAL_OK, "finished");
  CHECK(acal_problem_set_mount(&P, ACAL_MOUNT_EYE_TO_HAND) == ACAL_ERR_STATE, "mount after finish");
  CHECK(acal_problem_set_mount(&P, ACAL_MOUNT_EYE_IN_HAND) == ACAL_OK, "same mount again is fine");
  CHECK(acal_problem_set_mount(&P, 7) == ACAL_ERR_ARGUMENT, "mount 7");
}

static void invert(const acal_real R[9], const acal_real t[3], acal_real Ri[9], acal_real ti[3]) {
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) Ri[3 * a + b] = R[3 * b + a];
  acal_mat3_vec(Ri, t, ti);
  for (int k = 0; k < 3; k++) ti[k] = -ti[k];
}

/* Q: the eye-in-hand data of P told as eye-to-hand with inverted poses.  The
 * dual of the dual is the same problem, so the solutions agree exactly. */
static void make_dual(const acal_problem *p, acal_problem *q) {
  acal_problem_init(q, ACAL_ABI);
  acal_problem_set_image(q, p->width, p->height);
  acal_problem_set_mount(q, ACAL_MOUNT_EYE_TO_HAND);
  for (int j = 0; j < p->num_stations; j++) {
    acal_real Rb[9], tb[3], Ri[9], ti[3];
    if (acal_problem_pose(p, j, Rb, tb) != ACAL_OK) continue;
    invert(Rb, tb, Ri, ti);
    acal_problem_add_pose_matrix(q, j, Ri, ti);
  }
  for (int k = 0; k < p->num_obs; k++)
    acal_problem_add_obs(q, p->obs[k].station, p->obs[k].point, p->obs[k].u, p->obs[k].v);
}

static void test_dual_equivalence(void) {
  sim_config c;
  sim_config_default(&c);
  c.points = 12;
  c.model = ACAL_MODEL_RADIAL;
  c.seed = 11;
  char err[200];
  CHECK(sim_generate(&c, &P, &T, err, sizeof err) == 0, "sim: %s", err);
  make_dual(&P, &Q);
  CHECK(acal_problem_finish(&Q) == ACAL_OK, "dual finishes");
  acal_real Ra[9], ta[3], Rb[9], tb[3];
  /* poses come back as given */
  CHECK(acal_problem_pose(&P, 7, Ra, ta) == ACAL_OK && acal_problem_pose(&Q, 7, Rb, tb) == ACAL_OK, "poses");
  acal_real Ri[9], ti[3];
  invert(Ra, ta, Ri, ti);
  for (int k = 0; k < 9; k++) CHECK_NEAR(Rb[k], Ri[k], TOL(1e-12, 1e-6), "eye-to-hand pose back (R)");
  for (int k = 0; k < 3; k++) CHECK_NEAR(tb[k], ti[k], TOL(1e-9, 1e-3), "eye-to-hand pose back (t)");
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_RADIAL;
  acal_status s1 = acal_calibrate(&P, &o, &W, &R1);
  CHECK(s1 == ACAL_OK, "eye-in-hand: %s", acal_strerror(s1));
  acal_real Xb[ACAL_MAX_POINTS > 16 ? 16 : ACAL_MAX_POINTS][3], Cb[16][9];
  for (int i = 0; i < c.points; i++) CHECK(acal_point_user_frame(&P, &W, &R1, i, Xb[i], Cb[i]) == ACAL_OK, "base frame %d", i);
  acal_status s2 = acal_calibrate(&Q, &o, &W, &R2);
  CHECK(s2 == ACAL_OK, "eye-to-hand: %s", acal_strerror(s2));
  for (int k = 0; k < 3; k++) CHECK_NEAR(R2.t_cg[k], R1.t_cg[k], TOL(1e-7, 1e-2), "same hand-eye t");
  CHECK_NEAR(R2.camera.fx, R1.camera.fx, TOL(1e-7, 1e-2), "same fx");
  /* eye-to-hand points in the flange frame = the eye-in-hand points in the base frame */
  for (int i = 0; i < c.points; i++) {
    acal_real Xg[3], Cg[9];
    CHECK(acal_point_user_frame(&Q, &W, &R2, i, Xg, Cg) == ACAL_OK, "flange frame %d", i);
    for (int k = 0; k < 3; k++) CHECK_NEAR(Xg[k], Xb[i][k], TOL(1e-7, 1e-2), "dual point");
    for (int k = 0; k < 9; k++) CHECK_NEAR(Cg[k], Cb[i][k], TOL(1e-9, 1e-4) + TOL(1e-6, 1e-2) * fabs((double)Cb[i][k]), "dual covariance");
  }
  CHECK(acal_point_user_frame(&P, &W, &R1, c.points, Xb[0], NULL) == ACAL_ERR_ARGUMENT, "point beyond the result");
}

/* The base-frame points' sigmas against the Monte-Carlo spread: the
 * propagation must include the hand-eye's uncertainty and its correlation
 * with the point (eq. 28), or the z-scores come out far from 1. */
static void test_user_frame_sigma(void) {
  enum { RUNS = 60, NPT = 4 };
  sim_config c;
  sim_config_default(&c);
  c.points = NPT;
  c.robot_t_mm = c.robot_r_deg = 0;   /* Gauss-Markov holds exactly */
  c.noise_px = 0.5;
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_NONE;
  c.model = ACAL_MODEL_NONE;
  double z2 = 0, z2_local = 0;
  int n = 0;
  for (int r = 0; r < RUNS; r++) {
    char err[200];
    c.seed = 100 + (uint64_t)r;
    if (sim_generate(&c, &P, &T, err, sizeof err) != 0) { CHECK(0, "sim: %s", err); return; }
    acal_status st = acal_calibrate(&P, &o, &W, &R1);
    if (st != ACAL_OK) { CHECK(0, "run %d: %s", r, acal_strerror(st)); return; }
    for (int i = 0; i < NPT; i++) {
      acal_real X[3], C[9], Xt[3];
      acal_point_user_frame(&P, &W, &R1, i, X, C);
      acal_point_user_frame(&P, &W, &T, i, Xt, NULL);
      for (int k = 0; k < 3; k++) {
        double d = (double)(X[k] - Xt[k]);
        z2 += d * d / (double)C[4 * k];
        /* only the point's own covariance, rotated: what a naive propagation gives */
        acal_real MR[9], L[9];
        acal_mat3_mul(P.R_bg0, R1.R_cg, MR);
        acal_mat3_mul(MR, R1.cov_X[i], L);
        double v = 0;
        for (int a = 0; a < 3; a++) v += (double)L[3 * k + a] * (double)MR[3 * k + a];
        z2_local += d * d / v;
        n++;
      }
    }
  }
  double zr = sqrt(z2 / n), zl = sqrt(z2_local / n);
  printf("    base-frame points: z-score rms %.3f (full propagation), %.3f (point covariance only), %d runs\n", zr, zl, RUNS);
  CHECK(zr > 0.75 && zr < 1.3, "z-score rms %.3f outside 0.75..1.3", zr);
}

/* ic-charuco (a real static camera, every station rotated) as recorded, with
 * its mount line: the data set's README gives fx 1352 px and OpenCV's
 * target-based camera -> base t = (-18.4, 1263.7, 290.0) mm; the ChArUco
 * corners (4 x 6, ids row by row) are 36.195 mm apart on the flange. */
static void test_real_eye_to_hand(void) {
  if (check_load_real("ic-charuco/session.acal", &P)) return;
  CHECK(P.mount == ACAL_MOUNT_EYE_TO_HAND, "session says eye-to-hand");
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_calibrate(&P, &o, &W, &R1);
  CHECK(st == ACAL_OK, "ic-charuco: %s", acal_strerror(st));
  if (st) return;
  const double ref[3] = {-18.4, 1263.7, 290.0};
  double dt = 0;
  for (int k = 0; k < 3; k++) dt = fmax(dt, fabs((double)R1.t_cg[k] - ref[k]));
  /* achieved (both builds): fx 1.46 px from OpenCV's, t 2.28 mm, spacing 0.147
   * mm off with a largest error of 0.567 mm: about 3x that (t and the mean
   * spacing keep their tighter 5 mm and 1%) */
  CHECK(fabs((double)R1.camera.fx - 1352.03) <= 4.5, "fx %.2f px, %.2f from OpenCV's", (double)R1.camera.fx, fabs((double)R1.camera.fx - 1352.03));
  CHECK(dt <= 5, "camera -> base %.1f mm from OpenCV's", dt);
  static acal_real Xg[24][3];
  for (int i = 0; i < 24; i++) acal_point_user_frame(&P, &W, &R1, i, Xg[i], NULL);
  double mx;
  int n;
  double mean = check_grid_spacing((const acal_real(*)[3])Xg, 24, 4, 36.195, &mx, &n);
  CHECK(fabs(mean - 36.195) <= 0.01 * 36.195, "mean neighbour distance %.3f mm", mean);
  CHECK(mx <= 1.7, "largest neighbour distance error %.3f mm", mx);
  printf("    ic-charuco eye-to-hand: fx %.2f px (%.2f from OpenCV's), camera -> base t (%.2f, %.2f, %.2f) mm (%.2f mm from OpenCV's), "
         "%d flange-frame neighbours %.3f mm apart (largest error %.3f)\n", (double)R1.camera.fx, fabs((double)R1.camera.fx - 1352.03), (double)R1.t_cg[0],
         (double)R1.t_cg[1], (double)R1.t_cg[2], dt, n, mean, mx);
}

/* The view of a camera fixed in the cell of points fixed on the flange,
 * computed directly (X_c = R_cb^T (R_bg X_g + t_bg - t_cb)), against the
 * station frame acal_station_frame_mount() makes from the flange poses: what
 * the simulated static-camera cells render (acal-sim, acal-robotsim, acald). */
static void test_station_frame_mount(void) {
  sim_config c;
  sim_config_default(&c);
  c.points = 6;
  c.mount = ACAL_MOUNT_EYE_TO_HAND;
  char err[200];
  CHECK(sim_generate(&c, &P, &T, err, sizeof err) == 0, "sim: %s", err);
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  for (int j = 0; j < P.num_stations; j += 5) {
    acal_real R[9], t[3];
    if (acal_problem_pose(&P, j, R, t)) { CHECK(0, "pose %d", j); return; }
    acal_station_frame f, g;
    acal_station_frame_mount(ACAL_MOUNT_EYE_TO_HAND, T.R_cg, T.t_cg, R0, t0, R, t, &f);
    for (int i = 0; i < c.points; i++) {
      acal_real Xg[3], Xb[3], d[3], want[3], got[3];
      CHECK(acal_point_user_frame(&P, NULL, &T, i, Xg, NULL) == ACAL_OK, "point %d in the flange frame", i);
      acal_mat3_vec(R, Xg, Xb);
      for (int k = 0; k < 3; k++) d[k] = Xb[k] + t[k] - T.t_cg[k];
      acal_mat3_tvec(T.R_cg, d, want);
      acal_mat3_vec(f.W, T.X[i], got);
      for (int k = 0; k < 3; k++) CHECK(fabs((double)(got[k] + f.b[k] - want[k])) <= TOL(1e-9, 2e-3), "station %d point %d axis %d: %g, want %g", j, i, k, (double)(got[k] + f.b[k]), (double)want[k]);
    }
    /* eye-in-hand: acal_station_frame_at itself */
    acal_station_frame_mount(ACAL_MOUNT_EYE_IN_HAND, T.R_cg, T.t_cg, R0, t0, R, t, &f);
    acal_station_frame_at(T.R_cg, T.t_cg, R0, t0, R, t, &g);
    CHECK(!memcmp(&f, &g, sizeof f), "eye-in-hand station %d: acal_station_frame_at's frame", j);
  }
}

int main(int argc, char **argv) {
  static const test_case t[] = {
      {"mount_line", test_mount_line},
      {"dual_equivalence", test_dual_equivalence},
      {"user_frame_sigma", test_user_frame_sigma},
      {"real_eye_to_hand", test_real_eye_to_hand},
      {"station_frame_mount", test_station_frame_mount},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "mount-float" : "mount-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
