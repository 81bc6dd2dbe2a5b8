/* SPDX-License-Identifier: Apache-2.0 */
/* SocketCAN transport: raw socket, filters for our identifiers, error frames. */
#include <errno.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include "acal_linux.h"
/* struct can_frame's payload length is `len` (Linux 5.11 renamed it; can_dlc
 * is the deprecated alias): any use of the old name below fails to compile. */
#define can_dlc can_dlc_is_deprecated_use_len

int acal_socketcan_open(acal_socketcan *s, const char *ifname, const acal_can_ids *ids, char *err, size_t errlen) {
  memset(s, 0, sizeof *s);
  s->fd = -1;
  if (!ifname || strlen(ifname) >= IFNAMSIZ) {
    if (err) snprintf(err, errlen, "CAN interface name missing or too long");
    return -EINVAL;
  }
  snprintf(s->ifname, sizeof s->ifname, "%s", ifname);
  int fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    int e = errno;
    if (err) snprintf(err, errlen, "CAN socket: %s (kernel without CAN support? modprobe can-raw)", strerror(e));
    return -e;
  }
  struct ifreq ifr;
  memset(&ifr, 0, sizeof ifr);
  snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    int e = errno;
    if (err) snprintf(err, errlen, "CAN interface %s: %s (ip link set %s up type can bitrate 500000)", ifname, strerror(e), ifname);
    close(fd);
    return -e;
  }
  struct can_filter flt[ACAL_CAN_MSG_COUNT];
  int n = 0;
  for (int m = 0; m < ACAL_CAN_MSG_COUNT; m++) {
    uint32_t id = acal_can_id(ids, (acal_can_msg)m);
    if (!id) continue;
    flt[n].can_id = id;
    flt[n].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG; /* standard data frames of exactly this id */
    n++;
  }
  can_err_mask_t em = CAN_ERR_MASK;
  if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (socklen_t)(sizeof flt[0] * (size_t)n)) < 0 ||
      setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, sizeof em) < 0) {
    int e = errno;
    if (err) snprintf(err, errlen, "CAN filters on %s: %s", ifname, strerror(e));
    close(fd);
    return -e;
  }
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
    int e = errno;
    if (err) snprintf(err, errlen, "CAN bind %s: %s", ifname, strerror(e));
    close(fd);
    return -e;
  }
  s->fd = fd;
  return 0;
}

int acal_socketcan_send(acal_socketcan *s, const acal_can_frame *f) {
  struct can_frame cf;
  memset(&cf, 0, sizeof cf);
  if (f->len > CAN_MAX_DLEN || f->id > CAN_SFF_MASK) return -EINVAL;
  cf.can_id = f->id;
  cf.len = f->len;
  memcpy(cf.data, f->data, f->len);
  for (int tries = 0;; tries++) {
    ssize_t n = write(s->fd, &cf, sizeof cf);
    if (n == (ssize_t)sizeof cf) return 0;
    if (n >= 0) return -EIO;
    /* a full transmit queue drains in a frame time or so */
    if (errno == ENOBUFS && tries < 100) { usleep(1000); continue; }
    if (errno == EINTR) continue;
    return -errno;
  }
}

int acal_socketcan_recv(acal_socketcan *s, acal_can_frame *f, int timeout_ms) {
  struct pollfd p = {s->fd, POLLIN, 0};
  int r;
  do r = poll(&p, 1, timeout_ms); while (r < 0 && errno == EINTR);
  if (r < 0) return -errno;
  if (r == 0) return 0;
  if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    int e = 0;
    socklen_t l = sizeof e;
    getsockopt(s->fd, SOL_SOCKET, SO_ERROR, &e, &l);
    return e ? -e : -ENETDOWN;
  }
  struct can_frame cf;
  ssize_t n = read(s->fd, &cf, sizeof cf);
  if (n < 0) return -errno;
  if (n != (ssize_t)sizeof cf) return -EIO;
  if (cf.can_id & CAN_ERR_FLAG) {
    s->error_frames++;
    s->last_error = cf.can_id & CAN_ERR_MASK;
    return -EIO;
  }
  memset(f, 0, sizeof *f);
  f->id = cf.can_id & CAN_SFF_MASK;
  f->len = cf.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : cf.len;
  memcpy(f->data, cf.data, f->len);
  return 1;
}

void acal_socketcan_close(acal_socketcan *s) {
  if (s->fd >= 0) close(s->fd);
  s->fd = -1;
}
