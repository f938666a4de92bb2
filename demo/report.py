"""The demo's report: one self-contained HTML page (figures embedded, no
network) and the same as Markdown with PNGs, from one ``make demo`` run's
directory (demo/run_demo.py writes it).

    python demo/report.py --demo build/demo.partial --out build/demo.partial/report

What was trained, its thresholds and the measured false-alarm rate, residuals
on healthy and faulty flights, detection delay and the smallest fault found
beside the all-sensor oracle and the thesis, isolation (confusion matrix,
severity against truth, "unknown" on two faults and sensor biases, the
signatures), and what the firmware costs onboard. Every number comes from
the run's files; the headline numbers carry a ``data-key`` that
demo/check_report.py checks against those files in a real browser.
"""

from __future__ import annotations

import argparse
import base64
import html
import json
import shutil
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

FAULTS = ("LC_eff", "LC_flow", "HC_eff", "HC_flow", "HT_eff", "HT_flow", "LT_eff", "LT_flow")
PHASES = ("takeoff", "cruise")
# The thesis's smallest faults detected at 70 % accuracy (%, internal-input
# EGT models: Table 3.8 take-off, Table 3.13 cruise; None: not detected at 9 %).
THESIS_MIN_DETECTABLE: dict[str, dict[str, float | None]] = {
    "takeoff": {"LT_eff": 1, "HT_eff": 0.1, "LC_eff": 0.8, "HC_eff": 0.1, "LT_flow": 0.4,
                "LC_flow": 1, "HT_flow": 0.4, "HC_flow": 2},
    "cruise": {"LT_eff": 3, "HT_eff": 6, "LC_eff": None, "HC_eff": 5, "LT_flow": None,
               "LC_flow": 6, "HT_flow": None, "HC_flow": 6},
}  # fmt: skip
THESIS_ISOLATION_ACCURACY = 68.0  # Table 4.8: 33 of 48 detected and isolated right


def load(demo: Path, name: str) -> Any:
    p = demo / name
    return json.loads(p.read_text(encoding="utf-8")) if p.is_file() else None


# ---- the numbers (check_report.py recomputes the keyed ones its own way) -----------------
def headline_numbers(demo: Path) -> dict[str, str]:
    """The headline figures, as the page prints them, by key."""
    out: dict[str, str] = {}
    ev = load(demo, "evaluation.json") or {}
    sim = (ev.get("simulated") or {}).get("phases", {})
    for ph in PHASES:
        d = sim.get(ph, {}).get("detectors", {}).get("residual_vector")
        if d:
            out[f"false_alarm_pct.{ph}"] = f"{100 * d['false_alarm_rate']:.2f}"
        t = (ev.get("isolation") or {}).get("phases", {}).get(ph, {}).get("thesis", {})
        if "table_4_8" in t:
            out[f"isolation_thesis_pct.{ph}"] = f"{100 * t['table_4_8']['accuracy']:.1f}"
    m4 = _flown(demo / "fly_m4.txt")
    ins = [s["insns"] for k, s in m4.items() if not k.startswith("_") and "insns" in s]
    if ins:
        out["m4_healthy_step_insns"] = str(max(i["healthy_max"] for i in ins))
        dec = [i["decision"] for i in ins if i["decision"] is not None]
        if dec:
            out["m4_decision_step_insns"] = str(max(dec))
    if "_agree" in m4:
        out["scenarios_agree"] = f"{m4['_agree']['agree']} of {m4['_agree']['scenarios']}"
    if "_state_bytes" in m4:
        out["state_bytes"] = str(m4["_state_bytes"])
    run = load(demo, "run.json") or {}
    for st in run.get("stages", []):
        if st["stage"] == "firmware":
            out["flash_bytes"] = str(st["sizes"]["flash_bytes"])
    return out


def _flown(path: Path) -> dict[str, Any]:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run_demo import _flown as parse

    return parse(path.read_text(encoding="utf-8")) if path.is_file() else {}


