/* SPDX-License-Identifier: Apache-2.0 */
/* Host-side helpers shared by the tools. */
#include "common.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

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

int tool_transform_param(int a) { return a < 3 ? ACAL_P_T1 + a : ACAL_P_W1 + a - 3; }

static void jnum(FILE *f, double x) {
  if (isfinite(x)) fprintf(f, "%.10g", x);
  else fprintf(f, "null");
}

/* The hand-eye globals of one kind, values or sigmas, as their JSON array
 * ("t": [...]) in the reported unit (acal_params[].scale). */
static void jparams(FILE *f, const acal_result *r, int kind, int sigma) {
  for (int k = 0, n = 0; k < ACAL_NUM_GLOBAL; k++) {
    if (acal_params[k].kind != kind) continue;
    if (n++) fprintf(f, ", ");
    else fprintf(f, "\"%s\": [", acal_params[k].json);
    jnum(f, (double)(sigma ? acal_param_sigma(r, k) : acal_param_value(r, k)) * acal_params[k].scale);
  }
  fprintf(f, "]");
}

/* The "camera" object's (or the "sigma" object's) camera parameters, values or
 * sigmas: the paper's lens's; with OpenCV's lens, u0 v0 fx fy and a "lens"
 * object of OpenCV's coefficients, in OpenCV's order. */
static const int opencv_order[5] = {ACAL_P_K1, ACAL_P_K2, ACAL_P_P1, ACAL_P_P2, ACAL_P_K3};
static void jcamera(FILE *f, const acal_result *r, int sigma) {
  const int cv = r->camera.lens == ACAL_LENS_OPENCV;
  for (int s = 0, n = 0; s < ACAL_NUM_GLOBAL; s++) { /* values in slot order, sigmas in index order */
    int k = sigma ? s : acal_param_at_slot(s);
    if (k < 0 || acal_params[k].kind != ACAL_PARAM_CAMERA || !acal_param_of_lens(k, (acal_lens)r->camera.lens)) continue;
    if (cv && acal_param_is_lens(k)) continue;
    fprintf(f, "%s\"%s\": ", n++ ? ", " : "", acal_params[k].json);
    jnum(f, sigma ? r->sigma_camera[k] : acal_param_value(r, k));
  }
  if (!cv) return;
  fprintf(f, ", \"lens\": {%s%s%s", sigma ? "" : "\"model\": \"", sigma ? "" : acal_lens_name((acal_lens)r->camera.lens), sigma ? "" : "\", ");
  for (int i = 0; i < 5; i++) {
    fprintf(f, "%s\"%s\": ", i ? ", " : "", acal_params[opencv_order[i]].json);
    jnum(f, sigma ? r->sigma_camera[opencv_order[i]] : acal_param_value(r, opencv_order[i]));
  }
  fprintf(f, "}");
}

void tool_write_result_json(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                            const acal_identification *id, int with_sigma) {
  tool_write_result_json_procedure(f, r, p, ws, id, with_sigma, NULL);
}

void tool_write_result_json_procedure(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                                      const acal_identification *id, int with_sigma, const tool_procedure *proc) {
  fprintf(f, "{\n  \"model\": \"%s\",\n", acal_model_name(r->model));
  /* the paper's residual only: the default (measured pixels) writes no key */
  if (r->camera.lens != ACAL_LENS_OPENCV && r->camera.residual == ACAL_RESIDUAL_COMPENSATED) fprintf(f, "  \"residual\": \"compensated\",\n");
  fprintf(f, "  \"camera\": {");
  jcamera(f, r, 0);
  const int to_hand = p && p->mount == ACAL_MOUNT_EYE_TO_HAND;
  if (p) fprintf(f, "},\n  \"mount\": \"%s\"", acal_mount_name(p->mount));
  /* eye-to-hand: the solver's hand-eye transform is camera -> base (acal_mount) */
  fprintf(f, "%s\n  \"%s\": {\"R\": [", p ? "," : "},", to_hand ? "camera_base" : "hand_eye");
  for (int a = 0; a < 3; a++) {
    fprintf(f, "%s[", a ? ", " : "");
    for (int b = 0; b < 3; b++) { if (b) fprintf(f, ", "); jnum(f, r->R_cg[3 * a + b]); }
    fprintf(f, "]");
  }
  fprintf(f, "], ");
  jparams(f, r, ACAL_PARAM_TRANSLATION, 0);
  fprintf(f, ", ");
  jparams(f, r, ACAL_PARAM_ROTATION, 0);
  /* points in <c0>; eye-to-hand reports them in the flange frame they are
   * fixed in and keeps <c0> as points_camera, eye-in-hand adds points_base */
  const int user = p && p->finished;
  int dropped = 0; /* points a tool left out (--min-views): null */
  for (int i = 0; i < r->num_points; i++) dropped += !isfinite((double)r->X[i][0]);
  fprintf(f, "},\n  \"%s\": [", to_hand && user ? "points_camera" : "points");
  for (int i = 0; i < r->num_points; i++)
    if (isfinite((double)r->X[i][0])) fprintf(f, "%s[%.6f, %.6f, %.6f]", i ? ", " : "", (double)r->X[i][0], (double)r->X[i][1], (double)r->X[i][2]);
    else fprintf(f, "%snull", i ? ", " : ""); /* a point dropped by the tool (--min-views) */
  fprintf(f, "]");
  if (user) {
    fprintf(f, ",\n  \"%s\": [", to_hand ? "points" : "points_base");
    for (int i = 0; i < r->num_points; i++) {
      acal_real X[3];
      acal_point_user_frame(p, NULL, r, i, X, NULL);
      if (isfinite((double)X[0])) fprintf(f, "%s[%.6f, %.6f, %.6f]", i ? ", " : "", (double)X[0], (double)X[1], (double)X[2]);
      else fprintf(f, "%snull", i ? ", " : "");
    }
    fprintf(f, "]");
    if (to_hand) fprintf(f, ",\n  \"points_frame\": \"gripper\"");
  }
  if (with_sigma && r->has_covariance) {
    fprintf(f, ",\n  \"sigma\": {");
    jcamera(f, r, 1);
    fprintf(f, ", ");
    jparams(f, r, ACAL_PARAM_ROTATION, 1);
    fprintf(f, ", ");
    jparams(f, r, ACAL_PARAM_TRANSLATION, 1);
    fprintf(f, ", \"%s\": [", to_hand && user ? "points_camera" : "points");
    for (int i = 0; i < r->num_points; i++)
      if (isfinite((double)r->sigma_X[i][0])) fprintf(f, "%s[%.6g, %.6g, %.6g]", i ? ", " : "", (double)r->sigma_X[i][0], (double)r->sigma_X[i][1], (double)r->sigma_X[i][2]);
      else fprintf(f, "%snull", i ? ", " : "");
    fprintf(f, "]");
    /* the user-frame points' sigmas include the hand-eye's share (eq. 28); ws
     * is indexed by the solver's points, so not when a tool dropped some */
    if (user && ws && !dropped) {
      fprintf(f, ", \"%s\": [", to_hand ? "points" : "points_base");
      for (int i = 0; i < r->num_points; i++) {
        acal_real X[3], C[9];
        if (acal_point_user_frame(p, ws, r, i, X, C) != ACAL_OK) C[0] = C[4] = C[8] = NAN;
        fprintf(f, "%s[%.6g, %.6g, %.6g]", i ? ", " : "", sqrt(fmax((double)C[0], 0)), sqrt(fmax((double)C[4], 0)),
                sqrt(fmax((double)C[8], 0)));
      }
      fprintf(f, "]");
    }
    fprintf(f, "},\n  \"transform_covariance\": [");
    /* 6x6 of the transform (hand_eye or camera_base): t (mm), then the small
     * rotation w (rad) with R = R0 exp([w]x), i.e. about the camera's axes */
    for (int a = 0; a < 6; a++) {
      fprintf(f, "%s[", a ? ", " : "");
      for (int b = 0; b < 6; b++) {
        if (b) fprintf(f, ", ");
        jnum(f, r->cov_global[tool_transform_param(a) * ACAL_NUM_GLOBAL + tool_transform_param(b)]);
      }
      fprintf(f, "]");
    }
    fprintf(f, "]");
    fprintf(f, ",\n  \"sigma0_px\": "); jnum(f, r->summary.sigma0_px);
    if (r->summary.robot_sigma_px > 0) { /* the sigmas are acal_covariance_robot_noise()'s */
      fprintf(f, ",\n  \"robot_noise\": {\"sigma_px\": "); jnum(f, r->summary.robot_sigma_px);
      fprintf(f, ", \"sigma_t_mm\": "); jnum(f, r->summary.robot_sigma_mm);
      fprintf(f, ", \"sigma_r_deg\": "); jnum(f, r->summary.robot_sigma_deg);
      fprintf(f, "}");
    }
    fprintf(f, ",\n  \"rms_px\": "); jnum(f, r->summary.rms_px);
    fprintf(f, ",\n  \"rms_px_2d\": "); jnum(f, tool_rms_2d(r));
    fprintf(f, ",\n  \"iterations\": %d", r->summary.iterations);
    fprintf(f, ",\n  \"stop\": \"%s\"", acal_stop_name(r->summary.stop));
    fprintf(f, ",\n  \"condition\": "); jnum(f, r->summary.condition);
    fprintf(f, ",\n  \"warnings\": [");
    int first = 1;
    for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
      if (r->summary.weak & (1u << k)) {
        fprintf(f, "%s{\"parameter\": \"%s\", \"sigma_effect_px\": ", first ? "" : ", ", acal_param_name(k));
        jnum(f, r->summary.sigma_effect_px[k]);
        fprintf(f, ", \"inflation\": ");
        jnum(f, r->summary.inflation[k]);
        char advice[256];
        int noise = tool_motion_advice(p, r, k, advice, sizeof advice);
        fprintf(f, ", \"add\": \"%s\"%s}", advice, noise ? ", \"noise_limited\": true" : "");
        first = 0;
      }
    fprintf(f, "]");
    if (ws && p) {
      fprintf(f, ",\n  \"rejected\": [");
      first = 1;
      for (int k = 0; k < p->num_obs; k++)
        if (acal_obs_rejected(ws, k)) {
          fprintf(f, "%s[%d, %d]", first ? "" : ", ", p->obs[k].station, p->obs[k].point);
          first = 0;
        }
      fprintf(f, "]");
    }
  }
  if (id && id->num_models > 3) { /* OpenCV's nested models, each against the largest */
    fprintf(f, ",\n  \"identification\": {\"alpha\": "); jnum(f, id->alpha);
    fprintf(f, ", \"test\": \"%s\", \"dof\": %d, \"chosen\": \"%s\", \"models\": [", tool_test_name(id->station_robust, 0),
            id->dof, acal_model_name(id->chosen));
    for (int m = 0; m < id->num_models; m++) {
      fprintf(f, "%s{\"model\": \"%s\", \"sum_of_squares\": ", m ? ", " : "", acal_model_name(id->models[m]));
      jnum(f, id->cost[m]);
      if (m < id->num_models - 1) { fprintf(f, ", \"F\": "); jnum(f, id->F[m]); fprintf(f, ", \"F_crit\": "); jnum(f, id->F_crit[m]); }
      fprintf(f, "}");
    }
    fprintf(f, "]}");
  } else if (id) {
    fprintf(f, ",\n  \"identification\": {\"F1\": "); jnum(f, id->F1);
    fprintf(f, ", \"F2\": "); jnum(f, id->F2);
    fprintf(f, ", \"F1_crit\": "); jnum(f, id->F1_crit);
    fprintf(f, ", \"F2_crit\": "); jnum(f, id->F2_crit);
    fprintf(f, ", \"alpha\": "); jnum(f, id->alpha);
    fprintf(f, ", \"test\": \"%s\"", tool_test_name(id->station_robust, 0));
    fprintf(f, ", \"dof\": %d, \"chosen\": \"%s\", \"sum_of_squares\": {\"none\": ", id->dof, acal_model_name(id->chosen));
    jnum(f, id->cost[0]);
    fprintf(f, ", \"radial\": "); jnum(f, id->cost[1]);
    fprintf(f, ", \"radial+tangential\": "); jnum(f, id->cost[2]);
    fprintf(f, "}}");
  }
  if (p) {
    int used = 0;
    for (int j = 0; j < p->num_stations; j++) used += p->stations[j].has_pose;
    fprintf(f, ",\n  \"stations\": %d,\n  \"observations\": %d,\n  \"image\": [%d, %d]", used, (int)p->num_obs,
            (int)p->width, (int)p->height);
  }
  if (proc) {
    fprintf(f, ",\n  \"procedure\": {\"planner\": \"%s\", \"initial_stations\": %d, \"planned_stations\": %d, \"robot_seconds\": ",
            proc->planner, proc->initial_stations, proc->planned_stations);
    jnum(f, proc->robot_seconds);
    fprintf(f, "}");
  }
  fprintf(f, "\n}\n");
}

