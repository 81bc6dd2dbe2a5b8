/* SPDX-License-Identifier: Apache-2.0 */
/* Results in the user's frames for both camera mounts (include/acal/mount.h). */
#include "acal/mount.h"
#include "acal/geometry.h"
#include "acal/stages.h"
#include "refine.h"
#include "target.h"

/* X_u = M (R_cg X_c0 + d) + m: the user frame from <c0> */
static void user_map(const acal_problem *p, const acal_result *res, acal_real M[9], acal_real d[3], acal_real m[3]) {
  if (p->mount == ACAL_MOUNT_EYE_TO_HAND) {
    for (int k = 0; k < 9; k++) M[k] = p->R_bg0[3 * (k % 3) + k / 3];
    acal_vec3_sub(res->t_cg, p->t_bg0, d);
    m[0] = m[1] = m[2] = 0;
  } else {
    acal_pose_copy(p->R_bg0, res->t_cg, M, d);
    for (int k = 0; k < 3; k++) m[k] = p->t_bg0[k];
  }
}

acal_status acal_point_user_frame(const acal_problem *p, const acal_workspace *ws, const acal_result *res,
                                  int i, acal_real X[3], acal_real cov[9]) {
  if (!p || !res || !X || i < 0 || i >= res->num_points || !p->finished) return ACAL_ERR_ARGUMENT;
  /* X_u = M (R Xc + t) + m: M = R_bg0 (in hand) or R_bg0^T (to hand) */
  acal_real M[9], MR[9], y[3], d[3], mu[3];
  user_map(p, res, M, d, mu);
  acal_mat3_vec_add(res->R_cg, res->X[i], d, y);
  acal_mat3_vec_add(M, y, mu, X);
  if (!cov) return ACAL_OK;
  if (!ws || !res->has_covariance) return ACAL_ERR_ARGUMENT;
  /* Jacobian of X_u in [X (3), w (3), t (3)]; w is the body increment of R,
   * R exp([w]x), so d(R exp(w) Xc)/dw = -R [Xc]x. */
  acal_mat3_mul(M, res->R_cg, MR);
  const acal_real *c = res->X[i];
  acal_real Xx[9] = {0, -c[2], c[1], c[2], 0, -c[0], -c[1], c[0], 0}, Jw[9];
  acal_mat3_mul(MR, Xx, Jw);
  /* Cov = J_X Own J_X^T + K C0 K^T, K = J_X T - J_g over the active
   * globals (T = A_i^-1 B_i, J_g the hand-eye's columns [-Jw, M]), C0 =
   * s2 D the globals' covariance and Own = cov_X - s2 T D T^T the point's
   * own share: eqs. (26)-(28), the point-global term being -s2 T D.  The
   * clustered and robot-noise covariances keep no point-global term, and
   * Gauss-Markov's beside their variances is no covariance (a negative
   * variance in the base frame): the Gauss-Markov matrix (Own = s2 A_i^-1)
   * scaled by the point's variance ratio, trace(cov_X) over its
   * Gauss-Markov trace. */
  const int m = ws->m, gm = res->summary.sigma_kind == ACAL_SIGMA_GAUSS_MARKOV;
  const acal_real s2 = res->summary.sigma0_px * res->summary.sigma0_px;
  acal_real T[3 * ACAL_NUM_GLOBAL], K[3 * ACAL_NUM_GLOBAL], KD[3 * ACAL_NUM_GLOBAL], TD[3 * ACAL_NUM_GLOBAL];
  acal_real own[9], JO[9], tr_gm = 0, tr = 0;
  acal_refine_ainv_b(ws, i, T);
  for (int r = 0; r < 3; r++)
    for (int e = 0; e < m; e++) {
      const int g = ws->active[e];
      acal_real v = 0;
      for (int k = 0; k < 3; k++) v += MR[3 * r + k] * T[k * m + e];
      if (g >= ACAL_P_W1 && g <= ACAL_P_W3) v += Jw[3 * r + g - ACAL_P_W1];
      if (g >= ACAL_P_T1 && g <= ACAL_P_T3) v -= M[3 * r + g - ACAL_P_T1];
      K[r * m + e] = v;
      KD[r * m + e] = TD[r * m + e] = 0;
    }
  for (int r = 0; r < 3; r++)
    for (int e = 0; e < m; e++)
      for (int h = 0; h < m; h++) { KD[r * m + e] += K[r * m + h] * ws->D[h * m + e]; TD[r * m + e] += T[r * m + h] * ws->D[h * m + e]; }
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      acal_real tdt = 0;
      for (int e = 0; e < m; e++) tdt += TD[a * m + e] * T[b * m + e];
      own[3 * a + b] = gm ? res->cov_X[i][3 * a + b] - s2 * tdt : s2 * ws->pt[i].Ainv[3 * a + b];
      if (a == b) { tr_gm += s2 * (ws->pt[i].Ainv[4 * a] + tdt); tr += res->cov_X[i][4 * a]; }
    }
  const acal_real scale = gm ? 1 : tr_gm > 0 ? tr / tr_gm : 0;
  acal_mat3_mul(MR, own, JO);
  for (int r = 0; r < 3; r++)
    for (int q = 0; q < 3; q++) {
      acal_real v = 0;
      for (int k = 0; k < 3; k++) v += JO[3 * r + k] * MR[3 * q + k];
      for (int e = 0; e < m; e++) v += s2 * KD[r * m + e] * K[q * m + e];
      cov[3 * r + q] = scale * v;
    }
  return ACAL_OK;
}

