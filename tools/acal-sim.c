/* SPDX-License-Identifier: Apache-2.0 */
/* acal-sim: the paper's simulated robot cell (Sec. IV-A) as a session file
 * and its ground truth as result JSON. */
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "sim.h"
#include "plan_io.h"
#include "robot_model.h"
#include "render.h"

static const char synopsis[] =
  "usage: acal-sim [options]\n"
  "Simulate a camera on a robot gripper tracking points of unknown position\n"
  "(Wei, Arbter, Hirzinger 1998, Sec. IV-A) and write an acal-session file.\n"
  ;
enum { OPT_OUT = 1, OPT_TRUTH, OPT_IMAGE, OPT_PLAN, OPT_OUTLIERS, OPT_IMAGES, OPT_PERSPECTIVE_CORRECTION, OPT_TARGET };
static const tool_opt options[] = {
  {"o|out", "FILE", OPT_OUT, "session file (default: standard output)"},
  {"truth", "FILE", OPT_TRUTH, "write the true parameters as result JSON"},
  {"image", "WxH", OPT_IMAGE, "image size (default 640x480)"},
  {"plan", "FILE", OPT_PLAN, "execute a plan (acal-plan) instead of a motion set"},
  {"outliers", "F", OPT_OUTLIERS, "replace a fraction F of the observations by gross\nerrors of 10..50 px (wrong correspondences)"},
  {"images", "DIR", OPT_IMAGES,
   "observe through camera frames: render each station\n(and frames along the motion between stations) with\n"
   "acal-render's renderer, track the discs, and record\nthe tracked centres instead of noisy projections;\n"
   "the station frames go to DIR/station_NNN.pgm"},
  {"perspective-correction", NULL, OPT_PERSPECTIVE_CORRECTION,
   "with --images: correct each centre by the\nperspective offset of its disc (true normals)"},
  {"target", NULL, OPT_TARGET,
   "the points are a rigid target of known geometry: write\n'target 0 sim' and each point's true coordinates (in\n<c0>) as tpoint lines, and the target (pose identity\nin <c0>) in the truth"},
  TOOL_OPT_END};
static const char epilog[] = "Exit status: 0 written, 2 bad arguments or output error.\n";

static acal_problem problem;
static acal_plan plan;
static acal_result truth;
static tool_robot_model pose_errors; /* the truth's station_corrections */
static sim_camera camera;

int main(int argc, char **argv) {
  const char *prog = "acal-sim", *out = NULL, *truth_path = NULL;
  double outliers = 0;
  const char *images = NULL;
  int as_target = 0;
  sim_config c;
  sim_config_default(&c);
  render_config rc;
  render_config_default(&rc);
  tool_args args = {prog, synopsis, {options, tool_sim_opts, render_opts}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *a = args.given, *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL: fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", prog, v); return 2;
    case OPT_OUT: out = v; break;
    case OPT_TRUTH: truth_path = v; break;
    case OPT_IMAGES: images = v; break;
    case OPT_PERSPECTIVE_CORRECTION: camera.correct_perspective = 1; break;
    case OPT_PLAN:
      if (tool_load_plan(v, &plan)) return 2;
      c.plan = &plan;
      break;
    case OPT_OUTLIERS: outliers = tool_arg_double(prog, a, v); break;
    case OPT_TARGET: as_target = 1; break;
    case OPT_IMAGE: tool_arg_size(prog, a, v, 16, 65535, 65535, &c.width, &c.height); break;
    default: if (!tool_sim_apply(prog, id, v, &c)) render_apply(prog, id, v, &rc);
    }
  }
  if (c.noise_px < 0 || c.robot_t_mm < 0 || c.robot_r_deg < 0 || outliers < 0 || outliers > 1) {
    fprintf(stderr, "%s: noise levels must be >= 0\n", prog); return 2;
  }
  if (images) {
    if (c.width > ACAL_MAX_FRAME_WIDTH || c.height > ACAL_MAX_FRAME_HEIGHT) {
      fprintf(stderr, "%s: --images: frames above %dx%d\n", prog, ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT); return 2;
    }
    int correct = camera.correct_perspective;
    sim_camera_init(&camera, c.width, c.height, c.seed);
    camera.correct_perspective = correct;
    camera.rc = rc;
    camera.dir = images;
    c.observe = sim_camera_observe;
    c.observe_ctx = &camera;
  }
  char err[256];
  c.pose_error = pose_errors.xi;
  if (sim_generate(&c, &problem, &truth, err, sizeof err)) {
    fprintf(stderr, "%s: %s%s%s\n", prog, err, camera.err[0] ? ": " : "", camera.err); return 2;
  }
  if (images)
    fprintf(stderr, "%s: %d frames rendered and tracked; %d observations; track lost %d, ambiguous %d times at stations\n",
            prog, camera.frames, problem.num_obs, camera.lost, camera.ambiguous);
  if (outliers > 0) sim_inject_outliers(&problem, outliers, 10, 50, c.seed, NULL);
  if (as_target) { /* the points' true coordinates in <c0>: the target's pose is the identity there */
    acal_status st = acal_problem_add_target(&problem, 0, "sim", 3);
    for (int i = 0; i < truth.num_points && st == ACAL_OK; i++) st = acal_problem_add_target_point(&problem, 0, i, truth.X[i]);
    if (st == ACAL_OK) st = acal_problem_finish(&problem);
    if (st) { fprintf(stderr, "%s: --target: %s\n", prog, acal_strerror(st)); return 2; }
    truth.num_targets = 1;
    acal_mat3_identity(truth.target[0].R);
    truth.target[0].t[0] = truth.target[0].t[1] = truth.target[0].t[2] = 0;
    truth.target[0].scale = 1;
    truth.target[0].used = 1;
  }
  char comment[256];
  snprintf(comment, sizeof comment, "acal-sim --points %d --motions %s --distortion M%d --noise %g --seed %llu%s%s",
           c.points, c.motions == SIM_MINIMAL ? "minimal" : c.motions == SIM_INITIAL ? "initial" : c.motions == SIM_ROTATED ? "rotated" : "large",
           (int)c.model, c.noise_px, (unsigned long long)c.seed, images ? " --images (tracked centres)" : "", as_target ? " --target" : "");
  if (c.lens == ACAL_LENS_OPENCV) /* the lens actually simulated */
    snprintf(comment + strlen(comment), sizeof comment - strlen(comment), " --opencv-coeffs %g,%g,%g,%g,%g", c.opencv[0],
             c.opencv[1], c.opencv[2], c.opencv[3], c.opencv[4]);
  FILE *f = out ? fopen(out, "w") : stdout;
  if (!f) { perror(out); return 2; }
  if (sim_write_session(f, &problem, comment) || (out && fclose(f))) { fprintf(stderr, "%s: write error\n", prog); return 2; }
  if (truth_path) {
    FILE *t = fopen(truth_path, "w");
    if (!t) { perror(truth_path); return 2; }
    pose_errors.num = problem.num_stations;
    for (int j = 0; j < problem.num_stations; j++) pose_errors.station[j] = j, pose_errors.has[j] = 1;
    tool_result_robot_model = &pose_errors;
    tool_write_result_json(t, &truth, &problem, NULL, NULL, 0);
    tool_result_robot_model = NULL;
    if (fclose(t)) { perror(truth_path); return 2; }
  }
  return 0;
}
