/* SPDX-License-Identifier: Apache-2.0 */
/* Start from rotated stations: for recordings without pure translations
 * (the idea of Andreff, Horaud, Espiau, "Robot hand-eye calibration using
 * structure-from-motion", IJRR 2001; the design is the project's).
 *
 * 1. Reference: the station that shares 8 or more points with the most
 *    stations; the start uses up to ACAL_MAX_START_STATIONS of those that
 *    are rotated against it by 2 deg or more.
 * 2. Per station, one image-to-image model against the reference, fitted
 *    by RANSAC in pixels (so it does not depend on the focal length): a
 *    homography when it explains the correspondences (planar scenes: every
 *    board), else the fundamental matrix (8-point).
 * 3. Focal length f (principal point at the image centre): for a trial f,
 *    the model gives the camera's motion candidates (homography
 *    decomposition, Ma, Soatto, Kosecka, Sastry 2004, Thm. 5.19; or the
 *    essential matrix K^T F K), filtered by cheirality.  Rotation angles are
 *    invariant under the hand-eye conjugation, so angle(R_c) = angle(R_g) at
 *    the right f: the median over stations of the smallest difference is
 *    minimised on a log grid (0.3 to 3 image widths, 60 values) and three
 *    shrinking grids of 21 around the best.
 * 4. Hand-eye rotation by consensus: the rotation vectors of two stations
 *    fix R_cg (axis(R_g) = R_cg axis(R_c), Kabsch); station
 *    pairs and their candidates are tried, the stations with a candidate
 *    within 3 deg of R_cg^T R_g R_cg counted, the best refitted on them.
 * 5. t_cg linear from (R_g - I) t_cg - s_j R_cg t_c = -t_g with one scale
 *    per station (eliminated), then the points by linear triangulation and
 *    a few alternations of t_cg and the points (the same algebraic error).
 * Beside steps 3-4, an affine route for views with little perspective (a
 * static camera far from a small object, where the two-view rotations drown
 * in the noise): the rotations of all stations at once by the affine
 * factorization of the points they all see (Tomasi, Kanade 1992), made
 * metric under scaled orthography and corrected for perspective by the
 * depths (Christy, Horaud 1996); R_cg by Kabsch, f by the image residual of
 * steps 5-6.  The start whose images fit better is kept.
 * The refinement with distortion follows in acal_calibrate().
 * This file is the driver (steps 1 to 4); the two-view models are in
 * start_twoview.c, the affine route in start_affine.c, steps 5 and 6 in
 * start_handeye.c.
 */
#include "acal/stages.h"
#include "acal/geometry.h"
#include "acal_math.h"
#include "linalg.h"
#include "start.h"
#include "start_rotated.h"
#include <string.h>

#if ACAL_ROTATED_START
#define DEG (ACAL_PI / 180)

static int common_points(const acal_problem *p, int a, int b) {
  int n = 0;
  for (int i = 0; i < p->num_points; i++) n += seen(p, a, i) & seen(p, b, i);
  return n;
}

static acal_real median(acal_real *v, int n) {
  for (int a = 1; a < n; a++) { /* insertion sort, n <= ACAL_MAX_START_STATIONS */
    acal_real x = v[a];
    int b = a - 1;
    while (b >= 0 && v[b] > x) { v[b + 1] = v[b]; b--; }
    v[b + 1] = x;
  }
  return n % 2 ? v[n / 2] : R_C(0.5) * (v[n / 2 - 1] + v[n / 2]);
}

/* The focal-length criterion: median over stations of the smallest
 * |angle(R_c) - angle(R_g)| over the candidates (rad). */
