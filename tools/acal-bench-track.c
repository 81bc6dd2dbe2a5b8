/* SPDX-License-Identifier: Apache-2.0 */
/* acal-bench-track: speed of blob detection, ROI tracking and relocation on
 * rendered 640x480 frames, against a plain pass over the same pixels in the
 * same process (the memory-read floor). */
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "render.h"

static const char synopsis[] =
  "usage: acal-bench-track [--seconds S] [--image WxH]\n"
  "Time full-frame detection, region-of-interest tracking and relocation\n"
  "(acal_tracker_relocate) of 4 discs on rendered frames; print ms per frame,\n"
  "MB/s and the ratio to a plain pass that sums every pixel of the frame (same\n"
  "process, same frames).\n";
enum { OPT_SECONDS = 1, OPT_IMAGE };
static const tool_opt options[] = {
  {"seconds", "S", OPT_SECONDS, "time each part for at least S seconds (default 0.5)"},
  {"image", "WxH", OPT_IMAGE, "the frames' size (default 640x480)"},
  TOOL_OPT_END};

static uint8_t img[ACAL_MAX_FRAME_WIDTH * ACAL_MAX_FRAME_HEIGHT];
static acal_detect_work work;
static acal_tracker tracker;
static acal_result scene;
static volatile uint64_t sink;

int main(int argc, char **argv) {
  double min_s = 0.5;
  int w = 640, h = 480;
  tool_args args = {"acal-bench-track", synopsis, {options}, NULL, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case OPT_SECONDS: min_s = tool_arg_double("acal-bench-track", args.given, args.value); break;
    case OPT_IMAGE: tool_arg_size("acal-bench-track", args.given, args.value, 64, ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT, &w, &h); break;
    case TOOL_ARGS_POSITIONAL: fprintf(stderr, "acal-bench-track: unexpected argument '%s' (see --help)\n", args.value); return 2;
    default: return 2; /* TOOL_ARGS_ERROR, said */
    }
  }
  scene.camera.fx = 500; scene.camera.fy = 503; scene.camera.u0 = w / 2.0 - 3.5; scene.camera.v0 = h / 2.0 + 2.25;
  scene.num_points = 4;
  for (int i = 0; i < 4; i++) { scene.X[i][0] = (acal_real)(-40 + 27 * i); scene.X[i][1] = (acal_real)(i % 2 ? 15 : -15); scene.X[i][2] = 180; }
  acal_station_frame f0;
  memset(&f0, 0, sizeof f0);
  f0.W[0] = f0.W[4] = f0.W[8] = 1;
  render_config rc;
  render_config_default(&rc);
  sim_rng rng;
  sim_rng_seed(&rng, 1);
  render_frame(&rc, &scene, &f0, w, h, img, &rng, 0);
  acal_frame fr = {img, w, h, w, 0, 0};
  acal_detect_options o;
  acal_detect_options_default(&o);
  acal_blob b[16];
  int n = 0;
  if (acal_detect_work_init(&work, ACAL_ABI) || acal_tracker_init(&tracker, &o, ACAL_ABI)) {
    fprintf(stderr, "acal-bench-track: built with other limits than the library\n");
    return 1;
  }
  if (acal_detect(&fr, &o, &work, b, 16, &n, NULL) || n != 4) { fprintf(stderr, "acal-bench-track: found %d of 4 discs\n", n); return 1; }
  for (int i = 0; i < n; i++) acal_tracker_add(&tracker, &b[i], NULL);
  double t0 = tool_seconds(), base, full, roi;
  long reps = 0;
  do { /* baseline: read every pixel once */
    uint64_t s = 0;
    for (int k = 0; k < w * h; k++) s += img[k];
    sink += s;
    reps++;
  } while (tool_seconds() - t0 < min_s);
  base = (tool_seconds() - t0) / (double)reps;
  t0 = tool_seconds(); reps = 0;
  do { acal_detect(&fr, &o, &work, b, 16, &n, NULL); reps++; } while (tool_seconds() - t0 < min_s);
  full = (tool_seconds() - t0) / (double)reps;
  t0 = tool_seconds(); reps = 0;
  do {
    if (acal_tracker_update(&tracker, &fr, NULL, &work)) return 1;
    reps++;
  } while (tool_seconds() - t0 < min_s);
  roi = (tool_seconds() - t0) / (double)reps;
  for (int i = 0; i < 4; i++) if (tracker.track[i].state != ACAL_TRACK_OK) { fprintf(stderr, "acal-bench-track: track %d lost\n", i); return 1; }
  /* relocation (one frame a station): the 4 tracks' predictions 80 px off, among the detected blobs */
  acal_real ref[4][2];
  for (int i = 0; i < 4; i++) { ref[i][0] = tracker.track[i].blob.u - 60; ref[i][1] = tracker.track[i].blob.v + 53; }
  acal_detect(&fr, &o, &work, b, 16, &n, NULL);
  t0 = tool_seconds(); reps = 0;
  do {
    if (acal_tracker_relocate(&tracker, b, n, (const acal_real(*)[2])ref)) return 1;
    reps++;
  } while (tool_seconds() - t0 < min_s);
  double reloc = (tool_seconds() - t0) / (double)reps;
  for (int i = 0; i < 4; i++) if (tracker.track[i].state != ACAL_TRACK_OK) { fprintf(stderr, "acal-bench-track: relocation lost track %d\n", i); return 1; }
  double mb = (double)w * h / 1e6;
  printf("blob detection and tracking, %dx%d frame, 4 discs of radius %.1f px, %s build\n", w, h,
         (double)b[0].a, ACAL_REAL_IS_FLOAT ? "float" : "double");
  printf("%-28s %10s %10s %8s\n", "", "ms/frame", "MB/s", "ratio");
  printf("%-28s %10.4f %10.0f %8.2f\n", "baseline: sum of pixels", base * 1e3, mb / base, 1.0);
  printf("%-28s %10.4f %10.0f %8.2f\n", "full-frame detection", full * 1e3, mb / full, full / base);
  printf("%-28s %10.4f %10.0f %8.2f\n", "ROI tracking of 4 blobs", roi * 1e3, mb / roi, roi / base);
  printf("%-28s %10.4f %10s %8.2f\n", "relocation of 4 tracks", reloc * 1e3, "-", reloc / base);
  printf("ratio = time / baseline time; MB/s = frame size / time (ROI tracking reads only its regions;\n"
         "relocation reads no pixels: it matches the blobs of a full-frame detection, not counted here)\n");
  return 0;
}
