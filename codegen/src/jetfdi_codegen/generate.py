"""``jetfdi codegen``: a bundle file to ``fdi_model.h``, ``fdi_model.c`` and
``fdi_golden.h`` in a directory. Nothing is written unless everything
generates: the bundle's signature is checked first when a key is given,
the bundle is validated and its content hash checked as it loads, the three
texts are built in memory, then each is written
atomically."""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from jetfdi import bundle
from jetfdi.bundle import signing
from jetfdi.detector import Detector, selftest
from jetfdi.outputs import atomic_write_set, check_output_path
from jetfdi.snapshots import read_csv

from jetfdi_codegen import emit, golden
from jetfdi_codegen.c_expr import CodegenError


@dataclass(frozen=True)
class Generated:
    files: dict[str, str]  # name -> text
    sizes: emit.Sizes
    golden_rows: int
    float_drift: dict[str, float]  # per phase: max |float - double| of a statistic (golden rows),
    # in thresholds, or relative to the statistic where it is beyond its threshold
    bundle: bundle.Bundle  # what was generated from (loaded, and self-tested, once)


def generate(
    bundle_path: str | os.PathLike[str],
    golden_data: Sequence[str | os.PathLike[str]] = (),
    seed: int = 0,
    key: bytes | None = None,
    signature: str | os.PathLike[str] | None = None,
) -> Generated:
    """The generated files for ``bundle_path``; with ``key``, only from a
    bundle whose signature (``signature``, default BUNDLE.sig) is that key's
    over the very bytes read here (jetfdi.bundle.signing)."""
    path = Path(bundle_path)
    text = bundle.read_text(path)
    if key is not None:
        sig = signing.default_signature_path(path) if signature is None else signature
        signing.verify(text.encode("utf-8"), str(path), sig, key)
    b = selftest.loads(text, str(path))
    b_hash = bundle.content_hash(text)
    try:
        emit.check(b)
    except CodegenError as exc:
        raise CodegenError(f"{path}: {exc}") from None
    sz = emit.sizes(b)
    data: list[dict[str, Any]] = []
    if golden_data:
        t = read_csv(golden_data)
        lacking = sorted({str(ph) for ph in t.phase} - {p.phase for p in b.phases})
        if lacking:  # those rows would be dropped: say so rather than test less
            raise CodegenError(
                f"--golden-data: rows of phase {', '.join(lacking)}, which {path} has no "
                "detector for"
            )
        for i in range(len(t)):
            row = {c: float(v[i]) for c, v in t.columns.items()}
            data.append({**row, "phase": str(t.phase[i])})
    rows = golden.sequences(b, seed, data)
    files = {
        "fdi_model.h": emit.header(b, b_hash),
        "fdi_model.c": emit.source(b, b_hash),
        "fdi_golden.h": golden.header(
            b, rows, sz, emit.banner(b_hash, "fdi_golden.h - golden vectors for the parity tests.")
        ),
    }
    return Generated(files, sz, len(rows), float_drift(b, rows, sz), b)


def float_drift(b: bundle.Bundle, rows: Sequence[golden.Row], sz: emit.Sizes) -> dict[str, float]:
    """How far the float build moves from double, in thresholds, over the
    golden rows both accept (a firmware engineer's answer to "is float
    enough for these models?"): egt_models' scaled residuals,
    residual_vector's statistic (``DetectionEmitter.drift``)."""
    e32 = golden.reference(b, rows, np.float32, sz)
    e64 = golden.reference(b, rows, np.float64, sz)
    det = Detector(b)
    out: dict[str, float] = {}
    for row, a, c in zip(rows, e32, e64, strict=True):
        if a.status != 0 or c.status != 0 or a.regime != c.regime:
            continue
        pd = det.phases[row.phase]
        d = emit.detection(pd).drift(pd, a.regime, a.detection, c.detection)
        out[row.phase] = max(out.get(row.phase, 0.0), d)
    return out


def write(
    gen: Generated,
    out_dir: str | os.PathLike[str],
    inputs: Sequence[str | os.PathLike[str]] = (),
) -> list[Path]:
    """The files as one set (``atomic_write_set``); none is written if any
    would replace an input (the bundle, a golden-data file) or is not a
    regular file's path."""
    d = Path(out_dir)
    if d.exists() and not d.is_dir():
        raise CodegenError(f"{d}: exists and is not a directory")
    if d.is_dir():
        for name in gen.files:
            check_output_path(d / name, inputs)
    d.mkdir(parents=True, exist_ok=True)
    try:  # the set as one: never a new fdi_model.h beside an old fdi_golden.h
        atomic_write_set({d / name: text for name, text in gen.files.items()})
    except OSError as exc:
        raise CodegenError(f"{d}: cannot write: {exc.strerror}; nothing was replaced") from None
    return [d / name for name in gen.files]
