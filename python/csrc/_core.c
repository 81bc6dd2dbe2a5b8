/* SPDX-License-Identifier: Apache-2.0 */
/* activecal._core: the library and the tools' readers and writers for
 * Python.  Arrays cross as bytes of doubles (the Python side wraps them in
 * numpy), so the build needs no numpy headers.  The problem, workspace and
 * result structs are megabytes each (static in the tools): malloc'ed here.
 * Every call holds the GIL: the tools' message stream (redirect.h) is one. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "poses.h"
#include "stations.h"
#undef stderr

FILE *acal_py_err;

/* ---- the tools' messages, captured per call ---- */
typedef struct capture { FILE *f; char *buf; size_t len; } capture;
static int capture_begin(capture *c) {
  c->buf = NULL;
  c->len = 0;
  c->f = open_memstream(&c->buf, &c->len);
  if (!c->f) { PyErr_NoMemory(); return -1; }
  acal_py_err = c->f;
  return 0;
}
static PyObject *capture_end(capture *c) {
  acal_py_err = stderr;
  fclose(c->f);
  PyObject *s = PyUnicode_DecodeUTF8(c->buf ? c->buf : "", (Py_ssize_t)c->len, "replace");
  free(c->buf);
  return s;
}

/* ---- problems as capsules ---- */
static const char problem_capsule[] = "activecal.problem";
static void problem_free(PyObject *cap) { free(PyCapsule_GetPointer(cap, problem_capsule)); }
static PyObject *problem_wrap(acal_problem *p) {
  PyObject *c = PyCapsule_New(p, problem_capsule, problem_free);
  if (!c) free(p);
  return c;
}
static acal_problem *problem_of(PyObject *cap) { return PyCapsule_GetPointer(cap, problem_capsule); }
static acal_problem *problem_new(void) {
  acal_problem *p = malloc(sizeof *p);
  if (!p) PyErr_NoMemory();
  return p;
}

static PyObject *new_none(void) { Py_INCREF(Py_None); return Py_None; }
static PyObject *doubles(const acal_real *x, Py_ssize_t n) { return PyBytes_FromStringAndSize((const char *)x, n * (Py_ssize_t)sizeof(double)); }
/* A bytes argument of n doubles (n < 0: any multiple of m): its data, or NULL with an exception. */
static const double *doubles_arg(Py_buffer *b, Py_ssize_t n, Py_ssize_t m, const char *what) {
  if (n >= 0 ? b->len != n * (Py_ssize_t)sizeof(double) : b->len % (m * (Py_ssize_t)sizeof(double))) {
    PyErr_Format(PyExc_ValueError, "%s: %zd bytes, not the doubles expected", what, b->len);
    return NULL;
  }
  return b->buf;
}

/* ---- limits and names ---- */
static PyObject *py_limits(PyObject *self, PyObject *args) {
  (void)self; (void)args;
  return Py_BuildValue("{s:i,s:i,s:i,s:i,s:i,s:i,s:i,s:s,s:k}", "max_points", ACAL_MAX_POINTS, "max_stations", ACAL_MAX_STATIONS,
                       "max_obs", (int)ACAL_MAX_OBS, "max_targets", ACAL_MAX_TARGETS, "max_start_stations", ACAL_MAX_START_STATIONS,
                       "rotated_start", ACAL_ROTATED_START, "robot_noise", ACAL_ROBOT_NOISE, "real", ACAL_REAL_IS_FLOAT ? "float" : "double",
                       "abi", (unsigned long)ACAL_ABI);
}

