"""``jetfdi train``: a bundle from snapshot files (detection for each phase,
calibrated for the budget, and isolation)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from jetfdi.cli.options import (
    apply_settings,
    budget_of,
    calibration_args,
    check_common,
    check_scheduler,
    gp_settings,
    print_lines,
    refuse_given,
    regimes_of,
    tracker_arg,
    tracker_of,
)


def add_args(p: argparse.ArgumentParser) -> None:
    from jetfdi.methods.egt_models.train import DEFAULT_REGIMES
    from jetfdi.train_config import DEFAULT_MIN_REGIME_ROWS
    from jetfdi.training import DETECTION_TRAINERS, ISOLATION_TRAINERS

    p.add_argument(
        "--data",
        nargs="+",
        required=True,
        metavar="CSV",
        help="snapshot CSV file(s); repeated, each adds its files",
    )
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
        help="egt_models: input variant(s) (default: both)",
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
    p.add_argument(
        "--n-train", type=int, default=20, help="egt_models: training snapshots (thesis: 20)"
    )
    p.add_argument(
        "--train-select",
        choices=("spread", "first"),
        default="spread",
        help="egt_models: which snapshots train: spread over the envelope, or the first ones",
    )
    p.add_argument(
        "--restarts", type=int, default=2, help="egt_models: independent GP runs per model"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the GP runs (>= 0)")
    calibration_args(p, defaults=True)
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
    tracker_arg(p)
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
        "where its held-out windows show it pays (a constant one is a quarter of the tables)",
    )
    p.add_argument(
        "--isolation-objective",
        choices=("margin", "thesis"),
        default="margin",
        help="fault_tree: fault index loss: margin (ours, scale-invariant) or thesis (eq. 4.1.2)",
    )
    p.add_argument("--isolation-window", type=int, default=15, help="isolation window (thesis: 15)")
    p.add_argument(
        "--isolation-set",
        action="append",
        metavar="NAME=VALUE",
        help="fault_tree: a GP setting of the fault index runs (e.g. generations=20)",
    )
    p.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        help="egt_models: a GP setting (Table 3.2 names, e.g. generations=50)",
    )
    p.add_argument(
        "--scheduler",
        help="egt_models, fault_tree: where their GP runs go: a Dask scheduler address, or "
        "'serial' (default: a local cluster)",
    )


def run(args: argparse.Namespace) -> int:
    """Train a bundle: each phase's detector (calibrated for the budget) and isolator."""
    from jetfdi import report, train_config
    from jetfdi.cli.inputs import read_training_rows, said_before
    from jetfdi.detector import selftest
    from jetfdi.outputs import check_output_path
    from jetfdi.snapshots import PHASES
    from jetfdi.training import TrainRequest, train_bundle

    check_common(args)
    _check_method_options(args)
    check_output_path(args.out, args.data)
    settings = gp_settings(args)
    budget = budget_of(args)
    regimes = regimes_of(args.regimes)
    iso_cfg = _isolation_config(args)
    check_scheduler(args)
    phases = tuple(args.phase or PHASES)
    table = read_training_rows(args.data, phases, "train")
    _check_isolation_data(args, table, phases)
    thesis_max = args.threshold_rule == "thesis-max" and args.window is None
    if thesis_max and args.detection_method == "residual_vector":
        print(
            "jetfdi train: note: --threshold-rule thesis-max: residual_vector's scan has no "
            "thesis-max rule, so its statistic is a fixed window of 1 snapshot (the "
            "largest healthy one x --threshold-margin; --window W for another length)",
            file=sys.stderr,
        )
    cfg = train_config.TrainConfig(
        phases=phases,
        variants=tuple(args.variant or ("external", "internal")),
        regimes=tuple(regimes.items()),
        min_regime_rows=args.min_regime_rows,
        n_train=args.n_train,
        train_select=args.train_select,
        restarts=args.restarts,
        seed=args.seed,
        window=args.window or 1,
        # no --window: residual_vector scans the last 1..15 snapshots
        statistic="auto" if args.window is None else "window",
        budget=budget,
        calibration=args.calibration,
        engine=args.engine,
        sensor_noise=args.sensor_noise or "none",
        calibration_flights=args.calibration_flights,
        settings=settings,
        scheduler=args.scheduler,
        correction=args.correction,
        tracker=tracker_of(args.tracker),
    )
    req = TrainRequest(cfg, iso_cfg, args.isolation, args.detection_method, args.isolation_method)
    trained = train_bundle(
        table,
        [str(p) for p in args.data],
        req,
        inform=lambda text: print(f"jetfdi train: note: {text}", file=sys.stderr),
    )
    b = trained.bundle
    selftest.save(args.out, b, args.data)
    print_lines(report.phases_text(b.phases, budget))
    print_lines(report.isolation_text(b.isolation))
    for n in trained.notes:
        if not said_before(n):
            print(report.note(n), file=sys.stderr)
    print(f"wrote {args.out}")
    return 0


