/* SPDX-License-Identifier: Apache-2.0 */
/* acal-mc: Monte-Carlo runs of the simulated cell: estimation errors against
 * the truth, and the Gauss-Markov sigmas against the Monte-Carlo spread. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "sim.h"
#include "tsai.h"

static const char synopsis[] =
  "usage: acal-mc [options]\n"
  "Run the simulated cell (acal-sim's model) RUNS times with different seeds,\n"
  "calibrate each, and print per parameter: mean error, rms error, the\n"
  "Monte-Carlo sigma and the mean Gauss-Markov sigma (GM; with\n"
  "--station-sigma the station-clustered one, CL); plus the hand-eye\n"
  "rotation and translation errors.\n"
  ;
enum {
  OPT_RUNS = 1,
  OPT_MODEL,
  OPT_IDENTIFY,
  OPT_ALPHA,
  OPT_ACTIVE,
  OPT_LEVELS,
  OPT_PLANNED,
  OPT_FIG5,
  OPT_START,
  OPT_TSV,
  OPT_STATION_SIGMA,
  OPT_GM_SIGMA,
  OPT_ROBOT_SIGMA,
};
/* The simulated cell's options (tool_sim_apply) with this tool's help. */
static const tool_opt options[] = {
  {"runs", "N", OPT_RUNS, "runs (default 100)"},
  {"points", "N", TOOL_OPT_POINTS, "points (default 2)"},
  {"motions", "SET", TOOL_OPT_MOTIONS, "minimal | initial (default) | large | rotated"},
  {"distortion", "M", TOOL_OPT_DISTORTION, "simulated lens: M0 (default), M1, M2"},
  {"lens", "L", TOOL_OPT_LENS,
   "paper (default) | opencv: OpenCV's lens instead (acal-sim\n--help); with --identify the models tested are then\n"
   "OpenCV's nested ones (none, opencv-k1, opencv-k1k2,\nopencv-k1k2p1p2, opencv), the correct one the smallest\n"
   "that holds every nonzero coefficient"},
  {"opencv-coeffs", "K1,K2,P1,P2,K3", TOOL_OPT_OPENCV_COEFFS, "OpenCV's lens with these coefficients (as --lens opencv)"},
  {"mount", "M", TOOL_OPT_MOUNT, "eye-in-hand (default) | eye-to-hand (acal-sim --help)"},
  {"model", "M", OPT_MODEL, "estimated model: none (default), radial, full\n(radial+tangential); with --lens opencv k1, k1k2,\nk1k2p1p2, full or the names results print"},
  {"noise", "PX", TOOL_OPT_NOISE, "image noise (default 0.5)"},
  {"robot-noise-t", "MM", TOOL_OPT_ROBOT_NOISE_T, "(default 0.05)"},
  {"robot-noise-r", "DEG", TOOL_OPT_ROBOT_NOISE_R, "(default 0.03)"},
  {"robot-noise-axes", "A", TOOL_OPT_ROBOT_NOISE_AXES, "y (default) | all (acal-sim --help)"},
  {"seed", "N", TOOL_OPT_SEED, "first seed (default 1)"},
  {"identify", NULL, OPT_IDENTIFY,
   "instead: identify the model of each run (F-test,\n--alpha, default 0.01) and count the choices"},
  {"alpha", "A", OPT_ALPHA, "significance of the F-test (default 0.01)"},
  {"active", NULL, OPT_ACTIVE,
   "with --identify: run the whole active procedure\n(acal-active: initial motions, plan, identification on\n"
   "the final data); --motions is then not used;\nalone: the whole active procedure in each run; mean\n"
   "stations and robot time, the final sigmas (rms of the\nreported ones) and the rms errors of the intrinsics\n"
   "and the hand-eye transform"},
  {"levels", "L", OPT_LEVELS, "with --active: depth levels of the plan, 1..5\n(default 5)"},
  {"planned", NULL, OPT_PLANNED,
   "instead: the initial calibration of each run (its motion\nset), a plan of about the same size (acal_plan_motions:\n"
   "3 levels of 3x3 translations, one 15 deg tilt at 4\nazimuths, 4 rolls), the planned calibration; mean sigmas"},
  {"fig5", NULL, OPT_FIG5,
   "instead: 3-D reconstruction error (rms, max; mm, in the\nend-effector frame) of 172 test points seen exactly\n"
   "from 4 test stations, with activecal's and the modified\nTsai method's calibration of the same data (Sec. IV-B)"},
  {"start", NULL, OPT_START,
   "instead: the start of each run (--motions rotated: the\nstart from rotated stations) against a refinement\n"
   "started from the truth: runs that reach the same\noptimum (costs within 1e-6 relative, or the float\n"
   "refinement's cost resolution 2 sqrt(n cost) eps size), and\nthe rms errors against the Gauss-Markov, the\n"
   "station-clustered and the robot-noise sigmas, and\ntheir z-score rms; --cap-deg sets the rotations"},
  {"cap-deg", "DEG", TOOL_OPT_CAP_DEG, "rotated: the cap's half-angle (default 15)"},
  {"tsv", NULL, OPT_TSV, "machine-readable output (for make paper)"},
  {"station-sigma", NULL, OPT_STATION_SIGMA,
   "station-clustered sigmas instead of Gauss-Markov (with\n--identify: the station-clustered Wald test; with\n"
   "--active it is the default, --gm-sigma turns it off)"},
  {"gm-sigma", NULL, OPT_GM_SIGMA, "with --active: Gauss-Markov sigmas and the F-test"},
  {"robot-sigma", NULL, OPT_ROBOT_SIGMA,
   "sigmas with the robot's pose noise modelled\n(acal_covariance_robot_noise, RN), and the mean robot\n"
   "noise estimated; with --start a third column"},
  TOOL_OPT_END};
