/* SPDX-License-Identifier: Apache-2.0 */
/* The start from a planar target (acal_start_target(), acal/stages.h): any
 * motions, no free-point start needed.
 *
 * 1. The target: the one seen at the most stations by 4 or more points; its
 *    plane (the two largest principal axes of its points; planar if the
 *    smallest spread is below 1e-3 of the largest) is z = 0 of a frame of
 *    its own for the homographies.
 * 2. Per station that sees 4 or more of its points: the homography plane ->
 *    image by the normalized DLT (Hartley's conditioning of both sides).
 * 3. The intrinsics from the homographies (Zhang, PAMI 2000, with zero
 *    skew): B = K^-T K^-1 from h1^T B h2 = 0 and h1^T B h1 = h2^T B h2, in
 *    an image frame centred and scaled to unit size; with 2 views u0, v0 at
 *    the image centre, with 1 also fx = fy.  Distortion starts at 0.
 * 4. Each station's camera <- target pose from K^-1 H, orthonormalized.
 * 5. The hand-eye transform from the station pairs (a, b): camera motion A
 *    = P_b P_a^-1 against the robot's B = H_gab, X A = B X: the rotation by
 *    the quaternion least squares (Horn 1987) of axis(R_B) = R_cg
 *    axis(R_A) over the pairs rotated by 2 deg or more, and the directions
 *    t_B = R_cg t_A of the pure translations; then t_cg (and with a free
 *    scale the target's scale s) linear from (R_B - I) t_cg - s R_cg t_A =
 *    -t_B.  The motions are those acal_problem_finish() stores, so
 *    eye-to-hand is the same dual problem as everywhere.
 * 6. The targets' poses in <c0> (from station 0's view, else from the
 *    station that sees most of the target, through the chain), the free
 *    points triangulated, and a short refinement without distortion.
 */
#include "acal/stages.h"
#include "acal/geometry.h"
#include "acal/params.h"
#include "acal_math.h"
#include "linalg.h"
#include "refine.h"
#include "start.h"
#include "target.h"
#include "workspace.h"
#include <string.h>

#if ACAL_MAX_TARGETS
#define DEG (ACAL_PI / 180)

/* A target's plane frame: x = c + E y, y = (y0, y1, 0) on the plane. */
typedef struct { acal_real c[3], E[9], scale; int planar; } plane_frame;

static void target_plane(const acal_problem *p, int k, plane_frame *pl) {
  acal_real C[9] = {0}, w[3], V[9];
  int n = 0;
  pl->c[0] = pl->c[1] = pl->c[2] = 0;
  for (int i = 0; i < p->num_points; i++)
    if (acal_point_target(p, i) == k) { acal_vec3_add(pl->c, p->tpoint[i], pl->c); n++; }
  if (n) acal_vec3_div(pl->c, (acal_real)n, pl->c);
  for (int i = 0; i < p->num_points; i++) {
    if (acal_point_target(p, i) != k) continue;
    acal_real d[3];
    acal_vec3_sub(p->tpoint[i], pl->c, d);
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) C[3 * a + b] += d[a] * d[b];
  }
  acal_sym_eig(3, C, w, V); /* ascending */
  acal_real e[3][3] = {{0}};
  for (int a = 0; a < 3; a++) { e[0][a] = V[3 * a + 2]; e[1][a] = V[3 * a + 1]; }
  acal_vec3_cross(e[0], e[1], e[2]);
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) pl->E[3 * a + b] = e[b][a];
  pl->planar = n >= 4 && w[1] > 0 && !(w[0] > R_C(1e-6) * w[2]); /* spread 1e-3 */
  /* Hartley's scale of the plane side: mean distance sqrt(2) */
  pl->scale = n && w[2] > 0 ? R_SQRT(2 * (acal_real)n / (w[1] + w[2] + (w[0] > 0 ? w[0] : 0))) : 1;
}

/* The target's points seen at each station (counts into n[], capped). */
static void count_views(const acal_problem *p, int k, uint16_t *n) {
  for (int j = 0; j < p->num_stations; j++) n[j] = 0;
  for (int q = 0; q < p->num_obs; q++)
    if (acal_point_target(p, p->obs[q].point) == k && n[p->obs[q].station] < 65535) n[p->obs[q].station]++;
}

/* Stations that see 4 or more points of target k. */
static int target_views(const acal_problem *p, int k) {
  uint16_t n[ACAL_MAX_STATIONS];
  count_views(p, k, n);
  int v = 0;
  for (int j = 0; j < p->num_stations; j++) v += n[j] >= 4;
  return v;
}

int acal_start_target_choice(const acal_problem *p, int *views) {
  int best = -1, bv = 0;
  for (int k = 0; k < p->num_targets && k < ACAL_MAX_TARGETS; k++) {
    int v = target_views(p, k);
    if (v > bv) { bv = v; best = k; }
  }
  if (views) *views = bv;
  return best;
}

/* The homography plane -> image of target k at station j, normalized DLT:
 * 0, or -1 if undetermined. */
