/* SPDX-License-Identifier: Apache-2.0 */
/* The modified Tsai method (Sec. IV-B), for comparisons only. */
#include "tsai.h"
#include "common.h"
#include <math.h>
#include <string.h>

enum { MAXV = ACAL_MAX_STATIONS };

typedef struct { int n; double w[MAXV][3], u[MAXV], v[MAXV]; } vpoints;

/* residuals of the virtual-point camera: q = (u0 v0 fx fy k1 wx wy wz Tx Ty Tz), R = exp(w) R0 */
static void residuals(const vpoints *vp, const double q[11], const acal_real R0[9], double *res) {
  acal_camera c = {(acal_real)q[0], (acal_real)q[1], (acal_real)q[2], (acal_real)q[3], (acal_real)q[4], 0, 0, 0, 0, ACAL_LENS_PAPER, ACAL_RESIDUAL_COMPENSATED};
  acal_real w[3] = {(acal_real)q[5], (acal_real)q[6], (acal_real)q[7]}, E[9], R[9];
  acal_rot_from_axis_angle(w, E);
  acal_mat3_mul(E, R0, R);
  for (int j = 0; j < vp->n; j++) {
    acal_real x[3] = {(acal_real)vp->w[j][0], (acal_real)vp->w[j][1], (acal_real)vp->w[j][2]}, y[3];
    acal_mat3_vec(R, x, y);
    double Y0 = y[0] + q[8], Y1 = y[1] + q[9], Y2 = y[2] + q[10];
    acal_real ub, vb;
    acal_compensate(&c, (acal_real)vp->u[j], (acal_real)vp->v[j], &ub, &vb, 0);
    res[2 * j] = ub - q[2] * Y0 / Y2;
    res[2 * j + 1] = vb - q[3] * Y1 / Y2;
  }
}

