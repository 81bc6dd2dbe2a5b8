/* SPDX-License-Identifier: Apache-2.0 */
/* Camera model: eqs. (7)-(10) of the paper, corrected as in the design notes. */
#include "acal/camera.h"
#include "acal/can.h" /* the CAN result's frame counts of each lens */
#include "acal/geometry.h"
#include "acal_math.h"
#include <string.h>

void acal_opencv_distort(const acal_camera *c, acal_real xn, acal_real yn,
                         acal_real *xd, acal_real *yd, acal_real D[4]) {
  acal_real r2 = xn * xn + yn * yn;
  acal_real a = 1 + r2 * (c->k1 + r2 * (c->k2 + r2 * c->k3));
  *xd = xn * a + 2 * c->p1 * xn * yn + c->p2 * (r2 + 2 * xn * xn);
  *yd = yn * a + c->p1 * (r2 + 2 * yn * yn) + 2 * c->p2 * xn * yn;
  if (!D) return;
  acal_real da = 2 * (c->k1 + r2 * (2 * c->k2 + 3 * r2 * c->k3)); /* d a / d xn = da xn */
  D[0] = a + da * xn * xn + 2 * c->p1 * yn + 6 * c->p2 * xn;
  D[1] = da * xn * yn + 2 * c->p1 * xn + 2 * c->p2 * yn;
  D[2] = da * xn * yn + 2 * c->p1 * xn + 2 * c->p2 * yn;
  D[3] = a + da * yn * yn + 6 * c->p1 * yn + 2 * c->p2 * xn;
}

void acal_camera_consts_make(const acal_camera *c, acal_camera_consts *q) {
  q->k = c->fy / c->fx;
  q->k2 = q->k * q->k;
  q->ik2 = 1 / q->k2;
  q->ik3 = q->ik2 / q->k;
  q->kfx = -c->fy / (c->fx * c->fx);
  q->kfy = 1 / c->fx;
}

/* eqs. (9)-(10), with the divisions done once per camera in q; J's rows are
 * d ubar and d vbar, columns ACAL_P_* */
static void compensate(const acal_camera *c, const acal_camera_consts *q, acal_real u, acal_real v,
                       acal_real *ubar, acal_real *vbar, acal_real J[2 * ACAL_NUM_CAMERA]) {
  acal_real x = u - c->u0, y = v - c->v0;
  acal_real k = q->k, k2 = q->k2;
  acal_real r2 = k2 * x * x + y * y;
  acal_real rad = 1 + c->k1 * r2;
  *ubar = x * rad + c->p1 * (3 * x * x + y * y * q->ik2) + 2 * c->p2 * x * y;
  *vbar = y * rad + 2 * c->p1 * x * y + c->p2 * (k2 * x * x + 3 * y * y);
  if (!J) return;
  /* partials in x, y and k, then the chain rule to u0, v0, fx, fy */
  acal_real ux = rad + 2 * c->k1 * k2 * x * x + 6 * c->p1 * x + 2 * c->p2 * y;
  acal_real uy = 2 * c->k1 * x * y + 2 * c->p1 * y * q->ik2 + 2 * c->p2 * x;
  acal_real vx = 2 * c->k1 * k2 * x * y + 2 * c->p1 * y + 2 * c->p2 * k2 * x;
  acal_real vy = rad + 2 * c->k1 * y * y + 2 * c->p1 * x + 6 * c->p2 * y;
  acal_real uk = 2 * c->k1 * k * x * x * x - 2 * c->p1 * y * y * q->ik3;
  acal_real vk = 2 * c->k1 * k * x * x * y + 2 * c->p2 * k * x * x;
  acal_real *Jv = J + ACAL_NUM_CAMERA;
  J[ACAL_P_U0] = -ux; J[ACAL_P_V0] = -uy; J[ACAL_P_FX] = uk * q->kfx; J[ACAL_P_FY] = uk * q->kfy;
  J[ACAL_P_K1] = x * r2; J[ACAL_P_P1] = 3 * x * x + y * y * q->ik2; J[ACAL_P_P2] = 2 * x * y;
  J[ACAL_P_K2] = J[ACAL_P_K3] = Jv[ACAL_P_K2] = Jv[ACAL_P_K3] = 0;
  Jv[ACAL_P_U0] = -vx; Jv[ACAL_P_V0] = -vy; Jv[ACAL_P_FX] = vk * q->kfx; Jv[ACAL_P_FY] = vk * q->kfy;
  Jv[ACAL_P_K1] = y * r2; Jv[ACAL_P_P1] = 2 * x * y; Jv[ACAL_P_P2] = k2 * x * x + 3 * y * y;
}

