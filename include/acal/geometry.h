/* SPDX-License-Identifier: Apache-2.0 */
/* Rotations and rigid transforms (docs/conventions.md).
 *
 * Matrices are acal_real[9], row-major; vectors acal_real[3]; angles in radians.
 * A rigid transform (R, t) maps p to R p + t.
 */
#ifndef ACAL_GEOMETRY_H
#define ACAL_GEOMETRY_H

#include "acal/config.h"

void acal_mat3_identity(acal_real R[9]);
/* The products name where the transpose goes: mul A B, tmul A^T B, mul_bt A B^T. */
void acal_mat3_mul(const acal_real A[9], const acal_real B[9], acal_real C[9]);  /* C = A B */
void acal_mat3_tmul(const acal_real A[9], const acal_real B[9], acal_real C[9]); /* C = A^T B */
void acal_mat3_mul_bt(const acal_real A[9], const acal_real B[9], acal_real C[9]); /* C = A B^T */
void acal_mat3_vec(const acal_real A[9], const acal_real x[3], acal_real y[3]);  /* y = A x */
void acal_mat3_tvec(const acal_real A[9], const acal_real x[3], acal_real y[3]); /* y = A^T x */
void acal_vec3_cross(const acal_real a[3], const acal_real b[3], acal_real c[3]);
acal_real acal_vec3_dot(const acal_real a[3], const acal_real b[3]);
acal_real acal_vec3_norm(const acal_real a[3]);
acal_real acal_mat3_det(const acal_real A[9]);
/* Deprecated: the old name of acal_mat3_mul_bt, one letter from acal_mat3_mul. */
#define acal_mat3_mult acal_mat3_mul_bt

/* 3-vectors: c = a + b, c = a - b, c = a / s, c = a + s b, y = A x + b
 * (outputs may alias inputs); one call instead of a loop that the compiler
 * unrolls at every use. */
void acal_vec3_add(const acal_real a[3], const acal_real b[3], acal_real c[3]);
void acal_vec3_axpy(const acal_real a[3], acal_real s, const acal_real b[3], acal_real c[3]);
void acal_vec3_sub(const acal_real a[3], const acal_real b[3], acal_real c[3]);
void acal_vec3_div(const acal_real a[3], acal_real s, acal_real c[3]);
void acal_mat3_vec_add(const acal_real A[9], const acal_real x[3], const acal_real b[3], acal_real y[3]);

/* C = A, (Rc, tc) = (R, t): a matrix or a pose copied by one call, not by
 * inlined copies. */
void acal_mat3_copy(const acal_real A[9], acal_real C[9]);
void acal_pose_copy(const acal_real R[9], const acal_real t[3], acal_real Rc[9], acal_real tc[3]);

/* R = Rz(gamma) Ry(beta) Rx(alpha), rpy = (alpha, beta, gamma). */
void acal_rot_from_rpy(const acal_real rpy[3], acal_real R[9]);
/* Inverse of acal_rot_from_rpy, beta in [-pi/2, pi/2]. */
void acal_rot_to_rpy(const acal_real R[9], acal_real rpy[3]);
/* Unit Hamilton quaternion q = (w, x, y, z). */
void acal_rot_from_quat(const acal_real q[4], acal_real R[9]);
void acal_rot_to_quat(const acal_real R[9], acal_real q[4]); /* w >= 0 */
/* Rodrigues: R = exp([w]x), |w| = angle. */
void acal_rot_from_axis_angle(const acal_real w[3], acal_real R[9]);
void acal_rot_to_axis_angle(const acal_real R[9], acal_real w[3]);
/* Rotation angle of R in [0, pi]. */
acal_real acal_rot_angle(const acal_real R[9]);
/* Nearest rotation to a nearly orthonormal M (polar iteration), in place.
 * Returns 0, or -1 if M is a reflection or singular. */
int acal_rot_orthonormalize(acal_real M[9]);

/* d(rpy) = E^-1 w for a body-frame increment R exp([w]x): returns E^-1 (3x3),
 * or -1 at gimbal lock (|cos beta| tiny). */
int acal_rpy_from_body_rate(const acal_real rpy[3], acal_real Einv[9]);

/* inv(R, t) = (R^T, -R^T t): the eye-to-hand dual poses (acal_mount). Ri, ti
 * must not alias R, t. */
void acal_pose_invert(const acal_real R[9], const acal_real t[3], acal_real Ri[9], acal_real ti[3]);

/* The paper's robot motion H_g0j = inv(T_bg_j) T_bg_0 (docs/conventions.md). */
void acal_motion_from_poses(const acal_real R0[9], const acal_real t0[3],
                            const acal_real Rj[9], const acal_real tj[3],
                            acal_real Rg[9], acal_real tg[3]);

#endif
