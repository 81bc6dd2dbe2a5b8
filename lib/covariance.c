/* SPDX-License-Identifier: Apache-2.0 */
/* Covariances (Appendix): Gauss-Markov, eqs. (21), (24)-(28), from the
 * blocks of the normal equations (15) that the refinement accumulates, and
 * the station-clustered ("sandwich") covariance for robot pose errors that
 * every point of a station shares. */
#include "acal/calibrate.h"
#include "acal/geometry.h"
#include "acal/params.h"
#include "acal_math.h"
#include "linalg.h"
#include "refine.h"
#include <string.h>

/* sigma_camera, sigma_t and sigma_rpy from cov_global */
static void global_sigmas(acal_result *res) {
  const acal_real *C = res->cov_global;
  for (int k = 0; k < ACAL_NUM_CAMERA; k++) res->sigma_camera[k] = R_SQRT(C[k * ACAL_NUM_GLOBAL + k]);
  for (int k = 0; k < 3; k++) res->sigma_t[k] = R_SQRT(C[(ACAL_P_T1 + k) * (ACAL_NUM_GLOBAL + 1)]);
  /* rpy sigma: Cov_rpy = E^-1 Cov_w E^-T */
  acal_real Einv[9], Cw[9], T[9], Crpy[9];
  acal_rot_to_rpy(res->R_cg, res->rpy);
  for (int a = 0; a < 3; a++)
    for (int d = 0; d < 3; d++) Cw[3 * a + d] = C[(ACAL_P_W1 + a) * ACAL_NUM_GLOBAL + ACAL_P_W1 + d];
  if (acal_rpy_from_body_rate(res->rpy, Einv) == 0) {
    acal_mat3_mul(Einv, Cw, T);
    acal_mat3_mult(T, Einv, Crpy);
    for (int k = 0; k < 3; k++) res->sigma_rpy[k] = R_SQRT(Crpy[4 * k]);
  } else {
    for (int k = 0; k < 3; k++) res->sigma_rpy[k] = R_HUGE; /* gimbal lock */
  }
}

acal_status acal_covariance(const acal_problem *p, acal_workspace *ws, acal_result *res) {
  if (!p || !ws || !res || !p->finished) return ACAL_ERR_ARGUMENT;
  acal_workspace_set_model(ws, res->model);
  acal_summary *s = &res->summary;
  acal_status st = acal_refine_check_sizes(p, ws, s);
  if (st) return st;
  const int m = ws->m, N = p->num_points;
  acal_real cost, rhs[ACAL_NUM_GLOBAL];
  st = acal_normal_equations(p, res, ws, &cost);
  if (st) return st;
  st = acal_refine_reduce(p, ws, 0, rhs);
  if (st) return st;
  acal_real work[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];
  if (acal_spd_inverse(m, ws->S, ws->D, work)) return ACAL_ERR_SINGULAR; /* eq. (24) */
  { /* conditioning of S scaled to unit diagonal, and variance inflation */
    acal_real ev[ACAL_NUM_GLOBAL], V[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];
    for (int a = 0; a < m; a++)
      for (int d = 0; d < m; d++)
        work[a * m + d] = ws->S[a * m + d] / R_SQRT(ws->S[a * m + a] * ws->S[d * m + d]);
    acal_sym_eig(m, work, ev, V);
    s->condition = (ev[0] > 0) ? ev[m - 1] / ev[0] : R_HUGE;
    for (int k = 0; k < ACAL_NUM_GLOBAL; k++) s->inflation[k] = 0;
    for (int a = 0; a < m; a++) s->inflation[ws->active[a]] = ws->D[a * m + a] * ws->S[a * m + a];
  }
  acal_real s2 = cost / (acal_real)(s->equations - s->unknowns); /* eq. (21) */
  s->final_cost = cost;
  s->rms_px = R_SQRT(cost / (acal_real)s->equations);
  s->sigma0_px = R_SQRT(s2);
  for (int k = 0; k < ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL; k++) res->cov_global[k] = 0;
  for (int a = 0; a < m; a++) /* eq. (25) */
    for (int d = 0; d < m; d++)
      res->cov_global[ws->active[a] * ACAL_NUM_GLOBAL + ws->active[d]] = s2 * ws->D[a * m + d];
  global_sigmas(res);
  for (int i = 0; i < N; i++) { /* eq. (26): A^-1 + A^-1 B D B^T A^-1 */
    const acal_point_block *b = &ws->pt[i];
    acal_real G[3 * ACAL_NUM_GLOBAL]; /* A^-1 B_i D */
    acal_real T3[3 * ACAL_NUM_GLOBAL];
    acal_refine_ainv_b(ws, i, T3);
    for (int r = 0; r < 3; r++)
      for (int d = 0; d < m; d++) {
        acal_real v = 0;
        for (int e = 0; e < m; e++) v += T3[r * m + e] * ws->D[e * m + d];
        G[r * m + d] = v;
      }
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        acal_real v = b->Ainv[3 * r + c];
        for (int d = 0; d < m; d++) v += G[r * m + d] * T3[c * m + d];
        res->cov_X[i][3 * r + c] = s2 * v;
      }
    for (int k = 0; k < 3; k++) res->sigma_X[i][k] = R_SQRT(res->cov_X[i][4 * k]);
  }
  res->has_covariance = 1;
  return ACAL_OK;
}

