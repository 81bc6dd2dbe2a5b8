/* SPDX-License-Identifier: Apache-2.0 */
/* Rotations and rigid transforms; conventions of docs/conventions.md. */
#include "acal/geometry.h"
#include "acal_math.h"
#include "linalg.h"
#include <string.h>

void acal_mat3_identity(acal_real R[9]) {
  for (int k = 0; k < 9; k++) R[k] = (k % 4 == 0) ? R_C(1) : R_C(0);
}

/* C = A' B' with A' = A or A^T (a_t) and B' = B or B^T (b_t); C may alias
 * A or B.  The three products below share this loop. */
static void mat3_product(const acal_real A[9], int a_t, const acal_real B[9], int b_t, acal_real C[9]) {
  const int ar = a_t ? 1 : 3, ak = a_t ? 3 : 1, bk = b_t ? 1 : 3, bc = b_t ? 3 : 1;
  acal_real T[9];
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++)
      T[3 * r + c] = A[r * ar] * B[c * bc] + A[r * ar + ak] * B[bk + c * bc] + A[r * ar + 2 * ak] * B[2 * bk + c * bc];
  memcpy(C, T, sizeof T);
}

void acal_mat3_mul(const acal_real A[9], const acal_real B[9], acal_real C[9]) { mat3_product(A, 0, B, 0, C); }

void acal_mat3_tmul(const acal_real A[9], const acal_real B[9], acal_real C[9]) { mat3_product(A, 1, B, 0, C); }

void acal_mat3_mul_bt(const acal_real A[9], const acal_real B[9], acal_real C[9]) { mat3_product(A, 0, B, 1, C); }

/* The matrix-vector products written out, not by a strided loop like the
 * products above: they are the inner loop of the residuals and the planner
 * (a loop costs the planner 4% more instructions for 88 B less flash). */
void acal_mat3_vec(const acal_real A[9], const acal_real x[3], acal_real y[3]) {
  acal_real a = A[0] * x[0] + A[1] * x[1] + A[2] * x[2];
  acal_real b = A[3] * x[0] + A[4] * x[1] + A[5] * x[2];
  acal_real c = A[6] * x[0] + A[7] * x[1] + A[8] * x[2];
  y[0] = a; y[1] = b; y[2] = c;
}

void acal_mat3_tvec(const acal_real A[9], const acal_real x[3], acal_real y[3]) {
  acal_real a = A[0] * x[0] + A[3] * x[1] + A[6] * x[2];
  acal_real b = A[1] * x[0] + A[4] * x[1] + A[7] * x[2];
  acal_real c = A[2] * x[0] + A[5] * x[1] + A[8] * x[2];
  y[0] = a; y[1] = b; y[2] = c;
}

void acal_vec3_add(const acal_real a[3], const acal_real b[3], acal_real c[3]) {
  for (int k = 0; k < 3; k++) c[k] = a[k] + b[k];
}

void acal_vec3_sub(const acal_real a[3], const acal_real b[3], acal_real c[3]) {
  for (int k = 0; k < 3; k++) c[k] = a[k] - b[k];
}

void acal_vec3_axpy(const acal_real a[3], acal_real s, const acal_real b[3], acal_real c[3]) {
  for (int k = 0; k < 3; k++) c[k] = a[k] + s * b[k];
}

void acal_vec3_div(const acal_real a[3], acal_real s, acal_real c[3]) {
  for (int k = 0; k < 3; k++) c[k] = a[k] / s;
}

void acal_mat3_vec_add(const acal_real A[9], const acal_real x[3], const acal_real b[3], acal_real y[3]) {
  acal_mat3_vec(A, x, y);
  acal_vec3_add(y, b, y);
}

void acal_vec3_cross(const acal_real a[3], const acal_real b[3], acal_real c[3]) {
  acal_real x = a[1] * b[2] - a[2] * b[1];
  acal_real y = a[2] * b[0] - a[0] * b[2];
  acal_real z = a[0] * b[1] - a[1] * b[0];
  c[0] = x; c[1] = y; c[2] = z;
}

