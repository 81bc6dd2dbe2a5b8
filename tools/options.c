/* SPDX-License-Identifier: Apache-2.0 */
/* The tools' option tables: parsing and --help (options.h). */
#include "options.h"
#include <string.h>

/* Does the table entry's name ("o|out") include the option as written
 * (without its dashes, n bytes)? */
static int name_matches(const char *names, const char *s, size_t n) {
  for (const char *p = names; *p;) {
    const char *e = strchr(p, '|');
    size_t len = e ? (size_t)(e - p) : strlen(p);
    if (len == n && !strncmp(p, s, n)) return 1;
    if (!e) break;
    p = e + 1;
  }
  return 0;
}

static const tool_opt *find(const tool_args *a, const char *s, size_t n) {
  for (int t = 0; t < 6 && a->tables[t]; t++)
    for (const tool_opt *o = a->tables[t]; o->name; o++)
      if (name_matches(o->name, s, n)) return o;
  return NULL;
}

int tool_next_arg(tool_args *a) {
  a->value = a->given = NULL;
  if (a->k >= a->argc) return TOOL_ARGS_END;
  const char *s = a->argv[a->k++];
  if (!a->options_ended && !strcmp(s, "--")) { /* the end of the options */
    a->options_ended = 1;
    if (a->k >= a->argc) return TOOL_ARGS_END;
    s = a->argv[a->k++];
  }
  if (a->options_ended) { a->value = s; return TOOL_ARGS_POSITIONAL; }
  if (s[0] != '-' || !s[1]) { a->value = s; return TOOL_ARGS_POSITIONAL; }
  a->given = s;
  if (!strcmp(s, "-h") || !strcmp(s, "--help")) { tool_print_help(stdout, a); return TOOL_ARGS_HELP; }
  const char *name = s + (s[1] == '-' ? 2 : 1), *eq = s[1] == '-' ? strchr(name, '=') : NULL;
  size_t n = eq ? (size_t)(eq - name) : strlen(name);
  const tool_opt *o = (s[1] == '-' || n == 1) ? find(a, name, n) : NULL;
  if (!o) {
    fprintf(stderr, "%s: unknown option '%.*s' (see --help)\n", a->prog, (int)(name - s + n), s);
    return TOOL_ARGS_ERROR;
  }
  if (!o->arg) {
    if (eq) { fprintf(stderr, "%s: %.*s takes no value (see --help)\n", a->prog, (int)(eq - s), s); return TOOL_ARGS_ERROR; }
    return o->id;
  }
  if (eq) a->value = eq + 1;
  else if (a->k < a->argc) a->value = a->argv[a->k++]; /* taken whatever it looks like: "--focal -3" */
  else { fprintf(stderr, "%s: %s needs a value (see --help)\n", a->prog, s); return TOOL_ARGS_ERROR; }
  return o->id;
}

/* One option's help: "  -o, --out FILE" in the first 23 columns (its own
 * line if longer), then the help's lines. */
static void print_opt(FILE *f, const tool_opt *o) {
  char head[96];
  int n = snprintf(head, sizeof head, " ");
  for (const char *p = o->name; *p && n < (int)sizeof head - 8;) {
    const char *e = strchr(p, '|');
    size_t len = e ? (size_t)(e - p) : strlen(p);
    n += snprintf(head + n, sizeof head - (size_t)n, " %s%.*s%s", len == 1 ? "-" : "--", (int)len, p, e ? "," : "");
    p = e ? e + 1 : p + len;
  }
  if (o->arg) n += snprintf(head + n, sizeof head - (size_t)n, " %s", o->arg);
  const char *h = o->help ? o->help : "";
  if (n > 21) fprintf(f, "%s\n%23s", head, "");
  else fprintf(f, "%-23s", head);
  for (;;) {
    const char *e = strchr(h, '\n');
    size_t len = e ? (size_t)(e - h) : strlen(h);
    fprintf(f, "%.*s\n", (int)len, h);
    if (!e || !e[1]) break;
    h = e + 1;
    fprintf(f, "%23s", "");
  }
}

void tool_print_help(FILE *f, const tool_args *a) {
  if (a->synopsis) fputs(a->synopsis, f);
  fputc('\n', f);
  for (int t = 0; t < 6 && a->tables[t]; t++)
    for (const tool_opt *o = a->tables[t]; o->name; o++) print_opt(f, o);
  static const tool_opt help = {"h|help", NULL, 0, "this text"};
  print_opt(f, &help);
  if (a->epilog) fputs(a->epilog, f);
}
