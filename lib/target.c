/* SPDX-License-Identifier: Apache-2.0 */
/* Targets of known geometry in the refinement and the covariances (see
 * lib/target.h): the paper's reduction (22)-(23) with each target's 6x6 (7x7
 * with its scale) block eliminated beside the free points' 3x3 blocks. */
#include "acal/geometry.h"
#include "acal_math.h"
#include "linalg.h"
#include "target.h"
#include "workspace.h"
#include <string.h>

#if ACAL_MAX_TARGETS
enum { NT = ACAL_TARGET_UNKNOWNS };

/* D_i (3 x n, row stride NT) of a point at rel = X_i - pivot: rotation
 * about the pivot, translation, and the scale about the target's origin
 * (dX_i / ds = R x_i = (X_i - t) / s) */
static void point_jacobian(const acal_real rel[3], const acal_target_block *g, acal_real D[3 * NT]) {
  const int n = g->n;
  memset(D, 0, 3 * NT * sizeof D[0]);
  /* -[rel]x: d(exp([w]x) v)/dw = -[v]x */
  D[0 * NT + 1] = rel[2];  D[0 * NT + 2] = -rel[1];
  D[1 * NT + 0] = -rel[2]; D[1 * NT + 2] = rel[0];
  D[2 * NT + 0] = rel[1];  D[2 * NT + 1] = -rel[0];
  for (int r = 0; r < 3; r++) D[r * NT + 3 + r] = 1;
  if (n == NT)
    for (int r = 0; r < 3; r++) D[r * NT + 6] = (rel[r] + g->pivot[r] - g->origin[r]) * g->inv_scale;
}

/* Rows 3..5 (translation at the pivot) of an n-row block with cols columns
 * turned into the translation of the origin: dt_o = dt + w x (t - pivot). */
void acal_target_origin_rows(const acal_workspace *ws, int k, acal_real *M, int cols, int stride) {
  const acal_target_block *g = &ws->tg[k];
  acal_real d[3];
  acal_vec3_sub(g->origin, g->pivot, d);
  for (int c = 0; c < cols; c++) {
    acal_real w[3] = {M[c], M[stride + c], M[2 * stride + c]}, x[3];
    acal_vec3_cross(w, d, x);
    for (int r = 0; r < 3; r++) M[(3 + r) * stride + c] += x[r];
  }
}

/* the solve's target of point i, or -1 */
static int solve_target(const acal_problem *p, const acal_result *res, int i) {
  int k = acal_point_target(p, i);
  return (k >= 0 && k < res->num_targets && res->target[k].used) ? k : -1;
}

acal_status acal_target_check(const acal_problem *p, acal_workspace *ws, const acal_result *res, int *unknowns) {
  *unknowns = 0;
  for (int k = 0; k < ACAL_MAX_TARGETS; k++) ws->tg[k].n = 0;
  if (res->num_targets <= 0) return ACAL_OK;
  uint8_t seen[ACAL_MAX_POINTS]; /* observed, not rejected */
  memset(seen, 0, sizeof seen);
  for (int q = 0; q < p->num_obs; q++)
    if (!acal_obs_rejected(ws, q)) seen[p->obs[q].point] = 1;
  for (int k = 0; k < res->num_targets && k < ACAL_MAX_TARGETS; k++) {
    if (!res->target[k].used) continue;
    /* observed points of k: the first, the farthest from it, and the largest
     * distance from the line through both (relative to their distance) */
    const acal_real *x0 = NULL, *x1 = NULL;
    acal_real far = 0, off = 0;
    int npt = 0, all = 0;
    for (int pass = 0; pass < 3; pass++)
      for (int i = 0; i < p->num_points; i++) {
        if (acal_point_target(p, i) != k) continue;
        if (pass == 0) all++;
        if (!seen[i]) continue;
        const acal_real *x = p->tpoint[i];
        if (pass == 0) { npt++; if (!x0) x0 = x; continue; }
        acal_real d[3], c[3];
        acal_vec3_sub(x, x0, d);
        if (pass == 1) { acal_real l = acal_vec3_norm(d); if (l > far) { far = l; x1 = x; } continue; }
        acal_real u[3];
        acal_vec3_sub(x1, x0, u);
        acal_vec3_cross(u, d, c);
        acal_real l = acal_vec3_norm(c) / (far * far);
        if (l > off) off = l;
      }
    if (npt < 3 || !(far > 0) || !(off > R_C(1e-3))) return ACAL_ERR_TARGET_DEGENERATE;
    ws->tg[k].n = res->target_scale_free ? NT : NT - 1;
    *unknowns += ws->tg[k].n - 3 * all; /* its points, observed or not, are no unknowns of their own */
  }
  return ACAL_OK;
}

