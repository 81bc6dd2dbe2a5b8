/* Shared pieces of the line-oriented text formats. */
#include "text.h"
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
