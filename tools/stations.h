/* SPDX-License-Identifier: Apache-2.0 */
/* Each station tested against its robot pose: the flange-pose correction
 * that best explains its image, everything else held, and its chi-square
 * against the image noise and the flange noise that the stations show. */
#ifndef ACAL_TOOLS_STATIONS_H
#define ACAL_TOOLS_STATIONS_H
#include <stdio.h>
#include "acal/acal.h"

#define TOOL_STATION_CAUSE 160
typedef struct tool_station_test {
  int station;             /* the session's station number */
  int obs;                 /* observations of known points there */
  double mm, deg;          /* the correction's translation and rotation (flange frame) */
  double chi2;             /* against its covariance, 6 dof; NaN if not tested */
  int fails;
  char cause[TOOL_STATION_CAUSE];
} tool_station_test;
typedef struct tool_station_tests {
  int num;                  /* stations tested or not, in order */
  double critical, alpha;   /* chi2_6 at 1 - alpha / tested (Bonferroni) */
  double sigma_px, sigma_mm, sigma_deg; /* the noise the test assumes */
  int tested, failing;
  tool_station_test t[ACAL_MAX_STATIONS];
  int num_rejected;
  int rejected[ACAL_MAX_STATIONS];   /* session station numbers, by --reject-stations */
} tool_station_tests;

/* The test of every station of p (calibrated as r with options o,
 * station_of[j] its session number) at significance alpha; the causes of
 * the failures named (swapped poses, poses shifted by one, a single
 * station).  Recalibrations with o and r's model test the shift. */
void tool_station_tests_run(const acal_problem *p, const acal_result *r, const acal_options *o,
                            double alpha, const int *station_of, tool_station_tests *x);
/* sigma0 (px) of p calibrated with options o and model with station j's
 * image at the pose of station j + d (d = +1 or -1); NaN if that fails. */
double tool_shifted_sigma0(const acal_problem *p, const acal_options *o, acal_model model, int d);
/* The tests the result JSON writes (station_tests, rejected_stations),
 * if set. */
extern const tool_station_tests *tool_result_station_tests;
/* station_tests and rejected_stations, the JSON's members (docs/formats.md). */
void tool_station_tests_json(FILE *f, const tool_station_tests *x);
/* The failing stations, worst first, one line each. */
void tool_station_tests_print(FILE *f, const tool_station_tests *x);
#endif
