/* SPDX-License-Identifier: Apache-2.0 */
/* Motion planning (Sec. III-B, IV-A-5); the algorithm is in docs/planning.md.
 * All geometry is in the robot base frame; the initial calibration gives the
 * camera at station 0 (T_bc0 = T_bg0 H_cg) and the points.  Eye-to-hand is
 * planned in the dual problem's frames (poses inv(T_bg), acal_mount), where
 * "the camera moves around the points" is the gripper moving the points in
 * front of the fixed camera; only the box limit needs the real flange. */
#include "acal/plan.h"
#include "acal/geometry.h"
#include "acal_math.h"
#include "plan_candidates.h"
#include "text.h"
#include <string.h>

#define DEG (ACAL_PI / 180)

void acal_plan_limits_default(acal_plan_limits *lim, const acal_problem *p, const acal_result *initial) {
  acal_real zbar = 0;
  for (int i = 0; i < initial->num_points; i++) zbar += initial->X[i][2];
  zbar = initial->num_points ? zbar / (acal_real)initial->num_points : 1;
  for (int k = 0; k < 3; k++) {
    lim->box_min[k] = p->t_bg0[k] - 200;
    lim->box_max[k] = p->t_bg0[k] + 200;
  }
  lim->max_tilt_deg = 20;
  lim->min_depth = R_C(0.75) * zbar;
  lim->max_depth = R_C(1.25) * zbar;
  lim->margin_px = 20;
  /* the most the paper allows: on its cell (two points), M2's 2.3 px of
   * tangential distortion under 0.46 px of noise is identified in 91% of the
   * runs with 3 levels, 97% with 4 and 99.5% with 5 (docs/planning.md) */
  lim->depth_levels = 5;
  lim->grid = 0;
  lim->min_points_per_level = 25;
  lim->gamma_max_deg = 15;
  lim->gamma_step_deg = 5;
  lim->alpha_step_deg = 45;
  lim->tilt_corners = 0;
  lim->min_separation_px = 0;
  if (p->mount == ACAL_MOUNT_EYE_TO_HAND) {
    /* a fixed camera far from small points: turning the gripper about them
     * is cheap and is what fixes camera -> base (docs/planning.md) */
    lim->max_tilt_deg = 40;
    lim->gamma_max_deg = 40;
    lim->gamma_step_deg = 10;
    lim->min_points_per_level = 150;
  }
}

typedef struct {
  const acal_problem *p;
  const acal_result *r;
  const acal_plan_limits *lim;
  acal_real Rbc0[9], tbc0[3];  /* camera at station 0 in the base frame */
  acal_real Cb[3];             /* the points' centroid, base frame */
  acal_plan_visit visit;       /* called with each candidate the limits allow */
  void *ctx;
  int32_t *skipped;            /* candidates the limits drop */
  acal_real R0[9], t0[3];      /* station 0's pose: T_bg0, or inv(T_bg0) for eye-to-hand */
  int to_hand;
} planner;

static void point_base(const planner *pl, int i, acal_real Pb[3]) {
  acal_mat3_vec_add(pl->Rbc0, pl->r->X[i], pl->tbc0, Pb);
}

/* The ideal image of point i for a camera at (R, t); 0 if behind it. */
static int image_of(const planner *pl, int i, const acal_real Rbc[9], const acal_real tbc[3], acal_real *u, acal_real *v) {
  const acal_camera *c = &pl->r->camera;
  acal_real Pb[3], d[3], q[3];
  point_base(pl, i, Pb);
  acal_vec3_sub(Pb, tbc, d);
  acal_mat3_tvec(Rbc, d, q);
  if (!(q[2] > 0)) return 0;
  *u = c->u0 + c->fx * q[0] / q[2];
  *v = c->v0 + c->fy * q[1] / q[2];
  return 1;
}

/* Are all points in front of and inside the image (with the margin) for a
 * camera at (R, t)?  Ideal projection: the distortion is small at the margin. */
