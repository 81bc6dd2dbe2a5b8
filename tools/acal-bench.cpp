/* SPDX-License-Identifier: Apache-2.0 */
// acal-bench: speed of the reduction solver, in one run.
//  1. Per iteration: accumulating the normal equations (15) and solving them by
//     the reduction (22)-(23), beside a dense Eigen LDLT solve of the same
//     equations; N = 2, 20, 200, 1000 points on about 150 stations.
//  2. Whole refinements from the same closed-form start with the same stopping
//     rule: activecal double and float, Ceres Solver with automatic and with
//     analytic derivatives (DENSE_SCHUR, SPARSE_SCHUR, and DENSE_NORMAL_CHOLESKY
//     for the smallest problem) and a dense Eigen Levenberg-Marquardt; time,
//     iterations, final cost and the ratio of each to activecal double.
//  3. Ceres' own account of its time (Summary).
//  4. Checks: the analytic Jacobians against the automatic ones, and every
//     solver's final cost against activecal's.
// Times are CPU time of the process, the fastest of repeated runs: the
// machine is shared.
#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>
extern "C" {
#include "acal/acal.h"
#include "sim.h"
}
#include "bench_float.h"

static acal_problem P;
static acal_workspace WS;
static acal_result RES, START, TRUTH;

static const char *usage =
    "usage: acal-bench [--json FILE] [--points N,N,...] [--seconds S] [--no-dense-lm] [--no-autodiff]\n"
    "Benchmark on the simulated cell (large motion set, about 150 stations, M1 data,\n"
    "radial model, 0.5 px): (1) one iteration, the reduction against a dense Eigen\n"
    "LDLT of the same normal equations; (2) whole refinements from the same start:\n"
    "activecal double and float, Ceres DENSE_SCHUR and SPARSE_SCHUR with automatic\n"
    "and with analytic derivatives (and DENSE_NORMAL_CHOLESKY at N = 2), dense Eigen\n"
    "LM, all with the paper's compensated residual; activecal with the measured-pixel\n"
    "residual (its default) beside them, its time as a ratio; (3) Ceres' own time\n"
    "shares; (4) checks of Jacobians and final costs; (5) the next-best-station\n"
    "planner (N <= 20): its setup and 1 or 10 stations, as a ratio to the refinement;\n"
    "(6) the covariances at the optimum: Gauss-Markov, station-clustered, robot noise, as ratios.\n"
    "Every timing repeats for at least S seconds (default 0.3) and gives the fastest\n"
    "run (CPU time).\n"
    "  --json FILE     write all figures as a JSON list (solver, N, M,\n"
    "                  seconds_per_solve, iterations, final_cost)\n"
    "  --points L      comma-separated point counts (default 2,20,200,1000)\n"
    "  --no-dense-lm   skip the dense Eigen LM (slow at N = 1000)\n"
    "  --no-autodiff   skip Ceres with automatic differentiation (for profiling)\n"
    "Exit 1 if the analytic Jacobians differ from the automatic ones by more than\n"
    "1e-9 (relative) or a solver's final cost from activecal's by more than 1e-3 sigma^2.\n";

// CPU time of the process, not wall time: on a shared machine the other
// processes' load then does not count (every solver runs on this thread).
static double now() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

// The fastest of repeated runs of run() (setup() untimed before each), at
// least min_reps of them and for at least min_seconds, at most max_reps: the
// run least disturbed by the machine's other load.
template <class Setup, class Run>
static double fastest(Setup setup, Run run, double min_seconds, int min_reps, int max_reps = 1 << 30) {
  double best = INFINITY, t0 = now();
  int reps = 0;
  do {
    setup();
    double a = now();
    run();
    best = std::fmin(best, now() - a);
    reps++;
  } while (reps < min_reps || (now() - t0 < min_seconds && reps < max_reps));
  return best;
}

struct Row { std::string solver; int N, M; double sec; int it; double cost; };

// The measurement equations (8) with the compensation (9)-(10), for Ceres.
struct Residual {
  double u, v, Rg[9], tg[3];
  template <class T>
  bool operator()(const T *cam, const T *aa, const T *t, const T *X, T *r) const {
    T g0[3], gj[3], d[3], c[3], naa[3] = {-aa[0], -aa[1], -aa[2]};
    ceres::AngleAxisRotatePoint(aa, X, g0);  // X_g0 = R_cg X + t_cg
    for (int k = 0; k < 3; k++) g0[k] += t[k];
    for (int k = 0; k < 3; k++) gj[k] = Rg[3 * k] * g0[0] + Rg[3 * k + 1] * g0[1] + Rg[3 * k + 2] * g0[2] + tg[k];
    for (int k = 0; k < 3; k++) d[k] = gj[k] - t[k];
    ceres::AngleAxisRotatePoint(naa, d, c);  // X_cj = R_cg^T (X_gj - t_cg)
    T x = u - cam[0], y = v - cam[1], kk = cam[3] / cam[2], k2 = kk * kk;
    T r2 = k2 * x * x + y * y, rad = 1.0 + cam[4] * r2;
    T ub = x * rad + cam[5] * (3.0 * x * x + y * y / k2) + 2.0 * cam[6] * x * y;
    T vb = y * rad + 2.0 * cam[5] * x * y + cam[6] * (k2 * x * x + 3.0 * y * y);
    r[0] = ub - cam[2] * c[0] / c[2];
    r[1] = vb - cam[3] * c[1] / c[2];
    return true;
  }
};