static int homography(const acal_problem *p, int k, int j, const plane_frame *pl, acal_real H[9]) {
  acal_real cu = 0, cv = 0, md = 0;
  int n = 0;
  for (int q = 0; q < p->num_obs; q++) {
    const acal_obs *ob = &p->obs[q];
    if (ob->station != j || acal_point_target(p, ob->point) != k) continue;
    cu += ob->u; cv += ob->v; n++;
  }
  if (n < 4) return -1;
  cu /= (acal_real)n; cv /= (acal_real)n;
  for (int q = 0; q < p->num_obs; q++) {
    const acal_obs *ob = &p->obs[q];
    if (ob->station != j || acal_point_target(p, ob->point) != k) continue;
    md += R_SQRT((ob->u - cu) * (ob->u - cu) + (ob->v - cv) * (ob->v - cv));
  }
  md /= (acal_real)n;
  if (!(md > 0)) return -1;
  const acal_real is = R_SQRT(R_C(2)) / md, xs = pl->scale;
  acal_real G[81];
  memset(G, 0, sizeof G);
  for (int q = 0; q < p->num_obs; q++) {
    const acal_obs *ob = &p->obs[q];
    if (ob->station != j || acal_point_target(p, ob->point) != k) continue;
    acal_real d[3], y[3];
    acal_vec3_sub(p->tpoint[ob->point], pl->c, d);
    acal_mat3_tvec(pl->E, d, y);
    acal_real X = y[0] * xs, Y = y[1] * xs, u = (ob->u - cu) * is, v = (ob->v - cv) * is;
    acal_real r[2][9] = {{X, Y, 1, 0, 0, 0, -u * X, -u * Y, -u}, {0, 0, 0, X, Y, 1, -v * X, -v * Y, -v}};
    for (int a = 0; a < 2; a++)
      for (int x = 0; x < 9; x++)
        for (int z = 0; z < 9; z++) G[9 * x + z] += r[a][x] * r[a][z];
  }
  acal_real w[9], V[81], h[9];
  acal_sym_eig(9, G, w, V);
  if (!(w[8] > 0) || !(w[1] > ACAL_EPS * w[8])) return -1;
  for (int a = 0; a < 9; a++) h[a] = V[9 * a];
  /* H = Tu^-1 Hn Tx, Tx = diag(xs, xs, 1), Tu^-1 = [1/is 0 cu; 0 1/is cv; 0 0 1] */
  for (int r = 0; r < 3; r++) {
    acal_real row[3];
    for (int c = 0; c < 3; c++) row[c] = r < 2 ? h[3 * r + c] / is + (r ? cv : cu) * h[6 + c] : h[6 + c];
    for (int c = 0; c < 3; c++) H[3 * r + c] = row[c] * (c < 2 ? xs : 1);
  }
  return 0;
}

/* Zhang's v_ab (b = B11 B12 B22 B13 B23 B33) of columns a, b of H. */
static void zhang_v(const acal_real H[9], int a, int b, acal_real v[6]) {
  const acal_real a1 = H[a], a2 = H[3 + a], a3 = H[6 + a], b1 = H[b], b2 = H[3 + b], b3 = H[6 + b];
  v[0] = a1 * b1; v[1] = a1 * b2 + a2 * b1; v[2] = a2 * b2;
  v[3] = a3 * b1 + a1 * b3; v[4] = a3 * b2 + a2 * b3; v[5] = a3 * b3;
}

/* The intrinsics from the views' homographies (in ws->tstart, re-made here
 * to spare their storage): 0, or -1 if not determined. */
static int zhang(const acal_problem *p, int k, const plane_frame *pl, const uint16_t *npt, int views, acal_camera *cam,
                 acal_real min_ratio) {
  /* the image centred and scaled to unit size: K' = N K stays zero-skew */
  const acal_real cx = (acal_real)(p->width - 1) / 2, cy = (acal_real)(p->height - 1) / 2;
  const acal_real D = (acal_real)(p->width + p->height) / 2;
  const int n = views >= 3 ? 5 : views == 2 ? 3 : 2;
  acal_real G[25];
  memset(G, 0, sizeof G);
  for (int j = 0; j < p->num_stations; j++) {
    acal_real H[9];
    if (npt[j] < 4 || homography(p, k, j, pl, H)) continue;
    for (int c = 0; c < 3; c++) { H[c] = (H[c] - cx * H[6 + c]) / D; H[3 + c] = (H[3 + c] - cy * H[6 + c]) / D; }
    acal_real s = 0;
    for (int a = 0; a < 9; a++) s += H[a] * H[a];
    s = R_SQRT(s);
    for (int a = 0; a < 9; a++) H[a] /= s;
    acal_real v12[6], v11[6], v22[6], rows[2][6];
    zhang_v(H, 0, 1, v12); zhang_v(H, 0, 0, v11); zhang_v(H, 1, 1, v22);
    for (int a = 0; a < 6; a++) { rows[0][a] = v12[a]; rows[1][a] = v11[a] - v22[a]; }
    for (int r = 0; r < 2; r++) {
      const acal_real *v = rows[r];
      acal_real x[5]; /* B12 = 0; 2 views: B13 = B23 = 0; 1: B11 = B22 too */
      if (n == 5) { x[0] = v[0]; x[1] = v[2]; x[2] = v[3]; x[3] = v[4]; x[4] = v[5]; }
      else if (n == 3) { x[0] = v[0]; x[1] = v[2]; x[2] = v[5]; }
      else { x[0] = v[0] + v[2]; x[1] = v[5]; }
      for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) G[n * a + b] += x[a] * x[b];
    }
  }
  acal_real w[5], V[25], b[5];
  acal_sym_eig(n, G, w, V);
  /* the null direction unique: the second eigenvalue clear of zero */
  if (!(w[n - 1] > 0) || !(w[1] >= min_ratio * w[n - 1])) return -1;
  for (int a = 0; a < n; a++) b[a] = V[n * a];
  acal_real B11, B22, B13 = 0, B23 = 0, B33;
  if (n == 5) { B11 = b[0]; B22 = b[1]; B13 = b[2]; B23 = b[3]; B33 = b[4]; }
  else if (n == 3) { B11 = b[0]; B22 = b[1]; B33 = b[2]; }
  else { B11 = B22 = b[0]; B33 = b[1]; }
  if (B11 < 0) { B11 = -B11; B22 = -B22; B13 = -B13; B23 = -B23; B33 = -B33; }
  if (!(B11 > 0) || !(B22 > 0)) return -1;
  const acal_real u0 = -B13 / B11, v0 = -B23 / B22, lam = B33 - B13 * B13 / B11 - B23 * B23 / B22;
  if (!(lam > 0)) return -1;
  memset(cam, 0, sizeof *cam);
  cam->fx = R_SQRT(lam / B11) * D;
  cam->fy = R_SQRT(lam / B22) * D;
  cam->u0 = u0 * D + cx;
  cam->v0 = v0 * D + cy;
  /* a wrong solution of ill-posed views: the principal point far outside
   * the image or the pixels far from square */
  if (!acal_isfinite(cam->fx) || !acal_isfinite(cam->fy) || R_FABS(u0) > 1 || R_FABS(v0) > 1 ||
      cam->fx > 2 * cam->fy || cam->fy > 2 * cam->fx)
    return -1;
  return 0;
}

