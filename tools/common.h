/* SPDX-License-Identifier: Apache-2.0 */
/* Host-side helpers shared by the tools: session files, result JSON. */
#ifndef ACAL_TOOLS_COMMON_H
#define ACAL_TOOLS_COMMON_H
#include <stdio.h>
#include "acal/acal.h"
#include "sim.h"
#include "options.h"

/* The longest line the tools read from a text file (session, plan, pose
 * file): the tools write lines of at most a few hundred bytes. */
#define TOOL_LINE_MAX 65536
/* One line of f (path for the message; its number ln) into *line (malloc'ed
 * once, *cap its size; free it after), NUL-terminated with its '\n': its
 * length; -1 at the end of the file (or a read error: ferror); -2 after
 * printing "path:ln: line longer than TOOL_LINE_MAX bytes" to stderr. */
long tool_read_line(FILE *f, char **line, size_t *cap, const char *path, long ln);

/* Read a session file into p (finished).  On failure prints
 * "path:line: reason" to stderr and returns -1. */
int tool_load_session(const char *path, acal_problem *p);

/* Write the result JSON of docs/formats.md. */
/* Write the result JSON of docs/formats.md; with ws, also the rejected
 * observations ("rejected": [[j, i], ...]); with id, the "identification"
 * object. */
void tool_write_result_json(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                            const acal_identification *id, int with_sigma);
/* The active procedure's figures for the result JSON's "procedure" object. */
typedef struct tool_procedure {
  const char *planner;         /* "optimal" or "grid" */
  int initial_stations, planned_stations;
  double robot_seconds;
} tool_procedure;
/* tool_write_result_json() with a "procedure" object (proc may be NULL). */
void tool_write_result_json_procedure(FILE *f, const acal_result *r, const acal_problem *p, const acal_workspace *ws,
                                      const acal_identification *id, int with_sigma, const tool_procedure *proc);
/* "NAME=VALUE,..." over the globals' short names (acal_params[].name), the
 * values in the reported units (deg for rotations) into out[] in the
 * library's; the others untouched.  0, or -1 with a message on stderr. */
int tool_parse_param_list(const char *prog, const char *opt, const char *s, acal_real out[ACAL_NUM_GLOBAL]);
/* Print one line per weak parameter to f (nothing if none): a warning with
 * the motion that would constrain it, from what the recording p lacks, or a
 * note where it lacks none and correlation hardly inflates the sigma (the
 * noise limits it; tool_motion_advice()). */
void tool_print_weak(FILE *f, const acal_problem *p, const acal_result *r);
/* The motion that would constrain global k (acal_param_motion_hint()'s kind
 * of advice), from what the recording p lacks; without p the static hint.
 * Returns 1 if the parameter is noise-limited: the recording lacks no motion
 * for it and its variance inflation is 10 or less. */
int tool_motion_advice(const acal_problem *p, const acal_result *r, int k, char *buf, size_t len);
/* The model test of an identification (acal_identification.station_robust):
 * "F", "station-clustered Wald" or "robot-noise Wald" (the result JSON's
 * "test"); with label, "F-test" or "... Wald test" for the tools' lines. */
const char *tool_test_name(int station_robust, int label);

/* Read the parts of a result JSON that the tools compare (model, camera,
 * hand_eye, points).  Returns 0, or -1 with a message on stderr. */
int tool_read_result_json(const char *path, acal_result *r);
/* The same, and the "image" size if the file has one (else 0 x 0). */
int tool_read_result_json_image(const char *path, acal_result *r, int *w, int *h);
int tool_read_result_json_ex(const char *path, acal_result *r, int *w, int *h);
/* What a result file held besides the required parts. */
typedef struct tool_result_file {
  int width, height;   /* "image", 0 x 0 if absent */
  uint32_t sigma_have; /* bit k: the "sigma" object has global k (acal_params[k]) */
  int sigma_points;    /* 1: it has a sigma for every point ("points") */
  int mount;           /* acal_mount of "mount" (eye-in-hand if absent) */
  int transform_cov;   /* 1: "transform_covariance" read into r->cov_global */
} tool_result_file;
/* Row a (0..5) of the result's "transform_covariance": the global of t_x t_y
 * t_z w_x w_y w_z (ACAL_P_*). */
int tool_transform_param(int a);
/* Every value is checked (docs/formats.md); a "points" entry null (a point the
 * calibration dropped) gives NaN coordinates and sigmas.  0, or -1 with
 * "path:line: key: reason" on stderr. */
