"""Evaluation of detection bundles (thesis 3.2.1.3-3.2.1.6, 3.2.2.2-3.2.2.4).

Two entry points:

* ``evaluate_files``: the bundle on the user's snapshot files, each file one
  sequence (flight order). Healthy rows give the modelling error; a file
  with faulty rows is a faulty sequence whose onset is its first faulty row.
* ``evaluate_simulated``: the thesis studies run on libengine in memory:
  modelling error over 15 validation sets (100 take-off / 65 cruise flights;
  constants re-fitted on 20 points of each, errors on the rest), the
  training-point-count study (Fig. 3.10), and detection on 100-snapshot
  sequences with the fault from snapshot 50, with and without sensor noise,
  for the GP models, for their combination (an alarm when either variant's
  statistic exceeds its threshold) and for an oracle (the simulator's healthy
  engine at the measured operating point, same noise and window).

Classification of a sequence (same rule for every detector): the statistic
is the mean of the last ``window`` residuals; a faulty sequence is a true
positive if the statistic exceeds the threshold at or after the onset
(latency = first such snapshot - onset, in flights), a false negative
otherwise; a healthy sequence is a false positive if it exceeds the
threshold anywhere. Alarms before the onset of a faulty sequence are counted
as ``early_alarms``.

Metrics: accuracy (tp+tn)/all, precision tp/(tp+fp), negative predictive
value tn/(tn+fn), TPR, FPR, TNR, FNR. The thesis's eq. 3.2.4 calls
tn/(tn+fn) "precision": that is the negative predictive value; we report
both under their standard names.

Thresholds: the largest |statistic| over healthy validation sets of the same
noise setting and window (the thesis's "maximum modelling error"), so a
bundle trained on noise-free data is judged on noisy data with a threshold
that knows the noise. The thesis used 15 sets; the maximum of 15 is itself
random and lands anywhere from about the 80th to the 99th percentile of a
healthy sequence's maximum (one draw gave a 19 % false-alarm rate per
sequence with noise, and about 6 % is typical without), which makes 95 %
accuracy unreachable whatever the model. Thresholds therefore come from 100
validation sets (expected false-alarm rate near 1 % per 100-flight
sequence); the thesis-protocol modelling-error table uses the first 15. With
several regimes, each residual is divided by its regime's validation max
|residual| before windowing, and the threshold is in those units (reported
per regime in K). Each regime's maximum is then taken over that regime's
flights only; a new flight beats the maximum of n earlier ones with
probability 1/(n+1), so with 8 regimes and the same 100 sets the
false-alarm rate per sequence rose from 1 % to 15 % (measured). A phase with
k regimes therefore gets k x 100 validation sets. The bundle's own
threshold is reported too.

Minimum detectable fault at an accuracy level: the smallest severity on the
grid whose accuracy reaches the level, found by bisection; every severity
uses the same operating points and noise (common random numbers), so
accuracy grows with severity and bisection is sound.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi.detection import VARIANTS, Regime, moving_mean, spread_rows
from jetfdi.model import ExplicitModel
from jetfdi.parallel import run_all
from jetfdi.snapshots import CONDITION_COLUMNS, EGT, FAULTS, SENSOR_COLUMNS, SnapshotTable

Array = npt.NDArray[np.float64]
SEVERITY_GRID = (
    0.1,
    0.2,
    0.3,
    0.4,
    0.5,
    0.6,
    0.8,
    1.0,
    1.25,
    1.5,
    2.0,
    2.5,
    3.0,
    4.0,
    5.0,
    6.0,
    7.0,
    8.0,
    9.0,
    10.0,
)
EGT_INDEX = SENSOR_COLUMNS.index(EGT)


# ---- detectors ---------------------------------------------------------------
@dataclass(frozen=True)
class GPDetector:
    """The bundle's models of one phase and variant, with their regimes."""

    name: str
    regimes: tuple[Regime, ...]
    models: tuple[ExplicitModel, ...]
    bundle_thresholds: tuple[float, ...]
    # Residuals are divided by their regime's scale before windowing, so one
    # threshold serves a sequence whose flights move between regimes (the
    # scales are the regimes' validation max |residual|; 1 for one regime).
    scales: tuple[float, ...] | None = None

    @classmethod
    def from_bundle(cls, bundle: dict[str, Any], phase: str, variant: str) -> GPDetector | None:
        es = [
            e
            for e in bundle["detection"]["models"]
            if e["phase"] == phase and e["variant"] == variant
        ]
        if not es:
            return None
        return cls(
            variant,
            tuple(Regime.from_dict(e["regime"]) for e in es),
            tuple(ExplicitModel.from_dict(e["model"]) for e in es),
            tuple(float(e["threshold_K"]) for e in es),
        )

    def residual(self, cols: dict[str, Array]) -> Array:
        """Measured EGT minus model EGT, row by row (each row's own regime)."""
        n = len(cols[EGT])
        r = np.full(n, np.nan)
        for reg, m in zip(self.regimes, self.models, strict=True):
            mask = reg.mask_of(cols)
            if mask.any():
                X = np.column_stack([cols[c][mask] for c in m.inputs])
                r[mask] = cols[EGT][mask] - m.predict(X)
        return r

    def regime_of(self, cols: dict[str, Array]) -> npt.NDArray[np.intp]:
        n = len(cols[EGT])
        out = np.zeros(n, dtype=np.intp)
        for k, reg in enumerate(self.regimes):
            out[reg.mask_of(cols)] = k
        return out

    def statistic_input(self, cols: dict[str, Array], r: Array | None = None) -> Array:
        """The residual (``r`` if already computed) in threshold units of its
        regime (K when scales is None)."""
        r = self.residual(cols) if r is None else r
        if self.scales is None:
            return r
        out: Array = r / np.asarray(self.scales)[self.regime_of(cols)]
        return out


