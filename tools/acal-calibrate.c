/* acal-calibrate: self-calibrate camera, distortion and hand-eye transform
 * from a session file. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"

static const char *usage =
  "usage: acal-calibrate SESSION [options]\n"
  "Closed-form start and Gauss-Newton refinement of the camera's intrinsics,\n"
  "lens distortion, hand-eye transform and point coordinates, with a sigma\n"
  "for each (Gauss-Markov).\n"
  "\n"
  "  --model M            auto (default): identify the distortion model by the\n"
  "                       F-test of Sec. III-A; or none | radial | full\n"
  "  --alpha A            significance of the F-test (default 0.01)\n"
  "  --json               print the result JSON (interfaces.md) instead of text\n"
  "  -o, --out FILE       also write the result JSON to FILE\n"
  "  --truth FILE         result JSON of the true values, printed beside them\n"
  "  --start-only         closed-form start without refinement\n"
  "  --station-sigma      sigmas clustered by station (robot pose errors shared\n"
  "                       by all points of a station) instead of Gauss-Markov;\n"
  "                       with --model auto, the matching Wald test instead of\n"
  "                       the F-test\n"
  "  --max-iterations N   refinement limit (default 50)\n"
  "  --translation-deg D  rotation below which a station is a pure translation\n"
  "                       (default 0.05)\n"
  "  --loss L             none (default) | huber | cauchy: robust loss by IRLS\n"
  "  --reject-outliers    data snooping (Baarda's w-test), reject and re-solve;\n"
  "                       the rejected observations are listed in the JSON\n"
  "  --w-critical W       w-test critical value (default 3.29)\n"
  "  --min-views N        drop (with a warning naming it) every point seen at fewer\n"
  "                       than N stations (default 2) or from no baseline\n"
  "  --max-sigma0 PX      fail (exit 1) if sigma0 exceeds PX (default 5): a fit that\n"
  "                       poor means wrong poses or correspondences, not noise\n"
  "  --max-condition C    fail (exit 1) if the scaled reduced system's condition\n"
  "                       number exceeds C; weak parameters are always warned about\n"
  "  -h, --help           this text\n"
  "A fit that hits the iteration limit, or gives an implausible focal length or\n"
  "principal point, fails too, with the likely causes named (pose convention,\n"
  "quaternion order, units, correspondences).\n"
  "Exit status: 0 calibrated, 1 calibration failed (reason on stderr),\n"
  "2 bad input (file:line: reason) or bad arguments.\n";

static acal_problem problem;
static acal_workspace ws;
static acal_result res, truth;
static int orig_id[ACAL_MAX_POINTS];

#define R2D (180.0 / 3.14159265358979323846)

static void row(const char *name, double v, double s, int has_truth, double t, const char *unit) {
  printf("  %-8s %14.6g  +- %-11.4g", name, v, s);
  if (has_truth) printf(" true %14.6g  err %+.4g", t, v - t);
  printf(" %s\n", unit);
}

int main(int argc, char **argv) {
  const char *prog = "acal-calibrate", *session = NULL, *out = NULL, *truth_path = NULL;
  int json = 0, identify = 1, min_views = 2;
  double alpha = 0.01, max_sigma0 = 5;
  acal_options o;
  acal_options_default(&o);
  for (int k = 1; k < argc; k++) {
    const char *a = argv[k];
    const char *v = (k + 1 < argc) ? argv[k + 1] : NULL;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) { fputs(usage, stdout); return 0; }
#define NEED() do { if (!v) { fprintf(stderr, "%s: %s needs a value (see --help)\n", prog, a); return 2; } k++; } while (0)
    if (!strcmp(a, "--json")) json = 1;
    else if (!strcmp(a, "--start-only")) o.skip_refinement = 1;
    else if (!strcmp(a, "--station-sigma")) o.station_robust_sigma = 1;
    else if (!strcmp(a, "-o") || !strcmp(a, "--out")) { NEED(); out = v; }
    else if (!strcmp(a, "--truth")) { NEED(); truth_path = v; }
    else if (!strcmp(a, "--max-iterations")) { NEED(); o.max_iterations = (int)tool_arg_long(prog, a, v, 0, 100000); }
    else if (!strcmp(a, "--translation-deg")) { NEED(); o.translation_max_deg = (acal_real)tool_arg_double(prog, a, v); }
    else if (!strcmp(a, "--reject-outliers")) o.reject_outliers = 1;
    else if (!strcmp(a, "--w-critical")) { NEED(); o.w_critical = (acal_real)tool_arg_double(prog, a, v); }
    else if (!strcmp(a, "--min-views")) { NEED(); min_views = (int)tool_arg_long(prog, a, v, 1, ACAL_MAX_STATIONS); }
    else if (!strcmp(a, "--max-sigma0")) { NEED(); max_sigma0 = tool_arg_double(prog, a, v); }
    else if (!strcmp(a, "--max-condition")) { NEED(); o.max_condition = (acal_real)tool_arg_double(prog, a, v); }
    else if (!strcmp(a, "--loss")) {
      NEED();
      if (!strcmp(v, "none")) o.loss = ACAL_LOSS_NONE;
      else if (!strcmp(v, "huber")) o.loss = ACAL_LOSS_HUBER;
      else if (!strcmp(v, "cauchy")) o.loss = ACAL_LOSS_CAUCHY;
      else { fprintf(stderr, "%s: --loss expects none, huber or cauchy\n", prog); return 2; }
    } else if (!strcmp(a, "--model")) {
      NEED();
      identify = 0;
      if (!strcmp(v, "auto")) identify = 1;
      else if (!strcmp(v, "none")) o.model = ACAL_MODEL_NONE;
      else if (!strcmp(v, "radial")) o.model = ACAL_MODEL_RADIAL;
      else if (!strcmp(v, "full") || !strcmp(v, "radial+tangential")) o.model = ACAL_MODEL_FULL;
      else { fprintf(stderr, "%s: --model expects auto, none, radial or full\n", prog); return 2; }
    } else if (!strcmp(a, "--alpha")) {
      NEED();
      alpha = tool_arg_double(prog, a, v);
      if (!(alpha > 0 && alpha < 1)) { fprintf(stderr, "%s: --alpha must be in (0, 1)\n", prog); return 2; }
    } else if (a[0] == '-' && a[1]) { fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, a); return 2; }
    else if (!session) session = a;
    else { fprintf(stderr, "%s: one session file only (see --help)\n", prog); return 2; }
  }
  if (!session) { fprintf(stderr, "%s: no session file given\n%s", prog, usage); return 2; }
  if (tool_load_session(session, &problem)) return 2;
  int n_session_points = problem.num_points;
  int dropped = tool_drop_rare_points(stderr, prog, &problem, min_views, orig_id);
  if (dropped < 0) return 1;
  int has_truth = 0;
  if (truth_path) {
    if (tool_read_result_json(truth_path, &truth)) return 2;
    has_truth = 1;
  }
  acal_identification id;
  acal_status st = identify ? acal_identify(&problem, &o, (acal_real)alpha, &ws, &res, &id)
                            : acal_calibrate(&problem, &o, &ws, &res);
  if (st) {
    fprintf(stderr, "%s: %s: calibration failed: %s\n", prog, session, acal_strerror(st));
    if (st == ACAL_ERR_ILL_CONDITIONED) tool_print_weak(stderr, &res);
    tool_explain_failure(stderr, &problem, &o, st);
    return 1;
  }
  if (!o.skip_refinement && tool_check_fit(stderr, prog, session, &problem, &res, max_sigma0)) return 1;
  if (dropped > 0) { /* back to the session's point ids; the dropped points are null */
    for (int i = n_session_points - 1, k = res.num_points - 1; i >= 0; i--) {
      int keep = k >= 0 && orig_id[k] == i;
      for (int m = 0; m < 3; m++) {
        res.X[i][m] = keep ? res.X[k][m] : (acal_real)NAN;
        res.sigma_X[i][m] = keep ? res.sigma_X[k][m] : (acal_real)NAN;
      }
      k -= keep;
    }
    res.num_points = n_session_points;
    for (int k = 0; k < problem.num_obs; k++) problem.obs[k].point = (uint16_t)orig_id[problem.obs[k].point];
    problem.num_points = n_session_points;
  }
  tool_print_weak(stderr, &res);
  if (out) {
    FILE *f = fopen(out, "w");
    if (!f) { perror(out); return 2; }
    tool_write_result_json(f, &res, &problem, &ws, identify ? &id : NULL, 1);
    if (fclose(f)) { perror(out); return 2; }
  }
  if (json) { tool_write_result_json(stdout, &res, &problem, &ws, identify ? &id : NULL, 1); return 0; }
  const acal_summary *s = &res.summary;
  printf("activecal (%s build): %s, model %s\n", ACAL_REAL_IS_FLOAT ? "float" : "double", session,
         acal_model_name(res.model));
  printf("  stations: %d translations + %d compound + station 0; %d observations of %d points\n",
         s->translations, s->compounds, problem.num_obs, (int)problem.num_points);
  printf("  refinement: %d iterations (%s), rms %.4f px, sigma0 %.4f px, n = %d, m = %d\n",
         s->iterations, acal_stop_name(s->stop), (double)s->rms_px, (double)s->sigma0_px, s->equations, s->unknowns);
  printf("  condition of the reduced system %.3g; %d observations rejected as outliers\n", (double)s->condition, s->rejected);
  if (identify) {
    printf("  model identification (%s, alpha %g): F1 %.3f (critical %.3f), F2 %.3f (critical %.3f), %s = %d -> %s\n",
           id.station_robust ? "station-clustered Wald test" : "F-test", alpha, (double)id.F1, (double)id.F1_crit,
           (double)id.F2, (double)id.F2_crit, id.station_robust ? "stations - 1" : "n - m", id.dof, acal_model_name(id.chosen));
    printf("    sum of squares: none %.4f, radial %.4f, radial+tangential %.4f px^2\n", (double)id.cost[0],
           (double)id.cost[1], (double)id.cost[2]);
  }
  const acal_camera *c = &res.camera, *tc = &truth.camera;
  printf("camera\n");
  row("fx", c->fx, res.sigma_camera[ACAL_P_FX], has_truth, tc->fx, "px");
  row("fy", c->fy, res.sigma_camera[ACAL_P_FY], has_truth, tc->fy, "px");
  row("u0", c->u0, res.sigma_camera[ACAL_P_U0], has_truth, tc->u0, "px");
  row("v0", c->v0, res.sigma_camera[ACAL_P_V0], has_truth, tc->v0, "px");
  row("k1", c->k1, res.sigma_camera[ACAL_P_K1], has_truth, tc->k1, "px^-2");
  row("p1", c->p1, res.sigma_camera[ACAL_P_P1], has_truth, tc->p1, "px^-1");
  row("p2", c->p2, res.sigma_camera[ACAL_P_P2], has_truth, tc->p2, "px^-1");
  printf("hand-eye (X_g = R_cg X_c + t_cg)\n");
  static const char *rn[3] = {"alpha", "beta", "gamma"}, *tn[3] = {"t_x", "t_y", "t_z"};
  for (int k = 0; k < 3; k++) row(rn[k], res.rpy[k] * R2D, res.sigma_rpy[k] * R2D, has_truth, truth.rpy[k] * R2D, "deg");
  for (int k = 0; k < 3; k++) row(tn[k], res.t_cg[k], res.sigma_t[k], has_truth, truth.t_cg[k], "mm");
  if (has_truth) {
    acal_real D[9];
    acal_mat3_tmul(truth.R_cg, res.R_cg, D);
    printf("  rotation error %.5f deg, translation error %.4f mm\n", acal_rot_angle(D) * R2D,
           sqrt(pow(res.t_cg[0] - truth.t_cg[0], 2) + pow(res.t_cg[1] - truth.t_cg[1], 2) + pow(res.t_cg[2] - truth.t_cg[2], 2)));
  }
  int show = res.num_points < 8 ? res.num_points : 8;
  printf("points in <c0> (mm)%s\n", res.num_points > show ? ", first 8" : "");
  for (int i = 0; i < show; i++) {
    printf("  %3d  %10.4f %10.4f %10.4f  +- %.4f %.4f %.4f", i, res.X[i][0], res.X[i][1], res.X[i][2],
           res.sigma_X[i][0], res.sigma_X[i][1], res.sigma_X[i][2]);
    if (has_truth && i < truth.num_points)
      printf("  err %+.4f %+.4f %+.4f", res.X[i][0] - truth.X[i][0], res.X[i][1] - truth.X[i][1], res.X[i][2] - truth.X[i][2]);
    printf("\n");
  }
  return 0;
}
