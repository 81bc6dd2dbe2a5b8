/* SPDX-License-Identifier: Apache-2.0 */
/* V4L2 capture: capability check, format negotiation, mmap streaming. */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>
#include <linux/videodev2.h>
#include "acal_linux.h"

static int xioctl(int fd, unsigned long req, void *arg) {
  int r;
  do r = ioctl(fd, req, arg); while (r < 0 && errno == EINTR);
  return r;
}

static void fourcc_text(uint32_t f, char out[5]) {
  for (int k = 0; k < 4; k++) { char c = (char)(f >> (8 * k)); out[k] = (c >= 32 && c < 127) ? c : '?'; }
  out[4] = 0;
}

/* Bytes per pixel of the packed formats acal_to_gray reads; 0 for others. */
static int pixel_bytes(uint32_t fourcc) {
  switch (fourcc) {
    case V4L2_PIX_FMT_GREY: return 1;
    case V4L2_PIX_FMT_YUYV: case V4L2_PIX_FMT_UYVY: return 2;
    case V4L2_PIX_FMT_RGB24: case V4L2_PIX_FMT_BGR24: return 3;
    default: return 0;
  }
}

/* The frame fits `capacity` bytes of grey: 0, or -EOVERFLOW and a reason
 * naming both sizes. */
static int fits(const acal_v4l2 *s, size_t capacity, const char *what, char *err, size_t errlen) {
  size_t need = (size_t)s->width * (size_t)s->height;
  if (need <= capacity) return 0;
  if (err) snprintf(err, errlen, "%s: a %dx%d frame (%zu bytes) does not fit the caller's %zu-byte %s buffer", s->path,
                    s->width, s->height, need, capacity, what);
  return -EOVERFLOW;
}

int acal_to_gray(uint32_t fourcc, const uint8_t *src, int w, int h, int bpl, uint8_t *gray) {
  for (int y = 0; y < h; y++) {
    const uint8_t *r = src + (size_t)y * (size_t)bpl;
    uint8_t *o = gray + (size_t)y * (size_t)w;
    switch (fourcc) {
      case V4L2_PIX_FMT_GREY: memcpy(o, r, (size_t)w); break;
      case V4L2_PIX_FMT_YUYV: for (int x = 0; x < w; x++) o[x] = r[2 * x]; break;
      case V4L2_PIX_FMT_UYVY: for (int x = 0; x < w; x++) o[x] = r[2 * x + 1]; break;
      case V4L2_PIX_FMT_RGB24:
        for (int x = 0; x < w; x++) o[x] = (uint8_t)((77 * r[3 * x] + 150 * r[3 * x + 1] + 29 * r[3 * x + 2]) >> 8);
        break;
      case V4L2_PIX_FMT_BGR24:
        for (int x = 0; x < w; x++) o[x] = (uint8_t)((29 * r[3 * x] + 150 * r[3 * x + 1] + 77 * r[3 * x + 2]) >> 8);
        break;
      default: return -EINVAL;
    }
  }
  return 0;
}

static int offered(int fd, uint32_t want) {
  struct v4l2_fmtdesc d;
  for (unsigned i = 0;; i++) {
    memset(&d, 0, sizeof d);
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd, VIDIOC_ENUM_FMT, &d) < 0) return 0;
    if (d.pixelformat == want) return 1;
  }
}

/* Open path and check that its device capabilities hold `need`: 0, or -errno
 * with the device closed and a reason that names it (`what` it should be). */
static int open_checked(acal_v4l2 *s, const char *path, int flags, uint32_t need, const char *what, char *err, size_t errlen) {
  memset(s, 0, sizeof *s);
  s->fd = -1;
  snprintf(s->path, sizeof s->path, "%s", path);
  int fd = open(path, flags | O_CLOEXEC);
  if (fd < 0) { int e = errno; if (err) snprintf(err, errlen, "%s: %s", path, strerror(e)); return -e; }
  s->fd = fd;
  struct v4l2_capability cap;
  memset(&cap, 0, sizeof cap);
  if (xioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) {
    int e = errno; if (err) snprintf(err, errlen, "%s: not a V4L2 device (%s)", path, strerror(e));
    acal_v4l2_close(s); return -e;
  }
  uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if ((caps & need) != need) {
    if (err) snprintf(err, errlen, "%s (%s): not a %s", path, (const char *)cap.card, what);
    acal_v4l2_close(s); return -ENOTSUP;
  }
  return 0;
}

