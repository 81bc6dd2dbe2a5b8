/* SPDX-License-Identifier: Apache-2.0 */
/* Session reader: every malformed-input case returns its named error with
 * the line number, and keeps what was accepted before it. */
#include <string.h>
#include "acal/acal.h"
#include "check.h"

static acal_problem P;

static acal_status feed(const char *text) {
  acal_status st = acal_problem_init(&P, ACAL_ABI);
  if (st) return st;
  const char *s = text;
  while (*s) {
    const char *e = strchr(s, '\n');
    size_t n = e ? (size_t)(e - s) : strlen(s);
    st = acal_session_line(&P, s, n);
    if (st) return st;
    s += n + (e ? 1 : 0);
  }
  return acal_problem_finish(&P);
}

#define GOOD_HEAD "acal-session 1\nimage 640 480\npose 0 1 2 3 1 0 0 0\n"

static void test_good(void) {
  acal_status st = feed("# comment\n\nacal-session 1   # trailing\nimage 640 480\n"
                        "pose 0 1 2 3 1 0 0 0\npose 1 1.5e1 -2 3 0.7071067812 0.7071067812 0 0\n"
                        "x-vendor anything at all\nobs 0 0 10.5 20.25\nobs 1 0 11 21\nobs 1 3 1e2 2E+1\n");
  CHECK(st == ACAL_OK, "%s", acal_strerror(st));
  CHECK(P.num_obs == 3 && P.num_points == 4 && P.num_stations == 2, "counts %d %d %d", (int)P.num_obs, (int)P.num_points, (int)P.num_stations);
  /* the values below come out exact in both builds (achieved 0) */
  CHECK_NEAR(P.obs[2].u, 100, 1e-12, "1e2");
  CHECK_NEAR(P.obs[2].v, 20, 1e-12, "2E+1");
  acal_real Rb[9], tb[3];
  CHECK(acal_problem_pose(&P, 1, Rb, tb) == ACAL_OK, "pose back");
  CHECK_NEAR(tb[0], 15, 1e-12, "1.5e1 (T_bg recovered after finish)");
  CHECK_NEAR(Rb[7], 1, TOL(1e-12, 1e-6), "R_bg recovered");
  /* H_g01 for R_1 = Rx(90): t = R1^T (t0 - t1) */
  CHECK_NEAR(P.stations[1].t_g0j[0], -14, TOL(1e-12, 1e-6), "t_g01 x");
}

static void expect(const char *text, acal_status want, int line, const char *what) {
  acal_status st = feed(text);
  CHECK(st == want, "%s: got '%s', want '%s'", what, acal_strerror(st), acal_strerror(want));
  if (line > 0) CHECK(P.line_no == line, "%s: line %d, want %d", what, (int)P.line_no, line);
}

