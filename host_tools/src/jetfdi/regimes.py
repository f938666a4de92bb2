"""Operating regimes (thesis 3.1.1): boxes in the snapshot columns, each
with its own models and scales. Bands are half-open [lo, hi) with open outer
ends, so the regimes of a spec tile the space and every snapshot has exactly
one (the detector specification looks the box up in order; the first that
contains the snapshot wins).

A spec is ``none`` or levels joined by ``/``, each splitting every band of
the level before it: ``COLUMN:e1,e2,...`` (fixed edges) or ``COLUMN:q=K``
(K bands of equal count from the data inside each parent band).

A bound may also be on a derived column, ``DERIVED``: the standard-day
corrected fuel flow (``jetfdi.corrected``), computed from the snapshot in
the precision of the comparison, as libfdi's generated lookup does.

``supported_regimes`` applies a default spec to a user's data: where a box
would have too few healthy rows (or none: an envelope without data above
12 km), it falls back to fewer regimes, one step at a time, and says why.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from jetfdi import corrected

Array = npt.NDArray[np.float64]


class RegimeError(ValueError):
    pass


# Derived columns a regime bound may name: per name its function of the
# snapshot's columns in precision ``real`` (arrays or one value each).
def _corrected_fuel_flow(cols: Mapping[str, Any], real: type) -> Any:
    h, m, t, wf = (cols[c] for c in corrected.MEASURED)
    return corrected.standard_day(h, m, t, wf, real)[2]


DERIVED = {"Wf_corrected_kgps": _corrected_fuel_flow}


def column(cols: Mapping[str, Any], name: str, real: type = np.float64) -> Any:
    """A snapshot column, or a derived one computed in ``real``."""
    if name in cols or name not in DERIVED:
        return cols[name]
    return DERIVED[name](cols, real)


@dataclass(frozen=True)
class Bound:
    """One half-open band lo <= column < hi of a regime (infinite = open end)."""

    column: str
    lo: float = -math.inf
    hi: float = math.inf

    def to_dict(self) -> dict[str, Any]:
        return {
            "column": self.column,
            "min": None if math.isinf(self.lo) else self.lo,
            "max": None if math.isinf(self.hi) else self.hi,
        }

    def holds(self, v: Any, real: type = np.float64) -> Any:
        """lo <= v < hi, compared in precision ``real`` (the bounds rounded to
        it, as generated C in float does); v a value or an array of them."""
        return (v >= real(self.lo)) & (v < real(self.hi))

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Bound:
        lo = -math.inf if d.get("min") is None else float(d["min"])
        hi = math.inf if d.get("max") is None else float(d["max"])
        return cls(str(d["column"]), lo, hi)


@dataclass(frozen=True)
class Regime:
    """An operating regime: a box, the conjunction of its bounds (none = all)."""

    name: str
    bounds: tuple[Bound, ...] = ()

    def mask_of(
        self, cols: Mapping[str, Array], real: type = np.float64, n: int | None = None
    ) -> npt.NDArray[np.bool_]:
        """Rows inside the box: lo <= x < hi on every bound, compared in
        precision ``real`` (the bounds rounded to it, as generated C in
        float does). ``n``: the rows, where ``cols`` may hold none."""
        rows = len(next(iter(cols.values()))) if n is None else n
        m = np.ones(rows, dtype=bool)
        for b in self.bounds:
            m &= b.holds(column(cols, b.column, real), real)
        return m

    def holds(self, x: Mapping[str, Any], real: type = np.float64) -> bool:
        """One snapshot inside the box (``mask_of`` for one row)."""
        return all(bool(b.holds(column(x, b.column, real), real)) for b in self.bounds)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "bounds": [b.to_dict() for b in self.bounds]}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Regime:
        return cls(str(d["name"]), tuple(Bound.from_dict(b) for b in d.get("bounds", [])))


def regime_index(
    boxes: Sequence[Regime],
    cols: Mapping[str, Array],
    real: type = np.float64,
    n: int | None = None,
) -> npt.NDArray[np.intp]:
    """The regime lookup, step 3 of the detector specification: per row the
    first box (in order) that holds it, -1 where none does (``regime_of``
    for one snapshot)."""
    rows = len(next(iter(cols.values()))) if n is None else n
    out = np.full(rows, -1, dtype=np.intp)
    for k, box in enumerate(boxes):
        out[(out < 0) & box.mask_of(cols, real, rows)] = k
    return out


def regime_of(boxes: Sequence[Regime], x: Mapping[str, Any], real: type = np.float64) -> int:
    """``regime_index`` for one snapshot, without arrays (the specification's
    step runs it on every snapshot)."""
    return next((k for k, box in enumerate(boxes) if box.holds(x, real)), -1)


def regime_name(bounds: Sequence[Bound]) -> str:
    return " ".join(f"{b.column}[{b.lo:g},{b.hi:g})" for b in bounds) or "all"


def _level(level: str, spec: str) -> tuple[str, list[float] | int]:
    col, colon, rest = level.partition(":")
    col, rest = col.strip(), rest.strip()
    if not col or not colon or not rest:
        raise RegimeError(f"regimes {spec!r}: {level!r} is not COLUMN:e1,e2,... or COLUMN:q=K")
    if rest.startswith("q="):
        try:
            k = int(rest[2:])
        except ValueError:
            k = 0
        if k < 2:
            raise RegimeError(f"regimes {spec!r}: {level!r}: q=K needs an integer K >= 2")
        return col, k
    try:
        edges = [float(e) for e in rest.split(",") if e.strip()]
    except ValueError:
        raise RegimeError(f"regimes {spec!r}: edges must be numbers") from None
    if not edges or sorted(edges) != edges or len(set(edges)) != len(edges):
        raise RegimeError(f"regimes {spec!r}: {level!r}: band edges must be ascending")
    return col, edges


def parse_regimes(spec: str, data: Mapping[str, Array] | None = None) -> list[Regime]:
    """Regimes from ``none`` or levels joined by ``/``, each splitting every
    band of the level before it:

    * ``COLUMN:e1,e2,...``: fixed band edges (ascending);
    * ``COLUMN:q=K``: K bands of equal count, edges (4 significant digits) from
      the healthy ``data`` inside each parent band, so a fuel-flow split can
      follow the altitude: ``H_m:6000,9000,12000/Wf_kgps:q=2``.

    The outer bands are open, so the regimes tile the space and every
    snapshot has exactly one. Without ``data`` a ``q=`` level is only checked."""
    spec = spec.strip()
    if spec in ("", "none"):
        return [Regime("all")]
    boxes: list[tuple[Bound, ...]] = [()]
    for level in spec.split("/"):
        col, how = _level(level, spec)
        if data is not None and col not in data and col not in DERIVED:
            raise RegimeError(f"regimes {spec!r}: no column {col!r} in the data")
        new: list[tuple[Bound, ...]] = []
        for box in boxes:
            if isinstance(how, int):
                if data is None:
                    new.append((*box, Bound(col)))
                    continue
                v = column(data, col)[Regime("", box).mask_of(data)]
                if len(v) == 0:
                    raise RegimeError(f"regimes {spec!r}: no data in {regime_name(box)}")
                qs = np.quantile(v, np.arange(1, how) / how)
                edges = sorted({float(f"{q:.4g}") for q in qs})
            else:
                edges = how
            bounds = [-math.inf, *edges, math.inf]
            new.extend((*box, Bound(col, lo, hi)) for lo, hi in itertools.pairwise(bounds))
        boxes = new
    return [Regime(regime_name(b), b) for b in boxes]


def _spec_text(levels: Sequence[str]) -> str:
    return "/".join(levels) or "none"


def _fallbacks(spec: str) -> list[str]:
    """Coarser specs, finest first: a q=K level loses bands, then the last
    level goes; a fixed-edge level loses the edge nearest its data gap (tried
    by the caller one edge at a time)."""
    levels = [lv for lv in spec.split("/") if lv.strip()] if spec.strip() != "none" else []
    out: list[str] = []
    while levels:
        col, _, rest = levels[-1].partition(":")
        if rest.startswith("q="):
            k = int(rest[2:])
            if k > 2:
                levels[-1] = f"{col}:q={k - 1}"
                out.append(_spec_text(levels))
                continue
            levels.pop()
            out.append(_spec_text(levels))
            continue
        edges = [e for e in rest.split(",") if e.strip()]
        if len(levels) > 1:
            levels.pop()
        elif len(edges) > 1:
            # drop the highest edge first: envelopes that end lower are common
            levels[-1] = f"{col}:{','.join(edges[:-1])}"
        else:
            levels.pop()
        out.append(_spec_text(levels))
    return out


def supported_regimes(
    spec: str, data: Mapping[str, Array], min_rows: int
) -> tuple[str, list[Regime], str | None]:
    """The finest of ``spec`` and its fallbacks whose every box holds at
    least ``min_rows`` rows of ``data``: (spec used, regimes, why it fell
    back or None)."""
    n = len(next(iter(data.values()))) if data else 0
    reason: str | None = None
    for cand in [spec, *_fallbacks(spec)]:
        try:
            regs = parse_regimes(cand, data)
        except RegimeError as exc:
            reason = reason or str(exc)
            continue
        counts = [int(r.mask_of(data).sum()) for r in regs]
        if min(counts) >= min_rows or len(regs) == 1:
            if cand != spec and reason is None:
                reason = "fewer rows in a regime than it needs"
            return cand, regs, None if cand == spec else reason
        if reason is None:
            worst = int(np.argmin(counts))
            reason = (
                f"regime {regs[worst].name} would have {counts[worst]} healthy rows "
                f"(of {n}); each needs at least {min_rows}"
            )
    return "none", [Regime("all")], reason
