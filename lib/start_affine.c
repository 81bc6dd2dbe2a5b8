/* SPDX-License-Identifier: Apache-2.0 */
/* The rotated start's affine route (start_rotated.c), for views with little
 * perspective: the rotations of all stations at once by the affine
 * factorization of the points they all see (Tomasi, Kanade, IJCV 1992),
 * made metric under scaled orthography and corrected for perspective by
 * the depths (Christy, Horaud, PAMI 1996); R_cg by Kabsch, f by the image
 * residual of steps 5 and 6. */
#include "acal/geometry.h"
#include "acal_math.h"
#include "linalg.h"
#include "start_rotated.h"
#include <string.h>

#if ACAL_ROTATED_START
/* The affine route, for views with little perspective (a static camera
 * 0.5-1 m from a small object): there the two-view models hardly see
 * perspective, their rotations drown in the image noise (the bas-relief
 * ambiguity of two views), but all stations together determine them: the
 * affine factorization (Tomasi, Kanade, IJCV 1992) of the points seen at
 * every station, with the metric constraints of scaled orthography (rows of
 * each camera orthogonal and of equal length).  Sets st[].affine_R, the
 * camera's rotation reference -> station; 0, or -1 where it does not apply.
 * With est, each image point is first scaled by its depth over the mean
 * depth of the view under est. */