EGT_ONLY = ("variant", "n_train", "train_select", "restarts", "set")
ISOLATION_OPTIONS = ("isolation_window", "isolation_objective", "isolation_set", "signature_terms")
FAULT_TREE_ONLY = ("isolation_objective", "isolation_set")


def _check_method_options(args: argparse.Namespace) -> None:
    """Options that do not apply to the methods and sources asked for (the
    default method's included), refused before any work: never ignored."""
    from jetfdi.bundle import isolation_for

    det = args.detection_method
    if det != "egt_models":
        refuse_given(
            args,
            EGT_ONLY,
            f"an egt_models option (its GP formulas of EGT); --detection-method {det} fits "
            "none (add --detection-method egt_models for the thesis's EGT models)",
        )
    if det != "residual_vector":
        refuse_given(args, ("correction", "tracker"), f"residual_vector only, not {det}")
    if args.threshold_rule != "thesis-max":
        refuse_given(args, ("threshold_margin",), "only with --threshold-rule thesis-max")
    if args.calibration != "simulator":
        refuse_given(args, ("calibration_flights",), "only with --calibration simulator")
    if args.calibration != "simulator" and args.isolation != "simulator":
        refuse_given(
            args,
            ("engine", "sensor_noise"),
            "the simulator's: only with --calibration simulator or --isolation simulator "
            "(this training draws no flight from libengine)",
        )
    if args.isolation == "none":
        if args.isolation_method != "auto":
            raise ValueError(
                f"--isolation-method {args.isolation_method} with --isolation none: nothing "
                "to isolate"
            )
        refuse_given(args, ISOLATION_OPTIONS, "--isolation none: nothing is isolated")
        used = None
    else:
        used = isolation_for(det, args.isolation_method)
        if args.signature_terms != "auto" and used != "signatures":
            raise ValueError(
                f"--signature-terms {args.signature_terms}: signatures only, not {used}"
            )
        if used != "fault_tree":
            refuse_given(args, FAULT_TREE_ONLY, f"a fault_tree option; isolation is by {used}")
    if det != "egt_models" and used != "fault_tree":
        refuse_given(
            args,
            ("scheduler",),
            f"spreads GP runs (egt_models, fault_tree); {det} detection"
            + (f" and {used} isolation run" if used else " runs")
            + " none",
        )


def _check_isolation_data(args: argparse.Namespace, table: Any, phases: tuple[str, ...]) -> None:
    """--isolation auto with files that have no fault-labelled rows of the
    phases trains no isolation: an isolation option given then is refused."""
    import numpy as np

    if args.isolation != "auto":
        return
    if ((table.fault != "none") & np.isin(table.phase, list(phases))).any():
        return
    refuse_given(
        args,
        (*ISOLATION_OPTIONS, "isolation_method"),
        "no isolation is trained: the files have no fault-labelled rows "
        "(--isolation simulator trains it from libengine)",
    )


def _isolation_config(args: argparse.Namespace) -> Any:
    from jetfdi.train_config import INDEX_SETTINGS, IsolationConfig

    settings = apply_settings(INDEX_SETTINGS, args.isolation_set, "--isolation-set")
    return IsolationConfig(
        objective=args.isolation_objective,
        window=args.isolation_window,
        settings=settings,
        seed=args.seed,
        scheduler=args.scheduler,
        signature_terms=args.signature_terms,
    )