int acal_v4l2_open(acal_v4l2 *s, const char *path, int width, int height, uint32_t fourcc, int fps, char *err, size_t errlen) {
  int r = open_checked(s, path, O_RDWR | O_NONBLOCK, V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING,
                       "streaming video capture device", err, errlen);
  if (r) return r;
  int fd = s->fd;
  uint32_t pref[] = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_UYVY, V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_BGR24};
  uint32_t pick = 0;
  if (fourcc) pick = offered(fd, fourcc) ? fourcc : 0;
  else for (size_t k = 0; k < sizeof pref / sizeof pref[0] && !pick; k++) if (offered(fd, pref[k])) pick = pref[k];
  if (!pick) {
    char t[5];
    fourcc_text(fourcc, t);
    if (err) snprintf(err, errlen, "%s: offers no format we read (%s)", path, fourcc ? t : "GREY, YUYV, UYVY, RGB24, BGR24");
    acal_v4l2_close(s); return -ENOTSUP;
  }
  struct v4l2_format fmt;
  memset(&fmt, 0, sizeof fmt);
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = (uint32_t)width;
  fmt.fmt.pix.height = (uint32_t)height;
  fmt.fmt.pix.pixelformat = pick;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd, VIDIOC_S_FMT, &fmt) < 0) {
    int e = errno; if (err) snprintf(err, errlen, "%s: VIDIOC_S_FMT: %s", path, strerror(e));
    acal_v4l2_close(s); return -e;
  }
  if (fmt.fmt.pix.pixelformat != pick) {
    if (err) snprintf(err, errlen, "%s: driver changed the format", path);
    acal_v4l2_close(s); return -ENOTSUP;
  }
  s->width = (int)fmt.fmt.pix.width;
  s->height = (int)fmt.fmt.pix.height;
  s->bytesperline = (int)fmt.fmt.pix.bytesperline;
  s->pixelformat = pick;
  /* the conversion reads width pixels from each of height rows bytesperline
   * apart: shorter rows would read past the buffer (and sizes beyond 16 bits
   * would overflow that arithmetic) */
  if (s->width <= 0 || s->height <= 0 || s->width > 65535 || s->height > 65535 ||
      s->bytesperline < s->width * pixel_bytes(pick)) {
    if (err) snprintf(err, errlen, "%s: driver negotiated an unusable format (%dx%d, %d bytes a row)", path, s->width, s->height, s->bytesperline);
    acal_v4l2_close(s); return -EIO;
  }
  if (fps > 0) { /* best effort: not every driver can */
    struct v4l2_streamparm parm;
    memset(&parm, 0, sizeof parm);
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = (uint32_t)fps;
    xioctl(fd, VIDIOC_S_PARM, &parm);
  }
  struct v4l2_requestbuffers rb;
  memset(&rb, 0, sizeof rb);
  rb.count = ACAL_V4L2_BUFFERS;
  rb.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  rb.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd, VIDIOC_REQBUFS, &rb) < 0 || rb.count < 2) {
    int e = errno ? errno : ENOMEM; if (err) snprintf(err, errlen, "%s: VIDIOC_REQBUFS: %s", path, strerror(e));
    acal_v4l2_close(s); return -e;
  }
  s->nbuf = rb.count > ACAL_V4L2_BUFFERS ? ACAL_V4L2_BUFFERS : (int)rb.count;
  for (int i = 0; i < s->nbuf; i++) {
    struct v4l2_buffer b;
    memset(&b, 0, sizeof b);
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = (uint32_t)i;
    if (xioctl(fd, VIDIOC_QUERYBUF, &b) < 0) { int e = errno; if (err) snprintf(err, errlen, "%s: VIDIOC_QUERYBUF: %s", path, strerror(e)); acal_v4l2_close(s); return -e; }
    void *p = mmap(NULL, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, b.m.offset);
    if (p == MAP_FAILED) { int e = errno; if (err) snprintf(err, errlen, "%s: mmap: %s", path, strerror(e)); acal_v4l2_close(s); return -e; }
    s->buf[i].start = p;
    s->buf[i].length = b.length;
    if (xioctl(fd, VIDIOC_QBUF, &b) < 0) { int e = errno; if (err) snprintf(err, errlen, "%s: VIDIOC_QBUF: %s", path, strerror(e)); acal_v4l2_close(s); return -e; }
  }
  enum v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd, VIDIOC_STREAMON, &t) < 0) { int e = errno; if (err) snprintf(err, errlen, "%s: VIDIOC_STREAMON: %s", path, strerror(e)); acal_v4l2_close(s); return -e; }
  s->streaming = 1;
  return 0;
}

/* Dequeue the next filled buffer after a poll that gave revents: 0, -EAGAIN
 * (none ready), or -ENODEV / -errno for a device that is gone. */
static int dequeue(acal_v4l2 *s, short revents, struct v4l2_buffer *b) {
  memset(b, 0, sizeof *b);
  b->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b->memory = V4L2_MEMORY_MMAP;
  if (xioctl(s->fd, VIDIOC_DQBUF, b) == 0) return 0;
  int e = errno;
  if (e == EAGAIN && !(revents & (POLLERR | POLLHUP))) return -EAGAIN;
  if (e == EAGAIN || e == EPIPE || e == EIO || e == EINVAL) e = ENODEV; /* an unplugged device errors instead of delivering */
  return -e;
}

