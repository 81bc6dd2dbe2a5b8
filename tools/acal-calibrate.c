/* SPDX-License-Identifier: Apache-2.0 */
/* acal-calibrate: self-calibrate camera, distortion and hand-eye transform
 * from a session file. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "robot_model.h"
#include "stations.h"

/* the stations from which the sigmas are clustered by station by default */
#define TOOL_CLUSTERED_MIN_STATIONS 3

static const char synopsis[] =
  "usage: acal-calibrate SESSION [options]\n"
  "Closed-form start and Gauss-Newton refinement of the camera's intrinsics,\n"
  "lens distortion, hand-eye transform and point coordinates, with a sigma\n"
  "for each (Gauss-Markov).\n"
  ;
enum {
  OPT_MODEL = 1,
  OPT_LENS,
  OPT_ALPHA,
  OPT_JSON,
  OPT_OUT,
  OPT_TRUTH,
  OPT_START_ONLY,
  OPT_INIT,
  OPT_FOCAL,
  OPT_ROTATED_START,
  OPT_CLOSED_FORM_START,
  OPT_TARGET_START,
  OPT_STATION_SIGMA,
  OPT_ROBOT_SIGMA,
  OPT_GM_SIGMA,
  OPT_MAX_ITERATIONS,
  OPT_TRANSLATION_DEG,
  OPT_LOSS,
  OPT_REJECT_OUTLIERS,
  OPT_W_CRITICAL,
  OPT_MIN_VIEWS,
  OPT_MAX_SIGMA0,
  OPT_MAX_CONDITION,
  OPT_TARGET_SCALE,
  OPT_DECOUPLED,
  OPT_CROSS_VALIDATE,
  OPT_REJECT_STATIONS,
  OPT_ROBOT_MODEL,
};
static const tool_opt options[] = {
  {"model", "M", OPT_MODEL,
   "auto (default): identify the distortion model by the\nF-test of Sec. III-A; or none | radial |\nradial+tangential (full)"},
  {"lens", "L", OPT_LENS,
   "paper (default): the compensation of eqs. (9)-(10),\nmodels radial and full; or opencv: OpenCV's lens\n(k1 k2 p1 p2 k3, distorting ideal points), models\nk1 | k1k2 | k1k2p1p2 | full (all five; also auto;\nor the names the results print: opencv-k1 ... opencv)"},
  {"alpha", "A", OPT_ALPHA,
   "significance of the F-test (default 0.01)"},
  {"json", NULL, OPT_JSON,
   "print the result JSON (docs/formats.md) instead of text"},
  {"o|out", "FILE", OPT_OUT,
   "also write the result JSON to FILE"},
  {"truth", "FILE", OPT_TRUTH,
   "result JSON of the true values, printed beside them"},
  {"start-only", NULL, OPT_START_ONLY,
   "the start without refinement"},
  {"init", "RESULT.json", OPT_INIT,
   "start from a guess: the camera and hand_eye of a\nresult JSON (nominal intrinsics, CAD hand-eye), the\npoints triangulated from it"},
  {"focal", "PX", OPT_FOCAL,
   "focal-length hint for the start from rotated\nstations (searched within PX/2 .. 2 PX)"},
  {"rotated-start", NULL, OPT_ROTATED_START,
   "the start from rotated stations even where the\nclosed-form start applies"},
  {"closed-form-start", NULL, OPT_CLOSED_FORM_START,
   "only the closed-form start (pure translations of one\nstation, Lemma 1), never the one from rotated stations"},
  {"target-start", NULL, OPT_TARGET_START,
   "only the start from a planar target (its homographies,\nZhang's intrinsics, AX = XB; any motions), which the\ndefault takes first where a target is seen at 3 stations\nby 4 points each"},
  {"station-sigma", NULL, OPT_STATION_SIGMA,
   "sigmas clustered by station (robot pose errors shared\nby all points of a station), as the default, and with\n--model auto the matching Wald test instead of the\nF-test"},
  {"robot-sigma", NULL, OPT_ROBOT_SIGMA,
   "sigmas with the robot's pose noise modelled (image\nnoise plus the flange's translation and rotation\nnoise, estimated from all stations) instead of\nGauss-Markov; the estimates are printed and in the\nJSON's robot_noise; with --model auto the Wald test\nwith this covariance"},
  {"gm-sigma", NULL, OPT_GM_SIGMA,
   "Gauss-Markov sigmas (independent image noise), the\ndefault below 10 stations"},
  {"max-iterations", "N", OPT_MAX_ITERATIONS,
   "refinement limit (default 50)"},
  {"translation-deg", "D", OPT_TRANSLATION_DEG,
   "rotation below which a station is a pure translation\n(default 0.05)"},
  {"loss", "L", OPT_LOSS,
   "none (default) | huber | cauchy: robust loss by IRLS"},
  {"reject-outliers", NULL, OPT_REJECT_OUTLIERS,
   "data snooping (Baarda's w-test), reject and re-solve;\nthe rejected observations are listed in the JSON"},
  {"w-critical", "W", OPT_W_CRITICAL,
   "w-test critical value (default 3.29)"},
  {"min-views", "N", OPT_MIN_VIEWS,
   "drop (with a warning naming it) every point seen at fewer\nthan N stations (default 2) or from no baseline"},
  {"max-sigma0", "PX", OPT_MAX_SIGMA0,
   "fail (exit 1) if sigma0 exceeds PX (default 5): a fit that\npoor means wrong poses or correspondences, not noise"},
  {"max-condition", "C", OPT_MAX_CONDITION,
   "fail (exit 1) if the scaled reduced system's condition\nnumber exceeds C; weak parameters are always warned about"},
  {"target-scale", "S", OPT_TARGET_SCALE,
   "the session's targets (target/tpoint lines): fixed (default,\ntheir coordinates as given) or free (each target's scale\nestimated too: a print scaled by the copier)"},
  {"decoupled", NULL, OPT_DECOUPLED,
   "with a planar target: the decoupled estimate instead of the\njoint one: camera and lens from the target's views alone,\nthe hand-eye by AX = XB from the views and the robot's\nmotions, the target's pose averaged over the stations\n(docs/algorithm.md, Targets)"},
  {"cross-validate", "K", OPT_CROSS_VALIDATE,
   "also calibrate K times (2 <= K <= stations), each time\nwithout one fold of the stations (station j is in\nfold j mod K), with the options given, and predict the\nheld-out stations' pixels from their robot poses: rms\nand 95th percentile of the 2-D error in px and in mm\nat the point's depth, per station and overall (the\nJSON's cross_validation); a fold that fails is\nreported, the exit status stays the main calibration's"},
  {"reject-stations", NULL, OPT_REJECT_STATIONS,
   "drop the stations whose image does not fit their robot pose\n(the station tests below) and calibrate again, up to 3\nrounds; the dropped stations are listed (the JSON's\nrejected_stations)"},
  {"robot-model", "auto|MM,DEG", OPT_ROBOT_MODEL,
   "the estimate under the robot model: each station's flange\npose corrected, T exp(xi), xi ~ N(0, noise), jointly with\nthe rest (maximum likelihood; the corrections in the\nJSON's station_corrections); the flange noise per axis\nestimated (auto) or given (MM,DEG), the image noise the\nstations' own fits show; sigmas from the model (kind\nrobot-model).  Not the default: it can predict held-out\nstations worse (docs/results.md); not with targets"},
  TOOL_OPT_END};
