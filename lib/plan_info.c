/* SPDX-License-Identifier: Apache-2.0 */
/* Next-best-station planning (docs/planning.md): choose stations one at a
 * time by the information their predicted observations add to the globals,
 * with the points eliminated as in the reduction (22)-(23); and the robot's
 * time along a plan.
 *
 * Information update.  Before a station, point i has the blocks A_i, B_i of
 * (15) and the globals the reduced matrix S = B0 - sum_i B_i^T A_i^-1 B_i.
 * The station adds, for each point it sees, two rows [Jx_i Jg_i] (unit
 * weight: S is in units of sigma0^-2).  Given the globals g, point i is
 * known to A_i^-1 about x_i = x_i* - T_i g (T_i = A_i^-1 B_i), so its new
 * rows say y = (Jg_i - Jx_i T_i) g + Jx_i e + noise, e ~ N(0, A_i^-1), and
 * S grows by the exact rank-2 term
 *   W_i^T (I_2 + Jx_i A_i^-1 Jx_i^T)^-1 W_i,  W_i = Jg_i - Jx_i T_i,
 * which is the Schur complement of the enlarged (A_i + Jx^T Jx, B_i + Jx^T Jg)
 * by the matrix inversion lemma.  The points are independent given g, so
 * the station's terms add over its points. */
#include "acal/plan.h"
#include "acal/geometry.h"
#include "acal/mount.h"
#include "acal/params.h"
#include "acal/stages.h"
#include "acal_math.h"
#include "linalg.h"
#include "plan_candidates.h"
#include "refine.h"
#include <string.h>

#if ACAL_PLAN_INFO
void acal_plan_limits_info_default(acal_plan_limits *lim, const acal_problem *p, const acal_result *current) {
  acal_plan_limits_default(lim, p, current);
  /* the pool's extremes (image corners, large tilts) carry most of the
   * information: a finer grid reaches closer to the corners' margin */
  lim->grid = 7;
  lim->gamma_max_deg = lim->max_tilt_deg;
  lim->gamma_step_deg = lim->max_tilt_deg / 2;
  lim->tilt_corners = 1;
  /* eye-in-hand: 0.6x to 1.5x the points' mean depth instead of 0.75x to
   * 1.25x, since the near and far views decide the principal point
   * (docs/planning.md); nearer than 0.6x a tracker with one frame a station
   * loses points.  Eye-to-hand keeps the grid's range: there the wider one
   * gave larger sigmas of the camera's pose */
  if (p->mount != ACAL_MOUNT_EYE_TO_HAND) {
    lim->min_depth *= R_C(0.8);
    lim->max_depth *= R_C(1.2);
  }
  /* tilted views at the corners can bring two points' images together:
   * keep them 30 px apart, or half their closest spacing at station 0
   * where the constellation is small in the image */
  acal_real sep = 60;
  const acal_camera *c = &current->camera;
  for (int i = 0; i < current->num_points; i++)
    for (int k = 0; k < i; k++) {
      const acal_real *a = current->X[i], *b = current->X[k];
      if (!(a[2] > 0) || !(b[2] > 0)) continue;
      acal_real du = c->fx * (a[0] / a[2] - b[0] / b[2]), dv = c->fy * (a[1] / a[2] - b[1] / b[2]);
      acal_real d = R_SQRT(du * du + dv * dv);
      if (d < sep) sep = d;
    }
  lim->min_separation_px = sep / 2;
}
#else
/* without the information planner its pool is the grid planner's */
void acal_plan_limits_info_default(acal_plan_limits *lim, const acal_problem *p, const acal_result *current) {
  acal_plan_limits_default(lim, p, current);
}
#endif

void acal_info_options_default(acal_info_options *o) {
  o->max_stations = 77; /* 90 with the optimal planner's 13 initial stations */
  o->model = -1;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) { o->weight[k] = 1; o->target_sigma[k] = 0; }
  /* the tangential terms decide the identification of M2-like lenses
   * (docs/planning.md: 96% instead of 90% at 0.46 px in 50 runs) */
  o->weight[ACAL_P_P1] = o->weight[ACAL_P_P2] = 5;
}

