/* flight_check.h - closed-loop flights (engine_sim snapshot files, embedded
 * by flight_vectors.py as fdi_flights.h) stepped through fdi_step, compared
 * with the detector specification's verdict; optionally the cost of every
 * step on a caller's clock, sorted by what the step did. Board-independent:
 * it prints nothing. */
#ifndef FLIGHT_CHECK_H
#define FLIGHT_CHECK_H

#include <stdint.h>

#include "fdi.h"

#define FLIGHT_MAX 8u

/* What one step did, for its cost. */
typedef enum {
    STEP_LEARNING,  /* a tracked phase learning its baseline: no decision */
    STEP_FILLING,   /* a window not yet full: no decision */
    STEP_HEALTHY,   /* windows full, nothing detected */
    STEP_DETECT,    /* the first alarm: latches, and the first isolation snapshot */
    STEP_COLLECT,   /* detected, filling the isolation window (every node's index) */
    STEP_WALK,      /* fdi_isolate: the walk, once the isolation window is full */
    STEP_ISOLATED,  /* after the walk: detection only, the result latched */
    STEP_REFUSED,   /* a status other than FDI_OK */
    STEP_KINDS
} flight_step_kind;

typedef struct {
    uint32_t n, min, max, sum; /* in the clock's span units */
} flight_cost;

typedef struct {
    const char *name;
    int32_t detected_at, isolated_at, fault; /* libfdi's: the first alarm, the first walk */
    int32_t want_detected_at, want_isolated_at, want_fault; /* the specification's */
    uint32_t refused, want_refused;                         /* steps not FDI_OK */
    int32_t final_fault, want_final_fault; /* reported after the last row (unknown re-arms) */
    int pass;
} flight_outcome;

typedef struct {
    uint32_t flights, failures;
    flight_outcome flight[FLIGHT_MAX];
    flight_cost cost[FDI_N_PHASE_IDS][STEP_KINDS]; /* per phase: other formulas, other costs */
    /* the same flights again with the phase's first watched sensor declared
     * failed (fdi_sensor_out, a tracked model; the costliest to take off):
     * timed only, their verdicts not compared */
    flight_cost cost_out[FDI_N_PHASE_IDS][STEP_KINDS];
} flight_report;

/* How a step's cost is taken: now() before and after fdi_step, and
 * span(before, after) is the cost recorded (e.g. instructions). */
typedef struct {
    uint32_t (*now)(void);
    uint32_t (*span)(uint32_t before, uint32_t after);
} flight_clock;

/* clock NULL: no costs. */
void flight_check(flight_report *rep, const flight_clock *clock);

#endif
