/* SPDX-License-Identifier: Apache-2.0 */
/* The rotated start's two-view part (steps 2 and 3 of start_rotated.c): the
 * image-to-image model of a station against the reference, fitted by RANSAC
 * in pixels (a homography, or the fundamental matrix by the normalised
 * 8-point algorithm), and the camera motions it gives at a trial focal
 * length (homography decomposition, Ma, Soatto, Kosecka, Sastry 2004,
 * Thm. 5.19; or the essential matrix K^T F K), filtered by cheirality. */
#include "acal/geometry.h"
#include "acal_math.h"
#include "linalg.h"
#include "start_rotated.h"
#include <string.h>

#if ACAL_ROTATED_START
/* u / n of norm n, or axis e_axis where u is 0 */
static void unit_or_axis(acal_real u[3], acal_real n, int axis) {
  for (int k = 0; k < 3; k++) u[k] = n > 0 ? u[k] / n : (acal_real)(k == axis);
}

/* 3x3 SVD A = U diag(s) V^T, s descending, from the eigenvectors of A^T A;
 * U and V proper rotations (the sign of the smallest singular value absorbs
 * a reflection: s[2] may come out negative). */
void acal_start_svd3(const acal_real A[9], acal_real U[9], acal_real s[3], acal_real V[9]) {
  acal_real M[9], w[3], E[9];
  acal_mat3_tmul(A, A, M);
  acal_sym_eig(3, M, w, E);
  for (int c = 0; c < 3; c++)
    for (int r = 0; r < 3; r++) V[3 * r + c] = E[3 * r + (2 - c)];
  acal_real v2[3] = {V[2], V[5], V[8]}, c01[3];
  acal_real v0[3] = {V[0], V[3], V[6]}, v1[3] = {V[1], V[4], V[7]};
  acal_vec3_cross(v0, v1, c01);
  if (acal_vec3_dot(c01, v2) < 0) { V[2] = -V[2]; V[5] = -V[5]; V[8] = -V[8]; }
  acal_real u[3][3];
  for (int c = 0; c < 2; c++) {
    acal_real v[3] = {V[c], V[3 + c], V[6 + c]};
    acal_mat3_vec(A, v, u[c]);
    s[c] = acal_vec3_norm(u[c]);
    unit_or_axis(u[c], s[c], c);
  }
  acal_vec3_cross(u[0], u[1], u[2]);
  acal_real n2 = acal_vec3_norm(u[2]);
  unit_or_axis(u[2], n2, 2);
  acal_real v[3] = {V[2], V[5], V[8]}, Av[3];
  acal_mat3_vec(A, v, Av);
  s[2] = acal_vec3_dot(u[2], Av);
  for (int c = 0; c < 3; c++)
    for (int r = 0; r < 3; r++) U[3 * r + c] = u[c][r];
}

/* Hartley normalisation of the pair's points: x' = (x - c) * sc */
typedef struct { acal_real c[4], sc[2]; } norm2;

static void normalise(const acal_start_work *w, const uint16_t *ids, int n, norm2 *T) {
  for (int k = 0; k < 4; k++) T->c[k] = 0;
  for (int a = 0; a < n; a++)
    for (int k = 0; k < 4; k++) T->c[k] += w->corr[ids[a]][k];
  for (int k = 0; k < 4; k++) T->c[k] /= (acal_real)n;
  for (int s = 0; s < 2; s++) {
    acal_real d = 0;
    for (int a = 0; a < n; a++) {
      const acal_real *x = w->corr[ids[a]];
      acal_real dx = x[2 * s] - T->c[2 * s], dy = x[2 * s + 1] - T->c[2 * s + 1];
      d += R_SQRT(dx * dx + dy * dy);
    }
    d /= (acal_real)n;
    T->sc[s] = d > 0 ? R_SQRT(R_C(2)) / d : R_C(1);
  }
}

/* Hartley's normalising transform x' = sc (x - c) as a 3x3 matrix, or its
 * inverse. */
static void norm_matrix(const acal_real *c, acal_real sc, int inverse, acal_real T[9]) {
  acal_mat3_identity(T);
  for (int k = 0; k < 2; k++) {
    T[4 * k] = inverse ? 1 / sc : sc;
    T[3 * k + 2] = inverse ? c[k] : -sc * c[k];
  }
}