acal_status acal_covariance_points(const acal_workspace *ws, const acal_result *res,
                                   int i, int k, acal_real cov[9]) {
  if (!ws || !res || !cov || !res->has_covariance) return ACAL_ERR_ARGUMENT;
  if (i < 0 || k < 0 || i >= res->num_points || k >= res->num_points) return ACAL_ERR_ARGUMENT;
  if (i == k) { for (int a = 0; a < 9; a++) cov[a] = res->cov_X[i][a]; return ACAL_OK; }
  const int m = ws->m;
  acal_real Ti[3 * ACAL_NUM_GLOBAL], Tk[3 * ACAL_NUM_GLOBAL];
  acal_refine_ainv_b(ws, i, Ti);
  acal_refine_ainv_b(ws, k, Tk);
  acal_real s2 = res->summary.sigma0_px * res->summary.sigma0_px;
  for (int r = 0; r < 3; r++) /* eq. (27) */
    for (int c = 0; c < 3; c++) {
      acal_real v = 0;
      for (int a = 0; a < m; a++)
        for (int d = 0; d < m; d++) v += Ti[r * m + a] * ws->D[a * m + d] * Tk[c * m + d];
      cov[3 * r + c] = s2 * v;
    }
  return ACAL_OK;
}

acal_status acal_covariance_point_global(const acal_workspace *ws, const acal_result *res,
                                         int i, acal_real cov[3 * ACAL_NUM_GLOBAL]) {
  if (!ws || !res || !cov || !res->has_covariance) return ACAL_ERR_ARGUMENT;
  if (i < 0 || i >= res->num_points) return ACAL_ERR_ARGUMENT;
  const int m = ws->m;
  acal_real T[3 * ACAL_NUM_GLOBAL];
  acal_refine_ainv_b(ws, i, T);
  acal_real s2 = res->summary.sigma0_px * res->summary.sigma0_px;
  for (int k = 0; k < 3 * ACAL_NUM_GLOBAL; k++) cov[k] = 0;
  /* eq. (28), with the minus sign of the block inverse that the text drops */
  for (int r = 0; r < 3; r++)
    for (int d = 0; d < m; d++) {
      acal_real v = 0;
      for (int a = 0; a < m; a++) v += T[r * m + a] * ws->D[a * m + d];
      cov[r * ACAL_NUM_GLOBAL + ws->active[d]] = -s2 * v;
    }
  return ACAL_OK;
}

