/* SPDX-License-Identifier: Apache-2.0 */
/* The start for any motions: the closed-form start from any group of pure
 * translations, the start from rotated stations, the start from a guess; on
 * simulated cells and the real data sets. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "common.h"
#include "sim.h"

#define R2D ACAL_RAD2DEG

static acal_problem P, Q;
static acal_workspace WS;
static acal_result A, B;

/* Q = P with station j renumbered perm[j] (perm[j] < 0: dropped). */
static void permute(const acal_problem *p, acal_problem *q, const int *perm) {
  acal_problem_init(q, ACAL_ABI);
  acal_problem_set_image(q, p->width, p->height);
  for (int j = 0; j < p->num_stations; j++)
    if (p->stations[j].has_pose && perm[j] >= 0) {
      acal_real R[9], t[3];
      acal_problem_pose(p, j, R, t);
      acal_problem_add_pose_matrix(q, perm[j], R, t);
    }
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    if (perm[o->station] >= 0) acal_problem_add_obs(q, perm[o->station], o->point, o->u, o->v);
  }
  acal_status st = acal_problem_finish(q);
  CHECK(st == ACAL_OK, "permuted problem: %s", acal_strerror(st));
}

static double rot_err(const acal_real A_[9], const acal_real B_[9]) {
  acal_real D[9];
  acal_mat3_tmul(A_, B_, D);
  return acal_rot_angle(D);
}

/* Largest relative difference between a (points in <c0> of p) and b (points
 * in the camera frame of p's station s): camera, hand-eye, points. */
static double compare_in_frame(const acal_problem *p, const acal_result *a, const acal_result *b, int s) {
  double e = 0, x;
  const acal_real *ca = &a->camera.u0, *cb = &b->camera.u0;
  for (int k = 0; k < 4; k++) { x = fabs((double)ca[k] - (double)cb[k]) / fabs((double)ca[k]); if (x > e) e = x; }
  x = rot_err(a->R_cg, b->R_cg); if (x > e) e = x;
  double tn = acal_vec3_norm(a->t_cg);
  for (int k = 0; k < 3; k++) { x = fabs((double)a->t_cg[k] - (double)b->t_cg[k]) / tn; if (x > e) e = x; }
  acal_station_frame f;
  acal_station_frame_make(a->R_cg, a->t_cg, p->stations[s].R_g0j, p->stations[s].t_g0j, &f);
  for (int i = 0; i < a->num_points; i++) {
    acal_real Y[3];
    acal_mat3_vec(f.W, a->X[i], Y);
    for (int k = 0; k < 3; k++) Y[k] += f.b[k];
    double n = acal_vec3_norm(Y);
    for (int k = 0; k < 3; k++) { x = fabs((double)Y[k] - (double)b->X[i][k]) / n; if (x > e) e = x; }
  }
  return e;
}

static void tight(acal_options *o) {
  acal_options_default(o);
  o->step_sigma_tolerance = (acal_real)TOL(1e-5, 1e-3);
  o->max_iterations = 100;
}

/* rwhe-kuka1 with station 11 (a compound motion) as station 0: the start
 * takes the 13 pure translations of each other as its reference group, and
 * the result, mapped into the original frame, is the original's. */