// Parameters in one flat vector for the Ceres and dense solvers.
struct Params {
  double cam[7], aa[3], t[3];
  std::vector<double> X;
  void from(const acal_result &r, int N) {
    const acal_real *c = &r.camera.u0;
    for (int k = 0; k < 7; k++) cam[k] = c[k];
    acal_real w[3];
    acal_rot_to_axis_angle(r.R_cg, w);
    for (int k = 0; k < 3; k++) { aa[k] = w[k]; t[k] = r.t_cg[k]; }
    X.assign(3 * N, 0);
    for (int i = 0; i < N; i++) for (int k = 0; k < 3; k++) X[3 * i + k] = r.X[i][k];
  }
};

// The analytic variant: one SizedCostFunction per observation with the
// Jacobians of acal_residual_consts(), the station frames (7) made once per
// evaluation point for all residuals (Ceres' EvaluationCallback, the
// documented way to share work between residual blocks), and two parameter
// blocks: the 3-D point (eliminated by the Schur solvers) and the 11 globals
// u0 v0 fx fy k1, w (angle-axis of R_cg, as in the autodiff variant), t_cg.
enum { G_CAM = 0, G_W = 5, G_T = 8, G_SIZE = 11 };

// d R(w) / d w as a body increment: R(w + dw) = R(w) exp([Jr dw]x).
static void right_jacobian(const double w[3], double Jr[9]) {
  double th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2], a, b;
  if (th2 < 1e-8) { a = 0.5 - th2 / 24; b = 1.0 / 6 - th2 / 120; }
  else { double th = std::sqrt(th2); a = (1 - std::cos(th)) / th2; b = (th - std::sin(th)) / (th2 * th); }
  double K[9] = {0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0}, K2[9];
  acal_mat3_mul(K, K, K2);
  for (int k = 0; k < 9; k++) Jr[k] = (k % 4 == 0 ? 1.0 : 0.0) - a * K[k] + b * K2[k];
}

// What all residuals of one evaluation point share: the camera constants, the
// rotation's right Jacobian and the frame (7) of every station. Ceres writes
// the point into the parameter blocks (g) before it calls PrepareForEvaluation.
struct Frames : ceres::EvaluationCallback {
  const double *g = nullptr;  // the global block
  acal_camera cam{};
  acal_camera_consts q{};
  double Jr[9];
  std::vector<acal_station_frame> f;
  void PrepareForEvaluation(bool, bool new_point) override { if (new_point) make(); }
  void make() {
    cam.u0 = g[0]; cam.v0 = g[1]; cam.fx = g[2]; cam.fy = g[3]; cam.k1 = g[4]; cam.p1 = cam.p2 = 0;
    cam.residual = ACAL_RESIDUAL_COMPENSATED;  // as Residual
    acal_camera_consts_make(&cam, &q);
    double R[9];
    acal_rot_from_axis_angle(g + G_W, R);
    right_jacobian(g + G_W, Jr);
    f.resize(P.num_stations);
    for (int j = 0; j < P.num_stations; j++) acal_station_frame_make(R, g + G_T, P.stations[j].R_g0j, P.stations[j].t_g0j, &f[j]);
  }
};

struct AnalyticResidual : ceres::SizedCostFunction<2, G_SIZE, 3> {
  const Frames *F;
  int station;
  double u, v;
  AnalyticResidual(const Frames *F_, int s, double u_, double v_) : F(F_), station(s), u(u_), v(v_) {}
  // x[0], the globals, enters through F, made from the same values
  bool Evaluate(double const *const *x, double *r, double **J) const override {
    double Jg[2 * ACAL_NUM_GLOBAL];
    bool jg = J && J[0], jx = J && J[1];
    if (acal_residual_consts(&F->cam, &F->q, &F->f[station], x[1], u, v, r, jg ? Jg : nullptr, jx ? J[1] : nullptr))
      return false;
    if (!jg) return true;
    for (int rr = 0; rr < 2; rr++) {
      const double *a = Jg + ACAL_NUM_GLOBAL * rr;
      double *o = J[0] + G_SIZE * rr;
      for (int k = 0; k < 5; k++) o[G_CAM + k] = a[ACAL_P_U0 + k];
      for (int c = 0; c < 3; c++) {
        o[G_W + c] = a[ACAL_P_W1] * F->Jr[c] + a[ACAL_P_W2] * F->Jr[3 + c] + a[ACAL_P_W3] * F->Jr[6 + c];
        o[G_T + c] = a[ACAL_P_T1 + c];
      }
    }
    return true;
  }
};