static const char epilog[] =
  "From --planner on, with --active, the procedure's options (acal-active).\n"
  "The z-score rms (z rms) is the rms over runs of error / that run's sigma;\n"
  "sd/sg the sigma's own spread over the runs relative to its mean.\n"
  "Exit status: 0 done (failed runs are counted and reported), 1 no run\n"
  "planned (--planned), 2 bad arguments.\n"
  ;

static acal_problem problem;
static acal_workspace ws;
static acal_result res, truth;

enum { NP = ACAL_NUM_GLOBAL };

/* What every mode runs: the cell (its seed the first run's), the estimation's
 * options, how many runs and the output's form. */
typedef struct {
  const char *prog;
  sim_config cell;
  acal_options opt;
  long runs;
  int tsv;
} mc_setup;

/* Run r's cell (the first run's seed + r) into problem and truth: 0, or 2
 * with the reason said. */
static int generate_run(const mc_setup *s, sim_config *c, long r) {
  char err[256];
  c->seed = s->cell.seed + (uint64_t)r;
  if (!sim_generate(c, &problem, &truth, err, sizeof err)) return 0;
  fprintf(stderr, "%s: %s\n", s->prog, err);
  return 2;
}

/* Run r's whole active procedure into act: 0, or -1 (the first failure said,
 * every one counted in *fail). */
static int run_active(const mc_setup *s, const sim_config *c, const acal_active_config *procedure, long r, acal_active *act,
                      long *fail) {
  char err[256];
  if (!sim_run_active(c, &truth, act, procedure, NULL, err, sizeof err)) return 0;
  if (!(*fail)++) fprintf(stderr, "%s: run %ld (seed %llu) failed: %s\n", s->prog, r, (unsigned long long)c->seed, err);
  return -1;
}

/* Parameter k's error of r against the truth, in its display unit. */
static double param_error(const acal_result *r, int k) {
  return ((double)acal_param_value(r, k) - (double)acal_param_value(&truth, k)) * acal_params[k].scale;
}

