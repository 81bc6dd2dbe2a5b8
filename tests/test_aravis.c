/* SPDX-License-Identifier: Apache-2.0 */
/* The GenICam backend (port/linux/aravis.c) against Aravis' simulated
 * cameras: the in-process Fake_1 (frames filled with our patterns and our
 * rendered cell) and, with ARAVIS_GV_PID set, the GigE Vision one that
 * tests/test_aravis.sh starts on the loopback interface (killed to unplug). */
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "acal_linux.h"
#include "check.h"
#include "render.h"
#include "sim.h"

enum { W = 320, H = 240 };
static uint8_t g8[640 * 480];
static uint16_t g16[640 * 480];
static char err[512];

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_REALTIME, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The bit-by-bit packing of the PFNC "p" formats (LSB first), written apart
 * from the unpacker's word arithmetic. */
static void pack_bits(const uint16_t *v, int n, int bits, uint8_t *out, size_t len) {
  memset(out, 0, len);
  for (int i = 0; i < n; i++)
    for (int b = 0; b < bits; b++)
      if (v[i] >> b & 1) { size_t at = (size_t)i * (size_t)bits + (size_t)b; out[at / 8] |= (uint8_t)(1u << at % 8); }
}

static void test_unpack(void) {
  uint16_t px[8];
  uint8_t gray[8];
  const uint8_t m12p[] = {0xbc, 0x3a, 0x12}, m12g[] = {0xab, 0x3c, 0x12}, m10g[] = {0xff, 0x13, 0x00};
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO12P, m12p, 3, 2, 1, gray, px) == 12 && px[0] == 0xabc && px[1] == 0x123 && gray[0] == 0xab && gray[1] == 0x12,
        "Mono12p: %03x %03x / %02x %02x", px[0], px[1], gray[0], gray[1]);
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO12_PACKED, m12g, 3, 2, 1, gray, px) == 12 && px[0] == 0xabc && px[1] == 0x123,
        "Mono12Packed: %03x %03x", px[0], px[1]);
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO10_PACKED, m10g, 3, 2, 1, gray, px) == 10 && px[0] == 0x3ff && px[1] == 0x001 && gray[0] == 0xff && gray[1] == 0,
        "Mono10Packed: %03x %03x", px[0], px[1]);
  const uint8_t m16[] = {0x34, 0x12, 0xff, 0xff}, m10[] = {0xff, 0x03, 0x00, 0x02};
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO16, m16, 4, 1, 2, gray, px) == 16 && px[0] == 0x1234 && px[1] == 0xffff && gray[0] == 0x12, "Mono16");
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO10, m10, 4, 2, 1, gray, px) == 10 && px[0] == 0x3ff && px[1] == 0x200 && gray[1] == 0x80, "Mono10");
  /* 7 pixels (odd: the last group partial) of every value range through the packers */
  const uint16_t v12[7] = {0, 0xfff, 0x800, 0x001, 0x7ff, 0xa5a, 0x5a5}, v10[7] = {0, 0x3ff, 0x200, 0x001, 0x1ff, 0x2aa, 0x155};
  uint8_t buf[16];
  pack_bits(v12, 7, 12, buf, 11);
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO12P, buf, 11, 7, 1, NULL, px) == 12 && !memcmp(px, v12, sizeof v12), "Mono12p, 7 pixels");
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO12P, buf, 10, 7, 1, NULL, px) == -EOVERFLOW, "Mono12p, a byte short");
  pack_bits(v10, 7, 10, buf, 9);
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO10P, buf, 9, 7, 1, gray, px) == 10 && !memcmp(px, v10, sizeof v10) && gray[1] == 0xff && gray[6] == 0x55,
        "Mono10p, 7 pixels");
  CHECK(acal_mono_unpack(ACAL_PFNC_MONO12_PACKED, m12g, 2, 2, 1, gray, px) == -EOVERFLOW, "Mono12Packed short");
  CHECK(acal_mono_unpack(0x02180014 /* RGB8 */, m12g, 3, 1, 1, gray, px) == -EINVAL, "RGB8 is not read");
}

static void test_missing_camera(void) {
  acal_aravis s;
  int r = acal_aravis_open(&s, "NoSuchCam_7", W, H, NULL, err, sizeof err);
  CHECK(r == -ENODEV, "open: %d", r);
  CHECK(strstr(err, "NoSuchCam_7") && strstr(err, "not found"), "the error names the camera: %s", err);
  acal_aravis_close(&s);
}

