/* SPDX-License-Identifier: Apache-2.0 */
/* The start from a planar target (acal_start_target): simulated boards seen
 * from rotated stations of both mounts, stations that see too few of the
 * board, pure translations with one rotation, degenerate views, a
 * non-planar target; and the real ic-10x10 and ic-charuco boards. */
#include <math.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "sim.h"

#define D2R ACAL_DEG2RAD
enum { COLS = 8, ROWS = 6 };
static const double SPACING = 25;

static acal_problem P;
static acal_workspace WS;
static acal_result R, T; /* result, truth */

/* (R, t) = (A, a) (B, b) */
static void compose(const acal_real A[9], const acal_real a[3], const acal_real B[9], const acal_real b[3], acal_real Rc[9],
                    acal_real tc[3]) {
  acal_real Ab[3];
  acal_mat3_vec(A, b, Ab);
  acal_mat3_mul(A, B, Rc);
  acal_vec3_add(Ab, a, tc);
}

static void rpy_deg(double r, double p, double y, acal_real Rm[9]) {
  acal_real v[3] = {(acal_real)(r * D2R), (acal_real)(p * D2R), (acal_real)(y * D2R)};
  acal_rot_from_rpy(v, Rm);
}

/* A rotation by uniform [lo, hi] deg about a random axis. */
static void random_rotation(sim_rng *g, double lo, double hi, acal_real Rm[9]) {
  double a[3] = {sim_gauss(g), sim_gauss(g), sim_gauss(g)}, n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  double ang = (lo + (hi - lo) * sim_uniform(g)) * D2R;
  acal_real w[3] = {(acal_real)(a[0] / n * ang), (acal_real)(a[1] / n * ang), (acal_real)(a[2] / n * ang)};
  acal_rot_from_axis_angle(w, Rm);
}

typedef struct {
  int mount, stations;
  double rot_lo, rot_hi;    /* each view's rotation from facing the camera, deg */
  int groups;               /* > 0: the stations in this many orientations (pure translations within each) */
  int compounds;            /* with groups: the last this many stations rotated at random instead */
  int few_at;               /* >= 0: that station sees only 3 of the board */
  int same_view;            /* 1: every station at the same fronto-parallel pose */
  double bump;              /* > 0: the board's points off its plane by up to this, mm */
  double noise;             /* px */
  unsigned seed;
} sim_cell;

/* The board's pose in the camera at each station (X_c = R_P x + t_P) made
 * first, the robot's flange poses from it: eye-in-hand the camera at
 * T_bT P^-1 on the flange (T_gc from the truth's R_cg, t_cg), eye-to-hand
 * the board on the flange at T_gT seen by the camera at T_bc. */
