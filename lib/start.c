/* SPDX-License-Identifier: Apache-2.0 */
/* Closed-form start (Sec. II): no initial guess from a person.
 *
 * The reference of the start is the station whose group of pure translations
 * (stations that differ from it by translation only) is the largest, station
 * 0's on a tie; the result is mapped into station 0's frame at the end, the
 * frame the results are reported in (docs/formats.md, "Session file").
 * Below, "station 0" means that reference.
 *
 * 1. Pure translations from station 0 image every point i as the "virtual
 *    points" v_j = t_g0j seen by one camera:  p_ij ~ M v_j + K X_i0 with
 *    M = K R_cg^T.  One homogeneous fit of M and all fourth columns together
 *    (the per-point unknowns eliminated by the same reduction as eq. (23))
 *    gives u0, v0, fx, fy, R_cg and the points seen at the translations.
 * 2. With those, the compound motions make (13)-(14) linear in t_cg.
 * 3. The remaining points follow from a linear triangulation over all
 *    stations.
 * Distortion starts at zero.  Every failure of the conditions this needs has
 * its own status instead of a wrong answer.
 */
#include "acal/stages.h"
#include "acal/geometry.h"
#include "acal/params.h"
#include "acal_math.h"
#include "linalg.h"
#include "start.h"
#include "workspace.h"
#include <string.h>


/* The motion from station r to station j, H_grj = inv(T_bg_j) T_bg_r =
 * H_g0j inv(H_g0r); exactly H_g0j for r = 0. */
void acal_start_motion(const acal_problem *p, int r, int j, acal_real R[9], acal_real t[3]) {
  const acal_station *sj = &p->stations[j];
  if (r == 0) {
    acal_pose_copy(sj->R_g0j, sj->t_g0j, R, t);
    return;
  }
  const acal_station *sr = &p->stations[r];
  acal_real Rt[3];
  acal_mat3_mul_bt(sj->R_g0j, sr->R_g0j, R);
  acal_mat3_vec(R, sr->t_g0j, Rt);
  acal_vec3_sub(sj->t_g0j, Rt, t);
}

/* Rotation angle between the orientations of stations r and j: from the
 * chord |R_j - R_r|_F = 2 sqrt(2) sin(angle / 2), accurate for the small
 * angles that matter here (in float too); exactly the old test for r = 0. */
static acal_real rotation_between(const acal_problem *p, int r, int j) {
  if (r == 0) return acal_rot_angle(p->stations[j].R_g0j);
  acal_real s = 0;
  for (int k = 0; k < 9; k++) {
    acal_real d = p->stations[j].R_g0j[k] - p->stations[r].R_g0j[k];
    s += d * d;
  }
  acal_real x = R_SQRT(s) / (2 * R_SQRT(R_C(2)));
  return 2 * R_ASIN(x < 1 ? x : R_C(1));
}

/* Sorts the stations with observations into pure translations of the
 * reference and compound motions (ws->station_kind).  The reference is the
 * station with the most stations that are pure translations of it, station 0
 * on a tie; it is a translation by definition.  Returns the reference. */
static int classify(const acal_problem *p, const acal_options *o, acal_workspace *ws,
                    acal_summary *s) {
  acal_real thr = o->translation_max_deg * ACAL_PI / 180;
  memset(ws->station_kind, ACAL_STATION_UNUSED, sizeof ws->station_kind);
  for (int k = 0; k < p->num_obs; k++) ws->station_kind[p->obs[k].station] = ACAL_STATION_OBSERVED;
  int ref = 0, best = -1;
  for (int r = 0; r < p->num_stations; r++) {
    if (ws->station_kind[r] != ACAL_STATION_OBSERVED && r != 0) continue;
    int n = 0;
    for (int j = 0; j < p->num_stations; j++)
      if (ws->station_kind[j] == ACAL_STATION_OBSERVED && j != r && rotation_between(p, r, j) <= thr) n++;
    if (n > best) { best = n; ref = r; }
  }
  s->translations = s->compounds = 0;
  for (int j = 0; j < p->num_stations; j++) {
    if (ws->station_kind[j] != ACAL_STATION_OBSERVED) continue;
    int tr = (j == ref) || rotation_between(p, ref, j) <= thr;
    ws->station_kind[j] = tr ? ACAL_STATION_TRANSLATION : ACAL_STATION_COMPOUND;
    if (j != ref) { if (tr) s->translations++; else s->compounds++; }
  }
  s->reference_station = ref;
  return ref;
}

