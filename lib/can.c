/* SPDX-License-Identifier: Apache-2.0 */
/* The activecal CAN protocol: pure encoders and decoders. */
#include <string.h>
#include "acal/can.h"
#include "acal/camera.h"
#include "acal/active.h"

void acal_can_ids_default(acal_can_ids *ids) { ids->base = 0x400; ids->node = 1; }

uint32_t acal_can_id(const acal_can_ids *ids, acal_can_msg m) {
  uint32_t id = (uint32_t)ids->base + 16u * (uint32_t)m + (uint32_t)(ids->node & 15);
  return id > 0x7ff ? 0 : id;
}

int acal_can_classify(const acal_can_ids *ids, uint32_t id, acal_can_msg *m) {
  for (int k = 0; k < ACAL_CAN_MSG_COUNT; k++)
    if (acal_can_id(ids, (acal_can_msg)k) == id && id) { *m = (acal_can_msg)k; return 0; }
  return -1;
}

uint16_t acal_can_crc16(const uint8_t *p, size_t n, uint16_t crc) { /* CCITT-FALSE: poly 0x1021, init 0xffff */
  for (size_t i = 0; i < n; i++) {
    crc ^= (uint16_t)(p[i] << 8);
    for (int b = 0; b < 8; b++) crc = (uint16_t)((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

static void put16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static uint16_t get16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }
static void put32(uint8_t *p, uint32_t v) { for (int k = 0; k < 4; k++) p[k] = (uint8_t)(v >> (8 * k)); }
static uint32_t get32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }
static void putf(uint8_t *p, float v) { uint32_t u; memcpy(&u, &v, 4); put32(p, u); }
static float getf(const uint8_t *p) { uint32_t u = get32(p); float v; memcpy(&v, &u, 4); return v; }

static void frame_init(acal_can_frame *f, uint32_t id) { memset(f, 0, sizeof *f); f->id = id; f->len = 8; }

static int ours(const acal_can_ids *ids, const acal_can_frame *f, acal_can_msg m) {
  return f && f->len == 8 && f->id == acal_can_id(ids, m) && f->id != 0;
}

static uint8_t start_bits(const acal_can_command *c) {
  return (uint8_t)((c->plan ? ACAL_CAN_START_PLAN : 0) | ((c->model << ACAL_CAN_START_MODEL_SHIFT) & ACAL_CAN_START_MODEL_MASK) |
                   (c->mount ? ACAL_CAN_START_MOUNT : 0) | (c->lens ? ACAL_CAN_START_LENS : 0) | (c->plan_k3 ? ACAL_CAN_START_PLAN_K3 : 0));
}

/* the k3 plan identifies OpenCV's lens over a planned sequence */
static int start_bits_ok(unsigned b) {
  return !(b & ACAL_CAN_START_RESERVED) &&
         (!(b & ACAL_CAN_START_PLAN_K3) ||
          (b & (ACAL_CAN_START_PLAN | ACAL_CAN_START_MODEL_MASK | ACAL_CAN_START_LENS)) == (ACAL_CAN_START_PLAN | ACAL_CAN_START_LENS));
}

void acal_can_encode_command(const acal_can_ids *ids, const acal_can_command *c, acal_can_frame *f) {
  frame_init(f, acal_can_id(ids, ACAL_CAN_COMMAND));
  f->data[0] = c->command;
  f->data[1] = start_bits(c);
}

acal_status acal_can_decode_command(const acal_can_ids *ids, const acal_can_frame *f, acal_can_command *c) {
  if (!ours(ids, f, ACAL_CAN_COMMAND)) return ACAL_ERR_CAN_FRAME;
  if (f->data[0] < ACAL_CAN_CMD_START || f->data[0] > ACAL_CAN_CMD_STATUS || !start_bits_ok(f->data[1])) return ACAL_ERR_ARGUMENT;
  unsigned b = f->data[1];
  c->command = f->data[0];
  c->plan = (b & ACAL_CAN_START_PLAN) != 0;
  c->model = (uint8_t)((b & ACAL_CAN_START_MODEL_MASK) >> ACAL_CAN_START_MODEL_SHIFT);
  c->mount = (b & ACAL_CAN_START_MOUNT) != 0; /* bit 3 was reserved (0): older frames are eye-in-hand */
  c->lens = (b & ACAL_CAN_START_LENS) != 0;   /* bit 4 too: older frames are the paper's lens */
  c->plan_k3 = (b & ACAL_CAN_START_PLAN_K3) != 0; /* and bit 5: no k3 plan */
  return ACAL_OK;
}

int acal_can_model(uint8_t code, acal_lens lens, acal_model *out) {
  if (code < 1 || code > 3 || (unsigned)lens > ACAL_LENS_LAST) return -1;
  *out = acal_lenses[lens].can_models[code - 1];
  return 0;
}

acal_status acal_can_command_config(const acal_can_command *c, acal_active_config *cfg) {
  /* what a decoded command holds: one bit each, model 0-3, the decoder's rule */
  if (!c || !cfg || c->command != ACAL_CAN_CMD_START || c->model > 3 || (c->plan | c->mount | c->lens | c->plan_k3) > 1 ||
      !start_bits_ok(start_bits(c)))
    return ACAL_ERR_ARGUMENT;
  cfg->mount = c->mount;
  cfg->identify = c->model == 0;
  /* identified: the lens's largest model names the lens and its nested models */
  if (acal_can_model(c->model, (acal_lens)c->lens, &cfg->options.model)) cfg->options.model = acal_lens_full_model((acal_lens)c->lens);
  cfg->plan = c->plan;
  if (c->plan_k3) acal_active_config_plan_k3(cfg);
  return ACAL_OK;
}

void acal_can_encode_status(const acal_can_ids *ids, const acal_can_status *s, acal_can_frame *f) {
  frame_init(f, acal_can_id(ids, ACAL_CAN_STATUS));
  f->data[0] = (uint8_t)(s->state | (s->phase & 1) << 7);
  f->data[1] = s->error;
  put16(f->data + 2, s->station);
  put16(f->data + 4, s->stations);
  f->data[6] = s->progress;
  f->data[7] = s->rejected;
}

acal_status acal_can_decode_status(const acal_can_ids *ids, const acal_can_frame *f, acal_can_status *s) {
  if (!ours(ids, f, ACAL_CAN_STATUS)) return ACAL_ERR_CAN_FRAME;
  if ((f->data[0] & 0x7f) > ACAL_CAN_ABORTED || f->data[6] > 100) return ACAL_ERR_ARGUMENT;
  s->state = f->data[0] & 0x7f;
  s->phase = f->data[0] >> 7;
  s->error = f->data[1];
  s->station = get16(f->data + 2);
  s->stations = get16(f->data + 4);
  s->progress = f->data[6];
  s->rejected = f->data[7];
  return ACAL_OK;
}

void acal_can_encode_heartbeat(const acal_can_ids *ids, const acal_can_heartbeat *h, acal_can_frame *f) {
  frame_init(f, acal_can_id(ids, ACAL_CAN_HEARTBEAT));
  f->data[0] = h->state;
  f->data[1] = h->counter;
  put32(f->data + 2, h->uptime_ms);
}

acal_status acal_can_decode_heartbeat(const acal_can_ids *ids, const acal_can_frame *f, acal_can_heartbeat *h) {
  if (!ours(ids, f, ACAL_CAN_HEARTBEAT)) return ACAL_ERR_CAN_FRAME;
  if (f->data[0] > ACAL_CAN_ABORTED) return ACAL_ERR_ARGUMENT;
  h->state = f->data[0];
  h->counter = f->data[1];
  h->uptime_ms = get32(f->data + 2);
  return ACAL_OK;
}

/* Frames of a segmented message: index, counter, then the CRC over all that
 * precedes it in the last frame's bytes 6..7. */
static void seal(acal_can_frame *f, int n, uint32_t id, uint8_t counter) {
  uint16_t crc = 0xffff;
  for (int k = 0; k < n; k++) {
    f[k].id = id; f[k].len = 8;
    f[k].data[0] = (uint8_t)k;
    f[k].data[1] = counter;
    crc = acal_can_crc16(f[k].data, k + 1 < n ? 8 : 6, crc);
  }
  put16(f[n - 1].data + 6, crc);
}

void acal_can_encode_pose(const acal_can_ids *ids, acal_can_msg m, uint8_t counter, const acal_can_pose *p, acal_can_frame *f) {
  memset(f, 0, sizeof *f * ACAL_CAN_POSE_FRAMES);
  putf(f[0].data + 2, p->t[0]);
  put16(f[0].data + 6, p->station);
  putf(f[1].data + 2, p->t[1]);
  putf(f[2].data + 2, p->t[2]);
  for (int k = 0; k < 4; k++) putf(f[3 + k].data + 2, p->q[k]);
  seal(f, ACAL_CAN_POSE_FRAMES, acal_can_id(ids, m), counter);
}

int acal_can_result_frames(uint8_t model) {
  return acal_lenses[acal_model_lens((acal_model)model)].can_result_frames; /* invalid models: the paper's */
}

void acal_can_encode_result(const acal_can_ids *ids, uint8_t counter, const acal_can_result *r, acal_can_frame *f) {
  const int n = acal_can_result_frames(r->model);
  memset(f, 0, sizeof *f * (size_t)n);
  f[0].data[2] = r->valid;
  f[0].data[3] = r->model;
  f[0].data[4] = r->iterations;
  f[0].data[5] = r->mount ? 1 : 0; /* was unused (0): older results read as eye-in-hand */
  put16(f[0].data + 6, r->stations);
  putf(f[1].data + 2, r->rms_px);
  putf(f[2].data + 2, r->sigma0_px);
  for (int k = 0; k < ACAL_CAN_RESULT_VALUES; k++) { putf(f[3 + k].data + 2, r->value[k]); putf(f[3 + ACAL_CAN_RESULT_VALUES + k].data + 2, r->sigma[k]); }
  if (n == ACAL_CAN_RESULT_FRAMES_OPENCV) /* k2 k3, then their sigmas, after the paper's frames */
    for (int k = 0; k < ACAL_CAN_RESULT_LENS_VALUES; k++) {
      putf(f[ACAL_CAN_RESULT_FRAMES + k].data + 2, r->value[ACAL_CAN_RESULT_VALUES + k]);
      putf(f[ACAL_CAN_RESULT_FRAMES + ACAL_CAN_RESULT_LENS_VALUES + k].data + 2, r->sigma[ACAL_CAN_RESULT_VALUES + k]);
    }
  seal(f, n, acal_can_id(ids, ACAL_CAN_RESULT), counter);
}

/* Frames of the message being assembled: a result's model (frame 0 byte 3,
 * in buf once frame 0 is in) says which lens, and so how many. */
static int frames_of(const acal_can_rx *rx) {
  return rx->msg == ACAL_CAN_RESULT ? acal_can_result_frames(rx->buf[3]) : ACAL_CAN_POSE_FRAMES;
}

void acal_can_rx_init(acal_can_rx *rx, const acal_can_ids *ids, acal_can_msg m) {
  memset(rx, 0, sizeof *rx);
  rx->ids = *ids;
  rx->msg = (uint8_t)m;
}

acal_status acal_can_rx_feed(acal_can_rx *rx, const acal_can_frame *f, int *complete) {
  *complete = 0;
  if (!f || f->id != acal_can_id(&rx->ids, (acal_can_msg)rx->msg) || !f->id) return ACAL_ERR_CAN_FRAME;
  if (f->len != 8) { rx->stats.bad_length++; return ACAL_ERR_CAN_FRAME; }
  int idx = f->data[0];
  if (rx->have_last && idx == rx->last_index && f->data[1] == rx->last_counter) { rx->stats.duplicate++; return ACAL_ERR_CAN_DUPLICATE; }
  rx->have_last = 1; rx->last_index = (uint8_t)idx; rx->last_counter = f->data[1];
  if (idx == 0) {
    if (rx->next) rx->stats.out_of_order++; /* the unfinished message is dropped */
    rx->next = 0;
    rx->counter = f->data[1];
  } else if (idx != rx->next || f->data[1] != rx->counter || idx >= frames_of(rx)) {
    rx->next = 0;
    rx->stats.out_of_order++;
    return ACAL_ERR_CAN_SEQUENCE;
  }
  memcpy(rx->buf + 8 * idx, f->data, 8);
  const int n = frames_of(rx);
  rx->next = idx + 1;
  if (rx->next < n) return ACAL_OK;
  rx->next = 0;
  if (acal_can_crc16(rx->buf, (size_t)(8 * n - 2), 0xffff) != get16(rx->buf + 8 * n - 2)) { rx->stats.bad_crc++; return ACAL_ERR_CAN_CRC; }
  rx->stats.accepted++;
  *complete = 1;
  return ACAL_OK;
}

acal_status acal_can_rx_pose(const acal_can_rx *rx, acal_can_pose *p) {
  if (rx->msg != ACAL_CAN_POSE && rx->msg != ACAL_CAN_MOTION) return ACAL_ERR_ARGUMENT;
  const uint8_t *b = rx->buf;
  p->t[0] = getf(b + 2);
  p->station = get16(b + 6);
  p->t[1] = getf(b + 8 + 2);
  p->t[2] = getf(b + 16 + 2);
  for (int k = 0; k < 4; k++) p->q[k] = getf(b + 8 * (3 + k) + 2);
  for (int k = 0; k < 3; k++) if (!(p->t[k] == p->t[k]) || p->t[k] > 1e7f || p->t[k] < -1e7f) return ACAL_ERR_NUMBER;
  for (int k = 0; k < 4; k++) if (!(p->q[k] >= -1.001f && p->q[k] <= 1.001f)) return ACAL_ERR_NUMBER;
  return ACAL_OK;
}

acal_status acal_can_rx_result(const acal_can_rx *rx, acal_can_result *r) {
  if (rx->msg != ACAL_CAN_RESULT) return ACAL_ERR_ARGUMENT;
  const uint8_t *b = rx->buf;
  r->valid = b[2]; r->model = b[3]; r->iterations = b[4]; r->mount = b[5] & 1;
  r->stations = get16(b + 6);
  r->rms_px = getf(b + 8 + 2);
  r->sigma0_px = getf(b + 16 + 2);
  for (int k = 0; k < ACAL_CAN_RESULT_VALUES; k++) { r->value[k] = getf(b + 8 * (3 + k) + 2); r->sigma[k] = getf(b + 8 * (3 + ACAL_CAN_RESULT_VALUES + k) + 2); }
  const int cv = acal_can_result_frames(r->model) == ACAL_CAN_RESULT_FRAMES_OPENCV;
  for (int k = 0; k < ACAL_CAN_RESULT_LENS_VALUES; k++) { /* k2 k3: OpenCV's lens only */
    r->value[ACAL_CAN_RESULT_VALUES + k] = cv ? getf(b + 8 * (ACAL_CAN_RESULT_FRAMES + k) + 2) : 0;
    r->sigma[ACAL_CAN_RESULT_VALUES + k] = cv ? getf(b + 8 * (ACAL_CAN_RESULT_FRAMES + ACAL_CAN_RESULT_LENS_VALUES + k) + 2) : 0;
  }
  return r->valid > 1 || r->model > ACAL_MODEL_LAST || (b[5] & 0xfe) ? ACAL_ERR_NUMBER : ACAL_OK;
}
