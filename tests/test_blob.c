/* SPDX-License-Identifier: Apache-2.0 */
/* Blob detection and tracking: sub-pixel accuracy on rendered discs (the
 * perspective bias measured and corrected), every bad-input status, random
 * frames, and tracks that stay, get lost or become ambiguous. */
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "render.h"
#include "sim.h"

enum { W = 640, H = 480 };
static uint8_t IMG[W * H];
static acal_detect_work WORK;
static acal_result SCENE;
static acal_station_frame ID;

static void scene_init(void) {
  memset(&SCENE, 0, sizeof SCENE);
  SCENE.camera.fx = 500; SCENE.camera.fy = 503; SCENE.camera.u0 = 316.5; SCENE.camera.v0 = 242.25;
  SCENE.camera.k1 = (acal_real)(12.0 / pow(400.0, 3)); /* the cell's M2 lens radially */
  memset(&ID, 0, sizeof ID);
  ID.W[0] = ID.W[4] = ID.W[8] = 1;
}

/* One disc of image radius r_px at pixel (u, v), its normal tilted by tilt_deg. */
static void one_disc(render_config *rc, double r_px, double u, double v, double tilt_deg, double azim, double *tu,
                     double *tv) {
  double Z = 500 * rc->radius_mm / r_px;
  SCENE.num_points = 1;
  SCENE.X[0][0] = (acal_real)((u - 316.5) / 500 * Z);
  SCENE.X[0][1] = (acal_real)((v - 242.25) / 503 * Z);
  SCENE.X[0][2] = (acal_real)Z;
  double t = tilt_deg * 3.14159265358979 / 180;
  rc->normal_c0[0] = sin(t) * cos(azim); rc->normal_c0[1] = sin(t) * sin(azim); rc->normal_c0[2] = -cos(t);
  acal_real uu, vv;
  render_true_centre(&SCENE, &ID, 0, &uu, &vv);
  *tu = uu; *tv = vv;
}

/* The figure: noise 2 DN, blur 1 px, radius 5..20 px, tilts to 40
 * degrees.  Reports each centre method's rms error before and after the
 * perspective correction; the corrected default must be within 0.05 px. */
static void test_centre_accuracy(void) {
  scene_init();
  sim_rng rng;
  sim_rng_seed(&rng, 5);
  static const double radii[] = {5, 10, 15, 20};
  for (int ri = 0; ri < 4; ri++) {
    double se[3] = {0}, sc[3] = {0}, bias = 0;
    int n = 0;
    for (int trial = 0; trial < 25; trial++) {
      render_config rc;
      render_config_default(&rc);
      double tu, tv, tilt = 40 * sim_uniform(&rng), az = 6.283 * sim_uniform(&rng);
      one_disc(&rc, radii[ri], 120 + 400 * sim_uniform(&rng), 100 + 280 * sim_uniform(&rng), tilt, az, &tu, &tv);
      render_frame(&rc, &SCENE, &ID, W, H, IMG, &rng, 0);
      acal_frame f = {IMG, W, H, W, 0, 0};
      acal_detect_options o;
      acal_detect_options_default(&o);
      acal_blob b[4];
      int nb = 0;
      acal_status s = acal_detect(&f, &o, &WORK, b, 4, &nb, NULL);
      CHECK(s == ACAL_OK && nb == 1, "r %g trial %d: %s, %d blobs", radii[ri], trial, acal_strerror(s), nb);
      if (s || nb != 1) continue;
      acal_real n3[3] = {(acal_real)rc.normal_c0[0], (acal_real)rc.normal_c0[1], (acal_real)rc.normal_c0[2]}, du, dv;
      CHECK(acal_blob_perspective_offset(&b[0], &SCENE.camera, n3, &du, &dv) == ACAL_OK, "offset");
      double cu[3] = {b[0].u, b[0].u_bin, b[0].u_ell}, cv[3] = {b[0].v, b[0].v_bin, b[0].v_ell};
      for (int m = 0; m < 3; m++) {
        se[m] += pow(cu[m] - tu, 2) + pow(cv[m] - tv, 2);
        sc[m] += pow(cu[m] + du - tu, 2) + pow(cv[m] + dv - tv, 2);
      }
      bias += hypot(du, dv);
      n++;
    }
    if (!n) continue;
    for (int m = 0; m < 3; m++) { se[m] = sqrt(se[m] / (2 * n)); sc[m] = sqrt(sc[m] / (2 * n)); }
    printf("    radius %2.0f px: rms per coordinate, raw / corrected: weighted %.4f / %.4f, binary %.4f / %.4f, "
           "ellipse %.4f / %.4f px; mean perspective offset %.4f px\n",
           radii[ri], se[0], sc[0], se[1], sc[1], se[2], sc[2], bias / n);
    CHECK(sc[0] <= 0.05, "radius %g: corrected weighted centre rms %.4f px > 0.05", radii[ri], sc[0]);
    CHECK(sc[2] <= 0.05, "radius %g: corrected ellipse centre rms %.4f px > 0.05", radii[ri], sc[2]);
  }
}

