/* SPDX-License-Identifier: Apache-2.0 */
/* acal-track: blobs in PGM frames, detected or tracked. */
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "render.h"

static const char synopsis[] =
  "usage: acal-track [options] FRAME.pgm ...\n"
  "Find dark blobs (dots, discs) in 8-bit PGM frames and print one line per\n"
  "blob: 'frame id u v area' (frame: the file's index from 0; u v: sub-pixel\n"
  "centre, pixel origin at the centre of the top-left pixel; area in px).\n"
  ;
enum { OPT_TRACK = 1, OPT_GATE, OPT_CENTRE, OPT_WINDOW, OPT_MIN_CONTRAST, OPT_MIN_AREA, OPT_MAX_AREA, OPT_MAX_FIT_RMS, OPT_VERBOSE };
static const tool_opt options[] = {
  {"track", NULL, OPT_TRACK,
   "number the blobs of the first frame 0, 1, ... and\ntrack them through the others by regions of interest\n"
   "(lost and ambiguous tracks are left out, reported on\nstandard error)"},
  {"gate", "PX", OPT_GATE, "tracking: largest motion between frames (default 10)"},
  {"centre", "M", OPT_CENTRE, "weighted (default), binary or ellipse"},
  {"window", "PX", OPT_WINDOW, "local-statistics window (default 64; at least twice\nthe blob diameter)"},
  {"min-contrast", "DN", OPT_MIN_CONTRAST, "(default 20)"},
  {"min-area", "PX", OPT_MIN_AREA, "(default 12)"},
  {"max-area", "PX", OPT_MAX_AREA, "(default 20000)"},
  {"max-fit-rms", "PX", OPT_MAX_FIT_RMS, "ellipse edge residual test (default 0.3)"},
  {"v|verbose", NULL, OPT_VERBOSE, "also print the ellipse and the rejection counts"},
  TOOL_OPT_END};
static const char epilog[] =
  "The options end at the first frame: every argument after it is a frame.\n"
  "Exit status: 0 done, 1 a frame had no usable contrast or overflowed the\n"
  "tables (others were still processed), 2 bad arguments or unreadable file.\n";

static uint8_t img[ACAL_MAX_FRAME_WIDTH * ACAL_MAX_FRAME_HEIGHT];
static acal_detect_work work;
static acal_blob blobs[4096];
static acal_tracker tracker;

int main(int argc, char **argv) {
  const char *prog = "acal-track";
  acal_detect_options o;
  acal_detect_options_default(&o);
  int track = 0, verbose = 0, first = 0, status = 0;
  double gate = 10;
  tool_args args = {prog, synopsis, {options}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; !first && (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *a = args.given, *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL: first = args.k - 1; break; /* the frames, to the end */
    case OPT_TRACK: track = 1; break;
    case OPT_VERBOSE: verbose = 1; break;
    case OPT_GATE: gate = tool_arg_double(prog, a, v); break;
    case OPT_WINDOW: o.window_px = (int)tool_arg_long(prog, a, v, 8, 4096); break;
    case OPT_MIN_CONTRAST: o.min_contrast = (acal_real)tool_arg_double(prog, a, v); break;
    case OPT_MIN_AREA: o.min_area = (acal_real)tool_arg_double(prog, a, v); break;
    case OPT_MAX_AREA: o.max_area = (acal_real)tool_arg_double(prog, a, v); break;
    case OPT_MAX_FIT_RMS: o.max_fit_rms = (acal_real)tool_arg_double(prog, a, v); break;
    case OPT_CENTRE:
      if (!strcmp(v, "weighted")) o.centre = ACAL_CENTRE_WEIGHTED;
      else if (!strcmp(v, "binary")) o.centre = ACAL_CENTRE_BINARY;
      else if (!strcmp(v, "ellipse")) o.centre = ACAL_CENTRE_ELLIPSE;
      else { fprintf(stderr, "%s: --centre expects weighted, binary or ellipse\n", prog); return 2; }
      break;
    }
  }
  if (!first) { fprintf(stderr, "%s: no frames given (see --help)\n", prog); return 2; }
  acal_status ist = acal_detect_work_init(&work, ACAL_ABI);
  if (!ist) ist = acal_tracker_init(&tracker, &o, ACAL_ABI);
  if (ist) { fprintf(stderr, "%s: %s\n", prog, acal_strerror(ist)); return 1; }
  tracker.gate_px = (acal_real)gate;
  printf("# frame id u v area\n");
  for (int k = first; k < argc; k++) {
    int w, h, fi = k - first;
    char err[512];
    if (read_pgm(argv[k], img, sizeof img, &w, &h, err, sizeof err)) { fprintf(stderr, "%s: %s\n", prog, err); return 2; }
    acal_frame f = {img, w, h, w, 0, 0};
    if (track && fi > 0) {
      acal_status s = acal_tracker_update(&tracker, &f, NULL, &work);
      if (s) { fprintf(stderr, "%s: %s: %s\n", prog, argv[k], acal_strerror(s)); status = 1; continue; }
      for (int i = 0; i < tracker.num_tracks; i++) {
        const acal_track *t = &tracker.track[i];
        if (t->state == ACAL_TRACK_OK) printf("%d %d %.4f %.4f %.1f\n", fi, i, (double)t->blob.u, (double)t->blob.v, (double)t->blob.area);
        else fprintf(stderr, "%s: %s: track %d %s\n", prog, argv[k], i, t->state == ACAL_TRACK_LOST ? "lost" : "ambiguous");
      }
      continue;
    }
    int n = 0;
    acal_detect_stats st;
    acal_status s = acal_detect(&f, &o, &work, blobs, (int)(sizeof blobs / sizeof blobs[0]), &n, &st);
    if (s) { fprintf(stderr, "%s: %s: %s\n", prog, argv[k], acal_strerror(s)); status = 1; if (s != ACAL_ERR_BLOB_LIMIT) continue; }
    for (int i = 0; i < n; i++) {
      const acal_blob *b = &blobs[i];
      printf("%d %d %.4f %.4f %.1f", fi, i, (double)b->u, (double)b->v, (double)b->area);
      if (verbose) printf("  a %.2f b %.2f angle %.1f fit %.3f contrast %.0f", (double)b->a, (double)b->b,
                          (double)b->angle * ACAL_RAD2DEG, (double)b->fit_rms, (double)b->contrast);
      printf("\n");
      if (track && fi == 0 && acal_tracker_add(&tracker, b, NULL)) { fprintf(stderr, "%s: more blobs than ACAL_MAX_TRACKS\n", prog); return 2; }
    }
    if (verbose)
      fprintf(stderr, "%s: %s: %d components, %d accepted; dropped: %d border, %d area, %d contrast, %d shape, %d fit%s\n", prog,
              argv[k], st.components, st.accepted, st.border, st.area, st.contrast, st.shape, st.fit, st.truncated ? " (run table full)" : "");
  }
  return status;
}
