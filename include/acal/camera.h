/* Camera model: measurement equations (8) with the distortion compensation
 * (9)-(10) of measured pixels, as corrected in the design notes.
 *
 *   x = u - u0, y = v - v0, k = fy/fx, r^2 = k^2 x^2 + y^2
 *   ubar = x (1 + k1 r^2) + p1 (3 x^2 + y^2/k^2) + 2 p2 x y
 *   vbar = y (1 + k1 r^2) + 2 p1 x y + p2 (k^2 x^2 + 3 y^2)
 *   ubar = fx Xc/Zc,  vbar = fy Yc/Zc                                (8)
 *
 * The residual lives in the compensated image, so the solver never iterates
 * an undistortion; acal_distort() inverts the map for simulators.
 */
#ifndef ACAL_CAMERA_H
#define ACAL_CAMERA_H

#include "acal/config.h"

typedef struct acal_camera {
  acal_real u0, v0;  /* image centre, px */
  acal_real fx, fy;  /* effective focal lengths, px */
  acal_real k1;      /* radial, px^-2 */
  acal_real p1, p2;  /* tangential, px^-1 */
} acal_camera;

/* Distortion models as parameter masks. */
typedef enum acal_model {
  ACAL_MODEL_NONE = 0,   /* k1 = p1 = p2 = 0 */
  ACAL_MODEL_RADIAL = 1, /* k1 */
  ACAL_MODEL_FULL = 2    /* k1 p1 p2 ("radial+tangential") */
} acal_model;

/* Index of each global parameter in Jacobians, covariances and masks; what
 * each one is (name, unit, JSON key, CAN slot, models) is in acal_params[]
 * (acal/params.h).  The camera and lens parameters come first, as fields of
 * acal_camera; the rotation entries are a body-frame increment w of R_cg
 * (R_cg exp([w]x)), which has no gimbal lock; sigmas are reported in
 * roll-pitch-yaw. */
enum {
  ACAL_P_U0, ACAL_P_V0, ACAL_P_FX, ACAL_P_FY, ACAL_P_K1, ACAL_P_P1, ACAL_P_P2,
  ACAL_NUM_CAMERA, /* camera and lens parameters: ACAL_P_U0 .. ACAL_NUM_CAMERA - 1 */
  ACAL_P_W1 = ACAL_NUM_CAMERA, ACAL_P_W2, ACAL_P_W3, ACAL_P_T1, ACAL_P_T2, ACAL_P_T3,
  ACAL_NUM_GLOBAL  /* camera, lens and hand-eye parameters */
};

/* Bit mask over ACAL_P_* of the parameters a model estimates. */
uint32_t acal_model_mask(acal_model model);
/* "none", "radial", "radial+tangential"; NULL for an invalid model. */
const char *acal_model_name(acal_model model);

/* Compensate a measured pixel, eqs. (9)-(10).  J (2 x ACAL_NUM_CAMERA,
 * row-major, optional) receives d(ubar, vbar)/d(u0, v0, fx, fy, k1, p1, p2),
 * columns ACAL_P_*. */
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

/* Residual r = (ubar - fx Xc/Zc, vbar - fy Yc/Zc) of one observation and,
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