static int affine_rotations(const acal_problem *p, acal_start_work *w, int ref, const intr *K, const acal_result *est) {
  enum { NF = ACAL_START_FACT_POINTS };
  int n = 0;
  for (int i = 0; i < p->num_points; i++) {
    int all = n < NF && seen(p, ref, i);
    for (int a = 0; all && a < w->num; a++) all = seen(p, w->st[a].station, i);
    w->has[i] = (uint8_t)(all ? n + 1 : 0); /* position + 1 among the factorized points */
    if (all) w->fact_ids[n++] = (uint16_t)i;
  }
  if (n < MIN_COMMON) return -1;
  acal_real *G = w->fact, *V = w->fact_v, ev[NF], M0[6] = {0}, N6[36], l[36], e6[6];
  for (int k = 0; k < n * n; k++) G[k] = 0;
  for (int pass = 0; pass < 2; pass++) {
    acal_real s3[3];
    if (pass) { /* the rank-3 factor: M_j = W_j V3 diag(ev)^(-1/4) */
      acal_sym_eig(n, G, ev, V);
      if (!(ev[n - 3] > 0)) return -1;
      for (int c = 0; c < 3; c++) s3[c] = 1 / R_SQRT(R_SQRT(ev[n - 1 - c]));
      memset(N6, 0, sizeof N6);
    }
    for (int a = -1; a < w->num; a++) {
      const int j = a < 0 ? ref : w->st[a].station;
      acal_real xy[2][NF] = {{0}}, z[NF] = {0}, m = 0;
      acal_station_frame f;
      if (est) acal_station_frame_make(est->R_cg, est->t_cg, p->stations[j].R_g0j, p->stations[j].t_g0j, &f);
      for (int k = 0; k < p->num_obs; k++) {
        const acal_obs *o = &p->obs[k];
        if (o->station != j || !w->has[o->point]) continue;
        const int b = w->has[o->point] - 1;
        xy[0][b] = o->u - K->cx;
        xy[1][b] = o->v - K->cy;
        z[b] = est ? acal_vec3_dot(f.W + 6, est->X[o->point]) + f.b[2] : 1;
        if (!(z[b] > 0)) return -1;
        m += z[b];
      }
      for (int b = 0; b < n; b++) { xy[0][b] *= z[b] * (acal_real)n / m; xy[1][b] *= z[b] * (acal_real)n / m; }
      for (int r = 0; r < 2; r++) { /* centred: the translation of the view drops out */
        m = 0;
        for (int b = 0; b < n; b++) m += xy[r][b];
        for (int b = 0; b < n; b++) xy[r][b] -= m / (acal_real)n;
      }
      if (!pass) {
        for (int b = 0; b < n; b++)
          for (int c = 0; c < n; c++) G[n * b + c] += xy[0][b] * xy[0][c] + xy[1][b] * xy[1][c];
        continue;
      }
      acal_real *Mj = a < 0 ? M0 : w->st[a].affine_R, nm = 0;
      for (int r = 0; r < 2; r++)
        for (int c = 0; c < 3; c++) {
          acal_real x = 0;
          for (int b = 0; b < n; b++) x += xy[r][b] * V[n * b + (n - 1 - c)];
          Mj[3 * r + c] = x * s3[c];
          nm += Mj[3 * r + c] * Mj[3 * r + c];
        }
      if (!(nm > 0)) return -1;
      for (int k = 0; k < 6; k++) Mj[k] /= R_SQRT(nm);
      /* a^T L a - b^T L b = 0 and a^T L b = 0 for the rows a, b: linear in
       * the six entries of the symmetric L = Q Q^T */
      const acal_real *x = Mj, *y = Mj + 3;
      acal_real q[2][6];
      for (int r = 0; r < 2; r++) {
        const acal_real *u = x, *v = r ? y : x; /* a^T L a, then a^T L b */
        q[r][0] = u[0] * v[0]; q[r][1] = u[0] * v[1] + u[1] * v[0]; q[r][2] = u[0] * v[2] + u[2] * v[0];
        q[r][3] = u[1] * v[1]; q[r][4] = u[1] * v[2] + u[2] * v[1]; q[r][5] = u[2] * v[2];
      }
      acal_real bb[6] = {y[0] * y[0], 2 * y[0] * y[1], 2 * y[0] * y[2], y[1] * y[1], 2 * y[1] * y[2], y[2] * y[2]};
      for (int k = 0; k < 6; k++) q[0][k] -= bb[k];
      for (int r = 0; r < 2; r++)
        for (int b = 0; b < 6; b++)
          for (int c = 0; c < 6; c++) N6[6 * b + c] += q[r][b] * q[r][c];
    }
  }
  acal_sym_eig(6, N6, e6, l);
  acal_real L[9] = {l[0], l[6], l[12], l[6], l[18], l[24], l[12], l[24], l[30]}, d[3], E[9], Q[9];
  if (L[0] + L[4] + L[8] < 0)
    for (int k = 0; k < 9; k++) L[k] = -L[k];
  acal_sym_eig(3, L, d, E);
  if (!(d[0] > 0)) return -1; /* no metric camera fits: not near scaled orthography */
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) Q[3 * r + c] = E[3 * r + c] * R_SQRT(d[c]);
  /* the rotation of each view: rows Q^T a, Q^T b orthonormalised, and their cross product */
  acal_real Rref[9];
  for (int a = -1; a < w->num; a++) {
    acal_real *Mj = a < 0 ? M0 : w->st[a].affine_R, Rj[9];
    acal_mat3_tvec(Q, Mj, Rj);
    acal_mat3_tvec(Q, Mj + 3, Rj + 3);
    acal_real n1 = acal_vec3_norm(Rj);
    if (!(n1 > 0)) return -1;
    acal_vec3_div(Rj, n1, Rj);
    acal_real dt = acal_vec3_dot(Rj, Rj + 3);
    acal_vec3_axpy(Rj + 3, -dt, Rj, Rj + 3);
    acal_real n2 = acal_vec3_norm(Rj + 3);
    if (!(n2 > 0)) return -1;
    acal_vec3_div(Rj + 3, n2, Rj + 3);
    acal_vec3_cross(Rj, Rj + 3, Rj + 6);
    if (a < 0) acal_mat3_copy(Rj, Rref);
    else acal_mat3_mul_bt(Rj, Rref, w->st[a].affine_R); /* X_cj = R_j R_ref^T X_cref */
  }
  return 0;
}

/* The factorization's mirror image D R D (D = diag(1, 1, -1)), which gives
 * the same images under scaled orthography.  Its rotation vectors are the
 * true ones turned by 180 deg about the optical axis, so the robot's
 * rotations cannot tell the two apart: both are finished, the images decide. */
