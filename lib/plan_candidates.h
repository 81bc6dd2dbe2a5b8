/* SPDX-License-Identifier: Apache-2.0 */
/* Private: the planners' candidate stations (plan.c), shared by the grid
 * plan (acal_plan_motions) and the information planner (plan_info.c). */
#ifndef ACAL_PLAN_CANDIDATES_H
#define ACAL_PLAN_CANDIDATES_H
#include "acal/plan.h"

/* Called with each candidate station the limits allow, in a fixed order;
 * a non-zero status stops the enumeration and is returned. */
typedef acal_status (*acal_plan_visit)(void *ctx, const acal_plan_station *s);

/* Every candidate of the limits (docs/planning.md: depth levels, the grid of
 * translations, tilts on the sphere about the points, rolls), checked
 * against the box, the tilt limit and the image; *skipped counts those the
 * limits drop.  The status of acal_plan_motions() for bad limits. */
acal_status acal_plan_candidates(const acal_problem *p, const acal_result *r, const acal_plan_limits *lim,
                                 acal_plan_visit visit, void *ctx, int32_t *skipped);

/* plan = the reference station 0 only, for p's image. */
void acal_plan_begin(const acal_problem *p, acal_plan *plan);
#endif
