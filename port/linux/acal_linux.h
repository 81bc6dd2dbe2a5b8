/* SPDX-License-Identifier: Apache-2.0 */
/* activecal's Linux port layer: SocketCAN, V4L2 capture, GenICam capture
 * (Aravis 0.8) and GPIO lines (libgpiod 1.6).  The only place of the project that makes OS calls.
 * Functions return 0 on success and a negative errno on failure; err (if not
 * NULL) receives a sentence naming the device and what went wrong. */
#ifndef ACAL_LINUX_H
#define ACAL_LINUX_H
#include <stddef.h>
#include <stdint.h>
#include "acal/can.h"

/* ---- SocketCAN ---- */
typedef struct acal_socketcan {
  int fd;
  char ifname[32];
  uint32_t error_frames;   /* CAN error frames seen (bus-off, no ack, ...) */
  uint32_t last_error;     /* can_id of the last error frame (CAN_ERR_* class bits) */
} acal_socketcan;

/* Raw socket on ifname, receiving only our node's identifiers (ids) and
 * error frames. */
int acal_socketcan_open(acal_socketcan *s, const char *ifname, const acal_can_ids *ids, char *err, size_t errlen);
int acal_socketcan_send(acal_socketcan *s, const acal_can_frame *f);
/* 1 and a frame; 0 on timeout (timeout_ms < 0: wait forever); -EIO for an
 * error frame (counted); -ENETDOWN / -ENODEV when the interface went away. */
int acal_socketcan_recv(acal_socketcan *s, acal_can_frame *f, int timeout_ms);
void acal_socketcan_close(acal_socketcan *s);

/* ---- V4L2 capture ---- */
enum { ACAL_V4L2_BUFFERS = 4 };
typedef struct acal_v4l2 {
  int fd;
  char path[64];
  int width, height, bytesperline;
  uint32_t pixelformat;    /* negotiated fourcc (GREY, YUYV, ...) */
  int streaming, nbuf;
  struct { void *start; size_t length; } buf[ACAL_V4L2_BUFFERS];
  uint32_t frames, sequence_gaps;
  uint32_t last_sequence;
  uint64_t last_timestamp_us;
} acal_v4l2;

/* Open path, check it is a streaming capture device, negotiate width x height
 * in `fourcc` (0: GREY if offered, else YUYV, else RGB24/BGR24), map the
 * buffers and start streaming.  The negotiated size may differ, larger too
 * (a camera may offer only bigger modes): check s->width x s->height against
 * what the caller can hold before grabbing. */
int acal_v4l2_open(acal_v4l2 *s, const char *path, int width, int height, uint32_t fourcc, int fps, char *err, size_t errlen);
/* The next frame as 8-bit grey into gray, which holds `capacity` bytes
 * (s->width x s->height, stride width): 0; -EOVERFLOW, before waiting, when
 * the frame does not fit the capacity; -ETIMEDOUT; -ENODEV when the device
 * vanished; other -errno. */
int acal_v4l2_grab(acal_v4l2 *s, uint8_t *gray, size_t capacity, int timeout_ms, char *err, size_t errlen);
/* A video output fed by write(), such as a v4l2loopback device a simulated
 * camera writes to: open path, check it is an output with read/write I/O and
 * set width x height in 8-bit GREY (exactly, or -ENOTSUP). */
int acal_v4l2_output_open(acal_v4l2 *s, const char *path, int width, int height, char *err, size_t errlen);
/* Write one GREY frame (s->width x s->height, stride width) from gray, which
 * holds `length` bytes: 0; -EOVERFLOW when the frame is larger than length;
 * other -errno. */
int acal_v4l2_put(acal_v4l2 *s, const uint8_t *gray, size_t length, char *err, size_t errlen);
/* Drop the frames already captured and waiting in the queue, so that the
 * next acal_v4l2_grab() returns one exposed after this call (e.g. after the
 * robot settled): the number dropped, or -ENODEV / other -errno. */
int acal_v4l2_flush(acal_v4l2 *s);
/* Stop streaming, unmap, close (safe after a failure and twice). */
void acal_v4l2_close(acal_v4l2 *s);
/* Convert one frame to grey; -EINVAL for a format we do not read. */
int acal_to_gray(uint32_t fourcc, const uint8_t *src, int width, int height, int bytesperline, uint8_t *gray);

/* ---- GenICam capture (GigE Vision, USB3 Vision) through Aravis 0.8 ----
 * Built with -DACAL_HAVE_ARAVIS (the Makefile's, when pkg-config finds
 * aravis-0.8); without it every call fails with -ENOTSUP and says so. */
enum { ACAL_ARAVIS_BUFFERS = 4 };
/* GenICam PFNC pixel formats read (Mono10p, Mono12p: Aravis 0.8 has no names) */
enum { ACAL_PFNC_MONO8 = 0x01080001, ACAL_PFNC_MONO10 = 0x01100003, ACAL_PFNC_MONO10_PACKED = 0x010c0004,
       ACAL_PFNC_MONO12 = 0x01100005, ACAL_PFNC_MONO12_PACKED = 0x010c0006, ACAL_PFNC_MONO16 = 0x01100007,
       ACAL_PFNC_MONO10P = 0x010a0046, ACAL_PFNC_MONO12P = 0x010c0047 };
