/* SPDX-License-Identifier: Apache-2.0 */
/* A calibration allocates nothing on the host either: a counting allocator
 * shim (interposing malloc and friends, forwarding to glibc) watches whole
 * calibrations, robust ones included.  Built without sanitizers, which bring
 * their own allocator. */
#include <stddef.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "sim.h"

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);
extern void *__libc_memalign(size_t, size_t);

static volatile int watching;
static volatile long calls;

void *malloc(size_t n) { if (watching) calls++; return __libc_malloc(n); }
void *calloc(size_t a, size_t b) { if (watching) calls++; return __libc_calloc(a, b); }
void *realloc(void *p, size_t n) { if (watching) calls++; return __libc_realloc(p, n); }
void free(void *p) { if (watching && p) calls++; __libc_free(p); }
void *aligned_alloc(size_t a, size_t n) { if (watching) calls++; return __libc_memalign(a, n); }

static acal_problem P;
static acal_workspace WS;
static acal_result RES, TRUTH;

static void test_shim_counts(void) {
  watching = 1;
  calls = 0;
  void *p = malloc(16);
  free(p);
  watching = 0;
  CHECK(calls == 2, "the shim sees malloc and free (%ld calls)", (long)calls);
}

static void test_calibration_allocates_nothing(void) {
  sim_config c;
  sim_config_default(&c);
  c.points = 20; c.motions = SIM_LARGE; c.model = ACAL_MODEL_FULL;
  char err[100];
  CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim");
  sim_inject_outliers(&P, 0.03, 10, 50, 1, NULL);
  for (int variant = 0; variant < 3; variant++) {
    acal_options o;
    acal_options_default(&o);
    if (variant >= 1) o.loss = ACAL_LOSS_CAUCHY;
    if (variant == 2) o.reject_outliers = 1;
    calls = 0;
    watching = 1;
    acal_status st = acal_calibrate(&P, &o, &WS, &RES);
    acal_real cov[9];
    acal_covariance_points(&WS, &RES, 0, 1, cov);
    watching = 0;
    CHECK(st == ACAL_OK, "variant %d: %s", variant, acal_strerror(st));
    CHECK(calls == 0, "variant %d: %ld allocator calls during a calibration", variant, (long)calls);
  }
  /* the start from rotated stations */
  c.motions = SIM_ROTATED; c.model = ACAL_MODEL_RADIAL;
  CHECK(sim_generate(&c, &P, &TRUTH, err, sizeof err) == 0, "sim rotated");
  {
    acal_options o;
    acal_options_default(&o);
    calls = 0;
    watching = 1;
    acal_status st = acal_calibrate(&P, &o, &WS, &RES);
    watching = 0;
    CHECK(st == ACAL_OK && RES.summary.start_used == ACAL_START_ROTATED, "rotated: %s", acal_strerror(st));
    CHECK(calls == 0, "rotated start: %ld allocator calls during a calibration", (long)calls);
  }
  /* the session reader too */
  static const char text[] = "acal-session 1\nimage 640 480\npose 0 1 2 3 1 0 0 0\nobs 0 0 1.5 2.5\n";
  calls = 0;
  watching = 1;
  acal_problem_init(&P, ACAL_ABI);
  for (const char *s = text; *s;) {
    const char *e = strchr(s, '\n');
    acal_session_line(&P, s, (size_t)(e - s));
    s = e + 1;
  }
  acal_problem_finish(&P);
  watching = 0;
  CHECK(calls == 0, "session reader: %ld allocator calls", (long)calls);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"shim_counts", test_shim_counts},
    {"calibration_allocates_nothing", test_calibration_allocates_nothing},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "noalloc-float" : "noalloc-double", t, 2, argc, argv);
}
