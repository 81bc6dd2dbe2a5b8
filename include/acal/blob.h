/* SPDX-License-Identifier: Apache-2.0 */
/* Feature extraction and tracking (paper Sec. IV-C): dark blobs on a light
 * background, found by a threshold adapted to local statistics, labelled as
 * run-length connected components, checked by an ellipse fit to their
 * sub-pixel edge points, and located to sub-pixel accuracy.  Tracking
 * re-detects each point in a region of interest around its prediction.
 *
 * Memory: no pixel-sized buffer.  Local statistics are integral images over
 * tiles of ACAL_BLOB_TILE x ACAL_BLOB_TILE pixels; components are runs.  The
 * caller owns the acal_detect_work and acal_tracker structs, sized by the
 * ACAL_MAX_FRAME_*, ACAL_MAX_RUNS, ACAL_MAX_EDGE and ACAL_MAX_TRACKS limits of
 * acal/config.h, and initialises them with ACAL_ABI, which checks that the
 * caller was built with the library's limits.
 */
#ifndef ACAL_BLOB_H
#define ACAL_BLOB_H

#include "acal/config.h"
#include "acal/status.h"
#include "acal/camera.h"

#define ACAL_BLOB_TILE 8
#define ACAL_BLOB_TILES_X ((ACAL_MAX_FRAME_WIDTH + ACAL_BLOB_TILE - 1) / ACAL_BLOB_TILE)
#define ACAL_BLOB_TILES_Y ((ACAL_MAX_FRAME_HEIGHT + ACAL_BLOB_TILE - 1) / ACAL_BLOB_TILE)

/* An 8-bit grayscale frame (or a view into one): pixel (x, y) is
 * px[y * stride + x].  Image coordinates of results are those of the view
 * plus (origin_x, origin_y), so a region of interest reports frame pixels. */
typedef struct acal_frame {
  const uint8_t *px;
  int width, height, stride;
  int origin_x, origin_y;
} acal_frame;

typedef enum acal_centre_method {
  ACAL_CENTRE_WEIGHTED = 0, /* grey-level weighted centroid (default) */
  ACAL_CENTRE_BINARY,       /* centre of gravity of the binarised blob */
  ACAL_CENTRE_ELLIPSE       /* centre of the ellipse fitted to the edge */
} acal_centre_method;

typedef struct acal_detect_options {
  int window_px;            /* local-statistics window (default 64) */
  acal_real k_sigma;        /* dark: below local mean - max(k sigma, min_contrast/2) (default 0.5) */
  acal_real min_contrast;   /* background - blob level, DN (default 20) */
  acal_real min_area;       /* px (default 12) */
  acal_real max_area;       /* px (default 20000) */
  acal_real max_axis_ratio; /* major / minor semi-axis (default 4) */
  acal_real min_fill;       /* area / ellipse area (default 0.85) */
  acal_real max_fit_rms;    /* rms edge distance from the ellipse, px (default 0.3) */
  acal_centre_method centre;
} acal_detect_options;

typedef struct acal_blob {
  acal_real u, v;           /* centre by the chosen method, px */
  acal_real u_bin, v_bin;   /* binarised centroid */
  acal_real u_ell, v_ell;   /* ellipse centre */
  acal_real ell[3];         /* centred ellipse: ell0 x^2 + ell1 x y + ell2 y^2 = 1, px */
  acal_real a, b, angle;    /* semi-axes (a >= b), px; major-axis angle, rad */
  acal_real area;           /* pixels darker than mid-level */
  acal_real fit_rms;        /* rms edge distance from the ellipse, px */
  acal_real contrast;       /* background minus blob level, DN */
  int x0, y0, x1, y1;       /* bounding box, frame pixels, inclusive */
} acal_blob;

/* Why candidates were dropped in one call. */
typedef struct acal_detect_stats {
  int components;           /* connected dark components */
  int border, area, contrast, shape, fit; /* rejected by each test */
  int accepted;             /* valid blobs found (may exceed those returned) */
  int truncated;            /* 1 if the run table filled: rows below were not seen */
} acal_detect_stats;

typedef struct acal_run { uint16_t y, x0, x1, pad; int32_t parent; } acal_run;

typedef struct acal_detect_work {
  uint32_t abi;             /* ACAL_ABI of the caller (acal_detect_work_init), checked; first, at the same offset for any limits */
  uint32_t isum[(ACAL_BLOB_TILES_X + 1) * (ACAL_BLOB_TILES_Y + 1)];
  uint64_t isq[(ACAL_BLOB_TILES_X + 1) * (ACAL_BLOB_TILES_Y + 1)];
  uint8_t thr[ACAL_BLOB_TILES_X * ACAL_BLOB_TILES_Y];
  acal_run run[ACAL_MAX_RUNS];
  uint16_t bx0[ACAL_MAX_RUNS], by0[ACAL_MAX_RUNS], bx1[ACAL_MAX_RUNS], by1[ACAL_MAX_RUNS];
  acal_real edge[ACAL_MAX_EDGE][2];
} acal_detect_work;

void acal_detect_options_default(acal_detect_options *o);
/* Make w usable by acal_detect() and acal_tracker_update(): call as
 * acal_detect_work_init(w, ACAL_ABI), once (the work holds no state between
 * calls).  ACAL_ERR_ABI_MISMATCH, and w untouched, if the caller was built with
 * other limits or scalar type than the library (its struct has another size);
 * ACAL_ERR_ARGUMENT for NULL. */
