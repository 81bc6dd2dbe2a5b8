/* acal-compare: do two calibration results agree, in units of the
 * reference's own sigmas? */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"

static const char *usage =
  "usage: acal-compare REFERENCE.json RESULT.json [--sigmas S]\n"
  "Compare a result with a reference result (both in the result JSON format):\n"
  "camera parameters, hand-eye rotation and translation, points.  Each\n"
  "difference is printed in units of the reference's sigma; they agree when\n"
  "every one is within S sigmas (default 0.05).  The reference needs a \"sigma\"\n"
  "object (acal-calibrate writes one).\n"
  "Exit status: 0 agree, 1 differ, 2 bad input.\n";

static acal_result ref, res;

int main(int argc, char **argv) {
  const char *a = NULL, *b = NULL;
  double tol = 0.05;
  for (int k = 1; k < argc; k++) {
    if (!strcmp(argv[k], "-h") || !strcmp(argv[k], "--help")) { fputs(usage, stdout); return 0; }
    if (!strcmp(argv[k], "--sigmas") && k + 1 < argc) { tol = tool_arg_double("acal-compare", "--sigmas", argv[++k]); continue; }
    if (argv[k][0] == '-') { fprintf(stderr, "acal-compare: unknown option '%s'\n%s", argv[k], usage); return 2; }
    if (!a) a = argv[k]; else if (!b) b = argv[k];
    else { fprintf(stderr, "acal-compare: two files only\n"); return 2; }
  }
  if (!a || !b) { fputs(usage, stderr); return 2; }
  if (tool_read_result_json(a, &ref) || tool_read_result_json(b, &res)) return 2;
  if (!ref.has_covariance) { fprintf(stderr, "acal-compare: %s has no sigma object\n", a); return 2; }
  if (ref.num_points != res.num_points) { fprintf(stderr, "acal-compare: %d vs %d points\n", ref.num_points, res.num_points); return 1; }
  double worst = 0;
  int bad = 0;
  printf("%-8s %16s %16s %12s %10s\n", "param", "reference", "result", "difference", "sigmas");
  for (int k = 0; k < ACAL_NUM_CAMERA; k++) {
    double s = ref.sigma_camera[k], va = acal_param_value(&ref, k), vb = acal_param_value(&res, k), d = vb - va;
    if (s <= 0) { if (d != 0) bad++; continue; } /* excluded by the model: both must be 0 */
    double n = fabs(d) / s;
    if (n > worst) worst = n;
    printf("%-8s %16.9g %16.9g %12.4g %10.4f\n", acal_params[k].name, va, vb, d, n);
  }
  acal_real D[9];
  acal_mat3_tmul(ref.R_cg, res.R_cg, D);
  double ang = acal_rot_angle(D), srot = fmin(fmin(ref.sigma_rpy[0], ref.sigma_rpy[1]), ref.sigma_rpy[2]);
  if (srot > 0) {
    double n = ang / srot;
    if (n > worst) worst = n;
    printf("%-8s %16s %16s %12.4g %10.4f  (angle, deg; vs the smallest rpy sigma)\n", "R_cg", "", "", ang * ACAL_RAD2DEG, n);
  }
  for (int k = ACAL_P_T1; k <= ACAL_P_T3; k++) {
    double s = acal_param_sigma(&ref, k), va = acal_param_value(&ref, k), vb = acal_param_value(&res, k), d = vb - va;
    if (s <= 0) continue;
    double n = fabs(d) / s;
    if (n > worst) worst = n;
    printf("%-8s %16.9g %16.9g %12.4g %10.4f\n", acal_params[k].name, va, vb, d, n);
  }
  double pmax = 0;
  for (int i = 0; i < ref.num_points; i++)
    for (int k = 0; k < 3; k++) pmax = fmax(pmax, fabs((double)res.X[i][k] - (double)ref.X[i][k]));
  printf("points: largest coordinate difference %.4g mm\n", pmax);
  printf("largest difference %.4f sigmas (tolerance %.4g): %s\n", worst, tol, (worst <= tol && !bad) ? "agree" : "DIFFER");
  return (worst <= tol && !bad) ? 0 : 1;
}
