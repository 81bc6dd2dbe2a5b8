/* SPDX-License-Identifier: Apache-2.0 */
/* The paper's simulated cell, Sec. IV-A: f about 500 px, camera 68 mm from the
 * flange with a non-trivial rotation, points about 180 mm in front, robot
 * noise along/about Y_g applied to the true motion, image noise, and the
 * distortion models M0/M1/M2 at the paper's magnitudes. */
#include "sim.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/* splitmix64 walks s0 + k*golden: start each seed at a scrambled offset so
 * that neighbouring seeds do not give shifted copies of one stream. */
void sim_rng_seed(sim_rng *r, uint64_t seed) { r->s = mix64(mix64(seed) + 0x632BE59BD9B4E019ull); r->has_spare = 0; }

static uint64_t next(sim_rng *r) { return mix64(r->s += 0x9E3779B97F4A7C15ull); }

double sim_uniform(sim_rng *r) { return (double)(next(r) >> 11) * (1.0 / 9007199254740992.0); }

double sim_gauss(sim_rng *r) {
  if (r->has_spare) { r->has_spare = 0; return r->spare; }
  double u, v, s;
  do {
    u = 2 * sim_uniform(r) - 1;
    v = 2 * sim_uniform(r) - 1;
    s = u * u + v * v;
  } while (s >= 1 || s == 0);
  double m = sqrt(-2 * log(s) / s);
  r->spare = v * m; r->has_spare = 1;
  return u * m;
}

int sim_parse_motions(const char *w, sim_motions *out) {
  if (!strcmp(w, "minimal")) *out = SIM_MINIMAL;
  else if (!strcmp(w, "initial")) *out = SIM_INITIAL;
  else if (!strcmp(w, "large")) *out = SIM_LARGE;
  else if (!strcmp(w, "rotated")) *out = SIM_ROTATED;
  else return -1;
  return 0;
}

const char *sim_motions_name(sim_motions m) {
  return m == SIM_MINIMAL ? "minimal" : m == SIM_INITIAL ? "initial" : m == SIM_ROTATED ? "rotated" : "large";
}

int sim_parse_lens(const char *w, acal_model *out) {
  const acal_lens_info *paper = &acal_lenses[ACAL_LENS_PAPER]; /* Mk: its k-th model */
  if (w[0] == 'M' && w[1] >= '0' && w[1] < '0' + paper->num_models && !w[2]) { *out = paper->models[w[1] - '0']; return 0; }
  return acal_model_parse(w, ACAL_LENS_PAPER, out);
}

void sim_config_default(sim_config *c) {
  memset(c, 0, sizeof *c);
  c->points = 2;
  c->motions = SIM_INITIAL;
  c->model = ACAL_MODEL_NONE;
  c->noise_px = 0.5;
  c->robot_t_mm = 0.05;
  c->robot_r_deg = 0.03;
  c->seed = 1;
  c->width = 640;
  c->height = 480;
  c->rot_scale = c->depth_scale = c->spread_scale = 1;
  c->cap_deg = 15;
  c->plan = NULL;
  c->lens = ACAL_LENS_PAPER;
  /* cv2.calibrateCamera on rwhe-kuka1 (its README) */
  c->opencv[0] = -0.115050; c->opencv[1] = 0.163432; c->opencv[2] = 0.000311; c->opencv[3] = 0.000261; c->opencv[4] = -0.057680;
}

void sim_config_static_camera(sim_config *c) {
  sim_config_default(c);
  c->mount = ACAL_MOUNT_EYE_TO_HAND;
  c->points = 12;
  c->model = ACAL_MODEL_RADIAL;
  c->noise_px = 0.3;
}

