"""Training a whole bundle: each phase's detector and isolator, by the method
the request names, with the record of what trained it.

``jetfdi train`` is this function behind argument parsing; a notebook or
another tool calls it the same way. Unusable data is refused before any GP
run (the isolation sets, and the fault signatures the tree is built from).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from jetfdi import fault_effects, seeds
from jetfdi.bundle import (
    Bundle,
    DetectionPart,
    IsolationPart,
    IsolationRecord,
    TrainingRecord,
    isolation_for,
    pairing_problem,
)
from jetfdi.calibration import Budget
from jetfdi.isolation_sets import IsolationError, table_sets
from jetfdi.methods.egt_models import train as egt_models
from jetfdi.methods.fault_tree import train as fault_tree
from jetfdi.methods.residual_vector import train as residual_vector
from jetfdi.methods.signatures import train as signatures
from jetfdi.outputs import file_digest
from jetfdi.snapshots import SnapshotTable
from jetfdi.train_config import (
    ConstantMove,
    IsolationConfig,
    RetuneConfig,
    TrainConfig,
    TrainResult,
)

ISOLATION_SOURCES = ("auto", "data", "simulator", "none")


class DetectionTrainer(Protocol):
    """A detection method's trainer module (``methods/<name>/train.py``)."""

    def train(self, table: SnapshotTable, cfg: TrainConfig) -> TrainResult: ...
    def retune(
        self, ph: Any, rows: SnapshotTable | None, cfg: RetuneConfig, budget: Budget,
        n_train: int, isolation: Any = None,
    ) -> tuple[Any, list[ConstantMove], list[str]]: ...  # fmt: skip


class IsolationTrainer(Protocol):
    """An isolation method's trainer module (``methods/<name>/train.py``)."""

    def train(
        self,
        table: SnapshotTable | None,
        phases: Sequence[str],
        cfg: IsolationConfig,
        source: str,
        engine: str = ...,
        noise: bool = ...,
        where: str = ...,
        detection: Sequence[DetectionPart] = ...,
    ) -> tuple[tuple[Any, ...], list[str]]: ...
    def retune(self, pi: Any, det: Any, cfg: RetuneConfig) -> tuple[Any, list[str]]: ...


# The methods' trainers, by the name the bundle records (``bundle.DETECTION``,
# ``bundle.ISOLATION``): a new method is a trainer module and an entry here.
DETECTION_TRAINERS: dict[str, DetectionTrainer] = {
    "egt_models": egt_models,
    "residual_vector": residual_vector,
}
ISOLATION_TRAINERS: dict[str, IsolationTrainer] = {
    "fault_tree": fault_tree,
    "signatures": signatures,
}


@dataclass(frozen=True)
class TrainRequest:
    """What to train: detection (``TrainConfig``), isolation
    (``isolation.IsolationConfig``) and where isolation's training sets come
    from: ``data`` (the files' fault-labelled rows), ``simulator`` (drawn
    from libengine), ``none``, or ``auto`` (data where the files have such
    rows, else none)."""

    detection: TrainConfig = field(default_factory=TrainConfig)
    isolation: IsolationConfig = field(default_factory=IsolationConfig)
    isolation_source: str = "auto"
    detection_method: str = "residual_vector"  # the default: it measures better (issue 15)
    # auto: the detection method's pairing (``bundle.isolation_for``): signatures
    # with residual_vector (they isolate from its residuals, and measure better:
    # issue 16), the thesis's tree with its EGT models
    isolation_method: str = "auto"

    def isolation_method_used(self) -> str:
        return isolation_for(self.detection_method, self.isolation_method)


@dataclass(frozen=True)
class TrainedBundle:
    bundle: Bundle
    notes: list[str]  # one line each: fallbacks, confidence, isolation warnings


def files_text(paths: Sequence[str]) -> str:
    """Data files for a message: all of them when few, else the first two."""
    names = [str(p) for p in paths]
    if len(names) <= 3:
        return ", ".join(names)
    return f"{names[0]}, {names[1]} and {len(names) - 2} more"


def _labelled(table: SnapshotTable, phases: Sequence[str]) -> bool:
    return bool(((table.fault != "none") & np.isin(table.phase, list(phases))).any())


def check_isolation_data(table: SnapshotTable, phases: Sequence[str], where: str) -> None:
    """Refuse unusable isolation data before any GP run: the sets, and the
    signature analysis (its regression needs enough rows of each fault)."""
    for ph in phases:
        table_sets(table, ph, where)
        try:
            fault_effects.table_signatures(table, ph)
        except ValueError as exc:
            raise IsolationError(f"{where}: {ph}: signatures: {exc}") from None


