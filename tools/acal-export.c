/* SPDX-License-Identifier: Apache-2.0 */
/* acal-export: a calibration result in the forms other software reads. */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"

static const char synopsis[] =
  "usage: acal-export RESULT.json --format FORMAT [--image WxH] [-o FILE]\n"
  "Write a calibration result for other software.  FORMAT:\n"
  "  opencv       OpenCV FileStorage YAML: camera_matrix, distortion_coefficients\n"
  "               (k1 k2 p1 p2 k3), image size, the transform in cv::calibrateHandEye's\n"
  "               convention for the mount (eye-in-hand: R_cam2gripper, t_cam2gripper;\n"
  "               eye-to-hand: R_cam2base, t_cam2base; t in mm), *_sigma nodes and\n"
  "               the transform's 6x6 covariance\n"
  "  ros          a ROS camera_info YAML (plumb_bob), sigmas and the transform in comments\n"
  "  ros-handeye  the transform as an easy_handeye-style YAML: frame names, translation\n"
  "               (m), quaternion (x y z w), sigmas and a 6x6 covariance\n"
  "  tf           a tf2 static_transform_publisher line (ROS 2; ROS 1 and launch\n"
  "               snippets as comments)\n"
  "  urdf         a URDF fixed joint (origin xyz in m, rpy in rad)\n"
  "  json         the transform as a 4x4 matrix, quaternion + translation (mm and m),\n"
  "               its sigmas, and the OpenCV camera\n"
  "The ROS transform is parent -> camera: eye-in-hand EE_FRAME -> CAMERA_FRAME,\n"
  "eye-to-hand BASE_FRAME -> CAMERA_FRAME (the result's mount decides).  activecal's\n"
  "camera frame is the optical frame: z forward, x right, y down in the image.\n"
  ;
enum { OPT_FORMAT = 1, OPT_OUT, OPT_BASE_FRAME, OPT_EE_FRAME, OPT_CAMERA_FRAME, OPT_RATIONAL, OPT_THIN_PRISM, OPT_IMAGE,
       OPT_GRID, OPT_PROJECT };
static const tool_opt options[] = {
  {"format", "FORMAT", OPT_FORMAT, "the form written (above; required)"},
  {"o|out", "FILE", OPT_OUT, "the output (default: standard output)"},
  {"base-frame", "NAME", OPT_BASE_FRAME, "robot base frame (default base_link)"},
  {"ee-frame", "NAME", OPT_EE_FRAME, "flange / end-effector frame (default tool0)"},
  {"camera-frame", "NAME", OPT_CAMERA_FRAME, "camera optical frame (default camera_optical_frame)"},
  {"rational", NULL, OPT_RATIONAL, "OpenCV's rational model (k1 k2 p1 p2 k3 k4 k5 k6; ROS\nrational_polynomial)"},
  {"thin-prism", NULL, OPT_THIN_PRISM,
   "the rational model plus thin prism s1..s4 (12 coefficients,\ncv::calibrateCamera's CALIB_THIN_PRISM_MODEL): the closest\n"
   "fit where tangential distortion is strong"},
  {"image", "WxH", OPT_IMAGE, "image size (default: the \"image\" of the result, else 640x480)"},
  {"grid", "FILE", OPT_GRID,
   "also write activecal's compensation on the 41 x 41 grid:\nlines \"u v x y\" (measured pixel, ideal normalised point)"},
  {"project", "FILE", OPT_PROJECT,
   "also write activecal's pixel of each result point at\nstation 0: lines \"X Y Z u v\" (point in <c0>, mm; pixel)"},
  TOOL_OPT_END};
static const char epilog[] =
  "activecal's model compensates MEASURED pixels (eqs. 9-10); OpenCV's distorts\n"
  "IDEAL ones.  The OpenCV coefficients are a least-squares fit of OpenCV's model to\n"
  "activecal's over a 41 x 41 grid of the whole image; the largest difference\n"
  "in pixels is reported (stderr and the file's comments); the fitted coefficients\n"
  "have no sigma (those of activecal's own k1 p1 p2 are in the comments).  A result\n"
  "of OpenCV's lens (acal-calibrate --lens opencv) is exported exactly, without a fit.\n"
  "Exit status: 0 written, 2 bad input or arguments.\n";

static acal_result r;

/* OpenCV's distortion of an ideal normalised point: k1 k2 p1 p2 k3, and with
 * the rational model k4 k5 k6 in the denominator (d[5..7], 0 otherwise). */
