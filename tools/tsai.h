/* SPDX-License-Identifier: Apache-2.0 */
/* The modified Tsai method of Sec. IV-B, the paper's comparison: Tsai's
 * radial alignment constraint on one point's virtual points (the pure
 * translations), joint refinement of image centre, focal lengths, k1 and pose,
 * then t_cg from the rotations. */
#ifndef ACAL_TOOLS_TSAI_H
#define ACAL_TOOLS_TSAI_H
#include "acal/acal.h"

/* Calibrate from point `point`'s observations in p (finished).  Fills cam
 * (k1 only), R_cg, t_cg and X (that point in <c0>) of out.  0, or -1. */
int tsai_calibrate(const acal_problem *p, int point, acal_result *out);

/* Linear triangulation of one point from its images at several stations
 * with the calibration r: its coordinates in <c0>.  0, or -1. */
int tool_triangulate(const acal_result *r, int n, const acal_real (*Rg)[9], const acal_real (*tg)[3],
                     const acal_real *u, const acal_real *v, acal_real X[3]);
#endif