static std::vector<double> globals_of(const Params &p) {
  std::vector<double> g(G_SIZE);
  for (int k = 0; k < 5; k++) g[G_CAM + k] = p.cam[k];
  for (int k = 0; k < 3; k++) { g[G_W + k] = p.aa[k]; g[G_T + k] = p.t[k]; }
  return g;
}

// Max over all observations and Jacobian entries of |analytic - autodiff|
// relative to the largest entry of its row, at the parameters p; *res_diff:
// max |analytic - autodiff| / (1 + |autodiff|) of the residuals.
static double jacobian_check(const Params &p, double *res_diff) {
  Params q = p;
  std::vector<double> g = globals_of(q);
  Frames F;
  F.g = g.data();
  F.make();
  double worst = 0, rworst = 0;
  for (int k = 0; k < P.num_obs; k++) {
    const acal_obs &o = P.obs[k];
    Residual *fr = new Residual;
    fr->u = o.u; fr->v = o.v;
    for (int a = 0; a < 9; a++) fr->Rg[a] = P.stations[o.station].R_g0j[a];
    for (int a = 0; a < 3; a++) fr->tg[a] = P.stations[o.station].t_g0j[a];
    ceres::AutoDiffCostFunction<Residual, 2, 7, 3, 3, 3> ad(fr);
    double *X = &q.X[3 * o.point];
    const double *pa[4] = {q.cam, q.aa, q.t, X};
    double ra[2], Jc[14], Jw[6], Jt[6], JX[6], *ja[4] = {Jc, Jw, Jt, JX};
    ad.Evaluate(pa, ra, ja);
    AnalyticResidual an(&F, o.station, o.u, o.v);
    const double *pn[2] = {g.data(), X};
    double rn[2], Jg[2 * G_SIZE], Jx[6], *jn[2] = {Jg, Jx};
    if (!an.Evaluate(pn, rn, jn)) return INFINITY;
    for (int rr = 0; rr < 2; rr++) {
      double aref[G_SIZE + 3], nref[G_SIZE + 3], big = 0;
      for (int c = 0; c < 5; c++) aref[G_CAM + c] = Jc[7 * rr + c];
      for (int c = 0; c < 3; c++) {
        aref[G_W + c] = Jw[3 * rr + c]; aref[G_T + c] = Jt[3 * rr + c]; aref[G_SIZE + c] = JX[3 * rr + c];
        nref[G_SIZE + c] = Jx[3 * rr + c];
      }
      for (int c = 0; c < G_SIZE; c++) nref[c] = Jg[G_SIZE * rr + c];
      for (int c = 0; c < G_SIZE + 3; c++) big = std::fmax(big, std::fabs(aref[c]));
      for (int c = 0; c < G_SIZE + 3; c++) worst = std::fmax(worst, std::fabs(nref[c] - aref[c]) / big);
      rworst = std::fmax(rworst, std::fabs(rn[rr] - ra[rr]) / (1 + std::fabs(ra[rr])));
    }
  }
  *res_diff = rworst;
  return worst;
}

// Where the time of the Ceres solves went (Ceres' Summary, summed).
struct CeresTimes { double pre, resid, jac, lin, total; int nres, njac; };

// One options set for every Ceres variant: our stopping rule, our initial
// damping, one thread, the points eliminated first (given, so that Ceres need
// not find the ordering itself).
static ceres::Solver::Options ceres_options(ceres::LinearSolverType type, int N, const std::vector<double *> &points,
                                            double *const *globals, int num_globals) {
  ceres::Solver::Options so;
  so.linear_solver_type = type;
  so.num_threads = 1;
  so.max_num_iterations = 50;
  so.logging_type = ceres::SILENT;
  // our stop: the step below 0.01 sigma, i.e. a cost decrease below 1e-4 cost / (n - m)
  double redundancy = 2.0 * P.num_obs - (11 + 3 * N);
  so.function_tolerance = 1e-4 / redundancy;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.initial_trust_region_radius = 1 / 1e-6;  // Ceres' mu = 1 / radius: acal's initial lambda
  // Jacobi scaling costs a pass over the Jacobian per iteration (6% of the
  // instructions of a solve at N = 20) and does not change the damped step;
  // the costs reached are the same without it. (LAPACK for the dense and
  // EIGEN_SPARSE for the sparse factorisation were no faster.)
  so.jacobi_scaling = false;
  if (type == ceres::DENSE_SCHUR || type == ceres::SPARSE_SCHUR) {
    auto ord = std::make_shared<ceres::ParameterBlockOrdering>();
    for (double *x : points) ord->AddElementToGroup(x, 0);
    for (int k = 0; k < num_globals; k++) ord->AddElementToGroup(globals[k], 1);
    so.linear_solver_ordering = ord;
  }
  return so;
}

