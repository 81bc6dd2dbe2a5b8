/* SPDX-License-Identifier: Apache-2.0 */
/* acal-compare: do two calibration results agree, in units of the
 * reference's own sigmas, and do their sigmas agree? */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"

static const char synopsis[] =
  "usage: acal-compare REFERENCE.json RESULT.json [--sigmas S] [--sigma-ratio Q]\n"
  "Compare a result with a reference result (both in the result JSON format):\n"
  "camera parameters, hand-eye rotation and translation, points, and the\n"
  "sigmas of them all.  Each difference is printed in units of the reference's\n"
  "sigma (a point coordinate: in units of its own sigma).  They agree when every\n"
  "difference is within S sigmas (default 0.05) and every sigma of the result is\n"
  "within a factor Q of the reference's, 1/Q <= result/reference <= Q (default\n"
  "1.1).  The reference needs a complete \"sigma\" object, points included\n"
  "(acal-calibrate writes one); sigmas the result leaves out are listed as not\n"
  "compared.  A point null in both (dropped by the calibrations) is not compared;\n"
  "null in one only is a difference.\n";
enum { OPT_SIGMAS = 1, OPT_SIGMA_RATIO };
static const tool_opt options[] = {
  {"sigmas", "S", OPT_SIGMAS, "values agree within S of the reference's sigmas (default 0.05)"},
  {"sigma-ratio", "Q", OPT_SIGMA_RATIO, "sigmas agree within a factor Q, Q >= 1 (default 1.1)"},
  TOOL_OPT_END};
static const char epilog[] = "Exit status: 0 agree, 1 differ, 2 bad input.\n";

static acal_result ref, res;

/* The ratio of two sigmas and whether it is within the band: a zero sigma
 * (a parameter the model excludes) agrees only with a zero. */
static int ratio_ok(double ref_s, double res_s, double band, double *ratio) {
  if (ref_s <= 0) { *ratio = res_s <= 0 ? 1 : INFINITY; return res_s <= 0; }
  *ratio = res_s / ref_s;
  return *ratio >= 1 / band && *ratio <= band;
}

