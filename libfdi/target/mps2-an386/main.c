/* main.c - libfdi on the emulated Cortex-M4 (QEMU mps2-an386): the golden
 * vectors (the host test's golden_check), the closed-loop flights
 * (flight_check) and the instructions of one fdi_step by kind of step.
 * Lines start with "golden:", "flight:" or "icount:"; main returns 0 when
 * every check passed (the reset handler turns that into QEMU's exit 0). */
#include "fdi.h"
#include "flight_check.h"
#include "golden_check.h"
#include "print.h"
#include "timer.h"

void golden_print_failure(uint32_t row, const char *what, double c, double ref)
{
    print_str("golden: FAIL row ");
    print_u32(row);
    print_str(": ");
    print_str(what);
    print_str(": libfdi ");
    print_real(c);
    print_str(", reference ");
    print_real(ref);
    print_str("\n");
}

static int run_golden(void)
{
    golden_report rep;
    golden_check(&rep);
    print_str("golden: ");
    print_u32(rep.rows);
    print_str(" rows, ");
    print_u32(rep.compared);
    print_str(" compared, ");
    print_u32(rep.exact);
    print_str(" of ");
    print_u32(rep.values);
    print_str(" values exact, worst ");
    print_real(rep.worst);
    print_str(" of tolerance, ");
    print_u32(rep.near_diffs);
    print_str(" near-threshold differences (");
    print_u32(rep.skipped);
    print_str(" rows skipped), ");
    print_u32(rep.failures);
    print_str(" failures\n");
    return (rep.failures == 0u) && (rep.compared > (rep.rows / 2u));
}

/* The contract labels: fdi_types.h's FDI_FAULTS, each as its label (FDI_FAULT
 * made the enum there). */
#undef FDI_FAULT
#define FDI_FAULT(e, name) name,
static const char *const fault_names[FDI_N_FAULTS] = {FDI_FAULTS};

static const char *fault_name(int32_t f)
{
    return ((f >= 0) && (f < (int32_t)FDI_N_FAULTS)) ? fault_names[f] : "?";
}

static void print_flight(const flight_outcome *o)
{
    print_str(o->pass ? "flight: ok   " : "flight: FAIL ");
    print_str(o->name);
    print_str(": detected at ");
    print_i32(o->detected_at);
    print_str(" (spec ");
    print_i32(o->want_detected_at);
    print_str("), isolated at ");
    print_i32(o->isolated_at);
    print_str(" (spec ");
    print_i32(o->want_isolated_at);
    print_str("), fault ");
    print_str(fault_name(o->fault));
    print_str(" (spec ");
    print_str(fault_name(o->want_fault));
    print_str("), refused ");
    print_u32(o->refused);
    print_str(" (spec ");
    print_u32(o->want_refused);
    print_str("), finally ");
    print_str(fault_name(o->final_fault));
    print_str(" (spec ");
    print_str(fault_name(o->want_final_fault));
    print_str(")\n");
}

/* Instructions between two back-to-back timer reads, made as flight_check
 * makes them (through the clock's pointer); measured in main. */
static uint32_t empty_insns;

static uint32_t step_insns(uint32_t before, uint32_t after)
{
    return timer_insns(after - before) - empty_insns;
}

static const flight_clock icount_clock = {timer_ticks, step_insns};

/* Read through a volatile pointer, as flight_check reads it: the empty
 * interval then has the call overhead a step's figure has. */
static const flight_clock *volatile clock_ptr = &icount_clock;

static uint32_t empty_interval(void)
{
    const uint32_t t0 = clock_ptr->now();
    const uint32_t t1 = clock_ptr->now();
    return timer_insns(t1 - t0);
}

static const char *const kind_names[STEP_KINDS] = {
    "learning (a tracked phase's baseline: no statistic)",
    "filling (a window not yet full)",
    "healthy (windows full, no alarm)",
    "detection (first alarm; also the first isolation snapshot, every node)",
    "collecting (detected; every tree node's fault index)",
    "walk (fdi_isolate, once the isolation window is full; not a step)",
    "isolated (after the walk: detection only)",
    "refused (status not OK)",
};

static void print_costs(flight_cost cost[FDI_N_PHASE_IDS][STEP_KINDS], const char *what)
{
    static const char *const phase_names[FDI_N_PHASE_IDS] = {"takeoff", "cruise"};
    uint32_t p;
    uint32_t k;
    for (p = 0u; p < (uint32_t)FDI_N_PHASE_IDS; ++p) {
        for (k = 0u; k < (uint32_t)STEP_KINDS; ++k) {
            const flight_cost *c = &cost[p][k];
            if (c->n == 0u) {
                continue;
            }
            print_str("icount: ");
            print_str(phase_names[p]);
            print_str(what);
            print_str(" ");
            print_str(kind_names[k]);
            print_str(": min ");
            print_u32(c->min);
            print_str(", max ");
            print_u32(c->max);
            print_str(", mean ");
            print_tenths(((c->sum * 10u) + (c->n / 2u)) / c->n);
            print_str(" instructions over ");
            print_u32(c->n);
            print_str(" steps\n");
        }
    }
}

int main(void)
{
    static flight_report frep;
    uint32_t known;
    uint32_t f;
    int pass;

    print_str("libfdi on mps2-an386 (Cortex-M4F), model ");
    print_str(fdi_model_hash());
    print_str(", fdi_state ");
    print_u32((uint32_t)FDI_STATE_BYTES);
    print_str(" bytes\n");

    pass = run_golden();

    timer_start();
    empty_insns = empty_interval();
    known = timer_check();
    flight_check(&frep, clock_ptr);
    for (f = 0u; f < frep.flights; ++f) {
        print_flight(&frep.flight[f]);
    }
    print_str((frep.failures == 0u) ? "flight: all " : "flight: FAILED ");
    print_u32(frep.flights - frep.failures);
    print_str(" of ");
    print_u32(frep.flights);
    print_str(" flights agree with the specification\n");
    pass = pass && (frep.failures == 0u);

    print_str("icount: executed instructions of one fdi_step call (float, -Os), counted by QEMU "
              "-icount shift=");
    print_u32(TIMER_ICOUNT_SHIFT);
    print_str(" and CMSDK APB timer 0 read before and after the call, minus the ");
    print_u32(empty_insns);
    print_str("-instruction interval between two back-to-back reads (so a figure is fdi_step "
              "itself plus its call: argument setup and bl, 3 instructions in this build); a known ");
    print_u32(TIMER_CHECK_INSNS);
    print_str("-instruction sequence measures ");
    print_u32(known);
    print_str((known == TIMER_CHECK_INSNS) ? " (exact)\n"
                                           : " (NOT instruction counts: run QEMU with -icount)\n");
    print_costs(frep.cost, "");
    print_costs(frep.cost_out, ", a sensor failed,");

    print_str(pass ? "PASS\n" : "FAIL\n");
    return pass ? 0 : 1;
}