/* The model (homography or fundamental matrix, in pixels) through the
 * points ids[0..n): the null vector of the normalised DLT.  0 or -1. */
static int fit_model(const acal_start_work *w, const uint16_t *ids, int n, int planar, acal_real Mdl[9]) {
  norm2 T;
  normalise(w, ids, n, &T);
  acal_real N[81], ev[9], V[81];
  memset(N, 0, sizeof N);
  for (int a = 0; a < n; a++) {
    const acal_real *q = w->corr[ids[a]];
    acal_real x = (q[0] - T.c[0]) * T.sc[0], y = (q[1] - T.c[1]) * T.sc[0];
    acal_real u = (q[2] - T.c[2]) * T.sc[1], v = (q[3] - T.c[3]) * T.sc[1];
    for (int k = 0; k < (planar ? 2 : 1); k++) {
      /* homography: (x, y, 1) (x) e_k - u_k (0, 0, 1) (x) (x, y, 1); F: (u, v, 1) (x) (x, y, 1) */
      acal_real r[9], uk = k ? v : u, p3[3] = {x, y, 1}, q3[3] = {u, v, 1};
      for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
          r[3 * i + j] = planar ? ((i == k) - (i == 2) * uk) * p3[j] : q3[i] * p3[j];
      for (int i = 0; i < 9; i++)
        for (int j = 0; j < 9; j++) N[9 * i + j] += r[i] * r[j];
    }
  }
  acal_sym_eig(9, N, ev, V);
  acal_real Mn[9];
  for (int k = 0; k < 9; k++) Mn[k] = V[9 * k];
  if (!planar) { /* rank 2 */
    acal_real U[9], s[3], Vv[9];
    acal_start_svd3(Mn, U, s, Vv);
    for (int r = 0; r < 9; r++) U[r] *= (r % 3 < 2) ? s[r % 3] : 0;
    acal_mat3_mul_bt(U, Vv, Mn);
  }
  /* undo: x_n = T1 x, u_n = T2 u; H = T2^-1 Hn T1, F = T2^T Fn T1 */
  acal_real T1[9], T2[9], X[9];
  norm_matrix(T.c, T.sc[0], 0, T1);
  norm_matrix(T.c + 2, T.sc[1], planar, T2);
  acal_mat3_mul(Mn, T1, X);
  if (planar) acal_mat3_mul(T2, X, Mdl);
  else acal_mat3_tmul(T2, X, Mdl);
  acal_real nrm = R_SQRT(acal_vec3_dot(Mdl, Mdl) + acal_vec3_dot(Mdl + 3, Mdl + 3) + acal_vec3_dot(Mdl + 6, Mdl + 6));
  if (!(nrm > 0) || !acal_isfinite(nrm)) return -1;
  for (int k = 0; k < 9; k++) Mdl[k] /= nrm;
  return 0;
}

/* Error of one correspondence under the model, px: transfer error of the
 * homography, Sampson distance of the fundamental matrix. */
static acal_real model_error(const acal_real Mdl[9], int planar, const acal_real q[4]) {
  acal_real x[3] = {q[0], q[1], 1}, y[3];
  acal_mat3_vec(Mdl, x, y);
  if (planar) {
    if (!(R_FABS(y[2]) > 0)) return R_HUGE;
    acal_real du = y[0] / y[2] - q[2], dv = y[1] / y[2] - q[3];
    return R_SQRT(du * du + dv * dv);
  }
  acal_real u[3] = {q[2], q[3], 1}, z[3];
  acal_mat3_tvec(Mdl, u, z);
  acal_real e = acal_vec3_dot(u, y), d = y[0] * y[0] + y[1] * y[1] + z[0] * z[0] + z[1] * z[1];
  return d > 0 ? R_FABS(e) / R_SQRT(d) : R_HUGE;
}

static int count_inliers(acal_start_work *w, int n, const acal_real Mdl[9], int planar, acal_real thr) {
  int c = 0;
  for (int a = 0; a < n; a++) {
    int in = model_error(Mdl, planar, w->corr[w->ids[a]]) <= thr;
    w->inlier[a] = (uint8_t)in;
    c += in;
  }
  return c;
}

