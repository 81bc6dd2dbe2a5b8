/* SPDX-License-Identifier: Apache-2.0 */
/* Option values and the shared option groups (tools/args.c). */
#ifndef ACAL_TOOLS_ARGS_H
#define ACAL_TOOLS_ARGS_H
#include <stdio.h>
#include "acal/acal.h"
#include "sim.h"
#include "options.h"

/* "NAME=VALUE,..." over the globals' short names (acal_params[].name), the
 * values in the reported units (deg for rotations) into out[] in the
 * library's; the others untouched.  0, or -1 with a message on stderr. */
int tool_parse_param_list(const char *prog, const char *opt, const char *s, acal_real out[ACAL_NUM_GLOBAL]);

/* Parse an int/double option value, exiting with status 2 and a usage hint
 * on garbage. */
long tool_arg_long(const char *prog, const char *opt, const char *s, long lo, long hi);
/* "WxH" with lo <= W <= maxw, lo <= H <= maxh into *w, *h; exits with status
 * 2 and a message otherwise (as tool_arg_long). */
void tool_arg_size(const char *prog, const char *opt, const char *s, int lo, int maxw, int maxh, int *w, int *h);
double tool_arg_double(const char *prog, const char *opt, const char *s);
/* The library's names as option values (lib/lens.c), exiting with status 2
 * and a message listing the accepted names on another word.  A model is the
 * lens's (acal_model_parse); extra (NULL: none) is a word the caller takes
 * itself, listed first; another lens's model says which --lens it needs. */
acal_model tool_arg_model(const char *prog, const char *opt, const char *s, acal_lens lens, const char *extra);
acal_lens tool_arg_lens(const char *prog, const char *opt, const char *s);
int32_t tool_arg_mount(const char *prog, const char *opt, const char *s);

/* The simulated cell's options shared by the tools: --points, --motions,
 * --distortion, --noise, --robot-noise-t, --robot-noise-r, --robot-noise-axes,
 * --seed, --cap-deg, --mount, --lens, --opencv-coeffs.  If argv[*k]
 * is one, parse its value into c, advance *k past it and return 1; else 0.
 * A missing or bad value exits with status 2 and a message. */
int tool_sim_option(const char *prog, int argc, char **argv, int *k, sim_config *c);
/* The shared groups as option tables (options.h): a tool lists the group's
 * table among its own (or, for a subset, copies the entries it takes, with
 * the group's ids) and hands each id it does not know to the group's apply,
 * which returns 1 if the id was the group's (a bad value exits 2 with a
 * message), else 0. */
enum {
  TOOL_OPT_RESIDUAL = TOOL_OPT_GROUP_BASE,
  TOOL_OPT_PLANNER = TOOL_OPT_GROUP_BASE + 100, TOOL_OPT_STEPS, TOOL_OPT_STEP_MM, TOOL_OPT_STEP_DEG, TOOL_OPT_MAX_STATIONS,
  TOOL_OPT_REPLAN_AFTER, TOOL_OPT_MARGIN_PX, TOOL_OPT_TARGET_SIGMA, TOOL_OPT_WEIGHTS, TOOL_OPT_IDENTIFY_K3,
  TOOL_OPT_POINTS = TOOL_OPT_GROUP_BASE + 200, TOOL_OPT_MOTIONS, TOOL_OPT_CAP_DEG, TOOL_OPT_DISTORTION, TOOL_OPT_MOUNT,
  TOOL_OPT_LENS, TOOL_OPT_OPENCV_COEFFS, TOOL_OPT_NOISE, TOOL_OPT_ROBOT_NOISE_T, TOOL_OPT_ROBOT_NOISE_R,
  TOOL_OPT_ROBOT_NOISE_AXES, TOOL_OPT_SEED
};
extern const tool_opt tool_residual_opts[], tool_active_opts[], tool_sim_opts[];
int tool_residual_apply(const char *prog, int id, const char *v, int *residual);
int tool_active_apply(const char *prog, int id, const char *v, acal_active_config *c);
int tool_sim_apply(const char *prog, int id, const char *v, sim_config *c);
/* --residual image|compensated (acal_options.residual): 1 if argv[*k] was
 * it (value consumed), 0 if not; a bad value exits 2 with a message. */
int tool_residual_option(const char *prog, int argc, char **argv, int *k, int *residual);
/* The active procedure's options (acal-active, acal-mc --active): --planner,
 * --steps, --step-mm, --step-deg, --max-stations, --replan-after,
 * --margin-px, --target-sigma, --weights and the preset --identify-k3, into
 * c; as tool_sim_option (1 if argv[*k] was one, a bad value exits 2). */
int tool_active_option(const char *prog, int argc, char **argv, int *k, acal_active_config *c);
#define TOOL_ACTIVE_HELP \
  "  --planner P          optimal (default): each next station the one whose predicted\n" \
  "                       observations shrink the globals' covariance most; the final\n" \
  "                       calibration uses the initial and the planned stations |\n" \
  "                       grid: the grid of depth levels, tilts and rolls (221 stations)\n" \
  "  --steps K            initial motions +-1..K steps an axis, 1 + 12 K stations\n" \
  "                       (default 1 for optimal, 4 for grid)\n" \
  "  --step-mm MM         initial translation step (default 30 / steps; grid 60 / steps)\n" \
  "  --step-deg DEG       initial rotation step (default 6 / steps; grid 12 / steps)\n" \
  "  --max-stations N     optimal: plan at most N stations (default 77: 90 in all)\n" \
  "  --replan-after N     optimal: after N planned stations calibrate again and plan\n" \
  "                       the rest from that calibration (default 20; 0: one plan)\n" \
  "  --margin-px PX       the plan keeps every point PX inside the image (default 0:\n" \
  "                       the limits' 20 px)\n" \
  "  --target-sigma L     optimal: stop once every sigma of L (NAME=VALUE,..., e.g.\n" \
  "                       fx=0.5,t_z=0.2; px, deg, mm) is predicted at or below it\n" \
  "  --weights L          optimal: weights of the criterion sum w (sigma / sigma now)^2,\n" \
  "                       NAME=VALUE,... (default 1, p1 and p2 5; the others 0;\n" \
  "                       not all 0)\n" \
  "  --identify-k3        with OpenCV's lens: plan to tell whether it needs k3, which\n" \
  "                       k1 and k2 mimic but for a few hundredths of a pixel at the\n" \
  "                       image corners: --weights k3=1 --margin-px 4, the whole\n" \
  "                       station budget (256 in all) and --robot-sigma; about 2.5x\n" \
  "                       the default's robot time (docs/results.md).  4 px suits\n" \
  "                       features found to the edge (corners); blobs are dropped\n" \
  "                       within their radius + 2 px of it (--images: add\n" \
  "                       --margin-px 14).  Options after it override its parts\n"
#define TOOL_RESIDUAL_HELP \
  "  --residual R         image (default): residuals in measured pixels |\n" \
  "                       compensated: in the paper's compensated image, eqs. (9)-(10)\n"
#endif