static void test_any_reference_group(void) {
  if (check_load_real("rwhe-kuka1/session.acal", &P)) return;
  acal_options o;
  tight(&o);
  acal_status st = acal_calibrate(&P, &o, &WS, &A);
  CHECK(st == ACAL_OK, "original: %s", acal_strerror(st));
  int perm[ACAL_MAX_STATIONS];
  for (int j = 0; j < P.num_stations; j++) perm[j] = j;
  perm[0] = 11; perm[11] = 0;
  permute(&P, &Q, perm);
  st = acal_calibrate(&Q, &o, &WS, &B);
  CHECK(st == ACAL_OK, "station 11 first: %s", acal_strerror(st));
  if (st) return;
  CHECK(B.summary.start_used == ACAL_START_CLOSED_FORM, "start used %d", B.summary.start_used);
  int r = B.summary.reference_station, old = r == 0 ? 11 : r == 11 ? 0 : r;
  CHECK(old <= 10 || old == 24 || old == 25, "reference station %d (old %d) is not in the translation group", r, old);
  CHECK(B.summary.translations == 12, "%d translations in the reference group", B.summary.translations);
  double e = compare_in_frame(&P, &A, &B, 11);
  CHECK(e <= TOL(1e-6, 1e-3), "station 11 first against the original: %.3g relative", e);
  printf("    kuka, station 11 first: reference %d, %d translations, %d iterations; %.2e relative to the original\n",
         B.summary.reference_station, B.summary.translations, B.summary.iterations, e);
}

static void gen(sim_config *c, acal_problem *p, acal_result *truth) {
  char err[200];
  int rc = sim_generate(c, p, truth, err, sizeof err);
  CHECK(rc == 0, "sim: %s", err);
}

static acal_result TRUTH;

/* The same optimum: costs within 1e-6 relative, or within twice the
 * refinement's cost resolution 2 sqrt(n cost) eps size (lib/refine.c): each
 * of the two refinements compared may stop up to one resolution from the
 * optimum; it matters in float only, 3e-4 to 6e-4 relative a resolution on
 * the simulated cells (as acal-mc --start). */
static double same_optimum_tol(const acal_problem *p, const acal_result *from_truth) {
  double n = from_truth->summary.equations, c = (double)from_truth->summary.final_cost;
  double r = 4 * sqrt(n * c) * (double)ACAL_EPS * (double)(p->width > p->height ? p->width : p->height) / c;
  return r > 1e-6 ? r : 1e-6;
}

/* Calibrate P into A, refine from the truth into B with the same options,
 * and give the relative difference of their costs. */
static acal_status start_and_truth(const acal_options *o, double *d) {
  acal_status st = acal_calibrate(&P, o, &WS, &A);
  if (st != ACAL_OK) return st;
  B = TRUTH;
  B.model = o->model;
  st = acal_refine(&P, o, &WS, &B);
  CHECK(st == ACAL_OK, "from the truth: %s", acal_strerror(st));
  *d = fabs((double)A.summary.final_cost - (double)B.summary.final_cost) / (double)B.summary.final_cost;
  return ACAL_OK;
}

/* Every station rotated (acal-sim --motions rotated), 20 points, M1, 0.5 px
 * and robot noise: the start from rotated stations, and the refinement
 * reaches the optimum that a refinement started from the truth reaches
 * (seeds 25 and 36: the float refinement used to stop 1.8e-3 above it). */
static void test_rotated_sim(void) {
  static const int seed[] = {100, 101, 102, 103, 104, 105, 25, 36};
  const int seeds = (int)(sizeof seed / sizeof seed[0]);
  int ok = 0, same = 0;
  double worst = 0;
  for (int s = 0; s < seeds; s++) {
    sim_config c;
    sim_config_default(&c);
    c.motions = SIM_ROTATED; c.points = 20; c.model = ACAL_MODEL_RADIAL; c.seed = (uint64_t)seed[s];
    gen(&c, &P, &TRUTH);
    acal_options o;
    tight(&o);
    o.model = ACAL_MODEL_RADIAL;
    double d;
    acal_status st = start_and_truth(&o, &d);
    if (st != ACAL_OK) { CHECK(0, "seed %d: %s", (int)c.seed, acal_strerror(st)); continue; }
    ok += A.summary.start_used == ACAL_START_ROTATED;
    if (d > worst) worst = d;
    same += d <= same_optimum_tol(&P, &B);
    if (d > same_optimum_tol(&P, &B))
      printf("    seed %d: cost %.8g (%d iterations, %s) against %.8g from the truth (%d, %s)\n", (int)c.seed,
             (double)A.summary.final_cost, A.summary.iterations, acal_stop_name(A.summary.stop), (double)B.summary.final_cost,
             B.summary.iterations, acal_stop_name(B.summary.stop));
  }
  CHECK(ok == seeds, "%d of %d started from rotated stations", ok, seeds);
  CHECK(same == seeds, "%d of %d reached the optimum of the refinement from the truth (worst %.3g relative)", same, seeds, worst);
  printf("    rotated stations, %d seeds: %d started, %d at the truth's optimum (cost within %.2g relative)\n", seeds, ok, same, worst);
}

