/* SPDX-License-Identifier: Apache-2.0 */
/* acal-active: the whole active self-calibration (initial motions, initial
 * calibration, identification, planned motions, final calibration) driven
 * through the library's state machine against the simulated cell. */
#include <math.h>
#include <stdlib.h>
#include "common.h"
#include "render.h"
#include "sim.h"

static const char synopsis[] =
  "usage: acal-active [options]\n"
  "Run the complete active procedure (acal_active_*) against the simulated cell\n"
  "of acal-sim: the state machine asks for flange poses, the simulated robot\n"
  "moves there (with its noise) and the simulated camera reports the points.\n"
  "Prints the initial and the final calibration beside the truth.\n"
  ;
enum { OPT_IMAGES = 1, OPT_NO_PLAN, OPT_LEVELS, OPT_SPEED_MM_S, OPT_SPEED_DEG_S, OPT_SETTLE_S, OPT_CAPTURE_S, OPT_GM_SIGMA,
       OPT_ROBOT_SIGMA, OPT_OUT };
/* acal-sim's cell but its motions: the procedure chooses them. */
static const tool_opt options[] = {
  {"points", "N", TOOL_OPT_POINTS, "points (default 2)"},
  {"distortion", "M", TOOL_OPT_DISTORTION, "M0 (default), M1, M2"},
  {"lens", "L", TOOL_OPT_LENS,
   "with --opencv-coeffs K1,K2,P1,P2,K3: OpenCV's lens\ninstead (acal-sim --help): the procedure then\n"
   "estimates OpenCV's lens and identifies among its\nnested models"},
  {"opencv-coeffs", "K1,K2,P1,P2,K3", TOOL_OPT_OPENCV_COEFFS, "OpenCV's coefficients (implies --lens opencv;\nacal-sim --help)"},
  {"noise", "PX", TOOL_OPT_NOISE, "image noise (default 0.5)"},
  {"robot-noise-t", "MM", TOOL_OPT_ROBOT_NOISE_T, "robot translation noise along Y_g (default 0.05)"},
  {"robot-noise-r", "DEG", TOOL_OPT_ROBOT_NOISE_R, "robot rotation noise about Y_g (default 0.03)"},
  {"robot-noise-axes", "A", TOOL_OPT_ROBOT_NOISE_AXES,
   "y (default): the robot noise along / about Y_g only;\nall: on every axis of the flange frame, each with\nthe sigmas above"},
  {"seed", "N", TOOL_OPT_SEED, "(default 1)"},
  {"mount", "M", TOOL_OPT_MOUNT,
   "eye-in-hand (default) | eye-to-hand: acal-sim's static-camera\ncell; the initial rotations turn the gripper about the points"},
  {"images", NULL, OPT_IMAGES,
   "the camera's observations from rendered frames tracked\nalong the robot's path (acald's simulated camera: discs\n"
   "of acal-render's look, the tracker), not the exact\nprojections plus --noise"},
  {"no-plan", NULL, OPT_NO_PLAN, "stop after the initial calibration"},
  {"levels", "L", OPT_LEVELS, "depth levels of the plan, 1..5 (default 5)"},
  {"speed-mm-s", "V", OPT_SPEED_MM_S, "robot time model: translation speed (default 100)"},
  {"speed-deg-s", "V", OPT_SPEED_DEG_S, "rotation speed (default 30)"},
  {"settle-s", "S", OPT_SETTLE_S, "settle time after each move (default 1)"},
  {"capture-s", "S", OPT_CAPTURE_S, "capture time at each station (default 0.5)"},
  {"gm-sigma", NULL, OPT_GM_SIGMA,
   "Gauss-Markov sigmas and the paper's F-test instead of\nthe station-clustered sigmas and Wald test (default)"},
  {"robot-sigma", NULL, OPT_ROBOT_SIGMA,
   "sigmas (and the Wald test) with the robot's flange pose\nnoise modelled (acal_covariance_robot_noise())"},
  {"o|out", "FILE", OPT_OUT, "write the final result JSON"},
  TOOL_OPT_END};
static const char epilog[] = "Exit status: 0 calibrated, 1 the procedure failed (reason on stderr), 2 bad arguments.\n";

static acal_active act;
static acal_problem scratch;
static acal_result truth;

static int mount;
static sim_camera camera;
static int images;
static render_config rc;

