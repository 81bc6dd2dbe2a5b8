/* SPDX-License-Identifier: Apache-2.0 */
/* Option values, and the option groups several tools share (--residual,
 * the active procedure's, the simulated cell's). */
#include "common.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int tool_parse_param_list(const char *prog, const char *opt, const char *s, acal_real out[ACAL_NUM_GLOBAL]) {
  char buf[512];
  if (strlen(s) >= sizeof buf) { fprintf(stderr, "%s: %s: value too long\n", prog, opt); return -1; }
  strcpy(buf, s);
  for (char *save = NULL, *item = strtok_r(buf, ",", &save); item; item = strtok_r(NULL, ",", &save)) {
    char *eq = strchr(item, '=');
    if (!eq) { fprintf(stderr, "%s: %s: '%s' is not NAME=VALUE\n", prog, opt, item); return -1; }
    *eq = 0;
    int k = 0;
    while (k < ACAL_NUM_GLOBAL && strcmp(acal_params[k].name, item)) k++;
    if (k == ACAL_NUM_GLOBAL) { fprintf(stderr, "%s: %s: unknown parameter '%s' (fx, u0, k1, rot_x, t_z, ...)\n", prog, opt, item); return -1; }
    char *end;
    double v = strtod(eq + 1, &end);
    if (end == eq + 1 || *end || !(v >= 0) || !isfinite(v)) { fprintf(stderr, "%s: %s: '%s' is not a number >= 0\n", prog, opt, eq + 1); return -1; }
    out[k] = (acal_real)(v / acal_params[k].scale);
  }
  return 0;
}
long tool_arg_long(const char *prog, const char *opt, const char *s, long lo, long hi) {
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (errno || end == s || *end || v < lo || v > hi) {
    fprintf(stderr, "%s: %s expects an integer in %ld..%ld, got '%s' (see --help)\n", prog, opt, lo, hi, s);
    exit(2);
  }
  return v;
}

void tool_arg_size(const char *prog, const char *opt, const char *s, int lo, int maxw, int maxh, int *w, int *h) {
  int a, b;
  char extra;
  if (sscanf(s, "%dx%d%c", &a, &b, &extra) != 2 || a < lo || b < lo || a > maxw || b > maxh) {
    fprintf(stderr, "%s: %s expects WxH, %dx%d .. %dx%d, got '%s' (see --help)\n", prog, opt, lo, lo, maxw, maxh, s);
    exit(2);
  }
  *w = a;
  *h = b;
}
double tool_arg_double(const char *prog, const char *opt, const char *s) {
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno || end == s || *end || !isfinite(v)) {
    fprintf(stderr, "%s: %s expects a number, got '%s' (see --help)\n", prog, opt, s);
    exit(2);
  }
  return v;
}

/* "a, b or c" of n names into buf */
static const char *name_list(char *buf, size_t size, const char *const *names, int n) {
  size_t len = 0;
  buf[0] = 0;
  for (int k = 0; k < n; k++)
    len += (size_t)snprintf(buf + (len < size ? len : size - 1), len < size ? size - len : 1, "%s%s", k == 0 ? "" : k == n - 1 ? " or " : ", ", names[k]);
  return buf;
}

acal_model tool_arg_model(const char *prog, const char *opt, const char *s, acal_lens lens, const char *extra) {
  acal_model m;
  if (!acal_model_parse(s, lens, &m)) return m;
  for (int l = 0; l <= ACAL_LENS_LAST; l++)
    if (l != (int)lens && !acal_model_parse(s, (acal_lens)l, &m)) {
      fprintf(stderr, "%s: %s %s needs --lens %s\n", prog, opt, s, acal_lens_name((acal_lens)l));
      exit(2);
    }
  const char *names[2 * ACAL_LENS_MAX_MODELS + 2];
  int n = 0;
  if (extra) names[n++] = extra;
  const acal_lens_info *li = &acal_lenses[lens];
  for (int k = 0; k < li->num_models; k++) names[n++] = acal_model_name(li->models[k]);
  for (int k = 0; k < li->num_models; k++) if (acal_model_alias(li->models[k])) names[n++] = acal_model_alias(li->models[k]);
  if (!acal_model_alias(acal_lens_full_model(lens))) names[n++] = "full";
  char buf[256];
  fprintf(stderr, "%s: %s expects %s (--lens %s), not '%s'\n", prog, opt, name_list(buf, sizeof buf, names, n), acal_lens_name(lens), s);
  exit(2);
}

