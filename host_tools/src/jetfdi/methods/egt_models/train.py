"""Training EGT detection models (thesis chapter 3) into the bundle's
detectors: per flight phase, per input variant and per operating regime, an
explicit GP formula for EGT, screened, chosen on data it was not fitted to,
and calibrated for the stated false-alarm budget (``jetfdi.calibration``).

* Variants (thesis 3.2.1.2): ``external`` = H, M, Tamb, Wf; ``internal`` =
  those plus N1, N2 and P after the HPC.
* Regimes (``jetfdi.regimes``): the default spec falls back to fewer regimes
  where the data cannot fill them; a spec the user gives is used as given.
* Every healthy row serves. The GP trains on ``n_train`` rows spread over
  the regime. With at least ``HOLDOUT_ROWS`` rows left, the first of those
  choose among the candidates and the rest calibrate (held out). With fewer,
  each candidate's constants are re-fitted K times, each time without one
  fold of all the regime's rows, and predict that fold: out-of-fold
  residuals for every row, which both choose the candidate and calibrate
  it; the shipped constants are then fitted on all rows.
* Screening: a candidate is rejected when it is not finite on every healthy
  row, when it has a pole between neighbouring rows (a divisor or a
  negative-power base that changes sign on the segment joining two nearby
  snapshots: it explodes between the points it was checked on), when it
  leaves the plausible EGT range on such segments or just beyond the rows
  (within the envelope margin, where the detector still judges), with small
  data (cross-fitted) when an input sits in an exponent (|x|^N2 grows by
  orders of magnitude just beyond rows it fits closely), or when its
  error on rows it was not fitted to exceeds the regime's healthy EGT
  spread (twice its central 95 %: a constant would do better). If every candidate is rejected,
  training stops and says why.
* A threshold that is not finite, not positive or larger than the healthy
  EGT span is never written: training stops instead.
* With ``calibration="simulator"`` the thresholds come from as many healthy
  libengine flights as the budget needs instead of from the data's rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.bundle import (
    Calibration,
    DetectionPart,
    Envelope,
    PhaseDetection,
    RegimeModel,
    VariantDetector,
)
from jetfdi.calibration import MIN_SAMPLES, Budget, ThresholdFit
from jetfdi.detector import PhaseDetector, Status
from jetfdi.gp.settings import GPSettings
from jetfdi.methods.egt_models.calibration import calibrated_phase, confidence_notes
from jetfdi.model import ExplicitModel
from jetfdi.parallel import run_all
from jetfdi.phase_rows import ENVELOPE_COLUMNS, ENVELOPE_MARGIN, phase_rows
from jetfdi.regimes import Regime
from jetfdi.screening import (
    FOLDS,
    Screen,
    cross_fitted,
    egt_spread,
    neighbour_segments,
    pole_between,
    probes,
    spread_rows,
    variable_exponent,
    wild,
)
from jetfdi.snapshots import EGT, OPERATING_CONDITIONS, SnapshotTable, without_duplicates
from jetfdi.thesis_protocol import thesis_protocol
from jetfdi.train_config import ConstantMove, RetuneConfig, TrainConfig, TrainingError, TrainResult

Array = npt.NDArray[np.float64]

EXTERNAL = OPERATING_CONDITIONS
VARIANTS: dict[str, tuple[str, ...]] = {
    "external": EXTERNAL,
    "internal": (*EXTERNAL, "N1_rpm", "N2_rpm", "P_hpc_Pa"),
}
# Cruise spans 3-14 km: one formula cannot cover it (measured: a single
# external-input model misses by 70 K), nor can 1.5 km altitude bands alone
# (42 K in the worst), because the flyable fuel flow spans 35-100 % of design
# corrected fuel flow at every altitude. Four 3 km altitude bands, each split
# at its median fuel flow, can (host_tools/README.md).
DEFAULT_REGIMES: dict[str, str] = {
    "takeoff": "none",
    "cruise": "H_m:6000,9000,12000/Wf_kgps:q=2",
}
HOLDOUT_ROWS = 100  # fewer rows left after training: cross-fit instead of holding out
THESIS_SET_SIZE = {"takeoff": 100, "cruise": 65}


def gp_task(
    X: Array, y: Array, names: tuple[str, ...], settings: dict[str, Any], seed: int, label: str
) -> dict[str, Any]:
    """One GP run (a Dask task): its candidate models and training figures."""
    from jetfdi.gp.regressor import GPRegressor, printer  # numba, sympy: the GP's own

    report = printer(
        label, lambda p: f"best MSE {p.best_loss:.4g} K^2 ({p.fits} fits): {p.best_formula}"
    )
    g = GPRegressor(GPSettings.from_dict(settings), seed=seed, progress=report).fit(X, y, names)
    lo, hi = tuple(map(float, g.lo_)), tuple(map(float, g.hi_))
    models = [
        ExplicitModel(names, lo, hi, ind.model, tuple(map(float, ind.params)))
        for ind in g.candidates_
    ]
    return {
        "models": models,
        "fits": g.fits_,
        "seed": seed,
        "simplify_skipped_cancel": g.simplify_stats_.skipped_cancel,
    }


@dataclass
class Job:
    phase: str
    regime: Regime
    variant: str
    rows: SnapshotTable  # the regime's healthy rows
    train: npt.NDArray[np.bool_]


@dataclass
class Chosen:
    model: ExplicitModel
    residuals: Array  # out-of-sample residuals used for calibration, row order
    figures: dict[str, Any]


def _jobs(
    table: SnapshotTable, cfg: TrainConfig, notes: list[str]
) -> tuple[list[Job], dict[str, Envelope]]:
    jobs: list[Job] = []
    envelopes: dict[str, Envelope] = {}
    for pr in phase_rows(table, cfg, notes, DEFAULT_REGIMES):
        envelopes[pr.phase] = pr.envelope
        for regime in pr.regimes:
            sub = pr.rows.select(regime.mask_of(pr.rows.columns))
            for variant in cfg.variants:
                is_train = np.zeros(len(sub), dtype=bool)
                if cfg.train_select == "first":
                    is_train[: cfg.n_train] = True
                else:
                    is_train[spread_rows(sub.matrix(VARIANTS[variant]), cfg.n_train)] = True
                jobs.append(Job(pr.phase, regime, variant, sub, is_train))
    return jobs, envelopes


def _choose(job: Job, models: Sequence[ExplicitModel], cfg: TrainConfig) -> Chosen:
    names = VARIANTS[job.variant]
    X, y = job.rows.matrix(names), job.rows.columns[EGT]
    span = egt_spread(y)
    if span <= 0.0:
        raise TrainingError(
            f"{job.phase}/{job.regime.name}: EGT ({EGT}) is constant on the healthy rows"
        )
    rest = ~job.train
    held_out = int(rest.sum()) >= HOLDOUT_ROWS
    seg_a, seg_b = neighbour_segments(X)
    P = probes(X, seg_a, seg_b, names, ENVELOPE_COLUMNS, ENVELOPE_MARGIN)
    screen = Screen()
    scored: list[tuple[tuple[float, float, int], ExplicitModel, Array]] = []
    if held_out:
        idx = np.flatnonzero(rest)
        n_sel = min(cfg.select_rows, len(idx) // 4)
        sel, cal = idx[:n_sel], idx[n_sel:]
    for order, m in enumerate(models):
        with np.errstate(all="ignore"):
            pred = m.predict(X)
        if not np.all(np.isfinite(pred)):
            screen.nonfinite += 1
            continue
        if pole_between(m, seg_a, seg_b):
            screen.pole += 1
            continue
        if wild(m, P, y):
            screen.wild += 1
            continue
        if held_out:
            e = y[sel] - pred[sel]
            resid = y[cal] - pred[cal]
        else:
            with np.errstate(all="ignore"):
                resid = cross_fitted(m, X, y, min(FOLDS, len(y)))
            e = resid
        if not np.all(np.isfinite(e)) or float(np.max(np.abs(e))) > span:
            screen.far += 1
            continue
        if not held_out and variable_exponent(m):
            screen.variable_exponent += 1
            continue
        mx = float(np.max(np.abs(e)))
        scored.append(((mx, float(np.sqrt(np.mean(e**2))), order), m, resid))
    if not scored:
        raise TrainingError(
            f"{job.phase}/{job.regime.name}/{job.variant}: all {len(models)} candidate formulas "
            f"were rejected ({screen.text()}); try more rows, --restarts or another --seed"
        )
    scored.sort(key=lambda t: t[0])
    (mx, rms, order), model, resid = scored[0]
    tr = job.train
    fig: dict[str, Any] = {
        "train_rows": int(tr.sum()),
        "train_max_abs_K": float(np.max(np.abs(y[tr] - model.predict(X[tr])))),
        "out_of_sample": "held-out"
        if held_out
        else f"{min(FOLDS, len(y))}-fold spatially cross-fitted",
        "selection_max_abs_K": mx,
        "selection_rmse_K": rms,
        "candidates": len(models),
        "rejected": {
            "nonfinite": screen.nonfinite,
            "pole": screen.pole,
            "wild": screen.wild,
            "far": screen.far,
            "variable_exponent": screen.variable_exponent,
        },
        "chosen": order,
    }
    if not held_out:
        refit = model.refit(X, y, iterations=2000)
        with np.errstate(all="ignore"):
            ok = np.all(np.isfinite(refit.predict(X)))
        if ok and not pole_between(refit, seg_a, seg_b) and not wild(refit, P, y):
            model = refit
            fig["constants"] = "re-fitted on all rows"
        fig["selection_rows"] = len(y)
        fig["calibration_rows"] = len(y)
    else:
        fig["selection_rows"] = len(sel)
        fig["calibration_rows"] = len(cal)
        fig["thesis_protocol"] = _thesis_protocol(
            model, X[cal], y[cal], THESIS_SET_SIZE.get(job.phase, 100), cfg
        )
    return Chosen(model, resid, fig)


def _thesis_protocol(
    model: ExplicitModel, X: Array, y: Array, set_size: int, cfg: TrainConfig
) -> dict[str, Any]:
    """``thesis_protocol`` on consecutive sets of ``set_size`` calibration rows."""
    n_sets = min(cfg.n_sets, len(y) // set_size)
    if n_sets < 1:
        return {"skipped": f"needs {set_size} calibration rows, has {len(y)}"}
    sl = [slice(k * set_size, (k + 1) * set_size) for k in range(n_sets)]
    return {
        "set_size": set_size,
        **thesis_protocol(model, [(X[i], y[i]) for i in sl], cfg.refit_rows),
    }


def _placeholder(
    phase: str, envelope: Envelope, per_variant: dict[str, list[tuple[Regime, ExplicitModel]]]
) -> PhaseDetection:
    """The phase's detector with unit scales: its spec run gives residuals in K."""
    unit = ThresholdFit("unit", 1.0, 0, 0.0, 0.0, 0.0, 0.0)
    return PhaseDetection(
        phase,
        envelope,
        "any",
        tuple(
            VariantDetector(
                v, 1, 1.0, unit, tuple(RegimeModel(reg, m, 1.0, unit) for reg, m in items)
            )
            for v, items in per_variant.items()
        ),
    )


