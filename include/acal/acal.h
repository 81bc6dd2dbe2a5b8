/* SPDX-License-Identifier: Apache-2.0 */
/* activecal: active self-calibration of a robot hand camera and its hand-eye
 * transform (Wei, Arbter, Hirzinger 1998).  Umbrella header. */
#ifndef ACAL_ACAL_H
#define ACAL_ACAL_H
#include "acal/config.h"
#include "acal/status.h"
#include "acal/geometry.h"
#include "acal/camera.h"
#include "acal/problem.h"
#include "acal/workspace.h"
#include "acal/calibrate.h"
#include "acal/stages.h"
#include "acal/mount.h"
#include "acal/params.h"
#include "acal/identify.h"
#include "acal/plan.h"
#include "acal/active.h"
#include "acal/blob.h"
#include "acal/can.h"
#include "acal/text.h"
#endif
