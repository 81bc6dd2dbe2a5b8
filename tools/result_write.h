/* SPDX-License-Identifier: Apache-2.0 */
/* The result JSON the tools write (tools/result_write.c). */
#ifndef ACAL_TOOLS_RESULT_WRITE_H
#define ACAL_TOOLS_RESULT_WRITE_H
#include <stdio.h>
#include "acal/acal.h"
#include "xval.h"

/* Write the result JSON of docs/formats.md; with ws, also the rejected
 * observations ("rejected": [[j, i], ...]); with id, the "identification"
 * object. */
void tool_write_result_json(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                            const acal_identification *id, int with_sigma);
/* The active procedure's figures for the result JSON's "procedure" object. */
typedef struct tool_procedure {
  const char *planner;         /* "optimal" or "grid" */
  int initial_stations, planned_stations;
  double robot_seconds;
} tool_procedure;
/* tool_write_result_json() with a "procedure" object (proc may be NULL). */
void tool_write_result_json_procedure(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                                      const acal_identification *id, int with_sigma, const tool_procedure *proc);
/* ... and a "cross_validation" object (xval may be NULL). */
void tool_write_result_json_xval(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                                 const acal_identification *id, int with_sigma, const tool_procedure *proc,
                                 const tool_xval *xval);
#endif