static int in_view(const planner *pl, const acal_real Rbc[9], const acal_real tbc[3]) {
  acal_real m = pl->lim->margin_px, w = (acal_real)pl->p->width - 1, h = (acal_real)pl->p->height - 1;
  const acal_real sep2 = pl->lim->min_separation_px * pl->lim->min_separation_px;
  for (int i = 0; i < pl->r->num_points; i++) {
    acal_real u, v;
    if (!image_of(pl, i, Rbc, tbc, &u, &v)) return 0;
    if (u < m || v < m || u > w - m || v > h - m) return 0;
    for (int k = 0; k < i && sep2 > 0; k++) {
      acal_real uk, vk;
      if (!image_of(pl, k, Rbc, tbc, &uk, &vk)) return 0; /* in front: checked at k's turn */
      if ((u - uk) * (u - uk) + (v - vk) * (v - vk) < sep2) return 0;
    }
  }
  return 1;
}

/* Offer the station whose camera is at (Rbc, tbc), if the limits allow it. */
static acal_status add_camera(planner *pl, const acal_real Rbc[9], const acal_real tbc[3], int kind, int level) {
  acal_plan_station s;
  acal_real Rbg[9], tbg[3], d[9];
  acal_mat3_mul_bt(Rbc, pl->r->R_cg, Rbg); /* T_bg = T_bc inv(H_cg) */
  acal_mat3_vec(Rbg, pl->r->t_cg, tbg);
  acal_vec3_sub(tbc, tbg, tbg);
  int ok = in_view(pl, Rbc, tbc);
  /* the rotation from station 0 has the same angle in the dual frames */
  acal_mat3_tmul(pl->R0, Rbg, d);
  if (pl->to_hand) { /* the real flange pose T_bg = inv(T') */
    acal_real Ri[9], ti[3];
    acal_pose_invert(Rbg, tbg, Ri, ti);
    acal_pose_copy(Ri, ti, Rbg, tbg);
  }
  for (int k = 0; k < 3; k++) ok = ok && tbg[k] >= pl->lim->box_min[k] && tbg[k] <= pl->lim->box_max[k];
  ok = ok && acal_rot_angle(d) <= pl->lim->max_tilt_deg * DEG + R_C(1e-6);
  if (!ok) { (*pl->skipped)++; return ACAL_OK; }
  acal_pose_copy(Rbg, tbg, s.R_bg, s.t_bg);
  s.kind = (uint8_t)kind;
  s.level = (uint8_t)level;
  return pl->visit(pl->ctx, &s);
}

/* The camera turned from station 0's orientation by angle about axis (camera
 * coordinates), with the centroid at (x, y, d) in its frame ((0, 0, d):
 * looking at it). */
static acal_status add_rotated_at(planner *pl, const acal_real axis[3], acal_real angle, acal_real x, acal_real y,
                                  acal_real d, int level) {
  acal_real ab[3], Rr[9], Rbc[9], tbc[3], zd[3] = {x, y, d};
  acal_mat3_vec(pl->Rbc0, axis, ab);
  for (int k = 0; k < 3; k++) ab[k] *= angle;
  acal_rot_from_axis_angle(ab, Rr);
  acal_mat3_mul(Rr, pl->Rbc0, Rbc);
  acal_mat3_vec(Rbc, zd, tbc);
  acal_vec3_sub(pl->Cb, tbc, tbc);
  return add_camera(pl, Rbc, tbc, ACAL_PLAN_ROTATION, level);
}

static acal_status add_rotated(planner *pl, const acal_real axis[3], acal_real angle, acal_real d, int level) {
  return add_rotated_at(pl, axis, angle, 0, 0, d, level);
}