#define S(x) {x, #x}
static const struct { acal_status s; const char *name; } status_names[] = {
  S(ACAL_OK), S(ACAL_ERR_ARGUMENT), S(ACAL_ERR_ABI_MISMATCH), S(ACAL_ERR_LIMIT), S(ACAL_ERR_SYNTAX), S(ACAL_ERR_HEADER),
  S(ACAL_ERR_NUMBER), S(ACAL_ERR_QUATERNION), S(ACAL_ERR_DUPLICATE), S(ACAL_ERR_UNKNOWN_LINE), S(ACAL_ERR_NO_POSE),
  S(ACAL_ERR_NO_IMAGE), S(ACAL_ERR_EMPTY), S(ACAL_ERR_FEW_TRANSLATIONS), S(ACAL_ERR_TRANSLATIONS_COPLANAR),
  S(ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED), S(ACAL_ERR_MIRRORED), S(ACAL_ERR_NO_COMPOUND_MOTION), S(ACAL_ERR_ROTATION_AXES),
  S(ACAL_ERR_POINT_SEEN_RARELY), S(ACAL_ERR_POINT_BEHIND), S(ACAL_ERR_SINGULAR), S(ACAL_ERR_DIVERGED),
  S(ACAL_ERR_NO_REDUNDANCY), S(ACAL_ERR_ILL_CONDITIONED), S(ACAL_ERR_STATE), S(ACAL_ERR_STALE_STATION), S(ACAL_ERR_FRAME),
  S(ACAL_ERR_NO_CONTRAST), S(ACAL_ERR_BLOB_LIMIT), S(ACAL_ERR_CAN_FRAME), S(ACAL_ERR_CAN_SEQUENCE),
  S(ACAL_ERR_CAN_DUPLICATE), S(ACAL_ERR_CAN_CRC), S(ACAL_ERR_TIMEOUT), S(ACAL_ERR_DEVICE), S(ACAL_ERR_OUT_OF_VIEW),
  S(ACAL_ERR_PLAN_GRID), S(ACAL_ERR_PLAN_STEP), S(ACAL_ERR_START_FEW_COMMON_POINTS), S(ACAL_ERR_START_ROTATIONS_SMALL),
  S(ACAL_ERR_START_AXES_PARALLEL), S(ACAL_ERR_START_FOCAL_AMBIGUOUS), S(ACAL_ERR_START_INCONSISTENT),
  S(ACAL_ERR_NOT_BUILT), S(ACAL_ERR_PLAN_SIZE), S(ACAL_ERR_ROTATION_MATRIX), S(ACAL_ERR_OBS_OUTSIDE),
  S(ACAL_ERR_PLAN_WEIGHTS), S(ACAL_ERR_TARGET_UNDECLARED), S(ACAL_ERR_TARGET_DEGENERATE), S(ACAL_ERR_TARGET_VIEWS),
  S(ACAL_ERR_TARGET_NOT_PLANAR),
};
#undef S
/* a status appended to status.h must be named here too */
_Static_assert(sizeof status_names / sizeof status_names[0] == ACAL_STATUS_COUNT, "status_names misses a status");

/* [(name, text)] by status number */
static PyObject *py_statuses(PyObject *self, PyObject *args) {
  (void)self; (void)args;
  PyObject *l = PyList_New(ACAL_STATUS_COUNT);
  for (int k = 0; l && k < ACAL_STATUS_COUNT; k++) {
    if (status_names[k].s != (acal_status)k) { Py_DECREF(l); PyErr_SetString(PyExc_SystemError, "status table out of order"); return NULL; }
    PyList_SET_ITEM(l, k, Py_BuildValue("(ss)", status_names[k].name, acal_strerror((acal_status)k)));
  }
  return l;
}

/* [(name, symbol, unit, scale, json, kind, index)] of the globals, ACAL_P_* order; and the models */
static PyObject *py_params(PyObject *self, PyObject *args) {
  (void)self; (void)args;
  PyObject *l = PyList_New(ACAL_NUM_GLOBAL);
  for (int k = 0; l && k < ACAL_NUM_GLOBAL; k++) {
    const acal_param_info *q = &acal_params[k];
    PyList_SET_ITEM(l, k, Py_BuildValue("(sssdsii)", q->name, q->symbol, q->unit, q->scale, q->json, (int)q->kind, (int)q->index));
  }
  return l;
}
static PyObject *py_model_parse(PyObject *self, PyObject *args) {
  (void)self;
  const char *name, *lens_name;
  if (!PyArg_ParseTuple(args, "ss", &name, &lens_name)) return NULL;
  acal_lens lens;
  acal_model m;
  if (acal_lens_parse(lens_name, &lens)) return Py_BuildValue("(ii)", -1, -1);
  if (acal_model_parse(name, lens, &m)) return Py_BuildValue("(ii)", (int)lens, -1);
  return Py_BuildValue("(ii)", (int)lens, (int)m);
}
static PyObject *py_model_names(PyObject *self, PyObject *args) {
  (void)self;
  int lens;
  if (!PyArg_ParseTuple(args, "i", &lens)) return NULL;
  if (lens < 0 || lens > ACAL_LENS_LAST) return PyList_New(0);
  const acal_lens_info *li = &acal_lenses[lens];
  PyObject *l = PyList_New(li->num_models);
  for (int k = 0; l && k < li->num_models; k++) PyList_SET_ITEM(l, k, PyUnicode_FromString(acal_model_name(li->models[k])));
  return l;
}
static PyObject *py_lens_full_model(PyObject *self, PyObject *args) {
  (void)self;
  int lens;
  if (!PyArg_ParseTuple(args, "i", &lens)) return NULL;
  return PyLong_FromLong((long)acal_lens_full_model((acal_lens)lens));
}