@dataclass(frozen=True)
class CombinedDetector:
    """Both variants of a phase at once: an alarm when either one's windowed
    statistic exceeds its own threshold. Each variant is blind where the
    other is not (the external model misses LC_flow; the internal one is
    weaker on LT_eff with noise, because its inputs carry noise and mask part
    of that fault), and two formulas cost little onboard. The statistic is
    the larger of the two in units of their thresholds, so its threshold is 1
    by construction; its false-alarm rate is at most the sum of the parts'."""

    parts: tuple[GPDetector, ...]
    thresholds: tuple[float, ...]
    name: str = "combined"

    def statistic(self, cols: dict[str, Array], window: int) -> Array:
        out: Array | None = None
        for det, thr in zip(self.parts, self.thresholds, strict=True):
            s = np.abs(moving_mean(det.statistic_input(cols), window)) / thr
            out = s if out is None else np.maximum(out, s)  # NaN propagates: an alarm
        assert out is not None
        return out


Detector = GPDetector | CombinedDetector | str  # str: "oracle"


def columns_of(conds: Array, measured: Array) -> dict[str, Array]:
    cols = {c: conds[:, i] for i, c in enumerate(CONDITION_COLUMNS)}
    cols.update({c: measured[:, i] for i, c in enumerate(SENSOR_COLUMNS)})
    return cols


# ---- metrics -------------------------------------------------------------------
@dataclass
class Outcome:
    """Classification of a set of sequences by one detector."""

    tp: int = 0
    fn: int = 0
    fp: int = 0
    tn: int = 0
    early_alarms: int = 0
    latencies: list[int] = field(default_factory=list)

    def count(self, faulty: bool, alarm: bool, latency: int | None, early: bool) -> None:
        """Add one sequence: faulty ones are tp/fn (latency of a tp kept), healthy fp/tn."""
        if not faulty:
            self.fp += int(alarm)
            self.tn += int(not alarm)
        elif alarm:
            self.tp += 1
            self.latencies.append(int(latency or 0))
        else:
            self.fn += 1
        self.early_alarms += int(early)

    def metrics(self) -> dict[str, Any]:
        tp, fn, fp, tn = self.tp, self.fn, self.fp, self.tn

        def ratio(a: int, b: int) -> float | None:
            return a / b if b else None

        lat = self.latencies
        return {
            "confusion": {"tp": tp, "fn": fn, "fp": fp, "tn": tn},
            "accuracy": ratio(tp + tn, tp + tn + fp + fn),
            "precision": ratio(tp, tp + fp),
            "npv": ratio(tn, tn + fn),
            "tpr": ratio(tp, tp + fn),
            "fpr": ratio(fp, fp + tn),
            "tnr": ratio(tn, tn + fp),
            "fnr": ratio(fn, tp + fn),
            "early_alarms": self.early_alarms,
            "latency_mean": float(np.mean(lat)) if lat else None,
            "latency_median": float(np.median(lat)) if lat else None,
            "latency_max": int(max(lat)) if lat else None,
        }


