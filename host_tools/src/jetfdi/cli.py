"""The ``jetfdi`` command: train, retune, evaluate, and simulator helpers.

Errors in the user's input (data, bundle, settings) print one line naming
the file, line or setting and exit 1; nothing is written on failure.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from typing import Any

from jetfdi import __version__

InputErrors: tuple[type[Exception], ...] = (ValueError, OSError, RuntimeError)


def _settings(args: argparse.Namespace) -> Any:
    from jetfdi.gp.settings import GPSettings, SettingError

    base = GPSettings().to_dict()
    for item in args.set or []:
        key, eq, value = item.partition("=")
        if not eq or key not in base:
            raise SettingError(f"--set {item!r}: expected NAME=VALUE with NAME one of "
                               f"{', '.join(sorted(base))}")  # fmt: skip
        try:
            base[key] = json.loads(value)
        except json.JSONDecodeError:
            raise SettingError(f"--set {item!r}: value must be JSON (a number, [a, b], ...)") from None
    return GPSettings.from_dict(base)


def _regimes(items: Sequence[str] | None) -> dict[str, str]:
    from jetfdi.detection import DEFAULT_REGIMES, TrainingError, parse_regimes

    out = dict(DEFAULT_REGIMES)
    for item in items or []:
        phase, eq, spec = item.partition("=")
        if not eq or phase not in out:
            raise TrainingError(f"--regimes {item!r}: expected PHASE=none or PHASE=COLUMN:e1,e2,...")
        parse_regimes(spec)
        out[phase] = spec
    return out


def _cmd_train(args: argparse.Namespace) -> int:
    """Train detection models (GP) and calibrate thresholds into a bundle."""
    from jetfdi import bundle, detection
    from jetfdi.snapshots import read_csv

    settings = _settings(args)
    table = read_csv(args.data)
    regimes = _regimes(args.regimes)
    cfg = detection.TrainConfig(
        phases=tuple(args.phase or detection.PHASES),
        variants=tuple(args.variant or ("external", "internal")),
        regimes=tuple(regimes.items()),
        n_train=args.n_train,
        train_select=args.train_select,
        restarts=args.restarts,
        seed=args.seed,
        window=args.window,
        threshold_margin=args.threshold_margin,
        settings=settings,
        scheduler=args.scheduler,
    )
    faulty = int((table.fault != "none").sum())
    if faulty:
        print(f"jetfdi train: note: {faulty} faulty rows are not used for detection training",
              file=sys.stderr)  # fmt: skip
    entries = detection.train(table, cfg)
    training = {
        "seed": cfg.seed, "restarts": cfg.restarts, "n_train": cfg.n_train,
        "train_select": cfg.train_select, "window": cfg.window,
        "threshold_margin": cfg.threshold_margin, "settings": settings.to_dict(),
        "regimes": {p: regimes[p] for p in cfg.phases}, "variants": list(cfg.variants),
        "data": [bundle.file_digest(p) for p in args.data],
    }  # fmt: skip
    b = bundle.make_bundle(entries, training)
    bundle.save(args.out, b)
    for e in entries:
        c = e["calibration"]
        print(f"{e['id']}: threshold {e['threshold_K']:.3f} K, calibration max |r| "
              f"{c['max_abs_residual_K']:.3f} K, rmse {c['rmse_K']:.3f} K, thesis-protocol max "
              f"{c['thesis_protocol']['max_error_K']:.3f} K\n    EGT = {e['model']['expression']}")  # fmt: skip
    print(f"wrote {args.out}")
    return 0


def _cmd_retune(args: argparse.Namespace) -> int:
    """Re-fit the constants of a bundle's models on newer data; recalibrate."""
    import numpy as np

    from jetfdi import bundle, detection
    from jetfdi.model import ExplicitModel
    from jetfdi.snapshots import EGT, read_csv

    b = bundle.load(args.bundle)
    table = read_csv(args.data).healthy()
    tr = b["training"]
    n_train = args.n_train or int(tr["n_train"])
    report = []
    for e in b["detection"]["models"]:
        reg = detection.Regime.from_dict(e["regime"])
        rows = table.of_phase(e["phase"])
        rows = rows.select(reg.mask(rows))
        if len(rows) < n_train + 10:
            raise detection.TrainingError(
                f"{e['id']}: {len(rows)} healthy snapshots in the new data; need {n_train + 10}")
        old = ExplicitModel.from_dict(e["model"])
        idx = np.arange(len(rows))
        fit_rows, cal_rows = rows.select(idx < n_train), rows.select(idx >= n_train)
        new = old.refit(fit_rows.matrix(old.inputs), fit_rows.columns[EGT],
                        np.random.default_rng(int(tr["seed"])))  # fmt: skip
        cal = detection.calibrate(
            new, cal_rows.matrix(new.inputs), cal_rows.columns[EGT], int(e["window"]),
            float(tr.get("threshold_margin", 1.0)),
            detection.THESIS_SET_SIZE.get(e["phase"], 100), 15, 20, int(tr["seed"]),
        )  # fmt: skip
        moved = {f"p{k}": {"old": a, "new": c,
                           "relative_change": (c - a) / abs(a) if a else None}
                 for k, (a, c) in enumerate(zip(old.params, new.params, strict=True))}  # fmt: skip
        e["model"] = new.to_dict()
        e["threshold_K"] = cal["threshold_K"]
        e["calibration"] = cal
        e.setdefault("retuned", []).append({
            "data": [bundle.file_digest(p) for p in args.data],
            "constants": moved,
        })  # fmt: skip
        worst = max((abs(m["relative_change"]) for m in moved.values()
                     if m["relative_change"] is not None), default=0.0)  # fmt: skip
        report.append((e["id"], worst, cal["threshold_K"], moved))
    bundle.save(args.out or args.bundle, b)
    for mid, worst, thr, moved in report:
        print(f"{mid}: largest relative constant change {worst:.3%}, new threshold {thr:.3f} K")
        for k, m in moved.items():
            rc = m["relative_change"]
            print(f"    {k}: {m['old']:.9g} -> {m['new']:.9g}"
                  + (f" ({rc:+.3%})" if rc is not None else ""))  # fmt: skip
    print(f"wrote {args.out or args.bundle}")
    return 0