int tool_read_result_file(const char *path, acal_result *r, tool_result_file *info);
/* The same on the text[0, len) of a file called name, messages on err. */
int tool_parse_result(const char *name, const char *text, size_t len, acal_result *r, tool_result_file *info, FILE *err);
/* The result's points in the frame they are fixed in, whatever its station 0:
 * "points_base" (eye-in-hand) or, eye-to-hand, "points" with "points_frame":
 * "gripper" (docs/formats.md).  X gets max entries at most, NaN for a null
 * (a point the calibration dropped); *n their count.  0; 1 if the file has
 * none (a result written without its session); -1 with a message on stderr. */
int tool_read_result_user_points(const char *path, acal_real (*X)[3], int max, int *n);

/* Parse an int/double option value, exiting with status 2 and a usage hint
 * on garbage. */
long tool_arg_long(const char *prog, const char *opt, const char *s, long lo, long hi);
/* "WxH" with lo <= W <= maxw, lo <= H <= maxh into *w, *h; exits with status
 * 2 and a message otherwise (as tool_arg_long). */
void tool_arg_size(const char *prog, const char *opt, const char *s, int lo, int maxw, int maxh, int *w, int *h);
/* Solve the n x n system A x = b in place (Gaussian elimination, partial
 * pivoting): 0, or -1 if singular.  x is left in b. */
int tool_solve(int n, double *A, double *b);
/* Monotonic clock, seconds. */
double tool_seconds(void);
double tool_arg_double(const char *prog, const char *opt, const char *s);
/* The library's names as option values (lib/lens.c), exiting with status 2
 * and a message listing the accepted names on another word.  A model is the
 * lens's (acal_model_parse); extra (NULL: none) is a word the caller takes
 * itself, listed first; another lens's model says which --lens it needs. */
acal_model tool_arg_model(const char *prog, const char *opt, const char *s, acal_lens lens, const char *extra);
acal_lens tool_arg_lens(const char *prog, const char *opt, const char *s);
int32_t tool_arg_mount(const char *prog, const char *opt, const char *s);

/* The simulated cell's options shared by the tools: --points, --motions,
 * --distortion, --noise, --robot-noise-t, --robot-noise-r, --robot-noise-axes,
 * --seed, --cap-deg, --mount, --lens, --opencv-coeffs.  If argv[*k]
 * is one, parse its value into c, advance *k past it and return 1; else 0.
 * A missing or bad value exits with status 2 and a message. */
int tool_sim_option(const char *prog, int argc, char **argv, int *k, sim_config *c);
/* The shared groups as option tables (options.h): a tool lists the group's
 * table among its own (or, for a subset, copies the entries it takes, with
 * the group's ids) and hands each id it does not know to the group's apply,
 * which returns 1 if the id was the group's (a bad value exits 2 with a
 * message), else 0. */
enum {
  TOOL_OPT_RESIDUAL = TOOL_OPT_GROUP_BASE,
  TOOL_OPT_PLANNER = TOOL_OPT_GROUP_BASE + 100, TOOL_OPT_STEPS, TOOL_OPT_STEP_MM, TOOL_OPT_STEP_DEG, TOOL_OPT_MAX_STATIONS,
  TOOL_OPT_REPLAN_AFTER, TOOL_OPT_MARGIN_PX, TOOL_OPT_TARGET_SIGMA, TOOL_OPT_WEIGHTS, TOOL_OPT_IDENTIFY_K3,
  TOOL_OPT_POINTS = TOOL_OPT_GROUP_BASE + 200, TOOL_OPT_MOTIONS, TOOL_OPT_CAP_DEG, TOOL_OPT_DISTORTION, TOOL_OPT_MOUNT,
  TOOL_OPT_LENS, TOOL_OPT_OPENCV_COEFFS, TOOL_OPT_NOISE, TOOL_OPT_ROBOT_NOISE_T, TOOL_OPT_ROBOT_NOISE_R,
  TOOL_OPT_ROBOT_NOISE_AXES, TOOL_OPT_SEED
};
extern const tool_opt tool_residual_opts[], tool_active_opts[], tool_sim_opts[];
int tool_residual_apply(const char *prog, int id, const char *v, int *residual);
int tool_active_apply(const char *prog, int id, const char *v, acal_active_config *c);
int tool_sim_apply(const char *prog, int id, const char *v, sim_config *c);
/* --residual image|compensated (acal_options.residual): 1 if argv[*k] was
 * it (value consumed), 0 if not; a bad value exits 2 with a message. */
