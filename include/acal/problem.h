/* SPDX-License-Identifier: Apache-2.0 */
/* Calibration data: robot poses and image observations, and the session-file
 * reader (docs/formats.md, "acal-session 1").  The reader takes one line at a
 * time and does no I/O, so firmware can feed it from any transport. */
#ifndef ACAL_PROBLEM_H
#define ACAL_PROBLEM_H

#include "acal/config.h"
#include "acal/status.h"

/* One transform per station, to keep firmware RAM small: the measured flange
 * pose T_bg (base <- gripper, mm) as added, replaced in place by the paper's
 * motion H_g0j = inv(T_bg_j) T_bg_0 when acal_problem_finish() runs
 * (is_motion = 1); for eye-to-hand the dual motion T_bg_j inv(T_bg_0).
 * acal_problem_pose() gives T_bg back at any time. */
typedef struct acal_station {
  acal_real R_g0j[9], t_g0j[3];
  uint8_t has_pose;
  uint8_t is_motion;
} acal_station;

typedef struct acal_obs {
  acal_real u, v;    /* measured pixel */
  uint16_t station;  /* j */
  uint16_t point;    /* i */
} acal_obs;

/* Where the camera is (docs/formats.md, "mount").  Eye-to-hand is solved as
 * the dual problem: with the poses inverted, T' = inv(T_bg), the fixed camera
 * is "on the gripper" of a robot whose "base" is the flange, so the hand-eye
 * result R_cg, t_cg is camera -> base and the points are fixed in the flange
 * frame (acal_point_user_frame() gives them there). */
typedef enum acal_mount {
  ACAL_MOUNT_EYE_IN_HAND = 0,      /* the paper: camera on the flange, points in the cell */
  ACAL_MOUNT_EYE_TO_HAND = 1       /* camera fixed in the cell, points on the flange */
} acal_mount;
#define ACAL_MOUNT_LAST ACAL_MOUNT_EYE_TO_HAND
/* "eye-in-hand", "eye-to-hand" (the session's and the result's words);
 * NULL for an invalid mount. */
const char *acal_mount_name(int32_t mount);
/* 0 and the mount named name, or -1. */
int acal_mount_parse(const char *name, int32_t *out);

/* A rigid target of known geometry (a calibration board; docs/formats.md,
 * "target"): its points' coordinates in its own frame are known, its pose
 * (and optionally its scale) is estimated. */
#define ACAL_TARGET_NAME_MAX 32          /* bytes with the NUL */
typedef struct acal_target {
  char name[ACAL_TARGET_NAME_MAX];
  int32_t declared;
} acal_target;

typedef struct acal_problem {
  uint32_t abi;                    /* ACAL_ABI of the caller, checked */
  int32_t mount;                   /* acal_mount; default eye-in-hand */
  int32_t width, height;           /* image size, px (0 until given) */
  int32_t num_stations;            /* highest station index + 1 */
  int32_t num_points;              /* highest point index + 1 */
  int32_t num_obs;
  int32_t finished;                /* acal_problem_finish() succeeded */
  /* session reader state */
  int32_t line_no;                 /* lines fed so far (1-based number of the last) */
  int32_t header_seen;
  int32_t mount_seen;              /* a mount line was read */
  acal_real R_bg0[9], t_bg0[3];    /* T_bg of station 0, kept by acal_problem_finish() */
  acal_station stations[ACAL_MAX_STATIONS];
#if ACAL_MAX_TARGETS
  int32_t num_targets;             /* highest declared target index + 1 */
  acal_target targets[ACAL_MAX_TARGETS];
  uint8_t point_target[ACAL_MAX_POINTS]; /* 0: a free point; k + 1: on target k */
  acal_real tpoint[ACAL_MAX_POINTS][3];  /* its coordinates in the target's frame, mm */
#endif
  acal_obs obs[ACAL_MAX_OBS];
  uint8_t seen[(ACAL_MAX_STATIONS * ACAL_MAX_POINTS + 7) / 8]; /* duplicate-obs bitmap */
} acal_problem;

/* Empty problem. Call as acal_problem_init(p, ACAL_ABI). */
acal_status acal_problem_init(acal_problem *p, uint32_t abi);
/* The image size.  ACAL_ERR_OBS_OUTSIDE (and the size unchanged) if an
 * observation already added lies outside it. */
acal_status acal_problem_set_image(acal_problem *p, int32_t width, int32_t height);
/* Whether pixel (u, v) lies in the image: -1 <= u <= width, -1 <= v <= height,
 * the pixels' area [-0.5, width - 0.5] and half a pixel more (docs/formats.md). */
int acal_problem_pixel_inside(const acal_problem *p, acal_real u, acal_real v);
/* The camera mount (acal_mount).  Must be set before acal_problem_finish()
 * first converts the poses: afterwards a different mount is ACAL_ERR_STATE. */
acal_status acal_problem_set_mount(acal_problem *p, int32_t mount);
/* Measured pose of station j: t (mm), q = (w, x, y, z) unit quaternion. */
acal_status acal_problem_add_pose(acal_problem *p, int32_t j, const acal_real t[3], const acal_real q[4]);
/* The same with a rotation matrix: ACAL_ERR_ROTATION_MATRIX unless it is
 * orthonormal to 1e-3 with determinant +1. */
acal_status acal_problem_add_pose_matrix(acal_problem *p, int32_t j, const acal_real R[9], const acal_real t[3]);
/* ACAL_ERR_OBS_OUTSIDE for a pixel outside the image once its size is known. */
acal_status acal_problem_add_obs(acal_problem *p, int32_t j, int32_t i, acal_real u, acal_real v);
/* Check consistency and compute the relative motions H_g0j.  More data may
 * be added afterwards (call it again). */
acal_status acal_problem_finish(acal_problem *p);
/* The measured pose T_bg of station j (before or after finishing). */
acal_status acal_problem_pose(const acal_problem *p, int32_t j, acal_real R[9], acal_real t[3]);

/* Declare target k (0 <= k < ACAL_MAX_TARGETS) named name (1..31 bytes of
 * [A-Za-z0-9_.-]; ACAL_ERR_SYNTAX otherwise); ACAL_ERR_DUPLICATE if declared. */
acal_status acal_problem_add_target(acal_problem *p, int32_t k, const char *name, size_t len);
/* Point i lies at x (mm) in target k's frame: ACAL_ERR_TARGET_UNDECLARED
 * before the target is declared, ACAL_ERR_DUPLICATE if i is on a target
 * already.  Observations of i may come before or after. */
acal_status acal_problem_add_target_point(acal_problem *p, int32_t k, int32_t i, const acal_real x[3]);
/* The target of point i, or -1 for a free point. */
#if ACAL_MAX_TARGETS
static inline int acal_point_target(const acal_problem *p, int i) { return (int)p->point_target[i] - 1; }
#else
static inline int acal_point_target(const acal_problem *p, int i) { (void)p; (void)i; return -1; }
#endif

/* Feed one line of a session file (without or with its newline; len bytes, no
 * NUL needed).  On error p->line_no is the offending line's number and the
 * problem keeps everything accepted before it. */
acal_status acal_session_line(acal_problem *p, const char *line, size_t len);

#endif
