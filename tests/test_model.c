/* SPDX-License-Identifier: Apache-2.0 */
/* Geometry and camera model: conventions, round trips, analytic Jacobians
 * against central finite differences. */
#include <stddef.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"

#define PI 3.14159265358979323846

/* The rotation checks below achieve at most 2.2e-16 (double) and 6.0e-8
 * (float): their tolerances are 1e-14 and 1e-6. */
static void test_rpy_convention(void) {
  /* R = Rz(g) Ry(b) Rx(a): rotate ex by Rx then Ry then Rz */
  acal_real rpy[3] = {0, 0, (acal_real)(PI / 2)}, R[9], x[3] = {1, 0, 0}, y[3];
  acal_rot_from_rpy(rpy, R);
  acal_mat3_vec(R, x, y);
  CHECK_NEAR(y[1], 1, TOL(1e-14, 1e-6), "Rz(90) ex = ey");
  acal_real r2[3] = {(acal_real)0.3, (acal_real)-0.7, (acal_real)2.1}, R2[9], back[3];
  acal_rot_from_rpy(r2, R2);
  acal_rot_to_rpy(R2, back);
  for (int k = 0; k < 3; k++) CHECK_NEAR(back[k], r2[k], TOL(1e-14, 1e-6), "rpy round trip");
  /* explicit product */
  acal_real Rx[9] = {1, 0, 0, 0, (acal_real)cos(0.3), (acal_real)-sin(0.3), 0, (acal_real)sin(0.3), (acal_real)cos(0.3)};
  acal_real Ry[9] = {(acal_real)cos(-0.7), 0, (acal_real)sin(-0.7), 0, 1, 0, (acal_real)-sin(-0.7), 0, (acal_real)cos(-0.7)};
  acal_real Rz[9] = {(acal_real)cos(2.1), (acal_real)-sin(2.1), 0, (acal_real)sin(2.1), (acal_real)cos(2.1), 0, 0, 0, 1}, P[9];
  acal_mat3_mul(Ry, Rx, P);
  acal_mat3_mul(Rz, P, P);
  for (int k = 0; k < 9; k++) CHECK_NEAR(P[k], R2[k], TOL(1e-14, 1e-6), "Rz Ry Rx");
}

/* The three products differ only in where the transpose goes. */
static void test_mat3_products(void) {
  const acal_real A[9] = {1, 2, 3, 4, 5, 6, 7, 8, 10}, B[9] = {2, -1, 0, 3, 1, -2, 0, 4, 1};
  acal_real At[9], Bt[9], want[9], C[9];
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) At[3 * c + r] = A[3 * r + c], Bt[3 * c + r] = B[3 * r + c];
  for (int r = 0; r < 3; r++)
    for (int c = 0; c < 3; c++) want[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
  acal_mat3_mul(A, B, C);
  for (int k = 0; k < 9; k++) CHECK(C[k] == want[k], "mul: A B entry %d %g, want %g", k, (double)C[k], (double)want[k]);
  acal_mat3_tmul(At, B, C);
  for (int k = 0; k < 9; k++) CHECK(C[k] == want[k], "tmul: (A^T)^T B entry %d %g, want %g", k, (double)C[k], (double)want[k]);
  acal_mat3_mul_bt(A, Bt, C);
  for (int k = 0; k < 9; k++) CHECK(C[k] == want[k], "mul_bt: A (B^T)^T entry %d %g, want %g", k, (double)C[k], (double)want[k]);
  acal_mat3_mult(A, Bt, C); /* the deprecated name still compiles and means the same */
  for (int k = 0; k < 9; k++) CHECK(C[k] == want[k], "mult: entry %d %g, want %g", k, (double)C[k], (double)want[k]);
  acal_real D[9];
  memcpy(D, A, sizeof D);
  acal_mat3_mul_bt(D, Bt, D); /* the result may alias an operand */
  for (int k = 0; k < 9; k++) CHECK(D[k] == want[k], "aliased mul_bt: entry %d", k);
}

