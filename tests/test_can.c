/* SPDX-License-Identifier: Apache-2.0 */
/* The CAN protocol: round trips, and the strict decoder's every rejection. */
#include <string.h>
#include "acal/acal.h"
#include "check.h"
#include "sim.h"

static acal_can_ids IDS;

static void test_round_trips(void) {
  acal_can_ids_default(&IDS);
  acal_can_frame f[ACAL_CAN_MAX_FRAMES];
  acal_can_command c = {ACAL_CAN_CMD_START, 3, 0, 0, 0, 0}, c2;
  acal_can_encode_command(&IDS, &c, f);
  CHECK(f[0].id == 0x401 && f[0].len == 8, "command id %x", (unsigned)f[0].id);
  CHECK(acal_can_decode_command(&IDS, f, &c2) == ACAL_OK && c2.command == 1 && c2.model == 3 && c2.plan == 0, "command");
  acal_can_status s = {ACAL_CAN_FAILED, ACAL_ERR_TIMEOUT, 7, 49, 40, 0, 255}, s2;
  acal_can_encode_status(&IDS, &s, f);
  CHECK(acal_can_decode_status(&IDS, f, &s2) == ACAL_OK && s2.state == s.state && s2.error == s.error && s2.station == 7 && s2.stations == 49 && s2.progress == 40 && s2.phase == 0 && s2.rejected == 255, "status");
  acal_can_pose p, p2;
  memset(&p, 0, sizeof p);
  memset(&p2, 0, sizeof p2);
  p.station = 17; p.t[0] = 600.125f; p.t[1] = -1.5f; p.t[2] = 450; p.q[0] = p.q[1] = p.q[3] = 0.5f; p.q[2] = -0.5f;
  acal_can_encode_pose(&IDS, ACAL_CAN_POSE, 200, &p, f);
  acal_can_rx rx;
  acal_can_rx_init(&rx, &IDS, ACAL_CAN_POSE);
  int done = 0;
  for (int k = 0; k < ACAL_CAN_POSE_FRAMES; k++) CHECK(acal_can_rx_feed(&rx, &f[k], &done) == ACAL_OK, "frame %d", k);
  CHECK(done && acal_can_rx_pose(&rx, &p2) == ACAL_OK && !memcmp(&p, &p2, sizeof p), "pose round trip");
  acal_can_result r, r2;
  memset(&r, 0, sizeof r);
  r.valid = 1; r.model = 2; r.stations = 98; r.rms_px = 0.3f;
  for (int k = 0; k < 13; k++) { r.value[k] = (float)k * 1.25f; r.sigma[k] = (float)k / 3; }
  acal_can_encode_result(&IDS, 1, &r, f);
  acal_can_rx_init(&rx, &IDS, ACAL_CAN_RESULT);
  for (int k = 0; k < ACAL_CAN_RESULT_FRAMES; k++) acal_can_rx_feed(&rx, &f[k], &done);
  CHECK(done && acal_can_rx_result(&rx, &r2) == ACAL_OK && !memcmp(r.value, r2.value, sizeof r.value) && !memcmp(r.sigma, r2.sigma, sizeof r.sigma), "result");
  IDS.base = 0x7f0;
  CHECK(acal_can_id(&IDS, ACAL_CAN_HEARTBEAT) == 0, "ids beyond 11 bits are refused");
  acal_can_ids_default(&IDS);
}

