/*
 * fdi_residual_vector.c - detection method "residual_vector" (issue 15;
 * jetfdi.detector.residual_vector, operation for operation in its order):
 * steps 4-6 and its part of step 8 (the step order: fdi_method.h). Per
 * regime every watched sensor's healthy reference from the operating-point
 * inputs, the relative residuals e, whitened u = L e; the statistic is the
 * sum over components of (window sum of u_i)^2 / window, each component's
 * share its contribution, or (the scan) the largest |S(k)|^2 / k over the
 * sums of the last k = 1 .. window; the phase alarms above the threshold.
 * A tracked phase (issue 29) judges u = L (e - b), b its baseline: learnt
 * as the running mean of its first snapshots (no statistic, no alarm), then
 * moved by every snapshot that does not alarm (fdi_residual_vector.h).
 *
 * Cost per step: the inputs' normalisation (standard-day corrected: one
 * fdi_standard_day), per term FDI_RV_DEGREE - 1 products, per sensor one
 * weighted sum over the terms, the triangular whitening (n(n+1)/2
 * products), per component one window sum, or the scan's window x
 * n_sensors additions and products. No libm call but the standard day's
 * square roots; the hot loops are bottom-tested (do-while: 5 to 7
 * instructions an operation at -Os on the M4). Compiled empty unless the
 * model uses the method (FDI_USES_RESIDUAL_VECTOR), and only the statistics
 * and inputs the model uses (FDI_USES_RV_SCAN, _RV_WINDOW_SUM,
 * _RV_MEASURED, _RV_CORRECTED; the tracker: FDI_USES_TRACKER, a baseline
 * subtraction per sensor, and per committed snapshot a move of the
 * baseline and the inputs' mean). Its table, state and pending:
 * fdi_residual_vector.h; its operations' contracts: fdi_method.h
 * (fdi_detection_ops).
 */
#include "fdi_method.h"
#include "fdi_window.h"

#include <string.h>

#if FDI_USES_RESIDUAL_VECTOR

/* Step 4 in regime table rg: normalise the inputs, the terms, each sensor's
 * reference and relative residual e, then u = L e (into p, with the inputs
 * before their normalisation). Each sum starts from 0 and adds in index
 * order, as jetfdi.detector.residual_vector does. A term is its factors
 * multiplied in order; the specification starts from 1 (1 * z is z,
 * exactly) and a lower degree's missing factors are 1 here (x * 1 is x,
 * exactly). A tracked phase (base not NULL, FDI_USES_TRACKER) keeps e and
 * whitens e - base; its sensor declared failed (out: 1 + its component, 0
 * none) is not read, its e is its baseline, and u is taken off its whitening
 * column (fdi_off_column). False: a component of u beyond FDI_VALUE_LIMIT
 * (or NaN), before or after. */
static bool fdi_residual_vector_whiten(const fdi_residual_vector *rm,
                                       const fdi_residual_vector_regime *rg, const fdi_real *f,
                                       fdi_residual_vector_pending *p, const fdi_real *base,
                                       uint32_t out)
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
    fdi_real *u = p->u;
    fdi_real *x = p->x;
    uint32_t i;
    uint32_t j;
    uint32_t k;
    bool ok = true;
#if FDI_USES_RV_CORRECTED
    fdi_real div[4]; /* per divisor code (fdi_residual_vector.divisor) the sensor's divisor */
#endif
#if FDI_USES_RV_MEASURED
    if (rm->input != NULL) {
        for (i = 0u; i < ni; ++i) {
            z[i] = f[rm->input[i]];
        }
    }
#endif
#if FDI_USES_RV_CORRECTED
    if (rm->input == NULL) {
        fdi_real theta;
        fdi_real delta;
        fdi_standard_day(f, &theta, &delta, &z[1]);
        z[0] = f[FDI_MACH];
        z[2] = theta;
        div[0] = (fdi_real)1;
        div[1] = fdi_sqrt(theta);
        div[2] = theta;
        div[3] = delta;
    }
#endif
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
        fdi_real y;
#if FDI_USES_TRACKER
        if ((i + 1u) == out) { /* failed: not read; e - b is 0, b stays */
            p->e[i] = base[i];
            e[i] = (fdi_real)0;
            w = &w[nt];
            continue;
        }