static const char epilog[] =
  "After the calibration each station is tested against its pose: the flange\n"
  "correction (mm, deg) that best fits its image, everything else held, by a\n"
  "chi-square test (6 dof) against the image noise and the flange noise the\n"
  "stations' own fits show, at --alpha over all stations (Bonferroni); the failing ones are\n"
  "listed worst first with the likely cause (swapped poses, poses shifted by\n"
  "one, a single wrong pose).\n"
  "The sigmas are clustered by station (the robot's pose errors included) from\n"
  "3 stations, Gauss-Markov below or with --gm-sigma; the output says which.\n"
  "A fit that hits the iteration limit, or gives an implausible focal length or\n"
  "principal point, fails too, with the likely causes named (pose convention,\n"
  "quaternion order, units, correspondences).\n"
  "Exit status: 0 calibrated, 1 calibration failed (reason on stderr),\n"
  "2 bad input (file:line: reason) or bad arguments.\n"
  ;

static acal_problem problem;
static acal_workspace ws;
static acal_result res, truth, guess;
static int orig_id[ACAL_MAX_POINTS];
static acal_problem session_problem, train;
static acal_workspace ws_fold;
static acal_result res_fold;
static tool_xval xval;
static tool_station_tests stests;
static tool_robot_model rmodel, rm_fold;
static acal_problem rm_problem, train_rm;
static int station_of[ACAL_MAX_STATIONS], new_of[ACAL_MAX_STATIONS], orig_round[ACAL_MAX_POINTS];
static uint8_t keep_station[ACAL_MAX_STATIONS];

/* What f (a memory stream) holds: the text after "calibration failed: " or
 * after the program's name, up to the first ".  " or newline, into why. */