/* The observations outlier rejection kept, in the order of their stations
 * (a counting sort into ws->obs_order; station s owns
 * obs_order[station_start[s] .. station_start[s + 1])), whatever the order
 * they were added in.  Sets and returns ws->num_clusters, the number of
 * stations with an observation. */
static int order_by_station(const acal_problem *p, acal_workspace *ws) {
  const int S = p->num_stations;
  acal_obs_index *start = ws->station_start;
  for (int s = 0; s <= S; s++) start[s] = 0;
  for (int k = 0; k < p->num_obs; k++)
    if (!acal_obs_rejected(ws, k)) start[p->obs[k].station + 1]++;
  int clusters = 0;
  for (int s = 0; s < S; s++) {
    clusters += start[s + 1] > 0;
    start[s + 1] = (acal_obs_index)(start[s + 1] + start[s]);
  }
  /* place each observation at its station's cursor; the cursors end at the
   * next station's start, so shift them back by one station */
  for (int k = 0; k < p->num_obs; k++)
    if (!acal_obs_rejected(ws, k)) ws->obs_order[start[p->obs[k].station]++] = (acal_obs_index)k;
  for (int s = S; s > 0; s--) start[s] = start[s - 1];
  start[0] = 0;
  ws->num_clusters = clusters;
  return clusters;
}

/* Station-clustered ("sandwich") covariance: the robot's pose error at a
 * station moves every point seen there the same way, which the Gauss-Markov
 * theorem's independent-noise assumption misses.  One cluster per station,
 * found by station index (sessions need not be grouped by station).  With the
 * per-station scores g_s = sum J^T psi(r) over the station's observations,
 * Cov = G/(G-1) sum_s (N^-1 g_s)(N^-1 g_s)^T.  Under a robust loss the score
 * is IRLS-weighted, psi(r) = w(r) r, and N is the same weighted normal matrix
 * (acal_covariance()'s) times the loss's relative curvature kappa (below);
 * with w = 1 it is least squares.  The solves N^-1 g_s are the reduction
 * (22)-(23): h_s = D (g0_s - sum_i T_i^T g_si) for the globals, A_i^-1 g_si -
 * T_i h_s for point i (T_i = A_i^-1 B_i), so Cov(X_i) = T_i C0 T_i^T + sum_s
 * [a a^T - a b^T - b a^T] with a = A_i^-1 g_si, b = T_i h_s, C0 = sum_s h_s
 * h_s^T: points not seen at a station get its T_i h_s term too. */
