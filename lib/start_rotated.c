/* SPDX-License-Identifier: Apache-2.0 */
/* Start from rotated stations: for recordings without pure translations
 * (the idea of Andreff, Horaud, Espiau, "Robot hand-eye calibration using
 * structure-from-motion", IJRR 2001; the design is the project's).
 *
 * 1. Reference: the station that shares 8 or more points with the most
 *    stations; the start uses up to ACAL_MAX_START_STATIONS of those that
 *    are rotated against it by 2 deg or more.
 * 2. Per station, one image-to-image model against the reference, fitted
 *    by RANSAC in pixels (so it does not depend on the focal length): a
 *    homography when it explains the correspondences (planar scenes: every
 *    board), else the fundamental matrix (8-point).
 * 3. Focal length f (principal point at the image centre): for a trial f,
 *    the model gives the camera's motion candidates (homography
 *    decomposition, Ma, Soatto, Kosecka, Sastry 2004, Thm. 5.19; or the
 *    essential matrix K^T F K), filtered by cheirality.  Rotation angles are
 *    invariant under the hand-eye conjugation, so angle(R_c) = angle(R_g) at
 *    the right f: the median over stations of the smallest difference is
 *    minimised on a log grid (0.3 to 3 image widths, 60 values) and three
 *    shrinking grids of 21 around the best.
 * 4. Hand-eye rotation by consensus: the rotation vectors of two stations
 *    fix R_cg (axis(R_g) = R_cg axis(R_c), Kabsch); station
 *    pairs and their candidates are tried, the stations with a candidate
 *    within 3 deg of R_cg^T R_g R_cg counted, the best refitted on them.
 * 5. t_cg linear from (R_g - I) t_cg - s_j R_cg t_c = -t_g with one scale
 *    per station (eliminated), then the points by linear triangulation and
 *    a few alternations of t_cg and the points (the same algebraic error).
 * Beside steps 3-4, an affine route for views with little perspective (a
 * static camera far from a small object, where the two-view rotations drown
 * in the noise): the rotations of all stations at once by the affine
 * factorization of the points they all see (Tomasi, Kanade 1992), made
 * metric under scaled orthography and corrected for perspective by the
 * depths (Christy, Horaud 1996); R_cg by Kabsch, f by the image residual of
 * steps 5-6.  The start whose images fit better is kept.
 * The refinement with distortion follows in acal_calibrate().
 */
#include "acal/stages.h"
#include "acal/geometry.h"
#include "acal_math.h"
#include "linalg.h"
#include "start.h"
#include <string.h>

#define DEG (ACAL_PI / 180)
enum { MIN_COMMON = 8, COARSE = 60, FINE = 21 };

/* xorshift32, the workspace's state (cheap on a 32-bit MCU) */
#if ACAL_ROTATED_START
static int rng_below(acal_start_work *w, int n) {
  uint32_t x = w->rng;
  x ^= x << 13; x ^= x >> 17; x ^= x << 5;
  w->rng = x;
  return (int)(x % (uint32_t)n);
}

static int seen(const acal_problem *p, int j, int i) {
  size_t bit = (size_t)j * ACAL_MAX_POINTS + (size_t)i;
  return (p->seen[bit / 8] >> (bit % 8)) & 1;
}

static int common_points(const acal_problem *p, int a, int b) {
  int n = 0;
  for (int i = 0; i < p->num_points; i++) n += seen(p, a, i) & seen(p, b, i);
  return n;
}

/* u / n of norm n, or axis e_axis where u is 0 */
static void unit_or_axis(acal_real u[3], acal_real n, int axis) {
  for (int k = 0; k < 3; k++) u[k] = n > 0 ? u[k] / n : (acal_real)(k == axis);
}

/* 3x3 SVD A = U diag(s) V^T, s descending, from the eigenvectors of A^T A;
 * U and V proper rotations (the sign of the smallest singular value absorbs
 * a reflection: s[2] may come out negative). */