static void stream_reason(FILE *f, char **buf, const char *prog, char *why, size_t n) {
  fclose(f);
  const char *s = *buf ? *buf : "", *c = strstr(s, "calibration failed: ");
  if (c) s = c + strlen("calibration failed: ");
  else if (!strncmp(s, prog, strlen(prog)) && s[strlen(prog)] == ':') s += strlen(prog) + 2;
  size_t len = strcspn(s, "\n");
  const char *stop = strstr(s, ".  ");
  if (stop && (size_t)(stop - s) < len) len = (size_t)(stop - s);
  snprintf(why, n, "%.*s", (int)len, s);
  free(*buf);
  *buf = NULL;
}

/* K-fold cross-validation of the calibration of p with the options given:
 * each fold's stations predicted by a calibration on the others, the points
 * its training sees too rarely dropped for that fold (and counted). */
static void cross_validate(const char *prog, const acal_problem *p, int folds, const acal_options *o, int identify,
                           double alpha, int min_views, double max_sigma0, const tool_robot_model *rm, tool_xval *x) {
  static uint8_t keep[ACAL_MAX_STATIONS], known[ACAL_MAX_POINTS];
  static int station_of[ACAL_MAX_STATIONS], orig[ACAL_MAX_POINTS];
  static acal_real Xu[ACAL_MAX_POINTS][3];
  tool_xval_init(x, folds);
  for (int k = 0; k < folds; k++) {
    int held = 0;
    for (int j = 0; j < p->num_stations; j++) {
      keep[j] = tool_xval_fold(j, folds) != k;
      held += !keep[j] && p->stations[j].has_pose;
    }
    if (!held) continue;
    char why[TOOL_XVAL_REASON], *buf = NULL;
    size_t len;
    acal_status st = tool_problem_stations(p, keep, &train, station_of);
    if (st) { tool_xval_fail(x, k, acal_strerror(st)); continue; }
    FILE *m = open_memstream(&buf, &len); /* the fold's warnings: counted, not printed */
    if (!m) { tool_xval_fail(x, k, "out of memory"); continue; }
    int dropped = tool_drop_rare_points(m, prog, &train, min_views, orig);
    if (dropped < 0) { stream_reason(m, &buf, prog, why, sizeof why); tool_xval_fail(x, k, why); continue; }
    x->dropped[k] = dropped;
    if (!dropped)
      for (int i = 0; i < train.num_points; i++) orig[i] = i;
    acal_identification id;
    st = identify ? acal_identify(&train, o, (acal_real)alpha, &ws_fold, &res_fold, &id) : acal_calibrate(&train, o, &ws_fold, &res_fold);
    if (st || (!o->skip_refinement && tool_check_fit(m, prog, "", &train, &res_fold, max_sigma0))) {
      stream_reason(m, &buf, prog, why, sizeof why);
      tool_xval_fail(x, k, st ? acal_strerror(st) : why);
      continue;
    }
    fclose(m);
    free(buf);
    if (rm) { /* the fold's estimate under the robot model too; its points placed by the corrected station 0 */
      rm_fold = *rm;
      st = tool_robot_model_run(&train, o, &train_rm, &ws_fold, &res_fold, NULL, &rm_fold);
      if (st) { tool_xval_fail(x, k, acal_strerror(st)); continue; }
    }
    memset(known, 0, sizeof known);
    for (int i = 0; i < res_fold.num_points; i++)
      if (acal_point_user_frame(rm ? &train_rm : &train, NULL, &res_fold, i, Xu[orig[i]], NULL) == ACAL_OK) known[orig[i]] = 1;
    for (int j = 0; j < p->num_stations; j++)
      if (!keep[j]) tool_xval_add_station(x, p, j, k, &res_fold.camera, res_fold.R_cg, res_fold.t_cg, Xu, known);
  }
  tool_xval_finish(x);
}

/* The start's figures, and on a failure of the start from rotated stations
 * the motion that would help. */
