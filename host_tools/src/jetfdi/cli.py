"""The jetfdi command: train, retune, evaluate, codegen, and simulator helpers.

Errors in the user's input (data, bundle, settings) print one line naming
the file, line or setting and exit 1; nothing is written on failure. This
module only parses and prints: the work is in jetfdi.training (train),
jetfdi.retune, jetfdi.file_evaluation and jetfdi.studies (evaluate); the
text printed is jetfdi.report's.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

from jetfdi import __version__

InputErrors: tuple[type[Exception], ...] = (ValueError, OSError, RuntimeError)
# Exit statuses: 0 done; 1 a data or option error (one line naming the file,
# line, field or option); 2 a usage error (argparse); 130 interrupted (Ctrl-C).
EXIT_INTERRUPTED = 130


def _settings(args: argparse.Namespace) -> Any:
    """The detection GP settings: the defaults with each --set applied."""
    from jetfdi.gp.settings import GPSettings

    return _apply_settings(GPSettings(), args.set, "--set")


def _apply_settings(base_settings: Any, items: Sequence[str] | None, flag: str) -> Any:
    """``base_settings`` with every NAME=VALUE of ``flag`` applied (values JSON), validated."""
    from jetfdi.gp.settings import GPSettings, SettingError

    base = base_settings.to_dict()
    for item in items or []:
        key, eq, value = item.partition("=")
        if not eq or key not in base:
            raise SettingError(
                f"{flag} {item!r}: expected NAME=VALUE with NAME one of {', '.join(sorted(base))}"
            )
        try:
            base[key] = json.loads(value)
        except json.JSONDecodeError:
            raise SettingError(
                f"{flag} {item!r}: value must be JSON (a number, [a, b], ...)"
            ) from None
    return GPSettings.from_dict(base)


def _regimes(items: Sequence[str] | None) -> dict[str, str]:
    from jetfdi.methods.egt_models.train import DEFAULT_REGIMES
    from jetfdi.regimes import parse_regimes
    from jetfdi.train_config import TrainingError

    out: dict[str, str] = {}
    for item in items or []:
        phase, eq, spec = item.partition("=")
        if not eq or phase not in DEFAULT_REGIMES:
            raise TrainingError(
                f"--regimes {item!r}: expected PHASE=none or PHASE=LEVEL[/LEVEL...], "
                "LEVEL = COLUMN:e1,e2,... or COLUMN:q=K"
            )
        parse_regimes(spec)
        out[phase] = spec
    return out


def _budget(args: argparse.Namespace, default: Any = None) -> Any:
    from jetfdi.calibration import Budget

    base = default or Budget()
    return Budget(
        args.false_alarm_rate if args.false_alarm_rate is not None else base.per_sequence,
        args.sequence_flights if args.sequence_flights is not None else base.sequence_flights,
        args.threshold_rule or base.rule,
        args.threshold_margin if args.threshold_margin is not None else base.margin,
    )


def _check_common(args: argparse.Namespace) -> None:
    """Option values every command shares, checked before any work starts."""
    from jetfdi.engine import MODELS

    for name in ("seed", "calibration_flights", "sequences", "healthy_sequences"):
        v = getattr(args, name, None)
        if v is not None and (v < 0 or (name != "seed" and v < 1)):
            flag = "--" + name.replace("_", "-")
            raise ValueError(f"{flag} {v}: must be {'>= 0' if name == 'seed' else '>= 1'}")
    from jetfdi.bundle_fields import MAX_WINDOW

    for name in ("window", "isolation_window"):
        v = getattr(args, name, None)
        if v is not None and not 1 <= v <= MAX_WINDOW:
            flag = "--" + name.replace("_", "-")
            raise ValueError(f"{flag} {v}: must be 1 to {MAX_WINDOW} snapshots")
    engine = getattr(args, "engine", None)
    if engine is not None and engine not in MODELS:
        from jetfdi.engine import Engine, is_engine_file

        if not is_engine_file(engine):
            raise ValueError(
                f"--engine {engine!r}: one of {', '.join(MODELS)}, or an engine file's path"
            )
        Engine(engine)  # read and sized now: a bad file is one line before any work
    if getattr(args, "calibration", None) == "simulator" and args.sensor_noise is None:
        raise ValueError(
            "--calibration simulator needs --sensor-noise none|default: the noise of the "
            "flights it draws must be that of the data the bundle will judge (engine_sim "
            "generate adds the default noise unless given --noise none)"
        )
    plots = getattr(args, "plots", None)
    if plots is not None:
        from pathlib import Path

        if Path(plots).exists() and not Path(plots).is_dir():
            raise ValueError(f"--plots {plots}: exists and is not a directory")


def _cmd_train(args: argparse.Namespace) -> int:
    """Train a bundle: each phase's detector (calibrated for the budget) and isolator."""
    from jetfdi import report, train_config
    from jetfdi.detector import selftest
    from jetfdi.outputs import check_output_path
    from jetfdi.snapshots import PHASES, read_csv
    from jetfdi.training import TrainRequest, train_bundle

    _check_common(args)
    _check_isolation_options(args)
    check_output_path(args.out, args.data)
    settings = _settings(args)
    budget = _budget(args)
    table = read_csv(args.data)
    regimes = _regimes(args.regimes)
    cfg = train_config.TrainConfig(
        phases=tuple(args.phase or PHASES),
        variants=tuple(args.variant or ("external", "internal")),
        regimes=tuple(regimes.items()),
        min_regime_rows=args.min_regime_rows,
        n_train=args.n_train,
        train_select=args.train_select,
        restarts=args.restarts,
        seed=args.seed,
        window=args.window,
        budget=budget,
        calibration=args.calibration,
        engine=args.engine,
        sensor_noise=args.sensor_noise or "none",
        calibration_flights=args.calibration_flights,
        settings=settings,
        scheduler=args.scheduler,
        correction=args.correction,
    )
    req = TrainRequest(
        cfg, _isolation_config(args), args.isolation, args.detection_method, args.isolation_method
    )
    trained = train_bundle(
        table,
        [str(p) for p in args.data],
        req,
        inform=lambda text: print(f"jetfdi train: note: {text}", file=sys.stderr),
    )
    b = trained.bundle
    selftest.save(args.out, b, args.data)
    _print(report.phases_text(b.phases, budget))
    _print(report.isolation_text(b.isolation))
    for n in trained.notes:
        print(report.note(n), file=sys.stderr)
    print(f"wrote {args.out}")
    return 0


