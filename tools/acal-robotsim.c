/* SPDX-License-Identifier: Apache-2.0 */
/* acal-robotsim: a robot on the CAN bus for acald.  It answers motion
 * requests with pose reports of where it settled, with measurement noise and
 * latency, and injects the faults of a real bus on request. */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "acal_linux.h"
#include "common.h"
#include "render.h"
#include "sim.h"

static const char synopsis[] =
  "usage: acal-robotsim --can IFACE [options]\n"
  "A simulated robot for acald: starts at the simulated cell's station-0 flange\n"
  "pose; each motion request (docs/can-protocol.md) moves it to the target and,\n"
  "after the latency, it reports the pose it measured.  A request with a zero\n"
  "quaternion is answered with the current pose.\n"
  ;
enum {
  OPT_CAN = 1, OPT_BASE, OPT_NODE, OPT_LATENCY_MS, OPT_NOISE_T, OPT_NOISE_R, OPT_DROP, OPT_DUPLICATE, OPT_REORDER, OPT_STALE,
  OPT_SILENT_AFTER, OPT_EXIT_AFTER_RESULT, OPT_EXIT_IDLE_MS, OPT_SEED, OPT_CAMERA_OUT, OPT_IMAGE, OPT_VERBOSE
};
static const tool_opt options[] = {
  {"can", "IFACE", OPT_CAN, "SocketCAN interface; required"},
  {"base", "ID", OPT_BASE, "identifier base of the acald node to serve (0x400)"},
  {"node", "N", OPT_NODE, "node number of the acald node to serve (1)"},
  {"latency-ms", "MS", OPT_LATENCY_MS, "settle time before the report (default 20)"},
  {"noise-t", "MM", OPT_NOISE_T, "measurement noise of the reported translation (default 0)"},
  {"noise-r", "DEG", OPT_NOISE_R, "measurement noise of the reported rotation (default 0)"},
  {"drop", "P", OPT_DROP, "drop each reply frame with probability P"},
  {"duplicate", "P", OPT_DUPLICATE, "send each reply frame twice with probability P"},
  {"reorder", "P", OPT_REORDER, "swap adjacent reply frames with probability P"},
  {"stale", "P", OPT_STALE, "first send a report for the previous station, with P"},
  {"silent-after", "N", OPT_SILENT_AFTER, "answer N requests, then stay silent (0: never answer)"},
  {"exit-after-result", NULL, OPT_EXIT_AFTER_RESULT, "exit 0 when acald publishes a result, 1 when it reports\nfailed or aborted"},
  {"exit-idle-ms", "MS", OPT_EXIT_IDLE_MS, "exit 1 after MS without traffic from acald (default 0: never)"},
  {"seed", "N", OPT_SEED, "random seed for noise and faults (default 1)"},
  {"camera-out", "DEV", OPT_CAMERA_OUT,
   "also be the camera: write the simulated cell (acald's\ndefault scene, acal-render's look) as seen from where\n"
   "the robot is to a V4L2 output such as a v4l2loopback\ndevice, about 10 frames a second, for acald --camera"},
  {"image", "WxH", OPT_IMAGE, "its frame size (default 640x480)"},
  /* of the simulated cell's options (tool_sim_opts) only these */
  {"points", "N", TOOL_OPT_POINTS, "its cell's points (as acal-sim; default 2)"},
  {"distortion", "M", TOOL_OPT_DISTORTION, "its cell's lens (as acal-sim; default M0)"},
  {"mount", "M", TOOL_OPT_MOUNT,
   "eye-in-hand (default): the camera on the flange;\neye-to-hand: acal-sim's static-camera cell, the\n"
   "camera fixed 700 mm from the points on the flange\n(for acald started with the eye-to-hand mount)"},
  {"v|verbose", NULL, OPT_VERBOSE, "log each request"},
  TOOL_OPT_END};
static const char epilog[] = "Exit status: 0; 1 see above; 2 bad arguments or no CAN interface.\n";

static long long now_ms(void) { return (long long)(tool_seconds() * 1000); }

/* The camera (--camera-out): on the flange, or fixed in the cell watching the
 * points on the flange (--mount eye-to-hand); the cell rendered where the
 * robot really is, the frame re-rendered only when it moves. */
static struct {
  acal_v4l2 out;
  acal_result truth;
  render_config rc;
  sim_rng rng;
  int mount, on;
  long long next_ms;
} cam;
static acal_problem cam_scratch;
static uint8_t cam_frame[ACAL_MAX_FRAME_WIDTH * ACAL_MAX_FRAME_HEIGHT];

