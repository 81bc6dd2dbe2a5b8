/* libFuzzer target: blob detection and tracking on arbitrary frames.  The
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
  acal_status st = acal_detect(&f, &o, &WORK, b, 8, &nb, NULL);
  if (st < 0 || st >= ACAL_STATUS_COUNT || nb < 0 || nb > 8) abort();
  for (int k = 0; k < nb; k++)
    if (!(b[k].u >= f.origin_x && b[k].u <= f.origin_x + w && b[k].v >= f.origin_y && b[k].v <= f.origin_y + h)) abort();
  acal_tracker_init(&TR, &o);
  for (int k = 0; k < nb; k++) acal_tracker_add(&TR, &b[k], NULL);
  if (nb) {
    st = acal_tracker_update(&TR, &f, NULL, &WORK);
    if (st < 0 || st >= ACAL_STATUS_COUNT) abort();
  }
  return 0;
}
