/* SPDX-License-Identifier: Apache-2.0 */
/* The names of the choices (lens, model, mount, sigma kind), with the table
 * of the lens families (acal_lenses[], camera.c): every tool, file and CAN
 * message names them through here, so a name the library prints is read
 * back as it. */
#include "acal/calibrate.h"
#include "acal/can.h"
#include "acal/camera.h"
#include "acal/problem.h"

/* what the library prints, and the short name users type */
static const char *const model_names[ACAL_MODEL_LAST + 1][2] = {
  [ACAL_MODEL_NONE] = {"none", 0},
  [ACAL_MODEL_RADIAL] = {"radial", 0},
  [ACAL_MODEL_FULL] = {"radial+tangential", "full"},
  [ACAL_MODEL_CV_K1] = {"opencv-k1", "k1"},
  [ACAL_MODEL_CV_K2] = {"opencv-k1k2", "k1k2"},
  [ACAL_MODEL_CV_P] = {"opencv-k1k2p1p2", "k1k2p1p2"},
  [ACAL_MODEL_CV_K3] = {"opencv", 0},
};

static const char *const mount_names[ACAL_MOUNT_LAST + 1] = {"eye-in-hand", "eye-to-hand"};
static const char *const sigma_names[2 * (ACAL_SIGMA_ROBOT_MODEL + 1)] = { /* each kind's name, then the JSON's test */
  [2 * ACAL_SIGMA_GAUSS_MARKOV] = "gauss-markov", "F",
  [2 * ACAL_SIGMA_STATION_CLUSTERED] = "station-clustered", "station-clustered Wald",
  [2 * ACAL_SIGMA_ROBOT_NOISE] = "robot-noise", "robot-noise Wald",
  [2 * ACAL_SIGMA_JACKKNIFE] = "jackknife", "", /* a result's kind, no option: not parsed */
  [2 * ACAL_SIGMA_ROBOT_MODEL] = "robot-model", "",
};

/* strcmp() == 0 without libc's strcmp (the firmware links only the memory functions) */
static int same(const char *a, const char *b) {
  if (!a || !b) return 0;
  while (*a && *a == *b) a++, b++;
  return *a == *b;
}

/* the index of name among n names, or -1 */
static int name_index(const char *name, const char *const *names, int n) {
  for (int k = 0; k < n; k++)
    if (same(name, names[k])) return k;
  return -1;
}

const char *acal_model_name(acal_model model) {
  return (unsigned)model <= ACAL_MODEL_LAST ? model_names[model][0] : 0;
}

const char *acal_model_alias(acal_model model) {
  return (unsigned)model <= ACAL_MODEL_LAST ? model_names[model][1] : 0;
}

acal_lens acal_model_lens(acal_model model) {
  for (int l = 1; l <= ACAL_LENS_LAST; l++) /* ACAL_MODEL_NONE (and invalid models): the paper's */
    for (int k = 1; k < acal_lenses[l].num_models; k++)
      if (acal_lenses[l].models[k] == model) return (acal_lens)l;
  return ACAL_LENS_PAPER;
}

int acal_model_parse(const char *name, acal_lens lens, acal_model *out) {
  if (!name || (unsigned)lens > ACAL_LENS_LAST) return -1;
  const acal_lens_info *l = &acal_lenses[lens];
  if (same(name, "full")) { *out = l->models[l->num_models - 1]; return 0; }
  for (int k = 0; k < l->num_models; k++)
    if (same(name, model_names[l->models[k]][0]) || same(name, model_names[l->models[k]][1])) { *out = l->models[k]; return 0; }
  return -1;
}

const char *acal_lens_name(acal_lens lens) { return (unsigned)lens <= ACAL_LENS_LAST ? acal_lenses[lens].name : 0; }

int acal_lens_parse(const char *name, acal_lens *out) {
  for (int l = 0; l <= ACAL_LENS_LAST; l++)
    if (same(name, acal_lenses[l].name)) { *out = (acal_lens)l; return 0; }
  return -1;
}

acal_model acal_lens_full_model(acal_lens lens) {
  const acal_lens_info *l = &acal_lenses[(unsigned)lens <= ACAL_LENS_LAST ? lens : ACAL_LENS_PAPER];
  return l->models[l->num_models - 1];
}


const char *acal_mount_name(int32_t mount) { return mount >= 0 && mount <= ACAL_MOUNT_LAST ? mount_names[mount] : 0; }

int acal_mount_parse(const char *name, int32_t *out) {
  const int m = name_index(name, mount_names, ACAL_MOUNT_LAST + 1);
  if (m >= 0) *out = m;
  return m < 0 ? -1 : 0;
}

const char *acal_sigma_kind_name(int kind) { return kind >= 0 && kind <= ACAL_SIGMA_ROBOT_MODEL ? sigma_names[2 * kind] : 0; }

const char *acal_sigma_kind_test(int kind) { return kind >= 0 && kind <= ACAL_SIGMA_LAST ? sigma_names[2 * kind + 1] : 0; }

int acal_sigma_kind_parse(const char *name, int *out) {
  const int k = name_index(name, sigma_names, 2 * (ACAL_SIGMA_LAST + 1)); /* a kind's name or its test's */
  if (k >= 0) *out = k / 2;
  return k < 0 ? -1 : 0;
}