void acal_compensate(const acal_camera *c, acal_real u, acal_real v,
                     acal_real *ubar, acal_real *vbar, acal_real J[2 * ACAL_NUM_CAMERA]) {
  acal_camera_consts q;
  acal_camera_consts_make(c, &q);
  compensate(c, &q, u, v, ubar, vbar, J);
}

/* Newton on (u, v) from (uu, vv); the Jacobian in (u, v) is the x, y block of (9)-(10).
 * Only a root where that Jacobian is like the identity at the image centre
 * (det > 0 and trace > 0: no eigenvalue crossed zero) is a pixel: beyond the
 * fold of a barrel k1 the compensation turns back and has roots that no lens
 * images. */
static int distort_from(const acal_camera *c, const acal_camera_consts *q, acal_real ubar, acal_real vbar,
                        acal_real uu, acal_real vv, acal_real *u, acal_real *v) {
  acal_real tol = R_C(1e3) * ACAL_EPS * (1 + R_FABS(ubar) + R_FABS(vbar));
  for (int it = 0; it < 50; it++) {
    acal_real cu, cv, J[2 * ACAL_NUM_CAMERA];
    compensate(c, q, uu, vv, &cu, &cv, J);
    acal_real fu = cu - ubar, fv = cv - vbar;
    /* d/du = -d/du0 */
    acal_real a = -J[ACAL_P_U0], b = -J[ACAL_P_V0], cc = -J[ACAL_NUM_CAMERA + ACAL_P_U0], d = -J[ACAL_NUM_CAMERA + ACAL_P_V0];
    acal_real det = a * d - b * cc;
    if (!(R_FABS(det) > ACAL_EPS)) return -1;
    acal_real du = (d * fu - b * fv) / det, dv = (a * fv - cc * fu) / det;
    uu -= du; vv -= dv;
    if (!acal_isfinite(uu) || !acal_isfinite(vv)) return -1;
    if (R_FABS(du) + R_FABS(dv) <= tol) {
      if (!(det > 0) || !(a + d > 0)) return -1;
      *u = uu; *v = vv;
      return 0;
    }
  }
  return -1;
}

int acal_distort(const acal_camera *c, acal_real ubar, acal_real vbar,
                 acal_real *u, acal_real *v) {
  acal_camera_consts q;
  acal_camera_consts_make(c, &q);
  return distort_from(c, &q, ubar, vbar, c->u0 + ubar, c->v0 + vbar, u, v);
}

/* eq. (7), corrected: t_c0j = R_cg^T (R_g0j - I) t_cg + R_cg^T t_g0j */
void acal_station_frame_at(const acal_real Rcg[9], const acal_real tcg[3], const acal_real R_bg0[9],
                           const acal_real t_bg0[3], const acal_real R_bg[9], const acal_real t_bg[3],
                           acal_station_frame *f) {
  acal_real Rg[9], tg[3];
  acal_motion_from_poses(R_bg0, t_bg0, R_bg, t_bg, Rg, tg);
  acal_station_frame_make(Rcg, tcg, Rg, tg, f);
}

void acal_station_frame_make(const acal_real Rcg[9], const acal_real tcg[3],
                             const acal_real Rg[9], const acal_real tg[3],
                             acal_station_frame *f) {
  acal_real T[9], RgI[9], s[3];
  acal_mat3_mul(Rg, Rcg, T);
  acal_mat3_tmul(Rcg, T, f->W);
  for (int k = 0; k < 9; k++) RgI[k] = Rg[k] - ((k % 4 == 0) ? R_C(1) : R_C(0));
  acal_mat3_tmul(Rcg, RgI, f->C);
  acal_mat3_vec_add(RgI, tcg, tg, s);
  acal_mat3_tvec(Rcg, s, f->b);
}

/* The lens families (acal/camera.h), beside their pixel functions: a new
 * family is an entry here and its functions (its names in lens.c). */
static int opencv_pixel(const acal_camera *cam, acal_real ubar, acal_real vbar, acal_real *u, acal_real *v) {
  acal_real xd, yd;
  acal_opencv_distort(cam, ubar / cam->fx, vbar / cam->fy, &xd, &yd, 0);
  *u = cam->fx * xd + cam->u0;
  *v = cam->fy * yd + cam->v0;
  return 0;
}