int sim_inject_outliers(acal_problem *p, double fraction, double min_px, double max_px, uint64_t seed,
                        unsigned char *flags) {
  sim_rng rng;
  sim_rng_seed(&rng, seed ^ 0x5eedull);
  int n = 0;
  for (int k = 0; k < p->num_obs; k++) {
    int out = sim_uniform(&rng) < fraction;
    if (flags) flags[k] = (unsigned char)out;
    if (!out) continue;
    double a = 2 * 3.14159265358979323846 * sim_uniform(&rng);
    double mag = min_px + (max_px - min_px) * sim_uniform(&rng);
    acal_real du = (acal_real)(mag * cos(a)), dv = (acal_real)(mag * sin(a)), u = p->obs[k].u, v = p->obs[k].v;
    /* a gross error still inside the image (a session must hold no pixel outside it): mirrored at the edge */
    if (!acal_problem_pixel_inside(p, u + du, v)) du = -du;
    if (!acal_problem_pixel_inside(p, u, v + dv)) dv = -dv;
    p->obs[k].u = u + du;
    p->obs[k].v = v + dv;
    n++;
  }
  return n;
}


/* A station as a motion of the gripper relative to station 0, expressed in
 * the station-0 gripper frame: rotation (axis-angle, rad) then translation. */
typedef struct { double w[3], d[3]; } motion;

static double g_rs = 1, g_ds = 1; /* scales of the motion set being built */

static int add_motion(motion *m, int n, int max, double wx, double wy, double wz,
                      double dx, double dy, double dz) {
  if (n >= max) return n;
  wx *= g_rs; wy *= g_rs; wz *= g_rs; dz *= g_ds;
  m[n].w[0] = wx; m[n].w[1] = wy; m[n].w[2] = wz;
  m[n].d[0] = dx; m[n].d[1] = dy; m[n].d[2] = dz;
  return n + 1;
}

static int make_motions(sim_motions set, motion *m, int max, double rs, double ds) {
  int n = 0;
  g_rs = rs; g_ds = ds;
  n = add_motion(m, n, max, 0, 0, 0, 0, 0, 0); /* station 0 */
  if (set == SIM_MINIMAL) {
    /* Lemma 1: 5 translations, no more than 3 coplanar; 2 compound motions */
    n = add_motion(m, n, max, 0, 0, 0, 20, 0, 0);
    n = add_motion(m, n, max, 0, 0, 0, 0, 20, 0);
    n = add_motion(m, n, max, 0, 0, 0, 0, 0, 20);
    n = add_motion(m, n, max, 0, 0, 0, 15, 15, 15);
    n = add_motion(m, n, max, 0, 0, 0, -15, 10, -10);
    n = add_motion(m, n, max, 8 * ACAL_DEG2RAD, 0, 0, 0, 0, 0);
    n = add_motion(m, n, max, 0, 8 * ACAL_DEG2RAD, 0, 0, 0, 0);
  } else if (set == SIM_INITIAL) {
    /* translations along and rotations about the gripper axes */
    for (int a = 1; a <= 4; a++)
      for (int s = -1; s <= 1; s += 2) {
        double d = 15.0 * a * s, r = 3.0 * a * s * ACAL_DEG2RAD;
        n = add_motion(m, n, max, 0, 0, 0, d, 0, 0);
        n = add_motion(m, n, max, 0, 0, 0, 0, d, 0);
        n = add_motion(m, n, max, 0, 0, 0, 0, 0, 0.67 * d);
        n = add_motion(m, n, max, r, 0, 0, 0, 0, 0);
        n = add_motion(m, n, max, 0, r, 0, 0, 0, 0);
        n = add_motion(m, n, max, 0, 0, 1.5 * r, 0, 0, 0);
      }
  } else {
    /* about 143 stations: a translation grid at three depths, and rotations
     * about each gripper axis at three depths */
    for (int z = -1; z <= 1; z++)
      for (int y = -2; y <= 2; y++)
        for (int x = -2; x <= 2; x++)
          if (x || y || z) n = add_motion(m, n, max, 0, 0, 0, 40.0 * x, 30.0 * y, 40.0 * z);
    static const double ang[4] = {3, 6, 9, 12};
    for (int z = -1; z <= 1; z++)
      for (int k = 0; k < 4; k++)
        for (int s = -1; s <= 1; s += 2) {
          if (z == 0 && k == 3) continue;
          n = add_motion(m, n, max, s * ang[k] * ACAL_DEG2RAD, 0, 0, 0, 0, 40.0 * z);
          n = add_motion(m, n, max, 0, s * ang[k] * ACAL_DEG2RAD, 0, 0, 0, 40.0 * z);
          n = add_motion(m, n, max, 0, 0, s * 2 * ang[k] * ACAL_DEG2RAD, 0, 0, 40.0 * z);
        }
  }
  return n;
}

