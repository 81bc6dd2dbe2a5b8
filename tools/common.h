/* SPDX-License-Identifier: Apache-2.0 */
/* Host-side helpers shared by the tools; this header declares them all
 * (one header per file, included here). */
#ifndef ACAL_TOOLS_COMMON_H
#define ACAL_TOOLS_COMMON_H
#include <stdio.h>
#include "acal/acal.h"
#include "sim.h"
#include "options.h"
#include "args.h"
#include "checks.h"
#include "result_read.h"
#include "result_write.h"
#include "xval.h"

/* The longest line the tools read from a text file (session, plan, pose
 * file): the tools write lines of at most a few hundred bytes. */
#define TOOL_LINE_MAX 65536
/* One line of f (path for the message; its number ln) into *line (malloc'ed
 * once, *cap its size; free it after), NUL-terminated with its '\n': its
 * length; -1 at the end of the file (or a read error: ferror); -2 after
 * printing "path:ln: line longer than TOOL_LINE_MAX bytes" to stderr. */
long tool_read_line(FILE *f, char **line, size_t *cap, const char *path, long ln);

/* Read a session file into p (finished).  On failure prints
 * "path:line: reason" to stderr and returns -1. */
int tool_load_session(const char *path, acal_problem *p);

/* The model test of an identification (acal_identification.station_robust):
 * "F", "station-clustered Wald" or "robot-noise Wald" (the result JSON's
 * "test"); with label, "F-test" or "... Wald test" for the tools' lines. */
const char *tool_test_name(int station_robust, int label);
/* The sigmas' kind (acal_summary.sigma_kind) in a phrase for the text output. */
const char *tool_sigma_kind_text(int kind);
/* Solve the n x n system A x = b in place (Gaussian elimination, partial
 * pivoting): 0, or -1 if singular.  x is left in b. */
int tool_solve(int n, double *A, double *b);
/* Monotonic clock, seconds. */
double tool_seconds(void);
/* The fit's rms residual per point (2-D, px), as OpenCV reports it:
 * summary.rms_px is per image coordinate. */
double tool_rms_2d(const acal_result *r);

#endif
