/* SPDX-License-Identifier: Apache-2.0 */
/* Private: the station frames of a problem (lib/workspace.c). */
#ifndef ACAL_LIB_WORKSPACE_H
#define ACAL_LIB_WORKSPACE_H
#include "acal/camera.h"
#include "acal/problem.h"

/* f = the frame of station j of p with the hand-eye (R, t), made only when j
 * is not *last (observations come grouped by station); *last = j. */
void acal_problem_frame(const acal_problem *p, const acal_real R[9], const acal_real t[3], int j, int *last,
                        acal_station_frame *f);
#endif