static void mirror_rot(acal_real R[9]) {
  static const uint8_t k[4] = {2, 5, 6, 7};
  for (int i = 0; i < 4; i++) R[k[i]] = -R[k[i]];
}

static void affine_mirror(acal_start_work *w) {
  for (int k = 0; k < w->num; k++) mirror_rot(w->st[k].affine_R);
}

/* R_cg from the affine rotations (Kabsch on the rotation vectors); returns
 * the rms misfit (rad), or R_HUGE. */
static acal_real affine_hand_eye(acal_start_work *w, acal_real Rcg[9]) {
  acal_real a[ACAL_MAX_START_STATIONS][3], e2 = 0;
  for (int k = 0; k < w->num; k++) acal_rot_to_axis_angle(w->st[k].affine_R, a[k]);
  acal_real bw[ACAL_MAX_START_STATIONS][3];
  for (int k = 0; k < w->num; k++) memcpy(bw[k], w->st[k].robot_w, sizeof bw[k]);
  if (acal_start_kabsch((const acal_real(*)[3])a, (const acal_real(*)[3])bw, w->num, Rcg)) return R_HUGE;
  for (int k = 0; k < w->num; k++) {
    acal_real Rg[9];
    acal_rot_from_axis_angle(bw[k], Rg);
    acal_real d = acal_start_hand_eye_misfit(Rcg, Rg, w->st[k].affine_R);
    e2 += d * d;
  }
  return R_SQRT(e2 / (acal_real)w->num);
}

/* The affine route at K->f: each station's translation direction with its
 * rotation fixed (t . (R x1 x x2) = 0 on the samples, least squares; the sign
 * by cheirality), then steps 5 and 6; cost: the mean squared image residual. */
acal_status acal_start_affine_finish(const acal_problem *p, acal_start_work *w, const intr *K, int ref, const acal_real Rcg[9],
                                 acal_result *res, acal_real *cost) {
  for (int a = 0; a < w->num; a++) {
    acal_start_station *s = &w->st[a];
    acal_real x1[ACAL_START_SAMPLES][3], x2[ACAL_START_SAMPLES][3], N3[9] = {0}, ev[3], E[9];
    for (int k = 0; k < s->nsample; k++) {
      acal_real y[3], r[3];
      ray(K, s->sample[k][0], s->sample[k][1], x1[k]);
      ray(K, s->sample[k][2], s->sample[k][3], x2[k]);
      acal_mat3_vec(s->affine_R, x1[k], y);
      acal_vec3_cross(y, x2[k], r);
      for (int x = 0; x < 3; x++)
        for (int z = 0; z < 3; z++) N3[3 * x + z] += r[x] * r[z];
    }
    acal_sym_eig(3, N3, ev, E);
    acal_real t[3] = {E[0], E[3], E[6]};
    int front = 0;
    for (int k = 0; k < s->nsample; k++) front += acal_start_in_front(s->affine_R, t, x1[k], x2[k]);
    if (2 * front < s->nsample)
      for (int x = 0; x < 3; x++) t[x] = -t[x];
    acal_pose_copy(s->affine_R, t, s->cand_R[0], s->cand_t[0]);
    s->ncand = 1;
    s->chosen = 0;
  }
  acal_mat3_copy(Rcg, res->R_cg);
  return acal_start_t_and_points(p, w, K, ref, res, cost);
}

/* What the affine route's focal search minimises: the image residual of its
 * start at K->f (R_HUGE where it fails). */
typedef struct {
  const acal_problem *p;
  int ref;
  const acal_real *Rcg;
  acal_result *res;
} affine_ctx;

static acal_real image_cost(const void *ctx, acal_start_work *w, const intr *K) {
  const affine_ctx *a = ctx;
  acal_real c = R_HUGE;
  return acal_start_affine_finish(a->p, w, K, a->ref, a->Rcg, a->res, &c) == ACAL_OK ? c : R_HUGE;
}

/* The affine route's start from the rotations in st[].affine_R (one mirror
 * image): R_cg, and f minimising the image residual, on the coarse grid over
 * [lo, hi] and three shrinking ones, or (coarse 0) on the shrinking ones only
 * from f0 (the first spanning +-30%).  Returns the residual, or R_HUGE. */