def train(table: SnapshotTable, cfg: TrainConfig) -> TrainResult:
    """The bundle's detection: one PhaseDetection per phase in the data."""
    cfg.validate()
    for v in cfg.variants:
        if v not in VARIANTS:
            raise TrainingError(f"unknown variant {v!r} (expected {', '.join(VARIANTS)})")
    notes: list[str] = []
    jobs, envelopes = _jobs(table, cfg, notes)
    settings = cfg.settings.to_dict()
    tasks = []
    for j, job in enumerate(jobs):
        names = VARIANTS[job.variant]
        tr = job.rows.select(job.train)
        for k in range(cfg.restarts):
            seed = int(np.random.SeedSequence([cfg.seed, j, k]).generate_state(1)[0])
            label = f"{job.phase}/{job.regime.name}/{job.variant}#{k}"
            tasks.append((tr.matrix(names), tr.columns[EGT], names, settings, seed, label))
    results = run_all(gp_task, tasks, cfg.scheduler, label="gp runs")
    chosen: list[Chosen] = []
    for j, job in enumerate(jobs):
        runs = results[j * cfg.restarts : (j + 1) * cfg.restarts]
        models = [m for r in runs for m in r["models"]]
        c = _choose(job, models, cfg)
        c.figures["restarts"] = [
            {
                "seed": r["seed"],
                "fits": r["fits"],
                "simplify_skipped_cancel": r["simplify_skipped_cancel"],
            }
            for r in runs
        ]
        chosen.append(c)
    cal = Calibration(
        cfg.budget,
        cfg.calibration,
        cfg.sensor_noise if cfg.calibration == "simulator" else "unknown",
        cfg.engine if cfg.calibration == "simulator" else None,
    )
    phases = []
    for phase in dict.fromkeys(j.phase for j in jobs):
        idx = [i for i, j in enumerate(jobs) if j.phase == phase]
        per_variant: dict[str, list[tuple[Regime, ExplicitModel]]] = {}
        for i in idx:
            per_variant.setdefault(jobs[i].variant, []).append((jobs[i].regime, chosen[i].model))
        placeholder = _placeholder(phase, envelopes[phase], per_variant)
        if cfg.calibration == "simulator":
            from jetfdi.simulation import healthy_residuals

            sets = healthy_residuals(
                placeholder,
                cfg.engine,
                cfg.sensor_noise == "default",
                cfg.budget,
                cfg.calibration_flights,
                cfg.seed,
            )
        else:
            sets = {
                v: [
                    (chosen[i].residuals, np.full(len(chosen[i].residuals), k, dtype=np.intp))
                    for k, i in enumerate(i for i in idx if jobs[i].variant == v)
                ]
                for v in per_variant
            }
        figures = {(jobs[i].variant, jobs[i].regime.name): chosen[i].figures for i in idx}
        calibrated = calibrated_phase(
            placeholder, sets, cfg.window, cfg.budget, figures, spans(jobs, idx)
        )
        # the held-out error is the thresholds' own measure only when they come
        # from the same data: simulated flights have their own noise
        blind = blind_variants(
            calibrated, egt_levels(jobs, idx), same_data=cfg.calibration == "data"
        )
        if blind:
            kept = [v for v in calibrated.variants if v.variant not in blind]
            if not kept:
                raise TrainingError(
                    f"{phase}: no EGT variant can detect a plausible fault ("
                    + "; ".join(f"{v}: {why}" for v, why in blind.items())
                    + "); nothing written. More or cleaner healthy rows, regimes, or "
                    "--detection-method residual_vector"
                )
            for v, why in blind.items():
                notes.append(f"WARNING: {phase}/{v}: left out of the phase's rule: {why}")
            placeholder = replace(
                placeholder,
                variants=tuple(v for v in placeholder.variants if v.variant not in blind),
            )
            calibrated = calibrated_phase(
                placeholder, sets, cfg.window, cfg.budget, figures, spans(jobs, idx)
            )
        phases.append(calibrated)
        notes.extend(confidence_notes(phases[-1], cfg.budget))
        if cfg.calibration == "simulator":
            notes.extend(_simulator_mismatch(phases[-1], cfg))
    return TrainResult(list[DetectionPart](phases), cal, notes)