int main(int argc, char **argv) {
  const char *a = NULL, *b = NULL;
  double tol = 0.05, band = 1.1;
  tool_args args = {"acal-compare", synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case OPT_SIGMAS: tol = tool_arg_double("acal-compare", args.given, args.value); break;
    case OPT_SIGMA_RATIO:
      band = tool_arg_double("acal-compare", args.given, args.value);
      if (!(band >= 1)) { fprintf(stderr, "acal-compare: --sigma-ratio must be at least 1, got %g\n", band); return 2; }
      break;
    default: /* TOOL_ARGS_POSITIONAL */
      if (!a) a = args.value; else if (!b) b = args.value;
      else { fprintf(stderr, "acal-compare: two files only\n"); return 2; }
    }
  }
  if (!a || !b) { fprintf(stderr, "acal-compare: two result files needed\n"); tool_print_help(stderr, &args); return 2; }
  tool_result_file ia, ib;
  if (tool_read_result_file(a, &ref, &ia) || tool_read_result_file(b, &res, &ib)) return 2;
  if (!ref.has_covariance) { fprintf(stderr, "acal-compare: %s has no sigma object\n", a); return 2; }
  const acal_lens lens = (acal_lens)ref.camera.lens; /* the parameters of its lens */
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
    if (acal_param_of_lens(k, lens) && !(ia.sigma_have & (1u << k))) { fprintf(stderr, "acal-compare: %s: the sigma object has no %s\n", a, acal_params[k].symbol); return 2; }
  if (!ia.sigma_points) { fprintf(stderr, "acal-compare: %s: the sigma object has no sigma for every point\n", a); return 2; }
  if (ref.num_points != res.num_points) { fprintf(stderr, "acal-compare: %d vs %d points\n", ref.num_points, res.num_points); return 1; }
  double worst = 0;
  int bad = 0;
  printf("%-8s %16s %16s %12s %10s\n", "param", "reference", "result", "difference", "sigmas");
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    const acal_param_info *q = &acal_params[k];
    if (!acal_param_of_lens(k, lens)) continue;
    if (q->kind == ACAL_PARAM_ROTATION) {
      if (q->index) continue;
      /* one row for the rotation: the angle between the two, against the
       * smallest rpy sigma */
      acal_real D[9];
      acal_mat3_tmul(ref.R_cg, res.R_cg, D);
      double ang = acal_rot_angle(D), srot = fmin(fmin(ref.sigma_rpy[0], ref.sigma_rpy[1]), ref.sigma_rpy[2]);
      if (srot > 0) {
        double n = ang / srot;
        if (n > worst) worst = n;
        printf("%-8s %16s %16s %12.4g %10.4f  (angle, deg; vs the smallest rpy sigma)\n", "R_cg", "", "", ang * ACAL_RAD2DEG, n);
      }
      continue;
    }
    double s = acal_param_sigma(&ref, k), va = acal_param_value(&ref, k), vb = acal_param_value(&res, k), d = vb - va;
    if (s <= 0) { if (d != 0) bad++; continue; } /* excluded by the model: both must be 0 */
    double n = fabs(d) / s;
    if (n > worst) worst = n;
    printf("%-8s %16.9g %16.9g %12.4g %10.4f\n", q->name, va, vb, d, n);
  }
  double pmax = 0, pworst = 0;
  int pi = 0, dropped = 0; /* null points: dropped by both calibrations, or by one (a difference) */
  for (int i = 0; i < ref.num_points; i++) {
    const int na = !isfinite((double)ref.X[i][0]), nb = !isfinite((double)res.X[i][0]);
    if (na || nb) {
      dropped += na && nb;
      if (na != nb) { bad++; printf("point %d: dropped in the %s only\n", i, na ? "reference" : "result"); }
      continue;
    }
    for (int k = 0; k < 3; k++) {
      double d = fabs((double)res.X[i][k] - (double)ref.X[i][k]), s = ref.sigma_X[i][k];
      double n = s > 0 ? d / s : (d > 0 ? INFINITY : 0);
      pmax = fmax(pmax, d);
      if (n > pworst) { pworst = n; pi = i; }
    }
  }
  if (pworst > worst) worst = pworst;
  printf("points: largest coordinate difference %.4g mm; largest in sigmas %.4f (point %d)\n", pmax, pworst, pi);
  if (dropped) printf("points: %d dropped in both (null), not compared\n", dropped);

  /* the sigmas themselves, result / reference */
  double rlo = 1, rhi = 1;
  int compared = 0;
  printf("%-8s %16s %16s %12s\n", "sigma", "reference", "result", "ratio");
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    const acal_param_info *q = &acal_params[k];
    double sa = acal_param_sigma(&ref, k) * q->scale, sb = acal_param_sigma(&res, k) * q->scale, r;
    if (!acal_param_of_lens(k, lens)) continue;
    if (!(ib.sigma_have & (1u << k))) { printf("%-8s %16.6g %16s %12s  (not in the result)\n", q->symbol, sa, "-", "-"); continue; }
    if (!ratio_ok(sa, sb, band, &r)) bad++;
    compared++;
    if (sa > 0 || sb > 0) { rlo = fmin(rlo, r); rhi = fmax(rhi, r); }
    printf("%-8s %16.6g %16.6g %12.6g  %s\n", q->symbol, sa, sb, r, acal_param_unit(k, lens));
  }
  if (ib.sigma_points) {
    double plo = 1, phi = 1;
    int n = 0;
    for (int i = 0; i < ref.num_points; i++)
      for (int k = 0; k < 3 && isfinite((double)ref.X[i][0]) && isfinite((double)res.X[i][0]); k++, n++) {
        double r;
        if (!ratio_ok(ref.sigma_X[i][k], res.sigma_X[i][k], band, &r)) bad++;
        plo = fmin(plo, r); phi = fmax(phi, r);
      }
    compared += n;
    rlo = fmin(rlo, plo); rhi = fmax(rhi, phi);
    printf("points: sigma ratios %.6g .. %.6g\n", plo, phi);
  } else {
    printf("points: sigmas not in the result\n");
  }
  int agree = worst <= tol && !bad;
  printf("largest difference %.4f sigmas (tolerance %.4g); %d sigma ratios %.4f .. %.4f (band %.4g): %s\n", worst, tol,
         compared, rlo, rhi, band, agree ? "agree" : "DIFFER");
  return agree ? 0 : 1;
}