static void test_quaternion_axis_angle(void) {
  acal_real q[4] = {(acal_real)0.5, (acal_real)0.5, (acal_real)-0.5, (acal_real)0.5}, R[9], q2[4], w[3], R2[9];
  acal_rot_from_quat(q, R);
  acal_rot_to_quat(R, q2);
  for (int k = 0; k < 4; k++) CHECK_NEAR(q2[k], q[k], TOL(1e-14, 1e-6), "quat round trip");
  acal_rot_to_axis_angle(R, w);
  CHECK_NEAR(acal_vec3_norm(w), 2 * PI / 3, TOL(1e-14, 1e-6), "angle 120 deg");
  acal_rot_from_axis_angle(w, R2);
  for (int k = 0; k < 9; k++) CHECK_NEAR(R2[k], R[k], TOL(1e-14, 1e-6), "exp(log R)");
  /* near pi */
  acal_real wp[3] = {0, (acal_real)(PI - 1e-4), 0}, Rp[9], wb[3];
  acal_rot_from_axis_angle(wp, Rp);
  acal_rot_to_axis_angle(Rp, wb);
  CHECK_NEAR(fabs((double)wb[1]), PI - 1e-4, TOL(1e-12, 2e-6), "log near pi"); /* achieved 0 double, 4.8e-8 float */
  /* Hamilton: q = (cos t/2, sin t/2 ez) rotates ex towards ey */
  acal_real qz[4] = {(acal_real)cos(PI / 8), 0, 0, (acal_real)sin(PI / 8)}, Rz[9];
  acal_rot_from_quat(qz, Rz);
  CHECK_NEAR(Rz[3], sin(PI / 4), TOL(1e-14, 1e-6), "Hamilton convention");
}

static void test_motion_from_poses(void) {
  /* pure translation d of the flange (base frame): t_g0j = -R_bg0^T d */
  acal_real R0[9], t0[3] = {100, 200, 300}, q[4] = {(acal_real)0.9, (acal_real)0.1, (acal_real)-0.3, (acal_real)0.2};
  acal_real n = (acal_real)sqrt(0.81 + 0.01 + 0.09 + 0.04);
  for (int k = 0; k < 4; k++) q[k] /= n;
  acal_rot_from_quat(q, R0);
  acal_real d[3] = {10, -20, 5}, tj[3] = {t0[0] + d[0], t0[1] + d[1], t0[2] + d[2]}, Rg[9], tg[3], e[3];
  acal_motion_from_poses(R0, t0, R0, tj, Rg, tg);
  acal_mat3_tvec(R0, d, e);
  for (int k = 0; k < 3; k++) CHECK_NEAR(tg[k], -e[k], TOL(1e-12, 2e-5), "t_g0j = -R^T d"); /* |t| ~ 20 mm; achieved 0 in both */
  CHECK_NEAR(acal_rot_angle(Rg), 0, TOL(1e-12, 1e-5), "R_g0j = I");
}

static acal_camera test_camera(void) {
  acal_camera c = {(acal_real)318.2, (acal_real)241.7, 500, 507, (acal_real)1.7e-7, (acal_real)3.1e-6, (acal_real)-2.2e-6, 0, 0, ACAL_LENS_PAPER,
                   ACAL_RESIDUAL_COMPENSATED};
  return c;
}

static void test_distort_inverts_compensate(void) {
  acal_camera c = test_camera();
  for (int k = 0; k < 25; k++) {
    acal_real ub = (acal_real)(-300 + 25 * k), vb = (acal_real)(220 - 18 * k), u, v, cu, cv;
    CHECK(acal_distort(&c, ub, vb, &u, &v) == 0, "distort converges at %g %g", (double)ub, (double)vb);
    acal_compensate(&c, u, v, &cu, &cv, 0);
    /* achieved: 5.7e-14 px double, 3.1e-5 px float */
    CHECK_NEAR(cu, ub, TOL(1e-12, 2e-3), "compensate(distort(u))");
    CHECK_NEAR(cv, vb, TOL(1e-12, 2e-3), "compensate(distort(v))");
  }
}

/* Finite differences are checked in double only at tight tolerance; the
 * float build checks the same code at a looser one. */
