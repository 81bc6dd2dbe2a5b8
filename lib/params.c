/* SPDX-License-Identifier: Apache-2.0 */
/* The table of the global parameters (acal/params.h). */
#include <stddef.h>
#include "acal/can.h"
#include "acal/params.h"

#define CV_K3 ACAL_MODEL_BIT(ACAL_MODEL_CV_K3)
#define CV_P (ACAL_MODEL_BIT(ACAL_MODEL_CV_P) | CV_K3)
#define CV_K2 (ACAL_MODEL_BIT(ACAL_MODEL_CV_K2) | CV_P)
#define CV_K1 (ACAL_MODEL_BIT(ACAL_MODEL_CV_K1) | CV_K2)
#define ALL (ACAL_MODEL_BIT(ACAL_MODEL_NONE) | ACAL_MODEL_BIT(ACAL_MODEL_RADIAL) | ACAL_MODEL_BIT(ACAL_MODEL_FULL) | CV_K1)
#define RADIAL (ACAL_MODEL_BIT(ACAL_MODEL_RADIAL) | ACAL_MODEL_BIT(ACAL_MODEL_FULL) | CV_K1)
#define FULL (ACAL_MODEL_BIT(ACAL_MODEL_FULL) | CV_P)
#define CAM(field) ACAL_PARAM_CAMERA, (uint8_t)offsetof(acal_camera, field)

static const char hint_centre[] = "translations that move the points over the whole image, edges included";
static const char hint_focal[] = "translations along the optical axis (several object depths)";
static const char hint_lens[] = "stations that bring the points near the image edges and corners";
static const char hint_rot[] = "larger pure translations in three non-coplanar directions";
static const char hint_t[] = "larger rotations about at least two different axes, not along t_cg";

const acal_param_info acal_params[ACAL_NUM_GLOBAL] = {
  /* name, symbol, unit, scale, json, can, slot, kind, index, models, hint */
  [ACAL_P_U0] = {"u0", "u0", "px", 1, "u0", "U0", 2, CAM(u0), ALL, hint_centre},
  [ACAL_P_V0] = {"v0", "v0", "px", 1, "v0", "V0", 3, CAM(v0), ALL, hint_centre},
  [ACAL_P_FX] = {"fx", "fx", "px", 1, "fx", "Fx", 0, CAM(fx), ALL, hint_focal},
  [ACAL_P_FY] = {"fy", "fy", "px", 1, "fy", "Fy", 1, CAM(fy), ALL, hint_focal},
  [ACAL_P_K1] = {"k1", "k1", "px^-2", 1, "k1", "K1", 4, CAM(k1), RADIAL, hint_lens}, /* eq. (9) */
  [ACAL_P_P1] = {"p1", "p1", "px^-1", 1, "p1", "P1", 5, CAM(p1), FULL, hint_lens},   /* eq. (10) */
  [ACAL_P_P2] = {"p2", "p2", "px^-1", 1, "p2", "P2", 6, CAM(p2), FULL, hint_lens},
  /* OpenCV's lens only; CAN slots beyond the paper's (sent for OpenCV's lens only) */
  [ACAL_P_K2] = {"k2", "k2", "1", 1, "k2", "K2", 13, CAM(k2), CV_K2, hint_lens},
  [ACAL_P_K3] = {"k3", "k3", "1", 1, "k3", "K3", 14, CAM(k3), CV_K3, hint_lens},
  [ACAL_P_W1] = {"rot_x", "alpha", "deg", ACAL_RAD2DEG, "rpy_deg", "Roll", 7, ACAL_PARAM_ROTATION, 0, ALL, hint_rot},
  [ACAL_P_W2] = {"rot_y", "beta", "deg", ACAL_RAD2DEG, "rpy_deg", "Pitch", 8, ACAL_PARAM_ROTATION, 1, ALL, hint_rot},
  [ACAL_P_W3] = {"rot_z", "gamma", "deg", ACAL_RAD2DEG, "rpy_deg", "Yaw", 9, ACAL_PARAM_ROTATION, 2, ALL, hint_rot},
  [ACAL_P_T1] = {"t_x", "t_x", "mm", 1, "t", "Tx", 10, ACAL_PARAM_TRANSLATION, 0, ALL, hint_t},
  [ACAL_P_T2] = {"t_y", "t_y", "mm", 1, "t", "Ty", 11, ACAL_PARAM_TRANSLATION, 1, ALL, hint_t},
  [ACAL_P_T3] = {"t_z", "t_z", "mm", 1, "t", "Tz", 12, ACAL_PARAM_TRANSLATION, 2, ALL, hint_t},
};

