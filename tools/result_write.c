/* SPDX-License-Identifier: Apache-2.0 */
/* The result JSON (docs/formats.md) the tools write. */
#include "common.h"
#include "robot_model.h"
#include "stations.h"
#include <math.h>
#include <string.h>

static void jnum(FILE *f, double x) {
  if (isfinite(x)) fprintf(f, "%.10g", x);
  else fprintf(f, "null");
}

/* The hand-eye globals of one kind, values or sigmas, as their JSON array
 * ("t": [...]) in the reported unit (acal_params[].scale). */
#if ACAL_MAX_TARGETS
/* The targets in the frame they are fixed in (acal_target_user_frame()):
 * pose, scale and, with the covariance, their sigmas. */
static void jtargets(FILE *f, const acal_problem *p, const acal_workspace *ws, const acal_result *r, int to_hand,
                     int with_sigma) {
  fprintf(f, ",\n  \"targets\": [");
  int first = 1;
  for (int k = 0; k < r->num_targets && k < ACAL_MAX_TARGETS; k++) {
    acal_real R[9], t[3], C[36];
    if (!r->target[k].used || acal_target_user_frame(p, NULL, r, k, R, t, NULL) != ACAL_OK) continue;
    int n = 0;
    for (int i = 0; i < p->num_points; i++) n += acal_point_target(p, i) == k;
    fprintf(f, "%s\n    {\"id\": %d, \"name\": \"%s\", \"frame\": \"%s\", \"points\": %d, \"R\": [", first ? "" : ",", k,
            p->targets[k].name, to_hand ? "gripper" : "base", n);
    for (int a = 0; a < 3; a++) {
      fprintf(f, "%s[", a ? ", " : "");
      for (int b = 0; b < 3; b++) { if (b) fprintf(f, ", "); jnum(f, R[3 * a + b]); }
      fprintf(f, "]");
    }
    fprintf(f, "], \"t\": [%.6f, %.6f, %.6f], \"scale\": ", (double)t[0], (double)t[1], (double)t[2]);
    jnum(f, r->target[k].scale);
    fprintf(f, ", \"scale_estimated\": %s", r->target_scale_free ? "true" : "false");
    if (with_sigma && r->has_covariance && ws && acal_target_user_frame(p, ws, r, k, R, t, C) == ACAL_OK) {
      fprintf(f, ", \"sigma\": {\"t\": [%.6g, %.6g, %.6g], \"rotation_deg\": [%.6g, %.6g, %.6g]",
              sqrt(fmax((double)C[0], 0)), sqrt(fmax((double)C[7], 0)), sqrt(fmax((double)C[14], 0)),
              sqrt(fmax((double)C[21], 0)) * ACAL_RAD2DEG, sqrt(fmax((double)C[28], 0)) * ACAL_RAD2DEG,
              sqrt(fmax((double)C[35], 0)) * ACAL_RAD2DEG);
      if (r->target_scale_free) { fprintf(f, ", \"scale\": "); jnum(f, r->sigma_target[k][6]); }
      fprintf(f, "}");
    }
    fprintf(f, "}");
    first = 0;
  }
  fprintf(f, "]");
}
#endif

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

/* stations.h */
void tool_station_tests_json(FILE *f, const tool_station_tests *x) {
  fprintf(f, ",\n  \"station_tests\": [");
  for (int j = 0, n = 0; j < x->num; j++) {
    const tool_station_test *q = &x->t[j];
    if (!q->obs) continue;
    fprintf(f, "%s\n    {\"station\": %d, \"mm\": ", n++ ? "," : "", q->station);
    jnum(f, q->mm);
    fprintf(f, ", \"deg\": ");
    jnum(f, q->deg);
    fprintf(f, ", \"chi2\": ");
    jnum(f, q->chi2);
    fprintf(f, ", \"critical\": ");
    jnum(f, x->critical);
    fprintf(f, ", \"fails\": %s", q->fails ? "true" : "false");
    if (q->fails) fprintf(f, ", \"cause\": \"%s\"", q->cause);
    fprintf(f, "}");
  }
  fprintf(f, "\n  ],\n  \"rejected_stations\": [");
  for (int k = 0; k < x->num_rejected; k++) fprintf(f, "%s%d", k ? ", " : "", x->rejected[k]);
  fprintf(f, "]");
}

void tool_write_result_json(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                            const acal_identification *id, int with_sigma) {
  tool_write_result_json_procedure(f, r, p, ws, id, with_sigma, NULL);
}

void tool_write_result_json_procedure(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                                      const acal_identification *id, int with_sigma, const tool_procedure *proc) {
  tool_write_result_json_xval(f, r, p, ws, id, with_sigma, proc, NULL);
}

void tool_write_result_json_xval(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                                 const acal_identification *id, int with_sigma, const tool_procedure *proc,
                                 const tool_xval *xval) {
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
#if ACAL_MAX_TARGETS
  if (user && r->num_targets > 0) jtargets(f, p, ws, r, to_hand, with_sigma);
#endif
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
    fprintf(f, ",\n  \"sigma_kind\": \"%s\"", acal_sigma_kind_name(r->summary.sigma_kind));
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
    char advice[ACAL_NUM_GLOBAL][TOOL_ADVICE_MAX];
    const uint32_t noisy = tool_motion_advice(p, r, advice);
    for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
      if (r->summary.weak & (1u << k)) {
        fprintf(f, "%s{\"parameter\": \"%s\", \"sigma_effect_px\": ", first ? "" : ", ", acal_param_name(k));
        jnum(f, r->summary.sigma_effect_px[k]);
        fprintf(f, ", \"inflation\": ");
        jnum(f, r->summary.inflation[k]);
        fprintf(f, ", \"add\": \"%s\"%s}", advice[k], noisy & (1u << k) ? ", \"noise_limited\": true" : "");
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
  if (tool_result_station_tests) tool_station_tests_json(f, tool_result_station_tests);
  if (tool_result_robot_model) tool_robot_model_json(f, tool_result_robot_model);
  if (xval) {
    fprintf(f, ",\n  \"cross_validation\": ");
    tool_xval_json(f, xval);
  }
  fprintf(f, "\n}\n");
}