static int camera_open(const char *dev, sim_config *cell, int w, int h, char *err, size_t errlen) {
  if ((size_t)w * (size_t)h > sizeof cam_frame) { /* --image is bounded; the renderer writes w x h here */
    snprintf(err, errlen, "camera: %dx%d is larger than the %dx%d frames this build renders (ACAL_MAX_FRAME_WIDTH/HEIGHT)", w, h,
             ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT);
    return -1;
  }
  cell->width = w; cell->height = h;
  if (sim_generate(cell, &cam_scratch, &cam.truth, err, errlen)) return -1;
  if (acal_v4l2_output_open(&cam.out, dev, w, h, err, errlen)) return -1;
  render_config_default(&cam.rc);
  sim_rng_seed(&cam.rng, cell->seed * 1000003u);
  cam.mount = cell->mount;
  cam.on = 1;
  return 0;
}

static void camera_render(const acal_real R[9], const acal_real t[3]) {
  acal_station_frame f;
  sim_station_frame(cam.mount, &cam.truth, R, t, &f);
  render_frame(&cam.rc, &cam.truth, &f, cam.out.width, cam.out.height, cam_frame, &cam.rng, 0);
}

/* A frame every 100 ms, so that a reader always has a fresh one. */
static int camera_tick(int force) {
  if (!cam.on || (!force && now_ms() < cam.next_ms)) return 0;
  cam.next_ms = now_ms() + 100;
  char err[256];
  if (acal_v4l2_put(&cam.out, cam_frame, sizeof cam_frame, err, sizeof err)) { fprintf(stderr, "acal-robotsim: camera: %s\n", err); return -1; }
  return 0;
}
static volatile sig_atomic_t stop;
static void on_signal(int s) { (void)s; stop = 1; }