static void cv_distort(const double d[12], double x, double y, double *xd, double *yd) {
  double r2 = x * x + y * y, rad = (1 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2) /
                                   (1 + d[5] * r2 + d[6] * r2 * r2 + d[7] * r2 * r2 * r2);
  *xd = x * rad + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x) + d[8] * r2 + d[9] * r2 * r2;
  *yd = y * rad + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y + d[10] * r2 + d[11] * r2 * r2;
}

/* Fit k1 k2 p1 p2 k3: for measured pixels (u, v) on a grid, activecal gives the
 * ideal normalised point (ubar/fx, vbar/fy); OpenCV must map it back to (u, v).
 * The model is linear in the coefficients. */
static double fit_opencv(const acal_camera *c, int w, int h, double d[12]) {
  double A[25] = {0}, b[5] = {0};
  memset(d, 0, 12 * sizeof d[0]);
  enum { G = 41 };
  for (int pass = 0; pass < 2; pass++) {
    double worst = 0;
    for (int i = 0; i < G; i++)
      for (int j = 0; j < G; j++) {
        double u = (w - 1) * (double)i / (G - 1), v = (h - 1) * (double)j / (G - 1);
        acal_real ub, vb;
        acal_compensate(c, (acal_real)u, (acal_real)v, &ub, &vb, 0);
        double x = ub / c->fx, y = vb / c->fy, r2 = x * x + y * y;
        double tx = (u - c->u0) / c->fx - x, ty = (v - c->v0) / c->fy - y; /* xd - x */
        if (pass == 0) {
          double ru[5] = {x * r2, x * r2 * r2, 2 * x * y, r2 + 2 * x * x, x * r2 * r2 * r2};
          double rv[5] = {y * r2, y * r2 * r2, r2 + 2 * y * y, 2 * x * y, y * r2 * r2 * r2};
          for (int a = 0; a < 5; a++) {
            for (int q = 0; q < 5; q++) A[5 * a + q] += ru[a] * ru[q] * c->fx * c->fx + rv[a] * rv[q] * c->fy * c->fy;
            b[a] += ru[a] * tx * c->fx * c->fx + rv[a] * ty * c->fy * c->fy;
          }
        } else {
          double xd, yd;
          cv_distort(d, x, y, &xd, &yd);
          double e = hypot((xd - x - tx) * c->fx, (yd - y - ty) * c->fy);
          if (e > worst) worst = e;
        }
      }
    if (pass == 0) {
      for (int a = 0; a < 5; a++) A[6 * a] += 1e-12 * (A[6 * a] + 1); /* k3 may be nearly free */
      if (tool_solve(5, A, b)) return -1;
      memcpy(d, b, sizeof b);
    } else {
      return worst;
    }
  }
  return -1;
}

/* The rational model is not linear in k4 k5 k6 (np = 8; 12 adds the thin
 * prism s1..s4): Gauss-Newton (numeric
 * Jacobian, light damping) on the pixel differences over the grid, from the
 * five-coefficient fit.  The ratio's numerator and denominator may share a
 * factor, which the pixels do not see: unpenalised, the fit drifts along it
 * to a denominator that nearly vanishes just beyond the image corners (on
 * the KUKA camera k4 k5 k6 near -1, -6, -1.4), where OpenCV's undistortion
 * then magnifies the fit's 0.08 px to 0.12 px, and which of those equivalent
 * fits is found depends on the last digits of the input.  RIDGE px^2 per unit
 * of k4 k5 k6 keeps the denominator near 1.  Returns the largest difference, px. */
