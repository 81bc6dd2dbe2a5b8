/* SPDX-License-Identifier: Apache-2.0 */
/* Model identification (Sec. III-A): which distortion model the data
 * support, by the F-tests (16)-(19) as corrected in the design notes.
 *
 *   F1 = [(E(none) - E(full)) / 3] / [E(full) / (n - m)]   ~ F(3, n - m)
 *   F2 = [(E(radial) - E(full)) / 2] / [E(full) / (n - m)] ~ F(2, n - m)
 *
 * E is the sum of squared residuals of a calibration with that model, n the
 * number of scalar equations and m all unknowns of the full model.  If F1 <=
 * F_{1-alpha}(3, n - m) the data do not support any distortion ("none"); else
 * if F2 <= F_{1-alpha}(2, n - m) only the radial term ("radial"); else
 * "radial+tangential".  The F quantile is computed here (regularised
 * incomplete beta and its inverse), with no outside library.
 *
 * With options.station_robust_sigma the same two hypotheses (k1 = p1 = p2 =
 * 0, p1 = p2 = 0) are tested by Wald statistics of the full model with its
 * station-clustered covariance, W = theta' V^-1 theta / q ~ F(q, G - 1) for
 * G stations.  OpenCV's lens generalises both to its nested models (none,
 * k1, k1 k2, k1 k2 p1 p2, k1 k2 p1 p2 k3), each tested against the largest.
 * A robot's pose error moves every point of a station alike;
 * where it outweighs the image noise, the F-test takes that structure for
 * distortion (docs/algorithm.md, "Identification on a robot").
 */
#ifndef ACAL_IDENTIFY_H
#define ACAL_IDENTIFY_H

#include "acal/calibrate.h"

/* The paper's lens: none, radial, full; OpenCV's: none, k1, k1 k2,
 * k1 k2 p1 p2, k1 k2 p1 p2 k3 (ACAL_MODEL_CV_*). */
#define ACAL_IDENTIFY_MAX_MODELS 5

typedef struct acal_identification {
  acal_real alpha;             /* significance level, e.g. 0.01 */
  acal_real F1, F2;            /* statistics (16), (17) */
  acal_real F1_crit, F2_crit;  /* F_{1-alpha}(3, n-m), F_{1-alpha}(2, n-m) */
  /* E for none, radial, full (px^2); 0 if that run failed.  OpenCV's lens:
   * for the nested models[0..4] */
  acal_real cost[ACAL_IDENTIFY_MAX_MODELS];
  acal_status run_status[ACAL_IDENTIFY_MAX_MODELS]; /* status of each model's calibration */
  /* OpenCV's lens (num_models 5; the paper's: 3, and these unused): F[m]
   * tests models[m] against the largest model that calibrated (the F-test
   * or, station_robust, the Wald test of the coefficients models[m] leaves
   * out), F_crit[m] its critical value; 0 where not tested */
  int num_models;
  acal_model models[ACAL_IDENTIFY_MAX_MODELS];
  acal_real F[ACAL_IDENTIFY_MAX_MODELS - 1], F_crit[ACAL_IDENTIFY_MAX_MODELS - 1];
  int dof;                     /* n - m of the full model (station_robust: stations - 1) */
  int station_robust;          /* 0: the F-test; else the acal_sigma_kind whose Wald
                                  statistics F1, F2 (F) are: ACAL_SIGMA_STATION_CLUSTERED
                                  or ACAL_SIGMA_ROBOT_NOISE */
  acal_model chosen;
} acal_identification;

/* Regularised incomplete beta function I_x(a, b), a, b > 0, x in [0, 1]. */
acal_real acal_betai(acal_real a, acal_real b, acal_real x);
/* F distribution: P(F <= x) with (d1, d2) degrees of freedom, and its
 * p-quantile (the x with P(F <= x) = p).  Return NaN for invalid arguments. */
acal_real acal_f_cdf(acal_real x, acal_real d1, acal_real d2);
acal_real acal_f_quantile(acal_real p, acal_real d1, acal_real d2);

/* Calibrate with each model (options as given, model overridden), test, and
 * leave the chosen model's calibration in res.  The lens is that of
 * o->model: OpenCV's (ACAL_MODEL_CV_*) tests the nested chain of
 * ACAL_IDENTIFY_MAX_MODELS models from the smallest, each against the
 * largest, and takes the first not rejected (F[], F_crit[]); the paper's:
 * leave the chosen model's calibration in res.  If the full model cannot be
 * calibrated (e.g. singular), radial is tested against none with F(1, n-m);
 * if that fails too, "none" is taken.  Fails only if no model calibrates. */
acal_status acal_identify(const acal_problem *p, const acal_options *o, acal_real alpha,
                          acal_workspace *ws, acal_result *res, acal_identification *id);

#endif
