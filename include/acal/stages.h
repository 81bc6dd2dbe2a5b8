/* SPDX-License-Identifier: Apache-2.0 */
/* The stages of acal_calibrate(), for pipelines of their own (tests,
 * benchmarks, the Monte-Carlo tool): the starts (closed form, Sec. II; from
 * rotated stations; from a guess), the refinement, the Gauss-Markov
 * covariances (24)-(28) and the station-clustered and robot-noise ones, and
 * the normal equations (15) with their reduction (22)-(23).
 * acal_calibrate() (acal/calibrate.h) runs them in the right order with the
 * outlier handling between: most callers need nothing else.
 */
#ifndef ACAL_STAGES_H
#define ACAL_STAGES_H

#include "acal/calibrate.h"

/* Closed-form start only (Sec. II): fills res with zero distortion. */
acal_status acal_initial_estimate(const acal_problem *p, const acal_options *o,
                                  acal_workspace *ws, acal_result *res);

/* Start from rotated stations (no pure translations needed): focal length
 * from the robot's and the camera's rotation angles, camera rotations from
 * homographies (planar scenes) or fundamental matrices, the hand-eye
 * rotation by consensus over station pairs, t_cg and the points linear.
 * Needs 8 or more points seen together at pairs of stations; each way it
 * fails has its own status, with the figures in res->summary.start_*.
 * Fills res with zero distortion (like acal_initial_estimate()). */
acal_status acal_start_rotated(const acal_problem *p, const acal_options *o,
                               acal_workspace *ws, acal_result *res);

/* Start from a planar target (acal_problem.targets; built with
 * ACAL_MAX_TARGETS > 0): per station that sees 4 or more of its points the
 * homography target -> image, the intrinsics in closed form from them
 * (Zhang 2000, zero skew), each station's camera <- target pose, the
 * hand-eye transform by AX = XB over the station pairs (rotation by
 * quaternion least squares, then translation and, with
 * o->target_scale_free, the target's scale linear), the targets' poses, the
 * free points triangulated, and a short refinement without distortion.
 * Needs no pure translations.  Sets res->num_targets; summary.start_pairs
 * is the stations used, start_focal_px Zhang's fx, start_angle_error_deg
 * the rms misfit of the hand-eye rotation over the pairs. */
acal_status acal_start_target(const acal_problem *p, const acal_options *o,
                              acal_workspace *ws, acal_result *res);

/* Start from the guess in o (guess_camera, guess_R_cg, guess_t_cg): the
 * points triangulated from it. */
acal_status acal_start_guess(const acal_problem *p, const acal_options *o,
                             acal_workspace *ws, acal_result *res);

/* Refine res in place (res must hold a start), with o's model and residual
 * (res->camera.residual = o->residual). */
acal_status acal_refine(const acal_problem *p, const acal_options *o,
                        acal_workspace *ws, acal_result *res);

/* Gauss-Markov covariances at res, eqs. (21), (24)-(26). */
acal_status acal_covariance(const acal_problem *p, acal_workspace *ws, acal_result *res);
/* sigma_camera, sigma_rpy and sigma_t from res->cov_global (for a
 * covariance computed elsewhere). */
void acal_covariance_global_sigmas(acal_result *res);

/* Station-clustered covariance (a "sandwich" with one cluster per station):
 * replaces cov_global, cov_X and the sigmas computed by acal_covariance() (call
 * it first) with estimates that also hold when the robot's pose errors, shared
 * by every point at a station, matter.  One cluster per station, in any
 * order of the observations; sets ws->num_clusters.  Under the robust loss
 * in ws (loss != NONE) it is the M-estimator's sandwich: IRLS-weighted
 * scores and normal matrix.  Corrected for each station's leverage (the
 * cross product of plain and leave-station-out scores, lib/covariance.c),
 * which matters when the stations are few against the unknowns; sets
 * ws->num_uncorrected and ws->cluster_cr3; overwrites ws->B0.  The
 * cross-covariances (27)-(28) stay Gauss-Markov. */
acal_status acal_covariance_station_robust(const acal_problem *p, acal_workspace *ws, acal_result *res);

/* Covariance with the robot's pose noise modelled: each station's residuals
 * have the covariance sigma_px^2 I + G_s diag(sigma_t^2 I3, sigma_r^2 I3)
 * G_s^T, G_s their Jacobian in the flange's pose error there (translation,
 * rotation about the flange's origin), the three variance components
 * estimated from the leave-station-out residuals of all stations
 * (lib/covariance.c; into summary.robot_sigma_*), and the sandwich of the
 * fit under it replaces cov_global, cov_X and the sigmas of acal_covariance()
 * (call it first).  Fewer components than stations to estimate, so the
 * sigmas vary less from data set to data set than the station-clustered
 * ones.  IRLS-weighted under a robust loss as acal_covariance_station_robust();
 * sets ws->num_clusters and ws->num_uncorrected; overwrites ws->B0.  The
 * cross-covariances (27)-(28) stay Gauss-Markov.  ACAL_ERR_NO_REDUNDANCY
 * with fewer than 2 stations; ACAL_ERR_NOT_BUILT if built with
 * ACAL_ROBOT_NOISE=0. */
acal_status acal_covariance_robot_noise(const acal_problem *p, acal_workspace *ws, acal_result *res);

/* Cross-covariances on request, valid after acal_covariance() with the same ws:
 * eq. (27) between points i and k (3x3), eq. (28) between point i and the
 * globals (3 x ACAL_NUM_GLOBAL, ACAL_P_* columns). */
acal_status acal_covariance_points(const acal_workspace *ws, const acal_result *res,
                                   int i, int k, acal_real cov[9]);
acal_status acal_covariance_point_global(const acal_workspace *ws, const acal_result *res,
                                         int i, acal_real cov[3 * ACAL_NUM_GLOBAL]);

/* Low level, exposed for tests and benchmarks: accumulate the normal
 * equations (15) at res (blocks into ws) and return the cost; then solve
 * them by the reduction (22)-(23) with damping lambda (relative to the
 * diagonal), writing ws->dx0 and ws->dX.  ws->active/m must be set
 * (acal_workspace_set_model(), acal/workspace.h). */
acal_status acal_normal_equations(const acal_problem *p, const acal_result *res,
                                  acal_workspace *ws, acal_real *cost);
acal_status acal_reduce_solve(const acal_problem *p, acal_workspace *ws, acal_real lambda);

#endif