static void print_start(FILE *f, const acal_result *r, acal_status st) {
  const acal_summary *s = &r->summary;
  static const char *kind[ACAL_START_LAST + 1] = {"none", "closed form", "rotated stations", "guess", "target"};
  int failed_rotated = st >= ACAL_ERR_START_FEW_COMMON_POINTS && st <= ACAL_ERR_START_INCONSISTENT;
  if (st == ACAL_OK && s->start_used != ACAL_START_ROTATED) {
    fprintf(f, "  start: %s, reference station %d\n", kind[(unsigned)s->start_used <= ACAL_START_LAST ? s->start_used : 0], s->reference_station);
    return;
  }
  if (st != ACAL_OK && !failed_rotated && s->start_pairs == 0 && s->start_common_points == 0) return;
  fprintf(f, "  start from rotated stations: reference station %d; %d stations share 8 or more points with it"
          " (the most two stations share: %d)\n", s->reference_station, s->start_pairs, s->start_common_points);
  fprintf(f, "    largest rotation %.1f deg, rotation axes spread %.1f deg; focal length %.1f px (rival %.1f px),"
          " median angle misfit %.2f deg; %d stations agree with the hand-eye rotation\n",
          (double)s->start_rotation_deg, (double)s->start_axis_spread_deg, (double)s->start_focal_px,
          (double)s->start_focal_rival_px, (double)s->start_angle_error_deg, s->start_agreeing);
  const char *add = NULL;
  switch (st) {
    case ACAL_ERR_START_FEW_COMMON_POINTS: add = "stations that see 8 or more of the points together, or 5 pure translations of one station in 3-D"; break;
    case ACAL_ERR_START_ROTATIONS_SMALL: add = "rotations of 10 to 30 deg (the largest is above)"; break;
    case ACAL_ERR_START_AXES_PARALLEL: add = "rotations about a second axis, 30 deg or more away from the first"; break;
    case ACAL_ERR_START_FOCAL_AMBIGUOUS: add = "larger rotations about several axes, or give --focal"; break;
    case ACAL_ERR_START_INCONSISTENT: add = "nothing: check the point numbering across stations and the pose convention (T_bg, base <- flange)"; break;
    default: break;
  }
  if (add) fprintf(f, "    add %s\n", add);
}

/* After a failed calibration: whether the poses shifted by one against the
 * images calibrate (the whole pose list one line off). */
static void print_shift(FILE *f, const acal_problem *p, const acal_options *o, double max_sigma0) {
  for (int d = 1; d >= -1; d -= 2) {
    double s0 = tool_shifted_sigma0(p, o, o->model, d);
    if (s0 <= max_sigma0) {
      fprintf(f, "  the poses are shifted by one against the images (image j fits pose j%+d: sigma0 %.3g px so)\n", d, s0);
      return;
    }
  }
}

static void row(const char *name, double v, double s, int has_truth, double t, const char *unit) {
  printf("  %-8s %14.6g  +- %-11.4g", name, v, s);
  if (has_truth) printf(" true %14.6g  err %+.4g", t, v - t);
  printf(" %s\n", unit);
}

static void print_test_changed(int gm_chosen, int sigma_kind) {
  printf("    the F-test of the Gauss-Markov sigmas chooses %s: %s changed the test, and with it the model\n",
         acal_model_name(gm_chosen), sigma_kind == ACAL_SIGMA_ROBOT_NOISE ? "--robot-sigma" : "--station-sigma");
}

