/* SPDX-License-Identifier: Apache-2.0 */
/* Calibration data and the session-file reader (docs/formats.md). */
#include "acal/problem.h"
#include "acal/geometry.h"
#include "acal_math.h"
#include "text.h"
#include <string.h>

acal_status acal_problem_init(acal_problem *p, uint32_t abi) {
  if (!p) return ACAL_ERR_ARGUMENT;
  if (abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  p->abi = abi;
  p->mount = ACAL_MOUNT_EYE_IN_HAND;
  p->width = p->height = 0;
  p->num_stations = p->num_points = p->num_obs = 0;
  p->finished = 0;
  p->line_no = 0;
  p->header_seen = 0;
  p->mount_seen = 0;
  for (int j = 0; j < ACAL_MAX_STATIONS; j++) p->stations[j].has_pose = p->stations[j].is_motion = 0;
  memset(p->seen, 0, sizeof p->seen);
#if ACAL_MAX_TARGETS
  p->num_targets = 0;
  memset(p->targets, 0, sizeof p->targets);
  memset(p->point_target, 0, sizeof p->point_target);
#endif
  return ACAL_OK;
}

int acal_problem_pixel_inside(const acal_problem *p, acal_real u, acal_real v) {
  /* the pixels cover [-0.5, width - 0.5] (origin at the centre of the top-left
   * one); half a pixel more for a blob cut by the edge, whose centre a
   * detector may report a little outside */
  return u >= R_C(-1) && u <= (acal_real)p->width && v >= R_C(-1) && v <= (acal_real)p->height;
}

/* The first observation outside the image, or -1 (none, or no size yet):
 * the image size given after observations (acal_problem_add_obs() checks
 * those given after it; the size is set through acal_problem_set_image()). */
static int32_t obs_outside(const acal_problem *p) {
  if (p->width <= 0 || p->height <= 0) return -1;
  for (int32_t k = 0; k < p->num_obs; k++)
    if (!acal_problem_pixel_inside(p, p->obs[k].u, p->obs[k].v)) return k;
  return -1;
}

acal_status acal_problem_set_image(acal_problem *p, int32_t w, int32_t h) {
  if (!p) return ACAL_ERR_ARGUMENT;
  if (w <= 0 || h <= 0 || w > 65535 || h > 65535) return ACAL_ERR_NO_IMAGE;
  int32_t w0 = p->width, h0 = p->height;
  p->width = w; p->height = h;
  if (obs_outside(p) >= 0) { p->width = w0; p->height = h0; return ACAL_ERR_OBS_OUTSIDE; }
  p->finished = 0;
  return ACAL_OK;
}

acal_status acal_problem_set_mount(acal_problem *p, int32_t mount) {
  if (!p || (mount != ACAL_MOUNT_EYE_IN_HAND && mount != ACAL_MOUNT_EYE_TO_HAND)) return ACAL_ERR_ARGUMENT;
  if (mount == p->mount) return ACAL_OK;
  /* the stored motions were made for the other mount */
  for (int j = 0; j < p->num_stations; j++)
    if (p->stations[j].is_motion) return ACAL_ERR_STATE;
  p->mount = mount;
  p->finished = 0;
  return ACAL_OK;
}

static int finite3(const acal_real *a, int n) {
  for (int k = 0; k < n; k++) if (!acal_isfinite(a[k])) return 0;
  return 1;
}

acal_status acal_problem_add_pose_matrix(acal_problem *p, int32_t j, const acal_real R[9], const acal_real t[3]) {
  if (!p || !R || !t) return ACAL_ERR_ARGUMENT;
  if (j < 0 || j >= ACAL_MAX_STATIONS) return ACAL_ERR_LIMIT;
  if (!finite3(R, 9) || !finite3(t, 3)) return ACAL_ERR_NUMBER;
  acal_real RtR[9];
  acal_mat3_tmul(R, R, RtR);
  for (int k = 0; k < 9; k++)
    if (R_FABS(RtR[k] - ((k % 4 == 0) ? R_C(1) : R_C(0))) > R_C(1e-3)) return ACAL_ERR_ROTATION_MATRIX;
  if (acal_mat3_det(R) < 0) return ACAL_ERR_ROTATION_MATRIX;
  acal_station *s = &p->stations[j];
  if (s->has_pose) return ACAL_ERR_DUPLICATE;
  acal_pose_copy(R, t, s->R_g0j, s->t_g0j);
  if (acal_rot_orthonormalize(s->R_g0j) != 0) return ACAL_ERR_ROTATION_MATRIX;
  s->has_pose = 1;
  s->is_motion = 0;
  if (j + 1 > p->num_stations) p->num_stations = j + 1;
  p->finished = 0;
  return ACAL_OK;
}

acal_status acal_problem_add_pose(acal_problem *p, int32_t j, const acal_real t[3], const acal_real q[4]) {
  if (!p || !t || !q) return ACAL_ERR_ARGUMENT;
  if (!finite3(q, 4)) return ACAL_ERR_NUMBER;
  acal_real R[9];
  if (acal_quat_rotation(q, R)) return ACAL_ERR_QUATERNION;
  return acal_problem_add_pose_matrix(p, j, R, t);
}

int acal_quat_rotation(const acal_real q[4], acal_real R[9]) {
  acal_real n = R_SQRT(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  /* renormalise small deviations, reject large ones */
  if (!(R_FABS(n - 1) <= R_C(1e-3))) return -1;
  acal_real qn[4] = {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
  acal_rot_from_quat(qn, R);
  return 0;
}

acal_status acal_problem_add_obs(acal_problem *p, int32_t j, int32_t i, acal_real u, acal_real v) {
  if (!p) return ACAL_ERR_ARGUMENT;
  if (j < 0 || j >= ACAL_MAX_STATIONS || i < 0 || i >= ACAL_MAX_POINTS) return ACAL_ERR_LIMIT;
  if (!acal_isfinite(u) || !acal_isfinite(v)) return ACAL_ERR_NUMBER;
  if (p->width > 0 && p->height > 0 && !acal_problem_pixel_inside(p, u, v)) return ACAL_ERR_OBS_OUTSIDE;
  size_t bit = (size_t)j * ACAL_MAX_POINTS + (size_t)i;
  if (p->seen[bit / 8] & (1u << (bit % 8))) return ACAL_ERR_DUPLICATE;
  if (p->num_obs >= ACAL_MAX_OBS) return ACAL_ERR_LIMIT;
  p->seen[bit / 8] |= (uint8_t)(1u << (bit % 8));
  acal_obs *o = &p->obs[p->num_obs++];
  o->u = u; o->v = v; o->station = (uint16_t)j; o->point = (uint16_t)i;
  if (j + 1 > p->num_stations) p->num_stations = j + 1;
  if (i + 1 > p->num_points) p->num_points = i + 1;
  p->finished = 0;
  return ACAL_OK;
}

#if ACAL_MAX_TARGETS
static int name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}

acal_status acal_problem_add_target(acal_problem *p, int32_t k, const char *name, size_t len) {
  if (!p || !name) return ACAL_ERR_ARGUMENT;
  if (k < 0 || k >= ACAL_MAX_TARGETS) return ACAL_ERR_LIMIT;
  if (len == 0 || len >= ACAL_TARGET_NAME_MAX) return ACAL_ERR_SYNTAX;
  for (size_t c = 0; c < len; c++) if (!name_char(name[c])) return ACAL_ERR_SYNTAX;
  acal_target *t = &p->targets[k];
  if (t->declared) return ACAL_ERR_DUPLICATE;
  memcpy(t->name, name, len);
  t->name[len] = 0;
  t->declared = 1;
  if (k + 1 > p->num_targets) p->num_targets = k + 1;
  p->finished = 0;
  return ACAL_OK;
}

acal_status acal_problem_add_target_point(acal_problem *p, int32_t k, int32_t i, const acal_real x[3]) {
  if (!p || !x) return ACAL_ERR_ARGUMENT;
  if (k < 0 || k >= ACAL_MAX_TARGETS || i < 0 || i >= ACAL_MAX_POINTS) return ACAL_ERR_LIMIT;
  if (!finite3(x, 3)) return ACAL_ERR_NUMBER;
  if (!p->targets[k].declared) return ACAL_ERR_TARGET_UNDECLARED;
  if (p->point_target[i]) return ACAL_ERR_DUPLICATE;
  p->point_target[i] = (uint8_t)(k + 1);
  for (int a = 0; a < 3; a++) p->tpoint[i][a] = x[a];
  p->finished = 0;
  return ACAL_OK;
}
#else
acal_status acal_problem_add_target(acal_problem *p, int32_t k, const char *name, size_t len) {
  (void)p; (void)k; (void)name; (void)len;
  return ACAL_ERR_NOT_BUILT;
}
acal_status acal_problem_add_target_point(acal_problem *p, int32_t k, int32_t i, const acal_real x[3]) {
  (void)p; (void)k; (void)i; (void)x;
  return ACAL_ERR_NOT_BUILT;
}
#endif

acal_status acal_problem_finish(acal_problem *p) {
  if (!p) return ACAL_ERR_ARGUMENT;
  if (p->abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  if (p->width <= 0 || p->height <= 0) return ACAL_ERR_NO_IMAGE;
  if (p->num_obs == 0) return ACAL_ERR_EMPTY;
  for (int k = 0; k < p->num_obs; k++)
    if (!p->stations[p->obs[k].station].has_pose) return ACAL_ERR_NO_POSE;
  acal_station *s0 = &p->stations[0];
  if (!s0->has_pose) return ACAL_ERR_NO_POSE;
  if (!s0->is_motion) {
    acal_pose_copy(s0->R_g0j, s0->t_g0j, p->R_bg0, p->t_bg0);
  }
  for (int j = 0; j < p->num_stations; j++) {
    acal_station *s = &p->stations[j];
    if (!s->has_pose || s->is_motion) continue;
    acal_real R[9], t[3];
    if (p->mount == ACAL_MOUNT_EYE_TO_HAND) {
      /* dual motion inv(T'_j) T'_0 with T' = inv(T_bg): T_bg_j inv(T_bg_0) */
      acal_real u[3];
      acal_mat3_mul_bt(s->R_g0j, p->R_bg0, R);
      acal_mat3_vec(R, p->t_bg0, u);
      acal_vec3_sub(s->t_g0j, u, t);
    } else {
      acal_motion_from_poses(p->R_bg0, p->t_bg0, s->R_g0j, s->t_g0j, R, t);
    }
    acal_pose_copy(R, t, s->R_g0j, s->t_g0j);
    s->is_motion = 1;
  }
  p->finished = 1;
  return ACAL_OK;
}

acal_status acal_problem_pose(const acal_problem *p, int32_t j, acal_real R[9], acal_real t[3]) {
  if (!p || !R || !t || j < 0 || j >= ACAL_MAX_STATIONS) return ACAL_ERR_ARGUMENT;
  const acal_station *s = &p->stations[j];
  if (!s->has_pose) return ACAL_ERR_NO_POSE;
  if (!s->is_motion) {
    acal_pose_copy(s->R_g0j, s->t_g0j, R, t);
    return ACAL_OK;
  }
  acal_real u[3];
  if (p->mount == ACAL_MOUNT_EYE_TO_HAND) { /* T_bg_j = H' T_bg_0 */
    acal_mat3_mul(s->R_g0j, p->R_bg0, R);
    acal_mat3_vec(s->R_g0j, p->t_bg0, u);
    acal_vec3_add(u, s->t_g0j, t);
    return ACAL_OK;
  }
  /* T_bg_j = T_bg_0 inv(H_g0j) = (R0 H^T, t0 - R0 H^T t_H) */
  acal_mat3_mul_bt(p->R_bg0, s->R_g0j, R);
  acal_mat3_vec(R, s->t_g0j, u);
  acal_vec3_sub(p->t_bg0, u, t);
  return ACAL_OK;
}

/* ---- session reader ---- */

acal_status acal_session_line(acal_problem *p, const char *line, size_t len) {
  if (!p || (!line && len)) return ACAL_ERR_ARGUMENT;
  p->line_no++;
  const char *f[ACAL_TEXT_MAX_FIELDS];
  size_t fl[ACAL_TEXT_MAX_FIELDS];
  int n = acal_text_split(line, len, f, fl);
  if (n < 0) return ACAL_ERR_SYNTAX;
  if (n == 0) return ACAL_OK;
  if (!p->header_seen) {
    if (n == 2 && acal_text_is(f[0], fl[0], "acal-session") && acal_text_is(f[1], fl[1], "1")) {
      p->header_seen = 1;
      return ACAL_OK;
    }
    return ACAL_ERR_HEADER;
  }
  if (acal_text_is(f[0], fl[0], "acal-session")) return ACAL_ERR_HEADER;
  if (acal_text_is(f[0], fl[0], "image")) {
    int32_t w, h;
    if (n != 3) return ACAL_ERR_SYNTAX;
    if (acal_text_index(f[1], fl[1], &w) || acal_text_index(f[2], fl[2], &h)) return ACAL_ERR_NUMBER;
    if (p->width > 0) return ACAL_ERR_DUPLICATE;
    return acal_problem_set_image(p, w, h);
  }
  if (acal_text_is(f[0], fl[0], "pose")) {
    int32_t j;
    acal_real v[7];
    if (n != 9) return ACAL_ERR_SYNTAX;
    if (acal_text_index(f[1], fl[1], &j)) return ACAL_ERR_NUMBER;
    for (int k = 0; k < 7; k++)
      if (acal_parse_real(f[2 + k], fl[2 + k], &v[k])) return ACAL_ERR_NUMBER;
    return acal_problem_add_pose(p, j, v, v + 3);
  }
  if (acal_text_is(f[0], fl[0], "obs")) {
    int32_t j, i;
    acal_real u, v;
    if (n != 5) return ACAL_ERR_SYNTAX;
    if (acal_text_index(f[1], fl[1], &j) || acal_text_index(f[2], fl[2], &i)) return ACAL_ERR_NUMBER;
    if (acal_parse_real(f[3], fl[3], &u) || acal_parse_real(f[4], fl[4], &v)) return ACAL_ERR_NUMBER;
    return acal_problem_add_obs(p, j, i, u, v);
  }
  if (acal_text_is(f[0], fl[0], "mount")) {
    if (n != 2) return ACAL_ERR_SYNTAX;
    int32_t m = ACAL_MOUNT_LAST;
    while (m >= 0 && !acal_text_is(f[1], fl[1], acal_mount_name(m))) m--;
    if (m < 0) return ACAL_ERR_SYNTAX;
    if (p->mount_seen) return ACAL_ERR_DUPLICATE;
    p->mount_seen = 1;
    return acal_problem_set_mount(p, m);
  }
#if ACAL_MAX_TARGETS /* else an unknown line kind */
  if (acal_text_is(f[0], fl[0], "target")) {
    int32_t k;
    if (n != 3) return ACAL_ERR_SYNTAX;
    if (acal_text_index(f[1], fl[1], &k)) return ACAL_ERR_NUMBER;
    return acal_problem_add_target(p, k, f[2], fl[2]);
  }
  if (acal_text_is(f[0], fl[0], "tpoint")) {
    int32_t k, i;
    acal_real x[3];
    if (n != 6) return ACAL_ERR_SYNTAX;
    if (acal_text_index(f[1], fl[1], &k) || acal_text_index(f[2], fl[2], &i)) return ACAL_ERR_NUMBER;
    for (int a = 0; a < 3; a++)
      if (acal_parse_real(f[3 + a], fl[3 + a], &x[a])) return ACAL_ERR_NUMBER;
    return acal_problem_add_target_point(p, k, i, x);
  }
#endif
  if (fl[0] >= 2 && f[0][0] == 'x' && f[0][1] == '-') return ACAL_OK; /* vendor extension */
  return ACAL_ERR_UNKNOWN_LINE;
}