/* The limits' grid size g and tilt and azimuth counts, or why they are refused. */
static acal_status plan_sizes(const acal_problem *p, const acal_result *r, const acal_plan_limits *lim, int *gp,
                              int *ngamp, int *nalpp) {
  if (!p || !r || !lim || !p->finished || r->num_points < 1) return ACAL_ERR_ARGUMENT;
  if (lim->depth_levels < 1 || lim->depth_levels > 5 || !(lim->min_depth > 0) || !(lim->max_depth >= lim->min_depth) ||
      !(lim->gamma_step_deg > 0) || !(lim->alpha_step_deg > 0) || !(lim->gamma_max_deg >= 0) || lim->grid < 0 ||
      !(lim->margin_px >= 0) || lim->min_points_per_level < 1)
    return ACAL_ERR_ARGUMENT;
  const int N = r->num_points;
  /* g x g translations per level: a grid of 1 has no spacing (divides by
   * g - 1), and no level may need more stations than a plan holds; the
   * counts are bounded before they become ints */
  int g = lim->grid;
  if (g == 0) { g = 2; while ((int64_t)g * g * N < lim->min_points_per_level && g * g <= ACAL_MAX_STATIONS) g++; }
  if (g == 1 || (int64_t)g * g > ACAL_MAX_STATIONS) return ACAL_ERR_PLAN_GRID;
  acal_real ngam_r = lim->gamma_max_deg / lim->gamma_step_deg, nalp_r = 360 / lim->alpha_step_deg;
  if (!(nalp_r <= (acal_real)ACAL_MAX_STATIONS) || !(ngam_r * (nalp_r + 1) <= (acal_real)ACAL_MAX_STATIONS))
    return ACAL_ERR_PLAN_STEP;
  *gp = g;
  *ngamp = (int)(ngam_r + R_C(1e-6));
  *nalpp = (int)(nalp_r - R_C(1e-6)) + 1;
  return ACAL_OK;
}