def _print(lines: Sequence[str]) -> None:
    for line in lines:
        print(line)


def _check_isolation_options(args: argparse.Namespace) -> None:
    """Isolation options that would be ignored, refused before any work."""
    if args.isolation == "none" and args.isolation_method != "auto":
        raise ValueError(
            f"--isolation-method {args.isolation_method} with --isolation none: nothing to isolate"
        )
    from jetfdi.bundle import isolation_for

    used = isolation_for(args.detection_method, args.isolation_method)
    if args.signature_terms != "auto" and used != "signatures":
        raise ValueError(f"--signature-terms {args.signature_terms}: signatures only, not {used}")


def _isolation_config(args: argparse.Namespace) -> Any:
    from jetfdi.train_config import INDEX_SETTINGS, IsolationConfig

    settings = _apply_settings(INDEX_SETTINGS, args.isolation_set, "--isolation-set")
    return IsolationConfig(
        objective=args.isolation_objective,
        window=args.isolation_window,
        settings=settings,
        seed=args.seed,
        scheduler=args.scheduler,
        signature_terms=args.signature_terms,
    )


def _cmd_retune(args: argparse.Namespace) -> int:
    """Re-fit a bundle's constants on newer data (or keep them); recalibrate its thresholds."""
    from jetfdi import report
    from jetfdi.detector import selftest
    from jetfdi.outputs import check_output_path, file_digest
    from jetfdi.retune import retune
    from jetfdi.snapshots import read_csv
    from jetfdi.train_config import RetuneConfig

    _check_common(args)
    out = args.out or args.bundle
    if args.out:  # replacing the bundle itself is what no --out does; any other input is not
        same = os.path.exists(out) and os.path.samefile(out, args.bundle)
        check_output_path(out, (args.data or []) if same else [args.bundle, *(args.data or [])])
    b = selftest.load(args.bundle)
    table = read_csv(args.data) if args.data else None
    cfg = RetuneConfig(
        keep_constants=args.keep_constants,
        n_train=args.n_train,
        window=args.window,
        budget=_budget(args, b.calibration.budget),
        calibration=args.calibration,
        engine=args.engine,
        sensor_noise=args.sensor_noise or "none",
        flights=args.calibration_flights,
        seed=args.seed,
    )
    res = retune(b, table, cfg, [file_digest(p) for p in args.data or []])
    selftest.save(out, res.bundle, args.data or [])
    for m in res.moves:
        print(f"{m.model}: largest relative constant change {m.largest_relative():.3%}")
        for k, (a, c) in enumerate(zip(m.old, m.new, strict=True)):
            rel = f" ({(c - a) / abs(a):+.3%})" if a else ""
            print(f"    p{k}: {a:.9g} -> {c:.9g}{rel}")
    _print(report.phases_text(res.bundle.phases, res.bundle.calibration.budget))
    for n in res.notes:
        print(report.note(n), file=sys.stderr)
    print(f"wrote {out}")
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    """Detection figures of a bundle, on snapshot files and/or the simulator."""
    from pathlib import Path

    from jetfdi.detector import selftest
    from jetfdi.outputs import atomic_write_text, check_output_path, file_digest
    from jetfdi.report import evaluation_text
    from jetfdi.snapshots import FAULTS, PHASES, read_csv

    if not (args.data or args.simulate):
        raise ValueError("give --data CSV... and/or --simulate")
    _check_common(args)
    if args.out:
        check_output_path(args.out, [args.bundle, *(args.data or [])])
    b = selftest.load(args.bundle)
    report: dict[str, Any] = {"bundle": file_digest(args.bundle)}
    tables = []
    if args.data:
        from jetfdi.file_evaluation import evaluate_files

        tables = [(str(p), read_csv([p])) for p in args.data]
        report["files"] = evaluate_files(b, tables)
    if args.simulate:
        from jetfdi.studies import SimConfig, evaluate_simulated

        cal = b.calibration
        noise = args.noise or (
            cal.sensor_noise if cal.sensor_noise in ("none", "default") else "none"
        )
        cfg = SimConfig(
            phases=tuple(args.phase or PHASES),
            noise=noise == "default",
            engine=args.engine or cal.engine or "reference",
            sequences=args.sequences,
            healthy_sequences=args.healthy_sequences,
            seed=args.seed,
            faults=tuple(args.fault or FAULTS[1:]),
            oracle=not args.no_oracle,
            scheduler=args.scheduler,
        )
        for f in cfg.faults:
            if f not in FAULTS[1:]:
                raise ValueError(f"--fault {f!r}: one of {', '.join(FAULTS[1:])}")
        if cfg.sequences < 1 or cfg.healthy_sequences < 1:
            raise ValueError("--sequences and --healthy-sequences must be at least 1")
        if not args.isolation_only:
            report["simulated"] = evaluate_simulated(b, cfg)
        if b.isolation:
            from jetfdi.isolation_evaluation import IsoStudyConfig, evaluate_isolation

            report["isolation"] = evaluate_isolation(
                b,
                IsoStudyConfig(
                    phases=cfg.phases,
                    noise=cfg.noise,
                    engine=cfg.engine,
                    sequences=args.isolation_sequences,
                    seed=args.seed,
                    baselines=not args.no_baselines,
                ),
            )
    text = json.dumps(report, indent=1, sort_keys=True) + "\n"
    if args.out:
        atomic_write_text(args.out, text)
    if args.json:
        sys.stdout.write(text)
    else:
        _print(evaluation_text(report))
    if args.plots:
        from jetfdi import plots

        tables_ = tables if args.data else []
        for p in plots.all_figures(b, report, Path(args.plots), tables_):
            print(f"plot: {p}", file=sys.stderr)
        if args.simulate and b.isolation:
            noisy = report.get("isolation", {}).get("noise") == "default"
            for p in plots.isolation_figures(b, Path(args.plots), noise=noisy):
                print(f"plot: {p}", file=sys.stderr)
    return 0


