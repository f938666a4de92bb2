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
 * and compare; prints the first failures. */
void golden_check(golden_report *rep);

#endif
