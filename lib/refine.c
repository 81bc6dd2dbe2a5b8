/* Refinement (Sec. II) and Gauss-Markov covariances (Appendix).
 *
 * The normal equations have the bordered block-diagonal form (15):
 *   [ A_1            B_1 ] [dx_1]   [e_1]
 *   [      ...       ... ] [ .. ] = [...]
 *   [           A_N  B_N ] [dx_N]   [e_N]
 *   [ B_1^T ... B_N^T B_0] [dx_0]   [e_0]
 * with A_i (3x3) for point i, B_i (3 x m) and B_0 (m x m) for the m active
 * camera and hand-eye parameters.  They are accumulated observation by
 * observation (no Jacobian is stored) and solved by the reduction (22)-(23).
 * Damping is Levenberg-Marquardt with Nielsen's update [Madsen, Nielsen,
 * Tingleff, "Methods for non-linear least squares problems", 2004].
 */
#include "acal/calibrate.h"
#include "acal/geometry.h"
#include "acal/params.h"
#include "acal_math.h"
#include "linalg.h"
#include <string.h>

void acal_workspace_set_model(acal_workspace *ws, acal_model model) {
  uint32_t mask = acal_model_mask(model);
  ws->m = 0;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
    if (mask & (1u << k)) ws->active[ws->m++] = k;
}

/* Loss of one 2-D residual and its IRLS weight (the factor on J^T J). */
static acal_real obs_loss(const acal_workspace *ws, const acal_real r[2], acal_real *weight) {
  acal_real r2 = r[0] * r[0] + r[1] * r[1];
  *weight = 1;
  if (ws->loss == ACAL_LOSS_NONE) return r2;
  acal_real c = ws->loss_width * ws->loss_sigma, c2 = c * c;
  if (ws->loss == ACAL_LOSS_HUBER) {
    if (r2 <= c2) return r2;
    acal_real a = R_SQRT(r2);
    *weight = c / a;
    return 2 * c * a - c2;
  }
  *weight = 1 / (1 + r2 / c2); /* Cauchy */
  return c2 * R_LOG(1 + r2 / c2);
}

/* Mean curvature tr(psi'(r)) / 2 of one observation's loss, where psi(r) =
 * w r is its score and w obs_loss()'s weight: 1 for least squares and inside
 * Huber's corner, w / 2 beyond it (psi = c r / |r|), w^2 for Cauchy. */
static acal_real obs_curvature(const acal_workspace *ws, acal_real w) {
  if (ws->loss == ACAL_LOSS_CAUCHY) return w * w;
  if (ws->loss == ACAL_LOSS_HUBER && w < 1) return w / 2;
  return 1;
}

/* The blocks of (15) and the objective at (cam, R, t, X). */
static acal_status accumulate(const acal_problem *p, acal_workspace *ws, const acal_camera *cam,
                              const acal_real R[9], const acal_real t[3], const acal_real (*X)[3], acal_real *cost) {
  const int m = ws->m, N = p->num_points;
  acal_camera_consts cq;
  acal_camera_consts_make(cam, &cq);
  memset(ws->B0, 0, sizeof ws->B0);
  memset(ws->e0, 0, sizeof ws->e0);
  for (int i = 0; i < N; i++) {
    acal_point_block *b = &ws->pt[i];
    memset(b->A, 0, sizeof b->A);
    memset(b->B, 0, sizeof b->B);
    memset(b->e, 0, sizeof b->e);
    b->nobs = 0;
  }
  acal_station_frame f;
  int last = -1;
  acal_real c = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    acal_station_frame_update(R, t, p->stations[o->station].R_g0j, p->stations[o->station].t_g0j, o->station, &last, &f);
    acal_real r[2], Jg[2 * ACAL_NUM_GLOBAL], Jx[6], Ja[2 * ACAL_NUM_GLOBAL], w;
    if (acal_obs_rejected(ws, k)) continue;
    if (acal_residual_consts(cam, &cq, &f, X[o->point], o->u, o->v, r, Jg, Jx))
      return ACAL_ERR_POINT_BEHIND;
    c += obs_loss(ws, r, &w);
    /* IRLS: the weight scales the residual and both Jacobian rows by sqrt(w) */
    acal_real sw = R_SQRT(w);
    r[0] *= sw; r[1] *= sw;
    for (int a = 0; a < 6; a++) Jx[a] *= sw;
    for (int a = 0; a < m; a++) {
      Ja[a] = Jg[ws->active[a]] * sw;
      Ja[m + a] = Jg[ACAL_NUM_GLOBAL + ws->active[a]] * sw;
    }
    acal_point_block *b = &ws->pt[o->point];
    b->nobs++;
    for (int a = 0; a < 3; a++) {
      for (int d = a; d < 3; d++) b->A[3 * a + d] += Jx[a] * Jx[d] + Jx[3 + a] * Jx[3 + d];
      for (int d = 0; d < m; d++) b->B[a * m + d] += Jx[a] * Ja[d] + Jx[3 + a] * Ja[m + d];
      b->e[a] -= Jx[a] * r[0] + Jx[3 + a] * r[1];
    }
    for (int a = 0; a < m; a++) {
      for (int d = a; d < m; d++) ws->B0[a * m + d] += Ja[a] * Ja[d] + Ja[m + a] * Ja[m + d];
      ws->e0[a] -= Ja[a] * r[0] + Ja[m + a] * r[1];
    }
  }
  /* mirror the upper triangles */
  for (int a = 0; a < m; a++)
    for (int d = 0; d < a; d++) ws->B0[a * m + d] = ws->B0[d * m + a];
  for (int i = 0; i < N; i++) {
    acal_real *A = ws->pt[i].A;
    A[3] = A[1]; A[6] = A[2]; A[7] = A[5];
  }
  if (!acal_isfinite(c)) return ACAL_ERR_DIVERGED;
  *cost = c;
  return ACAL_OK;
}