void acal_target_model_points(const acal_problem *p, const acal_result *res, const acal_target_pose *tp, acal_real (*X)[3]) {
  for (int i = 0; i < p->num_points; i++) {
    int k = solve_target(p, res, i);
    if (k < 0) continue;
    acal_real y[3];
    acal_mat3_vec(tp[k].R, p->tpoint[i], y);
    for (int a = 0; a < 3; a++) X[i][a] = tp[k].scale * y[a] + tp[k].t[a];
  }
}

void acal_target_blocks(const acal_problem *p, acal_workspace *ws, const acal_result *res,
                        const acal_target_pose *tp, const acal_real (*X)[3]) {
  const int m = ws->m;
  int count[ACAL_TARGET_SLOTS] = {0};
  for (int k = 0; k < ACAL_MAX_TARGETS; k++) {
    acal_target_block *g = &ws->tg[k];
    memset(g->A, 0, sizeof g->A);
    memset(g->B, 0, sizeof g->B);
    memset(g->e, 0, sizeof g->e);
    memset(g->pivot, 0, sizeof g->pivot);
    g->inv_scale = (k < res->num_targets && tp[k].scale != 0) ? 1 / tp[k].scale : 1;
    for (int a = 0; a < 3; a++) g->origin[a] = k < res->num_targets ? tp[k].t[a] : 0;
  }
  for (int i = 0; i < p->num_points; i++) {
    int k = solve_target(p, res, i);
    if (k < 0) continue;
    acal_vec3_add(ws->tg[k].pivot, X[i], ws->tg[k].pivot);
    count[k]++;
  }
  for (int k = 0; k < ACAL_MAX_TARGETS; k++)
    if (count[k]) acal_vec3_div(ws->tg[k].pivot, (acal_real)count[k], ws->tg[k].pivot);
  for (int i = 0; i < p->num_points; i++) {
    acal_point_block *b = &ws->pt[i];
    int k = solve_target(p, res, i);
    b->target = (k >= 0 && ws->tg[k].n) ? k : -1;
    if (b->target < 0) continue;
    acal_target_block *g = &ws->tg[k];
    const int n = g->n;
    acal_vec3_sub(X[i], g->pivot, b->rel);
    acal_real D[3 * NT], AD[3 * NT];
    point_jacobian(b->rel, g, D);
    for (int r = 0; r < 3; r++) /* A_i D_i */
      for (int c = 0; c < n; c++)
        AD[r * NT + c] = b->A[3 * r] * D[c] + b->A[3 * r + 1] * D[NT + c] + b->A[3 * r + 2] * D[2 * NT + c];
    for (int a = 0; a < n; a++) {
      for (int c = 0; c < n; c++)
        g->A[a * NT + c] += D[a] * AD[c] + D[NT + a] * AD[NT + c] + D[2 * NT + a] * AD[2 * NT + c];
      for (int d = 0; d < m; d++)
        g->B[a * ACAL_NUM_GLOBAL + d] += D[a] * b->B[d] + D[NT + a] * b->B[m + d] + D[2 * NT + a] * b->B[2 * m + d];
      g->e[a] += D[a] * b->e[0] + D[NT + a] * b->e[1] + D[2 * NT + a] * b->e[2];
    }
  }
}

int acal_target_reduce(acal_workspace *ws, int N, acal_real lambda, acal_real *S, acal_real *rhs) {
  const int m = ws->m;
  for (int k = 0; k < ACAL_MAX_TARGETS; k++) {
    acal_target_block *g = &ws->tg[k];
    const int n = g->n;
    if (!n) continue;
    acal_real A[NT * NT] = {0}, Ai[NT * NT], work[NT * NT];
    for (int a = 0; a < n; a++)
      for (int c = 0; c < n; c++) A[a * n + c] = g->A[a * NT + c] * (a == c ? 1 + lambda : 1);
    if (acal_spd_inverse(n, A, Ai, work)) return -1;
    memset(g->Ainv, 0, sizeof g->Ainv);
    for (int a = 0; a < n; a++)
      for (int c = 0; c < n; c++) g->Ainv[a * NT + c] = Ai[a * n + c];
    for (int a = 0; a < n; a++)
      for (int d = 0; d < m; d++) {
        acal_real v = 0;
        for (int c = 0; c < n; c++) v += Ai[a * n + c] * g->B[c * ACAL_NUM_GLOBAL + d];
        g->AinvB[a * ACAL_NUM_GLOBAL + d] = v;
      }
    for (int a = 0; a < m; a++) {
      for (int d = a; d < m; d++) {
        acal_real v = 0;
        for (int c = 0; c < n; c++) v += g->B[c * ACAL_NUM_GLOBAL + a] * g->AinvB[c * ACAL_NUM_GLOBAL + d];
        S[a * m + d] -= v;
      }
      acal_real v = 0;
      for (int c = 0; c < n; c++) v += g->AinvB[c * ACAL_NUM_GLOBAL + a] * g->e[c];
      rhs[a] -= v;
    }
  }
  /* each target point's share D_i A_T^-1 D_i^T, for the covariances */
  for (int i = 0; i < N; i++)
    if (ws->pt[i].target >= 0) acal_target_point_cross(ws, i, i, ws->pt[i].Ainv);
  return 0;
}

