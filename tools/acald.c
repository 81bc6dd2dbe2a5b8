/* SPDX-License-Identifier: Apache-2.0 */
/* acald: the CAN-triggered calibration daemon.  A start command on the bus
 * runs the library's active procedure (acal_active_*): motion requests to
 * the robot, its measured pose reports, capture and tracking, calibration,
 * model identification, planned motions, the final calibration, published
 * on the bus and written atomically to the result file. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "acal_linux.h"
#include "common.h"
#include "render.h"
#include "sim.h"

static const char synopsis[] =
  "usage: acald --can IFACE [options]\n"
  "Calibration daemon: waits for a start command on CAN (or the start button),\n"
  "drives the robot through the active self-calibration by motion requests,\n"
  "takes the robot's measured pose reports, captures and tracks the points,\n"
  "calibrates, identifies the lens model, runs the planned motions, calibrates\n"
  "again and publishes the result on CAN and in the result file.  Protocol:\n"
  "docs/can-protocol.md, tools/activecal.dbc.\n"
  ;
enum { OPT_CAN = 1, OPT_BASE, OPT_NODE, OPT_RESULT, OPT_CAMERA, OPT_IMAGE, OPT_DISC_NORMAL, OPT_NO_PERSPECTIVE_CORRECTION,
       OPT_STEPS, OPT_LEVELS, OPT_PLANNER, OPT_MARGIN_PX, OPT_GM_SIGMA, OPT_MOUNT, OPT_TIMEOUT_MS, OPT_RETRIES,
       OPT_HEARTBEAT_MS, OPT_PIXEL_FORMAT, OPT_EXPOSURE_US, OPT_CAMERA_TRIGGER, OPT_GPIO_TRIGGER, OPT_GPIO_BUSY, OPT_GPIO_OK, OPT_GPIO_START, OPT_ONCE, OPT_VERBOSE };
/* The simulated cell's options are the sim group's (ids TOOL_OPT_*) but
 * --mount, which is the button's: the cell of each mount is made. */
static const tool_opt acald_opts[] = {
  {"can", "IFACE", OPT_CAN, "SocketCAN interface (e.g. can0, vcan0); required"},
  {"base", "ID", OPT_BASE, "identifier base (default 0x400)"},
  {"node", "N", OPT_NODE, "node id 0..15 (default 1)"},
  {"result", "FILE", OPT_RESULT,
   "result JSON, replaced atomically only by a successful\ncalibration (default acal-result.json)"},
  {"camera", "SRC", OPT_CAMERA,
   "sim (default): the simulated cell rendered where the\nrobot was sent (its report carries its measurement\n"
   "error) and tracked (acal-render's scene); a V4L2\ndevice such as /dev/video0; or aravis:NAME, a GenICam\n"
   "camera (GigE Vision, USB3 Vision) through Aravis by its\ndevice id (aravis: the first found; aravis:Fake_1\n"
   "Aravis' simulated camera)"},
  {"image", "WxH", OPT_IMAGE,
   "frame size (default 640x480; V4L2 may negotiate another;\na camera mode beyond this build's ACAL_MAX_FRAME_WIDTH x\n"
   "ACAL_MAX_FRAME_HEIGHT is refused at the start)"},
  {"points", "N", TOOL_OPT_POINTS,
   "the simulated cell's points (as acal-sim; eye-to-hand,\na few such as --points 5: the static camera sees\n"
   "them close together)"},
  {"distortion", "M", TOOL_OPT_DISTORTION, "the simulated cell's lens (as acal-sim)"},
  {"seed", "N", TOOL_OPT_SEED, "the simulated cell's seed (as acal-sim)"},
  {"opencv-coeffs", "K1,K2,P1,P2,K3", TOOL_OPT_OPENCV_COEFFS, "the simulated cell's OpenCV lens (as acal-sim)"},
  {"disc-normal", "X,Y,Z", OPT_DISC_NORMAL,
   "the targets' plane normal in the station-0 camera frame\n(default 0,0,-1: facing the camera at the start); the\n"
   "final calibration corrects each centre by its disc's\nperspective offset (docs/tracking.md) computed with the\n"
   "initial calibration"},
  {"no-perspective-correction", NULL, OPT_NO_PERSPECTIVE_CORRECTION, "keep the raw centres"},
  {"steps", "K", OPT_STEPS, "initial motions: K steps along/about each gripper axis\n(default 4: 49 stations)"},
  {"levels", "L", OPT_LEVELS,
   "depth levels of the planned motions, 1..5 (default 5;\neach level is about 44 stations)"},
  {"planner", "P", OPT_PLANNER,
   "grid (default here: the planner the VM test runs\nthrough the bus) or optimal (next best station by\n"
   "information, acal-active's default; docs/planning.md)"},
  {"margin-px", "PX", OPT_MARGIN_PX,
   "the plan keeps every point PX inside the image (default:\nthe limits' 20 px; 14 px for the start command's k3 plan,\n"
   "which goes to the corners: the detector drops a disc\nwithin its radius + 2 px of the edge, and the simulated\n"
   "camera's discs are 8 px; features found to the edge, such\nas corners, take 4 px and identify k3 more often,\n"
   "docs/results.md)"},
  {"gm-sigma", NULL, OPT_GM_SIGMA,
   "Gauss-Markov sigmas and the paper's F-test instead of\nthe station-clustered sigmas and Wald test (default;\n"
   "docs/algorithm.md)"},
  {"mount", "M", OPT_MOUNT,
   "eye-in-hand (default) or eye-to-hand for a start by the\nbutton; a CAN start command says its mount (byte 1\n"
   "bit 3).  Eye-to-hand: a camera fixed in the cell\nwatches points on the gripper; the initial rotations\n"
   "turn the gripper about the points, the result (CAN\nand file) carries camera -> base and the points in\n"
   "the gripper frame; the simulated camera is then\nacal-sim's static-camera cell"},
  {"lens", "L", TOOL_OPT_LENS,
   "paper (default) or opencv: the lens a start by the button\nestimates (and --camera sim's lens, acal-sim --help); a\n"
   "CAN start command says its lens (byte 1 bit 4), and the\nresult of OpenCV's lens carries k2 k3 (33 frames)"},
  {"timeout-ms", "MS", OPT_TIMEOUT_MS, "wait for each pose report (default 5000)"},
  {"retries", "N", OPT_RETRIES, "motion requests re-sent per station before failing\n(default 5)"},
  {"heartbeat-ms", "MS", OPT_HEARTBEAT_MS, "heartbeat period (default 1000; 0 off)"},
  {"pixel-format", "F", OPT_PIXEL_FORMAT,
   "aravis: Mono8 (default if offered, else the deepest),\nMono10, Mono10p, Mono10Packed, Mono12, Mono12p,\n"
   "Mono12Packed or Mono16; read as their top 8 bits"},
  {"exposure-us", "US", OPT_EXPOSURE_US, "aravis: exposure time (default: the camera's)"},
  {"camera-trigger", "SRC", OPT_CAMERA_TRIGGER,
   "aravis: Software (default: a frame triggered after the\nrobot reported its pose), free (free-running) or an\n"
   "input line such as Line0 (pulsed by --gpio-trigger)"},
  {"gpio-trigger", "C:L", OPT_GPIO_TRIGGER, "camera trigger/strobe output, pulsed per capture"},
  {"gpio-busy", "C:L", OPT_GPIO_BUSY, "status output: 1 while a calibration runs"},
  {"gpio-ok", "C:L", OPT_GPIO_OK, "status output: 1 after a successful calibration,\n0 after a failed or aborted one"},
  {"gpio-start", "C:L", OPT_GPIO_START, "start-button input (rising edge = start command)"},
  {"once", NULL, OPT_ONCE, "exit after one calibration: status 0 done, 1 failed,\n3 aborted"},
  {"v|verbose", NULL, OPT_VERBOSE, "log each step on standard error"},
  TOOL_OPT_END};