/* RANSAC with a refit on the inliers; returns the inlier count (inlier[]
 * set), or -1. */
int acal_start_ransac(acal_start_work *w, int n, int planar, acal_real thr, acal_real Mdl[9]) {
  const int s = planar ? 4 : 8;
  if (n < s) return -1;
  int best = -1, it;
  acal_real Mb[9], Mt[9];
  uint16_t smp[8];
  for (it = 0; it < 200; it++) {
    if (n == s) for (int a = 0; a < s; a++) smp[a] = w->ids[a];
    else
      for (int a = 0; a < s; a++) {
        int dup;
        do {
          smp[a] = w->ids[rng_below(w, n)];
          dup = 0;
          for (int b = 0; b < a; b++) dup |= smp[b] == smp[a];
        } while (dup);
      }
    if (fit_model(w, smp, s, planar, Mt)) continue;
    int c = count_inliers(w, n, Mt, planar, thr);
    if (c > best) {
      best = c;
      acal_mat3_copy(Mt, Mb);
    }
    /* enough once 95% agree; else 200 samples (99.9% sure of an all-inlier
     * sample down to 50% inliers for the homography, 64% for F) */
    if (it >= 19 && 20 * best >= 19 * n) break;
    if (n == s) break;
  }
  if (best < s) return -1;
  /* refit on the inliers, twice */
  for (int round = 0; round < 2; round++) {
    count_inliers(w, n, Mb, planar, thr);
    uint16_t *in = w->ids; /* compact the inliers to the front, keep the rest after */
    int k = 0;
    for (int a = 0; a < n; a++)
      if (w->inlier[a]) { uint16_t t = in[k]; in[k] = in[a]; in[a] = t; k++; }
    if (k < s || fit_model(w, in, k, planar, Mt)) break;
    int c = count_inliers(w, n, Mt, planar, thr);
    if (c < best) break;
    best = c;
    acal_mat3_copy(Mt, Mb);
  }
  acal_mat3_copy(Mb, Mdl);
  return count_inliers(w, n, Mdl, planar, thr);
}

/* Depths of a correspondence (normalised rays x1, x2) under X2 = R X1 + t:
 * 1 if in front of both cameras. */
int acal_start_in_front(const acal_real R[9], const acal_real t[3], const acal_real x1[3], const acal_real x2[3]) {
  acal_real a[3];
  acal_mat3_vec(R, x1, a); /* l1 a - l2 x2 = -t */
  acal_real aa = acal_vec3_dot(a, a), ab = -acal_vec3_dot(a, x2), bb = acal_vec3_dot(x2, x2);
  acal_real ra = -acal_vec3_dot(a, t), rb = acal_vec3_dot(x2, t);
  acal_real det = aa * bb - ab * ab;
  if (!(det > 0)) return 0;
  acal_real l1 = (ra * bb - ab * rb) / det, l2 = (aa * rb - ab * ra) / det;
  return l1 > 0 && l2 > 0;
}

/* The camera-motion candidates of station s at the trial intrinsics,
 * filtered by cheirality on its samples; into s->cand_*, s->ncand. */
