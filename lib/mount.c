/* SPDX-License-Identifier: Apache-2.0 */
/* Results in the user's frames for both camera mounts (include/acal/mount.h). */
#include "acal/mount.h"
#include "acal/geometry.h"
#include "acal/stages.h"

acal_status acal_point_user_frame(const acal_problem *p, const acal_workspace *ws, const acal_result *res,
                                  int i, acal_real X[3], acal_real cov[9]) {
  if (!p || !res || !X || i < 0 || i >= res->num_points || !p->finished) return ACAL_ERR_ARGUMENT;
  const int to_hand = p->mount == ACAL_MOUNT_EYE_TO_HAND;
  /* X_u = M (R Xc + t) + m: M = R_bg0 (in hand) or R_bg0^T (to hand) */
  acal_real M[9], MR[9], y[3], d[3];
  const acal_real zero[3] = {0, 0, 0};
  if (to_hand) {
    for (int k = 0; k < 9; k++) M[k] = p->R_bg0[3 * (k % 3) + k / 3];
    acal_vec3_sub(res->t_cg, p->t_bg0, d);
  } else {
    acal_pose_copy(p->R_bg0, res->t_cg, M, d);
  }
  acal_mat3_vec_add(res->R_cg, res->X[i], d, y);
  acal_mat3_vec_add(M, y, to_hand ? zero : p->t_bg0, X);
  if (!cov) return ACAL_OK;
  if (!ws || !res->has_covariance) return ACAL_ERR_ARGUMENT;
  /* Jacobian of X_u in [X (3), w (3), t (3)]; w is the body increment of R,
   * R exp([w]x), so d(R exp(w) Xc)/dw = -R [Xc]x. */
  acal_mat3_mul(M, res->R_cg, MR);
  const acal_real *c = res->X[i];
  acal_real Xx[9] = {0, -c[2], c[1], c[2], 0, -c[0], -c[1], c[0], 0}, Jw[9];
  acal_mat3_mul(MR, Xx, Jw);
  acal_real J[3][9];
  for (int r = 0; r < 3; r++)
    for (int k = 0; k < 3; k++) {
      J[r][k] = MR[3 * r + k];
      J[r][3 + k] = -Jw[3 * r + k];
      J[r][6 + k] = M[3 * r + k];
    }
  /* joint covariance of [X, w, t]: cov_X, eq. (28), and the globals' block */
  acal_real C[3 * ACAL_NUM_GLOBAL], S[9][9];
  acal_status st = acal_covariance_point_global(ws, res, i, C);
  if (st != ACAL_OK) return st;
  const int g[6] = {ACAL_P_W1, ACAL_P_W2, ACAL_P_W3, ACAL_P_T1, ACAL_P_T2, ACAL_P_T3};
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) S[a][b] = res->cov_X[i][3 * a + b];
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 6; b++) S[a][3 + b] = S[3 + b][a] = C[a * ACAL_NUM_GLOBAL + g[b]];
  for (int a = 0; a < 6; a++)
    for (int b = 0; b < 6; b++) S[3 + a][3 + b] = res->cov_global[g[a] * ACAL_NUM_GLOBAL + g[b]];
  for (int r = 0; r < 3; r++)
    for (int s = 0; s < 3; s++) {
      acal_real v = 0;
      for (int a = 0; a < 9; a++)
        for (int b = 0; b < 9; b++) v += J[r][a] * S[a][b] * J[s][b];
      cov[3 * r + s] = v;
    }
  return ACAL_OK;
}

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
