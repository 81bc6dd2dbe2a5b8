/* SPDX-License-Identifier: Apache-2.0 */
/* Each station tested against its robot pose (stations.h). */
#include "stations.h"
#include <math.h>
#include <string.h>
#include "common.h"
#include "xval.h"

static acal_real Xu[ACAL_MAX_POINTS][3];
static uint8_t known[ACAL_MAX_POINTS];
/* p's observations by station: st_obs[st_first[s] .. st_first[s + 1]) */
static int st_first[ACAL_MAX_STATIONS + 1], st_obs[ACAL_MAX_OBS];
/* each station's fitted correction, its (J^T J)^-1 and its covariance C (test_stations()) */
static double fit_xi[ACAL_MAX_STATIONS][6], fit_Ni[ACAL_MAX_STATIONS][36], fit_C[ACAL_MAX_STATIONS][36];
static acal_problem shifted;
static acal_workspace ws_shift;
static acal_result res_shift;

/* stations.h */
void tool_flange_corrected(const acal_real R[9], const acal_real t[3], const double xi[6], acal_real Rp[9], acal_real tp[3]) {
  acal_real w[3] = {(acal_real)xi[3], (acal_real)xi[4], (acal_real)xi[5]}, E[9], d[3] = {(acal_real)xi[0], (acal_real)xi[1], (acal_real)xi[2]}, u[3];
  acal_rot_from_axis_angle(w, E);
  acal_mat3_mul(R, E, Rp);
  acal_mat3_vec(R, d, u);
  for (int e = 0; e < 3; e++) tp[e] = t[e] + u[e];
}

/* The residuals (predicted - measured, px) of station s's observations of
 * known points with the flange at T_bg exp(xi) into rr; their count, or -1
 * if a point is behind the camera. */
static int residuals(const acal_problem *p, const acal_result *r, int s, const acal_real R[9], const acal_real t[3],
                     const double xi[6], double *rr) {
  acal_real Rp[9], tp[3], u, v, z;
  tool_flange_corrected(R, t, xi, Rp, tp);
  int n = 0;
  for (int q = st_first[s]; q < st_first[s + 1]; q++) {
    const acal_obs *o = &p->obs[st_obs[q]];
    if (!known[o->point]) continue;
    if (tool_predict_pixel(&r->camera, p->mount, r->R_cg, r->t_cg, Xu[o->point], Rp, tp, &u, &v, &z)) return -1;
    rr[n++] = (double)(u - o->u);
    rr[n++] = (double)(v - o->v);
  }
  return n;
}

static void index_obs(const acal_problem *p) {
  memset(st_first, 0, sizeof st_first);
  for (int k = 0; k < p->num_obs; k++) st_first[p->obs[k].station + 1]++;
  for (int s = 0; s < p->num_stations; s++) st_first[s + 1] += st_first[s];
  static int next[ACAL_MAX_STATIONS];
  memcpy(next, st_first, sizeof next);
  for (int k = 0; k < p->num_obs; k++) st_obs[next[p->obs[k].station]++] = k;
}

static double rr0[2 * ACAL_MAX_OBS], rr1[2 * ACAL_MAX_OBS], J[2 * ACAL_MAX_OBS][6];

/* The correction xi of the pose (R, t) that best fits station s's image
 * (Gauss-Newton, the Jacobian by central differences, kept once the steps
 * are below 0.1 mm or 0.1 mrad: the residuals still converge), (J^T J)^-1
 * into Ni and the residuals' sum of squares there into *rss.  With prior
 * (not NULL) the fit minimizes |r|^2 + sum_a prior[a] xi_a^2 instead (a
 * correction a priori N(0, s2 / prior[a]) against image noise s2), and one
 * point is enough.  The observations' count (2 per point), or -1. */
