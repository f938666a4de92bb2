/*
 * fdi_residual_vector.c - detection method "residual_vector" (issue 15;
 * jetfdi.detector.residual_vector, operation for operation in its order):
 * steps 4-6 and its part of step 8 (the step order: fdi_method.h). Per
 * regime every watched sensor's healthy reference from the operating-point
 * inputs, the relative residuals e, whitened u = L e; the statistic is the
 * sum over components of (window sum of u_i)^2 / window, each component's
 * share its contribution, and the phase alarms above the threshold.
 *
 * Cost per step: the inputs' normalisation (standard-day corrected: one
 * fdi_standard_day), per term FDI_RV_DEGREE - 1 products, per sensor one
 * weighted sum over the terms, the triangular whitening (n(n+1)/2
 * products), per component one window sum (fdi_window.h). No libm call but
 * the standard day's square roots. Compiled empty unless the model uses the
 * method (FDI_USES_RESIDUAL_VECTOR). Its table, state and pending:
 * fdi_residual_vector.h; its operations' contracts: fdi_method.h
 * (fdi_detection_ops).
 */
#include "fdi_method.h"
#include "fdi_window.h"

#if FDI_USES_RESIDUAL_VECTOR

/* Step 4 in regime table rg: normalise the inputs, the terms, each sensor's
 * reference and relative residual e, then u = L e. Each sum starts from 0 and
 * adds in index order, as jetfdi.detector.residual_vector does. A term is its
 * factors multiplied in order; the specification starts from 1 (1 * z is z,
 * exactly) and a lower degree's missing factors are 1 here (x * 1 is x,
 * exactly). False: a component of u beyond FDI_VALUE_LIMIT (or NaN). */
static bool fdi_residual_vector_whiten(const fdi_residual_vector *rm,
                                       const fdi_residual_vector_regime *rg, const fdi_real *f,
                                       fdi_real *u, fdi_real *x)
{
    fdi_real z[FDI_MAX_RV_INPUTS + 1];
    fdi_real term[FDI_MAX_RV_TERMS];
    fdi_real e[FDI_MAX_SENSORS];
    /* The counts in locals (stores through u would reload them) and the
     * indices 32-bit (no narrowing in the loops: they run 400 times a step). */
    const uint32_t ni = rm->n_inputs;
    const uint32_t ns = rm->n_sensors;
    const uint32_t nt = rg->n_terms;
    const fdi_real *w = rg->weight;
    const fdi_real *l = rg->whitening;
    uint32_t i;
    uint32_t j;
    uint32_t k;
    bool ok = true;
    fdi_real div[4] = {(fdi_real)1, (fdi_real)1, (fdi_real)1, (fdi_real)1};
    if (rm->input != NULL) {
        for (i = 0u; i < ni; ++i) {
            z[i] = f[rm->input[i]];
        }
    } else {
#if FDI_USES_STANDARD_DAY
        fdi_real theta;
        fdi_real delta;
        fdi_standard_day(f, &theta, &delta, &z[1]);
        z[0] = f[FDI_MACH];
        z[2] = theta;
        div[1] = fdi_sqrt(theta);
        div[2] = theta;
        div[3] = delta;
#endif
    }
    for (i = 0u; i < ni; ++i) {
        x[i] = z[i];
        z[i] = (z[i] - rg->lo[i]) / rg->span[i];
    }
    z[ni] = (fdi_real)1;
    for (k = 0u; k < nt; ++k) {
        const uint8_t *fa = &rg->factor[k * (uint32_t)FDI_RV_DEGREE];
        fdi_real v = z[fa[0]];
        for (j = 1u; j < (uint32_t)FDI_RV_DEGREE; ++j) {
            v *= z[fa[j]];
        }
        term[k] = v;
    }
    for (i = 0u; i < ns; ++i) {
        fdi_real y_hat = (fdi_real)0;
        for (k = 0u; k < nt; ++k) {
            y_hat += w[k] * term[k];
        }
        w = &w[nt];
        if (rm->divisor != NULL) {
            e[i] = ((f[rm->sensor[i]] / div[rm->divisor[i]]) - y_hat) / rg->level[i];
        } else {
            e[i] = (f[rm->sensor[i]] - y_hat) / rg->level[i];
        }
    }
    for (i = 0u; ok && (i < ns); ++i) {
        fdi_real acc = (fdi_real)0;
        for (j = 0u; j <= i; ++j) {
            acc += l[j] * e[j];
        }
        l = &l[i + 1u];
        u[i] = acc;
        ok = fdi_bounded(acc, FDI_VALUE_LIMIT);
    }
    return ok;
}

/* Steps 5-6 of the scan (rm->scan): S(k) = the new u plus the ring's k - 1
 * newest values, newest first, for k = 1 .. min(count + 1, window); the
 * statistic is the largest |S(k)|^2 / k (the first of equal ones), each
 * component's share S_i(k)^2 / k. A held value that is not finite (a corrupt
 * ring: no commit writes one) makes the statistic NaN, as the window's sum
 * does, and fdi_step refuses the state. At most window x n_sensors additions. */