/* The start's basin: the optimum a refinement from the truth reaches. */
static int mc_start_basin(const mc_setup *s) {
  static acal_result from_truth;
  sim_config c = s->cell;
  const acal_options *o = &s->opt;
  const long runs = s->runs;
  long conv = 0, started = 0, fail = 0, status_count[ACAL_STATUS_COUNT] = {0};
  double worst = 0, agree = 0, tol_max = 0, e1[NP] = {0}, e2[NP] = {0}, gm[NP] = {0}, cl[NP] = {0}, rn[NP] = {0};
  double z2[3][NP] = {{0}}, noise[3] = {0}; /* z-scores squared: GM, CL, RN; the robot noise estimated */
  for (long r = 0; r < runs; r++) {
    if (generate_run(s, &c, r)) return 2;
    acal_status st = acal_calibrate(&problem, o, &ws, &res);
    if (st) { fail++; status_count[st]++; continue; }
    started += res.summary.start_used == ACAL_START_ROTATED;
    double e[NP], g[NP];
    for (int k = 0; k < NP; k++) {
      e[k] = param_error(&res, k);
      g[k] = acal_param_sigma(&res, k) * acal_params[k].scale;
    }
    double gc[NP];
    if (acal_covariance_station_robust(&problem, &ws, &res)) { fail++; continue; }
    for (int k = 0; k < NP; k++) gc[k] = acal_param_sigma(&res, k) * acal_params[k].scale;
    if (acal_covariance_robot_noise(&problem, &ws, &res)) { fail++; continue; }
    noise[0] += res.summary.robot_sigma_px; noise[1] += res.summary.robot_sigma_mm; noise[2] += res.summary.robot_sigma_deg;
    for (int k = 0; k < NP; k++) {
      double gr = acal_param_sigma(&res, k) * acal_params[k].scale, s3[3] = {g[k], gc[k], gr};
      e1[k] += e[k]; e2[k] += e[k] * e[k]; gm[k] += g[k] * g[k]; cl[k] += gc[k] * gc[k]; rn[k] += gr * gr;
      for (int q = 0; q < 3; q++) z2[q][k] += s3[q] > 0 ? e[k] * e[k] / (s3[q] * s3[q]) : 0;
    }
    from_truth = truth;
    from_truth.model = o->model;
    if (acal_refine(&problem, o, &ws, &from_truth)) { fail++; continue; }
    double d = fabs((double)res.summary.final_cost - (double)from_truth.summary.final_cost) / (double)from_truth.summary.final_cost;
    /* the same optimum: costs within 1e-6 relative, or within twice the
     * refinement's cost resolution 2 sqrt(n cost) eps size (lib/refine.c):
     * either refinement may stop one resolution from the optimum; it matters
     * in float only: 3e-4 to 6e-4 relative a resolution on the simulated cells) */
    double n = (double)from_truth.summary.equations, ft = (double)from_truth.summary.final_cost;
    double tol = fmax(1e-6, 4 * sqrt(n * ft) * (double)ACAL_EPS * (double)(c.width > c.height ? c.width : c.height) / ft);
    if (tol > tol_max) tol_max = tol;
    if (d <= tol) { conv++; if (d > agree) agree = d; }
    else if (d > worst) worst = d;
  }
  long ok_runs = runs - fail;
  if (s->tsv) {
    printf("start\t%d\t%g\t%g\t%ld\t%ld\t%ld\t%.4f\n", c.points, c.cap_deg, c.noise_px, runs, conv, fail, (double)conv / (double)runs);
    return 0;
  }
  printf("acal-mc --start (%s build, %s residual): %ld runs, %d points, motions %s (cap %g deg), data M%d, model %s, noise %g px, robot %g mm / %g deg\n",
         ACAL_REAL_IS_FLOAT ? "float" : "double", o->residual == ACAL_RESIDUAL_IMAGE ? "image" : "compensated", runs, c.points,
         sim_motions_name(c.motions), c.cap_deg, (int)c.model, acal_model_name(o->model), c.noise_px, c.robot_t_mm, c.robot_r_deg);
  printf("converged to the truth's optimum %ld of %ld (%.1f%%; %ld from rotated stations); failed %ld; worst other cost %.3g relative\n",
         conv, runs, 100.0 * (double)conv / (double)runs, started, fail, worst);
  printf("the converged runs' costs within %.3g relative of the truth's optimum (tolerance up to %.3g)\n", agree, tol_max);
  for (int st = 1; st < ACAL_STATUS_COUNT; st++)
    if (status_count[st]) printf("  %ld failed: %s\n", status_count[st], acal_strerror((acal_status)st));
  if (!ok_runs) return 0;
  printf("robot noise estimated (acal_covariance_robot_noise, mean): image %.4f px, flange %.4f mm, %.4f deg per axis\n",
         noise[0] / ok_runs, noise[1] / ok_runs, noise[2] / ok_runs);
  printf("%-6s %11s %11s %11s %11s %11s %6s %6s %6s %5s %5s %5s  %s\n", "param", "mean err", "rms err", "GM sigma", "clustered",
         "robot", "err/GM", "err/cl", "err/RN", "zGM", "zCL", "zRN", "unit");
  uint32_t mask = acal_model_mask(o->model);
  for (int k = 0; k < NP; k++) {
    if (!(mask & (1u << k))) continue;
    double re = sqrt(e2[k] / ok_runs), g = sqrt(gm[k] / ok_runs), q = sqrt(cl[k] / ok_runs), x = sqrt(rn[k] / ok_runs); /* rms sigmas */
    printf("%-6s %11.4g %11.4g %11.4g %11.4g %11.4g %6.2f %6.2f %6.2f %5.2f %5.2f %5.2f  %s\n", acal_params[k].symbol,
           e1[k] / ok_runs, re, g, q, x, g > 0 ? re / g : 0, q > 0 ? re / q : 0, x > 0 ? re / x : 0, sqrt(z2[0][k] / ok_runs),
           sqrt(z2[1][k] / ok_runs), sqrt(z2[2][k] / ok_runs), acal_params[k].unit);
  }
  return 0;
}