#if ACAL_PLAN_INFO
/* diag of A^-1 for SPD A (n x n, n <= ACAL_NUM_GLOBAL; only its lower
 * triangle is read) by Cholesky of A scaled to unit diagonal (the globals'
 * units differ by orders of magnitude, which single precision does not
 * survive); -1 if not PD.  Run for every candidate scored: the reciprocals
 * of L's diagonal replace the divisions.  With inv, also all of A^-1: no
 * threshold on L's diagonal as acal_spd_inverse()'s, which single precision
 * trips once the plan leaves globals correlated to 1 - 1e-4 (k2 and k3) */
static int spd_inverse_diag(int n, const acal_real *A, acal_real *diag, acal_real *inv) {
  acal_real L[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL], col[ACAL_NUM_GLOBAL], sc[ACAL_NUM_GLOBAL], rl[ACAL_NUM_GLOBAL];
  if (n < 1 || n > ACAL_NUM_GLOBAL) return -1;
  for (int i = 0; i < n; i++) {
    if (!(A[i * n + i] > 0)) return -1;
    sc[i] = 1 / R_SQRT(A[i * n + i]);
  }
  for (int i = 0; i < n; i++) {
    acal_real *Li = L + i * n;
    for (int j = 0; j <= i; j++) {
      const acal_real *Lj = L + j * n;
      acal_real s = A[i * n + j] * sc[i] * sc[j];
      for (int k = 0; k < j; k++) s -= Li[k] * Lj[k];
      if (i == j) {
        if (!(s > 0)) return -1;
        Li[i] = R_SQRT(s);
        rl[i] = 1 / Li[i];
      } else {
        Li[j] = s * rl[j];
      }
    }
  }
  /* A^-1 = L^-T L^-1: diag_k = sum_i (L^-1)_ik^2, column k of L^-1 by forward substitution */
  for (int k = 0; k < n; k++) {
    acal_real d = 0;
    for (int i = k; i < n; i++) {
      const acal_real *Li = L + i * n;
      acal_real s = i == k ? 1 : 0;
      for (int j = k; j < i; j++) s -= Li[j] * col[j];
      col[i] = s * rl[i];
      d += col[i] * col[i];
      if (inv) inv[i * n + k] = col[i]; /* L^-1, lower, in inv's lower triangle until below */
    }
    diag[k] = d * sc[k] * sc[k];
  }
  if (inv) { /* A^-1 = sc L^-T L^-1 sc, the upper triangle first (L^-1 is still in the lower) */
    for (int a = 0; a < n; a++)
      for (int b = n - 1; b > a; b--) {
        acal_real t = 0;
        for (int i = b; i < n; i++) t += inv[i * n + a] * inv[i * n + b];
        inv[a * n + b] = t * sc[a] * sc[b];
      }
    for (int a = 0; a < n; a++) {
      inv[a * n + a] = diag[a];
      for (int b = 0; b < a; b++) inv[a * n + b] = inv[b * n + a];
    }
  }
  return 0;
}

/* The station frame of a flange pose, in the problem's frames. */
static void frame_of(const acal_problem *p, const acal_result *r, const acal_plan_station *s, acal_station_frame *f) {
  acal_station_frame_mount(p->mount, r->R_cg, r->t_cg, p->R_bg0, p->t_bg0, s->R_bg, s->t_bg, f);
}

typedef struct {
  const acal_problem *p;
  const acal_result *r;
  const acal_info_options *o;
  acal_workspace *ws;
  acal_info_work *w;
  acal_camera_consts cq;       /* of cur's camera, for the residuals */
  int32_t index;               /* of the candidate being visited */
  int32_t best;                /* -1: none yet */
  acal_real best_J, best_diag[ACAL_NUM_GLOBAL];
  acal_plan_station best_s;
  acal_real J_now;             /* the criterion at w->S, where w->G is */
  int bound;                   /* w->G is there: skip by the bound */
} info_ctx;

/* dS (lower triangle) += sum_r z_r z_r^T over four rows z_r of length m:
 * two points' terms at a time, their rows held in registers */