static const char epilog[] =
  "C:L is a GPIO chip (name, path or label) and line offset, e.g. gpiochip0:3.\n"
  "Exit status: 0; 1 calibration failed (--once) or the CAN interface went away;\n"
  "2 bad arguments or a device that cannot be opened; 3 aborted (--once).\n";

typedef struct options {
  const char *can, *result, *camera;
  const char *pixel_format, *camera_trigger; /* aravis: */
  double exposure_us;                        /* aravis:; 0 the camera's */
  int width, height, steps, levels, optimal, gm_sigma, timeout_ms, retries, heartbeat_ms, once, verbose;
  int mount;               /* acal_mount of a start by the button (CAN commands carry their own) */
  double margin_px;        /* --margin-px; < 0: the procedure's (the k3 plan's 14) */
  const char *gpio[4]; /* trigger busy ok start */
  int correct;          /* perspective correction of the final data */
  acal_real normal_c0[3];
  sim_config cell;
} options;

static options opt;
static acal_active act;
static acal_problem scratch;   /* sim_generate's session: only the truth is used */
static acal_result truth[2];   /* the simulated cell of each mount (acal_mount) */
static sim_camera simcam;
static acal_tracker tracker;
static acal_detect_work work;
static acal_v4l2 cam;
static acal_aravis gcam;   /* --camera aravis:NAME */
static int is_aravis(const char *camera) { return !strncmp(camera, "aravis:", 7); }
static uint8_t gray[ACAL_MAX_FRAME_WIDTH * ACAL_MAX_FRAME_HEIGHT];
static acal_gpio_line gpio[4];
/* the blob behind each observation, for the perspective correction */
typedef struct obs_blob { int phase, station, point; acal_blob blob; } obs_blob; /* the procedure restarts station numbers per phase */
static obs_blob blobrec[ACAL_MAX_OBS];
static int nblobrec;
static int have_gpio[4];
enum { G_TRIGGER, G_BUSY, G_OK, G_START };

typedef struct daemon {
  acal_socketcan can;
  acal_can_ids ids;
  acal_can_rx pose_rx;
  acal_can_state state;
  acal_status error;
  int waiting;            /* a pose report for `expected` is due */
  int expected, started, retries_left, capture_index;
  long long deadline, next_heartbeat, t0;
  uint8_t motion_counter, result_counter, hb_counter;
  acal_can_pose request;
  unsigned rejected;
  acal_active_config cfg;
} daemon_t;

static daemon_t D;
static volatile sig_atomic_t stop_requested;

static long long now_ms(void) { return (long long)(tool_seconds() * 1000); }

#define LOG(...) do { if (opt.verbose) { fprintf(stderr, "acald: " __VA_ARGS__); fputc('\n', stderr); } } while (0)

static void send_frames(const acal_can_frame *f, int n) {
  for (int k = 0; k < n; k++) {
    int r = acal_socketcan_send(&D.can, &f[k]);
    if (r) fprintf(stderr, "acald: CAN send on %s: %s\n", D.can.ifname, strerror(-r));
  }
}