static void test_rejections(void) {
  acal_can_frame f[ACAL_CAN_POSE_FRAMES], g;
  acal_can_pose p = {3, {1, 2, 3}, {1, 0, 0, 0}};
  acal_can_encode_pose(&IDS, ACAL_CAN_POSE, 1, &p, f);
  acal_can_rx rx;
  acal_can_rx_init(&rx, &IDS, ACAL_CAN_POSE);
  int done = 0;
  g = f[0]; g.len = 7;
  CHECK(acal_can_rx_feed(&rx, &g, &done) == ACAL_ERR_CAN_FRAME && rx.stats.bad_length == 1, "short frame");
  g = f[0]; g.id = 0x432;
  CHECK(acal_can_rx_feed(&rx, &g, &done) == ACAL_ERR_CAN_FRAME, "another node's id");
  /* duplicate frame: ignored, the message still completes */
  acal_can_rx_feed(&rx, &f[0], &done);
  acal_can_rx_feed(&rx, &f[1], &done);
  CHECK(acal_can_rx_feed(&rx, &f[1], &done) == ACAL_ERR_CAN_DUPLICATE && rx.stats.duplicate == 1, "duplicate");
  for (int k = 2; k < ACAL_CAN_POSE_FRAMES; k++) acal_can_rx_feed(&rx, &f[k], &done);
  CHECK(done && rx.stats.accepted == 1, "completes after a duplicate");
  /* reordered: frames 0, 2, 1, ... drop the message */
  acal_can_rx_feed(&rx, &f[0], &done);
  CHECK(acal_can_rx_feed(&rx, &f[2], &done) == ACAL_ERR_CAN_SEQUENCE && rx.stats.out_of_order == 1, "out of order");
  for (int k = 1; k < ACAL_CAN_POSE_FRAMES; k++) acal_can_rx_feed(&rx, &f[k], &done);
  CHECK(!done && rx.stats.accepted == 1, "a reordered message is not delivered");
  /* a frame of another message (counter) in the middle */
  acal_can_frame h[ACAL_CAN_POSE_FRAMES];
  acal_can_encode_pose(&IDS, ACAL_CAN_POSE, 2, &p, h);
  acal_can_rx_feed(&rx, &f[0], &done);
  CHECK(acal_can_rx_feed(&rx, &h[1], &done) == ACAL_ERR_CAN_SEQUENCE, "mixed counters");
  /* corrupted payload: CRC */
  acal_can_rx_feed(&rx, &f[0], &done);
  for (int k = 1; k < ACAL_CAN_POSE_FRAMES; k++) {
    g = f[k];
    if (k == 4) g.data[3] ^= 0x10;
    acal_status st = acal_can_rx_feed(&rx, &g, &done);
    if (k == ACAL_CAN_POSE_FRAMES - 1) CHECK(st == ACAL_ERR_CAN_CRC && rx.stats.bad_crc == 1 && !done, "bad CRC: %s", acal_strerror(st));
  }
  /* a NaN in a pose with a good CRC */
  p.t[1] = (float)NAN;
  acal_can_encode_pose(&IDS, ACAL_CAN_POSE, 3, &p, f);
  for (int k = 0; k < ACAL_CAN_POSE_FRAMES; k++) acal_can_rx_feed(&rx, &f[k], &done);
  acal_can_pose q;
  CHECK(done && acal_can_rx_pose(&rx, &q) == ACAL_ERR_NUMBER, "NaN pose is refused");
  /* single-frame messages */
  acal_can_command c = {9, 0, 0, 0, 0, 0};
  acal_can_encode_command(&IDS, &c, &g);
  CHECK(acal_can_decode_command(&IDS, &g, &c) == ACAL_ERR_ARGUMENT, "unknown command");
  g.len = 2;
  CHECK(acal_can_decode_command(&IDS, &g, &c) == ACAL_ERR_CAN_FRAME, "short command");
}

/* The status numbers travel in the status frame (byte 1): each name keeps its
 * number for good (include/acal/status.h).  A renumbered or reordered enum fails
 * here; a new status is appended there and pinned here. */
