/* SPDX-License-Identifier: Apache-2.0 */
/* Robot pose files (docs/formats.md, "Robot pose files"). */
#include "poses.h"
#include "common.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

/* labels: the fields' labels in field order; prefix: a word a line may start
 * with (UR's "p" of "p[x, ...]") */
static const struct { const char *name; pose_format f; int nfield; const char *labels, *prefix; } formats[] = {
  {"matrix", POSE_MATRIX, 16, "", ""},
  {"xyz-qwxyz", POSE_XYZ_QWXYZ, 7, "x y z qw qx qy qz", ""},
  {"xyz-qxyzw", POSE_XYZ_QXYZW, 7, "x y z qx qy qz qw", ""},
  {"ur", POSE_UR, 6, "x y z rx ry rz", "p"},
  {"kuka", POSE_KUKA, 6, "x y z a b c", ""},
  {"abb", POSE_ABB, 7, "x y z q1 q2 q3 q4", ""},
  {"fanuc", POSE_FANUC, 6, "x y z w p r", ""},
  {"ic-yaml", POSE_IC_YAML, 7, "x y z qx qy qz qw", ""},
};
#define NFORMATS (int)(sizeof formats / sizeof formats[0])

int pose_format_parse(const char *name, pose_format *f) {
  for (int k = 0; k < NFORMATS; k++)
    if (!strcmp(name, formats[k].name)) { *f = formats[k].f; return 0; }
  return -1;
}

int pose_units_parse(const char *name, double *mm_per_unit) {
  if (!strcmp(name, "m")) *mm_per_unit = 1000;
  else if (!strcmp(name, "mm")) *mm_per_unit = 1;
  else return -1;
  return 0;
}

/* ---- rotations in double ---- */
static void rot_from_quat(const double q[4], double R[9]) {
  double w = q[0], x = q[1], y = q[2], z = q[3];
  R[0] = 1 - 2 * (y * y + z * z); R[1] = 2 * (x * y - w * z);     R[2] = 2 * (x * z + w * y);
  R[3] = 2 * (x * y + w * z);     R[4] = 1 - 2 * (x * x + z * z); R[5] = 2 * (y * z - w * x);
  R[6] = 2 * (x * z - w * y);     R[7] = 2 * (y * z + w * x);     R[8] = 1 - 2 * (x * x + y * y);
}

/* Shepperd's method: the largest of w, x, y, z first, for accuracy. */
static void rot_to_quat(const double R[9], double q[4]) {
  double tr = R[0] + R[4] + R[8], s;
  if (tr > R[0] && tr > R[4] && tr > R[8]) {
    s = 2 * sqrt(1 + tr);
    q[0] = s / 4; q[1] = (R[7] - R[5]) / s; q[2] = (R[2] - R[6]) / s; q[3] = (R[3] - R[1]) / s;
  } else if (R[0] >= R[4] && R[0] >= R[8]) {
    s = 2 * sqrt(1 + R[0] - R[4] - R[8]);
    q[0] = (R[7] - R[5]) / s; q[1] = s / 4; q[2] = (R[1] + R[3]) / s; q[3] = (R[2] + R[6]) / s;
  } else if (R[4] >= R[8]) {
    s = 2 * sqrt(1 + R[4] - R[0] - R[8]);
    q[0] = (R[2] - R[6]) / s; q[1] = (R[1] + R[3]) / s; q[2] = s / 4; q[3] = (R[5] + R[7]) / s;
  } else {
    s = 2 * sqrt(1 + R[8] - R[0] - R[4]);
    q[0] = (R[3] - R[1]) / s; q[1] = (R[2] + R[6]) / s; q[2] = (R[5] + R[7]) / s; q[3] = s / 4;
  }
}