acal_status acal_covariance_station_robust(const acal_problem *p, acal_workspace *ws, acal_result *res) {
  if (!p || !ws || !res || !res->has_covariance) return ACAL_ERR_ARGUMENT;
  const int m = ws->m, N = p->num_points;
  if (order_by_station(p, ws) < 2) return ACAL_ERR_NO_REDUNDANCY;
  acal_real C0[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];
  memset(C0, 0, sizeof C0);
  for (int i = 0; i < N; i++) memset(res->cov_X[i], 0, sizeof res->cov_X[i]);
  for (int i = 0; i < N; i++) ws->dX[i][0] = ws->dX[i][1] = ws->dX[i][2] = 0; /* per-point scores g_si */
  acal_station_frame f;
  int last = -1;
  acal_real sum_w = 0, sum_h = 0;
  for (int s = 0; s < p->num_stations; s++) {
    const int lo = ws->station_start[s], hi = ws->station_start[s + 1];
    if (lo == hi) continue;
    acal_real v[ACAL_NUM_GLOBAL], h[ACAL_NUM_GLOBAL], T[3 * ACAL_NUM_GLOBAL];
    for (int a = 0; a < m; a++) v[a] = 0;
    for (int q = lo; q < hi; q++) { /* v = g0_s - sum_i T_i^T g_si */
      const acal_obs *o = &p->obs[ws->obs_order[q]];
      acal_station_frame_update(res->R_cg, res->t_cg, p->stations[s].R_g0j, p->stations[s].t_g0j, s, &last, &f);
      acal_real r[2], Jg[2 * ACAL_NUM_GLOBAL], Jx[6], w, gx[3];
      if (acal_residual(&res->camera, &f, res->X[o->point], o->u, o->v, r, Jg, Jx)) return ACAL_ERR_POINT_BEHIND;
      acal_refine_obs_loss(ws, r, &w); /* the score J^T w r: accumulate()'s sqrt(w) on both J and r */
      sum_w += w;
      sum_h += acal_refine_obs_curvature(ws, w);
      r[0] *= w; r[1] *= w;
      for (int a = 0; a < m; a++) v[a] += Jg[ws->active[a]] * r[0] + Jg[ACAL_NUM_GLOBAL + ws->active[a]] * r[1];
      for (int c = 0; c < 3; c++) {
        gx[c] = Jx[c] * r[0] + Jx[3 + c] * r[1];
        ws->dX[o->point][c] += gx[c];
      }
      acal_refine_ainv_b(ws, o->point, T);
      for (int a = 0; a < m; a++) v[a] -= T[a] * gx[0] + T[m + a] * gx[1] + T[2 * m + a] * gx[2];
    }
    for (int a = 0; a < m; a++) {
      h[a] = 0;
      for (int d = 0; d < m; d++) h[a] += ws->D[a * m + d] * v[d];
    }
    for (int a = 0; a < m; a++)
      for (int d = 0; d < m; d++) C0[a * m + d] += h[a] * h[d];
    for (int q = lo; q < hi; q++) { /* the a a^T - a b^T - b a^T of the points seen here */
      const int i = p->obs[ws->obs_order[q]].point;
      acal_real *gi = ws->dX[i];
      if (gi[0] == 0 && gi[1] == 0 && gi[2] == 0) continue; /* done (or a zero score: no term) */
      acal_refine_ainv_b(ws, i, T);
      acal_real av[3], bv[3];
      acal_mat3_vec(ws->pt[i].Ainv, gi, av);
      for (int r = 0; r < 3; r++) {
        bv[r] = 0;
        for (int d = 0; d < m; d++) bv[r] += T[r * m + d] * h[d];
      }
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) res->cov_X[i][3 * r + c] += av[r] * av[c] - av[r] * bv[c] - bv[r] * av[c];
      gi[0] = gi[1] = gi[2] = 0;
    }
  }
  const int G = ws->num_clusters;
  /* the bread: the weighted normal matrix N times sum psi' / sum w, the
   * loss's curvature relative to its IRLS weight (Huber, Robust Statistics,
   * 1981, ch. 7), which for Cauchy on Gaussian residuals is 0.81 */
  acal_real kappa = sum_h / sum_w;
  acal_real corr = (acal_real)G / (acal_real)(G - 1) / (kappa * kappa);
  for (int k = 0; k < ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL; k++) res->cov_global[k] = 0;
  for (int a = 0; a < m; a++)
    for (int d = 0; d < m; d++) res->cov_global[ws->active[a] * ACAL_NUM_GLOBAL + ws->active[d]] = corr * C0[a * m + d];
  global_sigmas(res);
  for (int i = 0; i < N; i++) { /* + T_i C0 T_i^T, the globals' share of every station */
    acal_real T[3 * ACAL_NUM_GLOBAL];
    acal_refine_ainv_b(ws, i, T);
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        acal_real x = 0;
        for (int a = 0; a < m; a++)
          for (int d = 0; d < m; d++) x += T[r * m + a] * C0[a * m + d] * T[c * m + d];
        res->cov_X[i][3 * r + c] = corr * (res->cov_X[i][3 * r + c] + x);
      }
    for (int k = 0; k < 3; k++) res->sigma_X[i][k] = R_SQRT(res->cov_X[i][4 * k]);
  }
  return ACAL_OK;
}