static void add_rows4(int m, acal_real (*z)[ACAL_NUM_GLOBAL], acal_real *dS) {
  for (int a = 0; a < m; a++) {
    const acal_real z0 = z[0][a], z1 = z[1][a], z2 = z[2][a], z3 = z[3][a];
    acal_real *row = dS + a * m;
    for (int d = 0; d <= a; d++) row[d] += z0 * z[0][d] + z1 * z[1][d] + z2 * z[2][d] + z3 * z[3][d];
  }
}

/* The scaled rank-2 terms of station s: dS (m x m, in an array of
 * ACAL_NUM_GLOBAL^2; its lower triangle) = sum_i W_i^T M_i^-1 W_i, as
 * sum_i Z_i^T Z_i with Z_i = L_i^-1 W_i, M_i = L_i L_i^T (2 x 2 Cholesky).
 * With update set, the blocks A_i, B_i, B0 (unscaled) also take the
 * station's rows, for acal_refine_reduce() to recompute S from them.  -1 if
 * a point would not project. */
static int station_info(const info_ctx *c, const acal_plan_station *s, acal_real *dS, int update) {
  const int m = c->w->m, N = c->p->num_points;
  const acal_result *r = c->r;
  const acal_camera *cam = &r->camera;
  acal_workspace *ws = c->ws;
  acal_station_frame f;
  frame_of(c->p, r, s, &f);
  for (int a = 0; a < ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL; a++) dS[a] = 0; /* callers pass the full size */
  acal_real Z[4][ACAL_NUM_GLOBAL];
  int rows = 0;
  for (int i = 0; i < N; i++) {
    acal_point_block *b = &ws->pt[i];
    if (!b->nobs) continue; /* not determined now: no information through it */
    acal_real u, v, res[2], Jg[2 * ACAL_NUM_GLOBAL], Jx[6];
    /* the Jacobians are those at the predicted pixel; the image-space
     * residual (and OpenCV's) finds that pixel itself, from the ideal one,
     * so only the compensated residual needs it projected first */
    if (cam->lens != ACAL_LENS_OPENCV && cam->residual != ACAL_RESIDUAL_IMAGE) {
      if (acal_project_pixel(cam, &f, r->X[i], &u, &v)) return -1;
    } else {
      if (acal_project(cam, &f, r->X[i], &u, &v)) return -1;
      u += cam->u0;
      v += cam->v0;
    }
    if (acal_residual_consts(cam, &c->cq, &f, r->X[i], u, v, res, Jg, Jx)) return -1;
    acal_real JA[6], M[3]; /* M = I + Jx A^-1 Jx^T (M[2] the 1,0 entry) */
    for (int q = 0; q < 2; q++)
      for (int d = 0; d < 3; d++)
        JA[3 * q + d] = Jx[3 * q] * b->Ainv[d] + Jx[3 * q + 1] * b->Ainv[3 + d] + Jx[3 * q + 2] * b->Ainv[6 + d];
    M[0] = 1 + JA[0] * Jx[0] + JA[1] * Jx[1] + JA[2] * Jx[2];
    M[1] = 1 + JA[3] * Jx[3] + JA[4] * Jx[4] + JA[5] * Jx[5];
    M[2] = JA[3] * Jx[0] + JA[4] * Jx[1] + JA[5] * Jx[2];
    if (!(M[0] > 0)) return -1;
    acal_real l11 = R_SQRT(M[0]), l21 = M[2] / l11, e = M[1] - l21 * l21;
    if (!(e > 0)) return -1;
    acal_real r11 = 1 / l11, r22 = 1 / R_SQRT(e), l21r = l21 * r11;
    const acal_real *T = c->w->T[i];
    acal_real *z0 = Z[rows], *z1 = Z[rows + 1];
    for (int a = 0; a < m; a++) {
      int k = c->w->active[a];
      /* W = (Jg - Jx T) diag(scale), Z = L^-1 W */
      acal_real w0 = Jg[k] - Jx[0] * T[a] - Jx[1] * T[m + a] - Jx[2] * T[2 * m + a];
      acal_real w1 = Jg[ACAL_NUM_GLOBAL + k] - Jx[3] * T[a] - Jx[4] * T[m + a] - Jx[5] * T[2 * m + a];
      acal_real sa = c->w->scale[a] * c->w->unit[a];
      z0[a] = w0 * (sa * r11);
      z1[a] = (w1 - l21r * w0) * (sa * r22);
    }
    rows += 2;
    if (rows == 4) { add_rows4(m, Z, dS); rows = 0; }
    if (update) {
      acal_real Ja[2 * ACAL_NUM_GLOBAL];
      for (int a = 0; a < m; a++) {
        Ja[a] = Jg[c->w->active[a]];
        Ja[m + a] = Jg[ACAL_NUM_GLOBAL + c->w->active[a]];
      }
      for (int a = 0; a < 3; a++) {
        for (int d = 0; d < 3; d++) b->A[3 * a + d] += Jx[a] * Jx[d] + Jx[3 + a] * Jx[3 + d];
        for (int d = 0; d < m; d++) b->B[a * m + d] += Jx[a] * Ja[d] + Jx[3 + a] * Ja[m + d];
      }
      for (int a = 0; a < m; a++)
        for (int d = 0; d < m; d++) ws->B0[a * m + d] += Ja[a] * Ja[d] + Ja[m + a] * Ja[m + d];
      /* A^-1 by the same lemma, (A + Jx^T Jx)^-1 = A^-1 - (L^-1 JA)^T (L^-1 JA):
       * inverting the grown A instead fails in single precision once the
       * plan's rows make it ill-conditioned (a point's depth along rays the
       * plan adds little to), though A only grew */
      acal_real g0[3], g1[3];
      for (int d = 0; d < 3; d++) {
        g0[d] = JA[d] * r11;
        g1[d] = (JA[3 + d] - l21 * g0[d]) * r22;
      }
      for (int a = 0; a < 3; a++)
        for (int d = 0; d < 3; d++) b->Ainv[3 * a + d] -= g0[a] * g0[d] + g1[a] * g1[d];
      b->nobs++;
    }
  }
  if (rows) { /* an odd point last: two zero rows */
    for (int a = 0; a < m; a++) Z[2][a] = Z[3][a] = 0;
    add_rows4(m, Z, dS);
  }
  return 0;
}