/* R = Rz(a) Ry(b) Rx(c), radians (KUKA A B C; FANUC R P W). */
static void rot_from_zyx(double a, double b, double c, double R[9]) {
  double ca = cos(a), sa = sin(a), cb = cos(b), sb = sin(b), cc = cos(c), sc = sin(c);
  R[0] = ca * cb; R[1] = ca * sb * sc - sa * cc; R[2] = ca * sb * cc + sa * sc;
  R[3] = sa * cb; R[4] = sa * sb * sc + ca * cc; R[5] = sa * sb * cc - ca * sc;
  R[6] = -sb;     R[7] = cb * sc;                R[8] = cb * cc;
}

/* 0, or -1 if |w| overflows. */
static int rot_from_vector(const double w[3], double R[9]) {
  double th = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (!isfinite(th)) return -1;
  double h = th / 2, s = th > 1e-300 ? sin(h) / th : 0.5;
  double q[4] = {cos(h), w[0] * s, w[1] * s, w[2] * s};
  rot_from_quat(q, R);
  return 0;
}

/* ---- line tokens ---- */
static int is_sep(int c) { return isspace(c) || strchr(",;[](){}", c); }

/* The field of label tok (n bytes, optionally ending in ':' or '=') in
 * labels, or -1. */
static int label_field(const char *tok, size_t n, const char *labels) {
  while (n && (tok[n - 1] == ':' || tok[n - 1] == '=')) n--;
  int k = 0;
  for (const char *l = labels; *l; k++) {
    size_t m = strcspn(l, " ");
    if (m == n && !strncasecmp(l, tok, n)) return k;
    l += m; while (*l == ' ') l++;
  }
  return -1;
}

/* The next token of *p (NULL at the end of the line), *n its length. */
static char *next_token(char **p, size_t *n) {
  char *s = *p;
  while (*s && is_sep((unsigned char)*s)) s++;
  if (!*s) return NULL;
  char *e = s;
  while (*e && !is_sep((unsigned char)*e)) e++;
  *n = (size_t)(e - s); *p = e;
  return s;
}

/* The numbers of one line of format fmt into v (at most cap): their count, or
 * -1 with err set.  A line with labels of the format (KUKA's "X 1.5, Y ...")
 * is read by label, each once, in any order (its count is then the format's);
 * a line without, by position. */
static int line_numbers(char *s, pose_format fmt, double *v, int cap, char *err, size_t errlen) {
  const char *labels = formats[fmt].labels, *prefix = formats[fmt].prefix;
  char *h = strchr(s, '#'), *p, *t;
  if (h) *h = 0;
  size_t len;
  int labelled = 0, n = 0, pending = -1, seen[16] = {0};
  for (p = s; (t = next_token(&p, &len)) && !labelled;) labelled = label_field(t, len, labels) >= 0;
  p = s;
  for (int first = 1; (t = next_token(&p, &len)); first = 0) {
    int tok = (int)(len > 40 ? 40 : len); /* the token as quoted in err */
    if (first && *prefix && len == strlen(prefix) && !strncasecmp(t, prefix, len)) continue;
    char save = t[len], *end;
    t[len] = 0;
    errno = 0;
    double x = strtod(t, &end);
    t[len] = save;
    int k = end == t + len ? -2 : label_field(t, len, labels); /* -2: a number */
    if (k == -1) {
      if (labelled) snprintf(err, errlen, "'%.*s' is not a label of %s (%s)", tok, t, formats[fmt].name, labels);
      else snprintf(err, errlen, "field %d '%.*s' is not a number", n + 1, tok, t);
      return -1;
    }
    if (k >= 0) {
      if (pending >= 0) { snprintf(err, errlen, "label before '%.*s' has no value", tok, t); return -1; }
      if (seen[k]) { snprintf(err, errlen, "label '%.*s' given twice", tok, t); return -1; }
      seen[k] = 1; pending = k;
      continue;
    }
    if (!isfinite(x) || errno == ERANGE) {
      snprintf(err, errlen, "field %d '%.*s' is not a finite number", n + 1, tok, t); return -1;
    }
    if (labelled) {
      if (pending < 0) { snprintf(err, errlen, "value '%.*s' has no label (%s)", tok, t, labels); return -1; }
      v[pending] = x; pending = -1;
    } else if (n < cap) v[n] = x;
    n++;
  }
  if (!labelled) return n;
  if (pending >= 0) { snprintf(err, errlen, "the last label has no value"); return -1; }
  for (int k = 0; k < formats[fmt].nfield; k++)
    if (!seen[k]) {
      const char *l = labels;
      for (int i = 0; i < k; i++) { l += strcspn(l, " "); l += *l == ' '; }
      snprintf(err, errlen, "no '%.*s' (%s needs %s)", (int)strcspn(l, " "), l, formats[fmt].name, labels);
      return -1;
    }
  return n;
}