# ---- figures -----------------------------------------------------------------------------
def _save(fig: Any, out: Path, name: str) -> str:
    path = out / name
    fig.savefig(path, dpi=100, format="png", bbox_inches="tight")
    plt.close(fig)
    return name


def fig_min_detectable(ev: dict[str, Any], out: Path) -> str | None:
    sim = (ev.get("simulated") or {}).get("phases")
    if not sim:
        return None
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "host_tools" / "src"))
    from jetfdi.studies import min_detectable_pct

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), sharey=True)
    for ax, ph in zip(axes, PHASES, strict=True):
        if ph not in sim:
            continue
        x = np.arange(len(FAULTS))
        series = [("jetfdi (as it ships)", "residual_vector", "tab:blue"),
                  ("all-sensor oracle", "oracle_all_sensors", "tab:gray")]  # fmt: skip
        for j, (label, det, color) in enumerate(series):
            v = [
                min_detectable_pct(sim[ph]["faults"][f], det)
                if det in sim[ph]["faults"].get(f, {})
                else None
                for f in FAULTS
            ]
            ax.bar(x + (j - 1) * 0.27, [np.nan if a is None else a for a in v], 0.27,
                   label=label, color=color)  # fmt: skip
        th = [THESIS_MIN_DETECTABLE[ph][f] for f in FAULTS]
        ax.bar(x + 0.27, [np.nan if a is None else a for a in th], 0.27,
               label="thesis (EGT models)", color="tab:orange")  # fmt: skip
        for i, a in enumerate(th):
            if a is None:
                ax.text(x[i] + 0.27, 0.15, ">9", ha="center", fontsize=7, color="tab:orange")
        ax.set_xticks(x, FAULTS, rotation=45, fontsize=8)
        ax.set_yscale("log")
        ax.set_title(f"{ph}: smallest fault detected (70 % accuracy)", fontsize=9)
        ax.set_ylabel("severity, %")
    axes[0].legend(fontsize=7)
    return _save(fig, out, "min_detectable.png")