def _trainer(table: dict[str, Any], name: str, flag: str) -> Any:
    if name not in table:
        raise ValueError(f"{flag} {name!r}: one of {', '.join(table)}")
    return table[name]


def train_bundle(
    table: SnapshotTable,
    data: Sequence[str],
    req: TrainRequest,
    inform: Callable[[str], None] = lambda _: None,
) -> TrainedBundle:
    """Train the bundle on ``table`` (read from the files ``data``, whose
    digests it records). ``inform`` receives notes worth showing while
    training runs (what is used for what)."""
    cfg, iso_cfg = req.detection, req.isolation
    if req.isolation_source not in ISOLATION_SOURCES:
        raise ValueError(
            f"--isolation {req.isolation_source!r}: one of {', '.join(ISOLATION_SOURCES)}"
        )
    train_detection = _trainer(DETECTION_TRAINERS, req.detection_method, "--detection-method").train
    train_isolation = _trainer(
        ISOLATION_TRAINERS, req.isolation_method_used(), "--isolation-method"
    ).train
    unpaired = pairing_problem(req.detection_method, req.isolation_method_used())
    if unpaired:
        raise ValueError(unpaired)
    present = [ph for ph in cfg.phases if (table.phase == ph).any()]
    # auto: isolation from the files for each phase that has fault-labelled
    # rows (a phase without them is detected only, and said); data: all phases
    labelled = [ph for ph in present if _labelled(table, [ph])]
    iso_phases = present if req.isolation_source == "data" else labelled
    if req.isolation_source == "data" or (req.isolation_source == "auto" and labelled):
        check_isolation_data(table, iso_phases, files_text(data))
    result = train_detection(table, cfg)
    phases = [p.phase for p in result.phases]
    source = req.isolation_source
    if source == "auto":
        source = "data" if _labelled(table, phases) else "none"
        if source == "none":
            inform(
                "no fault-labelled rows, so no isolation "
                "(give --isolation simulator to draw the training sets from libengine)"
            )
        for ph in (p for p in phases if p not in labelled):
            if source == "data":
                inform(
                    f"{ph}: no fault-labelled rows, so {ph} is detected but not isolated "
                    "(--isolation simulator trains every phase from libengine)"
                )
    iso_train = [p for p in phases if p in labelled] if req.isolation_source == "auto" else phases
    faulty = int((table.fault != "none").sum())
    if faulty:
        use = {
            "data": "they train isolation",
            "simulator": "isolation trains on simulated sets",
        }.get(source, "isolation is off")
        inform(f"{faulty} faulty rows are not used for detection ({use})")
    isolation: tuple[IsolationPart, ...] = ()
    iso_notes: list[str] = []
    sensor_noise = cfg.sensor_noise
    if source != "none":
        isolation, iso_notes = train_isolation(
            table if source == "data" else None,
            iso_train if source == "data" else phases,
            iso_cfg,
            source,
            engine=cfg.engine,
            noise=sensor_noise == "default",
            where=", ".join(map(str, data)),
            detection=result.phases,
        )
    detected = list(result.phases)
    for i, p in enumerate(detected):  # a method's step once isolation is trained (if it has one)
        after = getattr(DETECTION_TRAINERS[p.method], "with_matched", None)
        if after is not None:
            iso = next((q for q in isolation if q.phase == p.phase), None)
            detected[i], said = after(p, iso, cfg)
            iso_notes.extend(said)
    simulated = source == "simulator"
    record = TrainingRecord(
        seed=cfg.seed,
        restarts=cfg.restarts,
        n_train=cfg.n_train,
        train_select=cfg.train_select,
        window=cfg.window,
        settings=cfg.settings.to_dict(),
        regimes={p.phase: [r.name for r in p.regime_boxes()] for p in result.phases},
        variants=list(cfg.variants),
        data=[file_digest(p) for p in data],
        isolation=IsolationRecord(
            source=source,
            engine=cfg.engine if simulated else None,
            sensor_noise=sensor_noise if simulated else None,
            set_seeds={p: seeds.isolation_sets(iso_cfg.seed, p) for p in phases}
            if simulated
            else {},
            objective=iso_cfg.objective,
            window=iso_cfg.window,
            seed=iso_cfg.seed,
            settings=iso_cfg.settings.to_dict(),
        ),
    )
    b = Bundle(result.calibration, tuple(detected), record, isolation=isolation)
    return TrainedBundle(b, [*result.notes, *iso_notes])
