/* SPDX-License-Identifier: Apache-2.0 */
/* Private: what the parts of the start from rotated stations share: the
 * driver (start_rotated.c), the two-view models (start_twoview.c), the
 * affine route (start_affine.c) and the hand-eye transform and points from
 * the camera motions (start_handeye.c). */
#ifndef ACAL_START_ROTATED_H
#define ACAL_START_ROTATED_H
#include "acal/calibrate.h"
#if ACAL_ROTATED_START

/* Points a station shares at least with the reference; values of the focal
 * length's coarse log grid. */
enum { MIN_COMMON = 8, COARSE = 60 };

/* The trial intrinsics: focal length and principal point, px. */
typedef struct { acal_real f, cx, cy; } intr;

/* xorshift32, the workspace's state (cheap on a 32-bit MCU) */
static inline int rng_below(acal_start_work *w, int n) {
  uint32_t x = w->rng;
  x ^= x << 13; x ^= x >> 17; x ^= x << 5;
  w->rng = x;
  return (int)(x % (uint32_t)n);
}

static inline int seen(const acal_problem *p, int j, int i) {
  size_t bit = (size_t)j * ACAL_MAX_POINTS + (size_t)i;
  return (p->seen[bit / 8] >> (bit % 8)) & 1;
}

static inline void ray(const intr *k, acal_real u, acal_real v, acal_real x[3]) {
  x[0] = (u - k->cx) / k->f; x[1] = (v - k->cy) / k->f; x[2] = 1;
}

/* start_twoview.c */
/* 3x3 SVD A = U diag(s) V^T, s descending, U and V proper rotations (s[2]
 * may come out negative). */
void acal_start_svd3(const acal_real A[9], acal_real U[9], acal_real s[3], acal_real V[9]);
/* The image-to-image model of the correspondences w->corr[w->ids[0..n)]
 * (planar: homography, else fundamental matrix) by RANSAC at threshold thr
 * px; returns the inlier count (w->inlier[] set, w->ids reordered), or -1. */
int acal_start_ransac(acal_start_work *w, int n, int planar, acal_real thr, acal_real Mdl[9]);
/* 1 if the correspondence of rays x1, x2 is in front of both cameras under
 * X2 = R X1 + t. */
int acal_start_in_front(const acal_real R[9], const acal_real t[3], const acal_real x1[3], const acal_real x2[3]);
/* The camera-motion candidates of s->model at the trial intrinsics, by
 * cheirality on s's samples: s->cand_*, s->ncand. */
void acal_start_candidates(const intr *k, acal_start_station *s);

/* start_handeye.c */
/* R with b_k ~ R a_k, least squares (Kabsch): 0, or -1 if undetermined. */
int acal_start_kabsch(const acal_real (*a)[3], const acal_real (*b)[3], int n, acal_real R[9]);
/* Angle between R_cg^T R_g R_cg and the camera rotation R_c. */
acal_real acal_start_hand_eye_misfit(const acal_real Rcg[9], const acal_real Rg[9], const acal_real Rc[9]);
/* A cost of the focal length K->f for acal_start_shrink_search(). */
typedef acal_real (*acal_start_cost)(const void *ctx, acal_start_work *w, const intr *K);
/* Three shrinking grids around the best (fb, cb) of a log grid of the given
 * step; K->f is left at the last value tried. */
void acal_start_shrink_search(acal_start_cost cost, const void *ctx, acal_start_work *w, intr *K, acal_real step,
                              acal_real *fb, acal_real *cb);
/* Steps 5 and 6: t_cg and the points from res->R_cg and the stations' chosen
 * candidates at K->f; cost (optional): the mean squared image residual. */
acal_status acal_start_t_and_points(const acal_problem *p, acal_start_work *w, const intr *K, int ref, acal_result *res,
                                    acal_real *cost);

/* start_affine.c */
/* The affine route's start at K->f from the rotations st[].affine_R and
 * R_cg; cost as acal_start_t_and_points(). */
acal_status acal_start_affine_finish(const acal_problem *p, acal_start_work *w, const intr *K, int ref, const acal_real Rcg[9],
                                     acal_result *res, acal_real *cost);
/* The affine route on [lo, hi]: its best start's image residual (R_HUGE
 * where it does not apply), R_cg, f and rms rotation misfit. */
acal_real acal_start_affine(const acal_problem *p, acal_start_work *w, intr K, acal_real lo, acal_real hi, int ref,
                            acal_result *res, acal_real Raff[9], acal_real *faff, acal_real *maff);

#endif
#endif
