/* SPDX-License-Identifier: Apache-2.0 */
/* The whole calibration (acal_calibrate()): the start (closed form, Sec. II;
 * from rotated stations; or a guess), the refinement with an optional robust
 * loss and outlier rejection, the covariances and the report of weak
 * parameters; and the defaults of its options. */
#include "acal/stages.h"
#include "acal/geometry.h"
#include "acal_math.h"
#include "reliability.h"
#include "start.h"
#include "target.h"
#include <string.h>

void acal_options_default(acal_options *o) {
  o->model = ACAL_MODEL_FULL;
  o->translation_max_deg = R_C(0.05);
  o->coplanar_ratio = R_C(0.02);
#if ACAL_REAL_IS_FLOAT
  o->min_eig_ratio = R_C(1e-4);
  o->gradient_tolerance = R_C(1e-5);
#else
  o->min_eig_ratio = R_C(1e-6);
  o->gradient_tolerance = R_C(1e-10);
#endif
  o->step_sigma_tolerance = R_C(0.01);
  o->max_iterations = 50;
  o->initial_lambda = R_C(1e-6);
  o->max_inflation = R_C(1e4);
  o->max_condition = 0;
  o->loss = ACAL_LOSS_NONE;
  o->loss_width = 0;
  o->reject_outliers = 0;
  o->w_critical = R_C(3.29);
  o->max_sigma_px = 2;
  o->station_robust_sigma = 0;
  o->f_test = 0;
  o->skip_refinement = 0;
  o->start = ACAL_START_AUTO;
  o->focal_hint_px = 0;
  o->residual = ACAL_RESIDUAL_IMAGE;
  memset(&o->guess_camera, 0, sizeof o->guess_camera);
  acal_mat3_identity(o->guess_R_cg);
  o->guess_t_cg[0] = o->guess_t_cg[1] = o->guess_t_cg[2] = 0;
#if ACAL_MAX_TARGETS
  o->target_scale_free = 0;
  o->decoupled = 0;
#endif
}

const char *acal_stop_name(acal_stop s) {
  switch (s) {
    case ACAL_STOP_NONE: return "none";
    case ACAL_STOP_SMALL_STEP: return "small step";
    case ACAL_STOP_GRADIENT: return "small gradient";
    case ACAL_STOP_ZERO_COST: return "zero residual";
    case ACAL_STOP_NO_PROGRESS: return "no progress";
    case ACAL_STOP_MAX_ITERATIONS: return "maximum iterations";
  }
  return "?";
}

/* The robust loss of the options, its width in sigmas by default 1.345
 * (Huber) or 2.385 (Cauchy): 95% efficiency at the normal distribution. */
static void set_loss(acal_workspace *ws, const acal_options *o) {
  ws->loss = o->loss;
  ws->loss_width = o->loss_width > 0 ? o->loss_width : (o->loss == ACAL_LOSS_HUBER ? R_C(1.345) : R_C(2.385));
}

/* The closed-form start's failures that say its conditions (Lemma 1, a
 * compound motion with usable rotation axes) do not hold for the recording,
 * as opposed to data that fit no camera (a mirrored perspective matrix, a
 * point behind the camera), which no other start would mend. */
#if ACAL_ROTATED_START
static int closed_form_inapplicable(acal_status st) { /* the codes 13..18 but MIRRORED */
  return (unsigned)(st - ACAL_ERR_FEW_TRANSLATIONS) <= (unsigned)(ACAL_ERR_ROTATION_AXES - ACAL_ERR_FEW_TRANSLATIONS) &&
         st != ACAL_ERR_MIRRORED;
}
#endif

acal_status acal_calibrate(const acal_problem *p, const acal_options *o,
                           acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res) return ACAL_ERR_ARGUMENT;
  if (p->abi != ACAL_ABI) return ACAL_ERR_ABI_MISMATCH;
  if ((unsigned)o->loss > (unsigned)ACAL_LOSS_CAUCHY || !(o->loss_width >= 0) || !(o->w_critical > 0))
    return ACAL_ERR_ARGUMENT;
  if ((unsigned)o->start > (unsigned)ACAL_START_LAST) return ACAL_ERR_ARGUMENT;
  if ((unsigned)o->residual > (unsigned)ACAL_RESIDUAL_LAST) return ACAL_ERR_ARGUMENT;
  acal_status st;
#if ACAL_MAX_TARGETS
  /* a target seen at 3 stations: its own start first (any motions), the
   * free-point starts if it fails */
  int views = 0;
  const int target_first = o->start == ACAL_START_AUTO && acal_start_target_choice(p, &views) >= 0 && views >= 3;
  if (o->decoupled) { /* the target's views give the estimate itself, no refinement */
    st = acal_start_target(p, o, ws, res);
    /* the points' and targets' sigmas Gauss-Markov, the globals' by the
     * jackknife over the stations, whichever sigma the options ask for */
    if (st == ACAL_OK) st = acal_covariance(p, ws, res);
    if (st == ACAL_OK) st = acal_start_target_jackknife(p, o, ws, res);
    if (st == ACAL_OK) acal_assess(p, o, res);
    res->summary.status = st;
    return st;
  }
  acal_status st_target = ACAL_OK;
  if (o->start == ACAL_START_TARGET || target_first) st_target = acal_start_target(p, o, ws, res);
  if (o->start == ACAL_START_TARGET || (target_first && st_target == ACAL_OK)) st = st_target;
  else
