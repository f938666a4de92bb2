/*
 * fdi_signatures.c - isolation method "signatures" (issue 16;
 * jetfdi.detector.signatures, operation for operation): steps 7 and 9 and
 * its part of step 8 (the step order: fdi_method.h), on the phase's
 * residual_vector detector, whose step 4 hands it u and the references'
 * inputs. Per snapshot of the isolation window u, in the block of its
 * regime k [1, x_n], and |u|^2 are summed; at the walk, per signature f the whitened
 * window signature g = sum_k L_k A_f m_k (m_k the block's mean), its
 * severity s = max(0, g.u / g.g) and residual r = |u - s g|^2; the first
 * signature of least r is the fault, unless an alternative (a sensor or
 * input bias, two faults) fits better or the window shows no fault beyond
 * the noise ("unknown", fdi_unknown). On a tracked phase (issue 29,
 * FDI_USES_TRACKER) the window also sums |u|^2, and a sensor or input bias
 * that fits better and persists over the window (|u_bar|^2 >=
 * FDI_SIG_PERSISTENCE x the window's mean |u|^2) is named: its field, its size.
 *
 * Cost: while collecting one sum per window sum; the walk, once, fits each
 * signature, each sensor and input bias and each pair of signatures once.
 * No libm call. Compiled empty unless the model uses the method
 * (FDI_USES_SIGNATURES, which needs FDI_USES_RESIDUAL_VECTOR). Its table,
 * state and pending: fdi_signatures.h; its operations' contracts:
 * fdi_method.h (fdi_isolation_ops).
 */
#include "fdi_method.h"

#if FDI_USES_SIGNATURES

/* 0 without its tables (which codegen always writes: its own and the phase's
 * residual_vector detector's): the phase does not isolate. */
static uint16_t fdi_signatures_window(const fdi_phase_model *pm)
{
    return ((pm->signatures != NULL) && (pm->residual_vector != NULL)) ? pm->signatures->window
                                                                       : 0u;
}

/* From the detector's step 4 (residual_vector: u and the references'
 * inputs), and on a tracked phase |u|^2 (from 0 in index order); nothing to
 * refuse (u is bounded, the inputs plausible). */
static bool fdi_signatures_residuals(const fdi_phase_model *pm, const fdi_real *f, int regime,
                                     const fdi_detection_pending *d, fdi_isolation_pending *ip)
{
    const fdi_signatures *sg = pm->signatures;
    const fdi_residual_vector *rm = pm->residual_vector;
    const uint8_t n_regimes = pm->n_regimes;
    const fdi_residual_vector_pending *rv = &d->residual_vector;
    fdi_signatures_pending *p = &ip->signatures;
    const uint32_t ns = rm->n_sensors;
    const uint32_t ni = sg->n_inputs;
    const uint32_t nb = ni + 1u;
    const uint32_t n = ns + ((uint32_t)n_regimes * nb);
    const uint32_t at = ns + ((uint32_t)regime * nb);
    uint32_t i;
    for (i = 0u; i < ns; ++i) { /* u, then the regimes' blocks 0 */
        p->r[i] = rv->u[i];
    }
    for (i = ns; i < n; ++i) {
        p->r[i] = (fdi_real)0;
    }
    p->r[at] = (fdi_real)1;
    for (i = 0u; i < ni; ++i) {
        p->r[at + 1u + i] = (rv->x[i] - sg->lo[i]) / sg->span[i];
    }
#if FDI_USES_TRACKER
    if (rm->learn != 0u) { /* a tracked phase's |u|^2, after them: the scan's S(1) */
        p->r[n] = rv->energy;
    }
#endif
    (void)f;
    return true;
}

/* The window's sums (u, the regimes' blocks; a tracked phase's |u|^2 after
 * them, FDI_USES_TRACKER). */
static uint32_t fdi_signatures_sums(const fdi_phase_model *pm)
{
    const uint32_t nb = (uint32_t)pm->signatures->n_inputs + 1u;
    uint32_t n = (uint32_t)pm->residual_vector->n_sensors + ((uint32_t)pm->n_regimes * nb);
#if FDI_USES_TRACKER
    if (pm->residual_vector->learn != 0u) {
        n += 1u; /* |u|^2 */
    }
#endif
    return n;
}

