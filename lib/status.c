/* SPDX-License-Identifier: Apache-2.0 */
/* Status texts. */
#include "acal/status.h"

const char *acal_strerror(acal_status s) {
  switch (s) {
    case ACAL_OK: return "success";
    case ACAL_ERR_ARGUMENT: return "invalid argument (NULL pointer, unfinished problem or option out of range)";
    case ACAL_ERR_ABI_MISMATCH: return "caller was built with other ACAL_MAX_* limits or scalar type than the library";
    case ACAL_ERR_LIMIT: return "input exceeds a compile-time limit (ACAL_MAX_POINTS, ACAL_MAX_STATIONS, ACAL_MAX_OBS or ACAL_MAX_FRAME_*)";
    case ACAL_ERR_SYNTAX: return "malformed line (wrong number of fields)";
    case ACAL_ERR_HEADER: return "missing or unsupported header (expected \"acal-session 1\" first)";
    case ACAL_ERR_NUMBER: return "non-numeric or non-finite number";
    case ACAL_ERR_QUATERNION: return "rotation is not unit (|q| - 1 > 1e-3) or not a rotation";
    case ACAL_ERR_DUPLICATE: return "duplicate pose, observation or image line";
    case ACAL_ERR_UNKNOWN_LINE: return "unknown line kind (vendor lines must start with x-)";
    case ACAL_ERR_NO_POSE: return "a station with observations (or station 0) has no pose";
    case ACAL_ERR_NO_IMAGE: return "image size missing or invalid";
    case ACAL_ERR_EMPTY: return "no observations";
    case ACAL_ERR_FEW_TRANSLATIONS: return "too few pure translations from station 0 or any other station (or too few points seen at them) for the perspective matrix";
    case ACAL_ERR_TRANSLATIONS_COPLANAR: return "the pure translations from station 0 (or the reference station) are coplanar: virtual points do not span 3-D";
    case ACAL_ERR_PERSPECTIVE_ILL_CONDITIONED: return "perspective matrix of the virtual points is not determined (ill-conditioned)";
    case ACAL_ERR_MIRRORED: return "perspective matrix is a reflection: check the pose convention (T_bg, base <- gripper)";
    case ACAL_ERR_NO_COMPOUND_MOTION: return "no compound motion (station with rotation) sees a located point: t_cg undetermined";
    case ACAL_ERR_ROTATION_AXES: return "rotation axes of the compound motions are parallel or along t_cg: t_cg undetermined";
    case ACAL_ERR_POINT_SEEN_RARELY: return "a point is seen too rarely (or from too narrow a baseline) to be located";
    case ACAL_ERR_POINT_BEHIND: return "a point lies behind the camera at a station where it is observed";
    case ACAL_ERR_SINGULAR: return "normal equations singular: some parameters are not determined by the motions";
    case ACAL_ERR_DIVERGED: return "refinement produced non-finite values";
    case ACAL_ERR_NO_REDUNDANCY: return "no redundancy: equations do not exceed unknowns";
    case ACAL_ERR_ILL_CONDITIONED: return "motions leave some parameters nearly undetermined (condition above max_condition; see summary.weak)";
    case ACAL_ERR_STATE: return "call not valid in the active procedure's current state";
    case ACAL_ERR_STALE_STATION: return "report for a station other than the one requested (stale or out of order)";
    case ACAL_ERR_FRAME: return "invalid frame (NULL pixels, zero size, or stride below width)";
    case ACAL_ERR_NO_CONTRAST: return "frame has no contrast: black, saturated or covered (below min_contrast)";
    case ACAL_ERR_BLOB_LIMIT: return "more dark runs or blobs than the tables hold (ACAL_MAX_RUNS or the caller's array); results are partial";
    case ACAL_ERR_CAN_FRAME: return "CAN frame not ours or of wrong length (this protocol uses 8-byte frames)";
    case ACAL_ERR_CAN_SEQUENCE: return "CAN segmented message: frame out of order or from another message (message dropped)";
    case ACAL_ERR_CAN_DUPLICATE: return "CAN segmented message: frame received twice (ignored)";
    case ACAL_ERR_CAN_CRC: return "CAN segmented message: CRC mismatch (message dropped)";
    case ACAL_ERR_TIMEOUT: return "timed out waiting for the robot or the camera";
    case ACAL_ERR_DEVICE: return "device error: a CAN, camera or GPIO device failed or vanished";
    case ACAL_ERR_OUT_OF_VIEW: return "predicted image position more than an image size outside the image (a point near the camera plane)";
    case ACAL_ERR_PLAN_GRID: return "plan grid must be 0 (automatic) or 2 and more, with at most ACAL_MAX_STATIONS translations per level";
    case ACAL_ERR_PLAN_STEP: return "plan rotation steps too small for their range (more rotations per level than ACAL_MAX_STATIONS)";
    case ACAL_ERR_START_FEW_COMMON_POINTS: return "no two stations see 8 points together";
    case ACAL_ERR_START_ROTATIONS_SMALL: return "rotations too small to tell the focal length";
    case ACAL_ERR_START_AXES_PARALLEL: return "rotation axes all (nearly) parallel";
    case ACAL_ERR_START_FOCAL_AMBIGUOUS: return "rotation angles fit two focal lengths alike";
    case ACAL_ERR_START_INCONSISTENT: return "point tracks fit no camera motion consistent with the robot's";
    case ACAL_ERR_NOT_BUILT: return "not in this build (left out at compile time, e.g. ACAL_ROTATED_START=0 or ACAL_PLAN_INFO=0, or not supported by this program)";
    case ACAL_ERR_PLAN_SIZE: return "grid plan has more stations than ACAL_MAX_STATIONS (fewer depth levels, a coarser grid or larger rotation steps)";
    case ACAL_STATUS_COUNT: break;
  }
  return "unknown status";
}