static void simulate(const sim_cell *c) {
  sim_rng g;
  sim_rng_seed(&g, c->seed);
  memset(&T, 0, sizeof T);
  acal_camera *cam = &T.camera;
  cam->fx = 1000; cam->fy = 1006; cam->u0 = 652; cam->v0 = 471; cam->k1 = (acal_real)-3e-8;
  acal_real Rfix[9], tfix[3], Rgt[9], tgt[3] = {10, 20, 80};
  if (c->mount == ACAL_MOUNT_EYE_IN_HAND) {
    rpy_deg(2, -3, 88, T.R_cg);
    T.t_cg[0] = 40; T.t_cg[1] = -25; T.t_cg[2] = 110;
    rpy_deg(180, 0, 0, Rfix); /* the board in the base, facing up */
    tfix[0] = 600; tfix[1] = 100; tfix[2] = 0;
  } else {
    rpy_deg(-120, 5, 170, T.R_cg); /* camera -> base */
    T.t_cg[0] = -20; T.t_cg[1] = 1200; T.t_cg[2] = 300;
    rpy_deg(10, -5, 30, Rgt);
  }
  acal_rot_to_rpy(T.R_cg, T.rpy);
  acal_problem_init(&P, ACAL_ABI);
  acal_problem_set_image(&P, 1280, 960);
  acal_problem_set_mount(&P, c->mount);
  acal_problem_add_target(&P, 0, "board", 5);
  for (int i = 0; i < COLS * ROWS; i++) {
    double z = c->bump > 0 ? c->bump * ((i * 7) % 5 - 2) / 2 : 0;
    acal_real x[3] = {(acal_real)(i % COLS * SPACING), (acal_real)(i / COLS * SPACING), (acal_real)z};
    acal_problem_add_target_point(&P, 0, i, x);
  }
  const acal_real ctr[3] = {(acal_real)((COLS - 1) * SPACING / 2), (acal_real)((ROWS - 1) * SPACING / 2), 0};
  acal_real Rgroup[8][9];
  for (int k = 0; k < 8; k++) random_rotation(&g, c->rot_lo, c->rot_hi, Rgroup[k]);
  for (int j = 0; j < c->stations; j++) {
    acal_real RP[9], tP[3], Rc[3];
    if (c->same_view) acal_mat3_identity(RP);
    else if (c->groups > 0 && j < c->stations - c->compounds) acal_mat3_copy(Rgroup[j % c->groups], RP);
    else random_rotation(&g, c->rot_lo, c->rot_hi, RP);
    acal_mat3_vec(RP, ctr, Rc); /* about the board's centre, 550 mm ahead, shifted up to 60 mm */
    for (int a = 0; a < 3; a++)
      tP[a] = (acal_real)((a == 2 ? 550 : 0) + (c->same_view ? 0 : 120 * (sim_uniform(&g) - 0.5))) - Rc[a];
    if (j == 0) { acal_mat3_copy(RP, T.target[0].R); memcpy(T.target[0].t, tP, sizeof tP); T.target[0].scale = 1; }
    acal_real Ri[9], ti[3], Ra[9], ta[3], Rb[9], tb[3];
    acal_pose_invert(RP, tP, Ri, ti);
    if (c->mount == ACAL_MOUNT_EYE_IN_HAND) { /* T_bg = T_bT P^-1 T_gc^-1 */
      acal_real Rgi[9], tgi[3];
      acal_pose_invert(T.R_cg, T.t_cg, Rgi, tgi);
      compose(Rfix, tfix, Ri, ti, Ra, ta);
      compose(Ra, ta, Rgi, tgi, Rb, tb);
    } else { /* T_bg = T_bc P T_gT^-1 */
      acal_real Rgi[9], tgi[3];
      acal_pose_invert(Rgt, tgt, Rgi, tgi);
      compose(T.R_cg, T.t_cg, RP, tP, Ra, ta);
      compose(Ra, ta, Rgi, tgi, Rb, tb);
    }
    acal_problem_add_pose_matrix(&P, j, Rb, tb);
    acal_station_frame f;
    memcpy(f.W, RP, sizeof f.W);
    memcpy(f.b, tP, sizeof f.b);
    for (int i = 0; i < COLS * ROWS; i++) {
      if (j == c->few_at && i >= 3) break;
      acal_real u, v;
      if (acal_project_pixel(cam, &f, P.tpoint[i], &u, &v)) continue;
      u += (acal_real)(c->noise * sim_gauss(&g));
      v += (acal_real)(c->noise * sim_gauss(&g));
      acal_status st = acal_problem_add_obs(&P, j, i, u, v);
      CHECK(st == ACAL_OK, "obs %d %d at (%g, %g): %s", j, i, (double)u, (double)v, acal_strerror(st));
    }
  }
  acal_status st = acal_problem_finish(&P);
  CHECK(st == ACAL_OK, "simulated problem: %s", acal_strerror(st));
}

static double rot_err_deg(const acal_real A[9], const acal_real B[9]) {
  acal_real D[9];
  acal_mat3_tmul(A, B, D);
  return (double)acal_rot_angle(D) * ACAL_RAD2DEG;
}