static double fit_opencv_rational(const acal_camera *c, int w, int h, double d[12], int np) {
  enum { G = 41 };
  static double xs[G * G], ys[G * G], xt[G * G], yt[G * G];
  int n = 0;
  for (int i = 0; i < G; i++)
    for (int j = 0; j < G; j++) {
      double u = (w - 1) * (double)i / (G - 1), v = (h - 1) * (double)j / (G - 1);
      acal_real ub, vb;
      acal_compensate(c, (acal_real)u, (acal_real)v, &ub, &vb, 0);
      xs[n] = ub / c->fx; ys[n] = vb / c->fy;
      xt[n] = (u - c->u0) / c->fx; yt[n] = (v - c->v0) / c->fy;
      n++;
    }
  double lambda = 1e-6;
  const double RIDGE = 1;
  for (int it = 0; it < 50; it++) {
    double A[144] = {0}, g[12] = {0}, cost = 0;
    for (int a = 5; a < 8 && a < np; a++) { cost += RIDGE * d[a] * d[a]; g[a] -= RIDGE * d[a]; A[(np + 1) * a] += RIDGE; }
    for (int k = 0; k < n; k++) {
      double xd, yd, J[2][12];
      cv_distort(d, xs[k], ys[k], &xd, &yd);
      double ex = (xd - xt[k]) * c->fx, ey = (yd - yt[k]) * c->fy;
      cost += ex * ex + ey * ey;
      for (int a = 0; a < np; a++) {
        double dd[12], hx, hy, step = 1e-7;
        memcpy(dd, d, sizeof dd);
        dd[a] += step;
        cv_distort(dd, xs[k], ys[k], &hx, &hy);
        J[0][a] = (hx - xd) / step * c->fx; J[1][a] = (hy - yd) / step * c->fy;
      }
      for (int a = 0; a < np; a++) {
        g[a] -= J[0][a] * ex + J[1][a] * ey;
        for (int q = 0; q < np; q++) A[np * a + q] += J[0][a] * J[0][q] + J[1][a] * J[1][q];
      }
    }
    for (int a = 0; a < np; a++) A[(np + 1) * a] *= 1 + lambda;
    if (tool_solve(np, A, g)) return -1;
    double trial[12], tc = 0;
    memcpy(trial, d, sizeof trial);
    for (int a = 0; a < np; a++) trial[a] = d[a] + g[a];
    for (int a = 5; a < 8 && a < np; a++) tc += RIDGE * trial[a] * trial[a];
    for (int k = 0; k < n; k++) {
      double xd, yd;
      cv_distort(trial, xs[k], ys[k], &xd, &yd);
      tc += pow((xd - xt[k]) * c->fx, 2) + pow((yd - yt[k]) * c->fy, 2);
    }
    if (tc < cost) { memcpy(d, trial, sizeof trial); lambda /= 10; if (cost - tc < 1e-12 * cost) break; }
    else lambda *= 10;
  }
  double worst = 0;
  for (int k = 0; k < n; k++) {
    double xd, yd;
    cv_distort(d, xs[k], ys[k], &xd, &yd);
    double e = hypot((xd - xt[k]) * c->fx, (yd - yt[k]) * c->fy);
    if (e > worst) worst = e;
  }
  return worst;
}

/* What every format writes, gathered once. */
typedef struct export_ctx {
  const char *in;               /* the result file's name */
  const acal_result *r;
  tool_result_file info;
  int w, h, nd, rational;
  int exact;                    /* OpenCV's lens: d[] are the result's own coefficients */
  double d[12], worst;          /* fitted OpenCV coefficients, largest fit difference (px) */
  char dl[400];                 /* d[0..nd-1] as "a, b, ..." */
  const char *dnames;
  int to_hand;                  /* eye-to-hand: the transform is camera -> base */
  const char *parent, *child;   /* ROS frames of the transform */
  const char *base, *ee, *cam;
  double q[4];                  /* quaternion of R_cg, (w, x, y, z), w >= 0 */
  double t_m[3];                /* t_cg in metres */
  int has_sigma, has_cov;
  double cov[36];               /* 6x6: t (mm), w (rad, R = R0 exp([w]x), camera axes) */
} export_ctx;

static double sig_t(const export_ctx *x, int a) { return (double)x->r->sigma_t[a]; }

/* The 6x6 in ROS's convention (PoseWithCovariance): x y z (m), then the rotation
 * about the parent's fixed axes, w_parent = R w_camera. */
static void ros_covariance(const export_ctx *x, double out[36]) {
  double T[36] = {0};
  for (int a = 0; a < 3; a++) T[7 * a] = 1e-3;
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) T[6 * (3 + a) + 3 + b] = (double)x->r->R_cg[3 * a + b];
  double M[36];
  for (int a = 0; a < 6; a++)
    for (int b = 0; b < 6; b++) {
      double s = 0;
      for (int k = 0; k < 6; k++) s += T[6 * a + k] * x->cov[6 * k + b];
      M[6 * a + b] = s;
    }
  for (int a = 0; a < 6; a++)
    for (int b = 0; b < 6; b++) {
      double s = 0;
      for (int k = 0; k < 6; k++) s += M[6 * a + k] * T[6 * b + k];
      out[6 * a + b] = s;
    }
}

static const char *transform_words(const export_ctx *x) {
  return x->to_hand ? "camera -> base: X_base = R X_camera + t" : "camera -> gripper (flange): X_gripper = R X_camera + t";
}