def fig_confusion(ev: dict[str, Any], out: Path) -> str | None:
    iso = (ev.get("isolation") or {}).get("phases")
    if not iso:
        return None
    cols = [*FAULTS, "unknown", "ambiguous", "missed", "incomplete"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    for ax, ph in zip(axes, PHASES, strict=True):
        c = iso.get(ph, {}).get("all", {}).get("confusion", {}).get("isolator")
        if not c:
            ax.axis("off")
            continue
        M = np.array([[c["counts"].get(t, {}).get(g, 0) for g in cols] for t in FAULTS], float)
        ax.imshow(M / np.maximum(M.sum(axis=1, keepdims=True), 1), cmap="Blues", vmin=0, vmax=1)
        for i in range(M.shape[0]):
            for j in range(M.shape[1]):
                if M[i, j]:
                    ax.text(j, i, f"{int(M[i, j])}", ha="center", va="center", fontsize=7,
                            color="white" if M[i, j] > 0.6 * M[i].sum() else "black")  # fmt: skip
        ax.set_xticks(range(len(cols)), cols, rotation=60, fontsize=7)
        ax.set_yticks(range(len(FAULTS)), FAULTS, fontsize=7)
        ax.set_title(f"{ph}: isolated (columns) against truth (rows), severities 1-10 %",
                     fontsize=9)  # fmt: skip
    return _save(fig, out, "confusion.png")


def fig_severity(ev: dict[str, Any], out: Path) -> str | None:
    iso = (ev.get("isolation") or {}).get("phases")
    if not iso:
        return None
    fig, ax = plt.subplots(figsize=(4.6, 4.2))
    any_ = False
    for ph, color in zip(PHASES, ("tab:blue", "tab:red"), strict=True):
        p = iso.get(ph, {}).get("all", {}).get("severity_error_pct", {}).get("pairs")
        if p:
            a = np.asarray(p)
            ax.scatter(a[:, 0], a[:, 1], s=6, alpha=0.5, color=color, label=ph)
            any_ = True
    if not any_:
        plt.close(fig)
        return None
    ax.plot([0, 10], [0, 10], color="gray", lw=0.8)
    ax.set_xlabel("true severity, %")
    ax.set_ylabel("estimated severity, %")
    ax.set_title("severity of the right isolations", fontsize=9)
    ax.legend(fontsize=8)
    return _save(fig, out, "severity.png")


def fig_unknown(unk: dict[str, Any] | None, out: Path) -> str | None:
    if not unk:
        return None
    kinds = ("unknown", "group", "one_true", "wrong", "not_isolated")
    fig, ax = plt.subplots(figsize=(7, 2.8))
    labels, bottoms = [], []
    rows = [(ph, case) for ph in PHASES for case in ("two_faults", "sensor_bias")
            if case in unk["phases"].get(ph, {})]  # fmt: skip
    for i, (ph, case) in enumerate(rows):
        c = unk["phases"][ph][case]
        n = max(1, c["detected"])
        left = 0.0
        for k, color in zip(kinds, ("tab:green", "tab:olive", "tab:orange", "tab:red",
                                    "lightgray"), strict=True):  # fmt: skip
            w = 100 * c.get(k, 0) / n
            ax.barh(i, w, left=left, color=color, label=k if i == 0 else None)
            left += w
        labels.append(f"{ph}, {case.replace('_', ' ')} ({c['detected']} detected)")
        bottoms.append(i)
    ax.set_yticks(bottoms, labels, fontsize=8)
    ax.set_xlabel("% of detected sequences")
    ax.legend(fontsize=7, ncol=5, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    return _save(fig, out, "unknown.png")


def fig_signatures(b: dict[str, Any], out: Path) -> str | None:
    parts = [p for p in b.get("isolation", []) if p.get("method") == "signatures"]
    if not parts:
        return None
    sensors = next(p["sensors"] for p in b["phases"] if p.get("method") == "residual_vector")
    fig, axes = plt.subplots(1, len(parts), figsize=(5.5 * len(parts), 3.6))
    axes = np.atleast_1d(axes)
    for ax, p in zip(axes, parts, strict=True):
        A = np.array([[row[0] for row in s["coef"]] for s in p["signatures"]])  # constant term
        lim = float(np.max(np.abs(A))) or 1.0
        ax.imshow(A, cmap="coolwarm", vmin=-lim, vmax=lim, aspect="auto")
        ax.set_yticks(range(len(A)), [s["fault"] for s in p["signatures"]], fontsize=7)
        ax.set_xticks(range(len(sensors)), sensors, rotation=60, fontsize=7)
        ax.set_title(f"{p['phase']}: relative change of each sensor per % of fault", fontsize=9)
    return _save(fig, out, "signatures.png")


def _min_detectable_text(cell: dict[str, Any]) -> str:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "host_tools" / "src"))
    from jetfdi.studies import min_detectable_pct

    v = [min_detectable_pct(cell["faults"][f], "residual_vector") for f in FAULTS
         if "residual_vector" in cell["faults"].get(f, {})]  # fmt: skip
    found = [x for x in v if x is not None]
    text = f"{min(found):g}-{max(found):g} %" if found else "none"
    if len(found) < len(v):
        text += f" ({len(v) - len(found)} not up to 10 %)"
    ratio = (cell.get("oracle_all_sensors_ratio") or {}).get("residual_vector", {}).get("0.70")
    if ratio:
        text += f"; at most {max(ratio.values()):.2f}x the all-sensor oracle"
    return text


def _thesis_min_text(ph: str) -> str:
    v = THESIS_MIN_DETECTABLE[ph]
    found = [x for x in v.values() if x is not None]
    missing = sum(x is None for x in v.values())
    table = "Table 3.8" if ph == "takeoff" else "Table 3.13"
    return (
        f"{min(found):g}-{max(found):g} %"
        + (f", {missing} not detected at 9 %" if missing else "")
        + f" ({table}, its EGT models)"
    )


