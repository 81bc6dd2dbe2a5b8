/* SPDX-License-Identifier: Apache-2.0 */
/* Reliability: robust scale, data snooping (Baarda's w-test) and the report
 * of weak parameters, all on the Gauss-Markov blocks the solver already has. */
#include "acal/calibrate.h"
#include "acal/geometry.h"
#include "acal_math.h"
#include "refine.h"
#include "reliability.h"
#include "workspace.h"
#include <string.h>

/* Robust per-coordinate sigma of the residuals (Huber's "proposal 2" fixed
 * point): s^2 = sum min(|r|^2, (c s)^2) / (n E[min(chi2_2, c^2)]), c = 2.5;
 * for a 2-D Gaussian residual E[min(chi2_2, c^2)] = 2 (1 - exp(-c^2/2)). */
acal_real acal_robust_sigma(const acal_problem *p, const acal_workspace *ws, const acal_result *res) {
  const acal_real c = R_C(2.5), beta = 2 * (1 - R_EXP(-c * c / 2));
  acal_real s2 = 0;
  int n = 0;
  for (int pass = 0; pass < 12; pass++) {
    acal_station_frame f;
    int last = -1;
    acal_real sum = 0, lim = c * c * s2;
    n = 0;
    for (int k = 0; k < p->num_obs; k++) {
      const acal_obs *o = &p->obs[k];
      if (acal_obs_rejected(ws, k)) continue;
      acal_problem_frame(p, res->R_cg, res->t_cg, o->station, &last, &f);
      acal_real r[2];
      if (acal_residual(&res->camera, &f, res->X[o->point], o->u, o->v, r, 0, 0)) continue;
      acal_real r2 = r[0] * r[0] + r[1] * r[1];
      sum += (pass == 0 || r2 < lim) ? r2 : lim;
      n++;
    }
    if (n == 0) return 1;
    acal_real next = (pass == 0) ? sum / (2 * (acal_real)n) : sum / ((acal_real)n * beta);
    if (pass > 0 && R_FABS(next - s2) <= R_C(1e-4) * s2) { s2 = next; break; }
    s2 = next;
  }
  return s2 > 0 ? R_SQRT(s2) : ACAL_EPS;
}

/* Largest |w| of observation k's two coordinates; -1 if it cannot be tested
 * (leverage ~1, or behind the camera).  Needs the undamped blocks, A_i^-1 and
 * D of acal_covariance().  q_vv = 1 - a^T Q a with Q = N^-1 in blocks:
 * a^T Q a = v^T D v + a_x^T A^-1 a_x, v = a_0 - (A^-1 B)^T a_x. */
static acal_real wtest(const acal_problem *p, const acal_workspace *ws, const acal_result *res,
                       const acal_station_frame *f, int k, acal_real sigma0) {
  const acal_obs *o = &p->obs[k];
  const int m = ws->m;
  acal_real r[2], Jg[2 * ACAL_NUM_GLOBAL], Jx[6];
  if (acal_residual(&res->camera, f, res->X[o->point], o->u, o->v, r, Jg, Jx)) return -1;
  const acal_point_block *b = &ws->pt[o->point];
  acal_real wmax = 0, T[3 * ACAL_NUM_GLOBAL];
  acal_refine_ainv_b(ws, o->point, T);
  for (int row = 0; row < 2; row++) {
    const acal_real *ax = Jx + 3 * row;
    acal_real v[ACAL_NUM_GLOBAL], Aa[3];
    for (int d = 0; d < m; d++) {
      acal_real u = 0;
      for (int c = 0; c < 3; c++) u += T[c * m + d] * ax[c]; /* (A^-1 B)^T a_x, column d */
      v[d] = Jg[row * ACAL_NUM_GLOBAL + ws->active[d]] - u;
    }
    acal_mat3_vec(b->Ainv, ax, Aa);
    acal_real q = acal_vec3_dot(ax, Aa);
    for (int a = 0; a < m; a++) {
      acal_real Dv = 0;
      for (int d = 0; d < m; d++) Dv += ws->D[a * m + d] * v[d];
      q += v[a] * Dv;
    }
    acal_real qvv = 1 - q;
    if (!(qvv > R_C(1e-3))) return -1;
    acal_real w = R_FABS(r[row]) / (sigma0 * R_SQRT(qvv));
    if (w > wmax) wmax = w;
  }
  return wmax;
}