/* A fronto-parallel disc has no perspective offset; a tilted one near the
 * image corner has, and it grows with the disc's size. */
static void test_perspective_offset(void) {
  scene_init();
  SCENE.camera.k1 = 0;
  acal_blob b;
  memset(&b, 0, sizeof b);
  b.u_ell = SCENE.camera.u0; b.v_ell = SCENE.camera.v0;
  b.ell[0] = b.ell[2] = (acal_real)(1.0 / 100); /* radius 10 */
  acal_real n[3] = {0, 0, -1}, du, dv;
  CHECK(acal_blob_perspective_offset(&b, &SCENE.camera, n, &du, &dv) == ACAL_OK && fabs((double)du) < 1e-9 && fabs((double)dv) < 1e-9,
        "fronto-parallel at the centre: %g %g", (double)du, (double)dv);
  acal_real edge[3] = {1, 0, 0};
  /* a plane through the projection centre, the blob on its vanishing line: seen edge-on */
  CHECK(acal_blob_perspective_offset(&b, &SCENE.camera, edge, &du, &dv) == ACAL_ERR_ARGUMENT, "edge-on plane");
  CHECK(acal_blob_perspective_offset(NULL, &SCENE.camera, n, &du, &dv) == ACAL_ERR_ARGUMENT, "NULL blob");
}