/* Normalise a quaternion given as w x y z: 0, or -1 (err) if not unit to 1e-3
 * (the session reader's rule). */
static int unit_quat(double q[4], const char *order, char *err, size_t errlen) {
  double nq = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(fabs(nq - 1) <= 1e-3)) {
    snprintf(err, errlen, "quaternion (%s) has norm %.6g, not 1: a wrong field order or not a quaternion?", order, nq);
    return -1;
  }
  for (int k = 0; k < 4; k++) q[k] /= nq;
  return 0;
}

/* v (n numbers) in format f into p; 0, or -1 with err. */
static int make_pose(pose_format f, const double *v, int n, double mm, tool_pose *p, char *err, size_t errlen) {
  int want = formats[f].nfield;
  double t0[3]; /* the position as given */
  if (f == POSE_MATRIX) {
    if (n != 16 && n != 12) { snprintf(err, errlen, "%d fields, matrix needs 16 (a row-major 4x4) or 12 (its top 3 rows)", n); return -1; }
    if (n == 16 && (fabs(v[12]) > 1e-9 || fabs(v[13]) > 1e-9 || fabs(v[14]) > 1e-9 || fabs(v[15] - 1) > 1e-9)) {
      snprintf(err, errlen, "bottom row %g %g %g %g is not 0 0 0 1: not a rigid transform", v[12], v[13], v[14], v[15]); return -1;
    }
    double R[9], e = 0;
    for (int r = 0; r < 3; r++) { for (int c = 0; c < 3; c++) R[3 * r + c] = v[4 * r + c]; t0[r] = v[4 * r + 3]; }
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) {
        double d = R[3 * a] * R[3 * b] + R[3 * a + 1] * R[3 * b + 1] + R[3 * a + 2] * R[3 * b + 2] - (a == b);
        if (fabs(d) > e) e = fabs(d);
      }
    double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) + R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (!(e <= 1e-3)) { snprintf(err, errlen, "rotation part is not orthonormal (largest |R R^T - I| entry %.3g > 1e-3)", e); return -1; }
    if (det < 0) { snprintf(err, errlen, "rotation part is a reflection (det %.6f)", det); return -1; }
    rot_to_quat(R, p->q);
    if (unit_quat(p->q, "from the matrix", err, errlen)) return -1;
  } else {
    if (n != want) {
      snprintf(err, errlen, "%d fields, %s needs %d (%s)", n, formats[f].name, want, formats[f].labels);
      return -1;
    }
    for (int k = 0; k < 3; k++) t0[k] = v[k];
    double R[9];
    const double d2r = 3.14159265358979323846 / 180;
    switch (f) {
    case POSE_XYZ_QWXYZ: case POSE_ABB:
      memcpy(p->q, v + 3, 4 * sizeof(double));
      if (unit_quat(p->q, f == POSE_ABB ? "q1 q2 q3 q4" : "qw qx qy qz", err, errlen)) return -1;
      break;
    case POSE_XYZ_QXYZW: case POSE_IC_YAML:
      p->q[0] = v[6]; p->q[1] = v[3]; p->q[2] = v[4]; p->q[3] = v[5];
      if (unit_quat(p->q, "qx qy qz qw", err, errlen)) return -1;
      break;
    case POSE_UR:
      if (rot_from_vector(v + 3, R)) { snprintf(err, errlen, "rotation vector %g %g %g: its norm is not finite", v[3], v[4], v[5]); return -1; }
      rot_to_quat(R, p->q);
      break;
    case POSE_KUKA: rot_from_zyx(v[3] * d2r, v[4] * d2r, v[5] * d2r, R); rot_to_quat(R, p->q); break;
    case POSE_FANUC: rot_from_zyx(v[5] * d2r, v[4] * d2r, v[3] * d2r, R); rot_to_quat(R, p->q); break;
    default: break;
    }
    double nq = sqrt(p->q[0] * p->q[0] + p->q[1] * p->q[1] + p->q[2] * p->q[2] + p->q[3] * p->q[3]);
    for (int k = 0; k < 4; k++) p->q[k] /= nq;
  }
  for (int k = 0; k < 3; k++)
    if (!isfinite(p->t[k] = t0[k] * mm)) { snprintf(err, errlen, "%c %g (%g mm a unit) is not a finite length in mm", 'x' + k, t0[k], mm); return -1; }
  for (int k = 0; k < 4; k++)
    if (!isfinite(p->q[k])) { snprintf(err, errlen, "the rotation is not finite"); return -1; }
  if (p->q[0] < 0)
    for (int k = 0; k < 4; k++) p->q[k] = -p->q[k];
  rot_from_quat(p->q, p->R);
  return 0;
}