static void test_errors(void) {
  expect("image 640 480\n", ACAL_ERR_HEADER, 1, "no header");
  expect("acal-session 2\n", ACAL_ERR_HEADER, 1, "version 2");
  expect("acal-session 1\nacal-session 1\n", ACAL_ERR_HEADER, 2, "second header");
  expect(GOOD_HEAD "obs 0 0 1.0 abc\n", ACAL_ERR_NUMBER, 4, "non-numeric");
  expect(GOOD_HEAD "obs 0 0 1.0 nan\n", ACAL_ERR_NUMBER, 4, "nan");
  expect(GOOD_HEAD "obs 0 0 inf 1\n", ACAL_ERR_NUMBER, 4, "inf");
  expect(GOOD_HEAD "obs 0 0 1e999 1\n", ACAL_ERR_NUMBER, 4, "overflow");
  expect(GOOD_HEAD "obs 0 0 1.0.0 1\n", ACAL_ERR_NUMBER, 4, "two dots");
  expect(GOOD_HEAD "obs -1 0 1 1\n", ACAL_ERR_NUMBER, 4, "negative index");
  expect(GOOD_HEAD "obs 0 0 1\n", ACAL_ERR_SYNTAX, 4, "missing field");
  expect(GOOD_HEAD "obs 0 0 1 2 3\n", ACAL_ERR_SYNTAX, 4, "extra field");
  expect(GOOD_HEAD "pose 1 0 0 0 1.01 0 0 0\n", ACAL_ERR_QUATERNION, 4, "non-unit quaternion");
  expect(GOOD_HEAD "pose 1 0 0 0 0 0 0 0\n", ACAL_ERR_QUATERNION, 4, "zero quaternion");
  expect(GOOD_HEAD "pose 0 0 0 0 1 0 0 0\n", ACAL_ERR_DUPLICATE, 4, "duplicate pose");
  expect(GOOD_HEAD "obs 0 0 1 1\nobs 0 0 2 2\n", ACAL_ERR_DUPLICATE, 5, "duplicate obs");
  expect(GOOD_HEAD "image 10 10\n", ACAL_ERR_DUPLICATE, 4, "duplicate image");
  expect(GOOD_HEAD "obs 0 99999 1 1\n", ACAL_ERR_LIMIT, 4, "point beyond limit");
  expect(GOOD_HEAD "pose 99999 0 0 0 1 0 0 0\n", ACAL_ERR_LIMIT, 4, "station beyond limit");
  expect(GOOD_HEAD "obs 1 0 1 1\n", ACAL_ERR_NO_POSE, 0, "obs without pose");
  expect("acal-session 1\nimage 640 480\npose 1 0 0 0 1 0 0 0\nobs 1 0 1 1\n", ACAL_ERR_NO_POSE, 0, "no station 0");
  expect(GOOD_HEAD "bogus 1 2\n", ACAL_ERR_UNKNOWN_LINE, 4, "unknown line kind");
  expect(GOOD_HEAD "image 0 480\n", ACAL_ERR_DUPLICATE, 4, "second image line");
  expect("acal-session 1\nimage 0 480\n", ACAL_ERR_NO_IMAGE, 2, "zero width");
  expect("acal-session 1\nimage 64x 480\n", ACAL_ERR_NUMBER, 2, "bad width");
  expect("acal-session 1\npose 0 1 2 3 1 0 0 0\nobs 0 0 1 1\n", ACAL_ERR_NO_IMAGE, 0, "no image line");
  expect(GOOD_HEAD, ACAL_ERR_EMPTY, 0, "no observations");
  expect(GOOD_HEAD "obs 0 0 1 1 1 1 1 1 1 1 1 1 1\n", ACAL_ERR_SYNTAX, 4, "many fields");
  /* a pixel outside the image (the pixels span -0.5..width-0.5, half a pixel more allowed) */
  expect(GOOD_HEAD "obs 0 0 1500 20\n", ACAL_ERR_OBS_OUTSIDE, 4, "u beyond the width");
  expect(GOOD_HEAD "obs 0 0 10 480.01\n", ACAL_ERR_OBS_OUTSIDE, 4, "v beyond the height");
  expect(GOOD_HEAD "obs 0 0 -1.01 20\n", ACAL_ERR_OBS_OUTSIDE, 4, "u below -1");
  expect(GOOD_HEAD "obs 0 0 -1 -0.3\nobs 0 1 640 480\n", ACAL_OK, 5, "edges and half a pixel beyond them");
  /* the image line may come last: checked there, and the size is not taken */
  expect("acal-session 1\npose 0 1 2 3 1 0 0 0\nobs 0 0 10 20\nobs 0 1 700 20\nimage 640 480\n", ACAL_ERR_OBS_OUTSIDE, 5, "image line after an obs outside it");
  CHECK(P.width == 0, "size of the refused image line not kept (%d)", (int)P.width);
  expect("acal-session 1\npose 0 1 2 3 1 0 0 0\nobs 0 0 10 20\nimage 640 480\n", ACAL_OK, 4, "image line after obs inside it");
  /* a NUL byte inside a line */
  acal_problem_init(&P, ACAL_ABI);
  acal_session_line(&P, "acal-session 1", 14);
  CHECK(acal_session_line(&P, "obs 0\0 0 1 1", 12) == ACAL_ERR_SYNTAX, "NUL byte");
}

static void test_small_quaternion_error_renormalised(void) {
  acal_status st = feed(GOOD_HEAD "pose 1 0 0 0 1.0000005 0 0 0\nobs 0 0 1 1\nobs 1 0 1 1\n");
  CHECK(st == ACAL_OK, "%s", acal_strerror(st));
  acal_real R[9], t[3];
  acal_problem_pose(&P, 1, R, t);
  CHECK_NEAR(R[0], 1, TOL(1e-12, 1e-6), "renormalised"); /* achieved 0 in both */
}

static void test_keeps_good_data(void) {
  acal_status st = feed(GOOD_HEAD "obs 0 0 1 1\nobs 0 1 2 2\nobs 0 2 x 3\n");
  CHECK(st == ACAL_ERR_NUMBER, "error");
  CHECK(P.num_obs == 2 && P.obs[1].u == 2, "earlier observations kept (%d)", (int)P.num_obs);
  /* the caller may carry on after a bad line */
  CHECK(acal_session_line(&P, "obs 0 2 3 3", 11) == ACAL_OK, "continue");
  CHECK(acal_problem_finish(&P) == ACAL_OK, "finish");
}

