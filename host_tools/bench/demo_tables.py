"""The result tables of host_tools/README.md, rendered from the outputs of
`make demo`, so every figure there comes from a command:

* build/demo/bundle.json: the shipped bundle (noise-free calibration, window 1)
* build/demo/bundle_noisy.json: the same formulas, thresholds for the default
  sensor noise and a window of 10 (jetfdi retune --keep-constants)
* build/demo/evaluation.json, evaluation_noisy.json: jetfdi evaluate --simulate
  of each, with its own thresholds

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


def _rate(r: float | None) -> str:
    return "-" if r is None else f"{100 * r:.1f} %"


def _per100(p: float | None) -> str:
    return "n/a" if p is None else f"{100 * (1 - (1 - p) ** 100):.2g} %"


def _cell(res: dict[str, Any], det: str) -> str:
    lv = res[det]["large"]
    return f"{_pct(lv['0.70']['min_detectable_pct'])} / {_pct(lv['0.95']['min_detectable_pct'])}"


def thresholds(bundle: dict[str, Any], sim: dict[str, Any], title: str) -> None:
    cal = bundle["calibration"]
    print(
        f"\n{title}: budget {cal['false_alarm_rate']:.0%} of healthy "
        f"{cal['sequence_flights']}-flight sequences per phase, split between the variants; "
        f"calibrated on {cal['source']} (sensor noise {cal['sensor_noise']})"
    )
    print(
        "| phase | variant | regime | threshold (K) | method | healthy flights | "
        "expected / 100 flights | 90 % bound | measured / 100 flights (95 % bound) | "
        "validation max error (K) |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for ph in bundle["phases"]:
        det = sim["phases"].get(ph["phase"], {}).get("detectors", {})
        for v in ph["variants"]:
            meas = det.get(v["variant"], {}).get("regimes", {})
            for rm in v["regimes"]:
                f = rm["scale_fit"] if v["window"] == 1 else v["threshold_fit"]
                m = meas.get(rm["regime"]["name"], {})
                print(
                    f"| {ph['phase']} | {v['variant']} | {rm['regime']['name']} "
                    f"| {rm['threshold_K']:.3g} | {f['method']} | {f['samples']} "
                    f"| {_per100(f['expected_per_flight'])} | {_per100(f['upper_per_flight'])} "
                    f"| {_per100(m.get('measured_per_flight'))} "
                    f"({_per100(m.get('upper95_per_flight'))}) "
                    f"| {m.get('validation_max_abs_K', float('nan')):.2f} |"
                )


def false_alarms(sim: dict[str, Any]) -> None:
    print("\n| phase | detector | healthy sequences alarmed | measured | 95 % bound | budget |")
    print("| --- | --- | --- | --- | --- | --- |")
    for phase, ph in sim["phases"].items():
        for name, d in ph["detectors"].items():
            print(
                f"| {phase} | {name} | {d['false_alarms']} / {d['healthy_sequences']} "
                f"| {d['false_alarm_rate']:.1%} | {d['false_alarm_upper95']:.1%} "
                f"| {d['budget']:.1%} |"
            )


def detection(sim: dict[str, Any], thesis: bool) -> None:
    for phase in ("takeoff", "cruise"):
        ph = sim["phases"].get(phase)
        if not ph:
            continue
        dets = list(ph["detectors"])
        print(f"\n{phase}, sensor noise {sim['noise']}, window {ph['window']} (70 % / 95 %):")
        print("| fault | " + " | ".join(dets) + (" | thesis ext / int |" if thesis else " |"))
        print("| --- |" + " --- |" * (len(dets) + int(thesis)))
        for f in FAULTS[1:]:
            res = ph["faults"].get(f)
            if res is None:
                continue
            row = [_cell(res, d) for d in dets]
            if thesis:
                te, ti = THESIS_70[phase][f]
                row.append(f"{_pct(te)} / {_pct(ti)}")
            print(f"| {f} | " + " | ".join(row) + " |")
        for d, levels in ph.get("oracle_ratio", {}).items():
            r = levels.get("0.70", {})
            vals = [f"{f} {v:.2g}" for f, v in r.items() if v is not None]
            worst = max((v for v in r.values() if v is not None), default=None)
            w = "n/a" if worst is None else f"{worst:.2g}"
            print(f"  / oracle at 70 %, {d} (worst {w}): " + ", ".join(vals))


def modelling(sim: dict[str, Any]) -> None:
    for phase, ph in sim["phases"].items():
        for det, v in ph["detectors"].items():
            tp = v.get("thesis_protocol", {})
            if "max_error_K" in tp:
                mses = [s["mse"] for s in tp["sets"]]
                print(
                    f"{phase} {det}: thesis protocol on 15 fresh sets: max "
                    f"{tp['max_error_K']:.2f} K, per-set MSE {min(mses):.3f}-{max(mses):.3f} K^2"
                )
            tc = v.get("training_count")
            if tc:
                print(
                    f"training count, {phase} {det}: "
                    + ", ".join(f"n={t['n']} {t['mean_abs_error_K']:.3f} K" for t in tc)
                )


METHODS = (
    ("gp_tree", "GP tree (ours)"),
    ("mlp", "MLP"),
    ("random_forest", "random forest"),
    ("signature_wls", "WLS gas path analysis"),
)
PROTOCOLS = (
    ("thesis", "thesis 4.2.2.2 (6 severities in range x 100 snapshots)"),
    ("isolable", "inside the isolable ranges"),
    ("all", "every severity 1-10 %"),
)


def isolation(bundle: dict[str, Any], iso: dict[str, Any], title: str) -> None:
    """Isolation: per phase the correct rates of the tree and the baselines
    under each protocol, Table 4.8, the isolable ranges and the 8 x 8
    confusion matrix inside them."""
    print(f"\n#### {title}: isolation ({iso['noise']} sensor noise)\n")
    print("| phase | protocol | " + " | ".join(n for _, n in METHODS) + " |")
    print("| --- | --- |" + " --- |" * len(METHODS))
    for phase, res in iso["phases"].items():
        for key, name in PROTOCOLS:
            if key not in res:
                continue
            conf = res[key]["confusion"]
            cells = [_rate(conf[m]["correct_rate"]) if m in conf else "-" for m, _ in METHODS]
            print(f"| {phase} | {name} | " + " | ".join(cells) + " |")
    for phase, res in iso["phases"].items():
        t = res.get("thesis", {}).get("table_4_8")
        if t:
            print(
                f"\n{phase}, Table 4.8 protocol: {t['sequences']} sequences, "
                f"{t['detected_and_correct']} detected and correctly isolated, "
                f"{t['detected_but_wrong_fault']} isolated as another fault, "
                f"{t['not_detected_or_not_isolated']} not detected or not isolated "
                f"(accuracy {_rate(t['accuracy'])}; thesis take-off 68 %)."
            )
        pis = [p for p in bundle.get("isolation", []) if p["phase"] == phase]
        ranges = pis[0]["isolable"] if pis else {}
        if ranges:
            cells = []
            for f in FAULTS[1:]:
                r = ranges.get(f, {})
                lo, hi = r.get("min_pct"), r.get("max_pct")
                if lo is None or (hi is not None and hi < lo):
                    cells.append(f"{f} not isolable")
                else:
                    cells.append(f"{f} {lo:.3g}-{'' if hi is None else f'{hi:.3g}'}")
            print(f"\n{phase} isolable ranges (%): " + "; ".join(cells) + ".")
        if "isolable" not in res:
            continue
        conf = res["isolable"]["confusion"]["gp_tree"]
        outs = conf["outcomes"]
        print(f"\n{phase}, GP tree inside the isolable ranges (rows: true fault):\n")
        print("| true \\ isolated | " + " | ".join(outs) + " | correct |")
        print("| --- |" + " --- |" * (len(outs) + 1))
        for f, row in conf["counts"].items():
            pf = conf["per_fault"][f]
            rate = _rate(pf["correct_rate"]) if pf["sequences"] else "not isolable"
            print(f"| {f} | " + " | ".join(str(row.get(o, 0)) for o in outs) + f" | {rate} |")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--demo", default="build/demo")
    args = ap.parse_args()
    d = Path(args.demo)
    for bname, ename, title in (
        ("bundle.json", "evaluation.json", "Noise-free bundle"),
        ("bundle_noisy.json", "evaluation_noisy.json", "Bundle for the default sensor noise"),
    ):
        if not (d / ename).exists():
            continue
        bundle = json.loads((d / bname).read_text())
        sim = json.loads((d / ename).read_text())["simulated"]
        thresholds(bundle, sim, title)
        false_alarms(sim)
        if sim["noise"] == "none":
            modelling(sim)
        detection(sim, thesis=sim["noise"] == "none")
        iso = json.loads((d / ename).read_text()).get("isolation")
        if iso:
            isolation(bundle, iso, title)


if __name__ == "__main__":
    main()