acal_real acal_vec3_dot(const acal_real a[3], const acal_real b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

acal_real acal_vec3_norm(const acal_real a[3]) { return R_SQRT(acal_vec3_dot(a, a)); }

acal_real acal_mat3_det(const acal_real A[9]) {
  return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
         A[2] * (A[3] * A[7] - A[4] * A[6]);
}

void acal_rot_from_rpy(const acal_real rpy[3], acal_real R[9]) {
  acal_real ca = R_COS(rpy[0]), sa = R_SIN(rpy[0]);
  acal_real cb = R_COS(rpy[1]), sb = R_SIN(rpy[1]);
  acal_real cg = R_COS(rpy[2]), sg = R_SIN(rpy[2]);
  R[0] = cg * cb; R[1] = cg * sb * sa - sg * ca; R[2] = cg * sb * ca + sg * sa;
  R[3] = sg * cb; R[4] = sg * sb * sa + cg * ca; R[5] = sg * sb * ca - cg * sa;
  R[6] = -sb;     R[7] = cb * sa;                R[8] = cb * ca;
}

void acal_rot_to_rpy(const acal_real R[9], acal_real rpy[3]) {
  acal_real s = -R[6];
  if (s > R_C(1)) s = R_C(1);
  if (s < R_C(-1)) s = R_C(-1);
  rpy[1] = R_ASIN(s);
  if (R_FABS(s) < R_C(1) - R_C(10) * ACAL_EPS) {
    rpy[0] = R_ATAN2(R[7], R[8]);
    rpy[2] = R_ATAN2(R[3], R[0]);
  } else { /* gimbal lock: only alpha -/+ gamma is defined; put it in alpha */
    rpy[2] = R_C(0);
    rpy[0] = R_ATAN2(s * R[1], R[4]);
  }
}

void acal_rot_from_quat(const acal_real q[4], acal_real R[9]) {
  acal_real w = q[0], x = q[1], y = q[2], z = q[3];
  R[0] = 1 - 2 * (y * y + z * z); R[1] = 2 * (x * y - w * z);     R[2] = 2 * (x * z + w * y);
  R[3] = 2 * (x * y + w * z);     R[4] = 1 - 2 * (x * x + z * z); R[5] = 2 * (y * z - w * x);
  R[6] = 2 * (x * z - w * y);     R[7] = 2 * (y * z + w * x);     R[8] = 1 - 2 * (x * x + y * y);
}

void acal_rot_to_quat(const acal_real R[9], acal_real q[4]) {
  /* Shepperd's method: pivot on the largest of w, x, y, z for accuracy. */
  acal_real tr = R[0] + R[4] + R[8];
  acal_real d[4] = {tr, R[0], R[4], R[8]};
  int k = 0;
  for (int i = 1; i < 4; i++) if (d[i] > d[k]) k = i;
  acal_real w, x, y, z;
  if (k == 0) {
    acal_real s = R_SQRT(1 + tr) * 2;
    w = s / 4; x = (R[7] - R[5]) / s; y = (R[2] - R[6]) / s; z = (R[3] - R[1]) / s;
  } else if (k == 1) {
    acal_real s = R_SQRT(1 + R[0] - R[4] - R[8]) * 2;
    w = (R[7] - R[5]) / s; x = s / 4; y = (R[1] + R[3]) / s; z = (R[2] + R[6]) / s;
  } else if (k == 2) {
    acal_real s = R_SQRT(1 + R[4] - R[0] - R[8]) * 2;
    w = (R[2] - R[6]) / s; x = (R[1] + R[3]) / s; y = s / 4; z = (R[5] + R[7]) / s;
  } else {
    acal_real s = R_SQRT(1 + R[8] - R[0] - R[4]) * 2;
    w = (R[3] - R[1]) / s; x = (R[2] + R[6]) / s; y = (R[5] + R[7]) / s; z = s / 4;
  }
  acal_real n = R_SQRT(w * w + x * x + y * y + z * z);
  if (w < 0) n = -n;
  q[0] = w / n; q[1] = x / n; q[2] = y / n; q[3] = z / n;
}

void acal_rot_from_axis_angle(const acal_real w[3], acal_real R[9]) {
  acal_real th2 = acal_vec3_dot(w, w);
  acal_real a, b; /* R = I + a [w]x + b [w]x^2 */
  if (th2 < R_C(1e-8)) { /* Taylor series avoids 0/0 */
    a = 1 - th2 / 6;
    b = R_C(0.5) - th2 / 24;
  } else {
    acal_real th = R_SQRT(th2);
    a = R_SIN(th) / th;
    b = (1 - R_COS(th)) / th2;
  }
  acal_real x = w[0], y = w[1], z = w[2];
  R[0] = 1 - b * (y * y + z * z); R[1] = -a * z + b * x * y;    R[2] = a * y + b * x * z;
  R[3] = a * z + b * x * y;       R[4] = 1 - b * (x * x + z * z); R[5] = -a * x + b * y * z;
  R[6] = -a * y + b * x * z;      R[7] = a * x + b * y * z;     R[8] = 1 - b * (x * x + y * y);
}

void acal_rot_to_axis_angle(const acal_real R[9], acal_real w[3]) {
  /* Through the quaternion: accurate near 0 and near pi. */
  acal_real q[4];
  acal_rot_to_quat(R, q);
  acal_real s = R_SQRT(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  acal_real th = 2 * R_ATAN2(s, q[0]);
  acal_real f = (s < ACAL_EPS) ? R_C(2) : th / s;
  w[0] = f * q[1]; w[1] = f * q[2]; w[2] = f * q[3];
}

acal_real acal_rot_angle(const acal_real R[9]) {
  acal_real w[3];
  acal_rot_to_axis_angle(R, w);
  return acal_vec3_norm(w);
}

int acal_rot_orthonormalize(acal_real M[9]) {
  acal_real det = acal_mat3_det(M);
  if (!(det > 0)) return -1;
  /* Polar iteration X <- (X + X^-T)/2 converges quadratically to the rotation factor. */
  for (int it = 0; it < 30; it++) {
    acal_real d = acal_mat3_det(M);
    if (!(d > 0)) return -1;
    acal_real C[9]; /* X^-T = adj(X)^T / det */
    acal_mat3_adjugate(M, C);
    acal_real change = 0;
    for (int k = 0; k < 9; k++) {
      acal_real n = R_C(0.5) * (M[k] + C[3 * (k % 3) + k / 3] / d);
      change += R_FABS(n - M[k]);
      M[k] = n;
    }
    if (change < R_C(10) * ACAL_EPS) break;
  }
  return 0;
}

int acal_rpy_from_body_rate(const acal_real rpy[3], acal_real Einv[9]) {
  /* Body rate of R = Rz Ry Rx: w = ex da + Rx^T ey db + Rx^T Ry^T ez dg. */
  acal_real ca = R_COS(rpy[0]), sa = R_SIN(rpy[0]);
  acal_real cb = R_COS(rpy[1]), sb = R_SIN(rpy[1]);
  if (R_FABS(cb) < R_C(1e3) * ACAL_EPS) return -1;
  acal_real E[9] = {1, 0, -sb,
                    0, ca, sa * cb,
                    0, -sa, ca * cb};
  acal_real d = acal_mat3_det(E); /* = cb */
  acal_mat3_adjugate(E, Einv);
  for (int k = 0; k < 9; k++) Einv[k] /= d;
  return 0;
}

void acal_pose_invert(const acal_real R[9], const acal_real t[3], acal_real Ri[9], acal_real ti[3]) {
  for (int k = 0; k < 9; k++) Ri[k] = R[3 * (k % 3) + k / 3];
  acal_mat3_vec(Ri, t, ti);
  for (int k = 0; k < 3; k++) ti[k] = -ti[k];
}

void acal_mat3_copy(const acal_real A[9], acal_real C[9]) { memcpy(C, A, 9 * sizeof A[0]); }

void acal_pose_copy(const acal_real R[9], const acal_real t[3], acal_real Rc[9], acal_real tc[3]) {
  memcpy(Rc, R, 9 * sizeof R[0]);
  memcpy(tc, t, 3 * sizeof t[0]);
}

void acal_motion_from_poses(const acal_real R0[9], const acal_real t0[3],
                            const acal_real Rj[9], const acal_real tj[3],
                            acal_real Rg[9], acal_real tg[3]) {
  /* inv(Tj) T0 = (Rj^T R0, Rj^T (t0 - tj)) */
  acal_real d[3];
  acal_vec3_sub(t0, tj, d);
  acal_mat3_tmul(Rj, R0, Rg);
  acal_mat3_tvec(Rj, d, tg);
}
