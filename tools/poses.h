/* SPDX-License-Identifier: Apache-2.0 */
/* Robot pose files in the vendors' formats (docs/formats.md, "Robot pose
 * files"), read strictly into T_bg (base <- flange, mm).  Shared by
 * acal-poses and acal-collect.  Double precision whatever acal_real is: the
 * poses are written to sessions as text. */
#ifndef ACAL_TOOLS_POSES_H
#define ACAL_TOOLS_POSES_H
#include <stdio.h>

typedef enum pose_format {
  POSE_MATRIX, POSE_XYZ_QWXYZ, POSE_XYZ_QXYZW, POSE_UR, POSE_KUKA, POSE_ABB, POSE_FANUC, POSE_IC_YAML
} pose_format;

#define POSE_FORMATS_HELP "matrix, xyz-qwxyz, xyz-qxyzw, ur, kuka, abb, fanuc or ic-yaml"

typedef struct tool_pose {
  double R[9], t[3];   /* T_bg: p_b = R p_g + t, t in mm */
  double q[4];         /* the same rotation, w x y z, w >= 0 */
  int line;            /* line of the pose file (ic-yaml: 0) */
  char *image;         /* ic-yaml: the image cal_data.yaml names (path as resolved), else NULL */
} tool_pose;

/* "matrix", ... into *f: 0, or -1. */
int pose_format_parse(const char *name, pose_format *f);
/* "m" or "mm" into *mm_per_unit: 0, or -1. */
int pose_units_parse(const char *name, double *mm_per_unit);

/* Read every pose of path (ic-yaml: a cal_data.yaml or a folder with one).
 * Returns the number of poses (*out malloc'ed, free with pose_free), or -1
 * after printing "path:line: reason" for every rejected line to stderr. */
int pose_read(const char *path, pose_format f, double mm_per_unit, tool_pose **out);
/* The same from an open file named path (not ic-yaml, whose poses are files). */
int pose_read_stream(FILE *f, const char *path, pose_format fmt, double mm_per_unit, tool_pose **out);
void pose_free(tool_pose *p, int n);

/* The units check: if the flange moves less than 5 mm (or more than 50 m)
 * over all poses, print a warning naming the likely unit mistake to f and
 * return 1; else 0. */
int pose_check_units(FILE *f, const char *prog, const tool_pose *p, int n, const char *units);

/* Write "pose j tx ty tz qw qx qy qz" (docs/formats.md session line). */
void pose_write_line(FILE *f, int j, const tool_pose *p);

#endif
