// SPDX-License-Identifier: Apache-2.0
// acal-opencv: OpenCV's target-based hand-eye calibration of a session with
// target lines, in activecal's protocol: its result JSON, and the same
// cross-validation (tools/xval.c) through the robot chain.
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
extern "C" {
#include "acal/acal.h"
#include "common.h"
}

static const char synopsis[] =
  "usage: acal-opencv SESSION [options]\n"
  "OpenCV's target-based calibration of a session whose points lie on a target\n"
  "(target/tpoint lines, docs/formats.md): cv::calibrateCamera on the stations'\n"
  "views of target 0 (OpenCV's lens k1 k2 p1 p2 k3), cv::calibrateHandEye on the\n"
  "robot poses and the target's poses in the camera, and the target's pose in the\n"
  "frame it is fixed in (the base for eye-in-hand, the flange for eye-to-hand),\n"
  "averaged over the stations.  Eye-to-hand is solved as OpenCV documents it:\n"
  "the dual problem with the inverted poses inv(T_bg), which gives camera -> base.\n";
enum { OPT_METHOD = 1, OPT_FIX_K3, OPT_CROSS_VALIDATE, OPT_JSON, OPT_OUT };
static const tool_opt options[] = {
  {"method", "M", OPT_METHOD, "park (default) | tsai | horaud | andreff | daniilidis:\ncv::calibrateHandEye's method"},
  {"fix-k3", NULL, OPT_FIX_K3, "k3 fixed at 0 (CALIB_FIX_K3): the model opencv-k1k2p1p2"},
  {"cross-validate", "K", OPT_CROSS_VALIDATE,
   "also calibrate K times (2 <= K <= stations), each time\nwithout one fold (station j in fold j mod K), and predict\nthe held-out stations' pixels through the robot chain\n(base <- target, robot pose, hand-eye, OpenCV's\nprojection); as acal-calibrate --cross-validate"},
  {"json", NULL, OPT_JSON, "print the result JSON (docs/formats.md) instead of text"},
  {"o|out", "FILE", OPT_OUT, "also write the result JSON to FILE"},
  TOOL_OPT_END};
static const char epilog[] =
  "The result JSON has OpenCV's lens (camera.lens), the transform and the target's\n"
  "points (no sigmas); the other tools read it.\n"
  "Exit status: 0 calibrated, 1 calibration failed, 2 bad input or arguments.\n";

static acal_problem problem, train;
static acal_result res;
static tool_xval xval;
static int station_of[ACAL_MAX_STATIONS];

// One calibration: the camera, the transform of the mount and the target's
// points in the frame they are fixed in.
struct fit {
  acal_camera cam;
  acal_real R[9], t[3];
  acal_real Xu[ACAL_MAX_POINTS][3];
  uint8_t known[ACAL_MAX_POINTS];
  double rms_px; // calibrateCamera's (2-D)
  int views;
};
static fit whole, fold;

// A 3x3 (cols 3) or 3x1 (cols 1) of a row-major array.
static cv::Mat to_mat(const acal_real *a, int cols) {
  cv::Mat M(3, cols, CV_64F);
  for (int k = 0; k < 3 * cols; k++) M.at<double>(k) = (double)a[k];
  return M;
}