#if ACAL_ROTATED_START
void acal_start_count_stations(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_summary *s) {
  acal_summary c;
  classify(p, o, ws, &c);
  s->translations = c.translations;
  s->compounds = c.compounds;
}
#endif

/* Do the virtual points span 3-D?  Ratio of smallest to largest singular
 * value of the centred set. */
static acal_real virtual_point_spread(const acal_problem *p, const acal_workspace *ws, int ref, acal_real c[3],
                                      acal_real *mean_dist) {
  acal_real R[9], t[3];
  int n = 0;
  c[0] = c[1] = c[2] = 0;
  for (int j = 0; j < p->num_stations; j++)
    if (ws->station_kind[j] == ACAL_STATION_TRANSLATION) {
      acal_start_motion(p, ref, j, R, t);
      acal_vec3_add(c, t, c);
      n++;
    }
  acal_vec3_div(c, (acal_real)n, c);
  acal_real C[9] = {0}, w[3], V[9];
  acal_real md = 0;
  for (int j = 0; j < p->num_stations; j++)
    if (ws->station_kind[j] == ACAL_STATION_TRANSLATION) {
      acal_real d[3];
      acal_start_motion(p, ref, j, R, t);
      acal_vec3_sub(t, c, d);
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) C[3 * a + b] += d[a] * d[b];
      md += acal_vec3_norm(d);
    }
  *mean_dist = md / (acal_real)n;
  acal_sym_eig(3, C, w, V);
  if (!(w[2] > 0)) return 0;
  return R_SQRT((w[0] > 0 ? w[0] : 0) / w[2]);
}