static int is_used(const acal_info_work *w, int32_t k) { return (w->used[k >> 3] >> (k & 7)) & 1; }

/* The criterion of the information S (scaled; its lower triangle) and the
 * diagonal of S^-1. */
static int criterion(const info_ctx *c, const acal_real *S, acal_real *J, acal_real *diag) {
  const int m = c->w->m;
  if (spd_inverse_diag(m, S, diag, NULL)) return -1;
  acal_real s = 0;
  for (int a = 0; a < m; a++) s += c->o->weight[c->w->active[a]] * c->w->unit[a] * c->w->unit[a] * diag[a];
  *J = s;
  return 0;
}

/* The criterion's gradient at w->S, where it is J_now: G = S^-1 diag(w)
 * S^-1, so that J(S + dS) >= J(S) - tr(G dS) for every dS >= 0 (J is convex
 * in S, and this is its tangent plane).  A candidate whose bound is no lower
 * than the best criterion so far cannot win and needs no Cholesky factor.
 * Without S^-1 no candidate is skipped. */
static void gradient(info_ctx *c, acal_real J_now) {
  acal_info_work *w = c->w;
  const int m = w->m;
  acal_real Q[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];
  c->J_now = J_now;
  c->bound = !spd_inverse_diag(m, w->S, Q, w->G);
  for (int a = 0; a < m; a++) /* Q = G, then into w->G in place of S^-1 */
    for (int b = 0; b < m; b++) {
      acal_real s = 0;
      for (int k = 0; k < m; k++) s += w->G[a * m + k] * c->o->weight[w->active[k]] * w->unit[k] * w->unit[k] * w->G[k * m + b];
      Q[a * m + b] = s;
    }
  memcpy(w->G, Q, sizeof Q);
}

