/* demo_flight.c - the demo firmware: what a firmware engineer copies.
 *
 * The generated model (fdi_model.h/.c, `jetfdi codegen`) is linked with
 * libfdi; the caller owns the state (a static object here: no heap); each
 * snapshot goes in as an fdi_snapshot (the phase and the fields in
 * FDI_FIELDS order) and fdi_step says what it found; when the isolation
 * window is full (fdi_result.due) fdi_isolate walks it. The scenarios are
 * engine_sim flights embedded as fdi_flights.h (tests/fdi/flight_vectors.py),
 * each with the detector specification's verdict, which the firmware must
 * share. Per scenario it prints when it detected, what it named (fault,
 * severity, margin, or "unknown" and why) and what each step cost. The board
 * (board.h) prints and counts instructions: board_host.c, board_m4.c.
 * main returns 0 when every scenario agrees with the specification. */
#include "board.h"
#include "fdi.h"
#include "fdi_flights.h"

/* The caller-owned state: FDI_STATE_BYTES, fixed, one for the whole engine. */
static fdi_state state;

/* Contract labels of the faults (fdi_types.h's FDI_FAULTS). */
#undef FDI_FAULT
#define FDI_FAULT(e, name) name,
static const char *const fault_names[FDI_N_FAULTS] = {FDI_FAULTS};

/* The snapshot fields' column names (fdi_types.h's FDI_FIELDS): a persistent
 * sensor bias named (fdi_result.sensor, 1 + its field). */
#undef FDI_FIELD
#define FDI_FIELD(e, name) name,
static const char *const field_names[FDI_N_FIELDS] = {FDI_FIELDS};

/* Why no fault was named (fdi_result.unknown, fdi_unknown). */
static const char *const unknown_reasons[] = {"", "unexplained", "unconfirmed", "sensor bias",
                                              "two faults"};

/* x to two decimals (the boards print integers and text). */
static void print_2dp(double x)
{
    uint32_t c;
    if (x < 0.0) {
        board_print("-");
        x = -x;
    }
    c = (x < 4.0e7) ? (uint32_t)((x * 100.0) + 0.5) : 4000000000u;
    board_print_u32(c / 100u);
    board_print((c % 100u) < 10u ? ".0" : ".");
    board_print_u32(c % 100u);
}

typedef struct {
    int32_t detected_at; /* snapshot of the first alarm, -1: none */
    int32_t isolated_at; /* snapshot of the decision, -1: none */
    fdi_result decision; /* the result at the decision */
    uint32_t steps, refused;
    uint32_t insns_min, insns_max, insns_sum;
    uint32_t insns_healthy_max; /* the worst step before any alarm */
    uint32_t insns_decision;    /* fdi_isolate: the walk that decided the isolation */
} scenario_outcome;

static void fly(const fdi_flight *f, scenario_outcome *o)
{
    fdi_snapshot snap;
    fdi_result res;
    uint32_t i;
    uint32_t j;
    o->detected_at = -1;
    o->isolated_at = -1;
    o->steps = 0u;
    o->refused = 0u;
    o->insns_min = 0xFFFFFFFFu;
    o->insns_max = 0u;
    o->insns_sum = 0u;
    o->insns_healthy_max = 0u;
    o->insns_decision = 0u;
    (void)fdi_init(&state); /* a new flight: a fresh state */
    for (i = 0u; i < (uint32_t)f->rows; ++i) {
        uint32_t t0;
        uint32_t t1;
        uint32_t n;
        uint32_t walk = 0u; /* fdi_isolate's instructions, when it walked */
        /* the sensor drivers' readings, in FDI_FIELDS order */
        snap.phase = f->phase;
        for (j = 0u; j < (uint32_t)FDI_N_FIELDS; ++j) {
            snap.field[j] = (fdi_real)fdi_flight_field[f->first + i][j];
        }
        t0 = board_now();
        (void)fdi_step(&state, &snap, &res);
        t1 = board_now();
        n = board_insns(t0, t1);
        if ((res.status == FDI_OK) && (res.due != 0u)) {
            /* the isolation window is full: its walk, once, where the firmware has
             * the time (here at once; a lower-priority task would do) */
            t0 = board_now();
            (void)fdi_isolate(&state, snap.phase, &res);
            t1 = board_now();
            walk = board_insns(t0, t1);
        }
        o->steps++;
        o->insns_sum += n;
        o->insns_min = (n < o->insns_min) ? n : o->insns_min;
        o->insns_max = (n > o->insns_max) ? n : o->insns_max;
        if (res.status != FDI_OK) {
            o->refused++; /* the state is untouched: the next snapshot goes on */
            continue;
        }
        if ((res.detected == 0u) && (n > o->insns_healthy_max)) {
            o->insns_healthy_max = n;
        }
        if ((res.detected != 0u) && (o->detected_at < 0)) {
            o->detected_at = (int32_t)i;
        }
        if ((res.isolated != 0u) && (o->isolated_at < 0)) {
            o->isolated_at = (int32_t)i;
            o->decision = res;
            o->insns_decision = walk;
        }
    }
}