acal_status acal_plan_candidates(const acal_problem *p, const acal_result *r, const acal_plan_limits *lim,
                                 acal_plan_visit visit, void *ctx, int32_t *skipped) {
  int g, ngam, nalp;
  if (!visit || !skipped) return ACAL_ERR_ARGUMENT;
  acal_status st0 = plan_sizes(p, r, lim, &g, &ngam, &nalp);
  if (st0) return st0;
  const int N = r->num_points;
  planner pl = {p, r, lim, {0}, {0}, {0}, visit, ctx, skipped, {0}, {0}, p->mount == ACAL_MOUNT_EYE_TO_HAND};
  acal_pose_copy(p->R_bg0, p->t_bg0, pl.R0, pl.t0);
  if (pl.to_hand) acal_pose_invert(p->R_bg0, p->t_bg0, pl.R0, pl.t0);
  acal_mat3_mul(pl.R0, r->R_cg, pl.Rbc0);
  acal_mat3_vec_add(pl.R0, r->t_cg, pl.t0, pl.tbc0);
  acal_real Xc[3] = {0, 0, 0}; /* centroid in <c0> */
  for (int i = 0; i < N; i++) for (int k = 0; k < 3; k++) Xc[k] += r->X[i][k] / (acal_real)N;
  acal_mat3_vec_add(pl.Rbc0, Xc, pl.tbc0, pl.Cb);
  *skipped = 0;
  const acal_camera *c = &r->camera;
  /* one pixel inside the margin, so that the grid's outer stations pass in_view() */
  acal_real m = lim->margin_px + 1, w = (acal_real)p->width - 1, h = (acal_real)p->height - 1;
  for (int l = 0; l < lim->depth_levels; l++) {
    acal_real d = lim->depth_levels == 1 ? lim->min_depth
                  : lim->min_depth + (lim->max_depth - lim->min_depth) * (acal_real)l / (acal_real)(lim->depth_levels - 1);
    /* translations: the centroid's camera coordinates (x, y, d) for which every
     * point stays inside the margins, on a g x g grid over that range */
    acal_real xlo = -R_HUGE, xhi = R_HUGE, ylo = -R_HUGE, yhi = R_HUGE;
    for (int i = 0; i < N; i++) {
      acal_real q[3] = {r->X[i][0] - Xc[0], r->X[i][1] - Xc[1], r->X[i][2] - Xc[2]};
      acal_real z = d + q[2];
      if (!(z > 0)) { xlo = R_HUGE; break; }
      acal_real a = (m - c->u0) * z / c->fx - q[0], b = (w - m - c->u0) * z / c->fx - q[0];
      acal_real e = (m - c->v0) * z / c->fy - q[1], f = (h - m - c->v0) * z / c->fy - q[1];
      if (a > xlo) xlo = a;
      if (b < xhi) xhi = b;
      if (e > ylo) ylo = e;
      if (f < yhi) yhi = f;
    }
    if (xlo <= xhi && ylo <= yhi) {
      for (int a = 0; a < g; a++)
        for (int b = 0; b < g; b++) {
          acal_real x = xlo + (xhi - xlo) * (acal_real)b / (acal_real)(g - 1);
          acal_real y = ylo + (yhi - ylo) * (acal_real)a / (acal_real)(g - 1);
          acal_real cc[3] = {x, y, d}, tbc[3];
          acal_mat3_vec(pl.Rbc0, cc, tbc);
          acal_vec3_sub(pl.Cb, tbc, tbc);
          acal_status st = add_camera(&pl, pl.Rbc0, tbc, ACAL_PLAN_TRANSLATION, l);
          if (st) return st;
        }
    } else {
      *skipped += g * g;
    }
    /* rotations: on the sphere of radius d around the centroid, looking at it;
     * tilt gamma about the axis at azimuth alpha in the image plane */
    for (int ig = 1; ig <= ngam; ig++)
      for (int ia = 0; ia < nalp; ia++) {
        acal_real gam = lim->gamma_step_deg * (acal_real)ig * DEG, alp = lim->alpha_step_deg * (acal_real)ia * DEG;
        acal_real axis[3] = {R_COS(alp), R_SIN(alp), 0};
        acal_status st = add_rotated(&pl, axis, gam, d, l);
        if (st) return st;
        if (!lim->tilt_corners) continue;
        if (!(xlo <= xhi && ylo <= yhi)) { *skipped += 4; continue; }
        for (int q = 0; q < 4; q++) { /* the corners of the translations' range */
          st = add_rotated_at(&pl, axis, gam, (q & 1) ? xhi : xlo, (q & 2) ? yhi : ylo, d, l);
          if (st) return st;
        }
      }
    /* rolls about the line of sight through the centroid: the rotations
     * above all have axes in the image plane, and a roll is what makes the
     * components of t_cg across the optical axis visible */
    for (int k = -2; k <= 2; k++) {
      acal_real axis[3] = {0, 0, 1};
      acal_status st = k ? add_rotated(&pl, axis, lim->max_tilt_deg * (acal_real)k / 2 * DEG, d, l) : ACAL_OK;
      if (st) return st;
    }
  }
  return ACAL_OK;
}

void acal_plan_begin(const acal_problem *p, acal_plan *plan) {
  plan->width = p->width;
  plan->height = p->height;
  plan->num_stations = 0;
  plan->skipped = 0;
  /* station 0 stays the reference */
  acal_plan_station *s0 = &plan->st[plan->num_stations++];
  acal_pose_copy(p->R_bg0, p->t_bg0, s0->R_bg, s0->t_bg);
  s0->kind = ACAL_PLAN_REFERENCE;
  s0->level = 0;
}

static acal_status append(void *ctx, const acal_plan_station *s) {
  acal_plan *plan = ctx;
  if (plan->num_stations >= ACAL_MAX_STATIONS) return ACAL_ERR_LIMIT;
  plan->st[plan->num_stations++] = *s;
  return ACAL_OK;
}

static acal_status count(void *ctx, const acal_plan_station *s) {
  (void)s;
  ++*(int32_t *)ctx;
  return ACAL_OK;
}

