/* SPDX-License-Identifier: Apache-2.0 */
/* Host-side helpers shared by the tools: the line reader, the session
 * loader, small numerics. */
#include "common.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

long tool_read_line(FILE *f, char **line, size_t *cap, const char *path, long ln) {
  if (*cap < TOOL_LINE_MAX + 2) { /* the longest line, its '\n' and the NUL */
    char *b = realloc(*line, TOOL_LINE_MAX + 2);
    if (!b) { fprintf(stderr, "%s:%ld: out of memory\n", path, ln); return -2; }
    *line = b; *cap = TOOL_LINE_MAX + 2;
  }
  long n = 0;
  int c;
  while ((c = getc(f)) != EOF) {
    if (n == TOOL_LINE_MAX && c != '\n') { fprintf(stderr, "%s:%ld: line longer than %d bytes\n", path, ln, TOOL_LINE_MAX); return -2; }
    (*line)[n++] = (char)c;
    if (c == '\n') break;
  }
  (*line)[n] = 0;
  return n ? n : -1;
}

int tool_load_session(const char *path, acal_problem *p) {
  FILE *f = fopen(path, "r");
  if (!f) { fprintf(stderr, "%s: %s\n", path, strerror(errno)); return -1; }
  acal_status st = acal_problem_init(p, ACAL_ABI);
  if (st) { fprintf(stderr, "%s: %s\n", path, acal_strerror(st)); fclose(f); return -1; }
  char *line = NULL;
  size_t cap = 0;
  long n;
  while ((n = tool_read_line(f, &line, &cap, path, (long)p->line_no + 1)) >= 0) {
    st = acal_session_line(p, line, (size_t)n);
    if (st) {
      fprintf(stderr, "%s:%d: %s", path, (int)p->line_no, acal_strerror(st));
      if (st == ACAL_ERR_OBS_OUTSIDE) { /* at an image line after the obs lines: name the obs */
        int w, h;
        if (sscanf(line, " image %d %d", &w, &h) == 2) p->width = w, p->height = h;
        for (int k = 0; k < p->num_obs; k++)
          if (!acal_problem_pixel_inside(p, p->obs[k].u, p->obs[k].v)) {
            fprintf(stderr, ": obs %d %d at %g %g", p->obs[k].station, p->obs[k].point, (double)p->obs[k].u, (double)p->obs[k].v);
            break;
          }
        fprintf(stderr, " in the %dx%d image", (int)p->width, (int)p->height);
      }
      fprintf(stderr, "\n");
      free(line); fclose(f);
      return -1;
    }
  }
  free(line);
  int rd_err = ferror(f);
  fclose(f);
  if (n == -2) return -1;
  if (rd_err) { fprintf(stderr, "%s: read error\n", path); return -1; }
  if (!p->header_seen) { fprintf(stderr, "%s:1: %s\n", path, acal_strerror(ACAL_ERR_HEADER)); return -1; }
  st = acal_problem_finish(p);
  if (st) { fprintf(stderr, "%s:%d: %s\n", path, (int)p->line_no, acal_strerror(st)); return -1; }
  tool_check_session_units(stderr, path, p);
  return 0;
}

double tool_rms_2d(const acal_result *r) { return (double)r->summary.rms_px * sqrt(2.0); }

int tool_solve(int n, double *A, double *b) {
  for (int c = 0; c < n; c++) {
    int piv = c;
    for (int r = c + 1; r < n; r++) if (fabs(A[r * n + c]) > fabs(A[piv * n + c])) piv = r;
    if (fabs(A[piv * n + c]) < 1e-300) return -1;
    if (piv != c) {
      for (int k = 0; k < n; k++) { double t = A[c * n + k]; A[c * n + k] = A[piv * n + k]; A[piv * n + k] = t; }
      double t = b[c]; b[c] = b[piv]; b[piv] = t;
    }
    for (int r = c + 1; r < n; r++) {
      double f = A[r * n + c] / A[c * n + c];
      for (int k = c; k < n; k++) A[r * n + k] -= f * A[c * n + k];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; r--) {
    double s = b[r];
    for (int k = r + 1; k < n; k++) s -= A[r * n + k] * b[k];
    b[r] = s / A[r * n + r];
  }
  return 0;
}

double tool_seconds(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

const char *tool_sigma_kind_text(int kind) {
  switch (kind) {
  case ACAL_SIGMA_GAUSS_MARKOV: return "gauss-markov (independent image noise only)";
  case ACAL_SIGMA_STATION_CLUSTERED: return "station-clustered (the robot's pose errors, shared by a station's points, included)";
  case ACAL_SIGMA_ROBOT_NOISE: return "robot-noise (image and flange noise modelled, components estimated)";
  case ACAL_SIGMA_JACKKNIFE: return "jackknife over the stations (the globals; points and targets gauss-markov)";
  case ACAL_SIGMA_ROBOT_MODEL: return "robot-model (each station's flange correction an unknown under its prior)";
  }
  return "unknown";
}

const char *tool_test_name(int station_robust, int label) {
  static char buf[ACAL_SIGMA_LAST + 1][40];
  const int kind = station_robust == ACAL_SIGMA_ROBOT_NOISE ? ACAL_SIGMA_ROBOT_NOISE : station_robust != 0;
  if (!label) return acal_sigma_kind_test(kind);
  snprintf(buf[kind], sizeof buf[kind], "%s%s", acal_sigma_kind_test(kind), kind ? " test" : "-test"); /* "F-test", "... Wald test" */
  return buf[kind];
}