/* ---- sessions ---- */
/* (problem or None, messages): the session file read by the tools' reader */
static PyObject *py_read_session(PyObject *self, PyObject *args) {
  (void)self;
  const char *path;
  if (!PyArg_ParseTuple(args, "s", &path)) return NULL;
  acal_problem *p = problem_new();
  capture c;
  if (!p || capture_begin(&c)) { free(p); return NULL; }
  int rc = tool_load_session(path, p);
  PyObject *msg = capture_end(&c);
  if (rc) { free(p); return Py_BuildValue("(ON)", Py_None, msg); }
  return Py_BuildValue("(NN)", problem_wrap(p), msg);
}

/* What a problem holds, as the Session's arrays. */
static PyObject *py_problem_info(PyObject *self, PyObject *args) {
  (void)self;
  PyObject *cap;
  if (!PyArg_ParseTuple(args, "O", &cap)) return NULL;
  const acal_problem *p = problem_of(cap);
  if (!p) return NULL;
  const int n = p->num_stations, k = p->num_obs;
  double *T = malloc(sizeof(double) * (size_t)(16 * (n ? n : 1) + 4 * (k ? k : 1) + 5 * ACAL_MAX_POINTS));
  if (!T) return PyErr_NoMemory();
  double *obs = T + 16 * (n ? n : 1), *tp = obs + 4 * (k ? k : 1);
  for (int j = 0; j < n; j++) {
    double *M = T + 16 * j;
    acal_real R[9], t[3];
    if (!p->stations[j].has_pose || acal_problem_pose(p, j, R, t) != ACAL_OK) {
      for (int m = 0; m < 16; m++) M[m] = NAN;
      continue;
    }
    for (int a = 0; a < 3; a++) {
      for (int b = 0; b < 3; b++) M[4 * a + b] = R[3 * a + b];
      M[4 * a + 3] = t[a];
    }
    M[12] = M[13] = M[14] = 0;
    M[15] = 1;
  }
  for (int m = 0; m < k; m++) {
    const acal_obs *o = &p->obs[m];
    obs[4 * m] = o->station; obs[4 * m + 1] = o->point; obs[4 * m + 2] = o->u; obs[4 * m + 3] = o->v;
  }
  int ntp = 0;
  PyObject *targets = PyList_New(0);
#if ACAL_MAX_TARGETS
  for (int t = 0; targets && t < p->num_targets; t++)
    if (p->targets[t].declared) {
      PyObject *e = Py_BuildValue("(is)", t, p->targets[t].name);
      if (!e || PyList_Append(targets, e)) Py_CLEAR(targets);
      Py_XDECREF(e);
    }
  for (int i = 0; i < ACAL_MAX_POINTS; i++)
    if (acal_point_target(p, i) >= 0) {
      double *r = tp + 5 * ntp++;
      r[0] = acal_point_target(p, i); r[1] = i; r[2] = p->tpoint[i][0]; r[3] = p->tpoint[i][1]; r[4] = p->tpoint[i][2];
    }
#endif
  PyObject *out = targets ? Py_BuildValue("{s:i,s:i,s:s,s:i,s:y#,s:y#,s:N,s:y#}", "width", (int)p->width, "height", (int)p->height,
                                          "mount", acal_mount_name(p->mount), "num_points", (int)p->num_points,
                                          "poses", (const char *)T, (Py_ssize_t)(16 * n * sizeof(double)),
                                          "obs", (const char *)obs, (Py_ssize_t)(4 * k * sizeof(double)), "targets", targets,
                                          "tpoints", (const char *)tp, (Py_ssize_t)(5 * ntp * sizeof(double)))
                          : NULL;
  free(T);
  return out;
}

/* A problem from arrays (checked for shape and finiteness in Python): stations
 * 0..n-1, pose j from R[j] t[j] (or the quaternion q[j]) where has_pose[j];
 * targets [(k, name)], tpoints rows k i x y z; obs rows j i u v.  (problem, None),
 * or (None, (status, what, row)) for the first thing the library refused. */
