/* SPDX-License-Identifier: Apache-2.0 */
/* Included before every source of the extension (-include): the tools'
 * helpers print their messages ("path:line: reason", warnings) to stderr;
 * here stderr is a stream the extension points at a buffer for each call, so
 * that the messages become the exception's text and the result's warnings. */
#ifndef ACAL_PY_REDIRECT_H
#define ACAL_PY_REDIRECT_H
#include <stdio.h>
extern FILE *acal_py_err;
#undef stderr
#define stderr acal_py_err
#endif
