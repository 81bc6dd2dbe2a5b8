/* SPDX-License-Identifier: Apache-2.0 */
/* Blob detection and tracking (paper Sec. IV-C), caller-owned memory only. */
#include <string.h>
#include "acal/blob.h"
#include "acal_math.h"
#include "linalg.h"

void acal_detect_options_default(acal_detect_options *o) {
  o->window_px = 64;
  o->k_sigma = R_C(0.5);
  o->min_contrast = 20;
  o->min_area = 12;
  o->max_area = 20000;
  o->max_axis_ratio = 4;
  o->min_fill = R_C(0.85);
  o->max_fit_rms = R_C(0.3);
  o->centre = ACAL_CENTRE_WEIGHTED;
}

acal_status acal_detect_work_init(acal_detect_work *w, uint32_t abi) {
  if (!w) return ACAL_ERR_ARGUMENT;
  if (abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  w->abi = abi;
  return ACAL_OK;
}

static int frame_ok(const acal_frame *f) { return f && f->px && f->width >= 1 && f->height >= 1 && f->stride >= f->width; }

static int32_t find_root(acal_run *r, int32_t i) {
  while (r[i].parent != i) {
    r[i].parent = r[r[i].parent].parent; /* path halving */
    i = r[i].parent;
  }
  return i;
}

static void join(acal_detect_work *w, int32_t a, int32_t b) {
  a = find_root(w->run, a);
  b = find_root(w->run, b);
  if (a == b) return;
  if (b < a) { int32_t t = a; a = b; b = t; } /* the earlier run stays root: raster order */
  w->run[b].parent = a;
  if (w->bx0[b] < w->bx0[a]) w->bx0[a] = w->bx0[b];
  if (w->bx1[b] > w->bx1[a]) w->bx1[a] = w->bx1[b];
  if (w->by1[b] > w->by1[a]) w->by1[a] = w->by1[b];
}

/* Local statistics per tile from integral images over tiles; the threshold
 * of a tile is mean - max(k sigma, min_contrast / 2) over the window around it. */
static int tile_thresholds(const acal_frame *f, const acal_detect_options *o, acal_detect_work *w) {
  const int T = ACAL_BLOB_TILE, tw = (f->width + T - 1) / T, th = (f->height + T - 1) / T, W1 = tw + 1;
  int lo = 255, hi = 0;
  memset(w->isum, 0, sizeof(uint32_t) * (size_t)W1);
  memset(w->isq, 0, sizeof(uint64_t) * (size_t)W1);
  for (int ty = 0; ty < th; ty++) {
    uint32_t rs = 0;
    uint64_t rq = 0;
    w->isum[(ty + 1) * W1] = 0;
    w->isq[(ty + 1) * W1] = 0;
    for (int tx = 0; tx < tw; tx++) {
      uint32_t s = 0, q = 0;
      for (int y = ty * T; y < ty * T + T && y < f->height; y++) {
        const uint8_t *row = f->px + (size_t)y * (size_t)f->stride;
        for (int x = tx * T; x < tx * T + T && x < f->width; x++) {
          int p = row[x];
          s += (uint32_t)p;
          q += (uint32_t)(p * p);
          if (p < lo) lo = p;
          if (p > hi) hi = p;
        }
      }
      rs += s;
      rq += q;
      w->isum[(ty + 1) * W1 + tx + 1] = w->isum[ty * W1 + tx + 1] + rs;
      w->isq[(ty + 1) * W1 + tx + 1] = w->isq[ty * W1 + tx + 1] + rq;
    }
  }
  if ((acal_real)(hi - lo) < o->min_contrast) return -1;
  int r = o->window_px / (2 * T);
  if (r < 1) r = 1;
  for (int ty = 0; ty < th; ty++) {
    int y0 = ty - r < 0 ? 0 : ty - r, y1 = ty + r >= th ? th - 1 : ty + r;
    int py0 = y0 * T, py1 = (y1 + 1) * T > f->height ? f->height : (y1 + 1) * T;
    for (int tx = 0; tx < tw; tx++) {
      int x0 = tx - r < 0 ? 0 : tx - r, x1 = tx + r >= tw ? tw - 1 : tx + r;
      int px0 = x0 * T, px1 = (x1 + 1) * T > f->width ? f->width : (x1 + 1) * T;
      uint32_t s = w->isum[(y1 + 1) * W1 + x1 + 1] - w->isum[y0 * W1 + x1 + 1] - w->isum[(y1 + 1) * W1 + x0] + w->isum[y0 * W1 + x0];
      uint64_t q = w->isq[(y1 + 1) * W1 + x1 + 1] - w->isq[y0 * W1 + x1 + 1] - w->isq[(y1 + 1) * W1 + x0] + w->isq[y0 * W1 + x0];
      acal_real n = (acal_real)((px1 - px0) * (py1 - py0));
      acal_real m = (acal_real)s / n, var = (acal_real)q / n - m * m;
      acal_real d = o->k_sigma * R_SQRT(var > 0 ? var : 0);
      if (d < o->min_contrast / 2) d = o->min_contrast / 2;
      acal_real t = m - d;
      w->thr[ty * tw + tx] = (uint8_t)(t < 0 ? 0 : t > 255 ? 255 : t);
    }
  }
  return 0;
}

/* Conic A x^2 + B x y + C y^2 + D x + E y = 1 through the edge points (in
 * coordinates centred on the centroid and scaled to unit radius, where the
 * conic cannot pass through the origin), by gradient-weighted least squares:
 * each equation is divided by |grad F| of the previous pass, which makes the
 * residual the (Sampson) distance from the curve. */
static int fit_conic(const acal_real (*p)[2], int n, acal_real c[5], acal_real *rms) {
  for (int k = 0; k < 5; k++) c[k] = 0;
  for (int pass = 0; pass < 3; pass++) {
    acal_real N[25] = {0}, g[5] = {0};
    for (int i = 0; i < n; i++) {
      acal_real x = p[i][0], y = p[i][1];
      acal_real row[5] = {x * x, x * y, y * y, x, y}, wt = 1;
      if (pass) {
        acal_real gx = 2 * c[0] * x + c[1] * y + c[3], gy = c[1] * x + 2 * c[2] * y + c[4];
        acal_real g2 = gx * gx + gy * gy;
        if (!(g2 > R_C(1e-12))) return -1;
        wt = 1 / g2;
      }
      for (int a = 0; a < 5; a++) {
        g[a] += wt * row[a];
        for (int b = 0; b <= a; b++) N[a * 5 + b] += wt * row[a] * row[b];
      }
    }
    for (int a = 0; a < 5; a++)
      for (int b = a + 1; b < 5; b++) N[a * 5 + b] = N[b * 5 + a];
    if (acal_spd_solve(5, N, g, c)) return -1;
  }
  acal_real ss = 0;
  for (int i = 0; i < n; i++) {
    acal_real x = p[i][0], y = p[i][1];
    acal_real F = c[0] * x * x + c[1] * x * y + c[2] * y * y + c[3] * x + c[4] * y - 1;
    acal_real gx = 2 * c[0] * x + c[1] * y + c[3], gy = c[1] * x + 2 * c[2] * y + c[4];
    ss += F * F / (gx * gx + gy * gy);
  }
  *rms = R_SQRT(ss / (acal_real)n);
  return 0;
}

static inline int pix(const acal_frame *f, int x, int y) { return f->px[(size_t)y * (size_t)f->stride + (size_t)x]; }

/* Sub-pixel crossings of the mid level along rows (t = 0: where the edge is
 * more vertical than horizontal) or along columns (t = 1: otherwise), from
 * along-index i0 .. i1 and across-index j0 .. j1, appended to e[n..]; a tie of
 * the two gradients goes to the rows.  Returns the new count. */
static int edge_scan(const acal_frame *f, int t, int i0, int i1, int j0, int j1, acal_real mid, const acal_real c[2],
                     acal_real s, acal_real (*e)[2], int n) {
  const size_t sa = t ? (size_t)f->stride : 1, sc = t ? 1 : (size_t)f->stride;
  const int lim = t ? f->width : f->height;
  for (int j = j0; j <= j1; j++)
    for (int i = i0; i < i1; i++) {
      const uint8_t *q = f->px + (size_t)j * sc + (size_t)i * sa;
      acal_real a = (acal_real)q[0], b = (acal_real)q[sa];
      if ((a < mid) == (b < mid) || a == b) continue;
      int in = (mid - a) / (b - a) < R_C(0.5) ? i : i + 1;
      int ja = j > 0 ? j - 1 : j, jb = j + 1 < lim ? j + 1 : j;
      const uint8_t *col = f->px + (size_t)in * sa; /* the gradient across, at the nearer pixel */
      acal_real g = R_FABS((acal_real)(col[(size_t)jb * sc] - col[(size_t)ja * sc])) / (acal_real)(jb - ja), d = R_FABS(b - a);
      if ((t ? d <= g : d < g) || n == ACAL_MAX_EDGE) continue;
      e[n][t] = ((acal_real)i + (a - mid) / (a - b) - c[t]) * s;
      e[n][1 - t] = ((acal_real)j - c[1 - t]) * s;
      n++;
    }
  return n;
}

typedef enum { KEEP, DROP_BORDER, DROP_AREA, DROP_CONTRAST, DROP_SHAPE, DROP_FIT } verdict;

/* Measure one component (bounding box x0..y1, inclusive) of the view. */
static verdict measure(const acal_frame *f, const acal_detect_options *o, acal_detect_work *w, int x0, int y0, int x1,
                       int y1, int rows, acal_blob *b) {
  const int M = 2, T = ACAL_BLOB_TILE, tw = (f->width + T - 1) / T;
  if (x0 < M || y0 < M || x1 + M >= f->width || y1 + M >= rows) return DROP_BORDER;
  if ((acal_real)((x1 - x0 + 1) * (y1 - y0 + 1)) < o->min_area) return DROP_AREA;
  x0 -= M; y0 -= M; x1 += M; y1 += M;
  /* background: light pixels on the margin's outer ring; blob level: its darkest quarter */
  acal_real bg = 0;
  int nbg = 0, lo = 255;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      int p = pix(f, x, y);
      if (p < lo) lo = p;
      if ((y == y0 || y == y1 || x == x0 || x == x1) && p >= w->thr[(y / T) * tw + x / T]) { bg += (acal_real)p; nbg++; }
    }
  if (!nbg) return DROP_CONTRAST;
  bg /= (acal_real)nbg;
  acal_real cut = (acal_real)lo + (bg - (acal_real)lo) / 4, fg = 0;
  int nfg = 0;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++)
      if ((acal_real)pix(f, x, y) <= cut) { fg += (acal_real)pix(f, x, y); nfg++; }
  fg /= (acal_real)nfg;
  acal_real C = bg - fg;
  if (C < o->min_contrast) return DROP_CONTRAST;
  acal_real mid = (bg + fg) / 2, hi = bg - C / 4, lo4 = fg + C / 4;
  /* binarised and grey-weighted centroids, pixel sums relative to the box corner */
  acal_real n = 0, sx = 0, sy = 0, wn = 0, wx = 0, wy = 0;
  for (int y = y0; y <= y1; y++)
    for (int x = x0; x <= x1; x++) {
      acal_real p = (acal_real)pix(f, x, y), dx = (acal_real)(x - x0), dy = (acal_real)(y - y0);
      if (p < mid) { n += 1; sx += dx; sy += dy; }
      acal_real wt = (hi - p) / (hi - lo4);
      if (wt <= 0) continue;
      if (wt > 1) wt = 1;
      wn += wt; wx += wt * dx; wy += wt * dy;
    }
  if (n < o->min_area || n > o->max_area) return DROP_AREA;
  acal_real cu = (acal_real)x0 + sx / n, cv = (acal_real)y0 + sy / n, s = R_SQRT(ACAL_PI / n);
  const acal_real cc[2] = {cu, cv};
  int ne = edge_scan(f, 0, x0, x1, y0, y1, mid, cc, s, w->edge, 0);
  ne = edge_scan(f, 1, y0, y1, x0, x1, mid, cc, s, w->edge, ne);
  acal_real c[5], rms;
  if (ne < 8 || fit_conic((const acal_real(*)[2])w->edge, ne, c, &rms)) return DROP_FIT;
  acal_real A = c[0], B = c[1], Cc = c[2], det = 4 * A * Cc - B * B;
  if (!(det > 0) || !(A > 0)) return DROP_SHAPE;
  acal_real ex = (B * c[4] - 2 * Cc * c[3]) / det, ey = (B * c[3] - 2 * A * c[4]) / det;
  acal_real g = 1 - (c[3] * ex + c[4] * ey) / 2; /* -F at the centre */
  if (!(g > 0)) return DROP_SHAPE;
  /* centred ellipse in pixels: (A, B, C) / g * s^2 */
  acal_real e0 = A / g * s * s, e1 = B / g * s * s, e2 = Cc / g * s * s;
  acal_real tr = (e0 + e2) / 2, dd = R_SQRT((e0 - e2) * (e0 - e2) / 4 + e1 * e1 / 4);
  acal_real lmin = tr - dd, lmax = tr + dd;
  if (!(lmin > 0)) return DROP_SHAPE;
  b->a = 1 / R_SQRT(lmin);
  b->b = 1 / R_SQRT(lmax);
  b->angle = R_ATAN2(e1, e0 - e2) / 2 + ACAL_PI / 2;
  if (b->angle > ACAL_PI / 2) b->angle -= ACAL_PI;
  b->ell[0] = e0; b->ell[1] = e1; b->ell[2] = e2;
  b->fit_rms = rms / s;
  b->area = n;
  b->contrast = C;
  acal_real ox = (acal_real)f->origin_x, oy = (acal_real)f->origin_y;
  b->u_bin = cu + ox; b->v_bin = cv + oy;
  b->u_ell = cu + ex / s + ox; b->v_ell = cv + ey / s + oy;
  b->x0 = x0 + M + f->origin_x; b->y0 = y0 + M + f->origin_y; b->x1 = x1 - M + f->origin_x; b->y1 = y1 - M + f->origin_y;
  if (o->centre == ACAL_CENTRE_BINARY) { b->u = b->u_bin; b->v = b->v_bin; }
  else if (o->centre == ACAL_CENTRE_ELLIPSE) { b->u = b->u_ell; b->v = b->v_ell; }
  else { b->u = (acal_real)x0 + wx / wn + ox; b->v = (acal_real)y0 + wy / wn + oy; }
  if (b->a > o->max_axis_ratio * b->b) return DROP_SHAPE;
  acal_real fill = n / (ACAL_PI * b->a * b->b);
  if (fill < o->min_fill || fill * o->min_fill > 1) return DROP_SHAPE;
  if (b->fit_rms > o->max_fit_rms) return DROP_FIT;
  return KEEP;
}