def _simulator_mismatch(phase: PhaseDetection, cfg: TrainConfig) -> list[str]:
    """Thresholds from simulated flights that the data's own out-of-sample
    residuals already exceed: the data are not like those flights."""
    out = []
    for v in phase.variants:
        for k, rm in enumerate(v.regimes):
            seen = rm.figures.get("selection_max_abs_K")
            if v.window == 1 and seen is not None and seen > v.threshold_K(k):
                out.append(
                    f"{phase.phase}/{rm.regime.name}/{v.variant}: the threshold from simulated "
                    f"flights ({v.threshold_K(k):.3g} K, engine {cfg.engine}, sensor noise "
                    f"{cfg.sensor_noise}) is below the model's own out-of-sample error on the "
                    f"data ({seen:.3g} K): the data are not like those flights (their sensor "
                    "noise? another engine?) and would alarm; calibrate on the data instead"
                )
    return out


# A variant cannot detect a plausible fault (issue 15, item 5) when in some
# regime its threshold exceeds what any 10 % fault does to EGT, or is many
# times its own healthy error. The largest EGT response to a 10 % fault on the
# reference engine is HT_eff's, +9.8 % of EGT at take-off (`engine_sim
# signatures --phase takeoff --severity 10`); a threshold beyond 10 % of the
# regime's mean EGT is blind to every fault. Calibrated thresholds of the
# models that work sit at 3-9 times their held-out RMS error (the demo's
# bundles): 15 times means the residuals are not a model's error but a
# missing one.
BLIND_EGT_FRACTION = 0.10
BLIND_RMSE_MULTIPLE = 15.0


