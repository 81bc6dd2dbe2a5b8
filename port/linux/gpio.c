/* SPDX-License-Identifier: Apache-2.0 */
/* GPIO lines through libgpiod 1.6: trigger/strobe and status outputs, a
 * start-button input with edge events. */
#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "acal_linux.h"

static const char *consumer = "activecal";

int acal_gpio_parse(const char *spec, char *chip, size_t chiplen, unsigned *offset) {
  const char *c = spec ? strrchr(spec, ':') : NULL;
  if (!c || c == spec || !c[1] || (size_t)(c - spec) >= chiplen) return -EINVAL;
  char *end;
  unsigned long v = strtoul(c + 1, &end, 10);
  if (*end || v > 1023) return -EINVAL;
  memcpy(chip, spec, (size_t)(c - spec));
  chip[c - spec] = 0;
  *offset = (unsigned)v;
  return 0;
}

static int open_line(acal_gpio_line *g, const char *chip, unsigned offset, char *err, size_t errlen) {
  memset(g, 0, sizeof *g);
  g->chip = gpiod_chip_open_lookup(chip); /* name, path, label or number */
  if (!g->chip) { int e = errno ? errno : ENODEV; if (err) snprintf(err, errlen, "GPIO chip %s: %s", chip, strerror(e)); return -e; }
  g->line = gpiod_chip_get_line(g->chip, offset);
  if (!g->line) {
    int e = errno ? errno : EINVAL;
    if (err) snprintf(err, errlen, "GPIO %s line %u: %s (the chip has %u lines)", chip, offset, strerror(e), gpiod_chip_num_lines(g->chip));
    gpiod_chip_close(g->chip); g->chip = NULL; return -e;
  }
  return 0;
}

int acal_gpio_open_output(acal_gpio_line *g, const char *chip, unsigned offset, int initial, char *err, size_t errlen) {
  int r = open_line(g, chip, offset, err, errlen);
  if (r) return r;
  if (gpiod_line_request_output(g->line, consumer, initial ? 1 : 0) < 0) {
    int e = errno;
    if (err) snprintf(err, errlen, "GPIO %s line %u as output: %s (in use by %s?)", chip, offset, strerror(e),
                      gpiod_line_consumer(g->line) ? gpiod_line_consumer(g->line) : "another program");
    acal_gpio_close(g); return -e;
  }
  g->output = 1;
  return 0;
}

int acal_gpio_open_input(acal_gpio_line *g, const char *chip, unsigned offset, char *err, size_t errlen) {
  int r = open_line(g, chip, offset, err, errlen);
  if (r) return r;
  if (gpiod_line_request_both_edges_events(g->line, consumer) < 0) {
    int e = errno;
    if (err) snprintf(err, errlen, "GPIO %s line %u as input with edge events: %s", chip, offset, strerror(e));
    acal_gpio_close(g); return -e;
  }
  return 0;
}

int acal_gpio_set(acal_gpio_line *g, int value) {
  if (!g->line || !g->output) return -EBADF;
  return gpiod_line_set_value(g->line, value ? 1 : 0) < 0 ? -errno : 0;
}

int acal_gpio_get(acal_gpio_line *g) {
  if (!g->line) return -EBADF;
  int v = gpiod_line_get_value(g->line);
  return v < 0 ? -errno : v;
}

int acal_gpio_pulse(acal_gpio_line *g, unsigned us) {
  int r = acal_gpio_set(g, 1);
  if (r) return r;
  struct timespec t = {(time_t)(us / 1000000u), (long)(us % 1000000u) * 1000};
  while (nanosleep(&t, &t) < 0 && errno == EINTR) {}
  return acal_gpio_set(g, 0);
}

int acal_gpio_wait_edge(acal_gpio_line *g, int timeout_ms, int *rising) {
  if (!g->line || g->output) return -EBADF;
  struct timespec t = {timeout_ms / 1000, (long)(timeout_ms % 1000) * 1000000L};
  int r = gpiod_line_event_wait(g->line, &t);
  if (r <= 0) return r < 0 ? -errno : 0;
  struct gpiod_line_event ev;
  if (gpiod_line_event_read(g->line, &ev) < 0) return -errno;
  if (rising) *rising = ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE;
  return 1;
}

int acal_gpio_fd(const acal_gpio_line *g) { return g->line && !g->output ? gpiod_line_event_get_fd(g->line) : -1; }

void acal_gpio_close(acal_gpio_line *g) {
  if (g->line) gpiod_line_release(g->line);
  if (g->chip) gpiod_chip_close(g->chip);
  g->line = NULL;
  g->chip = NULL;
}
