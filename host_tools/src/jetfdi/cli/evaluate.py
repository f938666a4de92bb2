"""``jetfdi evaluate``: a bundle judged as it ships, on snapshot files and/or
simulated flights."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from jetfdi.cli.options import (
    check_common,
    check_scheduler,
    engine_arg,
    print_lines,
    refuse_given,
)

SIMULATE_ONLY = (
    "phase",
    "fault",
    "noise",
    "engine",
    "sequences",
    "healthy_sequences",
    "no_oracle",
    "isolation_sequences",
    "isolation_only",
    "no_baselines",
    "seed",
    "scheduler",
)
DETECTION_STUDIES = ("fault", "sequences", "healthy_sequences", "no_oracle")
ISOLATION_STUDIES = ("isolation_only", "isolation_sequences", "no_baselines")


def simulated_noise(asked: str | None, calibrated: str) -> tuple[str, str]:
    """The sensor noise of --simulate's flights, and why: the user's, else
    the noise the bundle's thresholds were calibrated for, else (a bundle
    calibrated on the user's data, whose noise it cannot know) the
    simulator's default noise, as engine_sim generate adds it."""
    if asked is not None:
        return asked, "--noise"
    if calibrated in ("none", "default"):
        return calibrated, "the noise the bundle was calibrated for; --noise to choose"
    return "default", (
        "the simulator's default: the bundle was calibrated on data, whose noise it does not "
        "record; --noise none|default to choose"
    )


