/* SPDX-License-Identifier: Apache-2.0 */
/* acal-poses: a robot's pose file (vendor format) as session pose lines. */
#include <stdlib.h>
#include <string.h>
#include "poses.h"
#include "options.h"

static const char synopsis[] =
  "usage: acal-poses --pose-format F --units m|mm FILE\n"
  "Read the robot's flange poses T_bg (base <- flange), one per line in image\n"
  "order, and print them as session lines 'pose j tx ty tz qw qx qy qz' (mm,\n"
  "unit quaternion, qw >= 0; docs/formats.md).\n";
enum { OPT_POSE_FORMAT = 1, OPT_UNITS };
static const tool_opt options[] = {
  {"pose-format", "F", OPT_POSE_FORMAT,
   POSE_FORMATS_HELP ":\n"
   "matrix     16 numbers, row-major 4x4 (or its top 12)\n"
   "xyz-qwxyz  x y z qw qx qy qz\n"
   "xyz-qxyzw  x y z qx qy qz qw (ROS order)\n"
   "ur         x y z rx ry rz (rotation vector, radians)\n"
   "kuka       X Y Z A B C (degrees, R = Rz(A) Ry(B) Rx(C))\n"
   "abb        x y z q1 q2 q3 q4 (q1 = w)\n"
   "fanuc      X Y Z W P R (degrees, R = Rz(R) Ry(P) Rx(W))\n"
   "ic-yaml    ROS-Industrial cal_data.yaml (or its folder)\n"
   "Separators may be blanks, commas, semicolons, brackets;\n"
   "UR's 'p' of 'p[...]' is skipped; '#' starts a comment.\n"
   "A line with labels (the names above, any case, e.g. KUKA's\n"
   "'X 1.5, Y 2, Z 3, A 0, B 90, C 0') is read by label, in any\n"
   "order, each exactly once; one without, by position."},
  {"units", "m|mm", OPT_UNITS, "the unit of the positions (no default: say which)"},
  TOOL_OPT_END};
static const char epilog[] =
  "Every rejected line is reported as FILE:LINE: reason (non-finite number or\n"
  "conversion, wrong field count, unknown, repeated or missing label, non-unit\n"
  "quaternion, non-orthonormal matrix, a line over 65536 bytes).  A robot\n"
  "that moves less than 5 mm in all draws a warning about the units.\n"
  "Exit status: 0 done, 2 bad input or arguments.\n";

int main(int argc, char **argv) {
  const char *prog = "acal-poses", *file = NULL, *units = NULL;
  pose_format fmt = POSE_MATRIX;
  int have_fmt = 0;
  double mm = 0;
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case OPT_POSE_FORMAT:
      if (pose_format_parse(v, &fmt)) { fprintf(stderr, "%s: --pose-format expects %s, not '%s'\n", prog, POSE_FORMATS_HELP, v); return 2; }
      have_fmt = 1;
      break;
    case OPT_UNITS:
      if (pose_units_parse(v, &mm)) { fprintf(stderr, "%s: --units expects m or mm, not '%s'\n", prog, v); return 2; }
      units = v;
      break;
    default: /* TOOL_ARGS_POSITIONAL */
      if (file) { fprintf(stderr, "%s: one pose file only (see --help)\n", prog); return 2; }
      file = v;
    }
  }
  if (!have_fmt) { fprintf(stderr, "%s: --pose-format is required (%s)\n", prog, POSE_FORMATS_HELP); return 2; }
  if (!units) { fprintf(stderr, "%s: --units m or --units mm is required: the pose file does not say which\n", prog); return 2; }
  if (!file) { fprintf(stderr, "%s: no pose file given (see --help)\n", prog); return 2; }
  tool_pose *p;
  int n = pose_read(file, fmt, mm, &p);
  if (n < 0) return 2;
  pose_check_units(stderr, prog, p, n, units);
  for (int j = 0; j < n; j++) {
    if (p[j].image) printf("# station %d: %s\n", j, p[j].image);
    pose_write_line(stdout, j, &p[j]);
  }
  pose_free(p, n);
  return 0;
}