#if ACAL_MAX_TARGETS
acal_status acal_target_user_frame(const acal_problem *p, const acal_workspace *ws, const acal_result *res,
                                   int k, acal_real R[9], acal_real t[3], acal_real cov[36]) {
  if (!p || !res || !R || !t || !p->finished || k < 0 || k >= res->num_targets || k >= ACAL_MAX_TARGETS ||
      !res->target[k].used)
    return ACAL_ERR_ARGUMENT;
  const acal_target_pose *tp = &res->target[k];
  acal_real M[9], MR[9], d[3], mu[3], y[3];
  user_map(p, res, M, d, mu);
  acal_mat3_mul(M, res->R_cg, MR);
  acal_mat3_mul(MR, tp->R, R);
  acal_mat3_vec_add(res->R_cg, tp->t, d, y);
  acal_mat3_vec_add(M, y, mu, t);
  if (!cov) return ACAL_OK;
  if (!ws || !res->has_covariance || ws->tg[k].n == 0) return ACAL_ERR_ARGUMENT;
  /* Jacobian of [t_u, e] in [w_cg, t_cg, w_T, t_T]: R_cg exp(w) = exp([R_cg w]x) R_cg, so
   * e = M R_cg (w + w_T) and t_u moves by M R_cg (dt_T - [t_T]x w) + M dt_cg */
  acal_real J[6][12] = {{0}}, Tx[9], MRT[9];
  const acal_real *c = tp->t;
  Tx[0] = 0; Tx[1] = -c[2]; Tx[2] = c[1]; Tx[3] = c[2]; Tx[4] = 0; Tx[5] = -c[0]; Tx[6] = -c[1]; Tx[7] = c[0]; Tx[8] = 0;
  acal_mat3_mul(MR, Tx, MRT);
  for (int r = 0; r < 3; r++)
    for (int q = 0; q < 3; q++) {
      J[r][q] = -MRT[3 * r + q];
      J[r][3 + q] = M[3 * r + q];
      J[r][9 + q] = MR[3 * r + q];
      J[3 + r][q] = MR[3 * r + q];
      J[3 + r][6 + q] = MR[3 * r + q];
    }
  /* covariance of [w_cg, t_cg, w_T, t_T]: the globals', the target's, and
   * their cross-covariance -A_T^-1 B_T C_globals (as eq. 28 for a point) */
  const int g[6] = {ACAL_P_W1, ACAL_P_W2, ACAL_P_W3, ACAL_P_T1, ACAL_P_T2, ACAL_P_T3};
  const acal_target_block *tb = &ws->tg[k];
  acal_real S[12][12];
  for (int a = 0; a < 6; a++)
    for (int b = 0; b < 6; b++) {
      S[a][b] = res->cov_global[g[a] * ACAL_NUM_GLOBAL + g[b]];
      S[6 + a][6 + b] = res->cov_target[k][a * ACAL_TARGET_UNKNOWNS + b];
    }
  acal_real X[6 * 6];
  for (int a = 0; a < 6; a++)
    for (int b = 0; b < 6; b++) {
      acal_real v = 0;
      for (int e = 0; e < ws->m; e++) v += tb->AinvB[a * ACAL_NUM_GLOBAL + e] * res->cov_global[ws->active[e] * ACAL_NUM_GLOBAL + g[b]];
      X[6 * a + b] = -v;
    }
  acal_target_origin_rows(ws, k, X, 6, 6); /* in the unknowns of cov_target */
  for (int a = 0; a < 6; a++)
    for (int b = 0; b < 6; b++) S[6 + a][b] = S[b][6 + a] = X[6 * a + b];
  for (int r = 0; r < 6; r++)
    for (int q = 0; q < 6; q++) {
      acal_real v = 0;
      for (int a = 0; a < 12; a++)
        for (int b = 0; b < 12; b++) v += J[r][a] * S[a][b] * J[q][b];
      cov[6 * r + q] = v;
    }
  return ACAL_OK;
}
#endif

void acal_station_frame_mount(int32_t mount, const acal_real Rcg[9], const acal_real tcg[3], const acal_real R_bg0[9],
                              const acal_real t_bg0[3], const acal_real R_bg[9], const acal_real t_bg[3],
                              acal_station_frame *f) {
  if (mount != ACAL_MOUNT_EYE_TO_HAND) { acal_station_frame_at(Rcg, tcg, R_bg0, t_bg0, R_bg, t_bg, f); return; }
  /* the dual poses inv(T_bg) (acal_mount) */
  acal_real R0[9], t0[3], Rj[9], tj[3];
  acal_pose_invert(R_bg0, t_bg0, R0, t0);
  acal_pose_invert(R_bg, t_bg, Rj, tj);
  acal_station_frame_at(Rcg, tcg, R0, t0, Rj, tj, f);
}