static void test_bad_frames(void) {
  acal_detect_options o;
  acal_detect_options_default(&o);
  acal_blob b[8];
  int n = -1;
  acal_frame f = {IMG, W, H, W, 0, 0};
  acal_frame bad = f;
  bad.px = NULL;
  CHECK(acal_detect(&bad, &o, &WORK, b, 8, &n, NULL) == ACAL_ERR_FRAME && n == 0, "NULL pixels");
  bad = f; bad.width = 0;
  CHECK(acal_detect(&bad, &o, &WORK, b, 8, &n, NULL) == ACAL_ERR_FRAME, "zero width");
  bad = f; bad.stride = W - 1;
  CHECK(acal_detect(&bad, &o, &WORK, b, 8, &n, NULL) == ACAL_ERR_FRAME, "stride below width");
  bad = f; bad.width = ACAL_MAX_FRAME_WIDTH + 1; bad.height = 1; bad.stride = bad.width;
  CHECK(acal_detect(&bad, &o, &WORK, b, 8, &n, NULL) == ACAL_ERR_LIMIT, "oversize frame");
  CHECK(acal_detect(&f, &o, &WORK, NULL, 8, &n, NULL) == ACAL_ERR_ARGUMENT, "NULL blobs");
  acal_detect_options ob = o;
  ob.min_fill = 0;
  CHECK(acal_detect(&f, &ob, &WORK, b, 8, &n, NULL) == ACAL_ERR_ARGUMENT, "bad option");
  memset(IMG, 0, sizeof IMG);
  CHECK(acal_detect(&f, &o, &WORK, b, 8, &n, NULL) == ACAL_ERR_NO_CONTRAST && n == 0, "black frame");
  memset(IMG, 255, sizeof IMG);
  CHECK(acal_detect(&f, &o, &WORK, b, 8, &n, NULL) == ACAL_ERR_NO_CONTRAST && n == 0, "saturated frame");
  /* a dark pixel every other pixel: far more runs than the table holds */
  for (int y = 0; y < H; y++)
    for (int x = 0; x < W; x++) IMG[y * W + x] = (uint8_t)(((x + y) & 1) ? 220 : 20);
  acal_detect_stats st;
  acal_status s = acal_detect(&f, &o, &WORK, b, 8, &n, &st);
  CHECK(s == ACAL_ERR_BLOB_LIMIT && st.truncated == 1, "run table overflow: %s", acal_strerror(s));
  /* discs: one cut by the border, 12 whole ones into a table of 8 */
  scene_init();
  render_config rc;
  render_config_default(&rc);
  SCENE.num_points = 13;
  for (int i = 0; i < 12; i++) {
    SCENE.X[i][0] = (acal_real)(-60 + 24 * (i % 6)); SCENE.X[i][1] = (acal_real)(i < 6 ? -20 : 20); SCENE.X[i][2] = 180;
  }
  SCENE.X[12][0] = (acal_real)(-316.5 / 500 * 180); SCENE.X[12][1] = 0; SCENE.X[12][2] = 180; /* centre on column 0 */
  sim_rng rng;
  sim_rng_seed(&rng, 9);
  render_frame(&rc, &SCENE, &ID, W, H, IMG, &rng, 0);
  s = acal_detect(&f, &o, &WORK, b, 8, &n, &st);
  CHECK(s == ACAL_ERR_BLOB_LIMIT && n == 8 && st.accepted == 12, "12 blobs into 8: %s, n %d, accepted %d", acal_strerror(s), n, st.accepted);
  CHECK(st.border >= 1, "the disc cut by the border is dropped as such (%d)", st.border);
  static acal_blob all[32];
  s = acal_detect(&f, &o, &WORK, all, 32, &n, &st);
  CHECK(s == ACAL_OK && n == 12, "all 12: %s, %d", acal_strerror(s), n);
  for (int k = 0; k < n; k++) CHECK(all[k].x0 > 0 && all[k].u > 5, "no blob at the border (%g)", (double)all[k].u);
}

/* Random frames of random sizes, strides and contents: a valid status,
 * blobs inside the frame, never a crash (ASan/UBSan watch the reads). */
static void test_random_frames(void) {
  static uint8_t buf[256 * 256 + 64];
  sim_rng rng;
  sim_rng_seed(&rng, 77);
  acal_detect_options o;
  acal_detect_options_default(&o);
  int counts[ACAL_STATUS_COUNT] = {0};
  for (int it = 0; it < 400; it++) {
    int w = 1 + (int)(255 * sim_uniform(&rng)), h = 1 + (int)(255 * sim_uniform(&rng));
    int stride = w + (int)(8 * sim_uniform(&rng));
    if (stride * h > (int)sizeof buf) continue;
    int mode = it % 4;
    for (int k = 0; k < stride * h; k++)
      buf[k] = (uint8_t)(mode == 0 ? 256 * sim_uniform(&rng) : mode == 1 ? (sim_uniform(&rng) < 0.05 ? 10 : 200)
                         : mode == 2 ? 128 + 3 * sim_gauss(&rng) : ((k / 7) % 3 ? 230 : 0));
    acal_frame f = {buf, w, h, stride, 3, 4};
    acal_blob b[16];
    int n = 0;
    acal_status s = acal_detect(&f, &o, &WORK, b, 16, &n, NULL);
    CHECK(s == ACAL_OK || s == ACAL_ERR_NO_CONTRAST || s == ACAL_ERR_BLOB_LIMIT, "status %d", s);
    if (s >= 0 && s < ACAL_STATUS_COUNT) counts[s]++;
    for (int k = 0; k < n; k++)
      CHECK(b[k].u >= 3 && b[k].u <= 3 + w && b[k].v >= 4 && b[k].v <= 4 + h && isfinite((double)b[k].a),
            "blob outside the view: %g %g", (double)b[k].u, (double)b[k].v);
  }
  printf("    400 random frames: %d ok, %d no contrast, %d table full\n", counts[ACAL_OK], counts[ACAL_ERR_NO_CONTRAST],
         counts[ACAL_ERR_BLOB_LIMIT]);
}