acal_status acal_initial_estimate(const acal_problem *p, const acal_options *o,
                                  acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res) return ACAL_ERR_ARGUMENT;
  if (!p->finished) return ACAL_ERR_ARGUMENT;
  if (!acal_model_name(o->model) || !(o->translation_max_deg >= 0) || !(o->coplanar_ratio >= 0))
    return ACAL_ERR_ARGUMENT;
  memset(&res->summary, 0, sizeof res->summary);
  res->has_covariance = 0;
  acal_workspace_reset(ws);
  res->model = o->model;
  const int N = p->num_points;
  res->num_points = N;
  const int ref = classify(p, o, ws, &res->summary);
  acal_real Rm[9], tm[3]; /* motions from the reference */

  /* observation counts per point: at translations (pt.nobs) and in all */
  int32_t total[ACAL_MAX_POINTS];
  for (int i = 0; i < N; i++) { ws->pt[i].nobs = 0; total[i] = 0; }
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *ob = &p->obs[k];
    total[ob->point]++;
    if (ws->station_kind[ob->station] == ACAL_STATION_TRANSLATION) ws->pt[ob->point].nobs++;
  }
  for (int i = 0; i < N; i++) if (total[i] < 2) return ACAL_ERR_POINT_SEEN_RARELY;

  /* --- Lemma 1 (a), as the start really needs it --- */
  if (res->summary.translations < 3) return ACAL_ERR_FEW_TRANSLATIONS;
  acal_real vc[3], vscale;
  acal_real spread = virtual_point_spread(p, ws, ref, vc, &vscale);
  if (!(vscale > R_C(1e-3))) return ACAL_ERR_FEW_TRANSLATIONS; /* the robot did not move */
  if (spread < o->coplanar_ratio) return ACAL_ERR_TRANSLATIONS_COPLANAR;
  vscale = R_SQRT(R_C(3)) / vscale;
  int anchors = 0, eqs = 0, used = 0;
  acal_real cu = 0, cv = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *ob = &p->obs[k];
    if (ws->station_kind[ob->station] == ACAL_STATION_TRANSLATION && ws->pt[ob->point].nobs >= 2) {
      cu += ob->u; cv += ob->v; eqs += 2; used++;
    }
  }
  for (int i = 0; i < N; i++) if (ws->pt[i].nobs >= 2) anchors++;
  /* 8 + 3 N unknowns in the homogeneous fit, up to scale */
  if (anchors == 0 || eqs < 8 + 3 * anchors) return ACAL_ERR_FEW_TRANSLATIONS;
  cu /= (acal_real)used; cv /= (acal_real)used;
  acal_real md = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *ob = &p->obs[k];
    if (ws->station_kind[ob->station] == ACAL_STATION_TRANSLATION && ws->pt[ob->point].nobs >= 2)
      md += R_SQRT((ob->u - cu) * (ob->u - cu) + (ob->v - cv) * (ob->v - cv));
  }
  md /= (acal_real)used;
  acal_real iscale = (md > 0) ? R_SQRT(R_C(2)) / md : R_C(1); /* Hartley normalisation */

  /* Accumulate the fit's normal matrix in bordered block form: G (9x9) for
   * M, H_i (3x9, in pt.B) and A_i (3x3) for the fourth column of point i. */
  acal_real G[81];
  memset(G, 0, sizeof G);
  for (int i = 0; i < N; i++) { memset(ws->pt[i].A, 0, sizeof ws->pt[i].A); memset(ws->pt[i].B, 0, sizeof ws->pt[i].B); }
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *ob = &p->obs[k];
    acal_point_block *b = &ws->pt[ob->point];
    if (ws->station_kind[ob->station] != ACAL_STATION_TRANSLATION || b->nobs < 2) continue;
    acal_start_motion(p, ref, ob->station, Rm, tm);
    const acal_real *t = tm;
    acal_real v[3] = {(t[0] - vc[0]) * vscale, (t[1] - vc[1]) * vscale, (t[2] - vc[2]) * vscale};
    acal_real un = (ob->u - cu) * iscale, vn = (ob->v - cv) * iscale;
    /* rows: un (M3.v + m3) - (M1.v + m1) = 0 and vn (M3.v + m3) - (M2.v + m2) = 0 */
    acal_real a[2][9] = {{-v[0], -v[1], -v[2], 0, 0, 0, un * v[0], un * v[1], un * v[2]},
                         {0, 0, 0, -v[0], -v[1], -v[2], vn * v[0], vn * v[1], vn * v[2]}};
    acal_real c[2][3] = {{-1, 0, un}, {0, -1, vn}};
    for (int r = 0; r < 2; r++) {
      for (int x = 0; x < 9; x++)
        for (int y = 0; y < 9; y++) G[9 * x + y] += a[r][x] * a[r][y];
      for (int x = 0; x < 3; x++) {
        for (int y = 0; y < 9; y++) b->B[9 * x + y] += c[r][x] * a[r][y];
        for (int y = 0; y < 3; y++) b->A[3 * x + y] += c[r][x] * c[r][y];
      }
    }
  }
  /* eliminate the fourth columns: G -= H_i^T A_i^-1 H_i */
  for (int i = 0; i < N; i++) {
    acal_point_block *b = &ws->pt[i];
    if (b->nobs < 2) continue;
    if (acal_sym3_inverse(b->A, b->Ainv)) return ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED;
    acal_real T[27];
    for (int x = 0; x < 3; x++)
      for (int y = 0; y < 9; y++)
        T[9 * x + y] = b->Ainv[3 * x] * b->B[y] + b->Ainv[3 * x + 1] * b->B[9 + y] + b->Ainv[3 * x + 2] * b->B[18 + y];
    for (int x = 0; x < 9; x++)
      for (int y = 0; y < 9; y++)
        G[9 * x + y] -= b->B[x] * T[y] + b->B[9 + x] * T[9 + y] + b->B[18 + x] * T[18 + y];
  }
  acal_real w[9], V[81];
  acal_sym_eig(9, G, w, V);
  /* the null direction must be unique: second eigenvalue clear of zero */
  if (!(w[8] > 0) || w[1] < o->min_eig_ratio * w[8]) return ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED;
  acal_real Mn[9];
  for (int k = 0; k < 9; k++) Mn[k] = V[9 * k];

  /* Undo the normalisations: M = Tinv (vscale Mn); m4 = Tinv (m4n - vscale Mn vc) */
  acal_real M[9];
  for (int k = 0; k < 9; k++) M[k] = Mn[k] * vscale;
  acal_real Mvc[3];
  acal_mat3_vec(M, vc, Mvc);
  for (int k = 0; k < 3; k++) { /* Tinv = [[1/s,0,cu],[0,1/s,cv],[0,0,1]] */
    acal_real r0 = M[k], r1 = M[3 + k], r2 = M[6 + k];
    M[k] = r0 / iscale + cu * r2;
    M[3 + k] = r1 / iscale + cv * r2;
  }
  /* m4 for each anchor, kept in res->X for now */
  int positive = 0;
  for (int i = 0; i < N; i++) {
    acal_point_block *b = &ws->pt[i];
    if (b->nobs < 2) continue;
    acal_real hm[3], m4[3];
    for (int x = 0; x < 3; x++) {
      hm[x] = 0;
      for (int y = 0; y < 9; y++) hm[x] += b->B[9 * x + y] * Mn[y];
    }
    acal_mat3_vec(b->Ainv, hm, m4);
    for (int x = 0; x < 3; x++) m4[x] = -m4[x] - Mvc[x];
    res->X[i][0] = m4[0] / iscale + cu * m4[2];
    res->X[i][1] = m4[1] / iscale + cv * m4[2];
    res->X[i][2] = m4[2];
  }
  /* M = lambda K R_cg^T: |row 3| = |lambda|; the sign puts the points in front */
  acal_real lam = acal_vec3_norm(M + 6);
  if (!(lam > 0)) return ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED;
  for (int i = 0; i < N; i++) if (ws->pt[i].nobs >= 2) positive += (res->X[i][2] > 0) ? 1 : -1;
  if (positive < 0) lam = -lam;
  for (int k = 0; k < 9; k++) M[k] /= lam;
  for (int i = 0; i < N; i++)
    if (ws->pt[i].nobs >= 2) acal_vec3_div(res->X[i], lam, res->X[i]);

  /* RQ by Gram-Schmidt from the last row: M = K Q, Q = R_cg^T */
  acal_real Q[9], q[3];
  acal_camera *cam = &res->camera;
  for (int k = 0; k < 3; k++) Q[6 + k] = M[6 + k];
  cam->v0 = acal_vec3_dot(M + 3, Q + 6);
  acal_vec3_axpy(M + 3, -cam->v0, Q + 6, q); /* a + (-s) b is a - s b exactly */
  cam->fy = acal_vec3_norm(q);
  acal_vec3_div(q, cam->fy, Q + 3);
  cam->u0 = acal_vec3_dot(M, Q + 6);
  acal_real skew = acal_vec3_dot(M, Q + 3);
  acal_vec3_axpy(M, -skew, Q + 3, q);
  acal_vec3_axpy(q, -cam->u0, Q + 6, q);
  cam->fx = acal_vec3_norm(q);
  acal_vec3_div(q, cam->fx, Q);
  acal_camera_restrict(cam, ACAL_MODEL_NONE);
  if (!(cam->fx > 0) || !(cam->fy > 0) || !acal_isfinite(cam->u0) || !acal_isfinite(cam->v0))
    return ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED;
  if (acal_mat3_det(Q) < 0) return ACAL_ERR_MIRRORED;
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) res->R_cg[3 * a + b] = Q[3 * b + a];
  if (acal_rot_orthonormalize(res->R_cg)) return ACAL_ERR_MIRRORED;
  /* X_i0 = K^-1 m4 (zero skew) */
  for (int i = 0; i < N; i++) {
    if (ws->pt[i].nobs < 2) continue;
    acal_real *X = res->X[i];
    acal_real Z = X[2];
    X[0] = (X[0] - cam->u0 * Z) / cam->fx;
    X[1] = (X[1] - cam->v0 * Z) / cam->fy;
  }

  /* --- Lemma 1 (b): t_cg, linear in the compound motions --- */
  int tq = acal_start_solve_t(p, ws, ref, o->min_eig_ratio, res);
  if (tq == 0) return ACAL_ERR_NO_COMPOUND_MOTION;
  if (tq < 0) return ACAL_ERR_ROTATION_AXES;
  acal_station_frame f;

  /* the located points from the reference's camera frame into station 0's */
  if (ref != 0) {
    acal_start_motion(p, ref, 0, Rm, tm);
    acal_station_frame_make(res->R_cg, res->t_cg, Rm, tm, &f);
    for (int i = 0; i < N; i++) {
      if (ws->pt[i].nobs < 2) continue;
      acal_mat3_vec_add(f.W, res->X[i], f.b, res->X[i]);
    }
  }

  /* --- the other points: linear triangulation over all their stations --- */
  for (int i = 0; i < N; i++)
    if (ws->pt[i].nobs < 2 && acal_start_triangulate(p, res, i)) return ACAL_ERR_POINT_SEEN_RARELY;
  acal_status st = acal_start_check_front(p, res, NULL);
  if (st) return st;
  acal_rot_to_rpy(res->R_cg, res->rpy);
  res->summary.start_used = ACAL_START_CLOSED_FORM;
  return ACAL_OK;
}

