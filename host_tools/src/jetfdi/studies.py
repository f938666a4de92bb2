"""The thesis studies on the built-in simulator (thesis 3.2.1.3-3.2.1.6,
3.2.2.2-3.2.2.4), run on the bundle as it ships: every detection figure
comes from ``detector.PhaseDetector`` with the bundle's own scales,
thresholds and window. Nothing here sets a threshold for a GP model.

Per phase, with the sensor noise the bundle was calibrated for (or the one
asked for, with a warning when they differ):

* modelling error: the thesis protocol (15 fresh validation sets of 100
  take-off / 65 cruise flights, constants re-fitted on 20 spread points of
  each, errors on the rest; single-regime models) and the deployed models'
  errors per regime, plus the training-point count study (Fig. 3.10);
* healthy false alarms: ``healthy_sequences`` healthy 100-flight sequences; the
  measured rate per sequence for each variant and for the phase's rule
  (``combined``), and per regime the measured per-flight exceedance rate,
  each beside the rate the bundle expects, with a 95 % upper bound;
* minimum detectable fault: per fault, the smallest severity on the grid at
  which accuracy over ``sequences`` faulty plus the healthy sequences reaches
  each level (bisection; every severity uses the same operating points and
  noise, so accuracy grows with severity), fault from flight ``onset``; and
  the thesis's small protocol (10 faulty + 5 healthy sequences);
* the oracle: the simulator's own healthy engine at the measured operating
  point, same noise and window, its threshold calibrated by the same
  ``calibration`` code for the same budget (as one detector, it gets the
  whole budget; the bundle's variants split it).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import calibration, seeds
from jetfdi.bundle import Bundle, DetectionPart
from jetfdi.detector import COMBINED, PhaseDetector, Status
from jetfdi.metrics import (
    Outcome,
    RegimeCounter,
    RegimeRate,
    Verdict,
    delays,
    expected_rate,
    judge,
    run_verdicts,
)
from jetfdi.oracles import Oracle, SensorOracle, calibrate_oracle, healthy_twin
from jetfdi.parallel import run_all
from jetfdi.simulation import columns_of, seed_of
from jetfdi.snapshots import EGT, FAULTS, PHASES
from jetfdi.thesis_protocol import refit_errors, thesis_protocol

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
ORACLE = "oracle"  # the healthy simulator twin, watching EGT
ORACLE_ALL = "oracle_all_sensors"  # the same twin watching every sensor


@dataclass(frozen=True)
class SimConfig:
    phases: tuple[str, ...] = PHASES
    noise: bool = False
    engine: str = "reference"
    sequences: int = 200  # healthy and faulty sequences per cell (large protocol)
    # healthy sequences for the false-alarm rates (the first `sequences` of
    # them also enter the accuracies): a per-flight rate of 5e-5 needs
    # tens of thousands of flights per regime to be seen at all
    healthy_sequences: int = 5000
    thesis_faulty: int = 10  # thesis protocol: 10 faulty + 5 healthy = 15 sequences
    thesis_healthy: int = 5
    length: int = 100
    onset: int = 50
    levels: tuple[float, ...] = (0.70, 0.95)
    n_sets: int = 15
    refit_rows: int = 20
    set_size: dict[str, int] = field(default_factory=lambda: {"takeoff": 100, "cruise": 65})
    training_counts: tuple[int, ...] = (3, 5, 8, 10, 15, 20, 30, 45)
    grid: tuple[float, ...] = SEVERITY_GRID
    seed: int = 1000
    faults: tuple[str, ...] = FAULTS[1:]
    oracle: bool = True
    oracle_flights: int | None = None
    scheduler: str | None = None


# ---- sequences --------------------------------------------------------------------------
def _sequences(
    eng: Any,
    phase: str,
    n: int,
    cfg: SimConfig,
    fault: str,
    severity: float,
    parts: tuple[int, ...],
) -> list[Any]:
    out = []
    for k in range(n):
        s = seed_of(*parts, k)
        if fault == "none":
            out.append(eng.generate(phase, cfg.length, seed=s, noise=cfg.noise))
        else:
            out.append(
                eng.generate(
                    phase,
                    cfg.length,
                    seed=s,
                    fault=fault,
                    severity_pct=severity,
                    noise=cfg.noise,
                    onset=cfg.onset,
                )
            )
    return out


def _verdicts(
    det: PhaseDetector,
    oracles: tuple[Oracle, SensorOracle] | None,
    eng: Any,
    batch: Any,
    onset: int | None,
) -> dict[str, Verdict]:
    out = run_verdicts(det.run(columns_of(batch)), onset)
    if oracles is not None:
        healthy, ok = healthy_twin(eng, batch)
        egt, every = oracles
        for name, (stat, alarms) in (
            (ORACLE, egt.decisions(batch, healthy, ok)),
            (ORACLE_ALL, every.decisions(batch, healthy, ok)),
        ):
            out[name] = judge(alarms, onset, np.isfinite(stat))
    return out


# ---- healthy stage ------------------------------------------------------------------------
def healthy_stage(bundle: Bundle, phase_name: str, cfg: SimConfig) -> dict[str, Any]:
    from jetfdi.engine import Engine

    eng = Engine(cfg.engine)
    phase = bundle.phase(phase_name)
    assert phase is not None
    det = PhaseDetector(phase)
    budget = bundle.calibration.budget
    pi = PHASES.index(phase_name)
    window = det.windows[0]
    report: dict[str, Any] = {"window": window, "detectors": {}}
    oracle: tuple[Oracle, SensorOracle] | None = None
    if cfg.oracle:
        o, so, report["oracle_calibration"] = calibrate_oracle(
            eng, phase_name, cfg.noise, window, budget, cfg
        )
        oracle = (o, so)
    # validation sets: modelling error as the thesis measured it, and as deployed
    size = cfg.set_size.get(phase_name, 100)
    sets = [
        eng.generate(
            phase_name,
            size,
            seed=seed_of(cfg.seed, seeds.STUDY_VALIDATION_SETS, pi, int(cfg.noise), k),
            noise=cfg.noise,
        )
        for k in range(cfg.n_sets)
    ]
    # the EGT formulas' modelling error (residual_vector reports its own in the bundle)
    modelling = (
        _modelling(phase, det, sets, cfg)
        if phase.egt_variants()
        else {"variants": {}, "regimes": {}}
    )
    # healthy sequences
    healthy = _sequences(
        eng,
        phase_name,
        max(cfg.healthy_sequences, cfg.sequences),
        cfg,
        "none",
        0.0,
        (cfg.seed, seeds.STUDY_HEALTHY, pi, int(cfg.noise)),
    )
    names = [*det.variants, *([COMBINED] if len(det.variants) > 1 else [])]
    flags: dict[str, list[bool]] = {
        n: [] for n in [*names, *([ORACLE, ORACLE_ALL] if oracle else [])]
    }
    unjudged: dict[str, int] = {}
    counter = RegimeCounter(len(det.variants), len(det.boxes))
    statuses: dict[str, int] = {}
    for h in healthy:
        run = det.run(columns_of(h))
        for s in Status:
            statuses[s.name.lower()] = statuses.get(s.name.lower(), 0) + int(
                (run.status == s).sum()
            )
        counter.add(run)
        for name, verdict in _verdicts(det, oracle, eng, h, None).items():
            if verdict.judged:
                flags.setdefault(name, []).append(verdict.alarm)
            else:
                unjudged[name] = unjudged.get(name, 0) + 1
    share = budget.per_sequence / len(det.variants)
    for name, fl in flags.items():
        n_alarm = int(sum(fl))
        d: dict[str, Any] = {
            "healthy_sequences": len(fl),
            "unjudged_sequences": unjudged.get(name, 0),
            "false_alarms": n_alarm,
            "false_alarm_rate": n_alarm / len(fl) if fl else None,
            "false_alarm_upper95": calibration.rate_upper(n_alarm, len(fl)) if fl else None,
            "budget": budget.per_sequence
            if name in (COMBINED, ORACLE, ORACLE_ALL) or len(det.variants) == 1
            else share,
        }
        if name in det.variants and not phase.egt_variants():
            d["threshold"] = det.thresholds[det.variants.index(name)]
        elif name in det.variants:
            j = det.variants.index(name)
            vd = phase.egt_variants()[j]
            d["threshold"] = vd.threshold
            d["regimes"] = {
                rm.regime.name: {
                    **RegimeRate.of(
                        vd.threshold_K(k),
                        int(counter.statistics[j, k]),
                        int(counter.exceedances[j, k]),
                        expected_rate(vd, k),
                    ).to_json(),
                    "scale_method": rm.scale_fit.method,
                    "calibration_samples": rm.scale_fit.samples,
                    **modelling["regimes"].get((name, rm.regime.name), {}),
                }
                for k, rm in enumerate(vd.regimes)
            }
            d.update(modelling["variants"].get(name, {}))
        report["detectors"][name] = d
    report["statuses"] = {k: v for k, v in statuses.items() if v}
    report["_flags"] = flags
    report["_oracle"] = [asdict(o) for o in oracle] if oracle is not None else None
    return report


def _modelling(
    phase: DetectionPart, det: PhaseDetector, sets: list[Any], cfg: SimConfig
) -> dict[str, Any]:
    out: dict[str, Any] = {"variants": {}, "regimes": {}}
    runs = [det.run(columns_of(s)) for s in sets]
    for j, v in enumerate(phase.egt_variants()):
        r = np.concatenate([run.residual_K[j] for run in runs])
        k = np.concatenate([run.regime for run in runs])
        for kk, rm in enumerate(v.regimes):
            rk = r[k == kk]
            if rk.size:
                out["regimes"][(v.variant, rm.regime.name)] = {
                    "validation_rows": int(rk.size),
                    "validation_max_abs_K": float(np.max(np.abs(rk))),
                    "validation_rmse_K": float(np.sqrt(np.mean(rk**2))),
                }
        vd: dict[str, Any] = {}
        if len(v.regimes) == 1:
            m = v.regimes[0].model
            vd["thesis_protocol"] = thesis_protocol(m, [_xy(m, s) for s in sets], cfg.refit_rows)
            if not cfg.noise:
                vd["training_count"] = _training_count(m, sets, cfg.training_counts)
        else:
            vd["thesis_protocol"] = {
                "skipped": "regime split: per-regime sets too small for the thesis refit"
            }
        out["variants"][v.variant] = vd
    return out


def _xy(m: Any, s: Any) -> tuple[Array, Array]:
    cols = columns_of(s)
    return np.column_stack([cols[c] for c in m.inputs]), cols[EGT]


def _training_count(m: Any, sets: list[Any], counts: tuple[int, ...]) -> list[dict[str, Any]]:
    out = []
    for n in counts:
        errs = []
        for s in sets:
            X, y = _xy(m, s)
            if n >= len(y):
                continue
            errs.append(float(np.mean(np.abs(refit_errors(m, X, y, n, iterations=1000)))))
        if errs:
            out.append(
                {
                    "n": n,
                    "mean_abs_error_K": float(np.mean(errs)),
                    "max_mean_abs_error_K": float(np.max(errs)),
                }
            )
    return out


# ---- fault stage ---------------------------------------------------------------------------
def fault_stage(
    bundle: Bundle,
    phase_name: str,
    fault: str,
    cfg: SimConfig,
    flags: dict[str, list[bool]],
    oracle: list[dict[str, Any]] | None,
) -> dict[str, Any]:
    from jetfdi.engine import Engine

    eng = Engine(cfg.engine)
    phase = bundle.phase(phase_name)
    assert phase is not None
    det = PhaseDetector(phase)
    orc = (Oracle(**oracle[0]), SensorOracle(**oracle[1])) if oracle is not None else None
    pi, fi = PHASES.index(phase_name), FAULTS.index(fault)
    cache: dict[int, dict[str, list[Verdict]]] = {}

    def at(i: int) -> dict[str, list[Verdict]]:
        if i not in cache:
            seqs = _sequences(
                eng,
                phase_name,
                cfg.sequences,
                cfg,
                fault,
                cfg.grid[i],
                (cfg.seed, seeds.STUDY_FAULTY, pi, int(cfg.noise), fi),
            )
            per: dict[str, list[Verdict]] = {}
            for s in seqs:
                for name, v in _verdicts(det, orc, eng, s, cfg.onset).items():
                    per.setdefault(name, []).append(v)
            cache[i] = per
        return cache[i]

    def outcome(name: str, i: int, nf: int, nh: int) -> Outcome:
        o = Outcome()
        for v in at(i)[name][:nf]:
            o.count(True, v)
        for alarm in flags[name][:nh]:
            o.count(False, Verdict(alarm, None, False))
        return o

    def flyable(i: int) -> bool:
        """Whether the engine flies this fault at grid severity i: a map-table
        engine can run off its maps at every point of a severe fault (the
        NPSS booster past its stall line), where no flight exists to judge."""
        from jetfdi.engine import STATUS_OFF_MAP, EngineError

        try:
            at(i)
        except EngineError as exc:
            if exc.status != STATUS_OFF_MAP:
                raise
            return False
        return True

    # the highest grid severity the engine flies (each tried once, from the top)
    top = next((i for i in reversed(range(len(cfg.grid))) if flyable(i)), -1)
    protocols = {
        "large": (cfg.sequences, cfg.sequences),
        "thesis": (cfg.thesis_faulty, cfg.thesis_healthy),
    }
    result: dict[str, Any] = {}
    if top < 0:
        off = {"min_detectable_pct": None, "note": "off the maps at every severity"}
        return {
            name: {proto: {f"{lv:.2f}": dict(off) for lv in cfg.levels} for proto in protocols}
            for name in flags
        }
    for name in flags:
        result[name] = {}
        for proto, (nf, nh) in protocols.items():
            result[name][proto] = {}
            for level in cfg.levels:

                def acc(i: int, name: str = name, nf: int = nf, nh: int = nh) -> float:
                    return outcome(name, i, nf, nh).accuracy() or 0.0

                lo, hi = 0, top
                key = f"{level:.2f}"
                if acc(hi) < level:
                    result[name][proto][key] = {
                        "min_detectable_pct": None,
                        "note": f"not detectable up to {cfg.grid[hi]:g} %"
                        + ("" if hi == len(cfg.grid) - 1 else " (beyond it off the maps)"),
                        **outcome(name, hi, nf, nh).metrics(),
                    }
                    continue
                while lo < hi:
                    mid = (lo + hi) // 2
                    if acc(mid) >= level:
                        hi = mid
                    else:
                        lo = mid + 1
                result[name][proto][key] = {
                    "min_detectable_pct": cfg.grid[lo],
                    **outcome(name, lo, nf, nh).metrics(),
                }
        # the delay from onset to alarm at each severity the search judged
        by_case = {
            (fault, cfg.grid[i]): [
                v.latency if v.alarm else None for v in cache[i][name][: cfg.sequences] if v.judged
            ]
            for i in sorted(cache)
        }
        result[name]["delays"] = delays(by_case).get(fault, {})
    return result


# ---- the whole study -------------------------------------------------------------------------
def evaluate_simulated(bundle: Bundle, cfg: SimConfig) -> dict[str, Any]:
    phases = [p for p in cfg.phases if bundle.phase(p) is not None]
    noise_name = "default" if cfg.noise else "none"
    notes = []
    cal = bundle.calibration
    if cal.source != "simulator" or cal.sensor_noise != noise_name:
        where = (
            "snapshot data (sensor noise unknown)"
            if cal.source == "data"
            else f"simulated flights with sensor noise {cal.sensor_noise!r}"
        )
        notes.append(
            f"the bundle's thresholds were calibrated on {where}; this study simulates sensor "
            f"noise {noise_name!r}, so its false-alarm figures also measure that difference"
        )
    if cal.engine is not None and cal.engine != cfg.engine:
        notes.append(
            f"the bundle was calibrated on engine {cal.engine!r}; simulating {cfg.engine!r}"
        )
    stage1 = run_all(
        healthy_stage, [(bundle, p, cfg) for p in phases], cfg.scheduler, label="healthy"
    )
    tasks = []
    for p, r in zip(phases, stage1, strict=True):
        for f in cfg.faults:
            tasks.append((bundle, p, f, cfg, r["_flags"], r["_oracle"]))
    stage2 = run_all(fault_stage, tasks, cfg.scheduler, label="fault sequences")
    for p, r in zip(phases, stage1, strict=True):
        st = r["statuses"]
        total = sum(st.values())
        if total and st.get("ok", 0) < 0.5 * total:
            n = (
                f"{p}: {total - st.get('ok', 0)} of {total} simulated healthy flights of engine "
                f"{cfg.engine!r} were not judged ({', '.join(f'{k} {v}' for k, v in st.items())}): "
                "was the bundle trained on another engine? (--engine)"
            )
            notes.append(n)
    report: dict[str, Any] = {
        "config": _config_dict(cfg),
        "noise": noise_name,
        "notes": notes,
        "phases": {},
    }
    for p, r in zip(phases, stage1, strict=True):
        r = dict(r)
        r.pop("_flags")
        r.pop("_oracle")
        report["phases"][p] = {**r, "faults": {}}
    for (_, p, f, *_), res in zip(tasks, stage2, strict=True):
        report["phases"][p]["faults"][f] = res
    for ph in report["phases"].values():
        ph["oracle_ratio"] = _oracle_ratio(ph)
        ph["oracle_all_sensors_ratio"] = _oracle_ratio(ph, ORACLE_ALL)
    return report


def min_detectable_pct(
    fault_result: dict[str, Any], detector: str, level: str = "0.70", protocol: str = "large"
) -> float | None:
    """The smallest detectable severity (%) a fault's study found for a
    detector at an accuracy level (report key "0.70", "0.95"); None where
    the fault was not detectable up to the top of the grid."""
    v = fault_result[detector][protocol][level]["min_detectable_pct"]
    return None if v is None else float(v)


def _oracle_ratio(cell: dict[str, Any], oracle: str = ORACLE) -> dict[str, Any]:
    """Our minimum detectable fault / an oracle's, per detector, fault and level."""
    out: dict[str, Any] = {}
    for f, res in cell["faults"].items():
        if oracle not in res:
            continue
        for name, protos in res.items():
            if name in (ORACLE, ORACLE_ALL):
                continue
            for level in protos["large"]:
                ours = min_detectable_pct(res, name, level)
                ref = min_detectable_pct(res, oracle, level)
                ratio = ours / ref if ours is not None and ref else None
                out.setdefault(name, {}).setdefault(level, {})[f] = ratio
    return out


def _config_dict(cfg: SimConfig) -> dict[str, Any]:
    return {k: getattr(cfg, k) for k in cfg.__dataclass_fields__ if k != "scheduler"}
