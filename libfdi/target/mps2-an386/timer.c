/* timer.c - see timer.h. CMSDK APB timer 0 of the MPS2 FPGA images
 * (AN385/AN386): CTRL at +0, VALUE at +4, RELOAD at +8, clocked by the
 * 25 MHz system clock. */
#include "timer.h"

#define TIMER0_BASE 0x40000000u
#define TIMER_CTRL (*(volatile uint32_t *)(TIMER0_BASE + 0x0u))
#define TIMER_VALUE (*(volatile uint32_t *)(TIMER0_BASE + 0x4u))
#define TIMER_RELOAD (*(volatile uint32_t *)(TIMER0_BASE + 0x8u))
#define TIMER_CTRL_ENABLE 0x1u

#define NS_PER_TICK 40u                           /* 25 MHz */
#define NS_PER_INSN (1u << TIMER_ICOUNT_SHIFT)    /* 64 */

#if NS_PER_INSN <= NS_PER_TICK
#error "an instruction must last longer than a tick for exact counts: TIMER_ICOUNT_SHIFT >= 6"
#endif

void timer_start(void)
{
    TIMER_CTRL = 0u;
    TIMER_RELOAD = 0xFFFFFFFFu;
    TIMER_VALUE = 0xFFFFFFFFu;
    TIMER_CTRL = TIMER_CTRL_ENABLE;
}

uint32_t timer_ticks(void)
{
    return 0xFFFFFFFFu - TIMER_VALUE; /* the timer counts down */
}

uint32_t timer_insns(uint32_t ticks)
{
    /* round(ticks * 40 / 64) in 64 bits: no overflow for any ticks */
    return (uint32_t)((((uint64_t)ticks * NS_PER_TICK) + (NS_PER_INSN / 2u)) / NS_PER_INSN);
}

uint32_t timer_check(void)
{
    uint32_t before;
    uint32_t after;
    /* From the first read to the second: that load, movw, 1000 x (subs, bne);
     * in assembly so that no compiler scheduling lands inside. */
    __asm__ volatile("ldr %0, [%2]\n\t"
                     "movw r0, #1000\n"
                     "1:\n\t"
                     "subs r0, r0, #1\n\t"
                     "bne 1b\n\t"
                     "ldr %1, [%2]"
                     : "=&r"(before), "=&r"(after)
                     : "r"(&TIMER_VALUE)
                     : "r0", "cc", "memory");
    return timer_insns(before - after); /* the timer counts down */
}