static void test_status_numbers(void) {
#define P(s, n) {s, n, #s}
  static const struct { acal_status s; int number; const char *name; } pinned[] = {
    P(ACAL_OK, 0), P(ACAL_ERR_ARGUMENT, 1), P(ACAL_ERR_ABI_MISMATCH, 2), P(ACAL_ERR_LIMIT, 3),
    P(ACAL_ERR_SYNTAX, 4), P(ACAL_ERR_HEADER, 5), P(ACAL_ERR_NUMBER, 6), P(ACAL_ERR_QUATERNION, 7),
    P(ACAL_ERR_DUPLICATE, 8), P(ACAL_ERR_UNKNOWN_LINE, 9), P(ACAL_ERR_NO_POSE, 10), P(ACAL_ERR_NO_IMAGE, 11),
    P(ACAL_ERR_EMPTY, 12), P(ACAL_ERR_FEW_TRANSLATIONS, 13), P(ACAL_ERR_TRANSLATIONS_COPLANAR, 14),
    P(ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED, 15), P(ACAL_ERR_MIRRORED, 16),
    P(ACAL_ERR_NO_COMPOUND_MOTION, 17), P(ACAL_ERR_ROTATION_AXES, 18), P(ACAL_ERR_POINT_SEEN_RARELY, 19),
    P(ACAL_ERR_POINT_BEHIND, 20), P(ACAL_ERR_SINGULAR, 21), P(ACAL_ERR_DIVERGED, 22),
    P(ACAL_ERR_NO_REDUNDANCY, 23), P(ACAL_ERR_ILL_CONDITIONED, 24), P(ACAL_ERR_STATE, 25),
    P(ACAL_ERR_STALE_STATION, 26), P(ACAL_ERR_FRAME, 27), P(ACAL_ERR_NO_CONTRAST, 28),
    P(ACAL_ERR_BLOB_LIMIT, 29), P(ACAL_ERR_CAN_FRAME, 30), P(ACAL_ERR_CAN_SEQUENCE, 31),
    P(ACAL_ERR_CAN_DUPLICATE, 32), P(ACAL_ERR_CAN_CRC, 33), P(ACAL_ERR_TIMEOUT, 34), P(ACAL_ERR_DEVICE, 35),
    P(ACAL_ERR_OUT_OF_VIEW, 36), P(ACAL_ERR_PLAN_GRID, 37), P(ACAL_ERR_PLAN_STEP, 38),
    P(ACAL_ERR_START_FEW_COMMON_POINTS, 39), P(ACAL_ERR_START_ROTATIONS_SMALL, 40), P(ACAL_ERR_START_AXES_PARALLEL, 41),
    P(ACAL_ERR_START_FOCAL_AMBIGUOUS, 42), P(ACAL_ERR_START_INCONSISTENT, 43), P(ACAL_ERR_NOT_BUILT, 44), P(ACAL_ERR_PLAN_SIZE, 45),
    P(ACAL_ERR_ROTATION_MATRIX, 46),
    P(ACAL_ERR_OBS_OUTSIDE, 47), P(ACAL_ERR_PLAN_WEIGHTS, 48),
    P(ACAL_ERR_TARGET_UNDECLARED, 49), P(ACAL_ERR_TARGET_DEGENERATE, 50),
    P(ACAL_ERR_TARGET_VIEWS, 51), P(ACAL_ERR_TARGET_NOT_PLANAR, 52),
  };
#undef P
  const int n = (int)(sizeof pinned / sizeof pinned[0]);
  CHECK(n == ACAL_STATUS_COUNT, "%d statuses pinned, ACAL_STATUS_COUNT is %d: pin the new one here", n, (int)ACAL_STATUS_COUNT);
  CHECK(ACAL_STATUS_COUNT <= 256, "%d statuses do not fit the status frame's byte", (int)ACAL_STATUS_COUNT);
  for (int k = 0; k < n; k++) {
    CHECK((int)pinned[k].s == pinned[k].number, "%s is %d, on the wire it is %d", pinned[k].name, (int)pinned[k].s, pinned[k].number);
    CHECK(strcmp(acal_strerror(pinned[k].s), "unknown status") != 0, "%s has no text", pinned[k].name);
    for (int j = 0; j < k; j++)
      CHECK(strcmp(acal_strerror(pinned[k].s), acal_strerror(pinned[j].s)) != 0, "%s and %s share a text", pinned[k].name, pinned[j].name);
    acal_can_status st = {ACAL_CAN_FAILED, (uint8_t)pinned[k].s, 0, 0, 0, 0, 0}, back;
    acal_can_frame f;
    acal_can_encode_status(&IDS, &st, &f);
    CHECK(f.data[1] == pinned[k].number && acal_can_decode_status(&IDS, &f, &back) == ACAL_OK && back.error == pinned[k].number,
          "%s: byte 1 of the status frame is %d", pinned[k].name, f.data[1]);
  }
  CHECK(strcmp(acal_strerror(ACAL_STATUS_COUNT), "unknown status") == 0, "ACAL_STATUS_COUNT is not a status");
}