def classify(
    r: Array, threshold: float, window: int, onset: int | None
) -> tuple[bool, int | None, bool]:
    """(alarm at/after onset, latency, alarm before onset) for one sequence of
    residuals; healthy sequences have onset None and 'alarm' means anywhere."""
    return classify_statistic(moving_mean(r, window), threshold, window, onset)


def classify_statistic(
    stat: Array, threshold: float, window: int, onset: int | None
) -> tuple[bool, int | None, bool]:
    """``classify`` on a windowed statistic (of ``moving_mean``'s alignment)."""
    # stat[j] covers rows j .. j+window-1: it belongs to row j+window-1
    idx = np.nonzero(~(np.abs(stat) <= threshold))[0] + (window - 1)  # NaN counts as alarm
    if onset is None:
        return bool(idx.size), None, False
    after = idx[idx >= onset]
    early = bool((idx < onset).any())
    if after.size:
        return True, int(after[0] - onset), early
    return False, None, early


THRESHOLD_FLOOR_K = 1e-6  # a noise-free oracle's residual is 0 up to solver tolerance


def threshold_from(residual_sets: Sequence[Array], window: int) -> float:
    return threshold_of([moving_mean(r, window) for r in residual_sets])


def threshold_of(statistic_sets: Sequence[Array]) -> float:
    worst = max(float(np.max(np.abs(s))) for s in statistic_sets)
    return max(worst, THRESHOLD_FLOOR_K)


# ---- simulated studies ---------------------------------------------------------------
@dataclass(frozen=True)
class SimConfig:
    phases: tuple[str, ...] = ("takeoff", "cruise")
    noises: tuple[bool, ...] = (False, True)
    sequences: int = 200  # healthy and faulty sequences per cell (large protocol)
    thesis_faulty: int = 10  # thesis protocol: 10 faulty + 5 healthy = 15 sequences
    thesis_healthy: int = 5
    length: int = 100
    onset: int = 50
    levels: tuple[float, ...] = (0.70, 0.95)
    windows: dict[bool, int] = field(default_factory=lambda: {False: 1, True: 10})
    n_sets: int = 15  # validation sets of the thesis protocol (modelling error)
    threshold_sets: int = 100  # validation sets the thresholds come from: see "Thresholds"
    refit_rows: int = 20
    set_size: dict[str, int] = field(default_factory=lambda: {"takeoff": 100, "cruise": 65})
    training_counts: tuple[int, ...] = (3, 5, 8, 10, 15, 20, 30, 45)
    grid: tuple[float, ...] = SEVERITY_GRID
    seed: int = 1000
    faults: tuple[str, ...] = FAULTS[1:]
    oracle: bool = True
    scheduler: str | None = None


def _seed(*parts: int) -> int:
    return int(np.random.SeedSequence(list(parts)).generate_state(1)[0])


def _phase_index(phase: str) -> int:
    return ("takeoff", "cruise").index(phase)


def _sequences(
    eng: Any,
    phase: str,
    n: int,
    length: int,
    noise: bool,
    fault: str,
    severity: float,
    onset: int,
    seed_parts: tuple[int, ...],
) -> list[Any]:
    out = []
    for k in range(n):
        s = _seed(*seed_parts, k)
        if fault == "none":
            out.append(eng.generate(phase, length, seed=s, noise=noise))
        else:
            out.append(
                eng.generate(
                    phase,
                    length,
                    seed=s,
                    fault=fault,
                    severity_pct=severity,
                    noise=noise,
                    onset=onset,
                )
            )
    return out


def _statistic(det: Detector, eng: Any, batch: Any, window: int) -> Array:
    """The windowed detection statistic of one sequence."""
    if isinstance(det, CombinedDetector):
        return det.statistic(columns_of(batch.conditions, batch.measured), window)
    return moving_mean(_residuals(det, eng, batch), window)