static void report(const fdi_flight *f, const scenario_outcome *o, int agrees)
{
    board_print("scenario ");
    board_print(f->name);
    board_print(": ");
    if (o->detected_at < 0) {
        board_print("not detected");
    } else {
        board_print("detected at snapshot ");
        board_print_i32(o->detected_at);
        if (o->isolated_at < 0) {
            board_print(", not isolated");
        } else if ((o->decision.sensor != 0u) && (o->decision.sensor <= FDI_N_FIELDS)) {
            board_print(", named ");
            board_print(field_names[o->decision.sensor - 1u]);
            board_print(" at snapshot ");
            board_print_i32(o->isolated_at);
            board_print(" (a sensor bias of ");
            print_2dp((double)o->decision.severity);
            board_print(" %)");
        } else if (o->decision.unknown != 0u) {
            board_print(", named unknown (");
            board_print(unknown_reasons[(o->decision.unknown < 5u) ? o->decision.unknown : 0u]);
            board_print(") at snapshot ");
            board_print_i32(o->isolated_at);
        } else {
            board_print(", named ");
            board_print(fault_names[(o->decision.fault < FDI_N_FAULTS) ? o->decision.fault : 0u]);
            board_print(" at snapshot ");
            board_print_i32(o->isolated_at);
            board_print(" (severity ");
            print_2dp((double)o->decision.severity);
            board_print(" %, margin ");
            print_2dp((double)o->decision.margin);
            board_print(")");
        }
    }
    board_print("; refused ");
    board_print_u32(o->refused);
    board_print(agrees ? "; specification agrees" : "; specification DIFFERS");
    if (board_counts() && (o->steps > 0u)) {
        board_print("; instructions per step min ");
        board_print_u32(o->insns_min);
        board_print(" mean ");
        board_print_u32((o->insns_sum + (o->steps / 2u)) / o->steps);
        board_print(" max ");
        board_print_u32(o->insns_max);
        board_print(" (healthy at most ");
        board_print_u32(o->insns_healthy_max);
        if (o->isolated_at >= 0) {
            board_print(", the decision ");
            board_print_u32(o->insns_decision);
        }
        board_print(")");
    }
    board_print("\n");
}

int main(void)
{
    uint32_t k;
    uint32_t agree = 0u;
    board_init();
    board_print("demo firmware: model ");
    board_print(fdi_model_hash());
    board_print(", state ");
    board_print_u32((uint32_t)FDI_STATE_BYTES);
    board_print(" bytes, ");
    board_print_u32((uint32_t)FDI_FLIGHTS);
    board_print(" scenarios\n");
    for (k = 0u; k < (uint32_t)FDI_FLIGHTS; ++k) {
        static scenario_outcome o;
        const fdi_flight *f = &fdi_flights[k];
        int agrees;
        fly(f, &o);
        agrees = (o.detected_at == f->detected_at) && (o.isolated_at == f->isolated_at) &&
                 (o.refused == f->refused) &&
                 ((o.isolated_at < 0) || (o.decision.fault == f->fault));
        agree += (uint32_t)(agrees != 0);
        report(f, &o, agrees);
    }
    board_print("demo firmware: ");
    board_print_u32(agree);
    board_print(" of ");
    board_print_u32((uint32_t)FDI_FLIGHTS);
    board_print(" scenarios as the specification says\n");
    return (agree == (uint32_t)FDI_FLIGHTS) ? 0 : 1;
}