int tool_residual_option(const char *prog, int argc, char **argv, int *k, int *residual);
/* The active procedure's options (acal-active, acal-mc --active): --planner,
 * --steps, --step-mm, --step-deg, --max-stations, --replan-after,
 * --margin-px, --target-sigma, --weights and the preset --identify-k3, into
 * c; as tool_sim_option (1 if argv[*k] was one, a bad value exits 2). */
int tool_active_option(const char *prog, int argc, char **argv, int *k, acal_active_config *c);
#define TOOL_ACTIVE_HELP \
  "  --planner P          optimal (default): each next station the one whose predicted\n" \
  "                       observations shrink the globals' covariance most; the final\n" \
  "                       calibration uses the initial and the planned stations |\n" \
  "                       grid: the grid of depth levels, tilts and rolls (221 stations)\n" \
  "  --steps K            initial motions +-1..K steps an axis, 1 + 12 K stations\n" \
  "                       (default 1 for optimal, 4 for grid)\n" \
  "  --step-mm MM         initial translation step (default 30 / steps; grid 60 / steps)\n" \
  "  --step-deg DEG       initial rotation step (default 6 / steps; grid 12 / steps)\n" \
  "  --max-stations N     optimal: plan at most N stations (default 77: 90 in all)\n" \
  "  --replan-after N     optimal: after N planned stations calibrate again and plan\n" \
  "                       the rest from that calibration (default 20; 0: one plan)\n" \
  "  --margin-px PX       the plan keeps every point PX inside the image (default 0:\n" \
  "                       the limits' 20 px)\n" \
  "  --target-sigma L     optimal: stop once every sigma of L (NAME=VALUE,..., e.g.\n" \
  "                       fx=0.5,t_z=0.2; px, deg, mm) is predicted at or below it\n" \
  "  --weights L          optimal: weights of the criterion sum w (sigma / sigma now)^2,\n" \
  "                       NAME=VALUE,... (default 1, p1 and p2 5; the others 0;\n" \
  "                       not all 0)\n" \
  "  --identify-k3        with OpenCV's lens: plan to tell whether it needs k3, which\n" \
  "                       k1 and k2 mimic but for a few hundredths of a pixel at the\n" \
  "                       image corners: --weights k3=1 --margin-px 4, the whole\n" \
  "                       station budget (256 in all) and --robot-sigma; about 2.5x\n" \
  "                       the default's robot time (docs/results.md).  4 px suits\n" \
  "                       features found to the edge (corners); blobs are dropped\n" \
  "                       within their radius + 2 px of it (--images: add\n" \
  "                       --margin-px 14).  Options after it override its parts\n"
#define TOOL_RESIDUAL_HELP \
  "  --residual R         image (default): residuals in measured pixels |\n" \
  "                       compensated: in the paper's compensated image, eqs. (9)-(10)\n"

#endif

/* ---- the mistakes users make, in words (every tool that reads a session) ---- */
/* Warn on f when the robot moves less than 5 mm over all stations (metres
 * given as millimetres); 1 if it warned. tool_load_session calls it. */
int tool_check_session_units(FILE *f, const char *path, const acal_problem *p);
/* After a successful fit: 1 (and why, with the likely causes, on f) if it is
 * implausible: the iteration limit hit, sigma0 above max_sigma0 px, a focal
 * length or principal point that no lens gives this image, points a few mm
 * from the camera; else 0. */
int tool_check_fit(FILE *f, const char *prog, const char *session, const acal_problem *p, const acal_result *r,
                   double max_sigma0);
/* After a failed calibration: how many stations of the kind were found, how
 * many are needed, what motion to add (one indented line on f). */
void tool_explain_failure(FILE *f, const acal_problem *p, const acal_options *o, acal_status st);
/* Drop the points seen at fewer than min_views stations or from stations
 * within 1 mm and 0.5 deg of each other, each named in a warning on f, and renumber the
 * rest 0, 1, ...: orig[new id] = session id.  Returns the number dropped
 * (p unchanged if 0), or -1 if what remains is not a problem. */
/* The fit's rms residual per point (2-D, px), as OpenCV reports it:
 * summary.rms_px is per image coordinate. */
double tool_rms_2d(const acal_result *r);
int tool_drop_rare_points(FILE *f, const char *prog, acal_problem *p, int min_views, int *orig);