/* The two equations x_n (M y + a)_z = (M y + a)_xy of an observation at
 * normalised image position xn, linear in the unknown 3-vector y, added to
 * the normal equations N y = b. */
static void add_rows(const acal_real xn[2], const acal_real M[9], const acal_real a[3], acal_real N[9], acal_real b[3]) {
  for (int r = 0; r < 2; r++) {
    acal_real row[3], rhs = a[r] - xn[r] * a[2];
    for (int x = 0; x < 3; x++) row[x] = xn[r] * M[6 + x] - M[3 * r + x];
    for (int x = 0; x < 3; x++) {
      for (int y = 0; y < 3; y++) N[3 * x + y] += row[x] * row[y];
      b[x] += row[x] * rhs;
    }
  }
}

int acal_start_solve_t(const acal_problem *p, const acal_workspace *ws, int ref, acal_real min_ratio, acal_result *res) {
  acal_real Nt[9] = {0}, bt[3] = {0}, zero[3] = {0, 0, 0}, Rm[9], tm[3];
  const acal_camera *cam = &res->camera;
  int eqs = 0, last = -1;
  acal_station_frame f;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *ob = &p->obs[k];
    if (ws && (ws->station_kind[ob->station] != ACAL_STATION_COMPOUND || ws->pt[ob->point].nobs < 2)) continue;
    if (ob->station != last) acal_start_motion(p, ref, ob->station, Rm, tm);
    acal_station_frame_update(res->R_cg, zero, Rm, tm, ob->station, &last, &f);
    /* X_cj = W X + b(t=0) + C t */
    acal_real a[3];
    acal_mat3_vec_add(f.W, res->X[ob->point], f.b, a);
    acal_real xn[2] = {(ob->u - cam->u0) / cam->fx, (ob->v - cam->v0) / cam->fy};
    add_rows(xn, f.C, a, Nt, bt);
    eqs += 2;
  }
  if (eqs == 0) return 0;
  acal_real Nc[9], ev[3], EV[9], Ni[9];
  memcpy(Nc, Nt, sizeof Nc);
  acal_sym_eig(3, Nc, ev, EV);
  if (!(ev[2] > 0) || ev[0] < min_ratio * ev[2] || acal_sym3_inverse(Nt, Ni)) return -1;
  acal_mat3_vec(Ni, bt, res->t_cg);
  return eqs;
}