void acal_target_point_cross(const acal_workspace *ws, int i, int k, acal_real out[9]) {
  const acal_target_block *g = &ws->tg[ws->pt[i].target];
  const int n = g->n;
  acal_real Di[3 * NT], Dk[3 * NT];
  point_jacobian(ws->pt[i].rel, g, Di);
  point_jacobian(ws->pt[k].rel, g, Dk);
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) {
      acal_real v = 0;
      for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) v += Di[r * NT + a] * g->Ainv[a * NT + b] * Dk[c * NT + b];
      out[3 * r + c] = v;
    }
}

void acal_target_back(acal_workspace *ws, int N, const acal_real *dx) {
  const int m = ws->m;
  for (int k = 0; k < ACAL_MAX_TARGETS; k++) {
    acal_target_block *g = &ws->tg[k];
    acal_real r[NT];
    for (int a = 0; a < g->n; a++) {
      acal_real v = g->e[a];
      for (int d = 0; d < m; d++) v -= g->B[a * ACAL_NUM_GLOBAL + d] * dx[d];
      r[a] = v;
    }
    for (int a = 0; a < NT; a++) {
      acal_real v = 0;
      for (int c = 0; c < g->n; c++) v += g->Ainv[a * NT + c] * r[c];
      g->dx[a] = a < g->n ? v : 0;
    }
  }
  for (int i = 0; i < N; i++) {
    const acal_point_block *b = &ws->pt[i];
    if (b->target < 0) continue;
    const acal_target_block *g = &ws->tg[b->target];
    acal_real D[3 * NT];
    point_jacobian(b->rel, g, D);
    for (int r = 0; r < 3; r++) {
      acal_real v = 0;
      for (int a = 0; a < g->n; a++) v += D[r * NT + a] * g->dx[a];
      ws->dX[i][r] = v;
    }
  }
}

void acal_target_apply(const acal_problem *p, const acal_workspace *ws, const acal_result *res, acal_real scale,
                       acal_target_pose *tp, acal_real (*X)[3]) {
  for (int k = 0; k < res->num_targets && k < ACAL_MAX_TARGETS; k++) {
    const acal_target_block *g = &ws->tg[k];
    if (!g->n) continue;
    acal_real w[3] = {scale * g->dx[0], scale * g->dx[1], scale * g->dx[2]}, E[9];
    acal_rot_from_axis_angle(w, E);
    acal_mat3_mul(E, tp[k].R, tp[k].R);
    acal_rot_orthonormalize(tp[k].R);
    acal_real d[3], y[3]; /* t <- exp([w]x) (t - pivot) + pivot + dt */
    acal_vec3_sub(tp[k].t, g->pivot, d);
    acal_mat3_vec(E, d, y);
    for (int a = 0; a < 3; a++) tp[k].t[a] = y[a] + g->pivot[a] + scale * g->dx[3 + a];
    if (g->n == NT) tp[k].scale += scale * g->dx[6];
  }
  acal_target_model_points(p, res, tp, X);
}

void acal_target_ainv_b(const acal_workspace *ws, int i, acal_real *T) {
  const int m = ws->m;
  const acal_target_block *g = &ws->tg[ws->pt[i].target];
  acal_real D[3 * NT];
  point_jacobian(ws->pt[i].rel, g, D);
  for (int r = 0; r < 3; r++)
    for (int d = 0; d < m; d++) {
      acal_real v = 0;
      for (int a = 0; a < g->n; a++) v += D[r * NT + a] * g->AinvB[a * ACAL_NUM_GLOBAL + d];
      T[r * m + d] = v;
    }
}