/* SIM_ROTATED: the camera on a sphere cap around the points' centre
 * (0, 0, 180) in <c0>, looking at it, at 180 mm +- 20% (one radius would
 * make every motion a rotation about the centre, which leaves the scale of
 * the scene, and t_cg along it, undetermined); the gripper motion
 * M = H_cg T_c0cj H_cg^-1 in the station-0 gripper frame. */
static int make_rotated(motion *m, int max, double cap, const acal_result *truth) {
  enum { NS = 25 };
  int n = 0;
  for (int k = 0; k < NS && n < max; k++, n++) {
    double th = k ? cap * (0.5 + 0.5 * k / (NS - 1.0)) * ACAL_DEG2RAD : 0, ph = k * 137.50776 * ACAL_DEG2RAD;
    double ps = k ? 0.8 * cap * sin(k * 2.39996 + 1) * ACAL_DEG2RAD : 0;
    acal_real tilt[3] = {(acal_real)(-sin(ph) * th), (acal_real)(cos(ph) * th), 0}; /* e_z x d, |.| = th */
    acal_real roll[3] = {0, 0, (acal_real)ps}, Rt[9], Rr[9], Rc[9], T[9], Rm[9];
    acal_rot_from_axis_angle(tilt, Rt);
    acal_rot_from_axis_angle(roll, Rr);
    acal_mat3_mul(Rt, Rr, Rc);
    acal_real rho = (acal_real)(k ? 180 * (1 + 0.35 * sin(k * 1.7)) : 180);
    acal_real C[3] = {-rho * Rt[2], -rho * Rt[5], 180 - rho * Rt[8]}; /* P - rho d, d = Rt e_z */
    acal_mat3_mul(truth->R_cg, Rc, T);
    acal_mat3_mul_bt(T, truth->R_cg, Rm);
    acal_real a[3], b[3];
    acal_mat3_vec(Rm, truth->t_cg, a);
    acal_mat3_vec(truth->R_cg, C, b);
    acal_real w[3];
    acal_rot_to_axis_angle(Rm, w);
    for (int q = 0; q < 3; q++) {
      m[n].w[q] = (double)w[q];
      m[n].d[q] = (double)(b[q] - a[q] + truth->t_cg[q]);
    }
  }
  return n;
}

static void mat_from_w(const double w[3], acal_real R[9]) {
  acal_real wr[3] = {(acal_real)w[0], (acal_real)w[1], (acal_real)w[2]};
  acal_rot_from_axis_angle(wr, R);
}

/* Robot base frame: flange at (600, 0, 450) mm looking down at station 0. */
static const acal_real R0[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1}, t0[3] = {600, 0, 450};

void sim_base_pose(acal_real R[9], acal_real t[3]) {
  memcpy(R, R0, sizeof R0);
  memcpy(t, t0, sizeof t0);
}

void sim_station_frame(int mount, const acal_result *truth, const acal_real R_bg[9], const acal_real t_bg[3], acal_station_frame *f) {
  acal_station_frame_mount(mount, truth->R_cg, truth->t_cg, R0, t0, R_bg, t_bg, f);
}

/* The static-camera cell (sim_config.mount eye-to-hand): the points' box
 * centre at station 0, 110 mm in front of the flange, and the camera 700 mm
 * from it on a stand, looking up at it about 16 deg. */