int main(int argc, char **argv) {
  const char *prog = "acal-robotsim", *ifname = NULL;
  acal_can_ids ids;
  acal_can_ids_default(&ids);
  double latency = 20, nt = 0, nr = 0, pdrop = 0, pdup = 0, preorder = 0, pstale = 0;
  long silent_after = -1, exit_idle = 0;
  int exit_after_result = 0, verbose = 0, width = 640, height = 480;
  uint64_t seed = 1;
  const char *camera_out = NULL;
  sim_config cell;
  sim_config_default(&cell);
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *a = args.given, *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL: fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", prog, v); return 2;
    case OPT_EXIT_AFTER_RESULT: exit_after_result = 1; break;
    case OPT_VERBOSE: verbose = 1; break;
    case OPT_CAN: ifname = v; break;
    case OPT_BASE: ids.base = (uint16_t)tool_arg_long(prog, a, v, 0, 0x7a0); break;
    case OPT_NODE: ids.node = (uint8_t)tool_arg_long(prog, a, v, 0, 15); break;
    case OPT_LATENCY_MS: latency = tool_arg_double(prog, a, v); break;
    case OPT_NOISE_T: nt = tool_arg_double(prog, a, v); break;
    case OPT_NOISE_R: nr = tool_arg_double(prog, a, v); break;
    case OPT_DROP: pdrop = tool_arg_double(prog, a, v); break;
    case OPT_DUPLICATE: pdup = tool_arg_double(prog, a, v); break;
    case OPT_REORDER: preorder = tool_arg_double(prog, a, v); break;
    case OPT_STALE: pstale = tool_arg_double(prog, a, v); break;
    case OPT_SILENT_AFTER: silent_after = tool_arg_long(prog, a, v, 0, 1000000); break;
    case OPT_EXIT_IDLE_MS: exit_idle = tool_arg_long(prog, a, v, 0, 100000000); break;
    case OPT_SEED: seed = (uint64_t)tool_arg_long(prog, a, v, 0, 0x7fffffff); break;
    case OPT_CAMERA_OUT: camera_out = v; break;
    case OPT_IMAGE: tool_arg_size(prog, a, v, 64, ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT, &width, &height); break;
    default: tool_sim_apply(prog, id, v, &cell);
    }
  }
  if (!ifname) { fprintf(stderr, "%s: --can IFACE is required (see --help)\n", prog); return 2; }
  sim_rng rng;
  sim_rng_seed(&rng, seed);
  acal_socketcan can;
  char err[256];
  if (acal_socketcan_open(&can, ifname, &ids, err, sizeof err)) { fprintf(stderr, "%s: %s\n", prog, err); return 2; }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  acal_real R[9], t[3];
  sim_base_pose(R, t);
  if (camera_out) {
    if (camera_open(camera_out, &cell, width, height, err, sizeof err)) { fprintf(stderr, "%s: %s\n", prog, err); return 2; }
    camera_render(R, t);
    if (camera_tick(1)) return 2; /* a reader can only open the device once it has a format and a frame */
    fprintf(stderr, "%s: camera %s: first frame written (%dx%d GREY)\n", prog, camera_out, width, height);
  }
  acal_can_rx rx;
  acal_can_rx_init(&rx, &ids, ACAL_CAN_MOTION);
  long answered = 0;
  int last_station = -1, status = 0;
  uint8_t counter = 0;
  long long last_heard = now_ms();
  acal_can_rx res;
  acal_can_rx_init(&res, &ids, ACAL_CAN_RESULT);
  while (!stop) {
    acal_can_frame f;
    if (camera_tick(0)) { status = 1; break; }
    int r = acal_socketcan_recv(&can, &f, cam.on ? 20 : 100);
    if (r < 0 && r != -EIO) { fprintf(stderr, "%s: %s: %s\n", prog, ifname, strerror(-r)); status = 1; break; }
    if (r <= 0) {
      if (exit_idle && now_ms() - last_heard > exit_idle) { fprintf(stderr, "%s: acald silent for %ld ms\n", prog, exit_idle); status = 1; break; }
      continue;
    }
    last_heard = now_ms();
    acal_can_msg m;
    if (acal_can_classify(&ids, f.id, &m)) continue;
    int done = 0;
    if (m == ACAL_CAN_RESULT && exit_after_result) {
      if (acal_can_rx_feed(&res, &f, &done) == ACAL_OK && done) { fprintf(stderr, "%s: result published\n", prog); break; }
      continue;
    }
    if (m == ACAL_CAN_STATUS && exit_after_result) {
      acal_can_status s;
      if (!acal_can_decode_status(&ids, &f, &s) && (s.state == ACAL_CAN_FAILED || s.state == ACAL_CAN_ABORTED)) {
        fprintf(stderr, "%s: acald reports %s (error %d)\n", prog, s.state == ACAL_CAN_FAILED ? "failed" : "aborted", s.error);
        status = 1;
        break;
      }
      continue;
    }
    if (m != ACAL_CAN_MOTION || acal_can_rx_feed(&rx, &f, &done) != ACAL_OK || !done) continue;
    acal_can_pose req;
    if (acal_can_rx_pose(&rx, &req)) continue;
    if (silent_after >= 0 && answered >= silent_after) { if (verbose) fprintf(stderr, "%s: silent (station %d)\n", prog, req.station); continue; }
    double qn = 0;
    for (int k = 0; k < 4; k++) qn += (double)req.q[k] * req.q[k];
    if (qn > 0.5) { /* move; otherwise report where we are */
      acal_real q[4] = {req.q[0], req.q[1], req.q[2], req.q[3]};
      acal_real s = (acal_real)sqrt(qn);
      for (int k = 0; k < 4; k++) q[k] /= s;
      acal_rot_from_quat(q, R);
      for (int k = 0; k < 3; k++) t[k] = req.t[k];
      if (cam.on) camera_render(R, t);
    }
    usleep((useconds_t)(latency * 1000));
    /* the measured pose: the true one with measurement noise */
    acal_real Rm[9], w[3], E[9], q[4];
    for (int k = 0; k < 3; k++) w[k] = (acal_real)(nr * 0.017453292519943295 * sim_gauss(&rng));
    acal_rot_from_axis_angle(w, E);
    acal_mat3_mul(R, E, Rm);
    acal_rot_to_quat(Rm, q);
    acal_can_pose rep;
    memset(&rep, 0, sizeof rep);
    rep.station = req.station;
    for (int k = 0; k < 3; k++) rep.t[k] = (float)(t[k] + nt * sim_gauss(&rng));
    for (int k = 0; k < 4; k++) rep.q[k] = (float)q[k];
    acal_can_frame out[ACAL_CAN_POSE_FRAMES];
    if (pstale > 0 && last_station >= 0 && sim_uniform(&rng) < pstale) {
      acal_can_pose old = rep;
      old.station = (uint16_t)last_station;
      acal_can_encode_pose(&ids, ACAL_CAN_POSE, counter++, &old, out);
      for (int k = 0; k < ACAL_CAN_POSE_FRAMES; k++) acal_socketcan_send(&can, &out[k]);
    }
    acal_can_encode_pose(&ids, ACAL_CAN_POSE, counter++, &rep, out);
    for (int k = 0; k + 1 < ACAL_CAN_POSE_FRAMES; k++)
      if (preorder > 0 && sim_uniform(&rng) < preorder) { acal_can_frame x = out[k]; out[k] = out[k + 1]; out[k + 1] = x; k++; }
    for (int k = 0; k < ACAL_CAN_POSE_FRAMES; k++) {
      if (pdrop > 0 && sim_uniform(&rng) < pdrop) continue;
      acal_socketcan_send(&can, &out[k]);
      if (pdup > 0 && sim_uniform(&rng) < pdup) acal_socketcan_send(&can, &out[k]);
    }
    answered++;
    last_station = req.station;
    if (verbose) fprintf(stderr, "%s: station %d at %.2f %.2f %.2f\n", prog, req.station, (double)t[0], (double)t[1], (double)t[2]);
  }
  acal_socketcan_close(&can);
  if (cam.on) acal_v4l2_close(&cam.out);
  return status;
}
