/* SPDX-License-Identifier: Apache-2.0 */
/* Refinement (Sec. II); the covariances from its blocks are in covariance.c.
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
#include "acal/stages.h"
#include "acal/geometry.h"
#include "acal/params.h"
#include "acal_math.h"
#include "linalg.h"
#include "refine.h"
#include "target.h"
#include "workspace.h"
#include <string.h>

#if ACAL_MAX_TARGETS
#define RES_TARGETS(res) ((res)->target)
#else
#define RES_TARGETS(res) ((acal_target_pose *)0)
#endif

/* Loss of one 2-D residual and its IRLS weight (the factor on J^T J). */
acal_real acal_refine_obs_loss(const acal_workspace *ws, const acal_real r[2], acal_real *weight) {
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
 * w r is its score and w acal_refine_obs_loss()'s weight: 1 for least squares and inside
 * Huber's corner, w / 2 beyond it (psi = c r / |r|), w^2 for Cauchy. */
acal_real acal_refine_obs_curvature(const acal_workspace *ws, acal_real w) {
  if (ws->loss == ACAL_LOSS_CAUCHY) return w * w;
  if (ws->loss == ACAL_LOSS_HUBER && w < 1) return w / 2;
  return 1;
}

/* The blocks of (15) and the objective at (cam, R, t, X). */
static acal_status accumulate(const acal_problem *p, acal_workspace *ws, const acal_result *res, const acal_camera *cam,
                              const acal_real R[9], const acal_real t[3], const acal_target_pose *tp,
                              const acal_real (*X)[3], acal_real *cost) {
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
#if ACAL_MAX_TARGETS
    b->target = -1;
#endif
  }
  acal_station_frame f;
  int last = -1;
  acal_real c = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    acal_problem_frame(p, R, t, o->station, &last, &f);
    acal_real r[2], Jg[2 * ACAL_NUM_GLOBAL], Jx[6], Ja[2 * ACAL_NUM_GLOBAL], w;
    if (acal_obs_rejected(ws, k)) continue;
    if (acal_residual_consts(cam, &cq, &f, X[o->point], o->u, o->v, r, Jg, Jx))
      return ACAL_ERR_POINT_BEHIND;
    c += acal_refine_obs_loss(ws, r, &w);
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
#if ACAL_MAX_TARGETS
  acal_target_blocks(p, ws, res, tp, X);
#else
  (void)res; (void)tp;
#endif
  if (!acal_isfinite(c)) return ACAL_ERR_DIVERGED;
  *cost = c;
  return ACAL_OK;
}

acal_status acal_normal_equations(const acal_problem *p, const acal_result *res,
                                  acal_workspace *ws, acal_real *cost) {
  return accumulate(p, ws, res, &res->camera, res->R_cg, res->t_cg, RES_TARGETS(res), (const acal_real(*)[3])res->X, cost);
}

/* A_i^-1 B_i (3 x m) */
void acal_refine_ainv_b(const acal_workspace *ws, int i, acal_real *T) {
  const int m = ws->m;
  const acal_point_block *b = &ws->pt[i];
#if ACAL_MAX_TARGETS
  if (ACAL_ON_TARGET(b)) { acal_target_ainv_b(ws, i, T); return; }
#endif
  for (int r = 0; r < 3; r++)
    for (int d = 0; d < m; d++)
      T[r * m + d] = b->Ainv[3 * r] * b->B[d] + b->Ainv[3 * r + 1] * b->B[m + d] + b->Ainv[3 * r + 2] * b->B[2 * m + d];
}

/* S = B0 - sum B_i^T A_i^-1 B_i and rhs = e0 - sum B_i^T A_i^-1 e_i, eq. (23),
 * with A_i and B0 damped by (1 + lambda) on the diagonal.  Leaves A_i^-1 in
 * ws->pt[i].Ainv. */