#endif
        y = f[rm->sensor[i]];
        k = 0u;
        if (nt > 0u) { /* a bottom-tested loop: 5 instructions a product on the M4 */
            do {
                y_hat += w[k] * term[k];
                ++k;
            } while (k < nt);
        }
        w = &w[nt];
#if FDI_USES_RV_CORRECTED
        if (rm->divisor != NULL) {
            y = y / div[rm->divisor[i]];
        }
#endif
        e[i] = (y - y_hat) / rg->level[i];
#if FDI_USES_TRACKER
        if (base != NULL) { /* tracked: e kept for the commit, judged from the baseline */
            p->e[i] = e[i];
            e[i] = e[i] - base[i];
        }
#endif
    }
#if !FDI_USES_TRACKER
    (void)base;
    (void)out;
#endif
    for (i = 0u; ok && (i < ns); ++i) {
        fdi_real acc = (fdi_real)0;
        j = 0u;
        do { /* j = 0 .. i */
            acc += l[j] * e[j];
            ++j;
        } while (j <= i);
        l = &l[i + 1u];
        u[i] = acc;
        ok = fdi_bounded(acc, FDI_VALUE_LIMIT);
    }
#if FDI_USES_TRACKER
    if (ok && (out != 0u)) {
        fdi_off_column(rg->whitening, ns, out - 1u, u);
        for (i = out - 1u; i < ns; ++i) {
            ok = ok && fdi_bounded(u[i], FDI_VALUE_LIMIT);
        }
    }
#endif
    return ok;
}

#if FDI_USES_RV_SCAN
/* Steps 5-6 of the scan (rm->scan): S(k) = the new u plus the ring's k - 1
 * newest values, newest first, for k = 1 .. min(count + 1, window); the
 * statistic is the largest |S(k)|^2 / k (the first of equal ones), each
 * component's share S_i(k)^2 / k. Each S(k) is S(k - 1) plus one held row,
 * kept in its own row of s (S(1) is u itself), so the best k's sums are
 * where the scan left them: no copy on a new best, the same work for every
 * sequence. A held value beyond FDI_VALUE_LIMIT or NaN (a corrupt ring: no
 * commit writes one) makes the statistic FDI_UNREACHABLE, as the window's sum
 * does, and fdi_step refuses the state. The test is in two stages, exact
 * together: the held values' sum of squares within FDI_VALUE_LIMIT^2 bounds
 * every one of them (one product each; NaN or an overflow fails it), and
 * only when it does not hold is each value tested (fdi_residual_vector_held,
 * the old test on every value: 5 of the inner loop's 12 instructions, a
 * state's rows far from the limit never need it). At most window x
 * n_sensors additions and products, and as many bound tests when the first
 * stage fails. */
/* Every held value of the ring's first w rows, whether the scan reads it
 * or not, within FDI_VALUE_LIMIT: the scan's second stage. w x n_sensors
 * bound tests. */
static bool fdi_residual_vector_held(const fdi_residual_vector_state *rs, uint32_t ns,
                                     uint32_t w)
{
    bool ok = true;
    uint32_t r;
    uint32_t c;
    for (r = 0u; r < w; ++r) {
        for (c = 0u; c < ns; ++c) {
            ok = ok && fdi_bounded(rs->ring[r][c], FDI_VALUE_LIMIT);
        }
    }
    return ok;
}

#if FDI_USES_TRACKER
/* The matched statistic of the window's sum S by directions d (n_matched
 * rows of ns): the largest projection, each from 0 in index order (from 0:
 * a negative one is none), squared. n_matched x ns products (5
 * instructions each on the M4: two post-incremented loads, the product and
 * sum, the count down that sets the flags, the branch). */
static fdi_real fdi_residual_vector_matched(const fdi_real *d, uint32_t n_matched, uint32_t ns,
                                            const fdi_real *S)
{
    const fdi_real *row = d;
    fdi_real best = (fdi_real)0;
    uint32_t f;
    for (f = 0u; f < n_matched; ++f) {
        const fdi_real *b = S;
        fdi_real acc = (fdi_real)0;
        uint32_t left = ns;
        do { /* in index order, counted down (ns >= 1: a phase watches a sensor) */
            acc += row[0] * b[0];
            row = &row[1];
            b = &b[1];
            --left;
        } while (left != 0u);
        if (acc > best) {
            best = acc;
        }
    }
    return best * best;
}
#endif