/* Camera <- target pose X_c = R x + t of target k at station j, from H and
 * the camera: 0, or -1. */
static int view_pose(const acal_problem *p, int k, int j, const plane_frame *pl, const acal_camera *cam, acal_real R[9],
                     acal_real t[3]) {
  acal_real H[9], m[3][3];
  if (homography(p, k, j, pl, H)) return -1;
  for (int c = 0; c < 3; c++) { /* K^-1 H, column c into m[c] */
    m[c][2] = H[6 + c];
    m[c][1] = (H[3 + c] - cam->v0 * m[c][2]) / cam->fy;
    m[c][0] = (H[c] - cam->u0 * m[c][2]) / cam->fx;
  }
  acal_real l = 2 / (acal_vec3_norm(m[0]) + acal_vec3_norm(m[1]));
  if (!acal_isfinite(l)) return -1;
  if (m[2][2] < 0) l = -l; /* the target in front */
  acal_real r[3][3] = {{0}}, Rp[9];
  for (int a = 0; a < 3; a++) { r[0][a] = l * m[0][a]; r[1][a] = l * m[1][a]; t[a] = l * m[2][a]; }
  acal_vec3_cross(r[0], r[1], r[2]);
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) Rp[3 * a + b] = r[b][a];
  if (acal_rot_orthonormalize(Rp)) return -1;
  /* from the plane frame to the target's: y = E^T (x - c) */
  acal_real Ec[3];
  acal_mat3_mul_bt(Rp, pl->E, R);
  acal_mat3_vec(R, pl->c, Ec);
  acal_vec3_sub(t, Ec, t);
  return 0;
}

/* Horn's quaternion least squares: R with b_k ~ R a_k from S = sum a_k b_k^T;
 * 0, or -1 if the largest eigenvalue of his 4x4 matrix is not clear of the
 * next (all directions parallel). */
static int horn(const acal_real S[9], acal_real R[9]) {
  const acal_real xx = S[0], xy = S[1], xz = S[2], yx = S[3], yy = S[4], yz = S[5], zx = S[6], zy = S[7], zz = S[8];
  acal_real N[16] = {xx + yy + zz, yz - zy,      zx - xz,       xy - yx,
                     yz - zy,      xx - yy - zz, xy + yx,       zx + xz,
                     zx - xz,      xy + yx,      -xx + yy - zz, yz + zy,
                     xy - yx,      zx + xz,      yz + zy,       -xx - yy + zz};
  acal_real w[4], V[16], q[4];
  acal_sym_eig(4, N, w, V);
  if (!(w[3] - w[2] > R_C(1e-2) * (w[3] - w[0]))) return -1;
  for (int a = 0; a < 4; a++) q[a] = V[4 * a + 3];
  acal_rot_from_quat(q, R);
  return acal_rot_orthonormalize(R);
}

/* The camera motion a -> b from the views' poses: X_cb = R_A X_ca + t_A. */
static void camera_motion(const acal_target_start_work *w, int a, int b, acal_real RA[9], acal_real tA[3]) {
  acal_real Rt[3];
  acal_mat3_mul_bt(w->R[b], w->R[a], RA);
  acal_mat3_vec(RA, w->t[a], Rt);
  acal_vec3_sub(w->t[b], Rt, tA);
}