def blind_variants(
    phase: PhaseDetection, egt_level: dict[str, float], same_data: bool = True
) -> dict[str, str]:
    """Per variant that cannot detect a plausible fault, why. ``same_data``:
    the thresholds come from the data whose held-out error the figures hold
    (else that comparison is not made)."""
    out: dict[str, str] = {}
    for v in phase.variants:
        for k, rm in enumerate(v.regimes):
            thr = v.threshold_K(k)
            level = egt_level.get(rm.regime.name)
            rmse = rm.figures.get("selection_rmse_K")
            if level is not None and thr > BLIND_EGT_FRACTION * level:
                out[v.variant] = (
                    f"its threshold in regime {rm.regime.name} ({thr:.3g} K) exceeds "
                    f"{BLIND_EGT_FRACTION:.0%} of the mean healthy EGT ({level:.4g} K), more than "
                    "any 10 % component fault changes EGT"
                )
            elif same_data and isinstance(rmse, float) and 0 < rmse * BLIND_RMSE_MULTIPLE < thr:
                out[v.variant] = (
                    f"its threshold in regime {rm.regime.name} ({thr:.3g} K) is "
                    f"{thr / rmse:.0f} times its held-out RMS error ({rmse:.3g} K; working "
                    f"models: 3-9 times): its healthy residuals are not a model's error"
                )
            if v.variant in out:
                break
    return out