const acal_lens_info acal_lenses[ACAL_LENS_LAST + 1] = {
  /* name, models (identification order), CAN codes 1-3, pixel, unit of the coefficients, CAN result frames */
  [ACAL_LENS_PAPER] = {"paper", 3, {ACAL_MODEL_NONE, ACAL_MODEL_RADIAL, ACAL_MODEL_FULL},
                       {ACAL_MODEL_NONE, ACAL_MODEL_RADIAL, ACAL_MODEL_FULL}, acal_distort, 0, ACAL_CAN_RESULT_FRAMES},
  [ACAL_LENS_OPENCV] = {"opencv", 5, {ACAL_MODEL_NONE, ACAL_MODEL_CV_K1, ACAL_MODEL_CV_K2, ACAL_MODEL_CV_P, ACAL_MODEL_CV_K3},
                        {ACAL_MODEL_NONE, ACAL_MODEL_CV_K2, ACAL_MODEL_CV_K3}, opencv_pixel, "1", ACAL_CAN_RESULT_FRAMES_OPENCV},
};

int acal_lens_pixel(const acal_camera *cam, acal_real ubar, acal_real vbar, acal_real *u, acal_real *v) {
  return acal_lenses[(unsigned)cam->lens <= ACAL_LENS_LAST ? cam->lens : ACAL_LENS_PAPER].pixel(cam, ubar, vbar, u, v);
}

int acal_project(const acal_camera *cam, const acal_station_frame *f,
                 const acal_real X[3], acal_real *ubar, acal_real *vbar) {
  acal_real Y[3];
  acal_mat3_vec_add(f->W, X, f->b, Y);
  if (!(Y[2] > 0)) return -1;
  *ubar = cam->fx * Y[0] / Y[2];
  *vbar = cam->fy * Y[1] / Y[2];
  return 0;
}

int acal_project_pixel(const acal_camera *cam, const acal_station_frame *f,
                       const acal_real X[3], acal_real *u, acal_real *v) {
  acal_real ub, vb;
  if (acal_project(cam, f, X, &ub, &vb)) return -1;
  return acal_lens_pixel(cam, ub, vb, u, v);
}

/* M = A M for the 2 x n row-major M */
static void premul2(const acal_real A[4], acal_real *M, int n) {
  for (int c = 0; c < n; c++) {
    acal_real m0 = M[c], m1 = M[n + c];
    M[c] = A[0] * m0 + A[1] * m1;
    M[n + c] = A[2] * m0 + A[3] * m1;
  }
}

int acal_residual(const acal_camera *cam, const acal_station_frame *f,
                  const acal_real X[3], acal_real u, acal_real v, acal_real r[2],
                  acal_real Jg[2 * ACAL_NUM_GLOBAL], acal_real Jx[6]) {
  acal_camera_consts q;
  acal_camera_consts_make(cam, &q);
  return acal_residual_consts(cam, &q, f, X, u, v, r, Jg, Jx);
}

