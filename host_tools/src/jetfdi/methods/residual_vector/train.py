"""Training detection method ``residual_vector`` (issue 15): per phase and
regime the healthy references of every sensor (``jetfdi.reference_models``),
the whitening of their residuals, and the threshold on the whitened window
statistic for the stated false-alarm budget (``jetfdi.calibration``, the
one place a threshold is made).

The phase's healthy rows, envelope and regimes are the ones every detection
trainer takes (``jetfdi.phase_rows``). The whitening comes from the
references' out-of-fold residuals (a residual of a row the weights did not
see, as a new flight's is). The threshold comes from the statistics of the
same out-of-fold residuals in row order (``--calibration data``), or from
as many healthy simulated flights as the budget needs, run through the
detector specification (``--calibration simulator``).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import calibration, corrected, reference_models, seeds
from jetfdi import regimes as regimes_mod
from jetfdi.bundle import Calibration
from jetfdi.calibration import Budget, CalibrationError, ThresholdFit
from jetfdi.detector import PhaseDetector, Status
from jetfdi.methods.residual_vector import matched
from jetfdi.methods.residual_vector.part import (
    Matched,
    RegimeReference,
    ResidualVectorDetection,
    Tracker,
)
from jetfdi.methods.residual_vector.spec import (
    ResidualVectorSpec,
    scan_best,
    unpack,
    window_statistic,
)
from jetfdi.phase_rows import FAR_SHARE, SHOWN, PhaseRows, leave_out, phase_rows, robust_z
from jetfdi.regimes import Regime
from jetfdi.snapshots import MEASURED_SENSORS, PHASES, SnapshotTable
from jetfdi.train_config import (
    MIN_ROWS,
    ConstantMove,
    RetuneConfig,
    TrainConfig,
    TrainingError,
    TrainResult,
)

Array = npt.NDArray[np.float64]

INPUTS = reference_models.INPUTS  # the operating conditions (Wf among them)
SENSORS: tuple[str, ...] = MEASURED_SENSORS  # every measured sensor: N1, N2, T and P at 4 stations
# No sensor reads better than 1e-5 of its value (0.008 K of an 800 K EGT, 1 Pa
# of 1 bar): a residual scale below it is the data being noise-free, not the
# engine being exact, and whitening by it would amplify float's rounding of
# the readings (6e-8) past the threshold onboard.
MIN_RELATIVE_SD = 1e-5


# Standard-day correction (jetfdi.corrected) takes altitude and ambient
# temperature out of the references, so one regime spans a phase: the
# default is one regime per phase, or two split on the corrected fuel flow
# (_split_search); the user's --regimes still apply.
DEFAULT_REGIMES: dict[str, str] = {"takeoff": "none", "cruise": "none"}
# The default statistic (issue 26): a scan over the last 1..SCAN_WINDOW
# snapshots. A single whitened snapshot cannot see a 1-3 % fault through the
# default sensor noise, and no one fixed window suits every fault size; the
# scan alarms on a large shift at once and lets a small persistent one
# accumulate for up to SCAN_WINDOW snapshots, the slowest detection worth
# having. Its threshold comes from SEQUENCES healthy sequences of the
# budget's length, resampled from the rows' out-of-sample whitened
# residuals (the noise the healthy rows show, and what estimating the
# whitening from them costs), or drawn from a multivariate t noise model
# fitted to them where that tail is the heavier (``_t_rows``); its rate is
# measured on as many more resampled sequences.
SCAN_WINDOW = 15
SEQUENCES = 2000
SPLIT_COLUMN = "Wf_corrected_kgps"
SPLIT_GAIN = 0.25  # a second regime doubles the tables: it must cut the error by 25 %
# Leaving the lowest corrected fuel flows unjudged (at most a tenth of the
# rows) must halve the out-of-fold error: where a nozzle unchokes the
# references bend, and a few rows there cannot show the bend (measured:
# regional engine, 100 cruise rows, the lowest tenth left out: out-of-fold
# error 3.8x smaller, healthy sequences alarming 35 % -> 4 % against an
# 8.5 % bound, 5.6 % of flights not judged).
LOW_END_GAIN = 0.5
LOW_END_SHARES = (0.03, 0.05, 0.1)


@dataclass
class References:
    """A phase's references under one correction: per regime its
    ``RegimeReference``, every row's whitened out-of-fold residual (rows x
    sensors, row order) and the out-of-fold score the choice compares
    (geometric mean over sensors of the relative RMS)."""

    correction: str
    regimes: list[RegimeReference]
    u: Array
    score: float
    oof: Array | None = None  # every row's relative out-of-fold residual (rows x sensors)
    regime: npt.NDArray[np.intp] | None = None  # every row's regime (-1: none)


def _references(pr: PhaseRows, correction: str, regimes: Sequence[Regime]) -> References:
    """Each regime's references and whitening under ``correction``."""
    cols = pr.rows.columns
    n = len(pr.rows)
    u = np.full((n, len(SENSORS)), np.nan)
    oof_all = np.full((n, len(SENSORS)), np.nan)
    regime = np.full(n, -1, dtype=np.intp)
    refs = []
    for k, reg in enumerate(regimes):
        m = reg.mask_of(cols) & (regime < 0)
        sub = pr.rows.select(m)
        X, Y = sub.matrix(INPUTS), sub.matrix(SENSORS)
        for s, c in enumerate(SENSORS):
            if float(np.ptp(Y[:, s])) == 0.0 and float(np.ptp(X[:, 0])) > 0.0:
                raise TrainingError(
                    f"{pr.phase}/{reg.name}: sensor {c} is constant on the healthy rows "
                    "(a stuck or absent sensor?): its reference cannot be fitted"
                )
        print(
            f"[residual_vector {pr.phase}/{reg.name}] {len(X)} rows, {len(SENSORS)} sensors, "
            f"correction {correction}",
            file=sys.stderr,
        )
        Z, T = corrected.basis_rows(correction, SENSORS, X, Y)
        fit = reference_models.fit(Z, T)
        try:
            white = reference_models.whitening(fit.oof, floor=MIN_RELATIVE_SD)
        except ValueError as exc:
            raise TrainingError(f"{pr.phase}/{reg.name}: whitening: {exc}") from None
        # the calibration's statistics: each row whitened as a new flight is
        u[m] = reference_models.whitened_out_of_sample(fit.oof, floor=MIN_RELATIVE_SD)
        oof_all[m] = fit.oof
        regime[m] = k
        # in sensor units: the relative residual times the reading (the
        # correction divides reading and reference alike)
        oof_abs = np.abs(fit.oof) * np.asarray(fit.level) * (Y / T)
        refs.append(
            RegimeReference(
                reg,
                fit.lo,
                fit.hi,
                fit.terms,
                tuple(tuple(map(float, w)) for w in fit.weights),
                fit.level,
                reference_models.packed(white),
                {
                    "rows": len(X),
                    "terms": len(fit.terms),
                    "ridge": fit.ridge,
                    "out_of_fold_max_abs": {
                        c: float(np.nanmax(oof_abs[:, s])) for s, c in enumerate(SENSORS)
                    },
                    "out_of_fold_rms": {
                        c: float(np.sqrt(np.nanmean(oof_abs[:, s] ** 2)))
                        for s, c in enumerate(SENSORS)
                    },
                },
            )
        )
    rms = np.sqrt(np.nanmean(oof_all**2, axis=0))
    score = float(np.exp(np.mean(np.log(np.maximum(rms, 1e-300)))))
    return References(correction, refs, u, score, oof_all, regime)


