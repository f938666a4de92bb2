/* fdi_replay.c - snapshot CSV (the contract of the root DESIGN.md, header
 * row, any column order) on stdin through libfdi, one fdi_state for the whole input;
 * per row on stdout: status regime alarm detected isolated fault. Used by
 * the closed-loop tests against the Python specification and by
 * host_tools/bench/float_vs_double.py. Reads with the benchmarks' CSV
 * reader (libfdi/bench/bench_csv.h). */
#include <stdio.h>

#include "bench_csv.h"
#include "fdi.h"

static bench_row rows[BENCH_MAX_ROWS];

int main(void)
{
    fdi_state st;
    int n = bench_read_csv("/dev/stdin", rows);
    int k;
    int i;
    if (n < 0) {
        return 1;
    }
    (void)fdi_init(&st);
    for (k = 0; k < n; ++k) {
        fdi_snapshot snap;
        fdi_result res;
        snap.phase = rows[k].phase; /* 0 takeoff, 1 cruise, 2 other: fdi_phase ids */
        for (i = 0; i < FDI_N_FIELDS; ++i) {
            snap.field[i] = (fdi_real)rows[k].field[i];
        }
        if ((fdi_step(&st, &snap, &res) == FDI_OK) && (res.due != 0u)) {
            (void)fdi_isolate(&st, snap.phase, &res); /* step 9: the walk */
        }
        printf("%d %d %d %d %d %d\n", (int)res.status, (int)res.regime, res.alarm, res.detected,
               res.isolated, res.fault);
    }
    return 0;
}