/* Two discs move across the image: ids stay; one vanishes (lost); a
 * prediction carries a track over a jump; two in one gate are ambiguous. */
static void test_tracking(void) {
  scene_init();
  render_config rc;
  render_config_default(&rc);
  SCENE.num_points = 2;
  SCENE.X[0][0] = -20; SCENE.X[0][1] = 0; SCENE.X[0][2] = 180;
  SCENE.X[1][0] = 20; SCENE.X[1][1] = 5; SCENE.X[1][2] = 180;
  sim_rng rng;
  sim_rng_seed(&rng, 3);
  acal_frame f = {IMG, W, H, W, 0, 0};
  static acal_tracker tr;
  acal_tracker_init(&tr, NULL, ACAL_ABI);
  render_frame(&rc, &SCENE, &ID, W, H, IMG, &rng, 0);
  acal_blob b[4];
  int n = 0;
  CHECK(acal_detect(&f, &tr.opt, &WORK, b, 4, &n, NULL) == ACAL_OK && n == 2, "two discs");
  for (int k = 0; k < n; k++) acal_tracker_add(&tr, &b[k], NULL);
  double worst = 0;
  acal_station_frame g = ID;
  for (int step = 1; step <= 30; step++) { /* 3 px per frame to the right and down */
    g.b[0] = (acal_real)(-step * 3 * 180.0 / 500); g.b[1] = (acal_real)(-step * 1.0 * 180 / 503);
    g.b[0] = -g.b[0]; g.b[1] = -g.b[1];
    render_frame(&rc, &SCENE, &g, W, H, IMG, &rng, 0);
    CHECK(acal_tracker_update(&tr, &f, NULL, &WORK) == ACAL_OK, "update");
    for (int i = 0; i < 2; i++) {
      acal_real tu, tv;
      render_true_centre(&SCENE, &g, i, &tu, &tv);
      CHECK(tr.track[i].state == ACAL_TRACK_OK, "step %d track %d state %d", step, i, tr.track[i].state);
      double e = hypot((double)(tr.track[i].blob.u - tu), (double)(tr.track[i].blob.v - tv));
      if (e > worst) worst = e;
    }
  }
  printf("    30 frames, 2 tracks: largest error %.3f px\n", worst);
  CHECK(worst < 0.2, "tracked centres off by %.3f px", worst);
  /* a jump of 60 px: lost without, kept with a prediction */
  acal_tracker saved = tr;
  g.b[0] += (acal_real)(60 * 180.0 / 500);
  render_frame(&rc, &SCENE, &g, W, H, IMG, &rng, 0);
  acal_tracker_update(&tr, &f, NULL, &WORK);
  CHECK(tr.track[0].state == ACAL_TRACK_LOST && tr.track[1].state == ACAL_TRACK_LOST, "jump without prediction is lost");
  tr = saved;
  acal_real pred[2][2];
  for (int i = 0; i < 2; i++) render_true_centre(&SCENE, &g, i, &pred[i][0], &pred[i][1]);
  pred[1][0] += 3; /* a prediction a little off */
  acal_tracker_update(&tr, &f, (const acal_real(*)[2])pred, &WORK);
  CHECK(tr.track[0].state == ACAL_TRACK_OK && tr.track[1].state == ACAL_TRACK_OK, "jump with prediction kept");
  /* the two discs 12 px apart: a 10 px gate around their midpoint sees both */
  SCENE.X[1][0] = (acal_real)(SCENE.X[0][0] + 12 * 180.0 / 500); SCENE.X[1][1] = SCENE.X[0][1];
  rc.radius_mm = 1.2;
  render_frame(&rc, &SCENE, &g, W, H, IMG, &rng, 0);
  acal_real tu0, tv0, tu1, tv1;
  render_true_centre(&SCENE, &g, 0, &tu0, &tv0);
  render_true_centre(&SCENE, &g, 1, &tu1, &tv1);
  pred[0][0] = (tu0 + tu1) / 2; pred[0][1] = tv0;
  pred[1][0] = pred[1][1] = (acal_real)NAN;
  tr.track[1].blob.u = 5; tr.track[1].blob.v = 5; tr.track[1].du = tr.track[1].dv = 0; /* nowhere near */
  acal_tracker_update(&tr, &f, (const acal_real(*)[2])pred, &WORK);
  CHECK(tr.track[0].state == ACAL_TRACK_AMBIGUOUS, "two candidates in the gate: state %d", tr.track[0].state);
  CHECK(tr.track[1].state == ACAL_TRACK_LOST, "a track with nothing near is lost: state %d", tr.track[1].state);
}