template <class Reset>
static double ceres_time(const ceres::Solver::Options &so, ceres::Problem &problem, Reset reset, double min_seconds,
                         int *iters, double *cost, CeresTimes *ct) {
  ceres::Solver::Summary sum;
  CeresTimes t{};  // sums over the solves: one solve's wall-clock shares are noisy
  auto run = [&] {
    ceres::Solve(so, &problem, &sum);
    t.pre += sum.preprocessor_time_in_seconds;
    t.resid += sum.residual_evaluation_time_in_seconds;
    t.jac += sum.jacobian_evaluation_time_in_seconds;
    t.lin += sum.linear_solver_time_in_seconds;
    t.total += sum.total_time_in_seconds;
  };
  double best = fastest(reset, run, min_seconds, 3);
  t.nres = sum.num_residual_evaluations;
  t.njac = sum.num_jacobian_evaluations;
  if (ct) *ct = t;  // only shares are printed
  *iters = (int)sum.iterations.size() - 1;
  *cost = 2 * sum.final_cost;  // Ceres minimises half the sum of squares
  return best;
}

// Automatic differentiation of Residual: two angle-axis rotations per residual.
static double ceres_solve(ceres::LinearSolverType type, const Params &start, int N, double min_seconds, int *iters,
                          double *cost, CeresTimes *ct) {
  Params p = start;
  ceres::Problem problem;
  std::vector<double *> points;
  for (int i = 0; i < N; i++) points.push_back(&p.X[3 * i]);
  for (int k = 0; k < P.num_obs; k++) {
    const acal_obs &o = P.obs[k];
    Residual *f = new Residual;
    f->u = o.u; f->v = o.v;
    for (int a = 0; a < 9; a++) f->Rg[a] = P.stations[o.station].R_g0j[a];
    for (int a = 0; a < 3; a++) f->tg[a] = P.stations[o.station].t_g0j[a];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 2, 7, 3, 3, 3>(f), nullptr, p.cam, p.aa, p.t,
                             points[o.point]);
  }
  problem.SetManifold(p.cam, new ceres::SubsetManifold(7, {5, 6}));  // radial model: p1 = p2 = 0
  double *globals[3] = {p.cam, p.aa, p.t};
  ceres::Solver::Options so = ceres_options(type, N, points, globals, 3);
  auto reset = [&] {
    std::memcpy(p.cam, start.cam, sizeof p.cam);
    std::memcpy(p.aa, start.aa, sizeof p.aa);
    std::memcpy(p.t, start.t, sizeof p.t);
    p.X = start.X;  // same storage size: the blocks' addresses stay valid
  };
  return ceres_time(so, problem, reset, min_seconds, iters, cost, ct);
}

static double ceres_analytic(ceres::LinearSolverType type, const Params &start, int N, double min_seconds, int *iters,
                             double *cost, CeresTimes *ct) {
  const std::vector<double> g0 = globals_of(start);
  std::vector<double> g = g0, X = start.X;
  Frames F;
  F.g = g.data();
  ceres::Problem::Options po;
  po.evaluation_callback = &F;
  ceres::Problem problem(po);
  std::vector<double *> points;
  for (int i = 0; i < N; i++) points.push_back(&X[3 * i]);
  for (int k = 0; k < P.num_obs; k++) {
    const acal_obs &o = P.obs[k];
    problem.AddResidualBlock(new AnalyticResidual(&F, o.station, o.u, o.v), nullptr, g.data(), points[o.point]);
  }
  double *globals[1] = {g.data()};
  ceres::Solver::Options so = ceres_options(type, N, points, globals, 1);
  auto reset = [&] {  // in place: the blocks' addresses stay valid
    std::copy(g0.begin(), g0.end(), g.begin());
    std::copy(start.X.begin(), start.X.end(), X.begin());
  };
  return ceres_time(so, problem, reset, min_seconds, iters, cost, ct);
}