/* Also |u|^2 into *energy (S(1)'s, step 7's on a tracked phase) and, when
 * mw >= 2 and the scan reaches it, S(mw) into sm (the matched test's sum;
 * mw 0: none). Its sums in a local array (and these outputs as arguments
 * of their own, read and written outside the hot loop) keep the loop's
 * pointers in registers. */
static fdi_real fdi_residual_vector_scan(const fdi_residual_vector *rm,
                                         const fdi_residual_vector_state *rs, const fdi_real *u,
                                         fdi_real *contributions, fdi_real *energy, fdi_real *sm,
                                         uint32_t mw)
{
    fdi_real s[FDI_MAX_RV_WINDOW][FDI_MAX_SENSORS]; /* s[k - 2]: S(k), k >= 2 */
    const uint32_t ns = rm->n_sensors;
    const uint32_t w = rm->window;
    const uint32_t n = (((uint32_t)rs->count + 1u) < w) ? ((uint32_t)rs->count + 1u) : w;
    const fdi_real *prev = u; /* S(k - 1) */
    const fdi_real *best_s = u;
    fdi_real best = (fdi_real)0;
    uint32_t best_k = 1u;
    uint32_t slot = rs->head;     /* the newest held value is one slot before it */
    fdi_real held_sq = (fdi_real)0; /* the held values' sum of squares */
    uint32_t c;
    uint32_t k;
    if (n > 0u) { /* k = 1: S(1) = u */
        fdi_real total = (fdi_real)0;
        for (c = 0u; c < ns; ++c) {
            total += u[c] * u[c];
        }
        best = total; /* |S(1)|^2 / 1, exactly */
        *energy = total;
    }
    for (k = 2u; (k <= n) && (ns > 0u); ++k) { /* the (k - 1)-th newest held value joins */
        fdi_real *cur = s[k - 2u];
        const fdi_real *held;
        fdi_real total = (fdi_real)0;
        fdi_real stat;
        slot = ((slot == 0u) ? w : slot) - 1u;
        held = rs->ring[slot];
        c = 0u;
        do { /* c = 0 .. ns - 1, bottom-tested */
            const fdi_real h = held[c];
            cur[c] = prev[c] + h;
            total += cur[c] * cur[c];
            held_sq += h * h;
            ++c;
        } while (c < ns);
        stat = total / (fdi_real)k;
        if (stat > best) {
            best = stat;
            best_k = k;
            best_s = cur;
        }
        prev = cur;
    }
    {
        const fdi_real kr = (fdi_real)best_k;
        for (c = 0u; c < ns; ++c) {
            contributions[c] = (best_s[c] * best_s[c]) / kr;
        }
    }
    if ((mw >= 2u) && (n >= mw)) {
        for (c = 0u; c < ns; ++c) {
            sm[c] = s[mw - 2u][c];
        }
    }
    /* all within the limit when their squares' sum is (else each is tested) */
    if (!(held_sq <= (FDI_VALUE_LIMIT * FDI_VALUE_LIMIT)) &&
        !fdi_residual_vector_held(rs, ns, w)) {
        best = FDI_UNREACHABLE;
    }
    return best;
}
#endif /* FDI_USES_RV_SCAN */

#if FDI_USES_RV_WINDOW_SUM
/* Steps 5-6 of the window's sum: per component the ring's w - 1 newest
 * values, oldest first (in two runs: no index wraps), then the new u_i, as
 * fdi_window_sum adds them (the ring holds a component every
 * FDI_MAX_SENSORS values); the statistic is the sum of the shares
 * acc_i^2 / w, each a contribution. */