struct _ArvCamera;
struct _ArvStream;
typedef void (*acal_aravis_fill_fn)(void *ctx, uint8_t *px, size_t size, int width, int height, uint32_t pixelformat);
typedef struct acal_aravis {
  struct _ArvCamera *camera;
  struct _ArvStream *stream;
  char name[128];          /* the device id ("Fake_1", "Basler-21234567", ...) */
  int width, height;
  int bits;                /* significant bits of a pixel: 8, 10, 12 or 16 */
  uint32_t pixelformat;    /* PFNC value (ACAL_PFNC_*) */
  char format[24];         /* its GenICam name */
  int streaming;
  int software_trigger;    /* acal_aravis_grab() fires TriggerSoftware first */
  volatile int lost;       /* the device's control was lost (unplugged) */
  uint32_t frames, frame_gaps;
  uint64_t last_frame_id;
  uint64_t last_timestamp_us;        /* host clock (CLOCK_REALTIME) when the frame arrived */
  uint64_t last_device_timestamp_ns; /* the camera's own clock (0 if it has none) */
  size_t payload;          /* bytes a frame */
  acal_aravis_fill_fn fill; /* acal_aravis_fake_fill()'s */
  void *fill_ctx;
} acal_aravis;

/* Open the camera `name` (NULL or "": the first one found; "Fake_1": Aravis'
 * in-process simulated camera), set width x height (clamped to what it
 * offers: check s->width x s->height) and the pixel format named `format`
 * (NULL: Mono8 if offered, else the deepest Mono it offers), free-running,
 * and start streaming.  -ENODEV: no such camera (named, with the cameras
 * found); -ENOTSUP: a format it does not offer or we do not read. */
int acal_aravis_open(acal_aravis *s, const char *name, int width, int height, const char *format, char *err, size_t errlen);
/* Exposure time in microseconds (automatic exposure off): the value set, or
 * -errno. */
int acal_aravis_set_exposure(acal_aravis *s, double us, char *err, size_t errlen);
/* The frame trigger: NULL free-running; "Software": each grab fires
 * TriggerSoftware and waits for that frame; a line ("Line0", ...): the
 * camera waits for its input, pulsed outside (acald's --gpio-trigger).
 * -ENOTSUP with the sources offered when it has no such source. */
int acal_aravis_set_trigger(acal_aravis *s, const char *source, char *err, size_t errlen);
/* The next frame as 8-bit grey (the top 8 of s->bits bits) into gray, which
 * holds `capacity` bytes (stride width): 0; -EOVERFLOW, before waiting, when
 * it does not fit; -ETIMEDOUT; -ENODEV when the camera was unplugged;
 * -EAGAIN for an incomplete frame (dropped); -EIO otherwise. */
int acal_aravis_grab(acal_aravis *s, uint8_t *gray, size_t capacity, int timeout_ms, char *err, size_t errlen);
/* The same with the camera's full precision: values 0 .. 2^s->bits - 1 in
 * px, which holds `capacity` pixels. */
int acal_aravis_grab16(acal_aravis *s, uint16_t *px, size_t capacity, int timeout_ms, char *err, size_t errlen);
/* Drop the frames already delivered (as acal_v4l2_flush): the number
 * dropped, or -ENODEV. */
int acal_aravis_flush(acal_aravis *s);
/* Stop streaming and release the camera (safe after a failure and twice). */
void acal_aravis_close(acal_aravis *s);
/* For Aravis' in-process simulated camera ("Fake_N") only: fill each frame
 * with fill(ctx, pixels, bytes, width, height, pfnc) instead of its test
 * pattern (called from Aravis' stream thread).  -ENOTSUP for other cameras. */
int acal_aravis_fake_fill(acal_aravis *s, acal_aravis_fill_fn fill, void *ctx, char *err, size_t errlen);
/* One frame of a Mono format (ACAL_PFNC_*; rows not padded, packed formats
 * a continuous bit stream) of `size` bytes into 8-bit grey (gray, if not
 * NULL) and/or full-precision px (if not NULL), width x height each:
 * the bits per pixel, -EINVAL for another format, -EOVERFLOW when size is
 * short of the frame. */
int acal_mono_unpack(uint32_t pixelformat, const uint8_t *src, size_t size, int width, int height, uint8_t *gray, uint16_t *px);

/* ---- GPIO lines (libgpiod 1.6) ---- */
struct gpiod_chip;
struct gpiod_line;
typedef struct acal_gpio_line {
  struct gpiod_chip *chip;
  struct gpiod_line *line;
  int output;
} acal_gpio_line;

/* chip: a name ("gpiochip0"), path or label; spec "CHIP:OFFSET" is parsed by
 * acal_gpio_parse(). */
int acal_gpio_parse(const char *spec, char *chip, size_t chiplen, unsigned *offset);
int acal_gpio_open_output(acal_gpio_line *g, const char *chip, unsigned offset, int initial, char *err, size_t errlen);
/* An input with edge events on both edges. */
int acal_gpio_open_input(acal_gpio_line *g, const char *chip, unsigned offset, char *err, size_t errlen);
int acal_gpio_set(acal_gpio_line *g, int value);
int acal_gpio_get(acal_gpio_line *g);
/* High for us microseconds, then low. */
int acal_gpio_pulse(acal_gpio_line *g, unsigned us);
/* 1 and *rising when an edge arrived, 0 on timeout, -errno. */
int acal_gpio_wait_edge(acal_gpio_line *g, int timeout_ms, int *rising);
/* The file descriptor for poll() of an input's edge events, or -1. */
int acal_gpio_fd(const acal_gpio_line *g);
void acal_gpio_close(acal_gpio_line *g);

#endif