static acal_status score(void *ctx, const acal_plan_station *s) {
  info_ctx *c = ctx;
  int32_t k = c->index++;
  if (k >= ACAL_MAX_CANDIDATES) return ACAL_ERR_LIMIT;
  if (is_used(c->w, k)) return ACAL_OK;
  const int m = c->w->m;
  acal_real S[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL], J, diag[ACAL_NUM_GLOBAL];
  if (station_info(c, s, S, 0)) return ACAL_OK;
  if (c->bound) { /* the tangent bound (gradient()), lower triangle of the symmetric dS */
    const acal_real *G = c->w->G;
    acal_real t = 0;
    for (int a = 0; a < m; a++) {
      acal_real ta = 0;
      for (int d = 0; d < a; d++) ta += G[a * m + d] * S[a * m + d];
      t += 2 * ta + G[a * m + a] * S[a * m + a];
    }
    /* a margin for the rounding of both sides: only near-ties are scored */
    if (c->best >= 0 && c->J_now - t > c->best_J + R_SQRT(ACAL_EPS) * c->J_now) { c->w->bounded++; return ACAL_OK; }
  }
  for (int a = 0; a < m; a++)
    for (int d = 0; d <= a; d++) S[a * m + d] += c->w->S[a * m + d];
  if (criterion(c, S, &J, diag)) return ACAL_OK;
  if (c->best < 0 || J < c->best_J) {
    c->best = k;
    c->best_J = J;
    memcpy(c->best_diag, diag, sizeof diag);
    c->best_s = *s;
  }
  return ACAL_OK;
}

/* T_i = A_i^-1 B_i of every point, after A_i^-1 is current */
static void update_T(const acal_problem *p, acal_workspace *ws, acal_info_work *w) {
  for (int i = 0; i < p->num_points; i++)
    if (ws->pt[i].nobs) acal_refine_ainv_b(ws, i, w->T[i]);
}

static void predicted_sigmas(const info_ctx *c, const acal_real *diag) {
  acal_info_work *w = c->w;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) w->sigma[k] = 0;
  for (int a = 0; a < w->m; a++) w->sigma[w->active[a]] = w->sigma0 * w->scale[a] * w->unit[a] * R_SQRT(diag[a]);
}

static int targets_met(const acal_info_options *o, const acal_info_work *w) {
  int any = 0;
  for (int a = 0; a < w->m; a++) {
    acal_real t = o->target_sigma[w->active[a]];
    if (t > 0) {
      any = 1;
      if (w->sigma[w->active[a]] > t) return 0;
    }
  }
  return any;
}