static acal_real criterion(acal_start_work *w, const intr *k) {
  acal_real e[ACAL_MAX_START_STATIONS];
  int n = 0;
  for (int a = 0; a < w->num; a++) {
    acal_start_station *s = &w->st[a];
    acal_start_candidates(k, s);
    acal_real ag = acal_vec3_norm(s->robot_w), best = R_HUGE;
    for (int c = 0; c < s->ncand; c++) {
      acal_real d = R_FABS(acal_rot_angle(s->cand_R[c]) - ag);
      if (d < best) best = d;
    }
    e[n++] = best < R_HUGE ? best : ACAL_PI;
  }
  return n ? median(e, n) : R_HUGE;
}

/* The criterion as the focal search's cost. */
static acal_real angle_cost(const void *ctx, acal_start_work *w, const intr *K) {
  (void)ctx;
  return criterion(w, K);
}

/* Stations with a candidate within thr of R_cg's prediction; sets chosen. */
static int agreement(acal_start_work *w, const acal_real Rcg[9], acal_real thr, acal_real *sum) {
  int n = 0;
  *sum = 0;
  for (int a = 0; a < w->num; a++) {
    acal_start_station *s = &w->st[a];
    acal_real Rg[9], best = R_HUGE;
    acal_rot_from_axis_angle(s->robot_w, Rg);
    s->chosen = -1;
    for (int c = 0; c < s->ncand; c++) {
      acal_real d = acal_start_hand_eye_misfit(Rcg, Rg, s->cand_R[c]);
      if (d < best) { best = d; s->chosen = c; }
    }
    if (best <= thr) { n++; *sum += best; } else s->chosen = -1;
  }
  return n;
}

/* Fit R_cg to the chosen candidates of the agreeing stations. */
static int refit_rotation(acal_start_work *w, acal_real Rcg[9]) {
  acal_real a[ACAL_MAX_START_STATIONS][3], b[ACAL_MAX_START_STATIONS][3];
  int n = 0;
  for (int k = 0; k < w->num; k++) {
    const acal_start_station *s = &w->st[k];
    if (s->chosen < 0) continue;
    acal_rot_to_axis_angle(s->cand_R[s->chosen], a[n]);
    memcpy(b[n], s->robot_w, sizeof b[n]);
    n++;
  }
  return n >= 2 ? acal_start_kabsch((const acal_real(*)[3])a, (const acal_real(*)[3])b, n, Rcg) : -1;
}

static void gather_pair(const acal_problem *p, acal_start_work *w, int ref, int j, int *n) {
  for (int i = 0; i < p->num_points; i++) w->has[i] = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    if (o->station != ref && o->station != j) continue;
    int side = o->station == ref ? 0 : 1;
    w->corr[o->point][2 * side] = o->u;
    w->corr[o->point][2 * side + 1] = o->v;
    w->has[o->point] |= (uint8_t)(1 << side);
  }
  *n = 0;
  for (int i = 0; i < p->num_points; i++)
    if (w->has[i] == 3) w->ids[(*n)++] = (uint16_t)i;
}

