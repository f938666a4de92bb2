/* minimal.c - the least firmware that flies libfdi, linked only for the
 * size figures of `make firmware`: runtime, generated models, what they
 * take from libm/libc (powf, memset), startup and the semihosting exit.
 * The sensor driver that would fill the snapshot is a global the compiler
 * cannot see through. */
#include "fdi.h"

fdi_snapshot fdi_min_snapshot;
fdi_state fdi_min_state;
fdi_result fdi_min_result;

int main(void)
{
    (void)fdi_init(&fdi_min_state);
    (void)fdi_step(&fdi_min_state, &fdi_min_snapshot, &fdi_min_result);
    (void)fdi_isolate(&fdi_min_state, fdi_min_snapshot.phase, &fdi_min_result);
    return 0;
}