/* Step 5: R_cg, t_cg and the target's scale s from the station pairs. */
static acal_status hand_eye(const acal_problem *p, const acal_options *o, const acal_target_start_work *w,
                            acal_result *res, acal_real *s, acal_real *misfit) {
  const int S = p->num_stations, nz = o->target_scale_free ? 4 : 3;
  const acal_real rmin = 2 * DEG, tmax = o->translation_max_deg * DEG;
  acal_real M[9] = {0};
  int rotated = 0, moved = 0;
  for (int a = 0; a < S; a++)
    for (int b = a + 1; b < S; b++) {
      if (w->npt[a] < 4 || w->npt[b] < 4) continue;
      acal_real RA[9], tA[3], RB[9], tB[3], va[3], vb[3];
      camera_motion(w, a, b, RA, tA);
      acal_start_motion(p, a, b, RB, tB);
      acal_rot_to_axis_angle(RB, vb);
      acal_real ang = acal_vec3_norm(vb);
      if (ang >= rmin) {
        acal_rot_to_axis_angle(RA, va);
        rotated++;
      } else if (!o->decoupled && ang <= tmax && acal_vec3_norm(tB) > 0 && acal_vec3_norm(tA) > 0) {
        /* a pure translation: its direction, weighted as 1 rad of rotation */
        acal_vec3_div(tA, acal_vec3_norm(tA), va);
        acal_vec3_div(tB, acal_vec3_norm(tB), vb);
        moved++;
      } else continue;
      for (int x = 0; x < 3; x++)
        for (int y = 0; y < 3; y++) M[3 * x + y] += va[x] * vb[y];
    }
  if (rotated == 0 && moved == 0) return ACAL_ERR_START_ROTATIONS_SMALL;
  if (horn(M, res->R_cg)) return ACAL_ERR_START_AXES_PARALLEL;

  /* t_cg (and s) linear; the rotation's misfit on the way */
  acal_real Nz[16] = {0}, bz[4] = {0}, e2 = 0;
  for (int a = 0; a < S; a++)
    for (int b = a + 1; b < S; b++) {
      if (w->npt[a] < 4 || w->npt[b] < 4) continue;
      acal_real RA[9], tA[3], RB[9], tB[3], c[3], vb[3];
      camera_motion(w, a, b, RA, tA);
      acal_start_motion(p, a, b, RB, tB);
      acal_rot_to_axis_angle(RB, vb);
      if (acal_vec3_norm(vb) < rmin && !o->target_scale_free) continue; /* no t_cg information */
      if (acal_vec3_norm(vb) >= rmin) { /* angle of R_cg R_A R_cg^T against R_B */
        acal_real T[9], D[9];
        acal_mat3_mul(res->R_cg, RA, T);
        acal_mat3_mul_bt(T, res->R_cg, T);
        acal_mat3_mul_bt(T, RB, D);
        acal_real d = acal_rot_angle(D);
        e2 += d * d;
      }
      acal_mat3_vec(res->R_cg, tA, c);
      for (int r = 0; r < 3; r++) {
        acal_real row[4] = {RB[3 * r] - (r == 0), RB[3 * r + 1] - (r == 1), RB[3 * r + 2] - (r == 2), -c[r]};
        acal_real rhs = nz == 4 ? -tB[r] : c[r] - tB[r];
        for (int x = 0; x < nz; x++) {
          for (int y = 0; y < nz; y++) Nz[nz * x + y] += row[x] * row[y];
          bz[x] += row[x] * rhs;
        }
      }
    }
  *misfit = rotated ? R_SQRT(e2 / (acal_real)rotated) : 0;
  if (rotated == 0) return ACAL_ERR_NO_COMPOUND_MOTION;
  acal_real Nc[16], ev[4], EV[16], z[4], dg[4];
  /* conditioning with unit diagonal: the scale's column is in mm, t_cg's in 1 */
  for (int x = 0; x < nz; x++) dg[x] = Nz[nz * x + x] > 0 ? 1 / R_SQRT(Nz[nz * x + x]) : 0;
  for (int x = 0; x < nz; x++)
    for (int y = 0; y < nz; y++) Nc[nz * x + y] = Nz[nz * x + y] * dg[x] * dg[y];
  acal_sym_eig(nz, Nc, ev, EV);
  if (!(ev[nz - 1] > 0) || ev[0] < o->min_eig_ratio * ev[nz - 1] || acal_spd_solve(nz, Nz, bz, z))
    return ACAL_ERR_ROTATION_AXES;
  memcpy(res->t_cg, z, sizeof res->t_cg);
  *s = nz == 4 ? z[3] : 1;
  if (!(*s > 0)) return ACAL_ERR_ROTATION_AXES;
  return ACAL_OK;
}

/* Target k's pose in <c0> from its view at station j (X_cj = R x + t, t in
 * the target's units) and the target's scale s. */
static void pose_in_c0(const acal_problem *p, const acal_result *res, int j, const acal_real R[9], const acal_real t[3],
                       acal_real s, acal_target_pose *tp) {
  acal_station_frame f;
  int last = -1;
  acal_problem_frame(p, res->R_cg, res->t_cg, j, &last, &f);
  acal_real d[3]; /* X_c0 = W^T (X_cj - b) */
  acal_mat3_tmul(f.W, R, tp->R);
  for (int a = 0; a < 3; a++) d[a] = s * t[a] - f.b[a];
  acal_mat3_tvec(f.W, d, tp->t);
  tp->scale = s;
  tp->used = 1;
}