static int fit_station(const acal_problem *p, const acal_result *r, int s, const acal_real R[9], const acal_real t[3],
                       const double *prior, double xi[6], double Ni[36], double *rss) {
  const double h[6] = {ACAL_REAL_IS_FLOAT ? 1e-2 : 1e-4, 0, 0, ACAL_REAL_IS_FLOAT ? 1e-4 : 1e-6, 0, 0};
  double N[36], g[6];
  int n = 0;
  double step = 1;
  memset(xi, 0, 6 * sizeof *xi);
  for (int it = 0; it < 12; it++) {
    if ((n = residuals(p, r, s, R, t, xi, rr0)) < (prior ? 2 : 8)) return -1; /* 4 points: 2 equations to spare */
    for (int a = 0; a < 6 && step > 1e-2; a++) {
      double x1[6], x2[6], ha = h[a < 3 ? 0 : 3];
      memcpy(x1, xi, sizeof x1);
      memcpy(x2, xi, sizeof x2);
      x1[a] += ha;
      x2[a] -= ha;
      if (residuals(p, r, s, R, t, x1, rr1) != n) return -1;
      for (int k = 0; k < n; k++) J[k][a] = rr1[k];
      if (residuals(p, r, s, R, t, x2, rr1) != n) return -1;
      for (int k = 0; k < n; k++) J[k][a] = (J[k][a] - rr1[k]) / (2 * ha);
    }
    memset(N, 0, sizeof N);
    memset(g, 0, sizeof g);
    for (int k = 0; k < n; k++)
      for (int a = 0; a < 6; a++) {
        g[a] -= J[k][a] * rr0[k];
        for (int b = 0; b < 6; b++) N[6 * a + b] += J[k][a] * J[k][b];
      }
    for (int a = 0; a < 6 && prior; a++) { N[7 * a] += prior[a]; g[a] -= prior[a] * xi[a]; }
    double A[36];
    memcpy(A, N, sizeof A);
    step = 0;
    if (tool_solve(6, A, g)) return -1;
    for (int a = 0; a < 6; a++) { xi[a] += g[a]; step += g[a] * g[a] * (a < 3 ? 1 : 1e6); }
    if (step < 1e-12) break;
  }
  if (residuals(p, r, s, R, t, xi, rr0) != n) return -1;
  *rss = 0;
  for (int k = 0; k < n; k++) *rss += rr0[k] * rr0[k];
  for (int b = 0; b < 6; b++) {
    double A[36], e[6] = {0};
    e[b] = 1;
    memcpy(A, N, sizeof A);
    if (tool_solve(6, A, e)) return -1;
    for (int a = 0; a < 6; a++) Ni[6 * a + b] = e[a];
  }
  return n;
}

/* xi's chi-square against C = sigma_px^2 Ni + diag(sigma_mm^2 I,
 * sigma_rad^2 I) (into C if not NULL); NaN if C is singular. */
static double chi2_against(const double xi[6], const double Ni[36], const double sig[3], double *Cout) {
  double C[36], y[6], c2 = 0;
  for (int a = 0; a < 36; a++) C[a] = sig[0] * sig[0] * Ni[a];
  for (int a = 0; a < 6; a++) C[7 * a] += a < 3 ? sig[1] * sig[1] : sig[2] * sig[2];
  if (Cout) memcpy(Cout, C, sizeof C);
  memcpy(y, xi, sizeof y);
  if (tool_solve(6, C, y)) return NAN;
  for (int a = 0; a < 6; a++) c2 += xi[a] * y[a];
  return c2;
}

static double chi2_of(const acal_problem *p, const acal_result *r, int s, int pose_of, const double sig[3]) {
  acal_real R[9], t[3];
  double xi[6], Ni[36], rss;
  if (acal_problem_pose(p, pose_of, R, t) || fit_station(p, r, s, R, t, NULL, xi, Ni, &rss) < 0) return NAN;
  return chi2_against(xi, Ni, sig, NULL);
}

/* chi2_of()'s chi2 of station a's image at station b's pose, to first
 * order from a's fit: the correction from b's pose to the flange pose a's
 * image shows, against a's C.  A cheap screen for the swapped pairs. */
