"""The ``jetfdi`` command. Subcommands register themselves in ``COMMANDS``."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

from jetfdi import __version__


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


Command = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]


def _design_args(p: argparse.ArgumentParser) -> None:
    pass


def _signature_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--phase", choices=("takeoff", "cruise"), required=True)
    p.add_argument("--severity", type=float, required=True, help="percent, 0-10")
    p.add_argument("--n", type=int, default=100, help="operating points averaged")
    p.add_argument("--seed", type=int, default=1)


COMMANDS: list[Command] = [
    ("design", _design_args, _cmd_design),
    ("signatures", _signature_args, _cmd_signatures),
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jetfdi", description=__doc__)
    parser.add_argument("--version", action="version", version=f"jetfdi {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, add_args, run in COMMANDS:
        p = sub.add_parser(name, help=(run.__doc__ or "").strip() or None)
        add_args(p)
        p.set_defaults(run=run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        rc: int = args.run(args)
    except (ValueError, OSError, RuntimeError) as exc:
        print(f"jetfdi {args.command}: error: {exc}", file=sys.stderr)
        return 1
    return rc


if __name__ == "__main__":
    sys.exit(main())