static void test_format_refused(void) {
  acal_aravis s;
  int r = acal_aravis_open(&s, "Fake_1", W, H, "Mono12p", err, sizeof err);
  CHECK(r == -ENOTSUP, "Mono12p: %d", r);
  CHECK(strstr(err, "Fake_1") && strstr(err, "Mono12p") && strstr(err, "Mono16"), "names the camera, the format and what it offers: %s", err);
  r = acal_aravis_open(&s, "Fake_1", W, H, "RGB8", err, sizeof err);
  CHECK(r == -ENOTSUP && strstr(err, "RGB8") && strstr(err, "not one we read"), "RGB8: %d %s", r, err);
  acal_aravis_close(&s);
}

/* A ramp that changes with every frame: v = base + k (Mono8) or base + 256 k
 * (Mono16: values beyond 8 bits), the frame number k in pixel 0's top bits. */
static unsigned ramp(int i, int w, int k, int deep) { return ((unsigned)(i % w * 97 + i / w * 13) + (unsigned)k * (deep ? 256u : 1u)) & (deep ? 0xffffu : 0xffu); }
typedef struct pattern { int count; volatile int slow_ms; } pattern;
static void fill_pattern(void *ctx, uint8_t *px, size_t size, int w, int h, uint32_t pf) {
  pattern *p = ctx;
  int k = p->count++;
  if (p->slow_ms) { struct timespec t = {0, p->slow_ms * 1000000L}; p->slow_ms = 0; nanosleep(&t, NULL); } /* a camera slower than the wait */
  for (int i = 0; i < w * h; i++) {
    unsigned v = ramp(i, w, k, pf == ACAL_PFNC_MONO16);
    if (pf == ACAL_PFNC_MONO16 && (size_t)(2 * i + 1) < size) { px[2 * i] = (uint8_t)v; px[2 * i + 1] = (uint8_t)(v >> 8); }
    else if (pf == ACAL_PFNC_MONO8 && (size_t)i < size) px[i] = (uint8_t)v;
  }
}

static void test_mono8(void) {
  acal_aravis s;
  int r = acal_aravis_open(&s, "Fake_1", W, H, NULL, err, sizeof err);
  CHECK(r == 0, "open: %s", err);
  if (r) return;
  CHECK(s.width == W && s.height == H && s.bits == 8 && !strcmp(s.format, "Mono8"), "%dx%d %s (%d bits)", s.width, s.height, s.format, s.bits);
  /* the camera's own test pattern first: not a flat frame */
  r = acal_aravis_grab(&s, g8, sizeof g8, 2000, err, sizeof err);
  int lo = 255, hi = 0;
  for (int i = 0; i < W * H; i++) { lo = g8[i] < lo ? g8[i] : lo; hi = g8[i] > hi ? g8[i] : hi; }
  CHECK(r == 0 && hi - lo > 50, "its test pattern: %d, grey %d..%d: %s", r, lo, hi, err);
  pattern p = {0, 0};
  CHECK(acal_aravis_fake_fill(&s, fill_pattern, &p, err, sizeof err) == 0, "fill: %s", err);
  struct timespec pause = {0, 100000000};
  nanosleep(&pause, NULL); /* the frame being filled with its pattern is done */
  acal_aravis_flush(&s);
  uint64_t t0 = 0, d0 = 0;
  int exact = 0, n = 12;
  for (int f = 0; f < n; f++) {
    r = acal_aravis_grab(&s, g8, sizeof g8, 2000, err, sizeof err);
    CHECK(r == 0, "frame %d: %s", f, err);
    if (r) break;
    int k = g8[0], ok = 1;
    for (int i = 0; i < W * H && ok; i++) ok = g8[i] == ramp(i, W, k, 0);
    exact += ok;
    CHECK(!f || (s.last_timestamp_us > t0 && s.last_device_timestamp_ns > d0), "frame %d: timestamps %llu after %llu us, %llu after %llu ns", f,
          (unsigned long long)s.last_timestamp_us, (unsigned long long)t0, (unsigned long long)s.last_device_timestamp_ns, (unsigned long long)d0);
    t0 = s.last_timestamp_us; d0 = s.last_device_timestamp_ns;
  }
  CHECK(exact == n, "%d of %d frames are the pattern filled", exact, n);
  CHECK(fabs((double)t0 * 1e-6 - now_s()) < 5, "the host timestamp is the real-time clock's: %.3f vs %.3f", (double)t0 * 1e-6, now_s());
  printf("    Mono8 %dx%d: %u frames, %u gaps\n", s.width, s.height, (unsigned)s.frames, (unsigned)s.frame_gaps);
  r = acal_aravis_grab(&s, g8, (size_t)(W * H - 1), 2000, err, sizeof err);
  CHECK(r == -EOVERFLOW && strstr(err, "does not fit"), "a small buffer: %d %s", r, err);
  acal_aravis_close(&s);
  acal_aravis_close(&s);
}

