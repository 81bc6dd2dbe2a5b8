/* SPDX-License-Identifier: Apache-2.0 */
/* The mistakes users make, in words (tools/checks.c). */
#ifndef ACAL_TOOLS_CHECKS_H
#define ACAL_TOOLS_CHECKS_H
#include <stdio.h>
#include "acal/acal.h"

/* Print one line per weak parameter to f (nothing if none): a warning with
 * the motion that would constrain it, from what the recording p lacks, or a
 * note where it lacks none and correlation hardly inflates the sigma (the
 * noise limits it; tool_motion_advice()). */
void tool_print_weak(FILE *f, const acal_problem *p, const acal_result *r);
/* For each weak global k of r, the motion that would constrain it
 * (acal_param_motion_hint()'s kind of advice) in advice[k], from what the
 * recording p lacks (without p the static hint); "" for the others.
 * Returns the bits of the noise-limited ones: the recording lacks no motion
 * for them and their variance inflation is 10 or less. */
#define TOOL_ADVICE_MAX 256
uint32_t tool_motion_advice(const acal_problem *p, const acal_result *r, char advice[ACAL_NUM_GLOBAL][TOOL_ADVICE_MAX]);

/* Warn on f when the robot moves less than 5 mm over all stations (metres
 * given as millimetres); 1 if it warned. tool_load_session calls it. */
int tool_check_session_units(FILE *f, const char *path, const acal_problem *p);
/* After a successful fit: 1 (and why, with the likely causes, on f) if it is
 * implausible: the iteration limit hit, sigma0 above max_sigma0 px, a focal
 * length or principal point that no lens gives this image, points a few mm
 * from the camera; else 0. */
int tool_check_fit(FILE *f, const char *prog, const char *session, const acal_problem *p, const acal_result *r,
                   double max_sigma0);
/* After a failed calibration: how many stations of the kind were found, how
 * many are needed, what motion to add (one indented line on f). */
void tool_explain_failure(FILE *f, const acal_problem *p, const acal_options *o, acal_status st);
/* Drop the points seen at fewer than min_views stations or from stations
 * within 1 mm and 0.5 deg of each other, each named in a warning on f, and renumber the
 * rest 0, 1, ...: orig[new id] = session id.  Returns the number dropped
 * (p unchanged if 0), or -1 if what remains is not a problem. */
int tool_drop_rare_points(FILE *f, const char *prog, acal_problem *p, int min_views, int *orig);
#endif