/* The views' cost and, with blocks, the camera's reduced normal equations
 * S dc = rhs (mc x mc, the views' 6x6 blocks eliminated) and each view's
 * A_j^-1 e_j, A_j^-1 B_j into w.  A view's increment turns about its target
 * points' centroid cj: X_c <- exp([w]x) (X_c - cj) + cj + v. */
static int views_normal(const acal_problem *p, int k, const acal_camera *cam, const int *act, int mc,
                        acal_target_start_work *w, const acal_real xbar[3], acal_real lambda, acal_real *S,
                        acal_real *rhs, acal_real *cost) {
  acal_real c = 0;
  const int NS = p->num_stations;
  if (S) {
    memset(S, 0, sizeof(acal_real) * (size_t)(mc * mc));
    memset(rhs, 0, sizeof(acal_real) * (size_t)mc);
    for (int j = 0; j < NS; j++) { /* the views' blocks: A_j into aB's first 36, B_j into Bv, e_j into ae */
      memset(w->Av[j], 0, sizeof w->Av[j]);
      memset(w->Bv[j], 0, sizeof w->Bv[j]);
      memset(w->ae[j], 0, sizeof w->ae[j]);
    }
  }
  /* one pass over the observations, the views' poses and frames made as they come */
  for (int q = 0; q < p->num_obs; q++) {
    const acal_obs *o = &p->obs[q];
    const int j = o->station;
    if (w->npt[j] < 4 || acal_point_target(p, o->point) != k) continue;
    acal_station_frame f;
    acal_pose_copy(w->R[j], w->t[j], f.W, f.b);
    memset(f.C, 0, sizeof f.C);
    acal_real r[2], Jg[2 * ACAL_NUM_GLOBAL], Jx[6], Xc[3], d[3], cj[3];
    if (acal_residual(cam, &f, p->tpoint[o->point], o->u, o->v, r, Jg, Jx)) return -1;
    c += r[0] * r[0] + r[1] * r[1];
    if (!S) continue;
    acal_mat3_vec_add(w->R[j], xbar, w->t[j], cj);
    acal_mat3_vec_add(w->R[j], p->tpoint[o->point], w->t[j], Xc);
    acal_vec3_sub(Xc, cj, d);
    acal_real Jv[2][6];
    for (int row = 0; row < 2; row++) { /* dr/dX_c = Jx W^T, times [-[d]x | I] */
      acal_real g[3];
      acal_mat3_vec(w->R[j], Jx + 3 * row, g);
      acal_vec3_cross(d, g, Jv[row]); /* g^T (-[d]x) = (d x g)^T */
      for (int a = 0; a < 3; a++) Jv[row][3 + a] = g[a];
    }
    acal_real *A = w->Av[j], *B = w->Bv[j], *e = w->ae[j];
    for (int a = 0; a < 6; a++) {
      for (int b = 0; b < 6; b++) A[6 * a + b] += Jv[0][a] * Jv[0][b] + Jv[1][a] * Jv[1][b];
      for (int b = 0; b < mc; b++) B[mc * a + b] += Jv[0][a] * Jg[act[b]] + Jv[1][a] * Jg[ACAL_NUM_GLOBAL + act[b]];
      e[a] -= Jv[0][a] * r[0] + Jv[1][a] * r[1];
    }
    for (int a = 0; a < mc; a++) {
      for (int b = 0; b < mc; b++)
        S[mc * a + b] += Jg[act[a]] * Jg[act[b]] + Jg[ACAL_NUM_GLOBAL + act[a]] * Jg[ACAL_NUM_GLOBAL + act[b]];
      rhs[a] -= Jg[act[a]] * r[0] + Jg[ACAL_NUM_GLOBAL + act[a]] * r[1];
    }
  }
  *cost = c;
  if (!S) return 0;
  for (int j = 0; j < NS; j++) { /* each view eliminated: S -= B^T A^-1 B, rhs -= B^T A^-1 e */
    if (w->npt[j] < 4) continue;
    acal_real *A = w->Av[j], *B = w->Bv[j], Ai[36], work[36], e[6];
    memcpy(e, w->ae[j], sizeof e);
    for (int a = 0; a < 6; a++) A[7 * a] *= 1 + lambda;
    if (acal_spd_inverse(6, A, Ai, work)) return -1;
    for (int a = 0; a < 6; a++) {
      w->ae[j][a] = 0;
      for (int b = 0; b < 6; b++) w->ae[j][a] += Ai[6 * a + b] * e[b];
      for (int d = 0; d < mc; d++) {
        acal_real v = 0;
        for (int b = 0; b < 6; b++) v += Ai[6 * a + b] * B[mc * b + d];
        w->aB[j][mc * a + d] = v;
      }
    }
    for (int a = 0; a < mc; a++) {
      for (int d = 0; d < mc; d++)
        for (int b = 0; b < 6; b++) S[mc * a + d] -= B[mc * b + a] * w->aB[j][mc * b + d];
      for (int b = 0; b < 6; b++) rhs[a] -= B[mc * b + a] * w->ae[j][b];
    }
  }
  return 0;
}

/* The decoupled estimate's first step: the camera and lens of model o and
 * the views' poses refined on the target's views alone (Levenberg-Marquardt
 * over the camera, each view's 6x6 block eliminated as a point's 3x3 is in
 * (22)-(23)). */