static void svd3(const acal_real A[9], acal_real U[9], acal_real s[3], acal_real V[9]) {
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
    svd3(Mn, U, s, Vv);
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
static int ransac(acal_start_work *w, int n, int planar, acal_real thr, acal_real Mdl[9]) {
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
static int in_front(const acal_real R[9], const acal_real t[3], const acal_real x1[3], const acal_real x2[3]) {
  acal_real a[3];
  acal_mat3_vec(R, x1, a); /* l1 a - l2 x2 = -t */
  acal_real aa = acal_vec3_dot(a, a), ab = -acal_vec3_dot(a, x2), bb = acal_vec3_dot(x2, x2);
  acal_real ra = -acal_vec3_dot(a, t), rb = acal_vec3_dot(x2, t);
  acal_real det = aa * bb - ab * ab;
  if (!(det > 0)) return 0;
  acal_real l1 = (ra * bb - ab * rb) / det, l2 = (aa * rb - ab * ra) / det;
  return l1 > 0 && l2 > 0;
}

typedef struct { acal_real f, cx, cy; } intr;

static void ray(const intr *k, acal_real u, acal_real v, acal_real x[3]) {
  x[0] = (u - k->cx) / k->f; x[1] = (v - k->cy) / k->f; x[2] = 1;
}

/* The camera-motion candidates of station s at the trial intrinsics,
 * filtered by cheirality on its samples; into s->cand_*, s->ncand. */
static void candidates(const intr *k, acal_start_station *s) {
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
    svd3(Hn, U, sv, V);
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
    svd3(E, U, sv, V);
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
    for (int a = 0; a < s->nsample; a++) cnt[c] += in_front(R[c], t[c], x1[a], x2[a]);
    if (cnt[c] > best) best = cnt[c];
  }
  s->ncand = 0;
  for (int c = 0; c < nc; c++) {
    if (cnt[c] != best || 2 * best < s->nsample) continue;
    acal_pose_copy(R[c], t[c], s->cand_R[s->ncand], s->cand_t[s->ncand]);
    s->ncand++;
  }
}

static acal_real median(acal_real *v, int n) {
  for (int a = 1; a < n; a++) { /* insertion sort, n <= ACAL_MAX_START_STATIONS */
    acal_real x = v[a];
    int b = a - 1;
    while (b >= 0 && v[b] > x) { v[b + 1] = v[b]; b--; }
    v[b + 1] = x;
  }
  return n % 2 ? v[n / 2] : R_C(0.5) * (v[n / 2 - 1] + v[n / 2]);
}

/* The focal-length criterion: median over stations of the smallest
 * |angle(R_c) - angle(R_g)| over the candidates (rad). */
static acal_real criterion(acal_start_work *w, const intr *k) {
  acal_real e[ACAL_MAX_START_STATIONS];
  int n = 0;
  for (int a = 0; a < w->num; a++) {
    acal_start_station *s = &w->st[a];
    candidates(k, s);
    acal_real ag = acal_vec3_norm(s->robot_w), best = R_HUGE;
    for (int c = 0; c < s->ncand; c++) {
      acal_real d = R_FABS(acal_rot_angle(s->cand_R[c]) - ag);
      if (d < best) best = d;
    }
    e[n++] = best < R_HUGE ? best : ACAL_PI;
  }
  return n ? median(e, n) : R_HUGE;
}

/* The rotation R with b_k ~ R a_k (least squares, Kabsch): R = U V^T from
 * the SVD of sum b_k a_k^T (svd3's U and V are proper rotations). */
static int kabsch(const acal_real (*a)[3], const acal_real (*b)[3], int n, acal_real R[9]) {
  acal_real S[9] = {0}, U[9], s[3], V[9];
  for (int k = 0; k < n; k++)
    for (int x = 0; x < 3; x++)
      for (int y = 0; y < 3; y++) S[3 * x + y] += b[k][x] * a[k][y];
  svd3(S, U, s, V);
  if (!(s[1] > 0)) return -1;
  acal_mat3_mul_bt(U, V, R);
  return 0;
}

/* Angle between R_cg^T R_g R_cg and the candidate R_c. */
static acal_real hand_eye_misfit(const acal_real Rcg[9], const acal_real Rg[9], const acal_real Rc[9]) {
  acal_real T[9], D[9];
  acal_mat3_tmul(Rcg, Rg, T);
  acal_mat3_mul(T, Rcg, T);
  acal_mat3_mul_bt(T, Rc, D);
  return acal_rot_angle(D);
}

/* Stations with a candidate within thr of R_cg's prediction; sets chosen. */
static int agreement(acal_start_work *w, const acal_real Rcg[9], acal_real thr, acal_real *sum) {
  int n = 0;
  *sum = 0;
  for (int a = 0; a < w->num; a++) {
    acal_start_station *s = &w->st[a];
    acal_real Rg[9], best = R_HUGE;
    acal_rot_from_axis_angle(s->robot_w, Rg);
    s->chosen = -1;
    for (int c = 0; c < s->ncand; c++) {
      acal_real d = hand_eye_misfit(Rcg, Rg, s->cand_R[c]);
      if (d < best) { best = d; s->chosen = c; }
    }
    if (best <= thr) { n++; *sum += best; } else s->chosen = -1;
  }
  return n;
}

/* Fit R_cg to the chosen candidates of the agreeing stations. */
static int refit_rotation(acal_start_work *w, acal_real Rcg[9]) {
  acal_real a[ACAL_MAX_START_STATIONS][3], b[ACAL_MAX_START_STATIONS][3];
  int n = 0;
  for (int k = 0; k < w->num; k++) {
    const acal_start_station *s = &w->st[k];
    if (s->chosen < 0) continue;
    acal_rot_to_axis_angle(s->cand_R[s->chosen], a[n]);
    memcpy(b[n], s->robot_w, sizeof b[n]);
    n++;
  }
  return n >= 2 ? kabsch((const acal_real(*)[3])a, (const acal_real(*)[3])b, n, Rcg) : -1;
}

static void gather_pair(const acal_problem *p, acal_start_work *w, int ref, int j, int *n) {
  for (int i = 0; i < p->num_points; i++) w->has[i] = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    if (o->station != ref && o->station != j) continue;
    int side = o->station == ref ? 0 : 1;
    w->corr[o->point][2 * side] = o->u;
    w->corr[o->point][2 * side + 1] = o->v;
    w->has[o->point] |= (uint8_t)(1 << side);
  }
  *n = 0;
  for (int i = 0; i < p->num_points; i++)
    if (w->has[i] == 3) w->ids[(*n)++] = (uint16_t)i;
}