/* The start near the truth: intrinsics within rel, hand-eye within mm, deg. */
static void check_start(const char *what, double rel, double mm, double deg) {
  const acal_camera *a = &R.camera, *b = &T.camera;
  CHECK(R.summary.start_used == ACAL_START_TARGET, "%s: start used %d", what, R.summary.start_used);
  CHECK(fabs(a->fx / b->fx - 1) <= rel && fabs(a->fy / b->fy - 1) <= rel, "%s: fx %g fy %g (true %g %g)", what,
        (double)a->fx, (double)a->fy, (double)b->fx, (double)b->fy);
  CHECK(fabs(a->u0 - b->u0) <= rel * b->fx && fabs(a->v0 - b->v0) <= rel * b->fx, "%s: u0 %g v0 %g (true %g %g)", what,
        (double)a->u0, (double)a->v0, (double)b->u0, (double)b->v0);
  CHECK(fabs(R.summary.start_focal_px / b->fx - 1) <= 2 * rel, "%s: Zhang's fx %g", what, (double)R.summary.start_focal_px);
  acal_real d[3];
  acal_vec3_sub(R.t_cg, T.t_cg, d);
  CHECK(acal_vec3_norm(d) <= mm, "%s: t_cg off by %g mm", what, (double)acal_vec3_norm(d));
  CHECK(rot_err_deg(R.R_cg, T.R_cg) <= deg, "%s: R_cg off by %g deg", what, rot_err_deg(R.R_cg, T.R_cg));
  CHECK(R.num_targets == 1 && R.target[0].used, "%s: the target's pose is set", what);
  acal_vec3_sub(R.target[0].t, T.target[0].t, d);
  CHECK(acal_vec3_norm(d) <= 2 * mm, "%s: target off by %g mm", what, (double)acal_vec3_norm(d));
}

/* The calibration's camera and hand-eye within 4 sigma of the truth. */
static void check_calibrated(const char *what) {
  const acal_real *e = &R.camera.u0, *t = &T.camera.u0;
  for (int k = 0; k < 4; k++)
    CHECK(fabs((double)e[k] - (double)t[k]) <= 4 * (double)R.sigma_camera[k], "%s: camera %d: %g vs %g (sigma %g)", what, k,
          (double)e[k], (double)t[k], (double)R.sigma_camera[k]);
  for (int k = 0; k < 3; k++) {
    double dr = remainder((double)R.rpy[k] - (double)T.rpy[k], 2 * 3.14159265358979323846);
    CHECK(fabs(dr) <= 4 * (double)R.sigma_rpy[k], "%s: rpy %d off by %g deg (sigma %g)", what, k, dr / D2R,
          (double)R.sigma_rpy[k] / D2R);
    CHECK(fabs((double)R.t_cg[k] - (double)T.t_cg[k]) <= 4 * (double)R.sigma_t[k], "%s: t %d: %g vs %g (sigma %g)", what, k,
          (double)R.t_cg[k], (double)T.t_cg[k], (double)R.sigma_t[k]);
  }
}

static void run_cell(const char *what, const sim_cell *c) {
  simulate(c);
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_start_target(&P, &o, &WS, &R);
  CHECK(st == ACAL_OK, "%s: start: %s", what, acal_strerror(st));
  if (st == ACAL_OK) check_start(what, 0.03, 3, 0.5);
  st = acal_calibrate(&P, &o, &WS, &R); /* AUTO takes the target start */
  CHECK(st == ACAL_OK, "%s: calibrate: %s", what, acal_strerror(st));
  CHECK(R.summary.start_used == ACAL_START_TARGET, "%s: AUTO used start %d", what, R.summary.start_used);
  if (st == ACAL_OK) check_calibrated(what);
}

static void test_sim_eye_in_hand(void) {
  sim_cell c = {ACAL_MOUNT_EYE_IN_HAND, 16, 10, 30, 0, 0, -1, 0, 0, 0.2, 11};
  run_cell("eye-in-hand", &c);
}

static void test_sim_eye_to_hand(void) {
  sim_cell c = {ACAL_MOUNT_EYE_TO_HAND, 14, 10, 30, 0, 0, -1, 0, 0, 0.2, 12};
  run_cell("eye-to-hand", &c);
  c.stations = 20; c.seed = 13;
  run_cell("eye-to-hand, 20 stations", &c);
}

/* A station that sees 3 points of the board has no homography: the start
 * skips it, the refinement uses its observations. */
static void test_few_points_skipped(void) {
  sim_cell c = {ACAL_MOUNT_EYE_IN_HAND, 12, 10, 30, 0, 0, 4, 0, 0, 0.2, 14};
  run_cell("a station with 3 points", &c);
  CHECK(R.summary.start_pairs == 11, "views used %d, expected 11", R.summary.start_pairs);
  c.few_at = 0; /* station 0 itself: the target's pose through the chain */
  run_cell("station 0 with 3 points", &c);
  CHECK(R.summary.reference_station != 0, "reference station %d", R.summary.reference_station);
}

