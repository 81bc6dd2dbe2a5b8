/* SPDX-License-Identifier: Apache-2.0 */
/* The estimate under the robot model (robot_model.h): joint Gauss-Newton
 * on the globals, the points and the stations' corrections, the points'
 * 3x3 blocks eliminated as in the library's reduction, the corrections' 6x6
 * blocks kept in the dense reduced system with their prior; the noise
 * estimated again at each round's estimate (stations.h). */
#include "robot_model.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "acal/stages.h"
#include "common.h"
#include "stations.h"

#define RM_MAX_U (ACAL_NUM_GLOBAL + 6 * ACAL_MAX_STATIONS)
/* each station's frame, then with xi_0 moved by +h and -h (per component),
 * then its own xi_j so: the corrections' Jacobian by central differences */
#define RM_FRAMES 25
#define RM_MAX_STEPS 50
#define RM_MAX_ROUNDS 10

static double Nr[RM_MAX_U * RM_MAX_U], gr[RM_MAX_U], du[RM_MAX_U], Cu[RM_MAX_U * RM_MAX_U], sc[RM_MAX_U];
static double Bp[3][RM_MAX_U];
static int cols[RM_MAX_U];
static uint8_t mark[RM_MAX_U];
static acal_station_frame F[ACAL_MAX_STATIONS][RM_FRAMES];
static int pt_first[ACAL_MAX_POINTS + 1], pt_obs[ACAL_MAX_OBS];
static int gcol[ACAL_NUM_GLOBAL], dcol[ACAL_MAX_STATIONS];
static uint8_t rejected[ACAL_MAX_OBS];
static double dX[ACAL_MAX_POINTS][3];
static double xi_try[ACAL_MAX_STATIONS][6];
static acal_result cur, trial;
static const double h_t = ACAL_REAL_IS_FLOAT ? 1e-2 : 1e-4, h_r = ACAL_REAL_IS_FLOAT ? 1e-4 : 1e-6;

const tool_robot_model *tool_result_robot_model;

int tool_robot_model_parse(const char *prog, const char *v, tool_robot_model *x) {
  memset(x, 0, sizeof *x);
  x->given_mm = x->given_deg = NAN;
  if (!strcmp(v, "auto")) return 0;
  char *e;
  double mm = strtod(v, &e), deg = NAN;
  if (e != v && *e == ',') {
    const char *d = e + 1;
    deg = strtod(d, &e);
    if (e == d || *e) deg = NAN;
  }
  if (!(mm > 0 && mm < 1e3) || !(deg > 0 && deg < 90)) {
    fprintf(stderr, "%s: --robot-model expects auto or MM,DEG (the flange's noise per axis, mm and deg, both > 0),"
            " got '%s'\n", prog, v);
    return -1;
  }
  x->given_mm = mm;
  x->given_deg = deg;
  return 0;
}

/* Nr (n x n, symmetric positive definite) scaled to unit diagonal (sc) and
 * factored in place, lower Cholesky; -1 if not positive definite. */
static int chol(int n, double *A) {
  for (int i = 0; i < n; i++) {
    if (!(A[i * n + i] > 0)) return -1;
    sc[i] = 1 / sqrt(A[i * n + i]);
  }
  for (int i = 0; i < n; i++)
    for (int k = 0; k <= i; k++) A[i * n + k] *= sc[i] * sc[k];
  for (int k = 0; k < n; k++) {
    double d = A[k * n + k];
    for (int c = 0; c < k; c++) d -= A[k * n + c] * A[k * n + c];
    if (!(d > 1e-14)) return -1;
    A[k * n + k] = d = sqrt(d);
    for (int i = k + 1; i < n; i++) {
      double s = A[i * n + k];
      for (int c = 0; c < k; c++) s -= A[i * n + c] * A[k * n + c];
      A[i * n + k] = s / d;
    }
  }
  return 0;
}

static void chol_solve(int n, const double *L, double *b) {
  for (int i = 0; i < n; i++) {
    double s = b[i] * sc[i];
    for (int c = 0; c < i; c++) s -= L[i * n + c] * b[c];
    b[i] = s / L[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int c = i + 1; c < n; c++) s -= L[c * n + i] * b[c];
    b[i] = s / L[i * n + i];
  }
  for (int i = 0; i < n; i++) b[i] *= sc[i];
}

