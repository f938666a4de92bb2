"""A phase's healthy rows as every detection trainer takes them: exact
repeats left out, at least ``MIN_ROWS``, the envelope they span (over the
operating conditions, widened by ``ENVELOPE_MARGIN``) and the regimes they
support (the user's, else the method's defaults)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jetfdi.bundle_fields import Envelope
from jetfdi.regimes import Bound, Regime, RegimeError, parse_regimes, supported_regimes
from jetfdi.snapshots import OPERATING_CONDITIONS, SnapshotTable, without_duplicates
from jetfdi.train_config import MIN_ROWS, TrainConfig, TrainingError

ENVELOPE_COLUMNS = OPERATING_CONDITIONS  # sensors move with faults, so never these
ENVELOPE_MARGIN = 0.05


def _leave_one_out_outside(rows: SnapshotTable) -> float:
    """The fraction of rows outside the widened envelope of all the others:
    an estimate of how many new flights the envelope will not cover."""
    n = len(rows)
    if n < 3:
        return 1.0
    outside = np.zeros(n, dtype=bool)
    for c in ENVELOPE_COLUMNS:
        v = rows.columns[c]
        order = np.argsort(v, kind="stable")
        lo1, lo2, hi2, hi1 = v[order[0]], v[order[1]], v[order[-2]], v[order[-1]]
        # without the lowest row the range is [lo2, hi1]; without the highest, [lo1, hi2]
        m = ENVELOPE_MARGIN
        outside[order[0]] |= lo1 < lo2 - m * (hi1 - lo2)
        outside[order[-1]] |= hi1 > hi2 + m * (hi2 - lo1)
    return float(outside.mean())


def _phase_regimes(
    phase: str, rows: SnapshotTable, cfg: TrainConfig, notes: list[str], defaults: dict[str, str]
) -> list[Regime]:
    user = dict(cfg.regimes)
    try:
        if phase in user:
            regs = parse_regimes(user[phase], rows.columns)
            for r in regs:
                n = int(r.mask_of(rows.columns).sum())
                if n < MIN_ROWS:
                    raise TrainingError(
                        f"{phase} regime {r.name}: {n} healthy snapshots; a model needs at least "
                        f"{MIN_ROWS} (use fewer regimes: --regimes {phase}=none)"
                    )
            return regs
        spec = defaults.get(phase, "none")
        used, regs, why = supported_regimes(spec, rows.columns, cfg.min_regime_rows)
    except RegimeError as exc:
        raise TrainingError(str(exc)) from None
    if why is not None:
        notes.append(
            f"{phase}: regimes {used!r} instead of the default {spec!r}, from "
            f"{len(rows)} healthy rows: {why}"
        )
    return regs


@dataclass(frozen=True)
class PhaseRows:
    """A phase's healthy rows as every detection trainer takes them: exact
    repeats left out, at least MIN_ROWS, the envelope they span and the
    regimes they support."""

    phase: str
    rows: SnapshotTable
    envelope: Envelope
    regimes: list[Regime]


def phase_rows(
    table: SnapshotTable,
    cfg: TrainConfig,
    notes: list[str],
    default_regimes: dict[str, str],
) -> list[PhaseRows]:
    """Per phase of ``cfg`` present in ``table``: its ``PhaseRows``, with the
    user's regimes or the method's ``default_regimes``."""
    healthy = table.healthy()
    out = []
    for phase in cfg.phases:
        rows = healthy.of_phase(phase)
        if len(rows) == 0:
            continue
        rows, dups = without_duplicates(rows)
        if dups:
            notes.append(
                f"{phase}: {dups} healthy rows repeat an earlier row exactly (the same file "
                "twice?) and were left out: a repeated row is not another flight"
            )
        if len(rows) < MIN_ROWS:
            raise TrainingError(
                f"{phase}: {len(rows)} healthy snapshots; training needs at least {MIN_ROWS} "
                "per phase (20 fit the formula, and out-of-fold residuals of the same rows "
                "calibrate its threshold)"
            )
        out_frac = _leave_one_out_outside(rows)
        if out_frac >= 0.01:
            notes.append(
                f"{phase}: about {out_frac:.0%} of new flights like these {len(rows)} rows would "
                "fall outside the envelope they span (leave-one-out) and not be judged "
                "(OUT_OF_ENVELOPE); more rows widen it"
            )
        envelope = Envelope(
            tuple(
                Bound(c, float(rows.columns[c].min()), float(rows.columns[c].max()))
                for c in ENVELOPE_COLUMNS
            ),
            ENVELOPE_MARGIN,
        )
        out.append(
            PhaseRows(
                phase, rows, envelope, _phase_regimes(phase, rows, cfg, notes, default_regimes)
            )
        )
    if not out:
        raise TrainingError("no healthy snapshots of the requested phase(s) in the data")
    return out