// Calibrate p's stations (all of them, renumbered or not) with their views
// of target 0; "" or why it failed.
static std::string calibrate(const acal_problem &p, int method, int fix_k3, fit &f) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  std::vector<int> st;
  for (int j = 0; j < p.num_stations; j++) {
    if (!p.stations[j].has_pose) continue;
    std::vector<cv::Point3f> o;
    std::vector<cv::Point2f> m;
    for (int k = 0; k < p.num_obs; k++) {
      const acal_obs &b = p.obs[k];
      if (b.station != j || acal_point_target(&p, b.point) != 0) continue;
      const acal_real *x = p.tpoint[b.point];
      o.emplace_back((float)x[0], (float)x[1], (float)x[2]);
      m.emplace_back((float)b.u, (float)b.v);
    }
    if (o.size() < 6) continue; // a pose needs more than the minimum to be trusted
    obj.push_back(o); img.push_back(m); st.push_back(j);
  }
  if (st.size() < 3) return "fewer than 3 stations see 6 or more points of target 0";
  cv::Mat K, D;
  std::vector<cv::Mat> rv, tv;
  try {
    f.rms_px = cv::calibrateCamera(obj, img, cv::Size(p.width, p.height), K, D, rv, tv, fix_k3 ? cv::CALIB_FIX_K3 : 0);
    std::vector<cv::Mat> Rg, tg, Rt, tt;
    for (size_t v = 0; v < st.size(); v++) {
      acal_real Rb[9], tb[3], R[9], t[3];
      acal_problem_pose(&p, st[v], Rb, tb);
      if (p.mount == ACAL_MOUNT_EYE_TO_HAND) acal_pose_invert(Rb, tb, R, t); // the dual problem: inv(T_bg)
      else acal_pose_copy(Rb, tb, R, t);
      cv::Mat Rc;
      cv::Rodrigues(rv[v], Rc);
      Rg.push_back(to_mat(R, 3)); tg.push_back(to_mat(t, 1)); Rt.push_back(Rc); tt.push_back(tv[v]);
    }
    cv::Mat Rx, tx;
    cv::calibrateHandEye(Rg, tg, Rt, tt, Rx, tx, (cv::HandEyeCalibrationMethod)method);
    memset(&f.cam, 0, sizeof f.cam);
    f.cam.lens = ACAL_LENS_OPENCV;
    f.cam.fx = K.at<double>(0, 0); f.cam.fy = K.at<double>(1, 1);
    f.cam.u0 = K.at<double>(0, 2); f.cam.v0 = K.at<double>(1, 2);
    f.cam.k1 = D.at<double>(0); f.cam.k2 = D.at<double>(1); f.cam.p1 = D.at<double>(2);
    f.cam.p2 = D.at<double>(3); f.cam.k3 = D.at<double>(4);
    for (int k = 0; k < 9; k++) f.R[k] = Rx.at<double>(k);
    for (int k = 0; k < 3; k++) f.t[k] = tx.at<double>(k);
    // the target in the frame it is fixed in, per station: T_ut = T_bg T_gc T_ct
    // (eye-to-hand inv(T_bg) T_bc T_ct); rotations averaged by projecting their
    // sum on the rotations (SVD), translations by their mean
    cv::Mat S = cv::Mat::zeros(3, 3, CV_64F), m = cv::Mat::zeros(3, 1, CV_64F);
    for (size_t v = 0; v < st.size(); v++) {
      cv::Mat Ru = Rg[v] * Rx * Rt[v], tu = Rg[v] * (Rx * tt[v] + tx) + tg[v];
      S += Ru; m += tu;
    }
    cv::Mat w, U, Vt;
    cv::SVD::compute(S, w, U, Vt);
    cv::Mat Ra = U * Vt;
    if (cv::determinant(Ra) < 0) { cv::Mat d = cv::Mat::eye(3, 3, CV_64F); d.at<double>(2, 2) = -1; Ra = U * d * Vt; }
    m /= (double)st.size();
    memset(f.known, 0, sizeof f.known);
    for (int i = 0; i < p.num_points; i++) {
      if (acal_point_target(&p, i) != 0) continue;
      cv::Mat x = (cv::Mat_<double>(3, 1) << p.tpoint[i][0], p.tpoint[i][1], p.tpoint[i][2]), X = Ra * x + m;
      for (int k = 0; k < 3; k++) f.Xu[i][k] = X.at<double>(k);
      f.known[i] = 1;
    }
  } catch (const cv::Exception &e) {
    return e.what();
  }
  f.views = (int)st.size();
  return "";
}

static int method_of(const char *prog, const char *v) {
  static const char *names[] = {"tsai", "park", "horaud", "andreff", "daniilidis"};
  static const int ids[] = {cv::CALIB_HAND_EYE_TSAI, cv::CALIB_HAND_EYE_PARK, cv::CALIB_HAND_EYE_HORAUD,
                            cv::CALIB_HAND_EYE_ANDREFF, cv::CALIB_HAND_EYE_DANIILIDIS};
  for (int k = 0; k < 5; k++) if (!strcmp(v, names[k])) return ids[k];
  fprintf(stderr, "%s: --method expects tsai, park, horaud, andreff or daniilidis, not '%s'\n", prog, v);
  exit(2);
}

