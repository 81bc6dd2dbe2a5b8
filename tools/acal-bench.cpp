// acal-bench: speed of the reduction solver, in one run.
//  1. Per iteration: accumulating the normal equations (15) and solving them by
//     the reduction (22)-(23), beside a dense Eigen LDLT solve of the same
//     equations; N = 2, 20, 200, 1000 points on about 150 stations.
//  2. Whole refinements from the same closed-form start with the same stopping
//     rule: activecal double and float, Ceres Solver (DENSE_SCHUR, SPARSE_SCHUR)
//     and a dense Eigen Levenberg-Marquardt; time, iterations, final cost and
//     the ratio of each to activecal double.
#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
    "usage: acal-bench [--json FILE] [--points N,N,...] [--seconds S] [--no-dense-lm]\n"
    "Benchmark on the simulated cell (large motion set, about 150 stations, M1 data,\n"
    "radial model, 0.5 px): (1) one iteration, the reduction against a dense Eigen\n"
    "LDLT of the same normal equations; (2) whole refinements from the same start:\n"
    "activecal double and float, Ceres DENSE_SCHUR and SPARSE_SCHUR, dense Eigen LM.\n"
    "Every timing repeats for at least S seconds (default 0.3).\n"
    "  --json FILE     write all figures as a JSON list (solver, N, M,\n"
    "                  seconds_per_solve, iterations, final_cost)\n"
    "  --points L      comma-separated point counts (default 2,20,200,1000)\n"
    "  --no-dense-lm   skip the dense Eigen LM (slow at N = 1000)\n";

static double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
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

static double ceres_solve(ceres::LinearSolverType type, const Params &start, int N, double min_seconds, int *iters,
                          double *cost) {
  Params p = start;
  ceres::Problem::Options po;
  ceres::Problem problem(po);
  for (int k = 0; k < P.num_obs; k++) {
    const acal_obs &o = P.obs[k];
    Residual *f = new Residual;
    f->u = o.u; f->v = o.v;
    for (int a = 0; a < 9; a++) f->Rg[a] = P.stations[o.station].R_g0j[a];
    for (int a = 0; a < 3; a++) f->tg[a] = P.stations[o.station].t_g0j[a];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 2, 7, 3, 3, 3>(f), nullptr, p.cam, p.aa, p.t,
                             &p.X[3 * o.point]);
  }
  problem.SetManifold(p.cam, new ceres::SubsetManifold(7, {5, 6}));  // radial model: p1 = p2 = 0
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
  ceres::Solver::Summary sum;
  int reps = 0;
  double total = 0;
  do {
    std::memcpy(p.cam, start.cam, sizeof p.cam);
    std::memcpy(p.aa, start.aa, sizeof p.aa);
    std::memcpy(p.t, start.t, sizeof p.t);
    p.X = start.X;  // same storage size: the blocks' addresses stay valid
    double t0 = now();
    ceres::Solve(so, &problem, &sum);
    total += now() - t0;
    reps++;
  } while (reps < 2 || total < min_seconds);
  *iters = (int)sum.iterations.size() - 1;
  *cost = 2 * sum.final_cost;  // Ceres minimises half the sum of squares
  return total / reps;
}

// Dense Levenberg-Marquardt on the same accumulated normal equations, solved
// as one dense matrix by Eigen's LDLT; same damping and stopping rule.
static double dense_lm(const acal_result &start, int N, const acal_options &o, double min_seconds, int *iters, double *cost) {
  acal_workspace_set_model(&WS, o.model);
  const int m = WS.m, n = m + 3 * N;
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd g(n), x;
  int reps = 0, it = 0;
  double total = 0, c = 0;
  do {
    RES = start;
    double t0 = now();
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
        RES = trial;
        c = cn;
        lambda *= 1.0 / 3;
        nu = 2;
        if (converged) break;
      } else {
        acal_normal_equations(&P, &RES, &WS, &cr);  // restore the blocks
        if (converged) break;
        lambda *= nu; nu *= 2;
      }
    }
    total += now() - t0;
    reps++;
  } while (total < min_seconds && reps < 50);
  *iters = it;
  *cost = c;
  return total / reps;
}