/* Random frames into every decoder: valid statuses only. */
static void test_random_frames(void) {
  sim_rng rng;
  sim_rng_seed(&rng, 4);
  acal_can_rx rx[3];
  acal_can_rx_init(&rx[0], &IDS, ACAL_CAN_MOTION);
  acal_can_rx_init(&rx[1], &IDS, ACAL_CAN_POSE);
  acal_can_rx_init(&rx[2], &IDS, ACAL_CAN_RESULT);
  int delivered = 0;
  for (int it = 0; it < 200000; it++) {
    acal_can_frame f;
    f.id = 0x400 + (uint32_t)(0x60 * sim_uniform(&rng));
    f.len = (uint8_t)(sim_uniform(&rng) < 0.9 ? 8 : 9 * sim_uniform(&rng));
    for (int b = 0; b < 8; b++) f.data[b] = (uint8_t)(256 * sim_uniform(&rng));
    if (sim_uniform(&rng) < 0.5) f.data[0] = (uint8_t)(f.data[0] % 8);
    for (int k = 0; k < 3; k++) {
      int done = 0;
      acal_status s = acal_can_rx_feed(&rx[k], &f, &done);
      CHECK(s >= 0 && s < ACAL_STATUS_COUNT, "status");
      delivered += done;
    }
  }
  /* most are refused by the identifier, length or sequence checks before the
   * CRC: test_crc_rejects_random_payload is the CRC's own test */
  printf("    200000 random frames: %d messages delivered (expected about 0)\n", delivered);
  CHECK(delivered < 3, "%d random messages delivered", delivered);
}

/* Well-framed messages (identifier, length, index, counter, and a result's
 * model byte, which gives its length, all valid; results of both lenses) with a
 * random payload and CRC: only the CRC can refuse them, and it must refuse
 * all but about 1 in 65536.  Every 10th message is left intact: those must
 * be delivered, so the framing is shown to pass. */
static void test_crc_rejects_random_payload(void) {
  enum { MESSAGES = 3000 };
  static const acal_can_msg kind[3] = {ACAL_CAN_MOTION, ACAL_CAN_POSE, ACAL_CAN_RESULT};
  sim_rng rng;
  sim_rng_seed(&rng, 11);
  acal_can_ids_default(&IDS);
  for (int m = 0; m < 3; m++) {
    acal_can_rx rx;
    acal_can_rx_init(&rx, &IDS, kind[m]);
    int corrupted = 0, crc_refused = 0, corrupted_delivered = 0, intact = 0, intact_delivered = 0, other = 0;
    for (int it = 0; it < MESSAGES; it++) {
      acal_can_frame f[ACAL_CAN_MAX_FRAMES];
      uint8_t counter = (uint8_t)it;
      int frames = ACAL_CAN_POSE_FRAMES;
      if (kind[m] == ACAL_CAN_RESULT) { /* both lenses: 29 and 33 frames */
        acal_can_result r;
        memset(&r, 0, sizeof r);
        r.valid = 1; r.model = it % 3 ? ACAL_MODEL_RADIAL : ACAL_MODEL_CV_K3; r.stations = 40; r.rms_px = 0.25f;
        acal_can_encode_result(&IDS, counter, &r, f);
        frames = acal_can_result_frames(r.model);
      } else {
        acal_can_pose p = {(uint16_t)it, {600, -20, 450}, {1, 0, 0, 0}};
        acal_can_encode_pose(&IDS, kind[m], counter, &p, f);
      }
      int keep = it % 10 == 0;
      if (!keep)
        for (int k = 0; k < frames; k++)
          for (int b = 2; b < 8; b++) f[k].data[b] = (uint8_t)(256 * sim_uniform(&rng));
      if (!keep && kind[m] == ACAL_CAN_RESULT) f[0].data[3] = (uint8_t)(frames == ACAL_CAN_RESULT_FRAMES ? ACAL_MODEL_RADIAL : ACAL_MODEL_CV_K3);
      /* (a result's model byte says its length, so it is framing like index and counter) */
      int done = 0;
      acal_status st = ACAL_OK;
      for (int k = 0; k < frames; k++) {
        st = acal_can_rx_feed(&rx, &f[k], &done);
        if (k + 1 < frames && st != ACAL_OK) other++;
      }
      if (keep) { intact++; intact_delivered += done && st == ACAL_OK; continue; }
      corrupted++;
      if (st == ACAL_ERR_CAN_CRC && !done) crc_refused++;
      else if (st == ACAL_OK && done) corrupted_delivered++;
      else other++;
    }
    printf("    %s: %d well-framed messages with random payload and CRC: %d refused by the CRC, %d delivered; %d of %d intact "
           "delivered\n", m == 0 ? "motion" : m == 1 ? "pose" : "result", corrupted, crc_refused, corrupted_delivered, intact_delivered,
           intact);
    CHECK(other == 0 && rx.stats.out_of_order == 0 && rx.stats.duplicate == 0 && rx.stats.bad_length == 0,
          "kind %d: %d refusals before the CRC (out of order %u, duplicate %u)", m, other, (unsigned)rx.stats.out_of_order,
          (unsigned)rx.stats.duplicate);
    CHECK(intact_delivered == intact, "kind %d: %d of %d intact messages delivered", m, intact_delivered, intact);
    CHECK(crc_refused + corrupted_delivered == corrupted && (int)rx.stats.bad_crc == crc_refused, "kind %d: %d CRC refusals, %u counted, of %d",
          m, crc_refused, (unsigned)rx.stats.bad_crc, corrupted);
    /* chance acceptances: about corrupted / 65536 = 0.04 */
    CHECK(corrupted_delivered <= 2, "kind %d: %d random messages passed the CRC", m, corrupted_delivered);
  }
}

