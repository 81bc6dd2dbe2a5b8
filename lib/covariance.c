/* SPDX-License-Identifier: Apache-2.0 */
/* Covariances (Appendix): Gauss-Markov, eqs. (21), (24)-(28), from the
 * blocks of the normal equations (15) that the refinement accumulates, and
 * the station-clustered ("sandwich") covariance for robot pose errors that
 * every point of a station shares. */
#include "acal/stages.h"
#include "acal/geometry.h"
#include "acal/mount.h"
#include "acal/params.h"
#include "acal_math.h"
#include "linalg.h"
#include "refine.h"
#include "target.h"
#include <string.h>

/* sigma_camera, sigma_t and sigma_rpy from cov_global */
void acal_covariance_global_sigmas(acal_result *res) {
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
    acal_mat3_mul_bt(T, Einv, Crpy);
    for (int k = 0; k < 3; k++) res->sigma_rpy[k] = R_SQRT(Crpy[4 * k]);
  } else {
    for (int k = 0; k < 3; k++) res->sigma_rpy[k] = R_HUGE; /* gimbal lock */
  }
}

/* out (3x3) = Ti C Tk^T for the 3 x m blocks T = A^-1 B and C (m x m) */
static void tct(int m, const acal_real *Ti, const acal_real *C, const acal_real *Tk, acal_real out[9]) {
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) {
      acal_real v = 0;
      for (int a = 0; a < m; a++)
        for (int d = 0; d < m; d++) v += Ti[r * m + a] * C[a * m + d] * Tk[c * m + d];
      out[3 * r + c] = v;
    }
}

acal_status acal_covariance(const acal_problem *p, acal_workspace *ws, acal_result *res) {
  if (!p || !ws || !res || !p->finished) return ACAL_ERR_ARGUMENT;
  acal_workspace_set_model(ws, res->model);
  acal_summary *s = &res->summary;
  acal_status st = acal_refine_check_sizes(p, ws, res);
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
  s->robot_sigma_px = s->robot_sigma_mm = s->robot_sigma_deg = 0;
  s->sigma_kind = ACAL_SIGMA_GAUSS_MARKOV;
  for (int k = 0; k < ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL; k++) res->cov_global[k] = 0;
  for (int a = 0; a < m; a++) /* eq. (25) */
    for (int d = 0; d < m; d++)
      res->cov_global[ws->active[a] * ACAL_NUM_GLOBAL + ws->active[d]] = s2 * ws->D[a * m + d];
  acal_covariance_global_sigmas(res);
  for (int i = 0; i < N; i++) { /* eq. (26): A^-1 + A^-1 B D B^T A^-1 */
    acal_real T3[3 * ACAL_NUM_GLOBAL];
    acal_refine_ainv_b(ws, i, T3);
    tct(m, T3, ws->D, T3, res->cov_X[i]);
    for (int k = 0; k < 9; k++) res->cov_X[i][k] = s2 * (res->cov_X[i][k] + ws->pt[i].Ainv[k]);
    for (int k = 0; k < 3; k++) res->sigma_X[i][k] = R_SQRT(res->cov_X[i][4 * k]);
  }
#if ACAL_MAX_TARGETS
  acal_target_covariance(ws, res, s2);
#endif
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
  tct(m, Ti, ws->D, Tk, cov); /* eq. (27) */
#if ACAL_MAX_TARGETS
  if (ws->pt[i].target >= 0 && ws->pt[i].target == ws->pt[k].target) { /* and what they share through their target */
    acal_real c[9];
    acal_target_point_cross(ws, i, k, c);
    for (int a = 0; a < 9; a++) cov[a] += c[a];
  }
#endif
  for (int a = 0; a < 9; a++) cov[a] *= s2;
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
 * obs_order[station_start[s] .. station_start[s + 1])), by point within a
 * station, whatever the order they were added in.  Sets and returns ws->num_clusters, the number of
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
  for (int s = 0; s < S; s++) { /* each station's observations by point (insertion: usually in order) */
    acal_obs_index *ord = ws->obs_order;
    const int lo = start[s], hi = start[s + 1];
    for (int q = lo + 1; q < hi; q++) {
      const acal_obs_index k = ord[q];
      int e = q;
      for (; e > lo && p->obs[ord[e - 1]].point > p->obs[k].point; e--) ord[e] = ord[e - 1];
      ord[e] = k;
    }
  }
  ws->num_clusters = clusters;
  return clusters;
}

/* C (na x nc, row stride ldc) += f X^T Y for X (rows x na, stride ldx) and
 * Y (rows x nc, stride ldy): the products of the leverage correction. */
static void acc_tn(acal_real *C, int ldc, int na, int nc, int rows, const acal_real *X, int ldx,
                   const acal_real *Y, int ldy, acal_real f) {
  for (int a = 0; a < na; a++)
    for (int d = 0; d < nc; d++) {
      acal_real v = 0;
      for (int e = 0; e < rows; e++) v += X[e * ldx + a] * Y[e * ldy + d];
      C[a * ldc + d] += f * v;
    }
}

/* Station s's kept observation k, IRLS-weighted as accumulate() weights it:
 * Jx = sqrt(w) dr/dX (2 x 3), and Er = [E r] (2 x m+1): E = sqrt(w)
 * dr/dglobals - Jx T_i (the active globals' rows reduced by the point's
 * block, T_i = A_i^-1 B_i, given), r = sqrt(w) r.  G (2 x 6, if given):
 * sqrt(w) dr / d(t, w) of the flange pose error exp(t, w) at the station
 * (acal_sim's T_bg exp(t, w), in the flange's axes, w about its origin): the
 * point moves by Q (t + w x L) in the hand-eye's gripper frame, L the point
 * in the flange frame; eye-in-hand Q = -I (inv(T_bg) moves), eye-to-hand the
 * dual's gripper frame is the base, Q = R_bg.  Its sign does not matter. */