/* The solver's layout rests on these. */
_Static_assert(ACAL_NUM_GLOBAL <= 32, "globals are bits of a uint32_t mask");
_Static_assert((int)ACAL_NUM_GLOBAL - 2 <= (int)ACAL_CAN_RESULT_VALUES, "every global but k2, k3 has a paper-lens CAN result slot");
_Static_assert((int)ACAL_NUM_GLOBAL <= (int)ACAL_CAN_RESULT_SLOTS, "every global has a CAN result slot");
_Static_assert(ACAL_MODEL_LAST < 8, "models are bits of a uint8_t");

int acal_param_of_lens(int k, acal_lens lens) {
  if (k < 0 || k >= ACAL_NUM_GLOBAL) return 0;
  return (acal_params[k].models & ACAL_MODEL_BIT(acal_lens_full_model(lens))) != 0; /* nested: the largest holds them all */
}

int acal_param_is_lens(int k) {
  return k >= 0 && k < ACAL_NUM_CAMERA && !(acal_params[k].models & ACAL_MODEL_BIT(ACAL_MODEL_NONE));
}

const char *acal_param_unit(int k, acal_lens lens) {
  if (k < 0 || k >= ACAL_NUM_GLOBAL) return "?";
  return (unsigned)lens <= ACAL_LENS_LAST && acal_lenses[lens].lens_unit && acal_param_is_lens(k) ? acal_lenses[lens].lens_unit
                                                                                                 : acal_params[k].unit;
}

acal_real *acal_camera_param(acal_camera *c, int k) {
  return (acal_real *)(void *)((char *)c + acal_params[k].index);
}

acal_real acal_param_value(const acal_result *r, int k) {
  const acal_param_info *p = &acal_params[k];
  if (p->kind == ACAL_PARAM_ROTATION) return r->rpy[p->index];
  if (p->kind == ACAL_PARAM_TRANSLATION) return r->t_cg[p->index];
  return *(const acal_real *)(const void *)((const char *)&r->camera + p->index);
}

acal_real acal_param_sigma(const acal_result *r, int k) {
  const acal_param_info *p = &acal_params[k];
  if (p->kind == ACAL_PARAM_ROTATION) return r->sigma_rpy[p->index];
  if (p->kind == ACAL_PARAM_TRANSLATION) return r->sigma_t[p->index];
  return r->sigma_camera[k];
}

void acal_camera_restrict(acal_camera *c, acal_model model) {
  /* a change of lens model: the other model's coefficients mean nothing here */
  acal_lens lens = acal_model_lens(model);
  if (model != ACAL_MODEL_NONE && c->lens != (int)lens)
    for (int k = 0; k < ACAL_NUM_CAMERA; k++)
      if (acal_param_is_lens(k)) *acal_camera_param(c, k) = 0;
  if (model != ACAL_MODEL_NONE) c->lens = (int)lens;
  for (int k = 0; k < ACAL_NUM_CAMERA; k++)
    if (!(acal_params[k].models & ACAL_MODEL_BIT(model))) *acal_camera_param(c, k) = 0;
}

int acal_param_at_slot(int s) {
  if (s < 0) return -1;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
    if (acal_params[k].slot == s) return k;
  return -1;
}

uint32_t acal_model_mask(acal_model model) {
  if (!acal_model_name(model)) return 0;
  uint32_t mask = 0;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
    if (acal_params[k].models & ACAL_MODEL_BIT(model)) mask |= 1u << k;
  return mask;
}

const char *acal_param_name(int k) { return (k >= 0 && k < ACAL_NUM_GLOBAL) ? acal_params[k].name : "?"; }

const char *acal_param_motion_hint(int k) { return (k >= 0 && k < ACAL_NUM_GLOBAL) ? acal_params[k].hint : "?"; }