static void send_status(void) {
  acal_can_status s;
  memset(&s, 0, sizeof s);
  s.state = (uint8_t)D.state;
  s.error = (uint8_t)D.error;
  s.phase = (uint8_t)(act.phase == ACAL_PHASE_PLANNED);
  s.station = (uint16_t)(act.station < 0 ? 0 : act.station);
  s.stations = (uint16_t)act.num_stations;
  int pct = act.num_stations ? 50 * act.station / act.num_stations : 0;
  if (act.phase == ACAL_PHASE_PLANNED) pct += 50;
  if (D.state == ACAL_CAN_DONE) pct = 100;
  if (D.state == ACAL_CAN_IDLE) pct = 0;
  s.progress = (uint8_t)(pct > 100 ? 100 : pct < 0 ? 0 : pct);
  s.rejected = (uint8_t)(D.rejected > 255 ? 255 : D.rejected);
  acal_can_frame f;
  acal_can_encode_status(&D.ids, &s, &f);
  send_frames(&f, 1);
}

static void set_state(acal_can_state s) {
  if (D.state != s) LOG("state %d -> %d", (int)D.state, (int)s);
  D.state = s;
  send_status();
}

static void gpio_set(int which, int v) {
  if (have_gpio[which]) acal_gpio_set(&gpio[which], v);
}

static void finish(acal_can_state s, acal_status err) {
  D.waiting = 0;
  D.error = err;
  gpio_set(G_BUSY, 0);
  if (s != ACAL_CAN_DONE) gpio_set(G_OK, 0);
  set_state(s);
  if (err) fprintf(stderr, "acald: calibration %s: %s\n", s == ACAL_CAN_ABORTED ? "aborted" : "failed", acal_strerror(err));
}

/* Send D.request (again) with a new counter and restart the wait. */
static void send_request(void) {
  acal_can_frame f[ACAL_CAN_POSE_FRAMES];
  acal_can_encode_pose(&D.ids, ACAL_CAN_MOTION, D.motion_counter++, &D.request, f);
  send_frames(f, ACAL_CAN_POSE_FRAMES);
  D.deadline = now_ms() + opt.timeout_ms;
}

static void request_motion(int station, const acal_real R[9], const acal_real t[3]) {
  memset(&D.request, 0, sizeof D.request);
  D.request.station = (uint16_t)station;
  if (R) {
    acal_real q[4];
    acal_rot_to_quat(R, q);
    for (int k = 0; k < 4; k++) D.request.q[k] = (float)q[k];
    for (int k = 0; k < 3; k++) D.request.t[k] = (float)t[k];
  } /* else: q = 0, "stay and report where you are" */
  D.expected = station;
  D.waiting = 1;
  D.retries_left = opt.retries;
  send_request();
  LOG("motion request station %d", station);
}

static int write_result_atomically(const char *path) {
  char tmp[4200];
  snprintf(tmp, sizeof tmp, "%s.tmp.%d", path, (int)getpid());
  FILE *f = fopen(tmp, "w");
  if (!f) { fprintf(stderr, "acald: %s: %s\n", tmp, strerror(errno)); return -1; }
  tool_procedure proc = {act.cfg.planner == ACAL_PLANNER_GRID ? "grid" : "optimal", (int)act.initial_stations,
                         (int)act.planned_stations, (double)act.robot_seconds};
  tool_write_result_json_procedure(f, &act.result, &act.problem, &act.ws, &act.id, 1, &proc);
  int bad = fflush(f) != 0 || ferror(f);
  bad |= fsync(fileno(f)) != 0;
  bad |= fclose(f) != 0;
  if (bad || rename(tmp, path)) {
    fprintf(stderr, "acald: writing %s failed (%s); the previous result is kept\n", path, strerror(errno));
    unlink(tmp);
    return -1;
  }
  /* the rename itself must reach the disk: sync the directory */
  char dir[4200];
  snprintf(dir, sizeof dir, "%s", path);
  char *slash = strrchr(dir, '/');
  if (slash) *slash = 0; else snprintf(dir, sizeof dir, ".");
  int dfd = open(dir, O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) { fsync(dfd); close(dfd); }
  return 0;
}

static void publish(void) {
  const acal_result *r = &act.result;
  acal_can_result c;
  memset(&c, 0, sizeof c);
  c.valid = 1;
  c.model = (uint8_t)r->model;
  c.iterations = (uint8_t)(r->summary.iterations > 255 ? 255 : r->summary.iterations);
  c.stations = (uint16_t)act.problem.num_stations;
  c.rms_px = (float)r->summary.rms_px;
  c.sigma0_px = (float)r->summary.sigma0_px;
  c.mount = (uint8_t)(act.problem.mount == ACAL_MOUNT_EYE_TO_HAND); /* the transform below is camera -> base then */
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++) { /* in the reported unit, at its slot (k2, k3: sent for OpenCV's lens only) */
    const acal_param_info *q = &acal_params[k];
    c.value[q->slot] = (float)(acal_param_value(r, k) * q->scale);
    c.sigma[q->slot] = (float)(acal_param_sigma(r, k) * q->scale);
  }
  int wrote = write_result_atomically(opt.result);
  acal_can_frame f[ACAL_CAN_MAX_FRAMES];
  if (wrote) c.valid = 0; /* published, but flagged: it did not reach the disk */
  acal_can_encode_result(&D.ids, D.result_counter++, &c, f);
  send_frames(f, acal_can_result_frames(c.model));
  if (wrote) { finish(ACAL_CAN_FAILED, ACAL_ERR_DEVICE); return; }
  gpio_set(G_OK, 1);
  finish(ACAL_CAN_DONE, ACAL_OK);
  fprintf(stderr, "acald: robot time %.0f s (%d initial + %d planned stations)\n", (double)act.robot_seconds,
          (int)act.initial_stations, (int)act.planned_stations);
  fprintf(stderr, "acald: calibrated (%s, %d stations, rms %.3f px): fx %.2f fy %.2f u0 %.2f v0 %.2f %s %.2f %.2f %.2f mm -> %s\n",
          acal_model_name(r->model), act.problem.num_stations, (double)r->summary.rms_px, (double)r->camera.fx, (double)r->camera.fy,
          (double)r->camera.u0, (double)r->camera.v0, c.mount ? "camera -> base t" : "t_cg", (double)r->t_cg[0], (double)r->t_cg[1], (double)r->t_cg[2], opt.result);
}