static void fdi_signatures_commit(const fdi_phase_model *pm, fdi_phase_state *ps,
                                  const fdi_isolation_pending *ip)
{
    fdi_signatures_state *ss = &ps->signatures;
    const fdi_signatures_pending *p = &ip->signatures;
    const uint32_t n = fdi_signatures_sums(pm);
    uint32_t i;
    for (i = 0u; i < n; ++i) {
        ss->sums[i] += p->r[i];
    }
}

/* The sensor declared failed on a tracked phase: 1 + its component, 0 none. */
static uint32_t fdi_signatures_out(const fdi_phase_state *ps)
{
#if FDI_USES_TRACKER
    return ps->residual_vector.tracked.out;
#else
    (void)ps;
    return 0u;
#endif
}

/* A table's whitened window signature g on the window means m (u first):
 * g = sum over the regimes seen (count not 0) of L_k (A m_k), A the table
 * (sensors x (1 + inputs)), every sum from 0 in index order; with a sensor
 * declared failed (out: 1 + its component) each regime's L_k (A m_k) off
 * its whitening column before it is added. */
static void fdi_signatures_whitened(const fdi_real *a, const fdi_residual_vector *rm,
                                    uint8_t n_regimes, uint32_t nb, const fdi_real *m,
                                    fdi_real *g, uint32_t out)
{
    const uint32_t ns = rm->n_sensors;
    fdi_real t[FDI_MAX_SENSORS];
#if FDI_USES_TRACKER
    fdi_real v[FDI_MAX_SENSORS]; /* a regime's part, before it is added */
#endif
    uint32_t i;
    uint32_t j;
    uint32_t k;
    for (i = 0u; i < ns; ++i) {
        g[i] = (fdi_real)0;
    }
    for (k = 0u; k < (uint32_t)n_regimes; ++k) {
        const fdi_real *blk = &m[ns + (k * nb)];
        if (blk[0] != (fdi_real)0) {
            const fdi_real *l = rm->regimes[k].whitening;
            for (i = 0u; i < ns; ++i) {
                fdi_real acc = (fdi_real)0;
                for (j = 0u; j < nb; ++j) {
                    acc += a[(i * nb) + j] * blk[j];
                }
                t[i] = acc;
            }
            for (i = 0u; i < ns; ++i) {
                fdi_real acc = (fdi_real)0;
                for (j = 0u; j <= i; ++j) {
                    acc += l[j] * t[j];
                }
                l = &l[i + 1u];
#if FDI_USES_TRACKER
                v[i] = acc;
#else
                g[i] = g[i] + acc;
#endif
            }
#if FDI_USES_TRACKER
            if (out != 0u) { /* off the failed sensor's column, then added */
                fdi_off_column(rm->regimes[k].whitening, ns, out - 1u, v);
            }
            for (i = 0u; i < ns; ++i) {
                g[i] = g[i] + v[i];
            }
#endif
        }
    }
#if !FDI_USES_TRACKER
    (void)out;
#endif
}

/* |u - s b|^2 at s = b.u / b.b (0 when b.b is 0); s >= 0 when losses_only
 * (a fault), either sign otherwise (a bias). gg and gu are given back. */
static fdi_real fdi_signatures_fit(const fdi_real *b, const fdi_real *u, uint32_t ns,
                                   bool losses_only, fdi_real *severity, fdi_real *gg,
                                   fdi_real *gu)
{
    fdi_real bb = (fdi_real)0;
    fdi_real bu = (fdi_real)0;
    fdi_real sf = (fdi_real)0;
    fdi_real r = (fdi_real)0;
    uint32_t i;
    for (i = 0u; i < ns; ++i) {
        bb += b[i] * b[i];
        bu += b[i] * u[i];
    }
    if (bb > (fdi_real)0) {
        sf = bu / bb;
    }
    if (losses_only && !(sf > (fdi_real)0)) {
        sf = (fdi_real)0;
    }
    for (i = 0u; i < ns; ++i) {
        const fdi_real d = u[i] - (sf * b[i]);
        r += d * d;
    }
    *severity = sf;
    *gg = bb;
    *gu = bu;
    return r;
}

