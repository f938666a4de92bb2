"""Options more than one command takes, and their checks: each option is
checked here once, before any work starts."""

from __future__ import annotations

import argparse
import json
import re
from collections.abc import Iterable, Sequence
from typing import Any

from jetfdi.cli.parser import given

# The options that name input files (each a regular file: jetfdi.outputs).
INPUT_OPTIONS = ("data", "bundle", "golden_data", "key", "signature", "engine")
_ADDRESS = re.compile(r"(?:[a-z][a-z0-9+]*://)?[^\s/:]+(?::[0-9]{1,5})?")


def _shown(value: Any) -> str:
    """An option's value as the user would have typed it after the option."""
    if isinstance(value, bool) or value is None:
        return ""
    if isinstance(value, list | tuple):
        return " " + " ".join(map(str, value))
    return f" {value}"


def refuse_given(args: argparse.Namespace, dests: Iterable[str], why: str) -> None:
    """Refuse the first of ``dests`` the user gave (an option that does
    not apply to what was asked: never ignored), naming it and ``why``."""
    g = given(args)
    for d in dests:
        if d in g:
            raise ValueError(f"{g[d]}{_shown(getattr(args, d))}: {why}")


def check_inputs(args: argparse.Namespace) -> None:
    """Every input path the user gave is a regular file (or missing, for its
    reader to say): a FIFO, a pipe, a device or a directory is refused here,
    naming the option, before anything waits on it."""
    from jetfdi.outputs import input_problem

    g = given(args)
    paths: list[tuple[str, str]] = []
    for dest in INPUT_OPTIONS:
        if dest not in g or getattr(args, dest, None) is None:
            continue
        v = getattr(args, dest)
        for path in v if isinstance(v, list | tuple) else [v]:
            if dest == "engine":
                from jetfdi.engine import is_engine_file

                if not is_engine_file(str(path)):
                    continue
            paths.append((g[dest], str(path)))
    if getattr(args, "require_signature", False) and not getattr(args, "signature", None):
        paths.append(("--bundle's signature", f"{args.bundle}.sig"))
    for name, path in paths:
        why = input_problem(path)
        if why:
            raise ValueError(f"{name} {path}: {why}")


def check_scheduler(args: argparse.Namespace) -> None:
    """--scheduler: 'serial' or the address of a Dask scheduler that answers
    (tried now: a wrong address is one line naming the option, not a
    traceback after the work has started); --workers, where given, at least 1."""
    workers = getattr(args, "workers", None)
    if workers is not None and workers < 1:
        raise ValueError(f"--workers {workers}: at least 1")
    addr = getattr(args, "scheduler", None)
    if addr is None or addr == "serial":
        return
    if not _ADDRESS.fullmatch(addr):
        raise ValueError(
            f"--scheduler {addr!r}: 'serial', or a Dask scheduler's address such as tcp://host:8786"
        )
    try:
        from distributed import Client

        Client(addr, timeout="10s").close()  # type: ignore[no-untyped-call]
    except Exception as exc:  # whatever the connection raised: said in one line
        why = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise ValueError(f"--scheduler {addr}: no Dask scheduler answers there ({why})") from None


def gp_settings(args: argparse.Namespace) -> Any:
    """The detection GP settings: the defaults with each --set applied."""
    from jetfdi.gp.settings import GPSettings

    return apply_settings(GPSettings(), args.set, "--set")


def apply_settings(base_settings: Any, items: Sequence[str] | None, flag: str) -> Any:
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


def regimes_of(items: Sequence[str] | None) -> dict[str, str]:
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


def budget_of(args: argparse.Namespace, default: Any = None) -> Any:
    from jetfdi.calibration import Budget, CalibrationError

    base = default or Budget()
    for flag, v in (
        ("--false-alarm-rate", args.false_alarm_rate),
        ("--threshold-margin", args.threshold_margin),
    ):
        if v is not None and v != v:
            raise ValueError(f"{flag} {v}: not a number")
    try:
        return Budget(
            args.false_alarm_rate if args.false_alarm_rate is not None else base.per_sequence,
            args.sequence_flights if args.sequence_flights is not None else base.sequence_flights,
            args.threshold_rule or base.rule,
            args.threshold_margin if args.threshold_margin is not None else base.margin,
        )
    except CalibrationError as exc:
        text = str(exc)
        flag = next((f for f, says in _BUDGET_FLAGS if text.startswith(says)), "--false-alarm-rate")
        raise ValueError(f"{flag}: {text}") from None