int main(int argc, char **argv) {
  const char *prog = "acal-calibrate", *session = NULL, *out = NULL, *truth_path = NULL;
  int json = 0, identify = 1, min_views = 2, folds = 0, reject_stations = 0, sigma_given = 0, robot_model = 0;
  const char *model_arg = NULL; /* parsed once the lens is known */
  acal_lens lens = ACAL_LENS_PAPER;
  double alpha = 0.01, max_sigma0 = 5;
  acal_options o;
  acal_options_default(&o);
  tool_args args = {prog, synopsis, {options, tool_residual_opts}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *a = args.given, *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL:
      if (session) { fprintf(stderr, "%s: one session file only (see --help)\n", prog); return 2; }
      session = v;
      break;
    case OPT_JSON: json = 1; break;
    case OPT_START_ONLY: o.skip_refinement = 1; break;
    case OPT_INIT:
      if (tool_read_result_json(v, &guess)) return 2;
      o.start = ACAL_START_GUESS;
      o.guess_camera = guess.camera;
      memcpy(o.guess_R_cg, guess.R_cg, sizeof o.guess_R_cg);
      memcpy(o.guess_t_cg, guess.t_cg, sizeof o.guess_t_cg);
      if (!(guess.camera.fx > 0) || !(guess.camera.fy > 0)) {
        fprintf(stderr, "%s: --init %s: the camera needs fx, fy > 0\n", prog, v); return 2;
      }
      break;
    case OPT_FOCAL:
      o.focal_hint_px = (acal_real)tool_arg_double(prog, a, v);
      if (!(o.focal_hint_px > 0)) { fprintf(stderr, "%s: --focal must be > 0 px\n", prog); return 2; }
      break;
    case OPT_ROTATED_START: o.start = ACAL_START_ROTATED; break;
    case OPT_CLOSED_FORM_START: o.start = ACAL_START_CLOSED_FORM; break;
    case OPT_TARGET_START: o.start = ACAL_START_TARGET; break;
    case OPT_STATION_SIGMA: o.station_robust_sigma = ACAL_SIGMA_STATION_CLUSTERED; sigma_given = 1; break;
    case OPT_ROBOT_SIGMA: o.station_robust_sigma = ACAL_SIGMA_ROBOT_NOISE; sigma_given = 1; break;
    case OPT_GM_SIGMA: o.station_robust_sigma = ACAL_SIGMA_GAUSS_MARKOV; sigma_given = 1; break;
    case OPT_OUT: out = v; break;
    case OPT_TRUTH: truth_path = v; break;
    case OPT_MAX_ITERATIONS: o.max_iterations = (int)tool_arg_long(prog, a, v, 0, 100000); break;
    case OPT_TRANSLATION_DEG: o.translation_max_deg = (acal_real)tool_arg_double(prog, a, v); break;
    case OPT_REJECT_OUTLIERS: o.reject_outliers = 1; break;
    case OPT_REJECT_STATIONS: reject_stations = 1; break;
    case OPT_ROBOT_MODEL:
      if (tool_robot_model_parse(prog, v, &rmodel)) return 2;
      robot_model = 1;
      break;
    case OPT_W_CRITICAL: o.w_critical = (acal_real)tool_arg_double(prog, a, v); break;
    case OPT_MIN_VIEWS: min_views = (int)tool_arg_long(prog, a, v, 1, ACAL_MAX_STATIONS); break;
    case OPT_MAX_SIGMA0: max_sigma0 = tool_arg_double(prog, a, v); break;
    case OPT_MAX_CONDITION: o.max_condition = (acal_real)tool_arg_double(prog, a, v); break;
    case OPT_CROSS_VALIDATE: folds = (int)tool_arg_long(prog, a, v, 2, ACAL_MAX_STATIONS); break;
    case OPT_LOSS:
      if (!strcmp(v, "none")) o.loss = ACAL_LOSS_NONE;
      else if (!strcmp(v, "huber")) o.loss = ACAL_LOSS_HUBER;
      else if (!strcmp(v, "cauchy")) o.loss = ACAL_LOSS_CAUCHY;
      else { fprintf(stderr, "%s: --loss expects none, huber or cauchy\n", prog); return 2; }
      break;
    case OPT_MODEL:
      model_arg = v;
      break;
    case OPT_LENS: lens = tool_arg_lens(prog, a, v); break;
    case OPT_DECOUPLED: o.decoupled = 1; break;
    case OPT_TARGET_SCALE:
      if (!strcmp(v, "free")) o.target_scale_free = 1;
      else if (!strcmp(v, "fixed")) o.target_scale_free = 0;
      else { fprintf(stderr, "%s: --target-scale expects fixed or free, got '%s'\n", prog, v); return 2; }
      break;
    case OPT_ALPHA:
      alpha = tool_arg_double(prog, a, v);
      if (!(alpha > 0 && alpha < 1)) { fprintf(stderr, "%s: --alpha must be in (0, 1)\n", prog); return 2; }
      break;
    default: tool_residual_apply(prog, id, v, &o.residual);
    }
  }
  if (!session) { fprintf(stderr, "%s: no session file given\n", prog); tool_print_help(stderr, &args); return 2; }
  /* --model is one of the lens's models (full: its largest); auto
   * identifies among them, from the largest */
  if (model_arg && strcmp(model_arg, "auto")) { identify = 0; o.model = tool_arg_model(prog, "--model", model_arg, lens, "auto"); }
  if (identify) o.model = acal_lens_full_model(lens);
  if (tool_load_session(session, &problem)) return 2;
  if (robot_model && (o.skip_refinement || o.decoupled || problem.num_targets)) {
    fprintf(stderr, "%s: --robot-model: not with %s\n", prog, o.skip_refinement ? "--start-only" : o.decoupled ? "--decoupled"
            : "a session's targets (its target lines): their points are no free points");
    return 2;
  }
  /* The default sigmas: a real robot's pose errors, shared by a station's
   * points, dominate its data (rwhe-kuka1: the Gauss-Markov sigmas are up
   * to 18 times too small against its split halves, the clustered ones
   * within 1.3), so clustered by station where the stations are enough for
   * it; the model still by the F-test, whose lens predicts held-out
   * stations better (docs/results.md). */
  if (!sigma_given && problem.num_stations >= TOOL_CLUSTERED_MIN_STATIONS) {
    o.station_robust_sigma = ACAL_SIGMA_STATION_CLUSTERED;
    o.f_test = 1;
  }
  if (folds) {
    if (tool_xval_check_folds(prog, session, &problem, folds)) return 2;
    session_problem = problem;
  }
  int n_session_points = problem.num_points;
  int dropped = tool_drop_rare_points(stderr, prog, &problem, min_views, orig_id);
  if (dropped < 0) return 1;
  int has_truth = 0;
  if (truth_path) {
    if (tool_read_result_json(truth_path, &truth)) return 2;
    has_truth = 1;
  }
  acal_identification id;
  /* the sigmas choose the test (robot-noise or station-clustered Wald instead
   * of the F-test), and with it, maybe, the model: run the F-test first (the
   * main run then owns ws and res) to say so */
  int gm_chosen = -1;
  if (identify && o.station_robust_sigma && !o.f_test) {
    acal_options og = o;
    og.station_robust_sigma = ACAL_SIGMA_GAUSS_MARKOV;
    if (acal_identify(&problem, &og, (acal_real)alpha, &ws, &res, &id) == ACAL_OK) gm_chosen = id.chosen;
  }
  acal_status st = identify ? acal_identify(&problem, &o, (acal_real)alpha, &ws, &res, &id)
                            : acal_calibrate(&problem, &o, &ws, &res);
  if (st) {
    fprintf(stderr, "%s: %s: calibration failed: %s\n", prog, session, acal_strerror(st));
    print_start(stderr, &res, st);
    if (st == ACAL_ERR_ILL_CONDITIONED) tool_print_weak(stderr, &problem, &res);
    tool_explain_failure(stderr, &problem, &o, st);
    print_shift(stderr, &problem, &o, max_sigma0);
    if (o.start == ACAL_START_AUTO && st >= ACAL_ERR_START_FEW_COMMON_POINTS && st <= ACAL_ERR_START_INCONSISTENT) {
      /* the rotated start was the fallback: say why the closed form did not apply too */
      acal_status sc = acal_initial_estimate(&problem, &o, &ws, &res);
      if (sc != ACAL_OK) {
        fprintf(stderr, "  the closed-form start does not apply either: %s\n", acal_strerror(sc));
        tool_explain_failure(stderr, &problem, &o, sc);
      }
    }
    return 1;
  }
  if (!dropped)
    for (int i = 0; i < problem.num_points; i++) orig_id[i] = i;
  for (int j = 0; j < problem.num_stations; j++) station_of[j] = j;
  /* the station tests before the fit's check: a wrong pose is a common
   * reason for a poor fit, and --reject-stations may mend it */
  if (!o.skip_refinement) tool_station_tests_run(&problem, &res, &o, alpha, station_of, &stests);
  if (!o.skip_refinement && !(reject_stations && stests.failing) && tool_check_fit(stderr, prog, session, &problem, &res, max_sigma0)) {
    if (stests.failing) tool_station_tests_print(stderr, &stests);
    return 1;
  }
  /* --reject-stations: the failing stations dropped (all their observations),
   * the rest renumbered, calibrated again with the same options */
  for (int round = 0; reject_stations && !o.skip_refinement && stests.failing && round < 3; round++) {
    tool_station_tests_print(stderr, &stests);
    for (int j = 0; j < problem.num_stations; j++) {
      keep_station[j] = !stests.t[j].fails;
      if (!keep_station[j]) stests.rejected[stests.num_rejected++] = station_of[j];
    }
    st = tool_problem_stations(&problem, keep_station, &train, new_of);
    if (st) { fprintf(stderr, "%s: %s: --reject-stations: %s\n", prog, session, acal_strerror(st)); return 1; }
    for (int j = 0; j < train.num_stations; j++) new_of[j] = station_of[new_of[j]];
    memcpy(station_of, new_of, sizeof station_of);
    int d2 = tool_drop_rare_points(stderr, prog, &train, min_views, orig_round);
    if (d2 < 0) return 1;
    if (d2 > 0) {
      for (int i = 0; i < train.num_points; i++) orig_id[i] = orig_id[orig_round[i]];
      dropped += d2;
    }
    problem = train;
    fprintf(stderr, "%s: %s: --reject-stations: %d station%s dropped, calibrating again\n", prog, session, stests.failing,
            stests.failing > 1 ? "s" : "");
    st = identify ? acal_identify(&problem, &o, (acal_real)alpha, &ws, &res, &id) : acal_calibrate(&problem, &o, &ws, &res);
    if (st) { fprintf(stderr, "%s: %s: calibration failed after --reject-stations: %s\n", prog, session, acal_strerror(st)); return 1; }
    tool_station_tests_run(&problem, &res, &o, alpha, station_of, &stests);
    if ((round == 2 || !stests.failing) && tool_check_fit(stderr, prog, session, &problem, &res, max_sigma0)) {
      if (stests.failing) tool_station_tests_print(stderr, &stests);
      return 1;
    }
  }
  tool_result_station_tests = o.skip_refinement ? NULL : &stests;
  if (robot_model) {
    st = tool_robot_model_run(&problem, &o, &rm_problem, &ws, &res, station_of, &rmodel);
    if (st) { fprintf(stderr, "%s: %s: --robot-model: calibration failed: %s\n", prog, session, acal_strerror(st)); return 1; }
    problem = rm_problem; /* the points placed by the corrected station 0 */
    tool_result_robot_model = &rmodel;
  }
  if (folds)
    cross_validate(prog, &session_problem, folds, &o, identify, alpha, min_views, max_sigma0, robot_model ? &rmodel : NULL, &xval);
  const tool_xval *xv = folds ? &xval : NULL;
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
  tool_print_weak(stderr, &problem, &res);
  if (out) {
    FILE *f = fopen(out, "w");
    if (!f) { perror(out); return 2; }
    tool_write_result_json_xval(f, &res, &problem, &ws, identify ? &id : NULL, 1, NULL, xv);
    if (fclose(f)) { perror(out); return 2; }
  }
  if (json) { tool_write_result_json_xval(stdout, &res, &problem, &ws, identify ? &id : NULL, 1, NULL, xv); return 0; }
  const acal_summary *s = &res.summary;
  printf("activecal (%s build): %s, model %s\n", ACAL_REAL_IS_FLOAT ? "float" : "double", session,
         acal_model_name(res.model));
  printf("  stations: %d translations + %d compound + station 0; %d observations of %d points\n",
         s->translations, s->compounds, problem.num_obs, (int)problem.num_points);
  print_start(stdout, &res, ACAL_OK);
  if (!o.skip_refinement) tool_station_tests_print(stdout, &stests);
  if (robot_model) tool_robot_model_print(stdout, &rmodel);
  printf("  refinement: %d iterations (%s), rms %.4f px per coordinate (%.4f px per point, 2-D), sigma0 %.4f px, n = %d, m = %d\n",
         s->iterations, acal_stop_name(s->stop), (double)s->rms_px, tool_rms_2d(&res), (double)s->sigma0_px, s->equations, s->unknowns);
  printf("  condition of the reduced system %.3g; %d observations rejected as outliers\n", (double)s->condition, s->rejected);
  printf("  sigmas: %s\n", tool_sigma_kind_text(s->sigma_kind));
  if (s->robot_sigma_px > 0)
    printf("  robot noise estimated: image %.4f px, flange %.4f mm and %.4f deg per axis\n", (double)s->robot_sigma_px,
           (double)s->robot_sigma_mm, (double)s->robot_sigma_deg);
  if (identify && id.num_models > 3) { /* OpenCV's nested models, each against the largest */
    printf("  model identification (%s, alpha %g, %s = %d), each model against the largest:\n",
           tool_test_name(id.station_robust, 1), alpha, id.station_robust ? "stations - 1" : "n - m", id.dof);
    for (int m = 0; m < id.num_models; m++) {
      printf("    %-16s sum of squares %.4f px^2", acal_model_name(id.models[m]), (double)id.cost[m]);
      if (m < id.num_models - 1 && id.F_crit[m] > 0) printf(", F %.3f (critical %.3f)", (double)id.F[m], (double)id.F_crit[m]);
      printf("%s\n", id.run_status[m] ? " (failed)" : "");
    }
    printf("    -> %s\n", acal_model_name(id.chosen));
    if (gm_chosen >= 0 && gm_chosen != (int)id.chosen) print_test_changed(gm_chosen, o.station_robust_sigma);
  } else if (identify) {
    printf("  model identification (%s, alpha %g): F1 %.3f (critical %.3f), F2 %.3f (critical %.3f), %s = %d -> %s\n",
           tool_test_name(id.station_robust, 1), alpha, (double)id.F1, (double)id.F1_crit,
           (double)id.F2, (double)id.F2_crit, id.station_robust ? "stations - 1" : "n - m", id.dof, acal_model_name(id.chosen));
    printf("    sum of squares: none %.4f, radial %.4f, radial+tangential %.4f px^2\n", (double)id.cost[0],
           (double)id.cost[1], (double)id.cost[2]);
    if (gm_chosen >= 0 && gm_chosen != (int)id.chosen) print_test_changed(gm_chosen, o.station_robust_sigma);
  }
  printf("camera\n");
  const acal_lens rlens = (acal_lens)res.camera.lens;
  for (int pass = 0; pass < 2; pass++) /* in slot order, the lens's parameters: camera first */
    for (int sl = 0, first = 1; sl < ACAL_NUM_GLOBAL; sl++) {
      int k = acal_param_at_slot(sl);
      const acal_param_info *q = &acal_params[k];
      if ((q->kind == ACAL_PARAM_CAMERA) != (pass == 0) || !acal_param_of_lens(k, rlens)) continue;
      if (pass == 1 && first)
        printf(problem.mount == ACAL_MOUNT_EYE_TO_HAND ? "camera -> base (eye-to-hand: X_b = R X_c + t)\n"
                                                       : "hand-eye (X_g = R_cg X_c + t_cg)\n");
      first = 0;
      row(q->symbol, acal_param_value(&res, k) * q->scale, acal_param_sigma(&res, k) * q->scale, has_truth,
          acal_param_value(&truth, k) * q->scale, acal_param_unit(k, rlens));
    }
  if (has_truth) {
    acal_real D[9];
    acal_mat3_tmul(truth.R_cg, res.R_cg, D);
    printf("  rotation error %.5f deg, translation error %.4f mm\n", acal_rot_angle(D) * ACAL_RAD2DEG,
           sqrt(pow(res.t_cg[0] - truth.t_cg[0], 2) + pow(res.t_cg[1] - truth.t_cg[1], 2) + pow(res.t_cg[2] - truth.t_cg[2], 2)));
  }