// Dense Levenberg-Marquardt on the same accumulated normal equations, solved
// as one dense matrix by Eigen's LDLT; same damping (acal_refine's Nielsen
// update) and stopping rule.
static double dense_lm(const acal_result &start, int N, const acal_options &o, double min_seconds, int *iters, double *cost) {
  acal_workspace_set_model(&WS, o.model);
  const int m = WS.m, n = m + 3 * N;
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd g(n), x;
  int it = 0;
  double c = 0;
  auto run = [&] {
    acal_real cr;
    acal_normal_equations(&P, &RES, &WS, &cr);
    c = cr;
    double lambda = 1e-6, nu = 2, redundancy = 2.0 * P.num_obs - n;
    for (it = 0; it < 50;) {
      A.setZero();
      for (int a = 0; a < m; a++) {
        g(a) = WS.e0[a];
        for (int b = 0; b < m; b++) A(a, b) = WS.B0[a * m + b];
      }
      for (int i = 0; i < N; i++)
        for (int a = 0; a < 3; a++) {
          g(m + 3 * i + a) = WS.pt[i].e[a];
          for (int b = 0; b < 3; b++) A(m + 3 * i + a, m + 3 * i + b) = WS.pt[i].A[3 * a + b];
          for (int b = 0; b < m; b++) A(m + 3 * i + a, b) = A(b, m + 3 * i + a) = WS.pt[i].B[a * m + b];
        }
      A.diagonal() *= 1 + lambda;
      x = A.ldlt().solve(g);
      it++;
      double pred = x.dot(g);
      acal_result trial = RES;
      for (int a = 0; a < m; a++) {
        int k = WS.active[a];
        if (k <= ACAL_P_P2) (&trial.camera.u0)[k] += x(a);
        else if (k >= ACAL_P_T1) trial.t_cg[k - ACAL_P_T1] += x(a);
      }
      acal_real w[3] = {0, 0, 0}, E[9];
      for (int a = 0; a < m; a++) if (WS.active[a] >= ACAL_P_W1 && WS.active[a] <= ACAL_P_W3) w[WS.active[a] - ACAL_P_W1] = x(a);
      acal_rot_from_axis_angle(w, E);
      acal_mat3_mul(RES.R_cg, E, trial.R_cg);
      for (int i = 0; i < N; i++) for (int k = 0; k < 3; k++) trial.X[i][k] += x(m + 3 * i + k);
      bool converged = pred <= 1e-4 * c / redundancy;
      acal_real cn;
      if (acal_normal_equations(&P, &trial, &WS, &cn) == ACAL_OK && cn < c) {
        double rho = (c - cn) / (2 * pred > 0 ? 2 * pred : 1), f = 1 - std::pow(2 * rho - 1, 3);
        lambda *= f > 1.0 / 3 ? f : 1.0 / 3;
        RES = trial;
        c = cn;
        nu = 2;
        if (converged) break;
      } else {
        acal_normal_equations(&P, &RES, &WS, &cr);  // restore the blocks
        if (converged) break;
        lambda *= nu; nu *= 2;
      }
    }
  };
  double best = fastest([&] { RES = start; }, run, min_seconds, 1, 50);
  *iters = it;
  *cost = c;
  return best;
}