static void test_mono16(void) {
  acal_aravis s;
  int r = acal_aravis_open(&s, "Fake_1", 640, 480, "Mono16", err, sizeof err);
  CHECK(r == 0, "open: %s", err);
  if (r) return;
  CHECK(s.width == 640 && s.height == 480 && s.bits == 16 && s.pixelformat == ACAL_PFNC_MONO16, "%dx%d %s", s.width, s.height, s.format);
  pattern p = {0, 0};
  acal_aravis_fake_fill(&s, fill_pattern, &p, err, sizeof err);
  struct timespec pause = {0, 100000000};
  nanosleep(&pause, NULL);
  acal_aravis_flush(&s);
  int ok16 = 0, ok8 = 0, n = 6, beyond8 = 0;
  for (int f = 0; f < n; f++) {
    r = acal_aravis_grab16(&s, g16, sizeof g16 / sizeof g16[0], 2000, err, sizeof err);
    CHECK(r == 0, "grab16: %s", err);
    if (r) break;
    int k = g16[0] >> 8, ok = 1;
    for (int i = 0; i < 640 * 480 && ok; i++) { ok = g16[i] == ramp(i, 640, k, 1); beyond8 |= g16[i] > 255; }
    ok16 += ok;
    r = acal_aravis_grab(&s, g8, sizeof g8, 2000, err, sizeof err);
    k = g8[0];
    ok = r == 0;
    for (int i = 0; i < 640 * 480 && ok; i++) ok = g8[i] == ramp(i, 640, k, 1) >> 8;
    ok8 += ok;
  }
  CHECK(ok16 == n && beyond8, "%d of %d 16-bit frames exact (values beyond 8 bits: %d)", ok16, n, beyond8);
  CHECK(ok8 == n, "%d of %d frames read as their top 8 bits", ok8, n);
  printf("    Mono16 %dx%d: %u frames\n", s.width, s.height, (unsigned)s.frames);
  acal_aravis_close(&s);
}

/* Aravis' in-process simulated camera streams at its frame rate whatever
 * the trigger (only its GigE Vision one waits for TriggerSoftware): here the
 * trigger features are set and each grab fires it; the timeout comes from a
 * frame slower than the wait. */
static void test_trigger_and_timeout(void) {
  acal_aravis s;
  int r = acal_aravis_open(&s, "Fake_1", W, H, "Mono8", err, sizeof err);
  CHECK(r == 0, "open: %s", err);
  if (r) return;
  int us = acal_aravis_set_exposure(&s, 5000, err, sizeof err);
  CHECK(us == 5000, "exposure: %d %s", us, err);
  r = acal_aravis_set_trigger(&s, "Line7", err, sizeof err);
  CHECK(r == -ENOTSUP && strstr(err, "Line7") && strstr(err, "Software"), "no such line: %d %s", r, err);
  CHECK(acal_aravis_set_trigger(&s, "Software", err, sizeof err) == 0 && s.software_trigger, "Software: %s", err);
  uint64_t last = 0, t_last = 0;
  int n = 8, later = 0, consecutive = 0;
  for (int f = 0; f < n; f++) {
    r = acal_aravis_grab(&s, g8, sizeof g8, 2000, err, sizeof err);
    CHECK(r == 0, "triggered frame %d: %s", f, err);
    later += !f || s.last_timestamp_us > t_last;
    consecutive += !f || s.last_frame_id == last + 1 || s.last_frame_id < last; /* its 16-bit frame ids wrap */
    last = s.last_frame_id; t_last = s.last_timestamp_us;
  }
  CHECK(later == n && consecutive == n, "%d of %d later, %d of %d consecutive", later, n, consecutive, n);
  pattern p = {0, 0};
  acal_aravis_fake_fill(&s, fill_pattern, &p, err, sizeof err);
  p.slow_ms = 900;
  struct timespec pause = {0, 100000000};
  nanosleep(&pause, NULL); /* the frame being filled is done, the next one is slow */
  acal_aravis_flush(&s);
  double t0 = now_s();
  r = acal_aravis_grab(&s, g8, sizeof g8, 300, err, sizeof err);
  double dt = now_s() - t0;
  CHECK(r == -ETIMEDOUT && strstr(err, "no frame within 300 ms") && dt >= 0.29 && dt < 0.8, "timeout: %d after %.3f s: %s", r, dt, err);
  r = acal_aravis_grab(&s, g8, sizeof g8, 2000, err, sizeof err);
  CHECK(r == 0, "the slow frame after all: %s", err);
  printf("    software trigger: %d frames; a 900 ms frame timed out after %.3f s\n", n, dt);
  acal_aravis_close(&s);
}