/* The frames of every station at (c, xi) and around it (RM_FRAMES). */
static void make_frames(const acal_problem *p, const acal_result *c, const double (*xi)[6]) {
  acal_real R0[9], t0[3], Rj[9], tj[3], R0c[9], t0c[3], Rjc[9], tjc[3];
  acal_problem_pose(p, 0, R0, t0);
  for (int j = 0; j < p->num_stations; j++) {
    if (dcol[j] < 0) continue;
    acal_problem_pose(p, j, Rj, tj);
    for (int f = 0; f < RM_FRAMES; f++) {
      double x0[6], xj[6];
      memcpy(x0, xi[0], sizeof x0);
      memcpy(xj, xi[j], sizeof xj);
      if (f) {
        const int a = (f - 1) % 6;
        const double h = (a < 3 ? h_t : h_r) * ((f - 1) / 6 % 2 ? -1 : 1);
        if (f < 13) x0[a] += h;
        else xj[a] += h;
      }
      if (j == 0) memcpy(xj, x0, sizeof xj);
      tool_flange_corrected(R0, t0, x0, R0c, t0c);
      tool_flange_corrected(Rj, tj, xj, Rjc, tjc);
      acal_station_frame_mount(p->mount, c->R_cg, c->t_cg, R0c, t0c, Rjc, tjc, &F[j][f]);
    }
  }
}

/* Observation k at c: residual r, its Jacobian on the point Jx (2x3) and
 * on the reduced unknowns (Ju, 2 rows, columns lc[0 .. *nl)); -1 if the
 * point is behind the camera. */
static int obs_rows(const acal_problem *p, const acal_result *c, int k, double r[2], double Ju[2][ACAL_NUM_GLOBAL + 12],
                    int *lc, int *nl, double Jx[6]) {
  const acal_obs *o = &p->obs[k];
  const int j = o->station;
  acal_real rr[2], Jg[2 * ACAL_NUM_GLOBAL], Jxr[6], rp[2], rm[2];
  if (acal_residual(&c->camera, &F[j][0], c->X[o->point], o->u, o->v, rr, Jg, Jxr)) return -1;
  int n = 0;
  for (int g = 0; g < ACAL_NUM_GLOBAL; g++) {
    if (gcol[g] < 0) continue;
    lc[n] = gcol[g];
    for (int e = 0; e < 2; e++) Ju[e][n] = (double)Jg[e * ACAL_NUM_GLOBAL + g];
    n++;
  }
  for (int set = 0; set < (j ? 2 : 1); set++) /* xi_0 moves the reference frame, so every station's points */
    for (int a = 0; a < 6; a++) {
      if (acal_residual(&c->camera, &F[j][1 + 12 * set + a], c->X[o->point], o->u, o->v, rp, NULL, NULL) ||
          acal_residual(&c->camera, &F[j][7 + 12 * set + a], c->X[o->point], o->u, o->v, rm, NULL, NULL)) return -1;
      lc[n] = dcol[set ? j : 0] + a;
      for (int e = 0; e < 2; e++) Ju[e][n] = (double)(rp[e] - rm[e]) / (2 * (a < 3 ? h_t : h_r));
      n++;
    }
  for (int e = 0; e < 2; e++) r[e] = (double)rr[e];
  for (int e = 0; e < 6; e++) Jx[e] = (double)Jxr[e];
  *nl = n;
  return 0;
}

/* The reduced normal equations (the points eliminated) of the objective
 * sum |r|^2 / var[0] + sum_j xi_j^T diag(var[1] I, var[2] I)^-1 xi_j at
 * (c, xi) into Nr, gr (M x M), the objective into *obj and the residuals'
 * sum of squares (px^2) into *rss.  With back (the step of the reduced
 * unknowns) instead the points' steps into dX; with C (the reduced
 * unknowns' covariance) too, the points' covariances into c->cov_X. */