int main(int argc, char **argv) {
  const char *json = nullptr;
  std::vector<int> Ns = {2, 20, 200, 1000};
  double min_s = 0.3;
  bool dense_lm_on = true, autodiff_on = true;
  for (int k = 1; k < argc; k++) {
    std::string a = argv[k];
    if (a == "-h" || a == "--help") { std::fputs(usage, stdout); return 0; }
    else if (a == "--json" && k + 1 < argc) json = argv[++k];
    else if (a == "--seconds" && k + 1 < argc) min_s = std::atof(argv[++k]);
    else if (a == "--no-dense-lm") dense_lm_on = false;
    else if (a == "--no-autodiff") autodiff_on = false;
    else if (a == "--points" && k + 1 < argc) {
      Ns.clear();
      for (char *s = std::strtok(argv[++k], ","); s; s = std::strtok(nullptr, ",")) Ns.push_back(std::atoi(s));
    } else { std::fprintf(stderr, "acal-bench: bad argument '%s'\n%s", argv[k], usage); return 2; }
  }
  std::vector<Row> rows;
  std::printf("activecal benchmark: double library (ACAL_MAX_POINTS %d) and float library in one process, 1 thread\n\n",
              ACAL_MAX_POINTS);
  std::printf("(1) one iteration\n%5s %4s %7s %11s %11s %11s %11s %9s\n", "N", "M", "obs", "accum [ms]", "reduce [ms]",
              "iter/N [us]", "dense [ms]", "dense/red");
  struct Case { int N, M; acal_result start; };
  std::vector<std::string> table2, times, checks, speed, planning, covs;
  bool failed = false;
  for (int N : Ns) {
    if (N < 1 || N > ACAL_MAX_POINTS) { std::fprintf(stderr, "acal-bench: N=%d beyond ACAL_MAX_POINTS\n", N); return 2; }
    sim_config c;
    sim_config_default(&c);
    c.points = N; c.motions = SIM_LARGE; c.model = ACAL_MODEL_RADIAL; c.seed = 42;
    char err[200];
    if (sim_generate(&c, &P, &TRUTH, err, sizeof err)) { std::fprintf(stderr, "acal-bench: %s\n", err); return 2; }
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_RADIAL;
    int M = 0;
    for (int j = 0; j < P.num_stations; j++) M += P.stations[j].has_pose;
    if (acal_initial_estimate(&P, &o, &WS, &START)) { std::fprintf(stderr, "acal-bench: start failed\n"); return 1; }
    // every row compared with Ceres solves the paper's compensated residual, the
    // one Residual and Frames implement; activecal's default residual (measured
    // pixels) is timed beside it as activecal-double-image
    o.residual = ACAL_RESIDUAL_COMPENSATED;
    START.camera.residual = ACAL_RESIDUAL_COMPENSATED;
    // (1) per iteration, at the start
    acal_workspace_set_model(&WS, o.model);
    acal_real c0;
    auto none = [] {};
    double accum = fastest(none, [&] { acal_normal_equations(&P, &START, &WS, &c0); }, min_s / 3, 3);
    double reduce = fastest(none, [&] { acal_reduce_solve(&P, &WS, (acal_real)1e-6); }, min_s / 3, 3);
    const int m = WS.m, n = m + 3 * N;
    Eigen::MatrixXd Nd(n, n);
    Eigen::VectorXd g(n), x;
    auto dense_solve = [&] {
      Nd.setZero();
      for (int a = 0; a < m; a++) { g(a) = WS.e0[a]; for (int b = 0; b < m; b++) Nd(a, b) = WS.B0[a * m + b]; }
      for (int i = 0; i < N; i++)
        for (int a = 0; a < 3; a++) {
          g(m + 3 * i + a) = WS.pt[i].e[a];
          for (int b = 0; b < 3; b++) Nd(m + 3 * i + a, m + 3 * i + b) = WS.pt[i].A[3 * a + b];
          for (int b = 0; b < m; b++) Nd(m + 3 * i + a, b) = Nd(b, m + 3 * i + a) = WS.pt[i].B[a * m + b];
        }
      Nd.diagonal() *= 1 + 1e-6;
      x = Nd.ldlt().solve(g);
    };
    double dense = fastest(none, dense_solve, min_s / 3, 1, 3);
    std::printf("%5d %4d %7d %11.4f %11.4f %11.3f %11.3f %9.1f\n", N, M, (int)P.num_obs, accum * 1e3, reduce * 1e3,
                (accum + reduce) / N * 1e6, dense * 1e3, dense / reduce);
    rows.push_back({"activecal-reduction-double", N, M, reduce, 1, c0});
    rows.push_back({"eigen-dense-ldlt-double", N, M, dense, 1, c0});
    // (2) whole refinements from the same start
    int it;
    double cost;
    double t_ac = fastest([] { RES = START; }, [&] { acal_refine(&P, &o, &WS, &RES); }, min_s, 3);
    char line[256];
    auto add = [&](const char *name, double sec, int iters, double fc) {
      rows.push_back({name, N, M, sec, iters, fc});
      std::snprintf(line, sizeof line, "%5d %4d %-22s %12.4f %6d %16.8g %9.1f", N, M, name, sec * 1e3, iters, fc, sec / t_ac);
      table2.push_back(line);
    };
    auto add_times = [&](const char *name, const CeresTimes &t) {
      double other = t.total - t.pre - t.resid - t.jac - t.lin;
      std::snprintf(line, sizeof line, "%5d %-27s %5d %5d %7.0f%% %7.0f%% %7.0f%% %7.0f%% %7.0f%%", N, name, t.nres, t.njac,
                    100 * t.pre / t.total, 100 * t.resid / t.total, 100 * t.jac / t.total, 100 * t.lin / t.total,
                    100 * other / t.total);
      times.push_back(line);
    };
    size_t first = rows.size();
    const double ac_cost = RES.summary.final_cost;  // RES is reused below
    add("activecal-double", t_ac, RES.summary.iterations, ac_cost);
    // (5) the next-best-station planner at this calibration (docs/planning.md):
    // its setup with one station, and ten stations, against the refinement
    if (N <= 20) {
      static acal_workspace pws;
      static acal_info_work iw;
      static acal_plan plan;
      acal_result cur = RES;
      cur.camera.residual = ACAL_RESIDUAL_IMAGE;  // the procedure's residual
      acal_plan_limits lim;
      acal_plan_limits_info_default(&lim, &P, &cur);
      acal_info_options io;
      acal_info_options_default(&io);
      for (int k : {1, 10}) {
        io.max_stations = k;
        acal_status pst = ACAL_OK;
        double t = fastest(none, [&] { pst = acal_plan_information(&P, &cur, &lim, &io, &pws, &iw, &plan); }, min_s / 3, 3);
        if (pst) { std::fprintf(stderr, "acal-bench: planning failed: %s\n", acal_strerror(pst)); failed = true; }
        std::snprintf(line, sizeof line, "%5d %4d %9d %7d %9d %12.3f %9.2f", N, M, k, (int)iw.candidates, (int)iw.bounded,
                      t * 1e3, t / t_ac);
        planning.push_back(line);
      }
    }
    {  // (6) the covariances at the optimum RES, each repeated on the same normal equations
      double t_gm = fastest(none, [&] { acal_covariance(&P, &WS, &RES); }, min_s / 3, 3);
      double t_cl = fastest(none, [&] { acal_covariance_station_robust(&P, &WS, &RES); }, min_s / 3, 3);
      double t_rn = fastest(none, [&] { acal_covariance_robot_noise(&P, &WS, &RES); }, min_s / 3, 3);
      rows.push_back({"covariance-gauss-markov-double", N, M, t_gm, 0, ac_cost});
      rows.push_back({"covariance-station-clustered-double", N, M, t_cl, 0, ac_cost});
      rows.push_back({"covariance-robot-noise-double", N, M, t_rn, 0, ac_cost});
      std::snprintf(line, sizeof line, "%5d %4d %7d %12.4f %12.4f %12.4f %9.2f %9.2f", N, M, (int)P.num_obs, t_gm * 1e3, t_cl * 1e3,
                    t_rn * 1e3, t_cl / t_gm, t_rn / t_cl);
      covs.push_back(line);
      acal_covariance(&P, &WS, &RES);  // RES as refined, with its Gauss-Markov covariance
    }
    std::vector<unsigned char> hp(P.num_stations);
    std::vector<double> Rt(12 * P.num_stations), uv(2 * P.num_obs);
    std::vector<int> os(P.num_obs), op(P.num_obs);
    for (int j = 0; j < P.num_stations; j++) {
      hp[j] = P.stations[j].has_pose;
      acal_real R[9], t[3];
      if (hp[j]) acal_problem_pose(&P, j, R, t);
      for (int k = 0; k < 12; k++) Rt[12 * j + k] = hp[j] ? (k < 9 ? R[k] : t[k - 9]) : 0;
    }
    for (int k = 0; k < P.num_obs; k++) { os[k] = P.obs[k].station; op[k] = P.obs[k].point; uv[2 * k] = P.obs[k].u; uv[2 * k + 1] = P.obs[k].v; }
    // the float library starts from the double start, rounded
    std::vector<double> st(19 + 3 * N);
    for (int k = 0; k < 7; k++) st[k] = (&START.camera.u0)[k];
    for (int k = 0; k < 9; k++) st[7 + k] = START.R_cg[k];
    for (int k = 0; k < 3; k++) st[16 + k] = START.t_cg[k];
    for (int i = 0; i < N; i++) for (int k = 0; k < 3; k++) st[19 + 3 * i + k] = START.X[i][k];
    bench_session bs = {P.width, P.height, P.num_stations, P.num_obs, hp.data(), Rt.data(), os.data(), op.data(), uv.data(),
                        st.data(), ACAL_RESIDUAL_COMPENSATED};
    bench_figures ff;
    if (bench_float_refine(&bs, ACAL_MODEL_RADIAL, min_s, 3, &ff) == 0) add("activecal-float", ff.seconds, ff.iterations, ff.final_cost);
    else std::printf("activecal-float: failed\n");
    Params ps;
    ps.from(START, N);
    double rdiff = 0, jdiff = jacobian_check(ps, &rdiff);
    bool jok = jdiff < 1e-9 && rdiff < 1e-9;
    std::snprintf(line, sizeof line, "%5d analytic against autodiff at the start: Jacobians %.1e, residuals %.1e%s", N, jdiff,
                  rdiff, jok ? "" : "  FAILED");
    checks.push_back(line);
    if (!jok) failed = true;
    CeresTimes ct;
    double sec;
    if (autodiff_on) {
      sec = ceres_solve(ceres::DENSE_SCHUR, ps, N, min_s, &it, &cost, &ct);
      add("ceres-dense-schur", sec, it, cost);
      add_times("ceres-dense-schur", ct);
      sec = ceres_solve(ceres::SPARSE_SCHUR, ps, N, min_s, &it, &cost, nullptr);
      add("ceres-sparse-schur", sec, it, cost);
    }
    sec = ceres_analytic(ceres::DENSE_SCHUR, ps, N, min_s, &it, &cost, &ct);
    add("ceres-analytic-dense-schur", sec, it, cost);
    add_times("ceres-analytic-dense-schur", ct);
    double best = sec;
    sec = ceres_analytic(ceres::SPARSE_SCHUR, ps, N, min_s, &it, &cost, &ct);
    add("ceres-analytic-sparse-schur", sec, it, cost);
    best = std::fmin(best, sec);
    if (3 * N + 11 <= 50) {  // the normal equations as one dense matrix: for small n the fastest
      sec = ceres_analytic(ceres::DENSE_NORMAL_CHOLESKY, ps, N, min_s, &it, &cost, &ct);
      add("ceres-analytic-dense-cholesky", sec, it, cost);
      best = std::fmin(best, sec);
    }
    std::snprintf(line, sizeof line, "%5d fastest Ceres analytic / activecal-double: %.1f", N, best / t_ac);
    speed.push_back(line);
    if (dense_lm_on) {
      sec = dense_lm(START, N, o, min_s, &it, &cost);
      add("eigen-dense-lm", sec, it, cost);
    }
    // every solver at the minimum activecal found: within 1e-3 sigma^2 (a
    // step of 0.03 sigma), or 1e-5 relative for the float build, whose cost
    // carries its rounding (about 1e-6 relative, see algorithm.md)
    double s2 = ac_cost / (2.0 * P.num_obs - (11 + 3 * N));
    size_t last = rows.size();
    for (size_t k = first; k < last; k++) {
      double d = std::fabs(rows[k].cost - ac_cost);
      bool ok = rows[k].solver == "activecal-float" ? d <= 1e-5 * ac_cost : d <= 1e-3 * s2;
      if (!ok) failed = true;
      std::snprintf(line, sizeof line, "%5d %-29s cost - activecal-double = %10.3g = %8.2g sigma^2%s", N, rows[k].solver.c_str(),
                    rows[k].cost - ac_cost, d / s2, ok ? "" : "  FAILED");
      checks.push_back(line);
    }
    // the measured-pixel residual (the library's default): its own cost, not
    // comparable with the compensated rows'; the time as a ratio
    {
      acal_options oi = o;
      oi.residual = ACAL_RESIDUAL_IMAGE;
      double t_im = fastest([] { RES = START; }, [&] { acal_refine(&P, &oi, &WS, &RES); }, min_s, 3);
      add("activecal-double-image", t_im, RES.summary.iterations, RES.summary.final_cost);
      bs.residual = ACAL_RESIDUAL_IMAGE;
      if (bench_float_refine(&bs, ACAL_MODEL_RADIAL, min_s, 3, &ff) == 0) add("activecal-float-image", ff.seconds, ff.iterations, ff.final_cost);
    }
  }
  std::printf("calib-free figures: accum = normal equations (15) of one iteration; reduce = their solution by\n"
              "(22)-(23); dense = the same equations as one dense matrix, Eigen LDLT; iter/N flat = linear in N\n\n");
  std::printf("(2) refinement from the same closed-form start, same stopping rule (step < 0.01 sigma)\n");
  std::printf("%5s %4s %-22s %12s %6s %16s %9s\n", "N", "M", "solver", "time [ms]", "iter", "final cost", "ratio");
  for (auto &l : table2) std::printf("%s\n", l.c_str());
  std::printf("ratio = time / activecal-double time for the same N; final costs are sums of squared\n"
              "residuals (px^2) and agree when the solvers reach the same minimum\n");
  for (auto &l : speed) std::printf("%s\n", l.c_str());
  std::printf("\n(3) where Ceres' time goes, from its Summary (wall-clock shares of its total): evaluations of\n"
              "the residuals alone (res) and with the Jacobian (jac), preprocessing (prep), linear solver (lin),\n"
              "the rest of the minimizer (other)\n");
  std::printf("%5s %-27s %5s %5s %8s %8s %8s %8s %8s\n", "N", "solver", "#res", "#jac", "prep", "res", "jac", "lin", "other");
  for (auto &l : times) std::printf("%s\n", l.c_str());
  std::printf("\n(4) checks: analytic Jacobians (max |analytic - autodiff| over every entry, relative to the\n"
              "largest entry of its row) and the final costs (sigma^2 = activecal's cost / (n - m))\n");
  for (auto &l : checks) std::printf("%s\n", l.c_str());
  std::printf("\n(5) next-best-station planning (acal_plan_information, double) at the refined calibration: its\n"
              "setup (the normal equations of the fullest model) and `picks` stations; candidates in the pool,\n"
              "skipped = scored by the bound only (over all picks); ratio = time / activecal-double refinement\n");
  std::printf("%5s %4s %9s %7s %9s %12s %9s\n", "N", "M", "picks", "pool", "skipped", "time [ms]", "ratio");
  for (auto &l : planning) std::printf("%s\n", l.c_str());
  std::printf("\n(6) covariances at the optimum (activecal double): Gauss-Markov (GM), station-clustered\n"
              "with the leverage correction (CL) and with the robot's pose noise modelled (RN), their ratios\n");
  std::printf("%5s %4s %7s %12s %12s %12s %9s %9s\n", "N", "M", "obs", "GM [ms]", "CL [ms]", "RN [ms]", "CL/GM", "RN/CL");
  for (auto &l : covs) std::printf("%s\n", l.c_str());
  if (json) {
    FILE *f = std::fopen(json, "w");
    if (!f) { std::perror(json); return 2; }
    std::fputs("[", f);
    for (size_t k = 0; k < rows.size(); k++)
      std::fprintf(f, "%s\n  {\"solver\": \"%s\", \"N\": %d, \"M\": %d, \"seconds_per_solve\": %.6g, \"iterations\": %d, \"final_cost\": %.10g}",
                   k ? "," : "", rows[k].solver.c_str(), rows[k].N, rows[k].M, rows[k].sec, rows[k].it, rows[k].cost);
    std::fputs("\n]\n", f);
    if (std::fclose(f)) { std::perror(json); return 2; }
  }
  if (failed) { std::fprintf(stderr, "acal-bench: a check failed (see (4))\n"); return 1; }
  return 0;
}