static const acal_real P_e2h[3] = {600, 0, 340};

static void e2h_camera(acal_real R_cb[9], acal_real t_cb[3]) {
  const double u[3] = {0.8, -0.3, -0.25}, up[3] = {0, 0, 1};
  double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]), z[3], x[3], y[3];
  for (int k = 0; k < 3; k++) { z[k] = -u[k] / n; t_cb[k] = (acal_real)(P_e2h[k] + 700 * u[k] / n); }
  /* x = z x up: the image's v axis points down in the cell */
  x[0] = z[1] * up[2] - z[2] * up[1]; x[1] = z[2] * up[0] - z[0] * up[2]; x[2] = z[0] * up[1] - z[1] * up[0];
  n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  for (int k = 0; k < 3; k++) x[k] /= n;
  y[0] = z[1] * x[2] - z[2] * x[1]; y[1] = z[2] * x[0] - z[0] * x[2]; y[2] = z[0] * x[1] - z[1] * x[0];
  for (int r = 0; r < 3; r++) {
    R_cb[3 * r] = (acal_real)x[r]; R_cb[3 * r + 1] = (acal_real)y[r]; R_cb[3 * r + 2] = (acal_real)z[r];
  }
}

/* Static-camera motions, given in the camera's axes: a rotation of the
 * gripper about the points' centre, then a translation (mm). */
static int make_e2h(sim_motions set, motion *m, int max, double cap) {
  int n = add_motion(m, 0, max, 0, 0, 0, 0, 0, 0);
  if (set == SIM_ROTATED) { /* every station rotated: tilts, rolls, depths all different */
    for (int k = 1; k < 25; k++) {
      double th = cap * (0.5 + 0.5 * k / 24.0) * ACAL_DEG2RAD, ph = k * 137.50776 * ACAL_DEG2RAD;
      double ps = 0.8 * cap * sin(k * 2.39996 + 1) * ACAL_DEG2RAD;
      n = add_motion(m, n, max, -sin(ph) * th, cos(ph) * th, ps, 40 * sin(k * 0.9), 30 * cos(k * 1.3), 150 * sin(k * 1.7));
    }
    return n;
  }
  /* the paper's kind (SIM_INITIAL, and the others): translations along and
   * rotations about the camera's axes through the points */
  for (int a = 1; a <= 4; a++)
    for (int s = -1; s <= 1; s += 2) {
      double d = 30.0 * a * s, r = 5.0 * a * s * ACAL_DEG2RAD; /* the points over most of the image */
      n = add_motion(m, n, max, 0, 0, 0, 1.1 * d, 0, 0);
      n = add_motion(m, n, max, 0, 0, 0, 0, 0.8 * d, 0);
      n = add_motion(m, n, max, 0, 0, 0, 0, 0, 1.2 * d);
      n = add_motion(m, n, max, r, 0, 0, 0, 0, 0);
      n = add_motion(m, n, max, 0, r, 0, 0, 0, 0);
      n = add_motion(m, n, max, 0, 0, 1.5 * r, 0, 0, 0);
    }
  return n;
}