acal_lens tool_arg_lens(const char *prog, const char *opt, const char *s) {
  acal_lens l;
  if (!acal_lens_parse(s, &l)) return l;
  const char *names[ACAL_LENS_LAST + 1];
  for (int k = 0; k <= ACAL_LENS_LAST; k++) names[k] = acal_lens_name((acal_lens)k);
  char buf[128];
  fprintf(stderr, "%s: %s expects %s, not '%s'\n", prog, opt, name_list(buf, sizeof buf, names, ACAL_LENS_LAST + 1), s);
  exit(2);
}

int32_t tool_arg_mount(const char *prog, const char *opt, const char *s) {
  int32_t m;
  if (!acal_mount_parse(s, &m)) return m;
  const char *names[ACAL_MOUNT_LAST + 1];
  for (int k = 0; k <= ACAL_MOUNT_LAST; k++) names[k] = acal_mount_name(k);
  char buf[128];
  fprintf(stderr, "%s: %s expects %s, not '%s'\n", prog, opt, name_list(buf, sizeof buf, names, ACAL_MOUNT_LAST + 1), s);
  exit(2);
}
const tool_opt tool_active_opts[] = {
  {"planner", "P", TOOL_OPT_PLANNER,
   "optimal (default): each next station the one whose predicted\nobservations shrink the globals' covariance most; the final\n"
   "calibration uses the initial and the planned stations |\ngrid: the grid of depth levels, tilts and rolls (221 stations)"},
  {"steps", "K", TOOL_OPT_STEPS, "initial motions +-1..K steps an axis, 1 + 12 K stations\n(default 1 for optimal, 4 for grid)"},
  {"step-mm", "MM", TOOL_OPT_STEP_MM, "initial translation step (default 30 / steps; grid 60 / steps)"},
  {"step-deg", "DEG", TOOL_OPT_STEP_DEG, "initial rotation step (default 6 / steps; grid 12 / steps)"},
  {"max-stations", "N", TOOL_OPT_MAX_STATIONS, "optimal: plan at most N stations (default 77: 90 in all)"},
  {"replan-after", "N", TOOL_OPT_REPLAN_AFTER,
   "optimal: after N planned stations calibrate again and plan\nthe rest from that calibration (default 20; 0: one plan)"},
  {"margin-px", "PX", TOOL_OPT_MARGIN_PX, "the plan keeps every point PX inside the image (default 0:\nthe limits' 20 px)"},
  {"target-sigma", "L", TOOL_OPT_TARGET_SIGMA,
   "optimal: stop once every sigma of L (NAME=VALUE,..., e.g.\nfx=0.5,t_z=0.2; px, deg, mm) is predicted at or below it"},
  {"weights", "L", TOOL_OPT_WEIGHTS,
   "optimal: weights of the criterion sum w (sigma / sigma now)^2,\nNAME=VALUE,... (default 1, p1 and p2 5; the others 0)"},
  {"identify-k3", NULL, TOOL_OPT_IDENTIFY_K3,
   "with OpenCV's lens: plan to tell whether it needs k3, which\nk1 and k2 mimic but for a few hundredths of a pixel at the\n"
   "image corners: --weights k3=1 --margin-px 4, the whole\nstation budget (256 in all) and --robot-sigma; about 2.5x\n"
   "the default's robot time (docs/results.md).  4 px suits\nfeatures found to the edge (corners); blobs are dropped\n"
   "within their radius + 2 px of it (--images: add\n--margin-px 14).  Options after it override its parts"},
  TOOL_OPT_END};

/* The table entry of option id, for the names in messages. */
static const char *opt_given(const tool_opt *t, int id) {
  for (; t->name; t++) if (t->id == id) return t->name;
  return "?";
}