void acal_start_candidates(const intr *k, acal_start_station *s) {
  acal_real Kf[9] = {k->f, 0, k->cx, 0, k->f, k->cy, 0, 0, 1};
  acal_real Ki[9] = {1 / k->f, 0, -k->cx / k->f, 0, 1 / k->f, -k->cy / k->f, 0, 0, 1};
  acal_real X[9], Hn[9], R[4][9], t[4][3], x1[ACAL_START_SAMPLES][3], x2[ACAL_START_SAMPLES][3];
  int nc = 0;
  for (int a = 0; a < s->nsample; a++) {
    ray(k, s->sample[a][0], s->sample[a][1], x1[a]);
    ray(k, s->sample[a][2], s->sample[a][3], x2[a]);
  }
  acal_mat3_mul(s->model, Kf, X);
  if (s->planar) {
    acal_mat3_mul(Ki, X, Hn);
    acal_real U[9], sv[3], V[9];
    acal_start_svd3(Hn, U, sv, V);
    if (!(sv[1] > 0)) { s->ncand = 0; return; }
    for (int a = 0; a < 9; a++) Hn[a] /= sv[1];
    acal_real pos = 0; /* x2^T H x1 > 0: positive depths */
    for (int a = 0; a < s->nsample; a++) {
      acal_real y[3];
      acal_mat3_vec(Hn, x1[a], y);
      pos += acal_vec3_dot(x2[a], y);
    }
    if (pos < 0) for (int a = 0; a < 9; a++) Hn[a] = -Hn[a];
    acal_real s1 = sv[0] / sv[1], s3 = R_FABS(sv[2]) / sv[1];
    acal_real d13 = s1 * s1 - s3 * s3;
    if (d13 > R_C(1e-7)) { /* else no translation (the camera turned about its centre): no candidates */
      acal_real a1 = R_SQRT(1 - s3 * s3 > 0 ? 1 - s3 * s3 : 0), a3 = R_SQRT(s1 * s1 - 1 > 0 ? s1 * s1 - 1 : 0);
      acal_real v1[3] = {V[0], V[3], V[6]}, v2[3] = {V[1], V[4], V[7]}, v3[3] = {V[2], V[5], V[8]};
      acal_real Hv2[3];
      acal_mat3_vec(Hn, v2, Hv2);
      for (int sol = 0; sol < 2; sol++) {
        acal_real u[3], Nn[3], Hu[3], c[3], Uc[9], Wc[9], Rs[9];
        acal_real sg = sol ? -1 : 1;
        for (int q = 0; q < 3; q++) u[q] = (a1 * v1[q] + sg * a3 * v3[q]) / R_SQRT(d13);
        acal_vec3_cross(v2, u, Nn);
        acal_mat3_vec(Hn, u, Hu);
        acal_vec3_cross(Hv2, Hu, c);
        for (int q = 0; q < 3; q++) {
          Uc[3 * q] = v2[q]; Uc[3 * q + 1] = u[q]; Uc[3 * q + 2] = Nn[q];
          Wc[3 * q] = Hv2[q]; Wc[3 * q + 1] = Hu[q]; Wc[3 * q + 2] = c[q];
        }
        acal_mat3_mul_bt(Wc, Uc, Rs);
        if (acal_rot_orthonormalize(Rs)) continue;
        acal_real D[9], T[3];
        for (int q = 0; q < 9; q++) D[q] = Hn[q] - Rs[q];
        acal_mat3_vec(D, Nn, T);
        for (int sgn = 0; sgn < 2; sgn++) {
          acal_mat3_copy(Rs, R[nc]);
          for (int q = 0; q < 3; q++) t[nc][q] = sgn ? -T[q] : T[q];
          nc++;
        }
      }
    }
  } else {
    acal_real E[9], U[9], sv[3], V[9];
    acal_mat3_tmul(Kf, X, E);
    acal_start_svd3(E, U, sv, V);
    acal_real Wm[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}, UW[9];
    for (int sol = 0; sol < 2; sol++) {
      acal_real Wx[9];
      if (sol) acal_mat3_mul_bt(U, Wm, UW); /* U W^T */
      else acal_mat3_mul(U, Wm, UW);
      acal_mat3_mul_bt(UW, V, Wx);
      for (int sgn = 0; sgn < 2; sgn++) {
        acal_mat3_copy(Wx, R[nc]);
        for (int q = 0; q < 3; q++) t[nc][q] = sgn ? -U[3 * q + 2] : U[3 * q + 2];
        nc++;
      }
    }
  }
  /* cheirality: keep the candidates with the most samples in front */
  int cnt[4], best = 0;
  for (int c = 0; c < nc; c++) {
    cnt[c] = 0;
    if (acal_vec3_norm(t[c]) < R_C(1e-6)) { cnt[c] = s->nsample; continue; }
    for (int a = 0; a < s->nsample; a++) cnt[c] += acal_start_in_front(R[c], t[c], x1[a], x2[a]);
    if (cnt[c] > best) best = cnt[c];
  }
  s->ncand = 0;
  for (int c = 0; c < nc; c++) {
    if (cnt[c] != best || 2 * best < s->nsample) continue;
    acal_pose_copy(R[c], t[c], s->cand_R[s->ncand], s->cand_t[s->ncand]);
    s->ncand++;
  }
}
#endif