/* The static-camera cell (eye-to-hand) with every station rotated, 12
 * points, M1, 0.3 px and robot noise: the points cover a small part of the
 * view, where the two-view route fails (seeds 1-3 did before the affine
 * route); the start reaches the optimum of the refinement from the truth. */
static void test_rotated_e2h(void) {
  static const int seed[] = {1, 2, 3, 24, 46};
  const int seeds = (int)(sizeof seed / sizeof seed[0]);
  int ok = 0, same = 0;
  double worst = 0, fmax = 0;
  for (int s = 0; s < seeds; s++) {
    sim_config c;
    sim_config_static_camera(&c);
    c.motions = SIM_ROTATED; c.seed = (uint64_t)seed[s];
    gen(&c, &P, &TRUTH);
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_RADIAL;
    double d;
    acal_status st = start_and_truth(&o, &d);
    if (st != ACAL_OK) { CHECK(0, "seed %d: %s", seed[s], acal_strerror(st)); continue; }
    ok += A.summary.start_used == ACAL_START_ROTATED;
    /* the start's focal length (the affine route's) within 15% of the truth's 1200 px */
    double fe = fabs((double)A.summary.start_focal_px / (double)TRUTH.camera.fx - 1);
    if (fe > fmax) fmax = fe;
    if (d > worst) worst = d;
    same += d <= same_optimum_tol(&P, &B);
  }
  CHECK(ok == seeds, "%d of %d started from rotated stations", ok, seeds);
  CHECK(same == seeds, "%d of %d reached the optimum of the refinement from the truth (worst %.3g relative)", same, seeds, worst);
  CHECK(fmax <= 0.15, "the start's focal length %.1f%% off", 100 * fmax);
  printf("    static camera, rotated stations, %d seeds: %d started, %d at the truth's optimum (cost within %.2g relative); "
         "start focal length within %.1f%%\n", seeds, ok, same, worst, 100 * fmax);
}

static int keep_z_rotation(const acal_station *s) {
  acal_real w[3];
  acal_rot_to_axis_angle(s->R_g0j, w);
  return fabs((double)w[0]) < 1e-9 && fabs((double)w[1]) < 1e-9;
}