def _residuals(det: GPDetector | str, eng: Any, batch: Any) -> Array:
    cols = columns_of(batch.conditions, batch.measured)
    if isinstance(det, GPDetector):
        return det.statistic_input(cols)
    # the oracle: the healthy engine at the measured operating point
    cond = np.column_stack([batch.conditions, batch.measured[:, 0]])
    healthy, status = eng.solve_many(cond)
    r: Array = batch.measured[:, EGT_INDEX] - healthy[:, EGT_INDEX]
    r[status != 0] = np.nan
    return r


def _detectors(
    bundle: dict[str, Any],
    phase: str,
    oracle: bool,
    scales: dict[str, tuple[float, ...] | None] | None = None,
    thresholds: dict[str, float] | None = None,
) -> list[Detector]:
    """The phase's GP detectors, then (given the variants' thresholds) their
    combination, then the oracle."""
    gp = []
    for v in VARIANTS:
        d = GPDetector.from_bundle(bundle, phase, v)
        if d is not None:
            if scales is not None and scales.get(v) is not None:
                d = dataclasses.replace(d, scales=scales[v])
            gp.append(d)
    dets: list[Detector] = list(gp)
    if thresholds is not None and len(gp) > 1:
        dets.append(CombinedDetector(tuple(gp), tuple(thresholds[d.name] for d in gp)))
    if oracle:
        dets.append("oracle")
    return dets


def _name(det: Detector) -> str:
    return det if isinstance(det, str) else det.name


def healthy_stage(
    bundle: dict[str, Any], phase: str, noise: bool, cfg: SimConfig
) -> dict[str, Any]:
    """Validation sets (thresholds, modelling error, training count) and the
    healthy sequences' outcomes, for one phase and noise setting."""
    from jetfdi.engine import Engine

    eng = Engine()
    window = cfg.windows[noise]
    size = cfg.set_size[phase]
    pi = _phase_index(phase)
    # as many validation flights per regime as a one-regime phase has in all
    # (see "Thresholds"): the threshold is a maximum, and a maximum over fewer
    # flights is exceeded more often
    n_regimes = max(
        (len(d.regimes) for d in _detectors(bundle, phase, False) if isinstance(d, GPDetector)),
        default=1,
    )
    sets = [
        eng.generate(phase, size, seed=_seed(cfg.seed, 1, pi, int(noise), k), noise=noise)
        for k in range(cfg.threshold_sets * n_regimes)
    ]
    healthy = _sequences(
        eng,
        phase,
        cfg.sequences,
        cfg.length,
        noise,
        "none",
        0.0,
        cfg.onset,
        (cfg.seed, 2, pi, int(noise)),
    )
    out: dict[str, Any] = {"window": window, "validation_sets": len(sets), "detectors": {}}
    gp_dets: list[GPDetector] = []
    for det in _detectors(bundle, phase, cfg.oracle):
        assert not isinstance(det, CombinedDetector)  # no thresholds yet: built below
        name = _name(det)
        raw = [_residuals(det, eng, s) for s in sets]  # K: no scales yet
        res_sets = raw
        if isinstance(det, GPDetector) and len(det.regimes) > 1:
            kk = [det.regime_of(columns_of(s.conditions, s.measured)) for s in sets]
            r_all, k_all = np.concatenate(raw), np.concatenate(kk)
            scales = tuple(
                max(
                    float(np.nanmax(np.abs(r_all[k_all == k]))) if (k_all == k).any() else 1.0,
                    THRESHOLD_FLOOR_K,
                )
                for k in range(len(det.regimes))
            )
            det = dataclasses.replace(det, scales=scales)
            res_sets = [r / np.asarray(scales)[k] for r, k in zip(raw, kk, strict=True)]
        thr = threshold_from(res_sets, window)
        d: dict[str, Any] = {"threshold_K": thr}
        if isinstance(det, GPDetector) and det.scales is not None:
            d["threshold_K"] = None  # per regime, below; the statistic is in units of them
            d["threshold_scaled"] = thr
            d["regime_scales_K"] = list(det.scales)
            d["regime_thresholds_K"] = {
                reg.name: thr * s for reg, s in zip(det.regimes, det.scales, strict=True)
            }
        allr = np.concatenate(raw)
        d["validation"] = {
            "max_abs_residual_K": float(np.nanmax(np.abs(allr))),
            "rmse_K": float(np.sqrt(np.nanmean(allr**2))),
        }
        if isinstance(det, GPDetector):
            d["bundle_threshold_K"] = max(det.bundle_thresholds)
            d["thesis_protocol"] = _thesis_protocol(det, sets[: cfg.n_sets], cfg.refit_rows)
            if not noise:
                d["training_count"] = _training_count(det, sets, cfg.training_counts)
        flags = [classify(_residuals(det, eng, h), thr, window, None)[0] for h in healthy]
        d["healthy_alarms"] = flags
        d["_threshold"] = thr
        out["detectors"][name] = d
        if isinstance(det, GPDetector):
            gp_dets.append(det)
    if len(gp_dets) > 1:
        both = CombinedDetector(
            tuple(gp_dets), tuple(out["detectors"][g.name]["_threshold"] for g in gp_dets)
        )
        thr = threshold_of([_statistic(both, eng, s, window) for s in sets])
        out["detectors"][both.name] = {
            "combines": [g.name for g in gp_dets],
            "threshold_K": None,  # each part's own; the statistic is in units of them
            "threshold_scaled": thr,
            "healthy_alarms": [
                classify_statistic(_statistic(both, eng, h, window), thr, window, None)[0]
                for h in healthy
            ],
            "_threshold": thr,
        }
    return out