/* The points at the station the robot reported: the simulated camera renders
 * and tracks; a V4L2 camera is triggered, grabbed and tracked. */
static int capture(uint16_t *pt, acal_real *u, acal_real *v, acal_blob *blob, acal_status *why) {
  /* a GenICam camera's frames from before the robot settled are dropped
   * before the trigger pulse: the frame it exposes is kept */
  int flushed = is_aravis(opt.camera) ? acal_aravis_flush(&gcam) : 0;
  if (have_gpio[G_TRIGGER]) acal_gpio_pulse(&gpio[G_TRIGGER], 100);
  static int ip[ACAL_MAX_POINTS];
  int n = 0;
  if (!strcmp(opt.camera, "sim")) {
    /* the cell's robot goes where it is sent (station 0: where the cell
     * starts) and reports that pose with its measurement error; rendering at
     * the commanded pose lets that error reach the calibration as it would
     * on a real cell */
    acal_real R0[9], t0[3];
    sim_base_pose(R0, t0);
    int at_start = act.phase == ACAL_PHASE_INITIAL && act.station == 0;
    const acal_result *cell = &truth[act.problem.mount == ACAL_MOUNT_EYE_TO_HAND];
    acal_station_frame f;
    sim_station_frame(act.problem.mount, cell, at_start ? R0 : act.target_R, at_start ? t0 : act.target_t, &f);
    n = sim_camera_observe(&simcam, cell, &f, D.capture_index++, ip, u, v);
    if (n < 0) { fprintf(stderr, "acald: camera: %s\n", simcam.err); *why = ACAL_ERR_DEVICE; return -1; }
    for (int k = 0; k < n; k++) blob[k] = simcam.tr.track[ip[k]].blob;
  } else {
    char err[256];
    int r, w = cam.width, h = cam.height;
    if (is_aravis(opt.camera)) { /* a software trigger fires in the grab */
      w = gcam.width; h = gcam.height;
      r = flushed;
      if (r >= 0) r = acal_aravis_grab(&gcam, gray, sizeof gray, 2000, err, sizeof err);
      else snprintf(err, sizeof err, "aravis:%s: camera unplugged", gcam.name);
      if (r == -EAGAIN) r = acal_aravis_grab(&gcam, gray, sizeof gray, 2000, err, sizeof err);
    } else {
      r = acal_v4l2_flush(&cam); /* frames from before the robot settled */
      if (r >= 0) r = acal_v4l2_grab(&cam, gray, sizeof gray, 2000, err, sizeof err);
      else snprintf(err, sizeof err, "%s: device gone", cam.path);
      if (r == -EAGAIN) r = acal_v4l2_grab(&cam, gray, sizeof gray, 2000, err, sizeof err);
    }
    if (r) {
      fprintf(stderr, "acald: camera: %s\n", err);
      *why = r == -ETIMEDOUT ? ACAL_ERR_TIMEOUT : r == -EOVERFLOW ? ACAL_ERR_LIMIT : ACAL_ERR_DEVICE;
      return -1;
    }
    acal_frame fr = {gray, w, h, w, 0, 0};
    static acal_blob blobs[ACAL_MAX_TRACKS];
    int nb = 0;
    if (D.capture_index++ == 0) {
      if (acal_detect_work_init(&work, ACAL_ABI) || acal_tracker_init(&tracker, NULL, ACAL_ABI)) { *why = ACAL_ERR_ABI_MISMATCH; return -1; }
      acal_detect(&fr, &tracker.opt, &work, blobs, ACAL_MAX_TRACKS, &nb, NULL);
      /* the gate below half the closest spacing of the points in the image:
       * 15 px, less where they are close (a static camera far from them) */
      double dmin = 1e9;
      for (int a = 0; a < nb; a++)
        for (int b = a + 1; b < nb; b++) dmin = fmin(dmin, hypot((double)(blobs[a].u - blobs[b].u), (double)(blobs[a].v - blobs[b].v)));
      tracker.gate_px = (acal_real)fmax(3, fmin(15, 0.45 * dmin));
      LOG("station 0: %d points, closest %.1f px apart: gate %.1f px", nb, dmin, (double)tracker.gate_px);
      for (int k = 0; k < nb; k++) acal_tracker_add(&tracker, &blobs[k], NULL);
    } else {
      /* one frame a station: the points may have jumped far since the last;
       * the procedure says where they should be */
      static acal_real pred[ACAL_MAX_TRACKS][2];
      for (int k = 0; k < tracker.num_tracks; k++)
        if (acal_active_predict(&act, k, &pred[k][0], &pred[k][1])) pred[k][0] = pred[k][1] = (acal_real)NAN;
      if (act.phase == ACAL_PHASE_INITIAL) { /* extrapolated: find the constellation in the whole frame */
        acal_status s = acal_detect(&fr, &tracker.opt, &work, blobs, ACAL_MAX_TRACKS, &nb, NULL);
        if (s && s != ACAL_ERR_BLOB_LIMIT) LOG("station %d: detection: %s", act.station, acal_strerror(s));
        acal_tracker_relocate(&tracker, blobs, nb, (const acal_real(*)[2])pred);
      } else {
        acal_tracker_update(&tracker, &fr, (const acal_real(*)[2])pred, &work);
      }
    }
    for (int k = 0; k < tracker.num_tracks; k++)
      if (tracker.track[k].state == ACAL_TRACK_OK) {
        ip[n] = k; u[n] = tracker.track[k].blob.u; v[n] = tracker.track[k].blob.v; blob[n] = tracker.track[k].blob; n++;
      }
  }
  for (int k = 0; k < n; k++) pt[k] = (uint16_t)ip[k];
  return n;
}