def _cmd_design(args: argparse.Namespace) -> int:
    """Print the simulator's design point as JSON."""
    from jetfdi.engine import Engine

    json.dump(Engine(args.engine).design, sys.stdout, indent=2, sort_keys=True)
    sys.stdout.write("\n")
    return 0


def _cmd_signatures(args: argparse.Namespace) -> int:
    """Print the fault signature matrix (mean percent change per sensor) as JSON."""
    from jetfdi.engine import Engine

    _check_common(args)
    if not 0.0 < args.severity <= 10.0:
        raise ValueError(f"--severity {args.severity:g}: percent in (0, 10]")
    if args.n < 1:
        raise ValueError(f"--n {args.n}: must be >= 1")
    sig = Engine(args.engine).signatures(args.phase, args.severity, n=args.n, seed=args.seed)
    json.dump(sig, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


def _cmd_fault_tree(args: argparse.Namespace) -> int:
    """The fault tree from signature correlation (thesis 4.2.1): counts and splits."""
    from jetfdi import fault_effects
    from jetfdi.methods.fault_tree import tree as fault_tree
    from jetfdi.snapshots import read_csv

    _check_common(args)
    if not 0.0 < args.threshold < 1.0:
        raise ValueError(f"--threshold {args.threshold}: a correlation in (0, 1)")
    if args.data:
        sig = fault_effects.table_signatures(read_csv(args.data), args.phase)
    else:
        if not 0.0 < args.severity <= 10.0:
            raise ValueError(f"--severity {args.severity:g}: percent in (0, 10]")
        sig = fault_effects.simulated_signatures(args.phase, args.severity, engine=args.engine)
    C = fault_tree.counts(sig, args.threshold)
    nodes = fault_tree.build_tree(sig.faults, C)
    if args.json:
        json.dump(
            {
                "faults": list(sig.faults),
                "source": sig.source,
                "threshold": args.threshold,
                "counts": C.astype(int).tolist(),
                "nodes": [{"a": list(n.a), "b": list(n.b)} for n in nodes],
            },
            sys.stdout,
            indent=1,
        )
        sys.stdout.write("\n")
        return 0
    print(f"highly correlated variables per fault pair (> {args.threshold:g}; {sig.source}):")
    print("".ljust(9) + "".join(f.rjust(9) for f in sig.faults))
    for f, row in zip(sig.faults, C, strict=True):
        print(f.ljust(9) + "".join(f"{int(v):9d}" for v in row))
    print(fault_tree.describe(nodes))
    return 0


# ---- arguments ---------------------------------------------------------------------
def _engine_arg(p: argparse.ArgumentParser, default: str | None = "reference") -> None:
    from jetfdi.engine import MODELS

    p.add_argument(
        "--engine",
        default=default,
        help=f"libengine model of the built-in simulator: {', '.join(MODELS)}, or an engine "
        'file (a path: libengine/README.md, "Engine files")'
        + (f" (default {default})" if default else ""),
    )


def _calibration_args(p: argparse.ArgumentParser, defaults: bool) -> None:
    """Threshold options shared by train and retune (retune: None = the bundle's)."""
    p.add_argument(
        "--false-alarm-rate",
        type=float,
        default=None,
        help="budget: the fraction of healthy sequences a phase may alarm on (default 0.01)",
    )
    p.add_argument(
        "--sequence-flights",
        type=int,
        default=None,
        help="flights in the sequence the budget is stated for (default 100)",
    )
    p.add_argument(
        "--threshold-rule",
        choices=("rate", "thesis-max"),
        default=None,
        help="rate: thresholds for the budget (default); thesis-max: the largest healthy "
        "statistic x --threshold-margin (thesis 3.2.1.3)",
    )
    p.add_argument("--threshold-margin", type=float, default=None, help="thesis-max only (>= 1)")
    p.add_argument(
        "--calibration",
        choices=("data", "simulator"),
        default="data",
        help="where the healthy statistics come from: the data's rows (default), or as many "
        "flights of the built-in simulator as the budget needs",
    )
    _engine_arg(p)
    p.add_argument(
        "--sensor-noise",
        choices=("none", "default"),
        default=None,
        help="simulator sensor noise for --calibration simulator (required with it)",
    )
    p.add_argument(
        "--calibration-flights",
        type=int,
        default=None,
        help="simulated calibration flights per phase (default: as many as the budget needs)",
    )
    p.add_argument(
        "--window",
        type=int,
        default=1 if defaults else None,
        help="residual smoothing window (snapshots)",
    )


def _train_args(p: argparse.ArgumentParser) -> None:
    from jetfdi.methods.egt_models.train import DEFAULT_REGIMES
    from jetfdi.train_config import DEFAULT_MIN_REGIME_ROWS
    from jetfdi.training import DETECTION_TRAINERS, ISOLATION_TRAINERS

    p.add_argument("--data", nargs="+", required=True, metavar="CSV", help="snapshot CSV file(s)")
    p.add_argument(
        "--out", required=True, help="bundle to write (atomically; a new path or a regular file)"
    )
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
        + ", ".join(f"{k}={v}" for k, v in DEFAULT_REGIMES.items())
        + ", with fewer regimes where the data cannot fill them",
    )
    p.add_argument(
        "--min-regime-rows",
        type=int,
        default=DEFAULT_MIN_REGIME_ROWS,
        help="healthy rows each default regime needs, else fewer regimes are used",
    )
    p.add_argument("--n-train", type=int, default=20, help="training snapshots (thesis: 20)")
    p.add_argument(
        "--train-select",
        choices=("spread", "first"),
        default="spread",
        help="which snapshots train: spread over the envelope, or the first ones",
    )
    p.add_argument("--restarts", type=int, default=2, help="independent GP runs per model")
    p.add_argument("--seed", type=int, default=0, help="seed of the GP runs (>= 0)")
    _calibration_args(p, defaults=True)
    p.add_argument(
        "--isolation",
        choices=("auto", "data", "simulator", "none"),
        default="auto",
        help="fault isolation training sets: the files' fault-labelled rows (data), drawn "
        "from libengine (simulator), or none; auto: data when the files have such rows",
    )
    p.add_argument(
        "--detection-method",
        choices=tuple(DETECTION_TRAINERS),
        default="residual_vector",
        help="how each phase detects: residual_vector (default: every sensor's healthy "
        "reference, one whitened statistic), egt_models (the thesis's GP formulas of EGT)",
    )
    p.add_argument(
        "--correction",
        choices=("auto", "none", "standard-day"),
        default="auto",
        help="residual_vector's references on measured inputs (none) or standard-day "
        "corrected ones (jetfdi.corrected); auto: whichever fits better out of fold",
    )
    p.add_argument(
        "--isolation-method",
        choices=("auto", *ISOLATION_TRAINERS),
        default="auto",
        help="how each phase isolates: signatures (each fault's residual signature, weighted "
        "least squares, severity, unknown), fault_tree (the thesis's tree of GP fault "
        "indices); auto: signatures with residual_vector detection, else fault_tree",
    )
    p.add_argument(
        "--signature-terms",
        choices=("auto", "constant", "linear"),
        default="auto",
        help="signatures: constant, or linear in the operating point; auto: linear only "
        "where its training windows show it pays (a constant one is a quarter of the tables)",
    )
    p.add_argument(
        "--isolation-objective",
        choices=("margin", "thesis"),
        default="margin",
        help="fault index loss: margin (ours, scale-invariant) or thesis (eq. 4.1.2)",
    )
    p.add_argument("--isolation-window", type=int, default=15, help="isolation window (thesis: 15)")
    p.add_argument(
        "--isolation-set",
        action="append",
        metavar="NAME=VALUE",
        help="a GP setting of the fault index runs (e.g. generations=20)",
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


def _retune_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True, help="the bundle to retune")
    p.add_argument("--data", nargs="+", metavar="CSV", help="newer snapshot files")
    p.add_argument("--out", help="bundle to write (default: replace --bundle atomically)")
    p.add_argument("--n-train", type=int, help="snapshots to re-fit on (default: the bundle's)")
    p.add_argument(
        "--keep-constants",
        action="store_true",
        help="keep the constants; recalibrate the thresholds on all the healthy rows",
    )
    p.add_argument("--seed", type=int, default=0, help="simulator seed for --calibration simulator")
    _calibration_args(p, defaults=False)