/* Steps 4 to 6 at the focal length K->f: R_cg, t_cg, the points. */
static acal_status finish(const acal_problem *p, acal_start_work *w, const intr *K, int ref, acal_result *res,
                          acal_summary *sm, acal_real misfit) {
  for (int a = 0; a < w->num; a++) acal_start_candidates(K, &w->st[a]);

  /* 4. the hand-eye rotation by consensus over station pairs */
  /* 3 deg, or more where the camera rotations are noisier (the median angle
   * misfit at f says how noisy) */
  const acal_real athr = misfit * 2 > 3 * DEG ? misfit * 2 : 3 * DEG;
  acal_real Rbest[9], bsum = 0;
  int bn = -1;
  int tries = 4 * w->num * (w->num - 1) < 150 ? 4 * w->num * (w->num - 1) : 150; /* random pairs */
  for (int t = 0; t < tries; t++) {
    int a = rng_below(w, w->num), b = rng_below(w, w->num);
    if (a == b) continue;
    const acal_start_station *sa = &w->st[a], *sb = &w->st[b];
    acal_real cr[3];
    acal_vec3_cross(sa->robot_w, sb->robot_w, cr);
    if (acal_vec3_norm(cr) < R_SIN(10 * DEG) * acal_vec3_norm(sa->robot_w) * acal_vec3_norm(sb->robot_w)) continue;
    for (int ca = 0; ca < sa->ncand; ca++)
      for (int cbi = 0; cbi < sb->ncand; cbi++) {
        acal_real va[2][3], vb[2][3], Rh[9], sum;
        acal_rot_to_axis_angle(sa->cand_R[ca], va[0]);
        acal_rot_to_axis_angle(sb->cand_R[cbi], va[1]);
        memcpy(vb[0], sa->robot_w, sizeof vb[0]);
        memcpy(vb[1], sb->robot_w, sizeof vb[1]);
        if (acal_start_kabsch((const acal_real(*)[3])va, (const acal_real(*)[3])vb, 2, Rh)) continue;
        int n = agreement(w, Rh, athr, &sum);
        if (n > bn || (n == bn && sum < bsum)) { bn = n; bsum = sum; acal_mat3_copy(Rh, Rbest); }
      }
  }
  if (bn < 2) { sm->start_agreeing = bn > 0 ? bn : 0; return ACAL_ERR_START_INCONSISTENT; }
  for (int round = 0; round < 3; round++) {
    acal_real sum, Rn[9];
    agreement(w, Rbest, athr, &sum); /* sets each station's chosen candidate */
    if (refit_rotation(w, Rn)) break;
    acal_mat3_copy(Rn, Rbest);
  }
  bn = agreement(w, Rbest, athr, &bsum);
  sm->start_agreeing = bn;
  if (bn < 2 || 5 * bn < 2 * w->num) return ACAL_ERR_START_INCONSISTENT;
  acal_mat3_copy(Rbest, res->R_cg);
  return acal_start_t_and_points(p, w, K, ref, res, NULL);
}

/* Step 3 and the rest from the two-view models: the focal length by the
 * angle criterion on [lo, hi] (K: the principal point), then steps 4-6. */
static acal_status two_view_start(const acal_problem *p, acal_start_work *w, intr K, acal_real lo, acal_real hi, int ref,
                                  acal_result *res, acal_summary *sm) {
  acal_real crit[COARSE], fb = lo, cb = R_HUGE;
  acal_real step = R_LOG(hi / lo) / (COARSE - 1);
  for (int g = 0; g < COARSE; g++) {
    K.f = lo * R_EXP(step * (acal_real)g);
    crit[g] = criterion(w, &K);
    if (crit[g] < cb) { cb = crit[g]; fb = K.f; }
  }
  /* the best rival: the smallest value outside a factor 1.5 around the best */
  acal_real rival = R_HUGE, frival = 0;
  for (int g = 0; g < COARSE; g++) {
    acal_real fg = lo * R_EXP(step * (acal_real)g);
    if (fg > fb / R_C(1.5) && fg < fb * R_C(1.5)) continue;
    int minimum = (g == 0 || crit[g] <= crit[g - 1]) && (g == COARSE - 1 || crit[g] <= crit[g + 1]);
    if (minimum && crit[g] < rival) { rival = crit[g]; frival = fg; }
  }
  acal_start_shrink_search(angle_cost, NULL, w, &K, step, &fb, &cb);
  sm->start_focal_px = fb;
  sm->start_focal_rival_px = frival;
  sm->start_angle_error_deg = cb / DEG;
  /* no focal length fits the angles: the correspondences are wrong (a flat
   * curve of a bad fit is no ambiguity) */
  if (!(cb < 5 * DEG)) return ACAL_ERR_START_INCONSISTENT;
  /* a rival minimum nearly as good: finish the start from both, keep the
   * one whose images fit better; ambiguous if they fit alike */
  K.f = fb;
  acal_status st = finish(p, w, &K, ref, res, sm, cb);
  if (rival < R_HUGE && rival <= R_C(1.5) * cb + R_C(0.1) * DEG) {
    acal_real c1 = R_HUGE, c2 = R_HUGE;
    if (st == ACAL_OK) acal_start_check_front(p, res, &c1);
    acal_summary keep = *sm;
    K.f = frival; /* into res too: the first is made again if it wins (no second result to hold) */
    acal_status st2 = finish(p, w, &K, ref, res, sm, cb);
    if (st2 == ACAL_OK) acal_start_check_front(p, res, &c2);
    if (!(c2 < R_HUGE) && !(c1 < R_HUGE)) return st;
    if (c1 < R_HUGE && c2 < R_HUGE && c1 <= R_C(1.02) * c2 && c2 <= R_C(1.02) * c1) return ACAL_ERR_START_FOCAL_AMBIGUOUS;
    if (c2 < c1) {
      sm->start_focal_px = frival;
      sm->start_focal_rival_px = fb;
      st = st2;
    } else {
      *sm = keep;
      K.f = fb;
      st = finish(p, w, &K, ref, res, sm, cb);
    }
  }
  return st;
}


