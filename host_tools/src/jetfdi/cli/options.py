"""Options more than one command takes, and their checks: each option is
checked here once, before any work starts."""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from typing import Any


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
    from jetfdi.calibration import Budget

    base = default or Budget()
    return Budget(
        args.false_alarm_rate if args.false_alarm_rate is not None else base.per_sequence,
        args.sequence_flights if args.sequence_flights is not None else base.sequence_flights,
        args.threshold_rule or base.rule,
        args.threshold_margin if args.threshold_margin is not None else base.margin,
    )


def check_common(args: argparse.Namespace) -> None:
    """Option values every command shares, checked before any work starts."""
    from jetfdi.engine import MODELS

    for name in ("seed", "calibration_flights", "sequences", "healthy_sequences"):
        v = getattr(args, name, None)
        if v is not None and (v < 0 or (name != "seed" and v < 1)):
            flag = "--" + name.replace("_", "-")
            raise ValueError(f"{flag} {v}: must be {'>= 0' if name == 'seed' else '>= 1'}")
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
        default=None,
        help="train: a fixed residual window (snapshots; default: egt_models 1, "
        "residual_vector a scan over the last 1..15 snapshots); retune: the window's length, "
        "the bundle's statistic kept (a scan's longest sum)",
    )


def print_lines(lines: Sequence[str]) -> None:
    for line in lines:
        print(line)
