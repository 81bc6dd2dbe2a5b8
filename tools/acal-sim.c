/* SPDX-License-Identifier: Apache-2.0 */
/* acal-sim: the paper's simulated robot cell (Sec. IV-A) as a session file
 * and its ground truth as result JSON. */
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "sim.h"
#include "plan_io.h"
#include "render.h"

static const char *usage =
  "usage: acal-sim [options]\n"
  "Simulate a camera on a robot gripper tracking points of unknown position\n"
  "(Wei, Arbter, Hirzinger 1998, Sec. IV-A) and write an acal-session file.\n"
  "\n"
  "  -o, --out FILE        session file (default: standard output)\n"
  "  --truth FILE          write the true parameters as result JSON\n"
  "  --points N            tracked points (default 2: 16 mm apart, 180 mm away)\n"
  "  --motions SET         minimal (Lemma 1: 5 translations + 2 compound),\n"
  "                        initial (along/about the gripper axes, default),\n"
  "                        large (about 143 stations), rotated (25 stations on\n"
  "                        a sphere cap around the points, every one rotated)\n"
  "  --cap-deg DEG         rotated: the cap's half-angle (default 15)\n"
  "  --distortion M        M0|none (default), M1|radial, M2|full\n"
  "  --mount M             eye-in-hand (default) | eye-to-hand: the static-camera\n"
  "                        cell (f 1200 px, 700 mm from the points on the flange);\n"
  "                        --motions initial|rotated are then that cell's\n"
  "  --lens L              paper (default: --distortion's lens) or opencv:\n"
  "                        OpenCV's lens, k1 k2 p1 p2 k3 of --opencv-coeffs\n"
  "  --opencv-coeffs K1,K2,P1,P2,K3  OpenCV's coefficients (implies --lens\n"
  "                        opencv; default -0.11505,0.163432,0.000311,0.000261,\n"
  "                        -0.05768, calibrateCamera on the KUKA camera)\n"
  "  --noise PX            image noise sigma per coordinate (default 0.5)\n"
  "  --robot-noise-t MM    robot translation noise along Y_g (default 0.05)\n"
  "  --robot-noise-r DEG   robot rotation noise about Y_g (default 0.03)\n"
  "  --robot-noise-axes A  y (default): the robot noise along / about Y_g only;\n"
  "                        all: on every axis of the flange frame, each with\n"
  "                        the sigmas above\n"
  "  --image WxH           image size (default 640x480)\n"
  "  --seed N              random seed (default 1)\n"
  "  --plan FILE           execute a plan (acal-plan) instead of a motion set\n"
  "  --outliers F          replace a fraction F of the observations by gross\n"
  "                        errors of 10..50 px (wrong correspondences)\n"
  "  --images DIR          observe through camera frames: render each station\n"
  "                        (and frames along the motion between stations) with\n"
  "                        acal-render's renderer, track the discs, and record\n"
  "                        the tracked centres instead of noisy projections;\n"
  "                        the station frames go to DIR/station_NNN.pgm\n"
  "  --perspective-correction  with --images: correct each centre by the\n"
  "                        perspective offset of its disc (true normals)\n"
  RENDER_OPTIONS_HELP
  "  -h, --help            this text\n"
  "Exit status: 0 written, 2 bad arguments or output error.\n";

static acal_problem problem;
static acal_plan plan;
static acal_result truth;
static sim_camera camera;

int main(int argc, char **argv) {
  const char *prog = "acal-sim", *out = NULL, *truth_path = NULL;
  double outliers = 0;
  const char *images = NULL;
  sim_config c;
  sim_config_default(&c);
  render_config rc;
  render_config_default(&rc);
  for (int k = 1; k < argc; k++) {
    const char *a = argv[k];
    const char *v = (k + 1 < argc) ? argv[k + 1] : NULL;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) { fputs(usage, stdout); return 0; }
#define NEED() do { if (!v) { fprintf(stderr, "%s: %s needs a value (see --help)\n", prog, a); return 2; } k++; } while (0)
    if (tool_sim_option(prog, argc, argv, &k, &c) || render_option(prog, argc, argv, &k, &rc)) continue;
    if (!strcmp(a, "-o") || !strcmp(a, "--out")) { NEED(); out = v; }
    else if (!strcmp(a, "--truth")) { NEED(); truth_path = v; }
    else if (!strcmp(a, "--images")) { NEED(); images = v; }
    else if (!strcmp(a, "--perspective-correction")) camera.correct_perspective = 1;
    else if (!strcmp(a, "--plan")) {
      NEED();
      if (tool_load_plan(v, &plan)) return 2;
      c.plan = &plan;
    } else if (!strcmp(a, "--outliers")) { NEED(); outliers = tool_arg_double(prog, a, v); }
    else if (!strcmp(a, "--image")) {
      NEED();
      tool_arg_size(prog, a, v, 16, 65535, 65535, &c.width, &c.height);
    } else { fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, a); return 2; }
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
  if (sim_generate(&c, &problem, &truth, err, sizeof err)) {
    fprintf(stderr, "%s: %s%s%s\n", prog, err, camera.err[0] ? ": " : "", camera.err); return 2;
  }
  if (images)
    fprintf(stderr, "%s: %d frames rendered and tracked; %d observations; track lost %d, ambiguous %d times at stations\n",
            prog, camera.frames, problem.num_obs, camera.lost, camera.ambiguous);
  if (outliers > 0) sim_inject_outliers(&problem, outliers, 10, 50, c.seed, NULL);
  char comment[256];
  snprintf(comment, sizeof comment, "acal-sim --points %d --motions %s --distortion M%d --noise %g --seed %llu%s",
           c.points, c.motions == SIM_MINIMAL ? "minimal" : c.motions == SIM_INITIAL ? "initial" : c.motions == SIM_ROTATED ? "rotated" : "large",
           (int)c.model, c.noise_px, (unsigned long long)c.seed, images ? " --images (tracked centres)" : "");
  if (c.lens == ACAL_LENS_OPENCV) /* the lens actually simulated */
    snprintf(comment + strlen(comment), sizeof comment - strlen(comment), " --opencv-coeffs %g,%g,%g,%g,%g", c.opencv[0],
             c.opencv[1], c.opencv[2], c.opencv[3], c.opencv[4]);
  FILE *f = out ? fopen(out, "w") : stdout;
  if (!f) { perror(out); return 2; }
  if (sim_write_session(f, &problem, comment) || (out && fclose(f))) { fprintf(stderr, "%s: write error\n", prog); return 2; }
  if (truth_path) {
    FILE *t = fopen(truth_path, "w");
    if (!t) { perror(truth_path); return 2; }
    tool_write_result_json(t, &truth, &problem, NULL, NULL, 0);
    if (fclose(t)) { perror(truth_path); return 2; }
  }
  return 0;
}