int sim_observe(const sim_config *c, const acal_result *truth, sim_rng *rng, const acal_real Rj[9], const acal_real tj[3],
                int station, int *point, acal_real *u, acal_real *v) {
  /* the robot really goes to T_bg_j * noise (along / about Y_g); the caller records the nominal pose */
  acal_real Rt[9], tt[3];
  memcpy(Rt, Rj, sizeof Rt);
  memcpy(tt, tj, sizeof tt);
  if (station != 0) {
    double wn[3] = {0, c->robot_r_deg * ACAL_DEG2RAD * sim_gauss(rng), 0};
    acal_real Rn[9], dn[3] = {0, (acal_real)(c->robot_t_mm * sim_gauss(rng)), 0}, dt[3];
    for (int k = 0; c->robot_all_axes && k < 3; k += 2) {
      wn[k] = c->robot_r_deg * ACAL_DEG2RAD * sim_gauss(rng);
      dn[k] = (acal_real)(c->robot_t_mm * sim_gauss(rng));
    }
    mat_from_w(wn, Rn);
    acal_mat3_mul(Rj, Rn, Rt);
    acal_mat3_vec(Rj, dn, dt);
    for (int k = 0; k < 3; k++) tt[k] += dt[k];
    for (int k = 0; c->pose_error && k < 3; k++) {
      c->pose_error[station][k] = (double)dn[k];
      c->pose_error[station][3 + k] = wn[k];
    }
  } else if (c->pose_error) memset(c->pose_error[0], 0, sizeof c->pose_error[0]);
  acal_station_frame f;
  sim_station_frame(c->mount, truth, Rt, tt, &f);
  if (c->observe) return c->observe(c->observe_ctx, truth, &f, station, point, u, v);
  int n = 0;
  for (int i = 0; i < truth->num_points; i++) {
    acal_real uu, vv;
    if (acal_project_pixel(&truth->camera, &f, truth->X[i], &uu, &vv)) continue;
    uu += (acal_real)(c->noise_px * sim_gauss(rng));
    vv += (acal_real)(c->noise_px * sim_gauss(rng));
    if (uu < 0 || vv < 0 || uu > c->width - 1 || vv > c->height - 1) continue; /* out of view */
    point[n] = i; u[n] = uu; v[n] = vv; n++;
  }
  return n;
}