/* Pure translations: with one orientation the views fix no intrinsics
 * (parallel planes; named, no NaN) and AUTO, whose free-point starts need a
 * rotation too, says so; with a few rotated stations beside them (the
 * paper's recording) the target start works.  With two orientations every
 * rotated pair turns about one axis: the translations' directions fix R_cg,
 * but t_cg along that axis is not determined (by any data of such motions). */
static void test_translations(void) {
  sim_cell c = {ACAL_MOUNT_EYE_IN_HAND, 10, 15, 25, 1, 0, -1, 0, 0, 0.2, 15};
  simulate(&c);
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_start_target(&P, &o, &WS, &R);
  CHECK(st == ACAL_ERR_TARGET_VIEWS, "pure translations: %s", acal_strerror(st));
  st = acal_calibrate(&P, &o, &WS, &R);
  CHECK(st == ACAL_ERR_TARGET_VIEWS, "pure translations, AUTO: %s", acal_strerror(st));
  c.stations = 12; c.compounds = 3;
  run_cell("9 translations and 3 compounds", &c);
  c.groups = 2; c.compounds = 0;
  simulate(&c);
  st = acal_start_target(&P, &o, &WS, &R);
  CHECK(st == ACAL_ERR_ROTATION_AXES, "two orientations: %s", acal_strerror(st));
  CHECK(rot_err_deg(R.R_cg, T.R_cg) <= 2, "two orientations: R_cg off by %g deg", rot_err_deg(R.R_cg, T.R_cg));
}

/* Two identical fronto-parallel views fix no intrinsics. */
static void test_degenerate_views(void) {
  sim_cell c = {ACAL_MOUNT_EYE_IN_HAND, 2, 0, 0, 0, 0, -1, 1, 0, 0.2, 16};
  simulate(&c);
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_start_target(&P, &o, &WS, &R);
  CHECK(st == ACAL_ERR_TARGET_VIEWS, "alike views: %s", acal_strerror(st));
  o.start = ACAL_START_TARGET;
  st = acal_calibrate(&P, &o, &WS, &R);
  CHECK(st == ACAL_ERR_TARGET_VIEWS, "alike views, calibrate: %s", acal_strerror(st));
  c.noise = 0;
  simulate(&c);
  st = acal_start_target(&P, &o, &WS, &R);
  CHECK(st == ACAL_ERR_TARGET_VIEWS, "alike exact views: %s", acal_strerror(st));
}

/* A board off its plane by 5 mm: refused by this start, AUTO falls back. */
static void test_not_planar(void) {
  sim_cell c = {ACAL_MOUNT_EYE_IN_HAND, 12, 10, 30, 0, 0, -1, 0, 5, 0.2, 17};
  simulate(&c);
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_start_target(&P, &o, &WS, &R);
  CHECK(st == ACAL_ERR_TARGET_NOT_PLANAR, "bumpy board: %s", acal_strerror(st));
  st = acal_calibrate(&P, &o, &WS, &R);
  /* the rotated start's result, or where it fails too the target start's reason */
  CHECK(st == ACAL_OK ? R.summary.start_used == ACAL_START_ROTATED : st == ACAL_ERR_TARGET_NOT_PLANAR, "AUTO: %s, start %d",
        acal_strerror(st), R.summary.start_used);
}

/* A real session with its board declared: target 0, point i at xy[i]. */
static int load_board(const char *rel, int n, int cols, double spacing, int flip_rows) {
  if (check_load_real(rel, &P)) return -1;
  acal_status st = acal_problem_add_target(&P, 0, "board", 5);
  for (int i = 0; i < n && st == ACAL_OK; i++) {
    int r = i / cols, c = i % cols;
    acal_real x[3] = {(acal_real)(c * spacing), (acal_real)((flip_rows ? (n / cols - 1 - r) : r) * spacing), 0};
    st = acal_problem_add_target_point(&P, 0, i, x);
  }
  if (st == ACAL_OK) st = acal_problem_finish(&P);
  CHECK(st == ACAL_OK, "%s with its board: %s", rel, acal_strerror(st));
  return st == ACAL_OK ? 0 : -1;
}

/* ic-10x10: 10 x 10 dots, 25.4 mm nominal (README: a print scaled to
 * 95-98 %), id r*10 + c at (c, 9 - r) s; OpenCV's calibrateCamera: fx
 * 542.4 px. */