static acal_status station_obs(const acal_problem *p, const acal_workspace *ws, const acal_result *res,
                               int s, int k, const acal_real *T, acal_station_frame *f, int *last,
                               acal_real *Er, acal_real Jx[6], acal_real *w, acal_real *G) {
  const int m = ws->m;
  const acal_obs *o = &p->obs[k];
  acal_real Jg[2 * ACAL_NUM_GLOBAL], r[2];
  acal_station_frame_update(res->R_cg, res->t_cg, p->stations[s].R_g0j, p->stations[s].t_g0j, s, last, f);
  if (acal_residual(&res->camera, f, res->X[o->point], o->u, o->v, r, Jg, Jx)) return ACAL_ERR_POINT_BEHIND;
  acal_refine_obs_loss(ws, r, w);
  const acal_real sw = R_SQRT(*w);
  for (int a = 0; a < 6; a++) Jx[a] *= sw;
  if (ACAL_ROBOT_NOISE && G) {
    const acal_station *S = &p->stations[s];
    acal_real Y[3], L[3], Q[9], v[3], a[3];
    acal_mat3_vec(f->W, res->X[o->point], Y);
    for (int e = 0; e < 3; e++) Y[e] += f->b[e];
    acal_mat3_vec(res->R_cg, Y, L); /* the point in the gripper frame */
    acal_mat3_identity(Q);
    for (int e = 0; e < 3; e++) L[e] += res->t_cg[e];
    if (p->mount == ACAL_MOUNT_EYE_TO_HAND) { /* T_bg = H' T_bg0 */
      acal_mat3_mul(S->R_g0j, p->R_bg0, Q);
      acal_mat3_vec(S->R_g0j, p->t_bg0, v);
      for (int e = 0; e < 3; e++) v[e] = L[e] - v[e] - S->t_g0j[e];
      acal_mat3_tvec(Q, v, L);
    }
    for (int e = 0; e < 2; e++) { /* row e: Jx W^T R_cg^T Q [I, -[L]x] (dr/dY = Jx W^T) */
      acal_mat3_vec(f->W, Jx + 3 * e, v);
      acal_mat3_vec(res->R_cg, v, a);
      acal_mat3_tvec(Q, a, G + 6 * e);
      acal_vec3_cross(L, G + 6 * e, G + 6 * e + 3);
    }
  }
  for (int e = 0; e < 2; e++) {
    for (int a = 0; a < m; a++) Er[e * (m + 1) + a] = Jg[e * ACAL_NUM_GLOBAL + ws->active[a]] * sw;
    Er[e * (m + 1) + m] = r[e] * sw;
  }
  for (int e = 0; e < 2; e++) /* E -= Jx T */
    for (int a = 0; a < m; a++) Er[e * (m + 1) + a] -= Jx[3 * e] * T[a] + Jx[3 * e + 1] * T[m + a] + Jx[3 * e + 2] * T[2 * m + a];
  return ACAL_OK;
}

/* One point's observations at station s, obs_order[q0 .. q1), and Mi =
 * (A_i - UU)^-1, UU = sum Jx^T Jx, the inverse of the point's normal block
 * without the station.  The first pass (K given): adds E^T r to v1, E^T E +
 * UE^T Mi UE to K (E^T Q^-1 E; UE = sum Jx^T E, 3 x m), UE^T Mi Ur to zc (Ur =
 * sum Jx^T r; with v1 that is E^T Q^-1 r), and w and the loss's curvature to
 * sums[0], sums[1]; returns -1 if the block without the station is singular
 * (the point is determined by this station alone).  The second pass: the
 * point's scores, Jx^T r = Ur into ws->dX and Jx^T r* = (I + UU Mi)(Ur + UE y)
 * into ws->Xtrial (r* = Q^-1 (r + E y); Mi = 0 if not corrected).  With mom
 * (the robot-noise moments, acal_covariance_robot_noise()): the first pass
 * adds G^T G, G^T r, the residuals' count and r^T r to mom[0..35],
 * mom[36..41], mom[49], mom[50], the second G^T r* (r* = r + E y + Jx Mi u) and r^T r* to
 * mom[42..47], mom[48]. */