def _split_search(pr: PhaseRows, cfg: TrainConfig) -> References:
    """Standard-day references in one regime, or in two split at a decile of
    the corrected fuel flow where that lowers the out-of-fold score by
    ``SPLIT_GAIN`` (the best such decile). A corrected engine's references
    are smooth except where a nozzle unchokes, at low corrected flow: one
    cut there is worth more than many boxes in measured quantities. With
    too few rows for a regime below the cut, one regime may leave the
    lowest few per cent of the rows' corrected flows unjudged instead
    (``LOW_END_GAIN``; those snapshots are OUT_OF_ENVELOPE, and said)."""
    best = _references(pr, "standard-day", pr.regimes)
    wfc = regimes_mod.column(pr.rows.columns, SPLIT_COLUMN)
    n_min = max(cfg.min_regime_rows, MIN_ROWS)
    for q in np.arange(1, 10) / 10:
        edge = float(f"{float(np.quantile(wfc, q)):.4g}")
        if min(int(np.sum(wfc < edge)), int(np.sum(wfc >= edge))) < n_min:
            continue
        regs = regimes_mod.parse_regimes(f"{SPLIT_COLUMN}:{edge}", pr.rows.columns)
        r = _references(pr, "standard-day", regs)
        if r.score < best.score * (1.0 - SPLIT_GAIN):
            best = r
    if len(best.regimes) == 1:
        one = best
        for q in LOW_END_SHARES:
            edge = float(f"{float(np.quantile(wfc, q)):.4g}")
            if int(np.sum(wfc >= edge)) < n_min:
                continue
            above = regimes_mod.parse_regimes(f"{SPLIT_COLUMN}:{edge}", pr.rows.columns)[1:]
            r = _references(pr, "standard-day", above)
            if r.score < one.score * (1.0 - LOW_END_GAIN) and r.score < best.score:
                best = r
    return best


def _bounded(refs: References, pr: PhaseRows) -> References:
    """Corrected references judged only inside the corrected fuel flow their
    rows span: the outer regimes' open ends closed there (a hair outside, so
    that float's rounding keeps every training row in). The raw envelope
    does not bound it (its corners combine into corrected flows no row had),
    and a cubic across the nozzle's unchoking, just below the lowest
    corrected flow seen, is off by thousands of thresholds (measured: the
    regional engine, 100 cruise rows, a fresh healthy file). Beyond it a
    snapshot is OUT_OF_ENVELOPE (step 3: in no regime), as beyond the raw
    envelope."""
    if refs.correction != "standard-day":
        return refs
    wfc = regimes_mod.column(pr.rows.columns, SPLIT_COLUMN)
    lo, hi = float(np.min(wfc)), float(np.max(wfc))
    pad = 1e-3 * (hi - lo)
    lo_b, hi_b = float(f"{lo - pad:.6g}"), float(f"{hi + pad:.6g}")
    out = []
    for r in refs.regimes:
        bounds = [b for b in r.regime.bounds if b.column != SPLIT_COLUMN]
        own = next((b for b in r.regime.bounds if b.column == SPLIT_COLUMN), None)
        b_lo = own.lo if own is not None and np.isfinite(own.lo) else lo_b
        b_hi = own.hi if own is not None and np.isfinite(own.hi) else hi_b
        bounds.append(regimes_mod.Bound(SPLIT_COLUMN, b_lo, b_hi))
        box = Regime(regimes_mod.regime_name(bounds), tuple(bounds))
        out.append(replace(r, regime=box))
    return replace(refs, regimes=out)