static int push(tool_pose **out, int *n, int *cap) {
  if (*n == *cap) {
    int nc = *cap ? 2 * *cap : 64;
    tool_pose *np = realloc(*out, (size_t)nc * sizeof *np);
    if (!np) return -1;
    *out = np; *cap = nc;
  }
  memset(&(*out)[*n], 0, sizeof **out);
  return 0;
}

/* ---- ic-yaml: cal_data.yaml's "data:" list of {pose: FILE, image: FILE} ---- */
static char *join(const char *dir, const char *name) {
  size_t a = strlen(dir), b = strlen(name);
  char *s = malloc(a + b + 2);
  if (!s) return NULL;
  if (name[0] == '/' || !a) memcpy(s, name, b + 1);
  else { memcpy(s, dir, a); s[a] = '/'; memcpy(s + a + 1, name, b + 1); }
  return s;
}

/* Trim blanks and one pair of quotes in place. */
static char *trim(char *s) {
  while (isspace((unsigned char)*s)) s++;
  char *e = s + strlen(s);
  while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
  if (e - s >= 2 && (*s == '"' || *s == '\'') && e[-1] == *s) { e[-1] = 0; s++; }
  return s;
}

/* One station's yaml (x y z qx qy qz qw, metres as given). */
static int read_ic_pose(const char *path, double mm, tool_pose *p) {
  FILE *f = fopen(path, "r");
  if (!f) { fprintf(stderr, "%s: %s\n", path, strerror(errno)); return -1; }
  static const char *keys[7] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  double v[7];
  int have[7] = {0}, ln = 0, bad = 0;
  char *line = NULL;
  size_t cap = 0;
  long n, size = 0;
  while ((n = tool_read_line(f, &line, &cap, path, ln + 1)) >= 0) {
    ln++;
    /* a pose is 7 short lines: stop an endless file (a device) */
    if ((size += n) > TOOL_LINE_MAX) { fprintf(stderr, "%s: longer than %d bytes: not a pose (x y z qx qy qz qw)\n", path, TOOL_LINE_MAX); bad = 1; break; }
    char *h = strchr(line, '#');
    if (h) *h = 0;
    char *c = strchr(line, ':');
    if (!c) { if (*trim(line)) { fprintf(stderr, "%s:%d: not a 'key: value' line\n", path, ln); bad = 1; } continue; }
    *c = 0;
    char *k = trim(line), *val = trim(c + 1), *end;
    int i = 0;
    while (i < 7 && strcmp(k, keys[i])) i++;
    if (i == 7) { fprintf(stderr, "%s:%d: unknown key '%.40s' (a pose is x y z qx qy qz qw)\n", path, ln, k); bad = 1; continue; }
    if (have[i]) { fprintf(stderr, "%s:%d: '%s' given twice\n", path, ln, k); bad = 1; continue; }
    double x = strtod(val, &end);
    if (end == val || *end) { fprintf(stderr, "%s:%d: %s '%.40s' is not a number\n", path, ln, k, val); bad = 1; }
    else if (!isfinite(x)) { fprintf(stderr, "%s:%d: %s '%.40s' is not a finite number\n", path, ln, k, val); bad = 1; }
    else { v[i] = x; have[i] = 1; }
  }
  free(line);
  if (n == -2) bad = 1;
  else if (!bad && ferror(f)) { fprintf(stderr, "%s: read error\n", path); bad = 1; }
  fclose(f);
  for (int i = 0; i < 7 && !bad; i++)
    if (!have[i]) { fprintf(stderr, "%s: no '%s' (a pose needs x y z qx qy qz qw)\n", path, keys[i]); bad = 1; }
  if (bad) return -1;
  char err[256];
  if (make_pose(POSE_IC_YAML, v, 7, mm, p, err, sizeof err)) { fprintf(stderr, "%s: %s\n", path, err); return -1; }
  return 0;
}