/* Each way the start from rotated stations fails, with its figures. */
static void test_rotated_failures(void) {
  sim_config c;
  sim_config_default(&c);
  c.motions = SIM_ROTATED; c.points = 6; c.seed = 3;
  gen(&c, &P, &TRUTH);
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_start_rotated(&P, &o, &WS, &A);
  CHECK(st == ACAL_ERR_START_FEW_COMMON_POINTS, "6 points: %s", acal_strerror(st));
  CHECK(A.summary.start_common_points == 6, "common points %d", A.summary.start_common_points);
  st = acal_calibrate(&P, &o, &WS, &A); /* the closed form's reason, with the figures */
  CHECK(st == ACAL_ERR_FEW_TRANSLATIONS, "6 points, calibrate: %s", acal_strerror(st));
  CHECK(A.summary.start_common_points == 6, "common points %d after calibrate", A.summary.start_common_points);

  c.points = 20; c.cap_deg = 1;
  gen(&c, &P, &TRUTH);
  st = acal_calibrate(&P, &o, &WS, &A);
  CHECK(st == ACAL_ERR_START_ROTATIONS_SMALL, "cap 1 deg: %s", acal_strerror(st));
  CHECK(A.summary.start_rotation_deg > 0.5 && A.summary.start_rotation_deg < 5, "largest rotation %.2f deg",
        (double)A.summary.start_rotation_deg);
  double small = A.summary.start_rotation_deg;

  /* rotations about the gripper z axis only */
  c.motions = SIM_INITIAL; c.cap_deg = 15;
  gen(&c, &P, &TRUTH);
  int perm[ACAL_MAX_STATIONS];
  for (int j = 0; j < P.num_stations; j++) perm[j] = (j == 0 || keep_z_rotation(&P.stations[j])) ? j : -1;
  permute(&P, &Q, perm);
  st = acal_start_rotated(&Q, &o, &WS, &A);
  CHECK(st == ACAL_ERR_START_AXES_PARALLEL, "z rotations only: %s", acal_strerror(st));
  CHECK(A.summary.start_axis_spread_deg < 3, "axis spread %.2f deg", (double)A.summary.start_axis_spread_deg);
  double spread = A.summary.start_axis_spread_deg;

  /* point ids shuffled at every station: no consistent camera motion */
  c.motions = SIM_ROTATED;
  gen(&c, &P, &TRUTH);
  sim_rng rng;
  sim_rng_seed(&rng, 9);
  for (int k = 0; k < P.num_obs; k++) { /* swap the pixels of random pairs of a station's observations */
    int m = k + (int)(sim_uniform(&rng) * 6);
    if (m < P.num_obs && P.obs[m].station == P.obs[k].station && P.obs[k].station != 0) {
      acal_real u = P.obs[k].u, v = P.obs[k].v;
      P.obs[k].u = P.obs[m].u; P.obs[k].v = P.obs[m].v;
      P.obs[m].u = u; P.obs[m].v = v;
    }
  }
  st = acal_start_rotated(&P, &o, &WS, &A);
  CHECK(st == ACAL_ERR_START_INCONSISTENT, "shuffled ids: %s", acal_strerror(st));
  printf("    6 points: common %d; cap 1 deg: largest rotation %.2f deg; z only: spread %.2f deg; shuffled: %d agree\n",
         6, small, spread, A.summary.start_agreeing);
}

/* The station-clustered z-score of each global: (a - b) / sigma_b. */
static double worst_z(const acal_result *a, const acal_result *b, const char **which) {
  static const char *names[13] = {"u0", "v0", "fx", "fy", "k1", "p1", "p2", "alpha", "beta", "gamma", "t_x", "t_y", "t_z"};
  double z = 0;
  for (int k = 0; k < 13; k++) {
    double d, s;
    if (k < 7) { d = (&a->camera.u0)[k] - (&b->camera.u0)[k]; s = b->sigma_camera[k]; }
    else if (k < 10) { d = a->rpy[k - 7] - b->rpy[k - 7]; s = b->sigma_rpy[k - 7]; }
    else { d = a->t_cg[k - 10] - b->t_cg[k - 10]; s = b->sigma_t[k - 10]; }
    if (s > 0 && fabs(d) / s > z) { z = fabs(d) / s; *which = names[k]; }
  }
  return z;
}

/* The joint distance of a from b in b's covariance of the globals,
 * d^T C^-1 d over the *n globals b estimates (the rotation as b's body
 * increment, log(R_b^T R_a)).  The worst single z of 13 alone is a weak
 * test: under correct sigmas it exceeds 2.34 in about one case in five. */