int acal_residual_consts(const acal_camera *cam, const acal_camera_consts *q, const acal_station_frame *f,
                         const acal_real X[3], acal_real u, acal_real v, acal_real r[2],
                         acal_real Jg[2 * ACAL_NUM_GLOBAL], acal_real Jx[6]) {
  acal_real Y[3];
  acal_mat3_vec_add(f->W, X, f->b, Y);
  if (!(Y[2] > 0)) return -1;
  acal_real iz = 1 / Y[2];
  acal_real xn = Y[0] * iz, yn = Y[1] * iz;
  acal_real Jc[2 * ACAL_NUM_CAMERA], P[6], Ai[4] = {1, 0, 0, 1};
  if (cam->lens == ACAL_LENS_OPENCV) {
    acal_real xd, yd, D[4];
    acal_opencv_distort(cam, xn, yn, &xd, &yd, D);
    r[0] = cam->fx * xd + cam->u0 - u;
    r[1] = cam->fy * yd + cam->v0 - v;
    if (!Jg && !Jx) return 0;
    /* d r / d Y = diag(fx, fy) D d(xn, yn)/dY */
    for (int rr = 0; rr < 2; rr++) {
      acal_real fr = rr ? cam->fy : cam->fx, a = fr * D[2 * rr] * iz, b = fr * D[2 * rr + 1] * iz;
      P[3 * rr] = a; P[3 * rr + 1] = b; P[3 * rr + 2] = -(a * xn + b * yn);
    }
    if (Jg) {
      acal_real r2 = xn * xn + yn * yn, r4 = r2 * r2, *Jv = Jc + ACAL_NUM_CAMERA;
      acal_real fx = cam->fx, fy = cam->fy;
      Jc[ACAL_P_U0] = 1; Jc[ACAL_P_V0] = 0; Jc[ACAL_P_FX] = xd; Jc[ACAL_P_FY] = 0;
      Jc[ACAL_P_K1] = fx * xn * r2; Jc[ACAL_P_K2] = fx * xn * r4; Jc[ACAL_P_K3] = fx * xn * r4 * r2;
      Jc[ACAL_P_P1] = fx * 2 * xn * yn; Jc[ACAL_P_P2] = fx * (r2 + 2 * xn * xn);
      Jv[ACAL_P_U0] = 0; Jv[ACAL_P_V0] = 1; Jv[ACAL_P_FX] = 0; Jv[ACAL_P_FY] = yd;
      Jv[ACAL_P_K1] = fy * yn * r2; Jv[ACAL_P_K2] = fy * yn * r4; Jv[ACAL_P_K3] = fy * yn * r4 * r2;
      Jv[ACAL_P_P1] = fy * (r2 + 2 * yn * yn); Jv[ACAL_P_P2] = fy * 2 * xn * yn;
    }
  } else {
    /* The paper's lens.  COMPENSATED: eqs. (8)-(10) at the measured pixel m; its
     * noise enters scaled by D = d compensate / d(u, v), which depends on k1 p1
     * p2 u0 v0 fy/fx, so least squares can shrink the noise through them (a
     * bias of order sigma^2).  IMAGE: the maximum-likelihood residual for pixel
     * noise, m_hat - m with m_hat = distort(project(X)).  Since compensate(m_hat)
     * = project(X), the implicit function theorem gives d m_hat / d theta =
     * -D^-1 d(compensate - project)/d theta at m_hat, where -D is the u0 v0
     * columns A: the compensated Jacobian at m_hat premultiplied by A^-1.
     * Newton starts at m, within the noise of m_hat (without distortion m_hat
     * is the ideal pixel). */
    const int img = cam->residual == ACAL_RESIDUAL_IMAGE;
    acal_real ub, vb, eu = u, ev = v;
    if (img) {
      acal_real pu = cam->fx * xn, pv = cam->fy * yn;
      if (cam->k1 == 0 && cam->p1 == 0 && cam->p2 == 0) { eu = cam->u0 + pu; ev = cam->v0 + pv; }
      else if (distort_from(cam, q, pu, pv, u, v, &eu, &ev) && distort_from(cam, q, pu, pv, cam->u0 + pu, cam->v0 + pv, &eu, &ev))
        return -1;
      r[0] = eu - u;
      r[1] = ev - v;
      if (!Jg && !Jx) return 0;
      compensate(cam, q, eu, ev, &ub, &vb, Jc);
      acal_real a = Jc[ACAL_P_U0], b = Jc[ACAL_P_V0], c = Jc[ACAL_NUM_CAMERA + ACAL_P_U0], d = Jc[ACAL_NUM_CAMERA + ACAL_P_V0];
      acal_real det = a * d - b * c;
      if (!(R_FABS(det) > ACAL_EPS)) return -1;
      Ai[0] = d / det; Ai[1] = -b / det; Ai[2] = -c / det; Ai[3] = a / det;
    } else {
      compensate(cam, q, u, v, &ub, &vb, Jg ? Jc : 0);
      r[0] = ub - cam->fx * xn;
      r[1] = vb - cam->fy * yn;
      if (!Jg && !Jx) return 0;
    }
    /* d r / d Y (projection part enters with a minus sign) */
    P[0] = -cam->fx * iz; P[1] = 0; P[2] = cam->fx * xn * iz;
    P[3] = 0; P[4] = -cam->fy * iz; P[5] = cam->fy * yn * iz;
    if (Jg) { Jc[ACAL_P_FX] -= xn; Jc[ACAL_NUM_CAMERA + ACAL_P_FY] -= yn; }
    if (img) {
      premul2(Ai, P, 3);
      if (Jg) premul2(Ai, Jc, ACAL_NUM_CAMERA);
    }
  }
  acal_real PW[6]; /* d r / d X: the rows of P times dY/dX = W */
  acal_mat3_tvec(f->W, P, PW);
  acal_mat3_tvec(f->W, P + 3, PW + 3);
  if (Jx) memcpy(Jx, PW, sizeof PW);
  if (Jg) {
    const int n = ACAL_NUM_GLOBAL;
    for (int c = 0; c < ACAL_NUM_CAMERA; c++) { Jg[c] = Jc[c]; Jg[n + c] = Jc[ACAL_NUM_CAMERA + c]; }
    /* dY/dw = [Y]x - W [X]x for R_cg exp([w]x) at w = 0, so with the
     * projection row a: a [Y]x - (a W) [X]x = a x Y - PW_row x X */
    for (int rr = 0; rr < 2; rr++) {
      const acal_real *a = P + 3 * rr;
      acal_real u1[3], u2[3];
      acal_vec3_cross(a, Y, u1);
      acal_vec3_cross(PW + 3 * rr, X, u2);
      acal_vec3_sub(u1, u2, Jg + n * rr + ACAL_P_W1);
      acal_mat3_tvec(f->C, a, Jg + n * rr + ACAL_P_T1); /* dY/dt = C */
    }
  }
  return 0;
}
