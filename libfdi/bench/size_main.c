/*
 * size_main.c - the smallest program that keeps one model's code in a
 * linked Cortex-M image, for the code size with the libm and libc functions
 * it pulls in (powf, expf, memset, ...): the image with -DSIZE_FDI (libfdi
 * and the generated model) or -DSIZE_BASELINE (an emlearn baseline) minus
 * the image without either.
 */
#if defined(SIZE_FDI)
#include "fdi.h"

int main(void)
{
    static fdi_state st;
    fdi_snapshot snap;
    fdi_result res;
    volatile float in = 1.0f; /* the compiler cannot know the inputs */
    int i;
    snap.phase = 0;
    for (i = 0; i < FDI_N_FIELDS; ++i) {
        snap.field[i] = (fdi_real)in;
    }
    (void)fdi_init(&st);
    (void)fdi_step(&st, &snap, &res);
    return (int)fdi_isolate(&st, 0, &res);
}
#elif defined(SIZE_BASELINE)
#include "baseline.h"

int main(void)
{
    float raw[BASELINE_N_INPUTS];
    float proba[BASELINE_N_CLASSES];
    volatile float in = 1.0f;
    int i;
    for (i = 0; i < BASELINE_N_INPUTS; ++i) {
        raw[i] = in;
    }
    return baseline_proba(0, raw, proba);
}
#else
int main(void)
{
    return 0;
}
#endif