static void test_real_ic10x10(void) {
  if (load_board("ic-10x10/session.acal", 100, 10, 25.4, 1)) return;
  acal_options o;
  acal_options_default(&o);
  o.start = ACAL_START_TARGET;
  o.target_scale_free = 1;
  acal_status st = acal_calibrate(&P, &o, &WS, &R);
  CHECK(st == ACAL_OK, "ic-10x10: %s", acal_strerror(st));
  printf("    ic-10x10 (scale free): start fx %.2f; fx %.2f fy %.2f u0 %.2f v0 %.2f, t_cg %.2f %.2f %.2f mm, scale %.4f, rms %.4f px\n",
         (double)R.summary.start_focal_px, (double)R.camera.fx, (double)R.camera.fy, (double)R.camera.u0,
         (double)R.camera.v0, (double)R.t_cg[0], (double)R.t_cg[1], (double)R.t_cg[2], (double)R.target[0].scale,
         (double)R.summary.rms_px);
  CHECK(fabs(R.summary.start_focal_px / 542.4 - 1) <= 0.05, "Zhang's fx %g vs OpenCV's 542.4", (double)R.summary.start_focal_px);
  CHECK(fabs(R.camera.fx / 542.4 - 1) <= 0.05, "fx %g vs OpenCV's 542.4", (double)R.camera.fx);
  CHECK(R.summary.rms_px < 0.6, "rms %g px", (double)R.summary.rms_px);
  CHECK(R.target[0].scale > 0.93 && R.target[0].scale < 1, "scale %g (README: 0.95-0.98)", (double)R.target[0].scale);
  o.target_scale_free = 0;
  st = acal_calibrate(&P, &o, &WS, &R);
  CHECK(st == ACAL_OK, "ic-10x10, scale fixed: %s", acal_strerror(st));
  printf("    ic-10x10 (25.4 mm): fx %.2f, t_cg %.2f %.2f %.2f mm, rms %.4f px\n", (double)R.camera.fx, (double)R.t_cg[0],
         (double)R.t_cg[1], (double)R.t_cg[2], (double)R.summary.rms_px);
  CHECK(fabs(R.camera.fx / 542.4 - 1) <= 0.05, "fx %g vs OpenCV's 542.4", (double)R.camera.fx);
}

/* ic-charuco (eye-to-hand): 5 x 7 squares of 36.195 mm, corner id r*4 + c.
 * OpenCV's calibrateCamera: fx 1359.7; calibrateHandEye (PARK), camera ->
 * base: t = (-18.4, 1263.7, 290.0) mm. */
static void test_real_charuco(void) {
  if (load_board("ic-charuco/session.acal", 24, 4, 36.195, 0)) return;
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_calibrate(&P, &o, &WS, &R);
  CHECK(st == ACAL_OK, "ic-charuco: %s", acal_strerror(st));
  CHECK(R.summary.start_used == ACAL_START_TARGET, "AUTO used start %d", R.summary.start_used);
  printf("    ic-charuco: start fx %.2f; fx %.2f fy %.2f u0 %.2f v0 %.2f, t_cg %.2f %.2f %.2f mm, rms %.4f px\n",
         (double)R.summary.start_focal_px, (double)R.camera.fx, (double)R.camera.fy, (double)R.camera.u0,
         (double)R.camera.v0, (double)R.t_cg[0], (double)R.t_cg[1], (double)R.t_cg[2], (double)R.summary.rms_px);
  CHECK(fabs(R.camera.fx / 1359.7 - 1) <= 0.03, "fx %g vs OpenCV's 1359.7", (double)R.camera.fx);
  const double ref[3] = {-18.4, 1263.7, 290.0};
  double d = 0;
  for (int k = 0; k < 3; k++) d += ((double)R.t_cg[k] - ref[k]) * ((double)R.t_cg[k] - ref[k]);
  CHECK(sqrt(d) <= 15, "t_cg %g mm from OpenCV's PARK", sqrt(d));
  CHECK(R.summary.rms_px < 1, "rms %g px", (double)R.summary.rms_px);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"sim_eye_in_hand", test_sim_eye_in_hand},
    {"sim_eye_to_hand", test_sim_eye_to_hand},
    {"few_points_skipped", test_few_points_skipped},
    {"translations", test_translations},
    {"degenerate_views", test_degenerate_views},
    {"not_planar", test_not_planar},
    {"real_ic10x10", test_real_ic10x10},
    {"real_charuco", test_real_charuco},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "target-float" : "target-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