static double joint_chi2(const acal_result *a, const acal_result *b, int *n) {
  double d[ACAL_NUM_GLOBAL], C[ACAL_NUM_GLOBAL][ACAL_NUM_GLOBAL + 1];
  int idx[ACAL_NUM_GLOBAL];
  acal_real Rd[9], w[3];
  acal_mat3_tmul(b->R_cg, a->R_cg, Rd);
  acal_rot_to_axis_angle(Rd, w);
  int m = 0;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    if (!(b->cov_global[k * ACAL_NUM_GLOBAL + k] > 0)) continue;
    idx[m] = k;
    d[m] = k < ACAL_NUM_CAMERA ? (&a->camera.u0)[k] - (&b->camera.u0)[k]
           : k < ACAL_P_T1     ? w[k - ACAL_P_W1]
                               : a->t_cg[k - ACAL_P_T1] - b->t_cg[k - ACAL_P_T1];
    m++;
  }
  for (int i = 0; i < m; i++) { /* in units of the sigmas: the scales span 1e-16 to 1e3 */
    double si = sqrt(b->cov_global[idx[i] * ACAL_NUM_GLOBAL + idx[i]]);
    for (int j = 0; j < m; j++)
      C[i][j] = b->cov_global[idx[i] * ACAL_NUM_GLOBAL + idx[j]] / (si * sqrt(b->cov_global[idx[j] * ACAL_NUM_GLOBAL + idx[j]]));
    d[i] /= si;
    C[i][m] = d[i];
  }
  for (int i = 0; i < m; i++) /* C x = d by elimination (C is positive definite) */
    for (int r = i + 1; r < m; r++) {
      double f = C[r][i] / C[i][i];
      for (int c = i; c <= m; c++) C[r][c] -= f * C[i][c];
    }
  double x[ACAL_NUM_GLOBAL], chi2 = 0;
  for (int i = m - 1; i >= 0; i--) {
    double v = C[i][m];
    for (int c = i + 1; c < m; c++) v -= C[i][c] * x[c];
    x[i] = v / C[i][i];
    chi2 += d[i] * x[i];
  }
  *n = m;
  return chi2;
}

static const int kuka_group[13] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 24, 25};

/* rwhe-kuka1 with its pure translations removed (station 0 kept of the
 * group): the start from rotated stations, and the result agrees with the
 * full calibration within its station-clustered sigmas. */
static void test_real_kuka_rotated(void) {
  if (check_load_real("rwhe-kuka1/session.acal", &P)) return;
  acal_options o;
  tight(&o);
  o.station_robust_sigma = 1;
  acal_status st = acal_calibrate(&P, &o, &WS, &A);
  CHECK(st == ACAL_OK, "full: %s", acal_strerror(st));
  int perm[ACAL_MAX_STATIONS];
  for (int j = 0; j < P.num_stations; j++) perm[j] = j;
  for (int k = 1; k < 13; k++) perm[kuka_group[k]] = -1;
  permute(&P, &Q, perm);
  st = acal_calibrate(&Q, &o, &WS, &B);
  CHECK(st == ACAL_OK, "without the translations: %s", acal_strerror(st));
  if (st) return;
  CHECK(B.summary.start_used == ACAL_START_ROTATED, "start used %d", B.summary.start_used);
  const char *w = "";
  double z = worst_z(&A, &B, &w);
  CHECK(z <= 3, "full against the rotated-only calibration: %s off by %.2f station-clustered sigmas", w, z);
  /* Jointly: with a covariance estimated from G station clusters the
   * quadratic form is Hotelling's T^2, (G-1) n / (G-n) F(n, G-n), not
   * chi-square (whose 99% quantile, 27.7 for 13 globals, it exceeds) */
  int n = 0, G = WS.num_clusters;
  double t2 = joint_chi2(&A, &B, &n);
  CHECK(n >= 11 && G > n, "%d globals, %d stations in the joint test", n, G);
  if (G <= n) return;
  CHECK(t2 > 0, "the station-clustered covariance is not positive definite: T^2 %.1f", t2);
  double q95 = (double)(G - 1) * n / (G - n) * (double)acal_f_quantile((acal_real)0.95, (acal_real)n, (acal_real)(G - n));
  CHECK(t2 <= q95, "full against the rotated-only calibration: T^2 %.1f above Hotelling's 95%% quantile %.1f (%d globals, %d stations)", t2, q95, n, G);
  printf("    kuka without translations: %d stations, f start %.1f px, fx %.2f +- %.2f (full %.2f); worst %s at %.2f sigma;"
         " jointly T^2 %.1f, Hotelling's 95%% quantile %.1f (%d globals, %d stations; station-clustered sigmas from %s)\n",
         B.summary.translations + B.summary.compounds + 1, (double)B.summary.start_focal_px, (double)B.camera.fx,
         (double)B.sigma_camera[ACAL_P_FX], (double)A.camera.fx, w, z, t2, q95, n, G, WS.cluster_cr3 ? "CR3" : "the leverage correction");
}

