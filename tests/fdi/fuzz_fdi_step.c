/* fuzz_fdi_step.c - libFuzzer target for fdi_step, fdi_isolate and fdi_relearn (clang -fsanitize=fuzzer,address,undefined;
 * built twice by make: float and -DFDI_DOUBLE).
 *
 * The input is a sequence of records, each one snapshot stepped through one
 * fdi_state (a trailing partial record is ignored):
 *
 *   byte 0        XORed into the base row's phase id (sign-extended: 0x80..0xff
 *                 give negative ids, others unknown or the other phase)
 *   bytes 1-2     row skip s, 14 bits little endian: the base row is the golden
 *                 row (previous + 1 + s) mod FDI_GOLDEN_ROWS (the first: s mod
 *                 rows); when it starts another golden sequence than the
 *                 previous record's, fdi_init first, unless bit 15 is set;
 *                 fdi_relearn before the step when bit 14 differs from the
 *                 base row's relearn (the golden test's)
 *   then per field sizeof(fdi_real) bytes XORed into the raw bits of the base
 *   row's value, so every bit pattern occurs (NaN, Inf, huge, denormal, -0)
 *
 * An input that starts with "STATE" then has sizeof(fdi_state) bytes (fewer if
 * it ends first) XORed into the state fdi_init made (so any state bytes occur: another model's key, a
 * ring head or a path length out of bounds, NaN sums), and its records after
 * them step through that state, with no fdi_init between sequences.
 *
 * An all-zero input walks the golden rows in order as the golden test does
 * (they detect and isolate): the seed corpus (make) is such a file, and
 * mutations of it reach every path.
 *
 * Checked after every step (a failure aborts, which libFuzzer reports):
 *   - the status returned is result.status and one of the enum values, never
 *     FDI_BAD_ARGUMENT (no pointer is NULL), FDI_BAD_STATE only from state bytes;
 *   - not FDI_OK: the state is byte-identical to before and the result is the
 *     documented one (all zero, regime -1), so nothing in it is non-finite;
 *   - FDI_OK: every output value (residuals, statistics, contributions, node
 *     means) is finite, the decision fields are in range, and only the snapshot's
 *     phase state changed and it holds only finite values; residual_vector: its
 *     contributions add up (in order) to its statistic, which alarms exactly
 *     above the threshold, and are zero until it is ready; a learning phase
 *     neither ready nor alarming; a sensor named only once isolated, with no
 *     fault;
 *   - fdi_isolate (after a step that fills the isolation window, but for
 *     every seventh golden row: a due phase's snapshots are judged, not
 *     collected): FDI_OK, isolated, nothing more due (FDI_BAD_STATE only
 *     from state bytes, the state then byte-identical);
 *   - fdi_relearn: FDI_OK (FDI_BAD_STATE only from state bytes, the state
 *     then byte-identical), every phase's latches and isolation window clear;
 *   - fdi_sensor_out (a golden row's declared sensor): refused only as
 *     FDI_BAD_ARGUMENT (another sensor out) or, from state bytes,
 *     FDI_BAD_STATE, the state then byte-identical;
 * and under ASan + UBSan no memory error and no undefined behaviour.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fdi.h"
#include "fdi_golden.h"

#define RECORD_BYTES (3u + (FDI_N_FIELDS * sizeof(fdi_real)))
#define STATE_MARK "STATE"
#define STATE_MARK_BYTES 5u

#define CHECK(cond)                                                                     \
    do {                                                                                \
        if (!(cond)) {                                                                  \
            (void)fprintf(stderr, "fuzz_fdi_step: record %lu: check failed: %s\n",      \
                          (unsigned long)rec, #cond);                                   \
            abort();                                                                    \
        }                                                                               \
    } while (0)

static int finite_all(const fdi_real *v, size_t n)
{
    size_t i;
    for (i = 0u; i < n; ++i) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

static void snapshot_of(const uint8_t *r, uint32_t row, fdi_snapshot *snap)
{
    size_t j;
    size_t b;
    snap->phase = fdi_golden_in[row].phase ^ (int32_t)(int8_t)r[0];
    for (j = 0u; j < FDI_N_FIELDS; ++j) {
        fdi_real base = (fdi_real)fdi_golden_in[row].field[j];
        uint8_t bits[sizeof(fdi_real)];
        (void)memcpy(bits, &base, sizeof bits);
        for (b = 0u; b < sizeof bits; ++b) {
            bits[b] ^= r[3u + (j * sizeof(fdi_real)) + b];
        }
        (void)memcpy(&snap->field[j], bits, sizeof bits);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static fdi_state st; /* static: large; cleared by fdi_init for every input */
    static fdi_state before;
    fdi_snapshot snap;
    fdi_result res;
    fdi_result refused;
    uint32_t row = FDI_GOLDEN_ROWS - 1u;
    uint32_t seq = UINT32_MAX;
    size_t rec;

    int crafted = 0; /* the state's bytes come from the input */

    rec = 0u;
    CHECK(fdi_init(&st) == FDI_OK);
    if ((size >= STATE_MARK_BYTES) && (memcmp(data, STATE_MARK, STATE_MARK_BYTES) == 0)) {
        uint8_t *bytes = (uint8_t *)&st;
        const size_t n = (size - STATE_MARK_BYTES < sizeof st) ? size - STATE_MARK_BYTES : sizeof st;
        size_t b;
        for (b = 0u; b < n; ++b) {
            bytes[b] ^= data[STATE_MARK_BYTES + b];
        }
        data += STATE_MARK_BYTES + n;
        size -= STATE_MARK_BYTES + n;
        crafted = 1;
    }
    for (rec = 0u; ((rec + 1u) * RECORD_BYTES) <= size; ++rec) {
        const uint8_t *r = data + (rec * RECORD_BYTES);
        const uint32_t skip = (uint32_t)r[1] | ((uint32_t)(r[2] & 0x3fu) << 8);
        fdi_status s;
        row = (row + 1u + skip) % FDI_GOLDEN_ROWS;
        if ((fdi_golden_in[row].seq != seq) && ((r[2] & 0x80u) == 0u) && !crafted) {
            CHECK(fdi_init(&st) == FDI_OK);
        }
        seq = fdi_golden_in[row].seq;
        if (((r[2] & 0x40u) != 0u) != (fdi_golden_in[row].relearn != 0u)) {
            before = st;
            s = fdi_relearn(&st);
            CHECK(s == FDI_OK || (s == FDI_BAD_STATE && crafted));
            if (s != FDI_OK) {
                CHECK(memcmp(&st, &before, sizeof st) == 0);
            } else {
                int32_t q;
                for (q = 0; q < (int32_t)FDI_N_PHASE_IDS; ++q) {
                    CHECK(st.phase[q].detected == 0u && st.phase[q].isolated == 0u &&
                          st.phase[q].fault == 0u && st.phase[q].collected == 0u);
                }
            }
        }
#if FDI_USES_TRACKER
        if (fdi_golden_in[row].failed != 0u) { /* a sensor declared failed, as the golden row */
            before = st;
            s = fdi_sensor_out(&st, (int32_t)fdi_golden_in[row].failed - 1);
            if (s != FDI_OK) { /* refused (another sensor out, a crafted state): nothing written */
                CHECK(s == FDI_BAD_ARGUMENT || (s == FDI_BAD_STATE && crafted));
                CHECK(memcmp(&st, &before, sizeof st) == 0);
            }
        }
#endif
        memset(&snap, 0, sizeof snap);
        snapshot_of(r, row, &snap);
        before = st;
        memset(&res, 0xa5, sizeof res); /* no field may be left as it was */

        s = fdi_step(&st, &snap, &res);

        CHECK(s == res.status);
        CHECK(res.due <= 1u && (res.due == 0u || s == FDI_OK));
        if ((s == FDI_OK) && (res.due != 0u) && ((row % 7u) != 3u)) {
            /* step 9, fdi_isolate's (not always: a due phase's next snapshots are judged,
             * not collected) */
            static fdi_state walked_from;
            fdi_status w;
            walked_from = st;
            w = fdi_isolate(&st, snap.phase, &res);
            CHECK(w == FDI_OK || (w == FDI_BAD_STATE && crafted));
            if (w != FDI_OK) {
                CHECK(memcmp(&st, &walked_from, sizeof st) == 0);
            } else {
                CHECK(res.due == 0u && res.isolated == 1u && res.status == FDI_OK);
            }
        }
        CHECK(s == FDI_OK || s == FDI_INVALID_INPUT || s == FDI_UNKNOWN_PHASE ||
              s == FDI_OUT_OF_ENVELOPE || s == FDI_MODEL_NONFINITE ||
              (s == FDI_BAD_STATE && crafted));
        if (s != FDI_OK) {
            CHECK(memcmp(&st, &before, sizeof st) == 0);
            memset(&refused, 0, sizeof refused);
            refused.status = s;
            refused.regime = -1;
            CHECK(memcmp(&res, &refused, sizeof res) == 0);
            CHECK(finite_all(res.residual, FDI_MAX_VARIANTS) &&
                  finite_all(res.statistic, FDI_MAX_VARIANTS) &&
                  finite_all(res.contributions, FDI_MAX_SENSORS) &&
                  finite_all(res.means, FDI_MAX_DEPTH));
        } else {
            const fdi_phase_model *pm = fdi_phases[snap.phase];
            const fdi_phase_state *ps = &st.phase[snap.phase];
            int32_t q;
            size_t v;
            CHECK(finite_all(res.residual, FDI_MAX_VARIANTS));
            CHECK(finite_all(res.statistic, FDI_MAX_VARIANTS));
            CHECK(finite_all(res.contributions, FDI_MAX_SENSORS));
            CHECK(finite_all(res.means, FDI_MAX_DEPTH));
            CHECK(res.regime >= 0 && res.regime < (int)pm->n_regimes);
            CHECK(res.path_len <= FDI_MAX_DEPTH && res.fault < FDI_N_FAULTS);
            CHECK(res.detected <= 1u && res.isolated <= 1u && res.alarm <= 1u);
            /* isolated: a fault named, or (signatures) "unknown" with none */
            CHECK(res.isolated == 0u ||
                  (res.detected != 0u && res.path_len > 0u &&
                   ((res.fault != FDI_FAULT_NONE) == (res.unknown == 0u && res.sensor == 0u))));
            CHECK(res.sensor <= FDI_N_FIELDS && (res.sensor == 0u || res.isolated != 0u));
            CHECK(res.learning <= 1u &&
                  (res.learning == 0u || (res.ready[0] == 0u && res.alarm == 0u)));
            CHECK(res.alarm == 0u || res.detected != 0u);
            CHECK(res.unknown == 0u || res.isolated != 0u);
            CHECK(isfinite(res.severity));
            CHECK(isfinite(res.margin));
            CHECK(res.severity >= 0 || res.sensor != 0u); /* a fault a loss; a bias either sign */
            {
                const uint16_t window =
                    (pm->isolation == (uint8_t)FDI_ISOLATION_FAULT_TREE) ? pm->fault_tree->window
                    : (pm->isolation == (uint8_t)FDI_ISOLATION_SIGNATURES) ? pm->signatures->window
                                                                            : 0u;
                CHECK(res.collected <= window);
            }
            for (v = 0u; v < FDI_MAX_VARIANTS; ++v) {
                const size_t nv = (pm->detection == (uint8_t)FDI_DETECTION_EGT_MODELS)
                                      ? pm->egt_models->n_variants
                                      : 1u;
                CHECK(res.ready[v] <= 1u && res.variant_alarm[v] <= res.ready[v]);
                CHECK(v < nv || (res.residual[v] == 0 && res.ready[v] == 0u));
            }
            if (pm->detection == (uint8_t)FDI_DETECTION_RESIDUAL_VECTOR) {
                const fdi_residual_vector *rm = pm->residual_vector;
                fdi_real total = 0;
                for (v = 0u; v < FDI_MAX_SENSORS; ++v) {
                    CHECK(res.contributions[v] >= 0);
                    CHECK((v < rm->n_sensors && res.ready[0] != 0u) || res.contributions[v] == 0);
                    total += res.contributions[v];
                }
                /* the scan's statistic is |S(k)|^2 / k, its contributions each
                 * S_i(k)^2 / k: their sum is it to rounding; a window's, exactly */
                CHECK(res.residual[0] == 0 &&
                      (rm->scan != 0u ? fabs((double)res.statistic[0] - (double)total) <=
                                            1e-5 * (double)res.statistic[0]
                                      : res.statistic[0] == total));
                fdi_real thr = rm->threshold;
#if FDI_USES_TRACKER
                {
                    const uint32_t out = st.phase[snap.phase].residual_vector.tracked.out;
                    if (out != 0u) { /* a sensor declared failed: its own threshold */
                        thr = rm->out_threshold[out - 1u];
                    }
                }
#endif
                {
                    /* the matched test (a tracked phase): judged only where the scan
                     * is silent, its statistic a square; an alarm of its own */
                    int matched_alarm = 0;
#if FDI_USES_TRACKER
                    CHECK(res.matched >= 0 && (rm->n_matched != 0u || res.matched == 0));
                    CHECK(res.matched == 0 || (res.ready[0] != 0u && !(total > thr)) ||
                          fabs((double)total - (double)thr) <= 1e-5 * (double)thr);
                    matched_alarm = (rm->n_matched != 0u) && (res.matched > rm->matched_threshold);
#endif
                    CHECK(res.variant_alarm[0] ==
                          (((res.ready[0] != 0u && total > thr) || matched_alarm) ? 1u : 0u));
                }
                CHECK(res.alarm == res.variant_alarm[0]);
#if FDI_USES_RESIDUAL_VECTOR
                CHECK(crafted || finite_all(&ps->residual_vector.ring[0][0],
                                 sizeof ps->residual_vector.ring / sizeof ps->residual_vector.ring[0][0]));
#if FDI_USES_TRACKER
                CHECK(crafted || (finite_all(ps->residual_vector.tracked.base, FDI_MAX_SENSORS) &&
                                  finite_all(ps->residual_vector.tracked.start, FDI_MAX_SENSORS) &&
                                  finite_all(ps->residual_vector.tracked.inputs, FDI_MAX_RV_INPUTS)));
#endif
                CHECK(ps->residual_vector.head < rm->window && ps->residual_vector.count <= rm->window);
#endif
            } else {
                for (v = 0u; v < FDI_MAX_SENSORS; ++v) {
                    CHECK(res.contributions[v] == 0);
                }
            }
            /* a window full before the step (not walked: due) takes no snapshot */
            if ((before.phase[snap.phase].isolated == 0u) && (res.collected != 0u)) {
                const uint16_t window =
                    (pm->isolation == (uint8_t)FDI_ISOLATION_FAULT_TREE) ? pm->fault_tree->window
                    : (pm->isolation == (uint8_t)FDI_ISOLATION_SIGNATURES) ? pm->signatures->window
                                                                            : 0u;
                CHECK(before.phase[snap.phase].collected < window || crafted ||
                      res.collected == window);
            }
            /* latched flags never clear */
            CHECK(res.detected >= before.phase[snap.phase].detected);
            CHECK(res.isolated >= before.phase[snap.phase].isolated);
            for (q = 0; q < (int32_t)FDI_N_PHASE_IDS; ++q) {
                if (q != snap.phase) {
                    CHECK(memcmp(&st.phase[q], &before.phase[q], sizeof st.phase[q]) == 0);
                }
            }
            /* a state of finite values keeps them (crafted bytes may not be) */
#if FDI_USES_EGT_MODELS
            CHECK(crafted || finite_all(&ps->egt_models.ring[0][0],
                                        sizeof ps->egt_models.ring / sizeof ps->egt_models.ring[0][0]));
#endif
            CHECK(crafted || (finite_all(ps->fault_tree.sums, FDI_MAX_NODES) &&
                              finite_all(ps->fault_tree.means, FDI_MAX_DEPTH)));
#if FDI_USES_SIGNATURES
            CHECK(crafted || finite_all(ps->signatures.sums, FDI_MAX_SIG_SUMS));
#endif
        }
    }
    return 0;
}