acal_status acal_normal_equations(const acal_problem *p, const acal_result *res,
                                  acal_workspace *ws, acal_real *cost) {
  return accumulate(p, ws, &res->camera, res->R_cg, res->t_cg, (const acal_real(*)[3])res->X, cost);
}

/* A_i^-1 B_i (3 x m) */
static void ainv_b(const acal_workspace *ws, int i, acal_real *T) {
  const int m = ws->m;
  const acal_point_block *b = &ws->pt[i];
  for (int r = 0; r < 3; r++)
    for (int d = 0; d < m; d++)
      T[r * m + d] = b->Ainv[3 * r] * b->B[d] + b->Ainv[3 * r + 1] * b->B[m + d] + b->Ainv[3 * r + 2] * b->B[2 * m + d];
}

/* S = B0 - sum B_i^T A_i^-1 B_i and rhs = e0 - sum B_i^T A_i^-1 e_i, eq. (23),
 * with A_i and B0 damped by (1 + lambda) on the diagonal.  Leaves A_i^-1 in
 * ws->pt[i].Ainv. */
static acal_status reduce(const acal_problem *p, acal_workspace *ws, acal_real lambda, acal_real *rhs) {
  const int m = ws->m, N = p->num_points;
  for (int a = 0; a < m * m; a++) ws->S[a] = ws->B0[a];
  for (int a = 0; a < m; a++) { ws->S[a * m + a] *= 1 + lambda; rhs[a] = ws->e0[a]; }
  for (int i = 0; i < N; i++) {
    acal_point_block *b = &ws->pt[i];
    acal_real A[9];
    for (int k = 0; k < 9; k++) A[k] = b->A[k];
    for (int k = 0; k < 3; k++) A[4 * k] *= 1 + lambda;
    if (acal_sym3_inverse(A, b->Ainv)) return ACAL_ERR_SINGULAR;
    /* T = A_i^-1 B_i (3 x m), then S -= B_i^T T, rhs -= T^T e_i */
    acal_real T[3 * ACAL_NUM_GLOBAL];
    ainv_b(ws, i, T);
    for (int a = 0; a < m; a++) {
      for (int d = a; d < m; d++)
        ws->S[a * m + d] -= b->B[a] * T[d] + b->B[m + a] * T[m + d] + b->B[2 * m + a] * T[2 * m + d];
      rhs[a] -= T[a] * b->e[0] + T[m + a] * b->e[1] + T[2 * m + a] * b->e[2];
    }
  }
  for (int a = 0; a < m; a++)
    for (int d = 0; d < a; d++) ws->S[a * m + d] = ws->S[d * m + a];
  return ACAL_OK;
}

acal_status acal_reduce_solve(const acal_problem *p, acal_workspace *ws, acal_real lambda) {
  const int m = ws->m, N = p->num_points;
  acal_real rhs[ACAL_NUM_GLOBAL], dx[ACAL_NUM_GLOBAL], L[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];
  acal_status st = reduce(p, ws, lambda, rhs);
  if (st) return st;
  for (int a = 0; a < m * m; a++) L[a] = ws->S[a];
  if (acal_spd_solve(m, L, rhs, dx)) return ACAL_ERR_SINGULAR; /* eq. (23) */
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) ws->dx0[k] = 0;
  for (int a = 0; a < m; a++) ws->dx0[ws->active[a]] = dx[a];
  for (int i = 0; i < N; i++) { /* eq. (22): dx_i = A_i^-1 (e_i - B_i dx_0) */
    const acal_point_block *b = &ws->pt[i];
    acal_real r[3];
    for (int k = 0; k < 3; k++) {
      acal_real s = b->e[k];
      for (int d = 0; d < m; d++) s -= b->B[k * m + d] * dx[d];
      r[k] = s;
    }
    acal_mat3_vec(b->Ainv, r, ws->dX[i]);
  }
  return ACAL_OK;
}