static void jacobian_fd(const acal_camera *cam, const double hs[ACAL_NUM_GLOBAL]) {
  acal_camera c = *cam;
  acal_real rpy[3] = {(acal_real)0.1, (acal_real)-0.07, (acal_real)1.6}, Rcg[9], tcg[3] = {40, 20, 51};
  acal_rot_from_rpy(rpy, Rcg);
  acal_real w[3] = {(acal_real)0.05, (acal_real)0.1, (acal_real)-0.08}, Rg[9], tg[3] = {12, -7, 9};
  acal_rot_from_axis_angle(w, Rg);
  acal_real X[3] = {-10, 5, 180}, u = (acal_real)401.3, v = (acal_real)177.9;
  acal_station_frame f;
  acal_station_frame_make(Rcg, tcg, Rg, tg, &f);
  acal_real r[2], Jg[2 * ACAL_NUM_GLOBAL], Jx[6];
  CHECK(acal_residual(&c, &f, X, u, v, r, Jg, Jx) == 0, "residual");
  for (int p = 0; p < ACAL_NUM_GLOBAL; p++) {
    acal_real rp[2], rm[2];
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      acal_camera cc = c;
      acal_real R2[9], t2[3] = {tcg[0], tcg[1], tcg[2]};
      memcpy(R2, Rcg, sizeof R2);
      acal_real h = (acal_real)(sgn * hs[p] * (ACAL_REAL_IS_FLOAT ? 300 : 1));
      acal_real *cp[ACAL_NUM_CAMERA] = {&cc.u0, &cc.v0, &cc.fx, &cc.fy, &cc.k1, &cc.p1, &cc.p2, &cc.k2, &cc.k3};
      if (p < ACAL_NUM_CAMERA) *cp[p] += h;
      else if (p < ACAL_P_T1) {
        acal_real dw[3] = {0, 0, 0}, E[9];
        dw[p - ACAL_P_W1] = h;
        acal_rot_from_axis_angle(dw, E);
        acal_mat3_mul(Rcg, E, R2);
      } else t2[p - ACAL_P_T1] += h;
      acal_station_frame f2;
      acal_station_frame_make(R2, t2, Rg, tg, &f2);
      acal_residual(&cc, &f2, X, u, v, sgn < 0 ? rm : rp, 0, 0);
    }
    for (int rr = 0; rr < 2; rr++) {
      double h = hs[p] * (ACAL_REAL_IS_FLOAT ? 300 : 1);
      double fd = ((double)rp[rr] - (double)rm[rr]) / (2 * h);
      double an = Jg[rr * ACAL_NUM_GLOBAL + p];
      /* relative part and rounding floor; achieved in double: relative 5.9e-11 where
       * the first dominates, |fd - an| h <= 1e-14 where the floor does (float: 1/21
       * of its tolerance at worst) */
      double tol = TOL(1e-9, 2e-2) * (fabs(an) + fabs(fd)) + TOL(1e-13, 1e-4) / h;
      CHECK(fabs(fd - an) <= tol, "d r%d / d p%d: analytic %.10g fd %.10g", rr, p, an, fd);
    }
  }
  for (int k = 0; k < 3; k++) {
    acal_real Xp[3] = {X[0], X[1], X[2]}, Xm[3] = {X[0], X[1], X[2]}, rp[2], rm[2];
    double h = ACAL_REAL_IS_FLOAT ? 1e-2 : 1e-5;
    Xp[k] += (acal_real)h; Xm[k] -= (acal_real)h;
    acal_residual(&c, &f, Xp, u, v, rp, 0, 0);
    acal_residual(&c, &f, Xm, u, v, rm, 0, 0);
    for (int rr = 0; rr < 2; rr++) {
      double fd = ((double)rp[rr] - (double)rm[rr]) / (2 * h), an = Jx[3 * rr + k];
      /* achieved: 1/200 (double), 1/10 (float) of TOL(1e-6, 2e-2) */
      CHECK(fabs(fd - an) <= TOL(1e-7, 2e-2) * (fabs(an) + 1e-3), "d r%d / d X%d: %.10g vs %.10g", rr, k, an, fd);
    }
  }
}

static void test_jacobian_fd(void) {
  acal_camera c = test_camera();
  const double hs[ACAL_NUM_GLOBAL] = {1e-3, 1e-3, 1e-3, 1e-3, 1e-10, 1e-8, 1e-8, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-4, 1e-4, 1e-4};
  jacobian_fd(&c, hs);
}