/* The whole active procedure of each run: its final sigmas, errors and stations. */
static int mc_active(const mc_setup *s, const acal_active_config *procedure) {
  static acal_active act;
  sim_config c = s->cell;
  const long runs = s->runs;
  double e2[NP] = {0}, sg2[NP] = {0}, st_sum = 0, in_sum = 0, sec_sum = 0;
  long fail = 0, n_ok = 0;
  for (long r = 0; r < runs; r++) {
    if (generate_run(s, &c, r)) return 2;
    if (run_active(s, &c, procedure, r, &act, &fail)) continue;
    n_ok++;
    st_sum += act.initial_stations + act.planned_stations;
    in_sum += act.initial_stations;
    sec_sum += (double)act.robot_seconds;
    for (int k = 0; k < NP; k++) {
      double e = param_error(&act.result, k);
      double g = (double)acal_param_sigma(&act.result, k) * acal_params[k].scale;
      e2[k] += e * e; sg2[k] += g * g;
    }
  }
  const char *pl = procedure->planner == ACAL_PLANNER_GRID ? "grid" : "optimal";
  double d = n_ok ? (double)n_ok : 1;
  if (s->tsv) {
    printf("active\t%s\t%d\t%g\t%ld\t%ld\t%.2f\t%.2f\t%.1f", pl, (int)c.model, c.noise_px, runs, fail, st_sum / d, in_sum / d, sec_sum / d);
    for (int k = 0; k < NP; k++) printf("\t%s\t%.5g\t%.5g", acal_params[k].symbol, sqrt(sg2[k] / d), sqrt(e2[k] / d));
    printf("\n");
    return 0;
  }
  printf("acal-mc --active (%s build, %s planner): M%d data, %d points, %g px, %ld runs, failed %ld; mean stations %.1f (%.1f initial + %.1f planned), robot time %.0f s\n",
         ACAL_REAL_IS_FLOAT ? "float" : "double", pl, (int)c.model, c.points, c.noise_px, runs, fail, st_sum / d, in_sum / d,
         (st_sum - in_sum) / d, sec_sum / d);
  printf("%-6s %12s %12s  %s\n", "param", "rms sigma", "rms err", "unit");
  for (int k = 0; k < NP; k++) {
    if (!(acal_params[k].models & (ACAL_MODEL_BIT(ACAL_MODEL_FULL)))) continue;
    printf("%-6s %12.4g %12.4g  %s\n", acal_params[k].symbol, sqrt(sg2[k] / d), sqrt(e2[k] / d), acal_params[k].unit);
  }
  return 0;
}

/* Fig. 4: the rate of correct identification, by the F-test (or Wald test)
 * at alpha on each run's data, or with procedure on the whole active
 * procedure's final (planned) data. */