/* ---- the simulated cell through the camera: our rendered frames in,
 * the detector on the grabbed frames, the calibration against the truth ---- */
typedef struct cell_cam {
  acal_aravis cam;
  const acal_result *truth;
  acal_station_frame f; /* where the camera is: written before each grab */
  volatile int station;   /* its number, written into pixel 0 of the frames rendered there */
  render_config rc;
  sim_rng rng;
  int rendered, stale;
  acal_detect_work work;
  acal_detect_options det;
} cell_cam;
static cell_cam cc;
static acal_problem problem;
static acal_result truth, result;
static acal_workspace ws;

static void fill_cell(void *ctx, uint8_t *px, size_t size, int w, int h, uint32_t pf) {
  cell_cam *c = ctx;
  if (pf != ACAL_PFNC_MONO8 || size < (size_t)w * (size_t)h || !c->truth) return;
  int station = c->station;
  render_frame(&c->rc, c->truth, &c->f, w, h, px, &c->rng, 0);
  px[0] = (uint8_t)station;
  c->rendered++;
}

static int observe_cell(void *ctx, const acal_result *t, const acal_station_frame *f, int station, int *point, acal_real *u, acal_real *v) {
  cell_cam *c = ctx;
  c->station = -1; /* no frame is this station's while its pose is written */
  c->f = *f;
  c->truth = t;
  c->station = station;
  /* the simulated camera streams on: frames rendered before are skipped */
  int r = -1, tries = 0;
  for (; tries < 20 && (r || g8[0] != (uint8_t)station); tries++) r = acal_aravis_grab(&c->cam, g8, sizeof g8, 3000, err, sizeof err);
  if (r || g8[0] != (uint8_t)station) { printf("    station %d: %s\n", station, r ? err : "no frame of this station"); return -1; }
  g8[0] = g8[1];
  c->stale += tries - 1;
  acal_frame fr = {g8, c->cam.width, c->cam.height, c->cam.width, 0, 0};
  static acal_blob blobs[256];
  int nb = 0, n = 0;
  acal_status s = acal_detect(&fr, &c->det, &c->work, blobs, 256, &nb, NULL);
  if (s && s != ACAL_ERR_BLOB_LIMIT) { printf("    station %d: detection: %s\n", station, acal_strerror(s)); return -1; }
  for (int i = 0; i < t->num_points; i++) { /* each point labelled by its true image within 3 px */
    acal_real tu, tv;
    int best = -1;
    double bd = 9;
    if (render_true_centre(t, f, i, &tu, &tv)) continue;
    for (int k = 0; k < nb; k++) {
      double d = pow((double)(blobs[k].u - tu), 2) + pow((double)(blobs[k].v - tv), 2);
      if (d < bd) { bd = d; best = k; }
    }
    if (best >= 0) { point[n] = i; u[n] = blobs[best].u; v[n] = blobs[best].v; n++; }
  }
  return n;
}