int tool_active_apply(const char *prog, int id, const char *v, acal_active_config *c) {
  char a[40];
  snprintf(a, sizeof a, "--%s", opt_given(tool_active_opts, id));
  switch (id) {
    case TOOL_OPT_IDENTIFY_K3: acal_active_config_plan_k3(c); break;
    case TOOL_OPT_PLANNER:
      if (!strcmp(v, "optimal")) c->planner = ACAL_PLANNER_OPTIMAL;
      else if (!strcmp(v, "grid")) c->planner = ACAL_PLANNER_GRID;
      else { fprintf(stderr, "%s: --planner: '%s' is not optimal or grid\n", prog, v); exit(2); }
      break;
    case TOOL_OPT_STEPS: c->steps = (int)tool_arg_long(prog, a, v, 1, 8); break;
    case TOOL_OPT_STEP_MM: c->step_mm = (acal_real)tool_arg_double(prog, a, v); break;
    case TOOL_OPT_STEP_DEG: c->step_deg = (acal_real)tool_arg_double(prog, a, v); break;
    case TOOL_OPT_MAX_STATIONS: c->info.max_stations = (int32_t)tool_arg_long(prog, a, v, 0, ACAL_MAX_STATIONS - 1); break;
    case TOOL_OPT_REPLAN_AFTER: c->replan_after = (int32_t)tool_arg_long(prog, a, v, 0, ACAL_MAX_STATIONS - 1); break;
    case TOOL_OPT_MARGIN_PX:
      c->margin_px = (acal_real)tool_arg_double(prog, a, v);
      if (!(c->margin_px >= 0)) { fprintf(stderr, "%s: --margin-px must be >= 0\n", prog); exit(2); }
      break;
    case TOOL_OPT_TARGET_SIGMA: if (tool_parse_param_list(prog, a, v, c->info.target_sigma)) exit(2); break;
    case TOOL_OPT_WEIGHTS:
      for (int q = 0; q < ACAL_NUM_GLOBAL; q++) c->info.weight[q] = 0;
      if (tool_parse_param_list(prog, a, v, c->info.weight)) exit(2);
      int weighted = 0;
      for (int q = 0; q < ACAL_NUM_GLOBAL; q++) c->info.weight[q] *= (acal_real)acal_params[q].scale; /* a weight, not a value */
      for (int q = 0; q < ACAL_NUM_GLOBAL; q++) weighted |= c->info.weight[q] > 0;
      if (!weighted) { fprintf(stderr, "%s: --weights '%s': every weight is 0, so no station would be planned\n", prog, v); exit(2); }
      break;
    default: return 0;
  }
  return 1;
}

const tool_opt tool_residual_opts[] = {
  {"residual", "R", TOOL_OPT_RESIDUAL,
   "image (default): residuals in measured pixels |\ncompensated: in the paper's compensated image, eqs. (9)-(10)"},
  TOOL_OPT_END};

int tool_residual_apply(const char *prog, int id, const char *v, int *residual) {
  if (id != TOOL_OPT_RESIDUAL) return 0;
  if (!strcmp(v, "image")) *residual = ACAL_RESIDUAL_IMAGE;
  else if (!strcmp(v, "compensated")) *residual = ACAL_RESIDUAL_COMPENSATED;
  else { fprintf(stderr, "%s: --residual expects image or compensated, not '%s'\n", prog, v); exit(2); }
  return 1;
}

