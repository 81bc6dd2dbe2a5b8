/* SPDX-License-Identifier: Apache-2.0 */
/* The tools' command lines: one table of options per tool (and per group of
 * options that several tools share), parsed by one loop, with --help made
 * from the same table, so that an option and its help cannot drift apart. */
#ifndef TOOL_OPTIONS_H
#define TOOL_OPTIONS_H
#include <stdio.h>

typedef struct tool_opt {
  const char *name; /* "model" for --model; "o|out" also takes -o */
  const char *arg;  /* the value's name in --help ("M"); NULL: a flag */
  int id;           /* what tool_next_arg() returns for it: > 0, unique among the tables a tool parses */
  const char *help; /* its help, lines separated by '\n' (no indentation) */
} tool_opt;
#define TOOL_OPT_END {NULL, NULL, 0, NULL}

/* Ids of the shared groups (tools' own ids stay below TOOL_OPT_GROUP_BASE). */
#define TOOL_OPT_GROUP_BASE 1000

/* What tool_next_arg() returns besides an option's id. */
enum {
  TOOL_ARGS_END = 0,         /* no more arguments */
  TOOL_ARGS_POSITIONAL = -1, /* a non-option argument, in value */
  TOOL_ARGS_ERROR = -2,      /* unknown option or missing value: said on stderr; exit 2 */
  TOOL_ARGS_HELP = -3        /* -h or --help: the help is printed on stdout; exit 0 */
};

typedef struct tool_args {
  const char *prog;            /* the program's name, for messages */
  const char *synopsis;        /* the help's head: "usage: ..." and a description, '\n'-terminated */
  const tool_opt *tables[6];   /* the tool's table, then the shared groups it takes; NULL after the last */
  const char *epilog;          /* the help's tail (exit statuses, examples); may be NULL */
  int argc;
  char **argv;
  int k;                       /* the next argument's index; start at 1 */
  const char *value;           /* the current option's value (NULL for a flag), or the positional argument */
  const char *given;           /* the current option as written, for messages ("--model") */
  int options_ended;           /* "--" was read: every argument after it is positional */
} tool_args;

/* The next argument: an option's id (its value in a->value: the next
 * argument, or after '=' in --name=value), TOOL_ARGS_POSITIONAL, END, HELP
 * or ERROR.  After "--" every argument is positional. */
int tool_next_arg(tool_args *a);
/* The help: synopsis, every table's options ("  --name ARG" and the help's
 * lines in a second column), then "  -h, --help" and the epilog. */
void tool_print_help(FILE *f, const tool_args *a);

#endif