acal_status acal_refine_reduce(const acal_problem *p, acal_workspace *ws, acal_real lambda, acal_real *rhs) {
  const int m = ws->m, N = p->num_points;
  for (int a = 0; a < m * m; a++) ws->S[a] = ws->B0[a];
  for (int a = 0; a < m; a++) { ws->S[a * m + a] *= 1 + lambda; rhs[a] = ws->e0[a]; }
  for (int i = 0; i < N; i++) {
    acal_point_block *b = &ws->pt[i];
    if (ACAL_ON_TARGET(b)) continue; /* eliminated with its target */
    acal_real A[9];
    for (int k = 0; k < 9; k++) A[k] = b->A[k];
    for (int k = 0; k < 3; k++) A[4 * k] *= 1 + lambda;
    if (acal_sym3_inverse(A, b->Ainv)) return ACAL_ERR_SINGULAR;
    /* T = A_i^-1 B_i (3 x m), then S -= B_i^T T, rhs -= T^T e_i */
    acal_real T[3 * ACAL_NUM_GLOBAL];
    acal_refine_ainv_b(ws, i, T);
    for (int a = 0; a < m; a++) {
      for (int d = a; d < m; d++)
        ws->S[a * m + d] -= b->B[a] * T[d] + b->B[m + a] * T[m + d] + b->B[2 * m + a] * T[2 * m + d];
      rhs[a] -= T[a] * b->e[0] + T[m + a] * b->e[1] + T[2 * m + a] * b->e[2];
    }
  }
#if ACAL_MAX_TARGETS
  if (acal_target_reduce(ws, N, lambda, ws->S, rhs)) return ACAL_ERR_SINGULAR;
#endif
  for (int a = 0; a < m; a++)
    for (int d = 0; d < a; d++) ws->S[a * m + d] = ws->S[d * m + a];
  return ACAL_OK;
}

acal_status acal_reduce_solve(const acal_problem *p, acal_workspace *ws, acal_real lambda) {
  const int m = ws->m, N = p->num_points;
  acal_real rhs[ACAL_NUM_GLOBAL], dx[ACAL_NUM_GLOBAL], L[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];
  acal_status st = acal_refine_reduce(p, ws, lambda, rhs);
  if (st) return st;
  for (int a = 0; a < m * m; a++) L[a] = ws->S[a];
  if (acal_spd_solve(m, L, rhs, dx)) return ACAL_ERR_SINGULAR; /* eq. (23) */
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) ws->dx0[k] = 0;
  for (int a = 0; a < m; a++) ws->dx0[ws->active[a]] = dx[a];
  for (int i = 0; i < N; i++) { /* eq. (22): dx_i = A_i^-1 (e_i - B_i dx_0) */
    const acal_point_block *b = &ws->pt[i];
    if (ACAL_ON_TARGET(b)) continue;
    acal_real r[3];
    for (int k = 0; k < 3; k++) {
      acal_real s = b->e[k];
      for (int d = 0; d < m; d++) s -= b->B[k * m + d] * dx[d];
      r[k] = s;
    }
    acal_mat3_vec(b->Ainv, r, ws->dX[i]);
  }
#if ACAL_MAX_TARGETS
  acal_target_back(ws, N, dx);
#endif
  return ACAL_OK;
}

/* x (+) dx: additive except the rotation, R_cg exp([dw]x). */
static void apply_step(const acal_problem *p, const acal_workspace *ws, const acal_result *res, acal_real scale,
                       acal_camera *cam, acal_real R[9], acal_real t[3], acal_target_pose *tp, acal_real (*X)[3]) {
  const acal_real *dx0 = ws->dx0;
  const acal_real (*dX)[3] = (const acal_real(*)[3])ws->dX;
  const int N = p->num_points;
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
    acal_vec3_axpy(X[i], scale, dX[i], X[i]);
#if ACAL_MAX_TARGETS
  acal_target_apply(p, ws, res, scale, tp, X); /* on the targets' exact model, not the linearized step */
#else
  (void)res; (void)tp;
#endif
}

acal_status acal_refine_check_sizes(const acal_problem *p, acal_workspace *ws, acal_result *res) {
  acal_summary *s = &res->summary;
  s->equations = 2 * (p->num_obs - ws->num_rejected);
  s->unknowns = ws->m + 3 * p->num_points;
#if ACAL_MAX_TARGETS
  int extra;
  acal_status st = acal_target_check(p, ws, res, &extra);
  if (st) return st;
  s->unknowns += extra;
#endif
  if (s->equations <= s->unknowns) return ACAL_ERR_NO_REDUNDANCY;
  return ACAL_OK;
}