acal_status acal_start_rotated(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res || !p->finished || !acal_model_name(o->model)) return ACAL_ERR_ARGUMENT;
  acal_summary *sm = &res->summary;
  memset(sm, 0, sizeof *sm);
  res->has_covariance = 0;
  acal_workspace_reset(ws);
  res->model = o->model;
  res->num_points = p->num_points;
  acal_start_work *w = &ws->start;
  w->rng = 0x5eed1234u ^ (uint32_t)p->num_obs;
  const int N = p->num_points, S = p->num_stations;
  {
    int32_t total[ACAL_MAX_POINTS];
    for (int i = 0; i < N; i++) total[i] = 0;
    for (int k = 0; k < p->num_obs; k++) total[p->obs[k].point]++;
    for (int i = 0; i < N; i++) if (total[i] < 2) return ACAL_ERR_POINT_SEEN_RARELY;
  }

  /* 1. the reference: most stations sharing MIN_COMMON points with it */
  int ref = -1, best = 0, most = 0;
  for (int r = 0; r < S; r++) {
    if (!p->stations[r].has_pose) continue;
    int n = 0;
    for (int j = 0; j < S; j++) {
      if (j == r || !p->stations[j].has_pose) continue;
      int c = common_points(p, r, j);
      if (c > most) most = c;
      if (c >= MIN_COMMON) n++;
    }
    if (n > best) { best = n; ref = r; }
  }
  sm->start_common_points = most;
  sm->start_pairs = best;
  if (ref < 0) return ACAL_ERR_START_FEW_COMMON_POINTS;
  sm->reference_station = ref;

  /* the (first ACAL_MAX_START_STATIONS) rotated stations that share enough points with it */
  w->num = 0;
  acal_real maxrot = 0;
  for (int j = 0; j < S; j++) {
    if (j == ref || !p->stations[j].has_pose || common_points(p, ref, j) < MIN_COMMON) continue;
    acal_real R[9], t[3], wv[3];
    acal_start_motion(p, ref, j, R, t);
    acal_rot_to_axis_angle(R, wv);
    acal_real ang = acal_vec3_norm(wv);
    if (ang > maxrot) maxrot = ang;
    if (ang < 2 * DEG || w->num == ACAL_MAX_START_STATIONS) continue; /* no rotation information, or full */
    acal_start_station *s = &w->st[w->num++];
    memset(s, 0, sizeof *s);
    s->station = j;
    memcpy(s->robot_w, wv, sizeof wv);
  }
  sm->start_rotation_deg = maxrot / DEG;
  if (w->num < 2 || maxrot < 5 * DEG) return ACAL_ERR_START_ROTATIONS_SMALL;
  { /* spread of the axes: the largest angle from the first station's (either sign) */
    acal_real sp = 0, *a0 = w->st[0].robot_w;
    for (int a = 1; a < w->num; a++) {
      acal_real cr[3], *aj = w->st[a].robot_w;
      acal_vec3_cross(a0, aj, cr);
      acal_real x = acal_vec3_norm(cr) / (acal_vec3_norm(a0) * acal_vec3_norm(aj));
      if (x > sp) sp = x;
    }
    sm->start_axis_spread_deg = R_ASIN(sp < 1 ? sp : 1) / DEG;
    if (sm->start_axis_spread_deg < 3) return ACAL_ERR_START_AXES_PARALLEL;
  }

  /* 2. the image-to-image models */
  const acal_real thr = 3; /* px */
  int kept = 0;
  for (int a = 0; a < w->num; a++) {
    acal_start_station *s = &w->st[a];
    int n;
    gather_pair(p, w, ref, s->station, &n);
    int in = acal_start_ransac(w, n, 1, thr, s->model);
    s->planar = in >= 0 && (acal_real)in >= R_C(0.9) * (acal_real)n;
    if (!s->planar) in = acal_start_ransac(w, n, 0, thr, s->model);
    s->nsample = 0;
    if (in < MIN_COMMON || 2 * in < n) continue; /* inconsistent pair: dropped */
    /* samples for the cheirality tests: spread over the inliers */
    for (int b = 0, taken = 0; b < n && s->nsample < ACAL_START_SAMPLES; b++) {
      if (!w->inlier[b]) continue;
      if (taken++ * ACAL_START_SAMPLES < s->nsample * in) continue;
      memcpy(s->sample[s->nsample++], w->corr[w->ids[b]], sizeof s->sample[0]);
    }
    w->st[kept++] = *s;
  }
  w->num = kept;
  if (kept < 2) return ACAL_ERR_START_INCONSISTENT;

  /* 3. the focal length: the two-view route and, where every station sees 8
   * points in common, the affine one; the start whose images fit better */
  intr K = {0, (acal_real)(p->width - 1) / 2, (acal_real)(p->height - 1) / 2};
  acal_real lo = R_C(0.3) * (acal_real)p->width, hi = 3 * (acal_real)p->width;
  if (o->focal_hint_px > 0) { lo = o->focal_hint_px / 2; hi = o->focal_hint_px * 2; }
  /* the affine route where the two-view one failed or its angles fit
   * loosely (median misfit 2 deg or more: 0.5-2.2 deg on the eye-in-hand
   * rotated cell at 0.5 px, 2.5-4.5 deg in the static-camera cell's few
   * successes); the start whose images fit better */
  const uint32_t rng0 = w->rng;
  acal_status st = two_view_start(p, w, K, lo, hi, ref, res, sm);
  if (st != ACAL_OK || !(sm->start_angle_error_deg < 2)) {
    acal_real ctwo = R_HUGE, Raff[9], faff = 0, maff = R_HUGE;
    if (st == ACAL_OK) acal_start_check_front(p, res, &ctwo);
    const acal_summary keep = *sm;
    acal_real caff = acal_start_affine(p, w, K, lo, hi, ref, res, Raff, &faff, &maff);
    K.f = faff;
    if (caff < ctwo && acal_start_affine_finish(p, w, &K, ref, Raff, res, NULL) == ACAL_OK) { /* made again: res holds one start at a time */
      sm->start_focal_rival_px = st == ACAL_OK ? sm->start_focal_px : 0;
      sm->start_focal_px = faff;
      sm->start_angle_error_deg = maff / DEG;
      sm->start_agreeing = w->num;
      st = ACAL_OK;
    } else { /* the two-view start again, with the same random numbers */
      *sm = keep;
      w->rng = rng0;
      if (st == ACAL_OK) st = two_view_start(p, w, K, lo, hi, ref, res, sm);
    }
  }
  if (st) return st;
  sm->start_used = ACAL_START_ROTATED;
  return ACAL_OK;
}

#else
acal_status acal_start_rotated(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res) return ACAL_ERR_ARGUMENT;
  return ACAL_ERR_NOT_BUILT;
}
#endif