/* Any order of the stations gives the same result, mapped into one frame. */
static void test_real_kuka_permutations(void) {
  static acal_problem R0;
  if (check_load_real("rwhe-kuka1/session.acal", &R0)) return;
  acal_options o;
  tight(&o);
  for (int set = 0; set < 2; set++) {
    int drop[ACAL_MAX_STATIONS] = {0};
    if (set) for (int k = 1; k < 13; k++) drop[kuka_group[k]] = 1;
    int perm[ACAL_MAX_STATIONS], n = 0;
    for (int j = 0; j < R0.num_stations; j++) perm[j] = drop[j] ? -1 : n++;
    permute(&R0, &P, perm); /* the set, numbered 0..n-1 */
    acal_status st = acal_calibrate(&P, &o, &WS, &A);
    CHECK(st == ACAL_OK, "set %d: %s", set, acal_strerror(st));
    if (st) return;
    for (int order = 0; order < 2; order++) {
      sim_rng rng;
      sim_rng_seed(&rng, 77 + (uint64_t)order);
      for (int j = 0; j < n; j++) perm[j] = order ? j : n - 1 - j;
      if (order)
        for (int j = n - 1; j > 0; j--) {
          int k = (int)(sim_uniform(&rng) * (j + 1)), t = perm[j];
          perm[j] = perm[k]; perm[k] = t;
        }
      permute(&P, &Q, perm);
      st = acal_calibrate(&Q, &o, &WS, &B);
      CHECK(st == ACAL_OK, "set %d order %d: %s", set, order, acal_strerror(st));
      if (st) continue;
      int first = 0;
      for (int j = 0; j < n; j++) if (perm[j] == 0) first = j;
      double e = compare_in_frame(&P, &A, &B, first);
      CHECK(e <= TOL(1e-6, 1e-3), "set %d order %d: %.3g relative", set, order, e);
      printf("    kuka %s, %s: start %s, %.2e relative to the original order\n", set ? "without translations" : "full",
             order ? "shuffled" : "reversed", B.summary.start_used == ACAL_START_ROTATED ? "rotated" : "closed form", e);
    }
  }
}

/* ic-charuco (a static camera) as its eye-in-hand dual: poses inverted, the
 * "hand-eye" is then camera -> base.  The reconstructed neighbouring ChArUco
 * corners (4 x 6 inner corners, ids row by row) are 36.195 mm apart. */