/* x (+) dx: additive except the rotation, R_cg exp([dw]x). */
static void apply_step(const acal_real *dx0, const acal_real (*dX)[3], int N, acal_real scale,
                       acal_camera *cam, acal_real R[9], acal_real t[3], acal_real (*X)[3]) {
  acal_real w[3] = {0, 0, 0}, E[9];
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    const acal_param_info *p = &acal_params[k];
    acal_real d = scale * dx0[k];
    if (p->kind == ACAL_PARAM_CAMERA) *acal_camera_param(cam, k) += d;
    else if (p->kind == ACAL_PARAM_ROTATION) w[p->index] = d;
    else t[p->index] += d;
  }
  acal_rot_from_axis_angle(w, E);
  acal_mat3_mul(R, E, R);
  acal_rot_orthonormalize(R);
  for (int i = 0; i < N; i++)
    for (int k = 0; k < 3; k++) X[i][k] += scale * dX[i][k];
}

static acal_status check_sizes(const acal_problem *p, const acal_workspace *ws, acal_summary *s) {
  s->equations = 2 * (p->num_obs - ws->num_rejected);
  s->unknowns = ws->m + 3 * p->num_points;
  if (s->equations <= s->unknowns) return ACAL_ERR_NO_REDUNDANCY;
  return ACAL_OK;
}

const char *acal_stop_name(acal_stop s) {
  switch (s) {
    case ACAL_STOP_NONE: return "none";
    case ACAL_STOP_SMALL_STEP: return "small step";
    case ACAL_STOP_GRADIENT: return "small gradient";
    case ACAL_STOP_ZERO_COST: return "zero residual";
    case ACAL_STOP_NO_PROGRESS: return "no progress";
    case ACAL_STOP_MAX_ITERATIONS: return "maximum iterations";
  }
  return "?";
}

