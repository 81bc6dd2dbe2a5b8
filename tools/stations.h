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
/* The pose T_bg exp(xi) (xi = t mm, w rad about the flange's axes): the
 * flange corrected by xi. */
void tool_flange_corrected(const acal_real R[9], const acal_real t[3], const double xi[6], acal_real Rp[9], acal_real tp[3]);
/* The noise the station tests find (sig: image px, flange mm and rad per
 * axis) with r's camera, hand-eye and points (r calibrated on frame, whose
 * station 0 places the points) at the measured poses of p (frame's
 * stations and observations): the image noise from the stations' own fits,
 * the flange's by maximum likelihood from their corrections.  0, or -1 if
 * no station could be fitted. */
int tool_station_noise(const acal_problem *frame, const acal_result *r, const acal_problem *p, double sig[3]);
/* Each station's correction xi[j] of p's pose (as tool_flange_corrected())
 * that best fits its image with r and the points as above under the prior
 * N(0, diag(sig[1]^2 I, sig[2]^2 I)) against image noise sig[0]: Gauss-
 * Newton on its observations plus the prior; zero where a station sees no
 * known point.  The stations corrected. */
int tool_station_corrections(const acal_problem *frame, const acal_result *r, const acal_problem *p, const double sig[3],
                             double (*xi)[6]);
#endif