_BUDGET_FLAGS = (
    ("--false-alarm-rate", "false-alarm rate"),
    ("--sequence-flights", "sequence length"),
    ("--threshold-margin", "threshold margin"),
    ("--threshold-rule", "threshold rule"),
)


def check_common(args: argparse.Namespace) -> None:
    """Option values every command shares, checked before any work starts."""
    from jetfdi.engine import MODELS

    for name in ("seed", "calibration_flights", "sequences", "healthy_sequences"):
        v = getattr(args, name, None)
        flag = "--" + name.replace("_", "-")
        if name == "seed" and v is not None and not 0 <= v < 2**63:
            raise ValueError(f"{flag} {v}: must be >= 0 (and below 2^63)")
        if v is not None and v < 1 and name != "seed":
            raise ValueError(f"{flag} {v}: must be >= 1")
    from jetfdi.train_config import check_window

    for name in ("window", "isolation_window"):
        check_window("--" + name.replace("_", "-"), getattr(args, name, None))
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


# ---- arguments ---------------------------------------------------------------------
def engine_arg(p: argparse.ArgumentParser, default: str | None = "reference") -> None:
    from jetfdi.engine import MODELS

    p.add_argument(
        "--engine",
        default=default,
        help=f"libengine model of the built-in simulator: {', '.join(MODELS)}, or an engine "
        'file (a path: libengine/README.md, "Engine files")'
        + (f" (default {default})" if default else ""),
    )


def calibration_args(p: argparse.ArgumentParser, defaults: bool) -> None:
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
    engine_arg(p)
    p.add_argument(
        "--sensor-noise",
        choices=("none", "default"),
        default=None,
        help="the sensor noise of the simulated flights: required with --calibration simulator; "
        "--isolation simulator's sets too (default none)",
    )
    p.add_argument(
        "--calibration-flights",
        type=int,
        default=None,
        help="--calibration simulator: flights per phase (default: as many as the budget needs)",
    )
    p.add_argument(
        "--window",
        type=int,
        default=None,
        help="train: a fixed residual window (snapshots; default: egt_models 1, "
        "residual_vector a scan over the last 1..15 snapshots); retune: the window's length, "
        "the bundle's statistic kept (a scan's longest sum)",
    )


def print_lines(lines: Sequence[str]) -> None:
    for line in lines:
        print(line)


DEFAULT_TRACKER = "50:0.02"  # a baseline of about 50 flights' memory (README, "Fleets")


def tracker_of(text: str | None) -> Any:
    """``--tracker LEARN:GAIN`` as the bundle's Tracker (a usage error names it)."""
    from jetfdi.bundle_fields import BundleError
    from jetfdi.methods.residual_vector.part import Tracker

    if text is None:
        return None
    learn, sep, gain = text.partition(":")
    try:
        t = Tracker.from_json({"learn": int(learn), "gain": float(gain)}, "--tracker")
    except (ValueError, BundleError) as exc:
        why = str(exc) if isinstance(exc, BundleError) else "LEARN:GAIN, e.g. " + DEFAULT_TRACKER
        raise ValueError(f"--tracker {text!r}: {why}") from None
    if not sep:
        raise ValueError(f"--tracker {text!r}: LEARN:GAIN, e.g. {DEFAULT_TRACKER}")
    return (t.learn, t.gain)


def tracker_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--tracker",
        nargs="?",
        const=DEFAULT_TRACKER,
        metavar="LEARN:GAIN",
        help="residual_vector for a fleet: each engine's references re-based on its own first "
        "LEARN snapshots, then its deterioration followed by a baseline of gain GAIN on every "
        f"snapshot that does not alarm (default {DEFAULT_TRACKER}; the threshold is calibrated "
        "with the tracker; fdi_relearn after a wash); isolated by signatures, a matched test "
        "beside the scan (the last 5 snapshots along each fault's signature, 3/4 of the budget)",
    )
