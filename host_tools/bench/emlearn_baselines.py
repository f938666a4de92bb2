"""The isolation study's scikit-learn baselines (``jetfdi.baselines``
MLPBaseline and ForestBaseline), fitted on the bundle's own isolation
training sets (``isolation_evaluation.training_sets_of``, the seed the
bundle records), emitted as C with emlearn for the libfdi benchmark
(``make bench``, build/bench/fdi_step.md).

Writes into ``--out-dir``:

``mlp_model.c``, ``rf_model.c``
    One translation unit per baseline, both phases, implementing
    libfdi/bench/baseline.h: the min-max normalisation of the Python
    baseline (in float), then emlearn's inference (MLP: ``eml_net`` loadable,
    softmax output; random forest: inline trees, float features, majority
    vote per tree as the fitted trees' pure leaves give).
``baselines.json``
    Per phase and baseline: how emlearn's C agrees with scikit-learn on
    held-out simulated snapshots, and the isolation accuracy of the study's
    own evaluation (``isolation_evaluation.evaluate_isolation``, which fits
    the same baselines with the same seed and classifies the windows the
    tree walk used) for the GP tree and the two baselines.

    python emlearn_baselines.py --bundle B --out-dir D [--sequences 10] [--no-accuracy]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import emlearn  # type: ignore[import-untyped]
import numpy as np
import numpy.typing as npt
from jetfdi import bundle as bundle_mod
from jetfdi.baselines import INPUTS, ForestBaseline, MLPBaseline
from jetfdi.engine import Engine
from jetfdi.isolation_evaluation import IsoStudyConfig, evaluate_isolation, training_sets_of
from jetfdi.simulation import columns_of
from jetfdi.snapshots import FAULTS

Array = npt.NDArray[np.float64]
PHASES = ("takeoff", "cruise")  # fdi_phase order
AGREEMENT_SEVERITIES = (1.0, 3.0, 6.0, 10.0)  # held-out rows: each fault at each
AGREEMENT_ROWS = 25  # per fault and severity
AGREEMENT_SEED = 77_000


def c_float(v: float) -> str:
    """A float literal that reads back as v rounded to single precision."""
    s = str(np.float32(v))
    if "e" not in s and "." not in s:
        s += ".0"
    return s + "f"


def c_array(values: Sequence[float] | Array) -> str:
    return "{" + ", ".join(c_float(float(v)) for v in values) + "}"


def c_strings(values: Sequence[str]) -> str:
    return "{" + ", ".join(f'"{v}"' for v in values) + "}"


def fitted(b: bundle_mod.Bundle, phase: str) -> tuple[MLPBaseline, ForestBaseline]:
    sets = training_sets_of(b, phase)
    if sets is None:
        raise SystemExit(f"the bundle has no simulator isolation training sets for {phase}")
    mlp = MLPBaseline(seed=0).fit(sets.healthy, sets.faulty)
    rf = ForestBaseline(seed=0).fit(sets.healthy, sets.faulty)
    for m in (mlp, rf):
        if m.faults != FAULTS[1:]:
            raise SystemExit(f"{phase}: {m.name} has faults {m.faults}, expected all eight")
    return mlp, rf


def held_out(phase: str) -> Array:
    """INPUTS rows of every fault at a few severities, fresh seeds."""
    eng = Engine()
    mats = []
    for k, f in enumerate(FAULTS[1:]):
        for j, s in enumerate(AGREEMENT_SEVERITIES):
            seed = AGREEMENT_SEED + 100 * k + j + (0 if phase == "takeoff" else 50_000)
            cols = columns_of(
                eng.generate(phase, AGREEMENT_ROWS, seed=seed, fault=f, severity_pct=s, noise=False)
            )
            mats.append(np.column_stack([cols[c] for c in INPUTS]))
    out: Array = np.vstack(mats)
    return out


def agreement(sk: Any, em: Any, Xn: Array) -> dict[str, float]:
    """emlearn's C (its own Python wrapper, compiled from the same generator)
    against scikit-learn, per snapshot, on normalised inputs."""
    ps = np.asarray(sk.predict_proba(Xn), np.float64)
    pe = np.asarray(em.predict_proba(Xn.astype(np.float32)), np.float64)
    return {
        "rows": len(Xn),
        "argmax_agreement": float(np.mean(ps.argmax(axis=1) == pe.argmax(axis=1))),
        "max_abs_probability_difference": float(np.abs(ps - pe).max()),
    }


def proba_function(kind: str, models: dict[str, Any]) -> str:
    """``baseline_proba``: normalise (as ``_WindowClassifier._normalise``, in
    float), then the phase's emlearn model."""
    lo = ",\n    ".join(c_array(models[p].lower) for p in PHASES)
    spans = []
    for p in PHASES:
        m = models[p]
        spans.append(c_array(np.where(m.upper > m.lower, m.upper - m.lower, 1.0)))
    span = ",\n    ".join(spans)
    n = "BASELINE_N_INPUTS"
    calls = []
    for k, p in enumerate(PHASES):
        if kind == "mlp":
            call = f"(int)eml_net_predict_proba(&mlp_{p}, x, {n}, proba, BASELINE_N_CLASSES)"
        else:
            call = f"rf_{p}_predict_proba(x, {n}, proba, BASELINE_N_CLASSES)"
        test = "if" if k == 0 else "} else if"
        calls.append(f"        {test} (phase == {k}) {{\n            err = {call};")
    return "\n".join(
        [
            f"static const float norm_lo[BASELINE_N_PHASES][{n}] = {{\n    {lo}}};",
            f"static const float norm_span[BASELINE_N_PHASES][{n}] = {{\n    {span}}};",
            "",
            "int baseline_proba(int32_t phase, const float *raw, float *proba)",
            "{",
            "    float x[BASELINE_N_INPUTS];",
            "    int err = -1;",
            "    int i;",
            "    if ((phase >= 0) && (phase < BASELINE_N_PHASES)) {",
            "        for (i = 0; i < BASELINE_N_INPUTS; ++i) {",
            "            x[i] = (raw[i] - norm_lo[phase][i]) / norm_span[phase][i];",
            "        }",
            *calls,
            "        }",
            "    }",
            "    if (err != 0) {",
            "        for (i = 0; i < BASELINE_N_CLASSES; ++i) {",
            "            proba[i] = 0.0f;",
            "        }",
            "    }",
            "    return err;",
            "}",
            "",
        ]
    )