int tool_parse_param_list(const char *prog, const char *opt, const char *s, acal_real out[ACAL_NUM_GLOBAL]) {
  char buf[512];
  if (strlen(s) >= sizeof buf) { fprintf(stderr, "%s: %s: value too long\n", prog, opt); return -1; }
  strcpy(buf, s);
  for (char *save = NULL, *item = strtok_r(buf, ",", &save); item; item = strtok_r(NULL, ",", &save)) {
    char *eq = strchr(item, '=');
    if (!eq) { fprintf(stderr, "%s: %s: '%s' is not NAME=VALUE\n", prog, opt, item); return -1; }
    *eq = 0;
    int k = 0;
    while (k < ACAL_NUM_GLOBAL && strcmp(acal_params[k].name, item)) k++;
    if (k == ACAL_NUM_GLOBAL) { fprintf(stderr, "%s: %s: unknown parameter '%s' (fx, u0, k1, rot_x, t_z, ...)\n", prog, opt, item); return -1; }
    char *end;
    double v = strtod(eq + 1, &end);
    if (end == eq + 1 || *end || !(v >= 0) || !isfinite(v)) { fprintf(stderr, "%s: %s: '%s' is not a number >= 0\n", prog, opt, eq + 1); return -1; }
    out[k] = (acal_real)(v / acal_params[k].scale);
  }
  return 0;
}

#define TOOL_PI 3.14159265358979323846

/* Eigenvalues of a symmetric 3x3 matrix, ascending (the trigonometric closed form). */
static void sym3_eigenvalues(const double A[9], double w[3]) {
  double p1 = A[1] * A[1] + A[2] * A[2] + A[5] * A[5], q = (A[0] + A[4] + A[8]) / 3;
  double p2 = pow(A[0] - q, 2) + pow(A[4] - q, 2) + pow(A[8] - q, 2) + 2 * p1, pp = sqrt(p2 / 6);
  if (pp == 0) { w[0] = w[1] = w[2] = q; return; }
  double B[9];
  for (int k = 0; k < 9; k++) B[k] = (A[k] - (k % 4 == 0 ? q : 0)) / pp;
  double r = (B[0] * (B[4] * B[8] - B[5] * B[7]) - B[1] * (B[3] * B[8] - B[5] * B[6]) + B[2] * (B[3] * B[7] - B[4] * B[6])) / 2;
  double phi = r <= -1 ? TOOL_PI / 3 : r >= 1 ? 0 : acos(r) / 3;
  w[2] = q + 2 * pp * cos(phi);
  w[0] = q + 2 * pp * cos(phi + 2 * TOOL_PI / 3);
  w[1] = 3 * q - w[0] - w[2];
}

/* What the recording has of each kind of motion, for advice that names what
 * it lacks: the pure translations of the largest group (their count and the
 * standard deviations of the flange offsets along their principal axes), the
 * largest rotation from that group's station and the spread of the rotation
 * axes, the share of an 8 x 8 grid of image cells with observations and of
 * the outer ring of cells, and the points' depths. */
typedef struct recording_figures {
  int translations;
  double span_mm[3];          /* ascending */
  double max_rotation_deg, axis_spread_deg;
  double coverage, edge_coverage;
  double depth_min, depth_max; /* mm; 0 if unknown */
} recording_figures;

static void recording_figures_of(const acal_problem *p, const acal_result *r, recording_figures *g) {
  memset(g, 0, sizeof *g);
  const double thr = 0.05 * TOOL_PI / 180; /* acal_options.translation_max_deg's default */
  int ref = 0, best = -1, ns = p->num_stations;
  for (int a = 0; a < ns; a++) {
    if (!p->stations[a].has_pose) continue;
    int n = 0;
    for (int b = 0; b < ns; b++) {
      if (b == a || !p->stations[b].has_pose) continue;
      acal_real D[9];
      acal_mat3_tmul(p->stations[a].R_g0j, p->stations[b].R_g0j, D);
      if ((double)acal_rot_angle(D) <= thr) n++;
    }
    if (n > best) { best = n; ref = a; }
  }
  double mean[3] = {0, 0, 0}, C[9] = {0};
  int n = 0;
  double axes[ACAL_MAX_STATIONS][3];
  int na = 0;
  for (int b = 0; b < ns; b++) {
    if (!p->stations[b].has_pose) continue;
    acal_real D[9], w[3];
    acal_mat3_tmul(p->stations[ref].R_g0j, p->stations[b].R_g0j, D);
    double ang = (double)acal_rot_angle(D);
    if (ang <= thr) {
      n++;
      for (int k = 0; k < 3; k++) mean[k] += (double)p->stations[b].t_g0j[k];
      continue;
    }
    if (ang * 180 / TOOL_PI > g->max_rotation_deg) g->max_rotation_deg = ang * 180 / TOOL_PI;
    if (ang < 5 * TOOL_PI / 180) continue; /* too small for a meaningful axis */
    acal_rot_to_axis_angle(D, w);
    double nw = (double)acal_vec3_norm(w);
    for (int k = 0; k < 3; k++) axes[na][k] = (double)w[k] / nw;
    na++;
  }
  g->translations = n - 1;
  for (int k = 0; k < 3; k++) mean[k] /= n > 0 ? n : 1;
  for (int b = 0; b < ns; b++) {
    if (!p->stations[b].has_pose) continue;
    acal_real D[9];
    acal_mat3_tmul(p->stations[ref].R_g0j, p->stations[b].R_g0j, D);
    if ((double)acal_rot_angle(D) > thr) continue;
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = (double)p->stations[b].t_g0j[k] - mean[k];
    for (int a = 0; a < 3; a++) for (int c = 0; c < 3; c++) C[3 * a + c] += d[a] * d[c] / n;
  }
  double ev[3];
  sym3_eigenvalues(C, ev);
  for (int k = 0; k < 3; k++) g->span_mm[k] = ev[k] > 0 ? sqrt(ev[k]) : 0;
  for (int a = 0; a < na; a++) /* axes as lines: the largest angle between two */
    for (int b = a + 1; b < na; b++) {
      double c = fabs(axes[a][0] * axes[b][0] + axes[a][1] * axes[b][1] + axes[a][2] * axes[b][2]);
      double ang = acos(c > 1 ? 1 : c) * 180 / TOOL_PI;
      if (ang > g->axis_spread_deg) g->axis_spread_deg = ang;
    }
  unsigned char cell[64] = {0};
  int last = -1;
  acal_station_frame f;
  g->depth_min = HUGE_VAL;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    int cu = (int)(8 * (double)o->u / p->width), cv = (int)(8 * (double)o->v / p->height);
    if (cu >= 0 && cu < 8 && cv >= 0 && cv < 8) cell[8 * cv + cu] = 1;
    if (!r || o->point >= r->num_points) continue;
    const acal_station *st = &p->stations[o->station];
    acal_station_frame_update(r->R_cg, r->t_cg, st->R_g0j, st->t_g0j, o->station, &last, &f);
    acal_real Xc[3];
    acal_mat3_vec(f.W, r->X[o->point], Xc);
    double z = (double)(Xc[2] + f.b[2]);
    if (isfinite(z) && z > 0) { if (z < g->depth_min) g->depth_min = z; if (z > g->depth_max) g->depth_max = z; }
  }
  if (!(g->depth_max > 0)) g->depth_min = g->depth_max = 0;
  int all = 0, edge = 0;
  for (int c = 0; c < 64; c++) {
    all += cell[c];
    if (c / 8 == 0 || c / 8 == 7 || c % 8 == 0 || c % 8 == 7) edge += cell[c];
  }
  g->coverage = all / 64.0;
  g->edge_coverage = edge / 28.0;
}

