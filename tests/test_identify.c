/* SPDX-License-Identifier: Apache-2.0 */
/* Model identification: the F quantile against independent values, and the
 * rate of correct identification on simulated data. */
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "sim.h"

static acal_problem P;
static acal_workspace WS;
static acal_result RES, TRUTH;

static void test_f_quantile_tables(void) {
  /* printed tables (3 or 4 digits) */
  static const struct { double p, d1, d2, q, tol; } t[] = {
    {0.99, 2, 60, 4.977, 5e-4}, {0.99, 3, 60, 4.126, 5e-4}, {0.99, 3, 120, 3.949, 5e-4},
    {0.95, 2, 10, 4.103, 5e-4}, {0.95, 1, 1, 161.45, 5e-3}, {0.99, 10, 10, 4.849, 5e-4},
  };
  for (size_t k = 0; k < sizeof t / sizeof t[0]; k++) {
    double q = acal_f_quantile((acal_real)t[k].p, (acal_real)t[k].d1, (acal_real)t[k].d2);
    CHECK(fabs(q - t[k].q) <= t[k].tol * t[k].q + 1e-3, "F_%.2f(%g, %g) = %.5f, table %.4f", t[k].p, t[k].d1, t[k].d2, q, t[k].q);
  }
  /* exact closed forms: F(2, d2) has cdf 1 - (1 + 2x/d2)^(-d2/2); achieved
   * relative 9.8e-14 double, 4.8e-5 float */
  for (int d2 = 1; d2 < 400; d2 += 37) {
    double p = 0.9, x = (pow(1 - p, -2.0 / d2) - 1) * d2 / 2;
    double q = acal_f_quantile((acal_real)p, 2, (acal_real)d2);
    CHECK(fabs(q - x) <= TOL(5e-12, 2e-3) * x, "F_0.9(2, %d) = %.10g, closed form %.10g", d2, q, x);
  }
  /* betai symmetry I_x(a,b) = 1 - I_{1-x}(b,a), and I_x(1,1) = x; achieved
   * 5.6e-17 double, 1.7e-7 float */
  CHECK_NEAR(acal_betai(1, 1, (acal_real)0.3), 0.3, TOL(5e-15, 5e-6), "I_x(1,1)");
  CHECK_NEAR(acal_betai((acal_real)2.5, 4, (acal_real)0.2) + acal_betai(4, (acal_real)2.5, (acal_real)0.8), 1, TOL(5e-15, 5e-6), "symmetry");
  CHECK(isnan((double)acal_f_quantile(0, 2, 3)) && isnan((double)acal_f_quantile((acal_real)0.5, -1, 3)), "invalid arguments give NaN");
}

/* Values computed independently by scipy.stats.f.ppf (Debian python3-scipy),
 * in a file named by ACAL_SCIPY_F (tests/test_identify.sh writes it). */
static void test_f_quantile_scipy(void) {
  const char *path = getenv("ACAL_SCIPY_F");
  CHECK(path != NULL, "ACAL_SCIPY_F not set: run through tests/test_identify.sh, which needs python3-scipy");
  if (!path) return;
  FILE *f = fopen(path, "r");
  CHECK(f != NULL, "cannot open %s", path);
  if (!f) return;
  double p, d1, d2, q;
  int n = 0;
  double worst = 0; /* achieved: 1.9e-11 double, 9.4e-3 float */
  while (fscanf(f, "%lf %lf %lf %lf", &p, &d1, &d2, &q) == 4) {
    double ours = acal_f_quantile((acal_real)p, (acal_real)d1, (acal_real)d2);
    double rel = fabs(ours - q) / q;
    if (rel > worst) worst = rel;
    CHECK(rel <= TOL(1e-9, 2e-2), "F_%g(%g, %g): %.10g, scipy %.10g", p, d1, d2, ours, q);
    n++;
  }
  fclose(f);
  CHECK(n >= 50, "only %d scipy values", n);
  printf("    %d quantiles against scipy, largest relative difference %.2e\n", n, worst);
}

/* Reduced Fig. 4: correct identification at 0.5 px (noise well within 20%
 * of the distortion: M1 6.6 px, M2 12.0 / 2.3 px at the image corner).  The
 * two points of the paper's cell reach the image edges but not the corners,
 * where the tangential terms live: M2 is tested with 20 points. */