static int point_at_station(const acal_problem *p, acal_workspace *ws, const acal_result *res, int s, int q0, int q1,
                            const acal_real *y, int corrected, acal_station_frame *f, int *last, acal_real *K,
                            acal_real *zc, acal_real *v1, acal_real *sums, acal_real *mom, acal_status *st) {
  const int m = ws->m, m1 = m + 1, i = p->obs[ws->obs_order[q0]].point;
  /* UEr = [UE Ur] (3 x m+1), UU; MU = Mi [UE Ur]; JG = sum Jx^T G (3 x 6) */
  acal_real T[3 * ACAL_NUM_GLOBAL], UEr[3 * ACAL_NUM_GLOBAL + 3], MU[3 * ACAL_NUM_GLOBAL + 3], UU[9], Am[9], Mi[9], JG[18];
  acal_refine_ainv_b(ws, i, T);
  memset(UEr, 0, sizeof UEr);
  memset(UU, 0, sizeof UU);
  memset(Mi, 0, sizeof Mi);
  memset(JG, 0, sizeof JG);
  for (int q = q0; q < q1; q++) {
    acal_real Er[2 * ACAL_NUM_GLOBAL + 2], Jx[6], w, G[12], e[2]; /* [E r] (2 x m+1) */
    *st = station_obs(p, ws, res, s, ws->obs_order[q], T, f, last, Er, Jx, &w, ACAL_ROBOT_NOISE && mom ? G : NULL);
    if (*st) return -1;
    acc_tn(UEr, m1, 3, m1, 2, Jx, 3, Er, m1, 1);
    acc_tn(UU, 3, 3, 3, 2, Jx, 3, Jx, 3, 1);
    if (K) {
      acc_tn(K, m, m, m, 2, Er, m1, Er, m1, 1);
      acc_tn(v1, 1, m, 1, 2, Er, m1, Er + m, m1, 1);
      sums[0] += w;
      sums[1] += acal_refine_obs_curvature(ws, w);
      if (ACAL_ROBOT_NOISE && mom) {
        acc_tn(mom, 6, 6, 6, 2, G, 6, G, 6, 1);
        acc_tn(mom + 36, 1, 6, 1, 2, G, 6, Er + m, m1, 1);
        acc_tn(mom + 50, 1, 1, 1, 2, Er + m, m1, Er + m, m1, 1);
        mom[49] += 2;
      }
    } else if (ACAL_ROBOT_NOISE && mom) { /* e = r + E y */
      for (int c = 0; c < 2; c++) {
        e[c] = Er[c * m1 + m];
        for (int a = 0; a < m; a++) e[c] += Er[c * m1 + a] * y[a];
      }
      acc_tn(mom + 42, 1, 6, 1, 2, G, 6, e, 1, 1);
      acc_tn(mom + 48, 1, 1, 1, 2, Er + m, m1, e, 1, 1);
      acc_tn(JG, 6, 3, 6, 2, Jx, 3, G, 6, 1);
    }
  }
  for (int a = 0; a < 9; a++) Am[a] = ws->pt[i].A[a] - UU[a];
  /* a target's point: its block without the station is the target's, which
   * the other points share; left uncorrected (the plain residuals) */
  if (corrected && (ACAL_ON_TARGET(&ws->pt[i]) || acal_sym3_inverse(Am, Mi))) return -1;
  memset(MU, 0, sizeof MU);
  acc_tn(MU, m1, 3, m1, 3, Mi, 3, UEr, m1, 1);
  if (K) { /* K += UE^T Mi UE, zc += UE^T Mi Ur */
    acc_tn(K, m, m, m, 3, UEr, m1, MU, m1, 1);
    acc_tn(zc, 1, m, 1, 3, UEr, m1, MU + m, m1, 1);
    return 0;
  }
  /* u = Ur + UE y and c = Mi u = MU [y; 1] */
  acal_real c[3];
  for (int e = 0; e < 3; e++) {
    acal_real u = UEr[e * m1 + m];
    ws->dX[i][e] += u;
    c[e] = MU[e * m1 + m];
    for (int a = 0; a < m; a++) { u += UEr[e * m1 + a] * y[a]; c[e] += MU[e * m1 + a] * y[a]; }
    ws->Xtrial[i][e] += u;
  }
  acc_tn(ws->Xtrial[i], 1, 3, 1, 3, UU, 3, c, 1, 1);
  if (ACAL_ROBOT_NOISE && mom) { /* + (Jx^T G)^T c, r^T Jx c = Ur^T c */
    acc_tn(mom + 42, 1, 6, 1, 3, JG, 6, c, 1, 1);
    for (int e = 0; e < 3; e++) mom[48] += UEr[e * m1 + m] * c[e];
  }
  return 0;
}

/* Station s's scores (its observations obs_order[lo .. hi), by point),
 * solved through the reduction: h1 = D E^T r from the residuals, h3 from the
 * leave-out residuals r* = (I - H_ss)^-1 r, which is y itself (D E^T r* = D
 * (z + K y) = D S y with S - K the matrix y solves with); h3 = h1 where the
 * correction is not possible.  The points' scores Jx^T r and Jx^T r* go to
 * ws->dX and ws->Xtrial.  Returns 1 if corrected. */
static int station_scores(const acal_problem *p, acal_workspace *ws, const acal_result *res, int s, int lo, int hi,
                          acal_station_frame *f, int *last, acal_real *sums, acal_real *mom,
                          acal_real h1[ACAL_NUM_GLOBAL], acal_real h3[ACAL_NUM_GLOBAL], acal_status *st) {
  const int m = ws->m;
  const acal_obs_index *ord = ws->obs_order;
  acal_real *K = ws->B0, v1[ACAL_NUM_GLOBAL], zc[ACAL_NUM_GLOBAL]; /* B0 is free once the normal equations are reduced */
  int ok = 1;
  *st = ACAL_OK;
  for (int a = 0; a < m; a++) { zc[a] = v1[a] = h3[a] = 0; for (int d = 0; d < m; d++) K[a * m + d] = 0; }
  for (int pass = 0; pass < 2; pass++) {
    for (int q0 = lo, q1; q0 < hi; q0 = q1) {
      for (q1 = q0 + 1; q1 < hi && p->obs[ord[q1]].point == p->obs[ord[q0]].point; q1++) {}
      if (point_at_station(p, ws, res, s, q0, q1, h3, ok, f, last, pass ? NULL : K, zc, v1, sums, mom, st)) {
        if (*st || pass) return 0;
        ok = 0;
      }
    }
    if (pass) break;
    for (int a = 0; a < m; a++) { h1[a] = 0; zc[a] += v1[a]; } /* z = E^T Q^-1 r */
    acc_tn(h1, 1, m, 1, m, ws->D, m, v1, 1, 1);
    /* y = (S - K)^-1 z: S - K is the reduced matrix without the station */
    for (int a = 0; a < m * m; a++) K[a] = ws->S[a] - K[a];
    if (ok && acal_spd_solve(m, K, zc, h3)) ok = 0;
    if (!ok) for (int a = 0; a < m; a++) h3[a] = 0; /* y = 0: r* = r */
  }
  if (!ok) for (int a = 0; a < m; a++) h3[a] = h1[a];
  return ok;
}

