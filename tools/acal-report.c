/* SPDX-License-Identifier: Apache-2.0 */
/* acal-report: a calibration report to look at: residual vectors over the
 * image, per-station rms, image coverage, parameters with sigma bars, the
 * model test (F, station-clustered or robot-noise Wald), tied together in report.md
 * (plots by matplotlib). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "common.h"

static const char synopsis[] =
  "usage: acal-report SESSION RESULT.json -o DIR\n"
  "Write DIR/report.md with PNG plots: residual vectors over the image (above\n"
  "2000 observations the mean vector per image cell instead), the binned\n"
  "residual field, a residual histogram against sigma0, per-station rms, image\n"
  "coverage, parameters with their sigma bars and the model test's outcome\n"
  "(F or Wald), in the mount's frames (eye-to-hand: camera ->\n"
  "base).  The residuals are\n"
  "recomputed from the session and the result (DIR/residuals.tsv); the plots\n"
  "need /usr/bin/python3 with matplotlib\n"
  "(Debian python3-matplotlib).\n"
  ;
enum { OPT_OUT = 1 };
static const tool_opt options[] = {
  {"o|out", "DIR", OPT_OUT, "the report's directory (made if missing); required"},
  TOOL_OPT_END};
static const char epilog[] = "Exit status: 0 written, 1 plotting failed, 2 bad input or arguments.\n";

static acal_problem problem;
static acal_result res;

#ifndef ACAL_REPORT_PY
#define ACAL_REPORT_PY "tools/report.py"
#endif

int main(int argc, char **argv) {
  const char *prog = "acal-report", *session = NULL, *result = NULL, *dir = NULL;
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL:
      if (!session) session = args.value;
      else if (!result) result = args.value;
      else { fprintf(stderr, "%s: too many files\n", prog); return 2; }
      break;
    case OPT_OUT: dir = args.value; break;
    }
  }
  if (!session || !result || !dir) {
    fprintf(stderr, "%s: %s needed\n", prog, !session ? "a session file" : !result ? "a result JSON" : "-o DIR");
    tool_print_help(stderr, &args);
    return 2;
  }
  if (tool_load_session(session, &problem) || tool_read_result_json(result, &res)) return 2;
  if (res.num_points != problem.num_points) { fprintf(stderr, "%s: %s has %d points, the session %d\n", prog, result, res.num_points, (int)problem.num_points); return 2; }
  if (mkdir(dir, 0777) && errno != EEXIST) { perror(dir); return 2; }
  char path[4096];
  snprintf(path, sizeof path, "%s/residuals.tsv", dir);
  FILE *f = fopen(path, "w");
  if (!f) { perror(path); return 2; }
  fprintf(f, "# station point u v residual_u residual_v rejected(0/1, from the result's rejected list)\n");
  acal_station_frame fr;
  for (int k = 0; k < problem.num_obs; k++) {
    const acal_obs *o = &problem.obs[k];
    acal_station_frame_make(res.R_cg, res.t_cg, problem.stations[o->station].R_g0j, problem.stations[o->station].t_g0j, &fr);
    acal_real r[2];
    if (!isfinite((double)res.X[o->point][0])) continue; /* a point the calibration dropped (null) */
    if (acal_residual(&res.camera, &fr, res.X[o->point], o->u, o->v, r, 0, 0)) continue;
    /* r = compensated - predicted; the vector to draw points from the measurement to the prediction */
    fprintf(f, "%d %d %.4f %.4f %.5f %.5f %d\n", o->station, o->point, (double)o->u, (double)o->v, -(double)r[0], -(double)r[1], 0);
  }
  if (fclose(f)) { perror(path); return 2; }
  /* the plotting script: installed beside the tools (PREFIX/share/activecal),
   * else the source tree this program was built from */
  char script[4096];
  snprintf(script, sizeof script, "%s", ACAL_REPORT_PY);
  const char *slash = strrchr(argv[0], '/');
  if (slash) {
    char cand[4096];
    snprintf(cand, sizeof cand, "%.*s/../share/activecal/report.py", (int)(slash - argv[0]), argv[0]);
    FILE *t = fopen(cand, "r");
    if (t) { fclose(t); snprintf(script, sizeof script, "%s", cand); }
  }
  char cmd[16384];
  snprintf(cmd, sizeof cmd, "/usr/bin/python3 '%s' '%s' '%s' '%s'", script, dir, session, result);
  int rc = system(cmd);
  if (rc != 0) { fprintf(stderr, "%s: plotting failed (needs /usr/bin/python3 with matplotlib)\n", prog); return 1; }
  return 0;
}