static int mc_identify(const mc_setup *s, double alpha, const acal_active_config *procedure) {
  sim_config c = s->cell;
  acal_options o = s->opt;
  const long runs = s->runs;
  const int active = procedure != NULL;
  long chosen[ACAL_MODEL_LAST + 1] = {0}, fail = 0;
  const int cv = c.lens == ACAL_LENS_OPENCV;
  if (cv) o.model = acal_lens_full_model((acal_lens)c.lens); /* the lens whose nested models are tested */
  double st_sum = 0;
  for (long r = 0; r < runs; r++) {
    if (generate_run(s, &c, r)) return 2;
    acal_identification id;
    if (active) {
      static acal_active act;
      if (run_active(s, &c, procedure, r, &act, &fail)) continue;
      id = act.id;
      st_sum += act.initial_stations + act.planned_stations;
    } else if (acal_identify(&problem, &o, (acal_real)alpha, &ws, &res, &id)) { fail++; continue; }
    chosen[id.chosen]++;
  }
  if (cv) { /* OpenCV's nested models: the counts in their order */
    const acal_model *chain = acal_lenses[c.lens].models;
    const int nm = acal_lenses[c.lens].num_models;
    double rate = (double)chosen[truth.model] / (double)runs;
    if (s->tsv) {
      printf("%s-opencv\t%s\t%g", active ? "identify-active" : "identify", acal_model_name(truth.model), c.noise_px);
      for (int m = 0; m < nm; m++) printf("\t%ld", chosen[chain[m]]);
      printf("\t%ld\t%.4f\n", fail, rate);
    } else {
      printf("acal-mc --identify%s (%s build): OpenCV lens %g,%g,%g,%g,%g (truth %s), %g px, %ld runs:",
             active ? " --active" : "", ACAL_REAL_IS_FLOAT ? "float" : "double", c.opencv[0], c.opencv[1], c.opencv[2],
             c.opencv[3], c.opencv[4], acal_model_name(truth.model), c.noise_px, runs);
      for (int m = 0; m < nm; m++) printf(" %s %ld,", acal_model_name(chain[m]), chosen[chain[m]]);
      printf(" failed %ld; correct %.1f%%\n", fail, 100 * rate);
    }
    return 0;
  }
  double rate = (double)chosen[c.model] / (double)runs;
  if (s->tsv) printf("%s\t%d\t%g\t%ld\t%ld\t%ld\t%ld\t%.4f\n", active ? "identify-active" : "identify", (int)c.model, c.noise_px, chosen[0], chosen[1], chosen[2], fail, rate);
  else printf("acal-mc --identify%s: M%d data, %g px, %ld runs: none %ld, radial %ld, radial+tangential %ld, failed %ld; correct %.1f%%\n",
              active ? " --active" : "", (int)c.model, c.noise_px, runs, chosen[0], chosen[1], chosen[2], fail, 100 * rate);
  if (active && !s->tsv && runs > fail)
    printf("  %s planner: mean stations %.1f\n", procedure->planner == ACAL_PLANNER_GRID ? "grid" : "optimal", st_sum / (double)(runs - fail));
  return 0;
}

/* Fig. 5: 3-D reconstruction, activecal against the modified Tsai method. */
static int mc_fig5_reconstruction(const mc_setup *s) {
  static acal_result tsai, testpts;
  enum { NT = 172, NS = 4 };
  sim_config c = s->cell;
  acal_options o = s->opt;
  const long runs = s->runs;
  double e2[2] = {0, 0}, emax[2] = {0, 0};
  long n_err[2] = {0, 0}, fails[2] = {0, 0};
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  /* test stations: +-20 mm along gripper x and y (nominal poses) */
  acal_real Rs[NS][9], ts[NS][3], Rg[NS][9], tg[NS][3];
  static const double d[NS][3] = {{20, 0, 0}, {-20, 0, 0}, {0, 20, 0}, {0, -20, 0}};
  for (int j = 0; j < NS; j++) {
    acal_real dd[3] = {(acal_real)d[j][0], (acal_real)d[j][1], (acal_real)d[j][2]};
    memcpy(Rs[j], R0, sizeof R0);
    acal_mat3_vec(R0, dd, ts[j]);
    for (int k = 0; k < 3; k++) ts[j][k] += t0[k];
    acal_motion_from_poses(R0, t0, Rs[j], ts[j], Rg[j], tg[j]);
  }
  o.model = ACAL_MODEL_RADIAL;
  for (long r = 0; r < runs; r++) {
    if (generate_run(s, &c, r)) return 2;
    int ok_a = acal_calibrate(&problem, &o, &ws, &res) == ACAL_OK;
    int ok_t = tsai_calibrate(&problem, 0, &tsai) == 0;
    fails[0] += !ok_a; fails[1] += !ok_t;
    /* test points in front of the camera, seen from the test stations */
    sim_rng rng;
    sim_rng_seed(&rng, c.seed ^ 0xf15ull);
    testpts = truth;
    testpts.num_points = NT;
    for (int i = 0; i < NT; i++) {
      testpts.X[i][0] = (acal_real)(-40 + 80 * sim_uniform(&rng));
      testpts.X[i][1] = (acal_real)(-30 + 60 * sim_uniform(&rng));
      testpts.X[i][2] = (acal_real)(160 + 40 * sim_uniform(&rng));
    }
    static int pi[NS][NT];
    static acal_real pu[NS][NT], pv[NS][NT];
    int cnt[NS];
    /* the test images are exact: the error measured is the calibration's */
    sim_config exact = c;
    exact.noise_px = 0; exact.robot_t_mm = 0; exact.robot_r_deg = 0;
    for (int j = 0; j < NS; j++) cnt[j] = sim_observe(&exact, &testpts, &rng, Rs[j], ts[j], j + 1, pi[j], pu[j], pv[j]);
    for (int i = 0; i < NT; i++) {
      acal_real Rk[NS][9], tk[NS][3], uk[NS], vk[NS];
      int n = 0;
      for (int j = 0; j < NS; j++)
        for (int q = 0; q < cnt[j]; q++)
          if (pi[j][q] == i) {
            memcpy(Rk[n], Rg[j], sizeof Rk[n]); memcpy(tk[n], tg[j], sizeof tk[n]);
            uk[n] = pu[j][q]; vk[n] = pv[j][q]; n++;
          }
      if (n < 2) continue;
      acal_real Xt[3], Xg_true[3];
      acal_mat3_vec(truth.R_cg, testpts.X[i], Xg_true);
      for (int k = 0; k < 3; k++) Xg_true[k] += truth.t_cg[k];
      for (int m = 0; m < 2; m++) {
        const acal_result *cal = m ? &tsai : &res;
        if (m ? !ok_t : !ok_a) continue;
        if (tool_triangulate(cal, n, (const acal_real(*)[9])Rk, (const acal_real(*)[3])tk, uk, vk, Xt)) continue;
        acal_real Xg[3];
        acal_mat3_vec(cal->R_cg, Xt, Xg);
        double e = 0;
        for (int k = 0; k < 3; k++) e += pow((double)(Xg[k] + cal->t_cg[k] - Xg_true[k]), 2);
        e2[m] += e; n_err[m]++;
        if (sqrt(e) > emax[m]) emax[m] = sqrt(e);
      }
    }
  }
  double rms[2] = {n_err[0] ? sqrt(e2[0] / n_err[0]) : 0, n_err[1] ? sqrt(e2[1] / n_err[1]) : 0};
  if (s->tsv) printf("fig5\t%g\t%.6g\t%.6g\t%.6g\t%.6g\t%ld\t%ld\n", c.noise_px, rms[0], emax[0], rms[1], emax[1], fails[0], fails[1]);
  else printf("acal-mc --fig5: M%d data, %g px, %ld runs: activecal rms %.4f mm, max %.4f mm; modified Tsai rms %.4f mm, max %.4f mm (failed %ld / %ld)\n",
              (int)c.model, c.noise_px, runs, rms[0], emax[0], rms[1], emax[1], fails[0], fails[1]);
  return 0;
}