static int read_ic_yaml(const char *arg, double mm, tool_pose **out) {
  struct stat sb;
  char *path = (stat(arg, &sb) == 0 && S_ISDIR(sb.st_mode)) ? join(arg, "cal_data.yaml") : strdup(arg);
  if (!path) return -1;
  char *dir = strdup(path), *sl = strrchr(dir, '/');
  if (sl) *sl = 0; else *dir = 0;
  FILE *f = fopen(path, "r");
  if (!f) { fprintf(stderr, "%s: %s\n", path, strerror(errno)); free(path); free(dir); return -1; }
  int n = 0, cap = 0, ln = 0, bad = 0, in_data = 0, entry_line = 0;
  char *pose = NULL, *image = NULL, *line = NULL;
  size_t lcap = 0;
  long rn;
  *out = NULL;
  /* an entry is complete at the next "- " item or the end of the list */
#define FLUSH() do { if (entry_line) { \
    if (!pose) { fprintf(stderr, "%s:%d: data entry without 'pose:'\n", path, entry_line); bad = 1; } \
    else if (push(out, &n, &cap)) bad = 1; \
    else { char *pp = join(dir, pose); tool_pose *t = &(*out)[n]; \
      if (!pp || read_ic_pose(pp, mm, t)) { fprintf(stderr, "%s:%d: bad pose file '%s' (above)\n", path, entry_line, pose); bad = 1; } \
      else { t->line = entry_line; t->image = image ? join(dir, image) : NULL; n++; } free(pp); } \
    free(pose); free(image); pose = image = NULL; entry_line = 0; } } while (0)
  while ((rn = tool_read_line(f, &line, &lcap, path, ln + 1)) >= 0) {
    ln++;
    char *h = strchr(line, '#');
    if (h) *h = 0;
    char *s = line;
    int indent = 0;
    while (*s == ' ') { s++; indent++; }
    if (!*trim(s)) continue;
    if (indent == 0 && *s != '-') { FLUSH(); in_data = !strncmp(s, "data:", 5); continue; }
    if (!in_data) continue;
    if (*s == '-') { FLUSH(); entry_line = ln; s++; }
    if (!entry_line) { fprintf(stderr, "%s:%d: expected a '- pose: FILE' entry under data:\n", path, ln); bad = 1; continue; }
    char *c = strchr(s, ':');
    if (!c) { fprintf(stderr, "%s:%d: not a 'key: value' line\n", path, ln); bad = 1; continue; }
    *c = 0;
    char *k = trim(s), *val = trim(c + 1);
    char **slot = !strcmp(k, "pose") ? &pose : !strcmp(k, "image") ? &image : NULL;
    if (!slot) continue;
    if (*slot) { fprintf(stderr, "%s:%d: '%s' given twice in one entry\n", path, ln, k); bad = 1; continue; }
    *slot = strdup(val);
  }
  if (rn == -2) bad = 1;
  else if (ferror(f)) { fprintf(stderr, "%s: read error\n", path); bad = 1; }
  FLUSH();
