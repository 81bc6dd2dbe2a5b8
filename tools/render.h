/* SPDX-License-Identifier: Apache-2.0 */
/* The simulated scene as camera frames: dark discs on a light surface,
 * projected with perspective and lens distortion, blurred, vignetted and
 * noisy; and the simulated cell observed through those frames and the
 * tracker (acal-render, acal-sim --images, acald's simulated camera). */
#ifndef ACAL_TOOLS_RENDER_H
#define ACAL_TOOLS_RENDER_H
#include <stdint.h>
#include "acal/acal.h"
#include "sim.h"
#include "options.h"

/* A square fiducial (an AprilTag) on a plane in <c0>: cell (i, j) of the
 * width x width bitmap (row i down, column j right, 0 black) covers print
 * coordinates x in [(j - width/2) cell_mm, ...), y likewise with i, around the
 * centre C, x along e1 and y along e2 (e1 x e2 points into the print). */
typedef struct render_tag {
  double C[3], e1[3], e2[3], cell_mm;
  int width;
  uint8_t bits[16 * 16];
} render_tag;

typedef struct render_config {
  double radius_mm;    /* disc radius (default 3: about 8 px at the cell's 180 mm) */
  double blur_px;      /* Gaussian blur sigma (default 1) */
  double noise_dn;     /* sensor noise sigma (default 2) */
  double vignetting;   /* illumination loss at the image corner, 0..1 (default 0.3) */
  double bg_dn, fg_dn; /* surface and disc grey levels (default 200, 40) */
  int supersample;     /* coverage samples per pixel side (default 6) */
  double normal_c0[3]; /* disc normal in <c0> (default 0 0 -1: facing the station-0 camera) */
  const render_tag *tags; /* if num_tags > 0: these are drawn instead of the discs */
  int num_tags;
} render_config;

void render_config_default(render_config *rc);
/* Render truth's discs seen from camera frame f into img (w x h, stride w).
 * margin > 0 renders noise only within margin px of the discs (the rest is
 * the noise-free surface): for frames that only a tracker's regions of
 * interest read. */
void render_frame(const render_config *rc, const acal_result *truth, const acal_station_frame *f, int w, int h,
                  uint8_t *img, sim_rng *rng, int margin);
/* The image (distorted pixels) of point i of a result (the truth, or a
 * calibration for predictions) from camera frame f; 0, or -1 if behind. */
int render_true_centre(const acal_result *truth, const acal_station_frame *f, int i, acal_real *u, acal_real *v);

/* Binary PGM (P5, maxval 255).  read_pgm: 0, or -1 with a reason in err. */
int write_pgm(const char *path, const uint8_t *img, int w, int h);
int read_pgm(const char *path, uint8_t *img, size_t cap, int *w, int *h, char *err, size_t errlen);

/* An observer for sim_config.observe: renders each station's frame (and
 * frames along the path between stations, as a camera streaming during the
 * motion would), tracks the discs, and reports the tracked centres.  Points
 * are labelled at station 0 in truth's order; a point not found there is an
 * error. */
typedef struct sim_camera {
  render_config rc;
  acal_detect_options det;
  const char *dir;           /* if set, each station's frame is written as DIR/station_NNN.pgm */
  int width, height;
  double step_px;            /* largest image motion between streamed frames (default 4) */
  int about_points;          /* between stations the points turn about their centroid
                                (a gripper before a fixed camera: eye-to-hand cells);
                                0: the camera turns about its centre */
  int predict;               /* the tracker looks where the points truly are (a cell
                                whose controller predicts them, as acald does from its
                                calibration), not where they were: for points close in
                                the image that leave it and come back (eye-to-hand) */
  int correct_perspective;   /* add acal_blob_perspective_offset() with the discs' true
                                normals (a real cell would use its calibration's) */
  int frames, lost, ambiguous; /* statistics */
  char err[4200];
  /* state */
  int have_prev;
  acal_station_frame prev;
  acal_tracker tr;
  uint64_t seed;
} sim_camera;
void sim_camera_init(sim_camera *cam, int width, int height, uint64_t seed);
int sim_camera_observe(void *ctx, const acal_result *truth, const acal_station_frame *f, int station,
                       int *point, acal_real *u, acal_real *v);

/* Renderer options shared by the tools: --disc-radius MM, --blur PX,
 * --sensor-noise DN, --vignetting F, as an option table (options.h);
 * render_apply() returns 1 if id was one of them (a bad value exits 2 with a
 * message), else 0. */
enum { RENDER_OPT_DISC_RADIUS = TOOL_OPT_GROUP_BASE + 300, RENDER_OPT_BLUR, RENDER_OPT_SENSOR_NOISE, RENDER_OPT_VIGNETTING };
extern const tool_opt render_opts[];
int render_apply(const char *prog, int id, const char *v, render_config *rc);
#endif
