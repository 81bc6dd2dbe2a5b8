/* SPDX-License-Identifier: Apache-2.0 */
/* The activecal CAN protocol (docs/can-protocol.md, tools/activecal.dbc):
 * classic CAN, 8-byte frames, 11-bit identifiers id = base + 16 * message +
 * node.  Encoders and decoders are pure functions (no OS calls), for the
 * Linux daemon and for firmware alike.
 *
 * Single-frame messages: command, status, heartbeat.  Segmented messages
 * (motion request, pose report, result): every frame is byte 0 = frame index,
 * byte 1 = message counter (the same in all frames of one message), bytes
 * 2..5 = one 32-bit field, bytes 6..7 = a 16-bit field; the last frame's
 * bytes 6..7 are a CRC-16/CCITT-FALSE over every byte before them (all 8 of
 * each earlier frame, 0..5 of the last).  Multi-byte fields are little-endian,
 * 32-bit fields IEEE-754 floats.
 */
#ifndef ACAL_CAN_H
#define ACAL_CAN_H
#include "acal/config.h"
#include "acal/status.h"
#include "acal/camera.h"

typedef struct acal_can_frame {
  uint32_t id;      /* 11-bit identifier */
  uint8_t len;      /* data length code: always 8 for this protocol */
  uint8_t data[8];
} acal_can_frame;

typedef enum acal_can_msg {
  ACAL_CAN_COMMAND = 0,  /* PLC -> node */
  ACAL_CAN_STATUS = 1,   /* node -> bus, on every change and on request */
  ACAL_CAN_MOTION = 2,   /* node -> robot: target flange pose of station j (segmented) */
  ACAL_CAN_POSE = 3,     /* robot -> node: MEASURED flange pose after settling at j (segmented) */
  ACAL_CAN_RESULT = 4,   /* node -> bus: the calibration (segmented) */
  ACAL_CAN_HEARTBEAT = 5,/* node -> bus, periodic */
  ACAL_CAN_MSG_COUNT
} acal_can_msg;

typedef struct acal_can_ids { uint16_t base; uint8_t node; } acal_can_ids; /* default 0x400, 1 */

/* The result message carries ACAL_CAN_RESULT_VALUES values and as many
 * sigmas, one frame each, after three header frames.  A result of OpenCV's
 * lens (model ACAL_MODEL_CV_*) appends ACAL_CAN_RESULT_LENS_VALUES more
 * values (k2, k3: slots 13, 14) and their sigmas; the paper's lens's frames
 * are as they always were. */
enum {
  ACAL_CAN_POSE_FRAMES = 7,
  ACAL_CAN_RESULT_VALUES = 13,
  ACAL_CAN_RESULT_FRAMES = 3 + 2 * ACAL_CAN_RESULT_VALUES,   /* 29: the paper's lens */
  ACAL_CAN_RESULT_LENS_VALUES = 2,
  ACAL_CAN_RESULT_SLOTS = ACAL_CAN_RESULT_VALUES + ACAL_CAN_RESULT_LENS_VALUES,
  ACAL_CAN_RESULT_FRAMES_OPENCV = ACAL_CAN_RESULT_FRAMES + 2 * ACAL_CAN_RESULT_LENS_VALUES, /* 33 */
  ACAL_CAN_MAX_FRAMES = ACAL_CAN_RESULT_FRAMES_OPENCV
};

typedef enum acal_can_command_code { ACAL_CAN_CMD_START = 1, ACAL_CAN_CMD_ABORT = 2, ACAL_CAN_CMD_STATUS = 3 } acal_can_command_code;
/* Daemon states as sent in the status and heartbeat messages. */
typedef enum acal_can_state {
  ACAL_CAN_IDLE = 0, ACAL_CAN_MOVING = 1, ACAL_CAN_CAPTURING = 2, ACAL_CAN_COMPUTING = 3,
  ACAL_CAN_DONE = 4, ACAL_CAN_FAILED = 5, ACAL_CAN_ABORTED = 6
} acal_can_state;