def _chosen(pr: PhaseRows, cfg: TrainConfig, notes: list[str]) -> References:
    """The references under the configured correction, or under both and the
    one of lower out-of-fold score (auto), said in a note. Without the
    user's regimes for the phase, standard-day references may split once
    (``_split_search``)."""
    user = pr.phase in dict(cfg.regimes)

    def under(c: str) -> References:
        if c == "standard-day" and not user:
            return _split_search(pr, cfg)
        return _references(pr, c, pr.regimes)

    if cfg.correction != "auto":
        refs = under(cfg.correction)
        _note_low_end(refs, pr, notes)
        return _bounded(refs, pr)
    both = [under(c) for c in ("none", "standard-day")]
    # every regime beyond the first must have earned its tables (SPLIT_GAIN)
    best = min(both, key=lambda r: r.score / (1.0 - SPLIT_GAIN) ** (len(r.regimes) - 1))
    notes.append(
        f"{pr.phase}/residual_vector: references on "
        f"{'measured' if best.correction == 'none' else 'standard-day corrected'} inputs in "
        f"{len(best.regimes)} regime(s) (out-of-fold relative RMS, geometric mean over "
        f"sensors: measured {both[0].score:.2e}, corrected {both[1].score:.2e})"
    )
    _note_low_end(best, pr, notes)
    return _bounded(best, pr)


def _note_low_end(refs: References, pr: PhaseRows, notes: list[str]) -> None:
    """Say so when the references leave the lowest corrected flows unjudged."""
    if refs.correction != "standard-day" or not refs.regimes:
        return
    own = [b for b in refs.regimes[0].regime.bounds if b.column == SPLIT_COLUMN]
    if not own or not np.isfinite(own[0].lo):
        return
    wfc = regimes_mod.column(pr.rows.columns, SPLIT_COLUMN)
    below = float(np.mean(wfc < own[0].lo))
    notes.append(
        f"{pr.phase}/residual_vector: corrected fuel flow below {own[0].lo:g} kg/s is not "
        f"judged ({below:.0%} of these rows; OUT_OF_ENVELOPE): the references there bend "
        "(a nozzle unchoking) more than the rows show; more rows at low power would cover it"
    )


# A healthy row whose reading misses its own reference (out of fold) by more
# than FAR_RELATIVE of the sensor's level, and by more than FAR_Z robust
# z-scores of that sensor's out-of-fold residuals, is no healthy reading (a
# P_hpc of 19 MPa raised the threshold 10.5x): named and left out. Healthy
# engine_sim files of 40-5,000 rows, either engine, noisy or not, miss by at
# most 4.1 % (sensor noise) and by at most 6.3 robust z-scores where noisy
# (noise-free rows' model error reaches 1,500 z-scores at 0.7 %: the two
# together separate them).
FAR_RELATIVE = 0.25
FAR_RESIDUAL_Z = 30.0


def _far_residuals(pr: PhaseRows, refs: References) -> npt.NDArray[np.bool_]:
    """The rows whose out-of-fold residual is far (FAR_RELATIVE, FAR_RESIDUAL_Z)
    in some sensor (none when too many are: ``phase_rows.FAR_SHARE``)."""
    if refs.oof is None:
        return np.zeros(len(pr.rows), dtype=bool)
    e = refs.oof
    far = ((robust_z(e) > FAR_RESIDUAL_Z) & (np.abs(np.nan_to_num(e)) > FAR_RELATIVE)).any(axis=1)
    if far.sum() > max(1, int(FAR_SHARE * len(pr.rows))):
        return np.zeros(len(pr.rows), dtype=bool)  # the references, not the rows
    return np.asarray(far)


def _far_residual_text(pr: PhaseRows, refs: References, far: npt.NDArray[np.bool_]) -> str:
    assert refs.oof is not None
    e = np.nan_to_num(refs.oof)
    out = []
    for i in np.flatnonzero(far)[:SHOWN]:
        s = int(np.argmax(np.abs(e[i])))
        c = SENSORS[s]
        out.append(
            f"{pr.rows.source[i]} {c} {pr.rows.columns[c][i]:.6g}, {e[i, s]:+.0%} off its reference"
        )
    more = int(far.sum()) - SHOWN
    return "; ".join(out) + (f"; and {more} more" if more > 0 else "")


def calibration_statistics(u: Array, window: int) -> Array:
    """The statistic of every full window of the rows in order (u: each
    row's whitened residual, NaN where the row is not judged)."""
    ok = np.all(np.isfinite(u), axis=1)
    stat, _ = window_statistic(u.T, ok, window, np.inf)
    out: Array = stat[np.isfinite(stat)]
    return out


def scan_maxima(
    U: Array, window: int, flights: int, n_seq: int, seed: tuple[int, ...],
    tracker: Tracker | None = None,
) -> Array:  # fmt: skip
    """The largest scan statistic (``spec.scan_statistic``) of each of
    ``n_seq`` healthy sequences of ``flights`` rows drawn with replacement
    from the rows of U (rows, components); with a tracker, each sequence
    judged after its own ``learn`` rows, as a tracked phase judges them."""
    rng = np.random.default_rng(list(seed))
    learn = 0 if tracker is None else tracker.learn
    V = U[rng.integers(0, len(U), size=(n_seq, learn + flights))]  # (sequences, rows, comps)
    if tracker is not None:
        V = tracked(V, tracker)
    out: Array = scan_best(V, window).max(axis=1)
    return out


