/* SPDX-License-Identifier: Apache-2.0 */
/* Private: the refinement's pieces that the covariances (covariance.c) reuse. */
#ifndef ACAL_REFINE_H
#define ACAL_REFINE_H
#include "acal/calibrate.h"

/* Loss of one observation's residual r (px) under ws's robust loss, and its
 * IRLS weight; the loss's curvature relative to that weight. */
acal_real acal_refine_obs_loss(const acal_workspace *ws, const acal_real r[2], acal_real *weight);
acal_real acal_refine_obs_curvature(const acal_workspace *ws, acal_real w);
/* T = A_i^-1 B_i (3 x m) of point i, from the blocks in ws. */
void acal_refine_ainv_b(const acal_workspace *ws, int i, acal_real *T);
/* The reduction (22)-(23) with damping lambda on right-hand side rhs. */
acal_status acal_refine_reduce(const acal_problem *p, acal_workspace *ws, acal_real lambda, acal_real *rhs);
/* The problem fits the workspace and has redundancy (and its targets fix
 * their poses); fills res's summary counts and the targets' unknowns. */
acal_status acal_refine_check_sizes(const acal_problem *p, acal_workspace *ws, acal_result *res);
#endif