static double chi2_linear(const acal_problem *p, int a, int b) {
  acal_real Ra[9], ta[3], Rb[9], tb[3], Rp[9], tp[3], Rd[9], w[3], d[3], u[3];
  if (acal_problem_pose(p, a, Ra, ta) || acal_problem_pose(p, b, Rb, tb)) return NAN;
  tool_flange_corrected(Ra, ta, fit_xi[a], Rp, tp);
  acal_mat3_tmul(Rb, Rp, Rd);
  acal_rot_to_axis_angle(Rd, w);
  for (int e = 0; e < 3; e++) u[e] = tp[e] - tb[e];
  acal_mat3_tvec(Rb, u, d);
  double x[6] = {(double)d[0], (double)d[1], (double)d[2], (double)w[0], (double)w[1], (double)w[2]}, y[6], C[36], c2 = 0;
  memcpy(y, x, sizeof y);
  memcpy(C, fit_C[a], sizeof C);
  if (tool_solve(6, C, y)) return NAN;
  for (int e = 0; e < 6; e++) c2 += x[e] * y[e];
  return c2;
}

/* q calibrated with o for the tests, which need the estimate, not its
 * sigmas: the decoupled estimate without its jackknife (a calibration per
 * station). */
static acal_status recalibrate(const acal_problem *q, const acal_options *o, acal_workspace *w, acal_result *r) {
  if (!o->decoupled) return acal_calibrate(q, o, w, r);
  acal_status st = acal_start_target(q, o, w, r);
  return st ? st : acal_covariance(q, w, r);
}

/* stations.h */
/* sigma0 of p recalibrated with station j's image at pose j + d; NaN if it fails. */
double tool_shifted_sigma0(const acal_problem *p, const acal_options *o, acal_model model, int d) {
  static int newid[ACAL_MAX_STATIONS];
  shifted = *p;
  shifted.num_stations = shifted.num_obs = shifted.num_points = 0;
  shifted.finished = 0;
  memset(shifted.stations, 0, sizeof shifted.stations);
  memset(shifted.seen, 0, sizeof shifted.seen);
  int n = 0;
  acal_status st = ACAL_OK;
  for (int j = 0; j < p->num_stations && !st; j++) {
    acal_real R[9], t[3];
    newid[j] = -1;
    if (j + d < 0 || j + d >= p->num_stations || acal_problem_pose(p, j + d, R, t)) continue;
    newid[j] = n;
    st = acal_problem_add_pose_matrix(&shifted, n++, R, t);
  }
  for (int k = 0; k < p->num_obs && !st; k++)
    if (newid[p->obs[k].station] >= 0) st = acal_problem_add_obs(&shifted, newid[p->obs[k].station], p->obs[k].point, p->obs[k].u, p->obs[k].v);
  if (st || acal_problem_finish(&shifted)) return NAN;
  acal_options oo = *o;
  oo.model = model;
  oo.reject_outliers = 0;
  if (recalibrate(&shifted, &oo, &ws_shift, &res_shift)) return NAN;
  return (double)res_shift.summary.sigma0_px;
}

/* The points of q calibrated as rr in their user frame (Xu, known). */
static void user_points(const acal_problem *q, const acal_result *rr) {
  memset(known, 0, sizeof known);
  for (int i = 0; i < rr->num_points && i < q->num_points; i++)
    known[i] = acal_point_user_frame(q, NULL, rr, i, Xu[i], NULL) == ACAL_OK && isfinite((double)Xu[i][0]);
}

/* The flange noise (variances d[0] mm^2 per translation axis, d[1] rad^2
 * per rotation axis) that the corrections fit_xi[j] of the stations in[]
 * show beside their image noise s2 fit_Ni[j]: maximum likelihood, xi_j ~
 * N(0, s2 Ni_j + D), by the fixed point d_k <- d_k sum u^T E_k u / sum
 * tr(V^-1 E_k) (u = V^-1 xi; it keeps d_k >= 0), from the moments. */
