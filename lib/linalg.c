/* SPDX-License-Identifier: Apache-2.0 */
/* Small dense kernels: Jacobi eigen-solver, scaled Cholesky, 3x3 inverse. */
#include "linalg.h"
#include "acal_math.h"

/* The plane rotation (x, y) <- (c x - s y, s x + c y) of n pairs stride apart. */
static void rotate(acal_real *x, acal_real *y, int stride, int n, acal_real c, acal_real s) {
  for (int k = 0; k < n * stride; k += stride) {
    acal_real a = x[k], b = y[k];
    x[k] = c * a - s * b;
    y[k] = s * a + c * b;
  }
}

void acal_sym_eig(int n, acal_real *A, acal_real *w, acal_real *V) {
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) V[i * n + j] = (i == j) ? R_C(1) : R_C(0);
  for (int sweep = 0; sweep < 60; sweep++) {
    acal_real off = 0, diag = 0;
    for (int i = 0; i < n; i++) {
      diag += A[i * n + i] * A[i * n + i];
      for (int j = i + 1; j < n; j++) off += A[i * n + j] * A[i * n + j];
    }
    if (off <= ACAL_EPS * ACAL_EPS * diag || off == 0) break;
    for (int p = 0; p < n; p++)
      for (int q = p + 1; q < n; q++) {
        acal_real apq = A[p * n + q];
        if (apq == 0) continue;
        acal_real theta = (A[q * n + q] - A[p * n + p]) / (2 * apq);
        acal_real t = (theta >= 0 ? 1 : -1) / (R_FABS(theta) + R_SQRT(theta * theta + 1));
        acal_real c = 1 / R_SQRT(t * t + 1), s = t * c;
        rotate(A + p, A + q, n, n, c, s);     /* columns p, q */
        rotate(A + p * n, A + q * n, 1, n, c, s); /* rows p, q */
        rotate(V + p, V + q, n, n, c, s);
      }
  }
  for (int i = 0; i < n; i++) w[i] = A[i * n + i];
  /* sort ascending (selection sort, n is tiny) */
  for (int i = 0; i < n; i++) {
    int m = i;
    for (int j = i + 1; j < n; j++) if (w[j] < w[m]) m = j;
    if (m != i) {
      acal_real t = w[i]; w[i] = w[m]; w[m] = t;
      for (int k = 0; k < n; k++) { t = V[k * n + i]; V[k * n + i] = V[k * n + m]; V[k * n + m] = t; }
    }
  }
}

/* In-place Cholesky A = L L^T of an already scaled matrix (lower part). */
static int cholesky(int n, acal_real *A) {
  for (int j = 0; j < n; j++) {
    acal_real d = A[j * n + j];
    for (int k = 0; k < j; k++) d -= A[j * n + k] * A[j * n + k];
    if (!(d > R_C(100) * ACAL_EPS)) return -1; /* relative to the unit diagonal */
    d = R_SQRT(d);
    A[j * n + j] = d;
    for (int i = j + 1; i < n; i++) {
      acal_real s = A[i * n + j];
      for (int k = 0; k < j; k++) s -= A[i * n + k] * A[j * n + k];
      A[i * n + j] = s / d;
    }
  }
  return 0;
}

static int scale_and_factor(int n, acal_real *A, acal_real *sc) {
  for (int i = 0; i < n; i++) {
    if (!(A[i * n + i] > 0) || !acal_isfinite(A[i * n + i])) return -1;
    sc[i] = 1 / R_SQRT(A[i * n + i]);
  }
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) A[i * n + j] *= sc[i] * sc[j];
  return cholesky(n, A);
}

static void chol_solve(int n, const acal_real *L, acal_real *y) {
  for (int i = 0; i < n; i++) {
    acal_real s = y[i];
    for (int k = 0; k < i; k++) s -= L[i * n + k] * y[k];
    y[i] = s / L[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    acal_real s = y[i];
    for (int k = i + 1; k < n; k++) s -= L[k * n + i] * y[k];
    y[i] = s / L[i * n + i];
  }
}

int acal_spd_solve(int n, acal_real *A, acal_real *b, acal_real *x) {
  acal_real sc[ACAL_NUM_GLOBAL > 9 ? ACAL_NUM_GLOBAL : 9];
  if (n > (int)(sizeof sc / sizeof sc[0])) return -1;
  if (scale_and_factor(n, A, sc)) return -1;
  for (int i = 0; i < n; i++) x[i] = b[i] * sc[i];
  chol_solve(n, A, x);
  for (int i = 0; i < n; i++) x[i] *= sc[i];
  return 0;
}

int acal_spd_inverse(int n, const acal_real *A, acal_real *Ainv, acal_real *work) {
  acal_real sc[ACAL_NUM_GLOBAL > 9 ? ACAL_NUM_GLOBAL : 9];
  if (n > (int)(sizeof sc / sizeof sc[0])) return -1;
  for (int k = 0; k < n * n; k++) work[k] = A[k];
  if (scale_and_factor(n, work, sc)) return -1;
  for (int c = 0; c < n; c++) {
    acal_real col[ACAL_NUM_GLOBAL > 9 ? ACAL_NUM_GLOBAL : 9];
    for (int i = 0; i < n; i++) col[i] = (i == c) ? R_C(1) : R_C(0);
    chol_solve(n, work, col);
    for (int i = 0; i < n; i++) Ainv[i * n + c] = col[i] * sc[i] * sc[c];
  }
  return 0;
}

void acal_mat3_adjugate(const acal_real M[9], acal_real adj[9]) {
  adj[0] = M[4] * M[8] - M[5] * M[7]; adj[1] = M[2] * M[7] - M[1] * M[8]; adj[2] = M[1] * M[5] - M[2] * M[4];
  adj[3] = M[5] * M[6] - M[3] * M[8]; adj[4] = M[0] * M[8] - M[2] * M[6]; adj[5] = M[2] * M[3] - M[0] * M[5];
  adj[6] = M[3] * M[7] - M[4] * M[6]; adj[7] = M[1] * M[6] - M[0] * M[7]; adj[8] = M[0] * M[4] - M[1] * M[3];
}

int acal_sym3_inverse(const acal_real A[9], acal_real Ainv[9]) {
  /* Scale to unit diagonal so the singularity test is relative. */
  acal_real s[3];
  for (int i = 0; i < 3; i++) {
    if (!(A[4 * i] > 0) || !acal_isfinite(A[4 * i])) return -1;
    s[i] = 1 / R_SQRT(A[4 * i]);
  }
  acal_real M[9];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) M[3 * i + j] = A[3 * i + j] * s[i] * s[j];
  acal_real I[9];
  acal_mat3_adjugate(M, I);
  acal_real det = M[0] * I[0] + M[1] * I[3] + M[2] * I[6];
  if (!(det > R_C(1e3) * ACAL_EPS)) return -1;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) Ainv[3 * i + j] = I[3 * i + j] / det * s[i] * s[j];
  return 0;
}
