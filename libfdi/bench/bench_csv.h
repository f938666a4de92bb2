/*
 * bench_csv.h - the snapshot CSV reader the benchmark drivers share: a
 * header row naming the columns (any order, extra columns ignored: fault,
 * severity_pct, flight), then one snapshot a row, as engine_sim writes it.
 * Everything is read before anything is measured; fixed-size storage.
 */
#ifndef BENCH_CSV_H
#define BENCH_CSV_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fdi_types.h"

#define BENCH_MAX_LINE 4096
#define BENCH_MAX_COLS 64
#define BENCH_MAX_ROWS 4096
#define BENCH_N_COLUMNS FDI_N_FIELDS

/* The snapshot fields in fdi_field order: fdi_types.h's FDI_FIELDS, each as
 * its column name (FDI_FIELD made the enum there). */
#undef FDI_FIELD
#define FDI_FIELD(e, name) name,
static const char *const bench_column_names[BENCH_N_COLUMNS] = {FDI_FIELDS};

typedef struct {
    int phase; /* 0 takeoff, 1 cruise, 2 anything else */
    double field[BENCH_N_COLUMNS];
} bench_row;

/* Split a line in place at commas; the number of cells. */
static int bench_split(char *line, char **cells)
{
    int n = 0;
    char *p = line;
    cells[n++] = p;
    while ((*p != '\0') && (n < BENCH_MAX_COLS)) {
        if (*p == ',') {
            *p = '\0';
            cells[n++] = p + 1;
        } else if ((*p == '\n') || (*p == '\r')) {
            *p = '\0';
        } else {
            /* part of a cell */
        }
        ++p;
    }
    return n;
}

/* Read every row of the CSV file at path into rows; the number read, or -1
 * (with a message on stderr) when the file or a column is missing or there
 * are more than BENCH_MAX_ROWS rows. */
static int bench_read_csv(const char *path, bench_row *rows)
{
    static char line[BENCH_MAX_LINE];
    char *cells[BENCH_MAX_COLS];
    int col_of[BENCH_N_COLUMNS];
    int phase_col = -1;
    int n_rows = 0;
    int ok = 1;
    int i;
    int n;
    FILE *fp = fopen(path, "r");
    if (fp == NULL) {
        fprintf(stderr, "bench: cannot open %s\n", path);
        return -1;
    }
    if (fgets(line, sizeof line, fp) == NULL) {
        fprintf(stderr, "bench: %s: no header row\n", path);
        (void)fclose(fp);
        return -1;
    }
    n = bench_split(line, cells);
    for (i = 0; i < n; ++i) {
        if (strcmp(cells[i], "phase") == 0) {
            phase_col = i;
        }
    }
    for (i = 0; (i < BENCH_N_COLUMNS) && (ok != 0); ++i) {
        int c;
        col_of[i] = -1;
        for (c = 0; c < n; ++c) {
            if (strcmp(cells[c], bench_column_names[i]) == 0) {
                col_of[i] = c;
            }
        }
        if (col_of[i] < 0) {
            fprintf(stderr, "bench: %s: column %s missing\n", path, bench_column_names[i]);
            ok = 0;
        }
    }
    if ((ok != 0) && (phase_col < 0)) {
        fprintf(stderr, "bench: %s: column phase missing\n", path);
        ok = 0;
    }
    while ((ok != 0) && (fgets(line, sizeof line, fp) != NULL)) {
        n = bench_split(line, cells);
        if (n <= phase_col) {
            continue; /* a blank line */
        }
        if (n_rows == BENCH_MAX_ROWS) {
            fprintf(stderr, "bench: %s: more than %d rows\n", path, BENCH_MAX_ROWS);
            ok = 0;
        } else {
            bench_row *r = &rows[n_rows];
            r->phase = (strcmp(cells[phase_col], "takeoff") == 0)  ? 0
                       : (strcmp(cells[phase_col], "cruise") == 0) ? 1
                                                                   : 2;
            for (i = 0; i < BENCH_N_COLUMNS; ++i) {
                r->field[i] = (col_of[i] < n) ? strtod(cells[col_of[i]], NULL) : 0.0;
            }
            ++n_rows;
        }
    }
    (void)fclose(fp);
    return (ok != 0) ? n_rows : -1;
}

#endif /* BENCH_CSV_H */
