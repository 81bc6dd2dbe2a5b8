/* SPDX-License-Identifier: Apache-2.0 */
/* The result JSON read back, strictly (tools/result_read.c). */
#ifndef ACAL_TOOLS_RESULT_READ_H
#define ACAL_TOOLS_RESULT_READ_H
#include <stdio.h>
#include "acal/acal.h"

/* Read the parts of a result JSON that the tools compare (model, camera,
 * hand_eye, points).  Returns 0, or -1 with a message on stderr. */
int tool_read_result_json(const char *path, acal_result *r);
/* The same, and the "image" size if the file has one (else 0 x 0). */
int tool_read_result_json_image(const char *path, acal_result *r, int *w, int *h);
int tool_read_result_json_ex(const char *path, acal_result *r, int *w, int *h);
/* What a result file held besides the required parts. */
typedef struct tool_result_file {
  int width, height;   /* "image", 0 x 0 if absent */
  uint32_t sigma_have; /* bit k: the "sigma" object has global k (acal_params[k]) */
  int sigma_points;    /* 1: it has a sigma for every point ("points") */
  int mount;           /* acal_mount of "mount" (eye-in-hand if absent) */
  int transform_cov;   /* 1: "transform_covariance" read into r->cov_global */
  int xval_folds;      /* "cross_validation": its folds (0 if absent) and overall rms (px, 2-D; NaN: none) */
  double xval_rms_px;
} tool_result_file;
/* Row a (0..5) of the result's "transform_covariance": the global of t_x t_y
 * t_z w_x w_y w_z (ACAL_P_*). */
int tool_transform_param(int a);
/* Every value is checked (docs/formats.md); a "points" entry null (a point the
 * calibration dropped) gives NaN coordinates and sigmas.  0, or -1 with
 * "path:line: key: reason" on stderr. */
int tool_read_result_file(const char *path, acal_result *r, tool_result_file *info);
/* The same on the text[0, len) of a file called name, messages on err. */
int tool_parse_result(const char *name, const char *text, size_t len, acal_result *r, tool_result_file *info, FILE *err);
/* The result's points in the frame they are fixed in, whatever its station 0:
 * "points_base" (eye-in-hand) or, eye-to-hand, "points" with "points_frame":
 * "gripper" (docs/formats.md).  X gets max entries at most, NaN for a null
 * (a point the calibration dropped); *n their count.  0; 1 if the file has
 * none (a result written without its session); -1 with a message on stderr. */
int tool_read_result_user_points(const char *path, acal_real (*X)[3], int max, int *n);
#endif
