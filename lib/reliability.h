/* SPDX-License-Identifier: Apache-2.0 */
/* Private: reliability helpers used by acal_calibrate(). */
#ifndef ACAL_RELIABILITY_H
#define ACAL_RELIABILITY_H
#include "acal/calibrate.h"

acal_real acal_robust_sigma(const acal_problem *p, const acal_workspace *ws, const acal_result *res);
/* One round of data snooping; returns the number of observations rejected. */
int acal_snoop(const acal_problem *p, acal_workspace *ws, const acal_result *res, acal_real w_critical);
/* summary.weak from inflation and the image effect of each sigma. */
void acal_assess(const acal_problem *p, const acal_options *o, acal_result *res);
#endif