/* C (n x n) += f (x y^T + y x^T) / 2 */
static void sym_add(acal_real *C, int n, const acal_real *x, const acal_real *y, acal_real f) {
  for (int a = 0; a < n; a++)
    for (int d = 0; d < n; d++) C[a * n + d] += f * (x[a] * y[d] + y[a] * x[d]) / 2;
}

/* The station-clustered terms into C0 (m x m) and res->cov_X (without the
 * globals' share), sym(x1 x3^T) = (x1 x3^T + x3 x1^T) / 2 by station, or
 * x3 x3^T with cr3 set; returns the kappa of the bread in *kappa. */
static acal_status cluster_terms(const acal_problem *p, acal_workspace *ws, acal_result *res, int cr3,
                                 acal_real *C0, acal_real *kappa) {
  const int m = ws->m, N = p->num_points;
  for (int a = 0; a < ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL; a++) C0[a] = 0;
  for (int i = 0; i < N; i++) {
    memset(res->cov_X[i], 0, sizeof res->cov_X[i]);
    for (int c = 0; c < 3; c++) ws->dX[i][c] = ws->Xtrial[i][c] = 0; /* per-point scores, plain and leave-out */
  }
#if ACAL_MAX_TARGETS
  memset(res->cov_target, 0, sizeof res->cov_target); /* the targets' own terms, summed in the solve's unknowns */
#endif
  ws->num_uncorrected = 0;
  acal_station_frame f;
  int last = -1;
  acal_real sums[2] = {0, 0}; /* sum w, sum psi' */
  for (int s = 0; s < p->num_stations; s++) {
    const int lo = ws->station_start[s], hi = ws->station_start[s + 1];
    if (lo == hi) continue;
    acal_real h1[ACAL_NUM_GLOBAL], h3[ACAL_NUM_GLOBAL], T[3 * ACAL_NUM_GLOBAL];
    acal_status st;
    if (!station_scores(p, ws, res, s, lo, hi, &f, &last, sums, NULL, h1, h3, &st)) {
      if (st) return st;
      ws->num_uncorrected++;
    }
    if (cr3) for (int a = 0; a < m; a++) h1[a] = h3[a];
    sym_add(C0, m, h1, h3, 1);
#if ACAL_MAX_TARGETS
    acal_real gT[ACAL_MAX_TARGETS][2][ACAL_TARGET_UNKNOWNS]; /* the targets' scores at the station */
    memset(gT, 0, sizeof gT);
#endif
    for (int q = lo; q < hi; q++) { /* sym(a1 a3^T - a1 b3^T - b1 a3^T) of the points seen here */
      const int i = p->obs[ws->obs_order[q]].point;
      acal_real *g1 = ws->dX[i], *g3 = ws->Xtrial[i];
      if (g1[0] == 0 && g1[1] == 0 && g1[2] == 0 && g3[0] == 0 && g3[1] == 0 && g3[2] == 0) continue; /* done */
      if (cr3) for (int c = 0; c < 3; c++) g1[c] = g3[c];
#if ACAL_MAX_TARGETS
      if (ACAL_ON_TARGET(&ws->pt[i])) { /* its target's score instead: the target is the unknown */
        acal_target_point_score(ws, i, g1, gT[ws->pt[i].target][0]);
        acal_target_point_score(ws, i, g3, gT[ws->pt[i].target][1]);
        for (int c = 0; c < 3; c++) g1[c] = g3[c] = 0;
        continue;
      }
#endif
      acal_refine_ainv_b(ws, i, T);
      acal_real a1[3], a3[3], b1[3], b3[3];
      acal_mat3_vec(ws->pt[i].Ainv, g1, a1);
      acal_mat3_vec(ws->pt[i].Ainv, g3, a3);
      for (int r = 0; r < 3; r++) {
        b1[r] = b3[r] = 0;
        for (int d = 0; d < m; d++) { b1[r] += T[r * m + d] * h1[d]; b3[r] += T[r * m + d] * h3[d]; }
        b3[r] = a3[r] - b3[r];
      }
      sym_add(res->cov_X[i], 3, a1, b3, 1); /* sym(a1 (a3 - b3)^T) - sym(b1 a3^T) */
      sym_add(res->cov_X[i], 3, b1, a3, -1);
      for (int c = 0; c < 3; c++) g1[c] = g3[c] = 0;
    }
#if ACAL_MAX_TARGETS
    for (int k = 0; k < ACAL_MAX_TARGETS; k++)
      if (ws->tg[k].n) acal_target_cluster_station(ws, k, gT[k][0], gT[k][1], h1, h3, res->cov_target[k]);
#endif
  }
  *kappa = sums[1] / sums[0];
  return ACAL_OK;
}

/* cov_X[i] = corr (cov_X[i] + T_i C0 T_i^T), C0 = res->cov_global (m x m):
 * the globals' share of every station; 1 if every variance is positive */
static int globals_share(const acal_workspace *ws, acal_result *res, int N, acal_real corr) {
  int positive = 1;
  for (int i = 0; i < N; i++) {
    acal_real T[3 * ACAL_NUM_GLOBAL], x[9];
    acal_refine_ainv_b(ws, i, T);
    tct(ws->m, T, res->cov_global, T, x);
    for (int k = 0; k < 9; k++) res->cov_X[i][k] = corr * (res->cov_X[i][k] + x[k]);
    for (int k = 0; k < 3; k++) positive &= res->cov_X[i][4 * k] > 0;
  }
  return positive;
}