#endif
  {
#if ACAL_MAX_TARGETS
    res->num_targets = 0; /* the free-point starts work with free points */
#endif
    if (o->start == ACAL_START_GUESS) st = acal_start_guess(p, o, ws, res);
    else if (o->start == ACAL_START_ROTATED) st = acal_start_rotated(p, o, ws, res);
    else if (o->start == ACAL_START_TARGET) st = ACAL_ERR_NOT_BUILT; /* here only without targets */
    else {
      st = acal_initial_estimate(p, o, ws, res);
#if ACAL_ROTATED_START /* else no other start to fall back to: the closed form's reason */
      if (o->start == ACAL_START_AUTO && closed_form_inapplicable(st)) {
        /* the closed form's conditions fail for every group of translations:
         * the start from rotated stations, unless it does not apply either
         * (then the closed form's reason, which names the motion to add) */
        acal_status sr = acal_start_rotated(p, o, ws, res);
        if (sr != ACAL_ERR_START_FEW_COMMON_POINTS) st = sr;
      }
#endif
    }
#if ACAL_MAX_TARGETS
    /* the free-point starts failed too: the target start's reason and
     * figures (made again: no second summary on the firmware's stack) */
    if (st != ACAL_OK && target_first) st = acal_start_target(p, o, ws, res);
#endif
  }
#if ACAL_ROTATED_START /* without it the closed form has counted them, but for a guess */
  /* the recording's stations as the closed form sees them, whichever start ran */
  if (o->start != ACAL_START_CLOSED_FORM) acal_start_count_stations(p, o, ws, &res->summary);
#endif
#if ACAL_MAX_TARGETS
  /* the targets' poses fitted to the start's points; from here on their
   * points move with them */
  if (st == ACAL_OK && p->num_targets > 0 && res->summary.start_used != ACAL_START_TARGET)
    st = acal_target_fit(p, res, o->target_scale_free);
#endif
  res->camera.residual = o->residual; /* the starts' own refinements are starts only */
  int pre_iterations = 0;
  if (st == ACAL_OK && !o->skip_refinement && o->residual == ACAL_RESIDUAL_IMAGE && o->model != ACAL_MODEL_NONE &&
      acal_model_lens(o->model) == ACAL_LENS_PAPER) { /* where the two residuals differ */
    /* the compensated residual first: from a start far off (the rotated
     * start's focal length can be), it converges where the measured-pixel
     * one, with its Newton-inverted distortion, may wander off; the image
     * refinement then moves by O(sigma^2) in an iteration or two */
    acal_options oc = *o;
    oc.residual = ACAL_RESIDUAL_COMPENSATED;
    if (o->loss != ACAL_LOSS_NONE) {
      set_loss(ws, o);
      res->camera.residual = ACAL_RESIDUAL_COMPENSATED;
      ws->loss_sigma = acal_robust_sigma(p, ws, res);
    }
    st = acal_refine(p, &oc, ws, res);
    res->camera.residual = o->residual;
    pre_iterations = res->summary.iterations;
  }
  if (st == ACAL_OK && !o->skip_refinement) {
    if (o->loss != ACAL_LOSS_NONE) {
      /* M-estimate: robust sigma from the residuals, refine, twice (the
       * start's residuals overstate sigma) */
      set_loss(ws, o);
      for (int round = 0; round < 2 && st == ACAL_OK; round++) {
        ws->loss_sigma = acal_robust_sigma(p, ws, res);
        st = acal_refine(p, o, ws, res);
      }
    }
    if (st == ACAL_OK && o->reject_outliers) {
      /* data snooping on least-squares solutions until nothing is significant */
      ws->loss = ACAL_LOSS_NONE;
      for (int round = 0; round < 50 && st == ACAL_OK; round++) {
        st = acal_refine(p, o, ws, res);
        if (st == ACAL_OK) st = acal_covariance(p, ws, res);
        if (st == ACAL_OK && acal_snoop(p, ws, res, o->w_critical) == 0) break;
      }
    } else if (st == ACAL_OK && o->loss == ACAL_LOSS_NONE) {
      st = acal_refine(p, o, ws, res);
#if ACAL_REAL_IS_FLOAT
      /* float: the refinement can stop on a short damped step whose predicted
       * decrease is below the cost resolution, short of the optimum (up to a
       * sigma of v0 on the rotated cell, 2e-3 of the cost); once more from
       * there with the initial damping, which takes the Gauss-Newton step */
      if (st == ACAL_OK && res->summary.stop == ACAL_STOP_SMALL_STEP && res->summary.iterations < o->max_iterations) {
        acal_options again = *o;
        acal_real c0 = res->summary.initial_cost;
        int it = res->summary.iterations;
        again.max_iterations = o->max_iterations - it;
        st = acal_refine(p, &again, ws, res);
        res->summary.initial_cost = c0;
        res->summary.iterations += it;
      }
#endif
    }
  }
  res->summary.iterations += pre_iterations;
  if (st == ACAL_OK) st = acal_covariance(p, ws, res);
  /* direct calls: a call through the chosen function's address made GCC
   * reference _GLOBAL_OFFSET_TABLE_ (tests/test_noheap.sh) */
  if (st == ACAL_OK && o->station_robust_sigma == ACAL_SIGMA_ROBOT_NOISE) st = acal_covariance_robot_noise(p, ws, res);
  else if (st == ACAL_OK && o->station_robust_sigma) st = acal_covariance_station_robust(p, ws, res);
  res->summary.rejected = ws->num_rejected;
  if (st == ACAL_OK) {
    acal_assess(p, o, res);
    if (o->max_condition > 0 && !(res->summary.condition <= o->max_condition)) st = ACAL_ERR_ILL_CONDITIONED;
  }
  res->summary.status = st;
  return st;
}