def _thesis_protocol(det: GPDetector, sets: Sequence[Any], refit_rows: int) -> dict[str, Any]:
    """Constants re-fitted on 20 spread points of each set, errors on the rest
    (single-regime models only: a regime split has too few points per set)."""
    if len(det.models) != 1:
        return {"skipped": "regime split: per-regime sets too small for the thesis refit"}
    m = det.models[0]
    rows = []
    for s in sets:
        cols = columns_of(s.conditions, s.measured)
        X = np.column_stack([cols[c] for c in m.inputs])
        y = cols[EGT]
        fit = np.zeros(len(y), dtype=bool)
        fit[spread_rows(X, refit_rows)] = True
        fitted = m.refit(X[fit], y[fit])
        e = fitted.predict(X[~fit]) - y[~fit]
        rows.append({"mse": float(np.mean(e**2)), "max_error_K": float(np.max(np.abs(e)))})
    return {"sets": rows, "max_error_K": max(r["max_error_K"] for r in rows)}


def _training_count(
    det: GPDetector, sets: Sequence[Any], counts: Sequence[int]
) -> list[dict[str, Any]]:
    if len(det.models) != 1:
        return []
    m = det.models[0]
    out = []
    for n in counts:
        errs = []
        for s in sets:
            cols = columns_of(s.conditions, s.measured)
            X = np.column_stack([cols[c] for c in m.inputs])
            y = cols[EGT]
            if n >= len(y):
                continue
            fit = np.zeros(len(y), dtype=bool)
            fit[spread_rows(X, n)] = True
            fitted = m.refit(X[fit], y[fit], iterations=1000)
            errs.append(float(np.mean(np.abs(fitted.predict(X[~fit]) - y[~fit]))))
        if errs:
            out.append(
                {
                    "n": n,
                    "mean_abs_error_K": float(np.mean(errs)),
                    "max_mean_abs_error_K": float(np.max(errs)),
                }
            )
    return out