static void test_real_charuco(void) {
  const char *d = getenv("ACAL_DATA");
  char path[512], line[256];
  snprintf(path, sizeof path, "%s/ic-charuco/session.acal", d ? d : "../shared/data");
  FILE *f = fopen(path, "r");
  CHECK(f != NULL, "real data missing: %s", path);
  if (!f) return;
  acal_problem_init(&P, ACAL_ABI);
  int bad = 0;
  while (fgets(line, sizeof line, f)) {
    int j;
    double t[3], q[4];
    if (!strncmp(line, "mount", 5)) continue; /* the reader does not know it */
    if (sscanf(line, "pose %d %lf %lf %lf %lf %lf %lf %lf", &j, &t[0], &t[1], &t[2], &q[0], &q[1], &q[2], &q[3]) == 8) {
      acal_real qr[4] = {(acal_real)q[0], (acal_real)q[1], (acal_real)q[2], (acal_real)q[3]}, R[9], Ri[9], ti[3];
      acal_real tr[3] = {(acal_real)t[0], (acal_real)t[1], (acal_real)t[2]};
      acal_rot_from_quat(qr, R);
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) Ri[3 * a + b] = R[3 * b + a];
      acal_mat3_vec(Ri, tr, ti);
      for (int k = 0; k < 3; k++) ti[k] = -ti[k];
      bad += acal_problem_add_pose_matrix(&P, j, Ri, ti) != ACAL_OK;
      continue;
    }
    bad += acal_session_line(&P, line, strlen(line)) != ACAL_OK;
  }
  fclose(f);
  CHECK(bad == 0 && acal_problem_finish(&P) == ACAL_OK, "%d bad lines", bad);
  acal_options o;
  acal_options_default(&o);
  acal_status st = acal_calibrate(&P, &o, &WS, &A);
  CHECK(st == ACAL_OK, "ic-charuco: %s", acal_strerror(st));
  if (st) return;
  CHECK(A.summary.start_used == ACAL_START_ROTATED, "start used %d", A.summary.start_used);
  double mx;
  int n;
  double mean = check_grid_spacing((const acal_real(*)[3])A.X, 24, 4, 36.195, &mx, &n);
  CHECK(fabs(mean - 36.195) <= 0.01 * 36.195, "mean neighbour distance %.3f mm", mean);
  CHECK(mx <= 0.03 * 36.195, "largest neighbour-distance error %.3f mm", mx);
  printf("    ic-charuco (eye-in-hand dual): fx %.1f px, %d neighbours %.3f mm apart on average (largest error %.3f mm), "
         "camera -> base t (%.1f, %.1f, %.1f) mm\n", (double)A.camera.fx, n, mean, mx, (double)A.t_cg[0], (double)A.t_cg[1],
         (double)A.t_cg[2]);
}

/* The guess start: nominal values 3% off and a hand-eye 5 deg off. */
static void test_guess_start(void) {
  sim_config c;
  sim_config_default(&c);
  c.motions = SIM_ROTATED; c.points = 12; c.model = ACAL_MODEL_RADIAL; c.seed = 5;
  gen(&c, &P, &TRUTH);
  acal_options o;
  tight(&o);
  o.model = ACAL_MODEL_RADIAL;
  acal_status st = acal_calibrate(&P, &o, &WS, &A);
  CHECK(st == ACAL_OK, "auto: %s", acal_strerror(st));
  o.start = ACAL_START_GUESS;
  o.guess_camera = TRUTH.camera;
  o.guess_camera.fx *= (acal_real)1.03; o.guess_camera.fy *= (acal_real)0.97; o.guess_camera.k1 = 0;
  acal_real w[3] = {(acal_real)0.05, (acal_real)-0.06, (acal_real)0.03}, E[9];
  acal_rot_from_axis_angle(w, E);
  acal_mat3_mul(TRUTH.R_cg, E, o.guess_R_cg);
  for (int k = 0; k < 3; k++) o.guess_t_cg[k] = TRUTH.t_cg[k] + 10;
  st = acal_calibrate(&P, &o, &WS, &B);
  CHECK(st == ACAL_OK, "guess: %s", acal_strerror(st));
  CHECK(B.summary.start_used == ACAL_START_GUESS, "start used %d", B.summary.start_used);
  double d = fabs((double)A.summary.final_cost - (double)B.summary.final_cost) / (double)A.summary.final_cost;
  CHECK(d <= TOL(1e-6, 1e-4), "guess and rotated start: costs %.3g relative apart", d);
  o.guess_camera.fx = 0;
  CHECK(acal_calibrate(&P, &o, &WS, &B) == ACAL_ERR_ARGUMENT, "a guess without a focal length is refused");
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"any_reference_group", test_any_reference_group},
    {"rotated_sim", test_rotated_sim},
    {"rotated_e2h", test_rotated_e2h},
    {"rotated_failures", test_rotated_failures},
    {"real_kuka_rotated", test_real_kuka_rotated},
    {"real_kuka_permutations", test_real_kuka_permutations},
    {"real_charuco", test_real_charuco},
    {"guess_start", test_guess_start},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "start-float" : "start-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