/* The least residual of the alternatives and its kind (FDI_SENSOR_BIAS,
 * FDI_TWO_FAULTS; the first of equals): each watched sensor's bias (column
 * j of L_k, weighted by the regime's count), each input bias, each pair a < c
 * of signatures not in one ambiguity group whose 2 x 2 least squares gives
 * both severities > 0. g, gg, gu: the signatures' fits. The best bias: its
 * index (the sensors, then the input biases) into at, its size into size. */
static fdi_real fdi_signatures_alternative(const fdi_signatures *sg,
                                           const fdi_residual_vector *rm, uint8_t n_regimes,
                                           const fdi_real *m,
                                           fdi_real g[FDI_N_FAULTS][FDI_MAX_SENSORS],
                                           const fdi_real *gg, const fdi_real *gu,
                                           uint8_t *kind, uint32_t *at, fdi_real *size,
                                           uint32_t out)
{
    bool any = false; /* a bias fitted yet (a failed sensor's is none) */
    const uint32_t ns = rm->n_sensors;
    const uint32_t nb = (uint32_t)sg->n_inputs + 1u;
    const uint32_t nf = sg->n_signatures;
    fdi_real b[FDI_MAX_SENSORS];
    fdi_real best = (fdi_real)0;
    fdi_real s;
    fdi_real bb;
    fdi_real bu;
    uint32_t i;
    uint32_t j;
    uint32_t k;
    uint32_t c;
    *kind = (uint8_t)FDI_SENSOR_BIAS;
    for (j = 0u; j < (ns + (uint32_t)sg->n_input_biases); ++j) { /* the sensors, then the inputs */
        fdi_real r;
        if ((j + 1u) == out) {
            continue; /* its reading is not read: no alternative */
        }
        if (j < ns) { /* sum over the regimes seen of count_k x column j of L_k */
            for (i = 0u; i < ns; ++i) {
                b[i] = (fdi_real)0;
            }
            for (k = 0u; k < (uint32_t)n_regimes; ++k) {
                const fdi_real cnt = m[ns + (k * nb)];
                if (cnt != (fdi_real)0) {
                    const fdi_real *l = rm->regimes[k].whitening;
#if FDI_USES_TRACKER
                    fdi_real v[FDI_MAX_SENSORS]; /* count_k x column j, 0 above row j */
                    for (i = 0u; i < ns; ++i) {
                        v[i] = (i >= j) ? (cnt * l[((i * (i + 1u)) / 2u) + j]) : (fdi_real)0;
                    }
                    if (out != 0u) { /* off the failed sensor's column */
                        fdi_off_column(l, ns, out - 1u, v);
                    }
                    for (i = 0u; i < ns; ++i) { /* (the zeros added change nothing) */
                        b[i] = b[i] + v[i];
                    }
#else
                    for (i = j; i < ns; ++i) {
                        b[i] = b[i] + (cnt * l[((i * (i + 1u)) / 2u) + j]);
                    }
#endif
                }
            }
        } else { /* an input bias's signature */
            fdi_signatures_whitened(&sg->bias_coef[(j - ns) * ns * nb], rm, n_regimes, nb, m, b,
                                    out);
        }
        r = fdi_signatures_fit(b, m, ns, false, &s, &bb, &bu);
        if (!any || (r < best)) {
            best = r;
            *at = j;
            *size = s;
            any = true;
        }
    }
    for (j = 0u; j < nf; ++j) {
        for (c = j + 1u; c < nf; ++c) {
            fdi_real ac = (fdi_real)0;
            fdi_real det;
            for (i = 0u; i < ns; ++i) {
                ac += g[j][i] * g[c][i];
            }
            det = (gg[j] * gg[c]) - (ac * ac);
#if FDI_USES_SIG_GROUPS
            if ((sg->group != NULL) && (sg->group[j] != 0u) && (sg->group[j] == sg->group[c])) {
                det = (fdi_real)0; /* one ambiguity group: not an alternative */
            }
#endif
            if (det > (fdi_real)0) {
                const fdi_real sa = ((gg[c] * gu[j]) - (ac * gu[c])) / det;
                const fdi_real sc = ((gg[j] * gu[c]) - (ac * gu[j])) / det;
                if ((sa > (fdi_real)0) && (sc > (fdi_real)0)) {
                    fdi_real r = (fdi_real)0;
                    for (i = 0u; i < ns; ++i) {
                        const fdi_real d = (m[i] - (sa * g[j][i])) - (sc * g[c][i]);
                        r += d * d;
                    }
                    if (r < best) {
                        best = r;
                        *kind = (uint8_t)FDI_TWO_FAULTS;
                    }
                }
            }
        }
    }
    return best;
}