static acal_status views_refine(const acal_problem *p, int k, acal_model model, acal_workspace *ws,
                                acal_target_start_work *w, acal_camera *cam, int max_iterations) {
  acal_workspace_set_model(ws, model);
  int act[ACAL_NUM_CAMERA], mc = 0;
  for (int a = 0; a < ws->m; a++)
    if (ws->active[a] < ACAL_NUM_CAMERA) act[mc++] = ws->active[a];
  acal_real xbar[3] = {0, 0, 0};
  int n = 0;
  for (int i = 0; i < p->num_points; i++)
    if (acal_point_target(p, i) == k) { acal_vec3_add(xbar, p->tpoint[i], xbar); n++; }
  acal_vec3_div(xbar, (acal_real)n, xbar);
  acal_real S[ACAL_NUM_CAMERA * ACAL_NUM_CAMERA], rhs[ACAL_NUM_CAMERA], dc[ACAL_NUM_CAMERA], cost, lambda = R_C(1e-4);
  int failed = 0;
  if (views_normal(p, k, cam, act, mc, w, xbar, 0, NULL, NULL, &cost)) return ACAL_ERR_POINT_BEHIND;
  for (int it = 0; it < max_iterations; it++) {
    if (views_normal(p, k, cam, act, mc, w, xbar, lambda, S, rhs, &cost)) return ACAL_ERR_POINT_BEHIND;
    for (int a = 0; a < mc; a++) S[(mc + 1) * a] *= 1 + lambda;
    if (acal_spd_solve(mc, S, rhs, dc)) return ACAL_ERR_SINGULAR;
    /* the trial: camera and views moved */
    acal_camera trial = *cam;
    for (int a = 0; a < mc; a++) *acal_camera_param(&trial, act[a]) += dc[a];
    acal_target_start_work *t = w; /* the views are moved in place and moved back if the step fails */
    acal_real dv[6], newc;
    for (int j = 0; j < p->num_stations; j++) {
      if (t->npt[j] < 4) continue;
      for (int a = 0; a < 6; a++) {
        dv[a] = t->ae[j][a];
        for (int d = 0; d < mc; d++) dv[a] -= t->aB[j][mc * a + d] * dc[d];
      }
      acal_real cj[3], E[9], y[3], z[3];
      acal_mat3_vec_add(t->R[j], xbar, t->t[j], cj);
      acal_rot_from_axis_angle(dv, E);
      acal_mat3_mul(E, t->R[j], t->R[j]);
      acal_rot_orthonormalize(t->R[j]);
      acal_vec3_sub(t->t[j], cj, y);
      acal_mat3_vec(E, y, z);
      for (int a = 0; a < 3; a++) t->t[j][a] = z[a] + cj[a] + dv[3 + a];
      /* stash the step to undo it: ae[j] holds it now */
      for (int a = 0; a < 6; a++) t->ae[j][a] = dv[a];
    }
    if (!views_normal(p, k, &trial, act, mc, w, xbar, 0, NULL, NULL, &newc) && newc < cost) {
      *cam = trial;
      failed = 0;
      lambda = lambda > R_C(1e-9) ? lambda / 3 : lambda;
      if (cost - newc < R_C(1e-8) * cost + ACAL_EPS) break; /* far below a sigma's change of the cost */
      continue;
    }
    for (int j = 0; j < p->num_stations; j++) { /* undo: the inverse of each view's step */
      if (t->npt[j] < 4) continue;
      acal_real cj[3], E[9], y[3], z[3], wneg[3] = {-t->ae[j][0], -t->ae[j][1], -t->ae[j][2]};
      for (int a = 0; a < 3; a++) t->t[j][a] -= t->ae[j][3 + a];
      acal_mat3_vec_add(t->R[j], xbar, t->t[j], cj); /* the moved centroid: the pivot the step turned about */
      acal_rot_from_axis_angle(wneg, E);
      acal_mat3_mul(E, t->R[j], t->R[j]);
      acal_rot_orthonormalize(t->R[j]);
      acal_vec3_sub(t->t[j], cj, y);
      acal_mat3_vec(E, y, z);
      for (int a = 0; a < 3; a++) t->t[j][a] = z[a] + cj[a];
    }
    /* at the minimum every step fails: a few at growing damping say so */
    lambda *= 10;
    if (++failed >= 4) break;
  }
  return ACAL_OK;
}

/* The targets' poses in <c0> averaged over every view (the rotations'
 * chordal mean, the translations' mean), for the decoupled estimate. */
static void pose_averaged(const acal_problem *p, const acal_result *res, const acal_target_start_work *w, acal_real s,
                          acal_target_pose *tp) {
  acal_real M[9] = {0}, t[3] = {0, 0, 0};
  int n = 0;
  for (int j = 0; j < p->num_stations; j++) {
    if (w->npt[j] < 4) continue;
    acal_target_pose q;
    pose_in_c0(p, res, j, w->R[j], w->t[j], s, &q);
    for (int a = 0; a < 9; a++) M[a] += q.R[a];
    acal_vec3_add(t, q.t, t);
    n++;
  }
  acal_rot_orthonormalize(M);
  acal_pose_copy(M, t, tp->R, tp->t);
  acal_vec3_div(tp->t, (acal_real)n, tp->t);
  tp->scale = s;
  tp->used = 1;
}

/* The decoupled estimate's last step: the targets' poses (and a free
 * scale) refined through the robot chain with the camera and the hand-eye
 * held (Gauss-Newton on the targets' blocks alone): where the board is,
 * seen through the measured poses, which is what predicts new stations. */
