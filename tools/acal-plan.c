/* SPDX-License-Identifier: Apache-2.0 */
/* acal-plan: plan the second motion sequence from an initial calibration. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "plan_io.h"

static const char synopsis[] =
  "usage: acal-plan SESSION RESULT.json [options]\n"
  "From a session and its initial calibration (result JSON), plan stations\n"
  "that spread the points over the whole image at several depths and rotate\n"
  "the camera about the points (Sec. III-B; docs/planning.md), and write them\n"
  "as a plan file of flange poses; acal-sim --plan executes one.\n"
  ;
enum { OPT_OUT = 1, OPT_LEVELS, OPT_DEPTH, OPT_GRID, OPT_BOX, OPT_MAX_TILT, OPT_GAMMA, OPT_ALPHA_STEP, OPT_MARGIN };
static const tool_opt options[] = {
  {"o|out", "FILE", OPT_OUT, "plan file (default: standard output)"},
  {"levels", "L", OPT_LEVELS, "depth levels, 1..5 (default 5)"},
  {"depth", "MIN,MAX", OPT_DEPTH, "object distance range, mm (default 0.75x..1.25x the points')"},
  {"grid", "G", OPT_GRID, "G x G translations per level (default: the least giving\n25 image points per level)"},
  {"box", "X0,Y0,Z0,X1,Y1,Z1", OPT_BOX, "flange position box, base frame, mm\n(default +-200 mm around station 0)"},
  {"max-tilt", "DEG", OPT_MAX_TILT, "largest flange rotation from station 0 (default 20)"},
  {"gamma", "MAX,STEP", OPT_GAMMA, "camera tilt about the points (default 15,5)"},
  {"alpha-step", "DEG", OPT_ALPHA_STEP, "azimuth step (default 45)"},
  {"margin", "PX", OPT_MARGIN, "points stay this far inside the image (default 20)"},
  TOOL_OPT_END};
static const char epilog[] = "Exit status: 0 planned, 1 no plan possible, 2 bad input or arguments.\n";

static acal_problem problem;
static acal_result initial;
static acal_plan plan;

static int list(const char *s, double *v, int n) {
  char *end;
  for (int k = 0; k < n; k++) {
    v[k] = strtod(s, &end);
    if (end == s || (k < n - 1 && *end != ',') || (k == n - 1 && *end)) return -1;
    s = end + 1;
  }
  return 0;
}

int main(int argc, char **argv) {
  const char *prog = "acal-plan", *session = NULL, *result = NULL, *out = NULL;
  /* the limits' defaults come from the session: the values are applied once it is read */
  const char *opt[OPT_MARGIN + 1] = {NULL};
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL:
      if (!session) session = args.value;
      else if (!result) result = args.value;
      else { fprintf(stderr, "%s: too many files (see --help)\n", prog); return 2; }
      break;
    case OPT_OUT: out = args.value; break;
    default: opt[id] = args.value;
    }
  }
  if (!session || !result) {
    fprintf(stderr, "%s: %s needed\n", prog, !session ? "a session file" : "a result JSON");
    tool_print_help(stderr, &args);
    return 2;
  }
  if (tool_load_session(session, &problem) || tool_read_result_json(result, &initial)) return 2;
  if (initial.num_points != problem.num_points) {
    fprintf(stderr, "%s: %s has %d points, the session %d\n", prog, result, initial.num_points, (int)problem.num_points);
    return 2;
  }
  /* the planner needs only where the points are: a point the calibration
   * dropped (null) is left out */
  int kept = 0;
  for (int i = 0; i < initial.num_points; i++)
    if (isfinite((double)initial.X[i][0])) memmove(initial.X[kept++], initial.X[i], sizeof initial.X[i]);
  if (!kept) { fprintf(stderr, "%s: %s: every point is null (dropped)\n", prog, result); return 2; }
  initial.num_points = kept;
  acal_plan_limits lim;
  acal_plan_limits_default(&lim, &problem, &initial);
  double v[6];
  if (opt[OPT_LEVELS]) lim.depth_levels = (int)tool_arg_long(prog, "--levels", opt[OPT_LEVELS], 1, 5);
  if (opt[OPT_GRID]) lim.grid = (int)tool_arg_long(prog, "--grid", opt[OPT_GRID], 2, 15);
  if (opt[OPT_MAX_TILT]) lim.max_tilt_deg = (acal_real)tool_arg_double(prog, "--max-tilt", opt[OPT_MAX_TILT]);
  if (opt[OPT_ALPHA_STEP]) lim.alpha_step_deg = (acal_real)tool_arg_double(prog, "--alpha-step", opt[OPT_ALPHA_STEP]);
  if (opt[OPT_MARGIN]) lim.margin_px = (acal_real)tool_arg_double(prog, "--margin", opt[OPT_MARGIN]);
  if (opt[OPT_DEPTH]) {
    if (list(opt[OPT_DEPTH], v, 2)) { fprintf(stderr, "%s: --depth expects MIN,MAX\n", prog); return 2; }
    lim.min_depth = (acal_real)v[0]; lim.max_depth = (acal_real)v[1];
  }
  if (opt[OPT_GAMMA]) {
    if (list(opt[OPT_GAMMA], v, 2)) { fprintf(stderr, "%s: --gamma expects MAX,STEP\n", prog); return 2; }
    lim.gamma_max_deg = (acal_real)v[0]; lim.gamma_step_deg = (acal_real)v[1];
  }
  if (opt[OPT_BOX]) {
    if (list(opt[OPT_BOX], v, 6)) { fprintf(stderr, "%s: --box expects X0,Y0,Z0,X1,Y1,Z1\n", prog); return 2; }
    for (int k = 0; k < 3; k++) { lim.box_min[k] = (acal_real)v[k]; lim.box_max[k] = (acal_real)v[3 + k]; }
  }
  acal_status st = acal_plan_motions(&problem, &initial, &lim, &plan);
  if (st == ACAL_ERR_ARGUMENT || st == ACAL_ERR_PLAN_GRID || st == ACAL_ERR_PLAN_STEP) { fprintf(stderr, "%s: inconsistent limits: %s\n", prog, acal_strerror(st)); return 2; }
  if (st) { fprintf(stderr, "%s: %s\n", prog, acal_strerror(st)); return 1; }
  int nt = 0, nr = 0;
  for (int j = 0; j < plan.num_stations; j++) { nt += plan.st[j].kind == ACAL_PLAN_TRANSLATION; nr += plan.st[j].kind == ACAL_PLAN_ROTATION; }
  if (nt < 3 || nr < 2) {
    fprintf(stderr, "%s: the limits leave %d translations and %d rotations (%d candidates dropped): widen the box, tilt or depth range\n",
            prog, nt, nr, (int)plan.skipped);
    return 1;
  }
  char comment[200];
  snprintf(comment, sizeof comment, "acal-plan %s %s: %d stations (%d translations, %d rotations), %d candidates outside the limits",
           session, result, (int)plan.num_stations, nt, nr, (int)plan.skipped);
  FILE *f = out ? fopen(out, "w") : stdout;
  if (!f) { perror(out); return 2; }
  if (tool_write_plan(f, &plan, comment) || (out && fclose(f))) { fprintf(stderr, "%s: write error\n", prog); return 2; }
  fprintf(stderr, "%s: %d stations: %d translations, %d rotations on %d depth levels; %d candidates outside the limits\n", prog,
          (int)plan.num_stations, nt, nr, lim.depth_levels, (int)plan.skipped);
  return 0;
}
