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

/* adj(M), M^-1 det(M): one place for the cofactors that the 3x3 inverses and
 * the polar iteration use. */
void acal_mat3_adjugate(const acal_real M[9], acal_real adj[9]);

/* Inverse of a symmetric 3x3 matrix; -1 if (relatively) singular. */
int acal_sym3_inverse(const acal_real A[9], acal_real Ainv[9]);

#endif