static acal_status target_through_chain(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  acal_real zero[ACAL_NUM_GLOBAL] = {0}, rhs[ACAL_NUM_GLOBAL], cost;
  int extra;
  acal_workspace_set_model(ws, o->model);
  res->camera.residual = ACAL_RESIDUAL_IMAGE;
  acal_status st = acal_target_check(p, ws, res, &extra);
  for (int it = 0; it < 10 && st == ACAL_OK; it++) {
    st = acal_normal_equations(p, res, ws, &cost);
    if (st) break;
    if (acal_target_reduce(ws, p->num_points, 0, ws->S, rhs)) return ACAL_ERR_TARGET_DEGENERATE;
    acal_target_back(ws, p->num_points, zero);
    acal_target_apply(p, ws, res, 1, res->target, res->X);
  }
  return st;
}

/* The decoupled estimate's covariance of the globals: the jackknife over
 * the stations (each view left out in turn, the camera and the hand-eye
 * estimated again): (n - 1) / n sum (x_j - mean)(x_j - mean)^T, the
 * rotation as R_cg's body increment log(R_cg^T R_cg,j).  Like the
 * station-clustered covariance it takes whatever the stations share (the
 * robot's pose error) from the data.  Into res->cov_global. */
static acal_status decoupled_jackknife(const acal_problem *p, const acal_options *o, acal_workspace *ws,
                                       acal_target_start_work *w, int k, acal_result *res) {
  const acal_camera cam0 = res->camera;
  acal_real R0[9], t0[3], s, misfit;
  acal_pose_copy(res->R_cg, res->t_cg, R0, t0);
  const int S = p->num_stations;
  memcpy(w->R0, w->R, sizeof(w->R[0]) * (size_t)S);
  memcpy(w->t0, w->t, sizeof(w->t[0]) * (size_t)S);
  int n = 0;
  acal_status st = ACAL_OK;
  for (int j = 0; j < S && st == ACAL_OK; j++) {
    if (w->npt[j] < 4) continue;
    const uint16_t keep = w->npt[j];
    w->npt[j] = 0;
    acal_camera cam = cam0;
    /* to convergence (3-6 iterations from the full data's optimum): two
     * steps alone understate the spread (u0's halves' difference 2.8 of the
     * combined sigma on rwhe-kuka1, 1.7 converged) */
    st = views_refine(p, k, o->model, ws, w, &cam, 50);
    if (st == ACAL_OK) st = hand_eye(p, o, w, res, &s, &misfit);
    w->npt[j] = keep;
    memcpy(w->R, w->R0, sizeof(w->R[0]) * (size_t)S);
    memcpy(w->t, w->t0, sizeof(w->t[0]) * (size_t)S);
    if (st) break;
    acal_real *x = w->sample[n++], D[9], v[3];
    for (int a = 0; a < ACAL_NUM_CAMERA; a++) x[a] = *acal_camera_param(&cam, a);
    acal_mat3_tmul(R0, res->R_cg, D);
    acal_rot_to_axis_angle(D, v);
    for (int a = 0; a < 3; a++) { x[ACAL_P_W1 + a] = v[a]; x[ACAL_P_T1 + a] = res->t_cg[a]; }
  }
  res->camera = cam0;
  acal_pose_copy(R0, t0, res->R_cg, res->t_cg);
  if (st) return st;
  if (n < 3) return ACAL_ERR_NO_REDUNDANCY;
  acal_real mean[ACAL_NUM_GLOBAL] = {0};
  for (int q = 0; q < n; q++)
    for (int a = 0; a < ACAL_NUM_GLOBAL; a++) mean[a] += w->sample[q][a] / (acal_real)n;
  acal_workspace_set_model(ws, o->model);
  for (int a = 0; a < ACAL_NUM_GLOBAL * ACAL_NUM_GLOBAL; a++) res->cov_global[a] = 0;
  for (int a = 0; a < ws->m; a++)
    for (int b = 0; b < ws->m; b++) {
      const int ga = ws->active[a], gb = ws->active[b];
      acal_real c = 0;
      for (int q = 0; q < n; q++) c += (w->sample[q][ga] - mean[ga]) * (w->sample[q][gb] - mean[gb]);
      res->cov_global[ga * ACAL_NUM_GLOBAL + gb] = c * (acal_real)(n - 1) / (acal_real)n;
    }
  acal_covariance_global_sigmas(res);
  res->summary.sigma_kind = ACAL_SIGMA_JACKKNIFE;
  return ACAL_OK;
}

acal_status acal_start_target_jackknife(const acal_problem *p, const acal_options *o, acal_workspace *ws,
                                        acal_result *res) {
  int views;
  const int k = acal_start_target_choice(p, &views);
  if (k < 0) return ACAL_ERR_TARGET_VIEWS;
  return decoupled_jackknife(p, o, ws, &ws->tstart, k, res);
}

/* The station that sees most of target k, station 0 if it sees 4 of them. */
static int best_view(const acal_problem *p, const uint16_t *n) {
  int jb = 0;
  for (int j = 1; j < p->num_stations; j++)
    if (n[j] > n[jb]) jb = j;
  return n[0] >= 4 ? 0 : jb;
}