/* Table II: the sigmas of each run's initial calibration against those of
 * the calibration on a plan of about the same size; 1 if no run planned. */
static int mc_planned(const mc_setup *s) {
  static acal_plan plan;
  static acal_result initial;
  sim_config c = s->cell;
  const acal_options *o = &s->opt;
  const long runs = s->runs;
  double si[NP + 1] = {0}, sp[NP + 1] = {0};
  long ok_runs = 0, st_init = 0, st_plan = 0;
  char err[256];
  for (long r = 0; r < runs; r++) {
    c.plan = NULL;
    if (generate_run(s, &c, r)) return 2;
    if (acal_calibrate(&problem, o, &ws, &initial)) continue;
    acal_plan_limits lim;
    acal_plan_limits_default(&lim, &problem, &initial);
    lim.depth_levels = 3; lim.grid = 3; lim.gamma_step_deg = 15; lim.alpha_step_deg = 90;
    if (acal_plan_motions(&problem, &initial, &lim, &plan)) continue;
    st_init = 0;
    for (int j = 0; j < problem.num_stations; j++) st_init += problem.stations[j].has_pose;
    c.plan = &plan;
    if (sim_generate(&c, &problem, &truth, err, sizeof err)) continue;
    if (acal_calibrate(&problem, o, &ws, &res)) continue;
    st_plan = plan.num_stations;
    for (int k = 0; k < NP; k++) {
      si[k] += acal_param_sigma(&initial, k) * acal_params[k].scale;
      sp[k] += acal_param_sigma(&res, k) * acal_params[k].scale;
    }
    double a = 0, b = 0;
    for (int i = 0; i < truth.num_points; i++) for (int k = 0; k < 3; k++) { a += initial.sigma_X[i][k]; b += res.sigma_X[i][k]; }
    si[NP] += a / (3 * truth.num_points); sp[NP] += b / (3 * truth.num_points);
    ok_runs++;
  }
  if (!ok_runs) { fprintf(stderr, "%s: no run planned\n", s->prog); return 1; }
  if (!s->tsv) printf("acal-mc --planned: %ld runs; stations initial %ld, planned %ld; mean sigmas\n%-6s %12s %12s %8s\n",
                      ok_runs, st_init, st_plan, "param", "initial", "planned", "ratio");
  for (int k = 0; k <= NP; k++) {
    if (k < ACAL_NUM_CAMERA && si[k] == 0) continue;
    const char *nm = k == NP ? "points" : acal_params[k].symbol;
    if (s->tsv) printf("planned\t%s\t%.6g\t%.6g\t%ld\t%ld\n", nm, si[k] / ok_runs, sp[k] / ok_runs, st_init, st_plan);
    else printf("%-6s %12.4g %12.4g %8.2f  %s\n", nm, si[k] / ok_runs, sp[k] / ok_runs, si[k] / sp[k], k == NP ? "mm" : acal_params[k].unit);
  }
  return 0;
}

