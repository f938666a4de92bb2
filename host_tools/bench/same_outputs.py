"""Compare two directories of ``reference_outputs.sh``: every file byte for
byte, except the differences a change states, given as options.

    python host_tools/bench/same_outputs.py BEFORE AFTER [--bundle-schema-4]
        [--generated-c]

--bundle-schema-4   bundles compare equal after dropping what schema 4 added
                    (each phase's "method", the schema number)
--generated-c       generated C (fdi_model.[ch]) is listed, not compared: the
                    change re-formats it; golden vectors compare after the model
                    hash line (which follows from the bundle's hash)
--isolator-label    an evaluation's shipped isolator is "isolator" after, where
                    it was "gp_tree" before (whatever its method); text reports
                    compare with runs of spaces as one (the label's width)

Always: a content hash, and a report's digest of its bundle, follow from the
rest and are not compared; each side's own directory in a recorded path reads
"OUT". Prints one line per file (same / differs / only in one) and exits 1 if any
file differs beyond what was stated.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

HASH_LINE = re.compile(r"(FDI_MODEL_HASH|content_sha256|sha256)[^\n]*")


def _strip(obj: Any, keys: tuple[str, ...]) -> Any:
    if isinstance(obj, dict):
        return {k: _strip(v, keys) for k, v in obj.items() if k not in keys}
    if isinstance(obj, list):
        return [_strip(v, keys) for v in obj]
    return obj


def _same(a: Path, b: Path, args: argparse.Namespace) -> str:
    """A verdict on one file: its bytes, else what the difference is."""
    ta, tb = a.read_bytes(), b.read_bytes()
    if ta == tb:
        return "same"
    if args.isolator_label and a.name.startswith("eval"):
        ra = re.sub(rb" +", b" ", ta.replace(b"gp_tree", b"isolator"))
        if ra == re.sub(rb" +", b" ", tb):
            return "same but the isolator's label"
    # a bundle records where its data came from: each side's own directory
    sa = ta.decode(errors="replace").replace(str(args.before.resolve()), "OUT")
    sb = tb.decode(errors="replace").replace(str(args.after.resolve()), "OUT")
    if a.suffix == ".json":
        try:
            ja, jb = json.loads(sa), json.loads(sb)
        except ValueError:
            return "differs"
        # a content hash follows from the rest, as does a report's bundle digest
        keys: tuple[str, ...] = ("content_sha256", "bundle")
        if args.bundle_schema_4:
            keys += ("method", "schema")
        if _strip(ja, keys) == _strip(jb, keys):
            return "same but " + ("schema 4, " if args.bundle_schema_4 else "") + "paths, hash"
        return "differs"
    if args.generated_c and a.name in ("fdi_model.c", "fdi_model.h"):
        return "re-formatted (not compared)"
    if HASH_LINE.sub("", sa) == HASH_LINE.sub("", sb):  # generated C names the bundle's hash
        return "same but the bundle hash"
    return "differs"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--bundle-schema-4", action="store_true")
    ap.add_argument("--generated-c", action="store_true")
    ap.add_argument("--isolator-label", action="store_true")
    args = ap.parse_args()
    names = sorted(
        {p.relative_to(args.before) for p in args.before.rglob("*") if p.is_file()}
        | {p.relative_to(args.after) for p in args.after.rglob("*") if p.is_file()}
    )
    bad = 0
    for n in names:
        a, b = args.before / n, args.after / n
        if not a.exists() or not b.exists():
            verdict = f"only in {'after' if b.exists() else 'before'}"
        else:
            verdict = _same(a, b, args)
        bad += verdict in ("differs",) or verdict.startswith("only")
        print(f"{verdict:32s} {n}")
    print(f"{len(names)} files, {bad} differ beyond what was stated")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
