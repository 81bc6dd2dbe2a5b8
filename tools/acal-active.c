/* SPDX-License-Identifier: Apache-2.0 */
/* acal-active: the whole active self-calibration (initial motions, initial
 * calibration, identification, planned motions, final calibration) driven
 * through the library's state machine against the simulated cell. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "render.h"
#include "sim.h"

static const char *usage =
  "usage: acal-active [options]\n"
  "Run the complete active procedure (acal_active_*) against the simulated cell\n"
  "of acal-sim: the state machine asks for flange poses, the simulated robot\n"
  "moves there (with its noise) and the simulated camera reports the points.\n"
  "Prints the initial and the final calibration beside the truth.\n"
  "\n"
  "  --points N          points (default 2)\n"
  "  --distortion M      M0 (default), M1, M2\n"
  "  --lens L, --opencv-coeffs K1,K2,P1,P2,K3  OpenCV's lens instead (acal-sim\n"
  "                      --help): the procedure then estimates OpenCV's lens and\n"
  "                      identifies among its nested models\n"
  "  --noise PX          image noise (default 0.5)\n"
  "  --robot-noise-t MM  robot translation noise along Y_g (default 0.05)\n"
  "  --robot-noise-r DEG robot rotation noise about Y_g (default 0.03)\n"
  "  --seed N            (default 1)\n"
  "  --mount M           eye-in-hand (default) | eye-to-hand: acal-sim's static-camera\n"
  "                      cell; the initial rotations turn the gripper about the points\n"
  "  --images            the camera's observations from rendered frames tracked\n"
  "                      along the robot's path (acald's simulated camera: discs\n"
  "                      of acal-render's look, the tracker), not the exact\n"
  "                      projections plus --noise\n"
  RENDER_OPTIONS_HELP
  "  --no-plan           stop after the initial calibration\n"
  "  --levels L          depth levels of the plan, 1..5 (default 5)\n"
  TOOL_ACTIVE_HELP
  "  --speed-mm-s V      robot time model: translation speed (default 100)\n"
  "  --speed-deg-s V     rotation speed (default 30)\n"
  "  --settle-s S        settle time after each move (default 1)\n"
  "  --capture-s S       capture time at each station (default 0.5)\n"
  "  --gm-sigma          Gauss-Markov sigmas and the paper's F-test instead of\n"
  "                      the station-clustered sigmas and Wald test (default)\n"
  "  --robot-sigma       sigmas (and the Wald test) with the robot's flange pose\n"
  "                      noise modelled (acal_covariance_robot_noise())\n"
  TOOL_RESIDUAL_HELP
  "  -o, --out FILE      write the final result JSON\n"
  "  -h, --help          this text\n"
  "Exit status: 0 calibrated, 1 the procedure failed (reason on stderr), 2 bad arguments.\n";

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
  for (int k = 1; k < argc; k++) {
    const char *a = argv[k], *v = (k + 1 < argc) ? argv[k + 1] : NULL;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) { fputs(usage, stdout); return 0; }
#define NEED() do { if (!v) { fprintf(stderr, "%s: %s needs a value (see --help)\n", prog, a); return 2; } k++; } while (0)
    if (strcmp(a, "--motions") && tool_sim_option(prog, argc, argv, &k, &c)) continue;
    if (render_option(prog, argc, argv, &k, &rc)) continue;
    if (tool_residual_option(prog, argc, argv, &k, &cfg.options.residual)) continue;
    if (tool_active_option(prog, argc, argv, &k, &cfg)) continue;
    if (!strcmp(a, "--no-plan")) cfg.plan = 0;
    else if (!strcmp(a, "--images")) images = 1;
    else if (!strcmp(a, "--gm-sigma")) cfg.options.station_robust_sigma = 0;
    else if (!strcmp(a, "--robot-sigma")) cfg.options.station_robust_sigma = ACAL_SIGMA_ROBOT_NOISE;
    else if (!strcmp(a, "--levels")) { NEED(); cfg.depth_levels = (int)tool_arg_long(prog, a, v, 1, 5); }
    else if (!strcmp(a, "--speed-mm-s") || !strcmp(a, "--speed-deg-s") || !strcmp(a, "--settle-s") || !strcmp(a, "--capture-s")) {
      NEED();
      double x = tool_arg_double(prog, a, v);
      int rate = a[2] == 's' && a[3] == 'p';
      if (!(rate ? x > 0 : x >= 0)) { fprintf(stderr, "%s: %s must be %s\n", prog, a, rate ? "> 0" : ">= 0"); return 2; }
      acal_real *dst = !strcmp(a, "--speed-mm-s") ? &cfg.robot.speed_mm_s : !strcmp(a, "--speed-deg-s") ? &cfg.robot.speed_deg_s
                       : !strcmp(a, "--settle-s") ? &cfg.robot.settle_s : &cfg.robot.capture_s;
      *dst = (acal_real)x;
    }
    else if (!strcmp(a, "-o") || !strcmp(a, "--out")) { NEED(); out = v; }
    else { fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, a); return 2; }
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