/* Every signature's fit to the window means, the first of least residual,
 * its severity, the margin, the best alternative (a sensor or input bias, two
 * faults) and "unknown" (ss->unknown, fdi_unknown); on a tracked phase a bias
 * that persists named instead (ss->sensor; best n_signatures + its index,
 * severity its size in %); the fault, FDI_FAULT_NONE when unknown or a sensor
 * is named.
 * An unknown result also clears the window's sums: re-armed, a new window
 * opens at the next alarm (fdi_signatures_settled). */
static uint8_t fdi_signatures_walk(const fdi_phase_model *pm, fdi_phase_state *ps)
{
    const fdi_signatures *sg = pm->signatures;
    const fdi_residual_vector *rm = pm->residual_vector;
    const uint8_t n_regimes = pm->n_regimes;
    fdi_signatures_state *ss = &ps->signatures;
    const uint32_t ns = rm->n_sensors;
    const uint32_t nb = (uint32_t)sg->n_inputs + 1u;
    const uint32_t sums = fdi_signatures_sums(pm);
    const uint32_t out = fdi_signatures_out(ps);
    const fdi_real w = (fdi_real)sg->window;
    fdi_real m[FDI_MAX_SIG_SUMS];
    fdi_real g[FDI_N_FAULTS][FDI_MAX_SENSORS];
    fdi_real gg[FDI_N_FAULTS];
    fdi_real gu[FDI_N_FAULTS];
    fdi_real energy = (fdi_real)0;
    fdi_real best_r = (fdi_real)0;
    fdi_real second_r = (fdi_real)0;
    fdi_real best_s = (fdi_real)0;
    fdi_real alt_r;
    fdi_real alt_s = (fdi_real)0;
    uint32_t alt_at = 0u;
    uint8_t alt_kind;
    bool second = false;
    uint32_t best = 0u;
    uint32_t i;
    uint32_t f;
    uint8_t fault;
    for (i = 0u; i < sums; ++i) { /* the window means (a tracked phase's last: |u|^2's) */
        m[i] = ss->sums[i] / w;
        if (i < ns) { /* |u_bar|^2, from 0 in index order */
            energy += m[i] * m[i];
        }
    }
    for (f = 0u; f < (uint32_t)sg->n_signatures; ++f) {
        fdi_real s;
        fdi_real r;
        fdi_signatures_whitened(&sg->coef[f * ns * nb], rm, n_regimes, nb, m, g[f], out);
        r = fdi_signatures_fit(g[f], m, ns, true, &s, &gg[f], &gu[f]);
        if ((f == 0u) || (r < best_r)) {
            if (f != 0u) {
                second_r = best_r;
                second = true;
            }
            best = f;
            best_r = r;
            best_s = s;
        } else if (!second || (r < second_r)) {
            second_r = r;
            second = true;
        } else {
            /* neither the best nor the runner-up */
        }
    }
    alt_r = fdi_signatures_alternative(sg, rm, n_regimes, m, g, gg, gu, &alt_kind, &alt_at, &alt_s,
                                       out);
    ss->best = (uint8_t)best;
    ss->severity = best_s;
    ss->margin = (fdi_real)0;
    ss->share = (fdi_real)1;
    if (energy > (fdi_real)0) {
        ss->share = best_r / energy;
        if (second) {
            ss->margin = (second_r - best_r) / energy;
        }
    }
    ss->unknown = (uint8_t)FDI_NAMED;
    if ((w * (energy - best_r)) < sg->confirm_floor) {
        ss->unknown = (uint8_t)FDI_UNCONFIRMED;
    } else if ((w * (best_r - alt_r)) >
               (sg->confirm_floor + (sg->alternative_share[best] * (w * energy)))) {
        ss->unknown = alt_kind;
    } else if ((w * best_r) > (sg->unknown_floor + (sg->unknown_share[best] * (w * energy)))) {
        ss->unknown = (uint8_t)FDI_UNEXPLAINED;
    } else {
        /* named */
    }
#if FDI_USES_SIG_GROUPS
    ss->group = ((ss->unknown != 0u) || (sg->group == NULL)) ? 0u : sg->group[best];
#endif
    fault = (ss->unknown != 0u) ? (uint8_t)FDI_FAULT_NONE : sg->fault[best];
#if FDI_USES_TRACKER
    ss->sensor = 0u;
    if ((rm->learn != 0u) && (ss->unknown == (uint8_t)FDI_SENSOR_BIAS) &&
        (energy >= (FDI_SIG_PERSISTENCE * m[sums - 1u]))) {
        /* a tracked phase's bias that persists over the window: named, with its size (%) */
        const uint8_t field = (alt_at < ns) ? rm->sensor[alt_at] : sg->bias_field[alt_at - ns];
        ss->unknown = (uint8_t)FDI_NAMED;
        ss->best = (uint8_t)(sg->n_signatures + alt_at);
        ss->severity = alt_s * (fdi_real)100;
        ss->sensor = (uint8_t)(field + 1u);
    }
#else
    (void)alt_at;
    (void)alt_s;
#endif
    if (ss->unknown != 0u) { /* re-armed: a new window at the next alarm */
        for (i = 0u; i < (uint32_t)FDI_MAX_SIG_SUMS; ++i) {
            ss->sums[i] = (fdi_real)0;
        }
    }
    return fault;
}

