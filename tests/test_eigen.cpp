/* SPDX-License-Identifier: Apache-2.0 */
// Eigen cross-check of the reduction solver: the same normal equations
// assembled densely from per-observation Jacobians and solved with LDLT give
// the same step, and the dense inverse gives the same covariance blocks
// (Gauss-Markov, station-clustered and with the robot's pose noise).
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <vector>
extern "C" {
#include "acal/acal.h"
#include "check.h"
#include "sim.h"
}

static acal_problem P;
static acal_workspace WS;
static acal_result RES, TRUTH;

typedef Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> Mat;
typedef Eigen::Matrix<double, Eigen::Dynamic, 1> Vec;

// Dense J and r at RES for the active globals then 3 per point.
static void dense_system(const acal_workspace &ws, Mat &J, Vec &r) {
  const int m = ws.m, N = P.num_points, cols = m + 3 * N;
  J = Mat::Zero(2 * P.num_obs, cols);
  r = Vec::Zero(2 * P.num_obs);
  for (int k = 0; k < P.num_obs; k++) {
    const acal_obs &o = P.obs[k];
    acal_station_frame f;
    acal_station_frame_make(RES.R_cg, RES.t_cg, P.stations[o.station].R_g0j, P.stations[o.station].t_g0j, &f);
    acal_real rr[2], Jg[2 * ACAL_NUM_GLOBAL], Jx[6];
    acal_residual(&RES.camera, &f, RES.X[o.point], o.u, o.v, rr, Jg, Jx);
    for (int a = 0; a < 2; a++) {
      r(2 * k + a) = rr[a];
      for (int c = 0; c < m; c++) J(2 * k + a, c) = Jg[a * ACAL_NUM_GLOBAL + ws.active[c]];
      for (int c = 0; c < 3; c++) J(2 * k + a, m + 3 * o.point + c) = Jx[3 * a + c];
    }
  }
}

static void setup(acal_model model) {
  sim_config c;
  sim_config_default(&c);
  c.points = 20;
  c.motions = SIM_LARGE;
  c.model = model;
  char err[200];
  CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim: %s", err);
}

static void test_step_matches_ldlt() {
  for (int model = 0; model < 3; model++) {
    setup((acal_model)model);
    acal_options o;
    acal_options_default(&o);
    o.model = (acal_model)model;
    CHECK(acal_initial_estimate(&P, &o, &WS, &RES) == ACAL_OK, "start");
    RES.model = o.model;
    acal_workspace_set_model(&WS, o.model);
    acal_real cost;
    CHECK(acal_normal_equations(&P, &RES, &WS, &cost) == ACAL_OK, "normal equations");
    for (double lambda : {0.0, 1e-3}) {
      CHECK(acal_reduce_solve(&P, &WS, (acal_real)lambda) == ACAL_OK, "reduce");
      Mat J; Vec r;
      dense_system(WS, J, r);
      Mat N = J.transpose() * J;
      Vec g = -J.transpose() * r;
      N.diagonal() *= 1 + lambda;
      // Jacobi scaling keeps the reference accurate too
      Vec d = N.diagonal().cwiseSqrt().cwiseInverse();
      Mat Ns = d.asDiagonal() * N * d.asDiagonal();
      Vec step = d.asDiagonal() * Ns.ldlt().solve(d.asDiagonal() * g);
      Vec red(step.size());
      for (int c = 0; c < WS.m; c++) red(c) = WS.dx0[WS.active[c]];
      for (int i = 0; i < P.num_points; i++)
        for (int c = 0; c < 3; c++) red(WS.m + 3 * i + c) = WS.dX[i][c];
      Vec D = N.diagonal().cwiseSqrt();
      double rel = (D.asDiagonal() * (red - step)).norm() / (D.asDiagonal() * step).norm();  // achieved 1.8e-13
      CHECK(rel <= 1e-11, "model %d lambda %g: step relative difference %.3g", model, lambda, rel);
      std::printf("    model %d lambda %g: reduction vs dense LDLT step, relative difference %.2e (m=%d, N=%d)\n",
                  model, lambda, rel, WS.m, (int)P.num_points);
      // the accumulated blocks are the dense ones
      double eB0 = 0;  // achieved 2.3e-15
      for (int a = 0; a < WS.m; a++)
        for (int b = 0; b < WS.m; b++)
          eB0 = std::fmax(eB0, std::fabs(WS.B0[a * WS.m + b] - N(a, b) / (a == b ? 1 + lambda : 1)) / std::sqrt(N(a, a) * N(b, b)));
      CHECK(eB0 <= 1e-13, "B0 differs from J^T J: %.3g", eB0);
    }
  }
}