/* The motion that would constrain global k, from what the recording lacks;
 * 1 if it lacks one, 0 if it has every kind (then more stations help). */
static int motion_advice(const recording_figures *g, int k, char *buf, size_t len) {
  const acal_param_info *pi = &acal_params[k];
  if (k == ACAL_P_U0 || k == ACAL_P_V0) {
    if (g->coverage < 0.6)
      return snprintf(buf, len, "translations that move the points over the whole image, edges included (they cover %.0f%% of it)",
                      100 * g->coverage), 1;
    snprintf(buf, len, "more stations, at other depths and rotations (the points already cover %.0f%% of the image)", 100 * g->coverage);
  } else if (k == ACAL_P_FX || k == ACAL_P_FY) {
    if (!(g->depth_max > 0)) return snprintf(buf, len, "%s", pi->hint), 1;
    if (g->depth_max < 1.25 * g->depth_min)
      return snprintf(buf, len, "translations along the optical axis (several object depths; the depths here span %.0f-%.0f mm)",
                      g->depth_min, g->depth_max), 1;
    snprintf(buf, len, "more stations at the extremes of depth (%.0f-%.0f mm here) and rotations about the optical axis",
             g->depth_min, g->depth_max);
  } else if (pi->kind == ACAL_PARAM_CAMERA) { /* the lens */
    if (g->edge_coverage < 0.75)
      return snprintf(buf, len, "stations that bring the points near the image edges and corners (they reach %.0f%% of the border cells)",
                      100 * g->edge_coverage), 1;
    snprintf(buf, len, "more stations with points at the image border (it is %.0f%% covered)", 100 * g->edge_coverage);
  } else if (pi->kind == ACAL_PARAM_ROTATION) {
    if (g->translations < 3)
      return snprintf(buf, len, "at least 3 pure translations in three non-coplanar directions (the recording has %d)", g->translations), 1;
    if (g->span_mm[0] < 0.1 * g->span_mm[2])
      return snprintf(buf, len, "pure translations out of the plane of the %d present (their spread: %.1f x %.1f x %.1f mm)",
                      g->translations, g->span_mm[2], g->span_mm[1], g->span_mm[0]), 1;
    if (g->span_mm[2] < 20)
      return snprintf(buf, len, "larger pure translations (the %d present spread %.1f x %.1f x %.1f mm)", g->translations,
                      g->span_mm[2], g->span_mm[1], g->span_mm[0]), 1;
    snprintf(buf, len, "larger pure translations, or more of them (the %d present spread %.1f x %.1f x %.1f mm)", g->translations,
             g->span_mm[2], g->span_mm[1], g->span_mm[0]);
  } else {
    if (g->max_rotation_deg < 20)
      return snprintf(buf, len, "larger rotations, 20-60 deg, about at least two different axes (the largest here is %.1f deg)",
                      g->max_rotation_deg), 1;
    if (g->axis_spread_deg < 30)
      return snprintf(buf, len, "rotations about a second axis, at right angles to the first (the axes here lie within %.0f deg)",
                      g->axis_spread_deg), 1;
    snprintf(buf, len, "more rotated stations (rotations here reach %.0f deg, about axes up to %.0f deg apart)", g->max_rotation_deg,
             g->axis_spread_deg);
  }
  return 0;
}

/* Variance inflation at or below which a weak global that lacks no motion is
 * the noise's doing, not the motions' (correlation raises its sigma by at
 * most sqrt 10). */
#define TOOL_NOISE_LIMITED_INFLATION 10

int tool_motion_advice(const acal_problem *p, const acal_result *r, int k, char *buf, size_t len) {
  if (!p) { snprintf(buf, len, "%s", acal_param_motion_hint(k)); return 0; }
  recording_figures g;
  recording_figures_of(p, r, &g);
  int lacks = motion_advice(&g, k, buf, len);
  return !lacks && (double)r->summary.inflation[k] <= TOOL_NOISE_LIMITED_INFLATION;
}

void tool_print_weak(FILE *f, const acal_problem *p, const acal_result *r) {
  char advice[256];
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    if (!(r->summary.weak & (1u << k))) continue;
    if (tool_motion_advice(p, r, k, advice, sizeof advice))
      fprintf(f, "note: %s: 1 sigma moves the image corner by %.2f px; the motions determine it (variance inflation %.3g), "
              "the noise limits it: more stations of the same kind, or less noise\n", acal_param_name(k),
              (double)r->summary.sigma_effect_px[k], (double)r->summary.inflation[k]);
    else
      fprintf(f, "warning: %s is weakly determined by these motions: 1 sigma moves the image corner by %.2f px"
              " (variance inflation %.3g); add %s\n", acal_param_name(k), (double)r->summary.sigma_effect_px[k],
              (double)r->summary.inflation[k], advice);
  }
}

/* ---- a small JSON reader: enough for result files, and strict ---- */

/* A result file is a few hundred kB at ACAL_MAX_POINTS; anything this large is not one. */
#define JSON_MAX_BYTES (16L << 20)
#define JSON_MAX_DEPTH 64
#define JSON_MAX_VALUES (1L << 21) /* bounds the tree's memory: a few dozen bytes a value */

typedef struct jv { /* value */
  char type; /* n number, s string, a array, o object, b bool, z null */
  int line;
  acal_real num;
  char *str;
  struct jv **items; char **keys; int count, cap;
} jv;

typedef struct {
  const char *s, *begin, *end;
  long values;
  char err[320]; /* "line: path: reason" of the first error */
  const char *key[JSON_MAX_DEPTH + 2]; int index[JSON_MAX_DEPTH + 2], depth; /* where the parser is */
} jp;

static int jline(const jp *p, const char *at) {
  int n = 1;
  for (const char *c = p->begin; c < at; c++) n += *c == '\n';
  return n;
}

/* The path of a value, "camera.fx", "points[3]", into out. */
static void jpath(const jp *p, char *out, size_t n) {
  size_t k = 0;
  out[0] = 0;
  for (int d = 0; d < p->depth && k < n; d++)
    k += (size_t)(p->key[d] ? snprintf(out + k, n - k, "%s%s", d ? "." : "", p->key[d])
                            : snprintf(out + k, n - k, "[%d]", p->index[d]));
}

static void *jerr(jp *p, const char *reason) {
  if (p->err[0]) return NULL;
  char path[200];
  jpath(p, path, sizeof path);
  snprintf(p->err, sizeof p->err, "%d: %s%s%s", jline(p, p->s), path, path[0] ? ": " : "", reason);
  return NULL;
}

static int jch(const jp *p) { return p->s < p->end ? (unsigned char)*p->s : -1; }
static void jskip(jp *p) { while (p->s < p->end && strchr(" \t\r\n", *p->s) && *p->s) p->s++; }

static jv *jnew(jp *p, char t) {
  if (++p->values > JSON_MAX_VALUES) return jerr(p, "too many values for a result file");
  jv *v = calloc(1, sizeof *v);
  if (!v) return jerr(p, "out of memory");
  v->type = t;
  v->line = jline(p, p->s);
  return v;
}

static void jfree(jv *v) {
  if (!v) return;
  for (int k = 0; k < v->count; k++) { jfree(v->items[k]); if (v->keys) free(v->keys[k]); }
  free(v->items); free(v->keys); free(v->str); free(v);
}

/* A string as written (escapes checked, not decoded: the keys and words of a
 * result file have none), malloc'ed. */
static char *jstring(jp *p) {
  if (jch(p) != '"') return jerr(p, "expected a string");
  const char *b = ++p->s;
  for (; p->s < p->end && *p->s != '"'; p->s++) {
    if ((unsigned char)*p->s < 0x20) return jerr(p, "control character in a string");
    if (*p->s != '\\') continue;
    if (++p->s >= p->end || !strchr("\"\\/bfnrtu", *p->s) || !*p->s) return jerr(p, "bad escape in a string");
    if (*p->s == 'u')
      for (int k = 0; k < 4; k++)
        if (++p->s >= p->end || !isxdigit((unsigned char)*p->s)) return jerr(p, "bad \\u escape in a string");
  }
  if (p->s >= p->end) return jerr(p, "unterminated string");
  size_t n = (size_t)(p->s - b);
  char *out = malloc(n + 1);
  if (!out) return jerr(p, "out of memory");
  memcpy(out, b, n); out[n] = 0;
  p->s++;
  return out;
}

/* RFC 8259's number: -?(0|[1-9][0-9]*)(.[0-9]+)?([eE][+-]?[0-9]+)?, all of [s, e). */
static int jnumber_syntax(const char *s, const char *e) {
  if (s < e && *s == '-') s++;
  if (s >= e || !isdigit((unsigned char)*s)) return 0;
  if (*s == '0') s++;
  else while (s < e && isdigit((unsigned char)*s)) s++;
  if (s < e && *s == '.') {
    if (++s >= e || !isdigit((unsigned char)*s)) return 0;
    while (s < e && isdigit((unsigned char)*s)) s++;
  }
  if (s < e && (*s == 'e' || *s == 'E')) {
    if (++s < e && (*s == '+' || *s == '-')) s++;
    if (s >= e || !isdigit((unsigned char)*s)) return 0;
    while (s < e && isdigit((unsigned char)*s)) s++;
  }
  return s == e;
}

