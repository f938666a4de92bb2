"""The text jetfdi prints: what a trained or retuned bundle holds, and an
evaluation report. Each function returns lines; the command line prints
them. The JSON report (``evaluate --json``) is the data, this is its reading."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from jetfdi.bundle import (
    DetectionPart,
    IsolationPart,
)
from jetfdi.bundle_fields import fmt
from jetfdi.calibration import Budget
from jetfdi.studies import min_detectable_pct


def note(text: str) -> str:
    """A note as printed: warnings keep their own prefix."""
    return text if text.startswith(("warning:", "note:")) else f"note: {text}"


def phases_text(phases: Sequence[DetectionPart], budget: Budget) -> list[str]:
    out: list[str] = []
    for ph in phases:
        out.extend(ph.summary())
    if budget.rule == "thesis-max":
        out.append(
            f"thresholds: thesis-max, the largest healthy statistic x {budget.margin:g} (no "
            "false-alarm budget is targeted)"
        )
    else:
        out.append(
            f"false-alarm budget: {budget.per_sequence:.3g} of healthy "
            f"{budget.sequence_flights}-flight sequences per phase"
        )
    return out


def isolation_text(isolation: Sequence[IsolationPart]) -> list[str]:
    out: list[str] = []
    for pi in isolation:
        out += pi.summary()
    return out


def _rate(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.1%}"


def _isolation_report_text(iso: dict[str, Any]) -> list[str]:
    out: list[str] = []
    for phase, r in iso["phases"].items():
        if "error" in r:
            out.append(f"isolation {phase}: {r['error']}")
            continue
        for protocol in ("thesis", "isolable", "all"):
            pr = r[protocol]
            where = {
                "thesis": "thesis protocol (6 severities per fault inside its isolable range)",
                "isolable": "random severities inside the isolable ranges",
                "all": "random severities 1-10 %",
            }[protocol]
            out.append(f"isolation {phase}, noise {iso['noise']}, {where}:")
            for name, c in pr["confusion"].items():
                out.append(
                    f"  {name:14s} correct {_rate(c['correct_rate'])} of {c['sequences']} sequences"
                    f" ({_rate(c['correct_of_detected'])} of detected)"
                )
            se = pr.get("severity_error_pct")
            if se:
                out.append(
                    f"  severity estimate error: median {se['median']:.2f}, 90 % "
                    f"{se['p90']:.2f} % points ({se['isolations']} right isolations)"
                )
            c = pr["confusion"]["isolator"]
            outs = c["outcomes"]
            out.append("    true \\ isolated " + " ".join(o[:8].rjust(8) for o in outs))
            for f, row in c["counts"].items():
                out.append(f"    {f:16s} " + " ".join(str(row[o]).rjust(8) for o in outs))
            if pr["not_isolable"]:
                out.append(f"    not isolable (no range): {', '.join(pr['not_isolable'])}")
    return out


def _delay_lines(delays: dict[str, Any]) -> list[str]:
    """Per fault and severity: detected of the faulty files, and the delay
    from onset to alarm in snapshots (median / 90th percentile)."""
    out = []
    for fault, per in delays.items():
        cells = []
        for sev, r in per.items():
            when = (
                f" in {r['delay_median']:g} / {r['delay_p90']:g}"
                if r["delay_median"] is not None
                else ""
            )
            cells.append(f"{sev} %: {r['detected']}/{r['sequences']}{when}")
        out.append(f"    {fault} detected (delay median / p90, snapshots): " + "; ".join(cells))
    return out


def _file_line(f: dict[str, Any], detectors: Sequence[str]) -> str:
    """One sequence file: what it holds, when each detector alarmed, what
    was isolated (signatures: with the severity, or why unknown). Rows are
    named by their file line (from 1, the header's), as errors name them."""
    name = f["file"]
    onset = f.get("onset_line")
    truth = "healthy" if not f["faulty"] else f"{f['fault']} from {name}:{onset}"
    said = []
    for n in detectors:
        lat = f.get(f"{n}_latency")
        at = f.get(f"{n}_alarm_line")
        if f.get(f"{n}_judged") is False:
            st = ", ".join(f"{k} {v}" for k, v in f.get("statuses", {}).items())
            said.append(f"{n} not judged (no full window of valid rows; rows {st})")
        elif f.get(f"{n}_alarm"):
            when = f" at {name}:{at}" if at is not None else ""
            after = f", {lat} rows after the onset" if lat is not None else ""
            said.append(f"{n} alarm{when}{after}")
        else:
            said.append(f"{n} no alarm")
    iso = f.get("isolated")
    if f.get("isolation_judged") is False:
        said.append("isolation not judged (no valid row after the onset)")
    elif iso is not None:
        why = f" ({f['unknown']})" if f.get("unknown") else ""
        sev = f.get("severity_pct")
        size = f", severity {sev:.2f} %" if sev is not None and not why else ""
        said.append(f"isolated {iso}{why}{size}")
    elif "isolated" in f and (f.get(f"{detectors[0]}_alarm") if detectors else False):
        said.append("not isolated (window unfinished)")
    lines = f.get("lines")
    span = f" (lines {lines[0]}-{lines[1]})" if lines else ""
    return f"{name}: {truth}, {f['rows']} rows{span}; " + "; ".join(said)


def evaluation_text(report: dict[str, Any]) -> list[str]:
    out: list[str] = []
    if "isolation" in report:
        out.extend(_isolation_report_text(report["isolation"]))
    files = report.get("files")
    if files:
        out.append(f"== {files['sequences']} sequence file(s), the bundle's thresholds")
        for phase, ph in files["phases"].items():
            st = ", ".join(f"{k} {v}" for k, v in ph["statuses"].items())
            out.append(f"{phase}: rows by status: {st}")
            for name, d in ph["detectors"].items():
                c = d["confusion"]
                extra = ""
                if "max_abs_residual_K" in d:
                    extra = f", healthy max |r| {fmt(d['max_abs_residual_K'])}"
                if d.get("unjudged"):
                    extra += f"; {d['unjudged']} file(s) not judged (no full window of valid rows)"
                out.append(
                    f"  {name}: tp {c['tp']} fn {c['fn']} fp {c['fp']} tn {c['tn']}, accuracy "
                    f"{_rate(d['accuracy'])}{extra}"
                )
                out.extend(_delay_lines(d.get("delays", {})))
                for reg, r in d.get("regimes", {}).items():
                    if r["statistics"]:
                        out.append(
                            f"    {reg}: healthy exceedances {r['exceedances']}/"
                            f"{r['statistics']} (expected per flight "
                            f"{r['expected_per_flight']:.2g}, 95 % bound of the measured "
                            f"{r['upper95_per_flight']:.2g})"
                        )
            iso = ph.get("isolation")
            if iso and iso["sequences"]:
                head = (
                    f"  isolation ({iso.get('method', 'fault_tree')}) over {iso['sequences']} "
                    "faulty file(s): "
                )
                judged = iso.get("judged", iso["sequences"])
                if judged == 0:
                    out.append(head + "not judged (no file has a valid row after its onset)")
                else:
                    nj = iso.get("not_judged", 0)
                    out.append(
                        head + f"{_rate(iso['correct_rate'])} correct of {judged} judged (of "
                        f"detected {_rate(iso['correct_of_detected'])})"
                        + (f"; {nj} not judged" if nj else "")
                    )
                outs = iso["outcomes"]
                out.append("    true \\ isolated " + " ".join(o.rjust(8) for o in outs))
                for f, row in iso["counts"].items():
                    if sum(row.values()):
                        out.append(f"    {f:16s} " + " ".join(str(row[o]).rjust(8) for o in outs))
            out.append("  per file:")
            out.extend(f"    {_file_line(f, list(ph['detectors']))}" for f in ph["files"])
        out.extend(note(n) for n in files.get("notes", ()))
    sim = report.get("simulated")
    if not sim:
        return out
    for n in sim["notes"]:
        out.append(note(n))
    if sim.get("noise_chosen_by"):
        out.append(f"simulated flights: sensor noise {sim['noise']} ({sim['noise_chosen_by']})")
    for phase, ph in sim["phases"].items():
        out.append(f"== {phase}, sensor noise {sim['noise']}, window {ph['window']}")
        for name, d in ph["detectors"].items():
            un = d.get("unjudged_sequences", 0)
            out.append(
                f"  {name}: healthy false alarms {d['false_alarms']}/{d['healthy_sequences']} "
                f"judged sequences ({_rate(d['false_alarm_rate'])}, 95 % bound "
                f"{_rate(d['false_alarm_upper95'])}; budget {_rate(d['budget'])})"
                + (f"; {un} sequences not judged (no full window)" if un else "")
            )
            tp = d.get("thesis_protocol", {})
            if "max_error_K" in tp:
                out.append(f"    thesis-protocol max error {fmt(tp['max_error_K'])}")
        names = list(ph["detectors"])
        out.append("  min detectable fault % (large protocol, 70 % / 95 % accuracy):")
        width = [max(14, len(n) + 2) for n in names]
        out.append(
            "    "
            + "fault".ljust(9)
            + "".join(n.rjust(w) for n, w in zip(names, width, strict=True))
        )
        for f, res in ph["faults"].items():
            row = []
            for n in names:
                vals = [min_detectable_pct(res, n, lv) for lv in ("0.70", "0.95")]
                row.append(" / ".join("-" if v is None else f"{v:g}" for v in vals))
            out.append(
                "    " + f.ljust(9) + "".join(r.rjust(w) for r, w in zip(row, width, strict=True))
            )
    return out


def fleet_text(fleet: dict[str, Any]) -> list[str]:
    """A fleet's figures per phase, ProDiMES's metrics first."""
    from jetfdi.fleet_evaluation import EITHER, phases_of

    out = []
    for phase, m in phases_of(fleet).items():
        lat = m["latency_median_flights"]
        out += [
            f"{phase}: {m['engines']} engines, {m['faulty_engines']} with a fault judged",
            f"  false positive rate {m['false_positive_rate']:.2e} per engine-flight "
            f"({m['false_positives']} of {m['judged_fault_free_flights']} fault-free flights)",
            f"  component faults 2-5 %: {m['true_positive_rate_within_5']:.1%} detected within 5 "
            f"flights ({m['component_2_5pct_engines']} engines); latency median "
            f"{'n/a' if lat is None else f'{lat:g}'} flights, 90th percentile "
            f"{m['latency_p90_flights'] if m['latency_p90_flights'] is not None else 'n/a'}",
            "  per fault: "
            + ", ".join(f"{f} {_rate(v)}" for f, v in m["true_positive_by_fault"].items()),
            f"  of the {m['oracle_detectable_engines']} whose fault a detector told its direction "
            f"finds at 95 % within 5 flights at FPR 0.001 (the oracle): "
            f"{m['true_positive_rate_within_5_oracle_detectable']:.1%}; the oracle's least: "
            + ", ".join(f"{f} {v:.2g} %" for f, v in m["oracle_severity_pct"].items()),
            f"  classification: {m['correct_classification_rate']:.1%} of "
            f"{m['faulty_engines_detected']} detected right, Kappa {m['kappa']:.3f}",
            f"  sensor faults: {m['sensor_faults_detected']} of {m['sensor_faults']} detected, "
            f"{m['sensor_named_right']:.1%} of them named right",
        ]
        det = m["deterioration"]
        if det["engines"]:
            worst = max(det["p95_abs_error_pct"])
            out.append(
                f"  deterioration on {det['engines']} engines: median error "
                + ", ".join(f"{c} {e:.3f}" for c, e in
                            zip(det["components"], det["median_abs_error_pct"], strict=True))
                + f" % points (95th percentile at most {worst:.3f})"
            )  # fmt: skip
    e = fleet.get(EITHER)
    if e is not None:  # the engine-flight as ProDiMES counts it
        lat = e["latency_median_flights"]
        out += [
            f"either phase (a flight alarms when either snapshot does): {e['engines']} engines",
            f"  false positive rate {e['false_positive_rate']:.2e} per engine-flight "
            f"({e['false_positives']} of {e['judged_fault_free_flights']} fault-free flights)",
            f"  component faults 2-5 %: {e['true_positive_rate_within_5']:.1%} detected within 5 "
            f"flights ({e['component_2_5pct_engines']} engines); latency median "
            f"{'n/a' if lat is None else f'{lat:g}'} flights",
            "  per fault: "
            + ", ".join(f"{f} {_rate(v)}" for f, v in e["true_positive_by_fault"].items()),
        ]
        if "oracle_severity_pct" in e:
            out.append(
                f"  of the {e['oracle_detectable_engines']} whose fault an oracle told its "
                "direction finds at 95 % within 5 flights at FPR 0.001 from both snapshots: "
                f"{e['true_positive_rate_within_5_oracle_detectable']:.1%}; its least: "
                + ", ".join(f"{f} {v:.2g} %" for f, v in e["oracle_severity_pct"].items())
            )
    return out