/* The measured-pixel residual: the implicit-function Jacobian (the compensated
 * one at distort(project(X)), premultiplied by the inverse of the u0 v0 block)
 * against finite differences of the Newton-iterated residual. */
static void test_jacobian_fd_image(void) {
  acal_camera c = test_camera();
  c.residual = ACAL_RESIDUAL_IMAGE;
  const double hs[ACAL_NUM_GLOBAL] = {1e-3, 1e-3, 1e-3, 1e-3, 1e-10, 1e-8, 1e-8, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-4, 1e-4, 1e-4};
  jacobian_fd(&c, hs);
}

/* A barrel k1 bounds the compensated image: ubar = x (1 + k1 x^2) peaks at
 * 2 / (3 sqrt(3 |k1|)) = 385 px for k1 = -1e-6, so an ideal point at 500 px has
 * no measured pixel; the residual in measured pixels says so (-1, as behind the
 * camera), the compensated one exists.  Newton from the measured pixel finds
 * a root beyond the fold (u = -859, where 1 + k1 r^2 < 0), which must not count. */
static void test_image_residual_no_inverse(void) {
  acal_real R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {0, 0, 0}, X[3] = {180, 0, 180}, r[2];
  acal_station_frame f;
  acal_station_frame_make(R, t, R, t, &f);
  acal_camera c = test_camera();
  c.k1 = (acal_real)-1e-6; c.p1 = c.p2 = 0;
  c.residual = ACAL_RESIDUAL_IMAGE;
  CHECK(acal_residual(&c, &f, X, 600, 240, r, 0, 0) == -1, "no measured pixel: -1");
  c.residual = ACAL_RESIDUAL_COMPENSATED;
  CHECK(acal_residual(&c, &f, X, 600, 240, r, 0, 0) == 0, "the compensated residual exists");
}

/* OpenCV's lens: projected minus measured, every coefficient non-zero. */
static acal_camera test_camera_opencv(void) {
  acal_camera c = test_camera();
  c.lens = ACAL_LENS_OPENCV;
  c.k1 = (acal_real)-0.21; c.k2 = (acal_real)0.13; c.p1 = (acal_real)1.3e-3; c.p2 = (acal_real)-7e-4; c.k3 = (acal_real)-0.05;
  return c;
}

static void test_jacobian_fd_opencv(void) {
  acal_camera c = test_camera_opencv();
  const double hs[ACAL_NUM_GLOBAL] = {1e-3, 1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-4, 1e-4, 1e-4};
  jacobian_fd(&c, hs);
}

/* The OpenCV residual is the pixel of acal_project_pixel() minus (u, v);
 * OpenCV's distortion of the origin is the origin, and the paper's pixel
 * projection compensates back to the ideal image. */
static void test_project_pixel(void) {
  acal_real R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {0, 0, 0}, X[3] = {-30, 21, 190}, u, v, r[2];
  acal_station_frame f;
  acal_station_frame_make(R, t, R, t, &f);
  acal_camera c = test_camera_opencv();
  CHECK(acal_project_pixel(&c, &f, X, &u, &v) == 0, "opencv pixel");
  CHECK(acal_residual(&c, &f, X, u, v, r, 0, 0) == 0, "opencv residual");
  CHECK(fabs((double)r[0]) + fabs((double)r[1]) <= TOL(1e-10, 1e-3), "residual at the projected pixel %g %g", (double)r[0], (double)r[1]);
  acal_real xd, yd;
  acal_opencv_distort(&c, 0, 0, &xd, &yd, 0);
  CHECK(xd == 0 && yd == 0, "origin fixed");
  acal_camera pc = test_camera();
  CHECK(acal_project_pixel(&pc, &f, X, &u, &v) == 0, "paper pixel");
  CHECK(acal_residual(&pc, &f, X, u, v, r, 0, 0) == 0, "paper residual");
  CHECK(fabs((double)r[0]) + fabs((double)r[1]) <= TOL(1e-9, 2e-3), "paper residual at its pixel %g %g", (double)r[0], (double)r[1]);
  /* the measured-pixel residual m_hat - m is the pixel offset itself: 0 at
   * the pixel, (1.5, -0.7) for a measurement 1.5 px left of and 0.7 px below it */
  pc.residual = ACAL_RESIDUAL_IMAGE;
  CHECK(acal_residual(&pc, &f, X, u, v, r, 0, 0) == 0, "image residual");
  CHECK(fabs((double)r[0]) + fabs((double)r[1]) <= TOL(1e-9, 2e-3), "image residual at its pixel %g %g", (double)r[0], (double)r[1]);
  CHECK(acal_residual(&pc, &f, X, u - (acal_real)1.5, v + (acal_real)0.7, r, 0, 0) == 0, "image residual off the pixel");
  CHECK(fabs((double)r[0] - 1.5) + fabs((double)r[1] + 0.7) <= TOL(1e-9, 2e-3), "image residual = pixel offset: %g %g", (double)r[0],
        (double)r[1]);
}

