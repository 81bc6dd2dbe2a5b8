/* SPDX-License-Identifier: Apache-2.0 */
/* The start from a guess (acal_options.guess_camera, guess_R_cg,
 * guess_t_cg): the points triangulated with the guessed camera and
 * hand-eye transform; built in every configuration. */
#include "acal/stages.h"
#include "acal/geometry.h"
#include "acal_math.h"
#include "start.h"
#include <string.h>

acal_status acal_start_guess(const acal_problem *p, const acal_options *o, acal_workspace *ws, acal_result *res) {
  if (!p || !o || !ws || !res || !p->finished || !acal_model_name(o->model)) return ACAL_ERR_ARGUMENT;
  const acal_camera *g = &o->guess_camera;
  if (!(g->fx > 0) || !(g->fy > 0) || !acal_isfinite(g->u0) || !acal_isfinite(g->v0)) return ACAL_ERR_ARGUMENT;
  acal_real R[9];
  memcpy(R, o->guess_R_cg, sizeof R);
  if (acal_rot_orthonormalize(R)) return ACAL_ERR_ARGUMENT;
  memset(&res->summary, 0, sizeof res->summary);
  res->has_covariance = 0;
  acal_workspace_reset(ws);
  res->model = o->model;
  res->num_points = p->num_points;
  res->camera = *g;
  memcpy(res->R_cg, R, sizeof R);
  memcpy(res->t_cg, o->guess_t_cg, sizeof res->t_cg);
  for (int i = 0; i < p->num_points; i++)
    if (acal_start_triangulate(p, res, i)) return ACAL_ERR_POINT_SEEN_RARELY;
  acal_status st = acal_start_check_front(p, res, NULL);
  if (st) return st;
  acal_rot_to_rpy(res->R_cg, res->rpy);
  res->summary.start_used = ACAL_START_GUESS;
  return ACAL_OK;
}