static fdi_real fdi_residual_vector_window(const fdi_residual_vector *rm,
                                           const fdi_residual_vector_state *rs,
                                           const fdi_real *u, fdi_real *contributions)
{
    const uint32_t head = rs->head;
    const uint32_t ns = rm->n_sensors;
    const uint32_t w = rm->window;
    const fdi_real wr = (fdi_real)w;
    fdi_real total = (fdi_real)0;
    uint32_t bad = 0u; /* 1: a held value no commit writes */
    uint32_t c;
    uint32_t i;
    for (c = 0u; c < ns; ++c) {
        fdi_real acc = (fdi_real)0;
        fdi_real share;
        for (i = head + 1u; i < w; ++i) {
            acc += rs->ring[i][c];
            bad |= fdi_flag(!fdi_bounded(rs->ring[i][c], FDI_VALUE_LIMIT));
        }
        for (i = 0u; i < head; ++i) {
            acc += rs->ring[i][c];
            bad |= fdi_flag(!fdi_bounded(rs->ring[i][c], FDI_VALUE_LIMIT));
        }
        acc = acc + u[c];
        share = (acc * acc) / wr;
        contributions[c] = share;
        total += share;
    }
    if (bad != 0u) { /* a corrupt ring: refused */
        total = FDI_UNREACHABLE;
    }
    return total;
}
#endif /* FDI_USES_RV_WINDOW_SUM */

static bool fdi_residual_vector_decide(const fdi_phase_model *pm, const fdi_phase_state *ps,
                                       const fdi_real *f, int regime, fdi_detection_pending *d,
                                       fdi_result *result)
{
    const fdi_residual_vector *rm = pm->residual_vector;
    const fdi_residual_vector_state *rs = &ps->residual_vector;
    fdi_residual_vector_pending *p = &d->residual_vector;
#if FDI_USES_TRACKER
    const bool tracked = rm->learn != 0u;
    const bool learning = tracked && (rs->tracked.learnt < rm->learn); /* no statistic */
    const uint32_t out = tracked ? rs->tracked.out : 0u;
    const bool ok = fdi_residual_vector_whiten(rm, &rm->regimes[regime], f, p,
                                               tracked ? rs->tracked.base : NULL, out);
    const bool judged = ok && !learning;
    /* a sensor declared failed: its own threshold (fdi_residual_vector_bounded: then set) */
    const fdi_real threshold = (out != 0u) ? rm->out_threshold[out - 1u] : rm->threshold;
#else
    const bool ok = fdi_residual_vector_whiten(rm, &rm->regimes[regime], f, p, NULL, 0u);
    const bool judged = ok;
    const fdi_real threshold = rm->threshold;
#endif
    bool ready = false;
    fdi_real total = (fdi_real)0;
    fdi_real matched = (fdi_real)0;
    bool judged_matched = false;
#if FDI_USES_TRACKER
    /* the matched test: tracked, with directions, no sensor declared failed,
     * the phase not busy (collecting whatever it decides) */
    const fdi_real *directions =
        (tracked && (out == 0u) && (rm->n_matched != 0u) && (d->busy == 0u))
            ? rm->regimes[regime].matched
            : NULL;
#else
    const fdi_real *directions = NULL;
#endif
#if FDI_USES_RV_SCAN
    if (judged && (rm->scan != 0u)) {
#if FDI_USES_TRACKER
        const uint32_t mw = (directions != NULL) ? rm->matched_window : 0u;
        fdi_real *energy = &p->energy;
#else
        const uint32_t mw = 0u;
        fdi_real energy[1];
#endif
        fdi_real sm[FDI_MAX_SENSORS]; /* S(mw), from the scan */
        total = fdi_residual_vector_scan(rm, rs, p->u, result->contributions, energy, sm, mw);
        ready = true;
#if FDI_USES_TRACKER
        /* the matched test, once the ring holds its window less one and
         * unless the scan alarms (an alarm needs no second test): S(mw), u
         * itself or the scan's, on the regime's directions */
        if ((mw != 0u) && (((uint32_t)rs->count + 1u) >= mw) && !(total > threshold)) {
            matched = fdi_residual_vector_matched(directions, rm->n_matched, rm->n_sensors,
                                                  (mw > 1u) ? sm : p->u);
            judged_matched = true;
        }
#endif
    }
#endif
#if !FDI_USES_RV_SCAN || !FDI_USES_TRACKER
    (void)directions;
#endif
#if FDI_USES_RV_WINDOW_SUM
    if (judged && (rm->scan == 0u) && fdi_window_ready(rs->count, rm->window)) {
        total = fdi_residual_vector_window(rm, rs, p->u, result->contributions);
        ready = true;
    }
#endif
    if (ready) { /* else refused (not ok), or the window not yet full: no statistic */
        result->statistic[0] = total;
        result->ready[0] = 1u;
        if (total > threshold) {
            result->variant_alarm[0] = 1u;
            result->alarm = 1u;
        }
    }
#if FDI_USES_TRACKER
    if (judged_matched) {
        result->matched = matched;
        if (matched > rm->matched_threshold) {
            result->variant_alarm[0] = 1u;
            result->alarm = 1u;
        }
    }
#else
    (void)matched;
    (void)judged_matched;
#endif
#if FDI_USES_TRACKER
    p->learning = learning ? 1u : 0u;
    p->alarm = result->alarm;
    result->learning = p->learning;
#endif
    return ok;
}