def tracked(V: Array, tracker: Tracker) -> Array:
    """Healthy sequences V (sequences, rows, components) as a tracked phase
    judges them: the rows after the first ``learn``, each less the baseline
    (the mean of the learnt rows, then moved by ``gain`` towards every row
    judged). The baseline moves on every row here: the few a healthy
    sequence would alarm on (its budget's share) hardly move it. Whitened
    rows stand for the relative residuals: one whitening a phase (per
    regime, the tracker's baseline is shared; two regimes' whitenings differ
    by a few percent)."""
    b = V[:, : tracker.learn].mean(axis=1)
    out = np.empty((V.shape[0], V.shape[1] - tracker.learn, V.shape[2]))
    for t in range(out.shape[1]):
        v = V[:, tracker.learn + t] - b
        out[:, t] = v
        b = b + tracker.gain * v
    return out


def scan_threshold(
    u: Array, window: int, budget: Budget, seed: int, tracker: Tracker | None = None
) -> ThresholdFit:
    """The scan statistic's threshold for the budget from healthy whitened
    rows u (rows, components; NaN rows not judged), by resampled sequences
    (judged after a tracker's learning, with the tracker)."""
    U = u[np.all(np.isfinite(u), axis=1)]
    need = max(calibration.MIN_SAMPLES, MIN_ROWS, 2 * u.shape[1])  # a covariance to fit the tail
    if len(U) < need:
        raise CalibrationError(
            f"{len(U)} judged healthy rows; the scan's threshold needs at least {need} "
            f"(two per watched sensor, and the {MIN_ROWS} training needs)"
        )
    L = budget.sequence_flights
    fit = scan_maxima(U, window, L, SEQUENCES, (seed, seeds.SCAN_BOOTSTRAP), tracker)
    check = scan_maxima(U, window, L, SEQUENCES, (seed, seeds.SCAN_CHECK), tracker)
    model = scan_maxima(_t_rows(U, SEQUENCES * L, (seed, seeds.SCAN_MODEL)), window, L,
                        SEQUENCES, (seed, seeds.SCAN_MODEL), tracker)  # fmt: skip
    return calibration.sequence_threshold(fit, check, budget, len(U), model)


def out_thresholds(
    det: ResidualVectorDetection, u: Array, regime: npt.NDArray[np.intp], window: int,
    budget: Budget, seed: int, tracker: Tracker,
) -> tuple[float, ...]:  # fmt: skip
    """Per watched sensor the scan's threshold with that sensor declared
    failed (``Tracker.out_thresholds``): the same healthy rows u (rows,
    components) and regimes, each row taken off its regime's whitening
    column of the sensor (what the detector then judges: ``spec.projected``),
    calibrated as ``scan_threshold`` calibrates the phase's own. The rows
    are then taken in coordinates off the regimes' mean column (an
    orthonormal basis of the rest; what is left along it, the few percent
    by which two regimes' columns differ, is dropped), so that the noise
    model fitted to their tails sees the degrees of freedom they have, not
    one more that is 0."""
    n = len(det.sensors)
    out = []
    Ls = [unpack(r.whitening, n) for r in det.regimes]
    for j, name in enumerate(det.sensors):
        print(f"[residual_vector {det.phase}] threshold with {name} declared failed",
              file=sys.stderr)  # fmt: skip
        V = np.full_like(u, np.nan)
        cols = [L[:, j] / np.linalg.norm(L[:, j]) for L in Ls]
        for k, a in enumerate(cols):
            m = regime == k
            V[m] = u[m] - np.outer(u[m] @ a, a)
        a = np.mean(cols, axis=0)
        a /= np.linalg.norm(a)
        Q = np.linalg.svd(np.eye(n) - np.outer(a, a))[0][:, : n - 1]  # the rest, orthonormal
        out.append(scan_threshold(V @ Q, window, budget, seed, tracker).value)
    return tuple(out)


# ---- the matched test's threshold (``matched``), placed as the scan's is ----------
def matched_maxima(
    U: Array, regime: npt.NDArray[np.intp], D: Array, window: int, flights: int, n_seq: int,
    seed: tuple[int, ...], tracker: Tracker,
) -> Array:  # fmt: skip
    """The largest matched statistic of each of ``n_seq`` healthy sequences
    of ``flights`` rows drawn with replacement from the rows of U (with
    their regimes), judged after the tracker's ``learn`` rows with it, as
    ``scan_maxima`` draws the scan's."""
    rng = np.random.default_rng(list(seed))
    at = rng.integers(0, len(U), size=(n_seq, tracker.learn + flights))
    V = tracked(U[at], tracker)
    out: Array = np.nanmax(matched.best(V, regime[at][:, tracker.learn :], D, window), axis=1)
    return out


