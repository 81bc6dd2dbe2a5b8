/* SPDX-License-Identifier: Apache-2.0 */
/* acal-export: a calibration result in the forms other software reads. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"

static const char *usage =
  "usage: acal-export RESULT.json --format opencv|ros|json [--image WxH] [-o FILE]\n"
  "Write a calibration result for other software:\n"
  "  opencv  OpenCV FileStorage YAML: camera_matrix, distortion_coefficients\n"
  "          (k1 k2 p1 p2 k3), image size, and the hand-eye transform\n"
  "  ros     a ROS camera_info YAML (plumb_bob) and, in comments, the hand-eye\n"
  "          transform as a static transform (metres, quaternion)\n"
  "  json    the hand-eye transform as a 4x4 matrix, quaternion + translation\n"
  "          (mm and m), and the OpenCV camera\n"
  "activecal's model compensates MEASURED pixels (eqs. 9-10); OpenCV's distorts\n"
  "IDEAL ones.  The OpenCV coefficients are a least-squares fit of OpenCV's model to\n"
  "activecal's over a 41 x 41 grid of the whole image; the largest difference\n"
  "in pixels is reported (stderr and the file's comments).  A result of OpenCV's\n"
  "lens (acal-calibrate --lens opencv) is exported exactly, without a fit.\n"
  "  --rational    OpenCV's rational model (k1 k2 p1 p2 k3 k4 k5 k6; ROS\n"
  "                rational_polynomial)\n"
  "  --thin-prism  the rational model plus thin prism s1..s4 (12 coefficients,\n"
  "                cv::calibrateCamera's CALIB_THIN_PRISM_MODEL): the closest\n"
  "                fit where tangential distortion is strong\n"
  "  --image WxH   image size (default: the \"image\" of the result, else 640x480)\n"
  "  --grid FILE   also write activecal's compensation on the 41 x 41 grid:\n"
  "                lines \"u v x y\" (measured pixel, ideal normalised point)\n"
  "  --project FILE also write activecal's pixel of each result point at\n"
  "                station 0: lines \"X Y Z u v\" (point in <c0>, mm; pixel)\n"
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
 * five-coefficient fit.  Returns the largest difference, px. */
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
  for (int it = 0; it < 50; it++) {
    double A[144] = {0}, g[12] = {0}, cost = 0;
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

int main(int argc, char **argv) {
  const char *prog = "acal-export", *in = NULL, *fmt = NULL, *out = NULL, *grid = NULL, *project = NULL;
  int w = 0, h = 0, rational = 0;
  for (int k = 1; k < argc; k++) {
    const char *a = argv[k], *v = (k + 1 < argc) ? argv[k + 1] : NULL;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) { fputs(usage, stdout); return 0; }
    if (!strcmp(a, "--format") && v) { fmt = v; k++; }
    else if (!strcmp(a, "--rational")) rational = 1;
    else if (!strcmp(a, "--thin-prism")) rational = 2;
    else if ((!strcmp(a, "-o") || !strcmp(a, "--out")) && v) { out = v; k++; }
    else if (!strcmp(a, "--grid") && v) { grid = v; k++; }
    else if (!strcmp(a, "--project") && v) { project = v; k++; }
    else if (!strcmp(a, "--image") && v) {
      tool_arg_size(prog, a, v, 16, 65535, 65535, &w, &h);
      k++;
    } else if (a[0] == '-') { fprintf(stderr, "%s: unknown or incomplete option '%s' (see --help)\n", prog, a); return 2; }
    else if (!in) in = a;
    else { fprintf(stderr, "%s: one result file only\n", prog); return 2; }
  }
  if (!in || !fmt) { fputs(usage, stderr); return 2; }
  if (strcmp(fmt, "opencv") && strcmp(fmt, "ros") && strcmp(fmt, "json")) {
    fprintf(stderr, "%s: --format expects opencv, ros or json\n", prog); return 2;
  }
  int iw, ih;
  if (tool_read_result_json_image(in, &r, &iw, &ih)) return 2;
  if (!w) { w = iw > 0 ? iw : 640; h = ih > 0 ? ih : 480; }
  const acal_camera *c = &r.camera;
  double d[12];
  /* OpenCV's lens (acal-calibrate --lens opencv): its own coefficients, exact */
  const int exact = c->lens == ACAL_LENS_OPENCV;
  double worst = exact ? 0 : fit_opencv(c, w, h, d);
  int nd = rational == 2 ? 12 : rational ? 8 : 5;
  if (exact) {
    memset(d, 0, sizeof d);
    d[0] = (double)c->k1; d[1] = (double)c->k2; d[2] = (double)c->p1; d[3] = (double)c->p2; d[4] = (double)c->k3;
  } else if (worst >= 0 && rational) worst = fit_opencv_rational(c, w, h, d, nd);
  if (worst < 0) { fprintf(stderr, "%s: the distortion fit failed\n", prog); return 2; }
  char dl[400] = "";
  for (int k = 0; k < nd; k++) snprintf(dl + strlen(dl), sizeof dl - strlen(dl), "%s%.10g", k ? ", " : "", d[k]);
  const char *dnames = rational == 2 ? "k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4" : rational ? "k1 k2 p1 p2 k3 k4 k5 k6" : "k1 k2 p1 p2 k3";
  acal_real q[4];
  acal_rot_to_quat(r.R_cg, q);
  FILE *f = out ? fopen(out, "w") : stdout;
  if (!f) { perror(out); return 2; }
  const char *conv =
      "hand-eye: X_gripper = R X_camera + t (camera -> gripper/flange), t in mm; quaternion (w, x, y, z), Hamilton";
  if (!strcmp(fmt, "opencv")) {
    fprintf(f, "%%YAML:1.0\n---\n");
    fprintf(f, "# activecal result %s, model %s. Pixels: origin at the centre of the top-left pixel.\n", in, acal_model_name(r.model));
    if (exact) fprintf(f, "# distortion_coefficients (%s) are activecal's own, estimated in OpenCV's model: exact.\n# %s\n", dnames, conv);
    else {
    fprintf(f, "# distortion_coefficients (%s) are OpenCV's model fitted to activecal's over the whole\n", dnames);
    fprintf(f, "# %dx%d image; largest difference %.4f px.\n# %s\n", w, h, worst, conv);
    }
    fprintf(f, "image_width: %d\nimage_height: %d\n", w, h);
    fprintf(f, "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ %.10g, 0., %.10g, 0., %.10g, %.10g, 0., 0., 1. ]\n",
            (double)c->fx, (double)c->u0, (double)c->fy, (double)c->v0);
    fprintf(f, "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: %d\n   dt: d\n   data: [ %s ]\n", nd, dl);
    fprintf(f, "hand_eye_matrix: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n   data: [ ");
    for (int a = 0; a < 3; a++) fprintf(f, "%.12g, %.12g, %.12g, %.10g, ", (double)r.R_cg[3 * a], (double)r.R_cg[3 * a + 1], (double)r.R_cg[3 * a + 2], (double)r.t_cg[a]);
    fprintf(f, "0., 0., 0., 1. ]\n");
  } else if (!strcmp(fmt, "ros")) {
    fprintf(f, "# activecal result %s (ROS camera_info, %s); distortion fitted over the image, largest\n", in,
            rational ? "rational_polynomial" : "plumb_bob");
    fprintf(f, "# difference %.4f px.  %s\n", worst, conv);
    fprintf(f, "# static transform gripper -> camera (metres): x y z qx qy qz qw =\n#   %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n",
            (double)r.t_cg[0] / 1000, (double)r.t_cg[1] / 1000, (double)r.t_cg[2] / 1000, (double)q[1], (double)q[2], (double)q[3], (double)q[0]);
    fprintf(f, "image_width: %d\nimage_height: %d\ncamera_name: activecal\n", w, h);
    fprintf(f, "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [%.10g, 0, %.10g, 0, %.10g, %.10g, 0, 0, 1]\n", (double)c->fx, (double)c->u0, (double)c->fy, (double)c->v0);
    fprintf(f, "distortion_model: %s\ndistortion_coefficients:\n  rows: 1\n  cols: %d\n  data: [%s]\n",
            rational ? "rational_polynomial" : "plumb_bob", nd, dl);
    fprintf(f, "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n");
    fprintf(f, "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [%.10g, 0, %.10g, 0, 0, %.10g, %.10g, 0, 0, 0, 1, 0]\n", (double)c->fx, (double)c->u0, (double)c->fy, (double)c->v0);
  } else {
    fprintf(f, "{\n  \"comment\": \"%s\",\n  \"hand_eye\": {\"matrix_mm\": [", conv);
    for (int a = 0; a < 3; a++) fprintf(f, "[%.12g, %.12g, %.12g, %.10g], ", (double)r.R_cg[3 * a], (double)r.R_cg[3 * a + 1], (double)r.R_cg[3 * a + 2], (double)r.t_cg[a]);
    fprintf(f, "[0, 0, 0, 1]],\n    \"quaternion_wxyz\": [%.12g, %.12g, %.12g, %.12g],\n", (double)q[0], (double)q[1], (double)q[2], (double)q[3]);
    fprintf(f, "    \"translation_mm\": [%.10g, %.10g, %.10g], \"translation_m\": [%.10g, %.10g, %.10g]},\n",
            (double)r.t_cg[0], (double)r.t_cg[1], (double)r.t_cg[2], (double)r.t_cg[0] / 1000, (double)r.t_cg[1] / 1000, (double)r.t_cg[2] / 1000);
    fprintf(f, "  \"opencv\": {\"camera_matrix\": [[%.10g, 0, %.10g], [0, %.10g, %.10g], [0, 0, 1]], \"dist_coeffs\": [%s],\n",
            (double)c->fx, (double)c->u0, (double)c->fy, (double)c->v0, dl);
    fprintf(f, "             \"image\": [%d, %d], \"fit_max_error_px\": %.6g}\n}\n", w, h, worst);
  }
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
  if (exact) fprintf(stderr, "%s: OpenCV's lens: the coefficients are the result's own\n", prog);
  else
  fprintf(stderr, "%s: OpenCV distortion fitted over %dx%d, largest difference %.4f px\n", prog, w, h, worst);
  return 0;
}