def _cmd_design(args: argparse.Namespace) -> int:
    """Print the simulator's design point as JSON."""
    from jetfdi.engine import Engine

    json.dump(Engine().design, sys.stdout, indent=2, sort_keys=True)
    sys.stdout.write("\n")
    return 0


def _cmd_signatures(args: argparse.Namespace) -> int:
    """Print the fault signature matrix (mean % change per sensor) as JSON."""
    from jetfdi.engine import Engine

    sig = Engine().signatures(args.phase, args.severity, n=args.n, seed=args.seed)
    json.dump(sig, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


def _train_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--data", nargs="+", required=True, metavar="CSV", help="snapshot CSV file(s)")
    p.add_argument("--out", required=True, help="bundle to write (atomically)")
    p.add_argument("--phase", action="append", choices=("takeoff", "cruise"),
                   help="phase(s) to train (default: every phase in the data)")  # fmt: skip
    p.add_argument("--variant", action="append", choices=("external", "internal"),
                   help="input variant(s) (default: both)")  # fmt: skip
    p.add_argument("--regimes", action="append", metavar="PHASE=SPEC",
                   help="operating regimes, e.g. cruise=H_m:6000,9000,11500 (default none)")  # fmt: skip
    p.add_argument("--n-train", type=int, default=20, help="training snapshots (thesis: 20)")
    p.add_argument("--train-select", choices=("spread", "first"), default="spread",
                   help="which snapshots train: spread over the envelope, or the first ones")  # fmt: skip
    p.add_argument("--restarts", type=int, default=2, help="independent GP runs per model")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--window", type=int, default=1, help="residual smoothing window (snapshots)")
    p.add_argument("--threshold-margin", type=float, default=1.0,
                   help="threshold = margin x largest calibration residual statistic")  # fmt: skip
    p.add_argument("--set", action="append", metavar="NAME=VALUE",
                   help="a GP setting (Table 3.2 names, e.g. generations=50)")  # fmt: skip
    p.add_argument("--scheduler", help="Dask scheduler address, or 'serial' (default: local cluster)")


def _retune_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True)
    p.add_argument("--data", nargs="+", required=True, metavar="CSV")
    p.add_argument("--out", help="bundle to write (default: replace --bundle atomically)")
    p.add_argument("--n-train", type=int, help="snapshots to re-fit on (default: the bundle's)")


def _signature_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--phase", choices=("takeoff", "cruise"), required=True)
    p.add_argument("--severity", type=float, required=True, help="percent, 0-10")
    p.add_argument("--n", type=int, default=100, help="operating points averaged")
    p.add_argument("--seed", type=int, default=1)


Command = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]

COMMANDS: list[Command] = [
    ("train", _train_args, _cmd_train),
    ("retune", _retune_args, _cmd_retune),
    ("design", lambda p: None, _cmd_design),
    ("signatures", _signature_args, _cmd_signatures),
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jetfdi", description=__doc__)
    parser.add_argument("--version", action="version", version=f"jetfdi {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, add_args, run in COMMANDS:
        doc = (run.__doc__ or "").strip()
        p = sub.add_parser(name, help=doc or None, description=doc or None)
        add_args(p)
        p.set_defaults(run=run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        rc: int = args.run(args)
    except InputErrors as exc:
        print(f"jetfdi {args.command}: error: {exc}", file=sys.stderr)
        return 1
    return rc


if __name__ == "__main__":
    sys.exit(main())