acal_status acal_plan_information(const acal_problem *p, const acal_result *cur, const acal_plan_limits *lim,
                                  const acal_info_options *o, acal_workspace *ws, acal_info_work *w,
                                  acal_plan *plan) {
  if (!p || !cur || !lim || !o || !ws || !w || !plan || !p->finished || o->max_stations < 0) return ACAL_ERR_ARGUMENT;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
    if (!(o->weight[k] >= 0) || !(o->target_sigma[k] >= 0) || !acal_isfinite(o->weight[k]) || !acal_isfinite(o->target_sigma[k]))
      return ACAL_ERR_ARGUMENT;
  /* the fullest model of the camera's lens (not of cur->model: "none" is
   * both lenses' smallest model) */
  acal_model model = o->model >= 0 ? (acal_model)o->model : acal_lens_full_model((acal_lens)cur->camera.lens);
  if (!acal_model_name(model) || acal_model_lens(model) != (acal_lens)cur->camera.lens) return ACAL_ERR_ARGUMENT;
  /* the blocks of (15) at the current calibration, for the model planned
   * for; if the data so far do not determine it (the fullest model from a
   * short initial set, in single precision), for the current calibration's */
  acal_real cost, rhs[ACAL_NUM_GLOBAL], diag[ACAL_NUM_GLOBAL];
  acal_status st = ACAL_OK;
  for (int attempt = 0; attempt < 2; attempt++) {
    acal_workspace_set_model(ws, attempt ? cur->model : model);
    st = acal_normal_equations(p, cur, ws, &cost);
    if (!st) st = acal_refine_reduce(p, ws, 0, rhs);
    if (!st && spd_inverse_diag(ws->m, ws->S, diag, NULL)) st = ACAL_ERR_SINGULAR;
    if (st != ACAL_ERR_SINGULAR || (acal_model)cur->model == model) break;
  }
  if (st) return st;
  const int m = ws->m;
  /* with no weight on the model's globals every station gains nothing */
  int weighted = 0;
  for (int a = 0; a < m; a++) weighted |= o->weight[ws->active[a]] > 0;
  if (!weighted) return ACAL_ERR_PLAN_WEIGHTS;
  memset(w->used, 0, sizeof w->used);
  w->m = m;
  for (int a = 0; a < m; a++) w->active[a] = ws->active[a];
  w->picks = w->candidates = w->bounded = 0;
  w->stop = ACAL_INFO_STOP_BUDGET;
  w->sigma0 = cur->summary.sigma0_px > 0 ? cur->summary.sigma0_px : 1;
  /* scale: every global in units of its current sigma (over sigma0), which
   * makes the criterion scale-free and the Cholesky well conditioned */
  for (int a = 0; a < m; a++) w->scale[a] = R_SQRT(diag[a]), w->unit[a] = 1;
  for (int a = 0; a < m; a++)
    for (int d = 0; d < m; d++) w->S[a * m + d] = ws->S[a * m + d] * w->scale[a] * w->scale[d];
  update_T(p, ws, w);
  info_ctx c;
  memset(&c, 0, sizeof c);
  c.p = p; c.r = cur; c.o = o; c.ws = ws; c.w = w; c.best = -1;
  acal_camera_consts_make(&cur->camera, &c.cq);
  if (criterion(&c, w->S, &w->criterion, diag)) return ACAL_ERR_SINGULAR;
  predicted_sigmas(&c, diag);
  gradient(&c, w->criterion);
  acal_plan_begin(p, plan);
  int32_t skipped = 0, budget = o->max_stations < ACAL_MAX_STATIONS - 1 ? o->max_stations : ACAL_MAX_STATIONS - 1;
  if (targets_met(o, w)) { w->stop = ACAL_INFO_STOP_TARGET; return ACAL_OK; }
  while (w->picks < budget) {
    c.index = 0;
    c.best = -1;
    st = acal_plan_candidates(p, cur, lim, score, &c, &skipped);
    if (st) return st;
    w->candidates = c.index;
    plan->skipped = skipped;
    if (c.best < 0 || !(c.best_J < w->criterion * (1 - 16 * ACAL_EPS))) { w->stop = ACAL_INFO_STOP_NO_GAIN; break; }
    /* take it: the same rank-2 terms into S, its rows into the blocks */
    acal_real dS[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];
    if (station_info(&c, &c.best_s, dS, 1)) return ACAL_ERR_SINGULAR; /* scored above, so cannot happen */
    for (int a = 0; a < m; a++)
      for (int d = 0; d <= a; d++) w->S[a * m + d] = w->S[d * m + a] = w->S[a * m + d] + dS[a * m + d];
    update_T(p, ws, w);
    w->used[c.best >> 3] = (uint8_t)(w->used[c.best >> 3] | (1u << (c.best & 7)));
    plan->st[plan->num_stations++] = c.best_s;
    w->picks++;
    w->criterion = c.best_J;
    predicted_sigmas(&c, c.best_diag);
    if (targets_met(o, w)) { w->stop = ACAL_INFO_STOP_TARGET; break; }
    /* S in units of the predicted sigmas: a sigma that the plan shrinks
     * 400-fold (k3's from a short initial set) would otherwise leave S so
     * ill-conditioned that single precision cannot tell the gains apart */
    acal_real f[ACAL_NUM_GLOBAL];
    for (int a = 0; a < m; a++) f[a] = R_SQRT(c.best_diag[a]), w->unit[a] *= f[a];
    for (int a = 0; a < m; a++)
      for (int d = 0; d < m; d++) w->S[a * m + d] *= f[a] * f[d];
    gradient(&c, c.best_J);
  }
  return ACAL_OK;
}