static void test_covariance_matches_dense_inverse() {
  setup(ACAL_MODEL_FULL);
  acal_options o;
  acal_options_default(&o);
  CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_OK, "calibrate");
  Mat J; Vec r;
  dense_system(WS, J, r);
  Mat N = J.transpose() * J;
  Vec d = N.diagonal().cwiseSqrt().cwiseInverse();
  Mat Ns = d.asDiagonal() * N * d.asDiagonal();
  Mat Ninv = d.asDiagonal() * Ns.ldlt().solve(Mat::Identity(N.rows(), N.cols())) * d.asDiagonal();
  double s2 = r.squaredNorm() / (double)(r.size() - N.rows());
  // achieved 0
  CHECK(std::fabs(std::sqrt(s2) - RES.summary.sigma0_px) <= 1e-13 * std::sqrt(s2), "sigma0 %.12g vs %.12g", std::sqrt(s2), (double)RES.summary.sigma0_px);
  Mat C = s2 * Ninv;
  const int m = WS.m;
  double worst = 0;  // achieved 1.7e-12
  auto rel = [&](double a, int i, int j) {  // relative to the correlation scale
    return std::fabs(a - C(i, j)) / std::sqrt(C(i, i) * C(j, j));
  };
  for (int a = 0; a < m; a++)  // eq. (25)
    for (int b = 0; b < m; b++)
      worst = std::fmax(worst, rel(RES.cov_global[WS.active[a] * ACAL_NUM_GLOBAL + WS.active[b]], a, b));
  for (int i = 0; i < P.num_points; i++)  // eq. (26)
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) worst = std::fmax(worst, rel(RES.cov_X[i][3 * a + b], m + 3 * i + a, m + 3 * i + b));
  acal_real X[9], G[3 * ACAL_NUM_GLOBAL];
  CHECK(acal_covariance_points(&WS, &RES, 2, 7, X) == ACAL_OK, "eq. (27)");
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) worst = std::fmax(worst, rel(X[3 * a + b], m + 6 + a, m + 21 + b));
  CHECK(acal_covariance_point_global(&WS, &RES, 4, G) == ACAL_OK, "eq. (28)");
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < m; b++) worst = std::fmax(worst, rel(G[a * ACAL_NUM_GLOBAL + WS.active[b]], m + 12 + a, b));
  CHECK(worst <= 1e-10, "covariance blocks differ from the dense inverse by %.3g (correlation units)", worst);
  std::printf("    covariance blocks (24)-(28) vs dense inverse: worst difference %.2e in correlation units\n", worst);
}

// The station-clustered sandwich under Cauchy with 5% outliers, the
// observations shuffled: the same as the dense leverage-corrected M-estimator
// sandwich 1/kappa^2 N^-1 (sum_s sym(g_s g*_s^T)) N^-1 with N = J~^T J~, J~ and
// r~ the rows and residuals times sqrt(w), g_s = J~_s^T r~_s, g*_s = J~_s^T
// (I - H_ss)^-1 r~_s, H_ss = J~_s N^-1 J~_s^T the station's block of the hat
// matrix formed densely, and kappa = sum psi' / sum w.
static acal_problem Q;

