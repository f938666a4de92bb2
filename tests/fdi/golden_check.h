/* golden_check.h - libfdi against the golden vectors of the generated
 * model, shared by the host test (cmocka) and the Cortex-M4 image. */
#ifndef GOLDEN_CHECK_H
#define GOLDEN_CHECK_H

#include <stdint.h>

typedef struct {
    uint32_t rows;          /* rows stepped */
    uint32_t compared;      /* rows whose outputs were compared */
    uint32_t skipped;       /* rows skipped after an allowed near-threshold difference */
    uint32_t near_diffs;    /* decisions that differed within the margin */
    uint32_t failures;      /* outputs outside their tolerance, wrong decisions, changed state */
    uint32_t exact;         /* compared values equal to the last bit */
    uint32_t values;        /* values compared */
    double worst;           /* largest |c - ref| / tol over the compared values */
} golden_report;

/* Step every golden row through fdi_step (fdi_init at each new sequence)
 * and compare; prints the first failures through golden_print_failure. */
void golden_check(golden_report *rep);

/* One failure, as text. golden_check.c defines it with printf; a target
 * without stdio builds golden_check.c with -DGOLDEN_NO_STDIO and defines
 * its own (the Cortex-M4 image: semihosting). */
void golden_print_failure(uint32_t row, const char *what, double c, double ref);

#endif