/* The mount bit of the start command (byte 1 bit 3) and of the result (frame
 * 0 byte 5 bit 0): both mounts round-trip, frames written before the bit
 * existed (0 there) decode exactly as before, as eye-in-hand, and the bits
 * still reserved are refused. */
static void test_mount(void) {
  acal_can_ids_default(&IDS);
  acal_can_frame f[ACAL_CAN_MAX_FRAMES];
  for (int m = 0; m < 2; m++) {
    acal_can_command c = {ACAL_CAN_CMD_START, 2, 1, (uint8_t)m, 0, 0}, c2;
    acal_can_encode_command(&IDS, &c, f);
    CHECK(f[0].data[1] == (uint8_t)(1 | 2 << 1 | m << 3), "command byte 1 %02x for mount %d", f[0].data[1], m);
    memset(&c2, 0xff, sizeof c2);
    CHECK(acal_can_decode_command(&IDS, f, &c2) == ACAL_OK && c2.mount == m && c2.model == 2 && c2.plan == 1, "command mount %d", m);
  }
  /* the start frame the protocol document gives, 401#0101000000000000: eye-in-hand */
  acal_can_frame old = {0x401, 8, {1, 1, 0, 0, 0, 0, 0, 0}};
  acal_can_command c;
  CHECK(acal_can_decode_command(&IDS, &old, &c) == ACAL_OK && c.command == 1 && c.plan == 1 && c.model == 0 && c.mount == 0,
        "an older start frame is eye-in-hand");
  CHECK(c.lens == ACAL_LENS_PAPER, "an older start frame is the paper's lens");
  old.data[1] = 0x20;
  CHECK(acal_can_decode_command(&IDS, &old, &c) == ACAL_ERR_ARGUMENT, "command byte 1 bit 5 is still reserved");
  acal_can_result r, r2;
  acal_can_rx rx;
  int done = 0;
  for (int m = 0; m < 2; m++) {
    memset(&r, 0, sizeof r);
    r.valid = 1; r.model = 2; r.stations = 40; r.mount = (uint8_t)m;
    for (int k = 0; k < ACAL_CAN_RESULT_VALUES; k++) r.value[k] = (float)k - 6;
    acal_can_encode_result(&IDS, 3, &r, f);
    CHECK(f[0].data[5] == m, "result frame 0 byte 5 is %d for mount %d", f[0].data[5], m);
    acal_can_rx_init(&rx, &IDS, ACAL_CAN_RESULT);
    for (int k = 0; k < ACAL_CAN_RESULT_FRAMES; k++) acal_can_rx_feed(&rx, &f[k], &done);
    memset(&r2, 0xff, sizeof r2);
    CHECK(done && acal_can_rx_result(&rx, &r2) == ACAL_OK && r2.mount == m && !memcmp(r.value, r2.value, sizeof r.value),
          "result mount %d", m);
  }
  /* byte 5 beyond bit 0 is reserved: a result with it set (and a good CRC) is refused */
  memset(&r, 0, sizeof r);
  r.valid = 1;
  acal_can_encode_result(&IDS, 4, &r, f);
  f[0].data[5] = 2;
  uint16_t crc = 0xffff;
  for (int k = 0; k < ACAL_CAN_RESULT_FRAMES; k++) crc = acal_can_crc16(f[k].data, k + 1 < ACAL_CAN_RESULT_FRAMES ? 8 : 6, crc);
  f[ACAL_CAN_RESULT_FRAMES - 1].data[6] = (uint8_t)crc;
  f[ACAL_CAN_RESULT_FRAMES - 1].data[7] = (uint8_t)(crc >> 8);
  acal_can_rx_init(&rx, &IDS, ACAL_CAN_RESULT);
  for (int k = 0; k < ACAL_CAN_RESULT_FRAMES; k++) acal_can_rx_feed(&rx, &f[k], &done);
  CHECK(done && acal_can_rx_result(&rx, &r2) == ACAL_ERR_NUMBER, "result byte 5 bit 1 is reserved");
}