static void test_calibrate(void) {
  sim_config c;
  sim_config_default(&c);
  c.points = 6;
  c.model = ACAL_MODEL_RADIAL;
  c.robot_t_mm = c.robot_r_deg = 0;
  c.seed = 3;
  c.observe = observe_cell;
  c.observe_ctx = &cc;
  render_config_default(&cc.rc);
  sim_rng_seed(&cc.rng, 7);
  acal_detect_options_default(&cc.det);
  int r = acal_detect_work_init(&cc.work, ACAL_ABI);
  CHECK(r == 0, "detector work");
  r = acal_aravis_open(&cc.cam, "Fake_1", c.width, c.height, "Mono8", err, sizeof err);
  if (!r) r = acal_aravis_set_trigger(&cc.cam, "Software", err, sizeof err);
  if (!r) r = acal_aravis_fake_fill(&cc.cam, fill_cell, &cc, err, sizeof err);
  CHECK(r == 0, "camera: %s", err);
  if (r) return;
  double t0 = now_s();
  r = sim_generate(&c, &problem, &truth, err, sizeof err);
  CHECK(r == 0, "the cell through the camera: %s", err);
  double dt = now_s() - t0;
  acal_aravis_close(&cc.cam);
  if (r) return;
  CHECK((int)cc.cam.frames == problem.num_stations + cc.stale, "%d stations, %d frames rendered, %u grabbed, %d of them before their station",
        problem.num_stations, cc.rendered, (unsigned)cc.cam.frames, cc.stale);
  acal_options o;
  acal_options_default(&o);
  o.model = ACAL_MODEL_RADIAL;
  acal_status st = acal_calibrate(&problem, &o, &ws, &result);
  CHECK(st == ACAL_OK, "calibration: %s", acal_strerror(st));
  if (st) return;
  int within = 0;
  double worst = 0;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) {
    double e = fabs((double)(acal_param_value(&result, k) - acal_param_value(&truth, k))), sg = (double)acal_param_sigma(&result, k);
    if (sg <= 0) { within++; continue; } /* not estimated in this model */
    /* the frames are noise-free to 0.01 px: the centres' perspective bias
     * (uncorrected here) is above 5 sigma, within 0.2% of the value */
    double tol = 5 * sg + 0.002 * fabs((double)acal_param_value(&truth, k));
    within += e <= tol;
    if (e > tol) printf("    %s: %.6g, true %.6g, sigma %.3g\n", acal_params[k].name, (double)acal_param_value(&result, k), (double)acal_param_value(&truth, k), sg);
    if (e / sg > worst) worst = e / sg;
  }
  CHECK(within == ACAL_NUM_GLOBAL, "%d of %d parameters within 5 sigma + 0.2%% of the truth (worst %.2f sigma)", within, ACAL_NUM_GLOBAL, worst);
  CHECK(result.summary.rms_px < 0.3, "rms %.3f px", (double)result.summary.rms_px);
  printf("    %d stations (%d frames grabbed), %d observations through Fake_1 in %.1f s: rms %.3f px, fx %.2f (true %.2f), worst %.2f sigma\n", problem.num_stations,
         (int)cc.cam.frames, problem.num_obs, dt, (double)result.summary.rms_px, (double)result.camera.fx, (double)truth.camera.fx, worst);
}

/* The GigE Vision simulated camera that tests/test_aravis.sh started: found
 * on the loopback interface, grabbed from, then killed: unplugged. */
static void test_gv_unplug(void) {
  const char *pid = getenv("ARAVIS_GV_PID"), *name = getenv("ARAVIS_GV_NAME");
  CHECK(pid && name, "ARAVIS_GV_PID and ARAVIS_GV_NAME (set by tests/test_aravis.sh) are missing");
  if (!pid || !name) return;
  acal_aravis s;
  int r = acal_aravis_open(&s, name, W, H, NULL, err, sizeof err);
  CHECK(r == 0, "open %s: %s", name, err);
  if (r) return;
  int got = 0;
  for (int f = 0; f < 5; f++) got += acal_aravis_grab(&s, g8, sizeof g8, 3000, err, sizeof err) == 0;
  CHECK(got == 5, "%d of 5 frames over GigE Vision: %s", got, err);
  kill((pid_t)atol(pid), SIGKILL);
  double t0 = now_s();
  r = 0;
  while (now_s() - t0 < 15 && (r == 0 || r == -ETIMEDOUT || r == -EAGAIN)) r = acal_aravis_grab(&s, g8, sizeof g8, 500, err, sizeof err);
  CHECK(r == -ENODEV && strstr(err, "unplugged"), "after the camera went: %d after %.1f s: %s", r, now_s() - t0, err);
  printf("    %s: %u frames, unplug seen after %.1f s\n", name, (unsigned)s.frames, now_s() - t0);
  acal_aravis_close(&s);
}

int main(int argc, char **argv) {
  test_case t[] = {{"unpack", test_unpack}, {"missing-camera", test_missing_camera}, {"format-refused", test_format_refused},
                   {"mono8", test_mono8}, {"mono16", test_mono16}, {"trigger-timeout", test_trigger_and_timeout},
                   {"calibrate", test_calibrate}, {"gv-unplug", test_gv_unplug}};
  return run_tests("aravis", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
