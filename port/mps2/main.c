/* SPDX-License-Identifier: Apache-2.0 */
/* Firmware test image: the library as it links into gripper firmware, run
 * on an emulated Cortex-M.  A session compiled in is parsed and calibrated;
 * the result goes out as JSON over semihosting, with the instruction count
 * (SysTick under qemu -icount shift=0) and the stack high-water mark. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include "acal/acal.h"
#include "session_data.h"

static acal_problem problem;
static acal_workspace workspace;
static acal_result result;

extern volatile uint32_t systick_wraps;
extern uint32_t _stack_bottom;

#define SYST_CSR (*(volatile uint32_t *)0xE000E010)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018)
#define PAINT 0xC0FFEE11u

static uint64_t ticks(void) {
  uint32_t w, v;
  do { w = systick_wraps; v = SYST_CVR; } while (w != systick_wraps);
  return (uint64_t)w * 0x1000000u + (0xFFFFFFu - v);
}

/* Paint the free stack below the current frame, to find the deepest use. */
static __attribute__((noinline)) uint32_t *paint_stack(void) {
  uintptr_t sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  uint32_t *p = &_stack_bottom, *top = (uint32_t *)(sp - 256); /* below this frame */
  while (p < top) *p++ = PAINT;
  return top;
}

static double d(acal_real x) { return (double)x; }

int main(void) {
  uint32_t *painted_top = paint_stack();
  SYST_RVR = 0xFFFFFF;
  SYST_CVR = 0;
  SYST_CSR = 7; /* processor clock, interrupt, enable */
  while (SYST_CVR == 0) {} /* the first reload: before it the count reads 0 */
  /* check the clock: a loop of 2 000 000 instructions (subs + bne) */
  uint64_t c0 = ticks();
  __asm volatile("mov r0, %0\n1: subs r0, r0, #1\n bne 1b" ::"r"(1000000) : "r0", "cc");
  uint64_t loop_ticks = ticks() - c0;
  uint64_t t0 = ticks();
  acal_status st = acal_problem_init(&problem, ACAL_ABI);
  const char *s = session_text;
  while (st == ACAL_OK && *s) {
    const char *e = strchr(s, '\n');
    size_t n = e ? (size_t)(e - s) : strlen(s);
    st = acal_session_line(&problem, s, n);
    s += n + (e ? 1 : 0);
  }
  if (st == ACAL_OK) st = acal_problem_finish(&problem);
  uint64_t t1 = ticks();
  acal_options o;
  acal_options_default(&o);
  o.model = SESSION_MODEL;
  if (st == ACAL_OK) st = acal_calibrate(&problem, &o, &workspace, &result);
  uint64_t t2 = ticks();
  /* one next-best station from this calibration (acal_plan_information):
   * its setup (the normal equations at the calibration) and one greedy step */
  static acal_plan plan;
  static acal_info_work info;
  acal_status pst = ACAL_ERR_STATE;
  if (st == ACAL_OK) {
    acal_plan_limits lim;
    acal_info_options io;
    acal_plan_limits_info_default(&lim, &problem, &result);
    acal_info_options_default(&io);
    io.max_stations = 1;
    pst = acal_plan_information(&problem, &result, &lim, &io, &workspace, &info, &plan);
  }
  uint64_t t3 = ticks();
  SYST_CSR = 0;
  uint32_t *p = &_stack_bottom;
  while (p < painted_top && *p == PAINT) p++;
  unsigned stack_used = (unsigned)((char *)painted_top - (char *)p);
  if (st != ACAL_OK) {
    printf("{\"error\": \"%s\", \"line\": %d}\n", acal_strerror(st), (int)problem.line_no);
    return 1;
  }
  const acal_camera *c = &result.camera;
  const acal_real *sc = result.sigma_camera;
  printf("{\n  \"model\": \"%s\",\n", acal_model_name(result.model));
  printf("  \"camera\": {\"fx\": %.9g, \"fy\": %.9g, \"u0\": %.9g, \"v0\": %.9g, \"k1\": %.9g, \"p1\": %.9g, \"p2\": %.9g},\n",
         d(c->fx), d(c->fy), d(c->u0), d(c->v0), d(c->k1), d(c->p1), d(c->p2));
  printf("  \"hand_eye\": {\"R\": [[%.9g, %.9g, %.9g], [%.9g, %.9g, %.9g], [%.9g, %.9g, %.9g]], \"t\": [%.9g, %.9g, %.9g]},\n",
         d(result.R_cg[0]), d(result.R_cg[1]), d(result.R_cg[2]), d(result.R_cg[3]), d(result.R_cg[4]), d(result.R_cg[5]),
         d(result.R_cg[6]), d(result.R_cg[7]), d(result.R_cg[8]), d(result.t_cg[0]), d(result.t_cg[1]), d(result.t_cg[2]));
  printf("  \"points\": [");
  for (int i = 0; i < result.num_points; i++)
    printf("%s[%.9g, %.9g, %.9g]", i ? ", " : "", d(result.X[i][0]), d(result.X[i][1]), d(result.X[i][2]));
  printf("],\n  \"sigma\": {\"u0\": %.6g, \"v0\": %.6g, \"fx\": %.6g, \"fy\": %.6g, \"k1\": %.6g, \"p1\": %.6g, \"p2\": %.6g",
         d(sc[0]), d(sc[1]), d(sc[2]), d(sc[3]), d(sc[4]), d(sc[5]), d(sc[6]));
  printf(", \"rpy_deg\": [%.6g, %.6g, %.6g], \"t\": [%.6g, %.6g, %.6g], \"points\": [", d(result.sigma_rpy[0]) * ACAL_RAD2DEG,
         d(result.sigma_rpy[1]) * ACAL_RAD2DEG, d(result.sigma_rpy[2]) * ACAL_RAD2DEG, d(result.sigma_t[0]), d(result.sigma_t[1]),
         d(result.sigma_t[2]));
  for (int i = 0; i < result.num_points; i++)
    printf("%s[%.6g, %.6g, %.6g]", i ? ", " : "", d(result.sigma_X[i][0]), d(result.sigma_X[i][1]), d(result.sigma_X[i][2]));
  printf("]},\n");
  printf("  \"sigma0_px\": %.6g, \"iterations\": %d, \"observations\": %d,\n", d(result.summary.sigma0_px),
         result.summary.iterations, (int)problem.num_obs);
  /* SysTick runs at 25 MHz; with -icount shift=0 one instruction is 1 ns */
  /* newlib-nano's printf has no %llu */
  printf("  \"firmware\": {\"parse_instructions\": %lu, \"calibrate_instructions\": %lu, \"stack_bytes\": %u,\n",
         (unsigned long)((t1 - t0) * 40), (unsigned long)((t2 - t1) * 40), stack_used);
  printf("    \"check_loop_instructions\": 2000000, \"check_loop_ticks\": %lu,\n", (unsigned long)loop_ticks);
  printf("    \"plan_station_instructions\": %lu, \"plan_candidates\": %d, \"plan_status\": \"%s\",\n",
         (unsigned long)((t3 - t2) * 40), (int)info.candidates, acal_strerror(pst));
  printf("    \"static_bytes\": %u, \"real\": \"%s\"}\n}\n",
         (unsigned)(sizeof problem + sizeof workspace + sizeof result + sizeof plan + sizeof info),
         ACAL_REAL_IS_FLOAT ? "float" : "double");
  return 0;
}