static void test_model_masks(void) {
  CHECK(acal_model_mask(ACAL_MODEL_NONE) == 0x7E0Fu, "none mask %x", acal_model_mask(ACAL_MODEL_NONE));
  CHECK(acal_model_mask(ACAL_MODEL_FULL) == 0x7E7Fu, "full mask");
  CHECK(acal_model_mask(ACAL_MODEL_CV_K1) == 0x7E1Fu, "opencv k1 mask");
  CHECK(acal_model_mask(ACAL_MODEL_CV_K2) == 0x7E9Fu, "opencv k1 k2 mask");
  CHECK(acal_model_mask(ACAL_MODEL_CV_P) == 0x7EFFu, "opencv k1 k2 p1 p2 mask");
  CHECK(acal_model_mask(ACAL_MODEL_CV_K3) == 0x7FFFu, "opencv 5-coefficient mask");
  for (int m = 0; m <= ACAL_MODEL_LAST; m++) /* nested within each lens */
    for (int n = 0; n < m; n++)
      if (acal_model_lens((acal_model)n) == acal_model_lens((acal_model)m) || n == ACAL_MODEL_NONE)
        CHECK((acal_model_mask((acal_model)n) & ~acal_model_mask((acal_model)m)) == 0, "model %d within %d", n, m);
  CHECK(acal_model_lens(ACAL_MODEL_CV_K1) == ACAL_LENS_OPENCV && acal_model_lens(ACAL_MODEL_FULL) == ACAL_LENS_PAPER, "lens of a model");
  CHECK(!strcmp(acal_model_name(ACAL_MODEL_FULL), "radial+tangential"), "name");
  CHECK(!strcmp(acal_model_name(ACAL_MODEL_CV_K3), "opencv"), "opencv name");
  CHECK(acal_model_name((acal_model)7) == NULL, "invalid model");
  for (int s = 0; s < ACAL_STATUS_COUNT; s++) CHECK(strlen(acal_strerror((acal_status)s)) > 5, "text for %d", s);
}

/* The parameter table: every global has a distinct CAN slot and names, every
 * acal_camera field one entry, and the accessors reach the right fields. */
