/* SPDX-License-Identifier: Apache-2.0 */
/* Prediction errors of a calibration on stations it did not use: the
 * cross-validation of acal-calibrate and acal-opencv, acal-validate's check
 * of a new recording. */
#include "common.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

void tool_point_camera(int32_t mount, const acal_real R_cg[9], const acal_real t_cg[3], const acal_real Xu[3],
                       const acal_real R_bg[9], const acal_real t_bg[3], acal_real Xc[3]) {
  acal_real a[3], b[3];
  if (mount == ACAL_MOUNT_EYE_TO_HAND) { /* X_b = R_bg X_g + t_bg, X_c = R_cb^T (X_b - t_cb) */
    acal_mat3_vec_add(R_bg, Xu, t_bg, a);
    acal_vec3_sub(a, t_cg, b);
  } else { /* X_g = R_bg^T (X_b - t_bg), X_c = R_cg^T (X_g - t_cg) */
    acal_vec3_sub(Xu, t_bg, a);
    acal_mat3_tvec(R_bg, a, b);
    acal_vec3_sub(b, t_cg, b);
  }
  acal_mat3_tvec(R_cg, b, Xc);
}

int tool_predict_pixel(const acal_camera *cam, int32_t mount, const acal_real R_cg[9], const acal_real t_cg[3],
                       const acal_real Xu[3], const acal_real R_bg[9], const acal_real t_bg[3], acal_real *u, acal_real *v,
                       acal_real *depth) {
  acal_real Xc[3];
  tool_point_camera(mount, R_cg, t_cg, Xu, R_bg, t_bg, Xc);
  *depth = Xc[2];
  /* the camera frame itself is the station frame: W = I, b = 0 */
  static const acal_station_frame here = {{1, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0}, {0}};
  return acal_project_pixel(cam, &here, Xc, u, v);
}

acal_status tool_problem_stations(const acal_problem *p, const uint8_t *keep, acal_problem *q, int *station_of) {
  static int newid[ACAL_MAX_STATIONS];
  /* a copy keeps what the session said besides stations and observations */
  *q = *p;
  q->num_stations = q->num_obs = q->num_points = 0;
  q->finished = 0;
  memset(q->stations, 0, sizeof q->stations);
  memset(q->seen, 0, sizeof q->seen);
  int n = 0;
  acal_status st = ACAL_OK;
  for (int j = 0; j < p->num_stations && !st; j++) {
    newid[j] = -1;
    acal_real R[9], t[3];
    if (!keep[j] || !p->stations[j].has_pose || acal_problem_pose(p, j, R, t)) continue;
    station_of[n] = j;
    newid[j] = n;
    st = acal_problem_add_pose_matrix(q, n++, R, t);
  }
  for (int k = 0; k < p->num_obs && !st; k++) {
    const acal_obs *o = &p->obs[k];
    if (newid[o->station] >= 0) st = acal_problem_add_obs(q, newid[o->station], o->point, o->u, o->v);
  }
  return st ? st : acal_problem_finish(q);
}

int tool_xval_check_folds(const char *prog, const char *path, const acal_problem *p, int folds) {
  int used = 0;
  for (int j = 0; j < p->num_stations; j++) used += p->stations[j].has_pose;
  if (folds <= used) return 0;
  fprintf(stderr, "%s: --cross-validate %d: more folds than the %d stations of %s\n", prog, folds, used, path);
  return -1;
}

void tool_xval_init(tool_xval *x, int folds) {
  x->folds = folds;
  x->obs = x->num_stations = x->num_failed = x->unpredicted_obs = 0;
  x->rms_px = x->p95_px = x->rms_mm = x->p95_mm = NAN;
  memset(x->dropped, 0, sizeof x->dropped);
  memset(x->unpredicted, 0, sizeof x->unpredicted);
}

void tool_xval_add_station(tool_xval *x, const acal_problem *p, int j, int fold, const acal_camera *cam,
                           const acal_real R_cg[9], const acal_real t_cg[3], const acal_real (*Xu)[3],
                           const uint8_t *known) {
  acal_real R[9], t[3];
  if (x->num_stations >= ACAL_MAX_STATIONS || acal_problem_pose(p, j, R, t)) return;
  tool_xval_station *s = &x->station[x->num_stations];
  s->station = j; s->fold = fold; s->obs = 0; s->first = x->obs;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    if (o->station != j) continue;
    acal_real u, v, z;
    if (!known[o->point] || !isfinite((double)Xu[o->point][0]) ||
        tool_predict_pixel(cam, p->mount, R_cg, t_cg, Xu[o->point], R, t, &u, &v, &z)) {
      x->unpredicted_obs++;
      x->unpredicted[o->point] = 1;
      continue;
    }
    /* the error at the point's depth, each axis by its focal length */
    double du = (double)(u - o->u), dv = (double)(v - o->v);
    x->err_px[x->obs] = sqrt(du * du + dv * dv);
    x->err_mm[x->obs] = (double)z * sqrt(pow(du / (double)cam->fx, 2) + pow(dv / (double)cam->fy, 2));
    x->obs++;
    s->obs++;
  }
  if (s->obs) x->num_stations++;
}

void tool_xval_fail(tool_xval *x, int fold, const char *reason) {
  if (x->num_failed >= ACAL_MAX_STATIONS) return;
  x->failed_fold[x->num_failed] = fold;
  snprintf(x->failed_reason[x->num_failed++], TOOL_XVAL_REASON, "%s", reason);
}

static int cmp_double(const void *a, const void *b) {
  double d = *(const double *)a - *(const double *)b;
  return (d > 0) - (d < 0);
}