static int assemble(const acal_problem *p, acal_result *c, const double (*xi)[6], const double var[3], int M,
                    const double *back, const double *C, double *obj, double *rss) {
  make_frames(p, c, xi);
  if (!back) {
    memset(Nr, 0, (size_t)M * M * sizeof *Nr);
    memset(gr, 0, (size_t)M * sizeof *gr);
    *obj = *rss = 0;
  }
  const double w = 1 / var[0];
  for (int i = 0; i < p->num_points; i++) {
    double A[9] = {0}, b[3] = {0}, Ai[9];
    int nc = 0;
    for (int q = pt_first[i]; q < pt_first[i + 1]; q++) {
      const int k = pt_obs[q];
      double r[2], Ju[2][ACAL_NUM_GLOBAL + 12], Jx[6];
      int lc[ACAL_NUM_GLOBAL + 12], nl;
      if (rejected[k] || dcol[p->obs[k].station] < 0) continue;
      if (obs_rows(p, c, k, r, Ju, lc, &nl, Jx)) return -1;
      if (!back) {
        *rss += r[0] * r[0] + r[1] * r[1];
        for (int a = 0; a < nl; a++) {
          gr[lc[a]] -= w * (Ju[0][a] * r[0] + Ju[1][a] * r[1]);
          for (int bb = 0; bb < nl; bb++) Nr[lc[a] * M + lc[bb]] += w * (Ju[0][a] * Ju[0][bb] + Ju[1][a] * Ju[1][bb]);
        }
      }
      for (int e = 0; e < 3; e++) {
        b[e] -= w * (Jx[e] * r[0] + Jx[3 + e] * r[1]);
        for (int f = 0; f < 3; f++) A[3 * e + f] += w * (Jx[e] * Jx[f] + Jx[3 + e] * Jx[3 + f]);
      }
      for (int a = 0; a < nl; a++) {
        if (!mark[lc[a]]) {
          mark[lc[a]] = 1;
          cols[nc++] = lc[a];
          for (int e = 0; e < 3; e++) Bp[e][lc[a]] = 0;
        }
        for (int e = 0; e < 3; e++) Bp[e][lc[a]] += w * (Jx[e] * Ju[0][a] + Jx[3 + e] * Ju[1][a]);
      }
    }
    for (int a = 0; a < nc; a++) mark[cols[a]] = 0;
    if (!nc) continue;
    double Acopy[9];
    for (int e = 0; e < 3; e++) {
      double u[3] = {0, 0, 0};
      u[e] = 1;
      memcpy(Acopy, A, sizeof Acopy);
      if (tool_solve(3, Acopy, u)) return -1;
      for (int f = 0; f < 3; f++) Ai[3 * f + e] = u[f];
    }
    double y[3];
    for (int e = 0; e < 3; e++) y[e] = Ai[3 * e] * b[0] + Ai[3 * e + 1] * b[1] + Ai[3 * e + 2] * b[2];
    /* T = Ai B, column by column into Bp's place of the rows (B no longer needed once T is known) */
    static double T[3][RM_MAX_U];
    for (int a = 0; a < nc; a++)
      for (int e = 0; e < 3; e++)
        T[e][cols[a]] = Ai[3 * e] * Bp[0][cols[a]] + Ai[3 * e + 1] * Bp[1][cols[a]] + Ai[3 * e + 2] * Bp[2][cols[a]];
    if (!back) {
      for (int a = 0; a < nc; a++) {
        const int ca = cols[a];
        gr[ca] -= Bp[0][ca] * y[0] + Bp[1][ca] * y[1] + Bp[2][ca] * y[2];
        for (int bb = 0; bb < nc; bb++) {
          const int cb = cols[bb];
          Nr[ca * M + cb] -= Bp[0][ca] * T[0][cb] + Bp[1][ca] * T[1][cb] + Bp[2][ca] * T[2][cb];
        }
      }
      continue;
    }
    for (int e = 0; e < 3; e++) {
      dX[i][e] = y[e];
      for (int a = 0; a < nc; a++) dX[i][e] -= T[e][cols[a]] * back[cols[a]];
    }
    if (!C) continue;
    for (int e = 0; e < 3; e++)
      for (int f = 0; f < 3; f++) {
        double s = Ai[3 * e + f];
        for (int a = 0; a < nc; a++) {
          double tc = 0;
          for (int bb = 0; bb < nc; bb++) tc += C[cols[a] * M + cols[bb]] * T[f][cols[bb]];
          s += T[e][cols[a]] * tc;
        }
        c->cov_X[i][3 * e + f] = (acal_real)s;
      }
    for (int e = 0; e < 3; e++) c->sigma_X[i][e] = (acal_real)sqrt(fmax((double)c->cov_X[i][4 * e], 0));
  }
  if (back) return 0;
  for (int j = 0; j < p->num_stations; j++)
    for (int a = 0; a < 6 && dcol[j] >= 0; a++) {
      const double v = var[a < 3 ? 1 : 2];
      const int d = dcol[j] + a;
      Nr[d * M + d] += 1 / v;
      gr[d] -= xi[j][a] / v;
      *obj += xi[j][a] * xi[j][a] / v;
    }
  *obj += *rss * w;
  return 0;
}