/* res->cov_global, m x m while summed, times corr, spread to the ACAL_P_*
 * layout, and the sigmas */
static void spread(const acal_workspace *ws, acal_result *res, int N, acal_real corr) {
  const int m = ws->m;
  acal_real *C0 = res->cov_global;
  /* in place, last first: the active indices ascend, so an entry's place is
   * at or after its compact index and after every earlier one's */
  for (int a = m - 1; a >= 0; a--)
    for (int d = m - 1; d >= 0; d--) {
      acal_real v = corr * C0[a * m + d];
      C0[a * m + d] = 0;
      C0[ws->active[a] * ACAL_NUM_GLOBAL + ws->active[d]] = v;
    }
  acal_covariance_global_sigmas(res);
  for (int i = 0; i < N; i++)
    for (int k = 0; k < 3; k++) res->sigma_X[i][k] = R_SQRT(res->cov_X[i][4 * k]);
}

/* Station-clustered ("sandwich") covariance: the robot's pose error at a
 * station moves every point seen there the same way, which the Gauss-Markov
 * theorem's independent-noise assumption misses.  One cluster per station,
 * found by station index (sessions need not be grouped by station).
 *
 * With the stations' scores g_s = J_s^T r_s (J, r weighted by sqrt(w) of the
 * IRLS weight w under a robust loss; w = 1 for least squares), the plain
 * sandwich N^-1 sum_s g_s g_s^T N^-1 is biased low when the stations are few
 * against the unknowns: the fit pulls each station's residuals towards its
 * own observations, E[r_s r_s^T] = sigma^2 (I - H_ss) with H_ss = J_s N^-1
 * J_s^T the station's block of the hat matrix (Bell and McCaffrey 2002).  The
 * leave-station-out residuals r*_s = (I - H_ss)^-1 r_s undo that (the
 * jackknife's, MacKinnon and White 1985, CR3), but squared they overshoot by
 * the same factor; the cross product g_s g*_s^T with g*_s = J_s^T r*_s has
 * E = sigma^2 J_s^T J_s exactly under independent noise, as CR2 (Bell and
 * McCaffrey's (I - H_ss)^-1/2 on both sides) has, without its matrix square
 * root.  So Cov = kappa^-2 N^-1 sum_s sym(g_s g*_s^T) N^-1, and, if that is
 * not positive on its diagonal (a few stations dominating), the CR3
 * (G-1)/G kappa^-2 N^-1 sum_s g*_s g*_s^T N^-1, which always is.
 *
 * r*_s without the 2n x 2n matrix: H_ss = P + E D E^T with E = J0 - Jx T_i
 * the rows reduced by their point (T_i = A_i^-1 B_i), D eq. (24), and P
 * block diagonal by point, Jx A_i^-1 Jx^T.  Woodbury twice: (I - P)^-1 = I +
 * Jx (A_i - Jx^T Jx)^-1 Jx^T by point (the point's block without the
 * station), and r* = Q^-1 (r + E y) with Q = I - P, y = (S - E^T Q^-1 E)^-1
 * E^T Q^-1 r, S - E^T Q^-1 E the reduced matrix (23) without the station.  A
 * station with a point determined by it alone (its block without the
 * station singular) keeps r* = r; ws->num_uncorrected counts them.  D E^T
 * r*, the globals' share, is y itself.  Cost: two passes over a station's
 * observations (the second for the points' Jx^T r*) and an m x m Cholesky.
 *
 * N^-1 is acal_covariance()'s weighted normal matrix times kappa = sum psi' /
 * sum w, the loss's curvature relative to its IRLS weight (Huber, Robust
 * Statistics, 1981, ch. 7; for Cauchy on Gaussian residuals 0.81).  The
 * solves N^-1 g_s are the reduction (22)-(23): h_s = D (g0_s - sum_i T_i^T
 * g_si) for the globals, A_i^-1 g_si - T_i h_s for point i, so Cov(X_i) =
 * T_i C0 T_i^T + sum_s sym[a a*^T - a b*^T - b a*^T] with a = A_i^-1 g_si, b
 * = T_i h_s, C0 = sum_s sym(h_s h*_s^T): points not seen at a station get its
 * T_i h_s term too. */
acal_status acal_covariance_station_robust(const acal_problem *p, acal_workspace *ws, acal_result *res) {
  if (!p || !ws || !res || !res->has_covariance) return ACAL_ERR_ARGUMENT;
  const int m = ws->m, N = p->num_points;
  if (order_by_station(p, ws) < 2) return ACAL_ERR_NO_REDUNDANCY;
  const int G = ws->num_clusters;
  acal_real *C0 = res->cov_global, corr = 1; /* m x m while summed, then spread to the ACAL_P_* layout */
  for (int cr3 = 0; cr3 < 2; cr3++) {
    acal_real kappa;
    acal_status st = cluster_terms(p, ws, res, cr3, C0, &kappa);
    if (st) return st;
    corr = (cr3 ? (acal_real)(G - 1) / (acal_real)G : 1) / (kappa * kappa);
    /* The leverage-corrected cross product is unbiased but need not be
     * positive definite (with few stations for the unknowns: rwhe-kuka1's 18
     * rotated stations); CR3 is by construction.  B0 is free here. */
    acal_real b[ACAL_NUM_GLOBAL] = {0}, x[ACAL_NUM_GLOBAL];
    memcpy(ws->B0, C0, sizeof(acal_real) * (size_t)(m * m));
    int positive = acal_spd_solve(m, ws->B0, b, x) == 0;
    positive &= globals_share(ws, res, N, corr);
    ws->cluster_cr3 = cr3;
    if (positive) break;
  }
#if ACAL_MAX_TARGETS
  acal_target_cluster_finish(ws, res, N, corr, C0); /* C0 still m x m */
#endif
  spread(ws, res, N, corr);
  res->summary.sigma_kind = ACAL_SIGMA_STATION_CLUSTERED;
  return ACAL_OK;
}

