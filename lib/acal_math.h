/* SPDX-License-Identifier: Apache-2.0 */
/* Private: the libm names for the configured scalar type. */
#ifndef ACAL_MATH_H
#define ACAL_MATH_H
#include <math.h>
#include "acal/config.h"

#if ACAL_REAL_IS_FLOAT
#define R_SQRT sqrtf
#define R_FABS fabsf
#define R_SIN sinf
#define R_COS cosf
#define R_ATAN2 atan2f
#define R_ASIN asinf
#define R_ACOS acosf
#define R_POW powf
#define R_LOG logf
#define R_EXP expf
#define R_HUGE HUGE_VALF
#else
#define R_SQRT sqrt
#define R_FABS fabs
#define R_SIN sin
#define R_COS cos
#define R_ATAN2 atan2
#define R_ASIN asin
#define R_ACOS acos
#define R_POW pow
#define R_LOG log
#define R_EXP exp
#define R_HUGE HUGE_VAL
#endif
#define R_C(x) ((acal_real)(x))
#define ACAL_PI R_C(3.14159265358979323846)

static inline int acal_isfinite(acal_real x) { return isfinite(x); }
#endif