/* c (+) s du, xi + s du, the points + s dX into out, xo. */
static void apply(const acal_problem *p, const acal_result *c, const double (*xi)[6], double s, acal_result *out,
                  double (*xo)[6]) {
  acal_real w[3] = {0, 0, 0}, E[9];
  *out = *c;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    if (gcol[k] < 0) continue;
    const acal_param_info *q = &acal_params[k];
    const acal_real d = (acal_real)(s * du[gcol[k]]);
    if (q->kind == ACAL_PARAM_CAMERA) *acal_camera_param(&out->camera, k) += d;
    else if (q->kind == ACAL_PARAM_ROTATION) w[q->index] = d;
    else out->t_cg[q->index] += d;
  }
  acal_rot_from_axis_angle(w, E);
  acal_mat3_mul(c->R_cg, E, out->R_cg);
  acal_rot_orthonormalize(out->R_cg);
  for (int i = 0; i < p->num_points; i++)
    for (int e = 0; e < 3; e++) out->X[i][e] += (acal_real)(s * dX[i][e]);
  for (int j = 0; j < p->num_stations; j++)
    for (int a = 0; a < 6; a++) xo[j][a] = xi[j][a] + (dcol[j] >= 0 ? s * du[dcol[j] + a] : 0);
}

/* Gauss-Newton with step halving on (cur, xi) at the noise var until the
 * objective changes by less than 1e-9 of itself; the steps taken into
 * *steps.  0, or -1. */
static int solve_joint(const acal_problem *p, double (*xi)[6], const double var[3], int M, int *steps, double *obj,
                       double *rss) {
  if (assemble(p, &cur, (const double(*)[6])xi, var, M, NULL, NULL, obj, rss)) return -1;
  for (int it = 0; it < RM_MAX_STEPS; it++) {
    memcpy(du, gr, (size_t)M * sizeof *du);
    if (chol(M, Nr)) return -1;
    chol_solve(M, Nr, du);
    if (assemble(p, &cur, (const double(*)[6])xi, var, M, du, NULL, NULL, NULL)) return -1;
    double f = NAN, fr = NAN;
    int accepted = 0;
    for (int half = 0; half < 10 && !accepted; half++) {
      apply(p, &cur, (const double(*)[6])xi, ldexp(1, -half), &trial, xi_try);
      accepted = !assemble(p, &trial, (const double(*)[6])xi_try, var, M, NULL, NULL, &f, &fr) && f <= *obj;
    }
    if (!accepted) break; /* no decrease at the rounding level: converged */
    (*steps)++;
    const double change = (*obj - f) / *obj;
    cur = trial;
    memcpy(xi, xi_try, (size_t)p->num_stations * sizeof *xi);
    *obj = f;
    *rss = fr;
    if (change < 1e-9) break;
  }
  return 0;
}

/* q: p with the poses corrected by xi (the same stations, observations and
 * the rest), whose station 0 places cur's points. */
