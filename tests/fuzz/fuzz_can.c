/* SPDX-License-Identifier: Apache-2.0 */
/* libFuzzer target: the CAN decoders on arbitrary frame sequences (9 bytes
 * per frame: id offset and length, then 8 data bytes). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "acal/acal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  acal_can_ids ids;
  acal_can_ids_default(&ids);
  acal_can_rx rx[3];
  acal_can_rx_init(&rx[0], &ids, ACAL_CAN_MOTION);
  acal_can_rx_init(&rx[1], &ids, ACAL_CAN_POSE);
  acal_can_rx_init(&rx[2], &ids, ACAL_CAN_RESULT);
  for (size_t o = 0; o + 9 <= size; o += 9) {
    acal_can_frame f;
    f.id = 0x400u + (data[o] & 0x7f);
    f.len = (uint8_t)(data[o] & 0x80 ? data[o + 1] % 9 : 8);
    memcpy(f.data, data + o + 1, 8);
    acal_can_command c; acal_can_status s; acal_can_heartbeat h;
    acal_status st = acal_can_decode_command(&ids, &f, &c);
    st |= acal_can_decode_status(&ids, &f, &s);
    st |= acal_can_decode_heartbeat(&ids, &f, &h);
    (void)st;
    for (int k = 0; k < 3; k++) {
      int done = 0;
      acal_status r = acal_can_rx_feed(&rx[k], &f, &done);
      if (r < 0 || r >= ACAL_STATUS_COUNT) abort();
      if (done) {
        acal_can_pose p; acal_can_result res;
        r = k < 2 ? acal_can_rx_pose(&rx[k], &p) : acal_can_rx_result(&rx[k], &res);
        if (r < 0 || r >= ACAL_STATUS_COUNT) abort();
      }
    }
  }
  return 0;
}