def egt_levels(jobs: Sequence[Job], idx: Sequence[int]) -> dict[str, float]:
    """Per regime the mean healthy EGT."""
    return {jobs[i].regime.name: float(np.mean(jobs[i].rows.columns[EGT])) for i in idx}


def spans(jobs: Sequence[Job], idx: Sequence[int]) -> dict[str, float]:
    return {jobs[i].regime.name: egt_spread(jobs[i].rows.columns[EGT]) for i in idx}


# ---- retune (``jetfdi.retune``) ---------------------------------------------------------
def retune(
    ph: PhaseDetection,
    rows: SnapshotTable | None,
    cfg: RetuneConfig,
    budget: Budget,
    n_train: int,
    isolation: Any = None,
) -> tuple[PhaseDetection, list[ConstantMove], list[str]]:
    """The phase's formulas with their constants re-fitted on ``n_train``
    of the new healthy ``rows`` (unless kept), its scales and thresholds
    recalibrated on the rest (or on simulated flights)."""
    moves: list[ConstantMove] = []
    notes: list[str] = []
    window = cfg.window or ph.variants[0].window
    if rows is not None:
        rows, dups = without_duplicates(rows)
        if dups:
            notes.append(f"{ph.phase}: {dups} repeated healthy rows left out")
    if rows is not None and len(rows) == 0 and cfg.calibration == "data":
        notes.append(f"{ph.phase}: no healthy snapshots of this phase in --data: kept as it was")
        return ph, moves, notes
    current = ph
    cal_rows = rows
    if not cfg.keep_constants:
        assert rows is not None
        current, cal_rows, moved = _refit(ph, rows, n_train)
        moves.extend(moved)
    spans = None
    if cfg.calibration == "simulator":
        from jetfdi.simulation import healthy_residuals

        sets = healthy_residuals(
            current, cfg.engine, cfg.sensor_noise == "default", budget, cfg.flights, cfg.seed
        )
    else:
        assert cal_rows is not None
        det = PhaseDetector(current)
        sets = _sequences(det, cal_rows)
        spans = {}
        for box in det.boxes:
            egt = cal_rows.columns[EGT][box.mask_of(cal_rows.columns)]
            if len(egt) < MIN_SAMPLES:
                raise TrainingError(
                    f"{ph.phase} regime {box.name}: {len(egt)} healthy calibration rows in "
                    f"the new data; a threshold needs at least {MIN_SAMPLES}"
                )
            spans[box.name] = egt_spread(egt)
    new = calibrated_phase(current, sets, window, budget, None, spans)
    notes.extend(confidence_notes(new, budget))
    return new, moves, notes


