/* SPDX-License-Identifier: Apache-2.0 */
/* Private: targets of known geometry in the refinement (lib/target.c).
 *
 * A target's point i is X_i = s R x_i + t (x_i known, in the target's frame;
 * X_i in <c0>).  Its observations' normal equations are those of a free
 * point carried over by D_i = dX_i / d(w, t, s) = [-[X_i - c]x | I | R x_i]
 * (w the increment exp([w]x) R about the pivot c, the points' centroid): with the point blocks A_i, B_i, e_i of (15)
 * accumulated as usual, the target's are A_T = sum D_i^T A_i D_i,
 * B_T = sum D_i^T B_i, e_T = sum D_i^T e_i, and the reduction (22)-(23)
 * eliminates the target's 6x6 (7x7) block as it does a point's 3x3 one. */
#ifndef ACAL_TARGET_INTERNAL_H
#define ACAL_TARGET_INTERNAL_H
#include "acal/calibrate.h"

#if ACAL_MAX_TARGETS
/* The targets of res that the solve uses (res->num_targets 0: none, every
 * point free): each target's unknowns into ws->tg[k].n, and the unknowns
 * the targets add to the free points' 3 each, minus the 3 each of their
 * points.  ACAL_ERR_TARGET_DEGENERATE if a used target's observed points are
 * fewer than 3 or on a line. */
acal_status acal_target_check(const acal_problem *p, acal_workspace *ws, const acal_result *res, int *unknowns);
/* X_i of every point on a used target from its pose. */
void acal_target_model_points(const acal_problem *p, const acal_result *res, const acal_target_pose *tp, acal_real (*X)[3]);
/* After the points' blocks are accumulated at points X on poses tp: the
 * points' targets and the targets' blocks. */
void acal_target_blocks(const acal_problem *p, acal_workspace *ws, const acal_result *res,
                        const acal_target_pose *tp, const acal_real (*X)[3]);
/* The targets' part of (23): S (m x m, upper triangle) -= B_T^T A_T^-1 B_T,
 * rhs -= (A_T^-1 B_T)^T e_T, A_T damped by (1 + lambda).  -1 if a block is
 * singular. */
int acal_target_reduce(acal_workspace *ws, int N, acal_real lambda, acal_real *S, acal_real *rhs);
/* Eq. (22) for the targets: their steps from the globals' dx (active
 * order), and the linearized steps D_i dx_T of their points into ws->dX. */
void acal_target_back(acal_workspace *ws, int N, const acal_real *dx);
/* The targets' steps times scale applied to tp, and their points' X. */
void acal_target_apply(const acal_problem *p, const acal_workspace *ws, const acal_result *res, acal_real scale,
                       acal_target_pose *tp, acal_real (*X)[3]);
/* The start of each target with 3 or more observed points: its pose (and
 * with scale_free its scale) fitted to the start's free points in res->X
 * (Umeyama's least squares), then its points' X from the pose.  Sets
 * res->num_targets. */
acal_status acal_target_fit(const acal_problem *p, acal_result *res, int scale_free);
/* T = D_i A_T^-1 B_T (3 x m) of a target's point i. */
void acal_target_ainv_b(const acal_workspace *ws, int i, acal_real *T);
/* The covariances of the targets at the end of acal_covariance(): s2 times
 * A_T^-1 + (A_T^-1 B_T) D (A_T^-1 B_T)^T. */
void acal_target_covariance(acal_workspace *ws, acal_result *res, acal_real s2);
/* Rows 3..5 of an n-row block (row stride stride, cols columns) in the
 * solve's unknowns (translation at the pivot) turned into those of the
 * target's origin, the unknowns acal_result.cov_target is in. */
void acal_target_origin_rows(const acal_workspace *ws, int k, acal_real *M, int cols, int stride);
/* The station-clustered covariance of the targets (lib/covariance.c): gT
 * += D_i^T g, a point's score carried to its target's; one station's
 * sym(a1 (a3 - b3)^T) - sym(b1 a3^T) with a = A_T^-1 gT, b = A_T^-1 B_T h
 * into C (7x7, the solve's unknowns); and at the end C times corr plus the
 * globals' share (A_T^-1 B_T) C0 (A_T^-1 B_T)^T (C0 m x m), the targets'
 * points' cov_X from it, and res->cov_target and sigma_target in the
 * origin's unknowns. */
void acal_target_point_score(const acal_workspace *ws, int i, const acal_real g[3], acal_real *gT);
void acal_target_cluster_station(const acal_workspace *ws, int k, const acal_real *g1, const acal_real *g3,
                                 const acal_real *h1, const acal_real *h3, acal_real *C);
void acal_target_cluster_finish(acal_workspace *ws, acal_result *res, int N, acal_real corr, const acal_real *C0);
/* D_i A_T^-1 D_k^T for points i and k of one target. */
void acal_target_point_cross(const acal_workspace *ws, int i, int k, acal_real out[9]);
#endif
#endif