def translation_unit(kind: str, models: dict[str, Any], converted: dict[str, Any], src: str) -> str:
    parts = [
        f"/* {kind}_model.c - the {kind} isolation baseline (jetfdi.baselines) as C, both",
        " * phases, implementing libfdi/bench/baseline.h. Generated by",
        f" * host_tools/bench/emlearn_baselines.py with emlearn {emlearn.__version__} from {src}.",
        " * Do not edit. */",
        '#include "baseline.h"',
        "",
    ]
    for p in PHASES:
        parts.append(f"/* ---- {p}: emlearn's code ---- */")
        parts.append(converted[p].save(name=f"{kind}_{p}"))
        parts.append("")
    parts += [
        "/* ---- the interface of baseline.h ---- */",
        f'const char *const baseline_name = "{kind}";',
        f"const char *const baseline_columns[BASELINE_N_INPUTS] = {c_strings(INPUTS)};",
        f"const char *const baseline_faults[BASELINE_N_CLASSES] = {c_strings(FAULTS[1:])};",
        "",
        proba_function(kind, models),
    ]
    return "\n".join(parts)


def accuracy(b: bundle_mod.Bundle, sequences: int) -> dict[str, Any]:
    """The isolation study's confusion summaries: per phase, protocol and
    method, correct / sequences and correct / detected."""
    cfg = IsoStudyConfig(phases=PHASES, noise=False, sequences=sequences, baselines=True)
    study = evaluate_isolation(b, cfg)
    out: dict[str, Any] = {"config": {"sequences_per_fault": sequences, "noise": "none",
                                      "flights": cfg.flights, "onset": cfg.onset,
                                      "seed": cfg.seed}}  # fmt: skip
    for p, res in study["phases"].items():
        if "error" in res:
            out[p] = {"error": res["error"]}
            continue
        out[p] = {}
        for protocol in ("thesis", "isolable", "all"):
            out[p][protocol] = {
                method: {
                    "sequences": c["sequences"],
                    "correct_rate": c["correct_rate"],
                    "correct_of_detected": c["correct_of_detected"],
                }
                for method, c in res[protocol]["confusion"].items()
            }
            out[p][protocol]["not_isolable"] = res[protocol]["not_isolable"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bundle", required=True)
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--sequences", type=int, default=10, help="per fault, protocols isolable/all")
    ap.add_argument("--no-accuracy", action="store_true", help="skip the isolation study")
    args = ap.parse_args()
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    b = bundle_mod.load(args.bundle)
    report: dict[str, Any] = {"emlearn": emlearn.__version__, "bundle": args.bundle}
    models: dict[str, dict[str, Any]] = {"mlp": {}, "rf": {}}
    converted: dict[str, dict[str, Any]] = {"mlp": {}, "rf": {}}
    agree: dict[str, Any] = {}
    scratch = out.resolve() / "emlearn_build"  # emlearn compiles its checks in ./tmp
    scratch.mkdir(exist_ok=True)
    for p in PHASES:
        mlp, rf = fitted(b, p)
        models["mlp"][p], models["rf"][p] = mlp, rf
        with contextlib.chdir(scratch):
            converted["mlp"][p] = emlearn.convert(mlp.model, method="loadable")
            converted["rf"][p] = emlearn.convert(rf.model, method="inline", dtype="float")
            Xn = mlp._normalise(held_out(p))  # rf has the same bounds (same training rows)
            agree[p] = {
                "mlp": agreement(mlp.model, converted["mlp"][p], Xn),
                "rf": agreement(rf.model, converted["rf"][p], Xn),
                "rf_nodes": int(sum(e.tree_.node_count for e in rf.model.estimators_)),
                "rf_max_depth": int(max(e.tree_.max_depth for e in rf.model.estimators_)),
            }
    report["agreement"] = agree
    for kind in ("mlp", "rf"):
        (out / f"{kind}_model.c").write_text(
            translation_unit(kind, models[kind], converted[kind], args.bundle)
        )
    if not args.no_accuracy:
        t0 = time.perf_counter()
        report["accuracy"] = accuracy(b, args.sequences)
        report["accuracy"]["wall_time_s"] = round(time.perf_counter() - t0, 1)
    (out / "baselines.json").write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")
    print(f"emlearn baselines in {out}/ (mlp_model.c, rf_model.c, baselines.json)")


if __name__ == "__main__":
    main()