void acal_target_covariance(acal_workspace *ws, acal_result *res, acal_real s2) {
  const int m = ws->m;
  for (int k = 0; k < ACAL_TARGET_SLOTS; k++) {
    memset(res->cov_target[k], 0, sizeof res->cov_target[k]);
    memset(res->sigma_target[k], 0, sizeof res->sigma_target[k]);
  }
  for (int k = 0; k < ACAL_MAX_TARGETS; k++) {
    const acal_target_block *g = &ws->tg[k];
    for (int a = 0; a < g->n; a++)
      for (int c = 0; c < g->n; c++) {
        acal_real v = g->Ainv[a * NT + c];
        for (int d = 0; d < m; d++)
          for (int e = 0; e < m; e++) v += g->AinvB[a * ACAL_NUM_GLOBAL + d] * ws->D[d * m + e] * g->AinvB[c * ACAL_NUM_GLOBAL + e];
        res->cov_target[k][a * NT + c] = s2 * v;
      }
    /* J C J^T with J the pivot's translation turned into the origin's: rows, then columns (C symmetric) */
    if (g->n) {
      acal_real *C = res->cov_target[k], T[NT * NT];
      acal_target_origin_rows(ws, k, C, g->n, NT);
      for (int a = 0; a < NT; a++)
        for (int c = 0; c < NT; c++) T[c * NT + a] = C[a * NT + c];
      acal_target_origin_rows(ws, k, T, g->n, NT);
      memcpy(C, T, sizeof T);
    }
    for (int a = 0; a < g->n; a++) res->sigma_target[k][a] = R_SQRT(res->cov_target[k][a * NT + a]);
  }
}

void acal_target_point_score(const acal_workspace *ws, int i, const acal_real g[3], acal_real *gT) {
  const acal_target_block *tb = &ws->tg[ws->pt[i].target];
  acal_real D[3 * NT];
  point_jacobian(ws->pt[i].rel, tb, D);
  for (int a = 0; a < tb->n; a++) gT[a] += D[a] * g[0] + D[NT + a] * g[1] + D[2 * NT + a] * g[2];
}

void acal_target_cluster_station(const acal_workspace *ws, int k, const acal_real *g1, const acal_real *g3,
                                 const acal_real *h1, const acal_real *h3, acal_real *C) {
  const acal_target_block *tb = &ws->tg[k];
  const int n = tb->n, m = ws->m;
  acal_real a1[NT], a3[NT], b1[NT], b3[NT];
  for (int a = 0; a < n; a++) {
    a1[a] = a3[a] = b1[a] = b3[a] = 0;
    for (int c = 0; c < n; c++) { a1[a] += tb->Ainv[a * NT + c] * g1[c]; a3[a] += tb->Ainv[a * NT + c] * g3[c]; }
    for (int d = 0; d < m; d++) {
      b1[a] += tb->AinvB[a * ACAL_NUM_GLOBAL + d] * h1[d];
      b3[a] += tb->AinvB[a * ACAL_NUM_GLOBAL + d] * h3[d];
    }
    b3[a] = a3[a] - b3[a];
  }
  for (int a = 0; a < n; a++)
    for (int c = 0; c < n; c++)
      C[a * NT + c] += (a1[a] * b3[c] + b3[a] * a1[c]) / 2 - (b1[a] * a3[c] + a3[a] * b1[c]) / 2;
}

void acal_target_cluster_finish(acal_workspace *ws, acal_result *res, int N, acal_real corr, const acal_real *C0) {
  const int m = ws->m;
  for (int k = 0; k < ACAL_MAX_TARGETS; k++) {
    const acal_target_block *tb = &ws->tg[k];
    const int n = tb->n;
    acal_real *C = res->cov_target[k];
    if (!n) { memset(C, 0, sizeof res->cov_target[k]); continue; }
    for (int a = 0; a < n; a++)
      for (int c = 0; c < n; c++) {
        acal_real v = C[a * NT + c];
        for (int d = 0; d < m; d++)
          for (int e = 0; e < m; e++) v += tb->AinvB[a * ACAL_NUM_GLOBAL + d] * C0[d * m + e] * tb->AinvB[c * ACAL_NUM_GLOBAL + e];
        C[a * NT + c] = corr * v;
      }
    for (int i = 0; i < N; i++) { /* the target's points move with it */
      if (ws->pt[i].target != k) continue;
      acal_real D[3 * NT];
      point_jacobian(ws->pt[i].rel, tb, D);
      for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) {
          acal_real v = 0;
          for (int a = 0; a < n; a++)
            for (int c = 0; c < n; c++) v += D[r * NT + a] * C[a * NT + c] * D[q * NT + c];
          res->cov_X[i][3 * r + q] = v;
        }
    }
    acal_real T[NT * NT];
    acal_target_origin_rows(ws, k, C, n, NT);
    for (int a = 0; a < NT; a++)
      for (int c = 0; c < NT; c++) T[c * NT + a] = C[a * NT + c];
    acal_target_origin_rows(ws, k, T, n, NT);
    memcpy(C, T, sizeof T);
    for (int a = 0; a < NT; a++) res->sigma_target[k][a] = a < n ? R_SQRT(C[a * NT + a] > 0 ? C[a * NT + a] : 0) : 0;
  }
}

