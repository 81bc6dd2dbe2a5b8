/* SPDX-License-Identifier: Apache-2.0 */
/* The calibration's storage: acal_workspace, the scratch of acal_calibrate()
 * and of its stages (acal/stages.h), and the blocks in it.
 *
 * Storage: the caller owns acal_workspace and acal_result; their sizes are
 * compile-time constants (sizeof) set by ACAL_MAX_POINTS and nothing is
 * allocated.  A call never writes outside them.
 */
#ifndef ACAL_WORKSPACE_H
#define ACAL_WORKSPACE_H

#include "acal/camera.h"

/* Per-point blocks of (15): A_i (3x3), B_i (3 x m, paper's layout) and e_i. */
typedef struct acal_point_block {
  acal_real A[9], B[3 * ACAL_NUM_GLOBAL], e[3];
  acal_real Ainv[9];               /* a target's point: D_i A_T^-1 D_i^T, its share of the target's */
  int32_t nobs;
#if ACAL_MAX_TARGETS
  int32_t target;                  /* the target it moves with in the solve, or -1 (a free point) */
  acal_real rel[3];                /* on a target: X_i - its pivot, for D_i */
#endif
} acal_point_block;

/* A target's unknowns: the increment w (3, rad) of its rotation, exp([w]x) R,
 * its translation (3, mm) and, with a free scale, its scale (1). */
#define ACAL_TARGET_UNKNOWNS 7
/* Per-target blocks of the generalized (15): the points' blocks of its points
 * carried over by the Jacobian D_i = dX_i / d(target) (lib/target.c), and
 * what the reduction leaves: A_T^-1 and A_T^-1 B_T. */
typedef struct acal_target_block {
  acal_real A[ACAL_TARGET_UNKNOWNS * ACAL_TARGET_UNKNOWNS], B[ACAL_TARGET_UNKNOWNS * ACAL_NUM_GLOBAL];
  acal_real e[ACAL_TARGET_UNKNOWNS];
  acal_real Ainv[ACAL_TARGET_UNKNOWNS * ACAL_TARGET_UNKNOWNS], AinvB[ACAL_TARGET_UNKNOWNS * ACAL_NUM_GLOBAL];
  acal_real dx[ACAL_TARGET_UNKNOWNS];  /* step, eq. (22) for the target */
  acal_real inv_scale;
  /* the rotation increment turns about the pivot, the target's points'
   * centroid (well conditioned whatever the target's frame), not about its
   * origin: exp([w]x) (X - pivot) + pivot + dt */
  acal_real pivot[3], origin[3];
  int32_t n;                            /* unknowns: 0 (no point observed), 6, or 7 with a free scale */
} acal_target_block;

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

#if ACAL_MAX_TARGETS
/* The target start's scratch (lib/start_target.c): each station's camera <-
 * target pose from its homography, X_cj = R x + t (t in the target's units). */
typedef struct acal_target_start_work {
  acal_real R[ACAL_MAX_STATIONS][9], t[ACAL_MAX_STATIONS][3];
  uint16_t npt[ACAL_MAX_STATIONS];          /* the target's points seen there; 0: no pose */
  /* the views' refinement (acal_options.decoupled): each view's A_j^-1 e_j
   * and A_j^-1 B_j, its 6x6 block eliminated beside the camera's */
  acal_real ae[ACAL_MAX_STATIONS][6], aB[ACAL_MAX_STATIONS][6 * ACAL_NUM_CAMERA];
  acal_real Av[ACAL_MAX_STATIONS][36], Bv[ACAL_MAX_STATIONS][6 * ACAL_NUM_CAMERA]; /* the blocks while summed */
  /* its jackknife over the stations: the full data's views, and the
   * globals of each leave-one-station-out estimate */
  acal_real R0[ACAL_MAX_STATIONS][9], t0[ACAL_MAX_STATIONS][3], sample[ACAL_MAX_STATIONS][ACAL_NUM_GLOBAL];
} acal_target_start_work;
#endif

typedef struct acal_workspace {
  acal_point_block pt[ACAL_MAX_POINTS];
  acal_real B0[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL], e0[ACAL_NUM_GLOBAL]; /* B0: the station-clustered and robot-noise covariances' scratch afterwards */
  acal_real S[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];   /* reduced matrix of (23) */
  acal_real D[ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL];   /* eq. (24) */
  acal_real dx0[ACAL_NUM_GLOBAL];                   /* step of the globals, ACAL_P_* order */
  acal_real dX[ACAL_MAX_POINTS][3];                 /* step of the points, eq. (22) */
  acal_real Xtrial[ACAL_MAX_POINTS][3];
#if ACAL_MAX_TARGETS
  acal_target_block tg[ACAL_MAX_TARGETS];
#endif
  int32_t active[ACAL_NUM_GLOBAL];                  /* active global indices */
  int32_t m;                                        /* their count */
  uint8_t station_kind[ACAL_MAX_STATIONS];         /* the closed-form start's classification (lib/start.h) */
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
#if ACAL_ROTATED_START || ACAL_MAX_TARGETS
  /* The index by station lives only within acal_covariance_station_robust()
   * and the starts' scratch only within acal_start_rotated() and
   * acal_start_target(): they share their memory (4.5 KiB less RAM in the
   * firmware build). */
  union {
    struct {
      acal_obs_index obs_order[ACAL_MAX_OBS];
      acal_obs_index station_start[ACAL_MAX_STATIONS + 1];
    };
#if ACAL_ROTATED_START
    acal_start_work start;                          /* the rotated start's scratch */
#endif
#if ACAL_MAX_TARGETS
    acal_target_start_work tstart;                  /* the target start's scratch */
#endif
  };
#else
  acal_obs_index obs_order[ACAL_MAX_OBS];
  acal_obs_index station_start[ACAL_MAX_STATIONS + 1];
#endif
} acal_workspace;

/* 1 if point block b moves with a target in the solve (lib/target.c); 0
 * at compile time in a build without targets. */
#if ACAL_MAX_TARGETS
#define ACAL_ON_TARGET(b) ((b)->target >= 0)
#else
#define ACAL_ON_TARGET(b) 0
#endif

/* 1 if observation k (index into acal_problem.obs) was rejected as an outlier. */
static inline int acal_obs_rejected(const acal_workspace *ws, int k) {
  return (ws->rejected[k >> 3] >> (k & 7)) & 1;
}

/* The active globals of model into ws->active/m, which the normal
 * equations (acal_normal_equations() of acal/stages.h) need set. */
void acal_workspace_set_model(acal_workspace *ws, acal_model model);
/* No loss, no rejections; acal_initial_estimate() calls it. */
void acal_workspace_reset(acal_workspace *ws);

#endif
