/* SPDX-License-Identifier: Apache-2.0 */
#include "plan_io.h"
#include "common.h"
#include <errno.h>
#include <stdlib.h>
#include <string.h>

int tool_load_plan(const char *path, acal_plan *plan) {
  FILE *f = fopen(path, "r");
  if (!f) { fprintf(stderr, "%s: %s\n", path, strerror(errno)); return -1; }
  acal_plan_init(plan);
  char *line = NULL;
  size_t cap = 0;
  long n;
  int rc = 0;
  while ((n = tool_read_line(f, &line, &cap, path, (long)plan->line_no + 1)) >= 0) {
    acal_status st = acal_plan_line(plan, line, (size_t)n);
    if (st) { fprintf(stderr, "%s:%d: %s\n", path, (int)plan->line_no, acal_strerror(st)); rc = -1; break; }
  }
  if (n == -2) rc = -1;
  free(line);
  fclose(f);
  if (!rc && (!plan->header_seen || plan->num_stations == 0)) {
    fprintf(stderr, "%s: not a plan (expected \"acal-plan 1\" and stations)\n", path);
    rc = -1;
  }
  return rc;
}

int tool_write_plan(FILE *f, const acal_plan *plan, const char *comment) {
  static const char *kind[3] = {"reference", "translation", "rotation"};
  fprintf(f, "acal-plan 1\n");
  if (comment) fprintf(f, "# %s\n", comment);
  fprintf(f, "# station <j> <kind> <depth level> <tx ty tz (mm)> <qw qx qy qz>: flange pose T_bg to move to\n");
  fprintf(f, "image %d %d\n", (int)plan->width, (int)plan->height);
  for (int j = 0; j < plan->num_stations; j++) {
    const acal_plan_station *s = &plan->st[j];
    acal_real q[4];
    acal_rot_to_quat(s->R_bg, q);
    fprintf(f, "station %d %s %d %.6f %.6f %.6f %.12f %.12f %.12f %.12f\n", j, kind[s->kind], s->level, (double)s->t_bg[0],
            (double)s->t_bg[1], (double)s->t_bg[2], (double)q[0], (double)q[1], (double)q[2], (double)q[3]);
  }
  return ferror(f) ? -1 : 0;
}