int sim_generate(const sim_config *c, acal_problem *p, acal_result *truth, char *err, size_t errlen) {
  enum { MAXM = 256 };
  static motion mv[MAXM];
  const int e2h = c->mount == ACAL_MOUNT_EYE_TO_HAND;
  int nm = c->plan ? c->plan->num_stations
           : e2h ? make_e2h(c->motions, mv, MAXM, c->cap_deg)
                 : make_motions(c->motions, mv, MAXM, c->rot_scale, c->depth_scale);
  if (c->points < 1 || c->points > ACAL_MAX_POINTS) {
    snprintf(err, errlen, "--points must be 1..%d (ACAL_MAX_POINTS)", ACAL_MAX_POINTS);
    return -1;
  }
  if (nm > ACAL_MAX_STATIONS) {
    snprintf(err, errlen, "motion set has %d stations, ACAL_MAX_STATIONS is %d", nm, ACAL_MAX_STATIONS);
    return -1;
  }
  sim_rng rng;
  sim_rng_seed(&rng, c->seed);
  memset(truth, 0, sizeof *truth);
  acal_camera *cam = &truth->camera;
  cam->fx = e2h ? 1200 : 500; cam->fy = e2h ? 1206 : 503; cam->u0 = c->width / 2.0 - 3.5; cam->v0 = c->height / 2.0 + 2.25;
  /* distortion magnitudes of Sec. IV-A-3 at the image corner: M1 radial 6.6 px;
   * M2 radial 12.0 px and tangential 2.3 px */
  double rx = c->width / 2.0, ry = c->height / 2.0, rc = sqrt(rx * rx + ry * ry);
  if (c->model == ACAL_MODEL_RADIAL) cam->k1 = (acal_real)(6.6 / (rc * rc * rc));
  if (c->model == ACAL_MODEL_FULL) {
    cam->k1 = (acal_real)(12.0 / (rc * rc * rc));
    double tx = 3 * rx * rx + ry * ry + 2 * rx * ry; /* |tangential| at the corner for p1 = p2 */
    cam->p1 = (acal_real)(2.3 / tx * 0.8);
    cam->p2 = (acal_real)(-2.3 / tx * 0.6);
  }
  truth->model = c->model;
  if (c->lens == ACAL_LENS_OPENCV) {
    cam->lens = ACAL_LENS_OPENCV;
    cam->k1 = (acal_real)c->opencv[0]; cam->k2 = (acal_real)c->opencv[1]; cam->p1 = (acal_real)c->opencv[2];
    cam->p2 = (acal_real)c->opencv[3]; cam->k3 = (acal_real)c->opencv[4];
    /* the smallest of the nested models that holds every coefficient set:
     * what model identification should find */
    truth->model = c->opencv[4] != 0 ? ACAL_MODEL_CV_K3
                   : c->opencv[2] != 0 || c->opencv[3] != 0 ? ACAL_MODEL_CV_P
                   : c->opencv[1] != 0 ? ACAL_MODEL_CV_K2
                   : c->opencv[0] != 0 ? ACAL_MODEL_CV_K1 : ACAL_MODEL_NONE;
  }
  acal_real rpy[3] = {(acal_real)(6 * ACAL_DEG2RAD), (acal_real)(-4 * ACAL_DEG2RAD), (acal_real)(92 * ACAL_DEG2RAD)};
  acal_rot_from_rpy(rpy, truth->R_cg);
  /* |t_cg| = 68 mm */
  truth->t_cg[0] = 40; truth->t_cg[1] = 20; truth->t_cg[2] = (acal_real)sqrt(68.0 * 68 - 40 * 40 - 20 * 20);
  truth->num_points = c->points;
  if (e2h) e2h_camera(truth->R_cg, truth->t_cg);
  acal_rot_to_rpy(truth->R_cg, truth->rpy);
  if (!c->plan && !e2h && c->motions == SIM_ROTATED) nm = make_rotated(mv, MAXM, c->cap_deg, truth);
  for (int i = 0; i < c->points; i++) {
    if (e2h) { /* in the flange frame, then in <c0>: X_c0 = T_bc^-1 T_bg0 X_g */
      acal_real Xg[3] = {(acal_real)(-35 + 70 * sim_uniform(&rng)), (acal_real)(-25 + 50 * sim_uniform(&rng)),
                         (acal_real)(95 + 30 * sim_uniform(&rng))}, Xb[3], dX[3];
      acal_mat3_vec(R0, Xg, Xb);
      for (int k = 0; k < 3; k++) dX[k] = Xb[k] + t0[k] - truth->t_cg[k];
      acal_mat3_tvec(truth->R_cg, dX, truth->X[i]);
    } else if (c->points <= 2) { /* the paper's two points, 16 mm apart */
      truth->X[i][0] = (acal_real)(i == 0 ? -8 : 8);
      truth->X[i][1] = 2;
      truth->X[i][2] = 180;
    } else {
      truth->X[i][0] = (acal_real)(c->spread_scale * (-55 + 110 * sim_uniform(&rng)));
      truth->X[i][1] = (acal_real)(c->spread_scale * (-40 + 80 * sim_uniform(&rng)));
      truth->X[i][2] = (acal_real)(170 + 20 * sim_uniform(&rng));
    }
  }
  acal_status st = acal_problem_init(p, ACAL_ABI);
  if (!st) st = acal_problem_set_image(p, c->width, c->height);
  if (!st && e2h) st = acal_problem_set_mount(p, ACAL_MOUNT_EYE_TO_HAND);
  if (st) { snprintf(err, errlen, "%s", acal_strerror(st)); return -1; }
  if (c->plan) { /* a plan made for this cell starts where the cell does */
    const acal_plan_station *s0 = &c->plan->st[0];
    acal_real D[9];
    acal_mat3_tmul(R0, s0->R_bg, D);
    double dt = fabs((double)(s0->t_bg[0] - t0[0])) + fabs((double)(s0->t_bg[1] - t0[1])) + fabs((double)(s0->t_bg[2] - t0[2]));
    if (c->plan->num_stations < 1 || acal_rot_angle(D) > 1e-4 || dt > 1e-2) {
      snprintf(err, errlen, "the plan's station 0 is not this cell's station 0 (plan made for another session?)");
      return -1;
    }
  }
  for (int j = 0; j < nm; j++) {
    acal_real Rj[9], tj[3];
    if (c->plan) {
      memcpy(Rj, c->plan->st[j].R_bg, sizeof Rj);
      memcpy(tj, c->plan->st[j].t_bg, sizeof tj);
    } else if (e2h) { /* T_bg_j: the motion about the points' centre, in the camera's axes */
      acal_real wc[3] = {(acal_real)mv[j].w[0], (acal_real)mv[j].w[1], (acal_real)mv[j].w[2]}, wb[3], Rm[9];
      acal_real dc[3] = {(acal_real)mv[j].d[0], (acal_real)mv[j].d[1], (acal_real)mv[j].d[2]}, db[3], a[3], q[3];
      acal_mat3_vec(truth->R_cg, wc, wb);
      acal_mat3_vec(truth->R_cg, dc, db);
      acal_rot_from_axis_angle(wb, Rm);
      acal_mat3_mul(Rm, R0, Rj);
      for (int k = 0; k < 3; k++) a[k] = t0[k] - P_e2h[k];
      acal_mat3_vec(Rm, a, q);
      for (int k = 0; k < 3; k++) tj[k] = q[k] + P_e2h[k] + db[k];
    } else { /* nominal pose T_bg_j = T_bg_0 * (Rm, d), the motion in station-0 gripper frame */
      acal_real Rm[9], d[3] = {(acal_real)mv[j].d[0], (acal_real)mv[j].d[1], (acal_real)mv[j].d[2]};
      mat_from_w(mv[j].w, Rm);
      acal_mat3_mul(R0, Rm, Rj);
      acal_mat3_vec(R0, d, tj);
      for (int k = 0; k < 3; k++) tj[k] += t0[k];
    }
    st = acal_problem_add_pose_matrix(p, j, Rj, tj);
    if (st) { snprintf(err, errlen, "station %d: %s", j, acal_strerror(st)); return -1; }
    static int pt[ACAL_MAX_POINTS];
    static acal_real us[ACAL_MAX_POINTS], vs[ACAL_MAX_POINTS];
    int n = sim_observe(c, truth, &rng, Rj, tj, j, pt, us, vs);
    if (n < 0) { snprintf(err, errlen, "station %d: observer failed", j); return -1; }
    for (int k = 0; k < n; k++) {
      st = acal_problem_add_obs(p, j, pt[k], us[k], vs[k]);
      if (st) { snprintf(err, errlen, "obs %d %d: %s", j, pt[k], acal_strerror(st)); return -1; }
    }
  }
  st = acal_problem_finish(p);
  if (st) { snprintf(err, errlen, "%s", acal_strerror(st)); return -1; }
  return 0;
}

