/* SPDX-License-Identifier: Apache-2.0 */
/* Self-calibration, acal_calibrate(): the closed-form start (Sec. II),
 * Gauss-Newton/Levenberg-Marquardt refinement on the bordered block-diagonal
 * normal equations (15) solved by the reduction (22)-(23), and Gauss-Markov
 * covariances (24)-(28); its options, result and summary.  The stages it runs
 * are in acal/stages.h, the caller-owned storage in acal/workspace.h.
 */
#ifndef ACAL_CALIBRATE_H
#define ACAL_CALIBRATE_H

#include "acal/camera.h"
#include "acal/problem.h"
#include "acal/workspace.h"

/* Robust loss on the 2-D residual r of one observation, applied by
 * iteratively reweighted least squares inside the same reduction. */
typedef enum acal_loss {
  ACAL_LOSS_NONE = 0,   /* least squares */
  ACAL_LOSS_HUBER = 1,  /* quadratic to c sigma, linear beyond */
  ACAL_LOSS_CAUCHY = 2  /* (c sigma)^2 log(1 + |r|^2 / (c sigma)^2) */
} acal_loss;

/* How the calibration starts (acal_options.start, acal_summary.start_used). */
typedef enum acal_start_kind {
  ACAL_START_AUTO = 0,        /* closed form if Lemma 1 a) holds, else from rotated stations */
  ACAL_START_CLOSED_FORM = 1, /* Sec. II: pure translations of one station */
  ACAL_START_ROTATED = 2,     /* acal_start_rotated(): any motions, 8+ common points */
  ACAL_START_GUESS = 3,       /* the caller's intrinsics and hand-eye (options.guess_*) */
  ACAL_START_TARGET = 4       /* acal_start_target(): a planar target's homographies, any motions */
} acal_start_kind;
#define ACAL_START_LAST ACAL_START_TARGET

/* Which covariance gives the sigmas (acal_options.station_robust_sigma). */
typedef enum acal_sigma_kind {
  ACAL_SIGMA_GAUSS_MARKOV = 0,       /* acal_covariance(): independent image noise */
  ACAL_SIGMA_STATION_CLUSTERED = 1,  /* acal_covariance_station_robust() */
  ACAL_SIGMA_ROBOT_NOISE = 2         /* acal_covariance_robot_noise() */
} acal_sigma_kind;
#define ACAL_SIGMA_LAST ACAL_SIGMA_ROBOT_NOISE
/* acal_summary.sigma_kind of the decoupled estimate (options.decoupled):
 * its globals' covariance is the jackknife over the stations (never an
 * option value). */
#define ACAL_SIGMA_JACKKNIFE (ACAL_SIGMA_LAST + 1)
/* acal_summary.sigma_kind of the estimate under the robot model (the
 * tools' --robot-model): the globals' covariance with each station's flange
 * correction an unknown under its prior (never an option value). */
#define ACAL_SIGMA_ROBOT_MODEL (ACAL_SIGMA_LAST + 2)
/* "gauss-markov", "station-clustered", "robot-noise" ("jackknife" for
 * ACAL_SIGMA_JACKKNIFE, "robot-model" for ACAL_SIGMA_ROBOT_MODEL); NULL for
 * an invalid kind. */
const char *acal_sigma_kind_name(int kind);
/* The model test of the kind's sigmas (acal_identification.station_robust):
 * "F", "station-clustered Wald", "robot-noise Wald" (the result JSON's
 * "test"). */
const char *acal_sigma_kind_test(int kind);
/* 0 and the kind named name (acal_sigma_kind_name() or
 * acal_sigma_kind_test()), or -1. */
int acal_sigma_kind_parse(const char *name, int *out);

