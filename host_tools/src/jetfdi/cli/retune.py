"""``jetfdi retune``: a bundle's thresholds recalibrated (constants re-fitted
or kept) on newer data or the simulator."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from jetfdi.cli.options import (
    budget_of,
    calibration_args,
    check_common,
    print_lines,
    refuse_given,
    tracker_arg,
    tracker_of,
)


def add_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True, help="the bundle to retune")
    p.add_argument(
        "--data",
        nargs="+",
        metavar="CSV",
        help="newer snapshot files; repeated, each adds its files",
    )
    p.add_argument("--out", help="bundle to write (default: replace --bundle atomically)")
    p.add_argument("--n-train", type=int, help="snapshots to re-fit on (default: the bundle's)")
    p.add_argument(
        "--keep-constants",
        action="store_true",
        help="keep the constants; recalibrate the thresholds on all the healthy rows",
    )
    p.add_argument("--seed", type=int, default=0, help="simulator seed for --calibration simulator")
    tracker_arg(p)
    calibration_args(p, defaults=False)
    p.add_argument(
        "--fleet",
        nargs="+",
        metavar="PATH",
        help="a tracked bundle's thresholds placed on a fleet's own healthy flights "
        "(engine_sim fleet's columns: Parquet or CSV files of whole engines, or directories "
        "of them, each a partition judged on a Dask worker; a flight is healthy before its "
        "onset_flight: your own records say fault none, onset_flight -1); repeated, each "
        "adds its paths",
    )
    p.add_argument("--workers", type=int, help="--fleet: local Dask workers (default: the cores)")
    p.add_argument("--scheduler", help="--fleet: Dask scheduler address, or 'serial'")


def run(args: argparse.Namespace) -> int:
    """Re-fit a bundle's constants on newer data (or keep them); recalibrate its thresholds."""
    from jetfdi import report
    from jetfdi.cli.inputs import read_training_rows, said_before
    from jetfdi.detector import selftest
    from jetfdi.outputs import check_output_path, file_digest
    from jetfdi.retune import retune
    from jetfdi.train_config import RetuneConfig

    check_common(args)
    if args.fleet:
        return _fleet(args)
    refuse_given(args, ("workers", "scheduler"), "only with --fleet")
    out = args.out or args.bundle
    if args.out:  # replacing the bundle itself is what no --out does; any other input is not
        same = os.path.exists(out) and os.path.samefile(out, args.bundle)
        check_output_path(out, (args.data or []) if same else [args.bundle, *(args.data or [])])
    b = selftest.load(args.bundle)
    _check_options(args, b)
    budget = budget_of(args, b.calibration.budget)
    table = None
    if args.data:
        table = read_training_rows(args.data, [p.phase for p in b.phases], "retune")
    cfg = RetuneConfig(
        keep_constants=args.keep_constants,
        n_train=args.n_train,
        window=args.window,
        budget=budget,
        calibration=args.calibration,
        engine=args.engine,
        sensor_noise=args.sensor_noise or "none",
        flights=args.calibration_flights,
        seed=args.seed,
        tracker=tracker_of(args.tracker),
    )
    fit = _envelope_fit(b, table, args.data or []) if table is not None else None
    if fit is not None and fit.far:
        raise ValueError(fit.far)
    try:
        res = retune(b, table, cfg, [file_digest(p) for p in args.data or []])
    except ValueError as exc:
        if fit is None or not fit.outside:
            raise
        raise ValueError(f"{exc}; {fit.outside}") from None
    selftest.save(out, res.bundle, args.data or [])
    for m in res.moves:
        print(f"{m.model}: largest relative constant change {m.largest_relative():.3%}")
        for k, (a, c) in enumerate(zip(m.old, m.new, strict=True)):
            rel = f" ({(c - a) / abs(a):+.3%})" if a else ""
            print(f"    p{k}: {a:.9g} -> {c:.9g}{rel}")
    print_lines(report.phases_text(res.bundle.phases, res.bundle.calibration.budget))
    for n in res.notes:
        if not said_before(n):
            print(report.note(n), file=sys.stderr)
    print(f"wrote {out}")
    return 0