/* The robot-noise model's variance components: the image's, the flange's
 * translation per axis and its rotation per axis (ROBOT_GROUP maps G's
 * columns t_x t_y t_z w_x w_y w_z onto them after the image's). */
enum { ROBOT_NC = 3, ROBOT_PASSES = 5 }; /* the moments' pass, then four scoring steps */
static const unsigned char ROBOT_GROUP[7] = {0, 1, 1, 1, 2, 2, 2};

/* Station s's share of the robot-noise term with the flange components c
 * (per column of G): the globals' solves h_k = D E^T g_k (g_k column k of
 * G) into C0 (m x m) as sum c_k h_k h_k^T, then, by point seen there, a_k =
 * A_i^-1 Jx^T g_k and b_k = T_i h_k into cov_X[i] as sum c_k (a a^T - a
 * b^T - b a^T) (the b b^T terms are T_i C0 T_i^T, added at the end). */
static acal_status robot_station(const acal_problem *p, acal_workspace *ws, acal_result *res, int lo, int hi,
                                 const acal_real c[6], acal_station_frame *f, int *last) {
  const int m = ws->m, m1 = m + 1, s = p->obs[ws->obs_order[lo]].station;
  acal_real *q = ws->B0, h[ACAL_NUM_GLOBAL]; /* q: E^T g_k, then h_k in place (6 x m, in B0: less stack) */
  memset(q, 0, 6 * (size_t)m * sizeof *q);
  for (int pass = 0; pass < 2; pass++) {
    for (int q0 = lo, q1; q0 < hi; q0 = q1) {
      const int i = p->obs[ws->obs_order[q0]].point;
      acal_real T[3 * ACAL_NUM_GLOBAL], U[18], Er[2 * ACAL_NUM_GLOBAL + 2], Jx[6], G[12], w, a[3], b[3];
      acal_refine_ainv_b(ws, i, T);
      memset(U, 0, sizeof U);
      for (q1 = q0; q1 < hi && p->obs[ws->obs_order[q1]].point == i; q1++) {
        acal_status st = station_obs(p, ws, res, s, ws->obs_order[q1], T, f, last, Er, Jx, &w, G);
        if (st) return st;
        if (pass) acc_tn(U, 3, 6, 3, 2, G, 6, Jx, 3, 1); /* G^T Jx */
        else acc_tn(q, m, 6, m, 2, G, 6, Er, m1, 1);     /* G^T E */
      }
      for (int k = 0; pass && k < 6; k++) {
        acal_mat3_vec(ws->pt[i].Ainv, U + 3 * k, a);
        for (int r = 0; r < 3; r++) {
          b[r] = 0;
          for (int d = 0; d < m; d++) b[r] += T[r * m + d] * q[k * m + d];
        }
        sym_add(res->cov_X[i], 3, a, a, c[k]);
        sym_add(res->cov_X[i], 3, a, b, -2 * c[k]);
      }
    }
    if (pass) break;
    for (int k = 0; k < 6; k++) {
      memset(h, 0, sizeof h);
      acc_tn(h, 1, m, 1, m, ws->D, m, q + k * m, 1, 1);
      memcpy(q + k * m, h, (size_t)m * sizeof *h);
      sym_add(res->cov_global, m, h, h, c[k]);
    }
  }
  return ACAL_OK;
}

/* Station s's figures for the variance components from mom (point_at_station()):
 * the flange correction the station's leave-out residuals show, xi* = -N^-1
 * G^T r* (N = G^T G), N^-1, and the residuals' sum of squares left after
 * the station's own correction, r^T r - r^T G N^-1 G^T r.  0, or -1 if N is
 * singular (a station that sees too little to correct its pose). */
static int station_correction(const acal_real mom[51], acal_real xi[6], acal_real x1[6], acal_real Ni[36], acal_real *rss) {
  acal_real work[36];
  if (acal_spd_inverse(6, mom, Ni, work)) return -1;
  *rss = mom[50];
  for (int a = 0; a < 6; a++) {
    xi[a] = x1[a] = 0;
    for (int b = 0; b < 6; b++) { xi[a] -= Ni[6 * a + b] * mom[42 + b]; x1[a] -= Ni[6 * a + b] * mom[36 + b]; }
  }
  for (int a = 0; a < 6; a++) *rss += mom[36 + a] * x1[a];
  return 0;
}

/* The components by the moments of the residuals, for cells whose stations
 * see too few points to correct their poses (the paper's two points): min
 * sum_s ||sym(r*_s r_s^T) - V_s||_F^2 over (s_px, s_t, s_r) >= 0, linear in
 * them (M x = v, M and v the Frobenius products of I, g_k g_k^T and sym(r*
 * r^T): 2 n_s, |g_k|^2, (g_k^T g_l)^2, r*^T r, (g_k^T r*)(g_k^T r)), by
 * trying the supports with s_px in. */