/* Before the final calibration: each centre plus its disc's perspective
 * offset, with the disc normal carried to the station by the initial
 * calibration (eq. 7: n_cj = W n_c0). */
static void correct_perspective(void) {
  acal_problem *p = &act.problem;
  int corrected = 0, last = -1;
  double sum = 0;
  acal_station_frame f;
  for (int k = 0; k < p->num_obs; k++) {
    acal_obs *o = &p->obs[k];
    const obs_blob *b = NULL;
    for (int r = 0; r < nblobrec && !b; r++) if (blobrec[r].phase == act.phase && blobrec[r].station == o->station && blobrec[r].point == o->point) b = &blobrec[r];
    acal_real R[9], t[3], n[3], du, dv;
    if (!b) continue;
    if (o->station != last) { /* observations come station by station */
      if (acal_problem_pose(p, o->station, R, t)) continue;
      acal_station_frame_mount(p->mount, act.initial.R_cg, act.initial.t_cg, act.R_bg0, act.t_bg0, R, t, &f);
      last = o->station;
    }
    acal_mat3_vec(f.W, opt.normal_c0, n);
    if (acal_blob_perspective_offset(&b->blob, &act.initial.camera, n, &du, &dv)) continue;
    o->u = b->blob.u + du;
    o->v = b->blob.v + dv;
    sum += sqrt((double)(du * du + dv * dv));
    corrected++;
  }
  LOG("perspective correction: %d of %d observations, mean offset %.4f px", corrected, p->num_obs, corrected ? sum / corrected : 0.0);
}

static void advance(void) {
  while (act.state == ACAL_ACTIVE_COMPUTE) {
    if (opt.correct && act.phase == ACAL_PHASE_PLANNED) correct_perspective();
    set_state(ACAL_CAN_COMPUTING);
    acal_active_compute(&act);
    LOG("computed: state %s, %s", acal_active_state_name(act.state), acal_strerror(act.status));
  }
  if (act.state == ACAL_ACTIVE_MOVE) {
    D.state = ACAL_CAN_MOVING;
    request_motion(act.station, act.target_R, act.target_t);
    send_status();
  } else if (act.state == ACAL_ACTIVE_DONE) publish();
  else if (act.state == ACAL_ACTIVE_FAILED) finish(ACAL_CAN_FAILED, act.status ? act.status : ACAL_ERR_SINGULAR);
}

static void on_pose(const acal_can_pose *p) {
  acal_real q[4] = {p->q[0], p->q[1], p->q[2], p->q[3]}, R[9], t[3] = {p->t[0], p->t[1], p->t[2]};
  acal_real nq = (acal_real)sqrt((double)(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]));
  if (!(fabs((double)nq - 1) < 1e-3)) { D.rejected++; LOG("pose of station %d: not a unit quaternion", p->station); return; }
  for (int k = 0; k < 4; k++) q[k] /= nq;
  acal_rot_from_quat(q, R);
  D.waiting = 0;
  if (!D.started) {
    acal_status st = acal_active_start(&act, &D.cfg, R, t, opt.width, opt.height, ACAL_ABI);
    if (st) { finish(ACAL_CAN_FAILED, st); return; }
    D.started = 1;
  }
  set_state(ACAL_CAN_CAPTURING);
  static uint16_t pt[ACAL_MAX_POINTS];
  static acal_real u[ACAL_MAX_POINTS], v[ACAL_MAX_POINTS];
  static acal_blob blob[ACAL_MAX_POINTS];
  acal_status why = ACAL_OK;
  int n = capture(pt, u, v, blob, &why);
  if (n < 0) { finish(ACAL_CAN_FAILED, why); return; }
  int station = act.station, phase = act.phase;
  acal_status st = n > 0 ? acal_active_report(&act, act.station, R, t, n, pt, u, v) : acal_active_skip(&act, act.station);
  if (!st && n > 0)
    for (int k = 0; k < n && nblobrec < ACAL_MAX_OBS; k++) blobrec[nblobrec++] = (obs_blob){phase, station, pt[k], blob[k]};
  if (st && n > 0) { LOG("station %d: %s; skipped", act.station, acal_strerror(st)); st = acal_active_skip(&act, act.station); }
  if (st && act.state != ACAL_ACTIVE_FAILED) { finish(ACAL_CAN_FAILED, st); return; }
  advance();
}

