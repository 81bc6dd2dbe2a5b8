#include "check.h"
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
