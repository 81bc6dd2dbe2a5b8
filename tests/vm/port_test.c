/* SPDX-License-Identifier: Apache-2.0 */
/* The port layer against real kernel drivers (run inside the test guest):
 *   port_test can IFACE            SocketCAN on vcan
 *   port_test v4l2 DEVICE          V4L2 capture from vivid (GREY, YUYV)
 *   port_test v4l2-large DEVICE    vivid set to a mode beyond ACAL_MAX_FRAME_* (left so)
 *   port_test v4l2-normal DEVICE   vivid back to its webcam input
 *   port_test v4l2-output DEVICE   the write() output path (v4l2loopback)
 *   port_test v4l2-unplug DEVICE UNBIND-FILE NAME   the device vanishing mid-stream
 *   port_test gpio CHIP SYSFS-DIR  libgpiod against gpio-sim
 * Each check prints a PASS or FAIL line. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/ioctl.h>
#include <linux/v4l2-dv-timings.h>
#include <linux/videodev2.h>
#include "acal/acal.h"
#include "acal_linux.h"

static int failures;
#define T(name, cond, ...) do { if (cond) printf("PASS vm/%s\n", name); else { failures++; printf("FAIL vm/%s: ", name); printf(__VA_ARGS__); printf("\n"); } fflush(stdout); } while (0)

static long long now_ms(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return (long long)t.tv_sec * 1000 + t.tv_nsec / 1000000; }

static int can_tests(const char *ifname) {
  acal_can_ids ids;
  acal_can_ids_default(&ids);
  acal_socketcan a, b;
  char err[256] = "";
  int r = acal_socketcan_open(&a, "nosuchcan0", &ids, err, sizeof err);
  T("can/missing-interface", r < 0 && strstr(err, "nosuchcan0"), "r=%d err='%s'", r, err);
  r = acal_socketcan_open(&a, ifname, &ids, err, sizeof err);
  T("can/open", r == 0, "%s", err);
  if (r) return 1;
  r = acal_socketcan_open(&b, ifname, &ids, err, sizeof err);
  T("can/open-second", r == 0, "%s", err);
  acal_can_frame f, g;
  acal_can_command c = {ACAL_CAN_CMD_START, 2, 1, 0, 0, 0};
  acal_can_encode_command(&ids, &c, &f);
  r = acal_socketcan_send(&a, &f);
  int got = acal_socketcan_recv(&b, &g, 1000);
  T("can/send-receive", r == 0 && got == 1 && g.id == f.id && g.len == 8 && !memcmp(g.data, f.data, 8), "send %d recv %d id %x", r, got, (unsigned)g.id);
  /* the filter keeps other identifiers out; the receive times out */
  f.id = 0x123;
  acal_socketcan_send(&a, &f);
  long long t0 = now_ms();
  got = acal_socketcan_recv(&b, &g, 200);
  long long dt = now_ms() - t0;
  T("can/filter-and-timeout", got == 0 && dt >= 150 && dt < 2000, "recv %d after %lld ms", got, dt);
  /* a segmented pose report through the bus */
  acal_can_pose p = {5, {600.5f, -2.25f, 449.75f}, {0, 1, 0, 0}}, q;
  acal_can_frame fr[ACAL_CAN_POSE_FRAMES];
  acal_can_encode_pose(&ids, ACAL_CAN_POSE, 1, &p, fr);
  for (int k = 0; k < ACAL_CAN_POSE_FRAMES; k++) acal_socketcan_send(&a, &fr[k]);
  acal_can_rx rx;
  acal_can_rx_init(&rx, &ids, ACAL_CAN_POSE);
  int done = 0;
  for (int k = 0; k < ACAL_CAN_POSE_FRAMES && !done; k++)
    if (acal_socketcan_recv(&b, &g, 1000) == 1) acal_can_rx_feed(&rx, &g, &done);
  T("can/segmented-pose", done && acal_can_rx_pose(&rx, &q) == ACAL_OK && q.station == 5 && q.t[2] == 449.75f, "done %d", done);
  /* the interface goes down: sending fails with a clear error, not a hang */
  char cmd[128];
  snprintf(cmd, sizeof cmd, "/bin/vmtool down %s", ifname);
  int sr = system(cmd);
  acal_can_encode_command(&ids, &c, &f);
  r = acal_socketcan_send(&a, &f);
  T("can/interface-down", sr == 0 && r == -ENETDOWN, "system %d send %d (%s)", sr, r, strerror(-r));
  snprintf(cmd, sizeof cmd, "/bin/vmtool up %s", ifname);
  sr = system(cmd);
  r = acal_socketcan_send(&a, &f);
  got = acal_socketcan_recv(&b, &g, 1000);
  int downs = 0; /* the socket reports the down event once */
  while (got == -ENETDOWN && downs++ < 3) got = acal_socketcan_recv(&b, &g, 1000);
  T("can/interface-up-again", sr == 0 && r == 0 && got == 1 && downs <= 1, "send %d recv %d after %d down reports", r, got, downs);
  acal_socketcan_close(&a);
  acal_socketcan_close(&b);
  return 0;
}

