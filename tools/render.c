/* SPDX-License-Identifier: Apache-2.0 */
/* Renderer of the simulated scene and the tracked simulated camera. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include "render.h"
#include "common.h"

void render_config_default(render_config *rc) {
  rc->radius_mm = 3;
  rc->blur_px = 1;
  rc->noise_dn = 2;
  rc->vignetting = 0.3;
  rc->bg_dn = 200;
  rc->fg_dn = 40;
  rc->supersample = 6;
  rc->normal_c0[0] = 0; rc->normal_c0[1] = 0; rc->normal_c0[2] = -1;
  rc->tags = NULL;
  rc->num_tags = 0;
}

int render_true_centre(const acal_result *truth, const acal_station_frame *f, int i, acal_real *u, acal_real *v) {
  return acal_project_pixel(&truth->camera, f, truth->X[i], u, v); /* with its lens, the paper's or OpenCV's */
}

enum { PATCH = 512, MAXPIX = ACAL_MAX_FRAME_WIDTH * ACAL_MAX_FRAME_HEIGHT };
static float radiance[MAXPIX];    /* illumination x reflectance */
static float cov[PATCH * PATCH], tmp[PATCH * PATCH];

static void blur_patch(float *p, int w, int h, double sigma) {
  if (sigma <= 0) return;
  int r = (int)ceil(3 * sigma);
  float k[64];
  if (r > 31) r = 31;
  double s = 0;
  for (int i = -r; i <= r; i++) s += k[i + r] = (float)exp(-0.5 * i * i / (sigma * sigma));
  for (int i = 0; i <= 2 * r; i++) k[i] = (float)(k[i] / s);
  for (int y = 0; y < h; y++)
    for (int x = 0; x < w; x++) {
      float a = 0;
      for (int i = -r; i <= r; i++) { int xx = x + i < 0 ? 0 : x + i >= w ? w - 1 : x + i; a += k[i + r] * p[y * w + xx]; }
      tmp[y * w + x] = a;
    }
  for (int y = 0; y < h; y++)
    for (int x = 0; x < w; x++) {
      float a = 0;
      for (int i = -r; i <= r; i++) { int yy = y + i < 0 ? 0 : y + i >= h ? h - 1 : y + i; a += k[i + r] * tmp[yy * w + x]; }
      p[y * w + x] = a;
    }
}

/* The compensated pixel (ub, vb; from the principal point) of the ray that
 * images at pixel (u, v): the paper's lens compensates measured pixels, eqs.
 * (9)-(10); OpenCV's distorts ideal ones, so its inverse is Newton's on
 * acal_opencv_distort() from the distorted point (a few steps inside the
 * image).  acal_compensate() alone read OpenCV's coefficients as the paper's,
 * and the discs were drawn nowhere near the points. */
static void pixel_ray(const acal_camera *cam, acal_real u, acal_real v, acal_real *ub, acal_real *vb) {
  if (cam->lens != ACAL_LENS_OPENCV) { acal_compensate(cam, u, v, ub, vb, NULL); return; }
  const double xd = (double)((u - cam->u0) / cam->fx), yd = (double)((v - cam->v0) / cam->fy);
  double x = xd, y = yd;
  for (int it = 0; it < 30; it++) {
    acal_real px, py, D[4];
    acal_opencv_distort(cam, (acal_real)x, (acal_real)y, &px, &py, D);
    double ex = (double)px - xd, ey = (double)py - yd, det = (double)D[0] * D[3] - (double)D[1] * D[2];
    if (!(det > 0)) break; /* past the lens's fold: keep the last point */
    double dx = ((double)D[3] * ex - (double)D[1] * ey) / det, dy = ((double)D[0] * ey - (double)D[2] * ex) / det;
    x -= dx; y -= dy;
    if (fabs(dx) + fabs(dy) < 1e-12) break;
  }
  *ub = (acal_real)(x * (double)cam->fx); *vb = (acal_real)(y * (double)cam->fy);
}