def add_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True, help="the bundle to evaluate")
    p.add_argument(
        "--data",
        nargs="+",
        metavar="CSV",
        help="snapshot files, each one sequence (healthy, or faulty from its first faulty row); "
        "repeated, each adds its files",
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
        "--fault",
        action="append",
        help="--simulate: a fault of the detection studies (once per fault; default: all eight)",
    )
    p.add_argument(
        "--noise",
        choices=("none", "default"),
        help="--simulate: the simulated sensor noise (default: the noise the bundle's "
        "thresholds were calibrated for when it records one, else the simulator's default "
        "noise, as engine_sim generate adds; the printout says which); --fleet-simulate: "
        "none flies a noise-free fleet (default: the simulator's default noise)",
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
    p.add_argument("--seed", type=int, default=1000, help="--simulate: the simulator's seed")
    p.add_argument("--scheduler", help="--simulate: Dask scheduler address, or 'serial'")
    p.add_argument(
        "--fleet",
        nargs="+",
        metavar="PATH",
        help="a fleet's rows (engine_sim fleet): Parquet or CSV files of whole engines, or "
        "directories of them, each a partition; judged engine by engine and flight by flight "
        "(ProDiMES's figures) on Dask workers; repeated, each adds its paths",
    )
    p.add_argument(
        "--fleet-simulate",
        nargs=2,
        type=int,
        metavar=("ENGINES", "FLIGHTS"),
        help="a simulated fleet (libengine's defaults, --engine, --seed) judged as --fleet, "
        "flown inside the workers",
    )
    p.add_argument("--workers", type=int, help="--fleet: local Dask workers (default: the cores)")
    p.add_argument(
        "--sensor-out",
        metavar="SENSOR",
        help="--fleet: judge with this watched sensor declared failed from the first flight "
        "(libfdi's fdi_sensor_out: its column is not read; the bundle must be tracked)",
    )
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--out", help="also write the JSON report here")
    p.add_argument("--plots", metavar="DIR", help="write PNG figures here")


def run(args: argparse.Namespace) -> int:
    """Detection figures of a bundle, on snapshot files and/or the simulator."""
    from pathlib import Path

    from jetfdi.detector import selftest
    from jetfdi.outputs import check_output_path, file_digest
    from jetfdi.report import evaluation_text
    from jetfdi.snapshots import FAULTS, PHASES, read_csv

    if args.fleet or args.fleet_simulate:
        return _fleet(args)
    refuse_given(args, ("workers", "sensor_out"), "only with --fleet or --fleet-simulate")
    if not (args.data or args.simulate):
        raise ValueError("give --data CSV... and/or --simulate, or --fleet")
    check_common(args)
    for f in args.fault or []:
        if f not in FAULTS[1:]:
            raise ValueError(f"--fault {f!r}: one of {', '.join(FAULTS[1:])}")
    if args.isolation_sequences < 1:
        raise ValueError(f"--isolation-sequences {args.isolation_sequences}: must be >= 1")
    if not args.simulate:
        refuse_given(
            args,
            SIMULATE_ONLY,
            "a --simulate option: --data files are judged as they are, nothing is simulated "
            "(add --simulate for the simulated studies)",
        )
    elif args.isolation_only:
        refuse_given(
            args,
            DETECTION_STUDIES,
            "an option of the detection studies, which --isolation-only skips",
        )
    if args.out:
        check_output_path(args.out, [args.bundle, *(args.data or [])])
    b = selftest.load(args.bundle)
    if args.simulate and not b.isolation:
        refuse_given(args, ISOLATION_STUDIES, f"{args.bundle} has no isolation: nothing to isolate")
    check_scheduler(args)
    report: dict[str, Any] = {"bundle": file_digest(args.bundle)}
    tables = []
    if args.data:
        from jetfdi.file_evaluation import evaluate_files

        tables = [(str(p), read_csv([p])) for p in args.data]
        report["files"] = evaluate_files(b, tables)
    if args.simulate:
        from jetfdi.studies import SimConfig, evaluate_simulated

        cal = b.calibration
        noise, why = simulated_noise(args.noise, cal.sensor_noise)
        print(f"jetfdi evaluate: note: --simulate: sensor noise {noise} ({why})", file=sys.stderr)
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
        for part in ("simulated", "isolation"):
            if part in report:
                report[part]["noise_chosen_by"] = why
    _report(args, report, evaluation_text(report))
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


FLEET_REFUSED = ("data", "simulate", "phase", "fault", "no_oracle",
                 "isolation_only", "no_baselines")  # fmt: skip


def _fleet(args: argparse.Namespace) -> int:
    """``--fleet`` / ``--fleet-simulate``: ProDiMES's figures of a fleet."""
    from pathlib import Path

    from jetfdi.detector import selftest
    from jetfdi.fleet_scale import evaluate_fleet, fleet_paths, simulated_sources
    from jetfdi.outputs import check_output_path, file_digest
    from jetfdi.report import fleet_text

    refuse_given(args, FLEET_REFUSED, "not with --fleet (a fleet's rows are judged as they are)")
    if args.fleet and args.fleet_simulate:
        raise ValueError("--fleet and --fleet-simulate: one fleet at a time")
    check_common(args)
    check_scheduler(args)
    sources: list[Any]
    if args.fleet:
        refuse_given(args, ("noise",), "not with --fleet (the files' noise is theirs)")
        sources = fleet_paths(args.fleet)
        if args.out:
            check_output_path(args.out, [args.bundle, *sources])
    else:
        engines, flights = args.fleet_simulate
        if engines < 1 or flights < 2:
            raise ValueError(f"--fleet-simulate {engines} {flights}: engines >= 1, flights >= 2")
        sources = simulated_sources(args.engine or "reference", engines, flights, args.seed,
                                    noise=args.noise != "none")  # fmt: skip
        if args.out:
            check_output_path(args.out, [args.bundle])
    b = selftest.load(args.bundle)
    if args.sensor_out is not None:
        _check_sensor_out(b, args.sensor_out)
    report: dict[str, Any] = {"bundle": file_digest(args.bundle)}
    report["fleet"] = evaluate_fleet(b, sources, args.scheduler, args.workers, args.sensor_out)
    if args.sensor_out is not None:
        report["sensor_out"] = args.sensor_out
    _report(args, report, fleet_text(report["fleet"]))
    if args.plots:
        from jetfdi.plots import fleet_figures

        for p in fleet_figures(report["fleet"], Path(args.plots)):
            print(f"plot: {p}", file=sys.stderr)
    return 0


def _check_sensor_out(b: Any, sensor: str) -> None:
    """--sensor-out: a sensor every phase of the bundle can declare failed
    (one line naming why not)."""
    from jetfdi.detector import PhaseDetector

    for p in b.phases:
        try:
            PhaseDetector(p, b.isolation_of(p.phase)).sensor_out(sensor)
        except ValueError as exc:
            raise ValueError(f"--sensor-out {sensor}: {exc}") from None


def _report(args: argparse.Namespace, report: dict[str, Any], lines: list[str]) -> None:
    """The report as JSON to --out (atomically) and, with --json, to stdout;
    else its printout ``lines``."""
    from jetfdi.outputs import atomic_write_text

    text = json.dumps(report, indent=1, sort_keys=True) + "\n"
    if args.out:
        atomic_write_text(args.out, text)
    if args.json:
        sys.stdout.write(text)
    else:
        print_lines(lines)