/* OpenCV's lens: the start command's lens bit (byte 1 bit 4), and a result
 * of an OpenCV model carries k2 k3 and their sigmas in frames 29-32 (33
 * frames, the CRC in the last), while a paper-lens result stays the 29
 * frames it was, byte for byte, and decodes k2 k3 as 0. */
static void test_opencv_lens(void) {
  acal_can_ids_default(&IDS);
  acal_can_frame f[ACAL_CAN_MAX_FRAMES], g[ACAL_CAN_MAX_FRAMES];
  acal_can_command c = {ACAL_CAN_CMD_START, 0, 1, 0, ACAL_LENS_OPENCV, 0}, c2;
  acal_can_encode_command(&IDS, &c, f);
  CHECK(f[0].data[1] == 0x11, "command byte 1 %02x for the OpenCV lens", f[0].data[1]);
  memset(&c2, 0xff, sizeof c2);
  CHECK(acal_can_decode_command(&IDS, f, &c2) == ACAL_OK && c2.lens == ACAL_LENS_OPENCV && c2.model == 0 && c2.plan == 1 && c2.mount == 0 &&
        c2.plan_k3 == 0, "command lens round trip");
  /* the k3 plan (byte 1 bit 5): with OpenCV's lens, auto and the plan only */
  c.plan_k3 = 1;
  acal_can_encode_command(&IDS, &c, f);
  memset(&c2, 0, sizeof c2);
  CHECK(f[0].data[1] == 0x31 && acal_can_decode_command(&IDS, f, &c2) == ACAL_OK && c2.plan_k3 == 1 && c2.lens == ACAL_LENS_OPENCV,
        "k3 plan round trip: byte 1 %02x", f[0].data[1]);
  f[0].data[1] = 0x39; /* eye-to-hand too */
  CHECK(acal_can_decode_command(&IDS, f, &c2) == ACAL_OK && c2.plan_k3 == 1 && c2.mount == 1, "k3 plan eye-to-hand");
  static const uint8_t refused[] = {0x21, 0x31 & ~1, 0x33, 0x35, 0x37, 0x71, 0xb1};
  for (unsigned k = 0; k < sizeof refused; k++) {
    f[0].data[1] = refused[k];
    CHECK(acal_can_decode_command(&IDS, f, &c2) == ACAL_ERR_ARGUMENT, "byte 1 %02x (k3 plan without OpenCV's lens, auto or the plan; a reserved bit) refused",
          refused[k]);
  }
  c.plan_k3 = 0;
  CHECK(acal_can_result_frames(ACAL_MODEL_FULL) == 29 && acal_can_result_frames(ACAL_MODEL_NONE) == 29 &&
        acal_can_result_frames(ACAL_MODEL_CV_K1) == 33 && acal_can_result_frames(ACAL_MODEL_CV_K3) == 33 && acal_can_result_frames(200) == 29,
        "result frames by model");
  for (int m = 0; m <= ACAL_MODEL_LAST; m++) {
    acal_can_result r, r2;
    memset(&r, 0, sizeof r);
    r.valid = 1; r.model = (uint8_t)m; r.stations = 270;
    for (int k = 0; k < ACAL_CAN_RESULT_SLOTS; k++) { r.value[k] = (float)k * 0.75f - 3; r.sigma[k] = (float)(k + 1) / 7; }
    const int n = acal_can_result_frames(r.model), cv = m >= ACAL_MODEL_CV_K1;
    acal_can_encode_result(&IDS, 5, &r, f);
    CHECK(n == (cv ? 33 : 29) && f[n - 1].data[0] == n - 1, "model %d: %d frames", m, n);
    if (cv) {
      float k2, k3, s3;
      memcpy(&k2, f[29].data + 2, 4); memcpy(&k3, f[30].data + 2, 4); memcpy(&s3, f[32].data + 2, 4);
      CHECK(k2 == r.value[13] && k3 == r.value[14] && s3 == r.sigma[14], "model %d: k2 k3 in frames 29, 30, sigma k3 in 32", m);
    }
    acal_can_rx rx;
    acal_can_rx_init(&rx, &IDS, ACAL_CAN_RESULT);
    int done = 0, early = 0;
    for (int k = 0; k < n; k++) {
      CHECK(acal_can_rx_feed(&rx, &f[k], &done) == ACAL_OK, "model %d frame %d", m, k);
      early |= done && k + 1 < n;
    }
    memset(&r2, 0xff, sizeof r2);
    CHECK(done && !early && acal_can_rx_result(&rx, &r2) == ACAL_OK && r2.model == m, "model %d result decodes", m);
    int same = 1;
    for (int k = 0; k < ACAL_CAN_RESULT_SLOTS; k++) {
      float want = cv || k < ACAL_CAN_RESULT_VALUES ? r.value[k] : 0, wants = cv || k < ACAL_CAN_RESULT_VALUES ? r.sigma[k] : 0;
      same &= r2.value[k] == want && r2.sigma[k] == wants;
    }
    CHECK(same, "model %d: every slot round-trips (k2 k3 0 for the paper's lens)", m);
    if (!cv) { /* the paper lens's frames do not depend on slots 13, 14 */
      r.value[13] = r.value[14] = r.sigma[13] = r.sigma[14] = 0;
      acal_can_encode_result(&IDS, 5, &r, g);
      CHECK(!memcmp(f, g, sizeof f[0] * 29), "model %d: the 29 frames as before", m);
    }
  }
  /* a paper-lens model byte on an OpenCV-length message: frame 29 is beyond it */
  acal_can_result r;
  memset(&r, 0, sizeof r);
  r.valid = 1; r.model = ACAL_MODEL_CV_P;
  acal_can_encode_result(&IDS, 6, &r, f);
  f[0].data[3] = ACAL_MODEL_FULL;
  acal_can_rx rx;
  acal_can_rx_init(&rx, &IDS, ACAL_CAN_RESULT);
  int done = 0;
  acal_status st = ACAL_OK;
  for (int k = 0; k < 30 && !st; k++) st = acal_can_rx_feed(&rx, &f[k], &done);
  CHECK(st == ACAL_ERR_CAN_CRC || st == ACAL_ERR_CAN_SEQUENCE, "a 33-frame message whose model says 29 is refused (%d)", (int)st);
}