static void test_station_clustered_matches_dense() {
  setup(ACAL_MODEL_FULL);
  sim_inject_outliers(&P, 0.05, 10, 50, 3, nullptr);
  char err[100];
  CHECK(sim_reorder_obs(&P, &Q, SIM_ORDER_SHUFFLED, 5, err, sizeof err) == 0, "reorder: %s", err);
  P = Q;
  acal_options o;
  acal_options_default(&o);
  o.loss = ACAL_LOSS_CAUCHY;
  o.station_robust_sigma = 1;
  CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_OK, "calibrate");
  Mat J; Vec r;
  dense_system(WS, J, r);
  const int m = WS.m, cols = (int)J.cols();
  const double c2 = std::pow((double)WS.loss_width * (double)WS.loss_sigma, 2);
  Mat N = Mat::Zero(cols, cols);
  double sum_w = 0, sum_h = 0;
  for (int k = 0; k < P.num_obs; k++) {
    double w = 1 / (1 + r.segment(2 * k, 2).squaredNorm() / c2);
    J.middleRows(2 * k, 2) *= std::sqrt(w);
    r.segment(2 * k, 2) *= std::sqrt(w);
    N += J.middleRows(2 * k, 2).transpose() * J.middleRows(2 * k, 2);
    sum_w += w;
    sum_h += w * w;  // tr(psi')/2 of Cauchy
  }
  Vec d = N.diagonal().cwiseSqrt().cwiseInverse();
  Mat Ns = d.asDiagonal() * N * d.asDiagonal();
  Mat Ninv = d.asDiagonal() * Ns.ldlt().solve(Mat::Identity(cols, cols)) * d.asDiagonal();
  Mat M = Mat::Zero(cols, cols), M0 = Mat::Zero(cols, cols);
  int G = 0;
  double lev = 0;
  for (int s = 0; s < P.num_stations; s++) {
    std::vector<int> rows;
    for (int k = 0; k < P.num_obs; k++)
      if (P.obs[k].station == s) { rows.push_back(2 * k); rows.push_back(2 * k + 1); }
    if (rows.empty()) continue;
    G++;
    const int n = (int)rows.size();
    Mat Js(n, cols); Vec rs(n);
    for (int a = 0; a < n; a++) { Js.row(a) = J.row(rows[a]); rs(a) = r(rows[a]); }
    Mat H = Js * Ninv * Js.transpose();
    lev = std::fmax(lev, H.diagonal().maxCoeff());
    Vec g1 = Js.transpose() * rs;
    Vec g3 = Js.transpose() * (Mat::Identity(n, n) - H).partialPivLu().solve(rs);
    M += (g1 * g3.transpose() + g3 * g1.transpose()) / 2;
    M0 += g1 * g1.transpose();
  }
  double kappa = sum_h / sum_w;
  Mat C = 1 / (kappa * kappa) * Ninv * M * Ninv;
  Mat C0 = (double)G / (G - 1) / (kappa * kappa) * Ninv * M0 * Ninv;  // the plain sandwich
  CHECK(WS.cluster_cr3 == 0 && WS.num_uncorrected == 0, "CR3 fallback %d, %d stations uncorrected", (int)WS.cluster_cr3,
        (int)WS.num_uncorrected);
  double plain = 0;
  for (int a = 0; a < cols; a++) plain = std::fmax(plain, std::fabs(C(a, a) / C0(a, a) - 1));
  CHECK(plain > 1e-3, "the leverage correction changes no variance by more than %.2g: not tested", plain);
  CHECK(WS.num_clusters == G, "clusters %d, dense %d", (int)WS.num_clusters, G);
  double worst = 0;
  auto rel = [&](double a, int i, int j) { return std::fabs(a - C(i, j)) / std::sqrt(C(i, i) * C(j, j)); };
  for (int a = 0; a < m; a++)
    for (int b = 0; b < m; b++)
      worst = std::fmax(worst, rel(RES.cov_global[WS.active[a] * ACAL_NUM_GLOBAL + WS.active[b]], a, b));
  int missing = 0;
  for (int i = 0; i < P.num_points; i++) {
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) worst = std::fmax(worst, rel(RES.cov_X[i][3 * a + b], m + 3 * i + a, m + 3 * i + b));
    missing += WS.pt[i].nobs < G;
  }
  CHECK(missing > 0, "every point seen at every station: the unseen stations' terms are not tested");
  CHECK(worst <= 1e-10, "station-clustered covariance differs from the dense sandwich by %.3g (correlation units)", worst);
  std::printf("    station-clustered covariance, Cauchy, 5%% outliers, shuffled, %d of %d points not seen at every station: "
              "worst difference from the dense sandwich %.2e in correlation units (largest leverage %.2f, largest change of a variance "
              "by the correction %.2f)\n", missing, (int)P.num_points, worst, lev, plain);
}

