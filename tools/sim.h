/* SPDX-License-Identifier: Apache-2.0 */
/* The paper's simulated robot cell (Sec. IV-A), shared by acal-sim, the
 * tests and the benchmarks. */
#ifndef ACAL_TOOLS_SIM_H
#define ACAL_TOOLS_SIM_H
#include <stdint.h>
#include <stdio.h>
#include "acal/acal.h"

/* SIM_ROTATED: 25 stations on a sphere cap around the points' centre, the
 * camera looking at it, tilted by half to all of cap_deg and rolled by up to
 * 0.8 cap_deg: every station rotated, no two sharing an orientation. */
typedef enum { SIM_MINIMAL = 0, SIM_INITIAL = 1, SIM_LARGE = 2, SIM_ROTATED = 3 } sim_motions;

typedef struct sim_config {
  int points;            /* N, default 2 (16 mm apart, 180 mm away) */
  sim_motions motions;   /* motion set, default SIM_INITIAL */
  acal_model model;      /* distortion of the simulated lens: M0 none, M1 radial, M2 full */
  /* ACAL_LENS_OPENCV: instead OpenCV's lens with these k1 k2 p1 p2 k3
   * (default those of calibrateCamera on the KUKA camera); truth's model is
   * then the smallest nested ACAL_MODEL_CV_* holding every nonzero one
   * (ACAL_MODEL_NONE if all are 0) */
  int lens;
  double opencv[5];
  double noise_px;       /* image noise sigma per coordinate, default 0.5 */
  double robot_t_mm;     /* translation noise along Y_g, default 0.05 */
  double robot_r_deg;    /* rotation noise about Y_g, default 0.03 */
  /* 1: the robot noise on every axis of the flange frame (the sigmas above
   * each, independent), not only along / about Y_g; default 0 */
  int robot_all_axes;
  uint64_t seed;
  int width, height;     /* image, default 640 x 480 */
  /* Degenerate cells for reliability tests (defaults 1): scale of all
   * rotation angles, of the translations along the gripper z axis, and of
   * the point spread around the optical axis. */
  double rot_scale, depth_scale, spread_scale;
  double cap_deg;        /* SIM_ROTATED: the cap's half-angle, default 15 */
  /* If set, the stations are the plan's (acal-plan) instead of the motion set. */
  const acal_plan *plan;
  /* ACAL_MOUNT_EYE_TO_HAND: the static-camera cell (f 1200 px, 700 mm from
   * the points, which sit in a 70 x 50 x 30 mm box 110 mm in front of the
   * flange); the motion sets are then sim.c's static-camera ones. */
  int mount;
  /* If set, the camera's observations at each station come from this
   * observer (e.g. rendered frames and the tracker) instead of the exact
   * projections plus noise: given the true camera frame of the station, it
   * writes up to truth->num_points observations and returns their count, or
   * -1 with a message in the context it owns. */
  int (*observe)(void *ctx, const acal_result *truth, const acal_station_frame *f, int station,
                 int *point, acal_real *u, acal_real *v);
  void *observe_ctx;
  /* not NULL: each station's true flange error, pose_error[station] = (t mm,
   * w rad) with the robot at T_bg exp(xi) (tool_flange_corrected()) */
  double (*pose_error)[6];
} sim_config;

/* Deterministic random numbers (splitmix64 + Box-Muller). */
typedef struct sim_rng { uint64_t s; int has_spare; double spare; } sim_rng;
void sim_rng_seed(sim_rng *r, uint64_t seed);
double sim_uniform(sim_rng *r);   /* [0, 1) */
double sim_gauss(sim_rng *r);     /* N(0, 1) */

void sim_config_default(sim_config *c);
/* The static-camera cell of the eye-to-hand targets (docs/planning.md): the
 * default's camera fixed in the cell, 12 points, an M1 (radial) lens, 0.3 px. */
void sim_config_static_camera(sim_config *c);
/* Fill p (finished) with the simulated session and truth with the true
 * parameters. Returns 0, or -1 with a message in err. */
int sim_generate(const sim_config *c, acal_problem *p, acal_result *truth, char *err, size_t errlen);
/* Option words: "minimal" | "initial" | "large" | "rotated"; "M0"|"none", "M1"|"radial",
 * "M2"|"radial+tangential"|"full" (the paper's models, acal_model_parse()).  0, or -1 for another word. */
int sim_parse_motions(const char *word, sim_motions *out);
/* The option word of a motion set ("minimal" ...). */
const char *sim_motions_name(sim_motions m);
int sim_parse_lens(const char *word, acal_model *out);
/* The station-0 flange pose of the simulated cell. */
void sim_base_pose(acal_real R[9], acal_real t[3]);
/* The camera frame of the cell of truth (and mount) with the flange at
 * (R_bg, t_bg): what the camera on the flange, or the camera fixed in the
 * cell watching the points on the flange, sees there (acal_station_frame_mount). */
void sim_station_frame(int mount, const acal_result *truth, const acal_real R_bg[9], const acal_real t_bg[3], acal_station_frame *f);
/* The robot moves to the nominal flange pose (Rj, tj) with c's robot noise
 * (none at station 0, the reference) and the camera sees truth's points with c's image noise
 * and truth's lens: the observations in view, returned as their count (at most
 * truth->num_points entries of point, u, v). */
int sim_observe(const sim_config *c, const acal_result *truth, sim_rng *rng, const acal_real Rj[9], const acal_real tj[3],
                int station, int *point, acal_real *u, acal_real *v);
/* Replace a fraction of the observations by gross errors of min..max px in a
 * random direction (mirrored where it would leave the image); flags (may be
 * NULL, p->num_obs entries) marks them.
 * Returns the number injected. */
int sim_inject_outliers(acal_problem *p, double fraction, double min_px, double max_px, uint64_t seed,
                        unsigned char *flags);
/* The complete active procedure (acal_active_*) against the cell of c and
 * truth: the robot goes where the state machine asks, the camera reports.
 * 0 when it is done; -1 with the reason in err. */
int sim_run_active(const sim_config *c, const acal_result *truth, acal_active *act, const acal_active_config *cfg,
                   int *initial_stations, char *err, size_t errlen);
/* Write p as an acal-session 1 file. */
int sim_write_session(FILE *f, const acal_problem *p, const char *comment);
/* Copy p into q (finished; poses through acal_problem_pose(), so two copies
 * have identical poses) with the observations in another order: as they
 * are, by point (point-major, as a tracker may write them), or shuffled by
 * seed.  Sessions need not be grouped by station.  0, or -1 with err. */
typedef enum { SIM_ORDER_AS_IS = 0, SIM_ORDER_BY_POINT = 1, SIM_ORDER_SHUFFLED = 2 } sim_order;
int sim_reorder_obs(const acal_problem *p, acal_problem *q, sim_order order, uint64_t seed, char *err, size_t errlen);

#endif