def matched_threshold(
    u: Array, regime: npt.NDArray[np.intp], D: Array, window: int, budget: Budget, seed: int,
    tracker: Tracker,
) -> ThresholdFit:  # fmt: skip
    """The matched test's threshold for ``budget`` (its share already) from
    healthy whitened rows u (rows, components; NaN rows not judged) and
    their regimes, as ``scan_threshold`` places the scan's: resampled
    sequences, a second set that measures the rate, and a heavy-tailed noise
    model's sequences (their regimes drawn as the rows' are)."""
    ok = np.all(np.isfinite(u), axis=1) & (regime >= 0)
    U, R = u[ok], regime[ok]
    L = budget.sequence_flights
    fit = matched_maxima(U, R, D, window, L, SEQUENCES, (seed, seeds.MATCHED_BOOTSTRAP), tracker)
    check = matched_maxima(U, R, D, window, L, SEQUENCES, (seed, seeds.MATCHED_CHECK), tracker)
    T = _t_rows(U, SEQUENCES * L, (seed, seeds.MATCHED_MODEL))
    TR = R[np.random.default_rng([seed, seeds.MATCHED_MODEL]).integers(0, len(R), size=len(T))]
    model = matched_maxima(T, TR, D, window, L, SEQUENCES, (seed, seeds.MATCHED_MODEL), tracker)
    return calibration.sequence_threshold(fit, check, budget, len(U), model)


def matched_test(
    det: ResidualVectorDetection, signatures: Any, u: Array, regime: npt.NDArray[np.intp],
    budget: Budget, seed: int, tracker: Tracker, window: int = matched.WINDOW,
) -> Matched:  # fmt: skip
    """The matched test of a tracked phase: its directions from the phase's
    whitening and ``signatures``, its threshold at its ``matched.SHARE`` of
    ``budget`` from the healthy whitened rows u and their regimes (those the
    scan's threshold came from)."""
    faults, dirs = matched.directions(det, signatures, window)
    D = np.asarray(dirs, dtype=np.float64).reshape(len(dirs), len(faults), len(det.sensors))
    share = matched.budget_share(budget, matched.SHARE)
    fit = matched_threshold(u, regime, D, window, share, seed, tracker)
    return Matched(window, fit.value, fit, faults, dirs)


def _t_rows(U: Array, n: int, seed: tuple[int, ...]) -> Array:
    """``n`` rows of a multivariate t noise model fitted to the rows U: the
    covariance of U, and the degrees of freedom of largest likelihood of
    the squared Mahalanobis distances (p F(p, nu) (nu - 2) / nu under the
    model; sensor noise and model error have heavier tails than a normal
    law, and a 1 % budget over 100 flights reaches beyond what a few hundred
    rows show)."""
    rng = np.random.default_rng(list(seed))
    p = U.shape[1]
    C = np.cov(U.T) + 1e-12 * np.eye(p)
    M = np.maximum(np.einsum("ij,jk,ik->i", U, np.linalg.inv(C), U), 1e-300)
    grid = np.exp(np.linspace(math.log(3.0), math.log(1000.0), 80))
    nu = float(grid[int(np.argmax([_f_loglik(M, p, v) for v in grid]))])
    A = np.linalg.cholesky(C)
    x = rng.normal(size=(n, p)) @ A.T
    scale = np.sqrt(rng.chisquare(nu, size=(n, 1)) / nu)
    out: Array = x / scale * math.sqrt((nu - 2) / nu)
    return out


def _f_loglik(M: Array, p: int, nu: float) -> float:
    """Log-likelihood of M = p F(p, nu) (nu - 2) / nu (the squared
    Mahalanobis distance of a t_nu vector of unit covariance)."""
    c = (nu - 2.0) / nu
    x = M / (c * p)
    const = (
        math.lgamma((p + nu) / 2) - math.lgamma(p / 2) - math.lgamma(nu / 2)
        + p / 2 * math.log(p / nu)
    )  # fmt: skip
    ll = const + (p / 2 - 1) * np.log(x) - (p + nu) / 2 * np.log1p(p * x / nu)
    return float(np.sum(ll)) - len(M) * math.log(c * p)


def scan_note(phase: str, fit: ThresholdFit, window: int, budget: Budget) -> str:
    """What the scan is and how its threshold keeps the budget, one line; a
    WARNING when the rate measured on fresh resampled sequences is over it."""
    rate = budget.per_sequence_of(fit.expected_per_flight)
    upper = budget.per_sequence_of(fit.upper_per_flight)
    over = rate > budget.per_sequence
    return (
        f"{'WARNING: ' if over else ''}{phase}/residual_vector: scan over the last 1..{window} "
        f"snapshots (a large shift alarms at once, a small persistent one accumulates; "
        f"--window W for a fixed window); threshold {fit.value:.4g} ({fit.method}: the higher "
        f"of {SEQUENCES} healthy {budget.sequence_flights}-flight sequences resampled from "
        f"{fit.samples} rows and of a t noise model fitted to them): {rate:.2%} of {SEQUENCES} "
        f"more alarm (bound {upper:.2%}, budget {budget.per_sequence:.2%})"
        + ("; more healthy rows would tighten it" if over else "")
    )


INFLUENCE_PCT = 0.5  # the small loss the tracker's influence coefficients are taken at
INFLUENCE_POINTS = 200