static PyObject *py_build_problem(PyObject *self, PyObject *args) {
  (void)self;
  int width, height, n;
  const char *mount;
  Py_buffer hp, Rb, tb, qb, ob, tpb;
  PyObject *targets;
  if (!PyArg_ParseTuple(args, "iisiy*y*y*y*y*Oy*", &width, &height, &mount, &n, &hp, &Rb, &tb, &qb, &ob, &targets, &tpb)) return NULL;
  PyObject *out = NULL;
  acal_problem *p = NULL;
  const char *what = NULL;
  Py_ssize_t row = -1;
  acal_status st = ACAL_OK;
  const double *R = doubles_arg(&Rb, 9 * (Py_ssize_t)n, 9, "R"), *t = R ? doubles_arg(&tb, 3 * (Py_ssize_t)n, 3, "t") : NULL;
  const double *q = t && qb.len ? doubles_arg(&qb, 4 * (Py_ssize_t)n, 4, "q") : NULL;
  const double *obs = t ? doubles_arg(&ob, -1, 4, "obs") : NULL, *tp = obs ? doubles_arg(&tpb, -1, 5, "tpoints") : NULL;
  if (!tp || (qb.len && !q) || hp.len != n || !PyList_Check(targets)) {
    if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "build_problem: inconsistent arguments");
    goto done;
  }
  if (!(p = problem_new())) goto done;
  int32_t m;
  if ((st = acal_problem_init(p, ACAL_ABI))) { what = "problem"; goto fail; }
  if (acal_mount_parse(mount, &m)) { st = ACAL_ERR_ARGUMENT; what = "mount"; goto fail; }
  if ((st = acal_problem_set_mount(p, m))) { what = "mount"; goto fail; }
  if ((st = acal_problem_set_image(p, width, height))) { what = "image_size"; goto fail; }
  what = "poses";
  for (int j = 0; j < n; j++) {
    if (!((const uint8_t *)hp.buf)[j]) continue;
    acal_real Rj[9], tj[3], qj[4];
    for (int a = 0; a < 9; a++) Rj[a] = R[9 * j + a];
    for (int a = 0; a < 3; a++) tj[a] = t[3 * j + a];
    if (q) for (int a = 0; a < 4; a++) qj[a] = q[4 * j + a];
    row = j;
    if ((st = q ? acal_problem_add_pose(p, j, tj, qj) : acal_problem_add_pose_matrix(p, j, Rj, tj))) goto fail;
  }
  what = "targets";
  for (Py_ssize_t k = 0; k < PyList_GET_SIZE(targets); k++) {
    int tk;
    const char *name;
    Py_ssize_t len;
    if (!PyArg_ParseTuple(PyList_GET_ITEM(targets, k), "is#", &tk, &name, &len)) goto done;
    row = k;
    if ((st = acal_problem_add_target(p, tk, name, (size_t)len))) goto fail;
  }
  what = "tpoints";
  for (Py_ssize_t k = 0; k < tpb.len / (Py_ssize_t)(5 * sizeof(double)); k++) {
    const double *r = tp + 5 * k;
    acal_real x[3] = {r[2], r[3], r[4]};
    row = k;
    if ((st = acal_problem_add_target_point(p, (int32_t)r[0], (int32_t)r[1], x))) goto fail;
  }
  what = "obs";
  for (Py_ssize_t k = 0; k < ob.len / (Py_ssize_t)(4 * sizeof(double)); k++) {
    const double *r = obs + 4 * k;
    row = k;
    if ((st = acal_problem_add_obs(p, (int32_t)r[0], (int32_t)r[1], r[2], r[3]))) goto fail;
  }
  what = "session";
  row = -1;
  if ((st = acal_problem_finish(p))) goto fail;
  out = Py_BuildValue("(NO)", problem_wrap(p), Py_None);
  p = NULL;
  goto done;
fail:
  out = Py_BuildValue("(O(isn))", Py_None, (int)st, what, row);
done:
  free(p);
  PyBuffer_Release(&hp); PyBuffer_Release(&Rb); PyBuffer_Release(&tb); PyBuffer_Release(&qb); PyBuffer_Release(&ob);
  PyBuffer_Release(&tpb);
  return out;
}

/* The session file the tools write (sim_write_session). */
static PyObject *py_write_session(PyObject *self, PyObject *args) {
  (void)self;
  PyObject *cap;
  const char *path, *comment;
  if (!PyArg_ParseTuple(args, "Osz", &cap, &path, &comment)) return NULL;
  const acal_problem *p = problem_of(cap);
  if (!p) return NULL;
  FILE *f = fopen(path, "w");
  if (!f) return PyErr_SetFromErrnoWithFilename(PyExc_OSError, path);
  int rc = sim_write_session(f, p, comment);
  if (fclose(f) || rc) return PyErr_SetFromErrnoWithFilename(PyExc_OSError, path);
  Py_RETURN_NONE;
}

