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
            raise SettingError(
                f"--set {item!r}: expected NAME=VALUE with NAME one of {', '.join(sorted(base))}"
            )
        try:
            base[key] = json.loads(value)
        except json.JSONDecodeError:
            raise SettingError(
                f"--set {item!r}: value must be JSON (a number, [a, b], ...)"
            ) from None
    return GPSettings.from_dict(base)


def _regimes(items: Sequence[str] | None) -> dict[str, str]:
    from jetfdi.detection import DEFAULT_REGIMES, TrainingError, parse_regimes

    out = dict(DEFAULT_REGIMES)
    for item in items or []:
        phase, eq, spec = item.partition("=")
        if not eq or phase not in out:
            raise TrainingError(
                f"--regimes {item!r}: expected PHASE=none or PHASE=LEVEL[/LEVEL...], "
                "LEVEL = COLUMN:e1,e2,... or COLUMN:q=K"
            )
        parse_regimes(spec)
        out[phase] = spec
    return out


def _cmd_train(args: argparse.Namespace) -> int:
    """Train detection models (GP) and calibrate thresholds into a bundle."""
    from jetfdi import bundle, detection
    from jetfdi.snapshots import PHASES, read_csv

    settings = _settings(args)
    table = read_csv(args.data)
    regimes = _regimes(args.regimes)
    cfg = detection.TrainConfig(
        phases=tuple(args.phase or PHASES),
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
        print(
            f"jetfdi train: note: {faulty} faulty rows are not used for detection training",
            file=sys.stderr,
        )
    entries = detection.train(table, cfg)
    training = {
        "seed": cfg.seed,
        "restarts": cfg.restarts,
        "n_train": cfg.n_train,
        "train_select": cfg.train_select,
        "window": cfg.window,
        "threshold_margin": cfg.threshold_margin,
        "settings": settings.to_dict(),
        "regimes": {p: regimes[p] for p in cfg.phases},
        "variants": list(cfg.variants),
        "data": [bundle.file_digest(p) for p in args.data],
    }
    b = bundle.make_bundle(entries, training)
    bundle.save(args.out, b)
    for e in entries:
        c = e["calibration"]
        print(
            f"{e['id']}: threshold {e['threshold_K']:.3f} K, calibration max |r| "
            f"{c['max_abs_residual_K']:.3f} K, rmse {c['rmse_K']:.3f} K, thesis-protocol max "
            f"{c['thesis_protocol']['max_error_K']:.3f} K\n    EGT = {e['model']['expression']}"
        )
    _warn_few_calibration_rows(entries)
    print(f"wrote {args.out}")
    return 0


def _warn_few_calibration_rows(entries: Sequence[dict[str, Any]]) -> None:
    """One warning when thresholds from few calibration rows will false-alarm."""
    few = [
        e["calibration"]
        for e in entries
        if e["calibration"]["false_alarm_estimate"]["per_100_flights"] > 0.05
        and e["calibration"]["margin"] <= 1.0
    ]
    if not few:
        return
    rows = [c["rows"] for c in few]
    fa = [c["false_alarm_estimate"]["per_100_flights"] for c in few]
    print(
        f"warning: {len(few)} of {len(entries)} thresholds come from {min(rows)}-{max(rows)} "
        f"calibration rows: expect {min(fa):.0%}-{max(fa):.0%} of healthy 100-flight "
        "sequences to alarm (calibration.false_alarm_estimate). About 2,000 healthy rows per "
        "model give 5 %: add them with `jetfdi retune --keep-constants`, or raise "
        "--threshold-margin",
        file=sys.stderr,
    )


def _cmd_retune(args: argparse.Namespace) -> int:
    """Re-fit the constants of a bundle's models on newer data; recalibrate."""
    # --keep-constants: the same models, thresholds from all the new healthy rows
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
        fit_n = 0 if args.keep_constants else n_train
        if len(rows) < fit_n + 10:
            raise detection.TrainingError(
                f"{e['id']}: {len(rows)} healthy snapshots in the new data; need {fit_n + 10}"
            )
        old = ExplicitModel.from_dict(e["model"])
        idx = np.arange(len(rows))
        fit_rows, cal_rows = rows.select(idx < fit_n), rows.select(idx >= fit_n)
        new = (
            old
            if args.keep_constants
            else old.refit(fit_rows.matrix(old.inputs), fit_rows.columns[EGT])
        )
        cal = detection.calibrate(
            new,
            cal_rows.matrix(new.inputs),
            cal_rows.columns[EGT],
            int(e["window"]),
            float(tr.get("threshold_margin", 1.0)),
            detection.THESIS_SET_SIZE.get(e["phase"], 100),
            15,
            20,
        )
        moved = {
            f"p{k}": {"old": a, "new": c, "relative_change": (c - a) / abs(a) if a else None}
            for k, (a, c) in enumerate(zip(old.params, new.params, strict=True))
        }
        e["model"] = new.to_dict()
        e["threshold_K"] = cal["threshold_K"]
        e["calibration"] = cal
        e.setdefault("retuned", []).append(
            {
                "data": [bundle.file_digest(p) for p in args.data],
                "constants": moved,
                "kept_constants": bool(args.keep_constants),
            }
        )
        worst = max(
            (abs(m["relative_change"]) for m in moved.values() if m["relative_change"] is not None),
            default=0.0,
        )
        report.append((e["id"], worst, cal["threshold_K"], moved))
    bundle.save(args.out or args.bundle, b)
    _warn_few_calibration_rows(b["detection"]["models"])
    for mid, worst, thr, moved in report:
        print(f"{mid}: largest relative constant change {worst:.3%}, new threshold {thr:.3f} K")
        for k, m in moved.items():
            rc = m["relative_change"]
            print(
                f"    {k}: {m['old']:.9g} -> {m['new']:.9g}"
                + (f" ({rc:+.3%})" if rc is not None else "")
            )
    print(f"wrote {args.out or args.bundle}")
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    """Confusion matrices, minimum detectable faults and modelling errors of a bundle."""
    from pathlib import Path

    from jetfdi import bundle, evaluation
    from jetfdi.detection import VARIANTS
    from jetfdi.snapshots import FAULTS, atomic_write_text, read_csv

    b = bundle.load(args.bundle)
    report: dict[str, Any] = {"bundle": bundle.file_digest(args.bundle)}
    if args.data:
        tables = [(str(p), read_csv([p])) for p in args.data]
        report["files"] = evaluation.evaluate_files(b, tables, args.window)
    if args.simulate:
        cfg = evaluation.SimConfig(
            phases=tuple(args.phase or ("takeoff", "cruise")),
            noises=tuple(
                {"none": False, "default": True}[n] for n in (args.noise or ["none", "default"])
            ),
            sequences=args.sequences,
            seed=args.seed,
            windows={False: args.window or 1, True: args.noisy_window},
            faults=tuple(args.fault or FAULTS[1:]),
            oracle=not args.no_oracle,
            scheduler=args.scheduler,
        )
        report["simulated"] = evaluation.evaluate_simulated(b, cfg)
    if not (args.data or args.simulate):
        raise ValueError("give --data CSV... and/or --simulate")
    text = json.dumps(report, indent=1, sort_keys=True, default=float) + "\n"
    if args.out:
        atomic_write_text(args.out, text)
    if args.json:
        sys.stdout.write(text)
    else:
        _print_report(report)
    if args.plots:
        from jetfdi import plots

        out = Path(args.plots)
        out.mkdir(parents=True, exist_ok=True)
        written = []
        for phase in sorted({e["phase"] for e in b["detection"]["models"]}):
            written.append(plots.model_vs_simulator(b, phase, out))
        sim = report.get("simulated")
        if sim:
            p = plots.training_count(sim, out)
            if p:
                written.append(p)
            for phase, ph in sim["phases"].items():
                for nk, cell in ph.items():
                    for variant in cell["detectors"]:
                        if variant not in VARIANTS:  # the oracle, the combination
                            continue
                        sev = {}
                        for f, res in cell["faults"].items():
                            s = res[variant]["large"]["0.70"]["min_detectable_pct"]
                            sev[f] = s if s is not None else 10.0
                        written.append(
                            plots.residual_sequences(
                                b,
                                phase,
                                variant,
                                cell["detectors"][variant],
                                sev,
                                nk == "noise_default",
                                cell["window"],
                                out,
                            )
                        )
        for p in written:
            print(f"plot: {p}", file=sys.stderr)
    return 0


def _fmt(x: float | None, unit: str = " K") -> str:
    return "n/a" if x is None else f"{x:.3f}{unit}"


def _print_report(report: dict[str, Any]) -> None:
    files = report.get("files")
    if files:
        print(f"== {files['sequences']} sequence file(s), bundle thresholds")
        for name, d in files["detectors"].items():
            c = d["confusion"]
            acc = d["accuracy"]
            if "combines" in d:
                head = f"alarm when {' or '.join(d['combines'])} does"
            elif d["threshold_K"] is None:
                head = f"{len(d['regime_thresholds_K'])} regime thresholds"
            else:
                head = f"threshold {d['threshold_K']:.3f} K"
            if "max_abs_residual_K" in d:
                head += f", healthy max |r| {_fmt(d['max_abs_residual_K'])}"
            print(
                f"{name}: {head}; tp {c['tp']} fn {c['fn']} fp {c['fp']} "
                f"tn {c['tn']}, accuracy {'n/a' if acc is None else f'{acc:.1%}'}"
            )
    sim = report.get("simulated")
    if not sim:
        return
    for phase, ph in sim["phases"].items():
        for nk, cell in ph.items():
            print(f"== {phase}, {nk.replace('_', ' ')}, window {cell['window']}")
            for name, d in cell["detectors"].items():
                if "combines" in d:
                    print(
                        f"  {name}: alarm when {' or '.join(d['combines'])} does (healthy "
                        f"false-alarm rate {d['healthy_false_alarm_rate']:.1%})"
                    )
                    continue
                tp = d.get("thesis_protocol", {})
                extra = ""
                if "max_error_K" in tp:
                    extra = f", thesis-protocol max error {tp['max_error_K']:.3f} K"
                if d["threshold_K"] is None:
                    regs = ", ".join(f"{k} {v:.2f}" for k, v in d["regime_thresholds_K"].items())
                    thr_text = f"thresholds per regime (K): {regs}"
                else:
                    thr_text = f"threshold {d['threshold_K']:.3f} K"
                v = d["validation"]
                print(
                    f"  {name}: {thr_text} (validation max |r| {v['max_abs_residual_K']:.3f} K, "
                    f"rmse {v['rmse_K']:.3f} K, healthy false-alarm rate "
                    f"{d['healthy_false_alarm_rate']:.1%}){extra}"
                )
            names = list(cell["detectors"])
            print("  min detectable fault % (large protocol, 70 % / 95 % accuracy):")
            print("    " + "fault".ljust(9) + "".join(n.rjust(18) for n in names))
            for f, res in cell["faults"].items():
                row = []
                for n in names:
                    vals = [res[n]["large"][lv]["min_detectable_pct"] for lv in ("0.70", "0.95")]
                    row.append(" / ".join("-" if v is None else f"{v:g}" for v in vals))
                print("    " + f.ljust(9) + "".join(r.rjust(18) for r in row))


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
    from jetfdi.detection import DEFAULT_REGIMES

    p.add_argument("--data", nargs="+", required=True, metavar="CSV", help="snapshot CSV file(s)")
    p.add_argument("--out", required=True, help="bundle to write (atomically)")
    p.add_argument(
        "--phase",
        action="append",
        choices=("takeoff", "cruise"),
        help="phase(s) to train (default: every phase in the data)",
    )
    p.add_argument(
        "--variant",
        action="append",
        choices=("external", "internal"),
        help="input variant(s) (default: both)",
    )
    p.add_argument(
        "--regimes",
        action="append",
        metavar="PHASE=SPEC",
        help="operating regimes: PHASE=none or levels joined by '/', each COLUMN:e1,e2,... "
        "(band edges) or COLUMN:q=K (K equal-count bands per parent band); default "
        + ", ".join(f"{k}={v}" for k, v in DEFAULT_REGIMES.items()),
    )
    p.add_argument("--n-train", type=int, default=20, help="training snapshots (thesis: 20)")
    p.add_argument(
        "--train-select",
        choices=("spread", "first"),
        default="spread",
        help="which snapshots train: spread over the envelope, or the first ones",
    )
    p.add_argument("--restarts", type=int, default=2, help="independent GP runs per model")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--window", type=int, default=1, help="residual smoothing window (snapshots)")
    p.add_argument(
        "--threshold-margin",
        type=float,
        default=1.0,
        help="threshold = margin x largest calibration residual statistic",
    )
    p.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        help="a GP setting (Table 3.2 names, e.g. generations=50)",
    )
    p.add_argument(
        "--scheduler", help="Dask scheduler address, or 'serial' (default: local cluster)"
    )