FLEET_REFUSED = ("data", "n_train", "tracker", "calibration", "engine", "sensor_noise",
                 "calibration_flights", "window", "threshold_margin")  # fmt: skip


def _fleet(args: argparse.Namespace) -> int:
    """``--fleet``: a tracked bundle's thresholds on a fleet's own healthy flights."""
    from jetfdi import report
    from jetfdi.cli.inputs import said_before
    from jetfdi.cli.options import check_scheduler
    from jetfdi.detector import selftest
    from jetfdi.fleet_calibration import calibrate
    from jetfdi.fleet_scale import fleet_paths
    from jetfdi.outputs import check_output_path

    refuse_given(args, FLEET_REFUSED, "not with --fleet (it places the thresholds alone)")
    check_scheduler(args)
    sources = fleet_paths(args.fleet)
    out = args.out or args.bundle
    same = os.path.exists(out) and os.path.samefile(out, args.bundle)
    check_output_path(out, sources if same else [args.bundle, *sources])
    b = selftest.load(args.bundle)
    budget = budget_of(args, b.calibration.budget)
    new, notes = calibrate(b, sources, budget, args.scheduler, args.workers)
    selftest.save(out, new, sources)
    print_lines(report.phases_text(new.phases, new.calibration.budget))
    for n in notes:
        if not said_before(n):
            print(report.note(n), file=sys.stderr)
    print(f"wrote {out}")
    return 0


def _check_options(args: argparse.Namespace, b: Any) -> None:
    """Options that do not apply to this bundle or calibration: refused."""
    if args.calibration != "simulator":
        refuse_given(
            args,
            ("engine", "sensor_noise", "calibration_flights"),
            "only with --calibration simulator (the thresholds come from the --data rows)",
        )
    if not any(hasattr(p, "tracker") for p in b.phases):
        refuse_given(args, ("tracker",), "residual_vector only; this bundle has none")
    if args.keep_constants:
        refuse_given(args, ("n_train",), "--keep-constants re-fits no constant")
    elif not any(p.egt_variants() for p in b.phases):
        refuse_given(args, ("n_train",), "re-fits egt_models' formulas; this bundle has none")
    rule = args.threshold_rule or b.calibration.budget.rule
    if rule != "thesis-max":
        refuse_given(
            args, ("threshold_margin",), "only with the thesis-max rule (--threshold-rule)"
        )


@dataclass(frozen=True)
class _Fit:
    far: str | None  # most of a phase's healthy rows outside its envelope: the refusal
    outside: str | None  # some were: said beside an error of the retune


def _envelope_fit(b: Any, table: Any, paths: Sequence[str]) -> _Fit:
    """How the --data rows fit the bundle's envelopes: retune recalibrates a
    bundle on rows of the engine and operating conditions it was trained on,
    and the detector does not judge a row outside its phase's envelope. Most
    of a phase's healthy rows outside it (another engine's rows, another
    unit) is refused, naming the files and what lies outside."""
    import numpy as np

    from jetfdi.detector import PhaseDetector, Status
    from jetfdi.training import files_text

    far = None
    said = []
    for ph in b.phases:
        rows = table.healthy().of_phase(ph.phase)
        if len(rows) == 0:
            continue
        status = PhaseDetector(ph).run(rows.columns).status
        out = int(np.count_nonzero(status == Status.OUT_OF_ENVELOPE))
        if out == 0:
            continue
        cols = []
        for bd in ph.envelope.widened():
            v = rows.columns[bd.column]
            if v.min() < bd.lo or v.max() > bd.hi:
                cols.append(
                    f"{bd.column} {v.min():.4g}..{v.max():.4g} against {bd.lo:.4g}..{bd.hi:.4g}"
                )
        what = f" ({'; '.join(cols)})" if cols else " (its regimes' bounds)"
        text = (
            f"{files_text(paths)}: {out} of {len(rows)} healthy {ph.phase} rows are outside "
            f"the bundle's {ph.phase} envelope{what}"
        )
        said.append(text)
        if far is None and out > len(rows) // 2:
            far = (
                f"{text}: rows of another engine or of other operating conditions than the "
                "bundle was trained on? retune recalibrates a bundle for its own engine; train "
                "a new bundle on these rows"
            )
    return _Fit(far, "; ".join(said) or None)