typedef struct acal_options {
  acal_model model;               /* distortion model to estimate; default ACAL_MODEL_FULL */
  /* Station classification: a station whose rotation from station 0 is below
   * this angle counts as a pure translation (its virtual point enters the
   * perspective-matrix fit). Default 0.05 deg. */
  acal_real translation_max_deg;
  /* Virtual points count as coplanar when their smallest spread (singular
   * value of the centred point set) is below this fraction of the largest.
   * Default 0.02. */
  acal_real coplanar_ratio;
  /* Smallest accepted ratio of eigenvalues, smallest/largest, of the scaled
   * normal matrices of the linear start steps (t_cg; perspective matrix gap).
   * Default 1e-6 (double), 1e-4 (float). */
  acal_real min_eig_ratio;
  int max_iterations;             /* linear solves in the refinement; default 50 */
  /* Stop when the step is this small in units of the estimates' own
   * standard deviations: dx^T N dx <= (step_sigma_tolerance * sigma0)^2 with
   * sigma0^2 = cost / (n - m), so no parameter moves by more than this
   * fraction of its sigma.  Default 0.01. */
  acal_real step_sigma_tolerance;
  /* Stop when max_k |g_k| / sqrt(N_kk) <= gradient_tolerance * sqrt(cost / n)
   * (the scaled gradient is at rounding level). Default 1e-10 / 1e-5. */
  acal_real gradient_tolerance;
  acal_real initial_lambda;       /* LM damping relative to diag(N); default 1e-6 */
  /* A global whose variance inflation exceeds this is reported weak
   * (summary.weak); default 1e4, i.e. correlations multiply its sigma by 100. */
  acal_real max_inflation;
  /* If > 0: a condition number of the scaled reduced system above this makes
   * the calibration fail with ACAL_ERR_ILL_CONDITIONED instead of warning.
   * Default 0 (warn only). */
  acal_real max_condition;
  int skip_refinement;            /* 1: closed-form start only */
  /* Outliers.  loss != NONE refines with the robust loss first (its sigma
   * estimated robustly from the residuals); reject_outliers then runs data
   * snooping: Baarda's w-test w = e / (sigma0 sqrt(q_vv)) on every residual,
   * rejection of the observations above w_critical, least-squares re-solve,
   * until none is above.  Rejected observations are flagged in
   * acal_workspace.rejected and counted in summary.rejected. */
  acal_loss loss;                 /* default ACAL_LOSS_NONE */
  acal_real loss_width;           /* c in robust sigmas; 0 = 1.345 (Huber), 2.385 (Cauchy) */
  int reject_outliers;            /* default 0 */
  acal_real w_critical;           /* default 3.29 (two-sided alpha = 0.001) */
  /* A global is weak when a 1-sigma change of it moves the image at the
   * corner by more than this many pixels; default 2. */
  acal_real max_sigma_px;
  /* The sigmas (acal_sigma_kind): ACAL_SIGMA_GAUSS_MARKOV (0, default)
   * acal_covariance()'s, ACAL_SIGMA_STATION_CLUSTERED (1)
   * acal_covariance_station_robust()'s, ACAL_SIGMA_ROBOT_NOISE (2)
   * acal_covariance_robot_noise()'s.  Any nonzero value also makes
   * acal_identify() use the Wald test (with that covariance), unless
   * f_test is set. */
  int station_robust_sigma;
  /* 1: acal_identify() chooses the model by the F-test whatever the sigmas
   * (the Wald test with few stations is the weaker test: it chose too
   * simple a lens on ic-10x10, docs/results.md); default 0. */
  int f_test;
  /* The start (acal_start_kind): AUTO (default) takes the closed-form start
   * when Lemma 1 a) holds for some group of pure translations, else the
   * start from rotated stations; GUESS refines from guess_camera and
   * guess_R_cg / guess_t_cg with the points triangulated from them.  With a
   * target seen at 3 or more stations by 4 or more points each, AUTO takes
   * the target start (TARGET) first and the others if it fails. */
  int start;
  acal_real focal_hint_px;        /* > 0: the rotated start searches f around it; default 0 */
  /* acal_residual_space of the refinement and the covariances (the paper's
   * lens; set in result.camera.residual): ACAL_RESIDUAL_IMAGE (default) in
   * measured pixels, ACAL_RESIDUAL_COMPENSATED in the paper's compensated
   * image, eqs. (9)-(10). */
  int residual;
  acal_camera guess_camera;
  acal_real guess_R_cg[9], guess_t_cg[3];
  /* 1: each target's scale is estimated too (a print scaled by the copier);
   * default 0, the target's coordinates as given (builds with targets) */
  int target_scale_free;
  /* 1, with a planar target (builds with targets): the decoupled estimate
   * of a target-based calibration instead of the joint one: the camera and
   * lens from the target's views alone (each station's view pose free, the
   * robot not used: a camera calibration), the hand-eye transform from the
   * views and the robot's motions by AX = XB (rotation, then translation),
   * the targets' poses averaged over the stations; no refinement through
   * the robot chain.  The covariances are evaluated at that estimate.
   * Default 0: the joint refinement. */
  int decoupled;
} acal_options;

typedef enum acal_stop {
  ACAL_STOP_NONE = 0,         /* no refinement ran */
  ACAL_STOP_SMALL_STEP,       /* step below step_sigma_tolerance sigmas */
  ACAL_STOP_GRADIENT,         /* gradient at rounding level */
  ACAL_STOP_ZERO_COST,        /* residuals at rounding level (exact data) */
  ACAL_STOP_NO_PROGRESS,      /* damping grew without a cost decrease */
  ACAL_STOP_MAX_ITERATIONS
} acal_stop;

const char *acal_stop_name(acal_stop s);