/* rms and the 95th percentile (nearest rank) of e[0, n); e is sorted. */
static void stats(double *e, int n, double *rms, double *p95) {
  double s = 0;
  for (int k = 0; k < n; k++) s += e[k] * e[k];
  qsort(e, (size_t)n, sizeof *e, cmp_double);
  *rms = n ? sqrt(s / n) : NAN;
  *p95 = n ? e[(int)ceil(0.95 * n) - 1] : NAN;
}

void tool_xval_finish(tool_xval *x) {
  static double w[ACAL_MAX_OBS];
  for (int k = 0; k < x->num_stations; k++) { /* on copies: the overall figures need the errors too */
    tool_xval_station *s = &x->station[k];
    memcpy(w, x->err_px + s->first, (size_t)s->obs * sizeof *w);
    stats(w, s->obs, &s->rms_px, &s->p95_px);
    memcpy(w, x->err_mm + s->first, (size_t)s->obs * sizeof *w);
    stats(w, s->obs, &s->rms_mm, &s->p95_mm);
  }
  memcpy(w, x->err_px, (size_t)x->obs * sizeof *w);
  stats(w, x->obs, &x->rms_px, &x->p95_px);
  memcpy(w, x->err_mm, (size_t)x->obs * sizeof *w);
  stats(w, x->obs, &x->rms_mm, &x->p95_mm);
}

void tool_xval_print(FILE *f, const tool_xval *x) {
  if (x->folds)
    fprintf(f, "cross-validation, %d folds (station j in fold j mod %d): each fold's stations predicted from their robot "
            "poses by a calibration on the other folds\n", x->folds, x->folds);
  fprintf(f, "  station  fold    obs   rms px   p95 px   rms mm   p95 mm\n");
  for (int k = 0; k < x->num_stations; k++) {
    const tool_xval_station *s = &x->station[k];
    char fold[16] = "-"; /* a new recording has none */
    if (s->fold >= 0) snprintf(fold, sizeof fold, "%d", s->fold);
    fprintf(f, "  %7d  %4s  %5d  %7.3f  %7.3f  %7.3f  %7.3f\n", s->station, fold, s->obs, s->rms_px, s->p95_px,
            s->rms_mm, s->p95_mm);
  }
  fprintf(f, "  all            %5d  %7.3f  %7.3f  %7.3f  %7.3f  (2-D error; mm at the point's depth)\n", x->obs, x->rms_px,
          x->p95_px, x->rms_mm, x->p95_mm);
  for (int k = 0; k < x->num_failed; k++)
    fprintf(f, "  fold %d failed: %s\n", x->failed_fold[k], x->failed_reason[k]);
  for (int k = 0; k < x->folds; k++)
    if (x->dropped[k]) fprintf(f, "  fold %d: %d points dropped from its training (seen too rarely there)\n", k, x->dropped[k]);
  if (!x->unpredicted_obs) return;
  fprintf(f, "  not predicted: %d observations of points", x->unpredicted_obs);
  int n = 0;
  for (int i = 0; i < ACAL_MAX_POINTS; i++)
    if (x->unpredicted[i] && n++ < 20) fprintf(f, " %d", i);
  fprintf(f, "%s (%s)\n", n > 20 ? " ..." : "", x->folds ? "not in their fold's training" : "not in the result");
}

static void jnum(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.6g", v);
  else fprintf(f, "null");
}

void tool_xval_json(FILE *f, const tool_xval *x) {
  fprintf(f, "{\"folds\": %d, \"obs\": %d, \"rms_px\": ", x->folds, x->obs);
  jnum(f, x->rms_px);
  fprintf(f, ", \"p95_px\": "); jnum(f, x->p95_px);
  fprintf(f, ", \"rms_mm\": "); jnum(f, x->rms_mm);
  fprintf(f, ", \"p95_mm\": "); jnum(f, x->p95_mm);
  fprintf(f, ",\n    \"per_station\": [");
  for (int k = 0; k < x->num_stations; k++) {
    const tool_xval_station *s = &x->station[k];
    fprintf(f, "%s{\"station\": %d, \"fold\": %d, \"obs\": %d, \"rms_px\": ", k ? ",\n      " : "", s->station, s->fold, s->obs);
    jnum(f, s->rms_px);
    fprintf(f, ", \"p95_px\": "); jnum(f, s->p95_px);
    fprintf(f, ", \"rms_mm\": "); jnum(f, s->rms_mm);
    fprintf(f, "}");
  }
  fprintf(f, "],\n    \"failed_folds\": [");
  for (int k = 0; k < x->num_failed; k++) {
    fprintf(f, "%s{\"fold\": %d, \"error\": \"", k ? ", " : "", x->failed_fold[k]);
    for (const char *c = x->failed_reason[k]; *c; c++) /* the library's words: no control characters */
      fprintf(f, *c == '"' || *c == '\\' ? "\\%c" : "%c", (unsigned char)*c < 0x20 ? ' ' : *c);
    fprintf(f, "\"}");
  }
  fprintf(f, "],\n    \"dropped_points\": [");
  for (int k = 0; k < x->folds; k++) fprintf(f, "%s%d", k ? ", " : "", x->dropped[k]);
  fprintf(f, "], \"unpredicted_obs\": %d, \"unpredicted_points\": [", x->unpredicted_obs);
  for (int i = 0, n = 0; i < ACAL_MAX_POINTS; i++)
    if (x->unpredicted[i]) fprintf(f, "%s%d", n++ ? ", " : "", i);
  fprintf(f, "]}");
}
