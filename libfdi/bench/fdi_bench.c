/*
 * fdi_bench.c - instructions per fdi_step under callgrind.
 *
 *     valgrind --tool=callgrind --collect-atstart=no --toggle-collect=fdi_step \
 *         --toggle-collect=fdi_isolate \
 *         --callgrind-out-file=OUT fdi_bench SNAPSHOTS.csv
 *
 * Reads the snapshot CSV (engine_sim generate's output) into memory, then
 * steps one fdi_state through it; after each step a callgrind dump
 * (CALLGRIND_DUMP_STATS_AT, "step K KIND"), so each dump holds exactly one
 * fdi_step with what it calls, and fdi_isolate when the step filled the
 * isolation window (--toggle-collect of both). Outside valgrind
 * the client requests do nothing and it only prints the table.
 *
 * stdout, per step: step kind status regime alarm detected collected isolated fault
 * where kind is what the step did beyond detection:
 *   healthy     no alarm yet: detection only
 *   detection   the first alarm: detection, and the first isolation snapshot
 *   collecting  detection and every tree node's index (the isolation window)
 *   walk        the last window snapshot, then fdi_isolate: the walk
 *   after       isolated (latched): detection only
 *   rejected    status not FDI_OK
 */
#include <stdio.h>

#include <valgrind/callgrind.h>

#include "bench_csv.h"
#include "fdi.h"

static bench_row rows[BENCH_MAX_ROWS];

static const char *kind_of(const fdi_phase_state *before, const fdi_result *res)
{
    const char *kind = "rejected";
    if (res->status == FDI_OK) {
        if (before->isolated != 0u) {
            kind = "after";
        } else if (res->isolated != 0u) {
            kind = "walk";
        } else if (before->detected != 0u) {
            kind = "collecting";
        } else if (res->alarm != 0u) {
            kind = "detection";
        } else {
            kind = "healthy";
        }
    }
    return kind;
}

int main(int argc, char **argv)
{
    static fdi_state st;
    static char label[64];
    int n;
    int k;
    if (argc != 2) {
        fprintf(stderr, "usage: fdi_bench SNAPSHOTS.csv\n");
        return 2;
    }
    n = bench_read_csv(argv[1], rows);
    if (n < 0) {
        return 1;
    }
    (void)fdi_init(&st);
    printf("# model %s state_bytes %lu result_bytes %lu\n", fdi_model_hash(),
           (unsigned long)FDI_STATE_BYTES, (unsigned long)sizeof(fdi_result));
    printf("step kind status regime alarm detected collected isolated fault\n");
    for (k = 0; k < n; ++k) {
        fdi_snapshot snap;
        fdi_result res;
        fdi_phase_state before;
        const char *kind;
        int i;
        snap.phase = (int32_t)rows[k].phase;
        for (i = 0; i < FDI_N_FIELDS; ++i) {
            snap.field[i] = (fdi_real)rows[k].field[i];
        }
        if ((snap.phase >= 0) && (snap.phase < (int32_t)FDI_N_PHASE_IDS)) {
            before = st.phase[snap.phase];
        } else {
            (void)memset(&before, 0, sizeof before);
        }
        if ((fdi_step(&st, &snap, &res) == FDI_OK) && (res.due != 0u)) {
            (void)fdi_isolate(&st, snap.phase, &res); /* the walk: counted with its step */
        }
        kind = kind_of(&before, &res);
        (void)sprintf(label, "step %d %s", k, kind);
        CALLGRIND_DUMP_STATS_AT(label);
        printf("%d %s %d %d %u %u %u %u %u\n", k, kind, (int)res.status, (int)res.regime,
               (unsigned)res.alarm, (unsigned)res.detected, (unsigned)res.collected,
               (unsigned)res.isolated, (unsigned)res.fault);
    }
    return 0;
}