/* Fraction of each pixel of the box covered by disc i: the sample's ray,
 * after compensating the lens, meets the disc's plane inside its radius. */
static void disc_coverage(const render_config *rc, const acal_result *truth, const acal_station_frame *f, int i,
                          int x0, int y0, int pw, int ph) {
  acal_real C[3], n[3], n0[3] = {(acal_real)rc->normal_c0[0], (acal_real)rc->normal_c0[1], (acal_real)rc->normal_c0[2]};
  acal_mat3_vec(f->W, truth->X[i], C);
  for (int k = 0; k < 3; k++) C[k] += f->b[k];
  acal_mat3_vec(f->W, n0, n);
  double nc = (double)acal_vec3_dot(n, C), R2 = rc->radius_mm * rc->radius_mm;
  int S = rc->supersample < 1 ? 1 : rc->supersample;
  const acal_camera *cam = &truth->camera;
  for (int y = 0; y < ph; y++)
    for (int x = 0; x < pw; x++) {
      int in = 0;
      for (int sy = 0; sy < S; sy++)
        for (int sx = 0; sx < S; sx++) {
          acal_real u = (acal_real)(x0 + x - 0.5 + (sx + 0.5) / S), v = (acal_real)(y0 + y - 0.5 + (sy + 0.5) / S), ub, vb;
          pixel_ray(cam, u, v, &ub, &vb);
          double d[3] = {(double)ub / (double)cam->fx, (double)vb / (double)cam->fy, 1};
          double nd = (double)n[0] * d[0] + (double)n[1] * d[1] + (double)n[2] * d[2];
          if (fabs(nd) < 1e-12) continue;
          double t = nc / nd, e2 = 0;
          if (t <= 0) continue;
          for (int k = 0; k < 3; k++) { double e = t * d[k] - (double)C[k]; e2 += e * e; }
          in += e2 <= R2;
        }
      cov[y * pw + x] = (float)in / (float)(S * S);
    }
}

/* Darkness of tag t's cells over the patch: supersampled rays through the
 * lens onto the tag's plane (as disc_coverage). */
static void tag_coverage(const render_config *rc, const acal_camera *cam, const acal_station_frame *f, const render_tag *g,
                         int x0, int y0, int pw, int ph) {
  double C[3], e1[3], e2[3], n[3];
  for (int a = 0; a < 3; a++) {
    C[a] = (double)f->b[a];
    e1[a] = e2[a] = 0;
    for (int b = 0; b < 3; b++) {
      C[a] += (double)f->W[3 * a + b] * g->C[b];
      e1[a] += (double)f->W[3 * a + b] * g->e1[b];
      e2[a] += (double)f->W[3 * a + b] * g->e2[b];
    }
  }
  n[0] = e1[1] * e2[2] - e1[2] * e2[1]; n[1] = e1[2] * e2[0] - e1[0] * e2[2]; n[2] = e1[0] * e2[1] - e1[1] * e2[0];
  double nc = n[0] * C[0] + n[1] * C[1] + n[2] * C[2], half = g->width / 2.0;
  int S = rc->supersample < 1 ? 1 : rc->supersample;
  for (int y = 0; y < ph; y++)
    for (int x = 0; x < pw; x++) {
      int dark = 0;
      for (int sy = 0; sy < S; sy++)
        for (int sx = 0; sx < S; sx++) {
          acal_real u = (acal_real)(x0 + x - 0.5 + (sx + 0.5) / S), v = (acal_real)(y0 + y - 0.5 + (sy + 0.5) / S), ub, vb;
          pixel_ray(cam, u, v, &ub, &vb);
          double d[3] = {(double)ub / (double)cam->fx, (double)vb / (double)cam->fy, 1};
          double nd = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
          if (fabs(nd) < 1e-12) continue;
          double t = nc / nd, q[3];
          if (t <= 0) continue;
          for (int k = 0; k < 3; k++) q[k] = t * d[k] - C[k];
          double px = (q[0] * e1[0] + q[1] * e1[1] + q[2] * e1[2]) / g->cell_mm + half;
          double py = (q[0] * e2[0] + q[1] * e2[1] + q[2] * e2[2]) / g->cell_mm + half;
          if (px < 0 || py < 0 || px >= g->width || py >= g->width) continue;
          dark += !g->bits[(int)py * g->width + (int)px];
        }
      cov[y * pw + x] = (float)dark / (float)(S * S);
    }
}