typedef struct acal_summary {
  acal_status status;
  acal_stop stop;
  int iterations;             /* linear solves of the refinement (with options.residual IMAGE and a distortion model, the compensated refinement before it included) */
  int translations;           /* stations classified as pure translations (station 0 excluded) */
  int compounds;              /* stations with rotation */
  int equations;              /* n: 2 per observation used */
  int unknowns;               /* m: active globals + 3 per point */
  acal_real initial_cost, final_cost; /* sum of squared residuals, px^2 */
  acal_real rms_px;           /* sqrt(cost / n) */
  acal_real sigma0_px;        /* sqrt(cost / (n - m)), eq. (21) */
  /* Conditioning of the reduced system (23) at the solution, after scaling
   * it to unit diagonal: largest / smallest eigenvalue. */
  acal_real condition;
  /* Variance inflation of each global (ACAL_P_* order): how much its variance
   * grows through correlation with the others, (S^-1)_kk S_kk >= 1. */
  acal_real inflation[ACAL_NUM_GLOBAL];
  /* Image effect of each global's sigma: how far a 1-sigma change moves a
   * point at the image corner, px (0 for excluded parameters). */
  acal_real sigma_effect_px[ACAL_NUM_GLOBAL];
  /* ACAL_P_* bits of the weak globals: inflation above max_inflation or
   * sigma_effect_px above max_sigma_px */
  uint32_t weak;
  int rejected;               /* observations rejected as outliers */
  /* The start: the station whose frame it worked in (the closed-form
   * start's reference, the largest group of pure translations; or the
   * rotated start's reference), and the start used. */
  int reference_station;
  int start_used;             /* acal_start_kind: closed form, rotated or guess */
  /* The rotated start's figures, kept on its failures too (the numbers for
   * the message): stations sharing at least 8 points with its reference,
   * the most points one of them shares, the stations whose camera rotation
   * agrees with the hand-eye rotation found, the largest robot rotation from
   * the reference and the spread of the rotation axes (deg; the second
   * principal axis of the unit axes), the focal length found and its best
   * rival minimum (px), the median |angle(R_c) - angle(R_g)| there (deg). */
  int start_pairs, start_common_points, start_agreeing;
  acal_real start_rotation_deg, start_axis_spread_deg;
  acal_real start_focal_px, start_focal_rival_px, start_angle_error_deg;
  /* acal_covariance_robot_noise()'s variance components as sigmas: the
   * image noise (px), the flange's translation (mm) and rotation (deg) per
   * axis; 0 from the other covariances. */
  acal_real robot_sigma_px, robot_sigma_mm, robot_sigma_deg;
  /* The covariance the sigmas come from: the acal_sigma_kind (or
   * ACAL_SIGMA_JACKKNIFE) of the last covariance computed into the result. */
  int sigma_kind;
} acal_summary;

/* A target's pose in <c0>: X_c0 = scale R x + t for its point at x. */
typedef struct acal_target_pose {
  acal_real R[9], t[3], scale;
  int32_t used;                        /* 1: some of its points were observed and it was estimated */
} acal_target_pose;

typedef struct acal_result {
  acal_model model;
  acal_camera camera;
  acal_real R_cg[9], t_cg[3];          /* X_g = R_cg X_c + t_cg, mm */
  acal_real rpy[3];                    /* of R_cg, rad */
  int32_t num_points;
  acal_real X[ACAL_MAX_POINTS][3];     /* points in <c0>, mm */
  /* Gauss-Markov, eqs. (24)-(26), scaled by sigma0^2 (0 for excluded params) */
  acal_real sigma_camera[ACAL_NUM_CAMERA]; /* u0 v0 fx fy k1 p1 p2 (ACAL_P_* order) */
  acal_real sigma_rpy[3];              /* rad */
  acal_real sigma_t[3];                /* mm */
  acal_real sigma_X[ACAL_MAX_POINTS][3];
  acal_real cov_global[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL]; /* ACAL_P_* order, w = body increment */
  acal_real cov_X[ACAL_MAX_POINTS][9];
  /* The targets (acal_problem.targets): pose, its sigmas and covariance in
   * the order of their unknowns (rotation increment w, rad, as exp([w]x) R;
   * translation, mm; scale), and whether the scale was estimated.  Their
   * points' X are the target's model. */
#if ACAL_MAX_TARGETS
  int32_t num_targets;
  int32_t target_scale_free;
  acal_target_pose target[ACAL_MAX_TARGETS];
  acal_real sigma_target[ACAL_MAX_TARGETS][7];
  acal_real cov_target[ACAL_MAX_TARGETS][49];
#endif
  int has_covariance;
  acal_summary summary;
} acal_result;

void acal_options_default(acal_options *o);

/* The whole calibration: start, refinement, covariance. */
acal_status acal_calibrate(const acal_problem *p, const acal_options *o,
                           acal_workspace *ws, acal_result *res);

#endif
