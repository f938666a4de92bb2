"""``jetfdi evaluate``: a bundle judged as it ships, on snapshot files and/or
simulated flights."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from jetfdi.cli.options import check_common, engine_arg, print_lines


def add_args(p: argparse.ArgumentParser) -> None:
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
    engine_arg(p, default=None)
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


def run(args: argparse.Namespace) -> int:
    """Detection figures of a bundle, on snapshot files and/or the simulator."""
    from pathlib import Path

    from jetfdi.detector import selftest
    from jetfdi.outputs import atomic_write_text, check_output_path, file_digest
    from jetfdi.report import evaluation_text
    from jetfdi.snapshots import FAULTS, PHASES, read_csv

    if not (args.data or args.simulate):
        raise ValueError("give --data CSV... and/or --simulate")
    check_common(args)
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
        print_lines(evaluation_text(report))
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