/* A named fault stands; "unknown" (any fdi_unknown: no fault beyond the
 * noise, as after a false alarm; a sensor or input bias, as a glitch shows;
 * two faults; unexplained) is reported and re-arms: a new window opens at the
 * next snapshot that alarms. */
static bool fdi_signatures_settled(const fdi_phase_model *pm, const fdi_phase_state *ps)
{
    (void)pm;
    return ps->signatures.unknown == 0u;
}

/* Once isolated: the signature chosen (path, one long), the share of |u|^2
 * it leaves (means), severity, margin, unknown, the ambiguity group and the
 * sensor named. */
static void fdi_signatures_report(const fdi_phase_model *pm, const fdi_phase_state *ps,
                                  fdi_result *result)
{
    const fdi_signatures_state *ss = &ps->signatures;
    (void)pm;
    if (ps->isolated != 0u) {
        result->path_len = 1u;
        result->path[0] = ss->best;
        result->means[0] = ss->share;
        result->severity = ss->severity;
        result->margin = ss->margin;
        result->unknown = ss->unknown;
        result->group = ss->group;
#if FDI_USES_TRACKER
        result->sensor = ss->sensor;
#endif
    }
}

/* The window's sums each within what a window of committed values can sum
 * to, FDI_VALUE_LIMIT x window (every committed u is bounded by it, every
 * input block by its plausible range; a tracked phase's |u|^2 by that x
 * FDI_VALUE_LIMIT x FDI_MAX_SENSORS), so the walk's products stay finite.
 * In two stages, exact together (as the scan tests its ring): the sum of
 * the squares of every sum but |u|^2 within limit^2 bounds each of them
 * (one product each; a NaN or an overflow fails it), and only when it does
 * not hold is each tested; |u|^2 on its own. Every slot, the unused ones
 * too (0 unless the state is corrupt). */
