/* activecal compile-time configuration: scalar type and capacity limits.
 *
 * Every buffer of the library lives in caller-owned structs whose sizes follow
 * from these limits.  Override them with -D on the compiler command line; the
 * library and every program that includes its headers must be built with the
 * same values (acal_problem_init() checks it, see ACAL_ABI).
 */
#ifndef ACAL_CONFIG_H
#define ACAL_CONFIG_H

#include <stddef.h>
#include <stdint.h>

/* ACAL_REAL_FLOAT=1 selects single precision (Cortex-M4F); default double. */
#if defined(ACAL_REAL_FLOAT) && ACAL_REAL_FLOAT
typedef float acal_real;
#define ACAL_REAL_IS_FLOAT 1
#define ACAL_EPS 1.1920929e-07f
#else
typedef double acal_real;
#define ACAL_REAL_IS_FLOAT 0
#define ACAL_EPS 2.220446049250313e-16
#endif

/* Tracked world points (3 unknowns each). Firmware-sized default. */
#ifndef ACAL_MAX_POINTS
#define ACAL_MAX_POINTS 32
#endif

/* Robot stations, station 0 included. */
#ifndef ACAL_MAX_STATIONS
#define ACAL_MAX_STATIONS 256
#endif

/* Observations (one point seen at one station). */
#ifndef ACAL_MAX_OBS
#define ACAL_MAX_OBS (ACAL_MAX_POINTS * ACAL_MAX_STATIONS)
#endif

/* Stations the start from rotated stations uses at most (the first that
 * share 8 or more points with its reference and are rotated against it). */
#ifndef ACAL_MAX_START_STATIONS
#define ACAL_MAX_START_STATIONS 32
#endif

/* Camera and hand-eye parameters: u0 v0 fx fy k1 p1 p2, rotation (3), t_cg (3). */
#define ACAL_NUM_GLOBAL 13

#if ACAL_MAX_POINTS < 1 || ACAL_MAX_POINTS > 65535
#error "ACAL_MAX_POINTS must be in 1..65535"
#endif
#if ACAL_MAX_STATIONS < 2 || ACAL_MAX_STATIONS > 65535
#error "ACAL_MAX_STATIONS must be in 2..65535"
#endif
#if ACAL_MAX_START_STATIONS < 2 || ACAL_MAX_START_STATIONS > 255
#error "ACAL_MAX_START_STATIONS must be in 2..255"
#endif

/* Fingerprint of the limits a translation unit was compiled with; the library
 * compares the caller's value with its own so that mismatched -D flags give an
 * error instead of a silent struct-layout disagreement. */
#define ACAL_ABI \
  ((uint32_t)ACAL_MAX_POINTS ^ ((uint32_t)ACAL_MAX_STATIONS << 16) ^ \
   ((uint32_t)sizeof(acal_real) << 28) ^ (uint32_t)ACAL_MAX_OBS * 2654435761u ^ \
   (uint32_t)ACAL_MAX_START_STATIONS * 40503u)

#endif
