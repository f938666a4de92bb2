/* timer.h - instructions executed, counted with the board's CMSDK APB
 * timer 0 while QEMU runs with -icount shift=6.
 *
 * Under -icount shift=N QEMU's virtual clock advances exactly 2^N ns per
 * executed guest instruction, and the timer counts that clock at the
 * board's 25 MHz (40 ns a tick). With shift=6 (64 ns an instruction) one
 * instruction is 1.6 ticks, so an interval of n instructions reads as
 * round-down ticks in (1.6 n - 1, 1.6 n + 1): n = round(ticks / 1.6) is
 * exact. Without -icount the figures are host time and mean nothing. */
#ifndef TIMER_H
#define TIMER_H

#include <stdint.h>

#ifndef TIMER_ICOUNT_SHIFT
#define TIMER_ICOUNT_SHIFT 6 /* the Makefile passes its ICOUNT_SHIFT, also given to QEMU */
#endif

/* Instructions timer_check's sequence executes from one read to the next. */
#define TIMER_CHECK_INSNS 2002u

/* Start timer 0 free-running from 0xFFFFFFFF. */
void timer_start(void);

/* Ticks since timer_start (counts up; wraps after about 2.7e9 instructions). */
uint32_t timer_ticks(void);

/* Instructions in an interval of ticks (see above). */
uint32_t timer_insns(uint32_t ticks);

/* The method on a sequence of known length: returns TIMER_CHECK_INSNS when
 * the figures are instruction counts (QEMU runs with the right -icount). */
uint32_t timer_check(void);

#endif
