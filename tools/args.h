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

/* The options several tools share, as tables (options.h): the simulated
 * cell's (--points, --motions, --distortion, --noise, --robot-noise-t/-r/
 * -axes, --seed, --cap-deg, --mount, --lens, --opencv-coeffs), --residual,
 * and the active procedure's (--planner ... --identify-k3).  A tool lists the group's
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
#endif