static void opencv_matrix(FILE *f, const char *name, int rows, int cols, const double *v) {
  fprintf(f, "%s: !!opencv-matrix\n   rows: %d\n   cols: %d\n   dt: d\n   data: [ ", name, rows, cols);
  for (int k = 0; k < rows * cols; k++) fprintf(f, "%s%.12g", k ? ", " : "", v[k]);
  fprintf(f, " ]\n");
}

/* The paper's lens sigmas and sigma0 as comment lines (prefix "# "). */
static void comment_sigmas(FILE *f, const export_ctx *x, const char *pre) {
  const acal_result *r = x->r;
  if (!x->has_sigma) { fprintf(f, "%sno sigmas: the result file has none (acal-calibrate writes them)\n", pre); return; }
  fprintf(f, "%ssigmas (1 sigma): fx %.4g fy %.4g cx %.4g cy %.4g px; activecal's lens k1 %.4g p1 %.4g p2 %.4g\n", pre,
          (double)r->sigma_camera[ACAL_P_FX], (double)r->sigma_camera[ACAL_P_FY], (double)r->sigma_camera[ACAL_P_U0],
          (double)r->sigma_camera[ACAL_P_V0], (double)r->sigma_camera[ACAL_P_K1], (double)r->sigma_camera[ACAL_P_P1],
          (double)r->sigma_camera[ACAL_P_P2]);
  fprintf(f, "%stransform t %.4g %.4g %.4g mm, roll pitch yaw %.4g %.4g %.4g deg\n", pre, sig_t(x, 0), sig_t(x, 1), sig_t(x, 2),
          (double)r->sigma_rpy[0] * ACAL_RAD2DEG, (double)r->sigma_rpy[1] * ACAL_RAD2DEG, (double)r->sigma_rpy[2] * ACAL_RAD2DEG);
}

/* OpenCV FileStorage: the names of cv::calibrateHandEye's outputs for the mount. */
static void write_opencv(FILE *f, const export_ctx *x) {
  const acal_result *r = x->r;
  const acal_camera *c = &r->camera;
  const char *to = x->to_hand ? "base" : "gripper";
  char name[64];
  fprintf(f, "%%YAML:1.0\n---\n");
  fprintf(f, "# activecal result %s, model %s, mount %s. Pixels: origin at the centre of the top-left pixel.\n", x->in,
          acal_model_name(r->model), acal_mount_name(x->to_hand));
  if (x->exact) fprintf(f, "# distortion_coefficients (%s) are activecal's own, estimated in OpenCV's model: exact.\n", x->dnames);
  else {
    fprintf(f, "# distortion_coefficients (%s) are OpenCV's model fitted to activecal's over the whole\n", x->dnames);
    fprintf(f, "# %dx%d image; largest difference %.4f px; they have no sigma.\n", x->w, x->h, x->worst);
  }
  fprintf(f, "# R_cam2%s, t_cam2%s (mm), T_cam2%s: %s, as cv::calibrateHandEye returns for this mount.\n", to, to, to,
          transform_words(x));
  fprintf(f, "# Camera frame: the optical frame (z forward, x right, y down).  *_sigma: 1 sigma; T_cam2%s_covariance:\n", to);
  fprintf(f, "# t_x t_y t_z (mm), then the rotation w (rad) about the camera's axes, R = R0 exp([w]x).\n");
  comment_sigmas(f, x, "# ");
  fprintf(f, "image_width: %d\nimage_height: %d\n", x->w, x->h);
  double K[9] = {c->fx, 0, c->u0, 0, c->fy, c->v0, 0, 0, 1};
  opencv_matrix(f, "camera_matrix", 3, 3, K);
  opencv_matrix(f, "distortion_coefficients", 1, x->nd, x->d);
  double R[9], t[3], T[16] = {0};
  for (int a = 0; a < 9; a++) R[a] = (double)r->R_cg[a];
  for (int a = 0; a < 3; a++) {
    t[a] = (double)r->t_cg[a];
    for (int b = 0; b < 3; b++) T[4 * a + b] = R[3 * a + b];
    T[4 * a + 3] = t[a];
  }
  T[15] = 1;
  snprintf(name, sizeof name, "R_cam2%s", to); opencv_matrix(f, name, 3, 3, R);
  snprintf(name, sizeof name, "t_cam2%s", to); opencv_matrix(f, name, 3, 1, t);
  snprintf(name, sizeof name, "T_cam2%s", to); opencv_matrix(f, name, 4, 4, T);
  if (!x->to_hand) opencv_matrix(f, "hand_eye_matrix", 4, 4, T); /* the earlier name, kept */
  if (x->has_sigma) {
    double Ks[9] = {r->sigma_camera[ACAL_P_FX], 0, r->sigma_camera[ACAL_P_U0], 0, r->sigma_camera[ACAL_P_FY], r->sigma_camera[ACAL_P_V0], 0, 0, 0};
    double ts[3] = {sig_t(x, 0), sig_t(x, 1), sig_t(x, 2)}, rs[3];
    for (int a = 0; a < 3; a++) rs[a] = (double)r->sigma_rpy[a];
    opencv_matrix(f, "camera_matrix_sigma", 3, 3, Ks);
    snprintf(name, sizeof name, "t_cam2%s_sigma", to); opencv_matrix(f, name, 3, 1, ts);
    snprintf(name, sizeof name, "rpy_cam2%s_sigma", to); opencv_matrix(f, name, 3, 1, rs);
    fprintf(f, "# rpy: R = Rz(yaw) Ry(pitch) Rx(roll), rad\n");
  }
  if (x->has_cov) { snprintf(name, sizeof name, "T_cam2%s_covariance", to); opencv_matrix(f, name, 6, 6, x->cov); }
}