/* The ring takes u at its head. */
static void fdi_residual_vector_push(const fdi_residual_vector *rm, fdi_residual_vector_state *rs,
                                     const fdi_real *u)
{
    const uint32_t ns = rm->n_sensors;
    fdi_real *slot = rs->ring[rs->head];
    uint32_t c;
    for (c = 0u; c < ns; ++c) {
        slot[c] = u[c];
    }
    fdi_window_advance(&rs->head, &rs->count, rm->window);
}

#if FDI_USES_TRACKER
/* Step 8 of a tracked phase (jetfdi.detector.residual_vector's commit, its
 * operations in its order): while learning, learnt + 1 and g = 1 / learnt
 * (the running mean); after, the ring takes u and, unless the snapshot
 * alarmed, g = gain; then b + g (e - b) per sensor and likewise the inputs'
 * mean; the first learning's end copies b into start. */
static void fdi_residual_vector_track(const fdi_residual_vector *rm, fdi_residual_vector_state *rs,
                                      const fdi_residual_vector_pending *p)
{
    fdi_residual_vector_baseline *t = &rs->tracked;
    const bool learning = p->learning != 0u;
    fdi_real g = rm->gain;
    if (learning) {
        t->learnt = (uint16_t)(t->learnt + 1u);
        g = (fdi_real)1 / (fdi_real)t->learnt;
    } else {
        fdi_residual_vector_push(rm, rs, p->u);
    }
    if (learning || (p->alarm == 0u)) { /* an alarming snapshot never moves it */
        /* the first learning's end: start takes b */
        const bool ends = learning && (t->learnt == rm->learn) && (t->started == 0u);
        uint32_t i;
        for (i = 0u; i < (uint32_t)rm->n_sensors; ++i) {
            t->base[i] = t->base[i] + (g * (p->e[i] - t->base[i]));
            if (ends) {
                t->start[i] = t->base[i];
            }
        }
        for (i = 0u; i < (uint32_t)rm->n_inputs; ++i) {
            t->inputs[i] = t->inputs[i] + (g * (p->x[i] - t->inputs[i]));
        }
        if (ends) {
            t->started = 1u;
        }
    }
}
#endif

static void fdi_residual_vector_commit(const fdi_phase_model *pm, fdi_phase_state *ps,
                                       const fdi_detection_pending *d)
{
    const fdi_residual_vector *rm = pm->residual_vector;
    fdi_residual_vector_state *rs = &ps->residual_vector;
    const fdi_residual_vector_pending *p = &d->residual_vector;
#if FDI_USES_TRACKER
    if (rm->learn != 0u) {
        fdi_residual_vector_track(rm, rs, p);
    } else {
        fdi_residual_vector_push(rm, rs, p->u);
    }
#else
    fdi_residual_vector_push(rm, rs, p->u);
#endif
}

/* Without its table (which codegen always writes) there is nothing to check.
 * A tracked phase's baseline: finite, learnt within learn and the first
 * learning's end recorded once reached (an untracked phase's all 0); its
 * cost, 2 n_sensors + n_inputs additions. */
static bool fdi_residual_vector_bounded(const fdi_phase_model *pm, const fdi_phase_state *ps)
{
    const fdi_residual_vector *rm = pm->residual_vector;
    const fdi_residual_vector_state *rs = &ps->residual_vector;
    bool ok = (rm == NULL) || (fdi_window_bad(rs->head, rs->count, rm->window) == 0u);
#if FDI_USES_TRACKER
    if (ok && (rm != NULL)) {
        const fdi_residual_vector_baseline *t = &rs->tracked;
        /* their sum: finite exactly when every value is (a NaN or an infinity
         * makes it so, and the values a tracker holds are far from overflow) */
        fdi_real sum = (fdi_real)0;
        uint32_t i;
        for (i = 0u; i < (uint32_t)rm->n_sensors; ++i) {
            sum += t->base[i] + t->start[i];
        }
        for (i = 0u; i < (uint32_t)rm->n_inputs; ++i) {
            sum += t->inputs[i];
        }
        ok = (t->learnt <= rm->learn) && (t->started <= 1u) &&
             ((t->learnt < rm->learn) || (t->started != 0u) || (rm->learn == 0u)) &&
             (t->out <= rm->n_sensors) && ((t->out == 0u) || (rm->out_threshold != NULL)) &&
             fdi_finite(sum);
    }
#endif
    return ok;
}

