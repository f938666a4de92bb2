/*
 * baseline_bench.c - instructions per inference of an emlearn baseline
 * classifier (build/bench/baselines/<name>_model.c) under callgrind:
 *
 *     valgrind --tool=callgrind --collect-atstart=no --toggle-collect=bench_infer \
 *         --callgrind-out-file=OUT <name>_bench SNAPSHOTS.csv
 *
 * For every snapshot of the CSV, bench_infer: the class probabilities
 * (normalisation and model) added to the window's running sums, what the
 * baseline's window rule does per snapshot; a callgrind dump after each.
 * stdout, per row: step, then the class probabilities.
 */
#include <stdio.h>

#include <valgrind/callgrind.h>

#include "baseline.h"
#include "bench_csv.h"

static bench_row rows[BENCH_MAX_ROWS];
static float window_sum[BASELINE_N_CLASSES];

static void bench_infer(int32_t phase, const float *raw, float *proba)
{
    int k;
    (void)baseline_proba(phase, raw, proba);
    for (k = 0; k < BASELINE_N_CLASSES; ++k) {
        window_sum[k] += proba[k];
    }
}

/* Called through a volatile pointer: never inlined, so callgrind can find it. */
static void (*volatile infer)(int32_t, const float *, float *) = bench_infer;

int main(int argc, char **argv)
{
    static char label[64];
    int col[BASELINE_N_INPUTS];
    int n;
    int i;
    int k;
    if (argc != 2) {
        fprintf(stderr, "usage: %s_bench SNAPSHOTS.csv\n", baseline_name);
        return 2;
    }
    for (i = 0; i < BASELINE_N_INPUTS; ++i) {
        int c;
        col[i] = -1;
        for (c = 0; c < BENCH_N_COLUMNS; ++c) {
            if (strcmp(baseline_columns[i], bench_column_names[c]) == 0) {
                col[i] = c;
            }
        }
        if (col[i] < 0) {
            fprintf(stderr, "%s_bench: input %s is not a snapshot field\n", baseline_name,
                    baseline_columns[i]);
            return 1;
        }
    }
    n = bench_read_csv(argv[1], rows);
    if (n < 0) {
        return 1;
    }
    printf("# %s", baseline_name);
    for (k = 0; k < BASELINE_N_CLASSES; ++k) {
        printf(" %s", baseline_faults[k]);
    }
    printf("\n");
    for (k = 0; k < n; ++k) {
        float raw[BASELINE_N_INPUTS];
        float proba[BASELINE_N_CLASSES];
        int j;
        for (i = 0; i < BASELINE_N_INPUTS; ++i) {
            raw[i] = (float)rows[k].field[col[i]];
        }
        infer((int32_t)rows[k].phase, raw, proba);
        (void)sprintf(label, "step %d", k);
        CALLGRIND_DUMP_STATS_AT(label);
        printf("%d", k);
        for (j = 0; j < BASELINE_N_CLASSES; ++j) {
            printf(" %.9g", (double)proba[j]);
        }
        printf("\n");
    }
    return 0;
}