/* ROS camera_info (camera_calibration_parsers' YAML). */
static void write_ros_camera_info(FILE *f, const export_ctx *x) {
  const acal_camera *c = &x->r->camera;
  const char *model = x->rational ? "rational_polynomial" : "plumb_bob";
  if (x->exact) fprintf(f, "# activecal result %s (ROS camera_info, %s); distortion: the result's own (OpenCV's lens).\n", x->in, model);
  else fprintf(f, "# activecal result %s (ROS camera_info, %s); distortion fitted over the image, largest\n# difference %.4f px.\n",
               x->in, model, x->worst);
  fprintf(f, "# Camera frame %s: the optical frame (z forward, x right, y down).\n", x->cam);
  fprintf(f, "# static transform %s -> %s (%s), metres: x y z qx qy qz qw =\n#   %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n",
          x->parent, x->child, transform_words(x), x->t_m[0], x->t_m[1], x->t_m[2], x->q[1], x->q[2], x->q[3], x->q[0]);
  fprintf(f, "#   (acal-export --format ros-handeye, tf or urdf write it for ROS tools)\n");
  comment_sigmas(f, x, "# ");
  fprintf(f, "image_width: %d\nimage_height: %d\ncamera_name: activecal\n", x->w, x->h);
  fprintf(f, "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [%.10g, 0, %.10g, 0, %.10g, %.10g, 0, 0, 1]\n", (double)c->fx, (double)c->u0, (double)c->fy, (double)c->v0);
  fprintf(f, "distortion_model: %s\ndistortion_coefficients:\n  rows: 1\n  cols: %d\n  data: [%s]\n", model, x->nd, x->dl);
  fprintf(f, "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n");
  fprintf(f, "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [%.10g, 0, %.10g, 0, 0, %.10g, %.10g, 0, 0, 0, 1, 0]\n", (double)c->fx, (double)c->u0, (double)c->fy, (double)c->v0);
}

/* easy_handeye's calibration YAML: eye_on_hand, the frames, transformation
 * parent (robot_base_frame or robot_effector_frame) -> tracking_base_frame. */