/* Table I: per parameter the mean and rms error, the Monte-Carlo sigma and
 * the mean reported sigma (GM, CL or RN), and the hand-eye errors. */
static int mc_errors(const mc_setup *s) {
  sim_config c = s->cell;
  const acal_options *o = &s->opt;
  const long runs = s->runs;
  double s1[NP] = {0}, s2[NP] = {0}, sg[NP] = {0}, sg2[NP] = {0}, z2[NP] = {0}, rn[3] = {0};
  double rot2 = 0, rotmax = 0, tr2 = 0, trmax = 0, it_sum = 0;
  long ok = 0, failed = 0, it_max = 0;
  for (long r = 0; r < runs; r++) {
    if (generate_run(s, &c, r)) return 2;
    acal_status st = acal_calibrate(&problem, o, &ws, &res);
    if (st) { failed++; continue; }
    ok++;
    double e[NP], g[NP];
    for (int k = 0; k < NP; k++) {
      e[k] = param_error(&res, k);
      g[k] = acal_param_sigma(&res, k) * acal_params[k].scale;
    }
    for (int k = 0; k < NP; k++) { s1[k] += e[k]; s2[k] += e[k] * e[k]; sg[k] += g[k]; sg2[k] += g[k] * g[k]; z2[k] += g[k] > 0 ? e[k] * e[k] / (g[k] * g[k]) : 0; }
    rn[0] += res.summary.robot_sigma_px; rn[1] += res.summary.robot_sigma_mm; rn[2] += res.summary.robot_sigma_deg;
    acal_real D[9];
    acal_mat3_tmul(truth.R_cg, res.R_cg, D);
    double re = acal_rot_angle(D) * ACAL_RAD2DEG;
    double te = sqrt(e[ACAL_P_T1] * e[ACAL_P_T1] + e[ACAL_P_T2] * e[ACAL_P_T2] + e[ACAL_P_T3] * e[ACAL_P_T3]);
    rot2 += re * re; tr2 += te * te;
    if (re > rotmax) rotmax = re;
    if (te > trmax) trmax = te;
    it_sum += res.summary.iterations;
    if (res.summary.iterations > it_max) it_max = res.summary.iterations;
  }
  if (s->tsv) {
    uint32_t mk = acal_model_mask(o->model);
    for (int k = 0; k < NP; k++) {
      if (!(mk & (1u << k))) continue;
      double mean = ok ? s1[k] / ok : 0, mc = ok ? sqrt(fmax(0, s2[k] / ok - mean * mean)) : 0, gm = ok ? sg[k] / ok : 0;
      printf("table1\t%s\t%s\t%.6g\t%.6g\t%.6g\t%ld\n", acal_model_name(o->model), acal_params[k].symbol, mean, mc, gm, ok);
    }
    return 0;
  }
  printf("acal-mc (%s build): %ld runs, %d points, motions %s, data M%d, model %s, noise %g px, robot %g mm / %g deg\n",
         ACAL_REAL_IS_FLOAT ? "float" : "double", runs, c.points, sim_motions_name(c.motions), (int)c.model,
         acal_model_name(o->model), c.noise_px, c.robot_t_mm, c.robot_r_deg);
  if (c.mount == ACAL_MOUNT_EYE_TO_HAND) printf("static-camera cell (eye-to-hand): the hand-eye rows are camera -> base\n");
  printf("calibrated %ld, failed %ld; iterations mean %.2f, max %ld\n", ok, failed, ok ? it_sum / ok : 0.0, it_max);
  if (!ok) return 0;
  const int cl = o->station_robust_sigma; /* the sigma column's kind */
  const char *kind = cl == ACAL_SIGMA_ROBOT_NOISE ? "RN" : cl ? "CL" : "GM";
  char h1[16], h2[16];
  snprintf(h1, sizeof h1, "%s sigma", kind);
  snprintf(h2, sizeof h2, "%s/MC", kind);
  if (cl == ACAL_SIGMA_ROBOT_NOISE)
    printf("robot noise estimated (mean): image %.4f px, flange %.4f mm, %.4f deg per axis\n", rn[0] / ok, rn[1] / ok, rn[2] / ok);
  printf("%-6s %12s %12s %12s %12s %7s %6s %6s  %s\n", "param", "mean err", "rms err", "MC sigma", h1, h2, "z rms", "sd/sg", "unit");
  uint32_t mask = acal_model_mask(o->model);
  for (int k = 0; k < NP; k++) {
    if (!(mask & (1u << k))) continue;
    double mean = s1[k] / ok, rms = sqrt(s2[k] / ok), mc = sqrt(fmax(0, s2[k] / ok - mean * mean)), gm = sg[k] / ok;
    printf("%-6s %12.4g %12.4g %12.4g %12.4g %7.2f %6.2f %6.2f  %s\n", acal_params[k].symbol, mean, rms, mc, gm, mc > 0 ? gm / mc : 0,
           sqrt(z2[k] / ok), gm > 0 ? sqrt(fmax(0, sg2[k] / ok - gm * gm)) / gm : 0, acal_params[k].unit);
  }
  printf("hand-eye rotation error: rms %.4f deg, max %.4f deg\n", sqrt(rot2 / ok), rotmax);
  printf("hand-eye translation error |dt|: rms %.4f mm, max %.4f mm\n", sqrt(tr2 / ok), trmax);
  return 0;
}