static void robot_moments_fit(const acal_real M[ROBOT_NC * ROBOT_NC], const acal_real v[ROBOT_NC], acal_real x[ROBOT_NC]) {
  acal_real best = R_HUGE;
  for (int mask = 1; mask < 1 << ROBOT_NC; mask += 2) { /* the support with the least cost -v^T x */
    acal_real A[ROBOT_NC * ROBOT_NC], b[ROBOT_NC], y[ROBOT_NC], cost = 0;
    int n = 0, id[ROBOT_NC] = {0}, ok = 1;
    for (int a = 0; a < ROBOT_NC; a++) if (mask >> a & 1) id[n++] = a;
    for (int a = 0; a < n; a++) {
      b[a] = v[id[a]];
      for (int d = 0; d < n; d++) A[a * n + d] = M[id[a] * ROBOT_NC + id[d]];
    }
    if (acal_spd_solve(n, A, b, y)) continue;
    for (int a = 0; a < n; a++) { ok &= y[a] >= 0; cost -= v[id[a]] * y[a]; }
    if (!ok || cost >= best) continue;
    best = cost;
    for (int a = 0; a < ROBOT_NC; a++) x[a] = 0;
    for (int a = 0; a < n; a++) x[id[a]] = y[a];
  }
}

/* Covariance with the robot's pose noise modelled (docs/algorithm.md, "The
 * robot's pose noise"): V_s = s_px I + G_s C G_s^T for station s's weighted
 * residuals, G_s = d r_s / d(flange pose error) (station_obs()), C =
 * diag(s_t I3, s_r I3) in the flange's axes; Cov = kappa^-2 N^-1 (sum_s
 * J_s^T V_s J_s) N^-1 = kappa^-2 (s_px N^-1 + N^-1 sum_s B_s C B_s^T N^-1),
 * B_s = J_s^T G_s.
 *
 * The components from the stations' own pose corrections (variance
 * components at the station level, REML-like in that the image noise's
 * degrees of freedom leave out what the fit and the corrections took):
 * - s_px from the residuals left after each station's own 6-DoF correction
 *   (which the flange noise cannot reach): sum_s rss_s / (n - 6 S - (m -
 *   6) n / n_all), the fit's unknowns but the 6 of a common correction (a
 *   hand-eye change) by the share of the observations at the stations
 *   corrected;
 * - the flange's from the corrections the station's residuals show, xi_s
 *   = -N_s^-1 G_s^T r_s, and those its leave-station-out residuals r*_s =
 *   (I - H_ss)^-1 r_s show (station_scores()), xi*_s: the fit pulls xi_s
 *   towards 0 by what it absorbs, xi*_s carries the fit's own error, and
 *   their cross product has E[sym(xi_s xi*_s^T)] = s_px N_s^-1 + C to first
 *   order in the leverage (as E[r r*] = sigma^2 for one observation).  With
 *   it in place of xi xi^T: first the moments, sum xi_t . xi*_t - s_px
 *   tr(N^-1)_tt over 3 S, then four steps of Fisher scoring of the Gaussian
 *   likelihood in (s_t, s_r), each a pass over the observations (nothing
 *   per station is kept: no memory beyond the sums), each without the
 *   stations whose chi-square against the last components is beyond
 *   chi2_6(0.999).
 * The moment fit of sym(r* r^T) over the observations this replaces
 * confused the components where the robot dominates (20 points, large
 * motions, 0.1 px: 0.77 of a 0.2 mm flange noise; 3.8 times the image noise
 * and 0.68 of a 0.2 deg one).  What remains: under rotation noise the fit
 * bends the camera and points with it, which no station's rigid correction
 * undoes (1.38 times the image noise eye-in-hand, and a translation noise
 * of 0.28 mm that is not there; docs/algorithm.md).  Where fewer than 3
 * stations, or fewer than half of them, see enough points to correct their
 * pose (the paper's two points give 4 equations for 6), or the image noise
 * would keep less than a fifth of their equations (three points: none),
 * that moment fit gives the components (robot_moments_fit()). */