static void write_ros_handeye(FILE *f, const export_ctx *x) {
  const acal_result *r = x->r;
  fprintf(f, "# activecal result %s: static transform %s -> %s (%s).\n", x->in, x->parent, x->child, transform_words(x));
  fprintf(f, "# translation in metres, quaternion (x, y, z, w), Hamilton; %s is the optical frame\n", x->cam);
  fprintf(f, "# (z forward, x right, y down).  covariance: row-major 6x6 of x y z (m) and the rotation\n");
  fprintf(f, "# about %s's fixed x y z axes (rad), as geometry_msgs/PoseWithCovariance.\n", x->parent);
  fprintf(f, "eye_on_hand: %s\n", x->to_hand ? "false" : "true");
  fprintf(f, "robot_base_frame: %s\nrobot_effector_frame: %s\ntracking_base_frame: %s\n", x->base, x->ee, x->cam);
  fprintf(f, "parent_frame: %s\nchild_frame: %s\n", x->parent, x->child);
  fprintf(f, "transformation:\n  x: %.9f\n  y: %.9f\n  z: %.9f\n  qx: %.12f\n  qy: %.12f\n  qz: %.12f\n  qw: %.12f\n",
          x->t_m[0], x->t_m[1], x->t_m[2], x->q[1], x->q[2], x->q[3], x->q[0]);
  if (x->has_sigma)
    fprintf(f, "sigma:  # 1 sigma; roll pitch yaw of R = Rz(yaw) Ry(pitch) Rx(roll), rad\n  x: %.6g\n  y: %.6g\n  z: %.6g\n"
            "  roll: %.6g\n  pitch: %.6g\n  yaw: %.6g\n", sig_t(x, 0) / 1000, sig_t(x, 1) / 1000, sig_t(x, 2) / 1000,
            (double)r->sigma_rpy[0], (double)r->sigma_rpy[1], (double)r->sigma_rpy[2]);
  if (x->has_cov) {
    double C[36];
    ros_covariance(x, C);
    fprintf(f, "covariance: [");
    for (int k = 0; k < 36; k++) fprintf(f, "%s%.6g", k ? ", " : "", C[k]);
    fprintf(f, "]\n");
  } else {
    fprintf(f, "# no covariance: the result file has no transform_covariance\n");
  }
}

/* tf2: a static_transform_publisher command (ROS 2 flags), ROS 1 and launch forms as comments. */
static void write_tf(FILE *f, const export_ctx *x) {
  char v[200];
  snprintf(v, sizeof v, "%.9f %.9f %.9f %.12f %.12f %.12f %.12f", x->t_m[0], x->t_m[1], x->t_m[2], x->q[1], x->q[2], x->q[3], x->q[0]);
  fprintf(f, "# activecal result %s: static transform %s -> %s (%s), metres, quaternion x y z w.\n", x->in, x->parent, x->child,
          transform_words(x));
  fprintf(f, "# %s is the optical frame (z forward, x right, y down).\n", x->cam);
  comment_sigmas(f, x, "# ");
  fprintf(f, "ros2 run tf2_ros static_transform_publisher --x %.9f --y %.9f --z %.9f --qx %.12f --qy %.12f --qz %.12f --qw %.12f"
          " --frame-id %s --child-frame-id %s\n", x->t_m[0], x->t_m[1], x->t_m[2], x->q[1], x->q[2], x->q[3], x->q[0], x->parent, x->child);
  fprintf(f, "# ROS 1: rosrun tf2_ros static_transform_publisher %s %s %s\n", v, x->parent, x->child);
  fprintf(f, "# ROS 1 launch: <node pkg=\"tf2_ros\" type=\"static_transform_publisher\" name=\"activecal_camera_tf\" args=\"%s %s %s\"/>\n",
          v, x->parent, x->child);
  fprintf(f, "# ROS 2 launch: <node pkg=\"tf2_ros\" exec=\"static_transform_publisher\" name=\"activecal_camera_tf\" args=\"%s %s %s\"/>\n",
          v, x->parent, x->child);
}

/* URDF fixed joint: origin xyz (m), rpy (rad) with R = Rz(y) Ry(p) Rx(r), which is acal_result.rpy. */
static void write_urdf(FILE *f, const export_ctx *x) {
  const acal_result *r = x->r;
  fprintf(f, "<!-- activecal result %s: %s -> %s (%s); %s is the optical frame (z forward, x right, y down).\n", x->in,
          x->parent, x->child, transform_words(x), x->cam);
  comment_sigmas(f, x, "     ");
  fprintf(f, "-->\n<joint name=\"%s_joint\" type=\"fixed\">\n  <parent link=\"%s\"/>\n  <child link=\"%s\"/>\n", x->child, x->parent, x->child);
  fprintf(f, "  <origin xyz=\"%.9f %.9f %.9f\" rpy=\"%.12f %.12f %.12f\"/>\n</joint>\n", x->t_m[0], x->t_m[1], x->t_m[2],
          (double)r->rpy[0], (double)r->rpy[1], (double)r->rpy[2]);
}

