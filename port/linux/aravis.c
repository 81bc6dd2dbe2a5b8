/* SPDX-License-Identifier: Apache-2.0 */
/* GenICam capture through Aravis 0.8: discovery by name, pixel format and
 * region, streaming into a few buffers, software or line trigger, exposure;
 * Mono8..Mono16 and the packed Mono10/Mono12 formats to grey. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "acal_linux.h"

/* Significant bits of a Mono format we read; 0 for others. */
static int mono_bits(uint32_t f) {
  switch (f) {
    case ACAL_PFNC_MONO8: return 8;
    case ACAL_PFNC_MONO10: case ACAL_PFNC_MONO10_PACKED: case ACAL_PFNC_MONO10P: return 10;
    case ACAL_PFNC_MONO12: case ACAL_PFNC_MONO12_PACKED: case ACAL_PFNC_MONO12P: return 12;
    case ACAL_PFNC_MONO16: return 16;
    default: return 0;
  }
}

int acal_mono_unpack(uint32_t f, const uint8_t *src, size_t size, int width, int height, uint8_t *gray, uint16_t *px) {
  int bits = mono_bits(f);
  if (!bits || width <= 0 || height <= 0) return -EINVAL;
  size_t n = (size_t)width * (size_t)height, need;
  int gige = f == ACAL_PFNC_MONO10_PACKED || f == ACAL_PFNC_MONO12_PACKED; /* GigE Vision's: 2 pixels in 3 bytes */
  int stream = f == ACAL_PFNC_MONO10P || f == ACAL_PFNC_MONO12P;          /* PFNC's: LSB-first bit stream */
  if (bits == 8) need = n;
  else if (gige) need = n / 2 * 3 + (n % 2 ? 2 : 0);
  else if (stream) need = (n * (size_t)bits + 7) / 8;
  else need = 2 * n;
  if (size < need) return -EOVERFLOW;
  unsigned mask = (1u << bits) - 1;
  for (size_t i = 0; i < n; i++) {
    unsigned v;
    if (bits == 8) v = src[i];
    else if (gige) {
      const uint8_t *b = src + i / 2 * 3;
      if (bits == 12) v = i % 2 ? (unsigned)b[2] << 4 | b[1] >> 4 : (unsigned)b[0] << 4 | (b[1] & 15u);
      else v = i % 2 ? (unsigned)b[2] << 2 | (b[1] >> 4 & 3u) : (unsigned)b[0] << 2 | (b[1] & 3u);
    } else if (stream) {
      size_t bit = i * (size_t)bits, k = bit / 8;
      uint32_t w = src[k];
      if (k + 1 < need) w |= (uint32_t)src[k + 1] << 8;
      if (k + 2 < need) w |= (uint32_t)src[k + 2] << 16;
      v = (unsigned)(w >> (bit % 8)) & mask;
    } else v = ((unsigned)src[2 * i] | (unsigned)src[2 * i + 1] << 8) & mask;
    if (gray) gray[i] = (uint8_t)(v >> (bits - 8));
    if (px) px[i] = (uint16_t)v;
  }
  return bits;
}

static void say(char *err, size_t errlen, const char *fmt, ...) {
  if (!err || !errlen) return;
  va_list a;
  va_start(a, fmt);
  vsnprintf(err, errlen, fmt, a); /* NOLINT(clang-analyzer-valist.Uninitialized): va_start above; the analyzer misses it here */
  va_end(a);
}

#ifdef ACAL_HAVE_ARAVIS
#include <arv.h>

static const struct { const char *name; uint32_t pfnc; } formats[] = {
  {"Mono8", ACAL_PFNC_MONO8}, {"Mono16", ACAL_PFNC_MONO16}, {"Mono12", ACAL_PFNC_MONO12}, {"Mono12p", ACAL_PFNC_MONO12P},
  {"Mono12Packed", ACAL_PFNC_MONO12_PACKED}, {"Mono10", ACAL_PFNC_MONO10}, {"Mono10p", ACAL_PFNC_MONO10P},
  {"Mono10Packed", ACAL_PFNC_MONO10_PACKED}}; /* in the order a default is chosen */
enum { NFORMATS = sizeof formats / sizeof formats[0] };

