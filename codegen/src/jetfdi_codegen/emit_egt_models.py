"""Detection method ``egt_models`` as C (the thesis's EGT formulas; the
specification's steps 4-6, libfdi's ``fdi_egt_models_*``): per variant and
regime one EGT model function and its residual scale, and per variant its
window and threshold, in one ``fdi_egt_models`` table. Satisfies
``jetfdi_codegen.method.Emitter``."""

from __future__ import annotations

from jetfdi.detector import PhaseDetector
from jetfdi.model import ExplicitModel

from jetfdi_codegen.c_expr import function, literal

METHOD = "egt_models"
MEMBER = "egt_models"  # fdi_phase_model's pointer to the table


def models(d: PhaseDetector) -> list[ExplicitModel]:
    return [m for per in d.models for m, _ in per]


def numbers(d: PhaseDetector) -> list[float]:
    return [*d.thresholds, *(s for per in d.models for _, s in per)]


def sizes(d: PhaseDetector) -> dict[str, int]:
    return {"max_variants": len(d.variants), "max_window": max(d.windows)}


def limits(d: PhaseDetector) -> list[tuple[str, int, int]]:
    # uint8_t n_variants, uint16_t windows and ring indices
    return [("variants", len(d.variants), 255), ("detection window", max(d.windows), 65535)]


def defines(d: PhaseDetector) -> list[str]:
    return [f"#define FDI_{d.phase.phase.upper()}_VARIANTS {len(d.variants)}"]


def functions(d: PhaseDetector) -> list[str]:
    ph = d.phase.phase
    out: list[str] = []
    for vname, per in zip(d.variants, d.models, strict=True):
        for k, (model, _) in enumerate(per):
            box = d.boxes[k].name or "all"
            comment = f"{ph} {vname} EGT model, regime {k} ({box})"
            out += [function(f"{ph}_{vname}_{k}", model, comment), ""]
    return out


def tables(d: PhaseDetector) -> tuple[list[str], str]:
    ph = d.phase.phase
    windows = ", ".join(f"{w}u" for w in d.windows)
    thresholds = ", ".join(literal(t) for t in d.thresholds)
    variants = ", ".join(d.variants)
    out = [
        f"/* {ph}: per variant ({variants}) its window, in snapshots */",
        f"static const uint16_t {ph}_window[] = {{{windows}}};",
        f"/* {ph}: per variant its threshold on the window mean of z */",
        f"static const fdi_real {ph}_threshold[] = {{{thresholds}}};",
        f"/* {ph}: per variant and regime ([variant * regimes + regime]) the EGT model and the",
        " * residual scale (K) */",
        f"static const fdi_regime_model {ph}_models[] = {{",
    ]
    for vname, per in zip(d.variants, d.models, strict=True):
        for k, (_, scale) in enumerate(per):
            out.append(f"    {{.egt = {ph}_{vname}_{k}, .scale = {literal(scale)}}},")
    name = f"{ph}_egt_models"
    out += [
        "};",
        f"/* {ph}: detection method egt_models */",
        f"static const fdi_egt_models {name} = {{",
        f"    .n_variants = {len(d.variants)}u,",
        f"    .window = {ph}_window,",
        f"    .threshold = {ph}_threshold,",
        f"    .models = {ph}_models,",
        "};",
    ]
    return out, name