int main(int argc, char **argv) {
  const char *json = nullptr;
  std::vector<int> Ns = {2, 20, 200, 1000};
  double min_s = 0.3;
  bool dense_lm_on = true;
  for (int k = 1; k < argc; k++) {
    std::string a = argv[k];
    if (a == "-h" || a == "--help") { std::fputs(usage, stdout); return 0; }
    else if (a == "--json" && k + 1 < argc) json = argv[++k];
    else if (a == "--seconds" && k + 1 < argc) min_s = std::atof(argv[++k]);
    else if (a == "--no-dense-lm") dense_lm_on = false;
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
  std::vector<std::string> table2;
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
    // (1) per iteration, at the start
    acal_workspace_set_model(&WS, o.model);
    acal_real c0;
    int reps = 0;
    double t0 = now(), t1;
    do { acal_normal_equations(&P, &START, &WS, &c0); reps++; t1 = now(); } while (reps < 3 || t1 - t0 < min_s / 3);
    double accum = (t1 - t0) / reps;
    reps = 0; t0 = now();
    do { acal_reduce_solve(&P, &WS, (acal_real)1e-6); reps++; t1 = now(); } while (reps < 3 || t1 - t0 < min_s / 3);
    double reduce = (t1 - t0) / reps;
    const int m = WS.m, n = m + 3 * N;
    Eigen::MatrixXd Nd(n, n);
    Eigen::VectorXd g(n), x;
    reps = 0; t0 = now();
    do {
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
      reps++; t1 = now();
    } while (reps < 1 || (t1 - t0 < min_s / 3 && reps < 3));
    double dense = (t1 - t0) / reps;
    std::printf("%5d %4d %7d %11.4f %11.4f %11.3f %11.3f %9.1f\n", N, M, (int)P.num_obs, accum * 1e3, reduce * 1e3,
                (accum + reduce) / N * 1e6, dense * 1e3, dense / reduce);
    rows.push_back({"activecal-reduction-double", N, M, reduce, 1, c0});
    rows.push_back({"eigen-dense-ldlt-double", N, M, dense, 1, c0});
    // (2) whole refinements from the same start
    int it;
    double cost;
    reps = 0; t0 = now();
    do { RES = START; acal_refine(&P, &o, &WS, &RES); reps++; t1 = now(); } while (reps < 3 || t1 - t0 < min_s);
    double t_ac = (t1 - t0) / reps;
    char line[256];
    auto add = [&](const char *name, double sec, int iters, double fc) {
      rows.push_back({name, N, M, sec, iters, fc});
      std::snprintf(line, sizeof line, "%5d %4d %-22s %12.4f %6d %16.8g %9.1f", N, M, name, sec * 1e3, iters, fc, sec / t_ac);
      table2.push_back(line);
    };
    add("activecal-double", t_ac, RES.summary.iterations, RES.summary.final_cost);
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
    bench_session bs = {P.width, P.height, P.num_stations, P.num_obs, hp.data(), Rt.data(), os.data(), op.data(), uv.data()};
    bench_figures ff;
    if (bench_float_refine(&bs, ACAL_MODEL_RADIAL, min_s, 3, &ff) == 0) add("activecal-float", ff.seconds, ff.iterations, ff.final_cost);
    else std::printf("activecal-float: failed\n");
    Params ps;
    ps.from(START, N);
    double sec = ceres_solve(ceres::DENSE_SCHUR, ps, N, min_s, &it, &cost);
    add("ceres-dense-schur", sec, it, cost);
    sec = ceres_solve(ceres::SPARSE_SCHUR, ps, N, min_s, &it, &cost);
    add("ceres-sparse-schur", sec, it, cost);
    if (dense_lm_on) {
      sec = dense_lm(START, N, o, min_s, &it, &cost);
      add("eigen-dense-lm", sec, it, cost);
    }
  }
  std::printf("calib-free figures: accum = normal equations (15) of one iteration; reduce = their solution by\n"
              "(22)-(23); dense = the same equations as one dense matrix, Eigen LDLT; iter/N flat = linear in N\n\n");
  std::printf("(2) refinement from the same closed-form start, same stopping rule (step < 0.01 sigma)\n");
  std::printf("%5s %4s %-22s %12s %6s %16s %9s\n", "N", "M", "solver", "time [ms]", "iter", "final cost", "ratio");
  for (auto &l : table2) std::printf("%s\n", l.c_str());
  std::printf("ratio = time / activecal-double time for the same N; final costs are sums of squared\n"
              "residuals (px^2) and agree when the solvers reach the same minimum\n");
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
  return 0;
}