static void test_add_after_finish(void) {
  /* a daemon adds stations one by one and finishes after each */
  CHECK(feed(GOOD_HEAD "obs 0 0 1 1\n") == ACAL_OK, "first");
  acal_real t[3] = {11, 2, 3}, q[4] = {1, 0, 0, 0};
  CHECK(acal_problem_add_pose(&P, 1, t, q) == ACAL_OK, "pose 1");
  CHECK(acal_problem_add_obs(&P, 1, 0, 2, 2) == ACAL_OK, "obs 1");
  CHECK(acal_problem_finish(&P) == ACAL_OK, "finish again");
  /* exact in both builds (achieved 0) */
  CHECK_NEAR(P.stations[1].t_g0j[0], -10, 1e-12, "H_g01 from the kept T_bg0");
  CHECK_NEAR(P.stations[0].t_g0j[0], 0, 1e-12, "station 0 stays identity");
  CHECK(acal_problem_finish(&P) == ACAL_OK && fabs((double)P.stations[1].t_g0j[0] + 10) < 1e-12, "finish is idempotent");
}

static void test_abi_and_limits(void) {
  CHECK(acal_problem_init(&P, ACAL_ABI ^ 1u) == ACAL_ERR_ABI_MISMATCH, "ABI mismatch detected");
  CHECK(acal_problem_init(NULL, ACAL_ABI) == ACAL_ERR_ARGUMENT, "NULL");
  acal_problem_init(&P, ACAL_ABI);
  acal_real t[3] = {0, 0, 0}, q[4] = {1, 0, 0, 0};
  CHECK(acal_problem_add_pose(&P, ACAL_MAX_STATIONS, t, q) == ACAL_ERR_LIMIT, "station limit");
  CHECK(acal_problem_add_obs(&P, 0, ACAL_MAX_POINTS, 1, 1) == ACAL_ERR_LIMIT, "point limit");
  CHECK(acal_problem_add_obs(&P, 0, 0, (acal_real)NAN, 1) == ACAL_ERR_NUMBER, "NaN obs");
}

/* A matrix that is no rotation is named so, not as a quaternion; the station
 * stays free for a good pose. */
static void test_pose_matrix(void) {
  acal_problem_init(&P, ACAL_ABI);
  const acal_real t[3] = {0, 0, 0};
  const acal_real scaled[9] = {1.01, 0, 0, 0, 1, 0, 0, 0, 1}, mirrored[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
  const acal_real sheared[9] = {1, 0.01, 0, 0, 1, 0, 0, 0, 1}, turned[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  CHECK(acal_problem_add_pose_matrix(&P, 0, scaled, t) == ACAL_ERR_ROTATION_MATRIX, "scaled matrix");
  CHECK(acal_problem_add_pose_matrix(&P, 0, sheared, t) == ACAL_ERR_ROTATION_MATRIX, "sheared matrix");
  CHECK(acal_problem_add_pose_matrix(&P, 0, mirrored, t) == ACAL_ERR_ROTATION_MATRIX, "reflection");
  CHECK(strstr(acal_strerror(ACAL_ERR_ROTATION_MATRIX), "matrix") != NULL, "text names the matrix: %s", acal_strerror(ACAL_ERR_ROTATION_MATRIX));
  CHECK(strstr(acal_strerror(ACAL_ERR_QUATERNION), "quaternion") != NULL, "text names the quaternion: %s", acal_strerror(ACAL_ERR_QUATERNION));
  CHECK(acal_problem_add_pose_matrix(&P, 0, turned, t) == ACAL_OK && P.stations[0].has_pose, "a rotation is taken after the refusals");
}

static void test_parse_real(void) {
  static const struct { const char *s; double v; int ok; } cases[] = {
    {"0", 0, 1}, {"-0.5", -0.5, 1}, {"+3", 3, 1}, {".25", 0.25, 1}, {"5.", 5, 1},
    {"1e-3", 1e-3, 1}, {"-2.5E+2", -250, 1}, {"123456789012345678901234", 1.2345678901234568e23, 1},
    {"0.000000000000000000000000123", 1.23e-25, 1}, {"1e-400", 0, 1},
    {"", 0, 0}, {"-", 0, 0}, {"e5", 0, 0}, {"1e", 0, 0}, {"0x10", 0, 0}, {"nan", 0, 0}, {"1,5", 0, 0}};
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    acal_real v = -99;
    int rc = acal_parse_real(cases[k].s, strlen(cases[k].s), &v);
    CHECK((rc == 0) == cases[k].ok, "'%s' accepted=%d", cases[k].s, rc == 0);
    /* achieved: relative 1.4e-16 double, 7.5e-8 float */
    if (cases[k].ok && rc == 0)
      CHECK(fabs((double)v - cases[k].v) <= TOL(1e-14, 1e-6) * fabs(cases[k].v) + 1e-30, "'%s' -> %.17g", cases[k].s, (double)v);
  }
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"good", test_good},
    {"errors", test_errors},
    {"small_quaternion_error_renormalised", test_small_quaternion_error_renormalised},
    {"keeps_good_data", test_keeps_good_data},
    {"add_after_finish", test_add_after_finish},
    {"abi_and_limits", test_abi_and_limits},
    {"pose_matrix", test_pose_matrix},
    {"parse_real", test_parse_real},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "session-float" : "session-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