#undef FLUSH
  free(line);
  fclose(f);
  if (!bad && n == 0) { fprintf(stderr, "%s: no 'data:' list of poses\n", path); bad = 1; }
  free(path); free(dir);
  if (bad) { pose_free(*out, n); *out = NULL; return -1; }
  return n;
}

int pose_read(const char *path, pose_format fmt, double mm, tool_pose **out) {
  if (fmt == POSE_IC_YAML) return read_ic_yaml(path, mm, out);
  FILE *f = fopen(path, "r");
  *out = NULL;
  if (!f) { fprintf(stderr, "%s: %s\n", path, strerror(errno)); return -1; }
  int n = pose_read_stream(f, path, fmt, mm, out);
  fclose(f);
  return n;
}

int pose_read_stream(FILE *f, const char *path, pose_format fmt, double mm, tool_pose **out) {
  *out = NULL;
  if (fmt == POSE_IC_YAML) { fprintf(stderr, "%s: ic-yaml is read by its path\n", path); return -1; }
  int n = 0, cap = 0, ln = 0, bad = 0;
  char *line = NULL, err[256];
  size_t lcap = 0;
  long rn;
  while ((rn = tool_read_line(f, &line, &lcap, path, ln + 1)) >= 0) {
    ln++;
    double v[16];
    int k = line_numbers(line, fmt, v, 16, err, sizeof err);
    if (k == 0) continue; /* blank or comment */
    if (k > 16) snprintf(err, sizeof err, "%d fields, %s needs %d", k, formats[fmt].name, formats[fmt].nfield);
    if (k < 0 || k > 16 || push(out, &n, &cap) || make_pose(fmt, v, k, mm, &(*out)[n], err, sizeof err)) {
      fprintf(stderr, "%s:%d: %s\n", path, ln, err);
      bad = 1;
      continue;
    }
    (*out)[n++].line = ln;
  }
  free(line);
  if (rn == -2) bad = 1;
  else if (ferror(f)) { fprintf(stderr, "%s: read error\n", path); bad = 1; }
  if (!bad && n == 0) { fprintf(stderr, "%s: no poses in the file\n", path); bad = 1; }
  if (bad) { pose_free(*out, n); *out = NULL; return -1; }
  return n;
}

void pose_free(tool_pose *p, int n) {
  if (!p) return;
  for (int k = 0; k < n; k++) free(p[k].image);
  free(p);
}

int pose_check_units(FILE *f, const char *prog, const tool_pose *p, int n, const char *units) {
  double span = 0;
  for (int a = 0; a < n; a++)
    for (int b = a + 1; b < n; b++) {
      double d = sqrt(pow(p[a].t[0] - p[b].t[0], 2) + pow(p[a].t[1] - p[b].t[1], 2) + pow(p[a].t[2] - p[b].t[2], 2));
      if (d > span) span = d;
    }
  if (n >= 2 && span < 5) {
    fprintf(f, "%s: warning: the robot moves only %.3g mm over all %d poses (read with --units %s): "
            "positions in metres read as millimetres? (try --units m)\n", prog, span, n, units);
    return 1;
  }
  if (span > 50000) {
    fprintf(f, "%s: warning: the robot moves %.3g m over the poses (read with --units %s): "
            "positions in millimetres read as metres? (try --units mm)\n", prog, span / 1000, units);
    return 1;
  }
  return 0;
}

void pose_write_line(FILE *f, int j, const tool_pose *p) {
  fprintf(f, "pose %d %.10f %.10f %.10f %.15f %.15f %.15f %.15f\n", j, p->t[0], p->t[1], p->t[2], p->q[0], p->q[1],
          p->q[2], p->q[3]);
}
