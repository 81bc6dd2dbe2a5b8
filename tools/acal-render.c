/* SPDX-License-Identifier: Apache-2.0 */
/* acal-render: the simulated cell's camera frames as PGM files. */
#include <stdlib.h>
#include <string.h>
#include "common.h"
#include "render.h"
#include "sim.h"
#ifdef ACAL_RENDER_APRILTAG
#include <math.h>
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag16h5.h>
#endif

static const char synopsis[] =
  "usage: acal-render --out-dir DIR [options]\n"
  "Render the simulated cell (acal-sim's scene) as the camera sees it at each\n"
  "station: dark discs on a light surface, projected with perspective and lens\n"
  "distortion (so they appear as ellipses), blurred, vignetted and noisy.\n"
  "Writes DIR/station_NNN.pgm (8-bit binary PGM) and DIR/centres.txt, the\n"
  "true image of each disc's centre: lines 'station point u v'.\n"
  ;
enum { OPT_OUT_DIR = 1, OPT_TRUTH, OPT_IMAGE, OPT_APRILTAG, OPT_TAGS, OPT_TAG_MM, OPT_SESSION, OPT_POSES };
#define AS_FOR_SIM "the cell, as for acal-sim"
static const tool_opt options[] = {
  {"out-dir", "DIR", OPT_OUT_DIR, "where the frames go (must exist)"},
  {"truth", "FILE", OPT_TRUTH, "write the true parameters as result JSON"},
  /* the simulated cell's options (tool_sim_opts) but --noise, which is the session's here */
  {"points", "N", TOOL_OPT_POINTS, AS_FOR_SIM},
  {"motions", "SET", TOOL_OPT_MOTIONS, AS_FOR_SIM},
  {"cap-deg", "DEG", TOOL_OPT_CAP_DEG, AS_FOR_SIM},
  {"distortion", "M", TOOL_OPT_DISTORTION, AS_FOR_SIM},
  {"mount", "M", TOOL_OPT_MOUNT, AS_FOR_SIM},
  {"lens", "L", TOOL_OPT_LENS, AS_FOR_SIM},
  {"opencv-coeffs", "K1,K2,P1,P2,K3", TOOL_OPT_OPENCV_COEFFS, AS_FOR_SIM},
  {"robot-noise-t", "MM", TOOL_OPT_ROBOT_NOISE_T, AS_FOR_SIM},
  {"robot-noise-r", "DEG", TOOL_OPT_ROBOT_NOISE_R, AS_FOR_SIM},
  {"robot-noise-axes", "A", TOOL_OPT_ROBOT_NOISE_AXES, AS_FOR_SIM},
  {"seed", "N", TOOL_OPT_SEED, AS_FOR_SIM},
  {"image", "WxH", OPT_IMAGE, "image size (default 640x480)"},
  {"apriltag", "FAMILY", OPT_APRILTAG,
   "draw AprilTags (tag36h11, tag25h9, tag16h5) instead of\ndiscs: --tags N of them (default 6) on a jittered grid,\n"
   "tilted and turned at random, black square --tag-mm S\n(default 14); tag t's corners (the AprilTag library's\n"
   "order) and centre are points 5t+k, k = 0..4"},
  {"tags", "N", OPT_TAGS, "with --apriltag: the number of tags (default 6)"},
  {"tag-mm", "S", OPT_TAG_MM, "with --apriltag: the tags' black square, mm (default 14)"},
  {"session", "FILE", OPT_SESSION, "write the cell's session: exact projections of the\npoints plus --noise (default 0.1 px here)"},
  {"noise", "PX", TOOL_OPT_NOISE, "--session's image noise sigma per coordinate (default 0.1)"},
  {"poses", "FILE", OPT_POSES,
   "write the stations' flange poses, one 'x y z qw qx qy qz'\nline (mm) per frame (acal-collect --pose-format xyz-qwxyz)"},
  TOOL_OPT_END};
static const char epilog[] = "Exit status: 0 written, 2 bad arguments or output error.\n";

typedef struct {
  render_config rc; const char *dir; FILE *centres; int w, h; uint64_t seed; char err[4200];
  double noise_px;                                    /* of the returned observations (tags) */
  int num_tags; double tag_mm; const char *family;    /* tags instead of discs */
  render_tag tags[ACAL_MAX_POINTS / 5];
  acal_real X[ACAL_MAX_POINTS][3];                    /* the tags' points */
} renderer;
static uint8_t img[ACAL_MAX_FRAME_WIDTH * ACAL_MAX_FRAME_HEIGHT];