acal_status acal_detect(const acal_frame *f, const acal_detect_options *o, acal_detect_work *w,
                        acal_blob *blobs, int max_blobs, int *n, acal_detect_stats *stats) {
  acal_detect_stats st;
  memset(&st, 0, sizeof st);
  if (n) *n = 0;
  if (stats) *stats = st;
  if (!o || !w || !n || (max_blobs > 0 && !blobs) || max_blobs < 0) return ACAL_ERR_ARGUMENT;
  if (w->abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  if (!frame_ok(f)) return ACAL_ERR_FRAME;
  if (f->width > ACAL_MAX_FRAME_WIDTH || f->height > ACAL_MAX_FRAME_HEIGHT) return ACAL_ERR_LIMIT;
  if (!(o->min_contrast > 0) || !(o->k_sigma >= 0) || o->window_px < 1 || !(o->min_area >= 1) ||
      !(o->max_area >= o->min_area) || !(o->max_axis_ratio >= 1) || !(o->min_fill > 0 && o->min_fill <= 1) ||
      !(o->max_fit_rms > 0) || (unsigned)o->centre > ACAL_CENTRE_ELLIPSE)
    return ACAL_ERR_ARGUMENT;
  if (tile_thresholds(f, o, w)) return ACAL_ERR_NO_CONTRAST;
  const int T = ACAL_BLOB_TILE, tw = (f->width + T - 1) / T;
  int32_t nr = 0, prev0 = 0, prev1 = 0; /* runs of the previous row: [prev0, prev1) */
  int rows = f->height;
  for (int y = 0; y < f->height && rows == f->height; y++) {
    const uint8_t *row = f->px + (size_t)y * (size_t)f->stride;
    const uint8_t *thr = w->thr + (y / T) * tw;
    int32_t cur0 = nr, k = prev0;
    for (int x = 0; x < f->width;) {
      if (row[x] >= thr[x / T]) { x++; continue; }
      int xs = x;
      while (x < f->width && row[x] < thr[x / T]) x++;
      if (nr == ACAL_MAX_RUNS) { st.truncated = 1; rows = y; nr = cur0; break; }
      acal_run *r = &w->run[nr];
      r->y = (uint16_t)y; r->x0 = (uint16_t)xs; r->x1 = (uint16_t)(x - 1); r->pad = 0; r->parent = nr;
      w->bx0[nr] = r->x0; w->bx1[nr] = r->x1; w->by0[nr] = r->y; w->by1[nr] = r->y;
      /* 8-connected: previous-row runs overlapping [xs - 1, x] */
      while (k < prev1 && w->run[k].x1 + 1 < xs) k++;
      for (int32_t q = k; q < prev1 && w->run[q].x0 <= x; q++) join(w, q, nr);
      nr++;
    }
    prev0 = cur0; prev1 = nr;
  }
  acal_status ret = st.truncated ? ACAL_ERR_BLOB_LIMIT : ACAL_OK;
  for (int32_t i = 0; i < nr; i++) {
    if (w->run[i].parent != i) continue;
    st.components++;
    acal_blob b;
    memset(&b, 0, sizeof b);
    verdict v = measure(f, o, w, w->bx0[i], w->by0[i], w->bx1[i], w->by1[i], rows, &b);
    switch (v) {
      case DROP_BORDER: st.border++; continue;
      case DROP_AREA: st.area++; continue;
      case DROP_CONTRAST: st.contrast++; continue;
      case DROP_SHAPE: st.shape++; continue;
      case DROP_FIT: st.fit++; continue;
      case KEEP: break;
    }
    st.accepted++;
    if (*n < max_blobs) blobs[(*n)++] = b;
    else ret = ACAL_ERR_BLOB_LIMIT;
  }
  if (stats) *stats = st;
  return ret;
}

/* Pole of the vanishing line l = K^-T n with respect to the ellipse, in
 * coordinates centred on the ellipse (where its conic is diag(M, -1)):
 * x = M^-1 (l0, l1) / -l2', with l2' the line's offset at the centre. */
acal_status acal_blob_perspective_offset(const acal_blob *b, const acal_camera *cam, const acal_real n[3],
                                         acal_real *du, acal_real *dv) {
  if (!b || !cam || !n || !du || !dv || !(cam->fx > 0) || !(cam->fy > 0)) return ACAL_ERR_ARGUMENT;
  acal_real l0 = n[0] / cam->fx, l1 = n[1] / cam->fy, l2 = n[2] - cam->u0 * l0 - cam->v0 * l1;
  acal_real l2c = l2 + l0 * b->u_ell + l1 * b->v_ell;
  acal_real a = b->ell[0], h = b->ell[1] / 2, c = b->ell[2], det = a * c - h * h;
  if (!(det > 0) || !(R_FABS(l2c) > 0)) return ACAL_ERR_ARGUMENT; /* plane seen edge-on */
  *du = -(c * l0 - h * l1) / det / l2c;
  *dv = -(a * l1 - h * l0) / det / l2c;
  return ACAL_OK;
}

acal_status acal_tracker_init(acal_tracker *t, const acal_detect_options *o, uint32_t abi) {
  if (!t) return ACAL_ERR_ARGUMENT;
  if (abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH; /* before the memset: the caller's struct may be smaller */
  memset(t, 0, sizeof *t);
  t->abi = abi;
  if (o) t->opt = *o;
  else acal_detect_options_default(&t->opt);
  t->gate_px = 10;
  return ACAL_OK;
}

acal_status acal_tracker_add(acal_tracker *t, const acal_blob *b, int *id) {
  if (!t || !b) return ACAL_ERR_ARGUMENT;
  if (t->abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  if (t->num_tracks >= ACAL_MAX_TRACKS) return ACAL_ERR_LIMIT;
  acal_track *k = &t->track[t->num_tracks];
  memset(k, 0, sizeof *k);
  k->blob = *b;
  k->state = ACAL_TRACK_OK;
  if (id) *id = t->num_tracks;
  t->num_tracks++;
  return ACAL_OK;
}

acal_status acal_tracker_update(acal_tracker *t, const acal_frame *f, const acal_real (*pred)[2], acal_detect_work *w) {
  if (!t || !w) return ACAL_ERR_ARGUMENT;
  if (t->abi != ACAL_ABI || w->abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  if (!(t->gate_px > 0) || !acal_isfinite(t->gate_px)) return ACAL_ERR_ARGUMENT;
  if (!frame_ok(f)) return ACAL_ERR_FRAME;
  for (int id = 0; id < t->num_tracks; id++) {
    acal_track *k = &t->track[id];
    acal_real pu = k->blob.u + k->du, pv = k->blob.v + k->dv;
    if (pred && acal_isfinite(pred[id][0]) && acal_isfinite(pred[id][1])) { pu = pred[id][0]; pv = pred[id][1]; }
    acal_real half = t->gate_px + R_C(1.5) * k->blob.a + 4;
    acal_real fx0 = pu - half - (acal_real)f->origin_x, fy0 = pv - half - (acal_real)f->origin_y;
    acal_real fx1 = fx0 + 2 * half, fy1 = fy0 + 2 * half;
    /* a region that misses the frame (NaN included) is not converted: a
     * finite prediction may lie beyond any int */
    int inside = fx1 >= 0 && fy1 >= 0 && fx0 < (acal_real)f->width && fy0 < (acal_real)f->height;
    int x0 = !inside || fx0 < 0 ? 0 : (int)fx0, y0 = !inside || fy0 < 0 ? 0 : (int)fy0;
    int x1 = !inside || fx1 >= (acal_real)f->width ? f->width - 1 : (int)fx1;
    int y1 = !inside || fy1 >= (acal_real)f->height ? f->height - 1 : (int)fy1;
    acal_track_state state = ACAL_TRACK_LOST;
    acal_blob best;
    memset(&best, 0, sizeof best);
    if (inside && x1 > x0 && y1 > y0) {
      acal_frame roi = {f->px + (size_t)y0 * (size_t)f->stride + (size_t)x0, x1 - x0 + 1, y1 - y0 + 1, f->stride,
                        f->origin_x + x0, f->origin_y + y0};
      acal_blob cand[4];
      int nc = 0, in_gate = 0;
      acal_status s = acal_detect(&roi, &t->opt, w, cand, 4, &nc, NULL);
      if (s == ACAL_ERR_BLOB_LIMIT) state = ACAL_TRACK_AMBIGUOUS;
      else if (s != ACAL_OK && s != ACAL_ERR_NO_CONTRAST) return s;
      for (int c = 0; c < nc && state != ACAL_TRACK_AMBIGUOUS; c++) {
        acal_real du = cand[c].u - pu, dv = cand[c].v - pv;
        if (du * du + dv * dv > t->gate_px * t->gate_px) continue;
        if (in_gate++) state = ACAL_TRACK_AMBIGUOUS;
        else { best = cand[c]; state = ACAL_TRACK_OK; }
      }
    }
    k->state = state;
    if (state == ACAL_TRACK_OK) {
      k->du = best.u - k->blob.u;
      k->dv = best.v - k->blob.v;
      k->blob = best;
      k->frames_lost = 0;
    } else {
      k->du = k->dv = 0;
      k->frames_lost++;
    }
  }
  return ACAL_OK;
}

/* Tracks with exactly one blob within the gate of ref + (su, sv); which[i]:
 * that blob, -1 none, -2 several (which may be NULL). */
static int relocate_count(const acal_tracker *t, const acal_blob *b, int nb, const acal_real (*ref)[2], acal_real su,
                          acal_real sv, int *which) {
  const acal_real g2 = t->gate_px * t->gate_px;
  int n = 0;
  for (int i = 0; i < t->num_tracks; i++) {
    int m = 0, one = -1;
    if (acal_isfinite(ref[i][0]) && acal_isfinite(ref[i][1]))
      for (int k = 0; k < nb; k++) {
        acal_real du = b[k].u - ref[i][0] - su, dv = b[k].v - ref[i][1] - sv;
        if (du * du + dv * dv <= g2) { m++; one = k; }
      }
    n += m == 1;
    if (which) which[i] = m == 1 ? one : m ? -2 : -1;
  }
  return n;
}

acal_status acal_tracker_relocate(acal_tracker *t, const acal_blob *blobs, int nb, const acal_real (*ref)[2]) {
  if (!t || !ref || nb < 0 || (nb > 0 && !blobs)) return ACAL_ERR_ARGUMENT;
  if (t->abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  if (!(t->gate_px > 0)) return ACAL_ERR_ARGUMENT;
  int best = 0, rival = 0; /* rival: a shift more than a gate from the best explains as many */
  acal_real su = 0, sv = 0;
  /* the shifts that (track, blob) pairs propose, from at most
   * ACAL_RELOCATE_TRACKS tracks spread over the list: bounds the cost */
  const int stride = t->num_tracks > ACAL_RELOCATE_TRACKS ? (t->num_tracks + ACAL_RELOCATE_TRACKS - 1) / ACAL_RELOCATE_TRACKS : 1;
  for (int i = 0; i < t->num_tracks; i += stride)
    for (int k = 0; k < nb; k++) {
      acal_real u = blobs[k].u - ref[i][0], v = blobs[k].v - ref[i][1];
      if (!acal_isfinite(u) || !acal_isfinite(v)) continue;
      int c = relocate_count(t, blobs, nb, ref, u, v, NULL);
      if (c > best) { best = c; su = u; sv = v; rival = 0; }
      else if (c == best && c > 0 && (u - su) * (u - su) + (v - sv) * (v - sv) > t->gate_px * t->gate_px) rival = 1;
    }
  int which[ACAL_MAX_TRACKS];
  if (best > 0 && !rival) {
    relocate_count(t, blobs, nb, ref, su, sv, which);
    acal_real mu = 0, mv = 0; /* the mean shift of the matches: one noisy pair no longer sets it */
    for (int i = 0; i < t->num_tracks; i++)
      if (which[i] >= 0) { mu += blobs[which[i]].u - ref[i][0]; mv += blobs[which[i]].v - ref[i][1]; }
    mu /= (acal_real)best;
    mv /= (acal_real)best;
    if (relocate_count(t, blobs, nb, ref, mu, mv, NULL) >= best) relocate_count(t, blobs, nb, ref, mu, mv, which);
    uint8_t shared[ACAL_MAX_TRACKS]; /* one blob, one track */
    for (int i = 0; i < t->num_tracks; i++) {
      shared[i] = 0;
      for (int j = 0; j < t->num_tracks; j++) shared[i] |= j != i && which[i] >= 0 && which[i] == which[j];
    }
    for (int i = 0; i < t->num_tracks; i++) if (shared[i]) which[i] = -2;
  } else {
    for (int i = 0; i < t->num_tracks; i++) which[i] = rival ? -2 : -1;
  }
  for (int i = 0; i < t->num_tracks; i++) {
    acal_track *k = &t->track[i];
    k->du = k->dv = 0;
    if (which[i] >= 0) {
      k->blob = blobs[which[i]];
      k->state = ACAL_TRACK_OK;
      k->frames_lost = 0;
    } else {
      k->state = which[i] == -1 ? ACAL_TRACK_LOST : ACAL_TRACK_AMBIGUOUS;
      k->frames_lost++;
    }
  }
  return ACAL_OK;
}