static void begin(const acal_can_command *c) {
  if (D.state != ACAL_CAN_IDLE && D.state != ACAL_CAN_DONE && D.state != ACAL_CAN_FAILED && D.state != ACAL_CAN_ABORTED) {
    LOG("start while busy: ignored");
    D.error = ACAL_ERR_STATE;
    send_status();
    return;
  }
  acal_active_config_default(&D.cfg);
  D.cfg.steps = opt.steps;
  D.cfg.depth_levels = opt.levels;
  D.cfg.planner = opt.optimal ? ACAL_PLANNER_OPTIMAL : ACAL_PLANNER_GRID;
  if (opt.gm_sigma) D.cfg.options.station_robust_sigma = 0;
  acal_status cst = acal_can_command_config(c, &D.cfg); /* the k3 plan's choices over the daemon's */
  if (cst) { /* the decoder admits only what it takes */
    LOG("start: %s", acal_strerror(cst));
    D.error = cst;
    send_status();
    return;
  }
  if (c->plan_k3) D.cfg.margin_px = 14; /* its 4 px would cut the blobs at the corners it plans for */
  if (opt.margin_px >= 0) D.cfg.margin_px = (acal_real)opt.margin_px;
  memset(&act, 0, sizeof act);
  D.started = 0;
  D.error = ACAL_OK;
  D.capture_index = 0;
  nblobrec = 0;
  if (!strcmp(opt.camera, "sim")) {
    sim_camera_init(&simcam, opt.width, opt.height, opt.cell.seed);
    simcam.step_px = 6;
    /* the static cell's points are close in the image and its planned
     * motions take them out of it and back */
    simcam.about_points = simcam.predict = D.cfg.mount == ACAL_MOUNT_EYE_TO_HAND;
  }
  gpio_set(G_BUSY, 1);
  LOG("start: model %d plan %d mount %s lens %s%s", c->model, c->plan, acal_mount_name(c->mount), acal_lens_name((acal_lens)c->lens),
      c->plan_k3 ? ", the k3 plan" : "");
  D.state = ACAL_CAN_MOVING;
  request_motion(0, NULL, NULL); /* where is the robot? that is station 0 */
  send_status();
}

static void on_frame(const acal_can_frame *f) {
  acal_can_msg m;
  if (acal_can_classify(&D.ids, f->id, &m)) return;
  if (m == ACAL_CAN_COMMAND) {
    acal_can_command c;
    acal_status st = acal_can_decode_command(&D.ids, f, &c);
    if (st) { D.rejected++; LOG("command rejected: %s", acal_strerror(st)); return; }
    if (c.command == ACAL_CAN_CMD_START) begin(&c);
    else if (c.command == ACAL_CAN_CMD_ABORT) {
      if (D.state == ACAL_CAN_MOVING || D.state == ACAL_CAN_CAPTURING || D.state == ACAL_CAN_COMPUTING) {
        acal_active_abort(&act);
        finish(ACAL_CAN_ABORTED, ACAL_OK);
      } else send_status();
    } else send_status();
  } else if (m == ACAL_CAN_POSE) {
    int done = 0;
    acal_status st = acal_can_rx_feed(&D.pose_rx, f, &done);
    if (st) { D.rejected++; LOG("pose frame rejected: %s", acal_strerror(st)); return; }
    if (!done) return;
    acal_can_pose p;
    if ((st = acal_can_rx_pose(&D.pose_rx, &p))) { D.rejected++; LOG("pose rejected: %s", acal_strerror(st)); return; }
    if (!D.waiting || p.station != D.expected) {
      D.pose_rx.stats.stale++;
      D.rejected++;
      LOG("stale pose report for station %d (waiting %d for %d)", p.station, D.waiting, D.expected);
      return;
    }
    on_pose(&p);
  }
}

static void on_signal(int s) { (void)s; stop_requested = 1; }

static int open_gpio(void) {
  for (int k = 0; k < 4; k++) {
    if (!opt.gpio[k]) continue;
    char chip[64], err[256];
    unsigned off;
    if (acal_gpio_parse(opt.gpio[k], chip, sizeof chip, &off)) { fprintf(stderr, "acald: GPIO '%s': expected CHIP:LINE\n", opt.gpio[k]); return -1; }
    int r = k == G_START ? acal_gpio_open_input(&gpio[k], chip, off, err, sizeof err)
                         : acal_gpio_open_output(&gpio[k], chip, off, 0, err, sizeof err);
    if (r) { fprintf(stderr, "acald: %s\n", err); return -1; }
    have_gpio[k] = 1;
  }
  return 0;
}

