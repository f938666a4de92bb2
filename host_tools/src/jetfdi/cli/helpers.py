"""The helper commands: the simulator's design point, fault signatures and
the fault tree from the simulator or data, and bundle signing keys."""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any

from jetfdi.cli.options import check_common, engine_arg, refuse_given


def run_design(args: argparse.Namespace) -> int:
    """Print the simulator's design point as JSON."""
    from jetfdi.engine import Engine

    json.dump(Engine(args.engine).design, sys.stdout, indent=2, sort_keys=True)
    sys.stdout.write("\n")
    return 0


def signature_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--phase", choices=("takeoff", "cruise"), required=True)
    p.add_argument("--severity", type=float, required=True, help="percent, 0-10")
    p.add_argument("--n", type=int, default=100, help="operating points averaged")
    p.add_argument("--seed", type=int, default=1)
    engine_arg(p)


def run_signatures(args: argparse.Namespace) -> int:
    """Print the fault signature matrix (mean percent change per sensor) as JSON."""
    from jetfdi.engine import Engine

    check_common(args)
    if not 0.0 < args.severity <= 10.0:
        raise ValueError(f"--severity {args.severity:g}: percent in (0, 10]")
    if args.n < 1:
        raise ValueError(f"--n {args.n}: must be >= 1")
    sig = Engine(args.engine).signatures(args.phase, args.severity, n=args.n, seed=args.seed)
    json.dump(sig, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


def fault_tree_args(p: argparse.ArgumentParser) -> None:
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
    engine_arg(p)


def run_fault_tree(args: argparse.Namespace) -> int:
    """The fault tree from signature correlation (thesis 4.2.1): counts and splits."""
    from jetfdi import fault_effects
    from jetfdi.methods.fault_tree import tree as fault_tree
    from jetfdi.snapshots import read_csv

    check_common(args)
    if not 0.0 < args.threshold < 1.0:
        raise ValueError(f"--threshold {args.threshold}: a correlation in (0, 1)")
    if args.data:
        refuse_given(
            args,
            ("severity", "engine"),
            "sizes the simulated faults (without --data); with --data the tree comes from the "
            "files' rows",
        )
        table = read_csv(args.data)
        _check_tree_rows(table, args.phase, args.data)
        try:
            sig = fault_effects.table_signatures(table, args.phase)
        except ValueError as exc:
            raise ValueError(f"{_files(args.data)}: {args.phase}: {exc}") from None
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


def _files(paths: list[str]) -> str:
    from jetfdi.training import files_text

    return files_text(paths)


def _check_tree_rows(table: Any, phase: str, paths: list[str]) -> None:
    """What the tree from files needs (healthy rows and rows of at least two
    faults, of the phase), against what the files have: one line naming both."""
    from jetfdi.snapshots import FAULTS

    rows = table.of_phase(phase)
    have = {f: int((rows.fault == f).sum()) for f in FAULTS}
    faults = [f for f in FAULTS[1:] if have[f]]
    if have["none"] and len(faults) >= 2:
        return
    held = ", ".join(f"{n} {'healthy' if f == 'none' else f}" for f, n in have.items() if n)
    held = held or "none"
    others = sorted({str(p) for p in table.phase} - {phase})
    elsewhere = f" (their rows are of {', '.join(others)})" if others and not len(rows) else ""
    raise ValueError(
        f"{_files(paths)}: the fault tree of {phase} from --data needs healthy {phase} rows and "
        f"faulty ones of at least two faults; the {phase} rows the files have: {held}"
        f"{elsewhere}"
    )


def key_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, help="the key file to write (new; mode 0600)")


def run_keygen(args: argparse.Namespace) -> int:
    """Write a new random key for signing bundles (HMAC-SHA256, 32 bytes)."""
    from jetfdi.bundle import signing
    from jetfdi.outputs import atomic_write_text, check_output_path

    if os.path.lexists(args.out):
        raise ValueError(f"--out {args.out}: exists; a key is never overwritten")
    check_output_path(args.out)
    atomic_write_text(args.out, signing.new_key(), mode=0o600, new=True)
    print(f"wrote {args.out} (keep it secret: whoever holds it can sign bundles)")
    return 0


def sign_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True, help="the model bundle to sign")
    p.add_argument("--key", required=True, help="the key file (jetfdi keygen)")
    p.add_argument("--out", help="the signature file to write (default BUNDLE.sig)")


def run_sign(args: argparse.Namespace) -> int:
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


def fleet_args(p: argparse.ArgumentParser) -> None:
    from jetfdi.cli.options import engine_arg

    p.add_argument("--engines", type=int, required=True, help="engines in the fleet")
    p.add_argument("--flights", type=int, required=True, help="flights of each engine")
    p.add_argument("--out", required=True, help="a new (or empty) directory for the partitions")
    engine_arg(p)
    p.add_argument("--seed", type=int, default=0, help="the fleet's seed (default 0)")
    p.add_argument("--noise", choices=("none", "default"), default="default",
                   help="sensor noise (default: the simulator's)")  # fmt: skip
    p.add_argument("--per-partition", type=int,
                   help="engines a file (default: an eighth of the fleet, at most 50)")  # fmt: skip
    p.add_argument("--format", choices=("parquet", "csv"), default="parquet")


def run_fleet(args: argparse.Namespace) -> int:
    """Write libengine's simulated fleet as partitioned Parquet (or CSV)
    files of whole engines, as jetfdi evaluate --fleet DIR reads them."""
    from jetfdi.fleet_scale import write_fleet

    if args.engines < 1 or args.flights < 2:
        raise ValueError(f"--engines {args.engines} --flights {args.flights}: >= 1 and >= 2")
    if args.per_partition is not None and args.per_partition < 1:
        raise ValueError(f"--per-partition {args.per_partition}: at least 1")
    paths = write_fleet(args.out, args.engine, args.engines, args.flights, args.seed,
                        args.noise == "default", args.per_partition, args.format)  # fmt: skip
    print(f"wrote {len(paths)} partitions to {args.out}")
    return 0