acal_status acal_detect_work_init(acal_detect_work *w, uint32_t abi);

/* Find dark blobs in f.  Writes at most max_blobs to blobs, in raster order
 * of their top rows, and their count to *n; stats (optional) says what was
 * dropped.  Returns ACAL_OK; ACAL_ERR_ABI_MISMATCH if w was not initialised
 * by acal_detect_work_init(); ACAL_ERR_FRAME for a NULL, empty or mis-strided
 * frame; ACAL_ERR_LIMIT if it exceeds ACAL_MAX_FRAME_*; ACAL_ERR_NO_CONTRAST
 * for a frame without min_contrast between its darkest and lightest pixel
 * (black, saturated, lens cap); ACAL_ERR_BLOB_LIMIT if the run table or blobs
 * filled (the blobs returned are valid, those beyond are missing). */
acal_status acal_detect(const acal_frame *f, const acal_detect_options *o, acal_detect_work *w,
                        acal_blob *blobs, int max_blobs, int *n, acal_detect_stats *stats);

/* The centroid of a projected disc is the centre of its image ellipse, which
 * is not the image of the disc's centre under perspective.  Given the disc's
 * plane normal n in the camera frame (any length, pointing either way) and
 * the intrinsics, the image of the centre is the pole of the plane's vanishing
 * line l = K^-T n with respect to the ellipse; (du, dv) is that pole minus the
 * ellipse centre, to be added to the measured centre.  Lens distortion is
 * neglected (it changes the offset by the relative distortion, ~1%). */
acal_status acal_blob_perspective_offset(const acal_blob *b, const acal_camera *cam, const acal_real n[3],
                                         acal_real *du, acal_real *dv);

/* ---- tracking ---- */
typedef enum acal_track_state {
  ACAL_TRACK_OK = 0,        /* found this frame */
  ACAL_TRACK_LOST,          /* no candidate in the gate */
  ACAL_TRACK_AMBIGUOUS      /* two or more candidates in the gate: not guessed */
} acal_track_state;

typedef struct acal_track {
  acal_blob blob;           /* last blob found */
  acal_real du, dv;         /* last frame-to-frame motion, px (constant-velocity prediction) */
  acal_track_state state;
  int frames_lost;
} acal_track;

typedef struct acal_tracker {
  uint32_t abi;             /* ACAL_ABI of the caller (acal_tracker_init), checked; first */
  acal_detect_options opt;
  acal_real gate_px;        /* a candidate must lie this close to the prediction (default 10) */
  int num_tracks;
  acal_track track[ACAL_MAX_TRACKS];
} acal_tracker;

/* No tracks, the options o (NULL: the defaults).  Call as
 * acal_tracker_init(t, o, ACAL_ABI); ACAL_ERR_ABI_MISMATCH, and t untouched,
 * if the caller was built with other limits than the library.  The other
 * tracker calls return ACAL_ERR_ABI_MISMATCH for a tracker not initialised. */
acal_status acal_tracker_init(acal_tracker *t, const acal_detect_options *o, uint32_t abi);
/* Start a track at blob b; its id (0, 1, ...) is written to *id. */
acal_status acal_tracker_add(acal_tracker *t, const acal_blob *b, int *id);
/* Re-detect every track in f.  pred (optional, num_tracks x 2) gives each
 * point's predicted position, e.g. acal_project() with the current
 * calibration and the robot's motion; an entry with a NaN u falls back to
 * the track's own constant-velocity prediction; one whose region of
 * interest misses the frame, however far, loses the track.  Lost and
 * ambiguous tracks keep their last blob.  ACAL_ERR_ARGUMENT for a gate_px
 * that is not positive and finite; otherwise the first error of acal_detect
 * other than ACAL_ERR_BLOB_LIMIT (which makes the track ambiguous). */
acal_status acal_tracker_update(acal_tracker *t, const acal_frame *f, const acal_real (*pred)[2], acal_detect_work *w);
/* Find every track again among nb blobs of a full-frame detection, when the
 * points moved far but together and nothing predicts where: one frame per
 * station of a robot motion before any calibration.  ref (num_tracks x 2)
 * holds the tracks' positions in a reference frame (station 0; NaN: not
 * sought).  The image shift that puts the most ref[i] + shift within gate_px
 * of exactly one blob is tried from every (track, blob) pair and refined to
 * their mean; each track then takes its blob (OK), or is LOST (none) or
 * AMBIGUOUS (two or more, or a blob another track took).  If a shift more than
 * gate_px away explains as many tracks, all are AMBIGUOUS: the constellation
 * alone cannot tell.  The constellation may change its shape by up to
 * gate_px (rotation, depth, an extrapolation's error), and gate_px must stay
 * below half the closest spacing of the points in the image: a larger gate
 * sees two candidates, or a wrong shift.  The shifts are proposed by up to
 * ACAL_RELOCATE_TRACKS tracks, so the cost is at most
 * ACAL_RELOCATE_TRACKS nb^2 num_tracks distance tests. */
acal_status acal_tracker_relocate(acal_tracker *t, const acal_blob *blobs, int nb, const acal_real (*ref)[2]);

#endif