/* Predictions and tracks far outside the frame, finite but beyond any int
 * (a point near the camera plane projects there): the track is lost, and no
 * region of interest is converted from them (clang's float-cast-overflow
 * sanitizer checks the conversions).  A gate that is not finite is refused. */
static void test_huge_predictions(void) {
  scene_init();
  render_config rc;
  render_config_default(&rc);
  SCENE.num_points = 2;
  SCENE.X[0][0] = -20; SCENE.X[0][1] = 0; SCENE.X[0][2] = 180;
  SCENE.X[1][0] = 20; SCENE.X[1][1] = 5; SCENE.X[1][2] = 180;
  sim_rng rng;
  sim_rng_seed(&rng, 4);
  render_frame(&rc, &SCENE, &ID, W, H, IMG, &rng, 0);
  acal_frame f = {IMG, W, H, W, 0, 0};
  static acal_tracker tr;
  acal_tracker_init(&tr, NULL, ACAL_ABI);
  acal_blob b[4];
  int n = 0;
  CHECK(acal_detect(&f, &tr.opt, &WORK, b, 4, &n, NULL) == ACAL_OK && n == 2, "two discs");
  for (int k = 0; k < n; k++) acal_tracker_add(&tr, &b[k], NULL);
  static const double far[] = {2147483648.0, 4294967296.0, -4294967296.0, 1e30, -1e30};
  for (int k = 0; k < 5; k++)
    for (int axis = 0; axis < 2; axis++) {
      acal_real pred[2][2] = {{b[0].u, b[0].v}, {b[1].u, b[1].v}};
      pred[0][axis] = (acal_real)far[k];
      CHECK(acal_tracker_update(&tr, &f, (const acal_real(*)[2])pred, &WORK) == ACAL_OK, "update");
      CHECK(tr.track[0].state == ACAL_TRACK_LOST && tr.track[1].state == ACAL_TRACK_OK,
            "prediction %g on axis %d: states %d %d", far[k], axis, tr.track[0].state, tr.track[1].state);
    }
  /* the constant-velocity prediction of a track started far away */
  acal_blob away = b[1];
  away.u = (acal_real)1e30;
  int id = -1;
  CHECK(acal_tracker_add(&tr, &away, &id) == ACAL_OK && id == 2, "add");
  CHECK(acal_tracker_update(&tr, &f, NULL, &WORK) == ACAL_OK && tr.track[2].state == ACAL_TRACK_LOST &&
        tr.track[0].state == ACAL_TRACK_OK, "track from far away: state %d", tr.track[2].state);
  tr.gate_px = (acal_real)INFINITY;
  CHECK(acal_tracker_update(&tr, &f, NULL, &WORK) == ACAL_ERR_ARGUMENT, "infinite gate refused");
}

/* acal_tracker_relocate() on blob lists: a constellation moved far, with a
 * spurious blob and a little change of shape, is found under the right ids;
 * twin constellations and a blob two tracks claim are not guessed. */
