/* SPDX-License-Identifier: Apache-2.0 */
#include "check.h"
#include "common.h"
#include <stdlib.h>
#include <string.h>
#include <time.h>

int check_failures_in_test;

int run_tests(const char *suite, const test_case *t, int n, int argc, char **argv) {
  int passed = 0, failed = 0;
  for (int k = 0; k < n; k++) {
    if (argc > 1 && !strstr(t[k].name, argv[1])) continue;
    check_failures_in_test = 0;
    clock_t c0 = clock();
    t[k].fn();
    double s = (double)(clock() - c0) / CLOCKS_PER_SEC;
    if (check_failures_in_test) { failed++; printf("FAIL %s/%s (%.2f s)\n", suite, t[k].name, s); }
    else { passed++; printf("PASS %s/%s (%.2f s)\n", suite, t[k].name, s); }
    fflush(stdout);
  }
  printf("%s: %d passed, %d failed\n", suite, passed, failed);
  return failed ? 1 : 0;
}

int check_load_real(const char *rel, acal_problem *p) {
  const char *d = getenv("ACAL_DATA");
  char path[512];
  snprintf(path, sizeof path, "%s/%s", d ? d : "../shared/data", rel);
  FILE *f = fopen(path, "r");
  CHECK(f != NULL, "real data missing: %s (set ACAL_DATA to the shared data folder)", path);
  if (!f) return -1;
  fclose(f);
  int rc = tool_load_session(path, p);
  CHECK(rc == 0, "load %s", path);
  return rc;
}

double check_grid_spacing(const acal_real (*X)[3], int n, int cols, double spacing, double *worst, int *pairs) {
  double sum = 0, mx = 0;
  int np = 0;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < 2; k++) {
      int m = k ? i + cols : i + 1;
      if ((k == 0 && i % cols == cols - 1) || m >= n) continue;
      double d = sqrt(pow((double)(X[i][0] - X[m][0]), 2) + pow((double)(X[i][1] - X[m][1]), 2) + pow((double)(X[i][2] - X[m][2]), 2));
      sum += d; np++;
      if (fabs(d - spacing) > mx) mx = fabs(d - spacing);
    }
  if (worst) *worst = mx;
  if (pairs) *pairs = np;
  return np ? sum / np : 0;
}
