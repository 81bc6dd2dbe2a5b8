/* SPDX-License-Identifier: Apache-2.0 */
/* Plan files for the tools (format in docs/planning.md). */
#ifndef ACAL_TOOLS_PLAN_IO_H
#define ACAL_TOOLS_PLAN_IO_H
#include <stdio.h>
#include "acal/acal.h"
int tool_load_plan(const char *path, acal_plan *plan);  /* 0, or -1 with path:line: reason */
int tool_write_plan(FILE *f, const acal_plan *plan, const char *comment);
#endif
