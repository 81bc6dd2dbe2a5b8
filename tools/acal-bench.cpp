// acal-bench: time the reduction solver against a dense Eigen solve of the
// same normal equations, in one run, for N = 2, 20, 200, 1000 points on
// about 150 stations.
#include <Eigen/Dense>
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

static acal_problem P;
static acal_workspace WS;
static acal_result RES, TRUTH;

static const char *usage =
    "usage: acal-bench [--json FILE [--append]] [--points N,N,...] [--repeat R]\n"
    "Time a full calibration (closed-form start, refinement, covariance) and one\n"
    "iteration (normal equations + reduction (22)-(23)) on the simulated cell\n"
    "(large motion set, about 150 stations, M1 data, 0.5 px), beside a dense\n"
    "Eigen LDLT solve of the same normal equations in the same run.\n"
    "  --json FILE   write the figures as a JSON list (solver, N, M,\n"
    "                seconds_per_solve, iterations, final_cost)\n"
    "  --append      add to the list already in FILE\n"
    "  --points L    comma-separated point counts (default 2,20,200,1000)\n"
    "  --repeat R    minimum timed repetitions (default 3)\n";

static double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Row { std::string solver; int N, M; double sec; int it; double cost; };

int main(int argc, char **argv) {
  const char *json = nullptr;
  bool append = false;
  std::vector<int> Ns = {2, 20, 200, 1000};
  int repeat = 3;
  for (int k = 1; k < argc; k++) {
    std::string a = argv[k];
    if (a == "-h" || a == "--help") { std::fputs(usage, stdout); return 0; }
    else if (a == "--json" && k + 1 < argc) json = argv[++k];
    else if (a == "--append") append = true;
    else if (a == "--repeat" && k + 1 < argc) repeat = std::atoi(argv[++k]);
    else if (a == "--points" && k + 1 < argc) {
      Ns.clear();
      for (char *s = std::strtok(argv[++k], ","); s; s = std::strtok(nullptr, ",")) Ns.push_back(std::atoi(s));
    } else { std::fprintf(stderr, "acal-bench: bad argument '%s'\n%s", argv[k], usage); return 2; }
  }
  const char *prec = ACAL_REAL_IS_FLOAT ? "float" : "double";
  std::vector<Row> rows;
  std::printf("activecal benchmark (%s build, ACAL_MAX_POINTS %d)\n", prec, ACAL_MAX_POINTS);
  std::printf("%5s %4s %7s %11s %4s %11s %11s %11s %11s %9s %12s\n", "N", "M", "obs", "calib [ms]", "it",
              "accum [ms]", "reduce [ms]", "iter/N [us]", "dense [ms]", "dense/red", "final cost");
  for (int N : Ns) {
    if (N < 1 || N > ACAL_MAX_POINTS) { std::fprintf(stderr, "acal-bench: N=%d beyond ACAL_MAX_POINTS\n", N); return 2; }
    sim_config c;
    sim_config_default(&c);
    c.points = N;
    c.motions = SIM_LARGE;
    c.model = ACAL_MODEL_RADIAL;
    c.seed = 42;
    char err[200];
    if (sim_generate(&c, &P, &TRUTH, err, sizeof err)) { std::fprintf(stderr, "acal-bench: %s\n", err); return 2; }
    acal_options o;
    acal_options_default(&o);
    o.model = ACAL_MODEL_RADIAL;
    int stations = 0;
    for (int j = 0; j < P.num_stations; j++) stations += P.stations[j].has_pose;
    // full calibration
    int reps = 0;
    double t0 = now(), t1;
    do {
      if (acal_calibrate(&P, &o, &WS, &RES) != ACAL_OK) { std::fprintf(stderr, "acal-bench: calibration failed\n"); return 1; }
      reps++;
      t1 = now();
    } while (reps < repeat || t1 - t0 < 0.2);
    double calib = (t1 - t0) / reps;
    int iters = RES.summary.iterations;
    double cost = RES.summary.final_cost;
    // one iteration: accumulate the normal equations (15), then the reduction (22)-(23)
    acal_workspace_set_model(&WS, o.model);
    acal_real c0;
    reps = 0;
    t0 = now();
    do {
      acal_normal_equations(&P, &RES, &WS, &c0);
      reps++;
      t1 = now();
    } while (reps < repeat || t1 - t0 < 0.2);
    double accum = (t1 - t0) / reps;
    reps = 0;
    t0 = now();
    do {
      acal_reduce_solve(&P, &WS, (acal_real)1e-6);
      reps++;
      t1 = now();
    } while (reps < repeat || t1 - t0 < 0.2);
    double reduce = (t1 - t0) / reps;
    double iter = accum + reduce;
    // dense Eigen: the same system from the same blocks, then LDLT
    const int m = WS.m, n = m + 3 * N;
    Eigen::MatrixXd Nd(n, n);
    Eigen::VectorXd g(n), x;
    reps = 0;
    t0 = now();
    do {
      Nd.setZero();
      for (int a = 0; a < m; a++) {
        g(a) = WS.e0[a];
        for (int b = 0; b < m; b++) Nd(a, b) = WS.B0[a * m + b];
      }
      for (int i = 0; i < N; i++) {
        const acal_point_block &blk = WS.pt[i];
        for (int a = 0; a < 3; a++) {
          g(m + 3 * i + a) = blk.e[a];
          for (int b = 0; b < 3; b++) Nd(m + 3 * i + a, m + 3 * i + b) = blk.A[3 * a + b] * (a == b ? 1 + 1e-6 : 1);
          for (int b = 0; b < m; b++) Nd(m + 3 * i + a, b) = Nd(b, m + 3 * i + a) = blk.B[a * m + b];
        }
      }
      for (int a = 0; a < m; a++) Nd(a, a) *= 1 + 1e-6;
      x = Nd.ldlt().solve(g);
      reps++;
      t1 = now();
    } while (reps < 1 || (t1 - t0 < 0.2 && reps < repeat));
    double dense = (t1 - t0) / reps;
    double diff = 0, ref = 0;
    for (int a = 0; a < m; a++) { diff += std::pow(x(a) - WS.dx0[WS.active[a]], 2) * Nd(a, a); ref += x(a) * x(a) * Nd(a, a); }
    double per_n = iter / N * 1e6;
    std::printf("%5d %4d %7d %11.3f %4d %11.4f %11.4f %11.3f %11.3f %9.1f %12.6g  (steps agree to %.0e)\n", N,
                stations, (int)P.num_obs, calib * 1e3, iters, accum * 1e3, reduce * 1e3, per_n, dense * 1e3,
                dense / reduce, cost, std::sqrt(diff / (ref > 0 ? ref : 1)));
    rows.push_back({std::string("activecal-") + prec, N, stations, calib, iters, cost});
    rows.push_back({std::string("activecal-reduction-") + prec, N, stations, reduce, 1, c0});
    rows.push_back({std::string("eigen-dense-ldlt-") + prec, N, stations, dense, 1, c0});
  }
  std::printf("calib: start + refinement + covariance; accum: normal equations (15) of one iteration;\n"
              "reduce: their solution by (22)-(23); dense: the same equations as one dense matrix, Eigen LDLT;\n"
              "dense/red = dense / reduce in this run; iter/N flat = cost linear in N\n");
  if (json) {
    std::string old;
    if (append) {
      if (FILE *f = std::fopen(json, "r")) {
        char buf[4096];
        size_t k;
        while ((k = std::fread(buf, 1, sizeof buf, f)) > 0) old.append(buf, k);
        std::fclose(f);
      }
      size_t e = old.rfind(']');
      old = (e == std::string::npos) ? std::string() : old.substr(0, e);
      while (!old.empty() && (old.back() == '\n' || old.back() == ' ')) old.pop_back();
    }
    FILE *f = std::fopen(json, "w");
    if (!f) { std::perror(json); return 2; }
    bool first = old.empty() || old == "[";
    std::fputs(old.empty() ? "[" : old.c_str(), f);
    for (const Row &r : rows) {
      std::fprintf(f, "%s\n  {\"solver\": \"%s\", \"N\": %d, \"M\": %d, \"seconds_per_solve\": %.6g, \"iterations\": %d, \"final_cost\": %.10g}",
                   first ? "" : ",", r.solver.c_str(), r.N, r.M, r.sec, r.it, r.cost);
      first = false;
    }
    std::fputs("\n]\n", f);
    if (std::fclose(f)) { std::perror(json); return 2; }
  }
  return 0;
}