#else
acal_status acal_plan_information(const acal_problem *p, const acal_result *cur, const acal_plan_limits *lim,
                                  const acal_info_options *o, acal_workspace *ws, acal_info_work *w,
                                  acal_plan *plan) {
  if (!p || !cur || !lim || !o || !ws || !w || !plan) return ACAL_ERR_ARGUMENT;
  return ACAL_ERR_NOT_BUILT;
}
#endif

/* ---- robot time ---- */

void acal_robot_time_default(acal_robot_time *m) {
  m->speed_mm_s = 100;
  m->speed_deg_s = 30;
  m->settle_s = 1;
  m->capture_s = R_C(0.5);
}

acal_real acal_robot_seconds(const acal_robot_time *m, const acal_real Ra[9], const acal_real ta[3],
                             const acal_real Rb[9], const acal_real tb[3]) {
  acal_real D[9], d2 = 0;
  for (int k = 0; k < 3; k++) d2 += (tb[k] - ta[k]) * (tb[k] - ta[k]);
  acal_mat3_tmul(Ra, Rb, D);
  acal_real tt = R_SQRT(d2) / m->speed_mm_s, tr = acal_rot_angle(D) * (180 / ACAL_PI) / m->speed_deg_s;
  return (tt > tr ? tt : tr) + m->settle_s + m->capture_s;
}

#if ACAL_PLAN_INFO
static acal_real leg(const acal_robot_time *m, const acal_plan_station *a, const acal_plan_station *b) {
  return acal_robot_seconds(m, a->R_bg, a->t_bg, b->R_bg, b->t_bg);
}

acal_real acal_plan_order(acal_plan *plan, const acal_robot_time *m, const acal_real R[9], const acal_real t[3]) {
  if (!plan || !m || !R || !t || !(m->speed_mm_s > 0) || !(m->speed_deg_s > 0) || !(m->settle_s >= 0) ||
      !(m->capture_s >= 0) || plan->num_stations < 1 || plan->num_stations > ACAL_MAX_STATIONS)
    return -1;
  acal_plan_station here;
  memcpy(here.R_bg, R, sizeof here.R_bg);
  memcpy(here.t_bg, t, sizeof here.t_bg);
  const int n = plan->num_stations;
  acal_plan_station *s = plan->st;
  /* nearest neighbour from (R, t) over stations 1 .. n-1 (0 stays the reference) */
  const acal_plan_station *prev = &here;
  for (int i = 1; i < n; i++) {
    int best = i;
    acal_real bt = leg(m, prev, &s[i]);
    for (int j = i + 1; j < n; j++) {
      acal_real tj = leg(m, prev, &s[j]);
      if (tj < bt) { bt = tj; best = j; }
    }
    acal_plan_station x = s[i]; s[i] = s[best]; s[best] = x;
    prev = &s[i];
  }
  /* 2-opt on the open path here, s[1], ..., s[n-1]: reverse s[i..k] when
   * the legs (i-1, i) and (k, k+1) cost more than (i-1, k) and (i, k+1) */
  for (int pass = 0, improved = 1; improved && pass < 50; pass++) {
    improved = 0;
    for (int i = 1; i < n - 1; i++)
      for (int k = i + 1; k < n; k++) {
        const acal_plan_station *a = i == 1 ? &here : &s[i - 1];
        acal_real before = leg(m, a, &s[i]), after = leg(m, a, &s[k]);
        if (k + 1 < n) { before += leg(m, &s[k], &s[k + 1]); after += leg(m, &s[i], &s[k + 1]); }
        if (after < before - R_C(1e-6)) {
          for (int x = i, y = k; x < y; x++, y--) { acal_plan_station q = s[x]; s[x] = s[y]; s[y] = q; }
          improved = 1;
        }
      }
  }
  acal_real total = 0;
  prev = &here;
  for (int i = 1; i < n; i++) { total += leg(m, prev, &s[i]); prev = &s[i]; }
  return total;
}
#else
acal_real acal_plan_order(acal_plan *plan, const acal_robot_time *m, const acal_real R[9], const acal_real t[3]) {
  (void)plan; (void)m; (void)R; (void)t;
  return -1; /* not built: the order is the information planner's */
}
#endif
