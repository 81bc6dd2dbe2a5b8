/* SPDX-License-Identifier: Apache-2.0 */
/* activecal status codes: every way a call can end has a name. */
#ifndef ACAL_STATUS_H
#define ACAL_STATUS_H

/* The numbers are part of the interface: they travel in the CAN status frame
 * (byte 1, docs/can-protocol.md, tools/activecal.dbc) and are logged by
 * integrators.  Append only: a new status takes the next number, at the end
 * (whatever group it belongs to), before ACAL_STATUS_COUNT; never renumber,
 * reorder, reuse or remove one, and stay below 256 (one byte on the wire).
 * tests/test_can.c pins every name to its number. */
typedef enum acal_status {
  ACAL_OK = 0,
  /* Caller and input errors. */
  ACAL_ERR_ARGUMENT = 1,      /* NULL pointer or out-of-range option */
  ACAL_ERR_ABI_MISMATCH = 2,  /* caller built with other ACAL_MAX_* or acal_real */
  ACAL_ERR_LIMIT = 3,         /* input exceeds a compile-time limit */
  ACAL_ERR_SYNTAX = 4,        /* session line malformed */
  ACAL_ERR_HEADER = 5,        /* missing or bad "acal-session 1" header */
  ACAL_ERR_NUMBER = 6,        /* non-numeric or non-finite number */
  ACAL_ERR_QUATERNION = 7,    /* quaternion norm off by more than 1e-3, or zero */
  ACAL_ERR_DUPLICATE = 8,     /* second pose for a station, or second obs */
  ACAL_ERR_UNKNOWN_LINE = 9,  /* unknown line kind (not x-...) */
  ACAL_ERR_NO_POSE = 10,      /* station has observations but no pose */
  ACAL_ERR_NO_IMAGE = 11,     /* image size missing or invalid */
  ACAL_ERR_EMPTY = 12,        /* no observations */
  /* Closed-form start: Lemma 1 and what the start really needs. */
  ACAL_ERR_FEW_TRANSLATIONS = 13, /* too few pure translations from station 0 */
  ACAL_ERR_TRANSLATIONS_COPLANAR = 14, /* virtual points do not span 3-D */
  ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED = 15, /* perspective matrix not determined */
  ACAL_ERR_MIRRORED = 16,     /* perspective matrix is a reflection: pose convention? */
  ACAL_ERR_NO_COMPOUND_MOTION = 17, /* no station with rotation that sees a known point */
  ACAL_ERR_ROTATION_AXES = 18, /* rotation axes (nearly) along t_cg or all parallel */
  ACAL_ERR_POINT_SEEN_RARELY = 19, /* a point has too few observations to be located */
  ACAL_ERR_POINT_BEHIND = 20, /* a point lies behind the camera at some station */
  /* Refinement. */
  ACAL_ERR_SINGULAR = 21,     /* normal equations singular (parameters not determined) */
  ACAL_ERR_DIVERGED = 22,     /* refinement produced non-finite values */
  ACAL_ERR_NO_REDUNDANCY = 23, /* n - m <= 0: no variance estimate possible */
  ACAL_ERR_ILL_CONDITIONED = 24, /* reduced system too ill-conditioned (options.max_condition) */
  /* Active procedure. */
  ACAL_ERR_STATE = 25,        /* call not valid in the procedure's current state */
  ACAL_ERR_STALE_STATION = 26, /* report for a station other than the one requested */
  /* Feature extraction. */
  ACAL_ERR_FRAME = 27,        /* frame NULL, empty, or stride below width */
  ACAL_ERR_NO_CONTRAST = 28,  /* frame has no contrast (black, saturated, covered) */
  ACAL_ERR_BLOB_LIMIT = 29,   /* more runs or blobs than the tables hold */
  /* CAN protocol. */
  ACAL_ERR_CAN_FRAME = 30,    /* not our identifier, or length other than 8 */
  ACAL_ERR_CAN_SEQUENCE = 31, /* segmented frame out of order or of another message */
  ACAL_ERR_CAN_DUPLICATE = 32, /* segmented frame received twice */
  ACAL_ERR_CAN_CRC = 33,      /* segmented message with a bad CRC */
  ACAL_ERR_TIMEOUT = 34,      /* the robot or the camera did not answer in time */
  ACAL_ERR_DEVICE = 35,       /* a device failed or vanished (port layer) */
  ACAL_ERR_OUT_OF_VIEW = 36,  /* predicted image position far outside the image */
  ACAL_ERR_PLAN_GRID = 37,    /* plan grid of 1, or more translations per level than a plan holds */
  ACAL_ERR_PLAN_STEP = 38,    /* plan rotation steps too small for their range */
  /* Start from rotated stations (acal_start_rotated; figures in summary.start_*). */
  ACAL_ERR_START_FEW_COMMON_POINTS = 39, /* no two stations see 8 points together */
  ACAL_ERR_START_ROTATIONS_SMALL = 40,   /* rotations too small to tell the focal length */
  ACAL_ERR_START_AXES_PARALLEL = 41,     /* all rotation axes (nearly) parallel */
  ACAL_ERR_START_FOCAL_AMBIGUOUS = 42,   /* rotation angles fit two focal lengths alike */
  ACAL_ERR_START_INCONSISTENT = 43,      /* correspondences fit no camera motion consistent with the robot's */
  ACAL_ERR_NOT_BUILT = 44,    /* left out of this build (ACAL_ROTATED_START=0) or not supported by the program */
  ACAL_ERR_PLAN_SIZE = 45,    /* the grid plan has more stations than ACAL_MAX_STATIONS */
  ACAL_ERR_ROTATION_MATRIX = 46, /* pose matrix not orthonormal to 1e-3, or a reflection */
  ACAL_ERR_OBS_OUTSIDE = 47,  /* an observation's pixel lies outside the image */
  ACAL_ERR_PLAN_WEIGHTS = 48, /* the optimal planner's weights are all zero (on the planned model's globals) */
  ACAL_ERR_TARGET_UNDECLARED = 49, /* a tpoint line before its target's target line */
  ACAL_ERR_TARGET_DEGENERATE = 50, /* a target's observed points do not fix its pose (fewer than 3, or on a line) */
  /* The target start (acal_start_target). */
  ACAL_ERR_TARGET_VIEWS = 51, /* a target's views do not fix the intrinsics (too few with 4 points, or alike) */
  ACAL_ERR_TARGET_NOT_PLANAR = 52, /* the target start needs a planar target */
  ACAL_STATUS_COUNT           /* one past the last number; not a status */
} acal_status;

/* Static English text for a status; never NULL. */
const char *acal_strerror(acal_status s);

#endif