static int jpush(jv *v, jv *item, char *key) {
  if (v->count == v->cap) {
    int cap = v->cap ? 2 * v->cap : 4;
    jv **ni = realloc(v->items, (size_t)cap * sizeof *ni);
    if (!ni) return -1;
    v->items = ni;
    if (v->type == 'o') {
      char **nk = realloc(v->keys, (size_t)cap * sizeof *nk);
      if (!nk) return -1;
      v->keys = nk;
    }
    v->cap = cap;
  }
  if (v->type == 'o') v->keys[v->count] = key;
  v->items[v->count++] = item;
  return 0;
}

static jv *jvalue(jp *p) {
  jskip(p);
  if (p->depth > JSON_MAX_DEPTH) return jerr(p, "nesting too deep");
  int c = jch(p);
  if (c == '{' || c == '[') {
    jv *v = jnew(p, c == '{' ? 'o' : 'a');
    if (!v) return NULL;
    p->s++;
    jskip(p);
    const int close = c == '{' ? '}' : ']';
    if (jch(p) == close) { p->s++; return v; }
    for (;;) {
      char *key = NULL;
      jskip(p);
      if (c == '{') {
        if (!(key = jstring(p))) { jfree(v); return NULL; }
        p->key[p->depth] = key;
        for (int k = 0; k < v->count; k++)
          if (!strcmp(v->keys[k], key)) { p->depth++; jerr(p, "repeated key"); free(key); jfree(v); return NULL; }
        jskip(p);
        if (jch(p) != ':') { jerr(p, "expected ':'"); free(key); jfree(v); return NULL; }
        p->s++;
      } else {
        p->key[p->depth] = NULL;
        p->index[p->depth] = v->count;
      }
      p->depth++;
      jv *item = jvalue(p);
      p->depth--;
      if (!item || jpush(v, item, key)) { jerr(p, "out of memory"); free(key); jfree(item); jfree(v); return NULL; }
      jskip(p);
      if (jch(p) == ',') { p->s++; continue; }
      if (jch(p) == close) { p->s++; return v; }
      jerr(p, c == '{' ? "expected ',' or '}'" : "expected ',' or ']'");
      jfree(v);
      return NULL;
    }
  }
  if (c == '"') {
    char *s = jstring(p);
    jv *v = s ? jnew(p, 's') : NULL;
    if (!v) { free(s); return NULL; }
    v->str = s;
    return v;
  }
  /* a bare word: a number, true, false or null */
  const char *b = p->s;
  while (p->s < p->end && (isalnum((unsigned char)*p->s) || strchr("+-.", *p->s)) && *p->s) p->s++;
  size_t n = (size_t)(p->s - b);
  if (!n) {
    if (c < 0) return jerr(p, "unexpected end of file");
    char what[40];
    snprintf(what, sizeof what, isprint(c) ? "unexpected character '%c'" : "unexpected byte 0x%02x", c);
    return jerr(p, what);
  }
  jv *v;
  if ((n == 4 && !memcmp(b, "true", 4)) || (n == 5 && !memcmp(b, "false", 5))) {
    if ((v = jnew(p, 'b'))) v->num = *b == 't';
    return v;
  }
  if (n == 4 && !memcmp(b, "null", 4)) return jnew(p, 'z');
  acal_real x;
  /* acal_parse_real: decimal and finite in this build's acal_real */
  if (!jnumber_syntax(b, p->s) || acal_parse_real(b, n, &x)) {
    p->s = b;
    return jerr(p, isdigit((unsigned char)*b) || strchr("+-.nNiI", *b) ? "not a finite number" : "not a JSON value");
  }
  /* the value correctly rounded (acal_parse_real's float arithmetic may be an
   * ulp off, and a file must read back as written); the token is plain
   * decimal by now, so strtod reads exactly it */
  char tok[64];
  if ((v = jnew(p, 'n'))) {
    if (n < sizeof tok) { memcpy(tok, b, n); tok[n] = 0; v->num = strtod(tok, NULL); }
    else v->num = (double)x;
  }
  return v;
}

/* The document of text[0, len): an object, nothing after it.  NULL with the
 * reason ("line: path: reason") in p->err. */
static jv *jparse(jp *p, const char *text, size_t len) {
  memset(p, 0, sizeof *p);
  p->s = p->begin = text;
  p->end = text + len;
  jskip(p);
  if (jch(p) != '{') return jerr(p, "not a JSON object");
  jv *root = jvalue(p);
  if (!root) return NULL;
  jskip(p);
  if (p->s != p->end) { jfree(root); return jerr(p, "text after the top-level object"); }
  return root;
}

static const jv *jget(const jv *o, const char *key) {
  if (!o || o->type != 'o') return NULL;
  for (int k = 0; k < o->count; k++) if (!strcmp(o->keys[k], key)) return o->items[k];
  return NULL;
}

/* Reports "file:line: path: reason" (or "file: path: reason" without a value). */
typedef struct { const char *file; FILE *err; } jctx;
static int jbad(const jctx *c, const jv *at, const char *path, const char *reason, ...) {
  va_list ap;
  va_start(ap, reason);
  if (at) fprintf(c->err, "%s:%d: %s: ", c->file, at->line, path);
  else fprintf(c->err, "%s: %s: ", c->file, path);
  vfprintf(c->err, reason, ap);
  fputc('\n', c->err);
  va_end(ap);
  return -1;
}

static int jnumber(const jv *v, acal_real *out) {
  if (!v || v->type != 'n') return -1;
  *out = v->num;
  return 0;
}

/* A required finite number. */
static int jreal(const jctx *c, const jv *parent, const jv *v, const char *path, acal_real *out) {
  if (!v) return jbad(c, parent, path, "missing");
  if (jnumber(v, out)) return jbad(c, v, path, "not a finite number");
  return 0;
}

/* A sigma: a number >= 0 (1), null or absent (0, *out untouched), else -1 with a message. */
static int jsigma(const jctx *c, const jv *v, const char *path, acal_real *out) {
  if (!v || v->type == 'z') return 0;
  if (jnumber(v, out) || !(*out >= 0)) return jbad(c, v, path, "not a number >= 0 or null");
  return 1;
}

/* An array of n numbers into out (NULL items: null allowed, given NaN). */
static int jvec(const jctx *c, const jv *parent, const jv *a, const char *path, int n, acal_real *out, int null_ok) {
  if (!a) return jbad(c, parent, path, "missing");
  if (a->type == 'z' && null_ok) { for (int k = 0; k < n; k++) out[k] = (acal_real)NAN; return 0; }
  if (a->type != 'a' || a->count != n) return jbad(c, a, path, "not %d numbers%s", n, null_ok ? " or null" : "");
  for (int k = 0; k < n; k++)
    if (jnumber(a->items[k], &out[k])) return jbad(c, a->items[k], path, "entry %d is not a finite number", k);
  return 0;
}

int tool_read_result_json_image(const char *path, acal_result *r, int *w, int *h) {
  *w = *h = 0;
  return tool_read_result_json_ex(path, r, w, h);
}

int tool_read_result_json(const char *path, acal_result *r) {
  int w, h;
  return tool_read_result_json_ex(path, r, &w, &h);
}

int tool_read_result_json_ex(const char *path, acal_result *r, int *w, int *h) {
  tool_result_file info;
  int rc = tool_read_result_file(path, r, &info);
  *w = info.width;
  *h = info.height;
  return rc;
}

/* The whole of a (result) file, NUL-terminated, malloc'ed, at most
 * JSON_MAX_BYTES; NULL with a message on stderr. */
static char *read_text_file(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) { fprintf(stderr, "%s: %s\n", path, strerror(errno)); return NULL; }
  size_t n = 0, cap = 1 << 16;
  char *buf = malloc(cap + 1);
  for (size_t got; buf && (got = fread(buf + n, 1, cap - n, f)) > 0;) {
    n += got;
    if (n == cap && cap <= (size_t)JSON_MAX_BYTES) {
      char *nb = realloc(buf, 2 * cap + 1);
      if (!nb) { free(buf); buf = NULL; break; }
      buf = nb; cap *= 2;
    }
  }
  int bad = !buf || ferror(f);
  fclose(f);
  if (bad) { fprintf(stderr, "%s: %s\n", path, buf ? "read error" : "out of memory"); free(buf); return NULL; }
  if (n > (size_t)JSON_MAX_BYTES) { fprintf(stderr, "%s: larger than %ld MiB: not a result file\n", path, JSON_MAX_BYTES >> 20); free(buf); return NULL; }
  buf[n] = 0;
  *len = n;
  return buf;
}