def _evaluate_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True, help="the bundle to evaluate")
    p.add_argument(
        "--data",
        nargs="+",
        metavar="CSV",
        help="snapshot files, each one sequence (healthy, or faulty from its first faulty row)",
    )
    p.add_argument(
        "--simulate",
        action="store_true",
        help="run the thesis studies on libengine with the bundle's thresholds",
    )
    p.add_argument(
        "--phase", action="append", choices=("takeoff", "cruise"), help="--simulate: phases"
    )
    p.add_argument(
        "--fault", action="append", help="--simulate: faults to study (default: all eight)"
    )
    p.add_argument(
        "--noise",
        choices=("none", "default"),
        help="simulated sensor noise (default: what the bundle was calibrated for)",
    )
    _engine_arg(p, default=None)
    p.add_argument(
        "--sequences",
        type=int,
        default=200,
        help="healthy and faulty sequences per cell (large protocol)",
    )
    p.add_argument(
        "--healthy-sequences",
        type=int,
        default=5000,
        help="healthy sequences for the measured false-alarm rates (default 5000)",
    )
    p.add_argument(
        "--no-oracle", action="store_true", help="--simulate: skip the simulator-oracle detector"
    )
    p.add_argument(
        "--isolation-sequences",
        type=int,
        default=50,
        help="--simulate: isolation sequences per fault and protocol (default 50)",
    )
    p.add_argument(
        "--isolation-only", action="store_true", help="--simulate: skip the detection studies"
    )
    p.add_argument(
        "--no-baselines", action="store_true", help="--simulate: skip the isolation baselines"
    )
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--scheduler", help="Dask scheduler address, or 'serial'")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--out", help="also write the JSON report here")
    p.add_argument("--plots", metavar="DIR", help="write PNG figures here")