int sim_write_session(FILE *f, const acal_problem *p, const char *comment) {
  fprintf(f, "acal-session 1\n");
  if (comment) fprintf(f, "# %s\n", comment);
  fprintf(f, "image %d %d\n", (int)p->width, (int)p->height);
  if (p->mount == ACAL_MOUNT_EYE_TO_HAND) fprintf(f, "mount eye-to-hand\n");
  for (int j = 0; j < p->num_stations; j++) {
    const acal_station *s = &p->stations[j];
    if (!s->has_pose) continue;
    acal_real q[4], R[9], t[3];
    acal_problem_pose(p, j, R, t);
    acal_rot_to_quat(R, q);
    fprintf(f, "pose %d %.9g %.9g %.9g %.12f %.12f %.12f %.12f\n", j, (double)t[0],
            (double)t[1], (double)t[2], (double)q[0], (double)q[1], (double)q[2], (double)q[3]);
  }
  for (int k = 0; k < p->num_targets; k++)
    if (p->targets[k].declared) fprintf(f, "target %d %s\n", k, p->targets[k].name);
  for (int i = 0; i < ACAL_MAX_POINTS; i++)
    if (acal_point_target(p, i) >= 0)
      fprintf(f, "tpoint %d %d %.9g %.9g %.9g\n", acal_point_target(p, i), i, (double)p->tpoint[i][0],
              (double)p->tpoint[i][1], (double)p->tpoint[i][2]);
  for (int k = 0; k < p->num_obs; k++) {
    const acal_obs *o = &p->obs[k];
    fprintf(f, "obs %d %d %.6f %.6f\n", o->station, o->point, (double)o->u, (double)o->v);
  }
  return ferror(f) ? -1 : 0;
}