acal_status acal_start_target(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res || !p->finished || !acal_model_name(o->model)) return ACAL_ERR_ARGUMENT;
  acal_summary *sm = &res->summary;
  memset(sm, 0, sizeof *sm);
  res->has_covariance = 0;
  acal_workspace_reset(ws);
  res->model = o->model;
  res->num_points = p->num_points;
  res->num_targets = 0;
  const int N = p->num_points;
  {
    int32_t total[ACAL_MAX_POINTS];
    for (int i = 0; i < N; i++) total[i] = 0;
    for (int q = 0; q < p->num_obs; q++) total[p->obs[q].point]++;
    for (int i = 0; i < N; i++)
      if (total[i] == 1 && acal_point_target(p, i) < 0) return ACAL_ERR_POINT_SEEN_RARELY; /* a free point seen once */
  }
  int views;
  const int k = acal_start_target_choice(p, &views);
  sm->start_pairs = views;
  if (k < 0 || views < 2) return ACAL_ERR_TARGET_VIEWS;
  plane_frame pl;
  target_plane(p, k, &pl);
  if (!pl.planar) return ACAL_ERR_TARGET_NOT_PLANAR;

  /* 2-3. the homographies and the intrinsics */
  acal_target_start_work *w = &ws->tstart;
  count_views(p, k, w->npt);
  acal_camera *cam = &res->camera;
  /* a gap of 1e-5 in the eigenvalues, in float too (100 times its rounding
   * there): alike views stay below it, two orientations clear it */
  if (zhang(p, k, &pl, w->npt, views, cam, R_C(1e-5)))
    return ACAL_ERR_TARGET_VIEWS;
  const acal_real fzhang = cam->fx;

  /* 4. the views' poses */
  for (int j = 0; j < p->num_stations; j++)
    if (w->npt[j] >= 4 && (!p->stations[j].has_pose || view_pose(p, k, j, &pl, cam, w->R[j], w->t[j]))) w->npt[j] = 0;

  /* the decoupled estimate: the camera from the views alone first */
  acal_status st;
  if (o->decoupled) {
    acal_camera_restrict(cam, o->model);
    cam->residual = ACAL_RESIDUAL_IMAGE;
    st = views_refine(p, k, o->model, ws, w, cam, 50);
    if (st) return st;
  }

  /* 5. the hand-eye transform */
  acal_real s = 1, misfit = 0;
  st = hand_eye(p, o, w, res, &s, &misfit);
  sm->start_angle_error_deg = misfit / DEG;
  if (st) return st;

  /* 6. the points: triangulated (a target's point seen once stays at 0 for
   * its target's fit), the targets' poses fitted to them, then each planar
   * target's pose from its best view instead, the chosen one's scale s */
  for (int i = 0; i < N; i++) {
    res->X[i][0] = res->X[i][1] = res->X[i][2] = 0;
    if (acal_start_triangulate(p, res, i) && acal_point_target(p, i) < 0) return ACAL_ERR_POINT_SEEN_RARELY;
  }
  st = acal_target_fit(p, res, o->target_scale_free);
  if (st) return st;
  const int ref = best_view(p, w->npt);
  sm->reference_station = ref;
  if (o->decoupled) pose_averaged(p, res, w, s, &res->target[k]);
  else pose_in_c0(p, res, ref, w->R[ref], w->t[ref], s, &res->target[k]);
  for (int t = 0; t < p->num_targets; t++) {
    if (t == k || o->target_scale_free) continue; /* another print's scale: the fit's */
    plane_frame pt;
    acal_real R[9], tt[3];
    count_views(p, t, w->npt); /* the views' poses are used up */
    target_plane(p, t, &pt);
    const int j = best_view(p, w->npt);
    if (pt.planar && w->npt[j] >= 4 && p->stations[j].has_pose && !view_pose(p, t, j, &pt, cam, R, tt))
      pose_in_c0(p, res, j, R, tt, 1, &res->target[t]);
  }
  acal_target_model_points(p, res, res->target, res->X);

  if (o->decoupled) { /* the estimate itself: no refinement through the robot chain */
    st = target_through_chain(p, o, ws, res);
    if (st) return st;
    res->model = o->model;
    acal_rot_to_rpy(res->R_cg, res->rpy);
    sm->start_used = ACAL_START_TARGET;
    sm->start_pairs = views;
    sm->start_focal_px = fzhang;
    sm->start_angle_error_deg = misfit / DEG;
    return acal_start_check_front(p, res, NULL);
  }
  /* a short refinement without distortion: the start's own */
  acal_options oc = *o;
  oc.model = ACAL_MODEL_NONE;
  oc.residual = ACAL_RESIDUAL_IMAGE;
  oc.max_iterations = 10;
  st = acal_refine(p, &oc, ws, res);
  if (st) return st;
  st = acal_start_check_front(p, res, NULL);
  if (st) return st;
  res->model = o->model;
  acal_rot_to_rpy(res->R_cg, res->rpy);
  sm->start_used = ACAL_START_TARGET;
  sm->start_pairs = views;
  sm->start_focal_px = fzhang;
  sm->start_angle_error_deg = misfit / DEG;
  sm->reference_station = ref;
  return ACAL_OK;
}

#else
acal_status acal_start_target(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  (void)p; (void)o; (void)ws; (void)res;
  return ACAL_ERR_NOT_BUILT;
}
#endif