int acal_snoop(const acal_problem *p, acal_workspace *ws, const acal_result *res, acal_real w_critical) {
  acal_real sigma0 = res->summary.sigma0_px;
  if (!(sigma0 > 0)) return 0;
  acal_station_frame f;
  acal_real wmax = 0;
  for (int pass = 0; pass < 2; pass++) {
    int last = -1, rejected = 0;
    for (int k = 0; k < p->num_obs; k++) {
      const acal_obs *o = &p->obs[k];
      if (acal_obs_rejected(ws, k)) continue;
      acal_problem_frame(p, res->R_cg, res->t_cg, o->station, &last, &f);
      acal_real w = wtest(p, ws, res, &f, k, sigma0);
      if (pass == 0) { if (w > wmax) wmax = w; continue; }
      /* Reject what is significant and near the largest: a gross error also
       * inflates its neighbours' w (masking), so those wait for the re-solve.
       * A point keeps at least 3 observations. */
      if (w > w_critical && w >= R_C(0.5) * wmax && ws->pt[o->point].nobs > 3) {
        ws->rejected[k >> 3] |= (uint8_t)(1u << (k & 7));
        ws->pt[o->point].nobs--;
        ws->num_rejected++;
        rejected++;
      }
    }
    if (pass == 0 && !(wmax > w_critical)) return 0;
    if (pass == 1) return rejected;
  }
  return 0;
}

void acal_assess(const acal_problem *p, const acal_options *o, acal_result *res) {
  acal_summary *s = &res->summary;
  acal_real rc = R_C(0.5) * R_SQRT((acal_real)p->width * (acal_real)p->width + (acal_real)p->height * (acal_real)p->height);
  acal_real zbar = 0;
  for (int i = 0; i < res->num_points; i++) zbar += R_FABS(res->X[i][2]);
  zbar = res->num_points ? zbar / (acal_real)res->num_points : 1;
  acal_real f = R_C(0.5) * (res->camera.fx + res->camera.fy);
  /* image effect at the corner of a 1-sigma change, px */
  acal_real per[ACAL_NUM_GLOBAL] = {[ACAL_P_U0] = 1, [ACAL_P_V0] = 1, [ACAL_P_FX] = rc / res->camera.fx,
                                    [ACAL_P_FY] = rc / res->camera.fy, [ACAL_P_K1] = rc * rc * rc,
                                    [ACAL_P_P1] = 2 * rc * rc, [ACAL_P_P2] = 2 * rc * rc,
                                    [ACAL_P_W1] = f, [ACAL_P_W2] = f, [ACAL_P_W3] = f,
                                    [ACAL_P_T1] = f / zbar, [ACAL_P_T2] = f / zbar, [ACAL_P_T3] = f / zbar};
  if (res->camera.lens == ACAL_LENS_OPENCV) { /* dimensionless, at the normalized corner radius rn */
    acal_real rn = rc / f, rn2 = rn * rn;
    per[ACAL_P_K1] = f * rn * rn2; per[ACAL_P_K2] = per[ACAL_P_K1] * rn2; per[ACAL_P_K3] = per[ACAL_P_K2] * rn2;
    per[ACAL_P_P1] = per[ACAL_P_P2] = 2 * f * rn2;
  }
  uint32_t weak = 0; /* a local: s->weak |= in the loop made -Os compile the loop twice (160 B) */
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    acal_real var = res->cov_global[k * ACAL_NUM_GLOBAL + k];
    s->sigma_effect_px[k] = 0;
    if (var <= 0) continue; /* excluded by the model */
    acal_real effect = R_SQRT(var) * per[k];
    s->sigma_effect_px[k] = effect;
    if (s->inflation[k] > o->max_inflation || !(effect <= o->max_sigma_px)) weak |= 1u << k;
  }
  s->weak = weak;
}