def _evaluate_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True)
    p.add_argument(
        "--data",
        nargs="+",
        metavar="CSV",
        help="snapshot files, each one sequence (healthy, or faulty from its first faulty row)",
    )
    p.add_argument(
        "--simulate",
        action="store_true",
        help="run the thesis studies on libengine: validation sets, detection sequences, oracle",
    )
    p.add_argument("--phase", action="append", choices=("takeoff", "cruise"))
    p.add_argument("--fault", action="append", help="faults to study (default: all eight)")
    p.add_argument("--noise", action="append", choices=("none", "default"))
    p.add_argument(
        "--sequences",
        type=int,
        default=200,
        help="healthy and faulty sequences per cell (large protocol)",
    )
    p.add_argument("--window", type=int, help="smoothing window without noise (default 1 / bundle)")
    p.add_argument("--noisy-window", type=int, default=10, help="smoothing window with noise")
    p.add_argument("--no-oracle", action="store_true")
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--scheduler", help="Dask scheduler address, or 'serial'")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--out", help="also write the JSON report here")
    p.add_argument("--plots", metavar="DIR", help="write PNG figures here")


def _retune_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True)
    p.add_argument("--data", nargs="+", required=True, metavar="CSV")
    p.add_argument("--out", help="bundle to write (default: replace --bundle atomically)")
    p.add_argument("--n-train", type=int, help="snapshots to re-fit on (default: the bundle's)")
    p.add_argument(
        "--keep-constants",
        action="store_true",
        help="keep the constants too; recalibrate the thresholds on all the healthy rows "
        "(more healthy snapshots: thresholds that false-alarm less)",
    )


def _signature_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--phase", choices=("takeoff", "cruise"), required=True)
    p.add_argument("--severity", type=float, required=True, help="percent, 0-10")
    p.add_argument("--n", type=int, default=100, help="operating points averaged")
    p.add_argument("--seed", type=int, default=1)


Command = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]

COMMANDS: list[Command] = [
    ("train", _train_args, _cmd_train),
    ("retune", _retune_args, _cmd_retune),
    ("evaluate", _evaluate_args, _cmd_evaluate),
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