acal_status acal_covariance_robot_noise(const acal_problem *p, acal_workspace *ws, acal_result *res) {
  if (!ACAL_ROBOT_NOISE) return ACAL_ERR_NOT_BUILT;
  if (!p || !ws || !res || !res->has_covariance) return ACAL_ERR_ARGUMENT;
  const int m = ws->m, N = p->num_points;
  if (order_by_station(p, ws) < 2) return ACAL_ERR_NO_REDUNDANCY;
  acal_real sums[2] = {0, 0}, x[ROBOT_NC] = {0}, rss = 0, obs = 0, mt[2] = {0, 0}, tr[2] = {0, 0}, wt[2] = {0, 0};
  acal_real M[ROBOT_NC * ROBOT_NC] = {0}, v[ROBOT_NC] = {0}, all = 0;
  int seen = 0;
  acal_station_frame f;
  int last = -1, used = 0, by_stations = 1;
  ws->num_uncorrected = 0;
  /* a station beyond chi2_6 at 0.999 against the last components is left out of the next step: a wrong pose is not the robot's noise */
  const acal_real wild = R_C(22.458); /* chi2_6 at 0.999 */
  acal_real U0[2] = {0, 0}, I0[2] = {0, 0};
  for (int pass = 0; pass < ROBOT_PASSES; pass++) {
    acal_real F[4] = {0}, g[2] = {0}, dummy[2] = {0, 0};
    for (int s = 0; s < p->num_stations; s++) {
      const int lo = ws->station_start[s], hi = ws->station_start[s + 1];
      acal_real mom[51] = {0}, h1[ACAL_NUM_GLOBAL], h3[ACAL_NUM_GLOBAL], xi[6], x1[6], Ni[36], r2;
      acal_status st;
      if (lo == hi) continue;
      if (!station_scores(p, ws, res, s, lo, hi, &f, &last, pass ? dummy : sums, mom, h1, h3, &st)) {
        if (st) return st;
        if (!pass) ws->num_uncorrected++;
      }
      if (!pass) {
        all += mom[49];
        M[0] += mom[49];
        v[0] += mom[48];
        for (int k = 0; k < 6; k++) {
          const int g = ROBOT_GROUP[k + 1];
          M[g] += mom[7 * k];
          M[g * ROBOT_NC] += mom[7 * k];
          v[g] += mom[36 + k] * mom[42 + k];
          for (int l = 0; l < 6; l++) M[g * ROBOT_NC + ROBOT_GROUP[l + 1]] += mom[6 * k + l] * mom[6 * k + l];
        }
        seen++;
      }
      if (station_correction(mom, xi, x1, Ni, &r2)) continue;
      if (!pass) {
        rss += r2;
        obs += mom[49];
        used++;
        for (int a = 0; a < 6; a++) { /* each axis weighted by its information squared: the weakly seen directions are noise */
          const acal_real w = 1 / (Ni[7 * a] * Ni[7 * a]);
          mt[a / 3] += w * xi[a] * x1[a]; tr[a / 3] += w * Ni[7 * a]; wt[a / 3] += w;
        }
        continue;
      }
      /* scoring: V = s_px Ni + C, score_k = (u^T E_k u - tr(V^-1 E_k)) / 2,
       * F_kl = tr(V^-1 E_k V^-1 E_l) / 2 with u = V^-1 xi, E_k the axes of k */
      acal_real V[36], Vi[36], work[36], u[6], u1[6];
      for (int a = 0; a < 36; a++) V[a] = x[0] * Ni[a];
      for (int a = 0; a < 6; a++) V[7 * a] += x[1 + a / 3];
      if (acal_spd_inverse(6, V, Vi, work)) continue;
      acal_real c2 = 0;
      for (int a = 0; a < 6; a++) {
        u[a] = u1[a] = 0;
        for (int b = 0; b < 6; b++) { u[a] += Vi[6 * a + b] * xi[b]; u1[a] += Vi[6 * a + b] * x1[b]; }
        c2 += u[a] * x1[a];
      }
      if (c2 > wild) continue;
      for (int a = 0; a < 6; a++) {
        g[a / 3] += (u[a] * u1[a] - Vi[7 * a]) / 2;
        for (int b = 0; b < 6; b++) F[2 * (a / 3) + b / 3] += Vi[6 * a + b] * Vi[6 * a + b] / 2;
      }
      for (int k = 0; pass == ROBOT_PASSES - 1 && k < 2; k++) { /* the score test of component k at 0 */
        acal_real V0[36];
        memcpy(V0, V, sizeof V0);
        for (int a = 3 * k; a < 3 * k + 3; a++) V0[7 * a] -= x[1 + k];
        if (acal_spd_inverse(6, V0, Vi, work)) continue;
        for (int a = 3 * k; a < 3 * k + 3; a++) {
          acal_real ua = 0, u1a = 0;
          for (int b = 0; b < 6; b++) { ua += Vi[6 * a + b] * xi[b]; u1a += Vi[6 * a + b] * x1[b]; }
          U0[k] += (ua * u1a - Vi[7 * a]) / 2;
          for (int b = 3 * k; b < 3 * k + 3; b++) I0[k] += Vi[6 * a + b] * Vi[6 * a + b] / 2;
        }
      }
    }
    if (!pass) {
      /* the fit's unknowns but the hand-eye's 6 by the corrected stations' share of the observations */
      const acal_real dof = obs - 6 * (acal_real)used - (acal_real)(m + 3 * N - 6) * (all > 0 ? obs / all : 0);
      if (used < 3 || 2 * used < seen || !(dof > R_C(0.2) * obs)) { /* too few points a station to correct its pose */
        robot_moments_fit(M, v, x);
        by_stations = 0;
        break;
      }
      x[0] = rss / dof;
      for (int k = 0; k < 2; k++) { const acal_real d = (mt[k] - x[0] * tr[k]) / wt[k]; x[1 + k] = d > 0 ? d : 0; }
      continue;
    }
    acal_real step[2];
    if (acal_spd_solve(2, F, g, step)) break;
    for (int k = 0; k < 2; k++) x[1 + k] = x[1 + k] + step[k] > 0 ? x[1 + k] + step[k] : 0;
  }
  /* A component the data do not show (its score at 0 within one-sided 5%)
   * is 0: the estimate, kept >= 0, is biased up where it is 0, and a few
   * hundredths of a mm of it raised the sigmas of a 10-point cell by 40%. */
  for (int k = 0; by_stations && k < 2; k++)
    if (!(U0[k] > R_C(1.645) * R_SQRT(I0[k]))) x[1 + k] = 0;
  acal_real c[6], *C0 = res->cov_global;
  for (int k = 0; k < 6; k++) c[k] = x[ROBOT_GROUP[k + 1]];
  for (int a = 0; a < m * m; a++) C0[a] = x[0] * ws->D[a]; /* s_px N^-1 */
  for (int i = 0; i < N; i++)
    for (int k = 0; k < 9; k++) res->cov_X[i][k] = x[0] * ws->pt[i].Ainv[k];
  for (int s = 0; s < p->num_stations; s++) {
    const int lo = ws->station_start[s], hi = ws->station_start[s + 1];
    acal_status st = lo < hi ? robot_station(p, ws, res, lo, hi, c, &f, &last) : ACAL_OK;
    if (st) return st;
  }
  const acal_real kappa = sums[1] / sums[0];
  globals_share(ws, res, N, 1 / (kappa * kappa));
  spread(ws, res, N, 1 / (kappa * kappa));
  res->summary.robot_sigma_px = R_SQRT(x[0]);
  res->summary.robot_sigma_mm = R_SQRT(x[1]);
  res->summary.robot_sigma_deg = R_SQRT(x[2]) * (acal_real)ACAL_RAD2DEG;
  res->summary.sigma_kind = ACAL_SIGMA_ROBOT_NOISE;
  return ACAL_OK;
}
