/* SPDX-License-Identifier: Apache-2.0 */
/* How well a calibration predicts what it did not see: the pixels of held-out
 * stations (cross-validation) or of a new recording, from the robot poses
 * alone (tools/xval.c; docs/formats.md, "cross_validation"). */
#ifndef ACAL_TOOLS_XVAL_H
#define ACAL_TOOLS_XVAL_H
#include <stdio.h>
#include "acal/acal.h"

/* The fold of station j in a K-fold cross-validation: j mod K, so that every
 * fold spreads over the recording. */
static inline int tool_xval_fold(int j, int folds) { return j % folds; }
/* 0 if the session p (read from path) has at least folds stations, else -1
 * and "prog: --cross-validate K: more folds than the N stations of path" on
 * stderr. */
int tool_xval_check_folds(const char *prog, const char *path, const acal_problem *p, int folds);

/* Point Xu (mm, in the frame it is fixed in: the base for eye-in-hand, the
 * flange for eye-to-hand) in the camera frame with the flange at (R_bg, t_bg):
 * R_cg, t_cg is the hand-eye transform (camera -> gripper) or, eye-to-hand,
 * camera -> base.  At station 0's pose, the point in <c0>. */
void tool_point_camera(int32_t mount, const acal_real R_cg[9], const acal_real t_cg[3], const acal_real Xu[3],
                       const acal_real R_bg[9], const acal_real t_bg[3], acal_real Xc[3]);
/* The pixel at which the camera sees point Xu there (tool_point_camera), by
 * the lens's projection (acal_project_pixel).
 * *depth: the point's z in the camera frame.  0, or -1 if the point is behind
 * the camera or the distortion does not invert. */
int tool_predict_pixel(const acal_camera *cam, int32_t mount, const acal_real R_cg[9], const acal_real t_cg[3],
                       const acal_real Xu[3], const acal_real R_bg[9], const acal_real t_bg[3], acal_real *u, acal_real *v,
                       acal_real *depth);

/* The problem of the stations j of p with keep[j], renumbered 0, 1, ... in
 * order (station_of[new] = j), everything else as p said (mount, image,
 * point ids); finished.  The first kept station is the reference.  0, or the
 * library's status. */
acal_status tool_problem_stations(const acal_problem *p, const uint8_t *keep, acal_problem *q, int *station_of);

/* The prediction errors, per station and over all, of a cross-validation
 * (folds >= 2) or of a validation on a new recording (folds 0). */
#define TOOL_XVAL_REASON 200
typedef struct tool_xval_station {
  int station, fold, obs;
  double rms_px, p95_px, rms_mm, p95_mm; /* 2-D: sqrt(mean(du^2 + dv^2)); mm at the point's depth */
  int first;                             /* its errors: err_px[first .. first + obs) */
} tool_xval_station;
typedef struct tool_xval {
  int folds;
  int obs;                               /* observations predicted */
  double rms_px, p95_px, rms_mm, p95_mm; /* NaN if none */
  int num_stations;
  tool_xval_station station[ACAL_MAX_STATIONS];
  int num_failed;                        /* folds whose calibration failed */
  int failed_fold[ACAL_MAX_STATIONS];
  char failed_reason[ACAL_MAX_STATIONS][TOOL_XVAL_REASON];
  int dropped[ACAL_MAX_STATIONS];        /* per fold: points its training saw too rarely */
  int unpredicted_obs;                   /* observations of points the predictor does not know (or behind the camera) */
  uint8_t unpredicted[ACAL_MAX_POINTS];  /* which points */
  double err_px[ACAL_MAX_OBS], err_mm[ACAL_MAX_OBS];
} tool_xval;

void tool_xval_init(tool_xval *x, int folds);
/* Predict the observations of station j of p (poses and pixels as
 * measured) from camera cam, transform (R_cg, t_cg) of the mount and the
 * points Xu[i] (user frame, tool_predict_pixel) known where known[i]; fold
 * is the station's (-1 for none). */
void tool_xval_add_station(tool_xval *x, const acal_problem *p, int j, int fold, const acal_camera *cam,
                           const acal_real R_cg[9], const acal_real t_cg[3], const acal_real (*Xu)[3],
                           const uint8_t *known);
/* A fold whose calibration failed, and why (the library's words). */
void tool_xval_fail(tool_xval *x, int fold, const char *reason);
/* The figures per station and over all, once every station is in. */
void tool_xval_finish(tool_xval *x);
/* The text block: a line per station, the overall line, the failed folds,
 * the points not predicted. */
void tool_xval_print(FILE *f, const tool_xval *x);
/* The result JSON's "cross_validation" object (docs/formats.md), without a
 * key or a trailing newline. */
void tool_xval_json(FILE *f, const tool_xval *x);
#endif
