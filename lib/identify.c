/* SPDX-License-Identifier: Apache-2.0 */
/* Model identification by the F-test, Sec. III-A, eqs. (16)-(19). */
#include "acal/identify.h"
#include "acal/params.h"
#include "acal_math.h"
#include "linalg.h"

/* log Gamma(x), x > 0: Lanczos (g = 7, n = 9), about 15 digits; own code so
 * that no libm global (signgam) is touched. */
static acal_real log_gamma(acal_real x) {
  static const acal_real c[9] = {R_C(0.99999999999980993), R_C(676.5203681218851), R_C(-1259.1392167224028),
                                 R_C(771.32342877765313), R_C(-176.61502916214059), R_C(12.507343278686905),
                                 R_C(-0.13857109526572012), R_C(9.9843695780195716e-6), R_C(1.5056327351493116e-7)};
  if (x < R_C(0.5)) /* reflection */
    return R_LOG(ACAL_PI / R_FABS(R_SIN(ACAL_PI * x))) - log_gamma(1 - x);
  x -= 1;
  acal_real s = c[0], t = x + R_C(7.5);
  for (int k = 1; k < 9; k++) s += c[k] / (x + (acal_real)k);
  return R_C(0.91893853320467274) + (x + R_C(0.5)) * R_LOG(t) - t + R_LOG(s);
}