/* What the focal search minimises: the angle criterion (a NULL context), or
 * the affine route's image residual. */
typedef struct {
  const acal_problem *p;
  int ref;
  const acal_real *Rcg;
  acal_result *res;
} affine_ctx;

static acal_status affine_finish(const acal_problem *p, acal_start_work *w, const intr *K, int ref, const acal_real Rcg[9],
                                 acal_result *res, acal_real *cost);

static acal_real focal_value(const affine_ctx *a, acal_start_work *w, const intr *K) {
  if (!a) return criterion(w, K);
  acal_real c = R_HUGE;
  return affine_finish(a->p, w, K, a->ref, a->Rcg, a->res, &c) == ACAL_OK ? c : R_HUGE;
}

/* Three shrinking grids of FINE values around the best (fb, cb) of a log
 * grid of the given step. */
static void shrink_search(const affine_ctx *a, acal_start_work *w, intr *K, acal_real step, acal_real *fb, acal_real *cb) {
  acal_real span = step;
  for (int round = 0; round < 3; round++) {
    acal_real c0 = *fb;
    for (int g = 0; g < FINE; g++) {
      const int half = FINE / 2; /* FINE is odd: the grid is centred on the best */
      K->f = c0 * R_EXP(span * (acal_real)(g - half) / (acal_real)half);
      acal_real c = focal_value(a, w, K);
      if (c < *cb) { *cb = c; *fb = K->f; }
    }
    span /= 8;
  }
}

static acal_status finish_t(const acal_problem *p, acal_start_work *w, const intr *K, int ref, acal_result *res,
                            acal_real *cost);