/* Umeyama's fit of s R x + t to the points X of target k: the rotation from
 * the cross-covariance's singular vectors, u3 = u1 x u2 making it proper
 * for a flat target too (rank 2). */
static int fit_one(const acal_problem *p, const acal_result *res, const uint8_t *seen, int k, int scale_free,
                   acal_target_pose *tp) {
  acal_real mx[3] = {0, 0, 0}, mX[3] = {0, 0, 0};
  int n = 0;
  for (int i = 0; i < p->num_points; i++) {
    if (acal_point_target(p, i) != k || !seen[i]) continue;
    acal_vec3_add(mx, p->tpoint[i], mx);
    acal_vec3_add(mX, res->X[i], mX);
    n++;
  }
  if (n < 3) return -1;
  for (int a = 0; a < 3; a++) { mx[a] /= (acal_real)n; mX[a] /= (acal_real)n; }
  acal_real M[9] = {0}, vx = 0; /* M = sum (X - mX)(x - mx)^T */
  for (int i = 0; i < p->num_points; i++) {
    if (acal_point_target(p, i) != k || !seen[i]) continue;
    acal_real dx[3], dX[3];
    acal_vec3_sub(p->tpoint[i], mx, dx);
    acal_vec3_sub(res->X[i], mX, dX);
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) M[3 * r + c] += dX[r] * dx[c];
    vx += acal_vec3_dot(dx, dx);
  }
  acal_real MtM[9], ev[3], V[9];
  acal_mat3_tmul(M, M, MtM);
  acal_sym_eig(3, MtM, ev, V); /* ascending */
  acal_real v[3][3], u[3][3], sv = 0;
  for (int c = 0; c < 3; c++)
    for (int r = 0; r < 3; r++) v[c][r] = V[3 * r + (2 - c)]; /* v[0]: largest */
  for (int c = 0; c < 2; c++) {
    acal_mat3_vec(M, v[c], u[c]);
    acal_real l = acal_vec3_norm(u[c]);
    if (!(l > 0)) return -1;
    for (int r = 0; r < 3; r++) u[c][r] /= l;
    sv += l;
  }
  acal_vec3_cross(u[0], u[1], u[2]);
  acal_vec3_cross(v[0], v[1], v[2]);
  acal_real Mv3[3];
  acal_mat3_vec(M, v[2], Mv3);
  sv += acal_vec3_dot(Mv3, u[2]); /* the third singular value, signed as the proper rotation takes it */
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) tp->R[3 * r + c] = u[0][r] * v[0][c] + u[1][r] * v[1][c] + u[2][r] * v[2][c];
  acal_rot_orthonormalize(tp->R);
  tp->scale = (scale_free && vx > 0 && sv > 0) ? sv / vx : 1;
  acal_real y[3];
  acal_mat3_vec(tp->R, mx, y);
  for (int a = 0; a < 3; a++) tp->t[a] = mX[a] - tp->scale * y[a];
  tp->used = 1;
  return 0;
}

acal_status acal_target_fit(const acal_problem *p, acal_result *res, int scale_free) {
  uint8_t seen[ACAL_MAX_POINTS];
  memset(seen, 0, sizeof seen);
  for (int q = 0; q < p->num_obs; q++) seen[p->obs[q].point] = 1;
  res->num_targets = p->num_targets;
  res->target_scale_free = scale_free;
  for (int k = 0; k < ACAL_TARGET_SLOTS; k++) {
    acal_target_pose *tp = &res->target[k];
    acal_mat3_identity(tp->R);
    tp->t[0] = tp->t[1] = tp->t[2] = 0;
    tp->scale = 1;
    tp->used = 0;
  }
  for (int k = 0; k < p->num_targets; k++) {
    int n = 0;
    for (int i = 0; i < p->num_points; i++) n += acal_point_target(p, i) == k && seen[i];
    if (n == 0) continue; /* declared, not seen: no unknowns */
    if (fit_one(p, res, seen, k, scale_free, &res->target[k])) return ACAL_ERR_TARGET_DEGENERATE;
  }
  acal_target_model_points(p, res, res->target, res->X);
  return ACAL_OK;
}
#endif
