/* SPDX-License-Identifier: Apache-2.0 */
/* Camera model: measurement equations (8) with the distortion compensation
 * (9)-(10) of measured pixels, as corrected in the design notes.
 *
 *   x = u - u0, y = v - v0, k = fy/fx, r^2 = k^2 x^2 + y^2
 *   ubar = x (1 + k1 r^2) + p1 (3 x^2 + y^2/k^2) + 2 p2 x y
 *   vbar = y (1 + k1 r^2) + 2 p1 x y + p2 (k^2 x^2 + 3 y^2)
 *   ubar = fx Xc/Zc,  vbar = fy Yc/Zc                                (8)
 *
 * The paper forms the residual in the compensated image, so its solver never
 * iterates a distortion; acal_distort() inverts the map.  By default
 * (acal_camera.residual) the residual is formed in the measured image
 * instead, with acal_distort(), see acal_residual_space.
 *
 * OpenCV's lens (ACAL_LENS_OPENCV, the acal_model ACAL_MODEL_CV_*) instead
 * distorts the ideal normalized image (xn, yn) = (Xc/Zc, Yc/Zc):
 *
 *   r^2 = xn^2 + yn^2, a = 1 + k1 r^2 + k2 r^4 + k3 r^6
 *   xd = xn a + 2 p1 xn yn + p2 (r^2 + 2 xn^2)
 *   yd = yn a + p1 (r^2 + 2 yn^2) + 2 p2 xn yn
 *   u = fx xd + u0,  v = fy yd + v0
 *
 * and its residual is projected minus measured, in pixels.  k1 p1 p2 then
 * are OpenCV's dimensionless coefficients, not the paper's.
 */
#ifndef ACAL_CAMERA_H
#define ACAL_CAMERA_H

#include "acal/config.h"

typedef struct acal_camera {
  acal_real u0, v0;  /* image centre, px */
  acal_real fx, fy;  /* effective focal lengths, px */
  acal_real k1;      /* radial, px^-2 */
  acal_real p1, p2;  /* tangential, px^-1 */
  /* OpenCV's lens only: the r^4 and r^6 radial terms (dimensionless) */
  acal_real k2, k3;
  int lens;          /* acal_lens: ACAL_LENS_PAPER (0) or ACAL_LENS_OPENCV */
  int residual;      /* acal_residual_space of the paper's lens: where residuals are formed */
} acal_camera;

/* Where the residual of the paper's lens is formed (acal_camera.residual;
 * OpenCV's lens always forms it in the measured image).
 *   IMAGE: r = distort(project(X)) - (u, v), in measured pixels: the
 *     maximum-likelihood residual for pixel noise.
 *   COMPENSATED: r = compensate(u, v) - project(X), eqs. (9)-(10), as in
 *     the paper: no distortion is iterated, but the noise enters scaled by
 *     d compensate / d(u, v), which depends on k1 p1 p2 u0 v0 fy/fx, and the
 *     estimator can shrink the cost by choosing them (a bias of order
 *     sigma^2, docs/algorithm.md). */
typedef enum acal_residual_space {
  ACAL_RESIDUAL_IMAGE = 0,      /* the default (a zeroed camera) */
  ACAL_RESIDUAL_COMPENSATED = 1 /* the paper's */
} acal_residual_space;
#define ACAL_RESIDUAL_LAST ACAL_RESIDUAL_COMPENSATED

/* The lens model of acal_camera.lens. */
typedef enum acal_lens {
  ACAL_LENS_PAPER = 0,  /* eqs. (9)-(10): compensates measured pixels */
  ACAL_LENS_OPENCV = 1  /* OpenCV's k1 k2 p1 p2 k3: distorts ideal points */
} acal_lens;

/* Distortion models as parameter masks. */
typedef enum acal_model {
  ACAL_MODEL_NONE = 0,   /* k1 = p1 = p2 = 0 */
  ACAL_MODEL_RADIAL = 1, /* k1 */
  ACAL_MODEL_FULL = 2,   /* k1 p1 p2 ("radial+tangential") */
  /* OpenCV's lens, nested: */
  ACAL_MODEL_CV_K1 = 3,  /* k1 */
  ACAL_MODEL_CV_K2 = 4,  /* k1 k2 */
  ACAL_MODEL_CV_P = 5,   /* k1 k2 p1 p2 */
  ACAL_MODEL_CV_K3 = 6   /* k1 k2 p1 p2 k3 (OpenCV's default 5 coefficients) */
} acal_model;
#define ACAL_MODEL_LAST ACAL_MODEL_CV_K3