/* "a, b, c" of a string array into out (truncated with "..."). */
static void join(const char **v, unsigned n, char *out, size_t len) {
  size_t at = 0;
  out[0] = 0;
  for (unsigned k = 0; k < n && at < len; k++) {
    int w = snprintf(out + at, len - at, "%s%s", k ? ", " : "", v[k]);
    if (w < 0 || (size_t)w >= len - at) { if (len > 4) snprintf(out + len - 4, 4, "..."); return; }
    at += (size_t)w;
  }
  if (!n) snprintf(out, len, "none");
}

/* The reason of a failed call, with Aravis' message; clears e. */
static int failed(acal_aravis *s, GError **e, int code, const char *what, char *err, size_t errlen) {
  say(err, errlen, "aravis:%s: %s: %s", s->name, what, *e ? (*e)->message : "failed");
  g_clear_error(e);
  return code;
}

static void on_control_lost(ArvDevice *d, gpointer data) {
  (void)d;
  ((acal_aravis *)data)->lost = 1; /* from Aravis' heartbeat thread: only a flag */
}

static int start(acal_aravis *s, char *err, size_t errlen) {
  GError *e = NULL;
  arv_camera_start_acquisition(s->camera, &e);
  if (e) return failed(s, &e, -EIO, "AcquisitionStart", err, errlen);
  s->streaming = 1;
  return 0;
}