// The robot-noise covariance on the static-camera cell (eye-to-hand, the
// flange's pose errors act through the dual poses) against the dense model:
// G_s by central differences of the residuals in the flange pose error
// T_bg exp(t, w) (acal_station_frame_mount on the perturbed pose, as acal-sim
// applies its robot noise), the stations' corrections from r_s and from
// r*_s = (I - H_ss)^-1 r_s, the components from them, and N^-1 (sum_s
// J_s^T V_s J_s) N^-1.
static void test_robot_noise_matches_dense() {
  sim_config c;
  sim_config_static_camera(&c);
  c.robot_t_mm = 0.2;  // well above the image noise's share, so every component is positive
  c.robot_r_deg = 0.1;
  char err[200];
  CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim: %s", err);
  CHECK(sim_reorder_obs(&P, &Q, SIM_ORDER_SHUFFLED, 7, err, sizeof err) == 0, "reorder: %s", err);
  P = Q;
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_RADIAL;
  o.station_robust_sigma = ACAL_SIGMA_ROBOT_NOISE;
  CHECK(acal_calibrate(&P, &o, &WS, &RES) == ACAL_OK, "calibrate");
  Mat J; Vec r;
  dense_system(WS, J, r);
  const int cols = (int)J.cols(), m = WS.m;
  Mat N = J.transpose() * J;
  Vec d = N.diagonal().cwiseSqrt().cwiseInverse();
  Mat Ninv = d.asDiagonal() * (d.asDiagonal() * N * d.asDiagonal()).ldlt().solve(Mat::Identity(cols, cols)) * d.asDiagonal();
  std::vector<Mat> Nis;       // each station's (G^T G)^-1
  std::vector<Vec> xis, x1s;  // its corrections from the leave-out and from the plain residuals
  double rss = 0, nobs = 0;
  std::vector<Mat> Bt, Bw;  // J_s^T G_s, translation and rotation columns
  for (int s = 0; s < P.num_stations; s++) {
    std::vector<int> obs;
    for (int k = 0; k < P.num_obs; k++)
      if (P.obs[k].station == s) obs.push_back(k);
    if (obs.empty()) continue;
    const int n = 2 * (int)obs.size();
    Mat Js(n, cols), G(n, 6);
    Vec rs(n);
    acal_real R[9], t[3];
    acal_problem_pose(&P, s, R, t);
    for (int e = 0; e < 6; e++) {
      const double h = e < 3 ? 1e-4 : 1e-6;
      Vec rp[2];
      for (int sg = 0; sg < 2; sg++) {  // T_bg exp(+-h e_e): R Rn, t + R dn
        double x[6] = {0, 0, 0, 0, 0, 0};
        x[e] = sg ? -h : h;
        Eigen::Matrix3d Rn = Eigen::AngleAxisd(std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]),
                                               e < 3 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(x[3], x[4], x[5]).normalized())
                                 .toRotationMatrix();
        acal_real Rp[9], tp[3];
        for (int a = 0; a < 3; a++) {
          tp[a] = t[a];
          for (int b = 0; b < 3; b++) {
            double z = 0;
            for (int q = 0; q < 3; q++) z += (double)R[3 * a + q] * Rn(q, b);
            Rp[3 * a + b] = (acal_real)z;
            tp[a] += (acal_real)((double)R[3 * a + b] * x[b]);
          }
        }
        acal_station_frame f;
        acal_station_frame_mount(P.mount, RES.R_cg, RES.t_cg, P.R_bg0, P.t_bg0, Rp, tp, &f);
        rp[sg] = Vec(n);
        for (int q = 0; q < (int)obs.size(); q++) {
          acal_real rr[2];
          acal_residual(&RES.camera, &f, RES.X[P.obs[obs[q]].point], P.obs[obs[q]].u, P.obs[obs[q]].v, rr, nullptr, nullptr);
          rp[sg](2 * q) = rr[0];
          rp[sg](2 * q + 1) = rr[1];
        }
      }
      G.col(e) = (rp[0] - rp[1]) / (2 * h);
    }
    for (int q = 0; q < (int)obs.size(); q++)
      for (int a = 0; a < 2; a++) { Js.row(2 * q + a) = J.row(2 * obs[q] + a); rs(2 * q + a) = r(2 * obs[q] + a); }
    Mat H = Js * Ninv * Js.transpose();
    Vec rl = (Mat::Identity(n, n) - H).partialPivLu().solve(rs);
    Mat Ns = G.transpose() * G, Nsi = Ns.inverse();
    Vec x1 = -Nsi * (G.transpose() * rs);
    nobs += n;
    rss += rs.squaredNorm() + (G.transpose() * rs).dot(x1);
    Nis.push_back(Nsi);
    xis.push_back(-Nsi * (G.transpose() * rl));
    x1s.push_back(x1);
    Bt.push_back(Js.transpose() * G.leftCols(3));
    Bw.push_back(Js.transpose() * G.rightCols(3));
  }
  // the components as lib/covariance.c defines them: the image's from the
  // residuals left after each station's own correction, the flange's by the
  // weighted moments of xi . xi1, then four scoring steps without the
  // stations beyond chi2_6(0.999), and the score test at 0
  const int S = (int)Nis.size();
  Eigen::Vector3d x;
  x(0) = rss / (nobs - cols - 6.0 * S + 6);
  for (int k = 0; k < 2; k++) {  // the moments, each axis weighted by 1 / Ni_aa^2
    double mt = 0, tr = 0, wt = 0;
    for (int s = 0; s < S; s++)
      for (int a = 3 * k; a < 3 * k + 3; a++) {
        const double w = 1 / (Nis[s](a, a) * Nis[s](a, a));
        mt += w * xis[s](a) * x1s[s](a); tr += w * Nis[s](a, a); wt += w;
      }
    x(1 + k) = std::fmax(0, (mt - x(0) * tr) / wt);
  }
  Eigen::Vector2d U0 = Eigen::Vector2d::Zero(), I0 = Eigen::Vector2d::Zero();  // the score at 0, last step
  for (int it = 0; it < 4; it++) {
    Eigen::Matrix2d F = Eigen::Matrix2d::Zero();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    for (int s = 0; s < S; s++) {
      Mat V = x(0) * Nis[s];
      for (int a = 0; a < 6; a++) V(a, a) += x(1 + a / 3);
      Mat Vi = V.inverse();
      Vec u = Vi * xis[s], u1 = Vi * x1s[s];
      if (u.dot(x1s[s]) > 22.458) continue;
      for (int a = 0; a < 6; a++) {
        g(a / 3) += (u(a) * u1(a) - Vi(a, a)) / 2;
        for (int b = 0; b < 6; b++) F(a / 3, b / 3) += Vi(a, b) * Vi(a, b) / 2;
      }
      for (int k = 0; it == 3 && k < 2; k++) {
        Mat V0 = V;
        for (int a = 3 * k; a < 3 * k + 3; a++) V0(a, a) -= x(1 + k);
        Mat V0i = V0.inverse();
        Vec w = V0i * xis[s], w1 = V0i * x1s[s];
        for (int a = 3 * k; a < 3 * k + 3; a++) {
          U0(k) += (w(a) * w1(a) - V0i(a, a)) / 2;
          for (int b = 3 * k; b < 3 * k + 3; b++) I0(k) += V0i(a, b) * V0i(a, b) / 2;
        }
      }
    }
    Eigen::Vector2d step = F.ldlt().solve(g);
    for (int k = 0; k < 2; k++) x(1 + k) = std::fmax(0, x(1 + k) + step(k));
  }
  for (int k = 0; k < 2; k++)
    if (!(U0(k) > 1.645 * std::sqrt(I0(k)))) x(1 + k) = 0;
  CHECK(x.minCoeff() > 0, "a variance component is not positive (%g %g %g): the clamp is not tested here",
        x(0), x(1), x(2));
  double dpx = std::fabs(std::sqrt(x(0)) / (double)RES.summary.robot_sigma_px - 1);
  double dmm = std::fabs(std::sqrt(x(1)) / (double)RES.summary.robot_sigma_mm - 1);
  double ddeg = std::fabs(std::sqrt(x(2)) * 180 / M_PI / (double)RES.summary.robot_sigma_deg - 1);
  CHECK(dpx < 1e-7 && dmm < 1e-7 && ddeg < 1e-7, "components %.6g px %.6g mm %.6g deg, dense %.6g %.6g %.6g",
        (double)RES.summary.robot_sigma_px, (double)RES.summary.robot_sigma_mm, (double)RES.summary.robot_sigma_deg,
        std::sqrt(x(0)), std::sqrt(x(1)), std::sqrt(x(2)) * 180 / M_PI);
  Mat Mid = Mat::Zero(cols, cols);
  for (size_t s = 0; s < Bt.size(); s++) Mid += x(1) * Bt[s] * Bt[s].transpose() + x(2) * Bw[s] * Bw[s].transpose();
  Mat C = x(0) * Ninv + Ninv * Mid * Ninv;
  double worst = 0, robot = 0;
  auto rel = [&](double a, int i, int j) { return std::fabs(a - C(i, j)) / std::sqrt(C(i, i) * C(j, j)); };
  for (int a = 0; a < m; a++) {
    robot = std::fmax(robot, C(a, a) / (x(0) * Ninv(a, a)));
    for (int b = 0; b < m; b++) worst = std::fmax(worst, rel(RES.cov_global[WS.active[a] * ACAL_NUM_GLOBAL + WS.active[b]], a, b));
  }
  for (int i = 0; i < P.num_points; i++)
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) worst = std::fmax(worst, rel(RES.cov_X[i][3 * a + b], m + 3 * i + a, m + 3 * i + b));
  CHECK(robot > 1.5, "the robot term raises no global's variance above 1.5 times the image noise's (%.2f): not tested", robot);
  CHECK(worst <= 1e-7, "robot-noise covariance differs from the dense model by %.3g (correlation units)", worst);
  std::printf("    robot-noise covariance, static camera, shuffled: components %.4f px, %.4f mm, %.4f deg (dense %.2e, %.2e, %.2e "
              "relative); worst difference from the dense model %.2e in correlation units (robot term up to %.1fx a variance)\n",
              (double)RES.summary.robot_sigma_px, (double)RES.summary.robot_sigma_mm, (double)RES.summary.robot_sigma_deg, dpx, dmm,
              ddeg, worst, robot);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"step_matches_ldlt", test_step_matches_ldlt},
    {"covariance_matches_dense_inverse", test_covariance_matches_dense_inverse},
    {"station_clustered_matches_dense", test_station_clustered_matches_dense},
    {"robot_noise_matches_dense", test_robot_noise_matches_dense},
  };
  return run_tests("eigen-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