static void write_json(FILE *f, const export_ctx *x) {
  const acal_result *r = x->r;
  const acal_camera *c = &r->camera;
  fprintf(f, "{\n  \"comment\": \"%s, t in mm; quaternion (w, x, y, z), Hamilton; camera = optical frame (z forward, x right, y down)\",\n",
          transform_words(x));
  fprintf(f, "  \"mount\": \"%s\", \"parent_frame\": \"%s\", \"child_frame\": \"%s\",\n", acal_mount_name(x->to_hand),
          x->parent, x->child);
  fprintf(f, "  \"%s\": {\"matrix_mm\": [", x->to_hand ? "camera_base" : "hand_eye");
  for (int a = 0; a < 3; a++) fprintf(f, "[%.12g, %.12g, %.12g, %.10g], ", (double)r->R_cg[3 * a], (double)r->R_cg[3 * a + 1], (double)r->R_cg[3 * a + 2], (double)r->t_cg[a]);
  fprintf(f, "[0, 0, 0, 1]],\n    \"quaternion_wxyz\": [%.12g, %.12g, %.12g, %.12g],\n", x->q[0], x->q[1], x->q[2], x->q[3]);
  fprintf(f, "    \"translation_mm\": [%.10g, %.10g, %.10g], \"translation_m\": [%.10g, %.10g, %.10g]", (double)r->t_cg[0],
          (double)r->t_cg[1], (double)r->t_cg[2], x->t_m[0], x->t_m[1], x->t_m[2]);
  if (x->has_sigma)
    fprintf(f, ",\n    \"sigma\": {\"translation_mm\": [%.6g, %.6g, %.6g], \"rpy_deg\": [%.6g, %.6g, %.6g]}", sig_t(x, 0), sig_t(x, 1),
            sig_t(x, 2), (double)r->sigma_rpy[0] * ACAL_RAD2DEG, (double)r->sigma_rpy[1] * ACAL_RAD2DEG, (double)r->sigma_rpy[2] * ACAL_RAD2DEG);
  fprintf(f, "},\n  \"opencv\": {\"camera_matrix\": [[%.10g, 0, %.10g], [0, %.10g, %.10g], [0, 0, 1]], \"dist_coeffs\": [%s],\n",
          (double)c->fx, (double)c->u0, (double)c->fy, (double)c->v0, x->dl);
  fprintf(f, "             \"image\": [%d, %d], \"fit_max_error_px\": %.6g}\n}\n", x->w, x->h, x->worst);
}

/* A ROS frame name: letters, digits, '_' and '/', as tf2 accepts. */
static int frame_ok(const char *s) {
  if (!*s) return 0;
  for (; *s; s++)
    if (!(isalnum((unsigned char)*s) || *s == '_' || *s == '/')) return 0;
  return 1;
}