/* ---- robot pose files ---- */
/* (R bytes, t bytes, q bytes, [line], [image or None], messages), or (None, messages) */
static PyObject *py_read_poses(PyObject *self, PyObject *args) {
  (void)self;
  const char *path, *fmt_name, *units;
  if (!PyArg_ParseTuple(args, "sss", &path, &fmt_name, &units)) return NULL;
  pose_format fmt;
  double mm;
  if (pose_format_parse(fmt_name, &fmt)) return PyErr_Format(PyExc_ValueError, "format expects %s, not '%s'", POSE_FORMATS_HELP, fmt_name);
  if (pose_units_parse(units, &mm)) return PyErr_Format(PyExc_ValueError, "units expects m or mm, not '%s'", units);
  capture c;
  if (capture_begin(&c)) return NULL;
  tool_pose *tp = NULL;
  int n = pose_read(path, fmt, mm, &tp);
  if (n >= 0) pose_check_units(acal_py_err, "activecal", tp, n, units);
  PyObject *msg = capture_end(&c);
  if (n < 0) return Py_BuildValue("(ON)", Py_None, msg);
  double *buf = malloc(sizeof(double) * (size_t)(16 * (n ? n : 1)));
  PyObject *lines = PyList_New(n), *images = PyList_New(n), *out = NULL;
  if (buf && lines && images) {
    for (int j = 0; j < n; j++) {
      memcpy(buf + 9 * j, tp[j].R, sizeof tp[j].R);
      memcpy(buf + 9 * n + 3 * j, tp[j].t, sizeof tp[j].t);
      memcpy(buf + 12 * n + 4 * j, tp[j].q, sizeof tp[j].q);
      PyList_SET_ITEM(lines, j, PyLong_FromLong(tp[j].line));
      PyList_SET_ITEM(images, j, tp[j].image ? PyUnicode_DecodeFSDefault(tp[j].image) : new_none());
    }
    out = Py_BuildValue("(y#y#y#OON)", (const char *)buf, (Py_ssize_t)(9 * n * sizeof(double)), (const char *)(buf + 9 * n),
                        (Py_ssize_t)(3 * n * sizeof(double)), (const char *)(buf + 12 * n), (Py_ssize_t)(4 * n * sizeof(double)),
                        lines, images, msg);
    msg = NULL;
  } else PyErr_NoMemory();
  Py_XDECREF(msg); Py_XDECREF(lines); Py_XDECREF(images);
  free(buf);
  pose_free(tp, n);
  return out;
}

/* ---- results ---- */
/* (ok, messages): the tools' strict reader of a result JSON */
static PyObject *py_check_result(PyObject *self, PyObject *args) {
  (void)self;
  const char *path;
  if (!PyArg_ParseTuple(args, "s", &path)) return NULL;
  acal_result *r = malloc(sizeof *r);
  capture c;
  if (!r) return PyErr_NoMemory();
  if (capture_begin(&c)) { free(r); return NULL; }
  tool_result_file info;
  int rc = tool_read_result_file(path, r, &info);
  free(r);
  PyObject *msg = capture_end(&c);
  return Py_BuildValue("(ON)", rc ? Py_False : Py_True, msg);
}

typedef struct calib_state {
  acal_problem p;
  acal_workspace ws;
  acal_result r;
  acal_identification id;
  int orig[ACAL_MAX_POINTS];
} calib_state;

static PyObject *identification_dict(const acal_identification *id) {
  PyObject *models = PyList_New(id->num_models);
  for (int m = 0; models && m < id->num_models; m++)
    PyList_SET_ITEM(models, m, Py_BuildValue("{s:s,s:d,s:i,s:d,s:d}", "model", acal_model_name(id->models[m]), "sum_of_squares",
                                             (double)id->cost[m], "status", (int)id->run_status[m],
                                             "F", id->num_models > 3 && m < id->num_models - 1 ? (double)id->F[m] : NAN,
                                             "F_crit", id->num_models > 3 && m < id->num_models - 1 ? (double)id->F_crit[m] : NAN));
  if (!models) return NULL;
  return Py_BuildValue("{s:d,s:d,s:d,s:d,s:d,s:s,s:i,s:s,s:N}", "alpha", (double)id->alpha, "F1", (double)id->F1, "F2",
                       (double)id->F2, "F1_crit", (double)id->F1_crit, "F2_crit", (double)id->F2_crit, "test",
                       tool_test_name(id->station_robust, 0), "dof", id->dof, "chosen", acal_model_name(id->chosen), "models", models);
}

static PyObject *summary_dict(const acal_result *r) {
  const acal_summary *s = &r->summary;
  return Py_BuildValue("{s:s,s:i,s:i,s:i,s:i,s:i,s:d,s:d,s:d,s:d,s:d,s:d,s:N,s:N,s:k,s:i,s:i,s:i,s:d,s:d,s:d}", "stop",
                       acal_stop_name(s->stop), "iterations", s->iterations, "translations", s->translations, "compounds",
                       s->compounds, "equations", s->equations, "unknowns", s->unknowns, "initial_cost", (double)s->initial_cost,
                       "final_cost", (double)s->final_cost, "rms_px", (double)s->rms_px, "rms_px_2d", tool_rms_2d(r),
                       "sigma0_px", (double)s->sigma0_px, "condition", (double)s->condition, "inflation",
                       doubles(s->inflation, ACAL_NUM_GLOBAL), "sigma_effect_px", doubles(s->sigma_effect_px, ACAL_NUM_GLOBAL),
                       "weak", (unsigned long)s->weak, "rejected", s->rejected, "reference_station", s->reference_station,
                       "start_used", s->start_used, "robot_sigma_px", (double)s->robot_sigma_px, "robot_sigma_mm",
                       (double)s->robot_sigma_mm, "robot_sigma_deg", (double)s->robot_sigma_deg);
}