static void test_param_table(void) {
  static acal_result r;
  unsigned slots = 0, fields = 0;
  CHECK(offsetof(acal_camera, lens) == ACAL_NUM_CAMERA * sizeof(acal_real), "acal_camera has %d real fields", ACAL_NUM_CAMERA);
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    const acal_param_info *q = &acal_params[k];
    /* k2 and k3 (OpenCV's lens only) have the slots after the paper lens's */
    CHECK((q->slot < ACAL_CAN_RESULT_VALUES) == (k != ACAL_P_K2 && k != ACAL_P_K3) && q->slot < ACAL_CAN_RESULT_SLOTS &&
          !(slots & (1u << q->slot)), "global %d: slot %d", k, q->slot);
    slots |= 1u << q->slot;
    CHECK(acal_param_at_slot(q->slot) == k, "global %d found at its slot", k);
    CHECK(q->name && q->symbol && q->unit && q->json && q->can && strlen(q->hint) > 10, "global %d: names", k);
    CHECK((q->kind == ACAL_PARAM_CAMERA) == (k < ACAL_NUM_CAMERA), "global %d: camera parameters first", k);
    CHECK(q->scale == (q->kind == ACAL_PARAM_ROTATION ? ACAL_RAD2DEG : 1), "global %d: scale", k);
    for (int d = 0; d < k; d++) CHECK(strcmp(q->name, acal_params[d].name) && strcmp(q->can, acal_params[d].can), "%d, %d: names differ", k, d);
    if (k < ACAL_NUM_CAMERA) {
      size_t off = (size_t)((char *)acal_camera_param(&r.camera, k) - (char *)&r.camera);
      CHECK(off % sizeof(acal_real) == 0 && off < sizeof(acal_camera) && !(fields & (1u << (off / sizeof(acal_real)))), "global %d: field", k);
      fields |= 1u << (off / sizeof(acal_real));
    }
  }
  CHECK(acal_param_at_slot(ACAL_NUM_GLOBAL) == -1 && acal_param_at_slot(-1) == -1, "no global beyond the slots");
  CHECK(acal_param_of_lens(ACAL_P_K2, ACAL_LENS_PAPER) == 0 && acal_param_of_lens(ACAL_P_K2, ACAL_LENS_OPENCV), "k2: OpenCV's");
  CHECK(acal_param_of_lens(ACAL_P_P1, ACAL_LENS_PAPER) && acal_param_of_lens(ACAL_P_T3, ACAL_LENS_OPENCV), "shared globals");
  CHECK(acal_param_is_lens(ACAL_P_K3) && !acal_param_is_lens(ACAL_P_FX) && !strcmp(acal_param_unit(ACAL_P_K1, ACAL_LENS_OPENCV), "1"), "lens units");
  r.camera.fx = 1000; r.camera.k1 = (acal_real)1e-7; r.rpy[1] = (acal_real)0.5; r.t_cg[2] = 42;
  r.sigma_camera[ACAL_P_FY] = 2; r.sigma_rpy[2] = 3; r.sigma_t[0] = 4;
  CHECK(acal_param_value(&r, ACAL_P_FX) == 1000 && acal_param_value(&r, ACAL_P_K1) == r.camera.k1, "camera values");
  CHECK(acal_param_value(&r, ACAL_P_W2) == r.rpy[1] && acal_param_value(&r, ACAL_P_T3) == 42, "hand-eye values");
  CHECK(acal_param_sigma(&r, ACAL_P_FY) == 2 && acal_param_sigma(&r, ACAL_P_W3) == 3 && acal_param_sigma(&r, ACAL_P_T1) == 4, "sigmas");
  *acal_camera_param(&r.camera, ACAL_P_V0) = 7;
  CHECK(r.camera.v0 == 7, "camera field v0");
  r.camera.p1 = r.camera.p2 = 1;
  acal_camera_restrict(&r.camera, ACAL_MODEL_RADIAL);
  CHECK(r.camera.p1 == 0 && r.camera.p2 == 0 && r.camera.k1 != 0 && r.camera.fx == 1000, "radial keeps k1, drops p1 p2");
  acal_camera_restrict(&r.camera, ACAL_MODEL_NONE);
  CHECK(r.camera.k1 == 0 && r.camera.v0 == 7, "none drops k1");
  r.camera.k1 = (acal_real)1e-7;
  acal_camera_restrict(&r.camera, ACAL_MODEL_CV_K2);
  CHECK(r.camera.lens == ACAL_LENS_OPENCV && r.camera.k1 == 0 && r.camera.v0 == 7, "to OpenCV's lens: the paper's k1 dropped");
  r.camera.k2 = r.camera.k3 = r.camera.p1 = 1;
  acal_camera_restrict(&r.camera, ACAL_MODEL_CV_K2);
  CHECK(r.camera.k2 == 1 && r.camera.k3 == 0 && r.camera.p1 == 0, "opencv k1 k2 keeps k2");
}

/* Every name the library prints reads back as the same choice, the aliases
 * too, and other words are refused. */