def _signature_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--phase", choices=("takeoff", "cruise"), required=True)
    p.add_argument("--severity", type=float, required=True, help="percent, 0-10")
    p.add_argument("--n", type=int, default=100, help="operating points averaged")
    p.add_argument("--seed", type=int, default=1)
    _engine_arg(p)


Command = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]


def _fault_tree_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--phase", choices=("takeoff", "cruise"), required=True)
    p.add_argument(
        "--data",
        nargs="+",
        metavar="CSV",
        help="healthy and faulty snapshot rows (default: simulate exact healthy twins)",
    )
    p.add_argument("--severity", type=float, default=2.0, help="simulated fault size, percent")
    p.add_argument("--threshold", type=float, default=0.8, help="correlation counted as high")
    p.add_argument("--json", action="store_true")
    _engine_arg(p)


def _key_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, help="the key file to write (new; mode 0600)")


def _cmd_keygen(args: argparse.Namespace) -> int:
    """Write a new random key for signing bundles (HMAC-SHA256, 32 bytes)."""
    from jetfdi.bundle import signing
    from jetfdi.outputs import atomic_write_text, check_output_path

    if os.path.lexists(args.out):
        raise ValueError(f"--out {args.out}: exists; a key is never overwritten")
    check_output_path(args.out)
    atomic_write_text(args.out, signing.new_key(), mode=0o600, new=True)
    print(f"wrote {args.out} (keep it secret: whoever holds it can sign bundles)")
    return 0