static acal_real affine_eval(const acal_problem *p, acal_start_work *w, intr *K, acal_real lo, acal_real hi, int coarse,
                             acal_real f0, int ref, acal_result *res, acal_real Rm[9], acal_real *fm, acal_real *mm) {
  acal_real cm = R_HUGE;
  if (!((*mm = affine_hand_eye(w, Rm)) < R_HUGE)) return R_HUGE;
  affine_ctx a = {p, ref, Rm, res};
  const acal_real step = R_LOG(hi / lo) / (COARSE - 1);
  if (coarse)
    for (int g = 0; g < COARSE; g++) {
      K->f = lo * R_EXP(step * (acal_real)g);
      acal_real c = image_cost(&a, w, K);
      if (c < cm) { cm = c; *fm = K->f; }
    }
  else {
    K->f = *fm = f0;
    cm = image_cost(&a, w, K);
  }
  if (cm < R_HUGE) acal_start_shrink_search(image_cost, &a, w, K, coarse ? step : 8 * step, fm, &cm);
  return cm;
}

/* The affine route (step 7 of docs/algorithm.md): the factorization, both
 * mirror images followed; then again with the perspective taken out by the
 * depths of the start so far (x z / mean z is scaled orthographic: Christy,
 * Horaud, PAMI 1996), in the mirror image nearer the rotations so far, while
 * the rotations fit the robot's better.  Returns the best start's image
 * residual (R_HUGE where the route does not apply), its R_cg, f and rms
 * rotation misfit; st[].affine_R hold its rotations. */
acal_real acal_start_affine(const acal_problem *p, acal_start_work *w, intr K, acal_real lo, acal_real hi, int ref,
                              acal_result *res, acal_real Raff[9], acal_real *faff, acal_real *maff) {
  acal_real caff = R_HUGE;
  for (int it = 0; it < 4; it++) {
    if (it) {
      for (int a = 0; a < w->num; a++) acal_mat3_copy(w->st[a].affine_best, w->st[a].affine_R);
      K.f = *faff;
      if (acal_start_affine_finish(p, w, &K, ref, Raff, res, NULL)) break;
    }
    if (affine_rotations(p, w, ref, &K, it ? res : NULL)) break;
    acal_real Ri[9], fi = 0, ci = R_HUGE, mi = R_HUGE;
    int mirror = 0;
    if (!it) {
      for (int m = 0; m < 2; m++) {
        acal_real Rm[9], fm = 0, mm;
        if (m) affine_mirror(w);
        acal_real cm = affine_eval(p, w, &K, lo, hi, 1, 0, ref, res, Rm, &fm, &mm);
        if (cm < ci) { ci = cm; fi = fm; mi = mm; mirror = m; acal_mat3_copy(Rm, Ri); }
      }
      if (!mirror) affine_mirror(w);
    } else {
      acal_real d[2] = {0, 0};
      for (int a = 0; a < w->num; a++) {
        acal_real R[9], D[9];
        acal_mat3_copy(w->st[a].affine_R, R);
        for (int m = 0; m < 2; m++) {
          if (m) mirror_rot(R);
          acal_mat3_tmul(R, w->st[a].affine_best, D);
          d[m] += acal_rot_angle(D);
        }
      }
      if (d[1] < d[0]) affine_mirror(w);
      ci = affine_eval(p, w, &K, lo, hi, 0, *faff, ref, res, Ri, &fi, &mi);
    }
    if (!(ci < R_HUGE) || (it && !(mi < R_C(0.95) * *maff))) break;
    caff = ci; *faff = fi; *maff = mi;
    acal_mat3_copy(Ri, Raff);
    for (int b = 0; b < w->num; b++) acal_mat3_copy(w->st[b].affine_R, w->st[b].affine_best);
  }
  for (int a = 0; caff < R_HUGE && a < w->num; a++) acal_mat3_copy(w->st[a].affine_best, w->st[a].affine_R);
  return caff;
}
#endif