static bool fdi_signatures_finite(const fdi_phase_model *pm, const fdi_phase_state *ps)
{
    const fdi_signatures *sg = pm->signatures;
    const fdi_signatures_state *ss = &ps->signatures;
    const fdi_real limit = FDI_VALUE_LIMIT * (fdi_real)sg->window;
#if FDI_USES_TRACKER
    const fdi_real wide = limit * (FDI_VALUE_LIMIT * (fdi_real)FDI_MAX_SENSORS); /* |u|^2's */
    /* a tracked phase's |u|^2 (the last of its sums), else none (past them all) */
    const uint32_t energy = (pm->residual_vector->learn != 0u) ? (fdi_signatures_sums(pm) - 1u)
                                                               : (uint32_t)FDI_MAX_SIG_SUMS;
#else
    const uint32_t energy = (uint32_t)FDI_MAX_SIG_SUMS;
#endif
    fdi_real sq = (fdi_real)0;
    bool ok;
    uint32_t i;
    for (i = 0u; i < energy; ++i) {
        sq += ss->sums[i] * ss->sums[i];
    }
    for (i = energy + 1u; i < (uint32_t)FDI_MAX_SIG_SUMS; ++i) {
        sq += ss->sums[i] * ss->sums[i];
    }
    ok = sq < (limit * limit); /* strict: a sum just beyond limit may square to limit^2 */
    if (!ok) { /* the second stage: each sum but |u|^2 on its own */
        uint32_t bad = 0u; /* OR-ed, not branched */
        for (i = 0u; i < (uint32_t)FDI_MAX_SIG_SUMS; ++i) {
            bad |= fdi_flag((i != energy) && !fdi_bounded(ss->sums[i], limit));
        }
        ok = bad == 0u;
    }
#if FDI_USES_TRACKER
    if (energy < (uint32_t)FDI_MAX_SIG_SUMS) {
        ok = ok && fdi_bounded(ss->sums[energy], wide);
    }
#endif
    return ok;
}

/* The signature chosen (a tracked phase: or the sensor named past them) and
 * its codes within bounds and consistent with the latches and each other,
 * its reported values finite; without its tables (which codegen always
 * writes) nothing to check. */
static bool fdi_signatures_bounded(const fdi_phase_model *pm, const fdi_phase_state *ps)
{
    const fdi_signatures *sg = pm->signatures;
    const fdi_signatures_state *ss = &ps->signatures;
    uint32_t bad = 0u; /* each term 1 when out of bounds; OR-ed, not branched */
#if FDI_USES_TRACKER
    const fdi_residual_vector *rm = pm->residual_vector;
    if ((sg != NULL) && (rm != NULL)) {
        const bool named = ss->sensor != 0u; /* a persistent bias named: no reason */
        const bool none = named || (ss->unknown != 0u); /* no fault reported */
        const uint8_t reasons = named ? (uint8_t)FDI_NAMED : (uint8_t)FDI_TWO_FAULTS;
        const uint32_t names = (rm->learn != 0u) ? (rm->n_sensors + sg->n_input_biases) : 0u;
        bad = fdi_flag(ss->best >= (sg->n_signatures + names)) |
              (fdi_flag(named) ^ fdi_flag(ss->best >= sg->n_signatures)) |
              fdi_flag(ss->sensor > (uint8_t)FDI_N_FIELDS) | fdi_flag(ss->unknown > reasons) |
              fdi_flag(ss->group > sg->n_signatures) |
              /* isolated (the fault latch: fdi.c) with no fault exactly when none */
              fdi_flag(none != ((ps->isolated != 0u) && (ps->fault == (uint8_t)FDI_FAULT_NONE))) |
              fdi_flag(!fdi_finite(ss->severity)) | fdi_flag(!fdi_finite(ss->margin)) |
              fdi_flag(!fdi_finite(ss->share));
    }
#else
    if (sg != NULL) {
        bad = fdi_flag(ss->best >= sg->n_signatures) |
              fdi_flag(ss->unknown > (uint8_t)FDI_TWO_FAULTS) |
              fdi_flag(ss->group > sg->n_signatures) |
              fdi_flag((ps->isolated == 0u) && (ss->unknown != 0u)) |
              fdi_flag((ps->isolated != 0u) &&
                       ((ps->fault == (uint8_t)FDI_FAULT_NONE) != (ss->unknown != 0u))) |
              fdi_flag(!fdi_finite(ss->severity)) | fdi_flag(!fdi_finite(ss->margin)) |
              fdi_flag(!fdi_finite(ss->share));
    }
#endif
    return bad == 0u;
}

const fdi_isolation_ops fdi_signatures_ops = {
    .window = fdi_signatures_window,
    .bounded = fdi_signatures_bounded,
    .settled = fdi_signatures_settled,
    .residuals = fdi_signatures_residuals,
    .finite = fdi_signatures_finite,
    .commit = fdi_signatures_commit,
    .walk = fdi_signatures_walk,
    .report = fdi_signatures_report,
};

#endif /* FDI_USES_SIGNATURES */
