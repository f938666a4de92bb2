"""Does a bundle's detector work at all? (issue 17: a bundle can be valid
field by field and still make blind or self-vetoing firmware: a threshold of
1e30, a scale of 1e-300, a formula that is infinite everywhere, a fault
index that refuses every snapshot.)

Per phase, in double and in float (the two builds), through the
specification: at operating points drawn in the phase's envelope, inside
its regimes, with what it watches set to what its own models call healthy
(egt_models: each variant's model EGT; residual_vector: every reference),
every snapshot must be ``OK`` and raise no alarm; and with a plausible
fault on top (EGT ``FAULT_EGT_K`` hotter; every watched sensor
``FAULT_SHIFT`` off) the detector must alarm within its window and, if the
phase isolates, the isolation must come to a result. ``problems`` says what
fails, one line each. Loading a bundle checks its form only; whether its
detector works is asked here, one layer up, where bundles are trained,
retuned, generated and evaluated: ``load``, ``loads`` and ``save`` below are
``jetfdi.bundle``'s with this check, and ``check_works`` is the check.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import bundle
from jetfdi.bundle import Bundle, BundleError
from jetfdi.detector import PhaseDetector, Status
from jetfdi.snapshots import EGT, NUMERIC, PLAUSIBLE

Array = npt.NDArray[np.float64]
# Each detection method's spec gives its gross fault (``faulty``), which any
# detector that works sees: the test is for blind bundles, not for sensitivity.
POINTS = 24  # healthy snapshots drawn per phase
FIELDS = [c for c in NUMERIC if c != "severity_pct"]


def _points(d: PhaseDetector, rng: np.random.Generator) -> dict[str, Array] | None:
    """POINTS operating points inside the envelope and a regime; every other
    field in its models' normalisation range (else the middle of its
    plausible one)."""
    box: dict[str, tuple[float, float]] = {}
    models = d.detection.fitted_models()
    if d.isolator is not None:  # the isolation's formulas' inputs too
        models += d.isolator.fitted_models()
    for m in models:
        for c, lo, hi in zip(m.inputs, m.lo, m.hi, strict=True):
            a, b = box.get(c, (lo, hi))
            box[c] = (min(a, lo), max(b, hi))
    for b in d.phase.envelope.bounds:
        box[b.column] = (b.lo, b.hi)
    out: dict[str, list[float]] = {c: [] for c in FIELDS}
    for _ in range(50 * POINTS):  # bounded: most draws fall in a regime
        x = {}
        for c in FIELDS:
            lo, hi = box.get(c, PLAUSIBLE[c])
            x[c] = float(rng.uniform(lo, hi)) if c in box else 0.5 * (lo + hi)
        if d.regime_of(x) >= 0:
            for c in FIELDS:
                out[c].append(x[c])
            if len(out[EGT]) == POINTS:
                break
    if not out[EGT]:
        return None
    return {c: np.asarray(v) for c, v in out.items()}


def _healthy(d: PhaseDetector, cols: dict[str, Array], variant: int) -> dict[str, Array]:
    """The watched fields set to the phase's own healthy values."""
    out = dict(cols)
    n = len(cols[EGT])
    regime = np.array([d.regime_of({c: v[i] for c, v in cols.items()}) for i in range(n)])
    out.update(d.detection.healthy(cols, regime, variant))
    return out


def check_works(b: Bundle, where: str) -> Bundle:
    """Refuse a bundle valid field by field whose detector cannot work
    (blind, or refusing its own healthy operating points)."""
    found = problems(b)
    if found:
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise BundleError(f"{where}: its detector cannot work: {found[0]}{more}")
    return b


def loads(text: str, where: str) -> Bundle:
    """``bundle.loads``, then refused unless its detector works."""
    return check_works(bundle.loads(text, where), where)


def load(path: str | os.PathLike[str]) -> Bundle:
    """``bundle.load``, then refused unless its detector works."""
    return check_works(bundle.load(path), str(path))


def save(
    path: str | os.PathLike[str], b: Bundle, inputs: Sequence[str | os.PathLike[str]] = ()
) -> None:
    """``bundle.save`` of a bundle whose detector works (checked on what
    the file will hold: the bundle read back from its text)."""
    check_works(bundle.from_json(json.loads(bundle.dumps(b)), str(path)), str(path))
    bundle.save(path, b, inputs)


def _fault(d: PhaseDetector, cols: Mapping[str, Array]) -> dict[str, Array]:
    out = dict(cols)
    out.update(d.detection.faulty(cols))
    return out


def _steps(d: PhaseDetector, cols: Mapping[str, Array], st: Any) -> list[Any]:
    n = len(cols[EGT])
    return [d.step(st, {c: float(v[i]) for c, v in cols.items()}) for i in range(n)]


def problems(b: Any) -> list[str]:
    """What keeps the bundle's detectors from working, one line each."""
    out: list[str] = []
    for ph in b.phases:
        iso = b.isolation_of(ph.phase)
        for real, name in ((np.float64, "double"), (np.float32, "float")):
            d = PhaseDetector(ph, iso, real)
            cols = _points(d, np.random.default_rng(0))
            if cols is None:
                out.append(f"{ph.phase}: no operating point of its envelope lies in a regime")
                break
            for j in d.detection.tested_variants():
                healthy = _healthy(d, cols, j)
                res = _steps(d, healthy, d.new_state())
                bad = sorted({Status(r.status).name for r in res if r.status != Status.OK})
                if bad:
                    out.append(
                        f"{ph.phase} ({name}): its own healthy operating points are refused "
                        f"({', '.join(bad)})"
                    )
                    continue
                if any(r.variant_alarm[j] for r in res):
                    out.append(
                        f"{ph.phase} ({name}): {d.variants[j]} alarms on its own healthy "
                        "operating points"
                    )
                    continue
                # the fault after the healthy points, long enough for both windows
                st = d.new_state()
                _steps(d, healthy, st)
                need = d.windows[j] + (iso.window if iso is not None else 0) + 1
                reps = 1 + need // len(healthy[EGT])
                res = _steps(d, _fault(d, {c: np.tile(v, reps) for c, v in healthy.items()}), st)
                if not any(r.status == Status.OK and r.variant_alarm[j] for r in res):
                    what = d.detection.fault_text(j)
                    out.append(f"{ph.phase} ({name}): {d.variants[j]} never alarms on {what}")
                elif j == 0 and iso is not None and not any(r.isolation for r in res):
                    out.append(
                        f"{ph.phase} ({name}): its isolation never decides on an alarming fault "
                        "(every snapshot refused)"
                    )
    return out
