/* SPDX-License-Identifier: Apache-2.0 */
/* The result JSON read back, strictly (docs/formats.md): a small JSON
 * reader and the result's parts. */
#include "common.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

int tool_transform_param(int a) { return a < 3 ? ACAL_P_T1 + a : ACAL_P_W1 + a - 3; }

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

/* A required integer in lo..hi. */
static int jint(const jctx *c, const jv *parent, const jv *v, const char *path, long lo, long hi, int *out) {
  acal_real x;
  if (!v) return jbad(c, parent, path, "missing");
  if (jnumber(v, &x) || x != floor(x) || x < lo || x > hi) return jbad(c, v, path, "not an integer in %ld..%ld", lo, hi);
  *out = (int)x;
  return 0;
}

/* An object's keys are among names (NULL-terminated). */
static int jkeys(const jctx *c, const jv *o, const char *path, const char *const *names) {
  for (int k = 0; k < o->count; k++) {
    int m = 0;
    while (names[m] && strcmp(names[m], o->keys[k])) m++;
    if (!names[m]) return jbad(c, o->items[k], path, "unknown key \"%s\"", o->keys[k]);
  }
  return 0;
}

/* "cross_validation" (docs/formats.md): every key known, every value checked. */
static int read_xval(const jctx *c, const jv *x, tool_result_file *info) {
  static const char *const keys[] = {"folds", "obs", "rms_px", "p95_px", "rms_mm", "p95_mm", "per_station", "failed_folds",
                                     "dropped_points", "unpredicted_obs", "unpredicted_points", NULL};
  static const char *const station_keys[] = {"station", "fold", "obs", "rms_px", "p95_px", "rms_mm", NULL};
  static const char *const failed_keys[] = {"fold", "error", NULL};
  static const char *const figures[] = {"rms_px", "p95_px", "rms_mm", "p95_mm"};
  char path[96];
  int folds, n;
  acal_real fig = 0;
  if (x->type != 'o') return jbad(c, x, "cross_validation", "not an object");
  if (jkeys(c, x, "cross_validation", keys) ||
      jint(c, x, jget(x, "folds"), "cross_validation.folds", 2, ACAL_MAX_STATIONS, &folds) ||
      jint(c, x, jget(x, "obs"), "cross_validation.obs", 0, ACAL_MAX_OBS, &n) ||
      jint(c, x, jget(x, "unpredicted_obs"), "cross_validation.unpredicted_obs", 0, ACAL_MAX_OBS, &n)) return -1;
  for (int k = 0; k < 4; k++) { /* null: no fold predicted anything */
    snprintf(path, sizeof path, "cross_validation.%s", figures[k]);
    const jv *v = jget(x, figures[k]);
    if (!v) return jbad(c, x, path, "missing");
    if (jsigma(c, v, path, &fig) < 0) return -1;
    if (k == 0) info->xval_rms_px = v->type == 'z' ? NAN : (double)fig;
  }
  const jv *ps = jget(x, "per_station");
  if (!ps || ps->type != 'a') return jbad(c, ps ? ps : x, "cross_validation.per_station", ps ? "not an array" : "missing");
  for (int k = 0; k < ps->count; k++) {
    const jv *e = ps->items[k];
    snprintf(path, sizeof path, "cross_validation.per_station[%d]", k);
    if (e->type != 'o') return jbad(c, e, path, "not an object");
    if (jkeys(c, e, path, station_keys)) return -1;
    snprintf(path, sizeof path, "cross_validation.per_station[%d].station", k);
    if (jint(c, e, jget(e, "station"), path, 0, ACAL_MAX_STATIONS - 1, &n)) return -1;
    snprintf(path, sizeof path, "cross_validation.per_station[%d].fold", k);
    if (jint(c, e, jget(e, "fold"), path, 0, folds - 1, &n)) return -1;
    snprintf(path, sizeof path, "cross_validation.per_station[%d].obs", k);
    if (jint(c, e, jget(e, "obs"), path, 1, ACAL_MAX_OBS, &n)) return -1;
    for (int f = 0; f < 3; f++) {
      snprintf(path, sizeof path, "cross_validation.per_station[%d].%s", k, figures[f]);
      const jv *v = jget(e, figures[f]);
      if (!v) return jbad(c, e, path, "missing");
      if (jsigma(c, v, path, &fig) != 1) return jbad(c, v, path, "not a number >= 0");
    }
  }
  const jv *ff = jget(x, "failed_folds");
  if (!ff || ff->type != 'a') return jbad(c, ff ? ff : x, "cross_validation.failed_folds", ff ? "not an array" : "missing");
  for (int k = 0; k < ff->count; k++) {
    const jv *e = ff->items[k], *why = jget(e, "error");
    snprintf(path, sizeof path, "cross_validation.failed_folds[%d]", k);
    if (e->type != 'o') return jbad(c, e, path, "not an object");
    if (jkeys(c, e, path, failed_keys)) return -1;
    snprintf(path, sizeof path, "cross_validation.failed_folds[%d].fold", k);
    if (jint(c, e, jget(e, "fold"), path, 0, folds - 1, &n)) return -1;
    snprintf(path, sizeof path, "cross_validation.failed_folds[%d].error", k);
    if (!why || why->type != 's') return jbad(c, why ? why : e, path, why ? "not a string" : "missing");
  }
  const jv *dp = jget(x, "dropped_points");
  if (!dp || dp->type != 'a' || dp->count != folds)
    return jbad(c, dp ? dp : x, "cross_validation.dropped_points", dp ? "not an array of a count per fold" : "missing");
  for (int k = 0; k < dp->count; k++) {
    snprintf(path, sizeof path, "cross_validation.dropped_points[%d]", k);
    if (jint(c, dp, dp->items[k], path, 0, ACAL_MAX_POINTS, &n)) return -1;
  }
  const jv *up = jget(x, "unpredicted_points");
  if (!up || up->type != 'a') return jbad(c, up ? up : x, "cross_validation.unpredicted_points", up ? "not an array" : "missing");
  for (int k = 0; k < up->count; k++) {
    snprintf(path, sizeof path, "cross_validation.unpredicted_points[%d]", k);
    if (jint(c, up, up->items[k], path, 0, ACAL_MAX_POINTS - 1, &n)) return -1;
  }
  info->xval_folds = folds;
  return 0;
}