def influence(
    det: ResidualVectorDetection, engine: str, seed: int
) -> tuple[tuple[float, ...], ...]:
    """Per component fault the mean change of the relative residuals per %
    of a INFLUENCE_PCT % loss, at INFLUENCE_POINTS of the simulator's judged
    healthy operating points (noise-free): the tracker's influence
    coefficients (``Tracker.influence``). Empty where the simulator does not
    apply (no libengine, or too few of its points judged)."""
    from jetfdi.bundle import FAULT_NAMES
    from jetfdi.engine import Engine
    from jetfdi.simulation import columns_of
    from jetfdi.snapshots import CONDITION_COLUMNS, SENSOR_COLUMNS

    try:
        eng = Engine(engine)
        cols = columns_of(eng.generate(det.phase, INFLUENCE_POINTS, seed=seed, noise=False))
    except (OSError, RuntimeError, ValueError):
        return ()
    spec = PhaseDetector(replace(det, tracker=None))
    status, regime = spec.located(cols)
    ok = status == Status.OK
    if ok.sum() < INFLUENCE_POINTS // 4:
        return ()
    keep = {c: v[ok] for c, v in cols.items()}
    cond = np.column_stack([keep[c] for c in (*CONDITION_COLUMNS, "Wf_kgps")])
    assert isinstance(spec.detection, ResidualVectorSpec)
    e0 = spec.detection.relative(keep, regime[ok])
    rows = []
    for f in FAULT_NAMES:
        Y, st = eng.solve_many(cond, {f: INFLUENCE_PCT})
        moved = dict(keep)
        moved.update({c: Y[:, i] for i, c in enumerate(SENSOR_COLUMNS)})
        de = (spec.detection.relative(moved, regime[ok]) - e0)[:, st == 0] / INFLUENCE_PCT
        rows.append(tuple(float(x) for x in np.mean(de, axis=1)))
    return tuple(rows)


def with_matched(
    part: ResidualVectorDetection, isolation: Any, cfg: TrainConfig
) -> tuple[ResidualVectorDetection, list[str]]:
    """``train --tracker``, once isolation is trained: a tracked phase
    isolated by signatures gets the matched test (``matched``) as ``retune
    --tracker`` gives it, the budget shared with the scan, both thresholds
    placed on the same simulated healthy rows the scan's came from. Rows
    from data are the references' out-of-sample ones, gone by now: then a
    note says how to add it."""
    t = part.tracker
    if (
        t is None or part.statistic != "scan" or part.window < matched.WINDOW
        or getattr(isolation, "method", None) != "signatures"
    ):  # fmt: skip
        return part, []
    if cfg.calibration != "simulator":
        return part, [
            f"{part.phase}/residual_vector: the scan alone (the matched test beside it is "
            "calibrated on simulated flights: jetfdi retune --tracker --calibration simulator)"
        ]
    rows, regime = _simulated_rows(replace(part, threshold=math.inf, tracker=None), cfg)
    budget = cfg.budget
    try:
        fit = scan_threshold(rows, part.window, matched.budget_share(budget, 1.0 - matched.SHARE),
                             cfg.seed, t)  # fmt: skip
        m = matched_test(part, isolation, rows, regime, budget, cfg.seed, t)
    except CalibrationError as exc:
        raise TrainingError(f"{part.phase}/residual_vector: {exc}") from None
    new = replace(part, threshold=fit.value, threshold_fit=fit, tracker=replace(t, matched=m))
    return new, [matched.note(part.phase, m, matched.budget_share(budget, matched.SHARE))]


def _simulated_rows(
    det: ResidualVectorDetection, cfg: TrainConfig
) -> tuple[Array, npt.NDArray[np.intp]]:
    """Healthy simulated flights' whitened residuals (rows, components) and
    each row's regime (-1: not judged)."""
    from jetfdi.engine import Engine
    from jetfdi.simulation import BATCH, batches, columns_of

    noise = cfg.sensor_noise == "default"
    parts = (cfg.seed, seeds.RV_CALIBRATION_FLIGHTS, PHASES.index(det.phase), int(noise))
    spec = PhaseDetector(det)
    out, regimes = [], []
    for b in batches(Engine(cfg.engine), det.phase, noise, cfg.calibration_flights or BATCH, parts):
        cols = columns_of(b)
        run = spec.run(cols)
        k = np.where(run.status == Status.OK, run.regime, -1)
        out.append(spec.detection.residuals(cols, k)[1].T)
        regimes.append(k)
    return np.concatenate(out), np.concatenate(regimes)


def _placeholder(
    pr: PhaseRows, refs: References, window: int, statistic: str = "window"
) -> ResidualVectorDetection:
    unit = ThresholdFit("unit", 1.0, 0, 0.0, 0.0, 0.0, 0.0)
    return ResidualVectorDetection(
        pr.phase,
        pr.envelope,
        INPUTS,
        SENSORS,
        window,
        np.inf,
        unit,
        tuple(refs.regimes),
        refs.correction,
        statistic,
    )


def _simulated_statistics(det: ResidualVectorDetection, cfg: TrainConfig) -> Array:
    """The statistics of healthy simulated flights through the specification."""
    from jetfdi.simulation import healthy_statistics

    return healthy_statistics(
        det,
        cfg.engine,
        cfg.sensor_noise == "default",
        cfg.budget,
        cfg.calibration_flights,
        cfg.seed,
    )