int main(int argc, char **argv) {
  const char *prog = "acal-export", *in = NULL, *fmt = NULL, *out = NULL, *grid = NULL, *project = NULL;
  const char *base = "base_link", *ee = "tool0", *cam = "camera_optical_frame";
  int w = 0, h = 0, rational = 0;
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL:
      if (in) { fprintf(stderr, "%s: one result file only\n", prog); return 2; }
      in = v;
      break;
    case OPT_FORMAT: fmt = v; break;
    case OPT_RATIONAL: rational = 1; break;
    case OPT_THIN_PRISM: rational = 2; break;
    case OPT_OUT: out = v; break;
    case OPT_GRID: grid = v; break;
    case OPT_PROJECT: project = v; break;
    case OPT_BASE_FRAME: base = v; break;
    case OPT_EE_FRAME: ee = v; break;
    case OPT_CAMERA_FRAME: cam = v; break;
    case OPT_IMAGE: tool_arg_size(prog, "--image", v, 16, 65535, 65535, &w, &h); break;
    }
  }
  if (!in || !fmt) {
    fprintf(stderr, "%s: %s\n", prog, !in ? "no result file given" : "--format FORMAT needed");
    tool_print_help(stderr, &args);
    return 2;
  }
  static const struct { const char *name; void (*write)(FILE *, const export_ctx *); } formats[] = {
      {"opencv", write_opencv}, {"ros", write_ros_camera_info}, {"ros-handeye", write_ros_handeye},
      {"tf", write_tf},         {"urdf", write_urdf},           {"json", write_json}};
  int fi = -1;
  for (int k = 0; k < (int)(sizeof formats / sizeof formats[0]); k++)
    if (!strcmp(fmt, formats[k].name)) fi = k;
  if (fi < 0) { fprintf(stderr, "%s: --format expects opencv, ros, ros-handeye, tf, urdf or json\n", prog); return 2; }
  const char *fnames[3] = {base, ee, cam}, *fopts[3] = {"--base-frame", "--ee-frame", "--camera-frame"};
  for (int k = 0; k < 3; k++)
    if (!frame_ok(fnames[k])) {
      fprintf(stderr, "%s: %s '%s': a frame name is letters, digits, '_' and '/'\n", prog, fopts[k], fnames[k]);
      return 2;
    }
  static export_ctx x;
  x.in = in; x.r = &r; x.base = base; x.ee = ee; x.cam = cam; x.rational = rational;
  if (tool_read_result_file(in, &r, &x.info)) return 2;
  if (!w) { w = x.info.width > 0 ? x.info.width : 640; h = x.info.height > 0 ? x.info.height : 480; }
  x.w = w; x.h = h;
  const acal_camera *c = &r.camera;
  /* OpenCV's lens (acal-calibrate --lens opencv): its own coefficients, exact */
  x.exact = c->lens == ACAL_LENS_OPENCV;
  x.nd = rational == 2 ? 12 : rational ? 8 : 5;
  x.worst = x.exact ? 0 : fit_opencv(c, w, h, x.d);
  if (x.exact) {
    memset(x.d, 0, sizeof x.d);
    x.d[0] = (double)c->k1; x.d[1] = (double)c->k2; x.d[2] = (double)c->p1; x.d[3] = (double)c->p2; x.d[4] = (double)c->k3;
  } else if (x.worst >= 0 && rational) x.worst = fit_opencv_rational(c, w, h, x.d, x.nd);
  if (x.worst < 0) { fprintf(stderr, "%s: the distortion fit failed\n", prog); return 2; }
  for (int k = 0; k < x.nd; k++) snprintf(x.dl + strlen(x.dl), sizeof x.dl - strlen(x.dl), "%s%.10g", k ? ", " : "", x.d[k]);
  x.dnames = rational == 2 ? "k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4" : rational ? "k1 k2 p1 p2 k3 k4 k5 k6" : "k1 k2 p1 p2 k3";
  x.to_hand = x.info.mount == ACAL_MOUNT_EYE_TO_HAND;
  x.parent = x.to_hand ? base : ee;
  x.child = cam;
  acal_real q[4];
  acal_rot_to_quat(r.R_cg, q);
  for (int k = 0; k < 4; k++) x.q[k] = (double)q[k];
  for (int k = 0; k < 3; k++) x.t_m[k] = (double)r.t_cg[k] / 1000;
  x.has_sigma = (x.info.sigma_have & (1u << ACAL_P_FX)) != 0;
  x.has_cov = x.info.transform_cov;
  for (int a = 0; a < 6 && x.has_cov; a++)
    for (int b = 0; b < 6; b++) x.cov[6 * a + b] = (double)r.cov_global[tool_transform_param(a) * ACAL_NUM_GLOBAL + tool_transform_param(b)];
  FILE *f = out ? fopen(out, "w") : stdout;
  if (!f) { perror(out); return 2; }
  formats[fi].write(f, &x);
  if (out && fclose(f)) { perror(out); return 2; }
  if (grid) {
    FILE *g = fopen(grid, "w");
    if (!g) { perror(grid); return 2; }
    for (int i = 0; i < 41; i++)
      for (int j = 0; j < 41; j++) {
        double u = (w - 1) * (double)i / 40, v = (h - 1) * (double)j / 40;
        acal_real ub, vb;
        acal_compensate(c, (acal_real)u, (acal_real)v, &ub, &vb, 0);
        fprintf(g, "%.6f %.6f %.12g %.12g\n", u, v, (double)ub / c->fx, (double)vb / c->fy);
      }
    if (fclose(g)) { perror(grid); return 2; }
  }
  if (project) { /* activecal's pixel of each point at station 0, for checks against OpenCV */
    FILE *g = fopen(project, "w");
    if (!g) { perror(project); return 2; }
    acal_real I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, z[3] = {0, 0, 0}, u, v;
    acal_station_frame s0;
    acal_station_frame_make(I, z, I, z, &s0);
    for (int i = 0; i < r.num_points; i++)
      if (isfinite((double)r.X[i][0]) && !acal_project_pixel(c, &s0, r.X[i], &u, &v))
        fprintf(g, "%.17g %.17g %.17g %.17g %.17g\n", (double)r.X[i][0], (double)r.X[i][1], (double)r.X[i][2], (double)u, (double)v);
    if (fclose(g)) { perror(project); return 2; }
  }
  if (x.exact) fprintf(stderr, "%s: OpenCV's lens: the coefficients are the result's own\n", prog);
  else
  fprintf(stderr, "%s: OpenCV distortion fitted over %dx%d, largest difference %.4f px\n", prog, w, h, x.worst);
  return 0;
}
