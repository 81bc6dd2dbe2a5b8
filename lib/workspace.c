/* SPDX-License-Identifier: Apache-2.0 */
/* The workspace's setup and the station frames of a problem: what the
 * starts, the refinement, the covariances and the planner share below
 * acal_calibrate(). */
#include "acal/workspace.h"
#include "acal/calibrate.h"
#include "workspace.h"
#include <string.h>

void acal_workspace_set_model(acal_workspace *ws, acal_model model) {
  uint32_t mask = acal_model_mask(model);
  ws->m = 0;
  for (int k = 0; k < ACAL_NUM_GLOBAL; k++)
    if (mask & (1u << k)) ws->active[ws->m++] = k;
}

void acal_workspace_reset(acal_workspace *ws) {
  ws->loss = ACAL_LOSS_NONE;
  ws->loss_sigma = 1;
  ws->loss_width = 1;
  ws->num_rejected = 0;
  memset(ws->rejected, 0, sizeof ws->rejected);
}

void acal_problem_frame(const acal_problem *p, const acal_real R[9], const acal_real t[3], int j, int *last,
                        acal_station_frame *f) {
  acal_station_frame_update(R, t, p->stations[j].R_g0j, p->stations[j].t_g0j, j, last, f);
}