typedef struct acal_can_command {
  uint8_t command;  /* acal_can_command_code */
  uint8_t model;    /* 0 auto (the lens's nested models identified), else
                       acal_can_model(): 1 none, 2 radial, 3 radial+tangential;
                       with lens 1: 1 none, 2 opencv-k1k2, 3 opencv (k1 k2 p1 p2 k3) */
  uint8_t plan;     /* 1: planned second sequence (default), 0: initial motions only */
  uint8_t mount;    /* acal_mount: 0 eye-in-hand (what frames without the bit mean), 1 eye-to-hand */
  uint8_t lens;     /* acal_lens: 0 the paper's (what frames without the bit mean), 1 OpenCV's */
  uint8_t plan_k3;  /* 1: the plan to identify OpenCV's k3 (acal_active_config_plan_k3()); only
                       with lens 1, model 0 (auto) and plan 1; 0 in older frames */
} acal_can_command;

/* The start command's byte 1 (docs/can-protocol.md); the other bits are
 * reserved (0). */
#define ACAL_CAN_START_PLAN 0x01u        /* the planned second sequence */
#define ACAL_CAN_START_MODEL_MASK 0x06u  /* the model code: 0 auto, 1-3 acal_lens_info.can_models */
#define ACAL_CAN_START_MODEL_SHIFT 1
#define ACAL_CAN_START_MOUNT 0x08u       /* eye-to-hand */
#define ACAL_CAN_START_LENS 0x10u        /* OpenCV's lens */
#define ACAL_CAN_START_PLAN_K3 0x20u     /* the k3 plan: only with LENS, model 0 and PLAN */
#define ACAL_CAN_START_RESERVED 0xc0u

/* The model of a start command's model code (1-3) for the lens: 0 and *out,
 * or -1 for code 0 (auto: identified), another code or lens.  (The lens is
 * one bit of the command, the mount another.) */
int acal_can_model(uint8_t code, acal_lens lens, acal_model *out);
struct acal_active_config;
/* The active procedure a start command asks for: c's mount, lens (its
 * nested models identified for model 0, else the model of the code), plan
 * and k3 plan (acal_active_config_plan_k3()) over what cfg holds (e.g.
 * acal_active_config_default()).  ACAL_ERR_ARGUMENT for a command that
 * is not a start, or fields the decoder would refuse. */
acal_status acal_can_command_config(const acal_can_command *c, struct acal_active_config *cfg);

typedef struct acal_can_status {
  uint8_t state;    /* acal_can_state */
  uint8_t error;    /* last acal_status (0 none) */
  uint16_t station, stations; /* station k of n in the current phase */
  uint8_t progress; /* percent of the whole procedure */
  uint8_t phase;    /* 0 initial, 1 planned */
  uint8_t rejected; /* frames the decoder rejected, saturating */
} acal_can_status;

typedef struct acal_can_heartbeat { uint8_t state, counter; uint32_t uptime_ms; } acal_can_heartbeat;

typedef struct acal_can_pose {
  uint16_t station;
  float t[3];       /* mm */
  float q[4];       /* qw qx qy qz, unit */
} acal_can_pose;

/* Parameter order of values and sigmas: fx fy u0 v0 k1 p1 p2 roll pitch yaw
 * (deg) tx ty tz (mm), then, for OpenCV's lens only, k2 k3; i.e. acal_params[k]
 * goes to slot acal_params[k].slot in the unit acal_param_unit(k, lens)
 * (acal/params.h).  The transform is the result's: camera -> gripper for
 * eye-in-hand, camera -> base for eye-to-hand (mount). */
typedef struct acal_can_result {
  uint8_t valid;    /* 1: a calibration that passed; 0: none (the values are 0) */
  uint8_t model;    /* acal_model */
  uint8_t iterations;
  uint16_t stations;
  float rms_px, sigma0_px;
  /* slots 13, 14 (k2, k3) are sent only when model is OpenCV's; a paper-lens
   * result decodes them as 0 */
  float value[ACAL_CAN_RESULT_SLOTS], sigma[ACAL_CAN_RESULT_SLOTS];
  uint8_t mount;    /* acal_mount of the transform (frame 0 byte 5 bit 0; 0 in older frames) */
} acal_can_result;