/* The start command's bits -> the procedure: each bit alone, every model code
 * of each lens, and what the decoder refuses refused here too. */
static void test_command_config(void) {
  acal_active_config def, cfg;
  acal_active_config_default(&def);
  acal_can_ids_default(&IDS);
  acal_can_command c = {ACAL_CAN_CMD_START, 0, 0, 0, 0, 0};
  cfg = def;
  CHECK(!acal_can_command_config(&c, &cfg), "bare start");
  CHECK(cfg.identify == 1 && cfg.options.model == ACAL_MODEL_FULL && cfg.plan == 0 && cfg.mount == ACAL_MOUNT_EYE_IN_HAND, "bare start");
  CHECK(cfg.planner == def.planner && cfg.margin_px == def.margin_px, "the rest stays");
  c.plan = 1; cfg = def;
  CHECK(!acal_can_command_config(&c, &cfg) && cfg.plan == 1, "plan");
  c.mount = 1; cfg = def;
  CHECK(!acal_can_command_config(&c, &cfg) && cfg.mount == ACAL_MOUNT_EYE_TO_HAND, "mount");
  c.mount = 0;
  static const acal_model want[2][4] = {{ACAL_MODEL_FULL, ACAL_MODEL_NONE, ACAL_MODEL_RADIAL, ACAL_MODEL_FULL},
                                        {ACAL_MODEL_CV_K3, ACAL_MODEL_NONE, ACAL_MODEL_CV_K2, ACAL_MODEL_CV_K3}};
  for (int lens = 0; lens < 2; lens++)
    for (int code = 0; code < 4; code++) {
      c.lens = (uint8_t)lens; c.model = (uint8_t)code; cfg = def;
      CHECK(!acal_can_command_config(&c, &cfg), "lens %d code %d", lens, code);
      CHECK(cfg.options.model == want[lens][code] && cfg.identify == (code == 0), "lens %d code %d: model %d", lens, code, cfg.options.model);
      /* and what the frame carries is what the config is made from */
      acal_can_frame f;
      acal_can_command back;
      acal_can_encode_command(&IDS, &c, &f);
      CHECK(!acal_can_decode_command(&IDS, &f, &back) && back.model == code && back.lens == lens, "lens %d code %d", lens, code);
    }
  c.lens = 1; c.model = 0; c.plan_k3 = 1; cfg = def;
  CHECK(!acal_can_command_config(&c, &cfg), "k3 plan");
  CHECK(cfg.identify && cfg.options.model == ACAL_MODEL_CV_K3 && cfg.planner == ACAL_PLANNER_OPTIMAL &&
        cfg.options.station_robust_sigma == ACAL_SIGMA_ROBOT_NOISE && cfg.info.weight[ACAL_P_K3] == 1 && cfg.info.weight[ACAL_P_K1] == 0,
        "k3 plan");
  /* refused: the k3 plan without OpenCV's lens, auto or the plan; not a start; fields out of range */
  static const acal_can_command bad[] = {
    {ACAL_CAN_CMD_START, 0, 1, 0, 0, 1}, {ACAL_CAN_CMD_START, 2, 1, 0, 1, 1}, {ACAL_CAN_CMD_START, 0, 0, 0, 1, 1},
    {ACAL_CAN_CMD_ABORT, 0, 1, 0, 0, 0}, {ACAL_CAN_CMD_STATUS, 0, 1, 0, 0, 0}, {ACAL_CAN_CMD_START, 4, 1, 0, 0, 0},
    {ACAL_CAN_CMD_START, 0, 2, 0, 0, 0}, {ACAL_CAN_CMD_START, 0, 1, 2, 0, 0}, {ACAL_CAN_CMD_START, 0, 1, 0, 2, 0},
    {ACAL_CAN_CMD_START, 0, 1, 0, 1, 2},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    cfg = def;
    CHECK(acal_can_command_config(&bad[k], &cfg) == ACAL_ERR_ARGUMENT && !memcmp(&cfg, &def, sizeof cfg), "bad command %d refused", (int)k);
  }
  CHECK(acal_can_command_config(NULL, &cfg) == ACAL_ERR_ARGUMENT && acal_can_command_config(&c, NULL) == ACAL_ERR_ARGUMENT, "NULL");
  /* the named bits are the documented ones */
  CHECK(ACAL_CAN_START_PLAN == 1 && ACAL_CAN_START_MODEL_MASK == 6 && ACAL_CAN_START_MOUNT == 8 && ACAL_CAN_START_LENS == 16 &&
        ACAL_CAN_START_PLAN_K3 == 32 && ACAL_CAN_START_RESERVED == 0xc0, "bits");
}

int main(int argc, char **argv) {
  static const test_case t[] = {
    {"command_config", test_command_config},
    {"mount", test_mount},
    {"opencv_lens", test_opencv_lens},
    {"round_trips", test_round_trips},
    {"rejections", test_rejections},
    {"random_frames", test_random_frames},
    {"status_numbers", test_status_numbers},
    {"crc_rejects_random_payload", test_crc_rejects_random_payload},
  };
  return run_tests(ACAL_REAL_IS_FLOAT ? "can-float" : "can-double", t, (int)(sizeof t / sizeof t[0]), argc, argv);
}