/* acal-calibrate's calibration without its station tests: the rare points
 * dropped (min_views), acal_identify() (identify) or acal_calibrate(), the
 * fit's plausibility check, the dropped points back as NaN, the weak
 * parameters warned about; the result JSON as the tool writes it.
 * opts: model, loss, loss_width, reject_outliers, w_critical, sigma,
 * max_iterations, translation_max_deg, start, focal_hint_px, residual,
 * target_scale_free, decoupled, max_condition, skip_refinement.
 * A dict; its "status" is 0, a library status, or -1 for a fit the check
 * refused (the reasons in "messages"). */
static PyObject *py_calibrate(PyObject *self, PyObject *args) {
  (void)self;
  PyObject *cap;
  const char *name;
  int identify, min_views, model, loss, reject, sigma, max_it, start, residual, scale_free, decoupled, skip;
  double alpha, max_sigma0, loss_width, w_crit, trans_deg, focal, max_cond;
  if (!PyArg_ParseTuple(args, "Osiddi(iididiididiiidi)", &cap, &name, &identify, &alpha, &max_sigma0, &min_views, &model, &loss,
                        &loss_width, &reject, &w_crit, &sigma, &max_it, &trans_deg, &start, &focal, &residual, &scale_free,
                        &decoupled, &max_cond, &skip))
    return NULL;
  const acal_problem *src = problem_of(cap);
  if (!src) return NULL;
  /* one state, kept: its 8 MB are not faulted in again on every call */
  static calib_state *s;
  if (!s && !(s = malloc(sizeof *s))) return PyErr_NoMemory();
  acal_options o;
  acal_options_default(&o);
  o.model = (acal_model)model; o.loss = (acal_loss)loss; o.loss_width = loss_width; o.reject_outliers = reject;
  o.w_critical = w_crit; o.station_robust_sigma = sigma; o.max_iterations = max_it; o.translation_max_deg = trans_deg;
  o.start = start; o.focal_hint_px = focal; o.residual = residual; o.target_scale_free = scale_free; o.decoupled = decoupled;
  o.max_condition = max_cond; o.skip_refinement = skip;
  if (sigma < 0) { /* acal-calibrate's default: clustered by station from 3 stations, the model by the F-test */
    o.station_robust_sigma = src->num_stations >= 3 ? ACAL_SIGMA_STATION_CLUSTERED : ACAL_SIGMA_GAUSS_MARKOV;
    o.f_test = 1;
  }
  capture c;
  if (capture_begin(&c)) {  return NULL; }
  /* the problem without its unused observations (most of its size) */
  memcpy(&s->p, src, offsetof(acal_problem, obs));
  memcpy(s->p.obs, src->obs, sizeof src->obs[0] * (size_t)src->num_obs);
  memcpy(s->p.seen, src->seen, sizeof src->seen);
  acal_problem *p = &s->p;
  acal_result *r = &s->r;
  int n_session_points = p->num_points, status = 0;
  PyObject *out = NULL, *json = NULL;
  acal_real *resid = NULL;
  int n_resid = 0;
  double seconds = 0;
  int dropped = tool_drop_rare_points(acal_py_err, "activecal", p, min_views, s->orig);
  if (dropped < 0) { status = -1; goto end; }
  double t0 = tool_seconds();
  acal_status st = identify ? acal_identify(p, &o, (acal_real)alpha, &s->ws, r, &s->id) : acal_calibrate(p, &o, &s->ws, r);
  seconds = tool_seconds() - t0;
  if (st) {
    fprintf(acal_py_err, "activecal: %s: calibration failed: %s\n", name, acal_strerror(st));
    if (st == ACAL_ERR_ILL_CONDITIONED) tool_print_weak(acal_py_err, p, r);
    tool_explain_failure(acal_py_err, p, &o, st);
    status = (int)st;
    goto end;
  }
  if (!o.skip_refinement && tool_check_fit(acal_py_err, "activecal", name, p, r, max_sigma0)) { status = -1; goto end; }
  if (!dropped)
    for (int i = 0; i < p->num_points; i++) s->orig[i] = i;
  /* every observation the fit used: station, session point, u, v; its residual (projected - measured, px) */
  if (!(resid = malloc(sizeof(acal_real) * (size_t)(6 * (p->num_obs ? p->num_obs : 1))))) { PyErr_NoMemory(); goto end; }
  for (int k = 0, last = -1; k < p->num_obs; k++) {
    const acal_obs *ob = &p->obs[k];
    const acal_station *st_j = &p->stations[ob->station];
    acal_station_frame f;
    acal_station_frame_update(r->R_cg, r->t_cg, st_j->R_g0j, st_j->t_g0j, ob->station, &last, &f);
    acal_real *e = resid + 6 * k;
    e[0] = ob->station; e[1] = s->orig[ob->point]; e[2] = ob->u; e[3] = ob->v;
    if (acal_residual(&r->camera, &f, r->X[ob->point], ob->u, ob->v, e + 4, NULL, NULL)) e[4] = e[5] = NAN;
  }
  n_resid = p->num_obs;
  if (dropped > 0) { /* back to the session's point ids, as acal-calibrate does */
    for (int i = n_session_points - 1, k = r->num_points - 1; i >= 0; i--) {
      int keep = k >= 0 && s->orig[k] == i;
      for (int m = 0; m < 3; m++) {
        r->X[i][m] = keep ? r->X[k][m] : (acal_real)NAN;
        r->sigma_X[i][m] = keep ? r->sigma_X[k][m] : (acal_real)NAN;
      }
      for (int m = 0; m < 9; m++) r->cov_X[i][m] = keep ? r->cov_X[k][m] : (acal_real)NAN;
      k -= keep;
    }
    r->num_points = n_session_points;
    for (int k = 0; k < p->num_obs; k++) p->obs[k].point = (uint16_t)s->orig[p->obs[k].point];
    p->num_points = n_session_points;
  }
  tool_print_weak(acal_py_err, p, r);
  {
    char *jb = NULL;
    size_t jl = 0;
    FILE *jf = open_memstream(&jb, &jl);
    if (!jf) { PyErr_NoMemory(); goto end; }
    tool_result_station_tests = NULL;
    tool_write_result_json_xval(jf, r, p, &s->ws, identify ? &s->id : NULL, 1, NULL, NULL);
    fclose(jf);
    json = PyUnicode_DecodeUTF8(jb, (Py_ssize_t)jl, "replace");
    free(jb);
    if (!json) goto end;
  }
end:;
  PyObject *msg = capture_end(&c);
  if (!msg || PyErr_Occurred()) { Py_XDECREF(msg); Py_XDECREF(json); free(resid);  return NULL; }
  if (status) {
    out = Py_BuildValue("{s:i,s:N}", "status", status, "messages", msg);
    free(resid);
    
    return out;
  }
  const int n = r->num_points;
  acal_real *user = malloc(sizeof(acal_real) * (size_t)(12 * (n ? n : 1)));
  if (!user) { Py_DECREF(msg); Py_DECREF(json); free(resid);  return PyErr_NoMemory(); }
  acal_real *ucov = user + 3 * n;
  for (int i = 0; i < n; i++) { /* the frame the points are fixed in; their covariance with the hand-eye's share (eq. 28) */
    acal_point_user_frame(p, NULL, r, i, user + 3 * i, NULL);
    if (dropped || !r->has_covariance || acal_point_user_frame(p, &s->ws, r, i, user + 3 * i, ucov + 9 * i) != ACAL_OK)
      for (int m = 0; m < 9; m++) ucov[9 * i + m] = NAN;
  }
  acal_real cam[ACAL_NUM_CAMERA];
  for (int k = 0; k < ACAL_NUM_CAMERA; k++) cam[k] = *acal_camera_param(&r->camera, k);
  PyObject *rejected = PyList_New(0), *targets = PyList_New(0);
  for (int k = 0; rejected && k < p->num_obs; k++)
    if (acal_obs_rejected(&s->ws, k)) {
      PyObject *e = Py_BuildValue("(ii)", p->obs[k].station, p->obs[k].point);
      if (!e || PyList_Append(rejected, e)) Py_CLEAR(rejected);
      Py_XDECREF(e);
    }
#if ACAL_MAX_TARGETS
  for (int k = 0; targets && k < r->num_targets && k < ACAL_MAX_TARGETS; k++) {
    acal_real R[9], t[3], C[36];
    if (!r->target[k].used || acal_target_user_frame(p, NULL, r, k, R, t, NULL) != ACAL_OK) continue;
    if (!r->has_covariance || acal_target_user_frame(p, &s->ws, r, k, R, t, C) != ACAL_OK)
      for (int m = 0; m < 36; m++) C[m] = NAN;
    PyObject *e = Py_BuildValue("{s:i,s:s,s:N,s:N,s:d,s:d,s:i,s:N}", "id", k, "name", p->targets[k].name, "R", doubles(R, 9), "t",
                                doubles(t, 3), "scale", (double)r->target[k].scale, "sigma_scale",
                                r->target_scale_free ? (double)r->sigma_target[k][6] : 0.0, "scale_estimated",
                                (int)r->target_scale_free, "covariance", doubles(C, 36));
    if (!e || PyList_Append(targets, e)) Py_CLEAR(targets);
    Py_XDECREF(e);
  }
#endif
  PyObject *ident = identify ? identification_dict(&s->id) : new_none();
  if (rejected && targets && ident)
    out = Py_BuildValue("{s:i,s:N,s:N,s:s,s:s,s:i,s:s,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:N,s:i,s:N,s:N,s:N,s:N,s:i,s:i,s:i,s:i,s:N,s:d}",
                        "status", 0, "messages", msg, "json", json, "model", acal_model_name(r->model), "lens",
                        acal_lens_name((acal_lens)r->camera.lens), "residual", r->camera.residual, "mount",
                        acal_mount_name(p->mount), "camera", doubles(cam, ACAL_NUM_CAMERA), "sigma_camera",
                        doubles(r->sigma_camera, ACAL_NUM_CAMERA), "R", doubles(r->R_cg, 9), "t", doubles(r->t_cg, 3), "rpy",
                        doubles(r->rpy, 3), "sigma_rpy", doubles(r->sigma_rpy, 3), "sigma_t", doubles(r->sigma_t, 3), "X",
                        doubles(&r->X[0][0], 3 * n), "sigma_X", doubles(&r->sigma_X[0][0], 3 * n), "cov_X",
                        doubles(&r->cov_X[0][0], 9 * n), "points", doubles(user, 3 * n), "cov_points", doubles(ucov, 9 * n),
                        "cov_global", doubles(r->cov_global, ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL), "has_covariance",
                        r->has_covariance, "summary", summary_dict(r), "identification", ident, "rejected", rejected,
                        "targets", targets, "width", (int)p->width, "height", (int)p->height, "observations",
                        (int)p->num_obs, "dropped", dropped, "residuals", doubles(resid, 6 * n_resid), "seconds", seconds);
  else { Py_XDECREF(msg); Py_XDECREF(json); Py_XDECREF(rejected); Py_XDECREF(targets); Py_XDECREF(ident); }
  free(user);
  free(resid);
  
  return out;
}