static void test_names_round_trip(void) {
  for (int l = 0; l <= ACAL_LENS_LAST; l++) {
    const acal_lens_info *li = &acal_lenses[l];
    acal_lens back = (acal_lens)-1;
    CHECK(acal_lens_name((acal_lens)l) && !acal_lens_parse(acal_lens_name((acal_lens)l), &back) && back == (acal_lens)l, "lens %d", l);
    CHECK(li->num_models >= 2 && li->num_models <= ACAL_LENS_MAX_MODELS && li->models[0] == ACAL_MODEL_NONE && li->pixel, "lens %d", l);
    CHECK(acal_lens_full_model((acal_lens)l) == li->models[li->num_models - 1], "lens %d: full", l);
    acal_model m = (acal_model)-1;
    CHECK(!acal_model_parse("full", (acal_lens)l, &m) && m == acal_lens_full_model((acal_lens)l), "lens %d: full", l);
    uint32_t prev = 0;
    for (int k = 0; k < li->num_models; k++) {
      const acal_model mk = li->models[k];
      CHECK(k == 0 || acal_model_lens(mk) == (acal_lens)l, "lens %d model %d", l, mk);
      CHECK((acal_model_mask(mk) & prev) == prev && (k == 0 || acal_model_mask(mk) != prev), "lens %d: model %d nests", l, mk);
      prev = acal_model_mask(mk);
      m = (acal_model)-1;
      CHECK(!acal_model_parse(acal_model_name(mk), (acal_lens)l, &m) && m == mk, "lens %d: %s", l, acal_model_name(mk));
      if (acal_model_alias(mk)) {
        m = (acal_model)-1;
        CHECK(!acal_model_parse(acal_model_alias(mk), (acal_lens)l, &m) && m == mk, "lens %d: %s", l, acal_model_alias(mk));
      }
    }
    CHECK(acal_can_result_frames(li->models[li->num_models - 1]) == li->can_result_frames, "lens %d: result frames", l);
    for (int code = 1; code <= 3; code++) {
      CHECK(!acal_can_model((uint8_t)code, (acal_lens)l, &m) && m == li->can_models[code - 1], "lens %d: CAN code %d", l, code);
      for (int other = 1; other < code; other++) CHECK(li->can_models[other - 1] != m, "lens %d: CAN codes %d, %d differ", l, other, code);
      CHECK(acal_model_lens(m) == (acal_lens)l || m == ACAL_MODEL_NONE, "lens %d: CAN code %d", l, code);
    }
    CHECK(acal_can_model(0, (acal_lens)l, &m) && acal_can_model(4, (acal_lens)l, &m), "lens %d: CAN codes 0, 4", l);
  }
  /* every model is some lens's, by its printed name only under that lens */
  for (int k = 0; k <= ACAL_MODEL_LAST; k++) {
    acal_model m = (acal_model)-1;
    const acal_lens l = acal_model_lens((acal_model)k);
    CHECK(acal_model_name((acal_model)k) && !acal_model_parse(acal_model_name((acal_model)k), l, &m) && m == (acal_model)k, "model %d", k);
    if (k != ACAL_MODEL_NONE)
      for (int o = 0; o <= ACAL_LENS_LAST; o++)
        CHECK(o == (int)l || acal_model_parse(acal_model_name((acal_model)k), (acal_lens)o, &m), "model %d under lens %d", k, o);
  }
  /* the CAN codes and the names are the contract (docs/can-protocol.md, docs/formats.md) */
  static const char *const printed[] = {"none", "radial", "radial+tangential", "opencv-k1", "opencv-k1k2", "opencv-k1k2p1p2", "opencv"};
  for (int k = 0; k <= ACAL_MODEL_LAST; k++) CHECK(!strcmp(acal_model_name((acal_model)k), printed[k]), "model %d", k);
  acal_model m;
  CHECK(!acal_can_model(2, ACAL_LENS_PAPER, &m) && m == ACAL_MODEL_RADIAL, "paper code 2");
  CHECK(!acal_can_model(2, ACAL_LENS_OPENCV, &m) && m == ACAL_MODEL_CV_K2, "opencv code 2");
  CHECK(!acal_can_model(3, ACAL_LENS_OPENCV, &m) && m == ACAL_MODEL_CV_K3, "opencv code 3");
  CHECK(!acal_model_parse("k1", ACAL_LENS_OPENCV, &m) && m == ACAL_MODEL_CV_K1, "k1");
  CHECK(!acal_model_parse("full", ACAL_LENS_PAPER, &m) && m == ACAL_MODEL_FULL, "full: paper");
  CHECK(!acal_model_parse("full", ACAL_LENS_OPENCV, &m) && m == ACAL_MODEL_CV_K3, "full: opencv");
  static const char *const bad[] = {"", "Radial", "radial ", "k1", "auto", "opencv_k1", "fisheye", "paper"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) CHECK(acal_model_parse(bad[k], ACAL_LENS_PAPER, &m), "'%s' refused", bad[k]);
  CHECK(acal_model_parse("radial", ACAL_LENS_OPENCV, &m) && acal_model_parse(0, ACAL_LENS_PAPER, &m) &&
        acal_model_parse("none", (acal_lens)(ACAL_LENS_LAST + 1), &m), "refused");
  CHECK(!acal_model_name((acal_model)(ACAL_MODEL_LAST + 1)) && !acal_lens_name((acal_lens)(ACAL_LENS_LAST + 1)), "invalid");
  acal_lens l;
  CHECK(acal_lens_parse("OpenCV", &l) && acal_lens_parse("", &l) && acal_lens_parse(0, &l), "lens refused");
  for (int32_t k = 0; k <= ACAL_MOUNT_LAST; k++) {
    int32_t back = -1;
    CHECK(acal_mount_name(k) && !acal_mount_parse(acal_mount_name(k), &back) && back == k, "mount %d", (int)k);
  }
  int32_t mt;
  CHECK(!strcmp(acal_mount_name(ACAL_MOUNT_EYE_TO_HAND), "eye-to-hand") && acal_mount_parse("eye-to-base", &mt) && !acal_mount_name(2),
        "mount");
  for (int k = 0; k <= ACAL_SIGMA_LAST; k++) {
    int back = -1;
    CHECK(acal_sigma_kind_name(k) && !acal_sigma_kind_parse(acal_sigma_kind_name(k), &back) && back == k, "sigma kind %d", k);
    back = -1;
    CHECK(!acal_sigma_kind_parse(acal_sigma_kind_test(k), &back) && back == k, "sigma kind %d test", k);
  }
  int sk;
  CHECK(!strcmp(acal_sigma_kind_test(ACAL_SIGMA_ROBOT_NOISE), "robot-noise Wald") &&
        !strcmp(acal_sigma_kind_test(ACAL_SIGMA_GAUSS_MARKOV), "F") && acal_sigma_kind_parse("Wald", &sk) &&
        !acal_sigma_kind_name(ACAL_SIGMA_ROBOT_MODEL + 1), "sigma kinds");
  CHECK(!strcmp(acal_sigma_kind_name(ACAL_SIGMA_ROBOT_MODEL), "robot-model") && acal_sigma_kind_parse("robot-model", &sk) &&
        !acal_sigma_kind_test(ACAL_SIGMA_ROBOT_MODEL), "robot-model kind");
  /* the decoupled estimate's kind is named but is no option */
  CHECK(!strcmp(acal_sigma_kind_name(ACAL_SIGMA_JACKKNIFE), "jackknife") && acal_sigma_kind_parse("jackknife", &sk) &&
        !acal_sigma_kind_test(ACAL_SIGMA_JACKKNIFE), "jackknife kind");
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"names_round_trip", test_names_round_trip},
    {"rpy_convention", test_rpy_convention},
    {"mat3_products", test_mat3_products},
    {"quaternion_axis_angle", test_quaternion_axis_angle},
    {"motion_from_poses", test_motion_from_poses},
    {"distort_inverts_compensate", test_distort_inverts_compensate},
    {"jacobian_fd", test_jacobian_fd},
    {"jacobian_fd_image", test_jacobian_fd_image},
    {"image_residual_no_inverse", test_image_residual_no_inverse},
    {"jacobian_fd_opencv", test_jacobian_fd_opencv},
    {"project_pixel", test_project_pixel},
    {"model_masks", test_model_masks},
    {"param_table", test_param_table},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "model-float" : "model-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