static void flange_noise(int num, const uint8_t *in, double s2, double d[2]) {
  double m[2] = {0, 0};
  int n = 0;
  for (int j = 0; j < num; j++) {
    if (!in[j]) continue;
    for (int a = 0; a < 6; a++) m[a / 3] += fit_xi[j][a] * fit_xi[j][a] - s2 * fit_Ni[j][7 * a];
    n++;
  }
  for (int k = 0; k < 2; k++) d[k] = n ? fmax(m[k] / (3.0 * n), k ? 1e-14 : 1e-8) : 0;
  for (int it = 0; it < 200 && n; it++) {
    double num_k[2] = {0, 0}, den_k[2] = {0, 0};
    for (int j = 0; j < num; j++) {
      if (!in[j]) continue;
      double V[36], u[6], Vi[36];
      for (int a = 0; a < 36; a++) V[a] = s2 * fit_Ni[j][a];
      for (int a = 0; a < 6; a++) V[7 * a] += d[a / 3];
      for (int c = 0; c < 6; c++) {
        double A[36], e[6] = {0};
        e[c] = 1;
        memcpy(A, V, sizeof A);
        if (tool_solve(6, A, e)) return;
        for (int a = 0; a < 6; a++) Vi[6 * a + c] = e[a];
      }
      for (int a = 0; a < 6; a++) {
        u[a] = 0;
        for (int c = 0; c < 6; c++) u[a] += Vi[6 * a + c] * fit_xi[j][c];
        num_k[a / 3] += u[a] * u[a];
        den_k[a / 3] += Vi[7 * a];
      }
    }
    double change = 0;
    for (int k = 0; k < 2; k++) {
      double nd = den_k[k] > 0 ? d[k] * num_k[k] / den_k[k] : d[k];
      change = fmax(change, fabs(nd - d[k]) / (d[k] + (k ? 1e-14 : 1e-8)));
      d[k] = nd;
    }
    if (change < 1e-6) break;
  }
}

/* Every station of p tested with rr's camera and hand-eye and the points
 * Xu: x->t[], the noise (x->sigma_*), tested, critical, fails and failing
 * (of the stations not dropped: *failing_kept).  The image noise from the
 * residuals of the stations' own fits, the flange's from their corrections
 * (flange_noise()), estimated again without the failing stations until
 * those stay the same: the robot's own noise, not a wrong pose's. */
static void test_stations(const acal_problem *p, const acal_result *rr, const uint8_t *dropped, tool_station_tests *x,
                          int *failing_kept) {
  static uint8_t in[ACAL_MAX_STATIONS];
  double rss_sum = 0, dof = 0;
  x->num = p->num_stations;
  x->tested = x->failing = *failing_kept = 0;
  for (int j = 0; j < p->num_stations; j++) {
    tool_station_test *q = &x->t[j];
    acal_real R[9], t[3];
    double rss;
    in[j] = 0;
    q->obs = q->fails = 0;
    q->cause[0] = 0;
    q->chi2 = q->mm = q->deg = NAN;
    if (acal_problem_pose(p, j, R, t)) continue;
    const int n = fit_station(p, rr, j, R, t, NULL, fit_xi[j], fit_Ni[j], &rss);
    if (n <= 0) continue;
    q->obs = n / 2;
    const double *xi = fit_xi[j];
    q->mm = sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
    q->deg = sqrt(xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5]) * ACAL_RAD2DEG;
    rss_sum += rss;
    dof += n - 6;
    in[j] = 1;
    x->tested++;
  }
  if (!x->tested) return;
  /* Bonferroni: alpha over the stations tested; chi2_6 = 6 F(6, inf) */
  x->critical = 6 * (double)acal_f_quantile((acal_real)(1 - x->alpha / x->tested), 6, (acal_real)1e7);
  const double s2 = rss_sum / dof;
  double d[2] = {0, 0};
  for (int round = 0; round < 8; round++) {
    flange_noise(x->num, in, s2, d);
    const double sig[3] = {sqrt(s2), sqrt(d[0]), sqrt(d[1])};
    int changed = 0;
    for (int j = 0; j < x->num; j++) {
      if (!x->t[j].obs) continue;
      x->t[j].chi2 = chi2_against(fit_xi[j], fit_Ni[j], sig, fit_C[j]);
      const uint8_t keep = x->t[j].chi2 <= x->critical;
      changed |= keep != in[j];
      in[j] = keep;
    }
    if (!changed) break;
  }
  x->sigma_px = sqrt(s2);
  x->sigma_mm = sqrt(d[0]);
  x->sigma_deg = sqrt(d[1]) * ACAL_RAD2DEG;
  for (int j = 0; j < x->num; j++) {
    x->t[j].fails = x->t[j].chi2 > x->critical;
    x->failing += x->t[j].fails;
    *failing_kept += x->t[j].fails && !dropped[j];
  }
}

