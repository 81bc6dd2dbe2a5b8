/* SPDX-License-Identifier: Apache-2.0 */
/* The mistakes users make, in words: units, implausible fits, failed
 * calibrations, weak parameters, rare points. */
#include "common.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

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
  int board;                  /* a target in the solve: the hand-eye's rotation comes from rotated views, not translations */
  double span_mm[3];          /* ascending */
  double max_rotation_deg, axis_spread_deg;
  double coverage, edge_coverage;
  double depth_min, depth_max; /* mm; 0 if unknown */
} recording_figures;

static void recording_figures_of(const acal_problem *p, const acal_result *r, recording_figures *g) {
  memset(g, 0, sizeof *g);
  g->board = r->num_targets > 0;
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
  } else if (pi->kind == ACAL_PARAM_ROTATION && !g->board) {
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

uint32_t tool_motion_advice(const acal_problem *p, const acal_result *r, char advice[ACAL_NUM_GLOBAL][TOOL_ADVICE_MAX]) {
  recording_figures g;
  if (p) recording_figures_of(p, r, &g); /* once for every weak global */
  uint32_t noisy = 0;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    if (!(r->summary.weak & (1u << k))) { advice[k][0] = 0; continue; }
    if (!p) { snprintf(advice[k], TOOL_ADVICE_MAX, "%s", acal_param_motion_hint(k)); continue; }
    int lacks = motion_advice(&g, k, advice[k], TOOL_ADVICE_MAX);
    if (!lacks && (double)r->summary.inflation[k] <= TOOL_NOISE_LIMITED_INFLATION) noisy |= 1u << k;
  }
  return noisy;
}

void tool_print_weak(FILE *f, const acal_problem *p, const acal_result *r) {
  char advice[ACAL_NUM_GLOBAL][TOOL_ADVICE_MAX];
  const uint32_t noisy = tool_motion_advice(p, r, advice);
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    if (!(r->summary.weak & (1u << k))) continue;
    if (noisy & (1u << k))
      fprintf(f, "note: %s: 1 sigma moves the image corner by %.2f px; the motions determine it (variance inflation %.3g), "
              "the noise limits it: more stations of the same kind, or less noise\n", acal_param_name(k),
              (double)r->summary.sigma_effect_px[k], (double)r->summary.inflation[k]);
    else
      fprintf(f, "warning: %s is weakly determined by these motions: 1 sigma moves the image corner by %.2f px"
              " (variance inflation %.3g); add %s\n", acal_param_name(k), (double)r->summary.sigma_effect_px[k],
              (double)r->summary.inflation[k], advice[k]);
  }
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
  memset(q.point_target, 0, sizeof q.point_target); /* a target's points keep their place on it */
  for (int i = 0; i < p->num_points; i++)
    if (newid[i] >= 0) {
      q.point_target[newid[i]] = p->point_target[i];
      memcpy(q.tpoint[newid[i]], p->tpoint[i], sizeof q.tpoint[0]);
    }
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