/* The noise-free vignetted surface, kept between frames of one size. */
static float surface[MAXPIX];
static uint8_t surface8[MAXPIX]; /* the same, quantised: the background of margin-mode frames */
static int surface_w, surface_h;
static double surface_bg = -1, surface_vig = -1;

void render_frame(const render_config *rc, const acal_result *truth, const acal_station_frame *f, int w, int h,
                  uint8_t *img, sim_rng *rng, int margin) {
  if (w != surface_w || h != surface_h || rc->bg_dn != surface_bg || rc->vignetting != surface_vig) {
    double cx = (w - 1) / 2.0, cy = (h - 1) / 2.0, rr = cx * cx + cy * cy;
    for (int y = 0; y < h; y++)
      for (int x = 0; x < w; x++) {
        double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / rr;
        surface[y * w + x] = (float)(rc->bg_dn * (1 - rc->vignetting * r2));
        surface8[y * w + x] = (uint8_t)floor(surface[y * w + x] + 0.5f);
      }
    surface_w = w; surface_h = h; surface_bg = rc->bg_dn; surface_vig = rc->vignetting;
  }
  /* the discs' boxes, from points on their rims */
  static int bx[ACAL_MAX_POINTS][4], bok[ACAL_MAX_POINTS];
  int pad = (int)ceil(3 * rc->blur_px) + 2;
  for (int i = 0; i < truth->num_points; i++) {
    acal_real C[3], n[3], n0[3] = {(acal_real)rc->normal_c0[0], (acal_real)rc->normal_c0[1], (acal_real)rc->normal_c0[2]};
    acal_mat3_vec(f->W, truth->X[i], C);
    for (int k = 0; k < 3; k++) C[k] += f->b[k];
    acal_mat3_vec(f->W, n0, n);
    acal_real e1[3] = {1, 0, 0}, e2[3];
    if (fabs((double)n[0]) > 0.9) { e1[0] = 0; e1[1] = 1; }
    acal_vec3_cross(n, e1, e2);
    acal_vec3_cross(e2, n, e1);
    acal_real l1 = acal_vec3_norm(e1), l2 = acal_vec3_norm(e2);
    double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
    int ok = 1;
    for (int k = 0; k < 32 && ok; k++) {
      double a = 2 * 3.14159265358979323846 * k / 32;
      acal_real P[3], ub, vb, u, v;
      for (int m = 0; m < 3; m++)
        P[m] = C[m] + (acal_real)(rc->radius_mm * (cos(a) * (double)(e1[m] / l1) + sin(a) * (double)(e2[m] / l2)));
      if (P[2] <= 0) { ok = 0; break; }
      ub = truth->camera.fx * P[0] / P[2]; vb = truth->camera.fy * P[1] / P[2];
      if (acal_lens_pixel(&truth->camera, ub, vb, &u, &v)) { ok = 0; break; }
      if (u < umin) umin = u;
      if (u > umax) umax = u;
      if (v < vmin) vmin = v;
      if (v > vmax) vmax = v;
    }
    int x0 = (int)floor(umin) - pad, x1 = (int)ceil(umax) + pad, y0 = (int)floor(vmin) - pad, y1 = (int)ceil(vmax) + pad;
    bok[i] = ok && !(x1 < 0 || y1 < 0 || x0 >= w || y0 >= h || x1 - x0 + 1 > PATCH || y1 - y0 + 1 > PATCH);
    bx[i][0] = x0; bx[i][1] = y0; bx[i][2] = x1; bx[i][3] = y1;
  }
  /* regions to render: the whole frame, or (margin mode) each disc's box
   * plus the margin over a copy of the surface */
  int nreg = 0;
  static int reg[ACAL_MAX_POINTS + 1][4];
  if (margin <= 0) { reg[0][0] = 0; reg[0][1] = 0; reg[0][2] = w - 1; reg[0][3] = h - 1; nreg = 1; }
  else {
    memcpy(img, surface8, (size_t)w * (size_t)h);
    for (int i = 0; i < truth->num_points; i++) {
      if (!bok[i]) continue;
      reg[nreg][0] = bx[i][0] - margin < 0 ? 0 : bx[i][0] - margin;
      reg[nreg][1] = bx[i][1] - margin < 0 ? 0 : bx[i][1] - margin;
      reg[nreg][2] = bx[i][2] + margin >= w ? w - 1 : bx[i][2] + margin;
      reg[nreg][3] = bx[i][3] + margin >= h ? h - 1 : bx[i][3] + margin;
      nreg++;
    }
  }
  for (int r = 0; r < nreg; r++)
    for (int Y = reg[r][1]; Y <= reg[r][3]; Y++)
      memcpy(radiance + Y * w + reg[r][0], surface + Y * w + reg[r][0], sizeof(float) * (size_t)(reg[r][2] - reg[r][0] + 1));
  float dark = (float)(1 - rc->fg_dn / rc->bg_dn);
  for (int t = 0; t < rc->num_tags; t++) { /* the tags' boxes from their outer corners */
    const render_tag *g = &rc->tags[t];
    double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30, hw = g->width / 2.0 * g->cell_mm;
    int ok = 1;
    for (int k = 0; k < 4 && ok; k++) {
      double a = (k & 1) ? hw : -hw, b = (k & 2) ? hw : -hw;
      acal_real P[3], Q[3], u, v;
      for (int m = 0; m < 3; m++) P[m] = (acal_real)(g->C[m] + a * g->e1[m] + b * g->e2[m]);
      acal_mat3_vec(f->W, P, Q);
      for (int m = 0; m < 3; m++) Q[m] += f->b[m];
      if (Q[2] <= 0 || acal_lens_pixel(&truth->camera, truth->camera.fx * Q[0] / Q[2], truth->camera.fy * Q[1] / Q[2], &u, &v)) ok = 0;
      else { umin = fmin(umin, u); umax = fmax(umax, u); vmin = fmin(vmin, v); vmax = fmax(vmax, v); }
    }
    int x0 = (int)floor(umin) - pad, x1 = (int)ceil(umax) + pad, y0 = (int)floor(vmin) - pad, y1 = (int)ceil(vmax) + pad;
    if (!ok || x1 < 0 || y1 < 0 || x0 >= w || y0 >= h || x1 - x0 + 1 > PATCH || y1 - y0 + 1 > PATCH) continue;
    int pw = x1 - x0 + 1, ph = y1 - y0 + 1;
    tag_coverage(rc, &truth->camera, f, g, x0, y0, pw, ph);
    blur_patch(cov, pw, ph, rc->blur_px);
    for (int y = 0; y < ph; y++)
      for (int x = 0; x < pw; x++) {
        int X = x0 + x, Y = y0 + y;
        if (X >= 0 && Y >= 0 && X < w && Y < h) radiance[Y * w + X] *= 1 - dark * cov[y * pw + x];
      }
  }
  for (int i = 0; i < truth->num_points && rc->num_tags == 0; i++) {
    if (!bok[i]) continue;
    int x0 = bx[i][0], y0 = bx[i][1], pw = bx[i][2] - x0 + 1, ph = bx[i][3] - y0 + 1;
    disc_coverage(rc, truth, f, i, x0, y0, pw, ph);
    blur_patch(cov, pw, ph, rc->blur_px);
    for (int y = 0; y < ph; y++)
      for (int x = 0; x < pw; x++) {
        int X = x0 + x, Y = y0 + y;
        if (X < 0 || Y < 0 || X >= w || Y >= h) continue;
        radiance[Y * w + X] *= 1 - dark * cov[y * pw + x];
      }
  }
  for (int r = 0; r < nreg; r++)
    for (int Y = reg[r][1]; Y <= reg[r][3]; Y++)
      for (int X = reg[r][0]; X <= reg[r][2]; X++) {
        double v = radiance[Y * w + X] + rc->noise_dn * sim_gauss(rng);
        img[Y * w + X] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : floor(v + 0.5));
      }
}

