"""What a trainer is asked to do: the user's training options in one place
(``TrainConfig`` for detection, ``IsolationConfig`` for isolation, each
checked once), what every detection trainer returns (``TrainResult``) and
the one error training stops with."""

from __future__ import annotations

from dataclasses import dataclass, field

from jetfdi.bundle import Calibration, DetectionPart
from jetfdi.bundle_fields import MAX_WINDOW
from jetfdi.calibration import Budget
from jetfdi.gp.settings import GPSettings
from jetfdi.snapshots import PHASES


class TrainingError(ValueError):
    pass


# The thesis trains on 20 snapshots; a model needs that many healthy rows,
# and a threshold needs calibration.MIN_SAMPLES out-of-sample residuals,
# which cross-fitting gives from the same 20.
MIN_ROWS = 20
DEFAULT_MIN_REGIME_ROWS = 60  # a default split is only made where each box gets this many


def check_n_train(n: int) -> None:
    """The rows a formula is fitted on: at least half of ``MIN_ROWS``."""
    if not n >= MIN_ROWS // 2:
        raise TrainingError(f"--n-train {n}: must be at least {MIN_ROWS // 2}")


def check_window(flag: str, v: int | None) -> None:
    """A window length option (detection's or isolation's), the one check of
    it: 1 to MAX_WINDOW snapshots (what a bundle may hold)."""
    if v is not None and not 1 <= v <= MAX_WINDOW:
        raise TrainingError(f"{flag} {v}: must be 1 to {MAX_WINDOW} snapshots")


@dataclass(frozen=True)
class TrainConfig:
    phases: tuple[str, ...] = PHASES
    variants: tuple[str, ...] = ("external", "internal")
    regimes: tuple[tuple[str, str], ...] = ()  # user specs; phases not named use the default
    min_regime_rows: int = DEFAULT_MIN_REGIME_ROWS
    n_train: int = 20
    train_select: str = "spread"  # or "first": the first n_train rows, as the thesis
    select_rows: int = 200  # held-out rows that choose among GP candidates (max 1/4)
    restarts: int = 2
    seed: int = 0
    window: int = 1
    budget: Budget = field(default_factory=Budget)
    calibration: str = "data"  # or "simulator"
    engine: str = "reference"  # simulator model for calibration="simulator"
    sensor_noise: str = "none"  # simulator noise for calibration="simulator"
    calibration_flights: int | None = None  # simulator flights per phase (None: as needed)
    n_sets: int = 15
    refit_rows: int = 20
    settings: GPSettings = field(default_factory=GPSettings)
    scheduler: str | None = None
    # residual_vector: references on measured or standard-day corrected
    # inputs (jetfdi.corrected), or whichever fits better out of fold (auto)
    correction: str = "auto"
    # residual_vector's statistic: auto (a scan over the last 1..15 snapshots
    # unless a window other than 1 is asked for), scan, or window (fixed)
    statistic: str = "auto"
    # residual_vector: re-based on each engine's own first snapshots and its
    # deterioration followed (a fleet's monitor, issue 29): (learn, gain) of
    # residual_vector's Tracker; None: not tracked
    tracker: tuple[int, float] | None = None

    def validate(self) -> None:
        self.settings.validate()
        check_n_train(self.n_train)
        if self.restarts < 1:
            raise TrainingError(f"--restarts {self.restarts}: must be at least 1")
        check_window("--window", self.window)
        if self.train_select not in ("spread", "first"):
            raise TrainingError(f"--train-select {self.train_select!r}: spread or first")
        if self.calibration not in ("data", "simulator"):
            raise TrainingError(f"--calibration {self.calibration!r}: data or simulator")
        if self.min_regime_rows < MIN_ROWS:
            raise TrainingError(f"--min-regime-rows {self.min_regime_rows}: at least {MIN_ROWS}")
        if self.statistic not in ("auto", "scan", "window"):
            raise TrainingError(f"statistic {self.statistic!r}: auto, scan or window")
        if self.correction not in ("auto", "none", "standard-day"):
            raise TrainingError(f"--correction {self.correction!r}: auto, none or standard-day")


@dataclass
class TrainResult:
    phases: list[DetectionPart]
    calibration: Calibration
    notes: list[str]  # one line each: fallbacks, confidence


WINDOW = 15  # moving window of the isolation residuals (thesis 4.2.2)
# Index GP: the thesis settings (Table 3.2) with at most 5 constants (the
# fine-tune stage may not add any) and random starts in [-10, 10]: inputs
# are normalised to [0, 1], so constants of order 1000 only make poles. No
# input in an exponent: at 50 generations the GP otherwise found, at one
# node, only indices of the |x|^(y) kind, all of them infinite on rows of
# other severities (the full-budget demo failed twice this way).
INDEX_SETTINGS = GPSettings(
    max_params=5,
    finetune_params=5,
    init_range=(-10.0, 10.0),
    candidates=20,
    variable_exponents=False,
)


@dataclass(frozen=True)
class IsolationConfig:
    objective: str = "margin"
    window: int = WINDOW
    settings: GPSettings = INDEX_SETTINGS
    seed: int = 0
    scheduler: str | None = None
    signature_terms: str = "auto"  # signatures: auto, constant or linear


@dataclass(frozen=True)
class RetuneConfig:
    keep_constants: bool = False
    n_train: int | None = None  # default: the bundle's
    window: int | None = None  # default: the bundle's
    budget: Budget | None = None  # default: the bundle's
    calibration: str = "data"  # or "simulator"
    engine: str = "reference"
    sensor_noise: str = "none"
    flights: int | None = None
    seed: int = 0
    tracker: tuple[int, float] | None = None  # (learn, gain); None: the phases keep theirs

    def validate(self, n_train: int) -> None:
        """The options, before any work (``n_train``: this or the bundle's)."""
        if not self.keep_constants:
            check_n_train(n_train)
        check_window("--window", self.window)


@dataclass(frozen=True)
class ConstantMove:
    model: str
    old: tuple[float, ...]
    new: tuple[float, ...]

    def largest_relative(self) -> float:
        rel = [abs(b - a) / abs(a) for a, b in zip(self.old, self.new, strict=True) if a]
        return max(rel, default=0.0)
