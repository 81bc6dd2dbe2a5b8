/* SPDX-License-Identifier: Apache-2.0 */
/* Bare-metal start for the MPS2 test images: vector table, FPU on, .bss
 * cleared, semihosting stdio, main, exit status to the emulator. */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t __bss_start__, __bss_end__, _stack_top;
extern int main(void);
extern void initialise_monitor_handles(void);
void Reset_Handler(void);
void SysTick_Handler(void);
static void Default_Handler(void) { for (;;) {} }

volatile uint32_t systick_wraps;
void SysTick_Handler(void) { systick_wraps++; }

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
  (void (*)(void))&_stack_top, Reset_Handler, Default_Handler, Default_Handler,
  Default_Handler, Default_Handler, Default_Handler, 0, 0, 0, 0,
  Default_Handler, Default_Handler, 0, Default_Handler, SysTick_Handler,
};

void Reset_Handler(void) {
  /* CP10/CP11 full access before any floating-point instruction */
  *(volatile uint32_t *)0xE000ED88 |= (0xFu << 20);
  __asm volatile("dsb\n isb");
  for (uint32_t *p = &__bss_start__; p < &__bss_end__; p++) *p = 0;
  initialise_monitor_handles();
  exit(main());
}