const tool_opt tool_sim_opts[] = {
  {"points", "N", TOOL_OPT_POINTS, "tracked points (default 2: 16 mm apart, 180 mm away)"},
  {"motions", "SET", TOOL_OPT_MOTIONS,
   "minimal (Lemma 1: 5 translations + 2 compound),\n initial (along/about the gripper axes, default),\n"
   " large (about 143 stations), rotated (25 stations on\n a sphere cap around the points, every one rotated)"},
  {"cap-deg", "DEG", TOOL_OPT_CAP_DEG, "rotated: the cap's half-angle (default 15)"},
  {"distortion", "M", TOOL_OPT_DISTORTION, "M0|none (default), M1|radial, M2|full"},
  {"mount", "M", TOOL_OPT_MOUNT,
   "eye-in-hand (default) | eye-to-hand: the static-camera\n cell (f 1200 px, 700 mm from the points on the flange);\n"
   " --motions initial|rotated are then that cell's"},
  {"lens", "L", TOOL_OPT_LENS, "paper (default: --distortion's lens) or opencv:\n OpenCV's lens, k1 k2 p1 p2 k3 of --opencv-coeffs"},
  {"opencv-coeffs", "K1,K2,P1,P2,K3", TOOL_OPT_OPENCV_COEFFS,
   "OpenCV's coefficients (implies --lens\n opencv; default -0.11505,0.163432,0.000311,0.000261,\n -0.05768, calibrateCamera on the KUKA camera)"},
  {"noise", "PX", TOOL_OPT_NOISE, "image noise sigma per coordinate (default 0.5)"},
  {"robot-noise-t", "MM", TOOL_OPT_ROBOT_NOISE_T, "robot translation noise along Y_g (default 0.05)"},
  {"robot-noise-r", "DEG", TOOL_OPT_ROBOT_NOISE_R, "robot rotation noise about Y_g (default 0.03)"},
  {"robot-noise-axes", "A", TOOL_OPT_ROBOT_NOISE_AXES,
   "y (default): the robot noise along / about Y_g only;\n all: on every axis of the flange frame, each with\n the sigmas above"},
  {"seed", "N", TOOL_OPT_SEED, "random seed (default 1)"},
  TOOL_OPT_END};

int tool_sim_apply(const char *prog, int id, const char *v, sim_config *c) {
  char a[40];
  snprintf(a, sizeof a, "--%s", opt_given(tool_sim_opts, id));
  switch (id) {
    case TOOL_OPT_POINTS: c->points = (int)tool_arg_long(prog, a, v, 1, ACAL_MAX_POINTS); break;
    case TOOL_OPT_MOTIONS:
      if (sim_parse_motions(v, &c->motions)) { fprintf(stderr, "%s: --motions expects minimal, initial, large or rotated\n", prog); exit(2); }
      break;
    case TOOL_OPT_DISTORTION:
      if (sim_parse_lens(v, &c->model)) c->model = tool_arg_model(prog, a, v, ACAL_LENS_PAPER, "M0, M1, M2");
      break;
    case TOOL_OPT_LENS: c->lens = tool_arg_lens(prog, a, v); break;
    case TOOL_OPT_OPENCV_COEFFS: { /* k1,k2,p1,p2,k3 */
      const char *q = v;
      for (int i = 0; i < 5; i++) {
        char *end;
        errno = 0;
        c->opencv[i] = strtod(q, &end);
        if (errno || end == q || !isfinite(c->opencv[i]) || *end != (i < 4 ? ',' : 0)) {
          fprintf(stderr, "%s: --opencv-coeffs expects K1,K2,P1,P2,K3, got '%s'\n", prog, v); exit(2);
        }
        q = end + 1;
      }
      c->lens = ACAL_LENS_OPENCV;
      break;
    }
    case TOOL_OPT_NOISE: c->noise_px = tool_arg_double(prog, a, v); break;
    case TOOL_OPT_ROBOT_NOISE_T: c->robot_t_mm = tool_arg_double(prog, a, v); break;
    case TOOL_OPT_ROBOT_NOISE_R: c->robot_r_deg = tool_arg_double(prog, a, v); break;
    case TOOL_OPT_SEED: c->seed = (uint64_t)tool_arg_long(prog, a, v, 0, 0x7fffffffL); break;
    case TOOL_OPT_ROBOT_NOISE_AXES:
      if (!strcmp(v, "y")) c->robot_all_axes = 0;
      else if (!strcmp(v, "all")) c->robot_all_axes = 1;
      else { fprintf(stderr, "%s: --robot-noise-axes expects y or all\n", prog); exit(2); }
      break;
    case TOOL_OPT_MOUNT:
      c->mount = tool_arg_mount(prog, a, v);
      break;
    case TOOL_OPT_CAP_DEG:
      c->cap_deg = tool_arg_double(prog, a, v);
      if (!(c->cap_deg > 0 && c->cap_deg <= 60)) { fprintf(stderr, "%s: --cap-deg must be in (0, 60]\n", prog); exit(2); }
      break;
    default: return 0;
  }
  return 1;
}