int main(int argc, char **argv) {
  const char *prog = "acal-mc";
  mc_setup s = {.prog = prog, .runs = 100};
  sim_config_default(&s.cell);
  acal_options_default(&s.opt);
  s.opt.model = ACAL_MODEL_NONE;
  int mode_start = 0, mode_identify = 0, mode_planned = 0, mode_fig5 = 0, active = 0, levels = 0, gm_sigma = 0;
  acal_active_config procedure;
  acal_active_config_default(&procedure);
  double alpha = 0.01;
  tool_args args = {prog, synopsis, {options, tool_residual_opts, tool_active_opts}, epilog, argc, argv, 1, NULL, NULL, 0};
  const char *model_arg = NULL;
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *a = args.given, *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL: fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", prog, v); return 2;
    case OPT_RUNS: s.runs = tool_arg_long(prog, a, v, 1, 10000000); break;
    case OPT_MODEL: model_arg = v; break;
    case OPT_IDENTIFY: mode_identify = 1; break;
    case OPT_ACTIVE: active = 1; break;
    case OPT_LEVELS: levels = (int)tool_arg_long(prog, a, v, 1, 5); break;
    case OPT_PLANNED: mode_planned = 1; break;
    case OPT_START: mode_start = 1; break;
    case OPT_FIG5: mode_fig5 = 1; break;
    case OPT_TSV: s.tsv = 1; break;
    case OPT_STATION_SIGMA: s.opt.station_robust_sigma = ACAL_SIGMA_STATION_CLUSTERED; break;
    case OPT_ROBOT_SIGMA: s.opt.station_robust_sigma = procedure.options.station_robust_sigma = ACAL_SIGMA_ROBOT_NOISE; break;
    case OPT_GM_SIGMA: gm_sigma = 1; break;
    case OPT_ALPHA: alpha = tool_arg_double(prog, a, v); break;
    default:
      if (!tool_sim_apply(prog, id, v, &s.cell) && !tool_residual_apply(prog, id, v, &s.opt.residual))
        tool_active_apply(prog, id, v, &procedure);
    }
  }
  /* the procedure runs the simulated cell's mount and lens, the estimation's residual */
  procedure.mount = s.cell.mount;
  if (model_arg) s.opt.model = tool_arg_model(prog, "--model", model_arg, (acal_lens)s.cell.lens, NULL); /* a model of the cell's lens */
  procedure.options.model = acal_lens_full_model((acal_lens)s.cell.lens); /* the lens identified: its nested models */
  procedure.alpha = (acal_real)alpha;
  procedure.depth_levels = levels;
  if (gm_sigma) procedure.options.station_robust_sigma = 0;
  procedure.options.residual = s.opt.residual;
  if (mode_start) return mc_start_basin(&s);
  if (active && !mode_identify) return mc_active(&s, &procedure);
  if (mode_identify) return mc_identify(&s, alpha, active ? &procedure : NULL);
  if (mode_fig5) return mc_fig5_reconstruction(&s);
  if (mode_planned) return mc_planned(&s);
  return mc_errors(&s);
}