static void show(const char *what, const acal_result *r, int stations) {
  const acal_camera *c = &r->camera;
  acal_real D[9];
  acal_mat3_tmul(truth.R_cg, r->R_cg, D);
  double dt = 0;
  for (int k = 0; k < 3; k++) dt += ((double)r->t_cg[k] - truth.t_cg[k]) * ((double)r->t_cg[k] - truth.t_cg[k]);
  printf("%-8s %3d stations, model %-17s fx %8.3f +- %-6.3f (err %+7.3f)  u0 %8.3f +- %-6.3f (err %+7.3f)\n", what, stations,
         acal_model_name(r->model), (double)c->fx, (double)r->sigma_camera[ACAL_P_FX], (double)(c->fx - truth.camera.fx),
         (double)c->u0, (double)r->sigma_camera[ACAL_P_U0], (double)(c->u0 - truth.camera.u0));
  if (mount == ACAL_MOUNT_EYE_TO_HAND)
    printf("%-8s camera -> base error %.4f deg, %.4f mm; sigma t %.3f %.3f %.3f mm, rpy %.4f %.4f %.4f deg\n", "",
           acal_rot_angle(D) * ACAL_RAD2DEG, sqrt(dt), (double)r->sigma_t[0], (double)r->sigma_t[1], (double)r->sigma_t[2],
           (double)r->sigma_rpy[0] * ACAL_RAD2DEG, (double)r->sigma_rpy[1] * ACAL_RAD2DEG, (double)r->sigma_rpy[2] * ACAL_RAD2DEG);
  else
    printf("%-8s hand-eye error %.4f deg, %.4f mm; sigma t_cg %.3f %.3f %.3f mm\n", "", acal_rot_angle(D) * ACAL_RAD2DEG,
           sqrt(dt), (double)r->sigma_t[0], (double)r->sigma_t[1], (double)r->sigma_t[2]);
}