int write_pgm(const char *path, const uint8_t *img, int w, int h) {
  FILE *f = fopen(path, "wb");
  if (!f) return -1;
  fprintf(f, "P5\n%d %d\n255\n", w, h);
  size_t n = fwrite(img, 1, (size_t)w * (size_t)h, f);
  return (fclose(f) || n != (size_t)w * (size_t)h) ? -1 : 0;
}

static int pgm_int(FILE *f, int *v) { /* a header number, skipping blanks and # comments */
  int c;
  for (;;) {
    c = fgetc(f);
    if (c == '#') { while (c != '\n' && c != EOF) c = fgetc(f); continue; }
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') continue;
    break;
  }
  if (c < '0' || c > '9') return -1;
  long x = 0;
  while (c >= '0' && c <= '9') { x = x * 10 + (c - '0'); if (x > 1000000) return -1; c = fgetc(f); }
  *v = (int)x;
  return 0; /* the one blank after the number was consumed */
}

int read_pgm(const char *path, uint8_t *img, size_t cap, int *w, int *h, char *err, size_t errlen) {
  FILE *f = fopen(path, "rb");
  if (!f) { snprintf(err, errlen, "%s: %s", path, strerror(errno)); return -1; }
  int maxv = 0, ok = fgetc(f) == 'P' && fgetc(f) == '5';
  if (!ok || pgm_int(f, w) || pgm_int(f, h) || pgm_int(f, &maxv)) {
    snprintf(err, errlen, "%s: not a binary PGM (P5) file", path);
    fclose(f); return -1;
  }
  if (maxv != 255 || *w < 1 || *h < 1) {
    snprintf(err, errlen, "%s: PGM must be 8-bit (maxval 255) and non-empty, has %dx%d maxval %d", path, *w, *h, maxv);
    fclose(f); return -1;
  }
  if ((size_t)*w * (size_t)*h > cap) {
    snprintf(err, errlen, "%s: %dx%d frame exceeds the %zu-pixel buffer", path, *w, *h, cap);
    fclose(f); return -1;
  }
  size_t n = fread(img, 1, (size_t)*w * (size_t)*h, f);
  fclose(f);
  if (n != (size_t)*w * (size_t)*h) { snprintf(err, errlen, "%s: truncated (%zu of %d pixels)", path, n, *w * *h); return -1; }
  return 0;
}