# ---- the page ----------------------------------------------------------------------------
class Page:
    """HTML and Markdown written side by side."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.h: list[str] = []
        self.m: list[str] = []

    def heading(self, text: str, level: int = 2) -> None:
        self.h.append(f"<h{level}>{html.escape(text)}</h{level}>")
        self.m += ["", "#" * level + " " + text, ""]

    def para(self, text: str) -> None:
        self.h.append(f"<p>{html.escape(text)}</p>")
        self.m += [text, ""]

    def table(self, head: list[str], rows: list[list[Any]]) -> None:
        def cell(v: Any) -> str:
            if isinstance(v, tuple):  # (text, key): a checked number
                return f'<span class="num" data-key="{v[1]}">{html.escape(v[0])}</span>'
            return html.escape(str(v))

        def plain(v: Any) -> str:
            return v[0] if isinstance(v, tuple) else str(v)

        self.h.append(
            "<div class='wide'><table><tr>"
            + "".join(f"<th>{html.escape(x)}</th>" for x in head)
            + "</tr>"
        )
        for r in rows:
            self.h.append("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>")
        self.h.append("</table></div>")
        self.m += ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
        self.m += ["| " + " | ".join(plain(v).replace("|", "/") for v in r) + " |" for r in rows]
        self.m.append("")

    def figure(self, name: str | None, caption: str) -> None:
        if not name:
            return
        data = base64.b64encode((self.out / name).read_bytes()).decode("ascii")
        self.h.append(
            f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
        self.m += [f"![{caption}]({name})", "", f"*{caption}*", ""]

    def write(self, title: str) -> None:
        css = (
            "body{font-family:system-ui,sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;"
            "color:#222}table{border-collapse:collapse;margin:.6em 0;font-size:.9em}"
            "td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}th{background:#f3f3f3}"
            "figure{margin:1em 0}img{max-width:100%}figcaption{font-size:.85em;color:#555}"
            ".num{font-weight:600}.wide{overflow-x:auto}"
        )
        # Records script errors and how many figures decoded, for check_report.py.
        js = (
            "window.__errors=[];window.addEventListener('error',function(e){"
            "window.__errors.push(String(e.message));});"
            "var ce=console.error;console.error=function(){window.__errors.push("
            "Array.prototype.join.call(arguments,' '));ce.apply(console,arguments);};"
            "window.addEventListener('load',function(){var im=document.images,ok=0;"
            "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)ok++;}"
            "document.body.setAttribute('data-figures',ok+'/'+im.length);"
            "document.body.setAttribute('data-errors',String(window.__errors.length));});"
        )
        page = (
            f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title><style>{css}</style><script>{js}</script>"
            f"</head><body><h1>{html.escape(title)}</h1>" + "\n".join(self.h) + "</body></html>\n"
        )
        for name, text in (("index.html", page), ("README.md", f"# {title}\n" + "\n".join(self.m))):
            tmp = self.out / (name + ".tmp")
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(self.out / name)


def build(demo: Path, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    run = load(demo, "run.json") or {}
    ev = load(demo, "evaluation.json") or {}
    b = load(demo, "bundle_shipped.json") or {}
    unk = load(demo, "unknown_rates.json")
    nums = headline_numbers(demo)
    pg = Page(out)
    src = (
        "your files: " + ", ".join(run.get("data", []))
        if run.get("data")
        else ("libengine's reference engine (simulated)")
    )
    pg.para(
        f"The default chain (every sensor's residual, fault signatures) on {src}. Commit "
        f"{run.get('commit')}, seed {run.get('seed')}, "
        f"{'quick settings (make test)' if run.get('quick') else 'full settings'}; "
        f"machine {run.get('machine')}."
    )
    for n in run.get("notes", []):
        pg.para(f"Note: {n}.")

    pg.heading("Headlines")
    rows: list[list[Any]] = []
    cal = b.get("calibration", {})
    budget = 100 * float(cal.get("false_alarm_rate", 0.01))
    sim = (ev.get("simulated") or {}).get("phases", {})
    for ph in PHASES:
        d = sim.get(ph, {}).get("detectors", {}).get("residual_vector")
        if d:
            rows.append([f"{ph}: healthy 100-flight sequences that alarm (budget {budget:g} %)",
                         (f"{nums[f'false_alarm_pct.{ph}']} % of {d['healthy_sequences']} "
                          f"(95 % bound {100 * d['false_alarm_upper95']:.2f} %)",
                          f"false_alarm_pct.{ph}"),
                         "no stated budget; 0-40 % false positives in its confusion matrices "
                         "(Tables 3.7-3.13)"])  # fmt: skip
    for ph, v in ((ev.get("files") or {}).get("phases") or {}).items():
        fl = v.get("files", [])
        healthy = [f for f in fl if not f.get("faulty")]
        faulty = [f for f in fl if f.get("faulty")]
        alarms = sum(bool(f.get("residual_vector_alarm")) for f in healthy)
        found = sum(bool(f.get("residual_vector_alarm")) for f in faulty)
        rows.append([f"{ph}: your files judged", f"{len(healthy)} healthy ({alarms} alarmed), "
                     f"{len(faulty)} with a fault ({found} detected)", ""])  # fmt: skip
    iso = (ev.get("isolation") or {}).get("phases", {})
    for ph in PHASES:
        t = iso.get(ph, {}).get("thesis", {}).get("table_4_8")
        if t:
            rows.append([f"{ph}: detected and isolated right, thesis protocol (48 sequences)",
                         (f"{nums[f'isolation_thesis_pct.{ph}']} %", f"isolation_thesis_pct.{ph}"),
                         f"{THESIS_ISOLATION_ACCURACY:g} % (Table 4.8)"])  # fmt: skip
    for ph in PHASES:
        a = iso.get(ph, {}).get("all", {})
        c = a.get("confusion", {}).get("isolator")
        if c:
            se = a.get("severity_error_pct", {})
            rows.append([f"{ph}: isolated right, random severities 1-10 %",
                         f"{100 * c['correct_rate']:.1f} % (severity error median "
                         f"{se.get('median', float('nan')):.2f}, 90 % "
                         f"{se.get('p90', float('nan')):.2f} % points)",
                         "(no severity estimate)"])  # fmt: skip
    for ph in PHASES:
        cell = sim.get(ph, {})
        if cell.get("faults"):
            rows.append([f"{ph}: smallest fault found (70 % accuracy), over the eight faults",
                         _min_detectable_text(cell), _thesis_min_text(ph)])  # fmt: skip
    for ph in PHASES:
        for case, what in (("two_faults", "two faults at once (2-6 % each)"),
                           ("sensor_bias", "a 0.5-2 % bias on one sensor")):  # fmt: skip
            c = ((unk or {}).get("phases", {}).get(ph) or {}).get(case)
            if c and c["detected"]:
                rows.append([f"{ph}: {what} answered \"unknown\" (not a wrong fault)",
                             f"{c['unknown']} of {c['detected']} detected "
                             f"({100 * c['unknown'] / c['detected']:.0f} %; a wrong fault "
                             f"{c['wrong']})",
                             "(every answer is one of its eight faults)"])  # fmt: skip
    if "m4_healthy_step_insns" in nums:
        rows.append(
            [
                "onboard: worst healthy fdi_step on the Cortex-M4 (instructions)",
                (nums["m4_healthy_step_insns"], "m4_healthy_step_insns"),
                "(not onboard)",
            ]
        )
    if "m4_decision_step_insns" in nums:
        rows.append(["onboard: worst isolation decision, fdi_isolate (once per fault; "
                     "instructions)",
                     (nums["m4_decision_step_insns"], "m4_decision_step_insns"),
                     "(not onboard)"])  # fmt: skip
    if "flash_bytes" in nums:
        rows.append(["onboard: runtime + model (flash bytes)", (nums["flash_bytes"], "flash_bytes"),
                     "(not onboard)"])  # fmt: skip
    if "state_bytes" in nums:
        rows.append(["onboard: caller-owned state (RAM bytes)", (nums["state_bytes"],
                     "state_bytes"), "(not onboard)"])  # fmt: skip
    if "scenarios_agree" in nums:
        rows.append(
            [
                "firmware scenarios as the specification says",
                (nums["scenarios_agree"], "scenarios_agree"),
                "",
            ]
        )
    pg.table(["measure", "this run", "thesis"], rows)

    pg.heading("What was trained")
    for ph in b.get("phases", []):
        if ph.get("method") != "residual_vector":
            continue
        fit = ph["threshold_fit"]
        pg.para(
            f"{ph['phase']}: {len(ph['sensors'])} sensors, references on "
            f"{'standard-day corrected' if ph['correction'] == 'standard-day' else 'measured'} "
            f"inputs in {len(ph['regimes'])} regime(s); statistic {ph.get('statistic', 'window')}"
            f" over up to {ph['window']} snapshots, threshold {ph['threshold']:.4g} "
            f"({fit['method']}, {fit['samples']} healthy rows)."
        )
        rows = []
        for reg in ph["regimes"]:
            f = reg["figures"]
            rows.append([reg["regime"]["name"], f["rows"], f["terms"]]
                        + [f"{f['out_of_fold_rms'][s]:.3g}" for s in ph["sensors"]])  # fmt: skip
        pg.table(["regime", "rows", "terms", *[f"{s} RMS" for s in ph["sensors"]]], rows)
    for n in ("train.txt", "retune.txt"):
        if (demo / n).is_file():
            shutil.copyfile(demo / n, out / n)
    pg.para("Out-of-fold RMS of each sensor's reference, in its units. The trainer's printout: "
            "train.txt, retune.txt beside this page.")  # fmt: skip

    pg.heading("Detection")
    plots = demo / "plots"
    for ph in PHASES:
        for name, cap in ((f"{ph}_noisy_residuals.png", f"{ph}: the statistic on healthy and "
                           "faulty flights, with the default noise"),
                          (f"delay_{ph}.png", f"{ph}: detection delay (median snapshots "
                           "from onset to alarm) against severity, beside the all-sensor "
                           "oracle")):  # fmt: skip
            if (plots / name).is_file():
                shutil.copyfile(plots / name, out / name)
                pg.figure(name, cap)
    for ph in PHASES:
        name = f"{ph}_files.png"
        if (plots / name).is_file():
            shutil.copyfile(plots / name, out / name)
            pg.figure(name, f"{ph}: the statistic over each of the files' flights")
    pg.figure(fig_min_detectable(ev, out), "smallest fault detected with 70 % accuracy: the "
              "shipped detector, the all-sensor oracle, the thesis's EGT models")  # fmt: skip

    pg.heading("Isolation")
    pg.figure(fig_confusion(ev, out), "isolation confusion matrix (counts) over random "
              "severities 1-10 %")  # fmt: skip
    pg.figure(fig_severity(ev, out), "severity estimates against truth")
    pg.figure(
        fig_unknown(unk, out),
        "what isolation answers when the truth is not one of its "
        "faults: two faults at once, a bias on one sensor (green: unknown, as it should)",
    )
    pg.figure(fig_signatures(b, out), "the fault signatures (constant term)")

    fleet = (load(demo, "fleet.json") or {}).get("fleet")
    if fleet:
        from jetfdi.fleet_evaluation import EITHER, phases_of

        fl = phases_of(fleet)
        pg.heading("A fleet that ages")
        first = next(iter(fl.values()))
        pg.para(
            f"{first['engines']} engines of libengine's fleet (engine-to-engine scatter, "
            "deterioration over their lives, one component or sensor fault at a random flight "
            'for about half of them; libengine/README.md, "Fleet"), judged flight by flight '
            "by the same references retuned as a fleet's monitor (--tracker: each engine's own "
            "baseline from its first 50 snapshots, then followed), as NASA's ProDiMES judges."
        )
        rows = []
        for ph, m in fl.items():
            det = m["deterioration"]
            worst = max(det["median_abs_error_pct"]) if det["median_abs_error_pct"] else None
            rows.append([ph, f"{m['false_positive_rate']:.2e}",
                         f"{100 * m['true_positive_rate_within_5']:.1f} %",
                         f"{100 * m['true_positive_rate_within_5_oracle_detectable']:.1f} %",
                         f"{100 * m['correct_classification_rate']:.1f} %", f"{m['kappa']:.3f}",
                         f"{100 * m['sensor_named_right']:.1f} %",
                         "-" if worst is None else f"{worst:.2f}"])  # fmt: skip
        e = fleet.get(EITHER)
        if e is not None:  # a flight alarms when either snapshot does (ProDiMES's count)
            share = e.get("true_positive_rate_within_5_oracle_detectable")
            rows.append([EITHER, f"{e['false_positive_rate']:.2e}",
                         f"{100 * e['true_positive_rate_within_5']:.1f} %",
                         "-" if share is None else f"{100 * share:.1f} %",
                         "-", "-", "-", "-"])  # fmt: skip
        pg.table(["phase", "false positives per engine-flight (target <= 0.001)",
                  "2-5 % faults found within 5 flights (target 95 %)",
                  "... of those an oracle finds", "correct classification (90 %)",
                  "Kappa (0.85)", "sensor named right (85 %)",
                  "worst median deterioration error, % points (0.3)"], rows)  # fmt: skip
        for ph in fl:
            name = f"fleet_{ph}.png"
            if (plots / name).is_file():
                shutil.copyfile(plots / name, out / name)
                pg.figure(name, f"{ph}: faults found within 5 flights per fault, the "
                          "classification's confusion matrix, the deterioration estimate's "
                          "error per component")  # fmt: skip

    pg.heading("Onboard")
    m4 = _flown(demo / "fly_m4.txt")
    rows = []
    for k, s in m4.items():
        if k.startswith("_"):
            continue
        named = s["named"] or "-"
        if s["unknown"]:
            named = f"unknown ({s['unknown']})"
        rows.append([k, "-" if s["detected_at"] is None else s["detected_at"], named,
                     "-" if s["severity_pct"] is None else f"{s['severity_pct']:.2f}",
                     "-" if s["margin"] is None else f"{s['margin']:.2f}",
                     "yes" if s["agrees"] else "NO",
                     "{min}/{mean}/{max}".format(**s["insns"]) if "insns" in s else "-",
                     s["insns"]["healthy_max"] if "insns" in s else "-",
                     (s["insns"].get("decision") or "-") if "insns" in s else "-"])  # fmt: skip
    onset = run.get("scenario_onset")
    pg.para(
        "The demo firmware (demo/firmware/demo_flight.c) on QEMU's mps2-an386 (Cortex-M4F, "
        "float build, -Os)" + (f"; each fault starts at snapshot {onset}" if onset else "") + "."
    )
    pg.table(["scenario", "detected at", "named", "severity %", "margin", "as specified",
              "instructions per step min/mean/max", "healthy step at most",
              "decision (fdi_isolate)"],
             rows)  # fmt: skip
    for st in run.get("stages", []):
        if st["stage"] == "firmware":
            objs = st["sizes"]["objects"]
            pg.table(["object", "flash (text) bytes", "RAM (data + bss) bytes"],
                     [[k, v["text"] + v["data"], v["data"] + v["bss"]] for k, v in objs.items()
                      if v["text"] + v["data"] + v["bss"]])  # fmt: skip

    pg.heading("How long each stage took")
    pg.table(["stage", "seconds"], [[s["stage"], s["seconds"]] for s in run.get("stages", [])])
    pg.para("The report and its browser check come after these.")
    pg.write("jetfdi: the default chain, end to end")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--demo", required=True, help="the run's directory")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    build(Path(a.demo), Path(a.out))
    print(f"wrote {a.out}/index.html and README.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