/* Continued fraction for I_x(a, b) (modified Lentz), Numerical Recipes 6.4. */
static acal_real betacf(acal_real a, acal_real b, acal_real x) {
  const acal_real tiny = R_C(1e-30), eps = R_C(4) * ACAL_EPS;
  acal_real qab = a + b, qap = a + 1, qam = a - 1, c = 1, d = 1 - qab * x / qap;
  if (R_FABS(d) < tiny) d = tiny;
  d = 1 / d;
  acal_real h = d;
  for (int m = 1; m <= 300; m++) {
    acal_real m2 = (acal_real)(2 * m);
    acal_real aa = (acal_real)m * (b - (acal_real)m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d; if (R_FABS(d) < tiny) d = tiny;
    c = 1 + aa / c; if (R_FABS(c) < tiny) c = tiny;
    d = 1 / d; h *= d * c;
    aa = -(a + (acal_real)m) * (qab + (acal_real)m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d; if (R_FABS(d) < tiny) d = tiny;
    c = 1 + aa / c; if (R_FABS(c) < tiny) c = tiny;
    d = 1 / d;
    acal_real del = d * c;
    h *= del;
    if (R_FABS(del - 1) <= eps) break;
  }
  return h;
}

acal_real acal_betai(acal_real a, acal_real b, acal_real x) {
  if (!(a > 0) || !(b > 0) || !(x >= 0) || !(x <= 1)) return (acal_real)NAN;
  if (x == 0 || x == 1) return x;
  acal_real lbt = log_gamma(a + b) - log_gamma(a) - log_gamma(b) + a * R_LOG(x) + b * R_LOG(1 - x);
  acal_real bt = R_EXP(lbt);
  /* the continued fraction converges fast for x < (a + 1) / (a + b + 2) */
  if (x < (a + 1) / (a + b + 2)) return bt * betacf(a, b, x) / a;
  return 1 - bt * betacf(b, a, 1 - x) / b;
}

acal_real acal_f_cdf(acal_real x, acal_real d1, acal_real d2) {
  if (!(d1 > 0) || !(d2 > 0) || acal_isfinite(x) == 0) return (acal_real)NAN;
  if (x <= 0) return 0;
  return acal_betai(d1 / 2, d2 / 2, d1 * x / (d1 * x + d2));
}

acal_real acal_f_quantile(acal_real p, acal_real d1, acal_real d2) {
  if (!(p > 0) || !(p < 1) || !(d1 > 0) || !(d2 > 0)) return (acal_real)NAN;
  /* bisection on y = d1 x / (d1 x + d2) in (0, 1), where the cdf is I_y(d1/2, d2/2):
   * monotone and bounded, so it cannot fail; then x = d2 y / (d1 (1 - y)) */
  acal_real lo = 0, hi = 1;
  for (int it = 0; it < 200; it++) {
    acal_real mid = R_C(0.5) * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (acal_betai(d1 / 2, d2 / 2, mid) < p) lo = mid; else hi = mid;
  }
  acal_real y = R_C(0.5) * (lo + hi);
  return d2 * y / (d1 * (1 - y));
}

/* Wald statistic theta' V^-1 theta / q of the q distortion terms from
 * ACAL_P_K1 + first, V from r's covariance; in correlation form, so that the
 * terms' very different units do not matter.  -1 if V is singular. */
static int wald(const acal_result *r, int first, int q, acal_real *W) {
  const acal_real th[3] = {r->camera.k1, r->camera.p1, r->camera.p2};
  acal_real s[3], z[3], C[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, Ci[9];
  for (int a = 0; a < q; a++) {
    int ia = ACAL_P_K1 + first + a;
    s[a] = R_SQRT(r->cov_global[ia * ACAL_NUM_GLOBAL + ia]);
    if (!(s[a] > 0) || !acal_isfinite(s[a])) return -1;
    z[a] = th[first + a] / s[a];
  }
  for (int a = 0; a < q; a++)
    for (int d = 0; d < q; d++)
      C[3 * a + d] = r->cov_global[(ACAL_P_K1 + first + a) * ACAL_NUM_GLOBAL + ACAL_P_K1 + first + d] / (s[a] * s[d]);
  if (acal_sym3_inverse(C, Ci)) return -1;
  acal_real w = 0;
  for (int a = 0; a < q; a++)
    for (int d = 0; d < q; d++) w += z[a] * Ci[3 * a + d] * z[d];
  *W = w / (acal_real)q;
  return acal_isfinite(*W) ? 0 : -1;
}

/* Wald statistic of the lens coefficients in mask (bits ACAL_P_*) of r, as
 * wald() for any number of them.  -1 if their covariance is singular. */
static int wald_mask(const acal_result *r, uint32_t mask, acal_real *W) {
  int idx[ACAL_NUM_CAMERA], q = 0;
  for (int k = 0; k < ACAL_NUM_CAMERA; k++)
    if (mask & (1u << k)) idx[q++] = k;
  if (!q) return -1;
  acal_real s[ACAL_NUM_CAMERA], z[ACAL_NUM_CAMERA], zb[ACAL_NUM_CAMERA], x[ACAL_NUM_CAMERA];
  acal_real C[ACAL_NUM_CAMERA * ACAL_NUM_CAMERA];
  for (int a = 0; a < q; a++) {
    s[a] = R_SQRT(r->cov_global[idx[a] * ACAL_NUM_GLOBAL + idx[a]]);
    if (!(s[a] > 0) || !acal_isfinite(s[a])) return -1;
    z[a] = zb[a] = acal_param_value(r, idx[a]) / s[a];
  }
  for (int a = 0; a < q; a++)
    for (int d = 0; d < q; d++) C[q * a + d] = r->cov_global[idx[a] * ACAL_NUM_GLOBAL + idx[d]] / (s[a] * s[d]);
  if (acal_spd_solve(q, C, zb, x)) return -1;
  acal_real w = 0;
  for (int a = 0; a < q; a++) w += z[a] * x[a];
  *W = w / (acal_real)q;
  return acal_isfinite(*W) ? 0 : -1;
}

static int popcount32(uint32_t m) {
  int n = 0;
  for (; m; m &= m - 1) n++;
  return n;
}

_Static_assert(ACAL_LENS_MAX_MODELS <= ACAL_IDENTIFY_MAX_MODELS, "every model of a lens has its place");

/* A lens other than the paper's: its nested chain (acal_lenses[]), each model
 * against the largest that calibrated (the full one when it does, run last
 * so that res holds it). */
static acal_status identify_nested(const acal_problem *p, const acal_options *o, acal_real alpha,
                                   acal_workspace *ws, acal_result *res, acal_identification *id) {
  const acal_lens_info *lens = &acal_lenses[acal_model_lens(o->model)];
  const acal_model *chain = lens->models;
  const int nm = lens->num_models;
  acal_options oo = *o;
  int dof[ACAL_IDENTIFY_MAX_MODELS], top = -1;
  id->num_models = nm;
  for (int k = 0; k < nm; k++) {
    id->models[k] = chain[k];
    oo.model = chain[k];
    id->run_status[k] = acal_calibrate(p, &oo, ws, res);
    id->cost[k] = id->run_status[k] == ACAL_OK ? res->summary.final_cost : 0;
    dof[k] = res->summary.equations - res->summary.unknowns;
    if (id->run_status[k] == ACAL_OK) top = k;
  }
  if (top < 0) return id->run_status[nm - 1];
  int chosen = top, G = ws->num_clusters, tested = 0;
  const uint32_t mtop = acal_model_mask(chain[top]);
  if (o->station_robust_sigma && !o->f_test && top == nm - 1 && G > 2) {
    /* res holds the full model's run with its station-robust covariance */
    id->station_robust = o->station_robust_sigma;
    id->dof = G - 1;
    tested = 1;
    for (int m = 0; m < top && tested; m++) {
      uint32_t left = mtop & ~acal_model_mask(chain[m]);
      if (wald_mask(res, left, &id->F[m])) { tested = 0; break; }
      id->F_crit[m] = acal_f_quantile(1 - alpha, (acal_real)popcount32(left), (acal_real)id->dof);
    }
    if (!tested) { id->station_robust = 0; for (int m = 0; m < nm - 1; m++) id->F[m] = id->F_crit[m] = 0; }
  }
  if (!tested && top > 0) {
    id->dof = dof[top];
    acal_real s2 = id->cost[top] / (acal_real)id->dof;
    for (int m = 0; m < top; m++) {
      if (id->run_status[m] != ACAL_OK) continue;
      int q = popcount32(mtop & ~acal_model_mask(chain[m]));
      id->F[m] = (id->cost[m] - id->cost[top]) / (acal_real)q / s2; /* eqs. (16)-(17), generalised */
      id->F_crit[m] = acal_f_quantile(1 - alpha, (acal_real)q, (acal_real)id->dof);
    }
  }
  /* the smallest model not rejected against the largest */
  for (int m = 0; m < top; m++)
    if ((id->run_status[m] == ACAL_OK || id->station_robust) && id->F_crit[m] > 0 && id->F[m] <= id->F_crit[m]) { chosen = m; break; }
  id->F1 = id->F[0]; id->F1_crit = id->F_crit[0];
  id->chosen = chain[chosen];
  if (chosen == top && top == nm - 1) return ACAL_OK; /* the last run: res holds it */
  oo.model = chain[chosen];
  return acal_calibrate(p, &oo, ws, res);
}

acal_status acal_identify(const acal_problem *p, const acal_options *o, acal_real alpha,
                          acal_workspace *ws, acal_result *res, acal_identification *id) {
  if (!p || !o || !ws || !res || !id || !(alpha > 0) || !(alpha < 1)) return ACAL_ERR_ARGUMENT;
  for (int k = 0; k < ACAL_IDENTIFY_MAX_MODELS; k++) {
    id->cost[k] = 0; id->run_status[k] = ACAL_OK; id->models[k] = ACAL_MODEL_NONE;
    if (k < ACAL_IDENTIFY_MAX_MODELS - 1) id->F[k] = id->F_crit[k] = 0;
  }
  id->num_models = 3;
  for (int k = 0; k < 3; k++) id->models[k] = (acal_model)k;
  if (acal_model_lens(o->model) != ACAL_LENS_PAPER) { /* the paper's own two F-tests below */
    id->alpha = alpha;
    id->F1 = id->F2 = id->F1_crit = id->F2_crit = 0;
    id->dof = 0;
    id->station_robust = 0;
    return identify_nested(p, o, alpha, ws, res, id);
  }
  acal_options oo = *o;
  id->alpha = alpha;
  id->F1 = id->F2 = id->F1_crit = id->F2_crit = 0;
  id->dof = 0;
  int dof[3] = {0, 0, 0};
  /* full last: real lenses mostly need it, and then its run is the result */
  for (int k = 0; k <= 2; k++) {
    oo.model = (acal_model)k;
    id->run_status[k] = acal_calibrate(p, &oo, ws, res);
    id->cost[k] = id->run_status[k] == ACAL_OK ? res->summary.final_cost : 0;
    dof[k] = res->summary.equations - res->summary.unknowns;
  }
  int ok_none = id->run_status[0] == ACAL_OK, ok_rad = id->run_status[1] == ACAL_OK, ok_full = id->run_status[2] == ACAL_OK;
  if (!ok_none && !ok_rad && !ok_full) return id->run_status[2];
  acal_model chosen = ACAL_MODEL_NONE;
  id->station_robust = 0;
  acal_real W1, W2;
  /* G: the stations of the full model's station-clustered covariance, which
   * acal_calibrate() just computed (ok_full implies it succeeded) */
  int G = ws->num_clusters;
  if (o->station_robust_sigma && !o->f_test && ok_full && G > 2 && !wald(res, 0, 3, &W1) && !wald(res, 1, 2, &W2)) {
    /* robot errors shared by a station's points: the F-test's independent
     * noise does not hold, the station-robust covariance does */
    id->station_robust = o->station_robust_sigma;
    id->dof = G - 1;
    id->F1 = W1;
    id->F2 = W2;
    id->F1_crit = acal_f_quantile(1 - alpha, 3, (acal_real)id->dof);
    id->F2_crit = acal_f_quantile(1 - alpha, 2, (acal_real)id->dof);
    chosen = W1 <= id->F1_crit ? ACAL_MODEL_NONE : W2 <= id->F2_crit ? ACAL_MODEL_RADIAL : ACAL_MODEL_FULL;
  } else if (ok_full && ok_none && ok_rad) {
    id->dof = dof[2];
    acal_real s2 = id->cost[2] / (acal_real)id->dof;
    id->F1 = (id->cost[0] - id->cost[2]) / 3 / s2;  /* eq. (16) */
    id->F2 = (id->cost[1] - id->cost[2]) / 2 / s2;  /* eq. (17) */
    id->F1_crit = acal_f_quantile(1 - alpha, 3, (acal_real)id->dof);
    id->F2_crit = acal_f_quantile(1 - alpha, 2, (acal_real)id->dof);
    if (id->F1 <= id->F1_crit) chosen = ACAL_MODEL_NONE;
    else if (id->F2 <= id->F2_crit) chosen = ACAL_MODEL_RADIAL;
    else chosen = ACAL_MODEL_FULL;
  } else if (ok_rad && ok_none) { /* full not calibratable: radial against none, F(1, n - m) */
    id->dof = dof[1];
    id->F1 = (id->cost[0] - id->cost[1]) / (id->cost[1] / (acal_real)id->dof);
    id->F1_crit = acal_f_quantile(1 - alpha, 1, (acal_real)id->dof);
    chosen = id->F1 <= id->F1_crit ? ACAL_MODEL_NONE : ACAL_MODEL_RADIAL;
  } else {
    chosen = ok_none ? ACAL_MODEL_NONE : ok_rad ? ACAL_MODEL_RADIAL : ACAL_MODEL_FULL;
  }
  id->chosen = chosen;
  if (chosen == ACAL_MODEL_FULL && ok_full) return ACAL_OK; /* the last run: res holds it */
  oo.model = chosen;
  return acal_calibrate(p, &oo, ws, res);
}