acal_status acal_refine(const acal_problem *p, const acal_options *o,
                        acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res) return ACAL_ERR_ARGUMENT;
  if (!p->finished) return ACAL_ERR_ARGUMENT;
  if (!acal_model_name(o->model) || o->max_iterations < 0 || (unsigned)o->residual > (unsigned)ACAL_RESIDUAL_LAST)
    return ACAL_ERR_ARGUMENT;
  acal_summary *s = &res->summary;
  acal_workspace_set_model(ws, o->model);
  res->model = o->model;
  res->camera.residual = o->residual;
  acal_camera_restrict(&res->camera, o->model);
  acal_status st = acal_refine_check_sizes(p, ws, res);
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
      for (int k = 0; k < 3 && !ACAL_ON_TARGET(&ws->pt[i]); k++) {
        acal_real g = R_FABS(ws->pt[i].e[k]) / R_SQRT(ws->pt[i].A[4 * k] + ACAL_EPS);
        if (g > gmax) gmax = g;
      }
#if ACAL_MAX_TARGETS
    for (int k = 0; k < ACAL_MAX_TARGETS; k++)
      for (int a = 0; a < ws->tg[k].n; a++) {
        acal_real g = R_FABS(ws->tg[k].e[a]) / R_SQRT(ws->tg[k].A[a * ACAL_TARGET_UNKNOWNS + a] + ACAL_EPS);
        if (g > gmax) gmax = g;
      }
#endif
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
    /* a decrease below step_sigma_tolerance sigma: converged */
    const acal_real small = o->step_sigma_tolerance * o->step_sigma_tolerance * (cost / (acal_real)(s->equations - s->unknowns));
    if (pred <= small && lambda < R_C(1e-2)) {
      /* a Gauss-Newton step below 0.01 sigma: the quadratic model is exact at
       * that scale, so take it without a pass over the observations to verify
       * it (acal_covariance() evaluates the final point anyway) */
      apply_step(p, ws, res, 1, &res->camera, res->R_cg, res->t_cg, RES_TARGETS(res), res->X);
      cost -= pred;
      s->stop = ACAL_STOP_SMALL_STEP;
      break;
    }
    acal_camera cam = res->camera;
    acal_real R[9], t[3];
    acal_pose_copy(res->R_cg, res->t_cg, R, t);
    acal_target_pose tp[ACAL_TARGET_SLOTS];
#if ACAL_MAX_TARGETS
    memcpy(tp, res->target, sizeof tp);
#endif
    memcpy(ws->Xtrial, res->X, (size_t)N * sizeof ws->Xtrial[0]);
    apply_step(p, ws, res, 1, &cam, R, t, tp, ws->Xtrial);
    /* the trial's normal equations, which also give its cost: an accepted step
     * (the usual case) then needs no second pass over the observations */
    acal_real new_cost;
    int ok = accumulate(p, ws, res, &cam, R, t, tp, (const acal_real(*)[3])ws->Xtrial, &new_cost) == ACAL_OK;
    /* Rounding noise of an evaluated cost: each residual carries an error of
     * about eps * image size.  Below it a cost comparison says nothing (it
     * matters in the float build only), so such a step counts as converged
     * and is taken unless it measurably increases the cost. */
    acal_real resolution = 2 * R_SQRT((acal_real)s->equations * cost) * ACAL_EPS * size;
    int converged = pred <= small || pred <= resolution;
    if (ok && (new_cost < cost || (converged && new_cost <= cost + resolution))) {
      acal_real rho = (cost - new_cost) / (2 * pred > 0 ? 2 * pred : 1);
      acal_real f = 1 - (2 * rho - 1) * (2 * rho - 1) * (2 * rho - 1);
      lambda *= (f > R_C(1) / 3) ? f : R_C(1) / 3;
      nu = 2;
      res->camera = cam;
      acal_pose_copy(R, t, res->R_cg, res->t_cg);
      memcpy(res->X, ws->Xtrial, (size_t)N * sizeof res->X[0]);
#if ACAL_MAX_TARGETS
      memcpy(res->target, tp, sizeof tp);
#endif
      /* the same test on the decrease the step achieved: no need to solve
       * once more to learn that the next step is small too */
      if (cost - new_cost <= small) converged = 1;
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