int main(int argc, char **argv) {
  const char *prog = "acald";
  memset(&opt, 0, sizeof opt);
  opt.result = "acal-result.json";
  opt.camera = "sim";
  opt.width = 640; opt.height = 480; opt.steps = 4;
  opt.timeout_ms = 5000; opt.retries = 5; opt.heartbeat_ms = 1000;
  opt.correct = 1;
  opt.margin_px = -1;
  opt.normal_c0[2] = -1;
  sim_config_default(&opt.cell);
  memset(&D, 0, sizeof D);
  acal_can_ids_default(&D.ids);
  tool_args args = {prog, synopsis, {acald_opts}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL: fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, v); return 2;
    case OPT_ONCE: opt.once = 1; break;
    case OPT_NO_PERSPECTIVE_CORRECTION: opt.correct = 0; break;
    case OPT_GM_SIGMA: opt.gm_sigma = 1; break;
    case OPT_VERBOSE: opt.verbose = 1; break;
    case OPT_CAN: opt.can = v; break;
    case OPT_BASE: D.ids.base = (uint16_t)tool_arg_long(prog, "--base", v, 0, 0x7a0); break;
    case OPT_NODE: D.ids.node = (uint8_t)tool_arg_long(prog, "--node", v, 0, 15); break;
    case OPT_RESULT: opt.result = v; break;
    case OPT_DISC_NORMAL: {
      double x, y, z;
      if (sscanf(v, "%lf,%lf,%lf", &x, &y, &z) != 3 || !(x * x + y * y + z * z > 1e-12)) {
        fprintf(stderr, "%s: --disc-normal expects X,Y,Z, not all zero\n", prog); return 2;
      }
      opt.normal_c0[0] = (acal_real)x; opt.normal_c0[1] = (acal_real)y; opt.normal_c0[2] = (acal_real)z;
      break;
    }
    case OPT_CAMERA: opt.camera = v; break;
    case OPT_MOUNT: opt.mount = tool_arg_mount(prog, "--mount", v); break;
    case OPT_STEPS: opt.steps = (int)tool_arg_long(prog, "--steps", v, 1, 8); break;
    case OPT_LEVELS: opt.levels = (int)tool_arg_long(prog, "--levels", v, 1, 5); break;
    case OPT_PLANNER:
      if (!strcmp(v, "optimal")) opt.optimal = 1;
      else if (!strcmp(v, "grid")) opt.optimal = 0;
      else { fprintf(stderr, "%s: --planner must be optimal or grid, not '%s'\n", prog, v); return 2; }
      break;
    case OPT_MARGIN_PX:
      opt.margin_px = tool_arg_double(prog, "--margin-px", v);
      if (!(opt.margin_px >= 0)) { fprintf(stderr, "%s: --margin-px must be >= 0\n", prog); return 2; }
      break;
    case OPT_TIMEOUT_MS: opt.timeout_ms = (int)tool_arg_long(prog, "--timeout-ms", v, 10, 3600000); break;
    case OPT_RETRIES: opt.retries = (int)tool_arg_long(prog, "--retries", v, 0, 100); break;
    case OPT_HEARTBEAT_MS: opt.heartbeat_ms = (int)tool_arg_long(prog, "--heartbeat-ms", v, 0, 3600000); break;
    case OPT_PIXEL_FORMAT: opt.pixel_format = v; break;
    case OPT_EXPOSURE_US:
      opt.exposure_us = tool_arg_double(prog, "--exposure-us", v);
      if (!(opt.exposure_us > 0)) { fprintf(stderr, "%s: --exposure-us must be > 0\n", prog); return 2; }
      break;
    case OPT_CAMERA_TRIGGER: opt.camera_trigger = v; break;
    case OPT_GPIO_TRIGGER: opt.gpio[G_TRIGGER] = v; break;
    case OPT_GPIO_BUSY: opt.gpio[G_BUSY] = v; break;
    case OPT_GPIO_OK: opt.gpio[G_OK] = v; break;
    case OPT_GPIO_START: opt.gpio[G_START] = v; break;
    case OPT_IMAGE:
      tool_arg_size(prog, "--image", v, 64, ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT, &opt.width, &opt.height);
      break;
    default: tool_sim_apply(prog, id, v, &opt.cell);
    }
  }
  if (!opt.can) { fprintf(stderr, "%s: --can IFACE is required (see --help)\n", prog); return 2; }
  char err[512];
  if (!strcmp(opt.camera, "sim")) {
    opt.cell.width = opt.width; opt.cell.height = opt.height;
    for (int m = 0; m < 2; m++) { /* a start command may ask for either mount */
      opt.cell.mount = m ? ACAL_MOUNT_EYE_TO_HAND : ACAL_MOUNT_EYE_IN_HAND;
      if (sim_generate(&opt.cell, &scratch, &truth[m], err, sizeof err)) {
        fprintf(stderr, "%s: simulated %s cell: %s\n", prog, acal_mount_name(m), err); return 2;
      }
    }
  } else if (!is_aravis(opt.camera) && (opt.pixel_format || opt.exposure_us > 0 || opt.camera_trigger)) {
    fprintf(stderr, "%s: --pixel-format, --exposure-us and --camera-trigger are for --camera aravis:NAME\n", prog); return 2;
  } else {
    int r, w, h;
    if (is_aravis(opt.camera)) {
      const char *trig = opt.camera_trigger ? opt.camera_trigger : "Software";
      r = acal_aravis_open(&gcam, opt.camera + 7, opt.width, opt.height, opt.pixel_format, err, sizeof err);
      if (!r && opt.exposure_us > 0) r = acal_aravis_set_exposure(&gcam, opt.exposure_us, err, sizeof err) < 0 ? -1 : 0;
      if (!r && strcmp(trig, "free")) r = acal_aravis_set_trigger(&gcam, trig, err, sizeof err);
      if (r) { fprintf(stderr, "%s: %s\n", prog, err); acal_aravis_close(&gcam); return 2; }
      w = gcam.width; h = gcam.height;
    } else {
      r = acal_v4l2_open(&cam, opt.camera, opt.width, opt.height, 0, 25, err, sizeof err);
      if (r) { fprintf(stderr, "%s: %s\n", prog, err); return 2; }
      w = cam.width; h = cam.height;
    }
    /* the driver may only offer modes larger than asked: the frame buffer
     * and the detector's tables are sized at compile time */
    if (w > ACAL_MAX_FRAME_WIDTH || h > ACAL_MAX_FRAME_HEIGHT) {
      fprintf(stderr, "%s: camera %s delivers %dx%d frames (asked for %dx%d), larger than the %dx%d this build holds: "
              "choose a smaller camera mode, or rebuild the library and the tools with -DACAL_MAX_FRAME_WIDTH=%d -DACAL_MAX_FRAME_HEIGHT=%d\n",
              prog, opt.camera, w, h, opt.width, opt.height, ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT,
              w > ACAL_MAX_FRAME_WIDTH ? w : ACAL_MAX_FRAME_WIDTH, h > ACAL_MAX_FRAME_HEIGHT ? h : ACAL_MAX_FRAME_HEIGHT);
      if (is_aravis(opt.camera)) acal_aravis_close(&gcam);
      else acal_v4l2_close(&cam);
      return 2;
    }
    opt.width = w; opt.height = h;
  }
  if (open_gpio()) return 2;
  int r = acal_socketcan_open(&D.can, opt.can, &D.ids, err, sizeof err);
  if (r) { fprintf(stderr, "%s: %s\n", prog, err); return 2; }
  acal_can_rx_init(&D.pose_rx, &D.ids, ACAL_CAN_POSE);
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  D.t0 = now_ms();
  D.next_heartbeat = D.t0;
  LOG("listening on %s, command id 0x%03x", opt.can, (unsigned)acal_can_id(&D.ids, ACAL_CAN_COMMAND));
  send_status();
  int exit_status = 0;
  while (!stop_requested) {
    long long t = now_ms(), wake = t + 1000;
    if (opt.heartbeat_ms && D.next_heartbeat < wake) wake = D.next_heartbeat;
    if (D.waiting && D.deadline < wake) wake = D.deadline;
    struct pollfd p[2] = {{D.can.fd, POLLIN, 0}, {acal_gpio_fd(&gpio[G_START]), POLLIN, 0}};
    int np = have_gpio[G_START] ? 2 : 1;
    int pr = poll(p, (nfds_t)np, wake > t ? (int)(wake - t) : 0);
    if (pr < 0 && errno != EINTR) { perror("acald: poll"); exit_status = 1; break; }
    if (pr > 0 && (p[0].revents & (POLLIN | POLLERR | POLLHUP))) {
      acal_can_frame f;
      r = acal_socketcan_recv(&D.can, &f, 0);
      if (r == 1) on_frame(&f);
      else if (r == -EIO) LOG("CAN error frame (class 0x%x)", (unsigned)D.can.last_error);
      else if (r < 0) {
        fprintf(stderr, "acald: CAN interface %s: %s; stopping (the result file is untouched)\n", opt.can, strerror(-r));
        exit_status = 1;
        break;
      }
    }
    if (np == 2 && pr > 0 && (p[1].revents & POLLIN)) {
      int rising = 0;
      if (acal_gpio_wait_edge(&gpio[G_START], 0, &rising) == 1 && rising) {
        acal_can_command c = {ACAL_CAN_CMD_START, 0, 1, (uint8_t)opt.mount, (uint8_t)opt.cell.lens, 0};
        LOG("start button");
        begin(&c);
      }
    }
    t = now_ms();
    if (D.waiting && t >= D.deadline) {
      if (D.retries_left-- > 0) {
        LOG("no pose report for station %d: request again (%d left)", D.expected, D.retries_left);
        send_request();
      } else {
        fprintf(stderr, "acald: the robot did not report station %d after %d requests\n", D.expected, opt.retries + 1);
        acal_active_abort(&act);
        finish(ACAL_CAN_FAILED, ACAL_ERR_TIMEOUT);
      }
    }
    if (opt.heartbeat_ms && t >= D.next_heartbeat) {
      acal_can_heartbeat h = {(uint8_t)D.state, D.hb_counter++, (uint32_t)(t - D.t0)};
      acal_can_frame f;
      acal_can_encode_heartbeat(&D.ids, &h, &f);
      send_frames(&f, 1);
      D.next_heartbeat = t + opt.heartbeat_ms;
    }
    if (opt.once && (D.state == ACAL_CAN_DONE || D.state == ACAL_CAN_FAILED || D.state == ACAL_CAN_ABORTED)) {
      exit_status = D.state == ACAL_CAN_DONE ? 0 : D.state == ACAL_CAN_FAILED ? 1 : 3;
      break;
    }
  }
  fprintf(stderr, "acald: pose frames accepted %u; rejected: length %u, crc %u, order %u, duplicate %u, stale %u\n",
          (unsigned)D.pose_rx.stats.accepted, (unsigned)D.pose_rx.stats.bad_length, (unsigned)D.pose_rx.stats.bad_crc,
          (unsigned)D.pose_rx.stats.out_of_order, (unsigned)D.pose_rx.stats.duplicate, (unsigned)D.pose_rx.stats.stale);
  acal_socketcan_close(&D.can);
  if (is_aravis(opt.camera)) acal_aravis_close(&gcam);
  else if (strcmp(opt.camera, "sim")) acal_v4l2_close(&cam);
  for (int k = 0; k < 4; k++) if (have_gpio[k]) acal_gpio_close(&gpio[k]);
  return exit_status;
}