int sim_run_active(const sim_config *c, const acal_result *truth, acal_active *act, const acal_active_config *cfg,
                   int *initial_stations, char *err, size_t errlen) {
  sim_rng rng;
  sim_rng_seed(&rng, c->seed ^ 0xac7ull);
  acal_real R0[9], t0[3];
  sim_base_pose(R0, t0);
  acal_status st = acal_active_start(act, cfg, R0, t0, c->width, c->height, ACAL_ABI);
  if (st) { snprintf(err, errlen, "%s", acal_strerror(st)); return -1; }
  static int pi[ACAL_MAX_POINTS];
  static uint16_t pts[ACAL_MAX_POINTS];
  static acal_real u[ACAL_MAX_POINTS], v[ACAL_MAX_POINTS];
  while (act->state == ACAL_ACTIVE_MOVE || act->state == ACAL_ACTIVE_COMPUTE) {
    if (act->state == ACAL_ACTIVE_COMPUTE) {
      if (act->phase == ACAL_PHASE_INITIAL && initial_stations) *initial_stations = act->num_stations - act->skipped;
      acal_active_compute(act);
      continue;
    }
    int n = sim_observe(c, truth, &rng, act->target_R, act->target_t, (act->phase == ACAL_PHASE_INITIAL && act->station == 0) ? 0 : 1, pi, u, v);
    for (int k = 0; k < n; k++) pts[k] = (uint16_t)pi[k];
    /* the simulated robot reports its nominal pose as measured; its error is in the images */
    st = acal_active_report(act, act->station, act->target_R, act->target_t, n, pts, u, v);
    if (st) { snprintf(err, errlen, "station %d: %s", (int)act->station, acal_strerror(st)); return -1; }
  }
  if (act->state != ACAL_ACTIVE_DONE) {
    snprintf(err, errlen, "the procedure %s: %s", acal_active_state_name(act->state), acal_strerror(act->status));
    return -1;
  }
  return 0;
}

static int cmp_u64(const void *a, const void *b) {
  uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
  return (x > y) - (x < y);
}

int sim_reorder_obs(const acal_problem *p, acal_problem *q, sim_order order, uint64_t seed, char *err, size_t errlen) {
  /* sort keys: (point, station) in the high bits for BY_POINT, a random
   * number for SHUFFLED, the position for AS_IS; the index in the low bits */
  uint64_t *key = malloc((size_t)(p->num_obs > 0 ? p->num_obs : 1) * sizeof *key);
  if (!key) { snprintf(err, errlen, "out of memory"); return -1; }
  sim_rng rng;
  sim_rng_seed(&rng, seed ^ 0x0bdeull);
  for (int k = 0; k < p->num_obs; k++) {
    uint64_t hi = order == SIM_ORDER_BY_POINT ? ((uint64_t)p->obs[k].point << 16 | p->obs[k].station)
                  : order == SIM_ORDER_SHUFFLED ? next(&rng) >> 32 : (uint64_t)k;
    key[k] = hi << 32 | (uint64_t)k;
  }
  qsort(key, (size_t)p->num_obs, sizeof *key, cmp_u64);
  /* a copy keeps everything the session said (mount, image, poses); only
   * the observations' order changes */
  *q = *p;
  for (int k = 0; k < p->num_obs; k++) q->obs[k] = p->obs[key[k] & 0xffffffffu];
  free(key);
  q->finished = 0;
  acal_status st = acal_problem_finish(q);
  if (st) { snprintf(err, errlen, "%s", acal_strerror(st)); return -1; }
  return 0;
}