static acal_status corrected_problem(const acal_problem *p, const double (*xi)[6], acal_problem *q) {
  *q = *p;
  q->num_stations = q->num_obs = q->num_points = 0;
  q->finished = 0;
  memset(q->stations, 0, sizeof q->stations);
  memset(q->seen, 0, sizeof q->seen);
  acal_status st = ACAL_OK;
  for (int j = 0; j < p->num_stations && !st; j++) {
    acal_real R[9], t[3], Rc[9], tc[3];
    if (!p->stations[j].has_pose || acal_problem_pose(p, j, R, t)) continue;
    tool_flange_corrected(R, t, xi[j], Rc, tc);
    st = acal_problem_add_pose_matrix(q, j, Rc, tc);
  }
  for (int k = 0; k < p->num_obs && !st; k++) st = acal_problem_add_obs(q, p->obs[k].station, p->obs[k].point, p->obs[k].u, p->obs[k].v);
  return st ? st : acal_problem_finish(q);
}

acal_status tool_robot_model_run(const acal_problem *p, const acal_options *o, acal_problem *q, acal_workspace *ws,
                                 acal_result *r, const int *station_of, tool_robot_model *x) {
  (void)o;
#if ACAL_MAX_TARGETS
  if (p->num_targets) return ACAL_ERR_ARGUMENT;
#endif
  if (!p->num_stations || !p->stations[0].has_pose) return ACAL_ERR_NO_POSE;
  const uint32_t mask = acal_model_mask(r->model);
  int m = 0, M;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) gcol[k] = mask >> k & 1 ? m++ : -1;
  M = m;
  x->num = p->num_stations;
  for (int j = 0; j < p->num_stations; j++) {
    x->has[j] = p->stations[j].has_pose != 0;
    dcol[j] = x->has[j] ? M : -1;
    M += x->has[j] ? 6 : 0;
    x->station[j] = station_of ? station_of[j] : j;
  }
  memset(pt_first, 0, sizeof pt_first);
  for (int k = 0; k < p->num_obs; k++) {
    pt_first[p->obs[k].point + 1]++;
    rejected[k] = (uint8_t)acal_obs_rejected(ws, k);
  }
  for (int i = 0; i < p->num_points; i++) pt_first[i + 1] += pt_first[i];
  static int next[ACAL_MAX_POINTS];
  memcpy(next, pt_first, sizeof next);
  for (int k = 0; k < p->num_obs; k++) pt_obs[next[p->obs[k].point]++] = k;
  memset(x->xi, 0, sizeof x->xi);
  double sig[3], obj = NAN, rss = NAN, var[3];
  if (tool_station_noise(p, r, p, sig)) return ACAL_ERR_NO_REDUNDANCY;
  const int given = !isnan(x->given_mm);
  if (given) {
    sig[1] = x->given_mm;
    sig[2] = x->given_deg * ACAL_DEG2RAD;
  }
  cur = *r;
  x->iterations = x->rounds = 0;
  for (int round = 0; round < RM_MAX_ROUNDS; round++) {
    for (int e = 0; e < 3; e++) var[e] = sig[e] * sig[e];
    if (solve_joint(p, x->xi, var, M, &x->iterations, &obj, &rss)) return ACAL_ERR_SINGULAR;
    x->rounds++;
    acal_status st = corrected_problem(p, (const double(*)[6])x->xi, q);
    if (st) return st;
    if (given) break;
    double s1[3], change = 0;
    if (tool_station_noise(q, &cur, p, s1)) break;
    for (int e = 0; e < 3; e++) change = fmax(change, fabs(s1[e] - sig[e]) / sig[e]);
    memcpy(sig, s1, sizeof sig);
    if (change < 1e-3) break;
  }
  /* the covariance: the reduced system's inverse at the estimate, the noise known */
  for (int e = 0; e < 3; e++) var[e] = sig[e] * sig[e];
  if (assemble(p, &cur, (const double(*)[6])x->xi, var, M, NULL, NULL, &obj, &rss) || chol(M, Nr)) return ACAL_ERR_SINGULAR;
  for (int b = 0; b < M; b++) {
    memset(du, 0, (size_t)M * sizeof *du);
    du[b] = 1;
    chol_solve(M, Nr, du);
    for (int a = 0; a < M; a++) Cu[a * M + b] = du[a];
  }
  memset(du, 0, (size_t)M * sizeof *du);
  if (assemble(p, &cur, (const double(*)[6])x->xi, var, M, du, Cu, NULL, NULL)) return ACAL_ERR_SINGULAR;
  memset(cur.cov_global, 0, sizeof cur.cov_global);
  for (int a = 0; a < ACAL_NUM_GLOBAL; a++)
    for (int b = 0; b < ACAL_NUM_GLOBAL; b++)
      if (gcol[a] >= 0 && gcol[b] >= 0) cur.cov_global[a * ACAL_NUM_GLOBAL + b] = (acal_real)Cu[gcol[a] * M + gcol[b]];
  acal_covariance_global_sigmas(&cur);
  acal_summary *s = &cur.summary;
  s->final_cost = (acal_real)rss;
  s->rms_px = (acal_real)sqrt(rss / s->equations);
  s->sigma0_px = (acal_real)sqrt(rss / (s->equations - s->unknowns));
  s->sigma_kind = ACAL_SIGMA_ROBOT_MODEL;
  s->robot_sigma_px = (acal_real)sig[0];
  s->robot_sigma_mm = (acal_real)sig[1];
  s->robot_sigma_deg = (acal_real)(sig[2] * ACAL_RAD2DEG);
  cur.has_covariance = 1;
  *r = cur;
  x->sigma_px = sig[0];
  x->sigma_mm = sig[1];
  x->sigma_deg = sig[2] * ACAL_RAD2DEG;
  x->objective = obj;
  return ACAL_OK;
}