void tool_station_tests_run(const acal_problem *p, const acal_result *r, const acal_options *o,
                            double alpha, const int *station_of, tool_station_tests *x) {
  static int rejected[ACAL_MAX_STATIONS], of[ACAL_MAX_STATIONS];
  static uint8_t dropped[ACAL_MAX_STATIONS], keep[ACAL_MAX_STATIONS];
  static acal_problem held;
  static acal_workspace ws_held;
  static acal_result res_held;
  int rej = x->num_rejected, failing_kept;
  memcpy(rejected, x->rejected, sizeof rejected);
  memset(x, 0, sizeof *x);
  x->num_rejected = rej;
  memcpy(x->rejected, rejected, sizeof rejected);
  x->alpha = alpha;
  memset(dropped, 0, sizeof dropped);
  index_obs(p);
  user_points(p, r);
  test_stations(p, r, dropped, x, &failing_kept);
  /* A wrong pose drags the whole fit (and the flange noise) with it: while
   * stations fail, calibrate again without the worst (a few), and test all
   * against that fit. */
  const acal_result *cur = r;
  acal_options oo = *o;
  oo.model = r->model;
  oo.reject_outliers = 0;
  /* dragged: the last drop halved sigma0, the noise the rest passed against
   * was the wrong pose's too: the worst of the rest goes next */
  double prev_sigma0 = (double)r->summary.sigma0_px;
  int dragged = 0;
  for (int round = 0; round < 4 && (failing_kept || dragged) && x->tested >= 8; round++) {
    int w = -1;
    for (int j = 0; j < x->num; j++)
      if (!dropped[j] && x->t[j].obs && (x->t[j].fails || !failing_kept) &&
          (w < 0 || x->t[j].chi2 > x->t[w].chi2)) w = j;
    if (w < 0) break;
    dropped[w] = 1;
    for (int j = 0; j < p->num_stations; j++) keep[j] = !dropped[j];
    if (tool_problem_stations(p, keep, &held, of) || recalibrate(&held, &oo, &ws_held, &res_held)) break;
    user_points(&held, &res_held);
    test_stations(p, &res_held, dropped, x, &failing_kept);
    dragged = (double)res_held.summary.sigma0_px < 0.5 * prev_sigma0;
    prev_sigma0 = (double)res_held.summary.sigma0_px;
    cur = &res_held;
  }
  for (int j = 0; j < x->num; j++) x->t[j].station = station_of ? station_of[j] : j;
  const double sig[3] = {x->sigma_px, x->sigma_mm, x->sigma_deg * ACAL_DEG2RAD};
  const acal_summary *s = &r->summary;
  if (!x->failing) return;
  /* poses shifted by one: most stations fail and a shifted recalibration fits far better */
  if (2 * x->failing > x->tested && x->tested >= 4) {
    double s0 = (double)s->sigma0_px, sp = tool_shifted_sigma0(p, o, r->model, 1), sm = tool_shifted_sigma0(p, o, r->model, -1);
    int d = sp < sm || isnan(sm) ? 1 : -1;
    double best = d > 0 ? sp : sm;
    if (best < 0.5 * s0) {
      for (int j = 0; j < x->num; j++)
        if (x->t[j].fails)
          snprintf(x->t[j].cause, TOOL_STATION_CAUSE, "the poses are shifted by one against the images (image j fits pose j%+d;"
                   " sigma0 %.3g px instead of %.3g)", d, best, s0);
      return;
    }
  }
  /* swapped pairs: each one's image fits the other's pose (the partner may
   * pass its own test, the flange noise estimated with the pair inflated).
   * The pair is confirmed at twice the critical value: the flange noise is
   * estimated from stations inside the fit, which absorbs part of their
   * errors; a dropped pair's also carries the fit's own. */
  const double confirm = 2 * x->critical;
  for (int a = 0; a < x->num; a++) {
    if (!x->t[a].fails || x->t[a].cause[0]) continue;
    int best = -1;
    double bab = 0, bba = 0;
    for (int b = 0; b < x->num; b++) {
      if (b == a || x->t[b].cause[0] || !(x->t[b].obs > 0)) continue;
      /* the screen passes 4 times that: the exact tests decide */
      double la = chi2_linear(p, a, b), lb = chi2_linear(p, b, a);
      if (!(la <= 4 * confirm) || !(lb <= 4 * confirm)) continue;
      double ab = chi2_of(p, cur, a, b, sig), ba;
      if (!(ab <= confirm)) continue;
      ba = chi2_of(p, cur, b, a, sig);
      if (!(ba <= confirm) || !(x->t[b].fails || ba < x->t[b].chi2)) continue;
      if (best < 0 || ab + ba < bab + bba) { best = b; bab = ab; bba = ba; }
    }
    if (best < 0) continue;
    if (!x->t[best].fails) { x->t[best].fails = 1; x->failing++; }
    int lo = a < best ? a : best, hi = a < best ? best : a;
    for (int k = 0; k < 2; k++)
      snprintf(x->t[k ? best : a].cause, TOOL_STATION_CAUSE, "images of stations %d and %d paired with each other's poses"
               " (chi2 %.3g and %.3g there)", x->t[lo].station, x->t[hi].station, a == lo ? bab : bba, a == lo ? bba : bab);
  }
  for (int j = 0; j < x->num; j++)
    if (x->t[j].fails && !x->t[j].cause[0])
      snprintf(x->t[j].cause, TOOL_STATION_CAUSE, "its image does not fit its pose: the robot not settled, or a wrong pose");
}

