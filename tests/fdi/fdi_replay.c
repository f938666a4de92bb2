/* fdi_replay.c - snapshot CSV (the DESIGN.md contract, header row, any
 * column order) on stdin through libfdi, one fdi_state for the whole input;
 * per row on stdout: status regime alarm detected isolated fault. Used by
 * the closed-loop tests against the Python specification. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fdi.h"

#define MAX_LINE 4096
#define MAX_COLS 64

static const char *const field_names[FDI_N_FIELDS] = {
    "H_m",     "Mach",     "Tamb_K",  "Wf_kgps",  "N1_rpm",  "N2_rpm",  "T_lpc_K",
    "P_lpc_Pa", "T_hpc_K", "P_hpc_Pa", "T_hpt_K", "P_hpt_Pa", "T_lpt_K", "P_lpt_Pa"};

/* Split line in place at commas; returns the number of cells. */
static int split(char *line, char **cells)
{
    int n = 0;
    char *p = line;
    cells[n++] = p;
    while (*p != '\0' && n < MAX_COLS) {
        if (*p == ',') {
            *p = '\0';
            cells[n++] = p + 1;
        } else if (*p == '\n' || *p == '\r') {
            *p = '\0';
        }
        ++p;
    }
    return n;
}

int main(void)
{
    static char line[MAX_LINE];
    char *cells[MAX_COLS];
    int col_of[FDI_N_FIELDS];
    int phase_col = -1;
    int i, n;
    fdi_state st;
    if (fgets(line, sizeof line, stdin) == NULL) {
        fprintf(stderr, "fdi_replay: no header row\n");
        return 1;
    }
    n = split(line, cells);
    for (i = 0; i < FDI_N_FIELDS; ++i) {
        int c;
        col_of[i] = -1;
        for (c = 0; c < n; ++c) {
            if (strcmp(cells[c], field_names[i]) == 0) {
                col_of[i] = c;
            }
        }
        if (col_of[i] < 0) {
            fprintf(stderr, "fdi_replay: column %s missing\n", field_names[i]);
            return 1;
        }
    }
    for (i = 0; i < n; ++i) {
        if (strcmp(cells[i], "phase") == 0) {
            phase_col = i;
        }
    }
    if (phase_col < 0) {
        fprintf(stderr, "fdi_replay: column phase missing\n");
        return 1;
    }
    fdi_init(&st);
    while (fgets(line, sizeof line, stdin) != NULL) {
        fdi_snapshot snap;
        fdi_result res;
        n = split(line, cells);
        if (n <= phase_col) {
            continue;
        }
        snap.phase = strcmp(cells[phase_col], "takeoff") == 0  ? FDI_PHASE_TAKEOFF
                     : strcmp(cells[phase_col], "cruise") == 0 ? FDI_PHASE_CRUISE
                                                               : FDI_N_PHASE_IDS;
        for (i = 0; i < FDI_N_FIELDS; ++i) {
            snap.field[i] = (fdi_real)(col_of[i] < n ? strtod(cells[col_of[i]], NULL) : 0.0);
        }
        fdi_step(&st, &snap, &res);
        printf("%d %d %d %d %d %d\n", (int)res.status, (int)res.regime, res.alarm, res.detected,
               res.isolated, res.fault);
    }
    return 0;
}
