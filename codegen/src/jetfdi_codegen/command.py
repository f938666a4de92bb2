"""``jetfdi codegen``: the command line of the generator, added to the
``jetfdi`` command by this package's entry point (group ``jetfdi.commands``),
so that jetfdi never imports codegen. Light to import: the generator itself
is imported when the command runs."""

from __future__ import annotations

import argparse


def add_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bundle", required=True, help="the model bundle (JSON)")
    p.add_argument("--out-dir", required=True, help="where fdi_model.h/.c and fdi_golden.h go")
    p.add_argument(
        "--golden-data",
        nargs="+",
        metavar="CSV",
        default=(),
        help="snapshot rows added to the golden vectors (as sequences per phase)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the generated golden inputs")
    p.add_argument(
        "--require-signature",
        action="store_true",
        help="generate only from a bundle signed with --key (jetfdi sign), unchanged since",
    )
    p.add_argument("--key", help="--require-signature: the key file (jetfdi keygen)")
    p.add_argument(
        "--signature", help="--require-signature: the signature file (default BUNDLE.sig)"
    )


def run(args: argparse.Namespace) -> int:
    """Emit the bundle as C99 for libfdi (fdi_model.h, fdi_model.c) with golden vectors."""
    from jetfdi_codegen.generate import generate, write  # the work, imported when run

    if not args.out_dir.strip():
        raise ValueError("--out-dir: empty (give a directory; . is the current one)")
    if args.seed < 0:
        raise ValueError(f"--seed {args.seed}: must be >= 0")
    key = None
    if args.require_signature:
        from jetfdi.bundle import signing

        if not args.key:
            raise ValueError("--require-signature: give the --key it is checked with")
        key = signing.read_key(args.key)
    elif args.key or args.signature:
        raise ValueError("--key/--signature: only with --require-signature")
    gen = generate(args.bundle, args.golden_data, args.seed, key, args.signature)
    if key is not None:
        print(f"{args.bundle}: signature verified (key id {signing.key_id(key)})")
    for p in write(gen, args.out_dir, [args.bundle, *args.golden_data]):
        print(f"wrote {p}")
    s = gen.sizes
    b = gen.bundle
    methods = sorted({p.method for p in b.phases} | {i.method for i in b.isolation})
    iso = []
    if "fault_tree" in methods:
        iso.append(f"{s.max_nodes} tree nodes, depth {s.max_depth}")
    if "signatures" in methods:
        iso.append(f"{s.max_sig_sums} signature sums")
    print(
        f"methods {', '.join(methods)}; {s.formulas} formulas; state arrays: "
        f"{s.max_variants} variants x window {max(s.max_window, s.max_rv_window)}, "
        + (", ".join(iso) + ", " if iso else "")
        + f"isolation window {s.max_isolation_window}; "
        f"{gen.golden_rows} golden rows; libm: {'powf/pow' if s.pow_used else 'none'}"
    )
    for ph, d in gen.float_drift.items():
        print(
            f"{ph}: float vs double, largest difference of a statistic {d:.2g} of its "
            "threshold (or of itself, where beyond it)"
        )
        if d > 1e-3:
            print(
                f"warning: {ph}: float moves a statistic by {d:.2g} of its threshold; "
                "consider building with -DFDI_DOUBLE"
            )
    if not s.float_ok:
        print("warning: a constant is beyond float's range: the header requires -DFDI_DOUBLE")
    return 0


# the entry point: (add_args, run)
COMMAND = (add_args, run)