/* Steps 4 to 6 at the focal length K->f: R_cg, t_cg, the points. */
static acal_status finish(const acal_problem *p, acal_start_work *w, const intr *K, int ref, acal_result *res,
                          acal_summary *sm, acal_real misfit) {
  for (int a = 0; a < w->num; a++) candidates(K, &w->st[a]);

  /* 4. the hand-eye rotation by consensus over station pairs */
  /* 3 deg, or more where the camera rotations are noisier (the median angle
   * misfit at f says how noisy) */
  const acal_real athr = misfit * 2 > 3 * DEG ? misfit * 2 : 3 * DEG;
  acal_real Rbest[9], bsum = 0;
  int bn = -1;
  int tries = 4 * w->num * (w->num - 1) < 150 ? 4 * w->num * (w->num - 1) : 150; /* random pairs */
  for (int t = 0; t < tries; t++) {
    int a = rng_below(w, w->num), b = rng_below(w, w->num);
    if (a == b) continue;
    const acal_start_station *sa = &w->st[a], *sb = &w->st[b];
    acal_real cr[3];
    acal_vec3_cross(sa->robot_w, sb->robot_w, cr);
    if (acal_vec3_norm(cr) < R_SIN(10 * DEG) * acal_vec3_norm(sa->robot_w) * acal_vec3_norm(sb->robot_w)) continue;
    for (int ca = 0; ca < sa->ncand; ca++)
      for (int cbi = 0; cbi < sb->ncand; cbi++) {
        acal_real va[2][3], vb[2][3], Rh[9], sum;
        acal_rot_to_axis_angle(sa->cand_R[ca], va[0]);
        acal_rot_to_axis_angle(sb->cand_R[cbi], va[1]);
        memcpy(vb[0], sa->robot_w, sizeof vb[0]);
        memcpy(vb[1], sb->robot_w, sizeof vb[1]);
        if (kabsch((const acal_real(*)[3])va, (const acal_real(*)[3])vb, 2, Rh)) continue;
        int n = agreement(w, Rh, athr, &sum);
        if (n > bn || (n == bn && sum < bsum)) { bn = n; bsum = sum; acal_mat3_copy(Rh, Rbest); }
      }
  }
  if (bn < 2) { sm->start_agreeing = bn > 0 ? bn : 0; return ACAL_ERR_START_INCONSISTENT; }
  for (int round = 0; round < 3; round++) {
    acal_real sum, Rn[9];
    agreement(w, Rbest, athr, &sum); /* sets each station's chosen candidate */
    if (refit_rotation(w, Rn)) break;
    acal_mat3_copy(Rn, Rbest);
  }
  bn = agreement(w, Rbest, athr, &bsum);
  sm->start_agreeing = bn;
  if (bn < 2 || 5 * bn < 2 * w->num) return ACAL_ERR_START_INCONSISTENT;
  acal_mat3_copy(Rbest, res->R_cg);
  return finish_t(p, w, K, ref, res, NULL);
}

/* Steps 5 and 6 with res->R_cg and the stations' chosen candidates at K->f;
 * cost (optional): the mean squared image residual, px^2. */
static acal_status finish_t(const acal_problem *p, acal_start_work *w, const intr *K, int ref, acal_result *res,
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
  if (kabsch((const acal_real(*)[3])a, (const acal_real(*)[3])bw, w->num, Rcg)) return R_HUGE;
  for (int k = 0; k < w->num; k++) {
    acal_real Rg[9];
    acal_rot_from_axis_angle(bw[k], Rg);
    acal_real d = hand_eye_misfit(Rcg, Rg, w->st[k].affine_R);
    e2 += d * d;
  }
  return R_SQRT(e2 / (acal_real)w->num);
}

/* The affine route at K->f: each station's translation direction with its
 * rotation fixed (t . (R x1 x x2) = 0 on the samples, least squares; the sign
 * by cheirality), then steps 5 and 6; cost: the mean squared image residual. */
static acal_status affine_finish(const acal_problem *p, acal_start_work *w, const intr *K, int ref, const acal_real Rcg[9],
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
    for (int k = 0; k < s->nsample; k++) front += in_front(s->affine_R, t, x1[k], x2[k]);
    if (2 * front < s->nsample)
      for (int x = 0; x < 3; x++) t[x] = -t[x];
    acal_pose_copy(s->affine_R, t, s->cand_R[0], s->cand_t[0]);
    s->ncand = 1;
    s->chosen = 0;
  }
  acal_mat3_copy(Rcg, res->R_cg);
  return finish_t(p, w, K, ref, res, cost);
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
      acal_real c = focal_value(&a, w, K);
      if (c < cm) { cm = c; *fm = K->f; }
    }
  else {
    K->f = *fm = f0;
    cm = focal_value(&a, w, K);
  }
  if (cm < R_HUGE) shrink_search(&a, w, K, coarse ? step : 8 * step, fm, &cm);
  return cm;
}

