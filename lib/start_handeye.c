/* SPDX-License-Identifier: Apache-2.0 */
/* What both routes of the rotated start (start_rotated.c) share: the
 * hand-eye rotation from rotation vectors (Kabsch) and its misfit, the
 * fine grids of the focal-length search, and steps 5 and 6: t_cg linear
 * with one scale per station, the points by linear triangulation and a few
 * alternations of the two (Andreff, Horaud, Espiau, IJRR 2001). */
#include "acal/geometry.h"
#include "acal_math.h"
#include "linalg.h"
#include "start.h"
#include "start_rotated.h"
#include <string.h>

#if ACAL_ROTATED_START
enum { FINE = 21 };

/* The rotation R with b_k ~ R a_k (least squares, Kabsch): R = U V^T from
 * the SVD of sum b_k a_k^T (acal_start_svd3's U and V are proper rotations). */
int acal_start_kabsch(const acal_real (*a)[3], const acal_real (*b)[3], int n, acal_real R[9]) {
  acal_real S[9] = {0}, U[9], s[3], V[9];
  for (int k = 0; k < n; k++)
    for (int x = 0; x < 3; x++)
      for (int y = 0; y < 3; y++) S[3 * x + y] += b[k][x] * a[k][y];
  acal_start_svd3(S, U, s, V);
  if (!(s[1] > 0)) return -1;
  acal_mat3_mul_bt(U, V, R);
  return 0;
}

/* Angle between R_cg^T R_g R_cg and the candidate R_c. */
acal_real acal_start_hand_eye_misfit(const acal_real Rcg[9], const acal_real Rg[9], const acal_real Rc[9]) {
  acal_real T[9], D[9];
  acal_mat3_tmul(Rcg, Rg, T);
  acal_mat3_mul(T, Rcg, T);
  acal_mat3_mul_bt(T, Rc, D);
  return acal_rot_angle(D);
}

/* Three shrinking grids of FINE values of the cost around the best (fb, cb)
 * of a log grid of the given step. */
void acal_start_shrink_search(acal_start_cost cost, const void *ctx, acal_start_work *w, intr *K, acal_real step,
                              acal_real *fb, acal_real *cb) {
  acal_real span = step;
  for (int round = 0; round < 3; round++) {
    acal_real c0 = *fb;
    for (int g = 0; g < FINE; g++) {
      const int half = FINE / 2; /* FINE is odd: the grid is centred on the best */
      K->f = c0 * R_EXP(span * (acal_real)(g - half) / (acal_real)half);
      acal_real c = cost(ctx, w, K);
      if (c < *cb) { *cb = c; *fb = K->f; }
    }
    span /= 8;
  }
}

/* Steps 5 and 6 with res->R_cg and the stations' chosen candidates at K->f;
 * cost (optional): the mean squared image residual, px^2. */
acal_status acal_start_t_and_points(const acal_problem *p, acal_start_work *w, const intr *K, int ref, acal_result *res,
                            acal_real *cost) {
  const int N = p->num_points;
  /* 5. t_cg and the scales: (R_g - I) t - s R_cg t_c = -t_g, s eliminated */
  acal_real Nt[9] = {0}, bt[3] = {0};
  for (int a = 0; a < w->num; a++) {
    const acal_start_station *s = &w->st[a];
    if (s->chosen < 0) continue;
    acal_real Rg[9], tg[3], c[3], P3[9], A3[9], PA[9];
    acal_start_motion(p, ref, s->station, Rg, tg);
    acal_mat3_vec(res->R_cg, s->cand_t[s->chosen], c);
    acal_real cn = acal_vec3_dot(c, c);
    for (int x = 0; x < 3; x++)
      for (int y = 0; y < 3; y++) {
        P3[3 * x + y] = (x == y) - (cn > 0 ? c[x] * c[y] / cn : 0);
        A3[3 * x + y] = Rg[3 * x + y] - (x == y);
      }
    acal_mat3_mul(P3, A3, PA); /* P A; P symmetric idempotent: A^T P A = (PA)^T (PA) */
    acal_real Py[3], y[3] = {-tg[0], -tg[1], -tg[2]};
    acal_mat3_vec(P3, y, Py);
    for (int x = 0; x < 3; x++) {
      for (int z = 0; z < 3; z++) Nt[3 * x + z] += PA[x] * PA[z] + PA[3 + x] * PA[3 + z] + PA[6 + x] * PA[6 + z];
      bt[x] += PA[x] * Py[0] + PA[3 + x] * Py[1] + PA[6 + x] * Py[2];
    }
  }
  {
    acal_real Ni[9];
    if (acal_sym3_inverse(Nt, Ni)) return ACAL_ERR_START_AXES_PARALLEL;
    acal_mat3_vec(Ni, bt, res->t_cg);
  }

  /* the camera, the points, and t_cg again with the points */
  acal_camera *cam = &res->camera;
  cam->fx = cam->fy = K->f;
  cam->u0 = K->cx;
  cam->v0 = K->cy;
  cam->k1 = cam->p1 = cam->p2 = 0;
  for (int round = 0; round < 10; round++) {
    for (int i = 0; i < N; i++)
      if (acal_start_triangulate(p, res, i)) return ACAL_ERR_POINT_SEEN_RARELY;
    acal_real t0[3];
    memcpy(t0, res->t_cg, sizeof t0);
    if (acal_start_solve_t(p, NULL, 0, 0, res) <= 0) break;
    acal_real d[3] = {res->t_cg[0] - t0[0], res->t_cg[1] - t0[1], res->t_cg[2] - t0[2]};
    if (acal_vec3_norm(d) <= R_C(1e-4) * (acal_vec3_norm(t0) + 1)) break;
  }
  for (int i = 0; i < N; i++)
    if (acal_start_triangulate(p, res, i)) return ACAL_ERR_POINT_SEEN_RARELY;
  acal_status st = acal_start_check_front(p, res, cost);
  if (st) return st;
  acal_rot_to_rpy(res->R_cg, res->rpy);
  return ACAL_OK;
}
#endif
