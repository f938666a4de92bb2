/*
 * fdi_egt_models.c - detection method "egt_models" (the thesis's EGT
 * formulas; jetfdi.detector.egt_models): steps 4-6 and its part of step 8
 * (the step order: fdi_method.h). Per variant and regime a generated model
 * of EGT; z = (EGT - model) / scale into the variant's ring
 * (fdi_window.h), and a variant alarms when the mean of z over its window
 * exceeds its threshold; the phase alarms when any variant does.
 *
 * Cost per step: per variant one EGT formula and one window sum (its
 * window's length). Compiled empty unless the model uses the method
 * (FDI_USES_EGT_MODELS). Its table, state and pending: fdi_egt_models.h; its
 * operations' contracts: fdi_method.h (fdi_detection_ops).
 */
#include "fdi_method.h"
#include "fdi_window.h"

#if FDI_USES_EGT_MODELS

static bool fdi_egt_models_decide(const fdi_phase_model *pm, const fdi_phase_state *ps,
                                  const fdi_real *f, int regime, fdi_detection_pending *d,
                                  fdi_result *result)
{
    const fdi_egt_models *dm = pm->egt_models;
    const fdi_egt_models_state *ds = &ps->egt_models;
    fdi_egt_models_pending *p = &d->egt_models;
    const uint8_t n_regimes = pm->n_regimes;
    bool ok = true;
    const uint8_t nv = dm->n_variants; /* in a local: stores through result would reload it */
    uint8_t v;
    /* Step 4: residuals; each variant's, scaled by its regime's scale. */
    for (v = 0u; v < nv; ++v) {
        const fdi_regime_model *m = &dm->models[((uint16_t)v * n_regimes) + (uint16_t)regime];
        const fdi_real r = f[FDI_T_LPT_K] - m->egt(f);
        p->z[v] = r / m->scale;
        result->residual[v] = r;
        if (!fdi_bounded(p->z[v], FDI_VALUE_LIMIT)) {
            ok = false;
            break; /* the snapshot is refused: no further formula */
        }
    }
    /* Steps 5-6: statistic and decision, on the rings as they would be after
     * this snapshot (read, not written). */
    for (v = 0u; ok && (v < nv); ++v) {
        const uint16_t w = dm->window[v];
        if (fdi_window_ready(ds->count[v], w)) {
            const fdi_real total = fdi_window_sum(ds->ring[v], ds->head[v], w, p->z[v]);
            result->statistic[v] = total / (fdi_real)w;
            result->ready[v] = 1u;
            result->variant_alarm[v] = (FDI_ABS(result->statistic[v]) > dm->threshold[v]) ? 1u : 0u;
            if (result->variant_alarm[v] != 0u) {
                result->alarm = 1u;
            }
        }
    }
    return ok;
}

static void fdi_egt_models_commit(const fdi_phase_model *pm, fdi_phase_state *ps,
                                  const fdi_detection_pending *d)
{
    const fdi_egt_models *dm = pm->egt_models;
    fdi_egt_models_state *ds = &ps->egt_models;
    const fdi_egt_models_pending *p = &d->egt_models;
    const uint8_t nv = dm->n_variants;
    uint8_t v;
    for (v = 0u; v < nv; ++v) {
        const uint16_t w = dm->window[v];
        ds->ring[v][ds->head[v]] = p->z[v];
        fdi_window_advance(&ds->head[v], &ds->count[v], w);
    }
}

/* Without its table (which codegen always writes) there is nothing to check. */
static bool fdi_egt_models_bounded(const fdi_phase_model *pm, const fdi_phase_state *ps)
{
    const fdi_egt_models *dm = pm->egt_models;
    const fdi_egt_models_state *ds = &ps->egt_models;
    uint32_t bad = 0u; /* OR-ed, not branched: one test at the end */
    if (dm != NULL) {
        uint8_t v;
        for (v = 0u; v < dm->n_variants; ++v) {
            bad |= fdi_window_bad(ds->head[v], ds->count[v], dm->window[v]);
        }
    }
    return bad == 0u;
}

const fdi_detection_ops fdi_egt_models_ops = {
    .decide = fdi_egt_models_decide,
    .commit = fdi_egt_models_commit,
    .bounded = fdi_egt_models_bounded,
};

#endif /* FDI_USES_EGT_MODELS */
