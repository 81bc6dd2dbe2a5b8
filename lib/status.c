/* SPDX-License-Identifier: Apache-2.0 */
/* Status texts. */
#include <string.h>
#include "acal/config.h"
#include "acal/status.h"

/* Every status and its text, in the order of their values (checked below).
 * The texts are one string, each ended by its NUL, which the lookup counts:
 * a table of a pointer a status would cost 4 bytes of flash each. */
/* a build without targets cannot return their codes: no flash for their texts */
#if ACAL_MAX_TARGETS
#define TARGET_TEXT(text) text
#else
#define TARGET_TEXT(text) "-"
#endif

#define TEXTS(X) \
  X(ACAL_OK, "success") \
  X(ACAL_ERR_ARGUMENT, "invalid argument (NULL pointer, unfinished problem or option out of range)") \
  X(ACAL_ERR_ABI_MISMATCH, "caller was built with other ACAL_MAX_* limits or scalar type than the library") \
  X(ACAL_ERR_LIMIT, "input exceeds a compile-time limit (ACAL_MAX_POINTS, _STATIONS, _OBS or _FRAME_*)") \
  X(ACAL_ERR_SYNTAX, "malformed line (wrong number of fields)") \
  X(ACAL_ERR_HEADER, "missing or unsupported header (expected \"acal-session 1\" first)") \
  X(ACAL_ERR_NUMBER, "non-numeric or non-finite number") \
  X(ACAL_ERR_QUATERNION, "quaternion is not unit (||q| - 1| > 1e-3) or zero") \
  X(ACAL_ERR_DUPLICATE, "duplicate pose, observation or image line") \
  X(ACAL_ERR_UNKNOWN_LINE, "unknown line kind (vendor lines must start with x-)") \
  X(ACAL_ERR_NO_POSE, "a station with observations (or station 0) has no pose") \
  X(ACAL_ERR_NO_IMAGE, "image size missing or invalid") \
  X(ACAL_ERR_EMPTY, "no observations") \
  X(ACAL_ERR_FEW_TRANSLATIONS, "too few pure translations from any station (or too few points seen at them) for the perspective matrix") \
  X(ACAL_ERR_TRANSLATIONS_COPLANAR, "the reference station's pure translations are coplanar: virtual points do not span 3-D") \
  X(ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED, "perspective matrix of the virtual points is not determined (ill-conditioned)") \
  X(ACAL_ERR_MIRRORED, "perspective matrix is a reflection: check the pose convention (T_bg, base <- gripper)") \
  X(ACAL_ERR_NO_COMPOUND_MOTION, "no compound motion (station with rotation) sees a located point: t_cg undetermined") \
  X(ACAL_ERR_ROTATION_AXES, "rotation axes of the compound motions are parallel or along t_cg: t_cg undetermined") \
  X(ACAL_ERR_POINT_SEEN_RARELY, "a point is seen too rarely (or from too narrow a baseline) to be located") \
  X(ACAL_ERR_POINT_BEHIND, "a point lies behind the camera at a station where it is observed") \
  X(ACAL_ERR_SINGULAR, "normal equations singular: some parameters are not determined by the motions") \
  X(ACAL_ERR_DIVERGED, "refinement produced non-finite values") \
  X(ACAL_ERR_NO_REDUNDANCY, "no redundancy: equations do not exceed unknowns") \
  X(ACAL_ERR_ILL_CONDITIONED, "motions leave some parameters nearly undetermined (condition above max_condition; see summary.weak)") \
  X(ACAL_ERR_STATE, "call not valid in the active procedure's current state") \
  X(ACAL_ERR_STALE_STATION, "report for a station other than the one requested (stale or out of order)") \
  X(ACAL_ERR_FRAME, "invalid frame (NULL pixels, zero size, or stride below width)") \
  X(ACAL_ERR_NO_CONTRAST, "frame has no contrast: black, saturated or covered (below min_contrast)") \
  X(ACAL_ERR_BLOB_LIMIT, "more dark runs or blobs than the tables hold (ACAL_MAX_RUNS or the caller's array); results are partial") \
  X(ACAL_ERR_CAN_FRAME, "CAN frame not ours or of wrong length (this protocol uses 8-byte frames)") \
  X(ACAL_ERR_CAN_SEQUENCE, "CAN segmented message: frame out of order or from another message (dropped)") \
  X(ACAL_ERR_CAN_DUPLICATE, "CAN segmented message: frame received twice (ignored)") \
  X(ACAL_ERR_CAN_CRC, "CAN segmented message: CRC mismatch (dropped)") \
  X(ACAL_ERR_TIMEOUT, "timed out waiting for the robot or the camera") \
  X(ACAL_ERR_DEVICE, "device error: a CAN, camera or GPIO device failed or vanished") \
  X(ACAL_ERR_OUT_OF_VIEW, "predicted image position more than an image size outside the image (a point near the camera plane)") \
  X(ACAL_ERR_PLAN_GRID, "plan grid must be 0 (automatic) or 2 and more, with at most ACAL_MAX_STATIONS translations per level") \
  X(ACAL_ERR_PLAN_STEP, "plan rotation steps too small for their range (more rotations per level than ACAL_MAX_STATIONS)") \
  X(ACAL_ERR_START_FEW_COMMON_POINTS, "no two stations see 8 points together") \
  X(ACAL_ERR_START_ROTATIONS_SMALL, "rotations too small to tell the focal length") \
  X(ACAL_ERR_START_AXES_PARALLEL, "rotation axes all (nearly) parallel") \
  X(ACAL_ERR_START_FOCAL_AMBIGUOUS, "rotation angles fit two focal lengths alike") \
  X(ACAL_ERR_START_INCONSISTENT, "point tracks fit no camera motion consistent with the robot's") \
  X(ACAL_ERR_NOT_BUILT, "left out of this build (ACAL_ROTATED_START, ACAL_PLAN_INFO or ACAL_ROBOT_NOISE 0) or not supported by this program") \
  X(ACAL_ERR_PLAN_SIZE, "grid plan has more stations than ACAL_MAX_STATIONS (fewer depth levels, a coarser grid or larger rotation steps)") \
  X(ACAL_ERR_ROTATION_MATRIX, "pose matrix not a rotation (not orthonormal, or mirrored)") \
  X(ACAL_ERR_OBS_OUTSIDE, "observation outside the image") \
  X(ACAL_ERR_PLAN_WEIGHTS, "planner weights all zero") \
  X(ACAL_ERR_TARGET_UNDECLARED, TARGET_TEXT("tpoint of a target not declared (its target line must come first)")) \
  X(ACAL_ERR_TARGET_DEGENERATE, TARGET_TEXT("target's observed points do not fix its pose (fewer than 3, or on a line)")) \
  X(ACAL_ERR_TARGET_VIEWS, TARGET_TEXT("target's views do not fix the intrinsics (fewer than 2 stations see 4 of its points, or the views are alike)")) \
  X(ACAL_ERR_TARGET_NOT_PLANAR, TARGET_TEXT("the target start needs a planar target (its points are not in one plane)"))

#define TEXT(code, text) text "\0"
static const char texts[] = TEXTS(TEXT);

#define POSITION(code, text) position_##code,
enum { TEXTS(POSITION) position_count };
#define IN_ORDER(code, text) _Static_assert((int)(code) == (int)position_##code, #code " is not in the order of the values");
TEXTS(IN_ORDER)
_Static_assert((int)position_count == (int)ACAL_STATUS_COUNT, "every status has a text");

const char *acal_strerror(acal_status s) {
  if ((unsigned)s >= (unsigned)ACAL_STATUS_COUNT) return "unknown status";
  const char *t = texts;
  for (int k = 0; k < (int)s; k++) t += strlen(t) + 1;
  return t;
}
