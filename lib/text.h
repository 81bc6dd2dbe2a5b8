/* SPDX-License-Identifier: Apache-2.0 */
/* Private: the line-oriented text formats' shared pieces (session, plan). */
#ifndef ACAL_TEXT_H
#define ACAL_TEXT_H
#include <stddef.h>
#include <stdint.h>
#include "acal/config.h"
#include "acal/text.h" /* acal_parse_real() */

#define ACAL_TEXT_MAX_FIELDS 12
/* R of a pose's quaternion q (w x y z), renormalised: 0, or -1 if its norm
 * is off 1 by more than 1e-3 (docs/formats.md). */
int acal_quat_rotation(const acal_real q[4], acal_real R[9]);
/* Split into blank-separated fields, stopping at '#'.  Returns the count, or
 * -1 for more than ACAL_TEXT_MAX_FIELDS fields or a NUL byte. */
int acal_text_split(const char *line, size_t len, const char *f[], size_t flen[]);
int acal_text_is(const char *f, size_t n, const char *word);
/* A non-negative decimal integer of at most 9 digits; 0 or -1. */
int acal_text_index(const char *s, size_t len, int32_t *out);
#endif
