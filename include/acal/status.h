/* activecal status codes: every way a call can end has a name. */
#ifndef ACAL_STATUS_H
#define ACAL_STATUS_H

typedef enum acal_status {
  ACAL_OK = 0,
  /* Caller and input errors. */
  ACAL_ERR_ARGUMENT,          /* NULL pointer or out-of-range option */
  ACAL_ERR_ABI_MISMATCH,      /* caller built with other ACAL_MAX_* or acal_real */
  ACAL_ERR_LIMIT,             /* input exceeds a compile-time limit */
  ACAL_ERR_SYNTAX,            /* session line malformed */
  ACAL_ERR_HEADER,            /* missing or bad "acal-session 1" header */
  ACAL_ERR_NUMBER,            /* non-numeric or non-finite number */
  ACAL_ERR_QUATERNION,        /* quaternion norm off by more than 1e-3 */
  ACAL_ERR_DUPLICATE,         /* second pose for a station, or second obs */
  ACAL_ERR_UNKNOWN_LINE,      /* unknown line kind (not x-...) */
  ACAL_ERR_NO_POSE,           /* station has observations but no pose */
  ACAL_ERR_NO_IMAGE,          /* image size missing or invalid */
  ACAL_ERR_EMPTY,             /* no observations */
  /* Closed-form start: Lemma 1 and what the start really needs. */
  ACAL_ERR_FEW_TRANSLATIONS,  /* too few pure translations from station 0 */
  ACAL_ERR_TRANSLATIONS_COPLANAR, /* virtual points do not span 3-D */
  ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED, /* perspective matrix not determined */
  ACAL_ERR_MIRRORED,          /* perspective matrix is a reflection: pose convention? */
  ACAL_ERR_NO_COMPOUND_MOTION,/* no station with rotation that sees a known point */
  ACAL_ERR_ROTATION_AXES,     /* rotation axes (nearly) along t_cg or all parallel */
  ACAL_ERR_POINT_SEEN_RARELY, /* a point has too few observations to be located */
  ACAL_ERR_POINT_BEHIND,      /* a point lies behind the camera at some station */
  /* Refinement. */
  ACAL_ERR_SINGULAR,          /* normal equations singular (parameters not determined) */
  ACAL_ERR_DIVERGED,          /* refinement produced non-finite values */
  ACAL_ERR_NO_REDUNDANCY,     /* n - m <= 0: no variance estimate possible */
  ACAL_ERR_ILL_CONDITIONED,   /* reduced system too ill-conditioned (options.max_condition) */
  /* Active procedure. */
  ACAL_ERR_STATE,             /* call not valid in the procedure's current state */
  ACAL_ERR_STALE_STATION,     /* report for a station other than the one requested */
  /* Feature extraction. */
  ACAL_ERR_FRAME,             /* frame NULL, empty, or stride below width */
  ACAL_ERR_NO_CONTRAST,       /* frame has no contrast (black, saturated, covered) */
  ACAL_ERR_BLOB_LIMIT,        /* more runs or blobs than the tables hold */
  /* CAN protocol. */
  ACAL_ERR_CAN_FRAME,         /* not our identifier, or length other than 8 */
  ACAL_ERR_CAN_SEQUENCE,      /* segmented frame out of order or of another message */
  ACAL_ERR_CAN_DUPLICATE,     /* segmented frame received twice */
  ACAL_ERR_CAN_CRC,           /* segmented message with a bad CRC */
  ACAL_ERR_TIMEOUT,           /* the robot or the camera did not answer in time */
  ACAL_ERR_DEVICE,            /* a device failed or vanished (port layer) */
  /* Start from rotated stations (acal_start_rotated; figures in summary.start_*). */
  ACAL_ERR_START_FEW_COMMON_POINTS = 36, /* no two stations see 8 points together */
  ACAL_ERR_START_ROTATIONS_SMALL = 37,   /* rotations too small to tell the focal length */
  ACAL_ERR_START_AXES_PARALLEL = 38,     /* all rotation axes (nearly) parallel */
  ACAL_ERR_START_FOCAL_AMBIGUOUS = 39,   /* rotation angles fit two focal lengths alike */
  ACAL_ERR_START_INCONSISTENT = 40,      /* correspondences fit no camera motion consistent with the robot's */
  ACAL_STATUS_COUNT
} acal_status;

/* Static English text for a status; never NULL. */
const char *acal_strerror(acal_status s);

#endif