def _sign_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True, help="the model bundle to sign")
    p.add_argument("--key", required=True, help="the key file (jetfdi keygen)")
    p.add_argument("--out", help="the signature file to write (default BUNDLE.sig)")


def _cmd_sign(args: argparse.Namespace) -> int:
    """Sign a bundle with a key (HMAC-SHA256 of its bytes) for codegen --require-signature."""
    from jetfdi import bundle
    from jetfdi.bundle import signing
    from jetfdi.detector import selftest
    from jetfdi.outputs import atomic_write_text, check_output_path

    key = signing.read_key(args.key)
    text = bundle.read_text(args.bundle)
    selftest.loads(text, args.bundle)  # only a bundle that loads is worth a signature
    out = args.out or str(signing.default_signature_path(args.bundle))
    check_output_path(out, [args.bundle, args.key])
    atomic_write_text(out, signing.signature_text(text.encode("utf-8"), key))
    print(f"wrote {out} (key id {signing.key_id(key)})")
    return 0


COMMANDS: list[Command] = [
    ("train", _train_args, _cmd_train),
    ("retune", _retune_args, _cmd_retune),
    ("evaluate", _evaluate_args, _cmd_evaluate),
    ("design", _engine_arg, _cmd_design),
    ("signatures", _signature_args, _cmd_signatures),
    ("fault-tree", _fault_tree_args, _cmd_fault_tree),
    ("keygen", _key_args, _cmd_keygen),
    ("sign", _sign_args, _cmd_sign),
]


