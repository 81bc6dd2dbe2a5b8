/* SPDX-License-Identifier: Apache-2.0 */
/* The estimate under the robot model: each station's true flange pose is
 * the measured one corrected, T_bg exp(xi_j) (xi_j = translation mm,
 * rotation rad about the flange's axes), xi_j ~ N(0, diag(s_t^2 I, s_r^2 I)),
 * the image noise s_px; the maximum-likelihood estimate of the camera,
 * hand-eye, points and corrections, and the globals' covariance with the
 * corrections as unknowns (docs/algorithm.md has the model's reduction). */
#ifndef ACAL_TOOLS_ROBOT_MODEL_H
#define ACAL_TOOLS_ROBOT_MODEL_H
#include <stdio.h>
#include "acal/acal.h"

typedef struct tool_robot_model {
  double given_mm, given_deg;            /* the flange noise given; NaN: estimated (auto) */
  double sigma_px, sigma_mm, sigma_deg;  /* the noise of the estimate */
  int iterations;                        /* Gauss-Newton steps of the joint solve, over all rounds */
  int rounds;                            /* noise estimates (1 with the flange noise given) */
  double objective;                      /* sum |r|^2 / s_px^2 + sum xi^T D^-1 xi at the estimate */
  int num;                               /* stations */
  int station[ACAL_MAX_STATIONS];        /* the session's station numbers */
  uint8_t has[ACAL_MAX_STATIONS];        /* a correction was estimated (the station has a pose) */
  double xi[ACAL_MAX_STATIONS][6];       /* mm, rad */
} tool_robot_model;

/* "auto" or "MM,DEG" (both > 0) into x; 0, or -1 with a message naming
 * what is wrong. */
int tool_robot_model_parse(const char *prog, const char *v, tool_robot_model *x);
/* The estimate of p under the model: r (calibrated on p with options o,
 * ws its workspace) becomes the estimate, with the corrected poses in q
 * (p's stations and observations; r's points are placed by q's station 0)
 * and ws calibrated on q; r's covariances are the model's (sigma_kind
 * ACAL_SIGMA_ROBOT_MODEL), robot_sigma_* its noise; station_of[j] the
 * session number of p's station j (NULL: j).  ACAL_OK or the failure's
 * status. */
acal_status tool_robot_model_run(const acal_problem *p, const acal_options *o, acal_problem *q, acal_workspace *ws,
                                 acal_result *r, const int *station_of, tool_robot_model *x);
/* The estimate the result JSON writes (robot_model, station_corrections), if set. */
extern const tool_robot_model *tool_result_robot_model;
void tool_robot_model_json(FILE *f, const tool_robot_model *x);
void tool_robot_model_print(FILE *f, const tool_robot_model *x);
#endif
