/* golden_check.c - see golden_check.h. */
#include "golden_check.h"

#include <math.h>
#include <string.h>

#include "fdi.h"
#include "fdi_golden.h"

#define MAX_PRINTED 20u

#ifndef GOLDEN_NO_STDIO
#include <stdio.h>

void golden_print_failure(uint32_t row, const char *what, double c, double ref)
{
    printf("golden row %lu: %s: libfdi %.9g, reference %.9g\n", (unsigned long)row, what, c, ref);
}
#endif

static void fail(golden_report *rep, uint32_t row, const char *what, double c, double ref)
{
    if (rep->failures < MAX_PRINTED) {
        golden_print_failure(row, what, c, ref);
    }
    rep->failures++;
}

static void value(golden_report *rep, uint32_t row, const char *what, fdi_real c, fdi_real ref,
                  fdi_real tol)
{
    const double err = fabs((double)c - (double)ref);
    const double t = (double)tol + 1e-30;
    rep->values++;
    if (err == 0.0) {
        rep->exact++;
    }
    if (err / t > rep->worst) {
        rep->worst = err / t;
    }
    if (!(err <= t)) {
        fail(rep, row, what, (double)c, (double)ref);
    }
}

static int decisions_differ(const fdi_result *r, const fdi_golden_expect *e)
{
    int d = (r->alarm != e->alarm) || (r->detected != e->detected) ||
            (r->isolated != e->isolated) || (r->fault != e->fault) ||
            (r->path_len != e->path_len) || (r->unknown != e->unknown) ||
            (r->group != e->group) || (r->sensor != e->sensor) || (r->learning != e->learning);
    uint32_t j;
    for (j = 0u; j < FDI_MAX_VARIANTS; ++j) {
        d = d || (r->variant_alarm[j] != e->variant_alarm[j]);
    }
    for (j = 0u; j < FDI_MAX_DEPTH; ++j) {
        d = d || (r->path[j] != e->path[j]);
    }
    return d;
}

#if FDI_USES_TRACKER && FDI_GOLDEN_BASELINE
/* A tracked phase's baseline after the row (fdi_baseline), as the
 * specification's TrackedState holds it: b, start and the inputs' mean. */
static void check_baseline(golden_report *rep, uint32_t row, const fdi_state *st, int32_t phase,
                           const fdi_golden_expect *e)
{
    fdi_real b[FDI_MAX_SENSORS] = {0};
    fdi_real start[FDI_MAX_SENSORS] = {0};
    fdi_real inputs[FDI_MAX_RV_INPUTS] = {0};
    uint32_t j;
    if (fdi_baseline(st, phase, b, start, inputs) != FDI_OK) {
        return; /* not a tracked phase's row */
    }
    for (j = 0u; j < FDI_MAX_SENSORS; ++j) {
        value(rep, row, "baseline", b[j], e->base[j], FDI_GOLDEN_TOL * (1 + fabs(e->base[j])));
        value(rep, row, "baseline start", start[j], e->start[j],
              FDI_GOLDEN_TOL * (1 + fabs(e->start[j])));
    }
    for (j = 0u; j < FDI_MAX_RV_INPUTS; ++j) {
        value(rep, row, "baseline inputs", inputs[j], e->inputs[j],
              FDI_GOLDEN_TOL * (1 + fabs(e->inputs[j])));
    }
}
#endif

void golden_check(golden_report *rep)
{
    static fdi_state st;
    static fdi_state before;
    fdi_snapshot snap;
    fdi_result res;
    uint32_t i;
    uint32_t j;
    int seq = -1;
    int skipping = 0;
    (void)memset(rep, 0, sizeof(*rep));
    for (i = 0u; i < FDI_GOLDEN_ROWS; ++i) {
        const fdi_golden_input *in = &fdi_golden_in[i];
        const fdi_golden_expect *e = &fdi_golden_out[i];
        if ((int)in->seq != seq) {
            seq = (int)in->seq;
            skipping = 0;
            (void)fdi_init(&st);
        }
        rep->rows++;
        if (skipping) {
            rep->skipped++;
            continue;
        }
        snap.phase = in->phase;
        for (j = 0u; j < FDI_N_FIELDS; ++j) {
            snap.field[j] = (fdi_real)in->field[j];
        }
        if ((in->relearn != 0u) && (fdi_relearn(&st) != FDI_OK)) { /* a wash: every phase */
            fail(rep, i, "fdi_relearn refused the state", 1, 0);
        }
#if FDI_USES_TRACKER
        if ((in->failed != 0u) && (fdi_sensor_out(&st, (int32_t)in->failed - 1) != FDI_OK)) {
            fail(rep, i, "fdi_sensor_out refused the sensor", 1, 0);
        }
#else
        if (in->failed != 0u) {
            fail(rep, i, "a sensor declared failed in a model that tracks nothing", 1, 0);
        }
#endif
        before = st;
        (void)fdi_step(&st, &snap, &res);
        if ((res.status == FDI_OK) && (res.due != 0u) &&
            (fdi_isolate(&st, snap.phase, &res) != FDI_OK)) { /* step 9: the specification's */
            fail(rep, i, "fdi_isolate refused the state", 1, 0);
        }
        rep->compared++;
        if ((uint8_t)res.status != e->status) {
            fail(rep, i, "status", res.status, e->status);
            continue;
        }
#if FDI_USES_TRACKER && FDI_GOLDEN_BASELINE
        check_baseline(rep, i, &st, in->phase, e);
#endif
        if (res.status != FDI_OK) {
            if (memcmp(&before, &st, sizeof st) != 0) {
                fail(rep, i, "state changed by a refused snapshot", 1, 0);
            }
            continue;
        }
        if (res.regime != e->regime || res.collected != e->collected) {
            fail(rep, i, "regime/collected", res.regime * 1000 + res.collected,
                 e->regime * 1000 + e->collected);
        }
        if (decisions_differ(&res, e)) {
            if (e->near) { /* allowed; later rows of the sequence follow another state */
                rep->near_diffs++;
                skipping = 1;
                continue;
            }
            fail(rep, i, "decision (alarm/detected/isolated/fault/path)",
                 res.alarm * 1000 + res.isolated * 100 + res.fault,
                 e->alarm * 1000 + e->isolated * 100 + e->fault);
            continue;
        }
        for (j = 0u; j < FDI_MAX_VARIANTS; ++j) {
            if (res.ready[j] != e->ready[j]) {
                fail(rep, i, "ready", res.ready[j], e->ready[j]);
            }
            value(rep, i, "residual", res.residual[j], e->residual[j], e->residual_tol[j]);
            value(rep, i, "statistic", res.statistic[j], e->statistic[j], e->statistic_tol[j]);
        }
        for (j = 0u; j < FDI_MAX_SENSORS; ++j) {
            value(rep, i, "contribution", res.contributions[j], e->contributions[j],
                  e->contributions_tol[j]);
        }
        for (j = 0u; j < e->path_len; ++j) {
            value(rep, i, "node mean", res.means[j], e->means[j], e->means_tol[j]);
        }
        value(rep, i, "severity", res.severity, e->severity, e->severity_tol);
        value(rep, i, "margin", res.margin, e->margin, e->margin_tol);
        if (!(isfinite(res.residual[0]) && isfinite(res.statistic[0]) &&
              isfinite(res.contributions[0]))) {
            fail(rep, i, "a non-finite output", 0, 0);
        }
    }
}