/* The reader proper on a tree: the keys of docs/formats.md, every value checked. */
static int read_result(const jctx *c, const jv *root, acal_result *r, tool_result_file *info) {
  char path[96];
  const jv *mount = jget(root, "mount");
  int32_t mount_read = ACAL_MOUNT_EYE_IN_HAND;
  if (mount && (mount->type != 's' || acal_mount_parse(mount->str, &mount_read)))
    return jbad(c, mount, "mount", "must be \"eye-in-hand\" or \"eye-to-hand\"");
  info->mount = mount_read;
  /* eye-to-hand: camera -> base is the solver's hand-eye, points_camera its <c0> points */
  const int to_hand = info->mount == ACAL_MOUNT_EYE_TO_HAND;
  const char *he_key = to_hand ? "camera_base" : "hand_eye";
  const jv *model = jget(root, "model");
  r->model = ACAL_MODEL_FULL;
  if (model) {
    int m = 0;
    while (m <= ACAL_MODEL_LAST && !(model->type == 's' && !strcmp(model->str, acal_model_name((acal_model)m)))) m++;
    if (m > ACAL_MODEL_LAST) return jbad(c, model, "model", "not a model name (\"none\", \"radial\", \"radial+tangential\", \"opencv\", ...)");
    r->model = (acal_model)m;
  }
  const jv *resid = jget(root, "residual");
  if (resid && resid->type == 's' && !strcmp(resid->str, "compensated")) r->camera.residual = ACAL_RESIDUAL_COMPENSATED;
  else if (resid && (resid->type != 's' || strcmp(resid->str, "image"))) return jbad(c, resid, "residual", "must be \"image\" or \"compensated\"");

  const jv *cam = jget(root, "camera");
  if (!cam || cam->type != 'o') return jbad(c, cam, "camera", cam ? "not an object" : "missing");
  const jv *lens = jget(cam, "lens"); /* OpenCV's lens: its coefficients there, its model names it */
  if (lens) {
    const jv *lm = jget(lens, "model");
    acal_lens lk = ACAL_LENS_PAPER;
    if (lens->type != 'o' || !lm || lm->type != 's' || acal_lens_parse(lm->str, &lk) || lk == ACAL_LENS_PAPER)
      return jbad(c, lens, "camera.lens", "model must be \"opencv\"");
    r->camera.lens = lk;
    if (acal_model_lens(r->model) != ACAL_LENS_OPENCV) r->model = ACAL_MODEL_CV_K3;
  }
  for (int k = 0; k < ACAL_NUM_CAMERA; k++) { /* the parameters of every model are required, the lens's optional */
    const int in_lens = lens && acal_param_is_lens(k);
    const jv *v = jget(in_lens ? lens : cam, acal_params[k].json);
    snprintf(path, sizeof path, "camera.%s%s", in_lens ? "lens." : "", acal_params[k].json);
    if (!v && !(acal_params[k].models & ACAL_MODEL_BIT(ACAL_MODEL_NONE))) continue;
    acal_real *x = acal_camera_param(&r->camera, k);
    if (jreal(c, in_lens ? lens : cam, v, path, x)) return -1;
    if ((k == ACAL_P_FX || k == ACAL_P_FY) && !(*x > 0)) return jbad(c, v, path, "a focal length must be > 0 px");
  }

  const jv *he = jget(root, he_key);
  if (!he || he->type != 'o') return jbad(c, he, he_key, he ? "not an object" : "missing");
  const jv *R = jget(he, "R");
  snprintf(path, sizeof path, "%s.R", he_key);
  if (!R || R->type != 'a' || R->count != 3) return jbad(c, R ? R : he, path, R ? "not 3 rows" : "missing");
  for (int a = 0; a < 3; a++) {
    snprintf(path, sizeof path, "%s.R[%d]", he_key, a);
    if (jvec(c, R, R->items[a], path, 3, &r->R_cg[3 * a], 0)) return -1;
  }
  /* a rotation to the writer's rounding: orthonormal and right-handed */
  double e2 = 0, det = 0;
  for (int a = 0; a < 3; a++) {
    for (int b = 0; b < 3; b++) {
      double s = -(a == b);
      for (int k = 0; k < 3; k++) s += (double)r->R_cg[3 * a + k] * (double)r->R_cg[3 * b + k];
      e2 += s * s;
    }
    det += (double)r->R_cg[a] * ((double)r->R_cg[3 + (a + 1) % 3] * r->R_cg[6 + (a + 2) % 3] - (double)r->R_cg[3 + (a + 2) % 3] * r->R_cg[6 + (a + 1) % 3]);
  }
  snprintf(path, sizeof path, "%s.R", he_key);
  if (!(sqrt(e2) <= 1e-6)) return jbad(c, R, path, "not a rotation (|R R^T - I| = %.3g)", sqrt(e2));
  if (!(det > 0)) return jbad(c, R, path, "not a rotation (determinant %.3g: a reflection)", det);
  snprintf(path, sizeof path, "%s.t", he_key);
  if (jvec(c, he, jget(he, "t"), path, 3, r->t_cg, 0)) return -1;
  acal_rot_to_rpy(r->R_cg, r->rpy);

  const char *pts_key = jget(root, "points_camera") ? "points_camera" : "points";
  const jv *pts = jget(root, pts_key);
  if (!pts || pts->type != 'a') return jbad(c, pts, pts_key, pts ? "not an array" : "missing");
  if (pts->count > ACAL_MAX_POINTS) return jbad(c, pts, pts_key, "%d points, more than this build's ACAL_MAX_POINTS (%d)", pts->count, ACAL_MAX_POINTS);
  r->num_points = pts->count;
  for (int i = 0; i < pts->count; i++) { /* null: a point the calibration dropped, NaN */
    snprintf(path, sizeof path, "%s[%d]", pts_key, i);
    if (jvec(c, pts, pts->items[i], path, 3, r->X[i], 1)) return -1;
    if (pts->items[i]->type == 'z') r->sigma_X[i][0] = r->sigma_X[i][1] = r->sigma_X[i][2] = (acal_real)NAN;
  }

  const jv *sg = jget(root, "sigma");
  if (sg && sg->type != 'o') return jbad(c, sg, "sigma", "not an object");
  if (sg) { /* optional: sigmas of the camera, the hand-eye transform and the points; null: none */
    const jv *sl = jget(sg, "lens");
    for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
      const acal_param_info *q = &acal_params[k];
      acal_real *out = q->kind == ACAL_PARAM_CAMERA ? &r->sigma_camera[k]
                       : q->kind == ACAL_PARAM_ROTATION ? &r->sigma_rpy[q->index] : &r->sigma_t[q->index];
      const jv *v;
      if (q->kind == ACAL_PARAM_CAMERA) {
        const int in_lens = sl && acal_param_is_lens(k);
        v = jget(in_lens ? sl : sg, q->json);
        snprintf(path, sizeof path, "sigma.%s%s", in_lens ? "lens." : "", q->json);
      } else {
        const jv *a = jget(sg, q->json);
        snprintf(path, sizeof path, "sigma.%s", q->json);
        if (a && (a->type != 'a' || a->count != 3)) return jbad(c, a, path, "not 3 sigmas");
        v = a ? a->items[q->index] : NULL;
        snprintf(path, sizeof path, "sigma.%s[%d]", q->json, q->index);
      }
      int got = jsigma(c, v, path, out);
      if (got < 0) return -1;
      if (got) { info->sigma_have |= 1u << k; if (q->scale != 1) *out = (acal_real)(*out / q->scale); }
    }
    const char *sp_key = jget(sg, "points_camera") ? "points_camera" : "points";
    const jv *sp = jget(sg, sp_key);
    if (sp) {
      snprintf(path, sizeof path, "sigma.%s", sp_key);
      if (sp->type != 'a' || sp->count != pts->count) return jbad(c, sp, path, "not an array of %d sigmas (as %s)", pts->count, pts_key);
      for (int i = 0; i < sp->count; i++) {
        snprintf(path, sizeof path, "sigma.%s[%d]", sp_key, i);
        if (jvec(c, sp, sp->items[i], path, 3, r->sigma_X[i], 1)) return -1;
        for (int k = 0; k < 3; k++)
          if (r->sigma_X[i][k] < 0) return jbad(c, sp->items[i], path, "a negative sigma");
      }
      info->sigma_points = 1;
    }
    r->has_covariance = 1;
  }
  const jv *tc = jget(root, "transform_covariance");
  if (tc) { /* optional: 6x6, t (mm) then w (rad); with a null entry (not computed) left out */
    if (tc->type != 'a' || tc->count != 6) return jbad(c, tc, "transform_covariance", "not 6 rows");
    info->transform_cov = 1;
    for (int a = 0; a < 6; a++) {
      const jv *row = tc->items[a];
      snprintf(path, sizeof path, "transform_covariance[%d]", a);
      if (row->type != 'a' || row->count != 6) return jbad(c, row, path, "not 6 entries");
      for (int b = 0; b < 6; b++) {
        acal_real *out = &r->cov_global[tool_transform_param(a) * ACAL_NUM_GLOBAL + tool_transform_param(b)];
        if (row->items[b]->type == 'z') info->transform_cov = 0;
        else if (jnumber(row->items[b], out) || (a == b && *out < 0))
          return jbad(c, row->items[b], path, a == b ? "entry %d is not a variance (a number >= 0 or null)" : "entry %d is not a finite number or null", b);
      }
    }
  }
  const jv *im = jget(root, "image");
  if (im) { /* integers in the session's range, checked before the conversion */
    acal_real wh[2];
    if (im->type != 'a' || im->count != 2 || jnumber(im->items[0], &wh[0]) || jnumber(im->items[1], &wh[1]) ||
        !(wh[0] >= 1 && wh[0] <= 65535 && wh[1] >= 1 && wh[1] <= 65535) || wh[0] != floor(wh[0]) || wh[1] != floor(wh[1]))
      return jbad(c, im, "image", "not [width, height], integers 1..65535");
    info->width = (int)wh[0];
    info->height = (int)wh[1];
  }
  return 0;
}

int tool_parse_result(const char *name, const char *text, size_t len, acal_result *r, tool_result_file *info, FILE *err) {
  memset(info, 0, sizeof *info);
  memset(r, 0, sizeof *r);
  jp p;
  jv *root = jparse(&p, text, len);
  const jctx c = {name, err};
  int rc = root ? read_result(&c, root, r, info) : -1;
  if (!root) fprintf(err, "%s:%s\n", name, p.err);
  jfree(root);
  if (rc) { /* nothing half-read */
    memset(info, 0, sizeof *info);
    memset(r, 0, sizeof *r);
  }
  return rc;
}

int tool_read_result_file(const char *path, acal_result *r, tool_result_file *info) {
  memset(info, 0, sizeof *info);
  memset(r, 0, sizeof *r);
  size_t len;
  char *buf = read_text_file(path, &len);
  if (!buf) return -1;
  int rc = tool_parse_result(path, buf, len, r, info, stderr);
  free(buf);
  return rc;
}

