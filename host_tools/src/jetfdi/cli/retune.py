"""``jetfdi retune``: a bundle's thresholds recalibrated (constants re-fitted
or kept) on newer data or the simulator."""

from __future__ import annotations

import argparse
import os
import sys

from jetfdi.cli.options import budget_of, calibration_args, check_common, print_lines


def add_args(p: argparse.ArgumentParser) -> None:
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
    calibration_args(p, defaults=False)


def run(args: argparse.Namespace) -> int:
    """Re-fit a bundle's constants on newer data (or keep them); recalibrate its thresholds."""
    from jetfdi import report
    from jetfdi.detector import selftest
    from jetfdi.outputs import check_output_path, file_digest
    from jetfdi.retune import retune
    from jetfdi.snapshots import read_csv
    from jetfdi.train_config import RetuneConfig

    check_common(args)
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
        budget=budget_of(args, b.calibration.budget),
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
    print_lines(report.phases_text(res.bundle.phases, res.bundle.calibration.budget))
    for n in res.notes:
        print(report.note(n), file=sys.stderr)
    print(f"wrote {out}")
    return 0