/* ---- the tracked simulated camera ---- */
static uint8_t frame[MAXPIX];
static acal_detect_work work;

void sim_camera_init(sim_camera *cam, int width, int height, uint64_t seed) {
  memset(cam, 0, sizeof *cam);
  render_config_default(&cam->rc);
  acal_detect_options_default(&cam->det);
  cam->width = width;
  cam->height = height;
  cam->step_px = 4;
  cam->seed = seed;
}

/* Camera frame a fraction s of the way from a to b (rotation by the
 * axis-angle of the relative rotation; translation linearly, of the camera's
 * origin in <c0>, or, with pivot, of the pivot's image: the motion of a
 * gripper turning the points about pivot before a fixed camera, whose points
 * would otherwise swing far out between nearby stations). */
static void frame_between(const acal_station_frame *a, const acal_station_frame *b, double s, const acal_real *pivot,
                          acal_station_frame *o) {
  acal_real D[9], wv[3], Ds[9], pa[3] = {0, 0, 0}, pb[3] = {0, 0, 0}, po[3] = {0, 0, 0};
  acal_mat3_mul_bt(b->W, a->W, D); /* b = D a */
  acal_rot_to_axis_angle(D, wv);
  for (int k = 0; k < 3; k++) wv[k] *= (acal_real)s;
  acal_rot_from_axis_angle(wv, Ds);
  acal_mat3_mul(Ds, a->W, o->W);
  if (pivot) { acal_mat3_vec(a->W, pivot, pa); acal_mat3_vec(b->W, pivot, pb); acal_mat3_vec(o->W, pivot, po); }
  for (int k = 0; k < 3; k++)
    o->b[k] = (acal_real)((1 - s) * (double)(a->b[k] + pa[k]) + s * (double)(b->b[k] + pb[k]) - (double)po[k]);
}