static int render_station(void *ctx, const acal_result *truth, const acal_station_frame *f, int station, int *point,
                          acal_real *u, acal_real *v) {
  renderer *r = ctx;
  sim_rng rng;
  sim_rng_seed(&rng, r->seed * 7919u + (uint64_t)station);
  render_frame(&r->rc, truth, f, r->w, r->h, img, &rng, 0);
  if (r->family) { /* the tags' points, exactly projected plus noise */
    int n = 0;
    for (int i = 0; i < 5 * r->num_tags; i++) {
      acal_real uu, vv;
      if (acal_project_pixel(&truth->camera, f, r->X[i], &uu, &vv) ||
          uu < 0 || vv < 0 || uu > r->w - 1 || vv > r->h - 1) continue;
      fprintf(r->centres, "%d %d %.6f %.6f\n", station, i, (double)uu, (double)vv);
      point[n] = i;
      u[n] = uu + (acal_real)(r->noise_px * sim_gauss(&rng));
      v[n] = vv + (acal_real)(r->noise_px * sim_gauss(&rng));
      n++;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/station_%03d.pgm", r->dir, station);
    if (write_pgm(path, img, r->w, r->h)) { snprintf(r->err, sizeof r->err, "cannot write %s", path); return -1; }
    return n;
  }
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

/* The tags: a jittered grid over the cell's points region, each tilted up
 * to 25 deg and turned at random, facing the station-0 camera. */
static int make_tags(renderer *r, const char *prog) {
#ifdef ACAL_RENDER_APRILTAG
  apriltag_family_t *fam = !strcmp(r->family, "tag36h11") ? tag36h11_create() : !strcmp(r->family, "tag25h9") ? tag25h9_create()
                         : !strcmp(r->family, "tag16h5") ? tag16h5_create() : NULL;
  if (!fam) { fprintf(stderr, "%s: --apriltag expects tag36h11, tag25h9 or tag16h5\n", prog); return -1; }
  if ((uint32_t)r->num_tags > fam->ncodes || fam->total_width > 16) { fprintf(stderr, "%s: too many tags for %s\n", prog, r->family); return -1; }
  sim_rng rng;
  sim_rng_seed(&rng, r->seed * 104729u + 17);
  int cols = (int)ceil(sqrt(r->num_tags * 1.4)), rows = (r->num_tags + cols - 1) / cols;
  double cell = r->tag_mm / fam->width_at_border;
  for (int t = 0; t < r->num_tags; t++) {
    render_tag *g = &r->tags[t];
    double cx = -50 + 100 * ((t % cols) + 0.5) / cols, cy = -36 + 72 * ((t / cols) + 0.5) / rows;
    g->C[0] = cx + 4 * (2 * sim_uniform(&rng) - 1);
    g->C[1] = cy + 4 * (2 * sim_uniform(&rng) - 1);
    g->C[2] = 170 + 20 * sim_uniform(&rng);
    /* e3 (into the print) tilted from +z, then e1, e2 turned by phi about it */
    double tilt = 25 * 3.14159265358979323846 / 180 * sim_uniform(&rng), az = 6.283185307179586 * sim_uniform(&rng);
    double phi = 6.283185307179586 * sim_uniform(&rng);
    double e3[3] = {sin(tilt) * cos(az), sin(tilt) * sin(az), cos(tilt)};
    double a[3] = {1, 0, 0}, d = a[0] * e3[0];
    for (int m = 0; m < 3; m++) a[m] -= d * e3[m];
    double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int m = 0; m < 3; m++) a[m] /= la;
    double b[3] = {e3[1] * a[2] - e3[2] * a[1], e3[2] * a[0] - e3[0] * a[2], e3[0] * a[1] - e3[1] * a[0]};
    for (int m = 0; m < 3; m++) {
      g->e1[m] = cos(phi) * a[m] + sin(phi) * b[m];
      g->e2[m] = -sin(phi) * a[m] + cos(phi) * b[m];
    }
    g->cell_mm = cell;
    g->width = fam->total_width;
    image_u8_t *im = apriltag_to_image(fam, t);
    for (int i = 0; i < g->width; i++)
      for (int j = 0; j < g->width; j++) g->bits[i * g->width + j] = im->buf[i * im->stride + j] > 127;
    free(im->buf); /* image_u8_destroy() is in libapriltag-utils, not libapriltag */
    free(im);
    /* the library's corner order in print coordinates (x right, y down): bottom left,
     * then counter-clockwise as seen */
    static const double kx[4] = {-1, 1, 1, -1}, ky[4] = {1, 1, -1, -1};
    double hs = r->tag_mm / 2;
    for (int k = 0; k < 5; k++)
      for (int m = 0; m < 3; m++)
        r->X[5 * t + k][m] = (acal_real)(g->C[m] + (k < 4 ? hs * (kx[k] * g->e1[m] + ky[k] * g->e2[m]) : 0));
  }
  if (!strcmp(r->family, "tag36h11")) tag36h11_destroy(fam);
  else if (!strcmp(r->family, "tag25h9")) tag25h9_destroy(fam);
  else tag16h5_destroy(fam);
  r->rc.tags = r->tags;
  r->rc.num_tags = r->num_tags;
  return 0;
#else
  (void)r;
  fprintf(stderr, "%s: built without the AprilTag library (libapriltag-dev): no --apriltag\n", prog);
  return -1;
#endif
}

int main(int argc, char **argv) {
  const char *prog = "acal-render", *truth_path = NULL, *session_path = NULL, *poses_path = NULL;
  renderer r;
  memset(&r, 0, sizeof r);
  render_config_default(&r.rc);
  sim_config c;
  sim_config_default(&c);
  int noise_given = 0;
  r.num_tags = 6;
  r.tag_mm = 14;
  tool_args args = {prog, synopsis, {options, render_opts}, epilog, argc, argv, 1, NULL, NULL, 0};
  for (int id; (id = tool_next_arg(&args)) != TOOL_ARGS_END;) {
    const char *a = args.given, *v = args.value;
    switch (id) {
    case TOOL_ARGS_HELP: return 0;
    case TOOL_ARGS_ERROR: return 2;
    case TOOL_ARGS_POSITIONAL: fprintf(stderr, "%s: unexpected argument '%s' (see --help)\n", prog, v); return 2;
    case OPT_OUT_DIR: r.dir = v; break;
    case OPT_TRUTH: truth_path = v; break;
    case OPT_SESSION: session_path = v; break;
    case OPT_POSES: poses_path = v; break;
    case OPT_APRILTAG: r.family = v; break;
    case OPT_TAGS: r.num_tags = (int)tool_arg_long(prog, a, v, 1, ACAL_MAX_POINTS / 5); break;
    case OPT_TAG_MM: r.tag_mm = tool_arg_double(prog, a, v); break;
    case OPT_IMAGE: tool_arg_size(prog, a, v, 16, ACAL_MAX_FRAME_WIDTH, ACAL_MAX_FRAME_HEIGHT, &c.width, &c.height); break;
    case TOOL_OPT_NOISE: noise_given = 1; tool_sim_apply(prog, id, v, &c); break;
    default: if (!tool_sim_apply(prog, id, v, &c)) render_apply(prog, id, v, &r.rc);
    }
  }
  if (!r.dir) { fprintf(stderr, "%s: --out-dir DIR is required (see --help)\n", prog); return 2; }
  char path[4096];
  snprintf(path, sizeof path, "%s/centres.txt", r.dir);
  if (!(r.centres = fopen(path, "w"))) { perror(path); return 2; }
  r.w = c.width; r.h = c.height; r.seed = c.seed;
  r.noise_px = noise_given ? c.noise_px : 0.1;
  if (r.family && make_tags(&r, prog)) return 2;
  if (r.family) c.points = 5 * r.num_tags;
  c.noise_px = 0;
  c.observe = render_station;
  c.observe_ctx = &r;
  char err[256];
  if (sim_generate(&c, &problem, &truth, err, sizeof err)) {
    fprintf(stderr, "%s: %s%s%s\n", prog, err, r.err[0] ? ": " : "", r.err); return 2;
  }
  if (fclose(r.centres)) { perror(path); return 2; }
  if (r.family) /* the truth's points are the tags' */
    for (int i = 0; i < truth.num_points; i++)
      for (int m = 0; m < 3; m++) truth.X[i][m] = r.X[i][m];
  if (session_path) {
    FILE *t = fopen(session_path, "w");
    if (!t || sim_write_session(t, &problem, "acal-render: exact projections plus noise") || fclose(t)) { perror(session_path); return 2; }
  }
  if (poses_path) {
    FILE *t = fopen(poses_path, "w");
    if (!t) { perror(poses_path); return 2; }
    for (int j = 0; j < problem.num_stations; j++) {
      acal_real R[9], tt[3], q[4];
      if (acal_problem_pose(&problem, j, R, tt)) continue;
      acal_rot_to_quat(R, q);
      fprintf(t, "%.9f %.9f %.9f %.12f %.12f %.12f %.12f\n", (double)tt[0], (double)tt[1], (double)tt[2], (double)q[0],
              (double)q[1], (double)q[2], (double)q[3]);
    }
    if (fclose(t)) { perror(poses_path); return 2; }
  }
  if (truth_path) {
    FILE *t = fopen(truth_path, "w");
    if (!t) { perror(truth_path); return 2; }
    tool_write_result_json(t, &truth, &problem, NULL, NULL, 0);
    if (fclose(t)) { perror(truth_path); return 2; }
  }
  fprintf(stderr, "%s: %d frames in %s\n", prog, problem.num_stations, r.dir);
  return 0;
}