#if FDI_USES_TRACKER
/* fdi_relearn: the phase as fdi_init makes it but for the baseline, its
 * start and the inputs' mean, kept, learning anew; every sensor read again
 * (a failed one replaced). */
static void fdi_residual_vector_relearn(const fdi_phase_model *pm, fdi_phase_state *ps)
{
    fdi_residual_vector_baseline kept;
    (void)pm;
    kept = ps->residual_vector.tracked;
    (void)memset(ps, 0, sizeof(*ps));
    ps->residual_vector.tracked = kept;
    ps->residual_vector.tracked.learnt = 0u;
    ps->residual_vector.tracked.out = 0u;
}

static int fdi_residual_vector_can_fail(const fdi_phase_model *pm, const fdi_phase_state *ps,
                                        uint8_t field)
{
    const fdi_residual_vector *rm = pm->residual_vector;
    int at = 0;
    if (rm != NULL) {
        uint32_t i;
        for (i = 0u; i < (uint32_t)rm->n_sensors; ++i) {
            if (rm->sensor[i] == field) {
                at = (int)i + 1;
            }
        }
    }
    if ((at != 0) && ((rm->learn == 0u) || (rm->out_threshold == NULL) ||
                      ((ps->residual_vector.tracked.out != 0u) &&
                       ((int)ps->residual_vector.tracked.out != at)))) {
        at = -1; /* watched, but it cannot be declared failed (now) */
    }
    return at;
}

/* The ring emptied (its vectors held the failed sensor), the baseline kept. */
static void fdi_residual_vector_fail(const fdi_phase_model *pm, fdi_phase_state *ps,
                                     int component)
{
    (void)pm;
    ps->residual_vector.head = 0u;
    ps->residual_vector.count = 0u;
    ps->residual_vector.tracked.out = (uint8_t)component;
}

static uint8_t fdi_residual_vector_unread(const fdi_phase_model *pm, const fdi_phase_state *ps)
{
    const uint32_t out = ps->residual_vector.tracked.out;
    return ((pm->residual_vector != NULL) && (out != 0u))
               ? pm->residual_vector->sensor[out - 1u]
               : (uint8_t)FDI_N_FIELDS;
}

static bool fdi_residual_vector_baseline_of(const fdi_phase_model *pm, const fdi_phase_state *ps,
                                            fdi_real *b, fdi_real *start, fdi_real *inputs)
{
    const fdi_residual_vector *rm = pm->residual_vector;
    const fdi_residual_vector_baseline *t = &ps->residual_vector.tracked;
    const bool tracked = (rm != NULL) && (rm->learn != 0u);
    if (tracked) {
        uint32_t i;
        for (i = 0u; i < (uint32_t)rm->n_sensors; ++i) {
            if (b != NULL) {
                b[i] = t->base[i];
            }
            if (start != NULL) {
                start[i] = t->start[i];
            }
        }
        if (inputs != NULL) {
            for (i = 0u; i < (uint32_t)rm->n_inputs; ++i) {
                inputs[i] = t->inputs[i];
            }
        }
    }
    return tracked;
}
#endif

const fdi_detection_ops fdi_residual_vector_ops = {
    .decide = fdi_residual_vector_decide,
    .commit = fdi_residual_vector_commit,
    .bounded = fdi_residual_vector_bounded,
#if FDI_USES_TRACKER
    .relearn = fdi_residual_vector_relearn,
    .baseline = fdi_residual_vector_baseline_of,
    .can_fail = fdi_residual_vector_can_fail,
    .fail = fdi_residual_vector_fail,
    .unread = fdi_residual_vector_unread,
#endif
};

#endif /* FDI_USES_RESIDUAL_VECTOR */
