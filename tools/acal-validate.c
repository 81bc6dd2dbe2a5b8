/* SPDX-License-Identifier: Apache-2.0 */
/* acal-validate: how well a calibration predicts a new recording of the same
 * cell, from its robot poses alone. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"

static const char synopsis[] =
  "usage: acal-validate RESULT.json SESSION [options]\n"
  "Predict every observation of SESSION, a new recording of the cell RESULT.json\n"
  "was calibrated in, from its robot poses alone: the result's camera, hand-eye\n"
  "transform (eye-to-hand: camera -> base) and points in the frame they are fixed\n"
  "in (points_base; eye-to-hand the flange frame's points), no calibration.\n"
  "Prints the rms and 95th percentile of the 2-D error, in px and in mm at the\n"
  "point's depth, per station and overall; the session's points that the result\n"
  "does not have are counted and named.\n"
  ;
enum { OPT_MAX_RMS_PX = 1 };
static const tool_opt options[] = {
  {"max-rms-px", "X", OPT_MAX_RMS_PX, "a check: exit 1 if the overall rms (2-D) is above X px"},
  TOOL_OPT_END};
static const char epilog[] =
  "Exit status: 0 predicted (and, with --max-rms-px, within it), 1 above\n"
  "--max-rms-px, 2 bad input (file:line: reason) or bad arguments.\n";

static acal_problem problem;
static acal_result res;
static tool_xval xval;
static acal_real Xu[ACAL_MAX_POINTS][3];
static uint8_t known[ACAL_MAX_POINTS];

int main(int argc, char **argv) {
  const char *prog = "acal-validate", *result = NULL, *session = NULL;
  double max_rms = -1;
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL:
      if (!result) result = args.value;
      else if (!session) session = args.value;
      else { fprintf(stderr, "%s: too many files (see --help)\n", prog); return 2; }
      break;
    case OPT_MAX_RMS_PX:
      max_rms = tool_arg_double(prog, args.given, args.value);
      if (!(max_rms > 0)) { fprintf(stderr, "%s: --max-rms-px must be > 0 px\n", prog); return 2; }
      break;
    }
  }
  if (!result || !session) {
    fprintf(stderr, "%s: %s needed\n", prog, !result ? "a result JSON" : "a session file");
    tool_print_help(stderr, &args);
    return 2;
  }
  tool_result_file info;
  int n = 0;
  if (tool_read_result_file(result, &res, &info)) return 2;
  int rc = tool_read_result_user_points(result, Xu, ACAL_MAX_POINTS, &n);
  if (rc < 0) return 2;
  if (rc > 0) {
    fprintf(stderr, "%s: %s has no points in the frame they are fixed in (points_base, or points with points_frame "
            "\"gripper\"): written without its session?\n", prog, result);
    return 2;
  }
  if (tool_load_session(session, &problem)) return 2;
  if (info.mount != problem.mount) {
    fprintf(stderr, "%s: %s is %s, %s %s\n", prog, result, acal_mount_name(info.mount), session, acal_mount_name(problem.mount));
    return 2;
  }
  for (int i = 0; i < n; i++) known[i] = isfinite((double)Xu[i][0]);
  tool_xval_init(&xval, 0);
  for (int j = 0; j < problem.num_stations; j++)
    tool_xval_add_station(&xval, &problem, j, -1, &res.camera, res.R_cg, res.t_cg, (const acal_real(*)[3])Xu, known);
  tool_xval_finish(&xval);
  printf("%s predicted by %s (%s, model %s) from its robot poses\n", session, result, acal_mount_name(problem.mount),
         acal_model_name(res.model));
  tool_xval_print(stdout, &xval);
  if (!xval.obs) { fprintf(stderr, "%s: %s: none of the session's points is in %s\n", prog, session, result); return 2; }
  if (max_rms > 0 && !(xval.rms_px <= max_rms)) {
    fprintf(stderr, "%s: %s: rms %.3f px is above --max-rms-px %g\n", prog, session, xval.rms_px, max_rms);
    return 1;
  }
  return 0;
}
