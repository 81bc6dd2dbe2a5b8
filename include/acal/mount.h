/* SPDX-License-Identifier: Apache-2.0 */
/* The camera mount in the user's frames (docs/formats.md, "mount").
 *
 * The solver works in the paper's frames: points in <c0>, the hand-eye
 * transform camera -> "gripper".  For eye-to-hand that "gripper" is the robot
 * base (the problem is solved with inverted poses, see acal_mount), so
 * acal_result.R_cg/t_cg is camera -> base and needs no conversion; the points
 * do: users want them where they are fixed. */
#ifndef ACAL_MOUNT_H
#define ACAL_MOUNT_H

#include "acal/calibrate.h"

/* Point i of res in the frame it is fixed in: the robot base for eye-in-hand
 * (X_b = R_bg0 (R_cg X + t_cg) + t_bg0), the flange for eye-to-hand
 * (X_g = R_bg0^T (R_cb X + t_cb - t_bg0)), mm.  With cov (may be NULL) also
 * its 3x3 covariance, propagated from the point's, the hand-eye's and their
 * cross-covariance (eq. 28; needs acal_covariance() with the same ws and res).
 * The measured pose of station 0 counts as exact. */
acal_status acal_point_user_frame(const acal_problem *p, const acal_workspace *ws, const acal_result *res,
                                  int i, acal_real X[3], acal_real cov[9]);

/* Target k's pose in the frame it is fixed in (the base for eye-in-hand,
 * the flange for eye-to-hand, as acal_point_user_frame() gives its points):
 * X_u = scale R x + t for its point at x.  With cov (may be NULL) the 6x6
 * covariance of [t (mm), e (rad)], e the rotation's increment exp([e]x) R
 * about that frame's axes, from the target's, the hand-eye's and their
 * cross-covariance (needs acal_covariance() with the same ws and res).
 * ACAL_ERR_ARGUMENT for a target the solve did not estimate. */
acal_status acal_target_user_frame(const acal_problem *p, const acal_workspace *ws, const acal_result *res,
                                   int k, acal_real R[9], acal_real t[3], acal_real cov[36]);

/* The station frame (acal_station_frame_at) in which the camera sees the
 * points with the flange at (R_bg, t_bg), station 0 at (R_bg0, t_bg0), for
 * the mount: eye-in-hand as acal_station_frame_at; eye-to-hand with the dual
 * poses inv(T_bg0), inv(T_bg), (Rcg, tcg) then being camera -> base.  For
 * whatever renders or predicts a view from flange poses (a simulated cell, a
 * tracker's predictions) without caring which mount it is. */
void acal_station_frame_mount(int32_t mount, const acal_real Rcg[9], const acal_real tcg[3], const acal_real R_bg0[9],
                              const acal_real t_bg0[3], const acal_real R_bg[9], const acal_real t_bg[3],
                              acal_station_frame *f);

#endif