/* Linear triangulation of point i in <c0> over all its stations, with the
 * camera and hand-eye in res (distortion ignored). */
int acal_start_triangulate(const acal_problem *p, acal_result *res, int i) {
  const acal_camera *cam = &res->camera;
  acal_real Np[9] = {0}, bp[3] = {0}, Ni[9];
  acal_station_frame f;
  int last = -1;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *ob = &p->obs[k];
    if (ob->point != i) continue;
    acal_problem_frame(p, res->R_cg, res->t_cg, ob->station, &last, &f);
    acal_real ub, vb;
    acal_compensate(cam, ob->u, ob->v, &ub, &vb, NULL); /* eqs. (9)-(10); ub = u - u0 without distortion */
    acal_real xn[2] = {ub / cam->fx, vb / cam->fy};
    add_rows(xn, f.W, f.b, Np, bp);
  }
  if (acal_sym3_inverse(Np, Ni)) return -1;
  acal_mat3_vec(Ni, bp, res->X[i]);
  return 0;
}

/* Every observed point must be in front of the camera; with cost, the mean
 * squared image residual too (px^2, distortion ignored). */
acal_status acal_start_check_front(const acal_problem *p, const acal_result *res, acal_real *cost) {
  acal_station_frame f;
  int last = -1;
  acal_real c = 0;
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *ob = &p->obs[k];
    acal_problem_frame(p, res->R_cg, res->t_cg, ob->station, &last, &f);
    acal_real ub, vb;
    if (acal_project(&res->camera, &f, res->X[ob->point], &ub, &vb)) return ACAL_ERR_POINT_BEHIND;
    ub -= ob->u - res->camera.u0;
    vb -= ob->v - res->camera.v0;
    c += ub * ub + vb * vb;
  }
  if (cost) *cost = c / (acal_real)(p->num_obs > 0 ? p->num_obs : 1);
  return ACAL_OK;
}