static fdi_real fdi_residual_vector_scan(const fdi_residual_vector *rm,
                                         const fdi_residual_vector_state *rs, const fdi_real *u,
                                         fdi_real *contributions)
{
    fdi_real s[FDI_MAX_SENSORS];
    fdi_real best_s[FDI_MAX_SENSORS];
    const uint32_t ns = rm->n_sensors;
    const uint32_t w = rm->window;
    const uint32_t n = (((uint32_t)rs->count + 1u) < w) ? ((uint32_t)rs->count + 1u) : w;
    fdi_real best = (fdi_real)0;
    uint32_t best_k = 1u;
    uint32_t slot = rs->head; /* the newest held value is one slot before it */
    uint32_t c;
    uint32_t k;
    for (c = 0u; c < ns; ++c) {
        s[c] = u[c];
        best_s[c] = u[c];
    }
    for (k = 1u; k <= n; ++k) {
        fdi_real total = (fdi_real)0;
        fdi_real stat;
        if (k > 1u) { /* the (k - 1)-th newest held value joins the sum */
            if (slot == 0u) {
                slot = w;
            }
            slot = slot - 1u;
            for (c = 0u; c < ns; ++c) {
                s[c] = s[c] + rs->ring[c][slot];
                total += s[c] * s[c];
            }
        } else {
            for (c = 0u; c < ns; ++c) {
                total += s[c] * s[c];
            }
        }
        stat = total / (fdi_real)k;
        if ((k == 1u) || (stat > best)) {
            best = stat;
            best_k = k;
            for (c = 0u; c < ns; ++c) {
                best_s[c] = s[c];
            }
        }
    }
    for (c = 0u; c < ns; ++c) {
        contributions[c] = (best_s[c] * best_s[c]) / (fdi_real)best_k;
        best = best + (s[c] - s[c]); /* + 0, or NaN when a held value is not finite */
    }
    return best;
}

static bool fdi_residual_vector_decide(const fdi_phase_model *pm, const fdi_phase_state *ps,
                                       const fdi_real *f, int regime, fdi_detection_pending *d,
                                       fdi_result *result)
{
    const fdi_residual_vector *rm = pm->residual_vector;
    const fdi_residual_vector_state *rs = &ps->residual_vector;
    fdi_residual_vector_pending *p = &d->residual_vector;
    const bool ok = fdi_residual_vector_whiten(rm, &rm->regimes[regime], f, p->u, p->x);
    const uint16_t w = rm->window;
    if (ok && (rm->scan != 0u)) {
        const fdi_real total = fdi_residual_vector_scan(rm, rs, p->u, result->contributions);
        result->statistic[0] = total;
        result->ready[0] = 1u;
        if (total > rm->threshold) {
            result->variant_alarm[0] = 1u;
            result->alarm = 1u;
        }
    } else if (ok && fdi_window_ready(rs->count, w)) {
        const uint32_t head = rs->head;
        const uint32_t ns = rm->n_sensors;
        const fdi_real wr = (fdi_real)w;
        fdi_real total = (fdi_real)0;
        uint32_t c;
        for (c = 0u; c < ns; ++c) {
            /* the ring's w - 1 newest values, oldest first, then the new u_i */
            const fdi_real acc = fdi_window_sum(rs->ring[c], head, w, p->u[c]);
            const fdi_real share = (acc * acc) / wr;
            result->contributions[c] = share;
            total += share;
        }
        result->statistic[0] = total;
        result->ready[0] = 1u;
        if (total > rm->threshold) {
            result->variant_alarm[0] = 1u;
            result->alarm = 1u;
        }
    } else {
        /* refused (not ok), or the window not yet full: no statistic */
    }
    return ok;
}

static void fdi_residual_vector_commit(const fdi_phase_model *pm, fdi_phase_state *ps,
                                       const fdi_detection_pending *d)
{
    const fdi_residual_vector *rm = pm->residual_vector;
    fdi_residual_vector_state *rs = &ps->residual_vector;
    const fdi_residual_vector_pending *p = &d->residual_vector;
    const uint32_t ns = rm->n_sensors;
    const uint16_t head = rs->head;
    uint32_t c;
    for (c = 0u; c < ns; ++c) {
        rs->ring[c][head] = p->u[c];
    }
    fdi_window_advance(&rs->head, &rs->count, rm->window);
}

/* Without its table (which codegen always writes) there is nothing to check. */
static bool fdi_residual_vector_bounded(const fdi_phase_model *pm, const fdi_phase_state *ps)
{
    const fdi_residual_vector *rm = pm->residual_vector;
    const fdi_residual_vector_state *rs = &ps->residual_vector;
    return (rm == NULL) || (fdi_window_bad(rs->head, rs->count, rm->window) == 0u);
}

const fdi_detection_ops fdi_residual_vector_ops = {
    .decide = fdi_residual_vector_decide,
    .commit = fdi_residual_vector_commit,
    .bounded = fdi_residual_vector_bounded,
};

#endif /* FDI_USES_RESIDUAL_VECTOR */
