/* SPDX-License-Identifier: Apache-2.0 */
/* Helpers for the test guest, where busybox cannot do these: create a vcan
 * interface over rtnetlink, and end qemu with a status (isa-debug-exit). */
#define _GNU_SOURCE
#include <errno.h>
#include <net/if.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/io.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>

static int vcan_add(const char *name) {
  int fd = socket(AF_NETLINK, SOCK_RAW, NETLINK_ROUTE);
  if (fd < 0) { perror("netlink"); return 1; }
  struct { struct nlmsghdr n; struct ifinfomsg i; char buf[256]; } req;
  memset(&req, 0, sizeof req);
  req.n.nlmsg_len = NLMSG_LENGTH(sizeof req.i);
  req.n.nlmsg_type = RTM_NEWLINK;
  req.n.nlmsg_flags = NLM_F_REQUEST | NLM_F_CREATE | NLM_F_EXCL | NLM_F_ACK;
  req.i.ifi_family = AF_UNSPEC;
  struct rtattr *a = (struct rtattr *)((char *)&req + NLMSG_ALIGN(req.n.nlmsg_len));
  a->rta_type = IFLA_IFNAME; a->rta_len = (unsigned short)RTA_LENGTH(strlen(name) + 1);
  memcpy(RTA_DATA(a), name, strlen(name) + 1);
  req.n.nlmsg_len = NLMSG_ALIGN(req.n.nlmsg_len) + RTA_ALIGN(a->rta_len);
  struct rtattr *li = (struct rtattr *)((char *)&req + req.n.nlmsg_len);
  li->rta_type = IFLA_LINKINFO; li->rta_len = RTA_LENGTH(0);
  struct rtattr *k = (struct rtattr *)((char *)li + RTA_ALIGN(li->rta_len));
  k->rta_type = IFLA_INFO_KIND; k->rta_len = (unsigned short)RTA_LENGTH(5);
  memcpy(RTA_DATA(k), "vcan", 5);
  li->rta_len = (unsigned short)(RTA_ALIGN(li->rta_len) + RTA_ALIGN(k->rta_len));
  req.n.nlmsg_len += RTA_ALIGN(li->rta_len);
  if (send(fd, &req, req.n.nlmsg_len, 0) < 0) { perror("RTM_NEWLINK"); return 1; }
  char buf[1024];
  ssize_t n = recv(fd, buf, sizeof buf, 0);
  struct nlmsghdr *h = (struct nlmsghdr *)buf;
  if (n > 0 && h->nlmsg_type == NLMSG_ERROR) {
    int e = ((struct nlmsgerr *)NLMSG_DATA(h))->error;
    if (e) { fprintf(stderr, "vcan %s: %s\n", name, strerror(-e)); return 1; }
  }
  close(fd);
  return 0;
}

static int link_set(const char *name, int up) {
  int fd = socket(AF_INET, SOCK_DGRAM, 0);
  struct ifreq r;
  memset(&r, 0, sizeof r);
  snprintf(r.ifr_name, sizeof r.ifr_name, "%s", name);
  if (ioctl(fd, SIOCGIFFLAGS, &r) < 0) { perror(name); return 1; }
  if (up) r.ifr_flags |= IFF_UP; else r.ifr_flags &= ~IFF_UP;
  if (ioctl(fd, SIOCSIFFLAGS, &r) < 0) { perror(name); return 1; }
  close(fd);
  return 0;
}

int main(int argc, char **argv) {
  if (argc == 3 && !strcmp(argv[1], "vcan")) return vcan_add(argv[2]) || link_set(argv[2], 1);
  if (argc == 3 && !strcmp(argv[1], "up")) return link_set(argv[2], 1);
  if (argc == 3 && !strcmp(argv[1], "down")) return link_set(argv[2], 0);
  if (argc == 3 && !strcmp(argv[1], "exit")) {
    if (ioperm(0xf4, 4, 1)) { perror("ioperm"); return 1; }
    outb((unsigned char)atoi(argv[2]), 0xf4);
    return 0;
  }
  fprintf(stderr, "usage: vmtool vcan NAME | up NAME | down NAME | exit CODE\n");
  return 2;
}