int main(int argc, char **argv) {
  const char *prog = "acal-active", *out = NULL;
  sim_config c;
  sim_config_default(&c);
  acal_active_config cfg;
  acal_active_config_default(&cfg);
  render_config_default(&rc);
  tool_args args = {prog, synopsis, {options, render_opts, tool_active_opts, tool_residual_opts}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL: fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, v); return 2;
    case OPT_NO_PLAN: cfg.plan = 0; break;
    case OPT_IMAGES: images = 1; break;
    case OPT_GM_SIGMA: cfg.options.station_robust_sigma = 0; break;
    case OPT_ROBOT_SIGMA: cfg.options.station_robust_sigma = ACAL_SIGMA_ROBOT_NOISE; break;
    case OPT_LEVELS: cfg.depth_levels = (int)tool_arg_long(prog, "--levels", v, 1, 5); break;
    case OPT_SPEED_MM_S: case OPT_SPEED_DEG_S: case OPT_SETTLE_S: case OPT_CAPTURE_S: {
      const char *a = id == OPT_SPEED_MM_S ? "--speed-mm-s" : id == OPT_SPEED_DEG_S ? "--speed-deg-s"
                      : id == OPT_SETTLE_S ? "--settle-s" : "--capture-s";
      double x = tool_arg_double(prog, a, v);
      int rate = id == OPT_SPEED_MM_S || id == OPT_SPEED_DEG_S;
      if (!(rate ? x > 0 : x >= 0)) { fprintf(stderr, "%s: %s must be %s\n", prog, a, rate ? "> 0" : ">= 0"); return 2; }
      *(id == OPT_SPEED_MM_S ? &cfg.robot.speed_mm_s : id == OPT_SPEED_DEG_S ? &cfg.robot.speed_deg_s
        : id == OPT_SETTLE_S ? &cfg.robot.settle_s : &cfg.robot.capture_s) = (acal_real)x;
      break;
    }
    case OPT_OUT: out = v; break;
    default:
      if (!tool_sim_apply(prog, id, v, &c) && !render_apply(prog, id, v, &rc) && !tool_active_apply(prog, id, v, &cfg))
        tool_residual_apply(prog, id, v, &cfg.options.residual);
    }
  }
  cfg.mount = mount = c.mount;
  cfg.options.model = acal_lens_full_model((acal_lens)c.lens); /* the lens identified: its nested models */
  char err[200];
  if (sim_generate(&c, &scratch, &truth, err, sizeof err)) { fprintf(stderr, "%s: %s\n", prog, err); return 2; }
  if (images) {
    if (c.width > ACAL_MAX_FRAME_WIDTH || c.height > ACAL_MAX_FRAME_HEIGHT) {
      fprintf(stderr, "%s: --images: frames above %dx%d\n", prog, ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT); return 2;
    }
    sim_camera_init(&camera, c.width, c.height, c.seed);
    camera.step_px = 6; /* as acald's */
    camera.rc = rc;
    camera.about_points = camera.predict = c.mount == ACAL_MOUNT_EYE_TO_HAND;
    c.observe = sim_camera_observe; /* after sim_generate: the camera starts at the procedure's station 0 */
    c.observe_ctx = &camera;
  }
  int initial_stations = 0;
  if (sim_run_active(&c, &truth, &act, &cfg, &initial_stations, err, sizeof err)) {
    fprintf(stderr, "%s: %s%s%s\n", prog, err, camera.err[0] ? ": " : "", camera.err); return 1;
  }
  if (images)
    fprintf(stderr, "%s: %d frames rendered and tracked; track lost %d, ambiguous %d times at stations\n", prog, camera.frames,
            camera.lost, camera.ambiguous);
  if (c.lens == ACAL_LENS_OPENCV)
    printf("acal-active (%s build): %d points, OpenCV lens %g,%g,%g,%g,%g (%s), %.2f px noise; truth fx %.3f u0 %.3f\n",
           ACAL_REAL_IS_FLOAT ? "float" : "double", c.points, c.opencv[0], c.opencv[1], c.opencv[2], c.opencv[3], c.opencv[4],
           acal_model_name(truth.model), c.noise_px, (double)truth.camera.fx, (double)truth.camera.u0);
  else
    printf("acal-active (%s build): %d points, lens M%d, %.2f px noise; truth fx %.3f u0 %.3f\n",
           ACAL_REAL_IS_FLOAT ? "float" : "double", c.points, (int)c.model, c.noise_px, (double)truth.camera.fx, (double)truth.camera.u0);
  show("initial", &act.initial, initial_stations);
  if (cfg.plan) {
    int total = act.initial_stations + act.planned_stations;
    show("final", &act.result, cfg.planner == ACAL_PLANNER_OPTIMAL ? total : act.planned_stations);
  }
  printf("procedure: %s planner, %d initial + %d planned stations, robot time %.0f s (%.2f s a station; %g mm/s, %g deg/s, settle %g s, capture %g s)\n",
         cfg.planner == ACAL_PLANNER_OPTIMAL ? "optimal" : "grid", (int)act.initial_stations, (int)act.planned_stations,
         (double)act.robot_seconds, (double)act.robot_seconds / (act.initial_stations + act.planned_stations > 0 ? act.initial_stations + act.planned_stations : 1),
         (double)cfg.robot.speed_mm_s, (double)cfg.robot.speed_deg_s, (double)cfg.robot.settle_s, (double)cfg.robot.capture_s);
  if (cfg.identify && act.id.num_models > 3) { /* OpenCV's nested models, each against the largest */
    printf("model identification of the final data (%s):", tool_test_name(act.id.station_robust, 1));
    for (int m = 0; m + 1 < act.id.num_models; m++)
      printf(" %s %.2f (crit %.2f)%s", acal_model_name(act.id.models[m]), (double)act.id.F[m], (double)act.id.F_crit[m],
             m + 2 < act.id.num_models ? "," : "");
    printf(" -> %s\n", acal_model_name(act.id.chosen));
  } else if (cfg.identify)
    printf("model identification of the final data (%s): F1 %.2f (crit %.2f), F2 %.2f (crit %.2f) -> %s\n",
           tool_test_name(act.id.station_robust, 1), (double)act.id.F1, (double)act.id.F1_crit,
           (double)act.id.F2, (double)act.id.F2_crit, acal_model_name(act.id.chosen));
  tool_print_weak(stderr, &act.problem, &act.result);
  if (out) {
    FILE *f = fopen(out, "w");
    if (!f) { perror(out); return 2; }
    tool_procedure proc = {cfg.planner == ACAL_PLANNER_OPTIMAL ? "optimal" : "grid", (int)act.initial_stations,
                           (int)act.planned_stations, (double)act.robot_seconds};
    tool_write_result_json_procedure(f, &act.result, &act.problem, &act.ws, cfg.identify ? &act.id : NULL, 1, &proc);
    if (fclose(f)) { perror(out); return 2; }
  }
  return 0;
}
