/* SPDX-License-Identifier: Apache-2.0 */
/* activecal compile-time configuration: scalar type and capacity limits.
 *
 * Every buffer of the library lives in caller-owned structs whose sizes follow
 * from these limits.  Override them with -D on the compiler command line; the
 * library and every program that includes its headers must be built with the
 * same values (the init functions of those structs check it, see ACAL_ABI; the
 * pkg-config files carry the installed library's values).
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

/* Rigid targets of known geometry (a calibration board): 6 unknowns each,
 * 7 with a free scale (docs/formats.md, "target").  0 leaves the targets'
 * code out. */
#ifndef ACAL_MAX_TARGETS
#define ACAL_MAX_TARGETS 4
#endif
/* Arrays by target, at least one element to be valid C. */
#define ACAL_TARGET_SLOTS (ACAL_MAX_TARGETS > 0 ? ACAL_MAX_TARGETS : 1)

/* Observations (one point seen at one station). */
#ifndef ACAL_MAX_OBS
#define ACAL_MAX_OBS (ACAL_MAX_POINTS * ACAL_MAX_STATIONS)
#endif

/* Blob detection and tracking (acal/blob.h): the largest frame, the runs of
 * dark pixels in one frame or region of interest, the sub-pixel edge points
 * per blob used by the ellipse fit, the tracked points, and the tracks that
 * propose shifts in acal_tracker_relocate() (bounds its cost). */
#ifndef ACAL_MAX_FRAME_WIDTH
#define ACAL_MAX_FRAME_WIDTH 2048
#endif
#ifndef ACAL_MAX_FRAME_HEIGHT
#define ACAL_MAX_FRAME_HEIGHT 2048
#endif
#ifndef ACAL_MAX_RUNS
#define ACAL_MAX_RUNS 8192
#endif
#ifndef ACAL_MAX_EDGE
#define ACAL_MAX_EDGE 1024
#endif
#ifndef ACAL_MAX_TRACKS
#define ACAL_MAX_TRACKS ACAL_MAX_POINTS
#endif
#ifndef ACAL_RELOCATE_TRACKS
#define ACAL_RELOCATE_TRACKS 16
#endif

/* The start from rotated stations (lib/start_rotated.c and the parts it
 * drives: start_twoview.c, start_affine.c, start_handeye.c): 1 builds it, 0
 * leaves it out (12 KiB of flash on the M4F and its workspace; a firmware running the
 * active procedure makes pure translations and needs only the closed-form
 * start).  ACAL_MAX_START_STATIONS bounds the stations it uses. */
#ifndef ACAL_ROTATED_START
#define ACAL_ROTATED_START 1
#endif
#ifndef ACAL_MAX_START_STATIONS
#define ACAL_MAX_START_STATIONS 32
#endif

/* The next-best-station planner (acal_plan_information, lib/plan_info.c): 1
 * builds it, 0 leaves its code out (4 KiB of flash at -Os; the active
 * procedure then plans with the grid planner, acal_plan_motions()).  The
 * structs keep their layout either way, so it is not part of ACAL_ABI; a call
 * into a library built without it returns ACAL_ERR_NOT_BUILT. */
#ifndef ACAL_PLAN_INFO
#define ACAL_PLAN_INFO 1
#endif
#if ACAL_PLAN_INFO != 0 && ACAL_PLAN_INFO != 1
#error "ACAL_PLAN_INFO must be 0 or 1"
#endif

/* The covariance with the robot's pose noise modelled
 * (acal_covariance_robot_noise, lib/covariance.c): 1 builds it, 0 leaves its
 * code out (2.4 KiB of flash at -Os; the station-clustered covariance stays).
 * Not part of ACAL_ABI either; a call into a library built without it returns
 * ACAL_ERR_NOT_BUILT. */
#ifndef ACAL_ROBOT_NOISE
#define ACAL_ROBOT_NOISE 1
#endif
#if ACAL_ROBOT_NOISE != 0 && ACAL_ROBOT_NOISE != 1
#error "ACAL_ROBOT_NOISE must be 0 or 1"
#endif