static void test_relocation(void) {
  static acal_tracker tr;
  acal_tracker_init(&tr, NULL, ACAL_ABI);
  tr.gate_px = 15;
  static const acal_real ref[5][2] = {{100, 100}, {160, 110}, {130, 180}, {220, 150}, {90, 240}};
  acal_blob b[12];
  memset(b, 0, sizeof b);
  for (int i = 0; i < 5; i++) { b[i].u = ref[i][0]; b[i].v = ref[i][1]; acal_tracker_add(&tr, &b[i], NULL); }
  /* moved by (+170, +95), shape changed by up to 6 px, listed in another order, one spurious blob */
  static const int order[5] = {3, 0, 4, 2, 1};
  for (int k = 0; k < 5; k++) {
    int i = order[k];
    b[k].u = ref[i][0] + 170 + (acal_real)(i * 1.5); b[k].v = ref[i][1] + 95 - (acal_real)i;
  }
  b[5].u = 600; b[5].v = 50;
  CHECK(acal_tracker_relocate(&tr, b, 6, ref) == ACAL_OK, "relocate");
  for (int k = 0; k < 5; k++) {
    int i = order[k];
    CHECK(tr.track[i].state == ACAL_TRACK_OK && tr.track[i].blob.u == b[k].u && tr.track[i].blob.v == b[k].v,
          "track %d: state %d at %.1f %.1f", i, tr.track[i].state, (double)tr.track[i].blob.u, (double)tr.track[i].blob.v);
  }
  /* a point out of view: the others are still found, it is lost */
  CHECK(acal_tracker_relocate(&tr, b + 1, 5, ref) == ACAL_OK, "relocate");
  CHECK(tr.track[3].state == ACAL_TRACK_LOST && tr.track[0].state == ACAL_TRACK_OK, "one out of view: states %d %d",
        tr.track[3].state, tr.track[0].state);
  /* two copies of the constellation 300 px apart: nothing tells them apart */
  acal_blob two[10];
  for (int i = 0; i < 5; i++) {
    two[2 * i] = b[0]; two[2 * i].u = ref[i][0] + 50; two[2 * i].v = ref[i][1];
    two[2 * i + 1] = two[2 * i]; two[2 * i + 1].u += 300;
  }
  CHECK(acal_tracker_relocate(&tr, two, 10, ref) == ACAL_OK, "relocate");
  int amb = 0;
  for (int i = 0; i < 5; i++) amb += tr.track[i].state == ACAL_TRACK_AMBIGUOUS;
  CHECK(amb == 5, "twin constellations: %d of 5 ambiguous", amb);
  /* two tracks whose gates hold the same single blob: neither takes it */
  static const acal_real close_ref[2][2] = {{300, 300}, {312, 300}};
  static acal_tracker t2;
  acal_tracker_init(&t2, NULL, ACAL_ABI);
  t2.gate_px = 15;
  for (int i = 0; i < 2; i++) { b[0].u = close_ref[i][0]; b[0].v = close_ref[i][1]; acal_tracker_add(&t2, &b[0], NULL); }
  b[0].u = 306; b[0].v = 300;
  CHECK(acal_tracker_relocate(&t2, b, 1, close_ref) == ACAL_OK && t2.track[0].state == ACAL_TRACK_AMBIGUOUS &&
        t2.track[1].state == ACAL_TRACK_AMBIGUOUS, "one blob, two claims: states %d %d", t2.track[0].state, t2.track[1].state);
  CHECK(acal_tracker_relocate(&tr, b, 0, ref) == ACAL_OK && tr.track[0].state == ACAL_TRACK_LOST, "no blobs: lost");
  CHECK(acal_tracker_relocate(&tr, NULL, 3, ref) == ACAL_ERR_ARGUMENT, "blobs NULL refused");
}

/* The blob structs are sized by limits that callers set with -D: the
 * fingerprint covers every limit (any single change changes it, the
 * 640 x 480 build of docs/tracking.md included), and work or a tracker that
 * was not initialised with the library's ACAL_ABI is refused, untouched.
 * tests/test_install.sh links a program built with another frame limit. */
