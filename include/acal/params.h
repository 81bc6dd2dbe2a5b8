/* SPDX-License-Identifier: Apache-2.0 */
/* The global parameters: one table, acal_params[k], describes each of the
 * ACAL_NUM_GLOBAL camera, lens and hand-eye unknowns.  Entry k is column k of
 * the Jacobian Jg (acal_residual), row and column k of cov_global, bit k of
 * acal_model_mask() and summary.weak.  Whatever lists, steps, reports or
 * transmits the parameters loops over this table, so a new lens parameter is
 * an ACAL_P_* index (camera.h; camera parameters before the hand-eye ones), an
 * acal_camera field, one entry here and its terms in the compensation
 * (camera.c).
 */
#ifndef ACAL_PARAMS_H
#define ACAL_PARAMS_H
#include "acal/calibrate.h"

/* Degrees per radian and radians per degree, in double: the library works in
 * radians, its reports and files in degrees. */
#define ACAL_RAD2DEG (180 / 3.14159265358979323846)
#define ACAL_DEG2RAD (3.14159265358979323846 / 180)

typedef enum acal_param_kind {
  ACAL_PARAM_CAMERA = 0,      /* a field of acal_camera; steps add */
  ACAL_PARAM_ROTATION = 1,    /* component of the body increment w of R_cg (steps
                               * R_cg exp([w]x)); reported as the roll-pitch-yaw
                               * angle rpy[index] */
  ACAL_PARAM_TRANSLATION = 2  /* t_cg[index], mm; steps add */
} acal_param_kind;

/* Bit of acal_model m in acal_param_info.models. */
#define ACAL_MODEL_BIT(m) (1u << (m))

typedef struct acal_param_info {
  const char *name;   /* short name: warnings, the JSON "warnings" ("fx", "rot_x", "t_z") */
  const char *symbol; /* of the reported value in tables ("fx", "alpha" for roll, "t_z") */
  const char *unit;   /* of the reported value, i.e. after scale ("px", "px^-2", "deg", "mm") */
  double scale;       /* reported value = scale * library value (1, or ACAL_RAD2DEG) */
  /* Result JSON: the key in the "camera" and "sigma" objects (camera kind),
   * or the hand-eye array that holds entry index ("rpy_deg", "t") */
  const char *json;
  const char *can;    /* CAN result / DBC signal ("Fx"; its sigma is "SigmaFx") */
  /* Index into acal_can_result.value[] and sigma[] (k2 and k3: 13, 14,
   * beyond ACAL_CAN_RESULT_VALUES, sent for OpenCV's lens only); also the order in which the result
   * JSON's "camera" object and the report tables list them. */
  uint8_t slot;
  uint8_t kind;       /* acal_param_kind */
  /* camera kind: byte offset of the field in acal_camera; rotation and
   * translation: the component (0..2) */
  uint8_t index;
  uint8_t models;     /* ACAL_MODEL_BIT(m) set: acal_model m estimates it */
  const char *hint;   /* the motions that constrain it (acal_param_motion_hint) */
} acal_param_info;

extern const acal_param_info acal_params[ACAL_NUM_GLOBAL];

/* Global k (0 <= k < ACAL_NUM_GLOBAL) of a result as reported, in the
 * library's units: the camera field, the roll-pitch-yaw angle (rad) or the
 * t_cg component (mm); and its standard deviation (sigma_camera, sigma_rpy,
 * sigma_t). */
acal_real acal_param_value(const acal_result *r, int k);
acal_real acal_param_sigma(const acal_result *r, int k);
/* The field of camera parameter k (k < ACAL_NUM_CAMERA) in c. */
acal_real *acal_camera_param(acal_camera *c, int k);
/* Set the camera parameters that model does not estimate to zero; a model
 * of the other lens (ACAL_MODEL_NONE fits both) also sets c->lens and
 * zeroes the previous lens's coefficients. */
void acal_camera_restrict(acal_camera *c, acal_model model);
/* 1 if global k belongs to lens's parameter set (the paper's: u0..p2 and the
 * hand-eye; OpenCV's: also k2, k3): what reports list for that lens. */
int acal_param_of_lens(int k, acal_lens lens);
/* 1 if global k is a lens coefficient (k1, p1, p2, k2, k3). */
int acal_param_is_lens(int k);
/* The reported unit of global k under lens: OpenCV's coefficients are
 * dimensionless ("1"), else acal_params[k].unit. */
const char *acal_param_unit(int k, acal_lens lens);
/* The global whose slot is s (acal_param_info.slot), or -1. */
int acal_param_at_slot(int s);

/* Short name of global parameter k ("fx", "t_z", "rot_x", ...) and the kind
 * of motion that constrains it; for reports of weak parameters.  The rest of
 * what is known of each global is in acal_params[]. */
const char *acal_param_name(int k);
const char *acal_param_motion_hint(int k);

#endif
