/* acal-render: the simulated cell's camera frames as PGM files. */
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "render.h"
#include "sim.h"

static const char *usage =
  "usage: acal-render --out-dir DIR [options]\n"
  "Render the simulated cell (acal-sim's scene) as the camera sees it at each\n"
  "station: dark discs on a light surface, projected with perspective and lens\n"
  "distortion (so they appear as ellipses), blurred, vignetted and noisy.\n"
  "Writes DIR/station_NNN.pgm (8-bit binary PGM) and DIR/centres.txt, the\n"
  "true image of each disc's centre: lines 'station point u v'.\n"
  "\n"
  "  --out-dir DIR         where the frames go (must exist)\n"
  "  --truth FILE          write the true parameters as result JSON\n"
  "  --points N, --motions SET, --distortion M, --seed N,\n"
  "  --robot-noise-t MM, --robot-noise-r DEG   the cell, as for acal-sim\n"
  "  --image WxH           image size (default 640x480)\n"
  RENDER_OPTIONS_HELP
  "  -h, --help            this text\n"
  "Exit status: 0 written, 2 bad arguments or output error.\n";

typedef struct { render_config rc; const char *dir; FILE *centres; int w, h; uint64_t seed; char err[4200]; } renderer;
static uint8_t img[ACAL_MAX_FRAME_WIDTH * ACAL_MAX_FRAME_HEIGHT];

static int render_station(void *ctx, const acal_result *truth, const acal_station_frame *f, int station, int *point,
                          acal_real *u, acal_real *v) {
  renderer *r = ctx;
  sim_rng rng;
  sim_rng_seed(&rng, r->seed * 7919u + (uint64_t)station);
  render_frame(&r->rc, truth, f, r->w, r->h, img, &rng, 0);
  char path[4096];
  snprintf(path, sizeof path, "%s/station_%03d.pgm", r->dir, station);
  if (write_pgm(path, img, r->w, r->h)) { snprintf(r->err, sizeof r->err, "cannot write %s", path); return -1; }
  int n = 0;
  for (int i = 0; i < truth->num_points; i++) {
    acal_real uu, vv;
    if (render_true_centre(truth, f, i, &uu, &vv) || uu < 0 || vv < 0 || uu > r->w - 1 || vv > r->h - 1) continue;
    fprintf(r->centres, "%d %d %.6f %.6f\n", station, i, (double)uu, (double)vv);
    point[n] = i; u[n] = uu; v[n] = vv; n++;
  }
  return n;
}

static acal_problem problem;
static acal_result truth;

int main(int argc, char **argv) {
  const char *prog = "acal-render", *truth_path = NULL;
  renderer r;
  memset(&r, 0, sizeof r);
  render_config_default(&r.rc);
  sim_config c;
  sim_config_default(&c);
  for (int k = 1; k < argc; k++) {
    const char *a = argv[k], *v = k + 1 < argc ? argv[k + 1] : NULL;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) { fputs(usage, stdout); return 0; }
    if (tool_sim_option(prog, argc, argv, &k, &c) || render_option(prog, argc, argv, &k, &r.rc)) continue;
    if (!v) { fprintf(stderr, "%s: unknown option or missing value '%s' (see --help)\n", prog, a); return 2; }
    if (!strcmp(a, "--out-dir")) r.dir = argv[++k];
    else if (!strcmp(a, "--truth")) truth_path = argv[++k];
    else if (!strcmp(a, "--image")) {
      k++;
      tool_arg_size(prog, a, v, 16, ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT, &c.width, &c.height);
    } else { fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, a); return 2; }
  }
  if (!r.dir) { fprintf(stderr, "%s: --out-dir DIR is required (see --help)\n", prog); return 2; }
  char path[4096];
  snprintf(path, sizeof path, "%s/centres.txt", r.dir);
  if (!(r.centres = fopen(path, "w"))) { perror(path); return 2; }
  r.w = c.width; r.h = c.height; r.seed = c.seed;
  c.noise_px = 0;
  c.observe = render_station;
  c.observe_ctx = &r;
  char err[256];
  if (sim_generate(&c, &problem, &truth, err, sizeof err)) {
    fprintf(stderr, "%s: %s%s%s\n", prog, err, r.err[0] ? ": " : "", r.err); return 2;
  }
  if (fclose(r.centres)) { perror(path); return 2; }
  if (truth_path) {
    FILE *t = fopen(truth_path, "w");
    if (!t) { perror(truth_path); return 2; }
    tool_write_result_json(t, &truth, &problem, NULL, NULL, 0);
    if (fclose(t)) { perror(truth_path); return 2; }
  }
  fprintf(stderr, "%s: %d frames in %s\n", prog, problem.num_stations, r.dir);
  return 0;
}