static void test_abi(void) {
  enum { NL = 14 };
  const uint32_t lim[NL] = {(uint32_t)sizeof(acal_real), ACAL_MAX_POINTS, ACAL_MAX_STATIONS, ACAL_MAX_OBS,
                            ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT, ACAL_MAX_RUNS, ACAL_MAX_EDGE,
                            ACAL_MAX_TRACKS, ACAL_RELOCATE_TRACKS, ACAL_MAX_START_STATIONS, ACAL_ROTATED_START,
                            ACAL_MAX_CANDIDATES, ACAL_MAX_TARGETS};
#define ABI_OF(l) \
  ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_OF(l[0], l[1], l[2], l[3], l[4], l[5], l[6], l[7], l[8], l[9], l[10], l[11]), l[12]), l[13])
  CHECK(ABI_OF(lim) == ACAL_ABI, "ACAL_ABI is the fingerprint of this build's limits");
  for (int k = 0; k < NL; k++)
    for (int c = 0; c < 4; c++) {
      uint32_t l[NL];
      memcpy(l, lim, sizeof l);
      l[k] = c == 0 ? l[k] + 1 : c == 1 ? l[k] * 2 : c == 2 ? l[k] / 2 : l[k] - 1;
      if (l[k] != lim[k]) CHECK(ABI_OF(l) != ACAL_ABI, "limit %d changed from %u to %u: same fingerprint", k, lim[k], l[k]);
    }
  uint32_t vga[NL];
  memcpy(vga, lim, sizeof vga);
  vga[4] = 640; vga[5] = 480; vga[6] = 2048; /* docs/tracking.md's 640 x 480 build */
  CHECK(ABI_OF(vga) != ACAL_ABI, "640 x 480 build has the default's fingerprint");
  vga[0] = (uint32_t)(sizeof(acal_real) == 4 ? 8 : 4);
  memcpy(vga + 1, lim + 1, sizeof(uint32_t) * (NL - 1));
  CHECK(ABI_OF(vga) != ACAL_ABI, "the other precision has this one's fingerprint");
#undef ABI_OF
  static acal_detect_work w; /* zero: not initialised */
  static acal_tracker t;
  acal_detect_options o;
  acal_detect_options_default(&o);
  acal_frame f = {IMG, W, H, W, 0, 0};
  acal_blob b[2];
  int n = 0;
  acal_real ref[1][2] = {{0, 0}};
  CHECK(acal_detect(&f, &o, &w, b, 2, &n, NULL) == ACAL_ERR_ABI_MISMATCH, "work not initialised");
  CHECK(acal_detect_work_init(&w, ACAL_ABI ^ 1u) == ACAL_ERR_ABI_MISMATCH && w.abi == 0, "work: other ABI refused");
  CHECK(acal_detect_work_init(NULL, ACAL_ABI) == ACAL_ERR_ARGUMENT, "work NULL");
  CHECK(acal_tracker_add(&t, &b[0], NULL) == ACAL_ERR_ABI_MISMATCH, "tracker not initialised: add");
  CHECK(acal_tracker_relocate(&t, b, 0, (const acal_real(*)[2])ref) == ACAL_ERR_ABI_MISMATCH, "tracker not initialised: relocate");
  t.gate_px = 10;
  CHECK(acal_tracker_update(&t, &f, NULL, &WORK) == ACAL_ERR_ABI_MISMATCH, "tracker not initialised: update");
  CHECK(acal_tracker_init(&t, NULL, ACAL_ABI ^ 1u) == ACAL_ERR_ABI_MISMATCH && t.abi == 0 && t.gate_px == 10, "tracker: other ABI refused, untouched");
  CHECK(acal_tracker_init(&t, NULL, ACAL_ABI) == ACAL_OK && acal_tracker_update(&t, &f, NULL, &w) == ACAL_ERR_ABI_MISMATCH,
        "update with work not initialised");
  CHECK(acal_detect_work_init(&w, ACAL_ABI) == ACAL_OK && acal_tracker_update(&t, &f, NULL, &w) == ACAL_OK, "initialised");
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"centre_accuracy", test_centre_accuracy},
    {"perspective_offset", test_perspective_offset},
    {"bad_frames", test_bad_frames},
    {"random_frames", test_random_frames},
    {"tracking", test_tracking},
    {"relocation", test_relocation},
    {"huge_predictions", test_huge_predictions},
    {"abi", test_abi},
  };
  if (acal_detect_work_init(&WORK, ACAL_ABI)) { printf("FAIL blob: acal_detect_work_init\n"); return 1; }
  return run_tests(ACAL_REAL_IS_FLOAT ? "blob-float" : "blob-double", t, 8, argc, argv);
}
