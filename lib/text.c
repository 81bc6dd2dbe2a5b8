/* SPDX-License-Identifier: Apache-2.0 */
/* Shared pieces of the line-oriented text formats. */
#include "text.h"
#include "acal_math.h"
#include <string.h>

static int is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

int acal_text_split(const char *line, size_t len, const char *f[], size_t flen[]) {
  int n = 0;
  size_t k = 0;
  for (size_t i = 0; i < len; i++) if (line[i] == '\0') return -1;
  while (k < len && line[k] != '#') {
    if (is_blank(line[k])) { k++; continue; }
    size_t b = k;
    while (k < len && !is_blank(line[k]) && line[k] != '#') k++;
    if (n == ACAL_TEXT_MAX_FIELDS) return -1;
    f[n] = line + b; flen[n] = k - b; n++;
  }
  return n;
}

int acal_text_is(const char *f, size_t n, const char *word) {
  size_t w = strlen(word);
  return n == w && memcmp(f, word, w) == 0;
}

int acal_text_index(const char *s, size_t len, int32_t *out) {
  if (len == 0 || len > 9) return -1;
  int32_t v = 0;
  for (size_t k = 0; k < len; k++) {
    if (s[k] < '0' || s[k] > '9') return -1;
    v = v * 10 + (s[k] - '0');
  }
  *out = v;
  return 0;
}

/* acal_parse_real(): the number format of every text format. */
int acal_parse_real(const char *s, size_t len, acal_real *out) {
  /* Decimal only (no hex, inf or nan): strtod would pull malloc into newlib. */
  size_t k = 0;
  int neg = 0;
  if (k < len && (s[k] == '+' || s[k] == '-')) neg = (s[k++] == '-');
  uint64_t mant = 0;
  int digits = 0, exp10 = 0, any = 0, frac = 0;
  /* digits, then at most one '.' and the fraction's digits: 19 significant
   * digits are kept, an integer digit beyond them scales by 10 */
  for (; k < len; k++) {
    if (s[k] >= '0' && s[k] <= '9') {
      any = 1;
      if (digits < 19) { mant = mant * 10 + (uint64_t)(s[k] - '0'); if (mant) digits++; exp10 -= frac; }
      else exp10 += !frac;
    } else if (s[k] == '.' && !frac) {
      frac = 1;
    } else {
      break;
    }
  }
  if (!any) return -1;
  if (k < len && (s[k] == 'e' || s[k] == 'E')) {
    k++;
    int eneg = 0, e = 0, edig = 0;
    if (k < len && (s[k] == '+' || s[k] == '-')) eneg = (s[k++] == '-');
    while (k < len && s[k] >= '0' && s[k] <= '9') {
      if (e < 10000) e = e * 10 + (s[k] - '0');
      edig = 1; k++;
    }
    if (!edig) return -1;
    exp10 += eneg ? -e : e;
  }
  if (k != len) return -1;
  acal_real x = (acal_real)mant;
  if (mant != 0) {
    if (exp10 > 400) return -1;
    if (exp10 < -400) x = 0;
    /* split the power so that 10^exp10 itself cannot overflow in float */
    else if (exp10 < 0) { int h = exp10 / 2; x = x * R_POW(R_C(10), (acal_real)h) * R_POW(R_C(10), (acal_real)(exp10 - h)); }
    else if (exp10 > 0) x *= R_POW(R_C(10), (acal_real)exp10);
  }
  if (!acal_isfinite(x)) return -1;
  *out = neg ? -x : x;
  return 0;
}
