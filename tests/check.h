/* SPDX-License-Identifier: Apache-2.0 */
/* Minimal test harness: each CHECK prints on failure; each test prints one
 * PASS/FAIL line; main prints "N passed, N failed". */
#ifndef ACAL_TESTS_CHECK_H
#define ACAL_TESTS_CHECK_H
#include <stdio.h>
#include <math.h>

extern int check_failures_in_test;
#define CHECK(cond, ...) do { if (!(cond)) { check_failures_in_test++; \
  fprintf(stdout, "    %s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
  fprintf(stdout, __VA_ARGS__); fputc('\n', stdout); } } while (0)
#define CHECK_NEAR(a, b, tol, what) CHECK(fabs((double)(a) - (double)(b)) <= (tol), \
  "%s: %.12g vs %.12g (tol %.3g)", what, (double)(a), (double)(b), (double)(tol))

/* A tolerance by precision: d in the double build, f in the float build
 * (needs acal/config.h's ACAL_REAL_IS_FLOAT where it is used). */
#define TOL(d, f) (ACAL_REAL_IS_FLOAT ? (f) : (d))

typedef void (*test_fn)(void);
typedef struct { const char *name; test_fn fn; } test_case;
int run_tests(const char *suite, const test_case *t, int n, int argc, char **argv);

#include "acal/acal.h"
/* Load a session of the shared real data ($ACAL_DATA/rel) into p; a missing
 * or unreadable file fails the test.  0 or -1. */
int check_load_real(const char *rel, acal_problem *p);
/* Distances between the row and column neighbours of n points on a grid of
 * cols columns (ids row by row): their mean, and in *worst the largest
 * difference from spacing, in *pairs their count. */
double check_grid_spacing(const acal_real (*X)[3], int n, int cols, double spacing, double *worst, int *pairs);
#endif
