/* The start for any motions: the closed-form start from any group of pure
 * translations, the start from rotated stations, the start from a guess; on
 * simulated cells and the real data sets. */
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "common.h"
#include "sim.h"

#if ACAL_REAL_IS_FLOAT
#define TOL(d, f) (f)
#else
#define TOL(d, f) (d)
#endif
#define R2D (180.0 / 3.14159265358979323846)

static acal_problem P, Q;
static acal_workspace WS;
static acal_result A, B;

static int load_real(const char *rel, acal_problem *p) {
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

/* Q = P with station j renumbered perm[j] (perm[j] < 0: dropped). */
static void permute(const acal_problem *p, acal_problem *q, const int *perm) {
  acal_problem_init(q, ACAL_ABI);
  acal_problem_set_image(q, p->width, p->height);
  for (int j = 0; j < p->num_stations; j++)
    if (p->stations[j].has_pose && perm[j] >= 0) {
      acal_real R[9], t[3];
      acal_problem_pose(p, j, R, t);
      acal_problem_add_pose_matrix(q, perm[j], R, t);
    }
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    if (perm[o->station] >= 0) acal_problem_add_obs(q, perm[o->station], o->point, o->u, o->v);
  }
  acal_status st = acal_problem_finish(q);
  CHECK(st == ACAL_OK, "permuted problem: %s", acal_strerror(st));
}

static double rot_err(const acal_real A_[9], const acal_real B_[9]) {
  acal_real D[9];
  acal_mat3_tmul(A_, B_, D);
  return acal_rot_angle(D);
}

/* Largest relative difference between a (points in <c0> of p) and b (points
 * in the camera frame of p's station s): camera, hand-eye, points. */
static double compare_in_frame(const acal_problem *p, const acal_result *a, const acal_result *b, int s) {
  double e = 0, x;
  const acal_real *ca = &a->camera.u0, *cb = &b->camera.u0;
  for (int k = 0; k < 4; k++) { x = fabs((double)ca[k] - (double)cb[k]) / fabs((double)ca[k]); if (x > e) e = x; }
  x = rot_err(a->R_cg, b->R_cg); if (x > e) e = x;
  double tn = acal_vec3_norm(a->t_cg);
  for (int k = 0; k < 3; k++) { x = fabs((double)a->t_cg[k] - (double)b->t_cg[k]) / tn; if (x > e) e = x; }
  acal_station_frame f;
  acal_station_frame_make(a->R_cg, a->t_cg, p->stations[s].R_g0j, p->stations[s].t_g0j, &f);
  for (int i = 0; i < a->num_points; i++) {
    acal_real Y[3];
    acal_mat3_vec(f.W, a->X[i], Y);
    for (int k = 0; k < 3; k++) Y[k] += f.b[k];
    double n = acal_vec3_norm(Y);
    for (int k = 0; k < 3; k++) { x = fabs((double)Y[k] - (double)b->X[i][k]) / n; if (x > e) e = x; }
  }
  return e;
}

static void tight(acal_options *o) {
  acal_options_default(o);
  o->step_sigma_tolerance = (acal_real)TOL(1e-5, 1e-3);
  o->max_iterations = 100;
}

/* rwhe-kuka1 with station 11 (a compound motion) as station 0: the start
 * takes the 13 pure translations of each other as its reference group, and
 * the result, mapped into the original frame, is the original's. */
static void test_any_reference_group(void) {
  if (load_real("rwhe-kuka1/session.acal", &P)) return;
  acal_options o;
  tight(&o);
  acal_status st = acal_calibrate(&P, &o, &WS, &A);
  CHECK(st == ACAL_OK, "original: %s", acal_strerror(st));
  int perm[ACAL_MAX_STATIONS];
  for (int j = 0; j < P.num_stations; j++) perm[j] = j;
  perm[0] = 11; perm[11] = 0;
  permute(&P, &Q, perm);
  st = acal_calibrate(&Q, &o, &WS, &B);
  CHECK(st == ACAL_OK, "station 11 first: %s", acal_strerror(st));
  if (st) return;
  CHECK(B.summary.start_used == ACAL_START_CLOSED_FORM, "start used %d", B.summary.start_used);
  int r = B.summary.reference_station, old = r == 0 ? 11 : r == 11 ? 0 : r;
  CHECK(old <= 10 || old == 24 || old == 25, "reference station %d (old %d) is not in the translation group", r, old);
  CHECK(B.summary.translations == 12, "%d translations in the reference group", B.summary.translations);
  double e = compare_in_frame(&P, &A, &B, 11);
  CHECK(e <= TOL(1e-6, 1e-3), "station 11 first against the original: %.3g relative", e);
  printf("    kuka, station 11 first: reference %d, %d translations, %d iterations; %.2e relative to the original\n",
         B.summary.reference_station, B.summary.translations, B.summary.iterations, e);
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"any_reference_group", test_any_reference_group},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "start-float" : "start-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