/* stations.h */
int tool_station_noise(const acal_problem *frame, const acal_result *r, const acal_problem *p, double sig[3]) {
  static tool_station_tests x;
  static uint8_t none[ACAL_MAX_STATIONS];
  int failing_kept;
  x.alpha = 0.01;
  index_obs(p);
  user_points(frame, r);
  test_stations(p, r, none, &x, &failing_kept);
  sig[0] = x.sigma_px;
  sig[1] = x.sigma_mm;
  sig[2] = x.sigma_deg * ACAL_DEG2RAD;
  return x.tested ? 0 : -1;
}

int tool_station_corrections(const acal_problem *frame, const acal_result *r, const acal_problem *p, const double sig[3],
                             double (*xi)[6]) {
  const double s2 = sig[0] * sig[0], prior[6] = {s2 / (sig[1] * sig[1]), s2 / (sig[1] * sig[1]), s2 / (sig[1] * sig[1]),
                                                 s2 / (sig[2] * sig[2]), s2 / (sig[2] * sig[2]), s2 / (sig[2] * sig[2])};
  int fitted = 0;
  index_obs(p);
  user_points(frame, r);
  for (int j = 0; j < p->num_stations; j++) {
    acal_real R[9], t[3];
    double Ni[36], rss;
    const int ok = !acal_problem_pose(p, j, R, t) && fit_station(p, r, j, R, t, prior, xi[j], Ni, &rss) > 0;
    if (!ok) memset(xi[j], 0, sizeof xi[j]);
    fitted += ok;
  }
  return fitted;
}

void tool_station_tests_print(FILE *f, const tool_station_tests *x) {
  static uint8_t done[ACAL_MAX_STATIONS];
  fprintf(f, "  station tests (chi2, 6 dof, alpha %g over %d stations: critical %.1f; image %.3g px, flange %.3g mm %.3g deg):"
          " %d fail%s\n", x->alpha, x->tested, x->critical, x->sigma_px, x->sigma_mm, x->sigma_deg, x->failing,
          x->failing ? ", worst first" : "");
  memset(done, 0, sizeof done);
  for (int n = 0; n < x->failing; n++) {
    int w = -1;
    for (int j = 0; j < x->num; j++)
      if (x->t[j].fails && !done[j] && (w < 0 || x->t[j].chi2 > x->t[w].chi2)) w = j;
    if (w < 0) break;
    done[w] = 1;
    const tool_station_test *q = &x->t[w];
    fprintf(f, "    station %d: %.2f mm, %.2f deg off its pose (chi2 %.1f > %.1f): %s\n", q->station, q->mm, q->deg,
            q->chi2, x->critical, q->cause);
  }
  if (x->num_rejected) {
    fprintf(f, "  stations rejected (--reject-stations):");
    for (int k = 0; k < x->num_rejected; k++) fprintf(f, " %d", x->rejected[k]);
    fprintf(f, "\n");
  }
}

const tool_station_tests *tool_result_station_tests;