def _sequences(det: PhaseDetector, rows: SnapshotTable) -> dict[str, list[tuple[Any, Any]]]:
    run = det.run(rows.columns)
    ok = run.status == Status.OK
    return {v: [(run.residual_K[j, ok], run.regime[ok])] for j, v in enumerate(det.variants)}


def _refit(
    ph: PhaseDetection, rows: SnapshotTable, n_train: int
) -> tuple[PhaseDetection, SnapshotTable, list[ConstantMove]]:
    """Constants re-fitted per regime on n_train spread rows; the other rows
    (every regime's) are returned to calibrate."""
    boxes = ph.regime_boxes()
    cal_mask = np.ones(len(rows), dtype=bool)
    fitted: dict[tuple[str, int], Any] = {}
    moves = []
    for k, box in enumerate(boxes):
        m = box.mask_of(rows.columns)
        idx = np.flatnonzero(m)
        if len(idx) < n_train + MIN_SAMPLES:
            raise TrainingError(
                f"{ph.phase} regime {box.name}: {len(idx)} healthy snapshots in the new data; "
                f"re-fitting needs {n_train + MIN_SAMPLES} ({n_train} to fit, {MIN_SAMPLES} to "
                "calibrate), or use --keep-constants"
            )
        for v in ph.variants:
            old = v.regimes[k].model
            sub = rows.select(m)
            pick = spread_rows(sub.matrix(old.inputs), n_train)
            cal_mask[idx[pick]] = False
            new = old.refit(sub.matrix(old.inputs)[pick], sub.columns[EGT][pick])
            fitted[(v.variant, k)] = new
            moves.append(ConstantMove(f"{ph.phase}.{v.variant}.{box.name}", old.params, new.params))
    variants = []
    for v in ph.variants:
        regs = tuple(
            RegimeModel(
                rm.regime,
                fitted[(v.variant, k)],
                rm.scale_K,
                rm.scale_fit,
                {"out_of_sample": f"retuned: constants re-fitted on {n_train} new rows"},
            )
            for k, rm in enumerate(v.regimes)
        )
        variants.append(VariantDetector(v.variant, v.window, v.threshold, v.threshold_fit, regs))
    return replace(ph, variants=tuple(variants)), rows.select(cal_mask), moves