def train(table: SnapshotTable, cfg: TrainConfig) -> TrainResult:
    """The bundle's detection by ``residual_vector``: one detector per phase."""
    cfg.validate()
    notes: list[str] = []
    phases = []
    per_flight = cfg.budget.per_flight(1)
    scan = cfg.statistic == "scan" or (
        cfg.statistic == "auto" and cfg.window == 1 and cfg.budget.rule != "thesis-max"
    )
    tracker = Tracker(*cfg.tracker) if cfg.tracker is not None else None
    if tracker is not None and not scan:
        raise TrainingError("--tracker: a tracked detector scans (no --window, no thesis-max)")
    window = SCAN_WINDOW if scan else cfg.window
    for pr in phase_rows(table, cfg, notes, DEFAULT_REGIMES):
        said: list[str] = []
        refs = _chosen(pr, cfg, said)
        far = _far_residuals(pr, refs)
        if far.any():  # named, left out, and the references made again without them
            what = f"in their out-of-fold residuals ({_far_residual_text(pr, refs, far)})"
            pr = leave_out(pr, far, what, cfg, notes, DEFAULT_REGIMES)
            said = []
            refs = _chosen(pr, cfg, said)
        notes.extend(said)
        det = _placeholder(pr, refs, window, "scan" if scan else "window")
        try:
            if scan:
                if cfg.calibration == "simulator":
                    rows, row_regime = _simulated_rows(det, cfg)
                else:
                    rows = refs.u
                    assert refs.regime is not None
                    row_regime = refs.regime
                fit = scan_threshold(rows, window, cfg.budget, cfg.seed, tracker)
                if tracker is not None:
                    outs = out_thresholds(det, rows, row_regime, window, cfg.budget, cfg.seed,
                                          tracker) if det.sensors_can_fail else ()  # fmt: skip
                    tracker = replace(tracker, out_thresholds=outs)
            else:
                if cfg.calibration == "simulator":
                    stats = _simulated_statistics(det, cfg)
                else:
                    stats = calibration_statistics(refs.u, window)
                fit = calibration.threshold_for_rate(stats, per_flight, cfg.budget)
        except CalibrationError as exc:
            raise TrainingError(f"{pr.phase}/residual_vector: {exc}") from None
        if scan:
            notes.append(scan_note(pr.phase, fit, window, cfg.budget))
        if tracker is not None and cfg.calibration == "simulator" and cfg.sensor_noise == "none":
            notes.append(NOISE_FREE_FLEET.format(phase=pr.phase))
        if tracker is not None and cfg.calibration == "simulator":
            tracker = replace(
                tracker,
                influence=influence(replace(det, threshold=fit.value), cfg.engine, cfg.seed),
            )
        phases.append(
            ResidualVectorDetection(
                pr.phase,
                pr.envelope,
                INPUTS,
                SENSORS,
                window,
                fit.value,
                fit,
                tuple(refs.regimes),
                refs.correction,
                "scan" if scan else "window",
                tracker,
            )
        )
        if fit.upper_per_flight > 2 * per_flight and cfg.budget.rule != "thesis-max":
            notes.append(
                f"{pr.phase}/residual_vector: threshold from {fit.samples} healthy statistics "
                f"({fit.method}): a healthy {cfg.budget.sequence_flights}-flight sequence alarms "
                f"with probability up to {cfg.budget.per_sequence_of(fit.upper_per_flight):.1%} at "
                f"{calibration.CONFIDENCE:.0%} confidence; more healthy rows tighten this"
            )
    cal = Calibration(
        cfg.budget,
        cfg.calibration,
        cfg.sensor_noise if cfg.calibration == "simulator" else "unknown",
        cfg.engine if cfg.calibration == "simulator" else None,
    )
    return TrainResult(list(phases), cal, notes)


# ---- retune (``jetfdi.retune``) ---------------------------------------------------------
def retune(
    ph: ResidualVectorDetection,
    rows: SnapshotTable | None,
    cfg: RetuneConfig,
    budget: Budget,
    n_train: int,
    isolation: Any = None,
) -> tuple[ResidualVectorDetection, list[ConstantMove], list[str]]:
    """The same references, a new whitening, window and threshold (below);
    no constant moves; a scan says how its threshold keeps the budget. A
    tracked phase isolated by signatures (``isolation``) adds the matched
    test (``matched``), the budget shared with the scan."""
    sigs = isolation if getattr(isolation, "method", None) == "signatures" else None
    new = _retune(ph, rows, cfg, budget, sigs)
    m = new.tracker.matched if new.tracker is not None else None
    scan_budget = matched.budget_share(budget, 1.0 - matched.SHARE) if m is not None else budget
    said = (
        [scan_note(new.phase, new.threshold_fit, new.window, scan_budget)]
        if new.statistic == "scan"
        else []
    )
    if m is not None:
        said.append(matched.note(new.phase, m, matched.budget_share(budget, matched.SHARE)))
    if new.tracker is not None and cfg.calibration == "simulator" and cfg.sensor_noise == "none":
        said.append(NOISE_FREE_FLEET.format(phase=new.phase))
    return new, [], said


# Measured (issue 29): make demo's references retuned --tracker --sensor-noise none judged
# 200 noise-free engines of libengine's fleet alarming on 99.7-100 % of their fault-free flights.
NOISE_FREE_FLEET = (
    "{phase}/residual_vector: tracked and calibrated noise-free: its threshold is the references' "
    "own error, far below what two engines differ by across the envelope (the baseline removes "
    "an engine's offset, not how it varies with the operating point): a fleet's monitor alarms "
    "on almost every flight; calibrate it for the sensors' noise (--sensor-noise default)"
)