static void norms(const double xi[6], double *mm, double *deg) {
  *mm = sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
  *deg = sqrt(xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5]) * ACAL_RAD2DEG;
}

void tool_robot_model_print(FILE *f, const tool_robot_model *x) {
  double st = 0, sr = 0, mm, deg, wmm = -1, wdeg = 0;
  int n = 0, worst = -1;
  for (int j = 0; j < x->num; j++) {
    if (!x->has[j]) continue;
    norms(x->xi[j], &mm, &deg);
    st += mm * mm;
    sr += deg * deg;
    n++;
    if (mm > wmm) { wmm = mm; wdeg = deg; worst = j; }
  }
  fprintf(f, "  robot model (--robot-model): flange noise %s %.4g mm %.4g deg per axis, image %.4g px; %d Gauss-Newton"
          " steps in %d round%s\n", isnan(x->given_mm) ? "estimated" : "given", x->sigma_mm, x->sigma_deg, x->sigma_px,
          x->iterations, x->rounds, x->rounds > 1 ? "s" : "");
  if (n)
    fprintf(f, "    station corrections: rms %.4g mm %.4g deg; largest station %d, %.4g mm %.4g deg\n", sqrt(st / n),
            sqrt(sr / n), x->station[worst], wmm, wdeg);
}

void tool_robot_model_json(FILE *f, const tool_robot_model *x) {
  if (x->rounds) /* an estimate's (a simulation's truth has only the corrections) */
    fprintf(f, ",\n  \"robot_model\": {\"noise\": \"%s\", \"iterations\": %d, \"rounds\": %d, \"objective\": %.10g}",
          isnan(x->given_mm) ? "estimated" : "given", x->iterations, x->rounds, x->objective);
  fprintf(f, ",\n  \"station_corrections\": [");
  for (int j = 0, n = 0; j < x->num; j++) {
    if (!x->has[j]) continue;
    double mm, deg;
    const double *v = x->xi[j];
    norms(v, &mm, &deg);
    fprintf(f, "%s\n    {\"station\": %d, \"mm\": %.6g, \"deg\": %.6g, \"t_mm\": [%.6g, %.6g, %.6g], \"w_deg\": [%.6g, %.6g, %.6g]}",
            n++ ? "," : "", x->station[j], mm, deg, v[0], v[1], v[2], v[3] * ACAL_RAD2DEG, v[4] * ACAL_RAD2DEG,
            v[5] * ACAL_RAD2DEG);
  }
  fprintf(f, "]");
}