#define ACAL_LENS_LAST ACAL_LENS_OPENCV
#define ACAL_LENS_MAX_MODELS 5

/* What a lens family is (acal_lenses[lens], lib/lens.c): a new family is a
 * new acal_lens, its models and one entry here. */
typedef struct acal_lens_info {
  const char *name;            /* acal_lens_name(): "paper", "opencv" */
  int num_models;
  /* nested, ACAL_MODEL_NONE first and the largest last: the order the
   * identification calibrates them in */
  acal_model models[ACAL_LENS_MAX_MODELS];
  /* the CAN start command's model codes 1-3 (0 is auto, docs/can-protocol.md) */
  acal_model can_models[3];
  /* acal_lens_pixel(): the pixel imaging the ideal point (ubar, vbar), from
   * the principal point; 0, or -1 if the distortion does not invert */
  int (*pixel)(const acal_camera *cam, acal_real ubar, acal_real vbar, acal_real *u, acal_real *v);
  const char *lens_unit;       /* of its lens coefficients; NULL: each one's (acal_params[].unit) */
  uint8_t can_result_frames;   /* of its CAN result (acal_can_result_frames()) */
} acal_lens_info;
extern const acal_lens_info acal_lenses[ACAL_LENS_LAST + 1];

/* The lens of a model: ACAL_LENS_OPENCV for ACAL_MODEL_CV_*, else
 * ACAL_LENS_PAPER (ACAL_MODEL_NONE is both). */
acal_lens acal_model_lens(acal_model model);
/* "paper", "opencv"; NULL for an invalid lens. */
const char *acal_lens_name(acal_lens lens);
/* The lens named name (acal_lens_name()): 0, or -1. */
int acal_lens_parse(const char *name, acal_lens *out);
/* The lens's largest model (what "full" means for it): ACAL_MODEL_FULL,
 * ACAL_MODEL_CV_K3. */
acal_model acal_lens_full_model(acal_lens lens);

/* Index of each global parameter in Jacobians, covariances and masks; what
 * each one is (name, unit, JSON key, CAN slot, models) is in acal_params[]
 * (acal/params.h).  The camera and lens parameters come first, as fields of
 * acal_camera; the rotation entries are a body-frame increment w of R_cg
 * (R_cg exp([w]x)), which has no gimbal lock; sigmas are reported in
 * roll-pitch-yaw. */
enum {
  ACAL_P_U0, ACAL_P_V0, ACAL_P_FX, ACAL_P_FY, ACAL_P_K1, ACAL_P_P1, ACAL_P_P2, ACAL_P_K2, ACAL_P_K3,
  ACAL_NUM_CAMERA, /* camera and lens parameters: ACAL_P_U0 .. ACAL_NUM_CAMERA - 1 */
  ACAL_P_W1 = ACAL_NUM_CAMERA, ACAL_P_W2, ACAL_P_W3, ACAL_P_T1, ACAL_P_T2, ACAL_P_T3,
  ACAL_NUM_GLOBAL  /* camera, lens and hand-eye parameters */
};

/* Bit mask over ACAL_P_* of the parameters a model estimates. */
uint32_t acal_model_mask(acal_model model);
/* "none", "radial", "radial+tangential", "opencv-k1", "opencv-k1k2",
 * "opencv-k1k2p1p2", "opencv"; NULL for an invalid model. */
const char *acal_model_name(acal_model model);
/* The short name users type, or NULL: "full" (radial+tangential), "k1",
 * "k1k2", "k1k2p1p2" (OpenCV's). */
const char *acal_model_alias(acal_model model);
/* The model of lens named name: its acal_model_name(), its alias, or "full"
 * (the lens's largest model; "none" belongs to every lens).  0, or -1 for a
 * name that is not one of the lens's models (acal_model_lens() of another
 * lens's model tells which lens a name needs). */
int acal_model_parse(const char *name, acal_lens lens, acal_model *out);

/* Compensate a measured pixel, eqs. (9)-(10) (the paper's lens; k2, k3 and
 * lens are ignored).  J (2 x ACAL_NUM_CAMERA, row-major, optional) receives
 * d(ubar, vbar)/d(u0, v0, fx, fy, k1, p1, p2), columns ACAL_P_* (K2, K3 zero). */
void acal_compensate(const acal_camera *cam, acal_real u, acal_real v,
                     acal_real *ubar, acal_real *vbar, acal_real J[2 * ACAL_NUM_CAMERA]);

/* Invert the compensation: the measured pixel whose compensation is
 * (ubar, vbar).  Newton iteration; returns 0, or -1 if it did not converge. */
