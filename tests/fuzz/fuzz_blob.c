/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: blob detection, tracking and relocation on arbitrary frames.  The
 * first 4 bytes give width, stride padding and height; the rest are the
 * pixels (missing ones are taken as 0).  Blobs must lie inside the view. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"

static acal_detect_work WORK;
static acal_tracker TR;
static uint8_t PX[96 * 96 + 4 * 96];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 4) return 0;
  int w = data[0] % 96 + 1, pad = data[1] % 4, h = data[2] % 96 + 1, stride = w + pad;
  size_t n = (size_t)stride * (size_t)h;
  memset(PX, 0, sizeof PX);
  memcpy(PX, data + 4, size - 4 < n ? size - 4 : n);
  acal_frame f = {PX, w, h, stride, data[3] & 15, data[3] >> 4};
  acal_detect_options o;
  acal_detect_options_default(&o);
  o.min_area = 4;
  o.window_px = 8 + data[3] % 64;
  acal_blob b[8];
  int nb = 0;
  if (acal_detect_work_init(&WORK, ACAL_ABI)) abort();
  acal_status st = acal_detect(&f, &o, &WORK, b, 8, &nb, NULL);
  if (st < 0 || st >= ACAL_STATUS_COUNT || nb < 0 || nb > 8) abort();
  for (int k = 0; k < nb; k++)
    if (!(b[k].u >= f.origin_x && b[k].u <= f.origin_x + w && b[k].v >= f.origin_y && b[k].v <= f.origin_y + h)) abort();
  if (acal_tracker_init(&TR, &o, ACAL_ABI)) abort();
  for (int k = 0; k < nb; k++) acal_tracker_add(&TR, &b[k], NULL);
  if (nb) {
    st = acal_tracker_update(&TR, &f, NULL, &WORK);
    if (st < 0 || st >= ACAL_STATUS_COUNT) abort();
    /* relocation against the blobs themselves, moved by bytes of the input;
     * every track that comes back OK must hold one of the blobs */
    acal_real ref[8][2];
    for (int k = 0; k < nb; k++) {
      ref[k][0] = b[k].u + (acal_real)(int8_t)data[(4 + 2 * k) % size];
      ref[k][1] = b[k].v + (acal_real)(int8_t)data[(5 + 2 * k) % size];
    }
    TR.gate_px = 1 + data[1] % 32;
    st = acal_tracker_relocate(&TR, b, nb, (const acal_real(*)[2])ref);
    if (st != ACAL_OK) abort();
    for (int k = 0; k < TR.num_tracks; k++) {
      int held = TR.track[k].state != ACAL_TRACK_OK;
      for (int j = 0; j < nb && !held; j++) held = TR.track[k].blob.u == b[j].u && TR.track[k].blob.v == b[j].v;
      if (!held) abort();
    }
  }
  return 0;
}
