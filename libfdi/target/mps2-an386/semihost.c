/* semihost.c - see semihost.h. On M-profile the semihosting trap is
 * BKPT 0xAB with the operation in r0 and its argument in r1. */
#include "semihost.h"

#include <stdint.h>

#define SYS_WRITE0 0x04u
#define SYS_EXIT 0x18u
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u
#define ADP_STOPPED_RUNTIME_ERROR_UNKNOWN 0x20023u

static void semi_call(uint32_t op, uint32_t arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register uint32_t r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
}

void semi_write0(const char *text)
{
    semi_call(SYS_WRITE0, (uint32_t)(uintptr_t)text);
}

void semi_exit(int pass)
{
    /* A32/T32 SYS_EXIT takes the reason itself in r1 (not a parameter block). */
    semi_call(SYS_EXIT, (pass != 0) ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUNTIME_ERROR_UNKNOWN);
    for (;;) {
        /* not reached under QEMU; a debugger without semihosting stops here */
    }
}
