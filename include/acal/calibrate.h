/* SPDX-License-Identifier: Apache-2.0 */
/* Self-calibration: closed-form start (Sec. II), Gauss-Newton/Levenberg-
 * Marquardt refinement on the bordered block-diagonal normal equations (15)
 * solved by the reduction (22)-(23), and Gauss-Markov covariances (24)-(28).
 *
 * Storage: the caller owns acal_workspace and acal_result; their sizes are
 * compile-time constants (sizeof) set by ACAL_MAX_POINTS and nothing is
 * allocated.  A call never writes outside them.
 */
#ifndef ACAL_CALIBRATE_H
#define ACAL_CALIBRATE_H

#include "acal/camera.h"
#include "acal/problem.h"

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
  ACAL_START_GUESS = 3        /* the caller's intrinsics and hand-eye (options.guess_*) */
} acal_start_kind;

/* Which covariance gives the sigmas (acal_options.station_robust_sigma). */
typedef enum acal_sigma_kind {
  ACAL_SIGMA_GAUSS_MARKOV = 0,       /* acal_covariance(): independent image noise */
  ACAL_SIGMA_STATION_CLUSTERED = 1,  /* acal_covariance_station_robust() */
  ACAL_SIGMA_ROBOT_NOISE = 2         /* acal_covariance_robot_noise() */
} acal_sigma_kind;
#define ACAL_SIGMA_LAST ACAL_SIGMA_ROBOT_NOISE
/* "gauss-markov", "station-clustered", "robot-noise"; NULL for an invalid kind. */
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
   * acal_identify() use the Wald test (with that covariance). */
  int station_robust_sigma;
  /* The start (acal_start_kind): AUTO (default) takes the closed-form start
   * when Lemma 1 a) holds for some group of pure translations, else the
   * start from rotated stations; GUESS refines from guess_camera and
   * guess_R_cg / guess_t_cg with the points triangulated from them. */
  int start;
  acal_real focal_hint_px;        /* > 0: the rotated start searches f around it; default 0 */
  /* acal_residual_space of the refinement and the covariances (the paper's
   * lens; set in result.camera.residual): ACAL_RESIDUAL_IMAGE (default) in
   * measured pixels, ACAL_RESIDUAL_COMPENSATED in the paper's compensated
   * image, eqs. (9)-(10). */
  int residual;
  acal_camera guess_camera;
  acal_real guess_R_cg[9], guess_t_cg[3];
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
} acal_summary;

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
  int has_covariance;
  acal_summary summary;
} acal_result;

/* Per-point blocks of (15): A_i (3x3), B_i (3 x m, paper's layout) and e_i. */
typedef struct acal_point_block {
  acal_real A[9], B[3 * ACAL_NUM_GLOBAL], e[3];
  acal_real Ainv[9];
  int32_t nobs;
} acal_point_block;

/* An index into acal_problem.obs (or a count of observations). */
#if ACAL_MAX_OBS <= 65535
typedef uint16_t acal_obs_index;
#else
typedef uint32_t acal_obs_index;
#endif
/* Stations the rotated start uses at most (the first that share 8 or more
 * points with its reference and are rotated against it). */
#define ACAL_START_SAMPLES 8
/* Points the rotated start's affine factorization uses at most (those seen
 * at the reference and at every station it uses). */
#define ACAL_START_FACT_POINTS 12

/* One station of the rotated start: its image-to-image model against the
 * reference, a few inlier correspondences for the cheirality tests, and the
 * camera motions (candidates) at the focal length found. */
typedef struct acal_start_station {
  acal_real model[9];                       /* pixel homography ref -> station, or fundamental matrix */
  acal_real sample[ACAL_START_SAMPLES][4];  /* u_ref v_ref u v of inliers */
  acal_real cand_R[4][9], cand_t[4][3];     /* X_cj = R X_cref + t (t up to scale) */
  acal_real robot_w[3];                     /* rotation vector of the robot motion ref -> station */
  acal_real affine_R[9], affine_best[9];    /* the camera's rotation ref -> station by the affine factorization; the best */
  int32_t station, planar, ncand, nsample, chosen;
} acal_start_station;

