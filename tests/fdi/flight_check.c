/* flight_check.c - see flight_check.h. */
#include "flight_check.h"

#include <string.h>

#include "fdi_flights.h"

#if FDI_FLIGHTS > FLIGHT_MAX
#error "more flights than FLIGHT_MAX"
#endif

/* The variants of a phase's detection method, the statistics its result holds. */
static uint32_t variants_of(const fdi_phase_model *pm)
{
    return (pm->detection == (uint8_t)FDI_DETECTION_EGT_MODELS) ? pm->egt_models->n_variants : 1u;
}

static flight_step_kind kind_of(const fdi_result *r, uint32_t n_variants, uint8_t was_detected,
                                uint8_t was_isolated)
{
    flight_step_kind k = STEP_FILLING;
    uint32_t v;
    int ready = 1;
    for (v = 0u; v < n_variants; ++v) {
        ready = ready && (r->ready[v] != 0u);
    }
    if (r->status != FDI_OK) {
        k = STEP_REFUSED;
    } else if (r->learning != 0u) {
        k = STEP_LEARNING;
    } else if (was_isolated != 0u) { /* (only fdi_isolate isolates) */
        k = STEP_ISOLATED;
    } else if (was_detected != 0u) {
        k = STEP_COLLECT;
    } else if (r->detected != 0u) {
        k = STEP_DETECT;
    } else if (ready) {
        k = STEP_HEALTHY;
    } else {
        /* STEP_FILLING */
    }
    return k;
}

static void add_cost(flight_cost *c, uint32_t t)
{
    if ((c->n == 0u) || (t < c->min)) {
        c->min = t;
    }
    if (t > c->max) {
        c->max = t;
    }
    c->n++;
    c->sum += t;
}

/* One flight from fdi_init (then, failed not negative, that field declared
 * failed): each step timed into cost (clock not NULL), what it said into o
 * (not NULL). False: the field could not be declared failed. */
static int fly(const fdi_flight *fl, int32_t failed, const flight_clock *clock,
               flight_cost cost[STEP_KINDS], flight_outcome *o)
{
    static fdi_state st;
    fdi_snapshot snap;
    fdi_result res;
    uint32_t i;
    uint32_t j;
    (void)fdi_init(&st);
#if FDI_USES_TRACKER
    if ((failed >= 0) && (fdi_sensor_out(&st, failed) != FDI_OK)) {
        return 0;
    }
#else
    if (failed >= 0) {
        return 0;
    }
#endif
    snap.phase = fl->phase;
    for (i = 0u; i < fl->rows; ++i) {
        const uint8_t was_detected = st.phase[fl->phase].detected;
        const uint8_t was_isolated = st.phase[fl->phase].isolated;
        uint32_t t0 = 0u;
        for (j = 0u; j < FDI_N_FIELDS; ++j) {
            snap.field[j] = (fdi_real)fdi_flight_field[fl->first + i][j];
        }
        if (clock != NULL) {
            t0 = clock->now();
        }
        (void)fdi_step(&st, &snap, &res);
        if (clock != NULL) {
            const uint32_t t1 = clock->now();
            const uint32_t nv = variants_of(fdi_phases[fl->phase]);
            add_cost(&cost[kind_of(&res, nv, was_detected, was_isolated)], clock->span(t0, t1));
        }
        if ((res.status == FDI_OK) && (res.due != 0u)) { /* step 9, the walk: its own call */
            if (clock != NULL) {
                t0 = clock->now();
            }
            (void)fdi_isolate(&st, snap.phase, &res);
            if (clock != NULL) {
                add_cost(&cost[STEP_WALK], clock->span(t0, clock->now()));
            }
        }
        if (o == NULL) {
            continue;
        }
        if (res.status != FDI_OK) {
            o->refused++;
        } else {
            o->final_fault = res.fault;
        }
        if ((res.detected != 0u) && (o->detected_at < 0)) {
            o->detected_at = (int32_t)i;
        }
        if ((res.isolated != 0u) && (o->isolated_at < 0)) {
            o->isolated_at = (int32_t)i;
            o->fault = res.fault;
        }
    }
    return 1;
}

void flight_check(flight_report *rep, const flight_clock *clock)
{
    uint32_t f;
    (void)memset(rep, 0, sizeof(*rep));
    for (f = 0u; f < FDI_FLIGHTS; ++f) {
        const fdi_flight *fl = &fdi_flights[f];
        flight_outcome *o = &rep->flight[f];
        o->name = fl->name;
        o->detected_at = -1;
        o->isolated_at = -1;
        o->fault = FDI_FAULT_NONE;
        o->want_detected_at = fl->detected_at;
        o->want_isolated_at = fl->isolated_at;
        o->want_fault = fl->fault;
        o->want_refused = fl->refused;
        o->final_fault = FDI_FAULT_NONE;
        o->want_final_fault = fl->final_fault;
        (void)fly(fl, -1, clock, rep->cost[fl->phase], o);
        o->pass = (o->detected_at == o->want_detected_at) &&
                  (o->isolated_at == o->want_isolated_at) && (o->fault == o->want_fault) &&
                  (o->refused == o->want_refused) && (o->final_fault == o->want_final_fault);
        rep->flights++;
        if (!o->pass) {
            rep->failures++;
        }
    }
#if FDI_USES_TRACKER
    /* again, each phase's first watched sensor declared failed: timed only */
    for (f = 0u; (clock != NULL) && (f < FDI_FLIGHTS); ++f) {
        const fdi_flight *fl = &fdi_flights[f];
        const fdi_phase_model *pm = fdi_phases[fl->phase];
        if ((pm != NULL) && (pm->residual_vector != NULL)) {
            (void)fly(fl, (int32_t)pm->residual_vector->sensor[0], clock,
                      rep->cost_out[fl->phase], NULL);
        }
    }
#endif
}