#if ACAL_MAX_TARGETS
  for (int k = 0; k < res.num_targets && k < ACAL_MAX_TARGETS; k++) {
    acal_real R[9], t[3], C[36], rpy[3];
    if (acal_target_user_frame(&problem, &ws, &res, k, R, t, C) != ACAL_OK) continue;
    acal_rot_to_rpy(R, rpy);
    int n = 0;
    for (int i = 0; i < res.num_points; i++) n += acal_point_target(&problem, i) == k;
    printf("target %d '%s' (%d points) in the %s frame (X = scale R x + t)\n", k, problem.targets[k].name, n,
           problem.mount == ACAL_MOUNT_EYE_TO_HAND ? "flange" : "base");
    printf("  t      %10.4f %10.4f %10.4f  +- %.4f %.4f %.4f mm\n", t[0], t[1], t[2], sqrt(fmax(C[0], 0)),
           sqrt(fmax(C[7], 0)), sqrt(fmax(C[14], 0)));
    printf("  rpy    %10.4f %10.4f %10.4f  +- %.4f %.4f %.4f deg (sigmas about the frame's axes)\n",
           rpy[0] * ACAL_RAD2DEG, rpy[1] * ACAL_RAD2DEG, rpy[2] * ACAL_RAD2DEG, sqrt(fmax(C[21], 0)) * ACAL_RAD2DEG,
           sqrt(fmax(C[28], 0)) * ACAL_RAD2DEG, sqrt(fmax(C[35], 0)) * ACAL_RAD2DEG);
    if (res.target_scale_free)
      printf("  scale  %10.6f  +- %.6f (estimated)\n", (double)res.target[k].scale, (double)res.sigma_target[k][6]);
  }