int tool_read_result_user_points(const char *path, acal_real (*X)[3], int max, int *n) {
  *n = 0;
  size_t len;
  char *buf = read_text_file(path, &len);
  if (!buf) return -1;
  jp p;
  jv *root = jparse(&p, buf, len);
  const jctx c = {path, stderr};
  int rc = -1;
  if (!root) fprintf(stderr, "%s:%s\n", path, p.err);
  else {
    const jv *fr = jget(root, "points_frame");
    const char *key = fr && fr->type == 's' && !strcmp(fr->str, "gripper") ? "points" : "points_base";
    const jv *pts = jget(root, key);
    rc = pts ? 0 : 1;
    if (pts && pts->type != 'a') rc = jbad(&c, pts, key, "not an array");
    else if (pts && pts->count > max) rc = jbad(&c, pts, key, "more points than this build's ACAL_MAX_POINTS");
    for (int i = 0; !rc && i < pts->count; i++) {
      char at[64];
      snprintf(at, sizeof at, "%s[%d]", key, i);
      rc = jvec(&c, pts, pts->items[i], at, 3, X[i], 1);
    }
    if (!rc) *n = pts->count;
  }
  jfree(root);
  free(buf);
  return rc;
}

long tool_arg_long(const char *prog, const char *opt, const char *s, long lo, long hi) {
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (errno || end == s || *end || v < lo || v > hi) {
    fprintf(stderr, "%s: %s expects an integer in %ld..%ld, got '%s' (see --help)\n", prog, opt, lo, hi, s);
    exit(2);
  }
  return v;
}

void tool_arg_size(const char *prog, const char *opt, const char *s, int lo, int maxw, int maxh, int *w, int *h) {
  int a, b;
  char extra;
  if (sscanf(s, "%dx%d%c", &a, &b, &extra) != 2 || a < lo || b < lo || a > maxw || b > maxh) {
    fprintf(stderr, "%s: %s expects WxH, %dx%d .. %dx%d, got '%s' (see --help)\n", prog, opt, lo, lo, maxw, maxh, s);
    exit(2);
  }
  *w = a;
  *h = b;
}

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

double tool_arg_double(const char *prog, const char *opt, const char *s) {
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno || end == s || *end || !isfinite(v)) {
    fprintf(stderr, "%s: %s expects a number, got '%s' (see --help)\n", prog, opt, s);
    exit(2);
  }
  return v;
}

/* "a, b or c" of n names into buf */
static const char *name_list(char *buf, size_t size, const char *const *names, int n) {
  size_t len = 0;
  buf[0] = 0;
  for (int k = 0; k < n; k++)
    len += (size_t)snprintf(buf + (len < size ? len : size - 1), len < size ? size - len : 1, "%s%s", k == 0 ? "" : k == n - 1 ? " or " : ", ", names[k]);
  return buf;
}

acal_model tool_arg_model(const char *prog, const char *opt, const char *s, acal_lens lens, const char *extra) {
  acal_model m;
  if (!acal_model_parse(s, lens, &m)) return m;
  for (int l = 0; l <= ACAL_LENS_LAST; l++)
    if (l != (int)lens && !acal_model_parse(s, (acal_lens)l, &m)) {
      fprintf(stderr, "%s: %s %s needs --lens %s\n", prog, opt, s, acal_lens_name((acal_lens)l));
      exit(2);
    }
  const char *names[2 * ACAL_LENS_MAX_MODELS + 2];
  int n = 0;
  if (extra) names[n++] = extra;
  const acal_lens_info *li = &acal_lenses[lens];
  for (int k = 0; k < li->num_models; k++) names[n++] = acal_model_name(li->models[k]);
  for (int k = 0; k < li->num_models; k++) if (acal_model_alias(li->models[k])) names[n++] = acal_model_alias(li->models[k]);
  if (!acal_model_alias(acal_lens_full_model(lens))) names[n++] = "full";
  char buf[256];
  fprintf(stderr, "%s: %s expects %s (--lens %s), not '%s'\n", prog, opt, name_list(buf, sizeof buf, names, n), acal_lens_name(lens), s);
  exit(2);
}

acal_lens tool_arg_lens(const char *prog, const char *opt, const char *s) {
  acal_lens l;
  if (!acal_lens_parse(s, &l)) return l;
  const char *names[ACAL_LENS_LAST + 1];
  for (int k = 0; k <= ACAL_LENS_LAST; k++) names[k] = acal_lens_name((acal_lens)k);
  char buf[128];
  fprintf(stderr, "%s: %s expects %s, not '%s'\n", prog, opt, name_list(buf, sizeof buf, names, ACAL_LENS_LAST + 1), s);
  exit(2);
}

int32_t tool_arg_mount(const char *prog, const char *opt, const char *s) {
  int32_t m;
  if (!acal_mount_parse(s, &m)) return m;
  const char *names[ACAL_MOUNT_LAST + 1];
  for (int k = 0; k <= ACAL_MOUNT_LAST; k++) names[k] = acal_mount_name(k);
  char buf[128];
  fprintf(stderr, "%s: %s expects %s, not '%s'\n", prog, opt, name_list(buf, sizeof buf, names, ACAL_MOUNT_LAST + 1), s);
  exit(2);
}

const char *tool_test_name(int station_robust, int label) {
  static char buf[ACAL_SIGMA_LAST + 1][40];
  const int kind = station_robust == ACAL_SIGMA_ROBOT_NOISE ? ACAL_SIGMA_ROBOT_NOISE : station_robust != 0;
  if (!label) return acal_sigma_kind_test(kind);
  snprintf(buf[kind], sizeof buf[kind], "%s%s", acal_sigma_kind_test(kind), kind ? " test" : "-test"); /* "F-test", "... Wald test" */
  return buf[kind];
}

const tool_opt tool_active_opts[] = {
  {"planner", "P", TOOL_OPT_PLANNER,
   "optimal (default): each next station the one whose predicted\nobservations shrink the globals' covariance most; the final\n"
   "calibration uses the initial and the planned stations |\ngrid: the grid of depth levels, tilts and rolls (221 stations)"},
  {"steps", "K", TOOL_OPT_STEPS, "initial motions +-1..K steps an axis, 1 + 12 K stations\n(default 1 for optimal, 4 for grid)"},
  {"step-mm", "MM", TOOL_OPT_STEP_MM, "initial translation step (default 30 / steps; grid 60 / steps)"},
  {"step-deg", "DEG", TOOL_OPT_STEP_DEG, "initial rotation step (default 6 / steps; grid 12 / steps)"},
  {"max-stations", "N", TOOL_OPT_MAX_STATIONS, "optimal: plan at most N stations (default 77: 90 in all)"},
  {"replan-after", "N", TOOL_OPT_REPLAN_AFTER,
   "optimal: after N planned stations calibrate again and plan\nthe rest from that calibration (default 20; 0: one plan)"},
  {"margin-px", "PX", TOOL_OPT_MARGIN_PX, "the plan keeps every point PX inside the image (default 0:\nthe limits' 20 px)"},
  {"target-sigma", "L", TOOL_OPT_TARGET_SIGMA,
   "optimal: stop once every sigma of L (NAME=VALUE,..., e.g.\nfx=0.5,t_z=0.2; px, deg, mm) is predicted at or below it"},
  {"weights", "L", TOOL_OPT_WEIGHTS,
   "optimal: weights of the criterion sum w (sigma / sigma now)^2,\nNAME=VALUE,... (default 1, p1 and p2 5; the others 0)"},
  {"identify-k3", NULL, TOOL_OPT_IDENTIFY_K3,
   "with OpenCV's lens: plan to tell whether it needs k3, which\nk1 and k2 mimic but for a few hundredths of a pixel at the\n"
   "image corners: --weights k3=1 --margin-px 4, the whole\nstation budget (256 in all) and --robot-sigma; about 2.5x\n"
   "the default's robot time (docs/results.md).  4 px suits\nfeatures found to the edge (corners); blobs are dropped\n"
   "within their radius + 2 px of it (--images: add\n--margin-px 14).  Options after it override its parts"},
  TOOL_OPT_END};

/* The table entry of option id, for the names in messages. */
static const char *opt_given(const tool_opt *t, int id) {
  for (; t->name; t++) if (t->id == id) return t->name;
  return "?";
}

int tool_active_apply(const char *prog, int id, const char *v, acal_active_config *c) {
  char a[40];
  snprintf(a, sizeof a, "--%s", opt_given(tool_active_opts, id));
  switch (id) {
    case TOOL_OPT_IDENTIFY_K3: acal_active_config_plan_k3(c); break;
    case TOOL_OPT_PLANNER:
      if (!strcmp(v, "optimal")) c->planner = ACAL_PLANNER_OPTIMAL;
      else if (!strcmp(v, "grid")) c->planner = ACAL_PLANNER_GRID;
      else { fprintf(stderr, "%s: --planner: '%s' is not optimal or grid\n", prog, v); exit(2); }
      break;
    case TOOL_OPT_STEPS: c->steps = (int)tool_arg_long(prog, a, v, 1, 8); break;
    case TOOL_OPT_STEP_MM: c->step_mm = (acal_real)tool_arg_double(prog, a, v); break;
    case TOOL_OPT_STEP_DEG: c->step_deg = (acal_real)tool_arg_double(prog, a, v); break;
    case TOOL_OPT_MAX_STATIONS: c->info.max_stations = (int32_t)tool_arg_long(prog, a, v, 0, ACAL_MAX_STATIONS - 1); break;
    case TOOL_OPT_REPLAN_AFTER: c->replan_after = (int32_t)tool_arg_long(prog, a, v, 0, ACAL_MAX_STATIONS - 1); break;
    case TOOL_OPT_MARGIN_PX:
      c->margin_px = (acal_real)tool_arg_double(prog, a, v);
      if (!(c->margin_px >= 0)) { fprintf(stderr, "%s: --margin-px must be >= 0\n", prog); exit(2); }
      break;
    case TOOL_OPT_TARGET_SIGMA: if (tool_parse_param_list(prog, a, v, c->info.target_sigma)) exit(2); break;
    case TOOL_OPT_WEIGHTS:
      for (int q = 0; q < ACAL_NUM_GLOBAL; q++) c->info.weight[q] = 0;
      if (tool_parse_param_list(prog, a, v, c->info.weight)) exit(2);
      int weighted = 0;
      for (int q = 0; q < ACAL_NUM_GLOBAL; q++) c->info.weight[q] *= (acal_real)acal_params[q].scale; /* a weight, not a value */
      for (int q = 0; q < ACAL_NUM_GLOBAL; q++) weighted |= c->info.weight[q] > 0;
      if (!weighted) { fprintf(stderr, "%s: --weights '%s': every weight is 0, so no station would be planned\n", prog, v); exit(2); }
      break;
    default: return 0;
  }
  return 1;
}