/* The library's defaults of the options calibrate() passes. */
static PyObject *py_default_options(PyObject *self, PyObject *args) {
  (void)self; (void)args;
  acal_options o;
  acal_options_default(&o);
  return Py_BuildValue("{s:d,s:d,s:i,s:d,s:d}", "loss_width", (double)o.loss_width, "w_critical", (double)o.w_critical,
                       "max_iterations", o.max_iterations, "translation_max_deg", (double)o.translation_max_deg,
                       "max_condition", (double)o.max_condition);
}

static PyMethodDef methods[] = {
  {"default_options", py_default_options, METH_NOARGS, "The library's option defaults."},
  {"limits", py_limits, METH_NOARGS, "The compile-time limits."},
  {"statuses", py_statuses, METH_NOARGS, "[(name, text)] by status number."},
  {"params", py_params, METH_NOARGS, "The global parameters' table."},
  {"model_parse", py_model_parse, METH_VARARGS, "(lens, model) numbers of names, -1 for an unknown one."},
  {"model_names", py_model_names, METH_VARARGS, "The models of a lens."},
  {"lens_full_model", py_lens_full_model, METH_VARARGS, "The lens's largest model."},
  {"read_session", py_read_session, METH_VARARGS, "Read a session file."},
  {"problem_info", py_problem_info, METH_VARARGS, "A problem's arrays."},
  {"build_problem", py_build_problem, METH_VARARGS, "A problem from arrays."},
  {"write_session", py_write_session, METH_VARARGS, "Write a session file."},
  {"read_poses", py_read_poses, METH_VARARGS, "Read a robot pose file."},
  {"check_result", py_check_result, METH_VARARGS, "Check a result JSON with the tools' reader."},
  {"calibrate", py_calibrate, METH_VARARGS, "Calibrate."},
  {NULL, NULL, 0, NULL}};
static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "activecal._core", "activecal's C library and file formats.", -1,
                                    methods, NULL, NULL, NULL, NULL};
PyMODINIT_FUNC PyInit__core(void) {
  acal_py_err = stderr;
  return PyModule_Create(&module);
}