static void test_identification_rate(void) {
  int runs = 30;
  for (int model = 0; model < 3; model++) {
    int correct = 0;
    for (int s = 0; s < runs; s++) {
      sim_config c;
      sim_config_default(&c);
      c.points = model == 2 ? 20 : 2;
      c.model = (acal_model)model;
      c.motions = SIM_LARGE;
      c.seed = 700 + (uint64_t)s;
      char err[100];
      CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim");
      acal_options o;
      acal_options_default(&o);
      acal_identification id;
      acal_status st = acal_identify(&P, &o, (acal_real)0.01, &WS, &RES, &id);
      CHECK(st == ACAL_OK, "identify: %s", acal_strerror(st));
      CHECK(RES.model == id.chosen, "result holds the chosen model");
      if (id.chosen == (acal_model)model) correct++;
      if (s == 0)
        printf("    M%d seed %d: F1 %.2f (crit %.3f), F2 %.2f (crit %.3f), dof %d -> %s\n", model, 700 + s, (double)id.F1,
               (double)id.F1_crit, (double)id.F2, (double)id.F2_crit, id.dof, acal_model_name(id.chosen));
    }
    printf("    M%d data, %d points, 0.5 px: %d of %d identified correctly\n", model, model == 2 ? 20 : 2, correct, runs);
    CHECK(correct >= runs * 9 / 10, "M%d: %d of %d correct", model, correct, runs);
  }
}

/* theta' V^-1 theta / q of the distortion terms [first, first + q) from the
 * raw covariance block, by cofactors in double (not the library's scaled
 * symmetric inverse) */