/* The old argv-walking form of a group: argv[*k] looked up in the group's
 * table, its value consumed, applied. */
static int group_option(const char *prog, int argc, char **argv, int *k, const tool_opt *table, int *id, const char **v) {
  const char *a = argv[*k];
  if (a[0] != '-' || a[1] != '-') return 0;
  for (const tool_opt *t = table; t->name; t++)
    if (!strcmp(a + 2, t->name)) {
      *id = t->id;
      *v = NULL;
      if (t->arg) {
        if (*k + 1 >= argc) { fprintf(stderr, "%s: %s needs a value (see --help)\n", prog, a); exit(2); }
        *v = argv[++*k];
      }
      return 1;
    }
  return 0;
}

int tool_active_option(const char *prog, int argc, char **argv, int *k, acal_active_config *c) {
  int id;
  const char *v;
  return group_option(prog, argc, argv, k, tool_active_opts, &id, &v) && tool_active_apply(prog, id, v, c);
}

const tool_opt tool_residual_opts[] = {
  {"residual", "R", TOOL_OPT_RESIDUAL,
   "image (default): residuals in measured pixels |\ncompensated: in the paper's compensated image, eqs. (9)-(10)"},
  TOOL_OPT_END};

int tool_residual_apply(const char *prog, int id, const char *v, int *residual) {
  if (id != TOOL_OPT_RESIDUAL) return 0;
  if (!strcmp(v, "image")) *residual = ACAL_RESIDUAL_IMAGE;
  else if (!strcmp(v, "compensated")) *residual = ACAL_RESIDUAL_COMPENSATED;
  else { fprintf(stderr, "%s: --residual expects image or compensated, not '%s'\n", prog, v); exit(2); }
  return 1;
}

int tool_residual_option(const char *prog, int argc, char **argv, int *k, int *residual) {
  int id;
  const char *v;
  return group_option(prog, argc, argv, k, tool_residual_opts, &id, &v) && tool_residual_apply(prog, id, v, residual);
}

const tool_opt tool_sim_opts[] = {
  {"points", "N", TOOL_OPT_POINTS, "tracked points (default 2: 16 mm apart, 180 mm away)"},
  {"motions", "SET", TOOL_OPT_MOTIONS,
   "minimal (Lemma 1: 5 translations + 2 compound),\n initial (along/about the gripper axes, default),\n"
   " large (about 143 stations), rotated (25 stations on\n a sphere cap around the points, every one rotated)"},
  {"cap-deg", "DEG", TOOL_OPT_CAP_DEG, "rotated: the cap's half-angle (default 15)"},
  {"distortion", "M", TOOL_OPT_DISTORTION, "M0|none (default), M1|radial, M2|full"},
  {"mount", "M", TOOL_OPT_MOUNT,
   "eye-in-hand (default) | eye-to-hand: the static-camera\n cell (f 1200 px, 700 mm from the points on the flange);\n"
   " --motions initial|rotated are then that cell's"},
  {"lens", "L", TOOL_OPT_LENS, "paper (default: --distortion's lens) or opencv:\n OpenCV's lens, k1 k2 p1 p2 k3 of --opencv-coeffs"},
  {"opencv-coeffs", "K1,K2,P1,P2,K3", TOOL_OPT_OPENCV_COEFFS,
   "OpenCV's coefficients (implies --lens\n opencv; default -0.11505,0.163432,0.000311,0.000261,\n -0.05768, calibrateCamera on the KUKA camera)"},
  {"noise", "PX", TOOL_OPT_NOISE, "image noise sigma per coordinate (default 0.5)"},
  {"robot-noise-t", "MM", TOOL_OPT_ROBOT_NOISE_T, "robot translation noise along Y_g (default 0.05)"},
  {"robot-noise-r", "DEG", TOOL_OPT_ROBOT_NOISE_R, "robot rotation noise about Y_g (default 0.03)"},
  {"robot-noise-axes", "A", TOOL_OPT_ROBOT_NOISE_AXES,
   "y (default): the robot noise along / about Y_g only;\n all: on every axis of the flange frame, each with\n the sigmas above"},
  {"seed", "N", TOOL_OPT_SEED, "random seed (default 1)"},
  TOOL_OPT_END};

int tool_sim_apply(const char *prog, int id, const char *v, sim_config *c) {
  char a[40];
  snprintf(a, sizeof a, "--%s", opt_given(tool_sim_opts, id));
  switch (id) {
    case TOOL_OPT_POINTS: c->points = (int)tool_arg_long(prog, a, v, 1, ACAL_MAX_POINTS); break;
    case TOOL_OPT_MOTIONS:
      if (sim_parse_motions(v, &c->motions)) { fprintf(stderr, "%s: --motions expects minimal, initial, large or rotated\n", prog); exit(2); }
      break;
    case TOOL_OPT_DISTORTION:
      if (sim_parse_lens(v, &c->model)) c->model = tool_arg_model(prog, a, v, ACAL_LENS_PAPER, "M0, M1, M2");
      break;
    case TOOL_OPT_LENS: c->lens = tool_arg_lens(prog, a, v); break;
    case TOOL_OPT_OPENCV_COEFFS: { /* k1,k2,p1,p2,k3 */
      const char *q = v;
      for (int i = 0; i < 5; i++) {
        char *end;
        errno = 0;
        c->opencv[i] = strtod(q, &end);
        if (errno || end == q || !isfinite(c->opencv[i]) || *end != (i < 4 ? ',' : 0)) {
          fprintf(stderr, "%s: --opencv-coeffs expects K1,K2,P1,P2,K3, got '%s'\n", prog, v); exit(2);
        }
        q = end + 1;
      }
      c->lens = ACAL_LENS_OPENCV;
      break;
    }
    case TOOL_OPT_NOISE: c->noise_px = tool_arg_double(prog, a, v); break;
    case TOOL_OPT_ROBOT_NOISE_T: c->robot_t_mm = tool_arg_double(prog, a, v); break;
    case TOOL_OPT_ROBOT_NOISE_R: c->robot_r_deg = tool_arg_double(prog, a, v); break;
    case TOOL_OPT_SEED: c->seed = (uint64_t)tool_arg_long(prog, a, v, 0, 0x7fffffffL); break;
    case TOOL_OPT_ROBOT_NOISE_AXES:
      if (!strcmp(v, "y")) c->robot_all_axes = 0;
      else if (!strcmp(v, "all")) c->robot_all_axes = 1;
      else { fprintf(stderr, "%s: --robot-noise-axes expects y or all\n", prog); exit(2); }
      break;
    case TOOL_OPT_MOUNT:
      c->mount = tool_arg_mount(prog, a, v);
      break;
    case TOOL_OPT_CAP_DEG:
      c->cap_deg = tool_arg_double(prog, a, v);
      if (!(c->cap_deg > 0 && c->cap_deg <= 60)) { fprintf(stderr, "%s: --cap-deg must be in (0, 60]\n", prog); exit(2); }
      break;
    default: return 0;
  }
  return 1;
}

int tool_sim_option(const char *prog, int argc, char **argv, int *k, sim_config *c) {
  int id;
  const char *v;
  return group_option(prog, argc, argv, k, tool_sim_opts, &id, &v) && tool_sim_apply(prog, id, v, c);
}

/* ---- the mistakes users make, in words ---- */

/* Flange positions t of T_bg (mm) of the stations with a pose. */
static int station_positions(const acal_problem *p, double (*t)[3], int *idx) {
  int n = 0;
  for (int j = 0; j < p->num_stations; j++) {
    acal_real R[9], tt[3];
    if (!p->stations[j].has_pose || acal_problem_pose(p, j, R, tt)) continue;
    for (int k = 0; k < 3; k++) t[n][k] = (double)tt[k];
    if (idx) idx[n] = j;
    n++;
  }
  return n;
}

int tool_check_session_units(FILE *f, const char *path, const acal_problem *p) {
  static double t[ACAL_MAX_STATIONS][3];
  int n = station_positions(p, t, NULL);
  double span = 0;
  for (int a = 0; a < n; a++)
    for (int b = a + 1; b < n; b++) {
      double d = sqrt(pow(t[a][0] - t[b][0], 2) + pow(t[a][1] - t[b][1], 2) + pow(t[a][2] - t[b][2], 2));
      if (d > span) span = d;
    }
  if (n < 2 || span >= 5) return 0;
  fprintf(f, "%s: warning: the robot moves only %.3g mm over all %d stations: were the poses given in metres where "
          "the session wants millimetres? (acal-poses/acal-collect --units m converts)\n", path, span, n);
  return 1;
}