def fault_stage(
    bundle: dict[str, Any],
    phase: str,
    noise: bool,
    fault: str,
    cfg: SimConfig,
    thresholds: dict[str, float],
    healthy_alarms: dict[str, list[bool]],
    scales: dict[str, tuple[float, ...] | None] | None = None,
) -> dict[str, Any]:
    """Minimum detectable severity of one fault for every detector and level,
    in the large and the thesis protocol."""
    from jetfdi.engine import Engine

    eng = Engine()
    window = cfg.windows[noise]
    pi, fi = _phase_index(phase), FAULTS.index(fault)
    dets = _detectors(bundle, phase, cfg.oracle, scales, thresholds)
    cache: dict[int, dict[str, list[tuple[bool, int | None, bool]]]] = {}

    def at(level_index: int) -> dict[str, list[tuple[bool, int | None, bool]]]:
        if level_index not in cache:
            sev = cfg.grid[level_index]
            seqs = _sequences(
                eng,
                phase,
                cfg.sequences,
                cfg.length,
                noise,
                fault,
                sev,
                cfg.onset,
                (cfg.seed, 3, pi, int(noise), fi),
            )
            cache[level_index] = {
                _name(d): [
                    classify_statistic(
                        _statistic(d, eng, s, window), thresholds[_name(d)], window, cfg.onset
                    )
                    for s in seqs
                ]
                for d in dets
            }
        return cache[level_index]

    def outcome(name: str, level_index: int, n_faulty: int, n_healthy: int) -> Outcome:
        o = Outcome()
        for hit, lat, early in at(level_index)[name][:n_faulty]:
            o.count(True, hit, lat, early)
        for alarm in healthy_alarms[name][:n_healthy]:
            o.count(False, alarm, None, False)
        return o

    result: dict[str, Any] = {}
    protocols = {
        "large": (cfg.sequences, cfg.sequences),
        "thesis": (cfg.thesis_faulty, cfg.thesis_healthy),
    }
    for d in dets:
        name = _name(d)
        result[name] = {}
        for proto, (nf, nh) in protocols.items():
            result[name][proto] = {}
            for level in cfg.levels:

                def acc(i: int, name: str = name, nf: int = nf, nh: int = nh) -> float:
                    return outcome(name, i, nf, nh).metrics()["accuracy"] or 0.0

                lo, hi = 0, len(cfg.grid) - 1
                if acc(hi) < level:
                    result[name][proto][f"{level:.2f}"] = {
                        "min_detectable_pct": None,
                        "note": f"not detectable up to {cfg.grid[hi]:g} %",
                        **outcome(name, hi, nf, nh).metrics(),
                    }
                    continue
                while lo < hi:  # smallest index with acc >= level
                    mid = (lo + hi) // 2
                    if acc(mid) >= level:
                        hi = mid
                    else:
                        lo = mid + 1
                result[name][proto][f"{level:.2f}"] = {
                    "min_detectable_pct": cfg.grid[lo],
                    **outcome(name, lo, nf, nh).metrics(),
                }
    return result


def evaluate_simulated(bundle: dict[str, Any], cfg: SimConfig) -> dict[str, Any]:
    phases = [p for p in cfg.phases if any(e["phase"] == p for e in bundle["detection"]["models"])]
    stage1 = run_all(
        healthy_stage,
        [(bundle, p, n, cfg) for p in phases for n in cfg.noises],
        cfg.scheduler,
        label="validation",
    )
    keyed = {
        (p, n): r
        for (p, n), r in zip([(p, n) for p in phases for n in cfg.noises], stage1, strict=True)
    }
    tasks = []
    for (p, n), r in keyed.items():
        thr = {k: v["_threshold"] for k, v in r["detectors"].items()}
        alarms = {k: v["healthy_alarms"] for k, v in r["detectors"].items()}
        scales = {
            k: tuple(v["regime_scales_K"]) if "regime_scales_K" in v else None
            for k, v in r["detectors"].items()
        }
        for f in cfg.faults:
            tasks.append((bundle, p, n, f, cfg, thr, alarms, scales))
    stage2 = run_all(fault_stage, tasks, cfg.scheduler, label="fault sequences")
    report: dict[str, Any] = {"config": _config_dict(cfg), "phases": {}}
    for (bundle_, p, n, f, *_), res in zip(tasks, stage2, strict=True):
        del bundle_
        noise_key = "noise_default" if n else "noise_none"
        ph = report["phases"].setdefault(p, {})
        cell = ph.setdefault(
            noise_key,
            {
                "window": keyed[(p, n)]["window"],
                "validation_sets": keyed[(p, n)]["validation_sets"],
                "detectors": {},
                "faults": {},
            },
        )
        if not cell["detectors"]:
            for name, d in keyed[(p, n)]["detectors"].items():
                d = dict(d)
                flags = d.pop("healthy_alarms")
                d.pop("_threshold")
                d["healthy_false_alarm_rate"] = sum(flags) / len(flags) if flags else None
                cell["detectors"][name] = d
        cell["faults"][f] = res
    for ph in report["phases"].values():
        for cell in ph.values():
            cell["oracle_ratio"] = _oracle_ratio(cell)
    return report