acal_status acal_refine(const acal_problem *p, const acal_options *o,
                        acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res) return ACAL_ERR_ARGUMENT;
  if (!p->finished) return ACAL_ERR_ARGUMENT;
  if (!acal_model_name(o->model) || o->max_iterations < 0) return ACAL_ERR_ARGUMENT;
  acal_summary *s = &res->summary;
  acal_workspace_set_model(ws, o->model);
  res->model = o->model;
  acal_camera_restrict(&res->camera, o->model);
  acal_status st = check_sizes(p, ws, s);
  if (st) return st;
  const int N = p->num_points, m = ws->m;
  acal_real cost;
  st = acal_normal_equations(p, res, ws, &cost);
  if (st) return st;
  s->initial_cost = cost;
  s->iterations = 0;
  s->stop = ACAL_STOP_MAX_ITERATIONS;
  acal_real lambda = o->initial_lambda, nu = 2;
  acal_real size = (acal_real)(p->width > p->height ? p->width : p->height);
  acal_real zero_cost = (acal_real)s->equations * (R_C(100) * ACAL_EPS * size) * (R_C(100) * ACAL_EPS * size);
  while (s->iterations < o->max_iterations) {
    if (cost <= zero_cost) { s->stop = ACAL_STOP_ZERO_COST; break; }
    acal_real gmax = 0; /* scaled gradient */
    for (int a = 0; a < m; a++) {
      acal_real g = R_FABS(ws->e0[a]) / R_SQRT(ws->B0[a * m + a] + ACAL_EPS);
      if (g > gmax) gmax = g;
    }
    for (int i = 0; i < N; i++)
      for (int k = 0; k < 3; k++) {
        acal_real g = R_FABS(ws->pt[i].e[k]) / R_SQRT(ws->pt[i].A[4 * k] + ACAL_EPS);
        if (g > gmax) gmax = g;
      }
    if (gmax <= o->gradient_tolerance * R_SQRT(cost)) { s->stop = ACAL_STOP_GRADIENT; break; }
    s->iterations++;
    st = acal_reduce_solve(p, ws, lambda);
    if (st == ACAL_ERR_SINGULAR) {
      lambda = (lambda > 0 ? lambda : R_C(1e-6)) * nu; nu *= 2;
      if (lambda > R_C(1e12)) return ACAL_ERR_SINGULAR;
      continue;
    }
    if (st) return st;
    acal_real pred = 0; /* dx . e = dx^T (N + lambda diag N) dx >= dx^T N dx */
    for (int a = 0; a < m; a++) pred += ws->dx0[ws->active[a]] * ws->e0[a];
    for (int i = 0; i < N; i++)
      for (int k = 0; k < 3; k++) pred += ws->dX[i][k] * ws->pt[i].e[k];
    acal_real s2 = cost / (acal_real)(s->equations - s->unknowns);
    if (pred <= o->step_sigma_tolerance * o->step_sigma_tolerance * s2 && lambda < R_C(1e-2)) {
      /* a Gauss-Newton step below 0.01 sigma: the quadratic model is exact at
       * that scale, so take it without a pass over the observations to verify
       * it (acal_covariance() evaluates the final point anyway) */
      apply_step(ws->dx0, (const acal_real(*)[3])ws->dX, N, 1, &res->camera, res->R_cg, res->t_cg, res->X);
      cost -= pred;
      s->stop = ACAL_STOP_SMALL_STEP;
      break;
    }
    acal_camera cam = res->camera;
    acal_real R[9], t[3];
    memcpy(R, res->R_cg, sizeof R);
    memcpy(t, res->t_cg, sizeof t);
    memcpy(ws->Xtrial, res->X, (size_t)N * sizeof ws->Xtrial[0]);
    apply_step(ws->dx0, (const acal_real(*)[3])ws->dX, N, 1, &cam, R, t, ws->Xtrial);
    /* the trial's normal equations, which also give its cost: an accepted step
     * (the usual case) then needs no second pass over the observations */
    acal_real new_cost;
    int ok = accumulate(p, ws, &cam, R, t, (const acal_real(*)[3])ws->Xtrial, &new_cost) == ACAL_OK;
    /* Rounding noise of an evaluated cost: each residual carries an error of
     * about eps * image size.  Below it a cost comparison says nothing (it
     * matters in the float build only), so such a step counts as converged
     * and is taken unless it measurably increases the cost. */
    acal_real resolution = 2 * R_SQRT((acal_real)s->equations * cost) * ACAL_EPS * size;
    int converged = pred <= o->step_sigma_tolerance * o->step_sigma_tolerance * s2 || pred <= resolution;
    if (ok && (new_cost < cost || (converged && new_cost <= cost + resolution))) {
      acal_real rho = (cost - new_cost) / (2 * pred > 0 ? 2 * pred : 1);
      acal_real f = 1 - (2 * rho - 1) * (2 * rho - 1) * (2 * rho - 1);
      lambda *= (f > R_C(1) / 3) ? f : R_C(1) / 3;
      nu = 2;
      res->camera = cam;
      memcpy(res->R_cg, R, sizeof R);
      memcpy(res->t_cg, t, sizeof t);
      memcpy(res->X, ws->Xtrial, (size_t)N * sizeof res->X[0]);
      /* the same test on the decrease the step achieved: no need to solve
       * once more to learn that the next step is small too */
      if (cost - new_cost <= o->step_sigma_tolerance * o->step_sigma_tolerance * s2) converged = 1;
      cost = new_cost;
      if (converged) { s->stop = ACAL_STOP_SMALL_STEP; break; }
    } else {
      st = acal_normal_equations(p, res, ws, &cost); /* back to the blocks at res */
      if (st) return st;
      if (converged) { s->stop = ACAL_STOP_SMALL_STEP; break; }
      lambda = (lambda > 0 ? lambda : R_C(1e-6)) * nu; nu *= 2;
      if (lambda > R_C(1e12)) { s->stop = ACAL_STOP_NO_PROGRESS; break; }
    }
  }
  s->final_cost = cost;
  s->rms_px = R_SQRT(cost / (acal_real)s->equations);
  s->sigma0_px = R_SQRT(cost / (acal_real)(s->equations - s->unknowns));
  acal_rot_to_rpy(res->R_cg, res->rpy);
  return ACAL_OK;
}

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
  acal_status st = check_sizes(p, ws, s);
  if (st) return st;
  const int m = ws->m, N = p->num_points;
  acal_real cost, rhs[ACAL_NUM_GLOBAL];
  st = acal_normal_equations(p, res, ws, &cost);
  if (st) return st;
  st = reduce(p, ws, 0, rhs);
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
    ainv_b(ws, i, T3);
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
  ainv_b(ws, i, Ti);
  ainv_b(ws, k, Tk);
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
  ainv_b(ws, i, T);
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
      obs_loss(ws, r, &w); /* the score J^T w r: accumulate()'s sqrt(w) on both J and r */
      sum_w += w;
      sum_h += obs_curvature(ws, w);
      r[0] *= w; r[1] *= w;
      for (int a = 0; a < m; a++) v[a] += Jg[ws->active[a]] * r[0] + Jg[ACAL_NUM_GLOBAL + ws->active[a]] * r[1];
      for (int c = 0; c < 3; c++) {
        gx[c] = Jx[c] * r[0] + Jx[3 + c] * r[1];
        ws->dX[o->point][c] += gx[c];
      }
      ainv_b(ws, o->point, T);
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
      ainv_b(ws, i, T);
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
    ainv_b(ws, i, T);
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