int tool_check_fit(FILE *f, const char *prog, const char *session, const acal_problem *p, const acal_result *r,
                   double max_sigma0) {
  const acal_summary *s = &r->summary;
  const acal_camera *c = &r->camera;
  double w = (double)p->width, h = (double)p->height, ratio = (double)(c->fx / c->fy);
  char why[512] = "";
  size_t n = 0;
#define WHY(...) (n += (size_t)snprintf(why + n, n < sizeof why ? sizeof why - n : 0, __VA_ARGS__))
  if (s->stop == ACAL_STOP_MAX_ITERATIONS) WHY("%sthe refinement hit its iteration limit (%d)", n ? "; " : "", s->iterations);
  if (!(s->sigma0_px <= max_sigma0))
    WHY("%ssigma0 %.3g px is more than %.3g px, many times what detected features allow", n ? "; " : "", (double)s->sigma0_px, max_sigma0);
  if (!(c->fx > 0.1 * w && c->fx < 20 * w && c->fy > 0.1 * w && c->fy < 20 * w && ratio > 0.5 && ratio < 2))
    WHY("%sthe focal length fx %.4g px, fy %.4g px is implausible for a %gx%g image", n ? "; " : "", (double)c->fx, (double)c->fy, w, h);
  else if (!(c->u0 >= 0 && c->u0 <= w && c->v0 >= 0 && c->v0 <= h))
    WHY("%sthe principal point (%.4g, %.4g) px lies outside the image", n ? "; " : "", (double)c->u0, (double)c->v0);
  if (n) {
    fprintf(f, "%s: %s: calibration failed: %s.  Likely causes: the pose convention (T_bg base <- flange expected; "
            "inverted poses?), the quaternion order (qw qx qy qz in sessions; ROS writes qx qy qz qw: acal-poses "
            "--pose-format xyz-qxyzw), or wrong correspondences (ids that differ between stations)\n", prog, session, why);
    return 1;
  }
  /* points a few mm from the camera: the robot's motions were too small by 1000 */
  static double z[ACAL_MAX_POINTS];
  int m = 0;
  for (int i = 0; i < r->num_points; i++)
    if (isfinite((double)r->X[i][2])) z[m++] = fabs((double)r->X[i][2]);
  for (int a = 1; a < m; a++)
    for (int b = a; b > 0 && z[b - 1] > z[b]; b--) { double t = z[b]; z[b] = z[b - 1]; z[b - 1] = t; }
  if (m && z[m / 2] < 20) {
    fprintf(f, "%s: %s: calibration failed: the points come out %.3g mm from the camera (median depth): poses in "
            "metres read as millimetres? (acal-poses/acal-collect --units m)\n", prog, session, z[m / 2]);
    return 1;
  }
#undef WHY
  return 0;
}

/* Pure translations of station 0 (rotation below the option's angle) that
 * have observations, their translation vectors t_g0j into t. */
static int pure_translations(const acal_problem *p, const acal_options *o, double (*t)[3]) {
  static uint8_t seen[ACAL_MAX_STATIONS];
  memset(seen, 0, sizeof seen);
  for (int k = 0; k < p->num_obs; k++) seen[p->obs[k].station] = 1;
  int n = 0;
  for (int j = 1; j < p->num_stations; j++) {
    const acal_station *s = &p->stations[j];
    if (!s->has_pose || !seen[j] || acal_rot_angle(s->R_g0j) * 180 / 3.14159265358979323846 >= o->translation_max_deg) continue;
    for (int k = 0; k < 3; k++) t[n][k] = (double)s->t_g0j[k];
    n++;
  }
  return n;
}

void tool_explain_failure(FILE *f, const acal_problem *p, const acal_options *o, acal_status st) {
  static double t[ACAL_MAX_STATIONS][3];
  int nt = pure_translations(p, o, t), used = 0;
  for (int j = 0; j < p->num_stations; j++) used += p->stations[j].has_pose;
  switch (st) {
  case ACAL_ERR_FEW_TRANSLATIONS:
    fprintf(f, "  found %d pure translation%s of station 0 (flange rotation below %g deg), the closed-form start needs at "
            "least 5, no more than 3 of them in one plane: add %d station%s that move the flange without turning it from "
            "station 0's orientation, in different directions (sideways, up and down, towards the points)\n",
            nt, nt == 1 ? "" : "s", (double)o->translation_max_deg, 5 - nt, 5 - nt == 1 ? "" : "s");
    break;
  case ACAL_ERR_TRANSLATIONS_COPLANAR: {
    /* the plane's normal: the cross product of the two least parallel vectors */
    double best = 0, nrm[3] = {0, 0, 0};
    for (int a = 0; a < nt; a++)
      for (int b = a + 1; b < nt; b++) {
        double c[3] = {t[a][1] * t[b][2] - t[a][2] * t[b][1], t[a][2] * t[b][0] - t[a][0] * t[b][2], t[a][0] * t[b][1] - t[a][1] * t[b][0]};
        double l = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        if (l > best) { best = l; for (int k = 0; k < 3; k++) nrm[k] = c[k] / l; }
      }
    /* in the base frame: T_bg0 rotates gripper-0 directions */
    acal_real n0[3] = {(acal_real)nrm[0], (acal_real)nrm[1], (acal_real)nrm[2]}, nb[3];
    acal_mat3_vec(p->R_bg0, n0, nb);
    for (int k = 0; k < 3; k++) if (fabs((double)nb[k]) < 0.005) nb[k] = 0; /* no "-0.00" */
    fprintf(f, "  the %d pure translations of station 0 all lie in one plane (the flange kept its height?): the closed-form "
            "start needs translations that span 3-D; add at least 2 pure translations out of that plane, along base "
            "direction (%.2f, %.2f, %.2f) (its normal), e.g. towards and away from the points\n", nt,
            (double)nb[0], (double)nb[1], (double)nb[2]);
    break;
  }
  case ACAL_ERR_NO_COMPOUND_MOTION:
    fprintf(f, "  found no station with a rotation that sees the points (%d stations, %d of them pure translations): add "
            "at least 2 stations that turn the flange by 20-60 deg about two different axes, the points still in view\n",
            used, nt);
    break;
  case ACAL_ERR_ROTATION_AXES:
    fprintf(f, "  the rotations are all about (nearly) one axis, or about the axis along the camera's offset t_cg: add "
            "rotations of 20-60 deg about a second axis, at right angles to the first\n");
    break;
  case ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED:
    fprintf(f, "  the %d pure translations do not determine the camera: make them larger and in 3 non-coplanar "
            "directions, with the points spread over the image\n", nt);
    break;
  case ACAL_ERR_MIRRORED: case ACAL_ERR_POINT_BEHIND: case ACAL_ERR_DIVERGED: case ACAL_ERR_SINGULAR:
    fprintf(f, "  likely causes: the pose convention (T_bg base <- flange expected; inverted poses?), the quaternion order "
            "(qw qx qy qz in sessions; ROS writes qx qy qz qw), metres read as millimetres, or wrong correspondences\n");
    break;
  case ACAL_ERR_POINT_SEEN_RARELY:
    fprintf(f, "  a point is seen from too narrow a baseline to be located: raise --min-views, or add stations that see "
            "the points from positions further apart\n");
    break;
  default: break;
  }
}

int tool_drop_rare_points(FILE *f, const char *prog, acal_problem *p, int min_views, int *orig) {
  static int32_t newid[ACAL_MAX_POINTS];
  static int views[ACAL_MAX_POINTS], narrow[ACAL_MAX_POINTS], first[ACAL_MAX_POINTS];
  static double turn[ACAL_MAX_POINTS];
  static double lo[ACAL_MAX_POINTS][3], hi[ACAL_MAX_POINTS][3];
  static double t[ACAL_MAX_STATIONS][3];
  static int idx[ACAL_MAX_STATIONS], slot[ACAL_MAX_STATIONS];
  int ns = station_positions(p, t, idx);
  for (int k = 0; k < ns; k++) slot[idx[k]] = k;
  memset(views, 0, sizeof views);
  for (int i = 0; i < p->num_points; i++)
    for (int k = 0; k < 3; k++) { lo[i][k] = 1e300; hi[i][k] = -1e300; }
  for (int k = 0; k < p->num_obs; k++) {
    int i = p->obs[k].point, s = slot[p->obs[k].station];
    if (!views[i]) { first[i] = p->obs[k].station; turn[i] = 0; }
    acal_real D[9];
    acal_mat3_tmul(p->stations[first[i]].R_g0j, p->stations[p->obs[k].station].R_g0j, D);
    if ((double)acal_rot_angle(D) > turn[i]) turn[i] = (double)acal_rot_angle(D);
    views[i]++;
    for (int m = 0; m < 3; m++) { if (t[s][m] < lo[i][m]) lo[i][m] = t[s][m]; if (t[s][m] > hi[i][m]) hi[i][m] = t[s][m]; }
  }
  int kept = 0, dropped = 0;
  for (int i = 0; i < p->num_points; i++) {
    /* no baseline: the stations that see the point lie within 1 mm and
     * 0.5 deg of each other (a turn moves the camera on its offset) */
    double span = views[i] ? sqrt(pow(hi[i][0] - lo[i][0], 2) + pow(hi[i][1] - lo[i][1], 2) + pow(hi[i][2] - lo[i][2], 2)) : 0;
    narrow[i] = views[i] >= min_views && span < 1 && turn[i] < 0.5 * 3.14159265358979323846 / 180;
    if (views[i] >= min_views && !narrow[i]) { orig[kept] = i; newid[i] = kept++; continue; }
    newid[i] = -1;
    dropped++;
    if (!views[i]) continue; /* an id that is not in the session at all */
    if (narrow[i])
      fprintf(f, "%s: warning: point %d dropped: its %d stations lie within %.2g mm of each other, too narrow a baseline "
              "to locate it\n", prog, i, views[i], span);
    else
      fprintf(f, "%s: warning: point %d dropped: seen at %d station%s, --min-views is %d\n", prog, i, views[i],
              views[i] == 1 ? "" : "s", min_views);
  }
  if (!dropped) return 0;
  /* a copy keeps everything the session said (mount, image size, poses);
   * only the observations are added again, the kept points renumbered */
  static acal_problem q;
  q = *p;
  q.num_obs = q.num_points = 0;
  memset(q.seen, 0, sizeof q.seen);
  acal_status st = ACAL_OK;
  for (int k = 0; k < p->num_obs && !st; k++) {
    const acal_obs *o = &p->obs[k];
    if (newid[o->point] >= 0) st = acal_problem_add_obs(&q, o->station, newid[o->point], o->u, o->v);
  }
  if (!st) st = acal_problem_finish(&q);
  if (!st) *p = q;
  if (st) { fprintf(f, "%s: after dropping %d points: %s\n", prog, dropped, acal_strerror(st)); return -1; }
  return dropped;
}
