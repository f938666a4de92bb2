"""The jetfdi command: train, retune, evaluate, codegen, and simulator helpers.

Errors in the user's input (data, bundle, settings) print one line naming
the file, line or setting and exit 1; nothing is written on failure. This
package only parses and prints, one module per command (``train``,
``retune``, ``evaluate``, ``helpers``; the options they share, and each
option's check, in ``options``): the work is in jetfdi.training,
jetfdi.retune, jetfdi.file_evaluation and jetfdi.studies; the text printed
is jetfdi.report's. ``codegen`` comes from the codegen package (an entry
point of group ``jetfdi.commands``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any, TextIO, cast

from jetfdi import __version__
from jetfdi.cli import evaluate, helpers, retune, train
from jetfdi.cli.options import check_inputs, engine_arg
from jetfdi.cli.parser import Parser

InputErrors: tuple[type[Exception], ...] = (ValueError, OSError, RuntimeError)
# Exit statuses: 0 done; 1 a data or option error (one line naming the file,
# line, field or option); 2 a usage error (argparse); 130 interrupted (Ctrl-C).
EXIT_INTERRUPTED = 130


Command = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]

COMMANDS: list[Command] = [
    ("train", train.add_args, train.run),
    ("retune", retune.add_args, retune.run),
    ("evaluate", evaluate.add_args, evaluate.run),
    ("design", engine_arg, helpers.run_design),
    ("signatures", helpers.signature_args, helpers.run_signatures),
    ("fault-tree", helpers.fault_tree_args, helpers.run_fault_tree),
    ("keygen", helpers.key_args, helpers.run_keygen),
    ("sign", helpers.sign_args, helpers.run_sign),
    ("fleet", helpers.fleet_args, helpers.run_fleet),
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
    parser = Parser(prog="jetfdi", description=__doc__)
    parser.add_argument("--version", action="version", version=f"jetfdi {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, add_args, run in [*COMMANDS, *plugin_commands()]:
        doc = (run.__doc__ or "").strip()
        p = sub.add_parser(name, help=doc or None, description=doc or None)
        add_args(p)
        p.set_defaults(run=run)
    return parser


class StdoutError(OSError):
    """Writing the command's printout failed (a full disk, a closed pipe)."""


class _GuardedStdout:
    """sys.stdout whose write errors are a ``StdoutError`` naming stdout."""

    def __init__(self, inner: TextIO) -> None:
        self._inner = inner

    def _guard(self, op: Callable[[], Any]) -> Any:
        try:
            return op()
        except BrokenPipeError:
            raise
        except OSError as exc:
            why = exc.strerror or str(exc)
            raise StdoutError(
                f"stdout: cannot write the printout ({why}); any file written before it is "
                "complete (files are written atomically)"
            ) from None

    def write(self, text: str) -> int:
        return int(self._guard(lambda: self._inner.write(text)))

    def flush(self) -> None:
        self._guard(self._inner.flush)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


def _silence_stdout() -> None:
    """Point file descriptor 1 at /dev/null: what is left in the buffer is
    dropped at exit instead of failing again there."""
    # not a real file (a test's capture): nothing is flushed at exit
    with contextlib.suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    real = sys.stdout
    sys.stdout = cast(TextIO, _GuardedStdout(real))
    try:
        check_inputs(args)
        rc: int = args.run(args)
        sys.stdout.flush()
    except BrokenPipeError:  # the reader went away (| head): not the user's error
        _silence_stdout()
        return 0
    except StdoutError as exc:
        _silence_stdout()
        print(f"jetfdi {args.command}: error: {exc}", file=sys.stderr)
        return 1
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
    finally:
        sys.stdout = real
    return rc