int acal_aravis_open(acal_aravis *s, const char *name, int width, int height, const char *format, char *err, size_t errlen) {
  memset(s, 0, sizeof *s);
  if (name && !*name) name = NULL;
  snprintf(s->name, sizeof s->name, "%s", name ? name : "");
  if (name && !strncmp(name, "Fake_", 5)) arv_enable_interface("Fake"); /* asked by name only: never "the first camera" */
  GError *e = NULL;
  ArvCamera *c = arv_camera_new(name, &e);
  if (!c) {
    const char *ids[16];
    unsigned n = arv_get_n_devices(), k;
    for (k = 0; k < n && k < 16; k++) ids[k] = arv_get_device_id(k);
    char found[256];
    join(ids, k, found, sizeof found);
    if (name) say(err, errlen, "aravis:%s: camera not found (cameras found: %s)", name, found);
    else say(err, errlen, "aravis: no GenICam camera found");
    g_clear_error(&e);
    return -ENODEV;
  }
  s->camera = c;
  if (!name) { /* the first of Aravis' list, the one opened */
    const char *id = arv_get_n_devices() ? arv_get_device_id(0) : NULL;
    snprintf(s->name, sizeof s->name, "%s", id ? id : "(first camera)");
  }
  g_signal_connect(arv_camera_get_device(c), "control-lost", G_CALLBACK(on_control_lost), s);
  guint n = 0;
  const char **offer = arv_camera_dup_available_pixel_formats_as_strings(c, &n, &e);
  if (e) { g_free(offer); acal_aravis_close(s); return failed(s, &e, -EIO, "PixelFormat", err, errlen); }
  const char *pick = NULL;
  for (int k = 0; k < NFORMATS && !pick; k++)
    for (guint j = 0; j < n && !pick; j++)
      if (format ? !strcmp(format, formats[k].name) && !strcmp(offer[j], format) : !strcmp(offer[j], formats[k].name)) pick = formats[k].name;
  if (!pick) {
    char list[256];
    join(offer, n, list, sizeof list);
    int ours = 0;
    for (int k = 0; k < NFORMATS; k++) ours |= format && !strcmp(format, formats[k].name);
    if (format && !ours) say(err, errlen, "aravis:%s: pixel format %s is not one we read (Mono8, Mono10, Mono10p, Mono10Packed, Mono12, Mono12p, Mono12Packed, Mono16)", s->name, format);
    else if (format) say(err, errlen, "aravis:%s: the camera does not offer pixel format %s (it offers %s)", s->name, format, list);
    else say(err, errlen, "aravis:%s: the camera offers no Mono pixel format (it offers %s)", s->name, list);
    g_free(offer);
    acal_aravis_close(s);
    return -ENOTSUP;
  }
  g_free(offer);
  arv_camera_set_pixel_format_from_string(c, pick, &e);
  if (!e) s->pixelformat = (uint32_t)arv_camera_get_pixel_format(c, &e);
  if (e) { acal_aravis_close(s); return failed(s, &e, -EIO, pick, err, errlen); }
  s->bits = mono_bits(s->pixelformat);
  snprintf(s->format, sizeof s->format, "%s", pick);
  if (!s->bits) { say(err, errlen, "aravis:%s: the camera set pixel format 0x%08x for %s", s->name, (unsigned)s->pixelformat, pick); acal_aravis_close(s); return -ENOTSUP; }
  /* the region: the size asked, within the camera's bounds and steps */
  gint wmin = 0, wmax = 0, hmin = 0, hmax = 0;
  arv_camera_get_width_bounds(c, &wmin, &wmax, &e);
  if (!e) arv_camera_get_height_bounds(c, &hmin, &hmax, &e);
  gint wstep = e ? 1 : arv_camera_get_width_increment(c, NULL), hstep = e ? 1 : arv_camera_get_height_increment(c, NULL);
  if (e) { acal_aravis_close(s); return failed(s, &e, -EIO, "Width/Height bounds", err, errlen); }
  gint w = width < wmin ? wmin : width > wmax ? wmax : width, h = height < hmin ? hmin : height > hmax ? hmax : height;
  if (wstep > 1) w -= (w - wmin) % wstep;
  if (hstep > 1) h -= (h - hmin) % hstep;
  arv_camera_set_region(c, 0, 0, w, h, &e);
  if (!e) arv_camera_get_region(c, NULL, NULL, &w, &h, &e);
  if (e) { acal_aravis_close(s); return failed(s, &e, -EIO, "region", err, errlen); }
  s->width = w; s->height = h;
  if (w <= 0 || h <= 0 || w > 65535 || h > 65535) {
    say(err, errlen, "aravis:%s: the camera set an unusable region (%dx%d)", s->name, w, h);
    acal_aravis_close(s); return -EIO;
  }
  arv_camera_set_acquisition_mode(c, ARV_ACQUISITION_MODE_CONTINUOUS, &e);
  if (e) { acal_aravis_close(s); return failed(s, &e, -EIO, "AcquisitionMode", err, errlen); }
  arv_camera_clear_triggers(c, &e); /* free-running; a camera without trigger features is */
  g_clear_error(&e);
  guint payload = arv_camera_get_payload(c, &e);
  if (e) { acal_aravis_close(s); return failed(s, &e, -EIO, "PayloadSize", err, errlen); }
  ArvDevice *dev = arv_camera_get_device(c);
  if (ARV_IS_GV_DEVICE(dev)) { /* the kernel's packet socket sees no loopback stream (a simulated GigE camera) */
    GInetAddress *ip = g_inet_socket_address_get_address(G_INET_SOCKET_ADDRESS(arv_gv_device_get_device_address(ARV_GV_DEVICE(dev))));
    if (g_inet_address_get_is_loopback(ip)) arv_gv_device_set_stream_options(ARV_GV_DEVICE(dev), ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
  }
  ArvStream *st = arv_camera_create_stream(c, NULL, NULL, &e);
  if (!st) { acal_aravis_close(s); return failed(s, &e, -EIO, "stream", err, errlen); }
  s->stream = st;
  s->payload = payload;
  for (int k = 0; k < ACAL_ARAVIS_BUFFERS; k++) arv_stream_push_buffer(st, arv_buffer_new_allocate(payload));
  int r = start(s, err, errlen);
  if (r) acal_aravis_close(s);
  return r;
}

int acal_aravis_set_exposure(acal_aravis *s, double us, char *err, size_t errlen) {
  if (!s->camera) return -EBADF;
  GError *e = NULL;
  if (arv_camera_is_exposure_auto_available(s->camera, NULL)) arv_camera_set_exposure_time_auto(s->camera, ARV_AUTO_OFF, &e);
  if (!e) arv_camera_set_exposure_time(s->camera, us, &e);
  double set = e ? 0 : arv_camera_get_exposure_time(s->camera, &e);
  if (e) return failed(s, &e, -EIO, "ExposureTime", err, errlen);
  return (int)(set + 0.5);
}

int acal_aravis_set_trigger(acal_aravis *s, const char *source, char *err, size_t errlen) {
  if (!s->camera) return -EBADF;
  GError *e = NULL;
  if (source) {
    guint n = 0;
    const char **offer = arv_camera_dup_available_trigger_sources(s->camera, &n, &e);
    int ok = 0;
    for (guint k = 0; k < n; k++) ok |= !strcmp(offer[k], source);
    char list[256];
    join(offer, n, list, sizeof list);
    g_free(offer);
    g_clear_error(&e);
    if (!ok) { say(err, errlen, "aravis:%s: no trigger source %s (it offers %s)", s->name, source, list); return -ENOTSUP; }
  }
  /* trigger features are locked while streaming on many cameras */
  if (s->streaming) { arv_camera_stop_acquisition(s->camera, NULL); s->streaming = 0; }
  if (source) arv_camera_set_trigger(s->camera, source, &e);
  else arv_camera_clear_triggers(s->camera, &e);
  if (e) return failed(s, &e, -EIO, source ? source : "TriggerMode Off", err, errlen);
  s->software_trigger = source && !strcmp(source, "Software");
  acal_aravis_flush(s);
  return start(s, err, errlen);
}

static int grab(acal_aravis *s, uint8_t *gray, uint16_t *px, size_t capacity, int timeout_ms, char *err, size_t errlen) {
  if (!s->camera || !s->stream) return -EBADF;
  size_t need = (size_t)s->width * (size_t)s->height;
  if (need > capacity) {
    say(err, errlen, "aravis:%s: a %dx%d frame (%zu pixels) does not fit the caller's %zu-pixel buffer", s->name, s->width, s->height, need, capacity);
    return -EOVERFLOW;
  }
  if (s->lost) { say(err, errlen, "aravis:%s: camera unplugged (control lost)", s->name); return -ENODEV; }
  GError *e = NULL;
  if (s->software_trigger) {
    arv_camera_software_trigger(s->camera, &e);
    if (e) return failed(s, &e, s->lost ? -ENODEV : -EIO, "TriggerSoftware", err, errlen);
  }
  ArvBuffer *b = arv_stream_timeout_pop_buffer(s->stream, timeout_ms < 0 ? G_MAXUINT64 : (guint64)timeout_ms * 1000u);
  if (!b) {
    if (s->lost) { say(err, errlen, "aravis:%s: camera unplugged (control lost)", s->name); return -ENODEV; }
    say(err, errlen, "aravis:%s: no frame within %d ms", s->name, timeout_ms);
    return -ETIMEDOUT;
  }
  int r = 0;
  ArvBufferStatus st = arv_buffer_get_status(b);
  if (st != ARV_BUFFER_STATUS_SUCCESS) {
    say(err, errlen, "aravis:%s: incomplete frame (buffer status %d)", s->name, (int)st);
    r = -EAGAIN;
  } else {
    size_t size = 0;
    const uint8_t *d = arv_buffer_get_data(b, &size);
    if (!size && s->fill) size = s->payload; /* the simulated camera counts only its own patterns' bytes */
    int w = arv_buffer_get_image_width(b), h = arv_buffer_get_image_height(b);
    uint32_t pf = (uint32_t)arv_buffer_get_image_pixel_format(b);
    if (w != s->width || h != s->height || pf != s->pixelformat) {
      say(err, errlen, "aravis:%s: a %dx%d frame in format 0x%08x, not the %dx%d %s set", s->name, w, h, (unsigned)pf, s->width, s->height, s->format);
      r = -EIO;
    } else if (acal_mono_unpack(pf, d, size, w, h, gray, px) < 0) {
      say(err, errlen, "aravis:%s: a %zu-byte frame, short of %dx%d %s", s->name, size, w, h, s->format);
      r = -EIO;
    }
    uint64_t fid = arv_buffer_get_frame_id(b);
    if (s->frames && fid > s->last_frame_id + 1) s->frame_gaps++;
    s->last_frame_id = fid;
    s->last_timestamp_us = arv_buffer_get_system_timestamp(b) / 1000u;
    s->last_device_timestamp_ns = arv_buffer_get_timestamp(b);
    s->frames++;
  }
  arv_stream_push_buffer(s->stream, b);
  return r;
}

int acal_aravis_grab(acal_aravis *s, uint8_t *gray, size_t capacity, int timeout_ms, char *err, size_t errlen) {
  return grab(s, gray, NULL, capacity, timeout_ms, err, errlen);
}

int acal_aravis_grab16(acal_aravis *s, uint16_t *px, size_t capacity, int timeout_ms, char *err, size_t errlen) {
  return grab(s, NULL, px, capacity, timeout_ms, err, errlen);
}

int acal_aravis_flush(acal_aravis *s) {
  if (!s->stream) return -EBADF;
  if (s->lost) return -ENODEV;
  int n = 0;
  for (ArvBuffer *b; n < 4 * ACAL_ARAVIS_BUFFERS && (b = arv_stream_try_pop_buffer(s->stream)); n++) {
    if (arv_buffer_get_status(b) == ARV_BUFFER_STATUS_SUCCESS) s->last_frame_id = arv_buffer_get_frame_id(b); /* dropped on purpose: not a gap */
    arv_stream_push_buffer(s->stream, b);
  }
  return n;
}

void acal_aravis_close(acal_aravis *s) {
  if (!s->camera) return;
  if (s->streaming) arv_camera_stop_acquisition(s->camera, NULL);
  s->streaming = 0;
  g_signal_handlers_disconnect_by_data(arv_camera_get_device(s->camera), s);
  g_clear_object(&s->stream);
  g_clear_object(&s->camera);
}

static void fill_trampoline(ArvBuffer *b, void *data, guint32 exposure_us, guint32 gain, ArvPixelFormat pf) {
  (void)exposure_us; (void)gain;
  acal_aravis *s = data;
  uint8_t *px = (uint8_t *)arv_buffer_get_data(b, NULL); /* the frame being filled, one of ours: payload bytes */
  s->fill(s->fill_ctx, px, s->payload, arv_buffer_get_image_width(b), arv_buffer_get_image_height(b), (uint32_t)pf);
}

int acal_aravis_fake_fill(acal_aravis *s, acal_aravis_fill_fn fill, void *ctx, char *err, size_t errlen) {
  if (!s->camera) return -EBADF;
  ArvDevice *d = arv_camera_get_device(s->camera);
  if (!ARV_IS_FAKE_DEVICE(d)) { say(err, errlen, "aravis:%s: not Aravis' simulated camera (Fake_N)", s->name); return -ENOTSUP; }
  s->fill = fill;
  s->fill_ctx = ctx;
  arv_fake_camera_set_fill_pattern(arv_fake_device_get_fake_camera(ARV_FAKE_DEVICE(d)), fill_trampoline, s);
  return 0;
}

#else /* built without Aravis */
static int none(char *err, size_t errlen) {
  say(err, errlen, "aravis: this build has no Aravis (install libaravis-dev, Debian's, and rebuild)");
  return -ENOTSUP;
}
int acal_aravis_open(acal_aravis *s, const char *name, int width, int height, const char *format, char *err, size_t errlen) {
  (void)name; (void)width; (void)height; (void)format;
  memset(s, 0, sizeof *s);
  return none(err, errlen);
}
int acal_aravis_set_exposure(acal_aravis *s, double us, char *err, size_t errlen) { (void)s; (void)us; return none(err, errlen); }
int acal_aravis_set_trigger(acal_aravis *s, const char *source, char *err, size_t errlen) { (void)s; (void)source; return none(err, errlen); }
int acal_aravis_grab(acal_aravis *s, uint8_t *gray, size_t capacity, int timeout_ms, char *err, size_t errlen) {
  (void)s; (void)gray; (void)capacity; (void)timeout_ms; return none(err, errlen);
}
int acal_aravis_grab16(acal_aravis *s, uint16_t *px, size_t capacity, int timeout_ms, char *err, size_t errlen) {
  (void)s; (void)px; (void)capacity; (void)timeout_ms; return none(err, errlen);
}
int acal_aravis_flush(acal_aravis *s) { (void)s; return -ENOTSUP; }
void acal_aravis_close(acal_aravis *s) { (void)s; }
int acal_aravis_fake_fill(acal_aravis *s, acal_aravis_fill_fn fill, void *ctx, char *err, size_t errlen) {
  (void)s; (void)fill; (void)ctx; return none(err, errlen);
}
#endif