int main(int argc, char **argv) {
  const char *prog = "acal-opencv", *session = NULL, *out = NULL, *method_name = "park";
  int method = cv::CALIB_HAND_EYE_PARK, fix_k3 = 0, folds = 0, json = 0;
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *a = args.given, *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL:
      if (session) { fprintf(stderr, "%s: one session file only (see --help)\n", prog); return 2; }
      session = v;
      break;
    case OPT_METHOD: method = method_of(prog, v); method_name = v; break;
    case OPT_FIX_K3: fix_k3 = 1; break;
    case OPT_CROSS_VALIDATE: folds = (int)tool_arg_long(prog, a, v, 2, ACAL_MAX_STATIONS); break;
    case OPT_JSON: json = 1; break;
    case OPT_OUT: out = v; break;
    }
  }
  if (!session) { fprintf(stderr, "%s: no session file given\n", prog); tool_print_help(stderr, &args); return 2; }
  if (tool_load_session(session, &problem)) return 2;
  int on_target = 0;
  for (int i = 0; i < problem.num_points; i++) on_target += acal_point_target(&problem, i) == 0;
  if (!on_target) {
    fprintf(stderr, "%s: %s: no point on target 0 (target and tpoint lines, docs/formats.md)\n", prog, session);
    return 2;
  }
  if (folds && tool_xval_check_folds(prog, session, &problem, folds)) return 2;
  std::string why = calibrate(problem, method, fix_k3, whole);
  if (!why.empty()) { fprintf(stderr, "%s: %s: calibration failed: %s\n", prog, session, why.c_str()); return 1; }
  if (folds) {
    static uint8_t keep[ACAL_MAX_STATIONS];
    tool_xval_init(&xval, folds);
    for (int k = 0; k < folds; k++) {
      for (int j = 0; j < problem.num_stations; j++) keep[j] = tool_xval_fold(j, folds) != k;
      acal_status st = tool_problem_stations(&problem, keep, &train, station_of);
      if (st) { tool_xval_fail(&xval, k, acal_strerror(st)); continue; }
      std::string w = calibrate(train, method, fix_k3, fold);
      if (!w.empty()) { tool_xval_fail(&xval, k, w.c_str()); continue; }
      for (int j = 0; j < problem.num_stations; j++)
        if (!keep[j]) tool_xval_add_station(&xval, &problem, j, k, &fold.cam, fold.R, fold.t, fold.Xu, fold.known);
    }
    tool_xval_finish(&xval);
  }
  // the result: OpenCV's lens, the transform, the points in <c0> (station 0's
  // camera frame, as activecal's results have them)
  res.model = fix_k3 ? ACAL_MODEL_CV_P : ACAL_MODEL_CV_K3;
  res.camera = whole.cam;
  memcpy(res.R_cg, whole.R, sizeof res.R_cg);
  memcpy(res.t_cg, whole.t, sizeof res.t_cg);
  acal_rot_to_rpy(res.R_cg, res.rpy);
  res.num_points = problem.num_points;
  for (int i = 0; i < problem.num_points; i++) {
    if (!whole.known[i]) { res.X[i][0] = res.X[i][1] = res.X[i][2] = NAN; continue; }
    tool_point_camera(problem.mount, res.R_cg, res.t_cg, whole.Xu[i], problem.R_bg0, problem.t_bg0, res.X[i]);
  }
  const tool_xval *xv = folds ? &xval : NULL;
  if (out) {
    FILE *f = fopen(out, "w");
    if (!f) { perror(out); return 2; }
    tool_write_result_json_xval(f, &res, &problem, NULL, NULL, 0, NULL, xv);
    if (fclose(f)) { perror(out); return 2; }
  }
  if (json) { tool_write_result_json_xval(stdout, &res, &problem, NULL, NULL, 0, NULL, xv); return 0; }
  const int to_hand = problem.mount == ACAL_MOUNT_EYE_TO_HAND;
  printf("OpenCV %s: %s, calibrateCamera on %d views (%s), rms %.4f px (2-D, per view), calibrateHandEye %s%s\n",
         CV_VERSION, session, whole.views, fix_k3 ? "k3 fixed" : "k1 k2 p1 p2 k3", whole.rms_px, method_name,
         to_hand ? " on the inverted poses (eye-to-hand)" : "");
  const acal_camera &c = whole.cam;
  printf("camera\n  fx %.4f  fy %.4f  u0 %.4f  v0 %.4f px\n  k1 %.6g  k2 %.6g  p1 %.6g  p2 %.6g  k3 %.6g\n", (double)c.fx,
         (double)c.fy, (double)c.u0, (double)c.v0, (double)c.k1, (double)c.k2, (double)c.p1, (double)c.p2, (double)c.k3);
  printf(to_hand ? "camera -> base (X_b = R X_c + t)\n" : "hand-eye (X_g = R_cg X_c + t_cg)\n");
  for (int a = 0; a < 3; a++)
    printf("  %10.6f %10.6f %10.6f   t %10.4f mm\n", (double)res.R_cg[3 * a], (double)res.R_cg[3 * a + 1],
           (double)res.R_cg[3 * a + 2], (double)res.t_cg[a]);
  printf("  rpy %.5f %.5f %.5f deg\n", (double)res.rpy[0] * ACAL_RAD2DEG, (double)res.rpy[1] * ACAL_RAD2DEG,
         (double)res.rpy[2] * ACAL_RAD2DEG);
  if (xv) tool_xval_print(stdout, xv);
  return 0;
}