int tsai_calibrate(const acal_problem *p, int point, acal_result *out) {
  static vpoints vp;
  vp.n = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    if (o->point != point || vp.n >= MAXV) continue;
    const acal_station *s = &p->stations[o->station];
    if (acal_rot_angle(s->R_g0j) > 0.05 * ACAL_DEG2RAD) continue; /* pure translations only */
    for (int c = 0; c < 3; c++) vp.w[vp.n][c] = s->t_g0j[c];
    vp.u[vp.n] = o->u; vp.v[vp.n] = o->v;
    vp.n++;
  }
  if (vp.n < 8) return -1;
  double u0 = (p->width - 1) / 2.0, v0 = (p->height - 1) / 2.0;
  /* 1. radial alignment constraint: y_d (a.w + a4) - x_d (b.w) = x_d, with
   * a = s r1 / Ty, a4 = s Tx / Ty, b = r2 / Ty, s = fx / fy */
  double N[49] = {0}, g[7] = {0};
  for (int j = 0; j < vp.n; j++) {
    double xd = vp.u[j] - u0, yd = vp.v[j] - v0, *w = vp.w[j];
    double row[7] = {yd * w[0], yd * w[1], yd * w[2], yd, -xd * w[0], -xd * w[1], -xd * w[2]};
    for (int a = 0; a < 7; a++) {
      for (int b = 0; b < 7; b++) N[7 * a + b] += row[a] * row[b];
      g[a] += row[a] * xd;
    }
  }
  if (tool_solve(7, N, g)) return -1;
  double nb = sqrt(g[4] * g[4] + g[5] * g[5] + g[6] * g[6]);
  if (!(nb > 0)) return -1;
  double Ty = 1 / nb, na = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), s = na * Ty;
  double r1[3], r2[3], r3[3], Tx;
  for (int sign = 0; sign < 2; sign++) {
    for (int k = 0; k < 3; k++) { r1[k] = g[k] * Ty / s; r2[k] = g[4 + k] * Ty; }
    Tx = g[3] * Ty / s;
    /* Tsai's sign test: the point farthest from the centre must image on its side */
    int far = 0;
    double best = -1;
    for (int j = 0; j < vp.n; j++) {
      double d = fabs(vp.u[j] - u0) + fabs(vp.v[j] - v0);
      if (d > best) { best = d; far = j; }
    }
    double xc = r1[0] * vp.w[far][0] + r1[1] * vp.w[far][1] + r1[2] * vp.w[far][2] + Tx;
    double yc = r2[0] * vp.w[far][0] + r2[1] * vp.w[far][1] + r2[2] * vp.w[far][2] + Ty;
    if ((xc >= 0) == (vp.u[far] - u0 >= 0) && (yc >= 0) == (vp.v[far] - v0 >= 0)) break;
    Ty = -Ty;
  }
  r3[0] = r1[1] * r2[2] - r1[2] * r2[1];
  r3[1] = r1[2] * r2[0] - r1[0] * r2[2];
  r3[2] = r1[0] * r2[1] - r1[1] * r2[0];
  acal_real R0[9] = {(acal_real)r1[0], (acal_real)r1[1], (acal_real)r1[2], (acal_real)r2[0], (acal_real)r2[1],
                     (acal_real)r2[2], (acal_real)r3[0], (acal_real)r3[1], (acal_real)r3[2]};
  if (acal_rot_orthonormalize(R0)) return -1;
  /* 2. fx and Tz, linear: x_d (r3.w + Tz) = fx (r1.w + Tx) */
  double M[4] = {0}, h[2] = {0};
  for (int j = 0; j < vp.n; j++) {
    double *w = vp.w[j], xd = vp.u[j] - u0;
    double a = R0[0] * w[0] + R0[1] * w[1] + R0[2] * w[2] + Tx, c = R0[6] * w[0] + R0[7] * w[1] + R0[8] * w[2];
    double row[2] = {a, -xd}; /* fx a - xd Tz = xd c */
    for (int i = 0; i < 2; i++) { for (int k = 0; k < 2; k++) M[2 * i + k] += row[i] * row[k]; h[i] += row[i] * xd * c; }
  }
  if (tool_solve(2, M, h) || !(h[0] > 0)) return -1;
  /* 3. joint refinement of u0, v0, fx, fy, k1 and the pose (Gauss-Newton, numeric Jacobian) */
  double q[11] = {u0, v0, h[0], h[0] / s, 0, 0, 0, 0, Tx, Ty, h[1]};
  static double r0[2 * MAXV], r1v[2 * MAXV], J[2 * MAXV][11];
  for (int it = 0; it < 30; it++) {
    residuals(&vp, q, R0, r0);
    double cost = 0;
    for (int k = 0; k < 2 * vp.n; k++) cost += r0[k] * r0[k];
    for (int a = 0; a < 11; a++) {
      double hstep = (a == 4) ? 1e-12 : (a >= 5 && a <= 7) ? 1e-7 : 1e-5 * (fabs(q[a]) + 1);
      double qa = q[a];
      q[a] = qa + hstep;
      residuals(&vp, q, R0, r1v);
      q[a] = qa;
      for (int k = 0; k < 2 * vp.n; k++) J[k][a] = (r1v[k] - r0[k]) / hstep;
    }
    double A[121] = {0}, b[11] = {0}, sc[11];
    for (int a = 0; a < 11; a++)
      for (int k = 0; k < 2 * vp.n; k++) { A[11 * a + a] += J[k][a] * J[k][a]; }
    for (int a = 0; a < 11; a++) sc[a] = A[11 * a + a] > 0 ? 1 / sqrt(A[11 * a + a]) : 1;
    for (int a = 0; a < 11; a++) {
      for (int c = 0; c < 11; c++) {
        double sum = 0;
        for (int k = 0; k < 2 * vp.n; k++) sum += J[k][a] * J[k][c];
        A[11 * a + c] = sum * sc[a] * sc[c] * (a == c ? 1 + 1e-9 : 1);
      }
      double sum = 0;
      for (int k = 0; k < 2 * vp.n; k++) sum -= J[k][a] * r0[k];
      b[a] = sum * sc[a];
    }
    if (tool_solve(11, A, b)) return -1;
    double q2[11];
    for (int a = 0; a < 11; a++) q2[a] = q[a] + b[a] * sc[a];
    residuals(&vp, q2, R0, r1v);
    double c2 = 0;
    for (int k = 0; k < 2 * vp.n; k++) c2 += r1v[k] * r1v[k];
    if (!(c2 < cost)) break;
    memcpy(q, q2, sizeof q);
    if (cost - c2 < 1e-12 * cost) break;
  }
  acal_real w[3] = {(acal_real)q[5], (acal_real)q[6], (acal_real)q[7]}, E[9], R[9];
  acal_rot_from_axis_angle(w, E);
  acal_mat3_mul(E, R0, R); /* R = R_cg^T */
  memset(out, 0, sizeof *out);
  out->model = ACAL_MODEL_RADIAL;
  out->camera.u0 = (acal_real)q[0]; out->camera.v0 = (acal_real)q[1];
  out->camera.fx = (acal_real)q[2]; out->camera.fy = (acal_real)q[3]; out->camera.k1 = (acal_real)q[4];
  for (int a = 0; a < 3; a++) for (int b = 0; b < 3; b++) out->R_cg[3 * a + b] = R[3 * b + a];
  out->num_points = p->num_points;
  out->X[point][0] = (acal_real)q[8]; out->X[point][1] = (acal_real)q[9]; out->X[point][2] = (acal_real)q[10];
  /* 4. t_cg from the rotations: linear in t_cg, as in the closed-form start */
  double Nt[9] = {0}, bt[3] = {0};
  acal_real zero[3] = {0, 0, 0};
  int rows = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    const acal_station *st = &p->stations[o->station];
    if (o->point != point || acal_rot_angle(st->R_g0j) <= 0.05 * ACAL_DEG2RAD) continue;
    acal_station_frame f;
    acal_station_frame_make(out->R_cg, zero, st->R_g0j, st->t_g0j, &f);
    acal_real a[3];
    acal_mat3_vec(f.W, out->X[point], a);
    for (int c = 0; c < 3; c++) a[c] += f.b[c];
    acal_real ub, vb;
    acal_compensate(&out->camera, o->u, o->v, &ub, &vb, 0);
    double xn[2] = {ub / out->camera.fx, vb / out->camera.fy};
    for (int r = 0; r < 2; r++) {
      double row[3], rhs = a[r] - xn[r] * a[2];
      for (int c = 0; c < 3; c++) row[c] = xn[r] * f.C[6 + c] - f.C[3 * r + c];
      for (int c = 0; c < 3; c++) { for (int d = 0; d < 3; d++) Nt[3 * c + d] += row[c] * row[d]; bt[c] += row[c] * rhs; }
      rows++;
    }
  }
  if (rows < 3 || tool_solve(3, Nt, bt)) return -1;
  for (int c = 0; c < 3; c++) out->t_cg[c] = (acal_real)bt[c];
  acal_rot_to_rpy(out->R_cg, out->rpy);
  return 0;
}

int tool_triangulate(const acal_result *r, int n, const acal_real (*Rg)[9], const acal_real (*tg)[3],
                     const acal_real *u, const acal_real *v, acal_real X[3]) {
  double A[9] = {0}, b[3] = {0};
  for (int k = 0; k < n; k++) {
    acal_station_frame f;
    acal_station_frame_make(r->R_cg, r->t_cg, Rg[k], tg[k], &f);
    acal_real ub, vb;
    acal_compensate(&r->camera, u[k], v[k], &ub, &vb, 0);
    double xn[2] = {ub / r->camera.fx, vb / r->camera.fy};
    for (int q = 0; q < 2; q++) {
      double row[3], rhs = f.b[q] - xn[q] * f.b[2];
      for (int c = 0; c < 3; c++) row[c] = xn[q] * f.W[6 + c] - f.W[3 * q + c];
      for (int c = 0; c < 3; c++) { for (int d = 0; d < 3; d++) A[3 * c + d] += row[c] * row[d]; b[c] += row[c] * rhs; }
    }
  }
  if (tool_solve(3, A, b)) return -1;
  for (int c = 0; c < 3; c++) X[c] = (acal_real)b[c];
  return 0;
}