def _no_codegen(args: argparse.Namespace) -> int:
    """Emit a bundle as C99 for libfdi (needs the jetfdi-codegen package)."""
    raise RuntimeError(
        "jetfdi codegen needs the codegen package: pip install -e codegen (make does this)"
    )


def plugin_commands() -> list[Command]:
    """Subcommands that other installed packages add (entry points of group
    ``jetfdi.commands``, each a ``(add_args, run)`` pair): ``codegen`` comes
    from jetfdi-codegen this way, so jetfdi itself never imports codegen."""
    from importlib.metadata import entry_points

    found: list[Command] = []
    for ep in sorted(entry_points(group="jetfdi.commands"), key=lambda e: e.name):
        add_args, run = ep.load()
        found.append((ep.name, add_args, run))
    if not any(name == "codegen" for name, _, _ in found):
        found.append(("codegen", lambda p: None, _no_codegen))
    return found


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jetfdi", description=__doc__)
    parser.add_argument("--version", action="version", version=f"jetfdi {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, add_args, run in [*COMMANDS, *plugin_commands()]:
        doc = (run.__doc__ or "").strip()
        p = sub.add_parser(name, help=doc or None, description=doc or None)
        add_args(p)
        p.set_defaults(run=run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        rc: int = args.run(args)
    except BrokenPipeError:  # the reader went away (| head): not the user's error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no error at exit
        return 0
    except InputErrors as exc:
        print(f"jetfdi {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C: outputs are written atomically, so none is half done
        print(f"jetfdi {args.command}: interrupted; nothing half-written", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SystemError as exc:  # numba's compiled code turns a Ctrl-C into this
        if not isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            raise
        print(f"jetfdi {args.command}: interrupted; nothing half-written", file=sys.stderr)
        return EXIT_INTERRUPTED
    return rc


if __name__ == "__main__":
    sys.exit(main())