int sim_camera_observe(void *ctx, const acal_result *truth, const acal_station_frame *f, int station,
                       int *point, acal_real *u, acal_real *v) {
  sim_camera *cam = ctx;
  sim_rng rng;
  sim_rng_seed(&rng, cam->seed * 1000003u + (uint64_t)cam->frames);
  if ((size_t)cam->width * (size_t)cam->height > (size_t)MAXPIX) {
    snprintf(cam->err, sizeof cam->err, "image exceeds ACAL_MAX_FRAME_WIDTH x ACAL_MAX_FRAME_HEIGHT");
    return -1;
  }
  acal_frame fr = {frame, cam->width, cam->height, cam->width, 0, 0};
  if (!cam->have_prev) { /* reference station: detect, label in truth's order */
    render_frame(&cam->rc, truth, f, cam->width, cam->height, frame, &rng, 0);
    cam->frames++;
    static acal_blob blobs[256];
    int nb = 0;
    acal_status s = acal_detect_work_init(&work, ACAL_ABI);
    if (!s) s = acal_tracker_init(&cam->tr, &cam->det, ACAL_ABI);
    if (!s) s = acal_detect(&fr, &cam->det, &work, blobs, 256, &nb, NULL);
    if (s) { snprintf(cam->err, sizeof cam->err, "station %d: detection: %s", station, acal_strerror(s)); return -1; }
    for (int i = 0; i < truth->num_points; i++) {
      acal_real tu, tv;
      int best = -1;
      double bd = 9;
      if (!render_true_centre(truth, f, i, &tu, &tv))
        for (int k = 0; k < nb; k++) {
          double d = pow((double)(blobs[k].u - tu), 2) + pow((double)(blobs[k].v - tv), 2);
          if (d < bd) { bd = d; best = k; }
        }
      if (best < 0) { snprintf(cam->err, sizeof cam->err, "point %d not detected at the reference station", i); return -1; }
      acal_tracker_add(&cam->tr, &blobs[best], NULL);
    }
    cam->have_prev = 1;
  } else { /* stream frames along the path, tracking, up to this station */
    double dmax = 0;
    for (int i = 0; i < truth->num_points; i++) {
      acal_real ua, va, ub, vb;
      if (render_true_centre(truth, &cam->prev, i, &ua, &va) || render_true_centre(truth, f, i, &ub, &vb)) continue;
      double d = hypot((double)(ub - ua), (double)(vb - va));
      if (d > dmax) dmax = d;
    }
    /* the robot stood still at the last station: no velocity to carry over */
    for (int i = 0; i < cam->tr.num_tracks; i++) cam->tr.track[i].du = cam->tr.track[i].dv = 0;
    int steps = (int)ceil(dmax / cam->step_px);
    if (steps < 1) steps = 1;
    acal_real pivot[3] = {0, 0, 0}; /* the points' centroid */
    for (int i = 0; i < truth->num_points; i++)
      for (int k = 0; k < 3; k++) pivot[k] += truth->X[i][k] / (acal_real)truth->num_points;
    for (int k = 1; k <= steps; k++) {
      acal_station_frame g;
      if (k == steps) g = *f;
      else frame_between(&cam->prev, f, (double)k / steps, cam->about_points ? pivot : NULL, &g);
      render_frame(&cam->rc, truth, &g, cam->width, cam->height, frame, &rng, k == steps ? 0 : 48);
      cam->frames++;
      static acal_real pred[ACAL_MAX_POINTS][2];
      for (int i = 0; cam->predict && i < cam->tr.num_tracks; i++) /* tracks are in truth's order */
        if (render_true_centre(truth, &g, i, &pred[i][0], &pred[i][1])) pred[i][0] = pred[i][1] = (acal_real)NAN;
      acal_status s = acal_tracker_update(&cam->tr, &fr, cam->predict ? (const acal_real(*)[2])pred : NULL, &work);
      if (s) { snprintf(cam->err, sizeof cam->err, "station %d: tracking: %s", station, acal_strerror(s)); return -1; }
    }
  }
  cam->prev = *f;
  if (cam->dir) {
    char path[4096];
    snprintf(path, sizeof path, "%s/station_%03d.pgm", cam->dir, station);
    if (write_pgm(path, frame, cam->width, cam->height)) { snprintf(cam->err, sizeof cam->err, "cannot write %s", path); return -1; }
  }
  int n = 0;
  for (int i = 0; i < cam->tr.num_tracks; i++) {
    const acal_track *t = &cam->tr.track[i];
    if (t->state == ACAL_TRACK_LOST) cam->lost++;
    if (t->state == ACAL_TRACK_AMBIGUOUS) cam->ambiguous++;
    if (t->state != ACAL_TRACK_OK) continue;
    point[n] = i; u[n] = t->blob.u; v[n] = t->blob.v;
    if (cam->correct_perspective) {
      acal_real n0[3] = {(acal_real)cam->rc.normal_c0[0], (acal_real)cam->rc.normal_c0[1], (acal_real)cam->rc.normal_c0[2]}, nj[3], du, dv;
      acal_mat3_vec(f->W, n0, nj);
      if (!acal_blob_perspective_offset(&t->blob, &truth->camera, nj, &du, &dv)) { u[n] += du; v[n] += dv; }
    }
    n++;
  }
  return n;
}