int acal_v4l2_grab(acal_v4l2 *s, uint8_t *gray, size_t capacity, int timeout_ms, char *err, size_t errlen) {
  if (s->fd < 0) return -EBADF;
  int r = fits(s, capacity, "grey", err, errlen);
  if (r) return r;
  struct pollfd p = {s->fd, POLLIN, 0};
  do r = poll(&p, 1, timeout_ms); while (r < 0 && errno == EINTR);
  if (r < 0) { int e = errno; if (err) snprintf(err, errlen, "%s: poll: %s", s->path, strerror(e)); return -e; }
  if (r == 0) { if (err) snprintf(err, errlen, "%s: no frame within %d ms", s->path, timeout_ms); return -ETIMEDOUT; }
  struct v4l2_buffer b;
  r = dequeue(s, p.revents, &b);
  if (r == -EAGAIN) return r;
  if (r) {
    if (err) snprintf(err, errlen, "%s: device gone (%s)", s->path, strerror(-r));
    return r;
  }
  int ret = 0;
  if (b.index >= (uint32_t)s->nbuf || (size_t)s->bytesperline * (size_t)s->height > s->buf[b.index].length) ret = -EIO;
  else if (!(b.flags & V4L2_BUF_FLAG_ERROR)) ret = acal_to_gray(s->pixelformat, s->buf[b.index].start, s->width, s->height, s->bytesperline, gray);
  else ret = -EAGAIN;
  if (s->frames && b.sequence != s->last_sequence + 1) s->sequence_gaps++;
  s->last_sequence = b.sequence;
  s->last_timestamp_us = (uint64_t)b.timestamp.tv_sec * 1000000u + (uint64_t)b.timestamp.tv_usec;
  s->frames++;
  if (xioctl(s->fd, VIDIOC_QBUF, &b) < 0) {
    int e = errno;
    if (err) snprintf(err, errlen, "%s: device gone (%s)", s->path, strerror(e));
    return -(e == ENODEV || e == EIO || e == EINVAL ? ENODEV : e);
  }
  if (ret == -EINVAL && err) snprintf(err, errlen, "%s: cannot convert the format to grey", s->path);
  return ret;
}

int acal_v4l2_output_open(acal_v4l2 *s, const char *path, int width, int height, char *err, size_t errlen) {
  int r = open_checked(s, path, O_RDWR, V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_READWRITE, "video output with write()", err, errlen);
  if (r) return r;
  int fd = s->fd;
  struct v4l2_format fmt;
  memset(&fmt, 0, sizeof fmt);
  fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  fmt.fmt.pix.width = (uint32_t)width;
  fmt.fmt.pix.height = (uint32_t)height;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  fmt.fmt.pix.bytesperline = (uint32_t)width;
  fmt.fmt.pix.sizeimage = (uint32_t)width * (uint32_t)height;
  if (xioctl(fd, VIDIOC_S_FMT, &fmt) < 0) {
    int e = errno; if (err) snprintf(err, errlen, "%s: VIDIOC_S_FMT (output): %s", path, strerror(e));
    acal_v4l2_close(s); return -e;
  }
  if (fmt.fmt.pix.pixelformat != V4L2_PIX_FMT_GREY || fmt.fmt.pix.width != (uint32_t)width ||
      fmt.fmt.pix.height != (uint32_t)height || fmt.fmt.pix.sizeimage != (uint32_t)width * (uint32_t)height) {
    if (err) snprintf(err, errlen, "%s: the driver will not take %dx%d GREY", path, width, height);
    acal_v4l2_close(s); return -ENOTSUP;
  }
  s->width = width;
  s->height = height;
  s->bytesperline = width;
  s->pixelformat = V4L2_PIX_FMT_GREY;
  return 0;
}

int acal_v4l2_put(acal_v4l2 *s, const uint8_t *gray, size_t length, char *err, size_t errlen) {
  if (s->fd < 0) return -EBADF;
  int r = fits(s, length, "frame", err, errlen);
  if (r) return r;
  size_t n = (size_t)s->width * (size_t)s->height, done = 0;
  while (done < n) {
    ssize_t w = write(s->fd, gray + done, n - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      int e = w < 0 ? errno : EIO;
      if (err) snprintf(err, errlen, "%s: write: %s", s->path, strerror(e));
      return -e;
    }
    done += (size_t)w;
  }
  s->frames++;
  return 0;
}

int acal_v4l2_flush(acal_v4l2 *s) {
  if (s->fd < 0) return -EBADF;
  int n = 0;
  for (; n < 4 * ACAL_V4L2_BUFFERS; n++) { /* bounded: a fast camera refills while we drain */
    struct pollfd p = {s->fd, POLLIN, 0};
    if (poll(&p, 1, 0) <= 0) break;
    struct v4l2_buffer b;
    int r = dequeue(s, p.revents, &b);
    if (r == -EAGAIN) break;
    if (r) return r;
    s->last_sequence = b.sequence; /* dropped on purpose: not a gap */
    if (xioctl(s->fd, VIDIOC_QBUF, &b) < 0) return -ENODEV;
  }
  return n;
}

void acal_v4l2_close(acal_v4l2 *s) {
  if (s->fd < 0) return;
  if (s->streaming) {
    enum v4l2_buf_type t = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(s->fd, VIDIOC_STREAMOFF, &t);
    s->streaming = 0;
  }
  for (int i = 0; i < s->nbuf; i++)
    if (s->buf[i].start) munmap(s->buf[i].start, s->buf[i].length);
  s->nbuf = 0;
  close(s->fd);
  s->fd = -1;
}