def _oracle_ratio(cell: dict[str, Any]) -> dict[str, Any]:
    """Our minimum detectable fault / the oracle's, per detector, fault and level."""
    out: dict[str, Any] = {}
    for f, res in cell["faults"].items():
        if "oracle" not in res:
            continue
        for name, protos in res.items():
            if name == "oracle":
                continue
            for level, r in protos["large"].items():
                ours = r["min_detectable_pct"]
                ref = res["oracle"]["large"][level]["min_detectable_pct"]
                ratio = ours / ref if ours is not None and ref else None
                out.setdefault(name, {}).setdefault(level, {})[f] = ratio
    return out


def _config_dict(cfg: SimConfig) -> dict[str, Any]:
    d = {k: getattr(cfg, k) for k in cfg.__dataclass_fields__ if k not in ("scheduler",)}
    d["windows"] = {("noise_default" if k else "noise_none"): v for k, v in cfg.windows.items()}
    d["noises"] = ["noise_default" if n else "noise_none" for n in cfg.noises]
    return d


# ---- user files ----------------------------------------------------------------------
def evaluate_files(
    bundle: dict[str, Any], tables: Sequence[tuple[str, SnapshotTable]], window: int | None = None
) -> dict[str, Any]:
    """Each (name, table) is one sequence; thresholds are the bundle's, each
    regime's own: residuals are divided by their regime's threshold, so the
    statistic's threshold is 1 (with one regime that is the threshold in K)."""
    out: dict[str, Any] = {"sequences": len(tables), "detectors": {}}
    models = bundle["detection"]["models"]
    for phase in sorted({e["phase"] for e in models}):
        windows = {e["variant"]: int(e["window"]) for e in models if e["phase"] == phase}
        gp: list[GPDetector] = []
        for variant in VARIANTS:
            found = GPDetector.from_bundle(bundle, phase, variant)
            if found is not None:
                gp.append(dataclasses.replace(found, scales=found.bundle_thresholds))
        dets: list[GPDetector | CombinedDetector] = list(gp)
        if len(gp) > 1:
            dets.append(CombinedDetector(tuple(gp), tuple(1.0 for _ in gp)))
        for det in dets:
            w = window or max(
                windows[p.name] for p in (det.parts if isinstance(det, CombinedDetector) else [det])
            )
            o = Outcome()
            healthy_r: list[Array] = []
            per_file = []
            for name, t in tables:
                t = t.of_phase(phase)
                if len(t) == 0:
                    continue
                cols = t.columns | {EGT: t.columns[EGT]}
                faulty = t.fault != "none"
                onset = int(np.argmax(faulty)) if faulty.any() else None
                if isinstance(det, CombinedDetector):
                    stat = det.statistic(cols, w)
                else:
                    r = det.residual(cols)
                    healthy_r.append(r[:onset] if onset is not None else r)
                    stat = moving_mean(det.statistic_input(cols, r), w)
                hit, lat, early = classify_statistic(stat, 1.0, w, onset)
                o.count(onset is not None, hit, lat, early)
                per_file.append(
                    {
                        "file": name,
                        "rows": len(t),
                        "faulty": onset is not None,
                        "onset_row": onset,
                        "alarm": hit,
                        "latency": lat,
                    }
                )
            if not per_file:
                continue
            d: dict[str, Any] = {"window": w, **o.metrics(), "files": per_file}
            if isinstance(det, CombinedDetector):
                d["combines"] = [p.name for p in det.parts]
                d["threshold_K"] = None
            else:
                hr = np.concatenate(healthy_r) if healthy_r else np.array([])
                d["threshold_K"] = det.bundle_thresholds[0] if len(det.regimes) == 1 else None
                d["regime_thresholds_K"] = {
                    reg.name: t for reg, t in zip(det.regimes, det.bundle_thresholds, strict=True)
                }
                d["healthy_rows"] = int(hr.size)
                d["max_abs_residual_K"] = float(np.nanmax(np.abs(hr))) if hr.size else None
                d["rmse_K"] = float(np.sqrt(np.nanmean(hr**2))) if hr.size else None
            out["detectors"][f"{phase}.{det.name}"] = d
    return out