static double wald_ref(const acal_result *r, int first, int q) {
  const double th[3] = {(double)r->camera.k1, (double)r->camera.p1, (double)r->camera.p2};
  double V[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, z[3] = {0, 0, 0};
  for (int a = 0; a < q; a++) {
    z[a] = th[first + a];
    for (int d = 0; d < q; d++) V[a][d] = (double)r->cov_global[(ACAL_P_K1 + first + a) * ACAL_NUM_GLOBAL + ACAL_P_K1 + first + d];
  }
  double det = V[0][0] * (V[1][1] * V[2][2] - V[1][2] * V[2][1]) - V[0][1] * (V[1][0] * V[2][2] - V[1][2] * V[2][0]) +
               V[0][2] * (V[1][0] * V[2][1] - V[1][1] * V[2][0]);
  double I[3][3];
  for (int a = 0; a < 3; a++)
    for (int d = 0; d < 3; d++) {
      int r0 = (d + 1) % 3, r1 = (d + 2) % 3, c0 = (a + 1) % 3, c1 = (a + 2) % 3;
      I[a][d] = (V[r0][c0] * V[r1][c1] - V[r0][c1] * V[r1][c0]) / det;
    }
  double w = 0;
  for (int a = 0; a < q; a++)
    for (int d = 0; d < q; d++) w += z[a] * I[a][d] * z[d];
  return w / q;
}

/* Robot noise (the paper's 0.05 mm, 0.03 deg) over little image noise
 * (0.05 px): the F-test calls M0 data distorted too often, the
 * station-clustered Wald test keeps to about alpha. */
static void test_station_clustered(void) {
  int runs = 40, correct[2] = {0, 0};
  for (int s = 0; s < runs; s++) {
    sim_config c;
    sim_config_default(&c);
    c.model = ACAL_MODEL_NONE;
    c.motions = SIM_LARGE;
    c.noise_px = 0.05;
    c.seed = 900 + (uint64_t)s;
    char err[100];
    CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim");
    for (int robust = 0; robust < 2; robust++) {
      acal_options o;
      acal_options_default(&o);
      o.station_robust_sigma = robust;
      acal_identification id;
      acal_status st = acal_identify(&P, &o, (acal_real)0.01, &WS, &RES, &id);
      CHECK(st == ACAL_OK, "identify: %s", acal_strerror(st));
      CHECK(id.station_robust == robust, "test used: %d", id.station_robust);
      correct[robust] += id.chosen == ACAL_MODEL_NONE;
      if (robust && s < 5) {
        int stations = 0; /* with an observation */
        for (int j = 0; j < P.num_stations; j++) {
          int seen = 0;
          for (int k = 0; k < P.num_obs && !seen; k++) seen = P.obs[k].station == j;
          stations += seen;
        }
        CHECK(id.dof == stations - 1, "dof %d, %d stations", id.dof, stations);
        /* the statistics are those of the full model: recompute them from it */
        acal_options of = o;
        of.model = ACAL_MODEL_FULL;
        CHECK(acal_calibrate(&P, &of, &WS, &RES) == ACAL_OK, "full model");
        double w1 = wald_ref(&RES, 0, 3), w2 = wald_ref(&RES, 1, 2);
        /* achieved: relative 3.7e-16 double, 1.1e-7 float */
        CHECK(fabs((double)id.F1 - w1) <= TOL(2e-14, 5e-6) * w1 && fabs((double)id.F2 - w2) <= TOL(2e-14, 5e-6) * w2,
              "W1 %.6g (ref %.6g), W2 %.6g (ref %.6g)", (double)id.F1, w1, (double)id.F2, w2);
        CHECK(fabs((double)id.F1_crit - (double)acal_f_quantile((acal_real)0.99, 3, (acal_real)id.dof)) < 1e-9, "critical value");
      }
    }
  }
  printf("    M0 data, 0.05 px image noise, robot noise 0.05 mm / 0.03 deg: correct %d of %d with the F-test, %d with the "
         "station-clustered Wald test\n", correct[0], runs, correct[1]);
  CHECK(correct[1] >= runs * 9 / 10, "clustered test: %d of %d", correct[1], runs);
  CHECK(correct[1] > correct[0], "clustered %d, F-test %d", correct[1], correct[0]);
}

/* The Wald test clusters by station whatever the order of the observations:
 * the same statistics and dof (stations - 1) for the session as written, by
 * point and shuffled. */
static acal_problem Q;

/* Double: relative difference.  Float: the refinement's path depends on the
 * summation order, and it stops within 0.01 sigma (step_sigma_tolerance), so
 * the difference of sqrt(q W), the distortion terms' standardized length. */
#if ACAL_REAL_IS_FLOAT
#define ORDER_TOL 1e-2
#define ORDER_UNIT "sigma"
static double order_diff(acal_real w, acal_real ref, int q) { return fabs(sqrt(q * (double)w) - sqrt(q * (double)ref)); }
#else
#define ORDER_TOL 1e-9
#define ORDER_UNIT "relative"
static double order_diff(acal_real w, acal_real ref, int q) { (void)q; return fabs((double)w - (double)ref) / (double)ref; }
#endif

static void test_station_clustered_order(void) {
  sim_config c;
  sim_config_default(&c);
  c.model = ACAL_MODEL_RADIAL;
  c.motions = SIM_LARGE;
  c.points = 20;
  c.seed = 5;
  char err[100];
  CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim: %s", err);
  acal_options o;
  acal_options_default(&o);
  o.station_robust_sigma = 1;
  static const char *name[3] = {"as written", "by point", "shuffled"};
  acal_identification ref = {0};
  double worst = 0;
  for (int order = SIM_ORDER_AS_IS; order <= SIM_ORDER_SHUFFLED; order++) {
    CHECK(sim_reorder_obs(&P, &Q, (sim_order)order, 23, err, sizeof err) == 0, "reorder: %s", err);
    acal_identification id;
    acal_status st = acal_identify(&Q, &o, (acal_real)0.01, &WS, &RES, &id);
    CHECK(st == ACAL_OK, "%s: %s", name[order], acal_strerror(st));
    if (st) return;
    printf("    %-10s W1 %.6g, W2 %.6g, dof %d -> %s\n", name[order], (double)id.F1, (double)id.F2, id.dof,
           acal_model_name(id.chosen));
    CHECK(id.station_robust && id.dof == 140, "%s: dof %d for 141 stations", name[order], id.dof);
    if (order == SIM_ORDER_AS_IS) { ref = id; continue; }
    double d = fmax(order_diff(id.F1, ref.F1, 3), order_diff(id.F2, ref.F2, 2));
    worst = fmax(worst, d);
    CHECK(d <= ORDER_TOL, "%s: W1 %.9g, W2 %.9g; as written %.9g, %.9g", name[order], (double)id.F1, (double)id.F2,
          (double)ref.F1, (double)ref.F2);
    CHECK(id.dof == ref.dof && id.chosen == ref.chosen, "%s: dof %d, %s", name[order], id.dof, acal_model_name(id.chosen));
  }
  printf("    largest difference of a Wald statistic from the grouped order: %.2g (%s)\n", worst, ORDER_UNIT);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"f_quantile_tables", test_f_quantile_tables},
    {"f_quantile_scipy", test_f_quantile_scipy},
    {"identification_rate", test_identification_rate},
    {"station_clustered", test_station_clustered},
    {"station_clustered_order", test_station_clustered_order},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "identify-float" : "identify-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