const tool_opt render_opts[] = {
  {"disc-radius", "MM", RENDER_OPT_DISC_RADIUS, "disc radius (default 3: about 8 px at 180 mm)"},
  {"blur", "PX", RENDER_OPT_BLUR, "Gaussian blur sigma (default 1)"},
  {"sensor-noise", "DN", RENDER_OPT_SENSOR_NOISE, "grey-level noise sigma (default 2)"},
  {"vignetting", "F", RENDER_OPT_VIGNETTING, "illumination loss at the corner, 0..1 (default 0.3)"},
  TOOL_OPT_END};

int render_apply(const char *prog, int id, const char *v, render_config *rc) {
  const tool_opt *o = render_opts;
  while (o->name && o->id != id) o++;
  if (!o->name) return 0;
  char a[40];
  snprintf(a, sizeof a, "--%s", o->name);
  double x = tool_arg_double(prog, a, v);
  if (x < 0 || (id == RENDER_OPT_DISC_RADIUS && x <= 0) || (id == RENDER_OPT_VIGNETTING && x > 1)) {
    fprintf(stderr, "%s: %s out of range\n", prog, a); exit(2);
  }
  if (id == RENDER_OPT_DISC_RADIUS) rc->radius_mm = x;
  else if (id == RENDER_OPT_BLUR) rc->blur_px = x;
  else if (id == RENDER_OPT_SENSOR_NOISE) rc->noise_dn = x;
  else rc->vignetting = x;
  return 1;
}