/* Counters of what the segmented-message decoder rejected. */
typedef struct acal_can_rx_stats {
  uint32_t accepted, bad_length, bad_crc, out_of_order, duplicate, stale;
} acal_can_rx_stats;

/* Reassembly of one segmented message kind from one sender. */
typedef struct acal_can_rx {
  acal_can_ids ids;
  uint8_t msg;          /* acal_can_msg: ACAL_CAN_POSE, ACAL_CAN_MOTION or ACAL_CAN_RESULT */
  int next;             /* index expected next; 0: idle */
  uint8_t counter;      /* of the message being assembled */
  uint8_t last_index, last_counter, have_last; /* for duplicate detection */
  uint8_t buf[ACAL_CAN_MAX_FRAMES * 8];
  acal_can_rx_stats stats;
} acal_can_rx;

void acal_can_ids_default(acal_can_ids *ids);
/* Identifier of a message; 0 if ids put it beyond 0x7ff. */
uint32_t acal_can_id(const acal_can_ids *ids, acal_can_msg m);
/* Which of our messages an identifier is: 0 and *m, or -1 (another node's or not ours). */
int acal_can_classify(const acal_can_ids *ids, uint32_t id, acal_can_msg *m);
uint16_t acal_can_crc16(const uint8_t *p, size_t n, uint16_t crc);

void acal_can_encode_command(const acal_can_ids *ids, const acal_can_command *c, acal_can_frame *f);
void acal_can_encode_status(const acal_can_ids *ids, const acal_can_status *s, acal_can_frame *f);
void acal_can_encode_heartbeat(const acal_can_ids *ids, const acal_can_heartbeat *h, acal_can_frame *f);
/* ACAL_ERR_CAN_FRAME for another identifier or a length other than 8,
 * ACAL_ERR_ARGUMENT for an unknown command or a reserved bit set. */
acal_status acal_can_decode_command(const acal_can_ids *ids, const acal_can_frame *f, acal_can_command *c);
acal_status acal_can_decode_status(const acal_can_ids *ids, const acal_can_frame *f, acal_can_status *s);
acal_status acal_can_decode_heartbeat(const acal_can_ids *ids, const acal_can_frame *f, acal_can_heartbeat *h);

/* m is ACAL_CAN_MOTION or ACAL_CAN_POSE; writes ACAL_CAN_POSE_FRAMES frames. */
void acal_can_encode_pose(const acal_can_ids *ids, acal_can_msg m, uint8_t counter, const acal_can_pose *p, acal_can_frame *f);
/* Frames of a result of acal_model model: ACAL_CAN_RESULT_FRAMES_OPENCV for
 * OpenCV's lens (ACAL_MODEL_CV_*), else ACAL_CAN_RESULT_FRAMES. */
int acal_can_result_frames(uint8_t model);
/* Writes acal_can_result_frames(r->model) frames. */
void acal_can_encode_result(const acal_can_ids *ids, uint8_t counter, const acal_can_result *r, acal_can_frame *f);

void acal_can_rx_init(acal_can_rx *rx, const acal_can_ids *ids, acal_can_msg m);
/* Feed one frame of rx's message kind (others: ACAL_ERR_CAN_FRAME, not
 * counted).  Returns ACAL_OK and *complete = 1 when a message with a good CRC
 * is assembled (read it with the functions below); ACAL_OK and 0 while it
 * assembles; or the reason the frame was rejected (counted in rx->stats):
 * ACAL_ERR_CAN_FRAME (length), ACAL_ERR_CAN_DUPLICATE (the frame just
 * seen again: ignored, assembly goes on), ACAL_ERR_CAN_SEQUENCE (a frame out
 * of order or of another counter: the message is dropped), ACAL_ERR_CAN_CRC. */
acal_status acal_can_rx_feed(acal_can_rx *rx, const acal_can_frame *f, int *complete);
acal_status acal_can_rx_pose(const acal_can_rx *rx, acal_can_pose *p);
acal_status acal_can_rx_result(const acal_can_rx *rx, acal_can_result *r);

#endif