int acal_distort(const acal_camera *cam, acal_real ubar, acal_real vbar,
                 acal_real *u, acal_real *v);

/* Station j seen from station 0, eq. (7): X_cj = W X_c0 + b with
 * W = R_cg^T R_g0j R_cg, b = R_cg^T (R_g0j - I) t_cg + R_cg^T t_g0j, and
 * C = R_cg^T (R_g0j - I) = db/dt_cg. */
typedef struct acal_station_frame {
  acal_real W[9], b[3], C[9];
} acal_station_frame;

void acal_station_frame_make(const acal_real Rcg[9], const acal_real tcg[3],
                             const acal_real Rg[9], const acal_real tg[3],
                             acal_station_frame *f);

/* The frame of the station where the flange is at (R_bg, t_bg), station 0
 * being at (R_bg0, t_bg0): acal_motion_from_poses() then
 * acal_station_frame_make(). */
void acal_station_frame_at(const acal_real Rcg[9], const acal_real tcg[3], const acal_real R_bg0[9],
                           const acal_real t_bg0[3], const acal_real R_bg[9], const acal_real t_bg[3],
                           acal_station_frame *f);

/* For loops over observations: remake f only when the station changes
 * (*last holds the station f was made for; start with -1). */
static inline void acal_station_frame_update(const acal_real Rcg[9], const acal_real tcg[3], const acal_real Rg[9],
                                             const acal_real tg[3], int station, int *last, acal_station_frame *f) {
  if (station != *last) {
    acal_station_frame_make(Rcg, tcg, Rg, tg, f);
    *last = station;
  }
}

/* Ideal (compensated) image of X_c0 at a station: returns 0, or -1 if the point
 * is not in front of the camera (Zc <= 0). */
int acal_project(const acal_camera *cam, const acal_station_frame *f,
                 const acal_real X[3], acal_real *ubar, acal_real *vbar);

/* The pixel at which the camera's lens (cam->lens) images the ideal
 * (compensated) point (ubar, vbar), from the principal point: the paper's
 * lens by acal_distort(), OpenCV's by acal_opencv_distort().  0, or -1 if
 * the paper's distortion does not invert. */
int acal_lens_pixel(const acal_camera *cam, acal_real ubar, acal_real vbar, acal_real *u, acal_real *v);

/* The pixel at which the camera, with its lens (cam->lens), sees X_c0 at a
 * station: returns 0, or -1 if Zc <= 0 or the paper's distortion does not
 * invert (acal_distort). */
int acal_project_pixel(const acal_camera *cam, const acal_station_frame *f,
                       const acal_real X[3], acal_real *u, acal_real *v);

/* OpenCV's distortion of an ideal normalized point (xn, yn) to (xd, yd);
 * D (2x2 row-major, optional) receives d(xd, yd)/d(xn, yn). */
void acal_opencv_distort(const acal_camera *cam, acal_real xn, acal_real yn,
                         acal_real *xd, acal_real *yd, acal_real D[4]);

/* Residual of one observation: with the paper's lens r = distort(fx Xc/Zc,
 * fy Yc/Zc) - (u, v) (cam->residual ACAL_RESIDUAL_IMAGE; -1 also if the
 * distortion does not invert) or r = (ubar - fx Xc/Zc, vbar - fy Yc/Zc)
 * (ACAL_RESIDUAL_COMPENSATED); with OpenCV's, r = projected - (u, v); and,
 * optionally, its Jacobians: Jg (2 x ACAL_NUM_GLOBAL, row-major, columns
 * ACAL_P_*) and Jx (2x3, d r / d X_c0).  Returns -1 if Zc <= 0. */
int acal_residual(const acal_camera *cam, const acal_station_frame *f,
                  const acal_real X[3], acal_real u, acal_real v, acal_real r[2],
                  acal_real Jg[2 * ACAL_NUM_GLOBAL], acal_real Jx[6]);

/* The camera's derived constants (k = fy/fx and the like), so that many
 * residuals of one camera cost no divisions but one each. */
typedef struct acal_camera_consts {
  acal_real k, k2, ik2, ik3, kfx, kfy;
} acal_camera_consts;
void acal_camera_consts_make(const acal_camera *cam, acal_camera_consts *q);
/* acal_residual() with the constants made beforehand. */
int acal_residual_consts(const acal_camera *cam, const acal_camera_consts *q, const acal_station_frame *f,
                         const acal_real X[3], acal_real u, acal_real v, acal_real r[2],
                         acal_real Jg[2 * ACAL_NUM_GLOBAL], acal_real Jx[6]);

#endif