#endif
  int show = res.num_points < 8 ? res.num_points : 8;
  /* eye-to-hand: in the flange frame the points are fixed in (acal_point_user_frame) */
  const int to_hand = problem.mount == ACAL_MOUNT_EYE_TO_HAND;
  printf("points in %s (mm)%s\n", to_hand ? "the flange frame" : "<c0>", res.num_points > show ? ", first 8" : "");
  for (int i = 0; i < show; i++) {
    acal_real X[3], S[3], Xt[3], C[9];
    for (int k = 0; k < 3; k++) { X[k] = res.X[i][k]; S[k] = res.sigma_X[i][k]; Xt[k] = i < truth.num_points ? truth.X[i][k] : 0; }
    if (to_hand) {
      if (acal_point_user_frame(&problem, &ws, &res, i, X, C) != ACAL_OK) continue;
      for (int k = 0; k < 3; k++) S[k] = sqrt(fmax(C[4 * k], 0));
      if (has_truth && i < truth.num_points) acal_point_user_frame(&problem, NULL, &truth, i, Xt, NULL);
    }
    printf("  %3d  %10.4f %10.4f %10.4f  +- %.4f %.4f %.4f", i, X[0], X[1], X[2], S[0], S[1], S[2]);
    if (has_truth && i < truth.num_points && isfinite((double)Xt[0])) printf("  err %+.4f %+.4f %+.4f", X[0] - Xt[0], X[1] - Xt[1], X[2] - Xt[2]);
    printf("\n");
  }
  if (xv) tool_xval_print(stdout, xv);
  return 0;
}
