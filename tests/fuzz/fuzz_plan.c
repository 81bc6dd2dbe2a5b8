/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the plan-file reader on arbitrary bytes. */
#include <stdint.h>
#include <stdlib.h>
#include "acal/acal.h"

static acal_plan PLAN;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  acal_plan_init(&PLAN);
  size_t b = 0;
  acal_status st = ACAL_OK;
  for (size_t k = 0; k <= size && st == ACAL_OK; k++)
    if (k == size || data[k] == '\n') {
      st = acal_plan_line(&PLAN, (const char *)data + b, k - b);
      b = k + 1;
    }
  if (st < 0 || st >= ACAL_STATUS_COUNT) abort();
  if (PLAN.num_stations < 0 || PLAN.num_stations > ACAL_MAX_STATIONS) abort();
  for (int j = 0; j < PLAN.num_stations; j++)
    if (!(PLAN.st[j].R_bg[0] <= 1.001f && PLAN.st[j].R_bg[0] >= -1.001f)) abort(); /* a rotation */
  return 0;
}
