/* SPDX-License-Identifier: Apache-2.0 */
/* Private dense kernels for the small blocks (n <= ACAL_NUM_GLOBAL). */
#ifndef ACAL_LINALG_H
#define ACAL_LINALG_H
#include "acal/camera.h"

/* Symmetric eigen-decomposition by cyclic Jacobi: A (n x n, row-major) is
 * destroyed; eigenvalues ascending in w, eigenvectors as columns of V. */
void acal_sym_eig(int n, acal_real *A, acal_real *w, acal_real *V);

/* Solve A x = b for symmetric positive definite A (n x n) with Jacobi
 * scaling; A is overwritten by its scaled Cholesky factor.  Returns 0 or -1
 * (not positive definite). */
int acal_spd_solve(int n, acal_real *A, acal_real *b, acal_real *x);

/* Inverse of a symmetric positive definite A into Ainv (may alias A).
 * Returns 0 or -1. */
int acal_spd_inverse(int n, const acal_real *A, acal_real *Ainv, acal_real *work);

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

/* adj(M), M^-1 det(M): one place for the cofactors that the 3x3 inverses and
 * the polar iteration use. */
void acal_mat3_adjugate(const acal_real M[9], acal_real adj[9]);

/* Inverse of a symmetric 3x3 matrix; -1 if (relatively) singular. */
int acal_sym3_inverse(const acal_real A[9], acal_real Ainv[9]);

#endif