/* The affine route (step 7 of docs/algorithm.md): the factorization, both
 * mirror images followed; then again with the perspective taken out by the
 * depths of the start so far (x z / mean z is scaled orthographic: Christy,
 * Horaud, PAMI 1996), in the mirror image nearer the rotations so far, while
 * the rotations fit the robot's better.  Returns the best start's image
 * residual (R_HUGE where the route does not apply), its R_cg, f and rms
 * rotation misfit; st[].affine_R hold its rotations. */
static acal_real affine_start(const acal_problem *p, acal_start_work *w, intr K, acal_real lo, acal_real hi, int ref,
                              acal_result *res, acal_real Raff[9], acal_real *faff, acal_real *maff) {
  acal_real caff = R_HUGE;
  for (int it = 0; it < 4; it++) {
    if (it) {
      for (int a = 0; a < w->num; a++) acal_mat3_copy(w->st[a].affine_best, w->st[a].affine_R);
      K.f = *faff;
      if (affine_finish(p, w, &K, ref, Raff, res, NULL)) break;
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

/* Step 3 and the rest from the two-view models: the focal length by the
 * angle criterion on [lo, hi] (K: the principal point), then steps 4-6. */
static acal_status two_view_start(const acal_problem *p, acal_start_work *w, intr K, acal_real lo, acal_real hi, int ref,
                                  acal_result *res, acal_summary *sm) {
  acal_real crit[COARSE], fb = lo, cb = R_HUGE;
  acal_real step = R_LOG(hi / lo) / (COARSE - 1);
  for (int g = 0; g < COARSE; g++) {
    K.f = lo * R_EXP(step * (acal_real)g);
    crit[g] = criterion(w, &K);
    if (crit[g] < cb) { cb = crit[g]; fb = K.f; }
  }
  /* the best rival: the smallest value outside a factor 1.5 around the best */
  acal_real rival = R_HUGE, frival = 0;
  for (int g = 0; g < COARSE; g++) {
    acal_real fg = lo * R_EXP(step * (acal_real)g);
    if (fg > fb / R_C(1.5) && fg < fb * R_C(1.5)) continue;
    int minimum = (g == 0 || crit[g] <= crit[g - 1]) && (g == COARSE - 1 || crit[g] <= crit[g + 1]);
    if (minimum && crit[g] < rival) { rival = crit[g]; frival = fg; }
  }
  shrink_search(NULL, w, &K, step, &fb, &cb);
  sm->start_focal_px = fb;
  sm->start_focal_rival_px = frival;
  sm->start_angle_error_deg = cb / DEG;
  /* no focal length fits the angles: the correspondences are wrong (a flat
   * curve of a bad fit is no ambiguity) */
  if (!(cb < 5 * DEG)) return ACAL_ERR_START_INCONSISTENT;
  /* a rival minimum nearly as good: finish the start from both, keep the
   * one whose images fit better; ambiguous if they fit alike */
  K.f = fb;
  acal_status st = finish(p, w, &K, ref, res, sm, cb);
  if (rival < R_HUGE && rival <= R_C(1.5) * cb + R_C(0.1) * DEG) {
    acal_real c1 = R_HUGE, c2 = R_HUGE;
    if (st == ACAL_OK) acal_start_check_front(p, res, &c1);
    acal_summary keep = *sm;
    K.f = frival; /* into res too: the first is made again if it wins (no second result to hold) */
    acal_status st2 = finish(p, w, &K, ref, res, sm, cb);
    if (st2 == ACAL_OK) acal_start_check_front(p, res, &c2);
    if (!(c2 < R_HUGE) && !(c1 < R_HUGE)) return st;
    if (c1 < R_HUGE && c2 < R_HUGE && c1 <= R_C(1.02) * c2 && c2 <= R_C(1.02) * c1) return ACAL_ERR_START_FOCAL_AMBIGUOUS;
    if (c2 < c1) {
      sm->start_focal_px = frival;
      sm->start_focal_rival_px = fb;
      st = st2;
    } else {
      *sm = keep;
      K.f = fb;
      st = finish(p, w, &K, ref, res, sm, cb);
    }
  }
  return st;
}


acal_status acal_start_rotated(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res || !p->finished || !acal_model_name(o->model)) return ACAL_ERR_ARGUMENT;
  acal_summary *sm = &res->summary;
  memset(sm, 0, sizeof *sm);
  res->has_covariance = 0;
  acal_workspace_reset(ws);
  res->model = o->model;
  res->num_points = p->num_points;
  acal_start_work *w = &ws->start;
  w->rng = 0x5eed1234u ^ (uint32_t)p->num_obs;
  const int N = p->num_points, S = p->num_stations;
  {
    int32_t total[ACAL_MAX_POINTS];
    for (int i = 0; i < N; i++) total[i] = 0;
    for (int k = 0; k < p->num_obs; k++) total[p->obs[k].point]++;
    for (int i = 0; i < N; i++) if (total[i] < 2) return ACAL_ERR_POINT_SEEN_RARELY;
  }

  /* 1. the reference: most stations sharing MIN_COMMON points with it */
  int ref = -1, best = 0, most = 0;
  for (int r = 0; r < S; r++) {
    if (!p->stations[r].has_pose) continue;
    int n = 0;
    for (int j = 0; j < S; j++) {
      if (j == r || !p->stations[j].has_pose) continue;
      int c = common_points(p, r, j);
      if (c > most) most = c;
      if (c >= MIN_COMMON) n++;
    }
    if (n > best) { best = n; ref = r; }
  }
  sm->start_common_points = most;
  sm->start_pairs = best;
  if (ref < 0) return ACAL_ERR_START_FEW_COMMON_POINTS;
  sm->reference_station = ref;

  /* the (first ACAL_MAX_START_STATIONS) rotated stations that share enough points with it */
  w->num = 0;
  acal_real maxrot = 0;
  for (int j = 0; j < S; j++) {
    if (j == ref || !p->stations[j].has_pose || common_points(p, ref, j) < MIN_COMMON) continue;
    acal_real R[9], t[3], wv[3];
    acal_start_motion(p, ref, j, R, t);
    acal_rot_to_axis_angle(R, wv);
    acal_real ang = acal_vec3_norm(wv);
    if (ang > maxrot) maxrot = ang;
    if (ang < 2 * DEG || w->num == ACAL_MAX_START_STATIONS) continue; /* no rotation information, or full */
    acal_start_station *s = &w->st[w->num++];
    memset(s, 0, sizeof *s);
    s->station = j;
    memcpy(s->robot_w, wv, sizeof wv);
  }
  sm->start_rotation_deg = maxrot / DEG;
  if (w->num < 2 || maxrot < 5 * DEG) return ACAL_ERR_START_ROTATIONS_SMALL;
  { /* spread of the axes: the largest angle from the first station's (either sign) */
    acal_real sp = 0, *a0 = w->st[0].robot_w;
    for (int a = 1; a < w->num; a++) {
      acal_real cr[3], *aj = w->st[a].robot_w;
      acal_vec3_cross(a0, aj, cr);
      acal_real x = acal_vec3_norm(cr) / (acal_vec3_norm(a0) * acal_vec3_norm(aj));
      if (x > sp) sp = x;
    }
    sm->start_axis_spread_deg = R_ASIN(sp < 1 ? sp : 1) / DEG;
    if (sm->start_axis_spread_deg < 3) return ACAL_ERR_START_AXES_PARALLEL;
  }

  /* 2. the image-to-image models */
  const acal_real thr = 3; /* px */
  int kept = 0;
  for (int a = 0; a < w->num; a++) {
    acal_start_station *s = &w->st[a];
    int n;
    gather_pair(p, w, ref, s->station, &n);
    int in = ransac(w, n, 1, thr, s->model);
    s->planar = in >= 0 && (acal_real)in >= R_C(0.9) * (acal_real)n;
    if (!s->planar) in = ransac(w, n, 0, thr, s->model);
    s->nsample = 0;
    if (in < MIN_COMMON || 2 * in < n) continue; /* inconsistent pair: dropped */
    /* samples for the cheirality tests: spread over the inliers */
    for (int b = 0, taken = 0; b < n && s->nsample < ACAL_START_SAMPLES; b++) {
      if (!w->inlier[b]) continue;
      if (taken++ * ACAL_START_SAMPLES < s->nsample * in) continue;
      memcpy(s->sample[s->nsample++], w->corr[w->ids[b]], sizeof s->sample[0]);
    }
    w->st[kept++] = *s;
  }
  w->num = kept;
  if (kept < 2) return ACAL_ERR_START_INCONSISTENT;

  /* 3. the focal length: the two-view route and, where every station sees 8
   * points in common, the affine one; the start whose images fit better */
  intr K = {0, (acal_real)(p->width - 1) / 2, (acal_real)(p->height - 1) / 2};
  acal_real lo = R_C(0.3) * (acal_real)p->width, hi = 3 * (acal_real)p->width;
  if (o->focal_hint_px > 0) { lo = o->focal_hint_px / 2; hi = o->focal_hint_px * 2; }
  /* the affine route where the two-view one failed or its angles fit
   * loosely (median misfit 2 deg or more: 0.5-2.2 deg on the eye-in-hand
   * rotated cell at 0.5 px, 2.5-4.5 deg in the static-camera cell's few
   * successes); the start whose images fit better */
  const uint32_t rng0 = w->rng;
  acal_status st = two_view_start(p, w, K, lo, hi, ref, res, sm);
  if (st != ACAL_OK || !(sm->start_angle_error_deg < 2)) {
    acal_real ctwo = R_HUGE, Raff[9], faff = 0, maff = R_HUGE;
    if (st == ACAL_OK) acal_start_check_front(p, res, &ctwo);
    const acal_summary keep = *sm;
    acal_real caff = affine_start(p, w, K, lo, hi, ref, res, Raff, &faff, &maff);
    K.f = faff;
    if (caff < ctwo && affine_finish(p, w, &K, ref, Raff, res, NULL) == ACAL_OK) { /* made again: res holds one start at a time */
      sm->start_focal_rival_px = st == ACAL_OK ? sm->start_focal_px : 0;
      sm->start_focal_px = faff;
      sm->start_angle_error_deg = maff / DEG;
      sm->start_agreeing = w->num;
      st = ACAL_OK;
    } else { /* the two-view start again, with the same random numbers */
      *sm = keep;
      w->rng = rng0;
      if (st == ACAL_OK) st = two_view_start(p, w, K, lo, hi, ref, res, sm);
    }
  }
  if (st) return st;
  sm->start_used = ACAL_START_ROTATED;
  return ACAL_OK;
}

#else
acal_status acal_start_rotated(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res) return ACAL_ERR_ARGUMENT;
  return ACAL_ERR_NOT_BUILT;
}
#endif

acal_status acal_start_guess(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res || !p->finished || !acal_model_name(o->model)) return ACAL_ERR_ARGUMENT;
  const acal_camera *g = &o->guess_camera;
  if (!(g->fx > 0) || !(g->fy > 0) || !acal_isfinite(g->u0) || !acal_isfinite(g->v0)) return ACAL_ERR_ARGUMENT;
  acal_real R[9];
  memcpy(R, o->guess_R_cg, sizeof R);
  if (acal_rot_orthonormalize(R)) return ACAL_ERR_ARGUMENT;
  memset(&res->summary, 0, sizeof res->summary);
  res->has_covariance = 0;
  acal_workspace_reset(ws);
  res->model = o->model;
  res->num_points = p->num_points;
  res->camera = *g;
  memcpy(res->R_cg, R, sizeof R);
  memcpy(res->t_cg, o->guess_t_cg, sizeof res->t_cg);
  for (int i = 0; i < p->num_points; i++)
    if (acal_start_triangulate(p, res, i)) return ACAL_ERR_POINT_SEEN_RARELY;
  acal_status st = acal_start_check_front(p, res, NULL);
  if (st) return st;
  acal_rot_to_rpy(res->R_cg, res->rpy);
  res->summary.start_used = ACAL_START_GUESS;
  return ACAL_OK;
}