typedef struct acal_start_work {
  uint32_t rng;                             /* RANSAC's generator (xorshift32), seeded per call */
  int32_t num;                              /* stations in st[] */
  acal_start_station st[ACAL_MAX_START_STATIONS];
  acal_real corr[ACAL_MAX_POINTS][4];       /* the pair being fitted: u_ref v_ref u v by point */
  uint8_t has[ACAL_MAX_POINTS];             /* bit 0: seen at the reference, bit 1: at the station */
  uint8_t inlier[ACAL_MAX_POINTS];
  uint16_t ids[ACAL_MAX_POINTS];            /* points seen at both */
  /* the affine factorization's point-by-point matrix and its eigenvectors */
  acal_real fact[ACAL_START_FACT_POINTS * ACAL_START_FACT_POINTS], fact_v[ACAL_START_FACT_POINTS * ACAL_START_FACT_POINTS];
  uint16_t fact_ids[ACAL_START_FACT_POINTS];
} acal_start_work;

typedef struct acal_workspace {
  acal_point_block pt[ACAL_MAX_POINTS];
  acal_real B0[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL], e0[ACAL_NUM_GLOBAL]; /* B0: the station-clustered and robot-noise covariances' scratch afterwards */
  acal_real S[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];   /* reduced matrix of (23) */
  acal_real D[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];   /* eq. (24) */
  acal_real dx0[ACAL_NUM_GLOBAL];                   /* step of the globals, ACAL_P_* order */
  acal_real dX[ACAL_MAX_POINTS][3];                 /* step of the points, eq. (22) */
  acal_real Xtrial[ACAL_MAX_POINTS][3];
  int32_t active[ACAL_NUM_GLOBAL];                  /* active global indices */
  int32_t m;                                        /* their count */
  uint8_t is_translation[ACAL_MAX_STATIONS];
  /* robust loss in force for acal_normal_equations(): kind and sigma (px) */
  int32_t loss;
  acal_real loss_sigma, loss_width;
  int32_t num_rejected;
  uint8_t rejected[(ACAL_MAX_OBS + 7) / 8];         /* bit k: observation k left out as an outlier */
  /* acal_covariance_station_robust(): the observations it used grouped by
   * station (station s: obs_order[station_start[s] .. station_start[s + 1])),
   * and their number of stations, the clusters (the Wald test's G); the
   * stations whose leave-out residuals were not possible (a point seen there
   * is determined by that station alone: plain residuals used), and 1 if the
   * covariance fell back to CR3 (see lib/covariance.c) */
  int32_t num_clusters, num_uncorrected, cluster_cr3;
#if ACAL_ROTATED_START
  /* The index by station lives only within acal_covariance_station_robust()
   * and the rotated start's scratch only within acal_start_rotated(): they
   * share their memory (4.5 KiB less RAM in the firmware build). */
  union {
    struct {
      acal_obs_index obs_order[ACAL_MAX_OBS];
      acal_obs_index station_start[ACAL_MAX_STATIONS + 1];
    };
    acal_start_work start;                          /* the rotated start's scratch */
  };
#else
  acal_obs_index obs_order[ACAL_MAX_OBS];
  acal_obs_index station_start[ACAL_MAX_STATIONS + 1];
#endif
} acal_workspace;

/* 1 if observation k (index into acal_problem.obs) was rejected as an outlier. */
static inline int acal_obs_rejected(const acal_workspace *ws, int k) {
  return (ws->rejected[k >> 3] >> (k & 7)) & 1;
}

void acal_options_default(acal_options *o);

/* The whole calibration: start, refinement, covariance. */
acal_status acal_calibrate(const acal_problem *p, const acal_options *o,
                           acal_workspace *ws, acal_result *res);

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

/* Short name of global parameter k ("fx", "t_z", "rot_x", ...) and the kind
 * of motion that constrains it; for reports of weak parameters.  The rest of
 * what is known of each global is in acal_params[] (acal/params.h). */
const char *acal_param_name(int k);
const char *acal_param_motion_hint(int k);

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
 * (acal_workspace_set_model). */
void acal_workspace_set_model(acal_workspace *ws, acal_model model);
/* No loss, no rejections; acal_initial_estimate() calls it. */
void acal_workspace_reset(acal_workspace *ws);
acal_status acal_normal_equations(const acal_problem *p, const acal_result *res,
                                  acal_workspace *ws, acal_real *cost);
acal_status acal_reduce_solve(const acal_problem *p, acal_workspace *ws, acal_real lambda);

#endif
