/* SPDX-License-Identifier: Apache-2.0 */
/* The text formats' number parser (lib/text.c), for programs that read the
 * library's formats or their own the same way: one grammar for every
 * number, so that a value the session reader refuses no other reader takes. */
#ifndef ACAL_TEXT_PUBLIC_H
#define ACAL_TEXT_PUBLIC_H
#include <stddef.h>
#include "acal/config.h"

/* The whole token [s, s+len) must be a finite decimal number (no hex, inf
 * or nan; finite in acal_real). Returns 0 or -1. */
int acal_parse_real(const char *s, size_t len, acal_real *out);

#endif