static uint8_t gray[1920 * 1080];

static void capture_run(const char *dev, uint32_t fourcc, int w, int h, int n, const char *name) {
  acal_v4l2 s;
  char err[256] = "", tn[64];
  int r = acal_v4l2_open(&s, dev, w, h, fourcc, 25, err, sizeof err);
  snprintf(tn, sizeof tn, "v4l2/%s-open", name);
  /* the driver may adjust the size (vivid keeps its aspect ratio): use what it says */
  T(tn, r == 0 && s.pixelformat == fourcc && s.width > 0 && s.width <= w && s.height > 0 && s.height <= h, "r %d %s fmt %.4s %dx%d", r, err,
    (char *)&s.pixelformat, s.width, s.height);
  if (r) return;
  w = s.width; h = s.height;
  int ok = 0, bad = 0, mono = 1;
  uint64_t last = 0;
  double var = 0;
  long long t0 = now_ms();
  for (int k = 0; k < n; k++) {
    r = acal_v4l2_grab(&s, gray, sizeof gray, 3000, err, sizeof err);
    if (r) { bad++; if (r != -EAGAIN) break; continue; }
    ok++;
    if (s.last_timestamp_us < last) mono = 0;
    last = s.last_timestamp_us;
    if (k == n - 1) { /* the test pattern is not flat */
      double m = 0;
      for (int i = 0; i < w * h; i++) m += gray[i];
      m /= w * h;
      for (int i = 0; i < w * h; i++) var += (gray[i] - m) * (gray[i] - m);
      var /= w * h;
    }
  }
  double secs = (now_ms() - t0) / 1000.0;
  snprintf(tn, sizeof tn, "v4l2/%s-%d-frames", name, n);
  T(tn, ok == n && mono && var > 10, "%d of %d frames (%d failed: %s), timestamps monotonic %d, grey variance %.1f", ok, n, bad, err, mono, var);
  printf("    %s: %d frames of %dx%d in %.1f s, sequence gaps %u\n", name, ok, w, h, secs, (unsigned)s.sequence_gaps);
  /* frames queue up while nobody reads (a robot moving); after a flush the
   * next frame is one exposed since (V4L2 timestamps are CLOCK_MONOTONIC) */
  usleep(500000);
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  uint64_t t_flush = (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
  int dropped = acal_v4l2_flush(&s);
  r = acal_v4l2_grab(&s, gray, sizeof gray, 3000, err, sizeof err);
  long long age_ms = ((long long)t_flush - (long long)s.last_timestamp_us) / 1000;
  snprintf(tn, sizeof tn, "v4l2/%s-flush", name);
  T(tn, dropped >= 2 && r == 0 && age_ms < 100, "dropped %d, grab %d, the frame after the flush is %lld ms older than it (one frame: 40 ms; unflushed: 500)",
    dropped, r, age_ms);
  acal_v4l2_close(&s);
  acal_v4l2_close(&s); /* twice is harmless */
}

static int v4l2_tests(const char *dev) {
  acal_v4l2 s;
  char err[256] = "";
  int r = acal_v4l2_open(&s, "/dev/video99", 640, 480, 0, 0, err, sizeof err);
  T("v4l2/missing-device", r == -ENOENT && strstr(err, "/dev/video99"), "r %d '%s'", r, err);
  r = acal_v4l2_open(&s, dev, 640, 480, v4l2_fourcc('Z', 'Z', 'Z', 'Z'), 0, err, sizeof err);
  T("v4l2/unsupported-format", r == -ENOTSUP && strstr(err, "no format"), "r %d '%s'", r, err);
  capture_run(dev, V4L2_PIX_FMT_GREY, 640, 480, 200, "grey");
  capture_run(dev, V4L2_PIX_FMT_YUYV, 320, 240, 100, "yuyv");
  r = acal_v4l2_open(&s, dev, 0, 0, 0, 0, err, sizeof err);
  T("v4l2/default-format-prefers-grey", r == 0 && s.pixelformat == V4L2_PIX_FMT_GREY, "r %d %s", r, err);
  if (!r) acal_v4l2_close(&s);
  uint8_t yuyv[8] = {10, 128, 20, 128, 30, 128, 40, 128}, out[4];
  T("v4l2/yuyv-to-grey", acal_to_gray(V4L2_PIX_FMT_YUYV, yuyv, 4, 1, 8, out) == 0 && out[0] == 10 && out[3] == 40, "conversion");
  return 0;
}

/* vivid as a camera that offers only a mode larger than ACAL_MAX_FRAME_*
 * (large), or as the webcam it starts as: its HDMI input at 3840x2160 with
 * capture cropping, composing and scaling off, so that whatever size is asked
 * the driver answers 3840x2160.  The mode is the device's, so it stays for the
 * next program that opens it.  0, or -1 and a reason. */
static int vivid_mode(const char *dev, int large, char *err, size_t errlen) {
  int fd = open(dev, O_RDWR);
  if (fd < 0) { snprintf(err, errlen, "open %s: %s", dev, strerror(errno)); return -1; }
  int ncap = 0;
  struct v4l2_queryctrl q;
  memset(&q, 0, sizeof q);
  for (q.id = V4L2_CTRL_FLAG_NEXT_CTRL; ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0; q.id |= V4L2_CTRL_FLAG_NEXT_CTRL) {
    const char *n = (const char *)q.name;
    if (strcmp(n, "Enable Capture Cropping") && strcmp(n, "Enable Capture Composing") && strcmp(n, "Enable Capture Scaler")) continue;
    struct v4l2_control c = {q.id, !large};
    if (ioctl(fd, VIDIOC_S_CTRL, &c) == 0) ncap++;
  }
  unsigned input = 0;
  if (large) {
    struct v4l2_input in;
    memset(&in, 0, sizeof in);
    for (in.index = 0; ioctl(fd, VIDIOC_ENUMINPUT, &in) == 0 && !(in.capabilities & V4L2_IN_CAP_DV_TIMINGS); in.index++) {}
    input = in.index;
  }
  int r = ioctl(fd, VIDIOC_S_INPUT, &input);
  struct v4l2_dv_timings t = V4L2_DV_BT_CEA_3840X2160P30;
  int rt = large && r == 0 ? ioctl(fd, VIDIOC_S_DV_TIMINGS, &t) : 0;
  int e = errno;
  close(fd);
  if (ncap != 3 || r || rt) {
    snprintf(err, errlen, "%s: %d of vivid's 3 crop/compose/scale controls set, input %u: %s, timings %s", dev, ncap, input,
             r ? strerror(e) : "set", rt ? strerror(e) : "set");
    return -1;
  }
  return 0;
}

static uint8_t big[3840 * 2160 + 4096];

static int v4l2_large_test(const char *dev) {
  char err[256] = "";
  int r = vivid_mode(dev, 1, err, sizeof err);
  T("v4l2/large-mode-set", r == 0, "%s", err);
  if (r) return 1;
  acal_v4l2 s;
  r = acal_v4l2_open(&s, dev, 640, 480, V4L2_PIX_FMT_GREY, 25, err, sizeof err);
  T("v4l2/camera-offers-only-a-larger-mode", r == 0 && s.width == 3840 && s.height == 2160, "r %d %s: asked 640x480, got %dx%d", r, err,
    s.width, s.height);
  if (r) return 1;
  /* a caller's buffer of the default frame limits: the grab refuses the frame
   * before waiting for it and writes nothing */
  const size_t cap = (size_t)ACAL_MAX_FRAME_WIDTH * ACAL_MAX_FRAME_HEIGHT;
  if (cap + 4096 > sizeof big || cap >= (size_t)s.width * (size_t)s.height) {
    T("v4l2/grab-refuses-frame-beyond-capacity", 0, "ACAL_MAX_FRAME_* %dx%d: the test needs limits below 3840x2160", ACAL_MAX_FRAME_WIDTH,
      ACAL_MAX_FRAME_HEIGHT);
  } else {
    memset(big, 0xa5, sizeof big);
    long long t0 = now_ms();
    r = acal_v4l2_grab(&s, big, cap, 5000, err, sizeof err);
    long long dt = now_ms() - t0;
    int intact = 1;
    for (size_t i = 0; i < sizeof big; i++) intact &= big[i] == 0xa5;
    char want[32];
    snprintf(want, sizeof want, "%zu-byte", cap);
    T("v4l2/grab-refuses-frame-beyond-capacity", r == -EOVERFLOW && strstr(err, "3840x2160") && strstr(err, want) && intact && dt < 1000,
      "grab %d '%s', buffer untouched %d, after %lld ms", r, err, intact, dt);
    printf("    %s\n", err);
  }
  /* the same frame into a buffer that holds it */
  int k = 0;
  do r = acal_v4l2_grab(&s, big, (size_t)s.width * (size_t)s.height, 20000, err, sizeof err); while (r == -EAGAIN && ++k < 5);
  size_t dark = 0;
  for (size_t i = 0; i < (size_t)s.width * (size_t)s.height; i++) dark += big[i] < 0x80;
  T("v4l2/grab-large-frame-into-its-size", r == 0 && big[(size_t)s.width * (size_t)s.height] == 0xa5 && dark > 0,
    "grab %d '%s', byte past the frame %#x, %zu dark pixels", r, err, big[(size_t)s.width * (size_t)s.height], dark);
  acal_v4l2_close(&s);
  return 0;
}

static int v4l2_normal_test(const char *dev) {
  char err[256] = "";
  int r = vivid_mode(dev, 0, err, sizeof err);
  acal_v4l2 s;
  if (!r) r = acal_v4l2_open(&s, dev, 640, 480, V4L2_PIX_FMT_GREY, 25, err, sizeof err);
  T("v4l2/normal-mode-restored", r == 0 && s.width == 640 && s.height == 480, "r %d %s, %dx%d", r, err, s.width, s.height);
  if (!r) acal_v4l2_close(&s);
  return 0;
}

/* The output side: a frame is written only from a buffer that holds it. */
static int v4l2_output_test(const char *dev) {
  char err[256] = "";
  acal_v4l2 o;
  int r = acal_v4l2_output_open(&o, dev, 640, 480, err, sizeof err);
  T("v4l2/output-open", r == 0, "%s", err);
  if (r) return 1;
  memset(gray, 128, 640 * 480);
  uint32_t before = o.frames;
  r = acal_v4l2_put(&o, gray, 640 * 480 - 1, err, sizeof err);
  T("v4l2/put-refuses-frame-beyond-buffer", r == -EOVERFLOW && strstr(err, "640x480") && o.frames == before, "put %d '%s'", r, err);
  r = acal_v4l2_put(&o, gray, 640 * 480, err, sizeof err);
  T("v4l2/put-whole-frame", r == 0 && o.frames == before + 1, "put %d '%s'", r, err);
  acal_v4l2_close(&o);
  return 0;
}

static int unplug_test(const char *dev, const char *unbind, const char *name) {
  acal_v4l2 s;
  char err[256] = "";
  int r = acal_v4l2_open(&s, dev, 320, 240, V4L2_PIX_FMT_YUYV, 25, err, sizeof err);
  if (r) { T("v4l2/unplug", 0, "open: %s", err); return 1; }
  for (int k = 0; k < 5; k++) acal_v4l2_grab(&s, gray, sizeof gray, 3000, err, sizeof err);
  int fd = open(unbind, O_WRONLY);
  ssize_t w = fd >= 0 ? write(fd, name, strlen(name)) : -1;
  if (fd >= 0) close(fd);
  long long t0 = now_ms();
  int k = 0;
  for (r = 0; k < 50 && (r == 0 || r == -EAGAIN); k++) r = acal_v4l2_grab(&s, gray, sizeof gray, 2000, err, sizeof err);
  long long dt = now_ms() - t0;
  T("v4l2/unplug-mid-stream-ends-with-error", w > 0 && r == -ENODEV && dt < 5000, "unbind %zd, grab %d (%s) after %d frames, %lld ms", w, r, err, k, dt);
  acal_v4l2_close(&s);
  T("v4l2/unplug-clean-close", s.fd == -1, "closed");
  return 0;
}

static int read_file_int(const char *path) {
  char b[32] = "";
  int fd = open(path, O_RDONLY);
  if (fd < 0) return -1;
  ssize_t n = read(fd, b, sizeof b - 1);
  close(fd);
  return n > 0 ? atoi(b) : -1;
}

static int write_file(const char *path, const char *s) {
  int fd = open(path, O_WRONLY);
  if (fd < 0) return -1;
  ssize_t n = write(fd, s, strlen(s));
  close(fd);
  return n == (ssize_t)strlen(s) ? 0 : -1;
}

static int gpio_tests(const char *chip, const char *sysdir) {
  acal_gpio_line out, in, again;
  char err[256] = "", path[512];
  int r = acal_gpio_open_output(&out, "nosuchchip", 0, 0, err, sizeof err);
  T("gpio/missing-chip", r < 0 && strstr(err, "nosuchchip"), "r %d '%s'", r, err);
  r = acal_gpio_open_output(&out, chip, 0, 0, err, sizeof err);
  T("gpio/output-open", r == 0, "%s", err);
  if (r) return 1;
  snprintf(path, sizeof path, "%s/sim_gpio0/value", sysdir);
  acal_gpio_set(&out, 1);
  int v1 = read_file_int(path);
  acal_gpio_set(&out, 0);
  int v0 = read_file_int(path);
  T("gpio/output-drives-line", v1 == 1 && v0 == 0, "read back %d then %d from %s", v1, v0, path);
  T("gpio/pulse", acal_gpio_pulse(&out, 1000) == 0 && read_file_int(path) == 0, "pulse ends low");
  r = acal_gpio_open_output(&again, chip, 0, 0, err, sizeof err);
  T("gpio/line-in-use", r == -EBUSY && strstr(err, "activecal"), "r %d '%s'", r, err);
  r = acal_gpio_open_output(&again, chip, 99, 0, err, sizeof err);
  T("gpio/no-such-line", r < 0 && strstr(err, "line 99"), "r %d '%s'", r, err);
  r = acal_gpio_open_input(&in, chip, 1, err, sizeof err);
  T("gpio/input-open", r == 0, "%s", err);
  if (!r) {
    snprintf(path, sizeof path, "%s/sim_gpio1/pull", sysdir);
    int rising = 0, e0 = acal_gpio_wait_edge(&in, 100, &rising);
    T("gpio/input-timeout", e0 == 0, "wait %d", e0);
    write_file(path, "pull-up");
    int e1 = acal_gpio_wait_edge(&in, 2000, &rising);
    T("gpio/input-rising-edge", e1 == 1 && rising && acal_gpio_get(&in) == 1, "wait %d rising %d value %d", e1, rising, acal_gpio_get(&in));
    write_file(path, "pull-down");
    int e2 = acal_gpio_wait_edge(&in, 2000, &rising);
    T("gpio/input-falling-edge", e2 == 1 && !rising && acal_gpio_get(&in) == 0, "wait %d rising %d", e2, rising);
    T("gpio/set-on-input-refused", acal_gpio_set(&in, 1) == -EBADF, "set on an input");
    acal_gpio_close(&in);
  }
  acal_gpio_close(&out);
  acal_gpio_close(&out);
  return 0;
}

int main(int argc, char **argv) {
  if (argc >= 3 && !strcmp(argv[1], "can")) can_tests(argv[2]);
  else if (argc >= 3 && !strcmp(argv[1], "v4l2")) v4l2_tests(argv[2]);
  else if (argc >= 3 && !strcmp(argv[1], "v4l2-large")) v4l2_large_test(argv[2]);
  else if (argc >= 3 && !strcmp(argv[1], "v4l2-normal")) v4l2_normal_test(argv[2]);
  else if (argc >= 3 && !strcmp(argv[1], "v4l2-output")) v4l2_output_test(argv[2]);
  else if (argc >= 5 && !strcmp(argv[1], "v4l2-unplug")) unplug_test(argv[2], argv[3], argv[4]);
  else if (argc >= 4 && !strcmp(argv[1], "gpio")) gpio_tests(argv[2], argv[3]);
  else { fprintf(stderr, "usage: see the top of tests/vm/port_test.c\n"); return 2; }
  return failures ? 1 : 0;
}