/* "station_tests" and "rejected_stations" (docs/formats.md): every key
 * known, every value checked; a cause exactly where a station fails. */
static int read_station_tests(const jctx *c, const jv *root) {
  static const char *const keys[] = {"station", "mm", "deg", "chi2", "critical", "fails", "cause", NULL};
  static const char *const figures[] = {"mm", "deg", "chi2", "critical"};
  char path[64];
  int n;
  acal_real fig = 0;
  const jv *x = jget(root, "station_tests"), *rj = jget(root, "rejected_stations");
  if (x) {
    if (x->type != 'a') return jbad(c, x, "station_tests", "not an array");
    for (int k = 0; k < x->count; k++) {
      const jv *e = x->items[k], *fails, *cause;
      snprintf(path, sizeof path, "station_tests[%d]", k);
      if (e->type != 'o') return jbad(c, e, path, "not an object");
      if (jkeys(c, e, path, keys)) return -1;
      snprintf(path, sizeof path, "station_tests[%d].station", k);
      if (jint(c, e, jget(e, "station"), path, 0, ACAL_MAX_STATIONS - 1, &n)) return -1;
      for (int f = 0; f < 4; f++) {
        const jv *v = jget(e, figures[f]);
        snprintf(path, sizeof path, "station_tests[%d].%s", k, figures[f]);
        if (!v) return jbad(c, e, path, "missing");
        if (jsigma(c, v, path, &fig) < 0) return -1;
      }
      fails = jget(e, "fails");
      cause = jget(e, "cause");
      snprintf(path, sizeof path, "station_tests[%d].fails", k);
      if (!fails || fails->type != 'b') return jbad(c, fails ? fails : e, path, fails ? "not true or false" : "missing");
      snprintf(path, sizeof path, "station_tests[%d].cause", k);
      if (fails->num && (!cause || cause->type != 's')) return jbad(c, cause ? cause : e, path, cause ? "not a string" : "missing for a failing station");
      if (!fails->num && cause) return jbad(c, cause, path, "given for a station that passes");
    }
  }
  if (rj) {
    if (rj->type != 'a') return jbad(c, rj, "rejected_stations", "not an array");
    for (int k = 0; k < rj->count; k++) {
      snprintf(path, sizeof path, "rejected_stations[%d]", k);
      if (jint(c, rj, rj->items[k], path, 0, ACAL_MAX_STATIONS - 1, &n)) return -1;
    }
  }
  return 0;
}

/* "robot_model" and "station_corrections" (docs/formats.md): every key
 * known, every value checked. */
static int read_robot_model(const jctx *c, const jv *root) {
  static const char *const keys[] = {"station", "mm", "deg", "t_mm", "w_deg", NULL};
  static const char *const model_keys[] = {"noise", "iterations", "rounds", "objective", NULL};
  char path[64];
  int n;
  acal_real v[3];
  const jv *x = jget(root, "station_corrections"), *rm = jget(root, "robot_model");
  if (rm) {
    const jv *noise = rm->type == 'o' ? jget(rm, "noise") : NULL;
    if (rm->type != 'o') return jbad(c, rm, "robot_model", "not an object");
    if (jkeys(c, rm, "robot_model", model_keys)) return -1;
    if (!noise || noise->type != 's' || (strcmp(noise->str, "estimated") && strcmp(noise->str, "given")))
      return jbad(c, noise ? noise : rm, "robot_model.noise", "not \"estimated\" or \"given\"");
    if (jint(c, rm, jget(rm, "iterations"), "robot_model.iterations", 0, 1000000, &n) ||
        jint(c, rm, jget(rm, "rounds"), "robot_model.rounds", 1, 1000000, &n) ||
        jreal(c, rm, jget(rm, "objective"), "robot_model.objective", v)) return -1;
  }
  if (!x) return 0;
  if (x->type != 'a') return jbad(c, x, "station_corrections", "not an array");
  for (int k = 0; k < x->count; k++) {
    const jv *e = x->items[k];
    snprintf(path, sizeof path, "station_corrections[%d]", k);
    if (e->type != 'o') return jbad(c, e, path, "not an object");
    if (jkeys(c, e, path, keys)) return -1;
    snprintf(path, sizeof path, "station_corrections[%d].station", k);
    if (jint(c, e, jget(e, "station"), path, 0, ACAL_MAX_STATIONS - 1, &n)) return -1;
    for (int f = 0; f < 2; f++) {
      snprintf(path, sizeof path, "station_corrections[%d].%s", k, f ? "deg" : "mm");
      const jv *s = jget(e, f ? "deg" : "mm");
      if (!s) return jbad(c, e, path, "missing");
      if (jsigma(c, s, path, v) < 0) return -1;
      snprintf(path, sizeof path, "station_corrections[%d].%s", k, f ? "w_deg" : "t_mm");
      if (jvec(c, e, jget(e, f ? "w_deg" : "t_mm"), path, 3, v, 0)) return -1;
    }
  }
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
  const jv *xv = jget(root, "cross_validation");
  if (xv && read_xval(c, xv, info)) return -1;
  if (read_station_tests(c, root)) return -1;
  if (read_robot_model(c, root)) return -1;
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
