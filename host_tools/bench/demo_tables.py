"""The result tables of host_tools/README.md, rendered from the outputs of
`make demo` (build/demo/bundle.json and build/demo/evaluation.json), so every
figure there comes from a command.

    python demo_tables.py [--demo build/demo]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from jetfdi.snapshots import FAULTS

THESIS_70 = {  # thesis Tables 3.7/3.8 (take-off) and 3.12/3.13 (cruise): external, internal
    "takeoff": {
        "LC_eff": (1, 0.8),
        "LC_flow": (1, 1),
        "HC_eff": (0.1, 0.1),
        "HC_flow": (3, 2),
        "HT_eff": (0.1, 0.1),
        "HT_flow": (0.5, 0.4),
        "LT_eff": (1, 1),
        "LT_flow": (0.5, 0.4),
    },
    "cruise": {
        "LC_eff": (None, None),
        "LC_flow": (6, 6),
        "HC_eff": (6, 5),
        "HC_flow": (7, 6),
        "HT_eff": (6, 6),
        "HT_flow": (None, None),
        "LT_eff": (3, 3),
        "LT_flow": (None, None),
    },
}


def _pct(v: float | None) -> str:
    return "\u2013" if v is None else f"{v:g}"  # en dash: not detectable up to 10 %


def _cell(res: dict[str, Any], det: str) -> str:
    lv = res[det]["large"]
    return f"{_pct(lv['0.70']['min_detectable_pct'])} / {_pct(lv['0.95']['min_detectable_pct'])}"


def modelling(bundle: dict[str, Any]) -> None:
    print("Deployed |EGT error| (K) on each model's calibration flights:")
    print("| model | regime | rows | max error | RMSE | thesis protocol max |")
    print("| --- | --- | --- | --- | --- | --- |")
    for e in bundle["detection"]["models"]:
        c = e["calibration"]
        print(
            f"| {e['phase']} {e['variant']} | {e['regime']['name']} | {c['rows']} "
            f"| {c['max_abs_residual_K']:.2f} | {c['rmse_K']:.2f} "
            f"| {c['thesis_protocol']['max_error_K']:.2f} |"
        )


def detection(sim: dict[str, Any]) -> None:
    for noise in ("noise_none", "noise_default"):
        for phase in ("takeoff", "cruise"):
            cell = sim["phases"].get(phase, {}).get(noise)
            if not cell:
                continue
            dets = list(cell["detectors"])
            print(f"\n{phase}, {noise.replace('_', ' ')}, window {cell['window']} (70 % / 95 %):")
            thesis = noise == "noise_none"
            print("| fault | " + " | ".join(dets) + (" | thesis ext / int |" if thesis else " |"))
            print("| --- |" + " --- |" * (len(dets) + int(thesis)))
            for f in FAULTS[1:]:
                res = cell["faults"][f]
                row = [_cell(res, d) for d in dets]
                if thesis:
                    te, ti = THESIS_70[phase][f]
                    row.append(f"{_pct(te)} / {_pct(ti)}")
                print(f"| {f} | " + " | ".join(row) + " |")
            fa = {d: cell["detectors"][d]["healthy_false_alarm_rate"] for d in dets}
            print(
                "healthy false-alarm rate per sequence: "
                + ", ".join(f"{d} {v:.1%}" for d, v in fa.items())
            )
            for d, levels in cell.get("oracle_ratio", {}).items():
                r = levels.get("0.70", {})
                vals = [f"{f} {v:.2g}" for f, v in r.items() if v is not None]
                print(f"  / oracle at 70 %, {d}: " + ", ".join(vals))


def training_count(sim: dict[str, Any]) -> None:
    cell = sim["phases"].get("takeoff", {}).get("noise_none", {})
    for d, v in cell.get("detectors", {}).items():
        tc = v.get("training_count")
        if tc:
            print(
                f"training count, takeoff {d}: "
                + ", ".join(f"n={t['n']} {t['mean_abs_error_K']:.3f} K" for t in tc)
            )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--demo", default="build/demo")
    args = ap.parse_args()
    d = Path(args.demo)
    bundle = json.loads((d / "bundle.json").read_text())
    sim = json.loads((d / "evaluation.json").read_text())["simulated"]
    modelling(bundle)
    for phase in ("takeoff",):
        for det, v in sim["phases"][phase]["noise_none"]["detectors"].items():
            tp = v.get("thesis_protocol", {})
            if "max_error_K" in tp:
                mses = [s["mse"] for s in tp["sets"]]
                print(
                    f"{phase} {det}: thesis protocol on 15 fresh sets: max "
                    f"{tp['max_error_K']:.2f} K, per-set MSE {min(mses):.3f}-{max(mses):.3f} K^2"
                )
    training_count(sim)
    detection(sim)


if __name__ == "__main__":
    main()