/* Candidate stations the information planner (acal_plan_information) may
 * choose from: one bit each in acal_info_work. */
#ifndef ACAL_MAX_CANDIDATES
#define ACAL_MAX_CANDIDATES 1024
#endif
#if ACAL_MAX_CANDIDATES < 1 || ACAL_MAX_CANDIDATES > 1048576
#error "ACAL_MAX_CANDIDATES must be in 1..2^20"
#endif

#if ACAL_ROTATED_START != 0 && ACAL_ROTATED_START != 1
#error "ACAL_ROTATED_START must be 0 or 1"
#endif
#if ACAL_MAX_START_STATIONS < 2 || ACAL_MAX_START_STATIONS > 255
#error "ACAL_MAX_START_STATIONS must be in 2..255"
#endif
#if ACAL_MAX_POINTS < 1 || ACAL_MAX_POINTS > 65535
#error "ACAL_MAX_POINTS must be in 1..65535"
#endif
#if ACAL_MAX_STATIONS < 2 || ACAL_MAX_STATIONS > 65535
#error "ACAL_MAX_STATIONS must be in 2..65535"
#endif
#if ACAL_MAX_FRAME_WIDTH < 1 || ACAL_MAX_FRAME_WIDTH > 65535 || ACAL_MAX_FRAME_HEIGHT < 1 || ACAL_MAX_FRAME_HEIGHT > 65535
#error "ACAL_MAX_FRAME_WIDTH and ACAL_MAX_FRAME_HEIGHT must be in 1..65535"
#endif
#if ACAL_MAX_RUNS < 1 || ACAL_MAX_RUNS > 16777216 || ACAL_MAX_EDGE < 8 || ACAL_MAX_EDGE > 16777216
#error "ACAL_MAX_RUNS must be in 1..2^24 and ACAL_MAX_EDGE in 8..2^24"
#endif
#if ACAL_MAX_TARGETS < 0 || ACAL_MAX_TARGETS > 255
#error "ACAL_MAX_TARGETS must be in 0..255"
#endif
#if ACAL_MAX_TRACKS < 1 || ACAL_MAX_TRACKS > 65535 || ACAL_RELOCATE_TRACKS < 1 || ACAL_RELOCATE_TRACKS > 65535
#error "ACAL_MAX_TRACKS and ACAL_RELOCATE_TRACKS must be in 1..65535"
#endif

/* Fingerprint of the scalar type and every limit above, as a translation
 * unit was compiled with them.  The library compares the caller's value with
 * its own where it takes a caller-owned struct (acal_problem_init(),
 * acal_active_start(), acal_detect_work_init(), acal_tracker_init()), so that
 * mismatched -D flags give ACAL_ERR_ABI_MISMATCH instead of a silent
 * struct-layout disagreement.  Each value enters one round of 32-bit FNV-1a
 * (xor, then multiply by an odd prime); every round is a bijection of the
 * running hash, so a change of any single value always changes the result. */
#define ACAL_ABI_MIX(h, x) ((((uint32_t)(h)) ^ (uint32_t)(x)) * 16777619u)
#define ACAL_ABI_OF(real_size, points, stations, obs, frame_w, frame_h, runs, edge, tracks, relocate, start_st, \
                    rotated)                                                                                     \
  ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_MIX( \
  ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_MIX(2166136261u, real_size), points), stations), obs), \
  frame_w), frame_h), runs), edge), tracks), relocate), start_st), rotated)
#define ACAL_ABI \
  ACAL_ABI_MIX(ACAL_ABI_MIX(ACAL_ABI_OF(sizeof(acal_real), ACAL_MAX_POINTS, ACAL_MAX_STATIONS, ACAL_MAX_OBS, ACAL_MAX_FRAME_WIDTH, \
              ACAL_MAX_FRAME_HEIGHT, ACAL_MAX_RUNS, ACAL_MAX_EDGE, ACAL_MAX_TRACKS, ACAL_RELOCATE_TRACKS, \
              ACAL_MAX_START_STATIONS, ACAL_ROTATED_START), ACAL_MAX_CANDIDATES), ACAL_MAX_TARGETS)

#endif