acal_status acal_plan_motions(const acal_problem *p, const acal_result *r, const acal_plan_limits *lim,
                              acal_plan *plan) {
  if (!plan) return ACAL_ERR_ARGUMENT;
  /* counted first, so that a refused plan is left as it was */
  int32_t n = 1, skipped = 0; /* station 0, the reference */
  acal_status st = acal_plan_candidates(p, r, lim, count, &n, &skipped);
  if (st) return st;
  if (n > ACAL_MAX_STATIONS) return ACAL_ERR_PLAN_SIZE;
  acal_plan_begin(p, plan);
  st = acal_plan_candidates(p, r, lim, append, plan, &skipped);
  plan->skipped = skipped;
  return st;
}

/* ---- plan file ---- */

void acal_plan_init(acal_plan *plan) {
  plan->width = plan->height = 0;
  plan->num_stations = plan->skipped = 0;
  plan->header_seen = plan->line_no = 0;
}

acal_status acal_plan_line(acal_plan *plan, const char *line, size_t len) {
  if (!plan || (!line && len)) return ACAL_ERR_ARGUMENT;
  plan->line_no++;
  const char *f[ACAL_TEXT_MAX_FIELDS];
  size_t fl[ACAL_TEXT_MAX_FIELDS];
  int n = acal_text_split(line, len, f, fl);
  if (n < 0) return ACAL_ERR_SYNTAX;
  if (n == 0) return ACAL_OK;
  if (!plan->header_seen) {
    if (n == 2 && acal_text_is(f[0], fl[0], "acal-plan") && acal_text_is(f[1], fl[1], "1")) {
      plan->header_seen = 1;
      return ACAL_OK;
    }
    return ACAL_ERR_HEADER;
  }
  if (acal_text_is(f[0], fl[0], "image")) {
    int32_t w, h;
    if (n != 3) return ACAL_ERR_SYNTAX;
    if (acal_text_index(f[1], fl[1], &w) || acal_text_index(f[2], fl[2], &h)) return ACAL_ERR_NUMBER;
    if (plan->width > 0) return ACAL_ERR_DUPLICATE;
    if (w <= 0 || h <= 0 || w > 65535 || h > 65535) return ACAL_ERR_NO_IMAGE;
    plan->width = w; plan->height = h;
    return ACAL_OK;
  }
  if (acal_text_is(f[0], fl[0], "station")) {
    int32_t j, level;
    acal_real v[7];
    if (n != 11) return ACAL_ERR_SYNTAX;
    if (acal_text_index(f[1], fl[1], &j) || acal_text_index(f[3], fl[3], &level) || level > 255) return ACAL_ERR_NUMBER;
    int kind = acal_text_is(f[2], fl[2], "reference") ? ACAL_PLAN_REFERENCE
               : acal_text_is(f[2], fl[2], "translation") ? ACAL_PLAN_TRANSLATION
               : acal_text_is(f[2], fl[2], "rotation") ? ACAL_PLAN_ROTATION : -1;
    if (kind < 0) return ACAL_ERR_SYNTAX;
    for (int k = 0; k < 7; k++)
      if (acal_parse_real(f[4 + k], fl[4 + k], &v[k])) return ACAL_ERR_NUMBER;
    if (j != plan->num_stations) return ACAL_ERR_DUPLICATE; /* stations in order 0, 1, 2, ... */
    if (j >= ACAL_MAX_STATIONS) return ACAL_ERR_LIMIT;
    if ((j == 0) != (kind == ACAL_PLAN_REFERENCE)) return ACAL_ERR_SYNTAX;
    acal_plan_station *s = &plan->st[plan->num_stations];
    if (acal_quat_rotation(v + 3, s->R_bg)) return ACAL_ERR_QUATERNION;
    plan->num_stations++;
    for (int k = 0; k < 3; k++) s->t_bg[k] = v[k];
    s->kind = (uint8_t)kind;
    s->level = (uint8_t)level;
    return ACAL_OK;
  }
  if (fl[0] >= 2 && f[0][0] == 'x' && f[0][1] == '-') return ACAL_OK;
  return ACAL_ERR_UNKNOWN_LINE;
}
