/* startup.c - vector table and reset handler for mps2-an386: copy .data,
 * clear .bss, enable the FPU, run main, report its verdict through
 * semihosting. No libc start files (no constructors, no heap, no argv). */
#include <stdint.h>

#include "semihost.h"

extern uint32_t __data_load[];
extern uint32_t __data_start[];
extern uint32_t __data_end[];
extern uint32_t __bss_start[];
extern uint32_t __bss_end[];
extern uint32_t __stack_top[];

int main(void);
void reset_handler(void);
static void fault_handler(void);

/* System Control Block: the Coprocessor Access Control Register. */
#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
#define CPACR_CP10_CP11_FULL (0xFu << 20) /* full access to the FPU */

typedef void (*handler)(void);

/* The initial stack pointer, then the core exceptions (no interrupt is
 * enabled, so no device vectors). */
typedef struct {
    uint32_t *stack_top;
    handler exception[15];
} vector_table;

__attribute__((section(".vectors"), used)) static const vector_table vectors = {
    __stack_top,
    {
        reset_handler,
        fault_handler, /* NMI */
        fault_handler, /* HardFault */
        fault_handler, /* MemManage */
        fault_handler, /* BusFault */
        fault_handler, /* UsageFault (also: an FPU instruction with the FPU off) */
        0, 0, 0, 0,
        fault_handler, /* SVCall */
        fault_handler, /* DebugMonitor */
        0,
        fault_handler, /* PendSV */
        fault_handler, /* SysTick */
    },
};

static void fault_handler(void)
{
    semi_write0("FAIL: CPU exception\n");
    semi_exit(0);
}

/* Runs before .data and .bss exist and before the FPU is on: word loops,
 * no float (the compiler may turn them into memcpy/memset calls, which use
 * no FPU either). */
void reset_handler(void)
{
    const uint32_t *src = __data_load;
    uint32_t *dst;
    for (dst = __data_start; dst < __data_end; ++dst) {
        *dst = *src++;
    }
    for (dst = __bss_start; dst < __bss_end; ++dst) {
        *dst = 0u;
    }
    SCB_CPACR |= CPACR_CP10_CP11_FULL;
    __asm__ volatile("dsb\n\tisb" ::: "memory"); /* the FPU is usable from the next instruction */
    semi_exit(main() == 0);
}