def _retune(
    ph: ResidualVectorDetection,
    rows: SnapshotTable | None,
    cfg: RetuneConfig,
    budget: Budget,
    signatures: Any = None,
) -> ResidualVectorDetection:
    """The same references (weights), a new whitening, window and threshold:
    the whitening from the residual covariance of the healthy rows or of
    simulated healthy flights (their noise, not the training data's), the
    threshold from their statistics, both through the specification.
    Re-fitting the weights is training again (closed form, fast)."""

    if not cfg.keep_constants:
        raise TrainingError(
            f"{ph.phase}: a residual_vector detector is retuned with --keep-constants (its "
            "references re-fit by training again: jetfdi train --detection-method residual_vector)"
        )
    window = cfg.window or ph.window
    tracker = Tracker(*cfg.tracker) if cfg.tracker is not None else ph.tracker
    if tracker is not None and ph.statistic != "scan":
        raise TrainingError(f"{ph.phase}: --tracker: a tracked detector scans (no --window)")
    n = len(ph.sensors)
    identity = reference_models.packed(np.eye(n))
    raw = replace(
        ph,
        window=window,
        threshold=math.inf,
        tracker=None,  # the residuals as trained; the threshold below with the tracker
        regimes=tuple(replace(r, whitening=identity) for r in ph.regimes),
    )
    if cfg.calibration == "simulator":
        from jetfdi.engine import Engine
        from jetfdi.simulation import MAX_FLIGHTS, batches, columns_of, flights_needed

        need = cfg.flights or flights_needed(budget, 1)
        parts = (
            cfg.seed,
            seeds.RV_RETUNE_FLIGHTS,
            PHASES.index(ph.phase),
            int(cfg.sensor_noise == "default"),
        )
        noise = cfg.sensor_noise == "default"
        sets = [
            columns_of(b)
            for b in batches(Engine(cfg.engine), ph.phase, noise, min(need, MAX_FLIGHTS), parts)
        ]
    else:
        if rows is None or len(rows) == 0:
            raise TrainingError(f"{ph.phase}: no healthy snapshots of this phase in --data")
        sets = [rows.columns]
    det = PhaseDetector(raw)
    per_regime: list[list[npt.NDArray[np.float64]]] = [[] for _ in ph.regimes]
    u_rows: list[npt.NDArray[np.float64]] = []  # the data's rows whitened out of sample
    row_regimes: list[npt.NDArray[np.intp]] = []
    for cols in sets:
        run = det.run(cols)
        ok = run.status == Status.OK
        row_regimes.append(np.where(ok, run.regime, -1))
        _, e = det.detection.residuals(cols, np.where(ok, run.regime, -1))
        u = np.full((e.shape[1], n), np.nan)
        for k in range(len(ph.regimes)):
            m = ok & (run.regime == k)
            per_regime[k].append(e[:, m].T)
            if cfg.calibration != "simulator" and np.count_nonzero(m) >= 3:
                u[m] = reference_models.whitened_out_of_sample(e[:, m].T, floor=MIN_RELATIVE_SD)
        u_rows.append(u)
    regimes = []
    for k, r in enumerate(ph.regimes):
        E = np.concatenate(per_regime[k]) if per_regime[k] else np.zeros((0, n))
        try:
            white = reference_models.whitening(E, floor=MIN_RELATIVE_SD)
        except ValueError as exc:
            raise TrainingError(f"{ph.phase}/{r.regime.name}: whitening: {exc}") from None
        regimes.append(replace(r, whitening=reference_models.packed(white)))
    probe = replace(raw, regimes=tuple(regimes))
    det = PhaseDetector(probe)
    try:
        if ph.statistic == "scan":  # resampled sequences of whitened healthy rows
            if cfg.calibration == "simulator":
                sim_u = []
                for cols in sets:
                    run = det.run(cols)
                    ok = np.where(run.status == Status.OK, run.regime, -1)
                    sim_u.append(det.detection.residuals(cols, ok)[1].T)
                u_all = np.concatenate(sim_u)
            else:
                u_all = np.concatenate(u_rows)
            shared = tracker is not None and signatures is not None and window >= matched.WINDOW
            scan_budget = matched.budget_share(budget, 1.0 - matched.SHARE) if shared else budget
            fit = scan_threshold(u_all, window, scan_budget, cfg.seed, tracker)
            if tracker is not None:
                outs: tuple[float, ...] = ()
                if probe.sensors_can_fail:  # the scan alone: the whole budget
                    outs = out_thresholds(probe, u_all, np.concatenate(row_regimes), window,
                                          budget, cfg.seed, tracker)  # fmt: skip
                tracker = replace(tracker, out_thresholds=outs, matched=None)
                if shared:
                    tracker = replace(tracker, matched=matched_test(
                        probe, signatures, u_all, np.concatenate(row_regimes), budget,
                        cfg.seed, tracker))  # fmt: skip
        else:
            if (
                cfg.calibration == "simulator"
            ):  # fresh flights: their own whitening is out of sample
                stats = np.concatenate([det.run(cols).statistic[0] for cols in sets])
            else:  # the rows the whitening came from: each whitened as a new flight is
                stats = np.concatenate([calibration_statistics(u, window) for u in u_rows])
            fit = calibration.threshold_for_rate(
                stats[np.isfinite(stats)], budget.per_flight(1), budget
            )
    except CalibrationError as exc:
        raise TrainingError(f"{ph.phase}/residual_vector: {exc}") from None
    if tracker is not None and cfg.calibration == "simulator":
        tracker = replace(tracker, influence=influence(probe, cfg.engine, cfg.seed))
    return replace(probe, threshold=fit.value, threshold_fit=fit, tracker=tracker)
